//! The `gmlmpc` command line.
//!
//! ```text
//! gmlmpc run     --config robot.toml [--set KEY=VALUE]... [--reference FILE | --stream ADDR] [--record FILE --label K=V,...] [--duration S] [--cycles N] [--interface IF]
//! gmlmpc monitor --config robot.toml [--set KEY=VALUE]... [--duration S] [--interface IF]
//! gmlmpc noise   --interface IF --kind malformed|unexpected|flood [--rate HZ] [--duration S]
//! ```
//!
//! `run` exits 0 when stopped on request (SIGINT, SIGTERM, `--duration`, `--cycles`), else with the status
//! of the fault that ended it ([`crate::supervision`]) or of the failure before the loop
//! ([`crate::master::MasterError::exit_code`]). Logging goes to stderr (`RUST_LOG` sets the
//! level, `info` by default); the run's report goes to stdout. The virtual drives to run it
//! against are the `gmlmpc-vdrives` program (crate `gmlmpc-vdrives`), which shares
//! [`RobotArgs`] and [`run_command`].

use std::io::Write as _;
use std::path::PathBuf;
use std::process::ExitCode;
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::{Duration, Instant};

use clap::{Args, Parser, Subcommand, ValueEnum};
use gmlmpc_canopen::CanFrame;

use crate::config::{Config, ControllerConfig, NV};
use crate::controller::{CycleController, Hold};
use crate::monitor::{Monitor, stamp};
use crate::mpc::{Mpc, Source, TaskBank};
use crate::record::{Labels, Recorder};
use crate::transport::socketcan::{MASTER_FILTERS, SocketCan};
use crate::transport::{Received, Transport};

/// The hardware link of gmL-MPC: CiA 402 over SocketCAN.
#[derive(Parser, Debug)]
#[command(name = "gmlmpc", version, about)]
pub struct Cli {
    /// What to do.
    #[command(subcommand)]
    pub command: Command,
}

/// Frames `gmlmpc noise` sends.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum NoiseKind {
    /// No valid CANopen frame: unassigned identifiers, wrong lengths, unknown states.
    Malformed,
    /// Valid CANopen frames for nodes the master does not know.
    Unexpected,
    /// Lowest-priority frames (0x7FF) as fast as the bus takes them.
    Flood,
}

/// The robot's configuration, as `run`, `monitor` and `gmlmpc-vdrives` take it.
#[derive(Args, Debug)]
pub struct RobotArgs {
    /// The robot configuration (TOML).
    #[arg(long)]
    config: PathBuf,
    /// Use this CAN interface instead of the configured one.
    #[arg(long)]
    interface: Option<String>,
    /// Override a key of the configuration, e.g. `--set timeouts.sdo_ms=1000` (a dotted path
    /// of tables; a value that is not TOML is a string); repeatable.
    #[arg(long = "set", value_name = "KEY=VALUE")]
    set: Vec<String>,
}

impl RobotArgs {
    /// The configuration file with the overrides and the interface applied.
    pub fn load(self) -> Result<Config, String> {
        let mut config = Config::load_with(&self.config, &self.set).map_err(|e| e.to_string())?;
        if let Some(i) = self.interface {
            config.interface = i;
        }
        Ok(config)
    }
}

