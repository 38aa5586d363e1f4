//! Boykov–Kolmogorov max-flow on the residual graph of a [`super::FlowNetwork`].
//!
//! Two search trees grow, one from the source over arcs with residual capacity out of
//! it and one from the sink over arcs with residual capacity into it; where they meet
//! lies an augmenting path. After the augmentation the nodes whose tree arc was
//! saturated are orphans, and each either finds a new parent in its tree (one whose own
//! path leads to the root) or leaves its tree, its children becoming orphans in turn.
//! The trees are kept, not rebuilt, from one path to the next, which is what makes the
//! method fast on networks of many short paths.
//!
//! The searches ask only whether an arc is open, which the flag bits of its head say
//! (kept in step with the residuals by every push, as for Dinic); the residuals
//! themselves are read along the paths augmented.
//!
//! At the end the source tree is the set of nodes the source reaches in the residual
//! graph: every residual arc out of the tree was followed while it grew, and none led
//! to the sink's tree.

use super::network::{NODE_MASK, OPEN, REVERSE_OPEN, Residual, push};
use std::collections::VecDeque;

/// A node's tree.
const FREE: u8 = 0;
const SOURCE: u8 = 1;
const SINK: u8 = 2;

/// [`State::parent`] of a root.
const ROOT: u32 = u32::MAX;
/// [`State::parent`] of an orphan.
const ORPHAN: u32 = u32::MAX - 1;

/// The two trees, per node (by position in the rows).
struct State {
    /// [`FREE`], [`SOURCE`] or [`SINK`].
    tree: Vec<u8>,
    /// The arc from the node to its parent, or [`ROOT`] or [`ORPHAN`].
    parent: Vec<u32>,
    /// Distance to the root, valid when `stamp` is `time`: the paper's heuristic, which
    /// lets an orphan take the nearest of its possible parents, and lets the growth hang a
    /// node on a nearer parent.
    dist: Vec<u32>,
    stamp: Vec<u32>,
    /// Whether the node is in `queue`, the nodes whose growth is pending.
    active: Vec<bool>,
    queue: VecDeque<u32>,
    /// Nodes whose tree arc an augmentation saturated, waiting for a new parent.
    orphans: Vec<u32>,
    /// Counts the augmentations.
    time: u32,
    /// Where the growth from each root goes on (see [`grow`]).
    root_cursor: [usize; 2],
}

impl State {
    /// The trees at the start of a run from `s` to `t`: each root alone in its tree, active.
    fn new(r: &Residual, s: u32, t: u32) -> State {
        let n = r.num_nodes();
        let mut st = State {
            tree: vec![FREE; n],
            parent: vec![ORPHAN; n],
            dist: vec![0; n],
            stamp: vec![0; n],
            active: vec![false; n],
            queue: VecDeque::new(),
            orphans: Vec::new(),
            time: 1,
            root_cursor: [
                r.offsets[s as usize] as usize,
                r.offsets[t as usize] as usize,
            ],
        };
        for (root, tree) in [(s, SOURCE), (t, SINK)] {
            st.tree[root as usize] = tree;
            st.parent[root as usize] = ROOT;
            st.stamp[root as usize] = 1;
            st.active[root as usize] = true;
            st.queue.push_back(root);
        }
        st
    }

    /// The next node to grow from: `current` if it is still in a tree, else the first
    /// active node of the queue that is; `None` when no active node is left.
    fn next_active(&mut self, current: Option<u32>) -> Option<u32> {
        match current {
            Some(p) if self.tree[p as usize] != FREE => Some(p),
            _ => loop {
                let p = self.queue.pop_front()?;
                self.active[p as usize] = false;
                if self.tree[p as usize] != FREE {
                    break Some(p);
                }
            },
        }
    }
}

