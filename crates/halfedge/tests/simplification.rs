//! The shape of simplified proxies: no face below the quality floor that the input did
//! not already have, faces of even size where the surface is flat, and the topology kept,
//! on generated shapes and on psb-dev models subdivided the way the multi-resolution
//! bench subdivides them (each triangle into four at its edge midpoints).
//!
//! The psb-dev models are read in place from `../shared/data/psb-dev/off` (beside the
//! workspace); without that folder the test says so and passes, unless the `CI` environment
//! variable is set, where the data must be there.

use halfedge::simplify::{Simplified, simplify};
use halfedge::{FaceId, Mesh, shapes};
use std::path::Path;

/// `4√3 · area / Σ edge²` of face `f`, from its corners: 1 for an equilateral triangle.
fn quality(mesh: &Mesh, f: usize) -> f64 {
    let [a, b, c] = mesh.face_positions(FaceId::new(f)).map(|p| p.as_dvec3());
    let twice_area = (b - a).cross(c - a).length();
    let edges = a.distance_squared(b) + b.distance_squared(c) + c.distance_squared(a);
    if edges == 0.0 {
        0.0
    } else {
        2.0 * 3f64.sqrt() * twice_area / edges
    }
}

fn worst_quality(mesh: &Mesh) -> f64 {
    (0..mesh.num_faces())
        .map(|f| quality(mesh, f))
        .fold(f64::INFINITY, f64::min)
}

/// `mesh` with every triangle split into four at its edge midpoints (the positions of the
/// surface unchanged, every child similar to its parent).
fn midpoint_subdivided(mesh: &Mesh) -> Mesh {
    let mut positions = mesh.positions().to_vec();
    let mut middle = vec![u32::MAX; mesh.num_halfedges()];
    for h in mesh.edges() {
        middle[h.idx()] = positions.len() as u32;
        if let Some(o) = mesh.opposite(h) {
            middle[o.idx()] = positions.len() as u32;
        }
        positions.push(mesh.edge_midpoint(h));
    }
    let mut triangles = Vec::with_capacity(4 * mesh.num_faces());
    for (f, &[a, b, c]) in mesh.triangles().iter().enumerate() {
        let [ab, bc, ca] = [0, 1, 2].map(|i| middle[3 * f + i]);
        triangles.extend([[a, ab, ca], [ab, b, bc], [ca, bc, c], [ab, bc, ca]]);
    }
    let (fine, _) = Mesh::from_triangles(positions, &triangles).expect("subdivision builds");
    assert_eq!(fine.num_faces(), triangles.len());
    fine
}

/// The quality floor the simplification documents (`simplify::MIN_QUALITY`), written out
/// here so that a weaker rule fails the tests.
const FLOOR: f64 = 0.4;

/// What every proxy keeps: a valid mesh of the input's Euler characteristic, components
/// and boundary loops, a face map onto it, and no face worse than both the quality floor
/// and the input's worst face.
fn check_shape(name: &str, input: &Mesh, s: &Simplified) {
    let proxy = &s.mesh;
    proxy
        .validate()
        .unwrap_or_else(|e| panic!("{name}: the proxy is invalid: {e}"));
    assert_eq!(
        proxy.euler_characteristic(),
        input.euler_characteristic(),
        "{name}"
    );
    assert_eq!(
        proxy.connected_components().0,
        input.connected_components().0,
        "{name}"
    );
    assert_eq!(
        proxy.boundary_loops().len(),
        input.boundary_loops().len(),
        "{name}"
    );
    assert_eq!(s.face_map.len(), input.num_faces(), "{name}");
    assert!(
        s.face_map.iter().all(|p| p.idx() < proxy.num_faces()),
        "{name}"
    );
    let floor = FLOOR.min(worst_quality(input));
    let worst = worst_quality(proxy);
    assert!(
        worst >= floor - 1e-9,
        "{name}: a proxy face of quality {worst:.4}, under the floor {floor:.4}"
    );
}

#[test]
fn a_subdivided_torus_simplifies_back_to_well_shaped_faces() {
    let (base, _) = Mesh::from_soup(&shapes::torus(48, 24, 1.0, 0.35)).expect("torus builds");
    let fine = midpoint_subdivided(&midpoint_subdivided(&base));
    let s = simplify(&fine, base.num_faces()).expect("simplifies");
    assert!(s.mesh.num_faces() <= base.num_faces());
    check_shape("torus", &fine, &s);
    assert_eq!(s.mesh.genus(), Some(1));
    let (cube, _) = Mesh::from_soup(&shapes::cube()).expect("cube builds");
    let mut fine = cube;
    for _ in 0..5 {
        fine = midpoint_subdivided(&fine);
    }
    let s = simplify(&fine, 768).expect("simplifies");
    check_shape("cube", &fine, &s);
}

#[test]
fn a_flat_square_is_decimated_into_faces_of_even_size() {
    // Every collapse inside a flat square costs nothing by the quadrics alone; the edge
    // length term makes the shortest edges go first, so the faces stay of one size. The
    // square has area 1: 400 faces of even size have area 1/400 each.
    let (input, _) = Mesh::from_soup(&shapes::grid(64, 64)).expect("grid builds");
    let s = simplify(&input, 400).expect("simplifies");
    let areas: Vec<f64> = (0..s.mesh.num_faces())
        .map(|f| s.mesh.face_area(FaceId::new(f)))
        .collect();
    let mean = areas.iter().sum::<f64>() / areas.len() as f64;
    assert!(
        (mean * areas.len() as f64 - 1.0).abs() < 1e-5,
        "the area is kept"
    );
    let largest = areas.iter().fold(0.0, |m: f64, &a| m.max(a));
    assert!(
        largest < 6.0 * mean,
        "the largest face has {:.1} times the mean area",
        largest / mean
    );
    check_shape("grid", &input, &s);
}

#[test]
fn psb_dev_models_subdivided_simplify_back_to_well_shaped_faces() {
    let dir = Path::new(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../../shared/data/psb-dev/off"
    ));
    if !dir.is_dir() {
        assert!(
            std::env::var_os("CI").is_none(),
            "{} is absent (CI is set, so the data must be there)",
            dir.display()
        );
        println!("skipped: {} is absent", dir.display());
        return;
    }
    // A table whose proxy had slivers (142), a cup (21), a teddy (161), a mechanical part
    // of very uneven faces (321) and a bust with slivers of its own (302).
    for id in ["142", "21", "161", "321", "302"] {
        let path = dir.join(format!("{id}.off"));
        let soup = halfedge::io::read(&path).unwrap_or_else(|e| panic!("{e}"));
        let (base, _) = Mesh::from_soup(&soup).unwrap_or_else(|e| panic!("{id}: {e}"));
        let fine = midpoint_subdivided(&base);
        let s = simplify(&fine, base.num_faces()).expect("simplifies");
        assert!(s.mesh.num_faces() <= base.num_faces(), "psb {id}");
        check_shape(&format!("psb {id}"), &fine, &s);
        assert_eq!(s.mesh.genus(), base.genus(), "psb {id}");
    }
}
