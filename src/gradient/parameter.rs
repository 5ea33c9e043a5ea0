//! Design parameters of a gradient (theory.md §G3): one numeric case field, addressed as by
//! `--set`, or a group `a+b+…` of fields scaled together by one relative factor.

use crate::case::Case;
use crate::Error;

/// Relative step `h = 1e-4` of the field's natural scale (§G3, §G6): the scale of the
/// smoothness check (the second-order term at `h`), of the strip data's central differences and
/// of the models differenced where the lift deficiency, chord or strips move — truncation
/// `h² f‴/6` and rounding `ε/h` both ≈1e-8 relative.
pub const RELATIVE_STEP: f64 = 1e-4;

/// One parameter of a gradient.
#[derive(Clone, Debug, PartialEq)]
pub struct Parameter {
    /// The name as given (`structure.GJ`, `structure.mass+structure.inertia`): the JSON key
    /// and the CSV column suffix.
    pub name: String,
    fields: Vec<String>,
}

/// How a single field is stepped: relative to its value, or by an absolute natural scale.
fn natural_scale(field: &str, value: f64, case: &Case) -> Option<f64> {
    let last = field.rsplit('.').next().unwrap_or(field);
    match last {
        // Angles and chord fractions are positions from an arbitrary origin (unswept, leading
        // edge): a relative step means nothing there. Their scales are 0.1 rad and 0.1 chord,
        // the size of a typical sweep and CG–EA offset (a whole chord would make h a large
        // fraction of the offsets that matter).
        "sweep_deg" => Some(0.1f64.to_degrees()),
        "x_cg" | "x_ea" | "x" => Some(0.1),
        // Spanwise station positions: the semi-span.
        "y" => Some(case.wing.semi_span),
        _ => (value != 0.0).then_some(value.abs()),
    }
}

impl Parameter {
    /// Parse a comma-separated list (`structure.GJ,structure.mass+structure.inertia`) and check
    /// every field against `case`.
    pub fn parse_list(text: &str, case: &Case) -> Result<Vec<Parameter>, Error> {
        text.split(',').map(str::trim).filter(|s| !s.is_empty()).map(|s| Parameter::parse(s, case)).collect()
    }

    /// Parse a list of names (a sweep spec's `gradients`), each as [`Parameter::parse`].
    pub fn parse_names(names: &[String], case: &Case) -> Result<Vec<Parameter>, Error> {
        names.iter().map(|s| Parameter::parse(s, case)).collect()
    }

    /// Parse one parameter: a field path, or fields joined by `+` (scaled together).
    pub fn parse(text: &str, case: &Case) -> Result<Parameter, Error> {
        let fields: Vec<String> = text.split('+').map(|f| f.trim().to_owned()).collect();
        let usage = |why: &str| Error::Invalid(format!("gradient parameter `{text}`: {why}"));
        for field in &fields {
            let value = case.get(field)?;
            if field.starts_with("analysis.segments") || field.starts_with("analysis.modes") {
                return Err(usage(&format!("{field} is a count, not a continuous design variable")));
            }
            if field.starts_with("structure.point_mass.") && field.ends_with(".y") {
                return Err(usage(&format!(
                    "{field}: a point body is lumped at the nearest joint (§S3), so the model is piecewise constant in its position; move it with --set instead"
                )));
            }
            if fields.len() == 1 && natural_scale(field, value, case).is_none() {
                return Err(usage(&format!(
                    "{field} is 0 here: a relative step needs a nonzero value (allowed: any field with a nonzero value, sweep_deg, chord fractions, station y)"
                )));
            }
        }
        if fields.len() > 1 && fields.iter().any(|f| natural_scale(f, 0.0, case).is_some()) {
            return Err(usage("a group `a+b` scales magnitudes by one factor; angles, chord fractions and positions cannot be scaled"));
        }
        Ok(Parameter { name: text.trim().to_owned(), fields })
    }

    /// The step `h` in the parameter's unit: field units for a single field, a relative factor
    /// for a group.
    pub fn step(&self, case: &Case) -> Result<f64, Error> {
        Ok(self.step_at(&self.values(case)?, case))
    }

    /// `case` with the parameter moved by `delta` (field units; a group: every field × (1 + delta)).
    pub fn moved(&self, case: &Case, delta: f64) -> Result<Case, Error> {
        self.moved_from(case, &self.values(case)?, delta)
    }

    /// The step `h` and `case` moved by `h` and by `−h`, as [`Self::step`] and [`Self::moved`]
    /// with the fields read once.
    pub fn stepped(&self, case: &Case) -> Result<(f64, [Case; 2]), Error> {
        let values = self.values(case)?;
        let h = self.step_at(&values, case);
        Ok((h, [self.moved_from(case, &values, h)?, self.moved_from(case, &values, -h)?]))
    }

    fn values(&self, case: &Case) -> Result<Vec<f64>, Error> {
        Ok(self.fields.iter().map(|f| case.get(f)).collect::<Result<_, _>>()?)
    }

    fn step_at(&self, values: &[f64], case: &Case) -> f64 {
        match (self.fields.as_slice(), values) {
            ([field], [value]) => RELATIVE_STEP * natural_scale(field, *value, case).unwrap_or(1.0),
            _ => RELATIVE_STEP,
        }
    }

    fn moved_from(&self, case: &Case, values: &[f64], delta: f64) -> Result<Case, Error> {
        let mut out = case.clone();
        match (self.fields.as_slice(), values) {
            ([field], [value]) => out.set(field, value + delta)?,
            (group, values) => {
                for (field, value) in group.iter().zip(values) {
                    out.set(field, value * (1.0 + delta))?;
                }
            }
        }
        Ok(out)
    }
}
