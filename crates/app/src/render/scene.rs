//! What the renderer draws: models with their labels and overlays, and the display options.

use std::collections::BTreeSet;
use std::sync::Arc;
use std::sync::atomic::{AtomicU64, Ordering};

use glam::Mat4;
use halfedge::{FaceId, HalfedgeId, Mesh};
use serde::{Deserialize, Serialize};

use super::RenderError;
use super::colouring::{PatchColours, colour_patches};
use super::lod::Lod;

/// Source of revision stamps and model keys: unique across all models, so that a GPU cache
/// entry built from one model's data is never mistaken for another's.
static NEXT_REVISION: AtomicU64 = AtomicU64::new(1);

fn next_revision() -> u64 {
    NEXT_REVISION.fetch_add(1, Ordering::Relaxed)
}

/// Set in a face's palette slot ([`Model::face_slot`]) when its patch is highlighted; the
/// shaders draw it lighter (`patch_colour` in `shaders/common.wgsl`). A multiple of the
/// palette's size, so the slot modulo 16 stays the patch's colour.
pub const HIGHLIGHT_BIT: u32 = 1 << 30;

/// Set in a face's slot when the face carries a colour of its own ([`Model::set_face_colours`]);
/// the low 24 bits are that colour, 8-bit sRGB as `0xRRGGBB`, which the shaders draw as it is
/// (`patch_colour` in `shaders/common.wgsl`). Such a slot is never `u32::MAX` (fuzzy): the
/// bits between are clear.
pub const OWN_COLOUR_BIT: u32 = 1 << 31;

/// Which layers of the scene are drawn, and how.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(default)]
pub struct DisplayOptions {
    /// Filled triangles, coloured by patch (or textured).
    pub faces: bool,
    /// Mesh edges as lines: interior thin, dark and see-through, boundary blue.
    pub edges: bool,
    /// Vertices as small squares.
    pub vertices: bool,
    /// Dual graph: arcs between centroids of adjacent faces, representatives as white squares.
    pub dual_graph: bool,
    /// Face normals as short segments from the centroids.
    pub normals: bool,
    /// The model's texture instead of patch colours, where the model has one and UVs (and no
    /// colours of its own, [`Model::set_face_colours`]).
    pub texture: bool,
    /// Light background with dark lines instead of dark background with light lines.
    pub inverted: bool,
    /// Interpolated vertex normals instead of flat faces.
    pub smooth_shading: bool,
    /// Patch boundaries (edges between faces of different patches) as dark lines.
    pub boundaries: bool,
    /// Smooth jagged silhouettes: multisampling where the adapter does it fast, a
    /// post-process pass (FXAA) on CPU adapters.
    pub antialiasing: bool,
    /// Faces coloured by their thickness (shape diameter) instead of their patch. The
    /// renderer draws whatever colours a model was given ([`Model::set_face_colours`]); the
    /// window measures the thickness and gives them while this is on.
    pub thickness: bool,
}

impl Default for DisplayOptions {
    /// Faces only, flat, on a dark background: the view that shows a decomposition best.
    fn default() -> Self {
        Self {
            faces: true,
            edges: false,
            vertices: false,
            dual_graph: false,
            normals: false,
            texture: false,
            inverted: false,
            smooth_shading: false,
            boundaries: false,
            antialiasing: true,
            thickness: false,
        }
    }
}

/// One mesh in the scene, with its placement, patch labels and overlays.
///
/// The mesh, labels and texture sit behind setters that stamp a revision, so the renderer
/// re-uploads exactly what changed: geometry when the mesh changes, only the per-face
/// label buffer when the labels change, only a uniform when the transform changes.
///
/// Each model has a key of its own, under which the renderer keeps its GPU state (uniform,
/// labels, texture, overlays), so that state follows the model wherever it moves in
/// [`Scene::models`]. A clone is a model of its own, with a new key.
#[derive(Debug)]
pub struct Model {
    /// Shown in the GUI's model list.
    pub name: String,
    /// Model-to-world transform.
    pub transform: Mat4,
    /// Hidden models are neither drawn nor picked.
    pub visible: bool,
    /// Representative face of each patch, marked by white squares in the dual-graph view.
    pub representatives: Vec<FaceId>,
    /// Boundary loop drawn in red (e.g. the hole about to be filled).
    pub highlighted_loop: Option<Vec<HalfedgeId>>,
    mesh: Arc<Mesh>,
    mesh_revision: u64,
    labels: Vec<Option<u32>>,
    labels_revision: u64,
    /// Faces drawn grey whatever their label (a view over the labels, which stay as they
    /// are), one flag a face; `None` draws every face by its label.
    greyed: Option<Vec<bool>>,
    greyed_revision: u64,
    /// Labels of the patches drawn highlighted (picked for a merge, inspected).
    highlighted: BTreeSet<u32>,
    highlighted_revision: u64,
    /// A colour of each face's own (8-bit sRGB), drawn instead of its patch's; `None` draws
    /// the patches.
    face_colours: Option<Arc<[[u8; 3]]>>,
    face_colours_revision: u64,
    colours: PatchColours,
    canonical_colours: bool,
    texture: Option<Arc<image::RgbaImage>>,
    texture_revision: u64,
    lod: Option<Arc<Lod>>,
    key: u64,
}

