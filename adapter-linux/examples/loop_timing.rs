//! Loop timing on the host: the master at a given rate (1 kHz by default) against the virtual
//! drives (mobile Panda carrying 1.23 kg) on the in-process bus, in two threads; prints the
//! cycle latency (SYNC deadline → RPDOs sent) p50/p99/max and the deadline misses.
//!
//! ```text
//! cargo run --release -p gmlmpc-adapter-linux --example loop_timing -- [RATE_HZ] [SECONDS]
//! ```

use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};

use gmlmpc_adapter_linux::config::{Config, ControllerConfig};
use gmlmpc_adapter_linux::controller::Hold;
use gmlmpc_adapter_linux::run::run;
use gmlmpc_adapter_linux::transport::in_process::InProcessBus;
use gmlmpc_adapter_linux::vdrive::{READY, VirtualDrives};
use gmlmpc_sim::plant::Environment;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let mut args = std::env::args().skip(1);
    let rate: f64 = args.next().map_or(Ok(1000.0), |a| a.parse())?;
    let seconds: f64 = args.next().map_or(Ok(5.0), |a| a.parse())?;
    let text = include_str!("../../configs/mobile_panda.toml")
        .replace("rate_hz = 150.0", &format!("rate_hz = {rate:.1}"));
    let config = Config::from_toml(&text)?;
    let bus = InProcessBus::new();
    let (master, drives) = (bus.endpoint(), bus.endpoint());
    let stop = Arc::new(AtomicBool::new(false));
    let (c, s) = (config.clone(), Arc::clone(&stop));
    let vdrive = std::thread::spawn(move || -> Result<(), String> {
        let env = Environment::Payload { mass: 1.23 };
        let mut vd = VirtualDrives::new(drives, &c, env, READY, &[]).map_err(|e| e.to_string())?;
        vd.run(&s).map_err(|e| e.to_string())
    });
    let ControllerConfig::Hold { kp, kd } = &config.controller else {
        panic!("the example configuration holds");
    };
    let hold = Hold::new(
        config.model()?,
        kp.clone().try_into().map_err(|_| "kp")?,
        kd.clone().try_into().map_err(|_| "kd")?,
    );
    let cycles = (rate * seconds).round() as u64;
    let report = run(master, &config, hold, Some(cycles), &AtomicBool::new(false))?;
    stop.store(true, Ordering::Relaxed);
    vdrive.join().map_err(|_| "vdrive thread panicked")??;
    println!(
        "{rate} Hz, in-process bus, {NV} drives, posture hold:",
        NV = 10
    );
    println!("{report}");
    Ok(())
}
