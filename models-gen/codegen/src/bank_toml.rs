//! `bank.toml`, the description a robot's bank folder `models/gmm/<robot>/` holds beside its
//! mixtures: the training recipe (`[recipe]`, read by `models-gen train-bank`) and the run-time
//! profile (`[profile]`), which the bake writes as `PROFILE`, a
//! `gmlmpc_core::gmm::baked::BankProfile`.
//!
//! The tables of `[profile]` map field by field onto core's own structs (`[profile.gml]` onto
//! `GmlMpcConfig`, `[profile.gml.selection]` onto `Selection`, `[profile.monitor]` onto
//! `MonitorConfig`, …): each is declared here once, by [`mirror!`], with core's path and
//! fields, which gives both its parser and its literal. A field added to a core struct is
//! one line in its `mirror!` and one key in the files.
//!
//! Every malformed file is a [`ModelError`] that prints as one line naming the file and the
//! key (`models/gmm/mobile_panda/bank.toml: field \`profile.gml.update.tau\`: …`).

use crate::gmm_factor::FieldError;
use crate::gmm_file::ModelError;
use serde::Deserialize;
use std::path::Path;

/// The file name of a bank's description in its folder.
pub const BANK_FILE: &str = "bank.toml";

/// Rust source of a value of core's type: the literal the bake writes.
pub trait Literal {
    /// The value as a Rust expression usable in a `const`.
    fn literal(&self) -> String;
}

impl Literal for f64 {
    fn literal(&self) -> String {
        match *self {
            f64::INFINITY => "f64::INFINITY".into(),
            f64::NEG_INFINITY => "f64::NEG_INFINITY".into(),
            v => format!("{v:?}"),
        }
    }
}

macro_rules! display_literal {
    ($($t:ty),*) => {$(
        impl Literal for $t {
            fn literal(&self) -> String {
                self.to_string()
            }
        }
    )*};
}
display_literal!(u32, usize, bool);

impl<T: Literal> Literal for Option<T> {
    fn literal(&self) -> String {
        match self {
            Some(v) => format!("Some({})", v.literal()),
            None => "None".into(),
        }
    }
}

/// A 3-vector (`[x, y, z]` in the file), core's `nalgebra::Vector3<f64>`.
#[derive(Clone, Copy, Debug, PartialEq, Deserialize)]
#[serde(transparent)]
pub struct Vector3(pub [f64; 3]);

impl Literal for Vector3 {
    fn literal(&self) -> String {
        let [x, y, z] = self.0.map(|v| v.literal());
        format!("nalgebra::Vector3::new({x}, {y}, {z})")
    }
}

/// Three output indices, each present or not (`[1, 2, 3]` in the file; absent: none),
/// core's `[Option<usize>; 3]`.
#[derive(Clone, Copy, Debug, Default, PartialEq, Deserialize)]
#[serde(transparent)]
pub struct Slots3(pub Option<[usize; 3]>);

impl Literal for Slots3 {
    fn literal(&self) -> String {
        match self.0 {
            Some(s) => format!("[{}]", s.map(|i| format!("Some({i})")).join(", ")),
            None => "[None, None, None]".into(),
        }
    }
}

