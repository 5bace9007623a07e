//! The seam between the loop and the controller: [`CycleController`] takes the joints'
//! measurement and writes joint torques (N·m, N; base joints included, which the loop turns
//! into velocities by admittance), or fails with a reason while still writing its safe command.
//! [`Hold`] is the simplest one: PD around the initial posture plus gravity compensation.

use std::fmt;

use gmlmpc_core::controller::{Config as MpcConfig, safe_command};
use gmlmpc_core::multibody::{Data, Model};
use gmlmpc_core::ocp::ControlBounds;
use nalgebra::SVector;

/// What the loop hands the controller each cycle.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct JointState<const NV: usize> {
    /// Time since the loop started (s).
    pub t: f64,
    /// Joint positions (rad, m), model order.
    pub q: [f64; NV],
    /// Joint velocities (rad/s, m/s).
    pub v: [f64; NV],
}

/// A controller run once per cycle by the loop.
pub trait CycleController<const NV: usize> {
    /// Why a tick failed (small, printable).
    type Error: Copy + fmt::Display;

    /// The torque for this cycle. On `Err`, `tau` holds the controller's safe command (gravity
    /// compensation) and the loop holds it for a bounded number of cycles.
    fn command(&mut self, state: &JointState<NV>, tau: &mut [f64; NV]) -> Result<(), Self::Error>;

    /// Gravity compensation at `q` clamped to the torque limits (zero where it cannot be
    /// computed, [`safe_command`]): what the drives get during bring-up and on a controller
    /// failure.
    fn safe_command(&mut self, q: &[f64; NV], tau: &mut [f64; NV]);

    /// How the controller's task went and, for an estimating controller, what its estimator
    /// found, for the run's report (controllers that follow a reference).
    fn report(&self) -> Option<TaskReport> {
        None
    }
}

/// A controller's account of a run: the task's error metric at the last tick and, for an
/// estimating controller, its estimate.
#[derive(Clone, Debug, PartialEq)]
pub struct TaskReport {
    /// The metric of the reference's tracking (`arm_position`, `base_velocity`).
    pub metric: &'static str,
    /// The loop time (s) of the last tick and the tracking metric then.
    pub final_error: Option<(f64, f64)>,
    /// The metric's RMS over the run's last [`RECENT_S`](crate::tracking::RECENT_S) seconds.
    pub recent_rms: Option<f64>,
    /// The estimator's account, `None` for a controller without one (standard MPC).
    pub estimate: Option<EstimateReport>,
}

/// An estimator's account of a run: the task it selected and its estimate.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct EstimateReport {
    /// The selected task model's name, if one is selected.
    pub selected: Option<&'static str>,
    /// The estimated mass (kg).
    pub mass: f64,
    /// The estimated static force (N, world axes).
    pub static_force: [f64; 3],
    /// Eq. (8) predictions rejected (non-finite or beyond the bounds' magnitudes), the estimate kept.
    pub rejected: u32,
}

impl TaskReport {
    /// The selected task model's name, `None` without an estimator or before a selection.
    pub fn selected(&self) -> Option<&'static str> {
        self.estimate.and_then(|e| e.selected)
    }

    /// The tracking metric at the last tick, if one was measured.
    pub fn final_error(&self) -> Option<f64> {
        self.final_error.map(|(_, e)| e)
    }
}

/// One line: `estimator: selected task …; estimate …; final error …` for an estimating
/// controller, `tracking: final error …` otherwise.
impl fmt::Display for TaskReport {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match &self.estimate {
            Some(e) => {
                let [x, y, z] = e.static_force;
                write!(
                    f,
                    "estimator: selected task {}; estimate mass {:.3} kg, f_s ({x:.2}, {y:.2}, {z:.2}) N, {} predictions rejected; ",
                    e.selected.unwrap_or("none"),
                    e.mass,
                    e.rejected,
                )?;
            }
            None => f.write_str("tracking: ")?,
        }
        match (self.final_error, self.recent_rms) {
            (Some((t, e)), Some(rms)) => write!(
                f,
                "final error {e:.6} at t = {t:.3} s, RMS {rms:.6} over the last {} s ({})",
                crate::tracking::RECENT_S,
                self.metric
            ),
            _ => write!(f, "no error measured"),
        }
    }
}

