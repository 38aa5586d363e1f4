//! Decomposition speed: psb-dev models of about 20,000 and 50,000 faces with k by model,
//! the automatic mode (the salience rule) on each beside it, and a generated
//! 1,000,000-face mesh, with the stage times and the distance path that ran. Each
//! automatic run is printed with its time as a ratio to the by-model run of the same
//! model, measured just before it.
//!
//! `cargo bench -p decompose --bench decompose [-- --skip-million] [--only 2]`

use decompose::{Params, segment as decompose};
use halfedge::Mesh;
use std::path::PathBuf;
use std::time::Instant;

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let skip_million = args.iter().any(|a| a == "--skip-million");
    let only: Option<&str> = args
        .iter()
        .position(|a| a == "--only")
        .and_then(|i| args.get(i + 1))
        .map(String::as_str);
    let data = PathBuf::from(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../../shared/data/psb-dev/off"
    ));
    println!(
        "| mesh | faces | segments | path | dual s | distances s | clustering s | boundaries s | salience s | total s | planned MiB |"
    );
    println!("|---|---|---|---|---|---|---|---|---|---|---|");
    // id, segments_mode from models.tsv.
    for (id, k) in [("341", 5), ("2", 12), ("161", 8), ("281", 18), ("302", 3)] {
        if only.is_some_and(|o| o != id) {
            continue;
        }
        let path = data.join(format!("{id}.off"));
        let Ok(soup) = halfedge::io::read(&path) else {
            println!("skipping {}: not readable", path.display());
            continue;
        };
        let Ok((mesh, _)) = Mesh::from_soup(&soup) else {
            continue;
        };
        // Three of each, the median printed: single runs move with the machine's load.
        let by_model = median_of_three(
            &format!("psb {id}, k {k} by model"),
            &mesh,
            &Params {
                target_segments: Some(k),
                ..Default::default()
            },
        );
        let automatic = median_of_three(&format!("psb {id}, automatic"), &mesh, &Params::default());
        if let (Some(b), Some(a)) = (by_model, automatic) {
            println!(
                "| psb {id}: automatic / by model | | | | | | | | | {:.2}x | |",
                a / b
            );
        }
    }
    if !skip_million {
        // A bumpy sphere with five arms would be nicer; an icosphere of level 8 has 1,310,720
        // faces, level 7 327,680: take a torus of 1,000,000 faces with ridges instead.
        let soup = halfedge::shapes::torus(1000, 500, 3.0, 1.0);
        let mut soup = soup;
        for p in &mut soup.positions {
            let a = p.y.atan2(p.x);
            *p *= 1.0 + 0.15 * (5.0 * a).cos().max(0.0);
        }
        let t = Instant::now();
        let (mesh, _) = Mesh::from_soup(&soup).expect("torus builds");
        println!("(built the 1M mesh in {:.2} s)", t.elapsed().as_secs_f64());
        run(
            "ridged torus",
            &mesh,
            &Params {
                target_segments: Some(6),
                ..Default::default()
            },
        );
    }
}

/// Three runs; prints the one of median wall time and returns that time.
fn median_of_three(name: &str, mesh: &Mesh, params: &Params) -> Option<f64> {
    let mut runs = Vec::new();
    for _ in 0..3 {
        let t = Instant::now();
        match decompose(mesh, params) {
            Ok(d) => runs.push((t.elapsed().as_secs_f64(), d)),
            Err(e) => {
                println!("| {name} | {} | error: {e} |", mesh.num_faces());
                return None;
            }
        }
    }
    runs.sort_by(|a, b| a.0.total_cmp(&b.0));
    let (wall, d) = runs.swap_remove(1);
    print_run(name, mesh, &d, wall);
    Some(wall)
}

fn run(name: &str, mesh: &Mesh, params: &Params) {
    let t = Instant::now();
    match decompose(mesh, params) {
        Ok(d) => print_run(name, mesh, &d, t.elapsed().as_secs_f64()),
        Err(e) => println!("| {name} | {} | error: {e} |", mesh.num_faces()),
    }
}

fn print_run(name: &str, mesh: &Mesh, d: &decompose::Segmentation, wall: f64) {
    let r = &d.report;
    println!(
        "| {name} | {} | {} | {:?} | {:.3} | {:.3} | {:.3} | {:.3} | {:.3} | {:.3} (wall {:.3}) | {:.0} |",
        mesh.num_faces(),
        d.segments,
        r.root_path,
        r.timings.dual_graph,
        r.timings.distances,
        r.timings.clustering,
        r.timings.boundaries,
        r.timings.salience,
        r.timings.total,
        wall,
        r.peak_distance_bytes as f64 / (1 << 20) as f64
    );
}
