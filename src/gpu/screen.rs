//! The screening pipeline: device, buffers, dispatch tiled to the adapter's limits, readback.

use std::sync::mpsc;

use bytemuck::{Pod, Zeroable};

use super::{adapter, GpuError, WORKGROUP_SIZE};
use crate::screen::{PackedModel, ScreenPoint, MAX_STATE};

/// Default cap on invocations per dispatch: keeps one submission far below OS GPU watchdogs
/// (~2 s) even on slow adapters, while big enough to fill any GPU.
pub const DEFAULT_MAX_INVOCATIONS_PER_DISPATCH: u32 = 1 << 20;

const SHADER: &str = include_str!("../../shaders/screen.wgsl");

// Result flags (`FLAG_*` in the shader).
const FLAG_CONVERGED: u32 = 1;
const FLAG_HAS_OSCILLATORY: u32 = 2;
const FLAG_HAS_REAL: u32 = 4;

/// `ScreenParams` / `EigenParams` of the shader (same layout).
#[repr(C)]
#[derive(Clone, Copy, Pod, Zeroable)]
struct DispatchParams {
    /// Designs (screen) or matrix order `n` (eigenvalues).
    a: u32,
    /// Speeds (screen) or matrices (eigenvalues).
    b: u32,
    row_pitch: u32,
    pad: u32,
}

/// `ScreenResult` of the shader.
#[repr(C)]
#[derive(Clone, Copy, Pod, Zeroable)]
struct RawScreenResult {
    max_oscillatory_real: f32,
    oscillatory_frequency_hz: f32,
    min_damping_ratio: f32,
    max_real_root: f32,
    flags: u32,
}

impl RawScreenResult {
    /// The point in f64, with the empty-class conventions of [`ScreenPoint`].
    fn to_point(self) -> ScreenPoint {
        if self.flags & FLAG_CONVERGED == 0 {
            return ScreenPoint::unconverged();
        }
        let oscillatory = self.flags & FLAG_HAS_OSCILLATORY != 0;
        let real = self.flags & FLAG_HAS_REAL != 0;
        let value = |present: bool, v: f32, empty: f64| if present { f64::from(v) } else { empty };
        ScreenPoint {
            max_oscillatory_real: value(oscillatory, self.max_oscillatory_real, f64::NEG_INFINITY),
            oscillatory_frequency_hz: value(oscillatory, self.oscillatory_frequency_hz, 0.0),
            min_damping_ratio: value(oscillatory, self.min_damping_ratio, f64::INFINITY),
            max_real_root: value(real, self.max_real_root, f64::NEG_INFINITY),
            converged: true,
        }
    }
}

/// Eigenvalues of a batch of matrices from the GPU kernel (f32), see [`GpuScreen::eigenvalues`].
#[derive(Clone, Debug)]
pub struct GpuEigenvalues {
    /// Matrix order.
    pub n: usize,
    /// Real parts, `n` per matrix (matrix-major; the kernel's deflation order).
    pub re: Vec<f32>,
    /// Imaginary parts, same layout.
    pub im: Vec<f32>,
    /// Per matrix: whether the QR iteration converged (else its values are 0).
    pub converged: Vec<bool>,
}

/// A device with the compiled screening pipelines (`Send + Sync`: one instance can serve every
/// worker thread; wgpu serialises the submissions).
pub struct GpuScreen {
    device: wgpu::Device,
    queue: wgpu::Queue,
    screen_pipeline: wgpu::ComputePipeline,
    eigen_pipeline: wgpu::ComputePipeline,
    info: wgpu::AdapterInfo,
    limits: wgpu::Limits,
    max_invocations: u32,
}

/// One tiled dispatch: `n_items` items of `item_bytes` input each (designs or matrices), each
/// item `invocations_per_item` invocations of `out_bytes` output each.
struct Job<'a> {
    pipeline: &'a wgpu::ComputePipeline,
    /// Bindings (params, input, output) of the entry point.
    bindings: [u32; 3],
    /// Optional input shared by all chunks (the speeds), with its binding.
    shared: Option<(u32, &'a [u8])>,
    input: &'a [u8],
    item_bytes: u64,
    n_items: usize,
    invocations_per_item: u32,
    out_bytes: u64,
    /// Params for a chunk of `items` items: `(a, b)` of [`DispatchParams`].
    params: &'a dyn Fn(u32) -> (u32, u32),
}

