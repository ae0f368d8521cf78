//! The repaired, queryable mesh: projection, ray casting, containment.

use std::path::Path;
use std::sync::OnceLock;

use friction_cone::{Surface, SurfaceError, SurfacePoint};
use nalgebra::{Isometry3, Point3, Unit, Vector3};

use crate::bvh::{Bvh, Location, PACKET};
use crate::error::{MeshError, QueryError};
use crate::load::{LoadOptions, load_raw};
use crate::raw::RawMesh;
use crate::repair::{RepairCounts, RepairOptions, repair, signed_volume};
use crate::report::{BoundingBox, MassProperties, MeshReport};
use crate::sampling::AliasTable;
use crate::topology::Topology;

/// Which part of a triangle a closest point lies on.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub enum Feature {
    /// The interior of the triangle: the normal is the face normal.
    Face,
    /// The edge between these two mesh vertices: the normal is the edge's pseudo-normal.
    Edge([u32; 2]),
    /// This mesh vertex: the normal is the vertex's angle-weighted pseudo-normal.
    Vertex(u32),
}

/// The closest surface point to a query point.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct Projection {
    /// The closest point on the surface (m, frame O).
    pub p_OS: Point3<f64>,
    /// Index of the triangle it lies on.
    pub triangle: usize,
    /// Face, edge or vertex of that triangle.
    pub feature: Feature,
    /// Outward unit normal at `p_OS` (frame O): the face normal on a face, the angle-weighted
    /// pseudo-normal (Baerentzen and Aanaes 2005) on an edge or a vertex.
    pub n_out_O: Unit<Vector3<f64>>,
    /// Distance from the query to the surface (m), signed by the side of the surface it is
    /// on: negative behind the outward normal (inside, for a closed mesh), zero on it.
    pub signed_distance: f64,
}

impl Projection {
    /// Unsigned distance from the query point (m).
    pub fn distance(&self) -> f64 {
        self.signed_distance.abs()
    }

    /// The point and normal as friction-cone's [`SurfacePoint`].
    pub fn surface_point(&self) -> SurfacePoint {
        SurfacePoint {
            p_OS: self.p_OS,
            n_out_O: self.n_out_O,
        }
    }
}

/// Where a ray first meets the surface.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct RayHit {
    /// The hit point (m, frame O).
    pub p_OH: Point3<f64>,
    /// Distance from the ray origin along the (normalised) direction (m).
    pub distance: f64,
    /// Index of the triangle hit.
    pub triangle: usize,
    /// Outward unit face normal of that triangle (frame O), whichever side the ray came from.
    pub n_out_O: Unit<Vector3<f64>>,
    /// Whether the ray hit the outside of the face (direction against the outward normal);
    /// false when it hit from inside.
    pub entering: bool,
}

/// A repaired triangle mesh of an object, in its frame O, ready for fast queries.
///
/// Built by [`MeshSurface::load`] or [`MeshSurface::from_raw`], which repair the input and
/// describe the result in a [`MeshReport`]. Queries run on one compact BVH owned by the crate,
/// built on the first query (loading and repair do not need it); all inputs and outputs are
/// nalgebra types in metres. Implements friction-cone's [`Surface`].
#[derive(Clone)]
pub struct MeshSurface {
    vertices: Vec<Point3<f64>>,
    triangles: Vec<[u32; 3]>,
    colors: Option<Vec<[f64; 3]>>,
    face_normals: Vec<Unit<Vector3<f64>>>,
    areas: Vec<f64>,
    /// Walker alias table over `areas`, for O(1) area-weighted triangle choice.
    alias: AliasTable,
    vertex_normals: Vec<Unit<Vector3<f64>>>,
    /// Per triangle, the pseudo-normal of local edge 0 = (v0, v1), 1 = (v1, v2), 2 = (v2, v0).
    edge_normals: Vec<[Unit<Vector3<f64>>; 3]>,
    report: MeshReport,
    mass: MassProperties,
    /// Built on the first query: loading and repair (and reports, sampling) do not need it.
    bvh: OnceLock<Bvh>,
}

