//! Steady vortex-lattice (Weissinger / horseshoe) solver for trapezoidal wing planforms.
//!
//! It supplies the 3-D lift-slope ratio `κ̄ = C_Lα / 2π` of tuned strip theory (§A3.2) and a
//! spanwise lift-slope ratio `κ(y)` usable by modified strip theory (§A3.1).
//!
//! Method (Katz & Plotkin, *Low-Speed Aerodynamics*, §12.3; Bertin & Cummings §7.4): the flat
//! half-wing is cut into `spanwise × chordwise` panels; each carries a horseshoe vortex whose
//! bound segment lies on the panel quarter-chord line and whose two trailing legs run streamwise
//! (`+x`, in the wing plane) to downstream infinity. The flow-tangency condition is imposed at each
//! panel's three-quarter-chord control point, with the mirror image of the half-wing providing
//! symmetry. The dense system is solved by LU; lift follows from Kutta–Joukowski on the bound
//! segments (linear, small α, so only the free stream enters the force).
//!
//! Spanwise, strip edges are cosine spaced over the full span (`y_j = l sin(πj/2N)`) and each
//! strip's control points sit at its *angular* midpoint `l sin(π(j+½)/2N)` rather than its
//! geometric midpoint: the spanwise counterpart of the ¼–¾ rule. Measured here, it removes the
//! first-order tip error of midpoint collocation (Goland `C_Lα` moves 0.5 % from 40 to 160
//! strips with midpoints, < 0.01 % with angular midpoints, to the same limit). Chordwise
//! panels are uniform (the ¼–¾ rule is exact for the 2-D flat plate).
//!
//! Axes as §C: `x` aft, `y` spanwise from the root (plane of symmetry) to the tip, `z` up. All
//! chords and spans of a [`Planform`] are **streamwise** quantities (chord parallel to the free
//! stream, span normal to it); see [`Planform::rotated_rectangular`] for a wing given by its
//! length along, and chord normal to, a swept axis (§A1 "rotated" configuration).

use nalgebra::{DMatrix, DVector};
use std::f64::consts::PI;
use thiserror::Error;

/// Largest admissible magnitude of the quarter-chord sweep \[deg\].
pub(crate) const MAX_SWEEP_DEG: f64 = 75.0;
/// Largest lattice the dense solver accepts (panels per semi-span); keeps a solve near 1 s.
pub(crate) const MAX_PANELS: usize = 2000;

/// Errors of the vortex-lattice layer: bad planform or lattice input, or a degenerate system.
#[derive(Debug, Error, Clone, PartialEq)]
pub enum VlmError {
    /// A planform dimension or angle is outside its allowed range.
    #[error("planform {name} = {value} is outside the allowed range {allowed}")]
    InvalidPlanform {
        /// Field name, e.g. `semi_span_m`.
        name: &'static str,
        /// The offending value.
        value: f64,
        /// Human-readable allowed range.
        allowed: &'static str,
    },
    /// A lattice size is outside its allowed range.
    #[error("lattice {name} = {value} is outside the allowed range {min}..={max}")]
    InvalidLattice {
        /// Option name, e.g. `spanwise_panels`.
        name: &'static str,
        /// The offending value.
        value: usize,
        /// Smallest allowed value.
        min: usize,
        /// Largest allowed value.
        max: usize,
    },
    /// The influence matrix could not be factorised or gave a non-finite circulation.
    #[error("vortex-lattice influence matrix is singular for this planform and lattice")]
    SingularSystem,
}

/// A trapezoidal (straight-tapered, swept) half-wing, streamwise description.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Planform {
    /// Semi-span normal to the free stream, root (`y = 0`) to tip \[m\]; `> 0`.
    pub semi_span_m: f64,
    /// Streamwise chord at the root \[m\]; `> 0`.
    pub root_chord_m: f64,
    /// Streamwise chord at the tip \[m\]; `> 0`.
    pub tip_chord_m: f64,
    /// Sweep of the quarter-chord line \[deg\], positive back; `|Λ| ≤ 75°`.
    pub sweep_deg: f64,
}

impl Planform {
    /// A rectangular wing of length `length_along_axis_m` along an axis swept back by
    /// `sweep_deg`, with chord `chord_normal_m` normal to that axis — the §A1 "rotated" wing
    /// (e.g. Goland V3: structure and normal section unchanged).
    ///
    /// The streamwise lattice model of it is the parallelogram of the same area with a
    /// streamwise root: semi-span `l cos Λ`, streamwise chord `c̄ / cos Λ`, all chord lines swept
    /// by `Λ`. The oblique root of the real rotated wing is replaced by the plane of symmetry;
    /// a station `s` along the axis maps to `y = s cos Λ` of the lattice. For the §A1
    /// streamwise-root wing (Pazy V8) the parallelogram is the exact planform. In the §A2
    /// (normal-to-axis) strip theory use `lift_slope_ratio / cos Λ` and
    /// `kappa_at(s cos Λ) / cos Λ` (see [`VlmSolution::kappa`]). Inputs are validated by [`solve`].
    pub fn rotated_rectangular(
        length_along_axis_m: f64,
        chord_normal_m: f64,
        sweep_deg: f64,
    ) -> Self {
        let cos_sweep = sweep_deg.to_radians().cos();
        Self {
            semi_span_m: length_along_axis_m * cos_sweep,
            root_chord_m: chord_normal_m / cos_sweep,
            tip_chord_m: chord_normal_m / cos_sweep,
            sweep_deg,
        }
    }

