//! What the Correct tools compute from a mesh and labels alone, without the app: labels
//! made complete, the faces where labels disagree with a reference (the faces the Hamming
//! missing rate `Rm` counts), and the faces under a brush disc (rings of edge neighbours
//! that project inside the disc and face the viewer as the face under the pointer does).

use std::collections::{BTreeSet, HashMap};

use egui::Pos2;
use halfedge::{FaceId, Mesh};

/// One label per face, or how many faces are fuzzy.
pub fn complete(labels: &[Option<u32>]) -> Result<Vec<u32>, usize> {
    let fuzzy = labels.iter().filter(|l| l.is_none()).count();
    if fuzzy > 0 {
        return Err(fuzzy);
    }
    Ok(labels.iter().map(|l| l.unwrap_or(0)).collect())
}

/// The faces where `ours` disagrees with `reference` (see the module docs): for each
/// reference segment, the faces outside the label of `ours` that covers most of its area
/// (the smallest such label on a tie).
pub fn disagreement(ours: &[u32], reference: &[u32], areas: &[f64]) -> Vec<bool> {
    let mut overlap: HashMap<(u32, u32), f64> = HashMap::new();
    for ((&o, &r), &a) in ours.iter().zip(reference).zip(areas) {
        *overlap.entry((r, o)).or_default() += a;
    }
    let mut best: HashMap<u32, (f64, u32)> = HashMap::new();
    for (&(r, o), &a) in &overlap {
        let slot = best.entry(r).or_insert((a, o));
        if a > slot.0 || (a == slot.0 && o < slot.1) {
            *slot = (a, o);
        }
    }
    ours.iter()
        .zip(reference)
        .map(|(&o, r)| best.get(r).is_some_and(|&(_, b)| b != o))
        .collect()
}

/// The faces a brush disc covers: from `hit`, rings of edge neighbours whose centroids
/// `project` inside the disc of `radius` around `centre` and that face the same way on the
/// screen as `hit` (the sign of their projected area). `project` gives a point's screen
/// position, `None` behind the camera.
pub fn brush_faces(
    mesh: &Mesh,
    hit: FaceId,
    centre: Pos2,
    radius: f32,
    project: impl Fn(glam::Vec3) -> Option<Pos2>,
) -> Vec<u32> {
    let facing = |f: FaceId| {
        let [a, b, c] = mesh.face_positions(f).map(&project);
        let (Some(a), Some(b), Some(c)) = (a, b, c) else {
            return 0.0;
        };
        (b - a).x * (c - a).y - (b - a).y * (c - a).x
    };
    let side = facing(hit).signum();
    let inside = |f: FaceId| {
        project(mesh.face_centroid(f)).is_some_and(|p| p.distance(centre) <= radius)
            && facing(f).signum() == side
    };
    let mut seen = BTreeSet::from([hit.idx() as u32]);
    let mut ring = vec![hit];
    while !ring.is_empty() {
        let mut next = Vec::new();
        for f in ring {
            for g in mesh.face_neighbours(f).into_iter().flatten() {
                if !seen.contains(&(g.idx() as u32)) && inside(g) {
                    seen.insert(g.idx() as u32);
                    next.push(g);
                }
            }
        }
        ring = next;
    }
    seen.into_iter().collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn complete_labels_or_the_fuzzy_count() {
        assert_eq!(complete(&[Some(1), Some(0)]), Ok(vec![1, 0]));
        assert_eq!(complete(&[Some(1), None, None]), Err(2));
    }

    #[test]
    fn disagreement_is_the_faces_outside_each_reference_segments_best_label() {
        // Reference: faces 0..4 segment 7, faces 4..6 segment 8. Ours: 0, 0, 1, 1, 1, 1
        // with face 2 heavy. Segment 7 overlaps label 0 by area 2, label 1 by area 5 (face
        // 2 weighs 4): its best label is 1, so faces 0 and 1 disagree. Segment 8 lies in
        // label 1 whole.
        let reference = [7, 7, 7, 7, 8, 8];
        let ours = [0, 0, 1, 1, 1, 1];
        let areas = [1.0, 1.0, 4.0, 1.0, 1.0, 1.0];
        assert_eq!(
            disagreement(&ours, &reference, &areas),
            [true, true, false, false, false, false]
        );
        // Equal segmentations under other names agree everywhere.
        assert!(
            disagreement(&[3, 3, 5], &[0, 0, 1], &[1.0; 3])
                .iter()
                .all(|d| !d)
        );
    }

    #[test]
    fn a_brush_disc_grows_over_the_surface_facing_the_viewer() {
        // A 4 × 4 grid of squares in the z = 0 plane, each cut into two triangles, seen
        // from +z: screen = (100 + 10x, 100 − 10y). A flap folds back under its right
        // column (x from 4 back to 3, at z = −1): on the screen it covers that column,
        // turned the other way.
        let (mut positions, mut triangles) = (Vec::new(), Vec::new());
        for y in 0..5 {
            for x in 0..5 {
                positions.push(glam::Vec3::new(x as f32, y as f32, 0.0));
            }
        }
        for y in 0..5 {
            positions.push(glam::Vec3::new(3.0, y as f32, -1.0));
        }
        for y in 0..4u32 {
            for x in 0..4u32 {
                let v = y * 5 + x;
                triangles.push([v, v + 1, v + 6]);
                triangles.push([v, v + 6, v + 5]);
            }
        }
        for y in 0..4u32 {
            let (a, b) = (y * 5 + 9, y * 5 + 4);
            triangles.push([a, b, 25 + y]);
            triangles.push([a, 25 + y, 26 + y]);
        }
        let (mesh, _) = Mesh::from_triangles(positions, &triangles).unwrap();
        assert_eq!(mesh.num_faces(), 40);
        let project = |p: glam::Vec3| Some(Pos2::new(100.0 + 10.0 * p.x, 100.0 - 10.0 * p.y));
        // Square (x, y) is faces 2(4y + x) (centroid (x + 2/3, y + 1/3)) and 2(4y + x) + 1
        // (centroid (x + 1/3, y + 2/3)). Square (1, 1)'s faces 10 and 11 are 2.36 px from the
        // pointer at (1.5, 1.5); their neighbours' centroids are 8.50 px away.
        let centre = Pos2::new(115.0, 85.0);
        let hit = FaceId::new(10);
        assert_eq!(brush_faces(&mesh, hit, centre, 6.0, project), [10, 11]);
        // Radius 9: the four triangles across their outer edges join, centroids (4/3, 2/3),
        // (7/3, 5/3), (2/3, 4/3), (5/3, 7/3), all 8.50 px away; the ring after them starts
        // at 11.8 px.
        assert_eq!(
            brush_faces(&mesh, hit, centre, 9.0, project),
            [3, 8, 10, 11, 13, 18]
        );
        // A disc holding everything reaches every face of the grid through the rings, and
        // none of the flap, which turns away.
        assert_eq!(
            brush_faces(&mesh, hit, centre, 1000.0, project),
            (0..32).collect::<Vec<u32>>()
        );
    }
}
