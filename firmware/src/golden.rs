//! The lines the firmware prints, the same on every target: a header, then per tick the torque
//! and the status with every `f64` as the 16 hex digits of its IEEE-754 bits, so that
//! comparing lines compares bits. On a target each tick is followed by a `times` line (its
//! clock's nanoseconds per part), which is not golden.
//!
//! ```text
//! tick 7 tau <NV hex> fault - task 1 model 1 w <hex per task> a <m Ixx Iyy Izz b κ fsx fsy fsz> solver 1 <cost> <gap>
//! ```

use core::fmt;

use gmlmpc_core::controller::Command;

use super::{BANK, H, NV, replay};

/// What starts a golden line.
pub const PREFIXES: [&str; 2] = ["gmlmpc-firmware ", "tick "];

/// The first line: what is replayed.
pub fn header<W: fmt::Write>(out: &mut W) -> fmt::Result {
    writeln!(
        out,
        "gmlmpc-firmware replay: {} ticks of the mobile Panda's pull, {} task models, H = {H}",
        replay::TICKS,
        BANK.len()
    )
}

/// The golden line of tick `i`.
pub fn tick<W: fmt::Write>(out: &mut W, i: usize, c: &Command<NV>) -> fmt::Result {
    let s = &c.status;
    let e = &s.estimate;
    write!(out, "tick {i} tau")?;
    bits(out, c.tau.iter())?;
    match &s.fault {
        Some(fault) => write!(out, " fault {fault}")?,
        None => out.write_str(" fault -")?,
    }
    index(out, " task", e.status.task)?;
    index(out, " model", e.status.model)?;
    out.write_str(" w")?;
    bits(out, e.status.weights[..BANK.len()].iter())?;
    let p = &e.params;
    out.write_str(" a")?;
    bits(
        out,
        [p.mass]
            .iter()
            .chain(&p.inertia)
            .chain(&[p.damping, p.stiffness])
            .chain(&p.static_force),
    )?;
    match &s.solver {
        Some(stats) => {
            write!(out, " solver {}", stats.iterations)?;
            bits(out, [stats.cost, stats.gap_norm].iter())?;
        }
        None => out.write_str(" solver -")?,
    }
    writeln!(out)
}

/// The line of tick `i`'s times by the target's clock (ns): the whole tick, then its task
/// errors, estimator and solver parts.
pub fn times<W: fmt::Write>(out: &mut W, i: usize, c: &Command<NV>) -> fmt::Result {
    let t = &c.status.time;
    writeln!(
        out,
        "times {i} total {} errors {} estimator {} solver {}",
        t.total_ns, t.errors_ns, t.estimator_ns, t.solver_ns
    )
}

fn bits<'a, W: fmt::Write>(out: &mut W, xs: impl Iterator<Item = &'a f64>) -> fmt::Result {
    xs.into_iter()
        .try_for_each(|x| write!(out, " {:016x}", x.to_bits()))
}

fn index<W: fmt::Write>(out: &mut W, name: &str, i: Option<usize>) -> fmt::Result {
    match i {
        Some(i) => write!(out, "{name} {i}"),
        None => write!(out, "{name} -"),
    }
}
