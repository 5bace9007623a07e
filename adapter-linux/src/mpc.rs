//! The MPC of `core::controller` as the loop's [`CycleController`], over a horizon of any
//! length up to the capacity `H` ([`HORIZON_CAPACITY`] by default), with any [`Estimator`],
//! following the user's reference (timed joint waypoints, [`crate::reference`], or setpoints
//! streamed over UDP, [`crate::stream`]) or holding the posture of the first measurement:
//!
//! - standard MPC ([`Mpc::standard`], `kind = "mpc"`, [`MpcConfig`]): no environment model,
//!   over `controller.horizon` nodes ([`HORIZON`] by default);
//! - gmL-MPC ([`Mpc::gml`], `kind = "gml"`): the robot's baked bank
//!   (`gmm::baked::mobile_panda` for the Panda) selects the task and estimates its environment,
//!   run at its profile's rate, horizon, node step and e_x columns. Its
//!   [`report`](CycleController::report) names the selected task and the estimate
//!   ([`EstimateReport`]) beside the reference's tracking metric at the last tick, which
//!   standard MPC reports too ([`TaskReport`]).

use gmlmpc_core::adapt::{
    Bounds, Estimator, Fixed, GmlMpc, Monitored, Params, Standard, TaskModel,
};
use gmlmpc_core::controller::{
    Config, Controller, Fault, Measurement, NodeReference, safe_command,
};
use gmlmpc_core::gmm::baked::{A_DIM, Bank, BankProfile, EX_DIM, TaskModels};
use gmlmpc_core::multibody::{Data, Model};
use gmlmpc_core::reference::{JointPathReference, JointSample, JointWaypoints, TrackingMetric};
use nalgebra::SVector;

use crate::config::{ConfigError, MpcConfig, NV};
pub use crate::config::{EX, GML_WINDOW, HORIZON, HORIZON_CAPACITY};
use crate::controller::{CycleController, EstimateReport, JointState, TaskReport};
use crate::record::Recorder;
use crate::reference::Waypoints;
use crate::stream::UdpSetpoints;
use crate::tracking::TrackingLog;

const NX: usize = 2 * NV;

/// The reference of a file's waypoints.
type PathReference = JointPathReference<'static, Waypoints, NV>;

/// What the MPC follows.
pub enum Source {
    /// Timed joint waypoints (a reference file).
    Path(Waypoints),
    /// Setpoints streamed over UDP ([`crate::stream`]).
    Stream(Box<UdpSetpoints>),
}

impl Source {
    /// What `config` says to follow, for `model`: its reference file read, or its stream's
    /// socket bound; `None` for neither.
    pub fn open(config: &MpcConfig, model: &Model<NV>) -> Result<Option<Self>, String> {
        if let Some(file) = &config.reference {
            let path = crate::reference::load(std::path::Path::new(file), model)
                .map_err(|e| e.to_string())?;
            return Ok(Some(Source::Path(path)));
        }
        let Some(address) = &config.stream else {
            return Ok(None);
        };
        let bad = |e: String| format!("controller.stream = {address:?}: {e}");
        let socket = address
            .parse()
            .map_err(|e: std::net::AddrParseError| bad(e.to_string()))?;
        let stream =
            UdpSetpoints::bind(socket, config.stream_stale_s).map_err(|e| bad(e.to_string()))?;
        Ok(Some(Source::Stream(Box::new(stream))))
    }
}

/// What the MPC tracks.
enum Target {
    /// The posture of the first finite measurement.
    Hold(Option<Box<NodeReference<NV>>>),
    /// Streamed setpoints, each held at rest until a newer one; the posture of the first
    /// finite measurement before the first.
    Stream {
        source: Box<UdpSetpoints>,
        held: Option<Box<NodeReference<NV>>>,
        metric: TrackingMetric,
        tracking: TrackingLog,
    },
    /// The user's reference, its tracking metric and the metric's log.
    Path {
        reference: Box<PathReference>,
        metric: TrackingMetric,
        tracking: TrackingLog,
    },
}

/// The gmL-MPC estimator on task models `M` over the full e_x layout, under its bank's monitor
/// (`BankProfile::monitor`: out-of-distribution and out-of-range fallback, rate limits).
pub type GmlOn<M> = Monitored<GmlMpc<'static, M, EX_DIM, A_DIM, GML_WINDOW>>;
/// The gmL-MPC estimator on a baked bank.
pub type Gml = GmlOn<TaskModels>;

