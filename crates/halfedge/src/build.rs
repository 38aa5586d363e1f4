//! Building a half-edge mesh from a polygon soup, with the repairs real files need.
//!
//! The rules, in the order they are applied ([`BuildOptions`] chooses the welding and
//! whether components are turned outwards; [`Mesh::from_soup`] does both):
//! 0. Vertices at the same position are merged as [`crate::weld`] describes
//!    (`welded_vertices`); by default only where that joins pieces a soup left apart.
//! 1. Polygons with more than three corners are triangulated by ear clipping in their
//!    best-fit plane (correct for non-convex planar polygons; a fan is the fallback when
//!    no ear exists, e.g. for a polygon folded onto itself). `Mesh::face_source` maps each
//!    triangle back to its polygon.
//! 2. Triangles that repeat a vertex are dropped (`degenerate_faces`); triangles with
//!    three distinct but collinear corners are kept (`zero_area_faces`): they are
//!    topologically sound and every geometric query handles a zero normal.
//! 3. A triangle on the same three vertices as an earlier one is dropped
//!    (`duplicate_faces`), whatever its orientation.
//! 4. Vertices no face uses are removed (`unused_vertices`); `Mesh::vertex_source` maps
//!    the rest back to the source.
//! 5. Where neighbouring faces disagree on orientation, faces are flipped so that every
//!    orientable component is consistently oriented (`flipped_faces`), keeping the
//!    majority's orientation. Where the component is not orientable (a Möbius strip), the
//!    edges that cannot be made consistent stay open (`non_orientable_edges`).
//!    Then each component whose faces point inwards is turned inside out
//!    (`inverted_components`; the rule for closed and open components is in
//!    [`crate::outward`]); a non-orientable one has no inside and is left as written
//!    (`unoriented_components`).
//! 6. An edge with three or more faces is split: none of its faces is connected across
//!    it (`non_manifold_edges`), so each face keeps a consistent neighbourhood.
//! 7. A vertex whose faces form several fans (a bow-tie) is split into one vertex per fan,
//!    at the same position (`non_manifold_vertices` counts the extra copies).

use crate::error::{Error, Result};
use crate::ids::{HalfedgeId, NONE};
use crate::mesh::Mesh;
use crate::outward;
use crate::soup::PolygonSoup;
use crate::weld::Weld;
use glam::{Vec2, Vec3};

/// What the builder found and repaired; all zero for a clean closed manifold.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct BuildReport {
    /// Polygons in the source.
    pub polygons: usize,
    /// Polygons with more than three corners that were triangulated.
    pub triangulated_polygons: usize,
    /// Triangles dropped because they repeat a vertex.
    pub degenerate_faces: usize,
    /// Triangles dropped because an earlier one has the same vertices.
    pub duplicate_faces: usize,
    /// Triangles kept although their corners are collinear (zero area).
    pub zero_area_faces: usize,
    /// Source vertices no face uses, removed.
    pub unused_vertices: usize,
    /// Faces flipped to agree with their neighbours' orientation.
    pub flipped_faces: usize,
    /// Edges left open because the surface is not orientable there.
    pub non_orientable_edges: usize,
    /// Edges with three or more faces, split.
    pub non_manifold_edges: usize,
    /// Extra vertices made by splitting non-manifold vertices.
    pub non_manifold_vertices: usize,
    /// Vertices merged into another at the same position (welding).
    pub welded_vertices: usize,
    /// Components whose faces pointed inwards, turned inside out.
    pub inverted_components: usize,
    /// Non-orientable components, whose orientation is left as written (no inside).
    pub unoriented_components: usize,
}

/// Choices of the builder beyond its fixed repairs.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BuildOptions {
    /// How coincident vertices are merged.
    pub weld: Weld,
    /// Whether each component is turned to face outwards ([`crate::outward`]).
    pub outward: bool,
}

impl Default for BuildOptions {
    /// What a file needs: welding where it joins pieces, and outward faces.
    fn default() -> Self {
        BuildOptions {
            weld: Weld::Auto,
            outward: true,
        }
    }
}

impl BuildOptions {
    /// The faces as the caller made them: no welding, no turning (for meshes derived from
    /// one already built: parts, fills, subdivisions).
    pub const AS_GIVEN: BuildOptions = BuildOptions {
        weld: Weld::Off,
        outward: false,
    };
}

impl BuildReport {
    /// Whether nothing had to be dropped, flipped or split.
    pub fn is_clean(&self) -> bool {
        self.degenerate_faces == 0
            && self.duplicate_faces == 0
            && self.unused_vertices == 0
            && self.flipped_faces == 0
            && self.non_orientable_edges == 0
            && self.non_manifold_edges == 0
            && self.non_manifold_vertices == 0
            && self.welded_vertices == 0
            && self.inverted_components == 0
            && self.unoriented_components == 0
    }

    /// One line listing the repairs made, e.g. `2 duplicate faces dropped, 1 vertex split`.
    pub fn summary(&self) -> String {
        let items = [
            (self.degenerate_faces, "degenerate faces dropped"),
            (self.duplicate_faces, "duplicate faces dropped"),
            (self.zero_area_faces, "zero-area faces kept"),
            (self.unused_vertices, "unused vertices removed"),
            (self.flipped_faces, "faces reoriented"),
            (self.non_orientable_edges, "non-orientable edges opened"),
            (self.non_manifold_edges, "non-manifold edges split"),
            (self.non_manifold_vertices, "non-manifold vertices split"),
            (self.welded_vertices, "coincident vertices welded"),
            (self.inverted_components, "inside-out components turned"),
            (
                self.unoriented_components,
                "non-orientable components left as written (they have no inside)",
            ),
        ];
        let parts: Vec<String> = items
            .iter()
            .filter(|(n, _)| *n > 0)
            .map(|(n, what)| format!("{n} {what}"))
            .collect();
        if parts.is_empty() {
            "clean".to_string()
        } else {
            parts.join(", ")
        }
    }
}

