//! Marching tetrahedra: the triangle surface `field(p) = 0` bounding the region
//! `field(p) < 0`, sampled on a regular grid.
//!
//! Each grid cube is split into six tetrahedra along its main diagonal (Kuhn's
//! triangulation, which matches across neighbouring cubes, so the surface has no cracks).
//! A tetrahedron with one or three corners inside gives one triangle, with two inside a
//! quad as two triangles; its vertices lie on the tetrahedron's edges where the field,
//! interpolated linearly, crosses zero (kept 2 % away from either corner so no triangle
//! collapses), and each edge's vertex is shared by every tetrahedron on that edge.
//! Triangles face from inside to outside. A grid sample exactly on the surface is moved
//! just outside it, as such a sample would put several edge vertices on one point.
//!
//! The result is a triangle soup for [`crate::Mesh::from_triangles`]; it is closed where
//! the region lies inside the box.

use glam::Vec3;
use std::collections::HashMap;

/// The surface of `field < 0` over the box `lo..hi`, sampled every `h` (the box is
/// rounded up to whole steps): positions and triangles. `h` must be positive and finite.
pub fn polygonise(
    field: &dyn Fn(Vec3) -> f32,
    lo: Vec3,
    hi: Vec3,
    h: f32,
) -> (Vec<Vec3>, Vec<[u32; 3]>) {
    let n = ((hi - lo) / h).ceil().as_uvec3() + 1;
    let (nx, ny, nz) = (n.x as usize, n.y as usize, n.z as usize);
    let gid = |i: usize, j: usize, k: usize| (k * ny + j) * nx + i;
    let point = |g: usize| {
        let (i, j, k) = (g % nx, (g / nx) % ny, g / (nx * ny));
        lo + Vec3::new(i as f32, j as f32, k as f32) * h
    };
    let values: Vec<f32> = (0..nx * ny * nz)
        .map(|g| {
            let v = field(point(g));
            if v == 0.0 { 1e-7 } else { v }
        })
        .collect();
    let mut positions = Vec::new();
    let mut edge_vertex: HashMap<(usize, usize), u32> = HashMap::new();
    let mut tris = Vec::new();
    let mut vertex_on = |a: usize, b: usize, positions: &mut Vec<Vec3>| -> u32 {
        let key = (a.min(b), a.max(b));
        *edge_vertex.entry(key).or_insert_with(|| {
            let (fa, fb) = (values[a], values[b]);
            let t = (fa / (fa - fb)).clamp(0.02, 0.98);
            positions.push(point(a).lerp(point(b), t));
            positions.len() as u32 - 1
        })
    };
    // Corner c of a cube is (c & 1, (c >> 1) & 1, (c >> 2) & 1); one tetrahedron per axis
    // order, each along the diagonal from corner 0 to corner 7.
    const TETS: [[usize; 4]; 6] = [
        [0, 1, 3, 7],
        [0, 1, 5, 7],
        [0, 2, 3, 7],
        [0, 2, 6, 7],
        [0, 4, 5, 7],
        [0, 4, 6, 7],
    ];
    for k in 0..nz.saturating_sub(1) {
        for j in 0..ny.saturating_sub(1) {
            for i in 0..nx.saturating_sub(1) {
                let corner = |c: usize| gid(i + (c & 1), j + ((c >> 1) & 1), k + ((c >> 2) & 1));
                for tet in TETS {
                    let g = tet.map(corner);
                    let inside: Vec<usize> =
                        g.iter().copied().filter(|&x| values[x] < 0.0).collect();
                    let outside: Vec<usize> =
                        g.iter().copied().filter(|&x| values[x] >= 0.0).collect();
                    let mut emit = |t: [u32; 3], positions: &Vec<Vec3>| {
                        // Orient by the tetrahedron: the normal points from inside to outside.
                        let [a, b, c] = t.map(|v| positions[v as usize]);
                        let out = outside.iter().map(|&x| point(x)).sum::<Vec3>()
                            / outside.len() as f32
                            - inside.iter().map(|&x| point(x)).sum::<Vec3>() / inside.len() as f32;
                        if (b - a).cross(c - a).dot(out) >= 0.0 {
                            tris.push(t);
                        } else {
                            tris.push([t[0], t[2], t[1]]);
                        }
                    };
                    match inside.len() {
                        1 | 3 => {
                            let (apex, others) = if inside.len() == 1 {
                                (inside[0], outside.clone())
                            } else {
                                (outside[0], inside.clone())
                            };
                            let t = [0, 1, 2].map(|o| vertex_on(apex, others[o], &mut positions));
                            emit(t, &positions);
                        }
                        2 => {
                            let (a, b, c, d) = (inside[0], inside[1], outside[0], outside[1]);
                            let q = [
                                vertex_on(a, c, &mut positions),
                                vertex_on(a, d, &mut positions),
                                vertex_on(b, d, &mut positions),
                                vertex_on(b, c, &mut positions),
                            ];
                            emit([q[0], q[1], q[2]], &positions);
                            emit([q[0], q[2], q[3]], &positions);
                        }
                        _ => {}
                    }
                }
            }
        }
    }
    (positions, tris)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::Mesh;

    #[test]
    fn a_sphere_comes_out_closed_outward_and_on_its_radius() {
        let field = |p: Vec3| p.length() - 1.0;
        let h = 0.1;
        let (positions, tris) = polygonise(&field, Vec3::splat(-1.2), Vec3::splat(1.2), h);
        // Every vertex lies on a grid edge crossing the sphere, so within one step of it.
        for p in &positions {
            assert!((p.length() - 1.0).abs() < h, "{p}");
        }
        // Outward: each triangle's normal points away from the centre.
        for t in &tris {
            let [a, b, c] = t.map(|v| positions[v as usize]);
            assert!((b - a).cross(c - a).dot(a + b + c) > 0.0);
        }
        let (mesh, report) = Mesh::from_triangles(positions, &tris).expect("it builds");
        assert_eq!(report.flipped_faces, 0);
        assert_eq!(mesh.boundary_loops().len(), 0, "closed");
        assert_eq!(mesh.connected_components().0, 1);
        assert_eq!(mesh.genus(), Some(0));
        mesh.validate().expect("a valid half-edge mesh");
    }

    #[test]
    fn a_region_outside_the_box_gives_nothing() {
        let field = |p: Vec3| 5.0 - p.length();
        let (positions, tris) = polygonise(&field, Vec3::splat(-1.0), Vec3::splat(1.0), 0.5);
        assert!(positions.is_empty() && tris.is_empty());
    }
}
