//! What the controller reads each tick: the joint positions and velocities and the time, with
//! the plausibility checks that turn a bad reading into the safe command.

use nalgebra::SVector;

/// One reading of the robot's joints.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Measurement<const NV: usize> {
    /// Joint positions, base first (m, rad).
    pub q: SVector<f64, NV>,
    /// Joint velocities (m/s, rad/s).
    pub v: SVector<f64, NV>,
    /// Time of the reading (s); the reference is sampled at `t + k·dt`.
    pub t: f64,
}

impl<const NV: usize> Measurement<NV> {
    /// Whether `q`, `v` and `t` are all finite.
    pub fn is_finite(&self) -> bool {
        self.t.is_finite() && self.q.iter().chain(self.v.iter()).all(|x| x.is_finite())
    }

    /// The state `x = (q, v)` of the optimal-control problem.
    pub fn state<const NX: usize>(&self) -> SVector<f64, NX> {
        const { assert!(NX == 2 * NV, "x = (q, v)") };
        SVector::from_fn(|i, _| if i < NV { self.q[i] } else { self.v[i - NV] })
    }
}

/// The largest change between two consecutive readings that is still believed: beyond it a
/// reading is an absurd jump (a glitch of an encoder or of the bus) and the tick gives the safe
/// command. `f64::INFINITY` disables a check.
///
/// A refused but finite reading still becomes the one the next is compared with: a one-tick
/// spike costs two ticks of safe command (out and back), a persistent change is believed from
/// the tick after it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct JumpLimits {
    /// Largest `|q_i − q_i,previous|` of any joint (m or rad).
    pub position: f64,
    /// Largest `|v_i − v_i,previous|` of any joint (m/s or rad/s).
    pub velocity: f64,
}

impl JumpLimits {
    /// No check.
    pub const NONE: JumpLimits = JumpLimits {
        position: f64::INFINITY,
        velocity: f64::INFINITY,
    };

    /// Whether both limits are positive (infinity allowed) and not NaN.
    pub fn is_valid(&self) -> bool {
        self.position > 0.0 && self.velocity > 0.0
    }

    /// Whether `next` is within the limits of `previous`.
    pub fn accepts<const NV: usize>(
        &self,
        previous: &Measurement<NV>,
        next: &Measurement<NV>,
    ) -> bool {
        let within = |a: &SVector<f64, NV>, b: &SVector<f64, NV>, limit: f64| {
            a.iter().zip(b.iter()).all(|(x, y)| (x - y).abs() <= limit)
        };
        within(&previous.q, &next.q, self.position) && within(&previous.v, &next.v, self.velocity)
    }
}