/// Declares the parser of a core struct: its fields, with the same names and meaning, and
/// the struct's literal (core's path, every field's literal).
macro_rules! mirror {
    ($(#[$meta:meta])* $name:ident => $path:literal {
        $($(#[$field_meta:meta])* $field:ident: $ty:ty,)*
    }) => {
        $(#[$meta])*
        #[derive(Clone, Debug, PartialEq, Deserialize)]
        #[serde(deny_unknown_fields)]
        pub struct $name {
            $($(#[$field_meta])* pub $field: $ty,)*
        }

        impl Literal for $name {
            fn literal(&self) -> String {
                let fields: Vec<String> = vec![
                    $(format!("{}: {}", stringify!($field), self.$field.literal()),)*
                ];
                format!("{} {{ {} }}", $path, fields.join(", "))
            }
        }
    };
}

mirror! {
    /// `gmlmpc_core::adapt::ParamMap`: where m, I, b, κ and f_s sit in GMM_A's outputs.
    ParamMap => "gmlmpc_core::adapt::ParamMap" {
        /// Output index of m.
        #[serde(default)]
        mass: Option<usize>,
        /// Output indices of `I_xx, I_yy, I_zz`.
        #[serde(default)]
        inertia: Slots3,
        /// Output index of b.
        #[serde(default)]
        damping: Option<usize>,
        /// Output index of κ.
        #[serde(default)]
        stiffness: Option<usize>,
        /// Output indices of `f_sx, f_sy, f_sz`.
        #[serde(default)]
        static_force: Slots3,
    }
}

mirror! {
    /// `gmlmpc_core::adapt::Bounds`: the physical bounds of every estimate.
    Bounds => "gmlmpc_core::adapt::Bounds" {
        /// Largest mass (kg).
        mass_max: f64,
        /// Largest inertia diagonal entry (kg·m²).
        inertia_max: f64,
        /// Largest damping (kg/s).
        damping_max: f64,
        /// Largest stiffness (kg/s²).
        stiffness_max: f64,
        /// Largest |f_s| component (N).
        static_force_max: f64,
    }
}

mirror! {
    /// `gmlmpc_core::adapt::Switch`: when a selected task is replaced.
    Switch => "gmlmpc_core::adapt::Switch" {
        /// Lead over the runner-up a challenger needs (nats; `inf`: never).
        margin: f64,
        /// Consecutive ticks the challenger must lead so.
        consecutive: u32,
        /// Whether a switch restarts the estimate from standard MPC's.
        restart: bool,
        /// The held task can be replaced only while it scores below this (nats; default
        /// `inf`: whatever it scores).
        #[serde(default = "infinity")]
        held_below: f64,
    }
}

fn infinity() -> f64 {
    f64::INFINITY
}

mirror! {
    /// `gmlmpc_core::adapt::Selection`: eq. (6)'s convergence rule.
    Selection => "gmlmpc_core::adapt::Selection" {
        /// Consecutive ticks a task must lead before it is committed.
        consecutive: u32,
        /// Lead over the runner-up on each of those ticks (nats).
        margin: f64,
        /// Whether eq. (6) selects among tasks (models grouped by task) or models.
        by_task: bool,
        /// When a selected task is replaced.
        switch: Switch,
    }
}

mirror! {
    /// `gmlmpc_core::adapt::GmlMpcConfig`: gmL-MPC's settings.
    GmlMpcConfig => "gmlmpc_core::adapt::GmlMpcConfig" {
        /// Where m, I and f_s sit in GMM_A's outputs.
        map: ParamMap,
        /// Physical bounds of every estimate.
        bounds: Bounds,
        /// The eq. (8) update.
        update: Update,
        /// The convergence rule of eq. (6).
        selection: Selection,
        /// Which GMM_A eq. (8) reads.
        prediction: Prediction,
        /// Where f_s acts, end-effector axes (m).
        static_offset: Vector3,
    }
}

mirror! {
    /// `gmlmpc_core::adapt::RateLimits`: rate limits of the monitor's handed-on estimate.
    RateLimits => "gmlmpc_core::adapt::RateLimits" {
        /// kg/s.
        mass: f64,
        /// kg·m²/s.
        inertia: f64,
        /// N/s.
        static_force: f64,
    }
}

mirror! {
    /// `gmlmpc_core::adapt::MonitorConfig`: the monitor gmL-MPC runs under.
    MonitorConfig => "gmlmpc_core::adapt::MonitorConfig" {
        /// Evidence below which the errors are out of distribution (nats; `-inf`: off).
        min_evidence: f64,
        /// Ticks a check must hold before it trips.
        persist: u32,
        /// The trained range, margin included; absent: no range check.
        #[serde(default)]
        trained: Option<Bounds>,
        /// Largest ratio of the RMS twist error while adapting to the one before (`inf`: off).
        ratio: f64,
        /// RMS twist error below which tracking never counts as degraded.
        floor: f64,
        /// Rate limits of the handed-on estimate.
        rate: RateLimits,
        /// Where the static force acts (end-effector axes, m).
        static_offset: Vector3,
        /// Out of distribution or range, hold the last safe estimate, not standard MPC.
        hold_last_safe: bool,
        /// Largest averaged speed of a held estimate, in units of the rate limits (default
        /// `inf`: every safe estimate may be held).
        #[serde(default = "infinity")]
        settled: f64,
    }
}

/// `gmlmpc_core::adapt::Update`: `{ law = "filter", tau = … }` or `{ law = "integral", gain = … }`.
#[derive(Clone, Copy, Debug, PartialEq, Deserialize)]
#[serde(tag = "law", rename_all = "snake_case", deny_unknown_fields)]
pub enum Update {
    /// The first-order filter with time constant τ (s).
    Filter {
        /// τ (s).
        tau: f64,
    },
    /// The integral with gain g (1/s).
    Integral {
        /// g (1/s).
        gain: f64,
    },
}

impl Literal for Update {
    fn literal(&self) -> String {
        match self {
            Update::Filter { tau } => {
                format!(
                    "gmlmpc_core::adapt::Update::Filter {{ tau: {} }}",
                    tau.literal()
                )
            }
            Update::Integral { gain } => format!(
                "gmlmpc_core::adapt::Update::Integral {{ gain: {} }}",
                gain.literal()
            ),
        }
    }
}

/// `gmlmpc_core::adapt::Prediction`: `"most_likely_model"` or `"task_average"`.
#[derive(Clone, Copy, Debug, PartialEq, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Prediction {
    /// The GMR of GMM_A*.
    MostLikelyModel,
    /// The selected task's GMRs averaged with eq. (7)'s weights.
    TaskAverage,
}

impl Literal for Prediction {
    fn literal(&self) -> String {
        let variant = match self {
            Prediction::MostLikelyModel => "MostLikelyModel",
            Prediction::TaskAverage => "TaskAverage",
        };
        format!("gmlmpc_core::adapt::Prediction::{variant}")
    }
}

/// The e_x column indices (core's `ErrorColumns`), checked when core builds.
#[derive(Clone, Debug, PartialEq, Deserialize)]
#[serde(transparent)]
pub struct Columns(pub Vec<usize>);

impl Literal for Columns {
    fn literal(&self) -> String {
        let list: Vec<String> = self.0.iter().map(usize::to_string).collect();
        format!(
            "match gmlmpc_core::controller::ErrorColumns::new([{}]) {{ Ok(c) => c, Err(_) => panic!(\"bank.toml: profile.columns: an index past the e_x layout, or one used twice\") }}",
            list.join(", ")
        )
    }
}

mirror! {
    /// `gmlmpc_core::gmm::baked::BankProfile`: how the bank must be run.
    Profile => "gmlmpc_core::gmm::baked::BankProfile" {
        /// gmL-MPC's settings.
        gml: GmlMpcConfig,
        /// Length of the eq. (6) window (ticks).
        window: usize,
        /// Control rate (Hz).
        rate_hz: f64,
        /// Running nodes of the MPC.
        horizon: usize,
        /// Time step of the MPC's nodes (s).
        node_dt: f64,
        /// The e_x columns of the mixtures, in their order.
        columns: Columns,
        /// The monitor gmL-MPC runs under.
        monitor: MonitorConfig,
        /// lgmmMPC's eq. (8) update.
        single_update: Update,
    }
}

/// Where the task models of a recipe come from.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum TaskSource {
    /// Table I's simulation rows (`gmlmpc_sim::experiment::training::models`).
    TableI,
    /// The `[[recipe.task]]` entries.
    Listed,
}

/// One task model of a listed recipe: trained on `task`'s runs with each of `masses` on the
/// floor `mu`.
#[derive(Clone, Debug, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TaskSpec {
    /// The model's name (its mixtures' `task`).
    pub name: String,
    /// The task whose runs train it (`carry`, `push`, `door`; `push` is the Panda's pull).
    pub task: String,
    /// The carried, pushed or pulled masses (kg), one run each.
    pub masses: Vec<f64>,
    /// The floor's friction coefficient.
    #[serde(default)]
    pub mu: f64,
}

/// EM's covariance regularisation of one kind of mixture (`models-gen train --reg-covar`,
/// `--reg-units`).
#[derive(Clone, Debug, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Regularisation {
    /// Added to every covariance diagonal.
    pub reg_covar: f64,
    /// `raw` (scikit-learn's units) or `standardised` (a fraction of each column's variance).
    pub units: String,
}

/// The regularisation per kind of mixture.
#[derive(Clone, Debug, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Regularisations {
    /// GMM_A (eq. 8's regression).
    pub gmm_a: Regularisation,
    /// GMM_B (eq. 6's density).
    pub gmm_b: Regularisation,
    /// lgmmMPC's single mixtures.
    pub single: Regularisation,
}

