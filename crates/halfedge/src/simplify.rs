//! Quadric edge-collapse simplification (Garland & Heckbert 1997) that keeps the topology,
//! with the map from every input face to the proxy face it was merged into.
//!
//! **Error measure.** Each vertex carries a quadric `Q_v(p)`: the squared distances from `p`
//! to the planes of its faces, each weighted by the face's area, plus, on the boundary, the
//! squared distances to the planes through each boundary edge perpendicular to its face,
//! weighted by [`BOUNDARY_WEIGHT`] times the edge's squared length, so that moving a
//! boundary off its line costs far more than moving across a face. Collapsing the edge
//! `(u, v)` merges both vertices into one with the quadric `Q_u + Q_v`, placed where that
//! quadric is least (the 3 × 3 solve `A p = −b`); where the solve is ill-conditioned, or its
//! point lies farther from the edge's midpoint than the edge is long, the best of `u`, `v`
//! and the midpoint is taken. An edge with exactly one boundary endpoint collapses onto that
//! endpoint, so that no interior vertex pulls the boundary inward; two boundary vertices
//! merge where their quadrics, constraint planes included, put them (on a straight stretch,
//! at one of them or their midpoint). The edge's cost is the merged quadric at the chosen
//! point plus [`LENGTH_WEIGHT`] times the edge's length to the fourth power (the units of
//! a quadric: area times squared distance, so the sum is scale-free). Where the surface is
//! flat every collapse costs nothing by the quadrics alone and the order would fall to the
//! faces' numbering, which leaves faces of very different sizes side by side; the length
//! term makes the shortest edges go first there, so the proxy's faces stay of about one
//! size, as in a uniform remesh. Where the surface bends or creases the quadric grows
//! faster with the edge's length and still decides: 0.1 · L⁴ is what moving a vertex about
//! a third of an edge length off the plane of faces of area L² costs. Quadrics are
//! accumulated in f64 about the centre of the bounding box, so large coordinate offsets do
//! not cancel away the errors.
//!
//! **Order.** The collapses run in passes, each of which walks the live faces twice. The
//! first walk reprices the edges whose endpoint the previous pass moved (every other price
//! is still exact) and counts the prices of the *candidates*, the edges not known to be
//! refused (below), in bins 1/128 of a price wide; the pass's limit is the price under
//! which lie as many candidates as collapses are still needed for the target, but at most
//! one edge in [`PASS_DIVISOR`] of all the edges, so that no pass runs far ahead of its
//! prices. The second walk tries, in face order, every candidate priced under the limit
//! whose endpoints no earlier collapse of the same pass moved (a moved endpoint makes the
//! price stale: the edge waits for the next pass). This is the greedy order of Garland and
//! Heckbert coarsened to passes, with no priority queue and every walk in memory order: a
//! refused edge is passed over and the limit rises to the next candidates, as a queue
//! would pop the next edge.
//!
//! **Refusals.** The rules below, and the point an edge collapses to, read only the faces
//! around the edge's two endpoints (their connectivity, corners and positions), the
//! endpoints' quadrics and boundary flags, and the floor of rule 6. A collapse changes only
//! the fan of the merged vertex, whose faces are in the fans of its neighbours too, so it
//! stamps the merged vertex and its neighbours with its number. An edge refused after the
//! last stamp on either endpoint would be refused again: it is no candidate (neither
//! priced, counted nor tried) until a collapse stamps an endpoint, or the floor of rule 6
//! falls (below), which makes every edge a candidate again. A pass that collapses nothing
//! still marks the edges it tried, so the next looks further up the prices; the
//! simplification ends when no candidate is left.
//!
//! **Legality.** Every collapse is checked against the current mesh, and refused when:
//! 1. the endpoints have a common neighbour other than the apexes of the edge's faces (the
//!    link condition of Dey et al.; a collapse would pinch the surface or close a handle);
//! 2. the edge is interior but both endpoints lie on the boundary (it would join two
//!    boundary stretches at one vertex);
//! 3. the edge's face has its other two edges on the boundary too (a lone triangle: its
//!    apex would be left without faces);
//! 4. the two apexes are joined by faces on both sides (the edge is one of a tetrahedron's,
//!    whose collapse leaves a doubled triangle);
//! 5. a face that survives would turn its normal by more than `acos(MIN_NORMAL_COS)`, or
//!    lose its area (faces that have no normal before are not checked);
//! 6. the worst triangle quality (`4√3 · area / Σ edge²`, 1 for an equilateral triangle, 0
//!    for a sliver) among the faces that survive around the merged vertex would be below
//!    the rule's floor (at first [`MIN_QUALITY`]; below) and below the worst quality of the
//!    faces around the edge before (the aspect-ratio rule of pmp-library's and OpenMesh's
//!    decimaters: a collapse may not make a sliver, but where the input has slivers of its
//!    own it may keep them, so that it is not stuck). Slivers have normals that are noise,
//!    which a decomposition reads as creases.
//!
//! **Rule 6's floor** gives way to the target in steps, each of which makes every edge a
//! candidate again. Let `q₀` be the input's worst quality (0 where a face has no area).
//! Where `q₀` is below `MIN_QUALITY`, the rule lets a collapse keep the slivers around its
//! edge, and on an input full of them (a marching-cubes scan) that stalls the passes: the
//! collapses that would remove a sliver make one as bad and are refused, while the limit
//! climbs past them into costly collapses elsewhere. A pass is *stalled* when the
//! collapses whose check stopped at rule 6 outnumber those it made by more than
//! [`STALL_RATIO`] to one and are more than one edge in [`STALL_DIVISOR`] of the mesh's.
//! There, after a stalled pass or when no candidate is left (every edge was refused and
//! nothing around it has changed since), the floor falls from `MIN_QUALITY` to `q₀`: a
//! collapse may then make a face as bad as the input's worst, but no worse. When no
//! candidate is left at the floor `q₀`, or at `MIN_QUALITY` where `q₀` is not below it,
//! the rule is dropped for the rest of the run. By induction, no proxy face is worse than
//! `min(MIN_QUALITY, q₀)` unless the rule was dropped. So the result is manifold wherever the input is, keeps the Euler
//! characteristic, the number of components and of boundary loops, and reaches the target
//! unless every remaining collapse is refused by rules 1–5 (a closed component cannot go
//! below the tetrahedron's four faces, an open one below one triangle).
//!
//! **Face map.** A collapse removes the edge's one or two faces; each is merged into a
//! neighbour across one of its other two edges, which the collapse makes adjacent to the
//! face on the far side. Following these merges (a union-find whose links are only ever
//! set once) gives every input face the proxy face it ended in. By induction over the
//! collapses: the input faces merged into one proxy face form a connected patch; the
//! patches of proxy faces adjacent across an edge are adjacent in the input; and input
//! faces adjacent across an edge map to proxy faces that share a vertex. Labels carried
//! back by lookup stay on the sheet they were given on.

