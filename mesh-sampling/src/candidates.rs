//! Two-finger grasp candidates: the course's random pairs and an antipodal sampler.

use std::collections::HashSet;

use friction_cone::{Contact, ContactError, SurfacePoint};
use nalgebra::{Point3, Unit, Vector3};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

use crate::error::SampleError;
use crate::mesh_surface::MeshSurface;
use crate::sampling::{SurfaceSample, surface_point};

/// A two-finger grasp candidate: two contacts in the object frame O with *outward* normals,
/// and the finger opening they need.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct CandidateGrasp {
    /// The two contacts (m, frame O; outward unit normals).
    pub contacts: [SurfacePoint; 2],
    /// Distance between the contacts (m): the gripper width at contact.
    pub width: f64,
}

impl CandidateGrasp {
    /// A candidate from two surface points; the width is their distance.
    pub fn new(a: SurfacePoint, b: SurfacePoint) -> Self {
        Self {
            width: (b.p_OS - a.p_OS).norm(),
            contacts: [a, b],
        }
    }

    /// The same contacts after the object moves by `X_AO` (points and normals re-expressed in
    /// frame A; the width is kept).
    pub fn transformed(&self, X_AO: &nalgebra::Isometry3<f64>) -> Self {
        let moved = |c: &SurfacePoint| SurfacePoint {
            p_OS: X_AO * c.p_OS,
            n_out_O: X_AO.rotation * c.n_out_O,
        };
        Self {
            contacts: [moved(&self.contacts[0]), moved(&self.contacts[1])],
            width: self.width,
        }
    }

    /// Midpoint between the contacts (m, frame O): where the gripper centre goes.
    pub fn centre(&self) -> Point3<f64> {
        nalgebra::center(&self.contacts[0].p_OS, &self.contacts[1].p_OS)
    }

    /// Unit closing axis from contact 0 to contact 1 (frame O); `None` if they coincide.
    pub fn axis(&self) -> Option<Unit<Vector3<f64>>> {
        Unit::try_new(self.contacts[1].p_OS - self.contacts[0].p_OS, 1e-12)
    }

    /// The contacts as friction-cone [`Contact`]s (inward normals).
    ///
    /// # Errors
    /// [`ContactError`] if a point is not finite.
    pub fn to_contacts(&self) -> Result<[Contact; 2], ContactError> {
        Ok([
            self.contacts[0].to_contact()?,
            self.contacts[1].to_contact()?,
        ])
    }

    /// Nguyen's two-finger test: the segment between the contacts lies strictly inside both
    /// friction cones of half-angle `atan(mu)` (each about the inward normal). With soft
    /// fingers this is force closure.
    ///
    /// # Errors
    /// [`SampleError::InvalidParameter`] when `mu` is negative or not finite.
    ///
    /// ```
    /// use friction_cone::SurfacePoint;
    /// use mesh_sampling::CandidateGrasp;
    /// use nalgebra::{Point3, Unit, Vector3};
    /// let a = SurfacePoint { p_OS: Point3::new(-0.02, 0.0, 0.0), n_out_O: -Vector3::x_axis() };
    /// let b = SurfacePoint { p_OS: Point3::new(0.02, 0.01, 0.0), n_out_O: Vector3::x_axis() };
    /// let g = CandidateGrasp::new(a, b);
    /// // The line leans atan(0.01 / 0.04) = 14 degrees off both normals.
    /// assert!(g.satisfies_line_test(0.5)?);
    /// assert!(!g.satisfies_line_test(0.2)?);
    /// # Ok::<(), mesh_sampling::SampleError>(())
    /// ```
    pub fn satisfies_line_test(&self, mu: f64) -> Result<bool, SampleError> {
        check_mu(mu)?;
        Ok(line_in_cones(&self.contacts[0], &self.contacts[1], mu))
    }
}

fn check_mu(mu: f64) -> Result<(), SampleError> {
    if mu.is_finite() && mu >= 0.0 {
        Ok(())
    } else {
        Err(SampleError::InvalidParameter {
            name: "mu",
            value: mu,
            expected: "a finite friction coefficient >= 0",
        })
    }
}

