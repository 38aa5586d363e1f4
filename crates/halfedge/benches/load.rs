//! Loading speed: a 1,002,528-triangle torus (708 × 708 quads, split) as OBJ and binary
//! PLY, read with `halfedge::io` and built with `Mesh::from_soup`; `tobj` parsing the same
//! OBJ is the baseline. Targets: ≥ 1 M triangles/s for OBJ and ≥ 5 M/s for binary PLY,
//! read and build together, on one core.
//!
//! Run with `cargo bench -p halfedge --bench load`. The files go to a temporary folder,
//! removed at the end.

use halfedge::Mesh;
use halfedge::io::{self, Attributes};
use std::hint::black_box;
use std::path::Path;
use std::time::{Duration, Instant};

/// Runs per measurement; the fastest is reported, as the least disturbed by other load.
const RUNS: usize = 5;

fn fastest<T>(mut f: impl FnMut() -> T) -> Duration {
    (0..RUNS)
        .map(|_| {
            let start = Instant::now();
            black_box(f());
            start.elapsed()
        })
        .min()
        .unwrap_or_default()
}

fn main() {
    let dir = std::env::temp_dir().join(format!("halfedge-bench-load-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("a temporary folder");
    let mut soup = halfedge::shapes::torus(708, 708, 1.0, 0.3);
    // Plain geometry, as most scanned meshes come.
    soup.uvs.clear();
    soup.polygon_uvs = None;
    let triangles = soup.num_polygons();
    println!(
        "torus: {} vertices, {triangles} triangles",
        soup.positions.len()
    );

    for name in ["torus.obj", "torus.ply"] {
        let path = dir.join(name);
        io::write_soup(&path, &soup, &Attributes::default()).expect("bench file written");
        let size = std::fs::metadata(&path).map(|m| m.len()).unwrap_or(0);
        let read = fastest(|| io::read(&path).expect("bench file reads"));
        let loaded = io::read(&path).expect("bench file reads");
        let build = fastest(|| Mesh::from_soup(&loaded).expect("torus builds"));
        report(name, size, triangles, read, Some(build));
        if name.ends_with(".obj") {
            tobj_baseline(&path, triangles);
        }
    }
    let _ = std::fs::remove_dir_all(&dir);
}

/// `tobj` parsing the same file, keeping polygons and separate index streams, as we do.
fn tobj_baseline(path: &Path, triangles: usize) {
    let bytes = std::fs::read(path).expect("bench file reads");
    let options = tobj::LoadOptions {
        triangulate: false,
        single_index: false,
        ..Default::default()
    };
    let read = fastest(|| {
        tobj::load_obj_buf(&mut bytes.as_slice(), &options, |_| {
            Err(tobj::LoadError::OpenFileFailed)
        })
        .expect("tobj parses the bench file")
    });
    report(
        "torus.obj via tobj (parse only, from memory)",
        bytes.len() as u64,
        triangles,
        read,
        None,
    );
}

fn report(name: &str, size: u64, triangles: usize, read: Duration, build: Option<Duration>) {
    let rate = |d: Duration| triangles as f64 / d.as_secs_f64() / 1e6;
    let mb = size as f64 / 1e6;
    match build {
        Some(build) => {
            let total = read + build;
            println!(
                "{name:<48} {mb:6.1} MB  read {:7.1} ms ({:5.2} M tri/s)  build {:7.1} ms  \
                 total {:7.1} ms = {:5.2} M tri/s",
                read.as_secs_f64() * 1e3,
                rate(read),
                build.as_secs_f64() * 1e3,
                total.as_secs_f64() * 1e3,
                rate(total)
            );
        }
        None => println!(
            "{name:<48} {mb:6.1} MB  read {:7.1} ms ({:5.2} M tri/s)",
            read.as_secs_f64() * 1e3,
            rate(read)
        ),
    }
}
