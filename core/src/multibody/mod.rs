//! The kinematic tree of a robot (`Model`), the checks it must pass (`Model::validate`), and the
//! workspace of the algorithms (`Data`).

mod data;
mod model;
mod validate;

pub use data::{Data, InertiaVariation};
pub use model::{BodyInertia, Frame, Joint, JointKind, JointLimits, Model, Placement};
pub use validate::ModelError;
