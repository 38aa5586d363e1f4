// Faces: flat (screen-space derivative) or smooth (vertex normal) shading under a headlight,
// coloured by patch label (per-face storage buffer) or by the model's texture.
//
// Globals, ModelUniform, their bindings, FUZZY, patch_colour and srgb_to_linear come from
// common.wgsl, which the renderer puts in front of this text.

@group(1) @binding(1) var<storage, read> labels: array<u32>;
@group(1) @binding(2) var texture_map: texture_2d<f32>;
@group(1) @binding(3) var texture_sampler: sampler;

struct VertexIn {
    @location(0) position: vec3<f32>,
    @location(1) normal: vec3<f32>,
    @location(2) uv: vec2<f32>,
};

struct VertexOut {
    @builtin(position) clip: vec4<f32>,
    @location(0) world: vec3<f32>,
    @location(1) normal: vec3<f32>,
    @location(2) uv: vec2<f32>,
    @location(3) @interpolate(flat) colour: vec3<f32>,
};

@vertex
fn vs_main(in: VertexIn, @builtin(vertex_index) vertex: u32) -> VertexOut {
    let world = model.model * vec4<f32>(in.position, 1.0);
    var out: VertexOut;
    out.clip = globals.view_proj * world;
    out.world = world.xyz;
    out.normal = (model.normal * vec4<f32>(in.normal, 0.0)).xyz;
    out.uv = in.uv;
    // Corners are de-indexed, three per face in face order, so the face is vertex / 3.
    out.colour = patch_colour(labels[vertex / 3u]);
    return out;
}

@fragment
fn fs_main(in: VertexOut) -> @location(0) vec4<f32> {
    // Derivatives and implicit-lod sampling need uniform control flow: compute them first.
    let flat_normal = cross(dpdx(in.world), dpdy(in.world));
    let texel = textureSample(texture_map, texture_sampler, in.uv).rgb;

    var n = flat_normal;
    if globals.flags.y == 1u && dot(in.normal, in.normal) > 1e-20 {
        n = in.normal;
    }
    n = normalize(n);

    var base = in.colour;
    if model.params.y > 0.5 {
        base = texel;
    }
    // Two-sided: meshes may be open or inconsistently oriented after cuts.
    let diffuse = abs(dot(n, globals.light_dir.xyz));
    var colour = base * (0.3 + 0.7 * diffuse);
    colour = clamp(colour, vec3<f32>(0.0), vec3<f32>(1.0));
    if globals.flags.x == 1u {
        colour = srgb_to_linear(colour);
    }
    return vec4<f32>(colour, 1.0);
}
