//! The user's reference: a CSV file of timed joint waypoints, followed by the MPC through
//! [`JointPathReference`](gmlmpc_core::reference::JointPathReference) (minimum-jerk segments at
//! rest at every waypoint; the end effector's motion from forward kinematics).
//!
//! The format (`docs/gmlmpc-cli.md`): lines starting with `#` and blank lines are ignored; the
//! first other line is the header `t,<joint>,…` naming every joint of the robot model in its
//! order (base first: `base_x`, `base_y`, `base_yaw`); each further line is a waypoint, its time
//! in seconds from the start of the loop, strictly increasing, then one position per joint (m
//! for prismatic, rad for revolute joints). Every value must be a finite number.
//!
//! A bad file is refused whole with one line naming its row (the file's line number) and column
//! (1-based, with the column's name):
//!
//! ```
//! use gmlmpc_adapter_linux::reference::parse;
//! use gmlmpc_core::robots::MOBILE_PANDA;
//! let header = "t,base_x,base_y,base_yaw,panda_joint1,panda_joint2,panda_joint3,\
//!               panda_joint4,panda_joint5,panda_joint6,panda_joint7";
//! let text = format!("{header}\n0,0,0,0,0,0,0,-1.5,0,1.5,0.8\n2,0.5,0,0,0,0,0,-1.5,0,1.5,x\n");
//! let e = parse(&text, &MOBILE_PANDA).unwrap_err();
//! assert_eq!(e.to_string(), "row 3, column 11 (panda_joint7): `x` is not a number");
//! ```

use std::path::Path;

use gmlmpc_core::multibody::Model;
use nalgebra::SVector;

use crate::config::NV;

/// Timed joint waypoints `(t, q)`, as a file holds them.
pub type Waypoints = Vec<(f64, SVector<f64, NV>)>;

/// Why a reference file is refused.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum ReferenceFileError {
    /// The file could not be read.
    #[error("cannot read reference {path}: {message}")]
    Io {
        /// The path given.
        path: String,
        /// The OS error.
        message: String,
    },
    /// No header line.
    #[error("no header line (expected `t,{0}`)")]
    NoHeader(String),
    /// A header column that is not the expected one.
    #[error("row {row}, column {column}: header `{found}`, expected `{expected}`")]
    Header {
        /// The file's line number.
        row: usize,
        /// 1-based column.
        column: usize,
        /// What the file has.
        found: String,
        /// What the robot model needs there.
        expected: String,
    },
    /// A row with the wrong number of columns.
    #[error("row {row}: {found} columns, expected {expected}")]
    Width {
        /// The file's line number.
        row: usize,
        /// Columns found.
        found: usize,
        /// Columns expected.
        expected: usize,
    },
    /// A value that is not a finite number, or a time not after the previous row's.
    #[error("row {row}, column {column} ({name}): {problem}")]
    Value {
        /// The file's line number.
        row: usize,
        /// 1-based column.
        column: usize,
        /// The column's name.
        name: String,
        /// What is wrong.
        problem: String,
    },
    /// A header and no waypoint.
    #[error("no waypoint rows")]
    Empty,
    /// One of the above, in a file.
    #[error("reference {path}: {error}")]
    InFile {
        /// The path given.
        path: String,
        /// What is wrong with it.
        error: Box<ReferenceFileError>,
    },
}

/// Reads and parses the reference file at `path` for `model` ([`parse`]).
pub fn load(path: &Path, model: &Model<NV>) -> Result<Waypoints, ReferenceFileError> {
    let shown = path.display().to_string();
    let text = std::fs::read_to_string(path).map_err(|e| ReferenceFileError::Io {
        path: shown.clone(),
        message: e.to_string(),
    })?;
    parse(&text, model).map_err(|error| ReferenceFileError::InFile {
        path: shown,
        error: Box::new(error),
    })
}

/// Parses reference `text` for `model`: the header must name the model's joints in order.
pub fn parse(text: &str, model: &Model<NV>) -> Result<Waypoints, ReferenceFileError> {
    let names: Vec<&str> = std::iter::once("t")
        .chain(model.joints.iter().map(|j| j.name))
        .collect();
    let mut rows = text
        .lines()
        .enumerate()
        .map(|(i, line)| (i + 1, line.trim()))
        .filter(|(_, line)| !line.is_empty() && !line.starts_with('#'));
    let (row, header) = rows
        .next()
        .ok_or_else(|| ReferenceFileError::NoHeader(names[1..].join(",")))?;
    check_header(row, header, &names)?;
    let mut points = Waypoints::new();
    for (row, line) in rows {
        let point = waypoint(row, line, &names)?;
        if let Some(&(previous, _)) = points.last()
            && point.0 <= previous
        {
            return Err(value_error(
                row,
                0,
                &names,
                format!(
                    "time {} is not after the previous row's {previous}",
                    point.0
                ),
            ));
        }
        points.push(point);
    }
    if points.is_empty() {
        return Err(ReferenceFileError::Empty);
    }
    Ok(points)
}

