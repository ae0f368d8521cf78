//! Plans grasps on a generated 6 cm pawn with the course's defaults and prints each grasp's
//! contacts, score and how many of its rolls are collision-free.
//!
//! `cargo run --release -p grasp-planner --example plan_pawn [seed]`

use grasp_planner::{NoProgress, PlanConfig, PointSource, plan, robust_force_closure};
use mesh_sampling::{MeshSurface, RepairOptions, shapes};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let seed = match std::env::args().nth(1) {
        Some(s) => s.parse()?,
        None => 0,
    };
    // The generated pawn has few vertices, so sample area-uniform points as the course
    // samples vertices on its own finer pawn mesh.
    let mesh = MeshSurface::from_raw(shapes::pawn(0.06, 48)?, &RepairOptions::default())?;
    let cfg = PlanConfig {
        points: PointSource::Surface,
        seed,
        ..PlanConfig::course(robust_force_closure())
    };
    let result = plan(&mesh, &cfg, &NoProgress)?;
    println!(
        "{} grasps ({}), {} candidates scored in {} round(s), {:.1} ms",
        result.grasps.len(),
        result.stop.name(),
        result.counts.scored,
        result.counts.rounds,
        result.timing.planning
    );
    for (i, g) in result.grasps.iter().enumerate() {
        let [a, b] = g.candidate.contacts;
        let p = |v: nalgebra::Point3<f64>| format!("({:.4}, {:.4}, {:.4})", v.x, v.y, v.z);
        println!(
            "#{i}: score {:.2}, width {:.4} m, contacts {} {} (m, frame O), roll {} of {}, {} rolls collision-free",
            g.score,
            g.candidate.width,
            p(a.p_OS),
            p(b.p_OS),
            g.roll_index,
            cfg.orientations,
            g.rolls.len()
        );
    }
    for w in &result.warnings {
        println!("warning: {w}");
    }
    Ok(())
}
