//! The sweep spec: a TOML file naming a case, the aerodynamic model, the speed range and the
//! case fields to vary (`[[axis]]`), with how designs are drawn from them (grid, LHS, Sobol).
//!
//! ```toml
//! case = "../goland.toml"          # relative to this file
//! aero = "sst"                     # sst | tst | mst
//! flow = "unsteady"                # unsteady | squ
//! speeds = { from = 50.0, to = 300.0, step = 0.5 }   # m/s
//! sampling = "lhs"                 # grid | lhs | sobol
//! samples = 200                    # lhs / sobol only
//! seed = 7                         # lhs (default 0) / sobol (absent: unscrambled)
//! gradients = ["structure.GJ", ["structure.mass", "structure.inertia"]]   # optional (theory.md §G)
//!
//! [[axis]]
//! param = "structure.EI"
//! from = 0.5
//! to = 2.0
//! log = true
//! scale = true                     # factors of the case value
//!
//! [[axis]]
//! param = ["structure.mass", "structure.inertia"]   # scaled together
//! from = 0.8
//! to = 1.2
//! scale = true
//! ```
//! A grid axis gives `values = [...]` or `from`/`to`/`count`; LHS and Sobol draw in `from`/`to`.
//! [`SweepSpec::load`] checks everything it can without the case; [`SweepSpec::validate_fields`]
//! checks the field paths against the case through a closure.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};
use sha2::{Digest, Sha256};

use super::SweepError;
use crate::aero::StripTheory;
use crate::flutter::Flow;

/// Most speeds a spec may ask for (`speeds` from/to/step).
pub(crate) const MAX_SPEEDS: usize = 100_000;
/// Most designs a spec may ask for (grid product or `samples`).
pub(crate) const MAX_DESIGNS: usize = 100_000_000;
/// Most samples of a Latin hypercube (its permutations are held in memory).
pub(crate) const MAX_LHS_SAMPLES: usize = 1_000_000;
/// Most samples of a Sobol sequence (the limit of `sobol_burley`).
pub(crate) const MAX_SOBOL_SAMPLES: usize = 1 << 16;
/// Most axes of a Sobol sequence (its number of dimensions).
pub(crate) const MAX_SOBOL_AXES: usize = sobol_burley::NUM_DIMENSIONS as usize;
/// An axis without `scale = true` whose values all lie more than this factor above or below the
/// case value draws a warning ([`SweepSpec::unscaled_axis_warnings`]).
pub(crate) const UNSCALED_AXIS_WARNING_FACTOR: f64 = 100.0;

mod schema;

/// The free-stream speeds of every design (m/s): the case's speed-range type.
pub use crate::case::SpeedRange;

/// How designs are drawn from the axes.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "lowercase")]
pub enum Sampling {
    /// Full factorial grid of the axis values, last axis varying fastest.
    Grid,
    /// Latin hypercube of `samples` designs, stratified on every axis, from a ChaCha stream.
    Lhs {
        /// Number of designs.
        samples: usize,
        /// Seed of the ChaCha stream (0 when the spec gives none).
        seed: u64,
    },
    /// The first `samples` points of a Sobol sequence, Owen-scrambled by `seed` when given.
    Sobol {
        /// Number of designs.
        samples: usize,
        /// Scramble seed; `None` gives the plain (unscrambled) sequence.
        seed: Option<u32>,
    },
}

/// The values an axis takes.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum AxisValues {
    /// An explicit list (grid only).
    List(Vec<f64>),
    /// A range: `count` points for a grid (geometric when `log`), or the interval an LHS/Sobol
    /// draws from (uniform in `ln` when `log`); `count` is `None` for LHS/Sobol.
    Range {
        /// Lower end.
        from: f64,
        /// Upper end (> `from`).
        to: f64,
        /// Grid points, ≥ 2 (grid only).
        count: Option<usize>,
        /// Space the points (or draw) uniformly in the logarithm; needs `from > 0`.
        log: bool,
    },
}

/// One `[[axis]]`: one or more case fields set together to each value of the axis.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Axis {
    /// Case field paths (e.g. `structure.EI`), one column each in the dataset.
    pub fields: Vec<String>,
    /// The axis values (factors of each field's case value when `scale`).
    pub values: AxisValues,
    /// The values are factors of the case value rather than absolute values.
    pub scale: bool,
    /// 1-based line of `param` in the spec file, for error messages.
    #[serde(skip)]
    pub line: usize,
}

