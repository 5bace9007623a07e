//! `models-gen train-bank`: trains a robot's whole bank from the recipe of its `bank.toml`.
//!
//! 1. With `--recordings`, the robot's own runs as the collection
//!    ([`recordings`](crate::recordings)); else, unless `--no-collect`: the training runs,
//!    `gmlmpc-sim collect` with the recipe's robot, seed and residual flag per plant profile
//!    of the recipe (or, with `engine = "bus"`, `gmlmpc-vdrives-collect` with its bank and
//!    configuration, whose recordings become the collection), as a separate program (the
//!    collection needs the simulator, and models-gen must not depend on it: core ←
//!    models-gen/codegen ← sim). With n profiles each collects into `<data>/<profile>/` and
//!    `<data>/` gets every n-th row of each (`merge`).
//! 2. Per task model of the collection's manifest (`models.csv`): GMM_A over the inputs and
//!    the outputs (or, on a residual recipe, the residual outputs) and GMM_B over the inputs,
//!    on that model's rows, its known b and κ in both files.
//! 3. Per `[[recipe.single]]`: the single mixture of lgmmMPC over every `single_every`-th
//!    standardMPC row (α = 0) of its datasets.
//! 4. The folder's `bank.toml` beside the mixtures (copied when `--out` is another folder),
//!    so that the folder bakes.

use crate::em::data::RowFilter;
use crate::em::fit::EmSettings;
use crate::em::grid::{Criterion, parse_k};
use crate::em::scaling::ConstantOutputs;
use crate::em::train::{TrainSpec, train};
use clap::Args;
use gmlmpc_codegen::bank_toml::{BANK_FILE, BankToml, Recipe, Regularisation};
use gmlmpc_codegen::gmm_file::{KnownEnvironment, RegUnits, Role};
use std::path::{Path, PathBuf};
use std::process::Command;

/// Arguments of `models-gen train-bank`.
#[derive(Args, Debug)]
pub struct TrainBankArgs {
    /// The robot whose bank folder `<models>/gmm/<robot>/` holds the recipe (`bank.toml`).
    #[arg(long)]
    pub robot: String,
    /// The models folder.
    #[arg(long, default_value = "models")]
    pub models: PathBuf,
    /// Where the collection goes (or is, with --no-collect) [default:
    /// target/training-data-<robot>].
    #[arg(long)]
    pub data: Option<PathBuf>,
    /// Train on the collection already in --data (made from the same recipe).
    #[arg(long)]
    pub no_collect: bool,
    /// Train on these recordings of `gmlmpc run --record` instead of a simulated
    /// collection: each is one task model, named by its labels (written to --data first).
    #[arg(long, num_args = 1.., conflicts_with = "no_collect")]
    pub recordings: Vec<PathBuf>,
    /// Where the mixtures and bank.toml go [default: the robot's bank folder].
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// The program that collects [default: beside this program, `gmlmpc-sim`, or
    /// `gmlmpc-vdrives-collect` for a recipe with `engine = "bus"`].
    #[arg(long)]
    pub sim: Option<PathBuf>,
}

/// Runs `train-bank`; the error is one line for the caller to print.
pub fn run(args: &TrainBankArgs) -> Result<(), String> {
    let folder = args.models.join("gmm").join(&args.robot);
    let bank = BankToml::load(&folder.join(BANK_FILE)).map_err(|e| e.to_string())?;
    let recipe = &bank.recipe;
    let data = args
        .data
        .clone()
        .unwrap_or_else(|| PathBuf::from(format!("target/training-data-{}", args.robot)));
    let out = args.out.clone().unwrap_or_else(|| folder.clone());
    if !args.recordings.is_empty() {
        crate::recordings::write_collection(&args.recordings, &data)?;
    } else if args.no_collect {
        if !data.join("models.csv").is_file() {
            return Err(format!(
                "--no-collect, but {}/models.csv is missing (collect first)",
                data.display()
            ));
        }
    } else {
        collect(args, recipe, &data)?;
    }
    std::fs::create_dir_all(&out).map_err(|e| format!("{}: {e}", out.display()))?;
    remove_mixtures(&out)?;
    for model in manifest(&data)? {
        for role in [Role::GmmA, Role::GmmB] {
            let spec = model_spec(recipe, &data, &model, role)?;
            write(
                &spec,
                &out.join(format!("{}.{}.json", model.name, role_name(role))),
            )?;
        }
        eprintln!("trained {}", model.name);
    }
    for single in &recipe.single {
        let rows = data.join(format!("{}.single.csv", single.name));
        let datasets: Vec<PathBuf> = single
            .datasets
            .iter()
            .map(|d| data.join(format!("{d}.csv")))
            .collect();
        standard_rows(&datasets, recipe.single_every, &rows)?;
        let spec = TrainSpec {
            data: rows,
            outputs: Some(recipe.outputs.clone()),
            filter: single.filter.as_deref().map(filter).transpose()?,
            task: single.name.clone(),
            role: Role::Single,
            ..base_spec(recipe, &recipe.reg.single)?
        };
        write(&spec, &out.join(format!("{}.single.json", single.name)))?;
        eprintln!("trained the single {} mixture", single.name);
    }
    if out != folder {
        std::fs::copy(folder.join(BANK_FILE), out.join(BANK_FILE))
            .map_err(|e| format!("{}: {e}", out.join(BANK_FILE).display()))?;
    }
    eprintln!(
        "trained the {} bank in {}; rebuild to bake it",
        args.robot,
        out.display()
    );
    Ok(())
}

