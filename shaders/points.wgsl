// Points: mesh vertices and patch representatives as small screen-space squares (wgpu has
// no point size). One instance a point, six vertices a square; colour and half-size in
// pixels come from the theme by kind.

struct InstanceIn {
    @location(0) position: vec3<f32>,
    @location(1) kind: u32,
};

struct VertexOut {
    @builtin(position) clip: vec4<f32>,
    @location(0) @interpolate(flat) colour: vec3<f32>,
};

@vertex
fn vs_main(in: InstanceIn, @builtin(vertex_index) vertex: u32) -> VertexOut {
    // Two triangles: (0,1,2) (2,1,3) over the corners (-1,-1) (1,-1) (-1,1) (1,1).
    var corners = array<vec2<f32>, 6>(
        vec2<f32>(-1.0, -1.0), vec2<f32>(1.0, -1.0), vec2<f32>(-1.0, 1.0),
        vec2<f32>(-1.0, 1.0), vec2<f32>(1.0, -1.0), vec2<f32>(1.0, 1.0),
    );
    let style = globals.kinds[in.kind & 7u];
    let world = (model.model * vec4<f32>(in.position, 1.0)).xyz;
    // Twice the line offset: a point sits in front of the edges that meet at it.
    let lifted = world + (globals.eye.xyz - world) * (2.0 * globals.viewport.z);
    var clip = globals.view_proj * vec4<f32>(lifted, 1.0);
    let pixel = 2.0 / globals.viewport.xy;
    clip = vec4<f32>(clip.xy + corners[vertex % 6u] * style.w * pixel * clip.w, clip.zw);
    var out: VertexOut;
    out.clip = clip;
    out.colour = style.rgb;
    return out;
}

@fragment
fn fs_main(in: VertexOut) -> @location(0) vec4<f32> {
    var colour = in.colour;
    if globals.flags.x == 1u {
        colour = srgb_to_linear(colour);
    }
    return vec4<f32>(colour, 1.0);
}
