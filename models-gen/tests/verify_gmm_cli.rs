//! `models-gen verify-gmm`: passes on the public fixtures, fails (non-zero exit, one line) on a
//! fixture whose reference is off and on a file that is not a fixture.

use std::path::{Path, PathBuf};
use std::process::Command;

fn fixtures() -> PathBuf {
    Path::new(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../tests/fixtures/gmm"
    ))
    .to_path_buf()
}

fn verify(files: &[PathBuf]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_models-gen"))
        .arg("verify-gmm")
        .arg("--fixtures")
        .args(files)
        .output()
        .unwrap()
}

fn temp(name: &str, text: &str) -> PathBuf {
    let path = std::env::temp_dir().join(format!("gmlmpc-verify-{}-{name}", std::process::id()));
    std::fs::write(&path, text).unwrap();
    path
}

#[test]
fn the_public_fixtures_pass() {
    let files: Vec<PathBuf> = [
        "eval_i_d31_K4.json",
        "eval_ii_d6_K1.json",
        "eval_iii_d10_K8.json",
    ]
    .iter()
    .map(|f| fixtures().join(f))
    .collect();
    let out = verify(&files);
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(
        out.status.success(),
        "{stdout}{}",
        String::from_utf8_lossy(&out.stderr)
    );
    for q in [
        "loglik",
        "resp",
        "log_resp",
        "marginal_loglik",
        "gmr_weights",
        "gmr_mean",
        "gmr_cov",
        "window.mean_loglik",
    ] {
        assert!(
            stdout
                .lines()
                .any(|l| l.starts_with(&format!("{q} ")) && l.ends_with("yes")),
            "{q}: {stdout}"
        );
    }
}

#[test]
fn a_reference_off_by_more_than_the_tolerance_fails() {
    let text = std::fs::read_to_string(fixtures().join("eval_ii_d6_K1.json")).unwrap();
    let mut f: serde_json::Value = serde_json::from_str(&text).unwrap();
    let gmr_mean = f["gmr_mean"][5][1].as_f64().unwrap();
    f["gmr_mean"][5][1] = (gmr_mean * (1.0 + 1e-6) + 1e-6).into();
    let path = temp("off.json", &f.to_string());
    let out = verify(std::slice::from_ref(&path));
    std::fs::remove_file(&path).unwrap();
    assert_eq!(out.status.code(), Some(1));
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(
        stdout
            .lines()
            .any(|l| l.starts_with("gmr_mean ") && l.ends_with("NO")),
        "{stdout}"
    );
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(stderr.lines().count(), 1, "{stderr}");
    assert!(stderr.contains("over tolerance"), "{stderr}");
}

#[test]
fn a_file_that_is_not_a_fixture_is_one_error_line() {
    for (name, text) in [
        ("notjson.json", "{"),
        ("format.json", "{\"format\": \"other\"}"),
    ] {
        let path = temp(name, text);
        let out = verify(std::slice::from_ref(&path));
        std::fs::remove_file(&path).unwrap();
        assert_eq!(out.status.code(), Some(1));
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert_eq!(stderr.lines().count(), 1, "{stderr}");
        assert!(stderr.contains(&path.display().to_string()), "{stderr}");
    }
    let out = verify(&[PathBuf::from("/nonexistent/fixture.json")]);
    assert_eq!(out.status.code(), Some(1));
}
