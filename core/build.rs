//! Bakes every robot of `models/robots/*.urdf` into `static` `Model` tables (see `src/robots.rs`)
//! and each robot's bank folder `models/gmm/<robot>/` (its mixtures, `*.json`, and its
//! `bank.toml`) into `gmm::baked::<robot>::{TASKS, SINGLES, SINGLE, PROFILE}`.
//!
//! - `GMLMPC_MODELS_DIR`: another models folder; its robots are read from `$GMLMPC_MODELS_DIR/robots/`.
//! - `GMLMPC_REQUIRED_FRAMES`: comma-separated link names every robot must have (default `ee`,
//!   the end effector the controller tracks; empty for none).
//!
//! A malformed URDF, model file or `bank.toml` fails the build with one line naming the file,
//! the element (or field, or key) and the problem.

use std::path::PathBuf;

fn main() {
    bake_robots();
    if let Err(e) = gmlmpc_codegen::gmm_bake::bake_for_cargo() {
        println!("cargo::error={e}");
    }
}

/// `models/robots/*.urdf` → `$OUT_DIR/robots.rs`.
fn bake_robots() {
    println!("cargo::rerun-if-env-changed=GMLMPC_MODELS_DIR");
    println!("cargo::rerun-if-env-changed=GMLMPC_REQUIRED_FRAMES");
    let models = match std::env::var_os("GMLMPC_MODELS_DIR") {
        Some(dir) => PathBuf::from(dir),
        None => PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../models"),
    };
    let robots = models.join("robots");
    // `core/../models` reads better in messages as `models`.
    let robots = robots.canonicalize().unwrap_or(robots);
    println!("cargo::rerun-if-changed={}", robots.display());
    let frames = std::env::var("GMLMPC_REQUIRED_FRAMES").unwrap_or_else(|_| "ee".to_string());
    let frames: Vec<&str> = frames
        .split(',')
        .map(str::trim)
        .filter(|f| !f.is_empty())
        .collect();
    let tables = match gmlmpc_codegen::robot_tables(&robots, &frames) {
        Ok(tables) => tables,
        Err(e) => {
            println!("cargo::error={e}");
            return;
        }
    };
    for file in &tables.files {
        println!("cargo::rerun-if-changed={}", file.display());
    }
    let out =
        PathBuf::from(std::env::var_os("OUT_DIR").expect("cargo sets OUT_DIR")).join("robots.rs");
    if let Err(e) = std::fs::write(&out, tables.source) {
        println!("cargo::error={}: cannot write: {e}", out.display());
    }
}
