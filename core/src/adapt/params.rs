//! The environment parameters every estimator produces — the paper's `a = [m, I, f_s]` and the
//! damping `b` and stiffness `κ` (section II-B) — their physical bounds, where they sit in a
//! regression's outputs, and the first-order update of eq. (8).

use nalgebra::Vector3;

use super::Error;
use crate::contact::SmdEnvironment;

/// The SMD parameters of eq. (3) as the paper estimates them: `H_env = diag(m, m, m, I)`,
/// translational damping `b` and stiffness `κ` ([`SmdEnvironment::new`]), and the linear static
/// force `f_s`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Params {
    /// Mass m (kg).
    pub mass: f64,
    /// Inertia diagonal `[I_xx, I_yy, I_zz]` (kg·m²).
    pub inertia: [f64; 3],
    /// Damping b (kg/s).
    pub damping: f64,
    /// Stiffness κ (kg/s²).
    pub stiffness: f64,
    /// Static force `f_s`, world axes (N).
    pub static_force: [f64; 3],
}

impl Params {
    /// No environment (λ_c = 0).
    pub const ZERO: Params = Params {
        mass: 0.0,
        inertia: [0.0; 3],
        damping: 0.0,
        stiffness: 0.0,
        static_force: [0.0; 3],
    };

    /// The environment of eq. (3) with these parameters and the static force applied at
    /// `static_offset` (end-effector axes, see [`SmdEnvironment`]).
    pub fn environment(&self, static_offset: &Vector3<f64>) -> Result<SmdEnvironment, Error> {
        SmdEnvironment::new(
            self.mass,
            Vector3::from(self.inertia),
            self.damping,
            self.stiffness,
            Vector3::from(self.static_force),
            *static_offset,
        )
        .map_err(|_| Error::InvalidConfig)
    }

    /// Whether every entry is finite.
    pub fn is_finite(&self) -> bool {
        self.values().iter().all(|v| v.is_finite())
    }

    /// `self + α (target − self)` entry by entry: one step of the first-order update toward
    /// `target` (eq. 8, see [`Update`]).
    pub fn blend(&self, target: &Params, alpha: f64) -> Params {
        let a = self.values();
        let b = target.values();
        Params::from_values(core::array::from_fn(|i| a[i] + alpha * (b[i] - a[i])))
    }

    /// `[m, I_xx, I_yy, I_zz, b, κ, f_sx, f_sy, f_sz]`, the order of the acMPC parameter vector θ.
    pub fn values(&self) -> [f64; 9] {
        let [ix, iy, iz] = self.inertia;
        let [fx, fy, fz] = self.static_force;
        [
            self.mass,
            ix,
            iy,
            iz,
            self.damping,
            self.stiffness,
            fx,
            fy,
            fz,
        ]
    }

    /// The inverse of [`values`](Self::values).
    pub fn from_values(v: [f64; 9]) -> Params {
        Params {
            mass: v[0],
            inertia: [v[1], v[2], v[3]],
            damping: v[4],
            stiffness: v[5],
            static_force: [v[6], v[7], v[8]],
        }
    }
}

/// Physical bounds: mass, inertia, damping and stiffness in `[0, max]`, every static-force
/// component in `[−max, max]`. A prediction outside them is absurd and is rejected.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Bounds {
    /// Largest mass (kg).
    pub mass_max: f64,
    /// Largest inertia diagonal entry (kg·m²).
    pub inertia_max: f64,
    /// Largest damping (kg/s).
    pub damping_max: f64,
    /// Largest stiffness (kg/s²).
    pub stiffness_max: f64,
    /// Largest |f_s| component (N).
    pub static_force_max: f64,
}

impl Bounds {
    /// 200 kg, 50 kg·m², 1000 kg/s, 10⁴ kg/s², 2000 N: well beyond the paper's environments
    /// (at most a 50 kg door, b = 10, κ = 15) and the iiwa14's payload.
    pub const DEFAULT: Bounds = Bounds {
        mass_max: 200.0,
        inertia_max: 50.0,
        damping_max: 1.0e3,
        stiffness_max: 1.0e4,
        static_force_max: 2.0e3,
    };

