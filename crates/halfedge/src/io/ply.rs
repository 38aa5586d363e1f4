//! Stanford polygon format (PLY): ASCII, binary little-endian and binary big-endian.
//!
//! Reads `element vertex` (`x y z` of any numeric type, optional `s t`, `u v` or
//! `texture_u texture_v` as per-vertex texture coordinates), and the surface from
//! `element face` (a list property `vertex_indices` or `vertex_index` of any count and
//! index types, one polygon a row) or `element tristrips` (the same list, one triangle
//! strip a row with `-1` restarting it, as scan archives write), or both. Every other
//! property and element is skipped by its size.
//!
//! The reader runs in three steps: the header (`parse_header`), the elements the surface
//! needs (`locate`, whose errors name what is missing), and the body (`read_binary` or
//! `read_ascii`), whose rows of face and strip indices go through one collector of
//! polygons. Binary face and strip rows of the usual layout, a `uchar` count and 32-bit
//! indices, are read without walking their properties.

use super::{Attributes, Lines, Tokens, parse_error, quote};
use crate::error::{Error, Result};
use crate::soup::PolygonSoup;
use glam::{Vec2, Vec3};
use std::io::Write;
use std::path::Path;

/// Rows between two progress reports.
const PROGRESS_ROWS: u64 = super::PROGRESS_LINES as u64;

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

    /// The type's name in a header, for messages.
    fn name(self) -> &'static str {
        match self {
            Scalar::I8 => "char",
            Scalar::U8 => "uchar",
            Scalar::I16 => "short",
            Scalar::U16 => "ushort",
            Scalar::I32 => "int",
            Scalar::U32 => "uint",
            Scalar::F32 => "float",
            Scalar::F64 => "double",
        }
    }

    /// The values of an integer type; `None` for floats.
    fn range(self) -> Option<(i64, i64)> {
        Some(match self {
            Scalar::I8 => (i8::MIN.into(), i8::MAX.into()),
            Scalar::U8 => (0, u8::MAX.into()),
            Scalar::I16 => (i16::MIN.into(), i16::MAX.into()),
            Scalar::U16 => (0, u16::MAX.into()),
            Scalar::I32 => (i32::MIN.into(), i32::MAX.into()),
            Scalar::U32 => (0, u32::MAX.into()),
            Scalar::F32 | Scalar::F64 => return None,
        })
    }

    /// An ASCII token of this integer type, or what is wrong with it; `what` names the
    /// property in that message (built only when there is one).
    fn ascii_int(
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
        match super::parse_i64(token) {
            Some(v) if (lo..=hi).contains(&v) => Ok(v),
            Some(v) => Err(out_of_range(v.to_string(), what())),
            None if super::is_integer(token) => Err(out_of_range(quote(token), what())),
            None => Err(format!(
                "expected an integer for {} ({}), found {}",
                what(),
                self.name(),
                quote(token)
            )),
        }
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

    /// The value at the start of `b` (at least `size()` bytes) in its own precision.
    fn float64(self, b: &[u8], big: bool) -> f64 {
        match self {
            Scalar::F64 => get!(b, big, f64, 8),
            _ => f64::from(self.float(b, big)),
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

/// How the rows of an index list make polygons.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Surface {
    /// `element face`: each row is one polygon.
    Faces,
    /// `element tristrips`: each row is a triangle strip, restarted by `-1`.
    Strips,
}

/// A parsed header: the body's encoding and the elements it holds, in order.
struct Header<'a> {
    encoding: Encoding,
    elements: Vec<Element<'a>>,
    /// The number of the `end_header` line.
    end_line: usize,
    /// The byte offset where the body starts.
    body_start: usize,
}

/// What the body's reader fills in, and from which elements.
struct Target {
    vertex: usize,
    layout: VertexLayout,
    /// The elements whose index lists make the surface, in file order: the element, its
    /// index-list property, and how its rows make polygons.
    surfaces: Vec<(usize, usize, Surface)>,
    vertex_count: u32,
}

impl Target {
    /// How property `property` of element `element` makes polygons, if it does.
    fn surface(&self, element: usize, property: usize) -> Option<Surface> {
        self.surfaces
            .iter()
            .find(|&&(e, p, _)| e == element && p == property)
            .map(|&(_, _, s)| s)
    }
}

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

/// [`read`], telling `progress` every [`super::PROGRESS_LINES`] rows how many bytes are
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

/// Reads the header up to and including `end_header`.
fn parse_header<'a>(bytes: &'a [u8], path: &Path) -> Result<Header<'a>> {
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
                encoding = Some(parse_format(&mut tokens).map_err(|m| err(number, m))?);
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
                // Which of two would be the one meant is a guess.
                if elements.iter().any(|e| e.name == name) {
                    return Err(err(
                        number,
                        format!("element {} is declared twice", quote(name)),
                    ));
                }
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
                let (name, property) = parse_property(&mut tokens).map_err(|m| err(number, m))?;
                if element.properties.iter().any(|(n, _)| *n == name) {
                    return Err(err(
                        number,
                        format!(
                            "property {} is declared twice in element {}",
                            quote(name),
                            quote(element.name)
                        ),
                    ));
                }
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
    Ok(Header {
        encoding,
        elements,
        end_line: header_lines,
        body_start: lines.offset(),
    })
}

