// Flat-shaded meshes: block facets, gripper solids, the sphere's fill, ghosts, contact shadows.

struct VertexIn {
    @location(0) position: vec3<f32>,
    @location(1) normal: vec3<f32>,
    @location(2) colour: vec4<f32>,
    @location(3) facet: u32,
};

struct InstanceIn {
    @location(4) m0: vec4<f32>,
    @location(5) m1: vec4<f32>,
    @location(6) m2: vec4<f32>,
    @location(7) m3: vec4<f32>,
    @location(8) n0: vec4<f32>,
    @location(9) n1: vec4<f32>,
    @location(10) n2: vec4<f32>,
    // Linear rgb multiplier and alpha.
    @location(11) tint: vec4<f32>,
    // x: hovered facet id, y: 1 when a facet is hovered.
    @location(12) hover: vec4<u32>,
};

struct VertexOut {
    @builtin(position) clip: vec4<f32>,
    @location(0) colour: vec4<f32>,
    @location(1) normal: vec3<f32>,
};

const HOVER_TINT: f32 = 0.35;

@vertex
fn vs_main(v: VertexIn, i: InstanceIn) -> VertexOut {
    let model = mat4x4<f32>(i.m0, i.m1, i.m2, i.m3);
    let normal_matrix = mat3x3<f32>(i.n0.xyz, i.n1.xyz, i.n2.xyz);
    var out: VertexOut;
    out.clip = view.view_proj * (model * vec4<f32>(v.position, 1.0));
    out.normal = normalize(normal_matrix * v.normal);
    var c = v.colour.rgb * i.tint.rgb;
    if (i.hover.y == 1u && v.facet == i.hover.x) {
        c = mix(c, vec3<f32>(1.0), HOVER_TINT);
    }
    out.colour = vec4<f32>(c, v.colour.a * i.tint.a);
    return out;
}

@fragment
fn fs_main(in: VertexOut) -> @location(0) vec4<f32> {
    var f = 1.0;
    if (view.light.z > 0.5) {
        f = view.light.x + view.light.y * max(dot(normalize(in.normal), view.light_dir.xyz), 0.0);
    }
    return vec4<f32>(in.colour.rgb * f, in.colour.a);
}

// Contact shadow: the mesh projected onto the table (z = 0.3 mm) along the shadow direction
// (view.shadow_dir, pointing down), one layer thanks to the stencil test in the pipeline.
@vertex
fn vs_shadow(v: VertexIn, i: InstanceIn) -> @builtin(position) vec4<f32> {
    let model = mat4x4<f32>(i.m0, i.m1, i.m2, i.m3);
    let w = (model * vec4<f32>(v.position, 1.0)).xyz;
    let d = view.shadow_dir.xyz;
    let p = w - d * (w.z / d.z);
    return view.view_proj * vec4<f32>(p.x, p.y, 0.0003, 1.0);
}

@fragment
fn fs_shadow() -> @location(0) vec4<f32> {
    return view.shadow_colour;
}
