//! What a [`Command`] does: the panels' and the view's requests and the shortcuts'
//! [`Action`]s, run after the frame's UI when nothing is borrowed.
//!
//! A command that takes longer than a frame starts a job ([`super::operations`]); the rest
//! happen here at once: display toggles, the selected model's transform (a nudge, a reset),
//! the holes, the tree shown at a depth or a node, keyframes and the player. Each change of
//! labels or of a transform is one history entry. Every command but a Correct tool's ends
//! the disagreement view first, since it may change what the view compares.

use std::path::PathBuf;

use glam::{Quat, Vec3};
use halfedge::Mesh;

use super::animation::{Keyframe, Trs};
use super::dialogs::DialogPurpose;
use super::history::History;
use super::operations::Step;
use super::shortcuts::Action;
use super::{Export, MeshsegApp, ModelRecord, TransformMode, edit};
use crate::words::count;

/// Something the panels ask for; run after the frame's UI, when nothing is borrowed.
#[derive(Clone, Debug)]
pub enum Command {
    /// A shortcut's action.
    Act(Action),
    /// Open this file.
    Open(PathBuf),
    /// The full hierarchical decomposition of the selected model.
    Auto,
    /// The detail changed: cut the selected model's automatic tree again at it.
    Recut,
    /// Show the tree cut at this depth.
    ShowDepth(usize),
    /// Show one node of the tree.
    ShowNode(usize),
    /// Stop the running job.
    Cancel,
    /// Previous hole.
    PreviousHole,
    /// Reset the selected model's transform.
    ResetTransform,
    /// Delete a keyframe.
    DeleteKeyframe(usize),
    /// Ask (with a file dialog) where to export the selected model's patches.
    AskExport(Export),
    /// Export the selected model's patches to this file (a folder for [`Export::Parts`]).
    Export(Export, PathBuf),
    /// Save a PNG of the window.
    SaveScreenshot,
    /// Save a PNG of the 3D view alone, at [`MeshsegApp::view_size`].
    SaveView,
    /// A Correct tool's request.
    Edit(edit::EditCommand),
}

impl MeshsegApp {
    /// Does what `command` asks.
    pub(super) fn run(&mut self, ctx: &egui::Context, command: Command) {
        if !matches!(command, Command::Edit(_)) {
            self.hide_disagreement();
        }
        match command {
            Command::Edit(c) => self.run_edit(ctx, c),
            Command::Act(action) => self.act(ctx, action),
            Command::Open(path) => self.open(ctx, path),
            Command::Auto => self.auto(ctx),
            Command::Recut => self.recut(ctx),
            Command::ShowDepth(d) => self.show_depth(d),
            Command::ShowNode(n) => self.show_node(n),
            Command::Cancel => self.cancel_job(),
            Command::PreviousHole => self.next_hole(-1),
            Command::ResetTransform => self.reset_transform(),
            Command::DeleteKeyframe(k) => self.delete_keyframe(k),
            Command::AskExport(kind) => self.ask_path(ctx, DialogPurpose::Export(kind)),
            Command::Export(kind, path) => self.export(ctx, kind, path),
            Command::SaveScreenshot => self.ask_path(ctx, DialogPurpose::Screenshot),
            Command::SaveView => self.ask_path(ctx, DialogPurpose::ViewPicture),
        }
    }

    /// Does what a shortcut's `action` asks.
    fn act(&mut self, ctx: &egui::Context, action: Action) {
        let o = &mut self.scene.options;
        match action {
            Action::ToggleFaces => o.faces = !o.faces,
            Action::ToggleEdges => o.edges = !o.edges,
            Action::ToggleVertices => o.vertices = !o.vertices,
            Action::ToggleDualGraph => o.dual_graph = !o.dual_graph,
            Action::ToggleNormals => o.normals = !o.normals,
            Action::ToggleTexture => o.texture = !o.texture,
            Action::ToggleInverted => o.inverted = !o.inverted,
            Action::ToggleBoundaries => o.boundaries = !o.boundaries,
            Action::ToggleThickness => o.thickness = !o.thickness,
            Action::FrameAll => self.viewport.fit(&self.scene),
            Action::Decompose => self.decompose(ctx),
            Action::Partition => self.step(ctx, Step::Partition),
            Action::IncrementK => self.step(ctx, Step::IncrementK),
            Action::Recluster => self.step(ctx, Step::Recluster),
            Action::Cut => self.cut(ctx),
            Action::SelectNext => {
                let n = self.scene.models.len();
                if n > 0 {
                    self.scene.selected = Some(self.scene.selected.map_or(0, |s| (s + 1) % n));
                }
            }
            Action::Subdivide => self.subdivide(ctx),
            Action::NextTransformMode => self.next_transform_mode(),
            Action::Nudge(axis, sign) => self.nudge(axis, sign as f32),
            Action::NextHole => self.next_hole(1),
            Action::FillHole => self.fill_hole(ctx),
            Action::AddKeyframe => self.add_keyframe(),
            Action::ToggleAnimation => self.toggle_animation(),
            Action::Open => self.ask_path(ctx, DialogPurpose::Open),
            Action::Help => self.show_help = !self.show_help,
            Action::Undo => self.run_edit(ctx, edit::EditCommand::Undo),
            Action::Redo => self.run_edit(ctx, edit::EditCommand::Redo),
        }
    }

