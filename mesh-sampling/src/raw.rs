//! Triangle data as it comes from a file or generator, before any repair.

use nalgebra::Point3;

/// An unrepaired triangle mesh: positions (m, frame O) and triangles indexing them.
///
/// Nothing is checked or fixed yet: vertices may be duplicated, triangles degenerate, winding
/// inconsistent. [`MeshSurface::from_raw`](crate::MeshSurface::from_raw) repairs it.
#[derive(Debug, Clone, PartialEq, Default)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct RawMesh {
    /// Vertex positions (m, frame O).
    pub positions: Vec<Point3<f64>>,
    /// Triangles as indices into `positions`, counter-clockwise seen from outside when the
    /// source got its winding right.
    pub triangles: Vec<[u32; 3]>,
    /// Per-vertex RGB colours in `[0, 1]` when the source had them (OBJ `v x y z r g b`), one per
    /// position.
    pub colors: Option<Vec<[f64; 3]>>,
}

impl RawMesh {
    /// A mesh from positions (m, frame O) and triangles, without colours.
    pub fn new(positions: Vec<Point3<f64>>, triangles: Vec<[u32; 3]>) -> Self {
        Self {
            positions,
            triangles,
            colors: None,
        }
    }

    /// Appends `other`, offsetting its indices: how multi-object files become one mesh.
    ///
    /// Colours are kept only when both parts have them.
    pub fn append(&mut self, other: RawMesh) {
        let offset = self.positions.len() as u32;
        let had_positions = !self.positions.is_empty();
        self.colors = match (self.colors.take(), other.colors) {
            (Some(mut a), Some(b)) => {
                a.extend(b);
                Some(a)
            }
            (None, Some(b)) if !had_positions => Some(b),
            _ => None,
        };
        self.positions.extend(other.positions);
        self.triangles.extend(
            other
                .triangles
                .into_iter()
                .map(|t| [t[0] + offset, t[1] + offset, t[2] + offset]),
        );
    }

    /// The mesh as Wavefront OBJ text (`v x y z` lines in metres, then `f` lines with 1-based
    /// indices), which [`crate::MeshSurface::load`] reads back to the same positions.
    ///
    /// ```
    /// use mesh_sampling::{shapes, LoadOptions, MeshSurface, RepairOptions};
    /// let cube = shapes::cuboid(nalgebra::Vector3::repeat(0.02))?;
    /// let path = std::env::temp_dir().join(format!("to_obj_doc_{}.obj", std::process::id()));
    /// std::fs::write(&path, cube.to_obj())?;
    /// let back = MeshSurface::load(&path, &LoadOptions::new(), &RepairOptions::default())?;
    /// // The reader numbers vertices in the order faces use them: the same set, exactly.
    /// let key = |p: &nalgebra::Point3<f64>| [p.x, p.y, p.z].map(f64::to_bits);
    /// let mut read: Vec<_> = back.vertices().iter().map(key).collect();
    /// let mut made: Vec<_> = cube.positions.iter().map(key).collect();
    /// read.sort();
    /// made.sort();
    /// assert_eq!(read, made);
    /// assert_eq!(back.triangles().len(), cube.triangles.len());
    /// # std::fs::remove_file(&path)?;
    /// # Ok::<(), Box<dyn std::error::Error>>(())
    /// ```
    pub fn to_obj(&self) -> String {
        use std::fmt::Write as _;
        let mut s = String::with_capacity(40 * (self.positions.len() + self.triangles.len()));
        // `{}` prints the shortest text that parses back to the same f64.
        for p in &self.positions {
            let _ = writeln!(s, "v {} {} {}", p.x, p.y, p.z);
        }
        for t in &self.triangles {
            let _ = writeln!(s, "f {} {} {}", t[0] + 1, t[1] + 1, t[2] + 1);
        }
        s
    }

    /// Every position multiplied by `scale` (e.g. 0.0254 to turn inches into metres).
    pub fn scaled(mut self, scale: f64) -> Self {
        for p in &mut self.positions {
            p.coords *= scale;
        }
        self
    }

    /// Every position moved by `offset` (m, in the mesh's frame): how a part is placed
    /// before [`RawMesh::append`] joins it to another.
    ///
    /// ```
    /// use mesh_sampling::shapes;
    /// use nalgebra::Vector3;
    /// let cube = shapes::cuboid(Vector3::repeat(0.02))?.translated(Vector3::new(0.0, 0.0, 0.01));
    /// assert!(cube.positions.iter().all(|p| p.z >= 0.0 && p.z <= 0.02));
    /// # Ok::<(), mesh_sampling::ShapeError>(())
    /// ```
    pub fn translated(mut self, offset: nalgebra::Vector3<f64>) -> Self {
        for p in &mut self.positions {
            p.coords += offset;
        }
        self
    }

    /// The same mesh with every triangle's winding reversed (outward becomes inward).
    pub fn flipped(mut self) -> Self {
        for t in &mut self.triangles {
            t.swap(1, 2);
        }
        self
    }

    /// The mesh moved by the rigid motion `X_AO` (positions re-expressed in frame A).
    pub fn transformed(mut self, X_AO: &nalgebra::Isometry3<f64>) -> Self {
        for p in &mut self.positions {
            *p = X_AO * *p;
        }
        self
    }

    /// Every triangle gets its own three vertices (the layout of STL files and of the course
    /// pawn): the input that welding must undo. Triangles with out-of-range indices are dropped.
    pub fn unwelded(self) -> Self {
        let mut positions = Vec::with_capacity(self.triangles.len() * 3);
        let mut colors = self
            .colors
            .as_ref()
            .map(|_| Vec::with_capacity(self.triangles.len() * 3));
        let mut triangles = Vec::with_capacity(self.triangles.len());
        for t in &self.triangles {
            let Some(corners) = t
                .iter()
                .map(|&i| self.positions.get(i as usize).copied())
                .collect::<Option<Vec<_>>>()
            else {
                continue;
            };
            let base = positions.len() as u32;
            positions.extend(corners);
            if let (Some(out), Some(src)) = (colors.as_mut(), self.colors.as_ref()) {
                out.extend(
                    t.iter()
                        .map(|&i| src.get(i as usize).copied().unwrap_or([0.0; 3])),
                );
            }
            triangles.push([base, base + 1, base + 2]);
        }
        Self {
            positions,
            triangles,
            colors,
        }
    }
}
