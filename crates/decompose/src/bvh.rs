//! A bounding-volume hierarchy over a mesh's triangles, for casting rays (the shape diameter
//! of [`crate::thickness`]).
//!
//! # Build
//!
//! Top down over the triangles' centroids, as a binary tree first. Each node is split on the
//! axis where its centroids spread most, at the best of 15 planes between 16 equal bins by
//! the surface-area heuristic (cost of a split: `area(left)·count(left) +
//! area(right)·count(right)`); a node of at most [`LEAF_SIZE`] triangles, or one of at most
//! `4·LEAF_SIZE` that no plane makes cheaper than testing all its triangles, is a leaf. Bins
//! make the build `O(n log n)` with a small constant and no sort. The two halves of a range
//! of more than [`PARALLEL_BUILD`] triangles are built on the thread pool at once, which
//! gives the same tree. Triangles whose corners are collinear are left out: a ray cannot
//! hit them.
//!
//! The binary tree is then collapsed into a 4-wide one: each wide node takes a binary node's
//! children and, while it has fewer than four, replaces its inner child of largest surface
//! area by that child's two children.
//!
//! # Layout
//!
//! A wide node holds its four children's boxes coordinate by coordinate (`lo.x` of the four
//! children in one 4-lane vector, and so on), so that one ray meets all four boxes in a few
//! SIMD operations; 128 bytes, two cache lines. An unused slot has an empty box placed at
//! infinity, which no ray enters. A leaf's triangles are stored in packets of four, also
//! coordinate by coordinate, in Möller–Trumbore's form (one corner and the two edge vectors
//! from it), so one ray meets four triangles at once; a packet's unused lanes are
//! degenerate triangles that nothing hits. Positions are taken in the frame where the mesh's
//! bounding box is centred on the origin with a unit diagonal ([`Bvh::to_local`]), as the
//! dual graph does, so f32 keeps its precision at any scale and offset.
//!
//! # Queries
//!
//! [`Bvh::first_hit`] finds the nearest triangle a ray meets within a distance, skipping one
//! face (the one the ray starts on). From each wide node it enters the children whose boxes
//! the ray meets before the best hit so far, nearest first: the others wait on a stack with
//! their entry distance and are dropped, without a second box test, when a hit nearer than
//! that distance has been found. The packet test does the scalar Möller–Trumbore's
//! operations in the same order lane by lane, so a hit's distance is the scalar test's to
//! the bit. [`Bvh::first_hit_with`] does the same with a caller's stack, so that casting
//! many rays allocates nothing per ray, and [`Bvh::first_hits_with`] walks [`STREAMS`] rays
//! from one origin side by side, a node of each in turn: one ray's walk is a chain of
//! dependent reads and tests, and interleaving lets the processor overlap the chains.
//!
//! The children met at a wide node are written to the stack farthest first from a table
//! indexed by which lanes were met and which lane's entry is nearer than which, with no
//! branch on their number or order, and the walk goes straight on to the nearest.

use glam::{BVec4A, DVec3, Vec3, Vec3A, Vec4, Vec4Swizzles};

/// The most triangles a binary leaf holds before the surface-area heuristic is consulted.
pub const LEAF_SIZE: usize = 4;

/// Bins of centroid position tried per split.
const BINS: usize = 16;

/// Children per wide node, and triangles per packet.
const WIDTH: usize = 4;

/// A node of the binary tree during the build: its box, and either its first triangle and
/// count (a leaf) or its first child's index (the second follows it) and a count of zero.
#[derive(Clone, Copy, Debug)]
struct BinaryNode {
    lo: Vec3A,
    hi: Vec3A,
    first: u32,
    count: u32,
}

/// A node of the 4-wide hierarchy. Slot `i` is a leaf of `packets[i]` packets from packet
/// `child[i]` on when `packets[i] > 0`, and otherwise the wide node `child[i]` (or unused,
/// with a box no ray enters).
#[derive(Clone, Copy, Debug)]
struct WideNode {
    /// The children's boxes' lower (`bounds[0]`) and upper (`bounds[1]`) corners, x, y and
    /// z, one lane per child.
    bounds: [[Vec4; 3]; 2],
    child: [u32; WIDTH],
    packets: [u32; WIDTH],
}

