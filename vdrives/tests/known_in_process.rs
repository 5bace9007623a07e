//! A declared environment over the in-process bus (`Mpc::known`): standard MPC of
//! `configs/mobile_panda_mpc.toml` told the payload it carries holds the Panda's ready posture
//! far better than without it, and both report their tracking over the run's last second.

mod common;

use std::path::Path;

use common::serial;
use gmlmpc_adapter_linux::config::{Config, ControllerConfig};
use gmlmpc_adapter_linux::mpc::{Mpc, Source};
use gmlmpc_adapter_linux::reference::load;
use gmlmpc_sim::plant::{Environment, PlantConfig};
use gmlmpc_sim::tasks::TaskKind;
use gmlmpc_vdrives::collect::{on_controller_stack, over_the_bus, task_ticks};
use gmlmpc_vdrives::panda_task;

const PAYLOAD: Environment = Environment::Payload { mass: 3.0 };

/// The last second's RMS of the arm's position error with and without the payload declared.
fn carry_with_and_without_the_payload() -> (f64, f64) {
    let text = include_str!("../../configs/mobile_panda_mpc.toml")
        .replace("heartbeat_timeout_ms = 20 ", "heartbeat_timeout_ms = 200 ")
        .replace("feedback_periods = 2 ", "feedback_periods = 10 ");
    let c = Config::from_toml(&text).unwrap();
    let ControllerConfig::Mpc(m) = &c.controller else {
        panic!("the MPC configuration");
    };
    let model = c.model().unwrap();
    let file =
        Path::new(env!("CARGO_MANIFEST_DIR")).join("../configs/references/mobile_panda_carry.csv");
    let source = || Source::Path(load(&file, model).unwrap());
    let task = panda_task(TaskKind::Carry, PAYLOAD).unwrap();
    let truth = task.truth();
    let period = 1.0 / c.rate_hz;
    let rms = |report: gmlmpc_adapter_linux::run::Report| {
        let tracking = report.controller.expect("a reference is followed");
        println!("{tracking}");
        tracking.recent_rms.expect("an error is measured")
    };
    let _s = serial();
    let known = Mpc::known(
        model,
        m,
        period,
        truth.params,
        truth.static_offset.into(),
        source(),
    );
    let ticks = task_ticks(&c);
    let plant = PlantConfig::default();
    let known = over_the_bus(&c, known.unwrap(), PAYLOAD, plant, ticks).unwrap();
    let standard = Mpc::standard(model, m, period, Some(source())).unwrap();
    let standard = over_the_bus(&c, standard, PAYLOAD, plant, ticks).unwrap();
    assert!(standard.controller.as_ref().unwrap().estimate.is_none());
    (rms(known), rms(standard))
}

#[test]
fn a_declared_payload_is_held_better_than_an_unknown_one_over_the_bus() {
    let (known, standard) = on_controller_stack(carry_with_and_without_the_payload);
    assert!(
        known < 0.2 * standard,
        "last second's RMS: {known} declared, {standard} not"
    );
}
