//! Emergency messages (CiA 301): a drive reports an error, or that its errors are cleared.
//!
//! COB-ID 0x080 + node, eight bytes: error code (U16, little-endian), error register (0x1001),
//! five manufacturer-specific bytes. An error code of 0 ("error reset or no error") signals that
//! the drive's errors are cleared. A frame on an EMCY COB-ID that fails to decode is still a
//! drive trying to say something: the caller should treat it as an emergency.

use embedded_can::Frame;

use super::DecodeError;
use super::cob_id::{Function, NodeId, expect_node, node_of};
use super::frame::{CanFrame, exact};

/// The error register 0x1001, one bit per error class (bit 6 is reserved).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct ErrorRegister(pub u8);

impl ErrorRegister {
    /// Bit 0: generic error.
    pub const GENERIC: u8 = 1 << 0;
    /// Bit 1: current.
    pub const CURRENT: u8 = 1 << 1;
    /// Bit 2: voltage.
    pub const VOLTAGE: u8 = 1 << 2;
    /// Bit 3: temperature.
    pub const TEMPERATURE: u8 = 1 << 3;
    /// Bit 4: communication error (overrun, error state).
    pub const COMMUNICATION: u8 = 1 << 4;
    /// Bit 5: device-profile specific.
    pub const PROFILE: u8 = 1 << 5;
    /// Bit 7: manufacturer specific.
    pub const MANUFACTURER: u8 = 1 << 7;

    /// `true` if every bit of `mask` is set.
    pub const fn has(self, mask: u8) -> bool {
        self.0 & mask == mask
    }
}

/// The class of an emergency error code (its high byte, CiA 301 emergency error code table).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum ErrorClass {
    /// 0x00xx: error reset or no error.
    NoError,
    /// 0x10xx: generic error.
    Generic,
    /// 0x2xxx: current.
    Current,
    /// 0x3xxx: voltage.
    Voltage,
    /// 0x4xxx: temperature.
    Temperature,
    /// 0x5xxx: device hardware.
    Hardware,
    /// 0x6xxx: device software.
    Software,
    /// 0x7xxx: additional modules.
    AdditionalModules,
    /// 0x8xxx: monitoring (0x81xx communication, 0x82xx protocol errors such as PDO length).
    Monitoring,
    /// 0x9xxx: external error.
    External,
    /// 0xF0xx: additional functions.
    AdditionalFunctions,
    /// 0xFFxx: device specific.
    DeviceSpecific,
    /// Any code outside the classes above.
    Other,
}

/// One emergency message.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct Emergency {
    /// The producer.
    pub node: NodeId,
    /// The error code; 0 means the errors are cleared.
    pub code: u16,
    /// The error register at the time.
    pub register: ErrorRegister,
    /// Manufacturer-specific bytes.
    pub manufacturer: [u8; 5],
}

impl Emergency {
    /// `true` for code 0: the producer's errors are cleared.
    pub const fn is_cleared(&self) -> bool {
        self.code == 0
    }

    /// The class of the error code.
    pub const fn class(&self) -> ErrorClass {
        match self.code >> 8 {
            0x00 => ErrorClass::NoError,
            0x10 => ErrorClass::Generic,
            0x20..=0x2F => ErrorClass::Current,
            0x30..=0x3F => ErrorClass::Voltage,
            0x40..=0x4F => ErrorClass::Temperature,
            0x50..=0x5F => ErrorClass::Hardware,
            0x60..=0x6F => ErrorClass::Software,
            0x70..=0x7F => ErrorClass::AdditionalModules,
            0x80..=0x8F => ErrorClass::Monitoring,
            0x90..=0x9F => ErrorClass::External,
            0xF0 => ErrorClass::AdditionalFunctions,
            0xFF => ErrorClass::DeviceSpecific,
            _ => ErrorClass::Other,
        }
    }

    /// The frame on 0x080 + node.
    pub fn encode(&self) -> CanFrame {
        let [lo, hi] = self.code.to_le_bytes();
        let m = self.manufacturer;
        CanFrame::encoded(
            Function::Emcy.cob_id(self.node),
            &[lo, hi, self.register.0, m[0], m[1], m[2], m[3], m[4]],
        )
    }

    /// Decodes the emergency message of `node`, refusing other nodes' with
    /// [`DecodeError::WrongNode`].
    pub fn decode(node: NodeId, frame: &impl Frame) -> Result<Self, DecodeError> {
        Self::from_payload(node, expect_node(frame, Function::Emcy, node)?)
    }

