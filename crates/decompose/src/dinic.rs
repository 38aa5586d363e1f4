//! Maximum flow and minimum cut by Dinic's algorithm.
//!
//! The boundary between two patches (ALGORITHM.md §5) is the minimum cut of a flow
//! network on the fuzzy faces between them. Dinic's algorithm alternates two phases
//! until the sink is unreachable: a breadth-first search builds the *level graph* of
//! shortest augmenting paths, then a depth-first search saturates every one of them
//! (a *blocking flow*).
//!
//! The breadth-first search runs backwards from the sink, labelling every node with
//! its residual distance *to* the sink, and stops as soon as the source is labelled:
//! no node farther from the sink than the source lies on a shortest path. An arc
//! `u → v` is then in the level graph when it has residual capacity and
//! `dist(u) = dist(v) + 1`, so the depth-first search from the source only ever walks
//! arcs of shortest source–sink paths: every node it enters leads to the sink until a
//! push saturates an arc, and a node found to be a dead end is never entered again in
//! the phase (its current-arc pointer is exhausted).
//!
//! Both phases run on flat arrays in CSR order (the arcs leaving a node are
//! contiguous; heads, reverse-arc positions and residuals in separate arrays) and reuse
//! their buffers across phases. Each arc's head carries two flag bits, whether the arc
//! and whether its reverse are open (residual above the tolerance), kept in step with
//! the residuals at every push: the searches, which only ask "is this arc open?", read
//! one `u32` per arc and leave the f64 residuals to the arcs of an augmenting path.
//! Labels carry a per-phase base, so a new phase needs no clearing pass: a label below the
//! current base is stale. The depth-first search is
//! iterative, with a current-arc pointer per node, so a network of millions of nodes
//! needs no deep stack.
//!
//! # Cost on long grids
//!
//! A network whose augmenting paths must wind (the bench's 316 × 316 grids with the source
//! on one side and the sink on the other) needs many phases: 1,659 on the grid with
//! capacities in (0.5, 1], the s–t distance growing from 317 to about 2,330, and 820 on the
//! one with capacities in (0, 1]. Each level search labels some 99% of the nodes before it
//! reaches the source, so the searches are about 60% of the time and the blocking flows the
//! rest. On the development machine that is 2.0–2.7 s and 1.0–1.4 s, against 5.9–7.3 s and
//! 2.2–3.1 s for PyMaxflow's Boykov–Kolmogorov on the same grids in the same session
//! (`benches/bk_baseline.py`).
//!
//! Only about 14% of the nodes a level search labels lie on a shortest source–sink path
//! (23 million of the 164 million labels over the 1,659 phases of the (0.5, 1] grid; 11.5 of
//! 80 million on the other). Four ways to label fewer, and one to label faster, were measured
//! and not kept:
//! - Repairing the previous phase's labels: a third of them change every phase, so a repair
//!   costs about a fresh search.
//! - A search from the source directed at the sink (A* under a potential kept consistent
//!   from phase to phase, refreshed by a full search every few phases). It takes 5× fewer
//!   nodes than a full search right after a refresh. But the nodes it takes are scattered
//!   over the network, where the full search sweeps the rows in memory order, and each one
//!   costs about five times as much, in cache misses and the bucket queue.
//! - Pruning the search from the sink with lower bounds on the distance from the source
//!   (from a search from the source every few phases, tightened by each phase's labels).
//!   It labels 2–3× fewer nodes, but each of those again costs about twice as much. Within
//!   the noise of the development machine, it ran no faster than the full search.
//! - A bidirectional search, from both ends at once, the smaller frontier first. Nearly every
//!   node lies within the source–sink distance of both ends, so the two searches together
//!   label as many nodes as the one from the sink (164.0 against 164.5 million).
//! - Marking the labelled nodes in a bitmap during the search and writing the labels in a
//!   second pass over the queue, to keep the search's working set in the L1 cache. It was
//!   10–20% slower: the bitmap's read-modify-write chains cost more than the label stores.
//!
//! Networks with a short source–sink distance take fewer phases: a grid with terminal arcs
//! at every node, or the boundary bands of a decomposition (those of the 1,000,000-face
//! bench have 30,000–190,000 nodes and take 100–600 phases each).
//!
//! # Infinite capacities
//!
//! [`INFINITE_CAPACITY`] is `f64::INFINITY` rather than a large finite sentinel: a
//! sentinel either overflows the flow total when many such arcs are summed or, if
//! small enough not to, can be exceeded by a legitimate finite cut. IEEE arithmetic
//! keeps an infinite residual infinite under `∞ − b` and `∞ + b` for finite `b`, so
//! such arcs behave exactly as uncuttable ones as long as no push is itself infinite.
//! A push is the minimum residual along a source–sink path, so it is infinite only when
//! every arc of that path is: then no finite cut exists, and [`FlowNetwork::max_flow`]
//! returns `f64::INFINITY` at once instead of pushing.

