//! Checking a robot's dynamics against a reference fixture file (the JSON format of
//! `tests/fixtures/dynamics/README.md`, as written from Pinocchio): every quantity of every
//! sample is recomputed by `gmlmpc-core` on the robot loaded at run time from its URDF, and the
//! maximum relative error per quantity is reported, relative to `max(1, |largest entry|)` of the
//! reference value of each sample.

use std::fmt;
use std::path::Path;

use gmlmpc_core::algorithms::{
    self, ReferenceFrame, aba, aba_derivatives, compute_minverse, crba, forward_kinematics,
    frame_jacobian, frame_placement, generalized_gravity, nonlinear_effects, rnea,
};
use gmlmpc_core::multibody::{Data, Model};
use nalgebra::{Dim, Matrix, RawStorage, SVector};
use serde_json::Value;

use gmlmpc_urdf_loader::{LoadError, load_urdf};

/// The tolerance `models-gen verify-dynamics` holds every quantity to.
pub const TOLERANCE: f64 = 1e-9;

/// Joint counts the checker is compiled for (`Model<NV>` is sized at compile time).
pub const SUPPORTED_NV: core::ops::RangeInclusive<usize> = 1..=12;

/// The quantities of a sample, in file order.
pub const QUANTITIES: [&str; 13] = [
    "ee_translation",
    "ee_rotation",
    "ee_jacobian_lwa",
    "ee_jacobian_local",
    "ee_jacobian_world",
    "rnea_tau",
    "mass_matrix",
    "nle",
    "gravity",
    "aba_ddq",
    "aba_dddq_dq",
    "aba_dddq_dv",
    "minv",
];

/// `(rows, cols)` of a quantity for `nv` joints; `cols == 0` marks a plain vector.
fn shape(quantity: &str, nv: usize) -> (usize, usize) {
    match quantity {
        "ee_translation" => (3, 0),
        "ee_rotation" => (3, 3),
        "ee_jacobian_lwa" | "ee_jacobian_local" | "ee_jacobian_world" => (6, nv),
        "mass_matrix" | "aba_dddq_dq" | "aba_dddq_dv" | "minv" => (nv, nv),
        _ => (nv, 0),
    }
}

/// Why a fixture could not be checked (one line when displayed).
#[derive(Clone, Debug, PartialEq)]
pub enum VerifyError {
    /// The robot could not be loaded.
    Load(LoadError),
    /// The fixture file is unreadable, not JSON, or not in the fixture format.
    Fixture {
        /// The fixture file.
        file: String,
        /// What is wrong, with the JSON path of the field.
        problem: String,
    },
    /// An algorithm failed on a sample (e.g. a mass matrix that is not positive definite).
    Algorithm {
        /// The fixture file.
        file: String,
        /// Index of the sample.
        sample: usize,
        /// The algorithm's error.
        error: algorithms::Error,
    },
}

impl fmt::Display for VerifyError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            VerifyError::Load(e) => e.fmt(f),
            VerifyError::Fixture { file, problem } => write!(f, "{file}: {problem}"),
            VerifyError::Algorithm {
                file,
                sample,
                error,
            } => write!(f, "{file}: samples[{sample}]: {error}"),
        }
    }
}

impl std::error::Error for VerifyError {}

/// The outcome of a check: the worst relative error of each quantity over all samples.
#[derive(Clone, Debug, PartialEq)]
pub struct Report {
    /// The robot's name.
    pub robot: String,
    /// Number of samples checked.
    pub samples: usize,
    /// `(quantity, max relative error)` in the order of [`QUANTITIES`].
    pub errors: Vec<(&'static str, f64)>,
}

impl Report {
    /// The quantities whose error exceeds `tolerance` (or is NaN).
    pub fn failures(&self, tolerance: f64) -> Vec<&'static str> {
        self.errors
            .iter()
            .filter(|(_, e)| e.is_nan() || *e > tolerance)
            .map(|(q, _)| *q)
            .collect()
    }
}

/// A matrix as rows (a vector is one row per entry).
type Rows = Vec<Vec<f64>>;

/// One sample: the state and the reference value of every quantity, in [`QUANTITIES`] order.
struct Sample {
    q: Vec<f64>,
    v: Vec<f64>,
    a: Vec<f64>,
    tau: Vec<f64>,
    expected: Vec<Rows>,
}

/// The parts of a fixture file the check uses.
struct Fixture {
    joint_names: Vec<String>,
    ee_frame: String,
    samples: Vec<Sample>,
}

