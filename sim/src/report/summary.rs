//! `summary.json`: one object per run, the numbers the paper's figures and the checks of issue 6
//! read.
//!
//! ```
//! use gmlmpc_sim::closed_loop::{ControllerKind, PlantProfile};
//! use gmlmpc_sim::experiment::{Experiment, tables::EXP1};
//! use gmlmpc_sim::plant::Engine;
//! use gmlmpc_sim::report::summary::{RunSummary, to_json};
//!
//! let run = RunSummary {
//!     experiment: Experiment::Exp1,
//!     engine: Engine::Builtin,
//!     task: EXP1[2].task,
//!     env_name: EXP1[2].name.into(),
//!     env: EXP1[2].params,
//!     controller: ControllerKind::Gml,
//!     plant: PlantProfile::Ideal,
//!     seed: 0,
//!     rmse: 0.05,
//!     rmse_last_third: 0.004,
//!     selected_task: Some("door".into()),
//!     selected_model: Some("door_b2_k15".into()),
//!     selection_time_s: Some(0.9),
//!     selection_changes: 0,
//!     solver_failures: 0,
//!     torque_limit_hits: 3,
//!     diverged: false,
//!     fallback_ticks: 0,
//!     fallback_reason: None,
//! };
//! let json = to_json(&[run])?;
//! assert!(json.contains(r#""controller": "gml""#) && json.contains(r#""kappa": 12.0"#));
//! # Ok::<(), gmlmpc_sim::report::ReportError>(())
//! ```

use super::ReportError;
use crate::closed_loop::{ControllerKind, PlantProfile};
use crate::experiment::Experiment;
use crate::experiment::tables::EnvParams;
use crate::plant::Engine;
use crate::tasks::TaskKind;
use serde::Serialize;
use std::path::Path;

/// The summary of one closed-loop run. A non-finite number (a run that diverged) is written
/// as `null`.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct RunSummary {
    /// `exp1` or `exp2`.
    pub experiment: Experiment,
    /// The plant's physics engine: `builtin` or `mujoco`.
    pub engine: Engine,
    /// `carry`, `push` or `door`.
    pub task: TaskKind,
    /// The environment's name (`E1` … `E5` in experiment 2, the task in experiment 1).
    pub env_name: String,
    /// The environment's parameters (`m`, `mu`, `b`, `kappa`; the paper's units).
    pub env: EnvParams,
    /// `standard`, `acmpc`, `lgmm` or `gml` (or `oracle`).
    pub controller: ControllerKind,
    /// The plant profile (`ideal`, `realistic`, `harsh`).
    pub plant: PlantProfile,
    /// The seed of the profile's draws.
    pub seed: u64,
    /// RMSE of the task's metric over the whole run (the paper's metric: arm joint positions
    /// for carry, base joint velocities for push, the door angle for door).
    pub rmse: f64,
    /// The same RMSE over the last third of the run.
    pub rmse_last_third: f64,
    /// The task selected at the end of the run (gmL-MPC: `carry`, `push`, `door`, `doorf`),
    /// if any.
    pub selected_task: Option<String>,
    /// The model of that task whose GMM_A drove eq. (8) at the end (e.g. `door_b2_k15`).
    pub selected_model: Option<String>,
    /// When that selection was made (s from the first contact, the start), if any.
    pub selection_time_s: Option<f64>,
    /// How often the selection changed after the first task was selected.
    pub selection_changes: u32,
    /// Ticks whose solve failed (the safe command was sent).
    pub solver_failures: u64,
    /// Ticks whose command met a torque limit.
    pub torque_limit_hits: u64,
    /// Whether the plant diverged and the run stopped early.
    pub diverged: bool,
    /// Ticks on which gmL-MPC's monitor fell back.
    pub fallback_ticks: u64,
    /// The first fallback's reason (`ood`, `range`, `tracking`), if any.
    pub fallback_reason: Option<String>,
}

/// The runs as pretty-printed JSON: a list with one object per run.
pub fn to_json(runs: &[RunSummary]) -> Result<String, ReportError> {
    serde_json::to_string_pretty(runs).map_err(|e| ReportError::Shape(e.to_string()))
}

/// Writes [`to_json`] of the runs to the file `path`.
pub fn write(path: &Path, runs: &[RunSummary]) -> Result<(), ReportError> {
    std::fs::write(path, to_json(runs)? + "\n").map_err(|source| ReportError::Io {
        path: path.to_path_buf(),
        source,
    })
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;
    use crate::experiment::tables::{EXP1, TABLE_II_DOOR};

    /// A run of `controller` in one environment, with made-up numbers.
    pub(crate) fn run(
        experiment: Experiment,
        env: &crate::experiment::tables::TestEnvironment,
        controller: ControllerKind,
        rmse: f64,
    ) -> RunSummary {
        RunSummary {
            experiment,
            engine: Engine::Builtin,
            task: env.task,
            env_name: env.name.into(),
            env: env.params,
            controller,
            plant: PlantProfile::Ideal,
            seed: 0,
            rmse,
            rmse_last_third: rmse / 2.0,
            selected_task: (controller == ControllerKind::Gml).then(|| env.task.to_string()),
            selected_model: None,
            selection_time_s: (controller == ControllerKind::Gml).then_some(1.5),
            selection_changes: 0,
            solver_failures: 0,
            torque_limit_hits: 2,
            diverged: false,
            fallback_ticks: 0,
            fallback_reason: None,
        }
    }

    #[test]
    fn summary_json_has_the_keys_of_issue_6() {
        let runs = [
            run(Experiment::Exp1, &EXP1[0], ControllerKind::Standard, 0.3),
            run(
                Experiment::Exp2,
                &TABLE_II_DOOR[4],
                ControllerKind::Gml,
                f64::NAN,
            ),
        ];
        let dir = std::env::temp_dir().join(format!("gmlmpc-summary-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join("summary.json");
        write(&path, &runs).unwrap();
        let json: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(&path).unwrap()).unwrap();
        std::fs::remove_dir_all(&dir).unwrap();
        let list = json.as_array().unwrap();
        assert_eq!(list.len(), 2);
        for key in [
            "experiment",
            "task",
            "env",
            "controller",
            "rmse",
            "rmse_last_third",
            "selected_task",
            "selection_time_s",
            "solver_failures",
            "torque_limit_hits",
        ] {
            assert!(
                list.iter().all(|run| run.get(key).is_some()),
                "{key} missing"
            );
        }
        assert_eq!(list[0]["experiment"], "exp1");
        assert_eq!(list[0]["task"], "carry");
        assert_eq!(list[0]["controller"], "standard");
        assert_eq!(list[0]["selected_task"], serde_json::Value::Null);
        assert_eq!(list[1]["experiment"], "exp2");
        assert_eq!(list[1]["controller"], "gml");
        assert_eq!(list[1]["env"]["m"], 15.0);
        assert_eq!(list[1]["env"]["mu"], 1.0);
        assert_eq!(
            list[1]["rmse"],
            serde_json::Value::Null,
            "NaN is written as null"
        );
        assert_eq!(list[1]["selected_task"], "door");
    }
}
