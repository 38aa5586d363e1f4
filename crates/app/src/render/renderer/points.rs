//! Points (`points.wgsl`): mesh vertices and patch representatives as small squares of a
//! fixed size in pixels, one instance of six vertices (two triangles) a point, coloured and
//! sized by its [`crate::render::Kind`].

use super::buffers::Drawable;
use super::pipeline::{NO_BIAS, PipelineFactory, kind_layout};

pub(crate) const POINTS_WGSL: &str = include_str!("../../../../../shaders/points.wgsl");

/// The point pipeline of one renderer.
pub(super) struct PointPipeline {
    pipeline: wgpu::RenderPipeline,
}

impl PointPipeline {
    /// The pipeline, reading one [`crate::render::geometry::KindVertex`] an instance.
    pub(super) fn new(factory: &PipelineFactory<'_>) -> Self {
        Self {
            pipeline: factory.simple(
                "meshseg points",
                POINTS_WGSL,
                kind_layout(wgpu::VertexStepMode::Instance),
                wgpu::PrimitiveTopology::TriangleList,
                NO_BIAS,
            ),
        }
    }

    /// Draws `points`, if there are any.
    pub(super) fn draw(&self, pass: &mut wgpu::RenderPass<'_>, points: &Option<Drawable>) {
        if let Some(points) = points {
            pass.set_pipeline(&self.pipeline);
            pass.set_vertex_buffer(0, points.buffer.slice(..));
            pass.draw(0..6, 0..points.count);
        }
    }
}
