//! The half-edge triangle mesh: connectivity, attributes beside it, navigation and
//! per-element geometry.

use crate::ids::{FaceId, HalfedgeId, NONE, VertexId};
use glam::{DVec3, Vec2, Vec3};

/// An index-based half-edge triangle mesh.
///
/// Face `f` owns the half-edges `3f`, `3f + 1`, `3f + 2`; half-edge `3f + c` leaves corner
/// `c` of the face, so its origin is `triangles()[f][c]`, and `next`, `prev` and `face` are
/// arithmetic. Only the opposite half-edge is stored; it is `None` on the boundary. Every
/// vertex is manifold (one fan of faces) and every edge has at most two faces: the
/// builder ([`Mesh::from_soup`]) establishes this by its documented repairs, and
/// [`Mesh::validate`] checks it.
///
/// Positions, corner UVs and the maps back to the source file are attributes beside the
/// connectivity, so a transform touches positions only.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Mesh {
    pub(crate) positions: Vec<Vec3>,
    pub(crate) triangles: Vec<[u32; 3]>,
    /// Opposite half-edge of each half-edge, `NONE` on the boundary.
    pub(crate) opposite: Vec<u32>,
    /// One outgoing half-edge per vertex; on the boundary, the one whose face starts the
    /// fan (its `prev` has no opposite), so that [`Mesh::outgoing`] sees the whole fan.
    pub(crate) vertex_halfedge: Vec<u32>,
    pub(crate) corner_uvs: Option<Vec<Vec2>>,
    pub(crate) face_source: Vec<u32>,
    pub(crate) vertex_source: Vec<u32>,
    /// Where the positions are measured from (see [`Mesh::coordinate_origin`]).
    pub(crate) coordinate_origin: DVec3,
}

impl Mesh {
    /// Number of vertices.
    #[inline]
    pub fn num_vertices(&self) -> usize {
        self.positions.len()
    }

    /// Number of triangles.
    #[inline]
    pub fn num_faces(&self) -> usize {
        self.triangles.len()
    }

    /// Number of half-edges (three per face).
    #[inline]
    pub fn num_halfedges(&self) -> usize {
        self.opposite.len()
    }

    /// Number of undirected edges.
    pub fn num_edges(&self) -> usize {
        let interior = self.opposite.iter().filter(|&&o| o != NONE).count();
        let boundary = self.opposite.len() - interior;
        boundary + interior / 2
    }

    /// Vertex positions.
    #[inline]
    pub fn positions(&self) -> &[Vec3] {
        &self.positions
    }

    /// The point the positions are measured from, in the input's coordinates (double
    /// precision): zero for a model near its coordinates' origin, its bounding box's centre
    /// for one far from it ([`crate::PolygonSoup`]). Every computation works on the
    /// positions, so it sees the model centred; exports add the origin back in f64.
    #[inline]
    pub fn coordinate_origin(&self) -> DVec3 {
        self.coordinate_origin
    }

    /// Sets the point the positions are measured from (for a mesh made from another's
    /// positions, which keeps that mesh's origin).
    pub fn set_coordinate_origin(&mut self, origin: DVec3) {
        self.coordinate_origin = origin;
    }

    /// The position of `v` in the input's coordinates, in f64.
    #[inline]
    pub fn absolute_position(&self, v: VertexId) -> DVec3 {
        self.coordinate_origin + self.positions[v.idx()].as_dvec3()
    }

    /// Vertex positions, to move vertices without changing the connectivity.
    #[inline]
    pub fn positions_mut(&mut self) -> &mut [Vec3] {
        &mut self.positions
    }

    /// The three vertex indices of each face, counter-clockwise seen from outside.
    #[inline]
    pub fn triangles(&self) -> &[[u32; 3]] {
        &self.triangles
    }

    /// Texture coordinates per corner, indexed by half-edge id: the uv of `origin(h)`
    /// inside `face(h)`. `None` when the source had none.
    #[inline]
    pub fn corner_uvs(&self) -> Option<&[Vec2]> {
        self.corner_uvs.as_deref()
    }

    /// For each face, the polygon of the source it was triangulated from.
    #[inline]
    pub fn face_source(&self) -> &[u32] {
        &self.face_source
    }

    /// For each vertex, its index in the source (vertices split at non-manifold points
    /// share their source).
    #[inline]
    pub fn vertex_source(&self) -> &[u32] {
        &self.vertex_source
    }

    /// The corners of face `f`.
    #[inline]
    pub fn face_vertices(&self, f: FaceId) -> [VertexId; 3] {
        self.triangles[f.idx()].map(VertexId)
    }

