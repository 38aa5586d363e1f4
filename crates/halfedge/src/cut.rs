//! Cutting a mesh into parts by a per-face label.

use crate::error::{Error, Result};
use crate::ids::{FaceId, HalfedgeId, NONE, VertexId};
use crate::mesh::Mesh;

/// One part of a cut: the faces of one label as a mesh of their own.
#[derive(Clone, Debug, PartialEq)]
pub struct Part {
    /// The label all faces of this part carry.
    pub label: u32,
    /// The part's faces with their connectivity inside the part.
    pub mesh: Mesh,
    /// For each vertex of `mesh`, the vertex of the original mesh it is a copy of. Several
    /// part vertices map to one original where the part touches itself only at that vertex
    /// (its faces form several fans there and it is split, as the builder would).
    pub vertex_map: Vec<VertexId>,
    /// For each face of `mesh`, the original face.
    pub face_map: Vec<FaceId>,
}

/// Splits `mesh` into one part per distinct label of `labels` (one label per face), in
/// ascending label order.
///
/// Inside a part, the faces keep the original's connectivity: an edge between two faces
/// of the same label stays connected (and an edge that was open stays open); an edge
/// between two labels becomes boundary in both parts. A part's faces keep the original
/// order, its vertices come in order of first use, corner UVs, `face_source` and
/// `vertex_source` are carried over. Fails with [`Error::Precondition`] when
/// `labels.len()` is not the number of faces.
pub fn cut_by_labels(mesh: &Mesh, labels: &[u32]) -> Result<Vec<Part>> {
    if labels.len() != mesh.num_faces() {
        return Err(Error::Precondition(format!(
            "cut_by_labels: {} labels for {} faces (need one per face)",
            labels.len(),
            mesh.num_faces()
        )));
    }
    let mut distinct = labels.to_vec();
    distinct.sort_unstable();
    distinct.dedup();
    // Index of each face inside its part, so that opposites can be renumbered.
    let mut local = vec![NONE; mesh.num_faces()];
    let mut parts = Vec::with_capacity(distinct.len());
    for &label in &distinct {
        let faces: Vec<FaceId> = (0..mesh.num_faces() as u32)
            .map(FaceId)
            .filter(|f| labels[f.idx()] == label)
            .collect();
        for (i, f) in faces.iter().enumerate() {
            local[f.idx()] = i as u32;
        }
        parts.push(extract(mesh, labels, label, faces, &local));
    }
    Ok(parts)
}

/// Builds the part of `label` from its faces; `local` holds each face's index in its part.
fn extract(mesh: &Mesh, labels: &[u32], label: u32, faces: Vec<FaceId>, local: &[u32]) -> Part {
    let nh = 3 * faces.len();
    let mut opposite = vec![NONE; nh];
    for (i, &f) in faces.iter().enumerate() {
        for (c, h) in mesh.face_halfedges(f).into_iter().enumerate() {
            if let Some(o) = mesh.opposite(h) {
                let g = mesh.face(o);
                if labels[g.idx()] == label {
                    opposite[3 * i + c] = 3 * local[g.idx()] + o.0 % 3;
                }
            }
        }
    }
    let corner_uvs = mesh.corner_uvs().map(|uvs| {
        faces
            .iter()
            .flat_map(|f| uvs[3 * f.idx()..3 * f.idx() + 3].iter().copied())
            .collect()
    });
    // Vertices: one per fan of part faces around an original vertex. Walk each fan from
    // its start (turning backwards until the boundary of the part) and give all its
    // corners one new vertex.
    let origin = |h: usize| mesh.triangles[faces[h / 3].idx()][h % 3];
    let prev = |h: usize| 3 * (h / 3) + (h % 3 + 2) % 3;
    let next = |h: usize| 3 * (h / 3) + (h % 3 + 1) % 3;
    let mut corner_vertex = vec![NONE; nh];
    let (mut positions, mut vertex_map, mut vertex_halfedge, mut vertex_source) =
        (Vec::new(), Vec::new(), Vec::new(), Vec::new());
    for first in 0..nh {
        if corner_vertex[first] != NONE {
            continue;
        }
        let mut start = first;
        while opposite[prev(start)] != NONE {
            start = opposite[prev(start)] as usize;
            if start == first {
                break;
            }
        }
        let id = positions.len() as u32;
        let v = origin(first);
        positions.push(mesh.positions[v as usize]);
        vertex_map.push(VertexId(v));
        vertex_source.push(mesh.vertex_source[v as usize]);
        vertex_halfedge.push(start as u32);
        let mut h = start;
        loop {
            corner_vertex[h] = id;
            if opposite[h] == NONE {
                break;
            }
            h = next(opposite[h] as usize);
            if h == start {
                break;
            }
        }
    }
    let triangles = (0..faces.len())
        .map(|i| [0, 1, 2].map(|c| corner_vertex[3 * i + c]))
        .collect();
    let face_source = faces.iter().map(|f| mesh.face_source[f.idx()]).collect();
    Part {
        label,
        mesh: Mesh {
            positions,
            triangles,
            opposite,
            vertex_halfedge,
            corner_uvs,
            face_source,
            vertex_source,
            coordinate_origin: mesh.coordinate_origin,
        },
        vertex_map,
        face_map: faces,
    }
}

