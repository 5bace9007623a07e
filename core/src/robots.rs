//! Robot tables baked at build time from URDF.
//!
//! `core/build.rs` reads every `models/robots/*.urdf` with `gmlmpc-codegen` and generates one
//! `pub static NAME: Model<NV>` per file, `NAME` being the file stem upper-cased, together with
//! `pub const NAME_NV: usize`. With the project's models these are:
//!
//! - [`MOBILE_IIWA14`]: `Model<10>` — base_x, base_y, base_yaw, then the KUKA LBR iiwa14's
//!   iiwa_joint_1..7; 90.612 kg; end effector `ee` at the flange.
//! - [`MOBILE_PANDA`]: `Model<10>` — base_x, base_y, base_yaw, then the Franka Panda's
//!   panda_joint1..7; 76.693901 kg; end effector `ee` at the flange.
//!
//! Fixed joints are folded into their moving ancestor's body as Pinocchio does, and every link
//! carried by a moving joint is an operational [`Frame`].
//!
//! To bake your own robots instead, point `GMLMPC_MODELS_DIR` at a folder with a `robots/`
//! subfolder of URDF files; every robot must have the frames listed in `GMLMPC_REQUIRED_FRAMES`
//! (comma-separated, default `ee`). A malformed URDF fails the build with one line naming the
//! file, the element and the problem.
//!
//! ```
//! use gmlmpc_core::robots::{MOBILE_PANDA, MOBILE_PANDA_NV};
//! assert_eq!(MOBILE_PANDA_NV, 10);
//! let ee = MOBILE_PANDA.frame_index("ee").unwrap();
//! assert_eq!(MOBILE_PANDA.frames[ee].joint, 9);
//! ```

// With an empty robots folder nothing below uses these.
#[allow(unused_imports)]
use crate::multibody::{BodyInertia, Frame, Joint, JointKind, JointLimits, Model, Placement};

include!(concat!(env!("OUT_DIR"), "/robots.rs"));

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn tables_match_the_robot_readme() {
        // models/robots/README.md: total masses, base body with arm link 0 folded in, ee frame.
        for (model, total, ee_offset) in [
            (&MOBILE_IIWA14, 90.612, 0.045),
            (&MOBILE_PANDA, 76.693901, 0.107),
        ] {
            let mass: f64 = model.joints.iter().map(|j| j.inertia.mass).sum();
            assert!((mass - total).abs() < 1e-12, "{}", model.name);
            assert_eq!(model.gravity, [0.0, 0.0, -9.81]);
            let ee = &model.frames[model.frame_index("ee").unwrap()];
            assert_eq!(ee.joint, 9);
            assert_eq!(ee.placement.translation, [0.0, 0.0, ee_offset]);
            assert_eq!(ee.placement.rotation, Placement::IDENTITY.rotation);
            assert_eq!(model.joints[2].name, "base_yaw");
            assert_eq!(
                model.joints[2].limits,
                JointLimits {
                    lower: -core::f64::consts::PI,
                    upper: core::f64::consts::PI,
                    velocity: 2.0,
                    effort: 200.0
                }
            );
        }
        assert_eq!(MOBILE_IIWA14.joints[2].inertia.mass, 65.0);
    }
}
