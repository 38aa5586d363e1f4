//! Filling holes (boundary loops): a fan around the loop's centroid, or Liepa's minimal
//! triangulation.
//!
//! A hole is addressed by any one of its boundary half-edges (a half-edge with no
//! opposite, e.g. an element of [`Mesh::boundary_loops`]): unlike an index into that list,
//! it names the same hole before and after other holes are filled, because filling keeps
//! the ids of every existing vertex, face and half-edge and only appends new ones.
//!
//! The loop's half-edges belong to faces, so the new faces use each loop edge in the
//! opposite direction and are oriented like the mesh. Every loop vertex becomes interior
//! (a manifold vertex lies on one loop, once), so the result is valid and has exactly one
//! boundary loop fewer.

use crate::error::{Error, Result};
use crate::ids::{HalfedgeId, NONE, VertexId};
use crate::mesh::Mesh;
use glam::{Vec2, Vec3};
use std::collections::HashSet;

/// Loops longer than this are filled by [`fill_hole_fan`] instead of the O(n³)
/// triangulation of [`fill_hole_minimal`] (500 vertices: about 2·10⁷ weight evaluations,
/// a fraction of a second).
pub const MINIMAL_MAX_LOOP: usize = 500;

/// Fills the hole of boundary half-edge `hole` with a fan: a new vertex at the centroid of
/// the loop's vertices, joined to every loop edge by a triangle (the seed program's
/// method).
///
/// The new vertex is the last vertex; the new faces are appended in loop order. Corner UVs,
/// where present, give each loop vertex the uv it has in the face of its outgoing loop
/// edge, and the centre the mean of those. Fails with [`Error::Precondition`] when `hole`
/// is out of range or not on the boundary.
pub fn fill_hole_fan(mesh: &Mesh, hole: HalfedgeId) -> Result<Mesh> {
    let ring = hole_loop(mesh, hole)?;
    Ok(fan(mesh, &ring))
}

/// Fills the hole of boundary half-edge `hole` with the triangulation of its loop vertices
/// (no new vertex) that minimises, lexicographically, the largest dihedral angle between
/// neighbouring faces (new–new and new–old) and then the total area (Liepa 2003, the
/// O(n³) dynamic programme over the loop's vertices, as in pmp-library's `HoleFilling`).
///
/// Triangulations that would repeat an edge the mesh already has are excluded; when no
/// triangulation is left (e.g. a loop of two edges), or the loop has more than
/// [`MINIMAL_MAX_LOOP`] vertices, the hole is filled by [`fill_hole_fan`] instead. UVs as
/// there. Fails with [`Error::Precondition`] when `hole` is out of range or not on the
/// boundary.
pub fn fill_hole_minimal(mesh: &Mesh, hole: HalfedgeId) -> Result<Mesh> {
    let ring = hole_loop(mesh, hole)?;
    if ring.len() > MINIMAL_MAX_LOOP || ring.len() < 3 {
        return Ok(fan(mesh, &ring));
    }
    match minimal_triangles(mesh, &ring) {
        Some(tris) => Ok(append(mesh, &ring, &tris, None)),
        None => Ok(fan(mesh, &ring)),
    }
}

/// The loop through boundary half-edge `hole`, checked.
fn hole_loop(mesh: &Mesh, hole: HalfedgeId) -> Result<Vec<HalfedgeId>> {
    if hole.idx() >= mesh.num_halfedges() {
        return Err(Error::Precondition(format!(
            "halfedge {hole} is out of range ({} half-edges)",
            mesh.num_halfedges()
        )));
    }
    if !mesh.is_boundary_halfedge(hole) {
        return Err(Error::Precondition(format!(
            "halfedge {hole} is not on a hole: it has an opposite half-edge"
        )));
    }
    let mut ring = vec![hole];
    let mut h = mesh.next_boundary(hole);
    while h != hole {
        // A valid mesh closes every loop; the bound only keeps a broken one from spinning.
        if ring.len() > mesh.num_halfedges() {
            return Err(Error::InvalidMesh(format!(
                "the boundary loop through halfedge {hole} does not close"
            )));
        }
        ring.push(h);
        h = mesh.next_boundary(h);
    }
    Ok(ring)
}

