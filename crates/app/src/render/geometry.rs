//! Vertex data built on the CPU from a mesh, once per mesh (or per overlay change).

use bytemuck::{Pod, Zeroable};
use glam::Vec3;
use halfedge::{FaceId, HalfedgeId, Mesh};

use super::RenderError;
use super::palette::Kind;

/// One corner of a face: faces are de-indexed (three corners a face, in face order) so the
/// shader finds the face as `vertex_index / 3` and reads its label from a storage buffer.
#[repr(C)]
#[derive(Clone, Copy, Debug, Pod, Zeroable)]
pub(crate) struct MeshVertex {
    pub position: [f32; 3],
    pub normal: [f32; 3],
    pub uv: [f32; 2],
}

/// A line end or a point, with the [`Kind`] that picks its theme colour.
#[repr(C)]
#[derive(Clone, Copy, Debug, Pod, Zeroable)]
pub(crate) struct KindVertex {
    pub position: [f32; 3],
    pub kind: u32,
}

/// A segment of a wide line (the highlighted loop, patch boundaries): both ends and the
/// [`Kind`] that picks its colour and width; one instance a segment.
#[repr(C)]
#[derive(Clone, Copy, Debug, Pod, Zeroable)]
pub(crate) struct WideSegment {
    pub a: [f32; 3],
    pub kind: u32,
    pub b: [f32; 3],
    pub pad: u32,
}

fn wide_segment(a: Vec3, b: Vec3, kind: Kind) -> WideSegment {
    WideSegment {
        a: a.to_array(),
        kind: kind as u32,
        b: b.to_array(),
        pad: 0,
    }
}

/// One end of a dual-graph arc: at the (lifted) centroid of `face`, the other end at `other`.
#[repr(C)]
#[derive(Clone, Copy, Debug, Pod, Zeroable)]
pub(crate) struct DualVertex {
    pub position: [f32; 3],
    pub face: u32,
    pub other: u32,
}

fn kind_vertex(p: Vec3, kind: Kind) -> KindVertex {
    KindVertex {
        position: p.to_array(),
        kind: kind as u32,
    }
}

/// The corners of every face, with area-weighted vertex normals and the corner UVs (v flipped:
/// OBJ's v = 0 is the image's bottom row, wgpu's texture row 0 is its top).
pub(crate) fn face_corners(mesh: &Mesh) -> Vec<MeshVertex> {
    let positions = mesh.positions();
    let normals = mesh.vertex_normals();
    let uvs = mesh.corner_uvs();
    let mut out = Vec::with_capacity(3 * mesh.num_faces());
    for (f, tri) in mesh.triangles().iter().enumerate() {
        for (c, &v) in tri.iter().enumerate() {
            let uv = uvs.map_or([0.0, 0.0], |uvs| {
                let t = uvs[3 * f + c];
                [t.x, 1.0 - t.y]
            });
            out.push(MeshVertex {
                position: positions[v as usize].to_array(),
                normal: normals[v as usize].to_array(),
                uv,
            });
        }
    }
    out
}

/// Every undirected edge once as index pairs into the mesh's vertices: (interior, boundary).
pub(crate) fn edge_indices(mesh: &Mesh) -> (Vec<u32>, Vec<u32>) {
    let mut interior = Vec::with_capacity(2 * mesh.num_edges());
    let mut boundary = Vec::new();
    for h in mesh.edges() {
        let out = if mesh.is_boundary_halfedge(h) {
            &mut boundary
        } else {
            &mut interior
        };
        out.push(mesh.origin(h).0);
        out.push(mesh.dest(h).0);
    }
    (interior, boundary)
}

/// Every undirected edge once: interior edges and boundary edges by kind.
pub(crate) fn edge_lines(mesh: &Mesh) -> Vec<KindVertex> {
    let positions = mesh.positions();
    let mut out = Vec::with_capacity(2 * mesh.num_edges());
    for h in mesh.edges() {
        let kind = if mesh.is_boundary_halfedge(h) {
            Kind::BoundaryEdge
        } else {
            Kind::InteriorEdge
        };
        out.push(kind_vertex(positions[mesh.origin(h).idx()], kind));
        out.push(kind_vertex(positions[mesh.dest(h).idx()], kind));
    }
    out
}

/// Every vertex as a point instance.
pub(crate) fn vertex_points(mesh: &Mesh) -> Vec<KindVertex> {
    mesh.positions()
        .iter()
        .map(|&p| kind_vertex(p, Kind::Vertex))
        .collect()
}

/// Mean edge length, the scale for normals and lifts; 1 for an empty mesh.
pub(crate) fn mean_edge_length(mesh: &Mesh) -> f32 {
    let (sum, n) = mesh.edges().fold((0.0f64, 0usize), |(s, n), h| {
        (s + mesh.edge_length(h), n + 1)
    });
    if n == 0 || sum <= 0.0 {
        1.0
    } else {
        (sum / n as f64) as f32
    }
}

/// A segment of `length` along each face normal from its centroid.
pub(crate) fn normal_lines(mesh: &Mesh, length: f32) -> Vec<KindVertex> {
    let mut out = Vec::with_capacity(2 * mesh.num_faces());
    for f in (0..mesh.num_faces()).map(FaceId::new) {
        let c = mesh.face_centroid(f);
        out.push(kind_vertex(c, Kind::Normal));
        out.push(kind_vertex(c + mesh.face_normal(f) * length, Kind::Normal));
    }
    out
}

