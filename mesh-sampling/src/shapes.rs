//! Procedural closed test meshes in metres, counter-clockwise seen from outside, so this crate
//! and later ones test without fixture files.
//!
//! All shapes are welded (shared vertices) and closed; `RawMesh::unwelded` and
//! `RawMesh::flipped` turn them into the kind of input repair must fix.
//!
//! ```
//! use mesh_sampling::{shapes, MeshSurface, RepairOptions};
//! let pawn = MeshSurface::from_raw(shapes::pawn(0.15, 48)?, &RepairOptions::default())?;
//! assert!(pawn.is_closed());
//! assert!((pawn.lowest_z() - 0.0).abs() < 1e-12); // stands on z = 0
//! assert!((pawn.report().bounding_box.max.z - 0.15).abs() < 1e-12);
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

use std::collections::HashMap;
use std::f64::consts::TAU;

use nalgebra::{Point3, Vector3};

use crate::error::ShapeError;
use crate::raw::RawMesh;

fn positive(name: &'static str, v: f64) -> Result<(), ShapeError> {
    if v.is_finite() && v > 0.0 {
        Ok(())
    } else {
        Err(ShapeError::InvalidParameter {
            name,
            value: v,
            expected: "positive and finite (m)",
        })
    }
}

fn segments(name: &'static str, n: usize, max: usize) -> Result<(), ShapeError> {
    if (3..=max).contains(&n) {
        Ok(())
    } else {
        Err(ShapeError::InvalidParameter {
            name,
            value: n as f64,
            expected: "a segment count in [3, 4096]",
        })
    }
}

const MAX_SEGMENTS: usize = 4096;

/// A box with side lengths `size` (m) centred at the origin, axes along O's: 8 vertices,
/// 12 triangles.
///
/// # Errors
/// [`ShapeError::InvalidParameter`] unless every side is positive and finite.
pub fn cuboid(size: Vector3<f64>) -> Result<RawMesh, ShapeError> {
    positive("size.x", size.x)?;
    positive("size.y", size.y)?;
    positive("size.z", size.z)?;
    let h = size / 2.0;
    // Vertex i has coordinate bits (x, y, z) = (i & 1, i & 2, i & 4).
    let positions = (0..8)
        .map(|i| {
            Point3::new(
                if i & 1 == 0 { -h.x } else { h.x },
                if i & 2 == 0 { -h.y } else { h.y },
                if i & 4 == 0 { -h.z } else { h.z },
            )
        })
        .collect();
    let quads = [
        [0, 4, 6, 2], // -x
        [1, 3, 7, 5], // +x
        [0, 1, 5, 4], // -y
        [2, 6, 7, 3], // +y
        [0, 2, 3, 1], // -z
        [4, 5, 7, 6], // +z
    ];
    let triangles = quads
        .iter()
        .flat_map(|q| [[q[0], q[1], q[2]], [q[0], q[2], q[3]]])
        .collect();
    Ok(RawMesh::new(positions, triangles))
}

/// A cylinder of `radius` and `height` (m) about the z axis, centred at the origin, its circle
/// a regular `segments`-gon (3..=4096): volume `segments / 2 * sin(2 pi / segments) * r^2 h`.
///
/// # Errors
/// [`ShapeError::InvalidParameter`] for a non-positive size or a bad segment count.
pub fn cylinder(radius: f64, height: f64, segments_around: usize) -> Result<RawMesh, ShapeError> {
    positive("radius", radius)?;
    positive("height", height)?;
    revolve(
        &[
            [0.0, -height / 2.0],
            [radius, -height / 2.0],
            [radius, height / 2.0],
            [0.0, height / 2.0],
        ],
        segments_around,
    )
}