/// Sends the maximum flow from `s` to `t` (positions in the rows) through `r`; returns
/// the amount, or `f64::INFINITY` on a path of infinite arcs.
pub(super) fn max_flow(r: &mut Residual, s: u32, t: u32) -> f64 {
    let eps = r.epsilon;
    let mut st = State::new(r, s, t);
    let mut total = 0.0;
    let mut current: Option<u32> = None;
    loop {
        // The next active node: the one that just found a path, if it still is.
        let Some(p) = st.next_active(current.take()) else {
            return total;
        };
        let Some(m) = grow(r, &mut st, p) else {
            continue;
        };
        // p stays active: it may have more paths.
        current = Some(p);
        st.time += 1;
        let pushed = augment(r, &mut st, m, eps);
        if pushed == f64::INFINITY {
            return f64::INFINITY;
        }
        total += pushed;
        adopt(r, &mut st);
    }
}

/// Grows `p`'s tree along `p`'s arcs, adding free nodes on the way, up to the first arc
/// into the other tree; returns that arc, oriented from the source side to the sink side.
fn grow(r: &Residual, st: &mut State, p: u32) -> Option<u32> {
    let tree = st.tree[p as usize];
    // A root's arcs are scanned once over the whole run, from where the last growth
    // from it stopped: a root's residuals only fall (no path runs into it), so a
    // node it reached and lost cannot be reached from it again, and a node that
    // left the root's tree was no child of it (an open arc from the root would have
    // been its new parent).
    let root = st.parent[p as usize] == ROOT;
    let start = if root {
        st.root_cursor[usize::from(tree == SINK)]
    } else {
        r.offsets[p as usize] as usize
    };
    // The source tree grows along open arcs, the sink tree against them.
    let grows = if tree == SOURCE { OPEN } else { REVERSE_OPEN };
    for a in start..r.offsets[p as usize + 1] as usize {
        let h = r.head[a];
        if h & grows == 0 {
            continue;
        }
        let q = (h & NODE_MASK) as usize;
        match st.tree[q] {
            FREE => {
                st.tree[q] = tree;
                st.parent[q] = r.reverse[a];
                st.dist[q] = st.dist[p as usize] + 1;
                st.stamp[q] = st.stamp[p as usize];
                if !st.active[q] {
                    st.active[q] = true;
                    st.queue.push_back(q as u32);
                }
            }
            x if x != tree => {
                if root {
                    st.root_cursor[usize::from(tree == SINK)] = a;
                }
                // The arc from the source side to the sink side.
                return Some(if tree == SOURCE {
                    a as u32
                } else {
                    r.reverse[a]
                });
            }
            _ => {
                // Same tree: take the shorter way to the root (the heuristic of the
                // paper), only where q's distance is known to be current.
                if st.stamp[q] <= st.stamp[p as usize] && st.dist[q] > st.dist[p as usize] {
                    st.parent[q] = r.reverse[a];
                    st.stamp[q] = st.stamp[p as usize];
                    st.dist[q] = st.dist[p as usize] + 1;
                }
            }
        }
    }
    if root {
        st.root_cursor[usize::from(tree == SINK)] = r.offsets[p as usize + 1] as usize;
    }
    None
}

/// Pushes the bottleneck along the path through the middle arc `m` and makes orphans of
/// the nodes whose tree arc it saturates.
fn augment(r: &mut Residual, st: &mut State, m: u32, eps: f64) -> f64 {
    let m = m as usize;
    let mut bottleneck = r.residual[m];
    // Source side: from the tail of m up to the source, over the arcs parent → node.
    let mut x = (r.head[r.reverse[m] as usize] & NODE_MASK) as usize;
    while st.parent[x] != ROOT {
        let up = st.parent[x] as usize;
        bottleneck = bottleneck.min(r.residual[r.reverse[up] as usize]);
        x = (r.head[up] & NODE_MASK) as usize;
    }
    let mut y = (r.head[m] & NODE_MASK) as usize;
    while st.parent[y] != ROOT {
        let up = st.parent[y] as usize;
        bottleneck = bottleneck.min(r.residual[up]);
        y = (r.head[up] & NODE_MASK) as usize;
    }
    if bottleneck == f64::INFINITY {
        return f64::INFINITY;
    }
    push(r, m, bottleneck, eps, None);
    let mut x = (r.head[r.reverse[m] as usize] & NODE_MASK) as usize;
    while st.parent[x] != ROOT {
        let up = st.parent[x] as usize;
        let down = r.reverse[up] as usize;
        push(r, down, bottleneck, eps, None);
        let next = (r.head[up] & NODE_MASK) as usize;
        if r.residual[down] <= eps {
            st.parent[x] = ORPHAN;
            st.orphans.push(x as u32);
        }
        x = next;
    }
    let mut y = (r.head[m] & NODE_MASK) as usize;
    while st.parent[y] != ROOT {
        let up = st.parent[y] as usize;
        push(r, up, bottleneck, eps, None);
        let next = (r.head[up] & NODE_MASK) as usize;
        if r.residual[up] <= eps {
            st.parent[y] = ORPHAN;
            st.orphans.push(y as u32);
        }
        y = next;
    }
    bottleneck
}

