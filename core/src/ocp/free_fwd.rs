//! The robot's action model: free forward dynamics `a = ABA(q, v, τ)` with full actuation
//! (`u = τ`), integrated by (semi-implicit or explicit) Euler, with costs evaluated at the
//! start of the interval and scaled by `dt` (Crocoddyl's
//! `IntegratedActionModelEuler(DifferentialActionModelFreeFwdDynamics)`); derivatives from
//! the analytical ABA derivatives (Carpentier & Mansard, RSS 2018).
//!
//! A node may carry a [`NodeContact`]: the spring–mass–damper environment of the paper's
//! eq. (3) at the end effector, whose wrench enters the dynamics as an external force
//! (`M q̈ + C v + g = τ − J_eeᵀ λ_c`, the paper's eq. (2); [`crate::contact`] gives the sign), with
//! its contribution to `∂q̈/∂(q, v)` from [`EeContact::add_inverse_dynamics_derivatives`]. The
//! wrench is evaluated on the dynamics algorithms' own kinematic pass ([`aba_state_fext`],
//! [`aba_derivatives_state_fext`]), and the end-effector Jacobian of the costs comes from the
//! placements the derivatives leave (from the contact's linearisation when the contact acts at
//! the costs' frame), so a node runs one kinematic pass per `calc` and one per `calc_diff`,
//! contact or not.

use nalgebra::{SMatrix, SVector};

use super::action::{
    ActionDerivatives, ActionModel, ControlBounds, ModelError, TerminalDerivatives, TerminalModel,
};
use super::cost::{Cost, CostInput, FrameKinematics};
use crate::algorithms::{
    Error, ReferenceFrame, aba, aba_derivatives, aba_derivatives_state_fext, aba_state_fext,
    forward_kinematics, frame_jacobian, frame_jacobian_from_placements, frame_placement, rnea,
    rnea_fext,
};
use crate::contact::{EeContact, Error as ContactError, FrameReference};
use crate::multibody::{Data, Model};

/// The time-stepping scheme.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Integrator {
    /// `v⁺ = v + dt·a`, `q⁺ = q + dt·v⁺` (Crocoddyl's `IntegratedActionModelEuler`).
    SemiImplicitEuler,
    /// `q⁺ = q + dt·v`, `v⁺ = v + dt·a`.
    ExplicitEuler,
}

/// Scratch of a node: the multibody data and the end-effector kinematics.
pub struct FreeFwdData<const NV: usize> {
    /// Multibody workspace.
    pub multibody: Data<NV>,
    /// End-effector placement and Jacobian.
    pub frame: FrameKinematics<NV>,
}

impl<const NV: usize> FreeFwdData<NV> {
    /// A zeroed scratch; `const`, so a problem's scratch can be a `static`.
    pub const fn new() -> Self {
        FreeFwdData {
            multibody: Data::new(),
            frame: FrameKinematics::zeros(),
        }
    }
}

impl<const NV: usize> Default for FreeFwdData<NV> {
    fn default() -> Self {
        Self::new()
    }
}

impl From<Error> for ModelError {
    fn from(e: Error) -> Self {
        match e {
            Error::NotPositiveDefinite => ModelError::NotPositiveDefinite,
            Error::UnknownFrame => ModelError::UnknownFrame,
        }
    }
}

impl From<ContactError> for ModelError {
    fn from(e: ContactError) -> Self {
        match e {
            ContactError::InvalidParameter => ModelError::InvalidContact,
            ContactError::NonFinite => ModelError::NonFinite,
            ContactError::Algorithm(e) => e.into(),
        }
    }
}

/// The contact of a running node: the environment at the end effector (eq. 3, with the PD
/// surrogate of eq. 4 for `ẍ_ee`) and the end-effector reference at this node, which the
/// surrogate and the stiffness term `K_env e` track.
#[derive(Clone, Copy, Debug)]
pub struct NodeContact<'m, const NV: usize> {
    /// The environment model and the frame it acts at.
    pub model: EeContact<'m, NV>,
    /// The end-effector reference at this node.
    pub reference: FrameReference,
}

fn split<const NV: usize, const NX: usize>(
    x: &SVector<f64, NX>,
) -> (SVector<f64, NV>, SVector<f64, NV>) {
    (
        x.fixed_rows::<NV>(0).into_owned(),
        x.fixed_rows::<NV>(NV).into_owned(),
    )
}

fn finite<const R: usize>(x: &SVector<f64, R>) -> Result<(), ModelError> {
    if x.as_slice().iter().all(|v| v.is_finite()) {
        Ok(())
    } else {
        Err(ModelError::NonFinite)
    }
}

/// `m *= s`, on the column arrays (so it vectorises).
fn scale<const R: usize, const C: usize>(m: &mut SMatrix<f64, R, C>, s: f64) {
    for col in m.data.0.iter_mut() {
        for v in col.iter_mut() {
            *v *= s;
        }
    }
}

