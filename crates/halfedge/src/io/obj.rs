//! Wavefront OBJ: polygons with optional per-corner texture coordinates, and the
//! material library (`.mtl`) for the diffuse texture and, when writing, face colours.
//!
//! The geometry is parsed here rather than by `tobj`: `tobj` reports errors without a
//! line number, and its parser is slower than the budget for loading a million
//! triangles (see `benches/load.rs`, which measures both). `tobj` still reads the MTL.

use super::{
    Attributes, Lines, Tokens, check_text, parse_coordinate, parse_error, quote, read_point,
};
use crate::error::Result;
use crate::soup::PolygonSoup;
use glam::{Vec2, Vec3};
use std::collections::HashMap;
use std::io::Write;
use std::path::{Path, PathBuf};

/// Marks a corner without a texture coordinate while parsing.
const NO_UV: u32 = u32::MAX;

/// Parses an OBJ file's contents; `path` names it in errors and locates its `mtllib`.
///
/// Reads `v` (extra components such as `w` or vertex colours are ignored), `vt` and `f`
/// (`v`, `v/t`, `v//n`, `v/t/n`, with negative indices counting back from the last
/// element defined). Objects, groups, normals, smoothing groups, lines and points are
/// not needed by a surface and are ignored; all objects merge into one soup. When only
/// some corners have texture coordinates, the others get a shared `(0, 0)`.
pub fn read(bytes: &[u8], path: &Path) -> Result<PolygonSoup> {
    read_reporting(bytes, path, &mut |_| {})
}

/// [`read`], telling `progress` every [`super::PROGRESS_LINES`] lines how many bytes are
/// parsed.
pub(crate) fn read_reporting(
    bytes: &[u8],
    path: &Path,
    progress: &mut dyn FnMut(usize),
) -> Result<PolygonSoup> {
    check_text(bytes, path)?;
    let mut soup = PolygonSoup {
        // Rough guesses from typical line lengths; they only save reallocations.
        positions: Vec::with_capacity(bytes.len() / 80),
        polygon_offsets: Vec::with_capacity(bytes.len() / 40),
        polygon_vertices: Vec::with_capacity(bytes.len() / 13),
        ..Default::default()
    };
    soup.polygon_offsets.push(0);
    // Per corner, its texture coordinate; empty until the first corner that has one.
    let mut corner_uvs: Vec<u32> = Vec::new();
    let mut any_uv = false;
    let mut mtllibs: Vec<&[u8]> = Vec::new();
    let mut used_materials: Vec<&[u8]> = Vec::new();
    let err = |line, message: String| parse_error(path, Some(line), message);
    let mut frame = super::Frame::default();

    let mut lines = Lines::new(bytes);
    while let Some((number, line)) = lines.next() {
        if number % super::PROGRESS_LINES == 0 {
            progress(lines.offset());
        }
        // The plain statements most files are made of, read in one scan; anything else
        // (and any error) takes the general path below.
        match line {
            [b'v', b' ' | b'\t', rest @ ..] if frame.is_plain() => {
                if let Some(p) = plain_vertex(rest) {
                    soup.positions.push(p);
                    continue;
                }
            }
            [b'f', b' ' | b'\t', rest @ ..] => {
                let start = soup.polygon_vertices.len();
                if plain_face(rest, soup.positions.len(), &mut soup.polygon_vertices) {
                    if any_uv {
                        corner_uvs.resize(soup.polygon_vertices.len(), NO_UV);
                    }
                    let end =
                        super::to_u32(soup.polygon_vertices.len(), path, "number of corners")?;
                    soup.polygon_offsets.push(end);
                    continue;
                }
                soup.polygon_vertices.truncate(start);
            }
            _ => {}
        }
        // Comments may follow data on the same line.
        let line = match line.iter().position(|&b| b == b'#') {
            Some(hash) => &line[..hash],
            None => line,
        };
        let mut tokens = Tokens::new(line);
        let Some(keyword) = tokens.next() else {
            continue;
        };
        match keyword {
            b"v" => {
                let p =
                    read_point(&mut tokens, line, None, &mut frame).map_err(|m| err(number, m))?;
                soup.positions.push(p);
            }
            b"vt" => {
                let uv = read_uv(&mut tokens, line).map_err(|m| err(number, m))?;
                soup.uvs.push(uv);
            }
            b"f" => {
                read_face(tokens, &mut soup, &mut corner_uvs, &mut any_uv)
                    .map_err(|m| err(number, m))?;
                let end = super::to_u32(soup.polygon_vertices.len(), path, "number of corners")?;
                soup.polygon_offsets.push(end);
            }
            b"mtllib" => mtllibs.push(tokens.remainder()),
            b"usemtl" => used_materials.push(tokens.remainder()),
            _ => {
                if keyword.iter().any(|&b| !b.is_ascii_graphic()) {
                    return Err(err(number, "binary data in a text file".into()));
                }
                // Other statements (vn, o, g, s, l, p, curves, ...) do not describe a
                // polygon surface.
            }
        }
    }

    finish_uvs(&mut soup, corner_uvs, any_uv);
    super::to_u32(soup.positions.len(), path, "number of vertices")?;
    soup.origin = frame.origin();
    soup.texture = find_texture(path, &mtllibs, &used_materials);
    Ok(soup)
}

