//! What lies between the controller and the plant on a real robot: the joints' encoders and
//! drives and the bus between them and the controller.
//!
//! The plant runs in substeps of `h = period / n` (`n = ⌈period / plant_dt⌉`), and the link at
//! the same rate, as a drive's inner loops do:
//!
//! - **Encoders.** Each substep the drive samples the joint position, quantised to its
//!   encoder's resolution (`2π / counts` for a revolute joint, [`Encoders::linear_resolution`]
//!   for a prismatic one) after the plant's white noise ([`SensorNoise`](crate::plant::SensorNoise)),
//!   and estimates the velocity by differencing consecutive positions,
//!   `v_raw = (q_k − q_{k−1}) / h`, through a first-order low-pass filter of cut-off `f_c`,
//!   `v_k = v_{k−1} + α (v_raw − v_{k−1})`, `α = 1 − exp(−2π f_c h)`.
//! - **Latency.** The controller receives the sample taken [`Latency::measurement`] periods
//!   earlier (stamped with its sample time, as a CANopen synchronous PDO is sampled at SYNC),
//!   and its command reaches the drives [`Latency::command`] periods after it was issued; both
//!   are rounded to whole substeps.
//! - **Drives.** A drive takes its target torque clamped to the joint's effort limit and
//!   quantised to [`Drives::torque_step`] of that limit (CiA 402's target torque, object
//!   0x6071, is in thousandths of the rated torque), and its current loop follows the target as
//!   a first-order lag of time constant `T_c`, discretised exactly under the substep's hold:
//!   `τ_k = τ_{k−1} + (1 − exp(−h / T_c)) (τ* − τ_{k−1})`, stable at any step.
//!
//! A link with none of these ([`LinkConfig::is_transparent`]) is the ideal one: the loop then
//! holds each command on the plant for the whole period and measures at the tick.

use std::collections::VecDeque;

use gmlmpc_core::multibody::{JointKind, Model};
use nalgebra::SVector;

use crate::plant::Measurement;

/// The joints' position encoders and the drives' velocity estimate.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Encoders {
    /// Counts per revolution of a revolute joint's encoder.
    pub counts_per_rev: f64,
    /// Resolution of a prismatic joint's position (m).
    pub linear_resolution: f64,
    /// Cut-off of the first-order filter on the differenced positions (Hz).
    pub velocity_cutoff: f64,
}

/// The drives' torque interface.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Drives {
    /// Torque quantum as a fraction of the joint's effort limit.
    pub torque_step: f64,
    /// Time constant of the current (torque) loop (s); 0 follows the target at once.
    pub current_loop: f64,
}

/// Transport delays, in control periods (fractions allowed).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Latency {
    /// From the sample to the controller.
    pub measurement: f64,
    /// From the controller to the drives.
    pub command: f64,
}

impl Latency {
    /// No delay.
    pub const NONE: Latency = Latency {
        measurement: 0.0,
        command: 0.0,
    };
}

/// Encoders, drives and delays of the loop.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LinkConfig {
    /// Quantised positions and filtered differenced velocities; `None`: the plant's
    /// measurement as it is.
    pub encoders: Option<Encoders>,
    /// Quantised torques through a current loop; `None`: the command as it is.
    pub drives: Option<Drives>,
    /// Measurement and command delays.
    pub latency: Latency,
}

impl LinkConfig {
    /// The ideal link: exact, instantaneous.
    pub const IDEAL: LinkConfig = LinkConfig {
        encoders: None,
        drives: None,
        latency: Latency::NONE,
    };

    /// Whether the link changes nothing.
    pub fn is_transparent(&self) -> bool {
        self.encoders.is_none() && self.drives.is_none() && self.latency == Latency::NONE
    }

    /// `None` when every value is in range, else what is not.
    pub(crate) fn invalid(&self) -> Option<&'static str> {
        let pos = |x: f64| x.is_finite() && x > 0.0;
        let nonneg = |x: f64| x.is_finite() && x >= 0.0;
        if self.encoders.is_some_and(|e| {
            !(pos(e.counts_per_rev) && pos(e.linear_resolution) && pos(e.velocity_cutoff))
        }) {
            return Some("encoder counts, resolution and velocity cut-off must be finite and > 0");
        }
        if self
            .drives
            .is_some_and(|d| !(nonneg(d.torque_step) && nonneg(d.current_loop)))
        {
            return Some("drive torque step and current-loop time constant must be finite and ≥ 0");
        }
        let l = self.latency;
        if !(nonneg(l.measurement) && nonneg(l.command)) || l.measurement + l.command > 8.0 {
            return Some("latencies must be finite, ≥ 0 and at most 8 periods together");
        }
        None
    }

    /// The substeps of `n` per period that each delay rounds to: (measurement, command).
    pub fn delay_substeps(&self, n: usize) -> (usize, usize) {
        let k = |periods: f64| (periods * n as f64).round() as usize;
        (k(self.latency.measurement), k(self.latency.command))
    }
}

