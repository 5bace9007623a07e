//! gmL-MPC (section II-C/D): the hierarchical estimator.
//!
//! Each tick, for every known task j:
//!
//! 1. **Score (eq. 6).** `ln p(e_x | GMM_B,j)` enters a [`LoglikWindow<N>`]; the score is the
//!    window's mean log-likelihood `(1/N) Σ ln p(e_x,k | GMM_B,j)` (the paper's
//!    `log(exp(mean log))` is that mean). A sample of −∞ (a density that underflows, or a point
//!    so far out that the Mahalanobis distance overflows) makes the score −∞ until it has left
//!    the window, N samples later.
//! 2. **Selection of a task (eq. 6's argmax with a convergence rule).** A bank holds several
//!    models per task — one per variation of Table I whose known b and κ eq. (7) weighs, e.g.
//!    the eight door hinges — and eq. (6) picks "the most probable task": the models are
//!    grouped by their [`TaskModel::task`] (with [`Selection::by_task`]; without it every model
//!    is a task of its own), and a task scores the best score of its models
//!    (Fig. 2: "the most similar models for each task"). Which task is *selected* is a
//!    sequential test on the log-likelihood ratio of the leading task over the runner-up
//!    ([`Selection`], `adapt::selection`): commit once the lead is sure, and replace a
//!    selected task only when another leads it by the switch's margin for the switch's
//!    ticks, so one noisy tick cannot flip it. Models of the same task, nearly alike, never
//!    have to out-score one another. When **every** model scores −∞, nothing explains the
//!    errors: the selection is dropped and the estimator is back to standard MPC
//!    (λ_c = 0, â = 0).
//! 3. **Damping and stiffness (eq. 7).** `b̂ = Σ w_i b_i`, `κ̂ = Σ w_i κ_i` over the models whose
//!    score is not −∞, with `w_i = exp(S_i − max S) / Σ_k exp(S_k − max S)`: the paper's
//!    "normalized log-exp-log likelihood" read as the softmax of the scores S_i, i.e. the
//!    likelihoods exp(S_i) normalised to sum to 1 (normalising the log-scores themselves would
//!    give weights of either sign). Subtracting the maximum keeps it finite.
//! 4. **Mass, inertia, static force (eq. 8).** `â` is updated from `E[a | e_x]` by the law of
//!    [`Update`], the expectation read as [`Prediction`] says: from GMM_A*, the GMM_A of the
//!    selected task's most likely model this tick ("the model from the set GMM_A with the
//!    highest log-exp-log likelihood"), or averaged over the selected task's GMM_A with the
//!    eq. (7) weights, projected onto the [`Bounds`]. A non-finite or absurd prediction
//!    (beyond the bounds' magnitudes) is rejected and counted, and `â` kept (while every model
//!    of the selected task scores −∞ its GMM_A usually cannot predict either).
//!
//! Before a task is selected the estimate is standard MPC's (λ_c = 0); the weights are reported
//! all along. [`Status::task`] names the selected task by the bank index of its first model,
//! [`Status::model`] the model GMM_A* of this tick.

use nalgebra::Vector3;

use super::selection::{Selection, Selector, Switch, Transition};
use super::{
    Bounds, Error, Estimate, Estimator, MAX_TASKS, Observation, ParamMap, Params, Standard, Status,
    Update, check_inputs, estimate_of,
};
use crate::gmm::baked::{KnownEnvironment, TaskModels};
use crate::gmm::{GmmError, LoglikWindow, Mixture, Regression};

/// The task a model's name belongs to: the part before the first `_` (`push_mu0.2` → `push`,
/// `door_b2_k15` → `door`, `doorf_b2_k0` → `doorf`, the door with floor friction; `carry` →
/// `carry`), the naming of the trained models (`models/gmm/README.md`).
///
/// ```
/// assert_eq!(gmlmpc_core::adapt::task_of("push_mu0.2"), "push");
/// assert_eq!(gmlmpc_core::adapt::task_of("carry"), "carry");
/// ```
pub fn task_of(model: &str) -> &str {
    model.split('_').next().unwrap_or(model)
}

/// One model of a known task: GMM_A for eq. (8), GMM_B for eq. (6), the known b and κ for
/// eq. (7), and the task it is a variation of (eq. 6 selects a task).
pub trait TaskModel<const EX: usize, const DA: usize> {
    /// GMM_A, the regression `E[a | e_x]`.
    fn gmm_a(&self) -> &dyn Regression<EX, DA>;
    /// GMM_B, the density of e_x.
    fn gmm_b(&self) -> &dyn Mixture<EX>;
    /// The task's damping and stiffness.
    fn known(&self) -> KnownEnvironment;
    /// The task the model belongs to; models with the same task form one group of eq. (6).
    fn task(&self) -> &str;
}

impl<const EX: usize, const DA: usize> TaskModel<EX, DA> for TaskModels<EX, DA> {
    fn gmm_a(&self) -> &dyn Regression<EX, DA> {
        self.gmm_a
    }
    fn gmm_b(&self) -> &dyn Mixture<EX> {
        self.gmm_b
    }
    fn known(&self) -> KnownEnvironment {
        self.known
    }
    fn task(&self) -> &str {
        task_of(self.task)
    }
}

