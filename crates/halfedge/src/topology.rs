//! Global topology: boundary loops, connected components, Euler characteristic, genus,
//! and the invariant check.

use crate::error::{Error, Result};
use crate::ids::{FaceId, HalfedgeId, NONE, VertexId};
use crate::mesh::Mesh;

impl Mesh {
    /// The next boundary half-edge after boundary half-edge `h` along its loop: the one
    /// leaving `dest(h)`, found by turning around that vertex through its faces.
    pub fn next_boundary(&self, h: HalfedgeId) -> HalfedgeId {
        let mut g = self.next(h);
        while let Some(o) = self.opposite(g) {
            g = self.next(o);
        }
        g
    }

    /// The boundary loops (holes), each as its boundary half-edges in order: the origin of
    /// each half-edge is the next vertex of the loop. Loops are listed by their smallest
    /// half-edge id, so the order is deterministic.
    pub fn boundary_loops(&self) -> Vec<Vec<HalfedgeId>> {
        let mut seen = vec![false; self.num_halfedges()];
        let mut loops = Vec::new();
        for h in 0..self.num_halfedges() {
            if self.opposite[h] != NONE || seen[h] {
                continue;
            }
            let start = HalfedgeId(h as u32);
            let mut ring = Vec::new();
            let mut g = start;
            loop {
                seen[g.idx()] = true;
                ring.push(g);
                g = self.next_boundary(g);
                if g == start || seen[g.idx()] {
                    break;
                }
            }
            loops.push(ring);
        }
        loops
    }

    /// The connected components of faces (across interior edges): their number, and the
    /// component of each face, numbered in order of their smallest face.
    pub fn connected_components(&self) -> (usize, Vec<u32>) {
        let nf = self.num_faces();
        let mut comp = vec![NONE; nf];
        let mut stack = Vec::new();
        let mut count = 0u32;
        for root in 0..nf {
            if comp[root] != NONE {
                continue;
            }
            comp[root] = count;
            stack.push(root as u32);
            while let Some(f) = stack.pop() {
                for n in self.face_neighbours(FaceId(f)).into_iter().flatten() {
                    if comp[n.idx()] == NONE {
                        comp[n.idx()] = count;
                        stack.push(n.0);
                    }
                }
            }
            count += 1;
        }
        (count as usize, comp)
    }

    /// V − E + F.
    pub fn euler_characteristic(&self) -> i64 {
        self.num_vertices() as i64 - self.num_edges() as i64 + self.num_faces() as i64
    }

    /// The genus of a connected mesh, from χ = 2 − 2g − b with b boundary loops; `None`
    /// when the mesh is empty or has several components (whose genera add differently).
    pub fn genus(&self) -> Option<i64> {
        if self.num_faces() == 0 || self.connected_components().0 != 1 {
            return None;
        }
        let b = self.boundary_loops().len() as i64;
        Some((2 - self.euler_characteristic() - b) / 2)
    }

    /// Checks every connectivity invariant: indices in range; opposite half-edges are
    /// mutual and run the other way; every vertex is used, manifold (one fan, which its
    /// `vertex_halfedge` starts) and has no repeated face corner; attribute arrays have
    /// their lengths; positions are finite. Used by tests after every operation.
    pub fn validate(&self) -> Result<()> {
        let bad = |element: String, message: &str| Error::Invariant {
            element,
            message: message.to_string(),
        };
        let (nv, nf, nh) = (self.num_vertices(), self.num_faces(), self.num_halfedges());
        if nh != 3 * nf {
            return Err(bad("mesh".into(), "half-edge count is not three per face"));
        }
        if self.vertex_halfedge.len() != nv || self.vertex_source.len() != nv {
            return Err(bad(
                "mesh".into(),
                "per-vertex arrays have the wrong length",
            ));
        }
        if self.face_source.len() != nf {
            return Err(bad("mesh".into(), "face_source has the wrong length"));
        }
        if let Some(uvs) = &self.corner_uvs
            && uvs.len() != nh
        {
            return Err(bad("mesh".into(), "corner_uvs is not one per half-edge"));
        }
        for (v, p) in self.positions.iter().enumerate() {
            if !p.is_finite() {
                return Err(bad(format!("vertex {v}"), "position is not finite"));
            }
        }
        for (f, t) in self.triangles.iter().enumerate() {
            if t.iter().any(|&v| v as usize >= nv) {
                return Err(bad(format!("face {f}"), "vertex index out of range"));
            }
            if t[0] == t[1] || t[1] == t[2] || t[0] == t[2] {
                return Err(bad(format!("face {f}"), "repeats a vertex"));
            }
        }
        for h in 0..nh {
            let hid = HalfedgeId(h as u32);
            if let Some(o) = self.opposite(hid) {
                if o.idx() >= nh {
                    return Err(bad(format!("halfedge {h}"), "opposite out of range"));
                }
                if self.opposite(o) != Some(hid) {
                    return Err(bad(format!("halfedge {h}"), "opposite is not mutual"));
                }
                if self.origin(o) != self.dest(hid) || self.dest(o) != self.origin(hid) {
                    return Err(bad(
                        format!("halfedge {h}"),
                        "opposite does not run the other way",
                    ));
                }
                if self.face(o) == self.face(hid) {
                    return Err(bad(format!("halfedge {h}"), "opposite in the same face"));
                }
            }
        }
        // Each vertex: its fan from vertex_halfedge covers all its corners exactly once.
        let mut corners = vec![0u32; nv];
        for t in &self.triangles {
            for &v in t {
                corners[v as usize] += 1;
            }
        }
        for v in 0..nv {
            let vid = VertexId(v as u32);
            let Some(start) = self.vertex_halfedge(vid) else {
                return Err(bad(format!("vertex {v}"), "is not used by any face"));
            };
            if start.idx() >= nh || self.origin(start) != vid {
                return Err(bad(
                    format!("vertex {v}"),
                    "vertex_halfedge does not leave it",
                ));
            }
            let mut count = 0u32;
            for h in self.outgoing(vid) {
                count += 1;
                if self.origin(h) != vid {
                    return Err(bad(format!("vertex {v}"), "one-ring leaves the vertex"));
                }
                if count > corners[v] {
                    return Err(bad(format!("vertex {v}"), "one-ring does not close"));
                }
            }
            if count != corners[v] {
                return Err(bad(
                    format!("vertex {v}"),
                    "its fan from vertex_halfedge misses corners: non-manifold, or not started at the boundary",
                ));
            }
        }
        Ok(())
    }
}
