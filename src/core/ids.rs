//! Typed ids, so that a facet id and a stable-pose index cannot be mixed up: [`FacetId`] names a
//! facet of a block (an index into `Block::facets`; poses are named by their facet everywhere a
//! user sees them), [`PoseIndex`] a stable pose's position in `Stability::poses`. Both serialise
//! as plain numbers and print as them.

use serde::{Deserialize, Serialize};

macro_rules! id_type {
    ($(#[$doc:meta])* $name:ident) => {
        $(#[$doc])*
        #[derive(
            Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash, Default, Serialize, Deserialize,
        )]
        #[serde(transparent)]
        pub struct $name(pub usize);

        impl $name {
            /// The index as a plain number.
            pub const fn index(self) -> usize {
                self.0
            }
        }

        impl std::fmt::Display for $name {
            fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
                std::fmt::Display::fmt(&self.0, f)
            }
        }

        impl From<usize> for $name {
            fn from(i: usize) -> Self {
                $name(i)
            }
        }
    };
}

id_type!(
    /// A facet of a block: an index into `Block::facets` (and `Stability::facets`).
    FacetId
);
id_type!(
    /// A stable pose: an index into `Stability::poses`.
    PoseIndex
);

/// Indexing a list by a typed id (`block.facets[f]`, `stability.poses[p]`), invoked where
/// each item type is defined (so this file depends on no module of its ids' users).
macro_rules! index_by {
    ($id:ty => $($item:ty),+) => {$(
        impl std::ops::Index<$id> for Vec<$item> {
            type Output = $item;
            fn index(&self, i: $id) -> &$item {
                &self[i.0]
            }
        }
        impl std::ops::IndexMut<$id> for Vec<$item> {
            fn index_mut(&mut self, i: $id) -> &mut $item {
                &mut self[i.0]
            }
        }
        impl std::ops::Index<$id> for [$item] {
            type Output = $item;
            fn index(&self, i: $id) -> &$item {
                &self[i.0]
            }
        }
    )+};
}

pub(crate) use index_by;

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ids_serialise_and_print_as_numbers() {
        assert_eq!(serde_json::to_string(&FacetId(7)).unwrap(), "7");
        assert_eq!(
            serde_json::from_str::<PoseIndex>("3").unwrap(),
            PoseIndex(3)
        );
        assert_eq!(format!("facet {}", FacetId(12)), "facet 12");
    }
}
