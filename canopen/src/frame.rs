//! `CanFrame`: a classic CAN 2.0 frame with no heap and no I/O, implementing
//! [`embedded_can::Frame`].
//!
//! Every encoder in this crate returns one, so that encoding cannot fail; the adapter
//! converts it into its transport's frame type with [`CanFrame::to_frame`], a microcontroller port
//! into its peripheral's. Decoders accept any `embedded_can::Frame`.

use embedded_can::{Frame, Id, StandardId};

use super::DecodeError;

/// A classic CAN frame: an 11- or 29-bit identifier, a data length code 0..=8 and up to eight
/// data bytes, or a remote (RTR) request. Data bytes past the length are always zero, so that
/// `==` compares frames as they appear on the bus.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct CanFrame {
    id: Id,
    remote: bool,
    dlc: u8,
    data: [u8; 8],
}

impl CanFrame {
    /// A data frame with an 11-bit identifier; `data` longer than eight bytes is refused.
    pub fn standard(id: StandardId, data: &[u8]) -> Option<Self> {
        Self::new(id, data)
    }

    /// Copies any `embedded_can::Frame` (a socket's, a peripheral's) into a `CanFrame`;
    /// `None` when it claims more than eight data bytes or a DLC above eight.
    pub fn from_frame(frame: &impl Frame) -> Option<Self> {
        if frame.is_remote_frame() {
            Self::new_remote(frame.id(), frame.dlc())
        } else {
            Self::new(frame.id(), frame.data())
        }
    }

    /// Builds the transport's frame type `F` from this one (`None` only if `F` refuses it).
    pub fn to_frame<F: Frame>(&self) -> Option<F> {
        if self.remote {
            F::new_remote(self.id, usize::from(self.dlc))
        } else {
            F::new(self.id, self.data())
        }
    }

    /// A data frame on a pre-defined CANopen identifier with at most eight bytes, built by the
    /// encoders of this module (their identifiers are below 0x800 and their payloads short).
    pub(crate) fn encoded(cob_id: u16, data: &[u8]) -> Self {
        let mut bytes = [0u8; 8];
        let n = data.len().min(8);
        bytes[..n].copy_from_slice(&data[..n]);
        CanFrame {
            id: Id::Standard(standard_id(cob_id)),
            remote: false,
            dlc: n as u8,
            data: bytes,
        }
    }
}

impl Frame for CanFrame {
    fn new(id: impl Into<Id>, data: &[u8]) -> Option<Self> {
        if data.len() > 8 {
            return None;
        }
        let mut bytes = [0u8; 8];
        bytes[..data.len()].copy_from_slice(data);
        Some(CanFrame {
            id: id.into(),
            remote: false,
            dlc: data.len() as u8,
            data: bytes,
        })
    }

    fn new_remote(id: impl Into<Id>, dlc: usize) -> Option<Self> {
        if dlc > 8 {
            return None;
        }
        Some(CanFrame {
            id: id.into(),
            remote: true,
            dlc: dlc as u8,
            data: [0; 8],
        })
    }

    fn is_extended(&self) -> bool {
        matches!(self.id, Id::Extended(_))
    }

    fn is_remote_frame(&self) -> bool {
        self.remote
    }

    fn id(&self) -> Id {
        self.id
    }

    fn dlc(&self) -> usize {
        usize::from(self.dlc)
    }

    fn data(&self) -> &[u8] {
        if self.remote {
            &[]
        } else {
            &self.data[..usize::from(self.dlc)]
        }
    }
}

/// The 11-bit identifier `raw & 0x7FF` (every pre-defined CANopen COB-ID fits).
pub(crate) const fn standard_id(raw: u16) -> StandardId {
    match StandardId::new(raw & 0x7FF) {
        Some(id) => id,
        None => StandardId::ZERO,
    }
}

/// The 11-bit identifier and the data of a CANopen data frame; refuses extended identifiers,
/// remote frames and (from a foreign `Frame` implementation) more than eight data bytes.
pub(crate) fn standard_data(frame: &impl Frame) -> Result<(u16, &[u8]), DecodeError> {
    let id = match frame.id() {
        Id::Standard(id) => id.as_raw(),
        Id::Extended(_) => return Err(DecodeError::ExtendedId),
    };
    if frame.is_remote_frame() {
        return Err(DecodeError::RemoteFrame);
    }
    let data = frame.data();
    if data.len() > 8 {
        return Err(DecodeError::Length {
            expected: 8,
            found: data.len().min(usize::from(u8::MAX)) as u8,
        });
    }
    Ok((id, data))
}

/// `data` as exactly `N` bytes, or a [`DecodeError::Length`].
pub(crate) fn exact<const N: usize>(data: &[u8]) -> Result<[u8; N], DecodeError> {
    data.try_into().map_err(|_| DecodeError::Length {
        expected: N as u8,
        found: data.len() as u8,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use embedded_can::ExtendedId;

    #[test]
    fn data_frame_keeps_id_and_bytes() {
        let f = CanFrame::standard(standard_id(0x605), &[1, 2, 3]).unwrap();
        assert_eq!(f.id(), Id::Standard(standard_id(0x605)));
        assert_eq!(f.data(), &[1, 2, 3]);
        assert_eq!(f.dlc(), 3);
        assert!(f.is_standard() && f.is_data_frame());
        assert!(CanFrame::standard(standard_id(1), &[0; 9]).is_none());
    }

    #[test]
    fn remote_and_extended_frames_are_refused_by_decoders() {
        let rtr = CanFrame::new_remote(standard_id(0x705), 1).unwrap();
        assert_eq!(rtr.data(), &[] as &[u8]);
        assert_eq!(standard_data(&rtr), Err(DecodeError::RemoteFrame));
        let ext = CanFrame::new(ExtendedId::new(0x705).unwrap(), &[0]).unwrap();
        assert_eq!(standard_data(&ext), Err(DecodeError::ExtendedId));
        assert!(CanFrame::new_remote(standard_id(1), 9).is_none());
    }

    #[test]
    fn round_trips_through_the_trait() {
        let f = CanFrame::encoded(0x185, &[9, 8, 7, 6, 5, 4, 3, 2]);
        let g: CanFrame = f.to_frame().unwrap();
        assert_eq!(CanFrame::from_frame(&g), Some(f));
        let r = CanFrame::new_remote(standard_id(0x185), 6).unwrap();
        assert_eq!(CanFrame::from_frame(&r), Some(r));
    }

    #[test]
    fn exact_length_is_checked() {
        assert_eq!(exact::<2>(&[1, 2]), Ok([1, 2]));
        assert_eq!(
            exact::<2>(&[1]),
            Err(DecodeError::Length {
                expected: 2,
                found: 1
            })
        );
    }
}
