//! The selected model's outline (`outline.wgsl`): its surface again, eight instances pushed
//! behind itself and shifted on the screen by the outline's width in eight directions, so that
//! only a band outside its silhouette shows, in the theme's selection colour. Drawn from the
//! shared vertices of an indexed mesh, or from the de-indexed corners.

use super::buffers::GpuMesh;
use super::pipeline::{PipelineFactory, positions_layout};
use crate::render::geometry::MeshVertex;

pub(crate) const OUTLINE_WGSL: &str = include_str!("../../../../../shaders/outline.wgsl");

const CORNER_ATTRIBUTES: [wgpu::VertexAttribute; 1] = wgpu::vertex_attr_array![0 => Float32x3];

/// Shifted copies of the surface drawn: one a compass direction.
const COPIES: u32 = 8;

/// A copy shifted by the outline's width (3 px, the theme's) lies nearer the eye than the
/// faces it is shifted over wherever the surface slopes in depth, by up to that many pixels'
/// worth of its depth slope: the slope-scaled bias pushes it back by more than that (and by
/// more than the faces' own bias), so that only the band outside the silhouette shows.
const OUTLINE_BIAS: wgpu::DepthBiasState = wgpu::DepthBiasState {
    constant: 8,
    slope_scale: 6.0,
    clamp: 0.0,
};

/// The outline pipelines of one renderer.
pub(super) struct OutlinePipelines {
    /// From shared positions, with the faces' index buffer.
    indexed: wgpu::RenderPipeline,
    /// From de-indexed [`MeshVertex`] corners.
    corners: wgpu::RenderPipeline,
}

impl OutlinePipelines {
    /// Both pipelines, from one module.
    pub(super) fn new(factory: &PipelineFactory<'_>) -> Self {
        let module = factory.module("meshseg outline", OUTLINE_WGSL);
        let triangles = wgpu::PrimitiveTopology::TriangleList;
        Self {
            indexed: factory.pipeline(
                "meshseg outline indexed",
                &module,
                ["vs_main", "fs_main"],
                &[Some(positions_layout())],
                triangles,
                OUTLINE_BIAS,
            ),
            corners: factory.pipeline(
                "meshseg outline corners",
                &module,
                ["vs_main", "fs_main"],
                &[Some(wgpu::VertexBufferLayout {
                    array_stride: size_of::<MeshVertex>() as u64,
                    step_mode: wgpu::VertexStepMode::Vertex,
                    attributes: &CORNER_ATTRIBUTES,
                })],
                triangles,
                OUTLINE_BIAS,
            ),
        }
    }

    /// Draws the outline of `mesh` with the model's bind group already set: from the indexed
    /// geometry where the mesh has it, else from its de-indexed corners.
    pub(super) fn draw(&self, pass: &mut wgpu::RenderPass<'_>, mesh: &GpuMesh) {
        if let Some(indexed) = &mesh.indexed
            && let Some(faces) = &indexed.faces
        {
            pass.set_pipeline(&self.indexed);
            pass.set_vertex_buffer(0, indexed.positions.buffer.slice(..));
            pass.set_index_buffer(faces.buffer.slice(..), wgpu::IndexFormat::Uint32);
            pass.draw_indexed(0..faces.count, 0, 0..COPIES);
        } else if let Some(Some(corners)) = &mesh.faces {
            pass.set_pipeline(&self.corners);
            pass.set_vertex_buffer(0, corners.buffer.slice(..));
            pass.draw(0..corners.count, 0..COPIES);
        }
    }
}