impl std::fmt::Debug for MeshSurface {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("MeshSurface")
            .field("report", &self.report)
            .field("mass", &self.mass)
            .finish_non_exhaustive()
    }
}

fn unit_or(v: Vector3<f64>, fallback: Unit<Vector3<f64>>) -> Unit<Vector3<f64>> {
    Unit::try_new(v, f64::MIN_POSITIVE).unwrap_or(fallback)
}

fn check_point(p: &Point3<f64>) -> Result<(), QueryError> {
    if p.iter().all(|c| c.is_finite()) {
        Ok(())
    } else {
        Err(QueryError::NonFinitePoint { p: (*p).into() })
    }
}

/// `d` scaled to unit length, or why it cannot be.
fn unit_direction(d: &Vector3<f64>) -> Result<Vector3<f64>, QueryError> {
    let norm = d.norm();
    if !(norm.is_finite() && norm > 0.0) {
        return Err(QueryError::InvalidDirection { d: (*d).into() });
    }
    Ok(d / norm)
}

/// A ray's reach must be at least 0 (infinity allowed).
fn check_max_distance(max_distance: f64) -> Result<(), QueryError> {
    if max_distance.is_nan() || max_distance < 0.0 {
        return Err(QueryError::InvalidMaxDistance { max_distance });
    }
    Ok(())
}

impl MeshSurface {
    /// Loads an OBJ or STL file and repairs it.
    ///
    /// # Errors
    /// Any [`MeshError`]: missing file, unsupported format, parse error (with line), no
    /// triangles, non-finite coordinates, all triangles degenerate, bad options.
    pub fn load(
        path: impl AsRef<Path>,
        load: &LoadOptions,
        repair: &RepairOptions,
    ) -> Result<Self, MeshError> {
        Self::from_raw(load_raw(path, load)?, repair)
    }

    /// Repairs raw triangles: weld, drop degenerate and duplicate triangles, orient
    /// consistently, flip if the signed volume is negative; then builds the query structures.
    ///
    /// # Errors
    /// [`MeshError::NoTriangles`], [`MeshError::IndexOutOfRange`],
    /// [`MeshError::NonFiniteVertex`], [`MeshError::AllDegenerate`],
    /// [`MeshError::InvalidTolerance`].
    ///
    /// ```
    /// use mesh_sampling::{shapes, MeshSurface, RepairOptions};
    /// // An icosphere whose triangles each have their own vertices and reversed winding.
    /// let raw = shapes::icosphere(0.05, 2)?.unwelded().flipped();
    /// let mesh = MeshSurface::from_raw(raw, &RepairOptions::default())?;
    /// let r = mesh.report();
    /// assert_eq!(r.vertices, 162);
    /// assert!(r.flipped && r.closed && r.signed_volume > 0.0);
    /// # Ok::<(), Box<dyn std::error::Error>>(())
    /// ```
    pub fn from_raw(raw: RawMesh, options: &RepairOptions) -> Result<Self, MeshError> {
        let repaired = repair(raw, options)?;
        Self::build(
            repaired.positions,
            repaired.triangles,
            repaired.colors,
            repaired.counts,
            &repaired.topology,
        )
    }

