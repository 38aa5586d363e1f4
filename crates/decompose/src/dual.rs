//! The dual graph (`docs/algorithm.md` §1): one node per face, one arc per interior edge, with the
//! geodesic and angular distances that make up an arc's length, and *join arcs* between
//! pieces of the mesh that touch.
//!
//! # Thickness
//!
//! With `params.thickness_weight` τ above 0, [`DualMesh::new`] also measures each face's
//! shape diameter ([`crate::face_thickness`]) and stores, per arc, the change of its
//! logarithm between the two faces; [`DualGraph`] adds it to the arc's length as a third
//! term beside Katz–Tal's two, `τ·Thick/avg(Thick)`. A path from a limb into a thicker body
//! then crosses the ratio of their thicknesses once, where no crease may lie. The capacities
//! of the cuts keep to the crease. The default τ is 0, where nothing is measured: on the
//! development benchmark the term helped one fold and hurt the other (`docs/psb-dev.md`).
//!
//! [`DualMesh`] holds the per-arc geometry of the whole mesh, computed once; [`DualGraph`]
//! is the weighted CSR graph of any subset of its faces (the whole mesh, or a patch of the
//! hierarchy), normalised by that subset's own averages, built without copying the mesh.
//!
//! # Touching pieces
//!
//! Models are often built of pieces that touch without sharing edges: a spout pushed into a
//! teapot's body, legs modelled apart from a beetle's body, or pieces that share a vertex
//! only (the mesh builder splits such a vertex, so the pieces arrive as separate
//! components). Faces are neighbours only across shared edges, so each piece would be
//! decomposed on its own. [`DualMesh::new`] therefore joins the edge-connected pieces that
//! come within `join_gap` of each other (a fraction of the bounding box's diagonal): every
//! vertex of a piece within that distance of a face of another piece adds one arc from a
//! face around the vertex to that face. A join arc's geodesic length is the distance
//! between the two centroids (so it grows with the gap), it crosses a mesh edge as long as
//! the two faces' mean edge, and its crease (angular distance, dihedral angle, concavity)
//! comes from the two faces' normals as an edge arc's does. So an unwelded seam, where two
//! pieces continue one smooth surface, is as smooth as the surface, and neither the
//! distances nor the cuts ([`DualGraph::capacity`], [`crate::salience`]) see it; a piece
//! pushed into another meets it at the angle between their faces, a concave crease of their
//! union where it turns inwards. Pieces farther apart stay separate components.

use crate::crease;
use crate::graph::CsrGraph;
use crate::params::{GeodesicMode, Params};
use glam::Vec3;
use halfedge::{HalfedgeId, Mesh, VertexId};
use serde::Serialize;
use std::collections::HashMap;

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
    /// Unit face normals (zero for zero-area faces). Read by the tests only: the dihedral
    /// angles are computed from them when the dual mesh is made.
    #[cfg_attr(not(test), allow(dead_code))]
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
    /// Whether each stored arc bends concavely (its crease counts for the minima rule).
    pub concave: Vec<bool>,
    /// The change of thickness across each stored arc, `|ln t_f − ln t_g|` with `t` the two
    /// faces' shape diameters ([`crate::face_thickness`]): unit-free, 0 where the volume
    /// beneath keeps its thickness. Empty when `params.thickness_weight` is 0, which is the
    /// only case the thickness is not measured.
    pub thickness_step: Vec<f32>,
    /// The pieces and the joins between them.
    pub joins: JoinReport,
}

/// How `DualMesh::new` joined touching pieces into one object.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize)]
pub struct JoinReport {
    /// Edge-connected pieces of the mesh.
    pub pieces: usize,
    /// Connected components of the dual graph once touching pieces are joined.
    pub objects: usize,
    /// Join arcs added (each joins two faces, stored from both sides).
    pub arcs: usize,
    /// The largest gap joined, as a fraction of the bounding box's diagonal (`join_gap`).
    pub gap: f32,
    /// The same in the model's units.
    pub tolerance: f64,
}

