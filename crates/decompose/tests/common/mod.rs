//! Shapes built from signed-distance primitives for the decomposition's tests: each face
//! can be labelled by the primitive it lies on, which is the part a person would name.
//! Each test binary uses a part of this module, hence `dead_code` is allowed.
#![allow(dead_code)]

use glam::Vec3;
use halfedge::{FaceId, Mesh};

/// Signed distance primitives.
#[derive(Clone, Copy)]
pub enum Prim {
    Ellipsoid { c: Vec3, r: Vec3 },
    Capsule { a: Vec3, b: Vec3, r: f32 },
}

impl Prim {
    pub fn dist(&self, p: Vec3) -> f32 {
        match *self {
            // The distance scaled by the least radius: exact for a sphere, close enough
            // for the zero set and for labelling faces near it.
            Prim::Ellipsoid { c, r } => (((p - c) / r).length() - 1.0) * r.min_element(),
            Prim::Capsule { a, b, r } => {
                let (pa, ba) = (p - a, b - a);
                let t = (pa.dot(ba) / ba.dot(ba)).clamp(0.0, 1.0);
                (pa - ba * t).length() - r
            }
        }
    }
}

/// The union of `prims` (plain `min`, so seams are concave creases).
pub fn union(prims: &[Prim], p: Vec3) -> f32 {
    prims
        .iter()
        .map(|q| q.dist(p))
        .fold(f32::INFINITY, f32::min)
}

/// The mesh of `field < 0` over `lo..hi`, step `h` ([`halfedge::implicit::polygonise`]).
pub fn polygonise(field: &dyn Fn(Vec3) -> f32, lo: Vec3, hi: Vec3, h: f32) -> Mesh {
    let (positions, tris) = halfedge::implicit::polygonise(field, lo, hi, h);
    Mesh::from_triangles(positions, &tris)
        .expect("a marching-tetrahedra surface builds")
        .0
}

/// Every node's decision, one a line, for failure messages.
pub fn reasons(d: &decompose::Segmentation) -> String {
    d.nodes
        .iter()
        .enumerate()
        .map(|(i, n)| format!("\n  node {i} ({} faces): {}", n.faces.len(), n.decision()))
        .collect()
}

/// The index of the primitive whose surface is nearest `p` (the first on ties).
fn nearest(prims: &[Prim], p: Vec3) -> usize {
    let mut best = (f32::INFINITY, 0);
    for (l, q) in prims.iter().enumerate() {
        let d = q.dist(p).abs();
        if d < best.0 {
            best = (d, l);
        }
    }
    best.1
}

/// Each face labelled by the primitive nearest its centroid.
pub fn primitive_labels(mesh: &Mesh, prims: &[Prim]) -> Vec<u32> {
    (0..mesh.num_faces())
        .map(|f| nearest(prims, mesh.face_centroid(FaceId(f as u32))) as u32)
        .collect()
}

/// The smooth union of `prims` (the polynomial smooth minimum with blend radius `k`): the
/// parts meet in a rounded fillet instead of a crease, as limbs meet a body on a scanned
/// animal.
pub fn smooth_union(prims: &[Prim], k: f32, p: Vec3) -> f32 {
    prims.iter().map(|q| q.dist(p)).fold(f32::INFINITY, |a, b| {
        if a.is_infinite() {
            return b;
        }
        let h = (0.5 + 0.5 * (b - a) / k).clamp(0.0, 1.0);
        b + (a - b) * h - k * h * (1.0 - h)
    })
}

/// A shape with limbs: primitives in smooth union, the box it is polygonised in, and how
/// much it is squashed along z (its field is the primitives' at `z × flat`).
pub struct LimbedShape {
    pub name: &'static str,
    pub prims: Vec<Prim>,
    pub lo: Vec3,
    pub hi: Vec3,
    pub flat: f32,
    /// The part each primitive belongs to (a neck to its head); part 0 is the body.
    pub parts: Vec<u32>,
}

impl LimbedShape {
    /// The point where the primitives are evaluated for the shape's point `p`.
    fn squash(&self, p: Vec3) -> Vec3 {
        Vec3::new(p.x, p.y, p.z * self.flat)
    }

    /// The shape's signed distance (a bound, scaled back by the squash).
    pub fn field(&self, p: Vec3) -> f32 {
        smooth_union(&self.prims, BLEND, self.squash(p)) / self.flat
    }

    /// The shape polygonised at grid step `h`.
    pub fn mesh(&self, h: f32) -> Mesh {
        polygonise(&|p| self.field(p), self.lo, self.hi, h)
    }

    /// How many parts the shape has.
    pub fn num_parts(&self) -> usize {
        self.parts.iter().max().map_or(0, |&p| p as usize + 1)
    }

