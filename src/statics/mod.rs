//! Static aeroelastic response of the bar chain and the quasi-linear static-displacement effects
//! on its torsional inertia (theory.md §N).
//!
//! The steady problem is solved in the physical bar-chain coordinates `(φ_i, θ_i)` with steady
//! strip theory (§A2 with `C = 1`, no motion terms) and the case's 3-D scaling `κ_i` (§A3):
//! per unit span of strip `i` the lift at the aerodynamic centre is
//! `L_i = κ_i ρ Ū² b C̄_lα (θ_i − φ_i tan Λ + α)` (`b = c̄/2`, so `ρŪ²b = q̄ c̄`) and the moment
//! about the elastic axis is `−x_AC,i L_i`. Here `α` is a rigid incidence of every section in
//! the plane normal to the elastic axis, added to `θ` (for `Λ = 0` it is the root angle of
//! attack; a streamwise aircraft incidence `α_s` of a swept wing corresponds to `α = α_s / cos Λ`).
//!
//! Instead of assembling the dense `2n × 2n` system `(K − U² A) x = U² a α`, the equilibrium of
//! each joint is marched along the span (§S2: the spring at the inboard joint of segment `j`
//! carries the moment and torque of every load outboard of that joint):
//! `k^φ_j (φ_j − φ_{j−1}) = B_j`, `k^θ_j (θ_j − θ_{j−1}) = T_j`, with the shear `F_j`, bending
//! moment `B_j` and torque `T_j` at the inboard joint of segment `j` obtained from those of
//! segment `j + 1` by `F_j = F_{j+1} + l_j L_j`, `T_j = T_{j+1} − x_AC,j l_j L_j`,
//! `B_j = B_{j+1} + l_j F_{j+1} + l_j² L_j / 2`. Marching outward from guessed root values
//! `(F_1, B_1, T_1)` and imposing the free tip (`F = B = T = 0` beyond the last segment) is a
//! 3 × 3 linear problem: O(n) per solve for any `n`, exact for the discrete chain (the tests
//! check it against the dense system). The same 3 × 3 matrix is singular exactly when
//! `K − U² A` is: its determinant locates the full-order static divergence.

mod quasi_linear;
mod range;

pub use range::{linear_range_warning, DefaultSpeeds};
pub use quasi_linear::{effective_inertia_increments, quasi_linear_flutter, QuasiLinear, QuasiLinearOptions, QuasiLinearResult, WindOffPoint};

use crate::aero::{Scaling, StripTheory};
use crate::case::Case;
use crate::structure::{BarChain, ModeError};
use crate::Error;
use nalgebra::{Matrix3, Vector3};

/// Refinement passes of the 3 × 3 shooting solve (each re-marches the chain with the
/// corrected root values; two suffice for round-off, a third is a safeguard).
const MAX_REFINEMENTS: usize = 3;
/// Bisection steps of the divergence search (in speed; 200 halvings reach f64 resolution).
const MAX_BISECTIONS: usize = 200;
/// Divergence scan: steps per reference speed and number of reference speeds scanned.
const SCAN_STEPS_PER_SCALE: usize = 100;
const SCAN_SCALES: usize = 20;

/// The steady aeroelastic problem of one wing (§N): the chain's springs and the steady strip
/// loads, with its full-order divergence speed.
#[derive(Clone, Debug)]
pub struct StaticProblem {
    /// Segment lengths `l_i` \[m\].
    lengths: Vec<f64>,
    /// Flexural springs `k^φ_i` [N·m].
    bending_springs: Vec<f64>,
    /// Torsional springs `k^θ_i` [N·m].
    torsion_springs: Vec<f64>,
    /// Steady lift per unit span per `U²` and per radian of incidence:
    /// `g_i = κ_i ρ b C̄_lα cos² Λ` [kg/m²].
    pub lift_gain: Vec<f64>,
    /// Aerodynamic-centre offsets aft of the elastic axis `x_AC,i` \[m\] (§C).
    pub x_ac: Vec<f64>,
    /// `tan Λ`.
    pub tan_sweep: f64,
    /// Spanwise positions of the segment midpoints \[m\].
    pub y_mid: Vec<f64>,
    /// Full-order static divergence speed [m/s] (`det(K − U² A) = 0`), if one exists below
    /// the scanned range (see [`StaticProblem::divergence_scan_limit_m_s`]).
    pub divergence_m_s: Option<f64>,
    /// Upper end of the divergence scan [m/s]: "no divergence" means none below this.
    pub divergence_scan_limit_m_s: f64,
}

