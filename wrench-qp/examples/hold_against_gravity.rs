//! The smallest finger forces that hold a 0.25 kg part against gravity, from both backends,
//! and what happens to a torque about the grasp axis with and without soft-finger torsion.
//!
//! Run with `cargo run -p wrench-qp --example hold_against_gravity`.

use friction_cone::{Contact, ContactModel, WrenchSpace};
use nalgebra::{Point3, Vector3, Vector6};
use wrench_qp::{ClarabelSolver, FrictionCone, Outcome, Problem, QpError};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let contacts = [
        Contact::new(Point3::new(0.02, 0.0, 0.0), -Vector3::x())?,
        Contact::new(Point3::new(-0.02, 0.0, 0.0), Vector3::x())?,
    ];
    let space = WrenchSpace::unscaled(Point3::origin())?;
    let problem = Problem::from_contacts(&contacts, ContactModel::new(0.5, 8, 0.1)?, space)?;
    let gravity = Vector6::new(0.0, 0.0, 9.81 * 0.25, 0.0, 0.0, 0.0);

    report("dedicated", problem.solve(&gravity))?;
    report(
        "clarabel pyramid",
        ClarabelSolver::new(&problem, FrictionCone::Pyramid).solve(&gravity),
    )?;
    report(
        "clarabel circular",
        ClarabelSolver::new(&problem, FrictionCone::Circular).solve(&gravity),
    )?;

    let twist = Vector6::new(0.0, 0.0, 0.0, 0.05, 0.0, 0.0);
    let point = Problem::from_contacts(&contacts, ContactModel::new(0.5, 8, 0.0)?, space)?;
    report("twist, soft fingers", problem.solve(&twist))?;
    report("twist, point contacts", point.solve(&twist))?;
    Ok(())
}

fn report(label: &str, outcome: Result<Outcome, QpError>) -> Result<(), QpError> {
    match outcome? {
        Outcome::Solved(s) => {
            println!(
                "{label}: |alpha|^2 = {:.4}, residual {:.1e}",
                s.objective, s.residual
            );
            for (i, (f, t)) in s.forces_O.iter().zip(&s.torsions).enumerate() {
                println!(
                    "  contact {i}: f_O = ({:+.4}, {:+.4}, {:+.4}) N, torsion {:+.5} N m",
                    f.x, f.y, f.z, t
                );
            }
        }
        Outcome::Infeasible(i) => println!("{label}: infeasible, {:?}", i.certificate),
    }
    Ok(())
}
