//! The flow network both max-flow algorithms run on: the edges as the caller adds them,
//! and the residual graph built from them, with its layout, its tolerance and the one
//! push that changes it.
//!
//! # Layout
//!
//! The residual graph is a set of flat arrays in CSR order (the arcs leaving a node are
//! contiguous; heads, reverse-arc positions and residuals in separate arrays), built
//! lazily by the first `max_flow` after edges were added. For Dinic the rows go in
//! breadth-first order from the sink, so that its searches, which sweep out from the sink
//! too, touch memory mostly in order; Boykov–Kolmogorov's trees grow from both ends at
//! once and keep the caller's order. Each arc's head carries two flag bits, whether the
//! arc and whether its reverse are open (residual above the tolerance), kept in step with
//! the residuals at every [`push`]: the searches, which only ask "is this arc open?", read
//! one `u32` per arc and leave the f64 residuals to the augmentations. A residual at or
//! below [`RELATIVE_EPSILON`] of the largest finite capacity counts as zero.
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

use super::MaxFlowMethod;
use super::bk;
use super::dinic::Dinic;

/// The capacity of an arc that no cut may sever (`f64::INFINITY`; see the module docs).
pub const INFINITE_CAPACITY: f64 = f64::INFINITY;

/// Residuals at or below this fraction of the largest finite capacity count as zero:
/// a push subtracts a bottleneck that was itself a difference of f64 sums, which can
/// leave a residue of a few ulps that would otherwise be chased as a "path".
const RELATIVE_EPSILON: f64 = 1e-12;

/// The node bits of a packed head.
pub(super) const NODE_MASK: u32 = (1 << 30) - 1;
/// Set in `head[a]` when arc `a` has residual capacity above the tolerance.
pub(super) const OPEN: u32 = 1 << 31;
/// Set in `head[a]` when the reverse of arc `a` has residual capacity above the tolerance.
pub(super) const REVERSE_OPEN: u32 = 1 << 30;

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
    pub(super) residual: Residual,
    /// Dinic's state from phase to phase, its buffers kept from call to call.
    pub(super) dinic: Dinic,
}

/// The residual graph in CSR order.
#[derive(Clone, Debug, Default)]
pub(super) struct Residual {
    /// Number of edges of [`FlowNetwork::edges`] this graph holds.
    edges: usize,
    /// `num_nodes + 1` row starts: the arcs leaving `u` are `offsets[u]..offsets[u + 1]`.
    pub(super) offsets: Vec<u32>,
    /// Per arc: the node it enters (the low 30 bits), with the [`OPEN`] and
    /// [`REVERSE_OPEN`] flags.
    pub(super) head: Vec<u32>,
    /// Per arc: the position of its reverse arc.
    pub(super) reverse: Vec<u32>,
    /// Per arc: the residual capacity.
    pub(super) residual: Vec<f64>,
    /// Per node id of the caller: its position in the rows (for Dinic the order of a
    /// breadth-first search from the sink, so that the per-phase searches, which
    /// sweep out from the sink too, touch memory mostly in order; for Boykov–Kolmogorov
    /// the caller's own order).
    rank: Vec<u32>,
    /// Position of the `u → v` arc of each edge.
    edge_arc: Vec<u32>,
    /// Residuals `<= epsilon` are treated as saturated.
    pub(super) epsilon: f64,
}

impl Residual {
    /// Lays `edges` out in CSR order, rows in breadth-first order from `root` over
    /// all arcs (then the nodes it does not reach, in id order), or, without a root, in
    /// id order. Edges already in `old` keep their residuals, so adding arcs after a
    /// `max_flow` continues from the flow already found.
    fn build(
        num_nodes: usize,
        edges: &[(u32, u32, f64, f64)],
        old: &Residual,
        root: Option<u32>,
    ) -> Residual {
        let mut degree_start = vec![0u32; num_nodes + 1];
        for &(u, v, _, _) in edges {
            degree_start[u as usize + 1] += 1;
            degree_start[v as usize + 1] += 1;
        }
        for i in 0..num_nodes {
            degree_start[i + 1] += degree_start[i];
        }
        let num_arcs = 2 * edges.len();
        let Some(root) = root else {
            let rank = (0..num_nodes as u32).collect();
            return Self::lay_out(edges, old, rank, degree_start);
        };
        // Adjacency by caller ids, for the ordering search.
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
        Self::lay_out(edges, old, rank, offsets)
    }

