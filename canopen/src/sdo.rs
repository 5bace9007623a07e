//! Expedited SDO transfers (CiA 301): reading (upload) and writing (download) one object of up to
//! four bytes, and aborting.
//!
//! Every SDO frame has eight bytes: a command byte, the index (little-endian), the sub-index and
//! four data bytes. The client (the master) sends on 0x600 + node, the server (the drive) answers
//! on 0x580 + node. Command bytes, from the CiA 301 SDO protocol tables:
//!
//! | message | command byte | data |
//! |---|---|---|
//! | initiate download request, expedited, size indicated | `0x23` / `0x27` / `0x2B` / `0x2F` (4 / 3 / 2 / 1 bytes) | value, little-endian |
//! | initiate download response | `0x60` | zero |
//! | initiate upload request | `0x40` | zero |
//! | initiate upload response, expedited, size indicated | `0x43` / `0x47` / `0x4B` / `0x4F` (4 / 3 / 2 / 1 bytes) | value |
//! | initiate upload response, expedited, size not indicated | `0x42` | four bytes |
//! | abort transfer (either direction) | `0x80` | abort code, U32 |
//!
//! Segmented and block transfers are refused with [`DecodeError::SdoSegmented`]: every object
//! this master touches fits in four bytes.

use core::fmt;

use embedded_can::Frame;

use super::DecodeError;
use super::cob_id::{Function, NodeId, expect_node, node_of};
use super::frame::{CanFrame, exact};
use super::od::Object;

/// The value of an expedited transfer: one to four bytes, little-endian.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct Expedited {
    len: u8,
    bytes: [u8; 4],
}

macro_rules! expedited_int {
    ($from:ident, $to:ident, $t:ty, $n:literal) => {
        #[doc = concat!("A `", stringify!($t), "` value (", stringify!($n), " byte(s)).")]
        pub const fn $from(v: $t) -> Self {
            let le = v.to_le_bytes();
            let mut bytes = [0u8; 4];
            let mut i = 0;
            while i < $n {
                bytes[i] = le[i];
                i += 1;
            }
            Expedited { len: $n, bytes }
        }

        #[doc = concat!("The value as a `", stringify!($t), "`; [`SdoError::SizeMismatch`] unless it has ",
                        stringify!($n), " byte(s).")]
        pub fn $to(&self) -> Result<$t, SdoError> {
            let b: [u8; $n] = self.as_bytes().try_into().map_err(|_| SdoError::SizeMismatch {
                expected: $n,
                found: self.len,
            })?;
            Ok(<$t>::from_le_bytes(b))
        }
    };
}

impl Expedited {
    /// One to four raw bytes; `None` otherwise.
    pub fn new(data: &[u8]) -> Option<Self> {
        if data.is_empty() || data.len() > 4 {
            return None;
        }
        let mut bytes = [0u8; 4];
        bytes[..data.len()].copy_from_slice(data);
        Some(Expedited {
            len: data.len() as u8,
            bytes,
        })
    }

    /// The bytes, little-endian.
    pub fn as_bytes(&self) -> &[u8] {
        &self.bytes[..usize::from(self.len)]
    }

    expedited_int!(from_u8, to_u8, u8, 1);
    expedited_int!(from_i8, to_i8, i8, 1);
    expedited_int!(from_u16, to_u16, u16, 2);
    expedited_int!(from_i16, to_i16, i16, 2);
    expedited_int!(from_u32, to_u32, u32, 4);
    expedited_int!(from_i32, to_i32, i32, 4);
}

/// An SDO abort code (CiA 301, table of SDO abort codes).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct AbortCode(pub u32);

