//! Atomic file writes and small readers shared by the dataset code.
//!
//! Every file is written to a hidden temporary name in its destination directory and then
//! renamed, so a reader never sees a half-written file under the final name; output folders
//! that a second process must not write at the same time are guarded by lock files
//! ([`lock_or_refuse`], [`build_once`]).

use std::path::{Path, PathBuf};

use crate::error::{Error, Result};

/// The temporary sibling used while writing `path`: `.<name>.<process id>.partial`. It is
/// this process's own, so two processes writing the same file at once each rename a complete
/// file into place (the last one wins) instead of truncating each other's temporary file.
pub fn temporary_path(path: &Path) -> PathBuf {
    let name = path.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_default();
    path.with_file_name(format!(".{name}.{}.partial", std::process::id()))
}

/// Creates `dir` and its parents.
pub fn create_dir_all(dir: &Path) -> Result<()> {
    std::fs::create_dir_all(dir).map_err(|e| Error::io(dir, "creating directory", e))
}

/// Writes `bytes` to `path` atomically (temporary name, then rename). Creates the parent
/// directory. On error the temporary file is removed and `path` is untouched.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<()> {
    if let Some(parent) = path.parent().filter(|p| !p.as_os_str().is_empty()) {
        create_dir_all(parent)?;
    }
    if let Ok(metadata) = std::fs::symlink_metadata(path)
        && metadata.is_dir()
    {
        return Err(Error::invalid(
            path.display().to_string(),
            "expected a file to write (or no entry), found a directory",
        ));
    }
    let tmp = temporary_path(path);
    if let Err(e) = std::fs::write(&tmp, bytes) {
        let _ = std::fs::remove_file(&tmp);
        return Err(Error::io(path, "writing", e));
    }
    std::fs::rename(&tmp, path).map_err(|e| {
        let _ = std::fs::remove_file(&tmp);
        Error::io(path, "renaming temporary file into place", e)
    })
}

/// What kind of file system entry `metadata` describes, in words for messages.
pub fn entry_kind(metadata: &std::fs::Metadata) -> &'static str {
    use std::os::unix::fs::FileTypeExt;
    let kind = metadata.file_type();
    if kind.is_dir() {
        "a directory"
    } else if kind.is_fifo() {
        "a FIFO"
    } else if kind.is_socket() {
        "a socket"
    } else if kind.is_block_device() || kind.is_char_device() {
        "a device"
    } else if kind.is_symlink() {
        "a symbolic link"
    } else {
        "a regular file"
    }
}

/// Checks that `path` is a regular file (symbolic links followed), so that reading it can
/// neither hang (a FIFO) nor be mistaken for a missing file (a directory, a link loop).
///
/// # Errors
/// [`Error::Io`] when its metadata cannot be read (missing, a link loop), [`Error::Invalid`]
/// when it is a directory, FIFO, socket or device.
pub fn require_regular_file(path: &Path) -> Result<()> {
    let metadata = std::fs::metadata(path).map_err(|e| Error::io(path, "reading", e))?;
    if metadata.is_file() {
        Ok(())
    } else {
        Err(Error::invalid(
            path.display().to_string(),
            format!("expected a regular file, found {}", entry_kind(&metadata)),
        ))
    }
}

/// Reads a whole regular file (see [`require_regular_file`]).
pub fn read(path: &Path) -> Result<Vec<u8>> {
    require_regular_file(path)?;
    std::fs::read(path).map_err(|e| Error::io(path, "reading", e))
}

/// Reads a whole JSON file (see [`read`]) into `T`; a file that does not parse as `T`, or
/// repeats a key in one object ([`check_unique_keys`](crate::data::json_keys::check_unique_keys)),
/// is a parse error naming `path`.
pub fn read_json<T: serde::de::DeserializeOwned>(path: &Path) -> Result<T> {
    parse_json(path, &read(path)?)
}

