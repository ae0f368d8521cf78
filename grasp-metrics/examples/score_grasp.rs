//! Scores one two-finger grasp of a 3 cm ball with every metric, by name, and prints the
//! exact epsilon's details.
//!
//! `cargo run -p grasp-metrics --example score_grasp`

use friction_cone::{Contact, ContactModel, Sphere};
use grasp_metrics::{ContactGrasp, GraspMetric, Metric, epsilon_l1, force_closure_line};
use nalgebra::{Point3, Vector3};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let ball = Sphere::new(Point3::origin(), 0.03).ok_or("invalid sphere")?;
    let on_ball = |d: Vector3<f64>| {
        let d = d.normalize();
        Contact::new(Point3::from(d * 0.03), -d)
    };
    // Slightly off antipodal; course parameters mu = 0.5, k = 8, gamma = 0.1 (m).
    let contacts = [
        on_ball(Vector3::new(1.0, 0.1, 0.05))?,
        on_ball(Vector3::new(-1.0, 0.15, -0.1))?,
    ];
    let model = ContactModel::new(0.5, 8, 0.1)?;
    let grasp = ContactGrasp::with_surface_rho(&contacts, model, Point3::origin(), &ball)?;
    println!(
        "rho = {} m (largest distance from the centre of mass to the surface)",
        grasp.rho()
    );

    let line = force_closure_line(&grasp)?;
    println!(
        "line test: closure = {}, angles = {:.2} / {:.2} deg, cone half-angle {:.2} deg",
        line.closure,
        line.angles[0].to_degrees(),
        line.angles[1].to_degrees(),
        line.half_angle.to_degrees()
    );
    let eps = epsilon_l1(&grasp)?;
    println!(
        "exact epsilon = {:.6} ({:?}), hull: {} facets, {} of {} points are vertices",
        eps.epsilon, eps.status, eps.facets, eps.vertices, eps.points
    );
    if let Some(n) = eps.worst_direction {
        println!("worst wrench direction: {:.3?}", n.as_slice());
    }
    for name in Metric::NAMES {
        let metric = Metric::from_name(name)?;
        let score = metric.score(&grasp, Some(&ball))?;
        let better = if metric.higher_is_better() {
            "higher"
        } else {
            "lower"
        };
        println!("{name:>22}: {score:.6}  ({better} is better)");
    }
    Ok(())
}
