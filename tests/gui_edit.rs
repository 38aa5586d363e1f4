//! The window's Correct tools driven through egui_kittest on a real wgpu device (lavapipe in
//! CI), on the dumbbell asset: spheres of radius 0.55 at x = ±1 joined by a bar of radius
//! 0.2, whose concave creases are the circles at |x| = 1 − √(0.55² − 0.2²) = 0.4877.
//! `UPDATE_SNAPSHOTS=1` rewrites the snapshots.

use std::path::{Path, PathBuf};

use egui_kittest::Harness;
use egui_kittest::kittest::Queryable;
use halfedge::{FaceId, Mesh};
use meshseg::gui::edit::EditCommand;
use meshseg::gui::{Command, Export, Launch, MeshsegApp};
use meshseg_tests::{Scratch, asset};

mod window;
use window::{click, harness, settle, snapshot};

/// |x| of the dumbbell's neck creases (module docs).
const CREASE_X: f32 = 0.4877;

/// The window with the dumbbell open, or `None` (skipped) as [`window::render_state`].
fn dumbbell_window() -> Option<Harness<'static, MeshsegApp>> {
    let mut h = harness(Launch {
        mesh: Some(asset("dumbbell.obj")),
        ..Launch::default()
    })?;
    settle(&mut h);
    Some(h)
}

/// A click of the primary button on face `f` of model 0 where the view shows it. Hovering
/// fills the Inspector, which can widen its panel and so move the view: the pointer goes to
/// the face until the face stays put under it.
fn click_face(h: &mut Harness<'_, MeshsegApp>, f: FaceId) {
    let at = |h: &Harness<'_, MeshsegApp>| {
        let app = h.state();
        let model = &app.scene.models[0].model;
        app.viewport
            .project(model, model.mesh().face_centroid(f))
            .expect("the face is in front of the camera")
    };
    let mut p = at(h);
    for _ in 0..10 {
        h.hover_at(p);
        // The panels take their new sizes a frame or two after their content changed.
        for _ in 0..5 {
            h.step();
        }
        let q = at(h);
        if q == p {
            break;
        }
        p = q;
    }
    let app = h.state();
    assert_eq!(
        app.viewport.pick(&app.scene, p),
        Some((0, f)),
        "face {f:?} is under the pointer"
    );
    let button = |pressed| egui::Event::PointerButton {
        pos: p,
        button: egui::PointerButton::Primary,
        pressed,
        modifiers: egui::Modifiers::NONE,
    };
    h.event(button(true));
    h.step();
    h.event(button(false));
    settle(h);
}

/// Opens `labels` (one per face of the dumbbell, whose OBJ is triangles) as the model's
/// segmentation, through a `.seg` file as the Correct panel's Open .seg does.
fn open_labels(h: &mut Harness<'_, MeshsegApp>, dir: &Path, name: &str, labels: &[u32]) -> PathBuf {
    let path = dir.join(name);
    decompose::seg::write_seg(&path, labels).expect("a .seg is written");
    h.state_mut()
        .command(Command::Edit(EditCommand::OpenSeg(path.clone())));
    settle(h);
    path
}

/// A face of model 0 whose centroid satisfies `wanted` and that the view shows at its
/// centroid (the first such face).
fn visible_face(h: &Harness<'_, MeshsegApp>, wanted: impl Fn(glam::Vec3) -> bool) -> FaceId {
    let app = h.state();
    let model = &app.scene.models[0].model;
    let mesh = model.mesh();
    (0..mesh.num_faces())
        .map(FaceId::new)
        .filter(|&f| wanted(mesh.face_centroid(f)))
        .find_map(|f| {
            let p = app.viewport.project(model, mesh.face_centroid(f))?;
            (app.viewport.pick(&app.scene, p) == Some((0, f))).then_some(f)
        })
        .expect("a face of the kind wanted is in view")
}

fn boundary_faces(mesh: &Mesh, labels: &[Option<u32>]) -> Vec<FaceId> {
    (0..mesh.num_faces())
        .map(FaceId::new)
        .filter(|&f| {
            mesh.face_neighbours(f)
                .iter()
                .flatten()
                .any(|g| labels[g.idx()] != labels[f.idx()])
        })
        .collect()
}

