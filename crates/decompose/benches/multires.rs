//! The multi-resolution path at scale: psb-dev models subdivided (midpoint, each triangle
//! into four) twice and three times, and one four times (about 5,000,000 faces), each
//! written to a temporary binary PLY, loaded back, decomposed with k by model and its
//! labels written as a `.seg`, beside the base model in the same run.
//!
//! The humans' labels carry to the fine mesh by construction (each child face takes its
//! parent's label), so every row is scored against the same human segmentations: the Rand
//! Index error is the mean over the humans of the model. `× base` is the row's decompose
//! time over the base model's; peak MiB is the process's peak resident memory from the
//! start of the load to the end of the write (`VmHWM`, reset before each load).
//!
//! Last, the hand-correction operations of [`decompose::refine`] are timed on the largest
//! model (psb 281, 50,542 faces), as a window calls them per click or stroke.
//!
//! With several models, a summary table follows for the models subdivided twice, one line
//! for those the proxy path ran on and one for those small enough to stay exact: the mean
//! Rand Index error against the base models', the mean difference and mean absolute
//! difference, how many scored at most 0.01 worse than their base model and how many
//! within ±0.01 of it, and the decompose time over the base model's. With `--renumbered`
//! each base model is also decomposed with its faces in a shuffled order (labels put back
//! in the file's order) and scored the same way: the exact path's own spread when nothing
//! but the face numbering changes, the yardstick for the proxy path's differences.
//!
//! `cargo bench -p decompose --bench multires [-- --skip-5m] [--exact] [--only 2,161]
//! [--all] [--proxy-faces N] [--renumbered] [--auto]` (`--exact` also runs the exact path on the
//! twice-subdivided meshes; `--only` names the models run, `281` the hand corrections;
//! `--all` runs every psb-dev model subdivided twice; `--proxy-faces` replaces the default
//! proxy size; `--auto` decomposes in the automatic mode instead of with k by model.)

use decompose::metrics::rand_index_error;
use decompose::seg::{read_seg, write_seg};
use decompose::{Params, Segmentation as Decomposition, segment as decompose};
use halfedge::Mesh;
use std::path::{Path, PathBuf};
use std::time::Instant;

/// Models (id, the humans' most frequent segment count from `models.tsv`) and the
/// subdivision levels run on each.
const MODELS: [(&str, usize, &[u32]); 3] = [
    ("2", 12, &[2, 3, 4]),
    ("161", 8, &[2, 3]),
    ("21", 2, &[2, 3]),
];

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let options = Options {
        skip_5m: args.iter().any(|a| a == "--skip-5m"),
        exact: args.iter().any(|a| a == "--exact"),
        renumbered: args.iter().any(|a| a == "--renumbered"),
        auto: args.iter().any(|a| a == "--auto"),
        proxy_faces: args
            .iter()
            .position(|a| a == "--proxy-faces")
            .and_then(|i| args.get(i + 1))
            .and_then(|n| n.parse().ok()),
    };
    let all = args.iter().any(|a| a == "--all");
    let only: Option<Vec<String>> = args
        .iter()
        .position(|a| a == "--only")
        .and_then(|i| args.get(i + 1))
        .map(|s| s.split(',').map(String::from).collect());
    let data = PathBuf::from(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../../shared/data/psb-dev"
    ));
    if !data.join("off").is_dir() {
        println!(
            "skipping the multires bench: {} is absent (the psb-dev models are read from there)",
            data.display()
        );
        return;
    }
    println!(
        "| mesh | faces | path | proxy faces | band faces | load s | decompose s | write s | total s | × base | peak MiB | RI err | base RI err |"
    );
    println!("|---|---|---|---|---|---|---|---|---|---|---|---|---|");
    let models: Vec<(String, usize, Vec<u32>)> = if all {
        match every_model(&data) {
            Ok(m) => m,
            Err(e) => {
                println!("models.tsv: {e}");
                return;
            }
        }
    } else {
        MODELS
            .iter()
            .map(|&(id, k, levels)| (id.to_string(), k, levels.to_vec()))
            .collect()
    };
    let mut scores = Vec::new();
    for (id, k, levels) in &models {
        if only.as_ref().is_some_and(|o| !o.iter().any(|x| x == id)) {
            continue;
        }
        match model(&data, id, *k, levels, &options) {
            Ok(Some(s)) => scores.push(s),
            Ok(None) => {}
            Err(e) => println!("| psb {id} | error: {e} |"),
        }
    }
    if scores.len() > 1 {
        println!();
        println!(
            "| models subdivided twice | models | mean RI err | base mean RI err | difference | mean \\|difference\\| | worst difference | at most base + 0.01 | within ±0.01 | decompose × base, mean | max |"
        );
        println!("|---|---|---|---|---|---|---|---|---|---|---|");
        let proxy: Vec<&Scores> = scores.iter().filter(|s| s.proxy).collect();
        let exact: Vec<&Scores> = scores.iter().filter(|s| !s.proxy).collect();
        print_summary("on the proxy path", &proxy, |s| s.fine, true);
        print_summary("on the exact path", &exact, |s| s.fine, true);
        if options.renumbered {
            let renumbered = |s: &Scores| s.renumbered.unwrap_or(f64::NAN);
            let all: Vec<&Scores> = scores.iter().collect();
            print_summary("base renumbered (all)", &all, renumbered, false);
            print_summary(
                "base renumbered (proxy-path models)",
                &proxy,
                renumbered,
                false,
            );
        }
    }
    if !all
        && only.as_ref().is_none_or(|o| o.iter().any(|x| x == "281"))
        && let Err(e) = hand_edits(&data.join("off").join("281.off"))
    {
        println!("hand corrections: error: {e}");
    }
}

