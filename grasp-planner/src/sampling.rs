//! The candidate stage: sample points, then each round's contact pairs through the filter.

use mesh_sampling::{
    AntipodalSampling, CandidateFilter, Candidates, MeshSurface, PairSampling, SurfaceSample,
    sample_antipodal, sample_pairs, sample_surface, sample_vertices,
};

use crate::{PlanConfig, PlanError, PointSource, Sampler, sub_seed};

/// The N sample points of a run (empty for the antipodal sampler, which needs none). With
/// [`PointSource::Vertices`] on a mesh of fewer than N vertices, all of them, once.
///
/// # Errors
/// [`PlanError::Samples`] when the vertex sampler refuses the count.
pub fn sample_points(
    mesh: &MeshSurface,
    cfg: &PlanConfig,
) -> Result<Vec<SurfaceSample>, PlanError> {
    Ok(match cfg.sampler {
        Sampler::Pairs => match cfg.points {
            PointSource::Vertices => sample_vertices(
                mesh,
                cfg.samples.min(mesh.vertices().len()),
                sub_seed(cfg.seed, 1),
            )
            .map_err(|source| PlanError::Samples {
                samples: cfg.samples,
                source,
            })?,
            PointSource::Surface => sample_surface(mesh, cfg.samples, sub_seed(cfg.seed, 1)),
        },
        Sampler::Antipodal => Vec::new(),
    })
}

/// The candidates of round `round` (0-based): `cfg.pairs` of them unless the draw budget
/// runs out (200 draws per pair for the pair sampler, 100 rays per candidate for antipodal).
///
/// # Errors
/// [`PlanError::Candidates`] when the sampler refuses its parameters.
pub fn draw_round(
    mesh: &MeshSurface,
    cfg: &PlanConfig,
    samples: &[SurfaceSample],
    round: usize,
) -> Result<Candidates, PlanError> {
    let round_seed = sub_seed(cfg.seed, 100 + round as u64);
    let filter = CandidateFilter::new(cfg.min_width, cfg.max_width).with_min_height(cfg.min_height);
    match cfg.sampler {
        Sampler::Pairs => {
            let settings = PairSampling {
                filter,
                target: cfg.pairs,
                max_draws: cfg.pairs.saturating_mul(200),
            };
            sample_pairs(mesh, samples, &settings, round_seed)
        }
        Sampler::Antipodal => {
            // The margin narrows the cone the rays are drawn in and the line test they pass.
            let mu = (cfg.mu.atan() - cfg.antipodal_margin_rad).max(0.0).tan();
            let settings = AntipodalSampling::new(filter, mu, cfg.pairs);
            sample_antipodal(mesh, &settings, round_seed)
        }
    }
    .map_err(PlanError::Candidates)
}
