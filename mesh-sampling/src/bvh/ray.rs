//! Ray casts: slab tests against the four-wide nodes, nearest entry first, and a two-sided
//! Moeller-Trumbore triangle test.

use nalgebra::{Point3, Vector3};

use super::layout::{Node4, Tri};
use super::{Bvh, STACK, pop_within};

/// Barycentric slack of the ray-triangle test, so a ray through a shared edge cannot slip
/// between its two triangles by rounding (it is off by at most this fraction of an edge).
const RAY_SLACK: f64 = 1e-10;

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

/// Lanes sorted by key, ascending (four elements: a fixed sorting network).
#[inline(always)]
pub(super) fn sorted_lanes<T: PartialOrd + Copy>(key: &[T; 4]) -> [usize; 4] {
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

impl Bvh {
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
                    if let Some(hit) = ray_triangle(&o.coords, d, t, best_t)
                        && takes_over(hit, first + k, best_t, best)
                    {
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

/// Whether a hit at `t` on leaf-order triangle `k` replaces the best so far: the nearer one
/// wins, and of two at the same distance (a ray through a shared edge) the lower index, so the
/// answer does not depend on the order triangles are visited in, which differs between
/// [`Bvh::cast_ray`] and the packets of [`Bvh::cast_parallel`].
#[inline(always)]
pub(super) fn takes_over(t: f64, k: usize, best_t: f64, best: Option<usize>) -> bool {
    t < best_t || best.is_none_or(|b| k < b)
}

/// What Moeller-Trumbore computes from the direction and the triangle alone, shared by every
/// ray of a packet: `p = d x (c - a)` and `1 / det`; `None` when the ray runs parallel to the
/// triangle's plane.
#[inline(always)]
pub(super) fn direction_terms(d: &Vector3<f64>, t: &Tri) -> Option<(Vector3<f64>, f64)> {
    let p = d.cross(&t.ac);
    let det = t.ab.dot(&p);
    if det == 0.0 || !det.is_finite() {
        return None;
    }
    Some((p, 1.0 / det))
}

/// Moeller-Trumbore, both sides; the hit parameter if it lies in `[0, t_max]`.
#[inline(always)]
fn ray_triangle(o: &Vector3<f64>, d: &Vector3<f64>, t: &Tri, t_max: f64) -> Option<f64> {
    let (p, inv) = direction_terms(d, t)?;
    ray_triangle_with(o, d, t, &p, inv, t_max)
}

/// [`ray_triangle`] given the [`direction_terms`] `p` and `inv`.
#[inline(always)]
pub(super) fn ray_triangle_with(
    o: &Vector3<f64>,
    d: &Vector3<f64>,
    t: &Tri,
    p: &Vector3<f64>,
    inv: f64,
    t_max: f64,
) -> Option<f64> {
    let s = o - t.a;
    let u = s.dot(p) * inv;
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
