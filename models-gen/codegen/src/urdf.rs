//! URDF (XML) to plain link and joint records, each checked where it is written.
//!
//! Only what dynamics needs is read: `<link>` with its `<inertial>`, and `<joint>` with its
//! `type`, `<parent>`, `<child>`, `<origin>`, `<axis>` and `<limit>`. Visuals, collisions,
//! materials, transmissions and vendor extensions are ignored, as Pinocchio ignores them.
//! Defaults are those of the URDF specification: an absent `<origin>` is the identity, an absent
//! `<axis>` is `1 0 0`, absent `lower`/`upper` limits are 0.

use roxmltree::{Document, Node};

use crate::error::UrdfError;
use crate::geometry::{Inertia, Mat3, Pose, Vec3, is_positive_definite};

/// The motion of a 1-DoF joint.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum JointType {
    /// Rotation about the axis.
    Revolute,
    /// Translation along the axis.
    Prismatic,
}

/// Where an element is, for error messages.
#[derive(Clone, Debug, PartialEq, Eq)]
pub(crate) struct Site {
    /// 1-based line.
    pub line: u32,
    /// `<joint name="j">` etc.
    pub element: String,
}

/// A `<link>`.
#[derive(Clone, Debug)]
pub(crate) struct RawLink {
    pub name: String,
    pub site: Site,
    /// The link's inertia in the link frame (`<inertial><origin>` applied), if it has one.
    pub inertial: Option<Inertia>,
}

/// What a moving (revolute or prismatic) joint adds to a fixed one.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct Motion {
    pub kind: JointType,
    /// Unit axis in the joint (= child link) frame.
    pub axis: Vec3,
    pub limits: Limits,
}

/// The `<limit>` of a revolute or prismatic joint.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Limits {
    /// Lower position limit (rad or m).
    pub lower: f64,
    /// Upper position limit (rad or m).
    pub upper: f64,
    /// Velocity limit (rad/s or m/s).
    pub velocity: f64,
    /// Effort limit (N·m or N).
    pub effort: f64,
}

/// A `<joint>`.
#[derive(Clone, Debug)]
pub(crate) struct RawJoint {
    pub name: String,
    pub site: Site,
    pub parent: String,
    pub child: String,
    /// `parent_link_T_child_link` at zero configuration.
    pub origin: Pose,
    /// `None` for a fixed joint.
    pub motion: Option<Motion>,
}

/// A `<robot>`: its name, links and joints in document order.
#[derive(Clone, Debug)]
pub(crate) struct RawRobot {
    pub name: String,
    pub site: Site,
    pub links: Vec<RawLink>,
    pub joints: Vec<RawJoint>,
}

struct Reader<'a, 'input> {
    file: &'a str,
    doc: &'a Document<'input>,
}

impl<'a, 'input> Reader<'a, 'input> {
    fn site(&self, node: Node<'a, 'input>) -> Site {
        let line = self.doc.text_pos_at(node.range().start).row;
        let mut parts = Vec::new();
        for n in node.ancestors().filter(|n| n.is_element()) {
            if n.has_tag_name("robot") {
                break;
            }
            parts.push(match n.attribute("name") {
                Some(name) => format!("<{} name=\"{name}\">", n.tag_name().name()),
                None => format!("<{}>", n.tag_name().name()),
            });
        }
        if parts.is_empty() {
            parts.push(match node.attribute("name") {
                Some(name) => format!("<robot name=\"{name}\">"),
                None => "<robot>".to_string(),
            });
        }
        parts.reverse();
        Site {
            line,
            element: parts.join(" "),
        }
    }

    fn error(&self, node: Node<'a, 'input>, problem: impl Into<String>) -> UrdfError {
        let site = self.site(node);
        site_error(self.file, &site, problem)
    }

