//! The pre-defined connection set of CiA 301: which 11-bit identifier carries which message.
//!
//! | function | COB-ID |
//! |---|---|
//! | NMT | 0x000 |
//! | SYNC | 0x080 |
//! | EMCY | 0x080 + node |
//! | TPDO1..4 (drive → master) | 0x180 / 0x280 / 0x380 / 0x480 + node |
//! | RPDO1..4 (master → drive) | 0x200 / 0x300 / 0x400 / 0x500 + node |
//! | SDO server → client | 0x580 + node |
//! | SDO client → server | 0x600 + node |
//! | heartbeat (NMT error control) | 0x700 + node |
//!
//! Node ids are 1..=127. Any other identifier (TIME 0x100, LSS 0x7E4/0x7E5, the gaps) is
//! [`DecodeError::UnassignedId`] here.

use embedded_can::{Frame, StandardId};

use super::DecodeError;
use super::frame::{standard_data, standard_id};

/// A CANopen node id, 1..=127.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub struct NodeId(u8);

impl NodeId {
    /// `Ok` for 1..=127, else [`DecodeError::InvalidNodeId`].
    pub const fn new(id: u8) -> Result<Self, DecodeError> {
        if id >= 1 && id <= 127 {
            Ok(NodeId(id))
        } else {
            Err(DecodeError::InvalidNodeId(id))
        }
    }

    /// The node id as a byte.
    pub const fn get(self) -> u8 {
        self.0
    }
}

/// One of the four PDOs of a direction.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum PdoNum {
    /// PDO 1.
    Pdo1,
    /// PDO 2.
    Pdo2,
    /// PDO 3.
    Pdo3,
    /// PDO 4.
    Pdo4,
}

impl PdoNum {
    /// 0 for PDO 1 … 3 for PDO 4 (the offset of its communication and mapping objects).
    pub const fn offset(self) -> u16 {
        match self {
            PdoNum::Pdo1 => 0,
            PdoNum::Pdo2 => 1,
            PdoNum::Pdo3 => 2,
            PdoNum::Pdo4 => 3,
        }
    }
}

/// A node-addressed function of the pre-defined connection set.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Function {
    /// Emergency message, 0x080 + node.
    Emcy,
    /// Transmit PDO (drive → master), 0x180 + 0x100·n + node.
    Tpdo(PdoNum),
    /// Receive PDO (master → drive), 0x200 + 0x100·n + node.
    Rpdo(PdoNum),
    /// SDO server → client (responses of the drive), 0x580 + node.
    SdoTx,
    /// SDO client → server (requests to the drive), 0x600 + node.
    SdoRx,
    /// Heartbeat / node guarding, 0x700 + node.
    Heartbeat,
}

impl Function {
    /// The base COB-ID, to which the node id is added.
    pub const fn base(self) -> u16 {
        match self {
            Function::Emcy => 0x080,
            Function::Tpdo(n) => 0x180 + 0x100 * n.offset(),
            Function::Rpdo(n) => 0x200 + 0x100 * n.offset(),
            Function::SdoTx => 0x580,
            Function::SdoRx => 0x600,
            Function::Heartbeat => 0x700,
        }
    }

    /// The 11-bit COB-ID of this function for `node`.
    pub const fn cob_id(self, node: NodeId) -> u16 {
        self.base() + node.0 as u16
    }

    /// The same, as an `embedded_can` identifier.
    pub const fn standard_id(self, node: NodeId) -> StandardId {
        standard_id(self.cob_id(node))
    }
}

/// What an identifier of the pre-defined connection set carries.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum CobId {
    /// Network management, 0x000.
    Nmt,
    /// SYNC, 0x080.
    Sync,
    /// A node-addressed function.
    Node(Function, NodeId),
}

impl CobId {
    /// Classifies an 11-bit identifier.
    pub fn classify(id: u16) -> Result<Self, DecodeError> {
        const BASES: [Function; 12] = [
            Function::Emcy,
            Function::Tpdo(PdoNum::Pdo1),
            Function::Rpdo(PdoNum::Pdo1),
            Function::Tpdo(PdoNum::Pdo2),
            Function::Rpdo(PdoNum::Pdo2),
            Function::Tpdo(PdoNum::Pdo3),
            Function::Rpdo(PdoNum::Pdo3),
            Function::Tpdo(PdoNum::Pdo4),
            Function::Rpdo(PdoNum::Pdo4),
            Function::SdoTx,
            Function::SdoRx,
            Function::Heartbeat,
        ];
        match id {
            0x000 => return Ok(CobId::Nmt),
            0x080 => return Ok(CobId::Sync),
            _ => {}
        }
        for function in BASES {
            let base = function.base();
            if id > base && id <= base + 127 {
                // `id - base` is in 1..=127, so the node id is valid.
                return NodeId::new((id - base) as u8).map(|n| CobId::Node(function, n));
            }
        }
        Err(DecodeError::UnassignedId(id))
    }

    /// Classifies the identifier of a frame (refusing extended identifiers and remote frames).
    pub fn of_frame(frame: &impl Frame) -> Result<Self, DecodeError> {
        standard_data(frame).and_then(|(id, _)| Self::classify(id))
    }

