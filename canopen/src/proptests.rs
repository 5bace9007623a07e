//! Property tests of the whole codec: decode(encode(x)) = x for every encodable message, no
//! decoder panics on any frame (the bounded stand-in for the `fuzz/` target), and the unit
//! conversions round-trip within one increment and saturate monotonically.

use embedded_can::{ExtendedId, Frame, StandardId};
use proptest::prelude::*;

use super::cia402::{
    BringUp, BringUpLimits, Command, PowerState, Statusword, Target, next_controlword,
};
use super::emcy::{Emergency, ErrorRegister};
use super::nmt::{Heartbeat, Nmt, NmtCommand, NmtState};
use super::od::Object;
use super::pdo::{CstSetpoint, CsvSetpoint, PdoMessage, StatusPosition, VelocityTorque};
use super::sdo::{AbortCode, Expedited, SdoRequest, SdoResponse};
use super::sync::Sync;
use super::units::{Axis, JointScaling, ScalingParams};
use super::{CanFrame, CobId, Message, NodeId};

fn node() -> impl Strategy<Value = NodeId> {
    (1u8..=127).prop_map(|n| NodeId::new(n).unwrap())
}

fn object() -> impl Strategy<Value = Object> {
    (any::<u16>(), any::<u8>()).prop_map(|(i, s)| Object::new(i, s))
}

fn expedited() -> impl Strategy<Value = Expedited> {
    prop::collection::vec(any::<u8>(), 1..=4).prop_map(|v| Expedited::new(&v).unwrap())
}

fn nmt_command() -> impl Strategy<Value = NmtCommand> {
    prop_oneof![
        Just(NmtCommand::Start),
        Just(NmtCommand::Stop),
        Just(NmtCommand::EnterPreOperational),
        Just(NmtCommand::ResetNode),
        Just(NmtCommand::ResetCommunication),
    ]
}

fn nmt_state() -> impl Strategy<Value = NmtState> {
    prop_oneof![
        Just(NmtState::BootUp),
        Just(NmtState::Stopped),
        Just(NmtState::Operational),
        Just(NmtState::PreOperational),
    ]
}

fn sdo_request() -> impl Strategy<Value = SdoRequest> {
    prop_oneof![
        object().prop_map(SdoRequest::Upload),
        (object(), expedited()).prop_map(|(o, v)| SdoRequest::Download(o, v)),
        (object(), any::<u32>()).prop_map(|(o, c)| SdoRequest::Abort(o, AbortCode(c))),
    ]
}

fn sdo_response() -> impl Strategy<Value = SdoResponse> {
    prop_oneof![
        (object(), expedited()).prop_map(|(o, v)| SdoResponse::Upload(o, v)),
        object().prop_map(SdoResponse::Download),
        (object(), any::<u32>()).prop_map(|(o, c)| SdoResponse::Abort(o, AbortCode(c))),
    ]
}

/// Any classic CAN frame: standard or extended id, data or remote, 0..=8 bytes.
fn any_frame() -> impl Strategy<Value = CanFrame> {
    (
        any::<bool>(),
        any::<bool>(),
        prop_oneof![
            0u32..(1 << 29),
            // Biased towards the pre-defined connection set, where the decoders do their work.
            (0usize..14, 0u32..=128).prop_map(|(f, n)| {
                const BASES: [u32; 14] = [
                    0x000, 0x080, 0x180, 0x200, 0x280, 0x300, 0x380, 0x400, 0x480, 0x500, 0x580,
                    0x600, 0x700, 0x780,
                ];
                BASES[f] + n
            }),
        ],
        prop::collection::vec(any::<u8>(), 0..=8),
    )
        .prop_map(|(extended, remote, raw, data)| {
            let id: embedded_can::Id = if extended {
                ExtendedId::new(raw).unwrap().into()
            } else {
                StandardId::new((raw & 0x7FF) as u16).unwrap().into()
            };
            if remote {
                CanFrame::new_remote(id, data.len()).unwrap()
            } else {
                CanFrame::new(id, &data).unwrap()
            }
        })
}

/// Runs every decoder of the module on `frame`, for `node`; returns how many accepted it.
fn decode_all(frame: &CanFrame, node: NodeId) -> usize {
    let oks = [
        CobId::of_frame(frame).is_ok(),
        Message::decode(frame).is_ok(),
        Nmt::decode(frame).is_ok(),
        Heartbeat::decode_any(frame).is_ok(),
        Heartbeat::decode(node, frame).is_ok(),
        Sync::decode(frame).is_ok(),
        Emergency::decode_any(frame).is_ok(),
        Emergency::decode(node, frame).is_ok(),
        SdoRequest::decode(node, frame).is_ok(),
        SdoRequest::decode_any(frame).is_ok(),
        SdoResponse::decode(node, frame).is_ok(),
        SdoResponse::decode_any(frame).is_ok(),
        CstSetpoint::decode(node, frame).is_ok(),
        CsvSetpoint::decode_any(frame).is_ok(),
        StatusPosition::decode(node, frame).is_ok(),
        VelocityTorque::decode_any(frame).is_ok(),
    ];
    oks.iter().filter(|&&ok| ok).count()
}

