//! Outward orientation: after the builder makes each component's faces agree with each
//! other, it turns every component whose faces point inwards inside out again, so that
//! concave and convex (which the decomposition reads off the dihedral angles) mean what
//! they should.
//!
//! The rule, per component (faces connected across consistently oriented two-face edges):
//! - **Closed** (no boundary edge): the signed volume `Σ (a − c) · ((b − c) × (d − c)) / 6`
//!   over its triangles `(a, b, d)` is the enclosed volume, positive when the faces point
//!   outwards, whatever the reference point `c`. A negative volume turns the component.
//! - **Open**: the signed solid angle that the component subtends at its area-weighted
//!   centroid `c` (Van Oosterom and Strackee's formula per triangle), positive where the
//!   faces look away from `c`. The component is turned only when it wraps `c` over more
//!   than 5/8 of the sphere of directions facing it (solid angle below −2.5π): a closed
//!   surface with holes (close to −4π), a tube, a bowl (about −2.9π from its centroid) or
//!   a car body without its underside is decided; a surface with no clear inside, such as
//!   a terrain, a sheet, a shallow fold (near ±2π) or a saddle, is left as written, since
//!   either side could be meant as the outside.
//! - **Not orientable** (a Möbius strip or Klein bottle, whose non-orientable edges the
//!   builder opened): it has no inside, so it is left as written and counted
//!   (`BuildReport::unoriented_components`), which the summary line states.
//!
//! Sums run in f64, about the component's centroid, so that neither the mesh's offset from
//! the origin nor its size loses the sign.

use crate::ids::NONE;
use glam::{DVec3, Vec3};

/// What [`decide`] found: the faces to turn, and the components turned and left.
pub(crate) struct Outward {
    /// Per face, whether it lies on a component to turn inside out.
    pub flip: Vec<bool>,
    /// Components turned inside out.
    pub inverted: usize,
    /// Components left as written because they are not orientable.
    pub unoriented: usize,
    /// Edge-connected components of the mesh.
    pub components: usize,
}

/// Decides each component's side. `opposite` is the builder's edge matching (`NONE` on
/// boundary, non-manifold and non-orientable edges); `non_orientable` lists faces on an
/// edge that could not be made consistent.
///
/// Every pass runs over the faces in order (components by union–find over the matched
/// edges, then one pass for closedness and the volumes), so a large mesh is read as it lies
/// in memory; only open components gather their faces, for the solid angle.
pub(crate) fn decide(
    positions: &[Vec3],
    triangles: &[[u32; 3]],
    opposite: &[u32],
    non_orientable: &[u32],
) -> Outward {
    let nf = triangles.len();
    let (component, count) = components(opposite, nf);
    let mut first = vec![NONE; count];
    let mut closed = vec![true; count];
    let mut orientable = vec![true; count];
    for f in 0..nf {
        let c = component[f] as usize;
        if first[c] == NONE {
            first[c] = f as u32;
        }
        if opposite[3 * f..3 * f + 3].contains(&NONE) {
            closed[c] = false;
        }
    }
    for &f in non_orientable {
        orientable[component[f as usize] as usize] = false;
    }
    let corners = |f: usize| triangles[f].map(|v| positions[v as usize].as_dvec3());
    // Closed components: the signed volume, about the first corner of their first face.
    let mut volume = vec![0.0f64; count];
    for f in 0..nf {
        let c = component[f] as usize;
        if closed[c] && orientable[c] {
            let o = corners(first[c] as usize)[0];
            let [a, b, d] = corners(f).map(|p| p - o);
            volume[c] += a.dot(b.cross(d));
        }
    }
    let mut inside_out: Vec<bool> = (0..count)
        .map(|c| closed[c] && orientable[c] && volume[c] < 0.0)
        .collect();
    let open: Vec<usize> = (0..count)
        .filter(|&c| !closed[c] && orientable[c])
        .collect();
    if !open.is_empty() {
        let mut faces_of: Vec<Vec<usize>> = vec![Vec::new(); count];
        for f in 0..nf {
            let c = component[f] as usize;
            if !closed[c] && orientable[c] {
                faces_of[c].push(f);
            }
        }
        for c in open {
            inside_out[c] =
                solid_angle(positions, triangles, &faces_of[c]) < -2.5 * std::f64::consts::PI;
        }
    }
    Outward {
        flip: (0..nf).map(|f| inside_out[component[f] as usize]).collect(),
        inverted: inside_out.iter().filter(|&&t| t).count(),
        unoriented: orientable.iter().filter(|&&o| !o).count(),
        components: count,
    }
}

