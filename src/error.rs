//! The library's error of one analysis (case, modes, aerodynamics, solvers, a request the
//! analysis does not accept, a result that is not finite). It carries no exit codes: the
//! command line decides those (`src/bin/barchain/error.rs`), from [`Error::is_bad_input`].
//! The sweep layer has its own error, [`crate::sweep::SweepError`], which wraps this one.

use crate::aero::AeroError;
use crate::case::CaseError;
use crate::flutter::FlutterError;
use crate::structure::ModeError;

/// Any failure of an analysis.
#[derive(Debug, thiserror::Error)]
pub enum Error {
    /// Bad case input.
    #[error(transparent)]
    Case(#[from] CaseError),
    /// Mode extraction failed.
    #[error("mode extraction failed: {0}")]
    Modes(#[from] ModeError),
    /// The aerodynamic model was refused.
    #[error("aerodynamics: {0}")]
    Aero(#[from] AeroError),
    /// A stability solver failed.
    #[error("stability analysis failed: {0}")]
    Flutter(#[from] FlutterError),
    /// A request the analysis does not accept (a speed grid, a method for a flow, a station, an
    /// incidence …), not tied to a case field; the message names the value and what is allowed.
    #[error("{0}")]
    Invalid(String),
    /// Output could not be written or serialised.
    #[error("{0}")]
    Output(String),
    /// An analysis produced a non-finite number (never printed as a success).
    #[error("analysis failed: {0}")]
    NonFinite(String),
}

impl Error {
    /// Whether the caller's input is at fault (a case, a refused aerodynamic model, a request
    /// outside what is accepted) rather than the analysis or the output failing.
    pub fn is_bad_input(&self) -> bool {
        matches!(self, Error::Case(_) | Error::Aero(_) | Error::Invalid(_))
    }
}

/// Refuses non-finite `values` of an output (`what` names it): a result with NaN or ∞ in it is
/// a failed analysis ([`Error::NonFinite`]), never printed as a success.
pub fn ensure_finite(what: &str, values: impl IntoIterator<Item = f64>) -> Result<(), Error> {
    match values.into_iter().find(|v| !v.is_finite()) {
        Some(bad) => Err(Error::NonFinite(format!("{what} came out as {bad}: the case is beyond what the solvers resolve"))),
        None => Ok(()),
    }
}