    /// [`Error::InvalidConfig`] unless every bound is finite and positive.
    pub fn validate(&self) -> Result<(), Error> {
        let b = self.upper();
        if b.iter().all(|v| v.is_finite() && *v > 0.0) {
            Ok(())
        } else {
            Err(Error::InvalidConfig)
        }
    }

    /// Whether `p` is finite and within the bounds.
    pub fn contains(&self, p: &Params) -> bool {
        let (lo, hi) = (self.lower(), self.upper());
        p.values()
            .iter()
            .zip(lo.iter().zip(hi.iter()))
            .all(|(v, (l, h))| v.is_finite() && *l <= *v && *v <= *h)
    }

    /// `p` clipped into the bounds entry by entry (the Euclidean projection onto the box);
    /// a NaN entry becomes 0.
    pub fn project(&self, p: &Params) -> Params {
        let (lo, hi) = (self.lower(), self.upper());
        let v = p.values();
        Params::from_values(core::array::from_fn(|i| {
            if v[i].is_nan() {
                0.0
            } else {
                v[i].clamp(lo[i], hi[i])
            }
        }))
    }

    fn upper(&self) -> [f64; 9] {
        let (i, f) = (self.inertia_max, self.static_force_max);
        [
            self.mass_max,
            i,
            i,
            i,
            self.damping_max,
            self.stiffness_max,
            f,
            f,
            f,
        ]
    }

    fn lower(&self) -> [f64; 9] {
        let f = -self.static_force_max;
        [0.0, 0.0, 0.0, 0.0, 0.0, 0.0, f, f, f]
    }
}

impl Default for Bounds {
    fn default() -> Self {
        Self::DEFAULT
    }
}

/// Where each parameter sits in the output vector of a `DO`-output regression; `None` leaves
/// the parameter where it is.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct ParamMap<const DO: usize> {
    /// Output index of m.
    pub mass: Option<usize>,
    /// Output indices of `I_xx, I_yy, I_zz`.
    pub inertia: [Option<usize>; 3],
    /// Output index of b.
    pub damping: Option<usize>,
    /// Output index of κ.
    pub stiffness: Option<usize>,
    /// Output indices of `f_sx, f_sy, f_sz`.
    pub static_force: [Option<usize>; 3],
}

impl ParamMap<7> {
    /// The paper's `a = [m, I_xx, I_yy, I_zz, f_sx, f_sy, f_sz]` (GMM_A of eq. 8, and the baked
    /// single mixture, which shares GMM_A's outputs).
    pub const A: ParamMap<7> = ParamMap {
        mass: Some(0),
        inertia: [Some(1), Some(2), Some(3)],
        damping: None,
        stiffness: None,
        static_force: [Some(4), Some(5), Some(6)],
    };
}

impl ParamMap<9> {
    /// `a` followed by b and κ: a single mixture predicting every parameter.
    pub const ALL: ParamMap<9> = ParamMap {
        mass: Some(0),
        inertia: [Some(1), Some(2), Some(3)],
        damping: Some(7),
        stiffness: Some(8),
        static_force: [Some(4), Some(5), Some(6)],
    };
}

impl<const DO: usize> ParamMap<DO> {
    /// Reads nothing: every parameter stays where it is.
    pub const NONE: ParamMap<DO> = ParamMap {
        mass: None,
        inertia: [None; 3],
        damping: None,
        stiffness: None,
        static_force: [None; 3],
    };

    /// [`Error::InvalidConfig`] when an index is out of range or used twice.
    pub fn validate(&self) -> Result<(), Error> {
        let idx = self.indices();
        let ok = idx.iter().enumerate().all(|(n, i)| match i {
            None => true,
            Some(i) => *i < DO && !idx[..n].contains(&Some(*i)),
        });
        if ok {
            Ok(())
        } else {
            Err(Error::InvalidConfig)
        }
    }