    /// The residual graph of `edges` with node `u` at position `rank[u]` and the rows
    /// starting at `offsets` (by position).
    fn lay_out(
        edges: &[(u32, u32, f64, f64)],
        old: &Residual,
        rank: Vec<u32>,
        offsets: Vec<u32>,
    ) -> Residual {
        let num_nodes = rank.len();
        let num_arcs = 2 * edges.len();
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

    /// Number of nodes (the graph must have been built).
    pub(super) fn num_nodes(&self) -> usize {
        self.offsets.len() - 1
    }

    /// The arcs leaving `u`.
    pub(super) fn row(&self, u: u32) -> std::ops::Range<usize> {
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
            dinic: Dinic::new(),
        }
    }

    /// Number of nodes.
    pub fn num_nodes(&self) -> usize {
        self.num_nodes
    }

    /// Makes room for `additional` more edges, so that adding them does not grow the
    /// edge list step by step.
    pub fn reserve_edges(&mut self, additional: usize) {
        self.edges.reserve(additional);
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

    /// Builds the residual graph if edges were added since; `root` orders its rows (see
    /// [`Residual::build`]).
    fn ensure_residual(&mut self, root: Option<u32>) {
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
    /// cut exists); the residual graph then holds the finite flow found before that path.
    /// Returns `0.0` when `s == t`.
    ///
    /// # Panics
    /// If `s` or `t` is not a node.
    pub fn max_flow(&mut self, s: usize, t: usize) -> f64 {
        self.max_flow_by(s, t, MaxFlowMethod::Dinic)
    }

    /// [`max_flow`](Self::max_flow) by `method`. Every method leaves a maximum flow, and so
    /// the same [`min_cut_source_side`](Self::min_cut_source_side): the nodes the source
    /// reaches in the residual graph of a maximum flow are the same for every maximum flow
    /// (the smallest source side of a minimum cut).
    ///
    /// # Panics
    /// If `s` or `t` is not a node.
    pub fn max_flow_by(&mut self, s: usize, t: usize, method: MaxFlowMethod) -> f64 {
        assert!(
            s < self.num_nodes && t < self.num_nodes,
            "source {s} or sink {t} outside a network of {} nodes",
            self.num_nodes
        );
        if s == t {
            return 0.0;
        }
        // Dinic's searches sweep out from the sink, so its rows go in that order;
        // Boykov–Kolmogorov's trees grow from both ends at once, and take the caller's.
        self.ensure_residual((method == MaxFlowMethod::Dinic).then_some(t as u32));
        let (s, t) = (self.residual.rank[s], self.residual.rank[t]);
        match method {
            MaxFlowMethod::Dinic => self.dinic.max_flow(&mut self.residual, s, t),
            MaxFlowMethod::BoykovKolmogorov => bk::max_flow(&mut self.residual, s, t),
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
            rebuilt = Residual::build(self.num_nodes, &self.edges, &self.residual, None);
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

/// Sends `f` along arc `a`: its residual drops by `f`, its reverse's rises, and both
/// arcs' open flags follow; a flag that changes is logged in `changes`, if given.
#[inline(always)]
pub(super) fn push(
    r: &mut Residual,
    a: usize,
    f: f64,
    eps: f64,
    changes: Option<&mut Vec<(u32, u32)>>,
) {
    let b = r.reverse[a] as usize;
    let left = r.residual[a] - f;
    let back = r.residual[b] + f;
    r.residual[a] = left;
    r.residual[b] = back;
    let head_a = pack(r.head[a] & NODE_MASK, left, back, eps);
    let head_b = pack(r.head[b] & NODE_MASK, back, left, eps);
    if let Some(changes) = changes {
        if head_a != r.head[a] {
            changes.push((a as u32, head_a));
        }
        if head_b != r.head[b] {
            changes.push((b as u32, head_b));
        }
    }
    r.head[a] = head_a;
    r.head[b] = head_b;
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::maxflow::fixtures::{assert_min_cut, network};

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
    fn adding_edges_after_a_flow_continues_from_it() {
        let mut g = network(3, &[(0, 1, 2.0, 0.0), (1, 2, 1.0, 0.0)]);
        assert_eq!(g.max_flow(0, 2), 1.0);
        g.add_edge(1, 2, 5.0, 0.0);
        assert_eq!(g.max_flow(0, 2), 1.0);
        assert_min_cut(&g, 0, 2, 2.0);
    }
}
