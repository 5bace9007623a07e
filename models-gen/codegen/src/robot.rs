//! The intermediate robot description: the kinematic tree of moving joints that a `Model<NV>`
//! is filled from, built from URDF records the way Pinocchio's `buildModelFromUrdf` builds its
//! model (fixed base, no root joint).
//!
//! - Joints are numbered depth-first from the root link; siblings are visited in the order of
//!   their joint names (urdfdom keeps joints in a name-sorted map, so this is Pinocchio's order;
//!   for a serial chain it is simply the chain order).
//! - A fixed joint is folded into the body of its nearest moving ancestor: the child link's
//!   inertia is moved into that joint's frame and summed with Pinocchio's
//!   `InertiaTpl::operator+`, and the placements of the fixed joints are composed.
//! - Every link carried by a moving joint becomes one operational frame, placed in that joint's
//!   frame (the link a joint moves has the identity placement). Links rigidly attached to the
//!   world (the root, and its fixed descendants) carry no joint and give no frame.
//! - Links a moving joint carries must have an `<inertial>`; massless links are allowed only at
//!   the end of fixed joints (such as an end-effector frame `ee`).

use std::collections::HashMap;

use crate::error::UrdfError;
use crate::geometry::{Inertia, Pose, Vec3};
use crate::urdf::{self, JointType, Limits, RawRobot, site_error};

/// Gravity in world axes (m/s²): Pinocchio's default.
pub const GRAVITY: Vec3 = [0.0, 0.0, -9.81];

/// One moving joint and the body it carries.
#[derive(Clone, Debug, PartialEq)]
pub struct RobotJoint {
    /// The URDF joint name.
    pub name: String,
    /// Revolute or prismatic.
    pub kind: JointType,
    /// Unit axis in the joint frame.
    pub axis: Vec3,
    /// Index of the parent moving joint, `None` when the joint hangs from the world.
    pub parent: Option<usize>,
    /// Placement of the joint frame in the parent joint's frame (or in the world).
    pub placement: Pose,
    /// Inertia of the carried body (its link and all fixed-jointed descendants), joint frame.
    pub inertia: Inertia,
    /// Position, velocity and effort limits.
    pub limits: Limits,
}

/// An operational frame: one link carried by a moving joint.
#[derive(Clone, Debug, PartialEq)]
pub struct RobotFrame {
    /// The URDF link name.
    pub name: String,
    /// Index of the joint whose body carries the link.
    pub joint: usize,
    /// Placement of the link frame in that joint's frame.
    pub placement: Pose,
}

/// A robot as the dynamics see it: moving joints parents-first, frames, gravity.
#[derive(Clone, Debug, PartialEq)]
pub struct Robot {
    /// The `<robot name>`.
    pub name: String,
    /// Moving joints, depth-first, every parent before its children.
    pub joints: Vec<RobotJoint>,
    /// One frame per link carried by a moving joint, in the same depth-first order.
    pub frames: Vec<RobotFrame>,
    /// Gravity in world axes (m/s²).
    pub gravity: Vec3,
}

impl Robot {
    /// Reads a robot from URDF text. `file` names the text in error messages; every name in
    /// `required_frames` must be a link carried by a moving joint.
    ///
    /// ```
    /// let urdf = r#"<robot name="pendulum">
    ///   <link name="world"/>
    ///   <joint name="hinge" type="revolute">
    ///     <parent link="world"/> <child link="arm"/> <axis xyz="0 1 0"/>
    ///     <limit lower="-3" upper="3" velocity="2" effort="10"/>
    ///   </joint>
    ///   <link name="arm">
    ///     <inertial><origin xyz="0 0 -0.5"/><mass value="1"/>
    ///       <inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial>
    ///   </link>
    ///   <joint name="tip_joint" type="fixed">
    ///     <parent link="arm"/> <child link="ee"/> <origin xyz="0 0 -1"/>
    ///   </joint>
    ///   <link name="ee"/>
    /// </robot>"#;
    /// let robot = gmlmpc_codegen::Robot::from_urdf_str(urdf, "pendulum.urdf", &["ee"]).unwrap();
    /// assert_eq!(robot.joints.len(), 1);
    /// assert_eq!(robot.frames[1].name, "ee");
    /// assert_eq!(robot.frames[1].placement.translation, [0.0, 0.0, -1.0]);
    /// ```
    pub fn from_urdf_str(
        text: &str,
        file: &str,
        required_frames: &[&str],
    ) -> Result<Robot, UrdfError> {
        let raw = urdf::read(text, file)?;
        build(&raw, file, required_frames)
    }

