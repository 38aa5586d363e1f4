//! Shape diameter speed (`decompose::thickness`): the whole computation (hierarchy build,
//! 25 rays a face, outliers, filling, the bilateral filter) on psb-dev models of about
//! 20,000 faces and on icospheres of 20k to 330k faces, with the hierarchy's build and the
//! ray casts timed apart, in rays per second. The target is 0.1 s for 20,000 faces on 2
//! cores, and time linear in faces.
//!
//! `cargo bench -p decompose --bench thickness`

use decompose::ShapeDiameter;
use decompose::internals::{Bvh, RAYS};
use halfedge::{FaceId, Mesh};
use std::path::PathBuf;
use std::time::Instant;

/// The median of three runs of `f`, in seconds.
fn median_of_three(mut f: impl FnMut()) -> f64 {
    let mut times: Vec<f64> = (0..3)
        .map(|_| {
            let t = Instant::now();
            f();
            t.elapsed().as_secs_f64()
        })
        .collect();
    times.sort_by(f64::total_cmp);
    times[1]
}

fn report(name: &str, mesh: &Mesh) {
    let faces = mesh.num_faces();
    let build = median_of_three(|| {
        std::hint::black_box(Bvh::new(mesh.positions(), mesh.triangles()));
    });
    let total = median_of_three(|| {
        std::hint::black_box(ShapeDiameter::new(mesh));
    });
    // The casts alone: one ray per face along the inward normal, scaled to RAYS a face.
    let bvh = Bvh::new(mesh.positions(), mesh.triangles());
    let cast = median_of_three(|| {
        let mut hits = 0usize;
        let mut stack = bvh.traversal_stack();
        for f in 0..faces {
            let face = FaceId::new(f);
            let o = bvh.to_local(mesh.face_centroid(face));
            hits += bvh
                .first_hit_with(&mut stack, o, -mesh.face_normal(face), 1.0, f as u32)
                .is_some() as usize;
        }
        std::hint::black_box(hits);
    });
    println!(
        "| {name} | {faces} | {build:.4} | {:.2} | {total:.3} | {:.2} |",
        faces as f64 / cast / 1e6,
        total / faces as f64 * 1e6,
    );
    let _ = RAYS;
}

fn main() {
    println!(
        "| mesh | faces | build s | M rays/s (1 thread) | total s (25 rays, all threads) | µs a face |"
    );
    println!("|---|---|---|---|---|---|");
    let data = PathBuf::from(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../../shared/data/psb-dev/off"
    ));
    for id in ["2", "341"] {
        let path = data.join(format!("{id}.off"));
        match halfedge::io::read(&path)
            .map_err(|e| e.to_string())
            .and_then(|s| Mesh::from_soup(&s).map_err(|e| e.to_string()))
        {
            Ok((mesh, _)) => report(&format!("psb {id}"), &mesh),
            Err(e) => println!("skipping {}: {e}", path.display()),
        }
    }
    for level in [5u32, 6, 7] {
        let (mesh, _) = Mesh::from_soup(&halfedge::shapes::icosphere(level)).expect("icosphere");
        report(&format!("icosphere {level}"), &mesh);
    }
}
