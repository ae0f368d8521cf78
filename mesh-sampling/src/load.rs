//! Reading OBJ (via `tobj`) and STL (via `stl_io`) into a [`RawMesh`].

use std::borrow::Cow;
use std::io::{BufRead, Cursor, Read};
use std::path::Path;

use nalgebra::Point3;

use crate::error::MeshError;
use crate::raw::RawMesh;

/// A mesh file format this crate reads.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[non_exhaustive]
pub enum MeshFormat {
    /// Wavefront OBJ: polygons are fan-triangulated, `.mtl` files are never read.
    Obj,
    /// STL, ASCII or binary (told apart by content, not by the header word `solid`).
    Stl,
}

impl MeshFormat {
    /// The format a path's extension names (case-insensitive), if any.
    ///
    /// ```
    /// use mesh_sampling::MeshFormat;
    /// assert_eq!(MeshFormat::from_path("parts/Bracket.STL"), Some(MeshFormat::Stl));
    /// assert_eq!(MeshFormat::from_path("robot.urdf"), None);
    /// ```
    pub fn from_path(path: impl AsRef<Path>) -> Option<Self> {
        let ext = path.as_ref().extension()?.to_str()?.to_ascii_lowercase();
        match ext.as_str() {
            "obj" => Some(Self::Obj),
            "stl" => Some(Self::Stl),
            _ => None,
        }
    }
}

/// How to read a mesh file.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct LoadOptions {
    /// Metres per file unit: 1 for files in metres, 0.0254 for inches, 0.001 for millimetres.
    /// Never guessed: a file's units are not in the file.
    pub scale: f64,
    /// Read as this format regardless of the extension.
    pub format: Option<MeshFormat>,
}

impl Default for LoadOptions {
    fn default() -> Self {
        Self {
            scale: 1.0,
            format: None,
        }
    }
}

impl LoadOptions {
    /// Files in metres, format from the extension.
    pub fn new() -> Self {
        Self::default()
    }

    /// Metres per file unit (0.0254 for inches).
    pub fn with_scale(mut self, scale: f64) -> Self {
        self.scale = scale;
        self
    }

    /// Force a format instead of reading it from the extension.
    pub fn with_format(mut self, format: MeshFormat) -> Self {
        self.format = Some(format);
        self
    }

    fn check(&self) -> Result<(), MeshError> {
        if self.scale.is_finite() && self.scale > 0.0 {
            Ok(())
        } else {
            Err(MeshError::InvalidScale { scale: self.scale })
        }
    }
}

/// Reads a mesh file into unrepaired triangles (m, frame O of the file).
///
/// # Errors
/// [`MeshError::FileNotFound`], [`MeshError::Io`], [`MeshError::UnsupportedFormat`], and
/// everything [`read_obj`] and [`read_stl`] return.
pub fn load_raw(path: impl AsRef<Path>, options: &LoadOptions) -> Result<RawMesh, MeshError> {
    let path = path.as_ref();
    options.check()?;
    let format = match options.format.or_else(|| MeshFormat::from_path(path)) {
        Some(f) => f,
        None => {
            return Err(MeshError::UnsupportedFormat {
                path: path.to_path_buf(),
                extension: path
                    .extension()
                    .map(|e| e.to_string_lossy().into_owned())
                    .unwrap_or_default(),
            });
        }
    };
    let data = std::fs::read(path).map_err(|e| {
        if e.kind() == std::io::ErrorKind::NotFound {
            MeshError::FileNotFound {
                path: path.to_path_buf(),
            }
        } else {
            MeshError::Io {
                path: path.to_path_buf(),
                message: e.to_string(),
            }
        }
    })?;
    match format {
        MeshFormat::Obj => read_obj(&data, options),
        MeshFormat::Stl => read_stl(&data, options),
    }
}

