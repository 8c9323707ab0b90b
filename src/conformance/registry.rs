//! The registry: every function id of the contract, with its inputs, parameters and
//! defaults, outputs, tolerance, implementation and golden cases.

use std::collections::BTreeMap;

use burn::tensor::Device;

use super::args::CaseArgs;
use super::families;
use super::format::{ParamValue, Tolerance};
use crate::error::{Error, Result};
use crate::host::HostTensor;

/// The families of conformance v1, in file order. `loss` is an addition to v1: the first five
/// families and their function ids are unchanged.
pub const FAMILIES: [&str; 6] =
    ["depth_repr", "photometric", "geometry", "masks", "metrics", "loss"];

/// A parameter's default value as the contract states it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum ParamDefault {
    /// A number.
    Number(f64),
    /// A boolean.
    Bool(bool),
    /// One of a fixed set of strings; the first is the default.
    Choice(&'static [&'static str]),
    /// A number the case must give (no default), e.g. an image height.
    RequiredNumber,
}

impl ParamDefault {
    /// The default as a value, if there is one.
    pub fn value(&self) -> Option<ParamValue> {
        match *self {
            ParamDefault::Number(n) => Some(ParamValue::Number(n)),
            ParamDefault::Bool(b) => Some(ParamValue::Bool(b)),
            ParamDefault::Choice(choices) => Some(ParamValue::Str(choices[0].to_string())),
            ParamDefault::RequiredNumber => None,
        }
    }
}

/// Named output tensors of one evaluation.
pub type Outputs = BTreeMap<String, HostTensor>;

/// The inputs and parameters of one golden case before its outputs are computed.
#[derive(Debug, Clone, Default)]
pub struct CaseSpec {
    /// The last part of the case id (`random-b2h5w7`, `edge-saturated`, ...).
    pub name: String,
    /// Parameters that differ from the defaults.
    pub params: BTreeMap<String, ParamValue>,
    /// Named inputs.
    pub inputs: BTreeMap<String, HostTensor>,
}

impl CaseSpec {
    /// A case called `name` with no inputs yet.
    pub fn new(name: impl Into<String>) -> Self {
        CaseSpec { name: name.into(), ..Default::default() }
    }

    /// Adds an input tensor.
    pub fn input(mut self, name: &str, shape: Vec<usize>, data: Vec<f32>) -> Self {
        self.inputs.insert(name.to_string(), HostTensor::new(shape, data));
        self
    }

    /// Sets a numeric parameter.
    pub fn number(mut self, name: &str, value: f64) -> Self {
        self.params.insert(name.to_string(), ParamValue::Number(value));
        self
    }

    /// Sets a boolean parameter.
    pub fn flag(mut self, name: &str, value: bool) -> Self {
        self.params.insert(name.to_string(), ParamValue::Bool(value));
        self
    }

    /// Sets a string parameter.
    pub fn choice(mut self, name: &str, value: &str) -> Self {
        self.params.insert(name.to_string(), ParamValue::Str(value.to_string()));
        self
    }
}

/// One function id of the contract.
#[derive(Debug, Clone, Copy)]
pub struct FunctionSpec {
    /// The id, e.g. `scaled_disparity_to_depth`.
    pub id: &'static str,
    /// Its family.
    pub family: &'static str,
    /// Inputs every case must give.
    pub inputs: &'static [&'static str],
    /// Inputs a case may leave out.
    pub optional_inputs: &'static [&'static str],
    /// Parameters with their defaults.
    pub params: &'static [(&'static str, ParamDefault)],
    /// Output names.
    pub outputs: &'static [&'static str],
    /// The tolerance written into every golden case of this function.
    pub tolerance: Tolerance,
    /// Our implementation.
    pub run: fn(&CaseArgs<'_>) -> Result<Outputs>,
    /// The golden cases (seeded random ones and hand-built edge cases).
    pub cases: fn() -> Vec<CaseSpec>,
}

impl FunctionSpec {
    /// Runs the function on `inputs` with `params` on `device`; `label` names the case in
    /// error messages.
    pub fn evaluate(
        &self,
        label: &str,
        params: &BTreeMap<String, ParamValue>,
        inputs: &BTreeMap<String, HostTensor>,
        device: &Device,
    ) -> Result<Outputs> {
        let args = CaseArgs::new(self, label, params, inputs, device)?;
        let outputs = (self.run)(&args)?;
        debug_assert!(self.outputs.iter().all(|name| outputs.contains_key(*name)));
        Ok(outputs)
    }
}

/// Every registered function, family by family in [`FAMILIES`] order.
pub fn all_functions() -> Vec<FunctionSpec> {
    FAMILIES.iter().flat_map(|family| families::functions(family)).collect()
}

/// The function with this id.
///
/// # Errors
/// If no function has this id; the message lists the known ids.
pub fn lookup(id: &str, location: &str) -> Result<FunctionSpec> {
    let functions = all_functions();
    functions.iter().find(|f| f.id == id).copied().ok_or_else(|| {
        let known: Vec<&str> = functions.iter().map(|f| f.id).collect();
        Error::invalid(
            location,
            format!("unknown function id `{id}`; known ids: {}", known.join(", ")),
        )
    })
}

/// Checks that `family` is one of [`FAMILIES`].
pub fn check_family(family: &str) -> Result<()> {
    if FAMILIES.contains(&family) {
        Ok(())
    } else {
        Err(Error::invalid(
            "--family",
            format!("unknown family `{family}`; expected one of {}", FAMILIES.join(", ")),
        ))
    }
}
