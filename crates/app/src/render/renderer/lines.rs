//! Lines (`lines.wgsl`): mesh edges (interior and boundary in their theme colours), face
//! normals and the highlighted boundary loop, one pixel wide, moved slightly towards the eye
//! in the shader so that they win against the faces they lie on. Interior edges are blended
//! over the faces with the model's edge opacity ([`edge_opacity`]); the rest are opaque.
//!
//! Mesh edges are drawn indexed into the mesh's shared positions where the renderer indexes
//! (two index lists, the [`Kind`] passed as the instance index), else as de-indexed
//! [`crate::render::geometry::KindVertex`] pairs, as normals and the loop always are.

use super::buffers::{Drawable, GpuMesh};
use super::pipeline::{PipelineFactory, kind_layout, positions_layout};
use crate::render::palette::Kind;

pub(crate) const LINES_WGSL: &str = include_str!("../../../../../shaders/lines.wgsl");

/// The line pipelines of one renderer.
pub(super) struct LinePipelines {
    /// De-indexed lines, each end with its kind.
    lines: wgpu::RenderPipeline,
    /// Mesh edges indexed into shared positions.
    edges: wgpu::RenderPipeline,
}

impl LinePipelines {
    /// Both pipelines, from one shader module.
    pub(super) fn new(factory: &PipelineFactory<'_>) -> Self {
        let module = factory.module("meshseg lines", LINES_WGSL);
        let lines = wgpu::PrimitiveTopology::LineList;
        Self {
            lines: factory.blended(
                "meshseg lines",
                &module,
                ["vs_main", "fs_main"],
                &[Some(kind_layout(wgpu::VertexStepMode::Vertex))],
                lines,
            ),
            edges: factory.blended(
                "meshseg edges",
                &module,
                ["vs_indexed", "fs_main"],
                &[Some(positions_layout())],
                lines,
            ),
        }
    }

    /// Draws `mesh`'s edges, indexed where the mesh has shared positions, else de-indexed.
    pub(super) fn draw_edges(&self, pass: &mut wgpu::RenderPass<'_>, mesh: &GpuMesh) {
        let Some(indexed) = &mesh.indexed else {
            return self.draw(pass, &mesh.edges);
        };
        pass.set_pipeline(&self.edges);
        pass.set_vertex_buffer(0, indexed.positions.buffer.slice(..));
        for (edges, kind) in [
            (&indexed.interior_edges, Kind::InteriorEdge),
            (&indexed.boundary_edges, Kind::BoundaryEdge),
        ] {
            if let Some(edges) = edges {
                pass.set_index_buffer(edges.buffer.slice(..), wgpu::IndexFormat::Uint32);
                // The shader reads the kind from the instance index.
                let kind = kind as u32;
                pass.draw_indexed(0..edges.count, 0, kind..kind + 1);
            }
        }
    }

    /// Draws a de-indexed line list, if there is one.
    pub(super) fn draw(&self, pass: &mut wgpu::RenderPass<'_>, lines: &Option<Drawable>) {
        if let Some(lines) = lines {
            pass.set_pipeline(&self.lines);
            pass.set_vertex_buffer(0, lines.buffer.slice(..));
            pass.draw(0..lines.count, 0..1);
        }
    }
}

/// The opacity of a model's interior edges when its mean edge is `mean_edge_px` pixels long
/// on screen: [`EDGE_OPACITY`] where edges are far apart, falling smoothly to a fifth of it
/// as they crowd towards one pixel, so that a dense mesh keeps its patch colours rather than
/// turning into a grey felt of lines.
pub(super) fn edge_opacity(mean_edge_px: f32) -> f32 {
    let (crowded, spaced) = (1.5, 12.0);
    let t = ((mean_edge_px - crowded) / (spaced - crowded)).clamp(0.0, 1.0);
    let smooth = t * t * (3.0 - 2.0 * t);
    EDGE_OPACITY * (0.2 + 0.8 * smooth)
}

/// The opacity of interior edges that are well apart on screen.
pub(super) const EDGE_OPACITY: f32 = 0.6;

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn edges_fade_as_they_crowd() {
        assert_eq!(edge_opacity(40.0), EDGE_OPACITY);
        assert_eq!(edge_opacity(12.0), EDGE_OPACITY);
        assert!((edge_opacity(1.0) - 0.2 * EDGE_OPACITY).abs() < 1e-6);
        let mid = edge_opacity(6.75);
        assert!((mid - 0.6 * EDGE_OPACITY).abs() < 1e-6, "{mid}");
        assert!(edge_opacity(3.0) < edge_opacity(5.0));
    }
}
