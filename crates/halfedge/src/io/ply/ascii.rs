//! The ASCII body: one element a line, as the format's reference reader reads it. Each
//! value is checked against its declared type; errors name the line.

use super::PROGRESS_ROWS;
use super::header::{Element, Header, Property, Scalar};
use super::polygons::{ListError, Polygons, read_index_list};
use super::target::{Surface, Target, VertexLayout};
use crate::error::{Error, Result};
use crate::io::{Frame, Lines, Tokens, parse_error, quote};
use crate::soup::PolygonSoup;
use glam::{Vec2, Vec3};
use std::path::Path;

impl Scalar {
    /// An ASCII token of this integer type, or what is wrong with it; `what` names the
    /// property in that message (built only when there is one).
    pub(super) fn ascii_int(
        self,
        token: &[u8],
        what: impl FnOnce() -> String,
    ) -> std::result::Result<i64, String> {
        let (lo, hi) = self.range().unwrap_or((i64::MIN, i64::MAX));
        let out_of_range = |value: String, what: String| {
            format!(
                "{value} is out of range for {what} ({}, {lo} to {hi})",
                self.name()
            )
        };
        match crate::io::parse_i64(token) {
            Some(v) if (lo..=hi).contains(&v) => Ok(v),
            Some(v) => Err(out_of_range(v.to_string(), what())),
            None if crate::io::is_integer(token) => Err(out_of_range(quote(token), what())),
            None => Err(format!(
                "expected an integer for {} ({}), found {}",
                what(),
                self.name(),
                quote(token)
            )),
        }
    }
}

/// The next line of an ASCII body that holds anything; blank lines are skipped.
fn next_row<'a>(lines: &mut Lines<'a>) -> Option<(usize, &'a [u8])> {
    lines.find(|(_, line)| Tokens::new(line).next().is_some())
}

/// Reads an ASCII body, one element a line as the format has it; `lines` continues after
/// the `end_header` line.
pub(super) fn read_ascii(
    mut lines: Lines<'_>,
    header: &Header,
    target: &Target,
    soup: &mut PolygonSoup,
    path: &Path,
    progress: &mut dyn FnMut(usize),
) -> Result<()> {
    let elements = &header.elements;
    let mut polygons = Polygons::new(soup, target.vertex_count);
    let mut frame = Frame::default();
    let mut last_line = header.end_line;
    for (e, element) in elements.iter().enumerate() {
        // A row without properties is an empty line, which blank-line skipping has
        // already made nothing; counting through such rows could take forever.
        if element.properties.is_empty() {
            continue;
        }
        let name = String::from_utf8_lossy(element.name);
        for row in 0..element.count {
            if row % PROGRESS_ROWS == 0 {
                progress(lines.offset());
            }
            let (number, line) = next_row(&mut lines).ok_or_else(|| {
                parse_error(
                    path,
                    Some(last_line),
                    format!(
                        "truncated file: {row} of {} '{name}' elements, then the file ends",
                        element.count
                    ),
                )
            })?;
            last_line = number;
            let place = Place {
                path,
                name: &name,
                row,
                count: element.count,
                number,
                rest: &lines,
            };
            let vertex = read_row(&place, line, element, e, target, &mut polygons)?;
            if e == target.vertex {
                let p = frame.place_text(Vec3::from(vertex.position), vertex.text);
                polygons.soup.positions.push(p);
                if target.layout.uv.is_some() {
                    polygons.soup.uvs.push(Vec2::from(vertex.uv));
                }
            }
        }
    }
    if let Some((number, _)) = next_row(&mut lines) {
        let last = elements.last().map_or(&b""[..], |e| e.name);
        return Err(parse_error(
            path,
            Some(number),
            format!(
                "data after the {} '{}' elements the header declares",
                elements.last().map_or(0, |e| e.count),
                String::from_utf8_lossy(last)
            ),
        ));
    }
    polygons.soup.origin = frame.origin();
    Ok(())
}

/// Where an ASCII row is, for its messages: the file, its element's name and row count,
/// its row and line, and the lines after it.
struct Place<'a> {
    path: &'a Path,
    name: &'a str,
    row: u64,
    count: u64,
    number: usize,
    rest: &'a Lines<'a>,
}

