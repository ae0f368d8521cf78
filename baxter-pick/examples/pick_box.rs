//! Plans grasps on a box with the arm's reach check and picks it with the simulated Baxter.
//!
//! `cargo run -p baxter-pick --example pick_box`

use baxter_driver::{Arm, Robot, SimBaxter, SimConfig, SimObject};
use baxter_pick::{GraspSource, KnownPose, ObjectPoseSource, PickSetup, pick, summarize};
use grasp_planner::{PlanConfig, Sampler, robust_force_closure};
use mesh_sampling::{MeshSurface, RepairOptions, shapes};
use nalgebra::{Isometry3, Vector3};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    // A 3 x 3 x 6 cm box standing on the table in front of the left arm, O at its centre.
    let size = Vector3::new(0.03, 0.03, 0.06);
    let mesh = MeshSurface::from_raw(shapes::cuboid(size)?, &RepairOptions::default())?;
    let located = KnownPose {
        X_BO: Isometry3::translation(0.7, 0.3, -0.17),
    }
    .locate(None, &mesh)?;
    let mut sim = SimBaxter::new(SimConfig {
        table_top_z: located.table_z,
        ..SimConfig::default()
    })?;
    let id = sim.add_object(SimObject::cuboid("box", size, located.X_BO))?;
    sim.enable()?;

    let mut config = PlanConfig::course(robust_force_closure());
    config.sampler = Sampler::Antipodal;
    config.min_height = 0.01;
    let setup = PickSetup::new(Arm::Left, located.table_z);
    let source = GraspSource::Plan {
        config: Box::new(config),
        reach_check: true,
    };
    let outcome = pick(&mut sim, &mesh, &located.X_BO, &setup, &source)?;
    if let Some(note) = &outcome.reach_note {
        println!("{note}");
    }
    let run = outcome.run.ok_or("no grasp planned")?;
    match &run.result {
        Ok(i) => println!(
            "executed grasp #{} of {} after {} attempt(s); {} waypoints, {:.1} s of robot time",
            i + 1,
            outcome.grasps.len(),
            run.log.attempts,
            run.log.waypoints.len(),
            sim.time_s()
        ),
        Err(e) => println!("failed: {e}; {}", summarize(&run.log.rejected)),
    }
    let err =
        (sim.objects()[id].X_BO.translation.vector - run.target_X_BO.translation.vector).norm();
    println!("the box ended {:.1} mm from its target", err * 1e3);
    Ok(())
}
