//! The experiments' results on disk: per-run CSV time series ([`series`]), PNG plots in the
//! manner of the paper's Fig. 3 and Fig. 4 ([`plot`]), a markdown RMSE table ([`table`]) and
//! `summary.json`, one object per run ([`summary`]); and the project's `docs/results.md` and
//! README table rendered from that summary ([`results_doc`]).

mod error;
pub mod plot;
pub mod results_doc;
pub mod series;
pub mod summary;
pub mod table;

pub use error::ReportError;

use crate::closed_loop::ControllerKind;

/// The paper's name of a controller (`standardMPC`, `acMPC`, `lgmmMPC`, `gmL-MPC`; `oracle`
/// for the oracle), for legends and tables.
pub fn paper_name(kind: ControllerKind) -> &'static str {
    match kind {
        ControllerKind::Standard => "standardMPC",
        ControllerKind::Acmpc => "acMPC",
        ControllerKind::Lgmm => "lgmmMPC",
        ControllerKind::Gml => "gmL-MPC",
        ControllerKind::Oracle => "oracle",
    }
}
