//! The multi-resolution path for big meshes (issue #16): decompose a simplified proxy,
//! carry its labels back, and refine every boundary at full resolution.
//!
//! The parts of a scan do not depend on its resolution, but the exact path's cost grows
//! faster than the face count (the fuzzy bands and the flow networks grow with the mesh).
//! Above `PROXY_TRIGGER_RATIO × Params::proxy_faces` faces (31,250 by default),
//! [`crate::segment_with`] runs:
//!
//! 1. **Simplify** the mesh by quadric edge collapse (`halfedge::simplify`) to a proxy of
//!    about `proxy_faces` faces, with the map from every full-resolution face to the proxy
//!    face it was merged into (`face_map`; each proxy face's preimage is a connected patch
//!    of the full mesh).
//! 2. **Decompose the proxy** with the normal hierarchy and the same parameters (the
//!    face-count parameters, `min_faces` and `min_island`, count proxy faces).
//! 3. **Carry the labels back**: face `f` takes the label of proxy face `face_map[f]`. The
//!    boundaries are now the proxy's staircase, up to a proxy face off the fine crease.
//! 4. **Refine at full resolution.** The band is every full-resolution face whose proxy
//!    face lies within [`BAND_PROXY_RINGS`] rings of a proxy boundary (ring 1: the proxy
//!    faces on a boundary, both sides), so it spans about two proxy faces on either side of
//!    each carried boundary whatever the simplification ratio. Inside it
//!    [`crate::band::relabel_band`] moves each boundary onto the band's minimum cut with the
//!    decomposition's capacities `1 / (1 + Ang / avg(Ang))` (η from `eta_convex`, the mean
//!    over every edge of the full mesh), so the boundary ends on the fine mesh's concave
//!    crease. Only the band's faces get normals and a network; the full mesh's dual graph
//!    is never built.
//! 5. **Map the tree back**: each leaf holds the full-resolution faces of its refined
//!    label, each inner node the union of its children; representatives become the first
//!    full-resolution face of their proxy face.
//!
//! The [`Segmentation`] returned is in full-resolution faces throughout (labels, node
//! faces, representatives). Figures measured on the proxy stay in proxy terms: a node's
//! `cut_cost`, `cut_arcs` and `fuzzy_faces`, and the report's stage timings and
//! distance-path counts. [`RunReport::proxy`](crate::hierarchy::RunReport) says the path
//! ran, with the proxy's size, the band's, and the time of each step.
//!
//! [`decompose_on_proxy`] runs steps 2–5 on a proxy the caller already has (a scan's own
//! level of detail, or the mesh a subdivision started from).

use crate::band::{Band, BandCutter, Capacities, relabel_band};
use crate::error::{Error, MeshError, Result};
use crate::hierarchy::{Fate, Segmentation, Stage, segment_staged};
use crate::params::Params;
use halfedge::{FaceId, Mesh};
use serde::Serialize;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::Instant;

/// A mesh takes the proxy path when it has more than this many times
/// `Params::proxy_faces` faces: with the default of 25,000, above 31,250 faces. The exact
/// path's time grows faster than the face count and the proxy path's about as the face
/// count, so this is where the two cost about the same: time grows smoothly through the
/// switch instead of jumping (`docs/performance.md`, "Time against face count").
pub const PROXY_TRIGGER_RATIO: f64 = 1.25;

/// The refinement band: full-resolution faces whose proxy face is within this many rings
/// of a proxy boundary (ring 1: the proxy faces on the boundary).
pub const BAND_PROXY_RINGS: usize = 2;

/// What the proxy path did, in [`RunReport::proxy`](crate::hierarchy::RunReport).
#[derive(Clone, Debug, Default, PartialEq, Serialize)]
pub struct ProxyReport {
    /// Faces of the full-resolution mesh.
    pub mesh_faces: usize,
    /// The proxy's target face count (`Params::proxy_faces`); `None` when the caller gave
    /// the proxy ([`decompose_on_proxy`]).
    pub target_faces: Option<usize>,
    /// Faces of the proxy.
    pub proxy_faces: usize,
    /// Full-resolution faces in the refinement band.
    pub band_faces: usize,
    /// Full-resolution faces whose carried label the refinement changed.
    pub refined_faces: usize,
    /// Seconds spent simplifying.
    pub simplify_seconds: f64,
    /// Seconds spent decomposing the proxy.
    pub proxy_seconds: f64,
    /// Seconds spent carrying the labels back, refining and mapping the tree.
    pub refine_seconds: f64,
}