impl GpuScreen {
    /// Opens the preferred adapter (hardware first; software adapters such as llvmpipe only when
    /// `allow_software`) and compiles the pipelines. `Ok(None)` when no suitable adapter exists.
    ///
    /// # Errors
    /// [`GpuError::RequestDevice`] or [`GpuError::Pipeline`] when an adapter exists but cannot be
    /// used.
    pub fn new(allow_software: bool) -> Result<Option<Self>, GpuError> {
        let Some(adapter) = adapter::choose_adapter(allow_software) else {
            return Ok(None);
        };
        let info = adapter.get_info();
        // Ask for everything the adapter offers: the tiling reads the binding/dispatch limits.
        let required_limits = adapter.limits();
        let (device, queue) = pollster::block_on(adapter.request_device(&wgpu::DeviceDescriptor {
            label: Some("barchain screen"),
            required_features: wgpu::Features::empty(),
            required_limits,
            memory_hints: wgpu::MemoryHints::Performance,
            ..Default::default()
        }))?;
        let scope = device.push_error_scope(wgpu::ErrorFilter::Validation);
        let module = device.create_shader_module(wgpu::ShaderModuleDescriptor {
            label: Some("screen.wgsl"),
            source: wgpu::ShaderSource::Wgsl(SHADER.into()),
        });
        let pipeline = |entry: &str| {
            device.create_compute_pipeline(&wgpu::ComputePipelineDescriptor {
                label: Some(entry),
                layout: None,
                module: &module,
                entry_point: Some(entry),
                compilation_options: Default::default(),
                cache: None,
            })
        };
        let screen_pipeline = pipeline("screen_main");
        let eigen_pipeline = pipeline("eigenvalues_main");
        if let Some(err) = pollster::block_on(scope.pop()) {
            return Err(GpuError::Pipeline(err.to_string()));
        }
        let limits = device.limits();
        Ok(Some(GpuScreen {
            device,
            queue,
            screen_pipeline,
            eigen_pipeline,
            info,
            limits,
            max_invocations: DEFAULT_MAX_INVOCATIONS_PER_DISPATCH,
        }))
    }

    /// The adapter's name (e.g. `NVIDIA H100 80GB HBM3`, `llvmpipe (LLVM 15.0.6, 256 bits)`).
    pub fn adapter_name(&self) -> &str {
        &self.info.name
    }

    /// `name (backend, device type)`, for logs and reports.
    pub fn adapter_summary(&self) -> String {
        format!("{} ({:?}, {:?})", self.info.name, self.info.backend, self.info.device_type)
    }

    /// Whether the adapter is a CPU implementation (llvmpipe and the like).
    pub fn is_software(&self) -> bool {
        adapter::is_software(&self.info)
    }

    /// Caps the invocations of one dispatch (default
    /// [`DEFAULT_MAX_INVOCATIONS_PER_DISPATCH`]); requests beyond it are split into several
    /// submissions. Smaller values suit adapters close to an OS watchdog; at least one design's
    /// speeds always go into one dispatch.
    pub fn set_max_invocations_per_dispatch(&mut self, invocations: u32) {
        self.max_invocations = invocations.max(1);
    }

    /// Screens every `(design, speed)`: result `design * speeds_m_s.len() + speed`.
    ///
    /// All designs share the speed list \[m/s\] (rounded to f32). The flow is the one each model
    /// was packed for. Same algorithm and reduction as [`crate::screen::screen_cpu`], in
    /// f32.
    ///
    /// # Errors
    /// [`GpuError::Size`] for an empty or oversized request, or a wgpu failure.
    pub fn screen(&self, models: &[PackedModel], speeds_m_s: &[f64]) -> Result<Vec<ScreenPoint>, GpuError> {
        if models.is_empty() || speeds_m_s.is_empty() {
            return Ok(Vec::new());
        }
        let n_speeds =
            u32::try_from(speeds_m_s.len()).map_err(|_| GpuError::Size(format!("{} speeds", speeds_m_s.len())))?;
        let speeds: Vec<f32> = speeds_m_s.iter().map(|&u| u as f32).collect();
        let params = |items: u32| (items, n_speeds);
        let bytes = self.run(Job {
            pipeline: &self.screen_pipeline,
            bindings: [0, 1, 3],
            shared: Some((2, bytemuck::cast_slice(&speeds))),
            input: bytemuck::cast_slice(models),
            item_bytes: std::mem::size_of::<PackedModel>() as u64,
            n_items: models.len(),
            invocations_per_item: n_speeds,
            out_bytes: std::mem::size_of::<RawScreenResult>() as u64,
            params: &params,
        })?;
        let raw: &[RawScreenResult] = bytemuck::cast_slice(&bytes);
        Ok(raw.iter().map(|r| r.to_point()).collect())
    }

