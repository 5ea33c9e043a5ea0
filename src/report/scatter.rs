//! `barchain plot`: a sweep dataset re-plotted for reading. Flutter speed against each swept
//! axis (or the one `--x` names) with the points coloured by unstable mode and a legend, or
//! (`--color speed`) two axes against each other coloured by flutter speed with a titled colour
//! bar. Points are translucent and smaller when there are many; past `PNG_PAST_POINTS` the
//! default figure is a PNG.

use std::error::Error as StdError;
use std::path::{Path, PathBuf};

use plotters::coord::Shift;
use plotters::prelude::*;

use super::dataset::PlotData;
use super::style::{category_colour, figure_format, range_of, speed_colour_bar, tick, viridis};
use crate::sweep::SweepError;
use crate::Error;

/// Above this many drawn points the default output is a PNG (an SVG would hold every point).
pub(crate) const PNG_PAST_POINTS: usize = 2_000;

/// What the points are coloured by.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ColourBy {
    /// The label of the mode that goes unstable (`1T`, `2B` …), with a legend.
    Mode,
    /// The flutter speed, with a colour bar; two axes against each other.
    Speed,
}

/// What `barchain plot` is asked for.
#[derive(Debug, Clone)]
pub struct PlotRequest {
    /// The swept field on the horizontal axis (any field of a grouped axis); `None`: every axis.
    pub x: Option<String>,
    /// The colouring.
    pub colour: ColourBy,
    /// The figure (`.svg` or `.png`); `None`: the dataset's stem + `.plot.svg` (`.speed.svg` for
    /// [`ColourBy::Speed`]), `.png` past `PNG_PAST_POINTS`.
    pub out: Option<PathBuf>,
    /// Replace an existing figure.
    pub force: bool,
}

type Drawn = Result<(), Box<dyn StdError>>;

/// Draws the figure `request` asks for of `dataset` and returns its path. Bad input (an unknown
/// field, a figure over an existing file or the dataset) is bad input ([`crate::sweep::refused`], exit 2).
pub fn plot_dataset(dataset: &Path, request: &PlotRequest) -> Result<PathBuf, SweepError> {
    let data = PlotData::read(dataset)?;
    let x = request.x.as_deref().map(|field| data.axis_of(field)).transpose()?;
    let out = match &request.out {
        Some(out) => out.clone(),
        None => {
            let kind = if request.colour == ColourBy::Speed { ".speed" } else { ".plot" };
            let ext = if data.values.len() > PNG_PAST_POINTS { ".png" } else { ".svg" };
            crate::sweep::manifest::with_suffix(&dataset.with_extension(""), &format!("{kind}{ext}"))
        }
    };
    let format = figure_format(&out).map_err(crate::sweep::refused)?;
    let same = matches!((out.canonicalize(), dataset.canonicalize()), (Ok(a), Ok(b)) if a == b);
    if same || (out.exists() && !request.force) {
        let why = if same { "is the dataset" } else { "exists already: pass --force to replace it" };
        return Err(crate::sweep::refused(format!("--out {}: {why}", out.display())));
    }
    let (panels, second) = match (request.colour, x) {
        (ColourBy::Mode, Some(x)) => (vec![x], None),
        (ColourBy::Mode, None) => ((0..data.axes.len()).collect(), None),
        (ColourBy::Speed, x) => {
            let x = x.unwrap_or(0);
            let Some(y) = (0..data.axes.len()).find(|&k| k != x) else {
                return Err(crate::sweep::refused(format!("--color speed plots two swept axes against each other; {} has one", dataset.display())));
            };
            (vec![x], Some(y))
        }
    };
    render(&out, format, &data, &panels, second)?;
    Ok(out)
}

/// The panels of the sweep's summary plot ([`crate::sweep::write_summary_plot`], for all but a
/// two-axis grid): flutter speed by unstable mode against every axis, as an SVG, drawing at
/// most `max_points` rows.
pub fn summary_panels(dataset: &Path, svg: &Path, max_points: usize) -> Result<(), SweepError> {
    let data = PlotData::read_at_most(dataset, max_points)?;
    let panels: Vec<usize> = (0..data.axes.len()).collect();
    render(svg, "svg", &data, &panels, None)
}