#[test]
fn two_clicks_split_the_dumbbell_at_a_neck_crease_and_undo_restores_the_labels() {
    let Some(mut h) = dumbbell_window() else {
        return;
    };
    let dir = Scratch::new("gui-split");
    let faces = h.state().scene.models[0].model.mesh().num_faces();
    open_labels(&mut h, dir.path(), "one.seg", &vec![0; faces]);
    let one_patch = h.state().scene.models[0].model.labels().to_vec();
    assert!(one_patch.iter().all(|&l| l == Some(0)), "one patch");

    click(&mut h, "Correct");
    click(&mut h, "Split");
    let a = visible_face(&h, |c| c.x < -1.2);
    let b = visible_face(&h, |c| c.x > 1.2);
    click_face(&mut h, a);
    assert_eq!(
        h.state().correct.split_first.map(|(_, f)| f),
        Some(a),
        "the first click picks a face on the left bulb: {}",
        h.state().status
    );
    click_face(&mut h, b);
    let app = h.state();
    let mesh = app.scene.models[0].model.mesh().clone();
    let split = app.scene.models[0].model.labels().to_vec();
    assert_eq!(split[a.idx()], Some(0), "{}", app.status);
    assert_eq!(
        split[b.idx()],
        Some(1),
        "the second face's side is the new patch"
    );
    assert!(split.iter().all(|l| matches!(l, Some(0 | 1))));
    // The boundary runs along one neck crease: every boundary face's centroid lies within
    // 0.08 (about a face's width there) of |x| = 0.4877, all on one side.
    let xs: Vec<f32> = boundary_faces(&mesh, &split)
        .iter()
        .map(|&f| mesh.face_centroid(f).x)
        .collect();
    assert!(!xs.is_empty());
    for x in &xs {
        assert_eq!(x.signum(), xs[0].signum(), "boundary faces at {xs:?}");
        assert!(
            (x.abs() - CREASE_X).abs() < 0.08,
            "a boundary face at x = {x}, off the crease"
        );
    }
    snapshot(&mut h, "split_dumbbell");

    // Undo restores the labels bit for bit; Redo brings the split back; Ctrl+Z undoes too.
    click(&mut h, "Undo");
    assert_eq!(h.state().scene.models[0].model.labels(), &one_patch[..]);
    click(&mut h, "Redo");
    assert_eq!(h.state().scene.models[0].model.labels(), &split[..]);
    h.key_press_modifiers(egui::Modifiers::COMMAND, egui::Key::Z);
    settle(&mut h);
    assert_eq!(h.state().scene.models[0].model.labels(), &one_patch[..]);
    h.key_press_modifiers(egui::Modifiers::COMMAND, egui::Key::Y);
    settle(&mut h);
    assert_eq!(h.state().scene.models[0].model.labels(), &split[..]);

    // Saved (File ▸ Export's .seg) and opened again, the split is what was saved: the export
    // renumbers labels by first appearance, here face 0's patch (label 0) first.
    assert_eq!(split[0], Some(0));
    let saved = dir.path().join("split.seg");
    h.state_mut()
        .command(Command::Export(Export::Seg, saved.clone()));
    settle(&mut h);
    open_labels(&mut h, dir.path(), "zeros.seg", &vec![0; faces]);
    h.state_mut()
        .command(Command::Edit(EditCommand::OpenSeg(saved)));
    settle(&mut h);
    assert_eq!(h.state().scene.models[0].model.labels(), &split[..]);
    // Opening a .seg is one more entry: Undo goes back to the labels before it.
    click(&mut h, "Undo");
    assert!(
        h.state().scene.models[0]
            .model
            .labels()
            .iter()
            .all(|&l| l == Some(0))
    );
}

#[test]
fn bad_split_clicks_are_messages() {
    let Some(mut h) = dumbbell_window() else {
        return;
    };
    let dir = Scratch::new("gui-bad-split");
    click(&mut h, "Correct");
    click(&mut h, "Split");
    // Nothing decomposed yet: every face is fuzzy.
    let left = visible_face(&h, |c| c.x < -1.2);
    click_face(&mut h, left);
    assert!(
        h.state().status.contains("not decomposed yet"),
        "{}",
        h.state().status
    );
    // Two patches: a split across them is refused, and so is one face twice.
    let truth = decompose::seg::read_seg(&asset("dumbbell.seg")).unwrap();
    open_labels(&mut h, dir.path(), "truth.seg", &truth);
    let before = h.state().scene.models[0].model.labels().to_vec();
    let right = visible_face(&h, |c| c.x > 1.2);
    click_face(&mut h, left);
    click_face(&mut h, right);
    assert!(
        h.state().status.contains("a split cuts one"),
        "{}",
        h.state().status
    );
    click_face(&mut h, left);
    click_face(&mut h, left);
    assert!(
        h.state().status.contains("both clicks hit one face"),
        "{}",
        h.state().status
    );
    assert_eq!(h.state().scene.models[0].model.labels(), &before[..]);
    assert_eq!(h.state().error, None);
}