/// Finds each orphan a new parent in its tree, or frees it.
fn adopt(r: &Residual, st: &mut State) {
    while let Some(o) = st.orphans.pop() {
        let o = o as usize;
        let tree = st.tree[o];
        let mut best: Option<(u32, u32)> = None; // (arc o → parent, distance)
        // A parent q must send to o (source tree) or receive from o (sink tree).
        let feeds = if tree == SOURCE { REVERSE_OPEN } else { OPEN };
        for a in r.row(o as u32) {
            let h = r.head[a];
            let q = (h & NODE_MASK) as usize;
            if h & feeds == 0 || st.tree[q] != tree || st.parent[q] == ORPHAN {
                continue;
            }
            // Does q's path lead to the root? Walk up until a node known to be current.
            let mut d = 0u32;
            let mut j = q;
            let valid = loop {
                if st.stamp[j] == st.time {
                    d += st.dist[j];
                    break true;
                }
                d += 1;
                match st.parent[j] {
                    ROOT => {
                        st.stamp[j] = st.time;
                        st.dist[j] = 0;
                        d -= 1;
                        break true;
                    }
                    ORPHAN => break false,
                    up => j = (r.head[up as usize] & NODE_MASK) as usize,
                }
            };
            if !valid {
                continue;
            }
            if best.is_none_or(|(_, bd)| d < bd) {
                best = Some((a as u32, d));
            }
            // Stamp the path walked with its distances.
            let mut j = q;
            let mut dj = d;
            while st.stamp[j] != st.time {
                st.stamp[j] = st.time;
                st.dist[j] = dj;
                dj = dj.saturating_sub(1);
                j = (r.head[st.parent[j] as usize] & NODE_MASK) as usize;
            }
        }
        if let Some((a, d)) = best {
            st.parent[o] = a;
            st.stamp[o] = st.time;
            st.dist[o] = d + 1;
            continue;
        }
        // No parent: o leaves its tree; its neighbours in the tree that could reach it
        // become active, and its children orphans.
        for a in r.row(o as u32) {
            let h = r.head[a];
            let q = (h & NODE_MASK) as usize;
            if st.tree[q] != tree {
                continue;
            }
            // (A root has no arc left to grow along that could matter: see grow.)
            if h & feeds != 0 && !st.active[q] && st.parent[q] != ROOT {
                st.active[q] = true;
                st.queue.push_back(q as u32);
            }
            let pq = st.parent[q];
            if pq != ROOT && pq != ORPHAN && (r.head[pq as usize] & NODE_MASK) as usize == o {
                st.parent[q] = ORPHAN;
                st.orphans.push(q as u32);
            }
        }
        st.tree[o] = FREE;
    }
}

#[cfg(test)]
mod tests {
    use crate::maxflow::fixtures::{
        INF, TEXTBOOK, assert_min_cut, brute_force_min_cut, close, edmonds_karp, left_right_grid,
        network, random_network, winding_grid,
    };
    use crate::maxflow::{FlowNetwork, MaxFlowMethod};
    use proptest::prelude::*;

    const BK: MaxFlowMethod = MaxFlowMethod::BoykovKolmogorov;

    /// Solves `edges` from `s` to `t` by both methods; checks that they agree on the flow
    /// and on the source side of the cut, and that the cut is a minimum one. Returns the
    /// flow.
    fn both(n: usize, edges: &[(usize, usize, f64, f64)], s: usize, t: usize) -> f64 {
        let mut dinic = network(n, edges);
        let mut bk = network(n, edges);
        let f = bk.max_flow_by(s, t, BK);
        let expected = dinic.max_flow(s, t);
        assert!(close(f, expected), "bk {f} vs dinic {expected}");
        if f.is_finite() {
            assert_min_cut(&bk, s, t, f);
            assert_eq!(bk.min_cut_source_side(s), dinic.min_cut_source_side(s));
        }
        f
    }

