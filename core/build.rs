//! Bakes the trained mixtures under `models/gmm/` (or `$GMLMPC_MODELS_DIR/gmm/`) into
//! `$OUT_DIR/gmm_baked.rs` for `gmm::baked`; a bad model file fails the build with one line.

fn main() {
    if let Err(e) = gmlmpc_codegen::gmm_bake::bake_for_cargo() {
        println!("cargo::error={e}");
        std::process::exit(1);
    }
}
