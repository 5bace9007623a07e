//! Every EM restart of one task's GMM_A on the EM fixture, scored on the training and the
//! held-out rows next to scikit-learn's fit: what the held-out check of issue 3 asks for.
//!
//! ```sh
//! cargo run --release -p gmlmpc-models-gen --example em_restarts -- 1   # task 1, K = 3..8
//! ```
//!
//! Prints, per K, each of the 24 restarts (the `Init::Cycle` initialisations of the fixture
//! test) with its train and held-out mean log-likelihood (raw units), then how many restarts
//! reach both `train ≥ sklearn − 0.05` and `test ≥ sklearn − 0.05`.

use gmlmpc_models_gen::em::data::{RowFilter, load, pick_specs};
use gmlmpc_models_gen::em::estep::log_likelihood;
use gmlmpc_models_gen::em::fit::{EmSettings, Start, StartKind, fit_once, restart_seed};
use gmlmpc_models_gen::em::samples::Samples;
use gmlmpc_models_gen::em::scaling::{log_jacobian, scaled_reg, standardise};
use serde_json::Value;
use std::path::Path;

const DIR: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../tests/fixtures/gmm/");
const RESTARTS: usize = 24;

fn main() {
    let task = std::env::args().nth(1).unwrap_or_else(|| "1".into());
    let dir = Path::new(DIR);
    let filter = RowFilter {
        column: "task".into(),
        value: task.clone(),
    };
    let pick = pick_specs(&["ee_*,base_*", "mass,Ixx,Iyy,Izz,Fx,Fy,Fz"]);
    let train = load(&dir.join("em_train.csv"), &pick, Some(&filter)).expect("em_train.csv");
    let test = load(&dir.join("em_test.csv"), &pick, Some(&filter)).expect("em_test.csv");
    let fixture: Value = serde_json::from_str(
        &std::fs::read_to_string(dir.join("em_sklearn.json")).expect("em_sklearn.json"),
    )
    .expect("the fixture parses");
    let scaling = standardise(&train, train.dim()).expect("the rows standardise");
    let samples = Samples::new(&train.values, train.dim(), &scaling);
    let held_out = Samples::new(&test.values, test.dim(), &scaling);
    let settings = EmSettings::default();
    let reg = scaled_reg(settings.reg_covar, &scaling);
    let jacobian = log_jacobian(&scaling);
    let unit = vec![1.0; samples.d];
    let raw: Vec<f64> = scaling.scale.iter().map(|s| s * s).collect();
    for k in 3..=8 {
        let reference = &fixture["fits"][format!("task{task}_ex_a")][k - 1];
        let sk = |field: &str| reference[field].as_f64().expect("a number");
        let (sk_train, sk_test) = (sk("train_mean_loglik"), sk("test_mean_loglik"));
        println!("K = {k}: scikit-learn train {sk_train:.3}, test {sk_test:.3}");
        let mut both = 0;
        for r in 0..RESTARTS {
            let kind = settings.init.start(r);
            let start = match kind {
                StartKind::Standardised => Start::KMeans(&unit),
                StartKind::Raw => Start::KMeans(&raw),
                StartKind::Points => Start::Points,
            };
            let seed = restart_seed(settings.seed, k, r);
            let Some(fit) = fit_once(&samples, start, k, &reg, &settings, seed) else {
                println!("  restart {r:2} {kind:?}: not positive definite");
                continue;
            };
            let train_ll = fit.mean_loglik - jacobian;
            let test_ll = log_likelihood(&fit.mixture, &held_out) / held_out.n as f64 - jacobian;
            let ok = train_ll >= sk_train - 0.05 && test_ll >= sk_test - 0.05;
            both += usize::from(ok);
            println!("  restart {r:2} {kind:?}: train {train_ll:.3}, test {test_ll:.3}");
        }
        println!("  {both} of {RESTARTS} restarts reach both bounds");
    }
}
