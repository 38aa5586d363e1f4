//! Object File Format (OFF), ASCII: a header, vertex count line, one vertex a line and
//! one polygon a line.

use super::{Attributes, Lines, Tokens, bad_number, check_text, parse_error, quote, read_point};
use crate::error::Result;
use crate::soup::PolygonSoup;
use std::io::Write;
use std::path::Path;

/// Parses an OFF file's contents; `path` names it in errors.
///
/// Accepts the `OFF` header with the prefixes `ST`, `C` and `N` (the texture, colour and
/// normal values they put after each vertex's coordinates are ignored), counts on the
/// header line or the next, `#` comments, blank lines, polygons of any size, and a colour
/// of up to four values after a polygon's indices (ignored). Rejects `4OFF`/`nOFF` (not
/// 3D) and binary OFF.
///
/// The file is read a line at a time, as every OFF writer writes it: one vertex or one
/// polygon a line. A line with more values than its element has, or data after the
/// elements the header declares, is an error rather than a guess.
pub fn read(bytes: &[u8], path: &Path) -> Result<PolygonSoup> {
    check_text(bytes, path)?;
    let err = |line, message: String| parse_error(path, Some(line), message);
    let mut lines = Lines::new(bytes);
    let header = read_header(&mut lines, bytes.len(), path)?;
    let (num_vertices, num_faces) = (header.num_vertices, header.num_faces);
    let remaining = bytes.len() - lines.offset();
    // Sized for valid elements ("0 0 0" and "3 0 1 2" lines at the shortest), so that
    // counts that only pass the bound of `read_header` do not reserve more than the file
    // can fill.
    let mut soup = PolygonSoup {
        positions: Vec::with_capacity(num_vertices.min(remaining / 6 + 1)),
        polygon_offsets: Vec::with_capacity(num_faces.min(remaining / 8 + 1) + 1),
        polygon_vertices: Vec::with_capacity(3 * num_faces.min(remaining / 8 + 1)),
        ..Default::default()
    };
    soup.polygon_offsets.push(0);
    let last_line = read_vertices(&mut lines, &header, &mut soup, path)?;
    read_faces(&mut lines, &header, last_line, &mut soup, path)?;
    if let Some((number, _)) = next_data(&mut lines) {
        return Err(err(
            number,
            format!("data after the {num_faces} faces the header declares"),
        ));
    }
    Ok(soup)
}

/// What an OFF header declares: the vertex line's columns, the line of the counts, and the
/// counts.
struct Header<'a> {
    keyword: &'a [u8],
    columns: VertexColumns,
    count_line: usize,
    num_vertices: usize,
    num_faces: usize,
}