impl Mesh {
    /// Builds a mesh from a polygon soup, triangulating and repairing as the module
    /// documentation describes, with the default [`BuildOptions`]. Fails on coordinates that
    /// are not finite, indices out of range, polygons with fewer than three corners, and
    /// meshes too large for 32-bit ids.
    pub fn from_soup(soup: &PolygonSoup) -> Result<(Mesh, BuildReport)> {
        Self::from_soup_with(soup, BuildOptions::default())
    }

    /// [`Mesh::from_soup`] with the welding and orientation `options` choose.
    pub fn from_soup_with(
        soup: &PolygonSoup,
        options: BuildOptions,
    ) -> Result<(Mesh, BuildReport)> {
        check_positions(&soup.positions)?;
        if soup.polygon_offsets.first().is_some_and(|&o| o != 0)
            || soup.polygon_offsets.windows(2).any(|w| w[0] > w[1])
            || soup
                .polygon_offsets
                .last()
                .is_some_and(|&o| o as usize != soup.polygon_vertices.len())
        {
            return Err(Error::InvalidMesh(
                "polygon offsets are not increasing from 0 to the corner count".into(),
            ));
        }
        if let Some(uv_idx) = &soup.polygon_uvs {
            if uv_idx.len() != soup.polygon_vertices.len() {
                return Err(Error::InvalidMesh(format!(
                    "{} texture-coordinate corners for {} vertex corners",
                    uv_idx.len(),
                    soup.polygon_vertices.len()
                )));
            }
            if let Some((c, &t)) = uv_idx
                .iter()
                .enumerate()
                .find(|&(_, &t)| t as usize >= soup.uvs.len())
            {
                return Err(Error::InvalidMesh(format!(
                    "corner {c} refers to texture coordinate {t}, but there are {}",
                    soup.uvs.len()
                )));
            }
        }
        let (mut mesh, report) = match options.weld {
            Weld::Auto if options.outward => build_deciding_weld(soup, options)?,
            _ => {
                let t = triangulate(soup)?;
                build(soup.positions.clone(), t, options)?.0
            }
        };
        mesh.coordinate_origin = soup.origin;
        Ok((mesh, report))
    }

    /// Builds a mesh from triangles, with the repairs of [`Mesh::from_soup`] but no welding
    /// or turning ([`BuildOptions::AS_GIVEN`]): for meshes made from a built one.
    pub fn from_triangles(
        positions: Vec<Vec3>,
        triangles: &[[u32; 3]],
    ) -> Result<(Mesh, BuildReport)> {
        Self::from_triangles_with_uvs(positions, triangles, None)
    }

    /// Builds a mesh from triangles with optional per-corner UVs (three per triangle, in
    /// corner order), with the repairs of [`Mesh::from_soup`] but no welding or turning.
    pub fn from_triangles_with_uvs(
        positions: Vec<Vec3>,
        triangles: &[[u32; 3]],
        corner_uvs: Option<Vec<Vec2>>,
    ) -> Result<(Mesh, BuildReport)> {
        check_positions(&positions)?;
        let nv = positions.len();
        if let Some((f, _)) = triangles
            .iter()
            .enumerate()
            .find(|(_, t)| t.iter().any(|&v| v as usize >= nv))
        {
            return Err(Error::InvalidMesh(format!(
                "triangle {f} refers to a vertex out of range ({nv} vertices)"
            )));
        }
        if let Some(uvs) = &corner_uvs
            && uvs.len() != 3 * triangles.len()
        {
            return Err(Error::InvalidMesh(format!(
                "{} corner uvs for {} triangles (need 3 each)",
                uvs.len(),
                triangles.len()
            )));
        }
        let report = BuildReport {
            polygons: triangles.len(),
            ..Default::default()
        };
        let face_source = (0..triangles.len() as u32).collect();
        let given = Triangulated {
            triangles: triangles.to_vec(),
            face_source,
            corner_uvs,
            report,
        };
        Ok(build(positions, given, BuildOptions::AS_GIVEN)?.0)
    }
}

/// The soup's polygons as triangles, with each triangle's polygon and corner uvs, and the
/// report's polygon counts.
struct Triangulated {
    triangles: Vec<[u32; 3]>,
    face_source: Vec<u32>,
    corner_uvs: Option<Vec<Vec2>>,
    report: BuildReport,
}

