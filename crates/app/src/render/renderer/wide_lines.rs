//! Wide lines (`wide_lines.wgsl`): the highlighted hole loop and the patch boundaries, as
//! screen-space quads a given number of pixels wide (their [`crate::render::Kind`]'s size),
//! one instance of six vertices a [`WideSegment`].

use super::buffers::Drawable;
use super::pipeline::{NO_BIAS, PipelineFactory};
use crate::render::geometry::WideSegment;

pub(crate) const WIDE_LINES_WGSL: &str = include_str!("../../../../../shaders/wide_lines.wgsl");

const SEGMENT_ATTRIBUTES: [wgpu::VertexAttribute; 3] =
    wgpu::vertex_attr_array![0 => Float32x3, 1 => Uint32, 2 => Float32x3];

/// The wide-line pipeline of one renderer.
pub(super) struct WideLinePipeline {
    pipeline: wgpu::RenderPipeline,
}

impl WideLinePipeline {
    /// The pipeline, reading one [`WideSegment`] an instance.
    pub(super) fn new(factory: &PipelineFactory<'_>) -> Self {
        Self {
            pipeline: factory.simple(
                "meshseg wide lines",
                WIDE_LINES_WGSL,
                wgpu::VertexBufferLayout {
                    array_stride: size_of::<WideSegment>() as u64,
                    step_mode: wgpu::VertexStepMode::Instance,
                    attributes: &SEGMENT_ATTRIBUTES,
                },
                wgpu::PrimitiveTopology::TriangleList,
                NO_BIAS,
            ),
        }
    }

    /// Draws `segments`, if there are any.
    pub(super) fn draw(&self, pass: &mut wgpu::RenderPass<'_>, segments: &Option<Drawable>) {
        if let Some(segments) = segments {
            pass.set_pipeline(&self.pipeline);
            pass.set_vertex_buffer(0, segments.buffer.slice(..));
            pass.draw(0..6, 0..segments.count);
        }
    }
}
