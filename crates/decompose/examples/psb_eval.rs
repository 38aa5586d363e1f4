//! Evaluation runner over the Princeton Segmentation Benchmark development slice.
//!
//! ```text
//! cargo run --release -p decompose --example psb_eval -- [--data DIR] [--only 1,21] [--fold R]
//!     [--auto] [--sweep T1,T2,...] [--face-order] [key=value ...]
//! ```
//! For each model: decompose with k = the humans' most frequent segment count (`models.tsv`)
//! and, with `--auto`, automatically (the salience rule, no k); score against every human
//! segmentation (`docs/algorithm.md` §8); print a table per model and per category, the means, and
//! the time per model. `key=value` overrides a `Params` field (e.g. `delta=0.6 detail=fine`).
//!
//! `--face-order` decomposes each model as written and with its faces shuffled and each
//! face's corners rotated (a fixed seed), automatically and with 6 segments, and prints the
//! Rand Index distance between the two labellings (the second put back in the file's face
//! order; 0: the same parts), then the means: how much the parts follow the face order.
//!
//! `--fold R` keeps the models whose id is R modulo 20 (the development benchmark's two
//! folds are R = 1 and R = 2). `--sweep` runs the automatic mode only, once per salience
//! threshold of the list (each mapped to the `detail` that gives it), and prints per model
//! the segments, Rand Index error and GCE at each threshold, then per threshold the mean
//! segments against the humans' mean k (`segments_mode`), the mean Rand Index error and
//! GCE, and the mean time per model.

use decompose::metrics::{Scores, consistency_error, evaluate_many, face_areas, rand_index_error};
use decompose::seg::read_seg;
use decompose::{DETAIL_SPAN, Detail, NORMAL_THRESHOLD, Params, segment as decompose};
use halfedge::Mesh;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::time::Instant;

struct Model {
    id: String,
    category: String,
    mode: usize,
}

fn main() {
    if let Err(e) = run() {
        eprintln!("psb_eval: {e}");
        std::process::exit(1);
    }
}

