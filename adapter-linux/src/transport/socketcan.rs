//! SocketCAN: a raw CAN socket on a Linux interface (`can0`, `vcan0`), with error frames on.
//!
//! The build machines' kernel has no `AF_CAN` (opening fails with errno 97); the HIL script
//! runs this inside the vcan VM (`scripts/hil-vcan`).

use std::io::ErrorKind;
use std::time::{Duration, Instant};

use gmlmpc_core::drive::CanFrame;
use socketcan::{CanSocket, Socket, SocketOptions};

use super::{BusEvent, Received, Transport, TransportError};

/// `CAN_ERR_BUSOFF` of `linux/can/error.h`.
const CAN_ERR_BUSOFF: u32 = 0x0000_0040;

/// Shortest receive timeout set on the socket (`SO_RCVTIMEO` of zero would block forever).
const MIN_WAIT: Duration = Duration::from_micros(1);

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
        Ok(SocketCan {
            socket,
            interface: interface.to_owned(),
        })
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
        match self.socket.write_frame(&f) {
            Ok(()) => Ok(()),
            Err(e)
                if e.kind() == ErrorKind::WouldBlock || e.raw_os_error() == Some(libc::ENOBUFS) =>
            {
                Err(TransportError::TxFull)
            }
            Err(e) => Err(TransportError::Io(e)),
        }
    }

    fn recv_until(&mut self, deadline: Instant) -> Result<Option<Received>, TransportError> {
        loop {
            let now = Instant::now();
            if now >= deadline {
                return Ok(None);
            }
            self.socket
                .set_read_timeout((deadline - now).max(MIN_WAIT))?;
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
                Err(e) if matches!(e.kind(), ErrorKind::WouldBlock | ErrorKind::TimedOut) => {}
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
