//! Correcting a segmentation by hand (issue #17): split a patch between two sets of seed
//! faces, merge patches, paint faces into a patch, and snap boundaries onto the best cut
//! nearby. No GUI here: a window calls these per click or stroke, the `segment edit`
//! command per option.
//!
//! # Contracts
//!
//! - **Labels** are one `u32` per mesh face, any values (a patch is the set of faces of
//!   one label; it need not be connected). Nothing here renumbers them.
//! - **Pure.** Every operation reads the labels and returns an [`Edit`]: the faces it
//!   changes, each with its label before and after, in ascending face order. Applying an
//!   edit redoes it, reverting undoes it, bit for bit; both check that the labels are those
//!   the edit was made from ([`EditError::StaleEdit`]), so an undo stack cannot silently
//!   corrupt a labelling. [`Edit::between`] makes the edit between any two labellings of
//!   one mesh, so a front-end can keep every label change (a decomposition step, a file
//!   opened) as the same kind of record.
//! - **Capacities.** Cuts use the decomposition's own min-cut capacities
//!   `1 / (1 + Ang / avg(Ang))` (`band`) with `params.eta_convex`, so a cut drawn
//!   by hand follows the same concave creases an automatic one does.
//! - **Cost.** Only the faces involved are touched: a split builds the dual graph and the
//!   network of its one patch, a snap that of a band a few rings wide around the boundaries; neither builds
//!   the dual graph of the whole mesh. (A snap averages `Ang` over the whole mesh, one pass
//!   over its edges with nothing stored.)
//! - **Bad input** (labels of the wrong length, a face out of range, a patch no face has, a
//!   seed outside the patch, a face seeding both sides, an empty seed set, zero rings) is an
//!   [`Error`], never a panic.
//!
//! # The operations
//!
//! - [`split`]: the minimum cut between two seed sets within one patch, through the faces
//!   between them: as the hierarchy splits a patch between two representatives, a face is
//!   tied to the nearer seeds unless its distances to the two sets are within ε of even
//!   (Katz & Tal's fuzzy faces), and the cut runs through those. Faces on the first seeds'
//!   side keep the patch's label, those on the second's take a fresh label (one more than
//!   the largest in use). Faces of the patch joined to no seed keep its label; a piece of
//!   the patch holding only second seeds goes to the new label whole.
//! - [`merge`]: every listed patch takes the label of the first.
//! - [`paint`]: the faces given take a patch's label.
//! - [`snap`] and [`snap_near`]: the faces within `rings` rings of the boundaries (of all of
//!   them, or of those near a stroke) are relabelled by the band's minimum cut
//!   (`band::relabel_band`), so a rough boundary, e.g. a painted stroke's edge,
//!   moves onto the concave crease inside the band. A boundary already on the band's best
//!   cut stays where it is.

use crate::band::{Band, BandCutter, Capacities, Side, Tie, relabel_band};
use crate::dijkstra::multi_source;
use crate::dual::{DualGraph, DualMesh};
use crate::error::{EditError, Error, LabelError, MeshError, ParamError, Result};
use crate::params::Params;
use halfedge::Mesh;
use std::collections::{BTreeSet, HashSet};
use std::sync::atomic::AtomicBool;

/// One face's label change.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Change {
    /// The mesh face.
    pub face: u32,
    /// Its label before the edit.
    pub before: u32,
    /// Its label after the edit.
    pub after: u32,
}

/// What an operation changes in a labelling: undo is [`Edit::revert`], redo
/// [`Edit::apply`].
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct Edit {
    num_faces: usize,
    changes: Vec<Change>,
}

impl Edit {
    /// The edit that turns the labelling `before` into `after`: every face whose label
    /// differs, ascending. Fails when the two are not of one length.
    pub fn between(before: &[u32], after: &[u32]) -> Result<Self> {
        if before.len() != after.len() {
            return Err(LabelError::LabelCount {
                what: "the labels after an edit".into(),
                expected: before.len(),
                found: after.len(),
            }
            .into());
        }
        let changes = before
            .iter()
            .zip(after)
            .enumerate()
            .filter(|(_, (b, a))| b != a)
            .map(|(f, (&before, &after))| Change {
                face: f as u32,
                before,
                after,
            })
            .collect();
        Ok(Edit {
            num_faces: before.len(),
            changes,
        })
    }