/// The capacity of an arc that no cut may sever (`f64::INFINITY`; see the module docs).
pub const INFINITE_CAPACITY: f64 = f64::INFINITY;

/// Residuals at or below this fraction of the largest finite capacity count as zero:
/// a push subtracts a bottleneck that was itself a difference of f64 sums, which can
/// leave a residue of a few ulps that would otherwise be chased as a "path".
const RELATIVE_EPSILON: f64 = 1e-12;

/// The node bits of a packed head.
const NODE_MASK: u32 = (1 << 30) - 1;
/// Set in `head[a]` when arc `a` has residual capacity above the tolerance.
const OPEN: u32 = 1 << 31;
/// Set in `head[a]` when the reverse of arc `a` has residual capacity above the tolerance.
const REVERSE_OPEN: u32 = 1 << 30;

/// The packed head of an arc entering `node`, with residual `forward` and reverse
/// residual `backward`.
fn pack(node: u32, forward: f64, backward: f64, epsilon: f64) -> u32 {
    node | if forward > epsilon { OPEN } else { 0 }
        | if backward > epsilon { REVERSE_OPEN } else { 0 }
}

/// A flow network with non-negative f64 capacities, built arc by arc.
///
/// Nodes are `0..num_nodes`. Each [`add_edge`](Self::add_edge) adds a pair of mutually
/// reverse residual arcs, so an undirected arc of capacity `c` is `add_edge(u, v, c, c)`
/// and a directed one is `add_edge(u, v, c, 0.0)`.
#[derive(Clone, Debug)]
pub struct FlowNetwork {
    num_nodes: usize,
    /// The edges as added: `(u, v, capacity u→v, capacity v→u)`.
    edges: Vec<(u32, u32, f64, f64)>,
    /// The residual graph over the first `residual.edges` edges; rebuilt lazily when
    /// edges are added, carrying over the residuals of the edges already in it.
    residual: Residual,
    /// Per node: `base + distance to the sink` in the current phase's level graph; a
    /// value below `base` is a label of an earlier phase (the node is unlabelled).
    label: Vec<u32>,
    /// The label of the sink in the current phase; grows by `num_nodes + 1` per phase
    /// so that every earlier label is below it.
    base: u32,
    /// Per node: the next arc to try in the blocking-flow search.
    cursor: Vec<u32>,
    queue: Vec<u32>,
    /// Arcs of the current search path.
    path: Vec<u32>,
    /// Per arc of `path`: the smallest residual from the source up to and including it.
    bottleneck: Vec<f64>,
}

/// The residual graph in CSR order.
#[derive(Clone, Debug, Default)]
struct Residual {
    /// Number of edges of [`FlowNetwork::edges`] this graph holds.
    edges: usize,
    /// `num_nodes + 1` row starts: the arcs leaving `u` are `offsets[u]..offsets[u + 1]`.
    offsets: Vec<u32>,
    /// Per arc: the node it enters (the low 30 bits), with the [`OPEN`] and
    /// [`REVERSE_OPEN`] flags.
    head: Vec<u32>,
    /// Per arc: the position of its reverse arc.
    reverse: Vec<u32>,
    /// Per arc: the residual capacity.
    residual: Vec<f64>,
    /// Per node id of the caller: its position in the rows (the order of a
    /// breadth-first search from the sink, so that the per-phase searches, which
    /// sweep out from the sink too, touch memory mostly in order).
    rank: Vec<u32>,
    /// Position of the `u → v` arc of each edge.
    edge_arc: Vec<u32>,
    /// Residuals `<= epsilon` are treated as saturated.
    epsilon: f64,
}

