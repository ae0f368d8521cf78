//! Generated test meshes (m, frame O): boxes, tubes, a pawn-like surface of revolution.
#![allow(dead_code)]

use std::f64::consts::TAU;

use gripper_collision::ObjectGeometry;
use nalgebra::{Point3, Vector3};

/// A triangle soup under construction.
#[derive(Debug, Default, Clone)]
pub struct MeshBuf {
    pub vertices: Vec<Point3<f64>>,
    pub triangles: Vec<[u32; 3]>,
}

impl MeshBuf {
    /// Appends another mesh (a separate component).
    pub fn add(&mut self, other: &MeshBuf) -> &mut Self {
        let base = self.vertices.len() as u32;
        self.vertices.extend_from_slice(&other.vertices);
        self.triangles.extend(
            other
                .triangles
                .iter()
                .map(|t| [t[0] + base, t[1] + base, t[2] + base]),
        );
        self
    }

    pub fn object(&self) -> ObjectGeometry {
        ObjectGeometry::from_triangles(&self.vertices, &self.triangles).unwrap()
    }
}

/// An axis-aligned box from `min` to `max` (outward-wound, 12 triangles).
pub fn cuboid(min: Point3<f64>, max: Point3<f64>) -> MeshBuf {
    let v = |i: usize| {
        Point3::new(
            if i & 1 == 0 { min.x } else { max.x },
            if i & 2 == 0 { min.y } else { max.y },
            if i & 4 == 0 { min.z } else { max.z },
        )
    };
    let vertices = (0..8).map(v).collect();
    let triangles = vec![
        [0, 2, 1],
        [1, 2, 3], // z = min
        [4, 5, 6],
        [5, 7, 6], // z = max
        [0, 1, 4],
        [1, 5, 4], // y = min
        [2, 6, 3],
        [3, 6, 7], // y = max
        [0, 4, 2],
        [2, 4, 6], // x = min
        [1, 3, 5],
        [3, 7, 5], // x = max
    ];
    MeshBuf {
        vertices,
        triangles,
    }
}

/// A closed surface of revolution about +z through the profile points `(r, z)`, listed from
/// bottom to top; the first and last must have r = 0 (poles).
pub fn revolve(profile: &[(f64, f64)], segments: usize) -> MeshBuf {
    let mut m = MeshBuf::default();
    let rings = profile.len();
    m.vertices.push(Point3::new(0.0, 0.0, profile[0].1));
    for &(r, z) in &profile[1..rings - 1] {
        for j in 0..segments {
            let a = TAU * j as f64 / segments as f64;
            m.vertices.push(Point3::new(r * a.cos(), r * a.sin(), z));
        }
    }
    m.vertices.push(Point3::new(0.0, 0.0, profile[rings - 1].1));
    let ring = |i: usize, j: usize| (1 + (i - 1) * segments + j % segments) as u32;
    let top = (m.vertices.len() - 1) as u32;
    for j in 0..segments {
        m.triangles.push([0, ring(1, j + 1), ring(1, j)]);
        for i in 1..rings - 2 {
            let (a, b, c, d) = (
                ring(i, j),
                ring(i, j + 1),
                ring(i + 1, j),
                ring(i + 1, j + 1),
            );
            m.triangles.push([a, b, d]);
            m.triangles.push([a, d, c]);
        }
        m.triangles
            .push([ring(rings - 2, j), ring(rings - 2, j + 1), top]);
    }
    m
}

/// A tube (a cylinder with an axial hole) about +z: radii `r_in < r_out`, from z = 0 to `h`.
pub fn tube(r_in: f64, r_out: f64, h: f64, segments: usize) -> MeshBuf {
    let mut m = MeshBuf::default();
    // Rings: 0 outer bottom, 1 outer top, 2 inner top, 3 inner bottom.
    for (r, z) in [(r_out, 0.0), (r_out, h), (r_in, h), (r_in, 0.0)] {
        for j in 0..segments {
            let a = TAU * j as f64 / segments as f64;
            m.vertices.push(Point3::new(r * a.cos(), r * a.sin(), z));
        }
    }
    let v = |ring: usize, j: usize| (ring * segments + j % segments) as u32;
    for j in 0..segments {
        for ring in 0..4 {
            let next = (ring + 1) % 4;
            let (a, b, c, d) = (v(ring, j), v(ring, j + 1), v(next, j), v(next, j + 1));
            m.triangles.push([a, b, d]);
            m.triangles.push([a, d, c]);
        }
    }
    m
}

/// A pawn-like surface of revolution with about `2 * segments * 30` triangles, 0.06 m tall,
/// resting on z = 0 (base radius 0.02 m, head radius 0.011 m).
pub fn pawn(segments: usize) -> MeshBuf {
    let mut profile = vec![(0.0, 0.0), (0.02, 0.0), (0.02, 0.006), (0.016, 0.009)];
    // Waist tapering to the collar.
    for k in 0..=12 {
        let t = k as f64 / 12.0;
        profile.push((0.016 - 0.009 * t.powf(0.7), 0.009 + 0.028 * t));
    }
    profile.push((0.011, 0.038));
    profile.push((0.011, 0.040));
    profile.push((0.007, 0.041));
    // Spherical head, centre z = 0.05, radius 0.011.
    for k in 1..12 {
        let a = -std::f64::consts::FRAC_PI_2 + std::f64::consts::PI * k as f64 / 12.0;
        let (r, z) = (0.011 * a.cos(), 0.05 + 0.011 * a.sin());
        if z > 0.0415 {
            profile.push((r, z));
        }
    }
    profile.push((0.0, 0.061));
    revolve(&profile, segments)
}

/// Applies a rigid motion to points.
pub fn moved(points: &[Point3<f64>], X: &nalgebra::Isometry3<f64>) -> Vec<Point3<f64>> {
    points.iter().map(|p| X * p).collect()
}

/// A unit vector helper for tests.
pub fn unit(x: f64, y: f64, z: f64) -> Vector3<f64> {
    Vector3::new(x, y, z).normalize()
}
