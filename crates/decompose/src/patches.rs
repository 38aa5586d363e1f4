//! Per-patch statistics of a labelling: how many input polygons and built triangles each
//! label holds, its surface area, the length of its boundary, and its mean thickness.
//!
//! # Contracts
//!
//! - The labels are one per triangle of the built mesh (`triangle_labels`) and one per
//!   polygon of the input (`polygon_labels`), the latter normalised `0..m` as
//!   [`crate::seg::polygon_labels`] gives them; the result has one entry per label `0..m`,
//!   in label order.
//! - A triangle's edge counts towards its patch's `boundary_length` when it is open in the
//!   mesh (no opposite half-edge) or shared with a triangle of another label; in the second
//!   case it counts towards `cut_length` too. Lengths are summed edge by edge in triangle
//!   order, so every front-end reports the same bits.
//! - `thickness` is the area-weighted mean over the patch's triangles of the shape diameter
//!   the caller gives ([`crate::Segmentation::face_thickness`]: the mesh's own up to 50,000
//!   faces, a proxy's above, the decomposition's own proxy where it had one), in the
//!   input's units.
//! - The `segment` CLI's JSON and the Python package's `patches` both come from
//!   [`patch_stats`].

use halfedge::{FaceId, Mesh};

/// Area, face counts and boundary length of one patch.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct PatchStats {
    /// The patch's label in the `.seg`.
    pub label: u32,
    /// Input polygons with this label.
    pub faces: usize,
    /// Triangles of the built mesh with this label.
    pub triangles: usize,
    /// Surface area (units of the input, squared).
    pub area: f64,
    /// Length of all its boundary edges: those shared with another patch and those open in
    /// the mesh.
    pub boundary_length: f64,
    /// The part of `boundary_length` shared with other patches (the cuts).
    pub cut_length: f64,
    /// The mean shape diameter of its triangles, weighted by area (units of the input): how
    /// thick the volume beneath the patch is. A leg is thinner than the body it leaves.
    pub thickness: f64,
}

/// Statistics of each label `0..m` of `polygon_labels` (one label per input polygon), with
/// `triangle_labels` one label per face of `mesh` and `thickness` the shape diameter of
/// each face of `mesh` ([`crate::Segmentation::face_thickness`] of the decomposition the
/// labels came from, or [`crate::face_thickness`]).
///
/// # Panics
///
/// If `triangle_labels` or `thickness` is shorter than the mesh's face count, or
/// `triangle_labels` holds a label that no polygon has (labels from [`crate::seg`] always
/// fit).
pub fn patch_stats(
    mesh: &Mesh,
    triangle_labels: &[u32],
    polygon_labels: &[u32],
    thickness: &[f32],
) -> Vec<PatchStats> {
    let m = polygon_labels
        .iter()
        .map(|&l| l as usize + 1)
        .max()
        .unwrap_or(0);
    let mut stats: Vec<PatchStats> = (0..m as u32)
        .map(|label| PatchStats {
            label,
            faces: 0,
            triangles: 0,
            area: 0.0,
            boundary_length: 0.0,
            cut_length: 0.0,
            thickness: 0.0,
        })
        .collect();
    for &l in polygon_labels {
        stats[l as usize].faces += 1;
    }
    for f in 0..mesh.num_faces() {
        let face = FaceId(f as u32);
        let s = &mut stats[triangle_labels[f] as usize];
        s.triangles += 1;
        let area = mesh.face_area(face);
        s.area += area;
        s.thickness += area * thickness[f] as f64;
        for h in mesh.face_halfedges(face) {
            let length = mesh.edge_length(h);
            match mesh.opposite(h) {
                None => s.boundary_length += length,
                Some(o) if triangle_labels[mesh.face(o).idx()] != triangle_labels[f] => {
                    s.boundary_length += length;
                    s.cut_length += length;
                }
                Some(_) => {}
            }
        }
    }
    for s in &mut stats {
        s.thickness = if s.area > 0.0 {
            s.thickness / s.area
        } else {
            0.0
        };
    }
    stats
}

#[cfg(test)]
mod tests {
    use super::*;
    use glam::Vec3;
    use halfedge::PolygonSoup;