    /// Half-edge leaving corner `corner` (0, 1 or 2) of face `f`.
    #[inline]
    pub fn halfedge(&self, f: FaceId, corner: usize) -> HalfedgeId {
        HalfedgeId(f.0 * 3 + corner as u32)
    }

    /// The three half-edges of face `f`, in order.
    #[inline]
    pub fn face_halfedges(&self, f: FaceId) -> [HalfedgeId; 3] {
        [0, 1, 2].map(|c| HalfedgeId(f.0 * 3 + c))
    }

    /// The vertex half-edge `h` leaves.
    #[inline]
    pub fn origin(&self, h: HalfedgeId) -> VertexId {
        VertexId(self.triangles[h.idx() / 3][h.idx() % 3])
    }

    /// The vertex half-edge `h` points to.
    #[inline]
    pub fn dest(&self, h: HalfedgeId) -> VertexId {
        self.origin(self.next(h))
    }

    /// The next half-edge around the same face.
    #[inline]
    pub fn next(&self, h: HalfedgeId) -> HalfedgeId {
        let f = h.0 / 3;
        HalfedgeId(f * 3 + (h.0 % 3 + 1) % 3)
    }

    /// The previous half-edge around the same face.
    #[inline]
    pub fn prev(&self, h: HalfedgeId) -> HalfedgeId {
        let f = h.0 / 3;
        HalfedgeId(f * 3 + (h.0 % 3 + 2) % 3)
    }

    /// The face half-edge `h` belongs to.
    #[inline]
    pub fn face(&self, h: HalfedgeId) -> FaceId {
        FaceId(h.0 / 3)
    }

    /// The half-edge of the neighbouring face along the same edge, `None` on the boundary.
    #[inline]
    pub fn opposite(&self, h: HalfedgeId) -> Option<HalfedgeId> {
        let o = self.opposite[h.idx()];
        (o != NONE).then_some(HalfedgeId(o))
    }

    /// Whether `h` lies on the boundary (has no opposite).
    #[inline]
    pub fn is_boundary_halfedge(&self, h: HalfedgeId) -> bool {
        self.opposite[h.idx()] == NONE
    }

    /// An outgoing half-edge of `v`, `None` for an isolated vertex.
    #[inline]
    pub fn vertex_halfedge(&self, v: VertexId) -> Option<HalfedgeId> {
        let h = self.vertex_halfedge[v.idx()];
        (h != NONE).then_some(HalfedgeId(h))
    }

    /// Whether `v` lies on the boundary.
    pub fn is_boundary_vertex(&self, v: VertexId) -> bool {
        match self.vertex_halfedge(v) {
            Some(h) => self.opposite(self.prev(h)).is_none(),
            None => true,
        }
    }

