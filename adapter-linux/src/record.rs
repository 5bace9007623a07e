//! `gmlmpc run --record FILE --label KEY=VALUE,…`: one CSV row per controller tick, the
//! training data a lab collects on its own robot (`models-gen train-bank --recordings`).
//!
//! The columns (`docs/gmlmpc-cli.md`): `t` (loop time, s); `q_<joint>` and `v_<joint>`, the
//! measurement (m, rad; m/s, rad/s); `tau_<joint>`, the command (N, N·m); the task errors e_x
//! under their names of `gmlmpc_core::controller::E_X_NAMES`; then one column per label key,
//! its value on every row. The labels declare the run's environment in the estimator's terms:
//! `task` (the dataset, e.g. `carry`), `model` (the task model the rows train, e.g.
//! `carry_m1.2`), and any of `mass, ixx, iyy, izz, fs_x, fs_y, fs_z, damping, stiffness`
//! (kg, kg·m², N, N·s/m, N/m; 0 when left out).
//!
//! Writing never stops the loop: the first write error is logged and the recording ends there.

use std::fs::File;
use std::io::{BufWriter, Write};
use std::path::Path;

use gmlmpc_core::controller::{E_X_NAMES, TaskErrors};
use gmlmpc_core::multibody::Model;

use crate::config::NV;
use crate::controller::JointState;

/// The label keys a recording must have.
pub const REQUIRED_LABELS: [&str; 2] = ["task", "model"];

/// A run's labels, `KEY=VALUE` pairs in the order given.
#[derive(Clone, Debug, PartialEq)]
pub struct Labels(pub Vec<(String, String)>);

impl std::str::FromStr for Labels {
    type Err = String;

    /// `task=carry,model=carry_m1.2,mass=1.2`: keys of letters, digits and `_`, each once;
    /// values without commas.
    fn from_str(s: &str) -> Result<Self, String> {
        let mut labels = Vec::new();
        for item in s.split(',').map(str::trim).filter(|i| !i.is_empty()) {
            let (key, value) = item
                .split_once('=')
                .ok_or_else(|| format!("label `{item}`: expected KEY=VALUE"))?;
            let (key, value) = (key.trim(), value.trim());
            let ok = !key.is_empty() && key.chars().all(|c| c.is_ascii_alphanumeric() || c == '_');
            if !ok {
                return Err(format!("label `{item}`: a key is letters, digits and `_`"));
            }
            if labels.iter().any(|(k, _)| k == key) {
                return Err(format!("label `{key}` given twice"));
            }
            labels.push((key.to_owned(), value.to_owned()));
        }
        for required in REQUIRED_LABELS {
            if !labels.iter().any(|(k, _)| k == required) {
                return Err(format!("--label needs `{required}=…`"));
            }
        }
        Ok(Labels(labels))
    }
}

/// The recording of a run.
pub struct Recorder {
    out: Option<BufWriter<File>>,
    labels: String,
}

impl Recorder {
    /// Creates `path` for `model`'s joints and writes the header.
    pub fn create(path: &Path, model: &Model<NV>, labels: &Labels) -> std::io::Result<Self> {
        let mut out = BufWriter::new(File::create(path)?);
        writeln!(out, "{}", header(model, labels))?;
        let labels = labels
            .0
            .iter()
            .map(|(_, v)| v.as_str())
            .collect::<Vec<_>>()
            .join(",");
        Ok(Recorder {
            out: Some(out),
            labels,
        })
    }

    /// Appends the row of one tick.
    pub fn row(&mut self, s: &JointState<NV>, tau: &[f64; NV], e_x: &TaskErrors) {
        let Some(out) = self.out.as_mut() else {
            return;
        };
        let result = write_row(out, s, tau, e_x, &self.labels);
        if let Err(e) = result {
            log::error!(
                "--record: cannot write ({e}); the recording ends at t = {:.3} s",
                s.t
            );
            self.out = None;
        }
    }
}

impl Drop for Recorder {
    fn drop(&mut self) {
        if let Some(Err(e)) = self.out.as_mut().map(Write::flush) {
            log::error!("--record: cannot write the last rows: {e}");
        }
    }
}

fn header(model: &Model<NV>, labels: &Labels) -> String {
    let joints = |prefix: &str| {
        model
            .joints
            .iter()
            .map(|j| format!("{prefix}_{}", j.name))
            .collect::<Vec<_>>()
    };
    let mut columns = vec!["t".to_owned()];
    columns.extend(joints("q"));
    columns.extend(joints("v"));
    columns.extend(joints("tau"));
    columns.extend(E_X_NAMES.iter().map(|n| (*n).to_owned()));
    columns.extend(labels.0.iter().map(|(k, _)| k.clone()));
    columns.join(",")
}

fn write_row(
    out: &mut impl Write,
    s: &JointState<NV>,
    tau: &[f64; NV],
    e_x: &TaskErrors,
    labels: &str,
) -> std::io::Result<()> {
    write!(out, "{}", s.t)?;
    for x in s.q.iter().chain(&s.v).chain(tau).chain(&e_x.0) {
        write!(out, ",{x}")?;
    }
    writeln!(out, ",{labels}")
}

#[cfg(test)]
mod tests {
    use gmlmpc_core::robots::MOBILE_PANDA;

    use super::*;

    #[test]
    fn labels_need_task_and_model_and_refuse_bad_keys() {
        let l: Labels = "task=carry, model=carry_m1.2,mass=1.2".parse().unwrap();
        assert_eq!(l.0[2], ("mass".into(), "1.2".into()));
        assert!("mass=1.2".parse::<Labels>().unwrap_err().contains("task"));
        assert!("task=a,model=b,m a=1".parse::<Labels>().is_err());
        assert!(
            "task=a,model=b,task=c"
                .parse::<Labels>()
                .unwrap_err()
                .contains("twice")
        );
        assert!(
            "task=a,model=b,mass"
                .parse::<Labels>()
                .unwrap_err()
                .contains("KEY=VALUE")
        );
    }

    #[test]
    fn a_recording_has_its_header_and_one_row_per_tick() {
        let path = std::env::temp_dir().join(format!("gmlmpc-record-{}.csv", std::process::id()));
        let labels: Labels = "task=carry,model=carry_m1,mass=1".parse().unwrap();
        {
            let mut r = Recorder::create(&path, &MOBILE_PANDA, &labels).unwrap();
            let s = JointState {
                t: 0.05,
                q: [0.5; NV],
                v: [-0.25; NV],
            };
            let mut e = TaskErrors::ZERO;
            e.0[0] = 0.125;
            r.row(&s, &[2.0; NV], &e);
            r.row(&JointState { t: 0.1, ..s }, &[2.0; NV], &e);
        }
        let text = std::fs::read_to_string(&path).unwrap();
        let lines: Vec<&str> = text.lines().collect();
        assert_eq!(lines.len(), 3);
        let header: Vec<&str> = lines[0].split(',').collect();
        assert_eq!(header.len(), 1 + 3 * NV + E_X_NAMES.len() + 3);
        assert_eq!((header[1], header[31]), ("q_base_x", "ee_px"));
        assert_eq!(header[header.len() - 3..], ["task", "model", "mass"]);
        let row: Vec<&str> = lines[1].split(',').collect();
        assert_eq!(row.len(), header.len());
        assert_eq!(
            (row[0], row[1], row[11], row[21], row[31]),
            ("0.05", "0.5", "-0.25", "2", "0.125")
        );
        assert_eq!(row[row.len() - 3..], ["carry", "carry_m1", "1"]);
        std::fs::remove_file(&path).unwrap();
    }
}
