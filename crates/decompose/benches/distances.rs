//! Distance-engine benchmark: blocked vs naive Floyd–Warshall vs Dijkstra-APSP on dual-graph-like
//! graphs, the density crossover behind `ApspMethod::Auto`, and single-source Dijkstra on 50k
//! nodes. Run with `cargo bench -p decompose --bench distances` (release profile).
//! `DISTANCES_QUICK=1` skips the naive loop at 4096.

use decompose::internals::{
    CsrGraph, Dijkstra, all_pairs_dijkstra, floyd_warshall, floyd_warshall_naive,
};
use std::collections::HashMap;
use std::time::Instant;

const BUDGET: u64 = 16 << 30;

/// xorshift64*: reproducible weights without a dependency.
struct Rng(u64);
impl Rng {
    fn next_f32(&mut self) -> f32 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        let x = self.0.wrapping_mul(0x2545_f491_4f6c_dd1d);
        (x >> 40) as f32 / (1u64 << 24) as f32
    }
    fn below(&mut self, n: usize) -> usize {
        ((self.next_f32() as f64) * n as f64) as usize % n
    }
}

/// Dual graph of a `w × h` grid of quads, each split into two triangles: degree ≤ 3, like the
/// dual graph of a mesh. Weights uniform in [0.5, 1.5).
fn grid_dual(w: usize, h: usize, seed: u64) -> CsrGraph {
    let mut rng = Rng(seed);
    let id = |x: usize, y: usize, t: usize| (2 * (y * w + x) + t) as u32;
    let mut edges = Vec::new();
    for y in 0..h {
        for x in 0..w {
            edges.push((id(x, y, 0), id(x, y, 1), 0.5 + rng.next_f32()));
            if y > 0 {
                edges.push((id(x, y, 0), id(x, y - 1, 1), 0.5 + rng.next_f32()));
            }
            if x + 1 < w {
                edges.push((id(x, y, 0), id(x + 1, y, 1), 0.5 + rng.next_f32()));
            }
        }
    }
    CsrGraph::from_undirected_edges(2 * w * h, &edges)
}

/// Random graph with a Hamiltonian path (so it is connected) plus random arcs up to an average
/// degree of about `degree`.
fn random_graph(n: usize, degree: usize, seed: u64) -> CsrGraph {
    let mut rng = Rng(seed);
    let mut edges: Vec<(u32, u32, f32)> = (1..n)
        .map(|i| ((i - 1) as u32, i as u32, 0.5 + rng.next_f32()))
        .collect();
    for _ in 0..(n * degree.saturating_sub(2)) / 2 {
        let (u, v) = (rng.below(n), rng.below(n));
        edges.push((u as u32, v as u32, 0.5 + rng.next_f32()));
    }
    CsrGraph::from_undirected_edges(n, &edges)
}

/// Face adjacency of a triangle OFF file, arc weight = centroid distance.
fn off_dual(path: &str) -> Option<CsrGraph> {
    let text = std::fs::read_to_string(path).ok()?;
    let mut tokens = text
        .lines()
        .map(|l| l.split('#').next().unwrap_or(""))
        .flat_map(str::split_whitespace);
    if tokens.next()? != "OFF" {
        return None;
    }
    let nv: usize = tokens.next()?.parse().ok()?;
    let nf: usize = tokens.next()?.parse().ok()?;
    tokens.next()?;
    let mut pos = Vec::with_capacity(nv);
    for _ in 0..nv {
        let p: Vec<f32> = (0..3).filter_map(|_| tokens.next()?.parse().ok()).collect();
        pos.push([p[0], p[1], p[2]]);
    }
    let mut centroids = Vec::with_capacity(nf);
    let mut by_edge: HashMap<(u32, u32), Vec<u32>> = HashMap::new();
    for f in 0..nf {
        let k: usize = tokens.next()?.parse().ok()?;
        let vs: Vec<u32> = (0..k).filter_map(|_| tokens.next()?.parse().ok()).collect();
        let mut c = [0f32; 3];
        for &v in &vs {
            for (ci, pi) in c.iter_mut().zip(pos[v as usize]) {
                *ci += pi / k as f32;
            }
        }
        centroids.push(c);
        for i in 0..k {
            let (a, b) = (vs[i], vs[(i + 1) % k]);
            by_edge
                .entry((a.min(b), a.max(b)))
                .or_default()
                .push(f as u32);
        }
    }
    let mut edges = Vec::new();
    for faces in by_edge.values() {
        for (i, &f) in faces.iter().enumerate() {
            for &g in &faces[i + 1..] {
                let (a, b) = (centroids[f as usize], centroids[g as usize]);
                let d =
                    ((a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2) + (a[2] - b[2]).powi(2)).sqrt();
                edges.push((f, g, d));
            }
        }
    }
    Some(CsrGraph::from_undirected_edges(nf, &edges))
}

fn time<T>(f: impl FnOnce() -> T) -> (T, f64) {
    let t = Instant::now();
    let r = f();
    (r, t.elapsed().as_secs_f64())
}