/// Triangulates every polygon of a soup whose offsets and uv corners were checked; fails on
/// a polygon of fewer than three corners or one that refers to a missing vertex.
fn triangulate(soup: &PolygonSoup) -> Result<Triangulated> {
    let np = soup.num_polygons();
    let nv = soup.positions.len();
    let mut report = BuildReport {
        polygons: np,
        ..Default::default()
    };
    let mut triangles = Vec::with_capacity(soup.polygon_vertices.len().saturating_sub(2 * np));
    let mut face_source = Vec::with_capacity(triangles.capacity());
    let mut corner_uvs: Option<Vec<Vec2>> = soup
        .polygon_uvs
        .as_ref()
        .map(|_| Vec::with_capacity(3 * triangles.capacity()));
    let mut ears = Vec::new();
    for p in 0..np {
        let (s, e) = (
            soup.polygon_offsets[p] as usize,
            soup.polygon_offsets[p + 1] as usize,
        );
        let corners = &soup.polygon_vertices[s..e];
        if corners.len() < 3 {
            return Err(Error::InvalidMesh(format!(
                "polygon {p} has {} corners; a face needs at least 3",
                corners.len()
            )));
        }
        if let Some(&bad) = corners.iter().find(|&&v| v as usize >= nv) {
            return Err(Error::InvalidMesh(format!(
                "polygon {p} refers to vertex {bad}, but there are {nv} vertices"
            )));
        }
        if let &[a, b, c] = corners {
            triangles.push([a, b, c]);
            face_source.push(p as u32);
            if let (Some(out), Some(uv_idx)) = (corner_uvs.as_mut(), &soup.polygon_uvs) {
                out.extend(uv_idx[s..e].iter().map(|&t| soup.uvs[t as usize]));
            }
            continue;
        }
        ears.clear();
        {
            report.triangulated_polygons += 1;
            triangulate_polygon(&soup.positions, corners, &mut ears);
        }
        for &[a, b, c] in &ears {
            triangles.push([corners[a], corners[b], corners[c]]);
            face_source.push(p as u32);
            if let (Some(out), Some(uv_idx)) = (corner_uvs.as_mut(), &soup.polygon_uvs) {
                for k in [a, b, c] {
                    out.push(soup.uvs[uv_idx[s + k] as usize]);
                }
            }
        }
    }
    Ok(Triangulated {
        triangles,
        face_source,
        corner_uvs,
        report,
    })
}

/// The build with [`Weld::Auto`]: welding only where a soup falls apart, decided without
/// hashing positions for the meshes that cannot fall apart. A first build without welding
/// counts the mesh's edge-connected components, which are at least as many as the
/// vertex-connected pieces the rule counts (when no face was dropped); only where that
/// count reaches [`crate::weld::AUTO_MIN_PIECES`], or faces were dropped, is the rule itself
/// asked, and the mesh built again with the welding it chooses. The result is the one a
/// build that welded first would give.
fn build_deciding_weld(soup: &PolygonSoup, options: BuildOptions) -> Result<(Mesh, BuildReport)> {
    let unwelded = BuildOptions {
        weld: Weld::Off,
        ..options
    };
    let (built, components) = build(soup.positions.clone(), triangulate(soup)?, unwelded)?;
    let dropped = built.1.degenerate_faces + built.1.duplicate_faces > 0;
    if components < crate::weld::AUTO_MIN_PIECES && !dropped {
        return Ok(built);
    }
    let t = triangulate(soup)?;
    if crate::weld::representatives(&soup.positions, &t.triangles, Weld::Auto).is_none() {
        return Ok(built);
    }
    let welded = BuildOptions {
        weld: Weld::Exact,
        ..options
    };
    Ok(build(soup.positions.clone(), t, welded)?.0)
}

fn check_positions(positions: &[Vec3]) -> Result<()> {
    if let Some((i, p)) = positions.iter().enumerate().find(|(_, p)| !p.is_finite()) {
        return Err(Error::InvalidMesh(format!(
            "vertex {i} has a coordinate that is not a finite number: ({}, {}, {})",
            p.x, p.y, p.z
        )));
    }
    if positions.len() >= NONE as usize {
        return Err(Error::InvalidMesh(format!(
            "{} vertices exceed the 32-bit index range",
            positions.len()
        )));
    }
    Ok(())
}

/// Ear clipping of one polygon in the plane of its Newell normal. Pushes corner-index
/// triples (indices into `corners`) to `out`.
fn triangulate_polygon(positions: &[Vec3], corners: &[u32], out: &mut Vec<[usize; 3]>) {
    let n = corners.len();
    let p3: Vec<Vec3> = corners.iter().map(|&v| positions[v as usize]).collect();
    let mut normal = Vec3::ZERO;
    for i in 0..n {
        let (a, b) = (p3[i], p3[(i + 1) % n]);
        normal += Vec3::new(
            (a.y - b.y) * (a.z + b.z),
            (a.z - b.z) * (a.x + b.x),
            (a.x - b.x) * (a.y + b.y),
        );
    }
    let fan = |out: &mut Vec<[usize; 3]>, idx: &[usize]| {
        for k in 1..idx.len() - 1 {
            out.push([idx[0], idx[k], idx[k + 1]]);
        }
    };
    let mut idx: Vec<usize> = (0..n).collect();
    let Some(normal) = normal.try_normalize() else {
        fan(out, &idx);
        return;
    };
    let u = normal.any_orthonormal_vector();
    let v = normal.cross(u);
    let p2: Vec<Vec2> = p3.iter().map(|p| Vec2::new(p.dot(u), p.dot(v))).collect();
    // With the Newell normal the polygon is counter-clockwise in (u, v), so a convex
    // corner has a positive turn.
    let cross = |a: Vec2, b: Vec2, c: Vec2| (b - a).perp_dot(c - a);
    while idx.len() > 3 {
        let m = idx.len();
        let mut clipped = false;
        for i in 0..m {
            let (ia, ib, ic) = (idx[(i + m - 1) % m], idx[i], idx[(i + 1) % m]);
            let (a, b, c) = (p2[ia], p2[ib], p2[ic]);
            if cross(a, b, c) <= 0.0 {
                continue;
            }
            let blocked = idx.iter().any(|&j| {
                j != ia
                    && j != ib
                    && j != ic
                    && cross(a, b, p2[j]) >= 0.0
                    && cross(b, c, p2[j]) >= 0.0
                    && cross(c, a, p2[j]) >= 0.0
            });
            if !blocked {
                out.push([ia, ib, ic]);
                idx.remove(i);
                clipped = true;
                break;
            }
        }
        if !clipped {
            // No ear: the polygon is self-intersecting or folded; a fan keeps every corner.
            fan(out, &idx);
            return;
        }
    }
    out.push([idx[0], idx[1], idx[2]]);
}

