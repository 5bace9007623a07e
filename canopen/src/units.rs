//! Per-joint unit conversions between the drive's integers and the controller's SI values.
//!
//! With `u` = 2π for a revolute joint and 1 for a prismatic one, `s` = ±1 the direction,
//! `g` the gear ratio (motor revolutions, or motor-side metres, per joint revolution or metre),
//! `r` the encoder resolution (increments per motor revolution or motor-side metre), `r_v` the
//! velocity resolution (velocity units per motor revolution or metre per second: `r` for
//! increments/s, 60 for rpm, 60 000 for 0.001 rpm) and `T` the motor rated torque 0x6076
//! (mN·m; mN for a linear motor):
//!
//! ```text
//! increments   = s · r · g / u · (q − offset)      q in rad or m
//! velocity     = s · r_v · g / u · q̇               q̇ in rad/s or m/s
//! per mille    = s · 10⁶ / (g · T) · τ             τ in N·m or N, at the joint
//! ```
//!
//! Towards the drive, values are rounded to nearest and saturated to the integer's range
//! (commands first to the configured limits); a non-finite input is [`UnitsError::NonFinite`],
//! never a frame with a NaN turned into 0. Towards the controller, every integer has a finite
//! image: [`JointScaling::new`] refuses a scaling under which one would not.

use core::fmt;

/// A joint's kind, which sets the unit of one motor turn.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Axis {
    /// Rotary: positions in rad, resolutions per revolution.
    Revolute,
    /// Linear: positions in m, resolutions per metre.
    Prismatic,
}

/// The parameters of one joint's scaling, as configured.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ScalingParams {
    /// Rotary or linear.
    pub axis: Axis,
    /// Encoder increments per motor revolution (or per motor-side metre), > 0.
    pub resolution: f64,
    /// Motor revolutions (metres) per joint revolution (metre), > 0.
    pub gear_ratio: f64,
    /// Velocity units per motor revolution (metre) per second, > 0.
    pub velocity_resolution: f64,
    /// `true` when the drive's positive direction is the joint's negative one.
    pub inverted: bool,
    /// The joint position (rad or m) at increment 0.
    pub offset: f64,
    /// Motor rated torque 0x6076, mN·m (mN), > 0.
    pub rated_torque: f64,
    /// Largest |torque| commanded at the joint, N·m (N), ≥ 0.
    pub torque_limit: f64,
    /// Largest |velocity| commanded at the joint, rad/s (m/s), ≥ 0.
    pub velocity_limit: f64,
}

/// A parameter of [`ScalingParams`], to name the bad one.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Param {
    /// `resolution`.
    Resolution,
    /// `gear_ratio`.
    GearRatio,
    /// `velocity_resolution`.
    VelocityResolution,
    /// `offset`.
    Offset,
    /// `rated_torque`.
    RatedTorque,
    /// `torque_limit`.
    TorqueLimit,
    /// `velocity_limit`.
    VelocityLimit,
}

/// Why a conversion or a scaling was refused.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum UnitsError {
    /// A NaN or infinite value to convert.
    NonFinite,
    /// A scaling parameter that is non-finite or out of its range (or whose products are).
    InvalidScaling(Param),
}

impl fmt::Display for UnitsError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            UnitsError::NonFinite => write!(f, "non-finite value to send to a drive"),
            UnitsError::InvalidScaling(p) => {
                let name = match p {
                    Param::Resolution => "resolution (must be finite and > 0)",
                    Param::GearRatio => "gear_ratio (must be finite and > 0)",
                    Param::VelocityResolution => "velocity_resolution (must be finite and > 0)",
                    Param::Offset => "offset (must be finite)",
                    Param::RatedTorque => "rated_torque (must be finite and > 0)",
                    Param::TorqueLimit => "torque_limit (must be finite and >= 0)",
                    Param::VelocityLimit => "velocity_limit (must be finite and >= 0)",
                };
                write!(f, "invalid joint scaling: {name}")
            }
        }
    }
}

