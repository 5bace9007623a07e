//! Supervision: what can go wrong in the cyclic loop, how it is detected, and the defined
//! reaction to each, logged through `log`, with a distinct exit status when the run ends.
//!
//! | fault | detected when | reaction | exit |
//! |---|---|---|---|
//! | [`Fault::HeartbeatLost`] | no heartbeat for `heartbeat_timeout_ms` | quick stop | 10 |
//! | [`Fault::FeedbackStale`] | TPDOs missing for more than `feedback_periods` periods | quick stop | 11 |
//! | [`Fault::Emergency`] | an EMCY with a non-zero code | quick stop | 12 |
//! | [`Fault::BusOff`] | a bus-off error frame | disable | 13 |
//! | [`Fault::BusError`] | any other CAN error frame | quick stop | 14 |
//! | [`Fault::LeftOperationEnabled`] | a statusword outside operation enabled | quick stop | 15 |
//! | [`Fault::NmtState`] | a heartbeat in another NMT state than operational | quick stop | 16 |
//! | [`Fault::NonFiniteReading`] | a joint position or velocity not finite | quick stop | 17 |
//! | [`Fault::Controller`] | the controller failed `hold_cycles` cycles in a row | quick stop | 18 |
//! | [`Fault::Deadlines`] | `deadline_misses` missed deadlines in a row | quick stop | 19 |
//!
//! A single controller failure is held: the drives get the controller's safe command (gravity
//! compensation) for that cycle ([`Reaction::HoldGravity`]); only a run of them is a fault.
//! Quick stop brakes every responsive drive to standstill and then disables it
//! ([`crate::master::Master::shutdown`]); after bus-off the master cannot command a quick stop,
//! so it disables (what a drive does by itself on losing its master's SYNC and heartbeat).

use std::fmt;
use std::time::{Duration, Instant};

use gmlmpc_canopen::cia402::PowerState;
use gmlmpc_canopen::nmt::NmtState;

use crate::config::NV;
use crate::master::DriveLink;
use crate::transport::BusEvent;

/// The defined reactions, mildest first.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord)]
pub enum Reaction {
    /// Send the controller's safe command (gravity compensation) this cycle, keep running.
    HoldGravity,
    /// Quick stop every responsive drive, then disable; end the run.
    QuickStop,
    /// Disable every drive at once; end the run.
    Disable,
}

/// A fault that ends the run. `joint` fields are indices in the model's joint order.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Fault {
    /// A drive's heartbeat stopped.
    HeartbeatLost {
        /// The joint.
        joint: usize,
        /// Silence so far.
        silent: Duration,
    },
    /// A drive's TPDOs stopped.
    FeedbackStale {
        /// The joint.
        joint: usize,
        /// Periods since its last complete feedback.
        periods: u64,
    },
    /// A drive reported an emergency.
    Emergency {
        /// The joint.
        joint: usize,
        /// The EMCY error code.
        code: u16,
    },
    /// The CAN controller went bus-off.
    BusOff,
    /// A CAN error frame.
    BusError {
        /// Its class bits.
        class: u32,
    },
    /// A drive left operation enabled.
    LeftOperationEnabled {
        /// The joint.
        joint: usize,
        /// Its state now, `None` for a statusword matching no state.
        state: Option<PowerState>,
    },
    /// A drive's heartbeat reports another NMT state than operational.
    NmtState {
        /// The joint.
        joint: usize,
        /// Its NMT state.
        state: NmtState,
    },
    /// A joint position or velocity was NaN or infinite.
    NonFiniteReading {
        /// The joint.
        joint: usize,
    },
    /// The controller failed this many cycles in a row.
    Controller {
        /// Consecutive failures.
        cycles: u32,
    },
    /// This many deadlines were missed in a row.
    Deadlines {
        /// Consecutive misses.
        misses: u32,
    },
}

impl Fault {
    /// The reaction to this fault.
    pub fn reaction(&self) -> Reaction {
        match self {
            Fault::BusOff => Reaction::Disable,
            _ => Reaction::QuickStop,
        }
    }

    /// The process exit status of a run ended by this fault.
    pub fn exit_code(&self) -> u8 {
        match self {
            Fault::HeartbeatLost { .. } => 10,
            Fault::FeedbackStale { .. } => 11,
            Fault::Emergency { .. } => 12,
            Fault::BusOff => 13,
            Fault::BusError { .. } => 14,
            Fault::LeftOperationEnabled { .. } => 15,
            Fault::NmtState { .. } => 16,
            Fault::NonFiniteReading { .. } => 17,
            Fault::Controller { .. } => 18,
            Fault::Deadlines { .. } => 19,
        }
    }

