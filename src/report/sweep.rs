//! The summary plot of a sweep dataset (CSV or Parquet; SVG): a heat map of the flutter speed over a two-axis
//! grid, otherwise the flutter speed against each axis, one panel per axis, coloured by unstable
//! mode ([`crate::report::scatter::summary_panels`]).

use std::error::Error;
use std::path::{Path, PathBuf};

use plotters::prelude::*;

use crate::report::style::{speed_colour_bar, tick, viridis};
use crate::sweep::dataset::{plot_path, Table};
use crate::sweep::designs::grid_position;
use crate::sweep::spec::{Sampling, SweepSpec};
use crate::sweep::SweepError;

/// Most rows a summary plot draws: past it every k-th row is drawn (and the caption says so),
/// which keeps the figure legible and its memory bounded whatever the design count.
pub(crate) const MAX_PLOTTED_ROWS: usize = 5_000;

/// The flutter speeds of a dataset, with each design's value on every axis (its first field).
struct Points {
    /// `(design, value on each axis, flutter speed)` per drawn row.
    rows: Vec<(usize, Vec<f64>, Option<f64>)>,
    /// Rows of the dataset (`rows` holds every `stride`-th of them).
    total: usize,
    /// One row in `stride` is drawn.
    stride: usize,
}

impl Points {
    fn read(dataset: &Path, spec: &SweepSpec) -> Result<Points, SweepError> {
        let fail = |message: String| SweepError::Dataset {
            path: dataset.to_path_buf(),
            message,
        };
        let total = Table::open(dataset)?.rows.count();
        let stride = total.div_ceil(MAX_PLOTTED_ROWS).max(1);
        let table = Table::open(dataset)?;
        let column = |name: &str| table.column(dataset, name);
        let design_column = column("design")?;
        let speed_column = column("flutter_speed_m_s")?;
        let axis_columns = spec
            .axes()
            .iter()
            .map(|axis| column(axis.fields.first().map_or("", String::as_str)))
            .collect::<Result<Vec<_>, _>>()?;
        let mut rows = Vec::new();
        for (line, record) in table.rows.enumerate().step_by(stride) {
            let record = record?;
            let cell = |k: usize| record.get(k).map_or("", String::as_str);
            let bad = |k: usize| fail(format!("row {}: {:?} is not a number", line + 1, cell(k)));
            let design = cell(design_column)
                .parse::<usize>()
                .map_err(|_| bad(design_column))?;
            let values = axis_columns
                .iter()
                .map(|&k| cell(k).parse::<f64>().map_err(|_| bad(k)))
                .collect::<Result<Vec<_>, _>>()?;
            let speed = match cell(speed_column) {
                "" => None,
                text => Some(text.parse::<f64>().map_err(|_| bad(speed_column))?),
            };
            rows.push((design, values, speed));
        }
        Ok(Points { rows, total, stride })
    }

    /// What the caption says of the rows drawn: `N designs`, or `M drawn, one in k of N designs`.
    fn described(&self) -> String {
        match self.stride {
            1 => format!("{} designs", self.total),
            k => format!("{} drawn, one in {k} of {} designs", self.rows.len(), self.total),
        }
    }

    fn speed_range(&self, spec: &SweepSpec) -> (f64, f64) {
        let speeds = self.rows.iter().filter_map(|r| r.2);
        let (lo, hi) = speeds.fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), s| {
            (lo.min(s), hi.max(s))
        });
        match (lo.is_finite(), hi > lo) {
            (true, true) => (lo, hi),
            (true, false) => (lo - 1.0, lo + 1.0),
            _ => (spec.speeds().from, spec.speeds().to),
        }
    }
}

/// Draws the summary plot of `dataset` (a CSV written for `spec`) to [`plot_path`] of it (the
/// dataset path with the extension `.svg`, never the dataset itself), and returns that path.
pub fn write_summary_plot(dataset: &Path, spec: &SweepSpec) -> Result<PathBuf, SweepError> {
    let svg = plot_path(dataset);
    super::plot::ensure_font().map_err(|message| SweepError::Plot {
        path: svg.clone(),
        message,
    })?;
    let (Sampling::Grid, [first, second]) = (spec.sampling(), spec.axes()) else {
        // Everything but a two-axis grid: flutter speed by unstable mode against each axis.
        crate::report::scatter::summary_panels(dataset, &svg, MAX_PLOTTED_ROWS).map_err(|e| match e {
            SweepError::Analysis(other) => SweepError::Plot { path: svg.clone(), message: other.to_string() },
            e => e,
        })?;
        return Ok(svg);
    };
    let points = Points::read(dataset, spec)?;
    let counts = [first.grid_count().unwrap_or(1), second.grid_count().unwrap_or(1)];
    heat_map(&svg, spec, &points, counts).map_err(|e| SweepError::Plot {
        path: svg.clone(),
        message: e.to_string(),
    })?;
    Ok(svg)
}

type Drawn = Result<(), Box<dyn Error>>;

/// Flutter speed over a two-axis grid: one cell per design, grey where there is no flutter,
/// with a colour bar.
fn heat_map(svg: &Path, spec: &SweepSpec, points: &Points, counts: [usize; 2]) -> Drawn {
    let (lo, hi) = points.speed_range(spec);
    let mut ticks = [vec![f64::NAN; counts[0]], vec![f64::NAN; counts[1]]];
    let mut cells = Vec::with_capacity(points.rows.len());
    for (design, values, speed) in &points.rows {
        let position = grid_position(*design, &counts);
        for axis in 0..2 {
            if let Some(tick) = ticks[axis].get_mut(position[axis]) {
                *tick = values[axis];
            }
        }
        let colour = speed.map_or(RGBColor(200, 200, 200), |s| viridis((s - lo) / (hi - lo)));
        let (x, y) = (position[0] as f64, position[1] as f64);
        cells.push(Rectangle::new(
            [(x - 0.5, y - 0.5), (x + 0.5, y + 0.5)],
            colour.filled(),
        ));
    }
    let root = SVGBackend::new(svg, (900, 700)).into_drawing_area();
    root.fill(&WHITE)?;
    let (main, bar) = root.split_horizontally(780);
    let axes = spec.axes();
    let mut chart = ChartBuilder::on(&main)
        .caption(
            format!("flutter speed, m/s (grey: no flutter in the speed range; {})", points.described()),
            ("sans-serif", 18),
        )
        .margin(12)
        .x_label_area_size(50)
        .y_label_area_size(80)
        .build_cartesian_2d(-0.5..counts[0] as f64 - 0.5, -0.5..counts[1] as f64 - 0.5)?;
    let label_x = |x: &f64| grid_tick(*x, &ticks[0]);
    let label_y = |y: &f64| grid_tick(*y, &ticks[1]);
    chart
        .configure_mesh()
        .disable_mesh()
        .x_desc(axes[0].label())
        .y_desc(axes[1].label())
        .x_labels(counts[0].min(12))
        .y_labels(counts[1].min(12))
        .x_label_formatter(&label_x)
        .y_label_formatter(&label_y)
        .draw()?;
    chart.draw_series(cells)?;
    speed_colour_bar(&bar, lo, hi, 13)?;
    root.present()?;
    Ok(())
}

/// The axis value at a grid tick (cell centres sit at whole numbers), blank elsewhere.
fn grid_tick(x: f64, values: &[f64]) -> String {
    let k = x.round();
    match values.get(k as usize) {
        Some(&v) if (x - k).abs() < 1e-6 && k >= 0.0 && v.is_finite() => tick(v),
        _ => String::new(),
    }
}