    /// The changed faces, ascending, each once.
    pub fn changes(&self) -> &[Change] {
        &self.changes
    }

    /// The face count of the labelling it was made for.
    pub fn num_faces(&self) -> usize {
        self.num_faces
    }

    /// Whether it changes nothing.
    pub fn is_empty(&self) -> bool {
        self.changes.is_empty()
    }

    /// Applies it to `labels`, which must be the labels it was made from (or equal to
    /// them); otherwise fails and leaves `labels` as they were.
    pub fn apply(&self, labels: &mut [u32]) -> Result<()> {
        self.check(labels, |c| c.before)?;
        for c in &self.changes {
            labels[c.face as usize] = c.after;
        }
        Ok(())
    }

    /// Undoes it on `labels`, which must be the result of applying it; otherwise fails and
    /// leaves `labels` as they were.
    pub fn revert(&self, labels: &mut [u32]) -> Result<()> {
        self.check(labels, |c| c.after)?;
        for c in &self.changes {
            labels[c.face as usize] = c.before;
        }
        Ok(())
    }

    /// A copy of `labels` with it applied.
    pub fn applied_to(&self, labels: &[u32]) -> Result<Vec<u32>> {
        let mut out = labels.to_vec();
        self.apply(&mut out)?;
        Ok(out)
    }

    fn check(&self, labels: &[u32], expected: impl Fn(&Change) -> u32) -> Result<()> {
        if labels.len() != self.num_faces {
            return Err(LabelError::LabelCount {
                what: "the labels an edit is applied to".into(),
                expected: self.num_faces,
                found: labels.len(),
            }
            .into());
        }
        match self
            .changes
            .iter()
            .find(|c| labels[c.face as usize] != expected(c))
        {
            Some(c) => Err(EditError::StaleEdit {
                face: c.face as usize,
                expected: expected(c),
                found: labels[c.face as usize],
            }
            .into()),
            None => Ok(()),
        }
    }
}

/// Splits `patch` by the minimum cut between the faces `seeds_a` and `seeds_b` within it
/// (see the module docs for where each face goes). Fails on labels of the wrong length, an
/// unknown patch, an empty seed set, a seed out of range or outside the patch, a face in
/// both seed sets, or when no label is left for the new patch.
pub fn split(
    mesh: &Mesh,
    labels: &[u32],
    patch: u32,
    seeds_a: &[u32],
    seeds_b: &[u32],
    params: &Params,
) -> Result<Edit> {
    params.validate()?;
    check_labels(mesh, labels)?;
    let members: Vec<u32> = (0..labels.len() as u32)
        .filter(|&f| labels[f as usize] == patch)
        .collect();
    if members.is_empty() {
        return Err(LabelError::PatchNotFound { patch }.into());
    }
    // The front-ends' rule; seeds in two patches are named by the one outside `patch`.
    match split_patch(labels, seeds_a, seeds_b) {
        Ok(_) | Err(Error::Edit(EditError::SeedsInTwoPatches { .. })) => {}
        Err(e) => return Err(e),
    }
    if let Some(&f) = seeds_a
        .iter()
        .chain(seeds_b)
        .find(|&&f| labels[f as usize] != patch)
    {
        return Err(EditError::SeedOutsidePatch {
            face: f as usize,
            label: labels[f as usize],
            patch,
        }
        .into());
    }
    let fresh = fresh_label(labels)?;
    let ties = seed_ties(mesh, &members, patch, seeds_a, seeds_b, params)?;
    let caps = Capacities::over_faces(mesh, &members, |g| labels[g] == patch, params.eta_convex)?;
    let cut = BandCutter::new(mesh.num_faces()).cut(mesh, &members, &ties, &caps)?;
    let changes = members
        .iter()
        .zip(&cut.sides)
        .filter(|(_, side)| matches!(side, Side::Sink | Side::SinkOnly))
        .map(|(&face, _)| Change {
            face,
            before: patch,
            after: fresh,
        })
        .collect();
    Ok(Edit {
        num_faces: labels.len(),
        changes,
    })
}