/// One single mixture of lgmmMPC: trained on every `every`-th standardMPC row (α = 0) of the
/// `datasets`, those matching `filter` when given.
#[derive(Clone, Debug, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SingleSpec {
    /// The mixture's `task` (`all`, or the task it is trained on).
    pub name: String,
    /// The collection's datasets (`<task>.csv`) it is trained on.
    pub datasets: Vec<String>,
    /// `COLUMN=VALUE`: only the rows with that value.
    #[serde(default)]
    pub filter: Option<String>,
}

fn builtin_engine() -> String {
    "builtin".into()
}

/// `[recipe]`: how the bank is trained (`models-gen train-bank`).
#[derive(Clone, Debug, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Recipe {
    /// Where the task models come from.
    pub tasks: TaskSource,
    /// The task models of [`TaskSource::Listed`].
    #[serde(default)]
    pub task: Vec<TaskSpec>,
    /// Whether the collection is residual (`gmlmpc-sim collect --residual`) and GMM_A is over
    /// the residuals `r = a − â`.
    pub residual: bool,
    /// The plant profiles the collection runs under (`ideal`, `realistic`, `harsh`), each
    /// with its own imperfections drawn per run; with several, the training set keeps every
    /// n-th row of each profile's collection (n profiles), one collection's size.
    pub plants: Vec<String>,
    /// The physics engine the collection runs on: `builtin` (the default) or `mujoco`
    /// (`gmlmpc-sim collect --engine`, which needs a simulator built with its `mujoco`
    /// feature), or `bus`: standard MPC over the in-process bus against the virtual drives
    /// (`gmlmpc-vdrives-collect` with [`config`](Self::config)), whose errors are those of the
    /// robot's own path (drive modes and resolutions, the base's admittance, the loop's timing).
    #[serde(default = "builtin_engine")]
    pub engine: String,
    /// The robot's gmL-MPC configuration (`gmlmpc run --config`) of an `engine = "bus"`
    /// collection, relative to the bank's folder.
    #[serde(default)]
    pub config: Option<String>,
    /// Runs per variation of an `engine = "bus"` collection, each on its own draw of the plant
    /// profile, so that a profile's spread of robots is not confounded with the variations
    /// (the simulator's collection runs one per variation and profile).
    #[serde(default = "one")]
    pub draws: usize,
    /// Seed of the collection's sensor noise and of EM's initialisation.
    pub seed: u64,
    /// The K grid, chosen by BIC (`1..6`, `3..6`, `2,4`).
    pub k: String,
    /// The e_x input columns (names or globs).
    pub inputs: String,
    /// The environment outputs of the singles, and of GMM_A unless residual.
    pub outputs: String,
    /// GMM_A's outputs on a residual collection.
    #[serde(default)]
    pub residual_outputs: Option<String>,
    /// Whether an output constant over a model's rows is kept (`true`: predicted exactly).
    pub keep_constant_outputs: bool,
    /// The regularisation per kind of mixture.
    pub reg: Regularisations,
    /// The single mixtures of lgmmMPC.
    #[serde(default)]
    pub single: Vec<SingleSpec>,
    /// The singles take every `single_every`-th standardMPC row.
    #[serde(default = "single_every")]
    pub single_every: usize,
}

