//! The paper's experiment 3 over the in-process bus, at the bank's rate and horizon
//! (`configs/mobile_panda_gml.toml`: the arm's drives at the Panda's torque resolution, the
//! base in velocity mode through the admittance): the mobile Panda carrying the 1.23 kg plate
//! and pulling the 15 kg cart, neither of them a training environment, on the ideal plant and
//! on realistic plants (friction and inertial mismatch drawn from seeds the bank's collection
//! did not use). Each gmL-MPC run selects its task. Carrying, it ends with a final error below
//! standard MPC's on the same plant. Pulling, its base-velocity error is the admittance's lag
//! behind the reference, which the cart's estimate does not remove (the base's commands carry
//! none of the contact load, `controller.contact_share`): there it must do no harm, ending
//! within [`PULL_NO_HARM`] of standard MPC's.

mod common;

use common::serial;
use gmlmpc_adapter_linux::config::{Config, ControllerConfig, NV};
use gmlmpc_adapter_linux::controller::CycleController;
use gmlmpc_adapter_linux::mpc::{Mpc, Source, TaskBank};
use gmlmpc_adapter_linux::reference::load;
use gmlmpc_adapter_linux::run::Report;
use gmlmpc_sim::closed_loop::PlantProfile;
use gmlmpc_sim::plant::{Environment, PlantConfig};
use gmlmpc_vdrives::collect::{
    on_controller_stack, over_the_bus, plant_draw, standard_for_bank, task_ticks,
};

const GML: &str = include_str!("../../configs/mobile_panda_gml.toml");

/// How far over standard MPC's final error gmL-MPC's may end pulling.
const PULL_NO_HARM: f64 = 1.1;

/// Seeds of the realistic plants: far from the collection's draws (seed 0, runs 0, 1, …).
const PLANT_SEEDS: [u64; 2] = [1001, 1002];

/// The gml configuration following `task`'s reference file, with a heartbeat timeout for a
/// loaded test machine.
fn gml_config(task: &str) -> Config {
    let text = GML
        .replacen(
            "mobile_panda_carry.csv",
            &format!("mobile_panda_{task}.csv"),
            1,
        )
        .replacen(
            "heartbeat_timeout_ms = 20 ",
            "heartbeat_timeout_ms = 200 ",
            1,
        )
        .replacen("feedback_periods = 2 ", "feedback_periods = 10 ", 1);
    let text = match task {
        "pull" => text.replacen("\"arm_position\"", "\"base_velocity\"", 1),
        _ => text,
    };
    let mut c = Config::from_toml(&text).unwrap();
    let file = c.reference().unwrap().to_owned();
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../configs");
    c.set_reference(&dir.join(file)).unwrap();
    c
}

fn source(c: &Config) -> Source {
    let model = c.model().unwrap();
    Source::Path(load(std::path::Path::new(c.reference().unwrap()), model).unwrap())
}

fn over<C: CycleController<NV>>(
    c: &Config,
    mpc: C,
    env: Environment,
    plant: PlantConfig,
) -> Report {
    let _s = serial();
    over_the_bus(c, mpc, env, plant, task_ticks(c)).unwrap()
}

/// gmL-MPC and standard MPC (at the bank's timing) on `plant`: the selected task model and
/// the two final errors.
fn case(task: &str, env: Environment, plant: PlantConfig) -> (String, f64, f64) {
    let c = gml_config(task);
    let ControllerConfig::Gml(g) = &c.controller else {
        panic!("the gml configuration");
    };
    let bank = c.bank().unwrap();
    let model = c.model().unwrap();
    let gml = Mpc::gml(model, &TaskBank::baked(&bank), g, c.rate_hz, source(&c)).unwrap();
    let gml = over(&c, gml, env, plant).controller.expect("gml's report");
    let s = standard_for_bank(&c, bank.profile.into()).unwrap();
    let ControllerConfig::Mpc(m) = &s.controller else {
        panic!("standard MPC");
    };
    let standard = Mpc::standard(model, m, 1.0 / s.rate_hz, Some(source(&s))).unwrap();
    let standard = over(&s, standard, env, plant).controller.expect("a report");
    println!("{task} {plant:?}:\n  gml {gml}\n  standard {standard}");
    (
        gml.selected().unwrap_or("none").to_string(),
        gml.final_error().unwrap(),
        standard.final_error().unwrap(),
    )
}

/// Every plant of the test: the ideal one, then realistic draws.
fn plants() -> Vec<PlantConfig> {
    let realistic = PLANT_SEEDS.map(|s| plant_draw(PlantProfile::Realistic, s));
    [vec![PlantConfig::default()], realistic.to_vec()].concat()
}

/// On every plant: the task model selected starts with `model_prefix`, and gmL-MPC's final
/// error is below `factor` times standard MPC's.
fn check(task: &'static str, env: Environment, model_prefix: &'static str, factor: f64) {
    on_controller_stack(move || {
        for plant in plants() {
            let (selected, gml, standard) = case(task, env, plant);
            assert!(
                selected.starts_with(model_prefix),
                "{task}: selected {selected}"
            );
            assert!(
                gml < factor * standard,
                "{task}: final error {gml} with gmL-MPC, {standard} with standard MPC ({plant:?})"
            );
        }
    });
}

#[test]
fn gml_carries_the_1_23_kg_plate_better_than_standard_mpc() {
    check("carry", Environment::Payload { mass: 1.23 }, "carry", 1.0);
}

#[test]
fn gml_pulls_the_15_kg_cart_selecting_the_pull_and_doing_no_harm() {
    let cart = Environment::Cube {
        mass: 15.0,
        mu: 0.05,
    };
    check("pull", cart, "pull_", PULL_NO_HARM);
}
