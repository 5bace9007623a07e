//! The cyclic process data objects of the master, their mapping tables and their codecs.
//!
//! Every drive runs one receive PDO (set-points, latched at the next SYNC) and two transmit PDOs
//! (feedback, sampled at the SYNC), all of transmission type 1 (cyclic synchronous, every SYNC):
//!
//! | PDO | COB-ID | length | bytes: object |
//! |---|---|---|---|
//! | RPDO1 in CST ([`CstSetpoint`]) | 0x200 + node | 4 | 0–1: controlword 0x6040 U16; 2–3: target torque 0x6071 I16 |
//! | RPDO1 in CSV ([`CsvSetpoint`]) | 0x200 + node | 6 | 0–1: controlword 0x6040 U16; 2–5: target velocity 0x60FF I32 |
//! | TPDO1 ([`StatusPosition`]) | 0x180 + node | 6 | 0–1: statusword 0x6041 U16; 2–5: position actual 0x6064 I32 |
//! | TPDO2 ([`VelocityTorque`]) | 0x280 + node | 6 | 0–3: velocity actual 0x606C I32; 4–5: torque actual 0x6077 I16 |
//!
//! All values little-endian. The same layout is a [`PdoMapping`] table, whose
//! [`configuration`](PdoMapping::configuration) is the list of SDO writes that installs it in a
//! drive, so the codec and the drive's mapping come from one place.

use embedded_can::Frame;

use super::DecodeError;
use super::cob_id::{Function, NodeId, PdoNum, expect_node, node_of};
use super::frame::CanFrame;
use super::od::{self, Object};
use super::sdo::Expedited;

/// Transmission type 1: cyclic synchronous, every SYNC (sub 2 of 0x1400+ / 0x1800+).
pub const SYNCHRONOUS_EVERY_SYNC: u8 = 1;

/// Which way a PDO goes.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Direction {
    /// Receive PDO: master → drive (communication 0x1400+, mapping 0x1600+).
    Receive,
    /// Transmit PDO: drive → master (communication 0x1800+, mapping 0x1A00+).
    Transmit,
}

/// One object mapped into a PDO.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct MappedObject {
    /// The object.
    pub object: Object,
    /// Its size in bits.
    pub bits: u8,
}

impl MappedObject {
    /// The mapping entry written to 0x1600+/0x1A00+ sub n: index · 2¹⁶ + sub-index · 2⁸ + bits.
    pub const fn entry(&self) -> u32 {
        ((self.object.index as u32) << 16) | ((self.object.subindex as u32) << 8) | self.bits as u32
    }
}

/// A PDO's layout: its direction, number, transmission type and mapped objects, in order.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct PdoMapping {
    /// Receive or transmit.
    pub direction: Direction,
    /// Which of the four.
    pub number: PdoNum,
    /// Sub 2 of the communication parameter.
    pub transmission_type: u8,
    /// The mapped objects, first at byte 0.
    pub objects: &'static [MappedObject],
}

impl PdoMapping {
    /// The node-addressed function (and so the COB-ID) of this PDO.
    pub const fn function(&self) -> Function {
        match self.direction {
            Direction::Receive => Function::Rpdo(self.number),
            Direction::Transmit => Function::Tpdo(self.number),
        }
    }

    /// Index of the communication parameter record (0x1400+ or 0x1800+).
    pub const fn communication_index(&self) -> u16 {
        match self.direction {
            Direction::Receive => 0x1400 + self.number.offset(),
            Direction::Transmit => 0x1800 + self.number.offset(),
        }
    }

    /// Index of the mapping parameter record (0x1600+ or 0x1A00+).
    pub const fn mapping_index(&self) -> u16 {
        match self.direction {
            Direction::Receive => 0x1600 + self.number.offset(),
            Direction::Transmit => 0x1A00 + self.number.offset(),
        }
    }

    /// The PDO's data length in bytes.
    pub const fn len(&self) -> usize {
        let mut bits = 0usize;
        let mut i = 0;
        while i < self.objects.len() {
            bits += self.objects[i].bits as usize;
            i += 1;
        }
        bits / 8
    }

    /// `true` if nothing is mapped.
    pub const fn is_empty(&self) -> bool {
        self.objects.is_empty()
    }

    /// The SDO writes that install this mapping in `node`, in order (the CiA 301 procedure):
    /// invalidate the PDO (COB-ID bit 31), set the transmission type, clear the mapping count,
    /// write each entry, set the count, and validate the PDO on its pre-defined COB-ID.
    pub const fn configuration(&'static self, node: NodeId) -> Configuration {
        Configuration {
            mapping: self,
            cob_id: self.function().cob_id(node),
            step: 0,
        }
    }
}

