//! A polygon soup: what a file holds before it becomes a half-edge mesh.

use glam::{DVec3, Vec2, Vec3};
use std::path::PathBuf;

/// Positions and polygons as read from a file, with no connectivity.
///
/// Polygon `p` has the corners `polygon_vertices[polygon_offsets[p]..polygon_offsets[p + 1]]`.
///
/// Positions are single-precision offsets from `origin`, which is double precision: zero for
/// a model near the origin of its coordinates, and for one far from it (a georeferenced
/// scan), the centre of its bounding box, so that the offsets keep f32's relative precision
/// of the model's own size wherever it lies (`crate::io` sets it when reading).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct PolygonSoup {
    /// Vertex positions, relative to `origin`.
    pub positions: Vec<Vec3>,
    /// Where the positions are measured from, in the file's coordinates.
    pub origin: DVec3,
    /// `num_polygons + 1` starts into `polygon_vertices`; the first is 0.
    pub polygon_offsets: Vec<u32>,
    /// Vertex index of every polygon corner.
    pub polygon_vertices: Vec<u32>,
    /// Pool of texture coordinates referenced by `polygon_uvs`.
    pub uvs: Vec<Vec2>,
    /// Per corner (parallel to `polygon_vertices`), an index into `uvs`; `None` when the
    /// file has no texture coordinates.
    pub polygon_uvs: Option<Vec<u32>>,
    /// The diffuse texture the file refers to (OBJ `map_Kd`), resolved against the file's folder.
    pub texture: Option<PathBuf>,
}

impl PolygonSoup {
    /// Number of polygons.
    pub fn num_polygons(&self) -> usize {
        self.polygon_offsets.len().saturating_sub(1)
    }

    /// The vertex indices of polygon `p`.
    pub fn polygon(&self, p: usize) -> &[u32] {
        let (s, e) = (
            self.polygon_offsets[p] as usize,
            self.polygon_offsets[p + 1] as usize,
        );
        &self.polygon_vertices[s..e]
    }

    /// A soup of triangles.
    pub fn from_triangles(positions: Vec<Vec3>, triangles: &[[u32; 3]]) -> Self {
        PolygonSoup {
            positions,
            polygon_offsets: (0..=triangles.len() as u32).map(|i| 3 * i).collect(),
            polygon_vertices: triangles.iter().flatten().copied().collect(),
            ..Default::default()
        }
    }

    /// Reverses the corner order, and so the facing, of every polygon that `which` picks by
    /// index, with its texture corners: how an exporter writes a mesh inside out.
    pub fn reverse_polygons(&mut self, which: impl Fn(usize) -> bool) {
        for p in (0..self.num_polygons()).filter(|&p| which(p)) {
            let (s, e) = (
                self.polygon_offsets[p] as usize,
                self.polygon_offsets[p + 1] as usize,
            );
            self.polygon_vertices[s..e].reverse();
            if let Some(uvs) = self.polygon_uvs.as_mut() {
                uvs[s..e].reverse();
            }
        }
    }

    /// Appends a polygon with the given corners.
    pub fn push_polygon(&mut self, corners: &[u32]) {
        if self.polygon_offsets.is_empty() {
            self.polygon_offsets.push(0);
        }
        self.polygon_vertices.extend_from_slice(corners);
        self.polygon_offsets
            .push(self.polygon_vertices.len() as u32);
    }
}
