//! The markdown RMSE table: one row per experiment, task and environment, one column per
//! controller; each cell the RMSE over the whole run and, in parentheses, over its last third,
//! the best last-third value of a row in bold.
//!
//! ```
//! use gmlmpc_sim::closed_loop::{ControllerKind, PlantProfile};
//! use gmlmpc_sim::experiment::{Experiment, tables::EXP1};
//! use gmlmpc_sim::plant::Engine;
//! use gmlmpc_sim::report::{summary::RunSummary, table::rmse_table};
//!
//! let run = |controller, rmse: f64| RunSummary {
//!     experiment: Experiment::Exp1, engine: Engine::Builtin, task: EXP1[0].task, env_name: "carry".into(),
//!     env: EXP1[0].params, controller, plant: PlantProfile::Ideal, seed: 0, rmse,
//!     rmse_last_third: rmse / 4.0, selected_task: None, selected_model: None,
//!     selection_time_s: None, selection_changes: 0, solver_failures: 0, torque_limit_hits: 0,
//!     diverged: false, fallback_ticks: 0, fallback_reason: None,
//! };
//! let table = rmse_table(&[run(ControllerKind::Standard, 0.2), run(ControllerKind::Gml, 0.04)]);
//! assert_eq!(table.lines().nth(2).unwrap(),
//!            "| exp1 | carry | carry | m=12 b=0 κ=0 μ=0 | 0.2 (0.05) | **0.04 (0.01)** |");
//! ```

use super::paper_name;
use super::summary::RunSummary;
use crate::closed_loop::ControllerKind;

/// The table of `runs` (see the module docs), rows in the order the runs first name them,
/// columns in the paper's order of the controllers that occur; `–` where a run is missing.
pub fn rmse_table(runs: &[RunSummary]) -> String {
    let (controllers, rows) = layout(runs);
    let mut out = String::from("| experiment | task | environment | parameters |");
    for c in &controllers {
        out += &format!(" {} |", paper_name(*c));
    }
    out += "\n|---|---|---|---|";
    out += &"---|".repeat(controllers.len());
    out += "\n";
    for row in rows {
        let cells: Vec<Option<&RunSummary>> = controllers
            .iter()
            .map(|c| runs.iter().find(|r| same_row(r, row) && r.controller == *c))
            .collect();
        let best = cells
            .iter()
            .flatten()
            .map(|r| r.rmse_last_third)
            .filter(|v| v.is_finite())
            .fold(f64::INFINITY, f64::min);
        out += &format!(
            "| {} | {} | {} | {} |",
            row.experiment.name(),
            row.task,
            row.env_name,
            row.env
        );
        for cell in cells {
            out += &match cell {
                None => " – |".to_string(),
                Some(r) => {
                    let text = format!("{} ({})", number(r.rmse), number(r.rmse_last_third));
                    if r.rmse_last_third == best {
                        format!(" **{text}** |")
                    } else {
                        format!(" {text} |")
                    }
                }
            };
        }
        out += "\n";
    }
    out
}

/// Over the seeds of `runs`: one row per experiment, task and environment, one column per
/// controller, each cell the mean and (in brackets) the worst RMSE over the last third, then
/// the largest ratio of gmL-MPC's last third to standardMPC's of the same seed.
pub fn seeds_table(runs: &[RunSummary]) -> String {
    let (controllers, rows) = layout(runs);
    let mut out = String::from("| experiment | task | environment | seeds |");
    for c in &controllers {
        out += &format!(" {} mean (worst) |", paper_name(*c));
    }
    out += " worst gmL-MPC / standardMPC |\n|---|---|---|---|";
    out += &"---|".repeat(controllers.len() + 1);
    out += "\n";
    for row in rows {
        let of = |c: ControllerKind| {
            runs.iter()
                .filter(move |r| same_row(r, row) && r.controller == c)
        };
        let seeds = of(ControllerKind::Standard)
            .count()
            .max(of(ControllerKind::Gml).count());
        out += &format!(
            "| {} | {} | {} | {seeds} |",
            row.experiment.name(),
            row.task,
            row.env_name
        );
        for &c in &controllers {
            let values: Vec<f64> = of(c).map(|r| r.rmse_last_third).collect();
            let mean = values.iter().sum::<f64>() / values.len() as f64;
            let worst = values.iter().copied().fold(f64::NAN, f64::max);
            out += &format!(" {} ({}) |", number(mean), number(worst));
        }
        let ratio = of(ControllerKind::Gml)
            .filter_map(|g| {
                of(ControllerKind::Standard)
                    .find(|s| s.seed == g.seed)
                    .map(|s| g.rmse_last_third / s.rmse_last_third)
            })
            .fold(f64::NAN, f64::max);
        out += &format!(" {} |\n", number(ratio));
    }
    out
}

