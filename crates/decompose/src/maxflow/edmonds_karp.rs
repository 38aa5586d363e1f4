//! Textbook Edmonds–Karp (the shortest augmenting path by breadth-first search, one path a
//! search) on an adjacency-list residual graph: the independent reference the max-flow
//! tests check Dinic's and Boykov–Kolmogorov's against, and the baseline the `dinic` bench
//! times them beside. It depends on nothing else of the crate, so the bench includes this
//! very file (`#[path]`).

use std::collections::VecDeque;

/// The maximum flow from `s` to `t` of the network of `n` nodes whose arcs are `(u, v,
/// capacity u → v, capacity v → u)`; infinite when an augmenting path of infinite
/// capacity exists.
pub fn edmonds_karp(n: usize, arcs: &[(usize, usize, f64, f64)], s: usize, t: usize) -> f64 {
    let mut head = Vec::with_capacity(2 * arcs.len());
    let mut cap = Vec::with_capacity(2 * arcs.len());
    let mut adj = vec![Vec::new(); n];
    for &(u, v, a, b) in arcs {
        adj[u].push(head.len());
        head.push(v);
        cap.push(a);
        adj[v].push(head.len());
        head.push(u);
        cap.push(b);
    }
    let mut total = 0.0;
    let mut parent_arc = vec![usize::MAX; n];
    let mut queue = VecDeque::new();
    loop {
        parent_arc.fill(usize::MAX);
        queue.clear();
        queue.push_back(s);
        'search: while let Some(u) = queue.pop_front() {
            for &a in &adj[u] {
                let v = head[a];
                if v != s && parent_arc[v] == usize::MAX && cap[a] > 1e-12 {
                    parent_arc[v] = a;
                    if v == t {
                        break 'search;
                    }
                    queue.push_back(v);
                }
            }
        }
        if s == t || parent_arc[t] == usize::MAX {
            return total;
        }
        let mut b = f64::INFINITY;
        let mut v = t;
        while v != s {
            b = b.min(cap[parent_arc[v]]);
            v = head[parent_arc[v] ^ 1];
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
