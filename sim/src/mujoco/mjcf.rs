//! The MJCF of a plant, written from the project's [`Model`] (itself baked from the robot's
//! URDF) and the task's environment, so that MuJoCo integrates exactly the rigid bodies, joint
//! placements, axes, inertias and limits the built-in plant does.

use core::fmt::Write;

use gmlmpc_core::multibody::{JointKind, Model, Placement};
use nalgebra::{Matrix3, Rotation3, UnitQuaternion};

use crate::plant::{
    CUBE_EDGE, DOOR_HEIGHT, DOOR_THICKNESS, DOOR_WIDTH, Environment, JointFriction, PAYLOAD_EDGE,
    World,
};

/// Name of the end effector's site.
pub(crate) const EE_SITE: &str = "ee";
/// Name of the cube's body and free joint.
pub(crate) const CUBE: &str = "cube";
/// Name of the door leaf's body and hinge joint.
pub(crate) const DOOR: &str = "door";
/// Name of the site held at the end effector: the cube's grasp point or the door's handle.
pub(crate) const ANCHOR_SITE: &str = "anchor";

/// What the MJCF describes: the robot, the task's environment at rest and the time step.
pub(crate) struct Scene<'a, const NV: usize> {
    /// The robot (without its payload: the payload is a body of its own here).
    pub model: &'a Model<NV>,
    /// Index of the `ee` frame.
    pub ee: usize,
    /// The environment.
    pub environment: &'a Environment,
    /// The environment's initial state, as the built-in plant places it.
    pub world: &'a World,
    /// Height of the grasp point or handle: the end effector's initial z (m).
    pub grasp_height: f64,
    /// Integration step (s).
    pub timestep: f64,
    /// The joints' friction, as MuJoCo's `frictionloss` (Coulomb) and `damping` (viscous).
    pub friction: Option<JointFriction>,
}

/// `w x y z` of a rotation matrix (row-major).
fn quaternion(rotation: &[[f64; 3]; 3]) -> String {
    let m = Matrix3::from_fn(|r, c| rotation[r][c]);
    let q = UnitQuaternion::from_rotation_matrix(&Rotation3::from_matrix_unchecked(m));
    format!("{} {} {} {}", q.w, q.i, q.j, q.k)
}