/// Times split, snap, merge and paint on the decomposition of the model at `path`.
fn hand_edits(path: &Path) -> Result<(), String> {
    let mesh = load(path)?;
    let params = Params {
        target_segments: Some(18),
        ..Default::default()
    };
    let labels = decompose(&mesh, &params).map_err(|e| e.to_string())?.labels;
    let n = mesh.num_faces() as u32;
    let along_x = |f: &u32| mesh.face_centroid(halfedge::FaceId(*f)).x;
    let by_x = |a: &u32, b: &u32| along_x(a).total_cmp(&along_x(b));
    // The largest patch, split between its two faces farthest apart along x.
    let mut sizes = std::collections::BTreeMap::new();
    for &l in &labels {
        *sizes.entry(l).or_insert(0usize) += 1;
    }
    let (&patch, &size) = sizes.iter().max_by_key(|(_, s)| **s).ok_or("no patch")?;
    let members: Vec<u32> = (0..n).filter(|&f| labels[f as usize] == patch).collect();
    let a = *members
        .iter()
        .min_by(|x, y| by_x(x, y))
        .ok_or("empty patch")?;
    let b = *members
        .iter()
        .max_by(|x, y| by_x(x, y))
        .ok_or("empty patch")?;
    let time = |f: &mut dyn FnMut() -> Result<usize, String>| {
        let t = Instant::now();
        let changed = f()?;
        Ok::<_, String>((t.elapsed().as_secs_f64(), changed))
    };
    let e = |e: decompose::Error| e.to_string();
    let split = time(&mut || {
        Ok(
            decompose::refine::split(&mesh, &labels, patch, &[a], &[b], &params)
                .map_err(e)?
                .changes()
                .len(),
        )
    })?;
    let snap = time(&mut || {
        Ok(decompose::refine::snap(&mesh, &labels, 4, &params)
            .map_err(e)?
            .changes()
            .len())
    })?;
    let stroke: Vec<u32> = members.iter().copied().take(500).collect();
    let snap_near = time(&mut || {
        Ok(
            decompose::refine::snap_near(&mesh, &labels, &stroke, 4, &params)
                .map_err(e)?
                .changes()
                .len(),
        )
    })?;
    let &other = sizes
        .keys()
        .find(|&&l| l != patch)
        .ok_or("one patch only")?;
    let merge = time(&mut || {
        Ok(decompose::refine::merge(&labels, &[patch, other])
            .map_err(e)?
            .changes()
            .len())
    })?;
    let paint = time(&mut || {
        Ok(decompose::refine::paint(&labels, &stroke, labels[0])
            .map_err(e)?
            .changes()
            .len())
    })?;
    println!();
    println!(
        "hand corrections on {} ({} faces, 18 segments; the split patch has {size} faces):",
        path.display(),
        n
    );
    println!("| operation | s | faces changed |");
    println!("|---|---|---|");
    for (name, (s, changed)) in [
        ("split the largest patch", split),
        ("snap every boundary, 4 rings", snap),
        ("snap near a 500-face stroke, 4 rings", snap_near),
        ("merge two patches", merge),
        ("paint a 500-face stroke", paint),
    ] {
        println!("| {name} | {s:.4} | {changed} |");
    }
    Ok(())
}

