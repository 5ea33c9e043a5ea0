//! Designs of a sweep: a deterministic map from a global design index to the values of the swept
//! case fields, for a grid (mixed radix, last axis fastest), a Latin hypercube (seeded ChaCha,
//! one design per stratum on every axis) or a Sobol sequence (`sobol_burley`, optionally
//! Owen-scrambled by the seed). Shards of the index range are [`super::shard`], compact sets of
//! indices [`super::design_set`].

use rand_chacha::rand_core::{RngCore, SeedableRng};
use rand_chacha::ChaCha20Rng;

use super::shard::Shard;
use super::spec::{AxisValues, BaseValues, Sampling, SweepSpec};
use super::SweepError;

/// The digits of `index` in the mixed radix `radices` (last digit fastest): the grid position
/// of a design, one entry per axis.
pub(crate) fn grid_position(mut index: usize, radices: &[usize]) -> Vec<usize> {
    let mut digits = vec![0; radices.len()];
    for (digit, &radix) in digits.iter_mut().zip(radices).rev() {
        *digit = index % radix.max(1);
        index /= radix.max(1);
    }
    digits
}

/// `(from, to, log)`: the interval an LHS or Sobol axis draws in.
type DrawRange = (f64, f64, bool);

/// How the axis coordinates of each design are produced.
#[derive(Debug, Clone)]
enum Draw {
    /// Axis `d` takes `points[d][digit_d]`.
    Grid { points: Vec<Vec<f64>> },
    /// Fractions in (0, 1) of each axis range, `fractions[i · axes + d]`.
    Table {
        ranges: Vec<DrawRange>,
        fractions: Vec<f64>,
    },
    /// Fractions from the Sobol sequence, computed on demand.
    Sobol {
        ranges: Vec<DrawRange>,
        seed: Option<u32>,
    },
}

/// The designs of a spec: index → values of every swept field, deterministic.
#[derive(Debug, Clone)]
pub struct Designs {
    columns: Vec<String>,
    /// Per axis, per field: the case value for a `scale` axis, else 1.
    multipliers: Vec<Vec<f64>>,
    len: usize,
    draw: Draw,
}

impl Designs {
    /// The designs of `spec`, with `scale = true` axes multiplying the case values in `base`
    /// (from [`SweepSpec::validate_fields`]).
    pub fn new(spec: &SweepSpec, base: &BaseValues) -> Result<Designs, SweepError> {
        let refuse = |k: usize, field: &str, allowed: &str| SweepError::Invalid {
            path: spec.spec_path().to_path_buf(),
            line: spec.axes()[k].line,
            field: format!("axis[{k}].{field}"),
            value: format!("{:?}", spec.axes()[k].label()),
            allowed: allowed.to_string(),
        };
        let mut multipliers = Vec::with_capacity(spec.axes().len());
        for (k, axis) in spec.axes().iter().enumerate() {
            let factors = axis
                .fields
                .iter()
                .map(|field| match (axis.scale, base.get(field)) {
                    (false, _) => Ok(1.0),
                    (true, Some(value)) => Ok(value),
                    (true, None) => Err(refuse(k, "param", "scale = true needs the case value of every field (validate_fields gives them)")),
                })
                .collect::<Result<Vec<_>, _>>()?;
            multipliers.push(factors);
        }
        let ranges = || {
            spec.axes()
                .iter()
                .enumerate()
                .map(|(k, axis)| match axis.values {
                    AxisValues::Range {
                        from,
                        to,
                        log,
                        count: None,
                    } => Ok((from, to, log)),
                    _ => Err(refuse(
                        k,
                        "values",
                        "lhs and sobol sampling draw in from/to ranges (without count)",
                    )),
                })
                .collect::<Result<Vec<DrawRange>, _>>()
        };
        let (len, draw) = match *spec.sampling() {
            Sampling::Grid => {
                let points: Vec<Vec<f64>> =
                    spec.axes().iter().map(|a| grid_points(&a.values)).collect();
                (points.iter().map(Vec::len).product(), Draw::Grid { points })
            }
            Sampling::Lhs { samples, seed } => {
                let fractions = latin_hypercube(samples, spec.axes().len(), seed);
                (
                    samples,
                    Draw::Table {
                        ranges: ranges()?,
                        fractions,
                    },
                )
            }
            Sampling::Sobol { samples, seed } => (
                samples,
                Draw::Sobol {
                    ranges: ranges()?,
                    seed,
                },
            ),
        };
        let columns = spec
            .axes()
            .iter()
            .flat_map(|a| a.fields.iter().cloned())
            .collect();
        Ok(Designs {
            columns,
            multipliers,
            len,
            draw,
        })
    }