/// Loads the robot of `urdf` and checks it against every sample of the fixture file `fixtures`.
pub fn verify_dynamics(urdf: &Path, fixtures: &Path) -> Result<Report, VerifyError> {
    let (file, fixture) = read_fixture(fixtures)?;
    let nv = fixture.joint_names.len();
    let fail = |problem: String| VerifyError::Fixture {
        file: file.clone(),
        problem,
    };
    let load_error = |e: LoadError| match e {
        LoadError::JointCount { found, .. } => fail(format!(
            "the fixture has {nv} joints (model.joint_names), but {} has {found}",
            urdf.display()
        )),
        e => VerifyError::Load(e),
    };
    macro_rules! dispatch {
        ($($n:literal)*) => {
            match nv {
                $($n => check(&load_urdf::<$n>(urdf).map_err(load_error)?, &file, &fixture),)*
                _ => Err(fail(format!(
                    "model.nv = {nv} is not supported: the checker is built for {} to {} joints",
                    SUPPORTED_NV.start(),
                    SUPPORTED_NV.end()
                ))),
            }
        };
    }
    dispatch!(1 2 3 4 5 6 7 8 9 10 11 12)
}

/// Checks a model already in hand (e.g. a baked `gmlmpc_core::robots` table) against every
/// sample of the fixture file `fixtures`.
pub fn verify_model<const NV: usize>(
    model: &Model<NV>,
    fixtures: &Path,
) -> Result<Report, VerifyError> {
    let (file, fixture) = read_fixture(fixtures)?;
    if fixture.joint_names.len() != NV {
        return Err(VerifyError::Fixture {
            problem: format!(
                "the fixture has {} joints (model.joint_names), but {} has {NV}",
                fixture.joint_names.len(),
                model.name
            ),
            file,
        });
    }
    check(model, &file, &fixture)
}

fn read_fixture(fixtures: &Path) -> Result<(String, Fixture), VerifyError> {
    let file = fixtures.display().to_string();
    let fail = |problem: String| VerifyError::Fixture {
        file: file.clone(),
        problem,
    };
    let text = std::fs::read_to_string(fixtures).map_err(|e| fail(format!("cannot read: {e}")))?;
    let json: Value =
        serde_json::from_str(&text).map_err(|e| fail(format!("not valid JSON: {e}")))?;
    let fixture = parse_fixture(&json).map_err(fail)?;
    Ok((file, fixture))
}

