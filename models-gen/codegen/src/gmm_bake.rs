//! Baking: every mixture file of a bank folder becomes `static` data (the source written here
//! is `include!`d by `gmlmpc_core::gmm::baked`): each robot of [`ROBOT_BANKS`] has its folder
//! `gmm/<robot>/`, baked into the module `baked::<robot>` together with the run-time profile
//! of the folder's `bank.toml` ([`crate::bank_toml`]) as `PROFILE`.
//!
//! Each task needs one `gmm_a` and one `gmm_b` file (paired by `task`); `single` files (the
//! lgmmMPC mixtures) are one per `task` (`all` for the all-task one, or a task's name for one
//! trained on that task only). All files share the e_x dimension (`EX_DIM`) and the GMM_A output
//! dimension (`A_DIM`); 24 and 7 when there are no files. Tasks are emitted in name order.

use crate::bank_toml::{BANK_FILE, BankToml};
use crate::gmm_factor::{FactorisedGmm, FactorisedGmr, FieldError};
use crate::gmm_file::{Factorised, GmmFile, ModelError, Role};
use std::collections::BTreeMap;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

/// The environment variable pointing the build at another models folder (mixtures in its `gmm/`).
pub const MODELS_DIR_ENV: &str = "GMLMPC_MODELS_DIR";

/// The name of the generated file in the output folder.
pub const BAKED_FILE: &str = "gmm_baked.rs";

/// The robots with a bank (a folder of `gmm/` with its `bank.toml`, and a module of
/// `gmlmpc_core::gmm::baked`), each baked into `gmm_baked_<robot>.rs`. The first bank's sizes
/// are every bank's.
pub const ROBOT_BANKS: [&str; 2] = ["mobile_iiwa14", "mobile_panda"];

/// `EX_DIM` and `A_DIM` of a build without mixture files (the paper's 24 task errors and 7
/// environment parameters).
pub const DEFAULT_DIMS: (usize, usize) = (24, 7);

/// Core's build script: bakes each `gmm/<robot>` of [`ROBOT_BANKS`] under
/// `$GMLMPC_MODELS_DIR` (default `<crate>/../models`) into `$OUT_DIR/gmm_baked_<robot>.rs`
/// ([`bake_robot_bank`]), and tells cargo what to watch.
pub fn bake_for_cargo() -> Result<(), ModelError> {
    println!("cargo::rerun-if-env-changed={MODELS_DIR_ENV}");
    let models = match std::env::var_os(MODELS_DIR_ENV) {
        Some(dir) => PathBuf::from(dir),
        None => PathBuf::from(std::env::var_os("CARGO_MANIFEST_DIR").unwrap_or_default())
            .join("../models"),
    };
    let out = PathBuf::from(std::env::var_os("OUT_DIR").unwrap_or_default());
    let mut dims = None;
    for robot in ROBOT_BANKS {
        let dir = models.join("gmm").join(robot);
        println!("cargo::rerun-if-changed={}", dir.display());
        let file = out.join(format!("gmm_baked_{robot}.rs"));
        let (files, bank_dims) = bake_robot_bank(&dir, &file, dims)?;
        dims.get_or_insert(bank_dims);
        for model in files {
            println!("cargo::rerun-if-changed={}", model.display());
        }
    }
    Ok(())
}

/// Bakes a robot's bank folder `dir` into the source file `out`: its mixtures
/// ([`bake_bank`]) and the `PROFILE` of its `bank.toml`, which it must have. Returns the
/// files read (the description last) and the bank's `(EX_DIM, A_DIM)`.
pub fn bake_robot_bank(
    dir: &Path,
    out: &Path,
    dims: Option<(usize, usize)>,
) -> Result<(Vec<PathBuf>, (usize, usize)), ModelError> {
    let toml = dir.join(BANK_FILE);
    let bank = BankToml::load(&toml)?;
    let files = model_files(dir)?;
    let (mut source, dims) = bake_source(&files, dims)?;
    let profile = bank
        .profile_source(dims.0)
        .map_err(|(key, message)| ModelError {
            file: toml.display().to_string(),
            error: FieldError::new(key, message),
        })?;
    source.push_str(&profile);
    write(out, &source)?;
    let mut read = files;
    read.push(toml);
    Ok((read, dims))
}

fn write(out: &Path, source: &str) -> Result<(), ModelError> {
    std::fs::write(out, source).map_err(|e| ModelError {
        file: out.display().to_string(),
        error: FieldError::new("(file)", e.to_string()),
    })
}