/// Undoes the cursor moves of a counting sort: filling bucket `k` advanced `offsets[k]`
/// from its start to its end, which is where bucket `k + 1` starts.
fn shift_starts_back(offsets: &mut [u32]) {
    for k in (1..offsets.len()).rev() {
        offsets[k] = offsets[k - 1];
    }
    if let Some(first) = offsets.first_mut() {
        *first = 0;
    }
}

/// How the half-edges of one undirected edge were matched.
struct EdgeMatch {
    /// Opposite of each half-edge where its edge has exactly two half-edges running opposite
    /// ways, `NONE` elsewhere.
    opposite: Vec<u32>,
    /// The two-half-edge edges whose half-edges run the same way, as `(h, g)` and
    /// `(g, h)`, sorted: with `opposite`, the constraints the orientation pass follows.
    same_way: Vec<(u32, u32)>,
    /// Two-half-edge edges whose half-edges run the same way.
    conflicts: usize,
    /// Edges with three or more half-edges.
    non_manifold: usize,
}

/// Matches half-edges by their undirected edge in one pass: half-edges are bucketed by
/// their smaller endpoint (a counting sort), and each bucket, a handful of entries, is
/// sorted by the larger endpoint so that every edge's half-edges lie together.
fn match_edges(num_vertices: usize, triangles: &[[u32; 3]]) -> EdgeMatch {
    let nh = triangles.len() * 3;
    let mut offsets = vec![0u32; num_vertices + 1];
    for t in triangles {
        for c in 0..3 {
            let (a, b) = (t[c], t[(c + 1) % 3]);
            offsets[a.min(b) as usize + 1] += 1;
        }
    }
    for i in 0..num_vertices {
        offsets[i + 1] += offsets[i];
    }
    let mut entries = vec![0u32; nh];
    for (f, t) in triangles.iter().enumerate() {
        for c in 0..3 {
            let (a, b) = (t[c], t[(c + 1) % 3]);
            let slot = &mut offsets[a.min(b) as usize];
            entries[*slot as usize] = (3 * f + c) as u32;
            *slot += 1;
        }
    }
    shift_starts_back(&mut offsets);
    let mut m = EdgeMatch {
        opposite: vec![NONE; nh],
        same_way: Vec::new(),
        conflicts: 0,
        non_manifold: 0,
    };
    let origin = |h: u32| triangles[(h / 3) as usize][(h % 3) as usize];
    // A bucket's entries pack (larger endpoint, half-edge) into a u64, so that it sorts by
    // edge and then by half-edge id, which keeps every later choice deterministic.
    let mut bucket: Vec<u64> = Vec::new();
    for v in 0..num_vertices {
        bucket.clear();
        bucket.extend(
            entries[offsets[v] as usize..offsets[v + 1] as usize]
                .iter()
                .map(|&h| {
                    let t = triangles[(h / 3) as usize];
                    let (a, b) = (t[(h % 3) as usize], t[((h + 1) % 3) as usize]);
                    (u64::from(a.max(b)) << 32) | u64::from(h)
                }),
        );
        if bucket.len() > 1 {
            bucket.sort_unstable();
        }
        let mut i = 0;
        while i < bucket.len() {
            let key = bucket[i] >> 32;
            let mut j = i + 1;
            while j < bucket.len() && bucket[j] >> 32 == key {
                j += 1;
            }
            match j - i {
                1 => {}
                2 => {
                    let (h, g) = (bucket[i] as u32, bucket[i + 1] as u32);
                    if origin(h) != origin(g) {
                        m.opposite[h as usize] = g;
                        m.opposite[g as usize] = h;
                    } else {
                        m.same_way.extend([(h, g), (g, h)]);
                        m.conflicts += 1;
                    }
                }
                _ => m.non_manifold += 1,
            }
            i = j;
        }
    }
    m
}

/// The faces being built, with what travels with each: its corner uvs and its source polygon.
struct Faces {
    triangles: Vec<[u32; 3]>,
    corner_uvs: Option<Vec<Vec2>>,
    face_source: Vec<u32>,
}

/// Repairs and connects triangulated faces as the module documentation describes; returns
/// the mesh, its report and its edge-connected components (counted only when `options`
/// turns components outwards, else 0).
fn build(
    positions: Vec<Vec3>,
    triangulated: Triangulated,
    options: BuildOptions,
) -> Result<((Mesh, BuildReport), usize)> {
    let Triangulated {
        triangles,
        face_source,
        corner_uvs,
        mut report,
    } = triangulated;
    if triangles.len() >= (NONE / 3) as usize {
        return Err(Error::InvalidMesh(format!(
            "{} triangles exceed the 32-bit half-edge index range",
            triangles.len()
        )));
    }
    let mut faces = Faces {
        triangles,
        corner_uvs,
        face_source,
    };
    report.welded_vertices = weld_corners(&positions, &mut faces.triangles, options.weld);
    let keep = degenerate_and_duplicate(positions.len(), &faces.triangles, &mut report);
    faces.retain(&keep);
    report.zero_area_faces = faces
        .triangles
        .iter()
        .filter(|t| crate::mesh::is_collinear(t.map(|v| positions[v as usize])))
        .count();
    let (positions, vertex_source) = remove_unused(positions, &mut faces.triangles, &mut report);
    let (matched, components) = orient_faces(&positions, &mut faces, &mut report, options.outward);
    report.non_manifold_edges = matched.non_manifold;

    let mut mesh = Mesh {
        positions,
        triangles: faces.triangles,
        opposite: matched.opposite,
        vertex_halfedge: Vec::new(),
        corner_uvs: faces.corner_uvs,
        face_source: faces.face_source,
        vertex_source,
        coordinate_origin: glam::DVec3::ZERO,
    };
    report.non_manifold_vertices = split_vertices(&mut mesh);
    Ok(((mesh, report), components))
}

