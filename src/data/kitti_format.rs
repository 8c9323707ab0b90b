//! KITTI file formats: 8-bit RGB PNGs, uint16 depth PNGs (metres x 256, 0 = invalid),
//! velodyne `.bin` point files (float32 x, y, z, reflectance), calibration text files, and
//! the projection of velodyne points to a depth map with monodepth2's `generate_depth_map`
//! semantics (reference-semantics.md 7.1).

use std::collections::BTreeMap;
use std::path::Path;

use image::codecs::png::{CompressionType, FilterType, PngEncoder};
use image::{ColorType, ImageEncoder};

use crate::data::io::{read, read_text, write_atomic};
use crate::error::{Error, Result};

/// KITTI depth PNG scale: stored value = round(depth * 256).
pub const DEPTH_PNG_SCALE: f64 = 256.0;

/// A depth map in metres, row-major; 0 marks an invalid pixel.
#[derive(Debug, Clone, PartialEq)]
pub struct DepthMap {
    /// Width in pixels.
    pub width: u32,
    /// Height in pixels.
    pub height: u32,
    /// `width * height` depths.
    pub data: Vec<f32>,
}

impl DepthMap {
    /// Depth at column `u`, row `v`.
    pub fn at(&self, u: u32, v: u32) -> f32 {
        self.data[(v * self.width + u) as usize]
    }

    /// Number of valid (non-zero) pixels.
    pub fn valid_count(&self) -> usize {
        self.data.iter().filter(|&&d| d > 0.0).count()
    }
}

fn encode_png(width: u32, height: u32, bytes: &[u8], color: ColorType) -> Result<Vec<u8>> {
    let mut out = Vec::new();
    PngEncoder::new_with_quality(&mut out, CompressionType::Fast, FilterType::Adaptive)
        .write_image(bytes, width, height, color.into())
        .map_err(|e| Error::invalid("PNG encoder", e.to_string()))?;
    Ok(out)
}

/// Encodes an 8-bit RGB image (row-major RGB triples) as PNG bytes.
pub fn encode_rgb_png(width: u32, height: u32, rgb: &[[u8; 3]]) -> Result<Vec<u8>> {
    let flat: Vec<u8> = rgb.iter().flatten().copied().collect();
    encode_png(width, height, &flat, ColorType::Rgb8)
}

/// Encodes an 8-bit grey image as PNG bytes.
pub fn encode_grey_png(width: u32, height: u32, grey: &[u8]) -> Result<Vec<u8>> {
    encode_png(width, height, grey, ColorType::L8)
}

/// Quantises a depth in metres to the KITTI PNG value (0 stays 0; saturates at 65535).
pub fn quantise_depth(depth: f64) -> u16 {
    if depth > 0.0 { (depth * DEPTH_PNG_SCALE).round().min(65535.0) as u16 } else { 0 }
}

/// Encodes KITTI uint16 depth values as a 16-bit grey PNG.
pub fn encode_depth_png(width: u32, height: u32, values: &[u16]) -> Result<Vec<u8>> {
    // PNG stores 16-bit samples big-endian; the encoder takes native-endian u16 bytes.
    let bytes: Vec<u8> = values.iter().flat_map(|v| v.to_ne_bytes()).collect();
    encode_png(width, height, &bytes, ColorType::L16)
}

/// Reads a KITTI depth PNG (16-bit grey, metres x 256, 0 = invalid).
pub fn read_depth_png(path: &Path) -> Result<DepthMap> {
    let bytes = read(path)?;
    let img = image::load_from_memory_with_format(&bytes, image::ImageFormat::Png)
        .map_err(|e| Error::parse(path, format!("expected a 16-bit grey KITTI depth PNG: {e}")))?;
    let image::DynamicImage::ImageLuma16(buf) = img else {
        return Err(Error::parse(
            path,
            format!("expected a 16-bit grey KITTI depth PNG, found colour type {:?}", img.color()),
        ));
    };
    let (width, height) = buf.dimensions();
    let data = buf.into_raw().into_iter().map(|v| (v as f64 / DEPTH_PNG_SCALE) as f32).collect();
    Ok(DepthMap { width, height, data })
}

