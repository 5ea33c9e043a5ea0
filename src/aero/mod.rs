//! Strip-theory aerodynamics (§A): sectional airloads generalised onto the modes as modal
//! operators ([`ModalAero`], §F1), the 3-D scaling `κ` of SST/TST/MST, the lift deficiency
//! (§A4) and the vortex lattice that can supply `κ`. Coupled with the structure by
//! [`crate::flutter::ModalModel::new`].

mod deficiency;
mod operators;
mod scaling;
mod strip;
pub mod vlm;

pub use deficiency::LiftDeficiency;
pub use operators::ModalAero;
pub(crate) use operators::{AeroSensitivity, StripCoefficients, OPERATORS};
pub use scaling::{matched_edge_factor, Planform3d, Scaling, StripTheory};
pub use strip::modal_aero;
pub(crate) use strip::{motions, strip_coefficients};

/// Errors of the aerodynamic model.
#[derive(Debug, thiserror::Error)]
pub enum AeroError {
    /// A 3-D strip theory asked for outside its validity range, or missing its data.
    #[error("{0}")]
    OutOfRange(String),
    /// The vortex lattice refused the planform.
    #[error("vortex lattice: {0}")]
    Lattice(#[from] vlm::VlmError),
}
