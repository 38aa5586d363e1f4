//! The window's Correct tools (issue #17): fix a segmentation by hand with
//! [`decompose::refine`], undo and redo it ([`super::history`]), open and save `.seg` files,
//! and compare with a reference segmentation.
//!
//! # Tools
//!
//! - **Split**: the first click on the model picks a face, the second a face of the same
//!   patch on the other side; the patch is cut by [`refine::split`] along its cheapest cut
//!   between them (the concave crease), on the worker thread. The first face's side keeps
//!   the label, the second's becomes a new patch.
//! - **Merge**: clicks select patches (a second click deselects); *Merge* gives them all
//!   the first one's label ([`refine::merge`]).
//! - **Brush**: a stroke paints the faces under a disc of the screen radius chosen into the
//!   chosen patch (by default the patch where the stroke starts). The disc becomes
//!   geodesic rings: from the face under the pointer, rings of edge neighbours are added
//!   while their centroids project inside the disc and they face the camera as that face
//!   does, so a stroke never jumps to a surface behind or beside the one under the pointer.
//!   On release the paint is one history entry, and with *Snap* on the boundaries within
//!   the chosen rings of the stroke move onto the best cut nearby ([`refine::snap_near`],
//!   on the worker), joined into the paint's entry: one Undo takes back both.
//!
//! Every tool needs labels on every face (a decomposition partitioned, or a `.seg`
//! opened); bad input (a seed in another patch, both seeds on one face, fuzzy faces) is a
//! message in the status bar, never a panic.
//!
//! # Files and comparison
//!
//! *Open .seg* reads one label per polygon of the file the model was read from (one per
//! triangle once an operation replaced its mesh), as File ▸ Export writes it
//! ([`crate::export::triangle_labels`]). *Reference .seg* loads a segmentation to compare
//! with: the Inspector shows the benchmark's scores of the model's labels against it
//! ([`decompose::metrics::evaluate`], on the worker, again after each change of the labels
//! while nothing else runs; Undo and Redo cancel a scoring in progress), and *Show
//! disagreement* greys every
//! face where the two agree. A face disagrees when the model's label there is not the
//! label that covers most of the area of the face's reference segment: the faces counted
//! by the Hamming missing rate `Rm`, so the area shown is `Rm` of the total.
//!
//! # Rooms
//!
//! - `tool.rs`: the tools' state ([`Correct`]), the requests ([`EditCommand`]) and the
//!   worker's results ([`Corrected`]).
//! - `controller.rs`: what a request does, and a worker's result applied to the labels.
//! - `brush.rs`: the view's part of the tools each frame: clicks, and the brush's strokes.
//! - `reference.rs`: `.seg` files read, the scores against a reference, the disagreement view.
//! - `panel.rs`: the side panel's Correct section and the Inspector's comparison.
//! - `geometry.rs`: what the tools compute without the app: complete labels, disagreeing
//!   faces, the faces under a brush disc.
//!
//! Every change of labels is one entry of [`super::history`]; a job's result is applied
//! only while its model still holds the mesh it read ([`super::worker::Target`]).
//!
//! [`refine::split`]: decompose::refine::split
//! [`refine::merge`]: decompose::refine::merge
//! [`refine::snap_near`]: decompose::refine::snap_near

mod brush;
mod controller;
mod geometry;
mod panel;
mod reference;
mod tool;

pub use geometry::{brush_faces, complete, disagreement};
pub use panel::{inspector, panel};
pub use tool::{After, Correct, Corrected, EditCommand, Reference, Tool};
