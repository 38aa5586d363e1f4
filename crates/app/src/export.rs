//! What both front-ends write of a segmented mesh: the benchmark's `.seg`, the mesh coloured
//! by patch, and one mesh file per patch. The `segment` tool and the window call the same
//! functions with the same names, so that for the same mesh and labels they write the same
//! bytes.
//!
//! # Labels per input polygon
//!
//! The decomposition labels the builder's triangles; the benchmark's `.seg` needs one label
//! per polygon of the *input*, in the input's order. [`Segmentation`] maps back (by the
//! library's one rule, [`decompose::seg::polygon_labels`], which also says what becomes of
//! polygons the builder dropped) and derives every file from that one labelling: a triangle
//! takes its polygon's label, so the `.seg`, the coloured mesh and the parts always agree.
//! [`triangle_labels`] reads such a labelling back onto the triangles
//! ([`decompose::seg::triangle_labels`]), for opening a `.seg` to go on editing it.
//!
//! Which polygons are the input ([`Polygons`]):
//! - [`Polygons::Input`]: the polygons of the file the mesh was built from
//!   (`Mesh::from_soup`), whose `face_source` maps each triangle to its polygon. What
//!   `segment` always exports, and the window while a model's mesh is the one built from its
//!   file.
//! - [`Polygons::Triangles`]: the mesh's own triangles. For a mesh that no longer is the one
//!   built from a file (in the window: after a subdivision, a hole fill or a cut), whose
//!   faces the file's polygons do not describe: the `.seg` then labels the mesh's
//!   triangles, and the coloured mesh is written over them.
//!
//! # Files
//!
//! For an output name `NAME` (the input's file stem): [`seg_file_name`] `NAME.seg`,
//! [`coloured_file_name`] `NAME.colored.ply`, and [`part_file_name`] `NAME.partK.obj` for
//! the patch of label `K` (with a `.mtl` beside it when the OBJ writer makes one: when the
//! part has colours or a texture). Every file is written with
//! [`halfedge::io::write_atomically`]: all or nothing.
//!
//! # Colours
//!
//! The coloured mesh takes the renderer's palette through the same patch colouring
//! ([`crate::render::colouring`]: touching patches get different, distant colours), computed
//! over the exported triangles' labels. That colouring depends on the partition alone, so
//! `segment`'s coloured PLY and its PNG show the same colour for each patch. The window, whose
//! colours may have been kept through steps that renumbered or changed patches, hands its own
//! with [`Segmentation::with_colours`], so the file shows what the window does.

use std::path::{Path, PathBuf};

use halfedge::io::Attributes;
use halfedge::{Mesh, PolygonSoup};

use crate::render::colouring::{PatchColours, colour_patches};

