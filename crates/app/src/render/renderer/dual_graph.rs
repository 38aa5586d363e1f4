//! The dual graph (`dual_graph.wgsl`): an arc between the centroids of every two adjacent
//! faces, lifted off the surface, each end coloured by its face's patch (read from the
//! model's label buffer) mixed towards the theme's arc colour.

use super::buffers::Drawable;
use super::pipeline::{NO_BIAS, PipelineFactory};
use crate::render::geometry::DualVertex;

pub(crate) const DUAL_GRAPH_WGSL: &str = include_str!("../../../../../shaders/dual_graph.wgsl");

const DUAL_ATTRIBUTES: [wgpu::VertexAttribute; 3] =
    wgpu::vertex_attr_array![0 => Float32x3, 1 => Uint32, 2 => Uint32];

/// The dual-graph pipeline of one renderer.
pub(super) struct DualGraphPipeline {
    pipeline: wgpu::RenderPipeline,
}

impl DualGraphPipeline {
    /// The pipeline, reading one [`DualVertex`] an arc end.
    pub(super) fn new(factory: &PipelineFactory<'_>) -> Self {
        Self {
            pipeline: factory.simple(
                "meshseg dual graph",
                DUAL_GRAPH_WGSL,
                wgpu::VertexBufferLayout {
                    array_stride: size_of::<DualVertex>() as u64,
                    step_mode: wgpu::VertexStepMode::Vertex,
                    attributes: &DUAL_ATTRIBUTES,
                },
                wgpu::PrimitiveTopology::LineList,
                NO_BIAS,
            ),
        }
    }

    /// Draws the arcs, if there are any, with the model's bind group already set.
    pub(super) fn draw(&self, pass: &mut wgpu::RenderPass<'_>, arcs: &Option<Drawable>) {
        if let Some(arcs) = arcs {
            pass.set_pipeline(&self.pipeline);
            pass.set_vertex_buffer(0, arcs.buffer.slice(..));
            pass.draw(0..arcs.count, 0..1);
        }
    }
}
