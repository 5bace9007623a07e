//! # gmlmpc-urdf-loader
//!
//! Run-time robot loading: a URDF file to a `Model<NV>`, through the same reader
//! (`gmlmpc-codegen`) that bakes the `gmlmpc_core::robots` tables at build time, so both give
//! identical models. A crate of its own beside codegen (which cannot depend on core, whose
//! build script uses it), so that the simulator loads robots without the trainer.
//!
//! `Model` holds `&'static str` names and a `&'static [Frame]` (it is plain data meant for
//! `static` tables), so a loaded model **leaks** its names and frames: a few hundred bytes per
//! call, meant for a model loaded once per process (a tool, a simulator, a controller start-up),
//! not in a loop.

use std::fmt;
use std::path::Path;

use gmlmpc_codegen::{JointType, Robot, UrdfError, geometry::Pose};
use gmlmpc_core::multibody::{
    BodyInertia, Frame, Joint, JointKind, JointLimits, Model, ModelError, Placement,
};

/// Why a robot could not be loaded.
#[derive(Clone, Debug, PartialEq)]
pub enum LoadError {
    /// The URDF is unreadable, malformed or unsupported.
    Urdf(UrdfError),
    /// The robot has another number of joints than the `Model<NV>` asked for.
    JointCount {
        /// The URDF file.
        file: String,
        /// `NV`.
        expected: usize,
        /// Revolute and prismatic joints in the file.
        found: usize,
    },
    /// The model fails `Model::validate` (cannot happen for a model the reader accepted, but
    /// the algorithms rely on it, so every loader checks).
    Invalid {
        /// The URDF file.
        file: String,
        /// The failed check.
        error: ModelError,
    },
}

impl fmt::Display for LoadError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            LoadError::Urdf(e) => e.fmt(f),
            LoadError::JointCount {
                file,
                expected,
                found,
            } => write!(
                f,
                "{file}: the robot has {found} moving joints, but a model with {expected} was asked for"
            ),
            LoadError::Invalid { file, error } => write!(f, "{file}: invalid model: {error}"),
        }
    }
}

impl std::error::Error for LoadError {}

impl From<UrdfError> for LoadError {
    fn from(e: UrdfError) -> Self {
        LoadError::Urdf(e)
    }
}

/// Loads the robot of a URDF file as a `Model<NV>` that passes `Model::validate` (see the
/// module doc: names and frames leak).
///
/// ```
/// let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../../models/robots/mobile_panda.urdf");
/// let model = gmlmpc_urdf_loader::load_urdf::<10>(path.as_ref()).unwrap();
/// assert_eq!(model, gmlmpc_core::robots::MOBILE_PANDA);
/// let err = gmlmpc_urdf_loader::load_urdf::<7>(path.as_ref()).unwrap_err();
/// assert!(err.to_string().ends_with("the robot has 10 moving joints, but a model with 7 was asked for"));
/// ```
pub fn load_urdf<const NV: usize>(path: &Path) -> Result<Model<NV>, LoadError> {
    load_urdf_with_frames(path, &[])
}

/// [`load_urdf`], also requiring every link of `required_frames` (e.g. `["ee"]`) to be a frame
/// carried by a joint.
pub fn load_urdf_with_frames<const NV: usize>(
    path: &Path,
    required_frames: &[&str],
) -> Result<Model<NV>, LoadError> {
    let robot = Robot::from_urdf_file(path, required_frames)?;
    let file = || path.display().to_string();
    let model = model_from_robot(&robot).ok_or_else(|| LoadError::JointCount {
        file: file(),
        expected: NV,
        found: robot.joints.len(),
    })?;
    model.validate().map_err(|error| LoadError::Invalid {
        file: file(),
        error,
    })?;
    Ok(model)
}

/// The `Model<NV>` of a robot description, `None` if it does not have exactly `NV` joints.
/// Leaks the names and frames (see the module doc).
pub fn model_from_robot<const NV: usize>(robot: &Robot) -> Option<Model<NV>> {
    if robot.joints.len() != NV {
        return None;
    }
    let joints = core::array::from_fn(|i| {
        let j = &robot.joints[i];
        let y = &j.inertia;
        Joint {
            name: leak(&j.name),
            kind: match j.kind {
                JointType::Revolute => JointKind::Revolute { axis: j.axis },
                JointType::Prismatic => JointKind::Prismatic { axis: j.axis },
            },
            parent: j.parent,
            placement: placement(&j.placement),
            inertia: BodyInertia {
                mass: y.mass,
                com: y.com,
                inertia: y.inertia,
            },
            limits: JointLimits {
                lower: j.limits.lower,
                upper: j.limits.upper,
                velocity: j.limits.velocity,
                effort: j.limits.effort,
            },
        }
    });
    let frames: Vec<Frame> = robot
        .frames
        .iter()
        .map(|f| Frame {
            name: leak(&f.name),
            joint: f.joint,
            placement: placement(&f.placement),
        })
        .collect();
    Some(Model {
        name: leak(&robot.name),
        joints,
        frames: Box::leak(frames.into_boxed_slice()),
        gravity: robot.gravity,
    })
}

fn leak(s: &str) -> &'static str {
    Box::leak(s.to_owned().into_boxed_str())
}

fn placement(p: &Pose) -> Placement {
    Placement {
        rotation: p.rotation,
        translation: p.translation,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn robot_path(file: &str) -> std::path::PathBuf {
        Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("../../models/robots")
            .join(file)
    }

    #[test]
    fn run_time_models_equal_the_baked_tables() {
        let iiwa = load_urdf_with_frames::<10>(&robot_path("mobile_iiwa14.urdf"), &["ee"]).unwrap();
        assert_eq!(iiwa, gmlmpc_core::robots::MOBILE_IIWA14);
        let panda = load_urdf::<10>(&robot_path("mobile_panda.urdf")).unwrap();
        assert_eq!(panda, gmlmpc_core::robots::MOBILE_PANDA);
    }

    #[test]
    fn errors_are_one_line() {
        let wrong = load_urdf::<9>(&robot_path("mobile_iiwa14.urdf")).unwrap_err();
        assert!(matches!(
            wrong,
            LoadError::JointCount {
                expected: 9,
                found: 10,
                ..
            }
        ));
        let missing = load_urdf::<10>(Path::new("/nonexistent/robot.urdf")).unwrap_err();
        let text = missing.to_string();
        assert!(
            text.starts_with("/nonexistent/robot.urdf: file: cannot read: "),
            "{text}"
        );
        assert!(!text.contains('\n'));
        let frame = load_urdf_with_frames::<10>(&robot_path("mobile_panda.urdf"), &["tcp"]);
        assert!(
            frame
                .unwrap_err()
                .to_string()
                .ends_with("required frame `tcp` does not exist (no <link name=\"tcp\">)")
        );
    }
}
