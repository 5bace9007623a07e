//! The cyclic loop allocates nothing per cycle: a counting global allocator, armed on the
//! loop's thread only (the virtual drives run in another thread), sees zero allocations over
//! 200 cycles after a warm-up.

mod common;

use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};

use common::{config, hold, serial};
use gmlmpc_adapter_linux::cyclic::{Cyclic, Ending};
use gmlmpc_adapter_linux::master::Master;
use gmlmpc_sim::plant::Environment;
use gmlmpc_vdrives::rig::Rig;

struct Counting;

static ALLOCATIONS: AtomicU64 = AtomicU64::new(0);

thread_local! {
    static ARMED: Cell<bool> = const { Cell::new(false) };
}

fn count() {
    if ARMED.try_with(Cell::get).unwrap_or(false) {
        ALLOCATIONS.fetch_add(1, Ordering::Relaxed);
    }
}

// SAFETY: forwards to the system allocator unchanged; only counts.
#[allow(unsafe_code)]
unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        count();
        // SAFETY: the caller's contract is passed on unchanged.
        unsafe { System.alloc(layout) }
    }

    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        // SAFETY: as above.
        unsafe { System.dealloc(ptr, layout) }
    }

    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        count();
        // SAFETY: as above.
        unsafe { System.realloc(ptr, layout, new_size) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

#[test]
fn the_loop_does_not_allocate() {
    let _s = serial();
    let c = config(200.0, &[]);
    let mut rig = Rig::new(&c, Environment::Payload { mass: 1.23 }, &[]);
    let stop = AtomicBool::new(false);
    let mut master = Master::new(rig.endpoint(), &c).unwrap();
    let mut controller = hold(&c);
    master.bring_up(&mut controller, &stop).unwrap();
    let mut cyclic = Cyclic::new(&master, controller, &c);
    assert_eq!(
        cyclic.run(&mut master, Some(20), &stop).unwrap(),
        Ending::Stopped
    );
    ARMED.with(|a| a.set(true));
    let before = ALLOCATIONS.load(Ordering::Relaxed);
    let ending = cyclic.run(&mut master, Some(200), &stop).unwrap();
    let after = ALLOCATIONS.load(Ordering::Relaxed);
    ARMED.with(|a| a.set(false));
    assert_eq!(ending, Ending::Stopped);
    assert_eq!(cyclic.latency().count(), 220);
    assert_eq!(after - before, 0, "allocations in 200 cycles");
    // The counter does count on this thread.
    ARMED.with(|a| a.set(true));
    let v = std::hint::black_box(Box::new([1u8; 3]));
    ARMED.with(|a| a.set(false));
    assert_eq!(v.len(), 3);
    assert!(ALLOCATIONS.load(Ordering::Relaxed) > after);
}
