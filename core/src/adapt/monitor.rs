//! Do no harm: a monitor around an estimator that falls back to standard MPC when the estimate
//! cannot be trusted, and that bounds how fast the estimate may move.
//!
//! Each tick the inner estimator is updated as usual (so its windows keep reading the errors
//! and it can recover), then:
//!
//! 1. **Out of distribution.** When the inner estimator's evidence, the best eq. (6) score of
//!    its bank ([`Estimator::evidence`]), stays below [`MonitorConfig::min_evidence`] for
//!    [`MonitorConfig::persist`] ticks, no trained model explains the errors: the fallback
//!    holds for the rest of the run (until [`Estimator::reset`]); a bank that has once failed
//!    to explain the robot is not trusted to steer it again.
//! 2. **Out of the trained range.** An estimate outside [`MonitorConfig::trained`] (the
//!    range the bank was trained on, with its margin) is not used while it is outside.
//!
//!    For both, the fallback is standard MPC (λ_c = 0), or, with
//!    [`MonitorConfig::hold_last_safe`], the *last safe estimate*: the one handed on at the
//!    last tick on which a task was committed, the evidence was above the threshold, no
//!    check called for a fallback and the estimate had settled (zero, standard MPC, if there
//!    was none). Holding stops the adaptation where the bank still explained the robot;
//!    dropping the estimate replaces a working contact model by none, and the transient that
//!    follows can cost more than the unexplained errors did. An estimate still on its way
//!    (eq. (8) moving it, or a selection that has just changed) is no contact model to keep:
//!    it is *settled* when its speed, in units of the rate limits and averaged over
//!    [`MonitorConfig::persist`] ticks, is at most [`MonitorConfig::settled`].
//! 3. **Tracking degraded while adapting.** While the estimate is not standard MPC's, the mean
//!    squared end-effector twist error over the last [`MonitorConfig::persist`] ticks is
//!    compared with its value over the same span before adaptation began. Above
//!    `ratio² ·` that value (and above `floor²`) the adaptation made things worse: the
//!    fallback is standard MPC for the rest of the run (until [`Estimator::reset`]), held or
//!    not.
//!
//! Every estimate handed on moves toward the inner one at no more than
//! [`MonitorConfig::rate`] per second in mass, inertia and static force (damping and
//! stiffness, eq. (7)'s convex combinations of known values, are not limited). The reason of
//! a fallback is reported in [`Status::fallback`].

use super::{
    Bounds, Error, Estimate, Estimator, Observation, Params, Standard, Status, estimate_of,
};
use nalgebra::Vector3;

/// Why the monitor does not hand on the inner estimate.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Fallback {
    /// No trained model explains the errors: standard MPC.
    OutOfDistribution,
    /// The estimate left the trained range: standard MPC while it is outside.
    OutOfRange,
    /// Tracking degraded while adapting: standard MPC for the rest of the run.
    TrackingDegraded,
}

impl Fallback {
    /// A short name (`ood`, `range`, `tracking`).
    pub fn name(self) -> &'static str {
        match self {
            Fallback::OutOfDistribution => "ood",
            Fallback::OutOfRange => "range",
            Fallback::TrackingDegraded => "tracking",
        }
    }
}

/// The monitor's thresholds (see the [module](self) docs).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MonitorConfig {
    /// Evidence (nats of mean log-likelihood) below which the errors are out of distribution;
    /// −∞ turns the check off.
    pub min_evidence: f64,
    /// Ticks a check must hold before it trips, and the span of the tracking comparison (≥ 1).
    pub persist: u32,
    /// The range the bank was trained on, margin included; `None`: the check is off.
    pub trained: Option<Bounds>,
    /// Largest ratio of the RMS twist error while adapting to the one before (> 1); ∞ turns
    /// the tracking check off.
    pub ratio: f64,
    /// RMS twist error below which tracking never counts as degraded (m/s and rad/s).
    pub floor: f64,
    /// Largest rate of change of the handed-on mass (kg/s), inertia (kg·m²/s) and static force
    /// (N/s).
    pub rate: RateLimits,
    /// Where the static force acts (end-effector axes, m), as the inner estimator's.
    pub static_offset: Vector3<f64>,
    /// Out of distribution or out of range, hold the last safe estimate instead of falling
    /// back to standard MPC (see the [module](self) docs).
    pub hold_last_safe: bool,
    /// Largest averaged speed of an estimate, as a fraction of [`MonitorConfig::rate`], at
    /// which it is settled and may be held (≥ 0; ∞: every safe estimate is).
    pub settled: f64,
}