/// Draws `panels` of `data` (or the speed map against axis `second`) to `out` as `format`.
fn render(out: &Path, format: &str, data: &PlotData, panels: &[usize], second: Option<usize>) -> Result<(), SweepError> {
    let size = match second {
        Some(_) => (1000, 760),
        None => (1000, 60 + 340 * panels.len() as u32),
    };
    super::plot::ensure_font().map_err(|e| SweepError::Analysis(Error::Output(e)))?;
    let drawn = match format {
        "png" => draw(BitMapBackend::new(out, size).into_drawing_area(), data, panels, second),
        _ => draw(SVGBackend::new(out, size).into_drawing_area(), data, panels, second),
    };
    drawn.map_err(|e| SweepError::Analysis(Error::Output(format!("{}: cannot draw the plot: {e}", out.display()))))
}

fn draw<DB: DrawingBackend>(root: DrawingArea<DB, Shift>, data: &PlotData, panels: &[usize], second: Option<usize>) -> Drawn
where
    DB::ErrorType: 'static,
{
    root.fill(&WHITE)?;
    let title = match second {
        Some(_) => format!("flutter speed — {} — {}", data.model(), data.described()),
        None => format!("flutter speed by unstable mode — {} — {}", data.model(), data.described()),
    };
    let body = root.titled(&title, ("sans-serif", 20))?;
    match second {
        Some(y) => speed_map(&body, data, panels[0], y),
        None => {
            for (area, &axis) in body.split_evenly((panels.len(), 1)).iter().zip(panels) {
                mode_panel(area, data, axis)?;
            }
            Ok(())
        }
    }?;
    root.present()?;
    Ok(())
}

/// Marker radius and opacity for `n` points: large and opaque for a few, small and faint for
/// thousands, so that density shows.
fn marker(n: usize) -> (i32, f64) {
    let radius = if n > PNG_PAST_POINTS { 2 } else { 3 };
    (radius, (20.0 / (n.max(1) as f64).sqrt()).clamp(0.12, 0.85))
}

/// The axis' values, mapped to the plot (logarithm for log axes) and their padded range.
fn axis_range(data: &PlotData, axis: usize) -> (impl Fn(f64) -> f64, (f64, f64)) {
    let log = data.axes[axis].log && data.values.iter().all(|v| v[axis] > 0.0);
    let map = move |v: f64| if log { v.ln() } else { v };
    let (lo, hi) = range_of(data.values.iter().map(|v| map(v[axis])), (0.0, 1.0));
    let pad = 0.03 * (hi - lo);
    (map, (lo - pad, hi + pad))
}

fn unmap(log: bool) -> impl Fn(&f64) -> String {
    move |x: &f64| tick(if log { x.exp() } else { *x })
}

