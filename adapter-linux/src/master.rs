//! The CiA 402 master: the drives' view from the bus (what each one last reported), the frames
//! it sends (NMT, SDO, RPDOs, SYNC), the bring-up to operation enabled and the orderly
//! shutdown (quick stop, then disable voltage).
//!
//! Every received frame goes through [`Master::dispatch`] once: TPDOs, heartbeats, SDO
//! responses and EMCYs update the drive they come from; anything else is counted as
//! unexpected (a valid CANopen frame this master has no use for: another node, an RPDO or
//! SYNC of another master) or malformed (no valid CANopen frame) and otherwise ignored.
//!
//! # Bring-up ([`Master::bring_up`])
//!
//! 1. NMT enter pre-operational (all nodes).
//! 2. Per drive, SDO downloads: heartbeat producer time 0x1017, communication cycle period
//!    0x1006, interpolation period 0x60C2, mode of operation 0x6060 (10 CST or 9 CSV), and
//!    the PDO mappings (RPDO1 CST or CSV, TPDO1, TPDO2; CiA 301 procedure).
//! 3. NMT start (all nodes): PDOs flow.
//! 4. Every period: SYNC, collect TPDOs, feed each statusword to the drive's
//!    [`BringUp`] sequencer and send its controlword in RPDO1 with the controller's safe
//!    command (gravity compensation) as target, until every drive is in operation enabled.
//!    Faults are reset (rising edge of bit 7) up to twice. Done when every drive is in
//!    operation enabled and has sent a heartbeat saying NMT operational since the start; a
//!    drive stuck in one state, or not there within `timeouts.enable_ms`, is an error naming
//!    the joint.

use std::sync::atomic::{AtomicBool, Ordering};
use std::time::{Duration, Instant};

use gmlmpc_canopen::cia402::{
    BringUp, BringUpError, BringUpLimits, Command, PowerState, Progress, Statusword,
};
use gmlmpc_canopen::emcy::Emergency;
use gmlmpc_canopen::nmt::{Nmt, NmtCommand, NmtState};
use gmlmpc_canopen::od::{self, Object};
use gmlmpc_canopen::pdo::{
    CstSetpoint, CsvSetpoint, PdoMessage, RPDO1_CST, RPDO1_CSV, TPDO1, TPDO2,
};
use gmlmpc_canopen::sdo::{Expedited, SdoError, SdoRequest, SdoResponse};
use gmlmpc_canopen::sync::SyncProducer;
use gmlmpc_canopen::{CanFrame, Message, NodeId};

use crate::clock::{PeriodicClock, SPIN, sleep_until};
use crate::config::{Config, ConfigError, Drive, DriveMode, NV, Timeouts};
use crate::controller::CycleController;
use crate::transport::{BusEvent, Received, Transport, TransportError};

/// What the master knows of one drive.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DriveLink {
    /// The configured drive.
    pub drive: Drive,
    /// Last statusword (TPDO1), if any.
    pub statusword: Option<u16>,
    /// Last position actual value (increments).
    pub position: i32,
    /// Last velocity actual value (velocity units).
    pub velocity: i32,
    /// Last torque actual value (per mille).
    pub torque: i16,
    /// Cycle of the last TPDO1.
    pub tpdo1_cycle: Option<u64>,
    /// Cycle of the last TPDO2.
    pub tpdo2_cycle: Option<u64>,
    /// Time and state of the last heartbeat.
    pub heartbeat: Option<(Instant, NmtState)>,
    /// The last SDO response, until taken.
    pub sdo: Option<SdoResponse>,
    /// The first EMCY with a non-zero code since it was last cleared.
    pub emergency: Option<Emergency>,
}

impl DriveLink {
    fn new(drive: Drive) -> Self {
        DriveLink {
            drive,
            statusword: None,
            position: 0,
            velocity: 0,
            torque: 0,
            tpdo1_cycle: None,
            tpdo2_cycle: None,
            heartbeat: None,
            sdo: None,
            emergency: None,
        }
    }

    /// The power state of the last statusword.
    pub fn power_state(&self) -> Option<PowerState> {
        self.statusword.and_then(|s| Statusword(s).state().ok())
    }

    /// Both TPDOs of `cycle` received.
    pub fn fresh(&self, cycle: u64) -> bool {
        self.tpdo1_cycle == Some(cycle) && self.tpdo2_cycle == Some(cycle)
    }
}

