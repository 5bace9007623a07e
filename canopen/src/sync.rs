//! SYNC (CiA 301): the frame on COB-ID 0x080 at which every drive latches its received
//! set-points (RPDO transmission types 0–240) and samples the values of its synchronous TPDOs.
//!
//! A SYNC carries no data, or one counter byte 1..=240 when the producer's synchronous counter
//! overflow value (0x1019) is 2..=240; the counter starts at 1 and wraps after the overflow value.

use embedded_can::Frame;

use super::DecodeError;
use super::frame::{CanFrame, standard_data};

/// The SYNC COB-ID (default of 0x1005).
pub const SYNC_COB_ID: u16 = 0x080;

/// One SYNC message.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct Sync {
    /// The counter, 1..=240, if the producer counts.
    pub counter: Option<u8>,
}

impl Sync {
    /// The frame on 0x080: empty, or the counter byte (an out-of-range counter is not sent:
    /// values are clamped into 1..=240).
    pub fn encode(&self) -> CanFrame {
        match self.counter {
            None => CanFrame::encoded(SYNC_COB_ID, &[]),
            Some(c) => CanFrame::encoded(SYNC_COB_ID, &[c.clamp(1, 240)]),
        }
    }

    /// Decodes a SYNC frame.
    pub fn decode(frame: &impl Frame) -> Result<Self, DecodeError> {
        let (id, data) = standard_data(frame)?;
        if id != SYNC_COB_ID {
            return Err(DecodeError::WrongFunction {
                expected: SYNC_COB_ID,
                found: id,
            });
        }
        match *data {
            [] => Ok(Sync { counter: None }),
            [c @ 1..=240] => Ok(Sync { counter: Some(c) }),
            [c] => Err(DecodeError::SyncCounter(c)),
            _ => Err(DecodeError::Length {
                expected: 1,
                found: data.len() as u8,
            }),
        }
    }
}

/// The SYNC producer of the master: the next SYNC frame each period.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct SyncProducer {
    overflow: u8,
    next: u8,
}

impl SyncProducer {
    /// A producer with synchronous counter overflow value `overflow` (0x1019): 0 sends empty
    /// SYNCs; 2..=240 counts 1..=overflow; 1 and 241..=255 are reserved and refused.
    pub const fn new(overflow: u8) -> Result<Self, DecodeError> {
        match overflow {
            0 | 2..=240 => Ok(SyncProducer { overflow, next: 1 }),
            other => Err(DecodeError::SyncCounter(other)),
        }
    }

    /// The next SYNC to send.
    pub fn next_sync(&mut self) -> Sync {
        if self.overflow == 0 {
            return Sync { counter: None };
        }
        let counter = self.next;
        self.next = if counter >= self.overflow {
            1
        } else {
            counter + 1
        };
        Sync {
            counter: Some(counter),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sync_frames_are_empty_or_one_counter_byte() {
        // CiA 301 SYNC: COB-ID 0x080, DLC 0, or DLC 1 with the counter.
        let f = Sync { counter: None }.encode();
        assert_eq!(
            f.id(),
            embedded_can::Id::Standard(super::super::frame::standard_id(0x080))
        );
        assert_eq!(f.data(), &[] as &[u8]);
        assert_eq!(Sync::decode(&f), Ok(Sync { counter: None }));
        let f = Sync { counter: Some(7) }.encode();
        assert_eq!(f.data(), &[7]);
        assert_eq!(Sync::decode(&f), Ok(Sync { counter: Some(7) }));
    }

    #[test]
    fn reserved_counters_and_lengths_are_refused() {
        for c in [0u8, 241, 255] {
            let f = CanFrame::encoded(0x080, &[c]);
            assert_eq!(Sync::decode(&f), Err(DecodeError::SyncCounter(c)));
        }
        let f = CanFrame::encoded(0x080, &[1, 2]);
        assert!(matches!(Sync::decode(&f), Err(DecodeError::Length { .. })));
        let f = CanFrame::encoded(0x081, &[]);
        assert!(matches!(
            Sync::decode(&f),
            Err(DecodeError::WrongFunction { .. })
        ));
    }

    #[test]
    fn producer_counts_and_wraps_at_the_overflow_value() {
        let mut p = SyncProducer::new(3).unwrap();
        let counters: [Option<u8>; 5] = core::array::from_fn(|_| p.next_sync().counter);
        assert_eq!(counters, [Some(1), Some(2), Some(3), Some(1), Some(2)]);
        let mut p = SyncProducer::new(0).unwrap();
        assert_eq!(p.next_sync(), Sync { counter: None });
        assert_eq!(SyncProducer::new(1), Err(DecodeError::SyncCounter(1)));
        assert_eq!(SyncProducer::new(241), Err(DecodeError::SyncCounter(241)));
    }
}
