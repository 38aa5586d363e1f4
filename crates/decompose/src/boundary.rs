//! Boundaries between patches (`docs/algorithm.md` §5): the fuzzy faces between two patches are
//! assigned by a minimum cut through them, or greedily by distance; then stray islands are
//! merged so that patches are connected pieces of the surface.

use crate::dijkstra::Dijkstra;
use crate::dual::DualGraph;
use crate::fuzzy::{FUZZY, FuzzySplit};
use crate::maxflow::{FlowNetwork, INFINITE_CAPACITY, MaxFlowMethod};
use crate::params::BoundaryMode;
use std::collections::BTreeMap;

/// Labels every face of `split` (no face stays fuzzy) by `mode`. Returns the labels.
pub fn assign_fuzzy(graph: &DualGraph, split: &FuzzySplit, mode: BoundaryMode) -> Vec<u32> {
    let mut labels = split.labels.clone();
    if split.fuzzy_count() == 0 {
        return labels;
    }
    match mode {
        BoundaryMode::MinCut => min_cut(graph, split, &mut labels),
        BoundaryMode::Greedy => greedy(graph, split, &mut labels),
    }
    labels
}

fn min_cut(graph: &DualGraph, split: &FuzzySplit, labels: &mut [u32]) {
    let g = &graph.graph;
    let n = g.num_nodes();
    // Fuzzy faces grouped by their two most probable patches, in a fixed order.
    let mut regions: BTreeMap<(u32, u32), Vec<u32>> = BTreeMap::new();
    for f in 0..n {
        if split.labels[f] == FUZZY {
            let (a, b) = split.top_two(f);
            let key = (a.min(b) as u32, a.max(b) as u32);
            regions.entry(key).or_default().push(f as u32);
        }
    }
    let mut local = vec![u32::MAX; n];
    let mut nodes: Vec<u32> = Vec::new();
    for (&(a, b), region) in &regions {
        nodes.clear();
        for &f in region {
            local[f as usize] = nodes.len() as u32;
            nodes.push(f);
        }
        // V_CA and V_CB: assigned faces of A or B next to the region.
        for &f in region {
            for &v in neighbours(g, f as usize) {
                let v = v as usize;
                let l = split.labels[v];
                if (l == a || l == b) && local[v] == u32::MAX {
                    local[v] = nodes.len() as u32;
                    nodes.push(v as u32);
                }
            }
        }
        let (s, t) = (nodes.len(), nodes.len() + 1);
        let mut net = FlowNetwork::new(nodes.len() + 2);
        // About 1.5 arcs a node within the network, one terminal arc at most.
        net.reserve_edges(3 * nodes.len());
        for (i, &f) in nodes.iter().enumerate() {
            let f = f as usize;
            match split.labels[f] {
                l if l == a => {
                    net.add_edge(s, i, INFINITE_CAPACITY, 0.0);
                }
                l if l == b => {
                    net.add_edge(i, t, INFINITE_CAPACITY, 0.0);
                }
                _ => {}
            }
            for arc in g.offsets[f] as usize..g.offsets[f + 1] as usize {
                let v = g.targets[arc] as usize;
                let j = local[v];
                if j != u32::MAX && (i as u32) < j {
                    let c = graph.capacity(arc);
                    net.add_edge(i, j as usize, c, c);
                }
            }
        }
        // A band's source and sink arcs line both its long sides: its augmenting paths
        // are short and many.
        net.max_flow_by(s, t, MaxFlowMethod::for_band(net.num_nodes()));
        let source_side = net.min_cut_source_side(s);
        // Region faces joined to neither side by any path take their most probable patch.
        let touched = reachable_from_assigned(g, &nodes, &local, split);
        for (i, &f) in nodes.iter().enumerate().take(region.len()) {
            let f = f as usize;
            labels[f] = if !touched[i] {
                split.top_two(f).0 as u32
            } else if source_side[i] {
                a
            } else {
                b
            };
        }
        for &f in &nodes {
            local[f as usize] = u32::MAX;
        }
    }
}

/// Which nodes of the network (`nodes`, indexed through `local`) are connected to an assigned
/// face within the network.
fn reachable_from_assigned(
    g: &crate::graph::CsrGraph,
    nodes: &[u32],
    local: &[u32],
    split: &FuzzySplit,
) -> Vec<bool> {
    let mut seen = vec![false; nodes.len()];
    let mut stack: Vec<usize> = Vec::new();
    for (i, &f) in nodes.iter().enumerate() {
        if split.labels[f as usize] != FUZZY {
            seen[i] = true;
            stack.push(i);
        }
    }
    while let Some(i) = stack.pop() {
        for &v in neighbours(g, nodes[i] as usize) {
            let j = local[v as usize];
            if j != u32::MAX && !seen[j as usize] {
                seen[j as usize] = true;
                stack.push(j as usize);
            }
        }
    }
    seen
}

fn greedy(graph: &DualGraph, split: &FuzzySplit, labels: &mut [u32]) {
    let sources: Vec<u32> = (0..labels.len() as u32)
        .filter(|&f| split.labels[f as usize] != FUZZY)
        .collect();
    if sources.is_empty() {
        for (f, l) in labels.iter_mut().enumerate() {
            *l = split.top_two(f).0 as u32;
        }
        return;
    }
    let mut d = Dijkstra::new();
    let (_, origin) = d.run_multi(&graph.graph, &sources);
    for (f, l) in labels.iter_mut().enumerate() {
        if *l == FUZZY {
            *l = match origin[f] {
                u32::MAX => split.top_two(f).0 as u32,
                o => split.labels[sources[o as usize] as usize],
            };
        }
    }
}

