//! # gmlmpc-vdrives
//!
//! Virtual CiA 402 drives: one per configured joint, on one CAN transport, backed by the
//! `sim` plant (the mobile manipulator and its environment), so that `gmlmpc run` can be
//! tested with no hardware. Their own crate, so that the robot path (`gmlmpc-adapter-linux`)
//! does not link the simulator; the `gmlmpc-vdrives` program runs them on SocketCAN
//! ([`cli`]).
//!
//! Each drive is a CANopen slave with what the master uses: NMT (boot-up, pre-operational,
//! operational, stopped), heartbeat producer (0x1017), expedited SDO server (the mode 0x6060,
//! PDO mapping, cycle period and interpolation objects are accepted; the statusword, mode
//! display and position can be read), RPDO1 (CST or CSV) latched at SYNC, TPDO1 and TPDO2 sent
//! at SYNC, the power state machine ([`PowerState::after`], the same table the master uses)
//! and EMCY on a fault.
//!
//! At each SYNC the plant first advances one control period under the set-points latched
//! then (those the master computed from the previous SYNC's sample: virtual time stands still
//! between SYNCs, so the loop is the simulation's zero-order hold), then is sampled. A CST
//! joint gets its target torque, a CSV joint (the base) the torque of the drive's own velocity
//! loop, `τ = K (v_target − v)` limited to its torque limit, recomputed
//! every plant substep. While any drive is not in operation enabled the plant is frozen, as if
//! every joint's holding brake were applied, and reports zero velocity.
//!
//! [`Injection`]s make a drive misbehave at a given simulated time, for the fault tests.

use std::sync::atomic::{AtomicBool, Ordering};
use std::time::{Duration, Instant};

use gmlmpc_canopen::cia402::{Command, Mode, PowerState};
use gmlmpc_canopen::emcy::{Emergency, ErrorRegister};
use gmlmpc_canopen::nmt::{Heartbeat, NmtCommand, NmtState};
use gmlmpc_canopen::od::{self, Object};
use gmlmpc_canopen::pdo::{PdoMessage, StatusPosition, VelocityTorque};
use gmlmpc_canopen::sdo::{AbortCode, Expedited, SdoRequest, SdoResponse};
use gmlmpc_canopen::units::JointScaling;
use gmlmpc_canopen::{CanFrame, Message, NodeId};
use gmlmpc_sim::plant::{Environment, Plant, PlantConfig, PlantError, RobotState};
use nalgebra::SVector;

use gmlmpc_adapter_linux::config::{Config, ConfigError, DriveMode, NV};
use gmlmpc_adapter_linux::transport::{Received, Transport, TransportError};

pub mod cli;
pub mod collect;
pub mod collect_cli;
pub mod rig;

/// Gain of a CSV drive's velocity loop, per unit of the joint's torque limit:
/// `K = VELOCITY_GAIN · torque_limit` (N·s/m or N·m·s/rad).
pub const VELOCITY_GAIN: f64 = 20.0;

/// The EMCY error code a drive forced into fault sends (0x2310: continuous over-current).
pub const FAULT_CODE: u16 = 0x2310;

/// The Panda's "ready" posture on a base at the origin, where the virtual robot starts (and
/// the Panda's tasks of `gmlmpc_sim` do).
pub use gmlmpc_sim::tasks::PANDA_READY as READY;

/// A misbehaviour of one drive, from a simulated time on.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Misbehaviour {
    /// Enter fault (transition 13/14) and send EMCY [`FAULT_CODE`].
    Fault,
    /// Stop sending heartbeats (PDOs go on).
    SilenceHeartbeat,
    /// Stop sending TPDOs (heartbeats go on).
    Mute,
    /// Drop to switch on disabled with no EMCY (e.g. safe torque off).
    Disable,
    /// Start in fault: the master must reset it during bring-up.
    StartInFault,
}

/// A scheduled misbehaviour.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Injection {
    /// The joint (model order).
    pub joint: usize,
    /// Simulated time (s, from the first period with every drive enabled) it starts.
    pub at: f64,
    /// What happens.
    pub what: Misbehaviour,
}