/// Bakes every `*.json` in `gmm_dir` (none when it does not exist) into `out_dir/gmm_baked.rs`;
/// returns the files read.
pub fn bake_mixtures(gmm_dir: &Path, out_dir: &Path) -> Result<Vec<PathBuf>, ModelError> {
    bake_bank(gmm_dir, &out_dir.join(BAKED_FILE), None).map(|(files, _)| files)
}

/// Bakes every `*.json` in `gmm_dir` (none when it does not exist) into the source file `out`;
/// returns the files read and the bank's `(EX_DIM, A_DIM)`. With `dims` (a robot bank's,
/// the top-level bank's sizes) the bank must have those sizes, and has them when empty, so
/// that every bank is of one type.
pub fn bake_bank(
    gmm_dir: &Path,
    out: &Path,
    dims: Option<(usize, usize)>,
) -> Result<(Vec<PathBuf>, (usize, usize)), ModelError> {
    let files = model_files(gmm_dir)?;
    let (source, dims) = bake_source(&files, dims)?;
    write(out, &source)?;
    Ok((files, dims))
}

fn model_files(gmm_dir: &Path) -> Result<Vec<PathBuf>, ModelError> {
    if !gmm_dir.exists() {
        return Ok(Vec::new());
    }
    let entries = std::fs::read_dir(gmm_dir).map_err(|e| ModelError {
        file: gmm_dir.display().to_string(),
        error: FieldError::new("(folder)", e.to_string()),
    })?;
    let mut files: Vec<PathBuf> = entries
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.extension().is_some_and(|x| x == "json"))
        .collect();
    files.sort();
    Ok(files)
}

struct Loaded {
    path: String,
    file: GmmFile,
    factorised: Factorised,
}

