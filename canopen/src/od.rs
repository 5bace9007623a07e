//! Object-dictionary addresses (index, sub-index) the master reads and writes: the CiA 402 drive
//! objects of the profile subset and the CiA 301 communication objects it configures.

use super::cob_id::NodeId;

/// An entry of a device's object dictionary.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct Object {
    /// 16-bit index.
    pub index: u16,
    /// 8-bit sub-index.
    pub subindex: u8,
}

impl Object {
    /// `(index, subindex)`.
    pub const fn new(index: u16, subindex: u8) -> Self {
        Object { index, subindex }
    }
}

/// 0x6040 controlword, U16 (CiA 402).
pub const CONTROLWORD: Object = Object::new(0x6040, 0);
/// 0x6041 statusword, U16.
pub const STATUSWORD: Object = Object::new(0x6041, 0);
/// 0x6060 modes of operation, I8.
pub const MODES_OF_OPERATION: Object = Object::new(0x6060, 0);
/// 0x6061 modes of operation display, I8.
pub const MODES_OF_OPERATION_DISPLAY: Object = Object::new(0x6061, 0);
/// 0x6064 position actual value, I32 (increments).
pub const POSITION_ACTUAL: Object = Object::new(0x6064, 0);
/// 0x606C velocity actual value, I32 (velocity units).
pub const VELOCITY_ACTUAL: Object = Object::new(0x606C, 0);
/// 0x6071 target torque, I16 (per mille of 0x6076).
pub const TARGET_TORQUE: Object = Object::new(0x6071, 0);
/// 0x6072 max torque, U16 (per mille of 0x6076).
pub const MAX_TORQUE: Object = Object::new(0x6072, 0);
/// 0x6076 motor rated torque, U32 (mN·m).
pub const MOTOR_RATED_TORQUE: Object = Object::new(0x6076, 0);
/// 0x6077 torque actual value, I16 (per mille of 0x6076).
pub const TORQUE_ACTUAL: Object = Object::new(0x6077, 0);
/// 0x60B2 torque offset, I16 (per mille).
pub const TORQUE_OFFSET: Object = Object::new(0x60B2, 0);
/// 0x60C2 sub 1: interpolation time period value, U8.
pub const INTERPOLATION_PERIOD_VALUE: Object = Object::new(0x60C2, 1);
/// 0x60C2 sub 2: interpolation time index, I8 (period = value · 10^index s).
pub const INTERPOLATION_PERIOD_INDEX: Object = Object::new(0x60C2, 2);
/// 0x60FF target velocity, I32 (velocity units).
pub const TARGET_VELOCITY: Object = Object::new(0x60FF, 0);

/// 0x1005 COB-ID SYNC, U32 (bit 30: this node produces SYNC).
pub const COB_ID_SYNC: Object = Object::new(0x1005, 0);
/// 0x1006 communication cycle period, U32 (µs).
pub const COMMUNICATION_CYCLE_PERIOD: Object = Object::new(0x1006, 0);
/// 0x1007 synchronous window length, U32 (µs).
pub const SYNCHRONOUS_WINDOW: Object = Object::new(0x1007, 0);
/// 0x1017 producer heartbeat time, U16 (ms, 0 = off).
pub const PRODUCER_HEARTBEAT_TIME: Object = Object::new(0x1017, 0);

/// 0x1016 sub `n` (1..): consumer heartbeat time, U32 = node id in bits 16–23, time (ms) in
/// bits 0–15.
pub const fn consumer_heartbeat_time(n: u8) -> Object {
    Object::new(0x1016, n)
}

/// The value of a 0x1016 entry: watch `node`'s heartbeat with timeout `time_ms`.
pub const fn consumer_heartbeat_value(node: NodeId, time_ms: u16) -> u32 {
    ((node.get() as u32) << 16) | time_ms as u32
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn consumer_heartbeat_entry_packs_node_and_time() {
        // CiA 301 0x1016: bits 16–23 node id, bits 0–15 heartbeat time in ms.
        assert_eq!(
            consumer_heartbeat_value(NodeId::new(5).unwrap(), 100),
            0x0005_0064
        );
        assert_eq!(consumer_heartbeat_time(1), Object::new(0x1016, 1));
    }
}
