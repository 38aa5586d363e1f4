//! Specks: pieces of a mesh far too small to be parts (scan debris, stray triangles) are not
//! decomposed on their own; each takes the label of the nearest part.
//!
//! A *speck* is an edge-connected piece of the mesh whose area is below
//! [`Params::speck_area`] times the mesh's total area (when every piece is that small, none
//! is a speck: there is nothing to attach them to). Pieces of a real size stay separate
//! objects, decomposed as before.
//!
//! [`decompose_around`] decomposes the mesh without its specks, then gives every speck the
//! label of the leaf that holds the face nearest to it (face centroids; the speck is placed
//! at its area-weighted centroid), adding the speck's faces to that leaf and its ancestors,
//! so the tree, the labels and the segment count say the same. `RunReport::specks` and
//! `RunReport::speck_faces` count them.

use crate::hierarchy::{Segmentation, Stage, segment_staged};
use crate::labels::NodeId;
use crate::params::Params;
use crate::{MeshError, Result};
use glam::{DVec3, IVec3};
use halfedge::{FaceId, Mesh};
use std::collections::HashMap;
use std::sync::atomic::AtomicBool;

/// The faces of the specks of `mesh` (one list per speck), or `None` when it has none.
pub(crate) fn find(mesh: &Mesh, params: &Params) -> Option<Vec<Vec<u32>>> {
    if params.speck_area <= 0.0 {
        return None;
    }
    let (pieces, piece) = mesh.connected_components();
    if pieces < 2 {
        return None;
    }
    let mut area = vec![0.0f64; pieces];
    for (f, &p) in piece.iter().enumerate() {
        area[p as usize] += mesh.face_area(FaceId(f as u32));
    }
    let limit = f64::from(params.speck_area) * area.iter().sum::<f64>();
    let speck: Vec<bool> = area.iter().map(|&a| a < limit).collect();
    if speck.iter().all(|&s| s) || !speck.iter().any(|&s| s) {
        return None;
    }
    // Numbered in order of each speck's first face.
    let mut index = vec![usize::MAX; pieces];
    let mut specks: Vec<Vec<u32>> = Vec::new();
    for (f, &p) in piece.iter().enumerate() {
        let p = p as usize;
        if speck[p] {
            if index[p] == usize::MAX {
                index[p] = specks.len();
                specks.push(Vec::new());
            }
            specks[index[p]].push(f as u32);
        }
    }
    Some(specks)
}

/// Decomposes `mesh` without `specks` (from [`find`]), then attaches each speck to the
/// leaf nearest to it, as the module documentation describes.
pub(crate) fn decompose_around(
    mesh: &Mesh,
    specks: &[Vec<u32>],
    params: &Params,
    cancel: &AtomicBool,
    progress: &mut dyn FnMut(Stage, f32),
) -> Result<Segmentation> {
    let nf = mesh.num_faces();
    let mut is_speck = vec![false; nf];
    for &f in specks.iter().flatten() {
        is_speck[f as usize] = true;
    }
    let kept: Vec<u32> = (0..nf as u32).filter(|&f| !is_speck[f as usize]).collect();
    let triangles: Vec<[u32; 3]> = kept.iter().map(|&f| mesh.triangles()[f as usize]).collect();
    // The mesh was built already: the rebuild keeps every face, in order. It is the root
    // patch (0) of what is decomposed.
    let (rest, _) = Mesh::from_triangles(mesh.positions().to_vec(), &triangles)
        .map_err(|source| MeshError::PatchMesh { patch: 0, source })?;
    debug_assert_eq!(rest.num_faces(), kept.len());
    let inner = Params {
        speck_area: 0.0,
        ..params.clone()
    };
    let mut decomposition = segment_staged(&rest, &inner, cancel, progress)?;
    for node in &mut decomposition.nodes {
        for f in &mut node.faces {
            *f = kept[*f as usize];
        }
    }
    let leaves = decomposition.leaves();
    let mut leaf_of = vec![NodeId::ROOT; nf];
    for &n in &leaves {
        for &f in &decomposition[n].faces {
            leaf_of[f as usize] = n;
        }
    }
    let nearest = NearestFace::new(mesh, &kept);
    for speck in specks {
        let target = leaf_of[nearest.to(centroid(mesh, speck)) as usize];
        let mut node = Some(target);
        while let Some(n) = node {
            decomposition.nodes[n.idx()].faces.extend_from_slice(speck);
            node = decomposition[n].parent;
        }
    }
    for node in &mut decomposition.nodes {
        node.faces.sort_unstable();
    }
    decomposition.labels = decomposition.labels_of(&leaves);
    // The proxy, if there was one, has no face for the specks: the thickness is measured
    // on the whole mesh instead.
    decomposition.proxy = None;
    decomposition.report.specks = specks.len();
    decomposition.report.speck_faces = specks.iter().map(Vec::len).sum();
    Ok(decomposition)
}