/// Four triangles in Möller–Trumbore's form, coordinate by coordinate: corner `a`, edges
/// `e1 = b − a` and `e2 = c − a`, one lane per triangle.
#[derive(Clone, Copy, Debug)]
struct Packet {
    a: [Vec4; 3],
    e1: [Vec4; 3],
    e2: [Vec4; 3],
    /// The face of each lane; [`PADDING`] for an unused (degenerate) lane.
    face: [u32; WIDTH],
}

/// The face number of a packet's unused lanes.
const PADDING: u32 = u32::MAX;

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

/// A node waiting to be visited: its slot's contents and the distance at which the ray
/// enters its box.
#[derive(Clone, Copy, Debug, Default)]
struct Pending {
    t: f32,
    child: u32,
    packets: u32,
}

/// The traversal stack of [`Bvh::first_hit_with`], kept by a caller that casts many rays
/// so that its storage is reused.
#[derive(Clone, Debug, Default)]
pub struct TraversalStack(Vec<Pending>);

/// A bounding-volume hierarchy over the triangles of a mesh.
#[derive(Clone, Debug)]
pub struct Bvh {
    nodes: Vec<WideNode>,
    packets: Vec<Packet>,
    /// The faces of the stored triangles, in leaf order.
    faces: Vec<u32>,
    /// The wide tree's depth (0 for a lone root).
    depth: usize,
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

/// A triangle during the build, in Möller–Trumbore's form.
#[derive(Clone, Copy, Debug)]
struct Triangle {
    a: Vec3A,
    e1: Vec3A,
    e2: Vec3A,
    face: u32,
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
        let boxes: Vec<Aabb> = prims.iter().map(triangle_box).collect();
        let mut order: Vec<u32> = (0..prims.len() as u32).collect();
        let binary = build_binary(&prims, &boxes, &mut order, 0);
        let mut bvh = Bvh {
            nodes: Vec::with_capacity(binary.len() / 3 + 1),
            packets: Vec::with_capacity(prims.len() / 2 + 1),
            faces: Vec::with_capacity(prims.len()),
            depth: 0,
            centre,
            scale,
        };
        bvh.widen(&binary, &prims, &order);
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
        self.faces.iter().copied()
    }

    /// A stack for [`Bvh::first_hit_with`].
    pub fn traversal_stack(&self) -> TraversalStack {
        TraversalStack::default()
    }

    /// Triangles in the hierarchy (collinear ones are left out).
    pub fn num_triangles(&self) -> usize {
        self.faces.len()
    }

    /// Collapses the binary tree into wide nodes and stores the leaves' triangles in packets,
    /// depth first so that a subtree's triangles lie together.
    fn widen(&mut self, binary: &[BinaryNode], prims: &[Triangle], order: &[u32]) {
        let Some(root) = binary.first() else {
            return;
        };
        self.nodes.push(EMPTY_NODE);
        let roots: Vec<usize> = if root.count > 0 {
            vec![0]
        } else {
            vec![root.first as usize, root.first as usize + 1]
        };
        let mut pending = vec![(0usize, 0usize, roots)];
        while let Some((wide, depth, mut slots)) = pending.pop() {
            self.depth = self.depth.max(depth);
            // Open the inner child of largest area while there is room.
            while slots.len() < WIDTH {
                let widest = slots
                    .iter()
                    .enumerate()
                    .filter(|&(_, &b)| binary[b].count == 0)
                    .map(|(i, &b)| (i, half_area(&binary[b])))
                    .max_by(|x, y| x.1.total_cmp(&y.1));
                let Some((i, _)) = widest else {
                    break;
                };
                let first = binary[slots[i]].first as usize;
                slots[i] = first;
                slots.push(first + 1);
            }
            let mut node = EMPTY_NODE;
            for (i, &b) in slots.iter().enumerate() {
                let n = &binary[b];
                for axis in 0..3 {
                    node.bounds[0][axis][i] = n.lo[axis];
                    node.bounds[1][axis][i] = n.hi[axis];
                }
                if n.count > 0 {
                    let range = &order[n.first as usize..(n.first + n.count) as usize];
                    node.child[i] = self.packets.len() as u32;
                    node.packets[i] = self.push_leaf(prims, range);
                } else {
                    node.child[i] = self.nodes.len() as u32;
                    self.nodes.push(EMPTY_NODE);
                    pending.push((
                        node.child[i] as usize,
                        depth + 1,
                        vec![n.first as usize, n.first as usize + 1],
                    ));
                }
            }
            self.nodes[wide] = node;
        }
    }

