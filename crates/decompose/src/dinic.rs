//! Maximum flow and minimum cut by Dinic's algorithm.
//!
//! The boundary between two patches (ALGORITHM.md §5) is the minimum cut of a flow
//! network on the fuzzy faces between them. Dinic's algorithm alternates two phases
//! until the sink is unreachable: a breadth-first search labels every node with its
//! distance from the source in the residual graph (the *level graph*), then a
//! depth-first search saturates every shortest augmenting path (a *blocking flow*).
//!
//! Both phases run on flat arrays in CSR order (the arcs leaving a node are contiguous)
//! and reuse their buffers across phases; the depth-first search is iterative, with a
//! current-arc pointer per node, so a network of millions of nodes needs no deep stack.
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

/// A node level the breadth-first search has not reached in this phase.
const UNREACHED: u32 = u32::MAX;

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
    /// Per node: distance from the source in the level graph, or `UNREACHED`.
    level: Vec<u32>,
    /// Per node: the next arc to try in the blocking-flow search.
    cursor: Vec<u32>,
    queue: Vec<u32>,
    /// Arcs of the current search path.
    path: Vec<u32>,
}

/// One residual arc.
#[derive(Clone, Copy, Debug, Default)]
struct Arc {
    /// Residual capacity.
    residual: f64,
    /// The node the arc enters.
    head: u32,
    /// Position of the reverse arc.
    reverse: u32,
}

/// The residual graph in CSR order.
#[derive(Clone, Debug, Default)]
struct Residual {
    /// Number of edges of [`FlowNetwork::edges`] this graph holds.
    edges: usize,
    /// `num_nodes + 1` row starts: the arcs leaving `u` are `offsets[u]..offsets[u + 1]`.
    offsets: Vec<u32>,
    /// The arcs, each row contiguous: one 16-byte record per arc, so that a scan reads
    /// the residual and the head from the same cache line.
    arcs: Vec<Arc>,
    /// Position of the `u → v` arc of each edge.
    edge_arc: Vec<u32>,
    /// Residuals `<= epsilon` are treated as saturated.
    epsilon: f64,
}

impl Residual {
    /// Lays `edges` out in CSR order. Edges already in `old` keep their residuals, so
    /// adding arcs after a `max_flow` continues from the flow already found.
    fn build(num_nodes: usize, edges: &[(u32, u32, f64, f64)], old: &Residual) -> Residual {
        let mut offsets = vec![0u32; num_nodes + 1];
        for &(u, v, _, _) in edges {
            offsets[u as usize + 1] += 1;
            offsets[v as usize + 1] += 1;
        }
        for i in 0..num_nodes {
            offsets[i + 1] += offsets[i];
        }
        let num_arcs = 2 * edges.len();
        let mut arcs = vec![Arc::default(); num_arcs];
        let mut edge_arc = vec![0u32; edges.len()];
        let mut fill = offsets[..num_nodes].to_vec();
        let mut largest = 0f64;
        for (k, &(u, v, c_uv, c_vu)) in edges.iter().enumerate() {
            for c in [c_uv, c_vu] {
                if c.is_finite() {
                    largest = largest.max(c);
                }
            }
            let (r_uv, r_vu) = if k < old.edges {
                let a = old.edge_arc[k] as usize;
                (
                    old.arcs[a].residual,
                    old.arcs[old.arcs[a].reverse as usize].residual,
                )
            } else {
                (c_uv, c_vu)
            };
            let a = fill[u as usize];
            fill[u as usize] += 1;
            let b = fill[v as usize];
            fill[v as usize] += 1;
            arcs[a as usize] = Arc {
                residual: r_uv,
                head: v,
                reverse: b,
            };
            arcs[b as usize] = Arc {
                residual: r_vu,
                head: u,
                reverse: a,
            };
            edge_arc[k] = a;
        }
        Residual {
            edges: edges.len(),
            offsets,
            arcs,
            edge_arc,
            epsilon: largest * RELATIVE_EPSILON,
        }
    }
}