/// The area-weighted centroid of `faces` (their plain mean when all have zero area).
fn centroid(mesh: &Mesh, faces: &[u32]) -> DVec3 {
    let (mut sum, mut weight, mut plain) = (DVec3::ZERO, 0.0, DVec3::ZERO);
    for &f in faces {
        let c = mesh.face_centroid(FaceId(f)).as_dvec3();
        let a = mesh.face_area(FaceId(f));
        sum += a * c;
        weight += a;
        plain += c;
    }
    if weight > 0.0 {
        sum / weight
    } else {
        plain / faces.len() as f64
    }
}

/// Nearest-face queries over a set of faces' centroids, on a uniform grid of about two
/// faces a cell, searched ring by ring outwards from the cell nearest to the query until no
/// closer cell can remain.
struct NearestFace {
    origin: DVec3,
    cell: f64,
    /// Cells along each axis.
    dims: IVec3,
    points: Vec<(DVec3, u32)>,
    grid: HashMap<IVec3, Vec<usize>>,
}

impl NearestFace {
    fn new(mesh: &Mesh, faces: &[u32]) -> Self {
        let points: Vec<(DVec3, u32)> = faces
            .iter()
            .map(|&f| (mesh.face_centroid(FaceId(f)).as_dvec3(), f))
            .collect();
        let (lo, hi) = points.iter().fold(
            (DVec3::splat(f64::INFINITY), DVec3::splat(f64::NEG_INFINITY)),
            |(lo, hi), &(p, _)| (lo.min(p), hi.max(p)),
        );
        let extent = (hi - lo).max_element().max(f64::MIN_POSITIVE);
        let cells_a_side = (points.len() as f64 / 2.0).cbrt().clamp(1.0, 256.0);
        let cell = extent / cells_a_side;
        let dims = ((hi - lo) / cell).floor().as_ivec3() + IVec3::ONE;
        let mut out = NearestFace {
            origin: lo,
            cell,
            dims,
            points,
            grid: HashMap::new(),
        };
        for (i, &(p, _)) in out.points.iter().enumerate() {
            let key = out.key(p);
            out.grid.entry(key).or_default().push(i);
        }
        out
    }

    /// The cell of the grid nearest to `p` (its own when `p` is inside the grid).
    fn key(&self, p: DVec3) -> IVec3 {
        let k = ((p - self.origin) / self.cell)
            .floor()
            .clamp(DVec3::splat(-1.0), self.dims.as_dvec3());
        k.as_ivec3().clamp(IVec3::ZERO, self.dims - IVec3::ONE)
    }

