//! Calibrating eq. (6)'s convergence rule on held-out episodes.
//!
//! A collection ([`collect`](super::collect)) run with another seed than the bank's training
//! holds episodes the bank has not seen: every task of a bank under its variations, each run
//! once with standard MPC (α = 0) and, in a residual collection, with the controller holding
//! fractions α > 0 of the truth. Each episode is replayed through gmL-MPC's eq. (6) windows
//! ([`GmlMpc::task_scores`]), giving per tick the leading task and its log-likelihood ratio
//! over the runner-up (`adapt::selection::leader`).
//!
//! - **Commit margin.** Before a task is committed the controller is standard MPC, so the
//!   α = 0 episodes are what the rule sees then. The *sustained wrong lead* of an episode is
//!   the largest lead that a task other than the episode's own keeps on `consecutive`
//!   ticks in a row: a commit margin above it never commits to a wrong task on that episode.
//!   The margin is the largest sustained wrong lead over the held-out episodes times
//!   `1 + safety`.
//! - **Switch margin.** Once the right task is committed the estimate moves toward the
//!   truth: the α > 0 episodes. The switch margin is the largest lead a wrong task sustains
//!   for the switch's ticks on those, times `1 + safety`, so that the right task, once
//!   selected, is never replaced on held-out data.
//!
//! The report replays every episode under the calibrated rule (core's
//! [`Selector`]) and tells how often, and how soon, it commits to the right task.

use std::collections::{BTreeMap, HashMap};
use std::path::Path;

use gmlmpc_core::adapt::selection::{Selector, Transition, leader};
use gmlmpc_core::adapt::{
    EeMotion, Estimator, GmlMpc, GmlMpcConfig, MAX_TASKS, Observation, Selection, Switch,
    TaskModel, task_of,
};
use gmlmpc_core::controller::{E_X_LEN, E_X_NAMES};
use gmlmpc_core::gmm::baked::{A_DIM, EX_DIM};

use super::ExperimentError;
use crate::closed_loop::GML_WINDOW;

/// One tick of an episode as the rule reads it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Tick {
    /// The task scores, at their group ids (−∞ elsewhere).
    pub scores: [f64; MAX_TASKS],
    /// Whether each group's window is full.
    pub ready: bool,
}

/// One held-out episode replayed through the bank's windows.
#[derive(Clone, Debug)]
pub struct Episode {
    /// The task model whose variation it ran (its name in the manifest).
    pub model: String,
    /// The episode's own task, as a group id of the bank (`None`: not in the bank).
    pub truth: Option<usize>,
    /// The held fraction α of the truth (0: standard MPC).
    pub alpha: f64,
    /// The controller period (s).
    pub dt: f64,
    /// Every tick, in order.
    pub ticks: Vec<Tick>,
}

/// The largest lead a task other than `truth` keeps for `consecutive` ticks in a row as the
/// leader, with full windows (−∞ when none leads that long).
pub fn sustained_wrong_lead(ticks: &[Tick], truth: Option<usize>, consecutive: usize) -> f64 {
    let leads: Vec<Option<(usize, f64)>> = ticks
        .iter()
        .map(|t| leader(&t.scores).filter(|&(g, _)| t.ready && Some(g) != truth))
        .collect();
    let mut best = f64::NEG_INFINITY;
    for run in leads.windows(consecutive.max(1)) {
        let Some(Some((g, _))) = run.first() else {
            continue;
        };
        let same = run.iter().all(|l| matches!(l, Some((h, _)) if h == g));
        if same {
            let least = run
                .iter()
                .flatten()
                .map(|l| l.1)
                .fold(f64::INFINITY, f64::min);
            best = best.max(least);
        }
    }
    best
}

/// What the rule did on an episode.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Replay {
    /// The first task committed and when (s from the episode's start).
    pub commit: Option<(usize, f64)>,
    /// How many times the selection switched.
    pub switches: u32,
    /// The task selected at the end.
    pub last: Option<usize>,
}

