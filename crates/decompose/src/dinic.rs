//! Maximum flow and minimum cut by Dinic's algorithm, or by Boykov–Kolmogorov's where the
//! caller asks for it ([`MaxFlowMethod`]; the second lives in `dinic/bk.rs` and shares this
//! module's residual graph, its layout and its tolerance).
//!
//! The boundary between two patches (`docs/algorithm.md` §5) is the minimum cut of a flow
//! network on the fuzzy faces between them. Dinic's algorithm alternates two phases
//! until the sink is unreachable: a breadth-first search builds the *level graph* of
//! shortest augmenting paths, then a depth-first search saturates every one of them
//! (a *blocking flow*).
//!
//! # The level search
//!
//! The breadth-first search runs backwards from the sink, labelling nodes with their
//! residual distance *to* the sink, and stops as soon as the source is labelled: no node
//! farther from the sink than the source lies on a shortest path. An arc `u → v` is then in
//! the level graph when it has residual capacity and `dist(u) = dist(v) + 1`, so the
//! depth-first search from the source only ever walks arcs of shortest source–sink paths.
//!
//! On networks whose augmenting paths wind, most labelled nodes lie on no shortest path
//! (most of them on a grid whose source and sink are opposite sides), so the search also skips nodes that
//! cannot: each node keeps a lower bound on its residual distance *from* the source, and a
//! node whose distance to the sink plus that bound exceeds the s–t distance is not
//! labelled. The bounds are sound from phase to phase because distances from the source
//! never decrease while flow is pushed along shortest paths (the lemma behind Dinic's phase
//! count), and a node the source cannot reach never becomes reachable again. They come
//! from each phase's own labels (a node labelled `d` in a phase of s–t distance `D` is at
//! least `D − d` from the source), and from an exact search from the source whenever the
//! phases since the last one have come to cost more, on average, than the last phase did.
//!
//! On a network of 20,000 nodes or more, when a second core is free (the search does not
//! run inside a parallel loop), that exact search runs on a helper thread instead, again and
//! again, over its own copy of the arcs' open flags, kept in step by the flags the blocking
//! flows change. Its distances are those of a residual graph a phase or two old, so they are
//! still lower bounds, and each phase merges the latest. Which nodes *off* the shortest
//! paths get labelled then depends on the timing, but the shortest paths do not, and the
//! blocking flow only ever walks those: the flow is the same to the bit.
//!
//! The pruned search is exact where it matters. Its bound is the previous phase's s–t
//! distance plus one. Every node on a shortest path of at most that length passes the test
//! with its exact label, so when the source is labelled, the labelled graph holds every
//! shortest path. When it is not, and the bound left a node out, the failed search has found
//! the least the s–t distance can be (see `levels_within`), and the search runs again with
//! that bound, then with exact distances from the source, then unpruned; only a search that
//! left nothing out (but nodes the source cannot reach) concludes that the sink is
//! unreachable.
//!
//! # The blocking flow
//!
//! The depth-first search is the recursive `push(u, limit)` of the textbook, made iterative
//! with a stack of frames so that a network of millions of nodes needs no deep call stack,
//! and with a current-arc pointer per node, so that no arc is tried twice in a phase; a node
//! found to be a dead end loses its label, so that no scan enters it again. An arc's residual
//! is updated when the search returns over it, once for all the flow sent through it since it
//! was entered, rather than once per augmenting path.
//!
//! # Layout
//!
//! Both phases run on flat arrays in CSR order (the arcs leaving a node are contiguous;
//! heads, reverse-arc positions and residuals in separate arrays; the rows in breadth-first
//! order from the sink, so that the searches, which sweep out from the sink too, touch
//! memory mostly in order; Boykov–Kolmogorov's trees grow from both ends at once and keep
//! the caller's order) and reuse their buffers across phases. Each arc's head carries
//! two flag bits, whether the arc and whether its reverse are open (residual above the
//! tolerance), kept in step with the residuals at every push: the searches, which only ask
//! "is this arc open?", read one `u32` per arc and leave the f64 residuals to the blocking
//! flow. Labels carry a per-phase base, so a new phase needs no clearing pass: a label
//! below the current base is stale. A node's label and its bound from the source sit side
//! by side, since the level search reads both for every arc it scans.
//!
//! # Cost
//!
//! A network whose augmenting paths must wind (a grid with the source on one side and the
//! sink on the other) needs many phases, each `O(m)`; networks with a short source–sink
//! distance, such as a decomposition's boundary bands or a grid with terminal arcs at every
//! node, need few. `docs/dinic.md` has the figures on the bench's grids, where the time
//! goes, and the designs measured against this one.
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

