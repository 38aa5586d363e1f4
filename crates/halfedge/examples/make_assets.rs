//! Writes the workspace's demo assets: `genus4.obj` (with UVs), `texture.png`, and three
//! shapes with ground-truth parts, `dumbbell`, `table` and `shuttle` (`.obj` + `.seg`, one
//! label per face).
//!
//! `cargo run -p halfedge --example make_assets --release -- assets/`
//!
//! Every surface is the zero set of a signed distance field, polygonised by marching
//! tetrahedra (six Kuhn tetrahedra per grid cube). Unlike marching cubes this needs no case
//! table and has no ambiguous cases: the piecewise-linear level set of a simplicial grid is
//! always a closed manifold. A few steps of Laplacian smoothing, each followed by a
//! projection back onto the zero set, even out the triangles. Part shapes are unions
//! (plain `min`) of primitives, so the seams between parts are concave creases — where
//! the decomposition cuts — and a face's label is the primitive nearest its centroid.
//! The grid step is chosen for a target face count, and every asset is checked (valid,
//! closed, one component, expected genus) before it is written.

use glam::{Vec2, Vec3};
use halfedge::implicit::polygonise;
use halfedge::{FaceId, Mesh};
use std::error::Error;
use std::fmt::Write as _;
use std::path::Path;

type Field<'a> = &'a dyn Fn(Vec3) -> f32;

/// A segmented shape: name, description, labelled primitives and the face-count range.
type Shape = (
    &'static str,
    &'static str,
    Vec<(u32, Prim)>,
    std::ops::Range<usize>,
);

/// Signed distance primitives.
#[derive(Clone, Copy)]
enum Prim {
    Sphere { c: Vec3, r: f32 },
    Capsule { a: Vec3, b: Vec3, r: f32 },
    RoundBox { c: Vec3, half: Vec3, r: f32 },
}

impl Prim {
    fn dist(&self, p: Vec3) -> f32 {
        match *self {
            Prim::Sphere { c, r } => (p - c).length() - r,
            Prim::Capsule { a, b, r } => {
                let (pa, ba) = (p - a, b - a);
                let t = (pa.dot(ba) / ba.dot(ba)).clamp(0.0, 1.0);
                (pa - ba * t).length() - r
            }
            Prim::RoundBox { c, half, r } => round_box(p - c, half, r),
        }
    }
}

fn round_box(p: Vec3, half: Vec3, r: f32) -> f32 {
    let q = p.abs() - half;
    q.max(Vec3::ZERO).length() + q.max_element().min(0.0) - r
}

/// Polynomial smooth maximum (rounds the rims of the genus-4 slab's holes).
fn smooth_max(a: f32, b: f32, k: f32) -> f32 {
    let h = (0.5 - 0.5 * (b - a) / k).clamp(0.0, 1.0);
    a * h + b * (1.0 - h) + k * h * (1.0 - h)
}

/// Tangential smoothing with projection onto the zero set: evens out marching-tetrahedra
/// slivers while keeping the surface (and its creases, up to a grid step).
fn relax(mesh: &mut Mesh, field: Field, h: f32, steps: usize) {
    let nv = mesh.num_vertices();
    for _ in 0..steps {
        let mut sum = vec![Vec3::ZERO; nv];
        let mut count = vec![0f32; nv];
        for t in mesh.triangles() {
            for c in 0..3 {
                let (a, b) = (t[c] as usize, t[(c + 1) % 3] as usize);
                sum[a] += mesh.positions()[b];
                count[a] += 1.0;
            }
        }
        let eps = 0.05 * h;
        for (v, p) in mesh.positions_mut().iter_mut().enumerate() {
            let mut q = p.lerp(sum[v] / count[v], 0.5);
            for _ in 0..3 {
                let g = Vec3::new(
                    field(q + Vec3::X * eps) - field(q - Vec3::X * eps),
                    field(q + Vec3::Y * eps) - field(q - Vec3::Y * eps),
                    field(q + Vec3::Z * eps) - field(q - Vec3::Z * eps),
                ) / (2.0 * eps);
                let g2 = g.length_squared();
                if g2 > 1e-12 {
                    q -= g * (field(q) / g2);
                }
            }
            // Never move further than a grid step (guards the projection at creases).
            if q.distance(*p) < h {
                *p = q;
            }
        }
    }
}

