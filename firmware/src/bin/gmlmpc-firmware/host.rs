//! The host's program: the same replay, printed to standard output.
//!
//! `gmlmpc-firmware [STACK_BYTES]`: with an argument, the configuration and the ticks run on a
//! thread of that stack (a bound on the host's stack need, by bisection).

use gmlmpc_core::solver::NoClock;
use gmlmpc_firmware::{Firmware, RunError, run};

/// The replay's lines, on a thread of `stack` bytes if given.
fn lines(stack: Option<usize>) -> Result<String, RunError> {
    let work = move || {
        let mut fw = Box::new(Firmware::BLANK);
        let mut out = String::new();
        run(&mut fw, &mut out, &NoClock, false).map(|()| out)
    };
    match stack {
        None => std::thread::Builder::new().stack_size(16 << 20),
        Some(bytes) => std::thread::Builder::new().stack_size(bytes),
    }
    .spawn(work)
    .expect("the host can start a thread")
    .join()
    .expect("the replay does not panic")
}

pub fn main() {
    let stack = match std::env::args().nth(1).map(|a| a.parse::<usize>()) {
        None => None,
        Some(Ok(bytes)) => Some(bytes),
        Some(Err(_)) => {
            eprintln!("error: the argument is a stack size in bytes");
            std::process::exit(2);
        }
    };
    match lines(stack) {
        Ok(out) => print!("{out}"),
        Err(e) => {
            eprintln!("error: {e}");
            std::process::exit(1);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_replay_runs_every_tick_without_a_fault() {
        let out = lines(None).unwrap();
        let ticks: Vec<&str> = out.lines().filter(|l| l.starts_with("tick ")).collect();
        assert_eq!(ticks.len(), gmlmpc_firmware::replay::TICKS);
        assert!(ticks.iter().all(|l| l.contains(" fault - ")), "{out}");
        // gmL-MPC selects a task of the Panda's bank once its window has filled.
        assert!(ticks.last().unwrap().contains(" task "), "{out}");
        assert!(!ticks.last().unwrap().contains(" task - "), "{out}");
    }
}
