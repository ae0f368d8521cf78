//! Exact collision times of a translating box against triangles, by the separating-axis
//! theorem: for a box and a triangle the 13 axes (3 box normals, the triangle normal, 9 edge
//! cross products) decide overlap at every instant, and along each axis the box's projection
//! moves linearly, so the overlapping times form an interval per axis. Their intersection is
//! the exact set of contact times; its start is the time of impact. No iteration, no
//! tolerance beyond rounding: the same answer as parry3d's f64 shape cast (checked in the
//! tests), several times faster, and it stops at the first hit when only a yes/no is needed.

use std::cell::Cell;

use parry3d_f64::math::{Pose, Vector};
use parry3d_f64::partitioning::TraversalAction;
use parry3d_f64::query;
use parry3d_f64::shape::{Cuboid, TriMesh, Triangle};

/// A box (centre `c` at time 0, unit axes `a`, half extents `h`) translating by `v` over
/// times `[0, 1]`. `v = 0` is a static box.
#[derive(Debug, Clone, Copy)]
pub(crate) struct SweptBox {
    pub c: Vector,
    pub a: [Vector; 3],
    pub h: [f64; 3],
    pub v: Vector,
}

impl SweptBox {
    #[inline]
    fn radius(&self, n: Vector) -> f64 {
        self.h[0] * self.a[0].dot(n).abs()
            + self.h[1] * self.a[1].dot(n).abs()
            + self.h[2] * self.a[2].dot(n).abs()
    }

    /// The separating axes used to prune the BVH, with everything about the box projected on
    /// them once per sweep (the BVH visit then costs two dot products per axis).
    fn aabb_axes(&self) -> AabbAxes {
        let n = [
            Vector::X,
            Vector::Y,
            Vector::Z,
            self.a[0],
            self.a[1],
            self.a[2],
            self.a[0].cross(self.v),
            self.a[1].cross(self.v),
            self.a[2].cross(self.v),
        ];
        AabbAxes {
            // A static box has no motion cross axes (they would be zero vectors).
            count: if self.v == Vector::ZERO { 6 } else { 9 },
            n,
            abs_n: n.map(|n| n.abs()),
            r: n.map(|n| self.radius(n)),
            cn: n.map(|n| self.c.dot(n)),
            vn: n.map(|n| self.v.dot(n)),
        }
    }

    /// A lower bound on the first time in `[0, 1]` at which the box touches an AABB, or
    /// `None` when it never does (moving SAT on the AABB normals, the box normals and the box
    /// axes crossed with the motion, which need not be all separating axes): prunes the BVH.
    #[cfg(test)]
    fn aabb_toi_bound(&self, mins: Vector, maxs: Vector) -> Option<f64> {
        self.aabb_axes().toi_bound(mins, maxs)
    }

    /// The first time in `[0, 1]` at which the box touches the triangle, if any.
    ///
    /// Works in the box's own frame (centre at the origin at time 0), where the box normals
    /// are the coordinate axes and each edge-cross axis has two zero components, so every
    /// projection is a couple of products.
    fn triangle_toi(&self, p: &[Vector; 3]) -> Option<f64> {
        let local = |w: Vector| Vector::new(self.a[0].dot(w), self.a[1].dot(w), self.a[2].dot(w));
        let q = [
            local(p[0] - self.c),
            local(p[1] - self.c),
            local(p[2] - self.c),
        ];
        let v = local(self.v);
        let h = Vector::new(self.h[0], self.h[1], self.h[2]);
        let (mut lo, mut hi) = (0.0f64, 1.0f64);
        // One separating axis given the triangle's projections, the box radius and the motion.
        let mut axis = |p0: f64, p1: f64, p2: f64, r: f64, vn: f64| -> bool {
            let (tmin, tmax) = (p0.min(p1).min(p2), p0.max(p1).max(p2));
            interval(&mut lo, &mut hi, tmin - r, tmax + r, vn)
        };
        if !axis(q[0].x, q[1].x, q[2].x, h.x, v.x)
            || !axis(q[0].y, q[1].y, q[2].y, h.y, v.y)
            || !axis(q[0].z, q[1].z, q[2].z, h.z, v.z)
        {
            return None;
        }
        let edges = [q[1] - q[0], q[2] - q[1], q[0] - q[2]];
        let normal = edges[0].cross(edges[1]);
        if normal.length_squared() > 0.0 {
            let d = |w: Vector| w.dot(normal);
            if !axis(d(q[0]), d(q[1]), d(q[2]), h.dot(normal.abs()), d(v)) {
                return None;
            }
        }
        for e in &edges {
            let tiny = 1e-24 * e.length_squared();
            // x × e = (0, -e.z, e.y), y × e = (e.z, 0, -e.x), z × e = (-e.y, e.x, 0).
            if e.y * e.y + e.z * e.z > tiny {
                let d = |w: Vector| w.z * e.y - w.y * e.z;
                let r = h.y * e.z.abs() + h.z * e.y.abs();
                if !axis(d(q[0]), d(q[1]), d(q[2]), r, d(v)) {
                    return None;
                }
            }
            if e.x * e.x + e.z * e.z > tiny {
                let d = |w: Vector| w.x * e.z - w.z * e.x;
                let r = h.x * e.z.abs() + h.z * e.x.abs();
                if !axis(d(q[0]), d(q[1]), d(q[2]), r, d(v)) {
                    return None;
                }
            }
            if e.x * e.x + e.y * e.y > tiny {
                let d = |w: Vector| w.y * e.x - w.x * e.y;
                let r = h.x * e.y.abs() + h.y * e.x.abs();
                if !axis(d(q[0]), d(q[1]), d(q[2]), r, d(v)) {
                    return None;
                }
            }
        }
        Some(lo)
    }

