//! Loop subdivision (Loop 1987) with boundary rules.
//!
//! Each triangle is split into four at its edge midpoints. New ("odd") vertices on an
//! interior edge `ab` with opposite corners `c`, `d` go to `3/8 (a + b) + 1/8 (c + d)`; on a
//! boundary edge to its midpoint. Old ("even") interior vertices of valence `n` move to
//! `(1 − nβ) v + β Σ neighbours` with Warren's weight `β = 3/(8n)` for `n > 3` and
//! `β = 3/16` for `n ≤ 3` (a simpler rational stand-in for Loop's original
//! `β = (5/8 − (3/8 + 1/4 cos(2π/n))²)/n`, with the same C² limit at valence 6); even
//! boundary vertices to `3/4 v + 1/8 (u + w)` with their two boundary neighbours, so
//! boundaries converge to cubic B-splines of their own. Creases are not handled.

use crate::error::{Error, Result};
use crate::ids::{HalfedgeId, NONE, VertexId};
use crate::mesh::Mesh;
use glam::{Vec2, Vec3};

/// One step of Loop subdivision of `mesh`, as a new mesh.
///
/// The result has four times the faces, `V + E` vertices, and the same genus, components
/// and boundary loops; open edges (also those the builder cut at non-manifold or
/// non-orientable places) stay open. Layout: vertex `v < V` is the moved old vertex `v`,
/// vertex `V + e` the new vertex of the `e`-th edge of [`Mesh::edges`]; faces
/// `4f .. 4f + 3` are the children of face `f` (corner `c`'s child at `4f + c`, the middle
/// one last). Corner UVs are interpolated linearly inside each face (a new corner takes
/// the mean of its edge's two corner UVs *in that face*), so UV seams survive. Children
/// keep their parent's `face_source`; old vertices keep their `vertex_source`, and a new
/// vertex takes that of its edge's first endpoint (origin of the edge's half-edge in
/// [`Mesh::edges`]) since it has no source of its own.
///
/// Fails with [`Error::Precondition`] when the result would not fit 32-bit ids.
pub fn loop_subdivide(mesh: &Mesh) -> Result<Mesh> {
    let (nv, nf) = (mesh.num_vertices(), mesh.num_faces());
    let ne = mesh.num_edges();
    if (nv + ne) as u64 >= NONE as u64 || 12 * nf as u64 >= NONE as u64 {
        return Err(Error::Precondition(format!(
            "loop_subdivide: {nf} faces would give more elements than 32-bit ids hold"
        )));
    }
    // Edge numbering: both half-edges of an edge share the odd vertex.
    let (mut positions, vertex_source, odd_of, edge_halfedges) = odd_vertices(mesh);
    even_vertices(mesh, &mut positions[..nv]);
    let children = children(mesh, &odd_of);

    // Fan starts: an old vertex starts in the child of its old start's face (whose
    // previous half-edge is open exactly when the old one was); a new vertex starts at
    // half-edge 1 of child c of its edge's half-edge 3f + c, whose previous half-edge is
    // that edge's first half: open exactly when the edge is.
    let mut vertex_halfedge = Vec::with_capacity(nv + ne);
    vertex_halfedge.extend(
        mesh.vertex_halfedge
            .iter()
            .map(|&h| if h == NONE { NONE } else { first_half(h) }),
    );
    vertex_halfedge.extend(
        edge_halfedges
            .iter()
            .map(|h| 3 * (4 * (h.0 / 3) + h.0 % 3) + 1),
    );

    Ok(Mesh {
        positions,
        triangles: children.triangles,
        opposite: children.opposite,
        vertex_halfedge,
        corner_uvs: children.corner_uvs,
        face_source: children.face_source,
        vertex_source,
        coordinate_origin: mesh.coordinate_origin,
    })
}

/// Children of face f with corners a, b, c and edge vertices m0 (ab), m1 (bc), m2 (ca):
/// [a, m0, m2], [b, m1, m0], [c, m2, m1], [m0, m1, m2]. The first half of parent edge c
/// is half-edge 0 of child c, its second half is half-edge 2 of child c + 1; the inner
/// edges pair child c's half-edge 1 with the middle child's half-edge (c + 2) % 3.
fn first_half(h: u32) -> u32 {
    3 * (4 * (h / 3) + h % 3)
}

/// See [`first_half`].
fn second_half(h: u32) -> u32 {
    3 * (4 * (h / 3) + (h % 3 + 1) % 3) + 2
}

