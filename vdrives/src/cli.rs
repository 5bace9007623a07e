//! The `gmlmpc-vdrives` command line: virtual drives on SocketCAN for `gmlmpc run` to drive.
//!
//! ```text
//! gmlmpc-vdrives --config robot.toml [--set KEY=VALUE]... --task carry|pull|none [--mass KG] [--mu MU] [--inject WHAT:JOINT@T]... [--duration S] [--interface IF]
//! ```
//!
//! Exits 0 when stopped (SIGINT, SIGTERM, `--duration`), 2 on a bad configuration or
//! argument, 3 when the CAN interface cannot be opened, 1 when the drives fail; their summary
//! line goes to stdout.

use std::process::ExitCode;

use clap::{Parser, ValueEnum};
use gmlmpc_adapter_linux::cli::{RobotArgs, run_command, stop_flag};
use gmlmpc_adapter_linux::config::{Config, NV};
use gmlmpc_adapter_linux::transport::Transport;
use gmlmpc_adapter_linux::transport::socketcan::{DRIVE_FILTERS, SocketCan};
use gmlmpc_core::algorithms::{forward_kinematics, frame_placement};
use gmlmpc_core::multibody::Data;
use gmlmpc_sim::plant::Environment;

use crate::{Injection, Misbehaviour, READY, VirtualDrives};

/// The environment behind the virtual robot's end effector.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum Task {
    /// Free motion.
    None,
    /// Carry a payload fixed to the flange (`--mass`, default 1.23 kg).
    Carry,
    /// Pull a cart: a 1 m cube on the floor (`--mass`, default 15 kg; `--mu`, default 0.05).
    Pull,
}

/// Virtual CiA 402 drives backed by the simulated plant.
#[derive(Parser, Debug)]
#[command(name = "gmlmpc-vdrives", version, about)]
pub struct Cli {
    /// The robot configuration, its overrides and the interface.
    #[command(flatten)]
    pub robot: RobotArgs,
    /// The environment.
    #[arg(long, value_enum)]
    pub task: Task,
    /// Payload or cart mass (kg).
    #[arg(long)]
    pub mass: Option<f64>,
    /// Cart floor friction.
    #[arg(long)]
    pub mu: Option<f64>,
    /// Misbehave: `fault:J@T`, `silence:J@T`, `mute:J@T`, `disable:J@T` or `start-in-fault:J`
    /// (joint index J, simulated seconds T after every drive is enabled).
    #[arg(long)]
    pub inject: Vec<String>,
    /// Stop after this many seconds.
    #[arg(long)]
    pub duration: Option<f64>,
}

/// Parses `what:J@T`.
pub fn parse_injection(s: &str) -> Result<Injection, String> {
    let bad = || format!("--inject `{s}`: expected WHAT:JOINT@SECONDS or start-in-fault:JOINT");
    let (what, rest) = s.split_once(':').ok_or_else(bad)?;
    let (joint, at) = match rest.split_once('@') {
        Some((j, t)) => (j, t.parse::<f64>().map_err(|_| bad())?),
        None => (rest, 0.0),
    };
    let joint: usize = joint.parse().map_err(|_| bad())?;
    if joint >= NV || !(at.is_finite() && at >= 0.0) {
        return Err(format!(
            "--inject `{s}`: joint must be < {NV}, time finite and ≥ 0"
        ));
    }
    let what = match what {
        "fault" => Misbehaviour::Fault,
        "silence" => Misbehaviour::SilenceHeartbeat,
        "mute" => Misbehaviour::Mute,
        "disable" => Misbehaviour::Disable,
        "start-in-fault" => Misbehaviour::StartInFault,
        _ => return Err(bad()),
    };
    Ok(Injection { joint, at, what })
}

/// Runs the command line; the exit status.
pub fn main() -> ExitCode {
    let cli = Cli::parse();
    run_command("gmlmpc-vdrives", move || execute(cli))
}

fn execute(cli: Cli) -> Result<u8, (u8, String)> {
    let usage = |m: String| (2u8, m);
    let config = cli.robot.load().map_err(usage)?;
    let injections = cli
        .inject
        .iter()
        .map(|s| parse_injection(s))
        .collect::<Result<Vec<_>, _>>()
        .map_err(usage)?;
    let environment = match cli.task {
        Task::None => Environment::None,
        Task::Carry => Environment::Payload {
            mass: cli.mass.unwrap_or(1.23),
        },
        Task::Pull => Environment::Cube {
            mass: cli.mass.unwrap_or(15.0),
            mu: cli.mu.unwrap_or(0.05),
        },
    };
    let stop = stop_flag(cli.duration).map_err(usage)?;
    let mut transport = SocketCan::open(&config.interface).map_err(|e| (3, e.to_string()))?;
    transport
        .set_filters(&DRIVE_FILTERS)
        .map_err(|e| (3, e.to_string()))?;
    let mut vd = VirtualDrives::new(transport, &config, environment, READY, &injections)
        .map_err(|e| (2, e.to_string()))?;
    log::info!(
        "vdrive: {NV} virtual drives on {} ({:?}), {} Hz",
        config.interface,
        environment,
        config.rate_hz
    );
    let result = vd.run(&stop);
    println!("{}", summary(&vd, &config));
    result.map(|()| 0).map_err(|e| (1, e.to_string()))
}

/// The virtual drives' summary line: how long the plant ran and where the end effector went.
fn summary<T: Transport>(vd: &VirtualDrives<T>, config: &Config) -> String {
    let plant = vd.plant();
    let c = vd.counters();
    let q = plant.state().q;
    let q0 = nalgebra::SVector::<f64, NV>::from(*vd.initial_posture());
    let arm = (3..NV).map(|j| (q[j] - q0[j]).abs()).fold(0.0, f64::max);
    let ee = |q: &nalgebra::SVector<f64, NV>| {
        let model = config.model().ok()?;
        let mut data = Box::new(Data::new());
        forward_kinematics(model, &mut data, q);
        let ee = model.frame_index("ee")?;
        frame_placement(model, &data, ee)
            .ok()
            .map(|p| p.translation)
    };
    let moved = match (ee(&q0), ee(&q)) {
        (Some(a), Some(b)) => format!("{:.1} mm", (b - a).norm() * 1e3),
        _ => "?".into(),
    };
    format!(
        "vdrive: {} SYNCs, plant ran {:.3} s ({} periods), {} frames ignored, {} refused by the interface; end effector moved {moved}, largest arm joint change {arm:.4} rad",
        c.syncs,
        plant.time(),
        c.stepped,
        c.ignored,
        c.tx_full
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn injections_parse_and_bad_ones_are_named() {
        assert_eq!(
            parse_injection("fault:4@1.5"),
            Ok(Injection {
                joint: 4,
                at: 1.5,
                what: Misbehaviour::Fault
            })
        );
        assert_eq!(
            parse_injection("start-in-fault:2").unwrap().what,
            Misbehaviour::StartInFault
        );
        for bad in ["fault", "fault:11@1", "boom:1@1", "mute:1@x", "mute:1@-1"] {
            let e = parse_injection(bad).unwrap_err();
            assert!(e.contains(bad), "{e}");
        }
    }

    #[test]
    fn cli_parses() {
        let cli = Cli::try_parse_from([
            "gmlmpc-vdrives",
            "--config",
            "c.toml",
            "--task",
            "pull",
            "--inject",
            "fault:1@2",
        ])
        .unwrap();
        assert_eq!((cli.task, cli.inject.len()), (Task::Pull, 1));
        assert!(Cli::try_parse_from(["gmlmpc-vdrives", "--config", "c.toml"]).is_err());
    }
}
