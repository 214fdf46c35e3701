// Round markers facing the camera (candidate grasps, the down direction), with a dark rim.

struct MarkerIn {
    @location(0) centre: vec3<f32>,
    @location(1) colour: vec4<f32>,
    @location(2) size: f32,
};

struct VertexOut {
    @builtin(position) clip: vec4<f32>,
    @location(0) colour: vec4<f32>,
    @location(1) local: vec2<f32>,
    @location(2) radius_px: f32,
};

@vertex
fn vs_main(@builtin(vertex_index) k: u32, m: MarkerIn) -> VertexOut {
    let c = view.view_proj * vec4<f32>(toward_eye(m.centre, 0.006), 1.0);
    var xs = array<f32, 6>(-1.0, 1.0, 1.0, -1.0, 1.0, -1.0);
    var ys = array<f32, 6>(-1.0, -1.0, 1.0, -1.0, 1.0, 1.0);
    let local = vec2<f32>(xs[k], ys[k]);
    let r = 0.5 * m.size + 1.0;
    var out: VertexOut;
    out.clip = vec4<f32>(c.xy + local * r / (view.viewport.xy * 0.5) * c.w, c.z, c.w);
    out.colour = m.colour;
    out.local = local * r;
    out.radius_px = 0.5 * m.size;
    return out;
}

@fragment
fn fs_main(in: VertexOut) -> @location(0) vec4<f32> {
    let d = length(in.local);
    let r = in.radius_px;
    // Antialiased disc edge over one pixel.
    let alpha = clamp(r + 0.5 - d, 0.0, 1.0);
    if (alpha <= 0.0) {
        discard;
    }
    let rim = smoothstep(r - 2.0, r - 1.0, d);
    let c = mix(in.colour.rgb, vec3<f32>(0.02, 0.02, 0.03), rim);
    return vec4<f32>(c, alpha * in.colour.a);
}
