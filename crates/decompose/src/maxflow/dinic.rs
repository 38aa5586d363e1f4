//! Maximum flow by Dinic's algorithm, on the residual graph of a [`super::FlowNetwork`]
//! (`network.rs`), whose rows it orders breadth-first from the sink.
//!
//! Dinic's algorithm alternates two phases until the sink is unreachable: a breadth-first
//! search builds the *level graph* of shortest augmenting paths, then a depth-first search
//! saturates every one of them (a *blocking flow*).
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
//! # State
//!
//! The searches reuse their buffers across phases (and across calls). Labels carry a
//! per-phase base, so a new phase needs no clearing pass: a label below the current base is
//! stale. A node's label and its bound from the source sit side by side, since the level
//! search reads both for every arc it scans.
//!
//! # Cost
//!
//! A network whose augmenting paths must wind (a grid with the source on one side and the
//! sink on the other) needs many phases, each `O(m)`; networks with a short source–sink
//! distance, such as a decomposition's boundary bands or a grid with terminal arcs at every
//! node, need few. `docs/dinic.md` has the figures on the bench's grids, where the time
//! goes, and the designs measured against this one.

use super::network::{NODE_MASK, OPEN, REVERSE_OPEN, Residual, push};
use std::sync::mpsc;

/// [`Node::from_source`] of a node the source cannot reach (it never can again: see the
/// module docs); above every real distance, and small enough to add one to without
/// overflow.
const UNREACHED: u32 = 1 << 30;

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

