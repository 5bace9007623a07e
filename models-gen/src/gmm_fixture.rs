//! Checking the mixture evaluator against reference fixtures (format `gmm-eval-fixture/1`, see
//! `tests/fixtures/gmm/README.md`): log-likelihoods, responsibilities, input marginals, GMR
//! weights, means and covariances, and the windowed mean of eq. (6).
//!
//! A fixture's size is known only at run time, so [`RuntimeEvaluator`] factorises it with
//! `gmlmpc-codegen` (as the build does) and evaluates with `gmlmpc_core::gmm::kernel`, the
//! same code the baked const-generic mixtures run on. Other evaluators (the const-generic types
//! themselves) plug in through [`Evaluator`].

use gmlmpc_codegen::gmm_factor::{FactorisedGmm, FactorisedGmr, FieldError, MixtureSpec};
use gmlmpc_core::gmm::kernel::{
    ComponentsRef, ConditionTerms, MixtureRef, RegressionRef, inverse_form,
};
use gmlmpc_core::gmm::{GmmError, LoglikWindow};
use serde::Deserialize;
use std::fmt;
use std::path::Path;

/// The fixture format tag.
pub const FORMAT: &str = "gmm-eval-fixture/1";

/// The window length N that fixtures use (eq. 6).
pub const WINDOW: usize = 50;

/// The GMR split of a fixture.
#[derive(Clone, Debug, Deserialize)]
pub struct GmrSplit {
    /// Conditioning dimensions.
    pub input_dims: Vec<usize>,
    /// Predicted dimensions.
    pub output_dims: Vec<usize>,
}

/// The windowed mean reference.
#[derive(Clone, Debug, Deserialize)]
pub struct WindowReference {
    /// Window length.
    #[serde(rename = "N")]
    pub n: usize,
    /// `mean_loglik[j]` = mean of `loglik[j..j+N]`.
    pub mean_loglik: Vec<f64>,
}

/// An evaluator fixture (the fields this check uses).
#[derive(Clone, Debug, Deserialize)]
pub struct EvalFixture {
    /// Always [`FORMAT`].
    pub format: String,
    /// Dimension.
    pub d: usize,
    /// Number of components.
    #[serde(rename = "K")]
    pub k: usize,
    /// π_k.
    pub weights: Vec<f64>,
    /// μ_k.
    pub means: Vec<Vec<f64>>,
    /// Σ_k, row-major flattened.
    pub covariances: Vec<Vec<f64>>,
    /// The GMR split.
    pub gmr: GmrSplit,
    /// Query points.
    pub queries: Vec<Vec<f64>>,
    /// Kind of every query.
    pub query_kind: Vec<String>,
    /// Reference ln p(x).
    pub loglik: Vec<f64>,
    /// Reference ln N(x; μ_k, Σ_k).
    pub component_loglik: Vec<Vec<f64>>,
    /// Reference squared Mahalanobis distances.
    pub mahalanobis_sq: Vec<Vec<f64>>,
    /// Reference responsibilities.
    pub resp: Vec<Vec<f64>>,
    /// Reference log-responsibilities.
    pub log_resp: Vec<Vec<f64>>,
    /// Reference ln p(x_in).
    pub marginal_loglik: Vec<f64>,
    /// Reference GMR weights.
    pub gmr_weights: Vec<Vec<f64>>,
    /// Reference GMR log-weights.
    pub gmr_log_weights: Vec<Vec<f64>>,
    /// Reference E[y | x_in].
    pub gmr_mean: Vec<Vec<f64>>,
    /// Reference Cov[y | x_in], row-major.
    pub gmr_cov: Vec<Vec<f64>>,
    /// Reference C_k, row-major.
    pub component_cond_cov: Vec<Vec<f64>>,
    /// Reference windowed means.
    pub window: WindowReference,
}