/// Placement of the frame into `frame` (after a kinematic pass in `data`).
fn update_frame<const NV: usize>(
    model: &Model<NV>,
    data: &mut FreeFwdData<NV>,
    frame_id: usize,
) -> Result<(), ModelError> {
    let omf = frame_placement(model, &data.multibody, frame_id)?;
    data.frame.translation = omf.translation;
    data.frame.rotation = omf.rotation;
    Ok(())
}

/// A running node: forward dynamics of `model`, Euler step `dt`, costs `C` (times `dt`) on
/// frame `frame_id`, optional torque bounds. `NX = 2·NV`, `NU = NV`.
#[derive(Clone, Copy, Debug)]
pub struct FreeFwdEuler<'m, C, const NV: usize, const NX: usize, const NU: usize> {
    /// The robot.
    pub model: &'m Model<NV>,
    /// Index of the end-effector frame (`model.frame_index("ee")`).
    pub frame_id: usize,
    /// Time step (s).
    pub dt: f64,
    /// Time-stepping scheme.
    pub integrator: Integrator,
    /// Stage costs.
    pub costs: C,
    /// Torque bounds (used by BoxFDDP).
    pub bounds: Option<ControlBounds<NU>>,
    /// The end-effector contact, if any (`None`: free motion, `λ_c = 0`).
    pub contact: Option<NodeContact<'m, NV>>,
}

impl<C, const NV: usize, const NX: usize, const NU: usize> FreeFwdEuler<'_, C, NV, NX, NU> {
    /// `q̈ = ABA(q, v, τ, fext)` with the contact's external force, in `data.ddq`.
    fn forward_dynamics(
        &self,
        data: &mut Data<NV>,
        q: &SVector<f64, NV>,
        v: &SVector<f64, NV>,
        tau: &SVector<f64, NV>,
    ) -> Result<(), ModelError> {
        match &self.contact {
            None => {
                aba(self.model, data, q, v, tau);
            }
            Some(c) => {
                aba_state_fext(self.model, data, q, v, tau, |d| {
                    c.model.calc_from_data(d, &c.reference)
                })?;
            }
        }
        Ok(())
    }

    /// `∂q̈/∂(q, v, τ)` into `data.multibody`'s `ddq_dq`, `ddq_dv`, `minv`, contact included.
    /// With a contact at the costs' frame, the contact's linearisation has the frame's
    /// placement and LOCAL_WORLD_ALIGNED Jacobian on the same kinematic pass by the same
    /// formulas as [`frame_placement`] and [`frame_jacobian_from_placements`]: they go into
    /// `data.frame` and the result is `true`.
    fn forward_dynamics_derivatives(
        &self,
        data: &mut FreeFwdData<NV>,
        q: &SVector<f64, NV>,
        v: &SVector<f64, NV>,
        tau: &SVector<f64, NV>,
    ) -> Result<bool, ModelError> {
        match &self.contact {
            None => {
                aba_derivatives(self.model, &mut data.multibody, q, v, tau)?;
                Ok(false)
            }
            Some(c) => {
                let at = aba_derivatives_state_fext(
                    self.model,
                    &mut data.multibody,
                    q,
                    v,
                    tau,
                    |d| c.model.linearise_from_data(d, &c.reference),
                    |d, at| c.model.add_inverse_dynamics_derivatives(d, at),
                )?;
                if c.model.frame_id != self.frame_id {
                    return Ok(false);
                }
                let placement = &at.frame.motion.placement;
                data.frame.translation = placement.translation;
                data.frame.rotation = placement.rotation;
                data.frame.jacobian = at.frame.jacobian;
                Ok(true)
            }
        }
    }
}

impl<C, const NV: usize, const NX: usize, const NU: usize> FreeFwdEuler<'_, C, NV, NX, NU> {
    /// The torque under which state `x = (q, v)` does not accelerate on this node, contact
    /// included, `τ = rnea(q, v, 0, fext(q, v)) = C(q, v) v + g(q) + J_eeᵀ λ_c(q, v)`, and the
    /// state this node steps `x` to under it, `(q + dt·v, v)`: a last node and terminal state
    /// consistent with the node's dynamics, for a receding-horizon warm start
    /// ([`Solver::shift_with`](crate::solver::Solver::shift_with)). The torque is not clamped
    /// to the bounds (BoxFDDP clamps its initial guess). `data` is scratch.
    ///
    /// With the contact's PD surrogate (eq. 4) a state far from the node's reference is pushed
    /// hard by `H_env K_P e`; the torque that merely repeats the previous last control does not
    /// balance it, and the shifted warm start then opens a large gap at its end.
    pub fn zero_acceleration_step(
        &self,
        data: &mut Data<NV>,
        x: &SVector<f64, NX>,
    ) -> Result<(SVector<f64, NU>, SVector<f64, NX>), ModelError> {
        const { assert!(NX == 2 * NV && NU == NV, "x = (q, v) and u = τ") };
        finite(x)?;
        let (q, v) = split::<NV, NX>(x);
        let tau = self.holding_rnea(data, &q, &v)?;
        finite(&tau)?;
        let u = SVector::<f64, NU>::from_fn(|i, _| tau[i]);
        let dt = self.dt;
        let x_next =
            SVector::<f64, NX>::from_fn(|i, _| if i < NV { q[i] + dt * v[i] } else { v[i - NV] });
        Ok((u, x_next))
    }
}