    /// The face whose centroid is nearest to `p` (the smaller id on ties).
    fn to(&self, p: DVec3) -> u32 {
        let centre = self.key(p);
        let mut best = (f64::INFINITY, u32::MAX);
        for ring in 0..=self.dims.max_element() {
            // A point in ring r is at least (r − 1) cells from `p`, on either side of the grid.
            if best.1 != u32::MAX && f64::from(ring - 1) * self.cell > best.0.sqrt() {
                break;
            }
            for dz in -ring..=ring {
                for dy in -ring..=ring {
                    // On the shell only: every x when y or z is on it, else its two ends.
                    let on_shell = dz.abs() == ring || dy.abs() == ring;
                    let step = if on_shell { 1 } else { 2 * ring };
                    for dx in (-ring..=ring).step_by(step as usize) {
                        let Some(cell) = self.grid.get(&(centre + IVec3::new(dx, dy, dz))) else {
                            continue;
                        };
                        for &i in cell {
                            let (q, f) = self.points[i];
                            let d = q.distance_squared(p);
                            if d < best.0 || (d == best.0 && f < best.1) {
                                best = (d, f);
                            }
                        }
                    }
                }
            }
        }
        best.1
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use halfedge::shapes;

    /// Two unit spheres far apart, and `n` tiny tetrahedra near the second one.
    fn spheres_with_specks(n: usize) -> Mesh {
        let sphere = shapes::icosphere(2);
        let mut positions = Vec::new();
        let mut triangles = Vec::new();
        for shift in [glam::Vec3::ZERO, glam::Vec3::new(10.0, 0.0, 0.0)] {
            let base = positions.len() as u32;
            positions.extend(sphere.positions.iter().map(|&p| p + shift));
            triangles.extend((0..sphere.num_polygons()).map(|p| {
                let c = sphere.polygon(p);
                [base + c[0], base + c[1], base + c[2]]
            }));
        }
        for i in 0..n {
            let base = positions.len() as u32;
            let o = glam::Vec3::new(10.0 + 0.2 * i as f32, 2.0, 0.0);
            let s = 0.01;
            positions.extend([
                o,
                o + s * glam::Vec3::X,
                o + s * glam::Vec3::Y,
                o + s * glam::Vec3::Z,
            ]);
            triangles
                .extend([[0, 2, 1], [0, 1, 3], [1, 2, 3], [0, 3, 2]].map(|t| t.map(|v| base + v)));
        }
        Mesh::from_triangles(positions, &triangles)
            .expect("builds")
            .0
    }

    #[test]
    fn specks_are_found_and_real_pieces_are_not() {
        let mesh = spheres_with_specks(3);
        let specks = find(&mesh, &Params::default()).expect("three specks");
        assert_eq!(specks.len(), 3);
        assert!(specks.iter().all(|s| s.len() == 4));
        assert_eq!(specks[0][0], 640);
        assert!(find(&spheres_with_specks(0), &Params::default()).is_none());
        let off = Params {
            speck_area: 0.0,
            ..Default::default()
        };
        assert!(find(&mesh, &off).is_none());
    }

    #[test]
    fn each_speck_takes_the_nearest_parts_label() {
        let mesh = spheres_with_specks(3);
        let clean = crate::segment(&spheres_with_specks(0), &Params::default()).expect("runs");
        let d = crate::segment(&mesh, &Params::default()).expect("runs");
        assert_eq!(d.report.specks, 3);
        assert_eq!(d.report.speck_faces, 12);
        assert_eq!(d.segments, clean.segments);
        assert_eq!(&d.labels[..640], &clean.labels[..]);
        // Every speck sits beside the second sphere, so it takes that sphere's label.
        assert!(d.labels[640..].iter().all(|&l| l == clean.labels[320]));
        assert_eq!(d.nodes[0].faces.len(), mesh.num_faces());
    }

    #[test]
    fn the_nearest_face_is_found_at_any_distance() {
        let mesh = spheres_with_specks(0);
        let faces: Vec<u32> = (0..mesh.num_faces() as u32).collect();
        let nearest = NearestFace::new(&mesh, &faces);
        for p in [
            DVec3::new(-50.0, 3.0, 1.0),
            DVec3::new(9.0, 0.1, 0.0),
            DVec3::new(400.0, 0.0, 0.0),
        ] {
            let brute = faces
                .iter()
                .min_by(|&&a, &&b| {
                    let d = |f: u32| mesh.face_centroid(FaceId(f)).as_dvec3().distance_squared(p);
                    d(a).total_cmp(&d(b)).then(a.cmp(&b))
                })
                .copied();
            assert_eq!(Some(nearest.to(p)), brute);
        }
    }
}