fn one() -> usize {
    1
}

fn single_every() -> usize {
    4
}

/// A whole `bank.toml`.
#[derive(Clone, Debug, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BankToml {
    /// How the bank is trained.
    pub recipe: Recipe,
    /// How it must be run.
    pub profile: Profile,
}

impl BankToml {
    /// Reads and checks `path`.
    pub fn load(path: &Path) -> Result<Self, ModelError> {
        let text = std::fs::read_to_string(path).map_err(|e| ModelError {
            file: path.display().to_string(),
            error: FieldError::new("(file)", e.to_string()),
        })?;
        Self::parse(&text, &path.display().to_string())
    }

    /// Parses and checks `text`, named `file` in errors.
    pub fn parse(text: &str, file: &str) -> Result<Self, ModelError> {
        let fail = |key: String, message: String| ModelError {
            file: file.to_string(),
            error: FieldError::new(key, message),
        };
        let bank: BankToml = toml::from_str(text).map_err(|e| {
            let (key, line) = e
                .span()
                .map(|s| key_at(text, s.start))
                .unwrap_or_else(|| ("(toml)".into(), 0));
            fail(key, format!("{} (line {line})", e.message().trim()))
        })?;
        bank.check().map_err(|(key, m)| fail(key.into(), m))?;
        Ok(bank)
    }

    fn check(&self) -> Result<(), (&'static str, String)> {
        let p = &self.profile;
        let positive = |x: f64| x.is_finite() && x > 0.0;
        if p.window == 0 {
            return Err(("profile.window", "must be at least 1".into()));
        }
        if p.horizon == 0 {
            return Err(("profile.horizon", "must be at least 1".into()));
        }
        if !positive(p.rate_hz) {
            return Err(("profile.rate_hz", "must be finite and > 0".into()));
        }
        if !positive(p.node_dt) {
            return Err(("profile.node_dt", "must be finite and > 0".into()));
        }
        let r = &self.recipe;
        match (r.tasks, r.task.is_empty()) {
            (TaskSource::Listed, true) => {
                return Err(("recipe.task", "`tasks = \"listed\"` needs tasks".into()));
            }
            (TaskSource::TableI, false) => {
                return Err(("recipe.task", "`tasks = \"table_i\"` takes none".into()));
            }
            _ => {}
        }
        if r.residual && r.residual_outputs.is_none() {
            return Err((
                "recipe.residual_outputs",
                "a residual recipe names GMM_A's outputs".into(),
            ));
        }
        if r.single_every == 0 {
            return Err(("recipe.single_every", "must be at least 1".into()));
        }
        Ok(())
    }

