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
//! use the same tree with slab tests, nearest entry first.

use nalgebra::{Point3, Vector3};

/// Leaves hold at most this many triangles unless the tree is too deep to split further.
const LEAF_MAX: usize = 12;
/// Nodes this small are split at the centroid median instead of by SAH.
const SMALL: usize = 18;
/// SAH bins per axis.
const BINS: usize = 12;
/// No node is split below this depth, so traversal stacks of this size cannot overflow.
const MAX_DEPTH: usize = 60;
/// Barycentric slack of the ray-triangle test, so a ray through a shared edge cannot slip
/// between its two triangles by rounding (it is off by at most this fraction of an edge).
const RAY_SLACK: f64 = 1e-10;

/// Four children, as boxes in structure-of-arrays form (`min[axis][lane]`) so their
/// distances are computed together; 128 bytes, two cache lines.
#[derive(Clone, Copy, Debug)]
#[repr(C, align(64))]
struct Node4 {
    min: [[f32; 4]; 3],
    max: [[f32; 4]; 3],
    /// Internal child: its node index. Leaf: its index in [`Bvh::bounds`] and [`Bvh::firsts`].
    child: [u32; 4],
    /// Zero for an internal child, else the leaf's triangle count. Unused lanes have an empty
    /// box (`min = +inf`, `max = -inf`), so no query ever enters them.
    count: [u32; 4],
}

impl Node4 {
    const EMPTY: Self = Self {
        min: [[f32::INFINITY; 4]; 3],
        max: [[f32::NEG_INFINITY; 4]; 3],
        child: [0; 4],
        count: [0; 4],
    };
}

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

/// A triangle as the exact tests read it: corner `a` and edges `b - a`, `c - a` (m).
#[derive(Clone, Copy, Debug)]
struct Tri {
    a: Vector3<f64>,
    ab: Vector3<f64>,
    ac: Vector3<f64>,
}

/// A leaf's triangles as its lower bounds read them, one lane per triangle in `f32`
/// structure-of-arrays form (256 bytes, four cache lines), so the bounds of a whole leaf are
/// computed together in vector registers: each triangle's unit normal `n`, plane offset
/// `d = n . a`, and a disk in its plane that holds it (centre `c`, radius `r`, m). The distance
/// to the disk bounds the distance to the triangle from below.
#[derive(Clone, Copy, Debug)]
#[repr(C, align(64))]
struct LeafBounds {
    n: [[f32; LEAF_MAX]; 3],
    d: [f32; LEAF_MAX],
    c: [[f32; LEAF_MAX]; 3],
    r: [f32; LEAF_MAX],
}

impl LeafBounds {
    /// Unused lanes: a disk at infinity (they are also masked out by the leaf's count).
    const EMPTY: Self = Self {
        n: [[0.0; LEAF_MAX]; 3],
        d: [0.0; LEAF_MAX],
        c: [[f32::INFINITY; LEAF_MAX]; 3],
        r: [0.0; LEAF_MAX],
    };

    /// Squared distances (m^2, `f32`) from `p` to the lanes' disks: the squared distance to
    /// the plane plus the squared distance, in the plane, from the foot of the perpendicular
    /// to the disk. Branch-free; the foot is formed as a vector rather than as
    /// `|p - c|^2 - plane^2`, which cancels.
    #[inline(always)]
    fn distances2(&self, p: &[f32; 3]) -> [f32; LEAF_MAX] {
        let mut out = [0.0f32; LEAF_MAX];
        // In fours, which is what the vectorizer turns into clean SSE (one lane per triangle).
        for quad in 0..LEAF_MAX / 4 {
            let d = self.quad_distances2(quad * 4, p);
            out[quad * 4..quad * 4 + 4].copy_from_slice(&d);
        }
        out
    }

