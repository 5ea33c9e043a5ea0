//! Case validation: every value checked against its allowed range, errors naming the field.

use super::speeds::{validate_speeds, MAX_SPEEDS};
use super::{Case, CaseError, Section, SpanPosition, Station};
use std::path::PathBuf;

/// Largest segment count accepted (the dense reference path is O(n³)).
pub const MAX_SEGMENTS: usize = 20_000;
/// Most retained modes: beyond this the stability solvers' work grows past seconds per speed.
pub(crate) const MAX_MODES: usize = 40;
/// Widest ratio of the chain's characteristic stiffness-to-inertia values (bending
/// `EI/(mass·l⁴)`, torsion `GJ/(inertia·l²)`, over every station) that f64 eigen solutions of
/// the chain resolve: the chain's own spread (about `n⁴` between its lowest and highest modes)
/// takes the rest of the 16 digits.
pub(crate) const MAX_STIFFNESS_RATIO: f64 = 1e8;
/// Largest point mass (inertia) relative to the wing's lightest mass (inertia) per length × span.
pub(crate) const MAX_POINT_MASS_RATIO: f64 = 1e6;

fn invalid(field: &str, value: impl std::fmt::Display, allowed: &str) -> CaseError {
    CaseError::Invalid {
        file: PathBuf::new(),
        field: field.to_owned(),
        value: value.to_string(),
        allowed: allowed.to_owned(),
        line: None,
    }
}

fn positive(field: &str, v: f64) -> Result<(), CaseError> {
    if v.is_finite() && v > 0.0 {
        Ok(())
    } else {
        Err(invalid(field, v, "must be a finite number > 0"))
    }
}

fn non_negative(field: &str, v: f64) -> Result<(), CaseError> {
    if v.is_finite() && v >= 0.0 {
        Ok(())
    } else {
        Err(invalid(field, v, "must be a finite number >= 0"))
    }
}

fn chord_fraction(field: &str, v: f64) -> Result<(), CaseError> {
    if v.is_finite() && (0.0..=1.0).contains(&v) {
        Ok(())
    } else {
        Err(invalid(field, v, "must be a chord fraction in [0, 1] from the leading edge"))
    }
}

/// `checked`, whose field names are relative to `prefix()`: the full name is formatted only
/// for an error (a sweep validates every design's case, and again each time it builds one).
fn under(prefix: impl FnOnce() -> String, checked: Result<(), CaseError>) -> Result<(), CaseError> {
    checked.map_err(|e| match e {
        CaseError::Invalid { file, field, value, allowed, line } => {
            CaseError::Invalid { file, field: format!("{}.{field}", prefix()), value, allowed, line }
        }
        other => other,
    })
}

fn section(s: &Section) -> Result<(), CaseError> {
    positive("mass", s.mass)?;
    positive("inertia", s.inertia)?;
    chord_fraction("x_cg", s.x_cg)?;
    chord_fraction("x_ea", s.x_ea)?;
    positive("EI", s.bending_stiffness)?;
    positive("GJ", s.torsional_stiffness)
}

impl Case {
    /// Check every field against its allowed range.
    pub fn validate(&self) -> Result<(), CaseError> {
        positive("density", self.density)?;
        let w = &self.wing;
        positive("wing.semi_span", w.semi_span)?;
        positive("wing.chord", w.chord)?;
        if !(w.sweep_deg.is_finite() && w.sweep_deg.abs() < 80.0) {
            return Err(invalid("wing.sweep_deg", w.sweep_deg, "must be a finite angle in (-80, 80) degrees"));
        }
        if let Some(super::EdgeVelocityFactor::Value(e)) = w.edge_velocity_factor {
            if !(e.is_finite() && (1.0..=2.0).contains(&e)) {
                return Err(invalid("wing.edge_velocity_factor", e, "must be in [1, 2] (Jones' edge-velocity factor)"));
            }
        }
        positive("wing.lift_slope", w.lift_slope)?;
        self.validate_structure()?;
        self.validate_conditioning()?;
        self.validate_analysis()?;
        let a = &self.aero;
        if let super::KappaSource::Value(k) = a.tst_kappa {
            if !(k.is_finite() && k > 0.0 && k <= 1.5) {
                return Err(invalid("aero.tst_kappa", k, "must be a number in (0, 1.5], \"formula\" or \"vlm\""));
            }
        }
        if let Some(v) = a.deficiency_a {
            if !(v.is_finite() && (0.0..1.0).contains(&v)) {
                return Err(invalid("aero.deficiency_a", v, "must be in [0, 1)"));
            }
        }
        if let Some(v) = a.deficiency_b {
            positive("aero.deficiency_b", v)?;
        }
        Ok(())
    }

