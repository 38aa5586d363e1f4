//! `segment eval`: the Princeton Segmentation Benchmark's metrics (`docs/algorithm.md` §8) of
//! candidate segmentations against human ones, for one model or a benchmark folder.

use std::path::{Path, PathBuf};

use anyhow::{Context, Result, bail};
use decompose::metrics::{Scores, evaluate, evaluate_many};
use decompose::seg::Fans;
use glam::Vec3;
use serde_json::{Value, json};

use super::args::EvalArgs;

/// A mesh as the metrics need it: the file's polygons split into fans
/// ([`decompose::seg::Fans`], the rule the Python package's `evaluate` scores by too), each
/// triangle carrying its polygon's label. The benchmark's meshes are triangle meshes, for
/// which nothing changes.
struct EvalMesh {
    fans: Fans,
    positions: Vec<Vec3>,
}

impl EvalMesh {
    fn read(path: &Path) -> Result<Self> {
        let soup = halfedge::io::read(path)?;
        Ok(EvalMesh {
            fans: Fans::of(&soup),
            positions: soup.positions,
        })
    }

    /// Reads a `.seg` for this mesh, one label per polygon, spread onto the triangles.
    fn labels(&self, path: &Path) -> Result<Vec<u32>> {
        let labels = decompose::seg::read_seg(path)?;
        Ok(self.fans.spread(&labels, &path.display().to_string())?)
    }
}

fn scores_json(s: &Scores) -> Value {
    json!(s)
}

const HEADER: [&str; 7] = ["RandErr", "Hamming", "Rm", "Rf", "GCE", "LCE", "CutDisc"];

fn row(s: &Scores) -> [f64; 7] {
    [
        s.rand_index_error,
        s.hamming_distance,
        s.hamming_rm,
        s.hamming_rf,
        s.gce,
        s.lce,
        s.cut_discrepancy,
    ]
}

fn print_table(title_width: usize, rows: &[(String, Scores)]) {
    let mut line = format!("{:<title_width$}", "");
    for h in HEADER {
        line.push_str(&format!(" {h:>8}"));
    }
    println!("{line}");
    for (name, s) in rows {
        let mut line = format!("{name:<title_width$}");
        for v in row(s) {
            line.push_str(&format!(" {v:>8.4}"));
        }
        println!("{line}");
    }
}

fn mean(all: &[Scores]) -> Scores {
    let n = all.len().max(1) as f64;
    let m = |f: fn(&Scores) -> f64| all.iter().map(f).sum::<f64>() / n;
    Scores {
        rand_index_error: m(|s| s.rand_index_error),
        hamming_distance: m(|s| s.hamming_distance),
        hamming_rm: m(|s| s.hamming_rm),
        hamming_rf: m(|s| s.hamming_rf),
        gce: m(|s| s.gce),
        lce: m(|s| s.lce),
        cut_discrepancy: m(|s| s.cut_discrepancy),
    }
}

/// Runs `segment eval`; returns the exit code.
pub fn eval(args: &EvalArgs) -> Result<u8> {
    match &args.dir {
        Some(root) => eval_dir(root, args.seg_dir.as_deref(), args.json),
        None => eval_one(&args.files, args.json).map(|()| 0),
    }
}

fn eval_one(files: &[PathBuf], as_json: bool) -> Result<()> {
    let [mesh_path, candidate_path, references @ ..] = files else {
        bail!("eval needs MESH CANDIDATE.seg REFERENCE.seg...");
    };
    let mesh = EvalMesh::read(mesh_path)?;
    let candidate = mesh.labels(candidate_path)?;
    let mut each = Vec::with_capacity(references.len());
    for r in references {
        let reference = mesh.labels(r)?;
        let s = evaluate(
            &mesh.fans.triangles,
            &mesh.positions,
            &candidate,
            &reference,
        )
        .with_context(|| {
            format!(
                "{}: cannot score against {}",
                candidate_path.display(),
                r.display()
            )
        })?;
        each.push((r.display().to_string(), s));
    }
    let all: Vec<Scores> = each.iter().map(|(_, s)| *s).collect();
    let average = mean(&all);
    if as_json {
        let refs: Vec<Value> = each
            .iter()
            .map(|(p, s)| json!({"reference": p, "scores": scores_json(s)}))
            .collect();
        let doc = json!({
            "mesh": mesh_path,
            "candidate": candidate_path,
            "references": refs,
            "mean": scores_json(&average),
        });
        println!("{}", serde_json::to_string_pretty(&doc)?);
    } else {
        println!(
            "{}: {} against {} reference{}",
            mesh_path.display(),
            candidate_path.display(),
            references.len(),
            if references.len() == 1 { "" } else { "s" }
        );
        let mut rows = each;
        if rows.len() > 1 {
            rows.push((format!("mean of {}", all.len()), average));
        }
        let width = rows
            .iter()
            .map(|(n, _)| n.chars().count())
            .max()
            .unwrap_or(0);
        print_table(width, &rows);
    }
    Ok(())
}

