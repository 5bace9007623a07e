//! Seeded Gaussian noise and quantisation of the measured joint state.

use nalgebra::SVector;

use super::SensorNoise;

/// SplitMix64 (Steele, Lea & Flood 2014): a tiny, well-mixed seeded generator, enough for
/// measurement noise, with normal deviates by the Box–Muller transform.
#[derive(Clone, Debug)]
pub(crate) struct Sensor {
    noise: SensorNoise,
    state: u64,
    spare: Option<f64>,
}

impl Sensor {
    pub fn new(noise: SensorNoise) -> Self {
        Sensor {
            noise,
            state: noise.seed,
            spare: None,
        }
    }

    fn next_u64(&mut self) -> u64 {
        self.state = self.state.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.state;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }

    /// Uniform in (0, 1].
    fn uniform(&mut self) -> f64 {
        ((self.next_u64() >> 11) as f64 + 1.0) * (1.0 / (1u64 << 53) as f64)
    }

    /// A standard normal deviate.
    fn normal(&mut self) -> f64 {
        if let Some(z) = self.spare.take() {
            return z;
        }
        let r = (-2.0 * self.uniform().ln()).sqrt();
        let (s, c) = (core::f64::consts::TAU * self.uniform()).sin_cos();
        self.spare = Some(r * s);
        r * c
    }

    /// `x + σ n`, rounded to the nearest multiple of `resolution` when it is positive.
    fn corrupt<const N: usize>(
        &mut self,
        x: &SVector<f64, N>,
        std: f64,
        resolution: f64,
    ) -> SVector<f64, N> {
        let mut y = *x;
        for yi in y.iter_mut() {
            if std > 0.0 {
                *yi += std * self.normal();
            }
            if resolution > 0.0 {
                *yi = (*yi / resolution).round() * resolution;
            }
        }
        y
    }

    /// The measured `(q, v)`.
    pub fn measure<const N: usize>(
        &mut self,
        q: &SVector<f64, N>,
        v: &SVector<f64, N>,
    ) -> (SVector<f64, N>, SVector<f64, N>) {
        let n = self.noise;
        (
            self.corrupt(q, n.q_std, n.q_resolution),
            self.corrupt(v, n.v_std, n.v_resolution),
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn noise_has_its_standard_deviation_and_quantisation_its_grid() {
        let noise = SensorNoise {
            q_std: 0.01,
            v_std: 0.0,
            q_resolution: 0.0,
            v_resolution: 0.25,
            seed: 7,
        };
        let mut s = Sensor::new(noise);
        let x = SVector::<f64, 10>::repeat(0.3);
        let (mut sum, mut sq, n) = (0.0, 0.0, 2000);
        for _ in 0..n {
            let (q, v) = s.measure(&x, &x);
            for e in (q - x).iter() {
                sum += e;
                sq += e * e;
            }
            assert!(v.iter().all(|&vi| vi == 0.25));
        }
        let count = (n * 10) as f64;
        let std = (sq / count - (sum / count).powi(2)).sqrt();
        // 20000 samples: the sample standard deviation is within 2 % of σ at > 4 sigmas.
        assert!((std / 0.01 - 1.0).abs() < 0.02, "{std}");
        assert!((sum / count).abs() < 0.01 * 4.0 / count.sqrt());
        // Same seed, same sequence.
        let (a, _) = Sensor::new(noise).measure(&x, &x);
        let (b, _) = Sensor::new(noise).measure(&x, &x);
        assert_eq!(a, b);
    }
}