/// The static aeroelastic state of the wing at one speed and incidence (§N).
#[derive(Clone, Debug, PartialEq)]
pub struct StaticResponse {
    /// Free-stream speed `U` [m/s].
    pub speed_m_s: f64,
    /// Incidence `α` \[rad\].
    pub alpha_rad: f64,
    /// Spanwise positions of the segment midpoints \[m\].
    pub y_mid: Vec<f64>,
    /// Bending angles `φ_i` \[rad\].
    pub bending_angles: Vec<f64>,
    /// Torsion angles `θ_i` \[rad\] (nose-up positive).
    pub torsion: Vec<f64>,
    /// Elastic-axis deflection at the segment midpoints `ζ_i` \[m\] (up positive, §S3).
    pub midpoint_deflection: Vec<f64>,
    /// Elastic-axis deflection at the outboard joints `w_i` \[m\] (§S3).
    pub joint_deflection: Vec<f64>,
    /// Lift per unit span `L_i` [N/m].
    pub lift: Vec<f64>,
    /// Root shear (total lift of the half wing) \[N\].
    pub root_shear_n: f64,
    /// Root bending moment (lift-up positive) [N·m].
    pub root_bending_moment_n_m: f64,
    /// Root torque about the elastic axis (nose-up positive) [N·m].
    pub root_torque_n_m: f64,
}

impl StaticResponse {
    /// Tip deflection `w_n` \[m\].
    pub fn tip_deflection_m(&self) -> f64 {
        self.joint_deflection.last().copied().unwrap_or(0.0)
    }

    /// Tip twist `θ_n` \[rad\].
    pub fn tip_twist_rad(&self) -> f64 {
        self.torsion.last().copied().unwrap_or(0.0)
    }
}

/// One march of the chain from root values `(F_1, B_1, T_1)`.
struct March {
    /// Shear, bending moment and torque left beyond the tip (zero for the solution).
    tip: Vector3<f64>,
    /// `(φ_i, θ_i, L_i)` per segment, when recorded.
    fields: Vec<(f64, f64, f64)>,
}

impl StaticProblem {
    /// The steady problem of a case for a strip theory: discretises it with
    /// `case.analysis.segments` and computes the 3-D scaling (§A3).
    pub fn for_case(case: &Case, theory: StripTheory) -> Result<StaticProblem, Error> {
        let chain = BarChain::from_case(case, case.analysis.segments);
        let y_mid: Vec<f64> = chain.segments.iter().map(|s| s.y_mid).collect();
        let scaling = Scaling::for_case(case, theory, &y_mid)?;
        StaticProblem::new(case, &chain, &scaling)
    }

    /// The steady problem of a discretised chain with per-segment scaling `κ_i`.
    pub fn new(case: &Case, chain: &BarChain, scaling: &Scaling) -> Result<StaticProblem, Error> {
        if scaling.kappa.len() != chain.len() {
            return Err(Error::Invalid(format!(
                "static problem: {} scaling values for {} segments",
                scaling.kappa.len(),
                chain.len()
            )));
        }
        let sweep = case.sweep_rad();
        let chord = case.wing.chord;
        let semichord = 0.5 * chord;
        let mut problem = StaticProblem {
            lengths: chain.segments.iter().map(|s| s.length).collect(),
            bending_springs: chain.segments.iter().map(|s| s.bending_spring).collect(),
            torsion_springs: chain.segments.iter().map(|s| s.torsion_spring).collect(),
            lift_gain: scaling
                .kappa
                .iter()
                .map(|k| k * case.density * semichord * case.wing.lift_slope * sweep.cos().powi(2))
                .collect(),
            x_ac: chain.segments.iter().map(|s| (0.25 - s.x_ea_fraction) * chord).collect(),
            tan_sweep: sweep.tan(),
            y_mid: chain.segments.iter().map(|s| s.y_mid).collect(),
            divergence_m_s: None,
            divergence_scan_limit_m_s: 0.0,
        };
        let (divergence, limit) = problem.find_divergence()?;
        problem.divergence_m_s = divergence;
        problem.divergence_scan_limit_m_s = limit;
        Ok(problem)
    }