/// The half-edge of `part` that corresponds to half-edge `h` of the original mesh, when
/// `h`'s face is in the part.
pub fn part_halfedge(part: &Part, h: HalfedgeId, original: &Mesh) -> Option<HalfedgeId> {
    let f = original.face(h);
    let i = part.face_map.binary_search(&f).ok()?;
    Some(HalfedgeId(3 * i as u32 + h.0 % 3))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::shapes;

    #[test]
    fn grid_cut_in_two_halves() {
        let mesh = Mesh::from_soup(&shapes::grid(4, 2)).unwrap().0;
        // Cells i < 2 get label 7, the rest label 3.
        let labels: Vec<u32> = (0..mesh.num_faces())
            .map(|f| if (f / 2) % 4 < 2 { 7 } else { 3 })
            .collect();
        let parts = cut_by_labels(&mesh, &labels).unwrap();
        assert_eq!(parts.iter().map(|p| p.label).collect::<Vec<_>>(), [3, 7]);
        for p in &parts {
            p.mesh.validate().unwrap();
            assert_eq!(p.mesh.num_faces(), 8);
            // A 2 × 2 grid of cells: 3 × 3 vertices, one boundary loop of 8 edges.
            assert_eq!(p.mesh.num_vertices(), 9);
            assert_eq!(p.mesh.boundary_loops().len(), 1);
            assert_eq!(p.mesh.boundary_loops()[0].len(), 8);
            assert_eq!(p.mesh.corner_uvs().unwrap().len(), 24);
            for (v, &o) in p.vertex_map.iter().enumerate() {
                assert_eq!(p.mesh.positions()[v], mesh.positions()[o.idx()]);
            }
            for (f, &o) in p.face_map.iter().enumerate() {
                assert_eq!(labels[o.idx()], p.label);
                let h = part_halfedge(p, mesh.halfedge(o, 0), &mesh).unwrap();
                assert_eq!(h, p.mesh.halfedge(FaceId(f as u32), 0));
            }
        }
    }

    #[test]
    fn checkerboard_labels_split_bow_ties() {
        // Cells of a 2 × 2 grid labelled like a checkerboard: each label's two cells touch
        // at the centre vertex only, which must become two vertices.
        let mesh = Mesh::from_soup(&shapes::grid(2, 2)).unwrap().0;
        let labels: Vec<u32> = (0..8).map(|f| ((f / 2) % 2 + f / 4) as u32 % 2).collect();
        let parts = cut_by_labels(&mesh, &labels).unwrap();
        assert_eq!(parts.len(), 2);
        for p in &parts {
            p.mesh.validate().unwrap();
            assert_eq!(p.mesh.num_vertices(), 8);
            assert_eq!(p.mesh.connected_components().0, 2);
            let centre = p.vertex_map.iter().filter(|v| v.0 == 4).count();
            assert_eq!(centre, 2);
        }
    }

    #[test]
    fn one_label_gives_a_copy() {
        let mesh = Mesh::from_soup(&shapes::torus(8, 6, 1.0, 0.3)).unwrap().0;
        let parts = cut_by_labels(&mesh, &vec![0; mesh.num_faces()]).unwrap();
        assert_eq!(parts.len(), 1);
        parts[0].mesh.validate().unwrap();
        assert_eq!(parts[0].mesh.genus(), Some(1));
        assert_eq!(parts[0].mesh.num_faces(), mesh.num_faces());
    }

    #[test]
    fn label_count_must_match() {
        let mesh = Mesh::from_soup(&shapes::cube()).unwrap().0;
        let err = cut_by_labels(&mesh, &[0; 3]).unwrap_err();
        assert!(err.to_string().contains("3 labels for 12 faces"));
    }
}
