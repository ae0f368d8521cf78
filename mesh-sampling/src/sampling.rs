//! Seeded point samples on a mesh: vertices with vertex normals, or area-uniform surface
//! points with face normals.

use nalgebra::{Point3, Unit, Vector3};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

use crate::error::SampleError;
use crate::mesh_surface::MeshSurface;

/// Where a [`SurfaceSample`] came from.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub enum SampleSite {
    /// A mesh vertex (its index).
    Vertex(usize),
    /// A point inside a triangle (its index).
    Triangle(usize),
}

/// A point on the surface with its outward unit normal (frame O).
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct SurfaceSample {
    /// The point (m, frame O).
    pub p_OS: Point3<f64>,
    /// Outward unit normal (frame O): the vertex normal for vertex samples, the face normal for
    /// surface samples.
    pub n_out_O: Unit<Vector3<f64>>,
    /// The vertex or triangle it came from.
    pub site: SampleSite,
}

impl SurfaceSample {
    /// As friction-cone's [`SurfacePoint`](friction_cone::SurfacePoint).
    pub fn surface_point(&self) -> friction_cone::SurfacePoint {
        friction_cone::SurfacePoint {
            p_OS: self.p_OS,
            n_out_O: self.n_out_O,
        }
    }
}

/// `n` distinct mesh vertices chosen uniformly at random, with their angle-weighted vertex
/// normals (the course's "sample 1000 vertices"). Same seed, same samples.
///
/// Vertex sampling is not uniform over the surface: it follows the mesh's vertex density.
/// Use [`sample_surface`] for area-uniform points.
///
/// # Errors
/// [`SampleError::TooFewVertices`] when `n` exceeds the vertex count.
///
/// ```
/// use mesh_sampling::{sample_vertices, shapes, MeshSurface, RepairOptions};
/// let ball = MeshSurface::from_raw(shapes::icosphere(0.05, 2)?, &RepairOptions::default())?;
/// let s = sample_vertices(&ball, 100, 7)?;
/// assert_eq!(s.len(), 100);
/// // On a sphere the vertex normal is the radial direction.
/// assert!(s.iter().all(|x| (x.p_OS.coords.normalize() - x.n_out_O.into_inner()).norm() < 0.05));
/// assert_eq!(s, sample_vertices(&ball, 100, 7)?);
/// assert!(sample_vertices(&ball, 1000, 7).is_err()); // only 162 vertices
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
pub fn sample_vertices(
    mesh: &MeshSurface,
    n: usize,
    seed: u64,
) -> Result<Vec<SurfaceSample>, SampleError> {
    let available = mesh.vertices().len();
    if n > available {
        return Err(SampleError::TooFewVertices {
            requested: n,
            available,
        });
    }
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    // Partial Fisher-Yates: the first n slots end up a uniform random n-subset in random order.
    let mut order: Vec<usize> = (0..available).collect();
    for i in 0..n {
        let j = rng.random_range(i..available);
        order.swap(i, j);
    }
    Ok(order[..n]
        .iter()
        .map(|&v| SurfaceSample {
            p_OS: mesh.vertices()[v],
            n_out_O: mesh.vertex_normals()[v],
            site: SampleSite::Vertex(v),
        })
        .collect())
}

/// `n` points distributed uniformly by area over the surface, each with the outward normal of
/// its triangle. Same seed, same samples.
///
/// ```
/// use mesh_sampling::{sample_surface, shapes, MeshSurface, RepairOptions};
/// use nalgebra::Vector3;
/// let plate = MeshSurface::from_raw(shapes::cuboid(Vector3::new(0.2, 0.1, 0.01))?, &RepairOptions::default())?;
/// let s = sample_surface(&plate, 2000, 1);
/// // The two big faces hold 2 * 0.02 of the 0.046 m^2: about 87% of the points.
/// let big = s.iter().filter(|x| x.n_out_O.z.abs() > 0.99).count();
/// assert!((1650..1830).contains(&big), "{big}");
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
pub fn sample_surface(mesh: &MeshSurface, n: usize, seed: u64) -> Vec<SurfaceSample> {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut out = Vec::with_capacity(n);
    for _ in 0..n {
        out.push(surface_point(mesh, &mut rng));
    }
    out
}

/// One area-uniform surface point.
pub(crate) fn surface_point(mesh: &MeshSurface, rng: &mut ChaCha8Rng) -> SurfaceSample {
    let t = mesh.area_alias().draw(rng);
    let [a, b, c] = mesh.triangles()[t].map(|i| mesh.vertices()[i as usize]);
    // Uniform in the triangle: fold the unit square onto it.
    let (mut u, mut v) = (rng.random::<f64>(), rng.random::<f64>());
    if u + v > 1.0 {
        u = 1.0 - u;
        v = 1.0 - v;
    }
    SurfaceSample {
        p_OS: a + (b - a) * u + (c - a) * v,
        n_out_O: mesh.face_normals()[t],
        site: SampleSite::Triangle(t),
    }
}

/// Walker's alias table (Vose's construction): draws index i with probability
/// `w_i / sum(w)` in O(1).
#[derive(Debug, Clone)]
pub(crate) struct AliasTable {
    prob: Vec<f64>,
    alias: Vec<u32>,
}

impl AliasTable {
    /// For non-negative weights with a positive sum.
    pub fn new(weights: &[f64]) -> Self {
        let n = weights.len();
        let total: f64 = weights.iter().sum();
        let mut prob: Vec<f64> = weights.iter().map(|w| w * n as f64 / total).collect();
        let mut alias: Vec<u32> = (0..n as u32).collect();
        let (mut small, mut large): (Vec<u32>, Vec<u32>) =
            (0..n as u32).partition(|&i| prob[i as usize] < 1.0);
        while let (Some(&s), Some(&l)) = (small.last(), large.last()) {
            small.pop();
            alias[s as usize] = l;
            prob[l as usize] -= 1.0 - prob[s as usize];
            if prob[l as usize] < 1.0 {
                large.pop();
                small.push(l);
            }
        }
        // Whatever is left is 1 up to rounding.
        for i in small.into_iter().chain(large) {
            prob[i as usize] = 1.0;
        }
        Self { prob, alias }
    }

    pub fn draw(&self, rng: &mut ChaCha8Rng) -> usize {
        let i = rng.random_range(0..self.prob.len());
        if rng.random::<f64>() < self.prob[i] {
            i
        } else {
            self.alias[i] as usize
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn alias_table_matches_weights() {
        let w = [1.0, 0.0, 3.0, 6.0];
        let table = AliasTable::new(&w);
        let mut rng = ChaCha8Rng::seed_from_u64(4);
        let mut counts = [0usize; 4];
        let n = 100_000;
        for _ in 0..n {
            counts[table.draw(&mut rng)] += 1;
        }
        assert_eq!(counts[1], 0);
        for (c, w) in counts.iter().zip(w) {
            let expected = w / 10.0;
            assert!(
                (*c as f64 / n as f64 - expected).abs() < 0.005,
                "{counts:?}"
            );
        }
    }
}