/// The subcommands.
#[derive(Subcommand, Debug)]
pub enum Command {
    /// Bring the drives up, run the controller loop, stop them safely.
    #[command(after_help = EXIT_STATUSES)]
    Run {
        /// The robot configuration, its overrides and the interface.
        #[command(flatten)]
        robot: RobotArgs,
        /// Stop after this many seconds of loop.
        #[arg(long)]
        duration: Option<f64>,
        /// Stop after this many cycles of loop (e.g. a task's length at the control rate
        /// when the cycles overrun their period, as in an emulated VM).
        #[arg(long)]
        cycles: Option<u64>,
        /// Follow this reference (CSV of timed joint waypoints, `docs/gmlmpc-cli.md`) instead
        /// of the configured `controller.reference`.
        #[arg(long, conflicts_with = "stream")]
        reference: Option<PathBuf>,
        /// Follow joint setpoints streamed to this UDP address (`host:port` to bind; the
        /// datagram of `docs/gmlmpc-cli.md`) instead of a reference file.
        #[arg(long)]
        stream: Option<String>,
        /// Write a row per tick (the measurement, the command, e_x and the labels) to this
        /// CSV file, training data for `models-gen train-bank --recordings`.
        #[arg(long, requires = "label")]
        record: Option<PathBuf>,
        /// The run's declared environment, e.g. `task=carry,model=carry_m1.2,mass=1.2`
        /// (`docs/gmlmpc-cli.md`).
        #[arg(long, requires = "record")]
        label: Option<Labels>,
    },
    /// Print the bus decoded in joint units.
    Monitor {
        /// The robot configuration, its overrides and the interface.
        #[command(flatten)]
        robot: RobotArgs,
        /// Stop after this many seconds.
        #[arg(long)]
        duration: Option<f64>,
    },
    /// Put malformed, unexpected or flooding frames on a bus (for the fault tests).
    Noise {
        /// The CAN interface.
        #[arg(long)]
        interface: String,
        /// Which frames.
        #[arg(long, value_enum)]
        kind: NoiseKind,
        /// Bursts per second (a flood sends 20 frames a burst).
        #[arg(long, default_value_t = 200.0)]
        rate: f64,
        /// Stop after this many seconds.
        #[arg(long, default_value_t = 1.0)]
        duration: f64,
    },
}

/// The exit statuses of `gmlmpc run`.
const EXIT_STATUSES: &str = "Exit status: 0 stopped on request (SIGINT, SIGTERM, --duration, --cycles); \
2 bad configuration; 3 CAN interface; 4 SDO; 5 bring-up; 6 non-finite command; \
10 heartbeat lost; 11 feedback stale; 12 emergency; 13 bus-off; 14 CAN error frame; \
15 a drive left operation enabled; 16 a drive left NMT operational; 17 non-finite reading; \
18 controller failures; 19 deadline misses.";

/// Stack of the thread that runs a command (the MPC's tick needs more than the default).
const STACK: usize = 64 << 20;

/// A flag raised by SIGINT, SIGTERM or after `duration` seconds.
pub fn stop_flag(duration: Option<f64>) -> Result<Arc<AtomicBool>, String> {
    let stop = Arc::new(AtomicBool::new(false));
    for sig in [signal_hook::consts::SIGINT, signal_hook::consts::SIGTERM] {
        signal_hook::flag::register(sig, Arc::clone(&stop))
            .map_err(|e| format!("cannot install signal handler: {e}"))?;
    }
    if let Some(d) = duration {
        if !(d.is_finite() && d >= 0.0) {
            return Err(format!("--duration {d}: must be finite and ≥ 0"));
        }
        let s = Arc::clone(&stop);
        std::thread::spawn(move || {
            std::thread::sleep(Duration::from_secs_f64(d));
            s.store(true, Ordering::Relaxed);
        });
    }
    Ok(stop)
}

/// Runs the command line; the exit status.
pub fn main() -> ExitCode {
    let cli = Cli::parse();
    run_command("gmlmpc", move || execute(cli.command))
}

/// Runs `command` of program `name` with logging to stderr (`RUST_LOG`, `info` by default)
/// in a worker thread with a large stack; its status, or its error printed as one line
/// `name: message` with its status.
pub fn run_command(
    name: &'static str,
    command: impl FnOnce() -> Result<u8, (u8, String)> + Send + 'static,
) -> ExitCode {
    env_logger::Builder::from_env(env_logger::Env::default().default_filter_or("info"))
        .format_timestamp_millis()
        .init();
    // The MPC (about 0.5 MB at H = 10) is built on the stack before it is boxed, and its tick
    // keeps large temporaries: run everything in a thread with room for both.
    let worker = std::thread::Builder::new()
        .name(name.into())
        .stack_size(STACK)
        .spawn(command);
    let result = match worker.map(|w| w.join()) {
        Ok(Ok(result)) => result,
        Ok(Err(_)) => Err((1, "internal error: the worker thread panicked".into())),
        Err(e) => Err((1, format!("cannot start the worker thread: {e}"))),
    };
    match result {
        Ok(code) => ExitCode::from(code),
        Err((code, msg)) => {
            eprintln!("{name}: {msg}");
            ExitCode::from(code)
        }
    }
}

