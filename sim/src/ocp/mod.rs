//! The reaching optimal-control problem from a file, for a robot loaded at run time: the
//! problem file ([`problem_file`]) and its cold and receding-horizon solves ([`solve`]), as the
//! `gmlmpc-sim ocp` command runs them.

pub mod problem_file;
pub mod solve;

pub use problem_file::{
    InstantClock, MovingTarget, ProblemFile, ProblemFileError, ReachingProblem, ReachingRunning,
    ReachingTerminal, reference_problem,
};
pub use solve::{
    HORIZON_CAPACITY, MpcReport, MpcRun, Options, Report, RunError, SolverKind, run, run_in,
};
