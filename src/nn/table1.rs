//! The paper's Table 1 reproduced from the modules: parameter and multiply-accumulate counts
//! of every encoder, side by side with the paper's numbers.
//!
//! Our counts are computed by walking freshly built modules ([`crate::nn::counts`]); nothing
//! here is a hard-coded count. The paper's numbers are read from `fixtures/nn/paper_table1.json`
//! (transcribed from the paper), embedded at compile time.

use serde::Deserialize;

use crate::backend::default_device;
use crate::nn::counts::{encoder_macs, parameter_count};
use crate::nn::encoder::{DepthEncoder, EncoderKind};

const PAPER_TABLE1: &str = include_str!("../../fixtures/nn/paper_table1.json");

/// One row of the paper's Table 1.
#[derive(Debug, Clone, PartialEq, Deserialize)]
pub struct PaperRow {
    /// The paper's architecture name.
    pub architecture: String,
    /// #Parameters in millions.
    pub parameters_m: f64,
    /// #FLOPs (multiply-accumulates) in billions.
    pub flops_b: f64,
    /// ImageNet top-1 accuracy (%) of the pre-trained weights, where given.
    pub top1: Option<f64>,
}

#[derive(Deserialize)]
struct PaperTable {
    rows: Vec<PaperRow>,
}

/// The paper's Table 1 rows.
///
/// # Panics
/// If the embedded fixture is malformed (a build-time file of this crate).
pub fn paper_table1() -> Vec<PaperRow> {
    let table: PaperTable = serde_json::from_str(PAPER_TABLE1)
        .expect("fixtures/nn/paper_table1.json is valid (embedded at build time)");
    table.rows
}

/// Our counts for one encoder.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct OurRow {
    /// Which encoder.
    pub kind: EncoderKind,
    /// Trainable parameters of the feature extractor (what the depth network uses).
    pub parameters: u64,
    /// The same plus the ImageNet classifier (`Linear(C_last, 1000)`), which Table 1's
    /// EfficientNet numbers include.
    pub parameters_with_classifier: u64,
    /// Input side the MACs refer to.
    pub resolution: usize,
    /// Convolution MACs of the feature extractor at `resolution` x `resolution`.
    pub macs: u64,
}

/// ImageNet classes of the classifier head.
const IMAGENET_CLASSES: u64 = 1000;

/// Counts every encoder (builds them lazily: no parameter is initialised).
pub fn our_table1() -> Vec<OurRow> {
    let device = default_device();
    EncoderKind::ALL
        .into_iter()
        .map(|kind| {
            let encoder = kind.init(&device);
            let last = match &encoder {
                DepthEncoder::ResNet(e) => e.num_ch_enc[4],
                DepthEncoder::EfficientNet(e) => e.conv_head.weight.lazy_shape().dims::<4>()[0],
            } as u64;
            let parameters = parameter_count(&encoder);
            let resolution = kind.reference_resolution();
            OurRow {
                kind,
                parameters,
                parameters_with_classifier: parameters + last * IMAGENET_CLASSES + IMAGENET_CLASSES,
                resolution,
                macs: encoder_macs(&encoder, [resolution, resolution]),
            }
        })
        .collect()
}

/// Table 1, ours vs the paper, as fixed-width text.
pub fn table1_report() -> String {
    let paper = paper_table1();
    let mut out = String::new();
    out.push_str(
        "Table 1: CNN architectures (ours computed from the modules; paper from its Table 1)\n",
    );
    out.push_str(&format!(
        "{:<16} {:>11} {:>11} {:>7} | {:>5} {:>10} {:>7} | {:>6}\n",
        "architecture", "params", "+classif.", "paper", "input", "GMACs", "paper", "top-1"
    ));
    for row in our_table1() {
        let p = paper.iter().find(|p| p.architecture == row.kind.name());
        let (pp, pf, top1) = match p {
            Some(p) => (
                format!("{:.1}M", p.parameters_m),
                format!("{:.1}B", p.flops_b),
                p.top1.map_or("-".to_string(), |t| format!("{t:.2}")),
            ),
            None => ("?".into(), "?".into(), "?".into()),
        };
        out.push_str(&format!(
            "{:<16} {:>10.3}M {:>10.3}M {:>7} | {:>5} {:>10.3} {:>7} | {:>6}\n",
            row.kind.name(),
            row.parameters as f64 / 1e6,
            row.parameters_with_classifier as f64 / 1e6,
            pp,
            row.resolution,
            row.macs as f64 / 1e9,
            pf,
            top1
        ));
    }
    out.push_str(
        "params: feature extractor (ResNet without fc; EfficientNet with conv_head, without _fc;\n\
         DeResNet including the offset convolutions). +classif.: plus Linear(C, 1000).\n\
         GMACs: convolutions at input x input (ResNets 224, EfficientNets their native size).\n\
         See REPRODUCING.md (section 4, Networks) for where and why the paper's numbers differ.\n",
    );
    out
}