/// The collection of the recipe into `data`: one `gmlmpc-sim collect` per plant profile,
/// merged when there are several.
fn collect(args: &TrainBankArgs, recipe: &Recipe, data: &Path) -> Result<(), String> {
    match recipe.plants.as_slice() {
        [] => Err("bank.toml: recipe.plants is empty".into()),
        [plant] => collect_one(args, recipe, plant, data),
        plants => {
            let parts: Vec<PathBuf> = plants.iter().map(|p| data.join(p)).collect();
            for (plant, part) in plants.iter().zip(&parts) {
                collect_one(args, recipe, plant, part)?;
            }
            merge(&parts, data)
        }
    }
}

/// Every n-th row of each of the n collections `parts` (their manifests alike) into `data`.
fn merge(parts: &[PathBuf], data: &Path) -> Result<(), String> {
    let read = |p: &Path| std::fs::read_to_string(p).map_err(|e| format!("{}: {e}", p.display()));
    let manifest = read(&parts[0].join("models.csv"))?;
    for part in &parts[1..] {
        if read(&part.join("models.csv"))? != manifest {
            return Err(format!(
                "{}: another manifest than {}",
                part.display(),
                parts[0].display()
            ));
        }
    }
    let write =
        |p: &Path, text: &str| std::fs::write(p, text).map_err(|e| format!("{}: {e}", p.display()));
    write(&data.join("models.csv"), &manifest)?;
    let dataset = |d: &std::fs::DirEntry| {
        let name = d.file_name().to_string_lossy().into_owned();
        (name.ends_with(".csv") && name != "models.csv").then_some(name)
    };
    let entries =
        std::fs::read_dir(&parts[0]).map_err(|e| format!("{}: {e}", parts[0].display()))?;
    for name in entries.flatten().filter_map(|d| dataset(&d)) {
        let mut out = String::new();
        for part in parts {
            let text = read(&part.join(&name))?;
            let mut lines = text.lines();
            let header = lines.next().unwrap_or_default();
            if out.is_empty() {
                out = format!("{header}\n");
            }
            for line in lines.step_by(parts.len()) {
                out += line;
                out.push('\n');
            }
        }
        write(&data.join(&name), &out)?;
    }
    Ok(())
}

/// The recipe's collection under `plant` into `data`: `gmlmpc-sim collect` with its settings,
/// or on `engine = "bus"` the recordings of `gmlmpc-vdrives-collect` as a collection.
fn collect_one(
    args: &TrainBankArgs,
    recipe: &Recipe,
    plant: &str,
    data: &Path,
) -> Result<(), String> {
    if recipe.engine == BUS {
        return collect_over_the_bus(args, recipe, plant, data);
    }
    if recipe.draws != 1 {
        return Err(format!(
            "bank.toml: draws = {} needs engine = \"bus\" (the simulator runs one per variation)",
            recipe.draws
        ));
    }
    let mut cmd = Command::new(collector(args, "gmlmpc-sim")?);
    cmd.arg("collect")
        .arg("--out")
        .arg(data)
        .args(["--seed", &recipe.seed.to_string()])
        .args(["--robot", &args.robot, "--plant", plant])
        .args(["--engine", &recipe.engine]);
    if recipe.residual {
        cmd.arg("--residual");
    }
    run_collector(cmd)
}

/// The engine of a collection over the in-process bus.
const BUS: &str = "bus";