impl Place<'_> {
    /// `message` at the row's line.
    fn error(&self, message: String) -> Error {
        parse_error(self.path, Some(self.number), message)
    }

    /// What is wrong with a value of the row.
    fn bad_value(&self, message: String) -> Error {
        self.error(format!("{} {}: {message}", self.name, self.row))
    }

    /// The row's line ends before the value `what` says: a short last line is a file cut
    /// off; a short line before others, a bad row.
    fn ends_early(&self, what: String) -> Error {
        let (name, row) = (self.name, self.row);
        if next_row(&mut self.rest.clone()).is_none() {
            self.error(format!(
                "truncated file: {name} {row} of {} is incomplete",
                self.count
            ))
        } else {
            self.error(format!("{name} {row}: the line ends {what}"))
        }
    }
}

/// A vertex row's values of interest: the position, with the tokens it was read from
/// (which place it in the frame), and the texture coordinate.
#[derive(Default)]
struct TextVertex<'l> {
    position: [f32; 3],
    text: [&'l [u8]; 3],
    uv: [f32; 2],
}

/// Reads the row `line` of element `e`, each value checked against its type: the vertex
/// element's values of interest come back, an index list goes into `polygons`, and
/// nothing may follow the values the header declares.
fn read_row<'l>(
    place: &Place,
    line: &'l [u8],
    element: &Element,
    e: usize,
    target: &Target,
    polygons: &mut Polygons,
) -> Result<TextVertex<'l>> {
    let mut tokens = Tokens::new(line);
    let mut vertex = TextVertex::default();
    for (i, (property, p)) in element.properties.iter().enumerate() {
        let t = tokens
            .next()
            .ok_or_else(|| place.ends_early(format!("before {}", quote(property))))?;
        match *p {
            Property::Scalar(s) if e == target.vertex => {
                let value = (t, line);
                vertex_value(place, value, (i, property, s), &target.layout, &mut vertex)?;
            }
            Property::Scalar(_) => {}
            Property::List { count, item } => {
                let types = (count, item);
                let surface = target.surface(e, i);
                read_list(place, &mut tokens, t, (property, types), surface, polygons)?;
            }
        }
    }
    if let Some(t) = tokens.next() {
        return Err(place.bad_value(format!(
            "unexpected {} after the values the header declares",
            quote(t)
        )));
    }
    Ok(vertex)
}

/// Keeps the token `t` of `line`, the value of vertex scalar property `i` (`property`, of
/// type `s`), in `vertex` where it is a coordinate or a texture coordinate, parsed as its
/// type says.
fn vertex_value<'l>(
    place: &Place,
    (t, line): (&'l [u8], &[u8]),
    (i, property, s): (usize, &[u8], Scalar),
    layout: &VertexLayout,
    vertex: &mut TextVertex<'l>,
) -> Result<()> {
    let axis = layout.xyz.iter().position(|&a| a == i);
    let k = layout.uv.and_then(|uv| uv.iter().position(|&a| a == i));
    let what = match (axis, k) {
        (Some(_), _) => "coordinate",
        (_, Some(_)) => "texture coordinate",
        _ => return Ok(()),
    };
    let value = if s.is_integer() {
        s.ascii_int(t, || quote(property))
            .map_err(|m| place.bad_value(m))? as f32
    } else {
        crate::io::parse_coordinate(t, line, what).map_err(|m| place.bad_value(m))?
    };
    match (axis, k) {
        (Some(a), _) => (vertex.position[a], vertex.text[a]) = (value, t),
        (_, Some(k)) => vertex.uv[k] = value,
        _ => {}
    }
    Ok(())
}

