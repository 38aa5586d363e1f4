//! One record per model in the window: a stable [`ModelId`], the renderer's [`Model`] (mesh,
//! labels, transform, texture; the renderer keeps its GPU state under the model's own key),
//! the GUI's [`ModelState`], the name its exports take, and the input polygons its mesh was
//! built from.
//!
//! Its thickness, once measured for Display ▸ Thickness, stays with the record
//! ([`super::thickness`]).
//!
//! A model whose mesh is big gets a level of detail ([`crate::render::Lod`]), simplified on
//! a thread of its own whenever the mesh changes ([`ModelRecord::update_lod`]): the full
//! mesh is drawn until it is ready, and a failed simplification only means no LOD.
//!
//! Jobs and keyframes refer to a model by its id, never by its position in the scene, so a
//! cut that replaces one record by several, or a model removed meanwhile, cannot send a
//! result or a transform to the wrong model.

use std::sync::Arc;
use std::sync::mpsc::{Receiver, TryRecvError};

use decompose::{Interactive, Segmentation as Decomposition};
use halfedge::{Mesh, PolygonSoup};

use super::animation::Trs;
use crate::export::Polygons;
use crate::render::{Lod, LodPolicy, Model};

/// A model's identity for as long as the window runs: never reused, unchanged when the model
/// moves in the scene's list.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct ModelId(u64);

/// Hands out [`ModelId`]s, each once.
#[derive(Debug, Default)]
pub struct ModelIds {
    next: u64,
}

impl ModelIds {
    /// A new id.
    pub fn issue(&mut self) -> ModelId {
        self.next += 1;
        ModelId(self.next)
    }
}

/// Per-model GUI state beside the renderer's [`Model`].
#[derive(Default)]
pub struct ModelState {
    /// The model's transform as parts.
    pub trs: Trs,
    /// The step-by-step decomposition in progress.
    pub session: Option<Box<Interactive>>,
    /// The last automatic decomposition, as shown: cut at the detail of the slider.
    pub decomposition: Option<Box<Decomposition>>,
    /// The tree it was cut from and its parameters: moving the slider coarser cuts it
    /// again ([`Decomposition::recut`]) without a new decomposition; moving it finer than
    /// the tree was made at makes the tree once more at the finest detail, after which
    /// every move is a cut. `None` before Auto, and for a tree that can never be cut (made
    /// for a segment count or through a proxy).
    pub auto_tree: Option<AutoTree>,
    /// Depth of the tree shown (automatic decomposition).
    pub depth: usize,
    /// A node of the tree shown alone (its children as patches, the rest grey).
    pub node: Option<usize>,
    /// Index of the highlighted boundary loop.
    pub hole: Option<usize>,
}

/// An automatic tree with the parameters it was made with.
pub struct AutoTree {
    /// The tree.
    pub tree: Box<Decomposition>,
    /// Its parameters.
    pub params: decompose::Params,
}

/// What the tree of an [`AutoTree`] gives at the window's parameters.
pub enum Recut {
    /// The tree cut at their detail.
    Cut(Box<Decomposition>),
    /// Their detail is finer than the tree was made at: a finer tree is needed.
    Finer,
    /// It cannot be cut: other parameters, a segment count, or the proxy path.
    Cannot,
}

impl AutoTree {
    /// The tree at `params`: cut at their detail when they differ from the tree's in the
    /// detail alone.
    pub fn cut(&self, params: &decompose::Params) -> Recut {
        let same = decompose::Params {
            detail: self.params.detail,
            ..params.clone()
        };
        if same != self.params {
            return Recut::Cannot;
        }
        match self.tree.recut(params, params.detail) {
            Some(cut) => Recut::Cut(Box::new(cut)),
            None if params.target_segments.is_none() && self.tree.report.proxy.is_none() => {
                Recut::Finer
            }
            None => Recut::Cannot,
        }
    }
}

/// The polygons of a file and the mesh built from them.
struct InputPolygons {
    soup: Arc<PolygonSoup>,
    mesh: Arc<Mesh>,
}

/// A level of detail being simplified, for the mesh of one revision.
struct LodJob {
    revision: u64,
    result: Receiver<Option<Lod>>,
}

/// Everything the window keeps of one model.
pub struct ModelRecord {
    /// Its identity.
    pub id: ModelId,
    /// What the renderer draws.
    pub model: Model,
    /// The GUI's state of it.
    pub state: ModelState,
    /// `NAME` of its exported files (see [`crate::export`]): the file's stem for a model
    /// read from a file, `NAME.partK` for the part of label `K` cut from it.
    pub export_name: String,
    /// Its thickness, measured for Display ▸ Thickness ([`super::thickness`]); it says
    /// itself which shape of the model it is of.
    pub thickness: Option<super::thickness::Measured>,
    input: Option<InputPolygons>,
    lod_job: Option<LodJob>,
    /// The mesh revision a LOD was last asked for (or found not needed) for.
    lod_revision: u64,
}

