//! `gmlmpc-sim run --task carry|push|door --controller standard|acmpc|lgmm|gml|oracle
//! [--robot mobile_iiwa14|mobile_panda] [--mass M] [--mu MU] [--damping B] [--stiffness K]
//! [--duration S] [--horizon N] [--rate HZ] [--csv FILE] [--engine builtin|mujoco]`: one
//! closed-loop run, its metric printed.
//!
//! The environment defaults are experiment 1's on the iiwa14: a 12 kg payload, a 12 kg cube on
//! μ = 0.5, a 5 kg door with b = 2.5, κ = 12, no friction; on the Panda those of its
//! hardware-in-the-loop run: a 1.23 kg payload, a 15 kg cart on μ = 0.05 (pulled: `push`).
//! The settings are the robot's ([`RunConfig::for_robot`]); gmL-MPC and lgmmMPC use the
//! robot's baked bank, on the iiwa14 the task models the experiments give the task (experiment
//! 2's for a door with floor friction, else experiment 1's). Exit code 0 after a run in which the plant stayed finite and every tick
//! gave the MPC's command (whatever its error), [`EXIT_DIVERGED`] when the plant diverged,
//! [`EXIT_FAULTED`] when the controller gave its safe command on some tick, 2 on bad input (one
//! line on stderr), 1 when the run could not be done.

use std::fs::File;
use std::io::BufWriter;
use std::path::PathBuf;
use std::process::ExitCode;

use clap::Args;
use gmlmpc_sim::closed_loop::{
    ControllerKind, MixtureBank, PlantProfile, RunConfig, RunError, run,
};
use gmlmpc_sim::experiment::Experiment;
use gmlmpc_sim::experiment::runs::baked_models;
use gmlmpc_sim::experiment::training::bank;
use gmlmpc_sim::plant::{Engine, Environment, PlantConfig};
use gmlmpc_sim::tasks::{Robot, Task, TaskKind};

/// The exit code of a run whose plant diverged.
pub const EXIT_DIVERGED: u8 = 3;
/// The exit code of a run in which the controller faulted (gave its safe command) on a tick.
pub const EXIT_FAULTED: u8 = 4;

/// Run one task in closed loop with one controller.
#[derive(Args, Debug)]
pub struct Run {
    /// `carry`, `push` or `door`.
    #[arg(long)]
    task: String,
    /// `standard`, `acmpc`, `lgmm`, `gml` or `oracle`.
    #[arg(long)]
    controller: String,
    /// Payload, cube or door mass (kg); 0 runs carry and push with nothing attached.
    #[arg(long, allow_negative_numbers = true)]
    mass: Option<f64>,
    /// Floor friction coefficient (push, door).
    #[arg(long, allow_negative_numbers = true)]
    mu: Option<f64>,
    /// Door hinge damping b (N·m·s/rad).
    #[arg(long, allow_negative_numbers = true)]
    damping: Option<f64>,
    /// Door hinge spring κ (N·m/rad).
    #[arg(long, allow_negative_numbers = true)]
    stiffness: Option<f64>,
    /// Length of the run (s), at least the reference's rest and motion (4.5 s; push 7.5 s);
    /// default 8.
    #[arg(long, allow_negative_numbers = true)]
    duration: Option<f64>,
    /// The robot: `mobile_iiwa14` or `mobile_panda`.
    #[arg(long, default_value = "mobile_iiwa14")]
    robot: String,
    /// MPC running nodes: any from 1 to the controller's capacity, 200 (default: the robot's,
    /// 25 on the iiwa14).
    #[arg(long)]
    horizon: Option<usize>,
    /// Control rate (Hz; default: the robot's, 150 on the iiwa14; on the Panda the nodes'
    /// step follows it).
    #[arg(long)]
    rate: Option<f64>,
    /// The plant's imperfections: `ideal`, `realistic` or `harsh`
    /// (`gmlmpc_sim::closed_loop::PlantProfile`).
    #[arg(long, default_value = "ideal")]
    plant: String,
    /// Seed of the profile's draws (inertial mismatch, noise).
    #[arg(long, default_value_t = 0)]
    seed: u64,
    /// Whether gmL-MPC runs under its do-no-harm monitor.
    #[arg(long, default_value_t = true, action = clap::ArgAction::Set)]
    monitor: bool,
    /// Write the per-tick time series here.
    #[arg(long)]
    csv: Option<PathBuf>,
    /// The plant's physics engine: `builtin` or `mujoco` (needs the cargo feature `mujoco`).
    #[arg(long, default_value = "builtin")]
    engine: Engine,
}

impl Run {
    /// Runs the command.
    pub fn run(self) -> ExitCode {
        match self.execute() {
            Ok(code) => ExitCode::from(code),
            Err((code, message)) => {
                eprintln!("error: {message}");
                ExitCode::from(code)
            }
        }
    }