/// Frame statistics.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Counters {
    /// Frames received.
    pub received: u64,
    /// Frames that are no valid CANopen message (ignored).
    pub malformed: u64,
    /// Valid messages this master has no use for (ignored).
    pub unexpected: u64,
    /// Error frames.
    pub bus_errors: u64,
    /// Frames not sent because the transmit queue was full.
    pub tx_full: u64,
    /// SYNCs sent.
    pub syncs: u64,
}

/// Why the master failed outside the cyclic loop.
#[derive(Debug, thiserror::Error)]
pub enum MasterError {
    /// The configuration is invalid.
    #[error(transparent)]
    Config(#[from] ConfigError),
    /// The CAN interface failed.
    #[error(transparent)]
    Transport(#[from] TransportError),
    /// A drive refused or garbled an SDO transfer.
    #[error("joint `{joint}` (node {node}): {error}")]
    Sdo {
        /// The joint.
        joint: String,
        /// Its node.
        node: u8,
        /// What went wrong.
        error: SdoError,
    },
    /// A drive did not answer an SDO request in time.
    #[error(
        "joint `{joint}` (node {node}): no SDO response for {index:#06x}:{subindex} within {ms} ms"
    )]
    SdoTimeout {
        /// The joint.
        joint: String,
        /// Its node.
        node: u8,
        /// Object index.
        index: u16,
        /// Object sub-index.
        subindex: u8,
        /// The timeout.
        ms: u32,
    },
    /// A drive's power state machine did not reach operation enabled.
    #[error("joint `{joint}` (node {node}): bring-up failed: {error}")]
    BringUp {
        /// The joint.
        joint: String,
        /// Its node.
        node: u8,
        /// Why.
        error: BringUpError,
    },
    /// A drive was not in operation enabled when the enable timeout ran out.
    #[error("joint `{joint}` (node {node}): not operation enabled after {ms} ms ({state})")]
    EnableTimeout {
        /// The joint.
        joint: String,
        /// Its node.
        node: u8,
        /// The timeout.
        ms: u32,
        /// Its last state, or "no feedback".
        state: String,
    },
    /// A drive sent an emergency during bring-up.
    #[error("joint `{joint}` (node {node}): emergency {code:#06x} during bring-up")]
    Emergency {
        /// The joint.
        joint: String,
        /// Its node.
        node: u8,
        /// The EMCY error code.
        code: u16,
    },
    /// A signal asked to stop before the loop started.
    #[error("interrupted during bring-up")]
    Interrupted,
    /// A command to send was not finite.
    #[error("joint `{joint}`: non-finite command")]
    NonFiniteCommand {
        /// The joint.
        joint: String,
    },
}

impl MasterError {
    /// The process exit status for this error (see `gmlmpc run --help`).
    pub fn exit_code(&self) -> u8 {
        match self {
            MasterError::Config(_) => 2,
            MasterError::Transport(_) => 3,
            MasterError::Sdo { .. } | MasterError::SdoTimeout { .. } => 4,
            MasterError::BringUp { .. }
            | MasterError::EnableTimeout { .. }
            | MasterError::Emergency { .. } => 5,
            MasterError::Interrupted => 0,
            MasterError::NonFiniteCommand { .. } => 6,
        }
    }
}

/// Where [`Master::shutdown`] takes the drives.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ShutdownKind {
    /// Quick stop, then disable voltage (orderly, and after most faults).
    QuickStopThenDisable,
    /// Disable voltage at once (after bus-off, where a quick stop cannot be commanded).
    Disable,
}

/// How a [`Master::shutdown`] ended.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct ShutdownOutcome {
    /// Drives that still sent feedback when the shutdown began (the others were not waited
    /// for).
    pub responsive: usize,
    /// Whether every responsive drive reported switch on disabled in time.
    pub disabled: bool,
}

/// The CiA 402 master on one transport.
pub struct Master<T: Transport> {
    transport: T,
    links: [DriveLink; NV],
    names: [String; NV],
    by_node: [Option<u8>; 128],
    timeouts: Timeouts,
    period: Duration,
    sync: SyncProducer,
    cycle: u64,
    counters: Counters,
    bus_event: Option<BusEvent>,
    controlwords: [u16; NV],
}