/// The edge-connected component of every face, numbered in order of their first face, and
/// their count: union–find over the matched edges, each root the component's first face.
fn components(opposite: &[u32], nf: usize) -> (Vec<u32>, usize) {
    fn find(parent: &mut [u32], mut f: u32) -> u32 {
        while parent[f as usize] != f {
            parent[f as usize] = parent[parent[f as usize] as usize];
            f = parent[f as usize];
        }
        f
    }
    let mut parent: Vec<u32> = (0..nf as u32).collect();
    for f in 0..nf as u32 {
        for &o in &opposite[3 * f as usize..3 * f as usize + 3] {
            if o != NONE && o / 3 < f {
                let (a, b) = (find(&mut parent, f), find(&mut parent, o / 3));
                if a != b {
                    parent[a.max(b) as usize] = a.min(b);
                }
            }
        }
    }
    let mut label = vec![0u32; nf];
    let mut count = 0;
    for f in 0..nf as u32 {
        let r = find(&mut parent, f);
        label[f as usize] = if r == f {
            count += 1;
            count as u32 - 1
        } else {
            label[r as usize]
        };
    }
    (label, count)
}

/// The signed solid angle the faces subtend at their area-weighted centroid.
fn solid_angle(positions: &[Vec3], triangles: &[[u32; 3]], faces: &[usize]) -> f64 {
    let corners = |f: usize| triangles[f].map(|v| positions[v as usize].as_dvec3());
    // The first corner as a provisional origin keeps the sums small wherever the mesh is.
    let o = corners(faces[0])[0];
    let (mut weighted, mut area) = (DVec3::ZERO, 0.0);
    for &f in faces {
        let [a, b, c] = corners(f).map(|p| p - o);
        let w = (b - a).cross(c - a).length();
        weighted += w * (a + b + c);
        area += w;
    }
    let centre = if area > 0.0 {
        o + weighted / (3.0 * area)
    } else {
        o
    };
    let mut total = 0.0;
    for &f in faces {
        let [a, b, c] = corners(f).map(|p| p - centre);
        let (la, lb, lc) = (a.length(), b.length(), c.length());
        let denominator = la * lb * lc + a.dot(b) * lc + a.dot(c) * lb + b.dot(c) * la;
        total += 2.0 * a.dot(b.cross(c)).atan2(denominator);
    }
    total
}

#[cfg(test)]
mod tests {
    use crate::{Mesh, PolygonSoup, shapes};

    fn reversed(mut soup: PolygonSoup) -> PolygonSoup {
        soup.reverse_polygons(|_| true);
        soup
    }

    /// The enclosed volume, worked out from the triangles alone.
    fn volume(mesh: &Mesh) -> f64 {
        mesh.triangles()
            .iter()
            .map(|t| {
                let [a, b, c] = t.map(|v| mesh.positions()[v as usize].as_dvec3());
                a.dot(b.cross(c)) / 6.0
            })
            .sum()
    }

    #[test]
    fn an_inside_out_sphere_is_turned_and_counted() {
        let (clean, clean_report) = Mesh::from_soup(&shapes::icosphere(2)).expect("sphere");
        assert_eq!(clean_report.inverted_components, 0);
        let (mesh, report) = Mesh::from_soup(&reversed(shapes::icosphere(2))).expect("sphere");
        assert_eq!(report.inverted_components, 1);
        assert!(report.summary().contains("1 inside-out components turned"));
        assert!(volume(&mesh) > 3.0, "{}", volume(&mesh));
        assert!((volume(&mesh) - volume(&clean)).abs() < 1e-9);
        // Every face is the clean face with its corners in the same cyclic order.
        for (a, b) in mesh.triangles().iter().zip(clean.triangles()) {
            let turns = [*a, [a[1], a[2], a[0]], [a[2], a[0], a[1]]];
            assert!(turns.contains(b), "{a:?} vs {b:?}");
        }
    }

    #[test]
    fn an_open_bowl_turns_to_face_away_from_its_centroid() {
        // The upper half of an icosphere, inside out.
        let soup = shapes::icosphere(2);
        let mut half = PolygonSoup {
            positions: soup.positions.clone(),
            ..Default::default()
        };
        for p in 0..soup.num_polygons() {
            let c = soup.polygon(p);
            if c.iter().all(|&v| soup.positions[v as usize].z >= -1e-6) {
                let mut r = c.to_vec();
                r.reverse();
                half.push_polygon(&r);
            }
        }
        let (mesh, report) = Mesh::from_soup(&half).expect("bowl");
        assert_eq!(report.inverted_components, 1, "{report:?}");
        // Outward: the top face's normal points up.
        let top = (0..mesh.num_faces())
            .max_by(|&a, &b| {
                let z = |f: usize| mesh.face_centroid(crate::FaceId(f as u32)).z;
                z(a).total_cmp(&z(b))
            })
            .expect("faces");
        assert!(mesh.face_normal(crate::FaceId(top as u32)).z > 0.5);
    }

    #[test]
    fn a_flat_sheet_is_left_as_written_either_way() {
        for soup in [shapes::grid(4, 3), reversed(shapes::grid(4, 3))] {
            let z = soup.positions.clone();
            let (mesh, report) = Mesh::from_soup(&soup).expect("grid");
            assert_eq!(report.inverted_components, 0);
            assert_eq!(mesh.positions(), &z[..]);
        }
    }
}
