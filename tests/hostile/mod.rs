//! A hostile user's inputs: concurrent writers, refused runs, filters that select nothing,
//! outputs that are not ours, panics on parseable input, exit codes; inputs checked before a
//! run writes anything, `--force` as a transaction, records that report will not take
//! corrupt; and fuzz-style property tests of every parser.

mod cli;
mod concurrency;
mod exit_codes;
mod force;
mod parsers;
mod records;
mod refusals;
mod validation;

use std::path::Path;
use std::process::{Command, Output};

/// Runs the binary with `args` in `dir`.
pub fn run_in(dir: &Path, args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_monodepth-repro"))
        .args(args)
        .current_dir(dir)
        .output()
        .expect("the binary runs")
}

/// Its stdout and stderr.
pub fn text(output: &Output) -> String {
    format!(
        "{}{}",
        String::from_utf8_lossy(&output.stdout),
        String::from_utf8_lossy(&output.stderr)
    )
}

/// Asserts the exit code, printing the output when it differs.
#[track_caller]
pub fn assert_exit(output: &Output, code: i32) {
    assert_eq!(output.status.code(), Some(code), "{}", text(output));
}

/// Every file under `dir` (recursively) with its bytes, sorted by path: a folder's contents
/// compared before and after a refusal.
pub fn files_with_bytes(dir: &Path) -> Vec<(std::path::PathBuf, Vec<u8>)> {
    let mut files = Vec::new();
    let mut stack = vec![dir.to_path_buf()];
    while let Some(folder) = stack.pop() {
        for entry in std::fs::read_dir(&folder).unwrap() {
            let path = entry.unwrap().path();
            if path.is_dir() {
                stack.push(path);
            } else {
                files.push((path.clone(), std::fs::read(&path).unwrap()));
            }
        }
    }
    files.sort();
    files
}
