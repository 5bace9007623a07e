//! Admittance control of the velocity-driven base (the paper's section III-C): the
//! controller's base torques `τ` (forces along x, y and the yaw moment) drive a virtual
//! mass–damper `M v̇ + D v = τ`, whose velocity `v` is the command of the base's CSV drives.
//!
//! Discretised implicitly in the damping, `v⁺ = (v + h τ / M) / (1 + h D / M)`, stable for
//! any step `h`.

/// The base's virtual mass–damper, one axis per base joint.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Admittance<const N: usize> {
    mass: [f64; N],
    damping: [f64; N],
    velocity: [f64; N],
}

impl<const N: usize> Admittance<N> {
    /// A mass–damper at rest; `mass` > 0 and `damping` ≥ 0 (checked by the configuration).
    pub fn new(mass: [f64; N], damping: [f64; N]) -> Self {
        Admittance {
            mass,
            damping,
            velocity: [0.0; N],
        }
    }

    /// Starts from the measured velocity.
    pub fn reset(&mut self, velocity: &[f64; N]) {
        self.velocity = *velocity;
    }

    /// One step of `h` seconds under `tau`; returns the velocity command. A non-finite `tau`
    /// leaves the velocity unchanged.
    pub fn step(&mut self, tau: &[f64; N], h: f64) -> &[f64; N] {
        for i in 0..N {
            if tau[i].is_finite() {
                let m = self.mass[i];
                self.velocity[i] =
                    (self.velocity[i] + h * tau[i] / m) / (1.0 + h * self.damping[i] / m);
            }
        }
        &self.velocity
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn settles_at_force_over_damping() {
        let mut a = Admittance::new([80.0, 80.0, 10.0], [400.0, 400.0, 40.0]);
        let tau = [40.0, -20.0, 4.0];
        for _ in 0..3000 {
            a.step(&tau, 1e-3);
        }
        let v = *a.step(&tau, 1e-3);
        for i in 0..3 {
            let d = [400.0, 400.0, 40.0][i];
            assert!((v[i] - tau[i] / d).abs() < 1e-6, "{v:?}");
        }
        // A huge step stays bounded (implicit damping).
        let mut b = Admittance::new([1.0], [10.0]);
        let v = b.step(&[1.0], 1e6)[0];
        assert!(v > 0.0 && v <= 0.1 + 1e-9);
        b.reset(&[0.5]);
        assert_eq!(b.step(&[f64::NAN], 1.0)[0], 0.5);
    }
}