fn execute(command: Command) -> Result<u8, (u8, String)> {
    let usage = |m: String| (2u8, m);
    match command {
        Command::Run {
            robot,
            duration,
            cycles,
            reference,
            stream,
            record,
            label,
        } => {
            let mut config = robot.load().map_err(usage)?;
            if let Some(r) = &reference {
                config.set_reference(r).map_err(|e| usage(e.to_string()))?;
            }
            if let Some(s) = &stream {
                config.set_stream(s).map_err(|e| usage(e.to_string()))?;
            }
            let model = config.model().map_err(|e| usage(e.to_string()))?;
            let source = match &config.controller {
                ControllerConfig::Mpc(m) | ControllerConfig::Gml(m) => {
                    Source::open(m, model).map_err(usage)?
                }
                ControllerConfig::Hold { .. } => None,
            };
            let recorder = match (&record, &label, &config.controller) {
                (Some(_), _, ControllerConfig::Hold { .. }) => {
                    return Err(usage("--record: the hold controller has no e_x".into()));
                }
                (Some(path), Some(labels), _) => Some(
                    Recorder::create(path, model, labels)
                        .map_err(|e| usage(format!("--record {}: {e}", path.display())))?,
                ),
                _ => None,
            };
            let stop = stop_flag(duration).map_err(usage)?;
            let mut transport =
                SocketCan::open(&config.interface).map_err(|e| (3, e.to_string()))?;
            transport
                .set_filters(&MASTER_FILTERS)
                .map_err(|e| (3, e.to_string()))?;
            if let Some(p) = config.realtime_priority {
                match crate::rt::enable_realtime(p) {
                    Ok(()) => log::info!("SCHED_FIFO priority {p}, memory locked"),
                    Err(e) => log::warn!("no real-time scheduling ({e}); running best effort"),
                }
            }
            let period = 1.0 / config.rate_hz;
            match &config.controller {
                ControllerConfig::Hold { kp, kd } => {
                    let hold = Hold::new(
                        model,
                        kp.clone()
                            .try_into()
                            .map_err(|_| usage("controller.kp".into()))?,
                        kd.clone()
                            .try_into()
                            .map_err(|_| usage("controller.kd".into()))?,
                    );
                    run_and_report(transport, &config, hold, cycles, &stop)
                }
                ControllerConfig::Mpc(m) => {
                    let mut mpc = Mpc::standard(model, m, period, source)
                        .map_err(|e| usage(e.to_string()))?;
                    if let Some(r) = recorder {
                        mpc.record(r);
                    }
                    log::info!("controller: standard MPC, horizon {} nodes", mpc.horizon());
                    run_and_report(transport, &config, mpc, cycles, &stop)
                }
                ControllerConfig::Gml(g) => {
                    let bank = config.bank().map_err(|e| usage(e.to_string()))?;
                    let source = source.ok_or_else(|| usage("gml: no reference".into()))?;
                    let mut mpc =
                        Mpc::gml(model, &TaskBank::baked(&bank), g, config.rate_hz, source)
                            .map_err(|e| usage(e.to_string()))?;
                    if let Some(r) = recorder {
                        mpc.record(r);
                    }
                    log::info!(
                        "controller: gmL-MPC on the {} bank following {}, horizon {} nodes",
                        bank.robot,
                        g.reference
                            .as_deref()
                            .or(g.stream.as_deref())
                            .unwrap_or("?"),
                        mpc.horizon()
                    );
                    run_and_report(transport, &config, mpc, cycles, &stop)
                }
            }
        }
        Command::Monitor { robot, duration } => {
            let config = robot.load().map_err(usage)?;
            let stop = stop_flag(duration).map_err(usage)?;
            let monitor = Monitor::new(&config).map_err(|e| usage(e.to_string()))?;
            let mut t = SocketCan::open(&config.interface).map_err(|e| (3, e.to_string()))?;
            let start = Instant::now();
            // Buffered, flushed when the bus is quiet for 100 ms and at the end: a line-buffered
            // stdout costs a write per frame and falls behind a busy bus.
            let mut out = std::io::BufWriter::new(std::io::stdout().lock());
            let io = |e: std::io::Error| (1, format!("cannot write to stdout: {e}"));
            while !stop.load(Ordering::Relaxed) {
                match t.recv_until(Instant::now() + Duration::from_millis(100)) {
                    Ok(Some(Received::Frame(f))) => {
                        writeln!(out, "{} {}", stamp(start), monitor.describe(&f)).map_err(io)?
                    }
                    Ok(Some(Received::Bus(e))) => {
                        writeln!(out, "{} {e}", stamp(start)).map_err(io)?
                    }
                    Ok(None) => out.flush().map_err(io)?,
                    Err(e) => return Err((3, e.to_string())),
                }
            }
            out.flush().map_err(io)?;
            Ok(0)
        }
        Command::Noise {
            interface,
            kind,
            rate,
            duration,
        } => {
            if !(rate.is_finite() && rate > 0.0) {
                return Err(usage(format!("--rate {rate}: must be finite and > 0")));
            }
            let stop = stop_flag(Some(duration)).map_err(usage)?;
            let mut t = SocketCan::open(&interface).map_err(|e| (3, e.to_string()))?;
            let frames = noise_frames(kind);
            let burst = if kind == NoiseKind::Flood { 20 } else { 1 };
            let (mut sent, mut dropped) = (0u64, 0u64);
            let period = Duration::from_secs_f64(1.0 / rate);
            let mut next = Instant::now();
            while !stop.load(Ordering::Relaxed) {
                for f in frames.iter().cycle().take(frames.len() * burst) {
                    match t.send(f) {
                        Ok(()) => sent += 1,
                        Err(_) => dropped += 1,
                    }
                }
                next += period;
                crate::clock::sleep_until(next);
            }
            println!("noise: {sent} {kind:?} frames sent, {dropped} refused by the interface");
            Ok(0)
        }
    }
}

