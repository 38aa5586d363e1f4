//! Dinic and Boykov–Kolmogorov ([`MaxFlowMethod`]) side by side on 100,000-node grids, on
//! a 20,000-node one, and on strips shaped like the bands between two patches (source and
//! sink arcs along the two long sides), with an Edmonds–Karp baseline on a smaller grid in
//! the same run.
//!
//! Run with `cargo bench -p decompose --bench dinic`. `bk_baseline.py` beside this file
//! solves the two 316×316 grids with PyMaxflow's Boykov–Kolmogorov for an outside baseline
//! (same capacities, same flows).

use std::time::{Duration, Instant};

use decompose::internals::{FlowNetwork, INFINITE_CAPACITY, MaxFlowMethod};

#[path = "../src/maxflow/edmonds_karp.rs"]
mod reference;

/// xorshift64*: a fixed seed gives the same grid on every run and machine.
struct XorShift(u64);

impl XorShift {
    fn next_f64(&mut self) -> f64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        let bits = self.0.wrapping_mul(0x2545_f491_4f6c_dd1d) >> 11;
        bits as f64 / (1u64 << 53) as f64
    }
}

/// A network to solve: node count, edges `(u, v, capacity u→v, capacity v→u)`, s, t.
type Network = (usize, Vec<(usize, usize, f64, f64)>, usize, usize);

/// Undirected arcs of a 4-connected grid of `columns × rows` nodes with capacities uniform
/// in `(low, 1]`, plus a source joined to the left column and a sink to the right one with
/// infinite capacity. `low = 0.5` is the range of Katz–Tal's `1 / (1 + Ang / avg Ang)`, and
/// the narrow range makes the hardest grid: the cheap arcs a cut can take are scattered, so
/// the augmenting paths wind. Few columns and many rows make a band between two patches,
/// whose augmenting paths cross it.
fn grid(columns: usize, rows: usize, low: f64, seed: u64) -> Network {
    let mut rng = XorShift(seed);
    let node = |r: usize, c: usize| r * columns + c;
    let (s, t) = (columns * rows, columns * rows + 1);
    let mut arcs = Vec::with_capacity(2 * columns * rows + 2 * rows);
    for r in 0..rows {
        for c in 0..columns {
            if c + 1 < columns {
                let w = 1.0 - (1.0 - low) * rng.next_f64();
                arcs.push((node(r, c), node(r, c + 1), w, w));
            }
            if r + 1 < rows {
                let w = 1.0 - (1.0 - low) * rng.next_f64();
                arcs.push((node(r, c), node(r + 1, c), w, w));
            }
        }
        arcs.push((s, node(r, 0), INFINITE_CAPACITY, 0.0));
        arcs.push((node(r, columns - 1), t, INFINITE_CAPACITY, 0.0));
    }
    (columns * rows + 2, arcs, s, t)
}

/// The other common shape of a 100,000-node grid: a `side × side` 4-connected grid with
/// capacities in (0.5, 1] whose every node also has a terminal arc from the source and
/// one to the sink, with capacities uniform in [0, 2) (an image-segmentation network).
fn terminal_grid(side: usize, seed: u64) -> Network {
    let mut rng = XorShift(seed);
    let node = |r: usize, c: usize| r * side + c;
    let (s, t) = (side * side, side * side + 1);
    let mut arcs = Vec::with_capacity(4 * side * side);
    for r in 0..side {
        for c in 0..side {
            if c + 1 < side {
                let w = 1.0 - 0.5 * rng.next_f64();
                arcs.push((node(r, c), node(r, c + 1), w, w));
            }
            if r + 1 < side {
                let w = 1.0 - 0.5 * rng.next_f64();
                arcs.push((node(r, c), node(r + 1, c), w, w));
            }
            arcs.push((s, node(r, c), 2.0 * rng.next_f64(), 0.0));
            arcs.push((node(r, c), t, 2.0 * rng.next_f64(), 0.0));
        }
    }
    (side * side + 2, arcs, s, t)
}

fn solve(
    n: usize,
    arcs: &[(usize, usize, f64, f64)],
    s: usize,
    t: usize,
    method: MaxFlowMethod,
) -> (f64, Duration) {
    let start = Instant::now();
    let mut g = FlowNetwork::new(n);
    for &(u, v, a, b) in arcs {
        g.add_edge(u, v, a, b);
    }
    let flow = g.max_flow_by(s, t, method);
    (flow, start.elapsed())
}

fn dinic(n: usize, arcs: &[(usize, usize, f64, f64)], s: usize, t: usize) -> (f64, Duration) {
    solve(n, arcs, s, t, MaxFlowMethod::Dinic)
}

/// The reference Edmonds–Karp of the tests (`src/maxflow/edmonds_karp.rs`), timed.
fn edmonds_karp(
    n: usize,
    arcs: &[(usize, usize, f64, f64)],
    s: usize,
    t: usize,
) -> (f64, Duration) {
    let start = Instant::now();
    let flow = reference::edmonds_karp(n, arcs, s, t);
    (flow, start.elapsed())
}