impl Residual {
    /// Lays `edges` out in CSR order, rows in breadth-first order from `root` over
    /// all arcs (then the nodes it does not reach, in id order). Edges already in
    /// `old` keep their residuals, so adding arcs after a `max_flow` continues from the
    /// flow already found.
    fn build(
        num_nodes: usize,
        edges: &[(u32, u32, f64, f64)],
        old: &Residual,
        root: u32,
    ) -> Residual {
        // Adjacency by caller ids, for the ordering search.
        let mut degree_start = vec![0u32; num_nodes + 1];
        for &(u, v, _, _) in edges {
            degree_start[u as usize + 1] += 1;
            degree_start[v as usize + 1] += 1;
        }
        for i in 0..num_nodes {
            degree_start[i + 1] += degree_start[i];
        }
        let num_arcs = 2 * edges.len();
        let mut neighbours = vec![0u32; num_arcs];
        let mut fill = degree_start[..num_nodes].to_vec();
        for &(u, v, _, _) in edges {
            neighbours[fill[u as usize] as usize] = v;
            fill[u as usize] += 1;
            neighbours[fill[v as usize] as usize] = u;
            fill[v as usize] += 1;
        }
        let mut rank = vec![u32::MAX; num_nodes];
        let mut order = Vec::with_capacity(num_nodes);
        let mut next = 0;
        for start in std::iter::once(root).chain(0..num_nodes as u32) {
            if rank[start as usize] != u32::MAX {
                continue;
            }
            rank[start as usize] = order.len() as u32;
            order.push(start);
            while let Some(&u) = order.get(next) {
                next += 1;
                let row = degree_start[u as usize] as usize..degree_start[u as usize + 1] as usize;
                for &v in &neighbours[row] {
                    if rank[v as usize] == u32::MAX {
                        rank[v as usize] = order.len() as u32;
                        order.push(v);
                    }
                }
            }
        }
        let mut offsets = vec![0u32; num_nodes + 1];
        for (i, &u) in order.iter().enumerate() {
            offsets[i + 1] = offsets[i] + degree_start[u as usize + 1] - degree_start[u as usize];
        }
        let mut head = vec![0u32; num_arcs];
        let mut reverse = vec![0u32; num_arcs];
        let mut residual = vec![0f64; num_arcs];
        let mut edge_arc = vec![0u32; edges.len()];
        let mut fill = offsets[..num_nodes].to_vec();
        let largest = edges
            .iter()
            .flat_map(|&(_, _, c_uv, c_vu)| [c_uv, c_vu])
            .filter(|c| c.is_finite())
            .fold(0f64, f64::max);
        let epsilon = largest * RELATIVE_EPSILON;
        for (k, &(u, v, c_uv, c_vu)) in edges.iter().enumerate() {
            let (r_uv, r_vu) = if k < old.edges {
                let a = old.edge_arc[k] as usize;
                (old.residual[a], old.residual[old.reverse[a] as usize])
            } else {
                (c_uv, c_vu)
            };
            let (u, v) = (rank[u as usize], rank[v as usize]);
            let a = fill[u as usize];
            fill[u as usize] += 1;
            let b = fill[v as usize];
            fill[v as usize] += 1;
            head[a as usize] = pack(v, r_uv, r_vu, epsilon);
            reverse[a as usize] = b;
            residual[a as usize] = r_uv;
            head[b as usize] = pack(u, r_vu, r_uv, epsilon);
            reverse[b as usize] = a;
            residual[b as usize] = r_vu;
            edge_arc[k] = a;
        }
        Residual {
            edges: edges.len(),
            offsets,
            head,
            reverse,
            residual,
            rank,
            edge_arc,
            epsilon,
        }
    }

