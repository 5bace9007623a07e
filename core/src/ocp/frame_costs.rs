//! End-effector placement and velocity tracking (Crocoddyl's `ResidualModelFramePlacement`
//! and `ResidualModelFrameVelocity` with a weighted quadratic activation): residual `r`,
//! value `weight · ½ Σ_j w_j r_j²`, gradient `weight · R_xᵀ (w ∘ r)` with the exact residual
//! Jacobian `R_x`, Gauss–Newton Hessian `weight · R_xᵀ diag(w) R_x`. The references are
//! plain fields, so each node of a horizon holds its own (a time-varying reference); with
//! `NU = 0` the terms are terminal terms.

use nalgebra::{SMatrix, SVector, Vector6};

use super::action::ActionDerivatives;
use super::cost::{Cost, CostInput, FrameKinematics};
use crate::algorithms::{
    Error, ReferenceFrame, forward_kinematics_acc, frame_velocity, frame_velocity_derivatives,
};
use crate::multibody::{Data, Model};
use crate::spatial::{Motion, Se3, jlog6, log6};

/// Adds `weight · R_ᵀ (w ∘ r)` and `weight · Rᵀ diag(w) R` over the first `N` state entries.
fn add_gauss_newton<const N: usize, const NX: usize, const NU: usize>(
    weight: f64,
    activation: &Vector6<f64>,
    r: &Vector6<f64>,
    jr: &SMatrix<f64, 6, N>,
    out: &mut ActionDerivatives<NX, NU>,
) {
    let wj = SMatrix::<f64, 6, N>::from_fn(|i, j| weight * activation[i] * jr[(i, j)]);
    let g = wj.tr_mul(r);
    let h = wj.tr_mul(jr);
    for a in 0..N {
        out.lx[a] += g[a];
        for b in 0..N {
            out.lxx[(a, b)] += h[(a, b)];
        }
    }
}

/// `weight · ½ Σ_j w_j r_j²` with `r = log6(M_ref⁻¹ · M(q))` the SE(3) error of the node's
/// end-effector frame in its LOCAL frame (linear part first); residual Jacobian
/// `[Jlog6(M_ref⁻¹ M) · J_local, 0]`, `J_local = blockdiag(Rᵀ, Rᵀ) · J_lwa`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FramePlacement {
    /// Term weight.
    pub weight: f64,
    /// Reference placement `M_ref` of the frame, in the world.
    pub reference: Se3,
    /// Per-component activation weights `w_j` (linear, then angular).
    pub activation: Vector6<f64>,
}

impl FramePlacement {
    /// The error placement `M_ref⁻¹ · M` of a frame.
    fn error<const NV: usize>(&self, frame: &FrameKinematics<NV>) -> Se3 {
        self.reference.inverse() * Se3::new(frame.rotation, frame.translation)
    }

    /// The residual `log6(M_ref⁻¹ · M)` of a frame.
    pub fn residual<const NV: usize>(&self, frame: &FrameKinematics<NV>) -> Vector6<f64> {
        log6(&self.error(frame)).to_vector()
    }
}

impl<const NV: usize, const NX: usize, const NU: usize> Cost<NV, NX, NU> for FramePlacement {
    fn value(&self, input: &CostInput<'_, NV, NX, NU>) -> f64 {
        let r = self.residual(input.frame);
        0.5 * self.weight * r.component_mul(&r).dot(&self.activation)
    }

    fn add_derivatives(
        &self,
        input: &CostInput<'_, NV, NX, NU>,
        out: &mut ActionDerivatives<NX, NU>,
    ) {
        let frame = input.frame;
        let error = self.error(frame);
        let r = log6(&error).to_vector();
        let rt = frame.rotation.transpose();
        let j = &frame.jacobian;
        let mut local = SMatrix::<f64, 6, NV>::zeros();
        local
            .fixed_rows_mut::<3>(0)
            .copy_from(&(rt * j.fixed_rows::<3>(0)));
        local
            .fixed_rows_mut::<3>(3)
            .copy_from(&(rt * j.fixed_rows::<3>(3)));
        let jr = jlog6(&error) * local;
        add_gauss_newton(self.weight, &self.activation, &r, &jr, out);
    }
}

