//! The WGSL sources, loaded with `include_str!`. `common.wgsl` (the per-view uniforms) is
//! prepended to each pipeline's shader, since WGSL has no includes.

/// Shared declarations.
pub const COMMON: &str = include_str!("../../shaders/common.wgsl");

/// Each pipeline's shader file name and source (without the common part).
pub const SOURCES: [(&str, &str); 3] = [
    ("mesh.wgsl", include_str!("../../shaders/mesh.wgsl")),
    ("lines.wgsl", include_str!("../../shaders/lines.wgsl")),
    ("markers.wgsl", include_str!("../../shaders/markers.wgsl")),
];

/// The full source of a pipeline's shader (common part first).
pub fn full_source(name: &str) -> Option<String> {
    SOURCES
        .iter()
        .find(|(n, _)| *n == name)
        .map(|(_, s)| format!("{COMMON}\n{s}"))
}

/// A shader module for `name` (one of [`SOURCES`]).
pub fn module(device: &wgpu::Device, name: &str) -> wgpu::ShaderModule {
    let source = full_source(name).unwrap_or_else(|| format!("// unknown shader {name}"));
    device.create_shader_module(wgpu::ShaderModuleDescriptor {
        label: Some(name),
        source: wgpu::ShaderSource::Wgsl(source.into()),
    })
}
