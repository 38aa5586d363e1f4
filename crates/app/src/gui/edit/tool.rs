//! The Correct tools' state, kept across frames in [`Correct`]; the requests that change it
//! ([`EditCommand`]); and what the worker hands back for them ([`Corrected`]).
//!
//! A model is named by its [`ModelId`], never by its place in the scene, so a selection, a
//! stroke or a reference follows its model through cuts and undos, and is let go (not sent
//! to another model) when the model is gone.

use std::collections::{BTreeSet, HashMap};
use std::path::PathBuf;

use decompose::metrics::Scores;
use decompose::refine::Edit;
use halfedge::FaceId;

use crate::gui::history::History;
use crate::gui::model::ModelId;
use crate::gui::worker::Target;

/// What a click or a drag on the model does.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum Tool {
    /// A click shows the face in the Inspector; a drag orbits.
    #[default]
    Inspect,
    /// Two clicks split a patch between them.
    Split,
    /// Clicks select patches to merge.
    Merge,
    /// A drag paints faces into a patch.
    Brush,
}

/// A request from the Correct panel, the view or a key.
#[derive(Clone, Debug)]
pub enum EditCommand {
    /// Choose a tool.
    Tool(Tool),
    /// A click on face `.1` of model `.0` with the current tool.
    Click(ModelId, FaceId),
    /// Merge the selected patches.
    Merge,
    /// Forget the split's first face and the merge's selection.
    ClearSelection,
    /// Undo the last change.
    Undo,
    /// Redo the last undone change.
    Redo,
    /// Ask (with a file dialog) for a `.seg` to open on the selected model.
    AskOpenSeg,
    /// Open this `.seg` on the selected model.
    OpenSeg(PathBuf),
    /// Ask (with a file dialog) for a reference `.seg`.
    AskReference,
    /// Load this `.seg` as the selected model's reference.
    LoadReference(PathBuf),
    /// Drop the selected model's reference.
    DropReference,
    /// Show or hide where the labels and the reference disagree.
    ToggleDisagreement,
}

/// A worker's result for the Correct tools.
pub enum Corrected {
    /// New labels for a model, from a split, a snap or a `.seg` read.
    Labels {
        /// The model.
        target: Target,
        /// For the history and the status bar ("split patch 0").
        name: String,
        /// The labels after.
        after: After,
        /// The history entry these labels join when it is still the last one (a snap joins
        /// its stroke); `None`: an entry of their own.
        joins: Option<String>,
    },
    /// A reference segmentation read for a model, one label per triangle.
    Reference {
        /// The model.
        target: Target,
        /// The file's name, for the Inspector.
        file: String,
        /// One label per triangle.
        labels: Vec<u32>,
    },
    /// The benchmark scores of a model's labels against its reference.
    Scores {
        /// The model.
        target: Target,
        /// The scores.
        scores: Scores,
        /// The labels they were computed for.
        labels: Vec<u32>,
        /// The revision of those labels.
        revision: u64,
    },
}

/// How a job's new labels are given.
pub enum After {
    /// As a refinement edit of the labels the job read (refused if they changed since).
    Edit(Edit),
    /// Whole.
    Labels(Vec<u32>),
}

/// A reference segmentation of a model.
pub struct Reference {
    /// The file it came from.
    pub file: String,
    /// One label per triangle.
    pub labels: Vec<u32>,
    /// The scores of the model's labels against it, with the labels they are for.
    pub scores: Option<(Scores, Vec<u32>)>,
    /// The labels revision last looked at for scoring.
    pub(super) looked_at: Option<u64>,
    /// The labels revision the scores are of.
    pub(super) scored: Option<u64>,
}

/// A brush stroke in progress.
pub(super) struct Stroke {
    /// The model painted.
    pub(super) id: ModelId,
    /// The patch painted into.
    pub(super) label: u32,
    /// The model's labels before the stroke, for its history entry.
    pub(super) before: Vec<Option<u32>>,
    /// The faces painted so far.
    pub(super) faces: BTreeSet<u32>,
}

/// The Correct tools' state.
pub struct Correct {
    /// The tool in use.
    pub tool: Tool,
    /// Undo and redo.
    pub history: History,
    /// The split's first face.
    pub split_first: Option<(ModelId, FaceId)>,
    /// The patches selected for a merge, and their model.
    pub merge: Option<(ModelId, Vec<u32>)>,
    /// The brush's radius in points.
    pub brush_radius: f32,
    /// The patch the brush paints into; `None`: the patch where a stroke starts.
    pub paint_label: Option<u32>,
    /// Snap a stroke's boundaries afterwards.
    pub snap: bool,
    /// Rings of faces around a stroke that a snap moves boundaries within.
    pub snap_rings: u32,
    /// Reference segmentations, by model.
    pub references: HashMap<ModelId, Reference>,
    /// The disagreement view is on.
    pub show_disagreement: bool,
    pub(super) stroke: Option<Stroke>,
    /// The model whose agreeing faces the disagreement view greys, while it shows.
    pub(super) greyed: Option<ModelId>,
}

impl Default for Correct {
    fn default() -> Self {
        Self {
            tool: Tool::Inspect,
            history: History::default(),
            split_first: None,
            merge: None,
            brush_radius: 12.0,
            paint_label: None,
            snap: true,
            snap_rings: 4,
            references: HashMap::new(),
            show_disagreement: false,
            stroke: None,
            greyed: None,
        }
    }
}

impl Correct {
    /// A new scene: the history, the references and the selections go; the tool and the
    /// brush's settings stay.
    pub fn new_scene(&mut self) {
        *self = Self {
            tool: self.tool,
            brush_radius: self.brush_radius,
            paint_label: None,
            snap: self.snap,
            snap_rings: self.snap_rings,
            ..Self::default()
        };
    }
}
