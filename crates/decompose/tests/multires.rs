//! The multi-resolution path on the dumbbell asset subdivided (Loop): through the
//! unsubdivided mesh as an exact proxy (face `f` of the k-times subdivided mesh is a piece
//! of face `f / 4^k`: `halfedge::subdivide` numbers the children of `f` as `4f .. 4f + 3`),
//! and through `decompose` itself, which simplifies the mesh to its own proxy.
//!
//! The dumbbell is two spheres of radius 0.55 at x = ±1 joined by a bar of radius 0.2 along
//! x; the bar meets each sphere in a concave crease at |x| = 1 − √(0.55² − 0.2²) ≈ 0.4877,
//! rounded by the asset's smoothing and by Loop's over |x| ∈ [0.42, 0.51].

use decompose::internals::decompose_on_proxy;
use decompose::metrics::rand_index_error;
use decompose::{Error, MeshError, Params, Segmentation as Decomposition, segment as decompose};
use glam::Vec3;
use halfedge::subdivide::loop_subdivide;
use halfedge::{FaceId, HalfedgeId, Mesh};
use std::path::PathBuf;
use std::sync::atomic::AtomicBool;

const CREASE_X: f32 = 0.487_652;
const TOLERANCE: f32 = 0.06;

fn dumbbell() -> Mesh {
    let path = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../assets/dumbbell.obj");
    let soup = halfedge::io::read(&path).expect("asset reads");
    Mesh::from_soup(&soup).expect("asset builds").0
}

/// The mesh subdivided `times` times and the map from its faces to the original's.
fn subdivided(mesh: &Mesh, times: u32) -> (Mesh, Vec<FaceId>) {
    let mut fine = mesh.clone();
    for _ in 0..times {
        fine = loop_subdivide(&fine).expect("subdivides");
    }
    let map = (0..fine.num_faces())
        .map(|f| FaceId::new(f >> (2 * times)))
        .collect();
    (fine, map)
}

fn three_parts() -> Params {
    Params {
        target_segments: Some(3),
        ..Default::default()
    }
}

fn on_proxy(mesh: &Mesh, proxy: &Mesh, map: &[FaceId], params: &Params) -> Decomposition {
    decompose_on_proxy(
        mesh,
        proxy,
        map,
        params,
        &AtomicBool::new(false),
        &mut |_| {},
    )
    .expect("decomposes")
}

/// The midpoints of the edges between faces of different labels.
fn boundary_midpoints(mesh: &Mesh, labels: &[u32]) -> Vec<Vec3> {
    (0..mesh.num_halfedges())
        .map(HalfedgeId::new)
        .filter_map(|h| {
            let o = mesh.opposite(h)?;
            let (f, g) = (mesh.face(h).idx(), mesh.face(o).idx());
            (f < g && labels[f] != labels[g]).then(|| mesh.edge_midpoint(h))
        })
        .collect()
}

/// The largest distance along x from a boundary edge to the nearer neck crease.
fn largest_offset(mesh: &Mesh, labels: &[u32]) -> f32 {
    boundary_midpoints(mesh, labels)
        .iter()
        .map(|p| (p.x.abs() - CREASE_X).abs())
        .fold(0.0, f32::max)
}

/// Asserts every boundary edge lies on one of the two neck creases, on the bar's surface.
fn assert_on_creases(mesh: &Mesh, labels: &[u32]) {
    let points = boundary_midpoints(mesh, labels);
    assert!(points.len() >= 60, "{} boundary edges", points.len());
    for p in points {
        let radius = (p.y * p.y + p.z * p.z).sqrt();
        assert!(
            (p.x.abs() - CREASE_X).abs() < TOLERANCE && (radius - 0.2).abs() < 0.06,
            "boundary edge at {p} (radius {radius}) is not on a neck crease"
        );
    }
}