/// A `BufRead` over a byte slice that remembers where the last line started, so a parse error
/// can be given a line number without counting lines on the happy path.
struct TrackedSlice<'a> {
    data: &'a [u8],
    pos: usize,
    last_start: usize,
}

impl Read for TrackedSlice<'_> {
    fn read(&mut self, buf: &mut [u8]) -> std::io::Result<usize> {
        let n = buf.len().min(self.data.len() - self.pos);
        buf[..n].copy_from_slice(&self.data[self.pos..self.pos + n]);
        self.consume(n);
        Ok(n)
    }
}

impl BufRead for TrackedSlice<'_> {
    fn fill_buf(&mut self) -> std::io::Result<&[u8]> {
        Ok(&self.data[self.pos..])
    }

    fn consume(&mut self, amt: usize) {
        self.last_start = self.pos;
        self.pos = (self.pos + amt).min(self.data.len());
    }
}

fn line_of_offset(data: &[u8], offset: usize) -> usize {
    data[..offset.min(data.len())]
        .iter()
        .filter(|&&b| b == b'\n')
        .count()
        + 1
}

/// Parses Wavefront OBJ data (positions in file units, multiplied by `options.scale`).
///
/// Polygons of any arity are fan-triangulated, `v x y z r g b` colours are kept, `mtllib` files
/// are never opened (a missing `.mtl` is not an error: materials do not matter for grasping),
/// points and lines are ignored. Several objects or groups become one mesh.
///
/// # Errors
/// [`MeshError::Parse`] with the 1-based line, [`MeshError::NoTriangles`],
/// [`MeshError::NonFiniteVertex`] with the line, [`MeshError::InvalidScale`].
///
/// ```
/// use mesh_sampling::{read_obj, LoadOptions};
/// let quad = b"v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nf 1 2 3 4\n";
/// let raw = read_obj(quad, &LoadOptions::new().with_scale(0.001))?; // millimetres
/// assert_eq!(raw.triangles.len(), 2);
/// assert_eq!(raw.positions[2].x, 0.001);
///
/// let err = read_obj(b"v 0 0 0\nv 1 zero 0\n", &LoadOptions::new()).unwrap_err();
/// assert!(err.to_string().contains("line 2"));
/// # Ok::<(), mesh_sampling::MeshError>(())
/// ```
pub fn read_obj(data: &[u8], options: &LoadOptions) -> Result<RawMesh, MeshError> {
    options.check()?;
    // tobj's optional `merging`/`reordering` features add fields: keep the struct update so
    // this compiles whichever features another crate turns on.
    #[allow(clippy::needless_update)]
    let tobj_options = tobj::LoadOptions {
        single_index: false,
        triangulate: true,
        ignore_points: true,
        ignore_lines: true,
        ..Default::default()
    };
    let parse = |text: &[u8]| {
        let mut reader = TrackedSlice {
            data: text,
            pos: 0,
            last_start: 0,
        };
        let result = tobj::load_obj_buf(&mut reader, &tobj_options, |_| {
            Err(tobj::LoadError::OpenFileFailed)
        });
        result.map_err(|e| (e, reader.last_start))
    };
    // Normals and texture coordinates are a third of a typical file's numbers and unused
    // here; without them tobj ignores the face indices that refer to them.
    let stripped = strip_normals_and_texcoords(data);
    let models = match parse(stripped.as_deref().unwrap_or(data)) {
        Ok((models, _materials)) => models,
        Err((e, last_start)) => {
            // Report against the original text so line numbers are the file's.
            return Err(match &stripped {
                None => obj_error(data, last_start, e),
                Some(text) => match parse(data) {
                    Err((e0, start0)) => obj_error(data, start0, e0),
                    Ok(_) => obj_error(text, last_start, e),
                },
            });
        }
    };

    let mut raw = RawMesh::default();
    for model in models {
        let m = model.mesh;
        let positions: Vec<Point3<f64>> = m
            .positions
            .chunks_exact(3)
            .map(|c| Point3::new(c[0], c[1], c[2]) * options.scale)
            .collect();
        let colors = (m.vertex_color.len() == m.positions.len() && !m.vertex_color.is_empty())
            .then(|| {
                m.vertex_color
                    .chunks_exact(3)
                    .map(|c| [c[0], c[1], c[2]])
                    .collect()
            });
        let triangles = m
            .indices
            .chunks_exact(3)
            .map(|c| [c[0], c[1], c[2]])
            .collect();
        raw.append(RawMesh {
            positions,
            triangles,
            colors,
        });
    }
    if raw.triangles.is_empty() {
        return Err(MeshError::NoTriangles);
    }
    if let Some(vertex) = raw.positions.iter().position(|p| !is_finite(p)) {
        // tobj renumbers vertices per object, so find the offending `v` line in the text.
        let (file_vertex, line, p) = first_non_finite_obj_vertex(data, options.scale).unwrap_or((
            vertex,
            None,
            raw.positions[vertex].into(),
        ));
        return Err(MeshError::NonFiniteVertex {
            vertex: file_vertex,
            p,
            line,
        });
    }
    Ok(raw)
}