/// Writes velodyne points in KITTI `.bin` format (float32 x, y, z, reflectance, little-endian).
pub fn write_velodyne(path: &Path, points: &[[f32; 4]]) -> Result<()> {
    let bytes: Vec<u8> = points.iter().flatten().flat_map(|v| v.to_le_bytes()).collect();
    write_atomic(path, &bytes)
}

/// Reads a KITTI velodyne `.bin` file.
///
/// # Errors
/// If the file cannot be read or its size is not a multiple of 16 bytes.
pub fn read_velodyne(path: &Path) -> Result<Vec<[f32; 4]>> {
    let bytes = read(path)?;
    if bytes.len() % 16 != 0 {
        return Err(Error::parse(
            path,
            format!(
                "expected a velodyne file of 16-byte points (4 x float32), found {} bytes \
                 ({} left over): the file is truncated or not a velodyne scan",
                bytes.len(),
                bytes.len() % 16
            ),
        ));
    }
    Ok(bytes
        .chunks_exact(16)
        .map(|c| {
            std::array::from_fn(|i| {
                f32::from_le_bytes([c[4 * i], c[4 * i + 1], c[4 * i + 2], c[4 * i + 3]])
            })
        })
        .collect())
}

/// Formats a number like KITTI's calibration files (`2.598400e+02`) but with the shortest
/// mantissa that reads back exactly.
pub fn format_calib_number(x: f64) -> String {
    let s = format!("{:e}", x);
    let (mantissa, exponent) = s.split_once('e').unwrap_or((&s, "0"));
    let exponent: i32 = exponent.parse().unwrap_or(0);
    let mantissa =
        if mantissa.contains('.') { mantissa.to_string() } else { format!("{mantissa}.0") };
    format!("{mantissa}e{}{:02}", if exponent < 0 { '-' } else { '+' }, exponent.abs())
}

/// The largest image side a calibration may give, in pixels (KITTI's is 1242; a larger one
/// is refused before an image or depth map of that size is allocated).
pub const MAX_IMAGE_SIDE: u32 = 8192;

/// One calibration entry: its line number and its numbers (None for text such as
/// `calib_time`).
#[derive(Debug, Clone, PartialEq)]
struct CalibEntry {
    line: usize,
    values: Option<Vec<f64>>,
}

/// A parsed KITTI calibration file (`key: numbers` per line).
#[derive(Debug, Clone, PartialEq)]
pub struct CalibFile {
    path: std::path::PathBuf,
    entries: BTreeMap<String, CalibEntry>,
}

impl CalibFile {
    /// An [`Error::Invalid`] naming this file, the line of `key` and `message`.
    fn out_of_range(&self, key: &str, message: String) -> Error {
        let line = self.entries.get(key).map_or(0, |e| e.line);
        Error::invalid(format!("{} line {line}, key `{key}`", self.path.display()), message)
    }

    /// Reads and parses `path`.
    pub fn read(path: &Path) -> Result<Self> {
        Self::parse(path, &read_text(path)?)
    }

    /// Parses calibration `text` read from `path`.
    pub fn parse(path: &Path, text: &str) -> Result<Self> {
        let mut entries = BTreeMap::new();
        for (i, line) in text.lines().enumerate() {
            if line.trim().is_empty() {
                continue;
            }
            let Some((key, rest)) = line.split_once(':') else {
                return Err(Error::parse(
                    path,
                    format!("line {}: expected `key: values`, found {line:?}", i + 1),
                ));
            };
            let numbers: std::result::Result<Vec<f64>, _> =
                rest.split_whitespace().map(str::parse).collect();
            entries
                .insert(key.trim().to_string(), CalibEntry { line: i + 1, values: numbers.ok() });
        }
        Ok(CalibFile { path: path.to_path_buf(), entries })
    }