/// The tree is in the fine mesh's faces: the root holds them all, each leaf the faces of
/// its label, each inner node the union of its children.
fn assert_tree_matches_labels(d: &Decomposition, num_faces: usize) {
    assert_eq!(d.labels.len(), num_faces);
    let all: Vec<u32> = (0..num_faces as u32).collect();
    assert_eq!(d.nodes[0].faces, all);
    for (n, node) in d.nodes.iter().enumerate() {
        if node.children().is_empty() {
            let l = d.labels[node.faces[0] as usize];
            let expected: Vec<u32> = all
                .iter()
                .copied()
                .filter(|&f| d.labels[f as usize] == l)
                .collect();
            assert_eq!(node.faces, expected, "leaf {n}");
        } else {
            let mut union: Vec<u32> = node
                .children()
                .iter()
                .flat_map(|&c| d[c].faces.clone())
                .collect();
            union.sort_unstable();
            assert_eq!(node.faces, union, "node {n}");
        }
        assert!(
            node.split()
                .is_none_or(|s| s.representatives.iter().all(|&r| (r as usize) < num_faces))
        );
    }
    assert_eq!(d.labels_of(&d.leaves()), d.labels);
}

#[test]
fn refined_boundaries_of_a_twice_subdivided_dumbbell_lie_on_the_neck_creases() {
    let coarse = dumbbell();
    let (fine, map) = subdivided(&coarse, 2);
    let d = on_proxy(&fine, &coarse, &map, &three_parts());
    assert_eq!(d.segments, 3);
    assert_on_creases(&fine, &d.labels);
    assert_tree_matches_labels(&d, fine.num_faces());
    let report = d.report.proxy.as_ref().expect("the proxy path's report");
    assert_eq!(
        (report.mesh_faces, report.proxy_faces, report.target_faces),
        (fine.num_faces(), coarse.num_faces(), None)
    );
    assert!(report.band_faces > 0 && report.band_faces < fine.num_faces() / 4);
}

#[test]
fn the_proxy_path_agrees_with_the_exact_path_on_a_subdivided_dumbbell() {
    let coarse = dumbbell();
    let (fine, map) = subdivided(&coarse, 1);
    let via_proxy = on_proxy(&fine, &coarse, &map, &three_parts());
    let exact = decompose(&fine, &three_parts()).expect("decomposes");
    assert!(exact.report.proxy.is_none());
    let ri = rand_index_error(&via_proxy.labels, &exact.labels).expect("same length");
    assert!(ri < 0.01, "Rand index error {ri} between the paths");
}

#[test]
fn bad_maps_and_cancel_are_errors_and_progress_reaches_one() {
    let coarse = dumbbell();
    let (fine, map) = subdivided(&coarse, 1);
    let run = |map: &[FaceId], cancel: bool, progress: &mut dyn FnMut(f32)| {
        decompose_on_proxy(
            &fine,
            &coarse,
            map,
            &three_parts(),
            &AtomicBool::new(cancel),
            progress,
        )
    };
    assert!(matches!(
        run(&map[1..], false, &mut |_| {}),
        Err(Error::Mesh(MeshError::ProxyFaceMap { expected, found })) if expected == fine.num_faces() && found == expected - 1
    ));
    let mut past = map.clone();
    past[7] = FaceId::new(coarse.num_faces());
    assert!(matches!(
        run(&past, false, &mut |_| {}),
        Err(Error::Mesh(MeshError::ProxyFaceOutOfRange { face: 7, .. }))
    ));
    assert!(matches!(
        run(&map, true, &mut |_| {}),
        Err(Error::Cancelled)
    ));
    let mut seen = Vec::new();
    run(&map, false, &mut |f| seen.push(f)).expect("decomposes");
    assert!(seen.windows(2).all(|w| w[0] <= w[1]), "{seen:?}");
    assert_eq!(seen.last(), Some(&1.0));
}