    fn build(
        vertices: Vec<Point3<f64>>,
        triangles: Vec<[u32; 3]>,
        colors: Option<Vec<[f64; 3]>>,
        counts: RepairCounts,
        topo: &Topology,
    ) -> Result<Self, MeshError> {
        let mut face_normals = Vec::with_capacity(triangles.len());
        let mut areas = Vec::with_capacity(triangles.len());
        let mut total = 0.0;
        let mut vertex_sum = vec![Vector3::zeros(); vertices.len()];
        for t in &triangles {
            let [a, b, c] = t.map(|i| vertices[i as usize]);
            let cross = (b - a).cross(&(c - a));
            let area = cross.norm() / 2.0;
            let n = unit_or(cross, Vector3::z_axis());
            face_normals.push(n);
            areas.push(area);
            total += area;
            for k in 0..3 {
                let p = [a, b, c][k];
                let e1 = [a, b, c][(k + 1) % 3] - p;
                let e2 = [a, b, c][(k + 2) % 3] - p;
                let angle = e1.angle(&e2);
                vertex_sum[t[k] as usize] += n.into_inner() * angle;
            }
        }
        let edges = topo.counts();
        let components = topo.components(triangles.len());

        let mut edge_normals: Vec<[Unit<Vector3<f64>>; 3]> =
            face_normals.iter().map(|n| [*n; 3]).collect();
        for g in topo.edge_groups() {
            if g.len() < 2 {
                continue;
            }
            let sum: Vector3<f64> = g
                .iter()
                .map(|u| face_normals[u.triangle as usize].into_inner())
                .sum();
            for u in g {
                let own = face_normals[u.triangle as usize];
                edge_normals[u.triangle as usize][u.local as usize] = unit_or(sum, own);
            }
        }
        // A vertex whose incident normals cancel (sheets meeting back to back) falls back to
        // the normal of its first face.
        let mut first_face = vec![Vector3::z_axis(); vertices.len()];
        for (t, tri) in triangles.iter().enumerate().rev() {
            for &i in tri {
                first_face[i as usize] = face_normals[t];
            }
        }
        let vertex_normals = vertex_sum
            .into_iter()
            .zip(first_face)
            .map(|(s, f)| unit_or(s, f))
            .collect();

        let bounding_box =
            BoundingBox::of_points(vertices.iter().copied()).ok_or(MeshError::NoTriangles)?;
        let closed = edges.boundary == 0 && edges.inconsistent == 0;
        let centre = bounding_box.centre();
        let report = MeshReport {
            input_vertices: counts.input_vertices,
            input_triangles: counts.input_triangles,
            welded_vertices: counts.welded_vertices,
            unreferenced_vertices: counts.unreferenced_vertices,
            degenerate_triangles: counts.degenerate_triangles,
            duplicate_triangles: counts.duplicate_triangles,
            reoriented_triangles: counts.reoriented_triangles,
            flipped: counts.flipped,
            weld_tolerance: counts.weld_tolerance_m,
            vertices: vertices.len(),
            triangles: triangles.len(),
            edges: edges.edges,
            boundary_edges: edges.boundary,
            non_manifold_edges: edges.non_manifold,
            inconsistent_edges: edges.inconsistent,
            components,
            closed,
            signed_volume: signed_volume(&vertices, &triangles, &centre),
            surface_area: total,
            bounding_box,
        };
        let mass = MassProperties::compute(&vertices, &triangles, closed, &centre);
        let bvh = OnceLock::new();
        let alias = AliasTable::new(&areas);
        Ok(Self {
            vertices,
            triangles,
            colors,
            face_normals,
            areas,
            alias,
            vertex_normals,
            edge_normals,
            report,
            mass,
            bvh,
        })
    }

    fn bvh(&self) -> &Bvh {
        self.bvh
            .get_or_init(|| Bvh::new(&self.vertices, &self.triangles))
    }

    /// What repair did and what the mesh is like now.
    pub fn report(&self) -> &MeshReport {
        &self.report
    }

    /// Centre of mass (solid, when closed) or area centroid (open), volume and inertia.
    pub fn mass_properties(&self) -> &MassProperties {
        &self.mass
    }

    /// Whether the mesh bounds a volume (see [`MeshReport::closed`]).
    pub fn is_closed(&self) -> bool {
        self.report.closed
    }

    /// Vertex positions (m, frame O).
    pub fn vertices(&self) -> &[Point3<f64>] {
        &self.vertices
    }

    /// Triangles as vertex indices, counter-clockwise seen from outside.
    pub fn triangles(&self) -> &[[u32; 3]] {
        &self.triangles
    }

    /// Per-vertex RGB colours in `[0, 1]`, when the file had them.
    pub fn vertex_colors(&self) -> Option<&[[f64; 3]]> {
        self.colors.as_deref()
    }

    /// Outward unit face normals (frame O), one per triangle.
    pub fn face_normals(&self) -> &[Unit<Vector3<f64>>] {
        &self.face_normals
    }

