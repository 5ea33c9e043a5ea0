//! The single-analysis pipeline: case → bar chain → modes → 3-D scaling → modal model (§F1).

use crate::aero::{modal_aero, Scaling, StripTheory};
use crate::case::Case;
use crate::flutter::ModalModel;
use crate::structure::{BarChain, ModalStructure, ModeSolver, Modes};
use crate::Error;

/// The modal model of a case (§F1): its structure reduced onto `modes` (with the case's modal
/// damping ratio) coupled with the strip-theory airload on the same modes, scaled by `scaling`.
pub fn modal_model(case: &Case, chain: &BarChain, modes: &Modes, scaling: &Scaling) -> ModalModel {
    let structure = ModalStructure::from_modes(modes, case.analysis.damping_ratio.unwrap_or(0.0));
    ModalModel::new(structure, modal_aero(case, chain, modes, scaling))
}

/// A wing ready for stability analysis.
#[derive(Clone, Debug)]
pub struct WingModel {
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

impl WingModel {
    /// Discretise, extract `case.analysis.modes` modes (banded solver) and build the modal
    /// model for a strip theory.
    ///
    /// ```
    /// use barchain::{Case, StripTheory, WingModel};
    /// let path = concat!(env!("CARGO_MANIFEST_DIR"), "/cases/goland.toml");
    /// let wing = WingModel::build(&Case::load(path.as_ref())?, StripTheory::Sst)?;
    /// let first = &wing.modes.info[0];
    /// assert_eq!(first.label, "1B"); // theory.md §V: 7.85 Hz uncoupled, lower with the CG offset
    /// assert!((7.0..8.0).contains(&first.frequency_hz));
    /// # Ok::<(), barchain::Error>(())
    /// ```
    pub fn build(case: &Case, theory: StripTheory) -> Result<WingModel, Error> {
        WingModel::assemble(case, theory, None)
    }

    /// The wing of a nearby `case` (a perturbed design, theory.md §G2): like [`WingModel::build`], but
    /// the modes of `self` are reused when the bar chain is unchanged (aero and density fields)
    /// and otherwise continued from them ([`Modes::near`], smooth in the design), and the 3-D
    /// scaling is reused when the planform, aero options and strips are unchanged.
    /// `theory` must be the one `self` was built with.
    pub fn rebuild(&self, case: &Case, theory: StripTheory) -> Result<WingModel, Error> {
        WingModel::assemble(case, theory, Some(self))
    }

    fn assemble(case: &Case, theory: StripTheory, near: Option<&WingModel>) -> Result<WingModel, Error> {
        let count = case.analysis.modes;
        let chain = BarChain::from_case(case, case.analysis.segments);
        let modes = match near {
            Some(w) if w.modes.omega.len() == count && w.chain == chain => w.modes.clone(),
            Some(w) if w.modes.omega.len() == count && w.chain.len() == chain.len() => w.modes.near(&chain)?,
            _ => Modes::compute(&chain, count, ModeSolver::Banded)?,
        };
        let y_mid: Vec<f64> = chain.segments.iter().map(|s| s.y_mid).collect();
        let same_strips = |w: &WingModel| w.chain.segments.iter().map(|s| s.y_mid).eq(y_mid.iter().copied());
        let scaling = match near {
            Some(w) if w.case.wing == case.wing && w.case.aero == case.aero && same_strips(w) => w.scaling.clone(),
            _ => Scaling::for_case(case, theory, &y_mid)?,
        };
        let model = modal_model(case, &chain, &modes, &scaling);
        Ok(WingModel { case: case.clone(), chain, modes, scaling, model })
    }
}