    /// Number of segments.
    pub fn len(&self) -> usize {
        self.lengths.len()
    }

    /// Whether the problem has no segments (never for a validated case).
    pub fn is_empty(&self) -> bool {
        self.lengths.is_empty()
    }

    /// March from the root with root values `root = (F_1, B_1, T_1)` at `U² = q2` and
    /// incidence `alpha` \[rad\].
    fn march(&self, q2: f64, alpha: f64, root: Vector3<f64>, record: bool) -> March {
        let (mut shear, mut moment, mut torque) = (root[0], root[1], root[2]);
        let (mut phi, mut theta) = (0.0, 0.0);
        let mut fields = Vec::with_capacity(if record { self.len() } else { 0 });
        for i in 0..self.len() {
            let l = self.lengths[i];
            phi += moment / self.bending_springs[i];
            theta += torque / self.torsion_springs[i];
            let lift = q2 * self.lift_gain[i] * (theta - phi * self.tan_sweep + alpha);
            let outboard_shear = shear - l * lift;
            moment -= l * outboard_shear + 0.5 * l * l * lift;
            torque += self.x_ac[i] * l * lift;
            shear = outboard_shear;
            if record {
                fields.push((phi, theta, lift));
            }
        }
        March { tip: Vector3::new(shear, moment, torque), fields }
    }

    /// The 3 × 3 map from root values to tip residuals at `U² = q2` (homogeneous part).
    fn shooting_matrix(&self, q2: f64) -> Matrix3<f64> {
        let mut j = Matrix3::zeros();
        for k in 0..3 {
            let mut e = Vector3::zeros();
            e[k] = 1.0;
            j.set_column(k, &self.march(q2, 0.0, e, false).tip);
        }
        j
    }

    /// A reference speed [m/s]: the torsional divergence of a uniform wing with the chain's
    /// mean torsional flexibility and the largest nose-up moment gain,
    /// `U² = (π/2l)² GJ / max(−x_AC g)`, or the same with the bending–sweep coupling
    /// `U² = (π/2l)² EI / (l max(|tan Λ| g))` of the bending–sweep coupling, whichever is lower.
    /// Only scales the scan.
    fn reference_speed(&self) -> f64 {
        let span: f64 = self.lengths.iter().sum();
        // Series springs: a uniform wing of stiffness EI has Σ 1/k_i = l/EI.
        let gj = span / self.torsion_springs.iter().map(|k| 1.0 / k).sum::<f64>();
        let ei = span / self.bending_springs.iter().map(|k| 1.0 / k).sum::<f64>();
        let torsion_gain = self.lift_gain.iter().zip(&self.x_ac).map(|(g, x)| -x * g).fold(0.0, f64::max);
        let bending_gain = self.lift_gain.iter().map(|g| g * self.tan_sweep.abs()).fold(0.0, f64::max);
        let scale = (std::f64::consts::PI / (2.0 * span)).powi(2);
        let candidates = [
            (torsion_gain > 0.0).then(|| (scale * gj / torsion_gain).sqrt()),
            (bending_gain > 0.0).then(|| (scale * ei / (bending_gain * span)).sqrt()),
        ];
        candidates.into_iter().flatten().fold(f64::INFINITY, f64::min).clamp(1e-6, 1e6)
    }

