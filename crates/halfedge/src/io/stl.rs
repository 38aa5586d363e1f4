//! Stereolithography (STL), ASCII and binary: unconnected triangles, welded on reading.
//!
//! STL repeats each corner's position in every triangle that uses it. The reader welds
//! corners with bit-identical positions (after folding `-0.0` into `0.0`) into one vertex,
//! so that the mesh builder sees shared edges; nearby but different positions stay apart,
//! since any tolerance would be a guess about the file's units.

use super::{Lines, Tokens, parse_error, quote, read_point};
use crate::error::Result;
use crate::soup::PolygonSoup;
use crate::weld::{PositionHasher, position_key};
use glam::Vec3;
use std::collections::HashMap;
use std::hash::BuildHasherDefault;
use std::io::Write;
use std::path::Path;

/// Bytes of a binary STL header: 80 free bytes and the triangle count.
const HEADER: usize = 84;
/// Bytes of one binary STL triangle: normal, three corners, attribute byte count.
const TRIANGLE: usize = 50;

/// Parses an STL file's contents; `path` names it in errors.
///
/// A file is binary when its size is exactly `84 + 50 n` for the `n` its header declares,
/// unless it is all text and starts with `solid` (an ASCII file whose size happens to
/// match); many binary exporters also begin their header with `solid`, so the keyword
/// alone decides nothing. Otherwise it is ASCII when it starts with `solid` (in any case,
/// after an optional byte-order mark and blanks) and is text, and binary when it holds at
/// least the declared triangles. Bytes after them are padding, which exporters write, when
/// they are fewer than a triangle's or all zero; more data than that means the header's
/// count is wrong, and reading only what it declares would silently drop faces.
pub fn read(bytes: &[u8], path: &Path) -> Result<PolygonSoup> {
    let first_token = Lines::new(bytes).find_map(|(_, line)| Tokens::new(line).next());
    let starts_solid = first_token.is_some_and(|t| t.eq_ignore_ascii_case(b"solid"));
    let declared = bytes
        .get(80..HEADER)
        .map(|n| u32::from_le_bytes([n[0], n[1], n[2], n[3]]) as u64);
    let binary_size = declared.map(|n| HEADER as u64 + TRIANGLE as u64 * n);
    let holds_declared = binary_size.is_some_and(|size| size <= bytes.len() as u64);
    if starts_solid {
        // A "solid" header with binary triangles (and maybe padding) after it is binary;
        // a text file, or a broken one too short for its header's count, gets the ASCII
        // reader's message, which names the line.
        return if holds_declared && super::looks_binary_anywhere(bytes) {
            check_trailing(bytes, path)?;
            read_binary(bytes, path)
        } else {
            read_ascii(bytes, path)
        };
    }
    if holds_declared {
        check_trailing(bytes, path)?;
        return read_binary(bytes, path);
    }
    Err(match (declared, binary_size) {
        (Some(n), Some(size)) => parse_error(
            path,
            None,
            format!(
                "truncated binary STL: the header declares {n} triangles ({size} bytes), \
                 but the file has {} bytes, ending in triangle {}",
                bytes.len(),
                (bytes.len() - HEADER) / TRIANGLE
            ),
        ),
        _ => parse_error(
            path,
            None,
            format!(
                "not an STL file: no 'solid' keyword for ASCII, and {} bytes are too few for \
                 a binary STL's {HEADER}-byte header",
                bytes.len()
            ),
        ),
    })
}

/// Refuses a binary STL with data after its declared triangles: at least a triangle's worth
/// of bytes, not all zero.
fn check_trailing(bytes: &[u8], path: &Path) -> Result<()> {
    let n = u32::from_le_bytes([bytes[80], bytes[81], bytes[82], bytes[83]]) as usize;
    let extra = &bytes[HEADER + TRIANGLE * n..];
    if extra.len() >= TRIANGLE && extra.iter().any(|&b| b != 0) {
        return Err(parse_error(
            path,
            None,
            format!(
                "binary STL: the header declares {n} triangles, but {} more bytes follow \
                 them, room for {} more triangles: the header's count looks wrong",
                extra.len(),
                extra.len() / TRIANGLE
            ),
        ));
    }
    Ok(())
}

