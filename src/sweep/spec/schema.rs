//! The TOML form of a sweep spec (with source spans) and its validation into a [`SweepSpec`]:
//! every refusal names the spec file, the line, the field, the value and what is allowed.

use std::collections::BTreeSet;
use std::ops::Range;
use std::path::{Path, PathBuf};

use serde::Deserialize;
use toml::Spanned;

use super::{
    Axis, Sampling, SpeedRange, SweepSpec, MAX_DESIGNS, MAX_LHS_SAMPLES, MAX_SOBOL_AXES,
    MAX_SOBOL_SAMPLES, MAX_SPEEDS,
};
use crate::aero::StripTheory;
use crate::flutter::Flow;
use crate::sweep::SweepError;

mod axis;

/// Parses and validates spec text read from `path` (used for messages and to resolve the case).
pub(super) fn parse(src: &str, path: &Path) -> Result<SweepSpec, SweepError> {
    let raw: RawSpec = toml::from_str(src).map_err(|error| SweepError::Parse {
        path: path.to_path_buf(),
        message: error.to_string().trim_end().to_string(),
    })?;
    Source { path, src }.validate(raw)
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawSpec {
    case: Spanned<String>,
    aero: StripTheory,
    flow: Flow,
    speeds: RawSpeeds,
    sampling: Spanned<SamplingKind>,
    samples: Option<Spanned<usize>>,
    seed: Option<Spanned<u64>>,
    check_modes: Option<Spanned<usize>>,
    #[serde(default)]
    axis: Vec<RawAxis>,
    #[serde(default)]
    gradients: Vec<RawParam>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawSpeeds {
    from: Spanned<f64>,
    to: Spanned<f64>,
    step: Spanned<f64>,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "lowercase")]
enum SamplingKind {
    Grid,
    Lhs,
    Sobol,
}

#[derive(Deserialize)]
#[serde(untagged)]
enum RawParam {
    One(String),
    Many(Vec<String>),
}

impl RawParam {
    /// A gradient parameter's name: a list of fields scaled together joins with `+` (§G3).
    fn joined(self) -> String {
        match self {
            RawParam::One(field) => field,
            RawParam::Many(fields) => fields.join("+"),
        }
    }
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawAxis {
    param: Spanned<RawParam>,
    values: Option<Spanned<Vec<f64>>>,
    from: Option<Spanned<f64>>,
    to: Option<Spanned<f64>>,
    count: Option<Spanned<usize>>,
    log: Option<Spanned<bool>>,
    #[serde(default)]
    scale: bool,
}

/// The spec text being validated, for line numbers.
struct Source<'a> {
    path: &'a Path,
    src: &'a str,
}

impl Source<'_> {
    fn line(&self, span: Range<usize>) -> usize {
        let end = span.start.min(self.src.len());
        self.src.as_bytes()[..end]
            .iter()
            .filter(|b| **b == b'\n')
            .count()
            + 1
    }

    fn invalid(
        &self,
        span: Range<usize>,
        field: &str,
        value: impl Into<String>,
        allowed: impl Into<String>,
    ) -> SweepError {
        SweepError::Invalid {
            path: self.path.to_path_buf(),
            line: self.line(span),
            field: field.to_string(),
            value: value.into(),
            allowed: allowed.into(),
        }
    }

    fn validate(&self, raw: RawSpec) -> Result<SweepSpec, SweepError> {
        let speeds = self.speeds(&raw.speeds)?;
        let kind = *raw.sampling.get_ref();
        let sampling = self.sampling(&raw)?;
        if raw.axis.is_empty() {
            return Err(self.invalid(
                raw.sampling.span(),
                "axis",
                "[]",
                "a sweep needs at least one [[axis]] with a param",
            ));
        }
        let mut axes = Vec::with_capacity(raw.axis.len());
        let mut swept = BTreeSet::new();
        for (k, raw_axis) in raw.axis.iter().enumerate() {
            let axis = self.axis(k, raw_axis, kind)?;
            for field in &axis.fields {
                if !swept.insert(field.clone()) {
                    return Err(self.invalid(
                        raw_axis.param.span(),
                        &format!("axis[{k}].param"),
                        format!("{field:?}"),
                        "this field is already swept by an earlier axis (or listed twice)",
                    ));
                }
            }
            axes.push(axis);
        }
        if let Sampling::Sobol { .. } = sampling {
            if axes.len() > MAX_SOBOL_AXES {
                return Err(self.invalid(
                    raw.sampling.span(),
                    "sampling",
                    "\"sobol\"",
                    format!(
                        "Sobol sampling supports at most {MAX_SOBOL_AXES} axes, the spec has {}",
                        axes.len()
                    ),
                ));
            }
        }
        if sampling == Sampling::Grid {
            self.check_grid_size(&axes, raw.sampling.span())?;
        }
        let case_path = match self.path.parent() {
            Some(dir) => dir.join(raw.case.get_ref()),
            None => PathBuf::from(raw.case.get_ref()),
        };
        if !case_path.is_file() {
            return Err(self.invalid(
                raw.case.span(),
                "case",
                format!("{:?}", raw.case.get_ref()),
                format!(
                    "no such file: {} (case paths are relative to the spec file)",
                    case_path.display()
                ),
            ));
        }
        Ok(SweepSpec {
            case: raw.case.into_inner(),
            aero: raw.aero,
            flow: raw.flow,
            speeds,
            sampling,
            axes,
            check_modes: raw.check_modes.map(|k| k.into_inner()),
            gradients: raw.gradients.into_iter().map(RawParam::joined).collect(),
            case_path,
            spec_path: self.path.to_path_buf(),
        })
    }

    fn speeds(&self, raw: &RawSpeeds) -> Result<SpeedRange, SweepError> {
        let finite = |value: &Spanned<f64>, field: &str| {
            if value.get_ref().is_finite() {
                Ok(*value.get_ref())
            } else {
                Err(self.invalid(
                    value.span(),
                    field,
                    value.get_ref().to_string(),
                    "must be a finite number (m/s)",
                ))
            }
        };
        let from = finite(&raw.from, "speeds.from")?;
        let to = finite(&raw.to, "speeds.to")?;
        let step = finite(&raw.step, "speeds.step")?;
        if from < 0.0 {
            return Err(self.invalid(
                raw.from.span(),
                "speeds.from",
                from.to_string(),
                "must be ≥ 0 m/s",
            ));
        }
        if to <= from {
            return Err(self.invalid(
                raw.to.span(),
                "speeds.to",
                to.to_string(),
                format!("must be greater than speeds.from = {from}"),
            ));
        }
        if step <= 0.0 {
            return Err(self.invalid(
                raw.step.span(),
                "speeds.step",
                step.to_string(),
                "must be > 0 m/s",
            ));
        }
        let count = (to - from) / step + 1.0;
        if count > MAX_SPEEDS as f64 {
            return Err(self.invalid(
                raw.step.span(),
                "speeds.step",
                step.to_string(),
                format!(
                    "gives {count:.0} speeds from {from} to {to}; at most {MAX_SPEEDS} are allowed"
                ),
            ));
        }
        Ok(SpeedRange { from, to, step })
    }

    fn sampling(&self, raw: &RawSpec) -> Result<Sampling, SweepError> {
        let kind = *raw.sampling.get_ref();
        let samples = |limit: usize| match &raw.samples {
            None => Err(self.invalid(
                raw.sampling.span(),
                "samples",
                "(missing)",
                format!(
                    "sampling = {:?} needs samples = N (1 ≤ N ≤ {limit})",
                    name(kind)
                ),
            )),
            Some(n) if *n.get_ref() == 0 || *n.get_ref() > limit => Err(self.invalid(
                n.span(),
                "samples",
                n.get_ref().to_string(),
                format!(
                    "must be between 1 and {limit} for sampling = {:?}",
                    name(kind)
                ),
            )),
            Some(n) => Ok(*n.get_ref()),
        };
        match kind {
            SamplingKind::Grid => {
                if let Some(n) = &raw.samples {
                    return Err(self.invalid(n.span(), "samples", n.get_ref().to_string(), "only lhs and sobol sampling take samples; a grid has the product of its axis counts"));
                }
                if let Some(seed) = &raw.seed {
                    return Err(self.invalid(
                        seed.span(),
                        "seed",
                        seed.get_ref().to_string(),
                        "only lhs and sobol sampling take a seed",
                    ));
                }
                Ok(Sampling::Grid)
            }
            SamplingKind::Lhs => Ok(Sampling::Lhs {
                samples: samples(MAX_LHS_SAMPLES)?,
                seed: raw.seed.as_ref().map_or(0, |s| *s.get_ref()),
            }),
            SamplingKind::Sobol => {
                let seed = match &raw.seed {
                    None => None,
                    Some(s) => Some(u32::try_from(*s.get_ref()).map_err(|_| {
                        self.invalid(
                            s.span(),
                            "seed",
                            s.get_ref().to_string(),
                            format!("a Sobol scramble seed is at most {}", u32::MAX),
                        )
                    })?),
                };
                Ok(Sampling::Sobol {
                    samples: samples(MAX_SOBOL_SAMPLES)?,
                    seed,
                })
            }
        }
    }

    fn check_grid_size(&self, axes: &[Axis], span: Range<usize>) -> Result<(), SweepError> {
        let total = axes.iter().try_fold(1usize, |acc, a| {
            acc.checked_mul(a.grid_count().unwrap_or(1))
        });
        match total {
            Some(n) if n <= MAX_DESIGNS => Ok(()),
            _ => Err(self.invalid(
                span,
                "sampling",
                "\"grid\"",
                format!(
                    "the grid has {} designs (product of the axis counts); at most {MAX_DESIGNS} are allowed",
                    axes.iter().map(|a| a.grid_count().unwrap_or(1).to_string()).collect::<Vec<_>>().join(" × ")
                ),
            )),
        }
    }
}

fn name(kind: SamplingKind) -> &'static str {
    match kind {
        SamplingKind::Grid => "grid",
        SamplingKind::Lhs => "lhs",
        SamplingKind::Sobol => "sobol",
    }
}
