//! Welding: merging vertices that lie at the same place, so that faces written as a soup
//! (each with its own corners, as some OBJ, OFF and PLY exporters do) share their edges.
//!
//! [`Weld`] chooses the rule; the builder ([`crate::Mesh::from_soup_with`]) applies it
//! before any other repair:
//! - [`Weld::Auto`] (the default) merges vertices at bit-identical positions (after folding
//!   `-0.0` into `0.0`) *when the mesh as written falls apart*: when it has at least
//!   [`AUTO_MIN_PIECES`] vertex-connected pieces and merging at least halves their number (a
//!   soup, where every face is a piece; a mesh cut along its creases or seams). A mesh
//!   whose coincident vertices all lie in one piece (a seam split on purpose), or a few
//!   objects that only touch (two boxes face to face), is left as written.
//! - [`Weld::Exact`] always merges bit-identical positions.
//! - [`Weld::Tolerance`] merges every vertex within `tolerance × bounding-box diagonal` of an
//!   earlier kept vertex into the first such vertex (a greedy clustering in input order on a
//!   uniform grid of that cell size, so deterministic); `0` is `Exact`.
//! - [`Weld::Off`] keeps every vertex.
//!
//! Welding only renumbers face corners: every face stays, in its order, so a labelling of
//! the built mesh maps back to the input's faces through `Mesh::face_source` as before.
//! Faces that welding collapses (two corners merged) are then dropped as degenerate, and
//! faces that become copies of another as duplicates, by the builder's later rules.

use glam::Vec3;
use std::collections::HashMap;
use std::hash::{BuildHasherDefault, Hasher};

/// The fewest pieces as written for which [`Weld::Auto`] welds.
pub const AUTO_MIN_PIECES: usize = 4;

/// How the builder merges coincident vertices.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub enum Weld {
    /// Merge bit-identical positions when the mesh as written falls apart into pieces.
    #[default]
    Auto,
    /// Keep every vertex as written.
    Off,
    /// Always merge bit-identical positions.
    Exact,
    /// Merge vertices within this fraction of the bounding box's diagonal.
    Tolerance(f32),
}

impl std::str::FromStr for Weld {
    type Err = String;

    /// `auto`, `off`, `exact`, or a tolerance relative to the bounding box's diagonal
    /// (a number in [0, 0.1]).
    fn from_str(s: &str) -> Result<Weld, String> {
        match s {
            "auto" => Ok(Weld::Auto),
            "off" => Ok(Weld::Off),
            "exact" => Ok(Weld::Exact),
            _ => match s.parse::<f32>() {
                Ok(0.0) => Ok(Weld::Exact),
                Ok(t) if (0.0..=0.1).contains(&t) => Ok(Weld::Tolerance(t)),
                _ => Err(format!(
                    "`{s}` is not a weld mode: give off, exact, auto, or a tolerance relative \
                     to the bounding box's diagonal in [0, 0.1] (e.g. 1e-6)"
                )),
            },
        }
    }
}

/// For each vertex, the vertex it merges into under `weld` (itself when it stays), or
/// `None` when nothing merges. `triangles` decide [`Weld::Auto`].
pub(crate) fn representatives(
    positions: &[Vec3],
    triangles: &[[u32; 3]],
    weld: Weld,
) -> Option<Vec<u32>> {
    match weld {
        Weld::Off => None,
        Weld::Exact => exact(positions),
        Weld::Tolerance(t) if t <= 0.0 => exact(positions),
        Weld::Tolerance(t) => within(positions, t),
        Weld::Auto => {
            // The pieces first: a mesh in one piece (most files) needs no position hashing.
            let written = pieces(positions.len(), triangles, None);
            if written < AUTO_MIN_PIECES {
                return None;
            }
            let rep = exact(positions)?;
            (2 * pieces(positions.len(), triangles, Some(&rep)) <= written).then_some(rep)
        }
    }
}