/// A task's models by reference (mixtures built at run time or in tests).
#[derive(Clone, Copy)]
pub struct Task<'a, const EX: usize, const DA: usize> {
    /// GMM_A (eq. 8).
    pub gmm_a: &'a dyn Regression<EX, DA>,
    /// GMM_B (eq. 6).
    pub gmm_b: &'a dyn Mixture<EX>,
    /// Known b and κ (eq. 7).
    pub known: KnownEnvironment,
    /// The task this model is a variation of (eq. 6).
    pub task: &'a str,
}

impl<const EX: usize, const DA: usize> TaskModel<EX, DA> for Task<'_, EX, DA> {
    fn gmm_a(&self) -> &dyn Regression<EX, DA> {
        self.gmm_a
    }
    fn gmm_b(&self) -> &dyn Mixture<EX> {
        self.gmm_b
    }
    fn known(&self) -> KnownEnvironment {
        self.known
    }
    fn task(&self) -> &str {
        self.task
    }
}

/// Where eq. (8) reads `E[a | e_x]` once a task is selected.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Prediction {
    /// The paper's: the GMR of GMM_A*, the selected task's most likely model this tick.
    MostLikelyModel,
    /// The GMRs of the selected task's models averaged with the eq. (7) weights renormalised
    /// over the task, `Σ w_i E_i[a | e_x] / Σ w_i` (a model at −∞, weight 0, or whose GMR
    /// fails is left out): the expectation under the task's models as eq. (7) weighs them.
    ///
    /// When the task's variations are nearly alike where the errors are, as the door's eight
    /// hinges at rest once the estimate holds the door, their scores tie and the most likely
    /// model changes from tick to tick. A variation that never varies a parameter (a door
    /// without a spring has no holding force to learn) then stops the integral wherever it
    /// happens to win; averaged, it only slows it.
    TaskAverage,
}

/// Configuration of a [`GmlMpc`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct GmlMpcConfig<const DA: usize> {
    /// Where m, I and f_s sit in GMM_A's outputs ([`ParamMap::A`] for the baked models); a
    /// mapped b or κ is overridden by eq. (7).
    pub map: ParamMap<DA>,
    /// Physical bounds of every estimate.
    pub bounds: Bounds,
    /// The eq. (8) update.
    pub update: Update,
    /// The convergence rule.
    pub selection: Selection,
    /// Which GMM_A eq. (8) reads.
    pub prediction: Prediction,
    /// Where f_s acts, end-effector axes (m).
    pub static_offset: Vector3<f64>,
}

impl GmlMpcConfig<7> {
    /// The settings of the firmware and of banks trained on standardMPC's data (the mobile
    /// Panda's): [`ParamMap::A`], default bounds, the eq. (8) filter with τ = 0.3 s ([`Update`]
    /// says why not the literal integral for such a bank, and why the mobile iiwa14's residual
    /// bank runs the integral instead), a task selected after leading the other tasks for 15
    /// ticks (0.1 s at 150 Hz) by 1 nat, and `f_s` acting at the centre of a 0.1 m object on
    /// the flange, 5 cm out along its normal.
    pub const DEFAULT: Self = GmlMpcConfig {
        map: ParamMap::A,
        bounds: Bounds::DEFAULT,
        update: Update::Filter { tau: 0.3 },
        selection: Selection {
            consecutive: 15,
            margin: 1.0,
            by_task: false,
            switch: Switch {
                margin: 1.0,
                consecutive: 15,
                restart: false,
                held_below: f64::INFINITY,
            },
        },
        prediction: Prediction::MostLikelyModel,
        static_offset: Vector3::new(0.0, 0.0, 0.05),
    };

    /// [`DEFAULT`](Self::DEFAULT) for a bank whose GMM_A predict the residual `r = a − â` of
    /// the estimate held (the mobile iiwa14's baked bank, `residual = true` in its `bank.toml`):
    /// eq. (8) as the integral `â̇ = g E[r | e_x]` with `g = 2 /s`, one over the experiments'
    /// 0.5 s horizon (25 nodes of 0.02 s), so that the estimate closes the residual no faster
    /// than the MPC responds to it within its horizon and each step reads errors the previous
    /// estimate has already shaped. Eq. (6) selects a *task* among the models grouped by
    /// task and holds it ([`Selection::by_task`], [`Switch::NEVER`]), with
    /// [`DEFAULT`](Self::DEFAULT)'s streak and margin, and eq. (8) reads the selected task's
    /// GMM_A averaged by eq. (7)'s weights ([`Prediction::TaskAverage`]).
    pub const RESIDUAL: Self = GmlMpcConfig {
        update: Update::Integral { gain: 2.0 },
        selection: Selection {
            by_task: true,
            switch: Switch::NEVER,
            ..Self::DEFAULT.selection
        },
        prediction: Prediction::TaskAverage,
        ..Self::DEFAULT
    };
}

/// The gmL-MPC estimator over a bank of `M` task models with eq. (6) windows of N samples.
#[derive(Clone)]
pub struct GmlMpc<'a, M, const EX: usize, const DA: usize, const N: usize> {
    tasks: &'a [M],
    config: GmlMpcConfig<DA>,
    /// For each model, the bank index of the first model of its task (its group's id).
    group: [usize; MAX_TASKS],
    windows: [LoglikWindow<N>; MAX_TASKS],
    /// Ticks until the last −∞ sample leaves task j's window (0: none inside).
    neg_inf_left: [usize; MAX_TASKS],
    /// The convergence rule's state: the selected task (its group's id).
    selector: Selector,
    /// GMM_A* of the last update (a model of the selected task).
    model: Option<usize>,
    weights: [f64; MAX_TASKS],
    params: Params,
    rejected: u32,
}