impl AbortCode {
    /// Toggle bit not alternated.
    pub const TOGGLE_BIT: AbortCode = AbortCode(0x0503_0000);
    /// SDO protocol timed out.
    pub const TIMEOUT: AbortCode = AbortCode(0x0504_0000);
    /// Client/server command specifier not valid or unknown.
    pub const COMMAND_SPECIFIER: AbortCode = AbortCode(0x0504_0001);
    /// Unsupported access to an object.
    pub const UNSUPPORTED_ACCESS: AbortCode = AbortCode(0x0601_0000);
    /// Attempt to read a write-only object.
    pub const WRITE_ONLY: AbortCode = AbortCode(0x0601_0001);
    /// Attempt to write a read-only object.
    pub const READ_ONLY: AbortCode = AbortCode(0x0601_0002);
    /// Object does not exist in the object dictionary.
    pub const NO_OBJECT: AbortCode = AbortCode(0x0602_0000);
    /// Object cannot be mapped to the PDO.
    pub const NOT_MAPPABLE: AbortCode = AbortCode(0x0604_0041);
    /// The number and length of the objects to be mapped would exceed the PDO length.
    pub const PDO_LENGTH: AbortCode = AbortCode(0x0604_0042);
    /// General parameter incompatibility.
    pub const PARAMETER_INCOMPATIBLE: AbortCode = AbortCode(0x0604_0043);
    /// Access failed due to a hardware error.
    pub const HARDWARE_ERROR: AbortCode = AbortCode(0x0606_0000);
    /// Data type does not match, length of service parameter does not match.
    pub const LENGTH_MISMATCH: AbortCode = AbortCode(0x0607_0010);
    /// Sub-index does not exist.
    pub const NO_SUBINDEX: AbortCode = AbortCode(0x0609_0011);
    /// Invalid value for parameter (download only).
    pub const INVALID_VALUE: AbortCode = AbortCode(0x0609_0030);
    /// Value of parameter written too high.
    pub const VALUE_TOO_HIGH: AbortCode = AbortCode(0x0609_0031);
    /// Value of parameter written too low.
    pub const VALUE_TOO_LOW: AbortCode = AbortCode(0x0609_0032);
    /// General error.
    pub const GENERAL: AbortCode = AbortCode(0x0800_0000);
    /// Data cannot be transferred or stored to the application.
    pub const NOT_STORED: AbortCode = AbortCode(0x0800_0020);
    /// Data cannot be transferred or stored because of the present device state.
    pub const DEVICE_STATE: AbortCode = AbortCode(0x0800_0022);

    /// The meaning of a code listed above; `None` for other (e.g. manufacturer) codes.
    pub const fn description(self) -> Option<&'static str> {
        Some(match self.0 {
            0x0503_0000 => "toggle bit not alternated",
            0x0504_0000 => "SDO protocol timed out",
            0x0504_0001 => "command specifier not valid or unknown",
            0x0601_0000 => "unsupported access to an object",
            0x0601_0001 => "attempt to read a write-only object",
            0x0601_0002 => "attempt to write a read-only object",
            0x0602_0000 => "object does not exist",
            0x0604_0041 => "object cannot be mapped to the PDO",
            0x0604_0042 => "mapped objects would exceed the PDO length",
            0x0604_0043 => "general parameter incompatibility",
            0x0606_0000 => "access failed due to a hardware error",
            0x0607_0010 => "data type or length does not match",
            0x0609_0011 => "sub-index does not exist",
            0x0609_0030 => "invalid value for parameter",
            0x0609_0031 => "value of parameter too high",
            0x0609_0032 => "value of parameter too low",
            0x0800_0000 => "general error",
            0x0800_0020 => "data cannot be transferred or stored",
            0x0800_0022 => "data cannot be transferred or stored in the present device state",
            _ => return None,
        })
    }
}

impl fmt::Display for AbortCode {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self.description() {
            Some(d) => write!(f, "{:#010x} ({d})", self.0),
            None => write!(f, "{:#010x}", self.0),
        }
    }
}

/// A request of the SDO client (master → drive, 0x600 + node).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum SdoRequest {
    /// Initiate upload: read `object`.
    Upload(Object),
    /// Initiate expedited download: write the value to `object`.
    Download(Object, Expedited),
    /// Abort the transfer on `object`.
    Abort(Object, AbortCode),
}

