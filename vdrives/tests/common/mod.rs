//! The tests' set-up: the example configuration at a test rate, its posture hold, and a lock
//! so that the timing-sensitive tests run one at a time (on [`gmlmpc_vdrives::rig::Rig`]).

#![allow(dead_code)]

use std::sync::{Mutex, MutexGuard};

use gmlmpc_adapter_linux::config::{Config, ControllerConfig, NV};
use gmlmpc_adapter_linux::controller::Hold;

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
