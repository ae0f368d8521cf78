//! What each fuzz target does with its input. Every function takes the raw bytes of one file
//! as the program would read it, runs the program's own parser on them and, when the input is
//! accepted, the first things the program does with the result; it returns whether the input
//! was accepted. A panic (including a failed `assert!` on a promise the parser makes) is a bug.
//!
//! The fuzz targets in `fuzz_targets/` call these, and `apps/tests/fuzz_corpora.rs` compiles
//! this same file to replay the committed corpora with the stable toolchain.

#![allow(non_snake_case)] // X_OG, X_BO: the project's monogram notation

use baxter_grasp::inputs;
use mesh_sampling::{
    LoadOptions, MeshError, MeshSurface, RawMesh, RepairOptions, read_obj, read_stl, sample_surface,
};
use nalgebra::{Isometry3, Point2, Point3, Vector3};

/// `obj`: OBJ bytes through [`read_obj`], repair and a few queries (see [`mesh`]).
pub fn obj(data: &[u8]) -> bool {
    mesh(read_obj(data, &LoadOptions::new()))
}

/// `stl`: STL bytes (ASCII or binary) through [`read_stl`], repair and a few queries.
pub fn stl(data: &[u8]) -> bool {
    mesh(read_stl(data, &LoadOptions::new()))
}

/// Repairs a loaded mesh twice (default and a coarse 1% weld), then asks the repaired mesh
/// what `plan`/`score` ask first: report, mass properties, closest points, containment, rays
/// and surface samples. `true` when the default repair accepted the mesh.
pub fn mesh(raw: Result<RawMesh, MeshError>) -> bool {
    let Ok(raw) = raw else { return false };
    // What the loaders promise of an accepted file.
    assert!(!raw.triangles.is_empty(), "loaded without triangles");
    assert!(
        raw.positions
            .iter()
            .all(|p| p.iter().all(|c| c.is_finite())),
        "loaded a non-finite vertex"
    );
    let _ = MeshSurface::from_raw(raw.clone(), &RepairOptions::new().with_weld_tolerance(0.01));
    let Ok(mesh) = MeshSurface::from_raw(raw, &RepairOptions::default()) else {
        return false;
    };
    let n = mesh.vertices().len();
    assert!(!mesh.triangles().is_empty(), "repaired to no triangles");
    assert!(
        mesh.triangles().iter().flatten().all(|&i| (i as usize) < n),
        "triangle index out of range after repair"
    );
    let report = mesh.report();
    let mass = mesh.mass_properties();
    let _ = (
        report.removed_triangles(),
        mass.inertia(0.25),
        mesh.lowest_z(),
    );
    let bb = report.bounding_box;
    let beyond = bb.max + (bb.max - bb.min);
    for p in [bb.centre(), beyond, mass.p_OC, mesh.vertices()[0]] {
        let _ = mesh.project_point(&p);
        let _ = mesh.contains_point(&p);
        let _ = mesh.cast_ray(&p, &Vector3::new(0.3, -0.2, 1.0), f64::INFINITY);
    }
    let _ = sample_surface(&mesh, 8, 0);
    true
}

/// `plan_grasps`: one text through the three grasp-file parsers, `simulate --grasps`,
/// `pick --grasps` and `score --grasps`; which of them accepted it.
pub fn plan_grasps(data: &[u8]) -> [bool; 3] {
    let Ok(text) = std::str::from_utf8(data) else {
        return [false; 3];
    };
    let simulate = inputs::simulate_grasps(text).map(|grasps| {
        for g in &grasps {
            assert!(rigid(g.X_OG()) && g.width().is_finite() && g.width() > 0.0);
        }
    });
    let pick = inputs::pick_grasps(text).map(|grasps| {
        for g in &grasps {
            assert!(rigid(&g.X_OG) && g.width.is_none_or(|w| w.is_finite() && w >= 0.0));
        }
    });
    let score = inputs::score_grasps(text);
    [simulate.is_ok(), pick.is_ok(), score.is_ok()]
}

/// `camera`: a `--camera` file through its parser; an accepted camera then maps its centre
/// and corner pixels onto the table plane and projects a point, as `locate-cube` does.
pub fn camera(data: &[u8]) -> bool {
    let Ok(camera) = std::str::from_utf8(data)
        .map_err(|e| e.to_string())
        .and_then(inputs::camera)
    else {
        return false;
    };
    assert!(rigid(camera.X_WC()), "camera pose is not rigid");
    let (w, h) = (f64::from(camera.width()), f64::from(camera.height()));
    for px in [
        Point2::new(w / 2.0, h / 2.0),
        Point2::new(0.0, 0.0),
        Point2::new(w, h),
    ] {
        let _ = camera.intersect_plane_z(px, 0.0);
        let _ = camera.contains(px);
    }
    let ahead = camera.X_WC() * Point3::new(0.01, -0.02, 0.5);
    let _ = camera.project(&ahead);
    true
}

/// `object_pose`: an `--object-pose`/`--place-pose` file through its parser.
pub fn object_pose(data: &[u8]) -> bool {
    let Ok(X_BO) = std::str::from_utf8(data)
        .map_err(|e| e.to_string())
        .and_then(inputs::object_pose)
    else {
        return false;
    };
    assert!(rigid(&X_BO), "accepted a pose that is not rigid: {X_BO:?}");
    true
}

/// Finite translation and a unit quaternion: what every accepted pose must be.
fn rigid(X: &Isometry3<f64>) -> bool {
    X.translation.vector.iter().all(|c| c.is_finite())
        && X.rotation.coords.iter().all(|c| c.is_finite())
        && (X.rotation.coords.norm() - 1.0).abs() < 1e-9
}
