//! Linker scripts of the bare-metal images.
//!
//! `thumbv7em-none-eabihf`: `cortex-m-rt`'s `link.x` with `memory.x`, the STM32H743's regions.
//! With the `stm32h743` feature they are the part's; without it each region keeps its length and
//! moves to where QEMU's `mps2-an500` has RAM ([`MPS2_AN500`]), so that the image that boots
//! there has exactly the part's room. `aarch64-unknown-none`: `aarch64-rt`'s `image.ld` with
//! `virt.ld`.

use std::env;
use std::fs;
use std::path::PathBuf;

/// Where `mps2-an500` puts each region of `memory.x`: flash in its ZBT SSRAM1 (4 MB at 0, where
/// the Cortex-M7 takes its vector table), the DTCM where the part has it, at the bottom of ZBT
/// SSRAM 2&3 (4 MB at 0x2000_0000), and the AXI SRAM 1 MB above it in the same SRAM.
const MPS2_AN500: [(&str, &str); 3] = [
    ("FLASH", "0x00000000"),
    ("DTCM", "0x20000000"),
    ("RAM", "0x20100000"),
];

fn main() {
    let out = PathBuf::from(env::var_os("OUT_DIR").expect("cargo sets OUT_DIR"));
    let arch = env::var("CARGO_CFG_TARGET_ARCH").unwrap_or_default();
    let os = env::var("CARGO_CFG_TARGET_OS").unwrap_or_default();
    println!("cargo::rerun-if-changed=memory.x");
    println!("cargo::rerun-if-changed=virt.ld");
    match (arch.as_str(), os.as_str()) {
        ("arm", "none") => {
            let part = fs::read_to_string("memory.x").expect("firmware/memory.x");
            let memory = if env::var_os("CARGO_FEATURE_STM32H743").is_some() {
                part
            } else {
                relocate(&part, &MPS2_AN500)
            };
            fs::write(out.join("memory.x"), memory).expect("OUT_DIR is writable");
            println!("cargo::rustc-link-search={}", out.display());
            println!("cargo::rustc-link-arg-bins=-Tlink.x");
        }
        ("aarch64", "none") => {
            let here = env::var("CARGO_MANIFEST_DIR").expect("cargo sets CARGO_MANIFEST_DIR");
            println!("cargo::rustc-link-search={here}");
            println!("cargo::rustc-link-arg-bins=-Timage.ld");
            println!("cargo::rustc-link-arg-bins=-Tvirt.ld");
        }
        _ => {}
    }
}

/// `memory` with the `ORIGIN` of each region named in `origins` replaced, every `LENGTH` kept.
fn relocate(memory: &str, origins: &[(&str, &str)]) -> String {
    let mut moved = 0;
    let lines: Vec<String> = memory
        .lines()
        .map(|line| {
            let name = line.split_whitespace().next().unwrap_or("");
            match origins.iter().find(|(region, _)| *region == name) {
                Some((_, origin)) if line.contains("ORIGIN =") => {
                    moved += 1;
                    let (head, rest) = line.split_once("ORIGIN =").expect("checked");
                    let (_, tail) = rest.split_once(',').expect("ORIGIN = X, LENGTH = Y");
                    format!("{head}ORIGIN = {origin},{tail}")
                }
                _ => line.to_string(),
            }
        })
        .collect();
    assert_eq!(
        moved,
        origins.len(),
        "memory.x lacks a region of {origins:?}"
    );
    lines.join("\n") + "\n"
}