/// Benchmark ids sort numerically (2 before 10); other names after them, by name.
fn id_key(stem: &str) -> (u64, String) {
    (stem.parse().unwrap_or(u64::MAX), stem.to_string())
}

fn eval_dir(root: &Path, seg_dir: Option<&Path>, as_json: bool) -> Result<u8> {
    let off = root.join("off");
    let mut ids: Vec<String> = std::fs::read_dir(&off)
        .with_context(|| format!("{}: cannot list the benchmark's meshes", off.display()))?
        .filter_map(|e| e.ok())
        .map(|e| e.path())
        .filter(|p| p.extension().is_some_and(|e| e.eq_ignore_ascii_case("off")))
        .filter_map(|p| p.file_stem().map(|s| s.to_string_lossy().into_owned()))
        .collect();
    ids.sort_by_key(|id| id_key(id));
    let mut rows = Vec::new();
    let mut missing = Vec::new();
    let mut failed = 0usize;
    for id in &ids {
        let candidate = match seg_dir {
            Some(d) => d.join(format!("{id}.seg")),
            None => off.join(format!("{id}.meshseg")).join(format!("{id}.seg")),
        };
        if !candidate.exists() {
            missing.push(id.clone());
            continue;
        }
        let scored = (|| -> Result<(Scores, usize)> {
            let mesh = EvalMesh::read(&off.join(format!("{id}.off")))?;
            let ref_dir = root.join("seg").join(id);
            let mut refs: Vec<PathBuf> = std::fs::read_dir(&ref_dir)
                .with_context(|| {
                    format!("{}: cannot list the human segmentations", ref_dir.display())
                })?
                .filter_map(|e| e.ok())
                .map(|e| e.path())
                .filter(|p| p.extension().is_some_and(|e| e == "seg"))
                .collect();
            refs.sort();
            if refs.is_empty() {
                bail!("{}: no human segmentations", ref_dir.display());
            }
            let c = mesh.labels(&candidate)?;
            let r = refs
                .iter()
                .map(|p| mesh.labels(p))
                .collect::<Result<Vec<_>>>()?;
            let s = evaluate_many(&mesh.fans.triangles, &mesh.positions, &c, &r)
                .with_context(|| format!("{}: cannot score", candidate.display()))?;
            Ok((s, refs.len()))
        })();
        match scored {
            Ok((s, n)) => rows.push((id.clone(), s, n)),
            Err(e) => {
                failed += 1;
                eprintln!("error: {}", super::run::one_line(&candidate, &e));
            }
        }
    }
    if !missing.is_empty() {
        eprintln!(
            "eval: {} model{} without a candidate skipped: {}",
            missing.len(),
            if missing.len() == 1 { "" } else { "s" },
            missing.join(", ")
        );
    }
    if rows.is_empty() {
        bail!("{}: no model could be scored", root.display());
    }
    let all: Vec<Scores> = rows.iter().map(|(_, s, _)| *s).collect();
    let average = mean(&all);
    if as_json {
        let models: Vec<Value> = rows
            .iter()
            .map(|(id, s, n)| json!({"id": id, "references": n, "scores": scores_json(s)}))
            .collect();
        let doc = json!({
            "root": root,
            "models": models,
            "skipped": missing,
            "failed": failed,
            "mean": scores_json(&average),
            "n_models": all.len(),
        });
        println!("{}", serde_json::to_string_pretty(&doc)?);
    } else {
        let mut table: Vec<(String, Scores)> =
            rows.iter().map(|(id, s, _)| (id.clone(), *s)).collect();
        table.push((format!("mean of {}", all.len()), average));
        let width = table
            .iter()
            .map(|(n, _)| n.chars().count())
            .max()
            .unwrap_or(0);
        print_table(width, &table);
    }
    Ok(u8::from(failed > 0))
}
