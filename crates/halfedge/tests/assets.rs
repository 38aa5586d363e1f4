//! The committed demo assets (written by `examples/make_assets.rs`) load, are valid closed
//! manifolds, and carry what the app relies on: UVs and genus 4 on `genus4.obj`, one
//! ground-truth label per face with the documented number of parts on the segmented shapes.

use halfedge::Mesh;
use std::path::{Path, PathBuf};

fn asset(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../assets")
        .join(name)
}

fn load(name: &str) -> Mesh {
    let soup = halfedge::io::read(&asset(name)).unwrap_or_else(|e| panic!("{name}: {e}"));
    let (mesh, report) = Mesh::from_soup(&soup).unwrap_or_else(|e| panic!("{name}: {e}"));
    assert!(report.is_clean(), "{name}: {}", report.summary());
    mesh.validate().unwrap_or_else(|e| panic!("{name}: {e}"));
    assert!(mesh.boundary_loops().is_empty(), "{name} is not closed");
    assert_eq!(mesh.connected_components().0, 1, "{name}: components");
    mesh
}

fn check_parts(name: &str, parts: u32, min_faces: usize) {
    let mesh = load(&format!("{name}.obj"));
    assert!(
        (2000..=10000).contains(&mesh.num_faces()),
        "{name}: {} faces",
        mesh.num_faces()
    );
    assert_eq!(mesh.genus(), Some(0), "{name}: genus");
    let text = std::fs::read_to_string(asset(&format!("{name}.seg"))).unwrap();
    let labels: Vec<u32> = text
        .lines()
        .map(|l| {
            l.trim()
                .parse()
                .unwrap_or_else(|e| panic!("{name}.seg: {l:?}: {e}"))
        })
        .collect();
    assert_eq!(
        labels.len(),
        mesh.num_faces(),
        "{name}.seg: one label per face"
    );
    let mut count = vec![0usize; parts as usize];
    for &l in &labels {
        assert!(l < parts, "{name}.seg: label {l} out of 0..{parts}");
        count[l as usize] += 1;
    }
    assert!(
        count.iter().all(|&c| c >= min_faces),
        "{name}: part sizes {count:?}"
    );
    // Each part is one connected piece once cut out.
    let cut = halfedge::cut::cut_by_labels(&mesh, &labels).unwrap();
    assert_eq!(cut.len(), parts as usize);
    for part in &cut {
        part.mesh.validate().unwrap();
        assert_eq!(
            part.mesh.connected_components().0,
            1,
            "{name}: part {} falls apart",
            part.label
        );
    }
}

#[test]
fn genus4_has_genus_four_and_uvs() {
    let mesh = load("genus4.obj");
    assert_eq!(mesh.genus(), Some(4));
    assert!((2000..=8000).contains(&mesh.num_faces()));
    let uvs = mesh.corner_uvs().expect("genus4.obj has UVs");
    assert!(
        uvs.iter()
            .all(|uv| (0.0..=1.0).contains(&uv.x) && (0.0..=1.0).contains(&uv.y))
    );
}

#[test]
fn texture_is_512_square() {
    let img = image::open(asset("texture.png")).unwrap();
    assert_eq!((img.width(), img.height()), (512, 512));
}

#[test]
fn dumbbell_has_three_parts() {
    check_parts("dumbbell", 3, 200);
}

#[test]
fn table_has_five_parts() {
    check_parts("table", 5, 200);
}

#[test]
fn shuttle_has_four_parts() {
    check_parts("shuttle", 4, 200);
}