proptest! {
    #[test]
    fn nmt_round_trips(command in nmt_command(), target in prop::option::of(node())) {
        let m = Nmt { command, node: target };
        prop_assert_eq!(Nmt::decode(&m.encode()), Ok(m));
        prop_assert_eq!(Message::decode(&m.encode()), Ok(Message::Nmt(m)));
    }

    #[test]
    fn heartbeat_round_trips(node in node(), state in nmt_state()) {
        let m = Heartbeat { node, state };
        prop_assert_eq!(Heartbeat::decode_any(&m.encode()), Ok(m));
        prop_assert_eq!(Heartbeat::decode(node, &m.encode()), Ok(m));
        prop_assert_eq!(Message::decode(&m.encode()), Ok(Message::Heartbeat(m)));
    }

    #[test]
    fn sync_round_trips(counter in prop::option::of(1u8..=240)) {
        let m = Sync { counter };
        prop_assert_eq!(Sync::decode(&m.encode()), Ok(m));
        prop_assert_eq!(Message::decode(&m.encode()), Ok(Message::Sync(m)));
    }

    #[test]
    fn emergency_round_trips(node in node(), code: u16, register: u8, manufacturer: [u8; 5]) {
        let m = Emergency { node, code, register: ErrorRegister(register), manufacturer };
        prop_assert_eq!(Emergency::decode_any(&m.encode()), Ok(m));
        prop_assert_eq!(Emergency::decode(node, &m.encode()), Ok(m));
        prop_assert_eq!(Message::decode(&m.encode()), Ok(Message::Emergency(m)));
    }

    #[test]
    fn sdo_round_trips(node in node(), req in sdo_request(), resp in sdo_response()) {
        prop_assert_eq!(SdoRequest::decode(node, &req.encode(node)), Ok(req));
        prop_assert_eq!(SdoRequest::decode_any(&req.encode(node)), Ok((node, req)));
        prop_assert_eq!(SdoResponse::decode(node, &resp.encode(node)), Ok(resp));
        prop_assert_eq!(Message::decode(&resp.encode(node)), Ok(Message::SdoResponse(node, resp)));
    }

    #[test]
    fn pdos_round_trip(node in node(), cw: u16, sw: u16, t: i16, v: i32, p: i32) {
        let cst = CstSetpoint { controlword: cw, target_torque: t };
        prop_assert_eq!(CstSetpoint::decode(node, &cst.encode(node)), Ok(cst));
        prop_assert_eq!(Message::decode(&cst.encode(node)), Ok(Message::CstSetpoint(node, cst)));
        let csv = CsvSetpoint { controlword: cw, target_velocity: v };
        prop_assert_eq!(CsvSetpoint::decode(node, &csv.encode(node)), Ok(csv));
        prop_assert_eq!(Message::decode(&csv.encode(node)), Ok(Message::CsvSetpoint(node, csv)));
        let sp = StatusPosition { statusword: sw, position: p };
        prop_assert_eq!(StatusPosition::decode(node, &sp.encode(node)), Ok(sp));
        prop_assert_eq!(Message::decode(&sp.encode(node)), Ok(Message::StatusPosition(node, sp)));
        let vt = VelocityTorque { velocity: v, torque: t };
        prop_assert_eq!(VelocityTorque::decode(node, &vt.encode(node)), Ok(vt));
        prop_assert_eq!(Message::decode(&vt.encode(node)), Ok(Message::VelocityTorque(node, vt)));
    }

    #[test]
    fn frames_round_trip_through_the_trait(frame in any_frame()) {
        prop_assert_eq!(CanFrame::from_frame(&frame), Some(frame));
        prop_assert_eq!(frame.to_frame::<CanFrame>(), Some(frame));
    }

    /// The power-state code never panics on any statusword sequence, and the sequencer's
    /// counters stay consistent.
    #[test]
    fn state_machine_never_panics(sws in prop::collection::vec(any::<u16>(), 0..64), last: u16) {
        let mut b = BringUp::new(BringUpLimits { steps_per_state: 8, fault_resets: 3 });
        for sw in sws {
            if let Ok(state) = Statusword(sw).state() {
                prop_assert_eq!(Statusword(state.statusword()).state(), Ok(state));
                for target in [Target::OperationEnabled, Target::QuickStop, Target::Disabled] {
                    let cw = next_controlword(state, target, last);
                    let _: PowerState = state.after(Command::decode(last, cw));
                }
            }
            let _ = b.step(sw);
            prop_assert!(b.steps_in_state() <= b.steps());
            prop_assert!(b.fault_resets() <= 3);
        }
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(20_000))]

    /// No decoder panics on any frame; none accepts a frame outside the pre-defined connection
    /// set; frames that `Message::decode` accepts re-encode to themselves (the decoders accept
    /// nothing they cannot write back).
    #[test]
    fn no_decoder_panics(frame in any_frame(), node in node()) {
        let accepted = decode_all(&frame, node);
        prop_assert!(CobId::of_frame(&frame).is_ok() || accepted == 0);
        if let Ok(m) = Message::decode(&frame) {
            let again = match m {
                Message::Nmt(x) => Some(x.encode()),
                Message::Sync(x) => Some(x.encode()),
                Message::Emergency(x) => Some(x.encode()),
                Message::Heartbeat(x) => Some(x.encode()),
                Message::SdoRequest(n, x) => Some(x.encode(n)),
                Message::SdoResponse(n, x) => Some(x.encode(n)),
                Message::CstSetpoint(n, x) => Some(x.encode(n)),
                Message::CsvSetpoint(n, x) => Some(x.encode(n)),
                Message::StatusPosition(n, x) => Some(x.encode(n)),
                Message::VelocityTorque(n, x) => Some(x.encode(n)),
                Message::UnmappedPdo(..) => None,
            };
            if let Some(again) = again {
                prop_assert_eq!(Message::decode(&again), Ok(m));
            }
        }
    }
}

