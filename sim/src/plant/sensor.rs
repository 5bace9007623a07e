//! Seeded Gaussian noise and quantisation of the measured joint state.

use nalgebra::SVector;

use super::SensorNoise;
use super::rng::SplitMix64;

/// The noise stream of one sensor.
#[derive(Clone, Debug)]
pub(crate) struct Sensor {
    noise: SensorNoise,
    rng: SplitMix64,
}

impl Sensor {
    pub fn new(noise: SensorNoise) -> Self {
        Sensor {
            noise,
            rng: SplitMix64::new(noise.seed),
        }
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
                *yi += std * self.rng.normal();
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
