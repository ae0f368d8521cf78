//! A two-finger antipodal grasp of a 4 cm part: prints the contact frames, the pyramid edges
//! of each contact in the object frame O and the 6 x 18 grasp map.
//!
//! Run with `cargo run -p friction-cone --example antipodal`.

use friction_cone::{Column, Contact, ContactModel, GraspMap, WrenchSpace};
use nalgebra::{DVector, Point3, Vector3};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    // Fingers at x = +-2 cm pushing towards each other (inward normals).
    let contacts = [
        Contact::new(Point3::new(0.02, 0.0, 0.0), Vector3::new(-1.0, 0.0, 0.0))?,
        Contact::new(Point3::new(-0.02, 0.0, 0.0), Vector3::new(1.0, 0.0, 0.0))?,
    ];
    // The course model: mu = 0.5, k = 8 inscribed facets, gamma = 0.1 m soft-finger torsion.
    let model = ContactModel::new(0.5, 8, 0.1)?;
    // Torques about the centre of mass at the origin, divided by rho = 2 cm.
    let space = WrenchSpace::new(Point3::origin(), 0.02)?;
    let g = GraspMap::new(&contacts, model, space)?;

    for (i, c) in contacts.iter().enumerate() {
        let f = c.frame();
        println!(
            "contact {i}: p_O = {} m, n_O = {}, t1_O = {}, t2_O = {}",
            show(&c.position().coords),
            show(&c.normal()),
            show(&f.t1()),
            show(&f.t2()),
        );
        for (j, e) in model.force_generators_O(c).enumerate() {
            println!("  edge {j}: f_O = {} N", show(&e));
        }
    }

    println!(
        "\ngrasp map G ({} x {}), columns contact-major: edges 0..7, torsion",
        g.matrix().nrows(),
        g.ncols()
    );
    print!("{:>10}", "");
    for col in 0..g.ncols() {
        let (i, kind) = g.column_kind(col).expect("column in range");
        let label = match kind {
            Column::Edge(j) => format!("c{i}e{j}"),
            Column::Normal => format!("c{i}n"),
            Column::Torsion => format!("c{i}tau"),
        };
        print!("{label:>8}");
    }
    println!();
    for (r, name) in ["f_x", "f_y", "f_z", "tau_x/rho", "tau_y/rho", "tau_z/rho"]
        .iter()
        .enumerate()
    {
        print!("{name:>10}");
        for col in 0..g.ncols() {
            print!("{:>8.3}", tidy(g.matrix()[(r, col)]));
        }
        println!();
    }

    // Squeeze with 1 N per edge on both fingers: the net wrench vanishes.
    let alpha = DVector::from_fn(g.ncols(), |col, _| match g.column_kind(col) {
        Some((_, Column::Edge(_))) => 1.0,
        _ => 0.0,
    });
    let w = g.matrix() * &alpha;
    println!(
        "\nsqueeze: normal force {} N per finger, net wrench norm {:.1e}",
        g.normal_force(alpha.as_slice(), 0),
        w.norm()
    );
    Ok(())
}

/// Rounding noise such as `-1e-17` would print as `-0.000`; show it as zero.
fn tidy(v: f64) -> f64 {
    if v.abs() < 1e-12 { 0.0 } else { v }
}

fn show(v: &Vector3<f64>) -> String {
    format!("[{:+.4}, {:+.4}, {:+.4}]", tidy(v.x), tidy(v.y), tidy(v.z))
}
