//! Filled faces, coloured by patch (the label of each face from the model's storage buffer)
//! or textured, flat or smooth.
//!
//! Two ways to draw them:
//! - de-indexed (`mesh.wgsl`): three [`MeshVertex`] corners a face, in face order, so that the
//!   face is `vertex_index / 3`. The corners carry UVs: textured faces always take this way.
//! - indexed (`mesh_indexed.wgsl`): the shared positions (and vertex normals, for smooth
//!   shading) with three indices a face; the face is `@builtin(primitive_index)`, which needs
//!   [`wgpu::Features::PRIMITIVE_INDEX`].
//!
//! Faces carry [`FACE_BIAS`], so the edges drawn on them stay in front.

use super::buffers::GpuMesh;
use super::pipeline::{FACE_BIAS, PipelineFactory, normals_layout, positions_layout};
use crate::render::geometry::MeshVertex;

pub(crate) const MESH_WGSL: &str = include_str!("../../../../../shaders/mesh.wgsl");
pub(crate) const MESH_INDEXED_WGSL: &str = include_str!("../../../../../shaders/mesh_indexed.wgsl");

const MESH_ATTRIBUTES: [wgpu::VertexAttribute; 3] =
    wgpu::vertex_attr_array![0 => Float32x3, 1 => Float32x3, 2 => Float32x2];

/// The face pipelines of one renderer.
pub(super) struct FacePipelines {
    deindexed: wgpu::RenderPipeline,
    /// Flat and smooth, indexed; `None` where the device lacks `PRIMITIVE_INDEX` or indexed
    /// drawing was not wanted.
    indexed: Option<[wgpu::RenderPipeline; 2]>,
}

impl FacePipelines {
    /// The de-indexed pipeline, and the indexed ones when `indexed` (which needs the device's
    /// `PRIMITIVE_INDEX`).
    pub(super) fn new(factory: &PipelineFactory<'_>, indexed: bool) -> Self {
        let triangles = wgpu::PrimitiveTopology::TriangleList;
        let deindexed = factory.simple(
            "meshseg mesh",
            MESH_WGSL,
            wgpu::VertexBufferLayout {
                array_stride: size_of::<MeshVertex>() as u64,
                step_mode: wgpu::VertexStepMode::Vertex,
                attributes: &MESH_ATTRIBUTES,
            },
            triangles,
            FACE_BIAS,
        );
        let indexed = indexed.then(|| {
            let module = factory.module("meshseg mesh indexed", MESH_INDEXED_WGSL);
            [
                factory.pipeline(
                    "meshseg mesh indexed flat",
                    &module,
                    ["vs_flat", "fs_flat"],
                    &[Some(positions_layout())],
                    triangles,
                    FACE_BIAS,
                ),
                factory.pipeline(
                    "meshseg mesh indexed smooth",
                    &module,
                    ["vs_main", "fs_main"],
                    &[Some(positions_layout()), Some(normals_layout())],
                    triangles,
                    FACE_BIAS,
                ),
            ]
        });
        Self { deindexed, indexed }
    }

    /// Whether faces are drawn indexed where they carry no texture.
    pub(super) fn indexed(&self) -> bool {
        self.indexed.is_some()
    }

    /// Draws `mesh`'s faces with the model's bind group already set: indexed when this
    /// renderer can and the faces are not `textured`, else from the de-indexed corners.
    /// `smooth` picks interpolated vertex normals (the de-indexed shader reads the choice
    /// from the globals).
    pub(super) fn draw(
        &self,
        pass: &mut wgpu::RenderPass<'_>,
        mesh: &GpuMesh,
        textured: bool,
        smooth: bool,
    ) {
        let indexed = mesh.indexed.as_ref();
        match (&self.indexed, indexed, &mesh.faces) {
            (Some([flat, smooth_pipeline]), Some(indexed), _)
                if !textured && indexed.faces.is_some() =>
            {
                if let (Some(faces), Some(normals)) = (&indexed.faces, &indexed.normals) {
                    pass.set_vertex_buffer(0, indexed.positions.buffer.slice(..));
                    if smooth {
                        pass.set_pipeline(smooth_pipeline);
                        pass.set_vertex_buffer(1, normals.buffer.slice(..));
                    } else {
                        pass.set_pipeline(flat);
                    }
                    pass.set_index_buffer(faces.buffer.slice(..), wgpu::IndexFormat::Uint32);
                    pass.draw_indexed(0..faces.count, 0, 0..1);
                }
            }
            (_, _, Some(Some(faces))) => {
                pass.set_pipeline(&self.deindexed);
                pass.set_vertex_buffer(0, faces.buffer.slice(..));
                pass.draw(0..faces.count, 0..1);
            }
            _ => {}
        }
    }
}
