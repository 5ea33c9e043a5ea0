//! What the figures share: colour maps, tick labels, and the choice of SVG or PNG by extension.

use plotters::coord::types::RangedCoordf64;
use plotters::coord::Shift;
use plotters::prelude::*;

/// Ten distinguishable colours (matplotlib's `tab10`), for categories such as unstable modes.
pub(crate) const CATEGORY_COLOURS: [RGBColor; 10] = [
    RGBColor(31, 119, 180),
    RGBColor(255, 127, 14),
    RGBColor(44, 160, 44),
    RGBColor(214, 39, 40),
    RGBColor(148, 103, 189),
    RGBColor(140, 86, 75),
    RGBColor(227, 119, 194),
    RGBColor(127, 127, 127),
    RGBColor(188, 189, 34),
    RGBColor(23, 190, 207),
];

/// The colour of category `k` (repeating past ten).
pub(crate) fn category_colour(k: usize) -> RGBColor {
    CATEGORY_COLOURS[k % CATEGORY_COLOURS.len()]
}

/// The viridis colour map at `t ∈ [0, 1]` (five-stop linear interpolation).
pub(crate) fn viridis(t: f64) -> RGBColor {
    const STOPS: [(f64, f64, f64); 5] = [
        (68.0, 1.0, 84.0),
        (59.0, 82.0, 139.0),
        (33.0, 145.0, 140.0),
        (94.0, 201.0, 98.0),
        (253.0, 231.0, 37.0),
    ];
    let t = if t.is_finite() { t.clamp(0.0, 1.0) } else { 0.0 };
    let position = t * (STOPS.len() - 1) as f64;
    let k = (position.floor() as usize).min(STOPS.len() - 2);
    let f = position - k as f64;
    let mix = |a: f64, b: f64| (a + f * (b - a)).round() as u8;
    let (a, b) = (STOPS[k], STOPS[k + 1]);
    RGBColor(mix(a.0, b.0), mix(a.1, b.1), mix(a.2, b.2))
}

/// A short tick label: four significant figures, exponent form for very large or small values.
pub(crate) fn tick(v: f64) -> String {
    if v != 0.0 && !(1e-3..1e5).contains(&v.abs()) {
        format!("{v:.3e}")
    } else {
        let text = format!("{v:.4}");
        text.trim_end_matches('0').trim_end_matches('.').to_string()
    }
}

/// The figure format of `path` by its extension: `svg` or `png`, else an error naming both.
pub(crate) fn figure_format(path: &std::path::Path) -> Result<&'static str, String> {
    let ext = path.extension().and_then(|e| e.to_str()).unwrap_or("").to_ascii_lowercase();
    match ext.as_str() {
        "svg" => Ok("svg"),
        "png" => Ok("png"),
        _ => Err(format!("{}: unknown figure format `.{ext}`: use .svg or .png", path.display())),
    }
}

/// `(lo, hi)` of the finite `values`, widened to a unit interval around a single value, or
/// `fallback` when there is none.
pub(crate) fn range_of(values: impl IntoIterator<Item = f64>, fallback: (f64, f64)) -> (f64, f64) {
    let (lo, hi) = values
        .into_iter()
        .filter(|v| v.is_finite())
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), v| (lo.min(v), hi.max(v)));
    match (lo.is_finite(), hi > lo) {
        (true, true) => (lo, hi),
        (true, false) => (lo - 0.5 * lo.abs().max(1.0), lo + 0.5 * lo.abs().max(1.0)),
        _ => fallback,
    }
}

/// A figure that draws itself on any plotters backend, its sizes multiplied by `scale`.
pub(crate) trait Figure {
    /// Draws on `root`; every length (fonts, margins, strokes) is multiplied by `scale`.
    fn draw<DB: DrawingBackend>(&self, root: DrawingArea<DB, Shift>, scale: u32) -> Result<(), String>;
}

/// Backend pixels per figure pixel of an SVG: plotters rounds coordinates to whole backend
/// pixels, so a slowly varying curve drawn at 1× is visibly stepped; at 4× the steps are a
/// quarter pixel, and the file keeps its nominal size (the viewBox carries the finer grid).
pub(crate) const SVG_SCALE: u32 = 4;
/// Backend pixels per figure pixel of a PNG (a PNG at twice the nominal size).
pub(crate) const PNG_SCALE: u32 = 2;