impl EvalFixture {
    /// Reads a fixture (floats parsed exactly).
    pub fn load(path: &Path) -> Result<Self, String> {
        let text = std::fs::read_to_string(path).map_err(|e| format!("{}: {e}", path.display()))?;
        let f: Self =
            serde_json::from_str(&text).map_err(|e| format!("{}: {e}", path.display()))?;
        if f.format != FORMAT {
            return Err(format!(
                "{}: field `format`: {:?} is not {FORMAT:?}",
                path.display(),
                f.format
            ));
        }
        Ok(f)
    }

    /// The mixture, unscaled.
    pub fn spec(&self) -> MixtureSpec {
        MixtureSpec {
            weights: self.weights.clone(),
            means: self.means.clone(),
            covariances: self.covariances.clone(),
            offset: vec![0.0; self.d],
            scale: vec![1.0; self.d],
        }
    }
}

/// Everything an evaluator computes at one query point.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct PointEval {
    /// ln p(x).
    pub loglik: f64,
    /// ln N(x; μ_k, Σ_k).
    pub component_loglik: Vec<f64>,
    /// Squared Mahalanobis distances.
    pub mahalanobis_sq: Vec<f64>,
    /// ln γ_k(x).
    pub log_resp: Vec<f64>,
    /// ln p(x_in).
    pub marginal_loglik: f64,
    /// ln h_k(x_in).
    pub gmr_log_weights: Vec<f64>,
    /// E[y | x_in].
    pub gmr_mean: Vec<f64>,
    /// Cov[y | x_in], row-major.
    pub gmr_cov: Vec<f64>,
}

/// A mixture evaluator under test.
pub trait Evaluator {
    /// Evaluates the full point `x` (the GMR input is `x`'s input block).
    fn point(&self, x: &[f64]) -> Result<PointEval, GmmError>;
    /// C_k of every component, row-major, raw units.
    fn component_cond_cov(&self) -> Vec<Vec<f64>>;
}

/// The run-time sized evaluator: codegen's factorisation, core's kernels.
#[derive(Clone, Debug)]
pub struct RuntimeEvaluator {
    /// The whole mixture.
    pub mixture: FactorisedGmm,
    /// The regression of the fixture's outputs on its inputs.
    pub regression: FactorisedGmr,
    /// Its inverse form.
    pub inverse: InverseForm,
    inputs: Vec<usize>,
}

impl RuntimeEvaluator {
    /// Factorises a fixture's mixture and its regression.
    pub fn new(f: &EvalFixture) -> Result<Self, FieldError> {
        let spec = f.spec();
        let inputs = f.gmr.input_dims.clone();
        let regression = spec.regression(&inputs, &f.gmr.output_dims)?;
        let inverse = InverseForm::new(&regression).map_err(|e| {
            FieldError::new(
                "covariances",
                format!("no inverse form of the regression: {e}"),
            )
        })?;
        Ok(Self {
            mixture: spec.factorise()?,
            regression,
            inverse,
            inputs,
        })
    }
}

/// Borrows a factorised mixture as core's slice view.
pub fn mixture_ref(g: &FactorisedGmm) -> Result<MixtureRef<'_>, GmmError> {
    MixtureRef::new(components_ref(g), &g.chol_columns, &g.inv_diag)
}

/// Borrows a factorised mixture's components as core's slice view.
fn components_ref(g: &FactorisedGmm) -> ComponentsRef<'_> {
    ComponentsRef {
        dim: g.dim,
        log_weights: &g.log_weights,
        log_norms: &g.log_norms,
        means: &g.means,
        offset: &g.offset,
        inv_scale: &g.inv_scale,
    }
}

/// The inverse form of a factorised regression (core's [`inverse_form`] of every component):
/// the columns of L_k,in⁻¹ and of the regression matrices A_k, which core's [`RegressionRef`]
/// evaluates with.
#[derive(Clone, Debug, PartialEq)]
pub struct InverseForm {
    /// L_k,in⁻¹ by columns, `[K·q·q]`.
    pub inv_factor: Vec<f64>,
    /// A_k = Σ_out,in Σ_in,in⁻¹ by columns, `[K·q·p]`.
    pub regression: Vec<f64>,
}

