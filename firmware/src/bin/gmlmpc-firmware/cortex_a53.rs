//! The Cortex-A53 at EL1 on QEMU's `virt`: `aarch64-rt` boots (the MMU on with an identity map,
//! the FPU on, `.bss` zeroed, a boot stack of [`STACK_PAGES`] pages), [`main`] builds the
//! firmware into its static, replays with the generic timer as the clock and exits.

use core::arch::asm;

use aarch64_rt::{
    ExceptionHandlers, InitialPagetable, entry, exception_handlers, initial_pagetable,
};
use gmlmpc_core::solver::Clock;
use gmlmpc_firmware::{Firmware, run};
use static_cell::StaticCell;

use super::semihosting_out::{Stdout, exit};

/// Pages (4 KiB) of the boot stack: 128 KiB, the Cortex-M7's DTCM.
const STACK_PAGES: usize = 32;

entry!(main, STACK_PAGES);

/// Block descriptor bits of the identity map (level 1, 1 GiB blocks): valid, access flag.
const BLOCK: usize = 1 | 1 << 10;
/// Device memory (attribute 0, nGnRE), never executed.
const DEVICE: usize = BLOCK | 1 << 54;
/// Normal write-back memory (attribute 1), inner shareable.
const NORMAL: usize = BLOCK | 1 << 2 | 3 << 8;

initial_pagetable!({
    let mut map = [0; 512];
    // The first GiB: flash and devices; the second: the RAM the image is loaded into.
    map[0] = DEVICE;
    map[1] = NORMAL | 0x4000_0000;
    InitialPagetable(map)
});

exception_handlers!(Exceptions);

/// Every exception panics (the default handlers), which the semihosting panic handler reports.
struct Exceptions;

impl ExceptionHandlers for Exceptions {}

/// The firmware: zeroed at boot (`.bss`), built in place by [`main`].
static FIRMWARE: StaticCell<Firmware> = StaticCell::new();

/// The virtual count of the generic timer in nanoseconds.
struct GenericTimer {
    /// `CNTFRQ_EL0` (Hz).
    hz: u64,
}

#[allow(unsafe_code)] // reads of two system registers
fn counter() -> (u64, u64) {
    let (count, hz): (u64, u64);
    // SAFETY: reading CNTVCT_EL0 and CNTFRQ_EL0 has no side effects; EL1 may read both.
    unsafe {
        asm!(
            "isb",
            "mrs {count}, cntvct_el0",
            "mrs {hz}, cntfrq_el0",
            count = out(reg) count,
            hz = out(reg) hz,
            options(nomem, nostack, preserves_flags),
        );
    }
    (count, hz)
}

impl Clock for GenericTimer {
    fn now_ns(&self) -> u64 {
        let (count, _) = counter();
        (u128::from(count) * 1_000_000_000 / u128::from(self.hz.max(1))) as u64
    }
}

fn main(_x0: u64, _x1: u64, _x2: u64, _x3: u64) -> ! {
    let Some(mut out) = Stdout::open() else {
        exit(Err(gmlmpc_firmware::RunError::Output))
    };
    let clock = GenericTimer { hz: counter().1 };
    let fw = FIRMWARE.init_with(|| Firmware::BLANK);
    exit(run(fw, &mut out, &clock, true))
}