/// Runs the loop and prints its report; the exit status.
fn run_and_report<C: CycleController<NV>>(
    transport: SocketCan,
    config: &Config,
    controller: C,
    cycles: Option<u64>,
    stop: &AtomicBool,
) -> Result<u8, (u8, String)> {
    let report = crate::run::run(transport, config, controller, cycles, stop)
        .map_err(|e| (e.exit_code(), e.to_string()))?;
    println!("{report}");
    Ok(report.exit_code())
}

/// The frames of a noise kind.
pub fn noise_frames(kind: NoiseKind) -> Vec<CanFrame> {
    let frames: &[(u16, &[u8])] = match kind {
        NoiseKind::Malformed => &[
            (0x7FF, &[0xFF; 8]),    // unassigned identifier
            (0x185, &[1, 2, 3]),    // TPDO1 of node 5, wrong length
            (0x704, &[0x42]),       // heartbeat with no such NMT state
            (0x000, &[0x07, 0x01]), // NMT with no such command
            (0x084, &[1, 2, 3]),    // EMCY of the wrong length
        ],
        NoiseKind::Unexpected => &[
            (0x1E3, &[0x37, 0x02, 0, 0, 0, 0]),          // TPDO1 of node 99
            (0x763, &[0x05]),                            // heartbeat of node 99
            (0x5E3, &[0x60, 0x40, 0x60, 0, 0, 0, 0, 0]), // SDO response of node 99
            (0x383, &[1, 2]),                            // TPDO3 of node 3 (unmapped)
        ],
        NoiseKind::Flood => &[(0x7FF, &[0xAA; 8])],
    };
    frames
        .iter()
        .filter_map(|&(id, data)| CanFrame::standard(embedded_can::StandardId::new(id)?, data))
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn noise_is_what_it_says() {
        use gmlmpc_canopen::Message;
        assert_eq!(noise_frames(NoiseKind::Malformed).len(), 5);
        assert_eq!(noise_frames(NoiseKind::Unexpected).len(), 4);
        for f in noise_frames(NoiseKind::Malformed) {
            assert!(Message::decode(&f).is_err(), "{f:?}");
        }
        for f in noise_frames(NoiseKind::Unexpected) {
            assert!(Message::decode(&f).is_ok(), "{f:?}");
        }
    }

    #[test]
    fn cli_parses() {
        let cli =
            Cli::try_parse_from(["gmlmpc", "run", "--config", "c.toml", "--cycles", "4"]).unwrap();
        assert!(matches!(
            cli.command,
            Command::Run {
                cycles: Some(4),
                ..
            }
        ));
        assert!(Cli::try_parse_from(["gmlmpc", "run"]).is_err());
    }
}