impl Axis {
    /// The axis name for plots and messages: its field paths joined by `", "`.
    pub fn label(&self) -> String {
        self.fields.join(", ")
    }

    /// Number of grid values (`None` for an LHS/Sobol range).
    pub(crate) fn grid_count(&self) -> Option<usize> {
        match &self.values {
            AxisValues::List(values) => Some(values.len()),
            AxisValues::Range { count, .. } => *count,
        }
    }

    /// Whether values are spaced (or drawn) in the logarithm.
    pub(crate) fn is_log(&self) -> bool {
        matches!(self.values, AxisValues::Range { log: true, .. })
    }

    /// The least and greatest `|value|` the axis takes (0 when a range spans zero).
    fn magnitudes(&self) -> (f64, f64) {
        match &self.values {
            AxisValues::List(values) => values.iter().fold((f64::INFINITY, 0.0), |(lo, hi), v| (lo.min(v.abs()), hi.max(v.abs()))),
            AxisValues::Range { from, to, .. } if *from <= 0.0 && *to >= 0.0 => (0.0, from.abs().max(to.abs())),
            AxisValues::Range { from, to, .. } => (from.abs().min(to.abs()), from.abs().max(to.abs())),
        }
    }
}

/// The case's current values of the swept fields (what `scale = true` axes multiply).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct BaseValues(BTreeMap<String, f64>);

impl BaseValues {
    /// Records the case value of `field`.
    pub fn insert(&mut self, field: &str, value: f64) {
        self.0.insert(field.to_string(), value);
    }

    /// The case value of `field`, if recorded.
    pub fn get(&self, field: &str) -> Option<f64> {
        self.0.get(field).copied()
    }
}

impl<S: Into<String>> FromIterator<(S, f64)> for BaseValues {
    fn from_iter<I: IntoIterator<Item = (S, f64)>>(iter: I) -> Self {
        BaseValues(iter.into_iter().map(|(k, v)| (k.into(), v)).collect())
    }
}

/// A validated sweep spec. Its serialised form (JSON, in every manifest) is the spec "as parsed";
/// [`SweepSpec::spec_hash`] hashes exactly that form.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct SweepSpec {
    case: String,
    aero: StripTheory,
    flow: Flow,
    speeds: SpeedRange,
    sampling: Sampling,
    axes: Vec<Axis>,
    /// Designs re-run with twice the modes (`None`: the default sample, [`SweepSpec::check_modes`]).
    #[serde(skip_serializing_if = "Option::is_none")]
    check_modes: Option<usize>,
    /// Gradient parameters (theory.md §G); absent from the hash when empty, so older specs keep theirs.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    gradients: Vec<String>,
    #[serde(skip)]
    case_path: PathBuf,
    #[serde(skip)]
    spec_path: PathBuf,
}

impl SweepSpec {
    /// How many designs of `designs` are re-run with twice the retained modes to check modal
    /// convergence (§V: Pazy needs 6+): the spec's `check_modes`, by default 1 % of the designs
    /// and at least 5, never more than there are designs (`check_modes = 0` turns it off).
    pub fn check_modes(&self, designs: usize) -> usize {
        self.check_modes.unwrap_or_else(|| designs.div_ceil(100).max(5)).min(designs)
    }

    /// Reads and validates a spec file; the case path is resolved relative to the spec's folder
    /// and must name an existing file.
    pub fn load(path: &Path) -> Result<SweepSpec, SweepError> {
        let src = std::fs::read_to_string(path).map_err(|source| SweepError::Io {
            path: path.to_path_buf(),
            action: "read the sweep spec".to_string(),
            source,
        })?;
        SweepSpec::parse(&src, path)
    }

    /// Parses and validates spec text; `path` names it in errors and locates the case.
    pub fn parse(text: &str, path: &Path) -> Result<SweepSpec, SweepError> {
        schema::parse(text, path)
    }

    /// The case path as written in the spec.
    pub fn case(&self) -> &str {
        &self.case
    }

    /// The case path resolved against the spec file's folder.
    pub fn case_path(&self) -> &Path {
        &self.case_path
    }

    /// The spec file this spec was read from (empty when deserialised from a manifest).
    pub fn spec_path(&self) -> &Path {
        &self.spec_path
    }

    /// The strip-theory variant (§A3).
    pub fn aero(&self) -> StripTheory {
        self.aero
    }