    /// Stores a leaf's triangles in packets; returns how many.
    fn push_leaf(&mut self, prims: &[Triangle], range: &[u32]) -> u32 {
        for chunk in range.chunks(WIDTH) {
            let mut packet = EMPTY_PACKET;
            for (lane, &i) in chunk.iter().enumerate() {
                let t = &prims[i as usize];
                for axis in 0..3 {
                    packet.a[axis][lane] = t.a[axis];
                    packet.e1[axis][lane] = t.e1[axis];
                    packet.e2[axis][lane] = t.e2[axis];
                }
                packet.face[lane] = t.face;
                self.faces.push(t.face);
            }
            self.packets.push(packet);
        }
        range.len().div_ceil(WIDTH) as u32
    }

    /// The nearest triangle, other than face `skip`, that the ray from `origin` along the
    /// unit vector `dir` meets at a distance in `(0, t_max)`. Both are in the local frame.
    pub fn first_hit(&self, origin: Vec3, dir: Vec3, t_max: f32, skip: u32) -> Option<Hit> {
        self.first_hit_with(&mut TraversalStack::default(), origin, dir, t_max, skip)
    }

    /// [`Bvh::first_hit`] with the caller's stack (see the module docs).
    pub fn first_hit_with(
        &self,
        stack: &mut TraversalStack,
        origin: Vec3,
        dir: Vec3,
        t_max: f32,
        skip: u32,
    ) -> Option<Hit> {
        let room = self.stack_room();
        let stack = stack.reserve(room);
        let mut walk = self.walk(origin, dir, t_max, skip, 0);
        while walk.live {
            self.step(&mut walk, stack);
        }
        walk.best
    }

    /// [`Bvh::first_hit`] of rays from one origin along each of `dirs`, in order, into
    /// `out` (cleared first). The rays are walked [`STREAMS`] at a time, a node of each in
    /// turn, so that the processor overlaps one ray's memory reads and arithmetic with the
    /// others' instead of waiting on each in turn.
    pub fn first_hits_with(
        &self,
        stack: &mut TraversalStack,
        origin: Vec3,
        dirs: &[Vec3],
        t_max: f32,
        skip: u32,
        out: &mut Vec<Option<Hit>>,
    ) {
        out.clear();
        let room = self.stack_room();
        let stack = stack.reserve(STREAMS * room);
        for group in dirs.chunks(STREAMS) {
            let mut walks: [Walk; STREAMS] = std::array::from_fn(|i| {
                let mut walk =
                    self.walk(origin, group[i.min(group.len() - 1)], t_max, skip, i * room);
                walk.live &= i < group.len();
                walk
            });
            while walks.iter().any(|w| w.live) {
                for walk in walks.iter_mut() {
                    if walk.live {
                        self.step(walk, stack);
                    }
                }
            }
            out.extend(walks[..group.len()].iter().map(|w| w.best));
        }
    }

    /// Stack entries one ray may need: each wide node leaves at most three siblings
    /// waiting, and a visit writes four entries past the top, so 4·(depth + 2).
    fn stack_room(&self) -> usize {
        WIDTH * (self.depth + 2)
    }

