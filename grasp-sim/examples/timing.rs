//! Times single trials on one thread (CPU time of this thread, so a loaded machine does not
//! inflate it) on a box primitive and on a generated 10 cm pawn, both colliders.
//!
//! `cargo run --release -p grasp-sim --example timing -- [trials]`

use grasp_sim::{ColliderChoice, ObjectModel, Primitive, Protocol, SimGrasp, run_trial, settle};
use gripper_collision::ParallelGripper;
use mesh_sampling::{MeshSurface, RepairOptions, shapes};
use nalgebra::{Isometry3, Point3, Translation3, UnitQuaternion, Vector3};

/// CPU time of the calling thread (s), from Linux's schedstat; wall time elsewhere.
fn cpu_seconds() -> f64 {
    std::fs::read_to_string("/proc/thread-self/schedstat")
        .ok()
        .and_then(|s| s.split_whitespace().next()?.parse::<f64>().ok())
        .map_or_else(
            || {
                use std::sync::OnceLock;
                static START: OnceLock<std::time::Instant> = OnceLock::new();
                START
                    .get_or_init(std::time::Instant::now)
                    .elapsed()
                    .as_secs_f64()
            },
            |ns| ns * 1e-9,
        )
}

fn time_trials(
    name: &str,
    grasp: &SimGrasp,
    object: &ObjectModel,
    trials: usize,
) -> Result<(), Box<dyn std::error::Error>> {
    let gripper = ParallelGripper::baxter();
    let protocol = Protocol::default();
    let X_WO = settle(object, &protocol)?;
    let mut times = Vec::new();
    let mut successes = 0;
    for i in 0..trials {
        let t = cpu_seconds();
        let r = run_trial(grasp, object, &gripper, &protocol, &X_WO, 1, i)?;
        times.push(cpu_seconds() - t);
        successes += usize::from(r.outcome == grasp_sim::Outcome::Success);
    }
    times.sort_by(f64::total_cmp);
    println!(
        "{name}: median {:.1} ms CPU per trial over {trials} ({successes} succeeded)",
        times[trials / 2] * 1e3
    );
    Ok(())
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let trials: usize = std::env::args().nth(1).map_or(Ok(9), |s| s.parse())?;
    let down = UnitQuaternion::from_euler_angles(std::f64::consts::PI, 0.0, 0.0);
    let cube = ObjectModel::primitive(Primitive::Cuboid {
        size: Vector3::repeat(0.035),
    })?;
    let grasp = SimGrasp::new(Isometry3::from_parts(Translation3::identity(), down), 0.035)?;
    time_trials("box primitive", &grasp, &cube, trials)?;

    let pawn = MeshSurface::from_raw(shapes::pawn(0.1, 48)?, &RepairOptions::default())?;
    // Across the head of the 10 cm pawn at its widest (centre at 0.81 / 0.98 of the height).
    let z = 0.81 / 0.98 * 0.1;
    let hit = |y: f64| -> Result<Point3<f64>, Box<dyn std::error::Error>> {
        Ok(pawn
            .cast_ray(&Point3::new(0.0, y, z), &Vector3::new(0.0, -y, 0.0), 1.0)?
            .ok_or("ray missed the pawn")?
            .p_OH)
    };
    let grasp = SimGrasp::from_contacts(hit(-0.2)?, hit(0.2)?, -Vector3::z())?;
    for choice in [ColliderChoice::Decomposition, ColliderChoice::Mesh] {
        let t = std::time::Instant::now();
        let model = ObjectModel::from_mesh(&pawn, choice)?;
        println!(
            "{choice:?} built in {:?}: {:?}",
            t.elapsed(),
            model.decomposition()
        );
        time_trials(&format!("pawn {choice:?}"), &grasp, &model, trials)?;
    }
    Ok(())
}
