//! What a repaired mesh is like: the report and its mass properties.

use nalgebra::{Isometry3, Matrix3, Point3, Vector3};

/// An axis-aligned bounding box (m, frame O).
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct BoundingBox {
    /// Smallest x, y, z (m, frame O).
    pub min: Point3<f64>,
    /// Largest x, y, z (m, frame O).
    pub max: Point3<f64>,
}

impl BoundingBox {
    /// The box around `points`; `None` when there are none.
    pub fn of_points(points: impl IntoIterator<Item = Point3<f64>>) -> Option<Self> {
        let mut it = points.into_iter();
        let first = it.next()?;
        let (mut min, mut max) = (first, first);
        for p in it {
            min = min.inf(&p);
            max = max.sup(&p);
        }
        Some(Self { min, max })
    }

    /// Side lengths (m).
    pub fn extent(&self) -> Vector3<f64> {
        self.max - self.min
    }

    /// Centre (m, frame O).
    pub fn centre(&self) -> Point3<f64> {
        nalgebra::center(&self.min, &self.max)
    }

    /// Length of the diagonal (m): the scale that relative tolerances refer to.
    pub fn diagonal(&self) -> f64 {
        self.extent().norm()
    }
}

/// What repair did and what the mesh is like afterwards. Nothing that could not be fixed is
/// hidden: open or non-manifold meshes say so here, and queries that need a closed mesh refuse.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[non_exhaustive]
pub struct MeshReport {
    /// Vertices in the input.
    pub input_vertices: usize,
    /// Triangles in the input (after polygon triangulation).
    pub input_triangles: usize,
    /// Vertices merged into another within the weld tolerance.
    pub welded_vertices: usize,
    /// Vertices no remaining triangle uses, removed.
    pub unreferenced_vertices: usize,
    /// Triangles removed for zero area (repeated vertex or altitude within the tolerance).
    pub degenerate_triangles: usize,
    /// Triangles removed because another has the same three vertices (either winding).
    pub duplicate_triangles: usize,
    /// Triangles whose winding was reversed to agree with their neighbours.
    pub reoriented_triangles: usize,
    /// Whether the whole mesh was flipped because its signed volume was negative.
    pub flipped: bool,
    /// The absolute weld tolerance used (m).
    pub weld_tolerance: f64,
    /// Vertices after repair.
    pub vertices: usize,
    /// Triangles after repair.
    pub triangles: usize,
    /// Distinct edges after repair.
    pub edges: usize,
    /// Edges used by exactly one triangle (holes).
    pub boundary_edges: usize,
    /// Edges used by more than two triangles.
    pub non_manifold_edges: usize,
    /// Edges used by two or more triangles that do not walk them equally often each way
    /// (orientation could not be made consistent there).
    pub inconsistent_edges: usize,
    /// Edge-connected components.
    pub components: usize,
    /// No boundary and no inconsistent edges: the mesh bounds a volume, so containment, solid
    /// volume and centre of mass are defined. Non-manifold edges are allowed when balanced
    /// (e.g. two solids sharing an edge).
    pub closed: bool,
    /// Signed volume after repair (m^3), measured from the box centre; positive for a closed
    /// mesh with outward normals, only indicative for an open one.
    pub signed_volume: f64,
    /// Total surface area (m^2).
    pub surface_area: f64,
    /// Bounding box after repair (m, frame O). With the `serde` feature it is written as two
    /// report fields, `bbox_min` and `bbox_max`, keeping the report one flat record.
    #[cfg_attr(feature = "serde", serde(flatten, with = "bbox_fields"))]
    pub bounding_box: BoundingBox,
}

/// The report's bounding box as the flat fields `bbox_min` and `bbox_max`: the report is read
/// as one record of counts and sizes (the CLI's `mesh_report`), where a nested box would be the
/// only sub-object. A `BoundingBox` on its own keeps its `min` and `max`.
#[cfg(feature = "serde")]
mod bbox_fields {
    use nalgebra::Point3;
    use serde::{Deserialize, Deserializer, Serialize, Serializer};

