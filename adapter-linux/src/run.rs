//! `gmlmpc run`: bring-up, the cyclic loop, the reaction to how it ended, and the report.
//!
//! The exit status says why the run ended: 0 stopped on request (signal, `--duration`), the
//! supervision faults' statuses 10–19 ([`crate::supervision`]), and [`MasterError::exit_code`]
//! for failures before the loop (2 configuration, 3 CAN interface, 4 SDO, 5 bring-up);
//! `gmlmpc run --help` lists them all.

use std::fmt;
use std::sync::atomic::AtomicBool;

use crate::config::{Config, NV};
use crate::controller::CycleController;
use crate::cyclic::{Cyclic, Ending};
use crate::master::{Counters, Master, MasterError, ShutdownKind, ShutdownOutcome};
use crate::supervision::Reaction;
use crate::timing::LatencyStats;
use crate::transport::Transport;

/// What a run did.
pub struct Report {
    /// How the loop ended.
    pub ending: Ending,
    /// How the final shutdown went.
    pub shutdown: ShutdownOutcome,
    /// Cycle latencies.
    pub latency: LatencyStats,
    /// Frame statistics.
    pub counters: Counters,
    /// The longest heartbeat silence of any drive during the loop.
    pub longest_silence: std::time::Duration,
    /// Cycles with the controller's safe command held.
    pub held: u64,
    /// Joint names.
    pub names: [String; NV],
    /// The last measured positions.
    pub q: [f64; NV],
    /// The controller's task error and estimate ([`CycleController::report`]), if any.
    pub controller: Option<crate::controller::TaskReport>,
}

impl Report {
    /// The process exit status.
    pub fn exit_code(&self) -> u8 {
        match self.ending {
            Ending::Stopped => 0,
            Ending::Fault(f) => f.exit_code(),
        }
    }
}

impl fmt::Display for Report {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let c = &self.counters;
        writeln!(f, "loop: {}", self.latency)?;
        if let Some(line) = &self.controller {
            writeln!(f, "{line}")?;
        }
        writeln!(
            f,
            "heartbeats: longest silence {:.1} ms",
            self.longest_silence.as_secs_f64() * 1e3
        )?;
        writeln!(
            f,
            "frames: {} received, {} malformed, {} unexpected (ignored), {} error frames, {} tx-full; {} SYNCs; {} cycles held",
            c.received, c.malformed, c.unexpected, c.bus_errors, c.tx_full, c.syncs, self.held
        )?;
        let end = match &self.ending {
            Ending::Stopped => "stopped on request".to_string(),
            Ending::Fault(fault) => format!(
                "fault: {} -> {:?}",
                fault.named(&self.names),
                fault.reaction()
            ),
        };
        write!(
            f,
            "end: {end}; {}/{NV} drives responsive, {}; exit status {}",
            self.shutdown.responsive,
            if self.shutdown.disabled {
                "drives disabled"
            } else {
                "NOT all confirmed disabled"
            },
            self.exit_code()
        )
    }
}

/// Runs `controller` on the drives of `config` over `transport`: bring-up, the loop until
/// `stop` or `cycles`, then the safe state the ending calls for.
pub fn run<T: Transport, C: CycleController<NV>>(
    transport: T,
    config: &Config,
    mut controller: C,
    cycles: Option<u64>,
    stop: &AtomicBool,
) -> Result<Report, MasterError> {
    let mut master = Master::new(transport, config)?;
    if let Err(e) = master.bring_up(&mut controller, stop) {
        log::error!("{e}");
        // Leave every drive that did come up disabled.
        if let Err(s) = master.shutdown(ShutdownKind::Disable) {
            log::error!("shutdown after failed bring-up: {s}");
        }
        return Err(e);
    }
    let mut cyclic = Cyclic::new(&master, controller, config);
    log::info!(
        "loop: {} Hz ({} µs period)",
        config.rate_hz,
        master.period().as_micros()
    );
    let ending = cyclic.run(&mut master, cycles, stop)?;
    let kind = match ending {
        Ending::Fault(f) if f.reaction() == Reaction::Disable => ShutdownKind::Disable,
        _ => ShutdownKind::QuickStopThenDisable,
    };
    let shutdown = master.shutdown(kind)?;
    let (q, _) = cyclic.measurement();
    let (q, held) = (*q, cyclic.held_cycles());
    let longest_silence = cyclic.longest_silence();
    let controller = cyclic.controller().report();
    Ok(Report {
        controller,
        ending,
        shutdown,
        q,
        held,
        longest_silence,
        counters: *master.counters(),
        names: master.names().clone(),
        latency: cyclic.into_latency(),
    })
}
