//! Undo and redo for the window: every label edit (the Correct tools, a `.seg` opened, a
//! decomposition step, the tree shown at another depth) and the seed's operations that
//! change a mesh (cut, subdivide, fill a hole) or a transform.
//!
//! # What an entry holds
//!
//! - [`Change::Labels`]: the faces whose label changed, each with its label before and
//!   after ([`decompose::refine::Edit`], the refinement library's own undoable record; a
//!   fuzzy face is stored as [`decompose::FUZZY`], the value [`crate::render::Model::set_labels`]
//!   reserves for "drawn as fuzzy", so no real label collides with it), and the
//!   representatives before and after. Undo writes the old labels back bit for bit, and
//!   refuses (the entry is dropped, with a message) when the model's labels are no longer
//!   those the entry was made on.
//! - [`Change::Records`]: whole model records, for operations that replace a mesh. A cut
//!   replaces a record by its parts, a subdivision or a fill by a record of the same id with
//!   the new mesh; the entry keeps the records taken out and the ids put in their place, and
//!   undo swaps the two, so a redo entry is the same kind of record the other way round.
//!   The old mesh, its labels, its step-by-step session and its tree come back as they were.
//! - [`Change::Transform`]: a model's transform before and after. Arrow-key nudges of one
//!   model in a row make one entry.
//!
//! Undoing or redoing a label change ends a step-by-step decomposition session (its state
//! is that of the step it ran last, which `decompose` cannot copy): the next step starts
//! with a new binary split (d). Opening a mesh file replaces the scene and clears the history. Keyframes are not part
//! of it: a cut moves them to the parts, and an undone cut leaves them there.
//!
//! # Memory
//!
//! The history is bounded twice: at most [`History::MAX_ENTRIES`] entries, and at most
//! [`History::BUDGET_BYTES`] of estimated storage; the oldest entries go first. A label
//! entry costs 12 bytes per changed face plus its representatives, so a split of a patch
//! stores the moved faces only, never the whole labelling; a records entry costs its
//! meshes (estimated at 64 bytes a face and 16 a vertex, plus 8 bytes a label), which is
//! memory only while nothing else holds those meshes. The entry being pushed is kept even
//! when it alone is over the budget, so the last operation can always be undone.

use std::collections::VecDeque;

use decompose::refine::Edit;
use halfedge::FaceId;

use super::animation::Trs;
use super::model::{ModelId, ModelRecord};
use crate::render::Scene;

/// Labels as the history stores them: one `u32` a face, [`decompose::FUZZY`] for fuzzy
/// (the library's one packed form, [`decompose::pack`]).
pub fn encode(labels: &[Option<u32>]) -> Vec<u32> {
    decompose::pack(labels)
}

/// The inverse of [`encode`] ([`decompose::unpack`]).
pub fn decode(labels: &[u32]) -> Vec<Option<u32>> {
    decompose::unpack(labels).into_vec()
}

/// One undoable change.
pub enum Change {
    /// A model's labels (and representatives) changed.
    Labels {
        /// The model.
        id: ModelId,
        /// The changed faces, labels encoded as [`encode`] does.
        edit: Edit,
        /// Representatives before the change.
        representatives_before: Vec<FaceId>,
        /// Representatives after it.
        representatives_after: Vec<FaceId>,
    },
    /// Records were replaced: `records` were taken out where the records of `now` are.
    Records {
        /// The records taken out, in their order.
        records: Vec<ModelRecord>,
        /// The ids of the records in their place, consecutive in the scene.
        now: Vec<ModelId>,
    },
    /// A model's transform changed.
    Transform {
        /// The model.
        id: ModelId,
        /// Before.
        before: Trs,
        /// After.
        after: Trs,
    },
}

impl Change {
    fn bytes(&self) -> usize {
        match self {
            Change::Labels {
                edit,
                representatives_before,
                representatives_after,
                ..
            } => {
                edit.changes().len() * 12
                    + (representatives_before.len() + representatives_after.len()) * 4
            }
            Change::Records { records, .. } => records
                .iter()
                .map(|r| {
                    let mesh = r.model.mesh();
                    mesh.num_faces() * (64 + 8) + mesh.num_vertices() * 16
                })
                .sum(),
            Change::Transform { .. } => 128,
        }
    }