/// The OBJ text without `vn` and `vt` lines, or `None` when it has none.
fn strip_normals_and_texcoords(data: &[u8]) -> Option<Vec<u8>> {
    let mut out = Vec::with_capacity(data.len());
    let mut rest = data;
    let mut stripped = false;
    while !rest.is_empty() {
        let start = out.len();
        // `read_until` on a slice finds the newline with std's fast memchr.
        if rest.read_until(b'\n', &mut out).is_err() {
            return None;
        }
        let line = trimmed_start(&out[start..]);
        if line.len() > 2
            && line[0] == b'v'
            && (line[1] == b'n' || line[1] == b't')
            && line[2].is_ascii_whitespace()
        {
            out.truncate(start);
            stripped = true;
        }
    }
    stripped.then_some(out)
}

fn is_finite(p: &Point3<f64>) -> bool {
    p.iter().all(|v| v.is_finite())
}

fn obj_error(data: &[u8], last_start: usize, e: tobj::LoadError) -> MeshError {
    use tobj::LoadError as L;
    let (line, message) = match e {
        // tobj checks face indices only when an object ends, so the failing line is not the
        // one it stopped at: find the face itself.
        L::FaceVertexOutOfBounds
        | L::FaceNormalOutOfBounds
        | L::FaceTexCoordOutOfBounds
        | L::FaceColorOutOfBounds => {
            let line = first_out_of_range_face(data);
            let message = match e {
                L::FaceColorOutOfBounds => {
                    "some `v` lines carry colours and others do not: expected all or none"
                        .to_string()
                }
                _ => format!("{e}: expected indices between 1 and the number of vertices so far"),
            };
            (line, message)
        }
        L::ReadError => (
            Some(line_of_offset(data, last_start)),
            "not valid UTF-8 text: expected an ASCII/UTF-8 OBJ file".to_string(),
        ),
        other => (Some(line_of_offset(data, last_start)), other.to_string()),
    };
    MeshError::Parse {
        format: "OBJ",
        line,
        message,
    }
}

/// The line of the first face whose vertex index is out of range (positive or negative).
fn first_out_of_range_face(data: &[u8]) -> Option<usize> {
    let text = String::from_utf8_lossy(data);
    let (mut nv, mut nvt, mut nvn) = (0i64, 0i64, 0i64);
    for (k, line) in text.lines().enumerate() {
        let mut words = line.split_whitespace();
        match words.next() {
            Some("v") => nv += 1,
            Some("vt") => nvt += 1,
            Some("vn") => nvn += 1,
            Some("f") => {
                for w in words {
                    for (slot, s) in w.split('/').enumerate() {
                        if s.is_empty() {
                            continue;
                        }
                        let count = [nv, nvt, nvn].get(slot).copied().unwrap_or(0);
                        let Ok(i) = s.parse::<i64>() else {
                            return Some(k + 1);
                        };
                        let ok = (i > 0 && i <= count) || (i < 0 && -i <= count);
                        if !ok {
                            return Some(k + 1);
                        }
                    }
                }
            }
            _ => {}
        }
    }
    None
}

