//! Writing PLY: binary little-endian (the default, [`crate::io::write()`]) or ASCII, with
//! per-vertex texture coordinates when the soup's are per vertex and per-face colours
//! when given.

use crate::error::Result;
use crate::io::Attributes;
use crate::soup::PolygonSoup;
use glam::Vec2;
use std::io::Write;
use std::path::Path;

/// Per-vertex texture coordinates, when every corner of a vertex has the same one
/// (PLY stores them per vertex); `None` otherwise or without uvs.
fn vertex_uvs(soup: &PolygonSoup) -> Option<Vec<Vec2>> {
    let corners = soup.polygon_uvs.as_ref()?;
    let mut uvs: Vec<Option<Vec2>> = vec![None; soup.positions.len()];
    for (&v, &t) in soup.polygon_vertices.iter().zip(corners) {
        let t = soup.uvs[t as usize];
        match &mut uvs[v as usize] {
            slot @ None => *slot = Some(t),
            Some(old) if *old == t => {}
            Some(_) => return None,
        }
    }
    Some(uvs.into_iter().map(Option::unwrap_or_default).collect())
}

/// What a file stores beside the positions and polygons, the same in both encodings.
struct Contents<'a> {
    /// Per-vertex texture coordinates, when the soup's are per vertex.
    uvs: Option<Vec<Vec2>>,
    colors: Option<&'a [[u8; 3]]>,
    /// Whether a polygon has more than 255 corners, which makes the count an `int`.
    wide: bool,
}

impl<'a> Contents<'a> {
    fn new(soup: &PolygonSoup, attributes: &Attributes<'a>) -> Self {
        Contents {
            uvs: vertex_uvs(soup),
            colors: attributes.face_colors,
            wide: max_corners(soup) > usize::from(u8::MAX),
        }
    }

    /// Writes the header, the same in both encodings but for `format`.
    fn write_header(
        &self,
        w: &mut dyn Write,
        format: &str,
        soup: &PolygonSoup,
    ) -> std::io::Result<()> {
        writeln!(w, "ply\nformat {format} 1.0\ncomment written by meshseg")?;
        writeln!(w, "element vertex {}", soup.positions.len())?;
        // A far soup's positions are written in f64, origin added, as the input held them.
        let coordinate = if soup.origin == glam::DVec3::ZERO {
            "float"
        } else {
            "double"
        };
        for axis in ["x", "y", "z"] {
            writeln!(w, "property {coordinate} {axis}")?;
        }
        if self.uvs.is_some() {
            writeln!(w, "property float s\nproperty float t")?;
        }
        writeln!(w, "element face {}", soup.num_polygons())?;
        let count_type = if self.wide { "int" } else { "uchar" };
        writeln!(w, "property list {count_type} int vertex_indices")?;
        if self.colors.is_some() {
            writeln!(
                w,
                "property uchar red\nproperty uchar green\nproperty uchar blue"
            )?;
        }
        writeln!(w, "end_header")
    }
}

fn max_corners(soup: &PolygonSoup) -> usize {
    soup.polygon_offsets
        .windows(2)
        .map(|w| (w[1] - w[0]) as usize)
        .max()
        .unwrap_or(0)
}

/// Writes `soup` as binary little-endian PLY, with `red green blue` face properties when
/// face colours are given and `s t` vertex properties when the soup's texture
/// coordinates are per vertex (corner uvs that differ at a vertex are not stored).
pub(in crate::io) fn write_binary_to(
    w: &mut dyn Write,
    soup: &PolygonSoup,
    attributes: &Attributes,
) -> std::io::Result<()> {
    let contents = Contents::new(soup, attributes);
    contents.write_header(w, "binary_little_endian", soup)?;
    let Contents { uvs, colors, wide } = contents;
    let mut row = Vec::with_capacity(64);
    let far = soup.origin != glam::DVec3::ZERO;
    for (v, p) in soup.positions.iter().enumerate() {
        row.clear();
        if far {
            for x in (soup.origin + p.as_dvec3()).to_array() {
                row.extend_from_slice(&x.to_le_bytes());
            }
        } else {
            for x in p.to_array() {
                row.extend_from_slice(&x.to_le_bytes());
            }
        }
        if let Some(uvs) = &uvs {
            row.extend_from_slice(&uvs[v].x.to_le_bytes());
            row.extend_from_slice(&uvs[v].y.to_le_bytes());
        }
        w.write_all(&row)?;
    }
    for f in 0..soup.num_polygons() {
        row.clear();
        let corners = soup.polygon(f);
        if wide {
            row.extend_from_slice(&(corners.len() as u32).to_le_bytes());
        } else {
            // `wide` is false: every polygon has at most 255 corners.
            row.push(corners.len() as u8);
        }
        for &v in corners {
            row.extend_from_slice(&v.to_le_bytes());
        }
        if let Some(c) = colors.and_then(|c| c.get(f)) {
            row.extend_from_slice(c);
        }
        w.write_all(&row)?;
    }
    Ok(())
}

