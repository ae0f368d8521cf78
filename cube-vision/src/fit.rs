//! Model fits of a cube of known size resting on the table: the top-face identification from
//! the silhouette polygon (ray/plane intersections and a 2-D rigid fit), and the refinement of
//! `(x, y, yaw)` against the sub-pixel silhouette.

#![allow(non_snake_case)]

use crate::camera::Camera;
use crate::contour::convex_hull;
use nalgebra::{Matrix4, Point2, Point3, Vector2, Vector4};

/// Offsets of the four corners of a square of half-size `h` at yaw 0, counter-clockwise in W.
const SQUARE: [(f64, f64); 4] = [(1.0, 1.0), (-1.0, 1.0), (-1.0, -1.0), (1.0, -1.0)];

/// Corner `j` (0..4) of the square of edge `s` centred at `(x, y)` with yaw, in W's xy.
pub(crate) fn square_corner(x: f64, y: f64, yaw: f64, s: f64, j: usize) -> Vector2<f64> {
    let (sn, cs) = yaw.sin_cos();
    let (a, b) = (SQUARE[j % 4].0 * 0.5 * s, SQUARE[j % 4].1 * 0.5 * s);
    Vector2::new(x + cs * a - sn * b, y + sn * a + cs * b)
}

/// The 8 corners of the cube in W: 0..4 the top face (z = table + s), 4..8 the bottom, in the
/// same order.
pub(crate) fn cube_corners_W(x: f64, y: f64, yaw: f64, s: f64, table_z: f64) -> [Point3<f64>; 8] {
    std::array::from_fn(|k| {
        let c = square_corner(x, y, yaw, s, k % 4);
        Point3::new(c.x, c.y, if k < 4 { table_z + s } else { table_z })
    })
}

/// Least-squares rigid 2-D fit of model points onto observations: returns `(yaw, t, rms)` with
/// `obs ~ R(yaw) model + t`, and the similarity scale that would fit best when scale is free.
pub(crate) fn rigid_fit_2d(
    model: &[Vector2<f64>],
    obs: &[Vector2<f64>],
) -> (f64, Vector2<f64>, f64, f64) {
    let n = model.len() as f64;
    let mc = model.iter().sum::<Vector2<f64>>() / n;
    let oc = obs.iter().sum::<Vector2<f64>>() / n;
    let (mut a, mut b, mut mm) = (0.0, 0.0, 0.0);
    for (m, o) in model.iter().zip(obs) {
        let (m, o) = (m - mc, o - oc);
        a += m.dot(&o);
        b += m.x * o.y - m.y * o.x;
        mm += m.norm_squared();
    }
    let yaw = b.atan2(a);
    let (sn, cs) = yaw.sin_cos();
    let rot = |v: &Vector2<f64>| Vector2::new(cs * v.x - sn * v.y, sn * v.x + cs * v.y);
    let t = oc - rot(&mc);
    let rms = (model
        .iter()
        .zip(obs)
        .map(|(m, o)| (rot(m) + t - o).norm_squared())
        .sum::<f64>()
        / n)
        .sqrt();
    let scale = if mm > 0.0 {
        (a * a + b * b).sqrt() / mm
    } else {
        1.0
    };
    (yaw, t, rms, scale)
}

/// Wraps a yaw into `[-pi/4, pi/4)`: the cube looks the same every quarter turn.
pub fn wrap_quarter_turn(yaw: f64) -> f64 {
    let q = std::f64::consts::FRAC_PI_2;
    (yaw + 0.5 * q).rem_euclid(q) - 0.5 * q
}

/// One labelling of the silhouette polygon's vertices with cube corners, and the pose it gives.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct Hypothesis {
    /// `(x, y, yaw)` in W (metres, radians).
    pub pose: [f64; 3],
    /// RMS distance of the back-projected vertices from the fitted corners, metres.
    pub rms_m: f64,
    /// Edge length of the best similarity fit (the consistency check), metres.
    pub edge_length_m: f64,
    /// Polygon vertex indices labelled as top-face corners.
    pub top_vertices: Vec<usize>,
}

