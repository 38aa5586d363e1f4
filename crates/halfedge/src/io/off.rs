//! Object File Format (OFF), ASCII: a header, vertex count line, one vertex a line and
//! one polygon a line.

use super::{Attributes, Lines, Tokens, bad_number, check_text, parse_error, quote, read_point};
use crate::error::Result;
use crate::soup::PolygonSoup;
use std::io::Write;
use std::path::Path;

/// Parses an OFF file's contents; `path` names it in errors.
///
/// Accepts the `OFF` header with the prefixes `ST`, `C` and `N` (texture, colour and
/// normal values after each vertex's coordinates are ignored), counts on the header line
/// or the next, `#` comments, polygons of any size, and per-face colour values after a
/// polygon's indices (ignored). Rejects `4OFF`/`nOFF` (not 3D) and binary OFF.
pub fn read(bytes: &[u8], path: &Path) -> Result<PolygonSoup> {
    check_text(bytes, path)?;
    let err = |line, message: String| parse_error(path, Some(line), message);
    let mut lines = Lines::new(bytes);
    // Data lines with comments removed; blank lines are skipped.
    let mut next_data = move || -> Option<(usize, &[u8], usize)> {
        loop {
            let offset = lines.offset();
            let (number, line) = lines.next()?;
            let line = match line.iter().position(|&b| b == b'#') {
                Some(hash) => &line[..hash],
                None => line,
            };
            if Tokens::new(line).next().is_some() {
                return Some((number, line, offset));
            }
        }
    };

    let Some((number, header, _)) = next_data() else {
        return Err(parse_error(path, None, "empty file"));
    };
    let mut tokens = Tokens::new(header);
    let keyword = tokens.next().unwrap_or_default();
    check_header(keyword).map_err(|m| err(number, m))?;
    if tokens.clone().next() == Some(b"BINARY") {
        return Err(err(number, "binary OFF is not supported".into()));
    }
    // The counts may follow the keyword on the same line.
    let (count_line, count_text, counts_end) = if tokens.clone().next().is_some() {
        (number, tokens.remainder(), 0)
    } else {
        let (n, line, offset) =
            next_data().ok_or_else(|| err(number, "missing the vertex and face counts".into()))?;
        (n, line, offset + line.len())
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
    // Every vertex line holds at least "0 0 0" and every face "3 0 1 2", and all but the
    // last line end in a terminator: a count beyond that is a corrupt or truncated file,
    // caught before it sizes an allocation.
    let remaining = (bytes.len() - counts_end.min(bytes.len())) as u128;
    let needed = 6 * num_vertices as u128 + 8 * num_faces as u128;
    if needed > remaining + 1 {
        return Err(err(
            count_line,
            format!(
                "truncated file: the header declares {num_vertices} vertices and \
                 {num_faces} faces, which need at least {} bytes, but only {remaining} follow",
                needed - 1
            ),
        ));
    }
    let vertex_count = super::to_u32(num_vertices, path, "number of vertices")?;

    let mut soup = PolygonSoup {
        positions: Vec::with_capacity(num_vertices),
        polygon_offsets: Vec::with_capacity(num_faces + 1),
        polygon_vertices: Vec::with_capacity(3 * num_faces),
        ..Default::default()
    };
    soup.polygon_offsets.push(0);
    let mut last_line = count_line;
    for v in 0..num_vertices {
        let (number, line, _) = next_data().ok_or_else(|| {
            err(
                last_line,
                format!("truncated file: {v} of {num_vertices} vertices, then the file ends"),
            )
        })?;
        last_line = number;
        let mut tokens = Tokens::new(line);
        let p = read_point(&mut tokens, line, Some(v)).map_err(|m| err(number, m))?;
        soup.positions.push(p);
    }
    for f in 0..num_faces {
        let (number, line, _) = next_data().ok_or_else(|| {
            err(
                last_line,
                format!("truncated file: {f} of {num_faces} faces, then the file ends"),
            )
        })?;
        last_line = number;
        let mut tokens = Tokens::new(line);
        let t = tokens.next().unwrap_or_default();
        let corners = super::parse_i64(t)
            .ok_or_else(|| err(number, bad_number("a corner count", t, line)))?;
        if corners < 3 {
            return Err(err(
                number,
                format!("face {f} has {corners} corners, at least 3 are needed"),
            ));
        }
        for c in 0..corners {
            let t = tokens.next().ok_or_else(|| {
                err(
                    number,
                    format!("face {f} declares {corners} corners but lists {c}"),
                )
            })?;
            let i = super::parse_i64(t)
                .ok_or_else(|| err(number, bad_number("a vertex index", t, line)))?;
            if !(0..i64::from(vertex_count)).contains(&i) {
                return Err(err(
                    number,
                    format!("face {f}: vertex index {i} out of range ({num_vertices} vertices)"),
                ));
            }
            soup.polygon_vertices.push(i as u32);
        }
        // Whatever follows the indices is a face colour, which a soup does not carry.
        let end = super::to_u32(soup.polygon_vertices.len(), path, "number of corners")?;
        soup.polygon_offsets.push(end);
    }
    Ok(soup)
}

/// Checks the header keyword: `[ST][C][N]OFF`, or says why it is not one we read.
fn check_header(keyword: &[u8]) -> std::result::Result<(), String> {
    let Some(prefix) = keyword.strip_suffix(b"OFF") else {
        return Err(format!("expected the OFF header, found {}", quote(keyword)));
    };
    let prefix = prefix.strip_prefix(b"ST").unwrap_or(prefix);
    let prefix = prefix.strip_prefix(b"C").unwrap_or(prefix);
    let prefix = prefix.strip_prefix(b"N").unwrap_or(prefix);
    if prefix.is_empty() {
        Ok(())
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
    // `{}` on f32 prints the shortest text that reads back to the same value.
    for p in &soup.positions {
        writeln!(w, "{} {} {}", p.x, p.y, p.z)?;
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
                Some(2),
                "truncated",
            ),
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
            println!("skipped: {} is absent", folder.display());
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
