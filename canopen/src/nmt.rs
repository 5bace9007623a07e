//! Network management (CiA 301): NMT node-control commands and heartbeat states.
//!
//! An NMT command is `[command, node]` on COB-ID 0x000, node 0 addressing every node. A heartbeat
//! is one byte of NMT state on 0x700 + node, sent every producer time (0x1017, ms).

use embedded_can::Frame;

use super::DecodeError;
use super::cob_id::{Function, NodeId, expect_node, node_of};
use super::frame::{CanFrame, exact, standard_data};

/// An NMT node-control command specifier.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum NmtCommand {
    /// 0x01: start remote node (→ Operational; PDOs flow).
    Start,
    /// 0x02: stop remote node (→ Stopped).
    Stop,
    /// 0x80: enter Pre-operational (SDO only, no PDOs).
    EnterPreOperational,
    /// 0x81: reset node (application and communication).
    ResetNode,
    /// 0x82: reset communication.
    ResetCommunication,
}

impl NmtCommand {
    /// The command specifier byte.
    pub const fn code(self) -> u8 {
        match self {
            NmtCommand::Start => 0x01,
            NmtCommand::Stop => 0x02,
            NmtCommand::EnterPreOperational => 0x80,
            NmtCommand::ResetNode => 0x81,
            NmtCommand::ResetCommunication => 0x82,
        }
    }

    /// The command of a specifier byte.
    pub const fn from_code(code: u8) -> Result<Self, DecodeError> {
        match code {
            0x01 => Ok(NmtCommand::Start),
            0x02 => Ok(NmtCommand::Stop),
            0x80 => Ok(NmtCommand::EnterPreOperational),
            0x81 => Ok(NmtCommand::ResetNode),
            0x82 => Ok(NmtCommand::ResetCommunication),
            other => Err(DecodeError::UnknownNmtCommand(other)),
        }
    }
}

/// An NMT command frame: a command for one node or (with `node: None`) for all of them.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct Nmt {
    /// What to do.
    pub command: NmtCommand,
    /// The addressed node; `None` is node id 0, every node.
    pub node: Option<NodeId>,
}

impl Nmt {
    /// The frame on COB-ID 0x000.
    pub fn encode(&self) -> CanFrame {
        let node = self.node.map_or(0, NodeId::get);
        CanFrame::encoded(0x000, &[self.command.code(), node])
    }

    /// Decodes an NMT command frame.
    pub fn decode(frame: &impl Frame) -> Result<Self, DecodeError> {
        let (id, data) = standard_data(frame)?;
        if id != 0x000 {
            return Err(DecodeError::WrongFunction {
                expected: 0x000,
                found: id,
            });
        }
        let [command, node] = exact::<2>(data)?;
        Ok(Nmt {
            command: NmtCommand::from_code(command)?,
            node: match node {
                0 => None,
                n => Some(NodeId::new(n)?),
            },
        })
    }
}

/// The NMT state a node reports in its heartbeat.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum NmtState {
    /// 0x00: boot-up (the first heartbeat after a reset).
    BootUp,
    /// 0x04: stopped.
    Stopped,
    /// 0x05: operational.
    Operational,
    /// 0x7F: pre-operational.
    PreOperational,
}

impl NmtState {
    /// The state byte.
    pub const fn code(self) -> u8 {
        match self {
            NmtState::BootUp => 0x00,
            NmtState::Stopped => 0x04,
            NmtState::Operational => 0x05,
            NmtState::PreOperational => 0x7F,
        }
    }

    /// The state of a heartbeat byte (bit 7, the node-guarding toggle, must be 0 in a heartbeat).
    pub const fn from_code(code: u8) -> Result<Self, DecodeError> {
        match code {
            0x00 => Ok(NmtState::BootUp),
            0x04 => Ok(NmtState::Stopped),
            0x05 => Ok(NmtState::Operational),
            0x7F => Ok(NmtState::PreOperational),
            other => Err(DecodeError::UnknownNmtState(other)),
        }
    }
}

/// A heartbeat message of one node.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct Heartbeat {
    /// The producer.
    pub node: NodeId,
    /// Its NMT state.
    pub state: NmtState,
}

impl Heartbeat {
    /// The frame on 0x700 + node.
    pub fn encode(&self) -> CanFrame {
        CanFrame::encoded(Function::Heartbeat.cob_id(self.node), &[self.state.code()])
    }

