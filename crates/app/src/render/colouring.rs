//! Patch colours: a greedy colouring of the patch adjacency graph with the palette's slots, so
//! that touching patches never share a colour.
//!
//! # The graph
//!
//! One node per label. Two labels are adjacent when a mesh edge has a face of each on its two
//! sides, or when both touch one connected region of fuzzy (unlabelled) faces: the fuzzy band
//! between two patches is where their boundary will run once it is assigned, so the colours
//! chosen before a Partition are still right after it.
//!
//! # The colouring
//!
//! Patches are visited in the order of their lowest face index; each takes, of the slots none
//! of its already coloured neighbours has, the lowest of those fewest patches have so far. So
//! up to sixteen patches all differ, and beyond that a colour is used again only on patches
//! that do not touch. That order depends on the partition only, not
//! on the numbers its labels carry, so the same patches get the same colours whoever numbered
//! them: the window, `segment`'s coloured PLY and its PNG agree. Every two colours of the
//! palette are at least [`MIN_PALETTE_DELTA_E`](super::palette::MIN_PALETTE_DELTA_E) apart, so
//! touching patches are too (a patch with sixteen or more neighbours, where no free slot is
//! left, takes the slot its fewest neighbours have).
//!
//! [`colour_patches`] can keep earlier colours: a label that had a slot keeps it while no
//! neighbour visited before it has taken it, so a step that changes a few patches (Increment
//! k, a hand edit) leaves the others as they were. Labels that keep a slot are visited first.

use halfedge::Mesh;

use super::palette::{PATCH_PALETTE, slot_colour, slot_colour_bytes};

/// The palette slot of each label of a labelling: see the module documentation.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct PatchColours {
    /// The labels coloured, ascending.
    labels: Vec<u32>,
    /// The slot of each, beside it.
    slots: Vec<u32>,
}

impl PatchColours {
    /// Colours given by hand: slot `slot` for label `label`, for each pair (a later pair for
    /// the same label wins).
    pub fn from_pairs(pairs: impl IntoIterator<Item = (u32, u32)>) -> Self {
        let mut pairs: Vec<(u32, u32)> = pairs.into_iter().collect();
        // Stable, so the last pair of a label comes last among its equals.
        pairs.sort_by_key(|&(l, _)| l);
        let mut out = Self::default();
        for (label, slot) in pairs {
            if out.labels.last() == Some(&label) {
                if let Some(s) = out.slots.last_mut() {
                    *s = slot;
                }
            } else {
                out.labels.push(label);
                out.slots.push(slot);
            }
        }
        out
    }

    /// The slot of `label`, if it has one.
    pub fn slot(&self, label: u32) -> Option<u32> {
        self.labels
            .binary_search(&label)
            .ok()
            .map(|i| self.slots[i])
    }

    /// The display colour (sRGB in [0, 1]) of a face of label `label`: its slot's colour, or
    /// the fuzzy grey for `None` and for a label without a slot.
    pub fn colour(&self, label: Option<u32>) -> [f32; 3] {
        slot_colour(label.and_then(|l| self.slot(l)))
    }

    /// [`PatchColours::colour`] as 8-bit sRGB: swatches and coloured files.
    pub fn colour_bytes(&self, label: Option<u32>) -> [u8; 3] {
        slot_colour_bytes(label.and_then(|l| self.slot(l)))
    }

    /// `(label, slot)` of every coloured label, by label.
    pub fn pairs(&self) -> impl Iterator<Item = (u32, u32)> + '_ {
        self.labels.iter().copied().zip(self.slots.iter().copied())
    }
}

