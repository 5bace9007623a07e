//! # gmlmpc-firmware
//!
//! A firmware-style example, not a product: one full [`Controller::step`] of gmL-MPC on
//! [`MOBILE_PANDA`] with the baked mixtures (task errors, the gmL-MPC estimator scoring every
//! task of the bank, the contact model of its estimate, a BoxFDDP solve over a horizon of [`H`]
//! nodes, torque out), linked as a `#![no_std]`, `#![no_main]` image for `thumbv7em-none-eabihf`
//! (Cortex-M4F/M7F):
//!
//! ```text
//! cargo build --release -p gmlmpc-firmware --target thumbv7em-none-eabihf
//! size target/thumbv7em-none-eabihf/release/gmlmpc-firmware
//! ```
//!
//! **In place.** The controller and its workspace are a `static`, initialised at compile time
//! by the `const` [`Controller::blank`] and configured in place by [`Controller::configure`]
//! (the path [`Controller::new`] takes too), so nothing of the controller's size is ever on the
//! stack.
//!
//! **The models.** The estimator scores [`BANK`], the bank `gmlmpc-core` baked from
//! `models/gmm/` (`gmm::baked::TASKS`: carry, five push and sixteen door task models over all
//! 18 e_x columns). Those mixtures were trained on closed-loop data of the mobile **iiwa14**
//! (`sim`'s robot), not of the Panda: the e_x columns (end-effector pose and twist errors, base
//! errors) mean the same on both robots, so the estimator runs, but its likelihoods and
//! predictions are the iiwa14's. Its GMM_A predict residuals of a held estimate, so eq. (8)
//! runs as the integral of [`GmlMpcConfig::RESIDUAL`]. Switching to a bank trained on the
//! Panda is the one line that defines [`BANK`] (and [`EX`], [`DA`] if its sizes differ) and
//! [`GmlMpcConfig::DEFAULT`] in [`configure`].
//!
//! **Footprint** of the release image (`llvm-size -A`, rustc 1.95, fat LTO, `opt-level = 3`):
//!
//! | section | bytes | holds | in |
//! |---|---:|---|---|
//! | `.text` | 426 350 | the code (the mixture evaluations inlined per size: +89 kB) | flash |
//! | `.rodata` | 960 144 | mostly the baked bank: 22 task models' GMM_A and GMM_B over 18 dimensions | flash |
//! | `.data` | 454 776 | the `static` (controller, estimator, workspaces: 19 kB of multibody data and 17 kB of solver workspace per node) | RAM, its initial image in flash |
//! | `.bss` | 0 | | |
//!
//! So 1.84 MB of flash and 455 kB of RAM besides the stack. The static is in `.data`, not
//! `.bss`, because the blank controller is not all zero bytes (it holds the model's address
//! in every node, identity rotations, the solver settings): the start-up code a board's runtime
//! provides copies its image from flash. (Built at run time by value into an uninitialised
//! static, as before, it was `.bss`, but `_start` then needed 764 kB of stack.)
//!
//! **Stack.** Configuring and one tick need about 57 kB on `thumbv7em-none-eabihf`: the
//! deepest chain of direct calls from `_start` in the release image is `_start` (6.4 kB: the
//! measurement, reference and command it holds), `Solver::solve_with` (10.6 kB),
//! `backward_pass` (40.1 kB), then the box QP and a matrix product, 57 664 bytes in all
//! (`scripts/firmware-stack ELF`: frames from the prologues of `llvm-objdump -d`, calls from
//! its `bl`s, no recursion). The configuration, not inlined, reaches 13.8 kB below `_start`
//! (the estimator it builds and moves into the static); the estimator's update, whose calls
//! into the `dyn` mixtures go through a pointer, 2.2 kB with its direct calls, plus at most
//! 1.7 kB for a mixture's log-density. On the host (x86-64, release) the same configuration
//! and tick pass on a thread of 55 948 bytes and overflow at 55 696 (bisection with
//! `gmlmpc-firmware BYTES`).
//!
//! The image has a bare `_start` and no vector table or stack set-up, so it is meant to be
//! linked, not flashed; if anything in `gmlmpc-core` pulled in `std` or `alloc`, or left a
//! symbol unresolved, the build fails. On the host the same code is an ordinary program that
//! prints its result (with a stack size in bytes as argument it runs the configuration and
//! the tick on a thread of that stack, the measurement above), so `cargo test --workspace` and
//! clippy cover it too.
#![cfg_attr(target_os = "none", no_std)]
#![cfg_attr(target_os = "none", no_main)]

