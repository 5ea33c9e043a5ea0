//! Validation of one `[[axis]]`: its field paths and its values (a list for a grid, or a range
//! with `count` for a grid, without for LHS/Sobol, in the logarithm when `log`).

use toml::Spanned;

use super::{name, RawAxis, RawParam, SamplingKind, Source};
use crate::sweep::spec::{Axis, AxisValues};
use crate::sweep::SweepError;

impl Source<'_> {
    pub(super) fn axis(&self, k: usize, raw: &RawAxis, kind: SamplingKind) -> Result<Axis, SweepError> {
        let field = |name: &str| format!("axis[{k}].{name}");
        let fields = match raw.param.get_ref() {
            RawParam::One(path) => vec![path.clone()],
            RawParam::Many(paths) => paths.clone(),
        };
        if fields.is_empty() || fields.iter().any(|f| f.trim().is_empty()) {
            return Err(self.invalid(
                raw.param.span(),
                &field("param"),
                format!("{fields:?}"),
                "give a case field path such as \"structure.EI\", or a non-empty list of them",
            ));
        }
        let values = match (&raw.values, &raw.from, &raw.to) {
            (Some(values), None, None) if raw.count.is_none() && raw.log.is_none() => {
                self.list(values, &field("values"), kind)?
            }
            (Some(values), _, _) => {
                return Err(self.invalid(values.span(), &field("values"), format!("{:?}", values.get_ref()), "give either values = [...] or from/to (with count for a grid, log optional), not both"));
            }
            (None, Some(from), Some(to)) => self.range(k, raw, from, to, kind)?,
            (None, _, _) => {
                return Err(self.invalid(raw.param.span(), &field("values"), "(missing)", "an axis needs values = [...] (grid) or from = …, to = … (with count = … for a grid)"));
            }
        };
        Ok(Axis {
            fields,
            values,
            scale: raw.scale,
            line: self.line(raw.param.span()),
        })
    }

    fn list(
        &self,
        values: &Spanned<Vec<f64>>,
        field: &str,
        kind: SamplingKind,
    ) -> Result<AxisValues, SweepError> {
        let shown = format!("{:?}", values.get_ref());
        if kind != SamplingKind::Grid {
            return Err(self.invalid(
                values.span(),
                field,
                shown,
                format!(
                    "sampling = {:?} draws in a range: give from/to instead of values",
                    name(kind)
                ),
            ));
        }
        if values.get_ref().is_empty() {
            return Err(self.invalid(
                values.span(),
                field,
                shown,
                "an axis needs at least one value",
            ));
        }
        if let Some(bad) = values.get_ref().iter().find(|v| !v.is_finite()) {
            return Err(self.invalid(
                values.span(),
                field,
                shown,
                format!("every value must be finite, {bad} is not"),
            ));
        }
        Ok(AxisValues::List(values.get_ref().clone()))
    }

    fn range(
        &self,
        k: usize,
        raw: &RawAxis,
        from: &Spanned<f64>,
        to: &Spanned<f64>,
        kind: SamplingKind,
    ) -> Result<AxisValues, SweepError> {
        let field = |name: &str| format!("axis[{k}].{name}");
        for (value, name) in [(from, "from"), (to, "to")] {
            if !value.get_ref().is_finite() {
                return Err(self.invalid(
                    value.span(),
                    &field(name),
                    value.get_ref().to_string(),
                    "must be a finite number",
                ));
            }
        }
        let (lo, hi) = (*from.get_ref(), *to.get_ref());
        if hi <= lo {
            return Err(self.invalid(
                to.span(),
                &field("to"),
                hi.to_string(),
                format!("must be greater than from = {lo}"),
            ));
        }
        let log = raw.log.as_ref().is_some_and(|l| *l.get_ref());
        if log && lo <= 0.0 {
            return Err(self.invalid(
                from.span(),
                &field("from"),
                lo.to_string(),
                "log = true needs from > 0",
            ));
        }
        let count = match (kind, &raw.count) {
            (SamplingKind::Grid, None) => {
                return Err(self.invalid(
                    to.span(),
                    &field("count"),
                    "(missing)",
                    "a grid range needs count = N (N ≥ 2), or give values = [...]",
                ));
            }
            (SamplingKind::Grid, Some(n)) if *n.get_ref() < 2 => {
                return Err(self.invalid(
                    n.span(),
                    &field("count"),
                    n.get_ref().to_string(),
                    "a range needs count ≥ 2; for one value write values = [x]",
                ));
            }
            (SamplingKind::Grid, Some(n)) => Some(*n.get_ref()),
            (_, Some(n)) => {
                return Err(self.invalid(
                    n.span(),
                    &field("count"),
                    n.get_ref().to_string(),
                    format!(
                        "sampling = {:?} draws `samples` designs; count is for a grid only",
                        name(kind)
                    ),
                ));
            }
            (_, None) => None,
        };
        Ok(AxisValues::Range {
            from: lo,
            to: hi,
            count,
            log,
        })
    }
}