/// The labels that touch each label, through an edge or through a region of fuzzy faces
/// (see the module documentation): `(labels, neighbours)`, the labels present ascending and
/// the neighbours of each as indices into them, ascending. `labels` has one entry per face
/// of `mesh`.
pub fn patch_adjacency(mesh: &Mesh, labels: &[Option<u32>]) -> (Vec<u32>, Vec<Vec<u32>>) {
    let mut present: Vec<u32> = labels.iter().flatten().copied().collect();
    present.sort_unstable();
    present.dedup();
    let index = |l: u32| present.binary_search(&l).ok().map(|i| i as u32);
    let dense: Vec<Option<u32>> = labels.iter().map(|l| l.and_then(index)).collect();

    // Fuzzy regions: union-find over fuzzy faces joined by an edge.
    let nf = labels.len().min(mesh.num_faces());
    let mut parent: Vec<u32> = (0..nf as u32).collect();
    fn root(parent: &mut [u32], mut x: u32) -> u32 {
        while parent[x as usize] != x {
            let up = parent[parent[x as usize] as usize];
            parent[x as usize] = up;
            x = up;
        }
        x
    }
    let mut pairs: Vec<(u32, u32)> = Vec::new();
    let mut touching: Vec<(u32, u32)> = Vec::new();
    for h in mesh.edges() {
        let Some(o) = mesh.opposite(h) else {
            continue;
        };
        let (a, b) = (mesh.face(h).idx(), mesh.face(o).idx());
        if a >= nf || b >= nf {
            continue;
        }
        match (dense[a], dense[b]) {
            (Some(x), Some(y)) if x != y => pairs.push((x.min(y), x.max(y))),
            (Some(_), Some(_)) => {}
            (None, None) => {
                let (ra, rb) = (root(&mut parent, a as u32), root(&mut parent, b as u32));
                if ra != rb {
                    parent[ra.max(rb) as usize] = ra.min(rb);
                }
            }
            (Some(x), None) => touching.push((b as u32, x)),
            (None, Some(y)) => touching.push((a as u32, y)),
        }
    }
    // Every two labels that touch one fuzzy region are adjacent.
    let mut by_region: Vec<(u32, u32)> = touching
        .into_iter()
        .map(|(f, l)| (root(&mut parent, f), l))
        .collect();
    by_region.sort_unstable();
    by_region.dedup();
    for group in by_region.chunk_by(|a, b| a.0 == b.0) {
        for (i, &(_, x)) in group.iter().enumerate() {
            for &(_, y) in &group[i + 1..] {
                pairs.push((x.min(y), x.max(y)));
            }
        }
    }
    pairs.sort_unstable();
    pairs.dedup();
    let mut neighbours = vec![Vec::new(); present.len()];
    for (x, y) in pairs {
        neighbours[x as usize].push(y);
        neighbours[y as usize].push(x);
    }
    for n in &mut neighbours {
        n.sort_unstable();
    }
    (present, neighbours)
}