    /// A unit cube as six quads (vertex `x + 2y + 4z` at `(x, y, z)`), outward.
    fn cube() -> PolygonSoup {
        let positions = (0..8)
            .map(|i| Vec3::new((i & 1) as f32, ((i >> 1) & 1) as f32, ((i >> 2) & 1) as f32))
            .collect();
        let mut soup = PolygonSoup::from_triangles(positions, &[]);
        for quad in [
            [0, 2, 3, 1], // bottom, z = 0
            [4, 5, 7, 6], // top
            [0, 1, 5, 4], // y = 0
            [2, 6, 7, 3], // y = 1
            [0, 4, 6, 2], // x = 0
            [1, 3, 7, 5], // x = 1
        ] {
            soup.push_polygon(&quad);
        }
        soup
    }

    /// Each triangle of `mesh` labelled as the input polygon it came from.
    fn by_triangle(mesh: &Mesh, polygon_labels: &[u32]) -> Vec<u32> {
        mesh.face_source()
            .iter()
            .map(|&p| polygon_labels[p as usize])
            .collect()
    }

    #[test]
    fn a_rod_patch_is_thinner_than_the_box_patch() {
        // A box of side 2 and, apart from it, a rod 0.2 × 0.2 × 3: two patches.
        let soup = crate::thickness::box_and_rod(Vec3::new(5.0, 0.0, 0.0));
        let box_faces = halfedge::shapes::cube().num_polygons();
        let (mesh, _) = Mesh::from_soup(&soup).unwrap();
        let polygon_labels: Vec<u32> = (0..soup.num_polygons())
            .map(|p| u32::from(p >= box_faces))
            .collect();
        let triangle_labels = by_triangle(&mesh, &polygon_labels);
        let stats = patch_stats(
            &mesh,
            &triangle_labels,
            &polygon_labels,
            &crate::face_thickness(&mesh),
        );
        assert!(stats[0].thickness > 1.0, "{:?}", stats[0]);
        assert!(stats[1].thickness < 0.4, "{:?}", stats[1]);
    }

    #[test]
    fn a_cube_split_into_its_bottom_and_the_rest() {
        let soup = cube();
        let (mesh, _) = Mesh::from_soup(&soup).unwrap();
        assert_eq!(mesh.num_faces(), 12);
        // Patch 0: the bottom square; patch 1: the other five.
        let polygon_labels = [0, 1, 1, 1, 1, 1];
        let triangle_labels = by_triangle(&mesh, &polygon_labels);
        let stats = patch_stats(
            &mesh,
            &triangle_labels,
            &polygon_labels,
            &crate::face_thickness(&mesh),
        );
        assert_eq!(stats.len(), 2);
        let (bottom, rest) = (&stats[0], &stats[1]);
        assert_eq!((bottom.label, bottom.faces, bottom.triangles), (0, 1, 2));
        assert_eq!((rest.label, rest.faces, rest.triangles), (1, 5, 10));
        assert!((bottom.area - 1.0).abs() < 1e-6, "{bottom:?}");
        assert!((rest.area - 5.0).abs() < 1e-6, "{rest:?}");
        // The cube is closed: each patch's boundary is the bottom square's four unit edges,
        // all of them cut (the diagonals inside a quad are not boundary).
        for s in &stats {
            assert!((s.boundary_length - 4.0).abs() < 1e-6, "{s:?}");
            assert!((s.cut_length - 4.0).abs() < 1e-6, "{s:?}");
        }
    }

    #[test]
    fn open_edges_are_boundary_but_not_cut() {
        // One unit square as two triangles, one label: four open edges, no cut.
        let soup = PolygonSoup::from_triangles(
            vec![
                Vec3::new(0.0, 0.0, 0.0),
                Vec3::new(1.0, 0.0, 0.0),
                Vec3::new(0.0, 1.0, 0.0),
                Vec3::new(1.0, 1.0, 0.0),
            ],
            &[[0, 1, 2], [1, 3, 2]],
        );
        let (mesh, _) = Mesh::from_soup(&soup).unwrap();
        let stats = patch_stats(&mesh, &[0, 0], &[0, 0], &crate::face_thickness(&mesh));
        assert_eq!(stats.len(), 1);
        assert_eq!((stats[0].faces, stats[0].triangles), (2, 2));
        assert!((stats[0].boundary_length - 4.0).abs() < 1e-6);
        assert_eq!(stats[0].cut_length, 0.0);
    }
}
