// Screen-space wide line segments (facet outlines, arcs, paths, the table grid): six vertices
// per segment, each knowing its corner.

struct LineIn {
    @location(0) a: vec3<f32>,
    @location(1) b: vec3<f32>,
    @location(2) colour: vec4<f32>,
    @location(3) width: f32,
    @location(4) corner: u32,
};

struct VertexOut {
    @builtin(position) clip: vec4<f32>,
    @location(0) colour: vec4<f32>,
};

@vertex
fn vs_main(l: LineIn) -> VertexOut {
    let k = l.corner;
    let ca = view.view_proj * vec4<f32>(toward_eye(l.a, 0.003), 1.0);
    let cb = view.view_proj * vec4<f32>(toward_eye(l.b, 0.003), 1.0);
    let size = view.viewport.xy;
    let sa = ca.xy / ca.w * size * 0.5;
    let sb = cb.xy / cb.w * size * 0.5;
    var d = sb - sa;
    if (length(d) < 1e-6) {
        d = vec2<f32>(1.0, 0.0);
    }
    d = normalize(d);
    let n = vec2<f32>(-d.y, d.x);
    // Corners: (end, side) for two triangles.
    var ends = array<f32, 6>(0.0, 1.0, 1.0, 0.0, 1.0, 0.0);
    var sides = array<f32, 6>(-1.0, -1.0, 1.0, -1.0, 1.0, 1.0);
    let e = ends[k];
    let s = sides[k];
    let half = 0.5 * l.width;
    let c = mix(ca, cb, e);
    // Extend by half a width past each end so corners join.
    let offset_px = n * s * half + d * (e * 2.0 - 1.0) * half;
    var out: VertexOut;
    out.clip = vec4<f32>(c.xy + offset_px / (size * 0.5) * c.w, c.z, c.w);
    out.colour = l.colour;
    return out;
}

@fragment
fn fs_main(in: VertexOut) -> @location(0) vec4<f32> {
    return in.colour;
}
