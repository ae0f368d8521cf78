//! The grasped object's rigid-body model: collider geometry (convex decomposition, exact
//! triangle mesh, or a primitive) and mass distribution, built once and shared by every trial.

use mesh_sampling::{CentreKind, MeshSurface};
use nalgebra::{Matrix3, Point3, Vector3};
use rapier3d_f64::geometry::SharedShape;
use rapier3d_f64::math::{Pose, Rotation, Vector};
use rapier3d_f64::parry::shape::TriMeshFlags;
use rapier3d_f64::parry::transformation::vhacd::{VHACD, VHACDParameters};

use crate::convert::point_to_rapier;
use crate::error::{SimError, check_positive};

/// How a mesh becomes a collider.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
#[non_exhaustive]
pub enum ColliderChoice {
    /// A convex decomposition (VHACD): fast contacts, but it fills hollow parts and concave
    /// pockets; see [`DecompositionReport::volume_ratio`].
    Decomposition,
    /// The exact triangle mesh: faithful to concavities, 10-20x slower per trial.
    Mesh,
    /// The decomposition, unless its [`DecompositionReport::volume_ratio`] exceeds
    /// [`AUTO_MAX_VOLUME_RATIO`]: then it has filled hollows or pockets the fingers would
    /// touch (the course nozzle's is 1.7), and the exact mesh is used instead. The model's
    /// [`ObjectModel::kind`] says which, and [`ObjectModel::decomposition`] keeps the report
    /// that decided.
    Auto,
}

/// The largest decomposition volume ratio [`ColliderChoice::Auto`] accepts: 10 % more
/// material than the mesh encloses, so that a few millimetres of filled pocket on a
/// hand-sized object can already be where a finger lands.
pub const AUTO_MAX_VOLUME_RATIO: f64 = 1.1;

/// A known shape in the object frame O, centred at O's origin, for objects that are exactly a
/// primitive (contacts are then exact and cheapest).
#[derive(Debug, Clone, Copy, PartialEq)]
#[non_exhaustive]
pub enum Primitive {
    /// A box with these edge lengths along O's axes (m).
    Cuboid {
        /// Edge lengths (m).
        size: Vector3<f64>,
    },
    /// A cylinder with its axis along O's z (m).
    Cylinder {
        /// Radius (m).
        radius: f64,
        /// Height along z (m).
        height: f64,
    },
    /// A sphere (m).
    Sphere {
        /// Radius (m).
        radius: f64,
    },
}

/// What collider an [`ObjectModel`] uses.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
#[non_exhaustive]
pub enum ColliderKind {
    /// Convex decomposition of a mesh.
    Decomposition,
    /// Exact triangle mesh.
    Mesh,
    /// A primitive shape.
    Primitive,
}

impl ColliderKind {
    /// `decomposition`, `mesh` or `primitive`.
    pub fn name(self) -> &'static str {
        match self {
            Self::Decomposition => "decomposition",
            Self::Mesh => "mesh",
            Self::Primitive => "primitive",
        }
    }
}

/// VHACD settings for [`ColliderChoice::Decomposition`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DecompositionParams {
    /// Voxel resolution along the longest axis. Default 64.
    pub resolution: u32,
    /// Largest concavity (relative to the bounding box diagonal) a part may keep. Default 0.01.
    pub concavity: f64,
    /// Upper bound on the number of convex parts. Default 1024.
    pub max_parts: u32,
}

impl Default for DecompositionParams {
    fn default() -> Self {
        Self {
            resolution: 64,
            concavity: 0.01,
            max_parts: 1024,
        }
    }
}

/// How well a convex decomposition represents the mesh.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DecompositionReport {
    /// Number of convex parts.
    pub parts: usize,
    /// Sum of the convex parts' volumes (m^3). Parts may overlap slightly, so this bounds
    /// their union from above.
    pub parts_volume: f64,
    /// Volume the mesh encloses (m^3).
    pub mesh_volume: f64,
    /// `parts_volume / mesh_volume`: 1 for a convex object; above 1 where the decomposition
    /// fills hollows (a ratio of 1.7 means 70 % extra material that fingers can touch).
    pub volume_ratio: f64,
}