    /// Checks every field; the error names the first bad value and its allowed range.
    pub fn validate(&self) -> Result<(), VlmError> {
        let positive = |name: &'static str, value: f64| {
            if value.is_finite() && value > 0.0 {
                Ok(())
            } else {
                Err(VlmError::InvalidPlanform {
                    name,
                    value,
                    allowed: "finite and > 0",
                })
            }
        };
        positive("semi_span_m", self.semi_span_m)?;
        positive("root_chord_m", self.root_chord_m)?;
        positive("tip_chord_m", self.tip_chord_m)?;
        if !(self.sweep_deg.is_finite() && self.sweep_deg.abs() <= MAX_SWEEP_DEG) {
            return Err(VlmError::InvalidPlanform {
                name: "sweep_deg",
                value: self.sweep_deg,
                allowed: "-75..=75 deg",
            });
        }
        Ok(())
    }

    /// Area of the full wing, both halves \[m²\] (the reference area `S` of §A1).
    pub fn area_m2(&self) -> f64 {
        self.semi_span_m * (self.root_chord_m + self.tip_chord_m)
    }

    /// Aspect ratio `η = 4 l² / S` of the full wing (§A1).
    pub fn aspect_ratio(&self) -> f64 {
        4.0 * self.semi_span_m * self.semi_span_m / self.area_m2()
    }

    /// Streamwise chord at span station `y_m` \[m\] (linear taper).
    pub(crate) fn chord_at(&self, y_m: f64) -> f64 {
        self.root_chord_m + (self.tip_chord_m - self.root_chord_m) * y_m / self.semi_span_m
    }

    /// Leading-edge position at span station `y_m` \[m\], root leading edge at `x = 0`:
    /// `x_LE = y tan Λ_LE` with `tan Λ_LE = tan Λ_c/4 + (c_r − c_t) / (4 l)`.
    pub(crate) fn leading_edge_x_at(&self, y_m: f64) -> f64 {
        let tan_le = self.sweep_deg.to_radians().tan()
            + (self.root_chord_m - self.tip_chord_m) / (4.0 * self.semi_span_m);
        y_m * tan_le
    }

    /// Point at chord fraction `xi` (0 leading edge, 1 trailing edge) of station `y_m`: `(x, y)`.
    fn point_at(&self, xi: f64, y_m: f64) -> [f64; 2] {
        [self.leading_edge_x_at(y_m) + xi * self.chord_at(y_m), y_m]
    }
}

/// Lattice size per semi-span.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct VlmOptions {
    /// Spanwise strips per semi-span (cosine spaced, fine at the tip); `1..=400`.
    pub spanwise_panels: usize,
    /// Chordwise panels per strip (uniform); `1..=50`.
    pub chordwise_panels: usize,
}

impl Default for VlmOptions {
    /// 40 × 8 per semi-span: `C_Lα` within 0.1 % of the 80 × 16 lattice for the case planforms
    /// and Warren-12 (see `tests/vlm.rs`), solved in about 10 ms.
    fn default() -> Self {
        Self {
            spanwise_panels: 40,
            chordwise_panels: 8,
        }
    }
}

impl VlmOptions {
    /// Checks both sizes and their product against `MAX_PANELS`.
    pub fn validate(&self) -> Result<(), VlmError> {
        let in_range = |name: &'static str, value: usize, min: usize, max: usize| {
            if (min..=max).contains(&value) {
                Ok(())
            } else {
                Err(VlmError::InvalidLattice {
                    name,
                    value,
                    min,
                    max,
                })
            }
        };
        in_range("spanwise_panels", self.spanwise_panels, 1, 400)?;
        in_range("chordwise_panels", self.chordwise_panels, 1, 50)?;
        let panels = self.spanwise_panels * self.chordwise_panels;
        in_range("spanwise_panels × chordwise_panels", panels, 1, MAX_PANELS)
    }
}

