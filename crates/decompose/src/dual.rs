//! The dual graph (ALGORITHM.md §1): one node per face, one arc per interior edge, with the
//! geodesic and angular distances that make up an arc's length.
//!
//! [`DualMesh`] holds the per-arc geometry of the whole mesh, computed once; [`DualGraph`]
//! is the weighted CSR graph of any subset of its faces (the whole mesh, or a patch of the
//! hierarchy), normalised by that subset's own averages, built without copying the mesh.

use crate::graph::CsrGraph;
use crate::params::{GeodesicMode, Params};
use glam::Vec3;
use halfedge::{HalfedgeId, Mesh};

/// Per-face and per-arc geometry of a mesh's dual graph, in mesh face ids.
///
/// Lengths and areas are measured in a frame where the mesh's bounding box is centred on
/// the origin with a unit diagonal. The decomposition only ever compares them with each
/// other (every distance is divided by its average, every area by a total), so the result
/// is the same at any scale, and f32 keeps its full precision for a model drawn in
/// nanometres or in light years alike, where squared lengths would underflow or overflow.
#[derive(Clone, Debug)]
pub struct DualMesh {
    /// Face centroids (in the unit frame).
    pub centroids: Vec<Vec3>,
    /// Unit face normals (zero for zero-area faces).
    pub normals: Vec<Vec3>,
    /// Face areas (in the unit frame).
    pub areas: Vec<f32>,
    /// CSR row starts over faces.
    pub offsets: Vec<u32>,
    /// The face across each stored arc (each interior edge is stored from both sides).
    pub targets: Vec<u32>,
    /// Geodesic length of each stored arc.
    pub geod: Vec<f32>,
    /// Angular distance η·(1 − cos α) of each stored arc.
    pub ang: Vec<f32>,
    /// Dihedral angle α of each stored arc, in radians.
    pub dihedral: Vec<f32>,
    /// Length of the mesh edge each stored arc crosses.
    pub edge_length: Vec<f32>,
}

impl DualMesh {
    /// Computes the dual geometry of `mesh` with `params.eta_convex` and `params.geodesic`.
    pub fn new(mesh: &Mesh, params: &Params) -> Self {
        let nf = mesh.num_faces();
        let positions = unit_frame(mesh.positions(), mesh.triangles());
        let corners = |f: usize| mesh.triangles()[f].map(|v| positions[v as usize]);
        let centroids: Vec<Vec3> = (0..nf)
            .map(|f| {
                let [a, b, c] = corners(f);
                (a + b + c) / 3.0
            })
            .collect();
        let area_vectors: Vec<Vec3> = (0..nf)
            .map(|f| {
                let [a, b, c] = corners(f);
                (b - a).cross(c - a)
            })
            .collect();
        let normals: Vec<Vec3> = area_vectors.iter().map(|n| n.normalize_or_zero()).collect();
        let areas: Vec<f32> = area_vectors.iter().map(|n| 0.5 * n.length()).collect();
        let mut offsets = Vec::with_capacity(nf + 1);
        offsets.push(0u32);
        let cap = mesh.num_halfedges();
        let (mut targets, mut geod, mut ang, mut dihedral, mut edge_length) = (
            Vec::with_capacity(cap),
            Vec::with_capacity(cap),
            Vec::with_capacity(cap),
            Vec::with_capacity(cap),
            Vec::with_capacity(cap),
        );
        for f in 0..nf {
            for c in 0..3 {
                let h = HalfedgeId::new(3 * f + c);
                let Some(o) = mesh.opposite(h) else { continue };
                let g = mesh.face(o).idx();
                let (ci, cj) = (centroids[f], centroids[g]);
                let (ni, nj) = (normals[f], normals[g]);
                let p0 = positions[mesh.origin(h).idx()];
                let p1 = positions[mesh.dest(h).idx()];
                targets.push(g as u32);
                geod.push(match params.geodesic {
                    GeodesicMode::Unfolded => unfolded_distance(p0, p1, ci, cj),
                    GeodesicMode::EdgeMidpoint => {
                        let m = (p0 + p1) * 0.5;
                        ci.distance(m) + m.distance(cj)
                    }
                });
                let cos = ni.dot(nj).clamp(-1.0, 1.0);
                // A zero-area face has no normal, so it carries no crease information.
                let degenerate = ni == Vec3::ZERO || nj == Vec3::ZERO;
                let concave = (cj - ci).dot(ni) > 0.0;
                let eta = if concave { 1.0 } else { params.eta_convex };
                ang.push(if degenerate { 0.0 } else { eta * (1.0 - cos) });
                dihedral.push(if degenerate { 0.0 } else { cos.acos() });
                edge_length.push(p0.distance(p1));
            }
            offsets.push(targets.len() as u32);
        }
        DualMesh {
            centroids,
            normals,
            areas,
            offsets,
            targets,
            geod,
            ang,
            dihedral,
            edge_length,
        }
    }

    /// Number of faces.
    pub fn num_faces(&self) -> usize {
        self.centroids.len()
    }