impl<'a, M: TaskModel<EX, DA>, const EX: usize, const DA: usize, const N: usize>
    GmlMpc<'a, M, EX, DA, N>
{
    /// An estimator over `tasks` (e.g. `baked::mobile_iiwa14::TASKS`); [`Error::TaskCount`] for none or more
    /// than [`MAX_TASKS`], [`Error::InvalidConfig`] for an invalid configuration or a known b
    /// or κ outside the bounds.
    pub fn new(tasks: &'a [M], config: GmlMpcConfig<DA>) -> Result<Self, Error> {
        if tasks.is_empty() || tasks.len() > MAX_TASKS {
            return Err(Error::TaskCount);
        }
        config.map.validate()?;
        config.bounds.validate()?;
        config.update.validate()?;
        let s = config.selection;
        let b = config.bounds;
        let known_ok = tasks.iter().all(|t| {
            let k = t.known();
            (0.0..=b.damping_max).contains(&k.damping)
                && (0.0..=b.stiffness_max).contains(&k.stiffness)
        });
        s.validate()?;
        let valid = known_ok && config.static_offset.iter().all(|v| v.is_finite());
        if !valid {
            return Err(Error::InvalidConfig);
        }
        let group = core::array::from_fn(|j| match tasks.get(j) {
            Some(t) if s.by_task => tasks.iter().position(|o| o.task() == t.task()).unwrap_or(j),
            _ => j,
        });
        Ok(GmlMpc {
            tasks,
            config,
            group,
            windows: core::array::from_fn(|_| LoglikWindow::new()),
            neg_inf_left: [0; MAX_TASKS],
            selector: Selector::new(),
            model: None,
            weights: [0.0; MAX_TASKS],
            params: Params::ZERO,
            rejected: 0,
        })
    }

    /// The eq. (6) score of every task (−∞ past the bank's end, for a −∞ sample in the window,
    /// and before the first sample).
    pub fn scores(&self) -> [f64; MAX_TASKS] {
        core::array::from_fn(|j| {
            if j >= self.tasks.len() || self.neg_inf_left[j] > 0 {
                f64::NEG_INFINITY
            } else {
                self.windows[j].mean().unwrap_or(f64::NEG_INFINITY)
            }
        })
    }

    /// Pushes this tick's log-likelihoods (computed before any state changes).
    fn push_logliks(&mut self, logliks: &[f64; MAX_TASKS]) {
        for (j, &ll) in logliks.iter().enumerate().take(self.tasks.len()) {
            // `push` refuses exactly the non-finite values, which mark the window as −∞.
            if self.windows[j].push(ll).is_ok() {
                self.neg_inf_left[j] = self.neg_inf_left[j].saturating_sub(1);
            } else {
                self.neg_inf_left[j] = N;
            }
        }
    }

    /// The eq. (6) score of every task, at its group's id (the bank index of its first model):
    /// the best score of its models (−∞ elsewhere), what the convergence rule reads.
    pub fn task_scores(&self) -> [f64; MAX_TASKS] {
        self.group_scores(&self.scores())
    }

    /// The best of `scores` per task, at its group's id (−∞ elsewhere).
    fn group_scores(&self, scores: &[f64; MAX_TASKS]) -> [f64; MAX_TASKS] {
        let mut by_task = [f64::NEG_INFINITY; MAX_TASKS];
        for (j, &s) in scores.iter().enumerate().take(self.tasks.len()) {
            let g = self.group[j];
            by_task[g] = by_task[g].max(s);
        }
        by_task
    }

    /// The most likely model of task `g` (the first of its models on a tie, or when all
    /// score −∞).
    fn best_model(&self, g: usize, scores: &[f64; MAX_TASKS]) -> usize {
        let mut best = g;
        for (j, &s) in scores.iter().enumerate().take(self.tasks.len()) {
            if self.group[j] == g && s > scores[best] {
                best = j;
            }
        }
        best
    }

    /// The convergence rule on this tick's model scores, over tasks; a switch that restarts
    /// drops the estimate built under the replaced task.
    fn select(&mut self, scores: &[f64; MAX_TASKS]) {
        let rule = self.config.selection;
        let by_task = self.group_scores(scores);
        let windows = &self.windows;
        let transition = self
            .selector
            .step(&rule, &by_task, |g| windows[g].is_full());
        if matches!(transition, Transition::Switch { .. }) && rule.switch.restart {
            self.params = Params::ZERO;
        }
    }

    /// Eq. (8)'s `E[a | e_x]` for selected task `g` whose most likely model is `j`, as
    /// [`Prediction`] says; `None` when no GMR of it predicts.
    fn prediction(&self, g: usize, j: usize, e_x: &[f64; EX]) -> Option<[f64; DA]> {
        match self.config.prediction {
            Prediction::MostLikelyModel => self.tasks.get(j)?.gmm_a().predict_mean(e_x).ok(),
            Prediction::TaskAverage => self.task_average(g, e_x),
        }
    }

    /// `Σ w_i E_i[a | e_x] / Σ w_i` over task `g`'s models of nonzero weight whose GMR
    /// predicts ([`Prediction::TaskAverage`]).
    fn task_average(&self, g: usize, e_x: &[f64; EX]) -> Option<[f64; DA]> {
        let (mut sum, mut total) = ([0.0; DA], 0.0);
        let models = self.tasks.iter().zip(self.weights).zip(self.group);
        for ((task, w), _) in models.filter(|&((_, w), grp)| grp == g && w > 0.0) {
            if let Ok(mean) = task.gmm_a().predict_mean(e_x) {
                sum.iter_mut().zip(mean).for_each(|(s, m)| *s += w * m);
                total += w;
            }
        }
        (total > 0.0).then(|| sum.map(|s| s / total))
    }

    fn status(&self) -> Status {
        Status {
            task: self.selector.selected(),
            model: self.selector.selected().and(self.model),
            weights: self.weights,
            rejected: self.rejected,
            fallback: None,
            evidence: self.evidence(),
        }
    }
}

