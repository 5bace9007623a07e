//! The reaching problem file (`tests/fixtures/ocp/mobile_iiwa14_ocp.json`, format in
//! `tests/fixtures/ocp/README.md`): read, checked field by field, and turned into a
//! [`Reaching`] task with its initial state, horizons, control-bound variants and the MPC
//! procedure's moving target.
//!
//! Every check fails with one line naming the file and the field, e.g.
//! `bad.json: x_ref: expected 20 numbers, got 19` or
//! `bad.json: control_bounds: u_lb > u_ub at joint 3 (iiwa_joint_1): 320 > -320`.
//! Python writes a NaN as the bare token `NaN` (not JSON); such tokens are read so that the
//! error names the field (`x0[4] is NaN`) instead of a parse position.

use std::fmt;
use std::path::Path;
use std::time::Instant;

use gmlmpc_core::multibody::Model;
use gmlmpc_core::ocp::{
    ControlBounds, FreeFwdEuler, Problem, ProblemError, Reaching, ReachingCosts,
    ReachingTerminalCosts, TerminalCosts,
};
use gmlmpc_core::solver::Clock;
use nalgebra::{SVector, Vector3};
use serde::Deserialize;

/// Joints of the problems this build solves (`nv` in the file).
pub const NV: usize = 10;
/// State dimension `2·NV`.
pub const NX: usize = 2 * NV;
/// Control dimension (full actuation).
pub const NU: usize = NV;

/// Why a problem file was refused.
#[derive(Debug)]
pub enum ProblemFileError {
    /// The file could not be read.
    Read {
        /// The file.
        file: String,
        /// What the OS said.
        error: std::io::Error,
    },
    /// The file is not JSON of the expected shape (a missing field, a string for a number).
    Parse {
        /// The file.
        file: String,
        /// What serde said (with line and column).
        error: serde_json::Error,
    },
    /// A field has a wrong value.
    Field {
        /// The file.
        file: String,
        /// The field, e.g. `x0[4]` or `costs.running`.
        field: String,
        /// What is wrong with it.
        problem: String,
    },
}

impl fmt::Display for ProblemFileError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            ProblemFileError::Read { file, error } => write!(f, "{file}: cannot read: {error}"),
            ProblemFileError::Parse { file, error } => write!(f, "{file}: {error}"),
            ProblemFileError::Field {
                file,
                field,
                problem,
            } => write!(f, "{file}: {field}: {problem}"),
        }
    }
}

impl std::error::Error for ProblemFileError {}

/// The moving target of the MPC procedure: `p(t) = target + A·[sin ωt, 1 − cos ωt, ½ sin 2ωt]`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MovingTarget {
    /// Receding-horizon steps of the reference procedure.
    pub steps: usize,
    /// Amplitude `A` (m).
    pub amplitude: f64,
    /// Angular frequency `ω` (rad/s).
    pub omega: f64,
    /// `p(0)`, the cold-solve target.
    pub origin: Vector3<f64>,
}

impl MovingTarget {
    /// The target at time `t` (s).
    pub fn at(&self, t: f64) -> Vector3<f64> {
        let w = self.omega * t;
        self.origin + self.amplitude * Vector3::new(w.sin(), 1.0 - w.cos(), 0.5 * (2.0 * w).sin())
    }
}

/// A checked problem file.
#[derive(Clone, Debug, PartialEq)]
pub struct ProblemFile {
    /// The end-effector frame (a link of the robot).
    pub ee_frame: String,
    /// Joint names, as the problem was written for (informative: any robot with `NV` joints
    /// can be used).
    pub joint_names: Vec<String>,
    /// Initial state.
    pub x0: SVector<f64, NX>,
    /// The task, with the default control bounds.
    pub task: Reaching<NX, NU>,
    /// The horizons the reference was solved for, and the main one.
    pub horizons: Vec<usize>,
    /// The default horizon.
    pub main_horizon: usize,
    /// The bounds variants by name (`tight`).
    pub variants: Vec<(String, ControlBounds<NU>)>,
    /// The MPC procedure.
    pub mpc: MovingTarget,
}

/// A running node of the reaching problem for a robot of the file's joint count.
pub type ReachingRunning<'m> = FreeFwdEuler<'m, ReachingCosts<NX, NU>, NV, NX, NU>;
/// The terminal node of the reaching problem.
pub type ReachingTerminal<'m> = TerminalCosts<'m, ReachingTerminalCosts<NX>, NV, NX>;
/// The reaching problem of capacity `H` (any horizon `1 ≤ T ≤ H`).
pub type ReachingProblem<'m, const H: usize> =
    Problem<ReachingRunning<'m>, ReachingTerminal<'m>, NX, NU, H>;