/// `gmlmpc-vdrives-collect` with the bank's recipe and configuration under `plant`, its
/// recordings (in `data/recordings/`) written as the collection in `data`.
fn collect_over_the_bus(
    args: &TrainBankArgs,
    recipe: &Recipe,
    plant: &str,
    data: &Path,
) -> Result<(), String> {
    let folder = args.models.join("gmm").join(&args.robot);
    let config = recipe
        .config
        .as_ref()
        .ok_or("bank.toml: engine = \"bus\" needs recipe.config (the robot's configuration)")?;
    if recipe.residual {
        return Err(
            "bank.toml: the bus collects standardMPC's runs only (residual = false)".into(),
        );
    }
    let recordings = data.join("recordings");
    if recordings.exists() {
        std::fs::remove_dir_all(&recordings)
            .map_err(|e| format!("{}: {e}", recordings.display()))?;
    }
    let mut cmd = Command::new(collector(args, "gmlmpc-vdrives-collect")?);
    cmd.arg("--bank")
        .arg(folder.join(BANK_FILE))
        .arg("--config")
        .arg(folder.join(config))
        .args(["--plant", plant, "--seed", &recipe.seed.to_string()])
        .arg("--out")
        .arg(&recordings);
    run_collector(cmd)?;
    let entries =
        std::fs::read_dir(&recordings).map_err(|e| format!("{}: {e}", recordings.display()))?;
    let mut files: Vec<PathBuf> = entries
        .flatten()
        .map(|e| e.path())
        .filter(|p| p.extension().is_some_and(|x| x == "csv"))
        .collect();
    files.sort();
    crate::recordings::write_collection(&files, data)
}

/// The collecting program: `--sim`, else `name` beside this program.
fn collector(args: &TrainBankArgs, name: &str) -> Result<PathBuf, String> {
    match &args.sim {
        Some(sim) => Ok(sim.clone()),
        None => Ok(std::env::current_exe()
            .map_err(|e| e.to_string())?
            .with_file_name(name)),
    }
}

fn run_collector(mut cmd: Command) -> Result<(), String> {
    let program = PathBuf::from(cmd.get_program());
    let status = cmd.status().map_err(|e| {
        format!(
            "{}: cannot run: {e} (build it, or pass --sim)",
            program.display()
        )
    })?;
    if !status.success() {
        return Err(format!("{} failed ({status})", program.display()));
    }
    Ok(())
}

/// One row of the collection's `models.csv`.
struct ModelRow {
    name: String,
    task: String,
    model: String,
    known: KnownEnvironment,
}

fn manifest(data: &Path) -> Result<Vec<ModelRow>, String> {
    let path = data.join("models.csv");
    let text = std::fs::read_to_string(&path).map_err(|e| format!("{}: {e}", path.display()))?;
    let number = |v: &str, n: usize| {
        v.trim()
            .parse::<f64>()
            .map_err(|_| format!("{}:{}: `{v}` is not a number", path.display(), n + 1))
    };
    let mut rows = Vec::new();
    for (n, line) in text.lines().enumerate().skip(1) {
        let f: Vec<&str> = line.split(',').collect();
        let [name, task, model, damping, stiffness] = f[..] else {
            return Err(format!(
                "{}:{}: expected name,task,model,damping,stiffness",
                path.display(),
                n + 1
            ));
        };
        rows.push(ModelRow {
            name: name.to_string(),
            task: task.to_string(),
            model: model.to_string(),
            known: KnownEnvironment {
                damping: number(damping, n)?,
                stiffness: number(stiffness, n)?,
            },
        });
    }
    Ok(rows)
}

/// The spec every mixture of the recipe shares, with `reg`'s regularisation.
fn base_spec(recipe: &Recipe, reg: &Regularisation) -> Result<TrainSpec, String> {
    let reg_units = match reg.units.as_str() {
        "raw" => RegUnits::Raw,
        "standardised" => RegUnits::Standardised,
        other => return Err(format!("recipe.reg: units `{other}` (raw or standardised)")),
    };
    Ok(TrainSpec {
        data: PathBuf::new(),
        inputs: recipe.inputs.clone(),
        outputs: None,
        constant_outputs: if recipe.keep_constant_outputs {
            ConstantOutputs::Keep
        } else {
            ConstantOutputs::Refuse
        },
        filter: None,
        holdout: None,
        ks: parse_k(&recipe.k).map_err(|e| format!("recipe.k: {e}"))?,
        select: Criterion::Bic,
        settings: EmSettings {
            reg_covar: reg.reg_covar,
            reg_units,
            seed: recipe.seed,
            ..EmSettings::default()
        },
        task: String::new(),
        role: Role::GmmB,
        known: KnownEnvironment {
            damping: 0.0,
            stiffness: 0.0,
        },
    })
}