/// A response of the SDO server (drive → master, 0x580 + node).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum SdoResponse {
    /// Expedited upload response: the value of `object`.
    Upload(Object, Expedited),
    /// Download response: `object` was written.
    Download(Object),
    /// The server aborted the transfer on `object`.
    Abort(Object, AbortCode),
}

/// Why an SDO exchange failed although its frame decoded.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum SdoError {
    /// The frame itself made no sense.
    Decode(DecodeError),
    /// The drive aborted the transfer.
    Aborted {
        /// The object named in the abort frame.
        object: Object,
        /// Why.
        code: AbortCode,
    },
    /// The response is about another object than the request.
    WrongObject {
        /// The object requested.
        expected: Object,
        /// The object answered.
        found: Object,
    },
    /// An upload response to a download request or vice versa.
    UnexpectedResponse,
    /// The value has another size than its data type.
    SizeMismatch {
        /// Bytes of the data type.
        expected: u8,
        /// Bytes transferred.
        found: u8,
    },
}

impl From<DecodeError> for SdoError {
    fn from(e: DecodeError) -> Self {
        SdoError::Decode(e)
    }
}

impl fmt::Display for SdoError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            SdoError::Decode(e) => write!(f, "malformed SDO frame: {e}"),
            SdoError::Aborted { object, code } => write!(
                f,
                "SDO transfer of {:#06x}:{} aborted with code {code}",
                object.index, object.subindex
            ),
            SdoError::WrongObject { expected, found } => write!(
                f,
                "SDO response for {:#06x}:{}, expected {:#06x}:{}",
                found.index, found.subindex, expected.index, expected.subindex
            ),
            SdoError::UnexpectedResponse => {
                write!(
                    f,
                    "SDO response of the other direction (upload vs download)"
                )
            }
            SdoError::SizeMismatch { expected, found } => {
                write!(f, "SDO value of {found} byte(s), expected {expected}")
            }
        }
    }
}

impl core::error::Error for SdoError {}

/// Command specifiers (bits 5–7 of the command byte).
const CS_DOWNLOAD: u8 = 1;
const CS_UPLOAD: u8 = 2;
const CS_DOWNLOAD_RESPONSE: u8 = 3;
const CS_ABORT: u8 = 4;

fn frame_bytes(command: u8, object: Object, data: [u8; 4]) -> [u8; 8] {
    let [lo, hi] = object.index.to_le_bytes();
    [
        command,
        lo,
        hi,
        object.subindex,
        data[0],
        data[1],
        data[2],
        data[3],
    ]
}

/// Command byte of an expedited transfer with indicated size: `cs`, `n = 4 - len`, `e = s = 1`.
fn expedited_command(cs: u8, value: &Expedited) -> u8 {
    (cs << 5) | ((4 - value.len) << 2) | 0b11
}

/// The value of an expedited initiate frame whose command byte is `command` (bit 4 reserved).
fn expedited_value(command: u8, data: [u8; 4]) -> Result<Expedited, DecodeError> {
    let (reserved, n, e, s) = (command & 0x10, (command >> 2) & 3, command & 2, command & 1);
    if e == 0 {
        return Err(DecodeError::SdoSegmented);
    }
    if reserved != 0 || (s == 0 && n != 0) {
        return Err(DecodeError::SdoCommand(command));
    }
    let len = if s == 1 { 4 - n } else { 4 };
    let mut bytes = [0u8; 4];
    bytes[..usize::from(len)].copy_from_slice(&data[..usize::from(len)]);
    Ok(Expedited { len, bytes })
}

/// Splits an SDO payload into command byte, object and data, after the length check.
fn split(data: &[u8]) -> Result<(u8, Object, [u8; 4]), DecodeError> {
    let b = exact::<8>(data)?;
    Ok((
        b[0],
        Object::new(u16::from_le_bytes([b[1], b[2]]), b[3]),
        [b[4], b[5], b[6], b[7]],
    ))
}

/// `Ok` when the low five bits of a command byte (unused there) are zero.
fn no_flags(command: u8) -> Result<(), DecodeError> {
    if command & 0x1F == 0 {
        Ok(())
    } else {
        Err(DecodeError::SdoCommand(command))
    }
}

