//! Wing cases: the TOML schema, validation and the one field-addressing scheme (`--set
//! structure.EI=1.2e7`) shared by the CLI and the sweep engine.

mod fields;
mod schema;
mod speeds;
mod validate;

pub use schema::{
    AeroOptions, Analysis, Case, EdgeVelocityFactor, KappaSource, MstSource, PointMass, Section, SpanPosition,
    Station, Structure, SweepRoot, Planform,
};

pub use speeds::SpeedRange;
pub(crate) use speeds::MAX_SPEEDS;
pub use validate::{validate_work, MAX_SEGMENTS};

use std::path::{Path, PathBuf};

/// Everything that can be wrong with a case, its file or an override. All are bad input.
#[derive(Debug, thiserror::Error)]
pub enum CaseError {
    /// The file could not be read.
    #[error("{file}: cannot read: {source}")]
    Io {
        /// The case file.
        file: PathBuf,
        /// The I/O error.
        source: std::io::Error,
    },
    /// TOML syntax, a missing or unknown field, or a value of the wrong type.
    #[error("{file}: {message}")]
    Parse {
        /// The case file.
        file: PathBuf,
        /// toml's message, with line and column.
        message: String,
    },
    /// A value outside its allowed range.
    #[error("{file}{line}: field `{field}` = {value}: {allowed}", line = line_suffix(*.line))]
    Invalid {
        /// The case file (or `--set` when the value came from an override).
        file: PathBuf,
        /// The field path, e.g. `structure.EI`.
        field: String,
        /// The offending value as text.
        value: String,
        /// What is allowed.
        allowed: String,
        /// 1-based line in the file, when known.
        line: Option<usize>,
    },
    /// A field path that does not exist (typo guard for `--set` and sweep axes).
    #[error("unknown case field `{field}`; numeric fields are: {known}")]
    UnknownField {
        /// The path given.
        field: String,
        /// The paths that exist for this case.
        known: String,
    },
    /// A malformed `--set` argument.
    #[error("--set `{text}`: {reason}")]
    BadOverride {
        /// The argument as given.
        text: String,
        /// What is wrong.
        reason: String,
    },
}

fn line_suffix(line: Option<usize>) -> String {
    line.map(|l| format!(":{l}")).unwrap_or_default()
}

impl Case {
    /// Read, parse and validate a case file.
    ///
    /// ```
    /// let path = concat!(env!("CARGO_MANIFEST_DIR"), "/cases/goland.toml");
    /// let case = barchain::Case::load(path.as_ref())?;
    /// assert_eq!(case.name, "Goland wing");
    /// assert_eq!(case.get("structure.GJ")?, 987_600.0); // N·m²
    /// # Ok::<(), barchain::CaseError>(())
    /// ```
    pub fn load(path: &Path) -> Result<Case, CaseError> {
        let text = std::fs::read_to_string(path)
            .map_err(|source| CaseError::Io { file: path.to_owned(), source })?;
        Case::parse(&text, path)
    }

    /// Parse and validate case text; `file` names it in errors.
    pub fn parse(text: &str, file: &Path) -> Result<Case, CaseError> {
        let case: Case = toml::from_str(text)
            .map_err(|e| CaseError::Parse { file: file.to_owned(), message: e.to_string() })?;
        case.validate().map_err(|e| e.with_file(file).locate(text))?;
        Ok(case)
    }