use crate::error::{Error, Result};
use crate::ids::{FaceId, NONE};
use crate::mesh::Mesh;
use glam::DVec3;

/// Weight of a boundary edge's constraint plane, relative to the area weight of a face's
/// plane: times the edge's squared length.
pub const BOUNDARY_WEIGHT: f64 = 100.0;

/// The least cosine allowed between a surviving face's normal before and after a collapse.
pub const MIN_NORMAL_COS: f64 = 0.2;

/// Rule 6's floor: a collapse may not leave a face of quality (`4√3 · area / Σ edge²`, 1
/// for an equilateral triangle) below this unless the faces around the edge were already
/// worse (until the floor gives way; see the module documentation).
pub const MIN_QUALITY: f64 = 0.4;

/// Weight of the edge-length term `LENGTH_WEIGHT · |u − v|⁴` added to a collapse's quadric
/// cost, so that where the surface is flat the shortest edges go first and the faces stay
/// of about one size.
pub const LENGTH_WEIGHT: f64 = 0.1;

/// A pass collapses at most one edge in this many (of those it prices).
pub const PASS_DIVISOR: usize = 4;

/// Rule 6 stalls a pass when it refuses more than this many collapses for each one the
/// pass makes (and more than one edge in [`STALL_DIVISOR`]); its floor then falls to the
/// input's worst quality (see the module documentation).
pub const STALL_RATIO: usize = 4;

/// A pass's rule 6 refusals count as a stall only when they are more than one edge in
/// this many of the mesh's, so that the last few collapses of a run, where a handful of
/// refusals says nothing, do not lower the floor.
pub const STALL_DIVISOR: usize = 100;

/// A simplified proxy of a mesh and the map back.
#[derive(Clone, Debug)]
pub struct Simplified {
    /// The proxy mesh (a valid `Mesh`, manifold where the input was). It has no corner
    /// UVs; `face_source` and `vertex_source` are those of the input faces and vertices
    /// that survived, so they still point into the input's source file.
    pub mesh: Mesh,
    /// For every face of the input mesh, the proxy face it was merged into
    /// (length = input `num_faces()`), so labels of the proxy carry back by lookup.
    pub face_map: Vec<FaceId>,
}

/// Simplifies `mesh` by quadric edge collapses to at most `target_faces` faces (one fewer
/// is possible, as an interior collapse removes two), keeping its topology and boundaries;
/// see the module documentation. Where the legality checks refuse every remaining collapse
/// first, the result has as few faces as they allow. A target at or above the face count
/// returns the mesh unchanged (without corner UVs) and the identity map.
///
/// Fails with [`Error::Precondition`] when `target_faces` is 0 or the mesh has no faces.
pub fn simplify(mesh: &Mesh, target_faces: usize) -> Result<Simplified> {
    if target_faces == 0 {
        return Err(Error::Precondition(
            "simplify: a target of 0 faces leaves no surface (ask for at least 1)".into(),
        ));
    }
    if mesh.num_faces() == 0 {
        return Err(Error::Precondition(
            "simplify: the mesh has no faces".into(),
        ));
    }
    let mut work = Decimation::new(mesh);
    work.run(target_faces);
    Ok(work.finish(mesh))
}

/// A symmetric quadratic form `Q(p) = pᵀ A p + 2 bᵀ p + c`.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
struct Quadric {
    /// `A` as `xx, xy, xz, yy, yz, zz`.
    a: [f64; 6],
    b: [f64; 3],
    c: f64,
}

impl Quadric {
    /// `weight` times the squared distance to the plane `n · p + d = 0` (`n` of unit length).
    fn plane(n: DVec3, d: f64, weight: f64) -> Quadric {
        let wn = n * weight;
        Quadric {
            a: [
                wn.x * n.x,
                wn.x * n.y,
                wn.x * n.z,
                wn.y * n.y,
                wn.y * n.z,
                wn.z * n.z,
            ],
            b: [wn.x * d, wn.y * d, wn.z * d],
            c: weight * d * d,
        }
    }

    fn add(&mut self, q: &Quadric) {
        for i in 0..6 {
            self.a[i] += q.a[i];
        }
        for i in 0..3 {
            self.b[i] += q.b[i];
        }
        self.c += q.c;
    }

    fn sum(&self, q: &Quadric) -> Quadric {
        let mut s = *self;
        s.add(q);
        s
    }

    fn eval(&self, p: DVec3) -> f64 {
        let [xx, xy, xz, yy, yz, zz] = self.a;
        let ap = DVec3::new(
            xx * p.x + xy * p.y + xz * p.z,
            xy * p.x + yy * p.y + yz * p.z,
            xz * p.x + yz * p.y + zz * p.z,
        );
        p.dot(ap) + 2.0 * (self.b[0] * p.x + self.b[1] * p.y + self.b[2] * p.z) + self.c
    }

    /// The point where the quadric is least, `None` when `A` is too close to singular for
    /// that point to be meaningful (flat or straight neighbourhoods).
    fn minimiser(&self) -> Option<DVec3> {
        let [xx, xy, xz, yy, yz, zz] = self.a;
        // Cofactors of the symmetric matrix.
        let c00 = yy * zz - yz * yz;
        let c01 = xz * yz - xy * zz;
        let c02 = xy * yz - xz * yy;
        let det = xx * c00 + xy * c01 + xz * c02;
        let trace = xx + yy + zz;
        // det / (trace / 3)³ is the product of the eigenvalues over the cube of their mean:
        // 1 for an isotropic form, 0 for a singular one; scale-free.
        let well_posed = det.abs() > 1e-9 * trace * trace * trace;
        if !well_posed {
            return None;
        }
        let c11 = xx * zz - xz * xz;
        let c12 = xy * xz - xx * yz;
        let c22 = xx * yy - xy * xy;
        let [bx, by, bz] = self.b;
        let inv = -1.0 / det;
        Some(DVec3::new(
            (c00 * bx + c01 * by + c02 * bz) * inv,
            (c01 * bx + c11 * by + c12 * bz) * inv,
            (c02 * bx + c12 * by + c22 * bz) * inv,
        ))
    }
}

#[inline]
fn next(h: u32) -> u32 {
    if h % 3 == 2 { h - 2 } else { h + 1 }
}

#[inline]
fn prev(h: u32) -> u32 {
    if h.is_multiple_of(3) { h + 2 } else { h - 1 }
}

