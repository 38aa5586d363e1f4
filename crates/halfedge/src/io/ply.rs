//! Stanford polygon format (PLY): ASCII, binary little-endian and binary big-endian.
//!
//! Reads `element vertex` (`x y z` of any numeric type, optional `s t`, `u v` or
//! `texture_u texture_v` as per-vertex texture coordinates) and `element face` (a list
//! property `vertex_indices` or `vertex_index` of any count and index types). Every other
//! property and element is skipped by its size.

use super::{Attributes, Lines, Tokens, parse_error, parse_f32, quote};
use crate::error::{Error, Result};
use crate::soup::PolygonSoup;
use glam::{Vec2, Vec3};
use std::io::Write;
use std::path::Path;

/// How the body after the header is stored.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Encoding {
    Ascii,
    LittleEndian,
    BigEndian,
}

/// The first `$n` bytes of `$b` as a `$t`, big-endian when `$big`.
macro_rules! get {
    ($b:expr, $big:expr, $t:ty, $n:expr) => {{
        let mut a = [0u8; $n];
        a.copy_from_slice(&$b[..$n]);
        if $big {
            <$t>::from_be_bytes(a)
        } else {
            <$t>::from_le_bytes(a)
        }
    }};
}

/// A property's value type.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Scalar {
    I8,
    U8,
    I16,
    U16,
    I32,
    U32,
    F32,
    F64,
}

impl Scalar {
    fn parse(name: &[u8]) -> Option<Scalar> {
        Some(match name {
            b"char" | b"int8" => Scalar::I8,
            b"uchar" | b"uint8" => Scalar::U8,
            b"short" | b"int16" => Scalar::I16,
            b"ushort" | b"uint16" => Scalar::U16,
            b"int" | b"int32" => Scalar::I32,
            b"uint" | b"uint32" => Scalar::U32,
            b"float" | b"float32" => Scalar::F32,
            b"double" | b"float64" => Scalar::F64,
            _ => return None,
        })
    }

    fn size(self) -> usize {
        match self {
            Scalar::I8 | Scalar::U8 => 1,
            Scalar::I16 | Scalar::U16 => 2,
            Scalar::I32 | Scalar::U32 | Scalar::F32 => 4,
            Scalar::F64 => 8,
        }
    }

    fn is_integer(self) -> bool {
        !matches!(self, Scalar::F32 | Scalar::F64)
    }

    /// The value at the start of `b` (at least `size()` bytes) as an integer; floats are
    /// truncated, which only matters for properties we skip.
    #[inline]
    fn int(self, b: &[u8], big: bool) -> i64 {
        match self {
            Scalar::I8 => i64::from(b[0] as i8),
            Scalar::U8 => i64::from(b[0]),
            Scalar::I16 => i64::from(get!(b, big, i16, 2)),
            Scalar::U16 => i64::from(get!(b, big, u16, 2)),
            Scalar::I32 => i64::from(get!(b, big, i32, 4)),
            Scalar::U32 => i64::from(get!(b, big, u32, 4)),
            Scalar::F32 => get!(b, big, f32, 4) as i64,
            Scalar::F64 => get!(b, big, f64, 8) as i64,
        }
    }

    /// The value at the start of `b` (at least `size()` bytes) as a coordinate.
    #[inline]
    fn float(self, b: &[u8], big: bool) -> f32 {
        match self {
            Scalar::F32 => get!(b, big, f32, 4),
            Scalar::F64 => get!(b, big, f64, 8) as f32,
            _ => self.int(b, big) as f32,
        }
    }
}

/// One property of an element.
#[derive(Clone, Debug)]
enum Property {
    Scalar(Scalar),
    List { count: Scalar, item: Scalar },
}

/// An element declared in the header.
#[derive(Clone, Debug)]
struct Element<'a> {
    name: &'a [u8],
    count: u64,
    properties: Vec<(&'a [u8], Property)>,
}

