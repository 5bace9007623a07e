//! gmL-MPC over the in-process bus (`configs/mobile_panda_gml.toml`, following the reference
//! files of `configs/references/`): the mobile Panda carrying 1.23 kg and pulling the 15 kg
//! cart, neither of them a training environment. Each run selects its task and ends with the
//! task's error within a factor of the same case in `gmlmpc-sim` at the same settings; the
//! configuration's controller is the simulation's.

mod common;

use common::serial;
use gmlmpc_adapter_linux::config::{Config, ControllerConfig};
use gmlmpc_adapter_linux::mpc::{Mpc, Source, TaskBank};
use gmlmpc_adapter_linux::reference::load;
use gmlmpc_sim::closed_loop::{self, ControllerKind, MixtureBank, RunConfig};
use gmlmpc_sim::plant::{Environment, PlantConfig};
use gmlmpc_sim::tasks::{PANDA_TIMING, Robot, Task, TaskKind};
use gmlmpc_vdrives::collect::{on_controller_stack, over_the_bus, task_ticks};

const GML: &str = include_str!("../../configs/mobile_panda_gml.toml");

/// The final error over the bus may exceed the simulation's by this factor: the bus adds the
/// drives' quantisation.
const FACTOR: f64 = 3.0;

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
            "heartbeat_timeout_ms = 100 ",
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

/// The configuration's controller is the one the bank is trained with: `gmlmpc-sim`'s Panda
/// settings for the task.
#[test]
fn the_gml_configuration_is_the_simulations_controller() {
    for (task, kind) in [("carry", TaskKind::Carry), ("pull", TaskKind::Push)] {
        let c = gml_config(task);
        let ControllerConfig::Gml(g) = &c.controller else {
            panic!("the gml configuration");
        };
        let bank = c.bank().unwrap();
        let model = c.model().unwrap();
        let ours = g
            .gml_core(model, c.rate_hz, bank.robot, bank.profile)
            .unwrap();
        let sim = RunConfig::for_robot(Robot::MobilePanda, kind)
            .controller_config(model, bank.profile.columns);
        assert_eq!(ours, sim, "{task}");
    }
}

/// Runs the case over the bus and in the simulation (on a thread with room for the
/// controller); returns the selected task models and the final errors (bus, simulation).
fn case(task: &str, kind: TaskKind, environment: Environment) -> (String, String, f64, f64) {
    let task = task.to_string();
    on_controller_stack(move || case_on_this_thread(&task, kind, environment))
}

fn case_on_this_thread(
    task: &str,
    kind: TaskKind,
    environment: Environment,
) -> (String, String, f64, f64) {
    let c = gml_config(task);
    let ControllerConfig::Gml(g) = &c.controller else {
        panic!("the gml configuration");
    };
    let model = c.model().unwrap();
    let path = load(std::path::Path::new(c.reference().unwrap()), model).unwrap();
    let mpc = Mpc::gml(
        model,
        &TaskBank::baked(&c.bank().unwrap()),
        g,
        c.rate_hz,
        Source::Path(path),
    )
    .unwrap();
    let report = {
        let _s = serial();
        over_the_bus(&c, mpc, environment, PlantConfig::default(), task_ticks(&c)).unwrap()
    };
    let estimate = report.controller.clone().expect("gml reports its estimate");
    let bus = estimate.final_error().expect("a final error");

    let robot = Robot::MobilePanda;
    let sim_task = Task::on_robot(
        robot,
        kind,
        environment,
        PANDA_TIMING,
        PlantConfig::default(),
    )
    .unwrap();
    let bank = MixtureBank::baked_full_layout_for(robot).unwrap();
    let record = closed_loop::run(
        &sim_task,
        ControllerKind::Gml,
        &RunConfig::for_robot(robot, kind),
        Some(&bank),
    )
    .unwrap();
    let sim_selected = record
        .summary
        .selected_task
        .map_or("none", |j| bank.tasks[j].task);
    println!(
        "{task}: over the bus {estimate}\n{task}: simulated {:?}",
        record.summary
    );
    (
        estimate.selected().unwrap_or("none").to_string(),
        sim_selected.to_string(),
        bus,
        record.summary.final_error,
    )
}

#[test]
fn gml_carries_1_23_kg_over_the_bus_as_in_simulation() {
    let (selected, sim_selected, bus, sim) = case(
        "carry",
        TaskKind::Carry,
        Environment::Payload { mass: 1.23 },
    );
    assert_eq!(selected, "carry");
    assert_eq!(sim_selected, "carry");
    assert!(
        bus <= FACTOR * sim,
        "final error {bus} over the bus, {sim} simulated"
    );
}

#[test]
fn gml_pulls_the_15_kg_cart_over_the_bus_as_in_simulation() {
    let cart = Environment::Cube {
        mass: 15.0,
        mu: 0.05,
    };
    let (selected, sim_selected, bus, sim) = case("pull", TaskKind::Push, cart);
    assert!(selected.starts_with("pull_"), "{selected}");
    assert!(sim_selected.starts_with("pull_"), "{sim_selected}");
    assert!(
        bus <= FACTOR * sim,
        "final error {bus} over the bus, {sim} simulated"
    );
}