/// The mesh being decimated: the input's connectivity arrays, edited in place by
/// collapses, with the quadrics and the merge links beside them.
struct Decimation {
    /// Centre of the bounding box; `positions` are relative to it.
    centre: DVec3,
    positions: Vec<DVec3>,
    quadrics: Vec<Quadric>,
    /// Whether each vertex lies on the boundary.
    boundary: Vec<bool>,
    /// An outgoing half-edge of each live vertex, in a live face (any of its fan).
    vertex_halfedge: Vec<u32>,
    /// The input's id of each vertex.
    input_vertex: Vec<u32>,
    /// Corners of every face; those of removed faces are stale.
    triangles: Vec<[u32; 3]>,
    /// Opposite of each half-edge of a live face, `NONE` on the boundary.
    opposite: Vec<u32>,
    /// Each face itself while it lives, else the face it was merged into.
    merged_into: Vec<u32>,
    live_faces: usize,
    /// The pass in which each vertex was last moved (or removed); 0 for never.
    moved_in: Vec<u32>,
    /// Collapses so far.
    collapses: u32,
    /// Per vertex, `collapses` just after the last collapse that changed a face of its fan
    /// (0 for never): a refusal of an edge at either endpoint older than that is stale.
    touched: Vec<u32>,
    /// Per edge (at its smaller half-edge), `collapses + 1` when it was last refused, 0 if
    /// it never was: it stays refused until a collapse stamps either endpoint.
    refused: Vec<u32>,
    /// Per vertex, the check that last marked it a neighbour of the edge's first endpoint.
    mark: Vec<u32>,
    check: u32,
    ring_u: Vec<u32>,
    ring_v: Vec<u32>,
    /// The quality floor of rule 6: [`MIN_QUALITY`], then `input_floor`, then 0 (dropped).
    min_quality: f64,
    /// `MIN_QUALITY` or the input's worst triangle quality, whichever is less.
    input_floor: f64,
    /// The collapses of the current pass whose check stopped at rule 6.
    sliver_refusals: usize,
}

impl Decimation {
    fn new(mesh: &Mesh) -> Decimation {
        let (lo, hi) = mesh.bounding_box();
        let centre = (lo.as_dvec3() + hi.as_dvec3()) * 0.5;
        // Vertices renumbered in the order the faces first use them, so that walking the
        // faces in order walks the per-vertex arrays nearly in order too.
        let mut renumbered = vec![NONE; mesh.num_vertices()];
        let mut input_vertex = Vec::with_capacity(mesh.num_vertices());
        let triangles: Vec<[u32; 3]> = mesh
            .triangles
            .iter()
            .map(|t| {
                t.map(|v| {
                    if renumbered[v as usize] == NONE {
                        renumbered[v as usize] = input_vertex.len() as u32;
                        input_vertex.push(v);
                    }
                    renumbered[v as usize]
                })
            })
            .collect();
        drop(renumbered);
        let positions: Vec<DVec3> = input_vertex
            .iter()
            .map(|&v| mesh.positions[v as usize].as_dvec3() - centre)
            .collect();
        let nv = positions.len();
        let mut quadrics = vec![Quadric::default(); nv];
        let mut input_floor = MIN_QUALITY;
        for (f, t) in triangles.iter().enumerate() {
            let [a, b, c] = t.map(|v| positions[v as usize]);
            let n = (b - a).cross(c - a);
            input_floor = input_floor.min(quality(n, [a, b, c]));
            let twice_area = n.length();
            if twice_area == 0.0 {
                continue;
            }
            let unit = n / twice_area;
            let q = Quadric::plane(unit, -unit.dot(a), 0.5 * twice_area);
            for &v in t {
                quadrics[v as usize].add(&q);
            }
            for corner in 0..3 {
                if mesh.opposite[3 * f + corner] != NONE {
                    continue;
                }
                let (u, v) = (t[corner] as usize, t[(corner + 1) % 3] as usize);
                let edge = positions[v] - positions[u];
                let Some(m) = edge.cross(unit).try_normalize() else {
                    continue;
                };
                let q = Quadric::plane(
                    m,
                    -m.dot(positions[u]),
                    BOUNDARY_WEIGHT * edge.length_squared(),
                );
                quadrics[u].add(&q);
                quadrics[v].add(&q);
            }
        }
        let boundary = input_vertex
            .iter()
            .map(|&v| mesh.is_boundary_vertex(crate::VertexId(v)))
            .collect();
        let vertex_halfedge = input_vertex
            .iter()
            .map(|&v| mesh.vertex_halfedge[v as usize])
            .collect();
        let nf = mesh.num_faces();
        Decimation {
            centre,
            positions,
            quadrics,
            boundary,
            vertex_halfedge,
            input_vertex,
            triangles,
            opposite: mesh.opposite.clone(),
            merged_into: (0..nf as u32).collect(),
            live_faces: nf,
            moved_in: vec![0; nv],
            collapses: 0,
            touched: vec![0; nv],
            refused: vec![0; mesh.opposite.len()],
            mark: vec![0; nv],
            check: 0,
            ring_u: Vec::new(),
            ring_v: Vec::new(),
            min_quality: MIN_QUALITY,
            input_floor,
            sliver_refusals: 0,
        }
    }

    #[inline]
    fn origin(&self, h: u32) -> u32 {
        self.triangles[(h / 3) as usize][(h % 3) as usize]
    }

    #[inline]
    fn is_live(&self, f: u32) -> bool {
        self.merged_into[f as usize] == f
    }

    /// The collapse of the edge of `h`: its cost and the merged vertex's position.
    fn plan(&self, h: u32) -> (f64, DVec3) {
        let (u, v) = (self.origin(h) as usize, self.origin(next(h)) as usize);
        let q = self.quadrics[u].sum(&self.quadrics[v]);
        let (pu, pv) = (self.positions[u], self.positions[v]);
        let p = match (self.boundary[u], self.boundary[v]) {
            (true, false) => pu,
            (false, true) => pv,
            _ => {
                let mid = (pu + pv) * 0.5;
                match q.minimiser() {
                    Some(p) if p.distance_squared(mid) <= pu.distance_squared(pv) => p,
                    _ => {
                        let (eu, ev, em) = (q.eval(pu), q.eval(pv), q.eval(mid));
                        if em <= eu && em <= ev {
                            mid
                        } else if eu <= ev {
                            pu
                        } else {
                            pv
                        }
                    }
                }
            }
        };
        (
            q.eval(p) + LENGTH_WEIGHT * pu.distance_squared(pv).powi(2),
            p,
        )
    }

