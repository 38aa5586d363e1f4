//! The 38 Princeton Segmentation Benchmark models of the development set load, build
//! without repairs that open the surface, and are closed connected manifolds.
//!
//! Reads them in place from `../shared/data/psb-dev/off` (beside the workspace); when that folder is absent
//! (a checkout without the data), the test says so and passes.

use halfedge::Mesh;
use std::path::Path;

#[test]
fn psb_dev_models_are_closed_connected_manifolds() {
    let dir = Path::new(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../../shared/data/psb-dev/off"
    ));
    let Ok(entries) = std::fs::read_dir(dir) else {
        println!("skipped: {} is absent", dir.display());
        return;
    };
    let mut paths: Vec<_> = entries
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.extension().is_some_and(|e| e == "off"))
        .collect();
    paths.sort();
    assert_eq!(paths.len(), 38, "models in {}", dir.display());
    for path in &paths {
        let soup = halfedge::io::read(path).unwrap_or_else(|e| panic!("{e}"));
        let (mesh, _) =
            Mesh::from_soup(&soup).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
        mesh.validate()
            .unwrap_or_else(|e| panic!("{}: {e}", path.display()));
        assert!(mesh.num_faces() > 0, "{}: no faces", path.display());
        assert_eq!(
            mesh.boundary_loops().len(),
            0,
            "{}: has boundary loops",
            path.display()
        );
        assert_eq!(
            mesh.connected_components().0,
            1,
            "{}: components",
            path.display()
        );
    }
}