    /// [`Self::distances2`] of lanes `at..at + 4`.
    #[inline(always)]
    #[allow(clippy::needless_range_loop)] // parallel arrays: indices say which lane is which
    fn quad_distances2(&self, at: usize, p: &[f32; 3]) -> [f32; 4] {
        let q = |a: &[f32; LEAF_MAX]| -> [f32; 4] { [a[at], a[at + 1], a[at + 2], a[at + 3]] };
        let (nx, ny, nz) = (q(&self.n[0]), q(&self.n[1]), q(&self.n[2]));
        let (cx, cy, cz) = (q(&self.c[0]), q(&self.c[1]), q(&self.c[2]));
        let (d, r) = (q(&self.d), q(&self.r));
        let mut out = [0.0f32; 4];
        for lane in 0..4 {
            let plane = nx[lane] * p[0] + ny[lane] * p[1] + nz[lane] * p[2] - d[lane];
            let fx = p[0] - cx[lane] - nx[lane] * plane;
            let fy = p[1] - cy[lane] - ny[lane] * plane;
            let fz = p[2] - cz[lane] - nz[lane] * plane;
            let foot = (fx * fx + fy * fy + fz * fz).sqrt();
            let lateral = hi(foot - r[lane], 0.0);
            out[lane] = plane * plane + lateral * lateral;
        }
        out
    }
}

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

fn round_down(x: f64) -> f32 {
    let f = x as f32;
    if f64::from(f) > x { f.next_down() } else { f }
}