/// Flutter speed against one axis, one colour per unstable mode; designs without flutter drawn
/// as grey crosses along the top edge.
fn mode_panel<DB: DrawingBackend>(area: &DrawingArea<DB, Shift>, data: &PlotData, axis: usize) -> Drawn
where
    DB::ErrorType: 'static,
{
    let speeds = data.manifest.spec.speeds();
    let (lo, hi) = range_of(data.speeds.iter().flatten().copied(), (speeds.from, speeds.to));
    let (y_lo, y_hi) = (lo - 0.04 * (hi - lo), hi + 0.06 * (hi - lo));
    let (map, (x_lo, x_hi)) = axis_range(data, axis);
    let log = data.axes[axis].log && data.values.iter().all(|v| v[axis] > 0.0);
    let mut chart = ChartBuilder::on(area)
        .margin(14)
        .x_label_area_size(48)
        .y_label_area_size(76)
        .build_cartesian_2d(x_lo..x_hi, y_lo..y_hi)?;
    chart
        .configure_mesh()
        .x_desc(data.axes[axis].label())
        .y_desc("flutter speed [m/s]")
        .x_label_formatter(&unmap(log))
        .axis_desc_style(("sans-serif", 16))
        .label_style(("sans-serif", 14))
        .draw()?;
    let (radius, alpha) = marker(data.values.len());
    for (k, label) in data.mode_labels().iter().enumerate() {
        let colour = category_colour(k);
        let points: Vec<(f64, f64)> = (0..data.values.len())
            .filter(|&i| data.modes[i].as_deref() == Some(label.as_str()))
            .filter_map(|i| data.speeds[i].map(|s| (map(data.values[i][axis]), s)))
            .collect();
        let count = points.len();
        chart
            .draw_series(points.into_iter().map(|p| Circle::new(p, radius, colour.mix(alpha).filled())))?
            .label(format!("{label} ({count})"))
            .legend(move |(x, y)| Circle::new((x + 8, y), 5, colour.filled()));
    }
    let stable: Vec<f64> = (0..data.values.len()).filter(|&i| data.speeds[i].is_none()).map(|i| map(data.values[i][axis])).collect();
    if !stable.is_empty() {
        let count = stable.len();
        let grey = RGBColor(150, 150, 150);
        chart
            .draw_series(stable.into_iter().map(|x| Cross::new((x, y_hi - 0.02 * (y_hi - y_lo)), 3, grey.mix(alpha.max(0.3)))))?
            .label(format!("no flutter up to {} m/s ({count}; top edge)", speeds.to))
            .legend(move |(x, y)| Cross::new((x + 8, y), 4, grey));
    }
    chart
        .configure_series_labels()
        .position(SeriesLabelPosition::UpperRight)
        .label_font(("sans-serif", 14))
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK)
        .draw()?;
    Ok(())
}

/// Axis `x` against axis `y`, each design coloured by its flutter speed (grey: no flutter), with
/// a titled colour bar.
fn speed_map<DB: DrawingBackend>(area: &DrawingArea<DB, Shift>, data: &PlotData, x: usize, y: usize) -> Drawn
where
    DB::ErrorType: 'static,
{
    let speeds = data.manifest.spec.speeds();
    let (lo, hi) = range_of(data.speeds.iter().flatten().copied(), (speeds.from, speeds.to));
    let (map_x, (x_lo, x_hi)) = axis_range(data, x);
    let (map_y, (y_lo, y_hi)) = axis_range(data, y);
    let log = |k: usize| data.axes[k].log && data.values.iter().all(|v| v[k] > 0.0);
    let (plot, bar) = area.split_horizontally(850);
    let mut chart = ChartBuilder::on(&plot)
        .margin(14)
        .x_label_area_size(48)
        .y_label_area_size(86)
        .build_cartesian_2d(x_lo..x_hi, y_lo..y_hi)?;
    chart
        .configure_mesh()
        .x_desc(data.axes[x].label())
        .y_desc(data.axes[y].label())
        .x_label_formatter(&unmap(log(x)))
        .y_label_formatter(&unmap(log(y)))
        .axis_desc_style(("sans-serif", 16))
        .label_style(("sans-serif", 14))
        .draw()?;
    let (radius, alpha) = marker(data.values.len());
    let grey = RGBColor(170, 170, 170);
    let point = |i: usize| (map_x(data.values[i][x]), map_y(data.values[i][y]));
    let stable: Vec<usize> = (0..data.values.len()).filter(|&i| data.speeds[i].is_none()).collect();
    if !stable.is_empty() {
        chart
            .draw_series(stable.iter().map(|&i| Circle::new(point(i), radius, grey.mix(alpha).filled())))?
            .label(format!("no flutter up to {} m/s ({})", speeds.to, stable.len()))
            .legend(move |(x, y)| Circle::new((x + 8, y), 5, grey.filled()));
        chart
            .configure_series_labels()
            .label_font(("sans-serif", 14))
            .background_style(WHITE.mix(0.85))
            .border_style(BLACK)
            .draw()?;
    }
    chart.draw_series((0..data.values.len()).filter_map(|i| {
        data.speeds[i].map(|s| Circle::new(point(i), radius, viridis((s - lo) / (hi - lo)).mix(alpha.max(0.5)).filled()))
    }))?;
    speed_colour_bar(&bar, lo, hi, 14)
}
