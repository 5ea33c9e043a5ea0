//! One addressing scheme for every numeric case field: `density`, `wing.chord`,
//! `structure.EI`, `structure.station.2.GJ`, `structure.point_mass.0.mass`, `analysis.segments` …
//! used by `--set` and by sweep axes.

use super::{Case, CaseError, EdgeVelocityFactor, KappaSource, SpanPosition};

/// A mutable handle on one numeric field.
enum Slot<'a> {
    Real(&'a mut f64),
    Optional(&'a mut Option<f64>),
    Count(&'a mut usize),
    Position(&'a mut SpanPosition, f64),
    Kappa(&'a mut KappaSource),
    Edge(&'a mut Option<EdgeVelocityFactor>),
}

impl Case {
    /// Every numeric field path this case has, in file order.
    pub fn field_paths(&self) -> Vec<String> {
        field_paths(self.structure.station.len(), self.structure.point_mass.len())
    }

    fn slot(&mut self, path: &str) -> Result<Slot<'_>, CaseError> {
        // The list of known fields depends only on the station and point-mass counts: it is
        // formatted only for the error, never on the (per-design) success path.
        let counts = (self.structure.station.len(), self.structure.point_mass.len());
        let unknown_err = || CaseError::UnknownField { field: path.to_owned(), known: field_paths(counts.0, counts.1).join(", ") };
        let mut parts = [""; 4];
        let mut count = 0;
        for part in path.split('.') {
            if count == parts.len() {
                return Err(unknown_err());
            }
            parts[count] = part;
            count += 1;
        }
        let semi_span = self.wing.semi_span;
        let uses_stations = counts.0 > 0;
        let slot = match &parts[..count] {
            ["density"] => Slot::Real(&mut self.density),
            ["wing", k] => match *k {
                "semi_span" => Slot::Real(&mut self.wing.semi_span),
                "chord" => Slot::Real(&mut self.wing.chord),
                "sweep_deg" => Slot::Real(&mut self.wing.sweep_deg),
                "edge_velocity_factor" => Slot::Edge(&mut self.wing.edge_velocity_factor),
                "lift_slope" => Slot::Real(&mut self.wing.lift_slope),
                _ => return Err(unknown_err()),
            },
            ["structure", k] if !uses_stations => {
                let s = &mut self.structure;
                match *k {
                    "mass" => Slot::Optional(&mut s.mass),
                    "inertia" => Slot::Optional(&mut s.inertia),
                    "x_cg" => Slot::Optional(&mut s.x_cg),
                    "x_ea" => Slot::Optional(&mut s.x_ea),
                    "EI" => Slot::Optional(&mut s.bending_stiffness),
                    "GJ" => Slot::Optional(&mut s.torsional_stiffness),
                    _ => return Err(unknown_err()),
                }
            }
            ["structure", "station", i, k] => {
                let n = self.structure.station.len();
                let Some(st) = i.parse::<usize>().ok().filter(|&i| i < n) else {
                    return Err(unknown_err());
                };
                let st = &mut self.structure.station[st];
                match *k {
                    "y" => Slot::Real(&mut st.y),
                    "mass" => Slot::Real(&mut st.mass),
                    "inertia" => Slot::Real(&mut st.inertia),
                    "x_cg" => Slot::Real(&mut st.x_cg),
                    "x_ea" => Slot::Real(&mut st.x_ea),
                    "EI" => Slot::Real(&mut st.bending_stiffness),
                    "GJ" => Slot::Real(&mut st.torsional_stiffness),
                    _ => return Err(unknown_err()),
                }
            }
            ["structure", "point_mass", i, k] => {
                let n = self.structure.point_mass.len();
                let Some(pm) = i.parse::<usize>().ok().filter(|&i| i < n) else {
                    return Err(unknown_err());
                };
                let pm = &mut self.structure.point_mass[pm];
                match *k {
                    "y" => Slot::Position(&mut pm.y, semi_span),
                    "mass" => Slot::Real(&mut pm.mass),
                    "inertia" => Slot::Real(&mut pm.inertia),
                    "x" => Slot::Optional(&mut pm.x),
                    _ => return Err(unknown_err()),
                }
            }
            ["aero", k] => match *k {
                "tst_kappa" => Slot::Kappa(&mut self.aero.tst_kappa),
                "deficiency_a" => Slot::Optional(&mut self.aero.deficiency_a),
                "deficiency_b" => Slot::Optional(&mut self.aero.deficiency_b),
                _ => return Err(unknown_err()),
            },
            ["analysis", k] => match *k {
                "segments" => Slot::Count(&mut self.analysis.segments),
                "modes" => Slot::Count(&mut self.analysis.modes),
                "damping_ratio" => Slot::Optional(&mut self.analysis.damping_ratio),
                _ => return Err(unknown_err()),
            },
            _ => return Err(unknown_err()),
        };
        Ok(slot)
    }

    /// The current value of a numeric field. Fields that are unset and have no numeric default
    /// (an optional or `"vlm"` `edge_velocity_factor`, a `"vlm"` κ̄) are an error naming the field.
    pub fn get(&self, path: &str) -> Result<f64, CaseError> {
        let mut copy = self.clone();
        let unset = || CaseError::Invalid {
            file: Default::default(),
            field: path.to_owned(),
            value: "unset".into(),
            allowed: "has no numeric value in this case; set it in the case file first".into(),
            line: None,
        };
        match copy.slot(path)? {
            Slot::Real(v) => Ok(*v),
            Slot::Optional(v) => v.ok_or_else(unset),
            Slot::Count(v) => Ok(*v as f64),
            Slot::Position(p, span) => Ok(p.metres(span)),
            Slot::Kappa(KappaSource::Value(v)) => Ok(*v),
            Slot::Kappa(_) => Err(unset()),
            Slot::Edge(Some(EdgeVelocityFactor::Value(v))) => Ok(*v),
            Slot::Edge(_) => Err(unset()),
        }
    }

    /// Set a numeric field. Counts must be whole numbers. Range checks happen in
    /// [`Case::validate`], which callers run after all overrides.
    ///
    /// ```
    /// let path = concat!(env!("CARGO_MANIFEST_DIR"), "/cases/goland.toml");
    /// let mut case = barchain::Case::load(path.as_ref())?;
    /// let gj = case.get("structure.GJ")?;
    /// case.set("structure.GJ", 1.1 * gj)?; // torsion 10 % stiffer
    /// case.validate()?;
    /// assert!(case.set("structure.G", 1.0).is_err()); // unknown fields are refused by name
    /// # Ok::<(), barchain::CaseError>(())
    /// ```
    pub fn set(&mut self, path: &str, value: f64) -> Result<(), CaseError> {
        match self.slot(path)? {
            Slot::Real(v) => *v = value,
            Slot::Optional(v) => *v = Some(value),
            Slot::Position(p, _) => *p = SpanPosition::At(value),
            Slot::Kappa(k) => *k = KappaSource::Value(value),
            Slot::Edge(e) => *e = Some(EdgeVelocityFactor::Value(value)),
            Slot::Count(v) => {
                if !(value.is_finite() && value >= 0.0 && value.fract() == 0.0 && value <= 1e9) {
                    return Err(CaseError::Invalid {
                        file: "command line (--set, --segments, --modes)".into(),
                        field: path.to_owned(),
                        value: value.to_string(),
                        allowed: "must be a whole number".into(),
                        line: None,
                    });
                }
                *v = value as usize;
            }
        }
        Ok(())
    }
}

/// The numeric field paths of a case with `stations` stations and `point_masses` point masses,
/// in file order ([`Case::field_paths`]).
fn field_paths(stations: usize, point_masses: usize) -> Vec<String> {
    let mut paths: Vec<String> = ["density"].iter().map(|s| s.to_string()).collect();
    for k in ["semi_span", "chord", "sweep_deg", "edge_velocity_factor", "lift_slope"] {
        paths.push(format!("wing.{k}"));
    }
    const SECTION: [&str; 6] = ["mass", "inertia", "x_cg", "x_ea", "EI", "GJ"];
    if stations == 0 {
        paths.extend(SECTION.iter().map(|k| format!("structure.{k}")));
    }
    for i in 0..stations {
        paths.push(format!("structure.station.{i}.y"));
        paths.extend(SECTION.iter().map(|k| format!("structure.station.{i}.{k}")));
    }
    for i in 0..point_masses {
        for k in ["y", "mass", "inertia", "x"] {
            paths.push(format!("structure.point_mass.{i}.{k}"));
        }
    }
    for k in ["tst_kappa", "deficiency_a", "deficiency_b"] {
        paths.push(format!("aero.{k}"));
    }
    for k in ["segments", "modes", "damping_ratio"] {
        paths.push(format!("analysis.{k}"));
    }
    paths
}