/// Replays `episode` under `rule`, from no selection or, with `preselect`, from its own task
/// selected (an episode adapted toward its truth).
pub fn replay(episode: &Episode, rule: &Selection, preselect: bool) -> Replay {
    let mut selector = match (preselect, episode.truth) {
        (true, Some(g)) => Selector::holding(g),
        _ => Selector::new(),
    };
    let mut out = Replay {
        commit: None,
        switches: 0,
        last: selector.selected(),
    };
    for (k, tick) in episode.ticks.iter().enumerate() {
        match selector.step(rule, &tick.scores, |_| tick.ready) {
            Transition::Commit(g) => out.commit = Some((g, k as f64 * episode.dt)),
            Transition::Switch { .. } => out.switches += 1,
            Transition::Stay => {}
        }
    }
    out.last = selector.selected();
    out
}

/// The calibrated margins and how they were reached.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Calibration {
    /// Largest sustained wrong lead over the α = 0 episodes (nats).
    pub commit_wrong_lead: f64,
    /// Largest sustained wrong lead over the α > 0 episodes (nats).
    pub switch_wrong_lead: f64,
    /// The rule: the base rule's streaks, the commit and switch margins those leads times
    /// `1 + safety` (the base's margins play no part, so calibrating a calibrated rule gives
    /// it again).
    pub rule: Selection,
    /// The least evidence (best eq. (6) score, full windows) over every episode (nats).
    pub least_evidence: f64,
    /// The out-of-distribution threshold: the least evidence, `safety` times its magnitude
    /// lower ([`MonitorConfig::min_evidence`](gmlmpc_core::adapt::MonitorConfig::min_evidence)).
    pub min_evidence: f64,
}

/// The least evidence of `ticks` with full windows (+∞ for none).
pub fn least_evidence(ticks: &[Tick]) -> f64 {
    ticks
        .iter()
        .filter(|t| t.ready)
        .map(|t| t.scores.iter().copied().fold(f64::NEG_INFINITY, f64::max))
        .fold(f64::INFINITY, f64::min)
}

/// Calibrates `base`'s margins (its streaks and switch restart kept) with `safety` on `episodes` of α at most
/// `max_alpha` (the estimates an adaptation passes on its way to the truth: an episode
/// holding far more than the truth may be no run of its task at all, e.g. a cube pushed with
/// twice its mass's feed-forward).
pub fn calibrate(
    episodes: &[Episode],
    base: Selection,
    safety: f64,
    max_alpha: f64,
) -> Calibration {
    let episodes: Vec<&Episode> = episodes.iter().filter(|e| e.alpha <= max_alpha).collect();
    let worst = |adapted: bool, consecutive: u32| {
        episodes
            .iter()
            .filter(|e| (e.alpha > 0.0) == adapted)
            .map(|e| sustained_wrong_lead(&e.ticks, e.truth, consecutive as usize))
            .fold(f64::NEG_INFINITY, f64::max)
    };
    let commit_wrong_lead = worst(false, base.consecutive);
    let switch_wrong_lead = worst(true, base.switch.consecutive);
    let scaled = |lead: f64| lead.max(0.0) * (1.0 + safety);
    let least = episodes
        .iter()
        .map(|e| least_evidence(&e.ticks))
        .fold(f64::INFINITY, f64::min);
    Calibration {
        least_evidence: least,
        min_evidence: least - safety * least.abs(),
        commit_wrong_lead,
        switch_wrong_lead,
        rule: Selection {
            margin: scaled(commit_wrong_lead),
            switch: Switch {
                margin: scaled(switch_wrong_lead),
                ..base.switch
            },
            ..base
        },
    }
}

/// The rows of a collection's task file: per episode (model, variation, α) in file order,
/// the times and the e_x rows.
type Rows = Vec<((usize, usize, u64), Vec<f64>, Vec<[f64; E_X_LEN]>)>;