/// A sphere of `radius` (m) at the origin: an icosahedron subdivided `subdivisions` times
/// (0..=7) with vertices pushed onto the sphere: `20 * 4^s` triangles, `10 * 4^s + 2` vertices.
///
/// # Errors
/// [`ShapeError::InvalidParameter`] for a non-positive radius or more than 7 subdivisions.
pub fn icosphere(radius: f64, subdivisions: u32) -> Result<RawMesh, ShapeError> {
    positive("radius", radius)?;
    if subdivisions > 7 {
        return Err(ShapeError::InvalidParameter {
            name: "subdivisions",
            value: f64::from(subdivisions),
            expected: "at most 7 (327,680 triangles)",
        });
    }
    let t = (1.0 + 5f64.sqrt()) / 2.0;
    let mut positions: Vec<Point3<f64>> = [
        [-1.0, t, 0.0],
        [1.0, t, 0.0],
        [-1.0, -t, 0.0],
        [1.0, -t, 0.0],
        [0.0, -1.0, t],
        [0.0, 1.0, t],
        [0.0, -1.0, -t],
        [0.0, 1.0, -t],
        [t, 0.0, -1.0],
        [t, 0.0, 1.0],
        [-t, 0.0, -1.0],
        [-t, 0.0, 1.0],
    ]
    .iter()
    .map(|c| Point3::from(Vector3::from(*c).normalize()))
    .collect();
    let mut triangles: Vec<[u32; 3]> = vec![
        [0, 11, 5],
        [0, 5, 1],
        [0, 1, 7],
        [0, 7, 10],
        [0, 10, 11],
        [1, 5, 9],
        [5, 11, 4],
        [11, 10, 2],
        [10, 7, 6],
        [7, 1, 8],
        [3, 9, 4],
        [3, 4, 2],
        [3, 2, 6],
        [3, 6, 8],
        [3, 8, 9],
        [4, 9, 5],
        [2, 4, 11],
        [6, 2, 10],
        [8, 6, 7],
        [9, 8, 1],
    ];
    for _ in 0..subdivisions {
        let mut midpoint: HashMap<(u32, u32), u32> = HashMap::new();
        let mut mid = |a: u32, b: u32, positions: &mut Vec<Point3<f64>>| -> u32 {
            *midpoint.entry((a.min(b), a.max(b))).or_insert_with(|| {
                let m = (positions[a as usize].coords + positions[b as usize].coords).normalize();
                positions.push(Point3::from(m));
                (positions.len() - 1) as u32
            })
        };
        let mut next = Vec::with_capacity(triangles.len() * 4);
        for [a, b, c] in triangles {
            let ab = mid(a, b, &mut positions);
            let bc = mid(b, c, &mut positions);
            let ca = mid(c, a, &mut positions);
            next.extend([[a, ab, ca], [b, bc, ab], [c, ca, bc], [ab, bc, ca]]);
        }
        triangles = next;
    }
    for p in &mut positions {
        p.coords *= radius;
    }
    Ok(RawMesh::new(positions, triangles))
}

/// A torus about the z axis through the origin: tube centre radius `major`, tube radius
/// `minor < major` (m), `major_segments` around z and `minor_segments` around the tube
/// (3..=4096 each).
///
/// # Errors
/// [`ShapeError::InvalidParameter`] for non-positive radii, `minor >= major` or bad counts.
pub fn torus(
    major: f64,
    minor: f64,
    major_segments: usize,
    minor_segments: usize,
) -> Result<RawMesh, ShapeError> {
    positive("major", major)?;
    positive("minor", minor)?;
    if minor >= major {
        return Err(ShapeError::InvalidParameter {
            name: "minor",
            value: minor,
            expected: "smaller than the major radius (a torus without a hole self-intersects)",
        });
    }
    segments("major_segments", major_segments, MAX_SEGMENTS)?;
    segments("minor_segments", minor_segments, MAX_SEGMENTS)?;
    let (n, m) = (major_segments, minor_segments);
    let mut positions = Vec::with_capacity(n * m);
    for i in 0..n {
        let theta = TAU * i as f64 / n as f64;
        for j in 0..m {
            let phi = TAU * j as f64 / m as f64;
            let r = major + minor * phi.cos();
            positions.push(Point3::new(
                r * theta.cos(),
                r * theta.sin(),
                minor * phi.sin(),
            ));
        }
    }
    let id = |i: usize, j: usize| ((i % n) * m + (j % m)) as u32;
    let mut triangles = Vec::with_capacity(2 * n * m);
    for i in 0..n {
        for j in 0..m {
            let (a, b, c, d) = (id(i, j), id(i + 1, j), id(i + 1, j + 1), id(i, j + 1));
            triangles.push([a, b, c]);
            triangles.push([a, c, d]);
        }
    }
    Ok(RawMesh::new(positions, triangles))
}