    /// The parameters of `base` with every mapped one replaced by its output in `y`
    /// (an out-of-range index, which [`validate`](Self::validate) refuses, reads NaN).
    pub fn read(&self, y: &[f64; DO], base: &Params) -> Params {
        let idx = self.indices();
        let b = base.values();
        Params::from_values(core::array::from_fn(|n| match idx[n] {
            None => b[n],
            Some(i) => y.get(i).copied().unwrap_or(f64::NAN),
        }))
    }

    fn indices(&self) -> [Option<usize>; 9] {
        let [ix, iy, iz] = self.inertia;
        let [fx, fy, fz] = self.static_force;
        [
            self.mass,
            ix,
            iy,
            iz,
            self.damping,
            self.stiffness,
            fx,
            fy,
            fz,
        ]
    }
}

/// The update law of eq. (8), `â̇ = E(a) dt`, read as a first-order filter toward the GMR
/// expectation: `â ← â + (dt/τ)(E[a | e_x] − â)` (with `dt/τ` capped at 1).
///
/// Integrated literally, `â̇ = E[a | e_x]` would grow `â` without bound at the rate of the
/// expected value — a 12 kg payload would become 12 kg more every second — which contradicts the
/// paper's own figures (the estimate settles, smoothly). The filter keeps the fixed point the
/// paper needs (`â = E[a | e_x]` when the errors settle), integrates the expectation with the
/// step dt as eq. (8) writes, and its time constant τ is the smoothing the paper reports;
/// `τ ≤ dt` makes it the plain GMR prediction.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Update {
    /// Time constant τ (s), > 0.
    pub tau: f64,
}

impl Update {
    /// [`Error::InvalidConfig`] unless τ is finite and positive.
    pub fn validate(&self) -> Result<(), Error> {
        if self.tau.is_finite() && self.tau > 0.0 {
            Ok(())
        } else {
            Err(Error::InvalidConfig)
        }
    }

    /// One step of length `dt` from `current` toward `target`.
    pub fn step(&self, current: &Params, target: &Params, dt: f64) -> Params {
        current.blend(target, (dt / self.tau).min(1.0))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn values_round_trip_and_map_reads_outputs() {
        let p = Params::from_values([1.0, 2.0, 3.0, 4.0, 5.0, 6.0, 7.0, 8.0, 9.0]);
        assert_eq!(Params::from_values(p.values()), p);
        let y = [10.0, 11.0, 12.0, 13.0, 14.0, 15.0, 16.0];
        let q = ParamMap::A.read(&y, &p);
        assert_eq!(
            q.values(),
            [10.0, 11.0, 12.0, 13.0, 5.0, 6.0, 14.0, 15.0, 16.0]
        );
        ParamMap::A.validate().unwrap();
        ParamMap::ALL.validate().unwrap();
        let mut bad = ParamMap::A;
        bad.stiffness = Some(0);
        assert_eq!(bad.validate(), Err(Error::InvalidConfig));
        bad.stiffness = Some(7);
        assert_eq!(bad.validate(), Err(Error::InvalidConfig));
    }

    #[test]
    fn bounds_contain_and_project() {
        let b = Bounds::DEFAULT;
        assert!(b.contains(&Params::ZERO));
        let p = Params {
            mass: 250.0,
            damping: -1.0,
            static_force: [-3.0e3, 1.0, f64::NAN],
            ..Params::ZERO
        };
        assert!(!b.contains(&p));
        let q = b.project(&p);
        assert!(b.contains(&q));
        assert_eq!(q.mass, 200.0);
        assert_eq!(q.damping, 0.0);
        assert_eq!(q.static_force, [-2.0e3, 1.0, 0.0]);
    }

    #[test]
    fn update_moves_by_dt_over_tau_and_caps_at_the_target() {
        let u = Update { tau: 0.5 };
        let target = Params {
            mass: 10.0,
            ..Params::ZERO
        };
        let p = u.step(&Params::ZERO, &target, 0.1);
        assert!((p.mass - 2.0).abs() < 1e-12);
        assert_eq!(u.step(&Params::ZERO, &target, 5.0), target);
        assert_eq!(Update { tau: 0.0 }.validate(), Err(Error::InvalidConfig));
    }
}