/// Reads `path`, a task file of [`collect`](super::collect), grouping its rows by episode.
fn read_rows(path: &Path) -> Result<Rows, ExperimentError> {
    let bad = |what: String| ExperimentError::Models(format!("{}: {what}", path.display()));
    let mut reader = csv::Reader::from_path(path).map_err(|e| bad(e.to_string()))?;
    let header = reader.headers().map_err(|e| bad(e.to_string()))?.clone();
    let col = |name: &str| {
        header
            .iter()
            .position(|h| h == name)
            .ok_or_else(|| bad(format!("no column `{name}`")))
    };
    let (model, variation, alpha, t) = (col("model")?, col("variation")?, col("alpha")?, col("t")?);
    let e_x: Vec<usize> = E_X_NAMES.iter().map(|n| col(n)).collect::<Result<_, _>>()?;
    let mut rows: Rows = Vec::new();
    let mut seen = HashMap::new();
    for (line, record) in reader.records().enumerate() {
        let record = record.map_err(|e| bad(e.to_string()))?;
        let num = |c: usize| -> Result<f64, ExperimentError> {
            let field = record.get(c).unwrap_or("");
            field.parse::<f64>().map_err(|_| {
                bad(format!(
                    "row {}, column {}: `{field}` is not a number",
                    line + 2,
                    c + 1
                ))
            })
        };
        let key = (
            num(model)? as usize,
            num(variation)? as usize,
            num(alpha)?.to_bits(),
        );
        let x: [f64; E_X_LEN] = {
            let mut x = [0.0; E_X_LEN];
            for (v, &c) in x.iter_mut().zip(&e_x) {
                *v = num(c)?;
            }
            x
        };
        let time = num(t)?;
        if rows.last().is_none_or(|r| r.0 != key) {
            if seen.insert(key, rows.len()).is_some() {
                return Err(bad(format!(
                    "row {}: episode {key:?} is not contiguous",
                    line + 2
                )));
            }
            rows.push((key, Vec::new(), Vec::new()));
        }
        let last = rows
            .last_mut()
            .ok_or(ExperimentError::Internal("no episode"))?;
        last.1.push(time);
        last.2.push(x);
    }
    Ok(rows)
}

/// The manifest of a collection: model index → name.
fn read_manifest(dir: &Path) -> Result<BTreeMap<usize, String>, ExperimentError> {
    let path = dir.join("models.csv");
    let bad = |what: String| ExperimentError::Models(format!("{}: {what}", path.display()));
    let mut reader = csv::Reader::from_path(&path).map_err(|e| bad(e.to_string()))?;
    let mut out = BTreeMap::new();
    for record in reader.records() {
        let record = record.map_err(|e| bad(e.to_string()))?;
        let (Some(name), Some(index)) = (record.get(0), record.get(2)) else {
            return Err(bad("a row without name and model".into()));
        };
        let index = index.parse().map_err(|_| bad(format!("model `{index}`")))?;
        out.insert(index, name.to_string());
    }
    Ok(out)
}