/// Where an object's mass centre and inertia come from.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum MassSource {
    /// A uniform solid filling the mesh (needs a closed mesh). The default.
    #[default]
    Mesh,
    /// A uniform solid filling the convex hull of the mesh's vertices: the way to give mass to
    /// an open mesh (a scan, a shell with holes). It moves the mass centre towards the hull's
    /// and overstates the inertia of concave objects; the collider still uses the mesh.
    ConvexHull,
    /// [`MassSource::Mesh`] when the mesh is closed, else [`MassSource::ConvexHull`]; the
    /// model's [`ObjectModel::mass_source`] says which.
    Auto,
}

impl MassSource {
    /// `mesh`, `hull` or `auto`.
    pub fn name(self) -> &'static str {
        match self {
            Self::Mesh => "mesh",
            Self::ConvexHull => "hull",
            Self::Auto => "auto",
        }
    }
}

/// The grasped object: collider, mass centre and inertia in its frame O. Build once per object
/// and collider choice (a decomposition takes 0.05-0.3 s); clones share the geometry.
#[derive(Clone)]
pub struct ObjectModel {
    pub(crate) shape: SharedShape,
    /// Pose of the collider in O (only a cylinder primitive is rotated).
    pub(crate) X_OS: Pose,
    kind: ColliderKind,
    p_OC: Point3<f64>,
    /// Inertia about `p_OC`, axes of O, per kilogram of mass (m^2).
    inertia_per_kg: Matrix3<f64>,
    volume: f64,
    min_O: Point3<f64>,
    max_O: Point3<f64>,
    decomposition: Option<DecompositionReport>,
    mass_source: MassSource,
}

impl std::fmt::Debug for ObjectModel {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("ObjectModel")
            .field("kind", &self.kind)
            .field("p_OC", &self.p_OC)
            .field("volume", &self.volume)
            .field("decomposition", &self.decomposition)
            .finish_non_exhaustive()
    }
}

fn tetra_volume(a: Vector, b: Vector, c: Vector) -> f64 {
    a.dot(b.cross(c)) / 6.0
}

fn hull_volume(points: &[Vector], triangles: &[[u32; 3]]) -> f64 {
    triangles
        .iter()
        .map(|t| {
            tetra_volume(
                points[t[0] as usize],
                points[t[1] as usize],
                points[t[2] as usize],
            )
        })
        .sum::<f64>()
        .abs()
}

/// The convex hull of the mesh's vertices as a closed mesh.
fn hull_of(mesh: &MeshSurface) -> Result<MeshSurface, SimError> {
    let points: Vec<Vector> = mesh.vertices().iter().map(point_to_rapier).collect();
    let (hull_points, hull_triangles) = rapier3d_f64::parry::transformation::convex_hull(&points);
    let raw = mesh_sampling::RawMesh::new(
        hull_points
            .iter()
            .map(|v| Point3::new(v.x, v.y, v.z))
            .collect(),
        hull_triangles,
    );
    let hull =
        MeshSurface::from_raw(raw, &mesh_sampling::RepairOptions::default()).map_err(|e| {
            SimError::FlatHull {
                reason: e.to_string(),
            }
        })?;
    match hull.mass_properties().volume {
        Some(v) if v.is_finite() && v > 0.0 => Ok(hull),
        v => Err(SimError::FlatHull {
            reason: format!("hull volume {v:?} m^3"),
        }),
    }
}

impl ObjectModel {
    /// A model of a closed mesh with the default [`DecompositionParams`].
    ///
    /// # Errors
    /// [`SimError::OpenMesh`] when the mesh bounds no solid (mass needs a volume);
    /// [`SimError::EmptyDecomposition`] or [`SimError::BadTriMesh`] when the collider cannot be
    /// built.
    pub fn from_mesh(mesh: &MeshSurface, collider: ColliderChoice) -> Result<Self, SimError> {
        Self::from_mesh_with(mesh, collider, &DecompositionParams::default())
    }

    /// A model of a closed mesh with explicit decomposition settings (ignored for
    /// [`ColliderChoice::Mesh`]). Mass centre and inertia always come from the exact mesh, so
    /// the collider choice changes only where the fingers touch.
    ///
    /// # Errors
    /// As [`ObjectModel::from_mesh`], plus [`SimError::InvalidParameter`] for a resolution
    /// below 8, a concavity outside `[0, 1]` or zero parts.
    pub fn from_mesh_with(
        mesh: &MeshSurface,
        collider: ColliderChoice,
        params: &DecompositionParams,
    ) -> Result<Self, SimError> {
        Self::from_mesh_with_mass(mesh, collider, params, MassSource::Mesh)
    }