/// Writes `soup` as ASCII PLY; see [`write_binary_to`] for what is stored.
fn write_ascii_to(
    w: &mut dyn Write,
    soup: &PolygonSoup,
    attributes: &Attributes,
) -> std::io::Result<()> {
    let contents = Contents::new(soup, attributes);
    contents.write_header(w, "ascii", soup)?;
    let Contents { uvs, colors, .. } = contents;
    for (v, &p) in soup.positions.iter().enumerate() {
        crate::io::write_position(w, soup, p)?;
        if let Some(uvs) = &uvs {
            write!(w, " {} {}", uvs[v].x, uvs[v].y)?;
        }
        w.write_all(b"\n")?;
    }
    for f in 0..soup.num_polygons() {
        let corners = soup.polygon(f);
        write!(w, "{}", corners.len())?;
        for v in corners {
            write!(w, " {v}")?;
        }
        if let Some(c) = colors.and_then(|c| c.get(f)) {
            write!(w, " {} {} {}", c[0], c[1], c[2])?;
        }
        w.write_all(b"\n")?;
    }
    Ok(())
}

/// Writes `soup` to `path` as ASCII PLY (the default, [`crate::io::write()`], is binary),
/// atomically, with the same properties as the binary writer.
pub fn write_ascii_soup(path: &Path, soup: &PolygonSoup, attributes: &Attributes) -> Result<()> {
    crate::io::check_colors(path, soup, attributes)?;
    crate::io::write_atomically(path, |w| write_ascii_to(w, soup, attributes))
}
#[cfg(test)]
mod tests {
    use super::*;
    use crate::io::test_support::ScratchDir;
    use crate::io::write_soup;
    use glam::Vec3;

    #[test]
    fn write_then_read_binary_and_ascii() {
        let dir = ScratchDir::new();
        let mut soup = PolygonSoup {
            positions: vec![
                Vec3::new(0.1, 0.2, 0.3),
                Vec3::X,
                Vec3::new(1.0, 1.0, -1e-30),
                Vec3::Y,
            ],
            uvs: vec![Vec2::ZERO, Vec2::X, Vec2::ONE, Vec2::Y],
            ..Default::default()
        };
        soup.push_polygon(&[0, 1, 2, 3]);
        soup.push_polygon(&[2, 1, 0]);
        soup.polygon_uvs = Some(soup.polygon_vertices.clone());
        let colors = [[10, 20, 30], [40, 50, 60]];
        let attributes = Attributes {
            face_colors: Some(&colors),
        };
        let binary = dir.path().join("b.ply");
        write_soup(&binary, &soup, &attributes).unwrap();
        assert_eq!(crate::io::read(&binary).unwrap(), soup);
        let bytes = std::fs::read(&binary).unwrap();
        assert!(bytes.ends_with(&[3, 2, 0, 0, 0, 1, 0, 0, 0, 0, 0, 0, 0, 40, 50, 60]));
        let ascii = dir.path().join("a.ply");
        write_ascii_soup(&ascii, &soup, &attributes).unwrap();
        assert_eq!(crate::io::read(&ascii).unwrap(), soup);
        let text = std::fs::read_to_string(&ascii).unwrap();
        assert!(
            text.ends_with("\n4 0 1 2 3 10 20 30\n3 2 1 0 40 50 60\n"),
            "{text}"
        );
    }
}
