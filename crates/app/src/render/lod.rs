//! A level of detail: a simplified copy of a big mesh that the renderer draws instead of it
//! while the view moves, and the transfer of the full mesh's face colours onto it.
//!
//! **Build.** [`Lod::build`] simplifies the full mesh with quadric edge collapse
//! ([`halfedge::simplify::simplify`]), which maps every full face to the proxy face it was
//! merged into. The faces merged into one proxy face form a connected patch of the full
//! mesh; they are kept grouped by proxy face (a counting sort of the face map), each with its
//! area, so that the colour transfer is one walk over the full faces. [`LodPolicy`] says
//! which meshes get one and of what size.
//!
//! **Colour transfer.** [`Lod::transfer_slots`] gives each proxy face the palette slot (or
//! fuzzy, [`decompose::FUZZY`]) that covers the most area among the full faces merged into it; a tie
//! goes to the lower slot, so fuzzy loses a tie to a patch. A proxy face inside a patch takes
//! the patch's colour, one across a boundary the colour of the larger side, and a fuzzy band
//! stays grey where it covers most of a proxy face. It is O(full faces), redone when the
//! labels or colours change; the LOD itself is rebuilt only when the mesh changes.
//!
//! **Contract.** The LOD is a drawing aid only: picking, edges and every other overlay, the
//! Inspector and exports use the full mesh. It lives in the model's own coordinates, so the
//! model's transform places it exactly where the full mesh is.

use std::sync::Arc;
use std::sync::atomic::{AtomicU64, Ordering};

use decompose::FUZZY;
use halfedge::Mesh;
use halfedge::simplify::simplify;

/// Stamps of LODs, so that the renderer's cache never mistakes one LOD for another.
static NEXT_LOD: AtomicU64 = AtomicU64::new(1);

/// Which meshes get a level of detail, and of what size.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct LodPolicy {
    /// Meshes with more faces than this get a LOD.
    pub min_faces: usize,
    /// Faces the LOD is simplified to.
    pub target_faces: usize,
}

impl Default for LodPolicy {
    /// Above 300,000 faces, a LOD of 120,000: what lavapipe draws at 1280×720 several times
    /// a second (see docs/performance.md).
    fn default() -> Self {
        Self {
            min_faces: 300_000,
            target_faces: 120_000,
        }
    }
}

impl LodPolicy {
    /// The LOD's face target for a mesh of `faces` faces, `None` when it needs none.
    pub fn target_for(&self, faces: usize) -> Option<usize> {
        (faces > self.min_faces && self.target_faces > 0 && self.target_faces < faces)
            .then_some(self.target_faces)
    }
}

/// A simplified copy of a mesh and how its faces gather the full mesh's faces.
#[derive(Debug)]
pub struct Lod {
    mesh: Arc<Mesh>,
    /// Full faces grouped by the proxy face they map to: those of proxy face `p` are
    /// `members[start[p]..start[p + 1]]`.
    start: Vec<u32>,
    members: Vec<u32>,
    /// Area of each full face.
    areas: Vec<f32>,
    stamp: u64,
}

impl Lod {
    /// Simplifies `mesh` to about `target_faces` faces. Slow for a big mesh (seconds for a
    /// million faces): call it off the UI thread. Fails where the simplification does (no
    /// faces, a target of 0).
    pub fn build(mesh: &Mesh, target_faces: usize) -> Result<Self, halfedge::Error> {
        let simplified = simplify(mesh, target_faces)?;
        Ok(Self::from_face_map(
            Arc::new(simplified.mesh),
            &simplified.face_map,
            (0..mesh.num_faces())
                .map(|f| mesh.face_area(halfedge::FaceId::new(f)) as f32)
                .collect(),
        ))
    }

    /// A LOD of `lod` whose face `face_map[f]` the full face `f` of area `areas[f]` maps
    /// to. Faces mapped outside `lod` are left out of the transfer.
    pub fn from_face_map(lod: Arc<Mesh>, face_map: &[halfedge::FaceId], areas: Vec<f32>) -> Self {
        let proxies = lod.num_faces();
        let mut start = vec![0u32; proxies + 1];
        for p in face_map.iter().filter(|p| p.idx() < proxies) {
            start[p.idx() + 1] += 1;
        }
        for p in 0..proxies {
            start[p + 1] += start[p];
        }
        let mut next = start.clone();
        let mut members = vec![0u32; start[proxies] as usize];
        for (f, p) in face_map
            .iter()
            .enumerate()
            .filter(|(_, p)| p.idx() < proxies)
        {
            members[next[p.idx()] as usize] = f as u32;
            next[p.idx()] += 1;
        }
        Self {
            mesh: lod,
            start,
            members,
            areas,
            stamp: NEXT_LOD.fetch_add(1, Ordering::Relaxed),
        }
    }

    /// The simplified mesh.
    pub fn mesh(&self) -> &Arc<Mesh> {
        &self.mesh
    }

    /// Faces of the full mesh it was built from.
    pub fn full_faces(&self) -> usize {
        self.areas.len()
    }

    /// Unique to this LOD: the renderer's cache key of its geometry.
    pub(crate) fn stamp(&self) -> u64 {
        self.stamp
    }