    /// Eigenvalues of `matrices.len() / n²` row-major `n × n` f32 matrices with the screen's
    /// kernel (balance, Hessenberg, Francis QR; no reduction). For tests and diagnostics.
    ///
    /// # Errors
    /// [`GpuError::Size`] unless `1 ≤ n ≤ 24` and `n²` divides the length; wgpu failures.
    pub fn eigenvalues(&self, matrices: &[f32], n: usize) -> Result<GpuEigenvalues, GpuError> {
        if n == 0 || n > MAX_STATE || !matrices.len().is_multiple_of(n * n) {
            return Err(GpuError::Size(format!("{} values are no batch of {n}×{n} matrices", matrices.len())));
        }
        let count = matrices.len() / (n * n);
        let mut out = GpuEigenvalues { n, re: Vec::new(), im: Vec::new(), converged: Vec::new() };
        if count == 0 {
            return Ok(out);
        }
        let stride = 2 * n + 2;
        let params = |items: u32| (n as u32, items);
        let bytes = self.run(Job {
            pipeline: &self.eigen_pipeline,
            bindings: [4, 5, 6],
            shared: None,
            input: bytemuck::cast_slice(matrices),
            item_bytes: (n * n * 4) as u64,
            n_items: count,
            invocations_per_item: 1,
            out_bytes: (stride * 4) as u64,
            params: &params,
        })?;
        let values: &[f32] = bytemuck::cast_slice(&bytes);
        for m in values.chunks_exact(stride) {
            out.re.extend(m[..2 * n].iter().step_by(2));
            out.im.extend(m[1..2 * n].iter().step_by(2));
            out.converged.push(m[2 * n] == 1.0);
        }
        Ok(out)
    }