    /// Load a case and apply `key=value` overrides (`--set`), then validate; a value out of
    /// range is reported against the override.
    ///
    /// ```
    /// use barchain::Case;
    /// let path = concat!(env!("CARGO_MANIFEST_DIR"), "/cases/goland.toml");
    /// let case = Case::load_with_overrides(path.as_ref(), &["structure.GJ=1.1e6".into()])?;
    /// assert_eq!(case.get("structure.GJ")?, 1.1e6);
    /// let refused = Case::load_with_overrides(path.as_ref(), &["structure.GJ=-1".into()]);
    /// assert!(refused.unwrap_err().to_string().contains("structure.GJ"));
    /// # Ok::<(), barchain::CaseError>(())
    /// ```
    pub fn load_with_overrides(path: &Path, overrides: &[String]) -> Result<Case, CaseError> {
        let text = std::fs::read_to_string(path)
            .map_err(|source| CaseError::Io { file: path.to_owned(), source })?;
        let mut case: Case = toml::from_str(&text)
            .map_err(|e| CaseError::Parse { file: path.to_owned(), message: e.to_string() })?;
        let mut overridden = Vec::new();
        for text in overrides {
            let (key, value) = parse_override(text)?;
            case.set(key, value)?;
            overridden.push(key.to_owned());
        }
        case.validate().map_err(|e| match e {
            CaseError::Invalid { ref field, .. } if overridden.contains(field) => e.attributed_to_override(),
            other => other.with_file(path).locate(&text),
        })?;
        Ok(case)
    }

    /// The section properties at spanwise position `y` (uniform, or linear between stations).
    pub fn section_at(&self, y: f64) -> Section {
        let s = &self.structure;
        if s.station.is_empty() {
            return Section {
                mass: s.mass.unwrap_or(f64::NAN),
                inertia: s.inertia.unwrap_or(f64::NAN),
                x_cg: s.x_cg.unwrap_or(f64::NAN),
                x_ea: s.x_ea.unwrap_or(f64::NAN),
                bending_stiffness: s.bending_stiffness.unwrap_or(f64::NAN),
                torsional_stiffness: s.torsional_stiffness.unwrap_or(f64::NAN),
            };
        }
        let st = &s.station;
        let j = st.partition_point(|p| p.y <= y).clamp(1, st.len() - 1);
        let (a, b) = (&st[j - 1], &st[j]);
        let t = ((y - a.y) / (b.y - a.y)).clamp(0.0, 1.0);
        let lerp = |u: f64, v: f64| u + t * (v - u);
        Section {
            mass: lerp(a.mass, b.mass),
            inertia: lerp(a.inertia, b.inertia),
            x_cg: lerp(a.x_cg, b.x_cg),
            x_ea: lerp(a.x_ea, b.x_ea),
            bending_stiffness: lerp(a.bending_stiffness, b.bending_stiffness),
            torsional_stiffness: lerp(a.torsional_stiffness, b.torsional_stiffness),
        }
    }

    /// Sweep angle `Λ` [rad].
    pub(crate) fn sweep_rad(&self) -> f64 {
        self.wing.sweep_deg.to_radians()
    }
}

/// Split `key=value` into a field path and a finite number.
pub(crate) fn parse_override(text: &str) -> Result<(&str, f64), CaseError> {
    let bad = |reason: &str| CaseError::BadOverride { text: text.to_owned(), reason: reason.to_owned() };
    let (key, value) = text.split_once('=').ok_or_else(|| bad("expected FIELD=VALUE"))?;
    let value: f64 = value.trim().parse().map_err(|_| bad("the value is not a number"))?;
    Ok((key.trim(), value))
}

impl CaseError {
    fn with_file(self, file: &Path) -> CaseError {
        match self {
            CaseError::Invalid { field, value, allowed, line, .. } => {
                CaseError::Invalid { file: file.to_owned(), field, value, allowed, line }
            }
            other => other,
        }
    }

    fn attributed_to_override(self) -> CaseError {
        match self {
            CaseError::Invalid { field, value, allowed, .. } => {
                CaseError::Invalid { file: PathBuf::from("command line (--set, --segments, --modes)"), field, value, allowed, line: None }
            }
            other => other,
        }
    }

    /// Attach the line of the offending field, found in the source text.
    fn locate(self, text: &str) -> CaseError {
        match self {
            CaseError::Invalid { file, field, value, allowed, line: None } => {
                let line = validate::find_line(text, &field);
                CaseError::Invalid { file, field, value, allowed, line }
            }
            other => other,
        }
    }
}