    /// The arcs leaving `u`.
    fn row(&self, u: u32) -> std::ops::Range<usize> {
        self.offsets[u as usize] as usize..self.offsets[u as usize + 1] as usize
    }
}

impl FlowNetwork {
    /// An empty network on nodes `0..num_nodes`.
    ///
    /// # Panics
    /// If `num_nodes` does not fit a `u32` (node ids are stored as `u32`).
    pub fn new(num_nodes: usize) -> Self {
        assert!(
            num_nodes <= NODE_MASK as usize,
            "a flow network holds fewer than 2^30 nodes"
        );
        FlowNetwork {
            num_nodes,
            edges: Vec::new(),
            residual: Residual::default(),
            label: Vec::new(),
            base: 0,
            cursor: Vec::new(),
            queue: Vec::new(),
            path: Vec::new(),
            bottleneck: Vec::new(),
        }
    }

    /// Number of nodes.
    pub fn num_nodes(&self) -> usize {
        self.num_nodes
    }

    /// Number of edges added (each one a pair of residual arcs).
    pub fn num_edges(&self) -> usize {
        self.edges.len()
    }

    /// Adds the arc `u → v` with capacity `cap_uv` and its reverse `v → u` with capacity
    /// `cap_vu`; returns the edge's index. Capacities are non-negative, finite or
    /// [`INFINITE_CAPACITY`].
    ///
    /// # Panics
    /// If `u` or `v` is not a node, or a capacity is negative or NaN: these are errors
    /// of the caller's construction, not of data, so they fail loudly.
    pub fn add_edge(&mut self, u: usize, v: usize, cap_uv: f64, cap_vu: f64) -> usize {
        assert!(
            u < self.num_nodes && v < self.num_nodes,
            "edge ({u}, {v}) outside a network of {} nodes",
            self.num_nodes
        );
        assert!(
            cap_uv >= 0.0 && cap_vu >= 0.0,
            "capacities must be non-negative, got {cap_uv} and {cap_vu}"
        );
        assert!(
            2 * (self.edges.len() + 1) < u32::MAX as usize,
            "a flow network holds fewer than 2^31 edges"
        );
        self.edges.push((u as u32, v as u32, cap_uv, cap_vu));
        self.edges.len() - 1
    }

    /// Whether the residual graph holds every edge (a fresh network has none built).
    fn residual_is_current(&self) -> bool {
        self.residual.edges == self.edges.len() && self.residual.offsets.len() == self.num_nodes + 1
    }

    fn ensure_residual(&mut self, root: u32) {
        if !self.residual_is_current() {
            self.residual = Residual::build(self.num_nodes, &self.edges, &self.residual, root);
        }
    }

    /// Sends as much flow from `s` to `t` as the residual capacities allow and returns
    /// the amount. On a fresh network that is the maximum flow, which equals the
    /// capacity of a minimum `s`–`t` cut; a second call returns only what edges added
    /// since allow on top.
    ///
    /// Returns `f64::INFINITY` when a path of infinite arcs joins `s` to `t` (no finite
    /// cut exists); the residual graph is then left as it was before that path was
    /// found. Returns `0.0` when `s == t`.
    ///
    /// # Panics
    /// If `s` or `t` is not a node.
    pub fn max_flow(&mut self, s: usize, t: usize) -> f64 {
        assert!(
            s < self.num_nodes && t < self.num_nodes,
            "source {s} or sink {t} outside a network of {} nodes",
            self.num_nodes
        );
        if s == t {
            return 0.0;
        }
        self.ensure_residual(t as u32);
        self.label.resize(self.num_nodes, 0);
        self.cursor.resize(self.num_nodes, 0);
        let (s, t) = (self.residual.rank[s], self.residual.rank[t]);
        let mut total = 0.0;
        while self.levels(s, t) {
            let pushed = self.blocking_flow(s, t);
            if pushed == f64::INFINITY {
                return f64::INFINITY;
            }
            total += pushed;
        }
        total
    }

