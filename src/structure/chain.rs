//! Hencky's bar chain (§S1–§S3): rigid segments, inboard-joint springs, lumped inertia.

use crate::case::{Case, SweepRoot};

/// One rigid segment with its midpoint section properties (§S1).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Segment {
    /// Length `l_i` [m].
    pub length: f64,
    /// Spanwise position of the midpoint [m].
    pub y_mid: f64,
    /// Mass per unit span [kg/m].
    pub mass: f64,
    /// Torsional inertia about the CG per unit span [kg·m].
    pub inertia: f64,
    /// CG offset aft of the elastic axis `x_CG` [m] (§C).
    pub x_cg: f64,
    /// Elastic axis, chord fraction from the leading edge.
    pub x_ea_fraction: f64,
    /// Flexural spring at the inboard joint `k^φ = EI / l` [N·m] (§S2).
    pub bending_spring: f64,
    /// Torsional spring at the inboard joint `k^θ = GJ / l` [N·m] (§S2).
    pub torsion_spring: f64,
}

/// A concentrated body lumped at an outboard joint (§S3, `T_P`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct JointBody {
    /// Index of the segment whose outboard joint carries the body (0-based).
    pub joint: usize,
    /// Mass [kg].
    pub mass: f64,
    /// Torsional inertia about its own CG [kg·m²].
    pub inertia: f64,
    /// Chordwise offset aft of the elastic axis [m].
    pub x: f64,
}

/// The discretised wing: segments root to tip plus joint bodies.
#[derive(Clone, Debug, PartialEq)]
pub struct BarChain {
    /// Segments, root first.
    pub segments: Vec<Segment>,
    /// Point bodies at joints.
    pub bodies: Vec<JointBody>,
}

impl BarChain {
    /// Discretise a validated case into `n` uniform segments (§S1). A point mass between joints
    /// goes to the nearest outboard joint (a mass nearest the clamped root is dropped: it
    /// cannot move). With the streamwise-root sweep convention (§A1) the torsion springs act
    /// over the projected length `l_i cos Λ`.
    pub fn from_case(case: &Case, n: usize) -> BarChain {
        let span = case.wing.semi_span;
        let chord = case.wing.chord;
        let length = span / n as f64;
        let torsion_length = match case.wing.sweep_root {
            SweepRoot::Rotated => length,
            SweepRoot::Streamwise => length * case.sweep_rad().cos(),
        };
        let segments = (0..n)
            .map(|i| {
                let y_mid = (i as f64 + 0.5) * length;
                let s = case.section_at(y_mid);
                Segment {
                    length,
                    y_mid,
                    mass: s.mass,
                    inertia: s.inertia,
                    x_cg: (s.x_cg - s.x_ea) * chord,
                    x_ea_fraction: s.x_ea,
                    bending_spring: s.bending_stiffness / length,
                    torsion_spring: s.torsional_stiffness / torsion_length,
                }
            })
            .collect();
        let bodies = case
            .structure
            .point_mass
            .iter()
            .filter_map(|p| {
                let y = p.y.metres(span);
                let nearest = (y / length).round() as usize;
                let joint = nearest.checked_sub(1)?;
                let s = case.section_at(y);
                let x = (p.x.unwrap_or(s.x_cg) - s.x_ea) * chord;
                Some(JointBody { joint: joint.min(n - 1), mass: p.mass, inertia: p.inertia, x })
            })
            .collect();
        BarChain { segments, bodies }
    }

    /// Number of segments `n`.
    pub fn len(&self) -> usize {
        self.segments.len()
    }

    /// Whether the chain has no segments (never true for a validated case).
    pub fn is_empty(&self) -> bool {
        self.segments.is_empty()
    }

    /// Number of degrees of freedom `2n` (`φ_i`, then `θ_i`).
    pub(crate) fn dofs(&self) -> usize {
        2 * self.len()
    }

    /// Midpoint displacements `ζ = T_ζ φ` (§S3).
    pub fn midpoint_deflection(&self, bending_angles: &[f64]) -> Vec<f64> {
        let mut joint = 0.0;
        self.segments
            .iter()
            .zip(bending_angles)
            .map(|(s, phi)| {
                let mid = joint + 0.5 * s.length * phi;
                joint += s.length * phi;
                mid
            })
            .collect()
    }

    /// Joint displacements `w_i = Σ_{j≤i} l_j φ_j` (§S3).
    pub fn joint_deflection(&self, bending_angles: &[f64]) -> Vec<f64> {
        let mut joint = 0.0;
        self.segments
            .iter()
            .zip(bending_angles)
            .map(|(s, phi)| {
                joint += s.length * phi;
                joint
            })
            .collect()
    }

    /// Bending and torsion strain energies `(V_φ, V_θ)` of a shape `χ = (φ, θ)` (§S2).
    pub fn strain_energies(&self, shape: &[f64]) -> (f64, f64) {
        let n = self.len();
        let (phi, theta) = shape.split_at(n);
        let mut energies = (0.0, 0.0);
        for (i, s) in self.segments.iter().enumerate() {
            let dphi = phi[i] - if i > 0 { phi[i - 1] } else { 0.0 };
            let dtheta = theta[i] - if i > 0 { theta[i - 1] } else { 0.0 };
            energies.0 += 0.5 * s.bending_spring * dphi * dphi;
            energies.1 += 0.5 * s.torsion_spring * dtheta * dtheta;
        }
        energies
    }