impl<T: Transport> Master<T> {
    /// A master of the configured drives on `transport`.
    pub fn new(transport: T, config: &Config) -> Result<Self, MasterError> {
        let drives = config.drives()?;
        let mut by_node = [None; 128];
        for (i, d) in drives.iter().enumerate() {
            by_node[usize::from(d.node.get())] = Some(i as u8);
        }
        Ok(Master {
            transport,
            links: drives.map(DriveLink::new),
            names: std::array::from_fn(|i| config.joints[i].name.clone()),
            by_node,
            timeouts: config.timeouts.clone(),
            period: config.period(),
            sync: SyncProducer::new(0).map_err(|_| {
                ConfigError::Invalid("SYNC counter overflow must be 0 or 2..=240".into())
            })?,
            cycle: 0,
            counters: Counters::default(),
            bus_event: None,
            controlwords: [Command::DisableVoltage.controlword(); NV],
        })
    }

    /// The drives as last seen.
    pub fn links(&self) -> &[DriveLink; NV] {
        &self.links
    }

    /// The joints' names.
    pub fn names(&self) -> &[String; NV] {
        &self.names
    }

    /// Frame statistics.
    pub fn counters(&self) -> &Counters {
        &self.counters
    }

    /// The number of SYNCs sent (the current cycle).
    pub fn cycle(&self) -> u64 {
        self.cycle
    }

    /// The control period.
    pub fn period(&self) -> Duration {
        self.period
    }

    /// The timeouts.
    pub fn timeouts(&self) -> &Timeouts {
        &self.timeouts
    }

    /// The first bus event since the last call, if any.
    pub fn take_bus_event(&mut self) -> Option<BusEvent> {
        self.bus_event.take()
    }

    /// The transport.
    pub fn transport_mut(&mut self) -> &mut T {
        &mut self.transport
    }

    fn joint(&self, node: NodeId) -> Option<usize> {
        self.by_node[usize::from(node.get())].map(usize::from)
    }

    /// Takes in one received frame or event.
    pub fn dispatch(&mut self, received: Received, now: Instant) {
        let frame = match received {
            Received::Bus(e) => {
                self.counters.bus_errors += 1;
                if self.bus_event.is_none() || e == BusEvent::BusOff {
                    self.bus_event = Some(e);
                }
                return;
            }
            Received::Frame(f) => f,
        };
        self.counters.received += 1;
        let Ok(message) = Message::decode(&frame) else {
            self.counters.malformed += 1;
            return;
        };
        let cycle = self.cycle;
        let node = match message {
            Message::StatusPosition(n, _)
            | Message::VelocityTorque(n, _)
            | Message::SdoResponse(n, _) => n,
            Message::Heartbeat(h) => h.node,
            Message::Emergency(e) => e.node,
            _ => {
                self.counters.unexpected += 1;
                return;
            }
        };
        let Some(j) = self.joint(node) else {
            self.counters.unexpected += 1;
            return;
        };
        let l = &mut self.links[j];
        match message {
            Message::StatusPosition(_, p) => {
                l.statusword = Some(p.statusword);
                l.position = p.position;
                l.tpdo1_cycle = Some(cycle);
            }
            Message::VelocityTorque(_, p) => {
                l.velocity = p.velocity;
                l.torque = p.torque;
                l.tpdo2_cycle = Some(cycle);
            }
            Message::Heartbeat(h) => l.heartbeat = Some((now, h.state)),
            Message::SdoResponse(_, r) => l.sdo = Some(r),
            Message::Emergency(e) if e.is_cleared() => l.emergency = None,
            Message::Emergency(e) => {
                l.emergency.get_or_insert(e);
            }
            _ => {}
        }
    }

    /// Dispatches everything received until `deadline`.
    pub fn poll_until(&mut self, deadline: Instant) -> Result<(), TransportError> {
        while let Some(r) = self.transport.recv_until(deadline)? {
            self.dispatch(r, Instant::now());
        }
        Ok(())
    }

    /// Dispatches frames until every drive's TPDOs of the current cycle are in, or `deadline`.
    pub fn collect_feedback(&mut self, deadline: Instant) -> Result<(), TransportError> {
        let cycle = self.cycle;
        while !self.links.iter().all(|l| l.fresh(cycle)) {
            match self.transport.recv_until(deadline)? {
                Some(r) => self.dispatch(r, Instant::now()),
                None => break,
            }
        }
        Ok(())
    }