/// A `vt` statement's values (after the keyword): `u [v]`, v defaulting to 0.
fn read_uv(tokens: &mut Tokens<'_>, line: &[u8]) -> std::result::Result<Vec2, String> {
    let mut uv = [0.0f32; 2];
    for (axis, value) in uv.iter_mut().enumerate() {
        // `vt u` alone is legal: v defaults to 0.
        let Some(t) = tokens.next() else {
            if axis == 0 {
                return Err("texture coordinate without values".into());
            }
            break;
        };
        *value = parse_coordinate(t, line, "texture coordinate")?;
    }
    Ok(Vec2::from(uv))
}

/// An `f` statement's corners (after the keyword) in the general form `v[/vt[/vn]]`,
/// appended to `soup.polygon_vertices` and, once any corner has a texture coordinate, to
/// `corner_uvs` (`NO_UV` where a corner has none). The caller closes the polygon.
fn read_face(
    tokens: Tokens<'_>,
    soup: &mut PolygonSoup,
    corner_uvs: &mut Vec<u32>,
    any_uv: &mut bool,
) -> std::result::Result<(), String> {
    let start = soup.polygon_vertices.len();
    let num_positions = soup.positions.len();
    let num_uvs = soup.uvs.len();
    for corner in tokens {
        let mut parts = corner.split(|&b| b == b'/');
        // `split` yields at least one (possibly empty) part.
        let v = parts.next().unwrap_or_default();
        let v = resolve_index(v, num_positions)
            .map_err(|problem| format!("vertex {problem} in corner {}", quote(corner)))?;
        soup.polygon_vertices.push(v);
        match parts.next() {
            Some(t) if !t.is_empty() => {
                let uv = resolve_index(t, num_uvs).map_err(|problem| {
                    format!("texture coordinate {problem} in corner {}", quote(corner))
                })?;
                if !*any_uv {
                    *any_uv = true;
                    corner_uvs.resize(soup.polygon_vertices.len() - 1, NO_UV);
                }
                corner_uvs.push(uv);
            }
            _ if *any_uv => corner_uvs.push(NO_UV),
            _ => {}
        }
        // A third part is a normal index: not needed, but still a number.
        if let Some(n) = parts.next()
            && (parts.next().is_some() || (!n.is_empty() && super::parse_i64(n).is_none()))
        {
            return Err(format!("malformed corner {}", quote(corner)));
        }
    }
    let corners = soup.polygon_vertices.len() - start;
    if corners < 3 {
        return Err(format!("face has {corners} corners, at least 3 are needed"));
    }
    Ok(())
}