    fn validate_structure(&self) -> Result<(), CaseError> {
        let s = &self.structure;
        let uniform = [
            ("structure.mass", s.mass),
            ("structure.inertia", s.inertia),
            ("structure.x_cg", s.x_cg),
            ("structure.x_ea", s.x_ea),
            ("structure.EI", s.bending_stiffness),
            ("structure.GJ", s.torsional_stiffness),
        ];
        let span = self.wing.semi_span;
        if s.station.is_empty() {
            if let Some((name, _)) = uniform.iter().find(|(_, v)| v.is_none()) {
                return Err(invalid(name, "missing", "is required (or give [[structure.station]] rows instead)"));
            }
            under(|| "structure".into(), section(&self.section_at(0.0)))?;
        } else {
            if let Some((name, v)) = uniform.iter().find(|(_, v)| v.is_some()) {
                return Err(invalid(name, v.unwrap_or_default(), "not allowed together with [[structure.station]]: give one or the other"));
            }
            if s.station.len() < 2 {
                return Err(invalid("structure.station", s.station.len(), "needs at least 2 stations (root and tip)"));
            }
            let tol = 1e-9 * span;
            for (i, st) in s.station.iter().enumerate() {
                let prefix = || format!("structure.station.{i}");
                under(prefix, section(&st.section()))?;
                if !st.y.is_finite() {
                    return Err(invalid(&format!("{}.y", prefix()), st.y, "must be finite"));
                }
                if i > 0 && st.y <= s.station[i - 1].y {
                    return Err(invalid(&format!("{}.y", prefix()), st.y, "stations must be strictly increasing in y"));
                }
            }
            let first = s.station[0].y;
            if first.abs() > tol {
                return Err(invalid("structure.station.0.y", first, "the first station must be at the root, y = 0"));
            }
            let last = s.station.len() - 1;
            if (s.station[last].y - span).abs() > tol {
                return Err(invalid(&format!("structure.station.{last}.y"), s.station[last].y,
                    &format!("the last station must be at the tip, y = wing.semi_span = {span}")));
            }
        }
        for (i, p) in s.point_mass.iter().enumerate() {
            let prefix = || format!("structure.point_mass.{i}");
            if let SpanPosition::At(y) = p.y {
                if !(y.is_finite() && (0.0..=span).contains(&y)) {
                    return Err(invalid(&format!("{}.y", prefix()), y, &format!("must be on the span [0, {span}] m or \"tip\"")));
                }
            }
            under(prefix, non_negative("mass", p.mass))?;
            under(prefix, non_negative("inertia", p.inertia))?;
            if let Some(x) = p.x {
                under(prefix, chord_fraction("x", x))?;
            }
        }
        Ok(())
    }

    /// Refuses a structure whose stiffness and inertia ratios are beyond what f64 resolves
    /// (e.g. `GJ = 1e-300` beside `EI = 1e7`): its modes would be rounding noise.
    fn validate_conditioning(&self) -> Result<(), CaseError> {
        let s = &self.structure;
        let span = self.wing.semi_span;
        let sections: Vec<Section> = if s.station.is_empty() {
            vec![self.section_at(0.0)]
        } else {
            s.station.iter().map(Station::section).collect()
        };
        // The field of section `i`'s stiffness, named only for the error.
        let field = |i: usize, stiffness: &str| match s.station.is_empty() {
            true => format!("structure.{stiffness}"),
            false => format!("structure.station.{i}.{stiffness}"),
        };
        // (stiffness/inertia, section, "EI" or "GJ", stiffness)
        let mut values: Vec<(f64, usize, &str, f64)> = Vec::with_capacity(2 * sections.len());
        for (i, sec) in sections.iter().enumerate() {
            values.push((sec.bending_stiffness / (sec.mass * span.powi(4)), i, "EI", sec.bending_stiffness));
            values.push((sec.torsional_stiffness / (sec.inertia * span.powi(2)), i, "GJ", sec.torsional_stiffness));
        }
        let by_value = |a: &&(f64, usize, &str, f64), b: &&(f64, usize, &str, f64)| a.0.total_cmp(&b.0);
        if let (Some(low), Some(high)) = (values.iter().min_by(by_value), values.iter().max_by(by_value)) {
            let ratio = high.0 / low.0;
            if !(ratio.is_finite() && ratio <= MAX_STIFFNESS_RATIO) {
                return Err(invalid(&field(low.1, low.2), format!("{:e}", low.3), &format!(
                    "makes the chain ill-conditioned: its stiffness/inertia {:.3e} (EI/(mass·l⁴) or GJ/(inertia·l²), l = wing.semi_span = {span:e} m) is {ratio:.1e} times below {}'s {:.3e}, beyond the {MAX_STIFFNESS_RATIO:e} that f64 eigen solutions resolve (check the units)",
                    low.0, field(high.1, high.2), high.0
                )));
            }
        }
        let lightest = sections.iter().map(|sec| sec.mass).fold(f64::INFINITY, f64::min) * span;
        let least_inertia = sections.iter().map(|sec| sec.inertia).fold(f64::INFINITY, f64::min) * span;
        for (i, p) in s.point_mass.iter().enumerate() {
            for (name, value, wing) in [("mass", p.mass, lightest), ("inertia", p.inertia, least_inertia)] {
                if value / wing > MAX_POINT_MASS_RATIO {
                    return Err(invalid(&format!("structure.point_mass.{i}.{name}"), format!("{value:e}"), &format!(
                        "makes the chain ill-conditioned: more than {MAX_POINT_MASS_RATIO:e} times the wing's {wing:.3e} (least {name} per length × semi_span)"
                    )));
                }
            }
        }
        Ok(())
    }