/// Replays every episode of the collection in `dir` whose model is one of `names` through the
/// eq. (6) windows of `tasks` (those models, in that order).
pub fn episodes<M: TaskModel<EX_DIM, A_DIM>>(
    dir: &Path,
    tasks: &[M],
    names: &[String],
) -> Result<Vec<Episode>, ExperimentError> {
    if EX_DIM != E_X_LEN {
        return Err(ExperimentError::Models(
            "the baked bank is not over the full e_x layout the collection writes".into(),
        ));
    }
    let manifest = read_manifest(dir)?;
    let never = Selection {
        consecutive: u32::MAX,
        margin: 0.0,
        by_task: true,
        switch: Switch::NEVER,
    };
    let config = GmlMpcConfig {
        selection: never,
        ..GmlMpcConfig::RESIDUAL
    };
    let group = |name: &str| {
        tasks
            .iter()
            .position(|m| task_of(m.task()) == task_of(name))
    };
    let mut out = Vec::new();
    for file in ["carry.csv", "push.csv", "door.csv"] {
        let path = dir.join(file);
        if !path.exists() {
            continue;
        }
        for ((model, _, alpha), times, rows) in read_rows(&path)? {
            let name = manifest.get(&model).cloned().unwrap_or_default();
            if !names.contains(&name) {
                continue;
            }
            let mut gml = GmlMpc::<_, EX_DIM, A_DIM, GML_WINDOW>::new(tasks, config)
                .map_err(|e| ExperimentError::Models(format!("the bank: {e}")))?;
            let dt = match times.as_slice() {
                [a, b, ..] if b > a => b - a,
                _ => continue,
            };
            let mut ticks = Vec::with_capacity(rows.len());
            for (k, x) in rows.iter().enumerate() {
                let mut e_x = [0.0; EX_DIM];
                e_x.copy_from_slice(&x[..EX_DIM]);
                let observation = Observation {
                    e_x,
                    ee: EeMotion::ZERO,
                };
                gml.update(&observation, dt)
                    .map_err(|e| ExperimentError::Models(format!("{file}: {name}: {e}")))?;
                ticks.push(Tick {
                    scores: gml.task_scores(),
                    ready: k + 1 >= GML_WINDOW,
                });
            }
            out.push(Episode {
                truth: group(&name),
                model: name,
                alpha: f64::from_bits(alpha),
                dt,
                ticks,
            });
        }
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn tick(s: [f64; 3]) -> Tick {
        let mut scores = [f64::NEG_INFINITY; MAX_TASKS];
        scores[..3].copy_from_slice(&s);
        Tick {
            scores,
            ready: true,
        }
    }

    fn episode(truth: usize, alpha: f64, ticks: Vec<Tick>) -> Episode {
        Episode {
            model: String::new(),
            truth: Some(truth),
            alpha,
            dt: 0.01,
            ticks,
        }
    }

    #[test]
    fn the_sustained_wrong_lead_is_the_least_lead_of_the_best_run() {
        // Task 1 leads by 3, 2, 4 (a run of 3 at least 2), then task 2 by 5 for 2 ticks only.
        let ticks = vec![
            tick([0.0, 3.0, -1.0]),
            tick([0.0, 2.0, -1.0]),
            tick([0.0, 4.0, -1.0]),
            tick([0.0, -1.0, 5.0]),
            tick([0.0, -1.0, 5.0]),
            tick([1.0, -1.0, 0.0]),
        ];
        assert_eq!(sustained_wrong_lead(&ticks, Some(0), 3), 2.0);
        assert_eq!(sustained_wrong_lead(&ticks, Some(0), 2), 5.0);
        assert_eq!(sustained_wrong_lead(&ticks, Some(0), 4), f64::NEG_INFINITY);
        // The truth leading is no wrong lead; windows not full count as none.
        assert_eq!(
            sustained_wrong_lead(&ticks[5..], Some(0), 1),
            f64::NEG_INFINITY
        );
        let unready: Vec<Tick> = ticks.iter().map(|t| Tick { ready: false, ..*t }).collect();
        assert_eq!(
            sustained_wrong_lead(&unready, Some(0), 1),
            f64::NEG_INFINITY
        );
    }

    #[test]
    fn the_calibrated_rule_never_commits_or_switches_wrongly_on_its_episodes() {
        // Standard MPC: task 1 leads by 2 for 3 ticks, then the truth by 6.
        let mut before = vec![tick([0.0, 2.0, -5.0]); 3];
        before.extend(vec![tick([6.0, 0.0, -5.0]); 5]);
        // Adapted: task 2 leads the truth by 3 for 4 ticks.
        let mut adapted = vec![tick([0.0, -5.0, 3.0]); 4];
        adapted.extend(vec![tick([4.0, 0.0, -5.0]); 4]);
        let episodes = [episode(0, 0.0, before), episode(0, 0.5, adapted)];
        let base = Selection {
            consecutive: 2,
            margin: 1.0,
            by_task: true,
            switch: Switch {
                margin: 1.0,
                consecutive: 3,
                restart: true,
                held_below: f64::INFINITY,
            },
        };
        let c = calibrate(&episodes, base, 0.5, 1.0);
        assert_eq!((c.commit_wrong_lead, c.switch_wrong_lead), (2.0, 3.0));
        assert_eq!((c.rule.margin, c.rule.switch.margin), (3.0, 4.5));
        // The least best score of any tick is the first episode's 2; half of it lower: 1.
        assert_eq!((c.least_evidence, c.min_evidence), (2.0, 1.0));
        let r = replay(&episodes[0], &c.rule, false);
        // Committed to the truth on its second leading tick (tick 4, 0.04 s).
        assert_eq!(r.commit, Some((0, 0.04)));
        let r = replay(&episodes[1], &c.rule, true);
        assert_eq!((r.switches, r.last), (0, Some(0)));
        // The base rule commits to task 1, and switches the adapted episode away and back.
        assert_eq!(
            replay(&episodes[0], &base, false).commit.map(|c| c.0),
            Some(1)
        );
        assert_eq!(replay(&episodes[1], &base, true).switches, 2);
    }
}
