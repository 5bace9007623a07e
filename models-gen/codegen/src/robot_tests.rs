//! Unit tests of the URDF reader: the two project robots, the Pinocchio folding rules, and one
//! test per malformed case asserting the one-line message.

use super::*;

const LINK_INERTIAL: &str = r#"<inertial><origin xyz="0 0 0.1"/><mass value="2"/>
      <inertia ixx="0.1" ixy="0" ixz="0" iyy="0.2" iyz="0" izz="0.3"/></inertial>"#;

/// A two-joint arm: world -j1 (revolute z)-> l1 -j2 (prismatic x)-> l2 -tip (fixed)-> ee.
/// `j1_type` is the type of j1, `l2_inertial` the `<inertial>` of l2, `extra` more elements.
fn arm(j1_type: &str, l2_inertial: &str, extra: &str) -> String {
    format!(
        r#"<?xml version="1.0"?>
<robot name="arm">
  <link name="world"/>
  <joint name="j1" type="{j1_type}">
    <parent link="world"/>
    <child link="l1"/>
    <axis xyz="0 0 2"/>
    <limit lower="-1" upper="1" velocity="2" effort="30"/>
  </joint>
  <link name="l1">
    {LINK_INERTIAL}
  </link>
  <joint name="j2" type="prismatic">
    <parent link="l1"/>
    <child link="l2"/>
    <origin xyz="0 0 0.5" rpy="1.5707963267948966 0 0"/>
    <limit lower="0" upper="0.4" velocity="0.5" effort="100"/>
  </joint>
  <link name="l2">
    {l2_inertial}
  </link>
  <joint name="tip" type="fixed">
    <parent link="l2"/>
    <child link="ee"/>
    <origin xyz="0.2 0 0"/>
  </joint>
  <link name="ee"/>
  {extra}
</robot>
"#
    )
}

fn good() -> String {
    arm("revolute", LINK_INERTIAL, "")
}

fn error_of(text: &str) -> String {
    match Robot::from_urdf_str(text, "arm.urdf", &["ee"]) {
        Ok(_) => panic!("accepted a malformed URDF"),
        Err(e) => e.to_string(),
    }
}

fn models_dir() -> std::path::PathBuf {
    std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../models/robots")
}

#[test]
fn reads_the_arm() {
    let robot = Robot::from_urdf_str(&good(), "arm.urdf", &["ee"]).unwrap();
    assert_eq!(robot.name, "arm");
    assert_eq!(robot.joints.len(), 2);
    assert_eq!(robot.joints[0].kind, JointType::Revolute);
    // The axis `0 0 2` is normalised.
    assert_eq!(robot.joints[0].axis, [0.0, 0.0, 1.0]);
    assert_eq!(robot.joints[1].axis, [1.0, 0.0, 0.0]);
    assert_eq!(robot.joints[1].parent, Some(0));
    assert_eq!(robot.joints[1].placement.translation, [0.0, 0.0, 0.5]);
    // rpy roll = π/2: the y axis of l2 is the z axis of l1.
    let r = robot.joints[1].placement.rotation;
    assert!((r[2][1] - 1.0).abs() < 1e-15 && r[1][1].abs() < 1e-15);
    assert_eq!(
        robot.joints[1].limits,
        Limits {
            lower: 0.0,
            upper: 0.4,
            velocity: 0.5,
            effort: 100.0
        }
    );
    let names: Vec<_> = robot.frames.iter().map(|f| f.name.as_str()).collect();
    assert_eq!(names, ["l1", "l2", "ee"]);
    assert_eq!(robot.frames[2].joint, 1);
    assert_eq!(robot.frames[2].placement.translation, [0.2, 0.0, 0.0]);
    assert_eq!(robot.gravity, [0.0, 0.0, -9.81]);
}

