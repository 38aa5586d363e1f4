//! End-to-end decompositions: the assets' shapes with known parts, bad and degenerate
//! input, determinism, and the exact and scalable paths agreeing.

use decompose::metrics::rand_index_error;
use decompose::{DistancePath, Error, MeshError, Params, segment as decompose};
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
    let total: usize = d.leaves().iter().map(|&n| d[n].faces.len()).sum();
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
        Err(Error::Mesh(MeshError::EmptyFaceSet))
    ));
    let (one, _) =
        Mesh::from_triangles(vec![Vec3::ZERO, Vec3::X, Vec3::Y], &[[0, 1, 2]]).expect("one face");
    let d = decompose(&one, &Params::default()).expect("a single face is one segment");
    assert_eq!((d.segments, d.labels.as_slice()), (1, &[0][..]));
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

/// The same shape at any scale: a power-of-two scale changes no bit of the unit frame the
/// distances are measured in, so the labels are identical; squared lengths of a model in
/// metres scaled by 2^±60 would underflow or overflow f32.
#[test]
fn labels_do_not_depend_on_the_scale() {
    let mesh = load("table.obj");
    let params = Params {
        target_segments: Some(5),
        ..Default::default()
    };
    let reference = decompose(&mesh, &params).expect("decomposes").labels;
    for exponent in [-60, -30, 30, 60] {
        let scale = 2f32.powi(exponent);
        let mut scaled = mesh.clone();
        for p in scaled.positions_mut() {
            *p *= scale;
        }
        let d = decompose(&scaled, &params).expect("decomposes at any scale");
        assert_eq!(d.labels, reference, "scale 2^{exponent}");
    }
    // A decimal scale rounds the corners; the parts stay the same.
    let mut scaled = mesh.clone();
    for p in scaled.positions_mut() {
        *p *= 1e-10;
    }
    let d = decompose(&scaled, &params).expect("decomposes");
    let ri = rand_index_error(&d.labels, &reference).expect("same length");
    assert!(ri < 0.02, "scale 1e-10: Rand index error {ri:.3}");
}

/// A vertex no face uses, far away, does not shrink the surface out of f32's reach.
#[test]
fn a_stray_vertex_far_away_changes_nothing() {
    let mesh = load("dumbbell.obj");
    let params = Params {
        target_segments: Some(3),
        ..Default::default()
    };
    let reference = decompose(&mesh, &params).expect("decomposes").labels;
    let mut positions = mesh.positions().to_vec();
    positions.push(Vec3::splat(1e30));
    let (stray, _) = Mesh::from_triangles(positions, mesh.triangles()).expect("builds");
    assert_eq!(stray.num_faces(), mesh.num_faces());
    let d = decompose(&stray, &params).expect("decomposes");
    assert_eq!(d.labels, reference);
}

/// Faces whose corners all lie on one line, or at one point, have no surface to split.
#[test]
fn a_mesh_of_only_degenerate_faces_is_a_clear_error() {
    let on_a_line: Vec<Vec3> = (0..6)
        .map(|i| Vec3::new(i as f32, 2.0 * i as f32, 0.0))
        .collect();
    let faces = [[0, 1, 2], [1, 3, 2], [2, 3, 4], [3, 5, 4]];
    let (line, _) = Mesh::from_triangles(on_a_line, &faces).expect("builds");
    assert_eq!(line.num_faces(), 4);
    let err = decompose(&line, &Params::default()).expect_err("nothing to split");
    assert!(
        matches!(err, Error::Mesh(MeshError::NoArea { faces: 4 })),
        "{err}"
    );
    assert!(err.to_string().contains("zero area"), "{err}");
    assert!(matches!(
        decompose::Interactive::binary(&line, &Params::default()),
        Err(Error::Mesh(MeshError::NoArea { .. }))
    ));
    // One degenerate face among real ones is no reason to refuse.
    let positions = vec![
        Vec3::ZERO,
        Vec3::X,
        Vec3::new(1.0, 1.0, 0.0),
        Vec3::Y,
        Vec3::new(2.0, 0.0, 0.0),
    ];
    let (mixed, _) =
        Mesh::from_triangles(positions, &[[0, 1, 2], [0, 2, 3], [1, 4, 2]]).expect("builds");
    assert!(decompose(&mixed, &Params::default()).is_ok());
}

/// Automatic mode runs every split as a task of its own; the tree must not depend on how
/// many threads run them, and a pool of one thread (what `segment` gives each of two
/// meshes on two cores) must not wait forever on a split that only it could run.
#[test]
fn automatic_mode_is_the_same_on_any_pool_and_never_waits_forever() {
    let mesh = load("table.obj");
    let run = |threads: usize| {
        let (sender, result) = std::sync::mpsc::channel();
        let mesh = mesh.clone();
        std::thread::spawn(move || {
            let pool = rayon::ThreadPoolBuilder::new()
                .num_threads(threads)
                .build()
                .expect("pool");
            let d = pool.install(|| decompose(&mesh, &Params::default()).expect("decomposes"));
            let decisions: Vec<String> = d.nodes.iter().map(|n| n.decision().describe()).collect();
            let _ = sender.send((d.labels, decisions));
        });
        result
            .recv_timeout(std::time::Duration::from_secs(120))
            .unwrap_or_else(|_| panic!("no result on a pool of {threads} thread(s) in 2 minutes"))
    };
    let one = run(1);
    assert!(one.1.len() > 1, "the table is split");
    assert_eq!(one, run(3));
    // And outside any pool (the global one runs the splits).
    let d = decompose(&mesh, &Params::default()).expect("decomposes");
    assert_eq!(d.labels, one.0);
}

/// In automatic mode progress only grows and ends at 1, and a cancel raised from the
/// progress callback (as the window's Cancel button does between frames) ends the run
/// with `Cancelled`.
#[test]
fn automatic_mode_reports_progress_and_can_be_cancelled() {
    let mesh = load("table.obj");
    let params = Params::default();
    let never = std::sync::atomic::AtomicBool::new(false);
    let mut seen = Vec::new();
    decompose::segment_with(&mesh, &params, &never, &mut |f| seen.push(f)).expect("decomposes");
    assert!(seen.windows(2).all(|w| w[0] <= w[1]), "{seen:?}");
    assert_eq!(seen.last(), Some(&1.0));
    assert!(seen.len() > 2, "progress between start and end: {seen:?}");

    let cancel = std::sync::atomic::AtomicBool::new(false);
    let result = decompose::segment_with(&mesh, &params, &cancel, &mut |f| {
        if f > 0.0 {
            cancel.store(true, std::sync::atomic::Ordering::Relaxed);
        }
    });
    assert!(
        matches!(result, Err(Error::Cancelled)),
        "{:?}",
        result.map(|d| d.segments)
    );
}