/// Reads a list property (`property`, of `count` and `item` types) whose length is the
/// token `t`: its items follow in `tokens` and go into `polygons` as `surface` says (those
/// of a list the surface does not need are counted, not parsed).
fn read_list(
    place: &Place,
    tokens: &mut Tokens<'_>,
    t: &[u8],
    (property, (count, item)): (&[u8], (Scalar, Scalar)),
    surface: Option<Surface>,
    polygons: &mut Polygons,
) -> Result<()> {
    let n = count
        .ascii_int(t, || format!("the length of {}", quote(property)))
        .map_err(|m| place.bad_value(m))?;
    let items = move |n: usize| {
        Ok((0..n).map(move |c| {
            let t = tokens.next().ok_or_else(|| {
                place.ends_early(format!("after {c} of the {n} {}", quote(property)))
            })?;
            match surface {
                Some(_) => item
                    .ascii_int(t, || quote(property))
                    .map_err(|m| place.bad_value(m)),
                None => Ok(0),
            }
        }))
    };
    read_index_list(polygons, surface, n, items, place.path).map_err(|e| match e {
        ListError::Source(e) | ListError::Soup(e) => e,
        ListError::Row(m) => place.bad_value(m),
        ListError::FewCorners(n) => place.error(format!(
            "face {} has {n} corners, at least 3 are needed",
            place.row
        )),
    })
}

#[cfg(test)]
mod tests {
    use super::super::tests::{TRIANGLE_HEADER, check_square, parse};
    use crate::io::test_support::parse_failure;
    use glam::Vec3;

    #[test]
    fn ascii_with_extra_properties_and_elements() {
        let text = "ply\nformat ascii 1.0\nobj_info x\nelement vertex 4\nproperty float x\n\
                    property float y\nproperty int z\nproperty float u\nproperty float v\n\
                    element material 1\nproperty list uchar int junk\nelement face 2\n\
                    property list uchar int vertex_indices\nproperty uchar red\nend_header\n\
                    0 0 0 0 0.5\n1 0 0 0.25 0.5\n1 1 -2 0.5 0.5\n0 1 0 0.75 0.5\n\
                    2 5 6\n3 0 1 2 255\n4 0 2 3 1 0\n";
        check_square(&parse(text.as_bytes()).unwrap());
    }

    #[test]
    fn ascii_errors_name_the_line() {
        let head = "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\n\
                    property float z\nelement face 1\nproperty list uchar int vertex_indices\n\
                    end_header\n";
        let cases: &[(&str, usize, &str)] = &[
            (
                "0 0 0\n1 0 0\n0 1 0\n3 0 1 3\n",
                13,
                "vertex index 3 out of range",
            ),
            ("0 0 0\n1 0 0\n0 1 0\n2 0 1\n", 13, "2 corners"),
            ("0 0 0\n1 nan 0\n0 1 0\n3 0 1 2\n", 11, "non-finite"),
            ("0 0 0\n1 x 0\n0 1 0\n3 0 1 2\n", 11, "found \"x\""),
            (
                "0 0 0\n1 0 0\n0 1 0\n3 0 1\n",
                13,
                "truncated file: face 0 of 1",
            ),
            (
                "0 0 0\n1 0 0\n",
                9,
                "truncated file: the header declares 3 vertices",
            ),
        ];
        for &(body, line, problem) in cases {
            let (l, message) = parse_failure(parse(format!("{head}{body}").as_bytes()));
            assert_eq!(l, Some(line), "{body:?}: {message}");
            assert!(message.contains(problem), "{body:?}: {message}");
        }
    }

