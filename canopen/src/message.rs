//! `Message`: any frame of the pre-defined connection set, decoded by its identifier, for a
//! bus monitor and for supervision code that reads every frame once.

use embedded_can::Frame;

use super::DecodeError;
use super::cob_id::{CobId, Function, NodeId, PdoNum};
use super::emcy::Emergency;
use super::nmt::{Heartbeat, Nmt};
use super::pdo::{CstSetpoint, CsvSetpoint, PdoMessage, StatusPosition, VelocityTorque};
use super::sdo::{SdoRequest, SdoResponse};
use super::sync::Sync;

/// A decoded frame. The PDOs are read with this master's mapping ([`super::pdo`]); RPDO1 is CST
/// or CSV by its length (4 or 6 bytes).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Message {
    /// NMT command.
    Nmt(Nmt),
    /// SYNC.
    Sync(Sync),
    /// Emergency.
    Emergency(Emergency),
    /// Heartbeat.
    Heartbeat(Heartbeat),
    /// SDO request to a node.
    SdoRequest(NodeId, SdoRequest),
    /// SDO response of a node.
    SdoResponse(NodeId, SdoResponse),
    /// RPDO1 in CST.
    CstSetpoint(NodeId, CstSetpoint),
    /// RPDO1 in CSV.
    CsvSetpoint(NodeId, CsvSetpoint),
    /// TPDO1.
    StatusPosition(NodeId, StatusPosition),
    /// TPDO2.
    VelocityTorque(NodeId, VelocityTorque),
    /// A PDO this master does not map (RPDO2–4, TPDO3–4); its payload is the frame's.
    UnmappedPdo(Function, NodeId),
}

impl Message {
    /// Decodes any frame by its identifier.
    pub fn decode(frame: &impl Frame) -> Result<Self, DecodeError> {
        Ok(match CobId::of_frame(frame)? {
            CobId::Nmt => Message::Nmt(Nmt::decode(frame)?),
            CobId::Sync => Message::Sync(Sync::decode(frame)?),
            CobId::Node(function, node) => match function {
                Function::Emcy => Message::Emergency(Emergency::decode(node, frame)?),
                Function::Heartbeat => Message::Heartbeat(Heartbeat::decode(node, frame)?),
                Function::SdoRx => Message::SdoRequest(node, SdoRequest::decode(node, frame)?),
                Function::SdoTx => Message::SdoResponse(node, SdoResponse::decode(node, frame)?),
                Function::Rpdo(PdoNum::Pdo1)
                    if frame.data().len() == CstSetpoint::MAPPING.len() =>
                {
                    Message::CstSetpoint(node, CstSetpoint::decode(node, frame)?)
                }
                Function::Rpdo(PdoNum::Pdo1) => {
                    Message::CsvSetpoint(node, CsvSetpoint::decode(node, frame)?)
                }
                Function::Tpdo(PdoNum::Pdo1) => {
                    Message::StatusPosition(node, StatusPosition::decode(node, frame)?)
                }
                Function::Tpdo(PdoNum::Pdo2) => {
                    Message::VelocityTorque(node, VelocityTorque::decode(node, frame)?)
                }
                Function::Rpdo(_) | Function::Tpdo(_) => Message::UnmappedPdo(function, node),
            },
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::CanFrame;
    use crate::nmt::NmtState;

    #[test]
    fn every_function_is_dispatched() {
        let n = NodeId::new(3).unwrap();
        let hb = Heartbeat {
            node: n,
            state: NmtState::Operational,
        };
        assert_eq!(Message::decode(&hb.encode()), Ok(Message::Heartbeat(hb)));
        let s = Sync { counter: Some(3) };
        assert_eq!(Message::decode(&s.encode()), Ok(Message::Sync(s)));
        let cst = CstSetpoint {
            controlword: 0x0F,
            target_torque: 5,
        };
        assert_eq!(
            Message::decode(&cst.encode(n)),
            Ok(Message::CstSetpoint(n, cst))
        );
        let csv = CsvSetpoint {
            controlword: 0x0F,
            target_velocity: -5,
        };
        assert_eq!(
            Message::decode(&csv.encode(n)),
            Ok(Message::CsvSetpoint(n, csv))
        );
        let f = CanFrame::encoded(0x383, &[1, 2]);
        assert_eq!(
            Message::decode(&f),
            Ok(Message::UnmappedPdo(Function::Tpdo(PdoNum::Pdo3), n))
        );
        let f = CanFrame::encoded(0x100, &[1, 2]);
        assert_eq!(Message::decode(&f), Err(DecodeError::UnassignedId(0x100)));
    }
}