/// A closed surface of revolution about the z axis. `profile` is a list of `[r, z]` (m) from
/// the bottom pole to the top pole: the first and last points have `r = 0`, the others
/// `r > 0`. Each ring is a regular `segments_around`-gon (3..=4096), so the volume is exactly
/// `segments / 2 * sin(2 pi / segments) * sum over profile segments of dz (r1^2 + r1 r2 + r2^2) / 3`.
///
/// # Errors
/// [`ShapeError::InvalidParameter`] for fewer than 3 points, non-finite values, poles off the
/// axis, interior points on or across it, or a bad segment count.
pub fn revolve(profile: &[[f64; 2]], segments_around: usize) -> Result<RawMesh, ShapeError> {
    segments("segments_around", segments_around, MAX_SEGMENTS)?;
    if profile.len() < 3 {
        return Err(ShapeError::InvalidParameter {
            name: "profile.len()",
            value: profile.len() as f64,
            expected: "at least 3 points (pole, ring, pole)",
        });
    }
    if let Some(bad) = profile.iter().flatten().find(|v| !v.is_finite()) {
        return Err(ShapeError::InvalidParameter {
            name: "profile",
            value: *bad,
            expected: "finite coordinates (m)",
        });
    }
    let last = profile.len() - 1;
    for (k, &[r, _]) in profile.iter().enumerate() {
        let pole = k == 0 || k == last;
        if pole && r != 0.0 {
            return Err(ShapeError::InvalidParameter {
                name: "profile pole radius",
                value: r,
                expected: "0: the profile starts and ends on the axis",
            });
        }
        if !pole && r <= 0.0 {
            return Err(ShapeError::InvalidParameter {
                name: "profile radius",
                value: r,
                expected: "> 0 between the poles",
            });
        }
    }
    let n = segments_around;
    let rings = &profile[1..last];
    let mut positions = Vec::with_capacity(rings.len() * n + 2);
    positions.push(Point3::new(0.0, 0.0, profile[0][1]));
    for &[r, z] in rings {
        for i in 0..n {
            let theta = TAU * i as f64 / n as f64;
            positions.push(Point3::new(r * theta.cos(), r * theta.sin(), z));
        }
    }
    let top = positions.len() as u32;
    positions.push(Point3::new(0.0, 0.0, profile[last][1]));
    let ring = |k: usize, i: usize| (1 + k * n + i % n) as u32;
    let mut triangles = Vec::with_capacity(2 * n * rings.len());
    for i in 0..n {
        triangles.push([0, ring(0, i + 1), ring(0, i)]);
    }
    for k in 0..rings.len() - 1 {
        for i in 0..n {
            let (a, b, c, d) = (
                ring(k, i),
                ring(k, i + 1),
                ring(k + 1, i + 1),
                ring(k + 1, i),
            );
            triangles.push([a, b, c]);
            triangles.push([a, c, d]);
        }
    }
    let k = rings.len() - 1;
    for i in 0..n {
        triangles.push([top, ring(k, i), ring(k, i + 1)]);
    }
    Ok(RawMesh::new(positions, triangles))
}

/// The `[r, z]` profile of [`pawn`] for a pawn of unit height.
fn pawn_profile() -> Vec<[f64; 2]> {
    let mut p = vec![
        [0.0, 0.0],
        [0.30, 0.0],
        [0.30, 0.05],
        [0.26, 0.08],
        [0.22, 0.10],
        [0.16, 0.20],
        [0.11, 0.40],
        [0.09, 0.55],
        [0.16, 0.58],
        [0.16, 0.61],
        [0.09, 0.63],
    ];
    // Head: a sphere of radius 0.17 centred at z = 0.81, from the neck up to the pole.
    let (rc, zc) = (0.17, 0.81);
    let start = ((0.66f64 - zc) / rc).asin();
    let steps = 10;
    for s in 0..steps {
        let a = start + (std::f64::consts::FRAC_PI_2 - start) * s as f64 / steps as f64;
        p.push([rc * a.cos(), zc + rc * a.sin()]);
    }
    p.push([0.0, zc + rc]);
    let h = zc + rc;
    p.iter().map(|&[r, z]| [r / h, z / h]).collect()
}

