//! The object to grasp: a triangle mesh in its frame O, held as a parry3d BVH.

use nalgebra::{Isometry3, Point3, Unit, Vector3};
use parry3d_f64::shape::TriMesh;

use crate::convert::{point_from_glam, point_to_glam};
use crate::error::GripperCollisionError;

/// A triangle mesh in the object frame O (m), ready for ray casts and swept-box queries.
///
/// Built from plain vertex and triangle arrays, so any mesh source (mesh-sampling, a file
/// loader, generated shapes) can feed it. Orientation and closedness are not required: the
/// checks test the surface, not the solid (a gripper part entirely inside a closed mesh,
/// touching no triangle, is not detected; approach sweeps start outside the object, so a
/// part can only get there by crossing the surface, which is detected).
#[derive(Clone)]
pub struct ObjectGeometry {
    mesh: TriMesh,
}

impl std::fmt::Debug for ObjectGeometry {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("ObjectGeometry")
            .field("vertices", &self.mesh.vertices().len())
            .field("triangles", &self.mesh.indices().len())
            .finish()
    }
}

impl ObjectGeometry {
    /// An object from vertices (m, frame O) and triangles (vertex indices).
    ///
    /// # Errors
    /// [`GripperCollisionError::EmptyMesh`] without triangles,
    /// [`GripperCollisionError::NonFiniteVertex`], [`GripperCollisionError::IndexOutOfRange`],
    /// or [`GripperCollisionError::InvalidMesh`] when parry3d rejects the mesh.
    ///
    /// ```
    /// use gripper_collision::ObjectGeometry;
    /// use nalgebra::Point3;
    /// let v = [Point3::new(0.0, 0.0, 0.0), Point3::new(1.0, 0.0, 0.0), Point3::new(0.0, 1.0, 0.0)];
    /// let obj = ObjectGeometry::from_triangles(&v, &[[0, 1, 2]])?;
    /// assert_eq!(obj.num_triangles(), 1);
    /// # Ok::<(), gripper_collision::GripperCollisionError>(())
    /// ```
    pub fn from_triangles(
        vertices_O: &[Point3<f64>],
        triangles: &[[u32; 3]],
    ) -> Result<Self, GripperCollisionError> {
        if triangles.is_empty() {
            return Err(GripperCollisionError::EmptyMesh);
        }
        for (index, p) in vertices_O.iter().enumerate() {
            if !p.iter().all(|c| c.is_finite()) {
                return Err(GripperCollisionError::NonFiniteVertex {
                    index,
                    p: [p.x, p.y, p.z],
                });
            }
        }
        for (triangle, t) in triangles.iter().enumerate() {
            if let Some(&vertex) = t.iter().find(|&&i| i as usize >= vertices_O.len()) {
                return Err(GripperCollisionError::IndexOutOfRange {
                    triangle,
                    vertex,
                    count: vertices_O.len(),
                });
            }
        }
        let vertices = vertices_O.iter().map(point_to_glam).collect();
        let mesh = TriMesh::new(vertices, triangles.to_vec()).map_err(|e| {
            GripperCollisionError::InvalidMesh {
                reason: e.to_string(),
            }
        })?;
        Ok(Self { mesh })
    }

    /// Number of triangles.
    pub fn num_triangles(&self) -> usize {
        self.mesh.indices().len()
    }

    /// The vertices (m, frame O).
    pub fn vertices_O(&self) -> Vec<Point3<f64>> {
        self.mesh
            .vertices()
            .iter()
            .map(|&v| point_from_glam(v))
            .collect()
    }

    /// The triangles (vertex indices).
    pub fn triangles(&self) -> &[[u32; 3]] {
        self.mesh.indices()
    }

    /// The smallest height `up . p` over the vertices (m): the default table height.
    pub fn lowest_height(&self, up_O: &Unit<Vector3<f64>>) -> f64 {
        self.mesh
            .vertices()
            .iter()
            .map(|v| up_O.x * v.x + up_O.y * v.y + up_O.z * v.z)
            .fold(f64::INFINITY, f64::min)
    }

    /// The same mesh moved rigidly by `X_AO` (vertices re-expressed in frame A).
    ///
    /// # Errors
    /// [`GripperCollisionError::NonFiniteVertex`] when `X_AO` is not finite.
    pub fn transformed(&self, X_AO: &Isometry3<f64>) -> Result<Self, GripperCollisionError> {
        let vertices: Vec<Point3<f64>> = self
            .mesh
            .vertices()
            .iter()
            .map(|&v| X_AO * point_from_glam(v))
            .collect();
        Self::from_triangles(&vertices, self.mesh.indices())
    }

    pub(crate) fn trimesh(&self) -> &TriMesh {
        &self.mesh
    }
}