    /// The fault with joint indices replaced by names, for messages.
    pub fn named<'a>(&'a self, names: &'a [String; NV]) -> Named<'a> {
        Named { fault: self, names }
    }
}

/// A [`Fault`] displayed with joint names.
pub struct Named<'a> {
    fault: &'a Fault,
    names: &'a [String; NV],
}

impl fmt::Display for Named<'_> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let name = |j: usize| self.names.get(j).map_or("?", String::as_str);
        match *self.fault {
            Fault::HeartbeatLost { joint, silent } => write!(
                f,
                "heartbeat lost: joint `{}` silent for {:.1} ms",
                name(joint),
                silent.as_secs_f64() * 1e3
            ),
            Fault::FeedbackStale { joint, periods } => write!(
                f,
                "feedback stale: joint `{}` sent no TPDOs for {periods} periods",
                name(joint)
            ),
            Fault::Emergency { joint, code } => {
                write!(f, "emergency {code:#06x} from joint `{}`", name(joint))
            }
            Fault::BusOff => write!(f, "CAN bus-off"),
            Fault::BusError { class } => write!(f, "CAN error frame (class {class:#x})"),
            Fault::LeftOperationEnabled { joint, state } => match state {
                Some(s) => write!(f, "joint `{}` left operation enabled: now {s}", name(joint)),
                None => write!(
                    f,
                    "joint `{}` left operation enabled: undefined statusword",
                    name(joint)
                ),
            },
            Fault::NmtState { joint, state } => write!(
                f,
                "joint `{}` is no longer NMT operational ({state:?})",
                name(joint)
            ),
            Fault::NonFiniteReading { joint } => {
                write!(f, "non-finite reading of joint `{}`", name(joint))
            }
            Fault::Controller { cycles } => {
                write!(f, "controller failed {cycles} cycles in a row")
            }
            Fault::Deadlines { misses } => write!(f, "{misses} deadlines missed in a row"),
        }
    }
}

/// The per-cycle checks of the drives' state.
#[derive(Clone, Copy, Debug)]
pub struct Supervisor {
    heartbeat_timeout: Duration,
    feedback_periods: u64,
    started: Instant,
    start_cycle: u64,
    longest_silence: Duration,
}

impl Supervisor {
    /// A supervisor for a loop starting now at `cycle`.
    pub fn new(heartbeat_timeout: Duration, feedback_periods: u32, cycle: u64) -> Self {
        Supervisor {
            heartbeat_timeout,
            feedback_periods: u64::from(feedback_periods),
            started: Instant::now(),
            start_cycle: cycle,
            longest_silence: Duration::ZERO,
        }
    }

    /// The longest heartbeat silence of any drive seen by a check so far (a measure of the
    /// bus's and the drives' jitter, to choose `heartbeat_timeout_ms` by).
    pub fn longest_silence(&self) -> Duration {
        self.longest_silence
    }

