//! # gmlmpc-firmware
//!
//! A firmware-style example, not a product: one full [`Controller::step`] of standard MPC on
//! [`MOBILE_PANDA`] (task errors, estimator update, the contact-free model, a BoxFDDP solve
//! over a horizon of [`H`] nodes, torque out), with the controller and its workspace in a
//! `static`, linked as a `#![no_std]`, `#![no_main]` image for `thumbv7em-none-eabihf`
//! (Cortex-M4F/M7F):
//!
//! ```text
//! cargo build --release -p gmlmpc-firmware --target thumbv7em-none-eabihf
//! size target/thumbv7em-none-eabihf/release/gmlmpc-firmware
//! ```
//!
//! No mixtures are baked into the default build, so the estimator is [`Standard`]; with baked
//! models the same code takes `GmlMpc` over `gmm::baked::TASKS`.
//!
//! Footprint of the release image (`size`, rustc 1.95, fat LTO): 369 kB of `.text` and 5 kB of
//! `.rodata` (flash), 447 kB of `.bss` for the static (19 kB of multibody data and 17 kB of
//! solver workspace per node), no `.data`. A tick needs about 70 kB of stack (the backward
//! pass's frame alone is 40 kB). Construction does not yet happen in place: `_start` reserves
//! 764 kB of stack for the temporaries of `Controller::new` before they are moved into the
//! static, which a real board could not give; a `const`-constructible workspace is the way
//! out. The image has a bare `_start` and no
//! vector table or stack set-up, so it is meant to be linked, not flashed; if anything in
//! `gmlmpc-core` pulled in `std` or `alloc`, or left a symbol unresolved, the build fails. On
//! the host the same code is an ordinary program that prints its result, so `cargo test
//! --workspace` and clippy cover it too.
#![cfg_attr(target_os = "none", no_std)]
#![cfg_attr(target_os = "none", no_main)]

use gmlmpc_core::adapt::Standard;
use gmlmpc_core::contact::PdGains;
use gmlmpc_core::controller::{
    Command, Config, ConfigError, Controller, ErrorColumns, JumpLimits, Measurement, NodeReference,
    Weights,
};
use gmlmpc_core::multibody::Data;
use gmlmpc_core::robots::{MOBILE_PANDA, MOBILE_PANDA_NV};
use nalgebra::{SVector, Vector6};

const NV: usize = MOBILE_PANDA_NV;
const NX: usize = 2 * NV;
/// Task-error columns the estimator observes: the end-effector pose error.
const EX: usize = 6;
/// The columns of the end-effector pose error (checked at compile time).
const COLUMNS: ErrorColumns<EX> = match ErrorColumns::new([0, 1, 2, 3, 4, 5]) {
    Ok(c) => c,
    Err(_) => panic!("the end-effector pose columns are in the layout"),
};
/// Horizon: 10 nodes of 20 ms.
const H: usize = 10;

/// The controller of this firmware.
type Ctrl = Controller<'static, Standard, NV, NX, EX, H>;

/// Everything the firmware keeps: the controller and a multibody workspace for the reference.
struct Firmware {
    controller: Ctrl,
    data: Data<NV>,
}

/// The controller's configuration: the Panda's effort limits, one iteration per tick from a
/// warm start.
fn config() -> Config<NV, EX> {
    Config {
        weights: Weights::default(),
        gains: PdGains {
            kp: Vector6::repeat(100.0),
            kd: Vector6::repeat(20.0),
        },
        torque_limits: Config::<NV, EX>::effort_limits(&MOBILE_PANDA),
        node_dt: 0.02,
        period: 1.0 / 150.0,
        max_iterations: 1,
        cold_iterations: 5,
        jump: JumpLimits {
            position: 0.1,
            velocity: 2.0,
        },
        columns: COLUMNS,
    }
}

/// The firmware's state, built once.
fn build() -> Result<Firmware, ConfigError> {
    let ee = MOBILE_PANDA
        .frame_index("ee")
        .ok_or(ConfigError::UnknownFrame)?;
    Ok(Firmware {
        controller: Controller::new(&MOBILE_PANDA, ee, config(), Standard)?,
        data: Data::new(),
    })
}

/// One tick at rest in the middle of the joint limits, holding that configuration.
fn tick(fw: &mut Firmware) -> Option<Command<NV>> {
    let model = &MOBILE_PANDA;
    let q = SVector::<f64, NV>::from_fn(|i, _| {
        let l = &model.joints[i].limits;
        0.5 * (l.lower + l.upper)
    });
    let ee = model.frame_index("ee")?;
    let reference = NodeReference::hold(model, &mut fw.data, ee, &q).ok()?;
    let measurement = Measurement {
        q,
        v: SVector::zeros(),
        t: 0.0,
    };
    Some(fw.controller.step(&measurement, &reference))
}

#[cfg(target_os = "none")]
mod bare_metal {
    use core::mem::MaybeUninit;

    use super::{Firmware, build, tick};

    /// The controller and its workspace: in `.bss`, not on the stack.
    static mut FIRMWARE: MaybeUninit<Firmware> = MaybeUninit::uninit();

    /// The entry point the linker keeps (and with it everything a tick needs).
    #[allow(unsafe_code)] // an unmangled entry symbol, and the one access to the static
    #[unsafe(no_mangle)]
    pub extern "C" fn _start() -> ! {
        // SAFETY: `_start` runs once, on one core, before anything else touches FIRMWARE.
        let slot = unsafe { &mut *core::ptr::addr_of_mut!(FIRMWARE) };
        if let Ok(fw) = build() {
            let fw = slot.write(fw);
            core::hint::black_box(tick(fw));
        }
        loop {
            core::hint::spin_loop();
        }
    }

    #[panic_handler]
    fn panic(_: &core::panic::PanicInfo) -> ! {
        loop {
            core::hint::spin_loop();
        }
    }
}

#[cfg(not(target_os = "none"))]
fn main() {
    let mut fw = match build() {
        Ok(fw) => Box::new(fw),
        Err(e) => {
            eprintln!("error: {e}");
            std::process::exit(1);
        }
    };
    match tick(&mut fw) {
        Some(out) => println!(
            "tau = {:?}, fault = {:?}, solver = {:?}",
            out.tau.as_slice(),
            out.status.fault,
            out.status.solver.map(|s| (s.iterations, s.cost)),
        ),
        None => {
            eprintln!("error: MOBILE_PANDA has no frame `ee`");
            std::process::exit(1);
        }
    }
}

#[cfg(all(test, not(target_os = "none")))]
mod tests {
    use super::*;

    #[test]
    fn one_tick_holds_the_arm_within_the_limits() {
        // The controller is large: build it on a thread with room for it.
        let out = std::thread::Builder::new()
            .stack_size(16 << 20)
            .spawn(|| tick(&mut Box::new(build().unwrap())).unwrap())
            .unwrap()
            .join()
            .unwrap();
        assert_eq!(out.status.fault, None);
        assert!(config().torque_limits.contains(&out.tau), "{}", out.tau);
        // Gravity acts along z: the planar base joints need no static effort, while the
        // shoulder carries the arm's weight.
        assert!(out.tau.rows(0, 3).amax() < 1.0, "{}", out.tau);
        assert!(out.tau[4].abs() > 1.0, "{}", out.tau);
    }
}
