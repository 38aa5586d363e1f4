//! The renderer: draws a [`Scene`] of meshes with patch colours, edges, vertices, the dual
//! graph, normals and textures with wgpu, into egui or headless into an image.
//!
//! - [`Scene`], [`Model`], [`DisplayOptions`]: what is drawn.
//! - [`OrbitCamera`], [`pick_face`]: how it is looked at and pointed into.
//! - [`Renderer`]: pipelines and GPU caches for a given colour format; `prepare` then
//!   `paint` (inside someone else's pass, e.g. an egui-wgpu paint callback) or `render`
//!   (own pass, e.g. into an [`OffscreenTarget`] shown as an egui texture).
//! - [`HeadlessRenderer`], [`render_to_image`]: without a window, for the CLI and tests.
//!
//! - [`Lod`], [`LodPolicy`]: a simplified copy of a big mesh, drawn instead of it while the
//!   view moves ([`Renderer::set_level_of_detail`]).
//! - [`colouring`]: which palette colour each patch gets (touching patches differ), shared
//!   with the coloured files of [`crate::export`]; [`ramp_colour`]: the thickness ramp.
//!
//! Vertex data lives in GPU buffers built once per mesh; each face's palette slot lives in a
//! per-face storage buffer that the shaders turn into colours (or, for a model given colours
//! of its own, [`Model::set_face_colours`], the colour itself), so a re-colour writes 4 bytes a
//! face and nothing else, and a move writes one uniform.

mod camera;
pub mod colouring;
mod geometry;
mod headless;
mod lod;
mod palette;
mod renderer;
mod scene;
mod up_axis;

pub use camera::{OrbitCamera, pick_face, pick_point};
pub use colouring::{PatchColours, colour_patches, patch_adjacency};
pub use headless::{
    HEADLESS_FORMAT, HeadlessOptions, HeadlessRenderer, OffscreenTarget, Readback,
    device_descriptor, quiet_vulkan_probes, render_to_image, request_adapter,
};
pub use lod::{Lod, LodPolicy};
pub use palette::{
    FUZZY_GREY, Kind, MIN_PALETTE_DELTA_E, PATCH_PALETTE, RAMP_STEPS, THICKNESS_RAMP, Theme,
    cielab, delta_e, ramp_colour, slot_colour, slot_colour_bytes,
};
pub use renderer::{
    DEPTH_FORMAT, Renderer, UploadStats, default_sample_count, display_format,
    supported_sample_count,
};
pub use scene::{DisplayOptions, HIGHLIGHT_BIT, Model, OWN_COLOUR_BIT, Scene};
pub use up_axis::UpAxis;

/// The text every pipeline shares (`shaders/common.wgsl`): uniform structs, their bindings,
/// the patch palette lookup and the sRGB conversion. See [`shader_source`].
pub const SHADER_PRELUDE: &str = renderer::COMMON_WGSL;

/// A pipeline's complete WGSL: its `enable` directives (which must come first), then
/// [`SHADER_PRELUDE`], then the rest of its file. What the renderer compiles.
pub fn shader_source(file_text: &str) -> String {
    let (directives, body): (Vec<&str>, Vec<&str>) = file_text
        .lines()
        .partition(|l| l.trim_start().starts_with("enable "));
    let mut out = String::with_capacity(SHADER_PRELUDE.len() + file_text.len() + 2);
    for d in directives {
        out.push_str(d);
        out.push('\n');
    }
    out.push_str(SHADER_PRELUDE);
    out.push('\n');
    for l in body {
        out.push_str(l);
        out.push('\n');
    }
    out
}

/// The pipelines' file texts, by file name (each compiled as [`shader_source`] of it).
pub const SHADERS: [(&str, &str); 8] = [
    ("mesh.wgsl", renderer::MESH_WGSL),
    ("mesh_indexed.wgsl", renderer::MESH_INDEXED_WGSL),
    ("lines.wgsl", renderer::LINES_WGSL),
    ("wide_lines.wgsl", renderer::WIDE_LINES_WGSL),
    ("outline.wgsl", renderer::OUTLINE_WGSL),
    ("points.wgsl", renderer::POINTS_WGSL),
    ("dual_graph.wgsl", renderer::DUAL_GRAPH_WGSL),
    ("fxaa.wgsl", renderer::FXAA_WGSL),
];

/// What can go wrong while rendering.
#[derive(Debug, thiserror::Error)]
pub enum RenderError {
    /// No GPU adapter (not even a software one such as lavapipe) was found.
    #[error(
        "no GPU adapter found ({0}); install a Vulkan driver (e.g. mesa-vulkan-drivers for lavapipe) or set WGPU_BACKEND / WGPU_ADAPTER_NAME"
    )]
    NoAdapter(String),
    /// The adapter refused to open a device.
    #[error("could not open a GPU device: {0}")]
    RequestDevice(#[from] wgpu::RequestDeviceError),
    /// Waiting for the GPU failed (device lost or timeout).
    #[error("waiting for the GPU failed: {0}")]
    Poll(#[from] wgpu::PollError),
    /// Mapping the read-back buffer failed.
    #[error("reading the image back failed: {0}")]
    ReadBack(String),
    /// The image would have no pixels.
    #[error("cannot render an empty image ({width}x{height})")]
    EmptyImage {
        /// Requested width.
        width: u32,
        /// Requested height.
        height: u32,
    },
    /// Labels were given for a different number of faces than the mesh has.
    #[error("model {model:?}: {labels} labels for {faces} faces")]
    LabelCount {
        /// Model name.
        model: String,
        /// Labels given.
        labels: usize,
        /// Faces of the mesh.
        faces: usize,
    },
    /// A representative or highlighted half-edge names an element the mesh lacks.
    #[error("model {model:?}: {element} does not exist")]
    InvalidElement {
        /// Model name.
        model: String,
        /// The element, e.g. "face 12".
        element: String,
    },
    /// A buffer the model needs is larger than the device allows.
    #[error(
        "model {model:?} is too large to draw on this GPU: its {buffer} need {bytes} bytes, the device allows {limit}"
    )]
    TooLarge {
        /// Model name.
        model: String,
        /// What the buffer holds, e.g. "faces".
        buffer: &'static str,
        /// Bytes it needs.
        bytes: u64,
        /// The device's limit for such a buffer.
        limit: u64,
    },
}

impl From<wgpu::BufferAsyncError> for RenderError {
    fn from(e: wgpu::BufferAsyncError) -> Self {
        RenderError::ReadBack(e.to_string())
    }
}