/// Strictly inside both cones: at each contact the direction to the other contact makes an
/// angle below `atan(mu)` with the inward normal (tangential part < mu * normal part).
fn line_in_cones(a: &SurfacePoint, b: &SurfacePoint, mu: f64) -> bool {
    let d = b.p_OS - a.p_OS;
    let len = d.norm();
    if len.is_nan() || len <= 0.0 {
        return false;
    }
    let u = d / len;
    // Inward normals are -n_out: at a the finger pushes along +u, at b along -u.
    let inside = |n_out: &Unit<Vector3<f64>>, dir: &Vector3<f64>| {
        let normal = -n_out.dot(dir);
        let tangential = (dir + n_out.into_inner() * normal).norm();
        normal > 0.0 && tangential < mu * normal
    };
    inside(&a.n_out_O, &u) && inside(&b.n_out_O, &-u)
}

/// Which contacts a gripper can use: finger opening bounds and clearance above the table.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct CandidateFilter {
    /// Smallest distance between the contacts (m).
    pub width_min: f64,
    /// Largest distance between the contacts (m).
    pub width_max: f64,
    /// Both contacts must be at least this far above the table (m); the course used 0.03.
    pub min_height: f64,
    /// Table height (m, z in frame O); `None` means the mesh's lowest z.
    pub table_z: Option<f64>,
}

impl CandidateFilter {
    /// Width bounds `[width_min, width_max]` (m), 0.03 m above the mesh's lowest point.
    pub fn new(width_min: f64, width_max: f64) -> Self {
        Self {
            width_min,
            width_max,
            min_height: 0.03,
            table_z: None,
        }
    }

    /// Clearance above the table (m).
    pub fn with_min_height(mut self, h: f64) -> Self {
        self.min_height = h;
        self
    }

    /// Table height (m, z in frame O) instead of the mesh's lowest z.
    pub fn with_table_z(mut self, z: f64) -> Self {
        self.table_z = Some(z);
        self
    }

    fn check(&self) -> Result<(), SampleError> {
        let bad = |name, value, expected| {
            Err(SampleError::InvalidParameter {
                name,
                value,
                expected,
            })
        };
        if !(self.width_min.is_finite() && self.width_min >= 0.0) {
            return bad("width_min", self.width_min, "finite and >= 0 (m)");
        }
        if !(self.width_max.is_finite() && self.width_max >= self.width_min && self.width_max > 0.0)
        {
            return bad(
                "width_max",
                self.width_max,
                "finite, > 0 and >= width_min (m)",
            );
        }
        if !self.min_height.is_finite() {
            return bad("min_height", self.min_height, "finite (m)");
        }
        if let Some(z) = self.table_z.filter(|z| !z.is_finite()) {
            return bad("table_z", z, "finite (m)");
        }
        Ok(())
    }

    fn floor(&self, mesh: &MeshSurface) -> f64 {
        self.table_z.unwrap_or_else(|| mesh.lowest_z()) + self.min_height
    }
}

/// Why a sampler stopped.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub enum StopReason {
    /// It produced the number of candidates asked for.
    TargetReached,
    /// It used up its draw budget first.
    BudgetExhausted,
}

/// Why draws were thrown away.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct Rejections {
    /// A contact was less than `min_height` above the table.
    pub too_low: usize,
    /// The contacts were closer than `width_min` or farther than `width_max`.
    pub width: usize,
    /// The same pair of samples was drawn before (pair sampler).
    pub repeated: usize,
    /// The inward ray met no surface within `width_max` (antipodal sampler).
    pub missed: usize,
    /// The line between the contacts left a friction cone (antipodal sampler).
    pub outside_cone: usize,
}

/// A sampler's output.
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct Candidates {
    /// The accepted candidates, in the order drawn.
    pub grasps: Vec<CandidateGrasp>,
    /// How many draws were made (pairs for the pair sampler, rays for the antipodal one).
    pub draws: usize,
    /// Why it stopped.
    pub stop: StopReason,
    /// Why the other draws were rejected.
    pub rejected: Rejections,
}

