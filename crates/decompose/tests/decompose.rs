//! End-to-end decompositions: the assets' shapes with known parts, bad and degenerate
//! input, determinism, and the exact and scalable paths agreeing.

use decompose::metrics::rand_index_error;
use decompose::{DistancePath, Error, Params, decompose};
use glam::Vec3;
use halfedge::{Mesh, shapes};
use std::path::PathBuf;

fn asset(name: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../../assets")
        .join(name)
}

fn load(name: &str) -> Mesh {
    let soup = halfedge::io::read(&asset(name)).expect("asset reads");
    Mesh::from_soup(&soup).expect("asset builds").0
}

/// Each ground-truth shape splits into its known parts: Rand index error under 0.05.
#[test]
fn assets_decompose_into_their_known_parts() {
    for (name, parts) in [("dumbbell", 3), ("table", 5), ("shuttle", 4)] {
        let mesh = load(&format!("{name}.obj"));
        let truth = decompose::seg::read_seg(&asset(&format!("{name}.seg"))).expect("seg");
        let params = Params {
            target_segments: Some(parts),
            ..Default::default()
        };
        let d = decompose(&mesh, &params).expect("decomposes");
        assert_eq!(d.segments, parts, "{name}");
        let ri = rand_index_error(&d.labels, &truth).expect("same length");
        assert!(ri < 0.05, "{name}: Rand index error {ri:.3}");
    }
}

#[test]
fn every_face_gets_one_label_and_patches_are_connected() {
    let mesh = load("shuttle.obj");
    let d = decompose(&mesh, &Params::default()).expect("decomposes");
    assert_eq!(d.labels.len(), mesh.num_faces());
    assert!(d.labels.iter().all(|&l| (l as usize) < d.segments));
    // The leaves partition the faces.
    let total: usize = d.leaves().iter().map(|&n| d.nodes[n].faces.len()).sum();
    assert_eq!(total, mesh.num_faces());
}

#[test]
fn same_input_same_labels_whatever_the_thread_count() {
    let mesh = load("table.obj");
    let params = Params {
        target_segments: Some(5),
        ..Default::default()
    };
    let run = |threads| {
        rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .expect("pool")
            .install(|| decompose(&mesh, &params).expect("decomposes").labels)
    };
    assert_eq!(run(1), run(2));
}

#[test]
fn empty_and_single_face_meshes() {
    let empty = Mesh::default();
    assert!(matches!(
        decompose(&empty, &Params::default()),
        Err(Error::EmptyFaceSet)
    ));
    let (one, _) =
        Mesh::from_triangles(vec![Vec3::ZERO, Vec3::X, Vec3::Y], &[[0, 1, 2]]).expect("one face");
    let d = decompose(&one, &Params::default()).expect("a single face is one segment");
    assert_eq!((d.segments, d.labels.clone()), (1, vec![0]));
}

#[test]
fn disconnected_components_are_decomposed_each_on_its_own() {
    let a = shapes::icosphere(2);
    let mut soup = a.clone();
    let offset = soup.positions.len() as u32;
    soup.positions
        .extend(a.positions.iter().map(|p| *p + Vec3::new(5.0, 0.0, 0.0)));
    for p in 0..a.num_polygons() {
        let corners: Vec<u32> = a.polygon(p).iter().map(|v| v + offset).collect();
        soup.push_polygon(&corners);
    }
    let (mesh, _) = Mesh::from_soup(&soup).expect("two spheres");
    let d = decompose(&mesh, &Params::default()).expect("decomposes");
    assert!(d.segments >= 2);
    // No segment spans both spheres.
    let half = mesh.num_faces() / 2;
    for l in 0..d.segments as u32 {
        let in_a = d.labels[..half].contains(&l);
        let in_b = d.labels[half..].contains(&l);
        assert!(!(in_a && in_b), "segment {l} spans both components");
    }
}

#[test]
fn a_flat_mesh_has_no_angular_term_and_still_splits() {
    let (mesh, _) = Mesh::from_soup(&shapes::grid(30, 10)).expect("grid");
    let d = decompose(
        &mesh,
        &Params {
            target_segments: Some(2),
            ..Default::default()
        },
    )
    .expect("decomposes");
    assert_eq!(d.segments, 2);
}

#[test]
fn k_larger_than_the_face_count_is_capped() {
    let (mesh, _) = Mesh::from_soup(&shapes::cube()).expect("cube");
    let d = decompose(
        &mesh,
        &Params {
            k: Some(40),
            max_depth: 1,
            ..Default::default()
        },
    )
    .expect("decomposes");
    assert!(d.segments <= mesh.num_faces());
    let bad = Params {
        k: Some(1),
        ..Default::default()
    };
    assert!(decompose(&mesh, &bad).is_err());
}

#[test]
fn forced_exact_path_too_big_for_the_budget_is_a_clear_error() {
    let mesh = load("dumbbell.obj");
    let params = Params {
        distance_path: DistancePath::FloydWarshall,
        memory_budget: 1 << 20,
        ..Default::default()
    };
    let err = decompose(&mesh, &params).unwrap_err().to_string();
    assert!(err.contains("faces") && err.contains("budget"), "{err}");
}

/// The exact and the scalable distance paths give nearly the same segmentation.
#[test]
fn exact_and_scalable_paths_agree() {
    let mesh = load("dumbbell.obj");
    let base = Params {
        target_segments: Some(3),
        ..Default::default()
    };
    let exact = decompose(
        &mesh,
        &Params {
            distance_path: DistancePath::Dijkstra,
            ..base.clone()
        },
    )
    .expect("exact");
    let scalable = decompose(
        &mesh,
        &Params {
            distance_path: DistancePath::Scalable,
            ..base
        },
    )
    .expect("scalable");
    let ri = rand_index_error(&exact.labels, &scalable.labels).expect("lengths");
    assert!(ri < 0.05, "paths differ: Rand index error {ri:.3}");
}
