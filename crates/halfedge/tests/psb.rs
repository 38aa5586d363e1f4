//! The 38 Princeton Segmentation Benchmark models of the development set load, build
//! without repairs that open the surface, are closed connected manifolds, and simplify to
//! a tenth of their faces with their genus.
//!
//! Reads them in place from `../shared/data/psb-dev/off` (beside the workspace). When that
//! folder is absent (a checkout without the data) the tests say so and pass, unless the
//! `CI` environment variable is set, where the data must be there.

use halfedge::{FaceId, Mesh};
use std::path::{Path, PathBuf};

/// The models' paths in name order, or `None` (after saying why) when the data is absent
/// outside CI.
fn models() -> Option<Vec<PathBuf>> {
    let dir = Path::new(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../../shared/data/psb-dev/off"
    ));
    let entries = match std::fs::read_dir(dir) {
        Ok(entries) => entries,
        Err(e) if std::env::var_os("CI").is_none() => {
            println!("skipped: {} is absent ({e})", dir.display());
            return None;
        }
        Err(e) => panic!(
            "{}: {e} (CI is set, so the data must be there)",
            dir.display()
        ),
    };
    let mut paths: Vec<_> = entries
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.extension().is_some_and(|e| e == "off"))
        .collect();
    paths.sort();
    assert_eq!(paths.len(), 38, "models in {}", dir.display());
    Some(paths)
}

fn load(path: &Path) -> Mesh {
    let soup = halfedge::io::read(path).unwrap_or_else(|e| panic!("{e}"));
    let (mesh, _) = Mesh::from_soup(&soup).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    mesh
}

#[test]
fn psb_dev_models_are_closed_connected_manifolds() {
    let Some(paths) = models() else { return };
    for path in &paths {
        let mesh = load(path);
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

#[test]
fn psb_dev_models_simplify_to_a_tenth_with_their_genus() {
    let Some(paths) = models() else { return };
    for path in &paths {
        let mesh = load(path);
        let target = mesh.num_faces() / 10;
        let s = halfedge::simplify(&mesh, target).unwrap();
        let name = path.display();
        s.mesh.validate().unwrap_or_else(|e| panic!("{name}: {e}"));
        assert!(
            s.mesh.num_faces() <= target,
            "{name}: {} faces",
            s.mesh.num_faces()
        );
        assert_eq!(s.mesh.genus(), mesh.genus(), "{name}: genus");
        assert_eq!(s.face_map.len(), mesh.num_faces());
        // Input faces adjacent across an edge map to proxy faces that share a vertex: the
        // map has no jumps.
        for f in 0..mesh.num_faces() {
            let p = s.face_map[f];
            for g in mesh.face_neighbours(FaceId::new(f)).into_iter().flatten() {
                let q = s.face_map[g.idx()];
                assert!(
                    shares_vertex(&s.mesh, p, q),
                    "{name}: neighbours {f} and {g} map to distant proxy faces {p} and {q}"
                );
            }
        }
    }
}

/// Whether faces `a` and `b` (possibly the same) have a corner in common.
fn shares_vertex(mesh: &Mesh, a: FaceId, b: FaceId) -> bool {
    let (ta, tb) = (mesh.triangles()[a.idx()], mesh.triangles()[b.idx()]);
    ta.iter().any(|v| tb.contains(v))
}
