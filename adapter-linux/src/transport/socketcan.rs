//! SocketCAN: a raw CAN socket on a Linux interface (`can0`, `vcan0`), with error frames on.
//!
//! The socket is non-blocking: a receive reads at once while frames are queued (one system
//! call per frame) and waits with `ppoll` (nanosecond timeout) only when the queue is empty.
//!
//! The build machines' kernel has no `AF_CAN` (opening fails with errno 97); the HIL script
//! runs this inside the vcan VM (`scripts/hil-vcan`).

use std::io::ErrorKind;
use std::os::fd::AsFd;
use std::time::Instant;

use gmlmpc_canopen::CanFrame;
use nix::poll::{PollFd, PollFlags, ppoll};
use nix::sys::time::TimeSpec;
use socketcan::{CanFilter, CanSocket, Socket, SocketOptions};

use super::{BusEvent, Received, Transport, TransportError};

/// `CAN_ERR_BUSOFF` of `linux/can/error.h`.
const CAN_ERR_BUSOFF: u32 = 0x0000_0040;

/// What the master takes in: NMT, SYNC/EMCY, TPDO1, TPDO2, SDO responses and heartbeats of
/// every node id (so that frames of unknown nodes are still counted), nothing else (a flood of
/// other identifiers stays in the kernel).
pub const MASTER_FILTERS: [(u32, u32); 6] = [
    (0x000, 0x7FF),
    (0x080, 0x780),
    (0x180, 0x780),
    (0x280, 0x780),
    (0x580, 0x780),
    (0x700, 0x780),
];

/// What a drive takes in: NMT, SYNC, RPDO1 and SDO requests.
pub const DRIVE_FILTERS: [(u32, u32); 4] = [
    (0x000, 0x7FF),
    (0x080, 0x7FF),
    (0x200, 0x780),
    (0x600, 0x780),
];

/// How long a send waits for room in a full send buffer before refusing the frame.
const TX_WAIT: std::time::Duration = std::time::Duration::from_millis(1);

/// A raw CAN socket.
pub struct SocketCan {
    socket: CanSocket,
    interface: String,
}

impl SocketCan {
    /// Opens `interface` and subscribes to every error class.
    pub fn open(interface: &str) -> Result<Self, TransportError> {
        let open = |e: std::io::Error| TransportError::Open {
            interface: interface.to_owned(),
            source: e,
        };
        let socket = CanSocket::open(interface).map_err(open)?;
        socket.set_error_filter_accept_all().map_err(open)?;
        socket.set_nonblocking(true).map_err(open)?;
        Ok(SocketCan {
            socket,
            interface: interface.to_owned(),
        })
    }

    /// Accepts only frames whose identifier matches one of `(id, mask)` (`received & mask ==
    /// id & mask`), like a CAN controller's acceptance filter; error frames still arrive.
    pub fn set_filters(&mut self, filters: &[(u32, u32)]) -> Result<(), TransportError> {
        let f: Vec<CanFilter> = filters
            .iter()
            .map(|&(id, mask)| CanFilter::new(id, mask))
            .collect();
        self.socket.set_filters(&f)?;
        Ok(())
    }

    /// The interface name.
    pub fn interface(&self) -> &str {
        &self.interface
    }
}

impl Transport for SocketCan {
    fn send(&mut self, frame: &CanFrame) -> Result<(), TransportError> {
        let f: socketcan::CanFrame = frame.to_frame().ok_or_else(|| {
            TransportError::Io(std::io::Error::new(
                ErrorKind::InvalidInput,
                "frame not representable",
            ))
        })?;
        // A full send buffer gets one wait of up to TX_WAIT for room, then the frame is refused.
        for attempt in 0..2 {
            match self.socket.write_frame(&f) {
                Ok(()) => return Ok(()),
                Err(e)
                    if e.kind() == ErrorKind::WouldBlock
                        || e.raw_os_error() == Some(libc::ENOBUFS) =>
                {
                    if attempt == 0 {
                        let mut fds = [PollFd::new(self.socket.as_fd(), PollFlags::POLLOUT)];
                        let _ = ppoll(&mut fds, Some(TimeSpec::from_duration(TX_WAIT)), None);
                    }
                }
                Err(e) => return Err(TransportError::Io(e)),
            }
        }
        Err(TransportError::TxFull)
    }

    fn recv_until(&mut self, deadline: Instant) -> Result<Option<Received>, TransportError> {
        loop {
            match self.socket.read_frame() {
                Ok(socketcan::CanFrame::Error(e)) => {
                    let bits = e.error_bits();
                    let event = if bits & CAN_ERR_BUSOFF != 0 {
                        BusEvent::BusOff
                    } else {
                        BusEvent::Error(bits)
                    };
                    return Ok(Some(Received::Bus(event)));
                }
                Ok(socketcan::CanFrame::Data(f)) => {
                    if let Some(f) = CanFrame::from_frame(&f) {
                        return Ok(Some(Received::Frame(f)));
                    }
                }
                Ok(socketcan::CanFrame::Remote(f)) => {
                    if let Some(f) = CanFrame::from_frame(&f) {
                        return Ok(Some(Received::Frame(f)));
                    }
                }
                Err(e) if e.kind() == ErrorKind::WouldBlock => {
                    let now = Instant::now();
                    if now >= deadline {
                        return Ok(None);
                    }
                    let mut fds = [PollFd::new(self.socket.as_fd(), PollFlags::POLLIN)];
                    let wait = TimeSpec::from_duration(deadline - now);
                    match ppoll(&mut fds, Some(wait), None) {
                        Ok(_) | Err(nix::errno::Errno::EINTR) => {}
                        Err(e) => return Err(TransportError::Io(e.into())),
                    }
                }
                Err(e) if e.kind() == ErrorKind::Interrupted => {}
                Err(e) => return Err(TransportError::Io(e)),
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// On a kernel without CAN (these machines) or without the interface, opening is one
    /// clear error naming the interface.
    #[test]
    fn opening_a_missing_interface_names_it() {
        match SocketCan::open("nosuchcan9") {
            Ok(_) => panic!("nosuchcan9 should not exist"),
            Err(e) => assert!(
                e.to_string()
                    .starts_with("cannot open CAN interface nosuchcan9")
            ),
        }
    }
}