/// Steady lattice solution at unit angle of attack (linear, so everything is "per radian").
#[derive(Debug, Clone, PartialEq)]
pub struct VlmSolution {
    /// Lift-curve slope `C_Lα` of the whole wing \[1/rad\], reference area `S` = full wing area.
    pub lift_slope_per_rad: f64,
    /// `C_Lα / 2π` — the TST `κ̄` of §A3.2 for an unswept wing (see [`VlmSolution::kappa`] for
    /// what it means when swept).
    pub lift_slope_ratio: f64,
    /// Strip (geometric) centres `y` \[m\], root to tip (`0 < y < l`).
    pub y_m: Vec<f64>,
    /// Strip widths `Δy` \[m\] (sum = semi-span).
    pub strip_width_m: Vec<f64>,
    /// Streamwise chord at each strip centre \[m\].
    pub chord_m: Vec<f64>,
    /// Local lift-slope ratio `κ(y) = c_l(y) / (2π α)`, `c_l` on the local streamwise chord and
    /// streamwise `α`: a strip-theory wing with this `κ(y)` and lift slope `2π κ(y)` reproduces
    /// the lattice's lift distribution, and `Σ κ c Δy / Σ c Δy = lift_slope_ratio` (§A3.1).
    ///
    /// Swept wings: §A2 strip theory written normal to the axis already contains a `cos Λ`
    /// (its streamwise section slope is `2π κ cos Λ`), so the §A2 scaling for a swept wing is
    /// `kappa / cos Λ` (and `lift_slope_ratio / cos Λ` for TST); unswept the two coincide.
    pub kappa: Vec<f64>,
}

impl VlmSolution {
    /// `κ(y)` linearly interpolated between strip centres, clamped to the end values outside
    /// (`NaN` for a `NaN` station or an empty solution).
    pub fn kappa_at(&self, y_m: f64) -> f64 {
        let n = self.y_m.len().min(self.kappa.len());
        let (y, k) = (&self.y_m[..n], &self.kappa[..n]);
        if n == 0 || y_m.is_nan() {
            return f64::NAN;
        }
        if y_m <= y[0] {
            return k[0];
        }
        if y_m >= y[n - 1] {
            return k[n - 1];
        }
        // First centre at or beyond y_m (centres ascend; the clamp only guards hand-built data).
        let upper = y.partition_point(|&yc| yc < y_m).clamp(1, n - 1);
        let t = (y_m - y[upper - 1]) / (y[upper] - y[upper - 1]);
        k[upper - 1] + t * (k[upper] - k[upper - 1])
    }
}

/// One horseshoe vortex and its control point, in the wing plane `z = 0`.
struct Panel {
    /// Inboard end of the bound segment (quarter-chord line) `(x, y)`.
    bound_inboard: [f64; 2],
    /// Outboard end of the bound segment `(x, y)`.
    bound_outboard: [f64; 2],
    /// Control point at the panel three-quarter chord, strip angular midpoint `(x, y)`.
    control: [f64; 2],
}

/// Upwash `w` at `point` from a straight vortex segment `a → b` of unit strength (Biot–Savart,
/// Katz & Plotkin eq. 10.115, planar form). Zero on the segment's own line, where it is exact.
fn segment_upwash(point: [f64; 2], a: [f64; 2], b: [f64; 2], length_scale: f64) -> f64 {
    let r0 = [b[0] - a[0], b[1] - a[1]];
    let r1 = [point[0] - a[0], point[1] - a[1]];
    let r2 = [point[0] - b[0], point[1] - b[1]];
    let cross_z = r1[0] * r2[1] - r1[1] * r2[0];
    let (n1, n2) = (r1[0].hypot(r1[1]), r2[0].hypot(r2[1]));
    if cross_z.abs() <= 1e-12 * length_scale * length_scale || n1 == 0.0 || n2 == 0.0 {
        return 0.0;
    }
    let projection = (r0[0] * r1[0] + r0[1] * r1[1]) / n1 - (r0[0] * r2[0] + r0[1] * r2[1]) / n2;
    projection / (4.0 * PI * cross_z)
}

/// Upwash at `point` from a unit vortex starting at `a` and running to `x → +∞`:
/// the `L → ∞` limit of [`segment_upwash`], `w = (1 + cos θ) / (4π (y − y_a))`.
fn trailing_leg_upwash(point: [f64; 2], a: [f64; 2], length_scale: f64) -> f64 {
    let (dx, dy) = (point[0] - a[0], point[1] - a[1]);
    if dy.abs() <= 1e-12 * length_scale {
        return 0.0;
    }
    (1.0 + dx / dx.hypot(dy)) / (4.0 * PI * dy)
}

/// Upwash at `point` from the unit horseshoe `∞ → a → b → ∞` (bound vorticity along `a → b`).
fn horseshoe_upwash(point: [f64; 2], a: [f64; 2], b: [f64; 2], length_scale: f64) -> f64 {
    segment_upwash(point, a, b, length_scale) + trailing_leg_upwash(point, b, length_scale)
        - trailing_leg_upwash(point, a, length_scale)
}

