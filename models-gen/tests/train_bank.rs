//! `models-gen train-bank` end to end on a tiny collection (`--no-collect`): it writes every
//! task model's GMM_A and GMM_B and the recipe's single mixture, with the folder's
//! `bank.toml`, and the folder bakes; a missing collection is one error line.

use gmlmpc_codegen::gmm_bake::bake_robot_bank;
use gmlmpc_codegen::gmm_file::{GmmFile, Role};
use std::path::{Path, PathBuf};
use std::process::Command;

/// The Panda's committed description with a recipe for the tiny collection: two e_x columns,
/// K over 1..2, one single mixture.
fn bank_toml() -> String {
    let panda = std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../models/gmm/mobile_panda/bank.toml"
    ))
    .unwrap();
    let profile = &panda[panda.find("\n[profile]").unwrap()..];
    let columns = profile
        .lines()
        .find(|l| l.starts_with("columns"))
        .unwrap()
        .to_string();
    let recipe = r#"
[recipe]
tasks = "listed"
residual = true
plants = ["ideal"]
seed = 3
k = "1..2"
inputs = "ee_*"
outputs = "mass"
residual_outputs = "r_mass"
keep_constant_outputs = true

[recipe.reg]
gmm_a = { reg_covar = 1e-2, units = "standardised" }
gmm_b = { reg_covar = 1e-6, units = "raw" }
single = { reg_covar = 1e-2, units = "standardised" }

[[recipe.task]]
name = "carry"
task = "carry"
masses = [0.0, 2.0]

[[recipe.single]]
name = "all"
datasets = ["carry"]
"#;
    // The bake checks the profile's columns against the mixtures' (two here).
    recipe.to_string() + &profile.replace(&columns, "columns = [0, 1]")
}

