//! The environment parameters every estimator produces — the paper's `a = [m, I, f_s]` and the
//! damping `b` and stiffness `κ` (section II-B) — their physical bounds, where they sit in a
//! regression's outputs, and the update law of eq. (8).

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
    /// `target` ([`Update::Filter`]).
    pub fn blend(&self, target: &Params, alpha: f64) -> Params {
        let a = self.values();
        let b = target.values();
        Params::from_values(core::array::from_fn(|i| a[i] + alpha * (b[i] - a[i])))
    }

    /// `[m, I_xx, I_yy, I_zz, b, κ, f_sx, f_sy, f_sz]`, the order of the acMPC parameter vector θ.
    pub fn values(&self) -> [f64; 9] {
        in_theta_order(
            self.mass,
            self.inertia,
            self.damping,
            self.stiffness,
            self.static_force,
        )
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
/// component in `[−max, max]`. An estimate is kept inside them; a prediction beyond their
/// magnitudes (or non-finite) is absurd and is rejected.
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

    /// Whether every entry of `p` is finite and within the bounds' magnitudes, `|v| ≤ max`
    /// (a rate of change of either sign, [`Update::Integral`]).
    fn contains_magnitude(&self, p: &Params) -> bool {
        let hi = self.upper();
        p.values()
            .iter()
            .zip(hi.iter())
            .all(|(v, h)| v.is_finite() && v.abs() <= *h)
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
    /// The names of [`ALL`](Self::ALL)'s outputs, as a training dataset names its columns
    /// (`a` in [`ParamMap::A`]'s order, then b and κ; kg, kg·m², N, N·s/m, N/m).
    pub const ALL_NAMES: [&'static str; 9] = [
        "mass",
        "ixx",
        "iyy",
        "izz",
        "fs_x",
        "fs_y",
        "fs_z",
        "damping",
        "stiffness",
    ];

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
        in_theta_order(
            self.mass,
            self.inertia,
            self.damping,
            self.stiffness,
            self.static_force,
        )
    }
}

/// The update law of eq. (8), `â̇ = E(a) dt`, where `E(a) = E[a | e_x]` is the GMR expectation
/// of the selected task's GMM_A. Two readings:
///
/// - [`Update::Integral`] — the literal law: `â ← Π(â + g·dt·E[a | e_x])`, the expectation
///   integrated at rate `g` (1/s; `g = 1` is the paper's equation) and projected onto the
///   [`Bounds`] each step so that it cannot wind up. The training data include the zero-mass
///   case, which "represents the reference behavior for each task" (section III, Table I):
///   where the errors look like the reference, `E[a | e_x] ≈ 0` and `â` stops; where they look
///   like a loaded task, `â` grows. It is integral action that drives the errors to the
///   reference behaviour, the estimate settling where the compensation is complete ("it
///   smoothly converges to minimal error", Fig. 3).
/// - [`Update::Filter`] — a first-order filter toward the expectation:
///   `â ← â + min(dt/τ, 1)(E[a | e_x] − â)`. It settles where `â = E[a | e_x(â)]`, the
///   parameters that explain the errors left *with* that estimate applied: a partial
///   compensation (the errors under compensation look like a lighter load). `τ ≤ dt` makes it
///   the plain GMR prediction.
///
/// Parameters a regression does not predict (its [`ParamMap`] leaves them out) do not move
/// under either law.
///
/// The integral holds only if `E[a | e_x] ≈ 0` where the compensation is complete. A GMM_A
/// trained on standardMPC's data (labels the true `a`) predicts the environment, not what the
/// estimate misses, so where eq. (3) does not model the task exactly (the door's hinge spring
/// and floor friction) the integral winds up to the bounds. The mobile iiwa14's bank is
/// therefore trained on *residuals*: runs with the controller holding `â = α a` (α from 0 to
/// 2), each row labelled `r = a − â` (`gmlmpc-sim collect --residual`, the recipe
/// `residual = true` of its `bank.toml`), so that GMM_A predicts what the held estimate misses, ≈ 0 at the truth, and
/// the integral `â̇ = g E[r | e_x]` stops there
/// ([`GmlMpcConfig::RESIDUAL`](super::GmlMpcConfig::RESIDUAL), the sim's default for that
/// bank). The filter remains the law of a bank trained on standardMPC's data
/// (the mobile Panda's, [`GmlMpcConfig::DEFAULT`](super::GmlMpcConfig::DEFAULT)).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Update {
    /// The first-order filter with time constant τ (s), > 0.
    Filter {
        /// Time constant τ (s).
        tau: f64,
    },
    /// The literal integral with gain g (1/s), > 0; 1 is the paper's eq. (8).
    Integral {
        /// Gain g (1/s).
        gain: f64,
    },
}

impl Update {
    /// The paper's eq. (8) as written: [`Update::Integral`] with gain 1.
    pub const PAPER: Update = Update::Integral { gain: 1.0 };

    /// [`Error::InvalidConfig`] unless τ or the gain is finite and positive.
    pub fn validate(&self) -> Result<(), Error> {
        let (Update::Filter { tau: v } | Update::Integral { gain: v }) = *self;
        if v.is_finite() && v > 0.0 {
            Ok(())
        } else {
            Err(Error::InvalidConfig)
        }
    }