/// Settings of [`sample_pairs`], the course's random-pair sampler.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct PairSampling {
    /// Width and table-clearance filter.
    pub filter: CandidateFilter,
    /// Stop after this many candidates pass (the course: 500).
    pub target: usize,
    /// Stop after this many pair draws in any case.
    pub max_draws: usize,
}

impl PairSampling {
    /// The course's settings for these bounds: 500 candidates, at most 100,000 draws.
    pub fn course(filter: CandidateFilter) -> Self {
        Self {
            filter,
            target: 500,
            max_draws: 100_000,
        }
    }
}

/// The course's candidate pairs: random pairs of distinct samples, kept when both are at least
/// `min_height` above the table and their distance is within the width bounds, until `target`
/// pass or `max_draws` pairs were drawn (see [`Candidates::stop`]). A pair already drawn is not
/// kept twice. No friction test is applied: that is the metrics' job.
///
/// # Errors
/// [`SampleError::TooFewSamples`] for fewer than two samples,
/// [`SampleError::InvalidParameter`] for a bad filter.
///
/// ```
/// use mesh_sampling::{sample_pairs, sample_vertices, shapes, CandidateFilter, MeshSurface, PairSampling, RepairOptions, StopReason};
/// let pawn = MeshSurface::from_raw(shapes::pawn(0.15, 32)?, &RepairOptions::default())?;
/// let samples = sample_vertices(&pawn, 300, 1)?;
/// let out = sample_pairs(&pawn, &samples, &PairSampling::course(CandidateFilter::new(0.01, 0.04)), 2)?;
/// assert_eq!(out.stop, StopReason::TargetReached);
/// assert_eq!(out.grasps.len(), 500);
/// assert!(out.grasps.iter().all(|g| (0.01..=0.04).contains(&g.width)));
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
pub fn sample_pairs(
    mesh: &MeshSurface,
    samples: &[SurfaceSample],
    settings: &PairSampling,
    seed: u64,
) -> Result<Candidates, SampleError> {
    settings.filter.check()?;
    if samples.len() < 2 {
        return Err(SampleError::TooFewSamples { got: samples.len() });
    }
    let floor = settings.filter.floor(mesh);
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut seen: HashSet<(usize, usize)> = HashSet::new();
    let mut out = Candidates {
        grasps: Vec::with_capacity(settings.target.min(settings.max_draws)),
        draws: 0,
        stop: StopReason::TargetReached,
        rejected: Rejections::default(),
    };
    let n = samples.len();
    while out.grasps.len() < settings.target {
        if out.draws == settings.max_draws {
            out.stop = StopReason::BudgetExhausted;
            break;
        }
        out.draws += 1;
        let i = rng.random_range(0..n);
        // A second index uniform over the others.
        let mut j = rng.random_range(0..n - 1);
        if j >= i {
            j += 1;
        }
        let (a, b) = (&samples[i], &samples[j]);
        if a.p_OS.z < floor || b.p_OS.z < floor {
            out.rejected.too_low += 1;
            continue;
        }
        let w = (b.p_OS - a.p_OS).norm();
        if w < settings.filter.width_min || w > settings.filter.width_max {
            out.rejected.width += 1;
            continue;
        }
        if !seen.insert((i.min(j), i.max(j))) {
            out.rejected.repeated += 1;
            continue;
        }
        out.grasps
            .push(CandidateGrasp::new(a.surface_point(), b.surface_point()));
    }
    Ok(out)
}

/// Which surface crossing along the inward ray is the opposite contact.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub enum OppositeContact {
    /// The first surface the ray meets (the classic antipodal sampler). On thin-walled
    /// objects this is the inside of the same wall.
    #[default]
    FirstHit,
    /// The last crossing within `width_max`, which must be an exit: where a finger closing
    /// from outside along the line touches. Finds grasps across cavities and gaps.
    LastExit,
}