/// `(0-based vertex index, 1-based line, scaled coordinates)` of the first non-finite `v` line.
fn first_non_finite_obj_vertex(
    data: &[u8],
    scale: f64,
) -> Option<(usize, Option<usize>, [f64; 3])> {
    let text = String::from_utf8_lossy(data);
    let mut vertex = 0;
    for (k, line) in text.lines().enumerate() {
        let mut words = line.split_whitespace();
        if words.next() != Some("v") {
            continue;
        }
        let mut p = [0.0; 3];
        for c in &mut p {
            *c = words
                .next()
                .and_then(|w| w.parse::<f64>().ok())
                .unwrap_or(f64::NAN)
                * scale;
        }
        if p.iter().any(|v| !v.is_finite()) {
            return Some((vertex, Some(k + 1), p));
        }
        vertex += 1;
    }
    None
}

/// Parses STL data, ASCII or binary (positions in file units, multiplied by `options.scale`).
///
/// Binary files are recognised by their size (`84 + 50 n` bytes), so binary files whose
/// header starts with `solid` (common from CAD exporters) load too. Every triangle gets its own
/// three vertices, as in the file; [`MeshSurface::from_raw`](crate::MeshSurface::from_raw)
/// welds them.
///
/// # Errors
/// [`MeshError::Parse`] (with the line for ASCII), [`MeshError::NoTriangles`],
/// [`MeshError::NonFiniteVertex`], [`MeshError::InvalidScale`].
///
/// ```
/// use mesh_sampling::{read_stl, LoadOptions};
/// let stl = b"solid t\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 0 0\n\
///             vertex 0 1 0\nendloop\nendfacet\nendsolid t\n";
/// let raw = read_stl(stl, &LoadOptions::new().with_scale(0.0254))?; // inches
/// assert_eq!(raw.triangles.len(), 1);
/// assert!((raw.positions[1].x - 0.0254).abs() < 1e-12);
/// # Ok::<(), mesh_sampling::MeshError>(())
/// ```
pub fn read_stl(data: &[u8], options: &LoadOptions) -> Result<RawMesh, MeshError> {
    options.check()?;
    let binary_by_size = data.len() >= 84 && {
        let n = u32::from_le_bytes([data[80], data[81], data[82], data[83]]) as usize;
        n.checked_mul(50).and_then(|b| b.checked_add(84)) == Some(data.len())
    };
    let looks_ascii = trimmed_start(data).starts_with(b"solid");
    let (bytes, format): (Cow<'_, [u8]>, &'static str) = if binary_by_size {
        // stl_io picks ASCII whenever the header starts with "solid "; blank that word so it
        // reads the binary records the size says are there.
        let mut owned = data.to_vec();
        if looks_ascii {
            owned[..5].copy_from_slice(b"     ");
        }
        (Cow::Owned(owned), "binary STL")
    } else if looks_ascii {
        (normalise_ascii_header(data), "ASCII STL")
    } else {
        (Cow::Borrowed(data), "binary STL")
    };

    if format == "binary STL" && !binary_by_size {
        let message = if data.len() < 84 {
            format!(
                "file has {} bytes, fewer than the 84-byte binary header (and it does not start with \"solid\" as ASCII STL does)",
                data.len()
            )
        } else {
            let n = u32::from_le_bytes([data[80], data[81], data[82], data[83]]) as u64;
            format!(
                "binary header declares {n} triangles, which needs {} bytes, but the file has {}",
                84 + 50 * n,
                data.len()
            )
        };
        return Err(MeshError::Parse {
            format,
            line: None,
            message,
        });
    }

    let mut cursor = Cursor::new(bytes.as_ref());
    let reader = stl_io::create_stl_reader(&mut cursor).map_err(|e| MeshError::Parse {
        format,
        line: (format == "ASCII STL").then_some(1),
        message: e.to_string(),
    })?;
    let mut raw = RawMesh::default();
    for (k, tri) in reader.enumerate() {
        let tri = tri.map_err(|e| MeshError::Parse {
            format,
            line: (format == "ASCII STL")
                .then(|| locate_ascii_stl_error(data, k))
                .flatten(),
            message: e.to_string(),
        })?;
        let base = raw.positions.len() as u32;
        for v in tri.vertices {
            raw.positions.push(Point3::new(
                f64::from(v[0]) * options.scale,
                f64::from(v[1]) * options.scale,
                f64::from(v[2]) * options.scale,
            ));
        }
        raw.triangles.push([base, base + 1, base + 2]);
    }
    if raw.triangles.is_empty() {
        return Err(MeshError::NoTriangles);
    }
    if let Some(vertex) = raw.positions.iter().position(|p| !is_finite(p)) {
        return Err(MeshError::NonFiniteVertex {
            vertex,
            p: raw.positions[vertex].into(),
            line: None,
        });
    }
    Ok(raw)
}