impl ModelRecord {
    /// A model read from a file whose polygons are `soup` (`model`'s mesh built from them).
    pub fn from_file(
        id: ModelId,
        model: Model,
        soup: Arc<PolygonSoup>,
        export_name: String,
    ) -> Self {
        let input = Some(InputPolygons {
            soup,
            mesh: model.mesh().clone(),
        });
        Self {
            id,
            model,
            state: ModelState::default(),
            export_name,
            thickness: None,
            input,
            lod_job: None,
            lod_revision: 0,
        }
    }

    /// A model made by an operation (a cut), which no file's polygons describe.
    pub fn derived(id: ModelId, model: Model, state: ModelState, export_name: String) -> Self {
        Self {
            id,
            model,
            state,
            export_name,
            thickness: None,
            input: None,
            lod_job: None,
            lod_revision: 0,
        }
    }

    /// The polygons an export of this model labels: the file's while the model's mesh is
    /// the very one built from it; once an operation replaced the mesh (a subdivision, a
    /// hole fill), the mesh's own triangles, since the file's polygons no longer describe it.
    pub fn export_polygons(&self) -> Polygons<'_> {
        match &self.input {
            Some(input) if Arc::ptr_eq(&input.mesh, self.model.mesh()) => {
                Polygons::Input(&input.soup)
            }
            _ => Polygons::Triangles,
        }
    }

    /// The file's polygons, as [`ModelRecord::export_polygons`] gives them, to hand to a job.
    pub fn input_soup(&self) -> Option<Arc<PolygonSoup>> {
        match self.export_polygons() {
            Polygons::Input(_) => self.input.as_ref().map(|i| i.soup.clone()),
            Polygons::Triangles => None,
        }
    }

    /// Gives the model a new mesh made from its old one; the file's polygons no longer
    /// describe it, so they are let go.
    pub fn set_mesh(&mut self, mesh: Arc<Mesh>) {
        self.model.set_mesh(mesh);
        self.input = None;
    }
}

impl ModelRecord {
    /// Keeps the model's level of detail in step with its mesh: takes a finished one (if it
    /// was built from the current mesh), and starts simplifying on a thread of its own
    /// when the mesh changed and `policy` wants a LOD for it. `wake` is asked to repaint
    /// when the LOD is ready. Labels do not matter: the renderer colours the LOD afresh.
    /// Returns whether a LOD is being built.
    pub fn update_lod(&mut self, policy: &LodPolicy, wake: &egui::Context) -> bool {
        let revision = self.model.mesh_revision();
        if let Some(job) = &self.lod_job {
            match job.result.try_recv() {
                Ok(lod) => {
                    if job.revision == revision
                        && let Some(lod) = lod
                    {
                        self.model.set_lod(Some(Arc::new(lod)));
                    }
                    self.lod_job = None;
                }
                Err(TryRecvError::Empty) if job.revision == revision => return true,
                // A job for an older mesh is let go (its result is dropped); one that died
                // leaves no LOD.
                Err(_) => self.lod_job = None,
            }
        }
        // A model's LOD is always its current mesh's (`Model::set_mesh` drops it): one that
        // came with the model (an undo restoring a record) is kept.
        if self.lod_revision == revision || self.model.lod().is_some() {
            self.lod_revision = revision;
            return false;
        }
        self.lod_revision = revision;
        let mesh = self.model.mesh().clone();
        let Some(target) = policy.target_for(mesh.num_faces()) else {
            return false;
        };
        let (tx, rx) = std::sync::mpsc::channel();
        let wake = wake.clone();
        let spawned = std::thread::Builder::new()
            .name("meshseg level of detail".into())
            .spawn(move || {
                let _ = tx.send(Lod::build(&mesh, target).ok());
                wake.request_repaint();
            });
        if spawned.is_ok() {
            self.lod_job = Some(LodJob {
                revision,
                result: rx,
            });
        }
        spawned.is_ok()
    }
}

impl AsRef<Model> for ModelRecord {
    fn as_ref(&self) -> &Model {
        &self.model
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ids_are_issued_once() {
        let mut ids = ModelIds::default();
        let (a, b) = (ids.issue(), ids.issue());
        assert_ne!(a, b);
        assert!(a < b);
    }

    #[test]
    fn a_replaced_mesh_is_exported_over_its_own_triangles() {
        let soup = halfedge::shapes::icosphere(0);
        let (mesh, _) = Mesh::from_soup(&soup).unwrap();
        let mut ids = ModelIds::default();
        let mut record = ModelRecord::from_file(
            ids.issue(),
            Model::new("ball.obj", Arc::new(mesh.clone())),
            Arc::new(soup),
            "ball".into(),
        );
        assert!(matches!(record.export_polygons(), Polygons::Input(_)));
        assert!(record.input_soup().is_some());
        // Another mesh, even one equal to the first, is not the one built from the file.
        record.model.set_mesh(Arc::new(mesh.clone()));
        assert!(matches!(record.export_polygons(), Polygons::Triangles));
        record.set_mesh(Arc::new(mesh));
        assert!(record.input_soup().is_none());
    }
}
