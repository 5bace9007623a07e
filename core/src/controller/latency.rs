//! Latency compensation: the measured state predicted over the loop's delay with the
//! controller's own model before the problem is solved.
//!
//! A measurement stamped `t` (its sample time) reaches the controller late, and the torque the
//! controller answers with reaches the joints later still; with `d` the whole delay from sample
//! to torque ([`Config::latency`](super::Config::latency)) the torque computed now acts from
//! `t + d` on. Between `t` and `t + d` the joints feel the commands issued before: the command
//! of the tick `j` periods back acts over `[t + d − jT, t + d − (j − 1)T)`. The prediction
//! integrates the model over that window, one segment per command, each with the acceleration
//! of the segment's start held, `v' = v + a h`, `q' = q + (v + v') h / 2`: exact when the
//! acceleration is constant over a segment, as for a linear model under a held torque.
//!
//! The model is the MPC's robot under eq. (3) with the last estimate, against the reference at
//! the end of the window, with one difference: the environment's inertia `H_env` is a rigid
//! body fixed to the end effector ([`SmdEnvironment::split_rigid_body`]), not eq. (4)'s PD
//! surrogate. The surrogate is how the MPC plans the end effector's acceleration; over the
//! delay the commands are already issued, and a payload resists them as the rigid body it is.
//! Under the surrogate the predicted robot would be pushed off its reference by
//! `−H_env (K_D ė + K_P e)`, a feedback the plant does not have: the prediction would run away
//! from the measurement, the more so the heavier the estimate.

use nalgebra::{SVector, Vector3};

use crate::algorithms::{aba, aba_fext, forward_kinematics, frame_placement};
use crate::contact::{EeContact, Error as ContactError, SmdEnvironment};
use crate::multibody::{Data, Model};
use crate::ocp::NodeContact;

/// Joint positions and velocities `(q, v)`.
pub type JointState<const NV: usize> = (SVector<f64, NV>, SVector<f64, NV>);

/// Most control periods of delay the controller compensates.
pub const MAX_LATENCY_PERIODS: usize = 8;

/// The last commands the controller issued, newest first (capacity in the type: one more than
/// [`MAX_LATENCY_PERIODS`], since a delay of `k` periods and a fraction spans `k + 1`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct CommandHistory<const NV: usize> {
    taus: [SVector<f64, NV>; MAX_LATENCY_PERIODS + 1],
    len: usize,
}

impl<const NV: usize> CommandHistory<NV> {
    pub const EMPTY: Self = CommandHistory {
        taus: [crate::zero::vector(); MAX_LATENCY_PERIODS + 1],
        len: 0,
    };

    /// Records the command just issued.
    pub fn push(&mut self, tau: &SVector<f64, NV>) {
        self.taus.copy_within(0..MAX_LATENCY_PERIODS, 1);
        self.taus[0] = *tau;
        self.len = (self.len + 1).min(MAX_LATENCY_PERIODS + 1);
    }

    /// The command issued `j + 1` ticks ago (`j = 0`: the last), if recorded.
    fn get(&self, j: usize) -> Option<&SVector<f64, NV>> {
        (j < self.len).then(|| &self.taus[j])
    }

    pub fn clear(&mut self) {
        self.len = 0;
    }
}

/// `(q, v)` at the sample time predicted `delay` seconds ahead under the commands of `history`
/// (one per `period`), with `contact` the contact wrench's model, if any. `None` when the
/// history does not cover the window yet (the first ticks): the measured state is then used as
/// it is.
pub(crate) fn predict<const NV: usize>(
    model: &Model<NV>,
    data: &mut Data<NV>,
    contact: Option<&NodeContact<'_, NV>>,
    history: &CommandHistory<NV>,
    (q, v): JointState<NV>,
    delay: f64,
    period: f64,
) -> Option<Result<JointState<NV>, ContactError>> {
    let segments = libm::ceil(delay / period - 1e-9).max(0.0) as usize;
    history.get(segments.checked_sub(1)?)?;
    let Some(c) = contact else {
        return integrate(model, data, None, history, (q, v), delay, period, segments);
    };
    let (carrying, rest) = match rigid_contact(model, data, c, &q) {
        Ok(rigid) => rigid,
        Err(e) => return Some(Err(e)),
    };
    let contact = NodeContact {
        model: EeContact {
            model: &carrying,
            environment: rest,
            ..c.model
        },
        reference: c.reference,
    };
    integrate(
        &carrying,
        data,
        Some(&contact),
        history,
        (q, v),
        delay,
        period,
        segments,
    )
}

