//! The physical sanity scenes with many trials each; prints the success rates.
//!
//! `cargo run --release -p grasp-sim --example validation -- [trials]`

use grasp_sim::{
    ColliderChoice, Noise, ObjectModel, Primitive, Protocol, SimGrasp, TrialSummary, simulate,
};
use gripper_collision::ParallelGripper;
use mesh_sampling::{MeshSurface, RepairOptions, shapes};
use nalgebra::{Isometry3, Translation3, UnitQuaternion, Vector3};

const W: f64 = 0.035;
const H: f64 = 0.06;

fn top_grasp(z: f64, pitch: f64) -> SimGrasp {
    let down = UnitQuaternion::from_euler_angles(std::f64::consts::PI, 0.0, 0.0);
    let X_OG = Isometry3::from_parts(
        Translation3::new(0.0, 0.0, z),
        down * UnitQuaternion::from_euler_angles(pitch, 0.0, 0.0),
    );
    SimGrasp::new(X_OG, W / pitch.cos()).expect("finite grasp")
}

fn show(name: &str, s: &TrialSummary) {
    println!(
        "{name:<34} {:>3}/{:<3} rate {:.2} Wilson [{:.2}, {:.2}] invalid {} slip {:.4} m  {:?}",
        s.successes,
        s.valid(),
        s.success_rate().unwrap_or(f64::NAN),
        s.wilson_95.0,
        s.wilson_95.1,
        s.invalid,
        s.mean_slip.unwrap_or(f64::NAN),
        s.failure_modes
    );
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let trials: usize = std::env::args().nth(1).map_or(Ok(50), |s| s.parse())?;
    let gripper = ParallelGripper::baxter();
    let protocol = Protocol {
        trials,
        ..Protocol::default()
    };
    let cube = ObjectModel::primitive(Primitive::Cuboid {
        size: Vector3::new(W, W, H),
    })?;
    let t = std::time::Instant::now();
    show(
        "box, antipodal, mid-height",
        &simulate(&top_grasp(0.0, 0.0), &cube, &gripper, &protocol, 1)?,
    );
    show(
        "box, pitched 40 deg",
        &simulate(
            &top_grasp(0.0, 40f64.to_radians()),
            &cube,
            &gripper,
            &protocol,
            1,
        )?,
    );
    let small = ObjectModel::primitive(Primitive::Cuboid {
        size: Vector3::repeat(W),
    })?;
    show(
        "cube 3.5, pitched 40 deg",
        &simulate(
            &top_grasp(0.0, 40f64.to_radians()),
            &small,
            &gripper,
            &protocol,
            1,
        )?,
    );
    let yawed = SimGrasp::new(
        Isometry3::rotation(Vector3::new(0.0, 0.0, 40f64.to_radians()))
            * *top_grasp(0.0, 0.0).X_OG(),
        W / 40f64.to_radians().cos(),
    )?;
    show(
        "box, yawed 40 deg",
        &simulate(&yawed, &cube, &gripper, &protocol, 1)?,
    );
    let indep = Protocol {
        noise: Noise {
            independent_contacts: true,
            ..protocol.noise
        },
        ..protocol
    };
    show(
        "box, independent contact noise",
        &simulate(&top_grasp(0.0, 0.0), &cube, &gripper, &indep, 1)?,
    );
    // Each open finger slides down 1 mm from a face of a box as wide as the jaws allow, the
    // approach tilted 5 degrees about the closing axis.
    let wide = gripper.open_width() - 0.002;
    let snug = ObjectModel::primitive(Primitive::Cuboid {
        size: Vector3::new(W, wide, H),
    })?;
    for prediction in [protocol.engine.prediction_distance, 0.0005] {
        let mut still = Protocol {
            noise: Noise::none(0.5),
            ..protocol
        };
        still.engine.prediction_distance = prediction;
        show(
            &format!("box, 1 mm pass-by, {prediction} m"),
            &simulate(
                &SimGrasp::new(
                    top_grasp(0.0, 0.0).X_OG()
                        * UnitQuaternion::from_euler_angles(0.0, 5f64.to_radians(), 0.0),
                    wide,
                )?,
                &snug,
                &gripper,
                &still,
                1,
            )?,
        );
    }
    let weak = Protocol {
        object_mass: 0.25,
        actuation: grasp_sim::Actuation {
            grip_force: 10.0,
            ..protocol.actuation
        },
        noise: Noise {
            friction_range: [0.1, 0.1],
            ..protocol.noise
        },
        ..protocol
    };
    show(
        "box 0.25 kg, friction 0.1, 10 N",
        &simulate(&top_grasp(0.0, 0.0), &cube, &gripper, &weak, 1)?,
    );
    show(
        "box, 2 mm of pad",
        &simulate(
            &top_grasp(H / 2.0 - 0.002, 0.0),
            &cube,
            &gripper,
            &protocol,
            1,
        )?,
    );
    let slippery = Protocol {
        object_mass: 0.25,
        noise: Noise {
            friction_range: [0.1, 0.1],
            ..protocol.noise
        },
        ..protocol
    };
    show(
        "box 0.25 kg, friction 0.1",
        &simulate(&top_grasp(0.0, 0.0), &cube, &gripper, &slippery, 1)?,
    );
    let heavy = Protocol {
        object_mass: 0.25,
        ..protocol
    };
    show(
        "box 0.25 kg, friction 0.4-0.6",
        &simulate(&top_grasp(0.0, 0.0), &cube, &gripper, &heavy, 1)?,
    );
    let mesh = MeshSurface::from_raw(shapes::cylinder(W / 2.0, H, 32)?, &RepairOptions::default())?;
    for choice in [ColliderChoice::Decomposition, ColliderChoice::Mesh] {
        let model = ObjectModel::from_mesh(&mesh, choice)?;
        show(
            &format!("cylinder, {choice:?}"),
            &simulate(&top_grasp(0.0, 0.0), &model, &gripper, &protocol, 1)?,
        );
    }
    // Step-size check on the pawn: every trial again at 1/960 s.
    let pawn = MeshSurface::from_raw(shapes::pawn(0.1, 48)?, &RepairOptions::default())?;
    let z = 0.81 / 0.98 * 0.1;
    let hit = |y: f64| -> Result<nalgebra::Point3<f64>, Box<dyn std::error::Error>> {
        Ok(pawn
            .cast_ray(
                &nalgebra::Point3::new(0.0, y, z),
                &Vector3::new(0.0, -y, 0.0),
                1.0,
            )?
            .ok_or("ray missed the pawn")?
            .p_OH)
    };
    let head = SimGrasp::from_contacts(hit(-0.2)?, hit(0.2)?, -Vector3::z())?;
    let checked = Protocol {
        half_step_rerun: true,
        ..protocol
    };
    for choice in [ColliderChoice::Decomposition, ColliderChoice::Mesh] {
        let model = ObjectModel::from_mesh(&pawn, choice)?;
        let s = simulate(&head, &model, &gripper, &checked, 1)?;
        show(&format!("pawn head, {choice:?}"), &s);
        println!("    half step: {:?}", s.half_step);
    }
    println!("total {:?}", t.elapsed());
    Ok(())
}