impl Faces {
    /// Keeps the faces `keep` marks, in order.
    fn retain(&mut self, keep: &[bool]) {
        if keep.iter().all(|&k| k) {
            return;
        }
        let mut w = 0;
        for f in 0..self.triangles.len() {
            if keep[f] {
                self.triangles[w] = self.triangles[f];
                self.face_source[w] = self.face_source[f];
                if let Some(uvs) = self.corner_uvs.as_mut() {
                    for c in 0..3 {
                        uvs[3 * w + c] = uvs[3 * f + c];
                    }
                }
                w += 1;
            }
        }
        self.triangles.truncate(w);
        self.face_source.truncate(w);
        if let Some(uvs) = self.corner_uvs.as_mut() {
            uvs.truncate(3 * w);
        }
    }
}

/// Which faces to keep: not those that repeat a vertex (`degenerate_faces`), nor those on
/// the same three vertices as an earlier one (`duplicate_faces`), found by bucketing on the
/// smallest vertex.
fn degenerate_and_duplicate(
    nv: usize,
    triangles: &[[u32; 3]],
    report: &mut BuildReport,
) -> Vec<bool> {
    let mut keep = vec![true; triangles.len()];
    let mut offsets = vec![0u32; nv + 1];
    for (f, t) in triangles.iter().enumerate() {
        if t[0] == t[1] || t[1] == t[2] || t[0] == t[2] {
            keep[f] = false;
            report.degenerate_faces += 1;
        } else {
            offsets[*t.iter().min().unwrap_or(&0) as usize + 1] += 1;
        }
    }
    for i in 0..nv {
        offsets[i + 1] += offsets[i];
    }
    let mut bucket = vec![0u32; offsets[nv] as usize];
    for (f, t) in triangles.iter().enumerate() {
        if keep[f] {
            let m = *t.iter().min().unwrap_or(&0) as usize;
            bucket[offsets[m] as usize] = f as u32;
            offsets[m] += 1;
        }
    }
    shift_starts_back(&mut offsets);
    let sorted = |t: &[u32; 3]| {
        let mut s = *t;
        s.sort_unstable();
        s
    };
    for v in 0..nv {
        let b = &bucket[offsets[v] as usize..offsets[v + 1] as usize];
        if b.len() < 2 {
            continue;
        }
        for (i, &f) in b.iter().enumerate() {
            let key = sorted(&triangles[f as usize]);
            // Buckets are in face order, so the earlier face is kept.
            if b[..i]
                .iter()
                .any(|&g| keep[g as usize] && sorted(&triangles[g as usize]) == key)
            {
                keep[f as usize] = false;
                report.duplicate_faces += 1;
            }
        }
    }
    keep
}

/// Removes the vertices no face uses (`unused_vertices`, beside those welded away),
/// renumbering the corners; returns the positions and each vertex's source index.
fn remove_unused(
    mut positions: Vec<Vec3>,
    triangles: &mut [[u32; 3]],
    report: &mut BuildReport,
) -> (Vec<Vec3>, Vec<u32>) {
    let nv = positions.len();
    let mut used = vec![false; nv];
    for t in triangles.iter() {
        for &v in t {
            used[v as usize] = true;
        }
    }
    if used.iter().all(|&u| u) {
        return (positions, (0..nv as u32).collect());
    }
    let mut vertex_source = Vec::new();
    let mut remap = vec![NONE; nv];
    let mut w = 0usize;
    for v in 0..nv {
        if used[v] {
            remap[v] = w as u32;
            positions[w] = positions[v];
            vertex_source.push(v as u32);
            w += 1;
        }
    }
    report.unused_vertices = nv - w - report.welded_vertices;
    positions.truncate(w);
    for t in triangles.iter_mut() {
        for v in t.iter_mut() {
            *v = remap[*v as usize];
        }
    }
    (positions, vertex_source)
}

/// Makes neighbouring faces agree (`flipped_faces`; what cannot agree is a non-orientable
/// component, whose edges stay open: `non_orientable_edges`), then, with `outward`, turns
/// each component that faces inwards ([`crate::outward`]). Returns the final edge matching
/// and, with `outward`, the edge-connected components (else 0).
fn orient_faces(
    positions: &[Vec3],
    faces: &mut Faces,
    report: &mut BuildReport,
    outward: bool,
) -> (EdgeMatch, usize) {
    let nv = positions.len();
    let mut components = 0;
    let mut matched = match_edges(nv, &faces.triangles);
    if matched.conflicts > 0 {
        matched.same_way.sort_unstable();
        let flips = orient(&faces.triangles, &matched);
        report.flipped_faces = turn(&mut faces.triangles, faces.corner_uvs.as_mut(), &flips);
        matched = match_edges(nv, &faces.triangles);
        // What still disagrees lies on a non-orientable component: those edges stay open.
        report.non_orientable_edges = matched.conflicts;
    }
    if outward {
        let non_orientable: Vec<u32> = matched.same_way.iter().map(|&(h, _)| h / 3).collect();
        let decided = outward::decide(
            positions,
            &faces.triangles,
            &matched.opposite,
            &non_orientable,
        );
        report.inverted_components = decided.inverted;
        report.unoriented_components = decided.unoriented;
        components = decided.components;
        if decided.inverted > 0 {
            turn(
                &mut faces.triangles,
                faces.corner_uvs.as_mut(),
                &decided.flip,
            );
            matched = match_edges(nv, &faces.triangles);
        }
    }
    (matched, components)
}