/// A scratch folder per test, with a models folder `models/` holding the bank folder
/// `gmm/tiny/` and its `bank.toml`; returns both folders.
fn scratch(name: &str) -> (PathBuf, PathBuf) {
    let dir = std::env::temp_dir().join(format!("gmlmpc-train-bank-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    let models = dir.join("models");
    std::fs::create_dir_all(models.join("gmm/tiny")).unwrap();
    std::fs::write(models.join("gmm/tiny/bank.toml"), bank_toml()).unwrap();
    (dir, models)
}

/// 300 rows of a two-model collection: `model`, `alpha` (0 or 1), `mass`, its residual and
/// two e_x columns that depend on them.
fn collection(data: &Path) {
    std::fs::create_dir_all(data).unwrap();
    std::fs::write(
        data.join("models.csv"),
        "name,task,model,damping,stiffness\ncarry,carry,0,0,0\ncarry_heavy,carry,1,2.5,0\n",
    )
    .unwrap();
    let mut rows = String::from("model,alpha,mass,r_mass,ee_x,ee_y\n");
    for i in 0..300 {
        let (model, alpha) = (i % 2, (i / 2) % 2);
        let mass = 2.0 * model as f64;
        let e = ((i * 7919) % 101) as f64 / 101.0 - 0.5;
        let f = ((i * 104_729) % 97) as f64 / 97.0 - 0.5;
        let r = mass * (1.0 - alpha as f64);
        rows += &format!(
            "{model},{alpha},{mass},{r},{},{}\n",
            0.01 * (r + e),
            0.02 * (r - f) + 0.003 * e
        );
    }
    std::fs::write(data.join("carry.csv"), rows).unwrap();
}

fn train_bank(models: &Path, data: &Path, out: &Path) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_models-gen"))
        .args(["train-bank", "--robot", "tiny", "--no-collect"])
        .arg("--models")
        .arg(models)
        .arg("--data")
        .arg(data)
        .arg("--out")
        .arg(out)
        .output()
        .unwrap()
}

#[test]
fn a_tiny_collection_trains_a_bank_that_bakes() {
    let (dir, models) = scratch("tiny");
    let data = dir.join("data");
    collection(&data);
    let out = dir.join("out");
    let run = train_bank(&models, &data, &out);
    assert!(
        run.status.success(),
        "{}",
        String::from_utf8_lossy(&run.stderr)
    );
    let mut names: Vec<String> = std::fs::read_dir(&out)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    names.sort();
    assert_eq!(
        names,
        [
            "all.single.json",
            "bank.toml",
            "carry.gmm_a.json",
            "carry.gmm_b.json",
            "carry_heavy.gmm_a.json",
            "carry_heavy.gmm_b.json"
        ]
    );
    let a = GmmFile::load(&out.join("carry_heavy.gmm_a.json")).unwrap();
    assert_eq!(
        (a.role, a.inputs.len(), a.outputs.as_slice()),
        (Role::GmmA, 2, &["r_mass".to_string()][..])
    );
    assert!((1..=2).contains(&a.k) && a.known.damping == 2.5);
    assert_eq!(a.data.rows, 150);
    let single = GmmFile::load(&out.join("all.single.json")).unwrap();
    assert_eq!(single.outputs, ["mass"]);
    // Every 4th of the 150 standardMPC rows.
    assert_eq!(single.data.rows, 38);
    let (files, dims) = bake_robot_bank(&out, &dir.join("tiny.rs"), None).unwrap();
    assert_eq!((files.len(), dims), (6, (2, 1)));
    let source = std::fs::read_to_string(dir.join("tiny.rs")).unwrap();
    assert!(source.contains("pub const PROFILE") && source.contains("TASK_1_GMM_A"));
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn a_missing_collection_is_one_error_line() {
    let (dir, models) = scratch("missing");
    let run = train_bank(&models, &dir.join("none"), &dir.join("out"));
    let err = String::from_utf8_lossy(&run.stderr);
    assert!(!run.status.success());
    assert_eq!(err.lines().count(), 1, "{err}");
    assert!(err.contains("models.csv is missing"), "{err}");
    std::fs::remove_dir_all(&dir).unwrap();
}

/// What `gmlmpc run --record` writes trains a bank: two recordings by the adapter's own
/// recorder (two carried masses, e_x depending on them), `train-bank --recordings`, and the
/// bank bakes.
#[test]
fn recordings_of_gmlmpc_run_train_a_bank_that_bakes() {
    use gmlmpc_adapter_linux::controller::JointState;
    use gmlmpc_adapter_linux::record::{Labels, Recorder};
    use gmlmpc_core::controller::TaskErrors;
    use gmlmpc_core::robots::MOBILE_PANDA;

    let (dir, models) = scratch("recordings");
    let text = bank_toml()
        .replace("residual = true", "residual = false")
        .replace("inputs = \"ee_*\"", "inputs = \"ee_px,ee_py\"")
        .replace("residual_outputs = \"r_mass\"\n", "");
    std::fs::write(models.join("gmm/tiny/bank.toml"), text).unwrap();
    let mut files = Vec::new();
    for (name, mass) in [("carry_m0", 0.0), ("carry_m2", 2.0)] {
        let path = dir.join(format!("{name}.csv"));
        let labels: Labels = format!("task=carry,model={name},mass={mass}")
            .parse()
            .unwrap();
        let mut recorder = Recorder::create(&path, &MOBILE_PANDA, &labels).unwrap();
        for i in 0..150 {
            let mut e_x = TaskErrors::ZERO;
            let e = ((i * 7919) % 101) as f64 / 101.0 - 0.5;
            let f = ((i * 104_729) % 97) as f64 / 97.0 - 0.5;
            e_x.0[0] = 0.01 * (mass + e);
            e_x.0[1] = 0.02 * (mass - f) + 0.003 * e;
            let s = JointState {
                t: i as f64 * 0.05,
                q: [0.0; 10],
                v: [0.0; 10],
            };
            recorder.row(&s, &[0.0; 10], &e_x);
        }
        files.push(path);
    }
    let (data, out) = (dir.join("data"), dir.join("out"));
    let run = Command::new(env!("CARGO_BIN_EXE_models-gen"))
        .args(["train-bank", "--robot", "tiny", "--models"])
        .arg(&models)
        .arg("--data")
        .arg(&data)
        .arg("--out")
        .arg(&out)
        .arg("--recordings")
        .args(&files)
        .output()
        .unwrap();
    assert!(
        run.status.success(),
        "{}",
        String::from_utf8_lossy(&run.stderr)
    );
    let a = GmmFile::load(&out.join("carry_m2.gmm_a.json")).unwrap();
    assert_eq!((a.role, a.data.rows), (Role::GmmA, 150));
    assert_eq!(a.outputs, ["mass"]);
    let (files, dims) = bake_robot_bank(&out, &dir.join("tiny.rs"), None).unwrap();
    assert_eq!((files.len(), dims), (6, (2, 1)));
    std::fs::remove_dir_all(&dir).unwrap();
}
