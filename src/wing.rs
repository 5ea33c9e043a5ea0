//! The single-analysis pipeline: case → bar chain → modes → 3-D scaling → modal model (§F1).

use crate::aero::{modal_model, AeroError, Scaling, StripTheory};
use crate::case::{Case, CaseError};
use crate::flutter::{FlutterError, ModalModel};
use crate::structure::{BarChain, ModeError, ModeSolver, Modes};

/// Any failure of an analysis, with its exit code.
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
    /// Bad command-line input not tied to a case field.
    #[error("{0}")]
    Usage(String),
    /// Output could not be written.
    #[error("{0}")]
    Output(String),
    /// An analysis produced a non-finite number (never printed at exit 0).
    #[error("analysis failed: {0}")]
    NonFinite(String),
    /// A sweep failed (spec, dataset, resume, shard, merge).
    #[error(transparent)]
    Sweep(#[from] crate::sweep::SweepError),
}

impl Error {
    /// 2 for bad input (case, refused aero model, usage, spec, run setting, output location,
    /// a locked output, a refused resume or merge), 1 for an analysis or I/O that fails; 0 for
    /// a `--resume` of a finished dataset (nothing to do).
    pub fn exit_code(&self) -> u8 {
        use crate::sweep::SweepError as S;
        match self {
            Error::Case(_) | Error::Aero(_) | Error::Usage(_) => 2,
            Error::Sweep(S::AlreadyComplete { .. }) => 0,
            Error::Sweep(
                S::Parse { .. } | S::Invalid { .. } | S::Setting { .. } | S::Output { .. } | S::Locked { .. } | S::Dataset { .. },
            ) => 2,
            _ => 1,
        }
    }
}

/// Refuses non-finite `values` of an output (`what` names it): a result with NaN or ∞ in it is
/// a failed analysis ([`Error::NonFinite`], exit 1), never printed as a success.
pub fn ensure_finite(what: &str, values: impl IntoIterator<Item = f64>) -> Result<(), Error> {
    match values.into_iter().find(|v| !v.is_finite()) {
        Some(bad) => Err(Error::NonFinite(format!("{what} came out as {bad}: the case is beyond what the solvers resolve"))),
        None => Ok(()),
    }
}

/// A wing ready for stability analysis.
#[derive(Clone, Debug)]
pub struct Wing {
    /// The case it came from.
    pub case: Case,
    /// Its bar chain.
    pub chain: BarChain,
    /// Its retained natural modes.
    pub modes: Modes,
    /// The 3-D scaling used.
    pub scaling: Scaling,
    /// The reduced model.
    pub model: ModalModel,
}

impl Wing {
    /// Discretise, extract `case.analysis.modes` modes (banded solver) and build the modal
    /// model for a strip theory.
    pub fn build(case: &Case, theory: StripTheory) -> Result<Wing, Error> {
        Wing::assemble(case, theory, None, None)
    }

    /// The wing of a nearby `case` (a perturbed design, theory.md §G2): like [`Wing::build`], but
    /// the modes of `self` are reused when the bar chain is unchanged (aero and density fields)
    /// and otherwise continued from them ([`Modes::near`], smooth in the design), and the 3-D
    /// scaling is reused when the planform, aero options and strips are unchanged.
    /// `theory` must be the one `self` was built with.
    pub fn rebuild(&self, case: &Case, theory: StripTheory) -> Result<Wing, Error> {
        Wing::assemble(case, theory, Some(self), None)
    }

    /// [`Wing::rebuild`] with the modes of the nearby `case` given (continued along their
    /// derivatives, theory.md §G5) instead of solved.
    pub fn rebuild_with(&self, case: &Case, theory: StripTheory, modes: Modes) -> Result<Wing, Error> {
        Wing::assemble(case, theory, Some(self), Some(modes))
    }

    fn assemble(case: &Case, theory: StripTheory, near: Option<&Wing>, given: Option<Modes>) -> Result<Wing, Error> {
        let chain = BarChain::from_case(case, case.analysis.segments);
        let count = case.analysis.modes;
        let modes = match (given, near) {
            (Some(modes), _) => modes,
            (None, Some(w)) if w.modes.omega.len() == count && w.chain == chain => w.modes.clone(),
            (None, Some(w)) if w.modes.omega.len() == count && w.chain.len() == chain.len() => w.modes.near(&chain)?,
            _ => Modes::compute(&chain, count, ModeSolver::Banded)?,
        };
        let y_mid: Vec<f64> = chain.segments.iter().map(|s| s.y_mid).collect();
        let same_strips = |w: &Wing| w.chain.segments.iter().map(|s| s.y_mid).eq(y_mid.iter().copied());
        let scaling = match near {
            Some(w) if w.case.wing == case.wing && w.case.aero == case.aero && same_strips(w) => w.scaling.clone(),
            _ => Scaling::for_case(case, theory, &y_mid)?,
        };
        let model = modal_model(case, &chain, &modes, &scaling);
        Ok(Wing { case: case.clone(), chain, modes, scaling, model })
    }
}