    /// The Rust source of `PROFILE` over the bank's `EX_DIM` columns; an error when the
    /// profile's columns are not `ex` many.
    pub fn profile_source(&self, ex: usize) -> Result<String, (&'static str, String)> {
        let n = self.profile.columns.0.len();
        if n != ex {
            return Err((
                "profile.columns",
                format!("{n} columns, the bank's mixtures are over {ex}"),
            ));
        }
        Ok(format!(
            "/// How this bank must be run: the `[profile]` of its `bank.toml`.\n\
             pub const PROFILE: gmlmpc_core::gmm::baked::BankProfile<EX_DIM, A_DIM> = {};\n",
            self.profile.literal()
        ))
    }
}

/// The dotted key at byte `offset` of `text` (the last `[table]` header above it and the key
/// of its line) and its 1-based line.
fn key_at(text: &str, offset: usize) -> (String, usize) {
    let before = &text[..offset.min(text.len())];
    let line = before.matches('\n').count() + 1;
    let line_start = before.rfind('\n').map_or(0, |i| i + 1);
    let this_line = text[line_start..].lines().next().unwrap_or("");
    let header = before[..line_start]
        .lines()
        .rev()
        .map(|l| l.split('#').next().unwrap_or("").trim())
        .find(|l| l.starts_with('['))
        .map(|l| l.trim_matches(|c| c == '[' || c == ']').trim().to_string());
    let key = this_line
        .split_once('=')
        .map(|(k, _)| k.trim().to_string())
        .filter(|k| !k.starts_with('['));
    let key = match (header, key) {
        (Some(h), Some(k)) => format!("{h}.{k}"),
        (Some(h), None) => h,
        (None, Some(k)) => k,
        (None, None) => "(toml)".into(),
    };
    (key, line)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The mobile Panda's committed description.
    fn panda() -> String {
        std::fs::read_to_string(concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/../../models/gmm/mobile_panda/bank.toml"
        ))
        .unwrap()
    }

    fn error(text: &str) -> ModelError {
        let e = BankToml::parse(text, "bank.toml").unwrap_err();
        assert!(!e.to_string().contains('\n'), "one line: {e}");
        e
    }

    #[test]
    fn the_committed_descriptions_parse() {
        let b = BankToml::parse(&panda(), "panda").unwrap();
        assert_eq!(b.recipe.tasks, TaskSource::Listed);
        let src = b.profile_source(18).unwrap();
        assert!(src.contains("update: gmlmpc_core::adapt::Update::Filter { tau: 0.3 }"));
        assert!(src.contains("min_evidence: f64::NEG_INFINITY"));
        assert!(src.contains("inertia: [Some(1), Some(2), Some(3)], damping: None"));
        assert_eq!(b.profile_source(7).unwrap_err().0, "profile.columns");
    }

    #[test]
    fn a_bad_value_names_its_key_and_line() {
        let text = panda().replacen("tau = 0.3", "tau = \"slow\"", 1);
        let e = error(&text);
        assert_eq!(e.error.field, "profile.single_update", "{e}");
        assert!(e.to_string().contains("expected f64 (line "), "{e}");
        // A table header with a comment names its table.
        let text = panda().replacen("mass_max = 200.0", "mass_max = true", 1);
        assert_eq!(error(&text).error.field, "profile.gml.bounds.mass_max");
    }

    #[test]
    fn an_unknown_or_missing_key_is_named() {
        let text = panda().replacen("by_task = true", "by_task = true\nholds = 1", 1);
        let e = error(&text);
        assert!(e.to_string().contains("holds"), "{e}");
        let text = panda().replacen("window = 30", "", 1);
        let e = error(&text);
        assert!(e.to_string().contains("window"), "{e}");
    }

    #[test]
    fn a_value_out_of_range_is_named() {
        let text = panda().replacen("rate_hz = 150.0", "rate_hz = 0.0", 1);
        assert_eq!(error(&text).error.field, "profile.rate_hz");
    }
}