impl core::error::Error for UnitsError {}

/// A validated joint scaling with its factors precomputed.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct JointScaling {
    params: ScalingParams,
    increments_per_unit: f64,
    velocity_units_per_unit: f64,
    per_mille_per_unit: f64,
}

fn check(ok: bool, p: Param) -> Result<(), UnitsError> {
    if ok {
        Ok(())
    } else {
        Err(UnitsError::InvalidScaling(p))
    }
}

fn positive(x: f64, p: Param) -> Result<(), UnitsError> {
    check(x.is_finite() && x > 0.0, p)
}

fn non_negative(x: f64, p: Param) -> Result<(), UnitsError> {
    check(x.is_finite() && x >= 0.0, p)
}

/// A factor `x` (integer per SI unit) under which every integer up to `max` in magnitude has a
/// finite SI image (products of valid parameters can still overflow or underflow).
fn factor(x: f64, max: f64, p: Param) -> Result<f64, UnitsError> {
    check(x.is_finite() && x != 0.0 && (max / x).is_finite(), p).map(|()| x)
}

/// `x` rounded to nearest and saturated to `[lo, hi]`.
fn saturate(x: f64, lo: f64, hi: f64) -> f64 {
    libm::round(x).clamp(lo, hi)
}

fn finite(x: f64) -> Result<f64, UnitsError> {
    if x.is_finite() {
        Ok(x)
    } else {
        Err(UnitsError::NonFinite)
    }
}

impl JointScaling {
    /// Validates `params` and precomputes the factors.
    pub fn new(params: ScalingParams) -> Result<Self, UnitsError> {
        positive(params.resolution, Param::Resolution)?;
        positive(params.gear_ratio, Param::GearRatio)?;
        positive(params.velocity_resolution, Param::VelocityResolution)?;
        check(params.offset.is_finite(), Param::Offset)?;
        positive(params.rated_torque, Param::RatedTorque)?;
        non_negative(params.torque_limit, Param::TorqueLimit)?;
        non_negative(params.velocity_limit, Param::VelocityLimit)?;
        let sign = if params.inverted { -1.0 } else { 1.0 };
        let turn = match params.axis {
            Axis::Revolute => core::f64::consts::TAU,
            Axis::Prismatic => 1.0,
        };
        let g = params.gear_ratio;
        let (i32_max, i16_max) = (f64::from(i32::MAX) + 1.0, f64::from(i16::MAX) + 1.0);
        let scaling = JointScaling {
            params,
            increments_per_unit: factor(
                sign * params.resolution * g / turn,
                i32_max,
                Param::Resolution,
            )?,
            velocity_units_per_unit: factor(
                sign * params.velocity_resolution * g / turn,
                i32_max,
                Param::VelocityResolution,
            )?,
            per_mille_per_unit: factor(
                sign * 1.0e6 / (g * params.rated_torque),
                i16_max,
                Param::RatedTorque,
            )?,
        };
        // Positions are monotonic in the increments: the extremes bound every image.
        check(
            scaling.position(i32::MIN).is_finite() && scaling.position(i32::MAX).is_finite(),
            Param::Offset,
        )?;
        Ok(scaling)
    }

    /// The parameters this scaling was built from.
    pub const fn params(&self) -> &ScalingParams {
        &self.params
    }

    /// Joint position (rad or m) of a position actual value 0x6064.
    pub fn position(&self, increments: i32) -> f64 {
        f64::from(increments) / self.increments_per_unit + self.params.offset
    }

    /// Position value (increments) of a joint position, saturated to `i32`.
    pub fn increments(&self, q: f64) -> Result<i32, UnitsError> {
        let x = self.increments_per_unit * (finite(q)? - self.params.offset);
        Ok(saturate(x, f64::from(i32::MIN), f64::from(i32::MAX)) as i32)
    }