impl Clone for Model {
    fn clone(&self) -> Self {
        Self {
            name: self.name.clone(),
            transform: self.transform,
            visible: self.visible,
            representatives: self.representatives.clone(),
            highlighted_loop: self.highlighted_loop.clone(),
            mesh: self.mesh.clone(),
            mesh_revision: self.mesh_revision,
            labels: self.labels.clone(),
            labels_revision: self.labels_revision,
            greyed: self.greyed.clone(),
            greyed_revision: self.greyed_revision,
            highlighted: self.highlighted.clone(),
            highlighted_revision: self.highlighted_revision,
            face_colours: self.face_colours.clone(),
            face_colours_revision: self.face_colours_revision,
            colours: self.colours.clone(),
            canonical_colours: self.canonical_colours,
            texture: self.texture.clone(),
            texture_revision: self.texture_revision,
            lod: self.lod.clone(),
            key: next_revision(),
        }
    }
}

impl AsRef<Model> for Model {
    fn as_ref(&self) -> &Model {
        self
    }
}

impl Model {
    /// A visible model at the identity transform with every face fuzzy (unlabelled).
    pub fn new(name: impl Into<String>, mesh: Arc<Mesh>) -> Self {
        let labels = vec![None; mesh.num_faces()];
        Self {
            name: name.into(),
            transform: Mat4::IDENTITY,
            visible: true,
            representatives: Vec::new(),
            highlighted_loop: None,
            mesh,
            mesh_revision: next_revision(),
            labels,
            labels_revision: next_revision(),
            greyed: None,
            greyed_revision: next_revision(),
            highlighted: BTreeSet::new(),
            highlighted_revision: next_revision(),
            face_colours: None,
            face_colours_revision: next_revision(),
            colours: PatchColours::default(),
            canonical_colours: true,
            texture: None,
            texture_revision: next_revision(),
            lod: None,
            key: next_revision(),
        }
    }

    /// The mesh.
    pub fn mesh(&self) -> &Arc<Mesh> {
        &self.mesh
    }

    /// Replaces the mesh (after a cut, a hole fill, a subdivision...). Labels are kept when
    /// the face count is unchanged and reset to fuzzy otherwise; representatives and the
    /// highlighted loop are cleared when they no longer fit; colours of the faces' own
    /// ([`Model::set_face_colours`]), which describe the old mesh, are let go.
    pub fn set_mesh(&mut self, mesh: Arc<Mesh>) {
        if mesh.num_faces() != self.labels.len() {
            // The colours stay: labels set again afterwards keep them (a filled hole, a
            // subdivision keep their patches' colours).
            self.labels = vec![None; mesh.num_faces()];
            self.labels_revision = next_revision();
            self.greyed = None;
            self.greyed_revision = next_revision();
        }
        let (nf, nh) = (mesh.num_faces(), mesh.num_halfedges());
        self.representatives.retain(|f| f.idx() < nf);
        if let Some(l) = &self.highlighted_loop
            && l.iter().any(|h| h.idx() >= nh)
        {
            self.highlighted_loop = None;
        }
        if self.face_colours.take().is_some() {
            self.face_colours_revision = next_revision();
        }
        self.mesh = mesh;
        self.mesh_revision = next_revision();
        // Built from the old mesh: it no longer shows this one.
        self.lod = None;
    }

    /// Patch label of each face; `None` is fuzzy (drawn grey).
    pub fn labels(&self) -> &[Option<u32>] {
        &self.labels
    }

    /// Whether face `f` is drawn grey whatever its label ([`Model::set_greyed`]).
    pub fn is_greyed(&self, f: usize) -> bool {
        self.greyed
            .as_ref()
            .is_some_and(|g| g.get(f).copied().unwrap_or(false))
    }