impl<C, const NV: usize, const NX: usize, const NU: usize> FreeFwdEuler<'_, C, NV, NX, NU> {
    /// The contact's generalized force at `x = (q, v)`, `J_eeᵀ λ_c(q, v) = rnea(q, v, 0, fext)
    /// − rnea(q, v, 0)` (zero without a contact): the part of a torque that holds the
    /// environment's wrench. `data` is scratch.
    pub fn contact_torque(
        &self,
        data: &mut Data<NV>,
        x: &SVector<f64, NX>,
    ) -> Result<SVector<f64, NV>, ModelError> {
        const { assert!(NX == 2 * NV, "x = (q, v)") };
        finite(x)?;
        if self.contact.is_none() {
            return Ok(SVector::zeros());
        }
        let (q, v) = split::<NV, NX>(x);
        let zero = SVector::<f64, NV>::zeros();
        let tau = self.holding_rnea(data, &q, &v)? - *rnea(self.model, data, &q, &v, &zero);
        finite(&tau)?;
        Ok(tau)
    }

    /// `rnea(q, v, 0, fext(q, v))`, the contact's external force included when there is one.
    fn holding_rnea(
        &self,
        data: &mut Data<NV>,
        q: &SVector<f64, NV>,
        v: &SVector<f64, NV>,
    ) -> Result<SVector<f64, NV>, ModelError> {
        let zero = SVector::<f64, NV>::zeros();
        Ok(match &self.contact {
            None => *rnea(self.model, data, q, v, &zero),
            Some(c) => {
                let (_, fext) = c.model.calc(data, q, v, &c.reference)?;
                *rnea_fext(self.model, data, q, v, &zero, &fext)
            }
        })
    }
}

impl<C, const NV: usize, const NX: usize, const NU: usize> ActionModel<NX, NU>
    for FreeFwdEuler<'_, C, NV, NX, NU>