/// `weight · ½ Σ_j w_j r_j²` with `r = v_f(q, v) − v_ref` the spatial velocity of a frame in
/// the sense `reference_frame` (LOCAL or LOCAL_WORLD_ALIGNED as in Crocoddyl; WORLD also
/// works) minus a reference twist; residual Jacobian `[∂v_f/∂q, ∂v_f/∂v]` from
/// [`frame_velocity_derivatives`].
///
/// The node's frame kinematics carry no velocities, so the term runs its own kinematic pass
/// (a [`Data`] on the stack) at `(q, v)` for its frame.
#[derive(Clone, Copy, Debug)]
pub struct FrameVelocity<'m, const NV: usize> {
    model: &'m Model<NV>,
    frame_id: usize,
    /// In which sense the frame velocity (and the reference) is expressed.
    pub reference_frame: ReferenceFrame,
    /// Term weight.
    pub weight: f64,
    /// Reference twist `v_ref` (linear, angular).
    pub reference: Motion,
    /// Per-component activation weights `w_j` (linear, then angular).
    pub activation: Vector6<f64>,
}

impl<'m, const NV: usize> FrameVelocity<'m, NV> {
    /// The term on frame `frame_id` of `model`; `Err(UnknownFrame)` if there is no such frame.
    pub fn new(
        model: &'m Model<NV>,
        frame_id: usize,
        reference_frame: ReferenceFrame,
        weight: f64,
        reference: Motion,
        activation: Vector6<f64>,
    ) -> Result<Self, Error> {
        model.frames.get(frame_id).ok_or(Error::UnknownFrame)?;
        Ok(FrameVelocity {
            model,
            frame_id,
            reference_frame,
            weight,
            reference,
            activation,
        })
    }

    /// The index of the tracked frame.
    pub fn frame_id(&self) -> usize {
        self.frame_id
    }

    /// Kinematic pass at the state `x = (q, v)` into `data`.
    fn kinematics<const NX: usize>(&self, data: &mut Data<NV>, x: &SVector<f64, NX>) {
        const { assert!(NX == 2 * NV, "x = (q, v)") };
        let q = SVector::<f64, NV>::from_fn(|i, _| x[i]);
        let v = SVector::<f64, NV>::from_fn(|i, _| x[NV + i]);
        forward_kinematics_acc(self.model, data, &q, &v, &SVector::zeros());
    }

    /// The residual `v_f(q, v) − v_ref` at the state `x = (q, v)`.
    pub fn residual<const NX: usize>(&self, x: &SVector<f64, NX>) -> Result<Vector6<f64>, Error> {
        let mut data = Data::new();
        self.kinematics(&mut data, x);
        let vf = frame_velocity(self.model, &data, self.frame_id, self.reference_frame)?;
        Ok((vf - self.reference).to_vector())
    }
}

impl<const NV: usize, const NX: usize, const NU: usize> Cost<NV, NX, NU> for FrameVelocity<'_, NV> {
    /// NaN (which the action models report as non-finite) only if the frame is unknown,
    /// which [`FrameVelocity::new`] rules out.
    fn value(&self, input: &CostInput<'_, NV, NX, NU>) -> f64 {
        self.residual(input.x).map_or(f64::NAN, |r| {
            0.5 * self.weight * r.component_mul(&r).dot(&self.activation)
        })
    }

    fn add_derivatives(
        &self,
        input: &CostInput<'_, NV, NX, NU>,
        out: &mut ActionDerivatives<NX, NU>,
    ) {
        let mut data = Data::new();
        self.kinematics(&mut data, input.x);
        let rf = self.reference_frame;
        let derivatives = frame_velocity(self.model, &data, self.frame_id, rf).and_then(|vf| {
            frame_velocity_derivatives(self.model, &data, self.frame_id, rf).map(|d| (vf, d))
        });
        let Ok((vf, (dq, dv))) = derivatives else {
            out.lx[0] = f64::NAN;
            return;
        };
        let r = (vf - self.reference).to_vector();
        let jr = SMatrix::<f64, 6, NX>::from_fn(
            |i, j| {
                if j < NV { dq[(i, j)] } else { dv[(i, j - NV)] }
            },
        );
        add_gauss_newton(self.weight, &self.activation, &r, &jr, out);
    }
}