fn scaling() -> impl Strategy<Value = JointScaling> {
    (
        any::<bool>(),
        1.0f64..1.0e7,
        0.01f64..1000.0,
        1.0f64..1.0e7,
        any::<bool>(),
        -10.0f64..10.0,
        1.0f64..1.0e6,
        0.0f64..1000.0,
        0.0f64..100.0,
    )
        .prop_map(
            |(rev, resolution, gear_ratio, vres, inverted, offset, rated, tl, vl)| {
                JointScaling::new(ScalingParams {
                    axis: if rev { Axis::Revolute } else { Axis::Prismatic },
                    resolution,
                    gear_ratio,
                    velocity_resolution: vres,
                    inverted,
                    offset,
                    rated_torque: rated,
                    torque_limit: tl,
                    velocity_limit: vl,
                })
                .unwrap()
            },
        )
}

/// Any finite `f64`, from tiny to huge, both signs.
fn wide() -> impl Strategy<Value = f64> {
    prop_oneof![-1.0e3f64..1.0e3, -1.0e12f64..1.0e12, prop::num::f64::NORMAL]
}

proptest! {
    #[test]
    fn increments_round_trip_within_one_increment(s in scaling(), n: i32, x in -1.0e3f64..1.0e3) {
        // Integer → SI → integer is exact.
        prop_assert_eq!(s.increments(s.position(n)), Ok(n));
        let inc = s.increments(x).unwrap();
        if inc != i32::MIN && inc != i32::MAX {
            let one = (s.position(1) - s.position(0)).abs();
            // |q − position(increments(q))| ≤ one increment (in joint units).
            prop_assert!((s.position(inc) - x).abs() <= one,
                "x {} inc {} back {}", x, inc, s.position(inc));
        }
    }

    #[test]
    fn velocity_and_torque_round_trip(s in scaling(), v: i32, t: i16) {
        prop_assert_eq!(s.velocity_units(s.velocity(v)), Ok(v));
        prop_assert_eq!(s.per_mille(s.torque(t)), Ok(t));
    }

    #[test]
    fn conversions_saturate_monotonically(s in scaling(), a in wide(), b in wide()) {
        let (lo, hi) = if a <= b { (a, b) } else { (b, a) };
        let sign: i64 = if s.params().inverted { -1 } else { 1 };
        let mono = |f: &dyn Fn(f64) -> i64| sign * f(lo) <= sign * f(hi);
        prop_assert!(mono(&|x| i64::from(s.increments(x).unwrap())));
        prop_assert!(mono(&|x| i64::from(s.velocity_units(x).unwrap())));
        prop_assert!(mono(&|x| i64::from(s.per_mille(x).unwrap())));
        prop_assert!(mono(&|x| i64::from(s.torque_command(x).unwrap())));
        prop_assert!(mono(&|x| i64::from(s.velocity_command(x).unwrap())));
        // Commands stay between the images of their limits.
        let (tl, vl) = (s.params().torque_limit, s.params().velocity_limit);
        let within = |x: i64, p: i64, q: i64| p.min(q) <= x && x <= p.max(q);
        let t = |x| i64::from(s.per_mille(x).unwrap());
        prop_assert!(within(i64::from(s.torque_command(a).unwrap()), t(-tl), t(tl)));
        let v = |x| i64::from(s.velocity_units(x).unwrap());
        prop_assert!(within(i64::from(s.velocity_command(a).unwrap()), v(-vl), v(vl)));
    }
}
