//! The master against virtual drives on the in-process bus: bring-up, the loop, the orderly
//! stop, and every supervision reaction.

mod common;

use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::Duration;

use common::{config, hold, serial, tight_config};
use gmlmpc_adapter_linux::config::NV;
use gmlmpc_adapter_linux::controller::{CycleController, Hold, JointState};
use gmlmpc_adapter_linux::cyclic::Ending;
use gmlmpc_adapter_linux::master::MasterError;
use gmlmpc_adapter_linux::run::run;
use gmlmpc_adapter_linux::supervision::{Fault, Reaction};
use gmlmpc_adapter_linux::transport::BusEvent;
use gmlmpc_canopen::CanFrame;
use gmlmpc_canopen::cia402::PowerState;
use gmlmpc_sim::plant::Environment;
use gmlmpc_vdrives::rig::Rig;
use gmlmpc_vdrives::{FAULT_CODE, Injection, Misbehaviour, READY};

const RATE: f64 = 100.0;
const PAYLOAD: Environment = Environment::Payload { mass: 1.23 };

fn no_stop() -> AtomicBool {
    AtomicBool::new(false)
}

/// Raises `flag` after `after`, from another thread.
fn later(after: Duration, f: impl FnOnce() + Send + 'static) {
    std::thread::spawn(move || {
        std::thread::sleep(after);
        f();
    });
}

#[test]
fn bring_up_hold_with_payload_and_orderly_stop() {
    let _s = serial();
    let c = config(RATE, &[]);
    let mut rig = Rig::new(&c, PAYLOAD, &[]);
    let report = run(rig.endpoint(), &c, hold(&c), Some(100), &no_stop()).unwrap();
    assert_eq!(report.ending, Ending::Stopped, "{report}");
    assert!(report.shutdown.disabled, "{report}");
    assert_eq!(report.shutdown.responsive, NV);
    assert_eq!(report.exit_code(), 0);
    assert_eq!(report.latency.count(), 100);
    assert_eq!(report.counters.malformed, 0);
    assert_eq!(report.held, 0);
    let vd = rig.finish().unwrap();
    // 2 s of hold with the 1.23 kg payload the model does not know: the arm stays near its
    // posture (PD plus gravity compensation of the robot alone).
    for j in 3..NV {
        let err = (vd.plant().state().q[j] - READY[j]).abs();
        assert!(err < 0.1, "joint {j} drifted {err} rad\n{report}");
    }
    assert!(vd.counters().stepped >= 99, "{:?}", vd.counters());
    // The velocity-driven base, through admittance, holds its place too.
    for j in 0..3 {
        let err = vd.plant().state().q[j].abs();
        assert!(err < 0.01, "base joint {j} moved {err}\n{report}");
    }
    for j in 0..NV {
        assert_eq!(vd.power_state(j), Some(PowerState::SwitchOnDisabled));
    }
}

#[test]
fn a_drive_in_fault_is_reset_during_bring_up() {
    let _s = serial();
    let c = config(RATE, &[]);
    let inj = [Injection {
        joint: 5,
        at: 0.0,
        what: Misbehaviour::StartInFault,
    }];
    let mut rig = Rig::new(&c, PAYLOAD, &inj);
    let report = run(rig.endpoint(), &c, hold(&c), Some(10), &no_stop()).unwrap();
    assert_eq!(report.ending, Ending::Stopped, "{report}");
}

#[test]
fn a_missing_drive_is_an_sdo_timeout_naming_it() {
    let _s = serial();
    let c = config(RATE, &[("sdo_ms = 200", "sdo_ms = 20")]);
    let bus = gmlmpc_adapter_linux::transport::in_process::InProcessBus::new();
    let err = run(bus.endpoint(), &c, hold(&c), Some(10), &no_stop())
        .err()
        .expect("no drives on the bus");
    assert!(matches!(err, MasterError::SdoTimeout { .. }), "{err}");
    assert!(
        err.to_string()
            .starts_with("joint `base_x` (node 1): no SDO response for 0x1017:0"),
        "{err}"
    );
    assert_eq!(err.exit_code(), 4);
}

