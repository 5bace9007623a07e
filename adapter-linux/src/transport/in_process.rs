//! A CAN bus inside the process: any number of [`Endpoint`]s, every frame one sends delivered
//! to all the others (not back to itself), in order, as on a real bus with SocketCAN's default
//! loopback. Each endpoint has a bounded receive queue ([`QUEUE`] entries, allocated once);
//! a frame arriving at a full queue is dropped and counted, like a socket's receive buffer.
//! Dropping an endpoint unplugs it. [`InProcessBus::inject`] puts a bus event (error frame,
//! bus-off) in every endpoint's queue, for supervision tests.
//!
//! ```
//! use gmlmpc_adapter_linux::transport::{Received, Transport, in_process::InProcessBus};
//! use gmlmpc_canopen::sync::Sync;
//! use std::time::{Duration, Instant};
//!
//! let bus = InProcessBus::new();
//! let (mut a, mut b, mut c) = (bus.endpoint(), bus.endpoint(), bus.endpoint());
//! let sync = Sync { counter: None }.encode();
//! a.send(&sync).unwrap();
//! let soon = Instant::now() + Duration::from_millis(10);
//! assert_eq!(b.recv_until(soon).unwrap(), Some(Received::Frame(sync)));
//! assert_eq!(c.recv_until(soon).unwrap(), Some(Received::Frame(sync)));
//! assert_eq!(a.recv_until(Instant::now()).unwrap(), None); // not to itself
//! ```

use std::collections::VecDeque;
use std::sync::atomic::{AtomicU64, AtomicUsize, Ordering};
use std::sync::{Arc, Condvar, Mutex, MutexGuard};
use std::time::Instant;

use gmlmpc_canopen::CanFrame;

use super::{BusEvent, Received, Transport, TransportError};

/// Capacity of each endpoint's receive queue.
pub const QUEUE: usize = 4096;

struct Inbox {
    id: usize,
    queue: Mutex<VecDeque<Received>>,
    ready: Condvar,
    dropped: AtomicU64,
}

#[derive(Default)]
struct Shared {
    endpoints: Mutex<Vec<Arc<Inbox>>>,
    next_id: AtomicUsize,
}

/// Locks, ignoring poisoning (a panicking test thread must not wedge the others).
fn lock<T>(m: &Mutex<T>) -> MutexGuard<'_, T> {
    m.lock().unwrap_or_else(|p| p.into_inner())
}

impl Shared {
    fn deliver(&self, from: Option<usize>, item: Received) {
        for inbox in lock(&self.endpoints).iter() {
            if Some(inbox.id) == from {
                continue;
            }
            let mut q = lock(&inbox.queue);
            if q.len() < QUEUE {
                q.push_back(item);
                inbox.ready.notify_one();
            } else {
                inbox.dropped.fetch_add(1, Ordering::Relaxed);
            }
        }
    }
}

/// The bus: a handle that makes endpoints and injects events.
#[derive(Clone, Default)]
pub struct InProcessBus {
    shared: Arc<Shared>,
}

impl InProcessBus {
    /// An empty bus.
    pub fn new() -> Self {
        Self::default()
    }

    /// Plugs in a new endpoint.
    pub fn endpoint(&self) -> Endpoint {
        let inbox = Arc::new(Inbox {
            id: self.shared.next_id.fetch_add(1, Ordering::Relaxed),
            queue: Mutex::new(VecDeque::with_capacity(QUEUE)),
            ready: Condvar::new(),
            dropped: AtomicU64::new(0),
        });
        lock(&self.shared.endpoints).push(Arc::clone(&inbox));
        Endpoint {
            shared: Arc::clone(&self.shared),
            inbox,
        }
    }

    /// Delivers a frame to every endpoint, as a node outside the process would send it.
    pub fn send(&self, frame: &CanFrame) {
        self.shared.deliver(None, Received::Frame(*frame));
    }