    /// One step of length `dt` from `current` given the regression's output `mean` read
    /// through `map`; `None` — a rejected prediction — when the expectation is non-finite or
    /// absurd: an entry beyond the bounds' magnitude in either direction (for the filter, of
    /// the target, over `current` for the parameters `map` leaves out). Otherwise the result
    /// is inside `bounds`: the filter moves towards the target projected onto them (a
    /// regression extrapolating to a negative mass, for errors lighter than every training
    /// run's, targets 0 kg, not the stale estimate), the integral's step is projected. (A
    /// negative expectation of a mass is a rate for the integral: the errors look lighter
    /// than the reference, as after an overshoot, and the estimate comes down.)
    pub fn step<const DO: usize>(
        &self,
        current: &Params,
        mean: &[f64; DO],
        map: &ParamMap<DO>,
        bounds: &Bounds,
        dt: f64,
    ) -> Option<Params> {
        match *self {
            Update::Filter { tau } => {
                let target = map.read(mean, current);
                bounds
                    .contains_magnitude(&target)
                    .then(|| current.blend(&bounds.project(&target), (dt / tau).min(1.0)))
            }
            Update::Integral { gain } => {
                // The rate: the expectation of every mapped parameter, 0 for the others.
                let rate = map.read(mean, &Params::ZERO);
                if !bounds.contains_magnitude(&rate) {
                    return None;
                }
                let (a, r) = (current.values(), rate.values());
                let next = Params::from_values(core::array::from_fn(|i| a[i] + gain * dt * r[i]));
                Some(bounds.project(&next))
            }
        }
    }
}

/// `[m, I_xx, I_yy, I_zz, b, κ, f_sx, f_sy, f_sz]`: the parameters' order of θ, for values
/// ([`Params::values`]) and output indices ([`ParamMap`]) alike.
fn in_theta_order<T: Copy>(
    mass: T,
    [ix, iy, iz]: [T; 3],
    damping: T,
    stiffness: T,
    [fx, fy, fz]: [T; 3],
) -> [T; 9] {
    [mass, ix, iy, iz, damping, stiffness, fx, fy, fz]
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
    fn filter_moves_by_dt_over_tau_and_caps_at_the_target() {
        let u = Update::Filter { tau: 0.5 };
        let b = Bounds::DEFAULT;
        let mean = [10.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0];
        let p = u.step(&Params::ZERO, &mean, &ParamMap::A, &b, 0.1).unwrap();
        assert!((p.mass - 2.0).abs() < 1e-12);
        let target = Params {
            mass: 10.0,
            ..Params::ZERO
        };
        assert_eq!(
            u.step(&Params::ZERO, &mean, &ParamMap::A, &b, 5.0),
            Some(target)
        );
        assert_eq!(
            Update::Filter { tau: 0.0 }.validate(),
            Err(Error::InvalidConfig)
        );
    }

    #[test]
    fn integral_adds_gain_dt_times_the_expectation_and_projects() {
        let u = Update::Integral { gain: 2.0 };
        let b = Bounds::DEFAULT;
        // m = 10 kg, f_sz = −30 N expected; b and κ (not in map A) stay at 4 and 5.
        let mean = [10.0, 0.0, 0.0, 0.0, 0.0, 0.0, -30.0];
        let start = Params {
            mass: 1.0,
            damping: 4.0,
            stiffness: 5.0,
            ..Params::ZERO
        };
        let p = u.step(&start, &mean, &ParamMap::A, &b, 0.1).unwrap();
        assert!((p.mass - 3.0).abs() < 1e-12, "{p:?}");
        assert!((p.static_force[2] + 6.0).abs() < 1e-12);
        assert_eq!((p.damping, p.stiffness), (4.0, 5.0));
        // The expectation 0 holds the estimate: the reference behaviour.
        let zero = [0.0; 7];
        assert_eq!(u.step(&p, &zero, &ParamMap::A, &b, 0.1), Some(p));
        // A negative expectation lowers it, never below the bound (m ≥ 0).
        let lighter = [-5.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0];
        let q = u.step(&p, &lighter, &ParamMap::A, &b, 1.0).unwrap();
        assert_eq!(q.mass, 0.0);
        // Near the upper bound it is projected onto it: no wind-up.
        let heavy = Params {
            mass: 199.0,
            ..Params::ZERO
        };
        let r = u.step(&heavy, &mean, &ParamMap::A, &b, 1.0).unwrap();
        assert_eq!(r.mass, b.mass_max);
        // An absurd expectation, of either sign, is rejected.
        for m in [500.0, -500.0, f64::NAN] {
            let absurd = [m, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0];
            assert_eq!(u.step(&p, &absurd, &ParamMap::A, &b, 0.1), None);
        }
        // The filter moves towards a negative mass's projection, 0 kg, and refuses an absurd
        // target.
        let filter = Update::Filter { tau: 0.5 };
        let f = filter.step(&p, &lighter, &ParamMap::A, &b, 0.1).unwrap();
        assert!((f.mass - 0.8 * p.mass).abs() < 1e-12, "{f:?}");
        for m in [500.0, -500.0, f64::NAN] {
            let absurd = [m, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0];
            assert_eq!(filter.step(&p, &absurd, &ParamMap::A, &b, 0.1), None);
        }
        assert_eq!(Update::PAPER, Update::Integral { gain: 1.0 });
        assert_eq!(
            Update::Integral { gain: f64::NAN }.validate(),
            Err(Error::InvalidConfig)
        );
    }
}