/// Runs with the drives misbehaving as `inj` says and returns the fault that ended the run.
fn fault_of(inj: &[Injection], replace: &[(&str, &str)]) -> Fault {
    let c = config(RATE, replace);
    let mut rig = Rig::new(&c, PAYLOAD, inj);
    let report = run(rig.endpoint(), &c, hold(&c), Some(300), &no_stop()).unwrap();
    match report.ending {
        Ending::Fault(f) => {
            assert_eq!(report.exit_code(), f.exit_code());
            f
        }
        Ending::Stopped => panic!("no fault:\n{report}"),
    }
}

#[test]
fn killed_drives_are_detected_within_three_periods_and_stopped() {
    let _s = serial();
    // Heartbeats every 10 ms, lost after 60 ms (three 20 ms periods); feedback stale after
    // two missing periods.
    let c = tight_config(
        RATE,
        &[("heartbeat_timeout_ms = 20 ", "heartbeat_timeout_ms = 60 ")],
    );
    let mut rig = Rig::new(&c, PAYLOAD, &[]);
    let kill = rig.kill_switch();
    later(Duration::from_millis(600), move || {
        kill.store(true, Ordering::Relaxed)
    });
    let report = run(rig.endpoint(), &c, hold(&c), Some(1000), &no_stop()).unwrap();
    assert_eq!(report.shutdown.responsive, 0, "{report}");
    // Whichever comes first, the loss is seen within three periods.
    let period = Duration::from_secs_f64(1.0 / RATE);
    match report.ending {
        Ending::Fault(f @ Fault::HeartbeatLost { silent, .. }) => {
            assert!(silent <= 3 * period, "{report}");
            assert_eq!(
                (f.reaction(), report.exit_code()),
                (Reaction::QuickStop, 10)
            );
            assert!(
                report.to_string().contains("heartbeat lost: joint `"),
                "{report}"
            );
        }
        Ending::Fault(f @ Fault::FeedbackStale { periods, .. }) => {
            assert_eq!(periods, 3, "{report}");
            assert_eq!(
                (f.reaction(), report.exit_code()),
                (Reaction::QuickStop, 11)
            );
        }
        other => panic!("{other:?}\n{report}"),
    }
    assert!(report.to_string().contains("exit status 1"), "{report}");
}

#[test]
fn heartbeat_loss_is_a_quick_stop() {
    let _s = serial();
    let inj = [Injection {
        joint: 7,
        at: 0.2,
        what: Misbehaviour::SilenceHeartbeat,
    }];
    let f = fault_of(
        &inj,
        &[("heartbeat_timeout_ms = 200 ", "heartbeat_timeout_ms = 100 ")],
    );
    assert!(
        matches!(f, Fault::HeartbeatLost { joint: 7, silent } if silent > Duration::from_millis(100)),
        "{f:?}"
    );
    assert_eq!((f.reaction(), f.exit_code()), (Reaction::QuickStop, 10));
}

#[test]
fn stale_feedback_is_a_quick_stop() {
    let _s = serial();
    let inj = [Injection {
        joint: 2,
        at: 0.2,
        what: Misbehaviour::Mute,
    }];
    let f = fault_of(&inj, &[("feedback_periods = 10 ", "feedback_periods = 2 ")]);
    assert_eq!(
        f,
        Fault::FeedbackStale {
            joint: 2,
            periods: 3
        }
    );
}

#[test]
fn an_emergency_is_a_quick_stop() {
    let _s = serial();
    let inj = [Injection {
        joint: 4,
        at: 0.2,
        what: Misbehaviour::Fault,
    }];
    let f = fault_of(&inj, &[]);
    assert_eq!(
        f,
        Fault::Emergency {
            joint: 4,
            code: FAULT_CODE
        }
    );
    assert_eq!((f.reaction(), f.exit_code()), (Reaction::QuickStop, 12));
}