#[test]
fn fixed_children_are_folded_into_the_moving_body() {
    // A 1 kg point-like link hung 1 m along x of l2 by a fixed joint.
    let extra = r#"<joint name="tool_mount" type="fixed">
    <parent link="l2"/> <child link="tool"/> <origin xyz="1 0 0" rpy="0 0 1.5707963267948966"/>
  </joint>
  <link name="tool"><inertial><mass value="1"/>
    <inertia ixx="0.01" ixy="0" ixz="0" iyy="0.02" iyz="0" izz="0.03"/></inertial></link>"#;
    let robot =
        Robot::from_urdf_str(&arm("revolute", LINK_INERTIAL, extra), "arm.urdf", &["ee"]).unwrap();
    let y = robot.joints[1].inertia;
    assert_eq!(y.mass, 3.0);
    // com = (2·(0,0,0.1) + 1·(1,0,0)) / 3
    let expect_com = [1.0 / 3.0, 0.0, 0.2 / 3.0];
    for k in 0..3 {
        assert!((y.com[k] - expect_com[k]).abs() < 1e-15);
    }
    // About the common com: Ixx = 0.1 + 0.02 (tool rotated 90° about z) + m-weighted offsets
    // (offset of l2's com (-1/3, 0, 0.1/3) and of the tool's com (2/3, 0, -0.2/3)).
    let d2 = [-1.0 / 3.0, 0.0, 0.1 / 3.0];
    let dt = [2.0 / 3.0, 0.0, -0.2 / 3.0];
    let ixx = 0.1 + 0.02 + 2.0 * (d2[1] * d2[1] + d2[2] * d2[2]) + (dt[1] * dt[1] + dt[2] * dt[2]);
    let iyy = 0.2 + 0.01 + 2.0 * (d2[0] * d2[0] + d2[2] * d2[2]) + (dt[0] * dt[0] + dt[2] * dt[2]);
    let ixz = -2.0 * d2[0] * d2[2] - dt[0] * dt[2];
    assert!((y.inertia[0][0] - ixx).abs() < 1e-14);
    assert!((y.inertia[1][1] - iyy).abs() < 1e-14);
    assert!((y.inertia[0][2] - ixz).abs() < 1e-14);
    assert!((y.inertia[2][0] - ixz).abs() < 1e-14);
    // Siblings in joint-name order: `tip` before `tool_mount`.
    let names: Vec<_> = robot.frames.iter().map(|f| f.name.as_str()).collect();
    assert_eq!(names, ["l1", "l2", "ee", "tool"]);
    assert_eq!(robot.frames[3].placement.translation, [1.0, 0.0, 0.0]);
}

#[test]
fn siblings_are_numbered_in_joint_name_order() {
    let text = r#"<robot name="fork"><link name="base"/>
  <joint name="b_joint" type="prismatic"><parent link="base"/><child link="b"/>
    <limit velocity="1" effort="1"/></joint>
  <joint name="a_joint" type="prismatic"><parent link="base"/><child link="a"/>
    <limit velocity="1" effort="1"/></joint>
  <link name="a"><inertial><mass value="1"/><inertia ixx="1" ixy="0" ixz="0" iyy="1" iyz="0" izz="1"/></inertial></link>
  <link name="b"><inertial><mass value="1"/><inertia ixx="1" ixy="0" ixz="0" iyy="1" iyz="0" izz="1"/></inertial></link>
</robot>"#;
    let robot = Robot::from_urdf_str(text, "fork.urdf", &[]).unwrap();
    let names: Vec<_> = robot.joints.iter().map(|j| j.name.as_str()).collect();
    assert_eq!(names, ["a_joint", "b_joint"]);
    assert!(robot.joints.iter().all(|j| j.parent.is_none()));
}