/// A task model's GMM_A or GMM_B on its rows of its task's dataset.
fn model_spec(
    recipe: &Recipe,
    data: &Path,
    model: &ModelRow,
    role: Role,
) -> Result<TrainSpec, String> {
    let (reg, outputs) = match role {
        Role::GmmA => {
            let outputs = match (&recipe.residual_outputs, recipe.residual) {
                (Some(r), true) => r.clone(),
                _ => recipe.outputs.clone(),
            };
            (&recipe.reg.gmm_a, Some(outputs))
        }
        _ => (&recipe.reg.gmm_b, None),
    };
    Ok(TrainSpec {
        data: data.join(format!("{}.csv", model.task)),
        outputs,
        filter: Some(filter(&format!("model={}", model.model))?),
        task: model.name.clone(),
        role,
        known: model.known,
        ..base_spec(recipe, reg)?
    })
}

fn filter(s: &str) -> Result<RowFilter, String> {
    RowFilter::parse(s).map_err(|e| e.to_string())
}

fn role_name(role: Role) -> &'static str {
    match role {
        Role::GmmA => "gmm_a",
        Role::GmmB => "gmm_b",
        Role::Single => "single",
    }
}

fn write(spec: &TrainSpec, out: &Path) -> Result<(), String> {
    let trained = train(spec, &|_| {}, &|| {}).map_err(|e| e.to_string())?;
    let json = serde_json::to_string_pretty(&trained.file).map_err(|e| e.to_string())?;
    std::fs::write(out, json + "\n").map_err(|e| format!("{}: cannot write: {e}", out.display()))
}

/// Removes the mixture files (`*.json`) of `dir`, which the bank is trained anew into.
fn remove_mixtures(dir: &Path) -> Result<(), String> {
    let entries = std::fs::read_dir(dir).map_err(|e| format!("{}: {e}", dir.display()))?;
    for path in entries.filter_map(|e| e.ok().map(|e| e.path())) {
        if path.extension().is_some_and(|x| x == "json") {
            std::fs::remove_file(&path).map_err(|e| format!("{}: {e}", path.display()))?;
        }
    }
    Ok(())
}

/// Writes to `out` the header of the first of `datasets` and, of each, the 1st, `every + 1`-th,
/// … standardMPC row (column `alpha` 0; every row of a dataset without that column).
fn standard_rows(datasets: &[PathBuf], every: usize, out: &Path) -> Result<(), String> {
    let mut text = String::new();
    for (i, path) in datasets.iter().enumerate() {
        let mut n = 0usize;
        let file = std::fs::read_to_string(path).map_err(|e| format!("{}: {e}", path.display()))?;
        let mut lines = file.lines();
        let header = lines.next().unwrap_or("");
        if i == 0 {
            text.push_str(header);
            text.push('\n');
        }
        let alpha = header.split(',').position(|c| c == "alpha");
        for line in lines {
            let standard = alpha.is_none_or(|a| {
                line.split(',').nth(a).and_then(|v| v.parse::<f64>().ok()) == Some(0.0)
            });
            if standard {
                n += 1;
                if n % every == 1 % every {
                    text.push_str(line);
                    text.push('\n');
                }
            }
        }
    }
    std::fs::write(out, text).map_err(|e| format!("{}: cannot write: {e}", out.display()))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn merging_keeps_every_nth_row_of_each_profile() {
        let root = std::env::temp_dir().join(format!("train-bank-merge-{}", std::process::id()));
        let parts = [root.join("ideal"), root.join("realistic")];
        for (part, tag) in parts.iter().zip(["i", "r"]) {
            std::fs::create_dir_all(part).unwrap();
            std::fs::write(
                part.join("models.csv"),
                "name,task,model,damping,stiffness\n",
            )
            .unwrap();
            let rows: String = (1..=5).map(|k| format!("{tag}{k}\n")).collect();
            std::fs::write(part.join("push.csv"), format!("h\n{rows}")).unwrap();
        }
        merge(&parts, &root).unwrap();
        let merged = std::fs::read_to_string(root.join("push.csv")).unwrap();
        assert_eq!(merged, "h\ni1\ni3\ni5\nr1\nr3\nr5\n");
        std::fs::write(parts[1].join("models.csv"), "another\n").unwrap();
        assert!(
            merge(&parts, &root)
                .unwrap_err()
                .contains("another manifest")
        );
        std::fs::remove_dir_all(&root).unwrap();
    }
}