    /// A walk from the root, its stack from entry `base` on.
    fn walk(&self, origin: Vec3, dir: Vec3, t_max: f32, skip: u32, base: usize) -> Walk {
        Walk {
            ray: Ray::new(origin, dir),
            skip,
            base,
            top: 0,
            // The root is a wide node (a lone leaf sits in its first slot).
            child: 0,
            packets: 0,
            best: None,
            t_best: t_max,
            live: !self.nodes.is_empty(),
        }
    }

    /// Visits the walk's node and moves it to the next one it must visit: from a wide node
    /// to the nearest child met, leaving the others met waiting; from a leaf (or a node
    /// none of whose children is met) to the nearest waiting node that the ray enters
    /// before the best hit. The walk ends when none is left.
    #[inline(always)]
    fn step(&self, w: &mut Walk, stack: &mut [Pending]) {
        if w.packets == 0 {
            // Write the children met, farthest first, without a branch on their number or
            // order.
            let node = &self.nodes[w.child as usize];
            let (near, mask) = w.ray.enter(node, w.t_best);
            let hits = mask.bitmask() as usize;
            let order = PUSH_ORDER[hits << 6 | nearer_pairs(near)];
            let near: [f32; WIDTH] = near.into();
            let at = w.base + w.top;
            for p in 0..WIDTH {
                let lane = (order >> (2 * p)) as usize & 3;
                stack[at + p] = Pending {
                    t: near[lane],
                    child: node.child[lane],
                    packets: node.packets[lane],
                };
            }
            let met = hits.count_ones() as usize;
            if met > 0 {
                // Go straight to the nearest (written last), leaving the others.
                let nearest = (order >> (2 * (met - 1))) as usize & 3;
                w.top += met - 1;
                (w.child, w.packets) = (node.child[nearest], node.packets[nearest]);
                return;
            }
        } else {
            let first = w.child as usize;
            for packet in &self.packets[first..first + w.packets as usize] {
                if let Some(hit) = w.ray.intersect(packet, w.t_best, w.skip) {
                    w.t_best = hit.t;
                    w.best = Some(hit);
                }
            }
        }
        while w.top > 0 {
            w.top -= 1;
            let next = stack[w.base + w.top];
            if next.t < w.t_best {
                (w.child, w.packets) = (next.child, next.packets);
                return;
            }
        }
        w.live = false;
    }
}

/// Rays walked together by [`Bvh::first_hits_with`].
pub const STREAMS: usize = 4;

/// One ray's walk through the hierarchy (see [`Bvh::step`]).
struct Walk {
    ray: Ray,
    skip: u32,
    /// Where its part of the stack starts; it holds `top` entries.
    base: usize,
    top: usize,
    /// The node to visit next, as a slot holds it.
    child: u32,
    packets: u32,
    best: Option<Hit>,
    t_best: f32,
    /// Whether a node is left to visit.
    live: bool,
}

impl TraversalStack {
    /// The stack with at least `room` entries.
    fn reserve(&mut self, room: usize) -> &mut [Pending] {
        if self.0.len() < room {
            self.0.resize(room, Pending::default());
        }
        &mut self.0
    }
}

/// Which of a wide node's lanes are nearer than which, as six bits for [`PUSH_ORDER`]: bit
/// 0 `t₀ < t₁`, 1 `t₁ < t₂`, 2 `t₂ < t₃`, 3 `t₀ < t₂`, 4 `t₁ < t₃`, 5 `t₀ < t₃`.
#[inline]
fn nearer_pairs(t: Vec4) -> usize {
    let next = t.yzwx();
    let after_next = t.zwxy();
    let m1 = t.cmplt(next).bitmask() as usize;
    let m2 = t.cmplt(after_next).bitmask() as usize;
    let m3 = next.cmplt(t).bitmask() as usize;
    (m1 & 7) | (m2 & 3) << 3 | (m3 >> 3 & 1) << 5
}