/// Parses binary STL whose size has been checked to hold the `n` triangles its header
/// declares; bytes after them are ignored.
fn read_binary(bytes: &[u8], path: &Path) -> Result<PolygonSoup> {
    let n = u32::from_le_bytes([bytes[80], bytes[81], bytes[82], bytes[83]]) as usize;
    let mut welder = Welder::with_capacity(n / 2);
    let mut frame = super::Frame::default();
    let mut soup = PolygonSoup {
        polygon_offsets: Vec::with_capacity(n + 1),
        polygon_vertices: Vec::with_capacity(3 * n),
        ..Default::default()
    };
    soup.polygon_offsets.push(0);
    for (t, record) in bytes[HEADER..HEADER + TRIANGLE * n]
        .chunks_exact(TRIANGLE)
        .enumerate()
    {
        // Bytes 0..12 are the normal, which the mesh recomputes from the corners.
        for corner in 0..3 {
            let at = 12 + 12 * corner;
            let mut p = [0.0f32; 3];
            for (axis, value) in p.iter_mut().enumerate() {
                let b = &record[at + 4 * axis..at + 4 * axis + 4];
                *value = f32::from_le_bytes([b[0], b[1], b[2], b[3]]);
            }
            let p = frame.place(Vec3::from(p).as_dvec3());
            if !p.is_finite() {
                return Err(parse_error(
                    path,
                    None,
                    format!(
                        "triangle {t} (byte offset {}): non-finite corner {p}",
                        HEADER + TRIANGLE * t + at
                    ),
                ));
            }
            soup.polygon_vertices.push(welder.weld(p));
        }
        soup.polygon_offsets.push(3 * (t as u32 + 1));
    }
    soup.positions = welder.positions;
    soup.origin = frame.origin();
    super::to_u32(n, path, "number of triangles")?;
    Ok(soup)
}

/// Parses ASCII STL: `facet … outer loop, vertex x y z …, endloop, endfacet`, in any
/// number of `solid`s, with keywords in any letter case (some CAD exporters write them in
/// capitals). Loops of more than three vertices are kept as polygons.
fn read_ascii(bytes: &[u8], path: &Path) -> Result<PolygonSoup> {
    super::check_text(bytes, path)?;
    let err = |line, message: String| parse_error(path, Some(line), message);
    let mut welder = Welder::with_capacity(bytes.len() / 500);
    let mut frame = super::Frame::default();
    let mut soup = PolygonSoup::default();
    soup.polygon_offsets.push(0);
    let mut loop_start: Option<(usize, usize)> = None;
    for (number, line) in Lines::new(bytes) {
        let mut tokens = Tokens::new(line);
        let Some(token) = tokens.next() else {
            continue;
        };
        // Lowered in a buffer as long as the longest keyword: no allocation a line.
        let mut lowered = [0u8; 8];
        let keyword = match lowered.get_mut(..token.len()) {
            Some(buffer) => {
                buffer.copy_from_slice(token);
                buffer.make_ascii_lowercase();
                &*buffer
            }
            None => token,
        };
        match keyword {
            b"vertex" => {
                if loop_start.is_none() {
                    return Err(err(number, "vertex outside an 'outer loop'".into()));
                }
                let p =
                    read_point(&mut tokens, line, None, &mut frame).map_err(|m| err(number, m))?;
                soup.polygon_vertices.push(welder.weld(p));
            }
            b"outer" => {
                if loop_start.is_some() {
                    return Err(err(number, "'outer loop' inside another loop".into()));
                }
                loop_start = Some((number, soup.polygon_vertices.len()));
            }
            b"endloop" => {
                let (opened, start) = loop_start
                    .take()
                    .ok_or_else(|| err(number, "'endloop' without 'outer loop'".into()))?;
                let corners = soup.polygon_vertices.len() - start;
                if corners < 3 {
                    return Err(err(
                        opened,
                        format!("facet has {corners} vertices, at least 3 are needed"),
                    ));
                }
                let end = super::to_u32(soup.polygon_vertices.len(), path, "number of corners")?;
                soup.polygon_offsets.push(end);
            }
            b"solid" | b"endsolid" | b"facet" | b"endfacet" => {}
            _ => {
                return Err(err(
                    number,
                    format!("unexpected {} in ASCII STL", quote(token)),
                ));
            }
        }
    }
    if let Some((opened, _)) = loop_start {
        return Err(err(
            opened,
            "truncated file: this 'outer loop' never ends".into(),
        ));
    }
    soup.positions = welder.positions;
    soup.origin = frame.origin();
    Ok(soup)
}