    /// Dispatches frames until shortly before `deadline`, then sleeps (spinning at the end)
    /// until it: the wait between cycles, during which heartbeats are taken in promptly.
    pub fn idle_until(&mut self, deadline: Instant) -> Result<(), TransportError> {
        self.poll_until(deadline.checked_sub(SPIN).unwrap_or(deadline))?;
        sleep_until(deadline);
        Ok(())
    }

    fn send(&mut self, frame: &CanFrame) -> Result<(), TransportError> {
        match self.transport.send(frame) {
            Err(TransportError::TxFull) => {
                self.counters.tx_full += 1;
                Ok(())
            }
            other => other,
        }
    }

    /// Sends a SYNC and starts the next cycle.
    pub fn sync(&mut self) -> Result<(), TransportError> {
        let frame = self.sync.next_sync().encode();
        self.cycle += 1;
        self.counters.syncs += 1;
        self.send(&frame)
    }

    /// Sends an NMT command to every node.
    pub fn nmt(&mut self, command: NmtCommand) -> Result<(), TransportError> {
        self.send(
            &Nmt {
                command,
                node: None,
            }
            .encode(),
        )
    }

    /// Sends each drive its RPDO1: controlword `cw[i]` and, per mode, the torque `tau[i]`
    /// (CST) or the velocity `vel[i]` (CSV), limited and scaled.
    pub fn send_setpoints(
        &mut self,
        cw: &[u16; NV],
        tau: &[f64; NV],
        vel: &[f64; NV],
    ) -> Result<(), MasterError> {
        for i in 0..NV {
            let d = self.links[i].drive;
            let frame = match d.mode {
                DriveMode::Torque => d.scaling.torque_command(tau[i]).map(|t| {
                    CstSetpoint {
                        controlword: cw[i],
                        target_torque: t,
                    }
                    .encode(d.node)
                }),
                DriveMode::Velocity => d.scaling.velocity_command(vel[i]).map(|v| {
                    CsvSetpoint {
                        controlword: cw[i],
                        target_velocity: v,
                    }
                    .encode(d.node)
                }),
            }
            .map_err(|_| MasterError::NonFiniteCommand {
                joint: self.names[i].clone(),
            })?;
            self.controlwords[i] = cw[i];
            self.send(&frame)?;
        }
        Ok(())
    }

    /// Joint positions and velocities (SI) from the last TPDOs.
    pub fn measurement(&self, q: &mut [f64; NV], v: &mut [f64; NV]) {
        for (i, l) in self.links.iter().enumerate() {
            q[i] = l.drive.scaling.position(l.position);
            v[i] = l.drive.scaling.velocity(l.velocity);
        }
    }

    /// Writes `value` to `object` of joint `j`'s drive and waits for the acknowledgement.
    pub fn sdo_write(
        &mut self,
        j: usize,
        object: Object,
        value: Expedited,
    ) -> Result<(), MasterError> {
        let node = self.links[j].drive.node;
        self.links[j].sdo = None;
        self.send(&SdoRequest::Download(object, value).encode(node))?;
        let deadline = Instant::now() + Duration::from_millis(u64::from(self.timeouts.sdo_ms));
        loop {
            if let Some(r) = self.links[j].sdo.take() {
                return r.download_ack(object).map_err(|error| MasterError::Sdo {
                    joint: self.names[j].clone(),
                    node: node.get(),
                    error,
                });
            }
            match self.transport.recv_until(deadline)? {
                Some(r) => self.dispatch(r, Instant::now()),
                None => {
                    return Err(MasterError::SdoTimeout {
                        joint: self.names[j].clone(),
                        node: node.get(),
                        index: object.index,
                        subindex: object.subindex,
                        ms: self.timeouts.sdo_ms,
                    });
                }
            }
        }
    }

