//! `verify`: checks another implementation's output files against the reference goldens.
//!
//! The candidate directory holds files in the golden format, `<family>.json`, with the same
//! case ids; only their `outputs` are compared (their `inputs` and `tolerance` may be left
//! out and are ignored: the reference's tolerance applies). A reference case with no
//! candidate is *missing*; a candidate case the reference does not have is *unknown*. Both
//! make the verification fail, as does any case outside tolerance.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use super::check::family_files;
use super::compare::{CaseReport, compare_outputs};
use super::format::{Case, GoldenFile};
use super::registry::{self, FAMILIES};
use crate::error::{Error, Result};

/// Which part of the suite to verify.
#[derive(Debug, Clone, Default)]
pub struct Filter {
    /// Only this family.
    pub family: Option<String>,
    /// Only this function id.
    pub function: Option<String>,
}

impl Filter {
    fn families(&self) -> Result<Vec<&'static str>> {
        match &self.family {
            None => Ok(FAMILIES.to_vec()),
            Some(family) => {
                registry::check_family(family)?;
                Ok(FAMILIES.iter().copied().filter(|f| f == family).collect())
            }
        }
    }

    /// Checks that `--function` names a known id and, with `--family`, one of that family.
    fn check_function(&self) -> Result<()> {
        let Some(function) = &self.function else { return Ok(()) };
        let spec = registry::lookup(function, "--function")?;
        match &self.family {
            Some(family) if *family != spec.family => {
                let ids: Vec<&str> = registry::all_functions()
                    .iter()
                    .filter(|f| f.family == family.as_str())
                    .map(|f| f.id)
                    .collect();
                Err(Error::invalid(
                    "--function",
                    format!(
                        "`{function}` belongs to family `{}`, so `--family {family}` selects nothing; the ids of `{family}` are: {}",
                        spec.family,
                        ids.join(", ")
                    ),
                ))
            }
            _ => Ok(()),
        }
    }

    fn keeps(&self, case: &Case) -> bool {
        self.function.as_ref().is_none_or(|f| *f == case.function)
    }
}

/// A missing or unknown case.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct CaseRef {
    /// Function id.
    pub function: String,
    /// Case id.
    pub id: String,
}

/// The outcome of a verification.
#[derive(Debug, Clone, Default)]
pub struct VerifyReport {
    /// Compared cases, in reference order.
    pub cases: Vec<CaseReport>,
    /// Reference cases the candidate does not have.
    pub missing: Vec<CaseRef>,
    /// Candidate cases the reference does not have.
    pub unknown: Vec<CaseRef>,
}

impl VerifyReport {
    /// True when every case passed and none is missing or unknown.
    pub fn all_passed(&self) -> bool {
        self.missing.is_empty()
            && self.unknown.is_empty()
            && self.cases.iter().all(CaseReport::passed)
    }
}

/// Verifies the files in `candidate_dir` against the reference goldens in `reference_dir`.
///
/// # Errors
/// A candidate directory that does not exist or holds no `*.json` file, a file that does
/// not parse (named with its case and field), a file whose name is not `<family>.json` of
/// a known family, a case with an unknown function id or with a function other than the
/// reference's for its id.
pub fn verify(candidate_dir: &Path, reference_dir: &Path, filter: &Filter) -> Result<VerifyReport> {
    let families = filter.families()?;
    filter.check_function()?;
    if !reference_dir.is_dir() {
        return Err(Error::invalid(
            reference_dir.display().to_string(),
            "expected the reference goldens (a directory of <family>.json files), found none here: run verify from the repository's root, or pass --reference <repository>/fixtures/goldens",
        ));
    }
    let candidates = read_candidates(candidate_dir)?;
    let mut report = VerifyReport::default();
    for (family, path) in family_files(reference_dir, &families)? {
        let reference = GoldenFile::read(&path)?;
        let empty = (PathBuf::new(), BTreeMap::new());
        let (candidate_path, candidate) = candidates.get(&family).unwrap_or(&empty);
        for case in reference.cases.iter().filter(|c| filter.keeps(c)) {
            let Some(theirs) = candidate.get(&case.id) else {
                report
                    .missing
                    .push(CaseRef { function: case.function.clone(), id: case.id.clone() });
                continue;
            };
            if theirs.function != case.function {
                return Err(Error::invalid(
                    format!("{}: case {}", candidate_path.display(), case.id),
                    format!(
                        "field `function`: expected `{}` (as in the reference), found `{}`",
                        case.function, theirs.function
                    ),
                ));
            }
            let tolerance = case.tolerance.ok_or_else(|| {
                Error::invalid(
                    format!("{}: case {}", path.display(), case.id),
                    "missing field `tolerance`",
                )
            })?;
            report.cases.push(compare_outputs(
                &case.id,
                &case.function,
                &case.outputs,
                &theirs.outputs,
                tolerance,
            ));
        }
        let known: std::collections::BTreeSet<&str> =
            reference.cases.iter().map(|c| c.id.as_str()).collect();
        report.unknown.extend(
            candidate
                .values()
                .filter(|c| filter.keeps(c) && !known.contains(c.id.as_str()))
                .map(|c| CaseRef { function: c.function.clone(), id: c.id.clone() }),
        );
    }
    if report.cases.is_empty() && report.missing.is_empty() && report.unknown.is_empty() {
        return Err(Error::invalid(
            reference_dir.display().to_string(),
            "expected at least one reference case for the selected family and function, found none",
        ));
    }
    Ok(report)
}

type CandidateFiles = BTreeMap<String, (PathBuf, BTreeMap<String, Case>)>;

fn read_candidates(dir: &Path) -> Result<CandidateFiles> {
    let entries = std::fs::read_dir(dir).map_err(|e| Error::io(dir, "reading directory", e))?;
    let mut paths = Vec::new();
    for entry in entries {
        let path = entry.map_err(|e| Error::io(dir, "reading directory", e))?.path();
        if path.extension().is_some_and(|ext| ext == "json") {
            crate::data::io::require_regular_file(&path)?;
            paths.push(path);
        }
    }
    paths.sort();
    if paths.is_empty() {
        return Err(Error::invalid(
            dir.display().to_string(),
            "expected output files in the golden format (<family>.json), found no *.json file",
        ));
    }
    let mut files = CandidateFiles::new();
    for path in paths {
        let file = GoldenFile::read(&path)?;
        let stem = path.file_stem().and_then(|s| s.to_str()).unwrap_or_default();
        if !FAMILIES.contains(&file.family.as_str()) || stem != file.family {
            return Err(Error::invalid(
                path.display().to_string(),
                format!(
                    "expected a file named <family>.json for one of {}, found family `{}` in `{stem}.json`",
                    FAMILIES.join(", "),
                    file.family
                ),
            ));
        }
        for case in &file.cases {
            let spec =
                registry::lookup(&case.function, &format!("{}: case {}", path.display(), case.id))?;
            if spec.family != file.family {
                return Err(Error::invalid(
                    format!("{}: case {}", path.display(), case.id),
                    format!(
                        "function `{}` belongs to family `{}`, not `{}`",
                        spec.id, spec.family, file.family
                    ),
                ));
            }
        }
        let cases = file.cases.into_iter().map(|c| (c.id.clone(), c)).collect();
        files.insert(file.family, (path, cases));
    }
    Ok(files)
}