/// The generated source for the given model files and its `(EX_DIM, A_DIM)`; `dims` as in
/// [`bake_bank`].
pub fn bake_source(
    files: &[PathBuf],
    dims: Option<(usize, usize)>,
) -> Result<(String, (usize, usize)), ModelError> {
    let mut loaded = Vec::new();
    for path in files {
        let file = GmmFile::load(path)?;
        let path = path.display().to_string();
        let factorised = file.factorise().map_err(|error| ModelError {
            file: path.clone(),
            error,
        })?;
        loaded.push(Loaded {
            path,
            file,
            factorised,
        });
    }
    let dims = match (check_dims(&loaded)?, dims) {
        (_, Some(required)) if loaded.is_empty() => required,
        (found, Some(required)) if found != required => {
            return Err(ModelError {
                file: loaded[0].path.clone(),
                error: FieldError::new(
                    "inputs",
                    format!(
                        "(EX_DIM, A_DIM) = {found:?} differ from the top-level bank's {required:?}"
                    ),
                ),
            });
        }
        (found, _) => found,
    };

    let mut tasks: BTreeMap<&str, [Option<&Loaded>; 2]> = BTreeMap::new();
    let mut singles: BTreeMap<&str, &Loaded> = BTreeMap::new();
    for l in &loaded {
        let fail = |field: &str, message: String| {
            Err(ModelError {
                file: l.path.clone(),
                error: FieldError::new(field, message),
            })
        };
        let slot = match l.file.role {
            Role::GmmA => 0,
            Role::GmmB => 1,
            Role::Single => {
                if let Some(other) = singles.insert(l.file.task.as_str(), l) {
                    return fail(
                        "role",
                        format!(
                            "a second `single` mixture of {:?} (the first is {})",
                            l.file.task, other.path
                        ),
                    );
                }
                continue;
            }
        };
        let entry = &mut tasks.entry(l.file.task.as_str()).or_default()[slot];
        if let Some(other) = entry.replace(l) {
            return fail(
                "task",
                format!(
                    "{:?} has a second {:?} mixture (the first is {})",
                    l.file.task, l.file.role, other.path
                ),
            );
        }
    }

    let mut src = String::new();
    let (ex, a) = dims;
    writeln!(
        src,
        "// Generated by gmlmpc-codegen from {} model file(s); do not edit.",
        loaded.len()
    )
    .ok();
    writeln!(
        src,
        "/// Dimension of the task error e_x that every baked mixture is over."
    )
    .ok();
    writeln!(src, "pub const EX_DIM: usize = {ex};").ok();
    writeln!(
        src,
        "/// Number of environment parameters a that every GMM_A predicts."
    )
    .ok();
    writeln!(src, "pub const A_DIM: usize = {a};").ok();
    let mut bank = String::new();
    for (n, (task, [gmm_a, gmm_b])) in tasks.iter().enumerate() {
        let (Some(gmm_a), Some(gmm_b)) = (gmm_a, gmm_b) else {
            let present = gmm_a.or(*gmm_b).map(|l| l.path.clone()).unwrap_or_default();
            let missing = if gmm_a.is_none() { "gmm_a" } else { "gmm_b" };
            return Err(ModelError {
                file: present,
                error: FieldError::new("task", format!("{task:?} has no {missing} mixture")),
            });
        };
        if gmm_a.file.known != gmm_b.file.known {
            return Err(ModelError {
                file: gmm_a.path.clone(),
                error: FieldError::new(
                    "known",
                    format!("differs from the gmm_b file {}", gmm_b.path),
                ),
            });
        }
        emit(&mut src, &format!("TASK_{n}_GMM_A"), gmm_a);
        emit(&mut src, &format!("TASK_{n}_GMM_B"), gmm_b);
        let k = gmm_b.file.known;
        writeln!(
            bank,
            "    gmlmpc_core::gmm::baked::TaskModels {{ task: {task:?}, gmm_a: &TASK_{n}_GMM_A, gmm_b: &TASK_{n}_GMM_B, known: gmlmpc_core::gmm::baked::KnownEnvironment {{ damping: {:?}, stiffness: {:?} }} }},",
            k.damping, k.stiffness
        )
        .ok();
    }
    writeln!(
        src,
        "/// The known tasks' models in task-name order, the bank eq. (6) scores."
    )
    .ok();
    writeln!(
        src,
        "pub static TASKS: &[gmlmpc_core::gmm::baked::TaskModels<EX_DIM, A_DIM>] = &[\n{bank}];"
    )
    .ok();
    // The mixtures' own statics first, so that the doc lines below document the banks.
    let mut list = String::new();
    for (n, (task, l)) in singles.iter().enumerate() {
        emit(&mut src, &format!("SINGLE_{n}_GMM"), l);
        writeln!(
            list,
            "    gmlmpc_core::gmm::baked::SingleModel {{ task: {task:?}, regression: &SINGLE_{n}_GMM }},"
        )
        .ok();
    }
    writeln!(
        src,
        "/// The single mixtures of the lgmmMPC baseline in task-name order (`all`, or the task \
         each was trained on)."
    )
    .ok();
    writeln!(
        src,
        "pub static SINGLES: &[gmlmpc_core::gmm::baked::SingleModel<EX_DIM, A_DIM>] = &[\n{list}];"
    )
    .ok();
    writeln!(
        src,
        "/// The all-task mixture of the lgmmMPC baseline (the single `all`, else the first), when baked."
    )
    .ok();
    let all = singles
        .keys()
        .position(|t| *t == "all")
        .or((!singles.is_empty()).then_some(0));
    let value = match all {
        Some(n) => format!("Some(&SINGLE_{n}_GMM)"),
        None => "None".into(),
    };
    writeln!(src, "pub static SINGLE: Option<&'static dyn gmlmpc_core::gmm::Regression<EX_DIM, A_DIM>> = {value};").ok();
    Ok((src, dims))
}

/// The shared (EX_DIM, A_DIM), checking every file against the first: the same inputs, and
/// the same outputs among the `gmm_a` files and among the `single` files (a bank's GMM_A may
/// predict the residuals `r_mass …` of a held estimate while the singles predict `mass …`,
/// a residual recipe of `bank.toml`), all of one count.
fn check_dims(loaded: &[Loaded]) -> Result<(usize, usize), ModelError> {
    let Some(first) = loaded.first() else {
        return Ok(DEFAULT_DIMS);
    };
    let reference_inputs = &first.file.inputs;
    let mut outputs: [Option<&Vec<String>>; 2] = [None, None];
    for l in loaded {
        let fail = |field: &str, message: String| {
            Err(ModelError {
                file: l.path.clone(),
                error: FieldError::new(field, message),
            })
        };
        if l.file.inputs != *reference_inputs {
            return fail(
                "inputs",
                format!(
                    "differ from those of {} ({} vs {} columns)",
                    first.path,
                    l.file.inputs.len(),
                    reference_inputs.len()
                ),
            );
        }
        let (slot, role) = match l.file.role {
            Role::GmmB => continue,
            Role::GmmA => (0, "gmm_a"),
            Role::Single => (1, "single"),
        };
        let count = outputs.iter().flatten().next().map(|o| o.len());
        match (outputs[slot], count) {
            (Some(o), _) if *o != l.file.outputs => {
                return fail(
                    "outputs",
                    format!(
                        "differ from the other {role} files' ({} vs {} columns)",
                        l.file.outputs.len(),
                        o.len()
                    ),
                );
            }
            (None, Some(n)) if n != l.file.outputs.len() => {
                return fail(
                    "outputs",
                    format!("{} columns, the other files {n}", l.file.outputs.len()),
                );
            }
            _ => outputs[slot] = Some(&l.file.outputs),
        }
    }
    Ok((
        reference_inputs.len(),
        outputs
            .iter()
            .flatten()
            .next()
            .map_or(DEFAULT_DIMS.1, |o| o.len()),
    ))
}