/// `std::time::Instant` as the solver's clock (per-phase times of `Solver::solve_with`).
pub struct InstantClock(pub Instant);

impl Clock for InstantClock {
    fn now_ns(&self) -> u64 {
        u64::try_from(self.0.elapsed().as_nanos()).unwrap_or(u64::MAX)
    }
}

/// The project's reference problem (`tests/fixtures/ocp/mobile_iiwa14_ocp.json`) at horizon
/// `H` on the built-in mobile iiwa14, as the MPC bench and the profiling example solve it.
pub fn reference_problem<const H: usize>() -> Result<Box<ReachingProblem<'static, H>>, String> {
    let path = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../tests/fixtures/ocp/mobile_iiwa14_ocp.json"
    );
    let file = ProblemFile::load(Path::new(path)).map_err(|e| e.to_string())?;
    file.problem_on(&gmlmpc_core::robots::MOBILE_IIWA14)
}

impl ProblemFile {
    /// Reads and checks a problem file.
    pub fn load(path: &Path) -> Result<Self, ProblemFileError> {
        let file = path.display().to_string();
        let text = std::fs::read_to_string(path).map_err(|error| ProblemFileError::Read {
            file: file.clone(),
            error,
        })?;
        Self::parse(&text, &file)
    }

    /// Checks a problem file's text; `file` names it in errors.
    pub fn parse(text: &str, file: &str) -> Result<Self, ProblemFileError> {
        let raw: Raw = serde_json::from_str(&quote_non_finite(text)).map_err(|error| {
            ProblemFileError::Parse {
                file: file.to_owned(),
                error,
            }
        })?;
        raw.check()
            .map_err(|(field, problem)| ProblemFileError::Field {
                file: file.to_owned(),
                field,
                problem,
            })
    }

    /// The problem of capacity `H` for `model` (end-effector frame `frame_id`) with control
    /// `bounds` (e.g. from [`ProblemFile::bounds`]), boxed: H identical running nodes and the
    /// terminal node, from `x0`, at the horizon `T = H` (shorten it with
    /// [`Problem::set_horizon`]).
    pub fn problem<'m, const H: usize>(
        &self,
        model: &'m Model<NV>,
        frame_id: usize,
        bounds: ControlBounds<NU>,
    ) -> Result<Box<ReachingProblem<'m, H>>, ProblemError> {
        let task = Reaching {
            bounds,
            ..self.task
        };
        let (running, terminal) = (
            task.running(model, frame_id),
            task.terminal(model, frame_id),
        );
        Ok(Box::new(Problem::new(self.x0, [running; H], terminal)?))
    }

    /// The problem of capacity and horizon `H` on `model` as the file states it: its
    /// `ee_frame` and its default control bounds. `Err` names what is wrong: no such frame on `model`, or an
    /// invalid problem.
    pub fn problem_on<'m, const H: usize>(
        &self,
        model: &'m Model<NV>,
    ) -> Result<Box<ReachingProblem<'m, H>>, String> {
        let frame_id = model
            .frame_index(&self.ee_frame)
            .ok_or_else(|| format!("ee_frame: the model has no frame {:?}", self.ee_frame))?;
        self.problem(model, frame_id, self.task.bounds)
            .map_err(|e| format!("the problem is invalid: {e:?}"))
    }

    /// The bounds of a variant (`None`: the default `control_bounds`).
    pub fn bounds(&self, variant: Option<&str>) -> Result<ControlBounds<NU>, String> {
        let Some(name) = variant else {
            return Ok(self.task.bounds);
        };
        self.variants
            .iter()
            .find(|(n, _)| n == name)
            .map(|(_, b)| *b)
            .ok_or_else(|| {
                let names: Vec<&str> = self.variants.iter().map(|(n, _)| n.as_str()).collect();
                format!(
                    "unknown variant {name:?}; the problem file has {}",
                    names.join(", ")
                )
            })
    }
}

/// A number as written: JSON's, or one of the bare tokens `NaN`, `Infinity`, `-Infinity`
/// (quoted by [`quote_non_finite`]).
#[derive(Deserialize, Clone, Debug)]
#[serde(untagged)]
enum Num {
    Number(f64),
    Token(String),
}