    /// The stored-arc range of face `f`.
    #[inline]
    pub fn arcs(&self, f: usize) -> std::ops::Range<usize> {
        self.offsets[f] as usize..self.offsets[f + 1] as usize
    }
}

/// `positions` moved and scaled (in f64) so that the bounding box of the corners of
/// `triangles` is centred on the origin with a unit diagonal (a stray vertex no face uses
/// does not shrink the surface); unchanged in scale when the corners all coincide.
fn unit_frame(positions: &[Vec3], triangles: &[[u32; 3]]) -> Vec<Vec3> {
    let Some(first) = triangles.first() else {
        return positions.to_vec();
    };
    let first = positions[first[0] as usize];
    let (lo, hi) = triangles
        .iter()
        .flatten()
        .map(|&v| positions[v as usize])
        .fold((first, first), |(lo, hi), p| (lo.min(p), hi.max(p)));
    let (lo, hi) = (lo.as_dvec3(), hi.as_dvec3());
    let centre = (lo + hi) * 0.5;
    let diagonal = (hi - lo).length();
    let scale = if diagonal > 0.0 { 1.0 / diagonal } else { 1.0 };
    positions
        .iter()
        .map(|p| ((p.as_dvec3() - centre) * scale).as_vec3())
        .collect()
}

/// Length of the shortest path from `ci` to `cj` over the two triangles sharing the edge
/// `p0 p1`: the straight line once `cj`'s triangle is unfolded into `ci`'s plane.
fn unfolded_distance(p0: Vec3, p1: Vec3, ci: Vec3, cj: Vec3) -> f32 {
    let e = p1 - p0;
    let len = e.length();
    if len <= f32::MIN_POSITIVE {
        return ci.distance(cj);
    }
    let dir = e / len;
    let (vi, vj) = (ci - p0, cj - p0);
    let (ti, tj) = (vi.dot(dir), vj.dot(dir));
    let (ai, aj) = ((vi - dir * ti).length(), (vj - dir * tj).length());
    ((ti - tj).powi(2) + (ai + aj).powi(2)).sqrt()
}

/// The weighted dual graph of a set of faces: node `i` is mesh face `faces[i]`.
#[derive(Clone, Debug)]
pub struct DualGraph {
    /// The mesh face of each node.
    pub faces: Vec<u32>,
    /// Arcs between faces of the set with W = δ·Geod/avg(Geod) + (1−δ)·Ang/avg(Ang).
    pub graph: CsrGraph,
    /// Angular distance of each stored arc (parallel to `graph.targets`).
    pub ang: Vec<f32>,
    /// Dihedral angle of each stored arc.
    pub dihedral: Vec<f32>,
    /// Length of the mesh edge each stored arc crosses.
    pub edge_length: Vec<f32>,
    /// Geodesic length of each stored arc.
    pub geod: Vec<f32>,
    /// Mean geodesic length over the arcs.
    pub avg_geod: f32,
    /// Mean angular distance over the arcs (0 for a flat patch).
    pub avg_ang: f32,
}

/// Arcs shorter than this (in units of the mean arc) are lengthened to it, so that
/// distinct faces are never at distance zero and fuzzy probabilities stay finite.
const MIN_WEIGHT: f32 = 1e-6;

impl DualGraph {
    /// Builds the graph of `faces` (mesh face ids, each once). `local` is a scratch map of
    /// length `dual.num_faces()` that must hold `u32::MAX` everywhere and is left so.
    pub fn of_faces(dual: &DualMesh, faces: &[u32], local: &mut [u32], params: &Params) -> Self {
        for (i, &f) in faces.iter().enumerate() {
            local[f as usize] = i as u32;
        }
        let mut offsets = Vec::with_capacity(faces.len() + 1);
        offsets.push(0u32);
        let mut targets = Vec::with_capacity(faces.len() * 3);
        let (mut geod, mut ang, mut dihedral, mut edge_length) =
            (Vec::new(), Vec::new(), Vec::new(), Vec::new());
        let (mut sum_geod, mut sum_ang) = (0f64, 0f64);
        for &f in faces {
            for a in dual.arcs(f as usize) {
                let t = local[dual.targets[a] as usize];
                if t == u32::MAX {
                    continue;
                }
                targets.push(t);
                geod.push(dual.geod[a]);
                ang.push(dual.ang[a]);
                dihedral.push(dual.dihedral[a]);
                edge_length.push(dual.edge_length[a]);
                sum_geod += dual.geod[a] as f64;
                sum_ang += dual.ang[a] as f64;
            }
            offsets.push(targets.len() as u32);
        }
        for &f in faces {
            local[f as usize] = u32::MAX;
        }
        let m = targets.len().max(1) as f64;
        let (avg_geod, avg_ang) = ((sum_geod / m) as f32, (sum_ang / m) as f32);
        let delta = params.delta;
        let weights = geod
            .iter()
            .zip(&ang)
            .map(|(&g, &a)| {
                let gterm = if avg_geod > 0.0 { g / avg_geod } else { 1.0 };
                let w = if avg_ang > 0.0 {
                    delta * gterm + (1.0 - delta) * a / avg_ang
                } else {
                    gterm
                };
                w.max(MIN_WEIGHT)
            })
            .collect();
        DualGraph {
            faces: faces.to_vec(),
            graph: CsrGraph {
                offsets,
                targets,
                weights,
            },
            ang,
            dihedral,
            edge_length,
            geod,
            avg_geod,
            avg_ang,
        }
    }