    /// Each face of `mesh` labelled by the part of the primitive nearest its centroid.
    pub fn truth(&self, mesh: &Mesh) -> Vec<u32> {
        (0..mesh.num_faces())
            .map(|f| {
                let c = self.squash(mesh.face_centroid(FaceId(f as u32)));
                self.parts[nearest(&self.prims, c)]
            })
            .collect()
    }

    /// A four-legged animal: body, head on a neck, four legs and a tail.
    pub fn animal() -> Self {
        LimbedShape {
            name: "animal",
            prims: animal(),
            // Body, head and neck, four legs, tail.
            parts: vec![0, 1, 1, 2, 3, 4, 5, 6],
            lo: Vec3::new(-2.1, -1.5, -0.9),
            hi: Vec3::new(2.1, 1.2, 0.9),
            flat: 1.0,
        }
    }

    /// A five-armed star.
    pub fn star() -> Self {
        LimbedShape {
            name: "star",
            prims: star(),
            parts: (0..6).collect(),
            lo: Vec3::new(-1.9, -1.9, -0.5),
            hi: Vec3::new(1.9, 1.9, 0.5),
            flat: 1.0,
        }
    }

    /// A flat figure with a head, arms and legs.
    pub fn figure() -> Self {
        LimbedShape {
            name: "figure",
            prims: figure(),
            parts: (0..6).collect(),
            lo: Vec3::new(-1.6, -1.8, -0.3),
            hi: Vec3::new(1.6, 1.6, 0.3),
            flat: FLAT,
        }
    }
}

/// The fillet radius of every limbed shape: limbs blend into the body, as on a scanned
/// animal.
pub const BLEND: f32 = 0.08;

/// A four-legged animal: body, head on a neck, four legs and a tail.
fn animal() -> Vec<Prim> {
    let leg = |x: f32, z: f32| Prim::Capsule {
        a: Vec3::new(x, -0.2, z),
        b: Vec3::new(x * 1.05, -1.25, z * 1.1),
        r: 0.16,
    };
    vec![
        Prim::Ellipsoid {
            c: Vec3::ZERO,
            r: Vec3::new(1.15, 0.48, 0.5),
        },
        Prim::Ellipsoid {
            c: Vec3::new(1.55, 0.75, 0.0),
            r: Vec3::new(0.4, 0.3, 0.28),
        },
        Prim::Capsule {
            a: Vec3::new(0.95, 0.2, 0.0),
            b: Vec3::new(1.35, 0.65, 0.0),
            r: 0.2,
        },
        leg(0.75, 0.28),
        leg(0.75, -0.28),
        leg(-0.75, 0.28),
        leg(-0.75, -0.28),
        Prim::Capsule {
            a: Vec3::new(-1.05, 0.1, 0.0),
            b: Vec3::new(-1.9, 0.55, 0.0),
            r: 0.1,
        },
    ]
}

/// A five-armed star: a flattened centre and five tapering arms in its plane.
fn star() -> Vec<Prim> {
    let mut prims = vec![Prim::Ellipsoid {
        c: Vec3::ZERO,
        r: Vec3::new(0.55, 0.55, 0.3),
    }];
    for i in 0..5 {
        let a = i as f32 * std::f32::consts::TAU / 5.0;
        let dir = Vec3::new(a.cos(), a.sin(), 0.0);
        prims.push(Prim::Capsule {
            a: dir * 0.3,
            b: dir * 1.6,
            r: 0.2,
        });
    }
    prims
}

/// A flat figure (a gingerbread man): body, head, two arms and two legs, a third as thick as
/// it is wide.
fn figure() -> Vec<Prim> {
    let limb = |a: Vec3, b: Vec3| Prim::Capsule { a, b, r: 0.2 };
    vec![
        Prim::Ellipsoid {
            c: Vec3::ZERO,
            r: Vec3::new(0.5, 0.7, 0.2),
        },
        Prim::Ellipsoid {
            c: Vec3::new(0.0, 1.1, 0.0),
            r: Vec3::new(0.4, 0.4, 0.2),
        },
        limb(Vec3::new(0.35, 0.35, 0.0), Vec3::new(1.3, 0.6, 0.0)),
        limb(Vec3::new(-0.35, 0.35, 0.0), Vec3::new(-1.3, 0.6, 0.0)),
        limb(Vec3::new(0.25, -0.5, 0.0), Vec3::new(0.55, -1.5, 0.0)),
        limb(Vec3::new(-0.25, -0.5, 0.0), Vec3::new(-0.55, -1.5, 0.0)),
    ]
}

/// The figure's limbs are flattened too: its field is the primitives' at `z × FLAT`.
const FLAT: f32 = 2.0;