/// The link's state over a run (see the [module](self) docs).
#[derive(Clone, Debug)]
pub(crate) struct Link<const NV: usize> {
    config: LinkConfig,
    h: f64,
    /// Position quantum of each joint (0: none).
    quantum: SVector<f64, NV>,
    effort: SVector<f64, NV>,
    /// Samples, newest last; the front one is what the controller receives.
    samples: VecDeque<Measurement<NV>>,
    /// Commands on their way, with the substeps left before they reach the drives.
    commands: VecDeque<(usize, SVector<f64, NV>)>,
    delays: (usize, usize),
    last_q: SVector<f64, NV>,
    velocity: SVector<f64, NV>,
    target: SVector<f64, NV>,
    torque: SVector<f64, NV>,
}

impl<const NV: usize> Link<NV> {
    /// The link of `model`'s joints at substep `h`, `n` substeps a period, starting from the
    /// plant's first measurement `first` (its true velocity taken as the filter's state, the
    /// drives at rest at `tau0`).
    pub fn new(
        config: LinkConfig,
        model: &Model<NV>,
        h: f64,
        n: usize,
        first: &Measurement<NV>,
        tau0: &SVector<f64, NV>,
    ) -> Self {
        let quantum = SVector::from_fn(|i, _| match (config.encoders, model.joints[i].kind) {
            (None, _) => 0.0,
            (Some(e), JointKind::Revolute { .. }) => core::f64::consts::TAU / e.counts_per_rev,
            (Some(e), JointKind::Prismatic { .. }) => e.linear_resolution,
        });
        let effort = SVector::from_fn(|i, _| model.joints[i].limits.effort);
        let delays = config.delay_substeps(n);
        let mut link = Link {
            config,
            h,
            quantum,
            effort,
            samples: VecDeque::with_capacity(delays.0 + 2),
            commands: VecDeque::with_capacity(n * 10),
            delays,
            last_q: quantise(&first.q, &quantum),
            velocity: first.v,
            target: *tau0,
            torque: *tau0,
        };
        let sample = link.encode(first);
        for _ in 0..=delays.0 {
            link.samples.push_back(sample);
        }
        link
    }

    /// The sample of the plant's measurement `y` through the encoders.
    fn encode(&mut self, y: &Measurement<NV>) -> Measurement<NV> {
        let Some(e) = self.config.encoders else {
            return *y;
        };
        let q = quantise(&y.q, &self.quantum);
        let raw = (q - self.last_q) / self.h;
        let alpha = 1.0 - (-core::f64::consts::TAU * e.velocity_cutoff * self.h).exp();
        self.velocity += (raw - self.velocity) * alpha;
        self.last_q = q;
        Measurement {
            time: y.time,
            q,
            v: self.velocity,
        }
    }

    /// Takes the plant's measurement after a substep.
    pub fn sample(&mut self, y: &Measurement<NV>) {
        let sample = self.encode(y);
        self.samples.push_back(sample);
        while self.samples.len() > self.delays.0 + 1 {
            self.samples.pop_front();
        }
    }

    /// What the controller receives now.
    pub fn measurement(&self) -> Measurement<NV> {
        // `new` fills the queue, and `sample` never empties it.
        self.samples.front().copied().unwrap_or(Measurement {
            time: f64::NAN,
            q: SVector::repeat(f64::NAN),
            v: SVector::repeat(f64::NAN),
        })
    }

    /// The controller issues `tau`.
    pub fn command(&mut self, tau: &SVector<f64, NV>) {
        self.commands.push_back((self.delays.1, *tau));
    }

    /// The torque the drives apply over the next substep.
    pub fn torque(&mut self) -> SVector<f64, NV> {
        while let Some((0, tau)) = self.commands.front().copied() {
            self.target = self.drive_target(&tau);
            self.commands.pop_front();
        }
        for (left, _) in self.commands.iter_mut() {
            *left -= 1;
        }
        if let Some(d) = self.config.drives
            && d.current_loop > 0.0
        {
            let beta = 1.0 - (-self.h / d.current_loop).exp();
            self.torque += (self.target - self.torque) * beta;
        } else {
            self.torque = self.target;
        }
        self.torque
    }

    /// `tau` clamped to the effort limits and quantised at the drives' step.
    fn drive_target(&self, tau: &SVector<f64, NV>) -> SVector<f64, NV> {
        let step = self.config.drives.map_or(0.0, |d| d.torque_step);
        SVector::from_fn(|i, _| {
            let e = self.effort[i];
            let t = if e > 0.0 { tau[i].clamp(-e, e) } else { tau[i] };
            let quantum = step * e;
            if quantum > 0.0 {
                (t / quantum).round() * quantum
            } else {
                t
            }
        })
    }
}

