//! GPU side: pipelines, per-mesh and per-model buffers cached across frames, and the draws.
//!
//! One module per primitive, each owning its pipelines and its draw calls: [`faces`]
//! (de-indexed or indexed, flat, smooth or textured), [`lines`] (edges, normals),
//! [`wide_lines`] (the highlighted loop, patch boundaries), [`outline`] (the selected model),
//! [`points`] (vertices, representatives) and [`dual_graph`]; [`fxaa`] is the post-process
//! anti-aliasing pass that runs after them on CPU adapters. What the scene's pipelines share
//! (bind group layouts, the pipeline layout, colour and depth state, vertex layouts) is in
//! [`pipeline`]; the buffers built from a mesh are in [`buffers`], and what each frame
//! uploads of them is in [`prepare`].
//!
//! # The renderer's contract
//!
//! - **Device.** Storage buffers readable in vertex shaders (every desktop backend: Vulkan,
//!   Metal, DX12). [`wgpu::Features::PRIMITIVE_INDEX`], where the device has it enabled,
//!   lets faces be drawn indexed; without it they are drawn de-indexed, with the same
//!   picture.
//! - **Target.** A colour attachment of [`Renderer::format`] with
//!   [`Renderer::sample_count`] samples and a [`DEPTH_FORMAT`] depth attachment.
//!   [`Renderer::render`] opens such a pass itself and clears both; [`Renderer::paint`]
//!   records into a pass someone else opened.
//! - **Frame.** [`Renderer::prepare`] with the scene, then `render` or `paint`, which draw
//!   what the last `prepare` saw. `prepare` uploads only what changed, and reports it in
//!   [`UploadStats`]:
//!   - a mesh's geometry once per `Arc<Mesh>` and mesh revision, shared by every model that
//!     shows that mesh; normals and the dual graph on their first use;
//!   - per model, keyed by the model's own identity (not its position in the scene, so
//!     models may be added, removed and reordered freely): a uniform (transform), written
//!     when it changes; the palette slot of each face's patch (see
//!     [`crate::render::colouring`]) or the face's own colour
//!     ([`crate::render::Model::set_face_colours`]), 4 bytes a face, written when what the
//!     faces are drawn with changes; its texture once per texture revision; its overlays (highlighted loop,
//!     representatives) when their source or the mesh changes, and its patch boundaries
//!     when they are shown and the labels changed.
//!   - What is no longer in the scene is dropped at the end of `prepare`.
//! - **Draw order.** Models in scene order; for each its faces, its outline when it is the
//!   selected one of several, edges, normals, patch boundaries, highlighted loop, dual-graph
//!   arcs, vertices, then representatives. Faces carry a depth bias and lines and points
//!   move towards the eye, so what lies on a face is drawn over it.
//! - **Level of detail.** A model's [`crate::render::Lod`] is uploaded like a mesh (once per
//!   LOD) with a slot buffer of its own, transferred from the full mesh's slots whenever the
//!   labels change; with [`Renderer::set_level_of_detail`] on it replaces the model's faces
//!   (and outline) where only faces are shown, under the same uniform, so the same transform.
//! - **Anti-aliasing.** With [`DisplayOptions::antialiasing`], a multisampled renderer
//!   resolves its samples, and a single-sampled one asks for the [`fxaa`] pass
//!   ([`Renderer::post_antialiasing`]), which [`super::OffscreenTarget::render`] runs.
//! - **Errors.** A buffer larger than the device allows is not created:
//!   [`RenderError::TooLarge`] names the model and the buffer, every frame until the mesh
//!   changes, instead of a validation error (fatal in eframe). Labels, representatives or a
//!   loop that name elements the mesh lacks are [`RenderError::LabelCount`] and
//!   [`RenderError::InvalidElement`].

mod buffers;
mod dual_graph;
mod faces;
mod fxaa;
mod lines;
mod outline;
mod pipeline;
mod points;
mod prepare;
mod wide_lines;

use std::collections::HashMap;

use bytemuck::{Pod, Zeroable};
use halfedge::{FaceId, HalfedgeId};

use super::palette::KINDS;
use super::{DisplayOptions, Model, RenderError};
use buffers::{Drawable, GpuMesh};
use dual_graph::DualGraphPipeline;
use faces::FacePipelines;
use fxaa::FxaaPipeline;
use lines::LinePipelines;
use outline::OutlinePipelines;
use pipeline::PipelineFactory;
use points::PointPipeline;
use wide_lines::WideLinePipeline;

