//! A bounding-volume hierarchy over a mesh's triangles, for casting rays (the shape diameter
//! of [`crate::thickness`]).
//!
//! # Build
//!
//! Top down over the triangles' centroids. Each node is split on the axis where its centroids
//! spread most, at the best of 15 planes between 16 equal bins by the surface-area heuristic
//! (cost of a split: `area(left)·count(left) + area(right)·count(right)`); a node of at most
//! [`LEAF_SIZE`] triangles, or one that no plane makes cheaper than testing all its
//! triangles, is a leaf. Bins make the build `O(n log n)` with a small constant and no sort.
//! Triangles whose corners are collinear are left out: a ray cannot hit them.
//!
//! # Layout
//!
//! Nodes are 32 bytes in one array, the two children of a node side by side; the triangles
//! are stored in leaf order as one corner and two edge vectors (Möller–Trumbore's form), so a
//! leaf's triangles are read in one sweep. Positions are taken in the frame where the mesh's
//! bounding box is centred on the origin with a unit diagonal ([`Bvh::to_local`]), as the
//! dual graph does, so f32 keeps its precision at any scale and offset.
//!
//! # Queries
//!
//! [`Bvh::first_hit`] finds the nearest triangle a ray meets within a distance, skipping one
//! face (the one the ray starts on), nearer child first with an explicit stack.

use glam::{DVec3, Vec3, Vec3A};

/// The most triangles a leaf holds.
pub const LEAF_SIZE: usize = 4;

/// Bins of centroid position tried per split.
const BINS: usize = 16;

/// A node: its box, and either its first triangle and count (a leaf) or its first child's
/// index and a count of zero.
#[derive(Clone, Copy, Debug)]
struct Node {
    lo: Vec3A,
    hi: Vec3A,
    first: u32,
    count: u32,
}

/// A triangle in Möller–Trumbore's form: corner `a`, edges `e1 = b − a` and `e2 = c − a`.
#[derive(Clone, Copy, Debug)]
struct Triangle {
    a: Vec3A,
    e1: Vec3A,
    e2: Vec3A,
    face: u32,
}

/// The nearest triangle a ray meets.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Hit {
    /// Distance along the (unit) ray, in the hierarchy's local frame.
    pub t: f32,
    /// The face hit.
    pub face: u32,
    /// Whether the ray meets the face from behind (the face's normal, by its corner order,
    /// points along the ray): from inside a consistently oriented closed surface.
    pub from_behind: bool,
}

/// A bounding-volume hierarchy over the triangles of a mesh.
#[derive(Clone, Debug)]
pub struct Bvh {
    nodes: Vec<Node>,
    triangles: Vec<Triangle>,
    centre: DVec3,
    scale: f64,
}

/// An axis-aligned box during the build.
#[derive(Clone, Copy, Debug)]
struct Aabb {
    lo: Vec3A,
    hi: Vec3A,
}

impl Aabb {
    const EMPTY: Aabb = Aabb {
        lo: Vec3A::splat(f32::INFINITY),
        hi: Vec3A::splat(f32::NEG_INFINITY),
    };

    fn grow(&mut self, p: Vec3A) {
        self.lo = self.lo.min(p);
        self.hi = self.hi.max(p);
    }

    fn merge(&mut self, o: &Aabb) {
        self.lo = self.lo.min(o.lo);
        self.hi = self.hi.max(o.hi);
    }

    /// Half the surface area (the heuristic compares areas only).
    fn half_area(&self) -> f32 {
        let d = (self.hi - self.lo).max(Vec3A::ZERO);
        d.x * d.y + d.y * d.z + d.z * d.x
    }
}

impl Bvh {
    /// Builds the hierarchy over `triangles` (corner indices into `positions`).
    pub fn new(positions: &[Vec3], triangles: &[[u32; 3]]) -> Self {
        let (centre, scale) = unit_frame(positions);
        let local = |v: u32| -> Vec3A {
            ((positions[v as usize].as_dvec3() - centre) * scale)
                .as_vec3()
                .into()
        };
        let mut prims: Vec<Triangle> = Vec::with_capacity(triangles.len());
        for (f, t) in triangles.iter().enumerate() {
            let [a, b, c] = t.map(local);
            let (e1, e2) = (b - a, c - a);
            if e1.cross(e2) != Vec3A::ZERO {
                prims.push(Triangle {
                    a,
                    e1,
                    e2,
                    face: f as u32,
                });
            }
        }
        let mut bvh = Bvh {
            nodes: Vec::with_capacity(2 * prims.len() / LEAF_SIZE + 1),
            triangles: Vec::new(),
            centre,
            scale,
        };
        let boxes: Vec<Aabb> = prims.iter().map(triangle_box).collect();
        let mut order: Vec<u32> = (0..prims.len() as u32).collect();
        bvh.build(&prims, &boxes, &mut order);
        bvh.triangles = order.iter().map(|&i| prims[i as usize]).collect();
        bvh
    }