/// Rate limits of the handed-on estimate.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RateLimits {
    /// kg/s.
    pub mass: f64,
    /// kg·m²/s.
    pub inertia: f64,
    /// N/s.
    pub static_force: f64,
}

impl MonitorConfig {
    fn validate(&self) -> Result<(), Error> {
        let r = &self.rate;
        let pos = |x: f64| !x.is_nan() && x > 0.0;
        let ok = self.persist > 0
            && !self.min_evidence.is_nan()
            && self.min_evidence < f64::INFINITY
            && self.ratio > 1.0
            && self.floor.is_finite()
            && self.floor >= 0.0
            && self.settled >= 0.0
            && pos(r.mass)
            && pos(r.inertia)
            && pos(r.static_force)
            && self.static_offset.iter().all(|v| v.is_finite());
        match (ok, &self.trained) {
            (false, _) => Err(Error::InvalidConfig),
            (true, Some(b)) => b.validate(),
            (true, None) => Ok(()),
        }
    }
}

/// An estimator `E` under the monitor (see the [module](self) docs).
#[derive(Clone)]
pub struct Monitored<E> {
    inner: E,
    config: MonitorConfig,
    /// Ticks in a row the evidence has been below the threshold.
    low_evidence: u32,
    /// Squared twist errors of the last `persist` ticks.
    errors: ErrorWindow,
    /// The window's mean before adaptation began (set when it begins).
    baseline: Option<f64>,
    /// The fallback that holds for the rest of the run, once one has tripped.
    latched: Option<Fallback>,
    /// The estimate handed on last.
    handed: Params,
    /// The last safe estimate (see the [module](self) docs).
    safe: Params,
    /// The handed-on estimate's speed in units of the rate limits, averaged over `persist`
    /// ticks (a first-order filter).
    speed: f64,
}

/// The running mean of the last `len` squared pose errors, `len ≤` [`ErrorWindow::CAP`].
#[derive(Clone, Copy, Debug)]
struct ErrorWindow {
    values: [f64; ErrorWindow::CAP],
    len: usize,
    next: usize,
    count: usize,
}

impl ErrorWindow {
    const CAP: usize = 1024;

    fn new(len: u32) -> Self {
        ErrorWindow {
            values: [0.0; Self::CAP],
            len: (len as usize).clamp(1, Self::CAP),
            next: 0,
            count: 0,
        }
    }

    fn push(&mut self, v: f64) {
        self.values[self.next] = v;
        self.next = (self.next + 1) % self.len;
        self.count = (self.count + 1).min(self.len);
    }

    /// The mean once the window is full.
    fn mean(&self) -> Option<f64> {
        (self.count == self.len)
            .then(|| self.values[..self.len].iter().sum::<f64>() / self.len as f64)
    }
}

impl<E> Monitored<E> {
    /// `inner` under a monitor of `config`; [`Error::InvalidConfig`] for a threshold out of
    /// range.
    pub fn new(inner: E, config: MonitorConfig) -> Result<Self, Error> {
        config.validate()?;
        Ok(Monitored {
            inner,
            config,
            low_evidence: 0,
            errors: ErrorWindow::new(config.persist),
            baseline: None,
            latched: None,
            handed: Params::ZERO,
            safe: Params::ZERO,
            speed: 0.0,
        })
    }

    /// The estimator inside.
    pub fn inner(&self) -> &E {
        &self.inner
    }
}