/// Settings of [`sample_antipodal`].
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct AntipodalSampling {
    /// Width and table-clearance filter.
    pub filter: CandidateFilter,
    /// Friction coefficient of the cones (>= 0).
    pub mu: f64,
    /// Stop after this many candidates pass.
    pub target: usize,
    /// Stop after this many rays in any case.
    pub max_draws: usize,
    /// Which crossing of the ray is the opposite contact.
    pub opposite: OppositeContact,
}

impl AntipodalSampling {
    /// `target` candidates for friction `mu` with at most `100 * target` rays.
    pub fn new(filter: CandidateFilter, mu: f64, target: usize) -> Self {
        Self {
            filter,
            mu,
            target,
            max_draws: target.saturating_mul(100),
            opposite: OppositeContact::FirstHit,
        }
    }

    /// The same settings with another choice of opposite contact.
    pub fn with_opposite(mut self, opposite: OppositeContact) -> Self {
        self.opposite = opposite;
        self
    }
}

/// Antipodal candidates. Each draw picks an area-uniform surface point, casts a ray into the
/// object along its inward normal perturbed uniformly (over solid angle) within the friction
/// cone of half-angle `atan(mu)`, and takes the first surface point the ray meets (or, with
/// [`OppositeContact::LastExit`], the last exit within `width_max`) as the opposite contact,
/// with that triangle's outward normal. A pair is kept when it passes the
/// filter and the segment between the contacts lies strictly inside both friction cones, so
/// every candidate passes [`CandidateGrasp::satisfies_line_test`] for `mu`.
///
/// # Errors
/// [`SampleError::InvalidParameter`] for a bad filter or `mu`.
///
/// ```
/// use mesh_sampling::{sample_antipodal, shapes, AntipodalSampling, CandidateFilter, MeshSurface, RepairOptions};
/// use nalgebra::Vector3;
/// let bar = MeshSurface::from_raw(shapes::cuboid(Vector3::new(0.03, 0.03, 0.2))?, &RepairOptions::default())?;
/// let filter = CandidateFilter::new(0.01, 0.05).with_min_height(0.0);
/// let out = sample_antipodal(&bar, &AntipodalSampling::new(filter, 0.5, 50), 3)?;
/// assert_eq!(out.grasps.len(), 50);
/// assert!(out.grasps.iter().all(|g| g.satisfies_line_test(0.5).unwrap()));
/// // Across the 3 cm bar, never along its 20 cm length.
/// assert!(out.grasps.iter().all(|g| g.width < 0.05));
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
pub fn sample_antipodal(
    mesh: &MeshSurface,
    settings: &AntipodalSampling,
    seed: u64,
) -> Result<Candidates, SampleError> {
    settings.filter.check()?;
    check_mu(settings.mu)?;
    let floor = settings.filter.floor(mesh);
    let cos_half = 1.0 / (1.0 + settings.mu * settings.mu).sqrt();
    // Start the ray just inside the surface so it does not hit its own triangle.
    let eps = 1e-7 * mesh.diagonal();
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut out = Candidates {
        grasps: Vec::with_capacity(settings.target.min(settings.max_draws)),
        draws: 0,
        stop: StopReason::TargetReached,
        rejected: Rejections::default(),
    };
    while out.grasps.len() < settings.target {
        if out.draws == settings.max_draws {
            out.stop = StopReason::BudgetExhausted;
            break;
        }
        out.draws += 1;
        let a = surface_point(mesh, &mut rng);
        let dir = cone_direction(&-a.n_out_O, cos_half, &mut rng);
        if a.p_OS.z < floor {
            out.rejected.too_low += 1;
            continue;
        }
        let origin = a.p_OS + dir * eps;
        let hit = match settings.opposite {
            OppositeContact::FirstHit => {
                mesh.cast_unit_ray(&origin, &dir, settings.filter.width_max)
            }
            OppositeContact::LastExit => {
                last_exit(mesh, &origin, &dir, settings.filter.width_max, eps)
            }
        };
        let Some(hit) = hit else {
            out.rejected.missed += 1;
            continue;
        };
        let b = SurfacePoint {
            p_OS: hit.p_OH,
            n_out_O: hit.n_out_O,
        };
        let w = (b.p_OS - a.p_OS).norm();
        if w < settings.filter.width_min || w > settings.filter.width_max {
            out.rejected.width += 1;
            continue;
        }
        if b.p_OS.z < floor {
            out.rejected.too_low += 1;
            continue;
        }
        let a = a.surface_point();
        if !line_in_cones(&a, &b, settings.mu) {
            out.rejected.outside_cone += 1;
            continue;
        }
        out.grasps.push(CandidateGrasp::new(a, b));
    }
    Ok(out)
}