/// The proxy a mesh was decomposed on, kept with its decomposition
/// ([`Segmentation::face_thickness`] measures the thickness there).
#[derive(Debug)]
pub(crate) struct ProxyMesh {
    /// The simplified mesh.
    pub mesh: Mesh,
    /// The proxy face of each face of the full mesh.
    pub face_map: Vec<FaceId>,
}

/// The proxy's target face count when `params` sends a mesh of `num_faces` faces down the
/// proxy path, `None` for the exact path.
pub fn proxy_target(num_faces: usize, params: &Params) -> Option<usize> {
    params
        .proxy_faces
        .filter(|&target| num_faces as f64 > target as f64 * PROXY_TRIGGER_RATIO)
}

/// [`crate::segment_with`] on the proxy path: simplifies `mesh` to about `target` faces
/// (step 1), then runs [`decompose_on_proxy`]'s steps on the result. `progress` covers all
/// of it; `cancel` is also checked after the simplification.
pub(crate) fn decompose_via_proxy(
    mesh: &Mesh,
    params: &Params,
    target: usize,
    cancel: &AtomicBool,
    progress: &mut dyn FnMut(Stage, f32),
) -> Result<Segmentation> {
    crate::hierarchy::no_area_check(mesh)?;
    // The simplification's share of the progress bar, about its share of the time.
    const SIMPLIFY_SHARE: f32 = 0.3;
    progress(Stage::Simplifying, 0.0);
    let start = Instant::now();
    let simplified =
        halfedge::simplify::simplify(mesh, target).map_err(|source| MeshError::Simplify {
            faces: mesh.num_faces(),
            target,
            source,
        })?;
    let report = ProxyReport {
        mesh_faces: mesh.num_faces(),
        target_faces: Some(target),
        simplify_seconds: start.elapsed().as_secs_f64(),
        ..Default::default()
    };
    if cancel.load(Ordering::Relaxed) {
        return Err(Error::Cancelled);
    }
    progress(Stage::Simplifying, SIMPLIFY_SHARE);
    refine_proxy(
        mesh,
        &simplified.mesh,
        &simplified.face_map,
        params,
        cancel,
        &mut |stage, f| progress(stage, SIMPLIFY_SHARE + (1.0 - SIMPLIFY_SHARE) * f),
        report,
    )
}

/// Decomposes `mesh` through `proxy`, whose face `face_map[f]` stands for the mesh's face
/// `f` (steps 2–5 of the module docs), cancellable through `cancel` (checked between the
/// proxy's splits and between the boundaries refined) and calling `progress` with the
/// fraction done. `params.proxy_faces` is not read: the proxy is decomposed exactly.
///
/// Fails on invalid parameters, a `face_map` of another length than the mesh's face count
/// or pointing past the proxy's faces, whatever decomposing the proxy fails on, or when
/// cancelled.
pub fn decompose_on_proxy(
    mesh: &Mesh,
    proxy: &Mesh,
    face_map: &[FaceId],
    params: &Params,
    cancel: &AtomicBool,
    progress: &mut dyn FnMut(f32),
) -> Result<Segmentation> {
    let report = ProxyReport {
        mesh_faces: mesh.num_faces(),
        ..Default::default()
    };
    refine_proxy(
        mesh,
        proxy,
        face_map,
        params,
        cancel,
        &mut |_, f| progress(f),
        report,
    )
}