fn run() -> Result<(), String> {
    let mut data = PathBuf::from(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../../shared/data/psb-dev"
    ));
    let mut only: Option<Vec<String>> = None;
    let mut auto = false;
    let mut flat = false;
    let mut auto_only = false;
    let mut compare_paths: Option<usize> = None;
    let mut fold: Option<u32> = None;
    let mut sweep: Option<Vec<f32>> = None;
    let mut dump: Option<PathBuf> = None;
    let mut face_order = false;
    let mut params = Params::default();
    let mut args = std::env::args().skip(1);
    while let Some(a) = args.next() {
        match a.as_str() {
            "--data" => data = PathBuf::from(args.next().ok_or("--data needs a folder")?),
            "--only" => {
                only = Some(
                    args.next()
                        .ok_or("--only needs ids")?
                        .split(',')
                        .map(String::from)
                        .collect(),
                )
            }
            "--auto" => auto = true,
            "--fold" => {
                fold = Some(
                    args.next()
                        .ok_or("--fold needs a residue modulo 20")?
                        .parse()
                        .map_err(|_| "--fold needs a number")?,
                )
            }
            "--sweep" => sweep = Some(numbers(&args.next().ok_or("--sweep needs thresholds")?)?),
            "--dump" => dump = Some(PathBuf::from(args.next().ok_or("--dump needs a folder")?)),
            "--flat" => flat = true,
            "--face-order" => face_order = true,
            "--compare-paths" => {
                compare_paths = Some(
                    args.next()
                        .ok_or("--compare-paths needs a face limit")?
                        .parse()
                        .map_err(|_| "--compare-paths needs a number")?,
                )
            }
            "--auto-only" => {
                auto = true;
                auto_only = true;
            }
            kv if kv.contains('=') => set_param(&mut params, kv)?,
            other => return Err(format!("unknown argument {other}")),
        }
    }
    params.validate().map_err(|e| e.to_string())?;
    let models: Vec<Model> = read_models(&data.join("models.tsv"))?
        .into_iter()
        .filter(|m| {
            fold.is_none_or(|r| m.id.parse::<u32>().is_ok_and(|id| id % 20 == r))
                && only.as_ref().is_none_or(|o| o.contains(&m.id))
        })
        .collect();
    if let Some(dir) = dump {
        return run_dump(&data, &models, &params, &dir);
    }
    if let Some(thresholds) = sweep {
        return run_sweep(&data, &models, &params, &thresholds);
    }
    if face_order {
        return run_face_order(&data, &models, &params);
    }
    if let Some(limit) = compare_paths {
        return compare(&data, &models, &params, limit);
    }
    println!(
        "params: {}",
        serde_json::to_string(&params).unwrap_or_default()
    );
    println!(
        "| model | category | faces | k | segs | RI err | HD | GCE | LCE | CD | path | s |{}",
        if auto {
            " auto segs | auto RI | auto GCE |"
        } else {
            ""
        }
    );
    println!(
        "|---|---|---|---|---|---|---|---|---|---|---|---|{}",
        if auto { "---|---|---|" } else { "" }
    );
    let mut by_cat: BTreeMap<String, Vec<Scores>> = BTreeMap::new();
    let (mut all, mut all_auto, mut times) = (Vec::new(), Vec::new(), Vec::new());
    let (mut auto_segments, mut human_k, mut auto_times) = (0usize, 0usize, Vec::new());
    for m in &models {
        let off = data.join("off").join(format!("{}.off", m.id));
        let soup = halfedge::io::read(&off).map_err(|e| e.to_string())?;
        let (mesh, _) = Mesh::from_soup(&soup).map_err(|e| e.to_string())?;
        let refs = read_refs(&data.join("seg").join(&m.id))?;
        let p = Params {
            target_segments: Some(m.mode),
            k: flat.then_some(m.mode.max(2)),
            ..params.clone()
        };
        let p = if auto_only {
            Params {
                max_depth: 1,
                min_faces: usize::MAX,
                ..p
            }
        } else {
            p
        };
        let t = Instant::now();
        let d = decompose(&mesh, &p).map_err(|e| format!("{}: {e}", m.id))?;
        let secs = t.elapsed().as_secs_f64();
        let s = evaluate_many(mesh.triangles(), mesh.positions(), &d.labels, &refs)
            .map_err(|e| e.to_string())?;
        let mut line = format!(
            "| {} | {} | {} | {} | {} | {:.3} | {:.3} | {:.3} | {:.3} | {:.3} | {:?} | {:.2} |",
            m.id,
            m.category,
            mesh.num_faces(),
            m.mode,
            d.segments,
            s.rand_index_error,
            s.hamming_distance,
            s.gce,
            s.lce,
            s.cut_discrepancy,
            d.report.root_path,
            secs
        );
        if auto {
            let pa = Params {
                target_segments: None,
                k: None,
                ..params.clone()
            };
            let ta = Instant::now();
            let da = decompose(&mesh, &pa).map_err(|e| format!("{}: {e}", m.id))?;
            auto_times.push(ta.elapsed().as_secs_f64());
            auto_segments += da.segments;
            human_k += m.mode;
            let sa = evaluate_many(mesh.triangles(), mesh.positions(), &da.labels, &refs)
                .map_err(|e| e.to_string())?;
            line += &format!(
                " {} | {:.3} | {:.3} |",
                da.segments, sa.rand_index_error, sa.gce
            );
            all_auto.push(sa);
        }
        println!("{line}");
        by_cat.entry(m.category.clone()).or_default().push(s);
        all.push(s);
        times.push(secs);
    }
    println!(
        "\n| category | models | RI err | HD | GCE | LCE | CD |\n|---|---|---|---|---|---|---|"
    );
    for (c, v) in &by_cat {
        let a = mean(v);
        println!(
            "| {c} | {} | {:.3} | {:.3} | {:.3} | {:.3} | {:.3} |",
            v.len(),
            a.rand_index_error,
            a.hamming_distance,
            a.gce,
            a.lce,
            a.cut_discrepancy
        );
    }
    let a = mean(&all);
    println!(
        "\nby model (k = segments_mode), {} models: RI error {:.4}, Hamming {:.4} (Rm {:.4}, Rf {:.4}), GCE {:.4}, LCE {:.4}, CD {:.4}; mean time {:.2} s, max {:.2} s",
        all.len(),
        a.rand_index_error,
        a.hamming_distance,
        a.hamming_rm,
        a.hamming_rf,
        a.gce,
        a.lce,
        a.cut_discrepancy,
        times.iter().sum::<f64>() / times.len().max(1) as f64,
        times.iter().cloned().fold(0.0, f64::max)
    );
    if auto {
        let a = mean(&all_auto);
        let n = all_auto.len().max(1) as f64;
        println!(
            "automatic (detail {}), {} models: RI error {:.4}, GCE {:.4}, LCE {:.4}, CD {:.4}; mean segments {:.2} against the humans' {:.2} ({:.2}x); mean time {:.2} s",
            params.detail,
            all_auto.len(),
            a.rand_index_error,
            a.gce,
            a.lce,
            a.cut_discrepancy,
            auto_segments as f64 / n,
            human_k as f64 / n,
            auto_segments as f64 / human_k.max(1) as f64,
            auto_times.iter().sum::<f64>() / n
        );
    }
    Ok(())
}