    /// Outward angle-weighted unit vertex normals (frame O), one per vertex.
    pub fn vertex_normals(&self) -> &[Unit<Vector3<f64>>] {
        &self.vertex_normals
    }

    /// Triangle areas (m^2).
    pub fn triangle_areas(&self) -> &[f64] {
        &self.areas
    }

    pub(crate) fn area_alias(&self) -> &AliasTable {
        &self.alias
    }

    /// The lowest z of the mesh (m, frame O): the table height when the object rests on it.
    pub fn lowest_z(&self) -> f64 {
        self.report.bounding_box.min.z
    }

    /// Length of the bounding-box diagonal (m).
    pub fn diagonal(&self) -> f64 {
        self.report.bounding_box.diagonal()
    }

    /// The closest surface point to `p_OQ` (m, frame O), its triangle, feature and outward
    /// normal.
    ///
    /// # Errors
    /// [`QueryError::NonFinitePoint`].
    ///
    /// ```
    /// use mesh_sampling::{shapes, Feature, MeshSurface, RepairOptions};
    /// use nalgebra::{Point3, Vector3};
    /// let cube = MeshSurface::from_raw(shapes::cuboid(Vector3::new(0.1, 0.1, 0.1))?, &RepairOptions::default())?;
    /// let face = cube.project_point(&Point3::new(0.2, 0.01, 0.02))?;
    /// assert!((face.p_OS - Point3::new(0.05, 0.01, 0.02)).norm() < 1e-12);
    /// assert!((face.signed_distance - 0.15).abs() < 1e-12);
    /// assert_eq!(face.n_out_O.x, 1.0);
    /// // Beyond a corner the pseudo-normal is the corner's diagonal.
    /// let corner = cube.project_point(&Point3::new(1.0, 1.0, 1.0))?;
    /// assert!(matches!(corner.feature, Feature::Vertex(_)));
    /// assert!((corner.n_out_O.x - 3f64.sqrt().recip()).abs() < 1e-12);
    /// # Ok::<(), Box<dyn std::error::Error>>(())
    /// ```
    pub fn project_point(&self, p_OQ: &Point3<f64>) -> Result<Projection, QueryError> {
        check_point(p_OQ)?;
        let found = self.bvh().closest_point(p_OQ);
        let t = found.triangle as usize;
        let idx = self.triangles[t];
        let (feature, n_out_O) = match found.location {
            Location::Edge(e) => {
                let e = e as usize;
                (
                    Feature::Edge([idx[e], idx[(e + 1) % 3]]),
                    self.edge_normals[t][e],
                )
            }
            Location::Vertex(v) => {
                let v = idx[v as usize];
                (Feature::Vertex(v), self.vertex_normals[v as usize])
            }
            Location::Face => (Feature::Face, self.face_normals[t]),
        };
        let p_OS = found.point;
        let d = p_OQ - p_OS;
        let dist = d.norm();
        let signed_distance = if d.dot(&n_out_O) < 0.0 { -dist } else { dist };
        Ok(Projection {
            p_OS,
            triangle: t,
            feature,
            n_out_O,
            signed_distance,
        })
    }

    /// The first surface point along the ray from `p_OR` in direction `d_O` (frame O, any
    /// non-zero length) within `max_distance` (m, may be infinite); `None` if it hits nothing.
    /// A ray through an edge or vertex meets its triangles at the same distance; the one
    /// reported is fixed by the mesh alone (the first in the tree's order), not by the path
    /// the query took, so [`Self::cast_parallel_rays`] reports the same one.
    ///
    /// # Errors
    /// [`QueryError::NonFinitePoint`], [`QueryError::InvalidDirection`],
    /// [`QueryError::InvalidMaxDistance`].
    ///
    /// ```
    /// use mesh_sampling::{shapes, MeshSurface, RepairOptions};
    /// use nalgebra::{Point3, Vector3};
    /// let cube = MeshSurface::from_raw(shapes::cuboid(Vector3::new(0.1, 0.1, 0.1))?, &RepairOptions::default())?;
    /// let hit = cube.cast_ray(&Point3::new(-1.0, 0.0, 0.01), &Vector3::new(2.0, 0.0, 0.0), f64::INFINITY)?.unwrap();
    /// assert!((hit.distance - 0.95).abs() < 1e-12);
    /// assert!(hit.entering && hit.n_out_O.x == -1.0);
    /// // From inside, the far wall is hit from behind.
    /// let out = cube.cast_ray(&Point3::origin(), &Vector3::z(), 1.0)?.unwrap();
    /// assert!(!out.entering && (out.p_OH.z - 0.05).abs() < 1e-12);
    /// assert!(cube.cast_ray(&Point3::origin(), &Vector3::z(), 0.01)?.is_none());
    /// # Ok::<(), Box<dyn std::error::Error>>(())
    /// ```
    pub fn cast_ray(
        &self,
        p_OR: &Point3<f64>,
        d_O: &Vector3<f64>,
        max_distance: f64,
    ) -> Result<Option<RayHit>, QueryError> {
        check_point(p_OR)?;
        let dir = unit_direction(d_O)?;
        check_max_distance(max_distance)?;
        Ok(self.cast_unit_ray(p_OR, &dir, max_distance))
    }

