//! Tree construction: binned SAH over triangle centroids (median splits for small nodes) into a
//! binary tree, collapsed into four-wide nodes beside the leaf-order triangle data.

use nalgebra::Point3;

use super::Bvh;
use super::layout::{LEAF_MAX, LeafBounds, Node4, Tri, disk_lane, hi, lo, round_down, round_up};

/// Nodes this small are split at the centroid median instead of by SAH.
const SMALL: usize = 18;
/// SAH bins per axis.
const BINS: usize = 12;
/// No node is split below this depth, so traversal stacks of this size cannot overflow.
pub(super) const MAX_DEPTH: usize = 60;

/// A node of the binary tree the build makes before it is collapsed to four-wide nodes.
#[derive(Clone, Copy)]
struct BNode {
    bounds: Aabb,
    /// Leaf: first triangle. Internal: index of the left child (the right one follows its
    /// subtree, stored in `right`).
    first: u32,
    right: u32,
    /// Zero for an internal node.
    count: u32,
}

#[derive(Clone, Copy)]
struct Aabb {
    min: [f64; 3],
    max: [f64; 3],
}

/// A triangle as the build sorts it: its box (rounded outward to `f32`), centroid, index.
#[derive(Clone, Copy)]
struct Prim {
    min: [f32; 3],
    max: [f32; 3],
    centroid: [f32; 3],
    id: u32,
}

struct Builder {
    prims: Vec<Prim>,
    nodes: Vec<BNode>,
}

/// Box and centroid bounds of a range of primitives, in `f32`.
#[derive(Clone, Copy)]
struct Bounds {
    min: [f32; 3],
    max: [f32; 3],
    cmin: [f32; 3],
    cmax: [f32; 3],
}

impl Bounds {
    const EMPTY: Self = Self {
        min: [f32::INFINITY; 3],
        max: [f32::NEG_INFINITY; 3],
        cmin: [f32::INFINITY; 3],
        cmax: [f32::NEG_INFINITY; 3],
    };

    #[inline(always)]
    fn add(&mut self, p: &Prim) {
        for k in 0..3 {
            self.min[k] = lo(self.min[k], p.min[k]);
            self.max[k] = hi(self.max[k], p.max[k]);
            self.cmin[k] = lo(self.cmin[k], p.centroid[k]);
            self.cmax[k] = hi(self.cmax[k], p.centroid[k]);
        }
    }

    #[inline(always)]
    fn merge(&mut self, o: &Bounds) {
        for k in 0..3 {
            self.min[k] = lo(self.min[k], o.min[k]);
            self.max[k] = hi(self.max[k], o.max[k]);
            self.cmin[k] = lo(self.cmin[k], o.cmin[k]);
            self.cmax[k] = hi(self.cmax[k], o.cmax[k]);
        }
    }

    fn half_area(&self) -> f64 {
        let d = [0, 1, 2].map(|k| f64::from(self.max[k]) - f64::from(self.min[k]));
        if d[0] < 0.0 {
            0.0
        } else {
            d[0] * d[1] + d[1] * d[2] + d[2] * d[0]
        }
    }

    fn aabb(&self) -> Aabb {
        Aabb {
            min: self.min.map(f64::from),
            max: self.max.map(f64::from),
        }
    }
}

/// The axis along which the centroids spread most.
fn widest(bounds: &Bounds) -> usize {
    let ext = [0, 1, 2].map(|k| bounds.cmax[k] - bounds.cmin[k]);
    if ext[0] >= ext[1] && ext[0] >= ext[2] {
        0
    } else if ext[1] >= ext[2] {
        1
    } else {
        2
    }
}

