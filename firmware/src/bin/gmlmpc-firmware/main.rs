//! The firmware's program: [`gmlmpc_firmware::run`] on the Cortex-M7 (`cortex_m7`), the
//! Cortex-A53 (`cortex_a53`) or the host (`host`), its lines to standard output (semihosting on
//! the targets), exit status 0 when every tick ran.
#![cfg_attr(target_os = "none", no_std)]
#![cfg_attr(target_os = "none", no_main)]

#[cfg(all(target_arch = "aarch64", target_os = "none"))]
mod cortex_a53;
#[cfg(all(target_arch = "arm", target_os = "none"))]
mod cortex_m7;
#[cfg(not(target_os = "none"))]
mod host;
#[cfg(target_os = "none")]
mod semihosting_out;

#[cfg(not(target_os = "none"))]
fn main() {
    host::main()
}