    /// Joint velocity (rad/s or m/s) of a velocity value 0x606C.
    pub fn velocity(&self, units: i32) -> f64 {
        f64::from(units) / self.velocity_units_per_unit
    }

    /// Velocity value of a joint velocity, saturated to `i32` (no limit applied).
    pub fn velocity_units(&self, v: f64) -> Result<i32, UnitsError> {
        let x = self.velocity_units_per_unit * finite(v)?;
        Ok(saturate(x, f64::from(i32::MIN), f64::from(i32::MAX)) as i32)
    }

    /// Joint torque (N·m or N) of a per-mille torque value 0x6071 / 0x6077.
    pub fn torque(&self, per_mille: i16) -> f64 {
        f64::from(per_mille) / self.per_mille_per_unit
    }

    /// Per-mille value of a joint torque, saturated to `i16` (no limit applied).
    pub fn per_mille(&self, tau: f64) -> Result<i16, UnitsError> {
        let x = self.per_mille_per_unit * finite(tau)?;
        Ok(saturate(x, f64::from(i16::MIN), f64::from(i16::MAX)) as i16)
    }

    /// The target torque 0x6071 for a commanded joint torque: limited to ±`torque_limit`, then
    /// converted and saturated.
    pub fn torque_command(&self, tau: f64) -> Result<i16, UnitsError> {
        let l = self.params.torque_limit;
        self.per_mille(finite(tau)?.clamp(-l, l))
    }

    /// The target velocity 0x60FF for a commanded joint velocity: limited to ±`velocity_limit`,
    /// then converted and saturated.
    pub fn velocity_command(&self, v: f64) -> Result<i32, UnitsError> {
        let l = self.params.velocity_limit;
        self.velocity_units(finite(v)?.clamp(-l, l))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use core::f64::consts::PI;

    /// A Panda-like joint: 2¹⁹ increments per motor turn, 1:100 gear, velocity in increments/s,
    /// rated torque 1.5 N·m, limits 87 N·m and 2.175 rad/s.
    fn arm_joint() -> ScalingParams {
        ScalingParams {
            axis: Axis::Revolute,
            resolution: 524_288.0,
            gear_ratio: 100.0,
            velocity_resolution: 524_288.0,
            inverted: false,
            offset: 0.0,
            rated_torque: 1500.0,
            torque_limit: 87.0,
            velocity_limit: 2.175,
        }
    }

    #[test]
    fn revolute_joint_scales_by_resolution_gear_and_turn() {
        let s = JointScaling::new(ScalingParams {
            resolution: 4096.0,
            gear_ratio: 10.0,
            velocity_resolution: 60.0, // rpm
            ..arm_joint()
        })
        .unwrap();
        // Half a joint turn = 5 motor turns = 20 480 increments.
        assert_eq!(s.increments(PI), Ok(20_480));
        assert!((s.position(20_480) - PI).abs() < 1e-12);
        // 1 joint rev/s = 10 motor rev/s = 600 rpm.
        assert_eq!(s.velocity_units(core::f64::consts::TAU), Ok(600));
        assert!((s.velocity(600) - core::f64::consts::TAU).abs() < 1e-12);
        // Rated motor torque 1.5 N·m, gear 10: 1000 ‰ = 15 N·m at the joint.
        assert_eq!(s.per_mille(15.0), Ok(1000));
        assert!((s.torque(-500) + 7.5).abs() < 1e-12);
    }

    #[test]
    fn direction_and_offset() {
        let s = JointScaling::new(ScalingParams {
            axis: Axis::Prismatic,
            resolution: 1.0e6, // increments per metre
            gear_ratio: 1.0,
            velocity_resolution: 1.0e6,
            inverted: true,
            offset: 0.25,
            rated_torque: 100_000.0, // 100 N rated force
            torque_limit: 50.0,
            velocity_limit: 0.5,
        })
        .unwrap();
        assert_eq!(s.increments(0.25), Ok(0));
        assert_eq!(s.increments(0.26), Ok(-10_000));
        assert!((s.position(-10_000) - 0.26).abs() < 1e-12);
        assert_eq!(s.velocity_units(0.1), Ok(-100_000));
        // 10 N is 100 ‰ of 100 N, negated.
        assert_eq!(s.per_mille(10.0), Ok(-100));
    }

    #[test]
    fn commands_saturate_to_limits_and_integer_ranges() {
        let s = JointScaling::new(arm_joint()).unwrap();
        // 87 N·m at the joint / (100 · 1.5 N·m) = 580 ‰.
        assert_eq!(s.torque_command(1.0e3), Ok(580));
        assert_eq!(s.torque_command(-1.0e3), Ok(-580));
        assert_eq!(s.per_mille(1.0e9), Ok(i16::MAX));
        assert_eq!(s.per_mille(-1.0e9), Ok(i16::MIN));
        assert_eq!(s.velocity_units(1.0e9), Ok(i32::MAX));
        assert_eq!(s.increments(-1.0e300), Ok(i32::MIN));
        let vmax = s.velocity_command(10.0).unwrap();
        assert_eq!(vmax, s.velocity_units(2.175).unwrap());
    }

    #[test]
    fn non_finite_inputs_are_refused() {
        let s = JointScaling::new(arm_joint()).unwrap();
        for x in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
            assert_eq!(s.increments(x), Err(UnitsError::NonFinite));
            assert_eq!(s.velocity_units(x), Err(UnitsError::NonFinite));
            assert_eq!(s.per_mille(x), Err(UnitsError::NonFinite));
            assert_eq!(s.torque_command(x), Err(UnitsError::NonFinite));
            assert_eq!(s.velocity_command(x), Err(UnitsError::NonFinite));
        }
    }