/// Sets the soup's corner uvs once the file is read: corners without one get a (0, 0)
/// added for them; without any, the file's `vt` pool is dropped.
fn finish_uvs(soup: &mut PolygonSoup, mut corner_uvs: Vec<u32>, any_uv: bool) {
    if any_uv {
        if corner_uvs.contains(&NO_UV) {
            let fallback = soup.uvs.len() as u32;
            soup.uvs.push(Vec2::ZERO);
            for uv in &mut corner_uvs {
                if *uv == NO_UV {
                    *uv = fallback;
                }
            }
        }
        soup.polygon_uvs = Some(corner_uvs);
    } else {
        soup.uvs.clear();
    }
}

/// A `v` statement's coordinates (after the keyword) in the common form, three plain
/// decimals, read in one scan; `None` for anything else, which the general parser reads or
/// reports. Anything after the third coordinate is ignored, as the general parser ignores it.
#[inline]
fn plain_vertex(rest: &[u8]) -> Option<Vec3> {
    let mut at = 0;
    let mut p = [0.0f32; 3];
    for value in &mut p {
        while at < rest.len() && super::is_blank(rest[at]) {
            at += 1;
        }
        let (x, len) = super::number::plain_decimal(&rest[at..])?;
        *value = x;
        at += len;
    }
    Some(Vec3::from(p))
}

/// An `f` statement's corners (after the keyword) in the common form, plain positive
/// indices of vertices defined before, pushed 0-based to `out`; `false` for anything else
/// (texture or normal indices, negative or bad indices, fewer than three corners), which
/// the general parser reads or reports, after the caller takes back what was pushed.
#[inline]
fn plain_face(rest: &[u8], num_positions: usize, out: &mut Vec<u32>) -> bool {
    let mut at = 0;
    let mut corners = 0;
    loop {
        while at < rest.len() && super::is_blank(rest[at]) {
            at += 1;
        }
        if at == rest.len() {
            return corners >= 3;
        }
        let mut index: u64 = 0;
        let start = at;
        while let Some(&c) = rest.get(at) {
            let d = c.wrapping_sub(b'0');
            if d > 9 {
                break;
            }
            index = index * 10 + u64::from(d);
            at += 1;
            if at - start > 10 {
                return false;
            }
        }
        if at == start
            || rest.get(at).is_some_and(|&c| !super::is_blank(c))
            || index == 0
            || index > num_positions as u64
        {
            return false;
        }
        out.push((index - 1) as u32);
        corners += 1;
    }
}

/// Turns an OBJ index (1-based, or negative counting back from the `count` elements
/// defined so far) into a 0-based index, or says what is wrong with it.
#[inline]
fn resolve_index(token: &[u8], count: usize) -> std::result::Result<u32, String> {
    let Some(i) = super::parse_i64(token) else {
        return Err(if super::is_integer(token) {
            // Beyond i64, so beyond any count: out of range like any other bad index.
            format!(
                "index {} out of range ({count} defined before this line)",
                quote(token)
            )
        } else {
            format!("index {} is not an integer", quote(token))
        });
    };
    let resolved = if i > 0 {
        i - 1
    } else if i < 0 {
        count as i64 + i
    } else {
        return Err("index 0 is invalid (OBJ indices start at 1)".to_string());
    };
    if resolved < 0 || resolved >= count as i64 {
        return Err(format!(
            "index {i} out of range ({count} defined before this line)"
        ));
    }
    // `resolved < count`, and `count` fits in memory, so it fits in u32 unless the file
    // has more than 2^32 elements, which the final count check reports.
    Ok(resolved as u32)
}