/// Solves `network` `runs` times by each method, alternating (the flows must agree), and
/// prints each method's median, min and max time after `label`, then their ratio, with
/// `note` at the end of the first line.
fn timed_runs(label: &str, runs: usize, network: &Network, note: &str) {
    let (n, arcs, s, t) = network;
    let methods = [
        ("dinic", MaxFlowMethod::Dinic),
        ("boykov-kolmogorov", MaxFlowMethod::BoykovKolmogorov),
    ];
    let mut flows = [f64::NAN; 2];
    let mut times = [Vec::with_capacity(runs), Vec::with_capacity(runs)];
    for _ in 0..runs {
        for (i, &(_, method)) in methods.iter().enumerate() {
            let (f, time) = solve(*n, arcs, *s, *t, method);
            assert!(
                flows[i].is_nan() || f == flows[i],
                "runs disagree: {} and {f}",
                flows[i]
            );
            flows[i] = f;
            times[i].push(time.as_secs_f64());
        }
    }
    assert!(
        (flows[0] - flows[1]).abs() <= 1e-9 * flows[0].abs().max(1.0),
        "the methods disagree: {} and {}",
        flows[0],
        flows[1]
    );
    let mut medians = [0.0; 2];
    for (i, (name, _)) in methods.iter().enumerate() {
        times[i].sort_by(f64::total_cmp);
        medians[i] = times[i][runs / 2];
        println!(
            "{name}, {label} ({n} nodes, {} edges): median {:.3} s (min {:.3}, max {:.3}, {runs} \
             runs), flow {:.6}{}",
            arcs.len(),
            medians[i],
            times[i][0],
            times[i][runs - 1],
            flows[i],
            if i == 0 { note } else { "" }
        );
    }
    println!(
        "  boykov-kolmogorov / dinic: {:.2}x the time",
        medians[1] / medians[0]
    );
}

fn main() {
    // The machine's load moves single runs by 10–20%: each grid is solved several times, and
    // the median is the figure to read.
    //
    // The grid: 100,000 nodes, capacities uniform at random (here in (0, 1]), the one
    // on which PyMaxflow's Boykov–Kolmogorov takes about 3 s on this machine
    // (`bk_baseline.py`). Its target is under 1 s.
    timed_runs(
        "316x316 left-right grid, capacities in (0, 1]",
        5,
        &grid(316, 316, 0.0, 0xbb67_ae85_84ca_a73b),
        " (target < 1 s)",
    );
    // A harder grid, with Katz–Tal's capacity range (0.5, 1]: its cheap arcs are scattered,
    // so the augmenting paths wind more and Dinic needs twice the phases (BK takes about
    // twice as long too). The issue sets no figure for it.
    timed_runs(
        "316x316 left-right grid, capacities in (0.5, 1]",
        3,
        &grid(316, 316, 0.5, 0x9e37_79b9_7f4a_7c15),
        "",
    );
    timed_runs(
        "316x316 grid with terminal arcs at every node",
        3,
        &terminal_grid(316, 0x6a09_e667_f3bc_c909),
        "",
    );

    // Bands between two patches: a narrow one of psb-dev's typical size, and a long, wide
    // one of a scan-sized mesh's.
    timed_runs(
        "band of 400 rows, 30 columns",
        5,
        &grid(30, 400, 0.5, 0x510e_527f_ade6_82d1),
        "",
    );
    timed_runs(
        "band of 2000 rows, 60 columns",
        3,
        &grid(60, 2000, 0.5, 0x1f83_d9ab_fb41_bd6b),
        "",
    );

    // The size of a typical real boundary network: best of a few solves.
    let (n, arcs, s, t) = grid(141, 141, 0.5, 0x5851_f42d_4c95_7f2d);
    let best = (0..5)
        .map(|_| dinic(n, &arcs, s, t).1)
        .min()
        .unwrap_or_default();
    println!(
        "dinic, 141x141 grid ({n} nodes): {:.4} s (best of 5, build included)",
        best.as_secs_f64()
    );

    let side = 100;
    let (n, arcs, s, t) = grid(side, side, 0.5, 0x2545_f491_4f6c_dd1d);
    let (flow_d, time_d) = dinic(n, &arcs, s, t);
    let (flow_ek, time_ek) = edmonds_karp(n, &arcs, s, t);
    println!(
        "{side}x{side} grid ({n} nodes): dinic {:.4} s, edmonds-karp {:.4} s, ratio {:.1}x; \
         flows {flow_d:.6} / {flow_ek:.6}",
        time_d.as_secs_f64(),
        time_ek.as_secs_f64(),
        time_ek.as_secs_f64() / time_d.as_secs_f64()
    );
    assert!(
        (flow_d - flow_ek).abs() <= 1e-9 * flow_ek,
        "dinic and edmonds-karp disagree"
    );
}