/// CPU seconds (user + system) this process has used, from `/proc/self/stat` (Linux; 0
/// elsewhere). Beside wall time it shows whether other programs took the cores: a run that got
/// both cores to itself has `cpu ≈ 2 × wall`.
fn cpu_seconds() -> f64 {
    let Ok(stat) = std::fs::read_to_string("/proc/self/stat") else {
        return 0.0;
    };
    // Fields after the parenthesised command name; utime and stime are the 14th and 15th
    // fields of the line, in clock ticks of 1/100 s on Linux.
    let after = stat.rsplit(')').next().unwrap_or("");
    let f: Vec<&str> = after.split_whitespace().collect();
    let ticks = |i: usize| f.get(i).and_then(|x| x.parse::<f64>().ok()).unwrap_or(0.0);
    (ticks(11) + ticks(12)) / 100.0
}

/// Best of `reps` runs: the machine is shared with other builds, and the minimum is the figure
/// least disturbed by them.
fn best_of<T>(reps: usize, mut f: impl FnMut() -> T) -> (T, f64) {
    let (mut r, mut best) = time(&mut f);
    for _ in 1..reps {
        let (r2, t) = time(&mut f);
        if t < best {
            (r, best) = (r2, t);
        }
    }
    (r, best)
}

fn apsp_row(name: &str, g: &CsrGraph, naive: bool) {
    let n = g.num_nodes();
    let cube = (n as f64).powi(3);
    let reps = if n <= 2048 { 5 } else { 3 };
    let cpu0 = cpu_seconds();
    let wall0 = Instant::now();
    let (fw, t_fw) = best_of(reps, || floyd_warshall(g, BUDGET).expect("fits the budget"));
    let fw_cpu = (cpu_seconds() - cpu0) / reps as f64;
    let fw_cores = fw_cpu * reps as f64 / wall0.elapsed().as_secs_f64();
    let (dj, t_dj) = best_of(reps, || {
        all_pairs_dijkstra(g, BUDGET).expect("fits the budget")
    });
    // The two agree; a cheap guard that the benchmark measures correct code.
    let mut worst = 0f32;
    for i in (0..n).step_by(n / 64 + 1) {
        for (a, b) in fw.row(i).iter().zip(dj.row(i)) {
            worst = worst.max((a - b).abs() / a.max(1.0));
        }
    }
    assert!(worst < 1e-4, "FW and Dijkstra disagree by {worst}");
    let t_naive = if naive {
        Some(best_of(if n <= 2048 { 2 } else { 1 }, || floyd_warshall_naive(g)).1)
    } else {
        None
    };
    print!(
        "{name:<22} n={n:>5}  blocked FW {t_fw:>8.4} s {:>6.2} G/s (cores busy {fw_cores:.2}, {:.1} G per CPU-s) | Dijkstra-APSP {t_dj:>8.4} s ({:.1}x FW)",
        cube / t_fw / 1e9,
        cube / fw_cpu / 1e9,
        t_fw / t_dj
    );
    match t_naive {
        Some(t) => println!(
            " | naive FW {t:>8.3} s {:>5.2} G/s | blocked/naive {:>5.1}x",
            cube / t / 1e9,
            t / t_fw
        ),
        None => println!(),
    }
}

fn main() {
    let quick = std::env::var_os("DISTANCES_QUICK").is_some();
    println!(
        "threads: {}, best kernel chosen at run time",
        rayon::current_num_threads()
    );
    if std::env::var_os("DISTANCES_FW_ONLY").is_some() {
        // For A/B runs of a kernel change: blocked FW alone, wall and CPU time.
        for (w, h) in [(32, 16), (32, 32), (64, 32)] {
            let g = grid_dual(w, h, 7);
            let cube = (g.num_nodes() as f64).powi(3);
            let cpu0 = cpu_seconds();
            let (_, t) = best_of(3, || floyd_warshall(&g, BUDGET).expect("fits the budget"));
            let cpu = (cpu_seconds() - cpu0) / 3.0;
            println!(
                "blocked FW n={:>5} {t:.4} s {:.2} G/s, {:.1} G per CPU-s",
                g.num_nodes(),
                cube / t / 1e9,
                cube / cpu / 1e9
            );
        }
        return;
    }
    println!("-- dual-graph-like (triangulated grid, degree <= 3) --");
    for (w, h) in [(32, 16), (32, 32), (64, 32)] {
        apsp_row("grid dual", &grid_dual(w, h, 7), !(quick && w * h >= 2048));
    }
    if let Some(g) = off_dual(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../../shared/data/psb-dev/off/341.off"
    )) {
        apsp_row("psb-dev 341.off dual", &g, true);
    }
    println!("-- density crossover (random connected graphs) --");
    for n in [512, 2048] {
        for degree in [3, 8, 32, 128, 512] {
            if degree < n {
                apsp_row(
                    &format!("random deg~{degree}"),
                    &random_graph(n, degree, 11),
                    false,
                );
            }
        }
    }
    println!("-- single source, 50k-node dual graph --");
    let g = grid_dual(158, 158, 3);
    let mut d = Dijkstra::new();
    d.run(&g, 0);
    let reps = 50;
    let (_, t) = best_of(3, || {
        for s in 0..reps {
            d.run(&g, (s * 997 % g.num_nodes()) as u32);
        }
    });
    println!(
        "Dijkstra single source n={} arcs={}: {:.3} ms",
        g.num_nodes(),
        g.num_arcs(),
        t / reps as f64 * 1e3
    );
}
