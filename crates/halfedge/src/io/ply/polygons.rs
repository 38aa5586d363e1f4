//! The one collector of polygons, and the one reader of an index list, `n i0 i1 …`: the
//! list of a face row is one polygon, that of a triangle-strip row a triangle for each
//! index from the third of a run on. Every reader of a face or strip row, binary or
//! ASCII, goes through [`read_index_list`]; each supplies the values its own way and
//! places the errors in the file its own way.

use super::target::Surface;
use crate::error::{Error, Result};
use crate::soup::PolygonSoup;
use std::path::Path;

/// Collects the polygons of the index lists into the soup: a face row's indices are one
/// polygon; a strip row's indices each make a triangle with the two before them.
pub(super) struct Polygons<'s> {
    pub(super) soup: &'s mut PolygonSoup,
    vertex_count: u32,
    /// The strip being read: its last two vertices, and how many it has had since its
    /// start or its last restart.
    strip: [u32; 2],
    strip_len: usize,
}

impl<'s> Polygons<'s> {
    pub(super) fn new(soup: &'s mut PolygonSoup, vertex_count: u32) -> Self {
        Polygons {
            soup,
            vertex_count,
            strip: [0; 2],
            strip_len: 0,
        }
    }

    /// The message for an index that is not a vertex (nor, in a strip, `-1`).
    fn out_of_range(&self, v: i64) -> String {
        format!(
            "vertex index {v} out of range ({} vertices)",
            self.vertex_count
        )
    }

    /// Adds the face whose corners `corners` supplies, each checked against the vertex
    /// count. The corner array is borrowed once for the whole loop, which lets its length
    /// stay in a register rather than go back to the soup at every corner.
    #[inline]
    fn face<E>(
        &mut self,
        corners: impl Iterator<Item = Result<i64, E>>,
        path: &Path,
    ) -> Result<(), ListError<E>> {
        let vertices = 0..i64::from(self.vertex_count);
        let out = &mut self.soup.polygon_vertices;
        for v in corners {
            let v = v.map_err(ListError::Source)?;
            if !vertices.contains(&v) {
                return Err(ListError::Row(self.out_of_range(v)));
            }
            out.push(v as u32);
        }
        self.end_face(path).map_err(ListError::Soup)
    }

    /// Ends the face being read.
    #[inline]
    fn end_face(&mut self, path: &Path) -> Result<()> {
        let end = crate::io::to_u32(self.soup.polygon_vertices.len(), path, "number of corners")?;
        self.soup.polygon_offsets.push(end);
        Ok(())
    }

    /// Starts a new strip.
    fn start_strip(&mut self) {
        self.strip_len = 0;
    }

    /// Adds index `v` to the strip being read: `-1` restarts it; from the third vertex of
    /// a run on, each makes a triangle with the two before it, every second one with
    /// those two swapped, so that all wind the way the first does. A triangle that
    /// repeats a vertex joins two runs and is dropped.
    #[inline]
    fn strip_index<E>(&mut self, v: i64, path: &Path) -> Result<(), ListError<E>> {
        if v == -1 {
            self.strip_len = 0;
            return Ok(());
        }
        if !(0..i64::from(self.vertex_count)).contains(&v) {
            return Err(ListError::Row(self.out_of_range(v)));
        }
        let v = v as u32;
        let [a, b] = self.strip;
        if self.strip_len >= 2 && a != b && a != v && b != v {
            let t = if self.strip_len.is_multiple_of(2) {
                [a, b, v]
            } else {
                [b, a, v]
            };
            self.soup.polygon_vertices.extend_from_slice(&t);
            self.end_face(path).map_err(ListError::Soup)?;
        }
        self.strip = [b, v];
        self.strip_len += 1;
        Ok(())
    }
}

/// Why an index list was not taken, for its reader to place in the file.
pub(super) enum ListError<E> {
    /// The reader's own error, from supplying the values: a value missing or malformed.
    Source(E),
    /// What is wrong with the list or one of its indices, to be placed at its row.
    Row(String),
    /// A face row of this many corners, fewer than 3.
    FewCorners(i64),
    /// The soup past 32-bit indices.
    Soup(Error),
}