impl Element<'_> {
    fn property(&self, names: &[&[u8]]) -> Option<usize> {
        self.properties.iter().position(|(n, _)| names.contains(n))
    }

    /// Bytes (binary) or characters (ASCII) that a row needs at the least. Lists count as
    /// empty, so that a face with too few corners gets its own message rather than this
    /// bound's.
    fn min_row(&self, encoding: Encoding) -> u128 {
        let mut total = 0u128;
        for (_, p) in &self.properties {
            let size = match p {
                Property::Scalar(s) => s.size(),
                Property::List { count, .. } => count.size(),
            };
            total += match encoding {
                // A token and a separator.
                Encoding::Ascii => 2,
                _ => size as u128,
            };
        }
        total
    }
}

/// Where the vertex element's properties of interest are.
struct VertexLayout {
    xyz: [usize; 3],
    uv: Option<[usize; 2]>,
}

/// Parses a PLY file's contents; `path` names it in errors.
pub fn read(bytes: &[u8], path: &Path) -> Result<PolygonSoup> {
    let err = |line: usize, message: String| parse_error(path, Some(line), message);
    let mut lines = Lines::new(bytes);
    match lines.next() {
        Some((_, b"ply")) => {}
        Some((_, first)) if super::looks_binary(first) => {
            return Err(err(
                1,
                "binary data where the 'ply' header was expected".into(),
            ));
        }
        _ => return Err(err(1, "not a PLY file: the first line is not 'ply'".into())),
    }
    let mut encoding = None;
    let mut elements: Vec<Element> = Vec::new();
    let mut header_lines = 1;
    let mut ended = false;
    for (number, line) in lines.by_ref() {
        header_lines = number;
        if super::looks_binary(line) {
            return Err(err(number, "binary data in the PLY header".into()));
        }
        let mut tokens = Tokens::new(line);
        match tokens.next() {
            None | Some(b"comment" | b"obj_info") => {}
            Some(b"format") => {
                encoding = Some(match tokens.next() {
                    Some(b"ascii") => Encoding::Ascii,
                    Some(b"binary_little_endian") => Encoding::LittleEndian,
                    Some(b"binary_big_endian") => Encoding::BigEndian,
                    other => {
                        return Err(err(
                            number,
                            format!("unknown format {}", quote(other.unwrap_or_default())),
                        ));
                    }
                });
            }
            Some(b"element") => {
                let (Some(name), Some(count)) = (tokens.next(), tokens.next()) else {
                    return Err(err(number, "'element' needs a name and a count".into()));
                };
                let count = super::parse_i64(count)
                    .and_then(|c| u64::try_from(c).ok())
                    .ok_or_else(|| {
                        err(
                            number,
                            format!("element count {} is not a count", quote(count)),
                        )
                    })?;
                elements.push(Element {
                    name,
                    count,
                    properties: Vec::new(),
                });
            }
            Some(b"property") => {
                let Some(element) = elements.last_mut() else {
                    return Err(err(number, "'property' before any 'element'".into()));
                };
                let ty = tokens.next().unwrap_or_default();
                let unknown = |t: &[u8]| err(number, format!("unknown property type {}", quote(t)));
                let property = if ty == b"list" {
                    let count = tokens.next().unwrap_or_default();
                    let count_ty = Scalar::parse(count).ok_or_else(|| unknown(count))?;
                    if !count_ty.is_integer() {
                        return Err(err(number, "a list's count type must be an integer".into()));
                    }
                    let item = tokens.next().unwrap_or_default();
                    Property::List {
                        count: count_ty,
                        item: Scalar::parse(item).ok_or_else(|| unknown(item))?,
                    }
                } else {
                    Property::Scalar(Scalar::parse(ty).ok_or_else(|| unknown(ty))?)
                };
                let name = tokens
                    .next()
                    .ok_or_else(|| err(number, "'property' without a name".into()))?;
                element.properties.push((name, property));
            }
            Some(b"end_header") => {
                ended = true;
                break;
            }
            Some(other) => {
                return Err(err(
                    number,
                    format!("unexpected {} in the header", quote(other)),
                ));
            }
        }
    }
    if !ended {
        return Err(err(
            header_lines,
            "truncated file: the header has no 'end_header'".into(),
        ));
    }
    let encoding =
        encoding.ok_or_else(|| err(header_lines, "the header has no 'format' line".into()))?;
    let body = &bytes[lines.offset()..];

    let vertex = elements
        .iter()
        .position(|e| e.name == b"vertex")
        .ok_or_else(|| err(header_lines, "no 'vertex' element".into()))?;
    let face = elements
        .iter()
        .position(|e| e.name == b"face")
        .ok_or_else(|| {
            err(
                header_lines,
                "no 'face' element (a point cloud is not a surface)".into(),
            )
        })?;
    let layout = vertex_layout(&elements[vertex]).map_err(|m| err(header_lines, m))?;
    let index_list = elements[face]
        .property(&[b"vertex_indices", b"vertex_index"])
        .ok_or_else(|| {
            err(
                header_lines,
                "the face element has no 'vertex_indices' list".into(),
            )
        })?;
    match elements[face].properties[index_list].1 {
        Property::List { item, .. } if item.is_integer() => {}
        _ => {
            return Err(err(
                header_lines,
                "'vertex_indices' must be a list of integers".into(),
            ));
        }
    }
    let num_vertices = elements[vertex].count;
    let num_faces = elements[face].count;
    let vertex_count = u32::try_from(num_vertices).map_err(|_| {
        err(
            header_lines,
            format!("{num_vertices} vertices exceed 2^32 - 1"),
        )
    })?;

    // The smallest body the header allows; a larger count than the body can hold is a
    // truncated or corrupt file, caught before it sizes an allocation.
    let needed: u128 = elements
        .iter()
        .map(|e| u128::from(e.count) * e.min_row(encoding))
        .sum::<u128>();
    let available = body.len() as u128 + u128::from(encoding == Encoding::Ascii);
    if needed > available {
        let unit = if encoding == Encoding::Ascii {
            "characters"
        } else {
            "bytes"
        };
        return Err(err(
            header_lines,
            format!(
                "truncated file: the header declares {num_vertices} vertices and {num_faces} \
                 faces, which need at least {needed} {unit} after the header, but only {} follow",
                body.len()
            ),
        ));
    }

    let mut soup = PolygonSoup {
        positions: Vec::with_capacity(num_vertices as usize),
        polygon_offsets: Vec::with_capacity(num_faces as usize + 1),
        polygon_vertices: Vec::with_capacity(3 * num_faces as usize),
        uvs: Vec::with_capacity(if layout.uv.is_some() {
            num_vertices as usize
        } else {
            0
        }),
        ..Default::default()
    };
    soup.polygon_offsets.push(0);
    let target = Target {
        vertex,
        face,
        layout,
        index_list,
        vertex_count,
    };
    match encoding {
        Encoding::Ascii => read_ascii(body, header_lines, &elements, &target, &mut soup, path)?,
        Encoding::LittleEndian | Encoding::BigEndian => {
            let header_len = bytes.len() - body.len();
            let big = encoding == Encoding::BigEndian;
            read_binary(body, header_len, big, &elements, &target, &mut soup, path)?;
        }
    }
    if target.layout.uv.is_some() {
        soup.polygon_uvs = Some(soup.polygon_vertices.clone());
    }
    Ok(soup)
}

