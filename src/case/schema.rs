//! The wing-case file format (TOML, serde). Field meanings follow theory.md §C and §D.

use super::speeds::SpeedRange;
use serde::{de, Deserialize, Deserializer, Serialize};

/// A wing case: geometry, structure, aerodynamic options and analysis settings.
#[derive(Clone, Debug, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct Case {
    /// Display name.
    pub name: String,
    /// Air density ρ [kg/m³].
    pub density: f64,
    /// Planform and section aerodynamics.
    pub wing: Planform,
    /// Structural properties (uniform or by stations) and point masses.
    pub structure: Structure,
    /// Aerodynamic model options (§A3, §A4).
    #[serde(default)]
    pub aero: AeroOptions,
    /// Discretisation and analysis settings.
    #[serde(default)]
    pub analysis: Analysis,
}

/// Planform data (§A1).
#[derive(Clone, Debug, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct Planform {
    /// Semi-span `l` along the elastic axis [m].
    pub semi_span: f64,
    /// Chord `c` normal to the elastic axis [m].
    pub chord: f64,
    /// Sweep angle `Λ` of the elastic axis, positive back [deg].
    #[serde(default)]
    pub sweep_deg: f64,
    /// Edge-velocity factor `e` (§A3; needed by TST/MST only): a number or `"vlm"` (§A3.3).
    pub edge_velocity_factor: Option<EdgeVelocityFactor>,
    /// Section lift slope `C̄_lα` normal to the elastic axis [1/rad].
    #[serde(default = "two_pi")]
    pub lift_slope: f64,
    /// How a swept wing is attached at the root (§A1).
    #[serde(default)]
    pub sweep_root: SweepRoot,
}

fn two_pi() -> f64 {
    std::f64::consts::TAU
}

/// Swept-root convention (§A1; uncertain in the paper, so a named option).
#[derive(Clone, Copy, Debug, Default, Deserialize, Serialize, PartialEq, Eq)]
#[serde(rename_all = "snake_case")]
pub enum SweepRoot {
    /// The whole wing, root included, is rotated: structure unchanged (Goland, V3).
    #[default]
    Rotated,
    /// Streamwise root: torsion acts over the projected length `l cos Λ` (Pazy, V8).
    Streamwise,
}

/// Section properties per unit span (§C).
#[derive(Clone, Copy, Debug, Deserialize, Serialize, PartialEq)]
pub struct Section {
    /// Mass per unit span `m` [kg/m].
    pub mass: f64,
    /// Torsional mass moment of inertia about the CG `μ` [kg·m].
    pub inertia: f64,
    /// Centre of gravity, chord fraction from the leading edge.
    pub x_cg: f64,
    /// Elastic axis, chord fraction from the leading edge.
    pub x_ea: f64,
    /// Bending stiffness [N·m²].
    #[serde(rename = "EI")]
    pub bending_stiffness: f64,
    /// Torsional stiffness [N·m²].
    #[serde(rename = "GJ")]
    pub torsional_stiffness: f64,
}

/// The `[structure]` table: uniform section values **or** `[[structure.station]]` rows.
#[derive(Clone, Debug, Default, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct Structure {
    /// Uniform mass per unit span [kg/m].
    pub mass: Option<f64>,
    /// Uniform torsional inertia about the CG [kg·m].
    pub inertia: Option<f64>,
    /// Uniform CG chord fraction.
    pub x_cg: Option<f64>,
    /// Uniform elastic-axis chord fraction.
    pub x_ea: Option<f64>,
    /// Uniform bending stiffness [N·m²].
    #[serde(rename = "EI")]
    pub bending_stiffness: Option<f64>,
    /// Uniform torsional stiffness [N·m²].
    #[serde(rename = "GJ")]
    pub torsional_stiffness: Option<f64>,
    /// Stations, piecewise-linear in `y`, covering `0..semi_span`.
    #[serde(default)]
    pub station: Vec<Station>,
    /// Concentrated bodies at joints.
    #[serde(default)]
    pub point_mass: Vec<PointMass>,
}

/// One spanwise station of heterogeneous section data.
#[derive(Clone, Copy, Debug, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct Station {
    /// Spanwise position [m].
    pub y: f64,
    /// Mass per unit span [kg/m].
    pub mass: f64,
    /// Torsional inertia about the CG [kg·m].
    pub inertia: f64,
    /// CG chord fraction.
    pub x_cg: f64,
    /// Elastic-axis chord fraction.
    pub x_ea: f64,
    /// Bending stiffness [N·m²].
    #[serde(rename = "EI")]
    pub bending_stiffness: f64,
    /// Torsional stiffness [N·m²].
    #[serde(rename = "GJ")]
    pub torsional_stiffness: f64,
}

impl Station {
    /// The section values of this station.
    pub fn section(&self) -> Section {
        Section {
            mass: self.mass,
            inertia: self.inertia,
            x_cg: self.x_cg,
            x_ea: self.x_ea,
            bending_stiffness: self.bending_stiffness,
            torsional_stiffness: self.torsional_stiffness,
        }
    }
}

/// A concentrated body (§S3, `T_P`), lumped at the nearest joint.
#[derive(Clone, Copy, Debug, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct PointMass {
    /// Spanwise position: metres from the root, or `"tip"`.
    pub y: SpanPosition,
    /// Mass [kg].
    pub mass: f64,
    /// Torsional mass moment of inertia about its own CG [kg·m²].
    pub inertia: f64,
    /// Chordwise position, chord fraction from the leading edge (default: local `x_cg`).
    pub x: Option<f64>,
}

/// A spanwise position given as metres or as the keyword `"tip"`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum SpanPosition {
    /// Metres from the root.
    At(f64),
    /// The wing tip.
    Tip,
}