/// The fan around a new centre vertex.
fn fan(mesh: &Mesh, ring: &[HalfedgeId]) -> Mesh {
    let n = ring.len() as u32;
    let centre = mesh.num_vertices() as u32;
    // Loop position i stands for origin(ring[i]); the centre for position n.
    let tris: Vec<[u32; 3]> = (0..n).map(|i| [(i + 1) % n, i, n]).collect();
    let c = ring
        .iter()
        .map(|&h| mesh.positions[mesh.origin(h).idx()])
        .sum::<Vec3>()
        / n as f32;
    append(mesh, ring, &tris, Some((centre, c)))
}

/// The mesh with `tris` appended. Triangle corners are positions in `ring` (`i` stands for
/// `origin(ring[i])`), or `ring.len()` for the new centre vertex when there is one.
/// Opposites are paired among the new faces and with the loop's half-edges; existing
/// vertices keep their fan starts, which stay valid because they become interior.
fn append(
    mesh: &Mesh,
    ring: &[HalfedgeId],
    tris: &[[u32; 3]],
    centre: Option<(u32, Vec3)>,
) -> Mesh {
    let n = ring.len();
    let vertex_of = |i: u32| -> u32 {
        match centre {
            Some((c, _)) if i as usize == n => c,
            _ => mesh.origin(ring[i as usize]).0,
        }
    };
    let mut out = mesh.clone();
    let f0 = mesh.num_faces();
    if let Some((_, p)) = centre {
        out.positions.push(p);
        // The centre has no source vertex; it borrows the first loop vertex's.
        out.vertex_source
            .push(mesh.vertex_source[mesh.origin(ring[0]).idx()]);
        // Corner 2 of the first fan face leaves the centre.
        out.vertex_halfedge.push((3 * f0 + 2) as u32);
    }
    // Pair each new half-edge with its reverse: a loop edge (i + 1 → i) with ring[i], an
    // inner edge with the other new face using it.
    let mut inner: std::collections::HashMap<(u32, u32), u32> = Default::default();
    for (t, tri) in tris.iter().enumerate() {
        let f = f0 + t;
        out.triangles.push(tri.map(vertex_of));
        out.opposite.extend([NONE; 3]);
        out.face_source
            .push(mesh.face_source.len() as u32 + t as u32);
        for c in 0..3 {
            let h = (3 * f + c) as u32;
            let (a, b) = (tri[c], tri[(c + 1) % 3]);
            if b as usize != n && a as usize == (b as usize + 1) % n && (a as usize) < n {
                let g = ring[b as usize];
                out.opposite[h as usize] = g.0;
                out.opposite[g.idx()] = h;
            } else if let Some(g) = inner.remove(&(b, a)) {
                out.opposite[h as usize] = g;
                out.opposite[g as usize] = h;
            } else {
                inner.insert((a, b), h);
            }
        }
    }
    if let Some(uvs) = out.corner_uvs.as_mut() {
        let loop_uv: Vec<Vec2> = ring.iter().map(|&h| uvs[h.idx()]).collect();
        let mean = loop_uv.iter().sum::<Vec2>() / n as f32;
        for tri in tris {
            uvs.extend(tri.map(|i| loop_uv.get(i as usize).copied().unwrap_or(mean)));
        }
    }
    out
}

/// Weight of a (partial) triangulation: largest dihedral angle, then area.
#[derive(Clone, Copy, PartialEq, PartialOrd)]
struct Weight {
    angle: f32,
    area: f32,
}

impl Weight {
    const INFINITE: Weight = Weight {
        angle: f32::INFINITY,
        area: f32::INFINITY,
    };