/// Whether lane `i` counts as nearer than lane `j` by [`nearer_pairs`]'s bits: the lower
/// lane when its distance is smaller, the higher one on a tie (a total order).
const fn nearer(pairs: usize, i: usize, j: usize) -> bool {
    let (lo, hi, flip) = if i < j { (i, j, false) } else { (j, i, true) };
    let bit = match (lo, hi) {
        (0, 1) => 0,
        (1, 2) => 1,
        (2, 3) => 2,
        (0, 2) => 3,
        (1, 3) => 4,
        _ => 5,
    };
    let lo_nearer = pairs >> bit & 1 == 1;
    lo_nearer != flip
}

/// For each set of lanes met (four bits) and [`nearer_pairs`] (six bits), the lanes met
/// from farthest to nearest, two bits each from the lowest; the remaining places hold
/// lane 0 (written past the stack's top and never read).
const PUSH_ORDER: [u8; 1024] = {
    let mut table = [0u8; 1024];
    let mut index = 0;
    while index < 1024 {
        let (hits, pairs) = (index >> 6, index & 63);
        let mut order = 0u8;
        let mut lane = 0;
        while lane < WIDTH {
            if hits >> lane & 1 == 1 {
                // Its place: how many lanes met it is nearer than.
                let mut place = 0;
                let mut other = 0;
                while other < WIDTH {
                    if other != lane && hits >> other & 1 == 1 && nearer(pairs, lane, other) {
                        place += 1;
                    }
                    other += 1;
                }
                order |= (lane as u8) << (2 * place);
            }
            lane += 1;
        }
        table[index] = order;
        index += 1;
    }
    table
};

/// A wide node with every slot unused: boxes at infinity, which no ray enters (every
/// coordinate's entry and exit distances are both infinite, of the direction's sign).
const EMPTY_NODE: WideNode = WideNode {
    bounds: [[Vec4::INFINITY; 3]; 2],
    child: [0; WIDTH],
    packets: [0; WIDTH],
};

/// A packet of degenerate triangles (zero edges: the determinant is zero), which nothing
/// hits.
const EMPTY_PACKET: Packet = Packet {
    a: [Vec4::ZERO; 3],
    e1: [Vec4::ZERO; 3],
    e2: [Vec4::ZERO; 3],
    face: [PADDING; WIDTH],
};

/// A ray spread over four lanes, for testing four boxes or triangles at once.
struct Ray {
    origin: [Vec4; 3],
    dir: [Vec4; 3],
    /// The direction's reciprocal, clamped to finite values: a zero coordinate gives
    /// `±f32::MAX`, so that a box plane through the origin gives distance 0 rather than NaN.
    inv: [Vec4; 3],
    /// Per axis, which of a box's corners (0 lower, 1 upper) the ray meets first: the lower
    /// where the direction's coordinate is positive.
    near: [usize; 3],
    dir3: Vec3A,
}

impl Ray {
    fn new(origin: Vec3, dir: Vec3) -> Self {
        let inv = dir
            .recip()
            .clamp(Vec3::splat(-f32::MAX), Vec3::splat(f32::MAX));
        Ray {
            origin: [0, 1, 2].map(|i| Vec4::splat(origin[i])),
            dir: [0, 1, 2].map(|i| Vec4::splat(dir[i])),
            inv: [0, 1, 2].map(|i| Vec4::splat(inv[i])),
            near: [0, 1, 2].map(|i| usize::from(inv[i] < 0.0)),
            dir3: dir.into(),
        }
    }

    /// The distances at which the ray enters the node's four boxes, and which it enters
    /// before `t_max` (slab test). Per axis the ray crosses the plane of the corner it meets
    /// first before the other's, so the entry is the latest first crossing and the exit the
    /// earliest second one.
    #[inline]
    fn enter(&self, node: &WideNode, t_max: f32) -> (Vec4, BVec4A) {
        let t = |axis: usize, corner: usize| {
            (node.bounds[corner][axis] - self.origin[axis]) * self.inv[axis]
        };
        let [nx, ny, nz] = self.near;
        let near = t(0, nx).max(t(1, ny)).max(t(2, nz)).max(Vec4::ZERO);
        let far = t(0, 1 - nx)
            .min(t(1, 1 - ny))
            .min(t(2, 1 - nz))
            .min(Vec4::splat(t_max));
        (near, near.cmple(far))
    }