    /// Runs a job in chunks that fit the binding-size and dispatch limits; returns the
    /// concatenated output bytes.
    fn run(&self, job: Job<'_>) -> Result<Vec<u8>, GpuError> {
        let lim = &self.limits;
        let max_binding = lim.max_storage_buffer_binding_size.min(lim.max_buffer_size);
        let max_groups = u64::from(lim.max_compute_workgroups_per_dimension);
        let per_item_out = job.out_bytes * u64::from(job.invocations_per_item);
        let grid_cap = max_groups * max_groups * u64::from(WORKGROUP_SIZE);
        let invocations_per_item = u64::from(job.invocations_per_item).max(1);
        // The dispatch cap is soft (one item always fits), the grid and bindings are hard.
        let per_chunk = (max_binding / job.item_bytes)
            .min(max_binding / per_item_out)
            .min(grid_cap / invocations_per_item)
            .min((u64::from(self.max_invocations) / invocations_per_item).max(1))
            .min(job.n_items as u64);
        if per_chunk == 0 {
            return Err(GpuError::Size(format!(
                "one item needs {} invocations and {} output bytes (limits {grid_cap}, {max_binding})",
                job.invocations_per_item, per_item_out
            )));
        }
        let storage = |label, size, usage| {
            self.device.create_buffer(&wgpu::BufferDescriptor {
                label: Some(label),
                size,
                usage,
                mapped_at_creation: false,
            })
        };
        use wgpu::BufferUsages as U;
        let input = storage("input", per_chunk * job.item_bytes, U::STORAGE | U::COPY_DST);
        let output = storage("output", per_chunk * per_item_out, U::STORAGE | U::COPY_SRC);
        let readback = storage("readback", per_chunk * per_item_out, U::MAP_READ | U::COPY_DST);
        let params = storage("params", std::mem::size_of::<DispatchParams>() as u64, U::UNIFORM | U::COPY_DST);
        let shared = match job.shared {
            Some((binding, data)) if data.len() as u64 <= max_binding => {
                let buffer = storage("shared", data.len() as u64, U::STORAGE | U::COPY_DST);
                self.queue.write_buffer(&buffer, 0, data);
                Some((binding, buffer))
            }
            Some((_, data)) => return Err(GpuError::Size(format!("{} shared bytes", data.len()))),
            None => None,
        };
        let [b_params, b_input, b_output] = job.bindings;
        let mut entries = vec![
            wgpu::BindGroupEntry { binding: b_params, resource: params.as_entire_binding() },
            wgpu::BindGroupEntry { binding: b_input, resource: input.as_entire_binding() },
            wgpu::BindGroupEntry { binding: b_output, resource: output.as_entire_binding() },
        ];
        if let Some((binding, buffer)) = &shared {
            entries.push(wgpu::BindGroupEntry { binding: *binding, resource: buffer.as_entire_binding() });
        }
        let scope = self.device.push_error_scope(wgpu::ErrorFilter::Validation);
        let bind_group = self.device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("screen bindings"),
            layout: &job.pipeline.get_bind_group_layout(0),
            entries: &entries,
        });
        let mut result = Vec::with_capacity(job.n_items * per_item_out as usize);
        let mut first = 0usize;
        while first < job.n_items {
            let items = (job.n_items - first).min(per_chunk as usize);
            let in_bytes = &job.input[first * job.item_bytes as usize..(first + items) * job.item_bytes as usize];
            let out_len = items as u64 * per_item_out;
            self.queue.write_buffer(&input, 0, in_bytes);
            let (groups_x, groups_y) = grid(items as u64 * invocations_per_item, max_groups);
            let (a, b) = (job.params)(items as u32);
            let row_pitch = groups_x * WORKGROUP_SIZE;
            self.queue.write_buffer(&params, 0, bytemuck::bytes_of(&DispatchParams { a, b, row_pitch, pad: 0 }));
            let mut encoder =
                self.device.create_command_encoder(&wgpu::CommandEncoderDescriptor { label: Some("screen") });
            {
                let mut pass = encoder
                    .begin_compute_pass(&wgpu::ComputePassDescriptor { label: Some("screen"), timestamp_writes: None });
                pass.set_pipeline(job.pipeline);
                pass.set_bind_group(0, &bind_group, &[]);
                pass.dispatch_workgroups(groups_x, groups_y, 1);
            }
            encoder.copy_buffer_to_buffer(&output, 0, &readback, 0, out_len);
            self.queue.submit([encoder.finish()]);
            result.extend_from_slice(&self.read(&readback, out_len)?);
            first += items;
        }
        if let Some(err) = pollster::block_on(scope.pop()) {
            return Err(GpuError::Dispatch(err.to_string()));
        }
        Ok(result)
    }

    /// Maps `len` bytes of `buffer`, waits for the device and copies them out.
    fn read(&self, buffer: &wgpu::Buffer, len: u64) -> Result<Vec<u8>, GpuError> {
        let slice = buffer.slice(0..len);
        let (tx, rx) = mpsc::channel();
        slice.map_async(wgpu::MapMode::Read, move |r| {
            let _ = tx.send(r);
        });
        self.device.poll(wgpu::PollType::wait_indefinitely())?;
        rx.recv().map_err(|e| GpuError::Readback(e.to_string()))?.map_err(|e| GpuError::Readback(e.to_string()))?;
        let bytes = {
            let view = slice.get_mapped_range().map_err(|e| GpuError::Readback(e.to_string()))?;
            view.to_vec()
        };
        buffer.unmap();
        Ok(bytes)
    }
}

/// Workgroup grid `(x, y)` covering `invocations` with at most `max_groups` per dimension; the
/// shader's linear index is `gid.x + gid.y · x · WORKGROUP_SIZE` (extra invocations return).
fn grid(invocations: u64, max_groups: u64) -> (u32, u32) {
    let groups = invocations.div_ceil(u64::from(WORKGROUP_SIZE)).max(1);
    let x = groups.min(max_groups);
    (x as u32, groups.div_ceil(x) as u32)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_screen_can_be_shared_across_threads() {
        fn shareable<T: Send + Sync>() {}
        shareable::<GpuScreen>();
    }

    #[test]
    fn grid_covers_every_invocation_within_the_dimension_limit() {
        let wg = u64::from(WORKGROUP_SIZE);
        // Requests up to the grid capacity max_groups² · WORKGROUP_SIZE (what `run` tiles to).
        for (invocations, max_groups) in
            [(1, 65535), (64, 65535), (65, 65535), (1 << 20, 65535), (10_000_000, 65535), (576, 3), (577, 5)]
        {
            let (x, y) = grid(invocations, max_groups);
            assert!(u64::from(x) <= max_groups && u64::from(y) <= max_groups, "{invocations}: {x}×{y}");
            let covered = u64::from(x) * u64::from(y) * wg;
            assert!(covered >= invocations, "{invocations}: {x}×{y}");
            // No whole spare row of workgroups.
            assert!(covered - invocations < u64::from(x) * wg, "{invocations}: {x}×{y}");
        }
    }
}