/// Steps 2–5, with `progress` over the whole of them and `report` holding what came
/// before.
fn refine_proxy(
    mesh: &Mesh,
    proxy: &Mesh,
    face_map: &[FaceId],
    params: &Params,
    cancel: &AtomicBool,
    progress: &mut dyn FnMut(Stage, f32),
    mut report: ProxyReport,
) -> Result<Segmentation> {
    params.validate()?;
    check_face_map(mesh, proxy, face_map)?;
    let start = Instant::now();
    // Step 2 takes most of the time; the refinement's share is its last fifth.
    const PROXY_SHARE: f32 = 0.8;
    let exact = Params {
        proxy_faces: None,
        ..params.clone()
    };
    let coarse = segment_staged(proxy, &exact, cancel, &mut |stage, f| {
        progress(stage, PROXY_SHARE * f)
    })?;
    report.proxy_faces = proxy.num_faces();
    report.proxy_seconds = start.elapsed().as_secs_f64();
    let start = Instant::now();

    let mut labels: Vec<u32> = face_map.iter().map(|p| coarse.labels[p.idx()]).collect();
    let proxy_band = Band::around_boundaries(proxy, &coarse.labels, None, BAND_PROXY_RINGS)?;
    let band = Band::from_member(
        face_map
            .iter()
            .map(|p| proxy_band.contains(p.idx()))
            .collect(),
    );
    report.band_faces = band.len();
    if !band.is_empty() {
        let caps = Capacities::over_mesh(mesh, params.eta_convex);
        let mut cutter = BandCutter::new(mesh.num_faces());
        report.refined_faces = relabel_band(
            mesh,
            &mut labels,
            &band,
            &caps,
            &mut cutter,
            cancel,
            &mut |f| progress(Stage::Refining, PROXY_SHARE + (1.0 - PROXY_SHARE) * f),
        )?;
    }
    if cancel.load(Ordering::Relaxed) {
        return Err(Error::Cancelled);
    }
    let mut decomposition = carry_tree(coarse, &labels, face_map, proxy.num_faces());
    report.refine_seconds = start.elapsed().as_secs_f64();
    let r = &mut decomposition.report;
    r.timings.total = report.simplify_seconds + report.proxy_seconds + report.refine_seconds;
    r.timings.simplify = report.simplify_seconds;
    r.timings.refine = report.refine_seconds;
    r.proxy = Some(report);
    decomposition.proxy = Some(std::sync::Arc::new(ProxyMesh {
        mesh: proxy.clone(),
        face_map: face_map.to_vec(),
    }));
    progress(Stage::Refining, 1.0);
    Ok(decomposition)
}

/// Checks that `face_map` gives every face of `mesh` a face of `proxy`.
fn check_face_map(mesh: &Mesh, proxy: &Mesh, face_map: &[FaceId]) -> Result<()> {
    if face_map.len() != mesh.num_faces() {
        return Err(MeshError::ProxyFaceMap {
            expected: mesh.num_faces(),
            found: face_map.len(),
        }
        .into());
    }
    match face_map.iter().position(|p| p.idx() >= proxy.num_faces()) {
        Some(face) => Err(MeshError::ProxyFaceOutOfRange {
            face,
            proxy_face: face_map[face].idx(),
            proxy_faces: proxy.num_faces(),
        }
        .into()),
        None => Ok(()),
    }
}

/// The proxy's decomposition `coarse` in full-resolution faces, given their refined labels
/// (in the proxy's label numbering).
fn carry_tree(
    mut coarse: Segmentation,
    labels: &[u32],
    face_map: &[FaceId],
    proxy_faces: usize,
) -> Segmentation {
    let mut members: Vec<Vec<u32>> = vec![Vec::new(); coarse.segments];
    for (f, &l) in labels.iter().enumerate() {
        members[l as usize].push(f as u32);
    }
    let mut first_fine = vec![u32::MAX; proxy_faces];
    for (f, p) in face_map.iter().enumerate().rev() {
        first_fine[p.idx()] = f as u32;
    }
    // Children come after their parent, so a backward sweep meets every child first.
    for n in (0..coarse.nodes.len()).rev() {
        let faces = match coarse.nodes[n].children() {
            [] => {
                let label = coarse.nodes[n]
                    .faces
                    .first()
                    .map(|&p| coarse.labels[p as usize]);
                label.map_or_else(Vec::new, |l| std::mem::take(&mut members[l as usize]))
            }
            children => {
                let mut union: Vec<u32> = children
                    .iter()
                    .flat_map(|&c| coarse[c].faces.iter().copied())
                    .collect();
                union.sort_unstable();
                union
            }
        };
        let node = &mut coarse.nodes[n];
        node.faces = faces;
        if let Fate::Split(split) = &mut node.fate {
            for r in &mut split.representatives {
                *r = first_fine[*r as usize];
            }
        }
    }
    coarse.labels = crate::seg::normalise_labels(labels).into();
    coarse.segments = coarse.labels.iter().max().map_or(0, |&m| m as usize + 1);
    coarse
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_path_starts_above_the_ratio_and_can_be_turned_off() {
        let p = Params {
            proxy_faces: Some(1000),
            ..Default::default()
        };
        assert_eq!(proxy_target(1250, &p), None);
        assert_eq!(proxy_target(1251, &p), Some(1000));
        let off = Params {
            proxy_faces: None,
            ..Default::default()
        };
        assert_eq!(proxy_target(usize::MAX, &off), None);
        assert_eq!(proxy_target(31_250, &Params::default()), None);
        assert_eq!(proxy_target(31_251, &Params::default()), Some(25_000));
    }
}
