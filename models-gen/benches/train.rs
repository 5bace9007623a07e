//! EM trainer benchmark on `em_train.csv` (5346 × 31): one fit at K = 4 and the K = 1..8 grid,
//! n_init = 1 and 3, tol 1e-3, max_iter 100 (scikit-learn anchors: TIMINGS.md part B).
//! Prints the EM iterations of each configuration so per-iteration times can be compared.

use criterion::{Criterion, criterion_group, criterion_main};
use gmlmpc_models_gen::em::data::{load, pick_specs};
use gmlmpc_models_gen::em::fit::EmSettings;
use gmlmpc_models_gen::em::grid::fit_grid;
use gmlmpc_models_gen::em::samples::Samples;
use gmlmpc_models_gen::em::scaling::{ConstantOutputs, standardise};
use std::hint::black_box;
use std::path::Path;

const TRAIN: &str = concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/../tests/fixtures/gmm/em_train.csv"
);

fn bench(c: &mut Criterion) {
    let table = load(
        Path::new(TRAIN),
        &pick_specs(&["ee_*,base_*", "mass,Ixx,Iyy,Izz,Fx,Fy,Fz"]),
        None,
    )
    .expect("fixture loads");
    let scaling =
        standardise(&table, table.dim(), ConstantOutputs::Refuse).expect("fixture standardises");
    let samples = Samples::new(&table.values, table.dim(), &scaling);
    let grid: Vec<usize> = (1..=8).collect();
    let mut group = c.benchmark_group("em_train");
    group.sample_size(10);
    for (name, ks, n_init) in [
        ("fit_k4_n_init1", vec![4], 1),
        ("grid_k1_8_n_init1", grid.clone(), 1),
        ("grid_k1_8_n_init3", grid.clone(), 3),
    ] {
        let settings = EmSettings {
            n_init,
            ..EmSettings::default()
        };
        let run = || fit_grid(&samples, &ks, &settings, &scaling, None, &|| ()).expect("fits");
        let grid = run();
        let kept: Vec<usize> = grid.iter().map(|r| r.fit.n_iter).collect();
        let all: usize = grid.iter().map(|r| r.total_iter).sum();
        println!("{name}: EM iterations, all restarts: {all}; kept restart per K: {kept:?}");
        group.bench_function(name, |b| b.iter(|| black_box(run())));
    }
    group.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
