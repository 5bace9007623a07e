//! The kinematic tree of a robot (`Model`) and, later, the workspace of the algorithms (`Data`).

mod model;

pub use model::{BodyInertia, Frame, Joint, JointKind, JointLimits, Model, Placement};
