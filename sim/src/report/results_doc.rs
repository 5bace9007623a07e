//! The experiments' page `docs/results.md` and the results table of `README.md`, rendered
//! from the `summary.json` that `gmlmpc-sim experiment` writes, so that the numbers the docs
//! show are the numbers a run produced.
//!
//! The summary is read as JSON values, not as [`RunSummary`](super::summary::RunSummary): fields
//! this renderer does not know are ignored, and a run is identified by its experiment, task,
//! environment name and, when present, its `engine`, `plant` and `seed` (shown as columns when
//! they differ between runs). Cells show the RMSE over the
//! last third of the run and, in brackets, over the whole run; the lowest last third of a row
//! is bold; a diverged run shows `diverged`.
//!
//! ```
//! use gmlmpc_sim::report::results_doc::readme_table;
//!
//! let json = r#"[
//!   {"experiment": "exp1", "task": "carry", "env_name": "carry", "controller": "standard",
//!    "rmse": 0.2, "rmse_last_third": 0.05, "diverged": false, "new_field": 1},
//!   {"experiment": "exp1", "task": "carry", "env_name": "carry", "controller": "gml",
//!    "rmse": 0.04, "rmse_last_third": 0.01, "diverged": false}
//! ]"#;
//! let table = readme_table(json)?;
//! assert_eq!(table.lines().nth(2).unwrap(), "| exp1 | carry | carry | 0.05 | **0.01** |");
//! # Ok::<(), gmlmpc_sim::report::ReportError>(())
//! ```

use serde_json::{Map, Value};

use super::ReportError;

/// The controllers in the paper's order, with the paper's names; others follow as named.
const CONTROLLERS: [(&str, &str); 5] = [
    ("standard", "standardMPC"),
    ("acmpc", "acMPC"),
    ("lgmm", "lgmmMPC"),
    ("gml", "gmL-MPC"),
    ("oracle", "oracle"),
];

/// The fields that tell one row's runs apart from another's (those present).
const ROW_KEYS: [&str; 6] = ["experiment", "task", "env_name", "engine", "plant", "seed"];

/// How many of [`ROW_KEYS`] are always columns; the others are when their values differ.
const ALWAYS_SHOWN: usize = 3;

/// The marker lines between which [`replace_region`] puts the README's table.
pub const BEGIN: &str = "<!-- results:begin (written by gmlmpc-results; do not edit) -->";
/// See [`BEGIN`].
pub const END: &str = "<!-- results:end -->";

/// One run of the summary.
struct Run<'a>(&'a Map<String, Value>);

impl Run<'_> {
    fn str(&self, key: &str) -> Option<String> {
        match self.0.get(key)? {
            Value::String(s) => Some(s.clone()),
            Value::Null => None,
            v => Some(v.to_string()),
        }
    }

    fn num(&self, key: &str) -> Option<f64> {
        self.0.get(key).and_then(Value::as_f64)
    }

    fn row(&self) -> Vec<Option<String>> {
        ROW_KEYS.iter().map(|k| self.str(k)).collect()
    }

    fn controller(&self) -> String {
        self.str("controller").unwrap_or_default()
    }

    fn diverged(&self) -> bool {
        self.0.get("diverged").and_then(Value::as_bool) == Some(true)
    }

    /// The last third's RMSE, `None` for a diverged run or a missing number.
    fn last_third(&self) -> Option<f64> {
        self.num("rmse_last_third").filter(|_| !self.diverged())
    }
}

/// The parsed summary: its runs, the rows they form, the controllers that occur.
struct Summary<'a> {
    runs: Vec<Run<'a>>,
    rows: Vec<Vec<Option<String>>>,
    controllers: Vec<String>,
}

impl<'a> Summary<'a> {
    fn new(value: &'a Value) -> Result<Self, ReportError> {
        let shape = |m: &str| ReportError::Shape(format!("summary.json: {m}"));
        let list = value
            .as_array()
            .ok_or_else(|| shape("not a list of runs"))?;
        let runs = list
            .iter()
            .map(|v| {
                v.as_object()
                    .map(Run)
                    .ok_or_else(|| shape("a run is not an object"))
            })
            .collect::<Result<Vec<_>, _>>()?;
        let mut rows = Vec::new();
        let mut controllers: Vec<String> = CONTROLLERS.iter().map(|c| c.0.to_owned()).collect();
        for run in &runs {
            push_new(&mut rows, run.row());
            push_new(&mut controllers, run.controller());
        }
        controllers.retain(|c| runs.iter().any(|r| &r.controller() == c));
        Ok(Summary {
            runs,
            rows,
            controllers,
        })
    }