/// The rest of a `format` line: the encoding, and the version, which must be 1.0.
fn parse_format(tokens: &mut Tokens<'_>) -> std::result::Result<Encoding, String> {
    let encoding = match tokens.next() {
        Some(b"ascii") => Encoding::Ascii,
        Some(b"binary_little_endian") => Encoding::LittleEndian,
        Some(b"binary_big_endian") => Encoding::BigEndian,
        other => {
            return Err(format!(
                "unknown format {}",
                quote(other.unwrap_or_default())
            ));
        }
    };
    // 1.0 is the only version there is; another would be a format we do not know,
    // whatever its body looks like.
    match tokens.next() {
        Some(b"1.0") => Ok(encoding),
        Some(version) => Err(format!(
            "unsupported PLY version {} (expected 1.0)",
            quote(version)
        )),
        None => Err("the 'format' line has no version (expected 1.0)".into()),
    }
}

/// The rest of a `property` line: the name and the type.
fn parse_property<'a>(
    tokens: &mut Tokens<'a>,
) -> std::result::Result<(&'a [u8], Property), String> {
    let ty = tokens.next().unwrap_or_default();
    let unknown = |t: &[u8]| format!("unknown property type {}", quote(t));
    let property = if ty == b"list" {
        let count = tokens.next().unwrap_or_default();
        let count_ty = Scalar::parse(count).ok_or_else(|| unknown(count))?;
        if !count_ty.is_integer() {
            return Err("a list's count type must be an integer".into());
        }
        let item = tokens.next().unwrap_or_default();
        Property::List {
            count: count_ty,
            item: Scalar::parse(item).ok_or_else(|| unknown(item))?,
        }
    } else {
        Property::Scalar(Scalar::parse(ty).ok_or_else(|| unknown(ty))?)
    };
    let name = tokens.next().ok_or("'property' without a name")?;
    Ok((name, property))
}

/// Finds the elements and properties the reader needs, or says which is missing.
fn locate(elements: &[Element]) -> std::result::Result<Target, String> {
    let vertex = elements
        .iter()
        .position(|e| e.name == b"vertex")
        .ok_or("no 'vertex' element")?;
    let kinds: Vec<(usize, Surface)> = elements
        .iter()
        .enumerate()
        .filter_map(|(e, element)| match element.name {
            b"face" => Some((e, Surface::Faces)),
            b"tristrips" => Some((e, Surface::Strips)),
            _ => None,
        })
        .collect();
    if kinds.is_empty() {
        return Err("no 'face' or 'tristrips' element (a point cloud is not a surface)".into());
    }
    let layout = vertex_layout(&elements[vertex])?;
    let mut surfaces = Vec::with_capacity(kinds.len());
    for (e, kind) in kinds {
        let element = &elements[e];
        let name = String::from_utf8_lossy(element.name);
        let list = element
            .property(&[b"vertex_indices", b"vertex_index"])
            .ok_or_else(|| format!("the {name} element has no 'vertex_indices' list"))?;
        match element.properties[list].1 {
            Property::List { item, .. } if item.is_integer() => {}
            _ => {
                return Err(format!(
                    "the {name} element's 'vertex_indices' must be a list of integers"
                ));
            }
        }
        surfaces.push((e, list, kind));
    }
    let num_vertices = elements[vertex].count;
    let vertex_count = u32::try_from(num_vertices)
        .map_err(|_| format!("{num_vertices} vertices exceed 2^32 - 1"))?;
    Ok(Target {
        vertex,
        layout,
        surfaces,
        vertex_count,
    })
}

