//! Stanford polygon format (PLY): ASCII, binary little-endian and binary big-endian.
//!
//! # The format as read
//!
//! A file is a header of text lines and a body. The header opens with `ply` and a
//! `format` line (`ascii`, `binary_little_endian` or `binary_big_endian`, version `1.0`,
//! the only one there is), then declares elements, each `element NAME COUNT` followed by
//! its properties: `property TYPE NAME` for a scalar, `property list COUNT_TYPE ITEM_TYPE
//! NAME` for a list of values preceded by their count. The types are `char uchar short
//! ushort int uint float double` and their sized names (`int8` … `float64`); a list's
//! count type is an integer. `comment` and `obj_info` lines are skipped; `end_header`
//! ends the header. The body holds the elements in the order declared, each a run of
//! COUNT rows of its properties in order. In ASCII a row is one line of blank-separated
//! tokens (blank lines are skipped); in binary the rows are packed without separators,
//! each value in its type's size and the declared byte order.
//!
//! # What is read, and what is ignored
//!
//! - `element vertex`: `x y z` (scalars of any numeric type) are the positions; `s t`,
//!   `u v` or `texture_u texture_v`, the first pair present, are per-vertex texture
//!   coordinates, which become the soup's corner uvs.
//! - `element face`: the list `vertex_indices` (or `vertex_index`) of any count and
//!   integer item types; each row is one polygon of at least 3 corners.
//! - `element tristrips`: the same list, each row a triangle strip with `-1` restarting
//!   it, as scan archives write. A file may have faces, strips or both; their polygons
//!   come in file order.
//! - Everything else, other vertex and face properties (normals, colours, confidence,
//!   per-face texture lists) and other elements (edges, materials), is skipped: by its
//!   size in binary, by its tokens in ASCII.
//!
//! # Contracts
//!
//! - Bad input is an error naming the file and, for the header and an ASCII body, the
//!   line; for a binary body, the element, its row and the byte offset. Nothing panics.
//! - The header is strict: an unknown keyword or type, an element or a property declared
//!   twice, a version other than 1.0, a missing `vertex` element, `x y z`, face or strip
//!   element, or index list is an error. Counts are checked against the body's size
//!   before anything is allocated, so a corrupt count cannot size an allocation.
//! - An ASCII row is one line: fewer or more values than its element's properties, or
//!   data after the declared elements, is an error. The values the reader uses
//!   (coordinates, texture coordinates, list lengths, indices) must parse as their
//!   declared type and fit it; the tokens of skipped properties are only counted.
//! - Every index is checked against the vertex count; a face of fewer than 3 corners or a
//!   negative list length is an error. Strip triangles that repeat a vertex (which join
//!   two runs) are dropped, and the strip's alternating winding is undone.
//! - Coordinates must be finite in `f32`; a double beyond single precision is named as
//!   such. Far coordinates keep their digits through the soup's `origin`.
//!
//! # The reader, file by file
//!
//! The reader runs in three steps: the header (`header.rs`: `parse_header`), the elements
//! the surface needs (`target.rs`: `locate`, whose errors name what is missing, and the
//! body size check), and the body (`binary.rs` or `ascii.rs`). Every index list of a face
//! or strip row, binary or ASCII, goes through one reader into one collector of polygons
//! (`polygons.rs`: `read_index_list`), which checks the count and each index; the body's
//! readers supply the values and place the errors. Binary face and strip rows of the
//! usual layout, a `uchar` count and 32-bit indices, are read without walking their
//! properties. `write.rs` writes binary little-endian (the default of
//! [`crate::io::write()`]) and ASCII files.

mod ascii;
mod binary;
mod header;
mod polygons;
mod target;
mod write;

pub use write::write_ascii_soup;
pub(in crate::io) use write::write_binary_to;

use crate::error::Result;
use crate::io::{Lines, parse_error};
use crate::soup::PolygonSoup;
use ascii::read_ascii;
use binary::read_binary;
use header::{Encoding, parse_header};
use std::path::Path;
use target::{allocate, check_body_size, locate};

/// Rows between two progress reports.
pub(super) const PROGRESS_ROWS: u64 = crate::io::PROGRESS_LINES as u64;

/// Parses a PLY file's contents; `path` names it in errors.
///
/// Only version 1.0 is read, and an element or a property declared twice is an error. An
/// ASCII body holds one element a line, as the format's reference reader reads it: a
/// line with fewer or more values than its element's properties, a value outside its
/// declared type, or data after the declared elements is an error naming the line.
/// Triangle strips become triangles with the strip's alternating winding undone, so that
/// all face the way the strip's first one does; those that repeat a vertex (which strips
/// use to join runs) are dropped.
pub fn read(bytes: &[u8], path: &Path) -> Result<PolygonSoup> {
    read_reporting(bytes, path, &mut |_| {})
}

/// [`read`], telling `progress` every [`crate::io::PROGRESS_LINES`] rows how many bytes are
/// parsed.
pub(crate) fn read_reporting(
    bytes: &[u8],
    path: &Path,
    progress: &mut dyn FnMut(usize),
) -> Result<PolygonSoup> {
    let header = parse_header(bytes, path)?;
    let at_header_end = |message: String| parse_error(path, Some(header.end_line), message);
    let target = locate(&header.elements).map_err(at_header_end)?;
    check_body_size(&header, &target, bytes.len() - header.body_start).map_err(at_header_end)?;
    let mut soup = allocate(&header.elements, &target);
    match header.encoding {
        Encoding::Ascii => {
            let mut lines = Lines::new(bytes);
            lines.by_ref().take(header.end_line).for_each(drop);
            read_ascii(lines, &header, &target, &mut soup, path, progress)?;
        }
        Encoding::LittleEndian | Encoding::BigEndian => {
            read_binary(bytes, &header, &target, &mut soup, path, progress)?;
        }
    }
    if target.layout.uv.is_some() {
        soup.polygon_uvs = Some(soup.polygon_vertices.clone());
    }
    Ok(soup)
}
#[cfg(test)]
mod tests {
    use crate::error::Result;
    use crate::io::test_support::parse_failure;
    use crate::io::{Format, read_bytes};
    use crate::soup::PolygonSoup;
    use glam::{Vec2, Vec3};
    use std::path::Path;

