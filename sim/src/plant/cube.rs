//! The pushed cube: a 1 m cube sliding on the floor with Coulomb friction, planar state (x, y),
//! no yaw (the grasp is at the middle of a face, so a grasp force through the centre line does
//! not turn it; off-line torques are not modelled).

use nalgebra::Vector2;

/// Edge of the pushed cube (m).
pub const CUBE_EDGE: f64 = 1.0;

/// Planar state and parameters of the cube.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct Cube {
    pub mass: f64,
    pub mu: f64,
    /// Position of the centre on the floor (m).
    pub position: Vector2<f64>,
    /// Velocity of the centre (m/s).
    pub velocity: Vector2<f64>,
    /// The grasp point relative to the centre (m).
    pub grasp: Vector2<f64>,
}

impl Cube {
    /// The grasped point and its velocity.
    pub fn anchor(&self) -> (Vector2<f64>, Vector2<f64>) {
        (self.position + self.grasp, self.velocity)
    }

    /// One step of length `h` under the horizontal force `force` (N) and floor friction with
    /// normal load `mass · g`.
    ///
    /// Friction is the set-valued Coulomb law integrated implicitly (the time-stepping scheme of
    /// Stewart & Trinkle 1996 for one point): with the momentum `p = m v + h F` that the step
    /// would reach without friction, the cube sticks (`v = 0`) when `|p| ≤ h μ m g`, otherwise
    /// friction removes `h μ m g` of momentum against `p`. This is the limit of every
    /// regularisation (tanh, viscous with a stiction band) and needs no regularising velocity:
    /// a force below `μ m g` leaves a cube at rest exactly at rest, a force above it gives the
    /// acceleration `(F − μ m g) / m` along the force, and the step is unconditionally stable.
    pub fn step(&mut self, force: Vector2<f64>, g: f64, h: f64) {
        let p = self.velocity * self.mass + force * h;
        let limit = h * self.mu * self.mass * g;
        let n = p.norm();
        self.velocity = if n <= limit {
            Vector2::zeros()
        } else {
            p * ((n - limit) / (n * self.mass))
        };
        self.position += self.velocity * h;
    }

    /// Kinetic energy (J).
    pub fn energy(&self) -> f64 {
        0.5 * self.mass * self.velocity.norm_squared()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn cube(mu: f64) -> Cube {
        Cube {
            mass: 12.0,
            mu,
            position: Vector2::zeros(),
            velocity: Vector2::zeros(),
            grasp: Vector2::new(-0.5, 0.0),
        }
    }

    /// Below `μ m g` the cube does not move at all; above, it accelerates at
    /// `(F − μ m g) / m` along the force (exact for the implicit law, up to rounding).
    #[test]
    fn static_friction_holds_and_sliding_follows_coulomb() {
        let (g, h) = (9.81, 1e-3);
        let mut c = cube(0.5);
        let limit = 0.5 * 12.0 * g;
        for _ in 0..1000 {
            c.step(Vector2::new(0.99 * limit, 0.3), g, h);
        }
        assert_eq!(c.position, Vector2::zeros());
        let f = 1.5 * limit;
        for _ in 0..1000 {
            c.step(Vector2::new(f, 0.0), g, h);
        }
        let a = (f - limit) / 12.0;
        assert!((c.velocity.x - a * 1.0).abs() < 1e-9);
        // Semi-implicit Euler: x_n = a h² n (n + 1) / 2.
        assert!((c.position.x - a * h * h * 1000.0 * 1001.0 / 2.0).abs() < 1e-9);
        assert_eq!(c.velocity.y, 0.0);
        // Released, it decelerates at μ g and stops, never reverses.
        for _ in 0..2000 {
            c.step(Vector2::zeros(), g, h);
            assert!(c.velocity.x >= 0.0);
        }
        assert_eq!(c.velocity, Vector2::zeros());
    }
}