/// What the command line asks for beyond the models.
struct Options {
    skip_5m: bool,
    exact: bool,
    renumbered: bool,
    proxy_faces: Option<usize>,
    /// The automatic mode (no k) instead of k by model.
    auto: bool,
}

/// One model's scores: the base model's, the twice-subdivided mesh's (and whether it took
/// the proxy path), the base model's with its faces renumbered when asked for, and the
/// decompose time of the subdivided mesh over the base model's.
struct Scores {
    base: f64,
    fine: f64,
    proxy: bool,
    renumbered: Option<f64>,
    time_ratio: f64,
}

/// Prints one line of the summary table: `score` of `rows` against their base scores, and
/// the subdivided meshes' decompose times over the base models' where `times` (the
/// renumbered rows time nothing of their own).
fn print_summary(name: &str, rows: &[&Scores], score: impl Fn(&Scores) -> f64, times: bool) {
    if rows.is_empty() {
        return;
    }
    let n = rows.len() as f64;
    let mean = |f: &dyn Fn(&Scores) -> f64| rows.iter().map(|s| f(s)).sum::<f64>() / n;
    let diff = |s: &Scores| score(s) - s.base;
    let time = if times {
        format!(
            "{:.2} | {:.2}",
            mean(&|s| s.time_ratio),
            rows.iter().map(|s| s.time_ratio).fold(0.0, f64::max)
        )
    } else {
        "– | –".to_string()
    };
    println!(
        "| {name} | {} | {:.4} | {:.4} | {:+.4} | {:.4} | {:+.4} | {} | {} | {time} |",
        rows.len(),
        mean(&|s| score(s)),
        mean(&|s| s.base),
        mean(&diff),
        mean(&|s| diff(s).abs()),
        rows.iter()
            .map(|s| diff(s))
            .fold(f64::NEG_INFINITY, f64::max),
        rows.iter().filter(|s| diff(s) <= 0.01).count(),
        rows.iter().filter(|s| diff(s).abs() <= 0.01).count(),
    );
}

fn model(
    data: &Path,
    id: &str,
    k: usize,
    levels: &[u32],
    options: &Options,
) -> Result<Option<Scores>, String> {
    let humans = humans(data, id)?;
    let defaults = Params::default();
    let params = Params {
        target_segments: (!options.auto).then_some(k),
        proxy_faces: options.proxy_faces.or(defaults.proxy_faces),
        ..defaults
    };
    let off = data.join("off").join(format!("{id}.off"));
    let base = run(&off, &params, &humans, 0)?;
    print_row(&format!("psb {id}"), &base, &base);
    let mesh = load(&off)?;
    let renumbered = if options.renumbered {
        let ri = renumbered_score(&mesh, &params, &humans)?;
        println!("| psb {id} renumbered | RI err {ri:.4} |");
        Some(ri)
    } else {
        None
    };
    let mut scores = None;
    for &level in levels {
        let fine = subdivide(&mesh, level)?;
        if options.skip_5m && fine.num_faces() > 4_000_000 {
            continue;
        }
        let path = std::env::temp_dir().join(format!("meshseg-multires-{id}-{level}.ply"));
        halfedge::io::write(&path, &fine, &Default::default()).map_err(|e| e.to_string())?;
        drop(fine);
        let name = format!("psb {id} ×4^{level}");
        let row = run(&path, &params, &humans, level);
        if options.exact && level == 2 {
            let off = Params {
                proxy_faces: None,
                ..params.clone()
            };
            let exact_row = run(&path, &off, &humans, level);
            if let Ok(r) = &exact_row {
                print_row(&format!("{name} (exact)"), r, &base);
            }
        }
        let _ = std::fs::remove_file(&path);
        let row = row?;
        print_row(&name, &row, &base);
        if level == 2 {
            scores = Some(Scores {
                base: base.ri,
                fine: row.ri,
                proxy: row.decomposition.report.proxy.is_some(),
                renumbered,
                time_ratio: row.decompose / base.decompose,
            });
        }
    }
    Ok(scores)
}