    /// Collapses passes until the target is reached or no collapse is allowed.
    ///
    /// A pass walks the live faces twice: first repricing the edges whose endpoint the
    /// pass before moved and counting the prices of the edges not known to be refused,
    /// which sets the pass's limit, then trying the edges under the limit.
    fn run(&mut self, target: usize) {
        // The price (`cost_key`) of each edge, at its smaller half-edge.
        let mut price = vec![0u32; self.opposite.len()];
        // Edges by the top 16 bits of their price: a cost to within 1/128.
        let mut histogram = vec![0u32; 1 << 16];
        let mut faces: Vec<u32> = (0..self.triangles.len() as u32).collect();
        let mut pass = 0u32;
        while self.live_faces > target {
            pass += 1;
            histogram.fill(0);
            let (mut edges, mut candidates) = (0usize, 0usize);
            faces.retain(|&f| self.is_live(f));
            for &f in &faces {
                for h in 3 * f..3 * f + 3 {
                    let o = self.opposite[h as usize];
                    if o != NONE && o < h {
                        continue;
                    }
                    edges += 1;
                    let (u, v) = (self.origin(h), self.origin(next(h)));
                    if self.still_refused(h, u, v) {
                        continue;
                    }
                    // Prices change only where the last pass moved an endpoint.
                    if pass == 1
                        || self.moved_in[u as usize] == pass - 1
                        || self.moved_in[v as usize] == pass - 1
                    {
                        price[h as usize] = cost_key(self.plan(h).0);
                    }
                    histogram[(price[h as usize] >> 16) as usize] += 1;
                    candidates += 1;
                }
            }
            if candidates == 0 {
                if self.min_quality > 0.0 {
                    self.lower_floor();
                    continue;
                }
                break;
            }
            let needed = (self.live_faces - target).div_ceil(2);
            let quota = needed.min(edges / PASS_DIVISOR).max(1);
            let mut limit = u32::MAX;
            let mut below = 0usize;
            for (bin, &n) in histogram.iter().enumerate() {
                below += n as usize;
                if below >= quota {
                    limit = bin as u32;
                    break;
                }
            }
            let collapses_before = self.collapses;
            self.sliver_refusals = 0;
            'faces: for &f in &faces {
                for h in 3 * f..3 * f + 3 {
                    if self.live_faces <= target {
                        break 'faces;
                    }
                    if !self.is_live(f) {
                        break;
                    }
                    let o = self.opposite[h as usize];
                    if (o != NONE && o < h) || price[h as usize] >> 16 > limit {
                        continue;
                    }
                    let (u, v) = (self.origin(h), self.origin(next(h)));
                    // A moved endpoint makes the price stale: the edge waits for the
                    // next pass.
                    if self.moved_in[u as usize] == pass
                        || self.moved_in[v as usize] == pass
                        || self.still_refused(h, u, v)
                    {
                        continue;
                    }
                    let (_, p) = self.plan(h);
                    if !self.try_collapse(h, p, pass) {
                        self.refused[h as usize] = self.collapses + 1;
                    }
                }
            }
            let made = (self.collapses - collapses_before) as usize;
            if self.live_faces > target
                && self.min_quality > self.input_floor
                && self.sliver_refusals > STALL_RATIO * made
                && self.sliver_refusals * STALL_DIVISOR > edges
            {
                self.lower_floor();
            }
        }
    }

    /// Lowers the floor of rule 6 a step, from `MIN_QUALITY` to `input_floor` and from
    /// there to 0. Every refusal is open again, as those of rule 6 may now be allowed.
    fn lower_floor(&mut self) {
        self.min_quality = if self.min_quality > self.input_floor {
            self.input_floor
        } else {
            0.0
        };
        self.refused.fill(0);
    }

    /// Whether the edge of `h` (its smaller half-edge), from `u` to `v`, was refused after
    /// the last stamp on either endpoint: no collapse since has changed a face around them,
    /// so every rule reads what it read then.
    #[inline]
    fn still_refused(&self, h: u32, u: u32, v: u32) -> bool {
        let refused = self.refused[h as usize];
        refused != 0 && refused > self.touched[u as usize] && refused > self.touched[v as usize]
    }

    /// The outgoing half-edges of the vertex `start` leaves, one per face of its fan.
    fn ring(opposite: &[u32], start: u32, out: &mut Vec<u32>) {
        out.clear();
        let mut h = start;
        loop {
            out.push(h);
            let o = opposite[h as usize];
            if o == NONE {
                break;
            }
            h = next(o);
            if h == start {
                return;
            }
        }
        // An open fan: the faces on the other side of `start`.
        let mut h = start;
        loop {
            let o = opposite[prev(h) as usize];
            if o == NONE {
                return;
            }
            h = o;
            out.push(h);
        }
    }

    /// Collapses the edge of `h` to a vertex at `p` if the module's rules allow it.
    fn try_collapse(&mut self, h: u32, p: DVec3, pass: u32) -> bool {
        let (u, v) = (self.origin(h), self.origin(next(h)));
        let o = self.opposite[h as usize];
        if o != NONE && self.boundary[u as usize] && self.boundary[v as usize] {
            return false; // rule 2
        }
        let (h1, h2) = (next(h), prev(h));
        let (a, b) = (self.opposite[h1 as usize], self.opposite[h2 as usize]);
        if a == NONE && b == NONE {
            return false; // rule 3 (with o present, rule 2 has already refused it)
        }
        let w = self.origin(h2);
        let (f0, f1) = (h / 3, if o == NONE { NONE } else { o / 3 });
        let (x, c, d) = if o == NONE {
            (NONE, NONE, NONE)
        } else {
            let (o1, o2) = (next(o), prev(o));
            (
                self.origin(o2),
                self.opposite[o1 as usize],
                self.opposite[o2 as usize],
            )
        };
        if x == w {
            return false;
        }
        let mut ring_u = std::mem::take(&mut self.ring_u);
        let mut ring_v = std::mem::take(&mut self.ring_v);
        Self::ring(
            &self.opposite,
            self.vertex_halfedge[u as usize],
            &mut ring_u,
        );
        Self::ring(
            &self.opposite,
            self.vertex_halfedge[v as usize],
            &mut ring_v,
        );
        // The shape rules first: on meshes with slivers they refuse most of what is refused.
        let shape = self.shape_after(&ring_u, &ring_v, u, v, p, f0, f1);
        if shape == Shape::Sliver {
            self.sliver_refusals += 1;
        }
        let allowed =
            shape == Shape::Kept && self.link_condition_holds(&ring_u, &ring_v, u, w, x, f0, f1);
        if allowed {
            // The faces of u become faces of v.
            for &g in &ring_u {
                self.triangles[(g / 3) as usize][(g % 3) as usize] = v;
            }
            self.pair(a, b);
            self.merged_into[f0 as usize] = if a != NONE { a / 3 } else { b / 3 };
            self.live_faces -= 1;
            self.vertex_halfedge[v as usize] = if b != NONE { b } else { next(a) };
            self.vertex_halfedge[w as usize] = if a != NONE { a } else { next(b) };
            if o != NONE {
                self.pair(c, d);
                self.merged_into[f1 as usize] = if c != NONE { c / 3 } else { d / 3 };
                self.live_faces -= 1;
                self.vertex_halfedge[x as usize] = if c != NONE { c } else { next(d) };
            }
            self.vertex_halfedge[u as usize] = NONE;
            let qu = self.quadrics[u as usize];
            self.quadrics[v as usize].add(&qu);
            self.positions[v as usize] = p;
            self.boundary[v as usize] |= self.boundary[u as usize];
            self.moved_in[u as usize] = pass;
            self.moved_in[v as usize] = pass;
            // The merged vertex's neighbours are the other corners of the two rings' faces.
            self.collapses += 1;
            self.touched[v as usize] = self.collapses;
            for &g in ring_u.iter().chain(&ring_v) {
                for y in [self.origin(next(g)), self.origin(prev(g))] {
                    self.touched[y as usize] = self.collapses;
                }
            }
        }
        self.ring_u = ring_u;
        self.ring_v = ring_v;
        allowed
    }

    /// Makes `a` and `b` opposites (either may be `NONE`, leaving the other on the boundary).
    fn pair(&mut self, a: u32, b: u32) {
        if a != NONE {
            self.opposite[a as usize] = b;
        }
        if b != NONE {
            self.opposite[b as usize] = a;
        }
    }

    /// Rules 1 and 4 for the edge `(u, v)` with apexes `w` and `x` (`NONE` on a boundary
    /// edge) and faces `f0`, `f1`, given the outgoing half-edges of `u` and of `v`.
    #[allow(clippy::too_many_arguments)]
    fn link_condition_holds(
        &mut self,
        ring_u: &[u32],
        ring_v: &[u32],
        u: u32,
        w: u32,
        x: u32,
        f0: u32,
        f1: u32,
    ) -> bool {
        self.check = self.check.wrapping_add(1);
        if self.check == 0 {
            self.mark.fill(0);
            self.check = 1;
        }
        let apexes_joined = |s: &Self, g: u32| {
            let f = g / 3;
            let (y, z) = (s.origin(next(g)), s.origin(prev(g)));
            f != f0 && f != f1 && ((y == w && z == x) || (y == x && z == w))
        };
        let mut joined_at_u = false;
        for &g in ring_u {
            // The two other corners of each face cover the neighbours of an open fan too.
            let (y, z) = (self.origin(next(g)), self.origin(prev(g)));
            self.mark[y as usize] = self.check;
            self.mark[z as usize] = self.check;
            joined_at_u |= x != NONE && apexes_joined(self, g);
        }
        let mut joined_at_v = false;
        for &g in ring_v {
            for y in [self.origin(next(g)), self.origin(prev(g))] {
                if y != u && y != w && y != x && self.mark[y as usize] == self.check {
                    return false;
                }
            }
            joined_at_v |= x != NONE && apexes_joined(self, g);
        }
        !(joined_at_u && joined_at_v)
    }

    /// Rules 5 and 6 for collapsing `u` and `v` into one vertex at `p`: no face of either
    /// ring that survives (all but `f0` and `f1`) turns or flattens, and the worst triangle
    /// quality among them is at least `min_quality` or no worse than the worst quality of
    /// the two rings before. The faces are checked in turn; the first that breaks a rule
    /// names it.
    #[allow(clippy::too_many_arguments)]
    fn shape_after(
        &self,
        ring_u: &[u32],
        ring_v: &[u32],
        u: u32,
        v: u32,
        p: DVec3,
        f0: u32,
        f1: u32,
    ) -> Shape {
        // Rule 6 as one floor for every surviving face, so that the first face under it
        // refuses; the rings' worst quality before is needed only once a face falls under
        // `min_quality`.
        let mut floor = self.min_quality;
        let mut before_known = false;
        for (ring, moved) in [(ring_u, u), (ring_v, v)] {
            for &g in ring {
                let f = g / 3;
                if f == f0 || f == f1 {
                    continue;
                }
                let t = self.triangles[f as usize];
                let corner = |v: u32| self.positions[v as usize];
                let [a, b, c] = t.map(corner);
                let normal = (b - a).cross(c - a);
                let [a, b, c] = t.map(|v| if v == moved { p } else { corner(v) });
                let moved_normal = (b - a).cross(c - a);
                let scale = normal.length_squared() * moved_normal.length_squared();
                if (scale > 0.0 && normal.dot(moved_normal) <= MIN_NORMAL_COS * scale.sqrt())
                    || (scale == 0.0 && normal != DVec3::ZERO)
                {
                    return Shape::Turned;
                }
                let q = quality(moved_normal, [a, b, c]);
                if q < floor && !before_known {
                    floor = floor.min(self.worst_quality(ring_u, ring_v));
                    before_known = true;
                }
                if q < floor {
                    return Shape::Sliver;
                }
            }
        }
        Shape::Kept
    }

    /// The worst triangle quality among the faces of the two rings.
    fn worst_quality(&self, ring_u: &[u32], ring_v: &[u32]) -> f64 {
        ring_u
            .iter()
            .chain(ring_v)
            .map(|&g| {
                let [a, b, c] =
                    self.triangles[(g / 3) as usize].map(|v| self.positions[v as usize]);
                quality((b - a).cross(c - a), [a, b, c])
            })
            .fold(f64::INFINITY, f64::min)
    }

    /// The proxy mesh of the live faces and the resolved face map.
    fn finish(self, input: &Mesh) -> Simplified {
        let nf = self.triangles.len();
        let mut new_face = vec![NONE; nf];
        let mut count = 0u32;
        for f in 0..nf as u32 {
            if self.is_live(f) {
                new_face[f as usize] = count;
                count += 1;
            }
        }
        let mut new_vertex = vec![NONE; self.positions.len()];
        for f in 0..nf as u32 {
            if self.is_live(f) {
                for &v in &self.triangles[f as usize] {
                    new_vertex[v as usize] = 0;
                }
            }
        }
        // The proxy's vertices in the input's order.
        let mut by_input = vec![NONE; self.positions.len()];
        for (v, &i) in self.input_vertex.iter().enumerate() {
            by_input[i as usize] = v as u32;
        }
        let mut positions = Vec::new();
        let mut vertex_source = Vec::new();
        for (i, &v) in by_input.iter().enumerate() {
            if new_vertex[v as usize] != NONE {
                new_vertex[v as usize] = positions.len() as u32;
                positions.push((self.positions[v as usize] + self.centre).as_vec3());
                vertex_source.push(input.vertex_source[i]);
            }
        }
        let mut triangles = Vec::with_capacity(count as usize);
        let mut opposite = Vec::with_capacity(3 * count as usize);
        let mut face_source = Vec::with_capacity(count as usize);
        for f in 0..nf {
            if new_face[f] == NONE {
                continue;
            }
            triangles.push(self.triangles[f].map(|v| new_vertex[v as usize]));
            face_source.push(input.face_source[f]);
            for h in 3 * f..3 * f + 3 {
                let o = self.opposite[h];
                opposite.push(if o == NONE {
                    NONE
                } else {
                    3 * new_face[(o / 3) as usize] + o % 3
                });
            }
        }
        // Each vertex's half-edge starts its fan: on the boundary, the one whose previous
        // half-edge has no opposite.
        let mut vertex_halfedge = vec![NONE; positions.len()];
        for h in 0..opposite.len() as u32 {
            let v = triangles[(h / 3) as usize][(h % 3) as usize] as usize;
            if vertex_halfedge[v] == NONE || opposite[prev(h) as usize] == NONE {
                vertex_halfedge[v] = h;
            }
        }
        let mut root = self.merged_into;
        for f in 0..nf {
            let mut r = f;
            while root[r] as usize != r {
                r = root[r] as usize;
            }
            let mut g = f;
            while root[g] as usize != r {
                let up = root[g] as usize;
                root[g] = r as u32;
                g = up;
            }
        }
        let face_map = root.iter().map(|&r| FaceId(new_face[r as usize])).collect();
        Simplified {
            mesh: Mesh {
                positions,
                triangles,
                opposite,
                vertex_halfedge,
                corner_uvs: None,
                face_source,
                vertex_source,
                coordinate_origin: input.coordinate_origin,
            },
            face_map,
        }
    }
}