/// Colours the patches of `labels` (one per face of `mesh`; `None` fuzzy): see the module
/// documentation. With `keep`, a label keeps the slot it has there while that slot is still
/// free of its neighbours.
pub fn colour_patches(
    mesh: &Mesh,
    labels: &[Option<u32>],
    keep: Option<&PatchColours>,
) -> PatchColours {
    let (present, neighbours) = patch_adjacency(mesh, labels);
    let mut first_face = vec![usize::MAX; present.len()];
    for (f, l) in labels.iter().enumerate() {
        if let Some(i) = l.and_then(|l| present.binary_search(&l).ok())
            && first_face[i] == usize::MAX
        {
            first_face[i] = f;
        }
    }
    let kept = |i: usize| keep.and_then(|k| k.slot(present[i]));
    let mut order: Vec<usize> = (0..present.len()).collect();
    order.sort_by_key(|&i| (kept(i).is_none(), first_face[i]));

    let n_slots = PATCH_PALETTE.len();
    let mut slots: Vec<Option<u32>> = vec![None; present.len()];
    let mut used = vec![0u32; n_slots];
    let mut taken = vec![0u32; n_slots];
    for i in order {
        used.fill(0);
        for &j in &neighbours[i] {
            if let Some(s) = slots[j as usize] {
                used[s as usize % n_slots] += 1;
            }
        }
        let slot = match kept(i) {
            Some(s) if used[s as usize % n_slots] == 0 => s % n_slots as u32,
            // Of the slots free of neighbours, the one fewest patches have; with none free
            // (sixteen neighbours or more), the one the fewest neighbours have.
            _ => (0..n_slots)
                .min_by_key(|&s| (used[s], taken[s]))
                .map_or(0, |s| s as u32),
        };
        taken[slot as usize] += 1;
        slots[i] = Some(slot);
    }
    PatchColours {
        labels: present,
        slots: slots.into_iter().map(|s| s.unwrap_or(0)).collect(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::render::palette::{MIN_PALETTE_DELTA_E, delta_e};
    use glam::Vec3;

    /// A strip of `n` unit squares along x, two triangles each: square `i` has faces
    /// `2i` and `2i + 1`, and touches squares `i − 1` and `i + 1` only.
    fn strip(n: usize) -> Mesh {
        let mut positions = Vec::new();
        for i in 0..=n {
            positions.push(Vec3::new(i as f32, 0.0, 0.0));
            positions.push(Vec3::new(i as f32, 1.0, 0.0));
        }
        let mut triangles = Vec::new();
        for i in 0..n as u32 {
            let (a, b, c, d) = (2 * i, 2 * i + 2, 2 * i + 3, 2 * i + 1);
            triangles.push([a, b, c]);
            triangles.push([a, c, d]);
        }
        Mesh::from_triangles(positions, &triangles).unwrap().0
    }

    fn squares(labels: &[Option<u32>]) -> Vec<Option<u32>> {
        labels.iter().flat_map(|&l| [l, l]).collect()
    }

    #[test]
    fn a_strip_takes_distinct_slots_and_the_numbers_do_not_matter() {
        let mesh = strip(4);
        // Patches A B C D in a row, visited from the left: with slots to spare, all differ.
        let labels = squares(&[Some(7), Some(3), Some(9), Some(1)]);
        let colours = colour_patches(&mesh, &labels, None);
        let slot = |l| colours.slot(l).unwrap();
        assert_eq!([slot(7), slot(3), slot(9), slot(1)], [0, 1, 2, 3]);
        // The same partition numbered otherwise gets the same colours, square by square.
        let renumbered = squares(&[Some(0), Some(1), Some(2), Some(3)]);
        let again = colour_patches(&mesh, &renumbered, None);
        assert_eq!(
            (0..4).map(|l| again.slot(l).unwrap()).collect::<Vec<_>>(),
            [0, 1, 2, 3]
        );
        assert_eq!(colours.slot(5), None);
        assert_eq!(colours.colour_bytes(Some(5)), slot_colour_bytes(None));
    }

    #[test]
    fn patches_across_a_fuzzy_band_are_neighbours() {
        let mesh = strip(5);
        // A, fuzzy, B: A and B touch only through the fuzzy square, yet differ.
        let labels = squares(&[Some(0), None, Some(1), Some(1), Some(0)]);
        let (present, neighbours) = patch_adjacency(&mesh, &labels);
        assert_eq!(present, [0, 1]);
        assert_eq!(neighbours, [vec![1], vec![0]]);
        let colours = colour_patches(&mesh, &labels, None);
        assert_ne!(colours.slot(0), colours.slot(1));
        // Two fuzzy regions, each touching one label only, join nothing.
        let apart = squares(&[Some(0), None, Some(0), None, Some(1)]);
        let (_, neighbours) = patch_adjacency(&mesh, &apart);
        assert_eq!(
            neighbours,
            [vec![1], vec![0]],
            "0 and 1 touch by an edge only"
        );
    }

    #[test]
    fn kept_colours_stay_where_they_are_still_free() {
        let mesh = strip(3);
        let before = PatchColours::from_pairs([(0, 5), (1, 9), (2, 5)]);
        let labels = squares(&[Some(0), Some(1), Some(2)]);
        assert_eq!(colour_patches(&mesh, &labels, Some(&before)), before);
        // Label 1 now takes square 2 too: 1 and 2 are gone apart, 0 keeps 5, 1 keeps 9.
        let merged = squares(&[Some(0), Some(1), Some(1)]);
        let after = colour_patches(&mesh, &merged, Some(&before));
        assert_eq!(after.pairs().collect::<Vec<_>>(), [(0, 5), (1, 9)]);
        // A kept slot a neighbour has already taken is given up: both wanted 5.
        let clash = PatchColours::from_pairs([(0, 5), (1, 5)]);
        let two = squares(&[Some(0), Some(1), Some(1)]);
        let resolved = colour_patches(&mesh, &two, Some(&clash));
        // Label 1 takes the lowest slot no patch has yet.
        assert_eq!(resolved.pairs().collect::<Vec<_>>(), [(0, 5), (1, 0)]);
    }

    /// A disc of `n` patches in a ring around a centre: the inner fan (faces `0..n`) around
    /// the centre vertex, then a ring of quads (two triangles each) outside it; the fan's
    /// face `i` and the quad `i` share an edge, and the quads `i` and `i + 1` share one.
    fn ring(n: u32) -> Mesh {
        let mut positions = vec![Vec3::ZERO];
        for radius in [1.0f32, 2.0] {
            for i in 0..n {
                let a = i as f32 / n as f32 * std::f32::consts::TAU;
                positions.push(Vec3::new(radius * a.cos(), radius * a.sin(), 0.0));
            }
        }
        let inner = |i: u32| 1 + i % n;
        let outer = |i: u32| 1 + n + i % n;
        let mut triangles: Vec<[u32; 3]> = (0..n).map(|i| [0, inner(i), inner(i + 1)]).collect();
        for i in 0..n {
            triangles.push([inner(i), outer(i), outer(i + 1)]);
            triangles.push([inner(i), outer(i + 1), inner(i + 1)]);
        }
        Mesh::from_triangles(positions, &triangles).unwrap().0
    }

    #[test]
    fn a_ring_of_patches_touching_ones_differ() {
        let n = 24;
        let mesh = ring(n);
        // The fan is one patch (label n) touching every quad of the ring; quad i is label i.
        let mut labels: Vec<Option<u32>> = vec![Some(n); n as usize];
        labels.extend((0..n).flat_map(|i| [Some(i), Some(i)]));
        let colours = colour_patches(&mesh, &labels, None);
        let (present, neighbours) = patch_adjacency(&mesh, &labels);
        assert_eq!(
            neighbours[n as usize].len(),
            n as usize,
            "the fan touches every quad"
        );
        assert_eq!(colours.slot(n), Some(0), "the fan comes first");
        for (i, ns) in neighbours.iter().enumerate() {
            for &j in ns {
                let (a, b) = (
                    colours.colour_bytes(Some(present[i])),
                    colours.colour_bytes(Some(present[j as usize])),
                );
                assert!(delta_e(a, b) >= MIN_PALETTE_DELTA_E, "{a:?} {b:?}");
            }
        }
        // Around the ring: 1, 2, ..., 15 after the fan's 0, all the palette has; then colours
        // come again, never the fan's (the loop above checks the rest).
        let ring: Vec<u32> = (0..n).map(|l| colours.slot(l).unwrap()).collect();
        assert_eq!(ring[..15], (1..16).collect::<Vec<_>>()[..]);
        assert!(
            ring.iter().all(|&s| s != 0),
            "no quad shares the fan's slot"
        );
    }

    #[test]
    fn seventeen_patches_around_one_fuzzy_region_share_one_slot_once() {
        // The fan is fuzzy and every quad touches it: all 17 labels are pairwise
        // neighbours, one more than the palette has colours.
        let n = 17;
        let mesh = ring(n);
        let mut labels: Vec<Option<u32>> = vec![None; n as usize];
        labels.extend((0..n).flat_map(|i| [Some(i), Some(i)]));
        let colours = colour_patches(&mesh, &labels, None);
        let mut count = [0; 16];
        for (_, s) in colours.pairs() {
            count[s as usize] += 1;
        }
        assert!(
            count.iter().all(|&c| c >= 1),
            "every slot is used: {count:?}"
        );
        assert_eq!(count.iter().sum::<i32>(), 17);
        // The last quad has 16 differently coloured neighbours and takes slot 0.
        assert_eq!(colours.slot(16), Some(0));
    }

    #[test]
    fn pairs_given_by_hand_keep_the_last_for_a_label() {
        let c = PatchColours::from_pairs([(4, 1), (2, 3), (4, 7)]);
        assert_eq!(c.pairs().collect::<Vec<_>>(), [(2, 3), (4, 7)]);
        assert_eq!(c.colour(None), slot_colour(None));
    }
}