    fn find(&self, row: &[Option<String>], controller: &str) -> Option<&Run<'a>> {
        self.runs
            .iter()
            .find(|r| r.row() == row && r.controller() == controller)
    }

    /// The table's header: the row keys present, then one column per controller.
    fn header(&self, extra: &[&str]) -> String {
        let keys = self.keys();
        let names: Vec<&str> = keys.iter().map(|&k| ROW_KEYS[k]).collect();
        let mut cols: Vec<String> = names
            .iter()
            .map(|k| k.replace("env_name", "environment"))
            .collect();
        cols.extend(extra.iter().map(|s| s.to_string()));
        cols.extend(self.controllers.iter().map(|c| paper_name(c).to_owned()));
        format!("| {} |\n|{}\n", cols.join(" | "), "---|".repeat(cols.len()))
    }

    /// The indices of the row keys shown: the first [`ALWAYS_SHOWN`], and those whose values
    /// differ between rows.
    fn keys(&self) -> Vec<usize> {
        (0..ROW_KEYS.len())
            .filter(|&k| k < ALWAYS_SHOWN || self.rows.iter().any(|r| r[k] != self.rows[0][k]))
            .collect()
    }

    /// One table: each row's keys, `extra` cells, then `cell` per controller, the lowest last
    /// third in bold.
    fn table(
        &self,
        extra: &[&str],
        extra_cells: impl Fn(&[Option<String>]) -> Vec<String>,
        cell: impl Fn(&Run) -> String,
    ) -> String {
        let mut out = self.header(extra);
        for row in &self.rows {
            let runs: Vec<Option<&Run>> =
                self.controllers.iter().map(|c| self.find(row, c)).collect();
            let best = runs
                .iter()
                .flatten()
                .filter_map(|r| r.last_third())
                .fold(f64::INFINITY, f64::min);
            let mut cells: Vec<String> = self
                .keys()
                .into_iter()
                .map(|k| row[k].clone().unwrap_or_default())
                .collect();
            cells.extend(extra_cells(row));
            cells.extend(runs.iter().map(|r| match r {
                None => "–".to_owned(),
                Some(r) if r.last_third() == Some(best) => format!("**{}**", cell(r)),
                Some(r) => cell(r),
            }));
            out += &format!("| {} |\n", cells.join(" | "));
        }
        out
    }
}

fn push_new<T: PartialEq>(list: &mut Vec<T>, item: T) {
    if !list.contains(&item) {
        list.push(item);
    }
}

/// The paper's name of a controller as `summary.json` spells it (itself if unknown).
fn paper_name(controller: &str) -> &str {
    CONTROLLERS
        .iter()
        .find(|c| c.0 == controller)
        .map_or(controller, |c| c.1)
}

/// `x` with three significant digits, in scientific notation below 1e-3 or from 1e3.
pub fn sig3(x: f64) -> String {
    if !x.is_finite() {
        return "–".to_owned();
    }
    let a = x.abs();
    if a != 0.0 && !(1e-3..1e3).contains(&a) {
        return format!("{x:.2e}");
    }
    let digits = if a == 0.0 {
        0
    } else {
        (2 - a.log10().floor() as i32).max(0) as usize
    };
    let s = format!("{x:.digits$}");
    if s.contains('.') {
        s.trim_end_matches('0').trim_end_matches('.').to_owned()
    } else {
        s
    }
}

fn last_third_cell(r: &Run) -> String {
    r.last_third().map_or_else(|| "diverged".to_owned(), sig3)
}

fn full_cell(r: &Run) -> String {
    match r.last_third() {
        None => "diverged".to_owned(),
        Some(l) => format!("{} ({})", sig3(l), sig3(r.num("rmse").unwrap_or(f64::NAN))),
    }
}

fn parse(json: &str) -> Result<Value, ReportError> {
    serde_json::from_str(json).map_err(|e| ReportError::Shape(format!("summary.json: {e}")))
}

/// The README's table: the last third's RMSE per run.
pub fn readme_table(json: &str) -> Result<String, ReportError> {
    let value = parse(json)?;
    let summary = Summary::new(&value)?;
    Ok(summary.table(&[], |_| Vec::new(), last_third_cell))
}

/// The environment's parameters of a row's first run (`m`, `b`, `kappa`, `mu`, then others).
fn parameters(summary: &Summary, row: &[Option<String>]) -> String {
    let Some(env) = summary
        .runs
        .iter()
        .find(|r| r.row() == row)
        .and_then(|r| r.0.get("env"))
        .and_then(Value::as_object)
    else {
        return String::new();
    };
    let mut keys: Vec<&String> = env.keys().collect();
    let rank = |k: &str| ["m", "b", "kappa", "mu"].iter().position(|&o| o == k);
    keys.sort_by_key(|k| rank(k).unwrap_or(usize::MAX));
    keys.iter()
        .map(|k| {
            let v = env[k.as_str()]
                .as_f64()
                .map_or_else(|| env[k.as_str()].to_string(), sig3);
            format!("{}={v}", k.replace("kappa", "κ").replace("mu", "μ"))
        })
        .collect::<Vec<_>>()
        .join(" ")
}

