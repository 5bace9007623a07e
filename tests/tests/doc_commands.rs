//! Every command of `README.md` and `docs/*.md` is run: each line of a ```` ```sh ```` block
//! (continuation lines joined, comments dropped) must be a command of `.ci/run` or appear, as
//! a string literal, in an integration test (a `.rs` file under a crate's `tests/` folder),
//! which runs it. Synopses with placeholders belong in ```` ```text ```` blocks. The pages of
//! [`RECORDS`] are exempt, each with its reason.

use std::path::{Path, PathBuf};

use gmlmpc_tests::doc_command::root;

/// The commands of the ```` ```sh ```` blocks of one markdown text.
fn commands(markdown: &str) -> Vec<String> {
    let mut out = Vec::new();
    let mut in_sh = false;
    let mut pending = String::new();
    for line in markdown.lines() {
        let trimmed = line.trim();
        if trimmed.starts_with("```") {
            in_sh = !in_sh && trimmed == "```sh";
            continue;
        }
        if !in_sh {
            continue;
        }
        let code = trimmed.split(" #").next().unwrap_or("").trim();
        if code.is_empty() || code.starts_with('#') {
            continue;
        }
        match code.strip_suffix('\\') {
            Some(head) => pending += &format!("{} ", head.trim()),
            None => out.push(format!("{pending}{code}")),
        }
        if !code.ends_with('\\') {
            pending.clear();
        }
    }
    out
}

/// Where the commands are run: the commands of `.ci/run` and the sources of the integration
/// tests.
struct Runners {
    ci: Vec<String>,
    tests: Vec<String>,
}

impl Runners {
    fn load(root: &Path) -> Runners {
        let ci = std::fs::read_to_string(root.join(".ci/run")).expect(".ci/run");
        let ci = ci
            .lines()
            .map(|l| l.trim().trim_start_matches("run ").to_owned())
            .collect();
        let mut tests = Vec::new();
        for dir in test_dirs(root) {
            for entry in std::fs::read_dir(&dir).unwrap().flatten() {
                let path = entry.path();
                if path.extension().is_some_and(|e| e == "rs") {
                    tests.push(std::fs::read_to_string(&path).unwrap());
                }
            }
        }
        Runners { ci, tests }
    }

    fn runs(&self, command: &str) -> bool {
        let literal = format!("\"{command}\"");
        self.ci.iter().any(|c| c == command) || self.tests.iter().any(|t| t.contains(&literal))
    }
}

/// The `tests/` folders of the workspace's crates.
fn test_dirs(root: &Path) -> Vec<PathBuf> {
    let members = [
        "core",
        "models-gen",
        "models-gen/codegen",
        "adapter-linux",
        "vdrives",
        "sim",
        "tests",
        "firmware",
    ];
    members
        .iter()
        .map(|m| root.join(m).join("tests"))
        .filter(|d| d.is_dir())
        .collect()
}

/// Pages whose commands record a study made by hand rather than instruct, and are not run.
const RECORDS: [(&str, &str); 1] = [(
    "docs/em-init.md",
    "a study of the EM initialisations: minutes of EM restarts, run by hand",
)];

/// The documented pages: `README.md` and every `docs/*.md` but the [`RECORDS`].
fn pages(root: &Path) -> Vec<PathBuf> {
    let mut pages = vec![root.join("README.md")];
    for entry in std::fs::read_dir(root.join("docs")).unwrap().flatten() {
        let path = entry.path();
        let record = RECORDS.iter().any(|(page, _)| path.ends_with(page));
        if path.extension().is_some_and(|e| e == "md") && !record {
            pages.push(path);
        }
    }
    pages.sort();
    pages
}

/// The commands of the pages that nothing runs, as `page: command`.
fn unrun(root: &Path, runners: &Runners) -> Vec<String> {
    let mut missing = Vec::new();
    for page in pages(root) {
        let text = std::fs::read_to_string(&page).unwrap();
        for command in commands(&text) {
            if !runners.runs(&command) {
                missing.push(format!("{}: {command}", page.display()));
            }
        }
    }
    missing
}

#[test]
fn every_documented_command_is_run_by_ci_or_a_test() {
    let root = root();
    for (page, why) in RECORDS {
        eprintln!("not checked: {page} ({why})");
    }
    let missing = unrun(&root, &Runners::load(&root));
    assert!(
        missing.is_empty(),
        "commands in the docs that neither .ci/run nor a test runs:\n{}",
        missing.join("\n")
    );
}

#[test]
fn the_readme_keeps_its_two_commands() {
    let readme = std::fs::read_to_string(root().join("README.md")).unwrap();
    let first = commands(&readme);
    assert_eq!(
        first[..2],
        [
            "cargo run --release -p gmlmpc-sim -- experiment exp1",
            "cargo test --workspace"
        ]
    );
    assert!(readme.lines().count() <= 120, "README.md is over 120 lines");
}

#[test]
fn sh_blocks_are_split_into_commands_and_an_unrun_one_is_reported() {
    let page =
        "text\n```sh\ncargo a \\\n    --b   # note\n# comment\ncargo c\n```\n```text\nnot x\n```\n";
    assert_eq!(commands(page), ["cargo a --b", "cargo c"]);
    let runners = Runners {
        ci: vec!["cargo a --b".into()],
        tests: vec!["const C: &str = \"cargo c\";".into()],
    };
    assert!(runners.runs("cargo a --b") && runners.runs("cargo c"));
    assert!(!runners.runs("cargo d"));
    assert!(
        !runners.runs("cargo"),
        "a prefix of a command is not the command"
    );
}