/// Bit-identical positions merged into their first vertex; `None` when all are distinct.
fn exact(positions: &[Vec3]) -> Option<Vec<u32>> {
    let mut index: HashMap<u128, u32, BuildHasherDefault<PositionHasher>> =
        HashMap::with_capacity_and_hasher(positions.len(), Default::default());
    let mut rep = Vec::with_capacity(positions.len());
    let mut merged = false;
    for (v, &p) in positions.iter().enumerate() {
        let r = *index.entry(position_key(p)).or_insert(v as u32);
        merged |= r != v as u32;
        rep.push(r);
    }
    merged.then_some(rep)
}

/// Vertices within `relative × diagonal` of an earlier kept vertex merged into it.
fn within(positions: &[Vec3], relative: f32) -> Option<Vec<u32>> {
    let (lo, hi) = positions.iter().fold(
        (Vec3::splat(f32::INFINITY), Vec3::splat(f32::NEG_INFINITY)),
        |(lo, hi), &p| (lo.min(p), hi.max(p)),
    );
    let tol = relative * (hi - lo).length();
    if tol.is_nan() || tol <= 0.0 {
        return exact(positions);
    }
    let cell = |p: Vec3| ((p - lo) / tol).floor().as_ivec3();
    let mut grid: HashMap<glam::IVec3, Vec<u32>> = HashMap::new();
    let mut rep = Vec::with_capacity(positions.len());
    let mut merged = false;
    for (v, &p) in positions.iter().enumerate() {
        let c = cell(p);
        let mut found = None;
        'search: for dz in -1..=1 {
            for dy in -1..=1 {
                for dx in -1..=1 {
                    let Some(kept) = grid.get(&(c + glam::IVec3::new(dx, dy, dz))) else {
                        continue;
                    };
                    if let Some(&k) = kept
                        .iter()
                        .find(|&&k| positions[k as usize].distance(p) <= tol)
                    {
                        found = Some(k);
                        break 'search;
                    }
                }
            }
        }
        let r = found.unwrap_or_else(|| {
            grid.entry(c).or_default().push(v as u32);
            v as u32
        });
        merged |= r != v as u32;
        rep.push(r);
    }
    merged.then_some(rep)
}

/// Pieces of the vertices the triangles use, joined through shared corners after the
/// vertices are renamed by `rep` (when given).
fn pieces(num_vertices: usize, triangles: &[[u32; 3]], rep: Option<&[u32]>) -> usize {
    let mut parent: Vec<u32> = (0..num_vertices as u32).collect();
    fn find(parent: &mut [u32], mut v: u32) -> u32 {
        while parent[v as usize] != v {
            parent[v as usize] = parent[parent[v as usize] as usize];
            v = parent[v as usize];
        }
        v
    }
    let mut used = vec![false; num_vertices];
    for t in triangles {
        let [a, b, c] = match rep {
            Some(rep) => t.map(|v| rep[v as usize]),
            None => *t,
        };
        for v in [a, b, c] {
            used[v as usize] = true;
        }
        for (x, y) in [(a, b), (b, c)] {
            let (rx, ry) = (find(&mut parent, x), find(&mut parent, y));
            if rx != ry {
                parent[rx.max(ry) as usize] = rx.min(ry);
            }
        }
    }
    (0..num_vertices as u32)
        .filter(|&v| used[v as usize] && find(&mut parent, v) == v)
        .count()
}

/// The welding key of a position: its bits, with `-0.0` folded into `0.0` (they compare
/// equal but differ in bits).
#[inline]
pub(crate) fn position_key(p: Vec3) -> u128 {
    let bits = |x: f32| u128::from((x + 0.0).to_bits());
    bits(p.x) | bits(p.y) << 32 | bits(p.z) << 64
}

/// A fast hasher for welding keys, which come from a file and are not adversarial in any
/// way that matters: a crafted file can at worst make its own loading slower.
#[derive(Default)]
pub(crate) struct PositionHasher(u64);

impl Hasher for PositionHasher {
    fn finish(&self) -> u64 {
        self.0
    }

