//! One dataset row: the result columns, the flags (the `status` column) and backends, and the
//! one CSV dialect.

use std::path::Path;

use serde::{Deserialize, Serialize};

pub use crate::screen::Backend;
use crate::sweep::{Counts, SweepError};

/// Columns after the swept values, in order.
pub(crate) const RESULT_COLUMNS: [&str; 10] = [
    "flutter_speed_m_s",
    "flutter_frequency_hz",
    "flutter_reduced_frequency",
    "flutter_mode",
    "crossings",
    "first_offset_m_s",
    "divergence_speed_m_s",
    "subcritical_damping_ratio",
    "status",
    "backend",
];

/// A remark on how a design's result was obtained; the `status` column holds them as `;`-joined snake_case names.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Flag {
    /// The screen's answer was refined on the CPU in f64.
    Refined,
    /// Only the screen's answer is given (refinement not done).
    ScreenOnly,
    /// The GPU eigen iteration hit its cap for some speed.
    GpuUnconverged,
    /// Mode tracking stayed ambiguous at the smallest speed step, or disagreed with the
    /// tracking-free check.
    TrackingAmbiguous,
    /// A branch is unstable at the first swept speed: the flutter columns give that speed.
    UnstableAtStart,
    /// The design was re-run with twice the retained modes (spec `check_modes`).
    ModesChecked,
    /// With twice the modes the flutter speed moved by more than 2 % or its mode changed.
    ModesUnconverged,
    /// Some gradient of the row is empty although its quantity exists: the point is not
    /// differentiable there (a mode switch, a hump appearing, ambiguous tracking, §G4).
    GradientNonsmooth,
}

impl Flag {
    /// The name written in the `status` column.
    pub fn as_str(self) -> &'static str {
        match self {
            Flag::Refined => "refined",
            Flag::ScreenOnly => "screen_only",
            Flag::GpuUnconverged => "gpu_unconverged",
            Flag::TrackingAmbiguous => "tracking_ambiguous",
            Flag::UnstableAtStart => "unstable_at_start",
            Flag::ModesChecked => "modes_checked",
            Flag::ModesUnconverged => "modes_unconverged",
            Flag::GradientNonsmooth => "gradient_nonsmooth",
        }
    }
}

/// The result of one design: one dataset row (the swept values come from the [`Designs`]).
/// `None` is written as an empty cell.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct DesignResult {
    /// Global design index.
    pub design: usize,
    /// Flutter speed, m/s (`None`: no flutter in the speed range).
    pub flutter_speed_m_s: Option<f64>,
    /// Flutter frequency, Hz.
    pub flutter_frequency_hz: Option<f64>,
    /// Reduced frequency at flutter, `k = ω c_r / (2U)`.
    pub flutter_reduced_frequency: Option<f64>,
    /// Label of the mode that goes unstable (`1T`, `2B`, …).
    pub flutter_mode: Option<String>,
    /// Number of damping zero crossings found in the speed range.
    pub crossings: usize,
    /// Speed where the first flutter re-stabilises (its offset, hump modes), m/s.
    pub first_offset_m_s: Option<f64>,
    /// Divergence speed, m/s (`None`: none in range).
    pub divergence_speed_m_s: Option<f64>,
    /// The margin: least damping ratio of the oscillatory roots at the swept speeds below the
    /// first instability (onset or divergence), or over the whole range when stable
    /// ([`crate::flutter::Stability::subcritical_damping_ratio`]); empty when unstable at the
    /// first speed.
    pub subcritical_damping_ratio: Option<f64>,
    /// Remarks; written sorted and without repeats.
    pub flags: Vec<Flag>,
    /// Where the screen ran.
    pub backend: Backend,
    /// The spec's gradient columns (`d_flutter_speed_m_s/d_NAME` …, §G), in order; `None`
    /// where undefined.
    #[serde(default)]
    pub gradients: Vec<Option<f64>>,
}

impl Counts {
    /// Counts one more row.
    pub(crate) fn add(&mut self, row: &DesignResult) {
        self.designs += 1;
        self.flagged += usize::from(!row.flags.is_empty());
        self.refined += usize::from(row.flags.contains(&Flag::Refined));
        self.modes_checked += usize::from(row.flags.contains(&Flag::ModesChecked));
        self.modes_unconverged += usize::from(row.flags.contains(&Flag::ModesUnconverged));
    }
}