/// Renames the corners of `triangles` to the vertices they weld into; returns the vertices
/// merged away that a face used.
fn weld_corners(positions: &[Vec3], triangles: &mut [[u32; 3]], weld: Weld) -> usize {
    let Some(rep) = crate::weld::representatives(positions, triangles, weld) else {
        return 0;
    };
    let mut merged = vec![false; positions.len()];
    for t in triangles.iter_mut() {
        for v in t.iter_mut() {
            if rep[*v as usize] != *v {
                merged[*v as usize] = true;
                *v = rep[*v as usize];
            }
        }
    }
    merged.iter().filter(|&&m| m).count()
}

/// Reverses the faces `flip` marks (their corner uvs with them); returns how many.
fn turn(
    triangles: &mut [[u32; 3]],
    mut corner_uvs: Option<&mut Vec<Vec2>>,
    flip: &[bool],
) -> usize {
    let mut turned = 0;
    for (f, _) in flip.iter().enumerate().filter(|(_, f)| **f) {
        turned += 1;
        triangles[f].swap(1, 2);
        if let Some(uvs) = corner_uvs.as_mut() {
            uvs.swap(3 * f + 1, 3 * f + 2);
        }
    }
    turned
}

/// Breadth-first orientation across two-face edges (`matched`, its `same_way` sorted): each
/// face is flipped or not so that it runs every shared edge against its neighbour; each
/// component keeps the orientation of the majority of its faces. Returns the faces to flip.
fn orient(triangles: &[[u32; 3]], matched: &EdgeMatch) -> Vec<bool> {
    let partner = |h: u32| match matched.opposite[h as usize] {
        NONE => matched
            .same_way
            .binary_search_by_key(&h, |&(a, _)| a)
            .map_or(NONE, |i| matched.same_way[i].1),
        o => o,
    };
    let nf = triangles.len();
    let origin = |h: u32| triangles[(h / 3) as usize][(h % 3) as usize];
    let mut flip = vec![false; nf];
    let mut seen = vec![false; nf];
    let mut queue = std::collections::VecDeque::new();
    let mut component = Vec::new();
    for root in 0..nf {
        if seen[root] {
            continue;
        }
        seen[root] = true;
        queue.push_back(root);
        component.clear();
        while let Some(f) = queue.pop_front() {
            component.push(f);
            for c in 0..3 {
                let h = (3 * f + c) as u32;
                let other = partner(h);
                if other == NONE {
                    continue; // boundary or non-manifold: no constraint across it
                }
                let agree = origin(h) != origin(other);
                let g = (other / 3) as usize;
                if !seen[g] {
                    seen[g] = true;
                    flip[g] = flip[f] ^ !agree;
                    queue.push_back(g);
                }
                // A face reached two ways that disagree is where the component is not
                // orientable; the rematch after flipping leaves that edge open.
            }
        }
        let flipped = component.iter().filter(|&&f| flip[f]).count();
        if 2 * flipped > component.len() {
            for &f in &component {
                flip[f] = !flip[f];
            }
        }
    }
    flip
}

/// A set of small integers, a bit each: a per-half-edge flag in an eighth of the memory
/// of `Vec<bool>`, so that it stays in cache on large meshes.
struct Bits(Vec<u64>);

impl Bits {
    fn new(len: usize) -> Bits {
        Bits(vec![0; len.div_ceil(64)])
    }

    #[inline]
    fn get(&self, i: usize) -> bool {
        self.0[i / 64] & (1 << (i % 64)) != 0
    }

    #[inline]
    fn set(&mut self, i: usize) {
        self.0[i / 64] |= 1 << (i % 64);
    }
}

