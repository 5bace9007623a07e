//! Exponential and logarithm maps of SO(3) and SE(3) (Murray, Li & Sastry, "A Mathematical
//! Introduction to Robotic Manipulation", 1994, ch. 2; Pinocchio's `exp3`/`log3`/`exp6`/`log6`).
//! Twists are `(v, ω)`, linear first.

use nalgebra::{Matrix3, Vector3};

use super::{Motion, Se3, skew, skew_square};

/// Below this angle the closed forms are replaced by Taylor series.
const SMALL_ANGLE: f64 = 1e-4;

/// `vee(R − Rᵀ) / 2`, i.e. `sin θ · axis`.
#[inline(always)]
fn antisymmetric_vee(r: &Matrix3<f64>) -> Vector3<f64> {
    Vector3::new(
        r[(2, 1)] - r[(1, 2)],
        r[(0, 2)] - r[(2, 0)],
        r[(1, 0)] - r[(0, 1)],
    ) * 0.5
}

/// `(sin θ / θ, (1 − cos θ) / θ², (θ − sin θ) / θ³)`, by series near zero.
#[inline(always)]
fn rodrigues_coefficients(theta: f64) -> (f64, f64, f64) {
    let t2 = theta * theta;
    if theta < SMALL_ANGLE {
        (1.0 - t2 / 6.0, 0.5 - t2 / 24.0, 1.0 / 6.0 - t2 / 120.0)
    } else {
        let (s, c) = libm::sincos(theta);
        (s / theta, (1.0 - c) / t2, (theta - s) / (t2 * theta))
    }
}

/// `exp3(ω)`: the rotation by angle `|ω|` about `ω / |ω|` (Rodrigues' formula).
pub fn exp3(w: &Vector3<f64>) -> Matrix3<f64> {
    let (a, b, _) = rodrigues_coefficients(w.norm());
    Matrix3::identity() + skew(w) * a + skew_square(w) * b
}

/// `log3(R)`: the rotation vector `ω` with `exp3(ω) = R` and `|ω| ∈ [0, π]`.
///
/// Accurate near the identity (series) and near `θ = π`, where the axis is taken from the
/// symmetric part of `R` and its sign from the antisymmetric part.
pub fn log3(r: &Matrix3<f64>) -> Vector3<f64> {
    let cos = ((r.trace() - 1.0) * 0.5).clamp(-1.0, 1.0);
    let sin_axis = antisymmetric_vee(r);
    // atan2 keeps θ accurate at both ends, where acos or asin alone lose digits.
    let sin = sin_axis.norm();
    let theta = libm::atan2(sin, cos);
    if theta < SMALL_ANGLE {
        // θ / sin θ ≈ 1 + θ²/6
        sin_axis * (1.0 + theta * theta / 6.0)
    } else if theta > core::f64::consts::PI - 1e-3 {
        // R + Rᵀ = 2 cos θ I + 2 (1 − cos θ) a aᵀ: take the largest diagonal entry.
        let one_minus_cos = 1.0 - cos;
        let k = if r[(0, 0)] >= r[(1, 1)] && r[(0, 0)] >= r[(2, 2)] {
            0
        } else if r[(1, 1)] >= r[(2, 2)] {
            1
        } else {
            2
        };
        let ak = libm::sqrt(((r[(k, k)] - cos) / one_minus_cos).max(0.0));
        let mut axis = Vector3::zeros();
        for j in 0..3 {
            axis[j] = if j == k {
                ak
            } else {
                (r[(k, j)] + r[(j, k)]) * 0.5 / (one_minus_cos * ak)
            };
        }
        if axis.dot(&sin_axis) < 0.0 {
            axis = -axis;
        }
        axis * theta
    } else {
        sin_axis * (theta / sin)
    }
}

/// `exp6(ν)`: the placement reached by following the constant twist `ν = (v, ω)` for unit time,
/// `(exp3(ω), V(ω) v)` with `V = I + (1 − cos θ)/θ² [ω]× + (θ − sin θ)/θ³ [ω]×²`.
pub fn exp6(nu: &Motion) -> Se3 {
    let w = &nu.angular;
    let (a, b, c) = rodrigues_coefficients(w.norm());
    let k = skew(w);
    let k2 = skew_square(w);
    let rotation = Matrix3::identity() + k * a + k2 * b;
    let v = Matrix3::identity() + k * b + k2 * c;
    Se3::new(rotation, v * nu.linear)
}

/// `log6(M)`: the twist `ν` with `exp6(ν) = M` and `|ω| ∈ [0, π]`,
/// `ω = log3(R)`, `v = V⁻¹ t` with `V⁻¹ = I − ½ [ω]× + (1/θ² − cot(θ/2)/(2θ)) [ω]×²`.
pub fn log6(m: &Se3) -> Motion {
    let w = log3(&m.rotation);
    let theta = w.norm();
    let coef = if theta < SMALL_ANGLE {
        1.0 / 12.0 + theta * theta / 720.0
    } else {
        let half = 0.5 * theta;
        1.0 / (theta * theta) - libm::cos(half) / (libm::sin(half) * 2.0 * theta)
    };
    let v_inv = Matrix3::identity() - skew(&w) * 0.5 + skew_square(&w) * coef;
    Motion::new(v_inv * m.translation, w)
}
