//! Typed handles into the mesh's arrays.

macro_rules! handle {
    ($(#[$doc:meta])* $name:ident) => {
        $(#[$doc])*
        #[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash, Default)]
        pub struct $name(pub u32);

        impl $name {
            /// The handle of array index `i`. Needs `i < u32::MAX`.
            #[inline]
            pub fn new(i: usize) -> Self {
                debug_assert!(i < u32::MAX as usize);
                Self(i as u32)
            }

            /// The array index this handle stands for.
            #[inline]
            pub fn idx(self) -> usize {
                self.0 as usize
            }
        }

        impl std::fmt::Display for $name {
            fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
                write!(f, "{}", self.0)
            }
        }
    };
}

handle!(
    /// A vertex of a [`crate::Mesh`].
    VertexId
);
handle!(
    /// A half-edge of a [`crate::Mesh`]: corner `c` of face `f` is half-edge `3f + c`.
    HalfedgeId
);
handle!(
    /// A triangle of a [`crate::Mesh`].
    FaceId
);

/// Sentinel for "no element" in the packed `u32` arrays.
pub(crate) const NONE: u32 = u32::MAX;
