//! What `barchain plot` reads from a sweep dataset (CSV or Parquet, merged ones included): its
//! manifest (the spec's axes, the case values that scaled axes multiply), each design's swept
//! values, flutter speed and unstable mode, and the axes a person reads (factor axes for scaled
//! fields, every field of a grouped axis named, units).

use std::path::{Path, PathBuf};

use crate::sweep::dataset::Table;
use crate::sweep::spec::Axis;
use crate::sweep::{Manifest, SweepError};

/// Most rows a plot draws; past it every k-th row is drawn (and the title says so).
pub(crate) const MAX_PLOTTED_POINTS: usize = 200_000;

/// One plotted axis: one `[[axis]]` of the spec, shown as factors when it is scaled and the
/// case values are known.
#[derive(Debug, Clone)]
pub struct PlotAxis {
    /// The axis' fields (the first one's column gives the plotted value).
    pub fields: Vec<String>,
    /// Divide the column by this to get the factor (`None`: absolute values).
    pub(crate) factor_of: Option<f64>,
    /// Values drawn on a log scale.
    pub log: bool,
}

impl PlotAxis {
    /// `structure.mass, structure.inertia × case value` or `structure.x_cg [chord fraction]`.
    pub fn label(&self) -> String {
        let names = self.fields.join(", ");
        match (self.factor_of, unit_of(&self.fields[0])) {
            (Some(_), _) => format!("{names}: factor of the case value [–]"),
            (None, "") => names,
            (None, unit) => format!("{names} [{unit}]"),
        }
    }
}

/// The unit of a case field's value (theory.md §C; SI, degrees for angles).
pub(crate) fn unit_of(field: &str) -> &'static str {
    let last = field.rsplit('.').next().unwrap_or(field);
    let point = field.contains("point_mass");
    match last {
        "EI" | "GJ" => "N·m²",
        "mass" if point => "kg",
        "mass" => "kg/m",
        "inertia" if point => "kg·m²",
        "inertia" => "kg·m",
        "x_cg" | "x_ea" | "x" => "chord fraction",
        "sweep_deg" => "deg",
        "semi_span" | "chord" | "y" => "m",
        "density" => "kg/m³",
        "lift_slope" => "1/rad",
        _ => "",
    }
}

/// The rows of a dataset that a plot needs.
#[derive(Debug)]
pub(crate) struct PlotData {
    /// The dataset file.
    pub path: PathBuf,
    /// Its manifest.
    pub manifest: Manifest,
    /// One per spec axis.
    pub axes: Vec<PlotAxis>,
    /// Per drawn row: the value on each axis (factors where scaled).
    pub values: Vec<Vec<f64>>,
    /// Per drawn row: the flutter speed, m/s (`None`: no flutter in the speed range).
    pub speeds: Vec<Option<f64>>,
    /// Per drawn row: the unstable mode's label.
    pub modes: Vec<Option<String>>,
    /// Rows of the dataset (one in `stride` is drawn).
    pub total: usize,
    /// The drawing stride.
    pub stride: usize,
}

impl PlotData {
    /// Reads `dataset` (CSV or Parquet) and its manifest, at most [`MAX_PLOTTED_POINTS`] rows.
    pub fn read(dataset: &Path) -> Result<PlotData, SweepError> {
        PlotData::read_at_most(dataset, MAX_PLOTTED_POINTS)
    }

    /// [`PlotData::read`] drawing at most `max_points` rows (every k-th past it).
    pub(crate) fn read_at_most(dataset: &Path, max_points: usize) -> Result<PlotData, SweepError> {
        if !dataset.is_file() {
            return Err(crate::sweep::refused(format!("{}: no such dataset file", dataset.display())));
        }
        let manifest = crate::sweep::dataset::dataset_manifest(dataset)?;
        let axes: Vec<PlotAxis> = manifest.spec.axes().iter().map(|axis| plot_axis(axis, &manifest)).collect();
        let total = Table::open(dataset)?.rows.count();
        let stride = total.div_ceil(max_points.max(1)).max(1);
        let table = Table::open(dataset)?;
        let columns = axes.iter().map(|a| table.column(dataset, &a.fields[0])).collect::<Result<Vec<_>, _>>()?;
        let speed = table.column(dataset, "flutter_speed_m_s")?;
        let mode = table.column(dataset, "flutter_mode")?;
        let mut data = PlotData { path: dataset.to_path_buf(), manifest, axes, values: vec![], speeds: vec![], modes: vec![], total, stride };
        for (line, row) in table.rows.enumerate().step_by(stride) {
            let row = row?;
            let number = |k: usize| match row[k].as_str() {
                "" => Ok(None),
                text => text.parse::<f64>().map(Some).map_err(|_| SweepError::Dataset {
                    path: dataset.to_path_buf(),
                    message: format!("row {}, column {}: {text:?} is not a number", line + 1, table.header[k]),
                }),
            };
            let mut values = Vec::with_capacity(columns.len());
            for (&k, axis) in columns.iter().zip(&data.axes) {
                let value = number(k)?.unwrap_or(f64::NAN);
                values.push(axis.factor_of.map_or(value, |base| value / base));
            }
            data.values.push(values);
            data.speeds.push(number(speed)?);
            data.modes.push(Some(row[mode].clone()).filter(|m| !m.is_empty()));
        }
        Ok(data)
    }

    /// The index of the axis holding `field` (any field of a grouped axis), or a usage error
    /// naming the field and listing the swept ones.
    pub(crate) fn axis_of(&self, field: &str) -> Result<usize, SweepError> {
        self.axes.iter().position(|a| a.fields.iter().any(|f| f == field)).ok_or_else(|| {
            let all: Vec<&str> = self.axes.iter().flat_map(|a| a.fields.iter().map(String::as_str)).collect();
            crate::sweep::refused(format!("--x {field}: not a swept field of {}; its swept fields are: {}", self.path.display(), all.join(", ")))
        })
    }

    /// `N designs`, or `M drawn, one in k of N designs`.
    pub(crate) fn described(&self) -> String {
        match self.stride {
            1 => format!("{} designs", self.total),
            k => format!("{} drawn, one in {k} of {} designs", self.values.len(), self.total),
        }
    }

    /// The unstable-mode labels present, sorted (`1T`, `2B` …).
    pub(crate) fn mode_labels(&self) -> Vec<String> {
        let mut labels: Vec<String> = self.modes.iter().flatten().cloned().collect();
        labels.sort_unstable();
        labels.dedup();
        labels
    }

    /// `SST, unsteady flow` and the speed range: what the data was computed with.
    pub fn model(&self) -> String {
        let spec = &self.manifest.spec;
        let speeds = spec.speeds();
        let aero = format!("{:?}", spec.aero()).to_uppercase();
        format!("{aero}, {} flow, speeds {}–{} m/s", format!("{:?}", spec.flow()).to_lowercase(), speeds.from, speeds.to)
    }
}

fn plot_axis(axis: &Axis, manifest: &Manifest) -> PlotAxis {
    let base = manifest.base_values.get(&axis.fields[0]).copied().filter(|b| *b != 0.0 && b.is_finite());
    PlotAxis { fields: axis.fields.clone(), factor_of: if axis.scale { base } else { None }, log: axis.is_log() }
}