    /// [`Self::cast_ray`] for many rays that share the direction `d_O` (frame O, any non-zero
    /// length), cast together: `hits_O[r]` is exactly what `cast_ray(&origins_O[r], d_O,
    /// max_distance)` returns, bit for bit. Rays go through the tree in packets of 32, one
    /// traversal per packet, which pays when the rays are close together: a Baxter pad's 27
    /// closing rays take 9.2 us against 11.2 us one by one on a 3 cm ball of 320 triangles,
    /// 24.7 against 29.0 us on a 12,000-triangle pawn (criterion medians).
    ///
    /// # Errors
    /// Those of [`Self::cast_ray`], for the first origin that is not finite;
    /// [`QueryError::LengthMismatch`] when `hits_O` is not as long as `origins_O`.
    ///
    /// ```
    /// use mesh_sampling::{shapes, MeshSurface, RepairOptions};
    /// use nalgebra::{Point3, Vector3};
    /// let cube = MeshSurface::from_raw(shapes::cuboid(Vector3::new(0.1, 0.1, 0.1))?, &RepairOptions::default())?;
    /// // Three rays along +x: two meet the face at x = -0.05, the third passes above the cube.
    /// let origins = [0.0, 0.04, 0.06].map(|z| Point3::new(-1.0, 0.01, z));
    /// let mut hits = [None; 3];
    /// cube.cast_parallel_rays(&origins, &Vector3::x(), f64::INFINITY, &mut hits)?;
    /// assert!((hits[1].unwrap().distance - 0.95).abs() < 1e-12);
    /// assert!(hits[2].is_none());
    /// assert_eq!(hits[0], cube.cast_ray(&origins[0], &Vector3::x(), f64::INFINITY)?);
    /// # Ok::<(), Box<dyn std::error::Error>>(())
    /// ```
    pub fn cast_parallel_rays(
        &self,
        origins_O: &[Point3<f64>],
        d_O: &Vector3<f64>,
        max_distance: f64,
        hits_O: &mut [Option<RayHit>],
    ) -> Result<(), QueryError> {
        if hits_O.len() != origins_O.len() {
            return Err(QueryError::LengthMismatch {
                origins: origins_O.len(),
                hits: hits_O.len(),
            });
        }
        origins_O.iter().try_for_each(check_point)?;
        let dir = unit_direction(d_O)?;
        check_max_distance(max_distance)?;
        let mut found = [None; PACKET];
        for (origins, hits) in origins_O.chunks(PACKET).zip(hits_O.chunks_mut(PACKET)) {
            let found = &mut found[..origins.len()];
            self.bvh().cast_parallel(origins, &dir, max_distance, found);
            for ((hit, found), p_OR) in hits.iter_mut().zip(found.iter()).zip(origins) {
                *hit = found.map(|(tri, distance)| self.ray_hit(p_OR, &dir, tri, distance));
            }
        }
        Ok(())
    }

