//! Do no harm on a realistic robot: experiment 1 on the `realistic` plant profile, two seeds of
//! its draws, run as `docs/plant-profiles.md` documents it. In every run gmL-MPC's last third
//! stays within 1.1 × standardMPC's of the same seed, and no gmL-MPC run diverges. Release
//! only (`cargo test --release -p gmlmpc-sim --test realistic_checks -- --ignored`, in
//! `.ci/run`).

#[path = "../../tests/src/doc_command.rs"]
#[allow(dead_code)]
mod doc_command;

use doc_command::{root, run_doc};
use serde_json::Value;

const COMMAND: &str = "cargo run --release -p gmlmpc-sim -- experiment exp1 --plant realistic --seeds 2 --out target/experiments-realistic";

#[test]
#[ignore = "release only: 24 closed-loop runs on the realistic plant"]
fn gml_mpc_does_no_harm_on_the_realistic_plant() {
    let out = run_doc(env!("CARGO_BIN_EXE_gmlmpc-sim"), COMMAND);
    // 4: some controller (acMPC, lgmmMPC) faulted on a tick; the files are written.
    assert!(
        matches!(out.status.code(), Some(0 | 4)),
        "{COMMAND}: {out:?}"
    );
    let path = root().join("target/experiments-realistic/summary.json");
    let runs: Vec<Value> = serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap();
    let key = |r: &Value| (r["env_name"].to_string(), r["seed"].as_u64());
    let of = |controller: &'static str| runs.iter().filter(move |r| r["controller"] == controller);
    let mut checked = 0;
    for gml in of("gml") {
        let standard = of("standard").find(|s| key(s) == key(gml)).unwrap();
        let (g, s) = (
            gml["rmse_last_third"].as_f64().unwrap(),
            standard["rmse_last_third"].as_f64().unwrap(),
        );
        assert!(
            g <= 1.1 * s,
            "{:?}: gmL-MPC {g} against standardMPC {s}",
            key(gml)
        );
        assert!(gml["diverged"] == false || standard["diverged"] == true);
        checked += 1;
    }
    assert_eq!(checked, 3 * 2);
}
