//! Rust source for a [`Robot`]: a `pub static NAME: Model<NV>` table for `gmlmpc-core`.
//!
//! The emitted code names `Model`, `Joint`, `JointKind`, `Placement`, `BodyInertia`,
//! `JointLimits` and `Frame` unqualified; the including module brings them into scope.
//! Floats are printed with `{:?}`, the shortest text that parses back to the same `f64`, so the
//! table holds exactly the numbers the reader computed.

use std::fmt::Write;
use std::path::{Path, PathBuf};

use crate::error::UrdfError;
use crate::geometry::{Mat3, Pose, Vec3};
use crate::robot::Robot;
use crate::urdf::JointType;

fn vec3(v: &Vec3) -> String {
    format!("[{:?}, {:?}, {:?}]", v[0], v[1], v[2])
}

fn mat3(m: &Mat3) -> String {
    format!("[{}, {}, {}]", vec3(&m[0]), vec3(&m[1]), vec3(&m[2]))
}

fn placement(p: &Pose) -> String {
    format!(
        "Placement {{ rotation: {}, translation: {} }}",
        mat3(&p.rotation),
        vec3(&p.translation)
    )
}

/// The Rust source of `pub static {static_name}: Model<NV>` (and `pub const {static_name}_NV`),
/// with doc comments; `source` names the URDF in them.
pub fn emit_model(robot: &Robot, static_name: &str, source: &str) -> String {
    let nv = robot.joints.len();
    let names: Vec<&str> = robot.joints.iter().map(|j| j.name.as_str()).collect();
    let mut s = String::new();
    // `write!` into a `String` cannot fail.
    let _ = writeln!(
        s,
        "/// Number of joints of [`{static_name}`] (`nq = nv = {nv}`).\n\
         pub const {static_name}_NV: usize = {nv};\n\n\
         /// Robot `{}` generated from `{source}`: {nv} joints ({}), {} frames, total mass {:?} kg.\n\
         #[allow(clippy::approx_constant)]\n\
         pub static {static_name}: Model<{nv}> = Model {{\n    name: {:?},\n    joints: [",
        robot.name,
        names.join(", "),
        robot.frames.len(),
        robot.total_mass(),
        robot.name,
    );
    for j in &robot.joints {
        let kind = match j.kind {
            JointType::Revolute => "Revolute",
            JointType::Prismatic => "Prismatic",
        };
        let parent = match j.parent {
            Some(p) => format!("Some({p})"),
            None => "None".to_string(),
        };
        let y = &j.inertia;
        let l = &j.limits;
        let _ = writeln!(
            s,
            "        Joint {{\n            name: {:?},\n            kind: JointKind::{kind} {{ axis: {} }},\n            \
             parent: {parent},\n            placement: {},\n            \
             inertia: BodyInertia {{ mass: {:?}, com: {}, inertia: {} }},\n            \
             limits: JointLimits {{ lower: {:?}, upper: {:?}, velocity: {:?}, effort: {:?} }},\n        }},",
            j.name,
            vec3(&j.axis),
            placement(&j.placement),
            y.mass,
            vec3(&y.com),
            mat3(&y.inertia),
            l.lower,
            l.upper,
            l.velocity,
            l.effort,
        );
    }
    let _ = writeln!(s, "    ],\n    frames: &[");
    for f in &robot.frames {
        let _ = writeln!(
            s,
            "        Frame {{ name: {:?}, joint: {}, placement: {} }},",
            f.name,
            f.joint,
            placement(&f.placement)
        );
    }
    let _ = writeln!(s, "    ],\n    gravity: {},\n}};", vec3(&robot.gravity));
    s
}

/// The name of the static generated from a URDF file: its stem upper-cased, other characters
/// than letters and digits turned into `_` (`mobile_iiwa14.urdf` → `MOBILE_IIWA14`).
pub fn static_name(path: &Path) -> Result<String, UrdfError> {
    let stem = path.file_stem().and_then(|s| s.to_str()).unwrap_or("");
    let name: String = stem
        .chars()
        .map(|c| {
            if c.is_ascii_alphanumeric() {
                c.to_ascii_uppercase()
            } else {
                '_'
            }
        })
        .collect();
    if name.starts_with(|c: char| c.is_ascii_alphabetic()) {
        Ok(name)
    } else {
        Err(UrdfError {
            file: path.display().to_string(),
            line: 0,
            element: "file name".to_string(),
            problem: "must start with a letter, to name a Rust static".to_string(),
        })
    }
}