/// Decomposes every model of at most `limit` faces by the exact path (all-pairs Dijkstra
/// matrices) and by the scalable path, and prints the Rand index error between the two.
fn compare(data: &Path, models: &[Model], params: &Params, limit: usize) -> Result<(), String> {
    use decompose::DistancePath;
    println!(
        "| model | faces | segs | RI(exact, scalable) | RI err exact vs humans | RI err scalable vs humans | exact s | scalable s |"
    );
    println!("|---|---|---|---|---|---|---|---|");
    let mut diffs = Vec::new();
    for m in models {
        let off = data.join("off").join(format!("{}.off", m.id));
        let soup = halfedge::io::read(&off).map_err(|e| e.to_string())?;
        let (mesh, _) = Mesh::from_soup(&soup).map_err(|e| e.to_string())?;
        if mesh.num_faces() > limit {
            continue;
        }
        let refs = read_refs(&data.join("seg").join(&m.id))?;
        let run = |path| {
            let p = Params {
                target_segments: Some(m.mode),
                distance_path: path,
                ..params.clone()
            };
            let t = Instant::now();
            decompose(&mesh, &p)
                .map(|d| (d, t.elapsed().as_secs_f64()))
                .map_err(|e| format!("{}: {e}", m.id))
        };
        let (exact, te) = run(DistancePath::Dijkstra)?;
        let (scalable, ts) = run(DistancePath::Scalable)?;
        let ri = decompose::metrics::rand_index_error(&exact.labels, &scalable.labels)
            .map_err(|e| e.to_string())?;
        let se = evaluate_many(mesh.triangles(), mesh.positions(), &exact.labels, &refs)
            .map_err(|e| e.to_string())?;
        let ss = evaluate_many(mesh.triangles(), mesh.positions(), &scalable.labels, &refs)
            .map_err(|e| e.to_string())?;
        println!(
            "| {} | {} | {} | {:.3} | {:.3} | {:.3} | {:.2} | {:.2} |",
            m.id,
            mesh.num_faces(),
            m.mode,
            ri,
            se.rand_index_error,
            ss.rand_index_error,
            te,
            ts
        );
        diffs.push(ri);
    }
    let mean = diffs.iter().sum::<f64>() / diffs.len().max(1) as f64;
    let max = diffs.iter().cloned().fold(0.0, f64::max);
    println!(
        "\nexact vs scalable over {} models: mean Rand index error {mean:.4}, max {max:.4}",
        diffs.len()
    );
    Ok(())
}

/// Face-order stability; see the module docs.
fn run_face_order(data: &Path, models: &[Model], params: &Params) -> Result<(), String> {
    println!("| model | faces | auto RI distance | auto parts | k=6 RI distance |");
    println!("|---|---|---|---|---|");
    let mut state = 20261222u64;
    let mut next = move || {
        // A 64-bit linear congruential generator (Knuth's MMIX constants).
        state = state
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (state >> 33) as usize
    };
    let (mut auto, mut six) = (Vec::new(), Vec::new());
    for m in models {
        let off = data.join("off").join(format!("{}.off", m.id));
        let soup = halfedge::io::read(&off).map_err(|e| e.to_string())?;
        let (mesh, _) = Mesh::from_soup(&soup).map_err(|e| e.to_string())?;
        let tris = mesh.triangles();
        let mut order: Vec<usize> = (0..tris.len()).collect();
        for i in (1..order.len()).rev() {
            order.swap(i, next() % (i + 1));
        }
        let shuffled: Vec<[u32; 3]> = order
            .iter()
            .map(|&f| {
                let t = tris[f];
                let r = next() % 3;
                [t[r], t[(r + 1) % 3], t[(r + 2) % 3]]
            })
            .collect();
        let (other, _) = Mesh::from_triangles(mesh.positions().to_vec(), &shuffled)
            .map_err(|e| e.to_string())?;
        let mut line = format!("| {} | {} |", m.id, mesh.num_faces());
        for (target, out) in [(None, &mut auto), (Some(6), &mut six)] {
            let p = Params {
                target_segments: target,
                ..params.clone()
            };
            let first = decompose(&mesh, &p).map_err(|e| format!("{}: {e}", m.id))?;
            let second = decompose(&other, &p).map_err(|e| format!("{}: {e}", m.id))?;
            let mut back = vec![0u32; first.labels.len()];
            for (i, &f) in order.iter().enumerate() {
                back[f] = second.labels[i];
            }
            let ri = decompose::metrics::rand_index_error(&first.labels, &back)
                .map_err(|e| e.to_string())?;
            out.push(ri);
            line += &format!(" {ri:.4} |");
            if target.is_none() {
                line += &format!(" {} vs {} |", first.segments, second.segments);
            }
        }
        println!("{line}");
    }
    for (name, v) in [("automatic", &auto), ("6 segments", &six)] {
        let mean = v.iter().sum::<f64>() / v.len().max(1) as f64;
        let max = v.iter().cloned().fold(0.0, f64::max);
        let above = v.iter().filter(|&&x| x > 0.005).count();
        println!(
            "{name}: mean RI distance {mean:.4}, max {max:.4}, {above} of {} models above 0.005",
            v.len()
        );
    }
    Ok(())
}

