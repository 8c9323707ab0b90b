//! Writing golden files (`goldens write`): cases from the registry, outputs computed by this
//! crate on the flex backend, files written atomically. The same code on the same machine
//! writes the same bytes.

use std::path::{Path, PathBuf};

use burn::tensor::Device;

use super::format::{Case, GoldenFile};
use super::registry::{FunctionSpec, all_functions};
use crate::error::Result;

/// The `generated_by` string of files this crate writes.
pub fn generator() -> String {
    format!("monodepth-repro {}", env!("CARGO_PKG_VERSION"))
}

/// Builds the golden file of `family`, or `None` if it has no registered function yet.
pub fn generate_family(family: &str, device: &Device) -> Result<Option<GoldenFile>> {
    let functions: Vec<FunctionSpec> =
        all_functions().into_iter().filter(|f| f.family == family).collect();
    if functions.is_empty() {
        return Ok(None);
    }
    let mut cases = Vec::new();
    for spec in &functions {
        for case in (spec.cases)() {
            let id = format!("{family}/{}/{}", spec.id, case.name);
            // Write every parameter explicitly, so readers need not know the defaults.
            let mut params = case.params.clone();
            for (name, default) in spec.params {
                if let (false, Some(value)) = (params.contains_key(*name), default.value()) {
                    params.insert(name.to_string(), value);
                }
            }
            let outputs = spec.evaluate(&id, &params, &case.inputs, device)?;
            cases.push(Case {
                id,
                function: spec.id.to_string(),
                params,
                inputs: case.inputs,
                outputs,
                tolerance: Some(spec.tolerance),
            });
        }
    }
    Ok(Some(GoldenFile { family: family.to_string(), generated_by: generator(), cases }))
}

/// Writes `file` to `<dir>/<family>.json` atomically (temporary file, then rename).
pub fn write_file(file: &GoldenFile, dir: &Path) -> Result<PathBuf> {
    let path = dir.join(format!("{}.json", file.family));
    write_atomic(&path, file.to_json().as_bytes())?;
    Ok(path)
}

/// The crate's one atomic write ([`crate::data::io::write_atomic`]), re-exported where the
/// golden files are written.
pub use crate::data::io::write_atomic;