/// A chess-pawn-like solid of revolution standing on z = 0 with its top at z = `height` (m):
/// a base of radius 0.31 h, a tapering body, a collar and a spherical head of radius 0.17 h.
/// Stands in for the course pawn in tests.
///
/// # Errors
/// [`ShapeError::InvalidParameter`] for a non-positive height or a bad segment count.
pub fn pawn(height: f64, segments_around: usize) -> Result<RawMesh, ShapeError> {
    positive("height", height)?;
    let profile: Vec<[f64; 2]> = pawn_profile()
        .into_iter()
        .map(|[r, z]| [r * height, z * height])
        .collect();
    revolve(&profile, segments_around)
}

/// Exact volume (m^3) of [`revolve`]`(profile, segments_around)`.
pub fn revolve_volume(profile: &[[f64; 2]], segments_around: usize) -> f64 {
    let n = segments_around as f64;
    let factor = n / 2.0 * (TAU / n).sin();
    factor
        * profile
            .windows(2)
            .map(|w| {
                let ([r1, z1], [r2, z2]) = (w[0], w[1]);
                (z2 - z1) * (r1 * r1 + r1 * r2 + r2 * r2) / 3.0
            })
            .sum::<f64>()
}

/// A random object like pybullet's `random_urdfs` (the KukaDiverseObjectEnv objects): the union
/// of 2 to 5 overlapping convex pieces, each a box (sides 1-4 cm) or an ellipsoid (semi-axes
/// 0.5-2 cm, a subdivided icosahedron) at a random orientation, its centre within 1 cm of the
/// others', so the object is 2 to 7 cm across (1.5 to 6 cm in its narrowest direction): what
/// Baxter's fingers hold. The pieces
/// stay separate closed shells that intersect, as in those files; the whole stands on z = 0,
/// centred over the origin in x and y. Same seed, same object.
///
/// ```
/// use mesh_sampling::{shapes, MeshSurface, RepairOptions};
/// let a = shapes::random_object(7);
/// assert_eq!(a, shapes::random_object(7));
/// assert_ne!(a, shapes::random_object(8));
/// let mesh = MeshSurface::from_raw(a, &RepairOptions::default())?;
/// assert!(mesh.is_closed());
/// assert!(mesh.lowest_z().abs() < 1e-12);
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
pub fn random_object(seed: u64) -> RawMesh {
    use nalgebra::{Isometry3, Translation3, UnitQuaternion};
    use rand::{Rng, SeedableRng};
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
    let pieces = rng.random_range(2..=5);
    let mut out = RawMesh::default();
    for _ in 0..pieces {
        let piece = if rng.random_bool(0.5) {
            let size = Vector3::from_fn(|_, _| rng.random_range(0.01..0.04));
            cuboid(size)
        } else {
            let axes = Vector3::from_fn(|_, _| rng.random_range(0.005..0.02));
            icosphere(1.0, 1).map(|mut m| {
                for p in &mut m.positions {
                    p.coords.component_mul_assign(&axes);
                }
                m
            })
        };
        // Every size above is positive and finite, so the shapes exist.
        let Ok(piece) = piece else { continue };
        let axis = Vector3::from_fn(|_, _| rng.random_range(-1.0..1.0));
        let angle = rng.random_range(0.0..TAU);
        let rotation = UnitQuaternion::from_scaled_axis(axis.normalize() * angle);
        let offset = Vector3::from_fn(|_, _| rng.random_range(-0.01..0.01));
        out.append(piece.transformed(&Isometry3::from_parts(Translation3::from(offset), rotation)));
    }
    let (mut lo, mut hi) = (
        Vector3::repeat(f64::INFINITY),
        Vector3::repeat(f64::NEG_INFINITY),
    );
    for p in &out.positions {
        lo = lo.inf(&p.coords);
        hi = hi.sup(&p.coords);
    }
    let centre = (lo + hi) / 2.0;
    out.translated(Vector3::new(-centre.x, -centre.y, -lo.z))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::repair::signed_volume;
    use crate::topology::Topology;

    fn check_closed_outward(raw: &RawMesh) -> f64 {
        let c = Topology::new(&raw.triangles).counts();
        assert_eq!(c.boundary, 0);
        assert_eq!(c.inconsistent, 0);
        assert_eq!(c.non_manifold, 0);
        signed_volume(&raw.positions, &raw.triangles, &Point3::origin())
    }

    #[test]
    fn cuboid_volume_and_counts() {
        let b = cuboid(Vector3::new(0.1, 0.2, 0.3)).unwrap();
        assert_eq!((b.positions.len(), b.triangles.len()), (8, 12));
        assert!((check_closed_outward(&b) - 0.006).abs() < 1e-15);
        assert!(cuboid(Vector3::new(0.1, 0.0, 0.3)).is_err());
        assert!(cuboid(Vector3::new(0.1, f64::NAN, 0.3)).is_err());
    }

    #[test]
    fn cylinder_volume_is_the_polygon_prism() {
        let c = cylinder(0.02, 0.1, 24).unwrap();
        let exact = 12.0 * (TAU / 24.0).sin() * 0.02 * 0.02 * 0.1;
        assert!((check_closed_outward(&c) - exact).abs() < 1e-15);
        assert!(cylinder(0.02, 0.1, 2).is_err());
    }

    #[test]
    fn icosphere_counts_and_volume() {
        for s in 0..4 {
            let m = icosphere(1.0, s).unwrap();
            assert_eq!(m.triangles.len(), 20 * 4usize.pow(s));
            assert_eq!(m.positions.len(), 10 * 4usize.pow(s) + 2);
            let v = check_closed_outward(&m);
            assert!(v > 0.0 && v < 4.0 / 3.0 * std::f64::consts::PI);
        }
        let fine = check_closed_outward(&icosphere(1.0, 5).unwrap());
        assert!((fine / (4.0 / 3.0 * std::f64::consts::PI) - 1.0).abs() < 2e-3);
        assert!(icosphere(1.0, 8).is_err());
    }

    #[test]
    fn torus_volume_is_exact_for_its_polygons() {
        let (rr, r, n, m) = (0.05, 0.01, 40, 16);
        let t = torus(rr, r, n, m).unwrap();
        // The tube's m-gon revolved on an n-gon: sum over its edges of dz (r1^2 + r1 r2 + r2^2) / 3.
        let tube: Vec<[f64; 2]> = (0..=m)
            .map(|j| {
                let phi = TAU * j as f64 / m as f64;
                [rr + r * phi.cos(), r * phi.sin()]
            })
            .collect();
        let exact = revolve_volume(&tube, n);
        assert!((check_closed_outward(&t) - exact).abs() < 1e-15, "{exact}");
        assert!(torus(0.01, 0.02, 8, 8).is_err());
    }

    #[test]
    fn pawn_profile_volume_matches_formula() {
        let p = pawn(0.15, 32).unwrap();
        let profile: Vec<[f64; 2]> = pawn_profile()
            .into_iter()
            .map(|[r, z]| [r * 0.15, z * 0.15])
            .collect();
        let v = check_closed_outward(&p);
        assert!((v - revolve_volume(&profile, 32)).abs() < 1e-15);
        assert!(v > 1e-4 && v < 5e-4, "{v}");
        assert!(revolve(&[[0.0, 0.0], [1.0, 0.0]], 8).is_err());
        assert!(revolve(&[[0.1, 0.0], [1.0, 0.0], [0.0, 1.0]], 8).is_err());
        assert!(revolve(&[[0.0, 0.0], [-1.0, 0.5], [0.0, 1.0]], 8).is_err());
        assert!(pawn(-1.0, 8).is_err());
    }

    #[test]
    fn random_objects_stand_on_the_table_and_fit_the_fingers() {
        use crate::{MeshSurface, RepairOptions};
        for seed in 0..60 {
            let raw = random_object(seed);
            assert_eq!(raw, random_object(seed));
            let mesh = MeshSurface::from_raw(raw, &RepairOptions::default()).unwrap();
            assert!(mesh.is_closed(), "seed {seed}");
            let bb = mesh.report().bounding_box;
            assert!(
                bb.min.z.abs() < 1e-12,
                "seed {seed}: stands at {}",
                bb.min.z
            );
            assert!((bb.min.x + bb.max.x).abs() < 1e-12 && (bb.min.y + bb.max.y).abs() < 1e-12);
            let e = bb.max - bb.min;
            assert!(e.max() > 0.015 && e.max() < 0.075, "seed {seed}: {e:?}");
            assert!(e.min() > 0.01, "seed {seed}: {e:?}");
        }
    }
}
