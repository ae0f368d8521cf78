//! Picks a 5 cm box off the table with the simulated Baxter and puts it down 10 cm away.
//!
//! `cargo run -p baxter-driver --example move_box`

#![allow(non_snake_case)]

use std::f64::consts::PI;

use baxter_driver::cartesian::{CartesianOptions, compute_cartesian_path};
use baxter_driver::collision::{AabbObstacle, CollisionModel};
use baxter_driver::ik::{IkGoal, IkOptions};
use baxter_driver::trajectory::{TimingOptions, time_parametrize};
use baxter_driver::{Arm, NEUTRAL, Robot, SimBaxter, SimConfig, SimObject};
use nalgebra::{Isometry3, Translation3, UnitQuaternion, Vector3};

type Res<T> = Result<T, Box<dyn std::error::Error>>;

fn down_at(x: f64, y: f64, z: f64) -> Isometry3<f64> {
    Isometry3::from_parts(
        Translation3::new(x, y, z),
        UnitQuaternion::from_axis_angle(&Vector3::y_axis(), PI),
    )
}

/// Plans a checked straight line of the left gripper to `X_BE` and follows it.
fn line_to(sim: &mut SimBaxter, checker: &CollisionModel, X_BE: Isometry3<f64>) -> Res<()> {
    let chain = sim.model().arm(Arm::Left).clone();
    let q0: Vec<f64> = sim
        .joint_state(Arm::Left)?
        .positions
        .iter()
        .copied()
        .collect();
    let path = compute_cartesian_path(&chain, &q0, &[X_BE], &CartesianOptions::default())?;
    if path.fraction < 1.0 {
        return Err(format!(
            "only {:.0} % of the line is feasible",
            100.0 * path.fraction
        )
        .into());
    }
    let traj = time_parametrize(&chain, &path.joint_path, &TimingOptions::default())?;
    let q_right: Vec<f64> = sim
        .joint_state(Arm::Right)?
        .positions
        .iter()
        .copied()
        .collect();
    checker.check_trajectory(Arm::Left, &traj, &q_right)?;
    sim.follow_trajectory(Arm::Left, &traj, 1e-4, 2.0)?;
    println!(
        "  t = {:6.3} s  gripper at {:.3?}",
        sim.time_s(),
        sim.gripper_pose(Arm::Left).translation.vector.as_slice()
    );
    Ok(())
}

fn main() -> Res<()> {
    let table_z = -0.2;
    let mut sim = SimBaxter::new(SimConfig {
        table_top_z: table_z,
        ..SimConfig::default()
    })?;
    let checker = CollisionModel::new(sim.model())?
        .with_obstacle(AabbObstacle::table(table_z, 0.3, 1.2, -0.8, 0.8));
    let box_id = sim.add_object(SimObject::cuboid(
        "box",
        Vector3::new(0.05, 0.05, 0.05),
        Isometry3::translation(0.65, 0.35, table_z + 0.025),
    ))?;
    sim.enable()?;
    sim.gripper_calibrate(Arm::Left)?;
    sim.gripper_open(Arm::Left)?;

    let chain = sim.model().arm(Arm::Left).clone();
    let above = down_at(0.65, 0.35, table_z + 0.125);
    let q_above = chain
        .ik(&IkGoal::Pose(above), &NEUTRAL, &IkOptions::default())?
        .q;
    let traj = time_parametrize(
        &chain,
        &[NEUTRAL.to_vec().into(), q_above],
        &TimingOptions::default(),
    )?;
    sim.follow_trajectory(Arm::Left, &traj, 1e-4, 2.0)?;
    println!("pre-grasp reached at t = {:.3} s", sim.time_s());

    line_to(&mut sim, &checker, down_at(0.65, 0.35, table_z + 0.025))?;
    sim.gripper_close(Arm::Left)?;
    let g = sim.wait_for_gripper(Arm::Left, 3.0)?;
    println!(
        "gripper: {:.1} % open, gripping {}, missed {}",
        g.position_percent, g.gripping, g.missed
    );
    line_to(&mut sim, &checker, down_at(0.65, 0.35, table_z + 0.125))?;
    println!(
        "box lifted to z = {:.4} m",
        sim.objects()[box_id].X_BO.translation.z
    );
    line_to(&mut sim, &checker, down_at(0.65, 0.45, table_z + 0.125))?;
    sim.gripper_open(Arm::Left)?;
    sim.wait_for_gripper(Arm::Left, 3.0)?;
    let p = sim.objects()[box_id].X_BO.translation.vector;
    println!("box placed at ({:.4}, {:.4}, {:.4}) m", p.x, p.y, p.z);
    Ok(())
}
