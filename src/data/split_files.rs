//! Which split files a run reads: the data root's own `splits/{train,val,test}_files.txt`
//! ([`SplitFiles::of_root`]), or the files a user names with `--split`
//! ([`SplitFiles::from_arg`]), such as monodepth2's `splits/` folder, whose training and
//! validation lists are `eigen_zhou/{train,val}_files.txt` and whose test list is
//! `eigen/test_files.txt`.
//!
//! Every form resolves to three paths; a file that does not exist is reported by the loader
//! when the run opens that split (a run without a learning curve never reads `val`).

use std::path::{Path, PathBuf};

use crate::data::layout::split_path;
use crate::data::spec::Split;
use crate::error::{Error, Result};

/// The split files of a run, one per split.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct SplitFiles {
    /// Training targets (triplets).
    pub train: PathBuf,
    /// Validation targets (the learning curve).
    pub val: PathBuf,
    /// Test targets (the metrics).
    pub test: PathBuf,
}

/// monodepth2's training split folder (Zhou et al.'s static-frame-free split).
pub const MONODEPTH2_TRAIN_SPLIT: &str = "eigen_zhou";
/// monodepth2's test split folder (Eigen et al.'s 697 test frames).
pub const MONODEPTH2_TEST_SPLIT: &str = "eigen";

impl SplitFiles {
    /// `<root>/splits/{train,val,test}_files.txt` (the synthetic dataset's layout).
    pub fn of_root(root: &Path) -> SplitFiles {
        SplitFiles {
            train: split_path(root, "train"),
            val: split_path(root, "val"),
            test: split_path(root, "test"),
        }
    }

    /// The file of `split`.
    pub fn get(&self, split: Split) -> &Path {
        match split {
            Split::Train => &self.train,
            Split::Val => &self.val,
            Split::Test => &self.test,
        }
    }

    /// Resolves the command line's `--split`:
    /// - `TRAIN,VAL,TEST`: three split files;
    /// - a folder holding `train_files.txt` (with `val_files.txt` and `test_files.txt` beside
    ///   it, or, when it has no `test_files.txt`, monodepth2's `../eigen/test_files.txt`):
    ///   our layout, or monodepth2's `splits/eigen_zhou`;
    /// - a folder holding `eigen_zhou/` and `eigen/`: monodepth2's `splits/`.
    ///
    /// # Errors
    /// [`Error::Invalid`] naming the argument and what was looked for, when it is none of
    /// these.
    pub fn from_arg(arg: &str) -> Result<SplitFiles> {
        let parts: Vec<&str> = arg.split(',').collect();
        if parts.len() == 3 {
            return Ok(SplitFiles {
                train: PathBuf::from(parts[0]),
                val: PathBuf::from(parts[1]),
                test: PathBuf::from(parts[2]),
            });
        }
        if parts.len() != 1 {
            return Err(Error::invalid(
                format!("--split {arg}"),
                format!(
                    "expected a folder or three comma-separated files TRAIN,VAL,TEST, found {} \
                     comma-separated parts",
                    parts.len()
                ),
            ));
        }
        let dir = Path::new(arg);
        let file = |dir: &Path, name: &str| dir.join(format!("{name}_files.txt"));
        if file(dir, "train").is_file() {
            let own_test = file(dir, "test");
            let test = match dir.parent().map(|p| file(&p.join(MONODEPTH2_TEST_SPLIT), "test")) {
                Some(eigen) if !own_test.exists() && eigen.is_file() => eigen,
                _ => own_test,
            };
            return Ok(SplitFiles { train: file(dir, "train"), val: file(dir, "val"), test });
        }
        let (zhou, eigen) = (dir.join(MONODEPTH2_TRAIN_SPLIT), dir.join(MONODEPTH2_TEST_SPLIT));
        if file(&zhou, "train").is_file() && file(&eigen, "test").is_file() {
            return Ok(SplitFiles {
                train: file(&zhou, "train"),
                val: file(&zhou, "val"),
                test: file(&eigen, "test"),
            });
        }
        let found = if dir.is_dir() { "a folder with neither" } else { "no such folder" };
        Err(Error::invalid(
            dir.display().to_string(),
            format!(
                "expected a split folder: train_files.txt (with val_files.txt, test_files.txt) \
                 in it, or monodepth2's splits/ folder with {MONODEPTH2_TRAIN_SPLIT}/train_files.txt \
                 and {MONODEPTH2_TEST_SPLIT}/test_files.txt; or three files TRAIN,VAL,TEST; found {found}"
            ),
        ))
    }
}