/// `x` rounded to the nearest multiple of each positive quantum.
fn quantise<const NV: usize>(x: &SVector<f64, NV>, quantum: &SVector<f64, NV>) -> SVector<f64, NV> {
    SVector::from_fn(|i, _| {
        let s = quantum[i];
        if s > 0.0 {
            (x[i] / s).round() * s
        } else {
            x[i]
        }
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use gmlmpc_core::robots::MOBILE_IIWA14;

    const NV: usize = 10;

    fn at(time: f64, q: f64, v: f64) -> Measurement<NV> {
        Measurement {
            time,
            q: SVector::repeat(q),
            v: SVector::repeat(v),
        }
    }

    fn link(config: LinkConfig, n: usize) -> Link<NV> {
        Link::new(
            config,
            &MOBILE_IIWA14,
            1e-3,
            n,
            &at(0.0, 0.0, 0.0),
            &SVector::zeros(),
        )
    }

    /// 2¹⁰ counts per revolution: a position is rounded to the nearest multiple of 2π/1024 on
    /// revolute joints, of the linear resolution on the prismatic base joints; the velocity is
    /// the filtered difference of those rounded positions.
    #[test]
    fn encoders_quantise_positions_and_difference_them_through_the_filter() {
        let e = Encoders {
            counts_per_rev: 1024.0,
            linear_resolution: 1e-3,
            velocity_cutoff: 1e9,
        };
        let mut l = link(
            LinkConfig {
                encoders: Some(e),
                ..LinkConfig::IDEAL
            },
            1,
        );
        let step = core::f64::consts::TAU / 1024.0;
        l.sample(&at(1e-3, 2.4 * step, 0.0));
        let y = l.measurement();
        // The arm joints (revolute) round 2.4 counts to 2; the base's x and y (prismatic, 1 mm)
        // round 2.4 · 6.1 mm = 14.7 mm to 15 mm.
        assert!((y.q[5] - 2.0 * step).abs() < 1e-15, "{}", y.q[5]);
        assert!((y.q[0] - 0.015).abs() < 1e-15, "{}", y.q[0]);
        // An unbounded cut-off passes the raw difference: two counts in 1 ms.
        assert!((y.v[5] - 2.0 * step / 1e-3).abs() < 1e-9, "{}", y.v[5]);
    }

    /// Half a period of measurement delay at 8 substeps a period is 4 substeps: the controller
    /// receives the sample taken 4 substeps ago; a command of 2 periods reaches the drives 16
    /// substeps after it was issued.
    #[test]
    fn delays_are_whole_substeps_of_the_given_periods() {
        let config = LinkConfig {
            latency: Latency {
                measurement: 0.5,
                command: 2.0,
            },
            ..LinkConfig::IDEAL
        };
        let mut l = link(config, 8);
        l.command(&SVector::repeat(1.0));
        for k in 1..=20 {
            let tau = l.torque();
            assert_eq!(tau[3], if k > 16 { 1.0 } else { 0.0 }, "substep {k}");
            l.sample(&at(k as f64 * 1e-3, k as f64, 0.0));
            assert_eq!(l.measurement().q[3], (k.max(4) - 4) as f64, "substep {k}");
        }
    }

    /// The drives quantise to a thousandth of the effort limit (320 N·m: 0.32 N·m on the
    /// iiwa14's first arm joint) and follow through the current loop as exp(−t/T_c).
    #[test]
    fn drives_quantise_the_torque_and_follow_it_with_the_current_loops_time_constant() {
        let config = LinkConfig {
            drives: Some(Drives {
                torque_step: 1e-3,
                current_loop: 5e-3,
            }),
            ..LinkConfig::IDEAL
        };
        let mut l = link(config, 1);
        l.command(&SVector::repeat(10.1));
        let mut tau = SVector::<f64, NV>::zeros();
        for _ in 0..5 {
            tau = l.torque();
        }
        // 10.1 N·m rounds to 32 quanta of 0.32 N·m: 10.24 N·m; after 5 substeps of 1 ms at
        // T_c = 5 ms, 1 − e⁻¹ of it.
        let target = 32.0 * 0.32;
        let expected = target * (1.0 - (-1.0f64).exp());
        assert!((tau[3] - expected).abs() < 1e-12, "{}", tau[3]);
        // Beyond the effort limit, the limit.
        l.command(&SVector::repeat(1e6));
        for _ in 0..200 {
            tau = l.torque();
        }
        assert!((tau[3] - 320.0).abs() < 1e-9);
    }
}