    /// Labels nodes with their breadth-first distance to `t` over unsaturated arcs
    /// (as `base + distance`), stopping once `s` is labelled; returns whether it was.
    /// Resets the current-arc pointer of every labelled node.
    fn levels(&mut self, s: u32, t: u32) -> bool {
        // Labels of this phase are `base..=base + num_nodes`; all earlier ones are
        // below `base`. Start over from zero labels when the next range would overflow.
        let span = self.num_nodes as u32 + 1;
        match self
            .base
            .checked_add(span)
            .filter(|b| b.checked_add(span).is_some())
        {
            Some(b) if self.base > 0 => self.base = b,
            _ => {
                self.label.fill(0);
                self.base = 1;
            }
        }
        let base = self.base;
        let r = &self.residual;
        let (label, queue, cursor) = (&mut self.label, &mut self.queue, &mut self.cursor);
        // Every node enters the queue at most once: written by position, without
        // branches on the (unpredictable) outcome of each arc's test.
        queue.resize(self.num_nodes + 1, 0);
        label[t as usize] = base;
        queue[0] = t;
        let (mut next, mut tail) = (0, 1);
        while next < tail && label[s as usize] < base {
            let v = queue[next];
            next += 1;
            let lv = label[v as usize] + 1;
            for &h in &r.head[r.row(v)] {
                let u = (h & NODE_MASK) as usize;
                let old = label[u];
                let open = (old < base) & (h & REVERSE_OPEN != 0);
                label[u] = if open { lv } else { old };
                queue[tail] = u as u32;
                tail += usize::from(open);
            }
        }
        queue.truncate(tail);
        let found = label[s as usize] >= base;
        if found {
            cursor[s as usize] = r.offsets[s as usize];
            for &u in queue.iter() {
                cursor[u as usize] = r.offsets[u as usize];
            }
        }
        found
    }

    /// Saturates every augmenting path of the level graph; returns the flow pushed, or
    /// `f64::INFINITY` (without pushing it) on a path of infinite arcs.
    fn blocking_flow(&mut self, s: u32, t: u32) -> f64 {
        let r = &mut self.residual;
        let (label, cursor) = (&self.label, &mut self.cursor);
        let (path, prefix) = (&mut self.path, &mut self.bottleneck);
        path.clear();
        prefix.clear();
        let eps = r.epsilon;
        let mut total = 0.0;
        let mut u = s;
        loop {
            if u == t {
                let bottleneck = prefix.last().copied().unwrap_or(f64::INFINITY);
                if bottleneck == f64::INFINITY {
                    return f64::INFINITY;
                }
                // Push, and retreat to the tail of the first saturated arc: the prefix
                // before it is still usable and its current arcs still point along it.
                // Its running minima drop by exactly the bottleneck (rounding is
                // monotonic). The bottleneck arc is now exactly zero, so one is always
                // found; the fallback only keeps this panic-free.
                let mut keep = usize::MAX;
                for (i, &a) in path.iter().enumerate() {
                    let a = a as usize;
                    let b = r.reverse[a] as usize;
                    let left = r.residual[a] - bottleneck;
                    let back = r.residual[b] + bottleneck;
                    r.residual[a] = left;
                    r.residual[b] = back;
                    r.head[a] = pack(r.head[a] & NODE_MASK, left, back, eps);
                    r.head[b] = pack(r.head[b] & NODE_MASK, back, left, eps);
                    prefix[i] -= bottleneck;
                    if left <= eps && keep == usize::MAX {
                        keep = i;
                    }
                }
                total += bottleneck;
                let keep = keep.min(path.len().saturating_sub(1));
                path.truncate(keep);
                prefix.truncate(keep);
                u = path.last().map_or(s, |&a| r.head[a as usize] & NODE_MASK);
                continue;
            }
            let want = label[u as usize] - 1;
            let end = r.offsets[u as usize + 1];
            let mut a = cursor[u as usize];
            while a < end {
                let h = r.head[a as usize];
                if h & OPEN != 0 && label[(h & NODE_MASK) as usize] == want {
                    break;
                }
                a += 1;
            }
            cursor[u as usize] = a;
            if a < end {
                let through = prefix.last().copied().unwrap_or(f64::INFINITY);
                prefix.push(through.min(r.residual[a as usize]));
                path.push(a);
                u = r.head[a as usize] & NODE_MASK;
            } else {
                // Dead end: its exhausted current arc keeps it out for the phase.
                match path.pop() {
                    None => return total,
                    Some(into) => {
                        prefix.pop();
                        u = r.head[r.reverse[into as usize] as usize] & NODE_MASK;
                        cursor[u as usize] += 1;
                    }
                }
            }
        }
    }

