//! The seam between the master and the wire: a [`Transport`] sends classic CAN frames and
//! receives frames and bus events until a deadline. Two implementations: [`socketcan`] (a
//! SocketCAN raw socket, `can0` or `vcan0`) and [`in_process`] (a bus inside the process, for
//! tests: several endpoints, each frame delivered to every other endpoint, as on a real bus).

pub mod in_process;
pub mod socketcan;

use std::time::Instant;

use gmlmpc_canopen::CanFrame;

/// An error frame's report (SocketCAN's `CAN_ERR_*` classes).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum BusEvent {
    /// The controller went bus-off: it no longer takes part in traffic.
    BusOff,
    /// Any other error frame, with its class bits (`can_id & CAN_ERR_MASK`).
    Error(u32),
}

impl std::fmt::Display for BusEvent {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            BusEvent::BusOff => write!(f, "bus-off"),
            BusEvent::Error(bits) => write!(f, "CAN error frame (class {bits:#x})"),
        }
    }
}

/// What a receive returns.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Received {
    /// A data or remote frame from another node.
    Frame(CanFrame),
    /// An error frame of the interface.
    Bus(BusEvent),
}

/// Why a transport failed.
#[derive(Debug, thiserror::Error)]
pub enum TransportError {
    /// The interface could not be opened or configured.
    #[error("cannot open CAN interface {interface}: {source}")]
    Open {
        /// Its name.
        interface: String,
        /// The OS error.
        source: std::io::Error,
    },
    /// The transmit queue is full (the frame was not sent).
    #[error("CAN transmit queue full")]
    TxFull,
    /// Any other I/O error.
    #[error("CAN I/O error: {0}")]
    Io(#[from] std::io::Error),
}

/// A CAN interface as the master sees it.
pub trait Transport {
    /// Sends one frame; [`TransportError::TxFull`] when the queue is full.
    fn send(&mut self, frame: &CanFrame) -> Result<(), TransportError>;

    /// Waits until `deadline` for the next frame or event; `Ok(None)` once it has passed.
    fn recv_until(&mut self, deadline: Instant) -> Result<Option<Received>, TransportError>;
}