/// The triangles of `mesh` (built from an input of `polygons` polygons, whose
/// `face_source` names each triangle's polygon) that come from the polygons `faces`, in
/// ascending order: how a front-end turns the face numbers a user gives (a file's polygons)
/// into the triangles an operation here takes. Fails on a number that is not a polygon
/// ([`MeshError::PolygonOutOfRange`], naming the input as `mesh_name`); a polygon the builder
/// dropped gives no triangle.
pub fn polygon_triangles(
    mesh: &Mesh,
    polygons: usize,
    faces: &[u32],
    mesh_name: &str,
) -> Result<Vec<u32>> {
    let mut wanted = vec![false; polygons];
    for &f in faces {
        if f as usize >= polygons {
            return Err(MeshError::PolygonOutOfRange {
                face: f,
                mesh: mesh_name.to_string(),
                polygons,
            }
            .into());
        }
        wanted[f as usize] = true;
    }
    Ok((0..mesh.num_faces() as u32)
        .filter(|&t| wanted[mesh.face_source()[t as usize] as usize])
        .collect())
}

/// The triangles of polygon `face`, as [`polygon_triangles`], for a seed of a [`split`]:
/// fails too when the builder dropped the polygon ([`MeshError::DroppedPolygon`]), which has no
/// triangle to seed with.
pub fn polygon_seed(mesh: &Mesh, polygons: usize, face: u32, mesh_name: &str) -> Result<Vec<u32>> {
    let triangles = polygon_triangles(mesh, polygons, &[face], mesh_name)?;
    if triangles.is_empty() {
        return Err(MeshError::DroppedPolygon {
            face,
            mesh: mesh_name.to_string(),
        }
        .into());
    }
    Ok(triangles)
}

/// The patch a split between the faces `seeds_a` and `seeds_b` cuts: the one rule that
/// [`split`] and both front-ends check a split by (a front-end before it starts one, to
/// say at once what is wrong with a click or an option). Fails on an empty seed set
/// ([`EditError::EmptySeeds`]), a seed out of range ([`MeshError::FaceOutOfRange`]), a face on both
/// sides ([`EditError::SeedOnBothSides`]: the same face clicked twice) or seeds in two patches
/// ([`EditError::SeedsInTwoPatches`]).
pub fn split_patch(labels: &[u32], seeds_a: &[u32], seeds_b: &[u32]) -> Result<u32> {
    for (seeds, side) in [(seeds_a, "first"), (seeds_b, "second")] {
        if seeds.is_empty() {
            return Err(EditError::EmptySeeds { side }.into());
        }
        for &f in seeds {
            check_face(labels, f)?;
        }
    }
    let first: HashSet<u32> = seeds_a.iter().copied().collect();
    if let Some(&f) = seeds_b.iter().find(|f| first.contains(f)) {
        return Err(EditError::SeedOnBothSides { face: f as usize }.into());
    }
    let first = seeds_a[0];
    let patch = labels[first as usize];
    match seeds_a
        .iter()
        .chain(seeds_b)
        .find(|&&f| labels[f as usize] != patch)
    {
        Some(&second) => Err(EditError::SeedsInTwoPatches {
            first: first as usize,
            first_patch: patch,
            second: second as usize,
            second_patch: labels[second as usize],
        }
        .into()),
        None => Ok(patch),
    }
}