/// Checks the body against the smallest one the header allows: a larger count than the
/// body can hold is a truncated or corrupt file, caught before it sizes an allocation.
fn check_body_size(
    header: &Header,
    target: &Target,
    body_len: usize,
) -> std::result::Result<(), String> {
    let encoding = header.encoding;
    let needed: u128 = header
        .elements
        .iter()
        .map(|e| u128::from(e.count) * e.min_row(encoding))
        .sum::<u128>();
    let available = body_len as u128 + u128::from(encoding == Encoding::Ascii);
    if needed <= available {
        return Ok(());
    }
    let unit = if encoding == Encoding::Ascii {
        "characters"
    } else {
        "bytes"
    };
    let surfaces: Vec<String> = target
        .surfaces
        .iter()
        .map(|&(e, _, kind)| {
            let count = header.elements[e].count;
            match kind {
                Surface::Faces => format!("{count} faces"),
                Surface::Strips => format!("{count} tristrips"),
            }
        })
        .collect();
    Err(format!(
        "truncated file: the header declares {} vertices and {}, which need at least \
         {needed} {unit} after the header, but only {body_len} follow",
        header.elements[target.vertex].count,
        surfaces.join(" and ")
    ))
}

/// An empty soup with room for what the header declares.
fn allocate(elements: &[Element], target: &Target) -> PolygonSoup {
    let num_vertices = elements[target.vertex].count as usize;
    // Strips have no polygon count to go by; their triangles grow the arrays.
    let num_faces: usize = target
        .surfaces
        .iter()
        .filter(|&&(_, _, kind)| kind == Surface::Faces)
        .map(|&(e, _, _)| elements[e].count as usize)
        .sum();
    let mut soup = PolygonSoup {
        positions: Vec::with_capacity(num_vertices),
        polygon_offsets: Vec::with_capacity(num_faces + 1),
        polygon_vertices: Vec::with_capacity(3 * num_faces),
        uvs: Vec::with_capacity(if target.layout.uv.is_some() {
            num_vertices
        } else {
            0
        }),
        ..Default::default()
    };
    soup.polygon_offsets.push(0);
    soup
}

/// The message for a binary vertex whose position is not finite in `f32`; `xyz` are its
/// coordinates in the file's precision, where a double can be finite but beyond `f32`.
fn non_finite_position(xyz: [f64; 3]) -> String {
    let beyond = xyz.iter().find(|x| !(**x as f32).is_finite());
    match beyond {
        Some(x) if xyz.iter().all(|x| x.is_finite()) => {
            format!("coordinate {x:e} is beyond single precision (largest magnitude 3.4e38)")
        }
        _ => format!(
            "non-finite coordinate {}",
            Vec3::from(xyz.map(|x| x as f32))
        ),
    }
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

/// Collects the polygons of the index lists into the soup: a face row's indices are one
/// polygon; a strip row's indices each make a triangle with the two before them.
struct Polygons<'s> {
    soup: &'s mut PolygonSoup,
    vertex_count: u32,
    /// The strip being read: its last two vertices, and how many it has had since its
    /// start or its last restart.
    strip: [u32; 2],
    strip_len: usize,
}