/// Positions with room for the old vertices (set by [`even_vertices`]) followed by one odd
/// vertex per edge, the vertex sources likewise, the odd vertex of every half-edge, and
/// the half-edge of each edge in numbering order.
fn odd_vertices(mesh: &Mesh) -> (Vec<Vec3>, Vec<u32>, Vec<u32>, Vec<HalfedgeId>) {
    let (nv, ne) = (mesh.num_vertices(), mesh.num_edges());
    let p = |v: VertexId| mesh.positions[v.idx()];
    let mut odd_of = vec![NONE; mesh.num_halfedges()];
    let mut positions = Vec::with_capacity(nv + ne);
    positions.resize(nv, Vec3::ZERO);
    let mut vertex_source = mesh.vertex_source.clone();
    let mut edge_halfedges = Vec::with_capacity(ne);
    for h in mesh.edges() {
        let id = (nv + edge_halfedges.len()) as u32;
        edge_halfedges.push(h);
        odd_of[h.idx()] = id;
        let (a, b) = (p(mesh.origin(h)), p(mesh.dest(h)));
        let odd = match mesh.opposite(h) {
            Some(o) => {
                odd_of[o.idx()] = id;
                let c = p(mesh.origin(mesh.prev(h)));
                let d = p(mesh.origin(mesh.prev(o)));
                (a + b) * 0.375 + (c + d) * 0.125
            }
            None => (a + b) * 0.5,
        };
        positions.push(odd);
        vertex_source.push(mesh.vertex_source[mesh.origin(h).idx()]);
    }
    (positions, vertex_source, odd_of, edge_halfedges)
}

/// The old vertices' new positions: neighbour sums over outgoing half-edges (interior:
/// each neighbour once), and over boundary edges (boundary: the two boundary neighbours).
fn even_vertices(mesh: &Mesh, out: &mut [Vec3]) {
    let (nv, nh) = (mesh.num_vertices(), mesh.num_halfedges());
    let pos = &mesh.positions;
    let mut ring_sum = vec![Vec3::ZERO; nv];
    let mut valence = vec![0u32; nv];
    let mut boundary_sum = vec![Vec3::ZERO; nv];
    for h in (0..nh as u32).map(HalfedgeId) {
        let (a, b) = (mesh.origin(h), mesh.dest(h));
        ring_sum[a.idx()] += pos[b.idx()];
        valence[a.idx()] += 1;
        if mesh.is_boundary_halfedge(h) {
            boundary_sum[a.idx()] += pos[b.idx()];
            boundary_sum[b.idx()] += pos[a.idx()];
        }
    }
    for v in 0..nv {
        out[v] = if mesh.is_boundary_vertex(VertexId(v as u32)) {
            pos[v] * 0.75 + boundary_sum[v] * 0.125
        } else {
            let n = valence[v] as f32;
            let beta = if valence[v] > 3 {
                3.0 / (8.0 * n)
            } else {
                3.0 / 16.0
            };
            pos[v] * (1.0 - n * beta) + ring_sum[v] * beta
        };
    }
}

/// The four children of every face, with their opposites, corner uvs and sources.
struct Children {
    triangles: Vec<[u32; 3]>,
    opposite: Vec<u32>,
    corner_uvs: Option<Vec<Vec2>>,
    face_source: Vec<u32>,
}

