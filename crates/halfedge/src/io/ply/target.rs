//! What the body's reader needs from the header: the vertex element and where its
//! coordinates are, the face and strip elements with their index lists (or a message
//! saying which is missing), the check that the body can hold the declared counts, and
//! the soup allocated for them.

use super::header::{Element, Encoding, Header, Property};
use crate::io::quote;
use crate::soup::PolygonSoup;

/// Where the vertex element's properties of interest are.
pub(super) struct VertexLayout {
    pub(super) xyz: [usize; 3],
    pub(super) uv: Option<[usize; 2]>,
}

/// How the rows of an index list make polygons.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(super) enum Surface {
    /// `element face`: each row is one polygon.
    Faces,
    /// `element tristrips`: each row is a triangle strip, restarted by `-1`.
    Strips,
}

/// What the body's reader fills in, and from which elements.
pub(super) struct Target {
    pub(super) vertex: usize,
    pub(super) layout: VertexLayout,
    /// The elements whose index lists make the surface, in file order: the element, its
    /// index-list property, and how its rows make polygons.
    pub(super) surfaces: Vec<(usize, usize, Surface)>,
    pub(super) vertex_count: u32,
}

impl Target {
    /// How property `property` of element `element` makes polygons, if it does.
    pub(super) fn surface(&self, element: usize, property: usize) -> Option<Surface> {
        self.surfaces
            .iter()
            .find(|&&(e, p, _)| e == element && p == property)
            .map(|&(_, _, s)| s)
    }
}

/// Finds the elements and properties the reader needs, or says which is missing.
pub(super) fn locate(elements: &[Element]) -> std::result::Result<Target, String> {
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
pub(super) fn check_body_size(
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
pub(super) fn allocate(elements: &[Element], target: &Target) -> PolygonSoup {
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