fn emit(src: &mut String, name: &str, l: &Loaded) {
    let k = l.file.k;
    writeln!(
        src,
        "/// {:?} {:?} from `{}`.",
        l.file.task, l.file.role, l.path
    )
    .ok();
    match &l.factorised {
        Factorised::Mixture(g) => {
            writeln!(src, "static {name}: gmlmpc_core::gmm::Gmm<EX_DIM, {k}> = match gmlmpc_core::gmm::Gmm::new({}) {{", gmm_parts(g)).ok();
        }
        Factorised::Regression(r) => {
            writeln!(src, "static {name}: gmlmpc_core::gmm::Gmr<EX_DIM, A_DIM, {k}> = match gmlmpc_core::gmm::Gmr::new({}) {{", gmr_parts(r)).ok();
        }
    }
    writeln!(
        src,
        "    Ok(m) => m,\n    Err(_) => panic!(\"invalid baked mixture from {}\"),\n}};",
        l.path.escape_default()
    )
    .ok();
}

/// `gmlmpc_core::gmm::GmmParts { … }` for a factorised mixture.
pub fn gmm_parts(g: &FactorisedGmm) -> String {
    let d = g.dim;
    format!(
        "gmlmpc_core::gmm::GmmParts {{\n    log_weights: {},\n    log_norms: {},\n    means: {},\n    chol_columns: {},\n    inv_diag: {},\n    offset: {},\n    inv_scale: {},\n}}",
        array(&g.log_weights),
        array(&g.log_norms),
        nested(&g.means, &[d]),
        nested(&g.chol_columns, &[d, d]),
        nested(&g.inv_diag, &[d]),
        array(&g.offset),
        array(&g.inv_scale),
    )
}

/// `gmlmpc_core::gmm::GmrParts { … }` for a factorised regression.
pub fn gmr_parts(r: &FactorisedGmr) -> String {
    let (q, p) = (r.input.dim, r.out_dim);
    format!(
        "gmlmpc_core::gmm::GmrParts {{\n    input: {},\n    out_means: {},\n    cross: {},\n    cond_cov: {},\n    out_offset: {},\n    out_scale: {},\n}}",
        gmm_parts(&r.input),
        nested(&r.out_means, &[p]),
        nested(&r.cross, &[q, p]),
        nested(&r.cond_cov, &[p, p]),
        array(&r.out_offset),
        array(&r.out_scale),
    )
}

/// `[a, b, …]` with every float in its shortest round-trip form (a valid Rust literal).
fn array(values: &[f64]) -> String {
    let items: Vec<String> = values.iter().map(|v| format!("{v:?}")).collect();
    format!("[{}]", items.join(", "))
}