    #[test]
    fn invalid_parameters_are_named() {
        let bad = |p: ScalingParams| JointScaling::new(p).err();
        let j = arm_joint();
        assert_eq!(
            bad(ScalingParams {
                resolution: 0.0,
                ..j
            }),
            Some(UnitsError::InvalidScaling(Param::Resolution))
        );
        assert_eq!(
            bad(ScalingParams {
                gear_ratio: -1.0,
                ..j
            }),
            Some(UnitsError::InvalidScaling(Param::GearRatio))
        );
        assert_eq!(
            bad(ScalingParams {
                velocity_resolution: f64::NAN,
                ..j
            }),
            Some(UnitsError::InvalidScaling(Param::VelocityResolution))
        );
        assert_eq!(
            bad(ScalingParams {
                offset: f64::INFINITY,
                ..j
            }),
            Some(UnitsError::InvalidScaling(Param::Offset))
        );
        assert_eq!(
            bad(ScalingParams {
                rated_torque: 0.0,
                ..j
            }),
            Some(UnitsError::InvalidScaling(Param::RatedTorque))
        );
        assert_eq!(
            bad(ScalingParams {
                torque_limit: -1.0,
                ..j
            }),
            Some(UnitsError::InvalidScaling(Param::TorqueLimit))
        );
        assert_eq!(
            bad(ScalingParams {
                velocity_limit: f64::NAN,
                ..j
            }),
            Some(UnitsError::InvalidScaling(Param::VelocityLimit))
        );
        // Products that overflow are refused too, and so are scalings under which some integer
        // has an infinite image.
        assert_eq!(
            bad(ScalingParams {
                resolution: 1e300,
                gear_ratio: 1e300,
                ..j
            }),
            Some(UnitsError::InvalidScaling(Param::Resolution))
        );
        assert_eq!(
            bad(ScalingParams {
                resolution: 1e-300,
                gear_ratio: 1e-10,
                ..j
            }),
            Some(UnitsError::InvalidScaling(Param::Resolution))
        );
        assert_eq!(
            bad(ScalingParams {
                resolution: 1e-290,
                offset: f64::MAX,
                ..j
            }),
            Some(UnitsError::InvalidScaling(Param::Offset))
        );
    }
}
