//! The screen as a contract: a [`Screener`] screens a batch of modal models at the sweep's
//! speeds; [`CpuScreener`] (f64, here) and `crate::gpu::GpuScreen` (f32 WGSL) implement it with
//! the same algorithm and reduction, so the sweep engine never knows which one ran.

use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use thiserror::Error;

use super::{screen_cpu, PackError, ScreenPoint};
use crate::flutter::{Flow, ModalModel};

/// Where a design's screen ran (the dataset's `backend` column).
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Backend {
    /// The f64 CPU screen.
    Cpu,
    /// The f32 GPU (WGSL) screen.
    Gpu,
}

impl Backend {
    /// The name written in the `backend` column.
    pub fn as_str(self) -> &'static str {
        match self {
            Backend::Cpu => "cpu",
            Backend::Gpu => "gpu",
        }
    }
}

/// Why a batch could not be screened.
#[derive(Debug, Error)]
pub enum ScreenError {
    /// Model `position` of the batch cannot be prepared for this screen.
    #[error("model {position} of the batch: {error}")]
    Pack {
        /// Its position in the batch.
        position: usize,
        /// Why.
        error: PackError,
    },
    /// The device failed (dispatch, readback, lost device).
    #[error("{} screen: {source}", backend.as_str().to_uppercase())]
    Device {
        /// The screen that failed.
        backend: Backend,
        /// The device's error.
        source: Box<dyn std::error::Error + Send + Sync>,
    },
}

/// A screening backend: for each model and speed, the eigenvalues of the scaled state matrix
/// `Â(U)` reduced to a [`ScreenPoint`] (module docs of [`crate::screen`]).
pub trait Screener: Sync {
    /// Screens every model at every speed \[m/s\] for `flow`, design-major: point
    /// `d · speeds.len() + s` is model `d` at `speeds_m_s[s]`. A model whose eigenvalues are not
    /// obtained gives [`ScreenPoint::unconverged`] points.
    ///
    /// # Errors
    /// [`ScreenError`]: a model this screen cannot take, or a failed device.
    fn screen_models(&self, models: &[ModalModel], flow: Flow, speeds_m_s: &[f64]) -> Result<Vec<ScreenPoint>, ScreenError>;

    /// Which backend this is.
    fn backend(&self) -> Backend;

    /// The adapter's summary for the manifest (`None` on the CPU).
    fn adapter(&self) -> Option<String> {
        None
    }

    /// Whether this screen runs one design at a time, so that the sweep may stop a design's
    /// screen at its first suspicious point and screen on only the speeds its row uses
    /// (`sweep::Screened`); a batched device screen (the GPU) screens every speed at once.
    fn per_design(&self) -> bool {
        false
    }
}

/// The f64 CPU screen ([`screen_cpu`] per model, models in parallel).
#[derive(Clone, Copy, Debug, Default)]
pub struct CpuScreener;

impl Screener for CpuScreener {
    fn screen_models(&self, models: &[ModalModel], flow: Flow, speeds_m_s: &[f64]) -> Result<Vec<ScreenPoint>, ScreenError> {
        Ok(models.par_iter().flat_map_iter(|model| screen_cpu(model, flow, speeds_m_s)).collect())
    }

    fn backend(&self) -> Backend {
        Backend::Cpu
    }

    fn per_design(&self) -> bool {
        true
    }
}
