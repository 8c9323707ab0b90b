//! Exit codes as documented (docs/training.md): 2 for every kind of bad input, paths of the
//! wrong kind and link loops included, 3 for failures while working, permission denied
//! included. On ac17b3b a path of the wrong kind exited 3 ("a run failed"), so a script
//! that retries on 3 retried forever.

use std::io::{Error as OsError, ErrorKind};

use monodepth_repro::error::{EXIT_BAD_INPUT, EXIT_RUN_FAILED, Error};

use crate::hostile::{assert_exit, run_in, text};

#[test]
fn each_kind_of_os_error_has_its_documented_exit_code() {
    let table = [
        (OsError::from(ErrorKind::NotFound), EXIT_BAD_INPUT),
        (OsError::from(ErrorKind::NotADirectory), EXIT_BAD_INPUT),
        (OsError::from(ErrorKind::IsADirectory), EXIT_BAD_INPUT),
        (OsError::from(ErrorKind::AlreadyExists), EXIT_BAD_INPUT),
        (OsError::from(ErrorKind::InvalidFilename), EXIT_BAD_INPUT),
        (OsError::from_raw_os_error(libc::ELOOP), EXIT_BAD_INPUT),
        (OsError::from_raw_os_error(libc::ENAMETOOLONG), EXIT_BAD_INPUT),
        (OsError::from(ErrorKind::PermissionDenied), EXIT_RUN_FAILED),
        (OsError::from(ErrorKind::StorageFull), EXIT_RUN_FAILED),
        (OsError::from(ErrorKind::ReadOnlyFilesystem), EXIT_RUN_FAILED),
        (OsError::from(ErrorKind::Interrupted), EXIT_RUN_FAILED),
    ];
    for (cause, code) in table {
        let kind = format!("{cause:?}");
        let error = Error::io("some/path", "reading", cause);
        assert_eq!(error.exit_code(), code, "{kind}");
    }
    assert_eq!(Error::invalid("x", "y").exit_code(), EXIT_BAD_INPUT);
    assert_eq!(Error::parse("x", "y").exit_code(), EXIT_BAD_INPUT);
    assert_eq!(Error::RunsFailed { message: String::new() }.exit_code(), EXIT_RUN_FAILED);
}

#[test]
fn paths_of_the_wrong_kind_are_bad_input() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join("a-file"), "x").unwrap();
    std::os::unix::fs::symlink("loop", dir.path().join("loop")).unwrap();
    std::fs::create_dir(dir.path().join("a-folder")).unwrap();
    let cases: [&[&str]; 4] = [
        // A file where the runs folder is expected.
        &["reproduce", "R0", "--profile", "smoke", "--runs", "a-file"],
        // The parent of --out a file.
        &["report", "--profile", "smoke", "--results", "a-folder", "--out", "a-file/R.md"],
        // A link loop as the data root.
        &["reproduce", "R0", "--profile", "smoke", "--data", "loop", "--runs", "runs"],
        // A weights path that is a directory.
        &["reproduce", "M3", "--profile", "smoke", "--encoder-weights", "a-folder"],
    ];
    for args in cases {
        let output = run_in(dir.path(), args);
        assert_exit(&output, 2);
        assert!(!text(&output).contains("panicked"), "{args:?}: {}", text(&output));
    }
}

#[test]
fn a_plan_of_absurdly_many_seeds_is_refused_at_once() {
    let dir = tempfile::tempdir().unwrap();
    let args = ["reproduce", "--plan", "--table", "2", "--seeds", "1000000000"];
    let output = run_in(dir.path(), &args);
    assert_exit(&output, 2);
    assert!(text(&output).contains("at most 100000 seeds"), "{}", text(&output));
}

#[test]
fn a_long_plan_streams_and_a_reader_that_stops_early_is_no_error() {
    use std::io::BufRead;
    let mut child = std::process::Command::new(env!("CARGO_BIN_EXE_monodepth-repro"))
        .args(["reproduce", "--plan", "--table", "2", "--seeds", "100000"])
        .stdout(std::process::Stdio::piped())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    let mut lines = std::io::BufReader::new(child.stdout.take().unwrap()).lines();
    let first = lines.next().unwrap().unwrap();
    assert!(first.starts_with("monodepth-repro reproduce "), "{first}");
    drop(lines);
    let output = child.wait_with_output().unwrap();
    assert_eq!(output.status.code(), Some(0), "{}", String::from_utf8_lossy(&output.stderr));
}
