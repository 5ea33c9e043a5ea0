//! The argument groups the analysis commands share — the case file with its overrides
//! ([`CaseArgs`]) and the study: strip theory, airload, method, speeds ([`StudyArgs`]) — and the
//! case-file help every analysis command prints.

use barchain::aero::StripTheory;
use barchain::case::{Case, CaseError, SpeedRange};
use barchain::flutter::{Flow, Method};
use barchain::Error;
use clap::{Args, ValueEnum};
use std::path::PathBuf;

/// The case file, in the help of every command that reads one.
pub const CASE_HELP: &str = "\
CASE FILE (TOML; chord fractions from the leading edge, SI units):
  name, density [kg/m³]
  [wing]       semi_span [m], chord [m], sweep_deg [deg] (0), edge_velocity_factor = number | \"vlm\" (TST/MST),
               lift_slope [1/rad] (2π), sweep_root = \"rotated\" | \"streamwise\" (rotated)
  [structure]  mass [kg/m], inertia [kg·m, per unit span, about the CG], x_cg, x_ea [chord
               fractions], EI, GJ [N·m²]
               or [[structure.station]] rows (y [m] plus the same fields; linear in y; 0..semi_span)
  [[structure.point_mass]]  y [m] or \"tip\", mass [kg], inertia [kg·m², about its own CG],
               x [chord fraction] (default: the local x_cg); lumped at the nearest joint
  [aero]       tst_kappa = number | \"formula\" | \"vlm\" (vlm), mst_kappa = \"formula\" | \"vlm\",
               deficiency_a, deficiency_b (3-D lift deficiency; default §A4 formulas)
  [analysis]   segments (200), modes (3), damping_ratio (none), speeds = {from, to, step} [m/s]
Any numeric field can be overridden: --set structure.EI=1.2e7 (repeatable);
station and point-mass fields are addressed as structure.station.2.GJ, structure.point_mass.0.mass.
Exit codes: 0 ok, 2 bad input, 1 analysis failure.";

/// The case file and its overrides, shared by every analysis command.
#[derive(Args)]
pub struct CaseArgs {
    /// Wing case file (TOML).
    pub case: PathBuf,
    /// Bar-chain segments n (overrides analysis.segments; default 200).
    #[arg(long)]
    segments: Option<usize>,
    /// Retained coupled modes (overrides analysis.modes; default 3).
    #[arg(long)]
    modes: Option<usize>,
    /// Override a numeric case field in its file's units, e.g. --set structure.EI=1.2e7 [N·m²] (repeatable).
    #[arg(long = "set", value_name = "FIELD=VALUE")]
    overrides: Vec<String>,
}

impl CaseArgs {
    /// Reads the case, applies `--set`, `--segments`, `--modes` and validates it.
    pub fn load(&self) -> Result<Case, CaseError> {
        let mut overrides = self.overrides.clone();
        if let Some(n) = self.segments {
            overrides.push(format!("analysis.segments={n}"));
        }
        if let Some(k) = self.modes {
            overrides.push(format!("analysis.modes={k}"));
        }
        Case::load_with_overrides(&self.case, &overrides)
    }

    /// Whether any of `--set`, `--segments`, `--modes` is given.
    pub fn has_overrides(&self) -> bool {
        !self.overrides.is_empty() || self.segments.is_some() || self.modes.is_some()
    }
}

/// What a stability study is solved with: strip theory, airload, method and speeds (`flutter`,
/// `section`; `section` narrows `--aero` to sst and tst).
#[derive(Args)]
pub struct StudyArgs {
    /// Strip theory: sst (2-D), tst (uniform κ̄), mst (spanwise κ(y)).
    #[arg(long, value_enum, default_value = "sst")]
    pub aero: StripTheory,
    /// Airload: unsteady (C(k), lag states) or squ (simplified quasi-unsteady).
    #[arg(long, value_enum, default_value = "unsteady")]
    pub flow: Flow,
    /// Method: pk (unsteady), p (squ), ss (lag-state p method, unsteady). Default: pk for unsteady, p for squ.
    #[arg(long, value_enum)]
    pub method: Option<Method>,
    /// Speeds FROM:TO:STEP [m/s]. Default: the case's analysis.speeds, else 1 : (2 × divergence or 400) : 1.
    #[arg(long, value_name = "FROM:TO:STEP")]
    pub speeds: Option<SpeedRange>,
}

impl StudyArgs {
    /// The stability method: `--method`, or the flow's default ([`barchain::study::method_for`]).
    pub fn method(&self) -> Result<Method, Error> {
        barchain::study::method_for(self.method, self.flow)
    }

    /// The aero, flow and method names as written on the command line (for reports).
    pub fn names(&self, method: Method) -> [String; 3] {
        [name(self.aero), name(self.flow), name(method)]
    }
}

/// A value's name on the command line (`sst`, `unsteady`, `pk` …).
pub fn name(value: impl ValueEnum) -> String {
    value.to_possible_value().map(|v| v.get_name().to_owned()).unwrap_or_default()
}
