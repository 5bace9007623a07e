//! `models-gen train-bank --recordings FILE…`: recordings of `gmlmpc run --record` as a
//! collection, the layout `gmlmpc-sim collect` writes, so that a bank trains on a robot's own
//! runs. Each recording is a run of one task model: its `task` and `model` labels name the
//! dataset and the model, its environment labels (`mass, ixx, iyy, izz, fs_x, fs_y, fs_z,
//! damping, stiffness`, 0 when absent) are every row's `a` and known b and κ, and its e_x
//! columns are copied. A model's recordings are concatenated: like a row of Table I they may
//! vary `a` (e.g. the carried mass), but share the task and the known b and κ. Every row is
//! standardMPC's (`alpha` 0).

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use gmlmpc_core::adapt::ParamMap;
use gmlmpc_core::controller::E_X_NAMES;

/// The environment columns of a dataset row, from the labels.
const ENVIRONMENT: [&str; 9] = ParamMap::ALL_NAMES;

/// One recording, read.
struct Recording {
    task: String,
    model: String,
    environment: [f64; 9],
    /// `t` and the e_x columns, per row.
    rows: Vec<String>,
}

/// Writes the collection of `recordings` into `data`: `<task>.csv` per task and `models.csv`.
pub fn write_collection(recordings: &[PathBuf], data: &Path) -> Result<(), String> {
    let mut models: Vec<(String, String, [f64; 9])> = Vec::new();
    let mut datasets: BTreeMap<String, String> = BTreeMap::new();
    for path in recordings {
        let r = read(path)?;
        let known = |e: &[f64; 9]| (e[7], e[8]);
        let index = match models.iter().position(|(_, m, _)| *m == r.model) {
            Some(i) if models[i].0 != r.task || known(&models[i].2) != known(&r.environment) => {
                return Err(format!(
                    "{}: model `{}` recorded before with another task or damping and stiffness",
                    path.display(),
                    r.model
                ));
            }
            Some(i) => i,
            None => {
                models.push((r.task.clone(), r.model.clone(), r.environment));
                models.len() - 1
            }
        };
        let text = datasets.entry(r.task.clone()).or_insert_with(|| {
            let mut h = vec!["model", "alpha", "t"];
            h.extend(ENVIRONMENT);
            h.extend(E_X_NAMES);
            h.join(",") + "\n"
        });
        let env: Vec<String> = r.environment.iter().map(f64::to_string).collect();
        for row in &r.rows {
            let (t, e_x) = row.split_once(',').unwrap_or((row, ""));
            *text += &format!("{index},0,{t},{},{e_x}\n", env.join(","));
        }
    }
    std::fs::create_dir_all(data).map_err(|e| format!("{}: {e}", data.display()))?;
    let write = |p: PathBuf, text: &str| {
        std::fs::write(&p, text).map_err(|e| format!("{}: {e}", p.display()))
    };
    for (task, text) in &datasets {
        write(data.join(format!("{task}.csv")), text)?;
    }
    let mut manifest = String::from("name,task,model,damping,stiffness\n");
    for (n, (task, model, env)) in models.iter().enumerate() {
        manifest += &format!("{model},{task},{n},{},{}\n", env[7], env[8]);
    }
    write(data.join("models.csv"), &manifest)
}

