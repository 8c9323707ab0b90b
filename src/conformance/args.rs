//! Validated access to a case's parameters and inputs, so that bad data in a golden file
//! becomes an error naming the case and field instead of a panic inside a tensor function.

use std::collections::BTreeMap;

use burn::tensor::{Device, Tensor};

use super::format::ParamValue;
use super::registry::{FunctionSpec, ParamDefault};
use crate::error::{Error, Result};
use crate::host::HostTensor;

/// The parameters and inputs of one case, checked against its [`FunctionSpec`].
pub struct CaseArgs<'a> {
    spec: &'a FunctionSpec,
    label: &'a str,
    params: &'a BTreeMap<String, ParamValue>,
    inputs: &'a BTreeMap<String, HostTensor>,
    device: &'a Device,
}

impl<'a> CaseArgs<'a> {
    /// Checks names and types: no unknown parameter or input, every required input present,
    /// every parameter of its default's type.
    pub fn new(
        spec: &'a FunctionSpec,
        label: &'a str,
        params: &'a BTreeMap<String, ParamValue>,
        inputs: &'a BTreeMap<String, HostTensor>,
        device: &'a Device,
    ) -> Result<Self> {
        for (name, value) in params {
            let Some((_, default)) = spec.params.iter().find(|(known, _)| known == name) else {
                let known: Vec<&str> = spec.params.iter().map(|(n, _)| *n).collect();
                return Err(Error::invalid(
                    label,
                    format!(
                        "unknown param `{name}` for `{}`; expected one of: {}",
                        spec.id,
                        list(&known)
                    ),
                ));
            };
            let type_ok = matches!(
                (default, value),
                (ParamDefault::Number(_) | ParamDefault::RequiredNumber, ParamValue::Number(_))
                    | (ParamDefault::Bool(_), ParamValue::Bool(_))
                    | (ParamDefault::Choice(_), ParamValue::Str(_))
            );
            if !type_ok {
                return Err(Error::invalid(
                    label,
                    format!(
                        "field `params.{name}`: expected {}, found {value:?}",
                        describe(default)
                    ),
                ));
            }
        }
        for name in inputs.keys() {
            if !spec.inputs.contains(&name.as_str())
                && !spec.optional_inputs.contains(&name.as_str())
            {
                let known: Vec<&str> =
                    spec.inputs.iter().chain(spec.optional_inputs).copied().collect();
                return Err(Error::invalid(
                    label,
                    format!("unknown input `{name}` for `{}`; expected: {}", spec.id, list(&known)),
                ));
            }
        }
        for name in spec.inputs {
            if !inputs.contains_key(*name) {
                return Err(Error::invalid(label, format!("missing field `inputs.{name}`")));
            }
        }
        Ok(CaseArgs { spec, label, params, inputs, device })
    }

    /// The device to compute on.
    pub fn device(&self) -> &Device {
        self.device
    }

    /// The case label for messages.
    pub fn label(&self) -> &str {
        self.label
    }

    /// An error at this case.
    pub fn error(&self, message: impl Into<String>) -> Error {
        Error::invalid(self.label, message)
    }

    fn param(&self, name: &str) -> Result<ParamValue> {
        let (_, default) =
            self.spec.params.iter().find(|(known, _)| *known == name).unwrap_or_else(|| {
                panic!("{}: param `{name}` is not in the registry", self.spec.id)
            });
        match self.params.get(name).cloned().or_else(|| default.value()) {
            Some(value) => Ok(value),
            None => Err(self.error(format!("missing field `params.{name}` (it has no default)"))),
        }
    }

    /// A numeric parameter (or its default).
    pub fn number(&self, name: &str) -> Result<f64> {
        match self.param(name)? {
            ParamValue::Number(n) if n.is_finite() => Ok(n),
            other => Err(self.error(format!(
                "field `params.{name}`: expected a finite number, found {other:?}"
            ))),
        }
    }

    /// A positive whole-number parameter, such as an image size.
    pub fn size(&self, name: &str) -> Result<usize> {
        let n = self.number(name)?;
        if n >= 1.0 && n.fract() == 0.0 && n <= u32::MAX as f64 {
            Ok(n as usize)
        } else {
            Err(self.error(format!(
                "field `params.{name}`: expected a positive whole number, found {n}"
            )))
        }
    }