where
    C: Cost<NV, NX, NU>,
{
    type Data = FreeFwdData<NV>;

    fn create_data(&self) -> Self::Data {
        const { assert!(NX == 2 * NV && NU == NV, "x = (q, v) and u = τ") };
        FreeFwdData::new()
    }

    fn calc(
        &self,
        data: &mut Self::Data,
        x: &SVector<f64, NX>,
        u: &SVector<f64, NU>,
    ) -> Result<(SVector<f64, NX>, f64), ModelError> {
        finite(x)?;
        finite(u)?;
        let (q, v) = split::<NV, NX>(x);
        let tau = SVector::<f64, NV>::from_fn(|i, _| u[i]);
        self.forward_dynamics(&mut data.multibody, &q, &v, &tau)?;
        let a = data.multibody.ddq;
        finite(&a)?;
        update_frame(self.model, data, self.frame_id)?;
        let cost = self.dt
            * self.costs.value(&CostInput {
                x,
                u,
                frame: &data.frame,
            });
        let dt = self.dt;
        let (q_next, v_next) = match self.integrator {
            Integrator::SemiImplicitEuler => {
                let v_next = v + a * dt;
                (q + v_next * dt, v_next)
            }
            Integrator::ExplicitEuler => (q + v * dt, v + a * dt),
        };
        let x_next =
            SVector::<f64, NX>::from_fn(|i, _| if i < NV { q_next[i] } else { v_next[i - NV] });
        if !cost.is_finite() {
            return Err(ModelError::NonFinite);
        }
        Ok((x_next, cost))
    }

    fn calc_diff(
        &self,
        data: &mut Self::Data,
        x: &SVector<f64, NX>,
        u: &SVector<f64, NU>,
        out: &mut ActionDerivatives<NX, NU>,
    ) -> Result<(), ModelError> {
        let (q, v) = split::<NV, NX>(x);
        let tau = SVector::<f64, NV>::from_fn(|i, _| u[i]);
        if !self.forward_dynamics_derivatives(data, &q, &v, &tau)? {
            data.frame.jacobian = *frame_jacobian_from_placements(
                self.model,
                &mut data.multibody,
                self.frame_id,
                ReferenceFrame::LocalWorldAligned,
            )?;
            update_frame(self.model, data, self.frame_id)?;
        }
        let mb = &data.multibody;
        let dt = self.dt;
        // ∂v⁺/∂(q, v, u) = (dt·∂a/∂q, I + dt·∂a/∂v, dt·M⁻¹); ∂q⁺ = [I, 0, 0] + dt·∂v⁺
        // (semi-implicit) or [I, dt·I, 0] (explicit); written column by column.
        let semi_implicit = self.integrator == Integrator::SemiImplicitEuler;
        let (fx, fu) = (&mut out.fx.data.0, &mut out.fu.data.0);
        for j in 0..NV {
            let (dq, dv, du) = (
                &mb.ddq_dq.data.0[j],
                &mb.ddq_dv.data.0[j],
                &mb.minv.data.0[j],
            );
            for i in 0..NV {
                let delta = if i == j { 1.0 } else { 0.0 };
                let (dvq, dvv, dvu) = (dq[i] * dt, delta + dv[i] * dt, du[i] * dt);
                fx[j][NV + i] = dvq;
                fx[NV + j][NV + i] = dvv;
                fu[j][NV + i] = dvu;
                if semi_implicit {
                    fx[j][i] = delta + dvq * dt;
                    fx[NV + j][i] = dvv * dt;
                    fu[j][i] = dvu * dt;
                } else {
                    fx[j][i] = delta;
                    fx[NV + j][i] = delta * dt;
                    fu[j][i] = 0.0;
                }
            }
        }
        out.lx = SVector::zeros();
        out.lu = SVector::zeros();
        out.lxx = SMatrix::zeros();
        out.lxu = SMatrix::zeros();
        out.luu = SMatrix::zeros();
        self.costs.add_derivatives(
            &CostInput {
                x,
                u,
                frame: &data.frame,
            },
            out,
        );
        scale(&mut out.lx, dt);
        scale(&mut out.lu, dt);
        scale(&mut out.lxx, dt);
        scale(&mut out.lxu, dt);
        scale(&mut out.luu, dt);
        Ok(())
    }

    fn semi_implicit_euler_step(&self) -> Option<f64> {
        // `∂q⁺/∂(q, v, u) = [I, 0, 0] + dt·∂v⁺/∂(q, v, u)`, formed exactly so in `calc_diff`.
        (self.integrator == Integrator::SemiImplicitEuler).then_some(self.dt)
    }

    fn control_bounds(&self) -> Option<ControlBounds<NU>> {
        self.bounds
    }
}

/// The terminal node: costs `C` (not scaled by `dt`) on frame `frame_id`.
#[derive(Clone, Copy, Debug)]
pub struct TerminalCosts<'m, C, const NV: usize, const NX: usize> {
    /// The robot.
    pub model: &'m Model<NV>,
    /// Index of the end-effector frame.
    pub frame_id: usize,
    /// Terminal costs (terms with `NU = 0`).
    pub costs: C,
}

impl<C, const NV: usize, const NX: usize> TerminalModel<NX> for TerminalCosts<'_, C, NV, NX>
where
    C: Cost<NV, NX, 0>,
{
    type Data = FreeFwdData<NV>;

    fn create_data(&self) -> Self::Data {
        const { assert!(NX == 2 * NV, "x = (q, v)") };
        FreeFwdData::new()
    }

    fn calc(&self, data: &mut Self::Data, x: &SVector<f64, NX>) -> Result<f64, ModelError> {
        finite(x)?;
        let (q, _) = split::<NV, NX>(x);
        forward_kinematics(self.model, &mut data.multibody, &q);
        update_frame(self.model, data, self.frame_id)?;
        let cost = self.costs.value(&CostInput {
            x,
            u: &SVector::<f64, 0>::zeros(),
            frame: &data.frame,
        });
        if cost.is_finite() {
            Ok(cost)
        } else {
            Err(ModelError::NonFinite)
        }
    }

    fn calc_diff(
        &self,
        data: &mut Self::Data,
        x: &SVector<f64, NX>,
        out: &mut TerminalDerivatives<NX>,
    ) -> Result<(), ModelError> {
        let (q, _) = split::<NV, NX>(x);
        data.frame.jacobian = *frame_jacobian(
            self.model,
            &mut data.multibody,
            &q,
            self.frame_id,
            ReferenceFrame::LocalWorldAligned,
        )?;
        update_frame(self.model, data, self.frame_id)?;
        let mut d = ActionDerivatives::<NX, 0>::zeros();
        self.costs.add_derivatives(
            &CostInput {
                x,
                u: &SVector::<f64, 0>::zeros(),
                frame: &data.frame,
            },
            &mut d,
        );
        out.lx = d.lx;
        out.lxx = d.lxx;
        Ok(())
    }
}