/// Polygonises `field`, choosing the grid step so the face count lands in `faces`, and
/// checks the result: valid, closed, one component, genus `genus`.
fn surface(
    name: &str,
    field: Field,
    lo: Vec3,
    hi: Vec3,
    faces: std::ops::Range<usize>,
    genus: i64,
) -> Result<(Mesh, f32), Box<dyn Error>> {
    let diag = (hi - lo).length();
    let mut h = diag / 20.0;
    for _ in 0..40 {
        let (positions, tris) = polygonise(field, lo - h, hi + h, h);
        let (mut mesh, report) = Mesh::from_triangles(positions, &tris)?;
        let ok_topology =
            report.is_clean() && mesh.boundary_loops().is_empty() && mesh.genus() == Some(genus);
        if faces.contains(&mesh.num_faces()) && ok_topology {
            relax(&mut mesh, field, h, 6);
            mesh.validate()?;
            return Ok((mesh, h));
        }
        if mesh.num_faces() >= faces.end {
            return Err(format!(
                "{name}: {} faces at step {h} and topology {} (genus {:?}); widen the range",
                mesh.num_faces(),
                if ok_topology { "right" } else { "wrong" },
                mesh.genus()
            )
            .into());
        }
        // Face count grows like 1/h²: aim for the middle of the range.
        let target = (faces.start + faces.end) as f32 / 2.0;
        let ratio = (mesh.num_faces().max(1) as f32 / target).sqrt();
        h *= ratio.clamp(0.6, 0.97);
    }
    Err(format!("{name}: no grid step gave {faces:?} faces").into())
}

/// Labels each face by the primitive nearest its centroid.
fn labels(mesh: &Mesh, prims: &[(u32, Prim)]) -> Vec<u32> {
    (0..mesh.num_faces())
        .map(|f| {
            let c = mesh.face_centroid(FaceId(f as u32));
            let mut best = (f32::INFINITY, 0);
            for &(label, prim) in prims {
                let d = prim.dist(c);
                if d < best.0 {
                    best = (d, label);
                }
            }
            best.1
        })
        .collect()
}

fn write_obj(
    path: &Path,
    mesh: &Mesh,
    uvs: Option<&[Vec2]>,
    comment: &str,
) -> Result<(), Box<dyn Error>> {
    let mut s = String::new();
    writeln!(s, "# {comment}")?;
    writeln!(
        s,
        "# {} vertices, {} faces; written by crates/halfedge/examples/make_assets.rs",
        mesh.num_vertices(),
        mesh.num_faces()
    )?;
    if uvs.is_some() {
        writeln!(s, "mtllib texture.mtl")?;
        writeln!(s, "usemtl checker")?;
    }
    for p in mesh.positions() {
        writeln!(s, "v {} {} {}", p.x, p.y, p.z)?;
    }
    if let Some(uvs) = uvs {
        for uv in uvs {
            writeln!(s, "vt {} {}", uv.x, uv.y)?;
        }
    }
    for (f, t) in mesh.triangles().iter().enumerate() {
        match uvs {
            Some(_) => writeln!(
                s,
                "f {}/{} {}/{} {}/{}",
                t[0] + 1,
                3 * f + 1,
                t[1] + 1,
                3 * f + 2,
                t[2] + 1,
                3 * f + 3
            )?,
            None => writeln!(s, "f {} {} {}", t[0] + 1, t[1] + 1, t[2] + 1)?,
        }
    }
    std::fs::write(path, s)?;
    Ok(())
}