    /// Lowest speed where `det(K − U² A) = 0`, from the sign changes of the determinant of the
    /// shooting matrix over a speed scan, refined by bisection. Returns it (if found) and the
    /// scan limit.
    fn find_divergence(&self) -> Result<(Option<f64>, f64), Error> {
        let reference = self.reference_speed();
        let step = reference / SCAN_STEPS_PER_SCALE as f64;
        let limit = reference * SCAN_SCALES as f64;
        let det = |u: f64| self.shooting_matrix(u * u).determinant();
        let d0 = det(0.0);
        if !(d0.is_finite() && d0 != 0.0) {
            return Err(Error::Modes(ModeError::Singular));
        }
        let mut lo = 0.0;
        for k in 1..=SCAN_STEPS_PER_SCALE * SCAN_SCALES {
            let hi = k as f64 * step;
            if (det(hi) < 0.0) != (d0 < 0.0) {
                let (mut a, mut b) = (lo, hi);
                for _ in 0..MAX_BISECTIONS {
                    let mid = 0.5 * (a + b);
                    if mid <= a || mid >= b {
                        break;
                    }
                    if (det(mid) < 0.0) == (d0 < 0.0) {
                        a = mid;
                    } else {
                        b = mid;
                    }
                }
                return Ok((Some(0.5 * (a + b)), limit));
            }
            lo = hi;
        }
        Ok((None, limit))
    }

    /// A response from its segment angles and strip lifts: midpoint and joint deflections by the
    /// chain kinematics (§S3), with the root loads `[shear N, bending moment N·m, torque N·m]`.
    fn response(
        &self,
        speed_m_s: f64,
        alpha_rad: f64,
        bending_angles: Vec<f64>,
        torsion: Vec<f64>,
        lift: Vec<f64>,
        root_loads: [f64; 3],
    ) -> StaticResponse {
        let (mut joint, mut midpoint) = (Vec::with_capacity(self.len()), Vec::with_capacity(self.len()));
        let mut w = 0.0;
        for (l, phi) in self.lengths.iter().zip(&bending_angles) {
            midpoint.push(w + 0.5 * l * phi);
            w += l * phi;
            joint.push(w);
        }
        StaticResponse {
            speed_m_s,
            alpha_rad,
            y_mid: self.y_mid.clone(),
            bending_angles,
            torsion,
            midpoint_deflection: midpoint,
            joint_deflection: joint,
            lift,
            root_shear_n: root_loads[0],
            root_bending_moment_n_m: root_loads[1],
            root_torque_n_m: root_loads[2],
        }
    }

    /// The static response at speed `U` and incidence `α` (§N). Refuses `U` at or beyond the
    /// static divergence speed (the system is singular there and meaningless beyond).
    pub fn solve(&self, speed_m_s: f64, alpha_rad: f64) -> Result<StaticResponse, Error> {
        if !(speed_m_s.is_finite() && speed_m_s >= 0.0 && alpha_rad.is_finite()) {
            return Err(Error::Invalid(format!("static response: speed {speed_m_s} m/s and incidence {alpha_rad} rad must be finite, speed ≥ 0")));
        }
        if let Some(u_d) = self.divergence_m_s {
            if speed_m_s >= u_d * (1.0 - 1e-9) {
                return Err(Error::Invalid(format!(
                    "static response refused at {speed_m_s:.3} m/s: at or beyond the static divergence speed {u_d:.3} m/s, where the steady aeroelastic system is singular (§N)"
                )));
            }
        }
        let q2 = speed_m_s * speed_m_s;
        let j = self.shooting_matrix(q2);
        let lu = j.full_piv_lu();
        let mut root = Vector3::zeros();
        let mut tip = self.march(q2, alpha_rad, root, false).tip;
        for _ in 0..MAX_REFINEMENTS {
            let Some(correction) = lu.solve(&(-tip)) else {
                return Err(Error::Invalid(format!(
                    "static response at {speed_m_s:.3} m/s: the steady aeroelastic system is singular (divergence)"
                )));
            };
            root += correction;
            tip = self.march(q2, alpha_rad, root, false).tip;
        }
        let march = self.march(q2, alpha_rad, root, true);
        let bending_angles: Vec<f64> = march.fields.iter().map(|f| f.0).collect();
        let torsion: Vec<f64> = march.fields.iter().map(|f| f.1).collect();
        let lift: Vec<f64> = march.fields.iter().map(|f| f.2).collect();
        Ok(self.response(speed_m_s, alpha_rad, bending_angles, torsion, lift, [root[0], root[1], root[2]]))
    }
}