#[derive(Deserialize)]
struct RawCost {
    name: String,
    weight: Num,
    activation_weights: Option<Vec<Num>>,
}

#[derive(Deserialize)]
struct RawCosts {
    running: Vec<RawCost>,
    terminal: Vec<RawCost>,
}

#[derive(Deserialize)]
struct RawBounds {
    u_lb: Vec<Num>,
    u_ub: Vec<Num>,
}

#[derive(Deserialize)]
struct RawVariant {
    name: String,
    u_lb: Vec<Num>,
    u_ub: Vec<Num>,
}

#[derive(Deserialize)]
struct RawMpc {
    steps: usize,
    amplitude: Num,
    omega: Num,
}

#[derive(Deserialize)]
struct Raw {
    ee_frame: String,
    nq: usize,
    nv: usize,
    nx: usize,
    nu: usize,
    joint_names: Vec<String>,
    dt: Num,
    horizons: Vec<usize>,
    main_horizon: usize,
    x0: Vec<Num>,
    x_ref: Vec<Num>,
    u_ref: Vec<Num>,
    target: Vec<Num>,
    costs: RawCosts,
    control_bounds: RawBounds,
    tight_variant: Option<RawVariant>,
    mpc: RawMpc,
}

/// A field and what is wrong with it.
type FieldError = (String, String);

fn field_error(field: impl Into<String>, problem: impl Into<String>) -> FieldError {
    (field.into(), problem.into())
}

fn number(n: &Num, field: &str) -> Result<f64, FieldError> {
    let v = match n {
        Num::Number(v) => *v,
        Num::Token(t) => match t.as_str() {
            "NaN" => f64::NAN,
            "Infinity" => f64::INFINITY,
            "-Infinity" => f64::NEG_INFINITY,
            _ => return Err(field_error(field, format!("expected a number, got {t:?}"))),
        },
    };
    if v.is_finite() {
        Ok(v)
    } else {
        Err(field_error(
            field,
            format!("is {v}, expected a finite number"),
        ))
    }
}

fn vector<const N: usize>(v: &[Num], field: &str) -> Result<SVector<f64, N>, FieldError> {
    if v.len() != N {
        return Err(field_error(
            field,
            format!("expected {N} numbers, got {}", v.len()),
        ));
    }
    let mut out = SVector::zeros();
    for (i, n) in v.iter().enumerate() {
        out[i] = number(n, &format!("{field}[{i}]"))?;
    }
    Ok(out)
}

fn non_negative(v: f64, field: &str) -> Result<f64, FieldError> {
    if v < 0.0 {
        return Err(field_error(field, format!("is {v}, expected ≥ 0")));
    }
    Ok(v)
}

fn bounds(
    lower: &[Num],
    upper: &[Num],
    field: &str,
    joints: &[String],
) -> Result<ControlBounds<NU>, FieldError> {
    let b = ControlBounds {
        lower: vector(lower, &format!("{field}.u_lb"))?,
        upper: vector(upper, &format!("{field}.u_ub"))?,
    };
    for j in 0..NU {
        if b.lower[j] > b.upper[j] {
            return Err(field_error(
                field,
                format!(
                    "u_lb > u_ub at joint {j} ({}): {} > {}",
                    joints[j], b.lower[j], b.upper[j]
                ),
            ));
        }
    }
    Ok(b)
}

/// The terms of a node's cost list, by name, in the order asked for; any other term is an
/// error (this build knows only the reaching task's terms).
fn terms<'a, const K: usize>(
    list: &'a [RawCost],
    names: [&str; K],
    field: &str,
) -> Result<[&'a RawCost; K], FieldError> {
    if let Some(c) = list.iter().find(|c| !names.contains(&c.name.as_str())) {
        return Err(field_error(
            field,
            format!(
                "unknown cost term {:?} (known: {})",
                c.name,
                names.join(", ")
            ),
        ));
    }
    let Some(first) = list.first() else {
        return Err(field_error(field, "no cost terms"));
    };
    let mut out = [first; K];
    for (k, name) in names.iter().enumerate() {
        let found: Vec<&RawCost> = list.iter().filter(|c| c.name == *name).collect();
        match found.as_slice() {
            [c] => out[k] = c,
            [] => return Err(field_error(field, format!("missing cost term {name:?}"))),
            _ => {
                return Err(field_error(
                    field,
                    format!("cost term {name:?} appears twice"),
                ));
            }
        }
    }
    Ok(out)
}