/// The ties of a split's network, one per face of `members` (the patch's faces,
/// ascending): as in the hierarchy's binary split with the seed sets as representatives,
/// a face is tied to the first seeds when `t = d_A / (d_A + d_B) < 0.5 − ε` and to the
/// second when `t > 0.5 + ε`, `d_A` and `d_B` its distances to the nearest seed of each set
/// over the patch's own dual graph ([`DualGraph`], arc length
/// `δ·Geod/avg(Geod) + (1 − δ)·Ang/avg(Ang)`); the faces between stay free (Katz & Tal's
/// fuzzy faces, `|P_A − P_B| ≤ 2ε`), and the seeds are tied to their side. Tying the seeds
/// alone would let the cut close around a seed face, three arcs, rather than cross the
/// patch.
fn seed_ties(
    mesh: &Mesh,
    members: &[u32],
    patch: u32,
    seeds_a: &[u32],
    seeds_b: &[u32],
    params: &Params,
) -> Result<Vec<Tie>> {
    // The patch as a mesh of its own, so that its dual graph is built for its faces only.
    let mut vertex = vec![u32::MAX; mesh.num_vertices()];
    let mut positions = Vec::new();
    let triangles: Vec<[u32; 3]> = members
        .iter()
        .map(|&f| {
            mesh.triangles()[f as usize].map(|v| {
                let slot = &mut vertex[v as usize];
                if *slot == u32::MAX {
                    *slot = positions.len() as u32;
                    positions.push(mesh.positions()[v as usize]);
                }
                *slot
            })
        })
        .collect();
    let (sub, _) = Mesh::from_triangles(positions, &triangles)
        .map_err(|source| MeshError::PatchMesh { patch, source })?;
    // The patch alone is an open surface that bounds no volume, so its shape diameter is
    // not its thickness in the model: its arcs are measured by distance and bending alone.
    let params = &Params {
        thickness_weight: 0.0,
        ..params.clone()
    };
    let graph = DualGraph::whole(&DualMesh::new(&sub, params), params).graph;
    // Sub-mesh face `i` is patch face `members[face_source[i]]`; a face the builder dropped
    // (zero area) has no distances and stays free.
    let mut sub_of = vec![u32::MAX; members.len()];
    for (i, &m) in sub.face_source().iter().enumerate() {
        sub_of[m as usize] = i as u32;
    }
    let index = |f: &u32| members.binary_search(f).ok();
    let sources = |seeds: &[u32]| -> Vec<u32> {
        seeds
            .iter()
            .filter_map(index)
            .map(|m| sub_of[m])
            .filter(|&i| i != u32::MAX)
            .collect()
    };
    let (d_a, _) = multi_source(&graph, &sources(seeds_a));
    let (d_b, _) = multi_source(&graph, &sources(seeds_b));
    let eps = params.epsilon;
    let mut ties: Vec<Tie> = sub_of
        .iter()
        .map(|&i| {
            let Some((&a, &b)) = d_a.get(i as usize).zip(d_b.get(i as usize)) else {
                return Tie::Free;
            };
            let t = match (a.is_finite(), b.is_finite()) {
                (true, true) if a + b > 0.0 => a / (a + b),
                (true, false) => 0.0,
                (false, true) => 1.0,
                _ => 0.5,
            };
            if t < 0.5 - eps {
                Tie::Source
            } else if t > 0.5 + eps {
                Tie::Sink
            } else {
                Tie::Free
            }
        })
        .collect();
    for (seeds, tie) in [(seeds_a, Tie::Source), (seeds_b, Tie::Sink)] {
        for m in seeds.iter().filter_map(index) {
            ties[m] = tie;
        }
    }
    Ok(ties)
}

/// Merges `patches`: every face of one of them takes the label of the first. Fails when
/// the list is empty or names a patch no face has.
pub fn merge(labels: &[u32], patches: &[u32]) -> Result<Edit> {
    let Some(&target) = patches.first() else {
        return Err(EditError::NoPatches.into());
    };
    let present: HashSet<u32> = labels.iter().copied().collect();
    if let Some(&patch) = patches.iter().find(|p| !present.contains(p)) {
        return Err(LabelError::PatchNotFound { patch }.into());
    }
    let others: BTreeSet<u32> = patches.iter().copied().filter(|&p| p != target).collect();
    let changes = labels
        .iter()
        .enumerate()
        .filter(|(_, l)| others.contains(l))
        .map(|(f, &before)| Change {
            face: f as u32,
            before,
            after: target,
        })
        .collect();
    Ok(Edit {
        num_faces: labels.len(),
        changes,
    })
}

/// Paints `faces` (in any order, repeats allowed) into `patch`. Fails on a face out of
/// range or a patch no face has.
pub fn paint(labels: &[u32], faces: &[u32], patch: u32) -> Result<Edit> {
    for &f in faces {
        check_face(labels, f)?;
    }
    if !labels.contains(&patch) {
        return Err(LabelError::PatchNotFound { patch }.into());
    }
    let painted: BTreeSet<u32> = faces.iter().copied().collect();
    let changes = painted
        .into_iter()
        .filter(|&f| labels[f as usize] != patch)
        .map(|face| Change {
            face,
            before: labels[face as usize],
            after: patch,
        })
        .collect();
    Ok(Edit {
        num_faces: labels.len(),
        changes,
    })
}

