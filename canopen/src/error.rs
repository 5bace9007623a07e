//! `DecodeError`: why a CAN frame makes no sense as the CANopen message it was decoded as.

use core::fmt;

/// Why a frame was refused. Small and `Copy`; every decoder of this crate returns it for
/// any byte sequence it cannot interpret, and none of them panics.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum DecodeError {
    /// A 29-bit identifier where CANopen's pre-defined connection set uses 11 bits.
    ExtendedId,
    /// A remote (RTR) frame where a data frame is expected.
    RemoteFrame,
    /// An identifier outside the pre-defined connection set (CiA 301), e.g. 0x100 or 0x780.
    UnassignedId(u16),
    /// The identifier belongs to another function than the one decoded.
    WrongFunction {
        /// The base COB-ID of the expected function (e.g. 0x580 for SDO server → client).
        expected: u16,
        /// The identifier found.
        found: u16,
    },
    /// The right function, but from or to another node.
    WrongNode {
        /// The node expected.
        expected: u8,
        /// The node found in the identifier or payload.
        found: u8,
    },
    /// A data length the message does not have.
    Length {
        /// The length expected (the largest one allowed when several are).
        expected: u8,
        /// The length found.
        found: u8,
    },
    /// A node id outside 1..=127 (0 only addresses every node in an NMT command).
    InvalidNodeId(u8),
    /// An NMT command specifier other than 0x01, 0x02, 0x80, 0x81, 0x82.
    UnknownNmtCommand(u8),
    /// A heartbeat state other than 0x00, 0x04, 0x05, 0x7F.
    UnknownNmtState(u8),
    /// A SYNC counter outside 1..=240 (the other values are reserved, CiA 301).
    SyncCounter(u8),
    /// An SDO command byte with an unknown command specifier or reserved bits set.
    SdoCommand(u8),
    /// A segmented or block SDO transfer, which this expedited-only client does not speak.
    SdoSegmented,
    /// A statusword whose low bits match no state of the CiA 402 power state machine.
    UndefinedStatusword(u16),
    /// A mode of operation (0x6060/0x6061) that this profile subset does not know.
    UnknownMode(i8),
}

impl fmt::Display for DecodeError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match *self {
            DecodeError::ExtendedId => write!(f, "extended 29-bit identifier in CANopen traffic"),
            DecodeError::RemoteFrame => write!(f, "remote (RTR) frame where data was expected"),
            DecodeError::UnassignedId(id) => {
                write!(
                    f,
                    "identifier {id:#05x} is not in the pre-defined connection set"
                )
            }
            DecodeError::WrongFunction { expected, found } => write!(
                f,
                "identifier {found:#05x} does not belong to function {expected:#05x}"
            ),
            DecodeError::WrongNode { expected, found } => {
                write!(f, "frame of node {found}, expected node {expected}")
            }
            DecodeError::Length { expected, found } => {
                write!(f, "data length {found}, expected {expected}")
            }
            DecodeError::InvalidNodeId(n) => write!(f, "node id {n} outside 1..=127"),
            DecodeError::UnknownNmtCommand(c) => write!(f, "unknown NMT command {c:#04x}"),
            DecodeError::UnknownNmtState(s) => write!(f, "unknown NMT state {s:#04x}"),
            DecodeError::SyncCounter(c) => write!(f, "reserved SYNC counter value {c}"),
            DecodeError::SdoCommand(c) => write!(f, "unknown SDO command byte {c:#04x}"),
            DecodeError::SdoSegmented => {
                write!(
                    f,
                    "segmented or block SDO transfer (only expedited is supported)"
                )
            }
            DecodeError::UndefinedStatusword(sw) => {
                write!(f, "statusword {sw:#06x} matches no CiA 402 power state")
            }
            DecodeError::UnknownMode(m) => write!(f, "unknown mode of operation {m}"),
        }
    }
}

impl core::error::Error for DecodeError {}