/// Splits every face into four (see [`first_half`] for the numbering).
fn children(mesh: &Mesh, odd_of: &[u32]) -> Children {
    let nf = mesh.num_faces();
    let mut out = Children {
        triangles: Vec::with_capacity(4 * nf),
        opposite: vec![NONE; 12 * nf],
        corner_uvs: mesh
            .corner_uvs
            .as_ref()
            .map(|_| Vec::with_capacity(12 * nf)),
        face_source: Vec::with_capacity(4 * nf),
    };
    for f in 0..nf {
        let [a, b, c] = mesh.triangles[f];
        let h = [0, 1, 2].map(|k| (3 * f + k) as u32);
        let [m0, m1, m2] = h.map(|h| odd_of[h as usize]);
        out.triangles
            .extend([[a, m0, m2], [b, m1, m0], [c, m2, m1], [m0, m1, m2]]);
        out.face_source.extend([mesh.face_source[f]; 4]);
        for k in 0..3 {
            if let Some(o) = mesh.opposite(HalfedgeId(h[k])) {
                out.opposite[first_half(h[k]) as usize] = second_half(o.0);
                out.opposite[second_half(h[k]) as usize] = first_half(o.0);
            }
            let inner = 3 * (4 * f + k) + 1;
            let middle = 3 * (4 * f + 3) + (k + 2) % 3;
            out.opposite[inner] = middle as u32;
            out.opposite[middle] = inner as u32;
        }
        if let (Some(out), Some(uvs)) = (out.corner_uvs.as_mut(), mesh.corner_uvs.as_ref()) {
            let [ua, ub, uc]: [Vec2; 3] = [uvs[3 * f], uvs[3 * f + 1], uvs[3 * f + 2]];
            let (u0, u1, u2) = ((ua + ub) * 0.5, (ub + uc) * 0.5, (uc + ua) * 0.5);
            out.extend([ua, u0, u2, ub, u1, u0, uc, u2, u1, u0, u1, u2]);
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::ids::FaceId;
    use crate::shapes;

    #[test]
    fn tetrahedron_by_hand() {
        // Regular tetrahedron: valence 3, β = 3/16, so an even vertex moves to
        // (1 − 9/16) v + 3/16 Σ = 7/16 v + 3/16 (−v) = 1/4 v (the centroid is 0).
        let s = 1.0 / 3f32.sqrt();
        let positions = vec![
            Vec3::new(s, s, s),
            Vec3::new(s, -s, -s),
            Vec3::new(-s, s, -s),
            Vec3::new(-s, -s, s),
        ];
        let tris = [[0, 1, 2], [0, 3, 1], [0, 2, 3], [1, 3, 2]];
        let mesh = Mesh::from_triangles(positions.clone(), &tris).unwrap().0;
        let sub = loop_subdivide(&mesh).unwrap();
        sub.validate().unwrap();
        assert_eq!(sub.num_faces(), 16);
        assert_eq!(sub.num_vertices(), 10);
        for v in 0..4 {
            assert!((sub.positions()[v] - positions[v] * 0.25).length() < 1e-6);
        }
        // Odd vertex of edge (0, 1): 3/8 (p0 + p1) + 1/8 (p2 + p3) = 1/4 (p0 + p1).
        let e = mesh.edges().position(|h| {
            let (a, b) = (mesh.origin(h).0, mesh.dest(h).0);
            a.min(b) == 0 && a.max(b) == 1
        });
        let odd = sub.positions()[4 + e.unwrap()];
        assert!((odd - (positions[0] + positions[1]) * 0.25).length() < 1e-6);
        assert_eq!(sub.genus(), Some(0));
    }

    #[test]
    fn grid_boundary_rules() {
        // A flat grid stays flat; boundary vertices move along the boundary only.
        let mesh = Mesh::from_soup(&shapes::grid(3, 3)).unwrap().0;
        let sub = loop_subdivide(&mesh).unwrap();
        sub.validate().unwrap();
        assert_eq!(sub.num_faces(), 4 * mesh.num_faces());
        assert_eq!(sub.boundary_loops().len(), 1);
        assert_eq!(sub.boundary_loops()[0].len(), 24);
        assert!(sub.positions().iter().all(|p| p.z == 0.0));
        // Corner (0, 0): boundary neighbours (1/3, 0) and (0, 1/3): 1/8 of each.
        let c = sub.positions()[0];
        assert!((c - Vec3::new(1.0 / 24.0, 1.0 / 24.0, 0.0)).length() < 1e-6);
        // The middle child of face 0 has the mid-edge uvs of face 0's corners.
        let (uv0, uv1) = (mesh.corner_uvs().unwrap(), sub.corner_uvs().unwrap());
        for k in 0..3 {
            let mid = (uv0[k] + uv0[(k + 1) % 3]) * 0.5;
            assert_eq!(uv1[sub.halfedge(FaceId(3), k).idx()], mid);
        }
    }

    #[test]
    fn torus_keeps_genus_and_uv_seams() {
        let mesh = Mesh::from_soup(&shapes::torus(10, 6, 1.0, 0.3)).unwrap().0;
        let sub = loop_subdivide(&loop_subdivide(&mesh).unwrap()).unwrap();
        sub.validate().unwrap();
        assert_eq!(sub.num_faces(), 16 * mesh.num_faces());
        assert_eq!(sub.genus(), Some(1));
        assert!(sub.boundary_loops().is_empty());
        // Face 0 of the torus has uvs in [0, 0.2]: its grandchildren stay inside it.
        let uvs = sub.corner_uvs().unwrap();
        for f in 0..16 {
            for c in 0..3 {
                let uv = uvs[sub.halfedge(FaceId(f), c).idx()];
                assert!(uv.x <= 0.1 + 1e-6 && uv.y <= 1.0 / 6.0 + 1e-6, "{uv}");
            }
        }
    }
}
