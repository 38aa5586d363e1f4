//! GPU side: pipelines, per-mesh buffers cached across frames, and the draw calls.

use std::collections::HashMap;
use std::sync::Arc;

use bytemuck::{Pod, Zeroable};
use halfedge::{FaceId, HalfedgeId, Mesh};
use wgpu::util::DeviceExt;

use super::geometry::{self, DualVertex, KindVertex, MeshVertex};
use super::palette::{FUZZY_GREY, Kind, PATCH_PALETTE, Theme};
use super::{DisplayOptions, Model, OrbitCamera, RenderError, Scene};

/// Depth format of every pipeline (what eframe's `depth_buffer: 32` gives the paint callback).
pub const DEPTH_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Depth32Float;

/// The shaders, one pipeline a file; the shader test reads the same text.
pub(crate) const COMMON_WGSL: &str = include_str!("../../../../shaders/common.wgsl");
pub(crate) const MESH_WGSL: &str = include_str!("../../../../shaders/mesh.wgsl");
pub(crate) const MESH_INDEXED_WGSL: &str = include_str!("../../../../shaders/mesh_indexed.wgsl");
pub(crate) const LINES_WGSL: &str = include_str!("../../../../shaders/lines.wgsl");
pub(crate) const POINTS_WGSL: &str = include_str!("../../../../shaders/points.wgsl");
pub(crate) const DUAL_GRAPH_WGSL: &str = include_str!("../../../../shaders/dual_graph.wgsl");

/// Lines and points move this fraction of their distance towards the eye: enough to beat the
/// depth of their own faces (with the faces' slope bias), too little to show through a model.
const LINE_OFFSET: f32 = 1e-3;

/// Normal segments are this many mean edge lengths long; dual-graph centroids are lifted by
/// [`DUAL_LIFT`] of them.
const NORMAL_LENGTH: f32 = 0.5;
const DUAL_LIFT: f32 = 0.05;

/// `struct Globals` of the shaders.
#[repr(C)]
#[derive(Clone, Copy, Pod, Zeroable)]
struct GlobalsUniform {
    view_proj: [[f32; 4]; 4],
    eye: [f32; 4],
    light_dir: [f32; 4],
    viewport: [f32; 4],
    kinds: [[f32; 4]; 8],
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
    /// Models whose transform/selection uniform was written.
    pub model_uniforms: usize,
    /// Lazily built layers (normals, dual graph) and overlays (loop, representatives) uploaded.
    pub layers: usize,
    /// Textures uploaded.
    pub textures: usize,
    /// Bytes written in all, globals included.
    pub bytes: u64,
    /// A buffer not created because it exceeded the device's `max_buffer_size`: its label
    /// and size. [`Renderer::prepare`] turns it into [`RenderError::TooLarge`].
    pub oversized: Option<(&'static str, u64)>,
}

/// Index buffer usage, for [`Drawable::with_usage`].
const INDEX: wgpu::BufferUsages = wgpu::BufferUsages::INDEX;

/// A vertex (or instance, or index) buffer and how many vertices (instances, indices) it holds.
struct Drawable {
    buffer: wgpu::Buffer,
    count: u32,
}

impl Drawable {
    fn new<T: Pod>(
        device: &wgpu::Device,
        label: &'static str,
        data: &[T],
        stats: &mut UploadStats,
    ) -> Option<Self> {
        Self::with_usage(device, label, data, wgpu::BufferUsages::VERTEX, stats)
    }

    /// `None` for no data, and for more than the device's `max_buffer_size` (noted in
    /// `stats.oversized`: creating it would be a validation error, fatal in eframe).
    fn with_usage<T: Pod>(
        device: &wgpu::Device,
        label: &'static str,
        data: &[T],
        usage: wgpu::BufferUsages,
        stats: &mut UploadStats,
    ) -> Option<Self> {
        if data.is_empty() {
            return None;
        }
        let bytes: &[u8] = bytemuck::cast_slice(data);
        if bytes.len() as u64 > device.limits().max_buffer_size {
            stats.oversized.get_or_insert((label, bytes.len() as u64));
            return None;
        }
        stats.bytes += bytes.len() as u64;
        let buffer = device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
            label: Some(label),
            contents: bytes,
            usage,
        });
        // Vertex counts fit u32: the mesh's ids are u32 and at most 6 entries a face exist.
        Some(Self {
            buffer,
            count: data.len() as u32,
        })
    }
}