    /// The palette slot of each LOD face from `full`, the slot of each full face
    /// ([`FUZZY`] = fuzzy): the slot with the most area among the full faces merged into
    /// it, a tie to the lower slot. Writes into `out` (cleared first). A proxy face no full
    /// face maps to is fuzzy.
    pub fn transfer_slots(&self, full: &[u32], out: &mut Vec<u32>) {
        out.clear();
        // The distinct slots of one proxy face and their area: a handful at most.
        let mut tally: Vec<(u32, f32)> = Vec::new();
        for p in 0..self.mesh.num_faces() {
            tally.clear();
            let members = &self.members[self.start[p] as usize..self.start[p + 1] as usize];
            for &f in members {
                let slot = full.get(f as usize).copied().unwrap_or(FUZZY);
                let area = self.areas.get(f as usize).copied().unwrap_or(0.0);
                match tally.iter_mut().find(|(s, _)| *s == slot) {
                    Some((_, a)) => *a += area,
                    None => tally.push((slot, area)),
                }
            }
            let best = tally
                .iter()
                .copied()
                .reduce(|best, t| {
                    if t.1 > best.1 || (t.1 == best.1 && t.0 < best.0) {
                        t
                    } else {
                        best
                    }
                })
                .map_or(FUZZY, |(s, _)| s);
            out.push(best);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use halfedge::FaceId;

    /// Two triangles, as the proxy of a full mesh of six faces.
    fn proxy() -> Arc<Mesh> {
        let positions = vec![
            glam::Vec3::ZERO,
            glam::Vec3::X,
            glam::Vec3::Y,
            glam::Vec3::new(1.0, 1.0, 0.0),
        ];
        Arc::new(
            Mesh::from_triangles(positions, &[[0, 1, 2], [1, 3, 2]])
                .unwrap()
                .0,
        )
    }

    #[test]
    fn each_proxy_face_takes_the_slot_of_most_area() {
        // Full faces 0..6 with areas 1, 1, 3, 2, 2, 1; faces 0, 1, 2 map to proxy 0 and
        // 3, 4, 5 to proxy 1.
        let map = [0, 0, 0, 1, 1, 1].map(FaceId::new);
        let lod = Lod::from_face_map(proxy(), &map, vec![1.0, 1.0, 3.0, 2.0, 2.0, 1.0]);
        let mut out = Vec::new();
        // Proxy 0: slot 5 has 1 + 1 = 2, slot 7 has 3: 7 wins though 5 is more frequent.
        // Proxy 1: slot 2 has 2, fuzzy has 2 + 1 = 3: it stays grey.
        lod.transfer_slots(&[5, 5, 7, 2, FUZZY, FUZZY], &mut out);
        assert_eq!(out, vec![7, FUZZY]);
        // Proxy 0 all slot 4; proxy 1: slot 9 has 2, slot 3 has 2 + 1 = 3.
        lod.transfer_slots(&[4, 4, 4, 9, 3, 3], &mut out);
        assert_eq!(out, vec![4, 3]);
        // Proxy 0: slot 1 has 1 + 1 = 2, fuzzy 3: grey. Proxy 1: fuzzy 2, slot 6 2 + 1 = 3.
        lod.transfer_slots(&[1, 1, FUZZY, FUZZY, 6, 6], &mut out);
        assert_eq!(out, vec![FUZZY, 6]);
    }

    #[test]
    fn a_tie_goes_to_the_lower_slot_and_fuzzy_loses_it() {
        let map = [0, 0, 1, 1].map(FaceId::new);
        let lod = Lod::from_face_map(proxy(), &map, vec![2.0, 2.0, 1.0, 1.0]);
        let mut out = Vec::new();
        lod.transfer_slots(&[8, 3, FUZZY, 12], &mut out);
        assert_eq!(out, vec![3, 12]);
    }

    #[test]
    fn a_proxy_face_nothing_maps_to_is_fuzzy() {
        let map = [0, 0].map(FaceId::new);
        let lod = Lod::from_face_map(proxy(), &map, vec![1.0, 1.0]);
        let mut out = Vec::new();
        lod.transfer_slots(&[2, 2], &mut out);
        assert_eq!(out, vec![2, FUZZY]);
    }

    #[test]
    fn the_policy_asks_for_a_lod_above_its_threshold_only() {
        let policy = LodPolicy::default();
        assert_eq!(policy.target_for(300_000), None);
        assert_eq!(policy.target_for(1_000_000), Some(120_000));
        let small = LodPolicy {
            min_faces: 100,
            target_faces: 500,
        };
        // A LOD as big as the mesh buys nothing.
        assert_eq!(small.target_for(400), None);
        assert_eq!(small.target_for(600), Some(500));
    }

    #[test]
    fn a_built_lod_has_about_its_target_and_every_full_face_grouped() {
        let (mesh, _) = Mesh::from_soup(&halfedge::shapes::icosphere(3)).unwrap();
        let lod = Lod::build(&mesh, 320).unwrap();
        assert!(lod.mesh().num_faces() <= 320 && lod.mesh().num_faces() >= 300);
        assert_eq!(lod.full_faces(), 1280);
        assert_eq!(lod.members.len(), 1280);
        // Every full face uniformly slot 1: every proxy face is slot 1.
        let mut out = Vec::new();
        lod.transfer_slots(&vec![1; 1280], &mut out);
        assert!(out.iter().all(|&s| s == 1));
    }
}