/// Moves every boundary of `labels` onto the minimum cut within `rings` rings of it (see
/// the module docs). Fails on labels of the wrong length or zero rings.
pub fn snap(mesh: &Mesh, labels: &[u32], rings: usize, params: &Params) -> Result<Edit> {
    snap_band(mesh, labels, None, rings, params)
}

/// [`snap`] for the boundaries within `rings` rings of the faces of `stroke` only (e.g.
/// the faces a brush just painted). Fails also on a stroke face out of range.
pub fn snap_near(
    mesh: &Mesh,
    labels: &[u32],
    stroke: &[u32],
    rings: usize,
    params: &Params,
) -> Result<Edit> {
    snap_band(mesh, labels, Some(stroke), rings, params)
}

fn snap_band(
    mesh: &Mesh,
    labels: &[u32],
    stroke: Option<&[u32]>,
    rings: usize,
    params: &Params,
) -> Result<Edit> {
    params.validate()?;
    check_labels(mesh, labels)?;
    if rings == 0 {
        return Err(ParamError::InvalidParameter {
            name: "rings",
            value: "0".into(),
            reason: "a snapping band needs at least 1 ring".to_string(),
        }
        .into());
    }
    for &f in stroke.unwrap_or_default() {
        check_face(labels, f)?;
    }
    let band = Band::around_boundaries(mesh, labels, stroke, rings)?;
    let mut after = labels.to_vec();
    if !band.is_empty() {
        let caps = Capacities::over_mesh(mesh, params.eta_convex);
        let mut cutter = BandCutter::new(mesh.num_faces());
        relabel_band(
            mesh,
            &mut after,
            &band,
            &caps,
            &mut cutter,
            &AtomicBool::new(false),
            &mut |_| {},
        )?;
    }
    Edit::between(labels, &after)
}

fn check_labels(mesh: &Mesh, labels: &[u32]) -> Result<()> {
    if labels.len() != mesh.num_faces() {
        return Err(LabelError::LabelCount {
            what: "the labels being edited".into(),
            expected: mesh.num_faces(),
            found: labels.len(),
        }
        .into());
    }
    Ok(())
}

fn check_face(labels: &[u32], f: u32) -> Result<()> {
    if f as usize >= labels.len() {
        return Err(MeshError::FaceOutOfRange {
            face: f as usize,
            num_faces: labels.len(),
        }
        .into());
    }
    Ok(())
}

/// One more than the largest label in use.
fn fresh_label(labels: &[u32]) -> Result<u32> {
    let max = labels.iter().copied().max().unwrap_or(0);
    max.checked_add(1)
        .ok_or(Error::Edit(EditError::NoFreshLabel { max }))
}

#[cfg(test)]
mod tests {
    use super::*;
    use halfedge::shapes;

    fn grid(nx: usize, ny: usize) -> Mesh {
        Mesh::from_soup(&shapes::grid(nx, ny)).expect("grid").0
    }

    #[test]
    fn merge_takes_the_first_label() {
        let labels = [3, 1, 2, 1, 5, 2];
        let edit = merge(&labels, &[2, 1]).expect("merges");
        assert_eq!(edit.applied_to(&labels).expect("fits"), [3, 2, 2, 2, 5, 2]);
        assert_eq!(
            edit.changes(),
            &[
                Change {
                    face: 1,
                    before: 1,
                    after: 2
                },
                Change {
                    face: 3,
                    before: 1,
                    after: 2
                }
            ]
        );
        // One patch, or a patch named twice: nothing to do.
        assert!(merge(&labels, &[5]).expect("merges").is_empty());
        assert!(merge(&labels, &[5, 5]).expect("merges").is_empty());
        assert!(matches!(
            merge(&labels, &[]),
            Err(Error::Edit(EditError::NoPatches))
        ));
        assert!(matches!(
            merge(&labels, &[1, 4]),
            Err(Error::Labels(LabelError::PatchNotFound { patch: 4 }))
        ));
    }