    /// The 11-bit identifier.
    pub const fn raw(self) -> u16 {
        match self {
            CobId::Nmt => 0x000,
            CobId::Sync => 0x080,
            CobId::Node(f, n) => f.cob_id(n),
        }
    }
}

/// The payload of `frame` if it is a data frame of `function` for `node`, with
/// [`DecodeError::WrongNode`] for the right function of another node and
/// [`DecodeError::WrongFunction`] for anything else.
pub(crate) fn expect_node(
    frame: &impl Frame,
    function: Function,
    node: NodeId,
) -> Result<&[u8], DecodeError> {
    let (id, data) = standard_data(frame)?;
    let base = function.base();
    if id == function.cob_id(node) {
        Ok(data)
    } else if id > base && id <= base + 127 {
        Err(DecodeError::WrongNode {
            expected: node.0,
            found: (id - base) as u8,
        })
    } else {
        Err(DecodeError::WrongFunction {
            expected: base,
            found: id,
        })
    }
}

/// The node addressed by a data frame of `function` (any node), for decoders that serve a bus.
pub(crate) fn node_of(
    frame: &impl Frame,
    function: Function,
) -> Result<(NodeId, &[u8]), DecodeError> {
    let (id, data) = standard_data(frame)?;
    let base = function.base();
    if id > base && id <= base + 127 {
        NodeId::new((id - base) as u8).map(|n| (n, data))
    } else {
        Err(DecodeError::WrongFunction {
            expected: base,
            found: id,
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
    fn node_ids_are_1_to_127() {
        assert_eq!(NodeId::new(0), Err(DecodeError::InvalidNodeId(0)));
        assert_eq!(NodeId::new(128), Err(DecodeError::InvalidNodeId(128)));
        assert_eq!(NodeId::new(127).map(NodeId::get), Ok(127));
    }

    #[test]
    fn cob_ids_of_node_5_follow_the_predefined_connection_set() {
        // CiA 301 pre-defined connection set, node 5.
        let n = node(5);
        assert_eq!(Function::Emcy.cob_id(n), 0x085);
        assert_eq!(Function::Tpdo(PdoNum::Pdo1).cob_id(n), 0x185);
        assert_eq!(Function::Tpdo(PdoNum::Pdo2).cob_id(n), 0x285);
        assert_eq!(Function::Tpdo(PdoNum::Pdo3).cob_id(n), 0x385);
        assert_eq!(Function::Tpdo(PdoNum::Pdo4).cob_id(n), 0x485);
        assert_eq!(Function::Rpdo(PdoNum::Pdo1).cob_id(n), 0x205);
        assert_eq!(Function::Rpdo(PdoNum::Pdo2).cob_id(n), 0x305);
        assert_eq!(Function::Rpdo(PdoNum::Pdo3).cob_id(n), 0x405);
        assert_eq!(Function::Rpdo(PdoNum::Pdo4).cob_id(n), 0x505);
        assert_eq!(Function::SdoTx.cob_id(n), 0x585);
        assert_eq!(Function::SdoRx.cob_id(n), 0x605);
        assert_eq!(Function::Heartbeat.cob_id(n), 0x705);
        assert_eq!(Function::Heartbeat.standard_id(n).as_raw(), 0x705);
    }

    #[test]
    fn classify_inverts_cob_id() {
        assert_eq!(CobId::classify(0x000), Ok(CobId::Nmt));
        assert_eq!(CobId::classify(0x080), Ok(CobId::Sync));
        assert_eq!(
            CobId::classify(0x0FF),
            Ok(CobId::Node(Function::Emcy, node(127)))
        );
        assert_eq!(
            CobId::classify(0x381),
            Ok(CobId::Node(Function::Tpdo(PdoNum::Pdo3), node(1)))
        );
        assert_eq!(
            CobId::classify(0x57F),
            Ok(CobId::Node(Function::Rpdo(PdoNum::Pdo4), node(127)))
        );
        assert_eq!(
            CobId::classify(0x605),
            Ok(CobId::Node(Function::SdoRx, node(5)))
        );
        for id in [
            0x001, 0x07F, 0x100, 0x180, 0x200, 0x580, 0x600, 0x680, 0x700, 0x780, 0x7E5,
        ] {
            assert_eq!(
                CobId::classify(id),
                Err(DecodeError::UnassignedId(id)),
                "{id:#x}"
            );
        }
        for id in 0..0x800u16 {
            if let Ok(c) = CobId::classify(id) {
                assert_eq!(c.raw(), id);
            }
        }
    }

    #[test]
    fn expect_node_tells_wrong_node_from_wrong_function() {
        let f = super::super::CanFrame::encoded(0x586, &[0; 8]);
        assert_eq!(
            expect_node(&f, Function::SdoTx, node(5)),
            Err(DecodeError::WrongNode {
                expected: 5,
                found: 6
            })
        );
        assert_eq!(
            expect_node(&f, Function::Heartbeat, node(6)),
            Err(DecodeError::WrongFunction {
                expected: 0x700,
                found: 0x586
            })
        );
        assert_eq!(expect_node(&f, Function::SdoTx, node(6)), Ok(&[0u8; 8][..]));
        assert_eq!(node_of(&f, Function::SdoTx).map(|(n, _)| n), Ok(node(6)));
    }
}