/// Writes `figure` of nominal `size` to `path`, SVG or PNG by extension, at full resolution.
pub(crate) fn write_figure(path: &std::path::Path, size: (u32, u32), figure: &impl Figure) -> Result<(), String> {
    match figure_format(path)? {
        "svg" => {
            let fine = (size.0 * SVG_SCALE, size.1 * SVG_SCALE);
            let mut text = String::new();
            figure.draw(SVGBackend::with_string(&mut text, fine).into_drawing_area(), SVG_SCALE)?;
            let nominal = text.replacen(
                &format!("width=\"{}\" height=\"{}\"", fine.0, fine.1),
                &format!("width=\"{}\" height=\"{}\"", size.0, size.1),
                1,
            );
            std::fs::write(path, nominal).map_err(|e| format!("{}: cannot write: {e}", path.display()))
        }
        _ => {
            let fine = (size.0 * PNG_SCALE, size.1 * PNG_SCALE);
            figure.draw(BitMapBackend::new(path, fine).into_drawing_area(), PNG_SCALE)
        }
    }
}

/// A chart of the line figures: f64 on both axes.
pub(crate) type LineChart<'a, DB> = ChartContext<'a, DB, Cartesian2d<RangedCoordf64, RangedCoordf64>>;

/// The mesh of a line figure drawn at `k` times its size: axis descriptions, labels, grid.
pub(crate) fn line_mesh<'a, DB: DrawingBackend + 'a>(chart: &mut LineChart<'a, DB>, x_desc: &str, y_desc: &str, k: u32) -> Result<(), String> {
    chart
        .configure_mesh()
        .x_desc(x_desc)
        .y_desc(y_desc)
        .label_style(("sans-serif", 13 * k))
        .axis_desc_style(("sans-serif", 15 * k))
        .bold_line_style(BLACK.mix(0.15).stroke_width(k))
        .light_line_style(BLACK.mix(0.05).stroke_width(k))
        .axis_style(BLACK.stroke_width(k))
        .draw()
        .map_err(|e| e.to_string())
}

/// The legend of a line figure drawn at `k` times its size.
pub(crate) fn line_legend<'a, DB: DrawingBackend + 'a>(chart: &mut LineChart<'a, DB>, position: SeriesLabelPosition, k: u32) -> Result<(), String> {
    chart
        .configure_series_labels()
        .position(position)
        .label_font(("sans-serif", 13 * k))
        .legend_area_size((24 * k) as i32)
        .background_style(WHITE.mix(0.8))
        .border_style(BLACK.stroke_width(k))
        .draw()
        .map_err(|e| e.to_string())
}

/// A vertical viridis bar from `lo` to `hi` m/s on `area`, titled with the quantity and unit.
pub(crate) fn speed_colour_bar<DB: DrawingBackend>(area: &DrawingArea<DB, Shift>, lo: f64, hi: f64, font: u32) -> Result<(), Box<dyn std::error::Error>>
where
    DB::ErrorType: 'static,
{
    let mut scale = ChartBuilder::on(area)
        .caption("flutter speed [m/s]", ("sans-serif", font + 1))
        .margin_top(14)
        .margin_bottom(62)
        .margin_right(8)
        .y_label_area_size(64)
        .build_cartesian_2d(0.0..1.0, lo..hi)?;
    scale
        .configure_mesh()
        .disable_mesh()
        .disable_x_axis()
        .y_labels(8)
        .label_style(("sans-serif", font))
        .y_label_formatter(&|v: &f64| tick(*v))
        .draw()?;
    const STEPS: usize = 64;
    let step = (hi - lo) / STEPS as f64;
    scale.draw_series((0..STEPS).map(|k| {
        let s = lo + k as f64 * step;
        Rectangle::new([(0.0, s), (1.0, s + step)], viridis((k as f64 + 0.5) / STEPS as f64).filled())
    }))?;
    Ok(())
}