    #[test]
    fn textbook_network() {
        assert_eq!(both(6, &TEXTBOOK, 0, 5), 23.0);
        // And in the other direction, where nothing flows back along the directed arcs.
        assert_eq!(both(6, &TEXTBOOK, 5, 0), 0.0);
    }

    #[test]
    fn infinite_arcs_and_infinite_paths() {
        let finite_cut = [
            (0, 1, INF, INF),
            (1, 2, 1.0, 1.0),
            (2, 4, INF, INF),
            (0, 3, INF, INF),
            (3, 4, 2.0, 2.0),
        ];
        assert_eq!(both(5, &finite_cut, 0, 4), 3.0);
        let infinite = [
            (0, 1, 5.0, 5.0),
            (1, 3, 5.0, 5.0),
            (0, 2, INF, INF),
            (2, 3, INF, INF),
        ];
        let mut g = network(4, &infinite);
        assert_eq!(g.max_flow_by(0, 3, BK), f64::INFINITY);
    }

    #[test]
    fn disconnected_trivial_and_added_edges() {
        assert_eq!(both(4, &[(0, 1, 1.0, 1.0), (2, 3, 1.0, 1.0)], 0, 3), 0.0);
        let mut g = network(3, &[(0, 1, 2.0, 0.0), (1, 2, 1.0, 0.0)]);
        assert_eq!(g.max_flow_by(1, 1, BK), 0.0);
        assert_eq!(g.max_flow_by(0, 2, BK), 1.0);
        // Edges added after a flow: the next call sends only what they allow on top.
        g.add_edge(1, 2, 5.0, 0.0);
        assert_eq!(g.max_flow_by(0, 2, BK), 1.0);
        assert_min_cut(&g, 0, 2, 2.0);
    }

    #[test]
    fn terminal_arcs_at_every_node() {
        // Every node of a grid tied to both terminals: the roots have as many arcs as the
        // grid has nodes, which the growth must not scan again after each path.
        let (w, h) = (60, 50);
        let mut edges = left_right_grid(w, h, || 1.0);
        let (s, t) = (w * h, w * h + 1);
        edges.retain(|&(u, v, _, _)| u != s && v != t);
        for u in 0..w * h {
            edges.push((s, u, 0.5 + (u % 7) as f64 * 0.25, 0.0));
            edges.push((u, t, 0.5 + (u % 5) as f64 * 0.3, 0.0));
        }
        both(w * h + 2, &edges, s, t);
    }

    #[test]
    fn long_path_needs_no_recursion() {
        let n = 200_000;
        let mut g = FlowNetwork::new(n);
        for u in 0..n - 1 {
            g.add_edge(u, u + 1, 1.0 + (u % 7) as f64, 0.0);
        }
        assert_eq!(g.max_flow_by(0, n - 1, BK), 1.0);
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(256))]

        #[test]
        fn small_networks_match_brute_force((n, edges) in random_network(2..=8, 3)) {
            let f = both(n, &edges, 0, n - 1);
            let expected = brute_force_min_cut(n, &edges);
            prop_assert!(close(f, expected), "bk {} vs brute force {}", f, expected);
        }
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(48))]

        #[test]
        fn winding_grids_match_edmonds_karp((n, edges) in winding_grid()) {
            let f = both(n, &edges, n - 2, n - 1);
            let expected = edmonds_karp(n, &edges, n - 2, n - 1);
            prop_assert!(close(f, expected), "bk {} vs edmonds-karp {}", f, expected);
        }

        #[test]
        fn large_networks_match_edmonds_karp((n, edges) in random_network(50..=300, 4)) {
            let f = both(n, &edges, 0, n - 1);
            let expected = edmonds_karp(n, &edges, 0, n - 1);
            prop_assert!(close(f, expected), "bk {} vs edmonds-karp {}", f, expected);
        }
    }
}