pub(crate) use dual_graph::DUAL_GRAPH_WGSL;
pub(crate) use faces::{MESH_INDEXED_WGSL, MESH_WGSL};
pub(crate) use fxaa::FXAA_WGSL;
pub use fxaa::display_format;
pub(crate) use lines::LINES_WGSL;
pub(crate) use outline::OUTLINE_WGSL;
pub(crate) use points::POINTS_WGSL;
pub(crate) use wide_lines::WIDE_LINES_WGSL;

/// Depth format of every pipeline (what eframe's `depth_buffer: 32` gives the paint callback).
pub const DEPTH_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Depth32Float;

/// The text every pipeline shares; the shader test reads the same text.
pub(crate) const COMMON_WGSL: &str = include_str!("../../../../../shaders/common.wgsl");

/// Lines and points move this fraction of their distance towards the eye: enough to beat the
/// depth of their own faces (with the faces' slope bias), too little to show through a model.
const LINE_OFFSET: f32 = 1e-3;

/// Normal segments are this many mean edge lengths long; dual-graph centroids are lifted by
/// [`DUAL_LIFT`] of them.
const NORMAL_LENGTH: f32 = 0.5;
const DUAL_LIFT: f32 = 0.05;

/// `struct Globals` of the shaders.
#[repr(C)]
#[derive(Clone, Copy, PartialEq, Pod, Zeroable)]
struct GlobalsUniform {
    view_proj: [[f32; 4]; 4],
    eye: [f32; 4],
    light_dir: [f32; 4],
    viewport: [f32; 4],
    kinds: [[f32; 4]; KINDS],
    palette: [[f32; 4]; 16],
    fuzzy: [f32; 4],
    flags: [u32; 4],
}

/// `struct ModelUniform` of the shaders.
#[repr(C)]
#[derive(Clone, Copy, PartialEq, Pod, Zeroable)]
struct ModelUniform {
    model: [[f32; 4]; 4],
    normal: [[f32; 4]; 4],
    params: [f32; 4],
}

/// What the last [`Renderer::prepare`] wrote to the GPU; lets a caller (and the tests) check
/// that a re-colour wrote only labels and a move only a uniform.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct UploadStats {
    /// Meshes whose geometry buffers were (re)built.
    pub meshes: usize,
    /// Models whose per-face label buffer was written.
    pub labels: usize,
    /// Models whose transform uniform was written.
    pub model_uniforms: usize,
    /// Lazily built layers (normals, dual graph) and overlays (loop, representatives, patch
    /// boundaries) uploaded.
    pub layers: usize,
    /// Textures uploaded.
    pub textures: usize,
    /// Bytes written in all, globals included.
    pub bytes: u64,
    /// A buffer not created because it exceeded the device's `max_buffer_size`: its label
    /// and size. [`Renderer::prepare`] turns it into [`RenderError::TooLarge`].
    pub oversized: Option<(&'static str, u64)>,
}

/// Per-model GPU state: uniform, labels, texture and overlays.
struct GpuModel {
    mesh_key: usize,
    uniform: wgpu::Buffer,
    uniform_value: ModelUniform,
    labels: wgpu::Buffer,
    labels_len: usize,
    labels_revision: u64,
    texture: Option<(u64, wgpu::TextureView)>,
    bind_group: wgpu::BindGroup,
    highlighted: Option<Drawable>,
    highlighted_source: Option<Vec<HalfedgeId>>,
    representatives: Option<Drawable>,
    representatives_source: Vec<FaceId>,
    overlay_mesh_revision: u64,
    /// Patch boundaries, and the labels' revision they were built from (0: not built).
    boundaries: Option<Drawable>,
    boundaries_revision: u64,
    /// The model's level of detail: its face slots and bind group.
    lod: Option<GpuLod>,
    /// Seen by the current `prepare`; the others are dropped at its end.
    used: bool,
}

/// A model's level of detail on the GPU: its geometry is cached in [`Renderer::meshes`] like
/// any mesh's; the palette slot of each LOD face and the bind group that shows them (with
/// the model's own uniform) are the model's.
struct GpuLod {
    /// [`Lod::stamp`] of the LOD it shows.
    stamp: u64,
    mesh_key: usize,
    labels: wgpu::Buffer,
    bind_group: wgpu::BindGroup,
    /// The model's labels' revision its slots were transferred from (0: not yet).
    labels_revision: u64,
}

