//! The report's figures, drawn with plotters into an RGB buffer and encoded as PNG by the
//! `image` crate (best compression, adaptive filters: the figures are committed).
//!
//! Text is rasterised by ab_glyph from DejaVu Sans, which the `dejavu` crate embeds: a figure
//! needs no font from the system, and its bytes depend only on the records it is drawn from
//! (a test draws each twice and from a copy of the records). Every figure has a title, axis
//! descriptions, row names and a legend.
//!
//! | figure | module | file |
//! |---|---|---|
//! | scale ratios per row (the paper's Fig. 4) | [`scale_ratios`] | `docs/scale_ratios_<group>.png` |
//! | loss curves, one panel per row | [`loss_curves`] | `docs/loss_curves_<group>_table<N>.png` |
//! | the paper's ablations, paper vs ours | [`ablations`] | `docs/ablations_<group>.png` |
//! | the pre-registered comparisons over seeds, with intervals | [`forest`] | `docs/forest_<group>.png` |

pub mod ablations;
pub mod forest;
pub mod loss_curves;
pub mod scale_ratios;

use plotters::coord::Shift;
use plotters::prelude::*;

use crate::error::{Error, Result};

/// The font family every figure uses (registered once, from the embedded DejaVu Sans).
pub const FONT: &str = "sans-serif";

fn register_font() {
    static ONCE: std::sync::Once = std::sync::Once::new();
    ONCE.call_once(|| {
        if plotters::style::register_font(FONT, FontStyle::Normal, dejavu::sans::regular()).is_err()
        {
            unreachable!("the embedded DejaVu Sans is a valid TrueType font");
        }
    });
}

/// A figure of `width` x `height` pixels on a white background, drawn by `draw`, as PNG
/// bytes. `name` is used in the error message.
///
/// # Errors
/// If drawing fails (plotters' message, with `name`), or PNG encoding.
pub fn png<E: std::fmt::Display>(
    name: &str,
    (width, height): (u32, u32),
    draw: impl FnOnce(&DrawingArea<BitMapBackend<'_>, Shift>) -> std::result::Result<(), E>,
) -> Result<Vec<u8>> {
    register_font();
    let mut buffer = vec![255u8; width as usize * height as usize * 3];
    {
        let root = BitMapBackend::with_buffer(&mut buffer, (width, height)).into_drawing_area();
        draw(&root).map_err(|e| Error::invalid(name, format!("drawing the figure failed: {e}")))?;
        root.present()
            .map_err(|e| Error::invalid(name, format!("drawing the figure failed: {e}")))?;
    }
    let mut out = Vec::new();
    let encoder = image::codecs::png::PngEncoder::new_with_quality(
        &mut out,
        image::codecs::png::CompressionType::Best,
        image::codecs::png::FilterType::Adaptive,
    );
    image::ImageEncoder::write_image(
        encoder,
        &buffer,
        width,
        height,
        image::ExtendedColorType::Rgb8,
    )
    .map_err(|e| Error::invalid(name, format!("encoding the figure as PNG failed: {e}")))?;
    Ok(out)
}

/// Our colour (blue) and the paper's (red), in every figure.
pub const OURS: RGBColor = RGBColor(31, 90, 180);
/// See [`OURS`].
pub const PAPER: RGBColor = RGBColor(200, 40, 40);

/// The chart of a figure with one row per entry, top to bottom, on a signed x axis.
pub(crate) type RowChart<'a, 'b> = ChartContext<
    'a,
    BitMapBackend<'b>,
    Cartesian2d<
        plotters::coord::types::RangedCoordf64,
        plotters::coord::ranged1d::SegmentedCoord<plotters::coord::types::RangedCoordi32>,
    >,
>;

/// A drawing error of a bitmap figure.
pub(crate) type DrawError<'b> =
    DrawingAreaErrorKind<<BitMapBackend<'b> as DrawingBackend>::ErrorType>;

/// The ablation and forest figures' chart: `labels` top to bottom in a label area of
/// `label_width` pixels (row `i` at `SegmentValue::CenterOf(n - 1 - i)`), then `legend_rows`
/// empty rows above them that hold the legend ([`legend`] at the upper right) clear of the
/// data; x from `-extent` to `extent` described by `x_desc`, no grid.
pub(crate) fn row_chart<'a, 'b>(
    root: &'a DrawingArea<BitMapBackend<'b>, Shift>,
    title: &str,
    (extent, x_desc): (f64, &str),
    labels: &[String],
    (label_width, legend_rows): (u32, i32),
) -> std::result::Result<RowChart<'a, 'b>, DrawError<'b>> {
    let n = labels.len() as i32;
    // A segmented integer range is inclusive: 0..=n - 1 + legend_rows.
    let mut chart = ChartBuilder::on(root)
        .caption(title, (FONT, 18))
        .margin(12)
        .x_label_area_size(48)
        .y_label_area_size(label_width)
        .build_cartesian_2d(-extent..extent, (0..n - 1 + legend_rows).into_segmented())?;
    chart
        .configure_mesh()
        .disable_y_mesh()
        .y_labels((n + legend_rows) as usize)
        .y_label_formatter(&|v| match v {
            SegmentValue::CenterOf(y) | SegmentValue::Exact(y) if *y < n => {
                labels.get((n - 1 - y) as usize).cloned().unwrap_or_default()
            }
            SegmentValue::CenterOf(_) | SegmentValue::Exact(_) => String::new(),
            SegmentValue::Last => String::new(),
        })
        .light_line_style(TRANSPARENT)
        .x_desc(x_desc)
        .label_style((FONT, 12))
        .axis_desc_style((FONT, 14))
        .draw()?;
    Ok(chart)
}

/// The legend every figure draws: the series' labels in a framed box at `position`.
pub(crate) fn legend<'a, DB: DrawingBackend + 'a, X: Ranged, Y: Ranged>(
    chart: &mut ChartContext<'a, DB, Cartesian2d<X, Y>>,
    position: SeriesLabelPosition,
) -> std::result::Result<(), DrawingAreaErrorKind<DB::ErrorType>> {
    chart
        .configure_series_labels()
        .label_font((FONT, 13))
        .background_style(WHITE.mix(0.9))
        .border_style(BLACK)
        .position(position)
        .draw()
}