    /// Delivers a bus event (an error frame, bus-off) to every endpoint.
    pub fn inject(&self, event: BusEvent) {
        self.shared.deliver(None, Received::Bus(event));
    }
}

/// One node's connection to an [`InProcessBus`].
pub struct Endpoint {
    shared: Arc<Shared>,
    inbox: Arc<Inbox>,
}

impl Endpoint {
    /// Frames dropped because this endpoint's queue was full.
    pub fn dropped(&self) -> u64 {
        self.inbox.dropped.load(Ordering::Relaxed)
    }
}

impl Drop for Endpoint {
    fn drop(&mut self) {
        lock(&self.shared.endpoints).retain(|i| i.id != self.inbox.id);
    }
}

impl Transport for Endpoint {
    fn send(&mut self, frame: &CanFrame) -> Result<(), TransportError> {
        self.shared
            .deliver(Some(self.inbox.id), Received::Frame(*frame));
        Ok(())
    }

    fn recv_until(&mut self, deadline: Instant) -> Result<Option<Received>, TransportError> {
        let mut q = lock(&self.inbox.queue);
        loop {
            if let Some(item) = q.pop_front() {
                return Ok(Some(item));
            }
            let now = Instant::now();
            if now >= deadline {
                return Ok(None);
            }
            q = self
                .inbox
                .ready
                .wait_timeout(q, deadline - now)
                .unwrap_or_else(|p| p.into_inner())
                .0;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use gmlmpc_canopen::NodeId;
    use gmlmpc_canopen::nmt::{Heartbeat, NmtState};
    use std::time::Duration;

    fn hb(n: u8) -> CanFrame {
        Heartbeat {
            node: NodeId::new(n).unwrap(),
            state: NmtState::Operational,
        }
        .encode()
    }

    #[test]
    fn every_other_endpoint_sees_every_frame_in_order() {
        let bus = InProcessBus::new();
        let mut eps: Vec<Endpoint> = (0..3).map(|_| bus.endpoint()).collect();
        for (i, e) in eps.iter_mut().enumerate() {
            e.send(&hb(i as u8 + 1)).unwrap();
        }
        let now = Instant::now();
        for (i, e) in eps.iter_mut().enumerate() {
            let mut seen = vec![];
            while let Some(Received::Frame(f)) = e.recv_until(now).unwrap() {
                seen.push(f);
            }
            let expected: Vec<_> = (0..3)
                .filter(|&j| j != i)
                .map(|j| hb(j as u8 + 1))
                .collect();
            assert_eq!(seen, expected);
        }
    }

    #[test]
    fn receive_waits_for_a_frame_from_another_thread() {
        let bus = InProcessBus::new();
        let mut rx = bus.endpoint();
        let mut tx = bus.endpoint();
        let t = std::thread::spawn(move || {
            std::thread::sleep(Duration::from_millis(5));
            tx.send(&hb(7)).unwrap();
        });
        let got = rx
            .recv_until(Instant::now() + Duration::from_secs(5))
            .unwrap();
        assert_eq!(got, Some(Received::Frame(hb(7))));
        t.join().unwrap();
        let start = Instant::now();
        assert_eq!(
            rx.recv_until(start + Duration::from_millis(3)).unwrap(),
            None
        );
        assert!(start.elapsed() >= Duration::from_millis(3));
    }

    #[test]
    fn full_queue_drops_and_unplugged_endpoint_receives_nothing() {
        let bus = InProcessBus::new();
        let rx = bus.endpoint();
        let gone = bus.endpoint();
        drop(gone);
        assert_eq!(lock(&bus.shared.endpoints).len(), 1);
        for _ in 0..QUEUE + 5 {
            bus.send(&hb(1));
        }
        assert_eq!(rx.dropped(), 5);
        bus.inject(BusEvent::BusOff);
        assert_eq!(rx.dropped(), 6);
    }
}
