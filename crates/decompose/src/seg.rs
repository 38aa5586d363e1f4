//! The `.seg` segmentation format of the Princeton Segmentation Benchmark: one
//! non-negative integer label per line, line `i` for face `i` of the mesh; and the rule that
//! maps labels between the triangles a decomposition labels and the polygons of the input
//! file, which the benchmark's `.seg` labels.
//!
//! # Labels per input polygon
//!
//! The decomposition labels the triangles of the mesh built from a file
//! (`Mesh::from_soup`), whose `face_source` maps each triangle to its polygon. A `.seg`
//! needs one label per polygon of the input, in the input's order: [`polygon_labels`] maps
//! the triangles' labels there (a polygon takes the label of its largest triangle; one the
//! builder dropped takes a neighbour's), and [`triangle_labels`] maps such a labelling back
//! onto the triangles, so a `.seg` written from a mesh opens on it again with the same
//! patches. The CLI, the window and the Python package all call these two.
//!
//! # Polygons as fans, for scoring
//!
//! The benchmark's metrics ([`crate::metrics`]) take triangles. [`Fans`] splits each polygon
//! of a file into the fan from its first corner, in the file's face order, each triangle
//! carrying its polygon's label ([`Fans::spread`]), so the area-weighted scores are exact
//! for polygon meshes (the face-counted Rand index then counts triangles). Nothing is
//! repaired or dropped: a `.seg` for the file scores against the polygons as written. The
//! `segment eval` command and the Python package's `evaluate` both score through it.

use std::path::Path;

use crate::{Error, LabelError, Result};
use halfedge::{FaceId, Mesh, PolygonSoup};

/// Reads a `.seg` file: one label per face. Errors name the file and, where there is
/// one, the line (see [`parse_seg`]).
pub fn read_seg(path: &Path) -> Result<Vec<u32>> {
    let name = path.display().to_string();
    let text = std::fs::read_to_string(path).map_err(|e| LabelError::SegFile {
        path: name.clone(),
        message: e.to_string(),
    })?;
    parse_seg(&text, &name)
}

/// Parses the text of a `.seg` file; `name` is used in error messages.
///
/// Each line holds one label, surrounding whitespace allowed (so `\r\n` files parse).
/// Blank lines are allowed only at the end. A line that is not an integer, a negative
/// label, one beyond `u32`, a blank line before the last label, or a text without any
/// label is a [`LabelError::SegFile`].
pub fn parse_seg(text: &str, name: &str) -> Result<Vec<u32>> {
    let error = |message: String| -> Error {
        LabelError::SegFile {
            path: name.to_string(),
            message,
        }
        .into()
    };
    // Some editors start a text file with a byte-order mark; it is not part of the label.
    let text = text.strip_prefix('\u{feff}').unwrap_or(text);
    let mut labels = Vec::new();
    let mut first_blank = None;
    for (i, line) in text.lines().enumerate() {
        let line_number = i + 1;
        let token = line.trim();
        if token.is_empty() {
            first_blank.get_or_insert(line_number);
            continue;
        }
        if let Some(blank) = first_blank {
            return Err(error(format!(
                "line {blank}: empty line before the label on line {line_number}"
            )));
        }
        let value: i64 = token.parse().map_err(|_| {
            // Digits that overflow are an integer all the same, just not a label.
            let digits = token.strip_prefix(['-', '+']).unwrap_or(token);
            let integer = !digits.is_empty() && digits.bytes().all(|b| b.is_ascii_digit());
            error(match (integer, token.starts_with('-')) {
                (true, true) => format!("line {line_number}: label {token} is negative"),
                (true, false) => format!("line {line_number}: label {token} is too large"),
                (false, _) => format!("line {line_number}: `{token}` is not an integer"),
            })
        })?;
        if value < 0 {
            return Err(error(format!(
                "line {line_number}: label {value} is negative"
            )));
        }
        let label = u32::try_from(value)
            .map_err(|_| error(format!("line {line_number}: label {value} is too large")))?;
        labels.push(label);
    }
    if labels.is_empty() {
        return Err(error("the file holds no labels".to_string()));
    }
    Ok(labels)
}

