//! Hand correction on the dumbbell asset: two spheres of radius 0.55 at x = ±1 joined by a
//! bar of radius 0.2 along the x axis (`halfedge/examples/make_assets.rs`). The bar meets
//! each sphere in a concave crease, a circle of radius 0.2 at |x| = 1 − √(0.55² − 0.2²)
//! ≈ 0.4877: the place a cut between the bulbs belongs.

use decompose::metrics::rand_index_error;
use decompose::refine::{merge, paint, snap, snap_near, split};
use decompose::{Params, seg};
use glam::Vec3;
use halfedge::{FaceId, HalfedgeId, Mesh};
use std::path::PathBuf;

/// |x| of the creases where the bar meets the spheres.
const CREASE_X: f32 = 0.487_652;
/// About a face's width on the dumbbell (5,908 faces, mean edge about 0.06). The asset's
/// smoothing rounds each crease: its concave edges spread over |x| ∈ [0.43, 0.51].
const TOLERANCE: f32 = 0.06;

fn asset(name: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../../assets")
        .join(name)
}

fn dumbbell() -> (Mesh, Vec<u32>) {
    let soup = halfedge::io::read(&asset("dumbbell.obj")).expect("asset reads");
    let mesh = Mesh::from_soup(&soup).expect("asset builds").0;
    let truth = seg::read_seg(&asset("dumbbell.seg")).expect("seg reads");
    (mesh, truth)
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

/// Asserts that every boundary edge lies on the crease at x = `crease` (±`TOLERANCE`), on
/// the bar's surface (radius 0.2, up to 0.25 where the crease rounds into the sphere).
fn assert_on_crease(mesh: &Mesh, labels: &[u32], crease: f32) {
    let points = boundary_midpoints(mesh, labels);
    assert!(points.len() >= 15, "{} boundary edges", points.len());
    for p in &points {
        let radius = (p.y * p.y + p.z * p.z).sqrt();
        assert!(
            (p.x - crease).abs() < TOLERANCE && (radius - 0.2).abs() < 0.06,
            "boundary edge at {p} (radius {radius}), not on the crease at x = {crease}"
        );
    }
}

/// The face whose centroid is farthest along `direction`.
fn extreme_face(mesh: &Mesh, direction: Vec3) -> u32 {
    (0..mesh.num_faces() as u32)
        .max_by(|&a, &b| {
            let da = mesh.face_centroid(FaceId(a)).dot(direction);
            let db = mesh.face_centroid(FaceId(b)).dot(direction);
            da.total_cmp(&db)
        })
        .expect("faces")
}

#[test]
fn a_split_between_the_bulbs_runs_along_a_neck_crease() {
    let (mesh, truth) = dumbbell();
    let labels = vec![0u32; mesh.num_faces()];
    let (a, b) = (extreme_face(&mesh, -Vec3::X), extreme_face(&mesh, Vec3::X));
    let edit = split(&mesh, &labels, 0, &[a], &[b], &Params::default()).expect("splits");
    let after = edit.applied_to(&labels).expect("fits");
    assert_eq!((after[a as usize], after[b as usize]), (0, 1));
    // Which of the two creases: the side of the boundary's first edge.
    let x = boundary_midpoints(&mesh, &after)[0].x;
    let crease = CREASE_X.copysign(x);
    assert_on_crease(&mesh, &after, crease);
    // Against the asset's own parts: one bulb alone on one side, the bar and the other
    // bulb on the other (the bar is label 1, the bulbs 0 and 2).
    let joined: Vec<u32> = truth
        .iter()
        .map(|&l| match (l, crease < 0.0) {
            (0, true) => 0,
            (_, true) => 1,
            (2, false) => 1,
            (_, false) => 0,
        })
        .collect();
    let ri = rand_index_error(&after, &joined).expect("same length");
    assert!(ri < 0.01, "Rand index error {ri} against the asset's parts");
}

#[test]
fn snap_moves_an_offset_boundary_onto_the_crease() {
    let (mesh, truth) = dumbbell();
    // A straight cut through the bar at x = 0.25, 0.24 off the crease at x = 0.4877
    // (about four rings of faces) and 0.74 off the other.
    let offset: Vec<u32> = (0..mesh.num_faces())
        .map(|f| (mesh.face_centroid(FaceId::new(f)).x > 0.25) as u32)
        .collect();
    let p = Params::default();
    let edit = snap(&mesh, &offset, 8, &p).expect("snaps");
    let after = edit.applied_to(&offset).expect("fits");
    assert_on_crease(&mesh, &after, CREASE_X);
    // Only faces of the bar between the old cut and the crease changed, all to label 0.
    assert!(!edit.is_empty());
    for c in edit.changes() {
        let x = mesh.face_centroid(FaceId(c.face)).x;
        assert!(
            (0.25..CREASE_X + TOLERANCE).contains(&x),
            "face {} at x = {x}",
            c.face
        );
        assert_eq!((c.before, c.after), (1, 0));
    }
    // The same through a stroke along the old boundary; a stroke far from it does nothing.
    let stroke: Vec<u32> = (0..mesh.num_faces() as u32)
        .filter(|&f| (mesh.face_centroid(FaceId(f)).x - 0.25).abs() < 0.03)
        .collect();
    let near = snap_near(&mesh, &offset, &stroke, 8, &p).expect("snaps");
    assert_eq!(near, edit);
    let far = [extreme_face(&mesh, -Vec3::X)];
    assert!(
        snap_near(&mesh, &offset, &far, 8, &p)
            .expect("snaps")
            .is_empty()
    );
    // Boundaries already on the creases stay on them and barely move.
    let settled = snap(&mesh, &truth, 4, &p)
        .expect("snaps")
        .applied_to(&truth)
        .expect("fits");
    let right: Vec<u32> = settled.iter().map(|&l| (l == 2) as u32).collect();
    assert_on_crease(&mesh, &right, CREASE_X);
    let left: Vec<u32> = settled.iter().map(|&l| (l == 0) as u32).collect();
    assert_on_crease(&mesh, &left, -CREASE_X);
    let ri = rand_index_error(&settled, &truth).expect("same length");
    assert!(ri < 0.01, "Rand index error {ri} after snapping the parts");
}

#[test]
fn paint_then_snap_then_undo_restores_the_labels() {
    let (mesh, truth) = dumbbell();
    let p = Params::default();
    // A rough stroke paints the bar's right half into the right bulb (label 2).
    let stroke: Vec<u32> = (0..mesh.num_faces() as u32)
        .filter(|&f| {
            let c = mesh.face_centroid(FaceId(f));
            truth[f as usize] == 1 && c.x > 0.1
        })
        .collect();
    let mut labels = truth.clone();
    let painted = paint(&labels, &stroke, 2).expect("paints");
    painted.apply(&mut labels).expect("fits");
    assert_eq!(painted.changes().len(), stroke.len());
    // Then a snap near the stroke, and the bar merged into the left bulb.
    let snapped = snap_near(&mesh, &labels, &stroke, 8, &p).expect("snaps");
    snapped.apply(&mut labels).expect("fits");
    let merged = merge(&labels, &[0, 1]).expect("merges");
    merged.apply(&mut labels).expect("fits");
    assert!(labels.iter().all(|&l| l == 0 || l == 2));
    // Undo, newest first, gives back the asset's labels exactly.
    for edit in [&merged, &snapped, &painted] {
        edit.revert(&mut labels).expect("fits");
    }
    assert_eq!(labels, truth);
}
