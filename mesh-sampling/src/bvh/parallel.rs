//! Packets of parallel rays: one traversal of the tree for up to [`PACKET`] rays that share a
//! direction (a gripper pad's grid of closing rays), each ray's answer exactly
//! [`Bvh::cast_ray`]'s.
//!
//! Each node on the stack carries the mask of the rays that may still meet it. A child keeps
//! the rays whose origins lie in its box's shadow across the direction (the projected box's
//! bounding rectangle) and whose best hit so far is not nearer than the box's nearest depth
//! along it: a superset of the rays whose own slab test passes, so nothing a single ray would
//! visit is skipped. Children are visited nearest depth first. In a leaf each triangle's
//! direction terms of Moeller-Trumbore are computed once for the packet, then its rays get the
//! exact test: the same function on the same numbers as a single ray's, so the hits are bit for
//! bit the same, and [`takes_over`] makes the winner among equal distances independent of the
//! visiting order.

use nalgebra::{Point3, Unit, Vector3};

use crate::basis::basis;

use super::ray::{direction_terms, ray_triangle_with, sorted_lanes, takes_over};
use super::{Bvh, STACK};

/// Rays per packet: the per-ray state lives on the stack.
pub(crate) const PACKET: usize = 32;

impl Bvh {
    /// For each origin `o[r]`, the first triangle hit by `o[r] + t d`, `0 <= t <= t_max`, from
    /// either side, exactly as [`Bvh::cast_ray`] finds it: `out[r] = (mesh triangle, t)`. At
    /// most [`PACKET`] origins, `out` as long.
    pub fn cast_parallel(
        &self,
        origins: &[Point3<f64>],
        d: &Vector3<f64>,
        t_max: f64,
        out: &mut [Option<(u32, f64)>],
    ) {
        debug_assert!(origins.len() <= PACKET && out.len() == origins.len());
        let n = origins.len();
        if n == 0 {
            return;
        }
        // Any frame across the direction serves: the shadows only bound what the exact test
        // decides.
        let (e1, e2) = basis(&Unit::new_unchecked(*d));
        // Each origin across the direction (its shadow point) and along it.
        let mut across_o = [(0.0, 0.0); PACKET];
        let mut along_o = [0.0; PACKET];
        let mut reach = 0.0f64;
        for (r, o) in origins.iter().enumerate() {
            across_o[r] = (e1.dot(&o.coords), e2.dot(&o.coords));
            along_o[r] = d.dot(&o.coords);
            reach = reach.max(o.coords.amax());
        }
        // The boxes' shadows and depths grow by this: the projections' rounding is about
        // 1e-16 of the coordinates, and the boxes already hold their triangles with room.
        let grow = 1e-9 * (reach + self.largest);
        let mut best_t = [t_max.min(f64::MAX); PACKET];
        let mut best: [Option<usize>; PACKET] = [None; PACKET];
        // The rays of `mask` that can still meet something at depth `near` along the direction
        // before their best hit so far.
        let still = |mask: u32, near: f64, best_t: &[f64; PACKET]| -> u32 {
            let mut out = 0u32;
            let mut rays = mask;
            while rays != 0 {
                let r = rays.trailing_zeros() as usize;
                rays &= rays - 1;
                out |= u32::from(near - along_o[r] - grow <= best_t[r]) << r;
            }
            out
        };
        let mut stack = [(0u32, 0u32, 0.0f64); STACK];
        stack[0] = (0, u32::MAX >> (PACKET - n), f64::NEG_INFINITY);
        let mut top = 1usize;
        while top > 0 {
            top -= 1;
            let (node, mask, near) = stack[top];
            let mask = still(mask, near, &best_t);
            if mask == 0 {
                continue;
            }
            let nd = &self.nodes[node as usize];
            // Per lane: the box's shadow across the direction (centre and half-sides of the
            // projected box's bounding rectangle) and its nearest depth along it. A ray meets
            // the box only if its shadow point lies in the shadow, and then no nearer than
            // that depth less its own; this holds every ray whose own slab test passes.
            let mut lane_mask = [0u32; 4];
            let mut depth = [f64::INFINITY; 4];
            for lane in 0..4 {
                // An unused lane's box is inverted.
                if nd.min[0][lane] > nd.max[0][lane] {
                    continue;
                }
                let (mut cx, mut cy, mut hx, mut hy) = (0.0, 0.0, grow, grow);
                let (mut cd, mut hd) = (0.0, 0.0);
                for k in 0..3 {
                    let (b0, b1) = (f64::from(nd.min[k][lane]), f64::from(nd.max[k][lane]));
                    let (c, h) = ((b0 + b1) / 2.0, (b1 - b0) / 2.0);
                    cx += e1[k] * c;
                    cy += e2[k] * c;
                    cd += d[k] * c;
                    hx += e1[k].abs() * h;
                    hy += e2[k].abs() * h;
                    hd += d[k].abs() * h;
                }
                depth[lane] = cd - hd;
                let mut inside = 0u32;
                let mut rays = mask;
                while rays != 0 {
                    let r = rays.trailing_zeros() as usize;
                    rays &= rays - 1;
                    let (x, y) = across_o[r];
                    inside |= u32::from((x - cx).abs() <= hx && (y - cy).abs() <= hy) << r;
                }
                lane_mask[lane] = still(inside, depth[lane], &best_t);
            }
            let order = sorted_lanes(&depth);
            // Leaves nearest first; each ray there tested against every triangle. Testing
            // more pairs than a single ray would cannot change an answer: each ray's is the
            // nearest of all the hits Moeller-Trumbore accepts, whoever finds them.
            for &lane in &order {
                let count = nd.count[lane] as usize;
                if count == 0 || lane_mask[lane] == 0 {
                    continue;
                }
                let active = still(lane_mask[lane], depth[lane], &best_t);
                let first = self.firsts[nd.child[lane] as usize] as usize;
                for (j, t) in self.tris[first..first + count].iter().enumerate() {
                    let Some((p, inv_det)) = direction_terms(d, t) else {
                        continue;
                    };
                    let k = first + j;
                    let mut rays = active;
                    while rays != 0 {
                        let r = rays.trailing_zeros() as usize;
                        rays &= rays - 1;
                        if let Some(hit) =
                            ray_triangle_with(&origins[r].coords, d, t, &p, inv_det, best_t[r])
                            && takes_over(hit, k, best_t[r], best[r])
                        {
                            best_t[r] = hit;
                            best[r] = Some(k);
                        }
                    }
                }
            }
            // Inner children farthest first onto the stack, so the nearest comes off first.
            for &lane in order.iter().rev() {
                if nd.count[lane] == 0 && lane_mask[lane] != 0 {
                    stack[top] = (nd.child[lane], lane_mask[lane], depth[lane]);
                    top += 1;
                }
            }
        }
        for r in 0..n {
            out[r] = best[r].map(|k| (self.ids[k], best_t[r]));
        }
    }
}
