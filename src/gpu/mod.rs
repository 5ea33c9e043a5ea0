//! Everything wgpu (feature `gpu`): adapter choice, device, buffers, the screening pipeline,
//! dispatch tiling and readback. Nothing else in the crate touches wgpu.
//!
//! [`GpuScreen`] runs `shaders/screen.wgsl`, the f32 twin of the CPU screen, and implements the
//! screen contract [`Screener`](crate::screen::Screener)
//! ([`crate::screen`]): one invocation per `(design, speed)` builds the scaled state
//! matrix from a [`PackedModel`](crate::screen::PackedModel) and reduces its eigenvalues
//! to a [`ScreenPoint`](crate::screen::ScreenPoint).

mod adapter;
mod screen;
mod screener;

use thiserror::Error;

/// Workgroup width of both entry points (`@workgroup_size(64)` in the shader).
pub(crate) const WORKGROUP_SIZE: u32 = 64;

pub use screen::{GpuEigenvalues, GpuScreen, DEFAULT_MAX_INVOCATIONS_PER_DISPATCH};

/// Why the GPU screen failed.
#[derive(Debug, Error)]
pub enum GpuError {
    /// The adapter refused the device.
    #[error("GPU device request failed: {0}")]
    RequestDevice(#[from] wgpu::RequestDeviceError),
    /// Shader compilation or pipeline creation failed (a bug, or an unsupported driver).
    #[error("GPU shader/pipeline creation failed: {0}")]
    Pipeline(String),
    /// wgpu reported an error while encoding or submitting work.
    #[error("GPU dispatch failed: {0}")]
    Dispatch(String),
    /// Waiting for the device failed (device lost, timeout).
    #[error("GPU poll failed: {0}")]
    Poll(#[from] wgpu::PollError),
    /// Mapping the result buffer failed.
    #[error("GPU readback failed: {0}")]
    Readback(String),
    /// The request cannot be tiled to the adapter's limits (or is malformed).
    #[error("GPU request does not fit: {0}")]
    Size(String),
}