    fn combine(self, other: Weight) -> Weight {
        Weight {
            angle: self.angle.max(other.angle),
            area: self.area + other.area,
        }
    }
}

/// Liepa's dynamic programme: the triangles (as loop positions, oriented like the mesh)
/// of the best triangulation, or `None` when every triangulation repeats an existing edge.
fn minimal_triangles(mesh: &Mesh, ring: &[HalfedgeId]) -> Option<Vec<[u32; 3]>> {
    let n = ring.len();
    let verts: Vec<VertexId> = ring.iter().map(|&h| mesh.origin(h)).collect();
    let p: Vec<Vec3> = verts.iter().map(|v| mesh.positions[v.idx()]).collect();
    let existing = edges_between(mesh, &verts);
    let exists = |i: usize, k: usize| {
        let (a, b) = (verts[i].0, verts[k].0);
        existing.contains(&(a.min(b), a.max(b)))
    };
    // Normal of the mesh face outside loop edge i → i + 1 (that face holds ring[i]).
    let outside: Vec<Vec3> = ring
        .iter()
        .map(|&h| mesh.face_normal(mesh.face(h)))
        .collect();
    // New triangle (i, m, k) with i < m < k is oriented (i, k, m), so that it uses loop
    // edges in reverse.
    let normal = |i: usize, m: usize, k: usize| (p[k] - p[i]).cross(p[m] - p[i]);
    let angle = |a: Vec3, b: Vec3| {
        a.normalize_or_zero()
            .dot(b.normalize_or_zero())
            .clamp(-1.0, 1.0)
            .acos()
    };

    let mut weight = vec![Weight::INFINITE; n * n];
    let mut split = vec![u32::MAX; n * n];
    let at = |i: usize, k: usize| i * n + k;
    for i in 0..n - 1 {
        weight[at(i, i + 1)] = Weight {
            angle: 0.0,
            area: 0.0,
        };
    }
    for span in 2..n {
        for i in 0..n - span {
            let k = i + span;
            // Edge (i, k) is a diagonal unless it closes the loop.
            if !(i == 0 && k == n - 1) && exists(i, k) {
                continue;
            }
            let mut best = Weight::INFINITE;
            let mut best_m = u32::MAX;
            for m in i + 1..k {
                let (left, right) = (weight[at(i, m)], weight[at(m, k)]);
                if left.angle.is_infinite() || right.angle.is_infinite() {
                    continue;
                }
                let nrm = normal(i, m, k);
                // Neighbours across (i, m) and (m, k): the mesh face outside a loop edge,
                // or the triangle the sub-problem chose.
                let across = |a: usize, b: usize| -> Vec3 {
                    if b == a + 1 {
                        outside[a]
                    } else {
                        let s = split[at(a, b)] as usize;
                        normal(a, s, b)
                    }
                };
                let mut worst = angle(nrm, across(i, m)).max(angle(nrm, across(m, k)));
                if i == 0 && k == n - 1 {
                    worst = worst.max(angle(nrm, outside[n - 1]));
                }
                let w = left.combine(right).combine(Weight {
                    angle: worst,
                    area: 0.5 * nrm.length(),
                });
                if w < best {
                    best = w;
                    best_m = m as u32;
                }
            }
            weight[at(i, k)] = best;
            split[at(i, k)] = best_m;
        }
    }
    if weight[at(0, n - 1)].angle.is_infinite() {
        return None;
    }
    Some(read_back(&split, n))
}