/// The integration of [`predict`] over its `segments`, on `model` under `contact`.
#[allow(clippy::too_many_arguments)]
fn integrate<const NV: usize>(
    model: &Model<NV>,
    data: &mut Data<NV>,
    contact: Option<&NodeContact<'_, NV>>,
    history: &CommandHistory<NV>,
    (mut q, mut v): JointState<NV>,
    delay: f64,
    period: f64,
    segments: usize,
) -> Option<Result<JointState<NV>, ContactError>> {
    for j in (1..=segments).rev() {
        let start = (delay - j as f64 * period).max(0.0);
        let end = delay - (j - 1) as f64 * period;
        let h = end - start;
        let tau = history.get(j - 1)?;
        let a = match acceleration(model, data, contact, &q, &v, tau) {
            Ok(a) => a,
            Err(e) => return Some(Err(e)),
        };
        let v_next = v + a * h;
        q += (v + v_next) * (0.5 * h);
        v = v_next;
    }
    Some(Ok((q, v)))
}

/// The robot carrying `contact`'s `H_env` as a rigid body on the end effector (its rotational
/// part at the end effector's rotation at `q`), and the environment left as a wrench.
fn rigid_contact<const NV: usize>(
    model: &Model<NV>,
    data: &mut Data<NV>,
    contact: &NodeContact<'_, NV>,
    q: &SVector<f64, NV>,
) -> Result<(Model<NV>, SmdEnvironment), ContactError> {
    forward_kinematics(model, data, q);
    let frame_id = contact.model.frame_id;
    let rotation = frame_placement(model, data, frame_id)?.rotation;
    let gravity = Vector3::from(model.gravity);
    let (body, rest) = contact
        .model
        .environment
        .split_rigid_body(&rotation, &gravity);
    let carrying = model
        .with_rigid_body(frame_id, &body)
        .ok_or(ContactError::InvalidParameter)?;
    Ok((carrying, rest))
}