/// What the body's reader fills in.
struct Target {
    vertex: usize,
    face: usize,
    layout: VertexLayout,
    index_list: usize,
    vertex_count: u32,
}

fn vertex_layout(element: &Element) -> std::result::Result<VertexLayout, String> {
    let scalar = |name: &[u8]| -> std::result::Result<Option<usize>, String> {
        match element.property(&[name]) {
            Some(i) if matches!(element.properties[i].1, Property::Scalar(_)) => Ok(Some(i)),
            Some(_) => Err(format!("vertex property {} is a list", quote(name))),
            None => Ok(None),
        }
    };
    let mut xyz = [0; 3];
    for (slot, name) in xyz.iter_mut().zip([&b"x"[..], b"y", b"z"]) {
        *slot = scalar(name)?
            .ok_or_else(|| format!("the vertex element has no {} property", quote(name)))?;
    }
    let mut uv = None;
    for (u, v) in [
        (&b"s"[..], &b"t"[..]),
        (b"u", b"v"),
        (b"texture_u", b"texture_v"),
    ] {
        if let (Some(u), Some(v)) = (scalar(u)?, scalar(v)?) {
            uv = Some([u, v]);
            break;
        }
    }
    Ok(VertexLayout { xyz, uv })
}

/// Reads a binary body. `offset` is where the body starts in the file, for messages.
fn read_binary(
    body: &[u8],
    offset: usize,
    big: bool,
    elements: &[Element],
    target: &Target,
    soup: &mut PolygonSoup,
    path: &Path,
) -> Result<()> {
    let element_error = |name: &[u8], row: u64, at: usize, message: String| -> Error {
        parse_error(
            path,
            None,
            format!(
                "{} {row} (byte offset {}): {message}",
                String::from_utf8_lossy(name),
                offset + at
            ),
        )
    };
    let mut pos = 0usize;
    for (e, element) in elements.iter().enumerate() {
        let fixed: Option<Vec<(usize, Scalar)>> = element
            .properties
            .iter()
            .scan(0usize, |at, (_, p)| match p {
                Property::Scalar(s) => {
                    let here = *at;
                    *at += s.size();
                    Some(Some((here, *s)))
                }
                Property::List { .. } => Some(None),
            })
            .collect();
        // Elements of scalars only have a fixed row size: slice them in one go.
        if let Some(fields) = fixed {
            let stride: usize = fields.iter().map(|(_, s)| s.size()).sum();
            // The size check before reading guarantees the rows are there, but a cheap
            // check here keeps this function safe on its own.
            let len = (element.count as usize)
                .checked_mul(stride)
                .filter(|&len| len <= body.len() - pos)
                .ok_or_else(|| element_error(element.name, 0, pos, "truncated file".to_string()))?;
            let rows = &body[pos..pos + len];
            if e == target.vertex {
                let [x, y, z] = target.layout.xyz.map(|i| fields[i]);
                let uv = target.layout.uv.map(|[u, v]| [fields[u], fields[v]]);
                for (r, row) in rows.chunks_exact(stride.max(1)).enumerate() {
                    let get = |(at, s): (usize, Scalar)| s.float(&row[at..], big);
                    let p = Vec3::new(get(x), get(y), get(z));
                    if !p.is_finite() {
                        return Err(element_error(
                            b"vertex",
                            r as u64,
                            pos + r * stride,
                            format!("non-finite coordinate {p}"),
                        ));
                    }
                    soup.positions.push(p);
                    if let Some([u, v]) = uv {
                        let t = Vec2::new(get(u), get(v));
                        if !t.is_finite() {
                            return Err(element_error(
                                b"vertex",
                                r as u64,
                                pos + r * stride,
                                format!("non-finite texture coordinate {t}"),
                            ));
                        }
                        soup.uvs.push(t);
                    }
                }
            }
            pos += len;
            continue;
        }
        // Rows with lists: walk property by property.
        for row in 0..element.count {
            let row_start = pos;
            let truncated = |pos: usize| {
                element_error(
                    element.name,
                    row,
                    pos,
                    "truncated file: the file ends".to_string(),
                )
            };
            let mut position = [0.0f32; 3];
            let mut uv = [0.0f32; 2];
            for (i, (_, p)) in element.properties.iter().enumerate() {
                match *p {
                    Property::Scalar(s) => {
                        let b = body
                            .get(pos..pos + s.size())
                            .ok_or_else(|| truncated(pos))?;
                        if e == target.vertex {
                            if let Some(axis) = target.layout.xyz.iter().position(|&a| a == i) {
                                position[axis] = s.float(b, big);
                            }
                            if let Some(k) = target
                                .layout
                                .uv
                                .and_then(|uv| uv.iter().position(|&a| a == i))
                            {
                                uv[k] = s.float(b, big);
                            }
                        }
                        pos += s.size();
                    }
                    Property::List { count, item } => {
                        let b = body
                            .get(pos..pos + count.size())
                            .ok_or_else(|| truncated(pos))?;
                        let n = count.int(b, big);
                        pos += count.size();
                        let is_index_list = e == target.face && i == target.index_list;
                        if n < 0 || (is_index_list && n < 3) {
                            return Err(element_error(
                                element.name,
                                row,
                                row_start,
                                if n < 0 {
                                    format!("negative list length {n}")
                                } else {
                                    format!("face has {n} corners, at least 3 are needed")
                                },
                            ));
                        }
                        let len = (n as usize)
                            .checked_mul(item.size())
                            .filter(|&len| len <= body.len() - pos)
                            .ok_or_else(|| truncated(pos))?;
                        if is_index_list {
                            for c in body[pos..pos + len].chunks_exact(item.size()) {
                                let v = item.int(c, big);
                                if !(0..i64::from(target.vertex_count)).contains(&v) {
                                    return Err(element_error(
                                        element.name,
                                        row,
                                        row_start,
                                        format!(
                                            "vertex index {v} out of range ({} vertices)",
                                            target.vertex_count
                                        ),
                                    ));
                                }
                                soup.polygon_vertices.push(v as u32);
                            }
                            let end = super::to_u32(
                                soup.polygon_vertices.len(),
                                path,
                                "number of corners",
                            )?;
                            soup.polygon_offsets.push(end);
                        }
                        pos += len;
                    }
                }
            }
            if e == target.vertex {
                let p = Vec3::from(position);
                let t = Vec2::from(uv);
                if !p.is_finite() || !t.is_finite() {
                    return Err(element_error(
                        b"vertex",
                        row,
                        row_start,
                        format!("non-finite coordinate {p} or texture coordinate {t}"),
                    ));
                }
                soup.positions.push(p);
                if target.layout.uv.is_some() {
                    soup.uvs.push(t);
                }
            }
        }
    }
    Ok(())
}

