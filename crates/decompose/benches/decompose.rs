//! Decomposition speed: psb-dev models of about 20,000 and 50,000 faces with k by model,
//! and a generated 1,000,000-face mesh, with the stage times and the distance path that ran.
//!
//! `cargo bench -p decompose --bench decompose [-- --skip-million]`

use decompose::{Params, decompose};
use halfedge::Mesh;
use std::path::PathBuf;
use std::time::Instant;

fn main() {
    let skip_million = std::env::args().any(|a| a == "--skip-million");
    let data = PathBuf::from(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../../shared/data/psb-dev/off"
    ));
    println!(
        "| mesh | faces | segments | path | dual s | distances s | clustering s | boundaries s | total s | planned MiB |"
    );
    println!("|---|---|---|---|---|---|---|---|---|---|");
    // id, segments_mode from models.tsv.
    for (id, k) in [("341", 5), ("2", 12), ("161", 8), ("281", 18), ("302", 3)] {
        let path = data.join(format!("{id}.off"));
        let Ok(soup) = halfedge::io::read(&path) else {
            println!("skipping {}: not readable", path.display());
            continue;
        };
        let Ok((mesh, _)) = Mesh::from_soup(&soup) else {
            continue;
        };
        run(
            &format!("psb {id}"),
            &mesh,
            &Params {
                target_segments: Some(k),
                ..Default::default()
            },
        );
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

fn run(name: &str, mesh: &Mesh, params: &Params) {
    let t = Instant::now();
    match decompose(mesh, params) {
        Ok(d) => {
            let r = &d.report;
            println!(
                "| {name} | {} | {} | {:?} | {:.3} | {:.3} | {:.3} | {:.3} | {:.3} (wall {:.3}) | {:.0} |",
                mesh.num_faces(),
                d.segments,
                r.root_path,
                r.timings.dual_graph,
                r.timings.distances,
                r.timings.clustering,
                r.timings.boundaries,
                r.timings.total,
                t.elapsed().as_secs_f64(),
                r.peak_distance_bytes as f64 / (1 << 20) as f64
            );
        }
        Err(e) => println!("| {name} | {} | error: {e} |", mesh.num_faces()),
    }
}