/// The SDO downloads of [`PdoMapping::configuration`], as an allocation-free iterator.
#[derive(Clone, Copy, Debug)]
pub struct Configuration {
    mapping: &'static PdoMapping,
    cob_id: u16,
    step: usize,
}

/// COB-ID entry bit 31: the PDO does not exist / is not valid.
const PDO_INVALID: u32 = 1 << 31;

impl Iterator for Configuration {
    type Item = (Object, Expedited);

    fn next(&mut self) -> Option<Self::Item> {
        let m = self.mapping;
        let n = m.objects.len();
        let (comm, map) = (m.communication_index(), m.mapping_index());
        let item = match self.step {
            0 => (
                Object::new(comm, 1),
                Expedited::from_u32(PDO_INVALID | u32::from(self.cob_id)),
            ),
            1 => (
                Object::new(comm, 2),
                Expedited::from_u8(m.transmission_type),
            ),
            2 => (Object::new(map, 0), Expedited::from_u8(0)),
            s if s < 3 + n => {
                let o = m.objects.get(s - 3)?;
                (
                    Object::new(map, (s - 2) as u8),
                    Expedited::from_u32(o.entry()),
                )
            }
            s if s == 3 + n => (Object::new(map, 0), Expedited::from_u8(n as u8)),
            s if s == 4 + n => (
                Object::new(comm, 1),
                Expedited::from_u32(u32::from(self.cob_id)),
            ),
            _ => return None,
        };
        self.step += 1;
        Some(item)
    }
}

const fn mapped(object: Object, bits: u8) -> MappedObject {
    MappedObject { object, bits }
}

/// RPDO1 for cyclic synchronous torque (mode 10): controlword, target torque.
pub static RPDO1_CST: PdoMapping = PdoMapping {
    direction: Direction::Receive,
    number: PdoNum::Pdo1,
    transmission_type: SYNCHRONOUS_EVERY_SYNC,
    objects: &[mapped(od::CONTROLWORD, 16), mapped(od::TARGET_TORQUE, 16)],
};

/// RPDO1 for cyclic synchronous velocity (mode 9): controlword, target velocity.
pub static RPDO1_CSV: PdoMapping = PdoMapping {
    direction: Direction::Receive,
    number: PdoNum::Pdo1,
    transmission_type: SYNCHRONOUS_EVERY_SYNC,
    objects: &[mapped(od::CONTROLWORD, 16), mapped(od::TARGET_VELOCITY, 32)],
};

/// TPDO1: statusword, position actual value.
pub static TPDO1: PdoMapping = PdoMapping {
    direction: Direction::Transmit,
    number: PdoNum::Pdo1,
    transmission_type: SYNCHRONOUS_EVERY_SYNC,
    objects: &[mapped(od::STATUSWORD, 16), mapped(od::POSITION_ACTUAL, 32)],
};

/// TPDO2: velocity actual value, torque actual value.
pub static TPDO2: PdoMapping = PdoMapping {
    direction: Direction::Transmit,
    number: PdoNum::Pdo2,
    transmission_type: SYNCHRONOUS_EVERY_SYNC,
    objects: &[
        mapped(od::VELOCITY_ACTUAL, 32),
        mapped(od::TORQUE_ACTUAL, 16),
    ],
};

/// A PDO payload with a fixed mapping.
pub trait PdoMessage: Sized {
    /// Its layout (the single source of the COB-ID and the length).
    const MAPPING: &'static PdoMapping;

    /// The payload bytes, `MAPPING.len()` of them at the front of the array.
    fn pack(&self) -> [u8; 8];

    /// The message from exactly `MAPPING.len()` bytes (checked by the caller).
    fn unpack(data: &[u8; 8]) -> Self;

    /// The frame of this message for `node`.
    fn encode(&self, node: NodeId) -> CanFrame {
        let bytes = self.pack();
        CanFrame::encoded(
            Self::MAPPING.function().cob_id(node),
            &bytes[..Self::MAPPING.len()],
        )
    }

    /// Decodes the message of `node`.
    fn decode(node: NodeId, frame: &impl Frame) -> Result<Self, DecodeError> {
        let data = expect_node(frame, Self::MAPPING.function(), node)?;
        Self::from_payload(data)
    }

    /// Decodes the message of any node.
    fn decode_any(frame: &impl Frame) -> Result<(NodeId, Self), DecodeError> {
        let (node, data) = node_of(frame, Self::MAPPING.function())?;
        Ok((node, Self::from_payload(data)?))
    }

    /// The message from a payload of exactly the mapped length.
    fn from_payload(data: &[u8]) -> Result<Self, DecodeError> {
        let len = Self::MAPPING.len();
        if data.len() != len {
            return Err(DecodeError::Length {
                expected: len as u8,
                found: data.len() as u8,
            });
        }
        let mut bytes = [0u8; 8];
        bytes[..len].copy_from_slice(data);
        Ok(Self::unpack(&bytes))
    }
}