/// The last surface crossing within `max` of `origin` along `dir`, if it leaves the object.
fn last_exit(
    mesh: &MeshSurface,
    origin: &Point3<f64>,
    dir: &Vector3<f64>,
    max: f64,
    eps: f64,
) -> Option<crate::mesh_surface::RayHit> {
    let mut from = *origin;
    let mut travelled = 0.0;
    let mut last = None;
    // Bounded: each step advances past a triangle.
    for _ in 0..10_000 {
        let Some(mut hit) = mesh.cast_unit_ray(&from, dir, max - travelled) else {
            break;
        };
        travelled += hit.distance + eps;
        hit.distance = (hit.p_OH - origin).norm();
        from = hit.p_OH + dir * eps;
        last = Some(hit);
        if travelled >= max {
            break;
        }
    }
    last.filter(|h| !h.entering)
}

/// A unit direction uniform over the solid angle of the cone `angle(axis, d) <= acos(cos_half)`:
/// `cos(theta)` uniform on `[cos_half, 1]`, azimuth uniform.
fn cone_direction(axis: &Unit<Vector3<f64>>, cos_half: f64, rng: &mut ChaCha8Rng) -> Vector3<f64> {
    let cos_t = 1.0 - rng.random::<f64>() * (1.0 - cos_half);
    let sin_t = (1.0 - cos_t * cos_t).max(0.0).sqrt();
    let phi = rng.random::<f64>() * std::f64::consts::TAU;
    let helper = if axis.x.abs() < 0.9 {
        Vector3::x()
    } else {
        Vector3::y()
    };
    let t1 = axis.cross(&helper).normalize();
    let t2 = axis.cross(&t1);
    axis.into_inner() * cos_t + (t1 * phi.cos() + t2 * phi.sin()) * sin_t
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn cone_directions_are_uniform_over_solid_angle() {
        let axis = Unit::new_normalize(Vector3::new(0.3, -0.2, 0.9));
        let cos_half = (0.5f64).atan().cos();
        let mut rng = ChaCha8Rng::seed_from_u64(9);
        let n = 20_000;
        let mut inner = 0;
        for _ in 0..n {
            let d = cone_direction(&axis, cos_half, &mut rng);
            assert!((d.norm() - 1.0).abs() < 1e-12);
            let c = d.dot(&axis);
            assert!(c >= cos_half - 1e-12);
            // Half the solid angle lies within cos > (1 + cos_half) / 2.
            if c > (1.0 + cos_half) / 2.0 {
                inner += 1;
            }
        }
        let frac = f64::from(inner) / f64::from(n);
        assert!((frac - 0.5).abs() < 0.015, "{frac}");
    }

    #[test]
    fn line_test_is_strict_at_the_cone_edge() {
        let a = SurfacePoint {
            p_OS: Point3::new(0.0, 0.0, 0.0),
            n_out_O: -Vector3::x_axis(),
        };
        // Exactly atan(0.5) off the normal at a; b's normal points along the line.
        let b = SurfacePoint {
            p_OS: Point3::new(0.04, 0.02, 0.0),
            n_out_O: Unit::new_normalize(Vector3::new(0.04, 0.02, 0.0)),
        };
        assert!(!line_in_cones(&a, &b, 0.5));
        assert!(line_in_cones(&a, &b, 0.5001));
        let same = CandidateGrasp::new(a, a);
        assert_eq!(same.satisfies_line_test(1.0), Ok(false));
        assert!(same.satisfies_line_test(-0.1).is_err());
        assert!(same.axis().is_none());
    }
}
