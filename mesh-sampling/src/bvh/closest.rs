//! Closest-point (projection) queries: the mask-driven node visit, the per-leaf `f32` lower
//! bounds and the exact point-triangle test.

use nalgebra::{Point3, Vector3};

use super::layout::{LEAF_MAX, Node4, Tri, hi};
use super::{Bvh, Closest, Location, STACK, pop_within};

/// The best triangle so far of a closest-point query.
struct Nearest {
    d2: f64,
    /// A leaf's triangles whose `f32` disk distance (squared) is above this are dismissed:
    /// `(sqrt(d2) + slack)^2`, grown beyond its `f32` rounding, where `slack` exceeds the
    /// `f32` error of that distance, so no triangle that may be nearer is dismissed.
    dismiss: f32,
    /// See [`disk_slack`] (m).
    slack: f64,
    /// Boxes are entered while their f32 distance is within this: a relative slack far above
    /// f32 rounding, so no box that may hold the answer is skipped.
    prune: f32,
    k: usize,
    offset: Vector3<f64>,
    location: Location,
}

impl Nearest {
    /// Whether a triangle whose `f32` disk distance (squared) is `bound` cannot be nearer.
    /// A bound that overflowed `f32` (infinite, or NaN from infinities) decides nothing.
    #[inline(always)]
    fn dismisses(&self, bound: f32) -> bool {
        bound > self.dismiss && bound < f32::INFINITY
    }

    /// Tests leaf-order triangle `k` exactly and keeps it if it is strictly closer.
    #[inline(always)]
    fn offer(&mut self, k: usize, t: &Tri, p: &Vector3<f64>) {
        let ap = p - t.a;
        let (offset, location) = closest_on_triangle(&ap, t);
        let d2 = (ap - offset).norm_squared();
        if d2 < self.d2 {
            self.d2 = d2;
            // Rounding to f32 moves a value by less than 1e-7 of it, so both stay above what
            // they bound without a rounding branch.
            self.prune = ((d2 * (1.0 + 1e-5)) as f32).min(f32::MAX);
            self.dismiss = ((d2.sqrt() + self.slack).powi(2) * (1.0 + 1e-6)) as f32;
            self.k = k;
            self.offset = offset;
            self.location = location;
        }
    }
}

/// Closest point of a triangle to `p` (Ericson, Real-Time Collision Detection, 5.1.5), as an
/// offset from `a`, with the feature it lies on.
#[inline(always)]
fn closest_on_triangle(ap: &Vector3<f64>, t: &Tri) -> (Vector3<f64>, Location) {
    let (ab, ac) = (&t.ab, &t.ac);
    let d1 = ab.dot(ap);
    let d2 = ac.dot(ap);
    if d1 <= 0.0 && d2 <= 0.0 {
        return (Vector3::zeros(), Location::Vertex(0));
    }
    let bp = ap - ab;
    let d3 = ab.dot(&bp);
    let d4 = ac.dot(&bp);
    if d3 >= 0.0 && d4 <= d3 {
        return (*ab, Location::Vertex(1));
    }
    let vc = d1 * d4 - d3 * d2;
    if vc <= 0.0 && d1 >= 0.0 && d3 <= 0.0 {
        let v = d1 / (d1 - d3);
        return (ab * v, Location::Edge(0));
    }
    let cp = ap - ac;
    let d5 = ab.dot(&cp);
    let d6 = ac.dot(&cp);
    if d6 >= 0.0 && d5 <= d6 {
        return (*ac, Location::Vertex(2));
    }
    let vb = d5 * d2 - d1 * d6;
    if vb <= 0.0 && d2 >= 0.0 && d6 <= 0.0 {
        let w = d2 / (d2 - d6);
        return (ac * w, Location::Edge(2));
    }
    let va = d3 * d6 - d5 * d4;
    if va <= 0.0 && d4 - d3 >= 0.0 && d5 - d6 >= 0.0 {
        let w = (d4 - d3) / ((d4 - d3) + (d5 - d6));
        return (ab + (ac - ab) * w, Location::Edge(1));
    }
    let denom = 1.0 / (va + vb + vc);
    (ab * (vb * denom) + ac * (vc * denom), Location::Face)
}

/// Squared distances (m^2) from `p` to the four boxes, in `f32` (boxes are grown so this never
/// exceeds the true distance).
#[inline(always)]
#[allow(clippy::needless_range_loop)] // parallel arrays: indices say which lane is which
fn box_distances2(node: &Node4, p: &[f32; 3]) -> [f32; 4] {
    let mut d2 = [0.0f32; 4];
    for k in 0..3 {
        for lane in 0..4 {
            let below = node.min[k][lane] - p[k];
            let above = p[k] - node.max[k][lane];
            let e = hi(hi(below, above), 0.0);
            d2[lane] += e * e;
        }
    }
    d2
}

