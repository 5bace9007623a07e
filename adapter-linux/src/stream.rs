//! A streamed reference: joint setpoints arriving as UDP datagrams, one small fixed format,
//! held by the MPC until a newer one arrives.
//!
//! # The datagram (`docs/gmlmpc-cli.md`)
//!
//! [`DATAGRAM_LEN`] bytes, little-endian:
//!
//! | bytes | field |
//! |---|---|
//! | 0–3 | magic `b"GMSP"` |
//! | 4–7 | sequence number, `u32`, increasing by at least 1 per setpoint |
//! | 8–15 | timestamp, `f64` seconds on the sender's clock, increasing |
//! | 16– | the desired joint positions, `NV` × `f64`, the robot model's order (m, rad) |
//!
//! # What is held
//!
//! A setpoint is accepted when it decodes, every value is finite, and both its sequence
//! number and its timestamp are after the last accepted one's; anything else is counted and
//! dropped ([`Rejected`]). The reference is the last accepted setpoint, at rest (`v_d = 0`,
//! the end effector where forward kinematics puts it), at every node: it is never extrapolated.
//! When no setpoint has been accepted for longer than `stale_after` seconds of loop time the
//! stream is stale: the last setpoint stays held, and the stale ticks are counted. The counts
//! ([`StreamCounters`]) are logged when the stream is dropped, at the end of the run. Until
//! the first setpoint the posture of the first measurement is held.

use std::net::{SocketAddr, UdpSocket};

use nalgebra::SVector;

use crate::config::NV;

/// Bytes of a setpoint datagram.
pub const DATAGRAM_LEN: usize = 16 + 8 * NV;
/// Its first four bytes.
pub const MAGIC: [u8; 4] = *b"GMSP";

/// One streamed joint setpoint.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Setpoint {
    /// Sequence number.
    pub sequence: u32,
    /// Sender's timestamp (s).
    pub timestamp: f64,
    /// Desired joint positions.
    pub q: SVector<f64, NV>,
}

/// Why a datagram was dropped.
#[derive(Clone, Copy, Debug, PartialEq, Eq, thiserror::Error)]
pub enum Rejected {
    /// Not [`DATAGRAM_LEN`] bytes.
    #[error("{0} bytes, expected {DATAGRAM_LEN}")]
    Length(usize),
    /// Not starting with [`MAGIC`].
    #[error("not a setpoint (bad magic)")]
    Magic,
    /// A NaN or infinite timestamp or position.
    #[error("a timestamp or position is not finite")]
    NonFinite,
    /// Its sequence number or timestamp is not after the last accepted setpoint's.
    #[error("out of order (sequence {sequence}, last accepted {last})")]
    OutOfOrder {
        /// Its sequence number.
        sequence: u32,
        /// The last accepted one's.
        last: u32,
    },
}

impl Setpoint {
    /// The datagram of this setpoint.
    pub fn encode(&self) -> [u8; DATAGRAM_LEN] {
        let mut out = [0u8; DATAGRAM_LEN];
        out[..4].copy_from_slice(&MAGIC);
        out[4..8].copy_from_slice(&self.sequence.to_le_bytes());
        out[8..16].copy_from_slice(&self.timestamp.to_le_bytes());
        for (i, x) in self.q.iter().enumerate() {
            out[16 + 8 * i..24 + 8 * i].copy_from_slice(&x.to_le_bytes());
        }
        out
    }

    /// The setpoint of a datagram.
    pub fn decode(bytes: &[u8]) -> Result<Self, Rejected> {
        if bytes.len() != DATAGRAM_LEN {
            return Err(Rejected::Length(bytes.len()));
        }
        if bytes[..4] != MAGIC {
            return Err(Rejected::Magic);
        }
        let f64_at = |i: usize| {
            let mut b = [0u8; 8];
            b.copy_from_slice(&bytes[i..i + 8]);
            f64::from_le_bytes(b)
        };
        let mut sequence = [0u8; 4];
        sequence.copy_from_slice(&bytes[4..8]);
        let setpoint = Setpoint {
            sequence: u32::from_le_bytes(sequence),
            timestamp: f64_at(8),
            q: SVector::from_fn(|j, _| f64_at(16 + 8 * j)),
        };
        let finite = setpoint.timestamp.is_finite() && setpoint.q.iter().all(|x| x.is_finite());
        if !finite {
            return Err(Rejected::NonFinite);
        }
        Ok(setpoint)
    }
}