    use super::BoundingBox;

    #[derive(Serialize)]
    struct Fields<'a> {
        bbox_min: &'a Point3<f64>,
        bbox_max: &'a Point3<f64>,
    }

    #[derive(Deserialize)]
    struct OwnedFields {
        bbox_min: Point3<f64>,
        bbox_max: Point3<f64>,
    }

    pub(super) fn serialize<S: Serializer>(b: &BoundingBox, s: S) -> Result<S::Ok, S::Error> {
        Fields {
            bbox_min: &b.min,
            bbox_max: &b.max,
        }
        .serialize(s)
    }

    pub(super) fn deserialize<'de, D: Deserializer<'de>>(d: D) -> Result<BoundingBox, D::Error> {
        let f = OwnedFields::deserialize(d)?;
        Ok(BoundingBox {
            min: f.bbox_min,
            max: f.bbox_max,
        })
    }
}

impl MeshReport {
    /// All triangles the repair removed (degenerate plus duplicate).
    pub fn removed_triangles(&self) -> usize {
        self.degenerate_triangles + self.duplicate_triangles
    }
}

/// Which centre [`MassProperties::p_OC`] is.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[non_exhaustive]
pub enum CentreKind {
    /// Centre of mass of the uniform solid the closed mesh bounds.
    Solid,
    /// Area-weighted centroid of the surface: the mesh is open, so it bounds no solid.
    SurfaceCentroid,
}

/// Mass properties for uniform density.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct MassProperties {
    /// Which centre `p_OC` is.
    pub kind: CentreKind,
    /// The centre (m, frame O): of the solid when closed, of the surface otherwise.
    pub p_OC: Point3<f64>,
    /// Enclosed volume (m^3), `None` for an open mesh.
    pub volume: Option<f64>,
    /// Surface area (m^2).
    pub area: f64,
    /// Inertia tensor about `p_OC`, axes of O, per unit density (m^5, i.e. kg m^2 per kg/m^3);
    /// `None` for an open mesh.
    pub inertia_per_density: Option<Matrix3<f64>>,
}

impl MassProperties {
    /// Inertia tensor (kg m^2, about `p_OC`, axes of O) of a uniform solid of `mass` (kg);
    /// `None` for an open mesh or a mass that is not positive and finite.
    pub fn inertia(&self, mass: f64) -> Option<Matrix3<f64>> {
        if !(mass.is_finite() && mass > 0.0) {
            return None;
        }
        Some(self.inertia_per_density? * (mass / self.volume?))
    }

    /// Computes them from oriented triangles; `closed` decides solid versus surface.
    pub(crate) fn compute(
        p: &[Point3<f64>],
        tris: &[[u32; 3]],
        closed: bool,
        p_ref: &Point3<f64>,
    ) -> Self {
        let mut area = 0.0;
        let mut area_moment = Vector3::zeros();
        let mut volume6 = 0.0;
        let mut vol_moment = Vector3::zeros();
        let mut cov = Matrix3::zeros();
        // Covariance of the canonical tetrahedron (0, e1, e2, e3) times 120.
        let canonical = Matrix3::new(2.0, 1.0, 1.0, 1.0, 2.0, 1.0, 1.0, 1.0, 2.0);
        for t in tris {
            let a = p[t[0] as usize] - p_ref;
            let b = p[t[1] as usize] - p_ref;
            let c = p[t[2] as usize] - p_ref;
            let twice = (b - a).cross(&(c - a)).norm();
            area += twice / 2.0;
            area_moment += (a + b + c) * (twice / 6.0);
            let det = a.dot(&b.cross(&c));
            volume6 += det;
            vol_moment += (a + b + c) * det;
            let m = Matrix3::from_columns(&[a, b, c]);
            cov += m * canonical * m.transpose() * (det / 120.0);
        }
        if closed && volume6 != 0.0 {
            let volume = volume6 / 6.0;
            // Each tetrahedron's centroid is (0 + a + b + c) / 4, weighted by det / 6.
            let d = vol_moment / (4.0 * volume6);
            let cov_c = cov - d * d.transpose() * volume;
            let inertia = Matrix3::identity() * cov_c.trace() - cov_c;
            Self {
                kind: CentreKind::Solid,
                p_OC: p_ref + d,
                volume: Some(volume),
                area,
                inertia_per_density: Some(inertia),
            }
        } else {
            Self {
                kind: CentreKind::SurfaceCentroid,
                p_OC: p_ref + area_moment / area,
                volume: None,
                area,
                inertia_per_density: None,
            }
        }
    }

