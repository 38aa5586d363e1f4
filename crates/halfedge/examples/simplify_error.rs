//! How far a simplified proxy lies from its input: `simplify` a psb-dev model, optionally
//! Loop-subdivided first, and print the two one-sided distances between the surfaces (the
//! largest and the root mean square, as fractions of the bounding box's diagonal): from
//! every proxy vertex to the input's triangles, and from up to 100,000 input vertices
//! (every k-th) to the proxy's, the nearest triangle found through a uniform grid. Then the
//! shape of the faces: the share of input and proxy faces whose triangle quality
//! (`4√3 · area / Σ edge²`) is under [`MIN_QUALITY`], and the worst of each.
//!
//! `cargo run --release -p halfedge --example simplify_error -- MODEL LEVELS TARGET`, e.g.
//! `2 3 30000` (model 2 subdivided three times, 1,286,144 faces, to 30,000). A MODEL that is
//! a number is read from `../shared/data/psb-dev/off/MODEL.off`, any other as a mesh file
//! (e.g. the marching-tetrahedra animal that `cargo bench -p decompose --bench curve --
//! --write-meshes DIR` writes).

use glam::{DVec3, IVec3, Vec3};
use halfedge::simplify::MIN_QUALITY;
use halfedge::{FaceId, Mesh, simplify, subdivide};
use std::time::Instant;

/// The triangles of a mesh binned by their bounding boxes into cubes of one size.
struct Grid<'a> {
    mesh: &'a Mesh,
    lo: Vec3,
    cell: f32,
    dims: IVec3,
    cells: Vec<Vec<u32>>,
}

impl<'a> Grid<'a> {
    /// A grid of about `per_cell` triangles a cell (for a surface filling its box).
    fn new(mesh: &'a Mesh, per_cell: f32) -> Self {
        let (lo, hi) = mesh.bounding_box();
        let extent = (hi - lo).max(Vec3::splat(1e-6));
        let volume = extent.x * extent.y * extent.z;
        let cell = (volume * per_cell / mesh.num_faces() as f32)
            .cbrt()
            .max(extent.max_element() / 400.0);
        let dims = (extent / cell).as_ivec3() + IVec3::ONE;
        let mut cells = vec![Vec::new(); (dims.x * dims.y * dims.z) as usize];
        let index = |c: IVec3| ((c.x * dims.y + c.y) * dims.z + c.z) as usize;
        for f in 0..mesh.num_faces() {
            let corners = mesh.face_positions(FaceId::new(f));
            let (a, b) = corners
                .iter()
                .fold((corners[0], corners[0]), |(a, b), &p| (a.min(p), b.max(p)));
            let (ia, ib) = (
                ((a - lo) / cell).as_ivec3(),
                ((b - lo) / cell).as_ivec3().min(dims - 1),
            );
            for x in ia.x..=ib.x {
                for y in ia.y..=ib.y {
                    for z in ia.z..=ib.z {
                        cells[index(IVec3::new(x, y, z))].push(f as u32);
                    }
                }
            }
        }
        Grid {
            mesh,
            lo,
            cell,
            dims,
            cells,
        }
    }

    /// The distance from `p` to the nearest triangle: shells of cells around `p`'s cell,
    /// until the shell is farther than the best distance found.
    fn distance(&self, p: Vec3) -> f64 {
        let c = ((p - self.lo) / self.cell).as_ivec3();
        let mut best = f64::INFINITY;
        let reach = self.dims.max_element();
        for r in 0..=reach {
            for x in c.x - r..=c.x + r {
                for y in c.y - r..=c.y + r {
                    for z in c.z - r..=c.z + r {
                        let q = IVec3::new(x, y, z);
                        let on_shell = (q - c).abs().max_element() == r;
                        let inside = q.cmpge(IVec3::ZERO).all() && q.cmplt(self.dims).all();
                        if !on_shell || !inside {
                            continue;
                        }
                        let i = ((q.x * self.dims.y + q.y) * self.dims.z + q.z) as usize;
                        for &f in &self.cells[i] {
                            let t = self.mesh.face_positions(FaceId(f)).map(|v| v.as_dvec3());
                            best = best.min(point_triangle(p.as_dvec3(), t));
                        }
                    }
                }
            }
            if best <= f64::from(r as f32 * self.cell) {
                break;
            }
        }
        best
    }
}

