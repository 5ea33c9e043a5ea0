//! The first-order change of a design's modal model along one parameter (theory.md §G6): the
//! structure's `diag(dω²)`, `diag(d(2ςω))` from the exact mode derivatives (§G5), and the strip
//! operators' change, bilinear in the shapes plus the strip data's own change — or, where the
//! lift deficiency, the reference chord or the strip geometry move, the directional difference
//! of the modal model between `p ± h`.

use super::MODE_STEP;
use crate::aero::{motions, strip_coefficients, AeroSensitivity, ModalAero, Scaling, StripCoefficients, StripTheory, OPERATORS};
use crate::case::Case;
use crate::flutter::{Flow, ModalModel};
use crate::structure::{BarChain, ModalStructure, ModeDerivative, ModeError, ModeSensitivity};
use crate::wing::modal_model;
use crate::{Error, WingModel};
use nalgebra::{DMatrix, DVector};

/// The change of the modal model per unit parameter.
pub(super) enum ModelChange {
    /// The derivatives of the model's matrices, held in a model's shape (the lift deficiency and
    /// reference chord are unchanged; `structure.mass` and `aero.mass` are the base ones, so
    /// that the state matrix of this "model" is linear in the others, see [`Self::state_matrix`]).
    Linear { derivative: ModalModel, d_total_mass: DMatrix<f64> },
    /// The models at `p + h` and `p − h`, differenced.
    Moved(Box<[ModalModel; 2]>, f64),
}

impl ModelChange {
    /// `∂A/∂p` of the state matrix `a = A(U)` of `base` (§G6). Linear: the middle block row of
    /// `A` is `L = M⁻¹G` with `M = M_s − M_0` and `G` linear in `K_s, C_s, C_1, C_1^c, K_2^c`, so
    /// `∂L = M⁻¹(∂G − ∂M L)`; `M⁻¹∂G` is that block row of the state matrix of the model whose
    /// matrices are the derivatives and whose mass is the base one. The identity and lag-state
    /// rows do not depend on `p`.
    pub(super) fn state_matrix(&self, base: &ModalModel, flow: Flow, u: f64, a: &DMatrix<f64>) -> Option<DMatrix<f64>> {
        match self {
            ModelChange::Linear { derivative, d_total_mass } => {
                let n = base.n_modes();
                let lower = derivative.state_matrix(flow, u)?.rows(n, n).into_owned();
                let minv = base.total_mass().try_inverse()?;
                let correction = minv * d_total_mass * a.rows(n, n);
                let mut da = DMatrix::zeros(a.nrows(), a.ncols());
                da.rows_mut(n, n).copy_from(&(lower - correction));
                Some(da)
            }
            ModelChange::Moved(m, h) => Some((m[0].state_matrix(flow, u)? - m[1].state_matrix(flow, u)?) / (2.0 * h)),
        }
    }

    /// `∂P/∂p` of the divergence pencil `p = K_s⁻¹K_2^c` of `base` (§G1):
    /// `K_s⁻¹(∂K_2^c − ∂K_s P)`.
    pub(super) fn pencil(&self, base: &ModalModel, p: &DMatrix<f64>) -> Option<DMatrix<f64>> {
        match self {
            ModelChange::Linear { derivative, .. } => {
                let inverse = base.structure.stiffness.clone().try_inverse()?;
                Some(inverse * (&derivative.aero.circulatory_stiffness - &derivative.structure.stiffness * p))
            }
            ModelChange::Moved(m, h) => Some((super::root::divergence_pencil(&m[0])? - super::root::divergence_pencil(&m[1])?) / (2.0 * h)),
        }
    }
}

/// One design's model prepared for the changes along every parameter: the mode derivatives'
/// factors (§G5) and the strip operators' sensitivity, each made on first use.
pub(super) struct Linearisation<'a> {
    wing: &'a WingModel,
    theory: StripTheory,
    /// The strip operators the flow's state matrix and the divergence pencil read (§F1):
    /// `M_0`, `C_1`, `K_2^c` and `C_1^c` (unsteady) or its SQU form; the other's change is zero.
    used: [bool; OPERATORS],
    modes: Option<Result<ModeSensitivity, ModeError>>,
    aero: Option<AeroSensitivity>,
}