    /// Reads a robot from a URDF file (see [`Robot::from_urdf_str`]). An unreadable file is
    /// reported as a [`UrdfError`] too, on line 0.
    pub fn from_urdf_file(
        path: &std::path::Path,
        required_frames: &[&str],
    ) -> Result<Robot, UrdfError> {
        let file = path.display().to_string();
        let text = std::fs::read_to_string(path).map_err(|e| UrdfError {
            file: file.clone(),
            line: 0,
            element: "file".to_string(),
            problem: format!("cannot read: {e}"),
        })?;
        Robot::from_urdf_str(&text, &file, required_frames)
    }

    /// Total mass of the moving bodies (kg).
    pub fn total_mass(&self) -> f64 {
        self.joints.iter().map(|j| j.inertia.mass).sum()
    }
}

/// Where a link sits once fixed joints are folded: the moving joint that carries it (if any)
/// and its placement in that joint's frame (or in the world).
#[derive(Clone, Copy)]
struct Attachment {
    body: Option<usize>,
    placement: Pose,
}

fn build(raw: &RawRobot, file: &str, required_frames: &[&str]) -> Result<Robot, UrdfError> {
    let mut link_index = HashMap::new();
    for (i, link) in raw.links.iter().enumerate() {
        if link_index.insert(link.name.as_str(), i).is_some() {
            return Err(site_error(file, &link.site, "duplicate link name"));
        }
    }
    let mut joint_names = HashMap::new();
    // parent_joint[link] = index into raw.joints of the joint whose child the link is.
    let mut parent_joint: Vec<Option<usize>> = vec![None; raw.links.len()];
    let mut children: Vec<Vec<usize>> = vec![Vec::new(); raw.links.len()];
    for (j, joint) in raw.joints.iter().enumerate() {
        if joint_names.insert(joint.name.as_str(), j).is_some() {
            return Err(site_error(file, &joint.site, "duplicate joint name"));
        }
        let Some(&parent) = link_index.get(joint.parent.as_str()) else {
            return Err(site_error(
                file,
                &joint.site,
                format!("parent link `{}` does not exist", joint.parent),
            ));
        };
        let Some(&child) = link_index.get(joint.child.as_str()) else {
            return Err(site_error(
                file,
                &joint.site,
                format!("child link `{}` does not exist", joint.child),
            ));
        };
        if let Some(other) = parent_joint[child] {
            return Err(site_error(
                file,
                &joint.site,
                format!(
                    "link `{}` is already the child of joint `{}`: the joints form a cycle \
                     (a URDF must be a tree)",
                    joint.child, raw.joints[other].name
                ),
            ));
        }
        parent_joint[child] = Some(j);
        children[parent].push(j);
    }
    for list in &mut children {
        list.sort_by(|&a, &b| raw.joints[a].name.cmp(&raw.joints[b].name));
    }
    if let Some(j) = find_cycle(raw, &link_index, &parent_joint) {
        return Err(site_error(
            file,
            &raw.joints[j].site,
            format!(
                "closes a cycle: link `{}` is its own ancestor (a URDF must be a tree)",
                raw.joints[j].child
            ),
        ));
    }
    let roots: Vec<usize> = (0..raw.links.len())
        .filter(|&l| parent_joint[l].is_none())
        .collect();
    let root = match roots.as_slice() {
        [] => return Err(site_error(file, &raw.site, "has no link")),
        &[root] => root,
        [..] => {
            let names: Vec<&str> = roots.iter().map(|&l| raw.links[l].name.as_str()).collect();
            return Err(site_error(
                file,
                &raw.site,
                format!(
                    "more than one root link ({}): all links must hang from one tree",
                    names.join(", ")
                ),
            ));
        }
    };

    let mut robot = Robot {
        name: raw.name.clone(),
        joints: Vec::new(),
        frames: Vec::new(),
        gravity: GRAVITY,
    };
    let world = Attachment {
        body: None,
        placement: Pose::IDENTITY,
    };
    let mut attachment: Vec<Option<Attachment>> = vec![None; raw.links.len()];
    attachment[root] = Some(world);
    // Depth first, siblings in name order: push in reverse so the first name is popped first.
    // Each entry carries the attachment of the joint's parent link.
    let mut stack: Vec<(usize, Attachment)> =
        children[root].iter().rev().map(|&j| (j, world)).collect();
    while let Some((j, up)) = stack.pop() {
        let joint = &raw.joints[j];
        let child = link_index[joint.child.as_str()];
        let link = &raw.links[child];
        let placement = up.placement.compose(&joint.origin);
        let here = match joint.motion {
            None => {
                if let (Some(body), Some(inertia)) = (up.body, link.inertial) {
                    let moved = inertia.transformed(&placement);
                    let total = &mut robot.joints[body].inertia;
                    *total = total.combined(&moved);
                }
                Attachment {
                    body: up.body,
                    placement,
                }
            }
            Some(motion) => {
                let Some(inertia) = link.inertial else {
                    return Err(site_error(
                        file,
                        &link.site,
                        format!(
                            "missing <inertial>: the link is moved by joint `{}`",
                            joint.name
                        ),
                    ));
                };
                robot.joints.push(RobotJoint {
                    name: joint.name.clone(),
                    kind: motion.kind,
                    axis: motion.axis,
                    parent: up.body,
                    placement,
                    inertia: Inertia::ZERO.combined(&inertia),
                    limits: motion.limits,
                });
                Attachment {
                    body: Some(robot.joints.len() - 1),
                    placement: Pose::IDENTITY,
                }
            }
        };
        if let Some(body) = here.body {
            robot.frames.push(RobotFrame {
                name: link.name.clone(),
                joint: body,
                placement: here.placement,
            });
        }
        attachment[child] = Some(here);
        stack.extend(children[child].iter().rev().map(|&c| (c, here)));
    }

    if robot.joints.is_empty() {
        return Err(site_error(
            file,
            &raw.site,
            "has no revolute or prismatic joint",
        ));
    }
    for &name in required_frames {
        match link_index.get(name) {
            None => {
                return Err(site_error(
                    file,
                    &raw.site,
                    format!("required frame `{name}` does not exist (no <link name=\"{name}\">)"),
                ));
            }
            Some(&l) if attachment[l].is_some_and(|a| a.body.is_none()) => {
                return Err(site_error(
                    file,
                    &raw.links[l].site,
                    format!(
                        "required frame `{name}` is fixed to the world, not carried by a joint"
                    ),
                ));
            }
            Some(_) => {}
        }
    }
    Ok(robot)
}

/// A joint that closes a cycle of parent links, if any: every link of a cycle has a parent, so
/// walking up from any link either reaches a root or comes back to a link already on the walk.
fn find_cycle(
    raw: &RawRobot,
    link_index: &HashMap<&str, usize>,
    parent_joint: &[Option<usize>],
) -> Option<usize> {
    // 0 = unvisited, 1 = on the current walk, 2 = known to reach a root.
    let mut state = vec![0u8; parent_joint.len()];
    for start in 0..parent_joint.len() {
        let mut walk = Vec::new();
        let mut link = start;
        loop {
            match state[link] {
                2 => break,
                1 => return parent_joint[link],
                _ => {}
            }
            state[link] = 1;
            walk.push(link);
            match parent_joint[link] {
                Some(j) => link = link_index[raw.joints[j].parent.as_str()],
                None => break,
            }
        }
        for l in walk {
            state[l] = 2;
        }
    }
    None
}

#[cfg(test)]
#[path = "robot_tests.rs"]
mod tests;
