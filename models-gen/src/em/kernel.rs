//! Shared pieces of the register-tiled E- and M-step kernels.
//!
//! The kernels are compiled once per instruction set with the `multiversion` attribute (AVX-512
//! with FMA, AVX2 with FMA, and the baseline), the best one chosen at run time. Their tiles are
//! `R` rows × `W` lanes of accumulators: `W` = 16 with AVX-512 and 8 with AVX2 keeps 8 vector
//! accumulators in flight (enough to cover the multiply-add latency) without spilling.

/// Rows per register tile: rows of `Uᵀ` in the E-step, rows of the covariance in the M-step;
/// they share each load of a sample's values.
pub const R: usize = 4;

/// The largest lane count of any kernel (padding of the sample layouts).
pub const W_MAX: usize = 16;

/// `a·b + c`: fused when the calling kernel was compiled with FMA (one rounding, one
/// instruction), else a multiply and an add (a software `fma` would be far slower).
#[inline(always)]
pub fn madd<const FMA: bool>(a: f64, b: f64, c: f64) -> f64 {
    if FMA { a.mul_add(b, c) } else { a * b + c }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn madd_fused_and_unfused_agree_up_to_rounding() {
        let (a, b, c) = (0.1, 3.0, -0.3);
        assert_eq!(madd::<false>(a, b, c), a * b + c);
        assert_eq!(madd::<true>(a, b, c), a.mul_add(b, c));
        assert!((madd::<true>(a, b, c) - madd::<false>(a, b, c)).abs() < 1e-16);
    }
}