/// Counts of a stream's datagrams and ticks.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct StreamCounters {
    /// Setpoints accepted.
    pub accepted: u64,
    /// Datagrams dropped as malformed or non-finite.
    pub malformed: u64,
    /// Datagrams dropped as out of order.
    pub out_of_order: u64,
    /// Ticks at which the stream was stale (or had not started).
    pub stale_ticks: u64,
}

/// The setpoint to hold: the last accepted one, and whether it is stale (the ordering and
/// staleness rules of the [module](self)); pure, so the rules are tested without a socket.
#[derive(Clone, Debug)]
pub struct SetpointHold {
    last: Option<(Setpoint, f64)>,
    stale_after: f64,
    counters: StreamCounters,
}

impl SetpointHold {
    /// Stale after `stale_after` seconds without an accepted setpoint.
    pub fn new(stale_after: f64) -> Self {
        SetpointHold {
            last: None,
            stale_after,
            counters: StreamCounters::default(),
        }
    }

    /// Offers a datagram received at loop time `now`; `Ok` with the setpoint when accepted.
    pub fn offer(&mut self, bytes: &[u8], now: f64) -> Result<Setpoint, Rejected> {
        let result = Setpoint::decode(bytes).and_then(|s| match self.last {
            Some((l, _)) if s.sequence <= l.sequence || s.timestamp <= l.timestamp => {
                Err(Rejected::OutOfOrder {
                    sequence: s.sequence,
                    last: l.sequence,
                })
            }
            _ => Ok(s),
        });
        match result {
            Ok(s) => {
                self.last = Some((s, now));
                self.counters.accepted += 1;
            }
            Err(Rejected::OutOfOrder { .. }) => self.counters.out_of_order += 1,
            Err(_) => self.counters.malformed += 1,
        }
        result
    }

    /// The setpoint held at loop time `now` (none before the first), and whether the stream
    /// is stale then; counts the tick when it is.
    pub fn tick(&mut self, now: f64) -> (Option<&Setpoint>, bool) {
        let stale = self
            .last
            .as_ref()
            .is_none_or(|(_, at)| now - at > self.stale_after);
        if stale {
            self.counters.stale_ticks += 1;
        }
        (self.last.as_ref().map(|(s, _)| s), stale)
    }

    /// The counts so far.
    pub fn counters(&self) -> StreamCounters {
        self.counters
    }
}

/// Setpoints received on a non-blocking UDP socket.
#[derive(Debug)]
pub struct UdpSetpoints {
    socket: UdpSocket,
    hold: SetpointHold,
    was_stale: bool,
}

impl UdpSetpoints {
    /// Binds `address`, stale after `stale_after` seconds.
    pub fn bind(address: SocketAddr, stale_after: f64) -> std::io::Result<Self> {
        let socket = UdpSocket::bind(address)?;
        socket.set_nonblocking(true)?;
        Ok(UdpSetpoints {
            socket,
            hold: SetpointHold::new(stale_after),
            was_stale: true,
        })
    }

    /// The bound address.
    pub fn local_addr(&self) -> std::io::Result<SocketAddr> {
        self.socket.local_addr()
    }

    /// Drains the socket at loop time `now`; the setpoint to hold and whether it changed.
    pub fn poll(&mut self, now: f64) -> (Option<Setpoint>, bool) {
        let mut buf = [0u8; DATAGRAM_LEN + 1];
        let mut changed = false;
        while let Ok(n) = self.socket.recv(&mut buf) {
            match self.hold.offer(&buf[..n], now) {
                Ok(_) => changed = true,
                Err(e) => log::debug!("setpoint stream: dropped a datagram: {e}"),
            }
        }
        let (setpoint, stale) = self.hold.tick(now);
        let setpoint = setpoint.copied();
        if stale != self.was_stale {
            match stale {
                true => log::warn!("setpoint stream stale at t = {now:.3} s: holding the last"),
                false => log::info!("setpoint stream live at t = {now:.3} s"),
            }
            self.was_stale = stale;
        }
        (setpoint, changed)
    }