    /// As [`ObjectModel::from_mesh_with`], with the mass centre and inertia from `mass_source`;
    /// with [`MassSource::ConvexHull`] the mesh may be open, and the decomposition's volume
    /// ratio is taken against the hull's volume.
    ///
    /// # Errors
    /// As [`ObjectModel::from_mesh_with`] ([`SimError::OpenMesh`] only for
    /// [`MassSource::Mesh`]), plus [`SimError::FlatHull`] when the hull encloses no volume.
    pub fn from_mesh_with_mass(
        mesh: &MeshSurface,
        collider: ColliderChoice,
        params: &DecompositionParams,
        mass_source: MassSource,
    ) -> Result<Self, SimError> {
        let mass_source = match mass_source {
            MassSource::Auto if mesh.report().closed => MassSource::Mesh,
            MassSource::Auto => MassSource::ConvexHull,
            given => given,
        };
        let hull;
        let mass = match mass_source {
            MassSource::ConvexHull => {
                hull = hull_of(mesh)?;
                hull.mass_properties()
            }
            MassSource::Mesh | MassSource::Auto => mesh.mass_properties(),
        };
        let (Some(volume), Some(inertia), CentreKind::Solid) =
            (mass.volume, mass.inertia_per_density, mass.kind)
        else {
            return Err(SimError::OpenMesh {
                boundary_edges: mesh.report().boundary_edges,
            });
        };
        if !(volume.is_finite() && volume > 0.0) {
            return Err(SimError::OpenMesh {
                boundary_edges: mesh.report().boundary_edges,
            });
        }
        let vertices: Vec<Vector> = mesh.vertices().iter().map(point_to_rapier).collect();
        let triangles = mesh.triangles().to_vec();
        let exact = |vertices: Vec<Vector>, triangles: Vec<[u32; 3]>| {
            SharedShape::trimesh_with_flags(vertices, triangles, TriMeshFlags::FIX_INTERNAL_EDGES)
                .map_err(|e| SimError::BadTriMesh {
                    reason: e.to_string(),
                })
        };
        let (shape, kind, decomposition) = match collider {
            ColliderChoice::Mesh => (exact(vertices, triangles)?, ColliderKind::Mesh, None),
            ColliderChoice::Decomposition | ColliderChoice::Auto => {
                if params.resolution < 8 {
                    return Err(SimError::InvalidParameter {
                        name: "resolution",
                        value: params.resolution as f64,
                        expected: "at least 8 voxels",
                    });
                }
                if !(0.0..=1.0).contains(&params.concavity) {
                    return Err(SimError::InvalidParameter {
                        name: "concavity",
                        value: params.concavity,
                        expected: "in [0, 1]",
                    });
                }
                if params.max_parts == 0 {
                    return Err(SimError::InvalidParameter {
                        name: "max_parts",
                        value: 0.0,
                        expected: "at least 1",
                    });
                }
                let vhacd_params = VHACDParameters {
                    resolution: params.resolution,
                    concavity: params.concavity,
                    max_convex_hulls: params.max_parts,
                    ..VHACDParameters::default()
                };
                let decomposition = VHACD::decompose(&vhacd_params, &vertices, &triangles, true);
                let mut parts = Vec::new();
                let mut parts_volume = 0.0;
                for (points, indices) in
                    decomposition.compute_exact_convex_hulls(&vertices, &triangles)
                {
                    let v = hull_volume(&points, &indices);
                    if let Some(convex) = SharedShape::convex_mesh(points, &indices) {
                        parts_volume += v;
                        parts.push((Pose::IDENTITY, convex));
                    }
                }
                if parts.is_empty() {
                    return Err(SimError::EmptyDecomposition);
                }
                let report = DecompositionReport {
                    parts: parts.len(),
                    parts_volume,
                    mesh_volume: volume,
                    volume_ratio: parts_volume / volume,
                };
                if collider == ColliderChoice::Auto && report.volume_ratio > AUTO_MAX_VOLUME_RATIO {
                    (
                        exact(vertices, triangles)?,
                        ColliderKind::Mesh,
                        Some(report),
                    )
                } else {
                    (
                        SharedShape::compound(parts),
                        ColliderKind::Decomposition,
                        Some(report),
                    )
                }
            }
        };
        let bbox = &mesh.report().bounding_box;
        Ok(Self {
            shape,
            X_OS: Pose::IDENTITY,
            kind,
            p_OC: mass.p_OC,
            inertia_per_kg: inertia / volume,
            volume,
            min_O: bbox.min,
            max_O: bbox.max,
            decomposition,
            mass_source,
        })
    }

