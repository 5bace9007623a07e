//! `Model<NV>`: an immutable, `const`-constructible kinematic tree of 1-DoF joints.
//!
//! Plain data only (arrays of `f64`), so that a table generated at build time from a URDF can
//! fill it in a `static`, and so that the same type can be built at run time on a host.
//! Conventions follow Pinocchio: joint `i` moves body `i`; fixed joints are folded into the
//! body of their moving ancestor; joint order is the URDF's, parents before children.

use crate::spatial::{Inertia, Se3};

/// A rigid placement `parent_T_child` as plain data: `p_parent = rotation · p_child + translation`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Placement {
    /// Rotation matrix, row-major: `rotation[row][col]`.
    pub rotation: [[f64; 3]; 3],
    /// Translation of the child origin, in parent axes (m).
    pub translation: [f64; 3],
}

impl Placement {
    /// The identity placement.
    pub const IDENTITY: Placement = Placement {
        rotation: [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]],
        translation: [0.0; 3],
    };
}

/// The kind of a 1-DoF joint and its unit axis, expressed in the joint frame.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum JointKind {
    /// Rotation about `axis` (rad).
    Revolute {
        /// Unit axis in the joint frame.
        axis: [f64; 3],
    },
    /// Translation along `axis` (m).
    Prismatic {
        /// Unit axis in the joint frame.
        axis: [f64; 3],
    },
}

/// Inertia of the body a joint moves (its own link plus every fixed-jointed descendant).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BodyInertia {
    /// Mass (kg), positive.
    pub mass: f64,
    /// Centre of mass in the joint frame (m).
    pub com: [f64; 3],
    /// Rotational inertia about the centre of mass, in joint-frame axes (kg·m²), symmetric.
    pub inertia: [[f64; 3]; 3],
}

/// Position, velocity and effort limits of one joint.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct JointLimits {
    /// Lower position limit (rad or m).
    pub lower: f64,
    /// Upper position limit (rad or m).
    pub upper: f64,
    /// Velocity limit, symmetric (rad/s or m/s).
    pub velocity: f64,
    /// Effort limit, symmetric (N·m or N).
    pub effort: f64,
}

/// One joint of the tree and the body it moves.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Joint {
    /// The URDF name of the joint.
    pub name: &'static str,
    /// Revolute or prismatic, with its axis.
    pub kind: JointKind,
    /// Index of the parent joint, `None` for a joint attached to the world.
    pub parent: Option<usize>,
    /// Placement of this joint's frame in its parent joint's frame at zero configuration.
    pub placement: Placement,
    /// Inertia of the moved body, in this joint's frame.
    pub inertia: BodyInertia,
    /// Limits from the URDF.
    pub limits: JointLimits,
}

/// An operational frame rigidly attached to a joint's body (e.g. the end effector `ee`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Frame {
    /// The URDF link name the frame stands for.
    pub name: &'static str,
    /// Index of the joint whose body carries the frame.
    pub joint: usize,
    /// Placement of the frame in that joint's frame.
    pub placement: Placement,
}

/// A kinematic tree of `NV` one-degree-of-freedom joints (so `nq = nv = NV`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Model<const NV: usize> {
    /// The robot's name from the URDF.
    pub name: &'static str,
    /// Joints in URDF order, every parent before its children.
    pub joints: [Joint; NV],
    /// Operational frames.
    pub frames: &'static [Frame],
    /// Gravity in world axes (m/s²), Pinocchio's default `(0, 0, -9.81)`.
    pub gravity: [f64; 3],
}

impl<const NV: usize> Model<NV> {
    /// Index of the frame called `name`, if the model has one.
    pub fn frame_index(&self, name: &str) -> Option<usize> {
        self.frames.iter().position(|f| f.name == name)
    }

    /// A copy of this model whose body carrying frame `frame_id` also carries the rigid body
    /// `body` (its centre of mass and rotational inertia in the frame's axes): the two spatial
    /// inertias summed at the joint origin and brought back to the centre of mass, so the result
    /// is exact. `None` for a frame the model does not have, or a total mass that is not positive.
    pub fn with_rigid_body(&self, frame_id: usize, body: &Inertia) -> Option<Model<NV>> {
        let frame = self.frames.get(frame_id)?;
        let in_joint = Se3::from_placement(&frame.placement).act_inertia(body);
        let joint = self.joints.get(frame.joint)?;
        let sum = Inertia::from_body(&joint.inertia).to_origin() + in_joint.to_origin();
        let mut out = *self;
        out.joints[frame.joint].inertia = sum.to_com()?.to_body();
        Some(out)
    }
}
