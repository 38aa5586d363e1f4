// Dual graph: an arc between the centroids of every two adjacent faces, coloured by the
// patch of its faces (read from the per-face label buffer), grey when fuzzy or when the two
// faces lie in different patches. Centroids are lifted off the surface on the CPU.

@group(1) @binding(1) var<storage, read> labels: array<u32>;

struct VertexIn {
    @location(0) position: vec3<f32>,
    // The face whose centroid this end is, and the face at the other end.
    @location(1) face: u32,
    @location(2) other: u32,
};

struct VertexOut {
    @builtin(position) clip: vec4<f32>,
    @location(0) @interpolate(flat) colour: vec3<f32>,
};

@vertex
fn vs_main(in: VertexIn) -> VertexOut {
    let world = (model.model * vec4<f32>(in.position, 1.0)).xyz;
    let lifted = world + (globals.eye.xyz - world) * globals.viewport.z;
    let a = labels[in.face];
    let b = labels[in.other];
    var colour = globals.fuzzy.rgb;
    if a == b {
        colour = patch_colour(a);
    }
    var out: VertexOut;
    out.clip = globals.view_proj * vec4<f32>(lifted, 1.0);
    // Contrast against faces of the same patch: mix towards the theme's dual-arc colour.
    out.colour = mix(colour, globals.kinds[7].rgb, 0.45);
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