    /// Draws the faces flagged in `greyed` grey, whatever their labels, until called with
    /// `None`: a view over the labels (the disagreement with a reference, say) that leaves
    /// them, and all that reads them, as they are. Needs one flag a face.
    pub fn set_greyed(&mut self, greyed: Option<Vec<bool>>) -> Result<(), RenderError> {
        if let Some(g) = &greyed
            && g.len() != self.mesh.num_faces()
        {
            return Err(RenderError::LabelCount {
                model: self.name.clone(),
                labels: g.len(),
                faces: self.mesh.num_faces(),
            });
        }
        self.greyed = greyed;
        self.greyed_revision = next_revision();
        Ok(())
    }

    /// Draws the patches labelled `labels` highlighted (lighter, see [`HIGHLIGHT_BIT`]): the
    /// patches picked for a merge, the one inspected. A view, like [`Model::set_greyed`]:
    /// the labels stay as they are. An empty set highlights nothing.
    pub fn set_highlighted(&mut self, labels: BTreeSet<u32>) {
        if labels != self.highlighted {
            self.highlighted = labels;
            self.highlighted_revision = next_revision();
        }
    }

    /// The labels of the highlighted patches ([`Model::set_highlighted`]).
    pub fn highlighted(&self) -> &BTreeSet<u32> {
        &self.highlighted
    }

    /// Draws each face in `colours[f]` (8-bit sRGB), instead of its patch's colour, the grey
    /// of a greyed face, a highlight or the texture, until called with `None`: a view, like
    /// [`Model::set_greyed`], that leaves the labels as they are (Display ▸ Thickness gives
    /// each face the colour of its thickness). Needs one colour a face. Setting the very
    /// colours already set (the same `Arc`) changes nothing.
    pub fn set_face_colours(&mut self, colours: Option<Arc<[[u8; 3]]>>) -> Result<(), RenderError> {
        if let Some(c) = &colours
            && c.len() != self.mesh.num_faces()
        {
            return Err(RenderError::LabelCount {
                model: self.name.clone(),
                labels: c.len(),
                faces: self.mesh.num_faces(),
            });
        }
        let same = match (&colours, &self.face_colours) {
            (Some(a), Some(b)) => Arc::ptr_eq(a, b),
            (None, None) => true,
            _ => false,
        };
        if !same {
            self.face_colours = colours;
            self.face_colours_revision = next_revision();
        }
        Ok(())
    }

    /// The colours of the faces' own ([`Model::set_face_colours`]), if any.
    pub fn face_colours(&self) -> Option<&Arc<[[u8; 3]]>> {
        self.face_colours.as_ref()
    }

    /// Changes whenever what the faces are drawn with changes: their labels, their
    /// colours, the faces greyed, the patches highlighted or the faces' own colours.
    /// (Revisions come from one counter that only grows, so the largest moves whenever any
    /// does.)
    pub fn display_revision(&self) -> u64 {
        (self.labels_revision)
            .max(self.greyed_revision)
            .max(self.highlighted_revision)
            .max(self.face_colours_revision)
    }

    /// The palette slot the renderer draws face `f` with: its own colour with
    /// [`OWN_COLOUR_BIT`] where the model has colours of its own; otherwise its patch's,
    /// with [`HIGHLIGHT_BIT`] set where the patch is highlighted, or `u32::MAX` (grey) for a
    /// fuzzy or greyed face.
    pub fn face_slot(&self, f: usize) -> u32 {
        if let Some(&[r, g, b]) = self.face_colours.as_ref().and_then(|c| c.get(f)) {
            return OWN_COLOUR_BIT | (r as u32) << 16 | (g as u32) << 8 | b as u32;
        }
        if self.is_greyed(f) {
            return u32::MAX;
        }
        let Some(label) = self.labels[f] else {
            return u32::MAX;
        };
        match self.colours.slot(label) {
            Some(slot) if self.highlighted.contains(&label) => slot | HIGHLIGHT_BIT,
            Some(slot) => slot,
            None => u32::MAX,
        }
    }

    /// Sets the patch label of each face (`None` = fuzzy). Needs one label a face.
    /// `Some(u32::MAX)` is reserved and drawn as fuzzy.
    ///
    /// The patches are coloured again ([`super::colouring`]), each label keeping the colour
    /// it had where no neighbour now has it, so a step that changes a few patches leaves the
    /// others' colours alone. [`Model::recolour`] colours afresh.
    pub fn set_labels(&mut self, labels: Vec<Option<u32>>) -> Result<(), RenderError> {
        if labels.len() != self.mesh.num_faces() {
            return Err(RenderError::LabelCount {
                model: self.name.clone(),
                labels: labels.len(),
                faces: self.mesh.num_faces(),
            });
        }
        self.labels = labels;
        self.labels_revision = next_revision();
        // With nothing to keep, this is what `recolour` gives.
        self.canonical_colours = self.colours.pairs().next().is_none();
        let colours = colour_patches(&self.mesh, &self.labels, Some(&self.colours));
        self.colours = colours;
        Ok(())
    }

