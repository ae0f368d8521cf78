//! A box grasped across its width, with and without a thin wall beside one finger: the
//! course's segment check misses the wall, the swept check reports where it is hit.
//!
//! Run with `cargo run -p gripper-collision --example box_and_wall`.

use gripper_collision::{
    Checks, ContactPair, GripperCollisionError, ObjectGeometry, ParallelGripper, check_rolls,
    first_feasible,
};
use nalgebra::Point3;

/// An axis-aligned box from `min` to `max` appended to a vertex and triangle list.
fn add_box(v: &mut Vec<Point3<f64>>, t: &mut Vec<[u32; 3]>, min: Point3<f64>, max: Point3<f64>) {
    let base = v.len() as u32;
    for i in 0..8 {
        v.push(Point3::new(
            if i & 1 == 0 { min.x } else { max.x },
            if i & 2 == 0 { min.y } else { max.y },
            if i & 4 == 0 { min.z } else { max.z },
        ));
    }
    let faces = [
        [0, 2, 1],
        [1, 2, 3],
        [4, 5, 6],
        [5, 7, 6],
        [0, 1, 4],
        [1, 5, 4],
        [2, 6, 3],
        [3, 6, 7],
        [0, 4, 2],
        [2, 4, 6],
        [1, 3, 5],
        [3, 7, 5],
    ];
    t.extend(
        faces
            .iter()
            .map(|f| [f[0] + base, f[1] + base, f[2] + base]),
    );
}

fn main() -> Result<(), GripperCollisionError> {
    let gripper = ParallelGripper::baxter();
    // 6 x 3 x 5 cm box on the table, contacts across its 3 cm width at mid-height.
    let grasp = ContactPair::new(
        Point3::new(0.0, -0.015, 0.025),
        Point3::new(0.0, 0.015, 0.025),
    )?;
    let (mut v, mut t) = (Vec::new(), Vec::new());
    add_box(
        &mut v,
        &mut t,
        Point3::new(-0.03, -0.015, 0.0),
        Point3::new(0.03, 0.015, 0.05),
    );
    let plain = ObjectGeometry::from_triangles(&v, &t)?;
    add_box(
        &mut v,
        &mut t,
        Point3::new(0.002, -0.035, 0.0),
        Point3::new(0.004, -0.030, 0.07),
    );
    let walled = ObjectGeometry::from_triangles(&v, &t)?;

    for (name, object) in [("box", &plain), ("box + wall", &walled)] {
        let course = first_feasible(&grasp, &gripper, &Checks::segments(object));
        let report = check_rolls(&grasp, &gripper, &Checks::swept(object));
        println!(
            "{name}: course check first feasible theta = {:?}; swept check: {} of {} rolls feasible, first at {:?}",
            course.map(|(theta, _)| theta),
            report.feasible_count(),
            report.rolls.len(),
            report.first_feasible().map(|r| r.theta),
        );
        for c in &report.rolls[0].collisions {
            println!(
                "  theta = 0: {:?} {:?} hits {:?} at time {:.3} ({:.3} m) at p_O = ({:.4}, {:.4}, {:.4})",
                c.stage, c.part, c.obstacle, c.time, c.travel, c.p_O.x, c.p_O.y, c.p_O.z
            );
        }
    }
    Ok(())
}