/// Reads the keyword and the counts, checked against the `file_len` bytes of the file.
fn read_header<'a>(lines: &mut Lines<'a>, file_len: usize, path: &Path) -> Result<Header<'a>> {
    let err = |line, message: String| parse_error(path, Some(line), message);
    let bytes_len = file_len;
    let Some((number, header)) = next_data(lines) else {
        return Err(parse_error(path, None, "empty file"));
    };
    let mut tokens = Tokens::new(header);
    let keyword = tokens.next().unwrap_or_default();
    let columns = check_header(keyword).map_err(|m| err(number, m))?;
    if tokens.clone().next() == Some(b"BINARY") {
        return Err(err(number, "binary OFF is not supported".into()));
    }
    // The counts may follow the keyword on the same line.
    let (count_line, count_text) = if tokens.clone().next().is_some() {
        (number, tokens.remainder())
    } else {
        next_data(lines).ok_or_else(|| err(number, "missing the vertex and face counts".into()))?
    };
    let mut counts = Tokens::new(count_text);
    let mut count = |what: &str| -> Result<usize> {
        let t = counts
            .next()
            .ok_or_else(|| err(count_line, format!("missing the {what} count")))?;
        super::parse_i64(t)
            .and_then(|c| usize::try_from(c).ok())
            .ok_or_else(|| {
                err(
                    count_line,
                    bad_number(&format!("a {what} count"), t, count_text),
                )
            })
    };
    let num_vertices = count("vertex")?;
    let num_faces = count("face")?;
    // The edge count is optional and unused, but a number when present; anything after it
    // is a vertex on the count line, which is not where OFF puts vertices.
    if let Some(t) = counts.next()
        && super::parse_i64(t).is_none()
    {
        return Err(err(count_line, bad_number("an edge count", t, count_text)));
    }
    if let Some(t) = counts.next() {
        return Err(err(
            count_line,
            format!(
                "unexpected {} after the vertex, face and edge counts \
                 (OFF puts one vertex a line after them)",
                quote(t)
            ),
        ));
    }
    // Each element is a line of at least one character, and all but the last line end in
    // a terminator: a count beyond that is a corrupt or truncated file, caught before it
    // sizes an allocation. Only that bound: a short line is a malformed element, which its
    // own line names better than this count could.
    let remaining = bytes_len - lines.offset();
    let needed = 2 * (num_vertices as u128 + num_faces as u128);
    if needed > remaining as u128 + 1 {
        return Err(err(
            count_line,
            format!(
                "truncated file: the header declares {num_vertices} vertices and \
                 {num_faces} faces, which need at least {} bytes, but only {remaining} follow",
                needed - 1
            ),
        ));
    }
    super::to_u32(num_vertices, path, "number of vertices")?;
    Ok(Header {
        keyword,
        columns,
        count_line,
        num_vertices,
        num_faces,
    })
}

/// Reads the vertex lines into `soup`; returns the number of the last line read.
fn read_vertices(
    lines: &mut Lines<'_>,
    header: &Header<'_>,
    soup: &mut PolygonSoup,
    path: &Path,
) -> Result<usize> {
    let err = |line, message: String| parse_error(path, Some(line), message);
    let (num_vertices, num_faces) = (header.num_vertices, header.num_faces);
    let (columns, keyword, count_line) = (&header.columns, header.keyword, header.count_line);
    let mut frame = super::Frame::default();
    let mut last_line = count_line;
    for v in 0..num_vertices {
        let (number, line) = next_data(lines).ok_or_else(|| {
            err(
                last_line,
                format!("truncated file: {v} of {num_vertices} vertices, then the file ends"),
            )
        })?;
        last_line = number;
        let more = v + 1 < num_vertices || num_faces > 0;
        let cut = |message| {
            let element = format!("vertex {v} of {num_vertices}");
            err(number, cut_short(lines, more, &element, message))
        };
        let mut tokens = Tokens::new(line);
        let p = read_point(&mut tokens, line, Some(v), &mut frame).map_err(cut)?;
        let mut values = 3;
        for t in tokens {
            if super::parse_f32(t).is_none() {
                return Err(cut(bad_number("a number", t, line)));
            }
            values += 1;
        }
        if !columns.allows(values) {
            let mut message = format!(
                "vertex {v}: {values} numbers on a vertex line, expected {} for the {} header",
                columns.expected(),
                quote(keyword)
            );
            // Too few lines for the counts means elements were run together on a line, or
            // the counts are wrong: either way this line is not the only problem.
            let lines_after_counts = number - count_line + lines.clone().count();
            if lines_after_counts < num_vertices + num_faces {
                message += &format!(
                    "; the header declares {num_vertices} vertices and {num_faces} faces, one a \
                     line, but only {lines_after_counts} lines follow it"
                );
            }
            return Err(err(number, message));
        }
        soup.positions.push(p);
    }
    soup.origin = frame.origin();
    Ok(last_line)
}

