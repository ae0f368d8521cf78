//! Memory layout of the tree: four-wide nodes, the exact leaf-order triangles, and per leaf the
//! `f32` structure-of-arrays disks that bound them, with the `f32` rounding helpers they use.

use nalgebra::Vector3;

/// Leaves hold at most this many triangles unless the tree is too deep to split further.
pub(super) const LEAF_MAX: usize = 12;

/// Four children, as boxes in structure-of-arrays form (`min[axis][lane]`) so their
/// distances are computed together; 128 bytes, two cache lines.
#[derive(Clone, Copy, Debug)]
#[repr(C, align(64))]
pub(super) struct Node4 {
    pub(super) min: [[f32; 4]; 3],
    pub(super) max: [[f32; 4]; 3],
    /// Internal child: its node index. Leaf: its index in [`Bvh::bounds`](super::Bvh::bounds) and
    /// [`Bvh::firsts`](super::Bvh::firsts).
    pub(super) child: [u32; 4],
    /// Zero for an internal child, else the leaf's triangle count. Unused lanes have an empty
    /// box (`min = +inf`, `max = -inf`), so no query ever enters them.
    pub(super) count: [u32; 4],
}

impl Node4 {
    pub(super) const EMPTY: Self = Self {
        min: [[f32::INFINITY; 4]; 3],
        max: [[f32::NEG_INFINITY; 4]; 3],
        child: [0; 4],
        count: [0; 4],
    };
}

/// A triangle as the exact tests read it: corner `a` and edges `b - a`, `c - a` (m).
#[derive(Clone, Copy, Debug)]
pub(super) struct Tri {
    pub(super) a: Vector3<f64>,
    pub(super) ab: Vector3<f64>,
    pub(super) ac: Vector3<f64>,
}

/// A leaf's triangles as its lower bounds read them, one lane per triangle in `f32`
/// structure-of-arrays form (256 bytes, four cache lines), so the bounds of a whole leaf are
/// computed together in vector registers: each triangle's unit normal `n`, plane offset
/// `d = n . a`, and a disk in its plane that holds it (centre `c`, radius `r`, m). The distance
/// to the disk bounds the distance to the triangle from below.
#[derive(Clone, Copy, Debug)]
#[repr(C, align(64))]
pub(super) struct LeafBounds {
    n: [[f32; LEAF_MAX]; 3],
    d: [f32; LEAF_MAX],
    c: [[f32; LEAF_MAX]; 3],
    r: [f32; LEAF_MAX],
}

impl LeafBounds {
    /// Unused lanes: a disk at infinity (they are also masked out by the leaf's count).
    pub(super) const EMPTY: Self = Self {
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
    pub(super) fn distances2(&self, p: &[f32; 3]) -> [f32; LEAF_MAX] {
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

pub(super) fn round_down(x: f64) -> f32 {
    let f = x as f32;
    if f64::from(f) > x { f.next_down() } else { f }
}

pub(super) fn round_up(x: f64) -> f32 {
    let f = x as f32;
    if f64::from(f) < x { f.next_up() } else { f }
}

/// `min`/`max` without the NaN handling of `f32::min` (inputs are never NaN here), so they
/// compile to single instructions in the build's hot loops.
#[inline(always)]
pub(super) fn lo(a: f32, b: f32) -> f32 {
    if b < a { b } else { a }
}

#[inline(always)]
pub(super) fn hi(a: f32, b: f32) -> f32 {
    if b > a { b } else { a }
}

/// Fills `lane` of `leaf` with the disk of triangle `t`: centred on its centroid, radius the
/// farthest corner, everything rounded outward to `f32` and the radius grown by a few `f32`
/// ulps, so the disk holds the triangle. A degenerate triangle gets a zero normal: its disk is
/// then a ball around the centroid, which still holds it.
pub(super) fn disk_lane(leaf: &mut LeafBounds, lane: usize, t: &Tri) {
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
