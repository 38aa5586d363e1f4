//! A finished job's result applied to the app's state: one function per kind of
//! [`Outcome`].
//!
//! Contracts: a result is applied only while the model it is for is still in the scene and
//! still holds the very mesh the job read ([`MeshsegApp::still_there`]); otherwise it is
//! dropped with a message, so it never lands on a model cut, replaced or removed meanwhile.
//! A failed result leaves the scene as it was. Every change of a model's labels or mesh is
//! one history entry, so Undo takes it back: labels as labels, a new mesh or a cut as the
//! old records whole.

use std::sync::Arc;

use decompose::{Interactive, Params, Segmentation as Decomposition};
use halfedge::cut::Part;
use halfedge::{FaceId, Mesh};

use super::animation::Animation;
use super::model::{AutoTree, Recut};
use super::operations::FINEST;
use super::worker::{LoadedFile, Outcome, Poll, Target};
use super::{MeshsegApp, ModelRecord, ModelState, file_browser, history, thousands};
use crate::render::{Model, OrbitCamera, PatchColours};
use crate::words::count;

impl MeshsegApp {
    /// Takes the job's result once it finished, and applies it (or shows its error).
    pub(super) fn poll_job(&mut self, ctx: &egui::Context) {
        let Some(job) = &self.job else {
            return;
        };
        let Poll::Done(result) = job.poll() else {
            return;
        };
        let name = job.name.clone();
        let elapsed = job.elapsed();
        self.job = None;
        self.hide_disagreement();
        self.last_op = Some((name.clone(), elapsed));
        self.screenshot_job_done(&name, elapsed);
        match result {
            Ok(outcome) => {
                self.status = format!("{name}: done in {:.2} s", elapsed.as_secs_f64());
                if let Err(e) = self.apply(ctx, outcome) {
                    self.fail(e);
                }
            }
            Err(e) => self.fail(format!("{name}: {e}")),
        }
    }

    /// Gives model `i` a new mesh (subdivided or filled) with `labels` and `representatives`
    /// carried over. The session's distances and the tree index the old faces, so they go;
    /// so do the file's polygons, which no longer describe the mesh.
    ///
    /// The new mesh goes into a new record of the same id, and the old record into the
    /// history, whole, so that Undo brings back the old mesh with its session and tree.
    fn replace_mesh(
        &mut self,
        i: usize,
        name: &str,
        mesh: Box<Mesh>,
        labels: Vec<Option<u32>>,
        representatives: Vec<FaceId>,
    ) -> Result<(), String> {
        let old = &self.scene.models[i];
        let mut model = old.model.clone();
        model.highlighted_loop = None;
        model.set_mesh(Arc::from(mesh));
        model.set_labels(labels).map_err(|e| e.to_string())?;
        model.representatives = representatives;
        let state = ModelState {
            trs: old.state.trs,
            ..ModelState::default()
        };
        let record = ModelRecord::derived(old.id, model, state, old.export_name.clone());
        let id = record.id;
        let old = std::mem::replace(&mut self.scene.models[i], record);
        let change = history::Change::Records {
            records: vec![old],
            now: vec![id],
        };
        self.correct.history.push(name, change);
        self.inspected = None;
        Ok(())
    }

    /// Where in the scene the model a result is for is, if it is still there and still
    /// holds the mesh the job read.
    pub(super) fn still_there(&self, target: &Target) -> Result<usize, String> {
        match self.index_of(target.id) {
            Some(i) if Arc::ptr_eq(self.scene.models[i].model.mesh(), &target.mesh) => Ok(i),
            _ => Err("the model changed while the operation ran; its result was dropped".into()),
        }
    }

