//! How an object comes to rest on a horizontal table: quasi-static toppling from a starting
//! orientation until the centre of mass lies over the support polygon.
//!
//! The object is put down with `down_O` pointing at the table. While the centre of mass C is not
//! over the support polygon (the convex hull of the vertices touching the table), the object
//! pivots about the polygon's point nearest to C's projection (a corner or an edge), turning
//! until one more vertex touches; each turn lowers C, so the walk ends. This is the slow-motion
//! limit of dropping the object from rest: it ignores the momentum that can carry a fast tip
//! over a narrow face, and it decides only which face, not where on the table or at what yaw.

use nalgebra::{Point3, Unit, UnitQuaternion, Vector2, Vector3};

use crate::basis::basis;
use crate::error::QueryError;
use crate::mesh_surface::MeshSurface;

/// Where an object settles, as an orientation of its frame O on the table.
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct RestingPose {
    /// Orientation of O in the table frame T (z up, out of the table): the smallest rotation that
    /// turns the resting down direction `down_O` onto T's -z, so an object already at rest keeps
    /// the identity, and yaw about T's z is not decided.
    pub R_TO: UnitQuaternion<f64>,
    /// The direction into the table at rest (unit, frame O).
    pub down_O: Unit<Vector3<f64>>,
    /// The mesh vertices on the table: the corners of the support polygon, in order around it.
    pub support: Vec<u32>,
    /// Distance (m) from the centre of mass's projection on the table to the nearest edge of the
    /// support polygon: how far the object can be pushed sideways before it tips (> 0).
    pub margin: f64,
    /// Height of the centre of mass above the table (m).
    pub height: f64,
    /// Pivots taken from the starting orientation (0 when the object was already at rest).
    pub pivots: usize,
}

/// At most this many pivots: C drops at each, and a mesh has far fewer support faces.
const MAX_PIVOTS: usize = 10_000;

/// Tolerances, relative to the bounding-box diagonal: vertices this close to the table plane touch
/// it, and a centre this far inside the support polygon is over it.
const REL_TOL: f64 = 1e-7;

/// Turns smaller than this (rad) are rounding, not a vertex ahead of the pivot.
const MIN_TURN: f64 = 1e-12;