    /// Kinetic-energy quadratic form `χᵀ M χ` of a shape (§S3), for checks.
    pub fn mass_form(&self, a: &[f64], b: &[f64]) -> f64 {
        let n = self.len();
        let za = self.midpoint_deflection(&a[..n]);
        let zb = self.midpoint_deflection(&b[..n]);
        let mut t = 0.0;
        for (i, s) in self.segments.iter().enumerate() {
            let (ta, tb) = (a[n + i], b[n + i]);
            t += s.mass * s.length * (za[i] - s.x_cg * ta) * (zb[i] - s.x_cg * tb);
            t += s.inertia * s.length * ta * tb;
        }
        let wa = self.joint_deflection(&a[..n]);
        let wb = self.joint_deflection(&b[..n]);
        for p in &self.bodies {
            let (ta, tb) = (a[n + p.joint], b[n + p.joint]);
            t += p.mass * (wa[p.joint] - p.x * ta) * (wb[p.joint] - p.x * tb) + p.inertia * ta * tb;
        }
        t
    }

    /// `M χ` of a shape `χ = (φ, θ)` in bar-angle coordinates (§S3): the inertial force of each
    /// lumped translation `F = m (ζ − x θ)` (segment midpoints, joint bodies) and rotation `μ θ`,
    /// and their virtual work on each angle: `(Mχ)_{φ_k} = l_k (F_k/2 + Σ_{i>k} F_i + Σ_{j≥k} F_P)`,
    /// `(Mχ)_{θ_k} = −x_k F_k + μ_k l_k θ_k` plus the bodies at joint `k`.
    pub(crate) fn mass_times(&self, shape: &[f64]) -> Vec<f64> {
        let mut out = vec![0.0; 2 * self.len()];
        self.mass_times_into(shape, &mut out);
        out
    }

    /// [`BarChain::mass_times`] into `out` (every entry written), allocating only for joint
    /// bodies: the midpoint deflections `ζ` wait in `out`'s bending half, each read before its
    /// entry is written.
    pub(crate) fn mass_times_into(&self, shape: &[f64], out: &mut [f64]) {
        let n = self.len();
        let (phi, theta) = shape.split_at(n);
        let (zeta, rotations) = out.split_at_mut(n);
        let mut joint = 0.0;
        for ((s, phi), z) in self.segments.iter().zip(phi).zip(zeta.iter_mut()) {
            *z = joint + 0.5 * s.length * phi;
            joint += s.length * phi;
        }
        rotations.iter_mut().for_each(|v| *v = 0.0);
        // Each body's force `F_P` at its joint (`w_j = Σ_{i≤j} l_i φ_i`, summed in the same order).
        let body_forces: Vec<(usize, f64)> = self
            .bodies
            .iter()
            .map(|p| {
                let w: f64 = self.segments[..=p.joint].iter().zip(phi).fold(0.0, |w, (s, phi)| w + s.length * phi);
                let f = p.mass * (w - p.x * theta[p.joint]);
                rotations[p.joint] += -p.x * f + p.inertia * theta[p.joint];
                (p.joint, f)
            })
            .collect();
        let mut outboard = 0.0;
        for k in (0..n).rev() {
            let s = &self.segments[k];
            let f = s.mass * s.length * (zeta[k] - s.x_cg * theta[k]);
            // The bodies' forces at joint k, summed in body order from +0.0 (a joint without
            // bodies adds +0.0, which leaves the running sum as it is).
            if body_forces.iter().any(|&(j, _)| j == k) {
                outboard += body_forces.iter().filter(|&&(j, _)| j == k).fold(0.0, |a, &(_, f)| a + f);
            }
            zeta[k] = s.length * (0.5 * f + outboard);
            outboard += f;
            rotations[k] += -s.x_cg * f + s.inertia * s.length * theta[k];
        }
    }

    /// `K χ` of a shape `χ = (φ, θ)` in bar-angle coordinates, `K = D₁ᵀ S D₁` (§S2): each
    /// spring's moment `k Δ` on the angles either side of its joint, from the joint differences
    /// `Δ` (no large entries cancel), into `out` (every entry written).
    pub(crate) fn stiffness_times_into(&self, shape: &[f64], out: &mut [f64]) {
        let n = self.len();
        for (offset, spring) in [(0, (|s: &Segment| s.bending_spring) as fn(&Segment) -> f64), (n, |s| s.torsion_spring)] {
            for (i, s) in self.segments.iter().enumerate() {
                let moment = spring(s) * (shape[offset + i] - if i > 0 { shape[offset + i - 1] } else { 0.0 });
                // The first touch of this entry (its outboard neighbour's comes next): as if zeroed.
                out[offset + i] = 0.0 + moment;
                if i > 0 {
                    out[offset + i - 1] -= moment;
                }
            }
        }
    }

    /// `K⁻¹ g` of a generalised force `g` on `χ = (φ, θ)` in bar-angle coordinates (§S2): the
    /// static shape under `g`, `K = D₁ᵀ S D₁` inverted by sums — each spring's moment is the sum
    /// of the forces outboard, its joint turns by moment / stiffness, and the angles add up
    /// from the root (no large entries cancel).
    pub(crate) fn flexibility_times(&self, g: &[f64]) -> Vec<f64> {
        let n = self.len();
        let mut out = vec![0.0; 2 * n];
        for (offset, spring) in [(0, (|s: &Segment| s.bending_spring) as fn(&Segment) -> f64), (n, |s| s.torsion_spring)] {
            let mut moment = 0.0;
            for (i, s) in self.segments.iter().enumerate().rev() {
                moment += g[offset + i];
                out[offset + i] = moment / spring(s);
            }
            let mut angle = 0.0;
            for v in &mut out[offset..offset + n] {
                angle += *v;
                *v = angle;
            }
        }
        out
    }
}