    /// Applies a finished job's result: one function per kind of outcome.
    fn apply(&mut self, ctx: &egui::Context, outcome: Outcome) -> Result<(), String> {
        match outcome {
            Outcome::Loaded(file) => {
                self.apply_loaded(ctx, *file);
                Ok(())
            }
            Outcome::Session { target, session } => self.apply_session(&target, session),
            Outcome::Auto {
                target,
                decomposition,
                params,
            } => self.apply_auto(&target, decomposition, params),
            Outcome::Remeshed {
                target,
                mesh,
                children_per_face,
            } => self.apply_remeshed(&target, mesh, children_per_face),
            Outcome::Filled { target, mesh } => self.apply_filled(&target, mesh),
            Outcome::Wrote(what) => {
                self.status = what;
                Ok(())
            }
            Outcome::Parts { target, parts } => self.apply_parts(&target, parts),
            Outcome::Corrected(corrected) => self.apply_corrected(*corrected),
        }
    }

    /// A file was read: it replaces the scene, and the keyframes go with the old models.
    fn apply_loaded(&mut self, ctx: &egui::Context, file: LoadedFile) {
        let LoadedFile {
            path,
            soup,
            mesh,
            repairs,
            texture,
            texture_error,
        } = file;
        let name = path.file_name().map_or_else(
            || path.display().to_string(),
            |n| n.to_string_lossy().into(),
        );
        let export_name = path
            .file_stem()
            .map_or_else(|| "model".to_string(), |s| s.to_string_lossy().into());
        let mut model = Model::new(name, Arc::new(mesh));
        model.set_texture(texture.map(Arc::new));
        let id = self.model_ids.issue();
        let record = ModelRecord::from_file(id, model, Arc::new(soup), export_name);
        self.scene.models = vec![record];
        self.scene.selected = Some(0);
        self.animation = Animation::default();
        self.correct.new_scene();
        self.inspected = None;
        // A new mesh is seen from where the first was, not turned as the last one was left.
        self.viewport.camera = OrbitCamera::default();
        self.viewport.fit(&self.scene);
        // Recent paths are absolute and without `..`, so one file is listed once.
        let path = std::fs::canonicalize(&path).unwrap_or_else(|_| file_browser::normalised(&path));
        self.recent.retain(|p| p != &path);
        self.recent.insert(0, path);
        self.recent.truncate(10);
        if !repairs.is_empty() {
            self.status = format!("{} (repaired: {repairs})", self.status);
        }
        if let Some(e) = texture_error {
            self.error = Some(e);
        }
        self.screenshot_loaded(ctx);
    }

    /// A step of the interactive decomposition ran: its labels and representatives show.
    fn apply_session(&mut self, target: &Target, session: Box<Interactive>) -> Result<(), String> {
        let i = self.still_there(target)?;
        let record = &mut self.scene.models[i];
        let (before, reps_before) = (
            record.model.labels().to_vec(),
            record.model.representatives.clone(),
        );
        record
            .model
            .set_labels(session.labels().into_vec())
            .map_err(|e| e.to_string())?;
        record.model.representatives = session
            .representatives()
            .iter()
            .map(|&f| FaceId::new(f as usize))
            .collect();
        self.last_path = Some(session.path().words().into());
        self.status = format!(
            "{} — k = {}, {} fuzzy faces",
            self.status,
            session.k(),
            session.fuzzy_count()
        );
        let step = format!("decomposition step (k = {})", session.k());
        record.state.session = Some(session);
        record.state.decomposition = None;
        let record = &self.scene.models[i];
        (self.correct.history).record_labels(step, record, &before, reps_before)
    }

    /// The automatic decomposition finished: its leaves show as patches.
    fn apply_auto(
        &mut self,
        target: &Target,
        decomposition: Box<Decomposition>,
        params: Params,
    ) -> Result<(), String> {
        let i = self.still_there(target)?;
        // The tree is shown cut at the slider's detail (which moved while a finer tree was
        // made), and kept for the slider to cut again.
        let tree = AutoTree {
            tree: decomposition,
            params,
        };
        let (shown, tree) = match tree.cut(&self.params) {
            Recut::Cut(cut) => (cut, Some(tree)),
            // The slider moved finer still: shown as made, kept to be cut when it comes back.
            Recut::Finer => (tree.tree.clone(), Some(tree)),
            // A segment count or the proxy path: it can never be cut, so no copy is kept
            // (on the proxy path a copy of a big mesh's tree would double its memory).
            Recut::Cannot => (tree.tree, None),
        };
        self.show_decomposition(i, shown, "automatic decomposition", false)?;
        let d = self.scene.models[i].state.decomposition.as_deref();
        if let Some(proxy) = d.and_then(|d| d.report.proxy.as_ref()) {
            self.status = format!(
                "{} — through a proxy of {} faces (of {})",
                self.status,
                thousands(proxy.proxy_faces),
                thousands(proxy.mesh_faces)
            );
        }
        self.scene.models[i].state.auto_tree = tree;
        self.screenshot_decomposed();
        Ok(())
    }