use core::fmt;

use gmlmpc_core::adapt::{Error as EstimatorError, GmlMpc, GmlMpcConfig};
use gmlmpc_core::contact::PdGains;
use gmlmpc_core::controller::{
    Command, Config, ConfigError, Controller, E_X_LEN, ErrorColumns, JumpLimits, Measurement,
    NodeReference, Weights,
};
use gmlmpc_core::gmm::baked::{self, TaskModels};
use gmlmpc_core::multibody::Data;
use gmlmpc_core::robots::{MOBILE_PANDA, MOBILE_PANDA_NV};
use nalgebra::{SVector, Vector6};

const NV: usize = MOBILE_PANDA_NV;
const NX: usize = 2 * NV;
/// Task-error columns of the bank's mixtures.
const EX: usize = baked::EX_DIM;
/// GMR outputs of the bank's GMM_A (`a = [m, I, f_s]`).
const DA: usize = baked::A_DIM;
/// The task models gmL-MPC scores: the bank baked into `gmlmpc-core` (the one line to change
/// for another bank over the same columns).
static BANK: &[TaskModels<EX, DA>] = baked::TASKS;
/// The columns of the bank: the whole e_x layout in order (it does not compile unless
/// `EX == E_X_LEN`).
const COLUMNS: ErrorColumns<EX> = ErrorColumns::<E_X_LEN>::ALL;
/// Length of the eq. (6) window: 0.2 s at 150 Hz.
const WINDOW: usize = 30;
/// Horizon: 10 nodes of 20 ms.
const H: usize = 10;

/// The estimator of this firmware: gmL-MPC over [`BANK`].
type Estimator = GmlMpc<'static, TaskModels<EX, DA>, EX, DA, WINDOW>;

/// The controller of this firmware.
type Ctrl = Controller<'static, Estimator, NV, NX, EX, H>;

/// Everything the firmware keeps: the controller and a multibody workspace for the reference.
struct Firmware {
    controller: Ctrl,
    data: Data<NV>,
}

impl Firmware {
    /// Blank, as the `static` starts.
    const BLANK: Firmware = Firmware {
        controller: Controller::blank(&MOBILE_PANDA),
        data: Data::new(),
    };
}

/// Why the firmware could not configure its controller.
#[derive(Clone, Copy, Debug)]
enum SetupError {
    /// The robot has no `ee` frame.
    NoEndEffector,
    /// The estimator refused its bank or settings (an empty bank: no baked models).
    Estimator(EstimatorError),
    /// The controller refused its configuration.
    Controller(ConfigError),
}

impl fmt::Display for SetupError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            SetupError::NoEndEffector => f.write_str("MOBILE_PANDA has no frame `ee`"),
            SetupError::Estimator(e) => write!(f, "gmL-MPC estimator: {e}"),
            SetupError::Controller(e) => write!(f, "controller: {e}"),
        }
    }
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
        line_search_steps: Config::<NV, EX>::LINE_SEARCH_STEPS,
        jump: JumpLimits {
            position: 0.1,
            velocity: 2.0,
        },
        columns: COLUMNS,
        latency: 0.0,
    }
}

