//! The true environment of a task in the controller's terms: the spring–mass–damper
//! parameters of eq. (3) at the end effector, `a = [m, I, f_s]` and `b`, `κ` (section II-B),
//! for the oracle controller and as the known parameters of training data.
//!
//! The plant simulates each environment exactly (a payload in the robot's inertia, a cube on a
//! Coulomb floor, a door on a hinge); eq. (3) is a diagonal, isotropic model of it at the end
//! effector, so the map below is the best the paper's parametrisation can say, not an exact
//! equivalence:
//!
//! | environment | m (kg) | I (kg·m²) | b (kg/s) | κ (kg/s²) | f_s (N, world) |
//! |---|---|---|---|---|---|
//! | payload of mass m | m | m e²/6 (cube of edge e = 0.1 m about its centre) | 0 | 0 | −m g = (0, 0, m·9.81), at the cube's centre (0, 0, e/2) in `ee` axes |
//! | cube of mass m, floor μ | m | 0 | 0 | 0 | μ m g along the push (the reference's base direction) |
//! | door of mass m, hinge b, κ, floor μ | I_h / r² | 0 | b / r² | κ / r² | μ m g (W/2) / r along the handle's opening direction at half the goal angle, plus κ (θ₀ + θ_goal) / r along it at the goal angle |
//!
//! with `I_h = m (W²/3 + T²/12)` the leaf's inertia about the hinge and `r` the handle's
//! distance from it: a hinge torque `τ` is a force `τ / r` at the handle, a hinge rate `θ̇` a
//! handle speed `r θ̇`, so the rotational `I_h`, `b`, `κ` become `I_h / r²`, `b / r²`,
//! `κ / r²` along the handle's path. The hinge spring acts on the opening angle `θ` (from
//! closed): the handle must push `κ θ / r` to hold the leaf against it, which eq. (3)'s
//! stiffness term `K e` cannot say, since it acts on the end effector's tracking error `e` and
//! vanishes on the reference. So `f_s` carries the spring's holding force at the goal,
//! `κ (θ₀ + θ_goal) / r` (`θ₀` the initial angle), what the handle pushes once the door is
//! there; without it the frictionless door has `f_s = 0` and no label the spring's force.
//! Two approximations remain: the holding force grows as the
//! door opens, so the constant `f_s` overstates it on the way (it is exact at the goal), and
//! `K e` keeps eq. (3)'s `κ / r²` on the tracking error, a spring around the reference rather
//! than the hinge's; and the door's floor friction turns with the leaf, while its part of
//! `f_s` is fixed (taken at half the goal angle).
//! The cube's and door's `H_env` is isotropic (`m` on z too), though they only move in the
//! plane; a payload's `λ_s` is exact at rest.
//!
//! [`TrueEnvironment::estimator`] is the oracle: [`adapt::Fixed`](gmlmpc_core::adapt::Fixed)
//! holding these parameters. Damping and stiffness act on the linear entries only
//! ([`SmdEnvironment::new`]), since a cube or a door held at a point transmits no moment; on the
//! angular entries the stiffness term `K e` of eq. (3), on the tracking error `e`, would be a
//! negative rotational spring around the reference in the MPC's model, and on the wrist's small
//! inertia it makes the predicted dynamics diverge.

use gmlmpc_core::adapt::{Bounds, Error, Fixed, Params};
use gmlmpc_core::contact::SmdEnvironment;
use nalgebra::Vector3;

use crate::plant::{DOOR_WIDTH, Door, DoorGeometry, Environment, PAYLOAD_EDGE};

/// The SMD parameters of an environment at the end effector and where `f_s` acts
/// (end-effector axes).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TrueEnvironment {
    /// `m, I, b, κ, f_s` as the estimators produce them.
    pub params: Params,
    /// The point of application of `f_s` relative to the end effector, `ee` axes (m).
    pub static_offset: Vector3<f64>,
}

impl TrueEnvironment {
    /// The eq. (3) environment of these parameters ([`Params::environment`]).
    pub fn environment(&self) -> Result<SmdEnvironment, Error> {
        self.params.environment(&self.static_offset)
    }

    /// The oracle estimator: these parameters, fixed.
    pub fn estimator(&self) -> Result<Fixed, Error> {
        Fixed::new(self.params, self.static_offset, &Bounds::DEFAULT)
    }
}

