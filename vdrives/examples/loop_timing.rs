//! Loop timing on the host: the master at a given rate (1 kHz by default) against the virtual
//! drives (mobile Panda carrying 1.23 kg) on the in-process bus, in two threads; prints the
//! cycle latency (SYNC deadline → RPDOs sent) p50/p99/max and the deadline misses, with
//! supervision timeouts relaxed (it measures latency, not faults). The
//! controller is the configuration's (the posture hold of `configs/mobile_panda.toml` by
//! default, standard MPC with `configs/mobile_panda_mpc.toml`, gmL-MPC carrying with
//! `configs/mobile_panda_gml.toml` at its bank's rate).
//!
//! ```text
//! cargo run --release -p gmlmpc-vdrives --example loop_timing -- [RATE_HZ] [SECONDS] [CONFIG]
//! ```

use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};

use gmlmpc_adapter_linux::config::{Config, ControllerConfig, NV};
use gmlmpc_adapter_linux::controller::{CycleController, Hold};
use gmlmpc_adapter_linux::mpc::{Mpc, Source, TaskBank};
use gmlmpc_adapter_linux::reference::load;
use gmlmpc_adapter_linux::run::{Report, run};
use gmlmpc_adapter_linux::transport::in_process::{Endpoint, InProcessBus};
use gmlmpc_sim::plant::Environment;
use gmlmpc_vdrives::{READY, VirtualDrives};

type Error = Box<dyn std::error::Error + Send + Sync>;

fn main() -> Result<(), Error> {
    // The MPC is large: run in a thread with room for it.
    std::thread::Builder::new()
        .stack_size(gmlmpc_vdrives::collect::CONTROLLER_STACK_BYTES)
        .spawn(timing)?
        .join()
        .map_err(|_| "timing thread panicked")?
}

fn timing() -> Result<(), Error> {
    let mut args = std::env::args().skip(1);
    let rate: f64 = args.next().map_or(Ok(1000.0), |a| a.parse())?;
    let seconds: f64 = args.next().map_or(Ok(5.0), |a| a.parse())?;
    let (text, dir) = match args.next() {
        Some(path) => {
            let dir = std::path::Path::new(&path)
                .parent()
                .map(|d| d.to_path_buf());
            (std::fs::read_to_string(&path)?, dir.unwrap_or_default())
        }
        None => (
            include_str!("../../configs/mobile_panda.toml").to_string(),
            concat!(env!("CARGO_MANIFEST_DIR"), "/../configs").into(),
        ),
    };
    let text = with_rate(&text, rate);
    let mut config = Config::from_toml(&text)?;
    let path = match config.reference().map(|r| dir.join(r)) {
        Some(file) => {
            config.set_reference(&file)?;
            Some(Source::Path(load(&file, config.model()?)?))
        }
        None => None,
    };
    let bus = InProcessBus::new();
    let (master, drives) = (bus.endpoint(), bus.endpoint());
    let stop = Arc::new(AtomicBool::new(false));
    let (c, s) = (config.clone(), Arc::clone(&stop));
    let vdrive = std::thread::spawn(move || -> Result<(), String> {
        let env = Environment::Payload { mass: 1.23 };
        let mut vd = VirtualDrives::new(drives, &c, env, READY, &[]).map_err(|e| e.to_string())?;
        vd.run(&s).map_err(|e| e.to_string())
    });
    let cycles = (rate * seconds).round() as u64;
    let model = config.model()?;
    let (name, report) = match &config.controller {
        ControllerConfig::Hold { kp, kd } => {
            let kp: [f64; NV] = kp.clone().try_into().map_err(|_| "kp")?;
            let kd: [f64; NV] = kd.clone().try_into().map_err(|_| "kd")?;
            (
                "posture hold".to_string(),
                go(master, &config, Hold::new(model, kp, kd), cycles)?,
            )
        }
        ControllerConfig::Mpc(m) => {
            let mpc = Mpc::standard(model, m, 1.0 / rate, path)?;
            let name = format!("standard MPC, H = {}", mpc.horizon());
            (name, go(master, &config, mpc, cycles)?)
        }
        ControllerConfig::Gml(g) => {
            let path = path.ok_or("the gml controller needs a reference")?;
            let bank = config.bank()?;
            let mpc = Mpc::gml(model, &TaskBank::baked(&bank), g, config.rate_hz, path)?;
            let name = format!("gmL-MPC, H = {}", bank.profile.horizon);
            (name, go(master, &config, mpc, cycles)?)
        }
    };
    stop.store(true, Ordering::Relaxed);
    vdrive.join().map_err(|_| "vdrive thread panicked")??;
    println!("{rate} Hz, in-process bus, {NV} drives, {name}:");
    println!("{report}");
    Ok(())
}

fn go<C: CycleController<NV>>(
    master: Endpoint,
    config: &Config,
    controller: C,
    cycles: u64,
) -> Result<Report, Error> {
    Ok(run(
        master,
        config,
        controller,
        Some(cycles),
        &AtomicBool::new(false),
    )?)
}

/// `text` with its `rate_hz` line set to `rate`, and supervision relaxed (1 s heartbeat
/// timeout, 100 periods of feedback) so that a loaded machine's hiccup is measured rather than
/// ending the run.
fn with_rate(text: &str, rate: f64) -> String {
    text.lines()
        .map(|l| {
            if l.starts_with("rate_hz") {
                format!("rate_hz = {rate:.1}")
            } else if l.starts_with("heartbeat_timeout_ms") {
                "heartbeat_timeout_ms = 1000".to_string()
            } else if l.starts_with("feedback_periods") {
                "feedback_periods = 100".to_string()
            } else {
                l.to_string()
            }
        })
        .collect::<Vec<_>>()
        .join("\n")
}
