//! Writes the recorded closed-loop run `gmlmpc-firmware` replays
//! ([`gmlmpc_tests::firmware_replay`]) to `firmware/src/replay_data.rs`, or to the path given.
//!
//! ```text
//! cargo run --release -p gmlmpc-tests --example firmware_replay [-- PATH]
//! ```

use gmlmpc_tests::firmware_replay::{PATH, Recording};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let path = std::env::args().nth(1).unwrap_or_else(|| {
        let root = concat!(env!("CARGO_MANIFEST_DIR"), "/..");
        format!("{root}/{PATH}")
    });
    let recording = Recording::new()?;
    std::fs::write(&path, recording.source())?;
    println!(
        "{path}: {} ticks, {} reference samples",
        recording.measurements.len(),
        recording.references.len()
    );
    Ok(())
}
