//! The progress bar the long subcommands draw on standard error.

use indicatif::{ProgressBar, ProgressStyle};

/// A bar of runs with elapsed time and an estimate of what is left; hidden when standard error
/// is not a terminal (indicatif's own rule).
pub fn runs_bar(what: &str) -> ProgressBar {
    let bar = ProgressBar::new(0);
    if let Ok(style) = ProgressStyle::with_template(
        "{msg} [{elapsed_precise}] {wide_bar} {pos}/{len} runs (eta {eta})",
    ) {
        bar.set_style(style);
    }
    bar.set_message(what.to_string());
    bar
}