/// Builds the lattice: strips outer loop (root → tip), chordwise panels inner loop.
fn build_panels(planform: &Planform, opts: &VlmOptions) -> (Vec<Panel>, Vec<f64>) {
    let n_span = opts.spanwise_panels;
    let n_chord = opts.chordwise_panels as f64;
    // Cosine spacing over the full span = `l sin(π j / 2N)` over the semi-span (fine at the tip).
    let edges: Vec<f64> = (0..=n_span)
        .map(|j| planform.semi_span_m * (0.5 * PI * j as f64 / n_span as f64).sin())
        .collect();
    let mut panels = Vec::with_capacity(n_span * opts.chordwise_panels);
    for (j, strip) in edges.windows(2).enumerate() {
        let (y_in, y_out) = (strip[0], strip[1]);
        let y_control = planform.semi_span_m * (0.5 * PI * (j as f64 + 0.5) / n_span as f64).sin();
        for i in 0..opts.chordwise_panels {
            let xi_front = i as f64 / n_chord;
            let xi_bound = xi_front + 0.25 / n_chord;
            let xi_control = xi_front + 0.75 / n_chord;
            panels.push(Panel {
                bound_inboard: planform.point_at(xi_bound, y_in),
                bound_outboard: planform.point_at(xi_bound, y_out),
                control: planform.point_at(xi_control, y_control),
            });
        }
    }
    (panels, edges)
}

/// Solves the steady lattice of `planform` at unit α and returns `C_Lα`, `κ̄` and `κ(y)`.
///
/// Errors: [`VlmError::InvalidPlanform`] / [`VlmError::InvalidLattice`] for bad input,
/// [`VlmError::SingularSystem`] if the influence matrix cannot be solved.
pub fn solve(planform: &Planform, opts: &VlmOptions) -> Result<VlmSolution, VlmError> {
    planform.validate()?;
    opts.validate()?;
    let (panels, edges) = build_panels(planform, opts);
    let length_scale = planform
        .semi_span_m
        .max(planform.root_chord_m)
        .max(planform.tip_chord_m);
    let mirror = |p: [f64; 2]| [p[0], -p[1]];

    // Influence of horseshoe j and its mirror image on control point i. The image of
    // `∞ → a → b → ∞` with the same (symmetric) circulation is `∞ → b' → a' → ∞`.
    let n = panels.len();
    let influence = DMatrix::from_fn(n, n, |i, j| {
        let (p, hs) = (panels[i].control, &panels[j]);
        horseshoe_upwash(p, hs.bound_inboard, hs.bound_outboard, length_scale)
            + horseshoe_upwash(
                p,
                mirror(hs.bound_outboard),
                mirror(hs.bound_inboard),
                length_scale,
            )
    });
    // Flow tangency on the flat plate at U = 1, α = 1 rad (linearised): w_induced = −U α.
    let rhs = DVector::from_element(n, -1.0);
    let circulation = influence.lu().solve(&rhs).ok_or(VlmError::SingularSystem)?;
    if circulation.iter().any(|g| !g.is_finite()) {
        return Err(VlmError::SingularSystem);
    }

    // Kutta–Joukowski: lift per unit span of a strip = ρ U Σ_chord Γ, so c_l = 2 Σ Γ / (U c).
    let n_chord = opts.chordwise_panels;
    let mut y_m = Vec::with_capacity(opts.spanwise_panels);
    let mut strip_width_m = Vec::with_capacity(opts.spanwise_panels);
    let mut chord_m = Vec::with_capacity(opts.spanwise_panels);
    let mut kappa = Vec::with_capacity(opts.spanwise_panels);
    let mut half_lift_over_q = 0.0; // Σ c_l c Δy over the half-wing [m²]
    for (strip, pair) in edges.windows(2).enumerate() {
        let strip_circulation: f64 = circulation.rows(strip * n_chord, n_chord).sum();
        let (y, width) = (0.5 * (pair[0] + pair[1]), pair[1] - pair[0]);
        let chord = planform.chord_at(y);
        let section_lift_slope = 2.0 * strip_circulation / chord;
        half_lift_over_q += section_lift_slope * chord * width;
        y_m.push(y);
        strip_width_m.push(width);
        chord_m.push(chord);
        kappa.push(section_lift_slope / (2.0 * PI));
    }
    // Trapezoid strips: c(y_mid) Δy is the exact strip area, so Σ c Δy = S / 2.
    let lift_slope_per_rad = half_lift_over_q / (0.5 * planform.area_m2());
    Ok(VlmSolution {
        lift_slope_per_rad,
        lift_slope_ratio: lift_slope_per_rad / (2.0 * PI),
        y_m,
        strip_width_m,
        chord_m,
        kappa,
    })
}