/// What rules 5 and 6 make of a collapse.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Shape {
    /// Every surviving face keeps its orientation and the quality floor.
    Kept,
    /// A surviving face would turn or lose its area (rule 5).
    Turned,
    /// A surviving face would fall under the quality floor (rule 6).
    Sliver,
}

/// Triangle quality `4√3 · area / Σ edge²` of the triangle `[a, b, c]` whose (unnormalised)
/// normal is `normal`: 1 for an equilateral triangle, 0 for one without area.
#[inline]
fn quality(normal: DVec3, [a, b, c]: [DVec3; 3]) -> f64 {
    let edges = a.distance_squared(b) + b.distance_squared(c) + c.distance_squared(a);
    if edges > 0.0 {
        2.0 * 3f64.sqrt() * normal.length() / edges
    } else {
        0.0
    }
}

/// A sort key that orders costs as numbers: the bits of a non-negative `f32`; rounding
/// below zero counts as zero and a NaN as the most expensive.
fn cost_key(cost: f64) -> u32 {
    let c = cost as f32;
    if c.is_nan() {
        u32::MAX
    } else {
        c.max(0.0).to_bits()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::shapes;
    use glam::Vec3;

    fn build(soup: &crate::PolygonSoup) -> Mesh {
        let (mesh, report) = Mesh::from_soup(soup).expect("builds");
        assert!(report.is_clean(), "{}", report.summary());
        mesh
    }

    /// Checks what every result must satisfy: a valid mesh with the input's Euler
    /// characteristic, components and boundary loops, at most `target` faces (or more only
    /// where `reaches` is false), and a face map onto the proxy whose preimages are
    /// connected patches of the input containing the proxy face itself.
    fn check(input: &Mesh, s: &Simplified, target: usize, reaches: bool) {
        let proxy = &s.mesh;
        proxy.validate().expect("the proxy is a valid mesh");
        if reaches {
            assert!(
                proxy.num_faces() <= target && proxy.num_faces() + 1 >= target,
                "{} faces for a target of {target}",
                proxy.num_faces()
            );
        }
        assert_eq!(proxy.euler_characteristic(), input.euler_characteristic());
        assert_eq!(
            proxy.connected_components().0,
            input.connected_components().0
        );
        assert_eq!(proxy.boundary_loops().len(), input.boundary_loops().len());
        assert_eq!(s.face_map.len(), input.num_faces());
        assert!(s.face_map.iter().all(|p| p.idx() < proxy.num_faces()));
        // Preimages: each a connected patch of the input, by a search inside the patch.
        let mut members: Vec<Vec<usize>> = vec![Vec::new(); proxy.num_faces()];
        for (f, p) in s.face_map.iter().enumerate() {
            members[p.idx()].push(f);
        }
        let mut seen = vec![false; input.num_faces()];
        for (p, patch) in members.iter().enumerate() {
            assert!(!patch.is_empty(), "proxy face {p} has no input face");
            let mut stack = vec![patch[0]];
            seen[patch[0]] = true;
            let mut reached = 0;
            while let Some(f) = stack.pop() {
                reached += 1;
                for g in input.face_neighbours(FaceId::new(f)).into_iter().flatten() {
                    if !seen[g.idx()] && s.face_map[g.idx()].idx() == p {
                        seen[g.idx()] = true;
                        stack.push(g.idx());
                    }
                }
            }
            assert_eq!(
                reached,
                patch.len(),
                "proxy face {p}'s input faces fall apart"
            );
        }
        for f in 0..input.num_faces() {
            let p = proxy.triangles()[s.face_map[f].idx()];
            for g in input.face_neighbours(FaceId::new(f)).into_iter().flatten() {
                let q = proxy.triangles()[s.face_map[g.idx()].idx()];
                assert!(
                    p.iter().any(|v| q.contains(v)),
                    "faces {f} and {g} map apart"
                );
            }
        }
    }

    /// The largest distance of the points to the triangles of `mesh`, by brute force.
    fn distance_to_surface(points: &[Vec3], mesh: &Mesh) -> f64 {
        points
            .iter()
            .map(|&p| {
                (0..mesh.num_faces())
                    .map(|f| {
                        let [a, b, c] = mesh.face_positions(FaceId::new(f));
                        point_triangle_distance(p.as_dvec3(), [a, b, c].map(|q| q.as_dvec3()))
                    })
                    .fold(f64::INFINITY, f64::min)
            })
            .fold(0.0, f64::max)
    }

    /// Distance from `p` to a triangle: to its plane where the foot lies inside, else to
    /// the nearest edge.
    fn point_triangle_distance(p: DVec3, [a, b, c]: [DVec3; 3]) -> f64 {
        let n = (b - a).cross(c - a);
        let inside = [(a, b), (b, c), (c, a)]
            .iter()
            .all(|&(s, e)| (e - s).cross(p - s).dot(n) >= 0.0);
        if inside && n != DVec3::ZERO {
            return (p - a).dot(n).abs() / n.length();
        }
        [(a, b), (b, c), (c, a)]
            .iter()
            .map(|&(s, e)| {
                let t = ((p - s).dot(e - s) / (e - s).length_squared()).clamp(0.0, 1.0);
                p.distance(s + (e - s) * t)
            })
            .fold(f64::INFINITY, f64::min)
    }

    fn max_edge(mesh: &Mesh) -> f64 {
        mesh.edges()
            .map(|h| mesh.edge_length(h))
            .fold(0.0, f64::max)
    }

    #[test]
    fn sphere_reaches_the_target_and_stays_on_the_sphere() {
        let input = build(&shapes::icosphere(5));
        let s = simplify(&input, 1000).unwrap();
        check(&input, &s, 1000, true);
        assert_eq!(s.mesh.genus(), Some(0));
        // 1000 faces of a unit sphere have edges of about 0.17, whose sagitta is about
        // 0.0036: both ways, the surfaces must lie within 0.01 of each other.
        let off_sphere = s
            .mesh
            .positions()
            .iter()
            .map(|p| (f64::from(p.length()) - 1.0).abs())
            .fold(0.0, f64::max);
        assert!(
            off_sphere < 0.01,
            "a proxy vertex {off_sphere} off the sphere"
        );
        let to_proxy = distance_to_surface(input.positions(), &s.mesh);
        assert!(to_proxy < 0.01, "an input vertex {to_proxy} from the proxy");
        // Each input face ends in a proxy face nearby.
        let reach = 2.0 * max_edge(&s.mesh);
        for (f, p) in s.face_map.iter().enumerate() {
            let d = input
                .face_centroid(FaceId::new(f))
                .distance(s.mesh.face_centroid(*p));
            assert!(f64::from(d) < reach, "face {f} maps {d} away");
        }
    }

    #[test]
    fn torus_keeps_its_genus_and_shape() {
        let (r_major, r_minor) = (1.0f32, 0.35f32);
        let input = build(&shapes::torus(80, 40, r_major, r_minor));
        let s = simplify(&input, 800).unwrap();
        check(&input, &s, 800, true);
        assert_eq!(s.mesh.genus(), Some(1));
        // Distance to the torus surface, from its implicit form.
        let off = s
            .mesh
            .positions()
            .iter()
            .map(|p| {
                let ring = (p.x * p.x + p.y * p.y).sqrt() - r_major;
                f64::from(((ring * ring + p.z * p.z).sqrt() - r_minor).abs())
            })
            .fold(0.0, f64::max);
        // 800 faces over the torus's 13.8 units of area: edges of about 0.2, whose sagitta
        // on the tube (radius 0.35) is about 0.014.
        assert!(off < 0.02, "a proxy vertex {off} off the torus");
        let to_proxy = distance_to_surface(input.positions(), &s.mesh);
        assert!(to_proxy < 0.02, "an input vertex {to_proxy} from the proxy");
    }

    #[test]
    fn genus_four_asset_keeps_its_genus() {
        let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../../assets/genus4.obj");
        let input = build(&crate::io::read(std::path::Path::new(path)).unwrap());
        let s = simplify(&input, 400).unwrap();
        check(&input, &s, 400, true);
        assert_eq!(s.mesh.genus(), Some(4));
    }

    #[test]
    fn open_grid_keeps_its_boundary_in_place() {
        let input = build(&shapes::grid(40, 40));
        let s = simplify(&input, 200).unwrap();
        check(&input, &s, 200, true);
        let proxy = &s.mesh;
        assert!(proxy.positions().iter().all(|p| p.z == 0.0));
        assert!((proxy.area() - 1.0).abs() < 1e-6, "area {}", proxy.area());
        let on_side = |x: f32| x.abs() < 1e-6 || (x - 1.0).abs() < 1e-6;
        let loops = proxy.boundary_loops();
        let mut length = 0.0;
        for &h in &loops[0] {
            let p = proxy.positions()[proxy.origin(h).idx()];
            assert!(
                on_side(p.x) || on_side(p.y),
                "boundary vertex {p} left the square"
            );
            length += proxy.edge_length(h);
        }
        // Corners kept and every boundary vertex on a side: the perimeter is the square's.
        // A corner may come back from the quadric's solve off by a rounding error (about
        // 1e-16, not rounded away in f32 near 0).
        assert!((length - 4.0).abs() < 1e-5, "perimeter {length}");
        for corner in [[0., 0.], [1., 0.], [1., 1.], [0., 1.]] {
            let c = Vec3::new(corner[0], corner[1], 0.0);
            assert!(
                proxy.positions().iter().any(|p| p.distance(c) < 1e-6),
                "corner {c} lost"
            );
        }
    }

    #[test]
    fn several_components_and_boundaries_simplify_together() {
        let mut soup = shapes::icosphere(3);
        let mut add = |part: crate::PolygonSoup, offset: Vec3| {
            let base = soup.positions.len() as u32;
            soup.positions
                .extend(part.positions.iter().map(|&p| p + offset));
            for p in 0..part.num_polygons() {
                let corners: Vec<u32> = part.polygon(p).iter().map(|&v| v + base).collect();
                soup.push_polygon(&corners);
            }
        };
        add(shapes::torus(30, 12, 1.0, 0.3), Vec3::new(4.0, 0.0, 0.0));
        add(shapes::grid(12, 12), Vec3::new(0.0, 4.0, 0.0));
        let (input, _) = Mesh::from_soup(&soup).unwrap();
        assert_eq!(input.connected_components().0, 3);
        let target = input.num_faces() / 5;
        let s = simplify(&input, target).unwrap();
        check(&input, &s, target, true);
    }

    #[test]
    fn faces_without_area_are_simplified_through() {
        // Vertex (4, 4) of a grid moved to the middle of the edge from (4, 3) to (5, 4), so
        // that the face on those three has no area (the builder keeps such faces); eighths
        // are exact in f32.
        let mut soup = shapes::grid(8, 8);
        soup.positions[4 * 9 + 4] = Vec3::new(0.5625, 0.4375, 0.0);
        let (input, report) = Mesh::from_soup(&soup).unwrap();
        assert_eq!(report.zero_area_faces, 1);
        let s = simplify(&input, 20).unwrap();
        check(&input, &s, 20, true);
    }

    #[test]
    fn the_shape_rule_gives_way_to_the_target() {
        // Taken as far down as it goes, this torus reaches 24 faces where every collapse
        // left would make a face worse than the floor and than the faces around its edge;
        // with rule 6 then dropped, rules 1–5 let it go on (to 18 faces; a torus needs at
        // least 14).
        let input = build(&shapes::torus(30, 12, 1.0, 0.3));
        let s = simplify(&input, 1).unwrap();
        check(&input, &s, 1, false);
        assert!(s.mesh.num_faces() < 24, "{} faces", s.mesh.num_faces());
        assert!(s.mesh.num_faces() >= 14, "{} faces", s.mesh.num_faces());
        assert_eq!(s.mesh.genus(), Some(1));
    }

    /// A torus (radii 1 and 0.35) polygonised by marching tetrahedra at grid step `h`: its
    /// triangles have the slivers of a marching-cubes scan. The box ends at `x = x_min`:
    /// at -1.5 the torus is closed, at 0 only half of it is there, open at two loops.
    fn marching_torus(h: f32, x_min: f32) -> Mesh {
        let field = |p: Vec3| {
            let ring = (p.x * p.x + p.y * p.y).sqrt() - 1.0;
            (ring * ring + p.z * p.z).sqrt() - 0.35
        };
        let (lo, hi) = (Vec3::new(x_min, -1.5, -0.5), Vec3::new(1.5, 1.5, 0.5));
        let (positions, triangles) = crate::implicit::polygonise(&field, lo, hi, h);
        Mesh::from_triangles(positions, &triangles).unwrap().0
    }

    fn face_quality(mesh: &Mesh, f: usize) -> f64 {
        let [a, b, c] = mesh.face_positions(FaceId::new(f)).map(|p| p.as_dvec3());
        quality((b - a).cross(c - a), [a, b, c])
    }

    #[test]
    fn a_marching_tetrahedra_torus_sheds_its_slivers_on_the_way_to_its_target() {
        // Rule 6 lets a collapse keep the slivers around its edge, and on this input, a
        // fifth of whose faces are slivers, that stalls the passes: the floor falls to the
        // input's worst quality, and the cheap collapses of the slivers' short edges leave
        // few of them, none worse than the input's worst.
        let input = marching_torus(0.05, -1.5);
        let quality = |mesh: &Mesh| -> Vec<f64> {
            (0..mesh.num_faces())
                .map(|f| face_quality(mesh, f))
                .collect()
        };
        let slivers = |mesh: &Mesh| quality(mesh).iter().filter(|&&q| q < MIN_QUALITY).count();
        let worst = |mesh: &Mesh| quality(mesh).into_iter().fold(f64::INFINITY, f64::min);
        let n = input.num_faces();
        assert!(
            slivers(&input) * 10 > n,
            "{} of {n} under the floor",
            slivers(&input)
        );
        let mut work = Decimation::new(&input);
        work.run(2000);
        assert_eq!(work.min_quality, worst(&input), "the floor did not fall");
        let s = work.finish(&input);
        check(&input, &s, 2000, true);
        assert_eq!(s.mesh.genus(), Some(1));
        let left = slivers(&s.mesh);
        assert!(
            left * 100 < 2000,
            "{left} of 2000 proxy faces under the floor"
        );
        // Rounded to f32, the corners can move a face's quality by about 1e-6.
        assert!(
            worst(&s.mesh) >= worst(&input) - 1e-4,
            "worse than the input's worst"
        );
    }

    #[test]
    fn an_edge_remembered_as_refused_is_refused_again() {
        // Stopped on the way down, with rule 6's floor held at MIN_QUALITY (as on an input
        // without slivers, no pass stalls it) and many edges remembered as refused: each,
        // tried now against the rules, must be refused. The open half torus has fans that
        // end on the boundary.
        for x_min in [-1.5, 0.0] {
            let input = marching_torus(0.05, x_min);
            assert_eq!(
                input.boundary_loops().len(),
                if x_min < 0.0 { 0 } else { 2 }
            );
            let mut work = Decimation::new(&input);
            work.input_floor = MIN_QUALITY;
            work.run(input.num_faces() / 3);
            assert_eq!(work.min_quality, MIN_QUALITY, "x from {x_min}");
            let mut remembered = 0;
            for f in 0..work.triangles.len() as u32 {
                if !work.is_live(f) {
                    continue;
                }
                for h in 3 * f..3 * f + 3 {
                    let o = work.opposite[h as usize];
                    let (u, v) = (work.origin(h), work.origin(next(h)));
                    if (o != NONE && o < h) || !work.still_refused(h, u, v) {
                        continue;
                    }
                    remembered += 1;
                    let (_, p) = work.plan(h);
                    assert!(
                        !work.try_collapse(h, p, u32::MAX),
                        "x from {x_min}: edge {h} is allowed now"
                    );
                }
            }
            assert!(
                remembered > 500,
                "x from {x_min}: {remembered} edges remembered as refused"
            );
        }
    }

    #[test]
    fn a_tetrahedron_cannot_go_lower() {
        let p = [[0., 0., 0.], [1., 0., 0.], [0., 1., 0.], [0., 0., 1.]].map(Vec3::from_array);
        let (input, _) =
            Mesh::from_triangles(p.to_vec(), &[[0, 2, 1], [0, 1, 3], [1, 2, 3], [0, 3, 2]])
                .unwrap();
        let s = simplify(&input, 1).unwrap();
        check(&input, &s, 1, false);
        assert_eq!(s.mesh.num_faces(), 4);
        // A single triangle has nothing to collapse either.
        let (one, _) = Mesh::from_triangles(p[..3].to_vec(), &[[0, 1, 2]]).unwrap();
        assert_eq!(simplify(&one, 1).unwrap().mesh.num_faces(), 1);
    }

    #[test]
    fn a_target_above_the_face_count_changes_nothing() {
        let input = build(&shapes::icosphere(1));
        let s = simplify(&input, 80).unwrap();
        assert_eq!(s.mesh.triangles(), input.triangles());
        assert_eq!(s.mesh.positions(), input.positions());
        assert!(s.face_map.iter().enumerate().all(|(f, p)| p.idx() == f));
    }

    #[test]
    fn bad_input_is_refused_with_the_reason() {
        let input = build(&shapes::icosphere(1));
        let zero = simplify(&input, 0).unwrap_err().to_string();
        assert!(zero.contains("target of 0 faces"), "{zero}");
        let empty = simplify(&Mesh::default(), 10).unwrap_err().to_string();
        assert!(empty.contains("no faces"), "{empty}");
    }

    #[test]
    fn quadric_minimiser_is_the_corner_of_three_planes() {
        let mut q = Quadric::default();
        for (n, d) in [(DVec3::X, -1.0), (DVec3::Y, -2.0), (DVec3::Z, 3.0)] {
            q.add(&Quadric::plane(n, d, 2.0));
        }
        let p = q.minimiser().unwrap();
        assert!(p.distance(DVec3::new(1.0, 2.0, -3.0)) < 1e-12, "{p}");
        assert!(q.eval(p).abs() < 1e-12);
        // 2 · (1² + 1² + 1²) at one unit off along every axis.
        assert!((q.eval(p + DVec3::ONE) - 6.0).abs() < 1e-12);
        // Two planes leave a line of minima: no single point.
        let mut line = Quadric::plane(DVec3::X, 0.0, 1.0);
        line.add(&Quadric::plane(DVec3::Y, 0.0, 1.0));
        assert_eq!(line.minimiser(), None);
    }
}