    /// Gives the selected model its identity transform back.
    fn reset_transform(&mut self) {
        if let Some(record) = self.scene.selected_mut() {
            let before = record.state.trs;
            record.state.trs = Trs::default();
            record.model.transform = Trs::default().matrix();
            let id = record.id;
            (self.correct.history).record_transform("reset transform", id, before, Trs::default());
        }
    }

    /// The arrow keys' next transform: move, scale, rotate, move.
    fn next_transform_mode(&mut self) {
        self.mode = match self.mode {
            TransformMode::Translate => TransformMode::Scale,
            TransformMode::Scale => TransformMode::Rotate,
            TransformMode::Rotate => TransformMode::Translate,
        };
        self.status = format!(
            "Transform mode: {}",
            match self.mode {
                TransformMode::Translate => "move",
                TransformMode::Scale => "scale",
                TransformMode::Rotate => "rotate",
            }
        );
    }

    /// A keyframe of every model's transform as it is now.
    fn add_keyframe(&mut self) {
        self.animation.keyframes.push(Keyframe {
            transforms: (self.scene.models.iter())
                .map(|r| (r.id, r.model.transform))
                .collect(),
        });
        self.status = format!("Keyframe {} added", self.animation.keyframes.len());
    }

    /// Deletes keyframe `k`; the player stops when fewer than two are left.
    fn delete_keyframe(&mut self, k: usize) {
        if k < self.animation.keyframes.len() {
            self.animation.keyframes.remove(k);
            if !self.animation.can_play() {
                self.animation.playing = false;
            }
        }
    }

    /// Plays the keyframes from the start (or where they were left), or stops them.
    fn toggle_animation(&mut self) {
        if self.animation.playing {
            self.animation.playing = false;
            self.sync_trs_from_models();
        } else if self.animation.can_play() {
            self.animation.playing = true;
            if self.animation.time >= self.animation.duration() {
                self.animation.time = 0.0;
            }
        } else {
            self.status = "Add two keyframes first (/)".into();
        }
    }

    /// Shows the selected model's tree cut at `depth`.
    fn show_depth(&mut self, depth: usize) {
        let Some(record) = self.scene.selected_mut() else {
            return;
        };
        let Some(d) = &record.state.decomposition else {
            return;
        };
        let labels = d.labels_at_depth(depth).into_iter().map(Some).collect();
        record.state.depth = depth;
        record.state.node = None;
        let name = format!("show depth {depth}");
        show_tree_labels(&mut self.correct.history, record, labels, name);
    }

    /// Shows node `n` alone: its children as patches (itself as one when a leaf), every
    /// other face grey.
    fn show_node(&mut self, n: usize) {
        let Some(record) = self.scene.selected_mut() else {
            return;
        };
        let Some(d) = &record.state.decomposition else {
            return;
        };
        let Some(node) = d.nodes.get(n) else {
            return;
        };
        let mut labels = vec![None; record.model.mesh().num_faces()];
        if node.is_leaf() {
            for &f in &node.faces {
                labels[f as usize] = Some(0);
            }
        } else {
            for (c, &child) in node.children().iter().enumerate() {
                for &f in &d[child].faces {
                    labels[f as usize] = Some(c as u32);
                }
            }
        }
        record.state.node = Some(n);
        let name = format!("show node {n}");
        show_tree_labels(&mut self.correct.history, record, labels, name);
    }