/// The controllers that occur in `runs`, in the paper's order, and the first run of each row
/// (experiment, task, environment), in the order the runs first name them.
fn layout(runs: &[RunSummary]) -> (Vec<ControllerKind>, Vec<&RunSummary>) {
    let controllers = ControllerKind::ALL
        .into_iter()
        .filter(|c| runs.iter().any(|r| r.controller == *c))
        .collect();
    let mut rows: Vec<&RunSummary> = Vec::new();
    for run in runs {
        if !rows.iter().any(|r| same_row(r, run)) {
            rows.push(run);
        }
    }
    (controllers, rows)
}

fn same_row(a: &RunSummary, b: &RunSummary) -> bool {
    a.experiment == b.experiment && a.task == b.task && a.env_name == b.env_name && a.env == b.env
}

/// Three significant digits, in scientific notation below 10⁻³.
fn number(x: f64) -> String {
    if !x.is_finite() || x == 0.0 {
        format!("{x}")
    } else if x.abs() < 1e-3 {
        format!("{x:.2e}")
    } else {
        let digits = (2 - x.abs().log10().floor() as i32).max(0) as usize;
        let text = format!("{x:.digits$}");
        if text.contains('.') {
            text.trim_end_matches('0').trim_end_matches('.').to_string()
        } else {
            text
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::experiment::Experiment;
    use crate::experiment::tables::{EXP1, TABLE_II_PUSH};
    use crate::report::summary::tests::run;

    #[test]
    fn one_row_per_environment_one_column_per_controller() {
        let mut runs = Vec::new();
        for env in &EXP1 {
            for (n, c) in ControllerKind::ALL[..4].iter().copied().enumerate() {
                runs.push(run(Experiment::Exp1, env, c, 0.4 - 0.1 * n as f64));
            }
        }
        runs.push(run(
            Experiment::Exp2,
            &TABLE_II_PUSH[0],
            ControllerKind::Gml,
            f64::NAN,
        ));
        runs.push(run(
            Experiment::Exp2,
            &TABLE_II_PUSH[0],
            ControllerKind::Standard,
            1234.6,
        ));
        let table = rmse_table(&runs);
        let lines: Vec<&str> = table.lines().collect();
        assert_eq!(lines.len(), 2 + 3 + 1, "{table}");
        assert_eq!(
            lines[0],
            "| experiment | task | environment | parameters | standardMPC | acMPC | lgmmMPC | gmL-MPC |"
        );
        assert_eq!(lines[1], "|---|---|---|---|---|---|---|---|");
        assert_eq!(
            lines[3],
            "| exp1 | push | push | m=12 b=0 κ=0 μ=0.5 | 0.4 (0.2) | 0.3 (0.15) | 0.2 (0.1) | **0.1 (0.05)** |"
        );
        assert_eq!(
            lines[5],
            "| exp2 | push | E1 | m=17 b=0 κ=0 μ=0.25 | **1235 (617)** | – | – | NaN (NaN) |"
        );
    }

    #[test]
    fn numbers_have_three_significant_digits() {
        assert_eq!(number(0.012345), "0.0123");
        assert_eq!(number(1.5), "1.5");
        assert_eq!(number(0.0), "0");
        assert_eq!(number(0.000123), "1.23e-4");
        assert_eq!(number(f64::INFINITY), "inf");
    }

    /// Two seeds: the mean and worst of each controller, and the worst ratio of gmL-MPC to
    /// standardMPC taken seed by seed.
    #[test]
    fn the_seeds_table_gives_means_worsts_and_the_worst_ratio() {
        let mut runs = Vec::new();
        for (seed, std, gml) in [(0, 0.4, 0.1), (1, 0.2, 0.1)] {
            for (c, rmse) in [(ControllerKind::Standard, std), (ControllerKind::Gml, gml)] {
                runs.push(RunSummary {
                    seed,
                    ..run(Experiment::Exp1, &EXP1[0], c, rmse)
                });
            }
        }
        // `run` sets the last third to half the RMSE: standard 0.2 and 0.1, gmL-MPC 0.05 twice.
        let table = seeds_table(&runs);
        let row = table.lines().nth(2).unwrap();
        assert_eq!(
            row,
            "| exp1 | carry | carry | 2 | 0.15 (0.2) | 0.05 (0.05) | 0.5 |"
        );
    }
}