    #[test]
    fn paint_sets_the_faces_given_once_each() {
        let labels = [0, 0, 1, 1, 2];
        let edit = paint(&labels, &[4, 0, 4, 2], 1).expect("paints");
        assert_eq!(edit.applied_to(&labels).expect("fits"), [1, 0, 1, 1, 1]);
        assert_eq!(
            edit.changes().iter().map(|c| c.face).collect::<Vec<_>>(),
            [0, 4]
        );
        assert!(paint(&labels, &[], 2).expect("paints").is_empty());
        assert!(matches!(
            paint(&labels, &[1, 5], 2),
            Err(Error::Mesh(MeshError::FaceOutOfRange {
                face: 5,
                num_faces: 5
            }))
        ));
        assert!(matches!(
            paint(&labels, &[1], 7),
            Err(Error::Labels(LabelError::PatchNotFound { patch: 7 }))
        ));
    }

    #[test]
    fn an_edit_reverts_bit_for_bit_and_refuses_other_labels() {
        let labels = vec![7, 7, 8, 9];
        let edit = paint(&labels, &[0, 3], 8).expect("paints");
        let mut current = labels.clone();
        edit.apply(&mut current).expect("fits");
        assert_eq!(current, [8, 7, 8, 8]);
        // Applying twice is refused: face 0 no longer holds its label before.
        assert!(matches!(
            edit.apply(&mut current),
            Err(Error::Edit(EditError::StaleEdit {
                face: 0,
                expected: 7,
                found: 8
            }))
        ));
        assert_eq!(current, [8, 7, 8, 8]);
        edit.revert(&mut current).expect("fits");
        assert_eq!(current, labels);
        assert!(matches!(
            edit.revert(&mut current),
            Err(Error::Edit(EditError::StaleEdit { face: 0, .. }))
        ));
        assert!(matches!(
            edit.apply(&mut [7, 7, 8]),
            Err(Error::Labels(LabelError::LabelCount { .. }))
        ));
    }

    #[test]
    fn between_lists_the_changed_faces_and_undoes_to_the_first_labels() {
        let before = [5, 5, 2, 9, 2];
        let after = [5, 3, 2, 2, 2];
        let edit = Edit::between(&before, &after).expect("same length");
        assert_eq!(
            edit.changes(),
            &[
                Change {
                    face: 1,
                    before: 5,
                    after: 3
                },
                Change {
                    face: 3,
                    before: 9,
                    after: 2
                }
            ]
        );
        assert_eq!(edit.num_faces(), 5);
        assert_eq!(edit.applied_to(&before).expect("fits"), after);
        let mut labels = after.to_vec();
        edit.revert(&mut labels).expect("fits");
        assert_eq!(labels, before);
        assert!(Edit::between(&before, &before).expect("same").is_empty());
        assert!(matches!(
            Edit::between(&before, &after[1..]),
            Err(Error::Labels(LabelError::LabelCount {
                expected: 5,
                found: 4,
                ..
            }))
        ));
    }

    #[test]
    fn split_of_a_flat_strip_gives_each_seed_its_side() {
        // A 6 × 1 strip (12 faces in a row); all capacities 1, so every cut between the
        // seeds costs 1 and the cut is one arc. Whatever the arc, the first seed keeps
        // label 4 and the second takes 5 (one more than the largest label, 4).
        let mesh = grid(6, 1);
        let n = mesh.num_faces();
        let order = strip_order(&mesh);
        let labels = vec![4u32; n];
        let (a, b) = (order[0], order[n - 1]);
        let edit = split(&mesh, &labels, 4, &[a], &[b], &Params::default()).expect("splits");
        let after = edit.applied_to(&labels).expect("fits");
        assert_eq!((after[a as usize], after[b as usize]), (4, 5));
        // One arc is cut: along the strip the labels change once, inside the middle fifth
        // of the way between the seeds (the fuzzy faces: face i of 0..11 is about i / 11 of
        // the way, so faces 5 and 6 are free and the change is after face 4, 5 or 6).
        let along: Vec<u32> = order.iter().map(|&f| after[f as usize]).collect();
        let changes: Vec<usize> = (0..n - 1).filter(|&i| along[i] != along[i + 1]).collect();
        assert_eq!(changes.len(), 1, "{along:?}");
        assert!((4..=6).contains(&changes[0]), "{along:?}");
        assert!(edit.changes().iter().all(|c| c.before == 4 && c.after == 5));
    }