    /// Decodes the emergency message of any node.
    pub fn decode_any(frame: &impl Frame) -> Result<Self, DecodeError> {
        let (node, data) = node_of(frame, Function::Emcy)?;
        Self::from_payload(node, data)
    }

    fn from_payload(node: NodeId, data: &[u8]) -> Result<Self, DecodeError> {
        let b = exact::<8>(data)?;
        Ok(Emergency {
            node,
            code: u16::from_le_bytes([b[0], b[1]]),
            register: ErrorRegister(b[2]),
            manufacturer: [b[3], b[4], b[5], b[6], b[7]],
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn emergency_is_code_register_and_manufacturer_bytes() {
        // CiA 301 EMCY from node 5: code 0x2310 (continuous over-current, LE [0x10, 0x23]),
        // register 0x03 (generic + current), manufacturer bytes 1..5 →
        // 0x085 [0x10, 0x23, 0x03, 1, 2, 3, 4, 5].
        let f = CanFrame::encoded(0x085, &[0x10, 0x23, 0x03, 1, 2, 3, 4, 5]);
        let e = Emergency::decode_any(&f).unwrap();
        assert_eq!(e.node.get(), 5);
        assert_eq!(e.code, 0x2310);
        assert!(
            e.register
                .has(ErrorRegister::GENERIC | ErrorRegister::CURRENT)
        );
        assert!(!e.register.has(ErrorRegister::TEMPERATURE));
        assert_eq!(e.manufacturer, [1, 2, 3, 4, 5]);
        assert_eq!(e.class(), ErrorClass::Current);
        assert!(!e.is_cleared());
        assert_eq!(e.encode(), f);
        assert_eq!(
            e.encode().id(),
            embedded_can::Id::Standard(super::super::frame::standard_id(0x085))
        );
    }

    #[test]
    fn code_zero_means_cleared() {
        // "Error reset or no error": code 0x0000, register 0.
        let f = CanFrame::encoded(0x0FF, &[0, 0, 0, 0, 0, 0, 0, 0]);
        let e = Emergency::decode_any(&f).unwrap();
        assert!(e.is_cleared());
        assert_eq!(e.class(), ErrorClass::NoError);
        assert_eq!(e.node.get(), 127);
    }

    #[test]
    fn classes_follow_the_high_byte() {
        let class = |code: u16| {
            Emergency {
                node: NodeId::new(1).unwrap(),
                code,
                register: ErrorRegister(0),
                manufacturer: [0; 5],
            }
            .class()
        };
        assert_eq!(class(0x1000), ErrorClass::Generic);
        assert_eq!(class(0x3210), ErrorClass::Voltage);
        assert_eq!(class(0x4310), ErrorClass::Temperature);
        assert_eq!(class(0x5000), ErrorClass::Hardware);
        assert_eq!(class(0x6100), ErrorClass::Software);
        assert_eq!(class(0x7000), ErrorClass::AdditionalModules);
        assert_eq!(class(0x8130), ErrorClass::Monitoring);
        assert_eq!(class(0x9000), ErrorClass::External);
        assert_eq!(class(0xF000), ErrorClass::AdditionalFunctions);
        assert_eq!(class(0xFF01), ErrorClass::DeviceSpecific);
        assert_eq!(class(0x1100), ErrorClass::Other);
        assert_eq!(class(0xA000), ErrorClass::Other);
    }

    #[test]
    fn malformed_emergencies_are_refused() {
        let f = CanFrame::encoded(0x085, &[0x10, 0x23, 0x03]);
        assert!(matches!(
            Emergency::decode_any(&f),
            Err(DecodeError::Length { .. })
        ));
        let f = CanFrame::encoded(0x086, &[0; 8]);
        assert_eq!(
            Emergency::decode(NodeId::new(5).unwrap(), &f),
            Err(DecodeError::WrongNode {
                expected: 5,
                found: 6
            })
        );
        assert_eq!(
            Emergency::decode(NodeId::new(6).unwrap(), &f).map(|e| e.code),
            Ok(0)
        );
        let f = CanFrame::encoded(0x080, &[0; 8]);
        assert!(matches!(
            Emergency::decode_any(&f),
            Err(DecodeError::WrongFunction { .. })
        ));
    }
}
