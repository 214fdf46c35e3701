// The table top at z = 0: a square with a minor and a major grid, fading out at its edge.

struct VertexOut {
    @builtin(position) clip: vec4<f32>,
    @location(0) world: vec2<f32>,
};

@vertex
fn vs_main(@builtin(vertex_index) k: u32) -> VertexOut {
    var xs = array<f32, 6>(-1.0, 1.0, 1.0, -1.0, 1.0, -1.0);
    var ys = array<f32, 6>(-1.0, -1.0, 1.0, -1.0, 1.0, 1.0);
    let h = view.table.z;
    let p = view.table_centre.xy + vec2<f32>(xs[k], ys[k]) * h;
    var out: VertexOut;
    out.clip = view.view_proj * vec4<f32>(p, 0.0, 1.0);
    out.world = p;
    return out;
}

// Coverage of grid lines one pixel wide with spacing `s` at `p`.
fn grid(p: vec2<f32>, s: f32) -> f32 {
    let q = p / s;
    let w = fwidth(q);
    let g = abs(fract(q - 0.5) - 0.5) / max(w, vec2<f32>(1e-6));
    return 1.0 - min(min(g.x, g.y), 1.0);
}

@fragment
fn fs_main(in: VertexOut) -> @location(0) vec4<f32> {
    var c = view.table_colour.rgb;
    c = mix(c, view.grid_minor.rgb, grid(in.world, view.table.x));
    c = mix(c, view.grid_major.rgb, grid(in.world, view.table.y));
    let r = length(in.world - view.table_centre.xy) / view.table.z;
    let fade = 1.0 - smoothstep(0.7, 1.0, r);
    return vec4<f32>(c, fade);
}

// The view's background: a full-view triangle at the far plane that also resets depth, so
// views sharing a target each start clear.
@vertex
fn vs_background(@builtin(vertex_index) k: u32) -> @builtin(position) vec4<f32> {
    let x = f32(i32(k & 1u) * 4 - 1);
    let y = f32(i32(k >> 1u) * 4 - 1);
    return vec4<f32>(x, y, 1.0, 1.0);
}

@fragment
fn fs_background() -> @location(0) vec4<f32> {
    return view.background;
}
