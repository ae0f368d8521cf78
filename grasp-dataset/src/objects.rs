//! The batch's object list: every mesh in a folder, or the lines of a manifest that give each
//! object its own scale and mass.

use std::path::{Path, PathBuf};

use serde::Deserialize;

use crate::DatasetError;

/// One object of a batch.
#[derive(Debug, Clone, PartialEq)]
pub struct ObjectSpec {
    /// Its name in the rows (`object_id`): the mesh file's stem unless a manifest names it.
    pub id: String,
    /// The mesh file (OBJ or STL).
    pub mesh: PathBuf,
    /// Unit scale applied to the file's coordinates (to metres).
    pub scale: f64,
    /// Its mass (kg).
    pub mass_kg: f64,
}

fn check_positive(field: &'static str, v: f64) -> Result<(), DatasetError> {
    if v.is_finite() && v > 0.0 {
        Ok(())
    } else {
        Err(DatasetError::Invalid {
            field,
            expected: "positive and finite",
            got: v.to_string(),
        })
    }
}

fn check_unique(objects: &[ObjectSpec]) -> Result<(), DatasetError> {
    let mut ids: Vec<&str> = objects.iter().map(|o| o.id.as_str()).collect();
    ids.sort_unstable();
    match ids.windows(2).find(|w| w[0] == w[1]) {
        Some(w) => Err(DatasetError::Invalid {
            field: "object ids",
            expected: "distinct (give a manifest with `id` fields)",
            got: format!("two objects named {:?}", w[0]),
        }),
        None => Ok(()),
    }
}

/// Every `.obj` and `.stl` file in `dir` (not its subfolders), sorted by file name, each at
/// `scale` and `mass_kg`.
///
/// # Errors
/// [`DatasetError::Io`] when the folder cannot be listed, [`DatasetError::Invalid`] for a
/// scale or mass that is not positive and finite, no mesh at all, or two meshes with one stem.
pub fn objects_in_dir(
    dir: &Path,
    scale: f64,
    mass_kg: f64,
) -> Result<Vec<ObjectSpec>, DatasetError> {
    check_positive("scale", scale)?;
    check_positive("mass", mass_kg)?;
    let io = |source| DatasetError::Io {
        action: "list",
        path: dir.to_path_buf(),
        source,
    };
    let mut meshes: Vec<PathBuf> = Vec::new();
    for entry in std::fs::read_dir(dir).map_err(io)? {
        let path = entry.map_err(io)?.path();
        let ext = path
            .extension()
            .and_then(|e| e.to_str())
            .map(str::to_ascii_lowercase);
        if path.is_file() && matches!(ext.as_deref(), Some("obj" | "stl")) {
            meshes.push(path);
        }
    }
    meshes.sort();
    if meshes.is_empty() {
        return Err(DatasetError::Invalid {
            field: "meshes",
            expected: "a folder holding .obj or .stl files",
            got: format!("none in {}", dir.display()),
        });
    }
    let objects: Vec<ObjectSpec> = meshes
        .into_iter()
        .map(|mesh| ObjectSpec {
            id: stem(&mesh),
            mesh,
            scale,
            mass_kg,
        })
        .collect();
    check_unique(&objects)?;
    Ok(objects)
}