#[test]
fn leaving_operation_enabled_is_a_quick_stop() {
    let _s = serial();
    let inj = [Injection {
        joint: 9,
        at: 0.2,
        what: Misbehaviour::Disable,
    }];
    let f = fault_of(&inj, &[]);
    assert_eq!(
        f,
        Fault::LeftOperationEnabled {
            joint: 9,
            state: Some(PowerState::SwitchOnDisabled)
        }
    );
    assert_eq!(f.exit_code(), 15);
}

fn bus_event_fault(event: BusEvent) -> (Fault, bool) {
    let c = config(RATE, &[]);
    let mut rig = Rig::new(&c, PAYLOAD, &[]);
    let bus = rig.bus.clone();
    later(Duration::from_millis(400), move || bus.inject(event));
    let report = run(rig.endpoint(), &c, hold(&c), Some(1000), &no_stop()).unwrap();
    match report.ending {
        Ending::Fault(f) => (f, report.shutdown.disabled),
        Ending::Stopped => panic!("no fault\n{report}"),
    }
}

#[test]
fn bus_off_disables() {
    let _s = serial();
    let (f, disabled) = bus_event_fault(BusEvent::BusOff);
    assert_eq!(f, Fault::BusOff);
    assert_eq!((f.reaction(), f.exit_code()), (Reaction::Disable, 13));
    assert!(disabled);
}

#[test]
fn an_error_frame_is_a_quick_stop() {
    let _s = serial();
    let (f, disabled) = bus_event_fault(BusEvent::Error(0x4));
    assert_eq!(f, Fault::BusError { class: 0x4 });
    assert_eq!((f.reaction(), f.exit_code()), (Reaction::QuickStop, 14));
    assert!(disabled);
}

/// The posture hold, failing in the cycles `from..to`.
struct Flaky {
    inner: Hold<NV>,
    cycle: u64,
    from: u64,
    to: u64,
}

impl CycleController<NV> for Flaky {
    type Error = &'static str;

    fn command(&mut self, s: &JointState<NV>, tau: &mut [f64; NV]) -> Result<(), &'static str> {
        self.cycle += 1;
        if (self.from..self.to).contains(&self.cycle) {
            self.inner.safe_command(&s.q, tau);
            return Err("solver diverged");
        }
        self.inner.command(s, tau).map_err(|_| "non-finite")
    }

    fn safe_command(&mut self, q: &[f64; NV], tau: &mut [f64; NV]) {
        self.inner.safe_command(q, tau);
    }
}

#[test]
fn controller_failures_are_held_then_quick_stopped() {
    let _s = serial();
    let c = config(RATE, &[]);
    // hold_cycles = 15: ten failures are held, and the run goes on.
    let mut rig = Rig::new(&c, PAYLOAD, &[]);
    let flaky = Flaky {
        inner: hold(&c),
        cycle: 0,
        from: 20,
        to: 30,
    };
    let report = run(rig.endpoint(), &c, flaky, Some(60), &no_stop()).unwrap();
    assert_eq!(
        (report.ending, report.held),
        (Ending::Stopped, 10),
        "{report}"
    );
    drop(rig);
    // A failure that lasts ends the run after 15 held cycles.
    let mut rig = Rig::new(&c, PAYLOAD, &[]);
    let broken = Flaky {
        inner: hold(&c),
        cycle: 0,
        from: 20,
        to: u64::MAX,
    };
    let report = run(rig.endpoint(), &c, broken, Some(100), &no_stop()).unwrap();
    assert_eq!(
        report.ending,
        Ending::Fault(Fault::Controller { cycles: 16 }),
        "{report}"
    );
    assert_eq!((report.held, report.exit_code()), (16, 18));
    assert!(report.shutdown.disabled);
}

