//! The spring–mass–damper environment of eq. (3) and the PD acceleration surrogate of
//! eq. (4), as functions of the end-effector [`FrameMotion`] and [`TrackingErrors`], with their
//! derivatives with respect to `(q, v)` from the [`FrameState`] and [`FrameErrors`].

use nalgebra::{Matrix3, SMatrix, Vector3, Vector6};

use crate::spatial::Inertia;

use super::task_error::{FrameErrors, FrameMotion, FrameReference, FrameState, TrackingErrors};
use super::{Error, finite};

/// The diagonal gains of eq. (4), `ẍ_ee = ẍ_d + K_D ė + K_P e` (all entries > 0).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PdGains {
    /// Diagonal of `K_P` (1/s²).
    pub kp: Vector6<f64>,
    /// Diagonal of `K_D` (1/s).
    pub kd: Vector6<f64>,
}

impl PdGains {
    /// Gains with the given diagonals; [`Error::InvalidParameter`] unless every entry is
    /// finite and positive.
    pub fn new(kp: Vector6<f64>, kd: Vector6<f64>) -> Result<Self, Error> {
        if kp
            .iter()
            .chain(kd.iter())
            .all(|g| g.is_finite() && *g > 0.0)
        {
            Ok(PdGains { kp, kd })
        } else {
            Err(Error::InvalidParameter)
        }
    }

    /// The surrogate end-effector acceleration of eq. (4).
    pub fn acceleration(
        &self,
        reference: &FrameReference,
        errors: &TrackingErrors,
    ) -> Vector6<f64> {
        reference.acceleration.to_vector()
            + self.kd.component_mul(&errors.twist)
            + self.kp.component_mul(&errors.pose)
    }
}

/// The contacted environment of eq. (3): diagonal `H_env`, `B_env`, `K_env` and the static
/// wrench `λ_s = [f_s; (R r_s) × f_s]`.
///
/// The paper estimates only the linear part `f_s` and computes the angular part from the
/// forward kinematics: here it is the moment about the end-effector origin of `f_s` applied
/// at the environment's reference point `r_s` (e.g. a payload's centre of mass, the handle's
/// grasp point), fixed in the end-effector frame, so it turns with the end effector. For a
/// payload of mass `m` with centre of mass at `r_s`, `f_s = −m g` makes `λ_s` exactly the
/// wrench that holds it at rest.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SmdEnvironment {
    /// Diagonal of `H_env`: `[m, m, m, I_xx, I_yy, I_zz]` (kg, kg·m²), ≥ 0.
    pub inertia: Vector6<f64>,
    /// Diagonal of `B_env` (N·s/m on the linear, N·m·s/rad on the angular entries), ≥ 0.
    pub damping: Vector6<f64>,
    /// Diagonal of `K_env` (N/m, N·m/rad), ≥ 0.
    pub stiffness: Vector6<f64>,
    /// Linear part `f_s` of the static wrench, world axes (N).
    pub static_force: Vector3<f64>,
    /// Point of application `r_s` of `f_s` relative to the end-effector origin, in
    /// end-effector axes (m).
    pub static_offset: Vector3<f64>,
}

impl SmdEnvironment {
    /// No environment: `λ_c = 0` (standard MPC).
    pub const NONE: SmdEnvironment = SmdEnvironment {
        inertia: Vector6::new(0.0, 0.0, 0.0, 0.0, 0.0, 0.0),
        damping: Vector6::new(0.0, 0.0, 0.0, 0.0, 0.0, 0.0),
        stiffness: Vector6::new(0.0, 0.0, 0.0, 0.0, 0.0, 0.0),
        static_force: Vector3::new(0.0, 0.0, 0.0),
        static_offset: Vector3::new(0.0, 0.0, 0.0),
    };

    /// The paper's parameters `a = [m, I, f_s]` and `b`, `κ` (section II-B): `H_env =
    /// diag(m, m, m, I_xx, I_yy, I_zz)`, `B_env = diag(b, b, b, 0, 0, 0)`, `K_env = diag(κ, κ,
    /// κ, 0, 0, 0)`, static force `f_s` at `r_s`. [`Error::InvalidParameter`] for a negative or
    /// non-finite entry.
    ///
    /// `b` and `κ` are translational (kg/s, kg/s²), as the paper's units say: a door's hinge
    /// damping and spring, a floor's drag, all reach the hand as forces. Put on the rotations
    /// too, the same numbers would be a wrist spring in N·m/rad that no task has, and the MPC's
    /// model would fight the orientation tracking with it (the closed-loop door run diverged so).
    /// Set [`damping`](Self::damping) and [`stiffness`](Self::stiffness) directly for an
    /// environment with rotational terms.
    pub fn new(
        mass: f64,
        inertia: Vector3<f64>,
        damping: f64,
        stiffness: f64,
        static_force: Vector3<f64>,
        static_offset: Vector3<f64>,
    ) -> Result<Self, Error> {
        let env = SmdEnvironment {
            inertia: Vector6::new(mass, mass, mass, inertia.x, inertia.y, inertia.z),
            damping: Vector6::new(damping, damping, damping, 0.0, 0.0, 0.0),
            stiffness: Vector6::new(stiffness, stiffness, stiffness, 0.0, 0.0, 0.0),
            static_force,
            static_offset,
        };
        env.validate()?;
        Ok(env)
    }