fn stem(path: &Path) -> String {
    path.file_stem()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_default()
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct Line {
    mesh: PathBuf,
    id: Option<String>,
    scale: Option<f64>,
    mass: Option<f64>,
}

/// The objects of a manifest's text, one JSON object per line:
/// `{"mesh": "a.obj", "id": "a", "scale": 0.006, "mass": 0.1}`, only `mesh` required (the
/// others default to the file's stem, `scale` and `mass_kg`); relative mesh paths are taken
/// from `base` (the manifest's folder). Blank lines and lines starting with `#` are skipped.
/// `path` only names the manifest in errors.
///
/// ```
/// use grasp_dataset::parse_manifest;
/// use std::path::Path;
/// let text = "{\"mesh\": \"random/000.obj\", \"scale\": 0.006}\n# a comment\n{\"mesh\": \"/abs/b.stl\", \"id\": \"bee\", \"mass\": 0.1}\n";
/// let objects = parse_manifest(text, Path::new("/data"), Path::new("m.jsonl"), 1.0, 0.25)?;
/// assert_eq!(objects[0].mesh, Path::new("/data/random/000.obj"));
/// assert_eq!((objects[0].id.as_str(), objects[0].scale, objects[0].mass_kg), ("000", 0.006, 0.25));
/// assert_eq!((objects[1].id.as_str(), objects[1].scale, objects[1].mass_kg), ("bee", 1.0, 0.1));
/// # Ok::<(), grasp_dataset::DatasetError>(())
/// ```
///
/// # Errors
/// [`DatasetError::Manifest`] naming the line for a line that is not such an object or has a
/// scale or mass that is not positive and finite; [`DatasetError::Invalid`] for an empty
/// manifest or two objects with one id.
pub fn parse_manifest(
    text: &str,
    base: &Path,
    path: &Path,
    scale: f64,
    mass_kg: f64,
) -> Result<Vec<ObjectSpec>, DatasetError> {
    check_positive("scale", scale)?;
    check_positive("mass", mass_kg)?;
    let mut objects = Vec::new();
    for (i, raw) in text.lines().enumerate() {
        let line = raw.trim();
        if line.is_empty() || line.starts_with('#') {
            continue;
        }
        let bad = |message: String| DatasetError::Manifest {
            path: path.to_path_buf(),
            line: i + 1,
            message,
        };
        let l: Line = serde_json::from_str(line).map_err(|e| {
            bad(format!(
                "expected {{\"mesh\": path, \"id\"?: name, \"scale\"?: number, \"mass\"?: kg}}: {e}"
            ))
        })?;
        let o = ObjectSpec {
            id: l.id.unwrap_or_else(|| stem(&l.mesh)),
            mesh: if l.mesh.is_absolute() {
                l.mesh
            } else {
                base.join(l.mesh)
            },
            scale: l.scale.unwrap_or(scale),
            mass_kg: l.mass.unwrap_or(mass_kg),
        };
        for (field, v) in [("scale", o.scale), ("mass", o.mass_kg)] {
            check_positive(field, v).map_err(|e| bad(e.to_string()))?;
        }
        objects.push(o);
    }
    if objects.is_empty() {
        return Err(DatasetError::Invalid {
            field: "manifest",
            expected: "at least one object line",
            got: format!("none in {}", path.display()),
        });
    }
    check_unique(&objects)?;
    Ok(objects)
}

/// [`parse_manifest`] of the file at `path`, relative meshes taken from its folder.
///
/// # Errors
/// [`DatasetError::Io`] when it cannot be read, else as [`parse_manifest`].
pub fn read_manifest(
    path: &Path,
    scale: f64,
    mass_kg: f64,
) -> Result<Vec<ObjectSpec>, DatasetError> {
    let text = std::fs::read_to_string(path).map_err(|source| DatasetError::Io {
        action: "read",
        path: path.to_path_buf(),
        source,
    })?;
    let base = path.parent().unwrap_or(Path::new("."));
    parse_manifest(&text, base, path, scale, mass_kg)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn bad_lines_are_named_by_number() {
        let p = Path::new("m.jsonl");
        let e = parse_manifest(
            "{\"mesh\": \"a.obj\"}\n{\"mesh\": 3}\n",
            Path::new("."),
            p,
            1.0,
            1.0,
        )
        .unwrap_err();
        assert!(
            e.to_string()
                .starts_with("manifest m.jsonl line 2: expected"),
            "{e}"
        );
        let e = parse_manifest(
            "{\"mesh\": \"a.obj\", \"scale\": -1}",
            Path::new("."),
            p,
            1.0,
            1.0,
        )
        .unwrap_err();
        assert!(
            e.to_string().contains("line 1: scale must be positive"),
            "{e}"
        );
        let e = parse_manifest(
            "{\"mesh\": \"a.obj\", \"colour\": 1}",
            Path::new("."),
            p,
            1.0,
            1.0,
        )
        .unwrap_err();
        assert!(e.to_string().contains("unknown field"), "{e}");
        let twice = "{\"mesh\": \"x/a.obj\"}\n{\"mesh\": \"y/a.obj\"}";
        let e = parse_manifest(twice, Path::new("."), p, 1.0, 1.0).unwrap_err();
        assert!(e.to_string().contains("two objects named \"a\""), "{e}");
        assert!(parse_manifest("\n# none\n", Path::new("."), p, 1.0, 1.0).is_err());
        assert!(parse_manifest("{\"mesh\": \"a.obj\"}", Path::new("."), p, f64::NAN, 1.0).is_err());
    }

    #[test]
    fn a_folder_lists_its_meshes_in_name_order() {
        let dir = std::env::temp_dir().join(format!("grasp_dataset_dir_{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        for f in ["b.obj", "a.STL", "c.txt"] {
            std::fs::write(dir.join(f), "").unwrap();
        }
        let o = objects_in_dir(&dir, 0.5, 0.2).unwrap();
        let ids: Vec<&str> = o.iter().map(|o| o.id.as_str()).collect();
        assert_eq!(ids, ["a", "b"]);
        assert!(o.iter().all(|o| o.scale == 0.5 && o.mass_kg == 0.2));
        std::fs::remove_dir_all(&dir).unwrap();
        assert!(matches!(
            objects_in_dir(&dir, 1.0, 1.0),
            Err(DatasetError::Io { action: "list", .. })
        ));
    }
}
