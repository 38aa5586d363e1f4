//! Loading speed and memory at scale: tori of 1,002,528 and 5,011,778 triangles (708 × 708
//! and 1583 × 1583 quads, split) as OBJ, binary PLY and ASCII PLY, read with `halfedge::io` and built
//! with `Mesh::from_soup`, the 1 M figures beside the 5 M ones in the same run; `tobj`
//! parsing the same OBJ is the baseline for the reader. Targets: ≥ 1 M triangles/s for OBJ
//! and ≥ 5 M/s for binary PLY, read and build together on one core, kept at 5 M triangles.
//!
//! For each file the bench prints its size, the read, build and total times (fastest of
//! the runs, wall clock) and rates, the CPU seconds of read and build (the steadier figure
//! on a loaded machine), and the peak resident memory of one read and build, beside the
//! memory resident before it.
//!
//! Run with `cargo bench -p halfedge --bench load`. The files go to a temporary folder,
//! removed at the end. Repeated 1 M runs reuse heap pages freed by the run before, which
//! the 5 M arrays (beyond glibc's 32 MiB mmap threshold) cannot; for figures like a
//! one-shot load's, where every array is fresh memory at both sizes, run it with
//! `GLIBC_TUNABLES=glibc.malloc.mmap_threshold=131072`.

mod procfs;

use halfedge::Mesh;
use halfedge::io::{self, Attributes};
use std::hint::black_box;
use std::path::Path;
use std::time::Instant;

/// The fastest of `runs` runs of `f`: wall and CPU seconds.
fn fastest<T>(runs: usize, mut f: impl FnMut() -> T) -> (f64, Option<f64>) {
    let mut best = (f64::INFINITY, None::<f64>);
    for _ in 0..runs {
        let (start, cpu) = (Instant::now(), procfs::thread_cpu_s());
        black_box(f());
        let wall = start.elapsed().as_secs_f64();
        let cpu = procfs::thread_cpu_s().zip(cpu).map(|(b, a)| b - a);
        best.0 = best.0.min(wall);
        best.1 = match (best.1, cpu) {
            (Some(b), Some(c)) => Some(b.min(c)),
            (b, c) => b.or(c),
        };
    }
    best
}

fn main() {
    let dir = std::env::temp_dir().join(format!("halfedge-bench-load-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("a temporary folder");
    println!(
        "{:<26} {:>7} {:>8} {:>7} {:>8} {:>8} {:>7} {:>8} {:>8} {:>9} {:>9}",
        "file",
        "MB",
        "read ms",
        "M tri/s",
        "build ms",
        "total ms",
        "M tri/s",
        "cpu read",
        "cpu bld",
        "peak MiB",
        "base MiB"
    );
    for (n, runs) in [(708, 5), (1583, 2)] {
        let mut soup = halfedge::shapes::torus(n, n, 1.0, 0.3);
        // Plain geometry, as most scanned meshes come.
        soup.uvs.clear();
        soup.polygon_uvs = None;
        let triangles = soup.num_polygons();
        for ext in ["obj", "ply", "ascii.ply"] {
            let path = dir.join(format!("torus{triangles}.{ext}"));
            if ext == "ascii.ply" {
                io::ply::write_ascii_soup(&path, &soup, &Attributes::default())
            } else {
                io::write_soup(&path, &soup, &Attributes::default())
            }
            .expect("bench file written");
            let size = std::fs::metadata(&path).map(|m| m.len()).unwrap_or(0);
            let base = procfs::current_mib();
            procfs::reset_peak();
            let loaded = io::read(&path).expect("bench file reads");
            black_box(Mesh::from_soup(&loaded).expect("torus builds"));
            let peak = procfs::peak_mib();
            let read = fastest(runs, || io::read(&path).expect("bench file reads"));
            let build = fastest(runs, || Mesh::from_soup(&loaded).expect("torus builds"));
            drop(loaded);
            let name = format!("torus {triangles} .{ext}");
            report(&name, size, triangles, read, Some(build), peak, base);
            if ext == "obj" {
                tobj_baseline(&path, triangles, runs);
            }
            let _ = std::fs::remove_file(&path);
        }
    }
    let _ = std::fs::remove_dir_all(&dir);
}

/// `tobj` parsing the same file, keeping polygons and separate index streams, as we do.
fn tobj_baseline(path: &Path, triangles: usize, runs: usize) {
    let bytes = std::fs::read(path).expect("bench file reads");
    let options = tobj::LoadOptions {
        triangulate: false,
        single_index: false,
        ..Default::default()
    };
    let read = fastest(runs, || {
        tobj::load_obj_buf(&mut bytes.as_slice(), &options, |_| {
            Err(tobj::LoadError::OpenFileFailed)
        })
        .expect("tobj parses the bench file")
    });
    report(
        "  tobj, parse from memory",
        bytes.len() as u64,
        triangles,
        read,
        None,
        None,
        None,
    );
}

type Time = (f64, Option<f64>);

fn report(
    name: &str,
    size: u64,
    triangles: usize,
    read: Time,
    build: Option<Time>,
    peak: Option<f64>,
    base: Option<f64>,
) {
    let rate = |s: f64| triangles as f64 / s / 1e6;
    let mb = size as f64 / 1e6;
    let ms = |s: f64| s * 1e3;
    match build {
        Some(build) => println!(
            "{name:<26} {mb:>7.1} {:>8.1} {:>7.2} {:>8.1} {:>8.1} {:>7.2} {:>8} {:>8} {:>9} {:>9}",
            ms(read.0),
            rate(read.0),
            ms(build.0),
            ms(read.0 + build.0),
            rate(read.0 + build.0),
            procfs::show(read.1, 3),
            procfs::show(build.1, 3),
            procfs::show(peak, 0),
            procfs::show(base, 0),
        ),
        None => println!(
            "{name:<26} {mb:>7.1} {:>8.1} {:>7.2} {:>8} {:>8} {:>7} {:>8}",
            ms(read.0),
            rate(read.0),
            "",
            "",
            "",
            procfs::show(read.1, 3),
        ),
    }
}