/// Reads the face lines into `soup`, after the vertices ending at line `last_line`.
fn read_faces(
    lines: &mut Lines<'_>,
    header: &Header<'_>,
    mut last_line: usize,
    soup: &mut PolygonSoup,
    path: &Path,
) -> Result<()> {
    let err = |line, message: String| parse_error(path, Some(line), message);
    let (num_vertices, num_faces) = (header.num_vertices, header.num_faces);
    let vertex_count = num_vertices as u32;
    for f in 0..num_faces {
        let (number, line) = next_data(lines).ok_or_else(|| {
            err(
                last_line,
                format!("truncated file: {f} of {num_faces} faces, then the file ends"),
            )
        })?;
        last_line = number;
        let more = f + 1 < num_faces;
        let cut = |message| {
            let element = format!("face {f} of {num_faces}");
            err(number, cut_short(lines, more, &element, message))
        };
        let mut tokens = Tokens::new(line);
        let t = tokens.next().unwrap_or_default();
        let corners =
            super::parse_i64(t).ok_or_else(|| cut(bad_number("a corner count", t, line)))?;
        if corners < 3 {
            return Err(cut(format!(
                "face {f} has {corners} corners, at least 3 are needed"
            )));
        }
        for c in 0..corners {
            let t = tokens
                .next()
                .ok_or_else(|| cut(format!("face {f} declares {corners} corners but lists {c}")))?;
            let out_of_range = |index: String| {
                cut(format!(
                    "face {f}: vertex index {index} out of range ({num_vertices} vertices)"
                ))
            };
            let i = match super::parse_i64(t) {
                Some(i) if (0..i64::from(vertex_count)).contains(&i) => i,
                Some(i) => return Err(out_of_range(i.to_string())),
                None if super::is_integer(t) => return Err(out_of_range(quote(t))),
                None => return Err(cut(bad_number("a vertex index", t, line))),
            };
            soup.polygon_vertices.push(i as u32);
        }
        // What follows the indices is a face colour, which a soup does not carry: nothing,
        // a colour map index, or three or four components.
        let mut colour = 0;
        for t in tokens {
            if super::parse_f32(t).is_none() {
                return Err(cut(bad_number("a colour value", t, line)));
            }
            colour += 1;
        }
        if colour > 4 {
            return Err(err(
                number,
                format!(
                    "face {f} has {colour} numbers after its {corners} vertex indices, \
                     expected at most 4 (a colour)"
                ),
            ));
        }
        let end = super::to_u32(soup.polygon_vertices.len(), path, "number of corners")?;
        soup.polygon_offsets.push(end);
    }
    Ok(())
}

/// The message for a malformed element on the line just read from `lines`: `message`,
/// unless that line is the file's last and more elements should follow (`more`), which
/// makes the file cut off inside `element` ("vertex 3 of 8"), whatever the cut left.
fn cut_short(lines: &Lines<'_>, more: bool, element: &str, message: String) -> String {
    if more && next_data(&mut lines.clone()).is_none() {
        format!("truncated file: {element} is incomplete")
    } else {
        message
    }
}

/// The next line that holds data, with its number and without its comment; blank and
/// comment lines are skipped.
fn next_data<'a>(lines: &mut Lines<'a>) -> Option<(usize, &'a [u8])> {
    lines.find_map(|(number, line)| {
        let line = match line.iter().position(|&b| b == b'#') {
            Some(hash) => &line[..hash],
            None => line,
        };
        Tokens::new(line).next().is_some().then_some((number, line))
    })
}

/// The values a header's prefixes put on each vertex line after `x y z`.
#[derive(Clone, Copy, Debug)]
struct VertexColumns {
    /// `ST`: a texture coordinate, two values.
    texture: bool,
    /// `C`: a colour, three or four values.
    colour: bool,
    /// `N`: a normal, three values.
    normal: bool,
}

impl VertexColumns {
    /// The fewest values a vertex line holds; a colour may add one more.
    fn least(self) -> usize {
        3 + 3 * usize::from(self.normal)
            + 3 * usize::from(self.colour)
            + 2 * usize::from(self.texture)
    }

    fn allows(self, values: usize) -> bool {
        values == self.least() || (self.colour && values == self.least() + 1)
    }