    /// The flow model: unsteady (§F3–§F4) or steady quasi-unsteady (§F2).
    pub fn flow(&self) -> Flow {
        self.flow
    }

    /// The speed range.
    pub fn speeds(&self) -> &SpeedRange {
        &self.speeds
    }

    /// How designs are drawn.
    pub fn sampling(&self) -> &Sampling {
        &self.sampling
    }

    /// Gradient parameters of `gradients = [...]` (theory.md §G): field paths, groups joined by `+`.
    pub fn gradients(&self) -> &[String] {
        &self.gradients
    }

    /// The axes, in spec order (the grid's last axis varies fastest).
    pub fn axes(&self) -> &[Axis] {
        &self.axes
    }

    /// Checks every swept field path against the case: `check(path)` returns the case's current
    /// value of the field or a message saying why the path is not valid. Returns those values,
    /// the base that `scale = true` axes multiply.
    pub fn validate_fields(
        &self,
        check: impl Fn(&str) -> Result<f64, String>,
    ) -> Result<BaseValues, SweepError> {
        let mut base = BaseValues::default();
        for (k, axis) in self.axes.iter().enumerate() {
            for field in &axis.fields {
                let refuse = |allowed: String| SweepError::Invalid {
                    path: self.spec_path.clone(),
                    line: axis.line,
                    field: format!("axis[{k}].param"),
                    value: format!("{field:?}"),
                    allowed,
                };
                let value = check(field).map_err(refuse)?;
                if axis.scale && !value.is_finite() {
                    return Err(refuse(format!(
                        "scale = true needs a finite case value, the case has {value}"
                    )));
                }
                base.insert(field, value);
            }
        }
        Ok(base)
    }

    /// Warnings for the axes without `scale = true` whose values all lie more than
    /// `UNSCALED_AXIS_WARNING_FACTOR` times above or below a field's case value in `base`
    /// (e.g. `structure.GJ` from 0.6 to 1.4 on a case with GJ = 10⁶ N·m²): such values replace
    /// the case value, which is rarely meant; factors of it need `scale = true`.
    pub fn unscaled_axis_warnings(&self, base: &BaseValues) -> Vec<String> {
        let mut warnings = Vec::new();
        for (k, axis) in self.axes.iter().enumerate().filter(|(_, axis)| !axis.scale) {
            let (lo, hi) = axis.magnitudes();
            for field in &axis.fields {
                let Some(case) = base.get(field).map(f64::abs).filter(|v| v.is_finite() && *v > 0.0) else { continue };
                let far = hi * UNSCALED_AXIS_WARNING_FACTOR < case || lo > case * UNSCALED_AXIS_WARNING_FACTOR;
                if far {
                    warnings.push(format!(
                        "{} line {}: axis[{k}] sets {field} to values of magnitude {lo} to {hi} without scale = true, \
                         {:.0e} times its case value {case}: the values replace the case value; if they are factors of it, add scale = true",
                        self.spec_path.display(),
                        axis.line,
                        if hi * UNSCALED_AXIS_WARNING_FACTOR < case { hi / case } else { lo / case },
                    ));
                }
            }
        }
        warnings
    }

    /// A stable identity of the spec: SHA-256 (hex) of its serialised form, which leaves out
    /// where the file lies, its layout and comments. Shard parts must agree on it to be merged.
    pub fn spec_hash(&self) -> Result<String, SweepError> {
        let json = serde_json::to_vec(self).map_err(|e| SweepError::Dataset {
            path: self.spec_path.clone(),
            message: format!("cannot serialise the spec to hash it: {e}"),
        })?;
        let mut hasher = Sha256::new();
        hasher.update(b"barchain-sweep-spec/1\n");
        hasher.update(&json);
        Ok(hex(&hasher.finalize()))
    }

    /// SHA-256 (hex) of the case file's bytes, as recorded in the manifest.
    pub fn case_sha256(&self) -> Result<String, SweepError> {
        let bytes = std::fs::read(&self.case_path).map_err(|source| SweepError::Io {
            path: self.case_path.clone(),
            action: "read the case to hash it".to_string(),
            source,
        })?;
        Ok(hex(&Sha256::digest(&bytes)))
    }
}

/// Lower-case hexadecimal of a digest.
pub(crate) fn hex(bytes: &[u8]) -> String {
    bytes.iter().map(|b| format!("{b:02x}")).collect()
}
