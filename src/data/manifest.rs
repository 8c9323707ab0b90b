//! The dataset manifest: the sha256 of every file under the root, sorted by relative path,
//! in `manifest.json`; and its verification.

use std::path::Path;

use crate::data::io::{read, write_atomic};
use crate::determinism::{ChecksumManifest, checksum_bytes};
use crate::error::{Error, Result};

/// File name of the manifest at the dataset root.
pub const MANIFEST_NAME: &str = "manifest.json";

fn walk(root: &Path, dir: &Path, out: &mut Vec<String>) -> Result<()> {
    let mut entries: Vec<_> = std::fs::read_dir(dir)
        .map_err(|e| Error::io(dir, "listing directory", e))?
        .map(|e| e.map(|e| e.path()).map_err(|err| Error::io(dir, "listing directory", err)))
        .collect::<Result<_>>()?;
    entries.sort();
    for path in entries {
        // A real directory is walked; a symbolic link is not followed here (a link to a
        // parent would never end): it is listed and its reading checks what it points to.
        let is_dir =
            std::fs::symlink_metadata(&path).map_err(|e| Error::io(&path, "reading", e))?.is_dir();
        if is_dir {
            walk(root, &path, out)?;
        } else {
            let rel = path.strip_prefix(root).expect("walk stays under root");
            let rel: Vec<String> =
                rel.components().map(|c| c.as_os_str().to_string_lossy().into_owned()).collect();
            out.push(rel.join("/"));
        }
    }
    Ok(())
}

/// Relative paths (with `/`) of every file under `root` except the manifest, sorted.
pub fn list_files(root: &Path) -> Result<Vec<String>> {
    let mut out = Vec::new();
    walk(root, root, &mut out)?;
    out.retain(|p| p != MANIFEST_NAME);
    out.sort();
    Ok(out)
}

/// Computes the manifest of `root`.
pub fn compute(root: &Path) -> Result<ChecksumManifest> {
    use rayon::prelude::*;
    let files = list_files(root)?;
    let sums: Vec<Result<(String, String)>> = files
        .par_iter()
        .map(|rel| Ok((rel.clone(), checksum_bytes(&read(&root.join(rel))?))))
        .collect();
    let mut manifest = ChecksumManifest::default();
    for entry in sums {
        let (rel, sum) = entry?;
        manifest.insert(rel, sum);
    }
    Ok(manifest)
}

/// The manifest's JSON bytes (pretty, trailing newline).
pub fn to_bytes(manifest: &ChecksumManifest) -> Vec<u8> {
    let mut text = serde_json::to_string_pretty(manifest).expect("a string map serialises");
    text.push('\n');
    text.into_bytes()
}

/// Computes and writes `root/manifest.json`; returns it.
pub fn write(root: &Path) -> Result<ChecksumManifest> {
    let manifest = compute(root)?;
    write_atomic(&root.join(MANIFEST_NAME), &to_bytes(&manifest))?;
    Ok(manifest)
}

/// Reads `root/manifest.json`.
pub fn read_manifest(root: &Path) -> Result<ChecksumManifest> {
    let path = root.join(MANIFEST_NAME);
    let bytes = read(&path)?;
    serde_json::from_slice(&bytes)
        .map_err(|e| Error::parse(&path, format!("expected a JSON object of path -> sha256: {e}")))
}

/// Checks every file under `root` against its manifest; returns the number of files.
///
/// # Errors
/// If the manifest is missing or unreadable, or a file is missing, extra or changed (the
/// message names up to ten of them).
pub fn verify(root: &Path) -> Result<usize> {
    let expected = read_manifest(root)?;
    let found = compute(root)?;
    let differences = expected.differences(&found);
    if differences.is_empty() {
        return Ok(expected.entries.len());
    }
    let described: Vec<String> = differences
        .iter()
        .take(10)
        .map(|name| match (expected.get(name), found.get(name)) {
            (Some(_), None) => format!("{name}: missing"),
            (None, Some(_)) => format!("{name}: not in the manifest"),
            _ => format!("{name}: sha256 differs"),
        })
        .collect();
    Err(Error::invalid(
        root.join(MANIFEST_NAME).display().to_string(),
        format!(
            "{} of {} files do not match the manifest: {}{}",
            differences.len(),
            expected.entries.len(),
            described.join("; "),
            if differences.len() > 10 { "; ..." } else { "" }
        ),
    ))
}
