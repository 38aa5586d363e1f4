//! Property tests of the mesh operations over random meshes: random subsets of the faces
//! of grids, tori and icospheres, with random vertex jitter and random labels.

use glam::{Mat4, Quat, Vec3};
use halfedge::{
    FaceId, HalfedgeId, Mesh, PolygonSoup, cut, holes, shapes, simplify, subdivide, transform,
};
use proptest::prelude::*;

/// A small deterministic generator, so one proptest seed describes a whole mesh.
struct Rng(u64);

impl Rng {
    fn next(&mut self) -> u64 {
        // xorshift64*
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        self.0.wrapping_mul(0x2545_F491_4F6C_DD1D)
    }
    fn unit(&mut self) -> f32 {
        (self.next() >> 40) as f32 / (1u64 << 24) as f32
    }
}

fn shape(kind: u8, a: usize, b: usize) -> PolygonSoup {
    match kind % 3 {
        0 => shapes::grid(a, b),
        1 => shapes::torus(a + 2, b + 2, 1.0, 0.35),
        _ => shapes::icosphere((a % 3) as u32),
    }
}

/// Faces of `soup` kept with probability `keep`, vertices jittered by up to `jitter`.
fn random_mesh(kind: u8, a: usize, b: usize, seed: u64, keep: f32, jitter: f32) -> Option<Mesh> {
    let (full, _) = Mesh::from_soup(&shape(kind, a, b)).ok()?;
    let mut rng = Rng(seed | 1);
    let mut tris = Vec::new();
    let mut uvs = full.corner_uvs().map(|_| Vec::new());
    for (f, t) in full.triangles().iter().enumerate() {
        if rng.unit() < keep {
            tris.push(*t);
            if let (Some(out), Some(src)) = (uvs.as_mut(), full.corner_uvs()) {
                out.extend_from_slice(&src[3 * f..3 * f + 3]);
            }
        }
    }
    if tris.is_empty() {
        return None;
    }
    let positions = full
        .positions()
        .iter()
        .map(|p| *p + (Vec3::new(rng.unit(), rng.unit(), rng.unit()) - 0.5) * jitter)
        .collect();
    let (mesh, _) = Mesh::from_triangles_with_uvs(positions, &tris, uvs).ok()?;
    Some(mesh)
}