/// What can go wrong exporting a segmentation.
#[derive(Debug, thiserror::Error)]
pub enum ExportError {
    /// The labels are not one per triangle of the mesh.
    #[error("{labels} labels for a mesh of {faces} triangles")]
    LabelCount {
        /// Labels given.
        labels: usize,
        /// Triangles of the mesh.
        faces: usize,
    },
    /// The labels do not fit the input polygons ([`decompose::seg::polygon_labels`] and
    /// [`decompose::seg::triangle_labels`] say how), e.g. the mesh was not built from them.
    #[error(transparent)]
    Labels(#[from] decompose::Error),
    /// A segmentation read back over [`Polygons::Triangles`] does not hold one label per
    /// triangle.
    #[error("{labels} labels for {polygons} {what} (one label per face needed)")]
    PolygonCount {
        /// Labels given.
        labels: usize,
        /// Polygons (or triangles) they should label.
        polygons: usize,
        /// What the faces are ("triangles").
        what: &'static str,
    },
    /// Writing or cutting failed; the message names the file.
    #[error(transparent)]
    Mesh(#[from] halfedge::Error),
}

/// The polygons an export labels: see the module documentation.
#[derive(Clone, Copy, Debug)]
pub enum Polygons<'a> {
    /// The polygons of the file the mesh was built from.
    Input(&'a PolygonSoup),
    /// The mesh's own triangles.
    Triangles,
}

/// `NAME.seg`.
pub fn seg_file_name(name: &str) -> String {
    format!("{name}.seg")
}

/// `NAME.colored.ply`.
pub fn coloured_file_name(name: &str) -> String {
    format!("{name}.colored.ply")
}

/// `NAME.partK.obj`, the part of label `label`.
pub fn part_file_name(name: &str, label: u32) -> String {
    format!("{name}.part{label}.obj")
}

/// The label `K` of a part file of `name`, `NAME.partK.obj` or its material library
/// `NAME.partK.mtl`; `None` for any other file name.
pub fn part_label(name: &str, file_name: &str) -> Option<u32> {
    let rest = file_name.strip_prefix(name)?.strip_prefix(".part")?;
    let number = rest
        .strip_suffix(".obj")
        .or_else(|| rest.strip_suffix(".mtl"))?;
    if number.is_empty() || !number.bytes().all(|b| b.is_ascii_digit()) {
        return None;
    }
    number.parse().ok()
}

/// A mesh, the polygons it is exported over and one label each: what the files are made of.
#[derive(Clone, Debug)]
pub struct Segmentation<'a> {
    mesh: &'a Mesh,
    polygons: Polygons<'a>,
    polygon_labels: Vec<u32>,
    triangle_labels: Vec<u32>,
    dropped: usize,
    /// The palette slot of each normalised label.
    colours: PatchColours,
}

impl<'a> Segmentation<'a> {
    /// The segmentation of `mesh` whose triangles have `labels` (e.g. a decomposition's),
    /// exported over `polygons`. The labels are normalised to `0..m` in order of first
    /// appearance over the polygons.
    ///
    /// Fails when `labels` are not one per triangle, and, for [`Polygons::Input`], when a
    /// triangle's `face_source` is not a polygon of the input.
    pub fn new(
        mesh: &'a Mesh,
        polygons: Polygons<'a>,
        labels: &[u32],
    ) -> Result<Self, ExportError> {
        if labels.len() != mesh.num_faces() {
            return Err(ExportError::LabelCount {
                labels: labels.len(),
                faces: mesh.num_faces(),
            });
        }
        let (polygon_labels, triangle_labels, dropped) = match polygons {
            Polygons::Input(soup) => {
                let decompose::seg::PolygonLabels {
                    labels: by_polygon,
                    dropped,
                    ..
                } = decompose::seg::polygon_labels(soup, mesh, labels)?;
                let by_triangle = mesh
                    .face_source()
                    .iter()
                    .map(|&p| by_polygon[p as usize])
                    .collect();
                (by_polygon, by_triangle, dropped)
            }
            Polygons::Triangles => {
                let normalised = decompose::seg::normalise_labels(labels);
                (normalised.clone(), normalised, 0)
            }
        };
        let as_options: Vec<Option<u32>> = triangle_labels.iter().map(|&l| Some(l)).collect();
        let colours = colour_patches(mesh, &as_options, None);
        Ok(Self {
            mesh,
            polygons,
            polygon_labels,
            triangle_labels,
            dropped,
            colours,
        })
    }

    /// The same segmentation coloured as `colours` colours `labels`, the labels given to
    /// [`Segmentation::new`] (one a triangle): each exported patch takes the slot of the label
    /// of its first triangle, so the coloured file shows what the window shows. A patch
    /// whose label `colours` lacks keeps the slot [`Segmentation::new`] gave it.
    pub fn with_colours(mut self, labels: &[u32], colours: &PatchColours) -> Self {
        let mut pairs: Vec<(u32, u32)> = self.colours.pairs().collect();
        let mut seen = vec![false; pairs.len()];
        for (&exported, &given) in self.triangle_labels.iter().zip(labels) {
            let Ok(i) = pairs.binary_search_by_key(&exported, |&(l, _)| l) else {
                continue;
            };
            if !seen[i] {
                seen[i] = true;
                if let Some(slot) = colours.slot(given) {
                    pairs[i].1 = slot;
                }
            }
        }
        self.colours = PatchColours::from_pairs(pairs);
        self
    }

    /// The palette slot of each exported (normalised) label.
    pub fn colours(&self) -> &PatchColours {
        &self.colours
    }

    /// One label per polygon, `0..m`: what the `.seg` holds.
    pub fn polygon_labels(&self) -> &[u32] {
        &self.polygon_labels
    }

    /// One label per triangle of the mesh: its polygon's.
    pub fn triangle_labels(&self) -> &[u32] {
        &self.triangle_labels
    }

    /// Polygons that had no triangle of their own and took a neighbour's label.
    pub fn dropped(&self) -> usize {
        self.dropped
    }

    /// Writes the `.seg`: one label per polygon, one a line.
    pub fn write_seg(&self, path: &Path) -> Result<(), ExportError> {
        Ok(decompose::seg::write_seg(path, &self.polygon_labels)?)
    }

    /// Writes the polygons coloured by patch, in the format of `path`'s extension (PLY: one
    /// `red green blue` a face; OBJ: one material a colour; OFF: a colour after the indices).
    pub fn write_coloured(&self, path: &Path) -> Result<(), ExportError> {
        let colours: Vec<[u8; 3]> = self
            .polygon_labels
            .iter()
            .map(|&l| self.colours.colour_bytes(Some(l)))
            .collect();
        let attributes = Attributes {
            face_colors: Some(&colours),
        };
        match self.polygons {
            Polygons::Input(soup) => halfedge::io::write_soup(path, soup, &attributes)?,
            Polygons::Triangles => halfedge::io::write(path, self.mesh, &attributes)?,
        }
        Ok(())
    }