/// Edges the mesh already has between the loop vertices `verts`, as (smaller, larger)
/// pairs: a new triangle must not repeat one except along the loop itself.
fn edges_between(mesh: &Mesh, verts: &[VertexId]) -> HashSet<(u32, u32)> {
    let on_loop: HashSet<u32> = verts.iter().map(|v| v.0).collect();
    let mut existing = HashSet::new();
    for &v in verts {
        for h in mesh.outgoing(v) {
            let w = mesh.dest(h).0;
            if on_loop.contains(&w) {
                existing.insert((v.0.min(w), v.0.max(w)));
            }
        }
        // The fan of a boundary vertex misses the edge of its incoming boundary half-edge;
        // that one is a loop edge, allowed anyway.
    }
    existing
}

/// The triangles of the programme's choice, from its table of best splits (`n × n`, the
/// split of span (i, k) at `i * n + k`), oriented `(i, k, m)`.
fn read_back(split: &[u32], n: usize) -> Vec<[u32; 3]> {
    let mut tris = Vec::with_capacity(n - 2);
    let mut stack = vec![(0usize, n - 1)];
    while let Some((i, k)) = stack.pop() {
        if k - i < 2 {
            continue;
        }
        let m = split[i * n + k] as usize;
        tris.push([i as u32, k as u32, m as u32]);
        stack.push((i, m));
        stack.push((m, k));
    }
    tris
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::ids::FaceId;
    use crate::shapes;

    /// An icosphere with the faces around vertex 0 removed: one pentagonal hole.
    fn sphere_with_hole() -> Mesh {
        let full = Mesh::from_soup(&shapes::icosphere(1)).unwrap().0;
        let tris: Vec<[u32; 3]> = full
            .triangles()
            .iter()
            .copied()
            .filter(|t| !t.contains(&0))
            .collect();
        Mesh::from_triangles(full.positions().to_vec(), &tris)
            .unwrap()
            .0
    }

    #[test]
    fn fan_closes_a_pentagon() {
        let mesh = sphere_with_hole();
        let loops = mesh.boundary_loops();
        assert_eq!(loops.len(), 1);
        assert_eq!(loops[0].len(), 5);
        let filled = fill_hole_fan(&mesh, loops[0][2]).unwrap();
        filled.validate().unwrap();
        assert!(filled.boundary_loops().is_empty());
        assert_eq!(filled.num_faces(), mesh.num_faces() + 5);
        assert_eq!(filled.num_vertices(), mesh.num_vertices() + 1);
        assert_eq!(filled.genus(), Some(0));
        // Outward: new face normals point away from the sphere's centre.
        for f in mesh.num_faces()..filled.num_faces() {
            let f = FaceId(f as u32);
            assert!(filled.face_normal(f).dot(filled.face_centroid(f)) > 0.0);
        }
    }

    #[test]
    fn minimal_closes_a_pentagon_with_three_triangles() {
        let mesh = sphere_with_hole();
        let filled = fill_hole_minimal(&mesh, mesh.boundary_loops()[0][0]).unwrap();
        filled.validate().unwrap();
        assert!(filled.boundary_loops().is_empty());
        assert_eq!(filled.num_faces(), mesh.num_faces() + 3);
        assert_eq!(filled.num_vertices(), mesh.num_vertices());
        for f in mesh.num_faces()..filled.num_faces() {
            let f = FaceId(f as u32);
            assert!(filled.face_normal(f).dot(filled.face_centroid(f)) > 0.0);
        }
    }

    #[test]
    fn minimal_prefers_the_flat_diagonal() {
        // A square hole in a flat grid: both diagonals are flat and equal in area, so any
        // answer is two flat triangles facing like the grid, with the grid's uvs.
        let mesh = Mesh::from_soup(&shapes::grid(3, 3)).unwrap().0;
        // Remove the centre cell.
        let tris: Vec<[u32; 3]> = mesh
            .triangles()
            .iter()
            .enumerate()
            .filter(|(f, _)| f / 2 != 4)
            .map(|(_, t)| *t)
            .collect();
        let holed = Mesh::from_triangles_with_uvs(
            mesh.positions().to_vec(),
            &tris,
            Some(
                mesh.corner_uvs()
                    .unwrap()
                    .chunks(3)
                    .enumerate()
                    .filter(|(f, _)| f / 2 != 4)
                    .flat_map(|(_, c)| c.to_vec())
                    .collect(),
            ),
        )
        .unwrap()
        .0;
        assert_eq!(holed.boundary_loops().len(), 2);
        let inner = holed
            .boundary_loops()
            .into_iter()
            .find(|l| l.len() == 4)
            .unwrap();
        let filled = fill_hole_minimal(&holed, inner[0]).unwrap();
        filled.validate().unwrap();
        assert_eq!(filled.boundary_loops().len(), 1);
        assert_eq!(filled.num_faces(), holed.num_faces() + 2);
        // Flat and facing +z like the grid; uvs equal positions at loop corners.
        let uvs = filled.corner_uvs().unwrap();
        for f in holed.num_faces()..filled.num_faces() {
            let f = FaceId(f as u32);
            assert!(filled.face_normal(f).z > 0.99);
            for (c, v) in filled.face_vertices(f).into_iter().enumerate() {
                let p = filled.positions()[v.idx()];
                assert!((uvs[filled.halfedge(f, c).idx()] - p.truncate()).length() < 1e-6);
            }
        }
    }

    #[test]
    fn minimal_continues_a_fold() {
        // A non-planar square hole 0, 1, 2, 3 whose surrounding faces lie in the planes of
        // triangles (0, 1, 2) and (0, 2, 3): filling along diagonal 0–2 continues both
        // planes (angle 0 with every old face, the fold only on the diagonal), while
        // diagonal 1–3 bends against all four old faces and folds more.
        let loop_pts = [
            Vec3::new(0.0, 0.0, 0.0),
            Vec3::new(1.0, 0.0, 0.6),
            Vec3::new(1.0, 1.0, 0.0),
            Vec3::new(0.0, 1.0, 0.2),
        ];
        let centre = loop_pts.iter().sum::<Vec3>() / 4.0;
        let mut positions = loop_pts.to_vec();
        let mut tris = Vec::new();
        for (a, b, plane) in [
            (0, 1, [0, 1, 2]),
            (1, 2, [0, 1, 2]),
            (2, 3, [0, 2, 3]),
            (3, 0, [0, 2, 3]),
        ] {
            let [p, q, r] = plane.map(|i| loop_pts[i]);
            let normal = (q - p).cross(r - p).normalize();
            let mid = (loop_pts[a] + loop_pts[b]) * 0.5;
            // Away from the hole, inside the plane.
            let mut away = mid - centre;
            away -= normal * away.dot(normal);
            positions.push(mid + away);
            tris.push([b as u32, a as u32, positions.len() as u32 - 1]);
        }
        // Corner faces join the four into an annulus (the builder orients them).
        for k in 0..4u32 {
            tris.push([k, 4 + (k + 3) % 4, 4 + k]);
        }
        let mesh = Mesh::from_triangles(positions, &tris).unwrap().0;
        let hole = mesh
            .boundary_loops()
            .into_iter()
            .find(|l| l.len() == 4)
            .unwrap();
        let filled = fill_hole_minimal(&mesh, hole[0]).unwrap();
        filled.validate().unwrap();
        assert!(filled.boundary_loops().len() == 1);
        let new: Vec<[u32; 3]> = filled.triangles()[8..].to_vec();
        assert_eq!(new.len(), 2);
        assert!(
            new.iter().all(|t| t.contains(&0) && t.contains(&2)),
            "{new:?}"
        );
    }

    #[test]
    fn rejects_interior_halfedge() {
        let mesh = Mesh::from_soup(&shapes::cube()).unwrap().0;
        let err = fill_hole_fan(&mesh, HalfedgeId(0)).unwrap_err();
        assert!(err.to_string().contains("halfedge 0"));
        assert!(fill_hole_minimal(&mesh, HalfedgeId(999)).is_err());
    }
}