    /// A point of the mesh's frame in the hierarchy's local frame.
    pub fn to_local(&self, p: Vec3) -> Vec3 {
        ((p.as_dvec3() - self.centre) * self.scale).as_vec3()
    }

    /// Model units per local unit: the mesh's bounding-box diagonal.
    pub fn local_unit(&self) -> f64 {
        1.0 / self.scale
    }

    /// The faces of the hierarchy's triangles in leaf order, where neighbours in the list are
    /// near in space: rays cast in this order reuse the nodes and triangles the last ones read.
    pub fn faces_in_leaf_order(&self) -> impl Iterator<Item = u32> + '_ {
        self.triangles.iter().map(|t| t.face)
    }

    /// Triangles in the hierarchy (collinear ones are left out).
    pub fn num_triangles(&self) -> usize {
        self.triangles.len()
    }

    /// Splits nodes until every leaf is small or cannot be split for less.
    fn build(&mut self, prims: &[Triangle], boxes: &[Aabb], order: &mut [u32]) {
        if prims.is_empty() {
            return;
        }
        self.nodes.push(Node {
            lo: Vec3A::ZERO,
            hi: Vec3A::ZERO,
            first: 0,
            count: 0,
        });
        let mut pending = vec![(0usize, 0usize, order.len())];
        while let Some((node, start, end)) = pending.pop() {
            let range = &mut order[start..end];
            let (bounds, centroids) = range_bounds(prims, boxes, range);
            self.nodes[node].lo = bounds.lo;
            self.nodes[node].hi = bounds.hi;
            match split_plane(prims, boxes, range, &bounds, &centroids) {
                Some(mid) => {
                    let left = self.nodes.len();
                    self.nodes.push(Node {
                        lo: Vec3A::ZERO,
                        hi: Vec3A::ZERO,
                        first: 0,
                        count: 0,
                    });
                    self.nodes.push(Node {
                        lo: Vec3A::ZERO,
                        hi: Vec3A::ZERO,
                        first: 0,
                        count: 0,
                    });
                    self.nodes[node].first = left as u32;
                    self.nodes[node].count = 0;
                    pending.push((left, start, start + mid));
                    pending.push((left + 1, start + mid, end));
                }
                None => {
                    self.nodes[node].first = start as u32;
                    self.nodes[node].count = (end - start) as u32;
                }
            }
        }
    }

    /// The nearest triangle, other than face `skip`, that the ray from `origin` along the
    /// unit vector `dir` meets at a distance in `(0, t_max)`. Both are in the local frame.
    pub fn first_hit(&self, origin: Vec3, dir: Vec3, t_max: f32, skip: u32) -> Option<Hit> {
        if self.nodes.is_empty() {
            return None;
        }
        let (origin, dir) = (Vec3A::from(origin), Vec3A::from(dir));
        let inv = dir.recip();
        let mut best: Option<Hit> = None;
        let mut t_best = t_max;
        let mut stack = [0u32; 64];
        let mut depth = 0usize;
        let mut node = 0usize;
        slab(&self.nodes[0], origin, inv, t_best)?;
        loop {
            let n = self.nodes[node];
            if n.count > 0 {
                let first = n.first as usize;
                for tri in &self.triangles[first..first + n.count as usize] {
                    if tri.face == skip {
                        continue;
                    }
                    if let Some(t) = intersect(tri, origin, dir, t_best) {
                        t_best = t;
                        let from_behind = tri.e1.cross(tri.e2).dot(dir) > 0.0;
                        best = Some(Hit {
                            t,
                            face: tri.face,
                            from_behind,
                        });
                    }
                }
            } else {
                let (l, r) = (n.first as usize, n.first as usize + 1);
                let tl = slab(&self.nodes[l], origin, inv, t_best);
                let tr = slab(&self.nodes[r], origin, inv, t_best);
                match (tl, tr) {
                    (Some(a), Some(b)) => {
                        let (near, far) = if a <= b { (l, r) } else { (r, l) };
                        if depth < stack.len() {
                            stack[depth] = far as u32;
                            depth += 1;
                        }
                        node = near;
                        continue;
                    }
                    (Some(_), None) => {
                        node = l;
                        continue;
                    }
                    (None, Some(_)) => {
                        node = r;
                        continue;
                    }
                    (None, None) => {}
                }
            }
            // Pop the next node whose box the ray still meets before the best hit.
            loop {
                if depth == 0 {
                    return best;
                }
                depth -= 1;
                let candidate = stack[depth] as usize;
                if slab(&self.nodes[candidate], origin, inv, t_best).is_some() {
                    node = candidate;
                    break;
                }
            }
        }
    }
}

