//! The GPU implementation of the screen contract ([`Screener`]): pack each model (f64 scaling,
//! f32 copy) and screen the whole batch in one tiled dispatch.

use super::GpuScreen;
use crate::flutter::{Flow, ModalModel};
use crate::screen::{Backend, PackedModel, ScreenError, ScreenPoint, Screener};

impl Screener for GpuScreen {
    fn screen_models(&self, models: &[ModalModel], flow: Flow, speeds_m_s: &[f64]) -> Result<Vec<ScreenPoint>, ScreenError> {
        let packed = models
            .iter()
            .enumerate()
            .map(|(position, model)| PackedModel::new(model, flow).map_err(|error| ScreenError::Pack { position, error }))
            .collect::<Result<Vec<_>, _>>()?;
        self.screen(&packed, speeds_m_s).map_err(|e| ScreenError::Device { backend: Backend::Gpu, source: Box::new(e) })
    }

    fn backend(&self) -> Backend {
        Backend::Gpu
    }

    fn adapter(&self) -> Option<String> {
        Some(self.adapter_summary())
    }
}