/// Identifies the top face: every vertex of the convex silhouette polygon is either a top corner
/// (on the plane `z = table + s`) or a bottom one (on `z = table`); the top ones form one
/// contiguous run. Each labelling back-projects the vertices onto their planes and fits a square
/// of edge `s`; the labellings are returned best first. `None` when no vertex ray meets the planes.
pub(crate) fn identify_top_face(
    poly_px: &[Point2<f64>],
    cam: &Camera,
    s: f64,
    table_z: f64,
) -> Option<Vec<Hypothesis>> {
    let n = poly_px.len();
    let top: Vec<Option<Vector2<f64>>> = poly_px
        .iter()
        .map(|p| {
            cam.intersect_plane_z(*p, table_z + s)
                .ok()
                .map(|q| q.xy().coords)
        })
        .collect();
    let bottom: Vec<Option<Vector2<f64>>> = poly_px
        .iter()
        .map(|p| {
            cam.intersect_plane_z(*p, table_z)
                .ok()
                .map(|q| q.xy().coords)
        })
        .collect();
    let mut out = Vec::new();
    let unit: Vec<Vector2<f64>> = (0..4).map(|j| square_corner(0.0, 0.0, 0.0, s, j)).collect();
    for k in 1..=n.min(4) {
        for start in 0..n {
            for bottom_start in [k - 1, k] {
                for dir in [1i64, -1] {
                    if k == n && bottom_start == k {
                        continue;
                    }
                    let corner = |j: usize| ((dir * j as i64).rem_euclid(4)) as usize;
                    let mut model = Vec::with_capacity(n);
                    let mut obs = Vec::with_capacity(n);
                    let mut ok = true;
                    let mut top_vertices = Vec::new();
                    for m in 0..n {
                        let v = (start + m) % n;
                        let (p, j) = if m < k {
                            top_vertices.push(v);
                            (top[v], corner(m))
                        } else {
                            (bottom[v], corner(bottom_start + (m - k)))
                        };
                        match p {
                            Some(p) => {
                                obs.push(p);
                                model.push(unit[j]);
                            }
                            None => ok = false,
                        }
                    }
                    if !ok {
                        continue;
                    }
                    let (yaw, t, rms, scale) = rigid_fit_2d(&model, &obs);
                    out.push(Hypothesis {
                        pose: [t.x, t.y, yaw],
                        rms_m: rms,
                        edge_length_m: scale * s,
                        top_vertices,
                    });
                }
            }
        }
    }
    if out.is_empty() {
        return None;
    }
    out.sort_by(|a, b| a.rms_m.total_cmp(&b.rms_m));
    Some(out)
}

/// The silhouette fit: `(x, y, yaw)` (and optionally the edge length `s`) minimising the robust
/// sum of squared distances, in pixels, between the observed silhouette points and the outline
/// of the projected cube model.
pub(crate) struct SilhouetteFit<'a> {
    pub cam: &'a Camera,
    /// Observed boundary points in undistorted normalised camera coordinates.
    pub points_n: &'a [Vector2<f64>],
    pub table_z: f64,
    /// Pixels per normalised unit (mean focal length).
    pub f: f64,
}

/// Result of [`SilhouetteFit::run`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct FitResult {
    pub params: [f64; 4],
    /// RMS point-to-outline distance, pixels.
    pub rms_px: f64,
    /// Robust cost at the optimum.
    pub cost: f64,
}

const HUBER_PX: f64 = 1.0;

