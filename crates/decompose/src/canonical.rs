//! The mesh in an order of its geometry alone, so that the decomposition does not depend on
//! how a file lists its faces or on which corner each face starts from.
//!
//! The decomposition breaks its ties by face index: the first face of the farthest-point
//! sampling, equal distance sums, the simplifier's walks in face order, cuts of equal
//! capacity. Another exporter writes the same mesh in another order, and those ties then fall
//! the other way. [`Canonical::of`] therefore renumbers the mesh before anything else reads
//! it, from its geometry only:
//!
//! 1. **Corners.** Each face is rotated (its orientation kept) so that its first corner is
//!    the least of its three positions, compared as `(x, y, z)` by total order.
//! 2. **Faces.** Faces are sorted by the Morton code of their centroid (computed from the
//!    rotated corners, so its bits do not depend on the corner the file started from),
//!    quantised to 21 bits per axis over the bounding box: faces near in space stay near
//!    in memory, as the file's own order usually has them. Faces in one cell are ordered by
//!    their centroid, then by their three corners' positions, then (only where two faces
//!    have the same corners, which a valid mesh has only as the two sides of a sheet) by
//!    their index in the input.
//! 3. **Vertices.** Vertices are numbered in the order the sorted faces first use them.
//!
//! The renumbered mesh is built again with [`Mesh::from_triangles`], which keeps a valid
//! mesh as it is, and its coordinate origin is kept. The decomposition runs on it, and
//! [`Canonical::restore`] maps the result's faces back to the input's numbering (the labels,
//! renumbered by their smallest input face as always; each node's faces; the
//! representatives; the proxy face of each face on the multi-resolution path). So a mesh whose faces are shuffled and whose corners are rotated gets
//! the same parts, bit for bit, except where two faces have exactly the same corners.
//!
//! Cost: one sort of the faces and one build, a small part of any decomposition.

use crate::hierarchy::{Fate, Segmentation};
use glam::Vec3;
use halfedge::Mesh;
use std::cmp::Ordering;

/// A mesh renumbered by its geometry, and the way back to the input's face numbers.
pub(crate) struct Canonical {
    /// The renumbered mesh.
    pub mesh: Mesh,
    /// The input face of each face of `mesh`.
    input_of: Vec<u32>,
}

impl Canonical {
    /// `mesh` renumbered (see the module docs); `None` when it already is in that order, or
    /// when building it again would not keep every face (which a valid mesh never meets):
    /// then the input itself is decomposed.
    pub fn of(mesh: &Mesh) -> Option<Canonical> {
        let positions = mesh.positions();
        let rotated: Vec<[u32; 3]> = mesh
            .triangles()
            .iter()
            .map(|&t| rotate_least_first(t, positions))
            .collect();
        let keys = morton_keys(&rotated, positions);
        let mut order: Vec<u32> = (0..rotated.len() as u32).collect();
        order.sort_unstable_by(|&a, &b| {
            keys[a as usize]
                .cmp(&keys[b as usize])
                .then_with(|| {
                    let (ta, tb) = (rotated[a as usize], rotated[b as usize]);
                    let centroid =
                        |t: [u32; 3]| t.iter().map(|&v| positions[v as usize]).sum::<Vec3>() / 3.0;
                    cmp_point(centroid(ta), centroid(tb))
                        .then_with(|| cmp_corners(ta, tb, positions))
                })
                .then(a.cmp(&b))
        });
        let unchanged = order.iter().enumerate().all(|(i, &f)| i as u32 == f)
            && rotated.as_slice() == mesh.triangles();
        if unchanged {
            return None;
        }
        let mut vertex = vec![u32::MAX; positions.len()];
        let mut new_positions = Vec::with_capacity(positions.len());
        let triangles: Vec<[u32; 3]> = order
            .iter()
            .map(|&f| {
                rotated[f as usize].map(|v| {
                    let slot = &mut vertex[v as usize];
                    if *slot == u32::MAX {
                        *slot = new_positions.len() as u32;
                        new_positions.push(positions[v as usize]);
                    }
                    *slot
                })
            })
            .collect();
        let Ok((mut canonical, _)) = Mesh::from_triangles(new_positions, &triangles) else {
            return None;
        };
        if canonical.num_faces() != mesh.num_faces() {
            return None;
        }
        canonical.set_coordinate_origin(mesh.coordinate_origin());
        let input_of = canonical
            .face_source()
            .iter()
            .map(|&t| order[t as usize])
            .collect();
        Some(Canonical {
            mesh: canonical,
            input_of,
        })
    }