impl MeshSurface {
    /// The pose the object comes to rest in when put down on a horizontal table with `down_O`
    /// (frame O) pointing into the table and its centre of mass at `p_OC` (m, frame O; usually
    /// [`MassProperties::p_OC`](crate::MassProperties)), by quasi-static toppling (see the
    /// module docs of `rest`). `down_O = -z` asks how the mesh, placed as it is modelled,
    /// settles.
    ///
    /// ```
    /// use mesh_sampling::{MeshSurface, RepairOptions, shapes};
    /// use nalgebra::{Point3, Vector3};
    /// // A 2 x 2 x 10 cm bar (centre of mass at its centre) put down tilted about y: the
    /// // balance angle is atan(1 / 5) = 11.3 degrees.
    /// let bar = MeshSurface::from_raw(
    ///     shapes::cuboid(Vector3::new(0.02, 0.02, 0.10)).unwrap(),
    ///     &RepairOptions::default(),
    /// )
    /// .unwrap();
    /// let tilted = |deg: f64| {
    ///     let a = deg.to_radians();
    ///     Vector3::new(a.sin(), 0.0, -a.cos())
    /// };
    /// // At 5 degrees it rocks back onto its end ...
    /// let upright = bar.resting_pose(&Point3::origin(), &tilted(5.0)).unwrap();
    /// assert!((upright.down_O.z + 1.0).abs() < 1e-9);
    /// assert!((upright.height - 0.05).abs() < 1e-9 && (upright.margin - 0.01).abs() < 1e-9);
    /// // ... at 30 degrees it falls onto its side x = +1 cm.
    /// let fallen = bar.resting_pose(&Point3::origin(), &tilted(30.0)).unwrap();
    /// assert!((fallen.down_O.x - 1.0).abs() < 1e-9);
    /// assert!((fallen.height - 0.01).abs() < 1e-9 && fallen.pivots == 1);
    /// // The orientation on the table turns the resting down direction onto the table's -z.
    /// assert!((fallen.R_TO * fallen.down_O.into_inner() + Vector3::z()).norm() < 1e-9);
    /// ```
    ///
    /// # Errors
    /// [`QueryError::NonFinitePoint`] for a centre with a NaN or infinite coordinate,
    /// [`QueryError::InvalidDirection`] for a zero or non-finite `down_O`,
    /// [`QueryError::NoRestingPose`] when the centre lies outside the vertices' hull (no support
    /// polygon can hold it) or the walk does not end.
    pub fn resting_pose(
        &self,
        p_OC: &Point3<f64>,
        down_O: &Vector3<f64>,
    ) -> Result<RestingPose, QueryError> {
        if !p_OC.coords.iter().all(|v| v.is_finite()) {
            return Err(QueryError::NonFinitePoint {
                p: [p_OC.x, p_OC.y, p_OC.z],
            });
        }
        let Some(mut d) =
            Unit::try_new(*down_O, 1e-300).filter(|d| d.iter().all(|v| v.is_finite()))
        else {
            return Err(QueryError::InvalidDirection {
                d: [down_O.x, down_O.y, down_O.z],
            });
        };
        let tol = REL_TOL * self.diagonal().max(f64::MIN_POSITIVE);
        let vertices = self.vertices();
        let mut support: Vec<u32> = Vec::new();
        let mut plane: Vec<Vector2<f64>> = Vec::new();
        for pivots in 0..=MAX_PIVOTS {
            let (e1, e2) = basis(&d);
            // The table plane touches the vertices lowest along d (largest d . p).
            let h = vertices
                .iter()
                .map(|p| d.dot(&p.coords))
                .fold(f64::NEG_INFINITY, f64::max);
            // Inside the vertices' hull, the centre is above every plane that supports it.
            let height = h - d.dot(&p_OC.coords);
            if height <= tol {
                return Err(outside_hull(p_OC));
            }
            support.clear();
            plane.clear();
            for (i, p) in vertices.iter().enumerate() {
                if d.dot(&p.coords) >= h - tol {
                    support.push(i as u32);
                    plane.push(Vector2::new(e1.dot(&p.coords), e2.dot(&p.coords)));
                }
            }
            let c = Vector2::new(e1.dot(&p_OC.coords), e2.dot(&p_OC.coords));
            let corners = hull_2d(&plane);
            let pivot = match nearest_on_polygon(&corners, &plane, &c, tol) {
                Nearest::Inside(margin) => {
                    let support = corners.iter().map(|&k| support[k]).collect();
                    let R_TO =
                        UnitQuaternion::rotation_between(&d, &-Vector3::z()).unwrap_or_else(|| {
                            UnitQuaternion::from_axis_angle(&e1, std::f64::consts::PI)
                        });
                    return Ok(RestingPose {
                        R_TO,
                        down_O: d,
                        support,
                        margin,
                        height,
                        pivots,
                    });
                }
                Nearest::Boundary { point, edge } => (point, edge),
            };
            // Lift from 2-D back to O: a point of the table plane, and the direction the centre
            // falls towards (away from the pivot, along the table; across the edge for an edge).
            let (q, edge) = pivot;
            let p_OQ = e1.into_inner() * q.x + e2.into_inner() * q.y + d.into_inner() * h;
            let mut fall = c - q;
            if let Some(t) = edge {
                fall -= t * t.dot(&fall);
            }
            let fall = if fall.norm() > tol {
                fall.normalize()
            } else {
                // The centre is right over the pivot (an unstable balance): fall outwards.
                outward(&corners, &plane, &q, edge)
            };
            let u = e1.into_inner() * fall.x + e2.into_inner() * fall.y;
            // Turn d towards u until another vertex reaches the table: the vertex w = p - q meets
            // the plane when cos(t) (d . w) + sin(t) (u . w) = 0.
            // Vertices on the pivot itself (a = b = 0) never leave it; the turn is below pi
            // because C, inside the vertices' hull, would otherwise have risen.
            let mut best: Option<f64> = None;
            for p in vertices {
                let w = p.coords - p_OQ;
                let (a, b) = (d.dot(&w), u.dot(&w));
                if a.hypot(b) <= tol {
                    continue;
                }
                let t = (-a).max(0.0).atan2(b);
                if t > MIN_TURN && best.is_none_or(|bt| t < bt) {
                    best = Some(t);
                }
            }
            let Some(t) = best else {
                return Err(outside_hull(p_OC));
            };
            d = Unit::new_normalize(d.into_inner() * t.cos() + u * t.sin());
        }
        Err(QueryError::NoRestingPose {
            reason: format!("still toppling after {MAX_PIVOTS} pivots"),
        })
    }
}

fn outside_hull(p_OC: &Point3<f64>) -> QueryError {
    QueryError::NoRestingPose {
        reason: format!(
            "the centre of mass {:?} (m, frame O) is not inside the hull of the mesh's vertices",
            [p_OC.x, p_OC.y, p_OC.z]
        ),
    }
}