#[test]
fn the_comparison_with_a_reference_scores_and_shows_the_disagreement() {
    let Some(mut h) = dumbbell_window() else {
        return;
    };
    let dir = Scratch::new("gui-compare");
    let truth = decompose::seg::read_seg(&asset("dumbbell.seg")).unwrap();
    let mesh = h.state().scene.models[0].model.mesh().clone();
    // Ours: the left bulb's faces out to x = −0.75 taken into the bar, a boundary 0.26 off
    // the crease.
    let moved: Vec<usize> = (0..mesh.num_faces())
        .filter(|&f| truth[f] == 0 && mesh.face_centroid(FaceId::new(f)).x > -0.75)
        .collect();
    assert!(moved.len() > 100);
    let mut ours = truth.clone();
    for &f in &moved {
        ours[f] = 1;
    }
    open_labels(&mut h, dir.path(), "ours.seg", &ours);
    let reference = dir.path().join("reference.seg");
    decompose::seg::write_seg(&reference, &truth).unwrap();
    h.state_mut()
        .command(Command::Edit(EditCommand::LoadReference(reference)));
    settle(&mut h);

    // The scores: the disagreeing area is the moved faces', the Hamming missing rate
    // (each reference segment's faces outside its best label) and, here, the false-alarm
    // rate as well (the bar's label gained them).
    let area = |f: usize| mesh.face_area(FaceId::new(f));
    let total: f64 = (0..mesh.num_faces()).map(area).sum();
    let expected = moved.iter().map(|&f| area(f)).sum::<f64>() / total;
    let app = h.state();
    let id = app.scene.models[0].id;
    let (scores, _) = app.correct.references[&id]
        .scores
        .as_ref()
        .expect("scored after loading");
    assert!(
        (scores.hamming_rm - expected).abs() < 1e-6,
        "{} vs {expected}",
        scores.hamming_rm
    );
    assert!((scores.hamming_rf - expected).abs() < 1e-6);
    assert!(scores.rand_index_error > 0.0);
    h.get_by_label("Rand Index error");
    let rm = format!("{:.4}", scores.hamming_rm);
    assert!(
        h.query_all_by_label(&rm).next().is_some(),
        "the Inspector shows Rm {rm}"
    );

    click(&mut h, "Correct");
    let revision = h.state().scene.models[0].model.labels_revision();
    click(&mut h, "Show disagreement");
    let model = &h.state().scene.models[0].model;
    let disagreeing: Vec<usize> = (0..mesh.num_faces())
        .filter(|&f| !model.is_greyed(f))
        .collect();
    assert_eq!(
        disagreeing, moved,
        "exactly the moved faces keep their colour"
    );
    assert!(moved.iter().all(|&f| model.face_slot(f) != u32::MAX));
    assert!(
        (0..mesh.num_faces()).all(|f| model.is_greyed(f) == (model.face_slot(f) == u32::MAX)),
        "the agreeing faces are drawn grey"
    );
    // A view over the labels: they, their revision and the scores stay the model's own.
    let own: Vec<u32> = (model.labels().iter())
        .map(|l| l.expect("every face labelled"))
        .collect();
    assert_eq!(own, ours);
    assert_eq!(model.labels_revision(), revision);
    h.get_by_label("Rand Index error");
    snapshot(&mut h, "reference_disagreement");

    // Off again, every face is drawn by its label.
    click(&mut h, "Show disagreement");
    let model = &h.state().scene.models[0].model;
    assert!((0..mesh.num_faces()).all(|f| !model.is_greyed(f)));
    let back: Vec<u32> = (model.labels().iter())
        .map(|l| l.expect("every face labelled"))
        .collect();
    assert_eq!(back, ours);

    // The scores follow the labels: the reference's own labels opened as the model's score 0.
    open_labels(&mut h, dir.path(), "truth-as-ours.seg", &truth);
    let app = h.state();
    let (scores, _) = app.correct.references[&id].scores.as_ref().unwrap();
    assert_eq!(scores.rand_index_error, 0.0);
    assert_eq!(scores.hamming_rm, 0.0);
    assert_eq!(scores.cut_discrepancy, 0.0);
}

/// The faces of model 0 whose centroids satisfy `wanted` and that the view shows at their
/// centroids, with where.
fn visible_faces(
    h: &Harness<'_, MeshsegApp>,
    wanted: impl Fn(glam::Vec3) -> bool,
) -> Vec<(FaceId, egui::Pos2)> {
    let app = h.state();
    let model = &app.scene.models[0].model;
    let mesh = model.mesh();
    (0..mesh.num_faces())
        .map(FaceId::new)
        .filter(|&f| wanted(mesh.face_centroid(f)))
        .filter_map(|f| {
            let p = app.viewport.project(model, mesh.face_centroid(f))?;
            (app.viewport.pick(&app.scene, p) == Some((0, f))).then_some((f, p))
        })
        .collect()
}

