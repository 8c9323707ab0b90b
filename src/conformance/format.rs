//! The golden file format v1 (conformance-v1.md): types, a reader that names the file, case
//! and field of every problem, and a writer whose output is byte-for-byte reproducible.

use std::collections::BTreeMap;
use std::path::Path;

use serde::Deserialize;

use super::json_text;
use crate::error::{Error, Result};
use crate::host::HostTensor;

/// The `schema` string of every v1 file.
pub const SCHEMA: &str = "monodepth-repro.goldens.v1";

/// A parameter value: a number, a boolean or a string.
#[derive(Debug, Clone, PartialEq)]
pub enum ParamValue {
    /// A number (read as f64).
    Number(f64),
    /// A boolean.
    Bool(bool),
    /// A string (an enumerated choice such as `"border"`).
    Str(String),
}

/// The per-case tolerance: an element passes when `|actual - expected| <= abs + rel * |expected|`.
#[derive(Debug, Clone, Copy, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Tolerance {
    /// Absolute part.
    pub abs: f64,
    /// Relative part.
    pub rel: f64,
}

impl Tolerance {
    /// Whether `actual` is within tolerance of `expected`. A non-finite `actual` never is.
    pub fn accepts(&self, expected: f32, actual: f32) -> bool {
        actual.is_finite()
            && ((actual as f64) - (expected as f64)).abs()
                <= self.abs + self.rel * (expected as f64).abs()
    }
}

/// One golden case: a function applied to inputs with parameters, and its outputs.
#[derive(Debug, Clone, PartialEq)]
pub struct Case {
    /// `<family>/<function>/<name>`, unique within the suite.
    pub id: String,
    /// The function id (conformance-v1.md).
    pub function: String,
    /// Parameters; a missing one takes the contract's default.
    pub params: BTreeMap<String, ParamValue>,
    /// Named input tensors (may be empty in another implementation's output files).
    pub inputs: BTreeMap<String, HostTensor>,
    /// Named output tensors.
    pub outputs: BTreeMap<String, HostTensor>,
    /// The tolerance; required in reference files, ignored in output files under verification.
    pub tolerance: Option<Tolerance>,
}

/// One file: the cases of one family.
#[derive(Debug, Clone, PartialEq)]
pub struct GoldenFile {
    /// The family name; the file is `<family>.json`.
    pub family: String,
    /// The program that wrote it, e.g. `monodepth-repro 0.1.0`.
    pub generated_by: String,
    /// The cases in file order.
    pub cases: Vec<Case>,
}

impl GoldenFile {
    /// Renders the file as JSON text. The same file always gives the same bytes: keys in
    /// fixed order (maps sorted), numbers in their shortest round-trip form, one tensor per
    /// line.
    pub fn to_json(&self) -> String {
        let mut out = String::new();
        out.push_str("{\n");
        out.push_str(&format!("  \"schema\": {},\n", json_text::string(SCHEMA)));
        out.push_str(&format!("  \"family\": {},\n", json_text::string(&self.family)));
        out.push_str(&format!("  \"generated_by\": {},\n", json_text::string(&self.generated_by)));
        out.push_str("  \"cases\": [\n");
        for (index, case) in self.cases.iter().enumerate() {
            write_case(&mut out, case);
            out.push_str(if index + 1 < self.cases.len() { ",\n" } else { "\n" });
        }
        out.push_str("  ]\n}\n");
        out
    }

    /// Reads and validates a file. Every error names `path`, and where known the case id
    /// and the field.
    pub fn read(path: &Path) -> Result<GoldenFile> {
        let text = crate::data::io::read_text(path)?;
        Self::parse(&text, path)
    }

    /// Parses file text (see [`GoldenFile::read`]); `path` is used in messages only.
    pub fn parse(text: &str, path: &Path) -> Result<GoldenFile> {
        let value: serde_json::Value = serde_json::from_str(&json_text::quote_non_finite(text))
            .map_err(|e| Error::parse(path, format!("not valid JSON: {e}")))?;
        let file = path.display().to_string();
        let top = value.as_object().ok_or_else(|| {
            Error::invalid(
                &file,
                format!("expected a JSON object at the top, found {}", kind(&value)),
            )
        })?;
        let field = |name: &str| {
            top.get(name).ok_or_else(|| Error::invalid(&file, format!("missing field `{name}`")))
        };
        for name in top.keys() {
            if !["schema", "family", "generated_by", "cases"].contains(&name.as_str()) {
                return Err(Error::invalid(
                    &file,
                    format!(
                        "unknown field `{name}` at the top level; expected schema, family, generated_by, cases"
                    ),
                ));
            }
        }
        let schema = field("schema")?;
        if schema.as_str() != Some(SCHEMA) {
            return Err(Error::invalid(
                &file,
                format!("field `schema`: expected \"{SCHEMA}\", found {schema}"),
            ));
        }
        let family = field("family")?
            .as_str()
            .ok_or_else(|| Error::invalid(&file, "field `family`: expected a string"))?
            .to_string();
        let generated_by = match top.get("generated_by") {
            None => String::new(),
            Some(v) => v
                .as_str()
                .ok_or_else(|| Error::invalid(&file, "field `generated_by`: expected a string"))?
                .to_string(),
        };
        let cases = field("cases")?
            .as_array()
            .ok_or_else(|| Error::invalid(&file, "field `cases`: expected an array"))?
            .iter()
            .enumerate()
            .map(|(index, case)| parse_case(case, &file, index))
            .collect::<Result<Vec<_>>>()?;
        let mut seen = std::collections::BTreeSet::new();
        for case in &cases {
            if !seen.insert(case.id.as_str()) {
                return Err(Error::invalid(
                    format!("{file}: case {}", case.id),
                    "the case id appears twice",
                ));
            }
        }
        Ok(GoldenFile { family, generated_by, cases })
    }
}