/// The task models gmL-MPC runs on and how it must run them: a robot's baked bank
/// ([`TaskBank::baked`]) or models built at run time (e.g. trained from recordings).
pub struct TaskBank<M: 'static> {
    /// The robot the bank is for.
    pub robot: &'static str,
    /// Its task models, which eq. (6) scores.
    pub tasks: &'static [M],
    /// Their names, for the report.
    pub names: Vec<&'static str>,
    /// The settings the models were trained for.
    pub profile: &'static BankProfile,
}

impl TaskBank<TaskModels> {
    /// A robot's baked bank.
    pub fn baked(bank: &Bank) -> Self {
        TaskBank {
            robot: bank.robot,
            tasks: bank.tasks,
            names: bank.tasks.iter().map(|m| m.task).collect(),
            profile: bank.profile,
        }
    }
}

/// The MPC with estimator `E` observing `X` e_x columns over up to `H` nodes.
pub struct Mpc<E: Estimator<X>, const X: usize = EX, const H: usize = HORIZON_CAPACITY> {
    controller: Box<Controller<'static, E, NV, NX, X, H>>,
    model: &'static Model<NV>,
    ee: usize,
    data: Box<Data<NV>>,
    target: Target,
    names: Vec<&'static str>,
    recorder: Option<Recorder>,
}

impl Mpc<Standard> {
    /// Standard MPC (no environment estimate) of `model`'s `ee` frame, following `source` or,
    /// without one, holding the first measured posture.
    pub fn standard(
        model: &'static Model<NV>,
        config: &MpcConfig,
        period: f64,
        source: Option<Source>,
    ) -> Result<Self, ConfigError> {
        let mut mpc = Self::with_core(model, config.core(model, period)?, Standard)?;
        if let Some(source) = source {
            mpc.follow(source, config.metric()?)?;
        }
        Ok(mpc)
    }
}

impl Mpc<Fixed> {
    /// MPC with a known environment `params` (the static force at `static_offset`, end-effector
    /// axes) of `model`'s `ee` frame, following `source`: the oracle of a comparison, or an
    /// environment the operator declares.
    pub fn known(
        model: &'static Model<NV>,
        config: &MpcConfig,
        period: f64,
        params: Params,
        static_offset: [f64; 3],
        source: Source,
    ) -> Result<Self, ConfigError> {
        let invalid = |m: String| ConfigError::Invalid(format!("controller (known): {m}"));
        let estimator = Fixed::new(params, static_offset.into(), &Bounds::DEFAULT)
            .map_err(|e| invalid(e.to_string()))?;
        let mut mpc = Self::with_core(model, config.core(model, period)?, estimator)?;
        mpc.follow(source, config.metric()?)?;
        Ok(mpc)
    }
}

impl<M: TaskModel<EX_DIM, A_DIM>> Mpc<GmlOn<M>, EX_DIM> {
    /// gmL-MPC of `model` on `bank` at `rate_hz` (the bank's), following `source`.
    pub fn gml(
        model: &'static Model<NV>,
        bank: &TaskBank<M>,
        config: &MpcConfig,
        rate_hz: f64,
        source: Source,
    ) -> Result<Self, ConfigError> {
        let invalid = |m: String| ConfigError::Invalid(format!("controller (gml): {m}"));
        if bank.tasks.is_empty() {
            return Err(invalid(format!(
                "no trained mixtures of the {} in this bank",
                bank.robot
            )));
        }
        let core = config.gml_core(model, rate_hz, bank.robot, bank.profile)?;
        let gml = GmlMpc::new(bank.tasks, bank.profile.gml).map_err(|e| invalid(e.to_string()))?;
        let estimator = Monitored::new(gml, bank.profile.monitor)
            .map_err(|e| invalid(format!("the bank's monitor: {e}")))?;
        let mut mpc = Self::with_core(model, core, estimator)?;
        mpc.follow(source, config.metric()?)?;
        mpc.names.clone_from(&bank.names);
        Ok(mpc)
    }
}

impl<E: Estimator<X>, const X: usize, const H: usize> Mpc<E, X, H> {
    /// The horizon the controller runs (running nodes).
    pub fn horizon(&self) -> usize {
        self.controller.config().horizon
    }

    fn with_core(
        model: &'static Model<NV>,
        core: Config<NV, X>,
        estimator: E,
    ) -> Result<Self, ConfigError> {
        let ee = model
            .frame_index("ee")
            .ok_or_else(|| ConfigError::Invalid("the robot model has no `ee` frame".into()))?;
        let controller = Box::new(
            Controller::new(model, ee, core, estimator)
                .map_err(|e| ConfigError::Invalid(format!("controller: {e}")))?,
        );
        Ok(Mpc {
            controller,
            model,
            ee,
            data: Box::new(Data::new()),
            target: Target::Hold(None),
            names: Vec::new(),
            recorder: None,
        })
    }

