//! What every pipeline of the renderer shares: the two bind group layouts (globals at group 0,
//! the model at group 1), one pipeline layout, one colour target, the depth test against a
//! [`DEPTH_FORMAT`] attachment, and the vertex layouts that several primitives read.

use super::{DEPTH_FORMAT, GlobalsUniform, ModelUniform};
use crate::render::geometry::KindVertex;

/// Faces are pushed back by their slope so that edges drawn exactly on them win at grazing
/// angles too; lines and points also move towards the eye in their shaders.
pub(super) const FACE_BIAS: wgpu::DepthBiasState = wgpu::DepthBiasState {
    constant: 2,
    slope_scale: 1.0,
    clamp: 0.0,
};

/// Lines and points: no bias (they are moved towards the eye in their shaders instead).
pub(super) const NO_BIAS: wgpu::DepthBiasState = wgpu::DepthBiasState {
    constant: 0,
    slope_scale: 0.0,
    clamp: 0.0,
};

const POSITION_ATTRIBUTES: [wgpu::VertexAttribute; 1] = wgpu::vertex_attr_array![0 => Float32x3];
const NORMAL_ATTRIBUTES: [wgpu::VertexAttribute; 1] = wgpu::vertex_attr_array![1 => Float32x3];
const KIND_ATTRIBUTES: [wgpu::VertexAttribute; 2] =
    wgpu::vertex_attr_array![0 => Float32x3, 1 => Uint32];

/// Shared positions, one `[f32; 3]` a mesh vertex, at location 0: what indexed faces and
/// indexed edges read.
pub(super) fn positions_layout() -> wgpu::VertexBufferLayout<'static> {
    wgpu::VertexBufferLayout {
        array_stride: 12,
        step_mode: wgpu::VertexStepMode::Vertex,
        attributes: &POSITION_ATTRIBUTES,
    }
}

/// Shared vertex normals, one `[f32; 3]` a mesh vertex, at location 1 (smooth indexed faces).
pub(super) fn normals_layout() -> wgpu::VertexBufferLayout<'static> {
    wgpu::VertexBufferLayout {
        array_stride: 12,
        step_mode: wgpu::VertexStepMode::Vertex,
        attributes: &NORMAL_ATTRIBUTES,
    }
}

/// [`KindVertex`]: a position and the kind that picks its theme colour; stepped per vertex
/// for lines, per instance for points.
pub(super) fn kind_layout(step_mode: wgpu::VertexStepMode) -> wgpu::VertexBufferLayout<'static> {
    wgpu::VertexBufferLayout {
        array_stride: size_of::<KindVertex>() as u64,
        step_mode,
        attributes: &KIND_ATTRIBUTES,
    }
}

/// The layouts of group 0 (`Globals`, a uniform) and group 1 (the model: its uniform, the
/// per-face labels as a storage buffer, its texture and the sampler).
pub(super) fn bind_group_layouts(
    device: &wgpu::Device,
) -> (wgpu::BindGroupLayout, wgpu::BindGroupLayout) {
    let globals = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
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
    let model = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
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
    (globals, model)
}

/// Builds the pipelines of one renderer: all share its layout, its colour target (`format`,
/// no blending unless [`PipelineFactory::blended`]) and sample count, and a `LessEqual`
/// depth test that writes depth (the blended ones test only).
pub(super) struct PipelineFactory<'a> {
    device: &'a wgpu::Device,
    layout: wgpu::PipelineLayout,
    format: wgpu::TextureFormat,
    sample_count: u32,
}

impl<'a> PipelineFactory<'a> {
    /// A factory for targets of `format` with `sample_count` samples, binding `globals` at
    /// group 0 and `model` at group 1.
    pub(super) fn new(
        device: &'a wgpu::Device,
        format: wgpu::TextureFormat,
        sample_count: u32,
        globals: &wgpu::BindGroupLayout,
        model: &wgpu::BindGroupLayout,
    ) -> Self {
        let layout = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
            label: Some("meshseg"),
            bind_group_layouts: &[Some(globals), Some(model)],
            immediate_size: 0,
        });
        Self {
            device,
            layout,
            format,
            sample_count,
        }
    }

    /// Compiles a pipeline file's text as [`crate::render::shader_source`] of it.
    pub(super) fn module(&self, name: &str, file_text: &str) -> wgpu::ShaderModule {
        self.device
            .create_shader_module(wgpu::ShaderModuleDescriptor {
                label: Some(name),
                source: wgpu::ShaderSource::Wgsl(crate::render::shader_source(file_text).into()),
            })
    }

    /// A pipeline of `module`'s entry points `[vertex, fragment]` reading `buffers`.
    pub(super) fn pipeline(
        &self,
        name: &str,
        module: &wgpu::ShaderModule,
        entry_points: [&str; 2],
        buffers: &[Option<wgpu::VertexBufferLayout<'_>>],
        topology: wgpu::PrimitiveTopology,
        bias: wgpu::DepthBiasState,
    ) -> wgpu::RenderPipeline {
        let shape = (topology, bias);
        self.pipeline_with(name, module, entry_points, buffers, shape, None)
    }

    /// [`PipelineFactory::pipeline`] that blends its fragments over the target by their
    /// alpha and writes no depth: see-through lines over the faces they lie on.
    pub(super) fn blended(
        &self,
        name: &str,
        module: &wgpu::ShaderModule,
        entry_points: [&str; 2],
        buffers: &[Option<wgpu::VertexBufferLayout<'_>>],
        topology: wgpu::PrimitiveTopology,
    ) -> wgpu::RenderPipeline {
        let shape = (topology, NO_BIAS);
        let blend = Some(wgpu::BlendState::ALPHA_BLENDING);
        self.pipeline_with(name, module, entry_points, buffers, shape, blend)
    }

    fn pipeline_with(
        &self,
        name: &str,
        module: &wgpu::ShaderModule,
        [vertex, fragment]: [&str; 2],
        buffers: &[Option<wgpu::VertexBufferLayout<'_>>],
        (topology, bias): (wgpu::PrimitiveTopology, wgpu::DepthBiasState),
        blend: Option<wgpu::BlendState>,
    ) -> wgpu::RenderPipeline {
        self.device
            .create_render_pipeline(&wgpu::RenderPipelineDescriptor {
                label: Some(name),
                layout: Some(&self.layout),
                vertex: wgpu::VertexState {
                    module,
                    entry_point: Some(vertex),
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
                    depth_write_enabled: Some(blend.is_none()),
                    depth_compare: Some(wgpu::CompareFunction::LessEqual),
                    stencil: Default::default(),
                    bias,
                }),
                multisample: wgpu::MultisampleState {
                    count: self.sample_count,
                    ..Default::default()
                },
                fragment: Some(wgpu::FragmentState {
                    module,
                    entry_point: Some(fragment),
                    compilation_options: Default::default(),
                    targets: &[Some(wgpu::ColorTargetState {
                        format: self.format,
                        blend,
                        write_mask: wgpu::ColorWrites::ALL,
                    })],
                }),
                multiview_mask: None,
                cache: None,
            })
    }

    /// A pipeline of a file whose entry points are `vs_main` and `fs_main`, with one vertex
    /// buffer.
    pub(super) fn simple(
        &self,
        name: &str,
        file_text: &str,
        buffer: wgpu::VertexBufferLayout<'_>,
        topology: wgpu::PrimitiveTopology,
        bias: wgpu::DepthBiasState,
    ) -> wgpu::RenderPipeline {
        self.pipeline(
            name,
            &self.module(name, file_text),
            ["vs_main", "fs_main"],
            &[Some(buffer)],
            topology,
            bias,
        )
    }
}