    /// Colours the patches afresh, whatever they had: the colouring that depends on the
    /// partition alone, which `segment`'s files and PNG show for the same patches.
    pub fn recolour(&mut self) {
        self.colours = colour_patches(&self.mesh, &self.labels, None);
        self.canonical_colours = true;
        self.labels_revision = next_revision();
    }

    /// Mutable labels for in-place edits; marks them changed. The colours are not redone:
    /// call [`Model::set_labels`] for edits that may make new neighbours.
    pub fn labels_mut(&mut self) -> &mut [Option<u32>] {
        self.labels_revision = next_revision();
        &mut self.labels
    }

    /// The palette slot of each label.
    pub fn patch_colours(&self) -> &PatchColours {
        &self.colours
    }

    /// Gives the labels the colours of `colours` (e.g. a part cut from a model keeps the
    /// colour its patch had there). Labels `colours` lacks are drawn grey.
    pub fn set_patch_colours(&mut self, colours: PatchColours) {
        self.colours = colours;
        self.canonical_colours = false;
        self.labels_revision = next_revision();
    }

    /// Whether the colours are known to be [`Model::recolour`]'s for the current labels
    /// (after `recolour`, or a first [`Model::set_labels`]), which an export derives again by
    /// itself.
    pub fn has_canonical_colours(&self) -> bool {
        self.canonical_colours
    }

    /// The texture, sampled with the mesh's corner UVs when [`DisplayOptions::texture`] is on.
    pub fn texture(&self) -> Option<&Arc<image::RgbaImage>> {
        self.texture.as_ref()
    }

    /// Sets or removes the texture. Row 0 of the image is its top (v = 1 in OBJ UVs).
    pub fn set_texture(&mut self, texture: Option<Arc<image::RgbaImage>>) {
        self.texture = texture;
        self.texture_revision = next_revision();
    }

    /// The level of detail drawn instead of the mesh while the view moves, if any.
    pub fn lod(&self) -> Option<&Arc<Lod>> {
        self.lod.as_ref()
    }

    /// Sets or removes the level of detail. One built from a mesh of another face count than
    /// this model's is not taken (returns false); [`Model::set_mesh`] removes it.
    pub fn set_lod(&mut self, lod: Option<Arc<Lod>>) -> bool {
        if lod
            .as_ref()
            .is_some_and(|l| l.full_faces() != self.mesh.num_faces())
        {
            return false;
        }
        self.lod = lod;
        true
    }

    pub(crate) fn mesh_revision(&self) -> u64 {
        self.mesh_revision
    }

    /// Changes whenever the labels do (and only then, bar a recolouring): what reads the
    /// labels compares it to know whether to look again.
    pub fn labels_revision(&self) -> u64 {
        self.labels_revision
    }

    pub(crate) fn texture_revision(&self) -> u64 {
        self.texture_revision
    }

    /// The key of the renderer's GPU state for this model.
    pub(crate) fn key(&self) -> u64 {
        self.key
    }
}

/// Everything drawn in one view.
///
/// The models are [`Model`]s, or records that hold one (`M: AsRef<Model>`), such as the
/// window's, which keep each model's other state beside it.
#[derive(Clone, Debug)]
pub struct Scene<M = Model> {
    /// The models, drawn in order.
    pub models: Vec<M>,
    /// Index into `models` of the selected model, outlined when the scene shows more than one
    /// model.
    pub selected: Option<usize>,
    /// Which layers are drawn.
    pub options: DisplayOptions,
}

impl<M> Default for Scene<M> {
    fn default() -> Self {
        Self {
            models: Vec::new(),
            selected: None,
            options: DisplayOptions::default(),
        }
    }
}

impl<M> Scene<M> {
    /// The selected model, to change.
    pub fn selected_mut(&mut self) -> Option<&mut M> {
        self.selected.and_then(|i| self.models.get_mut(i))
    }
}