/// Writes `labels` as a `.seg` file, one per line.
///
/// The file is written with [`halfedge::io::write_atomically`]: to a temporary file in the
/// same folder, then renamed over `path`, so a reader (or a crash) never sees a half-written
/// segmentation. Fails with [`halfedge::Error::Io`] naming `path`.
pub fn write_seg(path: &Path, labels: &[u32]) -> halfedge::Result<()> {
    halfedge::io::write_atomically(path, |out| {
        for label in labels {
            writeln!(out, "{label}")?;
        }
        Ok(())
    })
}

/// Relabels to `0..m` in order of first appearance: the canonical form of a
/// segmentation, in which two labellings of the same partition are equal.
pub fn normalise_labels(labels: &[u32]) -> Vec<u32> {
    let mut renamed = std::collections::HashMap::new();
    labels
        .iter()
        .map(|&l| {
            let next = renamed.len() as u32;
            *renamed.entry(l).or_insert(next)
        })
        .collect()
}

/// One label per polygon of an input, made by [`polygon_labels`].
#[derive(Clone, Debug, PartialEq, Eq)]
#[non_exhaustive]
pub struct PolygonLabels {
    /// The label of each input polygon, normalised to `0..m` in order of first appearance.
    pub labels: Vec<u32>,
    /// Polygons that had no triangle of their own (the builder dropped them) and took a
    /// neighbour's label.
    pub dropped: usize,
}

/// Checks that every triangle of `mesh` comes from a polygon of `soup`.
fn check_from_input(soup: &PolygonSoup, mesh: &Mesh) -> Result<()> {
    let np = soup.num_polygons();
    match mesh
        .face_source()
        .iter()
        .enumerate()
        .find(|&(_, &p)| p as usize >= np)
    {
        Some((face, &polygon)) => Err(LabelError::NotFromInput {
            face,
            polygon,
            polygons: np,
        }
        .into()),
        None => Ok(()),
    }
}

/// One label per polygon of `soup`, the input `mesh` was built from, given one label per
/// triangle of `mesh`; normalised to `0..m` in order of first appearance over the polygons.
///
/// A polygon takes the label of its largest-area triangle (ties: the first), which for a
/// triangle mesh is simply its triangle's label. A polygon the builder dropped (degenerate:
/// it repeats a vertex; or duplicate: an earlier face has the same vertices) takes the label
/// of the first polygon, in input order, that shares one of its vertices and has a label —
/// repeated until nothing changes, so chains of dropped polygons are reached too; one that
/// touches no labelled polygon at all gets 0.
///
/// Fails when the labels are not one per triangle ([`LabelError::LabelCount`]) or a triangle's
/// `face_source` is not a polygon of `soup` ([`LabelError::NotFromInput`]).
pub fn polygon_labels(
    soup: &PolygonSoup,
    mesh: &Mesh,
    triangle_labels: &[u32],
) -> Result<PolygonLabels> {
    if triangle_labels.len() != mesh.num_faces() {
        return Err(LabelError::LabelCount {
            what: "the labels of the mesh's triangles".into(),
            expected: mesh.num_faces(),
            found: triangle_labels.len(),
        }
        .into());
    }
    check_from_input(soup, mesh)?;
    let np = soup.num_polygons();
    let mut best: Vec<Option<(f64, u32)>> = vec![None; np];
    for (t, &p) in mesh.face_source().iter().enumerate() {
        let area = mesh.face_area(FaceId(t as u32));
        let slot = &mut best[p as usize];
        if slot.is_none_or(|(a, _)| area > a) {
            *slot = Some((area, triangle_labels[t]));
        }
    }
    let mut labels: Vec<Option<u32>> = best.iter().map(|b| b.map(|(_, l)| l)).collect();
    let dropped = labels.iter().filter(|l| l.is_none()).count();
    if dropped > 0 {
        label_dropped(soup, &mut labels);
    }
    let raw: Vec<u32> = labels.into_iter().map(|l| l.unwrap_or(0)).collect();
    Ok(PolygonLabels {
        labels: normalise_labels(&raw),
        dropped,
    })
}