    fn validate_analysis(&self) -> Result<(), CaseError> {
        let a = &self.analysis;
        if !(2..=MAX_SEGMENTS).contains(&a.segments) {
            return Err(invalid("analysis.segments", a.segments, &format!("must be an integer in [2, {MAX_SEGMENTS}]")));
        }
        let most = MAX_MODES.min(2 * a.segments);
        if a.modes < 1 || a.modes > most {
            return Err(invalid("analysis.modes", a.modes, &format!("must be an integer in [1, {most}] (at most 2·segments = {} and at most {MAX_MODES})", 2 * a.segments)));
        }
        if let Some(z) = a.damping_ratio {
            if !(z.is_finite() && (0.0..1.0).contains(&z)) {
                return Err(invalid("analysis.damping_ratio", z, "must be in [0, 1)"));
            }
        }
        if let Some(r) = a.speeds {
            validate_speeds("analysis.speeds", r.from, r.to, r.step).map_err(|(f, v, why)| invalid(&f, v, &why))?;
        }
        Ok(())
    }
}

/// Bound on `speeds × modes⁴` of one stability analysis. Measured on Goland p-k (README
/// benchmarks, `benches/flutter_modes.rs`): the time grows like `modes^2.6` from 10 to 20 modes
/// (it grew like `modes^3` before the Hessenberg eigenvectors), so `modes⁴` is conservative at
/// many modes. 4.8·10⁷ admits 20 modes × 300 speeds (≈ 2 s on one core of the 2-core dev VM) and
/// 10 modes × 4 800 speeds (≈ 6 s); the longest it admits are 6 modes × 37 000 speeds (≈ 12 s)
/// and 3 modes × the full [`MAX_SPEEDS`] (≈ 4 s now, 15 s before).
pub(crate) const MAX_STABILITY_WORK: f64 = 4.8e7;

/// Check that `speeds` speeds with `modes` retained modes are within `MAX_SPEEDS` and
/// `MAX_STABILITY_WORK`; on failure says what is allowed.
pub fn validate_work(speeds: usize, modes: usize) -> Result<(), String> {
    let work = speeds as f64 * (modes as f64).powi(4);
    if speeds > MAX_SPEEDS || work > MAX_STABILITY_WORK {
        let most = ((MAX_STABILITY_WORK / (modes as f64).powi(4)) as usize).min(MAX_SPEEDS);
        return Err(format!(
            "{speeds} speeds with {modes} modes is more work than one analysis is bounded to: at most {most} speeds with {modes} modes (speeds × modes⁴ <= {MAX_STABILITY_WORK:e}, at most {MAX_SPEEDS} speeds); give fewer speeds (--speeds FROM:TO:STEP or analysis.speeds) or fewer modes"
        ));
    }
    Ok(())
}

/// 1-based line of a dotted field path (`structure.station.2.EI`) in TOML text, if found.
pub(crate) fn find_line(text: &str, field: &str) -> Option<usize> {
    let mut table = String::new();
    let mut array_counts: std::collections::HashMap<String, usize> = Default::default();
    for (n, raw) in text.lines().enumerate() {
        let line = raw.split('#').next().unwrap_or("").trim();
        if let Some(h) = line.strip_prefix("[[").and_then(|l| l.strip_suffix("]]")) {
            let h = h.trim().to_owned();
            let idx = array_counts.entry(h.clone()).or_insert(0);
            table = format!("{h}.{idx}");
            *idx += 1;
            if field == table || field == h {
                return Some(n + 1);
            }
        } else if let Some(h) = line.strip_prefix('[').and_then(|l| l.strip_suffix(']')) {
            table = h.trim().to_owned();
        } else if let Some((key, _)) = line.split_once('=') {
            let key = key.trim();
            let path = if table.is_empty() { key.to_owned() } else { format!("{table}.{key}") };
            if path == field {
                return Some(n + 1);
            }
        }
    }
    None
}