fn kind(value: &serde_json::Value) -> &'static str {
    match value {
        serde_json::Value::Null => "null",
        serde_json::Value::Bool(_) => "a boolean",
        serde_json::Value::Number(_) => "a number",
        serde_json::Value::String(_) => "a string",
        serde_json::Value::Array(_) => "an array",
        serde_json::Value::Object(_) => "an object",
    }
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawCase {
    id: String,
    function: String,
    #[serde(default)]
    params: BTreeMap<String, serde_json::Value>,
    #[serde(default)]
    inputs: BTreeMap<String, RawTensor>,
    outputs: BTreeMap<String, RawTensor>,
    tolerance: Option<Tolerance>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawTensor {
    shape: Vec<usize>,
    /// A flat list in row-major order, or lists nested as the shape is (numpy's `.tolist()`).
    data: serde_json::Value,
}

/// A tensor's shape and its numbers in row-major order.
struct FlatTensor {
    shape: Vec<usize>,
    data: Vec<RawNumber>,
}

/// One number of a tensor's `data` as read: a JSON number, or text (a quoted non-finite).
enum RawNumber {
    Number(f64),
    Text(String),
}

fn parse_case(value: &serde_json::Value, file: &str, index: usize) -> Result<Case> {
    let label = match value.get("id").and_then(|id| id.as_str()) {
        Some(id) => format!("{file}: case {id}"),
        None => format!("{file}: case #{index} (no id)"),
    };
    let raw: RawCase = serde_path_to_error::deserialize(value)
        .map_err(|e| Error::invalid(&label, format!("field `{}`: {}", e.path(), e.inner())))?;
    let params = raw
        .params
        .into_iter()
        .map(|(name, value)| {
            let param = match value {
                serde_json::Value::Bool(b) => ParamValue::Bool(b),
                serde_json::Value::String(s) => ParamValue::Str(s),
                serde_json::Value::Number(n) => ParamValue::Number(n.as_f64().unwrap_or(f64::NAN)),
                other => {
                    return Err(Error::invalid(
                        &label,
                        format!(
                            "field `params.{name}`: expected a number, boolean or string, found {}",
                            kind(&other)
                        ),
                    ));
                }
            };
            Ok((name, param))
        })
        .collect::<Result<_>>()?;
    let tensors =
        |group: &str, raw: BTreeMap<String, RawTensor>| -> Result<BTreeMap<String, HostTensor>> {
            raw.into_iter()
                .map(|(name, tensor)| {
                    Ok((name.clone(), convert_tensor(tensor, &label, &format!("{group}.{name}"))?))
                })
                .collect()
        };
    Ok(Case {
        id: raw.id,
        function: raw.function,
        params,
        inputs: tensors("inputs", raw.inputs)?,
        outputs: tensors("outputs", raw.outputs)?,
        tolerance: raw.tolerance,
    })
}

/// The numbers of a tensor's `data`: a flat list, or lists nested exactly as `shape` is
/// (each level as long as its axis), flattened in row-major order.
///
/// # Errors
/// Anything else, naming the field and the depth at which the nesting departs from the shape.
fn flat_data(
    data: serde_json::Value,
    shape: &[usize],
    label: &str,
    field: &str,
) -> Result<Vec<RawNumber>> {
    let serde_json::Value::Array(items) = data else {
        return Err(Error::invalid(
            label,
            format!("field `{field}.data`: expected a list of numbers, found {}", kind(&data)),
        ));
    };
    let nested = items.iter().any(serde_json::Value::is_array);
    if !nested {
        return items.into_iter().enumerate().map(|(i, v)| leaf(v, label, field, &[i])).collect();
    }
    let mut out = Vec::new();
    flatten(serde_json::Value::Array(items), shape, &mut Vec::new(), &mut out, label, field)?;
    Ok(out)
}

fn flatten(
    value: serde_json::Value,
    shape: &[usize],
    at: &mut Vec<usize>,
    out: &mut Vec<RawNumber>,
    label: &str,
    field: &str,
) -> Result<()> {
    let depth = at.len();
    let Some(&size) = shape.get(depth) else {
        out.push(leaf(value, label, field, at)?);
        return Ok(());
    };
    let where_ = || {
        let index: Vec<String> = at.iter().map(|i| format!("[{i}]")).collect();
        format!("field `{field}.data{}`", index.join(""))
    };
    let serde_json::Value::Array(items) = value else {
        return Err(Error::invalid(
            label,
            format!(
                "{}: a nested data list must follow the shape {shape:?}: expected a list of {size} at depth {depth}, found {}",
                where_(),
                kind(&value)
            ),
        ));
    };
    if items.len() != size {
        return Err(Error::invalid(
            label,
            format!(
                "{}: a nested data list must follow the shape {shape:?}: expected {size} items at depth {depth}, found {}",
                where_(),
                items.len()
            ),
        ));
    }
    for (i, item) in items.into_iter().enumerate() {
        at.push(i);
        flatten(item, shape, at, out, label, field)?;
        at.pop();
    }
    Ok(())
}

/// One number of a tensor (a non-finite one is quoted by [`json_text::quote_non_finite`]).
fn leaf(value: serde_json::Value, label: &str, field: &str, at: &[usize]) -> Result<RawNumber> {
    match value {
        serde_json::Value::Number(n) => Ok(RawNumber::Number(n.as_f64().unwrap_or(f64::NAN))),
        serde_json::Value::String(s) => Ok(RawNumber::Text(s)),
        other => {
            let index: Vec<String> = at.iter().map(|i| format!("[{i}]")).collect();
            Err(Error::invalid(
                label,
                format!(
                    "field `{field}.data{}`: expected a number, found {}",
                    index.join(""),
                    kind(&other)
                ),
            ))
        }
    }
}

fn convert_tensor(raw: RawTensor, label: &str, field: &str) -> Result<HostTensor> {
    let numbers = flat_data(raw.data, &raw.shape, label, field)?;
    let raw = FlatTensor { shape: raw.shape, data: numbers };
    let Some(count) = raw.shape.iter().try_fold(1usize, |n, &d| n.checked_mul(d)) else {
        return Err(Error::invalid(
            label,
            format!(
                "field `{field}`: shape {:?} has more elements than this machine can address; expected one whose element count equals the length of `data` ({})",
                raw.shape,
                raw.data.len()
            ),
        ));
    };
    if count != raw.data.len() {
        return Err(Error::invalid(
            label,
            format!(
                "field `{field}`: shape {:?} needs {count} numbers, found {}",
                raw.shape,
                raw.data.len()
            ),
        ));
    }
    let data = raw
        .data
        .into_iter()
        .enumerate()
        .map(|(index, number)| match number {
            RawNumber::Number(value) if (value as f32).is_finite() => Ok(value as f32),
            RawNumber::Number(value) => Err(Error::invalid(label, format!("field `{field}.data[{index}]`: {value} is outside the float32 range"))),
            RawNumber::Text(text) if json_text::NON_FINITE.contains(&text.as_str()) => Err(Error::invalid(label, format!("field `{field}.data[{index}]`: found {text}; tensors must hold finite numbers"))),
            RawNumber::Text(text) => Err(Error::invalid(label, format!("field `{field}.data[{index}]`: expected a number, found the string {text:?}"))),
        })
        .collect::<Result<Vec<f32>>>()?;
    Ok(HostTensor::new(raw.shape, data))
}

fn write_case(out: &mut String, case: &Case) {
    out.push_str("    {\n");
    out.push_str(&format!("      \"id\": {},\n", json_text::string(&case.id)));
    out.push_str(&format!("      \"function\": {},\n", json_text::string(&case.function)));
    let params: Vec<String> = case
        .params
        .iter()
        .map(|(name, value)| {
            let text = match value {
                ParamValue::Number(n) => json_text::number_f64(*n),
                ParamValue::Bool(b) => b.to_string(),
                ParamValue::Str(s) => json_text::string(s),
            };
            format!("{}: {text}", json_text::string(name))
        })
        .collect();
    out.push_str(&format!("      \"params\": {{{}}},\n", params.join(", ")));
    write_tensors(out, "inputs", &case.inputs);
    out.push_str(",\n");
    write_tensors(out, "outputs", &case.outputs);
    if let Some(tol) = case.tolerance {
        out.push_str(&format!(
            ",\n      \"tolerance\": {{\"abs\": {}, \"rel\": {}}}",
            json_text::number_f64(tol.abs),
            json_text::number_f64(tol.rel)
        ));
    }
    out.push_str("\n    }");
}

fn write_tensors(out: &mut String, group: &str, tensors: &BTreeMap<String, HostTensor>) {
    if tensors.is_empty() {
        out.push_str(&format!("      \"{group}\": {{}}"));
        return;
    }
    out.push_str(&format!("      \"{group}\": {{\n"));
    let lines: Vec<String> = tensors
        .iter()
        .map(|(name, tensor)| {
            let shape: Vec<String> = tensor.shape.iter().map(|d| d.to_string()).collect();
            let data: Vec<String> = tensor.data.iter().map(|&v| json_text::number_f32(v)).collect();
            format!(
                "        {}: {{\"shape\": [{}], \"data\": [{}]}}",
                json_text::string(name),
                shape.join(", "),
                data.join(", ")
            )
        })
        .collect();
    out.push_str(&lines.join(",\n"));
    out.push_str("\n      }");
}