    /// Undoes (`forward` false) or redoes the change on `scene`; gives back the change that
    /// goes on the other stack.
    fn run(self, scene: &mut Scene<ModelRecord>, forward: bool) -> Result<Change, String> {
        let index_of = |scene: &Scene<ModelRecord>, id: ModelId| {
            scene
                .models
                .iter()
                .position(|r| r.id == id)
                .ok_or_else(|| "the model it changed is no longer in the scene".to_string())
        };
        match self {
            Change::Labels {
                id,
                edit,
                representatives_before,
                representatives_after,
            } => {
                let i = index_of(scene, id)?;
                let model = &mut scene.models[i].model;
                let mut labels = encode(model.labels());
                if forward {
                    edit.apply(&mut labels)
                } else {
                    edit.revert(&mut labels)
                }
                .map_err(|e| format!("the labels changed since: {e}"))?;
                model
                    .set_labels(decode(&labels))
                    .map_err(|e| e.to_string())?;
                // The step-by-step session holds the state of the step it ran last, which no
                // longer matches the labels: the next step starts over (d).
                scene.models[i].state.session = None;
                let model = &mut scene.models[i].model;
                model.representatives = if forward {
                    representatives_after.clone()
                } else {
                    representatives_before.clone()
                };
                Ok(Change::Labels {
                    id,
                    edit,
                    representatives_before,
                    representatives_after,
                })
            }
            Change::Records { records, now } => {
                let Some(&first) = now.first() else {
                    return Err("nothing to swap".into());
                };
                let at = index_of(scene, first)?;
                let in_place = scene
                    .models
                    .get(at..at + now.len())
                    .is_some_and(|run| run.iter().zip(&now).all(|(r, id)| r.id == *id));
                if !in_place {
                    return Err("the models it made were moved or removed".into());
                }
                let ids = records.iter().map(|r| r.id).collect();
                let taken: Vec<ModelRecord> =
                    scene.models.splice(at..at + now.len(), records).collect();
                scene.selected = Some(at);
                Ok(Change::Records {
                    records: taken,
                    now: ids,
                })
            }
            Change::Transform { id, before, after } => {
                let i = index_of(scene, id)?;
                let record = &mut scene.models[i];
                record.state.trs = if forward { after } else { before };
                record.model.transform = record.state.trs.matrix();
                Ok(Change::Transform { id, before, after })
            }
        }
    }
}

/// A named change.
struct Entry {
    name: String,
    change: Change,
    bytes: usize,
}

/// The undo and redo stacks (see the module docs).
pub struct History {
    undo: VecDeque<Entry>,
    redo: Vec<Entry>,
    bytes: usize,
    max_entries: usize,
    budget_bytes: usize,
}

impl Default for History {
    fn default() -> Self {
        Self::with_limits(Self::MAX_ENTRIES, Self::BUDGET_BYTES)
    }
}

impl History {
    /// The most entries kept.
    pub const MAX_ENTRIES: usize = 100;
    /// The most estimated bytes kept (see the module docs).
    pub const BUDGET_BYTES: usize = 512 << 20;

    /// An empty history that keeps at most `max_entries` entries and `budget_bytes` of
    /// estimated storage (but always the last entry).
    pub fn with_limits(max_entries: usize, budget_bytes: usize) -> Self {
        Self {
            undo: VecDeque::new(),
            redo: Vec::new(),
            bytes: 0,
            max_entries,
            budget_bytes,
        }
    }

    /// Records a change just made; the redo stack goes. An empty label change is not kept.
    pub fn push(&mut self, name: impl Into<String>, change: Change) {
        if let Change::Labels {
            edit,
            representatives_before,
            representatives_after,
            ..
        } = &change
            && edit.is_empty()
            && representatives_before == representatives_after
        {
            return;
        }
        self.drop_redo();
        let bytes = change.bytes();
        self.bytes += bytes;
        self.undo.push_back(Entry {
            name: name.into(),
            change,
            bytes,
        });
        while self.undo.len() > 1
            && (self.undo.len() > self.max_entries || self.bytes > self.budget_bytes)
        {
            if let Some(old) = self.undo.pop_front() {
                self.bytes -= old.bytes;
            }
        }
    }

    /// Records that `record`'s labels and representatives changed from `before` (labels)
    /// and `representatives_before` to what it holds now.
    pub fn record_labels(
        &mut self,
        name: impl Into<String>,
        record: &ModelRecord,
        before: &[Option<u32>],
        representatives_before: Vec<FaceId>,
    ) -> Result<(), String> {
        let edit = Edit::between(&encode(before), &encode(record.model.labels()))
            .map_err(|e| e.to_string())?;
        self.push(
            name,
            Change::Labels {
                id: record.id,
                edit,
                representatives_before,
                representatives_after: record.model.representatives.clone(),
            },
        );
        Ok(())
    }