    /// The `count` numbers of `key`.
    ///
    /// # Errors
    /// If the key is missing, is not numeric, has a different number of values, or holds a
    /// NaN or an infinity (`str::parse` accepts them; the format has none).
    pub fn get(&self, key: &str, count: usize) -> Result<Vec<f64>> {
        let Some(entry) = self.entries.get(key) else {
            return Err(Error::parse(
                &self.path,
                format!("missing key `{key}` (expected {count} numbers)"),
            ));
        };
        match &entry.values {
            Some(v) if v.len() == count => match v.iter().position(|x| !x.is_finite()) {
                None => Ok(v.clone()),
                Some(k) => Err(Error::parse(
                    &self.path,
                    format!(
                        "line {}: key `{key}`: expected {count} finite numbers, found {} as number {}",
                        entry.line,
                        v[k],
                        k + 1
                    ),
                )),
            },
            Some(v) => Err(Error::parse(
                &self.path,
                format!(
                    "line {}: key `{key}`: expected {count} numbers, found {}",
                    entry.line,
                    v.len()
                ),
            )),
            None => Err(Error::parse(
                &self.path,
                format!("line {}: key `{key}`: expected {count} numbers, found text", entry.line),
            )),
        }
    }
}

/// The two calibration files of a KITTI date folder.
#[derive(Debug, Clone, PartialEq)]
pub struct Calibration {
    /// `calib_cam_to_cam.txt`.
    pub cam_to_cam: CalibFile,
    /// `calib_velo_to_cam.txt`.
    pub velo_to_cam: CalibFile,
}

impl Calibration {
    /// Reads `calib_cam_to_cam.txt` and `calib_velo_to_cam.txt` from a date folder.
    pub fn read(date_dir: &Path) -> Result<Self> {
        Ok(Calibration {
            cam_to_cam: CalibFile::read(&date_dir.join("calib_cam_to_cam.txt"))?,
            velo_to_cam: CalibFile::read(&date_dir.join("calib_velo_to_cam.txt"))?,
        })
    }

    /// The rectified image size `(width, height)` of camera `cam` (`S_rect_0{cam}`).
    ///
    /// # Errors
    /// A missing or malformed key, or a size that is not a whole number of pixels between 1
    /// and [`MAX_IMAGE_SIDE`].
    pub fn image_size(&self, cam: u8) -> Result<(u32, u32)> {
        let key = format!("S_rect_0{cam}");
        let s = self.cam_to_cam.get(&key, 2)?;
        let side = |v: f64| v.round() >= 1.0 && v.round() <= MAX_IMAGE_SIDE as f64;
        if !side(s[0]) || !side(s[1]) {
            return Err(self.cam_to_cam.out_of_range(
                &key,
                format!(
                    "expected an image size of 1 to {MAX_IMAGE_SIDE} pixels a side, found {} x {}",
                    s[0], s[1]
                ),
            ));
        }
        Ok((s[0].round() as u32, s[1].round() as u32))
    }

    /// Checks that camera `cam`'s calibration is physically possible: its image size
    /// ([`Calibration::image_size`]), positive focal lengths `fx = P[0]`, `fy = P[5]`, a
    /// principal point inside the image, `P[10] = 1` (a rectified projection), and the
    /// velodyne-to-camera keys present and finite.
    ///
    /// # Errors
    /// The first value out of range, naming the file, the line and the key.
    pub fn check_camera(&self, cam: u8) -> Result<()> {
        let (width, height) = self.image_size(cam)?;
        let key = format!("P_rect_0{cam}");
        let p = self.cam_to_cam.get(&key, 12)?;
        let problem = if p[0] <= 0.0 || p[5] <= 0.0 {
            Some(format!(
                "expected positive focal lengths fx = P[0], fy = P[5], found {} and {}",
                p[0], p[5]
            ))
        } else if !(0.0..=width as f64).contains(&p[2]) || !(0.0..=height as f64).contains(&p[6]) {
            Some(format!(
                "expected the principal point (P[2], P[6]) inside the {width}x{height} image, found ({}, {})",
                p[2], p[6]
            ))
        } else if p[10] != 1.0 {
            Some(format!("expected P[10] = 1 (a rectified projection), found {}", p[10]))
        } else {
            None
        };
        if let Some(message) = problem {
            return Err(self.cam_to_cam.out_of_range(&key, message));
        }
        self.velo_to_image(cam).map(|_| ())
    }