/// The codec of one SDO direction, `$t` on `$function` (COB-ID `$cob` + node), whose frames go
/// `$prep` the node and are read by `$reader`: its message with a value (`$value`, command
/// specifier `$value_cs`), its message without (`$empty`, `$empty_cs`) and `Abort`; the
/// specifiers `$segmented` of the direction's segmented and block transfers are refused.
macro_rules! sdo_direction {
    (
        $t:ident on $function:ident = $cob:literal, $noun:literal $prep:literal, $reader:literal,
        $value:ident = $value_cs:ident, $empty:ident = $empty_cs:ident, segmented = $segmented:pat
    ) => {
        impl $t {
            #[doc = concat!("The frame ", $prep, " `node` on ", $cob, " + node.")]
            pub fn encode(&self, node: NodeId) -> CanFrame {
                let bytes = match *self {
                    $t::$value(o, v) => frame_bytes(expedited_command($value_cs, &v), o, v.bytes),
                    $t::$empty(o) => frame_bytes($empty_cs << 5, o, [0; 4]),
                    $t::Abort(o, c) => frame_bytes(CS_ABORT << 5, o, c.0.to_le_bytes()),
                };
                CanFrame::encoded(Function::$function.cob_id(node), &bytes)
            }

            #[doc = concat!("Decodes a ", $noun, " ", $prep, " `node` (", $reader, ").")]
            pub fn decode(node: NodeId, frame: &impl Frame) -> Result<Self, DecodeError> {
                Self::from_payload(expect_node(frame, Function::$function, node)?)
            }

            #[doc = concat!("Decodes a ", $noun, " of any node (what a bus monitor shows).")]
            pub fn decode_any(frame: &impl Frame) -> Result<(NodeId, Self), DecodeError> {
                let (node, data) = node_of(frame, Function::$function)?;
                Ok((node, Self::from_payload(data)?))
            }

            fn from_payload(data: &[u8]) -> Result<Self, DecodeError> {
                let (command, object, value) = split(data)?;
                match command >> 5 {
                    $value_cs => Ok($t::$value(object, expedited_value(command, value)?)),
                    $empty_cs => no_flags(command).map(|()| $t::$empty(object)),
                    CS_ABORT => no_flags(command)
                        .map(|()| $t::Abort(object, AbortCode(u32::from_le_bytes(value)))),
                    $segmented => Err(DecodeError::SdoSegmented),
                    _ => Err(DecodeError::SdoCommand(command)),
                }
            }
        }
    };
}

// The segmented and block specifiers refused: requests 0 download segment, 3 upload segment,
// 5 block upload, 6 block download; responses 0 upload segment, 1 download segment, 5 block
// download, 6 block upload.
sdo_direction!(SdoRequest on SdoRx = "0x600", "request" "to", "what a virtual drive answers",
    Download = CS_DOWNLOAD, Upload = CS_UPLOAD, segmented = 0 | 3 | 5 | 6);
sdo_direction!(SdoResponse on SdoTx = "0x580", "response" "from", "what the master waits for",
    Upload = CS_UPLOAD, Download = CS_DOWNLOAD_RESPONSE, segmented = 0 | 1 | 5 | 6);

impl SdoResponse {
    /// The value of an upload of `object`, or why there is none.
    pub fn upload_value(self, object: Object) -> Result<Expedited, SdoError> {
        self.answer(object, |r| match r {
            SdoResponse::Upload(_, v) => Some(v),
            _ => None,
        })
    }

    /// `Ok` if this confirms a download to `object`.
    pub fn download_ack(self, object: Object) -> Result<(), SdoError> {
        self.answer(object, |r| {
            matches!(r, SdoResponse::Download(_)).then_some(())
        })
    }

