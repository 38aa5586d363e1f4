// Faces, indexed: shared vertices (position; normal in a second buffer), the face found
// from `@builtin(primitive_index)`. Same shading as mesh.wgsl, which the renderer falls back
// to where the device lacks `Features::PRIMITIVE_INDEX` or the mesh has corner UVs.
//
// Globals, ModelUniform, their bindings, FUZZY, patch_colour and srgb_to_linear come from
// common.wgsl, which the renderer puts in front of this text.

enable primitive_index;

@group(1) @binding(1) var<storage, read> labels: array<u32>;

fn shade(base: vec3<f32>, normal: vec3<f32>) -> vec4<f32> {
    let n = normalize(normal);
    // Two-sided: meshes may be open or inconsistently oriented after cuts.
    let diffuse = abs(dot(n, globals.light_dir.xyz));
    var colour = base * (0.3 + 0.7 * diffuse);
    colour = clamp(colour, vec3<f32>(0.0), vec3<f32>(1.0));
    if globals.flags.x == 1u {
        colour = srgb_to_linear(colour);
    }
    return vec4<f32>(colour, 1.0);
}

// Smooth shading: position and vertex normal.
struct SmoothOut {
    @builtin(position) clip: vec4<f32>,
    @location(0) world: vec3<f32>,
    @location(1) normal: vec3<f32>,
};

@vertex
fn vs_main(@location(0) position: vec3<f32>, @location(1) normal: vec3<f32>) -> SmoothOut {
    let world = model.model * vec4<f32>(position, 1.0);
    var out: SmoothOut;
    out.clip = globals.view_proj * world;
    out.world = world.xyz;
    out.normal = (model.normal * vec4<f32>(normal, 0.0)).xyz;
    return out;
}

@fragment
fn fs_main(in: SmoothOut, @builtin(primitive_index) face: u32) -> @location(0) vec4<f32> {
    // Derivatives need uniform control flow: compute them first.
    var n = cross(dpdx(in.world), dpdy(in.world));
    if dot(in.normal, in.normal) > 1e-20 {
        n = in.normal;
    }
    return shade(patch_colour(labels[face]), n);
}

// Flat shading (the default): position only, the normal from screen-space derivatives.
struct FlatOut {
    @builtin(position) clip: vec4<f32>,
    @location(0) world: vec3<f32>,
};

@vertex
fn vs_flat(@location(0) position: vec3<f32>) -> FlatOut {
    let world = model.model * vec4<f32>(position, 1.0);
    var out: FlatOut;
    out.clip = globals.view_proj * world;
    out.world = world.xyz;
    return out;
}

@fragment
fn fs_flat(in: FlatOut, @builtin(primitive_index) face: u32) -> @location(0) vec4<f32> {
    let n = cross(dpdx(in.world), dpdy(in.world));
    return shade(patch_colour(labels[face]), n);
}