    fn attribute(&self, node: Node<'a, 'input>, name: &str) -> Result<&'a str, UrdfError> {
        node.attribute(name)
            .ok_or_else(|| self.error(node, format!("missing attribute `{name}`")))
    }

    fn child(&self, node: Node<'a, 'input>, tag: &str) -> Option<Node<'a, 'input>> {
        node.children().find(|c| c.has_tag_name(tag))
    }

    fn required_child(
        &self,
        node: Node<'a, 'input>,
        tag: &str,
    ) -> Result<Node<'a, 'input>, UrdfError> {
        self.child(node, tag)
            .ok_or_else(|| self.error(node, format!("missing <{tag}>")))
    }

    fn number(&self, node: Node<'a, 'input>, name: &str) -> Result<f64, UrdfError> {
        let text = self.attribute(node, name)?;
        parse_number(text.trim())
            .ok_or_else(|| self.error(node, format!("`{name}` is not a finite number: {text:?}")))
    }

    fn number_or(
        &self,
        node: Node<'a, 'input>,
        name: &str,
        default: f64,
    ) -> Result<f64, UrdfError> {
        match node.attribute(name) {
            Some(_) => self.number(node, name),
            None => Ok(default),
        }
    }

    fn vec3_or(
        &self,
        node: Node<'a, 'input>,
        name: &str,
        default: Vec3,
    ) -> Result<Vec3, UrdfError> {
        let Some(text) = node.attribute(name) else {
            return Ok(default);
        };
        let values: Option<Vec<f64>> = text.split_whitespace().map(parse_number).collect();
        match values.as_deref() {
            Some(&[x, y, z]) => Ok([x, y, z]),
            _ => Err(self.error(
                node,
                format!("`{name}` must be three finite numbers, got {text:?}"),
            )),
        }
    }

    fn origin(&self, parent: Node<'a, 'input>) -> Result<Pose, UrdfError> {
        match self.child(parent, "origin") {
            None => Ok(Pose::IDENTITY),
            Some(o) => Ok(Pose::from_xyz_rpy(
                self.vec3_or(o, "xyz", [0.0; 3])?,
                self.vec3_or(o, "rpy", [0.0; 3])?,
            )),
        }
    }

    fn inertial(&self, node: Node<'a, 'input>) -> Result<Inertia, UrdfError> {
        let origin = self.origin(node)?;
        let mass_node = self.required_child(node, "mass")?;
        let mass = self.number(mass_node, "value")?;
        if mass <= 0.0 {
            return Err(self.error(mass_node, format!("mass must be positive, got {mass}")));
        }
        let i = self.required_child(node, "inertia")?;
        let n = |name| self.number(i, name);
        let (ixx, ixy, ixz, iyy, iyz, izz) = (
            n("ixx")?,
            n("ixy")?,
            n("ixz")?,
            n("iyy")?,
            n("iyz")?,
            n("izz")?,
        );
        let inertia: Mat3 = [[ixx, ixy, ixz], [ixy, iyy, iyz], [ixz, iyz, izz]];
        if !is_positive_definite(&inertia) {
            return Err(self.error(
                i,
                "rotational inertia is not positive definite (every body needs a positive inertia)",
            ));
        }
        // URDF gives the inertia in the <inertial><origin> frame; express it in the link frame.
        Ok(Inertia {
            mass,
            com: [0.0; 3],
            inertia,
        }
        .transformed(&origin))
    }

    fn link(&self, node: Node<'a, 'input>) -> Result<RawLink, UrdfError> {
        let name = self.attribute(node, "name")?.to_string();
        let inertial = match self.child(node, "inertial") {
            Some(i) => Some(self.inertial(i)?),
            None => None,
        };
        Ok(RawLink {
            name,
            site: self.site(node),
            inertial,
        })
    }

    fn joint(&self, node: Node<'a, 'input>) -> Result<RawJoint, UrdfError> {
        let name = self.attribute(node, "name")?.to_string();
        let kind = match self.attribute(node, "type")? {
            "fixed" => None,
            "revolute" => Some(JointType::Revolute),
            "prismatic" => Some(JointType::Prismatic),
            "continuous" => {
                return Err(self.error(
                    node,
                    "continuous joints are not supported (Pinocchio gives them nq = 2); \
                     use a revolute joint with limits",
                ));
            }
            t @ ("floating" | "planar") => {
                return Err(self.error(
                    node,
                    format!(
                        "{t} joints are not supported: only revolute, prismatic and fixed joints"
                    ),
                ));
            }
            t => return Err(self.error(node, format!("unknown joint type {t:?}"))),
        };
        let parent = self.attribute(self.required_child(node, "parent")?, "link")?;
        let child = self.attribute(self.required_child(node, "child")?, "link")?;
        let origin = self.origin(node)?;
        let motion = match kind {
            None => None,
            Some(kind) => Some(Motion {
                kind,
                axis: self.axis(node)?,
                limits: self.limits(node)?,
            }),
        };
        Ok(RawJoint {
            name,
            site: self.site(node),
            parent: parent.to_string(),
            child: child.to_string(),
            origin,
            motion,
        })
    }

    /// The joint axis, normalised as Pinocchio does; a zero axis is rejected.
    fn axis(&self, joint: Node<'a, 'input>) -> Result<Vec3, UrdfError> {
        let Some(node) = self.child(joint, "axis") else {
            return Ok([1.0, 0.0, 0.0]);
        };
        let a = self.vec3_or(node, "xyz", [1.0, 0.0, 0.0])?;
        let norm = (a[0] * a[0] + a[1] * a[1] + a[2] * a[2]).sqrt();
        if norm <= 1e-12 {
            return Err(self.error(node, "joint axis has zero length"));
        }
        Ok([a[0] / norm, a[1] / norm, a[2] / norm])
    }

    fn limits(&self, joint: Node<'a, 'input>) -> Result<Limits, UrdfError> {
        let node = self.required_child(joint, "limit")?;
        let limits = Limits {
            lower: self.number_or(node, "lower", 0.0)?,
            upper: self.number_or(node, "upper", 0.0)?,
            velocity: self.number(node, "velocity")?,
            effort: self.number(node, "effort")?,
        };
        if limits.lower > limits.upper {
            return Err(self.error(
                node,
                format!(
                    "lower limit {} is above upper limit {}",
                    limits.lower, limits.upper
                ),
            ));
        }
        if limits.velocity < 0.0 || limits.effort < 0.0 {
            return Err(self.error(node, "velocity and effort limits must not be negative"));
        }
        Ok(limits)
    }
}