    /// [`History::record_labels`], joined into the last change when that is a label change
    /// of the same model and name with nothing to redo (a slider's drag is one change): the
    /// joined change runs from that change's labels before to `record`'s now.
    pub fn record_labels_joined(
        &mut self,
        name: &str,
        record: &ModelRecord,
        before: &[Option<u32>],
        representatives_before: Vec<FaceId>,
    ) -> Result<(), String> {
        self.record_labels_onto(name, name, record, before, representatives_before)
    }

    /// [`History::record_labels`], joined into the last change when that is a label change
    /// of the same model named `joins` with nothing to redo (a brush stroke's snap joins the
    /// stroke, so that one Undo takes both back): the joined change, named `name`, runs from
    /// that change's labels before to `record`'s now. Otherwise a change of its own.
    pub fn record_labels_onto(
        &mut self,
        joins: &str,
        name: &str,
        record: &ModelRecord,
        before: &[Option<u32>],
        representatives_before: Vec<FaceId>,
    ) -> Result<(), String> {
        let joined = self.redo.is_empty()
            && self.undo.back().is_some_and(|top| {
                top.name == joins
                    && matches!(top.change, Change::Labels { id, .. } if id == record.id)
            });
        if !joined {
            return self.record_labels(name, record, before, representatives_before);
        }
        let Some(Entry {
            change:
                Change::Labels {
                    edit,
                    representatives_before: first_reps,
                    ..
                },
            bytes,
            ..
        }) = self.undo.pop_back()
        else {
            return self.record_labels(name, record, before, representatives_before);
        };
        self.bytes -= bytes;
        let mut first = encode(before);
        edit.revert(&mut first).map_err(|e| e.to_string())?;
        self.record_labels(name, record, &decode(&first), first_reps)
    }

    /// Records a transform change; a nudge right after another of the same model joins it.
    pub fn record_transform(&mut self, name: &str, id: ModelId, before: Trs, after: Trs) {
        if self.redo.is_empty()
            && let Some(Entry {
                name: top,
                change:
                    Change::Transform {
                        id: last, after: a, ..
                    },
                ..
            }) = self.undo.back_mut()
            && *last == id
            && top == name
        {
            *a = after;
            return;
        }
        self.push(name, Change::Transform { id, before, after });
    }

    /// Undoes the last change; `Ok(Some(name))` when there was one. A change that no longer
    /// fits the scene is dropped, and the error says why.
    pub fn undo(&mut self, scene: &mut Scene<ModelRecord>) -> Result<Option<String>, String> {
        let Some(entry) = self.undo.pop_back() else {
            return Ok(None);
        };
        self.bytes -= entry.bytes;
        let name = entry.name;
        let change = entry
            .change
            .run(scene, false)
            .map_err(|e| format!("cannot undo {name}: {e}"))?;
        let bytes = change.bytes();
        self.redo.push(Entry {
            name: name.clone(),
            change,
            bytes,
        });
        Ok(Some(name))
    }

    /// Redoes the last undone change, as [`History::undo`].
    pub fn redo(&mut self, scene: &mut Scene<ModelRecord>) -> Result<Option<String>, String> {
        let Some(entry) = self.redo.pop() else {
            return Ok(None);
        };
        let name = entry.name;
        let change = entry
            .change
            .run(scene, true)
            .map_err(|e| format!("cannot redo {name}: {e}"))?;
        let bytes = change.bytes();
        self.bytes += bytes;
        self.undo.push_back(Entry {
            name: name.clone(),
            change,
            bytes,
        });
        Ok(Some(name))
    }

    /// The name of what Undo would undo.
    pub fn undo_name(&self) -> Option<&str> {
        self.undo.back().map(|e| e.name.as_str())
    }

    /// The name of what Redo would redo.
    pub fn redo_name(&self) -> Option<&str> {
        self.redo.last().map(|e| e.name.as_str())
    }

    /// Entries that can be undone.
    pub fn len(&self) -> usize {
        self.undo.len()
    }

    /// Whether nothing can be undone.
    pub fn is_empty(&self) -> bool {
        self.undo.is_empty()
    }

    /// Estimated bytes held by the undo stack.
    pub fn bytes(&self) -> usize {
        self.bytes
    }

    /// Forgets everything (a new scene).
    pub fn clear(&mut self) {
        self.undo.clear();
        self.redo.clear();
        self.bytes = 0;
    }