    /// The detail slider moved: the selected model's automatic tree is cut again at the
    /// new detail in this frame; a detail finer than the tree was made at makes it again at
    /// the finest (once); the status says when it cannot be cut (press Auto).
    pub(super) fn recut(&mut self, ctx: &egui::Context) {
        let Some(i) = self.scene.selected.filter(|&i| i < self.scene.models.len()) else {
            return;
        };
        let state = &self.scene.models[i].state;
        if state.decomposition.is_none() {
            return;
        }
        let Some(tree) = state.auto_tree.as_ref() else {
            return self.status = cannot_recut(self.params.detail);
        };
        match tree.cut(&self.params) {
            Recut::Cut(cut) => {
                self.status = format!("Detail {}", self.params.detail);
                if let Err(e) = self.show_decomposition(i, cut, "detail", true) {
                    self.status = e;
                }
            }
            Recut::Finer if self.busy() => {}
            Recut::Finer => self.auto_at(ctx, FINEST),
            Recut::Cannot => self.status = cannot_recut(self.params.detail),
        }
    }

    /// Shows `decomposition`'s leaves as the patches of model `i`, its tree in the panel,
    /// and records the change as `name` (`join`: into the last change of that name, as a
    /// slider's drag is one change).
    fn show_decomposition(
        &mut self,
        i: usize,
        decomposition: Box<Decomposition>,
        name: &str,
        join: bool,
    ) -> Result<(), String> {
        let labels = decomposition.labels.iter().map(|&l| Some(l)).collect();
        let record = &mut self.scene.models[i];
        let (before, reps_before) = (
            record.model.labels().to_vec(),
            record.model.representatives.clone(),
        );
        record.model.set_labels(labels).map_err(|e| e.to_string())?;
        // Each leaf's representative is the one its parent's split chose for it.
        record.model.representatives = decomposition
            .leaves()
            .iter()
            .filter_map(|&leaf| {
                let split = decomposition[decomposition[leaf].parent?].split()?;
                let slot = split.children.iter().position(|&c| c == leaf)?;
                split
                    .representatives
                    .get(slot)
                    .map(|&f| FaceId::new(f as usize))
            })
            .collect();
        self.last_path = decomposition.report.root_path.map(|p| p.words().into());
        self.status = format!(
            "{} — {}, depth {}",
            self.status,
            count(decomposition.segments, "segment"),
            decomposition.depth()
        );
        let state = &mut record.state;
        state.depth = decomposition.depth();
        state.node = None;
        state.session = None;
        state.decomposition = Some(decomposition);
        let record = &self.scene.models[i];
        let history = &mut self.correct.history;
        if join {
            history.record_labels_joined(name, record, &before, reps_before)
        } else {
            history.record_labels(name, record, &before, reps_before)
        }
    }

    /// A subdivision finished: each new face takes its parent's label.
    fn apply_remeshed(
        &mut self,
        target: &Target,
        mesh: Box<Mesh>,
        children_per_face: usize,
    ) -> Result<(), String> {
        let i = self.still_there(target)?;
        let model = &self.scene.models[i].model;
        let old = model.labels().to_vec();
        let reps: Vec<FaceId> = model
            .representatives
            .iter()
            // The middle child (last of the four) sits where the parent's centroid was.
            .map(|f| FaceId::new(f.idx() * children_per_face + children_per_face - 1))
            .collect();
        let labels = (0..mesh.num_faces())
            .map(|f| old.get(f / children_per_face).copied().flatten())
            .collect();
        self.replace_mesh(i, "subdivide", mesh, labels, reps)
    }

