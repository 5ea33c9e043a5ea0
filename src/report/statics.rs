//! Static-response figure (as the paper's Figure 12): normalised bending `ζ/l` and torsion
//! `θ/α` against `y/l`, one curve per speed. SVG or PNG by file extension, at full resolution.

use crate::statics::StaticResponse;
use crate::report::style::{line_legend, line_mesh, write_figure, Figure};
use plotters::coord::Shift;
use plotters::prelude::*;
use std::path::Path;

/// Draw the spanwise static responses to `path` (`.svg` or `.png`, at full resolution); `span_m`
/// normalises `y` and `ζ`, each response's own `α` normalises its `θ`.
pub fn static_response_plot(path: &Path, title: &str, span_m: f64, responses: &[StaticResponse]) -> Result<(), String> {
    super::plot::ensure_font()?;
    write_figure(path, (900, 800), &StaticFigure { title, span: span_m, responses })
}

struct StaticFigure<'a> {
    title: &'a str,
    span: f64,
    responses: &'a [StaticResponse],
}

impl Figure for StaticFigure<'_> {
    fn draw<DB: DrawingBackend>(&self, root: DrawingArea<DB, Shift>, k: u32) -> Result<(), String> {
        let (title, span, responses) = (self.title, self.span, self.responses);
        let err = |e: DrawingAreaErrorKind<DB::ErrorType>| e.to_string();
        let px = |v: u32| (v * k) as i32;
        let font = |size: u32| ("sans-serif", size * k);
        root.fill(&WHITE).map_err(err)?;
        let panels = root.titled(title, font(20)).map_err(err)?.split_evenly((2, 1));
        let colour = |i: usize| Palette99::pick(i).to_rgba();
        for (panel, bending) in panels.iter().zip([true, false]) {
            let value = |r: &StaticResponse, i: usize| {
                if bending {
                    r.midpoint_deflection[i] / span
                } else if r.alpha_rad != 0.0 {
                    r.torsion[i] / r.alpha_rad
                } else {
                    0.0
                }
            };
            // Curves start at the clamped root (0, 0).
            let all = responses.iter().flat_map(|r| (0..r.y_mid.len()).map(move |i| value(r, i)));
            let (lo, hi) = all.fold((0.0f64, 0.0f64), |(a, b), v| (a.min(v), b.max(v)));
            let pad = 0.05 * (hi - lo).max(1e-12);
            let mut chart = ChartBuilder::on(panel)
                .margin(px(12))
                .x_label_area_size(px(40))
                .y_label_area_size(px(70))
                .build_cartesian_2d(0.0..1.0, (lo - pad)..(hi + pad))
                .map_err(err)?;
            line_mesh(&mut chart, "y / l", if bending { "bending ζ / l" } else { "torsion θ / α" }, k)?;
            for (j, r) in responses.iter().enumerate() {
                let pts = std::iter::once((0.0, 0.0)).chain((0..r.y_mid.len()).map(|i| (r.y_mid[i] / span, value(r, i))));
                chart
                    .draw_series(LineSeries::new(pts, colour(j).stroke_width(2 * k)))
                    .map_err(err)?
                    .label(format!("{:.1} m/s", r.speed_m_s))
                    .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + px(18), y)], colour(j).stroke_width(2 * k)));
            }
            line_legend(&mut chart, SeriesLabelPosition::UpperLeft, k)?;
        }
        root.present().map_err(err)
    }
}
