//! Simplification speed and memory at scan scale: quadric edge collapse of about 1.3 M
//! and 5.1 M faces down to 30,000, on one core.
//!
//! The inputs are psb-dev model 2 (a human, 20,096 faces) Loop-subdivided three and four
//! times, read from `../shared/data/psb-dev/off` where it exists, else generated tori of
//! about the same face counts, and a torus of about 1 M faces polygonised by marching
//! tetrahedra, whose slivers (a fifth of its faces under the quality floor, as in a
//! marching-cubes scan) make the simplification refuse most of the collapses it tries
//! where the subdivided meshes, all well shaped, refuse few. For each, the bench prints
//! the faces in and out; the wall
//! and CPU seconds of `simplify` (fastest of the runs; on a loaded machine the CPU time is
//! the steadier figure); those of building the same mesh from its triangles with
//! `Mesh::from_triangles`, the baseline run beside it, and the ratio of the two; the peak
//! resident memory while simplifying, and the memory resident before (mostly the input).
//!
//! Run with `cargo bench -p halfedge --bench simplify`. Targets: 1 M faces in about 1 s,
//! 5 M in well under 10 s, memory in proportion to the mesh.

mod procfs;

use halfedge::{Mesh, simplify, subdivide};
use std::hint::black_box;
use std::path::Path;
use std::time::Instant;

const TARGET_FACES: usize = 30_000;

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
    let model = Path::new(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../../shared/data/psb-dev/off/2.off"
    ));
    // Each input is made when its turn comes, so that only one is resident at a time.
    let mut inputs: Vec<(String, Box<dyn Fn() -> Mesh>)> = match halfedge::io::read(model) {
        Ok(soup) => {
            let (base, _) = Mesh::from_soup(&soup).expect("psb-dev model 2 builds");
            let base = std::rc::Rc::new(base);
            [3, 4]
                .into_iter()
                .map(|levels| {
                    let base = base.clone();
                    let make = move || {
                        let mut mesh = (*base).clone();
                        for _ in 0..levels {
                            mesh = subdivide::loop_subdivide(&mesh).expect("subdivides");
                        }
                        mesh
                    };
                    (
                        format!("psb-dev 2, Loop x{levels}"),
                        Box::new(make) as Box<dyn Fn() -> Mesh>,
                    )
                })
                .collect()
        }
        Err(e) => {
            println!("psb-dev model 2 not read ({e}): generated tori instead");
            [802, 1604]
                .into_iter()
                .map(|n| {
                    let make = move || {
                        let soup = halfedge::shapes::torus(n, n, 1.0, 0.3);
                        Mesh::from_soup(&soup).expect("torus builds").0
                    };
                    (
                        format!("torus {n} x {n}"),
                        Box::new(make) as Box<dyn Fn() -> Mesh>,
                    )
                })
                .collect()
        }
    };
    inputs.push((
        "marching-tet torus".to_string(),
        Box::new(marching_torus) as Box<dyn Fn() -> Mesh>,
    ));
    println!(
        "{:<20} {:>9} {:>7} {:>9} {:>8} {:>8} {:>8} {:>6} {:>9} {:>9}",
        "input",
        "faces",
        "out",
        "wall s",
        "cpu s",
        "build s",
        "cpu s",
        "ratio",
        "peak MiB",
        "input MiB"
    );
    for (name, make) in inputs {
        let mesh = make();
        let runs = if mesh.num_faces() > 2_000_000 { 1 } else { 3 };
        let resident = procfs::current_mib();
        procfs::reset_peak();
        let proxy = simplify(&mesh, TARGET_FACES).expect("simplifies");
        let peak = procfs::peak_mib();
        let faces_out = proxy.mesh.num_faces();
        drop(proxy);
        let (wall, cpu) = fastest(runs, || simplify(&mesh, TARGET_FACES).expect("simplifies"));
        let positions = mesh.positions().to_vec();
        let (build_wall, build_cpu) = fastest(runs, || {
            Mesh::from_triangles(positions.clone(), mesh.triangles()).expect("builds")
        });
        let ratio = cpu.zip(build_cpu).map(|(a, b)| a / b);
        println!(
            "{name:<20} {:>9} {faces_out:>7} {wall:>9.2} {:>8} {build_wall:>8.2} {:>8} {:>6} {:>9} {:>9}",
            mesh.num_faces(),
            procfs::show(cpu, 2),
            procfs::show(build_cpu, 2),
            procfs::show(ratio, 1),
            procfs::show(peak, 0),
            procfs::show(resident, 0),
        );
    }
}

/// A torus of radii 1 and 0.35 polygonised by marching tetrahedra at a grid step of 0.0111:
/// 998,428 faces.
fn marching_torus() -> Mesh {
    let field = |p: glam::Vec3| {
        let ring = (p.x * p.x + p.y * p.y).sqrt() - 1.0;
        (ring * ring + p.z * p.z).sqrt() - 0.35
    };
    let (lo, hi) = (
        glam::Vec3::new(-1.5, -1.5, -0.5),
        glam::Vec3::new(1.5, 1.5, 0.5),
    );
    let (positions, triangles) = halfedge::implicit::polygonise(&field, lo, hi, 0.0111);
    Mesh::from_triangles(positions, &triangles)
        .expect("the torus builds")
        .0
}
