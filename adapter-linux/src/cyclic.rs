//! The cyclic loop: once per period, on an absolute-deadline clock,
//!
//! 1. SYNC: the drives latch the set-points sent in the previous cycle and sample;
//! 2. collect every drive's TPDOs (statusword, position, velocity, torque) until all are in or
//!    `timeouts.feedback_window` of the period has passed;
//! 3. supervise ([`Supervisor::check`]): a fault ends the loop with its reaction;
//! 4. run the controller on the measurement (on failure hold its safe command, gravity
//!    compensation, for at most `hold_cycles` cycles);
//! 5. base torques → velocities by admittance for the velocity-driven joints;
//! 6. send each drive its RPDO1 (controlword "enable operation", target torque or velocity);
//! 7. record the cycle's latency (its start, the deadline or later if the previous cycle
//!    overran, to RPDOs sent) and whether it missed its absolute deadline (RPDOs after the
//!    next cycle's start), then take in frames until the next deadline.
//!
//! Nothing in a cycle allocates (the `no_alloc` test counts): the arrays are fixed, the
//! statistics are a histogram allocated up front, and logging happens only on events.

use std::sync::atomic::{AtomicBool, Ordering};
use std::time::{Duration, Instant};

use gmlmpc_canopen::cia402::Command;

use crate::admittance::Admittance;
use crate::clock::PeriodicClock;
use crate::config::{Config, DriveMode, NV};
use crate::controller::{CycleController, JointState};
use crate::master::{Master, MasterError};
use crate::supervision::{Fault, Supervisor};
use crate::timing::LatencyStats;
use crate::transport::Transport;

/// Number of base joints (x, y, yaw) that admittance control may drive.
pub const BASE: usize = 3;

/// Why the loop returned.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Ending {
    /// The stop flag was raised (signal) or the requested number of cycles ran.
    Stopped,
    /// A supervised fault; its [`Fault::reaction`] is due.
    Fault(Fault),
}

/// The loop's state between calls of [`Cyclic::run`].
pub struct Cyclic<C> {
    controller: C,
    supervisor: Supervisor,
    admittance: Option<Admittance<BASE>>,
    velocity_driven: [bool; NV],
    clock: PeriodicClock,
    latency: LatencyStats,
    hold_cycles: u32,
    deadline_misses: u32,
    failures: u32,
    held: u64,
    q: [f64; NV],
    v: [f64; NV],
    tau: [f64; NV],
    vel: [f64; NV],
}

impl<C: CycleController<NV>> Cyclic<C> {
    /// A loop of `controller` over `master`'s drives, whose first cycle starts now.
    pub fn new<T: Transport>(master: &Master<T>, controller: C, config: &Config) -> Self {
        let t = master.timeouts();
        let velocity_driven = std::array::from_fn(|j| {
            master.links()[j].drive.mode == DriveMode::Velocity && j < BASE
        });
        let mut admittance = config.admittance.as_ref().map(|a| {
            let m = std::array::from_fn(|i| a.mass.get(i).copied().unwrap_or(1.0));
            let d = std::array::from_fn(|i| a.damping.get(i).copied().unwrap_or(0.0));
            Admittance::new(m, d)
        });
        let (mut q, mut v) = ([0.0; NV], [0.0; NV]);
        master.measurement(&mut q, &mut v);
        if let Some(a) = admittance.as_mut() {
            a.reset(&std::array::from_fn(|i| v[i]));
        }
        Cyclic {
            controller,
            supervisor: Supervisor::new(
                Duration::from_millis(u64::from(t.heartbeat_timeout_ms)),
                t.feedback_periods,
                master.cycle(),
            ),
            admittance,
            velocity_driven,
            clock: PeriodicClock::start(master.period()),
            latency: LatencyStats::new(),
            hold_cycles: config.supervision.hold_cycles,
            deadline_misses: config.supervision.deadline_misses,
            failures: 0,
            held: 0,
            q,
            v,
            tau: [0.0; NV],
            vel: [0.0; NV],
        }
    }

