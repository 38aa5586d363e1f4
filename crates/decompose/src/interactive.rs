//! The decomposition one step at a time, as the GUI shows it (the seed's hotkeys): a binary
//! split with its fuzzy faces left grey, "increment k", "recluster", "partition".

use crate::boundary::{assign_fuzzy, merge_islands};
use crate::distances::PatchDistances;
use crate::dual::{DualGraph, DualMesh};
use crate::error::{MeshError, Result};
use crate::fuzzy::FuzzySplit;
use crate::labels::{PartialLabels, unpack};
use crate::params::{DistancePath, Params};
use halfedge::Mesh;

/// A split of a mesh in progress. Labels are per mesh face; `None` marks a fuzzy face.
pub struct Interactive {
    params: Params,
    graph: DualGraph,
    dist: PatchDistances,
    split: FuzzySplit,
    /// Labels after [`Interactive::partition`], per graph node.
    partitioned: Option<Vec<u32>>,
}

impl Interactive {
    /// The binary decomposition (k = 2) of `mesh`, fuzzy faces unassigned. Fails on an
    /// empty mesh, a single face, a mesh of only zero-area faces, or invalid parameters.
    pub fn binary(mesh: &Mesh, params: &Params) -> Result<Self> {
        params.validate()?;
        match mesh.num_faces() {
            0 => return Err(MeshError::EmptyFaceSet.into()),
            1 => return Err(MeshError::TooFewFaces { faces: 1 }.into()),
            _ => crate::hierarchy::no_area_check(mesh)?,
        }
        let dual = DualMesh::new(mesh, params);
        let graph = DualGraph::whole(&dual, params);
        let mut dist = PatchDistances::new(&graph.graph, params)?;
        let split = FuzzySplit::binary(&graph.graph, &mut dist, params.epsilon);
        Ok(Interactive {
            params: params.clone(),
            graph,
            dist,
            split,
            partitioned: None,
        })
    }

    /// Adds the next farthest representative and recomputes the probabilities; undoes a
    /// partition. Returns false when no face is left to add.
    pub fn increment_k(&mut self) -> bool {
        self.partitioned = None;
        self.split.increment_k(&self.graph.graph, &mut self.dist)
    }

    /// Runs the k-means-like refinement of the representatives to convergence (at most
    /// `max_iterations` rounds); undoes a partition. Returns the rounds kept.
    pub fn recluster(&mut self) -> usize {
        self.partitioned = None;
        let rounds = self.params.max_iterations.max(1);
        self.split.refine(&self.graph.graph, &mut self.dist, rounds)
    }

    /// Assigns the fuzzy faces by the boundary mode, then merges stray islands.
    pub fn partition(&mut self) {
        let mut labels = assign_fuzzy(&self.graph, &self.split, self.params.boundary);
        merge_islands(&self.graph, &mut labels, self.params.min_island);
        self.partitioned = Some(labels);
    }

    /// Number of patches.
    pub fn k(&self) -> usize {
        self.split.k()
    }

    /// Whether no face is fuzzy (after [`Interactive::partition`], or when none was).
    pub fn is_partitioned(&self) -> bool {
        self.partitioned.is_some() || self.split.fuzzy_count() == 0
    }

    /// Faces not yet assigned.
    pub fn fuzzy_count(&self) -> usize {
        if self.partitioned.is_some() {
            0
        } else {
            self.split.fuzzy_count()
        }
    }

    /// The patch of every mesh face, `None` while fuzzy.
    pub fn labels(&self) -> PartialLabels {
        unpack(self.partitioned.as_ref().unwrap_or(&self.split.labels))
    }

    /// P(f ∈ S_j) of mesh face `f` for every patch j.
    pub fn probabilities(&self, face: usize) -> &[f32] {
        self.split.face_probabilities(face)
    }

    /// The representative mesh face of each patch.
    pub fn representatives(&self) -> &[u32] {
        &self.split.representatives
    }

    /// The distance path that runs (never [`DistancePath::Auto`]).
    pub fn path(&self) -> DistancePath {
        self.dist.path()
    }

    /// The G(i) curve of the candidates seen so far (empty for the binary start).
    pub fn g_curve(&self) -> &[f32] {
        &self.split.g_curve
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use halfedge::shapes;

    #[test]
    fn steps_of_the_seed_on_a_torus() {
        let (mesh, _) = Mesh::from_soup(&shapes::torus(24, 12, 2.0, 0.6)).expect("torus");
        let mut s = Interactive::binary(&mesh, &Params::default()).expect("binary");
        assert_eq!(s.k(), 2);
        let labels = s.labels();
        assert_eq!(labels.len(), mesh.num_faces());
        assert!(
            s.fuzzy_count() > 0,
            "a torus has a fuzzy band between the two halves"
        );
        assert!(labels.contains(&Some(0)) && labels.contains(&Some(1)));
        assert!(s.increment_k());
        assert_eq!(s.k(), 3);
        s.recluster();
        s.partition();
        assert_eq!(s.fuzzy_count(), 0);
        assert!(s.labels().iter().all(|l| l.is_some_and(|l| l < 3)));
        let p = s.probabilities(0);
        assert!((p.iter().sum::<f32>() - 1.0).abs() < 1e-5);
    }

    /// Decompose, Increment K and Recluster on the genus-4 slab (`assets/genus4.obj`, 5,900
    /// faces): when refinement kept every round that lowered the objective, the three
    /// representatives moved towards the middle of their patches and the fuzzy band grew
    /// from 2,936 to 3,948 faces (two thirds of the model). Every round now keeps or lowers
    /// the objective and keeps or narrows the band, for k = 2 to 5, and a second Recluster
    /// makes nothing worse.
    #[test]
    fn recluster_keeps_the_objective_and_the_fuzzy_band_from_growing() {
        let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../assets/genus4.obj");
        let soup = halfedge::io::read(&path).expect("genus4 reads");
        let (mesh, _) = Mesh::from_soup(&soup).expect("genus4 builds");
        for increments in 0..4 {
            let mut s = Interactive::binary(&mesh, &Params::default()).expect("binary");
            for _ in 0..increments {
                assert!(s.increment_k());
            }
            let (objective, fuzzy) = (s.split.objective(), s.fuzzy_count());
            assert!(fuzzy > 0, "k = {}: the slab has a fuzzy band", s.k());
            for _ in 0..2 {
                s.recluster();
                let (after, fuzzy_after) = (s.split.objective(), s.fuzzy_count());
                assert!(
                    after <= objective,
                    "k = {}: objective {objective} -> {after}",
                    s.k()
                );
                assert!(
                    fuzzy_after <= fuzzy,
                    "k = {}: fuzzy faces {fuzzy} -> {fuzzy_after}",
                    s.k()
                );
            }
        }
    }

    #[test]
    fn a_single_face_is_a_clear_error() {
        let (mesh, _) = Mesh::from_triangles(
            vec![glam::Vec3::ZERO, glam::Vec3::X, glam::Vec3::Y],
            &[[0, 1, 2]],
        )
        .expect("one face");
        assert!(Interactive::binary(&mesh, &Params::default()).is_err());
    }
}