/// The map of the [module](self) table. `gravity` is `|g|` (m/s²); `push_direction` the unit
/// direction of the cube's motion in the world (x, y); `door` the door's geometry and
/// `door_goal` the opening angle the task aims at (rad).
pub fn true_environment(
    environment: &Environment,
    gravity: f64,
    push_direction: [f64; 2],
    door: &DoorGeometry,
    door_goal: f64,
) -> TrueEnvironment {
    let none = TrueEnvironment {
        params: Params::ZERO,
        static_offset: Vector3::zeros(),
    };
    match *environment {
        Environment::None => none,
        Environment::Payload { mass } => TrueEnvironment {
            params: Params {
                mass,
                inertia: [mass * PAYLOAD_EDGE * PAYLOAD_EDGE / 6.0; 3],
                static_force: [0.0, 0.0, mass * gravity],
                ..Params::ZERO
            },
            static_offset: Vector3::new(0.0, 0.0, PAYLOAD_EDGE / 2.0),
        },
        Environment::Cube { mass, mu } => {
            let f = mu * mass * gravity;
            TrueEnvironment {
                params: Params {
                    mass,
                    static_force: [f * push_direction[0], f * push_direction[1], 0.0],
                    ..Params::ZERO
                },
                ..none
            }
        }
        Environment::Door {
            mass,
            damping,
            stiffness,
            mu,
        } => {
            let r2 = door.handle_radius * door.handle_radius;
            let hinge_inertia = Door::hinge_inertia(mass);
            let friction = mu * mass * gravity * DOOR_WIDTH / 2.0 / door.handle_radius;
            // The handle moves along the leaf's normal, counter-clockwise seen from above.
            let along = |angle: f64, force: f64| {
                let (s, c) = (door.closed_direction + angle).sin_cos();
                [-s * force, c * force]
            };
            let moving = along(door.initial_angle + door_goal / 2.0, friction);
            let goal = door.initial_angle + door_goal;
            let holding = along(goal, stiffness * goal / door.handle_radius);
            TrueEnvironment {
                params: Params {
                    mass: hinge_inertia / r2,
                    damping: damping / r2,
                    stiffness: stiffness / r2,
                    static_force: [moving[0] + holding[0], moving[1] + holding[1], 0.0],
                    ..Params::ZERO
                },
                ..none
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::Vector6;

    #[test]
    fn the_table_of_the_module_docs() {
        let door = DoorGeometry::default();
        let g = 9.81;
        let p = true_environment(
            &Environment::Payload { mass: 12.0 },
            g,
            [1.0, 0.0],
            &door,
            0.0,
        );
        assert_eq!(p.params.static_force, [0.0, 0.0, 12.0 * g]);
        assert!((p.params.inertia[0] - 0.02).abs() < 1e-15);
        let c = true_environment(
            &Environment::Cube {
                mass: 12.0,
                mu: 0.5,
            },
            g,
            [0.0, -1.0],
            &door,
            0.0,
        );
        assert_eq!(c.params.static_force, [0.0, -0.5 * 12.0 * g, 0.0]);
        let env = Environment::Door {
            mass: 5.0,
            damping: 2.5,
            stiffness: 12.0,
            mu: 1.0,
        };
        let d = true_environment(&env, g, [1.0, 0.0], &door, 0.0);
        let r2 = 0.81;
        assert!((d.params.damping - 2.5 / r2).abs() < 1e-12);
        assert!((d.params.stiffness - 12.0 / r2).abs() < 1e-12);
        assert!((d.params.mass - 5.0 * (1.0 / 3.0 + 0.01 / 12.0) / r2).abs() < 1e-12);
        // The default door (leaf along +y) opens with the handle moving toward −x.
        let f = d.params.static_force;
        assert!((f[0] + 5.0 * g * 0.5 / 0.9).abs() < 1e-9 && f[1].abs() < 1e-9);
        let e = d.environment().unwrap();
        assert_eq!(
            e.stiffness,
            Vector6::new(12.0 / r2, 12.0 / r2, 12.0 / r2, 0.0, 0.0, 0.0)
        );
        assert_eq!(e.inertia[0], d.params.mass);
        // Experiment 1's frictionless door at its goal π/6 (leaf at yaw π/2 + π/6): the
        // spring's holding force 12 (π/6) / 0.9 = 2π/0.9 N along (−sin, cos)(2π/3) =
        // (−√3/2, −1/2), i.e. (−π√3/0.9, −π/0.9) = (−6.0460, −3.4907) N.
        let frictionless = Environment::Door {
            mass: 5.0,
            damping: 2.5,
            stiffness: 12.0,
            mu: 0.0,
        };
        let goal = core::f64::consts::FRAC_PI_6;
        let h = true_environment(&frictionless, g, [1.0, 0.0], &door, goal);
        let f = h.params.static_force;
        assert!((f[0] + 6.045_997_880_780_726).abs() < 1e-12, "{f:?}");
        assert!((f[1] + 3.490_658_503_988_659).abs() < 1e-12, "{f:?}");
        assert_eq!(f[2], 0.0);
        assert_eq!(h.params.stiffness, d.params.stiffness);
        // The spring holds from the closed leaf: an initial angle of 0.5 rad with the leaf
        // closed along +x holds 12 (0.5 + π/6) / 0.9 N at yaw 0.5 + π/6.
        let ajar = DoorGeometry {
            closed_direction: 0.0,
            initial_angle: 0.5,
            ..door
        };
        let f = true_environment(&frictionless, g, [1.0, 0.0], &ajar, goal)
            .params
            .static_force;
        let (s, c) = (0.5 + goal).sin_cos();
        let holding = 12.0 * (0.5 + goal) / 0.9;
        assert!((f[0] + s * holding).abs() < 1e-12 && (f[1] - c * holding).abs() < 1e-12);
    }
}