/// The diffuse texture named by the material libraries, resolved against the folder of
/// the library that names it; `None` when there is none or the library cannot be read.
///
/// Prefers the first material the file uses (`usemtl`) that has a `map_Kd`, then the first
/// material with one.
fn find_texture(path: &Path, mtllibs: &[&[u8]], used: &[&[u8]]) -> Option<PathBuf> {
    let folder = path.parent().unwrap_or(Path::new(""));
    let mut found: Vec<(String, PathBuf)> = Vec::new();
    for lib in mtllibs {
        let name = std::str::from_utf8(lib).ok()?.trim();
        if name.is_empty() {
            continue;
        }
        let lib_path = folder.join(name);
        // A missing or broken library only loses the texture: the geometry is intact.
        // Only regular files of a sane size: a file may name `/dev/zero` or a FIFO.
        const MAX_MTL_BYTES: u64 = 64 << 20;
        let is_small_file =
            std::fs::metadata(&lib_path).is_ok_and(|m| m.is_file() && m.len() <= MAX_MTL_BYTES);
        let Ok(text) = is_small_file.then(|| std::fs::read(&lib_path)).transpose() else {
            continue;
        };
        let Some(text) = text else {
            continue;
        };
        let Ok((materials, _)) = tobj::load_mtl_buf(&mut text.as_slice()) else {
            continue;
        };
        let lib_folder = lib_path.parent().unwrap_or(Path::new(""));
        for m in materials {
            if let Some(tex) = m.diffuse_texture.as_deref().and_then(texture_file) {
                found.push((m.name, lib_folder.join(tex)));
            }
        }
    }
    used.iter()
        .find_map(|u| {
            let u = std::str::from_utf8(u).ok()?.trim();
            found
                .iter()
                .find(|(name, _)| name == u)
                .map(|(_, p)| p.clone())
        })
        .or_else(|| found.first().map(|(_, p)| p.clone()))
}

/// The file name of a `map_Kd` statement, without options such as `-s 1 1 1`
/// (which precede the name).
fn texture_file(statement: &str) -> Option<&str> {
    let statement = statement.trim();
    if statement.starts_with('-') {
        statement.split_whitespace().last()
    } else if statement.is_empty() {
        None
    } else {
        Some(statement)
    }
}

/// Writes `soup` as OBJ to `path`, and, when face colours are given, a material library
/// beside it (same name, `.mtl`) with one material per distinct colour.
///
/// Both files are written atomically. Texture coordinates are written when the soup has
/// them; its texture, if any, becomes the `map_Kd` of the materials.
pub(super) fn write(path: &Path, soup: &PolygonSoup, attributes: &Attributes) -> Result<()> {
    let wants_mtl = attributes.face_colors.is_some() || soup.texture.is_some();
    let mtl_path = path.with_extension("mtl");
    let mtl_name = mtl_path
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_default();
    // Materials in order of first use, so the MTL reads in the same order as the OBJ.
    let mut palette: Vec<[u8; 3]> = Vec::new();
    let mut material_of_face: Vec<u32> = Vec::new();
    if let Some(colors) = attributes.face_colors {
        let mut index: HashMap<[u8; 3], u32> = HashMap::new();
        for c in colors {
            let next = palette.len() as u32;
            let m = *index.entry(*c).or_insert_with(|| {
                palette.push(*c);
                next
            });
            material_of_face.push(m);
        }
    }
    if wants_mtl {
        let texture = soup
            .texture
            .as_ref()
            .map(|t| relative_to(t, path.parent().unwrap_or(Path::new(""))));
        super::write_atomically(&mtl_path, |w| {
            writeln!(w, "# written by meshseg")?;
            let write_texture = |w: &mut dyn Write| -> std::io::Result<()> {
                if let Some(t) = &texture {
                    writeln!(w, "map_Kd {}", t.display())?;
                }
                Ok(())
            };
            if palette.is_empty() {
                writeln!(w, "newmtl textured\nKd 1 1 1")?;
                write_texture(w)?;
            }
            for c in &palette {
                writeln!(w, "newmtl {}", material_name(*c))?;
                writeln!(
                    w,
                    "Kd {} {} {}",
                    f32::from(c[0]) / 255.0,
                    f32::from(c[1]) / 255.0,
                    f32::from(c[2]) / 255.0
                )?;
                write_texture(w)?;
            }
            Ok(())
        })?;
    }
    super::write_atomically(path, |w| {
        writeln!(w, "# written by meshseg")?;
        if wants_mtl {
            writeln!(w, "mtllib {mtl_name}")?;
            if palette.is_empty() {
                writeln!(w, "usemtl textured")?;
            }
        }
        for &p in &soup.positions {
            write!(w, "v ")?;
            super::write_position(w, soup, p)?;
            writeln!(w)?;
        }
        let uvs = soup.polygon_uvs.as_deref();
        if uvs.is_some() {
            for t in &soup.uvs {
                writeln!(w, "vt {} {}", t.x, t.y)?;
            }
        }
        let mut current = u32::MAX;
        for f in 0..soup.num_polygons() {
            if let Some(&m) = material_of_face.get(f)
                && m != current
            {
                current = m;
                writeln!(w, "usemtl {}", material_name(palette[m as usize]))?;
            }
            w.write_all(b"f")?;
            let (s, e) = (
                soup.polygon_offsets[f] as usize,
                soup.polygon_offsets[f + 1] as usize,
            );
            for c in s..e {
                match uvs {
                    Some(uvs) => write!(w, " {}/{}", soup.polygon_vertices[c] + 1, uvs[c] + 1)?,
                    None => write!(w, " {}", soup.polygon_vertices[c] + 1)?,
                }
            }
            w.write_all(b"\n")?;
        }
        Ok(())
    })
}

