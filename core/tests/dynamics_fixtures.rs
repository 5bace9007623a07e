//! Every quantity of the Pinocchio fixtures (`tests/fixtures/dynamics/`, 20 random states per
//! robot) reproduced by the core algorithms on the baked robot tables, to 1e-9 relative to
//! `max(1, |largest entry|)` of each quantity.

use gmlmpc_core::algorithms::{
    ReferenceFrame, aba, aba_derivatives, compute_minverse, crba, forward_kinematics,
    frame_jacobian, frame_placement, generalized_gravity, nonlinear_effects, rnea,
};
use gmlmpc_core::multibody::{Data, Model};
use gmlmpc_core::robots::{MOBILE_IIWA14, MOBILE_PANDA};
use nalgebra::{SMatrix, SVector};
use serde_json::Value;

const NV: usize = 10;
const TOLERANCE: f64 = 1e-9;

fn load(name: &str) -> Value {
    let path = format!(
        "{}/../tests/fixtures/dynamics/{name}.json",
        env!("CARGO_MANIFEST_DIR")
    );
    let text = std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{path}: {e}"));
    serde_json::from_str(&text).unwrap_or_else(|e| panic!("{path}: {e}"))
}

/// A matrix as rows (a vector is one column).
type Rows = Vec<Vec<f64>>;

/// A JSON vector or row-major matrix.
fn matrix(v: &Value) -> Rows {
    match v.as_array().expect("array") {
        a if a.first().is_some_and(Value::is_array) => a
            .iter()
            .map(|r| {
                r.as_array()
                    .unwrap()
                    .iter()
                    .map(|x| x.as_f64().unwrap())
                    .collect()
            })
            .collect(),
        a => a.iter().map(|x| vec![x.as_f64().unwrap()]).collect(),
    }
}

fn vector(v: &Value) -> SVector<f64, NV> {
    let m = matrix(v);
    assert_eq!(m.len(), NV);
    SVector::from_fn(|i, _| m[i][0])
}

/// Max |ours − reference| / max(1, max |reference|).
fn relative_error(ours: &Rows, reference: &Rows) -> f64 {
    assert_eq!(ours.len(), reference.len());
    let mut scale: f64 = 1.0;
    let mut diff: f64 = 0.0;
    for (a, b) in ours.iter().zip(reference) {
        assert_eq!(a.len(), b.len());
        for (x, y) in a.iter().zip(b) {
            scale = scale.max(y.abs());
            // NaN fails the comparison below.
            diff = if (x - y).abs() > diff || x.is_nan() {
                (x - y).abs()
            } else {
                diff
            };
        }
    }
    diff / scale
}

fn dyn_of<const R: usize, const C: usize>(m: &SMatrix<f64, R, C>) -> Rows {
    (0..R)
        .map(|i| (0..C).map(|j| m[(i, j)]).collect())
        .collect()
}

fn check_robot(model: &Model<NV>, file: &str) {
    let fixture = load(file);
    let meta = &fixture["model"];
    // The baked table is the fixture's robot.
    let names: Vec<&str> = meta["joint_names"]
        .as_array()
        .unwrap()
        .iter()
        .map(|n| n.as_str().unwrap())
        .collect();
    let ours: Vec<&str> = model.joints.iter().map(|j| j.name).collect();
    assert_eq!(names, ours);
    let mass: f64 = model.joints.iter().map(|j| j.inertia.mass).sum();
    assert!((mass - meta["total_mass"].as_f64().unwrap()).abs() < 1e-9);
    model.validate().expect("valid model");
    let ee = model.frame_index("ee").expect("ee frame");

    let mut data = Box::new(Data::<NV>::new());
    let mut worst: Vec<(&str, f64)> = Vec::new();
    let mut record = |name: &'static str, err: f64| match worst.iter_mut().find(|(n, _)| *n == name)
    {
        Some(entry) => entry.1 = entry.1.max(err),
        None => worst.push((name, err)),
    };
    let samples = fixture["samples"].as_array().unwrap();
    assert_eq!(samples.len(), 20);
    for s in samples {
        let q = vector(&s["q"]);
        let v = vector(&s["v"]);
        let a = vector(&s["a"]);
        let tau = vector(&s["tau"]);

        forward_kinematics(model, &mut data, &q);
        let omf = frame_placement(model, &data, ee).unwrap();
        record(
            "ee_translation",
            relative_error(&dyn_of(&omf.translation), &matrix(&s["ee_translation"])),
        );
        record(
            "ee_rotation",
            relative_error(&dyn_of(&omf.rotation), &matrix(&s["ee_rotation"])),
        );
        for (key, rf) in [
            ("ee_jacobian_lwa", ReferenceFrame::LocalWorldAligned),
            ("ee_jacobian_local", ReferenceFrame::Local),
            ("ee_jacobian_world", ReferenceFrame::World),
        ] {
            let j = frame_jacobian(model, &mut data, &q, ee, rf).unwrap();
            record(key, relative_error(&dyn_of(j), &matrix(&s[key])));
        }
        let t = rnea(model, &mut data, &q, &v, &a);
        record(
            "rnea_tau",
            relative_error(&dyn_of(t), &matrix(&s["rnea_tau"])),
        );
        let m = crba(model, &mut data, &q);
        record(
            "mass_matrix",
            relative_error(&dyn_of(m), &matrix(&s["mass_matrix"])),
        );
        let n = nonlinear_effects(model, &mut data, &q, &v);
        record("nle", relative_error(&dyn_of(n), &matrix(&s["nle"])));
        let g = generalized_gravity(model, &mut data, &q);
        record(
            "gravity",
            relative_error(&dyn_of(g), &matrix(&s["gravity"])),
        );
        let ddq = aba(model, &mut data, &q, &v, &tau);
        record(
            "aba_ddq",
            relative_error(&dyn_of(ddq), &matrix(&s["aba_ddq"])),
        );
        let minv = compute_minverse(model, &mut data, &q).unwrap();
        record("minv", relative_error(&dyn_of(minv), &matrix(&s["minv"])));

        aba_derivatives(model, &mut data, &q, &v, &tau).unwrap();
        record(
            "aba_derivatives.ddq",
            relative_error(&dyn_of(&data.ddq), &matrix(&s["aba_ddq"])),
        );
        record(
            "aba_dddq_dq",
            relative_error(&dyn_of(&data.ddq_dq), &matrix(&s["aba_dddq_dq"])),
        );
        record(
            "aba_dddq_dv",
            relative_error(&dyn_of(&data.ddq_dv), &matrix(&s["aba_dddq_dv"])),
        );
        record(
            "aba_derivatives.minv",
            relative_error(&dyn_of(&data.minv), &matrix(&s["minv"])),
        );
    }
    for (name, err) in &worst {
        println!("{file}: {name:<22} max relative error {err:.2e}");
    }
    assert_eq!(worst.len(), 15, "every fixture quantity is checked");
    for (name, err) in &worst {
        assert!(
            *err <= TOLERANCE,
            "{file}: {name}: relative error {err:.3e} > {TOLERANCE:e}"
        );
    }
}

#[test]
fn mobile_iiwa14_matches_pinocchio() {
    check_robot(&MOBILE_IIWA14, "mobile_iiwa14");
}

#[test]
fn mobile_panda_matches_pinocchio() {
    check_robot(&MOBILE_PANDA, "mobile_panda");
}