    /// Configures joint `j`'s drive over SDO (step 2 of the bring-up).
    fn configure(&mut self, j: usize) -> Result<(), MasterError> {
        let d = self.links[j].drive;
        let period_us = (self.period.as_secs_f64() * 1e6).round();
        // 0x60C2: value · 10^index s with an 8-bit value: 0.1 ms steps when they fit, else ms.
        let (value, index) = if period_us / 100.0 <= 255.0 {
            ((period_us / 100.0).round() as u8, -4i8)
        } else {
            ((period_us / 1000.0).round().min(255.0) as u8, -3i8)
        };
        let writes = [
            (
                od::PRODUCER_HEARTBEAT_TIME,
                Expedited::from_u16(self.timeouts.heartbeat_period_ms),
            ),
            (
                od::COMMUNICATION_CYCLE_PERIOD,
                Expedited::from_u32(period_us as u32),
            ),
            (od::INTERPOLATION_PERIOD_VALUE, Expedited::from_u8(value)),
            (od::INTERPOLATION_PERIOD_INDEX, Expedited::from_i8(index)),
            (
                od::MODES_OF_OPERATION,
                Expedited::from_i8(d.mode.mode().code()),
            ),
        ];
        for (object, value) in writes {
            self.sdo_write(j, object, value)?;
        }
        let rpdo = match d.mode {
            DriveMode::Torque => &RPDO1_CST,
            DriveMode::Velocity => &RPDO1_CSV,
        };
        for mapping in [rpdo, &TPDO1, &TPDO2] {
            for (object, value) in mapping.configuration(d.node) {
                self.sdo_write(j, object, value)?;
            }
        }
        Ok(())
    }

    fn state_name(&self, j: usize) -> String {
        match (self.links[j].statusword, self.links[j].power_state()) {
            (_, Some(s)) => s.to_string(),
            (Some(sw), None) => format!("statusword {sw:#06x}"),
            (None, None) => "no feedback".into(),
        }
    }

    /// Brings every drive to operation enabled (see the [module](self) documentation), sending
    /// `controller`'s safe command as the target meanwhile. `stop` aborts it.
    pub fn bring_up<C: CycleController<NV>>(
        &mut self,
        controller: &mut C,
        stop: &AtomicBool,
    ) -> Result<(), MasterError> {
        log::info!("bring-up: NMT pre-operational, SDO configuration of {NV} drives");
        self.nmt(NmtCommand::EnterPreOperational)?;
        for j in 0..NV {
            if stop.load(Ordering::Relaxed) {
                return Err(MasterError::Interrupted);
            }
            self.configure(j)?;
            log::debug!(
                "joint `{}` (node {}) configured: {:?}",
                self.names[j],
                self.links[j].drive.node.get(),
                self.links[j].drive.mode.mode()
            );
        }
        self.nmt(NmtCommand::Start)?;
        let started = Instant::now();
        let periods = (f64::from(self.timeouts.enable_ms) / 1e3 / self.period.as_secs_f64())
            .ceil()
            .max(1.0) as u32;
        let limits = BringUpLimits {
            steps_per_state: periods,
            fault_resets: 2,
        };
        let mut seq = [BringUp::new(limits); NV];
        let mut enabled = [false; NV];
        let mut cw = [Command::DisableVoltage.controlword(); NV];
        let (mut q, mut v, mut tau) = ([0.0; NV], [0.0; NV], [0.0; NV]);
        let mut clock = PeriodicClock::start(self.period);
        log::info!(
            "bring-up: NMT start, power state machines to operation enabled (≤ {} ms)",
            self.timeouts.enable_ms
        );
        for _ in 0..periods {
            if stop.load(Ordering::Relaxed) {
                return Err(MasterError::Interrupted);
            }
            self.sync()?;
            let window = Instant::now() + self.period.mul_f64(self.timeouts.feedback_window);
            self.collect_feedback(window)?;
            for j in 0..NV {
                let l = &self.links[j];
                if let Some(e) = l.emergency {
                    return Err(MasterError::Emergency {
                        joint: self.names[j].clone(),
                        node: l.drive.node.get(),
                        code: e.code,
                    });
                }
                if l.tpdo1_cycle != Some(self.cycle) {
                    continue;
                }
                let sw = l.statusword.unwrap_or(0);
                match seq[j].step(sw) {
                    Ok(Progress::Send(c)) => {
                        enabled[j] = false;
                        cw[j] = c;
                    }
                    Ok(Progress::Enabled) => {
                        if !enabled[j] {
                            log::info!("joint `{}`: operation enabled", self.names[j]);
                        }
                        enabled[j] = true;
                        cw[j] = Command::EnableOperation.controlword();
                    }
                    Err(error) => {
                        return Err(MasterError::BringUp {
                            joint: self.names[j].clone(),
                            node: l.drive.node.get(),
                            error,
                        });
                    }
                }
            }
            // Heartbeats sent before the NMT start still say pre-operational: wait for fresh ones.
            let operational = self.links.iter().all(|l| {
                l.heartbeat
                    .is_some_and(|(t, s)| t >= started && s == NmtState::Operational)
            });
            if enabled.iter().all(|&e| e) && operational {
                log::info!(
                    "bring-up: all drives operation enabled after {} periods",
                    clock.cycle() + 1
                );
                return Ok(());
            }
            self.measurement(&mut q, &mut v);
            let all_seen = self.links.iter().all(|l| l.tpdo1_cycle.is_some());
            if all_seen {
                controller.safe_command(&q, &mut tau);
            } else {
                tau = [0.0; NV];
            }
            self.send_setpoints(&cw, &tau, &[0.0; NV])?;
            self.idle_until(clock.advance())?;
        }
        let j = (0..NV).find(|&j| !enabled[j]);
        let (j, state) = match j {
            Some(j) => (j, self.state_name(j)),
            None => {
                let j = (0..NV)
                    .find(|&j| {
                        !self.links[j]
                            .heartbeat
                            .is_some_and(|(t, s)| t >= started && s == NmtState::Operational)
                    })
                    .unwrap_or(0);
                (j, "no NMT operational heartbeat".to_string())
            }
        };
        Err(MasterError::EnableTimeout {
            joint: self.names[j].clone(),
            node: self.links[j].drive.node.get(),
            ms: self.timeouts.enable_ms,
            state,
        })
    }

