//! Parameter counts against torchvision / efficientnet_pytorch, and a snapshot of all counts.

use monodepth_repro::backend::default_device;
use monodepth_repro::nn::counts::{encoder_macs, parameter_count};
use monodepth_repro::nn::{
    BrightnessHead, DepthDecoderConfig, DepthHead, EncoderKind, MotionNetConfig, PoseNetConfig,
};

/// `sum(p.numel() for p in model.parameters())` minus the classifier (`fc` / `_fc`), computed
/// with torchvision 0.x / efficientnet_pytorch 0.7 (numbers given in issue 5).
const REFERENCE_BACKBONE_PARAMS: [(EncoderKind, u64); 7] = [
    (EncoderKind::ResNet18, 11_176_512),
    (EncoderKind::ResNet50, 23_508_032),
    (EncoderKind::ResNet101, 42_500_160),
    (EncoderKind::EfficientNetB0, 4_007_548),
    (EncoderKind::EfficientNetB1, 6_513_184),
    (EncoderKind::EfficientNetB2, 7_700_994),
    (EncoderKind::EfficientNetB4, 17_548_616),
];

#[test]
fn backbone_parameter_counts_equal_the_reference_implementations() {
    let device = default_device();
    for (kind, expected) in REFERENCE_BACKBONE_PARAMS {
        // Parameters are counted from shapes without initialising them (lazy).
        let encoder = kind.init(&device);
        assert_eq!(parameter_count(&encoder), expected, "{}", kind.name());
    }
}

#[test]
fn parameter_and_mac_counts_snapshot() {
    let device = default_device();
    let mut rows = Vec::new();
    for kind in EncoderKind::ALL {
        let encoder = kind.init(&device);
        let size = kind.reference_resolution();
        let decoder =
            DepthDecoderConfig::new(encoder.num_ch_enc(), DepthHead::Sigmoid).init(&device);
        rows.push(format!(
            "{:<16} params {:>11}  MACs@{size} {:>14}  decoder params {:>9}",
            kind.name(),
            parameter_count(&encoder),
            encoder_macs(&encoder, [size, size]),
            parameter_count(&decoder),
        ));
    }
    rows.push(format!(
        "pose net          params {:>11}",
        parameter_count(&PoseNetConfig::default().init(&device))
    ));
    rows.push(format!(
        "pose net + brightness params {:>7}",
        parameter_count(&PoseNetConfig::new(BrightnessHead::Affine).init(&device))
    ));
    rows.push(format!(
        "motion net        params {:>11}",
        parameter_count(&MotionNetConfig::default().init(&device))
    ));
    insta::with_settings!({snapshot_path => "../../snapshots", prepend_module_to_snapshot => false}, {
        insta::assert_snapshot!("nn_parameter_counts", rows.join("\n"));
    });
}

#[test]
fn table1_report_lists_ours_and_the_papers_numbers() {
    use monodepth_repro::nn::table1::{our_table1, paper_table1, table1_report};
    let report = table1_report();
    let paper = paper_table1();
    assert_eq!(paper.len(), 10);
    for (ours, paper) in our_table1().iter().zip(&paper) {
        assert_eq!(ours.kind.name(), paper.architecture);
        let line = report.lines().find(|l| l.starts_with(ours.kind.name())).expect("row");
        assert!(line.contains(&format!("{:.3}M", ours.parameters as f64 / 1e6)), "{line}");
        assert!(line.contains(&format!("{:.1}M", paper.parameters_m)), "{line}");
        assert!(line.contains(&format!("{:.1}B", paper.flops_b)), "{line}");
    }
    // The paper's EfficientNet counts include the classifier: B0 5,288,548 (efficientnet_pytorch).
    let b0 = our_table1().into_iter().find(|r| r.kind == EncoderKind::EfficientNetB0).unwrap();
    assert_eq!(b0.parameters_with_classifier, 5_288_548);
}