/// The Rand Index error of the base model decomposed with its faces in another order (a
/// fixed shuffle), its labels put back in the file's order: how far the exact path itself
/// moves when nothing but the face numbering changes.
fn renumbered_score(mesh: &Mesh, params: &Params, humans: &[Vec<u32>]) -> Result<f64, String> {
    let nf = mesh.num_faces();
    let mut order: Vec<usize> = (0..nf).collect();
    let mut state = 0x9e37_79b9_7f4a_7c15u64;
    for i in (1..nf).rev() {
        state = state
            .wrapping_mul(6_364_136_223_846_793_005)
            .wrapping_add(1_442_695_040_888_963_407);
        order.swap(i, ((state >> 33) as usize) % (i + 1));
    }
    let triangles: Vec<[u32; 3]> = order.iter().map(|&f| mesh.triangles()[f]).collect();
    let (shuffled, _) =
        Mesh::from_triangles(mesh.positions().to_vec(), &triangles).map_err(|e| e.to_string())?;
    if shuffled.num_faces() != nf {
        return Err("renumbering the faces dropped some".into());
    }
    let shuffled_labels = decompose(&shuffled, params)
        .map_err(|e| e.to_string())?
        .labels;
    let mut labels = vec![0u32; nf];
    for (i, &f) in order.iter().enumerate() {
        labels[f] = shuffled_labels[i];
    }
    let mut ri = 0.0;
    for human in humans {
        ri += rand_index_error(&labels, human).map_err(|e| e.to_string())?;
    }
    Ok(ri / humans.len().max(1) as f64)
}

/// Every model of `models.tsv` (id, the humans' most frequent segment count), each to be
/// subdivided twice.
fn every_model(data: &Path) -> Result<Vec<(String, usize, Vec<u32>)>, String> {
    let text = std::fs::read_to_string(data.join("models.tsv")).map_err(|e| e.to_string())?;
    text.lines()
        .skip(1)
        .filter(|l| !l.trim().is_empty())
        .map(|line| {
            let cols: Vec<&str> = line.split('\t').collect();
            let k = cols
                .get(6)
                .and_then(|c| c.parse().ok())
                .ok_or_else(|| format!("no segments_mode in `{line}`"))?;
            Ok((cols[0].to_string(), k, vec![2]))
        })
        .collect()
}

/// The human segmentations of model `id`.
fn humans(data: &Path, id: &str) -> Result<Vec<Vec<u32>>, String> {
    let dir = data.join("seg").join(id);
    let mut files: Vec<PathBuf> = std::fs::read_dir(&dir)
        .map_err(|e| format!("{}: {e}", dir.display()))?
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.extension().is_some_and(|x| x == "seg"))
        .collect();
    files.sort();
    files
        .iter()
        .map(|p| read_seg(p).map_err(|e| e.to_string()))
        .collect()
}

struct Row {
    faces: usize,
    decomposition: Decomposition,
    load: f64,
    decompose: f64,
    write: f64,
    peak_mib: f64,
    ri: f64,
}

/// Loads, decomposes and writes the labels of the mesh at `path`, scored against
/// `humans` carried down `level` subdivisions.
fn run(path: &Path, params: &Params, humans: &[Vec<u32>], level: u32) -> Result<Row, String> {
    reset_peak();
    let t = Instant::now();
    let mesh = load(path)?;
    let load = t.elapsed().as_secs_f64();
    let t = Instant::now();
    let decomposition = decompose(&mesh, params).map_err(|e| e.to_string())?;
    let decompose = t.elapsed().as_secs_f64();
    let seg = std::env::temp_dir().join("meshseg-multires.seg");
    let t = Instant::now();
    write_seg(&seg, &decomposition.labels).map_err(|e| e.to_string())?;
    let write = t.elapsed().as_secs_f64();
    let peak_mib = peak_mib();
    let _ = std::fs::remove_file(&seg);
    let shift = 2 * level;
    let mut ri = 0.0;
    for human in humans {
        if human.len() << shift != mesh.num_faces() {
            return Err(format!(
                "a human segmentation has {} labels for {} faces",
                human.len(),
                mesh.num_faces() >> shift
            ));
        }
        let carried: Vec<u32> = (0..mesh.num_faces()).map(|f| human[f >> shift]).collect();
        ri += rand_index_error(&decomposition.labels, &carried).map_err(|e| e.to_string())?;
    }
    Ok(Row {
        faces: mesh.num_faces(),
        decomposition,
        load,
        decompose,
        write,
        peak_mib,
        ri: ri / humans.len().max(1) as f64,
    })
}