    /// Moves, scales or turns (as [`MeshsegApp::mode`] says) the selected model a step along
    /// `axis`, `sign` saying which way.
    fn nudge(&mut self, axis: usize, sign: f32) {
        if self.animation.playing {
            return self.status = "Stop the animation to transform (.)".into();
        }
        let Some(i) = self.scene.selected.filter(|&i| i < self.scene.models.len()) else {
            return;
        };
        let radius = self
            .scene
            .bounding_box()
            .map_or(1.0, |(lo, hi)| 0.5 * (hi - lo).length())
            .max(1e-6);
        let mut unit = Vec3::ZERO;
        unit[axis] = 1.0;
        let record = &mut self.scene.models[i];
        let before = record.state.trs;
        // Rotation and scale keep the model's own centre where it is.
        let local_centre = mesh_centre(record.model.mesh());
        let trs = &mut record.state.trs;
        let centre = trs.matrix().transform_point3(local_centre);
        match self.mode {
            TransformMode::Translate => trs.translation += unit * sign * 0.02 * radius,
            TransformMode::Scale => {
                trs.scale[axis] *= 1.05f32.powf(sign);
                trs.translation = centre - trs.rotation * (trs.scale * local_centre);
            }
            TransformMode::Rotate => {
                let turn = Quat::from_axis_angle(unit, sign * 5f32.to_radians());
                trs.rotation = (turn * trs.rotation).normalize();
                trs.translation = centre + turn * (trs.translation - centre);
            }
        }
        record.model.transform = trs.matrix();
        let (id, after) = (record.id, record.state.trs);
        let name = format!("{:?}", self.mode).to_lowercase();
        self.correct
            .history
            .record_transform(&name, id, before, after);
    }

    /// After the player moved the models, the editable parts follow their matrices.
    pub(super) fn sync_trs_from_models(&mut self) {
        for record in &mut self.scene.models {
            record.state.trs = Trs::from_matrix(record.model.transform);
        }
    }

    /// Highlights the selected model's boundary loop `step` after the one highlighted (the
    /// first or last when none is) and turns the camera to it.
    fn next_hole(&mut self, step: isize) {
        let Some(record) = self.scene.selected_mut() else {
            return;
        };
        let loops = record.model.mesh().boundary_loops();
        if loops.is_empty() {
            record.model.highlighted_loop = None;
            record.state.hole = None;
            return self.status = "No holes".into();
        }
        let n = loops.len() as isize;
        let next = match record.state.hole {
            Some(h) => (h as isize + step).rem_euclid(n),
            None if step < 0 => n - 1,
            None => 0,
        } as usize;
        self.status = format!(
            "Hole {} of {n} ({})",
            next + 1,
            count(loops[next].len(), "edge")
        );
        record.state.hole = Some(next);
        // The camera turns to the hole, seen from the side its faces face.
        let (mesh, m) = (record.model.mesh(), record.model.transform);
        let hole = &loops[next];
        let points: Vec<Vec3> = (hole.iter())
            .map(|&h| m.transform_point3(mesh.positions()[mesh.origin(h).idx()]))
            .collect();
        let centre = points.iter().sum::<Vec3>() / points.len() as f32;
        let normal: Vec3 = hole.iter().map(|&h| mesh.face_normal(mesh.face(h))).sum();
        let normal = m.inverse().transpose().transform_vector3(normal);
        let radius = points
            .iter()
            .map(|p| p.distance(centre))
            .fold(0.0, f32::max);
        self.viewport.look_at(centre, normal, radius);
        record.model.highlighted_loop = loops.into_iter().nth(next);
    }
}

/// Gives `record` `labels`, a view of its tree (a depth, a node), as one history entry named
/// `name`. Errors are let go: the labels are one per face, from the record's own tree, so
/// `set_labels` takes them.
fn show_tree_labels(
    history: &mut History,
    record: &mut ModelRecord,
    labels: Vec<Option<u32>>,
    name: String,
) {
    let before = record.model.labels().to_vec();
    let _ = record.model.set_labels(labels);
    let reps = record.model.representatives.clone();
    let _ = history.record_labels(name, record, &before, reps);
}

/// The centre of `mesh`'s bounding box, in its own coordinates (the origin when empty).
fn mesh_centre(mesh: &Mesh) -> Vec3 {
    let (lo, hi) = mesh.bounding_box();
    0.5 * (lo + hi)
}