/// `pos="…" quat="…"` of a placement.
fn placement(p: &Placement) -> String {
    let [x, y, z] = p.translation;
    format!(r#"pos="{x} {y} {z}" quat="{}""#, quaternion(&p.rotation))
}

/// `pos` and `quat` of a placement at `(x, y, z)` turned by `yaw` about z.
fn planar(x: f64, y: f64, z: f64, yaw: f64) -> String {
    let (s, c) = (yaw / 2.0).sin_cos();
    format!(r#"pos="{x} {y} {z}" quat="{c} 0 0 {s}""#)
}

/// The body of joint `i` and, nested, its children's.
fn body<const NV: usize>(out: &mut String, scene: &Scene<'_, NV>, i: usize) {
    let model = scene.model;
    let joint = &model.joints[i];
    let (kind, axis) = match joint.kind {
        JointKind::Revolute { axis } => ("hinge", axis),
        JointKind::Prismatic { axis } => ("slide", axis),
    };
    let l = &joint.limits;
    let range = if l.lower < l.upper {
        format!(r#"limited="true" range="{} {}""#, l.lower, l.upper)
    } else {
        r#"limited="false""#.to_string()
    };
    // The friction loss as stiff as MuJoCo allows at the step (a time constant of two steps,
    // critically damped), so that it sticks as the built-in plant's Coulomb law does.
    let friction = scene.friction.map_or_else(String::new, |f| {
        let effort = l.effort.max(0.0);
        format!(
            r#" frictionloss="{}" damping="{}" solreffriction="{} 1""#,
            f.coulomb * effort,
            f.viscous * effort,
            2.0 * scene.timestep
        )
    });
    let b = &joint.inertia;
    let [[xx, xy, xz], [_, yy, yz], [_, _, zz]] = b.inertia;
    let [cx, cy, cz] = b.com;
    let _ = writeln!(
        out,
        r#"<body name="{name}" {pose}>
<joint name="{name}" type="{kind}" axis="{} {} {}" {range}{friction}/>
<inertial pos="{cx} {cy} {cz}" mass="{}" fullinertia="{xx} {yy} {zz} {xy} {xz} {yz}"/>"#,
        axis[0],
        axis[1],
        axis[2],
        b.mass,
        name = joint.name,
        pose = placement(&joint.placement),
    );
    let ee = &model.frames[scene.ee];
    if ee.joint == i {
        let pose = placement(&ee.placement);
        let _ = writeln!(out, r#"<site name="{EE_SITE}" {pose} size="0.01"/>"#);
        if let Environment::Payload { mass } = *scene.environment
            && mass > 0.0
        {
            let h = PAYLOAD_EDGE / 2.0;
            let _ = writeln!(
                out,
                r#"<body name="payload" {pose}><geom type="box" size="{h} {h} {h}" pos="0 0 {h}" mass="{mass}" contype="0" conaffinity="0"/></body>"#
            );
        }
    }
    for child in (0..NV).filter(|&j| model.joints[j].parent == Some(i)) {
        body(out, scene, child);
    }
    out.push_str("</body>\n");
}

/// The MJCF of the scene (see the [module](super) documentation for its settings).
pub(crate) fn write<const NV: usize>(scene: &Scene<'_, NV>) -> String {
    let g = scene.model.gravity;
    let mut out = format!(
        r#"<mujoco model="{name}">
<compiler angle="radian"/>
<option timestep="{dt}" gravity="{} {} {}" integrator="Euler" cone="elliptic" solver="Newton" iterations="100" tolerance="1e-10"/>
<worldbody>
"#,
        g[0],
        g[1],
        g[2],
        name = scene.model.name,
        dt = scene.timestep,
    );
    for root in (0..NV).filter(|&j| scene.model.joints[j].parent.is_none()) {
        body(&mut out, scene, root);
    }
    objects(&mut out, scene);
    out.push_str("</worldbody>\n<actuator>\n");
    for joint in &scene.model.joints {
        let e = joint.limits.effort;
        let range = if e > 0.0 {
            format!(r#"ctrllimited="true" ctrlrange="{} {e}""#, -e)
        } else {
            r#"ctrllimited="false""#.to_string()
        };
        let _ = writeln!(
            out,
            r#"<motor name="{0}" joint="{0}" gear="1" {range}/>"#,
            joint.name
        );
    }
    out.push_str("</actuator>\n</mujoco>\n");
    out
}

/// The cube on its floor plane, or the door leaf on its hinge, each with the anchor site the
/// end effector holds at the grasp height.
fn objects<const NV: usize>(out: &mut String, scene: &Scene<'_, NV>) {
    let z = scene.grasp_height;
    match (scene.world, scene.environment) {
        (World::Cube(cube), Environment::Cube { mass, mu }) => {
            let h = CUBE_EDGE / 2.0;
            let friction = format!(r#"friction="{mu} 0.005 0.0001" condim="3""#);
            let (x, y) = (cube.position.x, cube.position.y);
            let _ = writeln!(
                out,
                r#"<geom name="floor" type="plane" size="0 0 1" {friction}/>
<body name="{CUBE}" {pose}>
<freejoint name="{CUBE}"/>
<geom type="box" size="{h} {h} {h}" mass="{mass}" {friction}/>
<site name="{ANCHOR_SITE}" pos="{} {} {}" size="0.01"/>
</body>"#,
                cube.grasp.x,
                cube.grasp.y,
                z - h,
                pose = planar(x, y, h, 0.0),
            );
        }
        (
            World::Door(door, _),
            Environment::Door {
                mass,
                damping,
                stiffness,
                ..
            },
        ) => {
            let (w, t, hh) = (DOOR_WIDTH / 2.0, DOOR_THICKNESS / 2.0, DOOR_HEIGHT / 2.0);
            let _ = writeln!(
                out,
                r#"<body name="{DOOR}" {pose}>
<joint name="{DOOR}" type="hinge" axis="0 0 1" damping="{damping}" stiffness="{stiffness}" springref="0" frictionloss="{}"/>
<geom type="box" size="{w} {t} {hh}" pos="{w} 0 {hh}" mass="{mass}" contype="0" conaffinity="0"/>
<site name="{ANCHOR_SITE}" pos="{} 0 {z}" size="0.01"/>
</body>"#,
                door.friction_torque,
                door.handle_radius,
                pose = planar(door.hinge.x, door.hinge.y, 0.0, door.closed_direction),
            );
        }
        _ => {}
    }
}
