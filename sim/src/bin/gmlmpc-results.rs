//! `gmlmpc-results [--check] [--root REPO] DIR...`: renders `docs/results.md` and the results
//! table of `README.md` from the runs of every `DIR/summary.json` (written by `gmlmpc-sim
//! experiment`, e.g. one folder per plant profile: the runs' `plant` and `seed` become columns
//! where they differ), and copies those runs, as one `summary.json`, and the plots the page
//! shows of the first folder into `docs/experiments/` ([`gmlmpc_sim::report::results_doc`]).
//! With `--check` it writes nothing and exits 1 when a committed file differs from what it
//! would write (or a stale plot remains). `--committed ENGINE` takes the runs of an engine this
//! machine cannot run (MuJoCo without its library) from the committed
//! `docs/experiments/summary.json` instead of a folder, after the folders' runs, so that the
//! rest is still checked. Exit code 2 on bad input, 1 on any other failure (one
//! line on stderr).

use std::path::{Path, PathBuf};
use std::process::ExitCode;

use clap::Parser;
use gmlmpc_sim::report::results_doc::{readme_table, replace_region, results_page, shown_plots};

/// Render the experiments' page and the README's results table from summary.json.
#[derive(Parser, Debug)]
#[command(version, about)]
struct Cli {
    /// The folders `gmlmpc-sim experiment --out` wrote (summary.json and the plots); the
    /// plots shown are the first's.
    #[arg(required = true)]
    dirs: Vec<PathBuf>,
    /// The repository whose README.md and docs/ to write.
    #[arg(long, default_value = ".")]
    root: PathBuf,
    /// Write nothing; exit 1 if the committed files are not what would be written.
    #[arg(long)]
    check: bool,
    /// Take the runs of this engine (`mujoco`) from the committed docs/experiments/summary.json
    /// (after the folders' runs, which must have none of them).
    #[arg(long)]
    committed: Option<String>,
}

/// A failure: its exit code and its one line.
type Failure = (u8, String);

fn read(path: &Path) -> Result<Vec<u8>, Failure> {
    std::fs::read(path).map_err(|e| (2, format!("{}: {e}", path.display())))
}

fn text(path: &Path) -> Result<String, Failure> {
    String::from_utf8(read(path)?).map_err(|e| (2, format!("{}: {e}", path.display())))
}

/// Every file to write, with its content, and the plots in `docs/experiments/` to remove.
struct Plan {
    files: Vec<(PathBuf, Vec<u8>)>,
    stale: Vec<PathBuf>,
}

/// The runs of a summary file.
fn runs(path: &Path) -> Result<Vec<serde_json::Value>, Failure> {
    let value: serde_json::Value =
        serde_json::from_str(&text(path)?).map_err(|e| (2, format!("{}: {e}", path.display())))?;
    match value {
        serde_json::Value::Array(a) => Ok(a),
        _ => Err((2, format!("{}: not an array of runs", path.display()))),
    }
}

/// Whether a run is on `engine`.
fn on(run: &serde_json::Value, engine: &str) -> bool {
    run.get("engine").and_then(serde_json::Value::as_str) == Some(engine)
}

/// The runs of every folder's `summary.json`, in the folders' order, then those of the engine
/// `cli.committed` from the committed summary, as one JSON array.
fn merged_summary(cli: &Cli) -> Result<String, Failure> {
    if let ([dir], None) = (&cli.dirs[..], &cli.committed) {
        return text(&dir.join("summary.json"));
    }
    let mut merged = Vec::new();
    for dir in &cli.dirs {
        let path = dir.join("summary.json");
        let runs = runs(&path)?;
        if let Some(engine) = &cli.committed
            && runs.iter().any(|r| on(r, engine))
        {
            let m = format!(
                "{}: has {engine} runs, and --committed {engine}",
                path.display()
            );
            return Err((2, m));
        }
        merged.extend(runs);
    }
    if let Some(engine) = &cli.committed {
        let path = cli.root.join("docs/experiments/summary.json");
        let committed: Vec<_> = runs(&path)?.into_iter().filter(|r| on(r, engine)).collect();
        if committed.is_empty() {
            return Err((2, format!("{}: no {engine} runs", path.display())));
        }
        merged.extend(committed);
    }
    serde_json::to_string_pretty(&merged).map_err(|e| (1, e.to_string()))
}

fn plan(cli: &Cli) -> Result<Plan, Failure> {
    let shape = |e: gmlmpc_sim::report::ReportError| (2, e.to_string());
    let json = merged_summary(cli)?;
    let first = &cli.dirs[0];
    let names = std::fs::read_dir(first)
        .map_err(|e| (2, format!("{}: {e}", first.display())))?
        .filter_map(|e| e.ok()?.file_name().into_string().ok());
    let plots = shown_plots(names);
    let docs = cli.root.join("docs");
    let experiments = docs.join("experiments");
    let readme_path = cli.root.join("README.md");
    let readme = replace_region(&text(&readme_path)?, &readme_table(&json).map_err(shape)?)
        .map_err(shape)?;
    let mut files = vec![
        (
            docs.join("results.md"),
            results_page(&json, &plots).map_err(shape)?.into_bytes(),
        ),
        (readme_path, readme.into_bytes()),
        (experiments.join("summary.json"), json.into_bytes()),
    ];
    for p in &plots {
        files.push((experiments.join(p), read(&first.join(p))?));
    }
    let stale = match std::fs::read_dir(&experiments) {
        Ok(entries) => entries
            .filter_map(|e| e.ok()?.file_name().into_string().ok())
            .filter(|n| n.ends_with(".png") && !plots.contains(n))
            .map(|n| experiments.join(n))
            .collect(),
        Err(_) => Vec::new(),
    };
    Ok(Plan { files, stale })
}

fn execute(cli: &Cli) -> Result<u8, Failure> {
    let Plan { files, stale } = plan(cli)?;
    if cli.check {
        let mut differ: Vec<String> = files
            .iter()
            .filter(|(path, content)| std::fs::read(path).ok().as_ref() != Some(content))
            .map(|(path, _)| path.display().to_string())
            .collect();
        differ.extend(stale.iter().map(|p| format!("{} (stale)", p.display())));
        if !differ.is_empty() {
            println!("not what gmlmpc-results writes: {}", differ.join(", "));
            return Ok(1);
        }
        println!("up to date: {} files", files.len());
        return Ok(0);
    }
    let io = |p: &Path, e: std::io::Error| (1, format!("{}: {e}", p.display()));
    for (path, content) in &files {
        if let Some(parent) = path.parent() {
            std::fs::create_dir_all(parent).map_err(|e| io(parent, e))?;
        }
        std::fs::write(path, content).map_err(|e| io(path, e))?;
    }
    for path in &stale {
        std::fs::remove_file(path).map_err(|e| io(path, e))?;
    }
    println!("wrote {} files, removed {}", files.len(), stale.len());
    Ok(0)
}

fn main() -> ExitCode {
    match execute(&Cli::parse()) {
        Ok(code) => ExitCode::from(code),
        Err((code, message)) => {
            eprintln!("error: {message}");
            ExitCode::from(code)
        }
    }
}