/// An error at a recorded site.
pub(crate) fn site_error(file: &str, site: &Site, problem: impl Into<String>) -> UrdfError {
    UrdfError {
        file: file.to_string(),
        line: site.line,
        element: site.element.clone(),
        problem: problem.into(),
    }
}

fn parse_number(text: &str) -> Option<f64> {
    text.parse::<f64>().ok().filter(|x| x.is_finite())
}

/// Reads the `<robot>` of a URDF text; `file` names it in error messages.
pub(crate) fn read(text: &str, file: &str) -> Result<RawRobot, UrdfError> {
    let doc = Document::parse(text).map_err(|e| UrdfError {
        file: file.to_string(),
        line: e.pos().row,
        element: "XML".to_string(),
        problem: e.to_string(),
    })?;
    let reader = Reader { file, doc: &doc };
    let root = doc.root_element();
    if !root.has_tag_name("robot") {
        return Err(reader.error(root, "the top element must be <robot>"));
    }
    let mut robot = RawRobot {
        name: reader.attribute(root, "name")?.to_string(),
        site: reader.site(root),
        links: Vec::new(),
        joints: Vec::new(),
    };
    for node in root.children().filter(|n| n.is_element()) {
        match node.tag_name().name() {
            "link" => robot.links.push(reader.link(node)?),
            "joint" => robot.joints.push(reader.joint(node)?),
            _ => {}
        }
    }
    Ok(robot)
}