    /// A boolean parameter (or its default).
    pub fn flag(&self, name: &str) -> Result<bool> {
        match self.param(name)? {
            ParamValue::Bool(b) => Ok(b),
            other => {
                Err(self
                    .error(format!("field `params.{name}`: expected a boolean, found {other:?}")))
            }
        }
    }

    /// A string parameter that must be one of the registered choices.
    pub fn choice(&self, name: &str) -> Result<&'static str> {
        let choices = match self.spec.params.iter().find(|(known, _)| *known == name) {
            Some((_, ParamDefault::Choice(choices))) => *choices,
            _ => panic!("{}: param `{name}` is not a registered choice", self.spec.id),
        };
        match self.param(name)? {
            ParamValue::Str(s) => choices.iter().find(|c| **c == s).copied().ok_or_else(|| {
                self.error(format!(
                    "field `params.{name}`: expected one of {}, found \"{s}\"",
                    list(choices)
                ))
            }),
            other => {
                Err(self
                    .error(format!("field `params.{name}`: expected a string, found {other:?}")))
            }
        }
    }

    /// An input as a host tensor, if given.
    pub fn optional(&self, name: &str) -> Option<&HostTensor> {
        self.inputs.get(name)
    }

    /// A required input as a host tensor.
    pub fn host(&self, name: &str) -> Result<&HostTensor> {
        self.inputs.get(name).ok_or_else(|| self.error(format!("missing field `inputs.{name}`")))
    }

    /// A required input with exactly this shape pattern: `None` entries are free, `Some(n)`
    /// entries must equal `n`. Returns the actual shape.
    pub fn shaped(&self, name: &str, pattern: &[Option<usize>]) -> Result<Vec<usize>> {
        let tensor = self.host(name)?;
        let ok = tensor.shape.len() == pattern.len()
            && tensor.shape.iter().zip(pattern).all(|(dim, want)| want.is_none_or(|w| *dim == w))
            && tensor.shape.iter().all(|dim| *dim > 0);
        if ok {
            Ok(tensor.shape.clone())
        } else {
            let want: Vec<String> =
                pattern.iter().map(|p| p.map_or("_".into(), |n| n.to_string())).collect();
            Err(self.error(format!(
                "field `inputs.{name}.shape`: expected [{}] (non-empty), found {:?}",
                want.join(", "),
                tensor.shape
            )))
        }
    }

    /// A required input uploaded as a rank-`D` tensor.
    pub fn tensor<const D: usize>(&self, name: &str) -> Result<Tensor<D>> {
        self.host(name)?
            .to_tensor::<D>(self.device, &format!("{}: field `inputs.{name}`", self.label))
    }

    /// Fails unless every element of input `name` is exactly 0.0 or 1.0 (a mask).
    pub fn binary_mask(&self, name: &str) -> Result<()> {
        match self.host(name)?.data.iter().enumerate().find(|(_, v)| **v != 0.0 && **v != 1.0) {
            Some((index, value)) => Err(self.error(format!(
                "field `inputs.{name}.data[{index}]`: expected a mask of 0.0 / 1.0, found {value}"
            ))),
            None => Ok(()),
        }
    }

    /// Fails unless inputs `a` and `b` have the same shape.
    pub fn same_shape(&self, a: &str, b: &str) -> Result<()> {
        let (sa, sb) = (&self.host(a)?.shape, &self.host(b)?.shape);
        if sa == sb {
            Ok(())
        } else {
            Err(self.error(format!(
                "inputs `{a}` and `{b}` must have the same shape, found {sa:?} and {sb:?}"
            )))
        }
    }
}

fn describe(default: &ParamDefault) -> String {
    match default {
        ParamDefault::Number(_) | ParamDefault::RequiredNumber => "a number".into(),
        ParamDefault::Bool(_) => "a boolean".into(),
        ParamDefault::Choice(choices) => format!("one of {}", list(choices)),
    }
}

fn list(items: &[&str]) -> String {
    if items.is_empty() { "(none)".into() } else { items.join(", ") }
}