    pub(super) fn parse(bytes: &[u8]) -> Result<PolygonSoup> {
        read_bytes(bytes, Format::Ply, Path::new("t.ply"))
    }

    pub(super) fn check_square(soup: &PolygonSoup) {
        assert_eq!(
            soup.positions,
            vec![Vec3::ZERO, Vec3::X, Vec3::new(1.0, 1.0, -2.0), Vec3::Y]
        );
        assert_eq!(soup.polygon_offsets, vec![0, 3, 7]);
        assert_eq!(soup.polygon_vertices, vec![0, 1, 2, 0, 2, 3, 1]);
        assert_eq!(soup.uvs[3], Vec2::new(0.75, 0.5));
        assert_eq!(soup.polygon_uvs.as_ref(), Some(&soup.polygon_vertices));
    }

    /// The header of the fuzz cases x_ply_*.ply: three float vertices and one face.
    pub(super) const TRIANGLE_HEADER: &str = "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\n\
                                   property float y\nproperty float z\nelement face 1\n\
                                   property list uchar int vertex_indices\nend_header\n";

    #[test]
    fn bad_input_names_file_element_and_problem() {
        let head = |v: u32, f: u32| {
            format!(
                "ply\nformat binary_little_endian 1.0\nelement vertex {v}\nproperty float x\n\
                 property float y\nproperty float z\nelement face {f}\n\
                 property list uchar int vertex_indices\nend_header\n"
            )
            .into_bytes()
        };
        let vertices = |bytes: &mut Vec<u8>, n: usize| {
            for i in 0..3 * n {
                bytes.extend_from_slice(&(i as f32).to_le_bytes());
            }
        };
        let face = |bytes: &mut Vec<u8>, corners: &[i32]| {
            bytes.push(corners.len() as u8);
            for c in corners {
                bytes.extend_from_slice(&c.to_le_bytes());
            }
        };
        let mut out_of_range = head(3, 2);
        vertices(&mut out_of_range, 3);
        face(&mut out_of_range, &[0, 1, 2]);
        face(&mut out_of_range, &[0, 1, 3]);
        let mut negative = head(3, 1);
        vertices(&mut negative, 3);
        face(&mut negative, &[0, -1, 2]);
        let mut two = head(3, 1);
        vertices(&mut two, 3);
        face(&mut two, &[0, 1]);
        let mut truncated = head(3, 2);
        vertices(&mut truncated, 3);
        face(&mut truncated, &[0, 1, 2]);
        face(&mut truncated, &[0, 1, 2]);
        truncated.truncate(truncated.len() - 2);
        let mut nan = head(3, 1);
        vertices(&mut nan, 3);
        nan.truncate(nan.len() - 4);
        nan.extend_from_slice(&f32::INFINITY.to_le_bytes());
        face(&mut nan, &[0, 1, 2]);
        let mut huge = head(3, 4_000_000_000);
        vertices(&mut huge, 3);
        let cases: Vec<(Vec<u8>, &str)> = vec![
            (
                out_of_range,
                "face 1 (byte offset 218): vertex index 3 out of range (3 vertices)",
            ),
            (negative, "vertex index -1 out of range"),
            (two, "face 0 (byte offset 205): face has 2 corners"),
            (truncated, "face 1 (byte offset 219): truncated"),
            (nan, "vertex 2 (byte offset 193): non-finite"),
            (
                huge,
                "truncated file: the header declares 3 vertices and 4000000000 faces",
            ),
            (
                b"ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nend_header\n".to_vec(),
                "no 'face' or 'tristrips' element (a point cloud is not a surface)",
            ),
            (
                b"ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\n\
              element face 1\nproperty list uchar int vertex_indices\nend_header\n"
                    .to_vec(),
                "no \"y\" property",
            ),
            (
                b"ply\nformat ascii 1.0\nelement vertex 1\n".to_vec(),
                "no 'end_header'",
            ),
            (
                b"ply\nformat binary_middle_endian 1.0\nend_header\n".to_vec(),
                "unknown format",
            ),
            (
                b"ply\nformat ascii 1.0\nproperty float x\nend_header\n".to_vec(),
                "before any",
            ),
            (
                b"ply\nformat ascii 1.0\nelement vertex 1\nproperty quad x\n".to_vec(),
                "unknown property type \"quad\"",
            ),
            (
                b"ply\nformat ascii 1.0\nelement vertex -1\n".to_vec(),
                "not a count",
            ),
            (b"PLY?\n".to_vec(), "not a PLY file"),
            (b"\x00\x01\x02\x03".to_vec(), "binary data"),
        ];
        for (bytes, problem) in cases {
            let (_, message) = parse_failure(parse(&bytes));
            assert!(message.contains(problem), "{problem:?} not in {message:?}");
        }
        let err = parse(b"ply\nformat ascii 1.0\nelement vertex 1\n").unwrap_err();
        assert!(err.to_string().starts_with("t.ply:3: "), "{err}");
    }
}