impl<E> Monitored<E> {
    /// The fallback this tick calls for, if any, given the inner estimate `inner`.
    fn check<const EX: usize>(&mut self, inner: &Estimate) -> Option<Fallback>
    where
        E: Estimator<EX>,
    {
        if self.latched.is_some() {
            return self.latched;
        }
        let low = self
            .inner
            .evidence()
            .is_some_and(|s| s < self.config.min_evidence);
        self.low_evidence = if low {
            self.low_evidence.saturating_add(1)
        } else {
            0
        };
        if self.low_evidence >= self.config.persist {
            self.latched = Some(Fallback::OutOfDistribution);
            return self.latched;
        }
        let adapting = inner.params != Params::ZERO;
        match (adapting, self.baseline, self.errors.mean()) {
            (false, _, _) => self.baseline = None,
            (true, None, mean) => self.baseline = mean,
            (true, Some(base), Some(now)) => {
                let limit = (self.config.ratio * self.config.ratio * base)
                    .max(self.config.floor * self.config.floor);
                if now > limit {
                    self.latched = Some(Fallback::TrackingDegraded);
                    return self.latched;
                }
            }
            (true, Some(_), None) => {}
        }
        match &self.config.trained {
            Some(range) if !range.contains(&inner.params) => Some(Fallback::OutOfRange),
            _ => None,
        }
    }

    /// How fast the estimate moves from `from` to `to` over `dt`, in units of the rate limits:
    /// the largest of its mass, inertia and static force rates over their limits.
    fn speed(&self, from: &Params, to: &Params, dt: f64) -> f64 {
        let r = &self.config.rate;
        let rate = |a: f64, b: f64, limit: f64| libm::fabs(b - a) / (limit * dt);
        let inertia = (0..3).map(|i| rate(from.inertia[i], to.inertia[i], r.inertia));
        let force = (0..3).map(|i| rate(from.static_force[i], to.static_force[i], r.static_force));
        inertia
            .chain(force)
            .fold(rate(from.mass, to.mass, r.mass), f64::max)
    }

    /// `target` reached from the last handed-on estimate at the rate limits over `dt`.
    fn rate_limited(&self, target: &Params, dt: f64) -> Params {
        let r = &self.config.rate;
        let step = |from: f64, to: f64, rate: f64| from + (to - from).clamp(-rate * dt, rate * dt);
        let h = &self.handed;
        Params {
            mass: step(h.mass, target.mass, r.mass),
            inertia: core::array::from_fn(|i| step(h.inertia[i], target.inertia[i], r.inertia)),
            static_force: core::array::from_fn(|i| {
                step(h.static_force[i], target.static_force[i], r.static_force)
            }),
            ..*target
        }
    }
}

impl<E: Estimator<EX>, const EX: usize> Estimator<EX> for Monitored<E> {
    fn update(&mut self, observation: &Observation<EX>, dt: f64) -> Result<Estimate, Error> {
        let inner = self.inner.update(observation, dt)?;
        self.errors.push(observation.ee.twist_error.norm_squared());
        let fallback = self.check::<EX>(&inner);
        let target = match fallback {
            None => inner.params,
            Some(Fallback::TrackingDegraded) => Params::ZERO,
            Some(_) if self.config.hold_last_safe => self.safe,
            Some(_) => Params::ZERO,
        };
        let handed = self.rate_limited(&target, dt);
        let speed = self.speed(&self.handed, &handed, dt);
        self.speed += (speed - self.speed) / f64::from(self.config.persist);
        self.handed = handed;
        let settled = self.speed <= self.config.settled;
        if fallback.is_none() && self.low_evidence == 0 && inner.status.task.is_some() && settled {
            self.safe = self.handed;
        }
        Ok(self.estimate_with(inner.status, fallback))
    }

    fn estimate(&self) -> Estimate {
        let status = self.inner.estimate().status;
        self.estimate_with(status, self.latched)
    }

    fn evidence(&self) -> Option<f64> {
        self.inner.evidence()
    }

    fn reset(&mut self) {
        self.inner.reset();
        self.low_evidence = 0;
        self.errors = ErrorWindow::new(self.config.persist);
        self.baseline = None;
        self.latched = None;
        self.handed = Params::ZERO;
        self.safe = Params::ZERO;
        self.speed = 0.0;
    }
}

