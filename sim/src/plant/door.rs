//! The door: a 0.1 × 1.0 × 2.2 m leaf on a vertical hinge with damping, a torsional spring and
//! optional floor friction.

use nalgebra::Vector2;

/// Thickness of the leaf (m).
pub const DOOR_THICKNESS: f64 = 0.1;
/// Width of the leaf, hinge to free edge (m).
pub const DOOR_WIDTH: f64 = 1.0;
/// Height of the leaf (m).
pub const DOOR_HEIGHT: f64 = 2.2;

/// State and parameters of the door.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct Door {
    /// Moment of inertia about the hinge axis (kg·m²).
    pub inertia: f64,
    /// Hinge damping (N·m·s/rad).
    pub damping: f64,
    /// Hinge spring (N·m/rad).
    pub stiffness: f64,
    /// Coulomb torque of the floor friction (N·m).
    pub friction_torque: f64,
    /// Hinge position on the floor (m).
    pub hinge: Vector2<f64>,
    /// World yaw of the closed leaf (rad).
    pub closed_direction: f64,
    /// Handle distance from the hinge (m).
    pub handle_radius: f64,
    /// Opening angle θ (rad).
    pub angle: f64,
    /// Opening rate θ̇ (rad/s).
    pub rate: f64,
}

impl Door {
    /// Inertia of a uniform leaf of `mass` about a hinge axis on its edge, in its mid-plane:
    /// `m (W² / 3 + T² / 12)` (the height does not enter).
    pub fn hinge_inertia(mass: f64) -> f64 {
        mass * (DOOR_WIDTH * DOOR_WIDTH / 3.0 + DOOR_THICKNESS * DOOR_THICKNESS / 12.0)
    }

    /// Unit vector from the hinge along the leaf at angle `angle`.
    fn direction(&self, angle: f64) -> Vector2<f64> {
        let (s, c) = (self.closed_direction + angle).sin_cos();
        Vector2::new(c, s)
    }

    /// The handle's position and velocity.
    pub fn anchor(&self) -> (Vector2<f64>, Vector2<f64>) {
        let d = self.direction(self.angle);
        let r = self.handle_radius;
        (
            self.hinge + d * r,
            Vector2::new(-d.y, d.x) * (r * self.rate),
        )
    }

    /// One semi-implicit Euler step of length `h` with the horizontal force `force` (N) at the
    /// handle: `I θ̈ = r × F − b θ̇ − κ θ − τ_f sign(θ̇)`, the Coulomb floor torque `τ_f`
    /// integrated implicitly (set-valued, as for the cube), then `θ += h θ̇`.
    pub fn step(&mut self, force: Vector2<f64>, h: f64) {
        let d = self.direction(self.angle) * self.handle_radius;
        let torque = d.x * force.y - d.y * force.x;
        let p = self.inertia * self.rate
            + h * (torque - self.damping * self.rate - self.stiffness * self.angle);
        let limit = h * self.friction_torque;
        self.rate = if p.abs() <= limit {
            0.0
        } else {
            (p - limit * p.signum()) / self.inertia
        };
        self.angle += h * self.rate;
    }

    /// Kinetic energy of the leaf and potential energy of the hinge spring (J).
    pub fn energy(&self) -> f64 {
        0.5 * self.inertia * self.rate * self.rate + 0.5 * self.stiffness * self.angle * self.angle
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn handle_velocity_is_the_derivative_of_its_position() {
        let mut door = Door {
            inertia: Door::hinge_inertia(5.0),
            damping: 0.0,
            stiffness: 0.0,
            friction_torque: 0.0,
            hinge: Vector2::new(1.0, -0.2),
            closed_direction: 0.4,
            handle_radius: 0.9,
            angle: 0.3,
            rate: 0.7,
        };
        let (p0, v0) = door.anchor();
        let h = 1e-6;
        door.angle += h * door.rate;
        let (p1, _) = door.anchor();
        assert!(((p1 - p0) / h - v0).amax() < 1e-5);
        // A force along the leaf exerts no torque: the free leaf keeps its rate.
        let along = door.direction(door.angle) * 50.0;
        door.step(along, 1e-3);
        assert!((door.rate - 0.7).abs() < 1e-12);
    }
}
