//! Time against face count, 10,000 to 2,000,000 faces, on one shape: the four-legged
//! animal of the limb tests (a smooth union of ellipsoids and capsules, polygonised by
//! marching tetrahedra at grid steps chosen for each face count), decomposed with the
//! automatic default. Each row gives the default run (whichever path [`proxy_target`]
//! chooses), and, where affordable, the exact path (no proxy) and the proxy path forced at
//! the default proxy size, so the rule's choice is seen against both. `× 20k` is a time over
//! the default run's at 20,000 faces in the same run. RI error is against the primitives
//! (each face labelled by the primitive it lies on), segments the parts found. `simplify s`
//! is the part of the forced proxy path's time spent simplifying.
//!
//! `cargo bench -p decompose --bench curve [-- --sizes 10000,20000,...] [--exact-max N]
//! [--write-meshes DIR]` (`--exact-max`: the largest mesh the exact path is timed on,
//! default 250,000; `--write-meshes`: each polygonised mesh also written to
//! `DIR/animal-FACES.ply`, e.g. for `cargo run -p halfedge --example simplify_error`).

use decompose::internals::decompose_on_proxy;
use decompose::metrics::rand_index_error;
use decompose::{Params, proxy_target, segment};
use halfedge::Mesh;
use std::sync::atomic::AtomicBool;
use std::time::Instant;

#[path = "../tests/common/mod.rs"]
mod common;
use common::LimbedShape;

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let value = |name: &str| {
        args.iter()
            .position(|a| a == name)
            .and_then(|i| args.get(i + 1))
            .cloned()
    };
    let sizes: Vec<usize> = value("--sizes")
        .map(|s| s.split(',').filter_map(|n| n.parse().ok()).collect())
        .unwrap_or_else(|| {
            vec![
                10_000, 20_000, 30_000, 40_000, 60_000, 80_000, 120_000, 200_000, 500_000,
                1_000_000, 2_000_000,
            ]
        });
    let exact_max: usize = value("--exact-max")
        .and_then(|n| n.parse().ok())
        .unwrap_or(250_000);
    let write_meshes = value("--write-meshes").map(std::path::PathBuf::from);
    let shape = LimbedShape::animal();
    // Faces grow as 1/h²: the step REF_STEP's face count scales to any count.
    const REF_STEP: f32 = 0.07;
    let ref_faces = shape.mesh(REF_STEP).num_faces() as f32;
    println!(
        "| faces | default path | proxy faces | default s | × 20k | segments | RI err | exact s | exact segments | exact RI err | proxy 25k s | simplify s | proxy segments | proxy RI err |"
    );
    println!("|---|---|---|---|---|---|---|---|---|---|---|---|---|---|");
    // Rows are printed at the end, once the 20,000-face time (or the first) is known.
    let mut rows: Vec<(usize, String, f64, String)> = Vec::new();
    for &n in &sizes {
        let h = REF_STEP * (ref_faces / n as f32).sqrt();
        let mesh = shape.mesh(h);
        if let Some(dir) = &write_meshes {
            let path = dir.join(format!("animal-{}.ply", mesh.num_faces()));
            halfedge::io::write(&path, &mesh, &Default::default()).expect("the mesh is written");
        }
        let truth = shape.truth(&mesh);
        let defaults = Params::default();
        let (d, s, segs, ri) = run(&mesh, &truth, &defaults);
        let path = match d {
            Some(t) => format!("proxy of {t}"),
            None => "exact".to_string(),
        };
        let exact = (mesh.num_faces() <= exact_max).then(|| {
            run(
                &mesh,
                &truth,
                &Params {
                    proxy_faces: None,
                    ..Params::default()
                },
            )
        });
        let forced = (mesh.num_faces() > 25_000).then(|| forced_proxy(&mesh, &truth, 25_000));
        let cell = |x: Option<(f64, usize, f64)>| match x {
            Some((s, k, ri)) => format!("{s:.2} | {k} | {ri:.3}"),
            None => "– | – | –".to_string(),
        };
        let forced_cell = match forced {
            Some((s, simplify_s, k, ri)) => format!("{s:.2} | {simplify_s:.2} | {k} | {ri:.3}"),
            None => "– | – | – | –".to_string(),
        };
        rows.push((
            n,
            format!(
                "| {} | {path} | {} | {s:.2}",
                mesh.num_faces(),
                d.map_or("–".to_string(), |t| t.to_string()),
            ),
            s,
            format!(
                "{segs} | {ri:.3} | {} | {} |",
                cell(exact.map(|(_, s, k, r)| (s, k, r))),
                forced_cell,
            ),
        ));
    }
    let base = rows
        .iter()
        .find(|r| r.0 == 20_000)
        .or(rows.first())
        .map_or(1.0, |r| r.2);
    for (_, head, s, tail) in rows {
        println!("{head} | {:.2} | {tail}", s / base);
    }
}

/// Runs the decomposition once; the proxy target the rule chose, seconds, segments, RI error.
fn run(mesh: &Mesh, truth: &[u32], params: &Params) -> (Option<usize>, f64, usize, f64) {
    let t = Instant::now();
    let d = segment(mesh, params).expect("the animal decomposes");
    let s = t.elapsed().as_secs_f64();
    let ri = rand_index_error(&d.labels, truth).expect("same length");
    (proxy_target(mesh.num_faces(), params), s, d.segments, ri)
}

/// The proxy path forced at `target` faces: seconds with the simplification included, those
/// of the simplification alone, segments, RI error.
fn forced_proxy(mesh: &Mesh, truth: &[u32], target: usize) -> (f64, f64, usize, f64) {
    let t = Instant::now();
    let simplified = halfedge::simplify::simplify(mesh, target).expect("simplifies");
    let simplify_s = t.elapsed().as_secs_f64();
    let cancel = AtomicBool::new(false);
    let d = decompose_on_proxy(
        mesh,
        &simplified.mesh,
        &simplified.face_map,
        &Params::default(),
        &cancel,
        &mut |_| {},
    )
    .expect("decomposes on the proxy");
    let s = t.elapsed().as_secs_f64();
    let ri = rand_index_error(&d.labels, truth).expect("same length");
    (s, simplify_s, d.segments, ri)
}