    /// The box's pose at time `t`.
    fn pose_at(&self, t: f64) -> Pose {
        let rot = parry3d_f64::math::Mat3::from_cols(self.a[0], self.a[1], self.a[2]);
        Pose::from_parts(
            self.c + self.v * t,
            parry3d_f64::math::Rot3::from_mat3(&rot),
        )
    }
}

/// The pruning axes of one sweep, projected (see [`SweptBox::aabb_axes`]).
struct AabbAxes {
    /// How many of the axes are used.
    count: usize,
    n: [Vector; 9],
    abs_n: [Vector; 9],
    /// The box's radius along each axis.
    r: [f64; 9],
    /// The box centre (time 0) along each axis.
    cn: [f64; 9],
    /// The motion along each axis.
    vn: [f64; 9],
}

impl AabbAxes {
    /// See [`SweptBox::aabb_toi_bound`].
    #[inline]
    fn toi_bound(&self, mins: Vector, maxs: Vector) -> Option<f64> {
        let bc = (mins + maxs) * 0.5;
        let bh = (maxs - mins) * 0.5;
        let (mut lo, mut hi) = (0.0f64, 1.0f64);
        for i in 0..self.count {
            let r = self.r[i] + bh.dot(self.abs_n[i]);
            let d = bc.dot(self.n[i]) - self.cn[i];
            if !interval(&mut lo, &mut hi, d - r, d + r, self.vn[i]) {
                return None;
            }
        }
        Some(lo)
    }
}

/// Narrows `[lo, hi]` to the times where `a <= t vn <= b`; false when it becomes empty.
#[inline]
fn interval(lo: &mut f64, hi: &mut f64, a: f64, b: f64, vn: f64) -> bool {
    if vn == 0.0 {
        return a <= 0.0 && 0.0 <= b;
    }
    let (t0, t1) = if vn > 0.0 {
        (a / vn, b / vn)
    } else {
        (b / vn, a / vn)
    };
    *lo = lo.max(t0);
    *hi = hi.min(t1);
    *lo <= *hi
}

/// The first contact of a swept box with a mesh: `(time, triangle index)`. With
/// `any = true`, returns at the first triangle found to be touched (its time, not
/// necessarily the earliest).
///
/// `hint` is a triangle likely to be hit (the one this part hit at the previous roll angle,
/// 3.6 degrees away): it is tried first, which answers most yes/no queries on colliding
/// grasps without a BVH descent and bounds the search for the earliest hit. On return it
/// holds the triangle hit, if any.
pub(crate) fn first_hit(
    mesh: &TriMesh,
    sweep: &SweptBox,
    any: bool,
    hint: &Cell<Option<u32>>,
) -> Option<(f64, u32)> {
    let toi = |id: u32| {
        let tri = mesh.triangle(id);
        sweep.triangle_toi(&[tri.a, tri.b, tri.c])
    };
    let hinted = hint
        .get()
        .filter(|&id| (id as usize) < mesh.indices().len())
        .and_then(|id| Some((id, toi(id)?)));
    let axes = sweep.aabb_axes();
    let best = if let (true, Some(h)) = (any, hinted) {
        Some(h)
    } else if any {
        let mut found = None;
        mesh.bvh().traverse(|node| {
            if axes.toi_bound(node.mins(), node.maxs()).is_none() {
                return TraversalAction::Prune;
            }
            let Some(id) = node.leaf_data() else {
                return TraversalAction::Continue;
            };
            match toi(id) {
                Some(t) => {
                    found = Some((id, t));
                    TraversalAction::EarlyExit
                }
                None => TraversalAction::Continue,
            }
        });
        found
    } else {
        // Nearest-bound-first descent, pruning subtrees that cannot beat the best time so far;
        // times are in [0, 1], so 2 means "no hit". A hinted hit at time 0 cannot be beaten.
        match hinted {
            Some((_, t)) if t <= 0.0 => hinted,
            _ => mesh
                .bvh()
                .find_best(
                    hinted.map_or(2.0, |(_, t)| t),
                    |node, _| axes.toi_bound(node.mins(), node.maxs()).unwrap_or(f64::MAX),
                    |id, _| toi(id),
                )
                .or(hinted),
        }
    };
    hint.set(best.map(|(id, _)| id).or(hint.get()));
    best.map(|(id, t)| (t, id))
}