fn write_seg(path: &Path, labels: &[u32]) -> Result<(), Box<dyn Error>> {
    let mut s = String::with_capacity(labels.len() * 2);
    for l in labels {
        writeln!(s, "{l}")?;
    }
    std::fs::write(path, s)?;
    Ok(())
}

/// Per-corner box projection: each face takes the two coordinates across its dominant
/// normal axis, scaled by the largest extent, so the checker squares stay square.
fn box_uvs(mesh: &Mesh) -> Vec<Vec2> {
    let (lo, hi) = mesh.bounding_box();
    let size = (hi - lo).max_element();
    let mut uvs = Vec::with_capacity(3 * mesh.num_faces());
    for f in 0..mesh.num_faces() {
        let f = FaceId(f as u32);
        let n = mesh.face_normal(f).abs();
        for p in mesh.face_positions(f) {
            let q = (p - lo) / size;
            uvs.push(if n.z >= n.x && n.z >= n.y {
                Vec2::new(q.x, q.y)
            } else if n.y >= n.x {
                Vec2::new(q.x, q.z)
            } else {
                Vec2::new(q.y, q.z)
            });
        }
    }
    uvs
}

fn texture(path: &Path) -> Result<(), Box<dyn Error>> {
    // A checkerboard of 8 × 8 squares over a red-to-right, green-to-top gradient; the
    // square at uv (0, 0) is marked blue so that flips and rotations show.
    let size = 512u32;
    let img = image::RgbImage::from_fn(size, size, |x, y| {
        let (u, v) = (x as f32 / size as f32, 1.0 - y as f32 / size as f32);
        let dark = ((x / 64) + (y / 64)) % 2 == 0;
        let shade = if dark { 0.55 } else { 1.0 };
        let (mut r, mut g, mut b) = (0.25 + 0.75 * u, 0.25 + 0.75 * v, 0.3);
        if u < 0.125 && v < 0.125 {
            (r, g, b) = (0.1, 0.2, 1.0);
        }
        image::Rgb([r, g, b].map(|c| (c * shade * 255.0) as u8))
    });
    img.save(path)?;
    Ok(())
}