/// Why the virtual drives stopped.
#[derive(Debug, thiserror::Error)]
pub enum VdriveError {
    /// The configuration is invalid.
    #[error(transparent)]
    Config(#[from] ConfigError),
    /// The CAN interface failed.
    #[error(transparent)]
    Transport(#[from] TransportError),
    /// The plant refused its setup or diverged.
    #[error("plant: {0}")]
    Plant(#[from] PlantError),
    /// The drives' thread panicked.
    #[error("the virtual drives' thread panicked")]
    Panicked,
}

#[derive(Clone, Copy, Debug)]
struct VirtualDrive {
    node: NodeId,
    mode: DriveMode,
    scaling: JointScaling,
    nmt: NmtState,
    power: PowerState,
    controlword: u16,
    pending: Option<(u16, i32)>,
    target: i32,
    heartbeat_ms: u16,
    next_heartbeat: Instant,
    silent: bool,
    mute: bool,
}

impl VirtualDrive {
    fn statusword(&self) -> u16 {
        let mut sw = self.power.statusword() | 0x0200; // remote
        if self.power == PowerState::OperationEnabled {
            sw |= 0x1010; // voltage enabled, follows target
        }
        sw
    }
}

/// Counters of the virtual drives.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct VdriveCounters {
    /// SYNCs taken.
    pub syncs: u64,
    /// Periods the plant advanced.
    pub stepped: u64,
    /// Frames that were no CANopen message for these drives (ignored).
    pub ignored: u64,
    /// Frames the transport refused (transmit queue full).
    pub tx_full: u64,
}

/// The virtual drives of a configuration on one transport.
pub struct VirtualDrives<T: Transport> {
    transport: T,
    drives: [VirtualDrive; NV],
    by_node: [Option<u8>; 128],
    plant: Plant<NV>,
    period: f64,
    injections: Vec<Injection>,
    enabled_time: Option<f64>,
    counters: VdriveCounters,
    q0: [f64; NV],
}

impl<T: Transport> VirtualDrives<T> {
    /// Drives for `config`'s joints with the ideal plant in `environment`, starting at rest
    /// at `q0`.
    pub fn new(
        transport: T,
        config: &Config,
        environment: Environment,
        q0: [f64; NV],
        injections: &[Injection],
    ) -> Result<Self, VdriveError> {
        let ideal = PlantConfig::default();
        Self::with_plant(transport, config, environment, q0, injections, ideal)
    }

    /// Drives with a plant of `plant`'s physics (friction, inertial mismatch, coupling); its
    /// control period is the configuration's, and its sensor noise is left out (the drives
    /// quantise what they report at their resolution).
    pub fn with_plant(
        transport: T,
        config: &Config,
        environment: Environment,
        q0: [f64; NV],
        injections: &[Injection],
        plant: PlantConfig,
    ) -> Result<Self, VdriveError> {
        let model = config.model()?;
        let period = config.period().as_secs_f64();
        let x0 = RobotState {
            q: SVector::from(q0),
            v: SVector::zeros(),
        };
        let plant_config = PlantConfig {
            control_period: period,
            noise: None,
            ..plant
        };
        let plant = Plant::with_config(model, environment, &x0, plant_config)?;
        let now = Instant::now();
        let drives = config.drives()?.map(|d| VirtualDrive {
            node: d.node,
            mode: d.mode,
            scaling: d.scaling,
            nmt: NmtState::BootUp,
            power: PowerState::SwitchOnDisabled,
            controlword: 0,
            pending: None,
            target: 0,
            heartbeat_ms: 0,
            next_heartbeat: now,
            silent: false,
            mute: false,
        });
        let mut by_node = [None; 128];
        for (i, d) in drives.iter().enumerate() {
            by_node[usize::from(d.node.get())] = Some(i as u8);
        }
        let mut vd = VirtualDrives {
            transport,
            drives,
            by_node,
            plant,
            period,
            injections: injections.to_vec(),
            enabled_time: None,
            counters: VdriveCounters::default(),
            q0,
        };
        for inj in injections {
            if inj.what == Misbehaviour::StartInFault
                && let Some(d) = vd.drives.get_mut(inj.joint)
            {
                d.power = PowerState::Fault;
            }
        }
        // Boot-up: every node announces itself and enters pre-operational.
        for j in 0..NV {
            let hb = Heartbeat {
                node: vd.drives[j].node,
                state: NmtState::BootUp,
            };
            vd.send(&hb.encode())?;
            vd.drives[j].nmt = NmtState::PreOperational;
        }
        Ok(vd)
    }

    /// The plant.
    pub fn plant(&self) -> &Plant<NV> {
        &self.plant
    }

    /// Counters.
    pub fn counters(&self) -> &VdriveCounters {
        &self.counters
    }

    /// The posture the plant started in.
    pub fn initial_posture(&self) -> &[f64; NV] {
        &self.q0
    }

    /// The power state of joint `j`'s drive.
    pub fn power_state(&self, j: usize) -> Option<PowerState> {
        self.drives.get(j).map(|d| d.power)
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

    /// Serves the bus until `stop` is raised.
    pub fn run(&mut self, stop: &AtomicBool) -> Result<(), VdriveError> {
        while !stop.load(Ordering::Relaxed) {
            let now = Instant::now();
            let next = self
                .drives
                .iter()
                .filter(|d| d.heartbeat_ms > 0 && !d.silent)
                .map(|d| d.next_heartbeat)
                .min()
                .unwrap_or(now + Duration::from_millis(20))
                .min(now + Duration::from_millis(20));
            if let Some(Received::Frame(f)) = self.transport.recv_until(next)? {
                self.handle(&f)?;
            }
            self.heartbeats()?;
        }
        Ok(())
    }

    fn heartbeats(&mut self) -> Result<(), TransportError> {
        let now = Instant::now();
        for j in 0..NV {
            let d = self.drives[j];
            if d.heartbeat_ms == 0 || d.silent || now < d.next_heartbeat {
                continue;
            }
            let period = Duration::from_millis(u64::from(d.heartbeat_ms));
            // Keep the schedule, but never fall more than a period behind.
            self.drives[j].next_heartbeat = (d.next_heartbeat + period).max(now);
            self.send(
                &Heartbeat {
                    node: d.node,
                    state: d.nmt,
                }
                .encode(),
            )?;
        }
        Ok(())
    }

    /// Takes in one frame.
    pub fn handle(&mut self, frame: &CanFrame) -> Result<(), VdriveError> {
        let Ok(message) = Message::decode(frame) else {
            self.counters.ignored += 1;
            return Ok(());
        };
        match message {
            Message::Nmt(nmt) => {
                for j in 0..NV {
                    if nmt.node.is_none_or(|n| n == self.drives[j].node) {
                        self.nmt(j, nmt.command)?;
                    }
                }
            }
            Message::Sync(_) => self.sync()?,
            Message::SdoRequest(node, request) => {
                if let Some(j) = self.joint(node) {
                    self.sdo(j, request)?;
                }
            }
            Message::CstSetpoint(node, sp) => {
                self.setpoint(node, sp.controlword, sp.target_torque.into())
            }
            Message::CsvSetpoint(node, sp) => {
                self.setpoint(node, sp.controlword, sp.target_velocity)
            }
            _ => self.counters.ignored += 1,
        }
        Ok(())
    }

    fn joint(&self, node: NodeId) -> Option<usize> {
        self.by_node[usize::from(node.get())].map(usize::from)
    }

    fn setpoint(&mut self, node: NodeId, cw: u16, target: i32) {
        match self.joint(node) {
            Some(j) if self.drives[j].nmt == NmtState::Operational => {
                self.drives[j].pending = Some((cw, target));
            }
            _ => self.counters.ignored += 1,
        }
    }

    fn nmt(&mut self, j: usize, command: NmtCommand) -> Result<(), TransportError> {
        let d = &mut self.drives[j];
        d.nmt = match command {
            NmtCommand::Start => NmtState::Operational,
            NmtCommand::Stop => NmtState::Stopped,
            NmtCommand::EnterPreOperational => NmtState::PreOperational,
            NmtCommand::ResetNode | NmtCommand::ResetCommunication => {
                d.heartbeat_ms = 0;
                d.pending = None;
                if command == NmtCommand::ResetNode && d.power != PowerState::Fault {
                    d.power = PowerState::SwitchOnDisabled;
                }
                let hb = Heartbeat {
                    node: d.node,
                    state: NmtState::BootUp,
                };
                d.nmt = NmtState::PreOperational;
                return self.send(&hb.encode());
            }
        };
        Ok(())
    }

    fn sdo(&mut self, j: usize, request: SdoRequest) -> Result<(), TransportError> {
        let d = &mut self.drives[j];
        if d.nmt == NmtState::Stopped {
            return Ok(());
        }
        let response = match request {
            SdoRequest::Download(object, value) => match write(d, object, value) {
                Ok(()) => SdoResponse::Download(object),
                Err(code) => SdoResponse::Abort(object, code),
            },
            SdoRequest::Upload(object) => match read(d, object) {
                Some(v) => SdoResponse::Upload(object, v),
                None => SdoResponse::Abort(object, AbortCode::NO_OBJECT),
            },
            SdoRequest::Abort(..) => return Ok(()),
        };
        let node = d.node;
        self.send(&response.encode(node))
    }

    fn sync(&mut self) -> Result<(), VdriveError> {
        self.counters.syncs += 1;
        let time = self.enabled_time;
        for d in self.drives.iter_mut() {
            if d.nmt != NmtState::Operational {
                continue;
            }
            if let Some((cw, target)) = d.pending.take() {
                let command = Command::decode(d.controlword, cw);
                d.controlword = cw;
                d.target = target;
                if !matches!(d.power, PowerState::Fault | PowerState::FaultReactionActive)
                    || command == Command::FaultReset
                {
                    d.power = d.power.after(command);
                }
            }
        }
        let mut emcy = None;
        if let Some(t) = time {
            for inj in &self.injections {
                let Some(d) = self.drives.get_mut(inj.joint) else {
                    continue;
                };
                if t < inj.at {
                    continue;
                }
                match inj.what {
                    Misbehaviour::Fault if d.power != PowerState::Fault => {
                        d.power = PowerState::Fault;
                        emcy = Some(d.node);
                    }
                    Misbehaviour::SilenceHeartbeat => d.silent = true,
                    Misbehaviour::Mute => d.mute = true,
                    Misbehaviour::Disable if d.power == PowerState::OperationEnabled => {
                        d.power = PowerState::SwitchOnDisabled;
                    }
                    _ => {}
                }
            }
            // Each injection fires once (a reset fault stays reset).
            self.injections.retain(|inj| {
                t < inj.at
                    || matches!(
                        inj.what,
                        Misbehaviour::Mute | Misbehaviour::SilenceHeartbeat
                    )
            });
        }
        if let Some(node) = emcy {
            let e = Emergency {
                node,
                code: FAULT_CODE,
                register: ErrorRegister(ErrorRegister::GENERIC | ErrorRegister::CURRENT),
                manufacturer: [0; 5],
            };
            self.send(&e.encode())?;
        }
        let running = self
            .drives
            .iter()
            .all(|d| d.power == PowerState::OperationEnabled);
        // The set-points just latched act over the period that ends at this SYNC: virtual
        // time stands still between SYNCs, so the master's computation takes none of it, and
        // the command computed from the previous SYNC's sample is held for one period from
        // that sample on (the simulation's zero-order hold, with no extra period of delay).
        if running {
            self.step_plant()?;
            self.counters.stepped += 1;
            *self.enabled_time.get_or_insert(0.0) += self.period;
        }
        let state = *self.plant.state();
        let applied = *self.plant.applied_torque();
        for j in 0..NV {
            let d = self.drives[j];
            if d.nmt != NmtState::Operational || d.mute {
                continue;
            }
            let v = if running { state.v[j] } else { 0.0 };
            let s = &d.scaling;
            let position = s.increments(state.q[j]).unwrap_or(0);
            let velocity = s.velocity_units(v).unwrap_or(0);
            let torque = s
                .per_mille(if running { applied[j] } else { 0.0 })
                .unwrap_or(0);
            self.send(
                &StatusPosition {
                    statusword: d.statusword(),
                    position,
                }
                .encode(d.node),
            )?;
            self.send(&VelocityTorque { velocity, torque }.encode(d.node))?;
        }
        Ok(())
    }

    /// One control period of the plant under the latched set-points.
    fn step_plant(&mut self) -> Result<(), PlantError> {
        let dt = self.plant.config().dt;
        let n = (self.period / dt - 1e-9).ceil().max(1.0) as usize;
        let h = self.period / n as f64;
        for _ in 0..n {
            let v = self.plant.state().v;
            let tau = SVector::<f64, NV>::from_fn(|j, _| {
                let d = &self.drives[j];
                let s = &d.scaling;
                match d.mode {
                    DriveMode::Torque => {
                        s.torque(d.target.clamp(i16::MIN.into(), i16::MAX.into()) as i16)
                    }
                    DriveMode::Velocity => {
                        let limit = s.params().torque_limit;
                        let target = s.velocity(d.target);
                        (VELOCITY_GAIN * limit * (target - v[j])).clamp(-limit, limit)
                    }
                }
            });
            self.plant.step(&tau, h)?;
        }
        Ok(())
    }
}

/// An SDO download to a virtual drive.
fn write(d: &mut VirtualDrive, object: Object, value: Expedited) -> Result<(), AbortCode> {
    let size = |_| AbortCode::LENGTH_MISMATCH;
    match object {
        od::MODES_OF_OPERATION => {
            let code = value.to_i8().map_err(size)?;
            let expected = d.mode.mode();
            match Mode::from_code(code) {
                Ok(m) if m == expected => Ok(()),
                _ => Err(AbortCode::INVALID_VALUE),
            }
        }
        od::PRODUCER_HEARTBEAT_TIME => {
            d.heartbeat_ms = value.to_u16().map_err(size)?;
            d.next_heartbeat = Instant::now();
            Ok(())
        }
        od::COMMUNICATION_CYCLE_PERIOD => value.to_u32().map(|_| ()).map_err(size),
        od::INTERPOLATION_PERIOD_VALUE => value.to_u8().map(|_| ()).map_err(size),
        od::INTERPOLATION_PERIOD_INDEX => value.to_i8().map(|_| ()).map_err(size),
        // PDO communication and mapping parameters: the master writes this drive's mapping.
        Object { index, .. }
            if (0x1400..=0x1403).contains(&index)
                || (0x1600..=0x1603).contains(&index)
                || (0x1800..=0x1803).contains(&index)
                || (0x1A00..=0x1A03).contains(&index) =>
        {
            Ok(())
        }
        _ => Err(AbortCode::NO_OBJECT),
    }
}

/// An SDO upload from a virtual drive.
fn read(d: &VirtualDrive, object: Object) -> Option<Expedited> {
    match object {
        od::STATUSWORD => Some(Expedited::from_u16(d.statusword())),
        od::MODES_OF_OPERATION_DISPLAY => Some(Expedited::from_i8(d.mode.mode().code())),
        od::PRODUCER_HEARTBEAT_TIME => Some(Expedited::from_u16(d.heartbeat_ms)),
        _ => None,
    }
}

/// The mobile Panda's `kind` task of `gmlmpc-sim` in `environment` (its timing, the default
/// plant): the task the virtual drives' plant stands for.
pub fn panda_task(
    kind: gmlmpc_sim::tasks::TaskKind,
    environment: Environment,
) -> Result<gmlmpc_sim::tasks::Task, String> {
    use gmlmpc_sim::plant::PlantConfig;
    use gmlmpc_sim::tasks::{PANDA_TIMING, Robot, Task};
    Task::on_robot(
        Robot::MobilePanda,
        kind,
        environment,
        PANDA_TIMING,
        PlantConfig::default(),
    )
    .map_err(|e| e.to_string())
}

/// The waypoints of the mobile Panda's `kind` task in `gmlmpc-sim` (its minimum-jerk move,
/// from the start of its motion to its end): what `configs/references/` holds for
/// `gmlmpc run --reference`, so that a run over the bus follows what the simulation's does.
/// `Err` for a task whose reference is not one minimum-jerk move (the door's).
pub fn panda_task_waypoints(
    kind: gmlmpc_sim::tasks::TaskKind,
) -> Result<gmlmpc_adapter_linux::reference::Waypoints, String> {
    use gmlmpc_sim::tasks::JointTrajectory;
    match panda_task(kind, Environment::None)?
        .reference()
        .trajectory()
    {
        JointTrajectory::MinJerk { from, to, profile } => {
            Ok(vec![(profile.start, *from), (profile.end(), *to)])
        }
        JointTrajectory::Sampled { .. } => Err(format!(
            "the {} reference is sampled, not waypoints",
            kind.name()
        )),
    }
}
