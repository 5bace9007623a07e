//! `gmlmpc-sim ocp --problem FILE.json --urdf ROBOT.urdf [--solver fddp|box-fddp]
//! [--horizon N] [--variant tight] [--th-stop X] [--max-iter N] [--mpc N] [--json]`.
//!
//! Exit code 0 after a solve (converged or not: see the report), 1 when the solver fails,
//! 2 on bad input (one line on stderr naming the file, field or option).

use std::path::PathBuf;
use std::process::ExitCode;

use clap::Args;
use gmlmpc_sim::ocp::problem_file::NV;
use gmlmpc_sim::ocp::solve::COLD_MAX_ITER;
use gmlmpc_sim::ocp::{Options, ProblemFile, Report, RunError, SolverKind, run};
use gmlmpc_urdf_loader::{LoadError, load_urdf_with_frames};

/// Stack of the thread that builds and solves (the problem and solver workspace of
/// [`HORIZON_CAPACITY`](gmlmpc_sim::ocp::HORIZON_CAPACITY) nodes pass through the stack
/// before they are boxed).
const STACK_BYTES: usize = 1 << 30;

/// Solve the reaching problem of a file for a robot loaded from its URDF.
#[derive(Args, Debug)]
pub struct Ocp {
    /// The problem file (format of tests/fixtures/ocp/README.md).
    #[arg(long)]
    problem: PathBuf,
    /// The robot (its joint count must be the problem's `nv`).
    #[arg(long)]
    urdf: PathBuf,
    /// `fddp` or `box-fddp`.
    #[arg(long, default_value = "fddp")]
    solver: String,
    /// Running nodes: any from 1 to the build's capacity, 200 (default: the file's
    /// `main_horizon`).
    #[arg(long)]
    horizon: Option<usize>,
    /// A control-bounds variant of the file (`tight`).
    #[arg(long)]
    variant: Option<String>,
    /// Stop threshold (default: the solver's, 1e-9 FDDP, 5e-5 BoxFDDP).
    #[arg(long, allow_negative_numbers = true)]
    th_stop: Option<f64>,
    /// Iteration bound of the cold solve.
    #[arg(long, default_value_t = COLD_MAX_ITER)]
    max_iter: usize,
    /// Also run N warm-started receding-horizon solves (1 and 3 iterations each) over the
    /// file's moving target (`--mpc` alone: the file's `mpc.steps`).
    #[arg(long, value_name = "N", num_args = 0..=1)]
    mpc: Option<Option<usize>>,
    /// Print one JSON object instead of text.
    #[arg(long)]
    json: bool,
}

/// Why the command stopped: bad input (exit 2) or a solver failure (exit 1).
enum Failure {
    Input(String),
    Solver(String),
}

impl Ocp {
    /// Runs the command.
    pub fn run(self) -> ExitCode {
        let outcome = std::thread::Builder::new()
            .stack_size(STACK_BYTES)
            .spawn(move || self.solve().map(|r| (self, r)))
            .map_err(|e| Failure::Solver(format!("cannot start the solver thread: {e}")))
            .and_then(|h| {
                h.join()
                    .unwrap_or_else(|_| Err(Failure::Solver("the solver thread panicked".into())))
            });
        match outcome {
            Ok((cmd, report)) => {
                if cmd.json {
                    match serde_json::to_string(&report) {
                        Ok(s) => println!("{s}"),
                        Err(e) => {
                            eprintln!("error: cannot write the report: {e}");
                            return ExitCode::FAILURE;
                        }
                    }
                } else {
                    cmd.print(&report);
                }
                ExitCode::SUCCESS
            }
            Err(Failure::Input(m)) => {
                eprintln!("error: {m}");
                ExitCode::from(2)
            }
            Err(Failure::Solver(m)) => {
                eprintln!("error: {m}");
                ExitCode::FAILURE
            }
        }
    }

    fn solve(&self) -> Result<Report, Failure> {
        let input = Failure::Input;
        let solver: SolverKind = self.solver.parse().map_err(input)?;
        let file = ProblemFile::load(&self.problem).map_err(|e| input(e.to_string()))?;
        let bounds = file
            .bounds(self.variant.as_deref())
            .map_err(|e| input(format!("--variant: {e}")))?;
        let model = load_urdf_with_frames::<NV>(&self.urdf, &[file.ee_frame.as_str()]).map_err(
            |e| match e {
                LoadError::JointCount { file, found, .. } => input(format!(
                    "--urdf: {file}: the robot has {found} moving joints, the problem (nv) has {NV}"
                )),
                e => input(format!("--urdf: {e}")),
            },
        )?;
        let frame_id = model.frame_index(&file.ee_frame).ok_or_else(|| {
            input(format!(
                "--urdf: {}: no frame {:?} (the problem's ee_frame)",
                self.urdf.display(),
                file.ee_frame
            ))
        })?;
        let options = Options {
            solver,
            horizon: self.horizon.unwrap_or(file.main_horizon),
            bounds,
            th_stop: self.th_stop,
            max_iter: self.max_iter,
            mpc_steps: self.mpc.map(|n| n.unwrap_or(file.mpc.steps)),
        };
        run(&model, frame_id, &file, &options).map_err(|e| match e {
            RunError::Option(m) => input(m),
            RunError::Solver(e) => Failure::Solver(format!("solver failed: {e}")),
        })
    }

    fn print(&self, r: &Report) {
        println!(
            "{} on {}: {}, T = {}, th_stop {:e}{}",
            self.problem.display(),
            self.urdf.display(),
            r.solver,
            r.horizon,
            r.th_stop,
            self.variant
                .as_deref()
                .map(|v| format!(", variant {v}"))
                .unwrap_or_default()
        );
        println!(
            "cold solve: {} after {} iterations",
            r.termination, r.iterations
        );
        println!(
            "  cost {:.12} (initial guess {:.6}), stop {:.2e}",
            r.cost, r.initial_cost, r.stop
        );
        println!("  end-effector error {:.6} m", r.ee_error_m);
        println!(
            "  limits hold: {} (max |u|/limit {:.4})",
            if r.limits_hold { "yes" } else { "no" },
            r.max_abs_u_over_limit
        );
        let p = r.phases_ms;
        println!(
            "  time {:.3} ms, {:.4} ms per iteration (derivatives {:.3}, backward {:.3}, forward {:.3} ms)",
            r.ms_total, r.ms_per_iteration, p.derivatives, p.backward, p.forward
        );
        if let Some(mpc) = &r.mpc {
            println!(
                "mpc: {} warm-started solves over the moving target",
                mpc.steps
            );
            for run in &mpc.runs {
                println!(
                    "  max_iter {}: solve median {:.3} ms, p90 {:.3} ms, {:.2} iterations, EE tracking error median {:.4} m / final {:.4} m",
                    run.max_iter,
                    run.solve_ms_median,
                    run.solve_ms_p90,
                    run.iterations_mean,
                    run.ee_tracking_error_m_median,
                    run.ee_tracking_error_m_final
                );
            }
        }
    }
}