/// What `paint` draws for one model.
#[derive(Clone, Copy, PartialEq)]
struct DrawItem {
    /// The model's key in [`Renderer::models`].
    model: u64,
    faces: bool,
    /// Faces from the de-indexed corners, which carry the UVs.
    textured: bool,
    /// Faces (and outline) from the model's level of detail instead of its mesh.
    lod: bool,
    /// The selected model of a scene of several: outlined.
    outline: bool,
}

/// What a model's bind group (group 1) is made of besides the model's own buffers.
struct ModelBinding {
    layout: wgpu::BindGroupLayout,
    sampler: wgpu::Sampler,
    /// 1×1 white, bound when a model has no texture (a bind group needs every binding).
    blank_texture: wgpu::TextureView,
}

impl ModelBinding {
    fn new(device: &wgpu::Device, layout: wgpu::BindGroupLayout) -> Self {
        let sampler = device.create_sampler(&wgpu::SamplerDescriptor {
            label: Some("meshseg texture"),
            address_mode_u: wgpu::AddressMode::Repeat,
            address_mode_v: wgpu::AddressMode::Repeat,
            mag_filter: wgpu::FilterMode::Linear,
            min_filter: wgpu::FilterMode::Linear,
            ..Default::default()
        });
        let blank = device.create_texture(&wgpu::TextureDescriptor {
            label: Some("meshseg blank"),
            size: wgpu::Extent3d {
                width: 1,
                height: 1,
                depth_or_array_layers: 1,
            },
            mip_level_count: 1,
            sample_count: 1,
            dimension: wgpu::TextureDimension::D2,
            format: wgpu::TextureFormat::Rgba8Unorm,
            usage: wgpu::TextureUsages::TEXTURE_BINDING,
            view_formats: &[],
        });
        Self {
            layout,
            sampler,
            blank_texture: blank.create_view(&Default::default()),
        }
    }

    fn bind_group(
        &self,
        device: &wgpu::Device,
        uniform: &wgpu::Buffer,
        labels: &wgpu::Buffer,
        texture: Option<&wgpu::TextureView>,
    ) -> wgpu::BindGroup {
        device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("meshseg model"),
            layout: &self.layout,
            entries: &[
                wgpu::BindGroupEntry {
                    binding: 0,
                    resource: uniform.as_entire_binding(),
                },
                wgpu::BindGroupEntry {
                    binding: 1,
                    resource: labels.as_entire_binding(),
                },
                wgpu::BindGroupEntry {
                    binding: 2,
                    resource: wgpu::BindingResource::TextureView(
                        texture.unwrap_or(&self.blank_texture),
                    ),
                },
                wgpu::BindGroupEntry {
                    binding: 3,
                    resource: wgpu::BindingResource::Sampler(&self.sampler),
                },
            ],
        })
    }

    /// A model's uniform and label buffers (one label a face, at least one) and their bind
    /// group, without a texture. Fails when the labels exceed the device's buffer limits.
    fn new_model(
        &self,
        device: &wgpu::Device,
        model: &Model,
        mesh_key: usize,
    ) -> Result<GpuModel, RenderError> {
        // A binding cannot be empty: a face-less mesh still gets one (unused) label.
        let labels_len = model.mesh().num_faces().max(1);
        let bytes = 4 * labels_len as u64;
        let limits = device.limits();
        let limit = limits
            .max_buffer_size
            .min(limits.max_storage_buffer_binding_size);
        if bytes > limit {
            return Err(RenderError::TooLarge {
                model: model.name.clone(),
                buffer: "face labels",
                bytes,
                limit,
            });
        }
        let uniform = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("meshseg model"),
            size: size_of::<ModelUniform>() as u64,
            usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        let labels = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("meshseg labels"),
            size: bytes,
            usage: wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        let bind_group = self.bind_group(device, &uniform, &labels, None);
        Ok(GpuModel {
            mesh_key,
            uniform,
            // Never equal to a real uniform (params = NaN), so the first frame writes it.
            uniform_value: ModelUniform {
                params: [f32::NAN; 4],
                ..Zeroable::zeroed()
            },
            labels,
            labels_len,
            labels_revision: 0,
            texture: None,
            bind_group,
            highlighted: None,
            highlighted_source: None,
            representatives: None,
            representatives_source: Vec::new(),
            overlay_mesh_revision: 0,
            boundaries: None,
            boundaries_revision: 0,
            lod: None,
            used: true,
        })
    }
}

