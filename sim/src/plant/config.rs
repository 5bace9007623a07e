//! What the plant simulates: the true environment and the integration, coupling, placement and
//! sensor settings.

use nalgebra::{Vector2, Vector3};

use super::{InertialMismatch, JointFriction, PlantError};

/// The true environment behind the end effector, which the controller does not know
/// (the paper's section III).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Environment {
    /// Free motion: nothing behind the end effector.
    None,
    /// Carry: a rigid 0.1 m cube of `mass` (kg, ≥ 0) fixed to the flange.
    Payload {
        /// Payload mass (kg).
        mass: f64,
    },
    /// Push/pull: a 1 m cube of `mass` (kg, > 0) on a floor with Coulomb friction `mu` (≥ 0),
    /// grasped at the end effector through the coupling spring–damper (bilateral in x/y).
    Cube {
        /// Cube mass (kg).
        mass: f64,
        /// Floor friction coefficient.
        mu: f64,
    },
    /// Door: a 0.1 × 1.0 × 2.2 m leaf of `mass` (kg, > 0) on a vertical hinge, held at the
    /// handle through the coupling spring–damper (when [`DoorGeometry::held`]). The hinge
    /// torque is `−damping · θ̇ − stiffness · θ` (θ the opening angle), so `damping` is in
    /// N·m·s/rad and `stiffness` in N·m/rad: the paper's `b` (kg/s) and `κ` (kg/s²) read per
    /// radian. `mu` (≥ 0) is the floor friction of the leaf's bottom edge, which carries the
    /// leaf's weight uniformly: a Coulomb torque of `mu · mass · g · width / 2`.
    Door {
        /// Leaf mass (kg).
        mass: f64,
        /// Hinge damping `b` (N·m·s/rad).
        damping: f64,
        /// Hinge spring `κ` (N·m/rad).
        stiffness: f64,
        /// Floor friction coefficient.
        mu: f64,
    },
}

impl Environment {
    pub(crate) fn validate(&self) -> Result<(), PlantError> {
        let ok = |x: f64| x.is_finite() && x >= 0.0;
        let bad = PlantError::InvalidParameter;
        match *self {
            Environment::None => Ok(()),
            Environment::Payload { mass } if !ok(mass) => {
                Err(bad("payload mass must be finite and ≥ 0"))
            }
            Environment::Cube { mass, .. } | Environment::Door { mass, .. }
                if !(mass.is_finite() && mass > 0.0) =>
            {
                Err(bad("cube and door mass must be finite and > 0"))
            }
            Environment::Cube { mu, .. } if !ok(mu) => {
                Err(bad("friction coefficient must be finite and ≥ 0"))
            }
            Environment::Door {
                damping,
                stiffness,
                mu,
                ..
            } if !(ok(damping) && ok(stiffness) && ok(mu)) => Err(bad(
                "door damping, stiffness and friction must be finite and ≥ 0",
            )),
            _ => Ok(()),
        }
    }
}

/// The stiff spring–damper that holds the cube's grasp point or the door's handle at the end
/// effector, in the horizontal plane only (the vertical is free: the hand may slide on the face
/// or along the handle). The force on the robot is `−k (p_ee − p_a) − d (ṗ_ee − ṗ_a)` on x/y.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Coupling {
    /// Stiffness `k` (N/m).
    pub stiffness: f64,
    /// Damping `d` (N·s/m).
    pub damping: f64,
}

impl Coupling {
    /// The force on the end effector (world axes, zero along z) at `p` moving at `pv`, held at
    /// the anchor `a` moving at `va` (x/y of the cube's grasp point or the door's handle).
    pub(crate) fn force(
        &self,
        p: &Vector3<f64>,
        pv: &Vector3<f64>,
        a: Vector2<f64>,
        va: Vector2<f64>,
    ) -> Vector3<f64> {
        let f = -(Vector2::new(p.x, p.y) - a) * self.stiffness
            - (Vector2::new(pv.x, pv.y) - va) * self.damping;
        Vector3::new(f.x, f.y, 0.0)
    }
}

impl Default for Coupling {
    /// `k = 2·10⁴ N/m`, `d = 300 N·s/m`: 5 mm of deflection under 100 N; with an effective
    /// end-effector mass down to 0.5 kg, `√(k/m) · dt = 0.2` and `d · dt / m = 0.6` at 1 kHz,
    /// inside the stability region of semi-implicit Euler (both below 2).
    fn default() -> Self {
        Coupling {
            stiffness: 2.0e4,
            damping: 300.0,
        }
    }
}