/// The comma-separated cells of `line`, one per column of `names`.
fn cells<'l>(
    row: usize,
    line: &'l str,
    names: &[&str],
) -> Result<Vec<&'l str>, ReferenceFileError> {
    let cells: Vec<&str> = line.split(',').map(str::trim).collect();
    if cells.len() != names.len() {
        return Err(ReferenceFileError::Width {
            row,
            found: cells.len(),
            expected: names.len(),
        });
    }
    Ok(cells)
}

fn check_header(row: usize, header: &str, names: &[&str]) -> Result<(), ReferenceFileError> {
    let found = cells(row, header, names)?;
    match found.iter().zip(names).position(|(f, n)| f != n) {
        Some(i) => Err(ReferenceFileError::Header {
            row,
            column: i + 1,
            found: found[i].to_owned(),
            expected: names[i].to_owned(),
        }),
        None => Ok(()),
    }
}

fn waypoint(
    row: usize,
    line: &str,
    names: &[&str],
) -> Result<(f64, SVector<f64, NV>), ReferenceFileError> {
    let mut values = [0.0; NV + 1];
    for (i, cell) in cells(row, line, names)?.iter().enumerate() {
        values[i] = match cell.parse::<f64>() {
            Ok(x) if x.is_finite() => x,
            Ok(_) => {
                return Err(value_error(
                    row,
                    i,
                    names,
                    format!("`{cell}` is not finite"),
                ));
            }
            Err(_) => {
                return Err(value_error(
                    row,
                    i,
                    names,
                    format!("`{cell}` is not a number"),
                ));
            }
        };
    }
    Ok((values[0], SVector::from_fn(|j, _| values[j + 1])))
}

fn value_error(row: usize, index: usize, names: &[&str], problem: String) -> ReferenceFileError {
    ReferenceFileError::Value {
        row,
        column: index + 1,
        name: names[index].to_owned(),
        problem,
    }
}

/// `points` as reference-file text for `model` (the header, then one row per waypoint, every
/// value written so that it parses back to the same `f64`).
pub fn write(points: &[(f64, SVector<f64, NV>)], model: &Model<NV>) -> String {
    let mut out = String::from("t");
    for j in &model.joints {
        out.push(',');
        out.push_str(j.name);
    }
    out.push('\n');
    for (t, q) in points {
        out.push_str(&t.to_string());
        for x in q.iter() {
            out.push(',');
            out.push_str(&x.to_string());
        }
        out.push('\n');
    }
    out
}

#[cfg(test)]
mod tests {
    use gmlmpc_core::robots::MOBILE_PANDA;

    use super::*;

    fn points() -> Waypoints {
        vec![
            (0.0, SVector::repeat(0.1)),
            (1.5, SVector::from_fn(|i, _| 0.01 * i as f64 - 0.3)),
            (4.0, SVector::repeat(-1.0 / 3.0)),
        ]
    }

    #[test]
    fn a_written_reference_reads_back_exactly() {
        let text = write(&points(), &MOBILE_PANDA);
        assert_eq!(parse(&text, &MOBILE_PANDA).unwrap(), points());
        let commented = format!("# a comment\n\n{text}");
        assert_eq!(parse(&commented, &MOBILE_PANDA).unwrap(), points());
    }

    /// Every refusal names its row (the file's line) and, for a value, its column.
    #[test]
    fn bad_files_are_refused_with_row_and_column() {
        let good = write(&points(), &MOBILE_PANDA);
        let lines: Vec<&str> = good.lines().collect();
        let with = |row: usize, line: &str| {
            let mut l = lines.clone();
            l[row - 1] = line;
            parse(&l.join("\n"), &MOBILE_PANDA).unwrap_err().to_string()
        };
        let header = lines[0].replace("base_yaw", "base_yaw2");
        assert_eq!(
            with(1, &header),
            "row 1, column 4: header `base_yaw2`, expected `base_yaw`"
        );
        assert_eq!(with(3, "1.5,0,0"), "row 3: 3 columns, expected 11");
        let nan = lines[2].replacen(",-0.3,", ",NaN,", 1);
        assert_eq!(
            with(3, &nan),
            "row 3, column 2 (base_x): `NaN` is not finite"
        );
        let early = lines[3].replacen("4,", "1.5,", 1);
        assert_eq!(
            with(4, &early),
            "row 4, column 1 (t): time 1.5 is not after the previous row's 1.5"
        );
        assert_eq!(
            parse(lines[0], &MOBILE_PANDA).unwrap_err(),
            ReferenceFileError::Empty
        );
        assert!(matches!(
            parse("# only a comment\n", &MOBILE_PANDA),
            Err(ReferenceFileError::NoHeader(_))
        ));
    }

    #[test]
    fn a_missing_file_names_its_path() {
        let e = load(Path::new("/nonexistent/ref.csv"), &MOBILE_PANDA).unwrap_err();
        assert!(
            e.to_string()
                .starts_with("cannot read reference /nonexistent/ref.csv")
        );
    }
}