impl InverseForm {
    /// Computes it from the Cholesky form; `Err(Shape)` when the lengths do not fit.
    pub fn new(r: &FactorisedGmr) -> Result<Self, GmmError> {
        let (k, q, p) = (r.input.components(), r.input.dim, r.out_dim);
        let mut out = Self {
            inv_factor: vec![0.0; k * q * q],
            regression: vec![0.0; k * q * p],
        };
        if r.input.chol_columns.len() != k * q * q || r.cross.len() != k * q * p {
            return Err(GmmError::Shape);
        }
        let components = r
            .input
            .chol_columns
            .chunks_exact(q * q)
            .zip(r.cross.chunks_exact(q * p))
            .zip(out.inv_factor.chunks_exact_mut(q * q))
            .zip(out.regression.chunks_exact_mut(q * p));
        for (((chol, cross), inv), a) in components {
            inverse_form(q, p, chol, cross, inv, a)?;
        }
        Ok(out)
    }
}

/// Borrows a factorised regression and its inverse form as core's slice view.
pub fn regression_ref<'a>(
    r: &'a FactorisedGmr,
    inverse: &'a InverseForm,
) -> Result<RegressionRef<'a>, GmmError> {
    RegressionRef::new(
        components_ref(&r.input),
        r.out_dim,
        &inverse.inv_factor,
        &inverse.regression,
        &r.out_means,
        &r.cond_cov,
        &r.out_offset,
        &r.out_scale,
    )
}

impl Evaluator for RuntimeEvaluator {
    fn point(&self, x: &[f64]) -> Result<PointEval, GmmError> {
        let m = mixture_ref(&self.mixture)?;
        let (d, k) = (m.dim(), m.components());
        let (mut point, mut whitened) = (vec![0.0; d], vec![0.0; k * d]);
        let mut out = PointEval {
            component_loglik: vec![0.0; k],
            mahalanobis_sq: vec![0.0; k],
            log_resp: vec![0.0; k],
            ..PointEval::default()
        };
        m.for_each_component(x, &mut point, &mut whitened, |c| {
            out.component_loglik[c.index] = c.log_density;
            out.mahalanobis_sq[c.index] = c.mahalanobis_sq;
        })?;
        out.loglik = m.log_responsibilities(x, &mut point, &mut whitened, &mut out.log_resp)?;

        let r = regression_ref(&self.regression, &self.inverse)?;
        let (q, p) = (r.in_dim(), r.out_dim());
        let x_in: Vec<f64> = self
            .inputs
            .iter()
            .map(|&i| x.get(i).copied().unwrap_or(f64::NAN))
            .collect();
        let (mut point, mut whitened) = (vec![0.0; q], vec![0.0; k * q]);
        let mut comp_means = vec![0.0; k * p];
        out.gmr_log_weights = vec![0.0; k];
        out.gmr_mean = vec![0.0; p];
        out.gmr_cov = vec![0.0; p * p];
        let terms = ConditionTerms {
            point: &mut point,
            whitened: &mut whitened,
            log_weights: &mut out.gmr_log_weights,
            weights: &mut vec![0.0; k],
            comp_means: &mut comp_means,
        };
        out.marginal_loglik =
            r.condition(&x_in, terms, &mut out.gmr_mean, Some(&mut out.gmr_cov))?;
        Ok(out)
    }

    fn component_cond_cov(&self) -> Vec<Vec<f64>> {
        let p = self.regression.out_dim;
        self.regression
            .cond_cov
            .chunks(p * p)
            .map(<[f64]>::to_vec)
            .collect()
    }
}