/// Merges every connected piece of a patch that has fewer than `min_island` faces and is
/// not the patch's largest piece into the neighbouring patch it shares the longest boundary
/// with. Returns the number of pieces merged.
pub fn merge_islands(graph: &DualGraph, labels: &mut [u32], min_island: usize) -> usize {
    let g = &graph.graph;
    let mut merged = 0;
    // A merge can only join pieces, so a few passes reach a fixed point.
    for _ in 0..4 {
        let (piece, sizes, roots) = rooted_pieces(g, labels);
        // Each piece's label is its first face's: a merge relabels only the merged piece's
        // faces, so it holds through the pass.
        let label_of: Vec<u32> = roots.iter().map(|&f| labels[f as usize]).collect();
        let mut largest: BTreeMap<u32, (usize, u32)> = BTreeMap::new();
        for (p, &size) in sizes.iter().enumerate() {
            let e = largest.entry(label_of[p]).or_insert((0, u32::MAX));
            if size > e.0 {
                *e = (size, p as u32);
            }
        }
        // The pieces to merge, in piece order, and their faces in face order.
        let small: Vec<u32> = (0..sizes.len() as u32)
            .filter(|&p| sizes[p as usize] < min_island && largest[&label_of[p as usize]].1 != p)
            .collect();
        if small.is_empty() {
            break;
        }
        let mut slot = vec![u32::MAX; sizes.len()];
        for (i, &p) in small.iter().enumerate() {
            slot[p as usize] = i as u32;
        }
        let mut members: Vec<Vec<u32>> = small
            .iter()
            .map(|&p| Vec::with_capacity(sizes[p as usize]))
            .collect();
        for (f, &p) in piece.iter().enumerate() {
            if let Some(m) = members.get_mut(slot[p as usize] as usize) {
                m.push(f as u32);
            }
        }
        let mut changed = false;
        let mut shared: BTreeMap<u32, f32> = BTreeMap::new();
        for (&p, members) in small.iter().zip(&members) {
            let l = label_of[p as usize];
            shared.clear();
            for &f in members {
                let f = f as usize;
                for arc in g.offsets[f] as usize..g.offsets[f + 1] as usize {
                    let v = g.targets[arc] as usize;
                    if piece[v] != p {
                        *shared.entry(labels[v]).or_insert(0.0) += graph.edge_length[arc];
                    }
                }
            }
            let target = shared
                .iter()
                .filter(|&(&l2, _)| l2 != l)
                .max_by(|a, b| a.1.total_cmp(b.1).then(b.0.cmp(a.0)))
                .map(|(&l2, _)| l2);
            if let Some(t) = target {
                for &f in members {
                    labels[f as usize] = t;
                }
                merged += 1;
                changed = true;
            }
        }
        if !changed {
            break;
        }
    }
    merged
}

/// Connected pieces of equal label: the piece of each face and the size of each piece.
/// Pieces are numbered by their first face.
pub fn pieces(g: &crate::graph::CsrGraph, labels: &[u32]) -> (Vec<u32>, Vec<usize>) {
    let (piece, sizes, _) = rooted_pieces(g, labels);
    (piece, sizes)
}

/// [`pieces`], with the first face of each piece.
fn rooted_pieces(g: &crate::graph::CsrGraph, labels: &[u32]) -> (Vec<u32>, Vec<usize>, Vec<u32>) {
    let n = labels.len();
    let mut piece = vec![u32::MAX; n];
    let mut sizes = Vec::new();
    let mut roots = Vec::new();
    // A breadth-first search per piece. Every face enters the queue once over all of them,
    // written by position without branching on each neighbour's (unpredictable) test; the
    // one slot past the end takes the writes after the last face is in.
    let mut queue = vec![0u32; n + 1];
    let (mut next, mut tail) = (0, 0);
    for root in 0..n {
        if piece[root] != u32::MAX {
            continue;
        }
        roots.push(root as u32);
        let id = sizes.len() as u32;
        piece[root] = id;
        queue[tail] = root as u32;
        tail += 1;
        let start = next;
        while next < tail {
            let f = queue[next] as usize;
            next += 1;
            let label = labels[f];
            for &v in neighbours(g, f) {
                let v = v as usize;
                let old = piece[v];
                let take = (old == u32::MAX) & (labels[v] == label);
                piece[v] = if take { id } else { old };
                queue[tail] = v as u32;
                tail += usize::from(take);
            }
        }
        sizes.push(next - start);
    }
    (piece, sizes, roots)
}

/// The neighbours of node `u` (the arcs' heads only: the searches here need no weights).
fn neighbours(g: &crate::graph::CsrGraph, u: usize) -> &[u32] {
    &g.targets[g.offsets[u] as usize..g.offsets[u + 1] as usize]
}

/// Σ of min-cut capacities over the arcs whose faces have different labels (each once), and
/// the number of those arcs.
pub fn cut_cost(graph: &DualGraph, labels: &[u32]) -> (f64, usize) {
    let g = &graph.graph;
    let mut cost = 0.0;
    let mut arcs = 0;
    for u in 0..g.num_nodes() {
        for arc in g.offsets[u] as usize..g.offsets[u + 1] as usize {
            let v = g.targets[arc] as usize;
            if u < v && labels[u] != labels[v] {
                cost += graph.capacity(arc);
                arcs += 1;
            }
        }
    }
    (cost, arcs)
}