/// The centre of the positions' bounding box and the scale that gives it a unit diagonal.
fn unit_frame(positions: &[Vec3]) -> (DVec3, f64) {
    let mut lo = DVec3::splat(f64::INFINITY);
    let mut hi = DVec3::splat(f64::NEG_INFINITY);
    for p in positions {
        lo = lo.min(p.as_dvec3());
        hi = hi.max(p.as_dvec3());
    }
    if positions.is_empty() {
        return (DVec3::ZERO, 1.0);
    }
    let diagonal = (hi - lo).length();
    let scale = if diagonal > 0.0 && diagonal.is_finite() {
        1.0 / diagonal
    } else {
        1.0
    };
    ((lo + hi) * 0.5, scale)
}

fn triangle_box(t: &Triangle) -> Aabb {
    let mut b = Aabb::EMPTY;
    b.grow(t.a);
    b.grow(t.a + t.e1);
    b.grow(t.a + t.e2);
    b
}

fn centroid(t: &Triangle) -> Vec3A {
    t.a + (t.e1 + t.e2) / 3.0
}

/// The box of a range's triangles and the box of their centroids.
fn range_bounds(prims: &[Triangle], boxes: &[Aabb], range: &[u32]) -> (Aabb, Aabb) {
    let mut bounds = Aabb::EMPTY;
    let mut centroids = Aabb::EMPTY;
    for &i in range {
        bounds.merge(&boxes[i as usize]);
        centroids.grow(centroid(&prims[i as usize]));
    }
    (bounds, centroids)
}

/// Where to split a node's range (the count on the left, after partitioning the range in
/// place), or `None` for a leaf.
fn split_plane(
    prims: &[Triangle],
    boxes: &[Aabb],
    range: &mut [u32],
    bounds: &Aabb,
    centroids: &Aabb,
) -> Option<usize> {
    let n = range.len();
    if n <= LEAF_SIZE {
        return None;
    }
    let extent = centroids.hi - centroids.lo;
    let axis = if extent.x >= extent.y && extent.x >= extent.z {
        0
    } else if extent.y >= extent.z {
        1
    } else {
        2
    };
    if extent[axis] <= 0.0 {
        // Every centroid at one point: split the range in halves so the tree stays shallow.
        return Some(n / 2);
    }
    let bin_of = |i: u32| -> usize {
        let c = centroid(&prims[i as usize])[axis];
        (((c - centroids.lo[axis]) / extent[axis] * BINS as f32) as usize).min(BINS - 1)
    };
    let mut counts = [0usize; BINS];
    let mut bin_boxes = [Aabb::EMPTY; BINS];
    for &i in range.iter() {
        let b = bin_of(i);
        counts[b] += 1;
        bin_boxes[b].merge(&boxes[i as usize]);
    }
    // Areas and counts of every left and right side, by sweeps from both ends.
    let mut right_area = [0.0f32; BINS];
    let mut right_count = [0usize; BINS];
    let mut acc = Aabb::EMPTY;
    let mut count = 0;
    for b in (1..BINS).rev() {
        acc.merge(&bin_boxes[b]);
        count += counts[b];
        right_area[b] = acc.half_area();
        right_count[b] = count;
    }
    let mut best = (f32::INFINITY, 0usize);
    let mut acc = Aabb::EMPTY;
    let mut count = 0;
    for b in 0..BINS - 1 {
        acc.merge(&bin_boxes[b]);
        count += counts[b];
        if count == 0 || right_count[b + 1] == 0 {
            continue;
        }
        let cost = acc.half_area() * count as f32 + right_area[b + 1] * right_count[b + 1] as f32;
        if cost < best.0 {
            best = (cost, b + 1);
        }
    }
    let leaf_cost = bounds.half_area() * n as f32;
    if best.0 >= leaf_cost && n <= 4 * LEAF_SIZE {
        return None;
    }
    if !best.0.is_finite() {
        return Some(n / 2);
    }
    let mut mid = 0;
    for j in 0..n {
        if bin_of(range[j]) < best.1 {
            range.swap(j, mid);
            mid += 1;
        }
    }
    Some(mid)
}