    /// The graph of every face of the mesh.
    pub fn whole(dual: &DualMesh, params: &Params) -> Self {
        let faces: Vec<u32> = (0..dual.num_faces() as u32).collect();
        let mut local = vec![u32::MAX; dual.num_faces()];
        Self::of_faces(dual, &faces, &mut local, params)
    }

    /// Number of nodes (faces).
    pub fn len(&self) -> usize {
        self.faces.len()
    }

    /// Whether the graph has no node.
    pub fn is_empty(&self) -> bool {
        self.faces.is_empty()
    }

    /// Min-cut capacity of each stored arc: 1 / (1 + Ang / avg(Ang)), so cuts prefer
    /// concave creases; 1 everywhere on a flat patch.
    pub fn capacity(&self, arc: usize) -> f64 {
        if self.avg_ang > 0.0 {
            1.0 / (1.0 + (self.ang[arc] / self.avg_ang) as f64)
        } else {
            1.0
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use halfedge::{FaceId, shapes};

    #[test]
    fn unfolding_two_right_triangles_gives_the_straight_line() {
        // Edge along x from (0,0,0) to (1,0,0); one centroid above in the xy plane, one
        // folded up at 90° in the xz plane. Unfolded, they are (1/3, 1/3) and (2/3, −1/3).
        let d = unfolded_distance(
            Vec3::ZERO,
            Vec3::X,
            Vec3::new(1.0 / 3.0, 1.0 / 3.0, 0.0),
            Vec3::new(2.0 / 3.0, 0.0, 1.0 / 3.0),
        );
        let expected = ((1.0f32 / 3.0).powi(2) + (2.0f32 / 3.0).powi(2)).sqrt();
        assert!((d - expected).abs() < 1e-6, "{d} vs {expected}");
    }

    #[test]
    fn cube_arcs_are_convex_and_flat_arcs_cost_nothing() {
        let (mesh, _) = Mesh::from_soup(&shapes::cube()).expect("cube");
        let params = Params::default();
        let dual = DualMesh::new(&mesh, &params);
        assert_eq!(dual.targets.len(), 36);
        let creases = dual.ang.iter().filter(|&&a| a > 1e-6).count();
        // 12 cube edges seen from both sides, each convex: η_convex · (1 − cos 90°).
        assert_eq!(creases, 24);
        for &a in dual.ang.iter().filter(|&&a| a > 1e-6) {
            assert!((a - params.eta_convex).abs() < 1e-5);
        }
        let g = DualGraph::whole(&dual, &params);
        assert_eq!(g.graph.num_nodes(), 12);
        assert!(g.graph.weights.iter().all(|w| *w > 0.0 && w.is_finite()));
    }

    #[test]
    fn concave_crease_is_full_weight() {
        // Two triangles forming a valley: both normals +z-ish, bending upward.
        let positions = vec![
            Vec3::new(0.0, 0.0, 0.0),
            Vec3::new(0.0, 1.0, 0.0),
            Vec3::new(-1.0, 0.5, 1.0),
            Vec3::new(1.0, 0.5, 1.0),
        ];
        let (mesh, _) = Mesh::from_triangles(positions, &[[0, 1, 2], [1, 0, 3]]).expect("builds");
        let params = Params::default();
        let dual = DualMesh::new(&mesh, &params);
        let cos = dual.normals[0].dot(dual.normals[1]);
        assert!(
            mesh.is_concave(mesh.halfedge(FaceId(0), 0))
                .expect("interior")
        );
        assert!((dual.ang[0] - (1.0 - cos)).abs() < 1e-6);
    }

    #[test]
    fn subset_graph_keeps_only_inner_arcs() {
        let (mesh, _) = Mesh::from_soup(&shapes::grid(4, 4)).expect("grid");
        let params = Params::default();
        let dual = DualMesh::new(&mesh, &params);
        let mut local = vec![u32::MAX; dual.num_faces()];
        let g = DualGraph::of_faces(&dual, &[0, 1, 2], &mut local, &params);
        assert!(local.iter().all(|&l| l == u32::MAX));
        assert_eq!(g.graph.num_nodes(), 3);
        for u in 0..3 {
            for (v, _) in g.graph.neighbours(u) {
                assert!(v < 3);
            }
        }
        // Flat grid: no angular term, capacities all 1.
        assert_eq!(g.avg_ang, 0.0);
        assert_eq!(g.capacity(0), 1.0);
    }
}