    /// The counts `allows` accepts, for a message.
    fn expected(self) -> String {
        if self.colour {
            format!("{} or {}", self.least(), self.least() + 1)
        } else {
            self.least().to_string()
        }
    }
}

/// Checks the header keyword, `[ST][C][N]OFF`, and returns the vertex values its prefixes
/// declare, or says why it is not one we read.
fn check_header(keyword: &[u8]) -> std::result::Result<VertexColumns, String> {
    let Some(prefix) = keyword.strip_suffix(b"OFF") else {
        return Err(format!("expected the OFF header, found {}", quote(keyword)));
    };
    let mut prefix = prefix;
    let mut strip = |p: &[u8]| match prefix.strip_prefix(p) {
        Some(rest) => {
            prefix = rest;
            true
        }
        None => false,
    };
    let columns = VertexColumns {
        texture: strip(b"ST"),
        colour: strip(b"C"),
        normal: strip(b"N"),
    };
    if prefix.is_empty() {
        Ok(columns)
    } else if prefix.ends_with(b"4") || prefix.ends_with(b"n") {
        Err(format!("{} is not a 3D OFF variant", quote(keyword)))
    } else {
        Err(format!("expected the OFF header, found {}", quote(keyword)))
    }
}

/// Writes `soup` as ASCII OFF, with `r g b` (0–255) after each face's indices when
/// face colours are given.
pub(super) fn write_to(
    w: &mut dyn Write,
    soup: &PolygonSoup,
    attributes: &Attributes,
) -> std::io::Result<()> {
    writeln!(w, "OFF")?;
    writeln!(w, "{} {} 0", soup.positions.len(), soup.num_polygons())?;
    for &p in &soup.positions {
        super::write_position(w, soup, p)?;
        writeln!(w)?;
    }
    for f in 0..soup.num_polygons() {
        let corners = soup.polygon(f);
        write!(w, "{}", corners.len())?;
        for v in corners {
            write!(w, " {v}")?;
        }
        if let Some(c) = attributes.face_colors.and_then(|c| c.get(f)) {
            write!(w, " {} {} {}", c[0], c[1], c[2])?;
        }
        w.write_all(b"\n")?;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::io::test_support::{ScratchDir, parse_failure};
    use crate::io::{Format, read_bytes, write_soup};
    use glam::Vec3;

    fn parse(text: &str) -> Result<PolygonSoup> {
        read_bytes(text.as_bytes(), Format::Off, Path::new("t.off"))
    }

    #[test]
    fn reads_polygons_comments_and_variants() {
        let soup = parse(
            "OFF\n# a comment\n\n5 2 0\n0 0 0\n1 0 0 # why not\n1 1 0\n0 1 0\n2 0 0\n\
             4 0 1 2 3\n3 1 4 2 255 0 0\n",
        )
        .unwrap();
        assert_eq!(soup.positions.len(), 5);
        assert_eq!(soup.polygon_offsets, vec![0, 4, 7]);
        assert_eq!(soup.polygon_vertices, vec![0, 1, 2, 3, 1, 4, 2]);
        let coff =
            parse("COFF 3 1 0\n0 0 0 255 0 0 255\n1 0 0 0 255 0 255\n0 1 0 1 1 1 1\n3 0 1 2\n")
                .unwrap();
        assert_eq!(coff.positions[1], Vec3::X);
        let noff =
            parse("NOFF\r\n3 1\r\n0 0 0 0 0 1\r\n1 0 0 0 0 1\r\n0 1 0 0 0 1\r\n3 0 1 2").unwrap();
        assert_eq!(noff.positions[2], Vec3::Y);
        assert_eq!(noff.polygon_vertices, vec![0, 1, 2]);
    }

    #[test]
    fn bad_input_names_file_line_and_problem() {
        let cases: &[(&str, Option<usize>, &str)] = &[
            (
                "OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 3\n",
                Some(6),
                "out of range",
            ),
            (
                "OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 -1\n",
                Some(6),
                "out of range",
            ),
            (
                "OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 99999999999999999999\n",
                Some(6),
                "face 0: vertex index \"99999999999999999999\" out of range (3 vertices)",
            ),
            (
                "OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n2 0 1\n",
                Some(6),
                "2 corners",
            ),
            (
                "OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n4 0 1 2\n",
                Some(6),
                "lists 3",
            ),
            (
                "OFF\n3 1 0\n0 0 0\n1 nan 0\n0 1 0\n3 0 1 2\n",
                Some(4),
                "non-finite",
            ),
            (
                "OFF\n3 1 0\n0 0 0\n1 -inf 0\n0 1 0\n3 0 1 2\n",
                Some(4),
                "non-finite",
            ),
            (
                "OFF\n3 1 0\n0 0 0\n1 0\n0 1 0\n3 0 1 2\n",
                Some(4),
                "2 coordinates",
            ),
            (
                "OFF\n3 2 0\n0.0 0.0 0.0\n1.0 0.0 0.0\n0.0 1.0 0.0\n3 0 1 2\n",
                Some(6),
                "1 of 2 faces",
            ),
            (
                "OFF\n3 1 0\n0.000000 0.000000 0.000000\n1.000000 0.000000 0.000000\n",
                Some(4),
                "2 of 3 vertices",
            ),
            (
                "OFF\n9 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n",
                Some(6),
                "vertex 3: 4 numbers on a vertex line, expected 3 for the \"OFF\" header; the \
                 header declares 9 vertices and 1 faces, one a line, but only 4 lines follow it",
            ),
            ("OFF\n9 1 0\n0 0 0\n", Some(2), "truncated"),
            ("OFF\n100000000000 1 0\n0 0 0\n", Some(2), "truncated"),
            ("OFF\n-3 1 0\n", Some(2), "vertex count"),
            ("OFF\n3\n", Some(2), "missing the face count"),
            ("OFF\n", Some(1), "missing the vertex and face counts"),
            ("PLY\n3 1 0\n", Some(1), "expected the OFF header"),
            ("4OFF\n3 1 0\n", Some(1), "not a 3D"),
            ("OFF BINARY\n3 1 0\n", Some(1), "binary OFF"),
            (
                "OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 x\n",
                Some(6),
                "found \"x\"",
            ),
            ("OFF\n3 1 0\n0 0 0\n\u{0}\u{1}\n", Some(4), "binary"),
        ];
        for &(text, line, problem) in cases {
            let (l, message) = parse_failure(parse(text));
            assert_eq!(l, line, "{text:?}: {message}");
            assert!(message.contains(problem), "{text:?}: {message}");
        }
        let err = parse("OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 3\n").unwrap_err();
        assert!(err.to_string().starts_with("t.off:6: "), "{err}");
    }

    /// The vertex lines of the tetrahedron that the fuzz cases below are made from.
    const TET_VERTICES: &str = "0 0 0\n1 0 0\n0 1 0\n0 0 1\n";

    #[test]
    fn faces_with_fewer_than_three_corners_are_named_not_called_truncated() {
        // From the fuzz cases off_count_1.off and off_count_zero.off: short face lines
        // once made the file look too small for its header.
        for (face, corners) in [("1 0", 1), ("0", 0)] {
            let text = format!("OFF\n4 4 0\n{TET_VERTICES}{face}\n3 0 1 3\n3 1 2 3\n3 0 3 2\n");
            let (line, message) = parse_failure(parse(&text));
            assert_eq!(line, Some(7), "{message}");
            assert_eq!(
                message,
                format!("face 0 has {corners} corners, at least 3 are needed")
            );
        }
        let (line, message) = parse_failure(parse("OFF\n3 1 0\n0\n0\n0\n3 0 1 2\n"));
        assert_eq!(line, Some(3));
        assert_eq!(message, "vertex 0 has 1 coordinates, expected 3");
    }

    #[test]
    fn a_file_cut_inside_an_element_is_called_truncated() {
        // The m341_trunc_*.off cases: cut at arbitrary bytes, so the last line is partial.
        let cases: &[(&str, usize, &str)] = &[
            (
                "OFF\n3 1\n0 0 0\n1 0 0\n0 1",
                5,
                "truncated file: vertex 2 of 3 is incomplete",
            ),
            (
                "OFF\n3 1\n0 0 0\n1 0 0\n0 1.",
                5,
                "truncated file: vertex 2 of 3 is incomplete",
            ),
            (
                "OFF\n3 3\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n3 0",
                7,
                "truncated file: face 1 of 3 is incomplete",
            ),
            // The last element cut short cannot be told from a malformed one.
            (
                "OFF\n3 2\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n3 0",
                7,
                "face 1 declares 3 corners but lists 1",
            ),
            // Too many values is never a cut.
            (
                "OFF\n3 1\n0 0 0 1 0 0 0 1 0 3 0 1 2",
                3,
                "vertex 0: 13 numbers on a vertex line",
            ),
        ];
        for &(text, line, problem) in cases {
            let (l, message) = parse_failure(parse(text));
            assert_eq!(l, Some(line), "{text:?}: {message}");
            assert!(message.contains(problem), "{text:?}: {message}");
        }
    }

    #[test]
    fn one_vertex_and_one_face_a_line() {
        // x_off_one_line_data.off: every vertex on one line, every face on the next.
        let (line, message) = parse_failure(parse(
            "OFF\n4 4 6\n0 0 0 1 0 0 0 1 0 0 0 1\n3 0 2 1 3 0 1 3 3 1 2 3 3 0 3 2\n",
        ));
        assert_eq!(line, Some(3));
        assert_eq!(
            message,
            "vertex 0: 12 numbers on a vertex line, expected 3 for the \"OFF\" header; the \
             header declares 4 vertices and 4 faces, one a line, but only 2 lines follow it"
        );
        let cases: &[(&str, usize, &str)] = &[
            (
                "COFF\n3 1\n0 0 0\n1 0 0 9 9 9\n0 1 0 9 9 9\n3 0 1 2\n",
                3,
                "3 numbers on a vertex line, expected 6 or 7",
            ),
            (
                "NOFF\n3 1\n0 0 0 0 0 1 0\n1 0 0 0 0 1\n0 1 0 0 0 1\n3 0 1 2\n",
                3,
                "7 numbers on a vertex line, expected 6",
            ),
            (
                "STCNOFF\n3 1\n0 0 0\n0 0 0\n0 0 0\n3 0 1 2\n",
                3,
                "expected 11 or 12",
            ),
            (
                "OFF\n3 1\n0 0 0 x\n1 0 0\n0 1 0\n3 0 1 2\n",
                3,
                "expected a number, found \"x\"",
            ),
            (
                "OFF\n3 1\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2 3 0 2 1 3 1 2 0\n",
                6,
                "face 0 has 8 numbers after its 3 vertex indices, expected at most 4 (a colour)",
            ),
            (
                "OFF\n3 1\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2 red\n",
                6,
                "expected a colour value, found \"red\"",
            ),
            // x_off_all_one_line.off
            (
                "OFF 4 4 6 0 0 0 1 0 0 0 1 0 0 0 1 3 0 2 1 3 0 1 3 3 1 2 3 3 0 3 2\n",
                1,
                "unexpected \"0\" after the vertex, face and edge counts",
            ),
            ("OFF\n3 1 x\n", 2, "expected an edge count, found \"x\""),
        ];
        for &(text, line, problem) in cases {
            let (l, message) = parse_failure(parse(text));
            assert_eq!(l, Some(line), "{text:?}: {message}");
            assert!(message.contains(problem), "{text:?}: {message}");
        }
        // What the variants allow: colours of 3 or 4 values (ints or floats) after a
        // face's indices or a COFF vertex, normals for NOFF, texture coordinates for ST.
        let soup = parse(
            "STCNOFF\n3 2\n0 0 0 0 0 1 1 0 0 0.5 0.5\n1 0 0 0 0 1 1 0 0 1 0.5 0.5\n\
             0 1 0 0 0 1 1 0 0 1 0.5 0.5\n3 0 1 2 255 0 0\n3 0 2 1 1.0 0.0 0.0 1.0\n",
        )
        .unwrap();
        assert_eq!(soup.positions, vec![Vec3::ZERO, Vec3::X, Vec3::Y]);
        assert_eq!(soup.polygon_vertices, vec![0, 1, 2, 0, 2, 1]);
    }

    #[test]
    fn data_after_the_declared_faces_is_an_error() {
        // off_more_faces_than_header.off: four face lines, two declared.
        let text = format!("OFF\n4 2 0\n{TET_VERTICES}3 0 2 1\n3 0 1 3\n3 1 2 3\n3 0 3 2\n");
        let (line, message) = parse_failure(parse(&text));
        assert_eq!(line, Some(9));
        assert_eq!(message, "data after the 2 faces the header declares");
        // Blank lines and comments after the faces are not data.
        let text = format!("OFF\n\n4 2 0\n\n{TET_VERTICES}\n3 0 2 1\n3 0 1 3 # c\n\n# end\n  \n");
        assert_eq!(parse(&text).unwrap().num_polygons(), 2);
    }

    #[test]
    fn a_byte_order_mark_before_the_header_is_skipped() {
        // bom.off
        let text = format!("\u{feff}OFF\n4 1 0\n{TET_VERTICES}3 0 2 1\n");
        assert_eq!(parse(&text).unwrap().polygon_vertices, vec![0, 2, 1]);
    }

    #[test]
    fn coordinates_beyond_single_precision_are_named() {
        let (line, message) = parse_failure(parse("OFF\n3 1\n0 0 0\n1e308 0 0\n0 1 0\n3 0 1 2\n"));
        assert_eq!(line, Some(4));
        assert_eq!(
            message,
            "coordinate \"1e308\" is beyond single precision (largest magnitude 3.4e38)"
        );
    }

    #[test]
    fn write_then_read_keeps_polygons_and_colours() {
        let dir = ScratchDir::new();
        let path = dir.path().join("out.off");
        let mut soup = PolygonSoup {
            positions: vec![
                Vec3::new(0.1, 0.2, 0.3),
                Vec3::new(-1.0, 1e-9, 7.5e8),
                Vec3::new(1.0, 1.0, 0.0),
                Vec3::new(0.0, 1.0, f32::MIN_POSITIVE),
            ],
            ..Default::default()
        };
        soup.push_polygon(&[0, 1, 2, 3]);
        soup.push_polygon(&[3, 2, 1]);
        let colors = [[1, 2, 3], [250, 0, 9]];
        write_soup(
            &path,
            &soup,
            &Attributes {
                face_colors: Some(&colors),
            },
        )
        .unwrap();
        assert_eq!(crate::io::read(&path).unwrap(), soup);
        let text = std::fs::read_to_string(&path).unwrap();
        assert!(
            text.contains("\n4 0 1 2 3 1 2 3\n3 3 2 1 250 0 9\n"),
            "{text}"
        );
    }

    #[test]
    fn all_benchmark_meshes_read() {
        let folder = Path::new(concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/../../../shared/data/psb-dev/off"
        ));
        let Ok(entries) = std::fs::read_dir(folder) else {
            assert!(
                std::env::var_os("CI").is_none(),
                "{}: the benchmark slice is missing under CI",
                folder.display()
            );
            println!("skipped: {} is absent (CI unset)", folder.display());
            return;
        };
        let mut count = 0;
        for entry in entries {
            let path = entry.unwrap().path();
            if path.extension().is_some_and(|e| e == "off") {
                let soup = crate::io::read(&path).unwrap_or_else(|e| panic!("{e}"));
                assert!(soup.num_polygons() > 0, "{}", path.display());
                count += 1;
            }
        }
        assert_eq!(count, 38);
    }
}
