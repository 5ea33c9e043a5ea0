//! barchain — flutter and divergence analysis of flexible slender wings with Hencky's bar-chain
//! model (rigid segments joined by bending and torsion springs) and strip-theory aerodynamics.
//!
//! Section references (§S2, §F3 …) point into `theory.md` (shipped as `docs/theory.md`).
//! Data flow: [`case::Case`] → [`structure::BarChain`] → modes → [`flutter::ModalModel`] →
//! solvers (p, p-k, lag-state p, divergence) → reports; the sweep engine batches the last steps.

pub mod aero;
pub mod case;
pub mod eig;
pub mod error;
pub mod flutter;
pub mod gradient;
#[cfg(feature = "gpu")]
pub mod gpu;
pub mod report;
pub mod screen;
pub mod section;
pub mod statics;
pub mod structure;
pub mod study;
pub mod sweep;
pub mod wing;

pub use error::{ensure_finite, Error};
pub use wing::WingModel;

/// The crate version printed in every JSON output.
pub const VERSION: &str = env!("CARGO_PKG_VERSION");
