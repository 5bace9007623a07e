//! # gmlmpc-firmware
//!
//! A link check, not a product: forward kinematics, the end-effector placement and RNEA of
//! [`MOBILE_PANDA`] at a fixed state, linked as a `#![no_std]`, `#![no_main]` image for
//! `thumbv7em-none-eabihf` (Cortex-M4F/M7F):
//!
//! ```text
//! cargo build -p gmlmpc-firmware --target thumbv7em-none-eabihf
//! ```
//!
//! If anything in `gmlmpc-core` pulled in `std` or `alloc`, or left a symbol unresolved, that
//! build fails. The image has a bare `_start` and no vector table or stack set-up, so it is
//! meant to be linked, not flashed. On the host the same code is an ordinary program that prints
//! its results, so `cargo test --workspace` and clippy cover it too.
#![cfg_attr(target_os = "none", no_std)]
#![cfg_attr(target_os = "none", no_main)]

use gmlmpc_core::algorithms::{forward_kinematics, frame_placement, rnea};
use gmlmpc_core::multibody::Data;
use gmlmpc_core::robots::{MOBILE_PANDA, MOBILE_PANDA_NV};
use nalgebra::SVector;

const NV: usize = MOBILE_PANDA_NV;

/// What the check computes: the world position of frame `ee` and the joint torques.
#[derive(Clone, Copy, Debug, PartialEq)]
struct Output {
    ee_translation: [f64; 3],
    tau: [f64; NV],
}

/// FK, frame placement and RNEA at a fixed state: every joint at the middle of its limits,
/// 0.1 rad/s (or m/s) everywhere, no acceleration.
fn evaluate(data: &mut Data<NV>) -> Option<Output> {
    let model = &MOBILE_PANDA;
    let q = SVector::<f64, NV>::from_fn(|i, _| {
        let l = &model.joints[i].limits;
        0.5 * (l.lower + l.upper)
    });
    let v = SVector::<f64, NV>::repeat(0.1);
    let a = SVector::<f64, NV>::zeros();
    forward_kinematics(model, data, &q);
    let ee = frame_placement(model, data, model.frame_index("ee")?).ok()?;
    let t = ee.translation;
    let tau = rnea(model, data, &q, &v, &a);
    Some(Output {
        ee_translation: [t[0], t[1], t[2]],
        tau: core::array::from_fn(|i| tau[i]),
    })
}

#[cfg(target_os = "none")]
mod bare_metal {
    use super::{Data, NV, evaluate};

    /// The entry point the linker keeps (and with it everything `evaluate` needs).
    #[allow(unsafe_code)] // an entry symbol must be unmangled; nothing else is unsafe
    #[unsafe(no_mangle)]
    pub extern "C" fn _start() -> ! {
        let mut data = Data::<NV>::new();
        core::hint::black_box(evaluate(&mut data));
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
    let mut data = Box::new(Data::<NV>::new());
    match evaluate(&mut data) {
        Some(out) => println!("ee at {:?} m, tau = {:?}", out.ee_translation, out.tau),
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
    fn base_joints_need_no_static_effort() {
        let out = evaluate(&mut Box::new(Data::new())).unwrap();
        assert!(out.tau.iter().all(|t| t.is_finite()));
        // Gravity acts along z: the planar base joints hold it with no effort, so their torques
        // are the (small) velocity terms only, while the shoulder carries the arm's weight.
        assert!(out.tau[..3].iter().all(|t| t.abs() < 1.0), "{:?}", out.tau);
        assert!(out.tau[4].abs() > 1.0, "{:?}", out.tau);
        // The flange is above the base top (0.35 m) and within the arm's reach of the base.
        assert!(out.ee_translation[2] > 0.35 && out.ee_translation[2] < 0.35 + 1.2);
    }
}
