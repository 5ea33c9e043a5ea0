//! Adapter choice (`auto`): the best hardware adapter that can run compute shaders; a software
//! rasteriser (llvmpipe/lavapipe, SwiftShader, WARP) only when the caller allows it.

/// Whether an adapter is a CPU implementation.
pub(crate) fn is_software(info: &wgpu::AdapterInfo) -> bool {
    if info.device_type == wgpu::DeviceType::Cpu {
        return true;
    }
    let name = info.name.to_lowercase();
    ["llvmpipe", "lavapipe", "softpipe", "swiftshader", "microsoft basic render"].iter().any(|soft| name.contains(soft))
}

/// Whether the adapter can run the screen at all: compute shaders, three storage buffers per
/// stage and 64-wide workgroups.
fn is_capable(adapter: &wgpu::Adapter) -> bool {
    let limits = adapter.limits();
    adapter.get_downlevel_capabilities().flags.contains(wgpu::DownlevelFlags::COMPUTE_SHADERS)
        && limits.max_storage_buffers_per_shader_stage >= 3
        && limits.max_compute_workgroup_size_x >= super::WORKGROUP_SIZE
        && limits.max_compute_invocations_per_workgroup >= super::WORKGROUP_SIZE
}

/// Preference rank (higher is better): hardware before software, discrete before integrated
/// before virtual/other, native APIs before OpenGL.
fn rank(info: &wgpu::AdapterInfo) -> (bool, u8, u8) {
    let device = match info.device_type {
        wgpu::DeviceType::DiscreteGpu => 4,
        wgpu::DeviceType::IntegratedGpu => 3,
        wgpu::DeviceType::VirtualGpu => 2,
        wgpu::DeviceType::Other => 1,
        wgpu::DeviceType::Cpu => 0,
    };
    let backend = match info.backend {
        wgpu::Backend::Vulkan | wgpu::Backend::Metal | wgpu::Backend::Dx12 => 2,
        wgpu::Backend::Gl => 1,
        _ => 0,
    };
    (!is_software(info), device, backend)
}

/// The adapter to use, or `None` when there is no capable one (or only software adapters and
/// `allow_software` is false). Native APIs (Vulkan, Metal, DX12) are searched first, OpenGL
/// only when they offer nothing (probing GL/EGL is slow and noisy on headless machines).
/// wgpu's `WGPU_BACKEND` environment variable overrides both searches.
pub(crate) fn choose_adapter(allow_software: bool) -> Option<wgpu::Adapter> {
    [wgpu::Backends::PRIMARY, wgpu::Backends::SECONDARY]
        .into_iter()
        .find_map(|backends| best_adapter(backends, allow_software))
}

fn best_adapter(backends: wgpu::Backends, allow_software: bool) -> Option<wgpu::Adapter> {
    let desc = wgpu::InstanceDescriptor { backends, ..wgpu::InstanceDescriptor::new_without_display_handle() };
    let instance = wgpu::Instance::new(desc.with_env());
    let adapters = pollster::block_on(instance.enumerate_adapters(wgpu::Backends::all()));
    adapters
        .into_iter()
        .filter(is_capable)
        .filter(|a| allow_software || !is_software(&a.get_info()))
        .max_by_key(|a| rank(&a.get_info()))
}