fn check<const NV: usize>(
    model: &Model<NV>,
    file: &str,
    fixture: &Fixture,
) -> Result<Report, VerifyError> {
    let fail = |problem: String| VerifyError::Fixture {
        file: file.to_string(),
        problem,
    };
    for (i, (theirs, ours)) in fixture.joint_names.iter().zip(&model.joints).enumerate() {
        if theirs != ours.name {
            return Err(fail(format!(
                "model.joint_names[{i}] is `{theirs}`, but joint {i} of {} is `{}`",
                model.name, ours.name
            )));
        }
    }
    let ee = model.frame_index(&fixture.ee_frame).ok_or_else(|| {
        fail(format!(
            "model.ee_frame `{}` is not a frame of {}",
            fixture.ee_frame, model.name
        ))
    })?;
    let mut data = Box::new(Data::<NV>::new());
    let mut errors: Vec<(&'static str, f64)> = QUANTITIES.iter().map(|&q| (q, 0.0)).collect();
    for (i, sample) in fixture.samples.iter().enumerate() {
        let ours =
            evaluate(model, &mut data, ee, sample).map_err(|error| VerifyError::Algorithm {
                file: file.to_string(),
                sample: i,
                error,
            })?;
        for ((_, worst), (ours, theirs)) in errors.iter_mut().zip(ours.iter().zip(&sample.expected))
        {
            let e = relative_error(ours, theirs);
            if e.is_nan() || e > *worst {
                *worst = e;
            }
        }
    }
    Ok(Report {
        robot: model.name.to_string(),
        samples: fixture.samples.len(),
        errors,
    })
}

/// Every quantity of one sample, in [`QUANTITIES`] order.
fn evaluate<const NV: usize>(
    model: &Model<NV>,
    data: &mut Data<NV>,
    ee: usize,
    s: &Sample,
) -> Result<Vec<Rows>, algorithms::Error> {
    let vector = |x: &[f64]| SVector::<f64, NV>::from_fn(|i, _| x[i]);
    let (q, v, a, tau) = (vector(&s.q), vector(&s.v), vector(&s.a), vector(&s.tau));
    forward_kinematics(model, data, &q);
    let omf = frame_placement(model, data, ee)?;
    let mut out = vec![rows(&omf.translation), rows(&omf.rotation)];
    for rf in [
        ReferenceFrame::LocalWorldAligned,
        ReferenceFrame::Local,
        ReferenceFrame::World,
    ] {
        out.push(rows(frame_jacobian(model, data, &q, ee, rf)?));
    }
    out.push(rows(rnea(model, data, &q, &v, &a)));
    out.push(rows(crba(model, data, &q)));
    out.push(rows(nonlinear_effects(model, data, &q, &v)));
    out.push(rows(generalized_gravity(model, data, &q)));
    out.push(rows(aba(model, data, &q, &v, &tau)));
    aba_derivatives(model, data, &q, &v, &tau)?;
    out.push(rows(&data.ddq_dq));
    out.push(rows(&data.ddq_dv));
    out.push(rows(compute_minverse(model, data, &q)?));
    Ok(out)
}

fn rows<R: Dim, C: Dim, S: RawStorage<f64, R, C>>(m: &Matrix<f64, R, C, S>) -> Rows {
    (0..m.nrows())
        .map(|i| (0..m.ncols()).map(|j| m[(i, j)]).collect())
        .collect()
}

/// `max |ours − reference| / max(1, max |reference|)`; NaN if `ours` has a NaN.
fn relative_error(ours: &Rows, reference: &Rows) -> f64 {
    let mut scale: f64 = 1.0;
    let mut diff: f64 = 0.0;
    for (a, b) in ours.iter().flatten().zip(reference.iter().flatten()) {
        scale = scale.max(b.abs());
        let d = (a - b).abs();
        if d.is_nan() {
            return f64::NAN;
        }
        diff = diff.max(d);
    }
    diff / scale
}

fn parse_fixture(json: &Value) -> Result<Fixture, String> {
    let model = field(json, "model", "")?;
    let joint_names: Vec<String> = field(model, "joint_names", "model")?
        .as_array()
        .and_then(|a| a.iter().map(|n| n.as_str().map(str::to_string)).collect())
        .ok_or("model.joint_names: expected a list of strings")?;
    let nv = joint_names.len();
    let ee_frame = field(field(model, "ee_frame", "model")?, "name", "model.ee_frame")?
        .as_str()
        .ok_or("model.ee_frame.name: expected a string")?
        .to_string();
    let samples = field(json, "samples", "")?
        .as_array()
        .ok_or("samples: expected a list")?;
    if samples.is_empty() {
        return Err("samples: the list is empty".to_string());
    }
    let samples = samples
        .iter()
        .enumerate()
        .map(|(i, s)| {
            let path = format!("samples[{i}]");
            let state =
                |key: &str| numbers(field(s, key, &path)?, (nv, 0), &format!("{path}.{key}"));
            Ok(Sample {
                q: state("q")?.concat(),
                v: state("v")?.concat(),
                a: state("a")?.concat(),
                tau: state("tau")?.concat(),
                expected: QUANTITIES
                    .iter()
                    .map(|&key| {
                        numbers(
                            field(s, key, &path)?,
                            shape(key, nv),
                            &format!("{path}.{key}"),
                        )
                    })
                    .collect::<Result<_, String>>()?,
            })
        })
        .collect::<Result<_, String>>()?;
    Ok(Fixture {
        joint_names,
        ee_frame,
        samples,
    })
}

fn field<'v>(v: &'v Value, key: &str, path: &str) -> Result<&'v Value, String> {
    v.get(key).ok_or_else(|| {
        if path.is_empty() {
            format!("missing field `{key}`")
        } else {
            format!("{path}: missing field `{key}`")
        }
    })
}

/// A JSON vector (`cols == 0`, one row per entry) or a row-major `rows × cols` matrix.
fn numbers(v: &Value, (rows, cols): (usize, usize), path: &str) -> Result<Rows, String> {
    let wanted = || {
        if cols == 0 {
            format!("{path}: expected a list of {rows} numbers")
        } else {
            format!("{path}: expected a {rows}×{cols} matrix (a list of rows) of numbers")
        }
    };
    let list = v
        .as_array()
        .filter(|l| l.len() == rows)
        .ok_or_else(wanted)?;
    let number = |x: &Value| x.as_f64().ok_or_else(wanted);
    list.iter()
        .map(|row| {
            if cols == 0 {
                Ok(vec![number(row)?])
            } else {
                row.as_array()
                    .filter(|r| r.len() == cols)
                    .ok_or_else(wanted)?
                    .iter()
                    .map(number)
                    .collect()
            }
        })
        .collect()
}