/// Reads one index list of `n` values into `polygons`: after checking `n`, the values
/// that `items(n)` supplies are a face's corners or a strip's indices, as `surface` says,
/// or (`None`, a list the surface does not need) are drawn and dropped. The checks, in
/// order: a negative `n`, a face of fewer than 3 corners, what `items` reports (a
/// binary reader checks that all `n` values are there before the first one), then each
/// value as it comes (an ASCII reader parses it), and each index against the vertex
/// count.
#[inline]
pub(super) fn read_index_list<E, I>(
    polygons: &mut Polygons,
    surface: Option<Surface>,
    n: i64,
    items: impl FnOnce(usize) -> Result<I, E>,
    path: &Path,
) -> Result<(), ListError<E>>
where
    I: Iterator<Item = Result<i64, E>>,
{
    if n < 0 {
        return Err(ListError::Row(format!("negative list length {n}")));
    }
    if surface == Some(Surface::Faces) && n < 3 {
        return Err(ListError::FewCorners(n));
    }
    let items = items(n as usize).map_err(ListError::Source)?;
    match surface {
        Some(Surface::Faces) => polygons.face(items, path),
        Some(Surface::Strips) => {
            polygons.start_strip();
            for v in items {
                polygons.strip_index(v.map_err(ListError::Source)?, path)?;
            }
            Ok(())
        }
        None => {
            for v in items {
                v.map_err(ListError::Source)?;
            }
            Ok(())
        }
    }
}

#[cfg(test)]
mod tests {
    use super::super::tests::parse;
    use crate::io::test_support::parse_failure;
    use glam::Vec3;

    /// A square of four vertices (`0 = (0,0)`, `1 = (1,0)`, `2 = (0,1)`, `3 = (1,1)`) and
    /// the given strips, as binary little-endian PLY with the index list's types.
    fn strips_file(strips: &[&[i32]], list: &str) -> Vec<u8> {
        let mut bytes = format!(
            "ply\nformat binary_little_endian 1.0\nelement vertex 4\nproperty float x\n\
             property float y\nproperty float z\nelement tristrips {}\n\
             property list {list} vertex_indices\nend_header\n",
            strips.len()
        )
        .into_bytes();
        for [x, y] in [[0.0f32, 0.0], [1.0, 0.0], [0.0, 1.0], [1.0, 1.0]] {
            for c in [x, y, 0.0] {
                bytes.extend_from_slice(&c.to_le_bytes());
            }
        }
        for strip in strips {
            match list {
                "uchar int" => bytes.push(strip.len() as u8),
                _ => bytes.extend_from_slice(&(strip.len() as i32).to_le_bytes()),
            }
            for &v in *strip {
                bytes.extend_from_slice(&v.to_le_bytes());
            }
        }
        bytes
    }

    /// The same square and strips as ASCII PLY.
    fn strips_text(strips: &[&[i32]]) -> String {
        let mut text = format!(
            "ply\nformat ascii 1.0\nelement vertex 4\nproperty float x\nproperty float y\n\
             property float z\nelement tristrips {}\nproperty list uchar int vertex_indices\n\
             end_header\n0 0 0\n1 0 0\n0 1 0\n1 1 0\n",
            strips.len()
        );
        for strip in strips {
            let values: Vec<String> = strip.iter().map(i32::to_string).collect();
            text.push_str(&format!("{} {}\n", strip.len(), values.join(" ")));
        }
        text
    }

    /// The triangles read from the strips, in every encoding and both binary readers.
    fn strip_triangles(strips: &[&[i32]]) -> Vec<u32> {
        let fast = parse(&strips_file(strips, "uchar int")).unwrap();
        let general = parse(&strips_file(strips, "int int")).unwrap();
        let ascii = parse(strips_text(strips).as_bytes()).unwrap();
        assert_eq!(fast, general);
        assert_eq!(fast, ascii);
        assert!(fast.polygon_offsets.windows(2).all(|w| w[1] - w[0] == 3));
        fast.polygon_vertices
    }

    #[test]
    fn a_strip_of_four_vertices_is_two_triangles_wound_alike() {
        // (0, 1, 2), then (2, 1, 3): the second swaps its first two corners.
        assert_eq!(strip_triangles(&[&[0, 1, 2, 3]]), vec![0, 1, 2, 2, 1, 3]);
        let soup = parse(&strips_file(&[&[0, 1, 2, 3]], "uchar int")).unwrap();
        let (mesh, report) = crate::Mesh::from_soup(&soup).unwrap();
        assert!(report.is_clean(), "{}", report.summary());
        assert_eq!(mesh.num_edges(), 5);
        for f in 0..2 {
            assert_eq!(mesh.face_normal(crate::FaceId(f)), Vec3::Z);
        }
    }