/// Tokens of an ASCII body across lines, with line numbers.
struct BodyTokens<'a> {
    lines: Lines<'a>,
    tokens: Tokens<'a>,
    line: usize,
    first_line: usize,
}

impl<'a> BodyTokens<'a> {
    fn next(&mut self) -> Option<&'a [u8]> {
        loop {
            if let Some(t) = self.tokens.next() {
                return Some(t);
            }
            let (number, line) = self.lines.next()?;
            self.line = self.first_line + number;
            self.tokens = Tokens::new(line);
        }
    }
}

/// Reads an ASCII body; `header_lines` is the number of the `end_header` line.
fn read_ascii<'a>(
    body: &'a [u8],
    header_lines: usize,
    elements: &[Element],
    target: &Target,
    soup: &mut PolygonSoup,
    path: &Path,
) -> Result<()> {
    let mut tokens = BodyTokens {
        lines: Lines::new(body),
        tokens: Tokens::new(b""),
        line: header_lines,
        first_line: header_lines,
    };
    for (e, element) in elements.iter().enumerate() {
        let name = String::from_utf8_lossy(element.name);
        for row in 0..element.count {
            let next = |tokens: &mut BodyTokens<'a>| -> Result<&'a [u8]> {
                let line = tokens.line;
                tokens.next().ok_or_else(|| {
                    parse_error(
                        path,
                        Some(line),
                        format!(
                            "truncated file: {name} {row} of {} is incomplete",
                            element.count
                        ),
                    )
                })
            };
            let mut position = [0.0f32; 3];
            let mut uv = [0.0f32; 2];
            for (i, (_, p)) in element.properties.iter().enumerate() {
                match *p {
                    Property::Scalar(_) => {
                        let t = next(&mut tokens)?;
                        if e != target.vertex {
                            continue;
                        }
                        let axis = target.layout.xyz.iter().position(|&a| a == i);
                        let k = target
                            .layout
                            .uv
                            .and_then(|uv| uv.iter().position(|&a| a == i));
                        if axis.is_none() && k.is_none() {
                            continue;
                        }
                        let value = parse_f32(t).ok_or_else(|| {
                            parse_error(
                                path,
                                Some(tokens.line),
                                format!("{name} {row}: {}", super::bad_number("a number", t, t)),
                            )
                        })?;
                        if !value.is_finite() {
                            return Err(parse_error(
                                path,
                                Some(tokens.line),
                                format!("{name} {row}: non-finite coordinate {}", quote(t)),
                            ));
                        }
                        match (axis, k) {
                            (Some(a), _) => position[a] = value,
                            (_, Some(k)) => uv[k] = value,
                            _ => {}
                        }
                    }
                    Property::List { .. } => {
                        let t = next(&mut tokens)?;
                        let line = tokens.line;
                        let n = super::parse_i64(t).filter(|&n| n >= 0).ok_or_else(|| {
                            parse_error(
                                path,
                                Some(line),
                                format!(
                                    "{name} {row}: {}",
                                    super::bad_number("a list length", t, t)
                                ),
                            )
                        })?;
                        let is_index_list = e == target.face && i == target.index_list;
                        if !is_index_list {
                            for _ in 0..n {
                                next(&mut tokens)?;
                            }
                            continue;
                        }
                        if n < 3 {
                            return Err(parse_error(
                                path,
                                Some(line),
                                format!("face {row} has {n} corners, at least 3 are needed"),
                            ));
                        }
                        for _ in 0..n {
                            let t = next(&mut tokens)?;
                            let v = super::parse_i64(t).ok_or_else(|| {
                                parse_error(
                                    path,
                                    Some(tokens.line),
                                    format!(
                                        "face {row}: {}",
                                        super::bad_number("a vertex index", t, t)
                                    ),
                                )
                            })?;
                            if !(0..i64::from(target.vertex_count)).contains(&v) {
                                return Err(parse_error(
                                    path,
                                    Some(tokens.line),
                                    format!(
                                        "face {row}: vertex index {v} out of range ({} vertices)",
                                        target.vertex_count
                                    ),
                                ));
                            }
                            soup.polygon_vertices.push(v as u32);
                        }
                        let end =
                            super::to_u32(soup.polygon_vertices.len(), path, "number of corners")?;
                        soup.polygon_offsets.push(end);
                    }
                }
            }
            if e == target.vertex {
                soup.positions.push(Vec3::from(position));
                if target.layout.uv.is_some() {
                    soup.uvs.push(Vec2::from(uv));
                }
            }
        }
    }
    Ok(())
}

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

