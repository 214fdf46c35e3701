// Round markers with a dark rim: discs facing the camera (a size in pixels: the down
// direction on the sphere) or lying on a surface (a size in metres: candidate grasps on the
// contact faces, hidden with the face they lie on).

struct MarkerIn {
    @location(0) centre: vec3<f32>,
    @location(1) colour: vec4<f32>,
    @location(2) size: f32,
    // xyz: surface normal; w: 1 on a surface, 0 facing the camera.
    @location(3) normal: vec4<f32>,
    @location(4) corner: u32,
};

struct VertexOut {
    @builtin(position) clip: vec4<f32>,
    @location(0) colour: vec4<f32>,
    // Position in the disc, in radii (the quad reaches past 1 for the antialiased edge).
    @location(1) local: vec2<f32>,
};

// The quad reaches this many radii so the edge can be antialiased.
const REACH: f32 = 1.25;

@vertex
fn vs_main(m: MarkerIn) -> VertexOut {
    let k = m.corner;
    var xs = array<f32, 6>(-1.0, 1.0, 1.0, -1.0, 1.0, -1.0);
    var ys = array<f32, 6>(-1.0, -1.0, 1.0, -1.0, 1.0, 1.0);
    let local = vec2<f32>(xs[k], ys[k]) * REACH;
    var out: VertexOut;
    if (m.normal.w > 0.5) {
        let n = normalize(m.normal.xyz);
        var helper = vec3<f32>(1.0, 0.0, 0.0);
        if (abs(n.x) > 0.8) {
            helper = vec3<f32>(0.0, 1.0, 0.0);
        }
        let t1 = normalize(cross(n, helper));
        let t2 = cross(n, t1);
        let r = 0.5 * m.size;
        let p = m.centre + (t1 * local.x + t2 * local.y) * r;
        out.clip = view.view_proj * vec4<f32>(toward_eye(p, 0.001), 1.0);
    } else {
        let c = view.view_proj * vec4<f32>(toward_eye(m.centre, 0.006), 1.0);
        let r_px = 0.5 * m.size;
        out.clip = vec4<f32>(c.xy + local * r_px / (view.viewport.xy * 0.5) * c.w, c.z, c.w);
    }
    out.colour = m.colour;
    out.local = local;
    return out;
}

@fragment
fn fs_main(in: VertexOut) -> @location(0) vec4<f32> {
    let d = length(in.local);
    let aa = max(fwidth(d), 1e-4);
    // Antialiased disc edge over one pixel.
    let alpha = clamp((1.0 - d) / aa + 0.5, 0.0, 1.0);
    if (alpha <= 0.0) {
        discard;
    }
    // A dark rim over the outer quarter of the radius, so a marker reads on a facet of a
    // similar colour.
    let rim = smoothstep(0.75 - 0.5 * aa, 0.75 + 0.5 * aa, d);
    let c = mix(in.colour.rgb, vec3<f32>(0.02, 0.02, 0.03), rim);
    return vec4<f32>(c, alpha * in.colour.a);
}