    /// `seg`, a decomposition of [`Canonical::mesh`], in the input's face numbers.
    pub fn restore(&self, mut seg: Segmentation) -> Segmentation {
        let input_of = &self.input_of;
        for node in &mut seg.nodes {
            for f in &mut node.faces {
                *f = input_of[*f as usize];
            }
            node.faces.sort_unstable();
            if let Fate::Split(split) = &mut node.fate {
                for r in &mut split.representatives {
                    *r = input_of[*r as usize];
                }
            }
        }
        let mut labels = vec![0u32; input_of.len()];
        for (f, &l) in seg.labels.iter().enumerate() {
            labels[input_of[f] as usize] = l;
        }
        seg.labels = crate::seg::normalise_labels(&labels).into();
        if let Some(proxy) = seg.proxy.take() {
            let mut face_map = proxy.face_map.clone();
            for (f, &p) in proxy.face_map.iter().enumerate() {
                face_map[input_of[f] as usize] = p;
            }
            seg.proxy = Some(std::sync::Arc::new(crate::multires::ProxyMesh {
                mesh: proxy.mesh.clone(),
                face_map,
            }));
        }
        seg
    }
}

/// `t` rotated so that its least position comes first (the first of equal ones).
fn rotate_least_first(t: [u32; 3], positions: &[Vec3]) -> [u32; 3] {
    let p = |c: usize| positions[t[c] as usize];
    let mut least = 0;
    for c in 1..3 {
        if cmp_point(p(c), p(least)) == Ordering::Less {
            least = c;
        }
    }
    [t[least], t[(least + 1) % 3], t[(least + 2) % 3]]
}

/// Points by `x`, then `y`, then `z`, each by IEEE total order.
fn cmp_point(a: Vec3, b: Vec3) -> Ordering {
    a.x.total_cmp(&b.x)
        .then(a.y.total_cmp(&b.y))
        .then(a.z.total_cmp(&b.z))
}

/// Two rotated faces by their corners' positions, corner by corner.
fn cmp_corners(a: [u32; 3], b: [u32; 3], positions: &[Vec3]) -> Ordering {
    (0..3)
        .map(|c| cmp_point(positions[a[c] as usize], positions[b[c] as usize]))
        .find(|o| o.is_ne())
        .unwrap_or(Ordering::Equal)
}

/// The Morton code of each face's centroid, 21 bits per axis over the bounding box of the
/// positions the faces use.
fn morton_keys(triangles: &[[u32; 3]], positions: &[Vec3]) -> Vec<u64> {
    let centroid = |t: &[u32; 3]| t.iter().map(|&v| positions[v as usize]).sum::<Vec3>() / 3.0;
    let (lo, hi) = triangles.iter().fold(
        (Vec3::splat(f32::INFINITY), Vec3::splat(f32::NEG_INFINITY)),
        |(lo, hi), t| {
            let c = centroid(t);
            (lo.min(c), hi.max(c))
        },
    );
    let extent = (hi - lo).max(Vec3::splat(f32::MIN_POSITIVE));
    const CELLS: f32 = ((1u32 << 21) - 1) as f32;
    triangles
        .iter()
        .map(|t| {
            let q = ((centroid(t) - lo) / extent * CELLS).clamp(Vec3::ZERO, Vec3::splat(CELLS));
            spread(q.x as u64) | spread(q.y as u64) << 1 | spread(q.z as u64) << 2
        })
        .collect()
}