    /// Records every tick from now on ([`crate::record`]).
    pub fn record(&mut self, recorder: Recorder) {
        self.recorder = Some(recorder);
    }

    /// Follows `source` from now on, reporting `metric`.
    fn follow(&mut self, source: Source, metric: TrackingMetric) -> Result<(), ConfigError> {
        let period = self.controller.config().period;
        let path = match source {
            Source::Path(path) => path,
            Source::Stream(source) => {
                self.target = Target::Stream {
                    source,
                    held: None,
                    metric,
                    tracking: TrackingLog::new(period),
                };
                return Ok(());
            }
        };
        let invalid = |m: String| ConfigError::Invalid(format!("controller.reference: {m}"));
        let path = JointWaypoints::new(path).map_err(|e| invalid(e.to_string()))?;
        let reference = JointPathReference::new(self.model, self.ee, path)
            .map_err(|e| invalid(e.to_string()))?;
        self.target = Target::Path {
            reference: Box::new(reference),
            metric,
            tracking: TrackingLog::new(period),
        };
        Ok(())
    }
}

impl<E: Estimator<X>, const X: usize, const H: usize> CycleController<NV> for Mpc<E, X, H> {
    type Error = Fault;

    fn command(&mut self, s: &JointState<NV>, tau: &mut [f64; NV]) -> Result<(), Fault> {
        let q = SVector::from(s.q);
        let measurement = Measurement {
            q,
            v: SVector::from(s.v),
            t: s.t,
        };
        let command = match &mut self.target {
            Target::Hold(reference) => {
                hold_first(self.model, &mut self.data, self.ee, reference, &q);
                let Some(reference) = reference.as_deref() else {
                    self.safe_command(&s.q, tau);
                    return Err(Fault::NonFiniteReference);
                };
                self.controller.step(&measurement, reference)
            }
            Target::Stream {
                source,
                held,
                metric,
                tracking,
            } => {
                if let (Some(setpoint), true) = source.poll(s.t) {
                    *held = NodeReference::hold(self.model, &mut self.data, self.ee, &setpoint.q)
                        .ok()
                        .map(Box::new);
                }
                hold_first(self.model, &mut self.data, self.ee, held, &q);
                let Some(reference) = held.as_deref() else {
                    self.safe_command(&s.q, tau);
                    return Err(Fault::NonFiniteReference);
                };
                let desired = JointSample::at_rest(reference.q);
                tracking.push(s.t, metric.error(&desired, &q, &measurement.v));
                self.controller.step(&measurement, reference)
            }
            Target::Path {
                reference,
                metric,
                tracking,
            } => {
                let desired = reference.path().sample(s.t);
                tracking.push(s.t, metric.error(&desired, &q, &measurement.v));
                self.controller.step(&measurement, reference.as_ref())
            }
        };
        *tau = command.tau.into();
        if let Some(r) = &mut self.recorder {
            r.row(s, tau, &command.status.task_errors);
        }
        match command.status.fault {
            None => Ok(()),
            Some(f) => Err(f),
        }
    }

    fn report(&self) -> Option<TaskReport> {
        let (metric, tracking) = match &self.target {
            Target::Path {
                metric, tracking, ..
            }
            | Target::Stream {
                metric, tracking, ..
            } => (metric, tracking),
            Target::Hold(_) => return None,
        };
        // Only gmL-MPC has task models (names) to select from and an estimate to report.
        let estimator = self
            .controller
            .estimator()
            .filter(|_| !self.names.is_empty());
        let estimate = estimator.map(|e| {
            let estimate = e.estimate();
            EstimateReport {
                selected: estimate
                    .status
                    .model
                    .map(|j| self.names.get(j).copied().unwrap_or("?")),
                mass: estimate.params.mass,
                static_force: estimate.params.static_force,
                rejected: estimate.status.rejected,
            }
        });
        Some(TaskReport {
            metric: metric.name(),
            final_error: tracking.last(),
            recent_rms: tracking.recent_rms(),
            estimate,
        })
    }

    fn safe_command(&mut self, q: &[f64; NV], tau: &mut [f64; NV]) {
        let q = SVector::from(*q);
        let limits = &self.controller.config().torque_limits;
        *tau = safe_command(self.model, &mut self.data, Some(&q), limits).into();
    }
}

/// Holds the posture `q` of the first finite measurement when nothing is held yet.
fn hold_first(
    model: &Model<NV>,
    data: &mut Data<NV>,
    ee: usize,
    held: &mut Option<Box<NodeReference<NV>>>,
    q: &SVector<f64, NV>,
) {
    if held.is_none() && q.iter().all(|x| x.is_finite()) {
        *held = NodeReference::hold(model, data, ee, q).ok().map(Box::new);
    }
}
