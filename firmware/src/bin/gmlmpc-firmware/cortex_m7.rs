//! The Cortex-M7: `cortex-m-rt` boots (vector table, `.data` and `.bss`, the stack in the DTCM
//! painted with [`STACK_PAINT_VALUE`], the FPU on), [`main`] builds the firmware into its
//! static, replays with SysTick as the clock, reports the stack the run used and exits.

use core::sync::atomic::{AtomicU32, Ordering};

use cortex_m::peripheral::syst::SystClkSource;
use cortex_m::peripheral::{SCB, SYST};
use cortex_m_rt::{STACK_PAINT_VALUE, entry, exception};
use gmlmpc_core::solver::Clock;
use gmlmpc_firmware::{Firmware, run};
use static_cell::StaticCell;

use super::semihosting_out::{Stdout, exit};

/// The firmware: zeroed at boot (`.bss`), built in place by [`main`].
static FIRMWARE: StaticCell<Firmware> = StaticCell::new();

/// The core clock SysTick counts (Hz): QEMU's `mps2-an500` runs it at its 25 MHz SYSCLK.
const CORE_CLOCK_HZ: u64 = 25_000_000;
/// SysTick counts per wrap (its reload register is 24 bits).
const SYSTICK_PERIOD: u64 = 1 << 24;
/// SysTick wraps so far (its exception counts them).
static WRAPS: AtomicU32 = AtomicU32::new(0);

#[exception]
fn SysTick() {
    WRAPS.fetch_add(1, Ordering::Relaxed);
}

/// SysTick as a 64-bit clock: the wraps and the down-counter, read with interrupts off (a wrap
/// that is pending then is counted, and the counter read again after it).
struct SysTickClock;

impl Clock for SysTickClock {
    fn now_ns(&self) -> u64 {
        let counts = cortex_m::interrupt::free(|_| {
            let mut wraps = u64::from(WRAPS.load(Ordering::Relaxed));
            let mut value = SYST::get_current();
            if SCB::is_pendst_pending() {
                wraps += 1;
                value = SYST::get_current();
            }
            wraps * SYSTICK_PERIOD + (SYSTICK_PERIOD - 1 - u64::from(value))
        });
        counts * 1_000_000_000 / CORE_CLOCK_HZ
    }
}

#[entry]
fn main() -> ! {
    let Some(mut out) = Stdout::open() else {
        exit(Err(gmlmpc_firmware::RunError::Output))
    };
    let Some(mut peripherals) = cortex_m::Peripherals::take() else {
        exit(Err(gmlmpc_firmware::RunError::Output))
    };
    let syst = &mut peripherals.SYST;
    syst.set_clock_source(SystClkSource::Core);
    syst.set_reload((SYSTICK_PERIOD - 1) as u32);
    syst.clear_current();
    syst.enable_interrupt();
    syst.enable_counter();
    let fw = FIRMWARE.init_with(|| Firmware::BLANK);
    let result = run(fw, &mut out, &SysTickClock, true);
    semihosting::println!("stack {} of {} bytes", stack_used(), stack_size());
    exit(result)
}

/// Bounds of the stack, from the linker script: `[_stack_end, _stack_start)`.
#[allow(unsafe_code)] // declares two linker symbols, of which only the addresses are taken
fn stack_bounds() -> (usize, usize) {
    unsafe extern "C" {
        static _stack_end: u32;
        static _stack_start: u32;
    }
    (
        &raw const _stack_end as usize,
        &raw const _stack_start as usize,
    )
}

/// Bytes of the stack region.
fn stack_size() -> usize {
    let (end, start) = stack_bounds();
    start - end
}

/// Bytes of the stack used so far: from its top down to the lowest word that no longer holds
/// the paint.
#[allow(unsafe_code)] // reads the painted stack region below the live stack
fn stack_used() -> usize {
    let (end, start) = stack_bounds();
    let lowest = (end..start).step_by(4).find(|&a| {
        // SAFETY: `a` is a word-aligned address of the stack region, RAM that `cortex-m-rt`
        // painted at boot; reading it volatile does not disturb the live frames above it.
        unsafe { core::ptr::read_volatile(a as *const u32) != STACK_PAINT_VALUE }
    });
    start - lowest.unwrap_or(start)
}