impl SilhouetteFit<'_> {
    /// Projected model corners in normalised coordinates, or `None` when any is behind the camera.
    fn corners_n(&self, p: &[f64; 4]) -> Option<[Vector2<f64>; 8]> {
        let X_CW = self.cam.X_WC().inverse();
        let c = cube_corners_W(p[0], p[1], p[2], p[3], self.table_z);
        let mut out = [Vector2::zeros(); 8];
        for (o, q) in out.iter_mut().zip(c.iter()) {
            let q_C = X_CW * q;
            if q_C.z <= 1e-6 {
                return None;
            }
            *o = Vector2::new(q_C.x / q_C.z, q_C.y / q_C.z);
        }
        Some(out)
    }

    /// Hull edges as pairs of corner indices (counter-clockwise).
    fn hull_edges(c: &[Vector2<f64>; 8]) -> Vec<(usize, usize)> {
        let pts: Vec<Point2<f64>> = c.iter().map(|v| Point2::from(*v)).collect();
        let hull = convex_hull(&pts);
        let idx: Vec<usize> = hull
            .iter()
            .map(|h| {
                pts.iter()
                    .position(|p| p == h)
                    .expect("hull points come from the input")
            })
            .collect();
        (0..idx.len())
            .map(|i| (idx[i], idx[(i + 1) % idx.len()]))
            .collect()
    }

    fn assign(&self, c: &[Vector2<f64>; 8], edges: &[(usize, usize)]) -> Vec<usize> {
        self.points_n
            .iter()
            .map(|e| {
                (0..edges.len())
                    .min_by(|&i, &j| {
                        seg_dist2(e, &c[edges[i].0], &c[edges[i].1]).total_cmp(&seg_dist2(
                            e,
                            &c[edges[j].0],
                            &c[edges[j].1],
                        ))
                    })
                    .unwrap_or(0)
            })
            .collect()
    }

    fn residuals(
        &self,
        c: &[Vector2<f64>; 8],
        edges: &[(usize, usize)],
        assign: &[usize],
        out: &mut [f64],
    ) {
        for ((r, e), &k) in out.iter_mut().zip(self.points_n).zip(assign) {
            let (a, b) = (c[edges[k].0], c[edges[k].1]);
            let d = b - a;
            let len = d.norm().max(1e-15);
            // Counter-clockwise hull: the interior is on the left, so outside is positive here.
            *r = -(d.x * (e.y - a.y) - d.y * (e.x - a.x)) / len * self.f;
        }
    }

    /// Levenberg-Marquardt from `init`; `free_size` also fits the edge length.
    pub(crate) fn run(&self, init: [f64; 4], free_size: bool, iters: usize) -> Option<FitResult> {
        let np = if free_size { 4 } else { 3 };
        let m = self.points_n.len();
        if m < 6 {
            return None;
        }
        let mut p = init;
        let mut lambda = 1e-3;
        let mut r = vec![0.0; m];
        let mut rp = vec![0.0; m];
        let mut rm = vec![0.0; m];
        let cost_of = |r: &[f64]| r.iter().map(|&v| huber(v)).sum::<f64>();
        let mut c = self.corners_n(&p)?;
        let mut edges = Self::hull_edges(&c);
        let mut assign = self.assign(&c, &edges);
        self.residuals(&c, &edges, &assign, &mut r);
        let mut cost = cost_of(&r);
        let steps = [1e-6, 1e-6, 1e-5, 1e-6];
        for _ in 0..iters {
            let mut jac = vec![[0.0f64; 4]; m];
            for k in 0..np {
                let (mut pp, mut pm) = (p, p);
                pp[k] += steps[k];
                pm[k] -= steps[k];
                let cp = self.corners_n(&pp)?;
                let cm = self.corners_n(&pm)?;
                self.residuals(&cp, &edges, &assign, &mut rp);
                self.residuals(&cm, &edges, &assign, &mut rm);
                for i in 0..m {
                    jac[i][k] = (rp[i] - rm[i]) / (2.0 * steps[k]);
                }
            }
            let mut jtj = Matrix4::<f64>::zeros();
            let mut jtr = Vector4::<f64>::zeros();
            for i in 0..m {
                let w = if r[i].abs() <= HUBER_PX {
                    1.0
                } else {
                    HUBER_PX / r[i].abs()
                };
                for a in 0..np {
                    jtr[a] += w * jac[i][a] * r[i];
                    for b in 0..np {
                        jtj[(a, b)] += w * jac[i][a] * jac[i][b];
                    }
                }
            }
            for a in np..4 {
                jtj[(a, a)] = 1.0;
            }
            let mut improved = false;
            for _ in 0..8 {
                let mut h = jtj;
                for a in 0..np {
                    h[(a, a)] *= 1.0 + lambda;
                }
                let Some(delta) = h.lu().solve(&(-jtr)) else {
                    break;
                };
                let mut q = p;
                for a in 0..np {
                    q[a] += delta[a];
                }
                if let Some(cq) = self.corners_n(&q)
                    && q[3] > 0.0
                {
                    let eq = Self::hull_edges(&cq);
                    let aq = self.assign(&cq, &eq);
                    self.residuals(&cq, &eq, &aq, &mut rp);
                    let cq_cost = cost_of(&rp);
                    if cq_cost <= cost {
                        let small = (0..np).all(|a| delta[a].abs() < 1e-7);
                        p = q;
                        c = cq;
                        edges = eq;
                        assign = aq;
                        std::mem::swap(&mut r, &mut rp);
                        cost = cq_cost;
                        lambda = (lambda * 0.3).max(1e-9);
                        improved = true;
                        if small {
                            return Some(self.finish(p, &r, cost));
                        }
                        break;
                    }
                }
                lambda *= 10.0;
            }
            if !improved {
                break;
            }
        }
        let _ = c;
        Some(self.finish(p, &r, cost))
    }

    fn finish(&self, p: [f64; 4], r: &[f64], cost: f64) -> FitResult {
        let rms_px = (r.iter().map(|v| v * v).sum::<f64>() / r.len() as f64).sqrt();
        FitResult {
            params: p,
            rms_px,
            cost,
        }
    }
}