    /// Number of designs.
    pub fn len(&self) -> usize {
        self.len
    }

    /// Whether there are no designs (never, for a validated spec).
    pub fn is_empty(&self) -> bool {
        self.len == 0
    }

    /// The swept field paths, axis by axis: the dataset's value columns.
    pub fn columns(&self) -> &[String] {
        &self.columns
    }

    /// The global indices of `shard`, ascending.
    pub fn shard(&self, shard: Shard) -> impl Iterator<Item = usize> {
        shard.indices(self.len)
    }

    /// The value of every swept field for design `index`, in [`Designs::columns`] order.
    pub fn values(&self, index: usize) -> Result<Vec<f64>, SweepError> {
        if index >= self.len {
            return Err(SweepError::Evaluator {
                message: format!(
                    "design {index} does not exist; the sweep has {} designs",
                    self.len
                ),
            });
        }
        let coordinates: Vec<f64> = match &self.draw {
            Draw::Grid { points } => {
                let radices: Vec<usize> = points.iter().map(Vec::len).collect();
                let position = grid_position(index, &radices);
                points
                    .iter()
                    .zip(position)
                    .map(|(axis, digit)| axis[digit])
                    .collect()
            }
            Draw::Table { ranges, fractions } => {
                let row = &fractions[index * ranges.len()..(index + 1) * ranges.len()];
                ranges
                    .iter()
                    .zip(row)
                    .map(|(&range, &t)| in_range(range, t))
                    .collect()
            }
            Draw::Sobol { ranges, seed } => ranges
                .iter()
                .enumerate()
                .map(|(d, &range)| in_range(range, sobol_fraction(index, d, *seed)))
                .collect(),
        };
        Ok(self
            .multipliers
            .iter()
            .zip(coordinates)
            .flat_map(|(factors, x)| factors.iter().map(move |m| m * x))
            .collect())
    }

    /// The case overrides of design `index`: `(field path, value)` for every swept field.
    pub fn overrides(&self, index: usize) -> Result<Vec<(String, f64)>, SweepError> {
        Ok(self
            .columns
            .iter()
            .cloned()
            .zip(self.values(index)?)
            .collect())
    }

    /// The first design whose case `design_case` refuses, as bad input naming the spec file, the
    /// line of the axis that set the offending field (the first axis when the refusal names no
    /// swept field), the design's value and the case's reason; `None` when every design is valid.
    pub fn invalid_design(&self, spec: &SweepSpec, design_case: impl Fn(usize) -> Result<(), SweepError>) -> Option<SweepError> {
        let (index, error) = (0..self.len()).find_map(|i| design_case(i).err().map(|e| (i, e)))?;
        let reason = match error {
            SweepError::Evaluator { message } => message.trim_start_matches(&format!("design {index}: ")).trim_start_matches([':', ' ']).to_string(),
            other => other.to_string(),
        };
        let (k, axis) = spec
            .axes()
            .iter()
            .enumerate()
            .find(|(_, axis)| axis.fields.iter().any(|f| reason.contains(f.as_str())))
            .or_else(|| spec.axes().iter().enumerate().next())?;
        let values = self.overrides(index).ok()?;
        let value = values
            .iter()
            .filter(|(field, _)| axis.fields.contains(field))
            .map(|(field, v)| format!("{field} = {v}"))
            .collect::<Vec<_>>()
            .join(", ");
        Some(SweepError::Invalid {
            path: spec.spec_path().to_path_buf(),
            line: axis.line,
            field: format!("axis[{k}]"),
            value: format!("{value} (design {index})"),
            allowed: format!("makes an invalid case: {reason}; narrow the axis range"),
        })
    }
}

