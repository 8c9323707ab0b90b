//! One store over the two state-dict formats the weight loaders read ([`WeightFormat`]), so
//! that each loader states its key mapping once.

use std::collections::BTreeMap;
use std::path::Path;

use burn::store::{
    ApplyResult, ModuleSnapshot, ModuleStore, PathFilter, PyTorchToBurnAdapter, PytorchStore,
    SafetensorsStore,
};

use crate::error::{Error, Result};

/// File formats the loaders read.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum WeightFormat {
    /// A safetensors file of a state dict.
    Safetensors,
    /// A `torch.save(state_dict)` file (`.pth` / `.pt`), zip or legacy pickle format.
    Pytorch,
}

impl WeightFormat {
    /// Chooses by extension: `.safetensors`, else PyTorch pickle.
    pub fn from_path(path: &Path) -> Self {
        match path.extension().and_then(|e| e.to_str()) {
            Some("safetensors") => WeightFormat::Safetensors,
            _ => WeightFormat::Pytorch,
        }
    }
}

/// A state-dict file opened for loading: PyTorch names mapped to burn's (batch norm `weight`
/// and `bias` to `gamma` and `beta`), partial loads allowed (the loaders list what is missing
/// themselves), shapes not validated by burn (the loaders report every mismatch).
pub enum WeightsStore {
    /// A safetensors file.
    Safetensors(Box<SafetensorsStore>),
    /// A PyTorch pickle file.
    Pytorch(Box<PytorchStore>),
}

impl WeightsStore {
    /// Opens `path` with the regex key remappings `remap` (file key -> module path) and, when
    /// given, a filter of the module paths that are loaded.
    ///
    /// # Errors
    /// [`Error::Io`] when `path` is not a file.
    pub fn open(path: &Path, remap: &[(&str, &str)], filter: Option<PathFilter>) -> Result<Self> {
        if !path.is_file() {
            let source = std::io::Error::new(std::io::ErrorKind::NotFound, "no such file");
            return Err(Error::io(path, "reading weights", source));
        }
        Ok(match WeightFormat::from_path(path) {
            WeightFormat::Safetensors => {
                let mut store = SafetensorsStore::from_file(path)
                    .with_from_adapter(PyTorchToBurnAdapter)
                    .validate(false)
                    .allow_partial(true);
                for (from, to) in remap {
                    store = store.with_key_remapping(from, *to);
                }
                if let Some(filter) = filter {
                    store = store.filter(filter);
                }
                WeightsStore::Safetensors(Box::new(store))
            }
            WeightFormat::Pytorch => {
                let mut store = PytorchStore::from_file(path).validate(false).allow_partial(true);
                for (from, to) in remap {
                    store = store.with_key_remapping(from, *to);
                }
                if let Some(filter) = filter {
                    store = store.filter(filter);
                }
                WeightsStore::Pytorch(Box::new(store))
            }
        })
    }
}

impl ModuleStore for WeightsStore {
    type Error = String;

    fn collect_from<M: ModuleSnapshot>(&mut self, module: &M) -> std::result::Result<(), String> {
        match self {
            WeightsStore::Safetensors(s) => s.collect_from(module).map_err(|e| e.to_string()),
            WeightsStore::Pytorch(s) => s.collect_from(module).map_err(|e| e.to_string()),
        }
    }

    fn apply_to<M: ModuleSnapshot>(
        &mut self,
        module: &mut M,
    ) -> std::result::Result<ApplyResult, String> {
        match self {
            WeightsStore::Safetensors(s) => s.apply_to(module).map_err(|e| e.to_string()),
            WeightsStore::Pytorch(s) => s.apply_to(module).map_err(|e| e.to_string()),
        }
    }

    fn get_tensor(
        &mut self,
        name: &str,
    ) -> std::result::Result<Option<&burn::store::burn_pack::Tensor>, String> {
        match self {
            WeightsStore::Safetensors(s) => s.get_tensor(name).map_err(|e| e.to_string()),
            WeightsStore::Pytorch(s) => s.get_tensor(name).map_err(|e| e.to_string()),
        }
    }

    fn get_all_tensors(
        &mut self,
    ) -> std::result::Result<&BTreeMap<String, burn::store::burn_pack::Tensor>, String> {
        match self {
            WeightsStore::Safetensors(s) => s.get_all_tensors().map_err(|e| e.to_string()),
            WeightsStore::Pytorch(s) => s.get_all_tensors().map_err(|e| e.to_string()),
        }
    }

    fn keys(&mut self) -> std::result::Result<Vec<String>, String> {
        match self {
            WeightsStore::Safetensors(s) => s.keys().map_err(|e| e.to_string()),
            WeightsStore::Pytorch(s) => s.keys().map_err(|e| e.to_string()),
        }
    }
}