/// A primary-button drag from `from` to `to` in `steps` moves.
fn drag(h: &mut Harness<'_, MeshsegApp>, from: egui::Pos2, to: egui::Pos2, steps: usize) {
    let button = |pos, pressed| egui::Event::PointerButton {
        pos,
        button: egui::PointerButton::Primary,
        pressed,
        modifiers: egui::Modifiers::NONE,
    };
    h.hover_at(from);
    h.step();
    h.event(button(from, true));
    h.step();
    for k in 1..=steps {
        h.hover_at(from + (to - from) * (k as f32 / steps as f32));
        h.step();
    }
    h.event(button(to, false));
    settle(h);
}

#[test]
fn a_brush_stroke_paints_then_snaps_onto_the_crease_and_undoes_in_one_step() {
    let Some(mut h) = dumbbell_window() else {
        return;
    };
    let dir = Scratch::new("gui-brush");
    let truth = decompose::seg::read_seg(&asset("dumbbell.seg")).unwrap();
    open_labels(&mut h, dir.path(), "truth.seg", &truth);
    let before = h.state().scene.models[0].model.labels().to_vec();
    click(&mut h, "Correct");
    click(&mut h, "Brush");
    // The Inspector's panel takes its width from the hovered face: hover first, then read
    // the face positions.
    let bar = visible_faces(&h, |c| (-0.42..-0.36).contains(&c.x) && c.y.abs() < 0.05);
    let (_, start) = *bar
        .first()
        .expect("the bar near its left crease is in view");
    h.hover_at(start);
    for _ in 0..5 {
        h.step();
    }
    let bar = visible_faces(&h, |c| (-0.42..-0.36).contains(&c.x) && c.y.abs() < 0.05);
    let (_, start) = bar[0];
    let bulb = visible_faces(&h, |c| (-0.68..-0.62).contains(&c.x));
    let (_, end) = *bulb
        .iter()
        .min_by(|a, b| a.1.distance(start).total_cmp(&b.1.distance(start)))
        .expect("the left bulb near the crease is in view");

    // Without a snap the stroke leaves the bar's label on the bulb.
    h.state_mut().correct.snap = false;
    drag(&mut h, start, end, 12);
    let mesh = h.state().scene.models[0].model.mesh().clone();
    let painted = h.state().scene.models[0].model.labels().to_vec();
    let moved: Vec<usize> = (0..painted.len())
        .filter(|&f| painted[f] != before[f])
        .collect();
    assert!(
        !moved.is_empty(),
        "the stroke painted: {}",
        h.state().status
    );
    assert!(
        moved.iter().all(|&f| painted[f] == Some(1)),
        "into the bar's patch"
    );
    assert!(
        moved
            .iter()
            .any(|&f| mesh.face_centroid(FaceId::new(f)).x < -0.55),
        "some painted faces lie on the bulb, off the crease"
    );
    click(&mut h, "Undo");
    assert_eq!(h.state().scene.models[0].model.labels(), &before[..]);

    // With a snap of 8 rings the boundary goes back onto the crease.
    h.state_mut().correct.snap = true;
    h.state_mut().correct.snap_rings = 8;
    drag(&mut h, start, end, 12);
    let snapped = h.state().scene.models[0].model.labels().to_vec();
    for f in boundary_faces(&mesh, &snapped) {
        let x = mesh.face_centroid(f).x;
        assert!(
            (x.abs() - CREASE_X).abs() < 0.08,
            "after the snap a boundary face is at x = {x}"
        );
    }
    // One entry, the paint and its snap: one Undo takes both back, one Redo brings the
    // snapped labels.
    let history = &h.state().correct.history;
    let entries = history.len();
    let top = history.undo_name().unwrap_or_default().to_owned();
    assert!(
        top.starts_with("paint ") && top.contains("snapped"),
        "{top}"
    );
    click(&mut h, "Undo");
    assert_eq!(h.state().scene.models[0].model.labels(), &before[..]);
    assert_eq!(h.state().correct.history.len(), entries - 1);
    click(&mut h, "Redo");
    assert_eq!(h.state().scene.models[0].model.labels(), &snapped[..]);
}