/// The grid values of an axis: its list, or `count` points from `from` to `to` (both exact),
/// evenly spaced, or geometrically when `log`.
fn grid_points(values: &AxisValues) -> Vec<f64> {
    match *values {
        AxisValues::List(ref list) => list.clone(),
        AxisValues::Range {
            from,
            to,
            count,
            log,
        } => {
            let count = count.unwrap_or(2).max(2);
            (0..count)
                .map(|k| match k {
                    0 => from,
                    k if k == count - 1 => to,
                    k => in_range((from, to, log), k as f64 / (count - 1) as f64),
                })
                .collect()
        }
    }
}

/// The point a fraction `t ∈ [0, 1]` of the way from `from` to `to` (in `ln` when `log`).
fn in_range((from, to, log): (f64, f64, bool), t: f64) -> f64 {
    if log {
        (from.ln() + t * (to.ln() - from.ln())).exp()
    } else {
        from + t * (to - from)
    }
}

/// Coordinate `dimension` of Sobol point `index` in [0, 1): Owen-scrambled by `seed`, or the
/// plain sequence. `index < 2^16` and `dimension < 256` are guaranteed by spec validation.
fn sobol_fraction(index: usize, dimension: usize, seed: Option<u32>) -> f64 {
    let (index, dimension) = (index as u32, dimension as u32);
    let fraction = match seed {
        Some(seed) => sobol_burley::sample(index, dimension, seed),
        None => {
            use sobol_burley::parts::{sobol_rev, u32_to_f32_norm};
            u32_to_f32_norm(sobol_rev(index.reverse_bits(), dimension).reverse_bits())
        }
    };
    f64::from(fraction)
}

/// A Latin hypercube of `samples` points in `axes` dimensions: on every axis, point `i` lies in
/// stratum `π(i)` of `samples` equal strata (π a ChaCha20-driven Fisher–Yates permutation), at a
/// random position strictly inside it. Row-major: `[i · axes + d]`.
///
/// Only raw `next_u64` outputs are used (no `rand` distributions), so the designs depend on the
/// seed and the ChaCha20 stream alone.
fn latin_hypercube(samples: usize, axes: usize, seed: u64) -> Vec<f64> {
    let mut rng = ChaCha20Rng::seed_from_u64(seed);
    let mut fractions = vec![0.0; samples * axes];
    let mut strata: Vec<usize> = Vec::with_capacity(samples);
    for d in 0..axes {
        strata.clear();
        strata.extend(0..samples);
        for i in (1..samples).rev() {
            // Multiply-shift reduction to 0..=i: bias below i / 2^64, negligible.
            let j = ((u128::from(rng.next_u64()) * (i as u128 + 1)) >> 64) as usize;
            strata.swap(i, j);
        }
        for (i, &stratum) in strata.iter().enumerate() {
            // 32 random bits, offset by half a step: never on a stratum edge.
            let jitter = ((rng.next_u64() >> 32) as f64 + 0.5) / 4_294_967_296.0;
            fractions[i * axes + d] = (stratum as f64 + jitter) / samples as f64;
        }
    }
    fractions
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn latin_hypercube_jitter_stays_strictly_inside_its_stratum() {
        let n = 1000;
        let fractions = latin_hypercube(n, 2, 3);
        for d in 0..2 {
            let mut strata: Vec<usize> = (0..n)
                .map(|i| (fractions[i * 2 + d] * n as f64) as usize)
                .collect();
            strata.sort_unstable();
            assert_eq!(strata, (0..n).collect::<Vec<_>>());
        }
        assert!(fractions.iter().all(|&t| t > 0.0 && t < 1.0));
    }
}