/// Distance from `p` to a triangle: to its plane where the foot lies inside, else to the
/// nearest edge.
fn point_triangle(p: DVec3, [a, b, c]: [DVec3; 3]) -> f64 {
    let n = (b - a).cross(c - a);
    let edges = [(a, b), (b, c), (c, a)];
    if n != DVec3::ZERO
        && edges
            .iter()
            .all(|&(s, e)| (e - s).cross(p - s).dot(n) >= 0.0)
    {
        return (p - a).dot(n).abs() / n.length();
    }
    edges
        .iter()
        .map(|&(s, e)| {
            let t = ((p - s).dot(e - s) / (e - s).length_squared().max(1e-300)).clamp(0.0, 1.0);
            p.distance(s + (e - s) * t)
        })
        .fold(f64::INFINITY, f64::min)
}

/// The largest and the root mean square of `d`, over `scale`.
fn summary(d: &[f64], scale: f64) -> (f64, f64) {
    let max = d.iter().copied().fold(0.0, f64::max);
    let rms = (d.iter().map(|x| x * x).sum::<f64>() / d.len().max(1) as f64).sqrt();
    (max / scale, rms / scale)
}

/// The share of the faces of `mesh` whose quality is under [`MIN_QUALITY`], and the worst.
fn shape(mesh: &Mesh) -> (f64, f64) {
    let quality = |f: usize| {
        let [a, b, c] = mesh.face_positions(FaceId::new(f)).map(|p| p.as_dvec3());
        let edges = a.distance_squared(b) + b.distance_squared(c) + c.distance_squared(a);
        if edges > 0.0 {
            2.0 * 3f64.sqrt() * (b - a).cross(c - a).length() / edges
        } else {
            0.0
        }
    };
    let (under, worst) = (0..mesh.num_faces())
        .map(quality)
        .fold((0usize, f64::INFINITY), |(n, worst), q| {
            (n + usize::from(q < MIN_QUALITY), worst.min(q))
        });
    (under as f64 / mesh.num_faces().max(1) as f64, worst)
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let [model, levels, target] = args.as_slice() else {
        return Err("usage: simplify_error MODEL LEVELS TARGET, e.g. 2 3 30000".into());
    };
    let path = if model.parse::<u32>().is_ok() {
        std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("../../../shared/data/psb-dev/off")
            .join(format!("{model}.off"))
    } else {
        model.into()
    };
    let (mut mesh, _) = Mesh::from_soup(&halfedge::io::read(&path)?)?;
    for _ in 0..levels.parse::<usize>()? {
        mesh = subdivide::loop_subdivide(&mesh)?;
    }
    let start = Instant::now();
    let proxy = simplify(&mesh, target.parse()?)?.mesh;
    let seconds = start.elapsed().as_secs_f64();
    proxy.validate()?;
    let (lo, hi) = mesh.bounding_box();
    let diagonal = f64::from(lo.distance(hi));
    let to_input = Grid::new(&mesh, 4.0);
    let there: Vec<f64> = proxy
        .positions()
        .iter()
        .map(|&p| to_input.distance(p))
        .collect();
    let to_proxy = Grid::new(&proxy, 4.0);
    let step = (mesh.num_vertices() / 100_000).max(1);
    let back: Vec<f64> = mesh
        .positions()
        .iter()
        .step_by(step)
        .map(|&p| to_proxy.distance(p))
        .collect();
    let (there_max, there_rms) = summary(&there, diagonal);
    let (back_max, back_rms) = summary(&back, diagonal);
    let ((input_under, input_worst), (proxy_under, proxy_worst)) = (shape(&mesh), shape(&proxy));
    println!(
        "model {model}, Loop x{levels}: {} -> {} faces in {seconds:.2} s; of the diagonal: \
         proxy to input max {there_max:.2e} rms {there_rms:.2e}, input to proxy max \
         {back_max:.2e} rms {back_rms:.2e}; quality under {MIN_QUALITY}: input {:.2} % \
         (worst {input_worst:.4}), proxy {:.2} % (worst {proxy_worst:.4})",
        mesh.num_faces(),
        proxy.num_faces(),
        100.0 * input_under,
        100.0 * proxy_under,
    );
    Ok(())
}