/// The worst error of one quantity over a fixture.
#[derive(Clone, Debug, PartialEq)]
pub struct QuantityError {
    /// Quantity name (the fixture's field).
    pub name: &'static str,
    /// Largest |Δ|.
    pub max_abs: f64,
    /// Largest |Δ| / tolerance (≤ 1 passes).
    pub max_ratio: f64,
    /// Query kind where the ratio is largest (`-` when not per query).
    pub worst_kind: String,
    /// Number of values compared.
    pub compared: usize,
}

/// The errors of every quantity over one fixture.
#[derive(Clone, Debug, PartialEq)]
pub struct Report {
    /// One entry per quantity.
    pub quantities: Vec<QuantityError>,
}

impl Report {
    /// Whether every quantity is within its tolerance.
    pub fn passes(&self) -> bool {
        self.quantities
            .iter()
            .all(|q| q.max_ratio <= 1.0 && q.compared > 0)
    }
}

impl fmt::Display for Report {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        writeln!(
            f,
            "{:<20} {:>8} {:>12} {:>12}  {:<20} ok",
            "quantity", "values", "max |err|", "err / tol", "worst kind"
        )?;
        for q in &self.quantities {
            let ok = if q.max_ratio <= 1.0 && q.compared > 0 {
                "yes"
            } else {
                "NO"
            };
            writeln!(
                f,
                "{:<20} {:>8} {:>12.3e} {:>12.3e}  {:<20} {ok}",
                q.name, q.compared, q.max_abs, q.max_ratio, q.worst_kind
            )?;
        }
        Ok(())
    }
}

/// Accumulates one quantity.
struct Tally(QuantityError);

impl Tally {
    fn new(name: &'static str) -> Self {
        Self(QuantityError {
            name,
            max_abs: 0.0,
            max_ratio: 0.0,
            worst_kind: "-".into(),
            compared: 0,
        })
    }

    /// Compares `got` with `reference` under tolerance `tol` (NaN compares as failing).
    fn add(&mut self, got: f64, reference: f64, tol: f64, kind: &str) {
        let err = (got - reference).abs();
        let ratio = if err.is_nan() {
            f64::INFINITY
        } else {
            err / tol
        };
        self.0.compared += 1;
        self.0.max_abs = self
            .0
            .max_abs
            .max(if err.is_nan() { f64::INFINITY } else { err });
        if ratio > self.0.max_ratio {
            self.0.max_ratio = ratio;
            self.0.worst_kind = kind.to_string();
        }
    }

    fn add_all(
        &mut self,
        got: &[f64],
        reference: &[f64],
        tol: impl Fn(usize, f64) -> Option<f64>,
        kind: &str,
    ) {
        if got.len() != reference.len() {
            self.add(f64::NAN, 0.0, 1.0, kind);
        }
        for (i, (&g, &r)) in got.iter().zip(reference).enumerate() {
            if let Some(t) = tol(i, r) {
                self.add(g, r, t, kind);
            }
        }
    }
}

/// Relative tolerance with a floor of 1: `rel · max(1, |ref|)`.
fn rel1(rel: f64) -> impl Fn(usize, f64) -> Option<f64> {
    move |_, r| Some(rel * r.abs().max(1.0))
}

/// Covariance tolerance: `1e-8 · sqrt(C_aa C_bb)` of the reference p×p matrix.
fn cov_tol(reference: &[f64], p: usize) -> impl Fn(usize, f64) -> Option<f64> + '_ {
    move |i, _| {
        let (a, b) = (i / p, i % p);
        Some(
            1e-8 * (reference.get(a * p + a)? * reference.get(b * p + b)?)
                .abs()
                .sqrt(),
        )
    }
}