/// Where the static response is solved (§N does not say which the paper used).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "lowercase")]
pub enum StaticBasis {
    /// The full bar chain, `2n` degrees of freedom (exact for the discrete model; default).
    #[default]
    Full,
    /// The retained coupled modes of the flutter model: `(K_s − U² K_2^c) q = U² f α`,
    /// `x = R q` — the reduced model the paper's §5 equations are written in.
    Modal,
}

impl StaticProblem {
    /// The static response in the span of the retained `modes` of `chain` (§N with the reduced
    /// model of §F1): `(K_s − U² K_2^c) q = U² f α` with `K_s`, `K_2^c` from `model` and
    /// `f_r = Σ_i l_i g_i (ζ_i^r − x_AC,i θ_i^r)` the generalised force of a unit incidence;
    /// refused at or beyond the model's own (modal) divergence, i.e. where `K_s − U² K_2^c` is
    /// singular or no longer positive on the way from rest.
    pub(crate) fn solve_modal(
        &self,
        chain: &BarChain,
        modes: &crate::structure::Modes,
        model: &crate::flutter::ModalModel,
        speed_m_s: f64,
        alpha_rad: f64,
    ) -> Result<StaticResponse, Error> {
        let n = self.len();
        let nr = modes.omega.len();
        if chain.len() != n || modes.shapes.nrows() != 2 * n || model.n_modes() != nr {
            return Err(Error::Invalid("modal static response: chain, modes and model do not match".into()));
        }
        if let Some(u_d) = crate::flutter::divergence_speed(model)? {
            if speed_m_s >= u_d * (1.0 - 1e-9) {
                return Err(Error::Invalid(format!(
                    "modal static response refused at {speed_m_s:.3} m/s: at or beyond the modal divergence speed {u_d:.3} m/s"
                )));
            }
        }
        let q2 = speed_m_s * speed_m_s;
        let force = nalgebra::DVector::from_fn(nr, |r, _| {
            let shape = modes.shapes.column(r);
            let zeta = chain.midpoint_deflection(&shape.as_slice()[..n]);
            (0..n).map(|i| self.lengths[i] * self.lift_gain[i] * (zeta[i] - self.x_ac[i] * shape[n + i])).sum::<f64>()
        });
        let q = model
            .steady_stiffness(speed_m_s)
            .lu()
            .solve(&(force * (q2 * alpha_rad)))
            .ok_or_else(|| Error::Invalid(format!("modal static response at {speed_m_s:.3} m/s: singular steady stiffness")))?;
        let x = &modes.shapes * q;
        let bending_angles: Vec<f64> = x.rows(0, n).iter().copied().collect();
        let torsion: Vec<f64> = x.rows(n, n).iter().copied().collect();
        let lift: Vec<f64> = (0..n)
            .map(|i| q2 * self.lift_gain[i] * (torsion[i] - bending_angles[i] * self.tan_sweep + alpha_rad))
            .collect();
        let root_shear_n = (0..n).map(|i| self.lengths[i] * lift[i]).sum();
        let root_bending_moment_n_m = (0..n).map(|i| self.lengths[i] * lift[i] * self.y_mid[i]).sum();
        let root_torque_n_m = (0..n).map(|i| -self.x_ac[i] * self.lengths[i] * lift[i]).sum();
        Ok(self.response(speed_m_s, alpha_rad, bending_angles, torsion, lift, [root_shear_n, root_bending_moment_n_m, root_torque_n_m]))
    }
}