fn round_up(x: f64) -> f32 {
    let f = x as f32;
    if f64::from(f) < x { f.next_up() } else { f }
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

/// `min`/`max` without the NaN handling of `f32::min` (inputs are never NaN here), so they
/// compile to single instructions in the build's hot loops.
#[inline(always)]
fn lo(a: f32, b: f32) -> f32 {
    if b < a { b } else { a }
}

#[inline(always)]
fn hi(a: f32, b: f32) -> f32 {
    if b > a { b } else { a }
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

/// Entry parameters of the ray into the four boxes (infinite when it misses or enters after
/// `t_max`), in `f64`.
#[inline(always)]
fn box_entries(node: &Node4, o: &[f64; 3], inv: &[f64; 3], t_max: f64) -> [f64; 4] {
    let mut t0 = [0.0f64; 4];
    let mut t1 = [t_max; 4];
    for k in 0..3 {
        for lane in 0..4 {
            let a = (f64::from(node.min[k][lane]) - o[k]) * inv[k];
            let b = (f64::from(node.max[k][lane]) - o[k]) * inv[k];
            // `min`/`max` drop the NaN of 0 * inf (a ray in a slab's plane), keeping t0/t1.
            t0[lane] = t0[lane].max(a.min(b));
            t1[lane] = t1[lane].min(a.max(b));
        }
    }
    let mut out = [f64::INFINITY; 4];
    for lane in 0..4 {
        // An unused lane's box is inverted, which the slab test alone does not see.
        if t0[lane] <= t1[lane] && node.min[0][lane] <= node.max[0][lane] {
            out[lane] = t0[lane];
        }
    }
    out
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

/// Lanes sorted by key, ascending (four elements: a fixed sorting network).
#[inline(always)]
fn sorted_lanes<T: PartialOrd + Copy>(key: &[T; 4]) -> [usize; 4] {
    let mut o = [0usize, 1, 2, 3];
    let mut swap = |i: usize, j: usize| {
        if key[o[j]] < key[o[i]] {
            o.swap(i, j);
        }
    };
    swap(0, 1);
    swap(2, 3);
    swap(0, 2);
    swap(1, 3);
    swap(1, 2);
    o
}

/// Fills `lane` of `leaf` with the disk of triangle `t`: centred on its centroid, radius the
/// farthest corner, everything rounded outward to `f32` and the radius grown by a few `f32`
/// ulps, so the disk holds the triangle. A degenerate triangle gets a zero normal: its disk is
/// then a ball around the centroid, which still holds it.
fn disk_lane(leaf: &mut LeafBounds, lane: usize, t: &Tri) {
    let n = t.ab.cross(&t.ac);
    let len = n.norm();
    let n = if len > 0.0 { n / len } else { Vector3::zeros() };
    let centroid = t.a + (t.ab + t.ac) / 3.0;
    let r = [t.a, t.a + t.ab, t.a + t.ac]
        .iter()
        .map(|v| (v - centroid).norm())
        .fold(0.0, f64::max);
    for k in 0..3 {
        leaf.n[k][lane] = n[k] as f32;
        leaf.c[k][lane] = centroid[k] as f32;
    }
    leaf.d[lane] = n.dot(&t.a) as f32;
    leaf.r[lane] = round_up(r * (1.0 + 8.0 * f64::from(f32::EPSILON)));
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

/// Traversal stack capacity: at most three entries per level of four-wide nodes, plus the
/// scratch slots a node writes past the top.
/// A power of two, so indices masked with `STACK - 1` need no bounds check (the mask never
/// changes one: `top` stays below `3 * MAX_DEPTH + 4`).
const STACK: usize = (3 * MAX_DEPTH + 4).next_power_of_two();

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

    /// The first triangle hit by the ray `o + t d`, `0 <= t <= t_max`, from either side:
    /// `(mesh triangle, t)`.
    pub fn cast_ray(&self, o: &Point3<f64>, d: &Vector3<f64>, t_max: f64) -> Option<(u32, f64)> {
        let oq = [o.x, o.y, o.z];
        let inv = [1.0 / d.x, 1.0 / d.y, 1.0 / d.z];
        // Finite, so that unused lanes (entry +inf) are never entered.
        let mut best_t = t_max.min(f64::MAX);
        let mut best: Option<usize> = None;
        let mut stack = [(0u32, 0.0f64); STACK];
        let mut top = 0usize;
        let mut node = 0u32;
        loop {
            let n = &self.nodes[node as usize];
            let entry = box_entries(n, &oq, &inv, best_t);
            let order = sorted_lanes(&entry);
            let mut descend = None;
            for &lane in order.iter().rev() {
                if entry[lane] > best_t || n.count[lane] > 0 {
                    continue;
                }
                if let Some(prev) = descend.replace((n.child[lane], entry[lane])) {
                    stack[top] = prev;
                    top += 1;
                }
            }
            for &lane in &order {
                if entry[lane] > best_t {
                    break;
                }
                let count = n.count[lane] as usize;
                if count == 0 {
                    continue;
                }
                let first = self.firsts[n.child[lane] as usize] as usize;
                for (k, t) in self.tris[first..first + count].iter().enumerate() {
                    if let Some(hit) = ray_triangle(&o.coords, d, t, best_t) {
                        best_t = hit;
                        best = Some(first + k);
                    }
                }
            }
            match descend {
                Some((child, t)) if t <= best_t => {
                    node = child;
                    continue;
                }
                _ => {}
            }
            match pop_within(&stack, &mut top, best_t) {
                Some(child) => node = child,
                None => break,
            }
        }
        best.map(|k| (self.ids[k], best_t))
    }
}

/// Moeller-Trumbore, both sides; the hit parameter if it lies in `[0, t_max]`.
#[inline(always)]
fn ray_triangle(o: &Vector3<f64>, d: &Vector3<f64>, t: &Tri, t_max: f64) -> Option<f64> {
    let p = d.cross(&t.ac);
    let det = t.ab.dot(&p);
    if det == 0.0 || !det.is_finite() {
        return None;
    }
    let inv = 1.0 / det;
    let s = o - t.a;
    let u = s.dot(&p) * inv;
    if !(-RAY_SLACK..=1.0 + RAY_SLACK).contains(&u) {
        return None;
    }
    let q = s.cross(&t.ab);
    let v = d.dot(&q) * inv;
    if v < -RAY_SLACK || u + v > 1.0 + RAY_SLACK {
        return None;
    }
    let hit = t.ac.dot(&q) * inv;
    (hit >= 0.0 && hit <= t_max).then_some(hit)
}