impl Builder {
    /// Builds the subtree of `prims[lo..hi]` (whose bounds are `bounds`) and returns its node
    /// index.
    fn node(&mut self, lo: usize, hi: usize, bounds: Bounds, depth: usize) -> u32 {
        let count = hi - lo;
        let me = self.nodes.len() as u32;
        self.nodes.push(BNode {
            bounds: bounds.aabb(),
            first: lo as u32,
            right: 0,
            count: count as u32,
        });
        // Tiny nodes are leaves: a node visit costs more than a few triangle tests.
        if count <= LEAF_MAX || depth >= MAX_DEPTH {
            return me;
        }
        let split = if count <= SMALL {
            None
        } else {
            self.sah_split(lo, hi, &bounds)
        };
        let (mid, lb, rb) = match split {
            Some(split) => split,
            // Small nodes (where binning costs more than it finds) and nodes whose centroids
            // coincide: split at the median along the widest centroid extent.
            None => {
                let axis = widest(&bounds);
                let mid = lo + count / 2;
                self.prims[lo..hi].select_nth_unstable_by(count / 2, |a, b| {
                    a.centroid[axis].total_cmp(&b.centroid[axis])
                });
                let (mut lb, mut rb) = (Bounds::EMPTY, Bounds::EMPTY);
                self.prims[lo..mid].iter().for_each(|p| lb.add(p));
                self.prims[mid..hi].iter().for_each(|p| rb.add(p));
                (mid, lb, rb)
            }
        };
        let left = self.node(lo, mid, lb, depth + 1);
        let right = self.node(mid, hi, rb, depth + 1);
        self.nodes[me as usize].first = left;
        self.nodes[me as usize].right = right;
        self.nodes[me as usize].count = 0;
        me
    }

    /// Partitions `prims[lo..hi]` at the best binned-SAH plane across the axis of largest
    /// centroid extent; returns the split index and both sides' bounds, or `None` when a leaf
    /// is cheaper (small nodes) or no plane separates the centroids.
    fn sah_split(
        &mut self,
        lo: usize,
        hi: usize,
        bounds: &Bounds,
    ) -> Option<(usize, Bounds, Bounds)> {
        let count = hi - lo;
        let axis = widest(bounds);
        let ext = [0, 1, 2].map(|k| bounds.cmax[k] - bounds.cmin[k]);
        if ext[axis] <= 0.0 {
            return None;
        }
        let scale = BINS as f32 / ext[axis];
        let origin = bounds.cmin[axis];
        let bin_of =
            |p: &Prim| -> usize { (((p.centroid[axis] - origin) * scale) as usize).min(BINS - 1) };
        let mut bins = [Bounds::EMPTY; BINS];
        let mut bin_count = [0usize; BINS];
        for p in &self.prims[lo..hi] {
            let b = bin_of(p);
            bin_count[b] += 1;
            bins[b].add(p);
        }
        // Sweep from the right, then from the left.
        let mut right = [Bounds::EMPTY; BINS];
        let mut acc = Bounds::EMPTY;
        for b in (1..BINS).rev() {
            acc.merge(&bins[b]);
            right[b] = acc;
        }
        let mut acc = Bounds::EMPTY;
        let mut left_n = 0;
        let mut best: Option<(f64, usize, Bounds)> = None; // (cost, bins left, left bounds)
        for b in 0..BINS - 1 {
            acc.merge(&bins[b]);
            left_n += bin_count[b];
            let right_n = count - left_n;
            if left_n == 0 || right_n == 0 {
                continue;
            }
            let cost = acc.half_area() * left_n as f64 + right[b + 1].half_area() * right_n as f64;
            if best.is_none_or(|(c, _, _)| cost < c) {
                best = Some((cost, b + 1, acc));
            }
        }
        let (_, split_bin, left_bounds) = best?;
        let slice = &mut self.prims[lo..hi];
        let mut i = 0;
        let mut j = slice.len();
        while i < j {
            if bin_of(&slice[i]) < split_bin {
                i += 1;
            } else {
                j -= 1;
                slice.swap(i, j);
            }
        }
        Some((lo + i, left_bounds, right[split_bin]))
    }
}