    /// `Ok` if `H_env`, `B_env`, `K_env` are finite and non-negative and `f_s`, `r_s` finite.
    pub fn validate(&self) -> Result<(), Error> {
        let mut diag = self
            .inertia
            .iter()
            .chain(self.damping.iter())
            .chain(self.stiffness.iter());
        let mut vectors = self.static_force.iter().chain(self.static_offset.iter());
        if diag.all(|x| x.is_finite() && *x >= 0.0) && vectors.all(|x| x.is_finite()) {
            Ok(())
        } else {
            Err(Error::InvalidParameter)
        }
    }

    /// `H_env` as a rigid body fixed to the end effector, and the rest of eq. (3) as an
    /// environment: `(body, rest)`.
    ///
    /// `body` has mass `m`, the smallest linear entry of `H_env` (the three are equal from
    /// [`new`](Self::new)), its centre at `r_s`, and `H_env`'s angular entries (world axes) as
    /// its rotational inertia, `Rᵀ diag(I) R` in end-effector axes at rotation `R`. `rest` keeps
    /// the linear entries' excess over `m`, the damping, the stiffness and `r_s`, and takes the
    /// body's weight out of the static force, `f_s + m g` with `g` the gravity in world axes
    /// (a model that carries the body feels its weight, which `f_s` already holds). A model
    /// carrying `body` under the wrench of `rest` is eq. (3) with the end effector's true
    /// acceleration in place of eq. (4)'s surrogate.
    pub fn split_rigid_body(
        &self,
        rotation: &Matrix3<f64>,
        gravity: &Vector3<f64>,
    ) -> (Inertia, SmdEnvironment) {
        let linear = self.inertia.fixed_rows::<3>(0);
        let m = linear.min().max(0.0);
        let angular = Matrix3::from_diagonal(&self.inertia.fixed_rows::<3>(3).into_owned());
        let body = Inertia::new(m, self.static_offset, rotation.tr_mul(&angular) * rotation);
        let mut rest = *self;
        rest.inertia = Vector6::new(linear[0] - m, linear[1] - m, linear[2] - m, 0.0, 0.0, 0.0);
        rest.static_force += gravity * m;
        (body, rest)
    }

    /// The static wrench `λ_s = [f_s; (R r_s) × f_s]` at end-effector rotation `R`.
    pub fn static_wrench(&self, rotation: &Matrix3<f64>) -> Vector6<f64> {
        let f = self.static_force;
        let n = (rotation * self.static_offset).cross(&f);
        Vector6::new(f.x, f.y, f.z, n.x, n.y, n.z)
    }

    /// The wrench of eq. (3) that the robot applies on the environment,
    /// `λ_c = H_env ẍ_ee + B_env ν + K_env e + λ_s`, with `ẍ_ee` from eq. (4) and `ν` the
    /// end-effector twist, LOCAL_WORLD_ALIGNED.
    pub fn wrench(
        &self,
        gains: &PdGains,
        motion: &FrameMotion,
        errors: &TrackingErrors,
        reference: &FrameReference,
    ) -> Result<Vector6<f64>, Error> {
        let lambda = self
            .inertia
            .component_mul(&gains.acceleration(reference, errors))
            + self.damping.component_mul(&motion.twist.to_vector())
            + self.stiffness.component_mul(&errors.pose)
            + self.static_wrench(&motion.placement.rotation);
        finite(&lambda)?;
        Ok(lambda)
    }

    /// `(∂λ_c/∂q, ∂λ_c/∂v)`: with `∂ė/∂q = −∂ν/∂q` and `∂ė/∂v = −J`,
    /// `∂λ/∂q = (B − H K_D) ∂ν/∂q + (H K_P + K) ∂e/∂q + [0; (J_ω,j × R r_s) × f_s]_j`,
    /// `∂λ/∂v = (B − H K_D) J`.
    pub fn wrench_derivatives<const NV: usize>(
        &self,
        gains: &PdGains,
        state: &FrameState<NV>,
        errors: &FrameErrors<NV>,
    ) -> Result<(SMatrix<f64, 6, NV>, SMatrix<f64, 6, NV>), Error> {
        let twist_gain = self.damping - self.inertia.component_mul(&gains.kd);
        let pose_gain = self.inertia.component_mul(&gains.kp) + self.stiffness;
        let mut dq = SMatrix::<f64, 6, NV>::zeros();
        let mut dv = SMatrix::<f64, 6, NV>::zeros();
        let r = state.motion.placement.rotation * self.static_offset;
        let columns = dq.data.0.iter_mut().zip(dv.data.0.iter_mut());
        let inputs = state
            .twist_dq
            .data
            .0
            .iter()
            .zip(errors.pose_dq.data.0.iter());
        for (j, ((dq_j, dv_j), (twist_j, pose_j))) in columns.zip(inputs).enumerate() {
            let jac_j = &state.jacobian.data.0[j];
            for i in 0..6 {
                dq_j[i] = twist_gain[i] * twist_j[i] + pose_gain[i] * pose_j[i];
                dv_j[i] = twist_gain[i] * jac_j[i];
            }
            let w = Vector3::new(jac_j[3], jac_j[4], jac_j[5]);
            let dn = w.cross(&r).cross(&self.static_force);
            for (d, n) in dq_j[3..].iter_mut().zip(dn.iter()) {
                *d += n;
            }
        }
        finite(&dq)?;
        finite(&dv)?;
        Ok((dq, dv))
    }
}
