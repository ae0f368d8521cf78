//! Shared test helpers: a procedural pawn-like surface of revolution and grasp builders.
#![allow(dead_code)]

use friction_cone::{Contact, ContactModel, Surface, SurfaceError, SurfacePoint, WrenchSpace};
use grasp_metrics::ContactGrasp;
use nalgebra::{Point3, Unit, Vector3};

/// A closed surface of revolution about the z axis of O: the profile `(r, z)` polyline runs from
/// the axis (bottom) to the axis (top). Projection is exact: the closest surface point lies in
/// the query's meridian half-plane, where it is the closest point of the profile.
#[derive(Debug, Clone)]
pub struct Revolved {
    profile: Vec<[f64; 2]>,
    /// Queries farther than this (m) from the surface fail with `TooFar`.
    pub limit: f64,
}

impl Revolved {
    pub fn new(profile: Vec<[f64; 2]>) -> Self {
        Self {
            profile,
            limit: f64::INFINITY,
        }
    }

    /// A 14 cm chess pawn: base, waist, collar and head, 12 profile segments.
    pub fn pawn() -> Self {
        Self::new(vec![
            [0.0, 0.0],
            [0.030, 0.0],
            [0.030, 0.010],
            [0.024, 0.016],
            [0.014, 0.030],
            [0.010, 0.070],
            [0.020, 0.078],
            [0.020, 0.084],
            [0.009, 0.090],
            [0.018, 0.104],
            [0.020, 0.118],
            [0.012, 0.134],
            [0.0, 0.140],
        ])
    }

    /// A cylinder of radius `r` and height `h` (base at z = 0).
    pub fn cylinder(r: f64, h: f64) -> Self {
        Self::new(vec![[0.0, 0.0], [r, 0.0], [r, h], [0.0, h]])
    }

    fn segment_normal(&self, i: usize) -> [f64; 2] {
        let (a, b) = (self.profile[i], self.profile[i + 1]);
        let (dr, dz) = (b[0] - a[0], b[1] - a[1]);
        let l = dr.hypot(dz);
        [dz / l, -dr / l]
    }
}

impl Surface for Revolved {
    fn project(&self, p_OQ: &Point3<f64>) -> Result<SurfacePoint, SurfaceError> {
        if !p_OQ.iter().all(|v| v.is_finite()) {
            return Err(SurfaceError::NonFiniteQuery { p: (*p_OQ).into() });
        }
        let rq = p_OQ.x.hypot(p_OQ.y);
        let (c, s) = if rq > 0.0 {
            (p_OQ.x / rq, p_OQ.y / rq)
        } else {
            (1.0, 0.0)
        };
        let q = [rq, p_OQ.z];
        let (mut best, mut bd, mut bt) = (0, f64::INFINITY, 0.0);
        for i in 0..self.profile.len() - 1 {
            let (a, b) = (self.profile[i], self.profile[i + 1]);
            let d = [b[0] - a[0], b[1] - a[1]];
            let t = (((q[0] - a[0]) * d[0] + (q[1] - a[1]) * d[1]) / (d[0] * d[0] + d[1] * d[1]))
                .clamp(0.0, 1.0);
            let e = [a[0] + t * d[0] - q[0], a[1] + t * d[1] - q[1]];
            let dist = e[0].hypot(e[1]);
            if dist < bd {
                (best, bd, bt) = (i, dist, t);
            }
        }
        if bd > self.limit {
            return Err(SurfaceError::TooFar {
                distance: bd,
                limit: self.limit,
            });
        }
        let (a, b) = (self.profile[best], self.profile[best + 1]);
        let p = [a[0] + bt * (b[0] - a[0]), a[1] + bt * (b[1] - a[1])];
        // At a profile vertex the normal is the mean of the two segments' normals.
        let mut n = self.segment_normal(best);
        let neighbour = if bt == 0.0 && best > 0 {
            Some(best - 1)
        } else if bt == 1.0 && best + 2 < self.profile.len() {
            Some(best + 1)
        } else {
            None
        };
        if let Some(j) = neighbour {
            let m = self.segment_normal(j);
            n = [n[0] + m[0], n[1] + m[1]];
        }
        let n3 = Vector3::new(n[0] * c, n[0] * s, n[1]);
        Ok(SurfacePoint {
            p_OS: Point3::new(p[0] * c, p[0] * s, p[1]),
            n_out_O: Unit::new_normalize(n3),
        })
    }

    fn max_distance_from(&self, p_OC: &Point3<f64>) -> f64 {
        let rc = p_OC.x.hypot(p_OC.y);
        self.profile
            .iter()
            .map(|v| (v[0] + rc).hypot(v[1] - p_OC.z))
            .fold(0.0, f64::max)
    }
}

/// The antipodal grasp of a `radius` sphere along x, rho = radius.
pub fn sphere_antipodal(radius: f64, mu: f64, k: usize, gamma: f64) -> ContactGrasp {
    let contacts = [
        Contact::new(Point3::new(radius, 0.0, 0.0), -Vector3::x()).unwrap(),
        Contact::new(Point3::new(-radius, 0.0, 0.0), Vector3::x()).unwrap(),
    ];
    ContactGrasp::new(
        &contacts,
        ContactModel::new(mu, k, gamma).unwrap(),
        WrenchSpace::new(Point3::origin(), radius).unwrap(),
    )
    .unwrap()
}

/// Two contacts on a sphere of `radius` at the unit directions `d1`, `d2` (inward normals to
/// the centre), rho = radius.
pub fn sphere_grasp(
    radius: f64,
    d1: Vector3<f64>,
    d2: Vector3<f64>,
    mu: f64,
    k: usize,
    gamma: f64,
) -> ContactGrasp {
    let c = |d: Vector3<f64>| {
        let d = d.normalize();
        Contact::new(Point3::from(d * radius), -d).unwrap()
    };
    ContactGrasp::new(
        &[c(d1), c(d2)],
        ContactModel::new(mu, k, gamma).unwrap(),
        WrenchSpace::new(Point3::origin(), radius).unwrap(),
    )
    .unwrap()
}

/// The pawn grasped across its waist at height z (contacts on the revolved surface at +-x).
pub fn pawn_grasp(z: f64, mu: f64, k: usize, gamma: f64) -> (Revolved, ContactGrasp) {
    let pawn = Revolved::pawn();
    let c = |x: f64| {
        pawn.project(&Point3::new(x, 0.0, z))
            .unwrap()
            .to_contact()
            .unwrap()
    };
    let contacts = [c(0.05), c(-0.05)];
    let p_OC = Point3::new(0.0, 0.0, 0.045);
    let grasp = ContactGrasp::with_surface_rho(
        &contacts,
        ContactModel::new(mu, k, gamma).unwrap(),
        p_OC,
        &pawn,
    )
    .unwrap();
    (pawn, grasp)
}