impl<'s> Polygons<'s> {
    fn new(soup: &'s mut PolygonSoup, vertex_count: u32) -> Self {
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

    /// Adds corner `v` to the face being read.
    #[inline]
    fn face_corner(&mut self, v: i64) -> std::result::Result<(), String> {
        if !(0..i64::from(self.vertex_count)).contains(&v) {
            return Err(self.out_of_range(v));
        }
        self.soup.polygon_vertices.push(v as u32);
        Ok(())
    }

    /// Ends the face being read.
    #[inline]
    fn end_face(&mut self, path: &Path) -> Result<()> {
        let end = super::to_u32(self.soup.polygon_vertices.len(), path, "number of corners")?;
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
    fn strip_index(&mut self, v: i64, path: &Path) -> Result<(), StripError> {
        if v == -1 {
            self.strip_len = 0;
            return Ok(());
        }
        if !(0..i64::from(self.vertex_count)).contains(&v) {
            return Err(StripError::Index(self.out_of_range(v)));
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
            self.end_face(path).map_err(StripError::Soup)?;
        }
        self.strip = [b, v];
        self.strip_len += 1;
        Ok(())
    }
}

/// Why a strip's index was not taken: a bad index (for the caller to place in the file)
/// or a soup past 32-bit indices.
enum StripError {
    Index(String),
    Soup(Error),
}

/// Reads a binary body.
fn read_binary(
    bytes: &[u8],
    header: &Header,
    target: &Target,
    soup: &mut PolygonSoup,
    path: &Path,
    progress: &mut dyn FnMut(usize),
) -> Result<()> {
    let offset = header.body_start;
    let body = &bytes[offset..];
    let big = header.encoding == Encoding::BigEndian;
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
    for (e, element) in header.elements.iter().enumerate() {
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
            if e == target.vertex {
                read_fixed_vertices(&body[pos..pos + len], stride, &fields, big, target, soup)
                    .map_err(|(r, m)| element_error(b"vertex", r as u64, pos + r * stride, m))?;
            }
            pos += len;
            progress(offset + pos);
            continue;
        }
        let mut polygons = Polygons::new(soup, target.vertex_count);
        let mut report = |at: usize| progress(offset + at);
        pos = match plain_index_rows(element, e, target) {
            Some(layout) => read_plain_index_rows(
                body,
                pos,
                element,
                &layout,
                big,
                &mut polygons,
                path,
                &mut report,
            )
            .map_err(|(row, at, m)| element_error(element.name, row, at, m))?,
            None => read_rows(
                body,
                pos,
                element,
                e,
                big,
                target,
                &mut polygons,
                path,
                &mut report,
            )
            .map_err(|(row, at, m)| element_error(element.name, row, at, m))?,
        };
        progress(offset + pos);
    }
    Ok(())
}

/// Reads the vertex element's rows of scalars, `stride` bytes each; on a bad vertex, its
/// row and the message.
fn read_fixed_vertices(
    rows: &[u8],
    stride: usize,
    fields: &[(usize, Scalar)],
    big: bool,
    target: &Target,
    soup: &mut PolygonSoup,
) -> std::result::Result<(), (usize, String)> {
    let [x, y, z] = target.layout.xyz.map(|i| fields[i]);
    let uv = target.layout.uv.map(|[u, v]| [fields[u], fields[v]]);
    for (r, row) in rows.chunks_exact(stride.max(1)).enumerate() {
        let get = |(at, s): (usize, Scalar)| s.float(&row[at..], big);
        let p = Vec3::new(get(x), get(y), get(z));
        if !p.is_finite() {
            let get = |(at, s): (usize, Scalar)| s.float64(&row[at..], big);
            return Err((r, non_finite_position([get(x), get(y), get(z)])));
        }
        soup.positions.push(p);
        if let Some([u, v]) = uv {
            let t = Vec2::new(get(u), get(v));
            if !t.is_finite() {
                return Err((r, format!("non-finite texture coordinate {t}")));
            }
            soup.uvs.push(t);
        }
    }
    Ok(())
}

/// The row layout of a surface element whose only list is its index list, with a
/// `uchar` count and 32-bit indices, as nearly every writer writes it.
struct PlainIndexRows {
    surface: Surface,
    /// Sizes of the scalars before the list and after it, and their sums.
    before: Vec<usize>,
    after: Vec<usize>,
    before_len: usize,
    after_len: usize,
    signed: bool,
}

impl PlainIndexRows {
    /// Where, reading scalars of `sizes` from `pos`, the first one past the body's end
    /// starts.
    fn first_missing(sizes: &[usize], mut pos: usize, body_len: usize) -> usize {
        for &size in sizes {
            if pos + size > body_len {
                return pos;
            }
            pos += size;
        }
        pos
    }
}

fn plain_index_rows(element: &Element, e: usize, target: &Target) -> Option<PlainIndexRows> {
    let (list, surface) = target
        .surfaces
        .iter()
        .find(|&&(s, _, _)| s == e)
        .map(|&(_, list, surface)| (list, surface))?;
    let signed = match element.properties[list].1 {
        Property::List {
            count: Scalar::U8,
            item: Scalar::I32,
        } => true,
        Property::List {
            count: Scalar::U8,
            item: Scalar::U32,
        } => false,
        _ => return None,
    };
    let (mut before, mut after) = (Vec::new(), Vec::new());
    for (i, (_, p)) in element.properties.iter().enumerate() {
        match p {
            Property::Scalar(s) if i < list => before.push(s.size()),
            Property::Scalar(s) => after.push(s.size()),
            Property::List { .. } if i == list => {}
            Property::List { .. } => return None,
        }
    }
    Some(PlainIndexRows {
        surface,
        before_len: before.iter().sum(),
        after_len: after.iter().sum(),
        before,
        after,
        signed,
    })
}

/// A binary row's error: the row, the byte offset in the body, and the message.
type RowError = (u64, usize, String);

/// Reads the rows of a [`PlainIndexRows`] element from `pos`, with the same checks and
/// messages as [`read_rows`]; returns where the element ends.
#[allow(clippy::too_many_arguments)]
fn read_plain_index_rows(
    body: &[u8],
    mut pos: usize,
    element: &Element,
    layout: &PlainIndexRows,
    big: bool,
    polygons: &mut Polygons,
    path: &Path,
    progress: &mut dyn FnMut(usize),
) -> std::result::Result<usize, RowError> {
    let truncated = |row: u64, at: usize| (row, at, "truncated file: the file ends".to_string());
    let index = |c: &[u8]| {
        let raw = get!(c, big, u32, 4);
        if layout.signed {
            i64::from(raw as i32)
        } else {
            i64::from(raw)
        }
    };
    for row in 0..element.count {
        if row % PROGRESS_ROWS == 0 {
            progress(pos);
        }
        let row_start = pos;
        if body.len() < pos + layout.before_len + 1 {
            let at = PlainIndexRows::first_missing(&layout.before, pos, body.len());
            return Err(truncated(row, at));
        }
        pos += layout.before_len;
        let n = usize::from(body[pos]);
        pos += 1;
        if layout.surface == Surface::Faces && n < 3 {
            return Err((
                row,
                row_start,
                format!("face has {n} corners, at least 3 are needed"),
            ));
        }
        let items = body
            .get(pos..pos + 4 * n)
            .ok_or_else(|| truncated(row, pos))?;
        match layout.surface {
            Surface::Faces => {
                for c in items.chunks_exact(4) {
                    polygons
                        .face_corner(index(c))
                        .map_err(|m| (row, row_start, m))?;
                }
                polygons
                    .end_face(path)
                    .map_err(|e| (row, row_start, e.to_string()))?;
            }
            Surface::Strips => {
                polygons.start_strip();
                for c in items.chunks_exact(4) {
                    polygons
                        .strip_index(index(c), path)
                        .map_err(|e| strip_error(e, row, row_start))?;
                }
            }
        }
        pos += 4 * n;
        if body.len() < pos + layout.after_len {
            let at = PlainIndexRows::first_missing(&layout.after, pos, body.len());
            return Err(truncated(row, at));
        }
        pos += layout.after_len;
    }
    Ok(pos)
}

fn strip_error(e: StripError, row: u64, at: usize) -> RowError {
    match e {
        StripError::Index(m) => (row, at, m),
        StripError::Soup(e) => (row, at, e.to_string()),
    }
}

/// Reads the rows of an element with lists from `pos`, property by property; returns where
/// the element ends.
#[allow(clippy::too_many_arguments)]
fn read_rows(
    body: &[u8],
    mut pos: usize,
    element: &Element,
    e: usize,
    big: bool,
    target: &Target,
    polygons: &mut Polygons,
    path: &Path,
    progress: &mut dyn FnMut(usize),
) -> std::result::Result<usize, RowError> {
    for row in 0..element.count {
        if row % PROGRESS_ROWS == 0 {
            progress(pos);
        }
        let row_start = pos;
        let truncated = |pos: usize| (row, pos, "truncated file: the file ends".to_string());
        // In the file's precision, so that a double beyond f32 is named as such.
        let mut position = [0.0f64; 3];
        let mut uv = [0.0f32; 2];
        for (i, (_, p)) in element.properties.iter().enumerate() {
            match *p {
                Property::Scalar(s) => {
                    let b = body
                        .get(pos..pos + s.size())
                        .ok_or_else(|| truncated(pos))?;
                    if e == target.vertex {
                        if let Some(axis) = target.layout.xyz.iter().position(|&a| a == i) {
                            position[axis] = s.float64(b, big);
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
                    let surface = target.surface(e, i);
                    if n < 0 || (surface == Some(Surface::Faces) && n < 3) {
                        return Err((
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
                    let items = body[pos..pos + len].chunks_exact(item.size());
                    match surface {
                        Some(Surface::Faces) => {
                            for c in items {
                                polygons
                                    .face_corner(item.int(c, big))
                                    .map_err(|m| (row, row_start, m))?;
                            }
                            polygons
                                .end_face(path)
                                .map_err(|e| (row, row_start, e.to_string()))?;
                        }
                        Some(Surface::Strips) => {
                            polygons.start_strip();
                            for c in items {
                                polygons
                                    .strip_index(item.int(c, big), path)
                                    .map_err(|e| strip_error(e, row, row_start))?;
                            }
                        }
                        None => {}
                    }
                    pos += len;
                }
            }
        }
        if e == target.vertex {
            let p = Vec3::from(position.map(|x| x as f32));
            let t = Vec2::from(uv);
            if !p.is_finite() {
                return Err((row, row_start, non_finite_position(position)));
            }
            if !t.is_finite() {
                return Err((row, row_start, format!("non-finite texture coordinate {t}")));
            }
            polygons.soup.positions.push(p);
            if target.layout.uv.is_some() {
                polygons.soup.uvs.push(t);
            }
        }
    }
    Ok(pos)
}

/// The next line of an ASCII body that holds anything; blank lines are skipped.
fn next_row<'a>(lines: &mut Lines<'a>) -> Option<(usize, &'a [u8])> {
    lines.find(|(_, line)| Tokens::new(line).next().is_some())
}

/// Reads an ASCII body, one element a line as the format has it; `lines` continues after
/// the `end_header` line.
fn read_ascii(
    mut lines: Lines<'_>,
    header: &Header,
    target: &Target,
    soup: &mut PolygonSoup,
    path: &Path,
    progress: &mut dyn FnMut(usize),
) -> Result<()> {
    let err = |line: usize, message: String| parse_error(path, Some(line), message);
    let elements = &header.elements;
    let mut polygons = Polygons::new(soup, target.vertex_count);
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
                err(
                    last_line,
                    format!(
                        "truncated file: {row} of {} '{name}' elements, then the file ends",
                        element.count
                    ),
                )
            })?;
            last_line = number;
            let mut tokens = Tokens::new(line);
            // A short last line is a file cut off; a short line before others, a bad row.
            let ends_early = |what: String| {
                if next_row(&mut lines.clone()).is_none() {
                    err(
                        number,
                        format!(
                            "truncated file: {name} {row} of {} is incomplete",
                            element.count
                        ),
                    )
                } else {
                    err(number, format!("{name} {row}: the line ends {what}"))
                }
            };
            let bad_value = |message: String| err(number, format!("{name} {row}: {message}"));
            let mut position = [0.0f32; 3];
            let mut uv = [0.0f32; 2];
            for (i, (property, p)) in element.properties.iter().enumerate() {
                match *p {
                    Property::Scalar(s) => {
                        let t = tokens
                            .next()
                            .ok_or_else(|| ends_early(format!("before {}", quote(property))))?;
                        if e != target.vertex {
                            continue;
                        }
                        let axis = target.layout.xyz.iter().position(|&a| a == i);
                        let k = target
                            .layout
                            .uv
                            .and_then(|uv| uv.iter().position(|&a| a == i));
                        let what = match (axis, k) {
                            (Some(_), _) => "coordinate",
                            (_, Some(_)) => "texture coordinate",
                            _ => continue,
                        };
                        let value = if s.is_integer() {
                            s.ascii_int(t, || quote(property)).map_err(bad_value)? as f32
                        } else {
                            super::parse_coordinate(t, line, what).map_err(bad_value)?
                        };
                        match (axis, k) {
                            (Some(a), _) => position[a] = value,
                            (_, Some(k)) => uv[k] = value,
                            _ => {}
                        }
                    }
                    Property::List { count, item } => {
                        let t = tokens
                            .next()
                            .ok_or_else(|| ends_early(format!("before {}", quote(property))))?;
                        let n = count
                            .ascii_int(t, || format!("the length of {}", quote(property)))
                            .map_err(bad_value)?;
                        if n < 0 {
                            return Err(bad_value(format!("negative list length {n}")));
                        }
                        let surface = target.surface(e, i);
                        if surface == Some(Surface::Faces) && n < 3 {
                            return Err(err(
                                number,
                                format!("face {row} has {n} corners, at least 3 are needed"),
                            ));
                        }
                        if surface == Some(Surface::Strips) {
                            polygons.start_strip();
                        }
                        for c in 0..n {
                            let t = tokens.next().ok_or_else(|| {
                                ends_early(format!("after {c} of the {n} {}", quote(property)))
                            })?;
                            let Some(surface) = surface else {
                                continue;
                            };
                            let v = item.ascii_int(t, || quote(property)).map_err(bad_value)?;
                            match surface {
                                Surface::Faces => polygons.face_corner(v).map_err(bad_value)?,
                                Surface::Strips => match polygons.strip_index(v, path) {
                                    Ok(()) => {}
                                    Err(StripError::Index(m)) => return Err(bad_value(m)),
                                    Err(StripError::Soup(e)) => return Err(e),
                                },
                            }
                        }
                        if surface == Some(Surface::Faces) {
                            polygons.end_face(path)?;
                        }
                    }
                }
            }
            if let Some(t) = tokens.next() {
                return Err(bad_value(format!(
                    "unexpected {} after the values the header declares",
                    quote(t)
                )));
            }
            if e == target.vertex {
                polygons.soup.positions.push(Vec3::from(position));
                if target.layout.uv.is_some() {
                    polygons.soup.uvs.push(Vec2::from(uv));
                }
            }
        }
    }
    if let Some((number, _)) = next_row(&mut lines) {
        let last = elements.last().map_or(&b""[..], |e| e.name);
        return Err(err(
            number,
            format!(
                "data after the {} '{}' elements the header declares",
                elements.last().map_or(0, |e| e.count),
                String::from_utf8_lossy(last)
            ),
        ));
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
                    2 5 6\n3 0 1 2 255\n4 0 2 3 1 0\n";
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

    /// The header of the fuzz cases x_ply_*.ply: three float vertices and one face.
    const TRIANGLE_HEADER: &str = "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\n\
                                   property float y\nproperty float z\nelement face 1\n\
                                   property list uchar int vertex_indices\nend_header\n";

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

    #[test]
    fn binary_doubles_beyond_single_precision_are_named() {
        // Both readers of binary rows: fixed-size rows, and rows with a list to walk.
        for list in [false, true] {
            let mut bytes = format!(
                "ply\nformat binary_little_endian 1.0\nelement vertex 3\nproperty double x\n\
                 property double y\nproperty double z\n{}element face 1\n\
                 property list uchar int vertex_indices\nend_header\n",
                if list {
                    "property list uchar uchar extra\n"
                } else {
                    ""
                }
            )
            .into_bytes();
            let header = bytes.len();
            let vertices = [[0.0, 0.0, 0.0], [1.0, 1e308, 0.0], [0.0, f64::NAN, 1e308]];
            for v in vertices {
                for x in v {
                    bytes.extend_from_slice(&x.to_le_bytes());
                }
                if list {
                    bytes.push(0);
                }
            }
            bytes.push(3);
            for c in [0i32, 1, 2] {
                bytes.extend_from_slice(&c.to_le_bytes());
            }
            let row = 24 + usize::from(list);
            let (_, message) = parse_failure(parse(&bytes));
            assert_eq!(
                message,
                format!(
                    "vertex 1 (byte offset {}): coordinate 1e308 is beyond single precision \
                     (largest magnitude 3.4e38)",
                    header + row
                )
            );
            // With a NaN beside it, the row is non-finite whatever the precision.
            let at = header + row + 8;
            bytes[at..at + 8].copy_from_slice(&1.0f64.to_le_bytes());
            let (_, message) = parse_failure(parse(&bytes));
            assert!(
                message.starts_with(&format!(
                    "vertex 2 (byte offset {}): non-finite coordinate",
                    header + 2 * row
                )),
                "{message}"
            );
        }
    }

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

    #[test]
    fn plain_face_rows_read_as_the_general_reader_does() {
        // The fast reader of `uchar`-counted 32-bit index rows against the walk over the
        // properties, on the same rows: every truncation of the body, and bad rows.
        let head = "ply\nformat binary_big_endian 1.0\nelement vertex 3\nproperty float x\n\
                    property float y\nproperty float z\nelement face 3\nproperty uchar flags\n\
                    property list uchar uint vertex_indices\nproperty short a\n\
                    property uchar b\nend_header\n";
        let mut full = head.as_bytes().to_vec();
        for i in 0..9 {
            full.extend_from_slice(&(i as f32).to_be_bytes());
        }
        let face = |bytes: &mut Vec<u8>, corners: &[u32]| {
            bytes.push(1);
            bytes.push(corners.len() as u8);
            for c in corners {
                bytes.extend_from_slice(&c.to_be_bytes());
            }
            bytes.extend_from_slice(&[0, 2, 3]);
        };
        face(&mut full, &[0, 1, 2]);
        face(&mut full, &[2, 1, 0, 1]);
        face(&mut full, &[1, 2, 0]);
        let mut bad_index = full.clone();
        let at = bad_index.len() - 7;
        bad_index[at] = 9;
        let mut two_corners = full.clone();
        let at = two_corners.len() - 3 - 12 - 1;
        two_corners[at] = 2;
        let mut variants: Vec<Vec<u8>> = (0..=full.len() - head.len())
            .map(|cut| full[..head.len() + cut].to_vec())
            .collect();
        variants.extend([bad_index, two_corners]);
        for bytes in &variants {
            let header = parse_header(bytes, Path::new("t.ply")).unwrap();
            let target = locate(&header.elements).unwrap();
            let body = &bytes[header.body_start..];
            let element = &header.elements[1];
            let layout = plain_index_rows(element, 1, &target).expect("a plain layout");
            let start = 36.min(body.len());
            let (mut a, mut b) = (
                allocate(&header.elements, &target),
                allocate(&header.elements, &target),
            );
            let fast = read_plain_index_rows(
                body,
                start,
                element,
                &layout,
                true,
                &mut Polygons::new(&mut a, 3),
                Path::new("t.ply"),
                &mut |_| {},
            );
            let general = read_rows(
                body,
                start,
                element,
                1,
                true,
                &target,
                &mut Polygons::new(&mut b, 3),
                Path::new("t.ply"),
                &mut |_| {},
            );
            assert_eq!(fast, general, "{} bytes of body", body.len());
            if fast.is_ok() {
                assert_eq!(a, b);
            }
        }
    }

    #[test]
    fn header_rejects_duplicates_and_unknown_versions() {
        let cases: &[(String, usize, &str)] = &[
            // x_ply_dup_x.ply
            (
                TRIANGLE_HEADER.replace("property float x\n", "property float x\nproperty float x\n"),
                5,
                "property \"x\" is declared twice in element \"vertex\"",
            ),
            // x_ply_dup_prop.ply
            (
                TRIANGLE_HEADER.replace(
                    "property list uchar int vertex_indices\n",
                    "property list uchar int vertex_indices\nproperty list uchar int vertex_indices\n",
                ),
                9,
                "property \"vertex_indices\" is declared twice in element \"face\"",
            ),
            (
                TRIANGLE_HEADER.replace("element face 1\n", "element vertex 1\nelement face 1\n"),
                7,
                "element \"vertex\" is declared twice",
            ),
            // x_ply_ascii_v2.ply
            (
                TRIANGLE_HEADER.replace("1.0", "2.0"),
                2,
                "unsupported PLY version \"2.0\" (expected 1.0)",
            ),
            (
                TRIANGLE_HEADER.replace(" 1.0", ""),
                2,
                "the 'format' line has no version (expected 1.0)",
            ),
        ];
        for (text, line, problem) in cases {
            let (l, message) = parse_failure(parse(
                format!("{text}0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n").as_bytes(),
            ));
            assert_eq!(l, Some(*line), "{text:?}: {message}");
            assert!(message.contains(problem), "{text:?}: {message}");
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