impl FlowNetwork {
    /// An empty network on nodes `0..num_nodes`.
    ///
    /// # Panics
    /// If `num_nodes` does not fit a `u32` (node ids are stored as `u32`).
    pub fn new(num_nodes: usize) -> Self {
        assert!(
            num_nodes < u32::MAX as usize,
            "a flow network holds fewer than 2^32 - 1 nodes"
        );
        FlowNetwork {
            num_nodes,
            edges: Vec::new(),
            residual: Residual::default(),
            level: Vec::new(),
            cursor: Vec::new(),
            queue: Vec::new(),
            path: Vec::new(),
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

    fn ensure_residual(&mut self) {
        if !self.residual_is_current() {
            self.residual = Residual::build(self.num_nodes, &self.edges, &self.residual);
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
        self.ensure_residual();
        self.level.resize(self.num_nodes, UNREACHED);
        self.cursor.resize(self.num_nodes, 0);
        let (s, t) = (s as u32, t as u32);
        let mut total = 0.0;
        while self.levels(s, t) {
            self.cursor
                .copy_from_slice(&self.residual.offsets[..self.num_nodes]);
            let pushed = self.blocking_flow(s, t);
            if pushed == f64::INFINITY {
                return f64::INFINITY;
            }
            total += pushed;
        }
        total
    }

    /// Labels nodes with their breadth-first distance from `s` over unsaturated arcs;
    /// returns whether `t` was reached. Nodes at `t`'s distance or farther are not
    /// expanded: no shortest augmenting path passes through them.
    fn levels(&mut self, s: u32, t: u32) -> bool {
        let r = &self.residual;
        let (level, queue) = (&mut self.level, &mut self.queue);
        level.fill(UNREACHED);
        queue.clear();
        level[s as usize] = 0;
        queue.push(s);
        let mut next = 0;
        while let Some(&u) = queue.get(next) {
            next += 1;
            let lu = level[u as usize];
            if lu >= level[t as usize] {
                break;
            }
            let row = &r.arcs[r.offsets[u as usize] as usize..r.offsets[u as usize + 1] as usize];
            for arc in row {
                let v = arc.head as usize;
                if level[v] == UNREACHED && arc.residual > r.epsilon {
                    level[v] = lu + 1;
                    queue.push(v as u32);
                }
            }
        }
        level[t as usize] != UNREACHED
    }

    /// Saturates every augmenting path of the level graph; returns the flow pushed, or
    /// `f64::INFINITY` (without pushing it) on a path of infinite arcs.
    fn blocking_flow(&mut self, s: u32, t: u32) -> f64 {
        let r = &mut self.residual;
        let path = &mut self.path;
        path.clear();
        let mut total = 0.0;
        let mut u = s;
        loop {
            if u == t {
                let bottleneck = path
                    .iter()
                    .map(|&a| r.arcs[a as usize].residual)
                    .fold(f64::INFINITY, f64::min);
                if bottleneck == f64::INFINITY {
                    return f64::INFINITY;
                }
                for &a in path.iter() {
                    let arc = &mut r.arcs[a as usize];
                    arc.residual -= bottleneck;
                    let reverse = arc.reverse as usize;
                    r.arcs[reverse].residual += bottleneck;
                }
                total += bottleneck;
                // Retreat to the tail of the first saturated arc: the prefix before it
                // is still usable and its current arcs still point along it. The
                // bottleneck arc is now exactly zero, so the search always succeeds;
                // the fallback only keeps this panic-free.
                let keep = path
                    .iter()
                    .position(|&a| r.arcs[a as usize].residual <= r.epsilon)
                    .unwrap_or(0);
                path.truncate(keep);
                u = path.last().map_or(s, |&a| r.arcs[a as usize].head);
                continue;
            }
            let next_level = self.level[u as usize] + 1;
            let end = r.offsets[u as usize + 1];
            let mut a = self.cursor[u as usize];
            while a < end
                && (r.arcs[a as usize].residual <= r.epsilon
                    || self.level[r.arcs[a as usize].head as usize] != next_level)
            {
                a += 1;
            }
            self.cursor[u as usize] = a;
            if a < end {
                path.push(a);
                u = r.arcs[a as usize].head;
            } else {
                // Dead end: no shortest path goes through `u` any more in this phase.
                match path.pop() {
                    None => return total,
                    Some(into) => {
                        self.level[u as usize] = UNREACHED;
                        u = r.arcs[r.arcs[into as usize].reverse as usize].head;
                        self.cursor[u as usize] += 1;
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
            rebuilt = Residual::build(self.num_nodes, &self.edges, &self.residual);
            &rebuilt
        };
        let mut side = vec![false; self.num_nodes];
        let mut stack = vec![s as u32];
        side[s] = true;
        while let Some(u) = stack.pop() {
            for a in r.offsets[u as usize]..r.offsets[u as usize + 1] {
                let arc = r.arcs[a as usize];
                let v = arc.head as usize;
                if !side[v] && arc.residual > r.epsilon {
                    side[v] = true;
                    stack.push(v as u32);
                }
            }
        }
        side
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
