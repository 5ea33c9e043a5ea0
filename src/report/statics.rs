//! Static-response figure (as the paper's Figure 12): normalised bending `ζ/l` and torsion
//! `θ/α` against `y/l`, one curve per speed. SVG or PNG by file extension.

use crate::statics::StaticResponse;
use plotters::coord::Shift;
use plotters::prelude::*;
use std::path::Path;

/// Draw the spanwise static responses to `path` (`.svg` or `.png`); `span_m` normalises `y`
/// and `ζ`, each response's own `α` normalises its `θ`.
pub fn static_response_plot(path: &Path, title: &str, span_m: f64, responses: &[StaticResponse]) -> Result<(), String> {
    super::plot::ensure_font()?;
    let ext = path.extension().and_then(|e| e.to_str()).unwrap_or("").to_ascii_lowercase();
    match ext.as_str() {
        "svg" => draw(SVGBackend::new(path, (900, 800)).into_drawing_area(), title, span_m, responses),
        "png" => draw(BitMapBackend::new(path, (900, 800)).into_drawing_area(), title, span_m, responses),
        _ => Err(format!("unknown plot format `.{ext}`: use .svg or .png")),
    }
}

fn draw<DB: DrawingBackend>(root: DrawingArea<DB, Shift>, title: &str, span: f64, responses: &[StaticResponse]) -> Result<(), String> {
    let err = |e: DrawingAreaErrorKind<DB::ErrorType>| e.to_string();
    root.fill(&WHITE).map_err(err)?;
    let panels = root.titled(title, ("sans-serif", 22)).map_err(err)?.split_evenly((2, 1));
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
            .margin(12)
            .x_label_area_size(36)
            .y_label_area_size(70)
            .build_cartesian_2d(0.0..1.0, (lo - pad)..(hi + pad))
            .map_err(err)?;
        chart
            .configure_mesh()
            .x_desc("y / l")
            .y_desc(if bending { "bending ζ / l" } else { "torsion θ / α" })
            .draw()
            .map_err(err)?;
        for (k, r) in responses.iter().enumerate() {
            let pts = std::iter::once((0.0, 0.0)).chain((0..r.y_mid.len()).map(|i| (r.y_mid[i] / span, value(r, i))));
            chart
                .draw_series(LineSeries::new(pts, colour(k).stroke_width(2)))
                .map_err(err)?
                .label(format!("{:.1} m/s", r.speed_m_s))
                .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 18, y)], colour(k).stroke_width(2)));
        }
        chart
            .configure_series_labels()
            .position(SeriesLabelPosition::UpperLeft)
            .background_style(WHITE.mix(0.8))
            .border_style(BLACK)
            .draw()
            .map_err(err)?;
    }
    root.present().map_err(err)
}