fn weight(c: &RawCost, field: &str) -> Result<f64, FieldError> {
    let field = format!("{field}.{}.weight", c.name);
    non_negative(number(&c.weight, &field)?, &field)
}

fn activation(c: &RawCost, field: &str) -> Result<SVector<f64, NX>, FieldError> {
    let field = format!("{field}.{}.activation_weights", c.name);
    let w = c
        .activation_weights
        .as_deref()
        .ok_or_else(|| field_error(&field, "missing"))?;
    let w: SVector<f64, NX> = vector(w, &field)?;
    for (i, v) in w.iter().enumerate() {
        non_negative(*v, &format!("{field}[{i}]"))?;
    }
    Ok(w)
}

impl Raw {
    fn check(self) -> Result<ProblemFile, FieldError> {
        if self.nv != NV {
            return Err(field_error(
                "nv",
                format!(
                    "the problem has {} joints; this build solves problems with {NV}",
                    self.nv
                ),
            ));
        }
        for (name, value, expected) in [
            ("nq", self.nq, NV),
            ("nx", self.nx, NX),
            ("nu", self.nu, NU),
            ("joint_names", self.joint_names.len(), NV),
        ] {
            if value != expected {
                return Err(field_error(
                    name,
                    format!("expected {expected} (nv = {NV}, fully actuated), got {value}"),
                ));
            }
        }
        let dt = number(&self.dt, "dt")?;
        if dt <= 0.0 {
            return Err(field_error("dt", format!("is {dt}, expected > 0")));
        }
        if self.main_horizon == 0 {
            return Err(field_error("main_horizon", "is 0, expected ≥ 1"));
        }
        if let Some(i) = self.horizons.iter().position(|&h| h == 0) {
            return Err(field_error(format!("horizons[{i}]"), "is 0, expected ≥ 1"));
        }
        let x0 = vector::<NX>(&self.x0, "x0")?;
        let x_ref = vector::<NX>(&self.x_ref, "x_ref")?;
        let u_ref = vector::<NU>(&self.u_ref, "u_ref")?;
        let target = vector::<3>(&self.target, "target")?;
        let [state, control, ee] = terms(
            &self.costs.running,
            ["state_reg", "control_reg", "ee_translation"],
            "costs.running",
        )?;
        let [t_state, t_ee] = terms(
            &self.costs.terminal,
            ["state_reg", "ee_translation"],
            "costs.terminal",
        )?;
        let state_activation = activation(state, "costs.running")?;
        if activation(t_state, "costs.terminal")? != state_activation {
            return Err(field_error(
                "costs.terminal.state_reg.activation_weights",
                "differ from the running node's (the reaching task has one set)",
            ));
        }
        let cb = &self.control_bounds;
        let task = Reaching {
            dt,
            x_ref,
            state_activation,
            state_weight: weight(state, "costs.running")?,
            u_ref,
            control_weight: weight(control, "costs.running")?,
            target,
            ee_weight: weight(ee, "costs.running")?,
            terminal_state_weight: weight(t_state, "costs.terminal")?,
            terminal_ee_weight: weight(t_ee, "costs.terminal")?,
            bounds: bounds(&cb.u_lb, &cb.u_ub, "control_bounds", &self.joint_names)?,
        };
        let variants = match &self.tight_variant {
            Some(v) => vec![(
                v.name.clone(),
                bounds(&v.u_lb, &v.u_ub, "tight_variant", &self.joint_names)?,
            )],
            None => Vec::new(),
        };
        let mpc = MovingTarget {
            steps: self.mpc.steps,
            amplitude: number(&self.mpc.amplitude, "mpc.amplitude")?,
            omega: number(&self.mpc.omega, "mpc.omega")?,
            origin: target,
        };
        Ok(ProblemFile {
            ee_frame: self.ee_frame,
            joint_names: self.joint_names,
            x0,
            task,
            horizons: self.horizons,
            main_horizon: self.main_horizon,
            variants,
            mpc,
        })
    }
}

