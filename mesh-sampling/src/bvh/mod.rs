//! The crate's own bounding-volume hierarchy over a mesh's triangles: closest points and rays.
//!
//! One compact tree serves projection, containment and ray casting, laid out for the cache
//! rather than for generality. Nodes are four-wide: the boxes of four children in
//! structure-of-arrays `f32` form (rounded outward and grown by a few ulps, so distances computed
//! in `f32` never exceed the true ones), 128 bytes on two cache lines, so one visit tests four
//! boxes at once. Leaves are runs of up to twelve triangles: their exact data (`a`, `b - a`,
//! `c - a`, `f64`) is stored contiguously in leaf order, and beside it, per leaf, a disk holding
//! each triangle (normal, plane offset, centre, radius) in structure-of-arrays `f32` form, so a
//! leaf's lower bounds are computed four triangles at a time. The build is binned SAH over
//! triangle centroids (median splits for small nodes), collapsed from a binary tree.
//!
//! Closest point: leaves of a node are tested nearest first, then the nearest inner child is
//! entered and the others are stacked with their distances; anything whose squared box
//! distance exceeds the best so far is pruned. The node visit decides which lanes to stack and
//! which leaves to open with masks rather than branches (its branches were the query's most
//! mispredicted). In a leaf, every triangle first gets a branch-free lower bound (its distance
//! to the disk, less a slack above the `f32` rounding); only triangles whose bound is below the
//! best so far get the exact test, which pays far from a finely tessellated surface (robust
//! force closure's 1.5 cm perturbations), where many triangles are almost as near. Ray casts
//! use the same tree with slab tests, nearest entry first; rays that share a direction go
//! through it together, a packet at a time (see `parallel`).

mod build;
mod closest;
mod layout;
mod parallel;
mod ray;

use nalgebra::Point3;

use self::build::MAX_DEPTH;
use self::layout::{LeafBounds, Node4, Tri};
pub(crate) use self::parallel::PACKET;

/// Which part of a triangle a closest point lies on; edges and vertices numbered locally
/// (edge 0 = (v0, v1), 1 = (v1, v2), 2 = (v2, v0)).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum Location {
    Vertex(u8),
    Edge(u8),
    Face,
}

/// A closest point found by [`Bvh::closest_point`].
#[derive(Clone, Copy, Debug)]
pub(crate) struct Closest {
    /// Mesh triangle index.
    pub triangle: u32,
    pub point: Point3<f64>,
    pub location: Location,
}

/// The hierarchy; see the module docs.
#[derive(Clone, Debug)]
pub(crate) struct Bvh {
    /// Node 0 is the root.
    nodes: Vec<Node4>,
    /// Triangle data in leaf order.
    tris: Vec<Tri>,
    /// Bounds of each leaf's first `LEAF_MAX` triangles; leaf lanes of nodes index this.
    bounds: Vec<LeafBounds>,
    /// First triangle (leaf order) of each leaf.
    firsts: Vec<u32>,
    /// Largest coordinate magnitude of the mesh (m): scales the `f32` slack.
    largest: f64,
    /// Mesh triangle index of each leaf-order triangle.
    ids: Vec<u32>,
}

/// Traversal stack capacity: at most three entries per level of four-wide nodes, plus the
/// scratch slots a node writes past the top.
/// A power of two, so indices masked with `STACK - 1` need no bounds check (the mask never
/// changes one: `top` stays below `3 * MAX_DEPTH + 4`).
const STACK: usize = (3 * MAX_DEPTH + 4).next_power_of_two();

/// Pops entries off `stack[..*top]` until one's key (distance or entry time) is within `bound`,
/// and returns its node; `None` when the stack runs out.
#[inline]
fn pop_within<T: PartialOrd + Copy>(stack: &[(u32, T)], top: &mut usize, bound: T) -> Option<u32> {
    while *top > 0 {
        *top -= 1;
        let (child, key) = stack[*top & (STACK - 1)];
        if key <= bound {
            return Some(child);
        }
    }
    None
}
