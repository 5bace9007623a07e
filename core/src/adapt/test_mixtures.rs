//! Small hand-made mixtures for the estimator tests: 2-D task errors, two tasks with
//! well-separated means and known damping and stiffness, regressions with known GMR means.

use super::{Bounds, GmlMpcConfig, ParamMap, Prediction, Selection, Switch, Task, Update};
use crate::gmm::baked::KnownEnvironment;
use crate::gmm::kernel::LN_2PI;
use crate::gmm::{Gmm, GmmParts, Gmr, GmrParts};

/// N(mean, σ² I) in 2-D, unscaled: ln p = −ln 2π − 2 ln σ − |x − mean|² / (2σ²).
pub(crate) fn gaussian(mean: [f64; 2], sigma: f64) -> Gmm<2, 1> {
    Gmm::new(gaussian_parts(mean, sigma)).unwrap()
}

fn gaussian_parts(mean: [f64; 2], sigma: f64) -> GmmParts<2, 1> {
    GmmParts {
        log_weights: [0.0],
        log_norms: [-LN_2PI - 2.0 * sigma.ln()],
        means: [mean],
        chol_columns: [[[sigma, 0.0], [0.0, sigma]]],
        inv_diag: [[1.0 / sigma; 2]],
        offset: [0.0; 2],
        inv_scale: [1.0; 2],
    }
}

/// One component over [e_x, y] with input N(mean_in, I) and
/// E[y_o | e_x] = out_mean_o + slope_o (e_0 − mean_in_0).
pub(crate) fn regression_at<const DO: usize>(
    mean_in: [f64; 2],
    out_mean: [f64; DO],
    slope: [f64; DO],
) -> Gmr<2, DO, 1> {
    Gmr::new(GmrParts {
        input: gaussian_parts(mean_in, 1.0),
        out_means: [out_mean],
        // With L_in = I, B = Σ_out,in: column 0 is the slope, column 1 zero.
        cross: [[slope, [0.0; DO]]],
        cond_cov: [[[0.0; DO]; DO]],
        out_offset: [0.0; DO],
        out_scale: [1.0; DO],
    })
    .unwrap()
}

/// A regression centred at the origin predicting `out_mean` everywhere.
pub(crate) fn regression<const DO: usize>(out_mean: [f64; DO]) -> Gmr<2, DO, 1> {
    regression_at([0.0; 2], out_mean, [0.0; DO])
}

/// Two tasks: 0 ("carry") around (1, 0), b = 0, κ = 0, E[m | e_x] = 3 + 2 (e_0 − 1) and
/// f_sz = 9.81 m; 1 ("door") around (−1, 0), b = 2, κ = 9, m = 10, f_sz = 0. GMM_B σ = 0.5.
pub(crate) struct Bank {
    pub(crate) a: [Gmr<2, 7, 1>; 2],
    pub(crate) b: [Gmm<2, 1>; 2],
}

/// The known environments of [`Bank`].
pub(crate) const KNOWN: [KnownEnvironment; 2] = [
    KnownEnvironment {
        damping: 0.0,
        stiffness: 0.0,
    },
    KnownEnvironment {
        damping: 2.0,
        stiffness: 9.0,
    },
];

impl Bank {
    pub(crate) fn new() -> Self {
        Bank {
            a: [
                regression_at(
                    [1.0, 0.0],
                    [3.0, 0.0, 0.0, 0.0, 0.0, 0.0, 9.81 * 3.0],
                    [2.0, 0.0, 0.0, 0.0, 0.0, 0.0, 9.81 * 2.0],
                ),
                regression_at([-1.0, 0.0], [10.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0], [0.0; 7]),
            ],
            b: [gaussian([1.0, 0.0], 0.5), gaussian([-1.0, 0.0], 0.5)],
        }
    }

    pub(crate) fn tasks(&self) -> [Task<'_, 2, 7>; 2] {
        core::array::from_fn(|j| Task {
            gmm_a: &self.a[j],
            gmm_b: &self.b[j],
            known: KNOWN[j],
            task: ["carry", "door"][j],
        })
    }
}

/// Selection after 3 consecutive ticks with a margin of 1 nat; τ = 0.05 s.
pub(crate) fn config() -> GmlMpcConfig<7> {
    GmlMpcConfig {
        map: ParamMap::A,
        bounds: Bounds::DEFAULT,
        update: Update::Filter { tau: 0.05 },
        selection: Selection {
            consecutive: 3,
            margin: 1.0,
            by_task: true,
            switch: Switch {
                margin: 1.0,
                consecutive: 3,
                restart: false,
                held_below: f64::INFINITY,
            },
        },
        prediction: Prediction::MostLikelyModel,
        static_offset: nalgebra::Vector3::zeros(),
    }
}