    #[test]
    fn ascii_rows_are_lines_and_nothing_follows_the_last() {
        let cases: &[(&str, usize, &str)] = &[
            // x_ply_extra_token.ply
            (
                "0 0 0\n1 0 0\n0 1 0\n3 0 1 2 extra\n",
                13,
                "face 0: unexpected \"extra\" after the values the header declares",
            ),
            (
                "0 0 0\n1 0 0 7\n0 1 0\n3 0 1 2\n",
                11,
                "vertex 1: unexpected \"7\" after the values the header declares",
            ),
            // ply_fewer_faces_declared.ply, cut down to the triangle.
            (
                "0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n3 0 2 1\n",
                14,
                "data after the 1 'face' elements the header declares",
            ),
            // x_ply_data_one_line.ply
            (
                "0 0 0 1 0 0 0 1 0 3 0 1 2\n",
                10,
                "vertex 0: unexpected \"1\" after the values the header declares",
            ),
            (
                "0 0 0\n1 0\n0 1 0\n3 0 1 2\n",
                11,
                "vertex 1: the line ends before \"z\"",
            ),
            (
                "0 0 0\n1 0 0\n0 1 0\n3 0 1\n3 0 1 2\n",
                13,
                "face 0: the line ends after 2 of the 3 \"vertex_indices\"",
            ),
            // A row is one line: one wrapped onto the next is a short row.
            (
                "0 0 0\n1 0 0\n0 1 0\n3 0 1\n2\n",
                13,
                "face 0: the line ends after 2 of the 3 \"vertex_indices\"",
            ),
        ];
        for &(body, line, problem) in cases {
            let (l, message) = parse_failure(parse(format!("{TRIANGLE_HEADER}{body}").as_bytes()));
            assert_eq!(l, Some(line), "{body:?}: {message}");
            assert!(message.contains(problem), "{body:?}: {message}");
        }
        // Blank lines between and after rows are not data.
        let soup =
            parse(format!("{TRIANGLE_HEADER}0 0 0\n\n1 0 0\n0 1 0\n3 0 1 2\n\n \n").as_bytes())
                .unwrap();
        assert_eq!(soup.polygon_vertices, vec![0, 1, 2]);
    }

    #[test]
    fn ascii_values_must_fit_their_declared_type() {
        let uchar_xyz = TRIANGLE_HEADER.replace("float", "uchar");
        let uchar_index = TRIANGLE_HEADER.replace("uchar int", "uchar uchar");
        let double_xyz = TRIANGLE_HEADER.replace("float", "double");
        let cases: &[(&str, &str, usize, &str)] = &[
            // x_ply_uchar_coord_overflow.ply
            (
                &uchar_xyz,
                "0 0 0\n1 0 0\n0 1 300\n3 0 1 2\n",
                12,
                "vertex 2: 300 is out of range for \"z\" (uchar, 0 to 255)",
            ),
            (
                &uchar_xyz,
                "0 0 0\n1 0 0\n0 1 -1\n3 0 1 2\n",
                12,
                "vertex 2: -1 is out of range for \"z\" (uchar, 0 to 255)",
            ),
            (
                &uchar_xyz,
                "0 0 0\n1.5 0 0\n0 1 0\n3 0 1 2\n",
                11,
                "vertex 1: expected an integer for \"x\" (uchar), found \"1.5\"",
            ),
            // x_ply_uchar_overflow_count.ply
            (
                TRIANGLE_HEADER,
                "0 0 0\n1 0 0\n0 1 0\n300 0 1 2\n",
                13,
                "face 0: 300 is out of range for the length of \"vertex_indices\" (uchar, 0 to 255)",
            ),
            // x_ply_uchar_overflow_idx.ply
            (
                &uchar_index,
                "0 0 0\n1 0 0\n0 1 0\n3 0 1 300\n",
                13,
                "face 0: 300 is out of range for \"vertex_indices\" (uchar, 0 to 255)",
            ),
            (
                TRIANGLE_HEADER,
                "0 0 0\n1 1e39 0\n0 1 0\n3 0 1 2\n",
                11,
                "vertex 1: coordinate \"1e39\" is beyond single precision",
            ),
            (
                &double_xyz,
                "0 0 0\n1 1e308 0\n0 1 0\n3 0 1 2\n",
                11,
                "vertex 1: coordinate \"1e308\" is beyond single precision",
            ),
            (
                &double_xyz,
                "0 0 0\n1 1e400 0\n0 1 0\n3 0 1 2\n",
                11,
                "vertex 1: non-finite coordinate \"1e400\"",
            ),
        ];
        for &(header, body, line, problem) in cases {
            let (l, message) = parse_failure(parse(format!("{header}{body}").as_bytes()));
            assert_eq!(l, Some(line), "{body:?}: {message}");
            assert!(message.contains(problem), "{body:?}: {message}");
        }
        let soup =
            parse(format!("{uchar_xyz}0 0 0\n255 0 0\n0 1 0\n3 0 1 2\n").as_bytes()).unwrap();
        assert_eq!(soup.positions[1], Vec3::new(255.0, 0.0, 0.0));
    }
}
