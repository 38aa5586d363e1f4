//! The front door's types for per-face data and the decomposition tree.
//!
//! - [`FaceId`] (halfedge's typed triangle handle) indexes a mesh's faces.
//! - [`FaceData<T>`] holds one `T` per face of a mesh, indexed by [`FaceId`] (in the manner
//!   of geometry-central's `FaceData<T>`); it reads as a slice `&[T]` too, in face order, so
//!   that it passes wherever a slice of per-face values is taken.
//! - [`Labels`] is the one label type: a complete labelling, one patch label (`u32`) per
//!   face. [`PartialLabels`] is a labelling in progress, `None` where a face is still fuzzy.
//!   Where a partial labelling must be packed into one `u32` a face (an undo record, a GPU
//!   buffer), [`FUZZY`] stands for `None`, through [`pack`] and [`unpack`] only.
//! - [`NodeId`] indexes the nodes of a [`crate::Segmentation`]'s tree.

pub use halfedge::FaceId;
use serde::Serialize;
use std::ops::{Deref, DerefMut, Index, IndexMut};

/// One value per face of a mesh, indexed by [`FaceId`] (or, as a slice, by face number).
#[derive(Clone, Debug, Default, PartialEq, Eq, Hash, Serialize)]
#[serde(transparent)]
pub struct FaceData<T>(Vec<T>);

/// One patch label per face: the labelling a decomposition or a correction produces.
pub type Labels = FaceData<u32>;

/// One patch label per face, `None` for a face still fuzzy (between patches).
pub type PartialLabels = FaceData<Option<u32>>;

/// The packed form of a fuzzy face's label (`None` of [`PartialLabels`]): the one value
/// [`pack`] writes and [`unpack`] reads. Never a patch's label.
pub const FUZZY: u32 = u32::MAX;

impl<T> FaceData<T> {
    /// The values of faces `0..values.len()`, in face order.
    pub fn from_vec(values: Vec<T>) -> Self {
        FaceData(values)
    }

    /// The values in face order.
    pub fn into_vec(self) -> Vec<T> {
        self.0
    }

    /// The values in face order.
    pub fn as_slice(&self) -> &[T] {
        &self.0
    }

    /// The value of face `f`, `None` past the last face.
    pub fn get(&self, f: FaceId) -> Option<&T> {
        self.0.get(f.idx())
    }

    /// Each face with its value, in face order.
    pub fn iter_faces(&self) -> impl ExactSizeIterator<Item = (FaceId, &T)> {
        self.0.iter().enumerate().map(|(i, v)| (FaceId::new(i), v))
    }
}

impl<T: Clone> FaceData<T> {
    /// `value` for each of `faces` faces.
    pub fn filled(faces: usize, value: T) -> Self {
        FaceData(vec![value; faces])
    }
}

impl<T> Deref for FaceData<T> {
    type Target = [T];
    fn deref(&self) -> &[T] {
        &self.0
    }
}

impl<T> DerefMut for FaceData<T> {
    fn deref_mut(&mut self) -> &mut [T] {
        &mut self.0
    }
}

impl<T> Index<FaceId> for FaceData<T> {
    type Output = T;
    fn index(&self, f: FaceId) -> &T {
        &self.0[f.idx()]
    }
}

impl<T> IndexMut<FaceId> for FaceData<T> {
    fn index_mut(&mut self, f: FaceId) -> &mut T {
        &mut self.0[f.idx()]
    }
}

/// By face number and ranges of face numbers, as the slice it reads as.
macro_rules! index_as_slice {
    ($($index:ty => $output:ty),* $(,)?) => {$(
        impl<T> Index<$index> for FaceData<T> {
            type Output = $output;
            fn index(&self, i: $index) -> &$output {
                &self.0[i]
            }
        }

        impl<T> IndexMut<$index> for FaceData<T> {
            fn index_mut(&mut self, i: $index) -> &mut $output {
                &mut self.0[i]
            }
        }
    )*};
}

index_as_slice!(
    usize => T,
    std::ops::Range<usize> => [T],
    std::ops::RangeFrom<usize> => [T],
    std::ops::RangeTo<usize> => [T],
    std::ops::RangeInclusive<usize> => [T],
    std::ops::RangeFull => [T],
);

impl<T> From<Vec<T>> for FaceData<T> {
    fn from(values: Vec<T>) -> Self {
        FaceData(values)
    }
}

impl<T> From<FaceData<T>> for Vec<T> {
    fn from(data: FaceData<T>) -> Self {
        data.0
    }
}

impl<T> FromIterator<T> for FaceData<T> {
    fn from_iter<I: IntoIterator<Item = T>>(iter: I) -> Self {
        FaceData(iter.into_iter().collect())
    }
}

impl<T> IntoIterator for FaceData<T> {
    type Item = T;
    type IntoIter = std::vec::IntoIter<T>;
    fn into_iter(self) -> Self::IntoIter {
        self.0.into_iter()
    }
}

impl<'a, T> IntoIterator for &'a FaceData<T> {
    type Item = &'a T;
    type IntoIter = std::slice::Iter<'a, T>;
    fn into_iter(self) -> Self::IntoIter {
        self.0.iter()
    }
}

/// The partial labels one `u32` a face, [`FUZZY`] for `None`.
pub fn pack(labels: &[Option<u32>]) -> Vec<u32> {
    labels.iter().map(|l| l.unwrap_or(FUZZY)).collect()
}

/// The partial labels of packed ones ([`pack`]'s inverse): [`FUZZY`] reads as `None`.
pub fn unpack(packed: &[u32]) -> PartialLabels {
    packed.iter().map(|&l| (l != FUZZY).then_some(l)).collect()
}

/// A node of a [`crate::Segmentation`]'s tree; [`NodeId::ROOT`] is the whole mesh.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash, Default, Serialize)]
#[serde(transparent)]
pub struct NodeId(pub u32);

impl NodeId {
    /// The root: the whole mesh.
    pub const ROOT: NodeId = NodeId(0);

    /// The id of node number `i`.
    pub fn new(i: usize) -> Self {
        debug_assert!(i < u32::MAX as usize);
        NodeId(i as u32)
    }

    /// The node's number in [`crate::Segmentation::nodes`].
    pub fn idx(self) -> usize {
        self.0 as usize
    }
}

impl std::fmt::Display for NodeId {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{}", self.0)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn face_data_reads_by_face_id_and_as_a_slice() {
        let mut d: Labels = vec![4, 7, 9].into();
        assert_eq!(d[FaceId(1)], 7);
        d[FaceId(2)] = 1;
        assert_eq!(d.as_slice(), [4, 7, 1]);
        assert_eq!(d.get(FaceId(3)), None);
        let faces: Vec<(u32, u32)> = d.iter_faces().map(|(f, &l)| (f.0, l)).collect();
        assert_eq!(faces, [(0, 4), (1, 7), (2, 1)]);
        // As a slice: the functions that take `&[u32]` take it as it is.
        let max = |l: &[u32]| l.iter().copied().max();
        assert_eq!(max(&d), Some(7));
    }

    #[test]
    fn packing_maps_none_to_the_sentinel_and_back() {
        let labels = [None, Some(0), Some(7), None, Some(u32::MAX - 1)];
        let packed = pack(&labels);
        assert_eq!(packed, [u32::MAX, 0, 7, u32::MAX, u32::MAX - 1]);
        assert_eq!(unpack(&packed).as_slice(), labels);
    }
}