#[cfg(test)]
mod tests {
    //! Central finite differences on `MOBILE_IIWA14` at pseudo-random states: gradients
    //! exactly, Hessians against `weight · R_xᵀ diag(w) R_x` with `R_x` the central-difference
    //! residual Jacobian.

    use super::*;
    use crate::ocp::{ActionModel, FreeFwdEuler, Integrator, TerminalCosts, TerminalModel};
    use crate::ocp::{FrameKinematics, TerminalDerivatives};
    use crate::robots::MOBILE_IIWA14;
    use crate::spatial::exp6;
    use nalgebra::{SMatrix, Vector3};
    use std::boxed::Box;

    const NV: usize = 10;
    const NX: usize = 20;
    const NU: usize = 10;
    const STEP: f64 = 1e-5;
    const ACTIVATION: [f64; 6] = [1.0, 2.0, 0.5, 1.5, 3.0, 0.7];

    fn model() -> (&'static Model<NV>, usize) {
        let m: &'static Model<NV> = &MOBILE_IIWA14;
        (m, m.frame_index("ee").unwrap())
    }

    /// A pseudo-random state and control (xorshift on `seed`).
    fn random_point(seed: u64) -> (SVector<f64, NX>, SVector<f64, NU>) {
        let mut s = seed.wrapping_mul(0x9E37_79B9_7F4A_7C15) | 1;
        let mut next = move || {
            s ^= s << 13;
            s ^= s >> 7;
            s ^= s << 17;
            (s >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0
        };
        let x = SVector::from_fn(|i, _| if i < NV { 1.5 } else { 1.0 } * next());
        let u = SVector::from_fn(|_, _| 20.0 * next());
        (x, u)
    }

    fn close<const R: usize, const C: usize>(
        a: &SMatrix<f64, R, C>,
        b: &SMatrix<f64, R, C>,
        tol: f64,
        what: &str,
    ) {
        let scale = b.amax().max(1.0);
        let err = (a - b).amax();
        assert!(err <= tol * scale, "{what}: error {err:e}\n{a}\n{b}");
    }

    /// The node's end-effector kinematics at `x`, as the action model computes them.
    fn frame_at(x: &SVector<f64, NX>) -> FrameKinematics<NV> {
        let (model, frame_id) = model();
        let m: FreeFwdEuler<'_, _, NV, NX, NU> = FreeFwdEuler {
            model,
            frame_id,
            dt: 0.01,
            integrator: Integrator::SemiImplicitEuler,
            costs: (placement(Se3::IDENTITY),),
            bounds: None,
            contact: None,
        };
        let mut data = Box::new(m.create_data());
        let u = SVector::<f64, NU>::zeros();
        let mut d = Box::new(ActionDerivatives::zeros());
        m.calc(&mut data, x, &u).unwrap();
        m.calc_diff(&mut data, x, &u, &mut d).unwrap();
        data.frame
    }

    fn term<C: Cost<NV, NX, NU>>(
        c: &C,
        x: &SVector<f64, NX>,
        u: &SVector<f64, NU>,
    ) -> (f64, Box<ActionDerivatives<NX, NU>>) {
        let frame = frame_at(x);
        let input = CostInput {
            x,
            u,
            frame: &frame,
        };
        let mut d = Box::new(ActionDerivatives::zeros());
        c.add_derivatives(&input, &mut d);
        (c.value(&input), d)
    }

