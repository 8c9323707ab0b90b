//! Checking this crate's implementation against golden files (`goldens check`, and the
//! golden test of `cargo test`).

use std::path::{Path, PathBuf};

use burn::tensor::Device;

use super::compare::{CaseReport, compare_outputs};
use super::format::{Case, GoldenFile};
use super::registry::{self, FAMILIES};
use crate::error::{Error, Result};

/// The golden files of `families` in `dir`, as `(family, path)`, skipping families that have
/// no file yet. Errors if `dir` is missing or holds none of them.
pub fn family_files(dir: &Path, families: &[&str]) -> Result<Vec<(String, PathBuf)>> {
    if !dir.is_dir() {
        return Err(Error::invalid(
            dir.display().to_string(),
            "expected a directory of golden files (<family>.json), found none",
        ));
    }
    let mut files = Vec::new();
    for family in families {
        let path = dir.join(format!("{family}.json"));
        match std::fs::symlink_metadata(&path) {
            Err(e) if e.kind() == std::io::ErrorKind::NotFound => continue,
            Err(e) => return Err(Error::io(&path, "reading", e)),
            // Anything under the name that is not a readable regular file is an error, not a
            // missing family: a directory, a FIFO, a dangling link or a link loop.
            Ok(_) => crate::data::io::require_regular_file(&path)?,
        }
        files.push((family.to_string(), path));
    }
    if files.is_empty() {
        return Err(Error::invalid(
            dir.display().to_string(),
            format!("no golden file for {} in this directory", families.join(", ")),
        ));
    }
    Ok(files)
}

/// Runs every case of `file` (read from `path`) on `device` and compares with its outputs.
///
/// # Errors
/// A case naming an unknown function or one of another family, a case without tolerance,
/// or invalid inputs: the error names the file and case.
pub fn check_file(file: &GoldenFile, path: &Path, device: &Device) -> Result<Vec<CaseReport>> {
    registry::check_family(&file.family).map_err(|_| {
        Error::invalid(
            path.display().to_string(),
            format!("unknown family `{}`; expected one of {}", file.family, FAMILIES.join(", ")),
        )
    })?;
    file.cases.iter().map(|case| check_case(case, &file.family, path, device)).collect()
}

fn check_case(case: &Case, family: &str, path: &Path, device: &Device) -> Result<CaseReport> {
    let label = format!("{}: case {}", path.display(), case.id);
    let spec = registry::lookup(&case.function, &label)?;
    if spec.family != family {
        return Err(Error::invalid(
            &label,
            format!("function `{}` belongs to family `{}`, not `{family}`", spec.id, spec.family),
        ));
    }
    let tolerance =
        case.tolerance.ok_or_else(|| Error::invalid(&label, "missing field `tolerance`"))?;
    let actual = spec.evaluate(&label, &case.params, &case.inputs, device)?;
    Ok(compare_outputs(&case.id, &case.function, &case.outputs, &actual, tolerance))
}

/// Checks every golden file of `families` in `dir` on `device`.
pub fn check_dir(dir: &Path, families: &[&str], device: &Device) -> Result<Vec<CaseReport>> {
    let mut reports = Vec::new();
    for (_, path) in family_files(dir, families)? {
        let file = GoldenFile::read(&path)?;
        reports.extend(check_file(&file, &path, device)?);
    }
    Ok(reports)
}