/// Configures the blank firmware in place. Not inlined, so that its frame (the estimator it
/// builds and moves into the static) is gone before the tick's.
#[inline(never)]
fn configure(fw: &mut Firmware) -> Result<(), SetupError> {
    let ee = MOBILE_PANDA
        .frame_index("ee")
        .ok_or(SetupError::NoEndEffector)?;
    let estimator = GmlMpc::new(BANK, GmlMpcConfig::RESIDUAL).map_err(SetupError::Estimator)?;
    fw.controller
        .configure(ee, config(), estimator)
        .map_err(SetupError::Controller)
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
    use super::{Firmware, configure, tick};

    /// The controller and its workspace: a `static` initialised at compile time, configured in
    /// place.
    static mut FIRMWARE: Firmware = Firmware::BLANK;

    /// The entry point the linker keeps (and with it everything a tick needs).
    #[allow(unsafe_code)] // an unmangled entry symbol, and the one access to the static
    #[unsafe(no_mangle)]
    pub extern "C" fn _start() -> ! {
        // SAFETY: `_start` runs once, on one core, and is the only code that touches FIRMWARE.
        let fw = unsafe { &mut *core::ptr::addr_of_mut!(FIRMWARE) };
        if configure(fw).is_ok() {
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

/// Configures `fw` and runs one tick, on a thread of `stack` bytes if given.
#[cfg(not(target_os = "none"))]
fn run(mut fw: Box<Firmware>, stack: Option<usize>) -> Result<Command<NV>, SetupError> {
    let mut work = move || {
        configure(&mut fw)?;
        tick(&mut fw).ok_or(SetupError::NoEndEffector)
    };
    match stack {
        None => work(),
        Some(bytes) => std::thread::Builder::new()
            .stack_size(bytes)
            .spawn(work)
            .expect("the host can start a thread")
            .join()
            .expect("the tick does not panic"),
    }
}

#[cfg(not(target_os = "none"))]
fn main() {
    let stack = match std::env::args().nth(1).map(|a| a.parse::<usize>()) {
        None => None,
        Some(Ok(bytes)) => Some(bytes),
        Some(Err(_)) => {
            eprintln!("error: the argument is a stack size in bytes");
            std::process::exit(2);
        }
    };
    match run(Box::new(Firmware::BLANK), stack) {
        Ok(out) => println!(
            "tau = {:?}, fault = {:?}, solver = {:?}, task weights = {:?}",
            out.tau.as_slice(),
            out.status.fault,
            out.status.solver.map(|s| (s.iterations, s.cost)),
            &out.status.estimate.status.weights[..BANK.len()],
        ),
        Err(e) => {
            eprintln!("error: {e}");
            std::process::exit(1);
        }
    }
}

#[cfg(all(test, not(target_os = "none")))]
mod tests {
    use super::*;

    #[test]
    fn one_gml_tick_holds_the_arm_within_the_limits() {
        // The blank firmware is built on a thread with room for it, then lives on the heap.
        let out = std::thread::Builder::new()
            .stack_size(16 << 20)
            .spawn(|| run(Box::new(Firmware::BLANK), None).unwrap())
            .unwrap()
            .join()
            .unwrap();
        assert_eq!(out.status.fault, None);
        assert!(config().torque_limits.contains(&out.tau), "{}", out.tau);
        // Gravity acts along z: the planar base joints need no static effort, while the
        // shoulder carries the arm's weight.
        assert!(out.tau.rows(0, 3).amax() < 1.0, "{}", out.tau);
        assert!(out.tau[4].abs() > 1.0, "{}", out.tau);
        // gmL-MPC scored every baked task (eq. 7's weights over the bank sum to one) and,
        // with one sample in its windows, selected none.
        let weights = &out.status.estimate.status.weights;
        let sum: f64 = weights[..BANK.len()].iter().sum();
        assert!((sum - 1.0).abs() < 1e-12, "{weights:?}");
        assert_eq!(out.status.estimate.status.task, None);
    }

    #[test]
    fn the_blank_firmware_commands_nothing() {
        let mut fw = std::thread::Builder::new()
            .stack_size(16 << 20)
            .spawn(|| Box::new(Firmware::BLANK))
            .unwrap()
            .join()
            .unwrap();
        let out = tick(&mut fw).unwrap();
        assert_eq!(
            out.status.fault,
            Some(gmlmpc_core::controller::Fault::Unconfigured)
        );
        assert_eq!(out.tau, SVector::<f64, NV>::zeros());
    }
}
