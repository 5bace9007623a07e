//! # gmlmpc-firmware
//!
//! A firmware-style example, not a product: the gmL-MPC controller of `gmlmpc-core` on
//! [`MOBILE_PANDA`] with the Panda's own baked bank ([`BANK`]) and the settings of its
//! hardware-in-the-loop runs ([`config`], [`GML`]), replaying a recorded closed-loop run of the
//! Panda pulling a cart ([`replay`]) tick by tick and printing each tick's torque and status as
//! exact bit patterns ([`golden`]). One `#![no_std]` library, three programs of it:
//!
//! - `thumbv7em-none-eabihf` built for a Cortex-M7 with its double-precision FPU, in the memory
//!   map of an STM32H743 (2 MB flash, 512 kB AXI SRAM, 128 kB DTCM for the stack), booted by
//!   `cortex-m-rt` on QEMU's `mps2-an500` (the board's RAM at other addresses, `build.rs`);
//! - `aarch64-unknown-none` on QEMU's `virt` with a Cortex-A53, booted by `aarch64-rt`;
//! - the host, an ordinary program.
//!
//! ```text
//! cargo run --release -p gmlmpc-firmware --target thumbv7em-none-eabihf   # QEMU, .cargo/config.toml
//! cargo run --release -p gmlmpc-firmware --target aarch64-unknown-none
//! cargo run --release -p gmlmpc-firmware                                  # the host
//! scripts/firmware-report --check   # the three print the same golden lines; image and stack fit
//! ```
//!
//! **Every tick** is one [`Controller::step`]: task errors, the gmL-MPC estimator scoring each
//! task of the bank over its window (eq. 6), eq. (7)'s weights of damping and stiffness, the
//! GMR update of mass, inertia and static force (eq. 8, the law of the bank's
//! profile, [`GML`]), the SMD contact wrench of eq. (3) in every node, a warm-started
//! BoxFDDP solve over [`H`] nodes, `τ = u₀` out.
//!
//! **In place.** The controller is built at boot into a zeroed static (`.bss`, a
//! [`static_cell::StaticCell`]) from the `const` [`Firmware::BLANK`] and configured in place by
//! [`configure`] ([`Controller::configure`], the path [`Controller::new`] takes too), so nothing
//! of its size is ever on the stack and `gmlmpc-core` needs no `unsafe`.
//!
//! **Exact.** The three programs run the same IEEE-754 double operations in the same order:
//! `gmlmpc-core` has no target-dependent code, its elementary functions are `libm`'s on every
//! target, Rust never fuses a multiply and an add unasked (the Cortex-M7's `vmla.f64` rounds
//! the product before the sum, as a separate multiply and add do), and the basic operations
//! are correctly rounded everywhere. So the golden lines are compared bit for bit
//! (`scripts/firmware-report`), and on the host the torques are the simulator's own, bit for
//! bit (`tests/tests/firmware.rs`).
#![no_std]

pub mod golden;
pub mod replay;
#[rustfmt::skip]
mod replay_data;

use core::fmt;

use gmlmpc_core::adapt::{Error as EstimatorError, GmlMpc, GmlMpcConfig, Monitored};
use gmlmpc_core::contact::PdGains;
use gmlmpc_core::controller::{
    Command, Config, ConfigError, Controller, ErrorColumns, JumpLimits, Measurement, Weights,
};
use gmlmpc_core::gmm::baked::{BankProfile, TaskModels, mobile_panda};
use gmlmpc_core::robots::{MOBILE_PANDA, MOBILE_PANDA_NV};
use gmlmpc_core::solver::Clock;
use nalgebra::{SVector, Vector6};

/// Joints of the mobile Panda (base x, y, yaw and the arm's seven).
pub const NV: usize = MOBILE_PANDA_NV;
/// States `x = (q, v)`.
pub const NX: usize = 2 * NV;
/// Task-error columns of the bank's mixtures.
pub const EX: usize = mobile_panda::EX_DIM;
/// GMR outputs of the bank's GMM_A (`a = [m, I, f_s]`).
pub const DA: usize = mobile_panda::A_DIM;
/// How the Panda's bank must be run: the profile of `models/gmm/mobile_panda/bank.toml`.
pub const PROFILE: BankProfile<EX, DA> = mobile_panda::PROFILE;
/// The Panda's control period (s): its bank's profile's, the rate its bank is trained at.
pub const PERIOD: f64 = PROFILE.period();
/// Horizon: its bank's profile's running nodes; also the controller's capacity, so that the
/// static holds no node more than the horizon uses.
pub const H: usize = PROFILE.horizon;
/// Length of the eq. (6) window (ticks): its bank's profile's.
pub const WINDOW: usize = PROFILE.window;

