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
    ensure_runtime_dir();
    let desc = wgpu::InstanceDescriptor { backends, ..wgpu::InstanceDescriptor::new_without_display_handle() };
    let instance = wgpu::Instance::new(desc.with_env());
    let adapters = pollster::block_on(instance.enumerate_adapters(wgpu::Backends::all()));
    adapters
        .into_iter()
        .filter(is_capable)
        .filter(|a| allow_software || !is_software(&a.get_info()))
        .max_by_key(|a| rank(&a.get_info()))
}

/// Gives the process a private `XDG_RUNTIME_DIR` when it has none, before any driver probes the
/// windowing system: Mesa's Wayland/EGL probes otherwise print `XDG_RUNTIME_DIR is invalid or
/// not set` on headless machines. The folder is `barchain-runtime-UID` in the temp folder,
/// created `0700`; one that is not ours alone (another owner, a link, open permissions) is left
/// unused.
fn ensure_runtime_dir() {
    #[cfg(unix)]
    {
        use std::os::unix::fs::{DirBuilderExt, MetadataExt, PermissionsExt};
        static ONCE: std::sync::Once = std::sync::Once::new();
        ONCE.call_once(|| {
            if std::env::var_os("XDG_RUNTIME_DIR").is_some() {
                return;
            }
            let Ok(uid) = std::fs::metadata("/proc/self").map(|m| m.uid()) else { return };
            let dir = std::env::temp_dir().join(format!("barchain-runtime-{uid}"));
            // An existing folder is checked below like a new one.
            let _ = std::fs::DirBuilder::new().mode(0o700).create(&dir);
            let private = std::fs::symlink_metadata(&dir)
                .is_ok_and(|m| m.is_dir() && m.uid() == uid && m.permissions().mode() & 0o077 == 0);
            if private {
                std::env::set_var("XDG_RUNTIME_DIR", &dir);
            }
        });
    }
}

#[cfg(all(test, unix))]
mod tests {
    use std::os::unix::fs::{MetadataExt, PermissionsExt};

    #[test]
    fn an_unset_runtime_dir_becomes_a_private_folder_of_ours() {
        // The only test of this binary that touches the variable (and the first to probe).
        std::env::remove_var("XDG_RUNTIME_DIR");
        super::ensure_runtime_dir();
        let dir = std::env::var_os("XDG_RUNTIME_DIR").expect("XDG_RUNTIME_DIR set");
        let meta = std::fs::symlink_metadata(&dir).expect("the folder exists");
        let own = std::fs::metadata("/proc/self").expect("/proc/self").uid();
        assert!(meta.is_dir() && meta.uid() == own, "{dir:?}");
        assert_eq!(meta.permissions().mode() & 0o777, 0o700, "{dir:?}");
    }
}