    fn drop_redo(&mut self) {
        self.redo.clear();
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::gui::model::ModelIds;
    use crate::render::Model;
    use std::sync::Arc;

    fn scene_of_one(ids: &mut ModelIds) -> Scene<ModelRecord> {
        let soup = halfedge::shapes::icosphere(1);
        let (mesh, _) = halfedge::Mesh::from_soup(&soup).unwrap();
        let model = Model::new("ball", Arc::new(mesh));
        let record = ModelRecord::from_file(ids.issue(), model, Arc::new(soup), "ball".into());
        Scene {
            models: vec![record],
            selected: Some(0),
            ..Scene::default()
        }
    }

    #[test]
    fn labels_undo_and_redo_bit_for_bit() {
        let mut ids = ModelIds::default();
        let mut scene = scene_of_one(&mut ids);
        let mut history = History::default();
        let n = scene.models[0].model.labels().len();
        let first: Vec<Option<u32>> = (0..n)
            .map(|f| (f % 3 != 0).then_some(f as u32 % 5))
            .collect();
        scene.models[0].model.set_labels(first.clone()).unwrap();
        let before = scene.models[0].model.labels().to_vec();
        let second: Vec<Option<u32>> = (0..n).map(|f| Some(f as u32 % 2)).collect();
        scene.models[0].model.set_labels(second.clone()).unwrap();
        scene.models[0].model.representatives = vec![FaceId::new(1)];
        history
            .record_labels("paint", &scene.models[0], &before, Vec::new())
            .unwrap();
        assert_eq!(history.len(), 1);
        // Only the changed faces are stored.
        let changed = first.iter().zip(&second).filter(|(a, b)| a != b).count();
        assert_eq!(history.bytes(), changed * 12 + 4);

        assert_eq!(history.undo(&mut scene).unwrap().as_deref(), Some("paint"));
        assert_eq!(scene.models[0].model.labels(), &first[..]);
        assert!(scene.models[0].model.representatives.is_empty());
        assert_eq!(history.redo_name(), Some("paint"));
        assert_eq!(history.redo(&mut scene).unwrap().as_deref(), Some("paint"));
        assert_eq!(scene.models[0].model.labels(), &second[..]);
        assert_eq!(scene.models[0].model.representatives, [FaceId::new(1)]);
        assert_eq!(history.redo(&mut scene).unwrap(), None);

        // A change made behind the history's back: the undo refuses and drops the entry.
        scene.models[0].model.labels_mut()[0] = Some(9);
        let err = history.undo(&mut scene).unwrap_err();
        assert!(
            err.starts_with("cannot undo paint: the labels changed since"),
            "{err}"
        );
        assert!(history.is_empty());
    }

    #[test]
    fn a_change_joins_the_entry_it_names_only_when_that_is_the_last() {
        let mut ids = ModelIds::default();
        let mut scene = scene_of_one(&mut ids);
        let mut history = History::default();
        let n = scene.models[0].model.labels().len();
        let labels =
            |k: u32| -> Vec<Option<u32>> { (0..n).map(|f| Some((f as u32 + k) % 3)).collect() };
        let set = |scene: &mut Scene<ModelRecord>, k| {
            let before = scene.models[0].model.labels().to_vec();
            scene.models[0].model.set_labels(labels(k)).unwrap();
            before
        };
        let start = scene.models[0].model.labels().to_vec();
        let before = set(&mut scene, 1);
        history
            .record_labels("paint", &scene.models[0], &before, Vec::new())
            .unwrap();
        let before = set(&mut scene, 2);
        (history.record_labels_onto(
            "paint",
            "paint, snapped",
            &scene.models[0],
            &before,
            Vec::new(),
        ))
        .unwrap();
        assert_eq!(history.len(), 1, "the snap joined its stroke");
        assert_eq!(history.undo_name(), Some("paint, snapped"));
        history.undo(&mut scene).unwrap();
        assert_eq!(
            scene.models[0].model.labels(),
            &start[..],
            "one undo takes both back"
        );
        history.redo(&mut scene).unwrap();
        assert_eq!(scene.models[0].model.labels(), &labels(2)[..]);

        // The last entry has another name: an entry of its own.
        let before = set(&mut scene, 0);
        (history.record_labels_onto("paint", "snap", &scene.models[0], &before, Vec::new()))
            .unwrap();
        assert_eq!(history.len(), 2);
        // Something to redo: never joined either.
        history.undo(&mut scene).unwrap();
        let before = set(&mut scene, 1);
        (history.record_labels_onto("paint, snapped", "x", &scene.models[0], &before, Vec::new()))
            .unwrap();
        assert_eq!(history.len(), 2);
        assert_eq!(history.undo_name(), Some("x"));
    }

    #[test]
    fn records_swap_back_and_forth() {
        let mut ids = ModelIds::default();
        let mut scene = scene_of_one(&mut ids);
        let mut history = History::default();
        let whole_id = scene.models[0].id;
        let whole_mesh = scene.models[0].model.mesh().clone();
        let parts: Vec<ModelRecord> = (0..2)
            .map(|k| {
                let soup = halfedge::shapes::icosphere(0);
                let (mesh, _) = halfedge::Mesh::from_soup(&soup).unwrap();
                let model = Model::new(format!("part {k}"), Arc::new(mesh));
                ModelRecord::derived(ids.issue(), model, Default::default(), format!("p{k}"))
            })
            .collect();
        let part_ids: Vec<ModelId> = parts.iter().map(|r| r.id).collect();
        let whole: Vec<ModelRecord> = scene.models.splice(0..1, parts).collect();
        history.push(
            "cut",
            Change::Records {
                records: whole,
                now: part_ids.clone(),
            },
        );

        history.undo(&mut scene).unwrap();
        assert_eq!(scene.models.len(), 1);
        assert_eq!(scene.models[0].id, whole_id);
        assert!(Arc::ptr_eq(scene.models[0].model.mesh(), &whole_mesh));
        history.redo(&mut scene).unwrap();
        let now: Vec<ModelId> = scene.models.iter().map(|r| r.id).collect();
        assert_eq!(now, part_ids);
    }

    #[test]
    fn nudges_join_and_the_oldest_entries_go_first() {
        let mut ids = ModelIds::default();
        let mut scene = scene_of_one(&mut ids);
        let id = scene.models[0].id;
        let mut history = History::default();
        let step = |x: f32| Trs {
            translation: glam::Vec3::new(x, 0.0, 0.0),
            ..Trs::default()
        };
        for k in 0..5 {
            history.record_transform("move", id, step(k as f32), step(k as f32 + 1.0));
        }
        assert_eq!(history.len(), 1, "one entry for a run of nudges");
        history.undo(&mut scene).unwrap();
        assert_eq!(scene.models[0].state.trs.translation.x, 0.0);
        history.redo(&mut scene).unwrap();
        assert_eq!(scene.models[0].state.trs.translation.x, 5.0);

        for k in 0..History::MAX_ENTRIES + 10 {
            history.push(
                format!("reset {k}"),
                Change::Transform {
                    id,
                    before: step(1.0),
                    after: step(0.0),
                },
            );
        }
        assert_eq!(history.len(), History::MAX_ENTRIES);
        assert_eq!(
            history.undo_name(),
            Some(format!("reset {}", History::MAX_ENTRIES + 9).as_str())
        );
    }

    #[test]
    fn the_byte_budget_drops_the_oldest_entries_but_keeps_the_last() {
        let mut ids = ModelIds::default();
        let mut scene = scene_of_one(&mut ids);
        let n = scene.models[0].model.labels().len();
        // After the first, each entry relabels 50 faces: 600 bytes. A budget of 1300 holds
        // two.
        let mut history = History::with_limits(100, 1300);
        for k in 0..4u32 {
            let before = scene.models[0].model.labels().to_vec();
            let labels = (0..n)
                .map(|f| Some(if f < 50 { k + 1 } else { 0 }))
                .collect();
            scene.models[0].model.set_labels(labels).unwrap();
            history
                .record_labels(format!("paint {k}"), &scene.models[0], &before, Vec::new())
                .unwrap();
        }
        // The first entry labelled every fuzzy face (80: 960 bytes), the next three 50 faces
        // each; the two oldest went to keep the rest within 1300 bytes.
        assert_eq!(history.len(), 2);
        assert_eq!(history.bytes(), 1200);
        assert_eq!(history.undo_name(), Some("paint 3"));
        // One entry over the budget alone is kept.
        let mut small = History::with_limits(100, 10);
        let before = scene.models[0].model.labels().to_vec();
        scene.models[0].model.set_labels(vec![Some(9); n]).unwrap();
        small
            .record_labels("fill", &scene.models[0], &before, Vec::new())
            .unwrap();
        assert_eq!(small.len(), 1);
        small.undo(&mut scene).unwrap();
        assert_eq!(scene.models[0].model.labels(), &before[..]);
    }

    #[test]
    fn fuzzy_labels_round_trip_through_the_encoding() {
        let labels = [None, Some(0), Some(7), None, Some(u32::MAX - 1)];
        assert_eq!(decode(&encode(&labels)), labels);
        assert_eq!(encode(&labels), [u32::MAX, 0, 7, u32::MAX, u32::MAX - 1]);
    }
}