fn main() -> Result<(), Box<dyn Error>> {
    let out = std::env::args().nth(1).unwrap_or_else(|| "assets".into());
    let out = Path::new(&out);
    std::fs::create_dir_all(out)?;

    texture(&out.join("texture.png"))?;
    std::fs::write(
        out.join("texture.mtl"),
        "newmtl checker\nKd 1 1 1\nmap_Kd texture.png\n",
    )?;

    // Genus 4: a rounded slab with four round holes through it.
    let holes = [-1.5f32, -0.5, 0.5, 1.5];
    let slab = |p: Vec3| {
        let body = round_box(p, Vec3::new(2.0, 0.5, 0.2), 0.15);
        let hole = holes
            .iter()
            .map(|&x| Vec2::new(p.x - x, p.y).length() - 0.25)
            .fold(f32::INFINITY, f32::min);
        smooth_max(body, -hole, 0.08)
    };
    let ext = Vec3::new(2.2, 0.7, 0.4);
    let (genus4, h) = surface("genus4", &slab, -ext, ext, 4000..7000, 4)?;
    let uvs = box_uvs(&genus4);
    write_obj(
        &out.join("genus4.obj"),
        &genus4,
        Some(&uvs),
        "genus-4 slab with four holes, box-projected UVs",
    )?;
    println!(
        "genus4: {} faces, genus {:?}, step {h}",
        genus4.num_faces(),
        genus4.genus()
    );

    let shapes: [Shape; 3] = [
        (
            "dumbbell",
            "two spheres (0, 2) joined by a bar (1)",
            vec![
                (
                    0,
                    Prim::Sphere {
                        c: Vec3::new(-1.0, 0.0, 0.0),
                        r: 0.55,
                    },
                ),
                (
                    1,
                    Prim::Capsule {
                        a: Vec3::new(-1.0, 0.0, 0.0),
                        b: Vec3::new(1.0, 0.0, 0.0),
                        r: 0.2,
                    },
                ),
                (
                    2,
                    Prim::Sphere {
                        c: Vec3::new(1.0, 0.0, 0.0),
                        r: 0.55,
                    },
                ),
            ],
            4000..8000,
        ),
        (
            "table",
            "a top (0) on four legs (1-4)",
            {
                let mut p = vec![(
                    0,
                    Prim::RoundBox {
                        c: Vec3::new(0.0, 0.9, 0.0),
                        half: Vec3::new(0.9, 0.06, 0.55),
                        r: 0.05,
                    },
                )];
                for (i, (x, z)) in [(-0.7, -0.38), (0.7, -0.38), (-0.7, 0.38), (0.7, 0.38)]
                    .into_iter()
                    .enumerate()
                {
                    p.push((
                        1 + i as u32,
                        Prim::Capsule {
                            a: Vec3::new(x, 0.1, z),
                            b: Vec3::new(x, 0.9, z),
                            r: 0.09,
                        },
                    ));
                }
                p
            },
            6000..10000,
        ),
        (
            "shuttle",
            "a body (0), two wings (1, 2) and a tail fin (3)",
            vec![
                (
                    0,
                    Prim::Capsule {
                        a: Vec3::new(-1.1, 0.0, 0.0),
                        b: Vec3::new(0.9, 0.0, 0.0),
                        r: 0.28,
                    },
                ),
                (
                    1,
                    Prim::RoundBox {
                        c: Vec3::new(-0.2, -0.05, 0.7),
                        half: Vec3::new(0.4, 0.03, 0.42),
                        r: 0.05,
                    },
                ),
                (
                    2,
                    Prim::RoundBox {
                        c: Vec3::new(-0.2, -0.05, -0.7),
                        half: Vec3::new(0.4, 0.03, 0.42),
                        r: 0.05,
                    },
                ),
                (
                    3,
                    Prim::RoundBox {
                        c: Vec3::new(-0.95, 0.5, 0.0),
                        half: Vec3::new(0.25, 0.3, 0.03),
                        r: 0.05,
                    },
                ),
            ],
            6000..10000,
        ),
    ];
    for (name, what, prims, faces) in shapes {
        let field = |p: Vec3| {
            prims
                .iter()
                .map(|(_, q)| q.dist(p))
                .fold(f32::INFINITY, f32::min)
        };
        let (lo, hi) = bounds(&field);
        let (mesh, h) = surface(name, &field, lo, hi, faces, 0)?;
        let labels = labels(&mesh, &prims);
        let mut count = vec![0usize; prims.len()];
        for &l in &labels {
            count[l as usize] += 1;
        }
        if count.contains(&0) {
            return Err(format!("{name}: a part has no faces: {count:?}").into());
        }
        write_obj(&out.join(format!("{name}.obj")), &mesh, None, what)?;
        write_seg(&out.join(format!("{name}.seg")), &labels)?;
        println!(
            "{name}: {} faces, parts {count:?}, step {h}",
            mesh.num_faces()
        );
    }
    Ok(())
}

/// A box around the zero set of `field`, found by sampling a generous cube.
fn bounds(field: Field) -> (Vec3, Vec3) {
    let (mut lo, mut hi) = (Vec3::splat(f32::INFINITY), Vec3::splat(f32::NEG_INFINITY));
    let n = 80;
    for k in 0..=n {
        for j in 0..=n {
            for i in 0..=n {
                let p = Vec3::new(i as f32, j as f32, k as f32) / n as f32 * 5.0 - 2.5;
                if field(p) < 0.0 {
                    lo = lo.min(p);
                    hi = hi.max(p);
                }
            }
        }
    }
    let pad = Vec3::splat(5.0 / n as f32);
    (lo - pad, hi + pad)
}