    /// A model of a primitive shape centred at O's origin (uniform density).
    ///
    /// # Errors
    /// [`SimError::InvalidParameter`] for a size that is not positive and finite.
    pub fn primitive(primitive: Primitive) -> Result<Self, SimError> {
        const SIZE: &str = "positive and finite (m)";
        let (shape, X_OS, volume, inertia, half) = match primitive {
            Primitive::Cuboid { size } => {
                check_positive("size.x", size.x, SIZE)?;
                check_positive("size.y", size.y, SIZE)?;
                check_positive("size.z", size.z, SIZE)?;
                let (a2, b2, c2) = (size.x * size.x, size.y * size.y, size.z * size.z);
                (
                    SharedShape::cuboid(size.x / 2.0, size.y / 2.0, size.z / 2.0),
                    Pose::IDENTITY,
                    size.x * size.y * size.z,
                    Matrix3::from_diagonal(&Vector3::new(b2 + c2, a2 + c2, a2 + b2)) / 12.0,
                    size / 2.0,
                )
            }
            Primitive::Cylinder { radius, height } => {
                check_positive("radius", radius, SIZE)?;
                check_positive("height", height, SIZE)?;
                let across = (3.0 * radius * radius + height * height) / 12.0;
                (
                    SharedShape::cylinder(height / 2.0, radius),
                    // parry's cylinder axis is y; O's is z.
                    Pose::from_rotation(Rotation::from_rotation_x(std::f64::consts::FRAC_PI_2)),
                    std::f64::consts::PI * radius * radius * height,
                    Matrix3::from_diagonal(&Vector3::new(across, across, radius * radius / 2.0)),
                    Vector3::new(radius, radius, height / 2.0),
                )
            }
            Primitive::Sphere { radius } => {
                check_positive("radius", radius, SIZE)?;
                (
                    SharedShape::ball(radius),
                    Pose::IDENTITY,
                    4.0 / 3.0 * std::f64::consts::PI * radius.powi(3),
                    Matrix3::identity() * (0.4 * radius * radius),
                    Vector3::repeat(radius),
                )
            }
        };
        Ok(Self {
            shape,
            X_OS,
            kind: ColliderKind::Primitive,
            p_OC: Point3::origin(),
            inertia_per_kg: inertia,
            volume,
            min_O: Point3::from(-half),
            max_O: Point3::from(half),
            decomposition: None,
            // A primitive is its own exact solid.
            mass_source: MassSource::Mesh,
        })
    }

    /// Which collider this model uses.
    pub fn kind(&self) -> ColliderKind {
        self.kind
    }

    /// Where the mass centre and inertia came from: [`MassSource::Mesh`] or
    /// [`MassSource::ConvexHull`] ([`MassSource::Auto`] resolved; a primitive's is `Mesh`).
    pub fn mass_source(&self) -> MassSource {
        self.mass_source
    }

    /// The decomposition's part count and volume ratio, whenever one was computed: for
    /// [`ColliderChoice::Decomposition`], and for [`ColliderChoice::Auto`] also when its ratio
    /// sent the model to the exact mesh ([`ObjectModel::kind`] is then [`ColliderKind::Mesh`]).
    /// `None` for [`ColliderChoice::Mesh`] and primitives.
    pub fn decomposition(&self) -> Option<&DecompositionReport> {
        self.decomposition.as_ref()
    }

    /// Centre of mass (m, frame O) of the uniform solid.
    pub fn p_OC(&self) -> Point3<f64> {
        self.p_OC
    }

    /// Volume (m^3) of the solid (the exact mesh's, not the decomposition's).
    pub fn volume(&self) -> f64 {
        self.volume
    }

    /// Inertia tensor (kg m^2, about [`ObjectModel::p_OC`], axes of O) for a `mass` (kg).
    pub fn inertia(&self, mass: f64) -> Matrix3<f64> {
        self.inertia_per_kg * mass
    }

