// Per-view uniforms shared by every pipeline (group 0, binding 0, dynamic offset per view).
// Prepended to each shader by the renderer (WGSL has no includes).
struct ViewUniform {
    view_proj: mat4x4<f32>,
    // xyz: eye position (perspective, w = 1) or the direction toward the eye (orthographic, w = 0).
    eye: vec4<f32>,
    // xyz: unit direction toward the light (world).
    light_dir: vec4<f32>,
    // x: ambient, y: diffuse, z: 1 lit / 0 flat colours.
    light: vec4<f32>,
    // x, y: view size (px).
    viewport: vec4<f32>,
    shadow_colour: vec4<f32>,
    // Direction the contact shadow is cast along (z < 0).
    shadow_dir: vec4<f32>,
};

@group(0) @binding(0) var<uniform> view: ViewUniform;

// Moves a world point toward the eye by `fraction` of its distance (perspective) or by
// `fraction` metres (orthographic): keeps outlines and markers in front of the surface they
// lie on without a depth-state bias.
fn toward_eye(p: vec3<f32>, fraction: f32) -> vec3<f32> {
    if (view.eye.w > 0.5) {
        return p + (view.eye.xyz - p) * fraction;
    }
    return p + view.eye.xyz * fraction;
}
