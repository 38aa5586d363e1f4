//! Affine transforms of a mesh's positions and of normals.
//!
//! Positions transform by `M`; normals by the inverse transpose of `M`'s linear part, which
//! keeps them perpendicular to the surface under non-uniform scale and shear. A transform
//! with a negative determinant (a mirror) turns every triangle inside out: [`transform`]
//! then reverses each face's corner order so that the counter-clockwise-from-outside rule
//! still holds and face normals keep pointing outward.

use crate::ids::{FaceId, NONE};
use crate::mesh::Mesh;
use glam::{Mat3, Mat4, Vec3};

/// Applies the affine transform `m` to every position of `mesh`.
///
/// `m` should be affine (last row `0 0 0 1`); its last row is ignored. When the linear part
/// has a negative determinant (an odd number of mirrorings), each face's orientation is
/// reversed (corners 1 and 2 swapped, with their UVs), and the half-edges are renumbered
/// accordingly, so that the connectivity, boundary loops and vertex and face ids are those
/// of the input and the normals from [`Mesh::face_normal`] equal `transform_normals` of the
/// old ones: outward stays outward.
pub fn transform(mesh: &mut Mesh, m: Mat4) {
    for p in &mut mesh.positions {
        *p = m.transform_point3(*p);
    }
    if Mat3::from_mat4(m).determinant() < 0.0 {
        flip_orientation(mesh);
    }
}

/// Transforms normals (or any covectors) by the inverse transpose of the linear part of
/// `m`, and normalises them. Zero normals stay zero; a singular `m` (zero determinant)
/// leaves no meaningful normal, and then the normals are set to zero.
pub fn transform_normals(normals: &mut [Vec3], m: Mat4) {
    let linear = Mat3::from_mat4(m);
    let det = linear.determinant();
    if det == 0.0 || !det.is_finite() {
        normals.fill(Vec3::ZERO);
        return;
    }
    let inverse_transpose = linear.inverse().transpose();
    for n in normals {
        *n = (inverse_transpose * *n).normalize_or_zero();
    }
}

/// Reverses every face: corners `(a, b, c)` become `(a, c, b)`. Edge `c → c+1` of the old
/// face is edge `[2, 1, 0][c]` of the new one (reversed), so opposites are remapped through
/// that permutation, and each vertex's fan start is recomputed because the fan now turns
/// the other way.
fn flip_orientation(mesh: &mut Mesh) {
    const MOVED: [u32; 3] = [2, 1, 0];
    let moved = |h: u32| 3 * (h / 3) + MOVED[(h % 3) as usize];
    for t in &mut mesh.triangles {
        t.swap(1, 2);
    }
    if let Some(uvs) = mesh.corner_uvs.as_mut() {
        for f in 0..uvs.len() / 3 {
            uvs.swap(3 * f + 1, 3 * f + 2);
        }
    }
    let mut opposite = vec![NONE; mesh.opposite.len()];
    for (h, &o) in mesh.opposite.iter().enumerate() {
        if o != NONE {
            opposite[moved(h as u32) as usize] = moved(o);
        }
    }
    mesh.opposite = opposite;
    for v in 0..mesh.vertex_halfedge.len() {
        let old = mesh.vertex_halfedge[v];
        if old == NONE {
            continue;
        }
        // The face of the old start still holds v; find the half-edge leaving v there.
        let f = FaceId(old / 3);
        let Some(corner) = mesh.triangles[f.idx()]
            .iter()
            .position(|&u| u as usize == v)
        else {
            continue;
        };
        let first = mesh.halfedge(f, corner);
        // Turn backwards until the incoming half-edge is on the boundary (fan start) or the
        // fan closes (interior vertex: any start will do).
        let mut h = first;
        while let Some(o) = mesh.opposite(mesh.prev(h)) {
            if o == first {
                break;
            }
            h = o;
        }
        mesh.vertex_halfedge[v] = h.0;
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::shapes;

    fn icosphere() -> Mesh {
        Mesh::from_soup(&shapes::icosphere(1)).unwrap().0
    }

    #[test]
    fn translation_moves_positions() {
        let mut mesh = icosphere();
        let before = mesh.positions().to_vec();
        transform(&mut mesh, Mat4::from_translation(Vec3::new(1.0, 2.0, 3.0)));
        for (a, b) in before.iter().zip(mesh.positions()) {
            assert!((*a + Vec3::new(1.0, 2.0, 3.0) - *b).length() < 1e-6);
        }
        assert_eq!(mesh.triangles(), icosphere().triangles());
    }

    #[test]
    fn normals_stay_perpendicular_under_non_uniform_scale() {
        let m = Mat4::from_scale(Vec3::new(3.0, 1.0, 0.5));
        let mesh = icosphere();
        let mut normals: Vec<Vec3> = (0..mesh.num_faces())
            .map(|f| mesh.face_normal(FaceId(f as u32)))
            .collect();
        transform_normals(&mut normals, m);
        let mut moved = mesh.clone();
        transform(&mut moved, m);
        for (f, n) in normals.iter().enumerate() {
            let [a, b, c] = moved.face_positions(FaceId(f as u32));
            // Perpendicular to both edges of the transformed face, and equal to its normal.
            assert!(n.dot(b - a).abs() < 1e-4 && n.dot(c - a).abs() < 1e-4);
            assert!((moved.face_normal(FaceId(f as u32)) - *n).length() < 1e-4);
        }
    }

    #[test]
    fn mirror_flips_faces_so_normals_point_outward() {
        let m = Mat4::from_scale(Vec3::new(-1.0, 1.0, 1.0));
        let mut mesh = Mesh::from_soup(&shapes::torus(12, 8, 1.0, 0.3)).unwrap().0;
        let before = mesh.clone();
        transform(&mut mesh, m);
        mesh.validate().unwrap();
        assert_eq!(mesh.genus(), Some(1));
        // Outward: the normal points away from the tube's core circle.
        for f in 0..mesh.num_faces() {
            let f = FaceId(f as u32);
            let c = mesh.face_centroid(f);
            let core = Vec3::new(c.x, c.y, 0.0).normalize() * 1.0;
            assert!(
                mesh.face_normal(f).dot(c - core) > 0.0,
                "face {f} points inward"
            );
        }
        // Corner uvs follow their corners.
        let (uv0, uv1) = (before.corner_uvs().unwrap(), mesh.corner_uvs().unwrap());
        for f in 0..mesh.num_faces() {
            assert_eq!(uv0[3 * f + 1], uv1[3 * f + 2]);
            assert_eq!(uv0[3 * f], uv1[3 * f]);
        }
    }

    #[test]
    fn mirror_of_open_mesh_keeps_boundary() {
        let mut mesh = Mesh::from_soup(&shapes::grid(4, 3)).unwrap().0;
        transform(&mut mesh, Mat4::from_scale(Vec3::new(1.0, 1.0, -1.0)));
        mesh.validate().unwrap();
        assert_eq!(mesh.boundary_loops().len(), 1);
        assert_eq!(mesh.boundary_loops()[0].len(), 14);
        // The grid's front side faced +z; the mirror maps that side to −z, and the flip
        // keeps the normal on the mapped front side.
        assert!(mesh.face_normal(FaceId(0)).z < -0.99);
    }

    #[test]
    fn singular_transform_zeroes_normals() {
        let mut n = [Vec3::X];
        transform_normals(&mut n, Mat4::from_scale(Vec3::new(0.0, 1.0, 1.0)));
        assert_eq!(n[0], Vec3::ZERO);
    }
}