    /// Axis-aligned bounds (m, frame O) of the object: (min, max) corners.
    pub fn bounds_O(&self) -> (Point3<f64>, Point3<f64>) {
        (self.min_O, self.max_O)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use mesh_sampling::{RepairOptions, shapes};

    #[test]
    fn a_convex_mesh_decomposes_with_volume_ratio_near_one() {
        let mesh = MeshSurface::from_raw(
            shapes::cylinder(0.02, 0.06, 32).unwrap(),
            &RepairOptions::default(),
        )
        .unwrap();
        let model = ObjectModel::from_mesh(&mesh, ColliderChoice::Decomposition).unwrap();
        let d = model.decomposition().unwrap();
        assert!(d.parts >= 1);
        assert!((d.volume_ratio - 1.0).abs() < 0.05, "{d:?}");
        assert_eq!(model.kind(), ColliderKind::Decomposition);
        let mesh_model = ObjectModel::from_mesh(&mesh, ColliderChoice::Mesh).unwrap();
        assert!(mesh_model.decomposition().is_none());
        assert_eq!(mesh_model.kind(), ColliderKind::Mesh);
    }

    #[test]
    fn auto_keeps_a_faithful_decomposition_and_replaces_one_that_fills_a_hollow() {
        let solid = MeshSurface::from_raw(
            shapes::cylinder(0.02, 0.06, 32).unwrap(),
            &RepairOptions::default(),
        )
        .unwrap();
        let kept = ObjectModel::from_mesh(&solid, ColliderChoice::Auto).unwrap();
        assert_eq!(kept.kind(), ColliderKind::Decomposition);
        assert!(kept.decomposition().unwrap().volume_ratio <= AUTO_MAX_VOLUME_RATIO);
        // A cup: 4 mm walls round a 7 cm deep hollow that a decomposition tends to fill.
        let profile = [
            [0.0, 0.0],
            [0.03, 0.0],
            [0.03, 0.08],
            [0.026, 0.08],
            [0.026, 0.01],
            [0.0, 0.01],
        ];
        let cup = MeshSurface::from_raw(
            shapes::revolve(&profile, 48).unwrap(),
            &RepairOptions::default(),
        )
        .unwrap();
        let filled = ObjectModel::from_mesh(&cup, ColliderChoice::Decomposition).unwrap();
        let ratio = filled.decomposition().unwrap().volume_ratio;
        assert!(ratio > AUTO_MAX_VOLUME_RATIO, "the cup's ratio {ratio}");
        let auto = ObjectModel::from_mesh(&cup, ColliderChoice::Auto).unwrap();
        assert_eq!(auto.kind(), ColliderKind::Mesh);
        assert_eq!(
            (kept.kind().name(), auto.kind().name()),
            ("decomposition", "mesh")
        );
        assert_eq!(auto.decomposition().unwrap().volume_ratio, ratio);
        // Same mass model whichever collider: only the contact geometry changes.
        assert_eq!(auto.p_OC(), filled.p_OC());
        assert_eq!(auto.volume(), filled.volume());
    }

    #[test]
    fn a_torus_decomposition_reports_its_parts() {
        let mesh = MeshSurface::from_raw(
            shapes::torus(0.04, 0.01, 32, 16).unwrap(),
            &RepairOptions::default(),
        )
        .unwrap();
        let model = ObjectModel::from_mesh(&mesh, ColliderChoice::Decomposition).unwrap();
        let d = model.decomposition().unwrap();
        // A torus is not convex: one hull would fill the hole (ratio > 5).
        assert!(d.parts > 2, "{d:?}");
        assert!(d.volume_ratio > 0.9 && d.volume_ratio < 1.6, "{d:?}");
    }

    #[test]
    fn primitive_inertia_matches_the_textbook() {
        let m = ObjectModel::primitive(Primitive::Cuboid {
            size: Vector3::new(0.1, 0.2, 0.3),
        })
        .unwrap();
        let i = m.inertia(12.0);
        assert!((i[(0, 0)] - (0.04 + 0.09)).abs() < 1e-12);
        assert!((i[(2, 2)] - (0.01 + 0.04)).abs() < 1e-12);
        assert!((m.volume() - 0.006).abs() < 1e-15);
        let c = ObjectModel::primitive(Primitive::Cylinder {
            radius: 0.1,
            height: 0.2,
        })
        .unwrap();
        assert!((c.inertia(2.0)[(2, 2)] - 0.01).abs() < 1e-12);
        assert_eq!(c.bounds_O().1.z, 0.1);
        assert!(matches!(
            ObjectModel::primitive(Primitive::Sphere { radius: -1.0 }),
            Err(SimError::InvalidParameter { name: "radius", .. })
        ));
    }
}