/// The header shared by both encodings.
fn write_header(
    w: &mut dyn Write,
    format: &str,
    soup: &PolygonSoup,
    uvs: bool,
    colors: bool,
    count_type: &str,
) -> std::io::Result<()> {
    writeln!(w, "ply\nformat {format} 1.0\ncomment written by meshseg")?;
    writeln!(w, "element vertex {}", soup.positions.len())?;
    writeln!(w, "property float x\nproperty float y\nproperty float z")?;
    if uvs {
        writeln!(w, "property float s\nproperty float t")?;
    }
    writeln!(w, "element face {}", soup.num_polygons())?;
    writeln!(w, "property list {count_type} int vertex_indices")?;
    if colors {
        writeln!(
            w,
            "property uchar red\nproperty uchar green\nproperty uchar blue"
        )?;
    }
    writeln!(w, "end_header")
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
pub(super) fn write_binary_to(
    w: &mut dyn Write,
    soup: &PolygonSoup,
    attributes: &Attributes,
) -> std::io::Result<()> {
    let uvs = vertex_uvs(soup);
    let colors = attributes.face_colors;
    let wide = max_corners(soup) > usize::from(u8::MAX);
    write_header(
        w,
        "binary_little_endian",
        soup,
        uvs.is_some(),
        colors.is_some(),
        if wide { "int" } else { "uchar" },
    )?;
    let mut row = Vec::with_capacity(64);
    for (v, p) in soup.positions.iter().enumerate() {
        row.clear();
        for x in p.to_array() {
            row.extend_from_slice(&x.to_le_bytes());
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
    let uvs = vertex_uvs(soup);
    let colors = attributes.face_colors;
    let count_type = if max_corners(soup) > usize::from(u8::MAX) {
        "int"
    } else {
        "uchar"
    };
    write_header(
        w,
        "ascii",
        soup,
        uvs.is_some(),
        colors.is_some(),
        count_type,
    )?;
    // `{}` on f32 prints the shortest text that reads back to the same value.
    for (v, p) in soup.positions.iter().enumerate() {
        write!(w, "{} {} {}", p.x, p.y, p.z)?;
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

/// Writes `soup` to `path` as ASCII PLY (the default, [`crate::io::write`], is binary),
/// atomically, with the same properties as the binary writer.
pub fn write_ascii_soup(path: &Path, soup: &PolygonSoup, attributes: &Attributes) -> Result<()> {
    super::check_colors(path, soup, attributes)?;
    super::write_atomically(path, |w| write_ascii_to(w, soup, attributes))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::io::test_support::{ScratchDir, parse_failure};
    use crate::io::{Format, read_bytes, write_soup};

    fn parse(bytes: &[u8]) -> Result<PolygonSoup> {
        read_bytes(bytes, Format::Ply, Path::new("t.ply"))
    }

    /// A square of two triangles and a quad over it, as a header and a binary body in
    /// the given byte order, with types that exercise the conversions.
    fn binary_square(big: bool) -> Vec<u8> {
        let format = if big {
            "binary_big_endian"
        } else {
            "binary_little_endian"
        };
        let mut bytes = format!(
            "ply\r\nformat {format} 1.0\r\ncomment mixed types\r\nelement vertex 4\r\n\
             property double x\r\nproperty float y\r\nproperty short z\r\nproperty uchar \
             confidence\r\nproperty float u\r\nproperty float v\r\nelement face 2\r\n\
             property uchar flags\r\nproperty list ushort uint vertex_index\r\nproperty list \
             uchar float texcoord\r\nelement edge 1\r\nproperty int vertex1\r\n\
             property int vertex2\r\nend_header\r\n"
        )
        .into_bytes();
        fn put<const N: usize>(bytes: &mut Vec<u8>, le: [u8; N], big: bool) {
            let mut b = le;
            if big {
                b.reverse();
            }
            bytes.extend_from_slice(&b);
        }
        for (i, (x, y, z)) in [(0.0, 0.0, 0), (1.0, 0.0, 0), (1.0, 1.0, -2), (0.0, 1.0, 0)]
            .into_iter()
            .enumerate()
        {
            put(&mut bytes, f64::to_le_bytes(x), big);
            put(&mut bytes, f32::to_le_bytes(y), big);
            put(&mut bytes, i16::to_le_bytes(z), big);
            bytes.push(7);
            put(&mut bytes, f32::to_le_bytes(i as f32 / 4.0), big);
            put(&mut bytes, f32::to_le_bytes(0.5), big);
        }
        for (corners, texcoords) in [(&[0u32, 1, 2][..], 2u8), (&[0, 2, 3, 1][..], 0)] {
            bytes.push(0xff);
            put(&mut bytes, (corners.len() as u16).to_le_bytes(), big);
            for &c in corners {
                put(&mut bytes, c.to_le_bytes(), big);
            }
            bytes.push(texcoords);
            for _ in 0..texcoords {
                put(&mut bytes, 9.0f32.to_le_bytes(), big);
            }
        }
        put(&mut bytes, 0i32.to_le_bytes(), big);
        put(&mut bytes, 1i32.to_le_bytes(), big);
        bytes
    }

    fn check_square(soup: &PolygonSoup) {
        assert_eq!(
            soup.positions,
            vec![Vec3::ZERO, Vec3::X, Vec3::new(1.0, 1.0, -2.0), Vec3::Y]
        );
        assert_eq!(soup.polygon_offsets, vec![0, 3, 7]);
        assert_eq!(soup.polygon_vertices, vec![0, 1, 2, 0, 2, 3, 1]);
        assert_eq!(soup.uvs[3], Vec2::new(0.75, 0.5));
        assert_eq!(soup.polygon_uvs.as_ref(), Some(&soup.polygon_vertices));
    }

    #[test]
    fn binary_both_byte_orders() {
        check_square(&parse(&binary_square(false)).unwrap());
        check_square(&parse(&binary_square(true)).unwrap());
    }

    #[test]
    fn ascii_with_extra_properties_and_elements() {
        let text = "ply\nformat ascii 1.0\nobj_info x\nelement vertex 4\nproperty float x\n\
                    property float y\nproperty int z\nproperty float u\nproperty float v\n\
                    element material 1\nproperty list uchar int junk\nelement face 2\n\
                    property list uchar int vertex_indices\nproperty uchar red\nend_header\n\
                    0 0 0 0 0.5\n1 0 0 0.25 0.5\n1 1 -2 0.5 0.5\n0 1 0 0.75 0.5\n\
                    2 5 6\n3 0 1 2 255\n4 0 2 3\n1 0\n";
        check_square(&parse(text.as_bytes()).unwrap());
    }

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
                "no 'face' element",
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