    /// Ray cast with a checked origin and unit direction.
    pub(crate) fn cast_unit_ray(
        &self,
        p_OR: &Point3<f64>,
        dir: &Vector3<f64>,
        max_distance: f64,
    ) -> Option<RayHit> {
        let (tri, distance) = self.bvh().cast_ray(p_OR, dir, max_distance)?;
        Some(self.ray_hit(p_OR, dir, tri, distance))
    }

    /// The hit of the ray from `p_OR` along the unit `dir` on triangle `tri` at `distance`.
    fn ray_hit(&self, p_OR: &Point3<f64>, dir: &Vector3<f64>, tri: u32, distance: f64) -> RayHit {
        let t = tri as usize;
        let n_out_O = self.face_normals[t];
        RayHit {
            p_OH: p_OR + dir * distance,
            distance,
            triangle: t,
            n_out_O,
            entering: n_out_O.dot(dir) < 0.0,
        }
    }

    /// Whether `p_OQ` (m, frame O) is inside the closed mesh (points on the surface count as
    /// inside). Uses the sign of the angle-weighted pseudo-normal at the closest point, which is
    /// exact for closed, consistently oriented meshes.
    ///
    /// # Errors
    /// [`QueryError::OpenMesh`] when the mesh does not bound a volume,
    /// [`QueryError::NonFinitePoint`].
    ///
    /// ```
    /// use mesh_sampling::{shapes, MeshSurface, QueryError, RepairOptions};
    /// use nalgebra::Point3;
    /// let ball = MeshSurface::from_raw(shapes::icosphere(0.05, 3)?, &RepairOptions::default())?;
    /// assert!(ball.contains_point(&Point3::new(0.0, 0.0, 0.04))?);
    /// assert!(!ball.contains_point(&Point3::new(0.0, 0.0, 0.06))?);
    /// # Ok::<(), Box<dyn std::error::Error>>(())
    /// ```
    pub fn contains_point(&self, p_OQ: &Point3<f64>) -> Result<bool, QueryError> {
        if !self.report.closed {
            return Err(QueryError::OpenMesh {
                boundary_edges: self.report.boundary_edges,
                inconsistent_edges: self.report.inconsistent_edges,
            });
        }
        Ok(self.project_point(p_OQ)?.signed_distance <= 0.0)
    }

    /// The same surface after the object moves by `X_AO` (everything re-expressed in frame A).
    /// The repair counts are kept; box, volume and mass properties follow the motion.
    pub fn transformed(&self, X_AO: &Isometry3<f64>) -> Self {
        let vertices: Vec<Point3<f64>> = self.vertices.iter().map(|p| X_AO * p).collect();
        let rot = |n: &Unit<Vector3<f64>>| X_AO.rotation * *n;
        let bounding_box =
            BoundingBox::of_points(vertices.iter().copied()).unwrap_or(self.report.bounding_box);
        let report = MeshReport {
            bounding_box,
            signed_volume: signed_volume(&vertices, &self.triangles, &bounding_box.centre()),
            ..self.report
        };
        let bvh = OnceLock::new();
        Self {
            triangles: self.triangles.clone(),
            colors: self.colors.clone(),
            face_normals: self.face_normals.iter().map(rot).collect(),
            areas: self.areas.clone(),
            alias: self.alias.clone(),
            vertex_normals: self.vertex_normals.iter().map(rot).collect(),
            edge_normals: self
                .edge_normals
                .iter()
                .map(|e| [rot(&e[0]), rot(&e[1]), rot(&e[2])])
                .collect(),
            report,
            mass: self.mass.transformed(X_AO),
            bvh,
            vertices,
        }
    }
}

impl Surface for MeshSurface {
    fn project(&self, p_OQ: &Point3<f64>) -> Result<SurfacePoint, SurfaceError> {
        self.project_point(p_OQ)
            .map(|p| p.surface_point())
            .map_err(|_| SurfaceError::NonFiniteQuery { p: (*p_OQ).into() })
    }

    fn max_distance_from(&self, p_OC: &Point3<f64>) -> f64 {
        // A convex function peaks at a vertex of each triangle.
        self.vertices
            .iter()
            .map(|v| (v - p_OC).norm())
            .fold(0.0, f64::max)
    }
}