/// `values` as nested arrays: `[outer][shape[0]]…[shape[n−1]]`, with `shape` the inner sizes.
fn nested(values: &[f64], shape: &[usize]) -> String {
    match shape.split_first() {
        None => array(values),
        Some((_, rest)) => {
            let chunk: usize = shape.iter().product();
            let items: Vec<String> = values
                .chunks(chunk.max(1))
                .map(|c| nested(c, rest))
                .collect();
            format!("[{}]", items.join(",\n"))
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::gmm_file::Scaling;
    use crate::gmm_file::tests::example;

    /// A fresh temporary folder holding the given files.
    fn folder(name: &str, files: &[(&str, String)]) -> PathBuf {
        let dir = std::env::temp_dir().join(format!("gmlmpc-bake-{name}-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir).unwrap();
        for (file, text) in files {
            std::fs::write(dir.join(file), text).unwrap();
        }
        dir
    }

    fn json(f: &GmmFile) -> String {
        serde_json::to_string(f).unwrap()
    }

    /// Bakes the files and returns the error's file name (last component) and field.
    fn error(name: &str, files: &[(&str, String)]) -> (String, String) {
        let dir = folder(name, files);
        let e = bake_mixtures(&dir, &dir).unwrap_err();
        std::fs::remove_dir_all(&dir).unwrap();
        assert!(!e.to_string().contains('\n'), "one line: {e}");
        let file = Path::new(&e.file)
            .file_name()
            .unwrap()
            .to_string_lossy()
            .into_owned();
        (file, e.error.field)
    }

    #[test]
    fn a_missing_folder_bakes_an_empty_bank() {
        let dir = folder("empty", &[]);
        assert!(bake_mixtures(&dir.join("none"), &dir).unwrap().is_empty());
        let src = std::fs::read_to_string(dir.join(BAKED_FILE)).unwrap();
        assert!(
            src.contains("pub const EX_DIM: usize = 24;")
                && src.contains("pub const A_DIM: usize = 7;")
        );
        assert!(src.contains("TaskModels<EX_DIM, A_DIM>] = &[\n];") && src.contains("= None;"));
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn a_robot_bank_has_the_top_level_sizes() {
        let dir = folder("robot", &[("b.json", json(&example(Role::GmmB)))]);
        let out = dir.join("robot.rs");
        let (files, dims) = bake_bank(&dir.join("none"), &out, Some((18, 7))).unwrap();
        assert!(files.is_empty());
        assert_eq!(dims, (18, 7));
        let src = std::fs::read_to_string(&out).unwrap();
        assert!(src.contains("pub const EX_DIM: usize = 18;") && src.contains("= &[\n];"));
        std::fs::write(dir.join("a.json"), json(&example(Role::GmmA))).unwrap();
        let e = bake_bank(&dir, &out, Some((18, 7))).unwrap_err();
        assert_eq!(e.error.field, "inputs");
        assert!(
            e.to_string()
                .contains("(2, 1) differ from the top-level bank's (18, 7)")
        );
        assert_eq!(bake_bank(&dir, &out, Some((2, 1))).unwrap().1, (2, 1));
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn a_robot_bank_needs_its_description_and_bakes_its_profile() {
        let dir = folder("profile", &[("b.json", json(&example(Role::GmmB)))]);
        let out = dir.join("robot.rs");
        let e = bake_robot_bank(&dir, &out, None).unwrap_err();
        assert!(
            e.file.ends_with(BANK_FILE) && !e.to_string().contains('\n'),
            "{e}"
        );
        let panda = std::fs::read_to_string(concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/../../models/gmm/mobile_panda/bank.toml"
        ))
        .unwrap();
        std::fs::write(dir.join(BANK_FILE), &panda).unwrap();
        // The Panda's profile is over 18 columns, the example mixtures over 2.
        std::fs::remove_file(dir.join("b.json")).unwrap();
        std::fs::write(dir.join("a.json"), json(&example(Role::GmmA))).unwrap();
        std::fs::write(dir.join("b.json"), json(&example(Role::GmmB))).unwrap();
        let e = bake_robot_bank(&dir, &out, None).unwrap_err();
        assert_eq!(e.error.field, "profile.columns");
        let two = panda.replace(
            "columns = [0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15, 16, 17]",
            "columns = [0, 1]",
        );
        std::fs::write(dir.join(BANK_FILE), two).unwrap();
        let (files, dims) = bake_robot_bank(&dir, &out, None).unwrap();
        assert_eq!((files.len(), dims), (3, (2, 1)));
        let src = std::fs::read_to_string(&out).unwrap();
        assert!(
            src.contains("pub const PROFILE: gmlmpc_core::gmm::baked::BankProfile<EX_DIM, A_DIM>")
        );
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn a_task_bakes_both_mixtures_with_its_own_k() {
        let mut b = example(Role::GmmB);
        b.k = 1;
        b.weights = vec![1.0];
        b.means.truncate(1);
        b.covariances.truncate(1);
        let dir = folder(
            "task",
            &[
                ("a.json", json(&example(Role::GmmA))),
                ("b.json", json(&b)),
                ("readme.md", "x".into()),
            ],
        );
        assert_eq!(bake_mixtures(&dir, &dir).unwrap().len(), 2);
        let src = std::fs::read_to_string(dir.join(BAKED_FILE)).unwrap();
        assert!(
            src.contains("pub const EX_DIM: usize = 2;")
                && src.contains("pub const A_DIM: usize = 1;")
        );
        assert!(src.contains("static TASK_0_GMM_A: gmlmpc_core::gmm::Gmr<EX_DIM, A_DIM, 2>"));
        assert!(src.contains("static TASK_0_GMM_B: gmlmpc_core::gmm::Gmm<EX_DIM, 1>"));
        assert!(src.contains("task: \"carry\"") && src.contains("damping: 3.0, stiffness: 0.0"));
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn single_mixtures_are_baked_one_per_task_with_all_as_the_default() {
        let single = |task: &str| {
            let mut s = example(Role::GmmA);
            s.role = Role::Single;
            s.task = task.into();
            json(&s)
        };
        let dir = folder(
            "singles_per_task",
            &[
                ("a.json", json(&example(Role::GmmA))),
                ("b.json", json(&example(Role::GmmB))),
                ("s_push.json", single("push")),
                ("s_all.json", single("all")),
            ],
        );
        bake_mixtures(&dir, &dir).unwrap();
        let src = std::fs::read_to_string(dir.join(BAKED_FILE)).unwrap();
        assert!(src.contains("SingleModel { task: \"all\", regression: &SINGLE_0_GMM }"));
        assert!(src.contains("SingleModel { task: \"push\", regression: &SINGLE_1_GMM }"));
        assert!(src.contains("= Some(&SINGLE_0_GMM);"));
        std::fs::remove_dir_all(&dir).unwrap();
    }

    /// A bank's GMM_A over residuals (`r_mass`) beside a single over the environment (`mass`)
    /// bakes: the outputs are compared within each role.
    #[test]
    fn residual_gmm_a_files_bake_beside_singles_over_the_environment() {
        let mut a = example(Role::GmmA);
        a.outputs = vec!["r_mass".into()];
        a.columns[2] = "r_mass".into();
        let mut single = example(Role::GmmA);
        single.role = Role::Single;
        single.task = "all".into();
        let dir = folder(
            "residual",
            &[
                ("a.json", json(&a)),
                ("b.json", json(&example(Role::GmmB))),
                ("s.json", json(&single)),
            ],
        );
        assert_eq!(bake_mixtures(&dir, &dir).unwrap().len(), 3);
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn every_bad_set_of_files_names_file_and_field() {
        let a = || example(Role::GmmA);
        let b = || example(Role::GmmB);
        assert_eq!(
            error("no-b", &[("a.json", json(&a()))]),
            ("a.json".into(), "task".into())
        );
        assert_eq!(
            error(
                "dup",
                &[
                    ("a.json", json(&a())),
                    ("a2.json", json(&a())),
                    ("b.json", json(&b()))
                ]
            ),
            ("a2.json".into(), "task".into())
        );
        let mut single = a();
        single.role = Role::Single;
        assert_eq!(
            error(
                "singles",
                &[
                    ("a.json", json(&a())),
                    ("b.json", json(&b())),
                    ("s1.json", json(&single)),
                    ("s2.json", json(&single))
                ]
            ),
            ("s2.json".into(), "role".into())
        );
        let mut known = b();
        known.known.damping = 4.0;
        assert_eq!(
            error("known", &[("a.json", json(&a())), ("b.json", json(&known))]),
            ("a.json".into(), "known".into())
        );
        let mut narrow = b();
        narrow.columns.pop();
        narrow.inputs.pop();
        narrow.scaling = Scaling {
            offset: vec![0.0],
            scale: vec![1.0],
        };
        narrow.means = vec![vec![0.0], vec![1.0]];
        narrow.covariances = vec![vec![vec![1.0]], vec![vec![2.0]]];
        assert_eq!(
            error("dims", &[("a.json", json(&a())), ("b.json", json(&narrow))]),
            ("b.json".into(), "inputs".into())
        );
        let mut other = a();
        other.task = "push".into();
        other.outputs = vec!["Fx".into()];
        other.columns[2] = "Fx".into();
        assert_eq!(
            error(
                "outputs",
                &[("a.json", json(&a())), ("p.json", json(&other))]
            ),
            ("p.json".into(), "outputs".into())
        );
        let mut not_pd = b();
        not_pd.covariances[1][1][1] = -3.0;
        assert_eq!(
            error("pd", &[("a.json", json(&a())), ("b.json", json(&not_pd))]),
            ("b.json".into(), "covariances[1]".into())
        );
        assert_eq!(
            error("json", &[("a.json", "{ \"format\": ".into())]),
            ("a.json".into(), "(json)".into())
        );
    }
}