/// The distance at which the ray enters the node's box, if it does before `t_max`.
#[inline]
fn slab(node: &Node, origin: Vec3A, inv: Vec3A, t_max: f32) -> Option<f32> {
    let t0 = (node.lo - origin) * inv;
    let t1 = (node.hi - origin) * inv;
    let near = t0.min(t1).max_element().max(0.0);
    let far = t0.max(t1).min_element().min(t_max);
    (near <= far).then_some(near)
}

/// Möller–Trumbore: the distance in `(0, t_max)` at which the ray meets the triangle.
#[inline]
fn intersect(tri: &Triangle, origin: Vec3A, dir: Vec3A, t_max: f32) -> Option<f32> {
    let p = dir.cross(tri.e2);
    let det = tri.e1.dot(p);
    if det == 0.0 {
        return None;
    }
    let inv_det = 1.0 / det;
    let s = origin - tri.a;
    let u = s.dot(p) * inv_det;
    if !(0.0..=1.0).contains(&u) {
        return None;
    }
    let q = s.cross(tri.e1);
    let v = dir.dot(q) * inv_det;
    if v < 0.0 || u + v > 1.0 {
        return None;
    }
    let t = tri.e2.dot(q) * inv_det;
    (t > 0.0 && t < t_max).then_some(t)
}

#[cfg(test)]
mod tests {
    use super::*;
    use halfedge::{Mesh, shapes};

    /// The nearest hit by testing every triangle, for comparison.
    fn brute_force(
        bvh: &Bvh,
        origin: Vec3,
        dir: Vec3,
        t_max: f32,
        skip: u32,
    ) -> Option<(f32, u32)> {
        let mut best: Option<(f32, u32)> = None;
        for tri in &bvh.triangles {
            if tri.face == skip {
                continue;
            }
            let limit = best.map_or(t_max, |b| b.0);
            if let Some(t) = intersect(tri, origin.into(), dir.into(), limit) {
                best = Some((t, tri.face));
            }
        }
        best
    }

    #[test]
    fn hits_agree_with_testing_every_triangle() {
        let (mesh, _) = Mesh::from_soup(&shapes::torus(48, 24, 1.0, 0.35)).expect("torus");
        let bvh = Bvh::new(mesh.positions(), mesh.triangles());
        assert_eq!(bvh.num_triangles(), mesh.num_faces());
        let mut state = 12345u64;
        let mut next = || {
            state = state
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            ((state >> 40) as f32 / (1u64 << 24) as f32) * 2.0 - 1.0
        };
        let mut hits = 0;
        for _ in 0..2000 {
            let origin = Vec3::new(next(), next(), next()) * 0.4;
            let dir = Vec3::new(next(), next(), next()).normalize_or(Vec3::X);
            let got = bvh
                .first_hit(origin, dir, 2.0, u32::MAX)
                .map(|h| (h.t, h.face));
            let want = brute_force(&bvh, origin, dir, 2.0, u32::MAX);
            assert_eq!(
                got.map(|g| g.1),
                want.map(|w| w.1),
                "from {origin} along {dir}"
            );
            hits += got.is_some() as usize;
        }
        assert!(hits > 200, "only {hits} of 2000 rays met the torus");
    }

    #[test]
    fn a_ray_from_inside_a_sphere_meets_it_from_behind_at_its_radius() {
        let mut soup = shapes::icosphere(4);
        soup.positions.iter_mut().for_each(|p| *p *= 2.0);
        let (mesh, _) = Mesh::from_soup(&soup).expect("sphere");
        let bvh = Bvh::new(mesh.positions(), mesh.triangles());
        let origin = bvh.to_local(Vec3::ZERO);
        for dir in [
            Vec3::X,
            Vec3::Y,
            Vec3::NEG_Z,
            Vec3::new(1.0, 1.0, 1.0).normalize(),
        ] {
            let hit = bvh
                .first_hit(origin, dir, 1.0, u32::MAX)
                .expect("a ray from the centre meets the sphere");
            let radius = hit.t as f64 * bvh.local_unit();
            assert!((radius - 2.0).abs() < 0.01, "{radius}");
            assert!(hit.from_behind);
        }
    }

    #[test]
    fn an_empty_or_degenerate_mesh_is_never_hit() {
        let bvh = Bvh::new(&[Vec3::ZERO, Vec3::X, Vec3::X * 2.0], &[[0, 1, 2]]);
        assert_eq!(bvh.num_triangles(), 0);
        assert!(
            bvh.first_hit(Vec3::new(0.0, 1.0, 0.0), Vec3::NEG_Y, 10.0, u32::MAX)
                .is_none()
        );
    }
}
