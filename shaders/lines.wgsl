// Lines: mesh edges (interior, boundary), the highlighted hole loop and face normals.
// Colours come from the theme by kind; each vertex is pulled a little towards the eye along
// its view ray, which keeps its screen position and puts it in front of its own faces.
// Interior edges are blended over the faces with the model's edge opacity (model.params.x,
// lower where the edges crowd on screen), so that the patch colours show through them; the
// other kinds are opaque.

struct VertexIn {
    @location(0) position: vec3<f32>,
    @location(1) kind: u32,
};

struct VertexOut {
    @builtin(position) clip: vec4<f32>,
    @location(0) @interpolate(flat) colour: vec3<f32>,
    @location(1) @interpolate(flat) alpha: f32,
};

fn kind_alpha(kind: u32) -> f32 {
    return select(1.0, model.params.x, kind == 0u);
}

fn lifted_clip(position: vec3<f32>) -> vec4<f32> {
    let world = (model.model * vec4<f32>(position, 1.0)).xyz;
    let lifted = world + (globals.eye.xyz - world) * globals.viewport.z;
    return globals.view_proj * vec4<f32>(lifted, 1.0);
}

@vertex
fn vs_main(in: VertexIn) -> VertexOut {
    var out: VertexOut;
    out.clip = lifted_clip(in.position);
    out.colour = globals.kinds[in.kind & 7u].rgb;
    out.alpha = kind_alpha(in.kind & 7u);
    return out;
}

// Mesh edges, indexed into the shared vertex positions: one draw per kind, the kind passed
// as the (single) instance's index.
@vertex
fn vs_indexed(@location(0) position: vec3<f32>, @builtin(instance_index) kind: u32) -> VertexOut {
    var out: VertexOut;
    out.clip = lifted_clip(position);
    out.colour = globals.kinds[kind & 7u].rgb;
    out.alpha = kind_alpha(kind & 7u);
    return out;
}

@fragment
fn fs_main(in: VertexOut) -> @location(0) vec4<f32> {
    var colour = in.colour;
    if globals.flags.x == 1u {
        colour = srgb_to_linear(colour);
    }
    return vec4<f32>(colour, in.alpha);
}