/// The task models gmL-MPC scores: the mobile Panda's bank baked into `gmlmpc-core` from
/// `models/gmm/mobile_panda/`.
pub static BANK: &[TaskModels<EX, DA>] = mobile_panda::TASKS;
/// The columns of the bank: its profile's.
pub const COLUMNS: ErrorColumns<EX> = PROFILE.columns;
/// gmL-MPC's settings: the bank's profile's (for a bank whose GMM_A predict the environment
/// `a`, as the Panda's: eq. (8) as the filter, the most likely model's GMR).
pub const GML: GmlMpcConfig<DA> = PROFILE.gml;

/// The estimator of this firmware: gmL-MPC over [`BANK`] under the bank's monitor
/// (`PROFILE.monitor`).
pub type Estimator = Monitored<GmlMpc<'static, TaskModels<EX, DA>, EX, DA, WINDOW>>;

/// The controller of this firmware.
pub type Ctrl = Controller<'static, Estimator, NV, NX, EX, H>;

/// Everything the firmware keeps.
pub struct Firmware {
    /// The controller, blank until [`configure`]d.
    pub controller: Ctrl,
}

impl Firmware {
    /// Blank, as the static starts.
    pub const BLANK: Firmware = Firmware {
        controller: Controller::blank(&MOBILE_PANDA),
    };
}

/// Why the firmware could not configure its controller.
#[derive(Clone, Copy, Debug)]
pub enum SetupError {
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

/// The controller's configuration, the Panda's hardware-in-the-loop settings: state
/// activations 1 on `q` and 0.1 on `v` over [`Weights::default`], PD gains 25 and 10 in the
/// surrogate of eq. (4), the Panda's effort limits, [`H`] nodes of its profile's `node_dt`
/// at [`PERIOD`], one solver
/// iteration per warm tick and ten cold, the jump limits of the simulated runs.
pub fn config() -> Config<NV, EX> {
    Config {
        weights: Weights {
            state_q: SVector::repeat(1.0),
            state_v: SVector::repeat(0.1),
            ..Weights::default()
        },
        gains: PdGains {
            kp: Vector6::repeat(25.0),
            kd: Vector6::repeat(10.0),
        },
        torque_limits: Config::<NV, EX>::effort_limits(&MOBILE_PANDA),
        horizon: H,
        node_dt: PROFILE.node_dt,
        period: PERIOD,
        max_iterations: 1,
        cold_iterations: 10,
        line_search_steps: Config::<NV, EX>::LINE_SEARCH_STEPS,
        jump: JumpLimits {
            position: 1.0,
            velocity: 100.0,
        },
        columns: COLUMNS,
        latency: 0.0,
        contact_share: SVector::repeat(1.0),
    }
}

/// Configures the blank firmware in place. Not inlined, so that its frame (the estimator it
/// builds and moves into the static) is gone before the ticks'.
#[inline(never)]
pub fn configure(fw: &mut Firmware) -> Result<(), SetupError> {
    let ee = MOBILE_PANDA
        .frame_index("ee")
        .ok_or(SetupError::NoEndEffector)?;
    let gml = GmlMpc::new(BANK, GML).map_err(SetupError::Estimator)?;
    let estimator = Monitored::new(gml, PROFILE.monitor).map_err(SetupError::Estimator)?;
    fw.controller
        .configure(ee, config(), estimator)
        .map_err(SetupError::Controller)
}

/// One tick of the replay: the recorded measurement of tick `i` (if there is one) against the
/// recorded reference, timed by `clock` (the tick's [`TickTimes`](gmlmpc_core::controller::TickTimes)).
pub fn tick<C: Clock>(fw: &mut Firmware, i: usize, clock: &C) -> Option<Command<NV>> {
    let measurement: Measurement<NV> = replay::measurement(i)?;
    Some(
        fw.controller
            .step_with_clock(&measurement, &replay::Replay, clock),
    )
}

/// Configures `fw` and replays every recorded tick, writing the [`golden`] lines to `out`, and
/// after each tick its times by `clock` when `timed` (a target's clock; the host prints none,
/// so that its output is the golden lines alone).
pub fn run<W: fmt::Write, C: Clock>(
    fw: &mut Firmware,
    out: &mut W,
    clock: &C,
    timed: bool,
) -> Result<(), RunError> {
    golden::header(out)?;
    configure(fw).map_err(RunError::Setup)?;
    for i in 0..replay::TICKS {
        let command = tick(fw, i, clock).ok_or(RunError::Replay)?;
        golden::tick(out, i, &command)?;
        if timed {
            golden::times(out, i, &command)?;
        }
    }
    Ok(())
}

/// Why [`run`] stopped.
#[derive(Clone, Copy, Debug)]
pub enum RunError {
    /// The controller could not be configured.
    Setup(SetupError),
    /// The replay has no tick of that index.
    Replay,
    /// The output refused a line.
    Output,
}

impl From<fmt::Error> for RunError {
    fn from(_: fmt::Error) -> Self {
        RunError::Output
    }
}

impl fmt::Display for RunError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            RunError::Setup(e) => write!(f, "setup: {e}"),
            RunError::Replay => f.write_str("the replay has no such tick"),
            RunError::Output => f.write_str("the output refused a line"),
        }
    }
}