/// Collapses the binary subtree at `b` into four-wide nodes; returns the node index.
/// Leaves are numbered in the order they are met and their first triangles appended to `firsts`.
fn collapse(
    bin: &[BNode],
    b: usize,
    margin: f64,
    out: &mut Vec<Node4>,
    firsts: &mut Vec<u32>,
) -> u32 {
    let me = out.len();
    out.push(Node4::EMPTY);
    let node = &bin[b];
    // Lanes: the grandchildren, or a child itself when it is a leaf; a leaf root is one lane.
    let mut lanes: [usize; 4] = [usize::MAX; 4];
    let mut n = 0;
    if node.count > 0 {
        lanes[0] = b;
        n = 1;
    } else {
        for c in [node.first as usize, node.right as usize] {
            let child = &bin[c];
            if child.count > 0 {
                lanes[n] = c;
                n += 1;
            } else {
                lanes[n] = child.first as usize;
                lanes[n + 1] = child.right as usize;
                n += 2;
            }
        }
    }
    let mut built = Node4::EMPTY;
    for (lane, &c) in lanes[..n].iter().enumerate() {
        let child = &bin[c];
        for k in 0..3 {
            built.min[k][lane] = round_down(child.bounds.min[k] - margin);
            built.max[k][lane] = round_up(child.bounds.max[k] + margin);
        }
        if child.count > 0 {
            built.child[lane] = firsts.len() as u32;
            built.count[lane] = child.count;
            firsts.push(child.first);
        } else {
            built.child[lane] = collapse(bin, c, margin, out, firsts);
        }
    }
    out[me] = built;
    me as u32
}

impl Bvh {
    /// Builds the tree; `triangles` must index `vertices` (checked by repair) and be non-empty.
    pub fn new(vertices: &[Point3<f64>], triangles: &[[u32; 3]]) -> Self {
        let mut prims = Vec::with_capacity(triangles.len());
        let mut largest = 0.0f64;
        for (id, t) in triangles.iter().enumerate() {
            let [a, b, c] = t.map(|i| vertices[i as usize].coords);
            let (lo, hi) = (a.inf(&b).inf(&c), a.sup(&b).sup(&c));
            largest = largest.max(lo.amax()).max(hi.amax());
            let m = (a + b + c) / 3.0;
            prims.push(Prim {
                min: [lo.x, lo.y, lo.z].map(round_down),
                max: [hi.x, hi.y, hi.z].map(round_up),
                centroid: [m.x as f32, m.y as f32, m.z as f32],
                id: id as u32,
            });
        }
        let mut root = Bounds::EMPTY;
        prims.iter().for_each(|p| root.add(p));
        let mut builder = Builder {
            prims,
            nodes: Vec::with_capacity(triangles.len()),
        };
        builder.node(0, triangles.len(), root, 0);
        let Builder { prims, nodes } = builder;
        let ids: Vec<u32> = prims.iter().map(|p| p.id).collect();
        // Boxes grow by a few f32 ulps of the largest coordinate, so that distances computed
        // in f32 from a rounded query point never exceed the true distance to the true box.
        let margin = 8.0 * f64::from(f32::EPSILON) * largest;
        let mut nodes4 = Vec::with_capacity(nodes.len() / 3 + 1);
        let mut firsts = Vec::with_capacity(nodes.len() / 2 + 1);
        collapse(&nodes, 0, margin, &mut nodes4, &mut firsts);
        let tris: Vec<Tri> = ids
            .iter()
            .map(|&t| {
                let [a, b, c] = triangles[t as usize].map(|i| vertices[i as usize].coords);
                Tri {
                    a,
                    ab: b - a,
                    ac: c - a,
                }
            })
            .collect();
        let mut bounds = vec![LeafBounds::EMPTY; firsts.len()];
        for (leaf, &first) in bounds.iter_mut().zip(&firsts) {
            let first = first as usize;
            for (lane, t) in tris[first..].iter().take(LEAF_MAX).enumerate() {
                disk_lane(leaf, lane, t);
            }
        }
        Self {
            nodes: nodes4,
            tris,
            bounds,
            firsts,
            largest,
            ids,
        }
    }
}