    fn write(&mut self, bytes: &[u8]) {
        for &b in bytes {
            self.0 = (self.0 ^ u64::from(b)).wrapping_mul(0x100_0000_01b3);
        }
    }

    #[inline]
    fn write_u128(&mut self, v: u128) {
        let (lo, hi) = (v as u64, (v >> 64) as u64);
        let h = (lo ^ hi.wrapping_mul(0x9e37_79b9_7f4a_7c15)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        // Both the low bits (bucket) and the high bits (control byte) must vary.
        self.0 = h ^ (h >> 31);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Two triangles sharing an edge, written as a soup: six vertices.
    fn soup() -> (Vec<Vec3>, Vec<[u32; 3]>) {
        let p = [
            [0., 0., 0.],
            [1., 0., 0.],
            [0., 1., 0.],
            [1., 0., 0.],
            [1., 1., 0.],
            [-0., 1., 0.],
        ];
        (
            p.iter().map(|&a| Vec3::from_array(a)).collect(),
            vec![[0, 1, 2], [3, 4, 5]],
        )
    }

    #[test]
    fn exact_merges_bit_identical_positions_and_signed_zero() {
        let (p, t) = soup();
        let rep = representatives(&p, &t, Weld::Exact).expect("merges");
        assert_eq!(rep, vec![0, 1, 2, 1, 4, 2]);
        assert_eq!(representatives(&p, &t, Weld::Off), None);
    }

    #[test]
    fn auto_welds_only_when_the_mesh_falls_apart() {
        // Two pieces that touch: left as written.
        let (p, t) = soup();
        assert_eq!(representatives(&p, &t, Weld::Auto), None);
        // A strip of four triangles written as a soup: welded.
        let corners = [[0., 0.], [1., 0.], [0., 1.], [1., 1.], [2., 0.], [2., 1.]];
        let strip = [[0, 1, 2], [1, 3, 2], [1, 4, 3], [4, 5, 3]];
        let q: Vec<Vec3> = strip
            .iter()
            .flatten()
            .map(|&v| {
                let [x, y]: [f32; 2] = corners[v as usize];
                Vec3::new(x, y, 0.0)
            })
            .collect();
        let soup: Vec<[u32; 3]> = (0..4).map(|f| [3 * f, 3 * f + 1, 3 * f + 2]).collect();
        let rep = representatives(&q, &soup, Weld::Auto).expect("welds");
        assert_eq!(rep, vec![0, 1, 2, 1, 4, 2, 1, 7, 4, 7, 10, 4]);
        // One piece with a duplicate vertex used by nothing else: welding joins nothing.
        let q = vec![p[0], p[1], p[2], p[1]];
        assert_eq!(
            representatives(&q, &[[0, 1, 2], [0, 3, 2]], Weld::Auto),
            None
        );
        assert!(representatives(&q, &[[0, 1, 2], [0, 3, 2]], Weld::Exact).is_some());
    }

    #[test]
    fn tolerance_merges_near_vertices_only() {
        let (mut p, t) = soup();
        p[3] += Vec3::new(1e-4, 0.0, 0.0);
        p[5] += Vec3::new(0.0, 0.3, 0.0);
        // The diagonal is about 1.7 (with p[5] moved up): 1e-3 of it reaches p[3], not p[5].
        let rep = representatives(&p, &t, Weld::Tolerance(1e-3)).expect("merges");
        assert_eq!(rep, vec![0, 1, 2, 1, 4, 5]);
        assert_eq!(representatives(&p, &t, Weld::Exact), None);
    }

    #[test]
    fn parses_the_command_line_forms() {
        assert_eq!("off".parse::<Weld>(), Ok(Weld::Off));
        assert_eq!("exact".parse::<Weld>(), Ok(Weld::Exact));
        assert_eq!("0".parse::<Weld>(), Ok(Weld::Exact));
        assert_eq!("1e-6".parse::<Weld>(), Ok(Weld::Tolerance(1e-6)));
        assert!("0.5".parse::<Weld>().unwrap_err().contains("[0, 0.1]"));
        assert!("glue".parse::<Weld>().is_err());
    }
}