    /// What `pick` takes from this response to a transfer on `object`: an abort, a response
    /// on another object, or one of the other kind (`pick` gives `None`) is the error.
    fn answer<T>(
        self,
        object: Object,
        pick: impl Fn(SdoResponse) -> Option<T>,
    ) -> Result<T, SdoError> {
        match self {
            SdoResponse::Abort(object, code) => Err(SdoError::Aborted { object, code }),
            SdoResponse::Upload(found, _) | SdoResponse::Download(found) if found != object => {
                Err(SdoError::WrongObject {
                    expected: object,
                    found,
                })
            }
            r => pick(r).ok_or(SdoError::UnexpectedResponse),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::super::od;
    use super::*;

    fn node(n: u8) -> NodeId {
        NodeId::new(n).unwrap()
    }

    fn raw(f: &CanFrame) -> (u16, &[u8]) {
        match f.id() {
            embedded_can::Id::Standard(id) => (id.as_raw(), f.data()),
            embedded_can::Id::Extended(_) => panic!("extended id"),
        }
    }

    #[test]
    fn download_requests_are_byte_exact() {
        // CiA 301 SDO initiate download, expedited, size indicated (ccs=1, e=1, s=1, n=4-len).
        // 0x6060 sub 0 := 10 (I8) to node 5 → 0x605 [0x2F, 0x60, 0x60, 0x00, 0x0A, 0, 0, 0].
        let r = SdoRequest::Download(od::MODES_OF_OPERATION, Expedited::from_i8(10));
        let f = r.encode(node(5));
        assert_eq!(
            raw(&f),
            (0x605, &[0x2F, 0x60, 0x60, 0x00, 0x0A, 0, 0, 0][..])
        );
        assert_eq!(SdoRequest::decode(node(5), &f), Ok(r));
        // 0x6040 := 0x000F (U16) to node 1 → 0x601 [0x2B, 0x40, 0x60, 0x00, 0x0F, 0x00, 0, 0].
        let r = SdoRequest::Download(od::CONTROLWORD, Expedited::from_u16(0x000F));
        assert_eq!(
            raw(&r.encode(node(1))),
            (0x601, &[0x2B, 0x40, 0x60, 0x00, 0x0F, 0x00, 0, 0][..])
        );
        // 0x1017 := 100 ms (U16) → [0x2B, 0x17, 0x10, 0x00, 0x64, 0x00, 0, 0].
        let r = SdoRequest::Download(od::PRODUCER_HEARTBEAT_TIME, Expedited::from_u16(100));
        assert_eq!(
            r.encode(node(5)).data(),
            &[0x2B, 0x17, 0x10, 0x00, 0x64, 0x00, 0, 0]
        );
        // 0x1600 sub 1 := 0x6040_0010 (U32) → [0x23, 0x00, 0x16, 0x01, 0x10, 0x00, 0x40, 0x60].
        let r = SdoRequest::Download(Object::new(0x1600, 1), Expedited::from_u32(0x6040_0010));
        assert_eq!(
            r.encode(node(5)).data(),
            &[0x23, 0x00, 0x16, 0x01, 0x10, 0x00, 0x40, 0x60]
        );
        // Three bytes: n = 1 → 0x27.
        let r = SdoRequest::Download(Object::new(0x2000, 3), Expedited::new(&[1, 2, 3]).unwrap());
        assert_eq!(
            r.encode(node(5)).data(),
            &[0x27, 0x00, 0x20, 0x03, 1, 2, 3, 0]
        );
        assert_eq!(SdoRequest::decode(node(5), &r.encode(node(5))), Ok(r));
    }

    #[test]
    fn upload_request_and_responses_are_byte_exact() {
        // CiA 301 initiate upload request (ccs=2): 0x605 [0x40, 0x41, 0x60, 0x00, 0, 0, 0, 0].
        let r = SdoRequest::Upload(od::STATUSWORD);
        let f = r.encode(node(5));
        assert_eq!(raw(&f), (0x605, &[0x40, 0x41, 0x60, 0x00, 0, 0, 0, 0][..]));
        assert_eq!(SdoRequest::decode(node(5), &f), Ok(r));
        // Initiate upload response (scs=2, e=1, s=1, n=2): statusword 0x0237 from node 5 →
        // 0x585 [0x4B, 0x41, 0x60, 0x00, 0x37, 0x02, 0, 0].
        let resp = SdoResponse::Upload(od::STATUSWORD, Expedited::from_u16(0x0237));
        let f = resp.encode(node(5));
        assert_eq!(
            raw(&f),
            (0x585, &[0x4B, 0x41, 0x60, 0x00, 0x37, 0x02, 0, 0][..])
        );
        assert_eq!(SdoResponse::decode(node(5), &f), Ok(resp));
        assert_eq!(
            SdoResponse::decode(node(5), &f)
                .unwrap()
                .upload_value(od::STATUSWORD)
                .and_then(|v| v.to_u16()),
            Ok(0x0237)
        );
        // 0x6076 rated torque 1500 mN·m (U32) → [0x43, 0x76, 0x60, 0x00, 0xDC, 0x05, 0, 0].
        let resp = SdoResponse::Upload(od::MOTOR_RATED_TORQUE, Expedited::from_u32(1500));
        assert_eq!(
            resp.encode(node(5)).data(),
            &[0x43, 0x76, 0x60, 0x00, 0xDC, 0x05, 0, 0]
        );
        // 0x6061 mode display 10 (I8) → [0x4F, 0x61, 0x60, 0x00, 0x0A, 0, 0, 0].
        let resp = SdoResponse::Upload(od::MODES_OF_OPERATION_DISPLAY, Expedited::from_i8(10));
        assert_eq!(
            resp.encode(node(5)).data(),
            &[0x4F, 0x61, 0x60, 0x00, 0x0A, 0, 0, 0]
        );
        // Size not indicated (0x42): four bytes.
        let f = CanFrame::encoded(0x585, &[0x42, 0x64, 0x60, 0x00, 1, 2, 3, 4]);
        assert_eq!(
            SdoResponse::decode(node(5), &f),
            Ok(SdoResponse::Upload(
                od::POSITION_ACTUAL,
                Expedited::from_i32(0x0403_0201)
            ))
        );
    }

    #[test]
    fn download_response_and_aborts_are_byte_exact() {
        // CiA 301 initiate download response (scs=3): 0x585 [0x60, 0x60, 0x60, 0x00, 0, 0, 0, 0].
        let resp = SdoResponse::Download(od::MODES_OF_OPERATION);
        let f = resp.encode(node(5));
        assert_eq!(raw(&f), (0x585, &[0x60, 0x60, 0x60, 0x00, 0, 0, 0, 0][..]));
        assert_eq!(SdoResponse::decode(node(5), &f), Ok(resp));
        assert_eq!(resp.download_ack(od::MODES_OF_OPERATION), Ok(()));
        // Abort SDO transfer (cs=4) with 0x0602_0000 "object does not exist" on 0x6060:
        // [0x80, 0x60, 0x60, 0x00, 0x00, 0x00, 0x02, 0x06].
        let abort = SdoResponse::Abort(od::MODES_OF_OPERATION, AbortCode::NO_OBJECT);
        let f = abort.encode(node(5));
        assert_eq!(f.data(), &[0x80, 0x60, 0x60, 0x00, 0x00, 0x00, 0x02, 0x06]);
        assert_eq!(SdoResponse::decode(node(5), &f), Ok(abort));
        assert_eq!(
            abort.download_ack(od::MODES_OF_OPERATION),
            Err(SdoError::Aborted {
                object: od::MODES_OF_OPERATION,
                code: AbortCode::NO_OBJECT
            })
        );
        // The client aborts with "SDO protocol timed out" 0x0504_0000.
        let abort = SdoRequest::Abort(od::STATUSWORD, AbortCode::TIMEOUT);
        assert_eq!(
            abort.encode(node(5)).data(),
            &[0x80, 0x41, 0x60, 0x00, 0x00, 0x00, 0x04, 0x05]
        );
        assert_eq!(
            SdoRequest::decode(node(5), &abort.encode(node(5))),
            Ok(abort)
        );
        assert_eq!(
            AbortCode::NO_OBJECT.description(),
            Some("object does not exist")
        );
        assert_eq!(AbortCode(0x1234_5678).description(), None);
    }

    #[test]
    fn responses_are_checked_against_the_request() {
        let up = SdoResponse::Upload(od::STATUSWORD, Expedited::from_u16(1));
        assert_eq!(
            up.upload_value(od::CONTROLWORD),
            Err(SdoError::WrongObject {
                expected: od::CONTROLWORD,
                found: od::STATUSWORD
            })
        );
        assert_eq!(
            up.download_ack(od::STATUSWORD),
            Err(SdoError::UnexpectedResponse)
        );
        assert_eq!(
            SdoResponse::Download(od::STATUSWORD).upload_value(od::STATUSWORD),
            Err(SdoError::UnexpectedResponse)
        );
        assert_eq!(
            Expedited::from_u16(1).to_u32(),
            Err(SdoError::SizeMismatch {
                expected: 4,
                found: 2
            })
        );
        assert_eq!(Expedited::from_i16(-2).to_i16(), Ok(-2));
        assert_eq!(Expedited::new(&[]), None);
        assert_eq!(Expedited::new(&[0; 5]), None);
    }

    #[test]
    fn nonsense_is_refused_with_the_reason() {
        let n5 = node(5);
        // Wrong node.
        let f = CanFrame::encoded(0x586, &[0x60, 0x60, 0x60, 0, 0, 0, 0, 0]);
        assert_eq!(
            SdoResponse::decode(n5, &f),
            Err(DecodeError::WrongNode {
                expected: 5,
                found: 6
            })
        );
        let refused: [(&[u8], DecodeError); 6] = [
            // Segmented initiate upload response (e = 0, s = 1: size in data).
            (
                &[0x41, 0x08, 0x10, 0, 20, 0, 0, 0],
                DecodeError::SdoSegmented,
            ),
            // Upload segment response with toggle bit (scs = 0).
            (&[0x10, 0, 0, 0, 0, 0, 0, 0], DecodeError::SdoSegmented),
            // Unknown command specifier 7.
            (&[0xE0, 0, 0, 0, 0, 0, 0, 0], DecodeError::SdoCommand(0xE0)),
            // Reserved bits in a download response.
            (
                &[0x61, 0x60, 0x60, 0, 0, 0, 0, 0],
                DecodeError::SdoCommand(0x61),
            ),
            // e = 1, s = 0 with n != 0 is not a valid combination.
            (
                &[0x46, 0x60, 0x60, 0, 0, 0, 0, 0],
                DecodeError::SdoCommand(0x46),
            ),
            // Short frame.
            (
                &[0x60, 0x60, 0x60, 0],
                DecodeError::Length {
                    expected: 8,
                    found: 4,
                },
            ),
        ];
        for (data, error) in refused {
            let f = CanFrame::encoded(0x585, data);
            assert_eq!(SdoResponse::decode(n5, &f), Err(error), "{data:02x?}");
        }
        // A request is not a response.
        let f = CanFrame::encoded(0x605, &[0x40, 0x41, 0x60, 0, 0, 0, 0, 0]);
        assert!(matches!(
            SdoResponse::decode(n5, &f),
            Err(DecodeError::WrongFunction { .. })
        ));
        // Segmented download request (e = 0) and block download (ccs = 6).
        let f = CanFrame::encoded(0x605, &[0x21, 0x00, 0x20, 0, 9, 0, 0, 0]);
        assert_eq!(SdoRequest::decode(n5, &f), Err(DecodeError::SdoSegmented));
        let f = CanFrame::encoded(0x605, &[0xC0, 0x00, 0x20, 0, 0, 0, 0, 0]);
        assert_eq!(SdoRequest::decode(n5, &f), Err(DecodeError::SdoSegmented));
        assert_eq!(
            SdoRequest::decode_any(&SdoRequest::Upload(od::STATUSWORD).encode(n5)),
            Ok((n5, SdoRequest::Upload(od::STATUSWORD)))
        );
        assert_eq!(
            SdoResponse::decode_any(&SdoResponse::Download(od::STATUSWORD).encode(n5)),
            Ok((n5, SdoResponse::Download(od::STATUSWORD)))
        );
    }
}
