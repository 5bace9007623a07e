//! `gmlmpc-sim experiment exp1|exp2|all --out DIR [--update integral:G|filter:TAU]
//! [--lgmm-update integral:G|filter:TAU] [--select task|model] [--hold-selection BOOL]
//! [--prediction model|task] [--engine builtin|mujoco] [--plant ideal|realistic|harsh]
//! [--seeds N] [--monitor BOOL]`: the paper's simulated experiments with all four controllers
//! (see `gmlmpc_sim::experiment::runs` and `::output`). Prints the markdown RMSE table. Exit
//! code 0 when every run was made and written and none diverged or faulted, 3 when a plant
//! diverged, 4 when a controller faulted on some tick (the files are written either way), 1
//! when a run could not be made or written, 2 on bad input (one line on stderr).

use std::path::PathBuf;
use std::process::ExitCode;
use std::time::Instant;

use clap::{Args, ValueEnum};
use gmlmpc_core::adapt::{Prediction, Update};
use gmlmpc_sim::closed_loop::PlantProfile;
use gmlmpc_sim::experiment::runs::{ExperimentSettings, Outcome, execute, runs};
use gmlmpc_sim::experiment::{Experiment, output};
use gmlmpc_sim::plant::Engine;
use gmlmpc_sim::tasks::TaskKind;

/// Which experiments to run.
#[derive(Clone, Copy, Debug, ValueEnum)]
enum Which {
    /// Experiment 1: carry, push, door (Fig. 3).
    Exp1,
    /// Experiment 2: Table II's push and door environments (Fig. 4).
    Exp2,
    /// Both.
    All,
}

/// Run the paper's experiments and write time series, plots, the RMSE table and summary.json.
#[derive(Args, Debug)]
pub struct ExperimentCmd {
    /// `exp1`, `exp2` or `all`.
    #[arg(value_enum)]
    which: Which,
    /// The folder to write into.
    #[arg(long, default_value = "target/experiments")]
    out: PathBuf,
    /// The eq. (8) law of gmL-MPC: `integral:GAIN` (the literal â̇ = g·E[a | e_x]) or
    /// `filter:TAU` (a first-order filter toward E[a | e_x]); default: the baked bank's
    /// (`profile.gml.update` of `models/gmm/mobile_iiwa14/bank.toml`: the iiwa14's GMM_A
    /// predict residuals).
    #[arg(long, value_parser = parse_update)]
    update: Option<Update>,
    /// The eq. (8) law of lgmmMPC, as `--update`; default: the configured one (`filter:0.3`).
    #[arg(long, value_parser = parse_update)]
    lgmm_update: Option<Update>,
    /// What gmL-MPC's eq. (6) selects: `task` (the models grouped by task) or `model`;
    /// default: the configured one (`task`, held, on the mobile iiwa14).
    #[arg(long, value_enum)]
    select: Option<Select>,
    /// Whether gmL-MPC holds a selected task (`true`: eq. (6) runs until convergence, then
    /// the task stays until every model scores −∞) or lets another task take over (`false`);
    /// default: the configured one.
    #[arg(long)]
    hold_selection: Option<bool>,
    /// Where gmL-MPC's eq. (8) reads E[a | e_x]: `model` (GMM_A of the selected task's most
    /// likely model, the paper's) or `task` (the task's GMM_A averaged with the eq. (7)
    /// weights); default: the configured one (`task` on the mobile iiwa14).
    #[arg(long, value_enum)]
    prediction: Option<PredictionArg>,
    /// The plant's imperfections: `ideal`, `realistic` or `harsh`.
    #[arg(long, default_value = "ideal")]
    plant: String,
    /// Runs every environment once per seed 0..N of the profile's draws; the table gives the
    /// mean and the worst over seeds.
    #[arg(long, default_value_t = 1)]
    seeds: u64,
    /// Whether gmL-MPC runs under its do-no-harm monitor.
    #[arg(long, action = clap::ArgAction::Set)]
    monitor: Option<bool>,
    /// The plant's physics engine: `builtin` or `mujoco` (needs the cargo feature `mujoco`).
    #[arg(long, default_value = "builtin")]
    engine: Engine,
    /// A task (`carry`, `push`, `door`) whose models gmL-MPC's banks leave out: its runs ask
    /// gmL-MPC for a task it has no model of (lgmmMPC's single mixture is kept).
    #[arg(long)]
    without: Option<TaskKind>,
}