fn u16_at(b: &[u8; 8], at: usize) -> u16 {
    u16::from_le_bytes([b[at], b[at + 1]])
}

fn i32_at(b: &[u8; 8], at: usize) -> i32 {
    i32::from_le_bytes([b[at], b[at + 1], b[at + 2], b[at + 3]])
}

fn put(out: &mut [u8; 8], at: usize, bytes: &[u8]) {
    out[at..at + bytes.len()].copy_from_slice(bytes);
}

/// RPDO1 in CST: the controlword and the target torque (per mille of rated torque).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct CstSetpoint {
    /// 0x6040.
    pub controlword: u16,
    /// 0x6071, per mille of 0x6076.
    pub target_torque: i16,
}

impl PdoMessage for CstSetpoint {
    const MAPPING: &'static PdoMapping = &RPDO1_CST;

    fn pack(&self) -> [u8; 8] {
        let mut b = [0u8; 8];
        put(&mut b, 0, &self.controlword.to_le_bytes());
        put(&mut b, 2, &self.target_torque.to_le_bytes());
        b
    }

    fn unpack(b: &[u8; 8]) -> Self {
        CstSetpoint {
            controlword: u16_at(b, 0),
            target_torque: u16_at(b, 2) as i16,
        }
    }
}

/// RPDO1 in CSV: the controlword and the target velocity (velocity units).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct CsvSetpoint {
    /// 0x6040.
    pub controlword: u16,
    /// 0x60FF, velocity units.
    pub target_velocity: i32,
}

impl PdoMessage for CsvSetpoint {
    const MAPPING: &'static PdoMapping = &RPDO1_CSV;

    fn pack(&self) -> [u8; 8] {
        let mut b = [0u8; 8];
        put(&mut b, 0, &self.controlword.to_le_bytes());
        put(&mut b, 2, &self.target_velocity.to_le_bytes());
        b
    }

    fn unpack(b: &[u8; 8]) -> Self {
        CsvSetpoint {
            controlword: u16_at(b, 0),
            target_velocity: i32_at(b, 2),
        }
    }
}

/// TPDO1: the statusword and the position actual value (increments).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct StatusPosition {
    /// 0x6041.
    pub statusword: u16,
    /// 0x6064, increments.
    pub position: i32,
}

impl PdoMessage for StatusPosition {
    const MAPPING: &'static PdoMapping = &TPDO1;

    fn pack(&self) -> [u8; 8] {
        let mut b = [0u8; 8];
        put(&mut b, 0, &self.statusword.to_le_bytes());
        put(&mut b, 2, &self.position.to_le_bytes());
        b
    }

    fn unpack(b: &[u8; 8]) -> Self {
        StatusPosition {
            statusword: u16_at(b, 0),
            position: i32_at(b, 2),
        }
    }
}

/// TPDO2: the velocity actual value (velocity units) and the torque actual value (per mille).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct VelocityTorque {
    /// 0x606C, velocity units.
    pub velocity: i32,
    /// 0x6077, per mille of 0x6076.
    pub torque: i16,
}

impl PdoMessage for VelocityTorque {
    const MAPPING: &'static PdoMapping = &TPDO2;

    fn pack(&self) -> [u8; 8] {
        let mut b = [0u8; 8];
        put(&mut b, 0, &self.velocity.to_le_bytes());
        put(&mut b, 4, &self.torque.to_le_bytes());
        b
    }