/// Evaluates every query of `f` with `e` and compares with the references at the README's
/// tolerances. `Err` when the evaluator rejects a query.
pub fn check(f: &EvalFixture, e: &dyn Evaluator) -> Result<Report, GmmError> {
    let mut loglik = Tally::new("loglik");
    let mut component = Tally::new("component_loglik");
    let mut maha = Tally::new("mahalanobis_sq");
    let mut resp = Tally::new("resp");
    let mut log_resp = Tally::new("log_resp");
    let mut marginal = Tally::new("marginal_loglik");
    let mut weights = Tally::new("gmr_weights");
    let mut log_weights = Tally::new("gmr_log_weights");
    let mut mean = Tally::new("gmr_mean");
    let mut cov = Tally::new("gmr_cov");
    let mut cond_cov = Tally::new("component_cond_cov");
    let mut window = Tally::new("window.mean_loglik");
    let p = f.gmr.output_dims.len();
    let mut logliks = Vec::with_capacity(f.queries.len());

    for (n, x) in f.queries.iter().enumerate() {
        let kind = f.query_kind.get(n).map_or("?", String::as_str);
        let got = e.point(x)?;
        logliks.push(got.loglik);
        let row = |v: &[Vec<f64>]| v.get(n).cloned().unwrap_or_default();
        loglik.add_all(
            &[got.loglik],
            &[f.loglik.get(n).copied().unwrap_or(f64::NAN)],
            rel1(1e-9),
            kind,
        );
        component.add_all(
            &got.component_loglik,
            &row(&f.component_loglik),
            rel1(1e-9),
            kind,
        );
        maha.add_all(
            &got.mahalanobis_sq,
            &row(&f.mahalanobis_sq),
            rel1(1e-9),
            kind,
        );
        let resp_ref = row(&f.resp);
        let got_resp: Vec<f64> = got.log_resp.iter().map(|l| l.exp()).collect();
        resp.add_all(&got_resp, &resp_ref, |_, _| Some(1e-9), kind);
        log_resp.add_all(
            &got.log_resp,
            &row(&f.log_resp),
            |i, r| (resp_ref.get(i)? > &1e-300).then(|| 1e-9 * r.abs().max(1.0)),
            kind,
        );
        marginal.add_all(
            &[got.marginal_loglik],
            &[f.marginal_loglik.get(n).copied().unwrap_or(f64::NAN)],
            rel1(1e-9),
            kind,
        );
        let w_ref = row(&f.gmr_weights);
        let got_w: Vec<f64> = got.gmr_log_weights.iter().map(|l| l.exp()).collect();
        weights.add_all(&got_w, &w_ref, |_, _| Some(1e-9), kind);
        log_weights.add_all(
            &got.gmr_log_weights,
            &row(&f.gmr_log_weights),
            |i, r| (w_ref.get(i)? > &1e-300).then(|| 1e-9 * r.abs().max(1.0)),
            kind,
        );
        mean.add_all(
            &got.gmr_mean,
            &row(&f.gmr_mean),
            |_, r| Some(1e-8 * r.abs().max(1e-3)),
            kind,
        );
        let cov_ref = row(&f.gmr_cov);
        cov.add_all(&got.gmr_cov, &cov_ref, cov_tol(&cov_ref, p), kind);
    }
    let got_cc = e.component_cond_cov();
    if got_cc.len() != f.component_cond_cov.len() {
        cond_cov.add(f64::NAN, 0.0, 1.0, "-");
    }
    for (g, r) in got_cc.iter().zip(&f.component_cond_cov) {
        cond_cov.add_all(g, r, cov_tol(r, p), "-");
    }
    if f.window.n != WINDOW {
        window.add(f64::NAN, 0.0, 1.0, "window length");
    }
    let mut w = LoglikWindow::<WINDOW>::new();
    let mut means = Vec::new();
    for &l in &logliks {
        w.push(l)?;
        if w.is_full() {
            means.extend(w.mean());
        }
    }
    window.add_all(&means, &f.window.mean_loglik, rel1(1e-9), "-");

    let quantities = [
        loglik,
        component,
        maha,
        resp,
        log_resp,
        marginal,
        weights,
        log_weights,
        mean,
        cov,
        cond_cov,
        window,
    ];
    Ok(Report {
        quantities: quantities.into_iter().map(|t| t.0).collect(),
    })
}