    /// The source side of the cut left by [`max_flow`](Self::max_flow): `true` for
    /// every node reachable from `s` over arcs with positive residual capacity.
    ///
    /// After a finite `max_flow(s, t)` this is a minimum cut: `s` is on it, `t` is not,
    /// and the capacity of the arcs leaving it equals the flow. After an infinite one
    /// it contains `t`. Before any `max_flow` it is plain reachability.
    ///
    /// # Panics
    /// If `s` is not a node.
    pub fn min_cut_source_side(&self, s: usize) -> Vec<bool> {
        assert!(
            s < self.num_nodes,
            "source {s} outside a network of {} nodes",
            self.num_nodes
        );
        let rebuilt;
        let r = if self.residual_is_current() {
            &self.residual
        } else {
            rebuilt = Residual::build(self.num_nodes, &self.edges, &self.residual, s as u32);
            &rebuilt
        };
        let mut side = vec![false; self.num_nodes];
        let s = r.rank[s];
        let mut stack = vec![s];
        side[s as usize] = true;
        while let Some(u) = stack.pop() {
            for a in r.row(u) {
                let h = r.head[a];
                let v = (h & NODE_MASK) as usize;
                if !side[v] && h & OPEN != 0 {
                    side[v] = true;
                    stack.push(v as u32);
                }
            }
        }
        r.rank.iter().map(|&i| side[i as usize]).collect()
    }

