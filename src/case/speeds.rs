//! Speed ranges: a case's `analysis.speeds`, a sweep spec's `speeds`, the command line's
//! `--speeds FROM:TO:STEP`, and the bounds every one of them is checked against.

use serde::{Deserialize, Serialize};

/// Most speeds of one analysis (`--speeds`, `analysis.speeds` or the default grid).
pub(crate) const MAX_SPEEDS: usize = 100_000;

/// Check a speed range: `0 <= from < to`, `step > 0`, at most [`MAX_SPEEDS`] speeds.
/// On failure returns (field, value, allowed).
pub(crate) fn validate_speeds(prefix: &str, from: f64, to: f64, step: f64) -> Result<(), (String, f64, String)> {
    if !(from.is_finite() && from >= 0.0) {
        return Err((format!("{prefix}.from"), from, "must be a finite speed >= 0 m/s".into()));
    }
    if !(to.is_finite() && to > from) {
        return Err((format!("{prefix}.to"), to, format!("must be finite and > from = {from} m/s")));
    }
    if !(step.is_finite() && step > 0.0 && (to - from) / step < MAX_SPEEDS as f64) {
        return Err((format!("{prefix}.step"), step, format!("must be > 0 with at most {MAX_SPEEDS} speeds in the range")));
    }
    Ok(())
}

/// A speed range `from..=to` in steps of `step` [m/s]: a case's `analysis.speeds`, a sweep
/// spec's `speeds`, the command line's `--speeds FROM:TO:STEP`.
#[derive(Clone, Copy, Debug, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct SpeedRange {
    /// First speed [m/s].
    pub from: f64,
    /// Last speed (included when it lies on the step) [m/s].
    pub to: f64,
    /// Step [m/s].
    pub step: f64,
}

impl SpeedRange {
    /// Number of speeds, at least 1 (`to` counts when it is within 1e-9 steps of the grid).
    pub fn count(&self) -> usize {
        ((self.to - self.from) / self.step + 1e-9).floor() as usize + 1
    }

    /// The speeds [m/s], computed as `from + i·step` (no accumulated rounding).
    pub fn speeds_m_s(&self) -> Vec<f64> {
        (0..self.count()).map(|i| self.from + i as f64 * self.step).collect()
    }
}

impl std::str::FromStr for SpeedRange {
    type Err = String;

    /// Parses `FROM:TO:STEP` [m/s], refusing what `validate_speeds` refuses.
    fn from_str(text: &str) -> Result<SpeedRange, String> {
        let bad = |why: &str| format!("`{text}`: {why} (expected FROM:TO:STEP in m/s, e.g. 1:300:1)");
        let parts: Vec<f64> = text.split(':').map(|p| p.trim().parse::<f64>()).collect::<Result<_, _>>().map_err(|_| bad("not numbers"))?;
        let [from, to, step] = parts[..] else { return Err(bad("need three numbers")) };
        validate_speeds("", from, to, step).map_err(|(field, v, why)| bad(&format!("{} = {v}: {why}", field.trim_start_matches('.'))))?;
        Ok(SpeedRange { from, to, step })
    }
}