    /// The same properties after the object moves by `X_AO`.
    pub(crate) fn transformed(&self, X_AO: &Isometry3<f64>) -> Self {
        let r = X_AO.rotation.to_rotation_matrix();
        Self {
            p_OC: X_AO * self.p_OC,
            inertia_per_density: self
                .inertia_per_density
                .map(|j| r.matrix() * j * r.matrix().transpose()),
            ..*self
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn unit_cube_inertia_is_one_sixth() {
        let raw = crate::shapes::cuboid(Vector3::new(1.0, 1.0, 1.0)).unwrap();
        let tris = raw.triangles.clone();
        let shift = Vector3::new(3.0, -2.0, 0.5);
        let p: Vec<_> = raw.positions.iter().map(|q| q + shift).collect();
        let m = MassProperties::compute(&p, &tris, true, &Point3::origin());
        assert_eq!(m.kind, CentreKind::Solid);
        assert!((m.volume.unwrap() - 1.0).abs() < 1e-12);
        assert!((m.p_OC - Point3::from(shift)).norm() < 1e-12);
        let j = m.inertia_per_density.unwrap();
        assert!((j - Matrix3::identity() / 6.0).norm() < 1e-12, "{j}");
        let j5 = m.inertia(5.0).unwrap();
        assert!((j5[(0, 0)] - 5.0 / 6.0).abs() < 1e-12);
        assert_eq!(m.inertia(-1.0), None);
        assert!((m.area - 6.0).abs() < 1e-12);
    }

    #[test]
    fn open_mesh_uses_area_centroid() {
        // Two triangles forming a unit square at z = 2.
        let p = [
            Point3::new(0.0, 0.0, 2.0),
            Point3::new(1.0, 0.0, 2.0),
            Point3::new(1.0, 1.0, 2.0),
            Point3::new(0.0, 1.0, 2.0),
        ];
        let m = MassProperties::compute(&p, &[[0, 1, 2], [0, 2, 3]], false, &Point3::origin());
        assert_eq!(m.kind, CentreKind::SurfaceCentroid);
        assert!((m.p_OC - Point3::new(0.5, 0.5, 2.0)).norm() < 1e-12);
        assert_eq!(m.volume, None);
        assert_eq!(m.inertia(1.0), None);
    }
}

#[cfg(all(test, feature = "serde"))]
mod serde_tests {
    use crate::{MeshSurface, RepairOptions, shapes};
    use nalgebra::Vector3;

    #[test]
    fn the_report_is_one_flat_record_and_round_trips() {
        let raw = shapes::cuboid(Vector3::new(0.02, 0.04, 0.06)).unwrap();
        let mesh = MeshSurface::from_raw(raw, &RepairOptions::default()).unwrap();
        let report = *mesh.report();
        let value = serde_json::to_value(report).unwrap();
        let fields = value.as_object().unwrap();
        assert!(!fields.contains_key("bounding_box"));
        let max = &fields["bbox_max"];
        let min = &fields["bbox_min"];
        let size: Vec<f64> = (0..3)
            .map(|i| max[i].as_f64().unwrap() - min[i].as_f64().unwrap())
            .collect();
        assert!((size[2] - 0.06).abs() < 1e-12, "{size:?}");
        assert_eq!(fields["triangles"], 12);
        let back: super::MeshReport = serde_json::from_value(value).unwrap();
        assert_eq!(back, report);
        // A bounding box on its own keeps its own field names.
        let b = serde_json::to_value(report.bounding_box).unwrap();
        assert!(b.get("min").is_some() && b.get("max").is_some());
    }
}