/// gmL-MPC's selection in a row: the task selected at the end and when.
fn selection(summary: &Summary, row: &[Option<String>]) -> String {
    let Some(r) = summary.find(row, "gml") else {
        return "–".to_owned();
    };
    match (r.str("selected_task"), r.num("selection_time_s")) {
        (Some(task), Some(t)) => format!("{task} at {} s", sig3(t)),
        (Some(task), None) => task,
        _ => "none".to_owned(),
    }
}

/// The counts of every run that had a solver failure, a torque-limit tick or diverged.
fn incidents(summary: &Summary) -> String {
    let mut out = String::new();
    for r in &summary.runs {
        let failures = r.num("solver_failures").unwrap_or(0.0);
        let limits = r.num("torque_limit_hits").unwrap_or(0.0);
        if failures > 0.0 || limits > 0.0 || r.diverged() {
            let name: Vec<String> = r.row().into_iter().flatten().collect();
            out += &format!(
                "- {} with {}: {failures} solver failures, {limits} torque-limit ticks{}\n",
                name.join(" "),
                paper_name(&r.controller()),
                if r.diverged() { ", diverged" } else { "" }
            );
        }
    }
    if out.is_empty() {
        out = "No run diverged, had a solver failure or met a torque limit.\n".to_owned();
    }
    out
}

/// `docs/results.md`: the full table, gmL-MPC's selections, the incidents and the plots.
pub fn results_page(json: &str, plots: &[String]) -> Result<String, ReportError> {
    let value = parse(json)?;
    let summary = Summary::new(&value)?;
    let table = summary.table(
        &["parameters", "gmL-MPC selects"],
        |row| vec![parameters(&summary, row), selection(&summary, row)],
        full_cell,
    );
    let mut out = String::from(
        "# Results of the paper's experiments\n\n\
         Written by `gmlmpc-results` from the `summary.json` of `gmlmpc-sim experiment all` \
         (the ideal plant), of `gmlmpc-sim experiment exp1 --plant realistic --seeds 2` and \
         of `gmlmpc-sim experiment all --engine mujoco` (MuJoCo's plant, the built-in plant's \
         bank transferred: `mujoco.md`) (`docs/sim-cli.md` has the commands; the runs are \
         copied to `experiments/summary.json`, with the plots below, which are the ideal \
         plant's); do not edit.\n\n\
         ## RMSE\n\n\
         Each cell: the RMSE over the last third of the run and, in brackets, over the whole \
         run (carry: arm joint positions, rad; push: base joint velocities, m/s; door: door \
         angle, rad); bold, the lowest last third of the row. gmL-MPC selects: the task it \
         had selected at the end of the run and when that selection began (s).\n\n",
    );
    out += &table;
    out += "\n## Incidents\n\n";
    out += &incidents(&summary);
    if !plots.is_empty() {
        out += "\n## Plots\n\n";
        for p in plots {
            out += &format!("![{p}](experiments/{p})\n\n");
        }
    }
    Ok(out.trim_end().to_owned() + "\n")
}

/// The plots of an experiment folder that the page shows: experiment 1's error and weights
/// per task, experiment 2's RMSE and mean weights per task (not its per-environment plots).
pub fn shown_plots(names: impl IntoIterator<Item = String>) -> Vec<String> {
    let mut out: Vec<String> = names
        .into_iter()
        .filter(|n| n.ends_with(".png"))
        .filter(|n| n.starts_with("exp1_") || (n.starts_with("exp2_") && n.split('_').count() == 3))
        .collect();
    out.sort();
    out
}