fn huber(r: f64) -> f64 {
    let a = r.abs();
    if a <= HUBER_PX {
        0.5 * r * r
    } else {
        HUBER_PX * (a - 0.5 * HUBER_PX)
    }
}

fn seg_dist2(p: &Vector2<f64>, a: &Vector2<f64>, b: &Vector2<f64>) -> f64 {
    let d = b - a;
    let l2 = d.norm_squared();
    let t = if l2 > 0.0 {
        ((p - a).dot(&d) / l2).clamp(0.0, 1.0)
    } else {
        0.0
    };
    (a + d * t - p).norm_squared()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rigid_fit_recovers_a_known_motion() {
        let model: Vec<Vector2<f64>> = (0..4)
            .map(|j| square_corner(0.0, 0.0, 0.0, 0.05, j))
            .collect();
        let obs: Vec<Vector2<f64>> = (0..4)
            .map(|j| square_corner(0.3, -0.2, 0.4, 0.05, j))
            .collect();
        let (yaw, t, rms, scale) = rigid_fit_2d(&model, &obs);
        assert!((yaw - 0.4).abs() < 1e-12);
        assert!((t - Vector2::new(0.3, -0.2)).norm() < 1e-12);
        assert!(rms < 1e-12);
        assert!((scale - 1.0).abs() < 1e-12);
    }

    #[test]
    fn quarter_turn_wrap() {
        assert!((wrap_quarter_turn(0.1 + std::f64::consts::FRAC_PI_2) - 0.1).abs() < 1e-12);
        assert!((wrap_quarter_turn(-0.1 - std::f64::consts::PI) + 0.1).abs() < 1e-12);
        assert!(
            (wrap_quarter_turn(std::f64::consts::FRAC_PI_4) + std::f64::consts::FRAC_PI_4).abs()
                < 1e-12
        );
    }
}