impl DesignResult {
    /// The row of `design` screened on `backend` before any result is filled in: no flutter,
    /// no crossing, no divergence, no flags.
    pub fn new(design: usize, backend: Backend) -> DesignResult {
        DesignResult {
            design,
            flutter_speed_m_s: None,
            flutter_frequency_hz: None,
            flutter_reduced_frequency: None,
            flutter_mode: None,
            crossings: 0,
            first_offset_m_s: None,
            divergence_speed_m_s: None,
            subcritical_damping_ratio: None,
            flags: Vec::new(),
            backend,
            gradients: Vec::new(),
        }
    }

    /// The CSV cells of this row, given its swept values.
    pub(super) fn cells(&self, values: &[f64]) -> Vec<String> {
        let mut flags = self.flags.clone();
        flags.sort_unstable();
        flags.dedup();
        let mut cells = Vec::with_capacity(1 + values.len() + RESULT_COLUMNS.len());
        cells.push(self.design.to_string());
        cells.extend(values.iter().map(|&v| number(v)));
        cells.extend([
            optional(self.flutter_speed_m_s),
            optional(self.flutter_frequency_hz),
            optional(self.flutter_reduced_frequency),
            self.flutter_mode.clone().unwrap_or_default(),
            self.crossings.to_string(),
            optional(self.first_offset_m_s),
            optional(self.divergence_speed_m_s),
            optional(self.subcritical_damping_ratio),
            flags
                .iter()
                .map(|f| f.as_str())
                .collect::<Vec<_>>()
                .join(";"),
            self.backend.as_str().to_string(),
        ]);
        cells.extend(self.gradients.iter().map(|&g| optional(g)));
        cells
    }
}

/// A float in the shortest form that reads back to the same bits (`1e-7`, `137.1`, `inf`);
/// NaN is written as an empty cell.
pub(super) fn number(x: f64) -> String {
    if x.is_nan() {
        String::new()
    } else {
        format!("{x:?}")
    }
}

fn optional(x: Option<f64>) -> String {
    x.map(number).unwrap_or_default()
}

/// The dataset header for the swept `columns`: `design`, the swept fields, [`RESULT_COLUMNS`].
pub(crate) fn header(columns: &[String], gradient_columns: &[String]) -> Vec<String> {
    std::iter::once("design".to_string())
        .chain(columns.iter().cloned())
        .chain(RESULT_COLUMNS.iter().map(|c| c.to_string()))
        .chain(gradient_columns.iter().cloned())
        .collect()
}

/// CSV bytes of records (the one CSV dialect of every dataset file).
pub(crate) fn csv_bytes<I, R>(records: I, path: &Path) -> Result<Vec<u8>, SweepError>
where
    I: IntoIterator<Item = R>,
    R: IntoIterator,
    R::Item: AsRef<[u8]>,
{
    let mut writer = csv::Writer::from_writer(Vec::new());
    for record in records {
        writer
            .write_record(record)
            .map_err(|e| SweepError::Dataset {
                path: path.to_path_buf(),
                message: format!("cannot format a CSV row: {e}"),
            })?;
    }
    writer.into_inner().map_err(|e| SweepError::Dataset {
        path: path.to_path_buf(),
        message: format!("cannot format CSV rows: {e}"),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn numbers_are_written_in_round_trip_form() {
        for x in [0.1, 1.0 / 3.0, 137.1, 1e-7, 2.5e20, -0.0, 5e-324, f64::MAX] {
            assert_eq!(
                number(x).parse::<f64>().ok().map(f64::to_bits),
                Some(x.to_bits())
            );
        }
        assert_eq!(
            (number(2.0).as_str(), number(f64::NAN).as_str()),
            ("2.0", "")
        );
    }

    #[test]
    fn flag_cell_names_are_the_serde_names_sorted_and_deduplicated() {
        let flags = [
            Flag::TrackingAmbiguous,
            Flag::GpuUnconverged,
            Flag::ScreenOnly,
            Flag::Refined,
        ];
        for flag in flags {
            let json = serde_json::to_string(&flag).ok();
            assert_eq!(json, Some(format!("\"{}\"", flag.as_str())));
        }
        let row = DesignResult {
            flags: vec![Flag::TrackingAmbiguous, Flag::Refined, Flag::TrackingAmbiguous],
            ..DesignResult::new(0, Backend::Cpu)
        };
        assert_eq!(row.cells(&[])[9], "refined;tracking_ambiguous");
    }
}