/// Where eq. (8) reads E[a | e_x].
#[derive(Clone, Copy, Debug, ValueEnum)]
enum PredictionArg {
    /// GMM_A*, the selected task's most likely model.
    Model,
    /// The selected task's GMM_A averaged with the eq. (7) weights.
    Task,
}

/// What eq. (6) selects.
#[derive(Clone, Copy, Debug, ValueEnum)]
enum Select {
    /// A task: its models grouped, scored by the best of them.
    Task,
    /// A model.
    Model,
}

/// `integral:GAIN` or `filter:TAU`, validated.
fn parse_update(s: &str) -> Result<Update, String> {
    let (law, value) = s
        .split_once(':')
        .ok_or_else(|| format!("`{s}`: expected integral:GAIN or filter:TAU"))?;
    let v: f64 = value
        .parse()
        .map_err(|_| format!("`{value}` is not a number"))?;
    let update = match law {
        "integral" => Update::Integral { gain: v },
        "filter" => Update::Filter { tau: v },
        _ => return Err(format!("`{law}`: expected integral or filter")),
    };
    update
        .validate()
        .map(|()| update)
        .map_err(|_| format!("`{value}` must be finite and positive"))
}

impl ExperimentCmd {
    /// Runs the command.
    pub fn run(self) -> ExitCode {
        let experiments: &[Experiment] = match self.which {
            Which::Exp1 => &[Experiment::Exp1],
            Which::Exp2 => &[Experiment::Exp2],
            Which::All => &[Experiment::Exp1, Experiment::Exp2],
        };
        let Some(profile) = PlantProfile::from_name(&self.plant) else {
            eprintln!("error: --plant: unknown profile `{}`", self.plant);
            return ExitCode::from(2);
        };
        if self.seeds == 0 {
            eprintln!("error: --seeds must be at least 1");
            return ExitCode::from(2);
        }
        let specs: Vec<_> = experiments
            .iter()
            .flat_map(|&e| runs(e, self.seeds))
            .collect();
        let start = Instant::now();
        let bar = super::progress::runs_bar("experiment");
        let settings = ExperimentSettings {
            update: self.update,
            single_update: self.lgmm_update,
            select_by_task: self.select.map(|s| matches!(s, Select::Task)),
            hold_selection: self.hold_selection,
            prediction: self.prediction.map(|p| match p {
                PredictionArg::Model => Prediction::MostLikelyModel,
                PredictionArg::Task => Prediction::TaskAverage,
            }),
            profile,
            monitor: self.monitor,
            engine: self.engine,
            without: self.without,
            ..ExperimentSettings::default()
        };
        let result = execute(&specs, &settings, &bar).and_then(|outcomes| {
            output::write(&self.out, &outcomes).map(|table| (table, verdict(&outcomes)))
        });
        bar.finish_and_clear();
        match result {
            Ok((table, code)) => {
                print!("{table}");
                println!(
                    "{} runs in {:.1} s; written to {}",
                    specs.len(),
                    start.elapsed().as_secs_f64(),
                    self.out.display()
                );
                code
            }
            Err(e) => {
                eprintln!("error: {e}");
                ExitCode::FAILURE
            }
        }
    }
}

/// The exit code of a finished experiment: 3 when a plant diverged, 4 when a controller gave
/// its safe command on some tick (a fault), 0 otherwise.
fn verdict(outcomes: &[Outcome]) -> ExitCode {
    let summaries = outcomes.iter().map(|o| &o.record.summary);
    if summaries.clone().any(|s| s.diverged) {
        ExitCode::from(3)
    } else if summaries.clone().any(|s| s.faults > 0) {
        ExitCode::from(4)
    } else {
        ExitCode::SUCCESS
    }
}