/// Shared-vertex geometry: one position (and normal) a mesh vertex, faces and edges as
/// indices into them.
struct IndexedMesh {
    positions: Drawable,
    /// With `faces`.
    normals: Option<Drawable>,
    /// Three a face, in face order; `None` for a face-less mesh or where faces are drawn
    /// de-indexed.
    faces: Option<Drawable>,
    interior_edges: Option<Drawable>,
    boundary_edges: Option<Drawable>,
}

/// Geometry of one mesh, shared by every model that shows the same `Arc<Mesh>`.
struct GpuMesh {
    /// Held so the pointer used as key cannot be reused by another mesh while cached.
    mesh: Arc<Mesh>,
    revision: u64,
    /// Where the renderer draws edges (and maybe faces) indexed; `None` otherwise or for a
    /// vertex-less mesh.
    indexed: Option<IndexedMesh>,
    /// De-indexed corners (with UVs): `Some` from the start where faces are not indexed, else
    /// built on the first textured draw.
    faces: Option<Option<Drawable>>,
    /// De-indexed edges, only where edges are not indexed.
    edges: Option<Drawable>,
    vertices: Option<Drawable>,
    /// Built on first use: most sessions never show them.
    normals: Option<Option<Drawable>>,
    dual: Option<Option<Drawable>>,
    mean_edge: f32,
    has_uvs: bool,
    used: bool,
    /// A buffer of the mesh itself that exceeded the device's limit (see
    /// [`UploadStats::oversized`]).
    oversized: Option<(&'static str, u64)>,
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
}

/// What `paint` draws for one model.
#[derive(Clone, Copy)]
struct DrawItem {
    model: usize,
    faces: bool,
    /// Faces from the de-indexed corners, which carry the UVs.
    textured: bool,
}

/// Draws a [`Scene`] with wgpu into any colour target of the format and sample count it was
/// made for, with a [`DEPTH_FORMAT`] depth attachment.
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
    /// Faces (flat, smooth) indexed with the face from `@builtin(primitive_index)`; `None`
    /// where the device lacks [`wgpu::Features::PRIMITIVE_INDEX`] or it was not wanted.
    indexed_mesh_pipelines: Option<[wgpu::RenderPipeline; 2]>,
    /// Mesh edges indexed into shared positions (no feature needed), unless not wanted.
    indexed_edges: bool,
    edges_pipeline: wgpu::RenderPipeline,
    globals: wgpu::Buffer,
    globals_bind_group: wgpu::BindGroup,
    model_layout: wgpu::BindGroupLayout,
    mesh_pipeline: wgpu::RenderPipeline,
    lines_pipeline: wgpu::RenderPipeline,
    points_pipeline: wgpu::RenderPipeline,
    dual_pipeline: wgpu::RenderPipeline,
    sampler: wgpu::Sampler,
    /// 1×1 white, bound when a model has no texture (a bind group needs every binding).
    blank_texture: wgpu::TextureView,
    meshes: HashMap<usize, GpuMesh>,
    models: Vec<GpuModel>,
    draw_list: Vec<DrawItem>,
    options: DisplayOptions,
    background: wgpu::Color,
    stats: UploadStats,
    label_scratch: Vec<u32>,
}