/// The automatic mode at several salience thresholds; see the module docs.
fn run_sweep(
    data: &Path,
    models: &[Model],
    params: &Params,
    thresholds: &[f32],
) -> Result<(), String> {
    let mut runs = Vec::new();
    for &t in thresholds {
        // The detail whose threshold is `t`.
        let detail = 0.5 - (t - NORMAL_THRESHOLD) / DETAIL_SPAN;
        if !(0.0..=1.0).contains(&detail) {
            return Err(format!("threshold {t} is out of the detail's range"));
        }
        runs.push(Params {
            target_segments: None,
            k: None,
            detail: Detail::Value(detail),
            ..params.clone()
        });
    }
    println!(
        "params: {}",
        serde_json::to_string(&runs[0]).unwrap_or_default()
    );
    // Per threshold: segments, RI error, GCE and seconds summed over models.
    let mut sums = vec![(0f64, 0f64, 0f64, 0f64); thresholds.len()];
    let mut rows: Vec<String> = Vec::new();
    let mut k_sum = 0f64;
    for m in models {
        let off = data.join("off").join(format!("{}.off", m.id));
        let soup = halfedge::io::read(&off).map_err(|e| e.to_string())?;
        let (mesh, _) = Mesh::from_soup(&soup).map_err(|e| e.to_string())?;
        let refs = read_refs(&data.join("seg").join(&m.id))?;
        let areas = face_areas(mesh.triangles(), mesh.positions()).map_err(|e| e.to_string())?;
        k_sum += m.mode as f64;
        let mut row = format!("| {} | {} | {} |", m.id, m.category, m.mode);
        for (i, p) in runs.iter().enumerate() {
            let t = Instant::now();
            let d = decompose(&mesh, p).map_err(|e| format!("{}: {e}", m.id))?;
            let secs = t.elapsed().as_secs_f64();
            let (mut ri, mut gce) = (0f64, 0f64);
            for r in &refs {
                ri += rand_index_error(&d.labels, r).map_err(|e| e.to_string())?;
                gce += consistency_error(&areas, &d.labels, r)
                    .map_err(|e| e.to_string())?
                    .0;
            }
            let n = refs.len().max(1) as f64;
            sums[i].0 += d.segments as f64;
            sums[i].1 += ri / n;
            sums[i].2 += gce / n;
            sums[i].3 += secs;
            row += &format!(" {} / {:.3} / {:.3} |", d.segments, ri / n, gce / n);
        }
        eprintln!("{row}");
        rows.push(row);
    }
    let n = models.len().max(1) as f64;
    println!(
        "\n| model | category | k |{}",
        thresholds
            .iter()
            .map(|t| format!(" segs / RI / GCE at {t} |"))
            .collect::<String>()
    );
    println!("|---|---|---|{}", "---|".repeat(thresholds.len()));
    for row in &rows {
        println!("{row}");
    }
    println!(
        "\n{} models, humans' mean k {:.2}\n",
        models.len(),
        k_sum / n
    );
    println!("| threshold | segments (mean) | / humans' k | RI err | GCE | mean s |");
    println!("|---|---|---|---|---|---|");
    for (i, &th) in thresholds.iter().enumerate() {
        let (segs, ri, gce, secs) = sums[i];
        println!(
            "| {th:.3} | {:.2} | {:.2} | {:.4} | {:.4} | {:.2} |",
            segs / n,
            segs / k_sum,
            ri / n,
            gce / n,
            secs / n
        );
    }
    Ok(())
}