/// Gives each unlabelled polygon the label of the first labelled polygon sharing one of its
/// vertices, until nothing changes (see [`polygon_labels`]).
fn label_dropped(soup: &PolygonSoup, labels: &mut [Option<u32>]) {
    let mut vertex_label: Vec<Option<u32>> = vec![None; soup.positions.len()];
    for (p, l) in labels.iter().enumerate() {
        if let Some(l) = *l {
            for &v in soup.polygon(p) {
                vertex_label[v as usize].get_or_insert(l);
            }
        }
    }
    loop {
        let mut changed = false;
        for p in 0..labels.len() {
            if labels[p].is_some() {
                continue;
            }
            let corners = soup.polygon(p);
            if let Some(l) = corners.iter().find_map(|&v| vertex_label[v as usize]) {
                labels[p] = Some(l);
                for &v in corners {
                    vertex_label[v as usize].get_or_insert(l);
                }
                changed = true;
            }
        }
        if !changed {
            break;
        }
    }
}

/// The labels of a segmentation read back (a `.seg` with one label per polygon of `soup`),
/// given to the triangles of `mesh`, built from `soup`: each triangle takes its polygon's
/// label. The inverse of [`polygon_labels`]. Labels are kept as they are (not renumbered);
/// a polygon the builder dropped has no triangle, and its label is not used.
///
/// Fails when the labels are not one per polygon ([`LabelError::PolygonLabelCount`]) or a
/// triangle's `face_source` is not a polygon of `soup` ([`LabelError::NotFromInput`]).
pub fn triangle_labels(
    soup: &PolygonSoup,
    mesh: &Mesh,
    polygon_labels: &[u32],
) -> Result<Vec<u32>> {
    let polygons = soup.num_polygons();
    if polygon_labels.len() != polygons {
        return Err(LabelError::PolygonLabelCount {
            labels: polygon_labels.len(),
            polygons,
        }
        .into());
    }
    check_from_input(soup, mesh)?;
    Ok(mesh
        .face_source()
        .iter()
        .map(|&p| polygon_labels[p as usize])
        .collect())
}

/// The polygons of an input split into fans (see the module's docs): triangles in the
/// input's face order, with the polygon each came from.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Fans {
    /// Triangles `[c₀, cᵢ, cᵢ₊₁]` of each polygon `c₀ … cₙ`, polygon after polygon.
    pub triangles: Vec<[u32; 3]>,
    /// For each triangle, its polygon.
    pub source: Vec<u32>,
    /// Polygons of the input (a `.seg` for it holds this many labels).
    pub polygons: usize,
}

impl Fans {
    /// The fans of every polygon of `soup`; a polygon of fewer than three corners gives
    /// none.
    pub fn of(soup: &PolygonSoup) -> Fans {
        let polygons = soup.num_polygons();
        let mut triangles = Vec::with_capacity(polygons);
        let mut source = Vec::with_capacity(polygons);
        for p in 0..polygons {
            let corners = soup.polygon(p);
            for i in 1..corners.len().saturating_sub(1) {
                triangles.push([corners[0], corners[i], corners[i + 1]]);
                source.push(p as u32);
            }
        }
        Fans {
            triangles,
            source,
            polygons,
        }
    }