use std::sync::mpsc;

mod bk;

/// Which algorithm [`FlowNetwork::max_flow_by`] runs. They find the same flow and cut and
/// differ in speed only (`docs/dinic.md` has the figures).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum MaxFlowMethod {
    /// Dinic's algorithm (this module): the faster where augmenting paths are long and
    /// wind, as on a grid whose source and sink are opposite sides.
    Dinic,
    /// Boykov–Kolmogorov's search trees (`dinic/bk.rs`): the faster on networks of many
    /// short paths, such as the bands between two patches, whose source and sink arcs line
    /// both long sides, or a grid with terminal arcs at every node.
    BoykovKolmogorov,
}

impl MaxFlowMethod {
    /// The method for a band between two patches (source and sink arcs along its two long
    /// sides) of `num_nodes` nodes: Boykov–Kolmogorov up to [`BAND_TREES_MAX_NODES`],
    /// Dinic above.
    pub fn for_band(num_nodes: usize) -> MaxFlowMethod {
        if num_nodes <= BAND_TREES_MAX_NODES {
            MaxFlowMethod::BoykovKolmogorov
        } else {
            MaxFlowMethod::Dinic
        }
    }
}

/// The largest band [`MaxFlowMethod::for_band`] gives to Boykov–Kolmogorov: above every
/// boundary band the benchmark's decompositions make, where the trees are the faster, and
/// below the wide bands where Dinic, with a helper thread on a second core, is
/// (`docs/dinic.md` has the figures).
pub const BAND_TREES_MAX_NODES: usize = 50_000;

/// The capacity of an arc that no cut may sever (`f64::INFINITY`; see the module docs).
pub const INFINITE_CAPACITY: f64 = f64::INFINITY;

/// Residuals at or below this fraction of the largest finite capacity count as zero:
/// a push subtracts a bottleneck that was itself a difference of f64 sums, which can
/// leave a residue of a few ulps that would otherwise be chased as a "path".
const RELATIVE_EPSILON: f64 = 1e-12;

/// [`Node::from_source`] of a node the source cannot reach (it never can again: see the
/// module docs); above every real distance, and small enough to add one to without
/// overflow.
const UNREACHED: u32 = 1 << 30;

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
    /// Per node: its label in the current phase and a lower bound on its distance from
    /// the source (see [`Node`]).
    node: Vec<Node>,
    /// The label of the sink in the current phase; grows by `num_nodes + 1` per phase
    /// so that every earlier label is below it.
    base: u32,
    /// Per node: the next arc to try in the blocking-flow search.
    cursor: Vec<u32>,
    /// The nodes labelled by the last search, in the order they were labelled, are
    /// `queue[..labelled]`; the queue keeps room for every node, so that the searches can
    /// write into it by position without resizing (and clearing) it each phase.
    queue: Vec<u32>,
    labelled: usize,
    /// The s–t distance of the last phase (0 before the first): the next one is longer.
    depth: u32,
    /// Nodes searched since the last refresh of the distances from the source, that
    /// refresh included; the phases they took; and the nodes the last phase searched.
    cycle_cost: usize,
    cycle_phases: usize,
    last_cost: usize,
    /// The blocking-flow search's stack: one frame per node of the current path.
    frames: Vec<Frame>,
    /// Distances from the source, measured on this thread.
    scratch: Vec<u32>,
    /// Networks of at least this many nodes get a helper thread ([`HELPER_MIN_NODES`];
    /// tests lower it).
    helper_min_nodes: usize,
    /// Whether each phase waits for the helper's measurement (tests: the merge then runs
    /// every phase, whatever the timing).
    wait_for_helper: bool,
}