impl<E> Monitored<E> {
    fn estimate_with(&self, status: Status, fallback: Option<Fallback>) -> Estimate {
        let status = Status { fallback, ..status };
        if self.handed == Params::ZERO {
            Estimate {
                status,
                ..Standard::ESTIMATE
            }
        } else {
            estimate_of(&self.handed, &self.config.static_offset, status)
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::adapt::EeMotion;

    /// An estimator whose evidence and estimate the test sets.
    struct Scripted {
        evidence: Option<f64>,
        params: Params,
        task: Option<usize>,
    }

    impl Estimator<1> for Scripted {
        fn update(&mut self, _: &Observation<1>, _: f64) -> Result<Estimate, Error> {
            Ok(self.estimate())
        }
        fn estimate(&self) -> Estimate {
            let status = Status {
                task: self.task,
                ..Status::NONE
            };
            estimate_of(&self.params, &Vector3::zeros(), status)
        }
        fn reset(&mut self) {}
        fn evidence(&self) -> Option<f64> {
            self.evidence
        }
    }

    const CONFIG: MonitorConfig = MonitorConfig {
        min_evidence: -50.0,
        persist: 5,
        trained: Some(Bounds {
            mass_max: 10.0,
            inertia_max: 1.0,
            damping_max: 10.0,
            stiffness_max: 10.0,
            static_force_max: 100.0,
        }),
        ratio: f64::INFINITY,
        floor: 0.0,
        rate: RateLimits {
            mass: 50.0,
            inertia: 5.0,
            static_force: 200.0,
        },
        static_offset: Vector3::new(0.0, 0.0, 0.0),
        hold_last_safe: false,
        settled: f64::INFINITY,
    };

    const OBSERVATION: Observation<1> = Observation {
        e_x: [0.0],
        ee: EeMotion::ZERO,
    };

    fn monitored(evidence: f64, mass: f64) -> Monitored<Scripted> {
        let params = Params {
            mass,
            ..Params::ZERO
        };
        let inner = Scripted {
            evidence: Some(evidence),
            params,
            task: Some(0),
        };
        Monitored::new(inner, CONFIG).unwrap()
    }

    /// [`monitored`] holding the last safe estimate, after enough ticks to hand `mass` on.
    fn holding(mass: f64, task: Option<usize>) -> Monitored<Scripted> {
        let mut m = monitored(0.0, mass);
        m.inner.task = task;
        m.config.hold_last_safe = true;
        for _ in 0..20 {
            assert_eq!(m.update(&OBSERVATION, 0.01).unwrap().status.fallback, None);
        }
        assert!((m.estimate().params.mass - mass).abs() < 1e-12);
        m
    }

    fn hand_on(m: &mut Monitored<Scripted>, ticks: usize) -> Estimate {
        for _ in 1..ticks {
            m.update(&OBSERVATION, 0.01).unwrap();
        }
        m.update(&OBSERVATION, 0.01).unwrap()
    }

    #[test]
    fn holding_keeps_the_estimate_of_the_last_safe_tick() {
        // Out of distribution: the estimate adapted while the evidence was falling is not
        // kept, the one before it is, for good.
        let mut m = holding(2.0, Some(0));
        m.inner.evidence = Some(-51.0);
        m.inner.params.mass = 6.0;
        let e = hand_on(&mut m, 5);
        assert_eq!(e.status.fallback, Some(Fallback::OutOfDistribution));
        m.inner.evidence = Some(0.0);
        let e = hand_on(&mut m, 20);
        assert!((e.params.mass - 2.0).abs() < 1e-12, "{}", e.params.mass);
        assert_eq!(e.status.fallback, Some(Fallback::OutOfDistribution));
        // Out of range: the last estimate in range, while outside; the inner one once back.
        let mut m = holding(2.0, Some(0));
        m.inner.params.mass = 12.0;
        let e = hand_on(&mut m, 10);
        assert_eq!(e.status.fallback, Some(Fallback::OutOfRange));
        assert!((e.params.mass - 2.0).abs() < 1e-12, "{}", e.params.mass);
        m.inner.params.mass = 3.0;
        let e = hand_on(&mut m, 10);
        assert_eq!(e.status.fallback, None);
        assert!((e.params.mass - 3.0).abs() < 1e-12, "{}", e.params.mass);
        // An estimate handed on with no task committed is not safe: standard MPC.
        let mut m = holding(2.0, None);
        m.inner.evidence = Some(-51.0);
        let e = hand_on(&mut m, 20);
        assert_eq!(e.status.fallback, Some(Fallback::OutOfDistribution));
        assert_eq!(e.params, Params::ZERO);
    }

    #[test]
    fn an_estimate_on_its_way_is_not_held() {
        // Settled at a tenth of the rate limits: the mass moving at 50 kg/s is not, at rest
        // it is once the averaged speed (over `persist` = 5 ticks) has decayed below 0.1.
        let mut m = holding(2.0, Some(0));
        m.config.settled = 0.1;
        m.inner.params.mass = 4.0;
        let e = hand_on(&mut m, 4);
        assert!((e.params.mass - 4.0).abs() < 1e-12, "{}", e.params.mass);
        m.inner.evidence = Some(-51.0);
        let e = hand_on(&mut m, 20);
        assert_eq!(e.status.fallback, Some(Fallback::OutOfDistribution));
        assert!((e.params.mass - 2.0).abs() < 1e-12, "{}", e.params.mass);
        // Given time to settle at 4 kg, that is what is held.
        let mut m = holding(2.0, Some(0));
        m.config.settled = 0.1;
        m.inner.params.mass = 4.0;
        hand_on(&mut m, 30);
        m.inner.evidence = Some(-51.0);
        let e = hand_on(&mut m, 20);
        assert_eq!(e.status.fallback, Some(Fallback::OutOfDistribution));
        assert!((e.params.mass - 4.0).abs() < 1e-12, "{}", e.params.mass);
        // Never settled: standard MPC.
        let mut m = monitored(0.0, 8.0);
        m.config.hold_last_safe = true;
        m.config.settled = 0.1;
        hand_on(&mut m, 10);
        m.inner.evidence = Some(-51.0);
        let e = hand_on(&mut m, 30);
        assert_eq!(e.status.fallback, Some(Fallback::OutOfDistribution));
        assert_eq!(e.params, Params::ZERO);
    }

    #[test]
    fn evidence_within_the_bank_never_trips_and_below_it_trips_for_good() {
        let mut m = monitored(-49.0, 2.0);
        for _ in 0..100 {
            let e = m.update(&OBSERVATION, 0.01).unwrap();
            assert_eq!(e.status.fallback, None);
        }
        assert!((m.estimate().params.mass - 2.0).abs() < 1e-12);
        // The errors shift out of every model: after `persist` ticks, standard MPC.
        m.inner.evidence = Some(-51.0);
        let falls: [_; 6] =
            core::array::from_fn(|_| m.update(&OBSERVATION, 0.01).unwrap().status.fallback);
        assert_eq!(falls[3], None);
        assert_eq!(falls[4], Some(Fallback::OutOfDistribution));
        // The estimate goes back to zero at the rate limit, and stays there when the evidence
        // returns.
        m.inner.evidence = Some(0.0);
        for _ in 0..10 {
            m.update(&OBSERVATION, 0.01).unwrap();
        }
        let e = m.estimate();
        assert_eq!(e.params, Params::ZERO);
        assert_eq!(e.status.fallback, Some(Fallback::OutOfDistribution));
        m.reset();
        assert_eq!(m.estimate().status.fallback, None);
    }

    #[test]
    fn an_estimate_out_of_the_trained_range_is_standard_mpc_and_moves_are_rate_limited() {
        let mut m = monitored(0.0, 8.0);
        // 8 kg at 50 kg/s in ticks of 10 ms: half a kilogram a tick.
        let e = m.update(&OBSERVATION, 0.01).unwrap();
        assert!((e.params.mass - 0.5).abs() < 1e-12, "{}", e.params.mass);
        m.inner.params.mass = 12.0;
        let e = m.update(&OBSERVATION, 0.01).unwrap();
        assert_eq!(e.status.fallback, Some(Fallback::OutOfRange));
        assert!((e.params.mass - 0.0).abs() < 1e-12);
        m.inner.params.mass = 3.0;
        let e = m.update(&OBSERVATION, 0.01).unwrap();
        assert_eq!(e.status.fallback, None);
        assert!((e.params.mass - 0.5).abs() < 1e-12);
    }

    #[test]
    fn thresholds_out_of_range_are_refused() {
        let bad = MonitorConfig {
            persist: 0,
            ..CONFIG
        };
        assert!(Monitored::new(monitored(0.0, 0.0).inner, bad).is_err());
        let bad = MonitorConfig {
            ratio: 1.0,
            ..CONFIG
        };
        assert!(Monitored::new(monitored(0.0, 0.0).inner, bad).is_err());
        let bad = MonitorConfig {
            settled: f64::NAN,
            ..CONFIG
        };
        assert!(Monitored::new(monitored(0.0, 0.0).inner, bad).is_err());
    }
}