#[test]
fn merge_and_the_seed_operations_undo_and_redo() {
    let Some(mut h) = dumbbell_window() else {
        return;
    };
    let dir = Scratch::new("gui-seed-undo");
    let truth = decompose::seg::read_seg(&asset("dumbbell.seg")).unwrap();
    open_labels(&mut h, dir.path(), "truth.seg", &truth);
    let labels = h.state().scene.models[0].model.labels().to_vec();
    let mesh = h.state().scene.models[0].model.mesh().clone();

    // Merge the two bulbs (patches 0 and 2) by clicking them.
    merge_the_bulbs(&mut h);
    let merged = h.state().scene.models[0].model.labels().to_vec();
    let expected: Vec<Option<u32>> = truth
        .iter()
        .map(|&l| Some(if l == 2 { 0 } else { l }))
        .collect();
    assert_eq!(merged, expected);
    click(&mut h, "Undo");
    assert_eq!(h.state().scene.models[0].model.labels(), &labels[..]);

    // Subdivide (s): four faces for one; undo brings the very mesh back.
    h.key_press(egui::Key::S);
    settle(&mut h);
    assert_eq!(
        h.state().scene.models[0].model.mesh().num_faces(),
        4 * mesh.num_faces()
    );
    h.key_press_modifiers(egui::Modifiers::COMMAND, egui::Key::Z);
    settle(&mut h);
    let model = &h.state().scene.models[0].model;
    assert!(std::sync::Arc::ptr_eq(model.mesh(), &mesh));
    assert_eq!(model.labels(), &labels[..]);

    // Cut (x): one model per patch; undo brings the whole back, redo the parts.
    h.key_press(egui::Key::X);
    settle(&mut h);
    assert_eq!(h.state().scene.models.len(), 3);
    h.key_press_modifiers(egui::Modifiers::COMMAND, egui::Key::Z);
    settle(&mut h);
    assert_eq!(h.state().scene.models.len(), 1);
    assert!(std::sync::Arc::ptr_eq(
        h.state().scene.models[0].model.mesh(),
        &mesh
    ));
    assert_eq!(h.state().scene.models[0].model.labels(), &labels[..]);
    h.key_press_modifiers(
        egui::Modifiers::COMMAND | egui::Modifiers::SHIFT,
        egui::Key::Z,
    );
    settle(&mut h);
    assert_eq!(h.state().scene.models.len(), 3);
    h.key_press_modifiers(egui::Modifiers::COMMAND, egui::Key::Z);
    settle(&mut h);

    // Three nudges along +x are one entry.
    let start = h.state().scene.models[0].model.transform;
    for _ in 0..3 {
        h.key_press(egui::Key::ArrowRight);
        h.step();
    }
    settle(&mut h);
    assert_ne!(h.state().scene.models[0].model.transform, start);
    h.key_press_modifiers(egui::Modifiers::COMMAND, egui::Key::Z);
    settle(&mut h);
    assert_eq!(h.state().scene.models[0].model.transform, start);
    assert_eq!(h.state().scene.models[0].model.labels(), &labels[..]);
}

/// Merges the dumbbell's two bulbs by a click on each in the Correct panel; returns the
/// faces clicked.
fn merge_the_bulbs(h: &mut Harness<'_, MeshsegApp>) -> (FaceId, FaceId) {
    click(h, "Correct");
    click(h, "Merge");
    let left = visible_face(h, |c| c.x < -1.2);
    let right = visible_face(h, |c| c.x > 1.2);
    click_face(h, left);
    click_face(h, right);
    click(h, "Merge selected");
    (left, right)
}

/// The hierarchy's header says when the view shows other patches than its leaves: after a
/// merge by hand, and no longer once it is undone.
#[test]
fn the_hierarchy_header_counts_the_patches_on_view_after_a_correction() {
    let Some(mut h) = dumbbell_window() else {
        return;
    };
    click(&mut h, "Auto");
    let segments = h.state().scene.models[0]
        .state
        .decomposition
        .as_ref()
        .expect("decomposed")
        .segments;
    assert!(segments >= 3, "the dumbbell's bulbs and neck: {segments}");
    let header = format!("Hierarchy: {segments} segments");
    h.get_by_label(&header);

    let (left, right) = merge_the_bulbs(&mut h);
    let labels = h.state().scene.models[0].model.labels();
    assert_eq!(
        labels[left.idx()],
        labels[right.idx()],
        "the bulbs are one patch"
    );
    h.get_by_label(&format!(
        "Hierarchy: {segments} segments, {} on view",
        segments - 1
    ));
    assert!(h.query_by_label(&header).is_none());

    click(&mut h, "Undo");
    h.get_by_label(&header);
}