/// A point of the triangle where the box touches it at time `t` (falls back to the
/// triangle's centroid if rounding leaves them a hair apart).
pub(crate) fn contact_point(sweep: &SweptBox, t: f64, tri: &Triangle) -> Vector {
    let cuboid = Cuboid::new(Vector::new(sweep.h[0], sweep.h[1], sweep.h[2]));
    query::contact(&Pose::IDENTITY, tri, &sweep.pose_at(t), &cuboid, 1e-9)
        .ok()
        .flatten()
        .map_or((tri.a + tri.b + tri.c) / 3.0, |c| c.point1)
}

#[cfg(test)]
mod tests {
    use super::*;
    use parry3d_f64::math::Rot3;
    use parry3d_f64::query::ShapeCastOptions;
    use proptest::prelude::*;

    fn v3() -> impl Strategy<Value = Vector> {
        prop::array::uniform3(-1.0..1.0f64).prop_map(|a| Vector::new(a[0], a[1], a[2]))
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(256))]

        /// Agreement of two methods: the SAT time of impact equals parry3d's f64 shape cast.
        #[test]
        fn sat_time_of_impact_matches_parry_shape_cast(
            c in v3(), axis in v3(), h in prop::array::uniform3(0.05..0.5f64),
            v in v3(), p0 in v3(), p1 in v3(), p2 in v3(),
        ) {
            let rot = Rot3::from_scaled_axis(axis * 3.0);
            let a = [rot * Vector::X, rot * Vector::Y, rot * Vector::Z];
            let sweep = SweptBox { c: c * 2.0, a, h, v: v * 4.0 };
            let tri = Triangle::new(p0, p1, p2);
            prop_assume!(tri.normal().is_some());
            let ours = sweep.triangle_toi(&[p0, p1, p2]);
            let cuboid = Cuboid::new(Vector::new(h[0], h[1], h[2]));
            let options = ShapeCastOptions {
                max_time_of_impact: 1.0,
                target_distance: 0.0,
                stop_at_penetration: true,
                compute_impact_geometry_on_penetration: false,
            };
            let parry = query::cast_shapes(
                &Pose::IDENTITY, Vector::ZERO, &tri, &sweep.pose_at(0.0), sweep.v, &cuboid, options,
            ).unwrap().map(|hit| hit.time_of_impact);
            match (ours, parry) {
                (Some(x), Some(y)) => prop_assert!((x - y).abs() < 1e-6, "sat {x} parry {y}"),
                (None, None) => {}
                // Grazing contacts may fall either side of rounding; demand they are grazing.
                (x, y) => {
                    let t = x.or(y).unwrap();
                    let d = query::distance(&Pose::IDENTITY, &tri, &sweep.pose_at(t), &cuboid).unwrap().distance;
                    let d_end = query::distance(&Pose::IDENTITY, &tri, &sweep.pose_at(1.0), &cuboid).unwrap().distance;
                    prop_assert!(d < 1e-6 && (t > 1.0 - 1e-6 || d_end < 1e-6 || t < 1e-6),
                        "sat {x:?} parry {y:?} distance {d}");
                }
            }
        }
    }

    #[test]
    fn head_on_and_miss() {
        let sweep = SweptBox {
            c: Vector::new(0.0, 0.0, 2.0),
            a: [Vector::X, Vector::Y, Vector::Z],
            h: [0.5, 0.5, 0.5],
            v: Vector::new(0.0, 0.0, -2.0),
        };
        let tri = [
            Vector::new(-1.0, -1.0, 0.0),
            Vector::new(1.0, -1.0, 0.0),
            Vector::new(0.0, 1.0, 0.0),
        ];
        // The box's bottom (z = 1.5) reaches z = 0 after 1.5 of 2 units.
        assert_eq!(sweep.triangle_toi(&tri), Some(0.75));
        let off = tri.map(|p| p + Vector::new(3.0, 0.0, 0.0));
        assert_eq!(sweep.triangle_toi(&off), None);
        assert_eq!(
            sweep.aabb_toi_bound(Vector::new(2.0, -1.0, -1.0), Vector::new(4.0, 1.0, 1.0)),
            None
        );
        let bound = sweep.aabb_toi_bound(Vector::new(-1.0, -1.0, -0.1), Vector::new(1.0, 1.0, 0.1));
        assert!((bound.unwrap() - 0.7).abs() < 1e-12);
    }
}