impl<M: AsRef<Model>> Scene<M> {
    /// Axis-aligned bounds `(min, max)` of the visible models in world space, `None` when
    /// nothing is visible. For [`super::OrbitCamera::fit`].
    pub fn bounding_box(&self) -> Option<(glam::Vec3, glam::Vec3)> {
        let mut bounds: Option<(glam::Vec3, glam::Vec3)> = None;
        for model in self
            .models
            .iter()
            .map(AsRef::as_ref)
            .filter(|m| m.visible && m.mesh.num_faces() > 0)
        {
            let (lo, hi) = model.mesh.bounding_box();
            for i in 0..8 {
                let corner = glam::Vec3::new(
                    if i & 1 == 0 { lo.x } else { hi.x },
                    if i & 2 == 0 { lo.y } else { hi.y },
                    if i & 4 == 0 { lo.z } else { hi.z },
                );
                let p = model.transform.transform_point3(corner);
                bounds = Some(match bounds {
                    None => (p, p),
                    Some((a, b)) => (a.min(p), b.max(p)),
                });
            }
        }
        bounds
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn greyed_faces_draw_grey_and_leave_the_labels_alone() {
        let soup = halfedge::shapes::icosphere(1);
        let (mesh, _) = Mesh::from_soup(&soup).expect("builds");
        let faces = mesh.num_faces();
        let mut model = Model::new("ball", Arc::new(mesh));
        let labels: Vec<Option<u32>> = (0..faces).map(|f| Some((f % 2) as u32)).collect();
        model.set_labels(labels.clone()).expect("one label a face");
        let (revision, display) = (model.labels_revision(), model.display_revision());
        assert!((0..faces).all(|f| model.face_slot(f) != u32::MAX));

        let greyed: Vec<bool> = (0..faces).map(|f| f < 5).collect();
        model.set_greyed(Some(greyed)).expect("one flag a face");
        assert_eq!(model.labels(), &labels[..]);
        assert_eq!(
            model.labels_revision(),
            revision,
            "the labels did not change"
        );
        assert_ne!(model.display_revision(), display, "what is drawn did");
        for f in 0..faces {
            assert_eq!(model.is_greyed(f), f < 5);
            assert_eq!(model.face_slot(f) == u32::MAX, f < 5, "face {f}");
        }
        assert!(matches!(
            model.set_greyed(Some(vec![true; faces - 1])),
            Err(RenderError::LabelCount { .. })
        ));

        let display = model.display_revision();
        model.set_greyed(None).expect("off");
        assert_ne!(model.display_revision(), display);
        assert!((0..faces).all(|f| !model.is_greyed(f) && model.face_slot(f) != u32::MAX));
    }

    #[test]
    fn own_colours_replace_the_patches_until_taken_away_or_the_mesh_changes() {
        let soup = halfedge::shapes::icosphere(1);
        let (mesh, _) = Mesh::from_soup(&soup).expect("builds");
        let faces = mesh.num_faces();
        let mut model = Model::new("ball", Arc::new(mesh.clone()));
        let labels: Vec<Option<u32>> = (0..faces).map(|f| Some((f % 2) as u32)).collect();
        model.set_labels(labels.clone()).expect("one label a face");
        model.set_highlighted(BTreeSet::from([0]));
        let patches: Vec<u32> = (0..faces).map(|f| model.face_slot(f)).collect();

        let colours: Arc<[[u8; 3]]> = (0..faces).map(|f| [f as u8, 0x80, 0xff]).collect();
        let display = model.display_revision();
        model
            .set_face_colours(Some(colours.clone()))
            .expect("one a face");
        assert_ne!(model.display_revision(), display);
        for f in 0..faces {
            let slot = model.face_slot(f);
            assert_eq!(slot, 0x8000_80ff | (f as u32) << 16, "face {f}");
            assert_ne!(slot, u32::MAX, "never read as fuzzy");
        }
        assert_eq!(model.labels(), &labels[..], "the labels stay");
        // The same colours again are no change: nothing to upload.
        let display = model.display_revision();
        model.set_face_colours(Some(colours.clone())).expect("same");
        assert_eq!(model.display_revision(), display);
        assert!(matches!(
            model.set_face_colours(Some(colours[1..].into())),
            Err(RenderError::LabelCount { .. })
        ));

        model.set_face_colours(None).expect("off");
        assert_ne!(model.display_revision(), display);
        assert_eq!(
            (0..faces).map(|f| model.face_slot(f)).collect::<Vec<_>>(),
            patches
        );

        // A new mesh lets them go, even one of as many faces.
        model.set_face_colours(Some(colours)).expect("again");
        let display = model.display_revision();
        model.set_mesh(Arc::new(mesh));
        assert!(model.face_colours().is_none());
        assert_ne!(model.display_revision(), display);
    }
}