    /// The outgoing half-edges of `v`, once around its fan (its one-ring).
    pub fn outgoing(&self, v: VertexId) -> Outgoing<'_> {
        let start = self.vertex_halfedge(v);
        Outgoing {
            mesh: self,
            start,
            current: start,
        }
    }

    /// The faces across the three edges of `f`, in half-edge order.
    #[inline]
    pub fn face_neighbours(&self, f: FaceId) -> [Option<FaceId>; 3] {
        self.face_halfedges(f)
            .map(|h| self.opposite(h).map(|o| self.face(o)))
    }

    /// Every undirected edge once: each boundary half-edge, and each interior pair through
    /// its smaller half-edge id.
    pub fn edges(&self) -> impl Iterator<Item = HalfedgeId> + '_ {
        self.opposite
            .iter()
            .enumerate()
            .filter(|&(h, &o)| o == NONE || (h as u32) < o)
            .map(|(h, _)| HalfedgeId(h as u32))
    }

    /// The corner positions of face `f`.
    #[inline]
    pub fn face_positions(&self, f: FaceId) -> [Vec3; 3] {
        self.triangles[f.idx()].map(|v| self.positions[v as usize])
    }

    /// The centroid of face `f`.
    #[inline]
    pub fn face_centroid(&self, f: FaceId) -> Vec3 {
        let [a, b, c] = self.face_positions(f);
        (a + b + c) / 3.0
    }

    /// Twice the area times the unit normal of face `f`, in f64: in f32 the cross product
    /// of a tiny face underflows to zero and that of a huge one overflows.
    #[inline]
    pub fn face_area_vector(&self, f: FaceId) -> glam::DVec3 {
        let [a, b, c] = self.face_positions(f).map(|p| p.as_dvec3());
        (b - a).cross(c - a)
    }

    /// The unit normal of face `f`, or `Vec3::ZERO` when the face has no area (from the
    /// f64 area vector, so well defined at any scale).
    #[inline]
    pub fn face_normal(&self, f: FaceId) -> Vec3 {
        self.face_area_vector(f).normalize_or_zero().as_vec3()
    }

    /// Whether the corners of face `f` are collinear (or coincide): the face has no
    /// area and no normal. Decided in f64, so at any scale the f32 positions allow.
    pub fn face_is_collinear(&self, f: FaceId) -> bool {
        is_collinear(self.face_positions(f))
    }

    /// The area of face `f`, in f64: the square of an f32 length can exceed f32's range.
    #[inline]
    pub fn face_area(&self, f: FaceId) -> f64 {
        0.5 * self.face_area_vector(f).length()
    }

    /// The length of the edge of half-edge `h`, in f64 (the difference of two f32
    /// positions near f32's limits is beyond it).
    #[inline]
    pub fn edge_length(&self, h: HalfedgeId) -> f64 {
        let a = self.positions[self.origin(h).idx()].as_dvec3();
        let b = self.positions[self.dest(h).idx()].as_dvec3();
        a.distance(b)
    }

    /// The midpoint of the edge of half-edge `h`.
    #[inline]
    pub fn edge_midpoint(&self, h: HalfedgeId) -> Vec3 {
        let a = self.positions[self.origin(h).idx()];
        let b = self.positions[self.dest(h).idx()];
        (a + b) * 0.5
    }

    /// The angle in radians between the normals of the two faces of the edge of `h`: 0 when
    /// they are coplanar, π when folded flat onto each other. `None` on the boundary.
    pub fn dihedral_angle(&self, h: HalfedgeId) -> Option<f32> {
        let o = self.opposite(h)?;
        let n1 = self.face_normal(self.face(h));
        let n2 = self.face_normal(self.face(o));
        Some(n1.dot(n2).clamp(-1.0, 1.0).acos())
    }

    /// Whether the edge of `h` is a concave crease: the neighbouring face bends toward the
    /// side the face's normal points to. `None` on the boundary.
    pub fn is_concave(&self, h: HalfedgeId) -> Option<bool> {
        let o = self.opposite(h)?;
        let (fi, fj) = (self.face(h), self.face(o));
        let d = self.face_centroid(fj) - self.face_centroid(fi);
        Some(d.dot(self.face_normal(fi)) > 0.0)
    }

    /// Area-weighted vertex normals (unit, zero for vertices of only degenerate faces).
    pub fn vertex_normals(&self) -> Vec<Vec3> {
        let mut normals = vec![glam::DVec3::ZERO; self.positions.len()];
        for (f, tri) in self.triangles.iter().enumerate() {
            let n = self.face_area_vector(FaceId(f as u32));
            for &v in tri {
                normals[v as usize] += n;
            }
        }
        normals
            .iter()
            .map(|n| n.normalize_or_zero().as_vec3())
            .collect()
    }

    /// The axis-aligned bounding box `(min, max)`; both zero for an empty mesh.
    pub fn bounding_box(&self) -> (Vec3, Vec3) {
        if self.positions.is_empty() {
            return (Vec3::ZERO, Vec3::ZERO);
        }
        self.positions.iter().fold(
            (Vec3::splat(f32::INFINITY), Vec3::splat(f32::NEG_INFINITY)),
            |(lo, hi), &p| (lo.min(p), hi.max(p)),
        )
    }

    /// The total surface area.
    pub fn area(&self) -> f64 {
        (0..self.num_faces())
            .map(|f| self.face_area(FaceId(f as u32)))
            .sum()
    }
}

/// Iterator over the outgoing half-edges of a vertex; see [`Mesh::outgoing`].
pub struct Outgoing<'a> {
    mesh: &'a Mesh,
    start: Option<HalfedgeId>,
    current: Option<HalfedgeId>,
}

impl Iterator for Outgoing<'_> {
    type Item = HalfedgeId;

    fn next(&mut self) -> Option<HalfedgeId> {
        let h = self.current?;
        // Rotate to the next face of the fan: the opposite of h points back to the vertex,
        // and its next leaves the vertex again.
        self.current = self
            .mesh
            .opposite(h)
            .map(|o| self.mesh.next(o))
            .filter(|&n| Some(n) != self.start);
        Some(h)
    }
}

/// Whether a triangle's corners are collinear: its doubled area, computed in f64 from the
/// f32 corners, is within rounding of zero against its longest edge.
pub fn is_collinear([a, b, c]: [Vec3; 3]) -> bool {
    let (a, b, c) = (a.as_dvec3(), b.as_dvec3(), c.as_dvec3());
    let (u, v) = (b - a, c - a);
    let longest = u
        .length_squared()
        .max(v.length_squared())
        .max((c - b).length_squared());
    u.cross(v).length() <= 1e-12 * longest
}