/// The material name of a face colour.
fn material_name(c: [u8; 3]) -> String {
    format!("color_{:02x}{:02x}{:02x}", c[0], c[1], c[2])
}

/// `target` relative to `folder` when it lies inside it, else unchanged.
fn relative_to(target: &Path, folder: &Path) -> PathBuf {
    target
        .strip_prefix(folder)
        .map(Path::to_path_buf)
        .unwrap_or_else(|_| target.to_path_buf())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::io::test_support::{ScratchDir, parse_failure};
    use crate::io::{Format, read_bytes, write_soup};
    use glam::Vec3;

    fn parse(text: &str) -> Result<PolygonSoup> {
        read_bytes(text.as_bytes(), Format::Obj, Path::new("t.obj"))
    }

    #[test]
    fn polygons_stay_polygons() {
        let soup = parse(
            "# a quad and a triangle\nv 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nv 2 0 0 1.0\n\
             o first\nf 1 2 3 4\ng second\nf 2 5 3 # trailing comment\n",
        )
        .unwrap();
        assert_eq!(soup.positions.len(), 5);
        assert_eq!(soup.polygon_offsets, vec![0, 4, 7]);
        assert_eq!(soup.polygon_vertices, vec![0, 1, 2, 3, 1, 4, 2]);
        assert_eq!(soup.positions[4], Vec3::new(2.0, 0.0, 0.0));
        assert!(soup.polygon_uvs.is_none());
        assert!(soup.texture.is_none());
    }

    #[test]
    fn plain_and_general_statements_read_alike() {
        // The same file with the plain forms the fast path reads and the forms only the
        // general parser reads (tabs, comments, slashes, negative indices, exponents).
        let plain = parse("v 0 0.5 1\nv 1 0 0\nv 0 1 0\nv 1 1 1.25\nf 1 2 3\nf 2 4 3\n").unwrap();
        let general = parse(
            "v  0 5e-1 1 # one\nv\t1 0 0\nv 0 1 0 1.0\nv 1 1 125e-2\nf 1// 2 3\nf -3 -1 -2\n",
        )
        .unwrap();
        assert_eq!(plain, general);
        // Texture coordinates on a later face: earlier plain faces share the fallback.
        let mixed =
            parse("v 0 0 0\nv 1 0 0\nv 0 1 0\nvt 0.5 0.5\nf 1 2 3\nf 1/1 2/1 3/1\nf 3 2 1\n")
                .unwrap();
        assert_eq!(mixed.polygon_uvs, Some(vec![1, 1, 1, 0, 0, 0, 1, 1, 1]));
    }

    #[test]
    fn negative_indices_count_back_from_the_last_vertex() {
        let soup = parse(
            "v 0 0 0\nv 1 0 0\nv 0 1 0\nf -3 -2 -1\nv 5 5 5\nvt 0 0\nvt 1 0\nvt 0 1\n\
             f -4/-3 -3/-2 -1/-1\n",
        )
        .unwrap();
        assert_eq!(soup.polygon_vertices, vec![0, 1, 2, 0, 1, 3]);
        // The first face has no uvs: its corners share the appended (0, 0).
        assert_eq!(soup.polygon_uvs, Some(vec![3, 3, 3, 0, 1, 2]));
        assert_eq!(soup.uvs[3], Vec2::ZERO);
    }

    #[test]
    fn corner_uvs_with_and_without_normals() {
        let soup = parse(
            "v 0 0 0\nv 1 0 0\nv 0 1 0\nvt 0.5 0.25\nvt 1 0\nvt 0\nvn 0 0 1\n\
             f 1/1/1 2/2/1 3/3/1\nf 3/1 2/2 1/3\n",
        )
        .unwrap();
        assert_eq!(soup.polygon_uvs, Some(vec![0, 1, 2, 0, 1, 2]));
        assert_eq!(soup.uvs, vec![Vec2::new(0.5, 0.25), Vec2::X, Vec2::ZERO]);
        let soup = parse("v 0 0 0\nv 1 0 0\nv 0 1 0\nvn 0 0 1\nf 1//1 2//1 3//1\r\n").unwrap();
        assert!(soup.polygon_uvs.is_none());
        assert_eq!(soup.polygon_vertices, vec![0, 1, 2]);
    }

    #[test]
    fn bad_input_names_file_line_and_problem() {
        let cases: &[(&str, usize, &str)] = &[
            ("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 4\n", 4, "out of range"),
            ("v 0 0 0\nv 1 0 0\nv 0 1 0\nf -4 1 2\n", 4, "out of range"),
            ("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 0 1 2\n", 4, "index 0"),
            ("v 0 0 0\nv 1 0 0\nf 1 2\n", 3, "2 corners"),
            (
                "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1/4 2 3\n",
                4,
                "texture coordinate index",
            ),
            ("v 0 0 0\nv 1 nan 0\n", 2, "non-finite"),
            ("v 0 0 0\nv 1 inf 0\n", 2, "non-finite"),
            ("v 0 0\n", 1, "2 coordinates"),
            ("v 0 0 x\n", 1, "expected a coordinate, found \"x\""),
            ("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3a\n", 4, "not an integer"),
            (
                "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 -9223372036854775808\n",
                4,
                "vertex index -9223372036854775808 out of range (3 defined before this line)",
            ),
            (
                "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 18446744073709551616\n",
                4,
                "vertex index \"18446744073709551616\" out of range (3 defined before this line)",
            ),
            (
                "v 0 0 0\nv 1 0 0\nv 0 1 0\nvt 0 0\nf 1/-99999999999999999999 2 3\n",
                5,
                "texture coordinate index \"-99999999999999999999\" out of range",
            ),
            (
                "v 1e308 0 0\n",
                1,
                "coordinate \"1e308\" is beyond single precision (largest magnitude 3.4e38)",
            ),
            ("v 3.41e38 0 0\n", 1, "beyond single precision"),
            ("v 1e400 0 0\n", 1, "non-finite coordinate \"1e400\""),
            (
                "v 0 0 0\nvt 0 1e39\n",
                2,
                "texture coordinate \"1e39\" is beyond",
            ),
            ("v 0 0 0\nvt 0 nan\n", 2, "non-finite texture coordinate"),
            (
                "v 0 0 0\nv 1 0 0\nv 0 1 0\nvt 0 0\nf 1/1/1/1 2 3\n",
                5,
                "malformed",
            ),
            ("v 0 0 0\n\u{1}\u{2}\u{3}\n", 2, "binary"),
        ];
        for &(text, line, problem) in cases {
            let (l, message) = parse_failure(parse(text));
            assert_eq!(l, Some(line), "{text:?}: {message}");
            assert!(message.contains(problem), "{text:?}: {message}");
        }
        let err = parse("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 4\n").unwrap_err();
        assert!(err.to_string().starts_with("t.obj:4: "), "{err}");
        let (_, message) = parse_failure(parse("v 0 0 0\nv 1 0 0\n"));
        assert!(message.contains("no polygons"), "{message}");
    }

    #[test]
    fn binary_garbage_is_named() {
        let garbage: Vec<u8> = (0..600u32).map(|i| (i * 7919 % 251) as u8).collect();
        let (line, message) = parse_failure(read_bytes(&garbage, Format::Obj, Path::new("g.obj")));
        assert!(line.is_some());
        assert!(message.contains("binary"), "{message}");
    }

    #[test]
    fn texture_resolves_against_the_library_folder_and_missing_library_is_fine() {
        let dir = ScratchDir::new();
        let obj = dir.path().join("m.obj");
        let text = "mtllib m.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\nvt 0 0\nusemtl skin\nf 1/1 2/1 3/1\n";
        std::fs::write(&obj, text).unwrap();
        // Without the library: no texture, no error.
        assert_eq!(crate::io::read(&obj).unwrap().texture, None);
        // A library that is not a regular file is not read (it could be endless).
        let special = text.replace("m.mtl", "/dev/zero");
        let soup = read_bytes(special.as_bytes(), Format::Obj, &obj).unwrap();
        assert_eq!(soup.texture, None);
        std::fs::write(
            dir.path().join("m.mtl"),
            "newmtl plain\nKd 1 0 0\nnewmtl skin\nKd 1 1 1\nmap_Kd -s 1 1 1 tex/skin.png\n",
        )
        .unwrap();
        let soup = crate::io::read(&obj).unwrap();
        assert_eq!(soup.texture, Some(dir.path().join("tex/skin.png")));
    }

    #[test]
    fn write_then_read_keeps_polygons_uvs_and_colours() {
        let dir = ScratchDir::new();
        let path = dir.path().join("out.OBJ");
        let mut soup = PolygonSoup {
            positions: vec![
                Vec3::new(0.1, 0.0, 0.0),
                Vec3::new(1.0, 1e-7, 0.0),
                Vec3::new(1.0, 1.0, -3.25),
                Vec3::new(0.0, 1.0, 0.0),
            ],
            uvs: vec![Vec2::new(0.0, 0.5), Vec2::new(1.0 / 3.0, 1.0)],
            ..Default::default()
        };
        soup.push_polygon(&[0, 1, 2, 3]);
        soup.push_polygon(&[0, 2, 1]);
        soup.polygon_uvs = Some(vec![0, 1, 1, 0, 1, 0, 1]);
        let colors = [[255, 0, 0], [255, 0, 0]];
        let attributes = Attributes {
            face_colors: Some(&colors),
        };
        write_soup(&path, &soup, &attributes).unwrap();
        let back = crate::io::read(&path).unwrap();
        assert_eq!(back, soup);
        let mtl = std::fs::read_to_string(dir.path().join("out.mtl")).unwrap();
        assert_eq!(mtl.matches("newmtl").count(), 1, "{mtl}");
        assert!(mtl.contains("Kd 1 0 0"), "{mtl}");
        let text = std::fs::read_to_string(&path).unwrap();
        assert_eq!(text.matches("usemtl color_ff0000").count(), 1, "{text}");
        // Only the two outputs: no temporary files left behind.
        assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 2);
    }
}