fn trimmed_start(data: &[u8]) -> &[u8] {
    let start = data
        .iter()
        .position(|b| !b.is_ascii_whitespace())
        .unwrap_or(data.len());
    &data[start..]
}

/// stl_io wants the first line to start with exactly `"solid "`; accept leading blanks and a
/// nameless `solid` too. (Error lines are located in the original text, so dropping the leading
/// blanks here does not shift them.)
fn normalise_ascii_header(data: &[u8]) -> Cow<'_, [u8]> {
    if data.starts_with(b"solid ") {
        return Cow::Borrowed(data);
    }
    let rest = trimmed_start(data);
    let mut owned = Vec::with_capacity(rest.len() + 1);
    owned.extend_from_slice(b"solid ");
    owned.extend_from_slice(&rest[5..]);
    Cow::Owned(owned)
}

/// The 1-based line inside facet `k` (0-based, counted from the top) that breaks the pattern.
fn locate_ascii_stl_error(data: &[u8], k: usize) -> Option<usize> {
    let text = String::from_utf8_lossy(data);
    let mut nonempty = text
        .lines()
        .enumerate()
        .filter(|(_, l)| !l.trim().is_empty())
        .skip(1 + 7 * k);
    let mut last = None;
    for slot in 0..7 {
        let Some((n, line)) = nonempty.next() else {
            return last.or(Some(text.lines().count().max(1)));
        };
        last = Some(n + 1);
        let words: Vec<&str> = line.split_whitespace().collect();
        let floats_ok = |ws: &[&str]| {
            ws.iter()
                .all(|w| w.parse::<f32>().is_ok_and(f32::is_finite))
        };
        let ok = match slot {
            0 => {
                (words.len() == 5
                    && words[0] == "facet"
                    && words[1] == "normal"
                    && floats_ok(&words[2..]))
                    || (words.first() == Some(&"endsolid"))
            }
            1 => words == ["outer", "loop"],
            2..=4 => words.len() == 4 && words[0] == "vertex" && floats_ok(&words[1..]),
            5 => words == ["endloop"],
            _ => words == ["endfacet"],
        };
        if !ok {
            return Some(n + 1);
        }
    }
    last
}

#[cfg(test)]
mod tests {
    use super::*;

    fn opts() -> LoadOptions {
        LoadOptions::new()
    }

