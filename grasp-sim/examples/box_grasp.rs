//! Simulates an antipodal grasp across a 3.5 cm box and prints the summary.

use grasp_sim::{ObjectModel, Primitive, Protocol, SimGrasp, simulate};
use gripper_collision::ParallelGripper;
use nalgebra::{Isometry3, Vector3};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let object = ObjectModel::primitive(Primitive::Cuboid {
        size: Vector3::new(0.035, 0.035, 0.035),
    })?;
    // Grasp frame G at the box centre (O's origin), y across the box, approach z from above.
    let X_OG = Isometry3::rotation(Vector3::new(std::f64::consts::PI, 0.0, 0.0));
    let grasp = SimGrasp::new(X_OG, 0.035)?;
    let protocol = Protocol {
        trials: std::env::args().nth(1).map_or(Ok(20), |s| s.parse())?,
        ..Protocol::default()
    };
    let t = std::time::Instant::now();
    let summary = simulate(&grasp, &object, &ParallelGripper::baxter(), &protocol, 1)?;
    println!("{} trials in {:?}", protocol.trials, t.elapsed());
    println!(
        "{} / {} succeeded ({} invalid), Wilson 95 % [{:.3}, {:.3}], mean slip {:?} m",
        summary.successes,
        summary.valid(),
        summary.invalid,
        summary.wilson_95.0,
        summary.wilson_95.1,
        summary.mean_slip
    );
    println!("failures: {:?}", summary.failure_modes);
    for r in summary.records.iter().take(5) {
        println!("{r:?}");
    }
    Ok(())
}