    /// Decodes the heartbeat of any node.
    pub fn decode_any(frame: &impl Frame) -> Result<Self, DecodeError> {
        let (node, data) = node_of(frame, Function::Heartbeat)?;
        Self::from_payload(node, data)
    }

    /// Decodes the heartbeat of `node`, refusing other nodes' with [`DecodeError::WrongNode`].
    pub fn decode(node: NodeId, frame: &impl Frame) -> Result<Self, DecodeError> {
        let data = expect_node(frame, Function::Heartbeat, node)?;
        Self::from_payload(node, data)
    }

    fn from_payload(node: NodeId, data: &[u8]) -> Result<Self, DecodeError> {
        let [state] = exact::<1>(data)?;
        Ok(Heartbeat {
            node,
            state: NmtState::from_code(state)?,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn node(n: u8) -> NodeId {
        NodeId::new(n).unwrap()
    }

    #[test]
    fn nmt_commands_are_command_then_node() {
        // CiA 301 NMT node control: COB-ID 0, byte 0 command specifier, byte 1 node id.
        let start5 = Nmt {
            command: NmtCommand::Start,
            node: Some(node(5)),
        };
        let f = start5.encode();
        assert_eq!(
            f.id(),
            embedded_can::Id::Standard(super::super::frame::standard_id(0))
        );
        assert_eq!(f.data(), &[0x01, 0x05]);
        assert_eq!(Nmt::decode(&f), Ok(start5));
        // Reset communication of all nodes: [0x82, 0x00].
        let all = Nmt {
            command: NmtCommand::ResetCommunication,
            node: None,
        };
        assert_eq!(all.encode().data(), &[0x82, 0x00]);
        assert_eq!(Nmt::decode(&all.encode()), Ok(all));
        for (cmd, code) in [
            (NmtCommand::Stop, 0x02),
            (NmtCommand::EnterPreOperational, 0x80),
            (NmtCommand::ResetNode, 0x81),
        ] {
            assert_eq!(cmd.code(), code);
        }
    }

    #[test]
    fn nmt_decode_refuses_nonsense() {
        let bad = CanFrame::encoded(0, &[0x03, 0x05]);
        assert_eq!(Nmt::decode(&bad), Err(DecodeError::UnknownNmtCommand(0x03)));
        let bad = CanFrame::encoded(0, &[0x01, 0x80]);
        assert_eq!(Nmt::decode(&bad), Err(DecodeError::InvalidNodeId(0x80)));
        let short = CanFrame::encoded(0, &[0x01]);
        assert!(matches!(
            Nmt::decode(&short),
            Err(DecodeError::Length { .. })
        ));
        let other = CanFrame::encoded(0x080, &[0x01, 0x05]);
        assert!(matches!(
            Nmt::decode(&other),
            Err(DecodeError::WrongFunction { .. })
        ));
    }

    #[test]
    fn heartbeat_is_one_state_byte() {
        // CiA 301 heartbeat: 0x700 + node, one byte 0x00 boot-up / 0x04 stopped /
        // 0x05 operational / 0x7F pre-operational.
        for (state, byte) in [
            (NmtState::BootUp, 0x00),
            (NmtState::Stopped, 0x04),
            (NmtState::Operational, 0x05),
            (NmtState::PreOperational, 0x7F),
        ] {
            let hb = Heartbeat {
                node: node(5),
                state,
            };
            let f = hb.encode();
            assert_eq!(
                f.id(),
                embedded_can::Id::Standard(super::super::frame::standard_id(0x705))
            );
            assert_eq!(f.data(), &[byte]);
            assert_eq!(Heartbeat::decode_any(&f), Ok(hb));
            assert_eq!(Heartbeat::decode(node(5), &f), Ok(hb));
        }
        let f = CanFrame::encoded(0x705, &[0x85]);
        assert_eq!(
            Heartbeat::decode_any(&f),
            Err(DecodeError::UnknownNmtState(0x85))
        );
        let f = CanFrame::encoded(0x706, &[0x05]);
        assert_eq!(
            Heartbeat::decode(node(5), &f),
            Err(DecodeError::WrongNode {
                expected: 5,
                found: 6
            })
        );
    }
}