#[test]
fn reads_both_project_robots() {
    // Total masses and the folded base body from models/robots/README.md.
    for (file, arm_joint, total, base_mass) in [
        ("mobile_iiwa14.urdf", "iiwa_joint_1", 90.612, 65.0),
        ("mobile_panda.urdf", "panda_joint1", 76.693901, 60.629769),
    ] {
        let robot = Robot::from_urdf_file(&models_dir().join(file), &["ee"]).unwrap();
        assert_eq!(robot.joints.len(), 10, "{file}");
        assert_eq!(robot.joints[0].name, "base_x");
        assert_eq!(robot.joints[3].name, arm_joint);
        assert!((robot.total_mass() - total).abs() < 1e-12, "{file}");
        assert!(
            (robot.joints[2].inertia.mass - base_mass).abs() < 1e-12,
            "{file}"
        );
        for (i, j) in robot.joints.iter().enumerate() {
            assert_eq!(j.parent, i.checked_sub(1), "{file}: a serial chain");
        }
        let ee = robot.frames.iter().find(|f| f.name == "ee").unwrap();
        assert_eq!(ee.joint, 9);
    }
}

#[test]
fn missing_inertial() {
    assert_eq!(
        error_of(&arm("revolute", "", "")),
        "arm.urdf:20: <link name=\"l2\">: missing <inertial>: the link is moved by joint `j2`"
    );
}

#[test]
fn zero_and_negative_mass() {
    let zero = LINK_INERTIAL.replace("value=\"2\"", "value=\"0\"");
    assert_eq!(
        error_of(&arm("revolute", &zero, "")),
        "arm.urdf:21: <link name=\"l2\"> <inertial> <mass>: mass must be positive, got 0"
    );
    let negative = LINK_INERTIAL.replace("value=\"2\"", "value=\"-1.5\"");
    assert!(error_of(&arm("revolute", &negative, "")).ends_with("mass must be positive, got -1.5"));
}

#[test]
fn inertia_not_positive_definite() {
    let flat = LINK_INERTIAL.replace("izz=\"0.3\"", "izz=\"0\"");
    assert_eq!(
        error_of(&arm("revolute", &flat, "")),
        "arm.urdf:22: <link name=\"l2\"> <inertial> <inertia>: rotational inertia is not \
         positive definite (every body needs a positive inertia)"
    );
    let indefinite = LINK_INERTIAL.replace("ixy=\"0\"", "ixy=\"0.5\"");
    assert!(error_of(&arm("revolute", &indefinite, "")).contains("not positive definite"));
}

#[test]
fn floating_planar_and_continuous_joints() {
    assert_eq!(
        error_of(&arm("floating", LINK_INERTIAL, "")),
        "arm.urdf:4: <joint name=\"j1\">: floating joints are not supported: only revolute, \
         prismatic and fixed joints"
    );
    assert_eq!(
        error_of(&arm("planar", LINK_INERTIAL, "")),
        "arm.urdf:4: <joint name=\"j1\">: planar joints are not supported: only revolute, \
         prismatic and fixed joints"
    );
    assert_eq!(
        error_of(&arm("continuous", LINK_INERTIAL, "")),
        "arm.urdf:4: <joint name=\"j1\">: continuous joints are not supported (Pinocchio gives \
         them nq = 2); use a revolute joint with limits"
    );
    assert_eq!(
        error_of(&arm("spherical", LINK_INERTIAL, "")),
        "arm.urdf:4: <joint name=\"j1\">: unknown joint type \"spherical\""
    );
}

#[test]
fn cycles() {
    // l2 → l1 closes a loop: l1 would have two parents.
    let back = r#"<joint name="back" type="fixed"><parent link="l2"/><child link="l1"/></joint>"#;
    assert_eq!(
        error_of(&arm("revolute", LINK_INERTIAL, back)),
        "arm.urdf:30: <joint name=\"back\">: link `l1` is already the child of joint `j1`: the \
         joints form a cycle (a URDF must be a tree)"
    );
    // A loop apart from the tree: every link in it has exactly one parent.
    let ring = r#"<link name="p"/><link name="q"/>
  <joint name="pq" type="fixed"><parent link="p"/><child link="q"/></joint>
  <joint name="qp" type="fixed"><parent link="q"/><child link="p"/></joint>"#;
    assert_eq!(
        error_of(&arm("revolute", LINK_INERTIAL, ring)),
        "arm.urdf:32: <joint name=\"qp\">: closes a cycle: link `p` is its own ancestor (a URDF \
         must be a tree)"
    );
}