/// A face centroid lifted by `lift` along its normal, so arcs and squares sit above the faces.
fn lifted_centroid(mesh: &Mesh, f: FaceId, lift: f32) -> Vec3 {
    mesh.face_centroid(f) + mesh.face_normal(f) * lift
}

/// An arc between the lifted centroids of the two faces of every interior edge.
pub(crate) fn dual_arcs(mesh: &Mesh, lift: f32) -> Vec<DualVertex> {
    let mut out = Vec::with_capacity(2 * mesh.num_edges());
    for h in mesh.edges() {
        if let Some(o) = mesh.opposite(h) {
            let (a, b) = (mesh.face(h), mesh.face(o));
            out.push(DualVertex {
                position: lifted_centroid(mesh, a, lift).to_array(),
                face: a.0,
                other: b.0,
            });
            out.push(DualVertex {
                position: lifted_centroid(mesh, b, lift).to_array(),
                face: b.0,
                other: a.0,
            });
        }
    }
    out
}

/// The highlighted loop as wide segments, one per half-edge. Needs valid half-edge ids.
pub(crate) fn loop_segments(
    mesh: &Mesh,
    model: &str,
    halfedges: &[HalfedgeId],
) -> Result<Vec<WideSegment>, RenderError> {
    let positions = mesh.positions();
    halfedges
        .iter()
        .map(|&h| {
            if h.idx() >= mesh.num_halfedges() {
                return Err(RenderError::InvalidElement {
                    model: model.to_owned(),
                    element: format!("half-edge {h}"),
                });
            }
            Ok(wide_segment(
                positions[mesh.origin(h).idx()],
                positions[mesh.dest(h).idx()],
                Kind::HighlightedLoop,
            ))
        })
        .collect()
}

/// The patch boundaries as wide segments: every edge whose two faces have different labels
/// (a fuzzy face's `None` counting as a label of its own). `labels` has one entry a face.
pub(crate) fn boundary_segments(mesh: &Mesh, labels: &[Option<u32>]) -> Vec<WideSegment> {
    let positions = mesh.positions();
    let label = |f: FaceId| labels.get(f.idx()).copied().flatten();
    mesh.edges()
        .filter_map(|h| {
            let o = mesh.opposite(h)?;
            (label(mesh.face(h)) != label(mesh.face(o))).then(|| {
                wide_segment(
                    positions[mesh.origin(h).idx()],
                    positions[mesh.dest(h).idx()],
                    Kind::PatchBoundary,
                )
            })
        })
        .collect()
}

/// Representatives as point instances at their lifted centroids. Needs valid face ids.
pub(crate) fn representative_points(
    mesh: &Mesh,
    model: &str,
    faces: &[FaceId],
    lift: f32,
) -> Result<Vec<KindVertex>, RenderError> {
    faces
        .iter()
        .map(|&f| {
            if f.idx() >= mesh.num_faces() {
                return Err(RenderError::InvalidElement {
                    model: model.to_owned(),
                    element: format!("face {f}"),
                });
            }
            Ok(kind_vertex(
                lifted_centroid(mesh, f, lift),
                Kind::Representative,
            ))
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn open_strip() -> Mesh {
        // Two triangles sharing edge 0–2: one interior edge, four boundary edges.
        let p = vec![Vec3::ZERO, Vec3::X, Vec3::new(1.0, 1.0, 0.0), Vec3::Y];
        Mesh::from_triangles(p, &[[0, 1, 2], [0, 2, 3]]).unwrap().0
    }

    #[test]
    fn edges_are_classified_and_counted_once() {
        let lines = edge_lines(&open_strip());
        assert_eq!(lines.len(), 10);
        let interior = lines
            .iter()
            .filter(|v| v.kind == Kind::InteriorEdge as u32)
            .count();
        assert_eq!(interior, 2);
        let (interior, boundary) = edge_indices(&open_strip());
        assert_eq!((interior.len(), boundary.len()), (2, 8));
    }

    #[test]
    fn boundaries_run_between_different_labels() {
        let mesh = open_strip();
        // One interior edge, between face 0 and face 1.
        assert!(boundary_segments(&mesh, &[Some(1), Some(1)]).is_empty());
        let one = boundary_segments(&mesh, &[Some(1), Some(2)]);
        assert_eq!(one.len(), 1);
        assert_eq!(one[0].kind, Kind::PatchBoundary as u32);
        let mut ends = [one[0].a, one[0].b];
        ends.sort_by(|p, q| p.partial_cmp(q).unwrap());
        assert_eq!(
            ends,
            [[0.0, 0.0, 0.0], [1.0, 1.0, 0.0]],
            "the shared edge 0–2"
        );
        assert_eq!(boundary_segments(&mesh, &[None, Some(2)]).len(), 1);
    }

    #[test]
    fn corners_are_in_face_order_and_dual_has_one_arc_per_interior_edge() {
        let mesh = open_strip();
        let corners = face_corners(&mesh);
        assert_eq!(corners.len(), 6);
        assert_eq!(corners[4].position, [1.0, 1.0, 0.0]);
        let arcs = dual_arcs(&mesh, 0.0);
        assert_eq!(arcs.len(), 2);
        assert_eq!((arcs[0].face, arcs[0].other), (0, 1));
        assert!((mean_edge_length(&mesh) - (4.0 + 2f32.sqrt()) / 5.0).abs() < 1e-6);
        assert!(loop_segments(&mesh, "m", &[HalfedgeId(99)]).is_err());
        assert_eq!(
            loop_segments(&mesh, "m", &[HalfedgeId(0)]).unwrap().len(),
            1
        );
        assert!(representative_points(&mesh, "m", &[FaceId(2)], 0.0).is_err());
    }
}