    #[test]
    fn split_between_two_corners_crosses_the_patch_rather_than_circling_a_seed() {
        // On a flat 8 × 8 grid every arc has capacity 1, so a cut around a corner seed (one
        // or two arcs) would be the cheapest of all; the fuzzy band keeps the cut between
        // 0.4 and 0.6 of the way from one seed to the other, so each side holds about half.
        let mesh = grid(8, 8);
        let n = mesh.num_faces();
        let corner = |x: f32, y: f32| {
            (0..n as u32)
                .min_by(|&a, &b| {
                    let d = |f| {
                        (mesh.face_centroid(halfedge::FaceId(f)) - glam::Vec3::new(x, y, 0.0))
                            .length()
                    };
                    d(a).total_cmp(&d(b))
                })
                .expect("faces")
        };
        let (a, b) = (corner(0.0, 0.0), corner(1.0, 1.0));
        let labels = vec![0u32; n];
        let edit = split(&mesh, &labels, 0, &[a], &[b], &Params::default()).expect("splits");
        let moved = edit.changes().len();
        assert!(
            (n * 3 / 10..=n * 7 / 10).contains(&moved),
            "{moved} of {n} faces on the second side"
        );
    }

    #[test]
    fn split_stays_inside_its_patch() {
        // Strip of 12 faces: the first 4 are patch 0, the rest patch 1. Splitting patch 1
        // between its ends changes no face of patch 0.
        let mesh = grid(6, 1);
        let order = strip_order(&mesh);
        let mut labels = vec![1u32; 12];
        for &f in &order[..4] {
            labels[f as usize] = 0;
        }
        let edit = split(
            &mesh,
            &labels,
            1,
            &[order[4]],
            &[order[11]],
            &Params::default(),
        )
        .expect("splits");
        let after = edit.applied_to(&labels).expect("fits");
        for &f in &order[..4] {
            assert_eq!(after[f as usize], 0);
        }
        assert_eq!(
            (after[order[4] as usize], after[order[11] as usize]),
            (1, 2)
        );
    }

    #[test]
    fn a_split_between_two_faces_is_checked_by_one_rule() {
        let labels = [0, 0, 1, 1];
        assert_eq!(split_patch(&labels, &[2], &[3]).unwrap(), 1);
        let e = split_patch(&labels, &[1], &[1]).unwrap_err();
        assert!(matches!(
            e,
            Error::Edit(EditError::SeedOnBothSides { face: 1 })
        ));
        assert!(e.to_string().contains("two different faces"), "{e}");
        let e = split_patch(&labels, &[0], &[3]).unwrap_err();
        assert_eq!(
            e.to_string(),
            "face 0 is in patch 0 and face 3 in patch 1; a split cuts one patch (merge or \
             paint to move faces between patches)"
        );
        assert!(matches!(
            split_patch(&labels, &[0], &[4]),
            Err(Error::Mesh(MeshError::FaceOutOfRange { face: 4, .. }))
        ));
        assert!(matches!(
            split_patch(&labels, &[0], &[]),
            Err(Error::Edit(EditError::EmptySeeds { side: "second" }))
        ));
    }

    #[test]
    fn bad_splits_are_errors() {
        let mesh = grid(2, 2);
        let n = mesh.num_faces();
        let mut labels = vec![0u32; n];
        labels[n - 1] = 1;
        let p = Params::default();
        let err = |r: Result<Edit>| r.expect_err("must fail");
        assert!(matches!(
            err(split(&mesh, &labels, 0, &[0], &[n as u32 - 1], &p)),
            Error::Edit(EditError::SeedOutsidePatch {
                label: 1,
                patch: 0,
                ..
            })
        ));
        assert!(matches!(
            err(split(&mesh, &labels, 0, &[0, 1], &[2, 1], &p)),
            Error::Edit(EditError::SeedOnBothSides { face: 1 })
        ));
        assert!(matches!(
            err(split(&mesh, &labels, 0, &[], &[1], &p)),
            Error::Edit(EditError::EmptySeeds { side: "first" })
        ));
        assert!(matches!(
            err(split(&mesh, &labels, 0, &[1], &[], &p)),
            Error::Edit(EditError::EmptySeeds { side: "second" })
        ));
        assert!(matches!(
            err(split(&mesh, &labels, 3, &[0], &[1], &p)),
            Error::Labels(LabelError::PatchNotFound { patch: 3 })
        ));
        assert!(matches!(
            err(split(&mesh, &labels, 0, &[0], &[100], &p)),
            Error::Mesh(MeshError::FaceOutOfRange { face: 100, .. })
        ));
        assert!(matches!(
            err(split(&mesh, &labels[1..], 0, &[0], &[1], &p)),
            Error::Labels(LabelError::LabelCount { .. })
        ));
        let mut full = vec![0u32; n];
        full[n - 1] = u32::MAX;
        assert!(matches!(
            err(split(&mesh, &full, 0, &[0], &[1], &p)),
            Error::Edit(EditError::NoFreshLabel { max: u32::MAX })
        ));
        let bad = Params {
            eta_convex: 0.0,
            ..Default::default()
        };
        assert!(matches!(
            err(split(&mesh, &labels, 0, &[0], &[1], &bad)),
            Error::Params(ParamError::InvalidParameter { .. })
        ));
    }

