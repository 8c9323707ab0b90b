//! State dicts in torchvision's ResNet layout, written as safetensors files at test time: the
//! key names and shapes of torchvision's `ResNet.state_dict()` (restated from torchvision's
//! layout, independently of our module), at any base width.

use std::path::Path;

use monodepth_repro::nn::resnet::BlockKind;

/// One state-dict entry: name, shape, and whether it is torch's int64 `num_batches_tracked`.
pub type Entry = (String, Vec<usize>, bool);

fn bn_entries(prefix: &str, c: usize, out: &mut Vec<Entry>) {
    for leaf in ["weight", "bias", "running_mean", "running_var"] {
        out.push((format!("{prefix}.{leaf}"), vec![c], false));
    }
    out.push((format!("{prefix}.num_batches_tracked"), vec![], true));
}

/// torchvision `ResNet(block, layers, width_per_group=64)` state dict with base width `w`.
pub fn torchvision_keys(block: BlockKind, layers: [usize; 4], w: usize) -> Vec<Entry> {
    let mut out = vec![("conv1.weight".to_string(), vec![w, 3, 7, 7], false)];
    bn_entries("bn1", w, &mut out);
    let expansion = if block == BlockKind::Basic { 1 } else { 4 };
    let mut inplanes = w;
    for (s, &n) in layers.iter().enumerate() {
        let planes = w << s;
        for i in 0..n {
            let p = format!("layer{}.{i}", s + 1);
            let stride = if s > 0 && i == 0 { 2 } else { 1 };
            match block {
                BlockKind::Basic => {
                    out.push((format!("{p}.conv1.weight"), vec![planes, inplanes, 3, 3], false));
                    bn_entries(&format!("{p}.bn1"), planes, &mut out);
                    out.push((format!("{p}.conv2.weight"), vec![planes, planes, 3, 3], false));
                    bn_entries(&format!("{p}.bn2"), planes, &mut out);
                }
                BlockKind::Bottleneck => {
                    out.push((format!("{p}.conv1.weight"), vec![planes, inplanes, 1, 1], false));
                    bn_entries(&format!("{p}.bn1"), planes, &mut out);
                    out.push((format!("{p}.conv2.weight"), vec![planes, planes, 3, 3], false));
                    bn_entries(&format!("{p}.bn2"), planes, &mut out);
                    out.push((format!("{p}.conv3.weight"), vec![planes * 4, planes, 1, 1], false));
                    bn_entries(&format!("{p}.bn3"), planes * 4, &mut out);
                }
            }
            if stride != 1 || inplanes != planes * expansion {
                out.push((
                    format!("{p}.downsample.0.weight"),
                    vec![planes * expansion, inplanes, 1, 1],
                    false,
                ));
                bn_entries(&format!("{p}.downsample.1"), planes * expansion, &mut out);
            }
            inplanes = planes * expansion;
        }
    }
    out.push(("fc.weight".to_string(), vec![1000, inplanes], false));
    out.push(("fc.bias".to_string(), vec![1000], false));
    out
}

/// Writes a safetensors file (8-byte little-endian header length, JSON header, raw data):
/// each float tensor holds `values(name, count)`, each `num_batches_tracked` 1000.
pub fn write_safetensors(path: &Path, entries: &[Entry], values: &dyn Fn(&str, usize) -> Vec<f32>) {
    write_safetensors_of(path, entries, values, false);
}

/// [`write_safetensors`] with every float tensor stored as float16 zeros instead (a file as
/// `model.half()` would save it; the values do not matter to a loader that refuses float16).
pub fn write_float16_safetensors(path: &Path, entries: &[Entry]) {
    write_safetensors_of(path, entries, &|_, count| vec![0.0; count], true);
}

fn write_safetensors_of(
    path: &Path,
    entries: &[Entry],
    values: &dyn Fn(&str, usize) -> Vec<f32>,
    float16: bool,
) {
    let mut header = serde_json::Map::new();
    let mut data = Vec::new();
    for (name, shape, is_int) in entries {
        let count: usize = shape.iter().product();
        let begin = data.len();
        if *is_int {
            data.extend_from_slice(&1000i64.to_le_bytes());
        } else if float16 {
            data.extend(std::iter::repeat_n(0u8, 2 * count));
        } else {
            for v in values(name, count) {
                data.extend_from_slice(&v.to_le_bytes());
            }
        }
        let dtype = match (*is_int, float16) {
            (true, _) => "I64",
            (false, true) => "F16",
            (false, false) => "F32",
        };
        header.insert(
            name.clone(),
            serde_json::json!({"dtype": dtype, "shape": shape, "data_offsets": [begin, data.len()]}),
        );
    }
    let mut json = serde_json::to_string(&header).unwrap().into_bytes();
    while !json.len().is_multiple_of(8) {
        json.push(b' ');
    }
    let mut bytes = (json.len() as u64).to_le_bytes().to_vec();
    bytes.extend(json);
    bytes.extend(data);
    let tmp = path.with_extension("tmp");
    std::fs::write(&tmp, bytes).unwrap();
    std::fs::rename(tmp, path).unwrap();
}
