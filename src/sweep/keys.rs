//! Exact keys of the sweep's memo caches (`super::cache`): every case field a cached value
//! depends on, as bits, so equal keys mean equal inputs (two `f64`s are one key only when they
//! are the same number; cases are validated finite). The structs are destructured whole, so a
//! field added to the case schema fails to compile here until it is given a place in the key.

use crate::aero::StripTheory;
use crate::case::{AeroOptions, Case, EdgeVelocityFactor, KappaSource, MstSource, Planform, PointMass, SpanPosition, Station, Structure, SweepRoot};

/// A cache key under construction.
#[derive(Default)]
struct Key(Vec<u64>);

impl Key {
    fn real(&mut self, v: f64) {
        self.0.push(v.to_bits());
    }

    fn optional(&mut self, v: Option<f64>) {
        match v {
            Some(v) => self.0.extend([1, v.to_bits()]),
            None => self.0.push(0),
        }
    }

    /// A choice `tag` and its number (0 when it has none).
    fn choice(&mut self, tag: u64, v: f64) {
        self.0.extend([tag, v.to_bits()]);
    }
}

/// What a design's bar chain and modes depend on: the structure, semi-span and chord, the sweep
/// where it acts on torsion (a streamwise root's sweep angle, 0 otherwise), segments and
/// retained modes.
pub(super) fn structure_key(case: &Case) -> Vec<u64> {
    // The sweep enters the chain only through the torsion bars' length (streamwise root).
    let torsion_sweep_deg = if case.wing.sweep_root == SweepRoot::Streamwise { case.wing.sweep_deg } else { 0.0 };
    let Structure { mass, inertia, x_cg, x_ea, bending_stiffness, torsional_stiffness, station, point_mass } = &case.structure;
    let mut key = Key::default();
    key.0.extend([case.analysis.segments as u64, case.analysis.modes as u64, station.len() as u64, point_mass.len() as u64]);
    for v in [case.wing.semi_span, case.wing.chord, torsion_sweep_deg] {
        key.real(v);
    }
    for v in [mass, inertia, x_cg, x_ea, bending_stiffness, torsional_stiffness] {
        key.optional(*v);
    }
    for &Station { y, mass, inertia, x_cg, x_ea, bending_stiffness, torsional_stiffness } in station {
        for v in [y, mass, inertia, x_cg, x_ea, bending_stiffness, torsional_stiffness] {
            key.real(v);
        }
    }
    for &PointMass { y, mass, inertia, x } in point_mass {
        match y {
            SpanPosition::At(y) => key.choice(0, y),
            SpanPosition::Tip => key.choice(1, 0.0),
        }
        key.real(mass);
        key.real(inertia);
        key.optional(x);
    }
    key.0
}

/// What a design's 3-D scaling depends on: the planform, the aero options, the strip theory and
/// the number of strips.
pub(super) fn scaling_key(case: &Case, theory: StripTheory, strips: usize) -> Vec<u64> {
    let Planform { semi_span, chord, sweep_deg, edge_velocity_factor, lift_slope, sweep_root } = &case.wing;
    let AeroOptions { tst_kappa, mst_kappa, deficiency_a, deficiency_b } = &case.aero;
    let theory = match theory {
        StripTheory::Sst => 0,
        StripTheory::Tst => 1,
        StripTheory::Mst => 2,
    };
    let root = match sweep_root {
        SweepRoot::Rotated => 0,
        SweepRoot::Streamwise => 1,
    };
    let mst = match mst_kappa {
        MstSource::Formula => 0,
        MstSource::Vlm => 1,
    };
    let mut key = Key::default();
    key.0.extend([theory, strips as u64, root, mst]);
    for v in [*semi_span, *chord, *sweep_deg, *lift_slope] {
        key.real(v);
    }
    match edge_velocity_factor {
        None => key.choice(0, 0.0),
        Some(EdgeVelocityFactor::Value(e)) => key.choice(1, *e),
        Some(EdgeVelocityFactor::Vlm) => key.choice(2, 0.0),
    }
    match tst_kappa {
        KappaSource::Value(k) => key.choice(0, *k),
        KappaSource::Formula => key.choice(1, 0.0),
        KappaSource::Vlm => key.choice(2, 0.0),
    }
    key.optional(*deficiency_a);
    key.optional(*deficiency_b);
    key.0
}

#[cfg(test)]
mod tests {
    use super::*;

    const CASE: &str = r#"
name = "tapered, with a store"
density = 1.225
[wing]
semi_span = 6.0
chord = 1.8
sweep_deg = 10.0
edge_velocity_factor = 1.1
[[structure.station]]
y = 0.0
mass = 36.0
inertia = 7.5
x_cg = 0.43
x_ea = 0.33
EI = 9.8e6
GJ = 9.9e5
[[structure.station]]
y = 6.0
mass = 30.0
inertia = 6.0
x_cg = 0.42
x_ea = 0.34
EI = 8.0e6
GJ = 8.0e5
[[structure.point_mass]]
y = 3.0
mass = 10.0
inertia = 1.0
x = 0.3
[analysis]
segments = 20
modes = 3
"#;

    /// Whether changing `field` may change the bar chain and modes, or the 3-D scaling: the
    /// structure, span, chord and discretisation; the planform, aero options and strips.
    fn depends(field: &str) -> (bool, bool) {
        let structural = field.starts_with("structure.") || ["wing.semi_span", "wing.chord", "analysis.segments", "analysis.modes"].contains(&field);
        (structural, field.starts_with("wing.") || field.starts_with("aero.") || field == "analysis.segments")
    }

    #[test]
    fn a_key_changes_with_every_field_its_value_depends_on_and_with_no_other() {
        let case = Case::parse(CASE, "inline.toml".as_ref()).unwrap();
        let keys = |c: &Case| (structure_key(c), scaling_key(c, StripTheory::Tst, c.analysis.segments));
        let (structure, scaling) = keys(&case);
        for field in case.field_paths() {
            let mut changed = case.clone();
            let value = changed.get(&field).unwrap_or(1.5);
            changed.set(&field, if field.starts_with("analysis.") && field != "analysis.damping_ratio" { value + 1.0 } else { value * 0.9 + 0.01 }).unwrap();
            let (s, k) = keys(&changed);
            assert_eq!((s != structure, k != scaling), depends(&field), "{field}");
        }
        let mut streamwise = case.clone();
        streamwise.wing.sweep_root = SweepRoot::Streamwise;
        let (s, k) = keys(&streamwise);
        assert!(s != structure && k != scaling, "a streamwise root's sweep acts on torsion");
        assert_eq!(keys(&case.clone()), (structure, scaling), "equal cases, equal keys");
    }
}