/// `q̈ = ABA(q, v, τ, f_ext)` with the contact wrench of `contact`, if any.
fn acceleration<const NV: usize>(
    model: &Model<NV>,
    data: &mut Data<NV>,
    contact: Option<&NodeContact<'_, NV>>,
    q: &SVector<f64, NV>,
    v: &SVector<f64, NV>,
    tau: &SVector<f64, NV>,
) -> Result<SVector<f64, NV>, ContactError> {
    Ok(match contact {
        None => *aba(model, data, q, v, tau),
        Some(c) => {
            let (_, fext) = c.model.calc(data, q, v, &c.reference)?;
            *aba_fext(model, data, q, v, tau, &fext)
        }
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::contact::{FrameReference, PdGains};
    use crate::multibody::{BodyInertia, Frame, Joint, JointKind, JointLimits, Placement};
    use crate::spatial::Se3;
    use nalgebra::Vector6;
    use std::boxed::Box;

    /// A 2 kg slider along x, no gravity: `q̈ = τ / 2`, a linear model.
    const SLIDER: Model<1> = Model {
        name: "slider",
        joints: [Joint {
            name: "x",
            kind: JointKind::Prismatic {
                axis: [1.0, 0.0, 0.0],
            },
            parent: None,
            placement: Placement::IDENTITY,
            inertia: BodyInertia {
                mass: 2.0,
                com: [0.0; 3],
                inertia: [[0.1, 0.0, 0.0], [0.0, 0.1, 0.0], [0.0, 0.0, 0.1]],
            },
            limits: JointLimits {
                lower: -10.0,
                upper: 10.0,
                velocity: 10.0,
                effort: 100.0,
            },
        }],
        frames: &[Frame {
            name: "ee",
            joint: 0,
            placement: Placement::IDENTITY,
        }],
        gravity: [0.0; 3],
    };

    /// The exact state after holding each `(duration, τ)` in turn from `(q, v)`.
    fn exact(mut q: f64, mut v: f64, segments: &[(f64, f64)]) -> (f64, f64) {
        for &(h, tau) in segments {
            let a = tau / 2.0;
            q += v * h + 0.5 * a * h * h;
            v += a * h;
        }
        (q, v)
    }

    #[test]
    fn the_prediction_is_exact_on_a_linear_model() {
        let period = 0.01;
        let mut history = CommandHistory::<1>::EMPTY;
        // Issued three, two and one ticks ago: 3, −1, 4 N.
        for tau in [3.0, -1.0, 4.0] {
            history.push(&SVector::from([tau]));
        }
        let mut data = Box::new(Data::new());
        let x = (SVector::from([0.2]), SVector::from([-0.5]));
        // 2.5 periods: the command of three ticks ago acts for the first half period, then
        // the next two for a period each.
        let delay = 0.025;
        let (q, v) = predict(&SLIDER, &mut data, None, &history, x, delay, period)
            .unwrap()
            .unwrap();
        let (qe, ve) = exact(0.2, -0.5, &[(0.005, 3.0), (0.01, -1.0), (0.01, 4.0)]);
        assert!((q[0] - qe).abs() < 1e-15, "{} {}", q[0], qe);
        assert!((v[0] - ve).abs() < 1e-15, "{} {}", v[0], ve);
        // A delay the history does not cover yet: no prediction.
        let short = {
            let mut h = CommandHistory::<1>::EMPTY;
            h.push(&SVector::from([1.0]));
            h
        };
        assert!(predict(&SLIDER, &mut data, None, &short, x, delay, period).is_none());
    }

    /// The environment's inertia is predicted as the rigid body it is: a 3 kg `H_env` on the
    /// 2 kg slider, off its reference and moving, predicts a 5 kg slider under the same
    /// commands, whatever eq. (4)'s surrogate (here a stiff PD pull) would make of it.
    #[test]
    fn the_environment_inertia_is_predicted_as_a_rigid_body() {
        let period = 0.01;
        let mut history = CommandHistory::<1>::EMPTY;
        for tau in [5.0, -2.0] {
            history.push(&SVector::from([tau]));
        }
        let environment = SmdEnvironment::new(
            3.0,
            Vector3::zeros(),
            0.0,
            0.0,
            Vector3::zeros(),
            Vector3::zeros(),
        )
        .unwrap();
        let gains = PdGains::new(Vector6::repeat(100.0), Vector6::repeat(20.0)).unwrap();
        let contact = NodeContact {
            model: EeContact {
                model: &SLIDER,
                frame_id: 0,
                environment,
                gains,
            },
            reference: FrameReference::at_rest(Se3::IDENTITY),
        };
        let mut data = Box::new(Data::new());
        let x = (SVector::from([0.3]), SVector::from([0.4]));
        let (q, v) = predict(
            &SLIDER,
            &mut data,
            Some(&contact),
            &history,
            x,
            0.02,
            period,
        )
        .unwrap()
        .unwrap();
        let (mut qe, mut ve) = (0.3, 0.4);
        for tau in [5.0, -2.0] {
            let a = tau / 5.0;
            qe += ve * period + 0.5 * a * period * period;
            ve += a * period;
        }
        assert!((q[0] - qe).abs() < 1e-14, "{} {}", q[0], qe);
        assert!((v[0] - ve).abs() < 1e-14, "{} {}", v[0], ve);
    }
}