    fn unpack(b: &[u8; 8]) -> Self {
        VelocityTorque {
            velocity: i32_at(b, 0),
            torque: u16_at(b, 4) as i16,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn node(n: u8) -> NodeId {
        NodeId::new(n).unwrap()
    }

    fn id(f: &CanFrame) -> u16 {
        match f.id() {
            embedded_can::Id::Standard(id) => id.as_raw(),
            embedded_can::Id::Extended(_) => panic!("extended id"),
        }
    }

    #[test]
    fn pdos_are_byte_exact() {
        // RPDO1 (0x200 + node) in CST: CW 0x000F, target torque −100 ‰ (0xFF9C), little-endian.
        let f = CstSetpoint {
            controlword: 0x000F,
            target_torque: -100,
        }
        .encode(node(5));
        assert_eq!((id(&f), f.data()), (0x205, &[0x0F, 0x00, 0x9C, 0xFF][..]));
        // RPDO1 in CSV: CW 0x000F, target velocity 100 000 (0x000186A0).
        let f = CsvSetpoint {
            controlword: 0x000F,
            target_velocity: 100_000,
        }
        .encode(node(5));
        assert_eq!(
            (id(&f), f.data()),
            (0x205, &[0x0F, 0x00, 0xA0, 0x86, 0x01, 0x00][..])
        );
        // TPDO1 (0x180 + node): SW 0x0637 (operation enabled, remote, target reached),
        // position −2 (0xFFFFFFFE).
        let msg = StatusPosition {
            statusword: 0x0637,
            position: -2,
        };
        let f = msg.encode(node(5));
        assert_eq!(
            (id(&f), f.data()),
            (0x185, &[0x37, 0x06, 0xFE, 0xFF, 0xFF, 0xFF][..])
        );
        assert_eq!(StatusPosition::decode(node(5), &f), Ok(msg));
        // TPDO2 (0x280 + node): velocity 1000 (0x3E8), torque 250 ‰ (0xFA).
        let msg = VelocityTorque {
            velocity: 1000,
            torque: 250,
        };
        let f = msg.encode(node(5));
        assert_eq!(
            (id(&f), f.data()),
            (0x285, &[0xE8, 0x03, 0x00, 0x00, 0xFA, 0x00][..])
        );
        assert_eq!(VelocityTorque::decode_any(&f), Ok((node(5), msg)));
    }

    #[test]
    fn decoders_check_length_and_id() {
        let f = CanFrame::encoded(0x185, &[0x37, 0x06, 0, 0, 0]);
        assert_eq!(
            StatusPosition::decode(node(5), &f),
            Err(DecodeError::Length {
                expected: 6,
                found: 5
            })
        );
        let f = CanFrame::encoded(0x285, &[0; 6]);
        assert!(matches!(
            StatusPosition::decode(node(5), &f),
            Err(DecodeError::WrongFunction { .. })
        ));
        let f = CanFrame::encoded(0x205, &[0; 6]);
        assert!(matches!(
            CstSetpoint::decode(node(5), &f),
            Err(DecodeError::Length { .. })
        ));
        assert!(CsvSetpoint::decode(node(5), &f).is_ok());
    }

    #[test]
    fn mapping_tables_match_the_codecs() {
        // CiA 301 mapping entries: index << 16 | sub << 8 | bit length.
        assert_eq!(RPDO1_CST.objects[0].entry(), 0x6040_0010);
        assert_eq!(RPDO1_CST.objects[1].entry(), 0x6071_0010);
        assert_eq!(RPDO1_CSV.objects[1].entry(), 0x60FF_0020);
        assert_eq!(TPDO1.objects[1].entry(), 0x6064_0020);
        assert_eq!(TPDO2.objects[0].entry(), 0x606C_0020);
        assert_eq!(TPDO2.objects[1].entry(), 0x6077_0010);
        assert_eq!(
            [RPDO1_CST.len(), RPDO1_CSV.len(), TPDO1.len(), TPDO2.len()],
            [4, 6, 6, 6]
        );
        // Byte offsets of the tables equal the codecs': all-ones in one field land exactly on
        // that field's bytes.
        let sp = StatusPosition {
            statusword: 0,
            position: -1,
        }
        .pack();
        assert_eq!(sp[..6], [0, 0, 0xFF, 0xFF, 0xFF, 0xFF]);
        let vt = VelocityTorque {
            velocity: 0,
            torque: -1,
        }
        .pack();
        assert_eq!(vt[..6], [0, 0, 0, 0, 0xFF, 0xFF]);
        assert_eq!(
            (TPDO1.communication_index(), TPDO1.mapping_index()),
            (0x1800, 0x1A00)
        );
        assert_eq!(
            (TPDO2.communication_index(), TPDO2.mapping_index()),
            (0x1801, 0x1A01)
        );
        assert_eq!(
            (RPDO1_CST.communication_index(), RPDO1_CST.mapping_index()),
            (0x1400, 0x1600)
        );
    }

    #[test]
    fn configuration_is_the_cia301_mapping_procedure() {
        let writes: [(Object, Expedited); 7] = {
            let mut it = TPDO2.configuration(node(5));
            let w = core::array::from_fn(|_| it.next().unwrap());
            assert!(it.next().is_none());
            w
        };
        assert_eq!(
            writes,
            [
                (Object::new(0x1801, 1), Expedited::from_u32(0x8000_0285)),
                (Object::new(0x1801, 2), Expedited::from_u8(1)),
                (Object::new(0x1A01, 0), Expedited::from_u8(0)),
                (Object::new(0x1A01, 1), Expedited::from_u32(0x606C_0020)),
                (Object::new(0x1A01, 2), Expedited::from_u32(0x6077_0010)),
                (Object::new(0x1A01, 0), Expedited::from_u8(2)),
                (Object::new(0x1801, 1), Expedited::from_u32(0x0000_0285)),
            ]
        );
        assert_eq!(RPDO1_CSV.configuration(node(1)).count(), 7);
    }
}