    /// Möller–Trumbore on the packet's four triangles: the nearest hit in `(0, t_max)` of a
    /// face other than `skip` (the first lane of the nearest on a tie, as a sweep would
    /// find). Each lane does the scalar test's operations in its order.
    #[inline]
    fn intersect(&self, tri: &Packet, t_max: f32, skip: u32) -> Option<Hit> {
        let (d, e1, e2) = (&self.dir, &tri.e1, &tri.e2);
        // p = dir × e2, det = e1 · p
        let p = [
            d[1] * e2[2] - d[2] * e2[1],
            d[2] * e2[0] - d[0] * e2[2],
            d[0] * e2[1] - d[1] * e2[0],
        ];
        let det = e1[0] * p[0] + e1[1] * p[1] + e1[2] * p[2];
        let inv_det = Vec4::ONE / det;
        let s = [0, 1, 2].map(|i| self.origin[i] - tri.a[i]);
        let u = (s[0] * p[0] + s[1] * p[1] + s[2] * p[2]) * inv_det;
        // q = s × e1
        let q = [
            s[1] * e1[2] - s[2] * e1[1],
            s[2] * e1[0] - s[0] * e1[2],
            s[0] * e1[1] - s[1] * e1[0],
        ];
        let v = (d[0] * q[0] + d[1] * q[1] + d[2] * q[2]) * inv_det;
        let t = (e2[0] * q[0] + e2[1] * q[1] + e2[2] * q[2]) * inv_det;
        let mask = det.cmpne(Vec4::ZERO)
            & u.cmpge(Vec4::ZERO)
            & u.cmple(Vec4::ONE)
            & v.cmpge(Vec4::ZERO)
            & (u + v).cmple(Vec4::ONE)
            & t.cmpgt(Vec4::ZERO)
            & t.cmplt(Vec4::splat(t_max));
        let mut bits = mask.bitmask();
        if bits == 0 {
            return None;
        }
        let t: [f32; WIDTH] = t.into();
        let mut best: Option<(f32, usize)> = None;
        while bits != 0 {
            let lane = bits.trailing_zeros() as usize;
            bits &= bits - 1;
            if tri.face[lane] != skip && best.is_none_or(|(b, _)| t[lane] < b) {
                best = Some((t[lane], lane));
            }
        }
        let (t, lane) = best?;
        let e1 = Vec3A::new(e1[0][lane], e1[1][lane], e1[2][lane]);
        let e2 = Vec3A::new(e2[0][lane], e2[1][lane], e2[2][lane]);
        Some(Hit {
            t,
            face: tri.face[lane],
            from_behind: e1.cross(e2).dot(self.dir3) > 0.0,
        })
    }
}

/// Half the surface area of a binary node's box.
fn half_area(n: &BinaryNode) -> f32 {
    Aabb { lo: n.lo, hi: n.hi }.half_area()
}

/// Ranges of more triangles than this are split on two threads, their halves built apart.
const PARALLEL_BUILD: usize = 8192;