impl SpanPosition {
    /// Position in metres for a wing of the given semi-span.
    pub fn metres(self, semi_span: f64) -> f64 {
        match self {
            SpanPosition::At(y) => y,
            SpanPosition::Tip => semi_span,
        }
    }
}

impl Serialize for SpanPosition {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        match self {
            SpanPosition::At(y) => s.serialize_f64(*y),
            SpanPosition::Tip => s.serialize_str("tip"),
        }
    }
}

impl<'de> Deserialize<'de> for SpanPosition {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        number_or_keyword(d, "a spanwise position in metres or \"tip\"", SpanPosition::At, &[("tip", SpanPosition::Tip)])
    }
}

/// Deserialise a value that is either a number or one of a few keywords.
fn number_or_keyword<'de, D: Deserializer<'de>, T: Copy>(
    d: D,
    expecting: &'static str,
    number: fn(f64) -> T,
    keywords: &'static [(&'static str, T)],
) -> Result<T, D::Error> {
    struct V<T: 'static> {
        expecting: &'static str,
        number: fn(f64) -> T,
        keywords: &'static [(&'static str, T)],
    }
    impl<T: Copy> de::Visitor<'_> for V<T> {
        type Value = T;
        fn expecting(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
            f.write_str(self.expecting)
        }
        fn visit_f64<E: de::Error>(self, v: f64) -> Result<T, E> {
            Ok((self.number)(v))
        }
        fn visit_i64<E: de::Error>(self, v: i64) -> Result<T, E> {
            Ok((self.number)(v as f64))
        }
        fn visit_str<E: de::Error>(self, v: &str) -> Result<T, E> {
            self.keywords
                .iter()
                .find(|(k, _)| *k == v)
                .map(|(_, t)| *t)
                .ok_or_else(|| E::invalid_value(de::Unexpected::Str(v), &self))
        }
    }
    d.deserialize_any(V { expecting, number, keywords })
}

/// Where the tuned-strip-theory factor `κ̄` comes from (§A3.2).
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub enum KappaSource {
    /// A number given in the case.
    Value(f64),
    /// The spanwise mean of the §A3.1 formula.
    Formula,
    /// Barchain's own steady vortex lattice (§A3.2).
    #[default]
    Vlm,
}

impl Serialize for KappaSource {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        match self {
            KappaSource::Value(v) => s.serialize_f64(*v),
            KappaSource::Formula => s.serialize_str("formula"),
            KappaSource::Vlm => s.serialize_str("vlm"),
        }
    }
}

impl<'de> Deserialize<'de> for KappaSource {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        number_or_keyword(
            d,
            "a number, \"formula\" or \"vlm\"",
            KappaSource::Value,
            &[("formula", KappaSource::Formula), ("vlm", KappaSource::Vlm)],
        )
    }
}

/// Jones' edge-velocity factor `e` (§A3): a number, or the `e` that matches barchain's own
/// vortex lattice (§A3.3).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum EdgeVelocityFactor {
    /// A number given in the case.
    Value(f64),
    /// Solved so that the §A3.1 loading carries the lattice's steady lift (§A3.3).
    Vlm,
}

impl Serialize for EdgeVelocityFactor {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        match self {
            EdgeVelocityFactor::Value(v) => s.serialize_f64(*v),
            EdgeVelocityFactor::Vlm => s.serialize_str("vlm"),
        }
    }
}

impl<'de> Deserialize<'de> for EdgeVelocityFactor {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        let expecting = "wing.edge_velocity_factor: a number in [1, 2] or \"vlm\"";
        number_or_keyword(d, expecting, EdgeVelocityFactor::Value, &[("vlm", EdgeVelocityFactor::Vlm)])
    }
}

/// Spanwise MST scaling source (§A3.1).
#[derive(Clone, Copy, Debug, Default, Deserialize, Serialize, PartialEq, Eq)]
#[serde(rename_all = "snake_case")]
pub enum MstSource {
    /// The reconstructed Schrenk/Jones formula of §A3.1.
    #[default]
    Formula,
    /// The spanwise lift-slope ratio of the vortex lattice.
    Vlm,
}

/// The `[aero]` table: choices of the 3-D strip-theory corrections.
#[derive(Clone, Debug, Default, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct AeroOptions {
    /// TST factor `κ̄`: a number, `"formula"` or `"vlm"` (default `"vlm"`).
    #[serde(default)]
    pub tst_kappa: KappaSource,
    /// MST spanwise `κ(y)`: `"formula"` (default) or `"vlm"`.
    #[serde(default)]
    pub mst_kappa: MstSource,
    /// 3-D lift-deficiency pole weight `A` (default: §A4 formula).
    pub deficiency_a: Option<f64>,
    /// 3-D lift-deficiency pole `B` (default: §A4 formula).
    pub deficiency_b: Option<f64>,
}

/// The `[analysis]` table.
#[derive(Clone, Debug, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct Analysis {
    /// Number of bar-chain segments `n` (§S1).
    #[serde(default = "default_segments")]
    pub segments: usize,
    /// Number of retained coupled modes `n_r` (§S4).
    #[serde(default = "default_modes")]
    pub modes: usize,
    /// Modal structural damping ratio ς (default none).
    pub damping_ratio: Option<f64>,
    /// Default speed range of flutter analyses.
    pub speeds: Option<SpeedRange>,
}

fn default_segments() -> usize {
    200
}
fn default_modes() -> usize {
    3
}

impl Default for Analysis {
    fn default() -> Self {
        Analysis { segments: default_segments(), modes: default_modes(), damping_ratio: None, speeds: None }
    }
}