fn mesh_strategy() -> impl Strategy<Value = Mesh> {
    (
        0u8..3,
        1usize..7,
        1usize..7,
        any::<u64>(),
        0.4f32..1.0,
        0.0f32..0.05,
    )
        .prop_filter_map("empty mesh", |(kind, a, b, seed, keep, jitter)| {
            random_mesh(kind, a, b, seed, keep, jitter)
        })
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(48))]

    #[test]
    fn built_meshes_validate(mesh in mesh_strategy()) {
        prop_assert!(mesh.validate().is_ok(), "{:?}", mesh.validate());
    }

    #[test]
    fn subdivision_quadruples_faces_and_keeps_topology(mesh in mesh_strategy()) {
        let sub = subdivide::loop_subdivide(&mesh).unwrap();
        prop_assert!(sub.validate().is_ok(), "{:?}", sub.validate());
        prop_assert_eq!(sub.num_faces(), 4 * mesh.num_faces());
        prop_assert_eq!(sub.num_vertices(), mesh.num_vertices() + mesh.num_edges());
        prop_assert_eq!(sub.genus(), mesh.genus());
        prop_assert_eq!(sub.euler_characteristic(), mesh.euler_characteristic());
        prop_assert_eq!(sub.boundary_loops().len(), mesh.boundary_loops().len());
        prop_assert_eq!(sub.connected_components().0, mesh.connected_components().0);
        prop_assert_eq!(sub.corner_uvs().is_some(), mesh.corner_uvs().is_some());
    }

    #[test]
    fn cut_parts_add_up_and_validate(mesh in mesh_strategy(), seed in any::<u64>(), k in 1u32..5) {
        let mut rng = Rng(seed | 1);
        let labels: Vec<u32> = (0..mesh.num_faces()).map(|_| (rng.next() % k as u64) as u32).collect();
        let parts = cut::cut_by_labels(&mesh, &labels).unwrap();
        let total: usize = parts.iter().map(|p| p.mesh.num_faces()).sum();
        prop_assert_eq!(total, mesh.num_faces());
        prop_assert!(parts.windows(2).all(|w| w[0].label < w[1].label));
        for part in &parts {
            prop_assert!(part.mesh.validate().is_ok(), "{:?}", part.mesh.validate());
            prop_assert_eq!(part.face_map.len(), part.mesh.num_faces());
            prop_assert_eq!(part.vertex_map.len(), part.mesh.num_vertices());
            for (f, &o) in part.face_map.iter().enumerate() {
                prop_assert_eq!(labels[o.idx()], part.label);
                let corners = part.mesh.triangles()[f].map(|v| part.vertex_map[v as usize].0);
                prop_assert_eq!(corners, mesh.triangles()[o.idx()]);
            }
        }
    }

    #[test]
    fn simplification_keeps_topology_and_maps_patches(mesh in mesh_strategy(), fraction in 0.0f64..1.0) {
        let target = 1 + (fraction * mesh.num_faces() as f64) as usize;
        let s = simplify(&mesh, target).unwrap();
        let proxy = &s.mesh;
        prop_assert!(proxy.validate().is_ok(), "{:?}", proxy.validate());
        prop_assert!(proxy.num_faces() <= mesh.num_faces());
        prop_assert_eq!(proxy.euler_characteristic(), mesh.euler_characteristic());
        prop_assert_eq!(proxy.boundary_loops().len(), mesh.boundary_loops().len());
        prop_assert_eq!(proxy.connected_components().0, mesh.connected_components().0);
        prop_assert_eq!(s.face_map.len(), mesh.num_faces());
        // Every proxy face's input faces: at least one, and one piece of the input.
        let mut size = vec![0usize; proxy.num_faces()];
        for p in &s.face_map {
            prop_assert!(p.idx() < proxy.num_faces());
            size[p.idx()] += 1;
        }
        let mut seen = vec![false; mesh.num_faces()];
        for start in 0..mesh.num_faces() {
            if seen[start] {
                continue;
            }
            let p = s.face_map[start];
            let (mut stack, mut reached) = (vec![start], 0);
            seen[start] = true;
            while let Some(f) = stack.pop() {
                reached += 1;
                for g in mesh.face_neighbours(FaceId::new(f)).into_iter().flatten() {
                    if !seen[g.idx()] && s.face_map[g.idx()] == p {
                        seen[g.idx()] = true;
                        stack.push(g.idx());
                    }
                }
            }
            prop_assert_eq!(reached, size[p.idx()], "proxy face {}'s input faces fall apart", p);
        }
    }

    #[test]
    fn filling_removes_exactly_one_loop(mesh in mesh_strategy(), pick in any::<usize>(), at in any::<usize>()) {
        let loops = mesh.boundary_loops();
        prop_assume!(!loops.is_empty());
        let ring = &loops[pick % loops.len()];
        let hole: HalfedgeId = ring[at % ring.len()];
        for filled in [holes::fill_hole_fan(&mesh, hole).unwrap(), holes::fill_hole_minimal(&mesh, hole).unwrap()] {
            prop_assert!(filled.validate().is_ok(), "{:?}", filled.validate());
            prop_assert_eq!(filled.boundary_loops().len(), loops.len() - 1);
            prop_assert_eq!(filled.connected_components().0, mesh.connected_components().0);
            prop_assert_eq!(&filled.triangles()[..mesh.num_faces()], mesh.triangles());
        }
    }

    #[test]
    fn transform_then_inverse_gives_positions_back(
        mesh in mesh_strategy(),
        axis in (-1.0f32..1.0, -1.0f32..1.0, 0.1f32..1.0),
        angle in -3.0f32..3.0,
        scale in (0.3f32..3.0, 0.3f32..3.0, 0.3f32..3.0),
        mirror in any::<bool>(),
        shift in (-5.0f32..5.0, -5.0f32..5.0, -5.0f32..5.0),
    ) {
        let s = Vec3::new(scale.0, scale.1, if mirror { -scale.2 } else { scale.2 });
        let m = Mat4::from_scale_rotation_translation(
            s,
            Quat::from_axis_angle(Vec3::new(axis.0, axis.1, axis.2).normalize(), angle),
            Vec3::new(shift.0, shift.1, shift.2),
        );
        let mut moved = mesh.clone();
        transform::transform(&mut moved, m);
        prop_assert!(moved.validate().is_ok(), "{:?}", moved.validate());
        prop_assert_eq!(moved.boundary_loops().len(), mesh.boundary_loops().len());
        transform::transform(&mut moved, m.inverse());
        prop_assert!(moved.validate().is_ok());
        // Mirrored twice: the corner order is back too.
        prop_assert_eq!(moved.triangles(), mesh.triangles());
        for (a, b) in mesh.positions().iter().zip(moved.positions()) {
            prop_assert!(a.distance(*b) < 1e-3 * (1.0 + a.length()), "{a} vs {b}");
        }
    }
}