impl<'a> Linearisation<'a> {
    pub(super) fn new(wing: &'a WingModel, theory: StripTheory, flow: Flow) -> Linearisation<'a> {
        Linearisation { wing, theory, used: [true, true, flow == Flow::Unsteady, flow == Flow::Squ, true], modes: None, aero: None }
    }

    /// The model's change along the parameter whose cases at `p ± h` are `moved`, or why it has
    /// none (`Ok(Err(reason))`: the mode derivatives are singular, or the modes move too far over
    /// the step for the model to be smooth at its scale, §G6).
    pub(super) fn change(&mut self, moved: &[Case; 2], h: f64) -> Result<Result<ModelChange, String>, Error> {
        let base = self.wing;
        let chains = [0, 1].map(|i| BarChain::from_case(&moved[i], moved[i].analysis.segments));
        let modes = if chains.iter().all(|c| *c == base.chain) {
            None
        } else {
            let sensitivity = match self.modes.get_or_insert_with(|| base.modes.sensitivity(&base.chain)) {
                Ok(s) => s,
                Err(_) => return Ok(Err("the Nelson system of the mode derivatives is singular (an exactly repeated natural frequency, §G5)".into())),
            };
            let d = sensitivity.derivative(&chains[0], &chains[1], h);
            let outside = &d.shapes - &base.modes.shapes * &d.in_span;
            if let Some(r) = (0..d.omega_sq.len()).find(|&r| h * outside.column(r).norm() > MODE_STEP * base.modes.shapes.column(r).norm()) {
                return Ok(Err(format!("mode {} leaves the retained span by more than {MODE_STEP:.0e} of itself over the step (the retained set about to change, §G6)", base.modes.info[r].label)));
            }
            Some(d)
        };
        let geometry = |c: &BarChain| c.segments.iter().zip(&base.chain.segments).all(|(a, b)| a.length == b.length && a.y_mid == b.y_mid);
        let same_planform = |c: &Case| c.wing == base.case.wing && c.aero == base.case.aero;
        let fixed = chains.iter().all(geometry);
        let scalings = match fixed && moved.iter().all(same_planform) {
            true => [base.scaling.clone(), base.scaling.clone()],
            false => [Scaling::for_case(&moved[0], self.theory, &y_mid(&chains[0]))?, Scaling::for_case(&moved[1], self.theory, &y_mid(&chains[1]))?],
        };
        let linear = fixed
            && scalings.iter().all(|s| s.lift_deficiency == base.scaling.lift_deficiency)
            && moved.iter().all(|c| c.wing.chord == base.case.wing.chord);
        if !linear {
            let [plus, minus] = [0, 1].map(|i| {
                let t = if i == 0 { h } else { -h };
                let stepped = modes.as_ref().map_or_else(|| base.modes.clone(), |d| base.modes.stepped(d, t));
                let model = modal_model(&moved[i], &chains[i], &stepped, &scalings[i]);
                match &modes {
                    Some(d) => congruent(&model, &(DMatrix::identity(d.in_span.nrows(), d.in_span.ncols()) - &d.in_span * t)),
                    None => model,
                }
            });
            return Ok(Ok(ModelChange::Moved(Box::new([plus, minus]), h)));
        }
        let data_moves = chains.iter().any(|c| c.segments.iter().zip(&base.chain.segments).any(|(a, b)| a.x_ea_fraction != b.x_ea_fraction))
            || moved.iter().any(|c| c.density != base.case.density || !same_planform(c))
            || scalings.iter().any(|s| s.kappa != base.scaling.kappa);
        let d_coefficients = data_moves.then(|| {
            let [plus, minus] = [0, 1].map(|i| strip_coefficients(&moved[i], &chains[i], &scalings[i]));
            difference(&plus, &minus, h)
        });
        let aero = self.aero.get_or_insert_with(|| AeroSensitivity::new(&strip_coefficients(&base.case, &base.chain, &base.scaling), motions(&base.chain, &base.modes.shapes), self.used));
        let d_motion = modes.as_ref().map(|d| motions(&base.chain, &d.shapes));
        let [m0, c1, c1c, c1c_squ, k2c] = aero.derivative(d_motion.as_ref(), d_coefficients.as_deref());
        let structure = structure_derivative(base, moved, modes.as_ref(), h);
        let model = &base.model;
        let zero = DMatrix::zeros(model.n_modes(), model.n_modes());
        let s = modes.as_ref().map_or_else(|| zero.clone(), |d| d.in_span.clone());
        let moved_in_span = |x: &DMatrix<f64>, dx: &DMatrix<f64>| dx - s.transpose() * x - x * &s;
        let operator = |k: usize, x: &DMatrix<f64>, dx: &DMatrix<f64>| if self.used[k] { moved_in_span(x, dx) } else { zero.clone() };
        let d_total_mass = moved_in_span(&model.structure.mass, &zero) - moved_in_span(&model.aero.mass, &m0);
        let derivative = ModalModel::new(
            ModalStructure {
                stiffness: moved_in_span(&model.structure.stiffness, &structure.stiffness),
                damping: moved_in_span(&model.structure.damping, &structure.damping),
                ..structure
            },
            ModalAero {
                mass: model.aero.mass.clone(),
                damping: moved_in_span(&model.aero.damping, &c1),
                circulatory_damping: operator(2, &model.aero.circulatory_damping, &c1c),
                circulatory_damping_squ: operator(3, &model.aero.circulatory_damping_squ, &c1c_squ),
                circulatory_stiffness: moved_in_span(&model.aero.circulatory_stiffness, &k2c),
                lift_deficiency: model.aero.lift_deficiency.clone(),
                reference_chord_m: model.aero.reference_chord_m,
            },
        );
        Ok(Ok(ModelChange::Linear { derivative, d_total_mass }))
    }
}

/// `model` in the basis `R T` of its modes `R` (a congruence of every matrix: `X → TᵀXT`).
fn congruent(model: &ModalModel, t: &DMatrix<f64>) -> ModalModel {
    let c = |x: &DMatrix<f64>| t.transpose() * x * t;
    let (s, a) = (&model.structure, &model.aero);
    ModalModel::new(
        ModalStructure { mass: c(&s.mass), stiffness: c(&s.stiffness), damping: c(&s.damping), ..s.clone() },
        ModalAero {
            mass: c(&a.mass),
            damping: c(&a.damping),
            circulatory_damping: c(&a.circulatory_damping),
            circulatory_damping_squ: c(&a.circulatory_damping_squ),
            circulatory_stiffness: c(&a.circulatory_stiffness),
            ..a.clone()
        },
    )
}

fn y_mid(chain: &BarChain) -> Vec<f64> {
    chain.segments.iter().map(|s| s.y_mid).collect()
}

/// `(plus − minus)/(2h)` of strip coefficients.
fn difference(plus: &[StripCoefficients], minus: &[StripCoefficients], h: f64) -> Vec<StripCoefficients> {
    plus.iter().zip(minus).map(|(p, m)| std::array::from_fn(|k| std::array::from_fn(|a| std::array::from_fn(|b| (p[k][a][b] - m[k][a][b]) / (2.0 * h))))).collect()
}

/// The reduced structure's derivative (§G6): `M_s = I` stays (mass-normalised modes), so the
/// mass is the base one (see [`ModelChange::Linear`]); `dK_s = diag(dω²)`,
/// `dC_s = diag(2(dς ω + ς dω))` with `dω = dω²/(2ω)`.
fn structure_derivative(base: &WingModel, moved: &[Case; 2], modes: Option<&ModeDerivative>, h: f64) -> ModalStructure {
    let ratio = |c: &Case| c.analysis.damping_ratio.unwrap_or(0.0);
    let (zeta, d_zeta) = (ratio(&base.case), (ratio(&moved[0]) - ratio(&moved[1])) / (2.0 * h));
    let omega = &base.modes.omega;
    let d_omega_sq: Vec<f64> = modes.map_or_else(|| vec![0.0; omega.len()], |d| d.omega_sq.clone());
    let diagonal = |f: &dyn Fn(usize) -> f64| DMatrix::from_diagonal(&DVector::from_iterator(omega.len(), (0..omega.len()).map(f)));
    ModalStructure {
        frequencies_rad_s: omega.clone(),
        labels: base.model.structure.labels.clone(),
        mass: base.model.structure.mass.clone(),
        stiffness: diagonal(&|r| d_omega_sq[r]),
        damping: diagonal(&|r| 2.0 * (d_zeta * omega[r] + zeta * d_omega_sq[r] / (2.0 * omega[r]))),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::gradient::Parameter;

    fn goland() -> WingModel {
        let case = Case::load(concat!(env!("CARGO_MANIFEST_DIR"), "/cases/goland.toml").as_ref()).unwrap();
        WingModel::build(&case, StripTheory::Sst).unwrap()
    }

    #[test]
    fn linear_change_equals_the_difference_of_the_models_at_p_plus_minus_h() {
        // The analytic change (bilinear strip operators, diag dω², M⁻¹(∂G − ∂M L)) against the
        // directional difference of whole modal models built at p ± h on the first-order modes
        // (the route of §G5, O(h²) ≈ 1e-8), both in the basis transported out of the retained
        // span: state matrix at 150 m/s and divergence pencil.
        let wing = goland();
        let mut lin = Linearisation::new(&wing, StripTheory::Sst, Flow::Unsteady);
        let sensitivity = wing.modes.sensitivity(&wing.chain).unwrap();
        for name in ["structure.EI", "structure.GJ", "structure.mass+structure.inertia", "structure.x_cg", "structure.x_ea", "density", "wing.sweep_deg"] {
            let p = Parameter::parse(name, &wing.case).unwrap();
            let h = p.step(&wing.case).unwrap();
            let moved = [p.moved(&wing.case, h).unwrap(), p.moved(&wing.case, -h).unwrap()];
            let change = lin.change(&moved, h).unwrap().unwrap();
            assert!(matches!(change, ModelChange::Linear { .. }), "{name}: the analytic route");
            let chains = [0, 1].map(|i| BarChain::from_case(&moved[i], moved[i].analysis.segments));
            let d = sensitivity.derivative(&chains[0], &chains[1], h);
            let models = [0, 1].map(|i| {
                let scaling = Scaling::for_case(&moved[i], StripTheory::Sst, &y_mid(&chains[i])).unwrap();
                let t = if i == 0 { h } else { -h };
                let model = modal_model(&moved[i], &chains[i], &wing.modes.stepped(&d, t), &scaling);
                // In the basis whose first-order change leaves the retained span (§G6).
                congruent(&model, &(DMatrix::identity(3, 3) - &d.in_span * t))
            });
            let reference = ModelChange::Moved(Box::new(models), h);
            let a = wing.model.state_matrix(Flow::Unsteady, 150.0).unwrap();
            let pencil = crate::gradient::root::divergence_pencil(&wing.model).unwrap();
            // Relative to the derivative, floored at 1e-3 of the matrix per unit relative change of
            // the parameter's natural scale (the pencil does not depend on a mass scaling at all:
            // ∂P = 0, and both sides are O(h²) ≈ 1e-8 of the matrix there).
            let natural = h / crate::gradient::RELATIVE_STEP;
            for (what, got, want, of) in [
                ("∂A", change.state_matrix(&wing.model, Flow::Unsteady, 150.0, &a).unwrap(), reference.state_matrix(&wing.model, Flow::Unsteady, 150.0, &a).unwrap(), a.amax()),
                ("∂P", change.pencil(&wing.model, &pencil).unwrap(), reference.pencil(&wing.model, &pencil).unwrap(), pencil.amax()),
            ] {
                let err = (&got - &want).amax() / want.amax().max(1e-3 * of / natural);
                assert!(err < 1e-5, "{name} {what}: analytic vs difference of models {err:e}");
            }
        }
    }

    #[test]
    fn singular_mode_derivatives_are_a_reason_not_an_error() {
        // An exactly zero pivot of the Nelson system (an exactly repeated frequency, §G5) gives a
        // reason for `gradient_nonsmooth`, never an error that would end the analysis.
        let wing = goland();
        let mut lin = Linearisation { wing: &wing, theory: StripTheory::Sst, used: [true; OPERATORS], modes: Some(Err(ModeError::Singular)), aero: None };
        let p = Parameter::parse("structure.GJ", &wing.case).unwrap();
        let h = p.step(&wing.case).unwrap();
        let moved = [p.moved(&wing.case, h).unwrap(), p.moved(&wing.case, -h).unwrap()];
        let why = lin.change(&moved, h).expect("no error").err().expect("a reason");
        assert!(why.contains("singular"), "{why}");
        // Density does not move the modes: its change needs no mode derivative.
        let p = Parameter::parse("density", &wing.case).unwrap();
        let h = p.step(&wing.case).unwrap();
        assert!(lin.change(&[p.moved(&wing.case, h).unwrap(), p.moved(&wing.case, -h).unwrap()], h).unwrap().is_ok());
    }
}
