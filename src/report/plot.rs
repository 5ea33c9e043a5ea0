//! Root-locus figure (as the paper's Figures 4–11): real part and frequency against speed, one
//! colour per mode, flutter crossings and divergence marked and in the legend. SVG or PNG by
//! file extension, drawn at full resolution (`write_figure`).

use super::style::{line_legend, line_mesh, write_figure, Figure};
use crate::flutter::{CrossingKind, Stability};
use plotters::coord::Shift;
use plotters::prelude::*;
use std::path::Path;

/// Where a TrueType font for the figures' text is looked for (first found wins);
/// `BARCHAIN_FONT` overrides.
const FONT_CANDIDATES: [&str; 4] = [
    "/usr/share/fonts/truetype/dejavu/DejaVuSans.ttf",
    "/usr/share/fonts/TTF/DejaVuSans.ttf",
    "/usr/share/fonts/dejavu/DejaVuSans.ttf",
    "/System/Library/Fonts/Supplemental/Arial.ttf",
];

/// Register a system TrueType font as "sans-serif" once per process (plotters draws text with
/// ab_glyph and ships no font of its own).
pub(crate) fn ensure_font() -> Result<(), String> {
    static REGISTERED: std::sync::OnceLock<Result<(), String>> = std::sync::OnceLock::new();
    REGISTERED
        .get_or_init(|| {
            let from_env = std::env::var("BARCHAIN_FONT").ok();
            let candidates = from_env.iter().map(String::as_str).chain(FONT_CANDIDATES);
            for path in candidates {
                if let Ok(bytes) = std::fs::read(path) {
                    let bytes: &'static [u8] = Box::leak(bytes.into_boxed_slice());
                    if plotters::style::register_font("sans-serif", FontStyle::Normal, bytes).is_ok() {
                        return Ok(());
                    }
                }
                if from_env.as_deref() == Some(path) {
                    eprintln!("warning: BARCHAIN_FONT={path} is not a readable TrueType font; looking for a system font instead");
                }
            }
            Err("figures need a TrueType font for their text: install fonts-dejavu-core or set BARCHAIN_FONT=/path/to/font.ttf".into())
        })
        .clone()
}

/// Draw the root locus of `result` to `path` (`.svg` or `.png`) at full resolution
/// (`write_figure`); `title` should name the case, the aero model, the flow and the method.
pub fn root_locus(path: &Path, title: &str, result: &Stability) -> Result<(), String> {
    ensure_font()?;
    write_figure(path, (900, 800), &RootLocus { title, result })
}

/// The root-locus figure: two panels (real part, frequency) with a legend of the modes and of
/// the flutter onset, offset and divergence lines.
struct RootLocus<'a> {
    title: &'a str,
    result: &'a Stability,
}

impl Figure for RootLocus<'_> {
    fn draw<DB: DrawingBackend>(&self, root: DrawingArea<DB, Shift>, k: u32) -> Result<(), String> {
        let (title, result) = (self.title, self.result);
        let err = |e: DrawingAreaErrorKind<DB::ErrorType>| e.to_string();
        let px = |v: u32| (v * k) as i32;
        root.fill(&WHITE).map_err(err)?;
        let mut modes: Vec<&str> = Vec::new();
        for p in &result.locus {
            if !modes.contains(&p.mode.as_str()) {
                modes.push(&p.mode);
            }
        }
        let speeds = || result.locus.iter().map(|p| p.speed_m_s);
        let (u_min, u_max) = (speeds().fold(f64::INFINITY, f64::min), speeds().fold(f64::NEG_INFINITY, f64::max));
        let reals = || result.locus.iter().map(|p| p.real);
        let (r_min, r_max) = (reals().fold(0.0, f64::min), reals().fold(0.0, f64::max));
        let f_max = result.locus.iter().map(|p| p.frequency_hz).fold(1.0, f64::max);
        let (u_min, u_max) = if u_min < u_max { (u_min, u_max) } else { (0.0, 1.0) };
        let pad = 0.05 * (r_max - r_min).max(1e-9);
        let font = |size: u32| ("sans-serif", size * k);
        let panels = root.titled(title, font(20)).map_err(err)?.split_evenly((2, 1));
        let colour = |i: usize| Palette99::pick(i).to_rgba();
        let lines = [
            (CrossingKind::Onset, "flutter onset", RED.stroke_width(k)),
            (CrossingKind::Offset, "flutter offset", BLUE.stroke_width(k)),
        ];
        for (panel, real_part) in panels.iter().zip([true, false]) {
            let (y_lo, y_hi) = if real_part { (r_min - pad, r_max + pad) } else { (0.0, 1.05 * f_max) };
            let mut chart = ChartBuilder::on(panel)
                .margin(px(12))
                .x_label_area_size(px(40))
                .y_label_area_size(px(64))
                .build_cartesian_2d(u_min..u_max, y_lo..y_hi)
                .map_err(err)?;
            line_mesh(&mut chart, "speed U [m/s]", if real_part { "Re s [1/s]" } else { "frequency [Hz]" }, k)?;
            for (i, mode) in modes.iter().enumerate() {
                let pts = result.locus.iter().filter(|p| p.mode == *mode).map(|p| (p.speed_m_s, if real_part { p.real } else { p.frequency_hz }));
                chart
                    .draw_series(LineSeries::new(pts, colour(i).stroke_width(2 * k)))
                    .map_err(err)?
                    .label(mode.to_string())
                    .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + px(18), y)], colour(i).stroke_width(2 * k)));
            }
            let vertical = |u: f64, style: ShapeStyle| PathElement::new(vec![(u, y_lo), (u, y_hi)], style);
            for (kind, name, style) in lines {
                let at: Vec<f64> = result.crossings.iter().filter(|c| c.kind == kind).map(|c| c.speed_m_s).collect();
                if !at.is_empty() {
                    chart
                        .draw_series(at.iter().map(|&u| vertical(u, style)))
                        .map_err(err)?
                        .label(name)
                        .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + px(18), y)], style));
                }
            }
            if let Some(u) = result.divergence_m_s.filter(|u| *u <= u_max) {
                let style = BLACK.stroke_width(2 * k);
                chart
                    .draw_series(std::iter::once(vertical(u, style)))
                    .map_err(err)?
                    .label("divergence")
                    .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + px(18), y)], style));
            }
            if real_part {
                chart.draw_series(std::iter::once(PathElement::new(vec![(u_min, 0.0), (u_max, 0.0)], BLACK.mix(0.4).stroke_width(k)))).map_err(err)?;
            }
            line_legend(&mut chart, SeriesLabelPosition::MiddleRight, k)?;
        }
        root.present().map_err(err)
    }
}