/// Splits vertices whose faces form several fans, walking each fan once from any of its
/// half-edges; sets `vertex_halfedge` to each fan's start. Returns the vertices added.
fn split_vertices(mesh: &mut Mesh) -> usize {
    let nv = mesh.positions.len();
    mesh.vertex_halfedge = vec![NONE; nv];
    let mut visited = Bits::new(mesh.opposite.len());
    let mut added = 0;
    let mut fan = Vec::new();
    for g in 0..mesh.opposite.len() as u32 {
        if visited.get(g as usize) {
            continue;
        }
        let v = mesh.origin(HalfedgeId(g)).idx();
        // Walk forward around the vertex; an interior fan closes on itself, and only an
        // open one needs the walk back to its start.
        fan.clear();
        let mut h = HalfedgeId(g);
        let mut closed = false;
        loop {
            visited.set(h.idx());
            fan.push(h);
            match mesh.opposite(h).map(|o| mesh.next(o)) {
                Some(n) if n.0 == g => {
                    closed = true;
                    break;
                }
                Some(n) if !visited.get(n.idx()) => h = n,
                _ => break,
            }
        }
        let mut s = HalfedgeId(g);
        if !closed {
            while let Some(o) = mesh.opposite(mesh.prev(s)) {
                if visited.get(o.idx()) {
                    break;
                }
                visited.set(o.idx());
                fan.push(o);
                s = o;
            }
        }
        let target = if mesh.vertex_halfedge[v] == NONE {
            v as u32
        } else {
            let id = mesh.positions.len() as u32;
            mesh.positions.push(mesh.positions[v]);
            mesh.vertex_source.push(mesh.vertex_source[v]);
            mesh.vertex_halfedge.push(NONE);
            added += 1;
            for h in &fan {
                mesh.triangles[h.idx() / 3][h.idx() % 3] = id;
            }
            id
        };
        mesh.vertex_halfedge[target as usize] = s.0;
    }
    added
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::shapes;
    use crate::{FaceId, VertexId};

    fn tri_mesh(positions: &[[f32; 3]], tris: &[[u32; 3]]) -> (Mesh, BuildReport) {
        let p = positions.iter().map(|&a| Vec3::from_array(a)).collect();
        let (m, r) = Mesh::from_triangles(p, tris).expect("builds");
        m.validate().expect("valid");
        (m, r)
    }

    fn tetra() -> (Vec<[f32; 3]>, Vec<[u32; 3]>) {
        (
            vec![[0., 0., 0.], [1., 0., 0.], [0., 1., 0.], [0., 0., 1.]],
            vec![[0, 2, 1], [0, 1, 3], [1, 2, 3], [0, 3, 2]],
        )
    }

    #[test]
    fn closed_tetrahedron() {
        let (p, t) = tetra();
        let (m, r) = tri_mesh(&p, &t);
        assert!(r.is_clean(), "{r:?}");
        assert_eq!((m.num_vertices(), m.num_edges(), m.num_faces()), (4, 6, 4));
        assert_eq!(m.euler_characteristic(), 2);
        assert_eq!(m.genus(), Some(0));
        assert!(m.boundary_loops().is_empty());
        // Outward normals: face 0 (0,2,1) lies in z = 0 and must point to -z.
        assert!(m.face_normal(FaceId(0)).z < -0.99);
        for v in 0..4 {
            assert_eq!(m.outgoing(VertexId(v)).count(), 3);
            assert!(!m.is_boundary_vertex(VertexId(v)));
        }
    }

    #[test]
    fn inconsistent_orientation_is_repaired() {
        let (p, mut t) = tetra();
        t[2].swap(1, 2);
        let (m, r) = tri_mesh(&p, &t);
        assert_eq!(r.flipped_faces, 1);
        assert!(m.boundary_loops().is_empty());
        // The flipped face again agrees with the other three.
        assert_eq!(m.triangles()[2], [1, 2, 3]);
    }

    #[test]
    fn quads_are_triangulated_and_mapped_back() {
        let (m, r) = Mesh::from_soup(&shapes::cube()).expect("cube");
        m.validate().expect("valid");
        assert_eq!(r.triangulated_polygons, 6);
        assert_eq!(m.num_faces(), 12);
        assert_eq!(m.genus(), Some(0));
        assert_eq!(m.face_source()[11], 5);
        let total: f64 = m.area();
        assert!((total - 6.0).abs() < 1e-5);
    }

    #[test]
    fn non_convex_polygon_triangulates_inside() {
        // An L-shaped hexagon: a fan from corner 0 would put a triangle outside it.
        let mut soup = PolygonSoup {
            positions: [[0., 0.], [2., 0.], [2., 1.], [1., 1.], [1., 2.], [0., 2.]]
                .iter()
                .map(|&[x, y]| Vec3::new(x, y, 0.0))
                .collect(),
            ..Default::default()
        };
        soup.push_polygon(&[1, 2, 3, 4, 5, 0]);
        let (m, _) = Mesh::from_soup(&soup).expect("builds");
        m.validate().expect("valid");
        assert_eq!(m.num_faces(), 4);
        assert!((m.area() - 3.0).abs() < 1e-6, "area {}", m.area());
        for f in 0..4 {
            assert!(m.face_normal(FaceId(f)).z > 0.99);
        }
    }

    #[test]
    fn degenerate_and_duplicate_faces_are_dropped() {
        let (p, mut t) = tetra();
        t.push([0, 0, 1]);
        t.push([1, 0, 2]); // same vertices as face 0, other orientation
        t.push([0, 2, 1]);
        let (m, r) = tri_mesh(&p, &t);
        assert_eq!(r.degenerate_faces, 1);
        assert_eq!(r.duplicate_faces, 2);
        assert_eq!(m.num_faces(), 4);
        assert!(m.boundary_loops().is_empty());
    }

    #[test]
    fn collinear_faces_are_kept_and_counted() {
        // A flat strip whose middle triangle has its corners on one line.
        let p = [
            [0., 0., 0.],
            [1., 0., 0.],
            [2., 0., 0.],
            [1., 1., 0.],
            [1e6, 2e6, 0.],
        ];
        let t = [[0, 1, 3], [1, 2, 3], [0, 2, 1], [0, 4, 3]];
        let (m, r) = tri_mesh(&p, &t);
        assert_eq!(m.num_faces(), 4);
        assert_eq!(r.zero_area_faces, 1, "{r:?}");
        assert!(r.summary().contains("1 zero-area faces kept"), "{r:?}");
        assert_eq!(m.face_area(FaceId(2)), 0.0);
    }

    #[test]
    fn non_manifold_edge_is_split() {
        // Three triangles on the edge (0, 1).
        let p = [
            [0., 0., 0.],
            [1., 0., 0.],
            [0., 1., 0.],
            [0., -1., 0.],
            [0., 0., 1.],
        ];
        let t = [[0, 1, 2], [1, 0, 3], [0, 1, 4]];
        let (m, r) = tri_mesh(&p, &t);
        assert_eq!(r.non_manifold_edges, 1);
        assert!(m.opposite(m.halfedge(FaceId(0), 0)).is_none());
    }

    #[test]
    fn bow_tie_vertex_is_split() {
        let p = [
            [0., 0., 0.],
            [1., 0., 0.],
            [1., 1., 0.],
            [-1., 0., 0.],
            [-1., -1., 0.],
        ];
        let t = [[0, 1, 2], [0, 3, 4]];
        let (m, r) = tri_mesh(&p, &t);
        assert_eq!(r.non_manifold_vertices, 1);
        assert_eq!(m.num_vertices(), 6);
        assert_eq!(m.vertex_source()[5], 0);
        assert_eq!(m.boundary_loops().len(), 2);
    }

    #[test]
    fn mobius_strip_is_opened_where_it_cannot_be_oriented() {
        // A strip of 2n triangles whose ends are glued with a half twist.
        let strip = shapes::mobius_strip(6);
        let p: Vec<[f32; 3]> = strip.positions.iter().map(|v| v.to_array()).collect();
        let t: Vec<[u32; 3]> = (0..strip.num_polygons())
            .map(|f| {
                let c = strip.polygon(f);
                [c[0], c[1], c[2]]
            })
            .collect();
        let (m, r) = tri_mesh(&p, &t);
        assert!(r.non_orientable_edges >= 1, "{r:?}");
        assert_eq!(m.connected_components().0, 1);
        // Read as a file, inside out or not, it has no inside: said so, and left as written.
        for tris in [t.clone(), t.iter().map(|&[a, b, c]| [a, c, b]).collect()] {
            let soup = PolygonSoup::from_triangles(
                p.iter().map(|&a| Vec3::from_array(a)).collect(),
                &tris,
            );
            let (_, r) = Mesh::from_soup(&soup).expect("builds");
            assert_eq!((r.unoriented_components, r.inverted_components), (1, 0));
            assert!(
                r.summary()
                    .contains("non-orientable components left as written"),
                "{}",
                r.summary()
            );
        }
    }

    #[test]
    fn a_soup_is_welded_where_it_falls_apart() {
        // The cube's twelve triangles, each with its own three corners.
        let (cube, _) = Mesh::from_soup(&shapes::cube()).expect("cube");
        let positions: Vec<Vec3> = cube
            .triangles()
            .iter()
            .flat_map(|t| t.map(|v| cube.positions()[v as usize]))
            .collect();
        let tris: Vec<[u32; 3]> = (0..12).map(|f| [3 * f, 3 * f + 1, 3 * f + 2]).collect();
        let soup = PolygonSoup::from_triangles(positions, &tris);
        let (m, r) = Mesh::from_soup(&soup).expect("soup");
        m.validate().expect("valid");
        assert_eq!(r.welded_vertices, 36 - 8);
        assert_eq!(r.unused_vertices, 0);
        assert_eq!((m.num_vertices(), m.genus()), (8, Some(0)));
        // The same faces, corner for corner, numbered by first use.
        let corners = |m: &Mesh| -> Vec<[Vec3; 3]> {
            m.triangles()
                .iter()
                .map(|t| t.map(|v| m.positions()[v as usize]))
                .collect()
        };
        assert_eq!(corners(&m), corners(&cube));
        assert!(r.summary().contains("28 coincident vertices welded"));
        let options = BuildOptions {
            weld: Weld::Off,
            ..Default::default()
        };
        let (apart, r) = Mesh::from_soup_with(&soup, options).expect("soup");
        assert_eq!((r.welded_vertices, apart.connected_components().0), (0, 12));
    }

    #[test]
    fn rejects_bad_input_with_a_message() {
        let nan = Mesh::from_triangles(vec![Vec3::new(f32::NAN, 0.0, 0.0); 3], &[[0, 1, 2]]);
        assert!(nan.unwrap_err().to_string().contains("vertex 0"));
        let range = Mesh::from_triangles(vec![Vec3::ZERO; 3], &[[0, 1, 7]]);
        assert!(range.unwrap_err().to_string().contains("triangle 0"));
        let mut soup = PolygonSoup {
            positions: vec![Vec3::ZERO; 3],
            ..Default::default()
        };
        soup.push_polygon(&[0, 1]);
        assert!(
            Mesh::from_soup(&soup)
                .unwrap_err()
                .to_string()
                .contains("polygon 0 has 2 corners")
        );
    }

    #[test]
    fn torus_and_grid_topology() {
        let (t, r) = Mesh::from_soup(&shapes::torus(12, 8, 2.0, 0.5)).expect("torus");
        t.validate().expect("valid");
        assert!(r.is_clean());
        assert_eq!(t.genus(), Some(1));
        assert_eq!(t.corner_uvs().map(|u| u.len()), Some(t.num_halfedges()));
        let (g, _) = Mesh::from_soup(&shapes::grid(4, 3)).expect("grid");
        g.validate().expect("valid");
        let loops = g.boundary_loops();
        assert_eq!(loops.len(), 1);
        assert_eq!(loops[0].len(), 2 * (4 + 3));
        // Consecutive boundary half-edges share a vertex.
        for w in loops[0].windows(2) {
            assert_eq!(g.dest(w[0]), g.origin(w[1]));
        }
        let (s, _) = Mesh::from_soup(&shapes::icosphere(2)).expect("sphere");
        s.validate().expect("valid");
        assert_eq!((s.num_faces(), s.genus()), (320, Some(0)));
    }

    #[test]
    fn dihedral_angle_and_convexity() {
        let (m, _) = Mesh::from_soup(&shapes::cube()).expect("cube");
        let mut right_angles = 0;
        for h in m.edges() {
            let a = m.dihedral_angle(h).expect("closed");
            if (a - std::f32::consts::FRAC_PI_2).abs() < 1e-4 {
                right_angles += 1;
                assert_eq!(m.is_concave(h), Some(false), "a cube is convex");
            } else {
                assert!(a.abs() < 1e-4);
            }
        }
        assert_eq!(right_angles, 12);
    }
}