fn print_row(name: &str, row: &Row, base: &Row) {
    let proxy = row.decomposition.report.proxy.as_ref();
    println!(
        "| {name} | {} | {} | {} | {} | {:.2} | {:.2} | {:.2} | {:.2} | {:.1} | {:.0} | {:.4} | {:.4} |",
        row.faces,
        if proxy.is_some() { "proxy" } else { "exact" },
        proxy.map_or("–".into(), |p| p.proxy_faces.to_string()),
        proxy.map_or("–".into(), |p| p.band_faces.to_string()),
        row.load,
        row.decompose,
        row.write,
        row.load + row.decompose + row.write,
        row.decompose / base.decompose,
        row.peak_mib,
        row.ri,
        base.ri,
    );
    if let Some(p) = proxy {
        println!(
            "|   stages | simplify {:.2} s | proxy decompose {:.2} s | refine {:.2} s | {} faces moved |",
            p.simplify_seconds, p.proxy_seconds, p.refine_seconds, p.refined_faces
        );
    }
}

/// Reads and builds the mesh at `path`; fails when the builder repaired it (the
/// benchmark's labels would no longer match its faces).
fn load(path: &Path) -> Result<Mesh, String> {
    let soup = halfedge::io::read(path).map_err(|e| e.to_string())?;
    let (mesh, report) = Mesh::from_soup(&soup).map_err(|e| e.to_string())?;
    if mesh.num_faces() != soup.num_polygons() {
        return Err(format!(
            "{}: {} polygons built into {} faces ({})",
            path.display(),
            soup.num_polygons(),
            mesh.num_faces(),
            report.summary()
        ));
    }
    Ok(mesh)
}

/// `mesh` subdivided `levels` times at its edge midpoints: face `f` becomes faces
/// `4f .. 4f + 3`, so face `f` of the result lies in face `f >> 2·levels` of `mesh`.
fn subdivide(mesh: &Mesh, levels: u32) -> Result<Mesh, String> {
    let mut current = mesh.clone();
    for _ in 0..levels {
        let mut positions = current.positions().to_vec();
        let mut middle = vec![u32::MAX; current.num_halfedges()];
        for h in current.edges() {
            middle[h.idx()] = positions.len() as u32;
            if let Some(o) = current.opposite(h) {
                middle[o.idx()] = positions.len() as u32;
            }
            positions.push(current.edge_midpoint(h));
        }
        let mut triangles = Vec::with_capacity(4 * current.num_faces());
        for (f, &[a, b, c]) in current.triangles().iter().enumerate() {
            // Half-edge 3f + i runs from corner i to corner i + 1.
            let [ab, bc, ca] = [0, 1, 2].map(|i| middle[3 * f + i]);
            triangles.extend([[a, ab, ca], [ab, b, bc], [ca, bc, c], [ab, bc, ca]]);
        }
        let (fine, _) = Mesh::from_triangles(positions, &triangles).map_err(|e| e.to_string())?;
        if fine.num_faces() != triangles.len() {
            return Err("midpoint subdivision dropped faces".into());
        }
        current = fine;
    }
    Ok(current)
}

/// Resets the peak resident memory (Linux: writing 5 to `clear_refs` resets `VmHWM`).
fn reset_peak() {
    let _ = std::fs::write("/proc/self/clear_refs", "5");
}

/// The peak resident memory since the last reset, in MiB (0 where `/proc` is absent).
fn peak_mib() -> f64 {
    std::fs::read_to_string("/proc/self/status")
        .ok()
        .and_then(|s| {
            s.lines()
                .find(|l| l.starts_with("VmHWM:"))
                .and_then(|l| l.split_whitespace().nth(1))
                .and_then(|kb| kb.parse::<f64>().ok())
        })
        .map_or(0.0, |kb| kb / 1024.0)
}