#[test]
fn missing_parent_or_child_link() {
    let no_parent = good().replace("<parent link=\"l1\"/>", "<parent link=\"l0\"/>");
    assert_eq!(
        error_of(&no_parent),
        "arm.urdf:14: <joint name=\"j2\">: parent link `l0` does not exist"
    );
    let no_child = good().replace("<child link=\"ee\"/>", "<child link=\"flange\"/>");
    assert_eq!(
        error_of(&no_child),
        "arm.urdf:24: <joint name=\"tip\">: child link `flange` does not exist"
    );
    let no_element = good().replace("<parent link=\"l1\"/>", "");
    assert_eq!(
        error_of(&no_element),
        "arm.urdf:14: <joint name=\"j2\">: missing <parent>"
    );
}

#[test]
fn required_frame_must_exist() {
    let e = Robot::from_urdf_str(&good(), "arm.urdf", &["ee", "camera"]).unwrap_err();
    assert_eq!(
        e.to_string(),
        "arm.urdf:2: <robot name=\"arm\">: required frame `camera` does not exist \
         (no <link name=\"camera\">)"
    );
    let e = Robot::from_urdf_str(&good(), "arm.urdf", &["world"]).unwrap_err();
    assert_eq!(
        e.to_string(),
        "arm.urdf:3: <link name=\"world\">: required frame `world` is fixed to the world, not \
         carried by a joint"
    );
}

#[test]
fn other_malformed_inputs() {
    assert_eq!(
        error_of("<robot name=\"x\"><link name=\"a\"></robot>"),
        "arm.urdf:1: XML: expected 'link' tag, not 'robot' at 1:32"
    );
    assert_eq!(
        error_of(&good().replace("<axis xyz=\"0 0 2\"/>", "<axis xyz=\"0 0\"/>")),
        "arm.urdf:7: <joint name=\"j1\"> <axis>: `xyz` must be three finite numbers, got \"0 0\""
    );
    assert_eq!(
        error_of(&good().replace("<axis xyz=\"0 0 2\"/>", "<axis xyz=\"0 0 0\"/>")),
        "arm.urdf:7: <joint name=\"j1\"> <axis>: joint axis has zero length"
    );
    assert_eq!(
        error_of(&good().replace(
            "<limit lower=\"-1\" upper=\"1\" velocity=\"2\" effort=\"30\"/>",
            ""
        )),
        "arm.urdf:4: <joint name=\"j1\">: missing <limit>"
    );
    assert_eq!(
        error_of(&good().replace("effort=\"30\"", "effort=\"lots\"")),
        "arm.urdf:8: <joint name=\"j1\"> <limit>: `effort` is not a finite number: \"lots\""
    );
    assert_eq!(
        error_of(&good().replace("lower=\"-1\" upper=\"1\"", "lower=\"1\" upper=\"-1\"")),
        "arm.urdf:8: <joint name=\"j1\"> <limit>: lower limit 1 is above upper limit -1"
    );
    assert_eq!(
        error_of(&good().replace("<link name=\"ee\"/>", "<link name=\"l1\"/>")),
        "arm.urdf:29: <link name=\"l1\">: duplicate link name"
    );
    let second_root = good().replace(
        "<link name=\"ee\"/>",
        "<link name=\"ee\"/><link name=\"stray\"/>",
    );
    assert_eq!(
        error_of(&second_root),
        "arm.urdf:2: <robot name=\"arm\">: more than one root link (world, stray): all links \
         must hang from one tree"
    );
    assert_eq!(
        error_of("<robot name=\"x\"><link name=\"a\"/></robot>"),
        "arm.urdf:1: <robot name=\"x\">: has no revolute or prismatic joint"
    );
    let missing = Robot::from_urdf_file(std::path::Path::new("/nonexistent/r.urdf"), &[]);
    assert!(
        missing
            .unwrap_err()
            .to_string()
            .starts_with("/nonexistent/r.urdf: file: cannot read: ")
    );
}