/// Dinic's state: the labels and bounds from phase to phase, and the searches' buffers,
/// kept from call to call.
#[derive(Clone, Debug)]
pub(super) struct Dinic {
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

impl Dinic {
    /// A state for a network that has seen no phase yet.
    pub(super) fn new() -> Dinic {
        Dinic {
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

    /// Sends the maximum flow from `s` to `t` (positions in the rows) through `r`; returns
    /// the amount, or `f64::INFINITY` on a path of infinite arcs.
    pub(super) fn max_flow(&mut self, r: &mut Residual, s: u32, t: u32) -> f64 {
        let num_nodes = r.num_nodes();
        self.node.resize(num_nodes, Node::default());
        self.cursor.resize(num_nodes, 0);
        // Edges may have been added since the last call, and s and t may differ: the
        // first phase measures the distances from the source afresh.
        self.depth = 0;
        // A second thread is free unless this runs on a worker of a parallel loop, which
        // keeps every core busy already.
        let helped = num_nodes >= self.helper_min_nodes
            && rayon::current_thread_index().is_none()
            && std::thread::available_parallelism().is_ok_and(|n| n.get() > 1);
        if !helped {
            return self.phases(r, s, t, None);
        }
        std::thread::scope(|scope| {
            let (requests, requested) = mpsc::channel();
            let (measured, results) = mpsc::channel();
            let (offsets, head) = (r.offsets.clone(), r.head.clone());
            scope.spawn(move || helper_loop(offsets, head, s, requested, measured));
            let mut helper = Helper {
                requests,
                results,
                changes: Vec::new(),
                spare: Vec::new(),
                busy: false,
            };
            // Dropping `helper` on the way out hangs up, and the helper ends.
            self.phases(r, s, t, Some(&mut helper))
        })
    }

    /// Dinic's phases until the sink is unreachable (see [`super::FlowNetwork::max_flow`]).
    fn phases(&mut self, r: &mut Residual, s: u32, t: u32, mut helper: Option<&mut Helper>) -> f64 {
        let mut total = 0.0;
        while self.levels(r, s, t, helper.as_deref_mut()) {
            let pushed = self.blocking_flow(r, s, t, helper.as_mut().map(|h| &mut h.changes));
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
    fn levels(&mut self, r: &Residual, s: u32, t: u32, helper: Option<&mut Helper>) -> bool {
        let stale = self.cycle_phases > 1 && self.last_cost * self.cycle_phases >= self.cycle_cost;
        let stale = stale && helper.is_none();
        if let Some(helper) = helper
            && self.depth > 0
        {
            if let Some(distances) = helper.measured(self.wait_for_helper) {
                #[cfg(test)]
                self.check_helper_distances(r, s, &distances);
                self.raise_bounds(&distances);
                helper.spare = distances;
            }
            helper.ask();
        }
        let Some((bound, measured)) = self.first_bound(r, s, t, stale) else {
            return false;
        };
        let Some(searched) = self.label_shortest_paths(r, s, t, bound) else {
            return false;
        };
        self.end_level_search(r, s, measured + searched);
        true
    }

    /// Checks that `distances` from the helper are lower bounds on the current ones, when
    /// each phase waits for them (tests only: the search needs no such check).
    #[cfg(test)]
    fn check_helper_distances(&mut self, r: &Residual, s: u32, distances: &[u32]) {
        if self.wait_for_helper {
            source_distances(&r.offsets, &r.head, s, &mut self.scratch, &mut self.queue);
            assert!(
                distances.iter().zip(&self.scratch).all(|(d, now)| d <= now),
                "a distance from the helper exceeds the current one"
            );
        }
    }

    /// Raises each node's bound from the source to its distance in `distances`.
    fn raise_bounds(&mut self, distances: &[u32]) {
        // Distances from the source of an earlier residual graph: they have only grown
        // since, so each is still a lower bound.
        for (node, &d) in self.node.iter_mut().zip(distances) {
            node.from_source = node.from_source.max(d);
        }
    }

    /// The bound the level search tries first, with the nodes searched to find it, or
    /// `None` when exact distances from the source show `t` unreachable.
    fn first_bound(&mut self, r: &Residual, s: u32, t: u32, stale: bool) -> Option<(u32, usize)> {
        if self.depth == 0 {
            // No bounds yet (or edges added since they were found): the first search is
            // unpruned, and its labels give the first bounds.
            for n in self.node.iter_mut() {
                n.from_source = 0;
            }
            self.cycle_cost = 0;
            self.cycle_phases = 0;
            Some((u32::MAX, 0))
        } else if stale {
            let cost = self.distances_from_source(r, s);
            self.cycle_cost = 0;
            self.cycle_phases = 0;
            match self.node[t as usize].from_source {
                UNREACHED => None,
                // Fresh: exactly the s–t distance.
                d => Some((d, cost)),
            }
        } else {
            Some((self.depth + 1, 0))
        }
    }

    /// Runs the pruned search from `bound` on, loosening the bound until the source is
    /// labelled; returns the nodes searched, or `None` when `t` is unreachable.
    fn label_shortest_paths(&mut self, r: &Residual, s: u32, t: u32, bound: u32) -> Option<usize> {
        let mut bound = bound;
        let mut cost = 0;
        let mut misses = 0;
        loop {
            let (found, at_least) = self.levels_within(r, s, t, bound);
            cost += self.labelled;
            if found {
                return Some(cost);
            }
            if at_least >= UNREACHED {
                // Nothing was left out but nodes the source cannot reach.
                return None;
            }
            // The s–t distance grew by more than guessed: try the least it can be, then
            // measure.
            misses += 1;
            bound = match misses {
                1 => at_least,
                2 => {
                    cost += self.distances_from_source(r, s);
                    match self.node[t as usize].from_source {
                        UNREACHED => return None,
                        d => d,
                    }
                }
                // The fresh bound admits every shortest path; this only guarantees an end.
                _ => u32::MAX,
            };
        }
    }

    /// Raises the labelled nodes' bounds from the source by this phase's labels, resets
    /// their current arcs, and records the phase's s–t distance and its `cost` in nodes
    /// searched.
    fn end_level_search(&mut self, r: &Residual, s: u32, cost: usize) {
        let base = self.base;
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
    }

    /// Sets every node's [`Node::from_source`] to its exact residual distance from `s`;
    /// returns the number of nodes reached.
    fn distances_from_source(&mut self, r: &Residual, s: u32) -> usize {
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
    fn levels_within(&mut self, r: &Residual, s: u32, t: u32, bound: u32) -> (bool, u32) {
        let num_nodes = r.num_nodes();
        // Labels of this phase are `base..=base + num_nodes`; all earlier ones are
        // below `base`. Start over from zero labels when the next range would overflow.
        let span = num_nodes as u32 + 1;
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
        let (node, queue) = (&mut self.node, &mut self.queue);
        if queue.len() <= num_nodes {
            queue.resize(num_nodes + 1, 0);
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
    fn blocking_flow(
        &mut self,
        r: &mut Residual,
        s: u32,
        t: u32,
        mut changes: Option<&mut Vec<(u32, u32)>>,
    ) -> f64 {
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

impl Helper {
    /// The distances the helper has measured, if it was asked and has answered (waiting
    /// for the answer if `wait`); the helper is idle again once they are taken.
    fn measured(&mut self, wait: bool) -> Option<Vec<u32>> {
        let result = match (self.busy, wait) {
            (false, _) => None,
            (true, false) => self.results.try_recv().ok(),
            (true, true) => self.results.recv().ok(),
        };
        if result.is_some() {
            self.busy = false;
        }
        result
    }

    /// Asks an idle helper for its next measurement, handing it the flags changed since
    /// the last request and a buffer to measure into.
    fn ask(&mut self) {
        if !self.busy {
            let request = Request {
                changes: std::mem::take(&mut self.changes),
                buffer: std::mem::take(&mut self.spare),
            };
            // A helper that has gone (it cannot panic) only leaves the bounds as they are.
            self.busy = self.requests.send(request).is_ok();
        }
    }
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

#[cfg(test)]
mod tests {
    use crate::maxflow::FlowNetwork;
    use crate::maxflow::fixtures::{
        INF, TEXTBOOK, assert_min_cut, brute_force_min_cut, close, edmonds_karp, left_right_grid,
        network, random_network, winding_grid,
    };
    use proptest::prelude::*;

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
            helped.dinic.helper_min_nodes = 0;
            helped.dinic.wait_for_helper = true;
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
                    g.dinic.helper_min_nodes = 0;
                    g.dinic.wait_for_helper = true;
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
                    g.dinic.helper_min_nodes = 0;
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