    /// The counts so far.
    pub fn counters(&self) -> StreamCounters {
        self.hold.counters()
    }
}

impl Drop for UdpSetpoints {
    fn drop(&mut self) {
        let c = self.counters();
        log::info!(
            "setpoint stream: {} accepted, {} out of order, {} malformed; stale at {} ticks",
            c.accepted,
            c.out_of_order,
            c.malformed,
            c.stale_ticks
        );
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn setpoint(sequence: u32, timestamp: f64, x: f64) -> Setpoint {
        Setpoint {
            sequence,
            timestamp,
            q: SVector::repeat(x),
        }
    }

    #[test]
    fn a_datagram_round_trips_and_bad_ones_are_named() {
        let s = setpoint(7, 1.25, -0.5);
        assert_eq!(Setpoint::decode(&s.encode()), Ok(s));
        assert_eq!(Setpoint::decode(&[0; 10]), Err(Rejected::Length(10)));
        let mut bad = s.encode();
        bad[0] = b'X';
        assert_eq!(Setpoint::decode(&bad), Err(Rejected::Magic));
        let nan = Setpoint {
            q: SVector::repeat(f64::NAN),
            ..s
        };
        assert_eq!(Setpoint::decode(&nan.encode()), Err(Rejected::NonFinite));
    }

    /// An out-of-order datagram (an older sequence number, or a newer one with an older
    /// timestamp) is dropped and the newer setpoint stays held.
    #[test]
    fn an_out_of_order_datagram_is_dropped_and_the_newer_setpoint_held() {
        let mut hold = SetpointHold::new(0.1);
        hold.offer(&setpoint(5, 1.0, 0.5).encode(), 0.0).unwrap();
        let late = hold.offer(&setpoint(4, 0.9, 9.0).encode(), 0.01);
        assert_eq!(
            late,
            Err(Rejected::OutOfOrder {
                sequence: 4,
                last: 5
            })
        );
        let replay = hold.offer(&setpoint(6, 1.0, 9.0).encode(), 0.01);
        assert!(matches!(replay, Err(Rejected::OutOfOrder { .. })));
        assert_eq!(
            hold.tick(0.02).0.unwrap().q,
            SVector::<f64, NV>::repeat(0.5)
        );
        hold.offer(&setpoint(9, 1.5, 0.7).encode(), 0.03).unwrap();
        assert_eq!(
            hold.tick(0.04).0.unwrap().q,
            SVector::<f64, NV>::repeat(0.7)
        );
        let c = hold.counters();
        assert_eq!((c.accepted, c.out_of_order, c.malformed), (2, 2, 0));
    }

    /// A stream that stops is stale after `stale_after`, and its last setpoint stays held
    /// (not extrapolated) until a newer one arrives.
    #[test]
    fn a_stale_stream_holds_its_last_setpoint() {
        let mut hold = SetpointHold::new(0.1);
        assert_eq!(hold.tick(0.0), (None, true));
        hold.offer(&setpoint(1, 0.0, 0.2).encode(), 0.0).unwrap();
        assert!(!hold.tick(0.05).1);
        let (held, stale) = hold.tick(0.5);
        assert!(stale);
        assert_eq!(held.unwrap().q, SVector::<f64, NV>::repeat(0.2));
        hold.offer(&setpoint(2, 0.6, 0.3).encode(), 0.6).unwrap();
        assert!(!hold.tick(0.61).1);
        assert_eq!(hold.counters().stale_ticks, 2);
    }

    #[test]
    fn setpoints_arrive_over_udp() {
        let mut rx = UdpSetpoints::bind("127.0.0.1:0".parse().unwrap(), 0.1).unwrap();
        let tx = UdpSocket::bind("127.0.0.1:0").unwrap();
        let to = rx.local_addr().unwrap();
        tx.send_to(&setpoint(1, 0.0, 0.4).encode(), to).unwrap();
        tx.send_to(&[1, 2, 3], to).unwrap();
        let mut got = None;
        for i in 0..200 {
            if let (Some(s), _) = rx.poll(i as f64 * 1e-3) {
                got = Some(s);
                break;
            }
            std::thread::sleep(std::time::Duration::from_millis(5));
        }
        assert_eq!(got.map(|s| s.q), Some(SVector::<f64, NV>::repeat(0.4)));
    }
}
