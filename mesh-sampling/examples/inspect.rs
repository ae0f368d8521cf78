//! Load a mesh file (or, without arguments, a generated pawn), repair it, print its report and
//! sample grasp candidates on it.
//!
//! ```text
//! cargo run -p mesh-sampling --example inspect -- path/to/part.stl 0.0254
//! ```

use mesh_sampling::{
    AntipodalSampling, CandidateFilter, LoadOptions, MeshSurface, PairSampling, RepairOptions,
    sample_antipodal, sample_pairs, sample_vertices, shapes,
};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let mesh = match args.first() {
        Some(path) => {
            let scale = args
                .get(1)
                .map(|s| s.parse::<f64>())
                .transpose()?
                .unwrap_or(1.0);
            MeshSurface::load(
                path,
                &LoadOptions::new().with_scale(scale),
                &RepairOptions::default(),
            )?
        }
        None => MeshSurface::from_raw(
            shapes::pawn(0.15, 64)?.unwelded().flipped(),
            &RepairOptions::default(),
        )?,
    };
    let r = mesh.report();
    println!("{r:#?}");
    println!("{:#?}", mesh.mass_properties());

    let filter = CandidateFilter::new(0.01, 0.04);
    let n = mesh.vertices().len().min(1000);
    let samples = sample_vertices(&mesh, n, 1)?;
    let pairs = sample_pairs(&mesh, &samples, &PairSampling::course(filter), 2)?;
    let fc = pairs
        .grasps
        .iter()
        .filter(|g| g.satisfies_line_test(0.5).unwrap_or(false))
        .count();
    println!(
        "course pairs: {} candidates in {} draws ({:?}), {fc} pass the line test at mu = 0.5",
        pairs.grasps.len(),
        pairs.draws,
        pairs.stop
    );
    let anti = sample_antipodal(&mesh, &AntipodalSampling::new(filter, 0.5, 100), 3)?;
    println!(
        "antipodal: {} candidates in {} rays ({:?}), rejected {:?}",
        anti.grasps.len(),
        anti.draws,
        anti.stop,
        anti.rejected
    );
    Ok(())
}