    #[test]
    fn bad_snaps_are_errors_and_a_single_patch_has_nothing_to_snap() {
        let mesh = grid(2, 2);
        let n = mesh.num_faces();
        let labels = vec![0u32; n];
        let p = Params::default();
        assert!(snap(&mesh, &labels, 3, &p).expect("snaps").is_empty());
        assert!(matches!(
            snap(&mesh, &labels, 0, &p),
            Err(Error::Params(ParamError::InvalidParameter {
                name: "rings",
                ..
            }))
        ));
        assert!(matches!(
            snap(&mesh, &labels[1..], 2, &p),
            Err(Error::Labels(LabelError::LabelCount { .. }))
        ));
        assert!(matches!(
            snap_near(&mesh, &labels, &[n as u32], 2, &p),
            Err(Error::Mesh(MeshError::FaceOutOfRange { .. }))
        ));
    }

    /// The faces of a one-row strip from its left end to its right.
    fn strip_order(mesh: &Mesh) -> Vec<u32> {
        let mut order: Vec<u32> = (0..mesh.num_faces() as u32).collect();
        order.sort_by(|&a, &b| {
            let ca = mesh.face_centroid(halfedge::FaceId(a)).x;
            let cb = mesh.face_centroid(halfedge::FaceId(b)).x;
            ca.total_cmp(&cb)
        });
        order
    }
    #[test]
    fn polygon_numbers_become_their_triangles() {
        use glam::Vec3;
        // A triangle (polygon 0), a quad (1: two triangles) and a polygon repeating a
        // vertex (2: dropped by the builder).
        let mut soup = halfedge::PolygonSoup::from_triangles(
            vec![
                Vec3::new(0.0, 0.0, 0.0),
                Vec3::new(1.0, 0.0, 0.0),
                Vec3::new(0.0, 1.0, 0.0),
                Vec3::new(1.0, 1.0, 0.0),
                Vec3::new(0.5, 2.0, 0.0),
            ],
            &[[0, 1, 2]],
        );
        soup.push_polygon(&[1, 3, 4, 2]);
        soup.push_polygon(&[0, 0, 1]);
        let (mesh, _) = Mesh::from_soup(&soup).unwrap();
        assert_eq!(mesh.face_source(), &[0, 1, 1]);
        assert_eq!(
            polygon_triangles(&mesh, 3, &[1], "m.obj").unwrap(),
            vec![1, 2]
        );
        assert_eq!(
            polygon_triangles(&mesh, 3, &[1, 0], "m.obj").unwrap(),
            vec![0, 1, 2]
        );
        assert_eq!(
            polygon_triangles(&mesh, 3, &[2], "m.obj").unwrap(),
            Vec::<u32>::new()
        );
        assert_eq!(polygon_seed(&mesh, 3, 0, "m.obj").unwrap(), vec![0]);
        assert_eq!(
            polygon_triangles(&mesh, 3, &[0, 3], "m.obj")
                .unwrap_err()
                .to_string(),
            "face 3 is out of range: m.obj has 3 faces (numbered from 0)"
        );
        assert_eq!(
            polygon_seed(&mesh, 3, 2, "m.obj").unwrap_err().to_string(),
            "face 2 of m.obj has no triangle in the mesh built from it (it repeats a vertex \
             or duplicates an earlier face): choose another face"
        );
    }
}