/// What a phase knows of a node.
#[derive(Clone, Copy, Debug, Default)]
struct Node {
    /// `base + distance to the sink` in the current phase's level graph; below `base`, a
    /// label of an earlier phase (the node is unlabelled).
    label: u32,
    /// A lower bound on the node's residual distance from the source, or [`UNREACHED`]
    /// when the source cannot reach it. Kept beside the label: the level search reads
    /// both for every arc it scans.
    from_source: u32,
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
    /// Per node id of the caller: its position in the rows (for Dinic the order of a
    /// breadth-first search from the sink, so that the per-phase searches, which
    /// sweep out from the sink too, touch memory mostly in order; for Boykov–Kolmogorov
    /// the caller's own order).
    rank: Vec<u32>,
    /// Position of the `u → v` arc of each edge.
    edge_arc: Vec<u32>,
    /// Residuals `<= epsilon` are treated as saturated.
    epsilon: f64,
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
            node: Vec::new(),
            base: 0,
            cursor: Vec::new(),
            queue: Vec::new(),
            labelled: 0,
            depth: 0,
            cycle_cost: 0,
            cycle_phases: 0,
            last_cost: 0,
            frames: Vec::new(),
            scratch: Vec::new(),
            helper_min_nodes: HELPER_MIN_NODES,
            wait_for_helper: false,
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
        self.node.resize(self.num_nodes, Node::default());
        self.cursor.resize(self.num_nodes, 0);
        // Edges may have been added since the last call, and s and t may differ: the
        // first phase measures the distances from the source afresh.
        self.depth = 0;
        let (s, t) = (self.residual.rank[s], self.residual.rank[t]);
        if method == MaxFlowMethod::BoykovKolmogorov {
            return bk::max_flow(&mut self.residual, s, t);
        }
        // A second thread is free unless this runs on a worker of a parallel loop, which
        // keeps every core busy already.
        let helped = self.num_nodes >= self.helper_min_nodes
            && rayon::current_thread_index().is_none()
            && std::thread::available_parallelism().is_ok_and(|n| n.get() > 1);
        if !helped {
            return self.phases(s, t, None);
        }
        std::thread::scope(|scope| {
            let (requests, requested) = mpsc::channel();
            let (measured, results) = mpsc::channel();
            let (offsets, head) = (self.residual.offsets.clone(), self.residual.head.clone());
            scope.spawn(move || helper_loop(offsets, head, s, requested, measured));
            let mut helper = Helper {
                requests,
                results,
                changes: Vec::new(),
                spare: Vec::new(),
                busy: false,
            };
            // Dropping `helper` on the way out hangs up, and the helper ends.
            self.phases(s, t, Some(&mut helper))
        })
    }

    /// Dinic's phases until the sink is unreachable (see [`max_flow`](Self::max_flow)).
    fn phases(&mut self, s: u32, t: u32, mut helper: Option<&mut Helper>) -> f64 {
        let mut total = 0.0;
        while self.levels(s, t, helper.as_deref_mut()) {
            let pushed = self.blocking_flow(s, t, helper.as_mut().map(|h| &mut h.changes));
            if pushed == f64::INFINITY {
                return f64::INFINITY;
            }
            total += pushed;
        }
        total
    }

    /// Builds the next phase's level graph: labels every node of every shortest residual
    /// path from `s` to `t` with its distance to `t` (as `base + distance`) and resets
    /// its current-arc pointer; returns whether `t` is reachable at all.
    ///
    /// The search runs from the sink and skips the nodes that the lower bounds on the
    /// distance from the source show to be off every path short enough (see the module
    /// docs). The bounds are refreshed by a search from the source whenever the phases
    /// since the last refresh have come to cost more, on average, than the last one did:
    /// the rule that minimises the long-run cost per phase as the bounds age. With a
    /// helper, they come from its measurements instead, merged as they arrive.
    fn levels(&mut self, s: u32, t: u32, helper: Option<&mut Helper>) -> bool {
        let stale = self.cycle_phases > 1 && self.last_cost * self.cycle_phases >= self.cycle_cost;
        let stale = stale && helper.is_none();
        if let Some(helper) = helper
            && self.depth > 0
        {
            let result = match (helper.busy, self.wait_for_helper) {
                (false, _) => None,
                (true, false) => helper.results.try_recv().ok(),
                (true, true) => helper.results.recv().ok(),
            };
            if let Some(distances) = result {
                #[cfg(test)]
                if self.wait_for_helper {
                    let r = &self.residual;
                    source_distances(&r.offsets, &r.head, s, &mut self.scratch, &mut self.queue);
                    assert!(
                        distances.iter().zip(&self.scratch).all(|(d, now)| d <= now),
                        "a distance from the helper exceeds the current one"
                    );
                }
                // Distances from the source of an earlier residual graph: they have only
                // grown since, so each is still a lower bound.
                for (node, &d) in self.node.iter_mut().zip(&distances) {
                    node.from_source = node.from_source.max(d);
                }
                helper.spare = distances;
                helper.busy = false;
            }
            if !helper.busy {
                let request = Request {
                    changes: std::mem::take(&mut helper.changes),
                    buffer: std::mem::take(&mut helper.spare),
                };
                // A helper that has gone (it cannot panic) only leaves the bounds as they are.
                helper.busy = helper.requests.send(request).is_ok();
            }
        }
        let mut cost = 0;
        let mut bound = if self.depth == 0 {
            // No bounds yet (or edges added since they were found): the first search is
            // unpruned, and its labels give the first bounds.
            for n in self.node.iter_mut() {
                n.from_source = 0;
            }
            self.cycle_cost = 0;
            self.cycle_phases = 0;
            u32::MAX
        } else if stale {
            cost += self.distances_from_source(s);
            self.cycle_cost = 0;
            self.cycle_phases = 0;
            match self.node[t as usize].from_source {
                UNREACHED => return false,
                // Fresh: exactly the s–t distance.
                d => d,
            }
        } else {
            self.depth + 1
        };
        let mut misses = 0;
        loop {
            let (found, at_least) = self.levels_within(s, t, bound);
            cost += self.labelled;
            if found {
                break;
            }
            if at_least >= UNREACHED {
                // Nothing was left out but nodes the source cannot reach.
                return false;
            }
            // The s–t distance grew by more than guessed: try the least it can be, then
            // measure.
            misses += 1;
            bound = match misses {
                1 => at_least,
                2 => {
                    cost += self.distances_from_source(s);
                    match self.node[t as usize].from_source {
                        UNREACHED => return false,
                        d => d,
                    }
                }
                // The fresh bound admits every shortest path; this only guarantees an end.
                _ => u32::MAX,
            };
        }
        let base = self.base;
        let r = &self.residual;
        let depth = self.node[s as usize].label - base;
        // Each labelled node `u` lies on no s–t path shorter than `depth`, and its label is
        // at least its distance to `t`, so it is at least `depth - label` from `s`.
        for &u in &self.queue[..self.labelled] {
            let node = &mut self.node[u as usize];
            let bound = depth.saturating_sub(node.label - base);
            node.from_source = node.from_source.max(bound);
            self.cursor[u as usize] = r.offsets[u as usize];
        }
        self.depth = depth;
        self.last_cost = cost;
        self.cycle_cost += cost;
        self.cycle_phases += 1;
        true
    }

    /// Sets every node's [`Node::from_source`] to its exact residual distance from `s`;
    /// returns the number of nodes reached.
    fn distances_from_source(&mut self, s: u32) -> usize {
        let r = &self.residual;
        let reached = source_distances(&r.offsets, &r.head, s, &mut self.scratch, &mut self.queue);
        for (node, &d) in self.node.iter_mut().zip(&self.scratch) {
            node.from_source = d;
        }
        reached
    }

    /// Labels nodes with their breadth-first distance to `t` over unsaturated arcs,
    /// stopping once `s` is labelled, and labelling no node whose distance to `t` plus
    /// its bound from the source exceeds `bound`. Returns whether `s` was labelled and,
    /// when it was not, a lower bound on the s–t distance (`u32::MAX` when no node was
    /// left out, at least [`UNREACHED`] when only nodes the source cannot reach were).
    ///
    /// The lower bound: take any s–t path, its last node `x` that was not labelled and the
    /// labelled node `y` after it. The search, which ran out of nodes, scanned `y` and left
    /// `x` out at `label(y) + 1 + bound(x)`, which is at most the path's length because the
    /// labelled rest of the path is at least `label(y)` long. So the least such value over
    /// the nodes left out is at most every path's length.
    fn levels_within(&mut self, s: u32, t: u32, bound: u32) -> (bool, u32) {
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
                for n in self.node.iter_mut() {
                    n.label = 0;
                }
                self.base = 1;
            }
        }
        let base = self.base;
        let r = &self.residual;
        let (node, queue) = (&mut self.node, &mut self.queue);
        if queue.len() <= self.num_nodes {
            queue.resize(self.num_nodes + 1, 0);
        }
        node[t as usize].label = base;
        queue[0] = t;
        let (mut next, mut tail) = (0, 1);
        let mut at_least = u32::MAX;
        while next < tail && node[s as usize].label < base {
            let v = queue[next];
            next += 1;
            let lv = node[v as usize].label + 1;
            let to_t = lv - base;
            for &h in &r.head[r.row(v)] {
                let u = (h & NODE_MASK) as usize;
                let Node { label, from_source } = node[u];
                let open = (label < base) & (h & REVERSE_OPEN != 0);
                // No overflow: neither term is above 2^30.
                let through = to_t + from_source;
                let short = through <= bound;
                at_least = at_least.min(if open & !short { through } else { u32::MAX });
                let take = open & short;
                node[u].label = if take { lv } else { label };
                queue[tail] = u as u32;
                tail += usize::from(take);
            }
        }
        self.labelled = tail;
        (node[s as usize].label >= base, at_least)
    }

    /// Saturates every augmenting path of the level graph; returns the flow pushed, or
    /// `f64::INFINITY` on a path of infinite arcs (after applying what was pushed before
    /// it, so that the residuals stay a flow).
    ///
    /// The recursive search `push(u, limit)`, which sends up to `limit` from `u` along
    /// its arcs in the level graph and returns what went through, made iterative: a frame
    /// per node of the current path, each with what it may still send and what it has
    /// sent. An arc is updated when the search returns over it, once for all the flow that
    /// went through it since it was entered, not once per augmenting path.
    fn blocking_flow(&mut self, s: u32, t: u32, mut changes: Option<&mut Vec<(u32, u32)>>) -> f64 {
        let r = &mut self.residual;
        let (node, cursor, frames) = (&mut self.node, &mut self.cursor, &mut self.frames);
        let eps = r.epsilon;
        frames.clear();
        frames.push(Frame {
            node: s,
            by_remaining: false,
            remaining: f64::INFINITY,
            pushed: 0.0,
        });
        loop {
            let top = frames.len() - 1;
            let u = frames[top].node;
            let mut ret = if u == t {
                let f = frames[top].remaining;
                if f == f64::INFINITY {
                    frames.pop();
                    while let Some(child) = frames.pop() {
                        let Some(parent) = frames.last_mut() else {
                            break;
                        };
                        if child.pushed > 0.0 {
                            push(
                                r,
                                cursor[parent.node as usize] as usize,
                                child.pushed,
                                eps,
                                changes.as_deref_mut(),
                            );
                            parent.pushed += child.pushed;
                        }
                    }
                    return f64::INFINITY;
                }
                (f, true)
            } else {
                let want = node[u as usize].label - 1;
                let end = r.offsets[u as usize + 1];
                let mut a = cursor[u as usize];
                while a < end {
                    let h = r.head[a as usize];
                    if h & OPEN != 0 && node[(h & NODE_MASK) as usize].label == want {
                        break;
                    }
                    a += 1;
                }
                cursor[u as usize] = a;
                if a < end {
                    let frame = &mut frames[top];
                    let res = r.residual[a as usize];
                    frame.by_remaining = frame.remaining <= res;
                    let limit = frame.remaining.min(res);
                    let v = r.head[a as usize] & NODE_MASK;
                    frames.push(Frame {
                        node: v,
                        by_remaining: false,
                        remaining: limit,
                        pushed: 0.0,
                    });
                    continue;
                }
                // A dead end for the rest of the phase: unlabelled, so that no scan enters
                // it again (its label is not read again before the next search).
                node[u as usize].label = 0;
                (frames[top].pushed, false)
            };
            loop {
                frames.pop();
                let Some(parent) = frames.last_mut() else {
                    return ret.0;
                };
                let a = cursor[parent.node as usize];
                let (pushed, done) = ret;
                if pushed > 0.0 {
                    push(r, a as usize, pushed, eps, changes.as_deref_mut());
                    parent.pushed += pushed;
                    parent.remaining -= pushed;
                }
                if done && parent.by_remaining {
                    ret = (parent.pushed, true);
                    continue;
                }
                if !done {
                    cursor[parent.node as usize] = a + 1;
                }
                break;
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

/// Every node's residual distance from `s` over the open arcs of `head` (rows `offsets`),
/// [`UNREACHED`] where `s` cannot reach it; returns the number of nodes reached.
fn source_distances(
    offsets: &[u32],
    head: &[u32],
    s: u32,
    dist: &mut Vec<u32>,
    queue: &mut Vec<u32>,
) -> usize {
    let n = offsets.len() - 1;
    dist.clear();
    dist.resize(n, UNREACHED);
    // Every node enters the queue at most once: written by position, without branches on
    // the (unpredictable) outcome of each arc's test. What lies past the nodes reached is
    // left as it was.
    if queue.len() <= n {
        queue.resize(n + 1, 0);
    }
    dist[s as usize] = 0;
    queue[0] = s;
    let (mut next, mut tail) = (0, 1);
    while next < tail {
        let v = queue[next] as usize;
        next += 1;
        let d = dist[v] + 1;
        for &h in &head[offsets[v] as usize..offsets[v + 1] as usize] {
            let w = (h & NODE_MASK) as usize;
            let old = dist[w];
            let new = (old == UNREACHED) & (h & OPEN != 0);
            dist[w] = if new { d } else { old };
            queue[tail] = w as u32;
            tail += usize::from(new);
        }
    }
    tail
}

/// Networks of at least this many nodes measure their distances from the source on a
/// second thread, where one is free (see the module docs).
const HELPER_MIN_NODES: usize = 20_000;

/// The main thread's end of the thread that measures distances from the source.
struct Helper {
    requests: mpsc::Sender<Request>,
    results: mpsc::Receiver<Vec<u32>>,
    /// The arcs whose open flags changed since the last request, with their new packed
    /// heads: the helper's copy of the heads follows the residual graph by these.
    changes: Vec<(u32, u32)>,
    /// A distance buffer to hand back with the next request.
    spare: Vec<u32>,
    /// Whether a request is being worked on.
    busy: bool,
}

/// A measurement asked of the helper: bring the heads up to date, then measure.
struct Request {
    changes: Vec<(u32, u32)>,
    buffer: Vec<u32>,
}

/// The helper thread: measures the distances from `s` on its own copy of the heads,
/// once per request, until the main thread hangs up.
fn helper_loop(
    offsets: Vec<u32>,
    mut head: Vec<u32>,
    s: u32,
    requests: mpsc::Receiver<Request>,
    results: mpsc::Sender<Vec<u32>>,
) {
    let mut queue = Vec::new();
    while let Ok(Request {
        changes,
        mut buffer,
    }) = requests.recv()
    {
        for (a, h) in changes {
            head[a as usize] = h;
        }
        source_distances(&offsets, &head, s, &mut buffer, &mut queue);
        if results.send(buffer).is_err() {
            break;
        }
    }
}

/// A node on the blocking-flow search's path.
#[derive(Clone, Copy, Debug)]
struct Frame {
    node: u32,
    /// Whether the search below was limited by this frame's `remaining` rather than by the
    /// residual of the arc it took: if the search below sends all it may, so has this one.
    by_remaining: bool,
    /// How much more this node may send towards the sink (`f64::INFINITY` at the source).
    remaining: f64,
    /// How much it has sent (applied to the arcs below it, not yet to the arc into it).
    pushed: f64,
}

/// Sends `f` along arc `a`: its residual drops by `f`, its reverse's rises, and both
/// arcs' open flags follow; a flag that changes is logged in `changes`, if given.
#[inline(always)]
fn push(r: &mut Residual, a: usize, f: f64, eps: f64, changes: Option<&mut Vec<(u32, u32)>>) {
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
    use proptest::prelude::*;
    use std::collections::VecDeque;

    pub(super) const INF: f64 = INFINITE_CAPACITY;

    pub(super) fn network(n: usize, edges: &[(usize, usize, f64, f64)]) -> FlowNetwork {
        let mut g = FlowNetwork::new(n);
        for &(u, v, a, b) in edges {
            g.add_edge(u, v, a, b);
        }
        g
    }

    /// Checks the cut after a finite max flow: separates s from t, capacity = flow.
    pub(super) fn assert_min_cut(g: &FlowNetwork, s: usize, t: usize, flow: f64) {
        let side = g.min_cut_source_side(s);
        assert!(side[s] && !side[t], "cut must separate s from t");
        let cap = g.cut_capacity(&side);
        assert!(
            (cap - flow).abs() <= 1e-9 * (1.0 + flow.abs()),
            "cut {cap} != flow {flow}"
        );
    }

    /// CLRS Figure 26.1, six nodes: maximum flow 23 from 0 to 5.
    pub(super) const TEXTBOOK: [(usize, usize, f64, f64); 9] = [
        (0, 1, 16.0, 0.0),
        (0, 2, 13.0, 0.0),
        (2, 1, 4.0, 0.0),
        (1, 3, 12.0, 0.0),
        (3, 2, 9.0, 0.0),
        (2, 4, 14.0, 0.0),
        (4, 3, 7.0, 0.0),
        (3, 5, 20.0, 0.0),
        (4, 5, 4.0, 0.0),
    ];

    #[test]
    fn textbook_network() {
        let mut g = network(6, &TEXTBOOK);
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

    /// The edges of a `w × h` 4-connected grid, undirected, with capacities `cap()` in
    /// turn, and the source (node `w·h`) joined to its left column and the sink (`w·h + 1`)
    /// to its right one by infinite arcs.
    pub(super) fn left_right_grid(
        w: usize,
        h: usize,
        mut cap: impl FnMut() -> f64,
    ) -> Vec<(usize, usize, f64, f64)> {
        let (s, t) = (w * h, w * h + 1);
        let mut edges = Vec::new();
        for r in 0..h {
            for c in 0..w {
                let u = r * w + c;
                if c + 1 < w {
                    let x = cap();
                    edges.push((u, u + 1, x, x));
                }
                if r + 1 < h {
                    let x = cap();
                    edges.push((u, u + w, x, x));
                }
            }
            edges.push((s, r * w, INF, 0.0));
            edges.push((r * w + w - 1, t, INF, 0.0));
        }
        edges
    }

    /// A `w × h` left–right grid with pseudo-random capacities, a third of them zero.
    fn seeded_winding_grid(w: usize, h: usize, seed: u64) -> Vec<(usize, usize, f64, f64)> {
        let mut state = seed;
        left_right_grid(w, h, move || {
            state = state
                .wrapping_mul(6_364_136_223_846_793_005)
                .wrapping_add(1_442_695_040_888_963_407);
            let x = (state >> 11) as f64 / (1u64 << 53) as f64;
            if x < 0.33 { 0.0 } else { x }
        })
    }

    #[test]
    fn the_helper_changes_no_flow() {
        // With the helper's distances merged every phase, the searches label other nodes
        // off the shortest paths than without, but the blocking flows must be the same.
        for seed in 1..=4 {
            let (w, h) = (60, 40);
            let edges = seeded_winding_grid(w, h, seed);
            let n = w * h + 2;
            let mut plain = network(n, &edges);
            let mut helped = network(n, &edges);
            helped.helper_min_nodes = 0;
            helped.wait_for_helper = true;
            let f = plain.max_flow(n - 2, n - 1);
            assert_eq!(f.to_bits(), helped.max_flow(n - 2, n - 1).to_bits());
            assert_eq!(plain.residual.residual, helped.residual.residual);
            assert_min_cut(&helped, n - 2, n - 1, f);
        }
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
    pub(super) fn brute_force_min_cut(n: usize, edges: &[(usize, usize, f64, f64)]) -> f64 {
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
    pub(super) fn edmonds_karp(
        n: usize,
        edges: &[(usize, usize, f64, f64)],
        s: usize,
        t: usize,
    ) -> f64 {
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
    pub(super) fn capacity() -> impl Strategy<Value = f64> {
        prop_oneof![
            8 => (0u32..10).prop_map(f64::from),
            1 => Just(INF),
            2 => 0.0f64..10.0,
        ]
    }

    pub(super) fn random_network(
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

    /// A `w × h` 4-connected grid with the source joined to its left column and the sink to
    /// its right one by infinite arcs, and undirected capacities that are often zero: the
    /// augmenting paths wind, so the level searches run many phases and prune.
    pub(super) fn winding_grid() -> impl Strategy<Value = (usize, Vec<(usize, usize, f64, f64)>)> {
        (2usize..=24, 2usize..=12).prop_flat_map(|(w, h)| {
            let cap = prop_oneof![3 => Just(0.0), 5 => 0.01f64..1.0, 1 => Just(1.0)];
            proptest::collection::vec(cap, 2 * w * h).prop_map(move |caps| {
                let mut caps = caps.into_iter();
                let edges = left_right_grid(w, h, || caps.next().unwrap_or(0.0));
                (w * h + 2, edges)
            })
        })
    }

    pub(super) fn close(a: f64, b: f64) -> bool {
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
        fn winding_grids_match_edmonds_karp((n, edges) in winding_grid()) {
            let expected = edmonds_karp(n, &edges, n - 2, n - 1);
            let mut runs = Vec::new();
            for helped in [false, true] {
                let mut g = network(n, &edges);
                if helped {
                    g.helper_min_nodes = 0;
                    g.wait_for_helper = true;
                }
                let f = g.max_flow(n - 2, n - 1);
                prop_assert!(close(f, expected), "dinic {} vs edmonds-karp {}", f, expected);
                assert_min_cut(&g, n - 2, n - 1, f);
                runs.push((f.to_bits(), g.residual.residual.clone()));
            }
            // The helper changes which nodes off the shortest paths get labelled, never the
            // blocking flows: the flows agree to the bit.
            prop_assert!(runs[0] == runs[1], "the helper changed the flow");
        }

        #[test]
        fn large_networks_match_edmonds_karp((n, edges) in random_network(50..=300, 4)) {
            let expected = edmonds_karp(n, &edges, 0, n - 1);
            for helped in [false, true] {
                let mut g = network(n, &edges);
                if helped {
                    g.helper_min_nodes = 0;
                }
                let f = g.max_flow(0, n - 1);
                prop_assert!(close(f, expected), "dinic {} vs edmonds-karp {}", f, expected);
                if f.is_finite() {
                    assert_min_cut(&g, 0, n - 1, f);
                }
            }
        }
    }
}