    #[test]
    fn obj_polygons_are_fan_triangulated() {
        let pentagon = b"v 0 0 0\nv 1 0 0\nv 1.5 1 0\nv 0.5 1.5 0\nv -0.5 1 0\nf 1 2 3 4 5\n";
        let raw = read_obj(pentagon, &opts()).unwrap();
        assert_eq!(raw.triangles, vec![[0, 1, 2], [0, 2, 3], [0, 3, 4]]);
    }

    #[test]
    fn obj_vertex_colours_and_missing_mtl_load() {
        let obj = b"mtllib nowhere.mtl\nusemtl red\nv 0 0 0 1 0 0\nv 1 0 0 0 1 0\nv 0 1 0 0 0 1\nf 1 2 3\n";
        let raw = read_obj(obj, &opts()).unwrap();
        assert_eq!(raw.triangles.len(), 1);
        assert_eq!(raw.colors.as_ref().unwrap()[1], [0.0, 1.0, 0.0]);
    }

    #[test]
    fn obj_negative_indices_and_slashes() {
        let obj = b"v 0 0 0\nv 1 0 0\nv 0 1 0\nvn 0 0 1\nf -3//1 -2//1 -1//1\n";
        let raw = read_obj(obj, &opts()).unwrap();
        assert_eq!(raw.triangles.len(), 1);
        assert_eq!(raw.positions[2], Point3::new(0.0, 1.0, 0.0));
    }

    #[test]
    fn obj_multiple_objects_are_merged() {
        let obj =
            b"o a\nv 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\no b\nv 0 0 1\nv 1 0 1\nv 0 1 1\nf 4 5 6\n";
        let raw = read_obj(obj, &opts()).unwrap();
        assert_eq!(raw.triangles.len(), 2);
        assert_eq!(raw.positions.len(), 6);
        let t = raw.triangles[1];
        assert_eq!(raw.positions[t[0] as usize].z, 1.0);
    }

    #[test]
    fn obj_parse_error_has_line_number() {
        let obj = b"# header\nv 0 0 0\nv 1 0 0\nv 0 one 0\nf 1 2 3\n";
        match read_obj(obj, &opts()).unwrap_err() {
            MeshError::Parse { line, format, .. } => {
                assert_eq!(line, Some(4));
                assert_eq!(format, "OBJ");
            }
            e => panic!("unexpected {e:?}"),
        }
    }

    #[test]
    fn obj_out_of_range_face_points_at_the_face_line() {
        let obj = b"v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\nf 1 2 9\nv 1 1 1\n";
        match read_obj(obj, &opts()).unwrap_err() {
            MeshError::Parse { line, .. } => assert_eq!(line, Some(5)),
            e => panic!("unexpected {e:?}"),
        }
    }

    #[test]
    fn obj_non_finite_vertex_reports_line() {
        let obj = b"v 0 0 0\nv 1 0 0\nv 0 nan 0\nf 1 2 3\n";
        match read_obj(obj, &opts()).unwrap_err() {
            MeshError::NonFiniteVertex { vertex, line, .. } => {
                assert_eq!(vertex, 2);
                assert_eq!(line, Some(3));
            }
            e => panic!("unexpected {e:?}"),
        }
    }

    #[test]
    fn obj_without_faces_is_refused() {
        assert_eq!(
            read_obj(b"v 0 0 0\nv 1 0 0\nl 1 2\n", &opts()).unwrap_err(),
            MeshError::NoTriangles
        );
        assert_eq!(read_obj(b"", &opts()).unwrap_err(), MeshError::NoTriangles);
    }

    #[test]
    fn bad_scale_is_refused() {
        for s in [0.0, -1.0, f64::NAN, f64::INFINITY] {
            assert!(matches!(
                read_obj(b"v 0 0 0\n", &LoadOptions::new().with_scale(s)),
                Err(MeshError::InvalidScale { .. })
            ));
        }
    }

