//! Typed errors: what went wrong and what was expected.

use std::path::PathBuf;

use thiserror::Error;

/// Why a mesh could not be loaded or repaired into a [`MeshSurface`](crate::MeshSurface).
#[derive(Debug, Clone, PartialEq, Error)]
#[non_exhaustive]
pub enum MeshError {
    /// The file does not exist.
    #[error("mesh file {path:?} not found: expected an existing .obj or .stl file")]
    FileNotFound {
        /// The path that was asked for.
        path: PathBuf,
    },
    /// The file exists but could not be read.
    #[error("could not read mesh file {path:?}: {message}")]
    Io {
        /// The path that was asked for.
        path: PathBuf,
        /// The operating system's reason.
        message: String,
    },
    /// The file's extension names no format this crate reads.
    #[error("unsupported mesh format {extension:?} for {path:?}: expected .obj or .stl")]
    UnsupportedFormat {
        /// The path that was asked for.
        path: PathBuf,
        /// Its extension (empty when it has none).
        extension: String,
    },
    /// The file is not valid OBJ or STL.
    #[error("parse error in {format} data at line {}: {message}", line.map_or_else(|| "?".to_string(), |l| l.to_string()))]
    Parse {
        /// `"OBJ"`, `"ASCII STL"` or `"binary STL"`.
        format: &'static str,
        /// 1-based line of the offending text (ASCII formats), `None` when the format has no
        /// lines (binary STL) or the line could not be located.
        line: Option<usize>,
        /// What the parser found and expected.
        message: String,
    },
    /// The data holds no triangles (only points, lines or nothing).
    #[error("mesh has no triangles: expected at least one face")]
    NoTriangles,
    /// A vertex has a NaN or infinite coordinate.
    #[error("vertex {vertex} is not finite ({p:?}){}: expected finite coordinates in metres", line.map_or_else(String::new, |l| format!(" at line {l}")))]
    NonFiniteVertex {
        /// 0-based vertex index in the loaded data.
        vertex: usize,
        /// The offending coordinates.
        p: [f64; 3],
        /// 1-based line in the source file, when known.
        line: Option<usize>,
    },
    /// A triangle refers to a vertex that does not exist.
    #[error(
        "triangle {triangle} refers to vertex {index}, but there are only {vertex_count} vertices"
    )]
    IndexOutOfRange {
        /// 0-based triangle index.
        triangle: usize,
        /// The bad vertex index.
        index: u32,
        /// Number of vertices available.
        vertex_count: usize,
    },
    /// Every triangle has zero area after welding (a repeated vertex, or collinear), or cancels
    /// an oppositely wound copy of itself: nothing is left to query.
    #[error(
        "all {triangles} triangles are degenerate or cancel out after welding within {tolerance} m: expected at least one with positive area"
    )]
    AllDegenerate {
        /// How many triangles the input had.
        triangles: usize,
        /// The absolute weld tolerance used (m).
        tolerance: f64,
    },
    /// The unit scale is not a positive finite number.
    #[error(
        "unit scale must be positive and finite, got {scale} (use 0.0254 for inches, 0.001 for millimetres)"
    )]
    InvalidScale {
        /// The scale given.
        scale: f64,
    },
    /// The relative weld tolerance is not in `[0, 0.1]`.
    #[error("relative weld tolerance must be finite and in [0, 0.1], got {tolerance}")]
    InvalidTolerance {
        /// The tolerance given.
        tolerance: f64,
    },
    /// The mesh has more vertices than a `u32` index can address.
    #[error("mesh has {vertices} vertices, more than the {max} that u32 indices address")]
    TooLarge {
        /// Vertex count.
        vertices: usize,
        /// The limit.
        max: usize,
    },
}

/// Why a query on a [`MeshSurface`](crate::MeshSurface) could not be answered.
#[derive(Debug, Clone, PartialEq, Error)]
#[non_exhaustive]
pub enum QueryError {
    /// A query point has a NaN or infinite coordinate.
    #[error("query point must be finite, got {p:?}")]
    NonFinitePoint {
        /// The offending point (m, frame O).
        p: [f64; 3],
    },
    /// A ray direction is zero, NaN or infinite.
    #[error("ray direction must be finite and non-zero, got {d:?}")]
    InvalidDirection {
        /// The offending direction (frame O).
        d: [f64; 3],
    },
    /// A maximum distance is negative or NaN.
    #[error("maximum ray distance must be >= 0 (infinity allowed), got {max_distance}")]
    InvalidMaxDistance {
        /// The value given (m).
        max_distance: f64,
    },
    /// A batch query was given an output slice of another length than its inputs.
    #[error("{origins} ray origins need as many hit slots, got {hits}")]
    LengthMismatch {
        /// Rays given.
        origins: usize,
        /// Output slots given.
        hits: usize,
    },
    /// Inside/outside has no meaning on a mesh that does not enclose a volume.
    #[error(
        "point containment needs a closed mesh, but this one has {boundary_edges} boundary edges and {inconsistent_edges} inconsistently oriented edges"
    )]
    OpenMesh {
        /// Edges used by exactly one triangle.
        boundary_edges: usize,
        /// Edges whose triangles do not traverse them equally often in both directions.
        inconsistent_edges: usize,
    },
    /// No resting pose on a table: the centre of mass is outside the vertices' hull, or the
    /// toppling walk did not end.
    #[error("no resting pose: {reason}")]
    NoRestingPose {
        /// What went wrong, with the values involved.
        reason: String,
    },
}

/// Why a sampler could not run.
#[derive(Debug, Clone, PartialEq, Error)]
#[non_exhaustive]
pub enum SampleError {
    /// More distinct vertices were asked for than the mesh has.
    #[error("asked for {requested} distinct vertices but the mesh has only {available}")]
    TooFewVertices {
        /// Samples asked for.
        requested: usize,
        /// Vertices available.
        available: usize,
    },
    /// A pair sampler was given fewer than two samples.
    #[error("pair sampling needs at least 2 surface samples, got {got}")]
    TooFewSamples {
        /// Samples given.
        got: usize,
    },
    /// A parameter is out of its documented range.
    #[error("invalid sampler parameter {name} = {value}: expected {expected}")]
    InvalidParameter {
        /// The parameter's name.
        name: &'static str,
        /// The value given.
        value: f64,
        /// The valid range, in words.
        expected: &'static str,
    },
}

/// Why a procedural shape could not be built.
#[derive(Debug, Clone, PartialEq, Error)]
#[non_exhaustive]
pub enum ShapeError {
    /// A dimension or count is out of range.
    #[error("invalid shape parameter {name} = {value}: expected {expected}")]
    InvalidParameter {
        /// The parameter's name.
        name: &'static str,
        /// The value given.
        value: f64,
        /// The valid range, in words.
        expected: &'static str,
    },
}
