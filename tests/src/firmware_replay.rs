//! The recorded closed-loop run `gmlmpc-firmware` replays (its first [`REPLAYED_S`]): `gmlmpc-sim`'s closed loop of the
//! mobile Panda pulling a 15 kg cart on μ = 0.05 under gmL-MPC at the Panda's settings (what
//! `gmlmpc-sim run --robot mobile_panda --task push --controller gml` runs), the plant then run
//! again under the recorded torques for the measurements the controller saw, and the task's
//! reference sampled at the times the controller samples it (`t + k·dt`, `k = 0 … H`).
//!
//! `cargo run --release -p gmlmpc-tests --example firmware_replay` writes it to
//! `firmware/src/replay_data.rs`.

use std::error::Error;

use gmlmpc_core::controller::{Measurement, Reference};
use gmlmpc_firmware::replay::{self, MEASUREMENT_LEN, REFERENCE_LEN};
use gmlmpc_firmware::{H, NV};
use gmlmpc_sim::closed_loop::{ControllerKind, MixtureBank, RunConfig, RunRecord, run};
use gmlmpc_sim::plant::{Environment, Plant, PlantConfig};
use gmlmpc_sim::tasks::{Robot, Task, TaskKind};
use nalgebra::SVector;

/// The command that writes the recording.
pub const COMMAND: &str = "cargo run --release -p gmlmpc-tests --example firmware_replay";

/// Where the firmware reads it, from the workspace root.
pub const PATH: &str = "firmware/src/replay_data.rs";

/// The length replayed (s): the run's first part, through the start of the motion (0.5 s) and
/// the selection, kept short so that the recording fits the part's flash beside the
/// controller.
pub const REPLAYED_S: f64 = 1.2;

/// The recorded run: the simulator's record and the rows the firmware replays.
pub struct Recording {
    /// The closed loop's record (the torques it commanded).
    pub record: RunRecord,
    /// The measurement of every tick.
    pub measurements: Vec<[f64; MEASUREMENT_LEN]>,
    /// The reference at every time the controller sampled, sorted, one row per time.
    pub references: Vec<[f64; REFERENCE_LEN]>,
}

impl Recording {
    /// Runs the closed loop and records it.
    pub fn new() -> Result<Recording, Box<dyn Error>> {
        let robot = Robot::MobilePanda;
        let kind = TaskKind::Push;
        let environment = Environment::Cube {
            mass: 15.0,
            mu: 0.05,
        };
        let plant_config = PlantConfig::default();
        let task = Task::on_robot(robot, kind, environment, robot.timing(kind), plant_config)?;
        let config = RunConfig::for_robot(robot, kind);
        // Under the bank's monitor (its profile's), as the firmware runs it.
        let bank = MixtureBank::baked_full_layout_for(robot).ok_or("no baked Panda bank")?;
        let mut record = run(&task, ControllerKind::Gml, &config, Some(&bank))?;
        record
            .samples
            .truncate((REPLAYED_S / config.period).round() as usize);
        // The runner's plant: the task's, at the run's step and period.
        let mut plant = Plant::with_config(
            robot.model(),
            *task.environment(),
            task.initial_state(),
            PlantConfig {
                dt: config.plant_dt,
                control_period: config.period,
                noise: config.noise,
                ..*task.plant_config()
            },
        )?;
        let mut measurements = Vec::new();
        let mut references = Vec::new();
        for sample in &record.samples {
            let y = plant.measure();
            let m = Measurement {
                q: y.q,
                v: y.v,
                t: y.time,
            };
            measurements.push(replay::encode_measurement(&m));
            let times = (0..=H).map(|k| match k {
                0 => m.t,
                k => m.t + k as f64 * config.node_dt,
            });
            references.extend(times.map(|t| replay::encode_reference(t, &task.reference().at(t))));
            plant.step(&SVector::<f64, NV>::from(sample.tau), config.period)?;
        }
        references.sort_by(|a, b| a[0].total_cmp(&b[0]));
        references.dedup_by(|a, b| a[0] == b[0]);
        Ok(Recording {
            record,
            measurements,
            references,
        })
    }

    /// The Rust source of `replay_data.rs`.
    pub fn source(&self) -> String {
        let mut out = String::new();
        replay::write_source(&mut out, COMMAND, &self.measurements, &self.references)
            .expect("a String takes every line");
        out
    }
}