/// Parses JSON `bytes` read from `path` into `T`, as [`read_json`].
///
/// # Errors
/// A document that is not JSON, repeats a key, or is not a `T`, naming `path`.
pub fn parse_json<T: serde::de::DeserializeOwned>(path: &Path, bytes: &[u8]) -> Result<T> {
    crate::data::json_keys::check_unique_keys(bytes)
        .map_err(|e| Error::parse(path, e.to_string()))?;
    serde_json::from_slice(bytes).map_err(|e| Error::parse(path, e.to_string()))
}

/// Reads a whole UTF-8 text file.
pub fn read_text(path: &Path) -> Result<String> {
    let bytes = read(path)?;
    String::from_utf8(bytes).map_err(|e| Error::parse(path, format!("expected UTF-8 text: {e}")))
}

/// The lock file that guards building `path`: its hidden sibling `.<name>.lock`.
pub fn lock_path(path: &Path) -> PathBuf {
    let name = path.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_default();
    path.with_file_name(format!(".{name}.lock"))
}

/// Opens (creating it and its folder if missing) the lock file `path`; its content is not used.
fn open_lock_file(path: &Path) -> Result<std::fs::File> {
    if let Some(parent) = path.parent().filter(|p| !p.as_os_str().is_empty()) {
        create_dir_all(parent)?;
    }
    std::fs::OpenOptions::new()
        .create(true)
        .truncate(false)
        .write(true)
        .open(path)
        .map_err(|e| Error::io(path, "opening lock file", e))
}

/// Takes an exclusive advisory lock on `path` (created if missing; its content is not used)
/// and holds it until the returned file is dropped. When another process (or another open of
/// the file) holds it, `on_wait` is called once and the call blocks until it is released.
/// Used so that two `reproduce` processes never build the same dataset or warm-up at once:
/// the second waits and then finds the first one's result.
///
/// # Errors
/// If the lock file cannot be created or locked.
pub fn lock_exclusive(path: &Path, on_wait: impl FnOnce()) -> Result<std::fs::File> {
    let file = open_lock_file(path)?;
    match file.try_lock() {
        Ok(()) => Ok(file),
        Err(std::fs::TryLockError::WouldBlock) => {
            on_wait();
            file.lock().map_err(|e| Error::io(path, "locking", e))?;
            Ok(file)
        }
        Err(std::fs::TryLockError::Error(e)) => Err(Error::io(path, "locking", e)),
    }
}

/// Takes the exclusive lock that guards writing `target` (`lock_path(target)`) if no other
/// process holds it, and holds it until the returned file is dropped. Used where a second
/// writer must be refused rather than wait: two `data generate` to one `--out`, two trainers
/// of one run, two reports into one results folder.
///
/// # Errors
/// [`Error::Invalid`] naming `target` when another process holds the lock (`doing` says
/// what it is doing, as in "generating a dataset in"); [`Error::Io`] if the lock file cannot
/// be created or locked.
pub fn lock_or_refuse(target: &Path, doing: &str) -> Result<std::fs::File> {
    let path = lock_path(target);
    let file = open_lock_file(&path)?;
    match file.try_lock() {
        Ok(()) => Ok(file),
        Err(std::fs::TryLockError::WouldBlock) => Err(Error::invalid(
            target.display().to_string(),
            format!(
                "another process is {doing} this path now (it holds {}); wait for it to end, or choose another path",
                path.display()
            ),
        )),
        Err(std::fs::TryLockError::Error(e)) => Err(Error::io(&path, "locking", e)),
    }
}

/// Runs `build` unless `is_built()` says it has been done, holding the lock of `path`
/// (`lock_path(path)`) while it builds, so that two processes never build the same thing at
/// once. A second caller that finds the lock held calls `on_wait`, blocks until the first
/// releases it, checks `is_built()` again and, finding it built, returns without building.
///
/// # Errors
/// If the lock cannot be taken, or `build`'s error.
pub fn build_once(
    path: &Path,
    is_built: impl Fn() -> bool,
    on_wait: impl FnOnce(),
    build: impl FnOnce() -> Result<()>,
) -> Result<()> {
    if is_built() {
        return Ok(());
    }
    let _lock = lock_exclusive(&lock_path(path), on_wait)?;
    if is_built() {
        return Ok(());
    }
    build()
}