    fn environment(&self, robot: Robot, kind: TaskKind) -> Result<Environment, String> {
        let panda = robot == Robot::MobilePanda;
        let forbid = |name: &str, given: Option<f64>| match given {
            Some(_) => Err(format!("--{name} does not apply to the {kind} task")),
            None => Ok(()),
        };
        Ok(match kind {
            TaskKind::Carry => {
                forbid("mu", self.mu)?;
                forbid("damping", self.damping)?;
                forbid("stiffness", self.stiffness)?;
                Environment::Payload {
                    mass: self.mass.unwrap_or(if panda { 1.23 } else { 12.0 }),
                }
            }
            TaskKind::Push => {
                forbid("damping", self.damping)?;
                forbid("stiffness", self.stiffness)?;
                match self.mass.unwrap_or(if panda { 15.0 } else { 12.0 }) {
                    0.0 => Environment::None,
                    mass => Environment::Cube {
                        mass,
                        mu: self.mu.unwrap_or(if panda { 0.05 } else { 0.5 }),
                    },
                }
            }
            TaskKind::Door => Environment::Door {
                mass: self.mass.unwrap_or(5.0),
                damping: self.damping.unwrap_or(2.5),
                stiffness: self.stiffness.unwrap_or(12.0),
                mu: self.mu.unwrap_or(0.0),
            },
        })
    }

    fn execute(&self) -> Result<u8, (u8, String)> {
        let input = |m: String| (2, m);
        let kind: TaskKind = self.task.parse().map_err(input)?;
        let robot: Robot = self.robot.parse().map_err(input)?;
        let controller: ControllerKind = self.controller.parse().map_err(input)?;
        let environment = self.environment(robot, kind).map_err(input)?;
        let timing = match self.duration {
            Some(d) => robot
                .timing(kind)
                .with_duration(d)
                .map_err(|e| input(format!("--duration: {e}")))?,
            None => robot.timing(kind),
        };
        let task = Task::on_robot(robot, kind, environment, timing, PlantConfig::default())
            .map_err(|e| input(e.to_string()))?;
        let profile = PlantProfile::from_name(&self.plant)
            .ok_or_else(|| input(format!("--plant: unknown profile `{}`", self.plant)))?;
        let mut config = profile.apply(RunConfig::for_robot(robot, kind), self.seed);
        config.engine = self.engine;
        if let Some(h) = self.horizon {
            config.horizon = h;
        }
        if let Some(rate) = self.rate {
            config.period = 1.0 / rate;
            if robot == Robot::MobilePanda {
                config.node_dt = config.period;
            }
        }
        // On the iiwa14, the bank the experiments give this task (its selection rule is
        // calibrated on experiment 1's): experiment 2's doors with floor friction, else
        // experiment 1's.
        let experiment = match (kind, self.mu) {
            (TaskKind::Door, Some(mu)) if mu > 0.0 => Experiment::Exp2,
            _ => Experiment::Exp1,
        };
        let models = match robot {
            Robot::MobileIiwa14 => {
                Some(baked_models(&bank(experiment, kind)).map_err(|e| (1, e.to_string()))?)
            }
            Robot::MobilePanda => None,
        };
        let mut mixtures = MixtureBank::baked_full_layout_for(robot).map(|m| match &models {
            Some(models) => MixtureBank { tasks: models, ..m },
            None => m,
        });
        if !self.monitor
            && let Some(m) = mixtures.as_mut()
        {
            m.monitor = None;
        }
        let record = run(&task, controller, &config, mixtures.as_ref()).map_err(|e| match e {
            RunError::Horizon(_) | RunError::InvalidConfig(_) | RunError::NoMixtures(_) => {
                input(e.to_string())
            }
            e => (1, e.to_string()),
        })?;
        if let Some(path) = &self.csv {
            let file = File::create(path)
                .map_err(|e| input(format!("--csv: cannot create {}: {e}", path.display())))?;
            record
                .write_csv(BufWriter::new(file))
                .map_err(|e| (1, format!("--csv: cannot write {}: {e}", path.display())))?;
        }
        let s = &record.summary;
        println!(
            "{kind} on {robot} ({}) with {controller} ({environment:?}), {:.1} s at {:.1} Hz, H = {}: {}",
            self.engine,
            record.duration,
            1.0 / config.period,
            config.horizon,
            kind.metric()
        );
        println!(
            "  rmse {:.6}, last third {:.6}, final {:.6}",
            s.rmse, s.rmse_last_third, s.final_error
        );
        let none = || "-".to_string();
        println!(
            "  selected task {}, selection time {} s, selection changes {}",
            s.selected_task.map_or_else(none, |j| {
                let name = mixtures
                    .as_ref()
                    .and_then(|b| b.tasks.get(j))
                    .map(|m| m.task);
                format!("{j} ({})", name.unwrap_or("?"))
            }),
            s.selection_time_s.map_or_else(none, |t| format!("{t:.3}")),
            s.selection_changes
        );
        println!(
            "  solver failures {}, faults {}, torque-limit hits {}, rejected estimates {}{}",
            s.solver_failures,
            s.faults,
            s.torque_limit_hits,
            s.rejected_estimates,
            if s.diverged { ", PLANT DIVERGED" } else { "" }
        );
        Ok(if s.diverged {
            EXIT_DIVERGED
        } else if s.faults > 0 {
            EXIT_FAULTED
        } else {
            0
        })
    }
}