    fn binary_stl(header: &[u8], tris: &[[[f32; 3]; 3]]) -> Vec<u8> {
        let mut out = vec![0u8; 80];
        out[..header.len()].copy_from_slice(header);
        out.extend_from_slice(&(tris.len() as u32).to_le_bytes());
        for t in tris {
            out.extend_from_slice(&[0u8; 12]);
            for v in t {
                for c in v {
                    out.extend_from_slice(&c.to_le_bytes());
                }
            }
            out.extend_from_slice(&[0u8; 2]);
        }
        out
    }

    #[test]
    fn binary_stl_with_solid_header_loads() {
        let tri = [[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]];
        let data = binary_stl(b"solid fake_ascii_header", &[tri, tri]);
        let raw = read_stl(&data, &opts()).unwrap();
        assert_eq!(raw.triangles.len(), 2);
        assert_eq!(raw.positions[4], Point3::new(1.0, 0.0, 0.0));
    }

    #[test]
    fn truncated_binary_stl_is_a_parse_error() {
        let tri = [[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]];
        let mut data = binary_stl(b"bin", &[tri, tri]);
        data.truncate(data.len() - 10);
        match read_stl(&data, &opts()).unwrap_err() {
            MeshError::Parse {
                format,
                line,
                message,
            } => {
                assert_eq!(format, "binary STL");
                assert_eq!(line, None);
                assert!(message.contains("declares 2 triangles"), "{message}");
            }
            e => panic!("unexpected {e:?}"),
        }
    }

    #[test]
    fn binary_stl_non_finite_is_refused() {
        let tri = [[0.0, 0.0, 0.0], [f32::NAN, 0.0, 0.0], [0.0, 1.0, 0.0]];
        let data = binary_stl(b"bin", &[tri]);
        assert!(matches!(
            read_stl(&data, &opts()),
            Err(MeshError::NonFiniteVertex {
                vertex: 1,
                line: None,
                ..
            })
        ));
    }

    #[test]
    fn ascii_stl_error_has_line_number() {
        let stl = b"solid t\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 0 0\nvertex 0 1 0\nendloop\nendfacet\n\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 x 0\nvertex 0 1 0\nendloop\nendfacet\nendsolid t\n";
        match read_stl(stl, &opts()).unwrap_err() {
            MeshError::Parse { format, line, .. } => {
                assert_eq!(format, "ASCII STL");
                assert_eq!(line, Some(13));
            }
            e => panic!("unexpected {e:?}"),
        }
    }

    #[test]
    fn ascii_stl_nameless_solid_loads() {
        let stl = b"\nsolid\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 0 0\nvertex 0 1 0\nendloop\nendfacet\nendsolid\n";
        let raw = read_stl(stl, &opts()).unwrap();
        assert_eq!(raw.triangles.len(), 1);
    }

    #[test]
    fn load_raw_errors_are_typed() {
        let dir = std::env::temp_dir().join(format!("mesh-sampling-load-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let missing = dir.join("missing.obj");
        assert!(matches!(
            load_raw(&missing, &opts()),
            Err(MeshError::FileNotFound { .. })
        ));
        let urdf = dir.join("robot.urdf");
        std::fs::write(&urdf, "<robot/>").unwrap();
        assert!(matches!(
            load_raw(&urdf, &opts()),
            Err(MeshError::UnsupportedFormat { ref extension, .. }) if extension == "urdf"
        ));
        let obj = dir.join("tri.OBJ");
        std::fs::write(&obj, "v 0 0 0\nv 2 0 0\nv 0 2 0\nf 1 2 3\n").unwrap();
        let raw = load_raw(&obj, &opts().with_scale(0.5)).unwrap();
        assert_eq!(raw.positions[1].x, 1.0);
        // Forced format beats the extension.
        let odd = dir.join("tri.mesh");
        std::fs::write(&odd, "v 0 0 0\nv 2 0 0\nv 0 2 0\nf 1 2 3\n").unwrap();
        assert!(load_raw(&odd, &opts().with_format(MeshFormat::Obj)).is_ok());
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