    /// The first fault among the drives' state at `cycle`, bus event `event` and the joint
    /// readings `q`, `v`; checked in the order of the table in the module documentation.
    pub fn check(
        &mut self,
        links: &[DriveLink; NV],
        event: Option<BusEvent>,
        cycle: u64,
        now: Instant,
        q: &[f64; NV],
        v: &[f64; NV],
    ) -> Option<Fault> {
        for (joint, l) in links.iter().enumerate() {
            let last = l
                .heartbeat
                .map_or(self.started, |(t, _)| t.max(self.started));
            let silent = now.saturating_duration_since(last);
            self.longest_silence = self.longest_silence.max(silent);
            if silent > self.heartbeat_timeout {
                return Some(Fault::HeartbeatLost { joint, silent });
            }
        }
        for (joint, l) in links.iter().enumerate() {
            let last = l
                .tpdo1_cycle
                .min(l.tpdo2_cycle)
                .unwrap_or(0)
                .max(self.start_cycle);
            let periods = cycle.saturating_sub(last);
            if periods > self.feedback_periods {
                return Some(Fault::FeedbackStale { joint, periods });
            }
        }
        for (joint, l) in links.iter().enumerate() {
            if let Some(e) = l.emergency {
                return Some(Fault::Emergency {
                    joint,
                    code: e.code,
                });
            }
        }
        match event {
            Some(BusEvent::BusOff) => return Some(Fault::BusOff),
            Some(BusEvent::Error(class)) => return Some(Fault::BusError { class }),
            None => {}
        }
        for (joint, l) in links.iter().enumerate() {
            // A drive whose feedback is late this cycle keeps its last (enabled) statusword.
            let state = l.power_state();
            if state != Some(PowerState::OperationEnabled) {
                return Some(Fault::LeftOperationEnabled { joint, state });
            }
        }
        for (joint, l) in links.iter().enumerate() {
            if let Some((_, state)) = l.heartbeat
                && state != NmtState::Operational
            {
                return Some(Fault::NmtState { joint, state });
            }
        }
        (0..NV)
            .find(|&j| !(q[j].is_finite() && v[j].is_finite()))
            .map(|joint| Fault::NonFiniteReading { joint })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::config::Config;
    use crate::master::Master;
    use crate::transport::in_process::InProcessBus;
    use gmlmpc_canopen::emcy::{Emergency, ErrorRegister};

    /// The drives all enabled and fresh at cycle 5, heartbeats just in.
    fn healthy() -> ([DriveLink; NV], Instant) {
        let c = Config::from_toml(include_str!("../../configs/mobile_panda.toml")).unwrap();
        let m = Master::new(InProcessBus::new().endpoint(), &c).unwrap();
        let now = Instant::now();
        let mut links = *m.links();
        for l in links.iter_mut() {
            l.statusword = Some(PowerState::OperationEnabled.statusword());
            l.tpdo1_cycle = Some(5);
            l.tpdo2_cycle = Some(5);
            l.heartbeat = Some((now, NmtState::Operational));
        }
        (links, now)
    }

    #[test]
    fn each_check_names_its_fault_and_the_first_one_wins() {
        let mut sup = Supervisor::new(Duration::from_millis(20), 2, 0);
        let (links, now) = healthy();
        let (q, v) = ([0.0; NV], [0.0; NV]);
        assert_eq!(sup.check(&links, None, 5, now, &q, &v), None);
        assert_eq!(sup.check(&links, None, 7, now, &q, &v), None);
        assert_eq!(
            sup.check(&links, None, 8, now, &q, &v),
            Some(Fault::FeedbackStale {
                joint: 0,
                periods: 3
            })
        );
        let later = now + Duration::from_millis(25);
        assert!(matches!(
            sup.check(&links, None, 5, later, &q, &v),
            Some(Fault::HeartbeatLost { joint: 0, .. })
        ));
        let mut l = links;
        l[6].emergency = Some(Emergency {
            node: l[6].drive.node,
            code: 0x3210,
            register: ErrorRegister(ErrorRegister::VOLTAGE),
            manufacturer: [0; 5],
        });
        assert_eq!(
            sup.check(&l, Some(BusEvent::BusOff), 5, now, &q, &v),
            Some(Fault::Emergency {
                joint: 6,
                code: 0x3210
            })
        );
        assert_eq!(
            sup.check(&links, Some(BusEvent::BusOff), 5, now, &q, &v),
            Some(Fault::BusOff)
        );
        let mut l = links;
        l[8].statusword = Some(PowerState::QuickStopActive.statusword());
        assert_eq!(
            sup.check(&l, None, 5, now, &q, &v),
            Some(Fault::LeftOperationEnabled {
                joint: 8,
                state: Some(PowerState::QuickStopActive)
            })
        );
        let mut l = links;
        l[1].heartbeat = Some((now, NmtState::PreOperational));
        assert_eq!(
            sup.check(&l, None, 5, now, &q, &v),
            Some(Fault::NmtState {
                joint: 1,
                state: NmtState::PreOperational
            })
        );
        let mut v_nan = v;
        v_nan[4] = f64::NAN;
        let f = sup.check(&links, None, 5, now, &q, &v_nan).unwrap();
        assert_eq!(f, Fault::NonFiniteReading { joint: 4 });
        assert_eq!((f.reaction(), f.exit_code()), (Reaction::QuickStop, 17));
        let names: [String; NV] = std::array::from_fn(|i| format!("j{i}"));
        assert_eq!(
            f.named(&names).to_string(),
            "non-finite reading of joint `j4`"
        );
        assert!(
            Reaction::HoldGravity < Reaction::QuickStop && Reaction::QuickStop < Reaction::Disable
        );
    }
}
