//! GPU buffers built from a mesh: its geometry, cached per mesh and shared by every model that
//! shows it, and model textures.

use std::sync::Arc;

use bytemuck::Pod;
use halfedge::Mesh;
use wgpu::util::DeviceExt;

use super::UploadStats;
use crate::render::geometry;

/// Index buffer usage, for [`Drawable::with_usage`].
const INDEX: wgpu::BufferUsages = wgpu::BufferUsages::INDEX;

/// A vertex (or instance, or index) buffer and how many vertices (instances, indices) it holds.
pub(super) struct Drawable {
    pub(super) buffer: wgpu::Buffer,
    pub(super) count: u32,
}

impl Drawable {
    /// A vertex buffer of `data` (see [`Drawable::with_usage`]).
    pub(super) fn new<T: Pod>(
        device: &wgpu::Device,
        label: &'static str,
        data: &[T],
        stats: &mut UploadStats,
    ) -> Option<Self> {
        Self::with_usage(device, label, data, wgpu::BufferUsages::VERTEX, stats)
    }

    /// `None` for no data, and for more than the device's `max_buffer_size` (noted in
    /// `stats.oversized`: creating it would be a validation error, fatal in eframe).
    pub(super) fn with_usage<T: Pod>(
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
pub(super) struct IndexedMesh {
    pub(super) positions: Drawable,
    /// With `faces`.
    pub(super) normals: Option<Drawable>,
    /// Three a face, in face order; `None` for a face-less mesh or where faces are drawn
    /// de-indexed.
    pub(super) faces: Option<Drawable>,
    pub(super) interior_edges: Option<Drawable>,
    pub(super) boundary_edges: Option<Drawable>,
}

/// Geometry of one mesh, shared by every model that shows the same `Arc<Mesh>`.
pub(super) struct GpuMesh {
    /// Held so the pointer used as key cannot be reused by another mesh while cached.
    pub(super) mesh: Arc<Mesh>,
    pub(super) revision: u64,
    /// Where the renderer draws edges (and maybe faces) indexed; `None` otherwise or for a
    /// vertex-less mesh.
    pub(super) indexed: Option<IndexedMesh>,
    /// De-indexed corners (with UVs): `Some` from the start where faces are not indexed, else
    /// built on the first textured draw.
    pub(super) faces: Option<Option<Drawable>>,
    /// De-indexed edges, only where edges are not indexed.
    pub(super) edges: Option<Drawable>,
    pub(super) vertices: Option<Drawable>,
    /// Built on first use: most sessions never show them.
    pub(super) normals: Option<Option<Drawable>>,
    pub(super) dual: Option<Option<Drawable>>,
    pub(super) mean_edge: f32,
    pub(super) has_uvs: bool,
    pub(super) used: bool,
    /// A buffer of the mesh itself that exceeded the device's limit (see
    /// [`UploadStats::oversized`]).
    pub(super) oversized: Option<(&'static str, u64)>,
}

/// The cache key of a mesh: its address, kept valid by [`GpuMesh::mesh`] holding it.
pub(super) fn mesh_key(mesh: &Arc<Mesh>) -> usize {
    Arc::as_ptr(mesh) as usize
}

/// Uploads `mesh` (of revision `revision`): shared positions with face and edge indices where the renderer
/// draws indexed (`indexed_edges`, `indexed_faces`), de-indexed corners and edge lines where
/// it does not, and the vertex points. Normals and the dual graph wait for their first use.
pub(super) fn build_gpu_mesh(
    device: &wgpu::Device,
    mesh: &Arc<Mesh>,
    revision: u64,
    indexed_edges: bool,
    indexed_faces: bool,
    stats: &mut UploadStats,
) -> GpuMesh {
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
        revision,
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

/// Uploads `image` as an RGBA texture and returns its view.
pub(super) fn upload_texture(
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