/// The binary tree over `order` (whose first entry is triangle `offset` of the leaf order):
/// splits nodes until every leaf is small or cannot be split for less. Node 0 is the root;
/// `order` ends in leaf order. A large range's two halves are built at once on the thread
/// pool and their nodes renumbered after the root and its two children; the tree is the
/// same as one built in one sweep.
fn build_binary(
    prims: &[Triangle],
    boxes: &[Aabb],
    order: &mut [u32],
    offset: usize,
) -> Vec<BinaryNode> {
    if order.len() > PARALLEL_BUILD {
        let (bounds, centroids) = range_bounds(prims, boxes, order);
        if let Some(mid) = split_plane(prims, boxes, order, &bounds, &centroids) {
            let (l, r) = order.split_at_mut(mid);
            let (left, right) = rayon::join(
                || build_binary(prims, boxes, l, offset),
                || build_binary(prims, boxes, r, offset + mid),
            );
            let root = BinaryNode {
                lo: bounds.lo,
                hi: bounds.hi,
                first: 1,
                count: 0,
            };
            // Left node i ≥ 1 goes to i + 2, right node i ≥ 1 to i + left.len() + 1.
            let shift = |n: &BinaryNode, by: usize| BinaryNode {
                first: if n.count == 0 {
                    n.first + by as u32
                } else {
                    n.first
                },
                ..*n
            };
            let (by_left, by_right) = (2, left.len() + 1);
            let mut nodes = Vec::with_capacity(left.len() + right.len() + 1);
            nodes.push(root);
            nodes.push(shift(&left[0], by_left));
            nodes.push(shift(&right[0], by_right));
            nodes.extend(left[1..].iter().map(|n| shift(n, by_left)));
            nodes.extend(right[1..].iter().map(|n| shift(n, by_right)));
            return nodes;
        }
    }
    let mut nodes = Vec::with_capacity(2 * order.len() / LEAF_SIZE + 1);
    if order.is_empty() {
        return nodes;
    }
    let placeholder = BinaryNode {
        lo: Vec3A::ZERO,
        hi: Vec3A::ZERO,
        first: 0,
        count: 0,
    };
    nodes.push(placeholder);
    let mut pending = vec![(0usize, 0usize, order.len())];
    while let Some((node, start, end)) = pending.pop() {
        let range = &mut order[start..end];
        let (bounds, centroids) = range_bounds(prims, boxes, range);
        nodes[node].lo = bounds.lo;
        nodes[node].hi = bounds.hi;
        match split_plane(prims, boxes, range, &bounds, &centroids) {
            Some(mid) => {
                let left = nodes.len();
                nodes.push(placeholder);
                nodes.push(placeholder);
                nodes[node].first = left as u32;
                nodes[node].count = 0;
                pending.push((left, start, start + mid));
                pending.push((left + 1, start + mid, end));
            }
            None => {
                nodes[node].first = (offset + start) as u32;
                nodes[node].count = (end - start) as u32;
            }
        }
    }
    nodes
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

#[cfg(test)]
mod tests {
    use super::*;
    use halfedge::{Mesh, shapes};

    /// The scalar Möller–Trumbore test: the distance in `(0, t_max)` at which the ray meets
    /// the triangle.
    fn intersect(
        a: Vec3A,
        e1: Vec3A,
        e2: Vec3A,
        origin: Vec3A,
        dir: Vec3A,
        t_max: f32,
    ) -> Option<f32> {
        let p = dir.cross(e2);
        let det = e1.dot(p);
        if det == 0.0 {
            return None;
        }
        let inv_det = 1.0 / det;
        let s = origin - a;
        let u = s.dot(p) * inv_det;
        if !(0.0..=1.0).contains(&u) {
            return None;
        }
        let q = s.cross(e1);
        let v = dir.dot(q) * inv_det;
        if v < 0.0 || u + v > 1.0 {
            return None;
        }
        let t = e2.dot(q) * inv_det;
        (t > 0.0 && t < t_max).then_some(t)
    }

    /// The nearest hit by testing every stored triangle with the scalar test, for comparison.
    fn brute_force(
        bvh: &Bvh,
        origin: Vec3,
        dir: Vec3,
        t_max: f32,
        skip: u32,
    ) -> Option<(f32, u32)> {
        let mut best: Option<(f32, u32)> = None;
        for packet in &bvh.packets {
            for lane in 0..WIDTH {
                let face = packet.face[lane];
                if face == skip || face == PADDING {
                    continue;
                }
                let corner = |v: &[Vec4; 3]| Vec3A::new(v[0][lane], v[1][lane], v[2][lane]);
                let limit = best.map_or(t_max, |b| b.0);
                if let Some(t) = intersect(
                    corner(&packet.a),
                    corner(&packet.e1),
                    corner(&packet.e2),
                    origin.into(),
                    dir.into(),
                    limit,
                ) {
                    best = Some((t, face));
                }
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
            // The same face at the same distance, to the bit.
            assert_eq!(
                got.map(|g| (g.0.to_bits(), g.1)),
                want.map(|w| (w.0.to_bits(), w.1)),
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

    #[test]
    fn rays_walked_together_meet_what_each_meets_alone() {
        let (mesh, _) = Mesh::from_soup(&shapes::torus(32, 16, 1.0, 0.35)).expect("torus");
        let bvh = Bvh::new(mesh.positions(), mesh.triangles());
        let mut stack = bvh.traversal_stack();
        let mut hits = Vec::new();
        for f in (0..mesh.num_faces()).step_by(7) {
            let face = halfedge::FaceId::new(f);
            let origin = bvh.to_local(mesh.face_centroid(face));
            let inward = -mesh.face_normal(face);
            let (u, v) = inward.any_orthonormal_pair();
            // 2·STREAMS + 1 rays: full groups and a short one.
            let dirs: Vec<Vec3> = (0..2 * STREAMS + 1)
                .map(|i| (inward + 0.3 * (i as f32 * u - v)).normalize())
                .collect();
            bvh.first_hits_with(&mut stack, origin, &dirs, 1.0, f as u32, &mut hits);
            assert_eq!(hits.len(), dirs.len());
            for (d, hit) in dirs.iter().zip(&hits) {
                assert_eq!(*hit, bvh.first_hit(origin, *d, 1.0, f as u32));
            }
        }
    }

    #[test]
    fn the_push_order_lists_the_lanes_met_farthest_first() {
        let mut state = 99u64;
        for round in 0..4000 {
            state = state
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            // Few distinct values, so that ties are common.
            let t: [f32; WIDTH] = std::array::from_fn(|i| ((state >> (8 * i + 8)) % 3) as f32);
            let hits = round % 16;
            let order = PUSH_ORDER[hits << 6 | nearer_pairs(Vec4::from_array(t))];
            let met = hits.count_ones() as usize;
            let lanes: Vec<usize> = (0..met).map(|p| (order >> (2 * p)) as usize & 3).collect();
            let mut sorted = lanes.clone();
            sorted.sort_unstable();
            sorted.dedup();
            assert_eq!(sorted.len(), met, "{t:?} {hits:b}: {lanes:?}");
            assert!(lanes.iter().all(|&l| hits & (1 << l) != 0));
            assert!(
                lanes.windows(2).all(|w| t[w[0]] >= t[w[1]]),
                "{t:?}: {lanes:?}"
            );
        }
    }

    #[test]
    fn a_tree_built_in_parallel_halves_finds_the_same_hits() {
        // More triangles than PARALLEL_BUILD, so the top splits are built on two threads.
        let (mesh, _) = Mesh::from_soup(&shapes::icosphere(5)).expect("sphere");
        assert!(mesh.num_faces() > 2 * PARALLEL_BUILD);
        let bvh = Bvh::new(mesh.positions(), mesh.triangles());
        assert_eq!(bvh.num_triangles(), mesh.num_faces());
        let mut leaf_order: Vec<u32> = bvh.faces_in_leaf_order().collect();
        leaf_order.sort_unstable();
        assert!(leaf_order.iter().enumerate().all(|(i, &f)| f == i as u32));
        for f in (0..mesh.num_faces()).step_by(97) {
            let face = halfedge::FaceId::new(f);
            let origin = bvh.to_local(mesh.face_centroid(face));
            let dir = (-mesh.face_normal(face) + Vec3::new(0.3, -0.2, 0.1)).normalize();
            let got = bvh
                .first_hit(origin, dir, 1.0, f as u32)
                .map(|h| (h.t.to_bits(), h.face));
            let want = brute_force(&bvh, origin, dir, 1.0, f as u32).map(|w| (w.0.to_bits(), w.1));
            assert_eq!(got, want, "from face {f}");
        }
    }
}