/// Lanes sorted by their non-negative `f32` key, ascending, without branches: the key's bits
/// (which order like the values for non-negative floats) and the lane are packed into one
/// integer and sorted with `min`/`max`, so no comparison is mispredicted.
#[inline(always)]
fn sorted_by_distance(key: &[f32; 4]) -> [usize; 4] {
    let mut k = [0u64; 4];
    for lane in 0..4 {
        k[lane] = (u64::from(key[lane].to_bits()) << 2) | lane as u64;
    }
    let mut cas = |i: usize, j: usize| {
        let (a, b) = (k[i], k[j]);
        k[i] = a.min(b);
        k[j] = a.max(b);
    };
    cas(0, 1);
    cas(2, 3);
    cas(0, 2);
    cas(1, 3);
    cas(1, 2);
    k.map(|x| (x & 3) as usize)
}

/// How far (m) the `f32` disk distance of a leaf's triangle from `p` can fall below the true
/// distance to the triangle. The disk holds the triangle, so the exact distance to it is a
/// lower bound; the `f32` one differs by the rounding of `p`, of the disk data (normal,
/// offset, centre, radius) and of a dozen operations, each a few `f32` ulps of the largest
/// coordinate involved: at most about 3e-6 of it. This slack (about 80 ulps) is three times
/// that, and still far below the distances that decide the pruning.
fn disk_slack(p: &Vector3<f64>, largest: f64) -> f64 {
    1e-5 * (p.amax() + largest)
}

impl Bvh {
    /// The closest point of the mesh to `p` (finite), its triangle and feature.
    pub fn closest_point(&self, p: &Point3<f64>) -> Closest {
        let pf = [p.x as f32, p.y as f32, p.z as f32];
        let pv = p.coords;
        let mut best = Nearest {
            d2: f64::INFINITY,
            dismiss: f32::INFINITY,
            slack: disk_slack(&pv, self.largest),
            prune: f32::MAX,
            k: 0,
            offset: Vector3::zeros(),
            location: Location::Vertex(0),
        };
        let mut stack = [(0u32, 0.0f32); STACK];
        let mut top = 0usize;
        let mut node = 0u32;
        loop {
            let n = &self.nodes[node as usize];
            let d2 = box_distances2(n, &pf);
            let order = sorted_by_distance(&d2);
            let mut within = [false; 4];
            let mut is_leaf = [false; 4];
            for lane in 0..4 {
                within[lane] = d2[lane] <= best.prune;
                is_leaf[lane] = n.count[lane] > 0;
            }
            // Inner children within reach go on the stack farthest first, so the nearest is
            // popped next; written unconditionally and kept by moving `top`, without branches.
            for &lane in order.iter().rev() {
                stack[top & (STACK - 1)] = (n.child[lane], d2[lane]);
                // `&`, not `&&`: a short-circuit here compiles to a mispredicted branch.
                top += usize::from(within[lane]) & usize::from(!is_leaf[lane]);
            }
            // Leaf lanes within reach, nearest first, gathered the same way.
            let mut leaves = [0usize; 4];
            let mut n_leaves = 0;
            for &lane in &order {
                leaves[n_leaves & 3] = lane;
                n_leaves += usize::from(within[lane]) & usize::from(is_leaf[lane]);
            }
            for &lane in &leaves[..n_leaves] {
                if d2[lane] > best.prune {
                    break;
                }
                let count = n.count[lane] as usize;
                self.closest_in_leaf(n.child[lane] as usize, count, &pf, &pv, &mut best);
            }
            // The nearest child, or the next subtree that can still hold a closer point.
            match pop_within(&stack, &mut top, best.prune) {
                Some(child) => node = child,
                None => break,
            }
        }
        if best.d2 == f64::INFINITY {
            // Only for points so far away (beyond about 1e19 m) that the f32 box distances
            // overflow: test every triangle (the first one is always taken).
            best.d2 = f64::MAX;
            for (k, t) in self.tris.iter().enumerate() {
                best.offer(k, t, &pv);
            }
        }
        Closest {
            triangle: self.ids[best.k],
            point: Point3::from(self.tris[best.k].a + best.offset),
            location: best.location,
        }
    }

    /// Offers the `count` triangles of leaf `leaf` to `best`: lower bounds for all of them
    /// first, then the exact test for those whose bound is below the best so far.
    // Not inlined: inside the traversal loop it made the loop spill its registers (measured).
    #[inline(never)]
    fn closest_in_leaf(
        &self,
        leaf: usize,
        count: usize,
        pf: &[f32; 3],
        p: &Vector3<f64>,
        best: &mut Nearest,
    ) {
        let first = self.firsts[leaf] as usize;
        let tris = &self.tris[first..first + count];
        let bound = self.bounds[leaf].distances2(pf);
        let mut mask = 0u32;
        for (lane, &b) in bound.iter().enumerate() {
            mask |= u32::from(!best.dismisses(b)) << lane;
        }
        mask &= (1u32 << count.min(LEAF_MAX)) - 1;
        while mask != 0 {
            let k = mask.trailing_zeros() as usize;
            mask &= mask - 1;
            if !best.dismisses(bound[k]) {
                best.offer(first + k, &tris[k], p);
            }
        }
        // Leaves longer than LEAF_MAX exist only at MAX_DEPTH: their tail is tested directly.
        for (k, t) in tris.iter().enumerate().skip(LEAF_MAX) {
            best.offer(first + k, t, p);
        }
    }
}