/// Draws a [`Scene`](super::Scene) with wgpu into any colour target of the format and sample
/// count it was made for, with a [`DEPTH_FORMAT`] depth attachment (see the module's
/// contract).
///
/// Per frame: [`Renderer::prepare`] (uploads what changed), then either
/// [`Renderer::render`] (opens its own pass that clears colour and depth: for an offscreen
/// texture, e.g. [`super::OffscreenTarget`] registered with egui as a native texture) or
/// [`Renderer::paint`] into a pass someone else opened (egui-wgpu's paint callback: keep the
/// renderer in `CallbackResources`, call `prepare` from `CallbackTrait::prepare` and `paint`
/// from `CallbackTrait::paint`; eframe then needs `depth_buffer: 32` and `multisampling`
/// equal to the renderer's sample count).
pub struct Renderer {
    format: wgpu::TextureFormat,
    sample_count: u32,
    /// Mesh edges indexed into shared positions (no feature needed), unless not wanted.
    indexed_edges: bool,
    faces: FacePipelines,
    lines: LinePipelines,
    wide_lines: WideLinePipeline,
    outline: OutlinePipelines,
    points: PointPipeline,
    dual_graph: DualGraphPipeline,
    fxaa: FxaaPipeline,
    globals: wgpu::Buffer,
    globals_bind_group: wgpu::BindGroup,
    binding: ModelBinding,
    meshes: HashMap<usize, GpuMesh>,
    /// By [`Model::key`].
    models: HashMap<u64, GpuModel>,
    draw_list: Vec<DrawItem>,
    options: DisplayOptions,
    background: wgpu::Color,
    /// Pixels a unit of length at the camera's orbit distance covers on screen (last
    /// prepared frame): what edge crowding is measured in.
    pixels_per_unit: f32,
    stats: UploadStats,
    label_scratch: Vec<u32>,
    lod_scratch: Vec<u32>,
    /// Draw levels of detail where models have them (while the view moves).
    level_of_detail: bool,
    /// What the last prepared frame draws besides the buffers' contents, and whether it
    /// differs from the one before ([`Renderer::changed`]).
    frame: Option<FrameKey>,
    changed: bool,
}

/// What a prepared frame draws, besides what the uploads count: the globals (camera, size,
/// light, theme), the display options and the draw list. Two frames with equal keys and no
/// upload between them draw the same picture.
#[derive(Clone, PartialEq)]
struct FrameKey {
    globals: GlobalsUniform,
    options: DisplayOptions,
    draw_list: Vec<DrawItem>,
}

impl Renderer {
    /// Pipelines for colour targets of `format` with `sample_count` samples (1 or 4; see
    /// [`supported_sample_count`]). Needs storage buffers in vertex shaders (every desktop
    /// backend: Vulkan, Metal, DX12). Draws indexed where `device` has
    /// [`wgpu::Features::PRIMITIVE_INDEX`] enabled (see [`Renderer::with_indexing`]).
    pub fn new(device: &wgpu::Device, format: wgpu::TextureFormat, sample_count: u32) -> Self {
        Self::with_indexing(device, format, sample_count, true)
    }