#[test]
fn malformed_unexpected_and_flooding_frames_are_counted_and_ignored() {
    let _s = serial();
    let c = config(RATE, &[]);
    let mut rig = Rig::new(&c, PAYLOAD, &[]);
    let bus = rig.bus.clone();
    let done = Arc::new(AtomicBool::new(false));
    let d = Arc::clone(&done);
    let std_id = |id| embedded_can::StandardId::new(id).unwrap();
    let junk = [
        CanFrame::standard(std_id(0x7FF), &[0xFF; 8]).unwrap(), // unassigned id, lowest priority
        CanFrame::standard(std_id(0x185), &[1, 2, 3]).unwrap(), // TPDO1 of the wrong length
        CanFrame::standard(std_id(0x705), &[0x42]).unwrap(),    // heartbeat with no such state
    ];
    let unexpected = [
        CanFrame::standard(std_id(0x1E3), &[0; 6]).unwrap(), // TPDO1 of node 99
        CanFrame::standard(std_id(0x263), &[0x0F, 0, 0, 0]).unwrap(), // an RPDO to node 99
    ];
    std::thread::spawn(move || {
        std::thread::sleep(Duration::from_millis(300));
        while !d.load(Ordering::Relaxed) {
            for f in junk.iter().chain(&unexpected) {
                bus.send(f);
            }
            for _ in 0..20 {
                bus.send(&junk[0]); // the flood
            }
            std::thread::sleep(Duration::from_millis(1));
        }
    });
    let report = run(rig.endpoint(), &c, hold(&c), Some(80), &no_stop()).unwrap();
    done.store(true, Ordering::Relaxed);
    assert_eq!(report.ending, Ending::Stopped, "{report}");
    assert!(report.counters.malformed > 1000, "{report}");
    assert!(report.counters.unexpected > 50, "{report}");
    let vd = rig.finish().unwrap();
    for j in 3..NV {
        assert!(
            (vd.plant().state().q[j] - READY[j]).abs() < 0.1,
            "joint {j}"
        );
    }
}

#[test]
fn a_stop_request_ends_in_an_orderly_shutdown() {
    let _s = serial();
    let c = config(RATE, &[]);
    let mut rig = Rig::new(
        &c,
        Environment::Cube {
            mass: 15.0,
            mu: 0.1,
        },
        &[],
    );
    let stop = Arc::new(AtomicBool::new(false));
    let s = Arc::clone(&stop);
    later(Duration::from_millis(500), move || {
        s.store(true, Ordering::Relaxed)
    });
    let report = run(rig.endpoint(), &c, hold(&c), None, &stop).unwrap();
    assert_eq!((report.ending, report.exit_code()), (Ending::Stopped, 0));
    assert!(
        report.shutdown.disabled && report.latency.count() > 20,
        "{report}"
    );
}

#[test]
fn standard_mpc_holds_the_posture_over_the_bus() {
    let _s = serial();
    // The controller (about 0.5 MB at H = 10) and its tick need more than a test thread's
    // 2 MiB of stack.
    gmlmpc_vdrives::collect::on_controller_stack(mpc_hold);
}

fn mpc_hold() {
    let text = include_str!("../../configs/mobile_panda_mpc.toml")
        .replace("heartbeat_timeout_ms = 20 ", "heartbeat_timeout_ms = 200 ");
    let c = gmlmpc_adapter_linux::config::Config::from_toml(&text).unwrap();
    let gmlmpc_adapter_linux::config::ControllerConfig::Mpc(m) = &c.controller else {
        panic!("the MPC configuration");
    };
    let mpc =
        gmlmpc_adapter_linux::mpc::Mpc::standard(c.model().unwrap(), m, 1.0 / c.rate_hz, None)
            .unwrap();
    let mut rig = Rig::new(&c, Environment::None, &[]);
    let report = run(rig.endpoint(), &c, mpc, Some(60), &no_stop()).unwrap();
    assert_eq!(report.ending, Ending::Stopped, "{report}");
    assert_eq!(report.held, 0, "{report}");
    let vd = rig.finish().unwrap();
    for j in 3..NV {
        let err = (vd.plant().state().q[j] - READY[j]).abs();
        assert!(err < 0.05, "joint {j} moved {err} rad\n{report}");
    }
}
