//! The `models-gen` commands of `docs/models-gen-cli.md`, run as written (the arguments after
//! `--`), from the repository's root; `tests/tests/doc_commands.rs` checks that every
//! documented command is run somewhere.

#[path = "../../tests/src/doc_command.rs"]
#[allow(dead_code)]
mod doc_command;

use doc_command::{root, run_doc_ok};
use gmlmpc_codegen::gmm_file::{GmmFile, Role};

fn run(command: &str) {
    run_doc_ok(env!("CARGO_BIN_EXE_models-gen"), command);
}

#[test]
fn the_documented_dynamics_check_passes() {
    run(
        "cargo run --release -p gmlmpc-models-gen -- verify-dynamics --urdf models/robots/mobile_iiwa14.urdf --fixtures tests/fixtures/dynamics/mobile_iiwa14.json",
    );
}

#[test]
fn the_documented_training_writes_a_gmm_a() {
    run(
        "cargo run --release -p gmlmpc-models-gen -- train tests/fixtures/gmm/em_train.csv --filter task=0 --inputs 'ee_*,base_*' --outputs 'mass,Ixx,Iyy,Izz,Fx,Fy,Fz' --k 1..2 --select bic --holdout tests/fixtures/gmm/em_test.csv --task carry --role gmm_a --seed 1 --out target/carry_a.json",
    );
    let file = GmmFile::load(&root().join("target/carry_a.json")).unwrap();
    assert_eq!(file.role, Role::GmmA);
    assert_eq!(file.outputs.len(), 7);
}

#[test]
fn the_documented_evaluator_check_passes() {
    run(
        "cargo run --release -p gmlmpc-models-gen -- verify-gmm --fixtures tests/fixtures/gmm/eval_i_d31_K4.json",
    );
}