/// Where the door stands, relative to the end effector's initial position.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DoorGeometry {
    /// Distance of the handle from the hinge axis, along the leaf (m).
    pub handle_radius: f64,
    /// World yaw (rad) of the leaf, from the hinge towards its free edge, when closed (θ = 0).
    /// Opening (θ > 0) turns the leaf counter-clockwise seen from above.
    pub closed_direction: f64,
    /// Initial opening angle θ₀ (rad).
    pub initial_angle: f64,
    /// Whether the end effector holds the handle. The hinge is placed so that the handle is
    /// at the end effector's initial (x, y) at θ₀.
    pub held: bool,
}

impl Default for DoorGeometry {
    /// Handle at 0.9 m from the hinge, leaf along +y when closed (a robot facing +x pulls it
    /// open towards itself), closed, held.
    fn default() -> Self {
        DoorGeometry {
            handle_radius: 0.9,
            closed_direction: core::f64::consts::FRAC_PI_2,
            initial_angle: 0.0,
            held: true,
        }
    }
}

/// Gaussian noise and quantisation of the measured joint positions and velocities. A zero
/// standard deviation or resolution turns that part off.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SensorNoise {
    /// Standard deviation of the position noise (rad or m).
    pub q_std: f64,
    /// Standard deviation of the velocity noise (rad/s or m/s).
    pub v_std: f64,
    /// Position quantum, e.g. `2π / counts` of an encoder (rad or m).
    pub q_resolution: f64,
    /// Velocity quantum (rad/s or m/s).
    pub v_resolution: f64,
    /// Seed of the noise generator: the same seed gives the same measurements.
    pub seed: u64,
}

/// Settings of the plant.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PlantConfig {
    /// Largest integration step (s); a hold is split into equal substeps no longer than this.
    /// Default 1 ms (1 kHz).
    pub dt: f64,
    /// Control period of [`Plant::hold`](super::Plant::hold) (s). Default 1/150 s.
    pub control_period: f64,
    /// Spring–damper between the end effector and the cube or door handle.
    pub coupling: Coupling,
    /// Position of the cube's centre relative to the grasp point, which is the end effector's
    /// initial (x, y), in world axes (m). Default `(0.5, 0)`: the middle of the cube's −x face
    /// is grasped.
    pub cube_offset: [f64; 2],
    /// Where the door stands.
    pub door: DoorGeometry,
    /// Sensor noise on [`Plant::measure`](super::Plant::measure), `None` for exact measurements.
    pub noise: Option<SensorNoise>,
    /// A step whose joint speeds exceed this bound (rad/s or m/s) counts as diverged.
    /// Default 1000.
    pub max_speed: f64,
    /// Joint friction, `None` for frictionless joints (the controller's model has none).
    pub friction: Option<JointFriction>,
    /// How the simulated robot's inertial parameters differ from the model's, `None` for the
    /// model itself.
    pub mismatch: Option<InertialMismatch>,
}

impl Default for PlantConfig {
    fn default() -> Self {
        PlantConfig {
            dt: 1.0e-3,
            control_period: 1.0 / 150.0,
            coupling: Coupling::default(),
            cube_offset: [0.5, 0.0],
            door: DoorGeometry::default(),
            noise: None,
            max_speed: 1.0e3,
            friction: None,
            mismatch: None,
        }
    }
}

impl PlantConfig {
    pub(crate) fn validate(&self) -> Result<(), PlantError> {
        let pos = |x: f64| x.is_finite() && x > 0.0;
        let nonneg = |x: f64| x.is_finite() && x >= 0.0;
        let bad = PlantError::InvalidParameter;
        if !pos(self.dt) || !pos(self.control_period) || !pos(self.max_speed) {
            return Err(bad(
                "dt, control period and max speed must be finite and > 0",
            ));
        }
        if !nonneg(self.coupling.stiffness) || !nonneg(self.coupling.damping) {
            return Err(bad("coupling stiffness and damping must be finite and ≥ 0"));
        }
        let d = &self.door;
        if !self.cube_offset.iter().all(|x| x.is_finite())
            || !pos(d.handle_radius)
            || !d.closed_direction.is_finite()
            || !d.initial_angle.is_finite()
        {
            return Err(bad(
                "cube offset and door geometry must be finite (handle radius > 0)",
            ));
        }
        if let Some(n) = &self.noise
            && ![n.q_std, n.v_std, n.q_resolution, n.v_resolution]
                .iter()
                .all(|&x| nonneg(x))
        {
            return Err(bad("sensor noise and resolutions must be finite and ≥ 0"));
        }
        if self.friction.is_some_and(|f| !f.is_valid()) {
            return Err(bad("joint friction must be finite and ≥ 0"));
        }
        if self.mismatch.is_some_and(|m| !m.is_valid()) {
            return Err(bad(
                "inertial mismatch: mass and inertia fractions in [0, 1), CoM shift finite and ≥ 0",
            ));
        }
        Ok(())
    }
}