    /// Cuts the mesh into one part per label and writes each into `folder` as
    /// [`part_file_name`]`(name, K)`. Returns the paths written, in label order.
    pub fn write_parts(&self, folder: &Path, name: &str) -> Result<Vec<PathBuf>, ExportError> {
        let parts = halfedge::cut::cut_by_labels(self.mesh, &self.triangle_labels)?;
        let mut written = Vec::with_capacity(parts.len());
        for part in &parts {
            let path = folder.join(part_file_name(name, part.label));
            halfedge::io::write(&path, &part.mesh, &Attributes::default())?;
            written.push(path);
        }
        Ok(written)
    }
}

/// The labels of a segmentation read back (a `.seg` as [`Segmentation::write_seg`] writes
/// it, one label per polygon of `polygons`), given to the triangles of `mesh`: each triangle
/// takes its polygon's label. The inverse of the export, so that a `.seg` saved from a model
/// opens on it again with the same patches. Labels are kept as they are (not renumbered);
/// a polygon the builder dropped has no triangle, and its label is not used.
///
/// Fails when the labels are not one per polygon (one per triangle for
/// [`Polygons::Triangles`]), and, for [`Polygons::Input`], when a triangle's `face_source`
/// is not a polygon of the input.
pub fn triangle_labels(
    mesh: &Mesh,
    polygons: Polygons<'_>,
    polygon_labels: &[u32],
) -> Result<Vec<u32>, ExportError> {
    match polygons {
        Polygons::Input(soup) => Ok(decompose::seg::triangle_labels(soup, mesh, polygon_labels)?),
        Polygons::Triangles if polygon_labels.len() != mesh.num_faces() => {
            Err(ExportError::PolygonCount {
                labels: polygon_labels.len(),
                polygons: mesh.num_faces(),
                what: "triangles",
            })
        }
        Polygons::Triangles => Ok(polygon_labels.to_vec()),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use glam::Vec3;

    /// Two triangles, a quad split in two, and a degenerate polygon (repeats vertex 4)
    /// touching the third triangle only through vertices 3 and 4.
    fn soup_with_a_quad_and_a_degenerate_polygon() -> PolygonSoup {
        let mut soup = PolygonSoup::from_triangles(
            vec![
                Vec3::new(0.0, 0.0, 0.0),
                Vec3::new(1.0, 0.0, 0.0),
                Vec3::new(0.0, 1.0, 0.0),
                Vec3::new(1.0, 1.0, 0.0),
                Vec3::new(2.0, 1.0, 0.0),
                Vec3::new(2.0, 0.0, 0.0),
            ],
            &[[0, 1, 2], [1, 3, 2]],
        );
        soup.push_polygon(&[1, 5, 4, 3]);
        soup.push_polygon(&[4, 4, 3]);
        soup
    }

    #[test]
    fn dropped_polygons_take_a_neighbours_label() {
        let soup = soup_with_a_quad_and_a_degenerate_polygon();
        let (mesh, report) = Mesh::from_soup(&soup).unwrap();
        assert_eq!(report.degenerate_faces, 1);
        assert_eq!(mesh.num_faces(), 4, "two triangles and the quad's two");
        assert_eq!(mesh.face_source(), [0, 1, 2, 2]);
        let by_polygon = decompose::seg::polygon_labels(&soup, &mesh, &[7, 7, 3, 3]).unwrap();
        assert_eq!(by_polygon.dropped, 1);
        // 7 → 0, 3 → 1; the dropped polygon's first labelled vertex is 4, of label 3.
        assert_eq!(by_polygon.labels, vec![0, 0, 1, 1]);
    }

    #[test]
    fn a_polygon_takes_its_largest_triangles_label() {
        // A triangle, then a quad (0,0) (4,0) (4,1) (0,3) whose two triangles have areas 2
        // and 6 whichever diagonal the builder takes.
        let mut soup = PolygonSoup::from_triangles(
            vec![
                Vec3::new(10.0, 0.0, 0.0),
                Vec3::new(11.0, 0.0, 0.0),
                Vec3::new(10.0, 1.0, 0.0),
                Vec3::new(0.0, 0.0, 0.0),
                Vec3::new(4.0, 0.0, 0.0),
                Vec3::new(4.0, 1.0, 0.0),
                Vec3::new(0.0, 3.0, 0.0),
            ],
            &[[0, 1, 2]],
        );
        soup.push_polygon(&[3, 4, 5, 6]);
        let (mesh, _) = Mesh::from_soup(&soup).unwrap();
        assert_eq!(mesh.face_source(), [0, 1, 1]);
        let larger = if mesh.face_area(halfedge::FaceId(1)) > mesh.face_area(halfedge::FaceId(2)) {
            1
        } else {
            2
        };
        let mut labels = [1, 1, 1];
        labels[larger] = 2;
        // The triangle's 1 becomes 0; the quad takes the 2 of its larger triangle, so 1.
        let by_polygon = decompose::seg::polygon_labels(&soup, &mesh, &labels).unwrap();
        assert_eq!((by_polygon.labels, by_polygon.dropped), (vec![0, 1], 0));
        let segmentation = Segmentation::new(&mesh, Polygons::Input(&soup), &labels).unwrap();
        assert_eq!(segmentation.polygon_labels(), [0, 1]);
        assert_eq!(
            segmentation.triangle_labels(),
            [0, 1, 1],
            "both take the quad's"
        );
    }

    #[test]
    fn labels_must_fit_the_mesh_and_the_mesh_its_input() {
        let soup = soup_with_a_quad_and_a_degenerate_polygon();
        let (mesh, _) = Mesh::from_soup(&soup).unwrap();
        let err = Segmentation::new(&mesh, Polygons::Input(&soup), &[0; 3]).unwrap_err();
        assert_eq!(err.to_string(), "3 labels for a mesh of 4 triangles");
        let mut fewer = PolygonSoup::from_triangles(soup.positions.clone(), &[[0, 1, 2]]);
        fewer.push_polygon(&[1, 3, 2]);
        let err = Segmentation::new(&mesh, Polygons::Input(&fewer), &[0; 4]).unwrap_err();
        assert_eq!(
            err.to_string(),
            "triangle 2 comes from polygon 2, but the input has 2 polygons: the mesh was not \
             built from it"
        );
    }

    #[test]
    fn over_its_triangles_a_mesh_is_labelled_face_by_face() {
        let soup = soup_with_a_quad_and_a_degenerate_polygon();
        let (mesh, _) = Mesh::from_soup(&soup).unwrap();
        let segmentation = Segmentation::new(&mesh, Polygons::Triangles, &[4, 2, 2, 4]).unwrap();
        assert_eq!(segmentation.polygon_labels(), [0, 1, 1, 0]);
        assert_eq!(segmentation.triangle_labels(), [0, 1, 1, 0]);
        assert_eq!(segmentation.dropped(), 0);
    }

    #[test]
    fn a_seg_reads_back_onto_the_triangles_it_was_written_from() {
        let soup = soup_with_a_quad_and_a_degenerate_polygon();
        let (mesh, _) = Mesh::from_soup(&soup).unwrap();
        // face_source is [0, 1, 2, 2]: the quad's two triangles take its label, the
        // dropped polygon's 8 labels nothing.
        let labels = triangle_labels(&mesh, Polygons::Input(&soup), &[4, 6, 5, 8]).unwrap();
        assert_eq!(labels, [4, 6, 5, 5]);
        // What the export writes of them reads back to the same patches.
        let written = Segmentation::new(&mesh, Polygons::Input(&soup), &labels).unwrap();
        let again =
            triangle_labels(&mesh, Polygons::Input(&soup), written.polygon_labels()).unwrap();
        assert_eq!(again, written.triangle_labels());
        assert_eq!(again, [0, 1, 2, 2]);
        let err = triangle_labels(&mesh, Polygons::Input(&soup), &[0; 3]).unwrap_err();
        assert_eq!(
            err.to_string(),
            "3 labels for 4 input polygons (one label per face needed)"
        );
        assert_eq!(
            triangle_labels(&mesh, Polygons::Triangles, &[1, 2, 3, 4]).unwrap(),
            [1, 2, 3, 4]
        );
        let err = triangle_labels(&mesh, Polygons::Triangles, &[1; 5]).unwrap_err();
        assert_eq!(
            err.to_string(),
            "5 labels for 4 triangles (one label per face needed)"
        );
    }

    #[test]
    fn part_names_read_back() {
        assert_eq!(part_file_name("m", 12), "m.part12.obj");
        assert_eq!(part_label("m", "m.part12.obj"), Some(12));
        assert_eq!(part_label("m", "m.part3.mtl"), Some(3));
        for other in [
            "m.part.obj",
            "m.partx.obj",
            "n.part1.obj",
            "m.part1.ply",
            "m.seg",
        ] {
            assert_eq!(part_label("m", other), None, "{other}");
        }
        assert_eq!(seg_file_name("m"), "m.seg");
        assert_eq!(coloured_file_name("m"), "m.colored.ply");
    }
}
