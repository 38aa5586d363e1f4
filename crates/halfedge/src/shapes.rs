//! Procedural shapes for tests, benchmarks and the default assets.

use crate::soup::PolygonSoup;
use glam::{Vec2, Vec3};
use std::f32::consts::TAU;

/// A unit cube centred at the origin, as six outward-facing quads.
pub fn cube() -> PolygonSoup {
    let mut soup = PolygonSoup {
        positions: (0..8)
            .map(|i| {
                Vec3::new(
                    if i & 1 == 0 { -0.5 } else { 0.5 },
                    if i & 2 == 0 { -0.5 } else { 0.5 },
                    if i & 4 == 0 { -0.5 } else { 0.5 },
                )
            })
            .collect(),
        ..Default::default()
    };
    for quad in [
        [0, 2, 3, 1],
        [4, 5, 7, 6],
        [0, 1, 5, 4],
        [2, 6, 7, 3],
        [0, 4, 6, 2],
        [1, 3, 7, 5],
    ] {
        soup.push_polygon(&quad);
    }
    soup
}

/// A torus around the z axis with `major` × `minor` quads split into triangles, radii `r_major`
/// and `r_minor`, and UVs that wrap once around each direction (seams duplicated per corner).
pub fn torus(major: usize, minor: usize, r_major: f32, r_minor: f32) -> PolygonSoup {
    let (major, minor) = (major.max(3), minor.max(3));
    let mut soup = PolygonSoup::default();
    for i in 0..major {
        let u = i as f32 / major as f32 * TAU;
        for j in 0..minor {
            let v = j as f32 / minor as f32 * TAU;
            let r = r_major + r_minor * v.cos();
            soup.positions
                .push(Vec3::new(r * u.cos(), r * u.sin(), r_minor * v.sin()));
        }
    }
    for i in 0..=major {
        for j in 0..=minor {
            soup.uvs
                .push(Vec2::new(i as f32 / major as f32, j as f32 / minor as f32));
        }
    }
    let vid = |i: usize, j: usize| ((i % major) * minor + j % minor) as u32;
    let tid = |i: usize, j: usize| (i * (minor + 1) + j) as u32;
    let mut uv_corners = Vec::new();
    for i in 0..major {
        for j in 0..minor {
            let quad = [(i, j), (i + 1, j), (i + 1, j + 1), (i, j + 1)];
            for tri in [[0, 1, 2], [0, 2, 3]] {
                let corners: Vec<u32> = tri.iter().map(|&k| vid(quad[k].0, quad[k].1)).collect();
                soup.push_polygon(&corners);
                uv_corners.extend(tri.iter().map(|&k| tid(quad[k].0, quad[k].1)));
            }
        }
    }
    soup.polygon_uvs = Some(uv_corners);
    soup
}

/// A Möbius strip of `2n` triangles about the z axis (centre radius 2, width 1), its ends
/// glued with a half twist: a surface with no consistent orientation, for the builder's
/// tests.
pub fn mobius_strip(n: u32) -> PolygonSoup {
    let n = n.max(3);
    let mut positions = Vec::new();
    for i in 0..n {
        let a = i as f32 / n as f32 * TAU;
        let w = a / 2.0;
        for s in [-1.0f32, 1.0] {
            let r = 2.0 + 0.5 * s * w.cos();
            positions.push(Vec3::new(r * a.cos(), r * a.sin(), 0.5 * s * w.sin()));
        }
    }
    let mut soup = PolygonSoup {
        positions,
        ..Default::default()
    };
    for i in 0..n {
        let (a0, a1) = (2 * i, 2 * i + 1);
        let (b0, b1) = if i + 1 == n {
            (1, 0)
        } else {
            (2 * i + 2, 2 * i + 3)
        };
        soup.push_polygon(&[a0, b0, a1]);
        soup.push_polygon(&[a1, b0, b1]);
    }
    soup
}

/// An icosphere of radius 1: the icosahedron with each triangle split `level` times into
/// four (20 · 4^level faces).
pub fn icosphere(level: u32) -> PolygonSoup {
    let t = (1.0 + 5f32.sqrt()) / 2.0;
    let mut positions: Vec<Vec3> = [
        [-1.0, t, 0.0],
        [1.0, t, 0.0],
        [-1.0, -t, 0.0],
        [1.0, -t, 0.0],
        [0.0, -1.0, t],
        [0.0, 1.0, t],
        [0.0, -1.0, -t],
        [0.0, 1.0, -t],
        [t, 0.0, -1.0],
        [t, 0.0, 1.0],
        [-t, 0.0, -1.0],
        [-t, 0.0, 1.0],
    ]
    .iter()
    .map(|p| Vec3::from_array(*p).normalize())
    .collect();
    let mut faces: Vec<[u32; 3]> = vec![
        [0, 11, 5],
        [0, 5, 1],
        [0, 1, 7],
        [0, 7, 10],
        [0, 10, 11],
        [1, 5, 9],
        [5, 11, 4],
        [11, 10, 2],
        [10, 7, 6],
        [7, 1, 8],
        [3, 9, 4],
        [3, 4, 2],
        [3, 2, 6],
        [3, 6, 8],
        [3, 8, 9],
        [4, 9, 5],
        [2, 4, 11],
        [6, 2, 10],
        [8, 6, 7],
        [9, 8, 1],
    ];
    for _ in 0..level {
        let mut midpoint = std::collections::HashMap::new();
        let mut mid = |a: u32, b: u32, positions: &mut Vec<Vec3>| -> u32 {
            *midpoint.entry((a.min(b), a.max(b))).or_insert_with(|| {
                positions.push(((positions[a as usize] + positions[b as usize]) * 0.5).normalize());
                positions.len() as u32 - 1
            })
        };
        let mut next = Vec::with_capacity(faces.len() * 4);
        for [a, b, c] in faces {
            let ab = mid(a, b, &mut positions);
            let bc = mid(b, c, &mut positions);
            let ca = mid(c, a, &mut positions);
            next.extend([[a, ab, ca], [b, bc, ab], [c, ca, bc], [ab, bc, ca]]);
        }
        faces = next;
    }
    PolygonSoup::from_triangles(positions, &faces)
}

/// A flat open grid in the xy plane of `nx` × `ny` cells, each split into two triangles,
/// spanning [0, 1]², with UVs equal to the position.
pub fn grid(nx: usize, ny: usize) -> PolygonSoup {
    let (nx, ny) = (nx.max(1), ny.max(1));
    let mut soup = PolygonSoup::default();
    for j in 0..=ny {
        for i in 0..=nx {
            let p = Vec2::new(i as f32 / nx as f32, j as f32 / ny as f32);
            soup.positions.push(p.extend(0.0));
            soup.uvs.push(p);
        }
    }
    let id = |i: usize, j: usize| (j * (nx + 1) + i) as u32;
    for j in 0..ny {
        for i in 0..nx {
            soup.push_polygon(&[id(i, j), id(i + 1, j), id(i + 1, j + 1)]);
            soup.push_polygon(&[id(i, j), id(i + 1, j + 1), id(i, j + 1)]);
        }
    }
    soup.polygon_uvs = Some(soup.polygon_vertices.clone());
    soup
}
