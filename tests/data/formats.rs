//! KITTI file formats against the hand-made fixture.

use monodepth_repro::data::kitti_format::{
    Calibration, encode_depth_png, format_calib_number, generate_depth_map, quantise_depth,
    read_depth_png, read_velodyne, write_velodyne,
};
use monodepth_repro::data::layout;

use super::{fixture, scratch};

#[test]
fn fixture_velodyne_projects_to_the_hand_computed_pixels() {
    let root = fixture();
    let folder = "2011_09_26/2011_09_26_drive_0001_sync";
    let calib = Calibration::read(&layout::date_dir(&root, folder)).unwrap();
    assert_eq!(calib.image_size(2).unwrap(), (24, 8));
    let points = read_velodyne(&layout::velodyne_path(&root, folder, 1)).unwrap();
    assert_eq!(points.len(), 5);
    let depth = generate_depth_map(&calib, &points, 2).unwrap();
    // (10, 0, 0) -> camera (0, -0.08, 9.73) -> P: (12*9.73 + 2.8, -15*0.08 + 4*9.73, 9.73)
    //   = (119.56, 37.72, 9.73) -> (12.288, 3.877) -> round - 1 = (11, 3), depth x_velo = 10.
    // (12, 0, 0) lands on (11, 3) too with depth 12: the minimum (10) is kept.
    // (5, -1, -1) -> camera (1, 0.92, 4.73) -> (73.56, 32.72, 4.73) / 4.73 = (15.55, 6.92)
    //   -> (15, 6), depth 5.
    // (-5, 0, 0) is behind the sensor and (10, 20, 0) projects to u = -16.5: both dropped.
    assert_eq!(depth.valid_count(), 2);
    assert_eq!(depth.at(11, 3), 10.0);
    assert_eq!(depth.at(15, 6), 5.0);
}

#[test]
fn calibration_numbers_round_trip_exactly() {
    for x in [0.0, 1.0, -0.08, 0.58 * 448.0, 1.92 * 128.0, 721.5377, 1e-12, -3.5e7] {
        let s = format_calib_number(x);
        assert_eq!(s.parse::<f64>().unwrap(), x, "{s}");
        assert!(s.contains("e+") || s.contains("e-"), "{s}");
    }
}

#[test]
fn velodyne_and_depth_png_round_trip() {
    let dir = scratch("roundtrip");
    let points = vec![[1.0, -2.5, 3.25, 0.5], [f32::MAX, 0.0, -0.0, 1.0]];
    let path = dir.join("0000000000.bin");
    write_velodyne(&path, &points).unwrap();
    assert_eq!(std::fs::metadata(&path).unwrap().len(), 32);
    assert_eq!(read_velodyne(&path).unwrap(), points);
    let values: Vec<u16> = [0.0, 1.0, 79.99, 255.99].iter().map(|&d| quantise_depth(d)).collect();
    assert_eq!(values, vec![0, 256, 20477, 65533]);
    let png = dir.join("depth.png");
    std::fs::write(&png, encode_depth_png(2, 2, &values).unwrap()).unwrap();
    let read = read_depth_png(&png).unwrap();
    assert_eq!(read.data, vec![0.0, 1.0, 20477.0 / 256.0, 65533.0 / 256.0]);
}
