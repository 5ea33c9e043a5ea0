//! Reports: human tables and the JSON objects of the CLI contract.

pub mod dataset;
pub mod plot;
pub mod statics;
pub mod sweep;
pub mod scatter;
pub(crate) mod style;

use crate::structure::ModeInfo;
use serde::Serialize;

/// The `barchain modes --json` object.
#[derive(Debug, Serialize)]
pub struct ModesReport<'a> {
    /// Case name.
    pub case: &'a str,
    /// Bar-chain segments `n`.
    pub segments: usize,
    /// The retained modes.
    pub modes: &'a [ModeInfo],
    /// barchain version.
    pub version: &'static str,
}

/// A fixed-width table of modes: index, label, frequency, bending fraction.
pub fn modes_table(modes: &[ModeInfo]) -> String {
    let mut out = format!("{:>5}  {:<5}  {:>12}  {:>16}\n", "mode", "label", "frequency Hz", "bending fraction");
    for m in modes {
        out += &format!("{:>5}  {:<5}  {:>12.4}  {:>16.4}\n", m.index, m.label, m.frequency_hz, m.bending_fraction);
    }
    out
}

use crate::flutter::{Crossing, LocusPoint, Stability};

/// `{"speed_m_s"}` of the divergence entry.
#[derive(Debug, Serialize)]
pub struct DivergenceReport {
    /// Divergence speed [m/s].
    pub speed_m_s: f64,
}

/// The `barchain flutter --json` object.
#[derive(Debug, Serialize)]
pub struct FlutterReport<'a> {
    /// Case name.
    pub case: &'a str,
    /// `sst`, `tst` or `mst`.
    pub aero: &'a str,
    /// `unsteady` or `squ`.
    pub flow: &'a str,
    /// `pk`, `p` or `ss`.
    pub method: &'a str,
    /// Natural modes as in `barchain modes`.
    pub modes: &'a [ModeInfo],
    /// First onset, if any.
    pub flutter: Option<&'a Crossing>,
    /// Every onset and offset.
    pub crossings: &'a [Crossing],
    /// Divergence, if any.
    pub divergence: Option<DivergenceReport>,
    /// The margin below the first instability ([`Stability::subcritical_damping_ratio`]).
    pub subcritical_damping_ratio: Option<f64>,
    /// Warnings.
    pub warnings: &'a [String],
    /// Source of the 3-D scaling.
    pub(crate) kappa_source: &'a str,
    /// With `--gradient`: per parameter, `{flutter_speed_m_s, flutter_frequency_hz,
    /// divergence_speed_m_s}` per unit of the field (theory.md §G).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub gradient: Option<&'a crate::gradient::Gradients>,
    /// With `--gradient`: why derivatives are null although the quantity exists (empty: smooth).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub gradient_nonsmooth: Option<&'a [String]>,
    /// barchain version.
    pub version: &'static str,
}

/// Human summary of a stability analysis.
pub fn stability_text(result: &Stability) -> String {
    let mut out = String::new();
    if result.crossings.is_empty() {
        out += "no damping crossing in the speed range\n";
    } else {
        out += &format!("{:>12}  {:>10}  {:>8}  {:<5}  {}\n", "speed m/s", "freq Hz", "k", "mode", "kind");
        for c in &result.crossings {
            out += &format!(
                "{:>12.3}  {:>10.3}  {:>8.4}  {:<5}  {:?}\n",
                c.speed_m_s, c.frequency_hz, c.reduced_frequency, c.mode, c.kind
            );
        }
    }
    match result.flutter() {
        Some(f) if f.unstable_at_start => {
            out += &format!("flutter: unstable from the first speed, {:.3} m/s ({}, {:.3} Hz): the flutter speed is at or below it\n", f.speed_m_s, f.mode, f.frequency_hz)
        }
        Some(f) => out += &format!("flutter: {:.3} m/s, {:.3} Hz, k = {:.4} ({})\n", f.speed_m_s, f.frequency_hz, f.reduced_frequency, f.mode),
        None => out += "flutter: none in range\n",
    }
    if let Some(z) = result.subcritical_damping_ratio {
        out += &format!("subcritical damping ratio: {z:.4} (least damping ratio at the analysed speeds below the first instability)\n");
    }
    match result.divergence_m_s {
        Some(u) => out += &format!("divergence: {u:.3} m/s\n"),
        None => out += "divergence: none\n",
    }
    for w in &result.warnings {
        out += &format!("warning: {w}\n");
    }
    out
}

/// Human table of gradients (theory.md §G): per parameter `dU_F`, `df_F`, `dU_D` per unit.
pub fn gradient_text(g: &crate::gradient::Gradients) -> String {
    let cell = |v: Option<f64>| v.map_or("null".to_string(), |v| format!("{v:.6e}"));
    let mut out = format!("gradient (per unit of the field)\n{:<36}  {:>14}  {:>14}  {:>14}\n", "parameter", "dU_F m/s", "df_F Hz", "dU_D m/s");
    for (name, s) in &g.entries {
        out += &format!(
            "{name:<36}  {:>14}  {:>14}  {:>14}\n",
            cell(s.flutter_speed_m_s),
            cell(s.flutter_frequency_hz),
            cell(s.divergence_speed_m_s)
        );
    }
    for why in &g.nonsmooth {
        out += &format!("gradient_nonsmooth: {why}\n");
    }
    out
}

/// The root locus as CSV: `speed_m_s,mode,real,imag,damping_ratio,frequency_hz`.
pub fn locus_csv(locus: &[LocusPoint]) -> Result<String, csv::Error> {
    let mut w = csv::Writer::from_writer(Vec::new());
    for p in locus {
        w.serialize(p)?;
    }
    let bytes = w.into_inner().map_err(|e| e.into_error())?;
    Ok(String::from_utf8_lossy(&bytes).into_owned())
}