/// Why [`Hold`] failed.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum HoldError {
    /// A position or velocity is NaN or infinite.
    NonFinite,
}

impl fmt::Display for HoldError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            HoldError::NonFinite => write!(f, "non-finite measurement"),
        }
    }
}

/// Holds the posture of the first measurement: `τ = g(q) + Kp (q₀ − q) − Kd v`, clamped.
pub struct Hold<const NV: usize> {
    model: &'static Model<NV>,
    data: Box<Data<NV>>,
    limits: ControlBounds<NV>,
    kp: [f64; NV],
    kd: [f64; NV],
    q0: Option<[f64; NV]>,
}

impl<const NV: usize> Hold<NV> {
    /// A hold of `model` with these gains.
    pub fn new(model: &'static Model<NV>, kp: [f64; NV], kd: [f64; NV]) -> Self {
        Hold {
            model,
            data: Box::new(Data::new()),
            limits: MpcConfig::<NV, 1>::effort_limits(model),
            kp,
            kd,
            q0: None,
        }
    }

    /// The posture held (set by the first successful command).
    pub fn target(&self) -> Option<&[f64; NV]> {
        self.q0.as_ref()
    }
}

impl<const NV: usize> CycleController<NV> for Hold<NV> {
    type Error = HoldError;

    fn command(&mut self, s: &JointState<NV>, tau: &mut [f64; NV]) -> Result<(), HoldError> {
        self.safe_command(&s.q, tau);
        if !s.q.iter().chain(&s.v).all(|x| x.is_finite()) {
            return Err(HoldError::NonFinite);
        }
        let q0 = *self.q0.get_or_insert(s.q);
        let pd = SVector::<f64, NV>::from_fn(|i, _| {
            tau[i] + self.kp[i] * (q0[i] - s.q[i]) - self.kd[i] * s.v[i]
        });
        *tau = self.limits.clamp(&pd).into();
        Ok(())
    }

    fn safe_command(&mut self, q: &[f64; NV], tau: &mut [f64; NV]) {
        let q = SVector::from(*q);
        *tau = safe_command(self.model, &mut self.data, Some(&q), &self.limits).into();
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use gmlmpc_core::robots::MOBILE_PANDA;

    #[test]
    fn hold_is_gravity_at_the_target_and_pd_away_from_it() {
        let mut h = Hold::new(&MOBILE_PANDA, [10.0; 10], [1.0; 10]);
        let q = [0.0, 0.0, 0.0, 0.0, -0.5, 0.0, -2.0, 0.0, 1.5, 0.8];
        let mut s = JointState {
            t: 0.0,
            q,
            v: [0.0; 10],
        };
        let (mut tau, mut g) = ([0.0; 10], [0.0; 10]);
        h.command(&s, &mut tau).unwrap();
        h.safe_command(&q, &mut g);
        assert_eq!(tau, g);
        assert!(g[4].abs() > 1.0, "joint 2 carries the arm: {g:?}");
        s.q[3] += 0.1;
        s.v[5] = 1.0;
        h.command(&s, &mut tau).unwrap();
        h.safe_command(&s.q, &mut g);
        assert!((tau[3] - (g[3] - 1.0)).abs() < 1e-12);
        assert!((tau[5] - (g[5] - 1.0)).abs() < 1e-12);
        s.v[2] = f64::NAN;
        assert_eq!(h.command(&s, &mut tau), Err(HoldError::NonFinite));
        assert_eq!(tau, g, "the safe command on failure");
        let mut z = [1.0; 10];
        h.safe_command(&[f64::NAN; 10], &mut z);
        assert_eq!(z, [0.0; 10]);
    }
}