    /// `P_rect_0{cam} * R_rect_00 * [R | T]_velo_to_cam`, the 3x4 velodyne-to-image matrix.
    pub fn velo_to_image(&self, cam: u8) -> Result<[[f64; 4]; 3]> {
        let p = self.cam_to_cam.get(&format!("P_rect_0{cam}"), 12)?;
        let r_rect = self.cam_to_cam.get("R_rect_00", 9)?;
        let r = self.velo_to_cam.get("R", 9)?;
        let t = self.velo_to_cam.get("T", 3)?;
        let mut rect = [[0.0; 4]; 4];
        let mut velo = [[0.0; 4]; 4];
        for i in 0..3 {
            for j in 0..3 {
                rect[i][j] = r_rect[3 * i + j];
                velo[i][j] = r[3 * i + j];
            }
            velo[i][3] = t[i];
        }
        rect[3][3] = 1.0;
        velo[3][3] = 1.0;
        let mut rv = [[0.0; 4]; 4];
        for i in 0..4 {
            for j in 0..4 {
                rv[i][j] = (0..4).map(|k| rect[i][k] * velo[k][j]).sum();
            }
        }
        let mut out = [[0.0; 4]; 3];
        for i in 0..3 {
            for j in 0..4 {
                out[i][j] = (0..4).map(|k| p[4 * i + k] * rv[k][j]).sum();
            }
        }
        Ok(out)
    }
}

/// Projects velodyne points to a depth map of camera `cam`, as monodepth2's
/// `generate_depth_map(calib_dir, velo_filename, cam, vel_depth=True)`.
///
/// # Formula
/// ```text
/// keep points with x_velo >= 0; (x, y, z) = P_rect R_rect T_velo_to_cam [x_velo, y_velo, z_velo, 1]
/// u = round_half_even(x / z) - 1, v = round_half_even(y / z) - 1   (KITTI's 1-based convention)
/// depth[v, u] = x_velo (the LiDAR forward coordinate), minimum over duplicates; size S_rect
/// ```
/// # Reference
/// reference-semantics.md 7.1; `nianticlabs/monodepth2 kitti_utils.py generate_depth_map`.
/// # Difference
/// None (float64 arithmetic on float32 points, as numpy).
pub fn generate_depth_map(calib: &Calibration, points: &[[f32; 4]], cam: u8) -> Result<DepthMap> {
    let m = calib.velo_to_image(cam)?;
    let (width, height) = calib.image_size(cam)?;
    let mut data = vec![0.0f32; (width * height) as usize];
    for p in points {
        if p[0] < 0.0 {
            continue;
        }
        let q = [p[0] as f64, p[1] as f64, p[2] as f64, 1.0];
        let proj: [f64; 3] = std::array::from_fn(|i| (0..4).map(|k| m[i][k] * q[k]).sum());
        let x = (proj[0] / proj[2]).round_ties_even() - 1.0;
        let y = (proj[1] / proj[2]).round_ties_even() - 1.0;
        if !(x >= 0.0 && y >= 0.0 && x < width as f64 && y < height as f64) {
            continue;
        }
        let index = y as usize * width as usize + x as usize;
        let depth = p[0];
        if data[index] == 0.0 || depth < data[index] {
            data[index] = depth;
        }
    }
    for d in &mut data {
        if *d < 0.0 {
            *d = 0.0;
        }
    }
    Ok(DepthMap { width, height, data })
}