    /// Like [`Renderer::new`]; `indexed` false keeps the de-indexed geometry (three 32-byte
    /// corners a face, two 16-byte ends an edge) even where indexed drawing is possible, e.g.
    /// to compare the two.
    ///
    /// Indexed, a mesh uploads one 12-byte position (and normal) a vertex with faces and edges
    /// as indices: a third of the vertex shading and a fraction of the memory. The face of a
    /// fragment then comes from `@builtin(primitive_index)`, so indexed faces need
    /// [`wgpu::Features::PRIMITIVE_INDEX`] on `device` (else only edges are indexed);
    /// textured faces (corner UVs) are always drawn de-indexed.
    pub fn with_indexing(
        device: &wgpu::Device,
        format: wgpu::TextureFormat,
        sample_count: u32,
        indexed: bool,
    ) -> Self {
        let indexed_faces = indexed && device.features().contains(wgpu::Features::PRIMITIVE_INDEX);
        let (globals_layout, model_layout) = pipeline::bind_group_layouts(device);
        let factory =
            PipelineFactory::new(device, format, sample_count, &globals_layout, &model_layout);
        let globals = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("meshseg globals"),
            size: size_of::<GlobalsUniform>() as u64,
            usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        let globals_bind_group = device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("meshseg globals"),
            layout: &globals_layout,
            entries: &[wgpu::BindGroupEntry {
                binding: 0,
                resource: globals.as_entire_binding(),
            }],
        });
        Self {
            format,
            sample_count,
            indexed_edges: indexed,
            faces: FacePipelines::new(&factory, indexed_faces),
            lines: LinePipelines::new(&factory),
            wide_lines: WideLinePipeline::new(&factory),
            outline: OutlinePipelines::new(&factory),
            points: PointPipeline::new(&factory),
            dual_graph: DualGraphPipeline::new(&factory),
            fxaa: FxaaPipeline::new(device, format),
            globals,
            globals_bind_group,
            binding: ModelBinding::new(device, model_layout),
            meshes: HashMap::new(),
            models: HashMap::new(),
            draw_list: Vec::new(),
            options: DisplayOptions::default(),
            background: wgpu::Color::BLACK,
            pixels_per_unit: 1.0,
            stats: UploadStats::default(),
            label_scratch: Vec::new(),
            lod_scratch: Vec::new(),
            level_of_detail: false,
            frame: None,
            changed: true,
        }
    }

    /// Colour format the pipelines write.
    pub fn format(&self) -> wgpu::TextureFormat {
        self.format
    }

    /// MSAA sample count the pipelines were made for.
    pub fn sample_count(&self) -> u32 {
        self.sample_count
    }

    /// Whether faces are drawn indexed (shared vertices, the face from
    /// `@builtin(primitive_index)`): see [`Renderer::with_indexing`].
    pub fn indexed(&self) -> bool {
        self.faces.indexed()
    }

    /// Whether mesh edges are drawn indexed into shared positions.
    pub fn indexed_edges(&self) -> bool {
        self.indexed_edges
    }

    /// Whether the last [`Renderer::prepare`] changed what a frame draws since the one
    /// before: an upload (geometry, labels, a transform, a layer, a texture), or other
    /// globals (camera, size, theme), display options or draw list. When it did not, a target
    /// drawn after the one before still holds the picture, and the window does not draw the
    /// view again (a job's progress frames then cost the CPU nothing on a software adapter).
    pub fn changed(&self) -> bool {
        self.changed
    }

    /// Whether the last prepared scene wants the post-process anti-aliasing pass: anti-aliasing
    /// is on and the renderer does not multisample.
    pub fn post_antialiasing(&self) -> bool {
        self.options.antialiasing && self.sample_count == 1
    }

    /// The input binding of the anti-aliasing pass for a picture seen through `source`, a
    /// [`display_format`] view of a texture of this renderer's format.
    pub(crate) fn fxaa_input(
        &self,
        device: &wgpu::Device,
        source: &wgpu::TextureView,
    ) -> wgpu::BindGroup {
        self.fxaa.bind_group(device, source)
    }

    /// Records the anti-aliasing pass from the picture bound in `input` into `target`, a
    /// [`display_format`] view.
    pub(crate) fn run_fxaa(
        &self,
        encoder: &mut wgpu::CommandEncoder,
        input: &wgpu::BindGroup,
        target: &wgpu::TextureView,
    ) {
        self.fxaa.run(encoder, input, target);
    }

    /// Whether the next [`Renderer::prepare`] has models with a [`Model::lod`] draw it instead
    /// of their mesh (the window sets it while the view moves). Only where the faces alone
    /// are shown, untextured, with no loop highlighted: edges, normals, boundaries and the
    /// other overlays lie on the full mesh and are drawn with it. Levels of detail are
    /// uploaded and kept coloured either way, so switching costs nothing.
    pub fn set_level_of_detail(&mut self, on: bool) {
        self.level_of_detail = on;
    }

    /// Whether the last prepared scene drew a level of detail for some model.
    pub fn drew_level_of_detail(&self) -> bool {
        self.draw_list.iter().any(|d| d.lod)
    }

    /// What the last [`Renderer::prepare`] uploaded.
    pub fn upload_stats(&self) -> UploadStats {
        self.stats
    }

    /// Clear colour of the theme of the last prepared scene, as the target expects it (linear
    /// for sRGB formats). [`Renderer::render`] clears with it; a paint-callback host that wants
    /// the same background fills the rect with the `background` of
    /// [`Theme::new`](super::palette::Theme::new).
    pub fn background(&self) -> wgpu::Color {
        self.background
    }

    /// Records the draws of the last prepared scene into `pass`, which must target this
    /// renderer's format and sample count with a [`DEPTH_FORMAT`] depth attachment.
    pub fn paint(&self, pass: &mut wgpu::RenderPass<'_>) {
        let options = self.options;
        pass.set_bind_group(0, &self.globals_bind_group, &[]);
        for item in &self.draw_list {
            let Some(gpu) = self.models.get(&item.model) else {
                continue;
            };
            let Some(mesh) = self.meshes.get(&gpu.mesh_key) else {
                continue;
            };
            if item.lod
                && let Some(lod) = &gpu.lod
                && let Some(lod_mesh) = self.meshes.get(&lod.mesh_key)
            {
                // Faces only (see `set_level_of_detail`): nothing else to draw.
                pass.set_bind_group(1, &lod.bind_group, &[]);
                self.faces
                    .draw(pass, lod_mesh, false, options.smooth_shading);
                if item.outline {
                    self.outline.draw(pass, lod_mesh);
                }
                continue;
            }
            pass.set_bind_group(1, &gpu.bind_group, &[]);
            if item.faces {
                self.faces
                    .draw(pass, mesh, item.textured, options.smooth_shading);
            }
            if item.outline {
                self.outline.draw(pass, mesh);
            }
            if options.edges {
                self.lines.draw_edges(pass, mesh);
            }
            if options.normals
                && let Some(normals) = &mesh.normals
            {
                self.lines.draw(pass, normals);
            }
            if options.boundaries {
                self.wide_lines.draw(pass, &gpu.boundaries);
            }
            self.wide_lines.draw(pass, &gpu.highlighted);
            if options.dual_graph
                && let Some(dual) = &mesh.dual
            {
                self.dual_graph.draw(pass, dual);
            }
            if options.vertices {
                self.points.draw(pass, &mesh.vertices);
            }
            if options.dual_graph {
                self.points.draw(pass, &gpu.representatives);
            }
        }
    }

    /// Opens a render pass that clears `colour_view` (resolving into `resolve_target` when
    /// the renderer is multisampled) and `depth_view`, and paints the prepared scene.
    pub fn render(
        &self,
        encoder: &mut wgpu::CommandEncoder,
        colour_view: &wgpu::TextureView,
        resolve_target: Option<&wgpu::TextureView>,
        depth_view: &wgpu::TextureView,
    ) {
        let mut pass = encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
            label: Some("meshseg scene"),
            color_attachments: &[Some(wgpu::RenderPassColorAttachment {
                view: colour_view,
                depth_slice: None,
                resolve_target,
                ops: wgpu::Operations {
                    load: wgpu::LoadOp::Clear(self.background),
                    // The multisampled image is only needed until it is resolved.
                    store: if resolve_target.is_some() {
                        wgpu::StoreOp::Discard
                    } else {
                        wgpu::StoreOp::Store
                    },
                },
            })],
            depth_stencil_attachment: Some(wgpu::RenderPassDepthStencilAttachment {
                view: depth_view,
                depth_ops: Some(wgpu::Operations {
                    load: wgpu::LoadOp::Clear(1.0),
                    store: wgpu::StoreOp::Discard,
                }),
                stencil_ops: None,
            }),
            timestamp_writes: None,
            occlusion_query_set: None,
            multiview_mask: None,
        });
        self.paint(&mut pass);
    }
}

fn srgb_to_linear(c: f32) -> f32 {
    if c <= 0.04045 {
        c / 12.92
    } else {
        ((c + 0.055) / 1.055).powf(2.4)
    }
}

/// The sample count the product uses on `adapter`: 1 on a CPU adapter (lavapipe, llvmpipe,
/// WARP), where 4× MSAA costs more than the whole rest of a frame of a big mesh, else
/// [`supported_sample_count`].
pub fn default_sample_count(adapter: &wgpu::Adapter, format: wgpu::TextureFormat) -> u32 {
    if adapter.get_info().device_type == wgpu::DeviceType::Cpu {
        1
    } else {
        supported_sample_count(adapter, format)
    }
}

/// 4 where the adapter can multisample both `format` and [`DEPTH_FORMAT`] four times, else 1.
pub fn supported_sample_count(adapter: &wgpu::Adapter, format: wgpu::TextureFormat) -> u32 {
    let ok = |f| {
        adapter
            .get_texture_format_features(f)
            .flags
            .sample_count_supported(4)
    };
    if ok(format) && ok(DEPTH_FORMAT) { 4 } else { 1 }
}