#[test]
fn the_proxy_path_runs_by_itself_and_its_boundaries_leave_the_proxys_staircase() {
    let (fine, _) = subdivided(&dumbbell(), 2);
    // 94,528 faces, more than 1.25 × 2,000: the proxy path.
    let params = Params {
        proxy_faces: Some(2000),
        ..three_parts()
    };
    let d = decompose(&fine, &params).expect("decomposes");
    let report = d.report.proxy.as_ref().expect("the proxy path ran");
    assert_eq!(report.target_faces, Some(2000));
    assert!(
        report.proxy_faces <= 2000 && report.proxy_faces > 1500,
        "{report:?}"
    );
    assert_eq!(d.segments, 3);
    assert_tree_matches_labels(&d, fine.num_faces());
    assert_on_creases(&fine, &d.labels);
    // The labels as carried from the same proxy, before the refinement: their boundary
    // follows the proxy's faces, each about 47 fine faces, and strays farther.
    let proxy = halfedge::simplify::simplify(&fine, 2000).expect("simplifies");
    let coarse = decompose(
        &proxy.mesh,
        &Params {
            proxy_faces: None,
            ..three_parts()
        },
    )
    .expect("decomposes");
    let carried: Vec<u32> = proxy
        .face_map
        .iter()
        .map(|p| coarse.labels[p.idx()])
        .collect();
    let (before, after) = (
        largest_offset(&fine, &carried),
        largest_offset(&fine, &d.labels),
    );
    assert!(after < before, "refined {after}, carried {before}");
}

#[test]
fn the_proxy_path_reports_its_stages_in_order_and_times_each() {
    // The dumbbell subdivided once, decomposed through its own simplified proxy.
    let (fine, _) = subdivided(&dumbbell(), 1);
    let params = Params {
        proxy_faces: Some(fine.num_faces() / 10),
        ..three_parts()
    };
    let mut reports: Vec<(decompose::Stage, f32)> = Vec::new();
    let d = decompose::segment_staged(&fine, &params, &AtomicBool::new(false), &mut |s, f| {
        reports.push((s, f))
    })
    .expect("decomposes");
    assert!(d.report.proxy.is_some(), "took the proxy path");
    // Simplifying, then splitting, then refining, each once, the fraction never back.
    let mut order: Vec<decompose::Stage> = reports.iter().map(|r| r.0).collect();
    order.dedup();
    use decompose::Stage::{Refining, Simplifying, Splitting};
    assert_eq!(order, [Simplifying, Splitting, Refining]);
    assert!(reports.windows(2).all(|w| w[0].1 <= w[1].1), "{reports:?}");
    assert_eq!(reports.last().map(|r| r.1), Some(1.0));
    // The stage times cover the proxy path's own stages too.
    let t = d.report.timings;
    let proxy = d.report.proxy.as_ref().expect("proxy");
    assert!(t.simplify > 0.0 && t.simplify == proxy.simplify_seconds);
    assert!(t.refine > 0.0 && t.refine == proxy.refine_seconds);
}

#[test]
fn the_thickness_of_a_proxy_path_run_is_measured_on_its_proxy() {
    // The dumbbell subdivided three times (about 60,000 faces, above the 50,000 a mesh is
    // measured on itself) takes the proxy path; the run's thickness comes from its 25,000-
    // face proxy and must agree with `face_thickness`, which simplifies the mesh again.
    let (fine, _) = subdivided(&dumbbell(), 3);
    assert!(fine.num_faces() > 50_000, "{}", fine.num_faces());
    let d = decompose(&fine, &Params::default()).expect("decomposes");
    assert!(d.report.proxy.is_some(), "the proxy path ran");
    let reused = d.face_thickness(&fine);
    let again = decompose::face_thickness(&fine);
    assert_eq!(reused.len(), fine.num_faces());
    let area = |f: usize| fine.face_area(FaceId::new(f));
    let total: f64 = (0..fine.num_faces()).map(area).sum();
    let mean = |v: &[f32]| {
        (0..fine.num_faces())
            .map(|f| area(f) * v[f] as f64)
            .sum::<f64>()
            / total
    };
    let (a, b) = (mean(&reused), mean(&again));
    assert!((a - b).abs() < 0.03 * b, "mean thickness {a} against {b}");
    // Face by face, most values agree closely: the two proxies are two simplifications of
    // one surface (the run's of the mesh in its geometric order, `face_thickness`'s of the
    // mesh as numbered).
    let close = (0..fine.num_faces())
        .filter(|&f| (reused[f] - again[f]).abs() < 0.1 * again[f])
        .count();
    assert!(
        close * 10 >= fine.num_faces() * 9,
        "{close} of {}",
        fine.num_faces()
    );
}