    /// Checks the gradient against central differences of the value and the Hessian against
    /// Gauss–Newton with the central-difference Jacobian of `residual`.
    fn check<C: Cost<NV, NX, NU>>(
        c: &C,
        weight: f64,
        residual: impl Fn(&SVector<f64, NX>) -> Vector6<f64>,
        x: &SVector<f64, NX>,
        u: &SVector<f64, NU>,
        what: &str,
    ) {
        let (v, d) = term(c, x, u);
        let r = residual(x);
        let w = Vector6::from(ACTIVATION);
        assert!((v - 0.5 * weight * r.component_mul(&r).dot(&w)).abs() < 1e-12 * v.max(1.0));
        let mut lx = SVector::<f64, NX>::zeros();
        let mut jr = SMatrix::<f64, 6, NX>::zeros();
        for j in 0..NX {
            let mut e = SVector::<f64, NX>::zeros();
            e[j] = STEP;
            lx[j] = (term(c, &(x + e), u).0 - term(c, &(x - e), u).0) / (2.0 * STEP);
            jr.set_column(
                j,
                &((residual(&(x + e)) - residual(&(x - e))) / (2.0 * STEP)),
            );
        }
        close(&d.lx, &lx, 1e-6, what);
        let gn = jr.transpose() * SMatrix::<f64, 6, 6>::from_diagonal(&w) * jr * weight;
        close(&d.lxx, &gn, 1e-6, what);
        close(&d.lxx, &d.lxx.transpose(), 1e-12, what);
        assert_eq!(d.lu.amax(), 0.0, "{what}: no control dependence");
        assert_eq!(d.luu.amax(), 0.0);
        assert_eq!(d.lxu.amax(), 0.0);
    }

    fn placement(reference: Se3) -> FramePlacement {
        FramePlacement {
            weight: 50.0,
            reference,
            activation: Vector6::from(ACTIVATION),
        }
    }