    /// The cycle latencies so far (cycle start to RPDOs sent).
    pub fn latency(&self) -> &LatencyStats {
        &self.latency
    }

    /// The latency statistics, consuming the loop.
    pub fn into_latency(self) -> LatencyStats {
        self.latency
    }

    /// The longest heartbeat silence seen.
    pub fn longest_silence(&self) -> Duration {
        self.supervisor.longest_silence()
    }

    /// Cycles in which the controller failed and its safe command was held.
    pub fn held_cycles(&self) -> u64 {
        self.held
    }

    /// The controller.
    pub fn controller(&self) -> &C {
        &self.controller
    }

    /// The last measurement.
    pub fn measurement(&self) -> (&[f64; NV], &[f64; NV]) {
        (&self.q, &self.v)
    }

    /// The last torque command.
    pub fn torque(&self) -> &[f64; NV] {
        &self.tau
    }

    /// Runs until `stop` is raised, `cycles` cycles have run (if given), or a fault.
    pub fn run<T: Transport>(
        &mut self,
        master: &mut Master<T>,
        cycles: Option<u64>,
        stop: &AtomicBool,
    ) -> Result<Ending, MasterError> {
        let period = self.clock.period();
        let h = period.as_secs_f64();
        let enable = [Command::EnableOperation.controlword(); NV];
        let mut ran = 0u64;
        loop {
            if stop.load(Ordering::Relaxed) || cycles.is_some_and(|n| ran >= n) {
                return Ok(Ending::Stopped);
            }
            let start = self.clock.now_deadline();
            // A late cycle (the previous one overran) begins when it can: its latency is the
            // work from then on, its deadline stays the absolute one.
            let begun = Instant::now().max(start);
            master.sync()?;
            // The window counts from the SYNC actually sent, so that a late cycle still waits.
            let window = period.mul_f64(master.timeouts().feedback_window);
            master.collect_feedback(begun + window)?;
            master.measurement(&mut self.q, &mut self.v);
            let event = master.take_bus_event();
            let now = Instant::now();
            if let Some(fault) =
                self.supervisor
                    .check(master.links(), event, master.cycle(), now, &self.q, &self.v)
            {
                log::error!("{}", fault.named(master.names()));
                return Ok(Ending::Fault(fault));
            }
            let state = JointState {
                t: self.clock.time(),
                q: self.q,
                v: self.v,
            };
            match self.controller.command(&state, &mut self.tau) {
                Ok(()) => {
                    if self.failures > 0 {
                        log::info!("controller recovered after {} cycles", self.failures);
                    }
                    self.failures = 0;
                }
                Err(e) => {
                    self.failures += 1;
                    self.held += 1;
                    if self.failures == 1 {
                        log::warn!("controller failed ({e}): holding gravity compensation");
                    }
                    if self.failures > self.hold_cycles {
                        let fault = Fault::Controller {
                            cycles: self.failures,
                        };
                        log::error!("{} (last: {e})", fault.named(master.names()));
                        return Ok(Ending::Fault(fault));
                    }
                }
            }
            if let Some(a) = self.admittance.as_mut() {
                let base = a.step(&std::array::from_fn(|i| self.tau[i]), h);
                for j in 0..BASE {
                    if self.velocity_driven[j] {
                        self.vel[j] = base[j];
                    }
                }
            }
            master.send_setpoints(&enable, &self.tau, &self.vel)?;
            let done = Instant::now();
            let streak = self
                .latency
                .record(done.saturating_duration_since(begun), done > start + period);
            if self.deadline_misses > 0 && streak >= self.deadline_misses {
                let fault = Fault::Deadlines { misses: streak };
                log::error!("{}", fault.named(master.names()));
                return Ok(Ending::Fault(fault));
            }
            ran += 1;
            master.idle_until(self.clock.advance())?;
        }
    }
}