/// Indices into `pts` of their convex hull's corners, counter-clockwise (Andrew's monotone
/// chain); one or two indices when the points are a point or collinear.
fn hull_2d(pts: &[Vector2<f64>]) -> Vec<usize> {
    let mut order: Vec<usize> = (0..pts.len()).collect();
    order.sort_by(|&a, &b| {
        (pts[a].x, pts[a].y)
            .partial_cmp(&(pts[b].x, pts[b].y))
            .unwrap_or(std::cmp::Ordering::Equal)
    });
    order.dedup_by(|a, b| pts[*a] == pts[*b]);
    if order.len() <= 2 {
        return order;
    }
    let cross = |o: usize, a: usize, b: usize| {
        let (oa, ob) = (pts[a] - pts[o], pts[b] - pts[o]);
        oa.x * ob.y - oa.y * ob.x
    };
    let mut hull: Vec<usize> = Vec::with_capacity(2 * order.len());
    for pass in 0..2 {
        let start = hull.len();
        let it: Box<dyn Iterator<Item = &usize>> = if pass == 0 {
            Box::new(order.iter())
        } else {
            Box::new(order.iter().rev())
        };
        for &i in it {
            while hull.len() >= start + 2
                && cross(hull[hull.len() - 2], hull[hull.len() - 1], i) <= 0.0
            {
                hull.pop();
            }
            hull.push(i);
        }
        hull.pop();
    }
    if hull.len() < 3 {
        // Collinear: the two extremes.
        return vec![order[0], order[order.len() - 1]];
    }
    hull
}

/// Where the centre's projection is relative to the support polygon.
enum Nearest {
    /// Over the polygon, this far (m) inside its nearest edge.
    Inside(f64),
    /// Not over it (or on its boundary): the nearest boundary point, and the unit direction of
    /// the edge when that point is inside an edge (a pivot about the edge, not a corner).
    Boundary {
        point: Vector2<f64>,
        edge: Option<Vector2<f64>>,
    },
}

fn nearest_on_polygon(
    corners: &[usize],
    pts: &[Vector2<f64>],
    c: &Vector2<f64>,
    tol: f64,
) -> Nearest {
    let n = corners.len();
    if n == 1 {
        return Nearest::Boundary {
            point: pts[corners[0]],
            edge: None,
        };
    }
    // Edges of the polygon (one edge, walked both ways, for a segment).
    let edges = if n == 2 { 1 } else { n };
    let mut inside = n >= 3;
    let mut margin = f64::INFINITY;
    let mut best = (f64::INFINITY, pts[corners[0]], None);
    for k in 0..edges {
        let (a, b) = (pts[corners[k]], pts[corners[(k + 1) % n]]);
        let ab = b - a;
        let len = ab.norm();
        let t_hat = ab / len;
        // Signed distance of c to the left of a -> b: inside a counter-clockwise polygon.
        let left = t_hat.x * (c.y - a.y) - t_hat.y * (c.x - a.x);
        if left <= tol {
            inside = false;
        }
        margin = margin.min(left);
        let s = t_hat.dot(&(c - a));
        let (point, edge) = if s <= tol {
            (a, None)
        } else if s >= len - tol {
            (b, None)
        } else {
            (a + t_hat * s, Some(t_hat))
        };
        let dist = (c - point).norm();
        if dist < best.0 {
            best = (dist, point, edge);
        }
    }
    if inside {
        Nearest::Inside(margin)
    } else {
        Nearest::Boundary {
            point: best.1,
            edge: best.2,
        }
    }
}

/// The direction an object balanced exactly over the pivot `q` falls: away from the polygon
/// (perpendicular to the edge for an edge pivot), or along the first axis for a lone point.
fn outward(
    corners: &[usize],
    pts: &[Vector2<f64>],
    q: &Vector2<f64>,
    edge: Option<Vector2<f64>>,
) -> Vector2<f64> {
    let centre = corners.iter().map(|&k| pts[k]).sum::<Vector2<f64>>() / corners.len() as f64;
    let away = match edge {
        Some(t) => {
            let n = Vector2::new(t.y, -t.x);
            if n.dot(&(q - centre)) >= 0.0 { n } else { -n }
        }
        None => q - centre,
    };
    if away.norm() > 0.0 {
        away.normalize()
    } else if let Some(t) = edge {
        Vector2::new(t.y, -t.x)
    } else {
        Vector2::x()
    }
}