/// Reads a recording: its labels and, per row, `t` and e_x joined by commas.
fn read(path: &Path) -> Result<Recording, String> {
    let at = |line: usize, m: String| format!("{}:{line}: {m}", path.display());
    let text = std::fs::read_to_string(path).map_err(|e| format!("{}: {e}", path.display()))?;
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().unwrap_or("").split(',').collect();
    let column = |name: &str| header.iter().position(|c| *c == name);
    let need = |name: &str| column(name).ok_or_else(|| at(1, format!("no column `{name}`")));
    let t = need("t")?;
    let e_x: Vec<usize> = E_X_NAMES
        .iter()
        .map(|n| need(n))
        .collect::<Result<_, _>>()?;
    let (task, model) = (need("task")?, need("model")?);
    let environment: Vec<Option<usize>> = ENVIRONMENT.iter().map(|n| column(n)).collect();
    let mut recording: Option<Recording> = None;
    let mut rows = Vec::new();
    for (i, line) in lines.enumerate() {
        let n = i + 2;
        let cells: Vec<&str> = line.split(',').collect();
        if cells.len() != header.len() {
            return Err(at(
                n,
                format!("{} columns, the header has {}", cells.len(), header.len()),
            ));
        }
        let number = |c: usize| match cells[c].parse::<f64>() {
            Ok(x) if x.is_finite() => Ok(x),
            _ => Err(at(
                n,
                format!("{}: `{}` is not a finite number", header[c], cells[c]),
            )),
        };
        number(t)?;
        let mut env = [0.0; 9];
        for (k, c) in environment.iter().enumerate() {
            if let Some(c) = *c {
                env[k] = number(c)?;
            }
        }
        let mut row = cells[t].to_owned();
        for &c in &e_x {
            number(c)?;
            row.push(',');
            row.push_str(cells[c]);
        }
        rows.push(row);
        let labels = (cells[task], cells[model], env);
        match &recording {
            None => {
                recording = Some(Recording {
                    task: labels.0.to_owned(),
                    model: labels.1.to_owned(),
                    environment: env,
                    rows: Vec::new(),
                })
            }
            Some(r) if (r.task.as_str(), r.model.as_str(), r.environment) != labels => {
                return Err(at(n, "the labels change within the recording".into()));
            }
            Some(_) => {}
        }
    }
    let mut recording = recording.ok_or_else(|| at(2, "no rows".into()))?;
    recording.rows = rows;
    Ok(recording)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn recording(dir: &Path, name: &str, labels: &str, values: &str, rows: usize) -> PathBuf {
        let e_x = E_X_NAMES.join(",");
        let mut text = format!("t,q_base_x,{e_x},{labels}\n");
        for k in 0..rows {
            let e: Vec<String> = (0..E_X_NAMES.len()).map(|j| format!("{}", k + j)).collect();
            text += &format!("{},0.5,{},{values}\n", k as f64 * 0.05, e.join(","));
        }
        let path = dir.join(name);
        std::fs::write(&path, text).unwrap();
        path
    }

    #[test]
    fn recordings_become_a_collection() {
        let dir = std::env::temp_dir().join(format!("recordings-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let a = recording(&dir, "a.csv", "task,model,mass", "carry,carry_m1,1.5", 3);
        let b = recording(
            &dir,
            "b.csv",
            "task,model,fs_x,damping",
            "push,pull_a,-4,2",
            2,
        );
        let data = dir.join("data");
        write_collection(&[a.clone(), b, a.clone()], &data).unwrap();
        let manifest = std::fs::read_to_string(data.join("models.csv")).unwrap();
        assert_eq!(
            manifest,
            "name,task,model,damping,stiffness\ncarry_m1,carry,0,0,0\npull_a,push,1,2,0\n"
        );
        let carry = std::fs::read_to_string(data.join("carry.csv")).unwrap();
        let lines: Vec<&str> = carry.lines().collect();
        assert_eq!(lines.len(), 1 + 6, "two recordings of 3 rows");
        assert!(lines[0].starts_with("model,alpha,t,mass,ixx"));
        assert!(
            lines[1].starts_with("0,0,0,1.5,0,0,0,0,0,0,0,0,0,1,2,"),
            "{}",
            lines[1]
        );
        let heavier = recording(&dir, "c.csv", "task,model,mass", "carry,carry_m1,3", 1);
        write_collection(&[a.clone(), heavier], &data).unwrap();
        let carry = std::fs::read_to_string(data.join("carry.csv")).unwrap();
        assert!(carry.lines().nth(4).unwrap().starts_with("0,0,0,3,"));
        let bad = recording(&dir, "e.csv", "task,model,damping", "carry,carry_m1,3", 1);
        let e = write_collection(&[a, bad], &data).unwrap_err();
        assert!(e.contains("another task or damping and stiffness"), "{e}");
        let nan = recording(&dir, "d.csv", "task,model,mass", "carry,x,NaN", 1);
        assert!(
            write_collection(&[nan], &data)
                .unwrap_err()
                .contains(":2: mass")
        );
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