fn mesh_key(mesh: &Arc<Mesh>) -> usize {
    Arc::as_ptr(mesh) as usize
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
        let indexed_edges = indexed;
        let indexed = indexed && device.features().contains(wgpu::Features::PRIMITIVE_INDEX);
        let globals_layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("meshseg globals"),
            entries: &[wgpu::BindGroupLayoutEntry {
                binding: 0,
                visibility: wgpu::ShaderStages::VERTEX_FRAGMENT,
                ty: wgpu::BindingType::Buffer {
                    ty: wgpu::BufferBindingType::Uniform,
                    has_dynamic_offset: false,
                    min_binding_size: wgpu::BufferSize::new(size_of::<GlobalsUniform>() as u64),
                },
                count: None,
            }],
        });
        let model_layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("meshseg model"),
            entries: &[
                wgpu::BindGroupLayoutEntry {
                    binding: 0,
                    visibility: wgpu::ShaderStages::VERTEX_FRAGMENT,
                    ty: wgpu::BindingType::Buffer {
                        ty: wgpu::BufferBindingType::Uniform,
                        has_dynamic_offset: false,
                        min_binding_size: wgpu::BufferSize::new(size_of::<ModelUniform>() as u64),
                    },
                    count: None,
                },
                wgpu::BindGroupLayoutEntry {
                    binding: 1,
                    // Vertex shader de-indexed, fragment shader indexed.
                    visibility: wgpu::ShaderStages::VERTEX_FRAGMENT,
                    ty: wgpu::BindingType::Buffer {
                        ty: wgpu::BufferBindingType::Storage { read_only: true },
                        has_dynamic_offset: false,
                        min_binding_size: None,
                    },
                    count: None,
                },
                wgpu::BindGroupLayoutEntry {
                    binding: 2,
                    visibility: wgpu::ShaderStages::FRAGMENT,
                    ty: wgpu::BindingType::Texture {
                        sample_type: wgpu::TextureSampleType::Float { filterable: true },
                        view_dimension: wgpu::TextureViewDimension::D2,
                        multisampled: false,
                    },
                    count: None,
                },
                wgpu::BindGroupLayoutEntry {
                    binding: 3,
                    visibility: wgpu::ShaderStages::FRAGMENT,
                    ty: wgpu::BindingType::Sampler(wgpu::SamplerBindingType::Filtering),
                    count: None,
                },
            ],
        });
        let layout = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
            label: Some("meshseg"),
            bind_group_layouts: &[Some(&globals_layout), Some(&model_layout)],
            immediate_size: 0,
        });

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

        let module = |name: &str, source: &str| {
            device.create_shader_module(wgpu::ShaderModuleDescriptor {
                label: Some(name),
                source: wgpu::ShaderSource::Wgsl(super::shader_source(source).into()),
            })
        };
        let entry_pipeline = |name: &str,
                              module: &wgpu::ShaderModule,
                              [vs, fs]: [&str; 2],
                              buffers: &[Option<wgpu::VertexBufferLayout<'_>>],
                              topology: wgpu::PrimitiveTopology,
                              bias: wgpu::DepthBiasState| {
            device.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
                label: Some(name),
                layout: Some(&layout),
                vertex: wgpu::VertexState {
                    module,
                    entry_point: Some(vs),
                    compilation_options: Default::default(),
                    buffers,
                },
                primitive: wgpu::PrimitiveState {
                    topology,
                    cull_mode: None,
                    ..Default::default()
                },
                depth_stencil: Some(wgpu::DepthStencilState {
                    format: DEPTH_FORMAT,
                    depth_write_enabled: Some(true),
                    depth_compare: Some(wgpu::CompareFunction::LessEqual),
                    stencil: Default::default(),
                    bias,
                }),
                multisample: wgpu::MultisampleState {
                    count: sample_count,
                    ..Default::default()
                },
                fragment: Some(wgpu::FragmentState {
                    module,
                    entry_point: Some(fs),
                    compilation_options: Default::default(),
                    targets: &[Some(wgpu::ColorTargetState {
                        format,
                        blend: None,
                        write_mask: wgpu::ColorWrites::ALL,
                    })],
                }),
                multiview_mask: None,
                cache: None,
            })
        };
        let pipeline = |name: &str,
                        source: &str,
                        buffer: wgpu::VertexBufferLayout<'_>,
                        topology: wgpu::PrimitiveTopology,
                        bias: wgpu::DepthBiasState| {
            entry_pipeline(
                name,
                &module(name, source),
                ["vs_main", "fs_main"],
                &[Some(buffer)],
                topology,
                bias,
            )
        };
        let kind_attributes = wgpu::vertex_attr_array![0 => Float32x3, 1 => Uint32];
        let kind_layout = |step_mode| wgpu::VertexBufferLayout {
            array_stride: size_of::<KindVertex>() as u64,
            step_mode,
            attributes: &kind_attributes,
        };
        let mesh_attributes =
            wgpu::vertex_attr_array![0 => Float32x3, 1 => Float32x3, 2 => Float32x2];
        let dual_attributes = wgpu::vertex_attr_array![0 => Float32x3, 1 => Uint32, 2 => Uint32];
        // Faces are pushed back by their slope so edges drawn exactly on them win at grazing
        // angles too; lines and points also move towards the eye in their shaders.
        let face_bias = wgpu::DepthBiasState {
            constant: 2,
            slope_scale: 1.0,
            clamp: 0.0,
        };
        let mesh_pipeline = pipeline(
            "meshseg mesh",
            MESH_WGSL,
            wgpu::VertexBufferLayout {
                array_stride: size_of::<MeshVertex>() as u64,
                step_mode: wgpu::VertexStepMode::Vertex,
                attributes: &mesh_attributes,
            },
            wgpu::PrimitiveTopology::TriangleList,
            face_bias,
        );
        let no_bias = wgpu::DepthBiasState::default();
        let lines_module = module("meshseg lines", LINES_WGSL);
        let lines_pipeline = entry_pipeline(
            "meshseg lines",
            &lines_module,
            ["vs_main", "fs_main"],
            &[Some(kind_layout(wgpu::VertexStepMode::Vertex))],
            wgpu::PrimitiveTopology::LineList,
            no_bias,
        );
        let position_attributes = wgpu::vertex_attr_array![0 => Float32x3];
        let normal_attributes = wgpu::vertex_attr_array![1 => Float32x3];
        let positions = wgpu::VertexBufferLayout {
            array_stride: 12,
            step_mode: wgpu::VertexStepMode::Vertex,
            attributes: &position_attributes,
        };
        let normals = wgpu::VertexBufferLayout {
            attributes: &normal_attributes,
            ..positions.clone()
        };
        let edges_pipeline = entry_pipeline(
            "meshseg edges",
            &lines_module,
            ["vs_indexed", "fs_main"],
            &[Some(positions.clone())],
            wgpu::PrimitiveTopology::LineList,
            no_bias,
        );
        let indexed_mesh_pipelines = indexed.then(|| {
            let module = module("meshseg mesh indexed", MESH_INDEXED_WGSL);
            let triangles = wgpu::PrimitiveTopology::TriangleList;
            [
                entry_pipeline(
                    "meshseg mesh indexed flat",
                    &module,
                    ["vs_flat", "fs_flat"],
                    &[Some(positions.clone())],
                    triangles,
                    face_bias,
                ),
                entry_pipeline(
                    "meshseg mesh indexed smooth",
                    &module,
                    ["vs_main", "fs_main"],
                    &[Some(positions.clone()), Some(normals.clone())],
                    triangles,
                    face_bias,
                ),
            ]
        });
        let points_pipeline = pipeline(
            "meshseg points",
            POINTS_WGSL,
            kind_layout(wgpu::VertexStepMode::Instance),
            wgpu::PrimitiveTopology::TriangleList,
            no_bias,
        );
        let dual_pipeline = pipeline(
            "meshseg dual graph",
            DUAL_GRAPH_WGSL,
            wgpu::VertexBufferLayout {
                array_stride: size_of::<DualVertex>() as u64,
                step_mode: wgpu::VertexStepMode::Vertex,
                attributes: &dual_attributes,
            },
            wgpu::PrimitiveTopology::LineList,
            no_bias,
        );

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
            format,
            sample_count,
            indexed_mesh_pipelines,
            indexed_edges,
            edges_pipeline,
            globals,
            globals_bind_group,
            model_layout,
            mesh_pipeline,
            lines_pipeline,
            points_pipeline,
            dual_pipeline,
            sampler,
            blank_texture: blank.create_view(&Default::default()),
            meshes: HashMap::new(),
            models: Vec::new(),
            draw_list: Vec::new(),
            options: DisplayOptions::default(),
            background: wgpu::Color::BLACK,
            stats: UploadStats::default(),
            label_scratch: Vec::new(),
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
        self.indexed_mesh_pipelines.is_some()
    }

    /// Whether mesh edges are drawn indexed into shared positions.
    pub fn indexed_edges(&self) -> bool {
        self.indexed_edges
    }

    /// What the last [`Renderer::prepare`] uploaded.
    pub fn upload_stats(&self) -> UploadStats {
        self.stats
    }

    /// Clear colour of the theme of the last prepared scene, as the target expects it (linear
    /// for sRGB formats). [`Renderer::render`] clears with it; a paint-callback host that wants
    /// the same background fills the rect with [`Theme::new`]'s `background`.
    pub fn background(&self) -> wgpu::Color {
        self.background
    }

    /// Uploads what changed since the last call: geometry of new or replaced meshes, labels
    /// that changed, uniforms, overlays; layers (normals, dual graph) on first use. Meshes no
    /// longer in the scene are dropped. `size` is the target in pixels.
    pub fn prepare(
        &mut self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        scene: &Scene,
        camera: &OrbitCamera,
        size: [u32; 2],
    ) -> Result<(), RenderError> {
        let mut stats = UploadStats::default();
        let options = scene.options;
        let theme = Theme::new(options.inverted);
        let srgb = self.format.is_srgb();
        self.options = options;
        let [r, g, b] = theme
            .background
            .map(|c| if srgb { srgb_to_linear(c) } else { c } as f64);
        self.background = wgpu::Color { r, g, b, a: 1.0 };

        let (width, height) = (size[0].max(1) as f32, size[1].max(1) as f32);
        let eye = camera.eye();
        // A headlight from over the viewer's upper-left shoulder: flat faces facing the
        // camera differ from each other instead of all shading alike.
        let view_to_world = camera.view().inverse();
        let light = view_to_world
            .transform_vector3(glam::Vec3::new(-0.35, 0.45, 1.0))
            .normalize();
        // Display (sRGB) values: the shaders light in that space and convert for sRGB targets.
        let kinds = theme.kinds;
        let palette = PATCH_PALETTE.map(|[r, g, b]| [r, g, b, 1.0]);
        let globals = GlobalsUniform {
            view_proj: camera.view_proj(width / height).to_cols_array_2d(),
            eye: eye.extend(1.0).to_array(),
            light_dir: light.extend(0.0).to_array(),
            viewport: [width, height, LINE_OFFSET, 0.0],
            kinds,
            palette,
            fuzzy: [FUZZY_GREY[0], FUZZY_GREY[1], FUZZY_GREY[2], 1.0],
            flags: [srgb as u32, options.smooth_shading as u32, 0, 0],
        };
        queue.write_buffer(&self.globals, 0, bytemuck::bytes_of(&globals));
        stats.bytes += size_of::<GlobalsUniform>() as u64;

        for gpu in self.meshes.values_mut() {
            gpu.used = false;
        }
        self.models.truncate(scene.models.len());
        self.draw_list.clear();
        for (index, model) in scene.models.iter().enumerate() {
            let key = mesh_key(model.mesh());
            let gpu_mesh = match self.meshes.get_mut(&key) {
                Some(m) if m.revision == model.mesh_revision() => m,
                _ => {
                    let built = build_gpu_mesh(
                        device,
                        model,
                        self.indexed_edges,
                        self.indexed(),
                        &mut stats,
                    );
                    self.meshes.insert(key, built);
                    // Just inserted under `key`.
                    self.meshes.get_mut(&key).expect("mesh just cached")
                }
            };
            gpu_mesh.used = true;
            if !model.visible {
                continue;
            }
            let mesh = gpu_mesh.mesh.clone();
            if options.normals && gpu_mesh.normals.is_none() {
                let lines = geometry::normal_lines(&mesh, NORMAL_LENGTH * gpu_mesh.mean_edge);
                gpu_mesh.normals =
                    Some(Drawable::new(device, "meshseg normals", &lines, &mut stats));
                stats.layers += 1;
            }
            if options.dual_graph && gpu_mesh.dual.is_none() {
                let arcs = geometry::dual_arcs(&mesh, DUAL_LIFT * gpu_mesh.mean_edge);
                gpu_mesh.dual = Some(Drawable::new(
                    device,
                    "meshseg dual graph",
                    &arcs,
                    &mut stats,
                ));
                stats.layers += 1;
            }
            let lift = DUAL_LIFT * gpu_mesh.mean_edge;
            let textured = options.texture && gpu_mesh.has_uvs && model.texture().is_some();
            if options.faces && textured && gpu_mesh.faces.is_none() {
                let corners = geometry::face_corners(&mesh);
                gpu_mesh.faces = Some(Drawable::new(device, "meshseg faces", &corners, &mut stats));
                stats.layers += 1;
            }
            // A mesh buffer that did not fit fails every frame until the mesh changes (it
            // stays cached, so no frame rebuilds it); a lazy layer fails once and is then
            // left out.
            if let Some((buffer, bytes)) = gpu_mesh.oversized.or(stats.oversized.take()) {
                return Err(RenderError::TooLarge {
                    model: model.name.clone(),
                    buffer: buffer.trim_start_matches("meshseg "),
                    bytes,
                    limit: device.limits().max_buffer_size,
                });
            }
            let selected = scene.selected == Some(index);
            self.prepare_model(
                device, queue, index, model, key, selected, textured, lift, &mut stats,
            )?;
            self.draw_list.push(DrawItem {
                model: index,
                faces: options.faces,
                textured,
            });
        }
        self.meshes.retain(|_, m| m.used);
        self.stats = stats;
        Ok(())
    }

    #[allow(clippy::too_many_arguments)]
    fn prepare_model(
        &mut self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        index: usize,
        model: &Model,
        key: usize,
        selected: bool,
        textured: bool,
        lift: f32,
        stats: &mut UploadStats,
    ) -> Result<(), RenderError> {
        let mesh = model.mesh();
        let uniform_value = ModelUniform {
            model: model.transform.to_cols_array_2d(),
            normal: model.transform.inverse().transpose().to_cols_array_2d(),
            params: [selected as u32 as f32, textured as u32 as f32, 0.0, 0.0],
        };
        let faces = mesh.num_faces();
        let needs_new = self
            .models
            .get(index)
            .is_none_or(|m| m.labels_len != faces.max(1));
        if needs_new {
            let bytes = 4 * faces.max(1) as u64;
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
            // A binding cannot be empty: a face-less mesh still gets one (unused) label.
            let labels = device.create_buffer(&wgpu::BufferDescriptor {
                label: Some("meshseg labels"),
                size: 4 * faces.max(1) as u64,
                usage: wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_DST,
                mapped_at_creation: false,
            });
            let bind_group = self.model_bind_group(device, &uniform, &labels, None);
            let gpu = GpuModel {
                mesh_key: key,
                uniform,
                // Never equal to a real uniform (selected = NaN), so the first frame writes it.
                uniform_value: ModelUniform {
                    params: [f32::NAN; 4],
                    ..Zeroable::zeroed()
                },
                labels,
                labels_len: faces.max(1),
                labels_revision: 0,
                texture: None,
                bind_group,
                highlighted: None,
                highlighted_source: None,
                representatives: None,
                representatives_source: Vec::new(),
                overlay_mesh_revision: 0,
            };
            if index < self.models.len() {
                self.models[index] = gpu;
            } else {
                self.models.push(gpu);
            }
        }
        let gpu = &mut self.models[index];
        gpu.mesh_key = key;
        if gpu.uniform_value != uniform_value {
            queue.write_buffer(&gpu.uniform, 0, bytemuck::bytes_of(&uniform_value));
            gpu.uniform_value = uniform_value;
            stats.model_uniforms += 1;
            stats.bytes += size_of::<ModelUniform>() as u64;
        }
        if gpu.labels_revision != model.labels_revision() && faces > 0 {
            self.label_scratch.clear();
            self.label_scratch
                .extend(model.labels().iter().map(|l| l.unwrap_or(u32::MAX)));
            queue.write_buffer(&gpu.labels, 0, bytemuck::cast_slice(&self.label_scratch));
            gpu.labels_revision = model.labels_revision();
            stats.labels += 1;
            stats.bytes += 4 * faces as u64;
        }
        // Texture: uploaded once per revision, kept while the model has it.
        let wanted = if textured {
            model.texture().map(|t| (model.texture_revision(), t))
        } else {
            None
        };
        let current = gpu.texture.as_ref().map(|(r, _)| *r);
        if wanted.map(|(r, _)| r) != current && (wanted.is_some() || current.is_some()) {
            let view = wanted.map(|(revision, image)| {
                stats.textures += 1;
                stats.bytes += image.as_raw().len() as u64;
                (revision, upload_texture(device, queue, image))
            });
            let (uniform, labels) = (&self.models[index].uniform, &self.models[index].labels);
            let bind_group =
                self.model_bind_group(device, uniform, labels, view.as_ref().map(|(_, v)| v));
            let gpu = &mut self.models[index];
            gpu.bind_group = bind_group;
            gpu.texture = view;
        }
        // Overlays are small: rebuilt whenever their source or the mesh changed.
        let gpu = &mut self.models[index];
        let mesh_changed = gpu.overlay_mesh_revision != model.mesh_revision();
        if mesh_changed || gpu.highlighted_source != model.highlighted_loop {
            gpu.highlighted = match &model.highlighted_loop {
                Some(l) => Drawable::new(
                    device,
                    "meshseg loop",
                    &geometry::loop_lines(mesh, &model.name, l)?,
                    stats,
                ),
                None => None,
            };
            gpu.highlighted_source = model.highlighted_loop.clone();
            stats.layers += 1;
        }
        if mesh_changed || gpu.representatives_source != model.representatives {
            let points =
                geometry::representative_points(mesh, &model.name, &model.representatives, lift)?;
            gpu.representatives = Drawable::new(device, "meshseg representatives", &points, stats);
            gpu.representatives_source = model.representatives.clone();
            stats.layers += 1;
        }
        gpu.overlay_mesh_revision = model.mesh_revision();
        Ok(())
    }

    fn model_bind_group(
        &self,
        device: &wgpu::Device,
        uniform: &wgpu::Buffer,
        labels: &wgpu::Buffer,
        texture: Option<&wgpu::TextureView>,
    ) -> wgpu::BindGroup {
        device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("meshseg model"),
            layout: &self.model_layout,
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

    /// Records the draws of the last prepared scene into `pass`, which must target this
    /// renderer's format and sample count with a [`DEPTH_FORMAT`] depth attachment.
    pub fn paint(&self, pass: &mut wgpu::RenderPass<'_>) {
        let options = self.options;
        pass.set_bind_group(0, &self.globals_bind_group, &[]);
        for item in &self.draw_list {
            let gpu = &self.models[item.model];
            let Some(mesh) = self.meshes.get(&gpu.mesh_key) else {
                continue;
            };
            pass.set_bind_group(1, &gpu.bind_group, &[]);
            let lines = |pass: &mut wgpu::RenderPass<'_>, d: &Option<Drawable>| {
                if let Some(d) = d {
                    pass.set_vertex_buffer(0, d.buffer.slice(..));
                    pass.draw(0..d.count, 0..1);
                }
            };
            let indexed = mesh.indexed.as_ref();
            if item.faces {
                match (&self.indexed_mesh_pipelines, indexed, &mesh.faces) {
                    (Some([flat, smooth]), Some(indexed), _)
                        if !item.textured && indexed.faces.is_some() =>
                    {
                        if let (Some(faces), Some(normals)) = (&indexed.faces, &indexed.normals) {
                            pass.set_vertex_buffer(0, indexed.positions.buffer.slice(..));
                            if options.smooth_shading {
                                pass.set_pipeline(smooth);
                                pass.set_vertex_buffer(1, normals.buffer.slice(..));
                            } else {
                                pass.set_pipeline(flat);
                            }
                            pass.set_index_buffer(
                                faces.buffer.slice(..),
                                wgpu::IndexFormat::Uint32,
                            );
                            pass.draw_indexed(0..faces.count, 0, 0..1);
                        }
                    }
                    (_, _, Some(Some(faces))) => {
                        pass.set_pipeline(&self.mesh_pipeline);
                        pass.set_vertex_buffer(0, faces.buffer.slice(..));
                        pass.draw(0..faces.count, 0..1);
                    }
                    _ => {}
                }
            }
            if options.edges {
                match indexed {
                    Some(indexed) => {
                        pass.set_pipeline(&self.edges_pipeline);
                        pass.set_vertex_buffer(0, indexed.positions.buffer.slice(..));
                        for (edges, kind) in [
                            (&indexed.interior_edges, Kind::InteriorEdge),
                            (&indexed.boundary_edges, Kind::BoundaryEdge),
                        ] {
                            if let Some(edges) = edges {
                                pass.set_index_buffer(
                                    edges.buffer.slice(..),
                                    wgpu::IndexFormat::Uint32,
                                );
                                // The shader reads the kind from the instance index.
                                let kind = kind as u32;
                                pass.draw_indexed(0..edges.count, 0, kind..kind + 1);
                            }
                        }
                    }
                    None => {
                        pass.set_pipeline(&self.lines_pipeline);
                        lines(pass, &mesh.edges);
                    }
                }
            }
            pass.set_pipeline(&self.lines_pipeline);
            if options.normals
                && let Some(normals) = &mesh.normals
            {
                lines(pass, normals);
            }
            lines(pass, &gpu.highlighted);
            if options.dual_graph
                && let Some(dual) = &mesh.dual
            {
                pass.set_pipeline(&self.dual_pipeline);
                lines(pass, dual);
            }
            let points = |pass: &mut wgpu::RenderPass<'_>, d: &Option<Drawable>| {
                if let Some(d) = d {
                    pass.set_vertex_buffer(0, d.buffer.slice(..));
                    pass.draw(0..6, 0..d.count);
                }
            };
            pass.set_pipeline(&self.points_pipeline);
            if options.vertices {
                points(pass, &mesh.vertices);
            }
            if options.dual_graph {
                points(pass, &gpu.representatives);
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

fn build_gpu_mesh(
    device: &wgpu::Device,
    model: &Model,
    indexed_edges: bool,
    indexed_faces: bool,
    stats: &mut UploadStats,
) -> GpuMesh {
    let mesh = model.mesh();
    stats.meshes += 1;
    let indexed = (indexed_edges || indexed_faces)
        .then(|| {
            let (interior, boundary) = geometry::edge_indices(mesh);
            let positions: Vec<[f32; 3]> = mesh.positions().iter().map(|p| p.to_array()).collect();
            let (normals, faces) = if indexed_faces {
                let normals: Vec<[f32; 3]> =
                    mesh.vertex_normals().iter().map(|n| n.to_array()).collect();
                let indices: Vec<u32> = mesh.triangles().iter().flatten().copied().collect();
                (
                    Drawable::new(device, "meshseg normals", &normals, stats),
                    Drawable::with_usage(device, "meshseg faces", &indices, INDEX, stats),
                )
            } else {
                (None, None)
            };
            Some(IndexedMesh {
                positions: Drawable::new(device, "meshseg positions", &positions, stats)?,
                normals,
                faces,
                interior_edges: Drawable::with_usage(
                    device,
                    "meshseg edges",
                    &interior,
                    INDEX,
                    stats,
                ),
                boundary_edges: Drawable::with_usage(
                    device,
                    "meshseg edges",
                    &boundary,
                    INDEX,
                    stats,
                ),
            })
        })
        .flatten();
    let faces_indexed = indexed.as_ref().is_some_and(|i| i.faces.is_some());
    let edges_indexed = indexed.is_some();
    GpuMesh {
        mesh: mesh.clone(),
        revision: model.mesh_revision(),
        faces: (!faces_indexed).then(|| {
            Drawable::new(
                device,
                "meshseg faces",
                &geometry::face_corners(mesh),
                stats,
            )
        }),
        edges: if edges_indexed {
            None
        } else {
            Drawable::new(device, "meshseg edges", &geometry::edge_lines(mesh), stats)
        },
        indexed,
        vertices: Drawable::new(
            device,
            "meshseg vertices",
            &geometry::vertex_points(mesh),
            stats,
        ),
        normals: None,
        dual: None,
        mean_edge: geometry::mean_edge_length(mesh),
        has_uvs: mesh.corner_uvs().is_some(),
        used: true,
        oversized: stats.oversized.take(),
    }
}

fn upload_texture(
    device: &wgpu::Device,
    queue: &wgpu::Queue,
    image: &image::RgbaImage,
) -> wgpu::TextureView {
    let size = wgpu::Extent3d {
        width: image.width().max(1),
        height: image.height().max(1),
        depth_or_array_layers: 1,
    };
    let texture = device.create_texture(&wgpu::TextureDescriptor {
        label: Some("meshseg model texture"),
        size,
        mip_level_count: 1,
        sample_count: 1,
        dimension: wgpu::TextureDimension::D2,
        // Unorm, not sRGB: the shaders light and output colours in display (sRGB) space.
        format: wgpu::TextureFormat::Rgba8Unorm,
        usage: wgpu::TextureUsages::TEXTURE_BINDING | wgpu::TextureUsages::COPY_DST,
        view_formats: &[],
    });
    if image.width() > 0 && image.height() > 0 {
        queue.write_texture(
            wgpu::TexelCopyTextureInfo {
                texture: &texture,
                mip_level: 0,
                origin: wgpu::Origin3d::ZERO,
                aspect: wgpu::TextureAspect::All,
            },
            image.as_raw(),
            wgpu::TexelCopyBufferLayout {
                offset: 0,
                bytes_per_row: Some(4 * image.width()),
                rows_per_image: None,
            },
            size,
        );
    }
    texture.create_view(&Default::default())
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
