//! Real-time scheduling for the loop thread: `mlockall` (no page faults in the loop) and
//! `SCHED_FIFO` at a given priority. Both need privileges (root or `CAP_SYS_NICE` /
//! `CAP_IPC_LOCK`); a failure is reported, and the caller decides whether to go on.
//!
//! This is the crate's only `unsafe`: two libc calls with no pointer the caller provides
//! beyond a local `sched_param`.
#![allow(unsafe_code)]

use std::io;

/// Locks the process's current and future pages in memory and switches the calling thread to
/// `SCHED_FIFO` at `priority` (1..=99).
pub fn enable_realtime(priority: u8) -> io::Result<()> {
    // SAFETY: mlockall takes flags only and touches no memory of ours.
    if unsafe { libc::mlockall(libc::MCL_CURRENT | libc::MCL_FUTURE) } != 0 {
        return Err(io::Error::last_os_error());
    }
    let param = libc::sched_param {
        sched_priority: i32::from(priority),
    };
    // SAFETY: `param` is a valid, initialised sched_param that outlives the call; pid 0 is the
    // calling thread.
    if unsafe { libc::sched_setscheduler(0, libc::SCHED_FIFO, &param) } != 0 {
        return Err(io::Error::last_os_error());
    }
    Ok(())
}
