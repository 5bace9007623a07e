//! `models-gen verify-dynamics` on the project's fixtures: passes on both robots, fails with a
//! clear message when one number of a fixture is altered or the file is malformed.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

use gmlmpc_models_gen::dynamics_fixture::{QUANTITIES, TOLERANCE};
use gmlmpc_models_gen::{verify_dynamics, verify_model};
use serde_json::Value;

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("..")
}

fn urdf(robot: &str) -> PathBuf {
    root().join(format!("models/robots/{robot}.urdf"))
}

fn fixture(robot: &str) -> PathBuf {
    root().join(format!("tests/fixtures/dynamics/{robot}.json"))
}

fn verify(urdf: &Path, fixtures: &Path) -> Output {
    Command::new(env!("CARGO_BIN_EXE_models-gen"))
        .arg("verify-dynamics")
        .arg("--urdf")
        .arg(urdf)
        .arg("--fixtures")
        .arg(fixtures)
        .output()
        .expect("models-gen runs")
}

/// A change to a fixture's JSON.
type Edit = fn(&mut Value);

fn text(bytes: &[u8]) -> String {
    String::from_utf8_lossy(bytes).into_owned()
}

/// A copy of a robot's fixture with `edit` applied, in this test's temporary folder.
fn altered(robot: &str, name: &str, edit: impl FnOnce(&mut Value)) -> PathBuf {
    let mut json: Value =
        serde_json::from_str(&std::fs::read_to_string(fixture(robot)).unwrap()).unwrap();
    edit(&mut json);
    let path = Path::new(env!("CARGO_TARGET_TMPDIR")).join(name);
    std::fs::write(&path, serde_json::to_string(&json).unwrap()).unwrap();
    path
}

#[test]
fn both_fixtures_pass_through_the_library() {
    for robot in ["mobile_iiwa14", "mobile_panda"] {
        let report = verify_dynamics(&urdf(robot), &fixture(robot)).unwrap();
        assert_eq!(report.robot, robot);
        assert_eq!(report.samples, 20);
        assert_eq!(report.errors.len(), QUANTITIES.len());
        assert!(report.failures(TOLERANCE).is_empty(), "{report:?}");
    }
}

#[test]
fn the_baked_tables_pass_too() {
    use gmlmpc_core::robots::{MOBILE_IIWA14, MOBILE_PANDA};
    for (model, robot) in [
        (&MOBILE_IIWA14, "mobile_iiwa14"),
        (&MOBILE_PANDA, "mobile_panda"),
    ] {
        let report = verify_model(model, &fixture(robot)).unwrap();
        assert!(report.failures(TOLERANCE).is_empty(), "{report:?}");
    }
    let wrong = verify_model(&MOBILE_PANDA, &fixture("mobile_iiwa14")).unwrap_err();
    assert!(wrong.to_string().ends_with(
        "model.joint_names[3] is `iiwa_joint_1`, but joint 3 of mobile_panda is `panda_joint1`"
    ));
}

#[test]
fn both_fixtures_pass_on_the_command_line() {
    for robot in ["mobile_iiwa14", "mobile_panda"] {
        let out = verify(&urdf(robot), &fixture(robot));
        let stdout = text(&out.stdout);
        assert!(out.status.success(), "{stdout}{}", text(&out.stderr));
        for quantity in QUANTITIES {
            let line = stdout
                .lines()
                .find(|l| l.starts_with(&format!("{quantity} ")))
                .unwrap_or_else(|| panic!("no row for {quantity} in\n{stdout}"));
            assert!(line.ends_with(" ok"), "{line}");
        }
        assert!(stdout.contains("all 13 quantities within 1e-9"), "{stdout}");
    }
}

#[test]
fn one_altered_number_fails() {
    let path = altered("mobile_panda", "panda_altered.json", |json| {
        let x = &mut json["samples"][7]["mass_matrix"][2][5];
        *x = Value::from(x.as_f64().unwrap() + 1e-6);
    });
    let out = verify(&urdf("mobile_panda"), &path);
    assert_eq!(out.status.code(), Some(1));
    let stdout = text(&out.stdout);
    let row = stdout
        .lines()
        .find(|l| l.starts_with("mass_matrix "))
        .unwrap();
    assert!(row.ends_with(" FAIL"), "{row}");
    assert_eq!(
        stdout.lines().filter(|l| l.ends_with(" FAIL")).count(),
        1,
        "{stdout}"
    );
    assert_eq!(
        text(&out.stderr),
        "error: 1 exceeds the tolerance 1e-9: mass_matrix\n"
    );
}

#[test]
fn bad_files_give_one_line() {
    let cases: [(&str, Edit, &str); 3] = [
        (
            "missing_field.json",
            |json| {
                json["samples"][3].as_object_mut().unwrap().remove("minv");
            },
            "samples[3]: missing field `minv`",
        ),
        (
            "short_vector.json",
            |json| {
                json["samples"][0]["q"].as_array_mut().unwrap().pop();
            },
            "samples[0].q: expected a list of 10 numbers",
        ),
        (
            "wrong_frame.json",
            |json| json["model"]["ee_frame"]["name"] = Value::from("tool0"),
            "model.ee_frame `tool0` is not a frame of",
        ),
    ];
    for (name, edit, message) in cases {
        let path = altered("mobile_iiwa14", name, edit);
        let out = verify(&urdf("mobile_iiwa14"), &path);
        assert_eq!(out.status.code(), Some(2), "{name}");
        let stderr = text(&out.stderr);
        assert_eq!(stderr.lines().count(), 1, "{stderr}");
        assert!(
            stderr.starts_with("error: ") && stderr.contains(message),
            "{stderr}"
        );
    }
    let truncated = Path::new(env!("CARGO_TARGET_TMPDIR")).join("truncated.json");
    let full = std::fs::read_to_string(fixture("mobile_iiwa14")).unwrap();
    std::fs::write(&truncated, &full[..full.len() / 2]).unwrap();
    let out = verify(&urdf("mobile_iiwa14"), &truncated);
    assert_eq!(out.status.code(), Some(2));
    let stderr = text(&out.stderr);
    assert!(
        stderr.contains("truncated.json: not valid JSON: "),
        "{stderr}"
    );
    assert_eq!(stderr.lines().count(), 1);
    // The fixture of another robot: the joint names differ.
    let out = verify(&urdf("mobile_panda"), &fixture("mobile_iiwa14"));
    assert_eq!(out.status.code(), Some(2));
    assert!(text(&out.stderr).contains("model.joint_names[3] is `iiwa_joint_1`"));
}