/// Writes the automatic tree of each model as `DIR/ID.json`: per node its parent, children,
/// face count and decision, and the faces of each leaf, for analyses of stopping rules
/// outside this program.
fn run_dump(data: &Path, models: &[Model], params: &Params, dir: &Path) -> Result<(), String> {
    std::fs::create_dir_all(dir).map_err(|e| format!("{}: {e}", dir.display()))?;
    for m in models {
        let off = data.join("off").join(format!("{}.off", m.id));
        let soup = halfedge::io::read(&off).map_err(|e| e.to_string())?;
        let (mesh, _) = Mesh::from_soup(&soup).map_err(|e| e.to_string())?;
        let p = Params {
            target_segments: None,
            k: None,
            ..params.clone()
        };
        let t = Instant::now();
        let d = decompose(&mesh, &p).map_err(|e| format!("{}: {e}", m.id))?;
        let nodes: Vec<serde_json::Value> = d
            .nodes
            .iter()
            .map(|n| {
                serde_json::json!({
                    "parent": n.parent,
                    "children": n.children(),
                    "faces": n.faces.len(),
                    "depth": n.depth,
                    "decision": n.decision(),
                    "leaf_faces": if n.children().is_empty() { n.faces.clone() } else { Vec::new() },
                })
            })
            .collect();
        let doc =
            serde_json::json!({"id": m.id, "k": m.mode, "faces": mesh.num_faces(), "nodes": nodes});
        let path = dir.join(format!("{}.json", m.id));
        std::fs::write(&path, doc.to_string()).map_err(|e| format!("{}: {e}", path.display()))?;
        println!(
            "{}: {} nodes, {} leaves, {:.1} s",
            m.id,
            d.nodes.len(),
            d.segments,
            t.elapsed().as_secs_f64()
        );
    }
    Ok(())
}

fn numbers(list: &str) -> Result<Vec<f32>, String> {
    list.split(',')
        .map(|x| {
            x.trim()
                .parse::<f32>()
                .map_err(|_| format!("{x:?} is not a number"))
        })
        .collect()
}

fn mean(v: &[Scores]) -> Scores {
    let n = v.len().max(1) as f64;
    let mut m = Scores::default();
    for s in v {
        m.rand_index_error += s.rand_index_error / n;
        m.hamming_distance += s.hamming_distance / n;
        m.hamming_rm += s.hamming_rm / n;
        m.hamming_rf += s.hamming_rf / n;
        m.gce += s.gce / n;
        m.lce += s.lce / n;
        m.cut_discrepancy += s.cut_discrepancy / n;
    }
    m
}

fn read_models(path: &Path) -> Result<Vec<Model>, String> {
    let text = std::fs::read_to_string(path).map_err(|e| format!("{}: {e}", path.display()))?;
    let mut out = Vec::new();
    for line in text.lines().skip(1).filter(|l| !l.trim().is_empty()) {
        let cols: Vec<&str> = line.split('\t').collect();
        if cols.len() < 7 {
            return Err(format!("{}: short line {line:?}", path.display()));
        }
        out.push(Model {
            id: cols[0].to_string(),
            category: cols[1].to_string(),
            mode: cols[6]
                .parse()
                .map_err(|_| format!("{}: bad segments_mode in {line:?}", path.display()))?,
        });
    }
    Ok(out)
}

fn read_refs(dir: &Path) -> Result<Vec<Vec<u32>>, String> {
    let mut files: Vec<PathBuf> = std::fs::read_dir(dir)
        .map_err(|e| format!("{}: {e}", dir.display()))?
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.extension().is_some_and(|x| x == "seg"))
        .collect();
    files.sort();
    files
        .iter()
        .map(|f| read_seg(f).map_err(|e| e.to_string()))
        .collect()
}

fn set_param(p: &mut Params, kv: &str) -> Result<(), String> {
    let (k, v) = kv.split_once('=').ok_or("key=value")?;
    let mut json = serde_json::to_value(&*p).map_err(|e| e.to_string())?;
    let parsed: serde_json::Value =
        serde_json::from_str(v).unwrap_or(serde_json::Value::String(v.to_string()));
    json.as_object_mut()
        .ok_or("params")?
        .insert(k.to_string(), parsed);
    *p = serde_json::from_value(json).map_err(|e| format!("{kv}: {e}"))?;
    Ok(())
}
