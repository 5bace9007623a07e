//! The test rig: the example configuration at a test rate, virtual drives on an in-process bus
//! in their own thread, and a lock so that the timing-sensitive tests run one at a time.

#![allow(dead_code)]

use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, Mutex, MutexGuard};
use std::thread::JoinHandle;

use gmlmpc_adapter_linux::config::{Config, ControllerConfig, NV};
use gmlmpc_adapter_linux::controller::Hold;
use gmlmpc_adapter_linux::transport::in_process::{Endpoint, InProcessBus};
use gmlmpc_sim::plant::Environment;
use gmlmpc_vdrives::{Injection, READY, VdriveError, VirtualDrives};

pub const EXAMPLE: &str = include_str!("../../../configs/mobile_panda.toml");

static SERIAL: Mutex<()> = Mutex::new(());

/// Runs timing-sensitive tests one at a time.
pub fn serial() -> MutexGuard<'static, ()> {
    SERIAL.lock().unwrap_or_else(|p| p.into_inner())
}

/// The example configuration at `rate_hz` with supervision timeouts relaxed for a loaded test
/// machine (200 ms heartbeat timeout, 10 periods of feedback), with `replace` applied (pairs
/// of from → to, on the relaxed text).
pub fn config(rate_hz: f64, replace: &[(&str, &str)]) -> Config {
    let relaxed = [
        ("heartbeat_timeout_ms = 20 ", "heartbeat_timeout_ms = 200 "),
        ("feedback_periods = 2 ", "feedback_periods = 10 "),
    ];
    tight_config(rate_hz, &[&relaxed[..], replace].concat())
}

/// The example configuration at `rate_hz` with its own timeouts, with `replace` applied.
pub fn tight_config(rate_hz: f64, replace: &[(&str, &str)]) -> Config {
    let mut text = EXAMPLE.replace("rate_hz = 150.0", &format!("rate_hz = {rate_hz:.1}"));
    for (from, to) in replace {
        assert!(text.contains(from), "{from}");
        text = text.replacen(from, to, 1);
    }
    Config::from_toml(&text).unwrap()
}

/// The configured posture hold.
pub fn hold(config: &Config) -> Hold<NV> {
    let ControllerConfig::Hold { kp, kd } = &config.controller else {
        panic!("the example configuration holds");
    };
    Hold::new(
        config.model().unwrap(),
        kp.clone().try_into().unwrap(),
        kd.clone().try_into().unwrap(),
    )
}

/// Virtual drives running in a thread, and the master's endpoint.
pub struct Rig {
    pub bus: InProcessBus,
    pub master: Option<Endpoint>,
    stop: Arc<AtomicBool>,
    thread: Option<JoinHandle<Result<VirtualDrives<Endpoint>, VdriveError>>>,
}

impl Rig {
    pub fn new(config: &Config, environment: Environment, injections: &[Injection]) -> Rig {
        let bus = InProcessBus::new();
        let master = bus.endpoint();
        let drives = bus.endpoint();
        let stop = Arc::new(AtomicBool::new(false));
        let (c, s, inj) = (config.clone(), Arc::clone(&stop), injections.to_vec());
        let thread = std::thread::spawn(move || {
            let mut vd = VirtualDrives::new(drives, &c, environment, READY, &inj)?;
            vd.run(&s)?;
            Ok(vd)
        });
        Rig {
            bus,
            master: Some(master),
            stop,
            thread: Some(thread),
        }
    }

    pub fn endpoint(&mut self) -> Endpoint {
        self.master.take().expect("one master endpoint")
    }

    /// A flag that kills the drives (their thread ends and unplugs) when raised.
    pub fn kill_switch(&self) -> Arc<AtomicBool> {
        Arc::clone(&self.stop)
    }

    /// Stops the drives and returns them.
    pub fn finish(mut self) -> VirtualDrives<Endpoint> {
        self.stop.store(true, Ordering::Relaxed);
        self.thread.take().unwrap().join().unwrap().unwrap()
    }
}

impl Drop for Rig {
    fn drop(&mut self) {
        self.stop.store(true, Ordering::Relaxed);
        if let Some(t) = self.thread.take() {
            let _ = t.join();
        }
    }
}