impl DualMesh {
    /// Computes the dual geometry of `mesh` with `params.eta_convex` and `params.geodesic`,
    /// and joins pieces within `params.join_gap` of each other.
    pub fn new(mesh: &Mesh, params: &Params) -> Self {
        let (positions, diagonal) = unit_frame(mesh.positions(), mesh.triangles());
        let faces = FaceGeometry::of(mesh, &positions);
        let gap = params.join_gap;
        let (pieces, _, contacts) = pieces_and_contacts(mesh, &positions, gap);
        let arcs = Arcs::of(mesh, params, &positions, &faces, &contacts);
        let objects = if contacts.is_empty() {
            pieces
        } else {
            components(&arcs.offsets, &arcs.targets)
        };
        let thickness_step = if params.thickness_weight > 0.0 {
            thickness_steps(&crate::thickness::face_thickness(mesh), &arcs)
        } else {
            Vec::new()
        };
        DualMesh {
            centroids: faces.centroids,
            normals: faces.normals,
            areas: faces.areas,
            offsets: arcs.offsets,
            targets: arcs.targets,
            geod: arcs.geod,
            ang: arcs.ang,
            dihedral: arcs.dihedral,
            edge_length: arcs.edge_length,
            concave: arcs.concave,
            thickness_step,
            joins: JoinReport {
                pieces,
                objects,
                arcs: contacts.len(),
                gap,
                tolerance: gap as f64 * diagonal,
            },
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

/// `|ln t_f − ln t_g|` of every stored arc from face `f` to face `g`, for per-face
/// thicknesses `t` (positive where a ray met the inside; a value that is not is read as the
/// smallest positive thickness of the mesh, so the logarithm stays finite).
fn thickness_steps(thickness: &[f32], arcs: &Arcs) -> Vec<f32> {
    let floor = thickness
        .iter()
        .copied()
        .filter(|t| t.is_finite() && *t > 0.0)
        .fold(f32::INFINITY, f32::min);
    let floor = if floor.is_finite() { floor } else { 1.0 };
    let log: Vec<f32> = thickness
        .iter()
        .map(|&t| {
            if t.is_finite() && t > floor {
                t.ln()
            } else {
                floor.ln()
            }
        })
        .collect();
    let mut steps = Vec::with_capacity(arcs.targets.len());
    for f in 0..arcs.offsets.len() - 1 {
        for a in arcs.offsets[f] as usize..arcs.offsets[f + 1] as usize {
            steps.push((log[f] - log[arcs.targets[a] as usize]).abs());
        }
    }
    steps
}

/// The corners of face `f` at `positions`.
fn corners(mesh: &Mesh, positions: &[Vec3], f: usize) -> [Vec3; 3] {
    mesh.triangles()[f].map(|v| positions[v as usize])
}

/// Each face's centroid, unit normal and area, at `positions`.
struct FaceGeometry {
    centroids: Vec<Vec3>,
    /// Zero for a zero-area face.
    normals: Vec<Vec3>,
    areas: Vec<f32>,
}

impl FaceGeometry {
    /// The geometry of every face of `mesh` at `positions`.
    fn of(mesh: &Mesh, positions: &[Vec3]) -> FaceGeometry {
        let nf = mesh.num_faces();
        let centroids: Vec<Vec3> = (0..nf)
            .map(|f| {
                let [a, b, c] = corners(mesh, positions, f);
                (a + b + c) / 3.0
            })
            .collect();
        let area_vectors: Vec<Vec3> = (0..nf)
            .map(|f| {
                let [a, b, c] = corners(mesh, positions, f);
                (b - a).cross(c - a)
            })
            .collect();
        let normals: Vec<Vec3> = area_vectors.iter().map(|n| n.normalize_or_zero()).collect();
        let areas: Vec<f32> = area_vectors.iter().map(|n| 0.5 * n.length()).collect();
        FaceGeometry {
            centroids,
            normals,
            areas,
        }
    }
}

/// The stored arcs of a [`DualMesh`] in CSR order, as its fields of the same names.
struct Arcs {
    offsets: Vec<u32>,
    targets: Vec<u32>,
    geod: Vec<f32>,
    ang: Vec<f32>,
    dihedral: Vec<f32>,
    edge_length: Vec<f32>,
    concave: Vec<bool>,
}

impl Arcs {
    /// The arcs of every face: one across each interior edge, then one per contact.
    fn of(
        mesh: &Mesh,
        params: &Params,
        positions: &[Vec3],
        faces: &FaceGeometry,
        contacts: &[(u32, u32)],
    ) -> Arcs {
        let nf = mesh.num_faces();
        let mut extra: Vec<Vec<u32>> = vec![Vec::new(); if contacts.is_empty() { 0 } else { nf }];
        for &(f, g) in contacts {
            extra[f as usize].push(g);
            extra[g as usize].push(f);
        }
        let mean_edge = |f: usize| {
            let [a, b, c] = corners(mesh, positions, f);
            (a.distance(b) + b.distance(c) + c.distance(a)) / 3.0
        };
        let cap = mesh.num_halfedges() + 2 * contacts.len();
        let mut arcs = Arcs {
            offsets: Vec::with_capacity(nf + 1),
            targets: Vec::with_capacity(cap),
            geod: Vec::with_capacity(cap),
            ang: Vec::with_capacity(cap),
            dihedral: Vec::with_capacity(cap),
            edge_length: Vec::with_capacity(cap),
            concave: Vec::with_capacity(cap),
        };
        arcs.offsets.push(0u32);
        for f in 0..nf {
            for c in 0..3 {
                let h = HalfedgeId::new(3 * f + c);
                let Some(o) = mesh.opposite(h) else { continue };
                let g = mesh.face(o).idx();
                let edge = [
                    positions[mesh.origin(h).idx()],
                    positions[mesh.dest(h).idx()],
                ];
                arcs.push_edge(params, faces, f, g, edge);
            }
            for &g in extra.get(f).map_or(&[][..], Vec::as_slice) {
                let g = g as usize;
                let length = 0.5 * (mean_edge(f) + mean_edge(g));
                arcs.push_join(params, faces, f, g, length);
            }
            arcs.offsets.push(arcs.targets.len() as u32);
        }
        arcs
    }

    /// Stores the arc from face `f` into face `g` across their edge from `p0` to `p1`.
    fn push_edge(
        &mut self,
        params: &Params,
        faces: &FaceGeometry,
        f: usize,
        g: usize,
        [p0, p1]: [Vec3; 2],
    ) {
        let (ci, cj) = (faces.centroids[f], faces.centroids[g]);
        self.targets.push(g as u32);
        self.geod.push(match params.geodesic {
            GeodesicMode::Unfolded => unfolded_distance(p0, p1, ci, cj),
            GeodesicMode::EdgeMidpoint => {
                let m = (p0 + p1) * 0.5;
                ci.distance(m) + m.distance(cj)
            }
        });
        self.push_crease(params, faces, f, g);
        self.edge_length.push(p0.distance(p1));
    }

    /// Stores a join arc from face `f` to face `g`, of edge length `length`: its crease comes
    /// from the two faces' normals, as an edge arc's does.
    fn push_join(
        &mut self,
        params: &Params,
        faces: &FaceGeometry,
        f: usize,
        g: usize,
        length: f32,
    ) {
        self.targets.push(g as u32);
        self.geod
            .push(faces.centroids[f].distance(faces.centroids[g]));
        self.push_crease(params, faces, f, g);
        self.edge_length.push(length);
    }

    /// Stores the crease between faces `f` and `g`: the angular distance, the dihedral angle
    /// and whether it is concave ([`crate::crease`]).
    fn push_crease(&mut self, params: &Params, faces: &FaceGeometry, f: usize, g: usize) {
        let (ci, cj) = (faces.centroids[f], faces.centroids[g]);
        let (ni, nj) = (faces.normals[f], faces.normals[g]);
        // A zero-area face has no normal, so it carries no crease information.
        let degenerate = ni == Vec3::ZERO || nj == Vec3::ZERO;
        let concave = crease::is_concave(ni, ci, cj);
        self.ang
            .push(crease::angular_distance(ni, nj, concave, params.eta_convex));
        let cos = ni.dot(nj).clamp(-1.0, 1.0);
        self.dihedral
            .push(if degenerate { 0.0 } else { cos.acos() });
        self.concave.push(concave && !degenerate);
    }
}

/// The pieces of `mesh` and the joins that make touching ones one object, as
/// `DualMesh::new` finds them with `params.join_gap`, without the rest of the dual
/// geometry: what `segment info` reports before any decomposition.
pub fn join_report(mesh: &Mesh, params: &Params) -> JoinReport {
    let (positions, diagonal) = unit_frame(mesh.positions(), mesh.triangles());
    let gap = params.join_gap;
    let (pieces, piece, contacts) = pieces_and_contacts(mesh, &positions, gap);
    // Union of the pieces that a contact joins, each piece a node.
    let mut parent: Vec<usize> = (0..pieces).collect();
    fn root(parent: &mut [usize], mut x: usize) -> usize {
        while parent[x] != x {
            parent[x] = parent[parent[x]];
            x = parent[x];
        }
        x
    }
    let mut objects = pieces;
    for &(f, g) in &contacts {
        let (a, b) = (
            root(&mut parent, piece[f as usize] as usize),
            root(&mut parent, piece[g as usize] as usize),
        );
        if a != b {
            parent[a] = b;
            objects -= 1;
        }
    }
    JoinReport {
        pieces,
        objects,
        arcs: contacts.len(),
        gap,
        tolerance: gap as f64 * diagonal,
    }
}

/// The number of edge-connected pieces of `mesh`, each face's piece, and the contacts
/// within `gap` between faces of different pieces (none for a mesh of one piece).
fn pieces_and_contacts(
    mesh: &Mesh,
    positions: &[Vec3],
    gap: f32,
) -> (usize, Vec<u32>, Vec<(u32, u32)>) {
    let (pieces, piece) = mesh.connected_components();
    let contacts = if pieces > 1 {
        contacts(mesh, positions, &piece, gap)
    } else {
        Vec::new()
    };
    (pieces, piece, contacts)
}

/// `positions` moved and scaled (in f64) so that the bounding box of the corners of
/// `triangles` is centred on the origin with a unit diagonal (a stray vertex no face uses
/// does not shrink the surface); unchanged in scale when the corners all coincide. Also
/// returns the diagonal, in the model's units.
fn unit_frame(positions: &[Vec3], triangles: &[[u32; 3]]) -> (Vec<Vec3>, f64) {
    let Some(first) = triangles.first() else {
        return (positions.to_vec(), 0.0);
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
    let moved = positions
        .iter()
        .map(|p| ((p.as_dvec3() - centre) * scale).as_vec3())
        .collect();
    (moved, diagonal)
}

/// Pairs of faces of different pieces (`piece` per face) that touch: for every vertex, the
/// nearest face of another piece within `gap` (the positions are in the unit frame, so
/// `gap` is a fraction of the diagonal), paired with a face around the vertex. Sorted and
/// without repeats; each pair `(f, g)` has `f < g`.
fn contacts(mesh: &Mesh, positions: &[Vec3], piece: &[u32], gap: f32) -> Vec<(u32, u32)> {
    let tris = mesh.triangles();
    if tris.is_empty() || gap.is_nan() || gap < 0.0 {
        return Vec::new();
    }
    let mean_edge = tris
        .iter()
        .map(|t| positions[t[0] as usize].distance(positions[t[1] as usize]) as f64)
        .sum::<f64>()
        / tris.len() as f64;
    // Cells at least as large as the gap and a typical edge, and at most 256 a side.
    let cell = (gap.max(mean_edge as f32)).max(1.0 / 256.0);
    let key = |p: Vec3| {
        let q = ((p + Vec3::splat(1.0)) / cell).floor();
        (q.x as i32, q.y as i32, q.z as i32)
    };
    let mut grid: HashMap<(i32, i32, i32), Vec<u32>> = HashMap::new();
    for (f, t) in tris.iter().enumerate() {
        let [a, b, c] = t.map(|v| positions[v as usize]);
        let lo = key(a.min(b).min(c) - Vec3::splat(gap));
        let hi = key(a.max(b).max(c) + Vec3::splat(gap));
        for x in lo.0..=hi.0 {
            for y in lo.1..=hi.1 {
                for z in lo.2..=hi.2 {
                    grid.entry((x, y, z)).or_default().push(f as u32);
                }
            }
        }
    }
    let mut pairs = Vec::new();
    for v in 0..mesh.num_vertices() {
        let Some(h) = mesh.vertex_halfedge(VertexId::new(v)) else {
            continue;
        };
        let own = mesh.face(h).idx();
        let p = positions[v];
        let Some(candidates) = grid.get(&key(p)) else {
            continue;
        };
        let mut best: Option<(f32, u32)> = None;
        for &g in candidates {
            if piece[g as usize] == piece[own] {
                continue;
            }
            let [a, b, c] = tris[g as usize].map(|w| positions[w as usize]);
            let d = point_triangle_distance(p, a, b, c);
            if d <= gap && best.is_none_or(|(bd, bg)| d < bd || (d == bd && g < bg)) {
                best = Some((d, g));
            }
        }
        if let Some((_, g)) = best {
            let f = own as u32;
            pairs.push((f.min(g), f.max(g)));
        }
    }
    pairs.sort_unstable();
    pairs.dedup();
    pairs
}

/// Connected components of a CSR graph.
fn components(offsets: &[u32], targets: &[u32]) -> usize {
    let n = offsets.len().saturating_sub(1);
    let mut seen = vec![false; n];
    let mut stack = Vec::new();
    let mut count = 0;
    for root in 0..n {
        if seen[root] {
            continue;
        }
        count += 1;
        seen[root] = true;
        stack.push(root);
        while let Some(u) = stack.pop() {
            for &v in &targets[offsets[u] as usize..offsets[u + 1] as usize] {
                if !seen[v as usize] {
                    seen[v as usize] = true;
                    stack.push(v as usize);
                }
            }
        }
    }
    count
}

/// Distance from `p` to the triangle `a b c` (Ericson, *Real-Time Collision Detection*,
/// §5.1.5: the closest point by the Voronoi regions of the corners and edges).
fn point_triangle_distance(p: Vec3, a: Vec3, b: Vec3, c: Vec3) -> f32 {
    let (ab, ac, ap) = (b - a, c - a, p - a);
    let (d1, d2) = (ab.dot(ap), ac.dot(ap));
    if d1 <= 0.0 && d2 <= 0.0 {
        return p.distance(a);
    }
    let bp = p - b;
    let (d3, d4) = (ab.dot(bp), ac.dot(bp));
    if d3 >= 0.0 && d4 <= d3 {
        return p.distance(b);
    }
    let vc = d1 * d4 - d3 * d2;
    if vc <= 0.0 && d1 >= 0.0 && d3 <= 0.0 {
        let v = d1 / (d1 - d3);
        return p.distance(a + ab * v);
    }
    let cp = p - c;
    let (d5, d6) = (ab.dot(cp), ac.dot(cp));
    if d6 >= 0.0 && d5 <= d6 {
        return p.distance(c);
    }
    let vb = d5 * d2 - d1 * d6;
    if vb <= 0.0 && d2 >= 0.0 && d6 <= 0.0 {
        let w = d2 / (d2 - d6);
        return p.distance(a + ac * w);
    }
    let va = d3 * d6 - d5 * d4;
    if va <= 0.0 && (d4 - d3) >= 0.0 && (d5 - d6) >= 0.0 {
        let w = (d4 - d3) / ((d4 - d3) + (d5 - d6));
        return p.distance(b + (c - b) * w);
    }
    let denom = va + vb + vc;
    if denom.abs() <= f32::MIN_POSITIVE {
        // A degenerate triangle: the nearest of its edges' end points will do.
        return p.distance(a).min(p.distance(b)).min(p.distance(c));
    }
    let (v, w) = (vb / denom, vc / denom);
    p.distance(a + ab * v + ac * w)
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
    /// Arcs between faces of the set with lengths
    /// W = δ·Geod/avg(Geod) + (1−δ)·Ang/avg(Ang) + τ·Thick/avg(Thick), where Thick is the
    /// arc's change of thickness ([`DualMesh::thickness_step`]) and τ is
    /// `params.thickness_weight`.
    pub graph: CsrGraph,
    /// Angular distance of each stored arc (parallel to `graph.targets`). Read by the tests
    /// only, with the averages below: the terms the arc lengths were made of.
    #[cfg_attr(not(test), allow(dead_code))]
    pub ang: Vec<f32>,
    /// Dihedral angle of each stored arc.
    pub dihedral: Vec<f32>,
    /// Length of the mesh edge each stored arc crosses.
    pub edge_length: Vec<f32>,
    /// Whether each stored arc bends concavely.
    pub concave: Vec<bool>,
    /// Geodesic length of each stored arc.
    pub geod: Vec<f32>,
    /// Mean angular distance over the arcs (0 for a flat patch).
    #[cfg_attr(not(test), allow(dead_code))]
    pub avg_ang: f32,
    /// Min-cut capacity of each stored arc ([`capacity`](Self::capacity)), computed once:
    /// a split cuts its patch some fifty times.
    capacity: Vec<f64>,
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
        let mut concave = Vec::new();
        let mut thick = Vec::new();
        let (mut sum_geod, mut sum_ang, mut sum_thick) = (0f64, 0f64, 0f64);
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
                concave.push(dual.concave[a]);
                sum_geod += dual.geod[a] as f64;
                sum_ang += dual.ang[a] as f64;
                if let Some(&t) = dual.thickness_step.get(a) {
                    thick.push(t);
                    sum_thick += t as f64;
                }
            }
            offsets.push(targets.len() as u32);
        }
        for &f in faces {
            local[f as usize] = u32::MAX;
        }
        let m = targets.len().max(1) as f64;
        let avg_geod = (sum_geod / m) as f32;
        let avg_ang = (sum_ang / m) as f32;
        let avg_thick = (sum_thick / m) as f32;
        let delta = params.delta;
        let tau = params.thickness_weight;
        let weights = geod
            .iter()
            .zip(&ang)
            .enumerate()
            .map(|(i, (&g, &a))| {
                let gterm = if avg_geod > 0.0 { g / avg_geod } else { 1.0 };
                let mut w = if avg_ang > 0.0 {
                    delta * gterm + (1.0 - delta) * a / avg_ang
                } else {
                    gterm
                };
                if avg_thick > 0.0 {
                    w += tau * thick[i] / avg_thick;
                }
                w.max(MIN_WEIGHT)
            })
            .collect();
        let capacity = ang.iter().map(|&a| crease::capacity(a, avg_ang)).collect();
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
            concave,
            geod,
            avg_ang,
            capacity,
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

    /// Min-cut capacity of each stored arc: 1 / (1 + Ang / avg(Ang)), so cuts prefer
    /// concave creases; 1 everywhere on a flat patch. A join arc's is its faces' crease, as
    /// any arc's: a seam that continues the surface is smooth, a piece pushed into another
    /// meets it at the angle between them.
    pub fn capacity(&self, arc: usize) -> f64 {
        self.capacity[arc]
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

    /// A ball of radius 1 at the origin and a rod of radius 0.25 along +x, blended into
    /// one closed surface by marching tetrahedra.
    fn ball_and_rod() -> Mesh {
        let field = |p: Vec3| {
            let ball = p.length() - 1.0;
            let x = p.x.clamp(0.0, 2.5);
            let rod = (p - Vec3::new(x, 0.0, 0.0)).length() - 0.25;
            ball.min(rod)
        };
        let (positions, triangles) = halfedge::implicit::polygonise(
            &field,
            Vec3::new(-1.3, -1.3, -1.3),
            Vec3::new(3.0, 1.3, 1.3),
            0.1,
        );
        Mesh::from_triangles(positions, &triangles).expect("mesh").0
    }

    #[test]
    fn the_thickness_term_lengthens_arcs_where_the_thickness_changes() {
        let mesh = ball_and_rod();
        let plain = Params::default();
        assert_eq!(plain.thickness_weight, 0.0);
        let without = DualMesh::new(&mesh, &plain);
        assert!(without.thickness_step.is_empty(), "τ = 0 measures nothing");
        let tau = 0.5;
        let with_params = Params {
            thickness_weight: tau,
            ..Default::default()
        };
        let with = DualMesh::new(&mesh, &with_params);
        assert_eq!(with.thickness_step.len(), with.targets.len());
        // Each arc's step is the same from both sides.
        for f in 0..with.num_faces() {
            for a in with.arcs(f) {
                let g = with.targets[a] as usize;
                let back = with.arcs(g).find(|&b| with.targets[b] as usize == f);
                let back = back.expect("stored from both sides");
                assert_eq!(with.thickness_step[a], with.thickness_step[back]);
            }
        }
        // The lengths are Katz–Tal's plus τ times the step over its mean.
        let (g0, g1) = (
            DualGraph::whole(&without, &plain),
            DualGraph::whole(&with, &with_params),
        );
        let mean = with.thickness_step.iter().map(|&t| t as f64).sum::<f64>()
            / with.thickness_step.len() as f64;
        for (a, (&w0, &w1)) in g0.graph.weights.iter().zip(&g1.graph.weights).enumerate() {
            let expected = w0 + tau * (with.thickness_step[a] as f64 / mean) as f32;
            assert!(
                (w1 - expected).abs() < 1e-4 * expected.max(1.0),
                "{w1} against {expected}"
            );
        }
        // The steps are largest where the rod meets the ball (x from 0.8 to 1.3): the mean
        // step there is well above the mean over the ball's far side and the rod's far end.
        let x_of = |f: usize| mesh.face_centroid(halfedge::FaceId::new(f)).x;
        let (mut junction, mut elsewhere) = ((0f64, 0usize), (0f64, 0usize));
        for f in 0..with.num_faces() {
            let at = x_of(f);
            for a in with.arcs(f) {
                let step = with.thickness_step[a] as f64;
                if (0.8..1.3).contains(&at) {
                    junction = (junction.0 + step, junction.1 + 1);
                } else if !(0.0..2.2).contains(&at) {
                    elsewhere = (elsewhere.0 + step, elsewhere.1 + 1);
                }
            }
        }
        let (junction, elsewhere) = (
            junction.0 / junction.1 as f64,
            elsewhere.0 / elsewhere.1 as f64,
        );
        assert!(
            junction > 2.0 * elsewhere,
            "junction {junction}, elsewhere {elsewhere}"
        );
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

    #[test]
    fn point_triangle_distance_by_region() {
        let (a, b, c) = (Vec3::ZERO, Vec3::X, Vec3::Y);
        let d = |p: Vec3| point_triangle_distance(p, a, b, c);
        assert!((d(Vec3::new(0.25, 0.25, 1.0)) - 1.0).abs() < 1e-6, "face");
        assert!((d(Vec3::new(2.0, 0.0, 0.0)) - 1.0).abs() < 1e-6, "corner b");
        assert!(
            (d(Vec3::new(-1.0, -1.0, 0.0)) - 2f32.sqrt()).abs() < 1e-6,
            "corner a"
        );
        assert!((d(Vec3::new(0.5, -1.0, 0.0)) - 1.0).abs() < 1e-6, "edge ab");
        assert!((d(Vec3::new(-0.5, 0.5, 0.0)) - 0.5).abs() < 1e-6, "edge ac");
        assert!(
            (d(Vec3::new(1.0, 1.0, 0.0)) - 0.5f32.sqrt()).abs() < 1e-6,
            "edge bc"
        );
    }

    /// Two unit cubes, `gap` apart along x, as separate pieces.
    fn two_cubes(gap: f32) -> Mesh {
        let cube = shapes::cube();
        let mut soup = cube.clone();
        let base = soup.positions.len() as u32;
        let (lo, hi) = cube
            .positions
            .iter()
            .fold((Vec3::INFINITY, Vec3::NEG_INFINITY), |(l, h), p| {
                (l.min(*p), h.max(*p))
            });
        let shift = Vec3::X * (hi.x - lo.x + gap);
        soup.positions
            .extend(cube.positions.iter().map(|p| *p + shift));
        for p in 0..cube.num_polygons() {
            let corners: Vec<u32> = cube.polygon(p).iter().map(|v| v + base).collect();
            soup.push_polygon(&corners);
        }
        Mesh::from_soup(&soup).expect("two cubes").0
    }

    #[test]
    fn touching_pieces_are_joined_and_far_ones_are_not() {
        let params = Params::default();
        // Face to face: every vertex of the shared square lies on the other cube.
        let mesh = two_cubes(0.0);
        let dual = DualMesh::new(&mesh, &params);
        assert_eq!((dual.joins.pieces, dual.joins.objects), (2, 1));
        let report = join_report(&mesh, &params);
        assert_eq!(
            (report.pieces, report.objects, report.arcs),
            (dual.joins.pieces, dual.joins.objects, dual.joins.arcs)
        );
        assert!(dual.joins.arcs > 0);
        // A join arc is one between the two cubes.
        let (_, piece) = mesh.connected_components();
        let joined = |f: u32, g: u32| piece[f as usize] != piece[g as usize];
        // A join arc's crease is its two faces', as an edge arc's is, and so is its capacity.
        let g = DualGraph::whole(&dual, &params);
        assert!(g.avg_ang > 0.0, "the cubes' convex edges bend");
        let frame = |f: u32| {
            let [a, b, c] = mesh.face_positions(FaceId::new(f as usize));
            ((b - a).cross(c - a).normalize(), (a + b + c) / 3.0)
        };
        let mut seen = 0;
        for u in 0..g.len() {
            let arcs = g.graph.offsets[u] as usize..g.graph.offsets[u + 1] as usize;
            for a in arcs.filter(|&a| joined(g.faces[u], g.faces[g.graph.targets[a] as usize])) {
                let (nu, cu) = frame(g.faces[u]);
                let (nv, cv) = frame(g.faces[g.graph.targets[a] as usize]);
                let concave = crease::is_concave(nu, cu, cv);
                let ang = crease::angular_distance(nu, nv, concave, params.eta_convex);
                assert!((g.ang[a] - ang).abs() < 1e-4, "{} against {ang}", g.ang[a]);
                assert_eq!(g.concave[a], concave);
                assert_eq!(g.capacity(a), crease::capacity(g.ang[a], g.avg_ang));
                seen += 1;
            }
        }
        assert_eq!(
            seen,
            2 * dual.joins.arcs,
            "each join stored from both sides"
        );
        // Two cubes of side s, half a side apart: the gap is 0.5 s over a diagonal of
        // s·√(2.5² + 1 + 1) ≈ 2.87 s, far above 1 %.
        let side = {
            let cube = shapes::cube();
            let (lo, hi) = cube
                .positions
                .iter()
                .fold((Vec3::INFINITY, Vec3::NEG_INFINITY), |(l, h), p| {
                    (l.min(*p), h.max(*p))
                });
            hi.x - lo.x
        };
        let dual = DualMesh::new(&two_cubes(0.5 * side), &params);
        assert_eq!(
            (dual.joins.pieces, dual.joins.objects, dual.joins.arcs),
            (2, 2, 0)
        );
        // ... and within a join gap of 0.2 of the diagonal they are one object.
        let wide = Params {
            join_gap: 0.1,
            ..Default::default()
        };
        let dual = DualMesh::new(&two_cubes(0.25 * side), &wide);
        assert_eq!(dual.joins.objects, 1);
        let diagonal = (Vec3::new(2.25, 1.0, 1.0) * side).length() as f64;
        assert!((dual.joins.tolerance - 0.1 * diagonal).abs() < 1e-4 * diagonal);
    }

    #[test]
    fn a_shared_vertex_joins_its_pieces_even_with_no_gap() {
        // Two triangles meeting at one vertex (a bow-tie): the builder splits the vertex.
        let positions = vec![
            Vec3::ZERO,
            Vec3::new(1.0, 0.0, 0.0),
            Vec3::new(1.0, 1.0, 0.0),
            Vec3::new(-1.0, 0.0, 0.0),
            Vec3::new(-1.0, -1.0, 0.0),
        ];
        let (mesh, report) =
            Mesh::from_triangles(positions, &[[0, 1, 2], [0, 3, 4]]).expect("bow-tie");
        assert_eq!(report.non_manifold_vertices, 1);
        let params = Params {
            join_gap: 0.0,
            ..Default::default()
        };
        let dual = DualMesh::new(&mesh, &params);
        assert_eq!(
            (dual.joins.pieces, dual.joins.objects, dual.joins.arcs),
            (2, 1, 1)
        );
    }
}