    /// A hole was filled: the old faces keep their patch and ids, the new ones take the
    /// patch of their neighbours ([`take_neighbours_patch`]), so they do not count as fuzzy.
    fn apply_filled(&mut self, target: &Target, mesh: Box<Mesh>) -> Result<(), String> {
        let i = self.still_there(target)?;
        let model = &self.scene.models[i].model;
        let old = model.labels().len();
        let mut labels = model.labels().to_vec();
        labels.resize(mesh.num_faces(), None);
        take_neighbours_patch(&mesh, &mut labels, old);
        let reps = model.representatives.clone();
        self.replace_mesh(i, "fill a hole", mesh, labels, reps)
    }

    /// A cut finished: the model's record is replaced by one record per part, in its place,
    /// each part keeping the whole's transform, texture and keyframes.
    fn apply_parts(&mut self, target: &Target, parts: Vec<Part>) -> Result<(), String> {
        let i = self.still_there(target)?;
        let whole = self.scene.models.remove(i);
        let n = parts.len();
        let records: Vec<ModelRecord> = parts
            .into_iter()
            .map(|part| {
                let faces = part.mesh.num_faces();
                let mut model = Model::new(
                    format!("{} part {}", whole.model.name, part.label),
                    Arc::new(part.mesh),
                );
                model.transform = whole.model.transform;
                model.set_texture(whole.model.texture().cloned());
                // One label per face of the part: set_labels cannot fail here.
                let _ = model.set_labels(vec![Some(part.label); faces]);
                // The part keeps the colour its patch had.
                let slot = whole.model.patch_colours().slot(part.label);
                model.set_patch_colours(PatchColours::from_pairs(slot.map(|s| (part.label, s))));
                model.representatives = whole
                    .model
                    .representatives
                    .get(part.label as usize)
                    .and_then(|rep| part.face_map.iter().position(|f| f == rep))
                    .map(FaceId::new)
                    .into_iter()
                    .collect();
                let state = ModelState {
                    trs: whole.state.trs,
                    ..ModelState::default()
                };
                let export_name = format!("{}.part{}", whole.export_name, part.label);
                ModelRecord::derived(self.model_ids.issue(), model, state, export_name)
            })
            .collect();
        for key in &mut self.animation.keyframes {
            if let Some(t) = key.transforms.remove(&whole.id) {
                key.transforms.extend(records.iter().map(|r| (r.id, t)));
            }
        }
        let ids = records.iter().map(|r| r.id).collect();
        self.scene.models.splice(i..i, records);
        let change = history::Change::Records {
            records: vec![whole],
            now: ids,
        };
        self.correct.history.push("cut", change);
        self.scene.selected = Some(i);
        self.inspected = None;
        self.viewport.fit(&self.scene);
        self.status = format!("{} — {}", self.status, count(n, "part"));
        Ok(())
    }
}

/// Gives each face from `first` on without a label the label most of its labelled
/// edge-neighbours have (ties: the lowest), over and over, so that faces reached only through
/// other new faces are labelled too. Faces with no labelled face in reach stay `None`.
fn take_neighbours_patch(mesh: &Mesh, labels: &mut [Option<u32>], first: usize) {
    loop {
        let mut changed = false;
        for f in first..labels.len().min(mesh.num_faces()) {
            if labels[f].is_some() {
                continue;
            }
            let mut around: Vec<u32> = mesh
                .face_halfedges(FaceId::new(f))
                .into_iter()
                .filter_map(|h| mesh.opposite(h))
                .filter_map(|o| labels[mesh.face(o).idx()])
                .collect();
            around.sort_unstable();
            let best = around
                .chunk_by(|a, b| a == b)
                .max_by_key(|run| (run.len(), std::cmp::Reverse(run[0])))
                .map(|run| run[0]);
            if best.is_some() {
                labels[f] = best;
                changed = true;
            }
        }
        if !changed {
            return;
        }
    }
}

/// The status when the tree shown cannot be cut at `detail`.
fn cannot_recut(detail: decompose::Detail) -> String {
    format!(
        "Detail {detail}: press Auto to decompose again (this tree was made with a segment \
         count, through a proxy, or with other parameters)"
    )
}