/// Quotes the bare tokens `NaN`, `Infinity` and `-Infinity` outside strings (Python's
/// `json.dump` writes them), so that they parse as [`Num::Token`] and are refused by name.
fn quote_non_finite(text: &str) -> String {
    let mut out = String::with_capacity(text.len());
    let mut in_string = false;
    let mut escaped = false;
    let mut rest = text;
    while let Some(c) = rest.chars().next() {
        if in_string {
            match c {
                _ if escaped => escaped = false,
                '\\' => escaped = true,
                '"' => in_string = false,
                _ => {}
            }
        } else if c == '"' {
            in_string = true;
        } else if let Some(token) = ["NaN", "Infinity", "-Infinity"]
            .into_iter()
            .find(|t| rest.starts_with(t))
        {
            out.push('"');
            out.push_str(token);
            out.push('"');
            rest = &rest[token.len()..];
            continue;
        }
        out.push(c);
        rest = &rest[c.len_utf8()..];
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    const FIXTURE: &str = include_str!(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../tests/fixtures/ocp/mobile_iiwa14_ocp.json"
    ));

    fn error(text: &str) -> String {
        ProblemFile::parse(text, "p.json").unwrap_err().to_string()
    }

    #[test]
    fn reads_the_reference_problem() {
        let p = ProblemFile::parse(FIXTURE, "p.json").unwrap();
        assert_eq!(p.main_horizon, 50);
        assert_eq!(p.horizons, [25, 50, 100]);
        assert_eq!(p.x0[4], 0.6);
        assert_eq!(p.task.x_ref, p.x0);
        assert_eq!(p.task.dt, 0.01);
        assert_eq!(
            (p.task.state_weight, p.task.control_weight, p.task.ee_weight),
            (0.1, 1e-3, 100.0)
        );
        assert_eq!(
            (p.task.terminal_state_weight, p.task.terminal_ee_weight),
            (0.1, 1000.0)
        );
        assert_eq!(p.task.state_activation[1], 0.0);
        assert_eq!(p.task.state_activation[2], 1.0);
        let tight = p.bounds(Some("tight")).unwrap();
        assert_eq!(tight.upper[0], 50.0);
        assert!(p.bounds(Some("loose")).unwrap_err().contains("tight"));
        assert_eq!(p.mpc.steps, 200);
        assert_eq!(p.mpc.at(0.0), p.task.target);
    }

    #[test]
    fn names_the_bad_field() {
        let nan = FIXTURE.replacen("\"x0\": [\n  0.0", "\"x0\": [\n  NaN", 1);
        assert_ne!(nan, FIXTURE);
        assert_eq!(
            error(&nan),
            "p.json: x0[0]: is NaN, expected a finite number"
        );
        let v: serde_json::Value = serde_json::from_str(FIXTURE).unwrap();
        let edit = |f: &dyn Fn(&mut serde_json::Value)| {
            let mut v = v.clone();
            f(&mut v);
            error(&v.to_string())
        };
        assert_eq!(
            edit(&|v| {
                v["x_ref"].as_array_mut().unwrap().pop();
            }),
            "p.json: x_ref: expected 20 numbers, got 19"
        );
        let swapped = edit(&|v| {
            let b = &mut v["control_bounds"];
            let lb = b["u_lb"].clone();
            b["u_lb"] = b["u_ub"].clone();
            b["u_ub"] = lb;
        });
        assert!(
            swapped.starts_with("p.json: control_bounds: u_lb > u_ub at joint 0 (base_x)"),
            "{swapped}"
        );
        assert_eq!(
            edit(&|v| v["main_horizon"] = 0.into()),
            "p.json: main_horizon: is 0, expected ≥ 1"
        );
        assert!(edit(&|v| v["nv"] = 7.into()).starts_with("p.json: nv: the problem has 7"));
        assert!(
            edit(&|v| v["costs"]["running"][1]["name"] = "effort".into())
                .starts_with("p.json: costs.running: unknown cost term \"effort\"")
        );
        assert!(edit(&|v| v["dt"] = "fast".into()).contains("dt: expected a number"));
        assert_eq!(
            edit(&|v| v["costs"]["terminal"] = serde_json::json!([])),
            "p.json: costs.terminal: no cost terms"
        );
        assert!(error("{").starts_with("p.json: EOF while parsing"));
    }

    #[test]
    fn non_finite_tokens_are_quoted_only_outside_strings() {
        assert_eq!(
            quote_non_finite(r#"{"a": [NaN, -Infinity], "NaN\"": "Infinity"}"#),
            r#"{"a": ["NaN", "-Infinity"], "NaN\"": "Infinity"}"#
        );
    }
}
