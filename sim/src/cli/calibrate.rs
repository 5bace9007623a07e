//! `gmlmpc-sim calibrate --data DIR [--safety S]`: eq. (6)'s commit and switch margins of
//! experiment 1's bank from held-out episodes (`gmlmpc_sim::experiment::calibrate`), and the
//! rule's behaviour on them. Exit code 0 after the report, 1 when the collection cannot be read.

use std::path::PathBuf;
use std::process::ExitCode;

use clap::Args;
use gmlmpc_core::adapt::task_of;
use gmlmpc_core::adapt::{Selection, Switch};
use gmlmpc_sim::closed_loop::MixtureBank;
use gmlmpc_sim::experiment::calibrate::{
    Episode, calibrate, episodes, least_evidence, replay, sustained_wrong_lead,
};
use gmlmpc_sim::experiment::runs::baked_models;
use gmlmpc_sim::experiment::training::bank;
use gmlmpc_sim::experiment::{Experiment, ExperimentError};
use gmlmpc_sim::tasks::TaskKind;

/// Experiment 1's tasks, the report's rows.
const TASKS: [&str; 3] = ["carry", "push", "door"];

/// Calibrate gmL-MPC's selection margins on a held-out collection.
#[derive(Args, Debug)]
pub struct Calibrate {
    /// A folder written by `gmlmpc-sim collect --residual` with another seed than the bank's
    /// training; once per plant profile of the bank's recipe (their episodes kept apart).
    #[arg(long, required = true)]
    data: Vec<PathBuf>,
    /// The margins are the largest wrong leads times 1 + SAFETY.
    #[arg(long, default_value_t = 0.25)]
    safety: f64,
    /// Consecutive ticks a challenger must lead a selected task before it replaces it (the
    /// bank's `restart` kept).
    #[arg(long, default_value_t = 60)]
    switch_ticks: u32,
    /// The largest held fraction α of the truth whose episodes calibrate the switch and the
    /// evidence threshold.
    #[arg(long, default_value_t = 1.5)]
    max_alpha: f64,
}

impl Calibrate {
    /// Runs the command.
    pub fn run(self) -> ExitCode {
        if !(self.safety.is_finite() && self.safety >= 0.0) {
            eprintln!("error: --safety must be finite and ≥ 0");
            return ExitCode::from(2);
        }
        match self.report() {
            Ok(()) => ExitCode::SUCCESS,
            Err(e) => {
                eprintln!("error: {e}");
                ExitCode::FAILURE
            }
        }
    }

    fn report(&self) -> Result<(), ExperimentError> {
        let configured = MixtureBank::baked_full_layout()
            .ok_or_else(|| ExperimentError::Models("no bank over the full e_x layout".into()))?
            .gml
            .selection;
        let base = Selection {
            switch: Switch {
                margin: configured.margin,
                consecutive: self.switch_ticks.max(1),
                held_below: f64::INFINITY,
                ..configured.switch
            },
            ..configured
        };
        let names = bank(Experiment::Exp1, TaskKind::Carry);
        let models = baked_models(&names)?;
        let mut all = Vec::new();
        for dir in &self.data {
            all.extend(episodes(dir, &models, &names)?);
        }
        let episodes = all;
        let c = calibrate(&episodes, base, self.safety, self.max_alpha);
        by_alpha(&episodes, base.switch.consecutive);
        println!(
            "largest sustained wrong lead: {:.3} nats before adaptation ({} ticks), {:.3} adapted ({} ticks)",
            c.commit_wrong_lead, base.consecutive, c.switch_wrong_lead, base.switch.consecutive
        );
        println!(
            "calibrated: margin = {:.3}, switch margin = {:.3} (safety {})",
            c.rule.margin, c.rule.switch.margin, self.safety
        );
        println!(
            "least evidence {:.1} nats: min_evidence = {:.1}\n",
            c.least_evidence, c.min_evidence
        );
        println!(
            "| rule | task | episodes | right | wrong | none | median s | max s | adapted | switched away |"
        );
        println!("|---|---|---|---|---|---|---|---|---|---|");
        for (name, rule) in [("configured", configured), ("calibrated", c.rule)] {
            for task in TASKS {
                row(name, task, &rule, &episodes);
            }
        }
        let r = c.rule;
        println!(
            "\n[profile.gml.selection]\nconsecutive = {}\nmargin = {:.2}\nby_task = {}",
            r.consecutive, r.margin, r.by_task
        );
        println!(
            "\n[profile.gml.selection.switch]\nmargin = {:.2}\nconsecutive = {}\nrestart = {}",
            r.switch.margin, r.switch.consecutive, r.switch.restart
        );
        Ok(())
    }
}

/// One row of the report: `rule` on `task`'s episodes.
fn row(name: &str, task: &str, rule: &Selection, episodes: &[Episode]) {
    let mine: Vec<&Episode> = episodes
        .iter()
        .filter(|e| task_of(&e.model) == task)
        .collect();
    let fresh: Vec<_> = mine
        .iter()
        .filter(|e| e.alpha == 0.0)
        .map(|e| (e.truth, replay(e, rule, false)))
        .collect();
    let right: Vec<f64> = fresh
        .iter()
        .filter_map(|(t, r)| r.commit.filter(|c| Some(c.0) == *t).map(|c| c.1))
        .collect();
    let wrong = fresh
        .iter()
        .filter(|(t, r)| r.commit.is_some_and(|c| Some(c.0) != *t));
    let none = fresh.iter().filter(|(_, r)| r.commit.is_none()).count();
    let adapted: Vec<_> = mine.iter().filter(|e| e.alpha > 0.0).collect();
    let away = adapted
        .iter()
        .filter(|e| replay(e, rule, true).last != e.truth)
        .count();
    let mut times = right.clone();
    times.sort_by(f64::total_cmp);
    let median = times.get(times.len() / 2).copied().unwrap_or(f64::NAN);
    let max = times.last().copied().unwrap_or(f64::NAN);
    println!(
        "| {name} | {task} | {} | {} | {} | {none} | {median:.2} | {max:.2} | {} | {away} |",
        fresh.len(),
        right.len(),
        wrong.count(),
        adapted.len(),
    );
}

/// The largest sustained wrong lead (over `ticks` ticks) and the least evidence per α and
/// task.
fn by_alpha(episodes: &[Episode], ticks: u32) {
    let mut alphas: Vec<f64> = episodes.iter().map(|e| e.alpha).collect();
    alphas.sort_by(f64::total_cmp);
    alphas.dedup();
    println!("| α | task | episodes | wrong lead over {ticks} ticks | least evidence |");
    println!("|---|---|---|---|---|");
    for alpha in alphas {
        for task in TASKS {
            let mine: Vec<&Episode> = episodes
                .iter()
                .filter(|e| e.alpha == alpha && task_of(&e.model) == task)
                .collect();
            let lead = mine
                .iter()
                .map(|e| sustained_wrong_lead(&e.ticks, e.truth, ticks as usize))
                .fold(f64::NEG_INFINITY, f64::max);
            let least = mine
                .iter()
                .map(|e| least_evidence(&e.ticks))
                .fold(f64::INFINITY, f64::min);
            println!(
                "| {alpha} | {task} | {} | {lead:.2} | {least:.1} |",
                mine.len()
            );
        }
    }
    println!();
}