/// The eq. (7) weights: softmax of the finite scores, 0 for −∞ (all 0 when every score is).
fn softmax(scores: &[f64; MAX_TASKS]) -> [f64; MAX_TASKS] {
    let max = scores.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    if max == f64::NEG_INFINITY {
        return [0.0; MAX_TASKS];
    }
    let e = scores.map(|s| libm::exp(s - max));
    let sum: f64 = e.iter().sum();
    e.map(|v| v / sum)
}

impl<M: TaskModel<EX, DA>, const EX: usize, const DA: usize, const N: usize> Estimator<EX>
    for GmlMpc<'_, M, EX, DA, N>
{
    fn update(&mut self, observation: &Observation<EX>, dt: f64) -> Result<Estimate, Error> {
        check_inputs(observation, dt)?;
        let e_x = &observation.e_x;
        let mut logliks = [f64::NEG_INFINITY; MAX_TASKS];
        for (ll, task) in logliks.iter_mut().zip(self.tasks) {
            *ll = match task.gmm_b().log_density(e_x) {
                Ok(v) => v,
                Err(GmmError::Overflow) => f64::NEG_INFINITY,
                Err(e) => return Err(Error::Gmm(e)),
            };
        }
        self.push_logliks(&logliks);
        let scores = self.scores();
        self.weights = softmax(&scores);
        if scores.iter().all(|s| *s == f64::NEG_INFINITY) {
            // Nothing explains the errors: standard MPC.
            self.selector.clear();
            self.model = None;
            self.params = Params::ZERO;
            return Ok(self.estimate());
        }
        self.select(&scores);
        let Some(g) = self.selector.selected() else {
            return Ok(self.estimate());
        };
        let j = self.best_model(g, &scores);
        self.model = Some(j);
        let (mut b, mut k) = (0.0, 0.0);
        for (w, task) in self.weights.iter().zip(self.tasks) {
            let known = task.known();
            b += w * known.damping;
            k += w * known.stiffness;
        }
        let cfg = &self.config;
        let step = self.prediction(g, j, e_x).and_then(|mean| {
            cfg.update
                .step(&self.params, &mean, &cfg.map, &cfg.bounds, dt)
        });
        let mut next = match step {
            Some(next) => next,
            None => {
                self.rejected = self.rejected.saturating_add(1);
                self.params
            }
        };
        // A convex combination of known values inside the bounds; clipped against rounding.
        next.damping = b.clamp(0.0, cfg.bounds.damping_max);
        next.stiffness = k.clamp(0.0, cfg.bounds.stiffness_max);
        self.params = next;
        Ok(self.estimate())
    }

    fn estimate(&self) -> Estimate {
        match self.selector.selected() {
            Some(_) => estimate_of(&self.params, &self.config.static_offset, self.status()),
            None => Estimate {
                status: self.status(),
                ..Standard::ESTIMATE
            },
        }
    }

    fn evidence(&self) -> Option<f64> {
        let full = self.windows[..self.tasks.len()]
            .iter()
            .any(LoglikWindow::is_full);
        full.then(|| self.scores().into_iter().fold(f64::NEG_INFINITY, f64::max))
    }

    fn reset(&mut self) {
        self.windows.iter_mut().for_each(LoglikWindow::clear);
        self.neg_inf_left = [0; MAX_TASKS];
        self.selector.clear();
        self.model = None;
        self.weights = [0.0; MAX_TASKS];
        self.params = Params::ZERO;
        self.rejected = 0;
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::adapt::EeMotion;
    use crate::adapt::test_mixtures::{Bank, KNOWN, config, gaussian, regression, regression_at};
    use crate::gmm::baked;
    use crate::gmm::{Gmm, Gmr};

    fn at(e_x: [f64; 2]) -> Observation<2> {
        Observation {
            e_x,
            ee: EeMotion::ZERO,
        }
    }

    /// ln N(x; μ, 0.25 I) in 2-D.
    fn ln_gauss(x: [f64; 2], mu: [f64; 2]) -> f64 {
        let d2 = (x[0] - mu[0]).powi(2) + (x[1] - mu[1]).powi(2);
        -(2.0 * core::f64::consts::PI).ln() - 2.0 * 0.5_f64.ln() - d2 / (2.0 * 0.25)
    }

    /// A recorded run: errors near task 1's mean with a deterministic wobble.
    fn near(mu: [f64; 2], k: usize) -> [f64; 2] {
        let t = k as f64;
        [
            mu[0] + 0.1 * libm::sin(0.7 * t),
            mu[1] + 0.1 * libm::cos(1.3 * t),
        ]
    }

    #[test]
    fn selects_the_right_task_after_the_window_and_the_streak() {
        let bank = Bank::new();
        let tasks = bank.tasks();
        let mut est = GmlMpc::<_, 2, 7, 5>::new(&tasks, config()).unwrap();
        let mut selected_at = None;
        for k in 0..20 {
            let e = est.update(&at(near([-1.0, 0.0], k)), 0.01).unwrap();
            if e.status.task.is_some() && selected_at.is_none() {
                selected_at = Some(k);
            }
            if e.status.task.is_none() {
                // Standard MPC until then.
                assert_eq!(e.environment, crate::contact::SmdEnvironment::NONE);
            }
        }
        // Window full at tick 4 (0-based), then 3 consecutive leading ticks: ticks 4, 5, 6.
        assert_eq!(selected_at, Some(6));
        let e = Estimator::<2>::estimate(&est);
        assert_eq!(e.status.task, Some(1));
        // Task 0 scores ≈ −8 nats lower: its weight is ~e^−8 of task 1's.
        assert!(e.status.weights[1] > 0.999 && e.status.weights[0] < 1e-3);
        assert!(e.status.weights[2..].iter().all(|w| *w == 0.0));
    }

    #[test]
    fn does_not_flip_on_a_brief_excursion_but_follows_a_sustained_change() {
        let bank = Bank::new();
        let tasks = bank.tasks();
        let mut est = GmlMpc::<_, 2, 7, 4>::new(&tasks, config()).unwrap();
        for k in 0..20 {
            est.update(&at(near([1.0, 0.0], k)), 0.01).unwrap();
        }
        assert_eq!(Estimator::<2>::estimate(&est).status.task, Some(0));
        // Three ticks at task 1's mean move the window's mean but do not last 3 leading ticks
        // (the window of 4 holds task 0's samples too).
        for k in 0..3 {
            est.update(&at(near([-1.0, 0.0], k)), 0.01).unwrap();
        }
        for k in 0..3 {
            let e = est.update(&at(near([1.0, 0.0], k)), 0.01).unwrap();
            assert_eq!(e.status.task, Some(0));
        }
        // A sustained change switches.
        assert_eq!(task_after(&mut est, [-1.0, 0.0], 20), Some(1));
    }

    #[test]
    fn a_switch_carries_the_estimate_over_unless_it_restarts() {
        let bank = Bank::new();
        let tasks = bank.tasks();
        let mut cfg = config();
        let mut carried = GmlMpc::<_, 2, 7, 4>::new(&tasks, cfg).unwrap();
        cfg.selection.switch.restart = true;
        let mut restarted = GmlMpc::<_, 2, 7, 4>::new(&tasks, cfg).unwrap();
        for k in 0..40 {
            let x = at(near([1.0, 0.0], k));
            carried.update(&x, 0.01).unwrap();
            restarted.update(&x, 0.01).unwrap();
        }
        let before = Estimator::<2>::estimate(&carried).params.mass;
        assert_eq!(before, Estimator::<2>::estimate(&restarted).params.mass);
        assert!(before > 1.0, "carry adapted: {before}");
        // Errors of task 1 until the switch; on its tick both step eq. (8)'s filter
        // (α = dt/τ = 0.2) toward the same prediction, from the estimate or from zero.
        let mut held = before;
        for k in 0..40 {
            let x = at(near([-1.0, 0.0], k));
            let (c, r) = (
                carried.update(&x, 0.01).unwrap(),
                restarted.update(&x, 0.01).unwrap(),
            );
            assert_eq!(c.status.task, r.status.task);
            if c.status.task == Some(1) {
                let gap = c.params.mass - r.params.mass;
                assert!((gap - 0.8 * held).abs() < 1e-9 * held, "{gap} vs {held}");
                assert!(held > 1.0, "carried over: {held}");
                return;
            }
            assert_eq!(c.params, r.params);
            held = c.params.mass;
        }
        panic!("no switch to task 1");
    }

    /// The selected task after `ticks` updates with errors near `centre`.
    fn task_after(est: &mut impl Estimator<2>, centre: [f64; 2], ticks: usize) -> Option<usize> {
        let mut task = None;
        for k in 0..ticks {
            task = est.update(&at(near(centre, k)), 0.01).unwrap().status.task;
        }
        task
    }

    #[test]
    fn a_held_task_survives_a_sustained_change_until_every_model_scores_minus_infinity() {
        let bank = Bank::new();
        let tasks = bank.tasks();
        let mut cfg = config();
        cfg.selection.switch = Switch::NEVER;
        let mut est = GmlMpc::<_, 2, 7, 4>::new(&tasks, cfg).unwrap();
        assert_eq!(task_after(&mut est, [1.0, 0.0], 20), Some(0));
        // Task 1's errors for as long as it took to switch without the hold: still task 0.
        assert_eq!(task_after(&mut est, [-1.0, 0.0], 20), Some(0));
        // Nothing explains the errors: dropped, then task 1 is selected anew.
        let e = est.update(&at([1.0e200, -1.0e200]), 0.01).unwrap();
        assert_eq!(e.status.task, None);
        assert_eq!(task_after(&mut est, [-1.0, 0.0], 20), Some(1));
    }

    #[test]
    fn damping_and_stiffness_follow_eq_7() {
        let bank = Bank::new();
        let tasks = bank.tasks();
        let mut cfg = config();
        cfg.selection = Selection {
            consecutive: 1,
            margin: 0.0,
            by_task: true,
            switch: Switch {
                margin: 0.0,
                consecutive: 1,
                restart: false,
                held_below: f64::INFINITY,
            },
        };
        let mut est = GmlMpc::<_, 2, 7, 3>::new(&tasks, cfg).unwrap();
        // Three samples slightly on task 1's side of the middle.
        let xs = [[-0.2, 0.1], [-0.1, -0.1], [-0.3, 0.0]];
        let mut e = None;
        for x in xs {
            e = Some(est.update(&at(x), 0.01).unwrap());
        }
        let e = e.unwrap();
        assert_eq!(e.status.task, Some(1));
        // Hand computation: S_j = mean ln N(x_k; μ_j, 0.25 I), w = softmax(S).
        let s: [f64; 2] = [[1.0, 0.0], [-1.0, 0.0]]
            .map(|mu| xs.iter().map(|x| ln_gauss(*x, mu)).sum::<f64>() / 3.0);
        let scores = est.scores();
        assert!((scores[0] - s[0]).abs() < 1e-12 && (scores[1] - s[1]).abs() < 1e-12);
        // S_1 − S_0 = (2/0.25)·mean(−x_0) ·… = 2·(2·0.2)/0.25·… : the closed form of the two
        // Gaussians: S_1 − S_0 = mean(|x−μ_0|² − |x−μ_1|²)/(2σ²) = mean(−4 x_0)/0.5 = 1.6.
        assert!((s[1] - s[0] - 1.6).abs() < 1e-12);
        let w1 = 1.0 / (1.0 + (-1.6_f64).exp());
        let w = [1.0 - w1, w1];
        assert!((e.status.weights[0] - w[0]).abs() < 1e-12);
        assert!((e.status.weights[1] - w[1]).abs() < 1e-12);
        let b = w[0] * KNOWN[0].damping + w[1] * KNOWN[1].damping;
        let k = w[0] * KNOWN[0].stiffness + w[1] * KNOWN[1].stiffness;
        assert!((e.params.damping - b).abs() < 1e-12 && (e.params.stiffness - k).abs() < 1e-12);
        assert!((b - 2.0 * 0.832_018).abs() < 1e-5, "{b}");
        let translational = |x: f64| nalgebra::Vector6::new(x, x, x, 0.0, 0.0, 0.0);
        assert_eq!(e.environment.damping, translational(e.params.damping));
        assert_eq!(e.environment.stiffness, translational(e.params.stiffness));
    }

    #[test]
    fn mass_and_static_force_integrate_toward_the_gmr_mean() {
        let bank = Bank::new();
        let tasks = bank.tasks();
        let mut est = GmlMpc::<_, 2, 7, 2>::new(&tasks, config()).unwrap();
        let x = [1.2, 0.0];
        let dt = 0.01;
        // Ticks 0..=1 fill the window, ticks 1, 2, 3 lead: selected at tick 3.
        let mut masses = [0.0; 4];
        for m in &mut masses {
            *m = est.update(&at(x), dt).unwrap().params.mass;
        }
        // E[m | e_x] = 3 + 2·0.2 = 3.4; first step from 0 with α = dt/τ = 0.2.
        assert_eq!(masses[..3], [0.0; 3]);
        assert!((masses[3] - 0.2 * 3.4).abs() < 1e-12, "{masses:?}");
        let second = est.update(&at(x), dt).unwrap().params.mass;
        assert!((second - (0.68 + 0.2 * (3.4 - 0.68))).abs() < 1e-12);
        for _ in 0..300 {
            est.update(&at(x), dt).unwrap();
        }
        let e = Estimator::<2>::estimate(&est);
        assert!((e.params.mass - 3.4).abs() < 1e-9);
        assert!((e.params.static_force[2] - 9.81 * 3.4).abs() < 1e-8);
        assert!((e.environment.inertia[0] - 3.4).abs() < 1e-9);
        assert!((e.environment.static_force.z - 9.81 * 3.4).abs() < 1e-8);
    }

    #[test]
    fn the_literal_integral_law_adds_dt_times_the_gmr_mean_each_tick() {
        let bank = Bank::new();
        let tasks = bank.tasks();
        let mut cfg = config();
        cfg.update = Update::PAPER;
        let mut est = GmlMpc::<_, 2, 7, 2>::new(&tasks, cfg).unwrap();
        let (x, dt) = ([1.2, 0.0], 0.01);
        // Selected at tick 3 as above; E[m | e_x] = 3.4 kg, f_sz = 9.81·3.4 N, every tick.
        let masses: [f64; 8] =
            core::array::from_fn(|_| est.update(&at(x), dt).unwrap().params.mass);
        assert_eq!(masses[..3], [0.0; 3]);
        for (n, m) in masses[3..].iter().enumerate() {
            assert!((m - (n + 1) as f64 * dt * 3.4).abs() < 1e-12, "{masses:?}");
        }
        let p = Estimator::<2>::estimate(&est).params;
        assert!((p.static_force[2] - 5.0 * dt * 9.81 * 3.4).abs() < 1e-10);
    }

    /// Three models of two tasks: carry around (1, 0); two door variations 0.1 apart around
    /// (−1, ±0.05) with their own b, κ and GMM_A (10 kg and 20 kg).
    fn two_doors() -> ([Gmr<2, 7, 1>; 3], [Gmm<2, 1>; 3]) {
        let bank = Bank::new();
        let [carry_a, door_a] = bank.a;
        let door2_a = regression_at(
            [-1.0, -0.05],
            [20.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0],
            [0.0; 7],
        );
        let b = [
            gaussian([1.0, 0.0], 0.5),
            gaussian([-1.0, 0.05], 0.5),
            gaussian([-1.0, -0.05], 0.5),
        ];
        ([carry_a, door_a, door2_a], b)
    }

    /// The models of [`two_doors`] as a bank: carry, and the door task's two variations.
    fn two_door_tasks<'a>(a: &'a [Gmr<2, 7, 1>; 3], b: &'a [Gmm<2, 1>; 3]) -> [Task<'a, 2, 7>; 3] {
        let known = [
            KNOWN[0],
            KNOWN[1],
            KnownEnvironment {
                damping: 6.0,
                stiffness: 3.0,
            },
        ];
        let names = ["carry", "door", "door"];
        core::array::from_fn(|j| Task {
            gmm_a: &a[j],
            gmm_b: &b[j],
            known: known[j],
            task: names[j],
        })
    }

    #[test]
    fn selects_a_task_among_near_identical_variations_and_its_most_likely_model() {
        let (a, b) = two_doors();
        let tasks = two_door_tasks(&a, &b);
        let mut est = GmlMpc::<_, 2, 7, 5>::new(&tasks, config()).unwrap();
        // At (−1, −0.05) the second door leads the first by only 0.4·0.05 = 0.02 nats, far
        // below the 1-nat margin; the door task leads carry by 8 nats.
        let x = [-1.0, -0.05];
        let mut selected_at = None;
        for k in 0..200 {
            let e = est.update(&at(x), 0.01).unwrap();
            if e.status.task.is_some() && selected_at.is_none() {
                selected_at = Some(k);
            }
        }
        assert_eq!(selected_at, Some(6));
        let e = Estimator::<2>::estimate(&est);
        // The task is named by its first model; GMM_A* is the door model that scores best.
        assert_eq!((e.status.task, e.status.model), (Some(1), Some(2)));
        let s = est.scores();
        assert!((s[2] - s[1] - 0.02).abs() < 1e-12, "{s:?}");
        // Eq. (7) weighs the models, not the tasks.
        let w2 = 1.0 / (1.0 + (-0.02_f64).exp());
        assert!(
            (e.status.weights[2] - w2).abs() < 1e-3,
            "{:?}",
            e.status.weights
        );
        let b_hat = e.status.weights[1] * 2.0 + e.status.weights[2] * 6.0;
        assert!((e.params.damping - b_hat).abs() < 1e-12);
        // Eq. (8) from the second door's GMM_A (20 kg), the filter having settled.
        assert!((e.params.mass - 20.0).abs() < 1e-9, "{}", e.params.mass);
        // The other variation becoming the more likely changes the model, not the task.
        for _ in 0..10 {
            let e = est.update(&at([-1.0, 0.05]), 0.01).unwrap();
            assert_eq!(e.status.task, Some(1));
        }
        assert_eq!(Estimator::<2>::estimate(&est).status.model, Some(1));
    }

    #[test]
    fn the_task_average_weighs_the_selected_tasks_gmrs_by_eq_7_without_the_other_tasks() {
        let (a, b) = two_doors();
        let tasks = two_door_tasks(&a, &b);
        let mut cfg = config();
        cfg.prediction = Prediction::TaskAverage;
        let mut est = GmlMpc::<_, 2, 7, 5>::new(&tasks, cfg).unwrap();
        let x = [-1.0, -0.02];
        for _ in 0..300 {
            est.update(&at(x), 0.01).unwrap();
        }
        let e = Estimator::<2>::estimate(&est);
        assert_eq!(e.status.task, Some(1));
        let w = e.status.weights;
        // Carry has a weight of its own, but eq. (8) reads only the door task's GMM_A.
        assert!(w[0] > 0.0 && w[1] > 0.0 && w[2] > 0.0, "{w:?}");
        let mass = |j: usize| a[j].predict_mean(&x).unwrap()[0];
        let average = (w[1] * mass(1) + w[2] * mass(2)) / (w[1] + w[2]);
        // Between the two variations' 10 kg and 20 kg, and not the most likely model's alone.
        assert!(
            (e.params.mass - average).abs() < 1e-9,
            "{} {average}",
            e.params.mass
        );
        assert!((mass(1) - e.params.mass).abs() > 1.0 && (mass(2) - e.params.mass).abs() > 1.0);
    }

    #[test]
    fn every_model_at_minus_infinity_falls_back_to_standard() {
        let bank = Bank::new();
        let tasks = bank.tasks();
        let mut est = GmlMpc::<_, 2, 7, 3>::new(&tasks, config()).unwrap();
        for k in 0..10 {
            est.update(&at(near([1.0, 0.0], k)), 0.01).unwrap();
        }
        assert_eq!(Estimator::<2>::estimate(&est).status.task, Some(0));
        // So far out that every Mahalanobis distance overflows: every score −∞.
        let e = est.update(&at([1.0e200, -1.0e200]), 0.01).unwrap();
        assert_eq!(e.status.task, None);
        assert_eq!(e.status.weights, [0.0; MAX_TASKS]);
        assert_eq!(e.params, Params::ZERO);
        assert_eq!(e.environment, crate::contact::SmdEnvironment::NONE);
        assert!(est.scores().iter().all(|s| *s == f64::NEG_INFINITY));
        // The −∞ sample keeps the scores at −∞ until it has left the window (3 samples).
        for k in 0..2 {
            let e = est.update(&at(near([1.0, 0.0], k)), 0.01).unwrap();
            assert_eq!(e.status.task, None);
            assert_eq!(e.status.weights[0], 0.0);
        }
        let e = est.update(&at(near([1.0, 0.0], 2)), 0.01).unwrap();
        assert!(e.status.weights[0] > 0.99);
    }

    /// A mixture that scores −∞ everywhere, as an explicit underflow.
    struct Nowhere;

    impl Mixture<2> for Nowhere {
        fn components(&self) -> usize {
            1
        }
        fn log_density(&self, _: &[f64; 2]) -> Result<f64, GmmError> {
            Ok(f64::NEG_INFINITY)
        }
    }

    #[test]
    fn an_explicit_minus_infinity_is_excluded_from_eq_7_and_all_of_them_fall_back() {
        let bank = Bank::new();
        let mut tasks = bank.tasks();
        tasks[1].gmm_b = &Nowhere;
        let mut est = GmlMpc::<_, 2, 7, 2>::new(&tasks, config()).unwrap();
        // Near task 1's data, but task 1 scores −∞: only task 0 counts, with weight 1.
        let mut e = None;
        for k in 0..6 {
            e = Some(est.update(&at(near([-1.0, 0.0], k)), 0.01).unwrap());
        }
        let e = e.unwrap();
        assert_eq!(e.status.task, Some(0));
        assert_eq!(e.status.weights[..2], [1.0, 0.0]);
        assert_eq!((e.params.damping, e.params.stiffness), (0.0, 0.0));
        tasks[0].gmm_b = &Nowhere;
        let mut est = GmlMpc::<_, 2, 7, 2>::new(&tasks, config()).unwrap();
        for k in 0..6 {
            let e = est.update(&at(near([1.0, 0.0], k)), 0.01).unwrap();
            assert_eq!(e.status.task, None);
            assert_eq!(e.environment, crate::contact::SmdEnvironment::NONE);
        }
    }

    #[test]
    fn absurd_predictions_are_rejected_counted_and_never_used() {
        let b = [gaussian([0.0, 0.0], 1.0)];
        // GMM_A predicting 500 kg.
        let a = [regression::<7>([500.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0])];
        let tasks = [Task {
            gmm_a: &a[0],
            gmm_b: &b[0],
            known: KNOWN[1],
            task: "door",
        }];
        let mut est = GmlMpc::<_, 2, 7, 2>::new(&tasks, config()).unwrap();
        let mut e = None;
        for _ in 0..6 {
            e = Some(est.update(&at([0.1, 0.0]), 0.01).unwrap());
        }
        let e = e.unwrap();
        // Selected at tick 3 (window of 2, three leading ticks), rejected on ticks 3, 4, 5.
        assert_eq!(e.status.task, Some(0));
        assert_eq!(e.status.rejected, 3);
        assert_eq!(e.params.mass, 0.0);
        // Eq. (7) still applies: the only task's b and κ.
        assert_eq!((e.params.damping, e.params.stiffness), (2.0, 9.0));
        Estimator::<2>::reset(&mut est);
        assert_eq!(Estimator::<2>::estimate(&est).status, Status::NONE);
    }

    #[test]
    fn the_baked_bank_plugs_in() {
        // Whatever A_DIM the build baked: a map that reads nothing is valid for any.
        let c = config();
        let cfg = GmlMpcConfig {
            map: ParamMap::<{ baked::A_DIM }>::NONE,
            bounds: c.bounds,
            update: c.update,
            selection: c.selection,
            prediction: c.prediction,
            static_offset: c.static_offset,
        };
        let est = GmlMpc::<_, { baked::EX_DIM }, { baked::A_DIM }, 50>::new(
            baked::mobile_iiwa14::TASKS,
            cfg,
        );
        if baked::mobile_iiwa14::TASKS.is_empty() {
            assert_eq!(est.err(), Some(Error::TaskCount));
        } else {
            assert!(est.is_ok());
        }
    }

    #[test]
    fn nan_is_an_error_and_changes_nothing() {
        let bank = Bank::new();
        let tasks = bank.tasks();
        let mut est = GmlMpc::<_, 2, 7, 3>::new(&tasks, config()).unwrap();
        est.update(&at([1.0, 0.0]), 0.01).unwrap();
        let before = est.scores();
        assert_eq!(
            est.update(&at([f64::NAN, 0.0]), 0.01).err(),
            Some(Error::NonFinite)
        );
        assert_eq!(est.scores(), before);
    }

    #[test]
    fn bad_configurations_are_refused() {
        let bank = Bank::new();
        let tasks = bank.tasks();
        let none: [Task<'_, 2, 7>; 0] = [];
        assert_eq!(
            GmlMpc::<_, 2, 7, 3>::new(&none, config()).err(),
            Some(Error::TaskCount)
        );
        let mut cfg = config();
        cfg.selection.consecutive = 0;
        assert!(GmlMpc::<_, 2, 7, 3>::new(&tasks, cfg).is_err());
        let mut cfg = config();
        cfg.bounds.damping_max = 1.0; // task 1's b = 2 is outside
        assert!(GmlMpc::<_, 2, 7, 3>::new(&tasks, cfg).is_err());
    }
}