    /// The capacity of the cut `side`: the sum of the original capacities of the arcs
    /// from a node with `side[u]` to one without. `side` has one entry per node.
    pub fn cut_capacity(&self, side: &[bool]) -> f64 {
        self.edges
            .iter()
            .map(
                |&(u, v, c_uv, c_vu)| match (side[u as usize], side[v as usize]) {
                    (true, false) => c_uv,
                    (false, true) => c_vu,
                    _ => 0.0,
                },
            )
            .sum()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;
    use std::collections::VecDeque;

    const INF: f64 = INFINITE_CAPACITY;

    fn network(n: usize, edges: &[(usize, usize, f64, f64)]) -> FlowNetwork {
        let mut g = FlowNetwork::new(n);
        for &(u, v, a, b) in edges {
            g.add_edge(u, v, a, b);
        }
        g
    }

    /// Checks the cut after a finite max flow: separates s from t, capacity = flow.
    fn assert_min_cut(g: &FlowNetwork, s: usize, t: usize, flow: f64) {
        let side = g.min_cut_source_side(s);
        assert!(side[s] && !side[t], "cut must separate s from t");
        let cap = g.cut_capacity(&side);
        assert!(
            (cap - flow).abs() <= 1e-9 * (1.0 + flow.abs()),
            "cut {cap} != flow {flow}"
        );
    }

    #[test]
    fn textbook_network() {
        // CLRS Figure 26.1: maximum flow 23.
        let mut g = network(
            6,
            &[
                (0, 1, 16.0, 0.0),
                (0, 2, 13.0, 0.0),
                (2, 1, 4.0, 0.0),
                (1, 3, 12.0, 0.0),
                (3, 2, 9.0, 0.0),
                (2, 4, 14.0, 0.0),
                (4, 3, 7.0, 0.0),
                (3, 5, 20.0, 0.0),
                (4, 5, 4.0, 0.0),
            ],
        );
        let f = g.max_flow(0, 5);
        assert_eq!(f, 23.0);
        assert_min_cut(&g, 0, 5, f);
        // The minimum cut is {0, 1, 2, 4} | {3, 5}: 12 + 7 + 4 = 23.
        assert_eq!(
            g.min_cut_source_side(0),
            vec![true, true, true, false, true, false]
        );
    }

    #[test]
    fn undirected_path_and_parallel_arcs() {
        // 0 -3- 1 -5- 2 plus a parallel 0 -2- 1: the bottleneck is the pair (5) vs 5.
        let mut g = network(3, &[(0, 1, 3.0, 3.0), (1, 2, 4.0, 4.0), (0, 1, 2.0, 2.0)]);
        assert_eq!(g.max_flow(0, 2), 4.0);
        // Undirected: the same value in the other direction, on a fresh copy.
        let mut h = network(3, &[(0, 1, 3.0, 3.0), (1, 2, 4.0, 4.0), (0, 1, 2.0, 2.0)]);
        assert_eq!(h.max_flow(2, 0), 4.0);
    }

    #[test]
    fn disconnected_and_trivial() {
        let mut g = network(4, &[(0, 1, 1.0, 1.0), (2, 3, 1.0, 1.0)]);
        assert_eq!(g.max_flow(0, 3), 0.0);
        assert_eq!(g.min_cut_source_side(0), vec![true, true, false, false]);
        assert_eq!(g.max_flow(1, 1), 0.0);
        let mut empty = FlowNetwork::new(2);
        assert_eq!(empty.max_flow(0, 1), 0.0);
    }

    #[test]
    fn infinite_arcs_are_never_cut() {
        // s =inf= a -1- b =inf= t and s =inf= c -2- t: the finite arcs are the cut.
        let mut g = network(
            5,
            &[
                (0, 1, INF, INF),
                (1, 2, 1.0, 1.0),
                (2, 4, INF, INF),
                (0, 3, INF, INF),
                (3, 4, 2.0, 2.0),
            ],
        );
        let f = g.max_flow(0, 4);
        assert_eq!(f, 3.0);
        assert_min_cut(&g, 0, 4, f);
    }

    #[test]
    fn all_infinite_path_reports_infinity() {
        let mut g = network(4, &[(0, 1, INF, INF), (1, 3, INF, 0.0), (0, 2, 1.0, 1.0)]);
        assert_eq!(g.max_flow(0, 3), f64::INFINITY);
        assert!(g.min_cut_source_side(0)[3]);
        // Mixed: an infinite path beside finite ones still reports infinity.
        let mut h = network(
            4,
            &[
                (0, 1, 5.0, 5.0),
                (1, 3, 5.0, 5.0),
                (0, 2, INF, INF),
                (2, 3, INF, INF),
            ],
        );
        assert_eq!(h.max_flow(0, 3), f64::INFINITY);
    }

    #[test]
    fn adding_edges_after_a_flow_continues_from_it() {
        let mut g = network(3, &[(0, 1, 2.0, 0.0), (1, 2, 1.0, 0.0)]);
        assert_eq!(g.max_flow(0, 2), 1.0);
        g.add_edge(1, 2, 5.0, 0.0);
        assert_eq!(g.max_flow(0, 2), 1.0);
        assert_min_cut(&g, 0, 2, 2.0);
    }

    #[test]
    fn long_path_needs_no_recursion() {
        // A million-node path: a recursive search would overflow the test thread's stack.
        let n = 1_000_000;
        let mut g = FlowNetwork::new(n);
        for u in 0..n - 1 {
            g.add_edge(u, u + 1, 1.0 + (u % 7) as f64, 0.0);
        }
        assert_eq!(g.max_flow(0, n - 1), 1.0);
    }

    /// Minimum over all `s`–`t` cuts, by enumeration; `s = 0`, `t = n - 1`.
    fn brute_force_min_cut(n: usize, edges: &[(usize, usize, f64, f64)]) -> f64 {
        let (s, t) = (0, n - 1);
        let mut best = f64::INFINITY;
        for mask in 0u32..1 << (n - 2) {
            let in_s = |v: usize| v == s || (v != t && mask >> (v - 1) & 1 == 1);
            let cap: f64 = edges
                .iter()
                .map(|&(u, v, a, b)| match (in_s(u), in_s(v)) {
                    (true, false) => a,
                    (false, true) => b,
                    _ => 0.0,
                })
                .sum();
            best = best.min(cap);
        }
        best
    }

    /// Edmonds–Karp on an adjacency-list residual graph: an independent reference.
    fn edmonds_karp(n: usize, edges: &[(usize, usize, f64, f64)], s: usize, t: usize) -> f64 {
        let mut head = Vec::new();
        let mut cap = Vec::new();
        let mut adj = vec![Vec::new(); n];
        for &(u, v, a, b) in edges {
            adj[u].push(head.len());
            head.push(v);
            cap.push(a);
            adj[v].push(head.len());
            head.push(u);
            cap.push(b);
        }
        let mut total = 0.0;
        loop {
            let mut parent_arc = vec![usize::MAX; n];
            let mut seen = vec![false; n];
            seen[s] = true;
            let mut queue = VecDeque::from([s]);
            while let Some(u) = queue.pop_front() {
                for &a in &adj[u] {
                    if !seen[head[a]] && cap[a] > 1e-12 {
                        seen[head[a]] = true;
                        parent_arc[head[a]] = a;
                        queue.push_back(head[a]);
                    }
                }
            }
            if !seen[t] {
                return total;
            }
            let mut b = f64::INFINITY;
            let mut v = t;
            while v != s {
                let a = parent_arc[v];
                b = b.min(cap[a]);
                v = head[a ^ 1];
            }
            if b == f64::INFINITY {
                return b;
            }
            let mut v = t;
            while v != s {
                let a = parent_arc[v];
                cap[a] -= b;
                cap[a ^ 1] += b;
                v = head[a ^ 1];
            }
            total += b;
        }
    }

    /// Capacities: small integers (exact sums), occasionally zero or infinite.
    fn capacity() -> impl Strategy<Value = f64> {
        prop_oneof![
            8 => (0u32..10).prop_map(f64::from),
            1 => Just(INF),
            2 => 0.0f64..10.0,
        ]
    }

    fn random_network(
        nodes: std::ops::RangeInclusive<usize>,
        edges_per_node: usize,
    ) -> impl Strategy<Value = (usize, Vec<(usize, usize, f64, f64)>)> {
        nodes.prop_flat_map(move |n| {
            let edge = (0..n, 0..n, capacity(), capacity());
            (
                Just(n),
                proptest::collection::vec(edge, 0..=edges_per_node * n),
            )
        })
    }

    fn close(a: f64, b: f64) -> bool {
        a == b || (a - b).abs() <= 1e-9 * (1.0 + a.abs().max(b.abs()))
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(256))]

        #[test]
        fn small_networks_match_brute_force((n, edges) in random_network(2..=8, 3)) {
            let mut g = network(n, &edges);
            let f = g.max_flow(0, n - 1);
            let expected = brute_force_min_cut(n, &edges);
            prop_assert!(close(f, expected), "dinic {} vs brute force {}", f, expected);
            if f.is_finite() {
                assert_min_cut(&g, 0, n - 1, f);
            }
        }
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(48))]

        #[test]
        fn large_networks_match_edmonds_karp((n, edges) in random_network(50..=300, 4)) {
            let mut g = network(n, &edges);
            let f = g.max_flow(0, n - 1);
            let expected = edmonds_karp(n, &edges, 0, n - 1);
            prop_assert!(close(f, expected), "dinic {} vs edmonds-karp {}", f, expected);
            if f.is_finite() {
                assert_min_cut(&g, 0, n - 1, f);
            }
        }
    }
}