/// `readme` with the text between [`BEGIN`] and [`END`] replaced by `table`.
pub fn replace_region(readme: &str, table: &str) -> Result<String, ReportError> {
    let missing = || ReportError::Shape(format!("README.md: no `{BEGIN}` … `{END}` region"));
    let (head, rest) = readme.split_once(BEGIN).ok_or_else(missing)?;
    let (_, tail) = rest.split_once(END).ok_or_else(missing)?;
    Ok(format!("{head}{BEGIN}\n{table}{END}{tail}"))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn run(env: &str, controller: &str, last: f64, diverged: bool) -> String {
        format!(
            r#"{{"experiment": "exp2", "task": "door", "env_name": "{env}", "controller": "{controller}",
               "env": {{"mu": 1.0, "m": 42.0, "kappa": 2.0, "b": 3.0, "extra": 7.0}},
               "rmse": {}, "rmse_last_third": {last}, "selected_task": "door",
               "selection_time_s": 0.5, "solver_failures": 0, "torque_limit_hits": 0,
               "diverged": {diverged}, "profile_of_tomorrow": [1, 2]}}"#,
            last * 2.0
        )
    }

    fn summary(runs: &[String]) -> String {
        format!("[{}]", runs.join(","))
    }

    #[test]
    fn three_significant_digits() {
        let cases = [
            (0.05679802385878089, "0.0568"),
            (9.916320957496021e-5, "9.92e-5"),
            (0.2, "0.2"),
            (12.0, "12"),
            (0.0, "0"),
            (1234.5, "1.23e3"),
            (f64::NAN, "–"),
        ];
        for (x, want) in cases {
            assert_eq!(sig3(x), want, "{x}");
        }
    }

    #[test]
    fn rows_columns_bold_and_divergence() {
        let json = summary(&[
            run("E1", "gml", 0.01, false),
            run("E1", "standard", 0.1, false),
            run("E2", "standard", 0.1, false),
            run("E2", "gml", 0.3, true),
        ]);
        let table = readme_table(&json).unwrap();
        let lines: Vec<&str> = table.lines().collect();
        assert_eq!(
            lines[0],
            "| experiment | task | environment | standardMPC | gmL-MPC |"
        );
        assert_eq!(lines[2], "| exp2 | door | E1 | 0.1 | **0.01** |");
        assert_eq!(lines[3], "| exp2 | door | E2 | **0.1** | diverged |");
        let page = results_page(&json, &["exp2_door_rmse.png".into()]).unwrap();
        assert!(page.contains("| exp2 | door | E1 | m=42 b=3 κ=2 μ=1 extra=7 | door at 0.5 s | 0.1 (0.2) | **0.01 (0.02)** |"), "{page}");
        assert!(
            page.contains(
                "- exp2 door E2 with gmL-MPC: 0 solver failures, 0 torque-limit ticks, diverged"
            ),
            "{page}"
        );
        assert!(page.contains("![exp2_door_rmse.png](experiments/exp2_door_rmse.png)"));
    }

    #[test]
    fn a_key_every_run_shares_is_no_column() {
        let a = run("E1", "gml", 0.01, false).replace(
            "\"env_name\"",
            "\"plant\": \"ideal\", \"seed\": 0, \"env_name\"",
        );
        let b = run("E2", "gml", 0.02, false).replace(
            "\"env_name\"",
            "\"plant\": \"ideal\", \"seed\": 0, \"env_name\"",
        );
        let table = readme_table(&summary(&[a, b])).unwrap();
        assert_eq!(
            table.lines().next().unwrap(),
            "| experiment | task | environment | gmL-MPC |"
        );
    }

    #[test]
    fn seeds_make_rows_of_their_own_and_a_missing_run_is_a_dash() {
        let a = run("E1", "gml", 0.01, false).replace("\"env_name\"", "\"seed\": 1, \"env_name\"");
        let b = run("E1", "gml", 0.02, false).replace("\"env_name\"", "\"seed\": 2, \"env_name\"");
        let c =
            run("E1", "acmpc", 0.03, false).replace("\"env_name\"", "\"seed\": 2, \"env_name\"");
        let table = readme_table(&summary(&[a, b, c])).unwrap();
        let lines: Vec<&str> = table.lines().collect();
        assert_eq!(
            lines[0],
            "| experiment | task | environment | seed | acMPC | gmL-MPC |"
        );
        assert_eq!(lines[2], "| exp2 | door | E1 | 1 | – | **0.01** |");
        assert_eq!(lines[3], "| exp2 | door | E1 | 2 | 0.03 | **0.02** |");
    }

    #[test]
    fn not_a_summary_is_an_error() {
        assert!(readme_table("{}").is_err());
        assert!(readme_table("[1]").is_err());
        assert!(readme_table("[").is_err());
    }

    #[test]
    fn the_shown_plots_and_the_readme_region() {
        let names = [
            "exp1_door_door_error.png",
            "exp2_door_E1_error.png",
            "exp2_door_rmse.png",
            "rmse.md",
        ];
        assert_eq!(
            shown_plots(names.map(String::from)),
            ["exp1_door_door_error.png", "exp2_door_rmse.png"]
        );
        let readme = format!("a\n{BEGIN}\nold\n{END}\nb\n");
        assert_eq!(
            replace_region(&readme, "new\n").unwrap(),
            format!("a\n{BEGIN}\nnew\n{END}\nb\n")
        );
        assert!(replace_region("no region", "x").is_err());
    }
}