    fn velocity(rf: ReferenceFrame, reference: Motion) -> FrameVelocity<'static, NV> {
        let (model, frame_id) = model();
        FrameVelocity::new(
            model,
            frame_id,
            rf,
            3.0,
            reference,
            Vector6::from(ACTIVATION),
        )
        .unwrap()
    }

    const TARGET_TWIST: Motion = Motion {
        linear: Vector3::new(0.3, -0.2, 0.5),
        angular: Vector3::new(0.4, 0.1, -0.6),
    };

    #[test]
    fn frame_placement_matches_central_differences() {
        let reference = Se3::new(
            exp6(&Motion::new(Vector3::zeros(), Vector3::new(0.3, -1.2, 0.8))).rotation,
            Vector3::new(0.9, 0.25, 0.6),
        );
        let c = placement(reference);
        for seed in 1..6 {
            let (x, u) = random_point(seed);
            let r = c.residual(&frame_at(&x));
            assert!(r.norm() > 0.1 && r.fixed_rows::<3>(3).norm() < 3.0);
            check(
                &c,
                c.weight,
                |x| c.residual(&frame_at(x)),
                &x,
                &u,
                "placement",
            );
        }
    }

    #[test]
    fn frame_velocity_matches_central_differences() {
        for rf in [ReferenceFrame::Local, ReferenceFrame::LocalWorldAligned] {
            let c = velocity(rf, TARGET_TWIST);
            for seed in 11..16 {
                let (x, u) = random_point(seed);
                assert!(c.residual(&x).unwrap().norm() > 0.1);
                check(&c, c.weight, |x| c.residual(x).unwrap(), &x, &u, "velocity");
            }
        }
    }

    /// At the reference the residual, the value and the gradient vanish; the Hessian is the
    /// (positive semi-definite) Gauss–Newton one.
    #[test]
    fn zero_residual_at_the_reference() {
        let (x, u) = random_point(21);
        let frame = frame_at(&x);
        let c = placement(Se3::new(frame.rotation, frame.translation));
        let (v, d) = term(&c, &x, &u);
        assert!(
            v.abs() < 1e-24 && d.lx.amax() < 1e-12,
            "{v} {}",
            d.lx.amax()
        );
        check(
            &c,
            c.weight,
            |x| c.residual(&frame_at(x)),
            &x,
            &u,
            "placement at ref",
        );
        for rf in [ReferenceFrame::Local, ReferenceFrame::LocalWorldAligned] {
            let c0 = velocity(rf, Motion::ZERO);
            let vf = Motion::from_vector(&c0.residual(&x).unwrap());
            let c = velocity(rf, vf);
            let (v, d) = term(&c, &x, &u);
            assert!(
                v.abs() < 1e-24 && d.lx.amax() < 1e-12,
                "{v} {}",
                d.lx.amax()
            );
            check(
                &c,
                c.weight,
                |x| c.residual(x).unwrap(),
                &x,
                &u,
                "velocity at ref",
            );
            assert!(d.lxx.symmetric_eigenvalues().min() > -1e-9);
        }
    }

    #[test]
    fn unknown_frame_is_an_error() {
        let (model, _) = model();
        let r = FrameVelocity::new(
            model,
            usize::MAX,
            ReferenceFrame::Local,
            1.0,
            Motion::ZERO,
            Vector6::repeat(1.0),
        );
        assert_eq!(r.err(), Some(Error::UnknownFrame));
    }

    /// In the action model (times `dt`) and as terminal terms (`NU = 0`), with a reference
    /// that differs per node.
    #[test]
    fn running_and_terminal_nodes_match_central_differences() {
        let (model, frame_id) = model();
        let (x, u) = random_point(31);
        let reference = |k: usize| {
            Se3::new(
                exp6(&Motion::new(
                    Vector3::zeros(),
                    Vector3::new(0.1 * k as f64, 1.0, 0.2),
                ))
                .rotation,
                Vector3::new(0.8, 0.1 * k as f64, 0.7),
            )
        };
        let node = |k: usize| FreeFwdEuler {
            model,
            frame_id,
            dt: 0.01,
            integrator: Integrator::SemiImplicitEuler,
            costs: (
                placement(reference(k)),
                velocity(ReferenceFrame::LocalWorldAligned, TARGET_TWIST),
            ),
            bounds: None,
            contact: None,
        };
        let nodes = [node(0), node(3)];
        let mut data = Box::new(nodes[0].create_data());
        let costs = nodes.map(|m| m.calc(&mut data, &x, &u).unwrap().1);
        assert!((costs[0] - costs[1]).abs() > 1e-3, "per-node reference");
        let m = &nodes[1];
        let mut d = Box::new(ActionDerivatives::zeros());
        m.calc(&mut data, &x, &u).unwrap();
        m.calc_diff(&mut data, &x, &u, &mut d).unwrap();
        let mut lx = SVector::<f64, NX>::zeros();
        for j in 0..NX {
            let mut e = SVector::<f64, NX>::zeros();
            e[j] = STEP;
            let p = m.calc(&mut data, &(x + e), &u).unwrap().1;
            let n = m.calc(&mut data, &(x - e), &u).unwrap().1;
            lx[j] = (p - n) / (2.0 * STEP);
        }
        close(&d.lx, &lx, 1e-6, "running Lx");
        let t = TerminalCosts {
            model,
            frame_id,
            costs: (
                placement(reference(5)),
                velocity(ReferenceFrame::Local, TARGET_TWIST),
            ),
        };
        let mut td = Box::new(t.create_data());
        let mut dt = Box::new(TerminalDerivatives::zeros());
        t.calc(&mut td, &x).unwrap();
        t.calc_diff(&mut td, &x, &mut dt).unwrap();
        for j in 0..NX {
            let mut e = SVector::<f64, NX>::zeros();
            e[j] = STEP;
            let p = t.calc(&mut td, &(x + e)).unwrap();
            let n = t.calc(&mut td, &(x - e)).unwrap();
            lx[j] = (p - n) / (2.0 * STEP);
        }
        close(&dt.lx, &lx, 1e-6, "terminal Lx");
        close(
            &dt.lxx,
            &dt.lxx.transpose(),
            1e-12,
            "terminal Lxx symmetric",
        );
        assert!(dt.lxx.symmetric_eigenvalues().min() > -1e-9);
    }
}