/// Merges corners with bit-identical positions into one vertex.
struct Welder {
    positions: Vec<Vec3>,
    index: HashMap<u128, u32, BuildHasherDefault<PositionHasher>>,
}

impl Welder {
    fn with_capacity(vertices: usize) -> Self {
        // Capped: the caller's estimate comes from the file size and must not size a huge
        // allocation for a small mesh.
        let vertices = vertices.min(1 << 24);
        Welder {
            positions: Vec::with_capacity(vertices),
            index: HashMap::with_capacity_and_hasher(vertices, Default::default()),
        }
    }

    #[inline]
    fn weld(&mut self, p: Vec3) -> u32 {
        let key = position_key(p);
        let next = self.positions.len() as u32;
        let positions = &mut self.positions;
        *self.index.entry(key).or_insert_with(|| {
            positions.push(p);
            next
        })
    }
}

/// Writes `soup` as binary STL; polygons become fans from their first corner.
pub(super) fn write_binary_to(w: &mut dyn Write, soup: &PolygonSoup) -> std::io::Result<()> {
    let mut header = [b' '; 80];
    // Must not start with "solid", which would make naive readers take it for ASCII.
    let title = b"binary STL written by meshseg";
    header[..title.len()].copy_from_slice(title);
    w.write_all(&header)?;
    let triangles: usize = (0..soup.num_polygons())
        .map(|f| soup.polygon(f).len() - 2)
        .sum();
    let count = u32::try_from(triangles)
        .map_err(|_| std::io::Error::other("more than 2^32 - 1 triangles for STL"))?;
    w.write_all(&count.to_le_bytes())?;
    let mut record = [0u8; TRIANGLE];
    for f in 0..soup.num_polygons() {
        let corners = soup.polygon(f);
        for i in 1..corners.len() - 1 {
            // STL holds f32 only: a far soup's coordinates are rounded to it, origin added.
            let p = [corners[0], corners[i], corners[i + 1]]
                .map(|v| (soup.origin + soup.positions[v as usize].as_dvec3()).as_vec3());
            let normal = (p[1] - p[0]).cross(p[2] - p[0]).normalize_or_zero();
            for (k, v) in [normal, p[0], p[1], p[2]].iter().enumerate() {
                for axis in 0..3 {
                    let at = 12 * k + 4 * axis;
                    record[at..at + 4].copy_from_slice(&v[axis].to_le_bytes());
                }
            }
            w.write_all(&record)?;
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::io::test_support::{ScratchDir, parse_failure};
    use crate::io::{Attributes, Format, read_bytes, write_soup};

    fn parse(bytes: &[u8]) -> Result<PolygonSoup> {
        read_bytes(bytes, Format::Stl, Path::new("t.stl"))
    }

    /// A binary STL of the given triangles, with `header` at the start of its header.
    fn binary(header: &[u8], triangles: &[[[f32; 3]; 3]]) -> Vec<u8> {
        let mut bytes = vec![0u8; 80];
        bytes[..header.len()].copy_from_slice(header);
        bytes.extend_from_slice(&(triangles.len() as u32).to_le_bytes());
        for t in triangles {
            bytes.extend_from_slice(&[0u8; 12]);
            for c in t {
                for x in c {
                    bytes.extend_from_slice(&x.to_le_bytes());
                }
            }
            bytes.extend_from_slice(&[0, 0]);
        }
        bytes
    }

    const TWO: [[[f32; 3]; 3]; 2] = [
        [[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]],
        [[1.0, 0.0, -0.0], [1.0, 1.0, 0.0], [0.0, 1.0, 0.0]],
    ];

    #[test]
    fn binary_welds_shared_corners_even_with_a_solid_header() {
        for header in [&b""[..], b"solid trap"] {
            let soup = parse(&binary(header, &TWO)).unwrap();
            assert_eq!(soup.positions.len(), 4, "-0.0 and 0.0 weld");
            assert_eq!(soup.polygon_vertices, vec![0, 1, 2, 1, 3, 2]);
            assert_eq!(soup.polygon_offsets, vec![0, 3, 6]);
        }
    }

    #[test]
    fn ascii_welds_and_keeps_polygons() {
        let text = "solid s\n facet normal 0 0 1\n  outer loop\n   vertex 0 0 0\n   vertex 1 0 0\n\
                    vertex 0 1 0\n  endloop\n endfacet\n facet normal 0 0 1\n outer loop\n\
                    vertex 1 0 0\nvertex 1 1 0\n vertex 0.5 1.5 0\nvertex 0 1 0\nendloop\nendfacet\n\
                    endsolid s\n";
        let soup = parse(text.as_bytes()).unwrap();
        assert_eq!(soup.positions.len(), 5);
        assert_eq!(soup.polygon_vertices, vec![0, 1, 2, 1, 3, 4, 2]);
        assert_eq!(soup.polygon_offsets, vec![0, 3, 7]);
    }

    #[test]
    fn bad_input_names_file_element_and_problem() {
        let mut truncated = binary(b"", &TWO);
        truncated.truncate(84 + 50 + 20);
        let (line, message) = parse_failure(parse(&truncated));
        assert_eq!(line, None);
        assert!(
            message.contains("truncated") && message.contains("triangle 1"),
            "{message}"
        );

        let mut nan = binary(b"", &TWO);
        nan[84 + 50 + 16..84 + 50 + 20].copy_from_slice(&f32::NAN.to_le_bytes());
        let (_, message) = parse_failure(parse(&nan));
        assert!(
            message.contains("triangle 1 (byte offset 146)"),
            "{message}"
        );

        let (_, message) = parse_failure(parse(b"\x01\x02garbage"));
        assert!(message.contains("not an STL"), "{message}");
        let garbage: Vec<u8> = (0..1000u32).map(|i| (i * 7919 % 251) as u8).collect();
        let (_, message) = parse_failure(parse(&garbage));
        assert!(message.contains("truncated binary STL"), "{message}");

        let cases: &[(&str, usize, &str)] = &[
            (
                "solid\nouter loop\nvertex 0 0 0\nvertex 1 0 0\nendloop\n",
                2,
                "2 vertices",
            ),
            (
                "solid\nouter loop\nvertex 0 0 0\nvertex 1 0 nan\n",
                4,
                "non-finite",
            ),
            (
                "solid\nouter loop\nvertex 0 0 0\nvertex 1 0\n",
                4,
                "2 coordinates",
            ),
            (
                "solid\nouter loop\nvertex 0 0 0\nvertex 1 0 0\n",
                2,
                "never ends",
            ),
            ("solid\nvertex 0 0 0\n", 2, "outside"),
            ("solid\nfacet\nbanana\n", 3, "unexpected \"banana\""),
        ];
        for &(text, line, problem) in cases {
            let (l, message) = parse_failure(parse(text.as_bytes()));
            assert_eq!(l, Some(line), "{text:?}: {message}");
            assert!(message.contains(problem), "{text:?}: {message}");
        }
        let err = parse(b"solid\nvertex 0 0 0\n").unwrap_err();
        assert!(err.to_string().starts_with("t.stl:2: "), "{err}");
    }

    #[test]
    fn ascii_keywords_ignore_case_and_a_byte_order_mark() {
        // x_stl_uppercase.stl, y_stl_capital_Solid.stl and y_stl_bom.stl: each was taken
        // for a truncated binary file.
        let upper = "SOLID X\nFACET NORMAL 0 0 1\nOUTER LOOP\nVERTEX 0 0 0\nVERTEX 1 0 0\n\
                     VERTEX 0 1 0\nENDLOOP\nENDFACET\nENDSOLID X\n";
        let capital = "Solid x\n facet normal 0 0 1\n  outer loop\n   vertex 0 0 0\n   vertex 1 0 0\n\
                       vertex 0 1 0\n  endloop\n endfacet\n endsolid x\n";
        let bom = "\u{feff}solid x\n facet normal 0 0 1\n  outer loop\n   vertex 0 0 0\n\
                   vertex 1 0 0\n   vertex 0 1 0\n  endloop\n endfacet\n endsolid x\n";
        let spaced = "\u{feff} \n\t sOlId\nFacet Normal 0 0 1\nOuter Loop\nVertex 0 0 0\n\
                      Vertex 1 0 0\nVertex 0 1 0\nEndLoop\nEndFacet\nEndSolid\n";
        for text in [upper, capital, bom, spaced] {
            let soup = parse(text.as_bytes()).unwrap_or_else(|e| panic!("{text:?}: {e}"));
            assert_eq!(
                soup.positions,
                vec![Vec3::ZERO, Vec3::X, Vec3::Y],
                "{text:?}"
            );
            assert_eq!(soup.polygon_vertices, vec![0, 1, 2], "{text:?}");
        }
        // A text file that begins with "solid" but is broken still gets the ASCII message.
        let (line, message) = parse_failure(parse(b"SOLID\nFACET\nBANANA\n"));
        assert_eq!(line, Some(3));
        assert!(message.contains("unexpected \"BANANA\""), "{message}");
    }

    #[test]
    fn binary_with_trailing_bytes_reads_the_declared_triangles() {
        // x_stl_bin_trailing.stl: padding after the triangles, with and without a "solid"
        // header (many exporters write one).
        for header in [&b""[..], b"solid trap"] {
            let mut bytes = binary(header, &TWO);
            bytes.extend_from_slice(b"trailing garbage bytes");
            let soup = parse(&bytes).unwrap_or_else(|e| panic!("{e}"));
            assert_eq!(soup.polygon_vertices, vec![0, 1, 2, 1, 3, 2]);
            let mut zeros = binary(header, &TWO);
            zeros.resize(zeros.len() + 50 * 7 + 3, 0);
            assert_eq!(parse(&zeros).unwrap().num_polygons(), 2);
            // A whole triangle's worth of data after them: the count is wrong.
            let mut more = binary(header, &TWO);
            more.extend_from_slice(&binary(b"", &TWO)[84..134]);
            let (_, message) = parse_failure(parse(&more));
            assert!(
                message.contains("declares 2 triangles, but 50 more bytes follow them"),
                "{message}"
            );
            // Too short is still an error, with or without the keyword.
            let mut short = binary(header, &TWO);
            short.truncate(84 + 50 + 49);
            let (_, message) = parse_failure(parse(&short));
            assert!(
                message.contains("truncated binary STL") || message.contains("binary data"),
                "{message}"
            );
        }
        let mut short = binary(b"", &TWO);
        short.truncate(84 + 50 + 49);
        let (_, message) = parse_failure(parse(&short));
        assert!(
            message.starts_with("truncated binary STL: the header declares 2 triangles"),
            "{message}"
        );
    }

    #[test]
    fn write_then_read_fans_polygons() {
        let dir = ScratchDir::new();
        let path = dir.path().join("out.stl");
        let mut soup = PolygonSoup {
            positions: vec![Vec3::ZERO, Vec3::X, Vec3::new(1.0, 1.0, 0.0), Vec3::Y],
            ..Default::default()
        };
        soup.push_polygon(&[0, 1, 2, 3]);
        write_soup(&path, &soup, &Attributes::default()).unwrap();
        let bytes = std::fs::read(&path).unwrap();
        assert_eq!(bytes.len(), 84 + 2 * 50);
        let back = crate::io::read(&path).unwrap();
        assert_eq!(back.positions, soup.positions);
        assert_eq!(back.polygon_vertices, vec![0, 1, 2, 0, 2, 3]);
    }
}