/// The tables of every `*.urdf` in a folder (sorted by file name), ready to `include!`.
#[derive(Clone, Debug, PartialEq)]
pub struct RobotTables {
    /// Rust source: one `pub const NAME_NV` and one `pub static NAME: Model<NV>` per robot.
    pub source: String,
    /// The URDF files read, in order (for `cargo:rerun-if-changed`).
    pub files: Vec<PathBuf>,
}

/// Reads every `*.urdf` of `dir` (each must have every frame of `required_frames`) and emits
/// their tables. The first malformed file stops the run with its error.
pub fn robot_tables(dir: &Path, required_frames: &[&str]) -> Result<RobotTables, UrdfError> {
    let dir_error = |problem: String| UrdfError {
        file: dir.display().to_string(),
        line: 0,
        element: "robots folder".to_string(),
        problem,
    };
    let entries = std::fs::read_dir(dir).map_err(|e| dir_error(format!("cannot read: {e}")))?;
    let mut files = Vec::new();
    for entry in entries {
        let path = entry
            .map_err(|e| dir_error(format!("cannot read: {e}")))?
            .path();
        if path.extension().is_some_and(|e| e == "urdf") {
            files.push(path);
        }
    }
    files.sort();
    let mut source = String::new();
    let mut names: Vec<String> = Vec::new();
    for path in &files {
        let name = static_name(path)?;
        if names.contains(&name) {
            return Err(UrdfError {
                file: path.display().to_string(),
                line: 0,
                element: "file name".to_string(),
                problem: format!("gives the static `{name}` a second time"),
            });
        }
        let robot = Robot::from_urdf_file(path, required_frames)?;
        let file_name = path.file_name().and_then(|n| n.to_str()).unwrap_or("");
        source.push_str(&emit_model(&robot, &name, file_name));
        source.push('\n');
        names.push(name);
    }
    Ok(RobotTables { source, files })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn tables_of_the_project_robots() {
        let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../models/robots");
        let tables = robot_tables(&dir, &["ee"]).unwrap();
        let names: Vec<_> = tables
            .files
            .iter()
            .map(|f| f.file_name().unwrap())
            .collect();
        assert_eq!(names, ["mobile_iiwa14.urdf", "mobile_panda.urdf"]);
        for line in [
            "pub const MOBILE_IIWA14_NV: usize = 10;",
            "pub static MOBILE_IIWA14: Model<10> = Model {",
            "pub static MOBILE_PANDA: Model<10> = Model {",
            // 60 kg base box and the 0.629769 kg arm link 0 folded into one body.
            "            inertia: BodyInertia { mass: 60.629769,",
            "        Frame { name: \"ee\", joint: 9, placement: Placement { rotation: \
             [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]], translation: [0.0, 0.0, 0.107] } },",
        ] {
            assert!(tables.source.contains(line), "missing {line:?}");
        }
    }

    #[test]
    fn floats_round_trip() {
        let robot = Robot::from_urdf_file(
            &Path::new(env!("CARGO_MANIFEST_DIR")).join("../../models/robots/mobile_iiwa14.urdf"),
            &[],
        )
        .unwrap();
        let source = emit_model(&robot, "IIWA", "mobile_iiwa14.urdf");
        let com = robot.joints[2].inertia.com;
        assert!(source.contains(&format!("com: [{:?}, {:?}, {:?}]", com[0], com[1], com[2])));
        for x in com {
            assert_eq!(format!("{x:?}").parse::<f64>().unwrap(), x);
        }
    }

    #[test]
    fn static_names() {
        assert_eq!(
            static_name(Path::new("models/mobile-iiwa14.urdf")).unwrap(),
            "MOBILE_IIWA14"
        );
        assert_eq!(
            static_name(Path::new("/m/2arm.urdf"))
                .unwrap_err()
                .to_string(),
            "/m/2arm.urdf: file name: must start with a letter, to name a Rust static"
        );
        assert!(
            robot_tables(Path::new("/nonexistent/robots"), &[])
                .unwrap_err()
                .to_string()
                .starts_with("/nonexistent/robots: robots folder: cannot read: ")
        );
    }
}