    /// Takes the drives to a safe state: quick stop (unless `kind` is
    /// [`ShutdownKind::Disable`]) until every responsive drive reports quick stop active (or
    /// is already disabled or in fault), then disable voltage until they report switch on
    /// disabled, then NMT pre-operational. Drives that stopped answering are not waited for.
    pub fn shutdown(&mut self, kind: ShutdownKind) -> Result<ShutdownOutcome, MasterError> {
        use PowerState as S;
        let periods =
            (f64::from(self.timeouts.shutdown_ms) / 1e3 / self.period.as_secs_f64()).ceil() as u64;
        let mut clock = PeriodicClock::start(self.period);
        let mut quick = kind == ShutdownKind::QuickStopThenDisable;
        let responsive_since = self
            .cycle
            .saturating_sub(u64::from(self.timeouts.feedback_periods));
        let alive: [bool; NV] = std::array::from_fn(|j| {
            self.links[j]
                .tpdo1_cycle
                .is_some_and(|c| c >= responsive_since)
        });
        log::info!(
            "shutdown: {}",
            if quick {
                "quick stop, then disable voltage"
            } else {
                "disable voltage"
            }
        );
        let mut done = false;
        for k in 0..periods.max(2) {
            let command = if quick {
                Command::QuickStop
            } else {
                Command::DisableVoltage
            };
            self.send_setpoints(&[command.controlword(); NV], &[0.0; NV], &[0.0; NV])?;
            self.sync()?;
            let window = Instant::now() + self.period.mul_f64(self.timeouts.feedback_window);
            self.collect_feedback(window)?;
            let reached =
                |l: &DriveLink, ok: &[S]| l.power_state().is_some_and(|s| ok.contains(&s));
            let all = |ok: &[S]| {
                self.links
                    .iter()
                    .zip(alive)
                    .all(|(l, a)| !a || reached(l, ok))
            };
            if quick
                && (all(&[S::QuickStopActive, S::SwitchOnDisabled, S::Fault]) || k * 2 >= periods)
            {
                log::info!("shutdown: quick stop active");
                quick = false;
            } else if !quick && all(&[S::SwitchOnDisabled, S::Fault, S::NotReadyToSwitchOn]) {
                done = true;
                break;
            }
            self.idle_until(clock.advance())?;
        }
        self.nmt(NmtCommand::EnterPreOperational)?;
        if done {
            log::info!("shutdown: drives disabled (switch on disabled)");
        } else {
            log::warn!("shutdown: not every responsive drive reported switch on disabled in time");
        }
        Ok(ShutdownOutcome {
            responsive: alive.iter().filter(|&&a| a).count(),
            disabled: done,
        })
    }
}