/// The low 21 bits of `x`, each moved to every third bit.
fn spread(x: u64) -> u64 {
    let mut x = x & 0x1f_ffff;
    x = (x | x << 32) & 0x001f_0000_0000_ffff;
    x = (x | x << 16) & 0x001f_0000_ff00_00ff;
    x = (x | x << 8) & 0x100f_00f0_0f00_f00f;
    x = (x | x << 4) & 0x10c3_0c30_c30c_30c3;
    (x | x << 2) & 0x1249_2492_4924_9249
}

#[cfg(test)]
mod tests {
    use super::*;
    use halfedge::shapes;

    fn mesh_of(soup: halfedge::PolygonSoup) -> Mesh {
        Mesh::from_soup(&soup).expect("mesh").0
    }

    /// `mesh` with its faces in the order `perm` and each face's corners rotated by its
    /// index.
    fn reordered(mesh: &Mesh, perm: &[usize]) -> Mesh {
        let triangles: Vec<[u32; 3]> = perm
            .iter()
            .enumerate()
            .map(|(i, &f)| {
                let t = mesh.triangles()[f];
                let r = i % 3;
                [t[r], t[(r + 1) % 3], t[(r + 2) % 3]]
            })
            .collect();
        Mesh::from_triangles(mesh.positions().to_vec(), &triangles)
            .expect("mesh")
            .0
    }

    #[test]
    fn spreading_puts_each_bit_three_apart() {
        assert_eq!(spread(0b1), 0b1);
        assert_eq!(spread(0b11), 0b1001);
        assert_eq!(spread(0x1f_ffff).count_ones(), 21);
        assert_eq!(spread(1 << 20), 1 << 60);
    }

    #[test]
    fn a_shuffled_mesh_renumbers_to_the_same_mesh() {
        let mesh = mesh_of(shapes::icosphere(2));
        let n = mesh.num_faces();
        // A fixed permutation: multiply by a unit modulo n.
        let perm: Vec<usize> = (0..n).map(|i| (i * 37 + 11) % n).collect();
        let shuffled = reordered(&mesh, &perm);
        let a = Canonical::of(&mesh).expect("reordered");
        let b = Canonical::of(&shuffled).expect("reordered");
        assert_eq!(a.mesh.triangles(), b.mesh.triangles());
        assert_eq!(a.mesh.positions(), b.mesh.positions());
        // Face i of either stands for the same input face, through its own numbering.
        for i in 0..n {
            assert_eq!(perm[b.input_of[i] as usize], a.input_of[i] as usize);
        }
        // A canonical mesh is its own canonical form.
        assert!(Canonical::of(&a.mesh).is_none());
    }

    #[test]
    fn shuffled_faces_and_rotated_corners_get_the_same_parts() {
        // Two boxes of different sizes touching: a mesh with a clear split and ties (a
        // box's faces are alike).
        let mut soup = shapes::cube();
        let base = soup.positions.len() as u32;
        let small = shapes::cube();
        for p in &small.positions {
            soup.positions.push(*p * 0.5 + Vec3::new(1.0, 0.25, 0.25));
        }
        for p in 0..small.num_polygons() {
            let corners: Vec<u32> = small.polygon(p).iter().map(|c| c + base).collect();
            soup.push_polygon(&corners);
        }
        let once = halfedge::subdivide::loop_subdivide(&mesh_of(soup)).expect("subdivides");
        let mesh = halfedge::subdivide::loop_subdivide(&once).expect("subdivides");
        let n = mesh.num_faces();
        let perm: Vec<usize> = (0..n).map(|i| (i * 101 + 7) % n).collect();
        let shuffled = reordered(&mesh, &perm);
        let params = crate::Params {
            target_segments: Some(4),
            ..Default::default()
        };
        let a = crate::segment(&mesh, &params).expect("decomposes");
        let b = crate::segment(&shuffled, &params).expect("decomposes");
        let mut back = vec![0u32; n];
        for (i, &f) in perm.iter().enumerate() {
            back[f] = b.labels[i];
        }
        assert_eq!(
            crate::seg::normalise_labels(&back),
            a.labels.as_slice(),
            "the same parts in either order"
        );
    }
}