    /// One label per triangle from `labels`, one per polygon; `what` names the labelling
    /// in the error ([`LabelError::FanLabelCount`]) when they are not one per polygon.
    pub fn spread(&self, labels: &[u32], what: &str) -> Result<Vec<u32>> {
        if labels.len() != self.polygons {
            return Err(LabelError::FanLabelCount {
                what: what.to_string(),
                labels: labels.len(),
                polygons: self.polygons,
            }
            .into());
        }
        Ok(self.source.iter().map(|&p| labels[p as usize]).collect())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn message(result: Result<Vec<u32>>) -> String {
        match result {
            Err(e) => e.to_string(),
            Ok(labels) => panic!("expected an error, got {labels:?}"),
        }
    }

    #[test]
    fn parses_labels_with_trailing_blank_lines_and_crlf() {
        assert_eq!(parse_seg("5\n5\n0\n", "a.seg").unwrap(), vec![5, 5, 0]);
        assert_eq!(parse_seg("1\r\n2\r\n\r\n\n", "a.seg").unwrap(), vec![1, 2]);
        assert_eq!(parse_seg(" 3 \n4", "a.seg").unwrap(), vec![3, 4]);
        // A byte-order mark before the first label.
        assert_eq!(parse_seg("\u{feff}7\n8\n", "a.seg").unwrap(), vec![7, 8]);
    }

    #[test]
    fn errors_name_the_file_and_the_line() {
        assert_eq!(
            message(parse_seg("1\nx\n", "m.seg")),
            "m.seg: line 2: `x` is not an integer"
        );
        assert_eq!(
            message(parse_seg("1\n2\n-3\n", "m.seg")),
            "m.seg: line 3: label -3 is negative"
        );
        assert_eq!(
            message(parse_seg("1.5\n", "m.seg")),
            "m.seg: line 1: `1.5` is not an integer"
        );
        assert_eq!(
            message(parse_seg("4294967296\n", "m.seg")),
            "m.seg: line 1: label 4294967296 is too large"
        );
        assert_eq!(
            message(parse_seg("99999999999999999999\n", "m.seg")),
            "m.seg: line 1: label 99999999999999999999 is too large"
        );
        assert_eq!(
            message(parse_seg("-99999999999999999999\n", "m.seg")),
            "m.seg: line 1: label -99999999999999999999 is negative"
        );
        assert_eq!(
            message(parse_seg("1\n\n2\n", "m.seg")),
            "m.seg: line 2: empty line before the label on line 3"
        );
        assert_eq!(
            message(parse_seg("", "m.seg")),
            "m.seg: the file holds no labels"
        );
        assert_eq!(
            message(parse_seg("\n \n", "m.seg")),
            "m.seg: the file holds no labels"
        );
    }

    #[test]
    fn write_then_read_round_trips_and_leaves_no_temporary() {
        let folder = std::env::temp_dir().join(format!("meshseg-seg-test-{}", std::process::id()));
        std::fs::create_dir_all(&folder).unwrap();
        let path = folder.join("model.seg");
        write_seg(&path, &[3, 1, 4, 1, 5]).unwrap();
        assert_eq!(std::fs::read_to_string(&path).unwrap(), "3\n1\n4\n1\n5\n");
        // Overwriting replaces the whole file.
        write_seg(&path, &[2]).unwrap();
        assert_eq!(read_seg(&path).unwrap(), vec![2]);
        let entries: Vec<_> = std::fs::read_dir(&folder).unwrap().collect();
        assert_eq!(entries.len(), 1, "the temporary file was left behind");
        std::fs::remove_dir_all(&folder).unwrap();
    }

    #[test]
    fn read_of_a_missing_file_names_it() {
        let e = message(read_seg(Path::new("/nonexistent/meshseg/x.seg")));
        assert!(e.starts_with("/nonexistent/meshseg/x.seg: "), "{e}");
    }

    #[test]
    fn reads_a_benchmark_file() {
        // The repository's own benchmark-format file: the table's ground truth, one label per
        // face of `assets/table.obj` (8,868 faces), labels 0 to 4 (counted with awk).
        let path = Path::new(concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/../../assets/table.seg"
        ));
        let labels = read_seg(path).unwrap();
        assert_eq!(labels.len(), 8868);
        let mut counts = [0usize; 5];
        for &l in &labels {
            counts[l as usize] += 1;
        }
        assert_eq!(counts, [6601, 613, 551, 553, 550]);
    }

    #[test]
    fn normalise_relabels_by_first_appearance() {
        assert_eq!(
            normalise_labels(&[7, 7, 3, 9, 3, 7]),
            vec![0, 0, 1, 2, 1, 0]
        );
        assert_eq!(normalise_labels(&[]), Vec::<u32>::new());
        let once = normalise_labels(&[5, 2, 2, 8]);
        assert_eq!(normalise_labels(&once), once);
    }

    #[test]
    fn fans_split_each_polygon_from_its_first_corner() {
        let mut soup = PolygonSoup::from_triangles(
            (0..6)
                .map(|i| glam::Vec3::new(i as f32, (i * i) as f32, 0.0))
                .collect(),
            &[[0, 1, 2]],
        );
        soup.push_polygon(&[1, 3, 4, 5]);
        let fans = Fans::of(&soup);
        assert_eq!(fans.triangles, vec![[0, 1, 2], [1, 3, 4], [1, 4, 5]]);
        assert_eq!(fans.source, vec![0, 1, 1]);
        assert_eq!(fans.polygons, 2);
        assert_eq!(fans.spread(&[7, 9], "c").unwrap(), vec![7, 9, 9]);
        let e = fans.spread(&[7, 9, 9], "c").unwrap_err();
        assert_eq!(
            e.to_string(),
            "c: 3 labels, but the mesh has 2 faces (one label per face needed)"
        );
    }
}
