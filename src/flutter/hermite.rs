//! The cubic Hermite model of a branch's damping between two samples (§F5): from the values
//! `g₀`, `g₁` and the slopes at both ends, on `t ∈ [0, 1]` across the interval. The hump search
//! ([`super::core`]) bounds its maximum; the crossing location ([`super::track`]) starts from
//! its zero.

/// `p(t) = (2t³ − 3t² + 1) g₀ + (t³ − 2t² + t) m₀ + (3t² − 2t³) g₁ + (t³ − t²) m₁`, with the
/// slopes `m = h dg/dU` scaled by the interval length `h`.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Hermite {
    /// Value at `t = 0`.
    pub g0: f64,
    /// Scaled slope at `t = 0`.
    pub m0: f64,
    /// Value at `t = 1`.
    pub g1: f64,
    /// Scaled slope at `t = 1`.
    pub m1: f64,
}

impl Hermite {
    /// `p(t)`.
    pub fn at(&self, t: f64) -> f64 {
        let Hermite { g0, m0, g1, m1 } = *self;
        let (t2, t3) = (t * t, t * t * t);
        (2.0 * t3 - 3.0 * t2 + 1.0) * g0 + (t3 - 2.0 * t2 + t) * m0 + (3.0 * t2 - 2.0 * t3) * g1 + (t3 - t2) * m1
    }

    /// The real zeros of `p'(t) = q₂ t² + q₁ t + q₀` (any `t`).
    pub fn stationary_points(&self) -> [Option<f64>; 2] {
        let Hermite { g0, m0, g1, m1 } = *self;
        let q2 = 6.0 * g0 + 3.0 * m0 - 6.0 * g1 + 3.0 * m1;
        let q1 = -6.0 * g0 - 4.0 * m0 + 6.0 * g1 - 2.0 * m1;
        let q0 = m0;
        if q2.abs() <= 1e-14 * (q1.abs() + q0.abs()) {
            return [(q1 != 0.0).then(|| -q0 / q1), None];
        }
        let disc = q1 * q1 - 4.0 * q2 * q0;
        if disc < 0.0 {
            return [None, None];
        }
        let root = disc.sqrt();
        [Some((-q1 + root) / (2.0 * q2)), Some((-q1 - root) / (2.0 * q2))]
    }

    /// A zero of `p` in `[0, 1]` when `p(0)` and `p(1)` differ in sign (negative vs not), by
    /// bisection to `t` resolution `2⁻⁵²`; `None` otherwise.
    pub fn zero(&self) -> Option<f64> {
        if (self.g0 < 0.0) == (self.g1 < 0.0) {
            return None;
        }
        let (mut lo, mut hi) = (0.0, 1.0);
        for _ in 0..52 {
            let mid = 0.5 * (lo + hi);
            if (self.at(mid) < 0.0) == (self.g0 < 0.0) {
                lo = mid;
            } else {
                hi = mid;
            }
        }
        Some(0.5 * (lo + hi))
    }
}