    #[test]
    fn strips_restart_at_minus_one_and_drop_joining_triangles() {
        // After the restart the run starts afresh: its first triangle keeps its order.
        assert_eq!(
            strip_triangles(&[&[0, 1, 2, -1, 1, 3, 2]]),
            vec![0, 1, 2, 1, 3, 2]
        );
        // Rows are strips of their own, and a row of fewer than three makes nothing.
        assert_eq!(
            strip_triangles(&[&[0, 1, 2], &[2, 1], &[], &[2, 1, 3]]),
            vec![0, 1, 2, 2, 1, 3]
        );
        // 0 1 2 | 2 | 2 3 ...: the repeats make (2, 1, 2) and (2, 2, 3), which are
        // dropped, and the strip goes on with its parity: (3, 2, 1) at the sixth index.
        assert_eq!(
            strip_triangles(&[&[0, 1, 2, 2, 3, 1]]),
            vec![0, 1, 2, 3, 2, 1]
        );
        // Only degenerate triangles: no polygons, which the reader reports.
        let (_, message) = parse_failure(parse(&strips_file(&[&[0, 1, 1, 2]], "uchar int")));
        assert!(message.contains("no polygons"), "{message}");
    }

    #[test]
    fn strip_errors_name_the_element() {
        for list in ["uchar int", "int int"] {
            let bytes = strips_file(&[&[0, 1, 2], &[0, 7, 1]], list);
            let (_, message) = parse_failure(parse(&bytes));
            // The header, four vertices of 12 bytes, and the first strip's row.
            let body = bytes
                .windows(11)
                .position(|w| w == b"end_header\n")
                .unwrap()
                + 11;
            let row = if list == "uchar int" { 13 } else { 16 };
            assert_eq!(
                message,
                format!(
                    "tristrips 1 (byte offset {}): vertex index 7 out of range (4 vertices)",
                    body + 48 + row
                ),
                "{list}"
            );
            let (_, message) = parse_failure(parse(&strips_file(&[&[0, -2, 1]], list)));
            assert!(message.contains("tristrips 0 (byte offset"), "{message}");
            assert!(
                message.contains("vertex index -2 out of range"),
                "{message}"
            );
            let mut cut = strips_file(&[&[0, 1, 2, 3]], list);
            cut.truncate(cut.len() - 3);
            let (_, message) = parse_failure(parse(&cut));
            assert!(message.starts_with("tristrips 0 (byte offset"), "{message}");
            assert!(message.contains("truncated"), "{message}");
        }
        let (line, message) =
            parse_failure(parse(strips_text(&[&[0, 1, 2], &[0, 1, 9]]).as_bytes()));
        assert_eq!(line, Some(15));
        assert_eq!(
            message,
            "tristrips 1: vertex index 9 out of range (4 vertices)"
        );
        let cases: &[(String, &str)] = &[
            (
                strips_text(&[&[0, 1, 2]]).replace("tristrips 1", "edges 1"),
                "no 'face' or 'tristrips' element (a point cloud is not a surface)",
            ),
            (
                strips_text(&[&[0, 1, 2]]).replace("vertex_indices", "corners"),
                "the tristrips element has no 'vertex_indices' list",
            ),
            (
                strips_text(&[&[0, 1, 2]]).replace("uchar int", "uchar float"),
                "the tristrips element's 'vertex_indices' must be a list of integers",
            ),
            (
                strips_text(&[&[0, 1, 2]]).replace("tristrips 1", "tristrips 9"),
                "truncated file: the header declares 4 vertices and 9 tristrips",
            ),
        ];
        for (text, problem) in cases {
            let (_, message) = parse_failure(parse(text.as_bytes()));
            assert!(message.contains(problem), "{problem:?} not in {message:?}");
        }
    }

    #[test]
    fn faces_and_strips_together_keep_file_order() {
        let mut text = strips_text(&[&[2, 1, 3]]).replace(
            "element tristrips",
            "element face 1\nproperty list uchar int vertex_indices\nelement tristrips",
        );
        text = text.replace("1 1 0\n3 2 1 3", "1 1 0\n3 0 1 2\n3 2 1 3");
        assert_eq!(
            parse(text.as_bytes()).unwrap().polygon_vertices,
            vec![0, 1, 2, 2, 1, 3]
        );
    }
}
