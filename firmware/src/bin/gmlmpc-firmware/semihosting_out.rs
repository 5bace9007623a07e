//! Standard output over semihosting as a [`core::fmt::Write`], and the exit.

use core::fmt;

use gmlmpc_firmware::RunError;
use semihosting::io::Write as _;

/// The host's standard output, reached by semihosting calls.
pub struct Stdout(semihosting::io::Stdout);

impl Stdout {
    /// The handle, `None` when the debugger (QEMU) refuses it.
    pub fn open() -> Option<Stdout> {
        semihosting::io::stdout().ok().map(Stdout)
    }
}

impl fmt::Write for Stdout {
    fn write_str(&mut self, s: &str) -> fmt::Result {
        self.0.write_all(s.as_bytes()).map_err(|_| fmt::Error)
    }
}

/// Ends the emulation: status 0 after a full replay, 1 after `result`'s error (printed).
pub fn exit(result: Result<(), RunError>) -> ! {
    match result {
        Ok(()) => semihosting::process::exit(0),
        Err(e) => {
            semihosting::eprintln!("error: {e}");
            semihosting::process::exit(1)
        }
    }
}
