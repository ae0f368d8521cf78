//! Scoring given contact pairs (not the planner's candidates) under many metrics at once.

use friction_cone::{Contact, ContactModel, WrenchSpace};
use grasp_metrics::{
    ContactGrasp, DEFAULT_F_MAX, GraspMetric, Gravity, Metric, MetricError, RobustParams,
    SampledParams, SpanCertificate,
};
use mesh_sampling::{CandidateGrasp, MeshSurface};
use nalgebra::{Point3, Vector6};

use crate::{COURSE_GRAVITY, PlanError, sub_seed};

/// Every grasp-metrics metric (in [`Metric::NAMES`] order) with the load of `mass` (kg) under
/// [`COURSE_GRAVITY`] and the randomised metrics seeded as the planner seeds its own for a
/// run seed `seed` (so scores of given pairs agree with the planner's).
///
/// # Errors
/// [`MetricError::InvalidMass`] when `mass` is not positive and finite.
pub fn all_metrics(mass: f64, seed: u64) -> Result<Vec<Metric>, MetricError> {
    let s = sub_seed(seed, 2);
    let gravity = Gravity::new(mass, COURSE_GRAVITY)?;
    Metric::NAMES
        .iter()
        .map(|name| {
            let m = Metric::from_name(name)?;
            Ok(match m {
                Metric::ForceClosureSpan(_) => Metric::ForceClosureSpan(SpanCertificate::Qp),
                Metric::GravityResistance(_) => Metric::GravityResistance(gravity),
                Metric::GravityMargin { .. } => Metric::GravityMargin {
                    gravity,
                    f_max: DEFAULT_F_MAX,
                },
                Metric::FerrariCannySampled(p) => {
                    Metric::FerrariCannySampled(SampledParams { seed: s, ..p })
                }
                Metric::RobustForceClosure(p) => {
                    Metric::RobustForceClosure(RobustParams { seed: s, ..p })
                }
                other => other,
            })
        })
        .collect()
}

/// Two given points projected onto the mesh: the candidate made of the closest surface points
/// (outward normals there) and how far each given point was from it.
#[derive(Debug, Clone, PartialEq)]
pub struct ProjectedPair {
    /// The projected contacts (m, frame O) with their outward normals, and their distance.
    pub candidate: CandidateGrasp,
    /// Distance from each given point to its projection (m).
    pub distance: [f64; 2],
}

/// Projects the points `p_OA`, `p_OB` (m, frame O) onto `mesh`.
///
/// # Errors
/// [`PlanError::Projection`] naming the contact (0 or 1) whose point was refused (not finite).
pub fn project_pair(mesh: &MeshSurface, points: [[f64; 3]; 2]) -> Result<ProjectedPair, PlanError> {
    let mut surface = Vec::with_capacity(2);
    let mut distance = [0.0; 2];
    for (contact, p) in points.into_iter().enumerate() {
        let pr = mesh
            .project_point(&Point3::from(p))
            .map_err(|source| PlanError::Projection { contact, source })?;
        surface.push(pr.surface_point());
        distance[contact] = pr.distance();
    }
    Ok(ProjectedPair {
        candidate: CandidateGrasp::new(surface[0], surface[1]),
        distance,
    })
}

/// One metric's outcome on one pair.
#[derive(Debug, Clone, PartialEq)]
pub struct MetricScore {
    /// The metric's name ([`GraspMetric::name`]).
    pub metric: &'static str,
    /// The raw score (possibly infinite, e.g. a minimum friction with no solution), or why
    /// it could not be computed: the metric's error, or the pair's when it is no grasp.
    pub score: Result<f64, String>,
}

/// A pair scored under every metric asked for.
#[derive(Debug, Clone, PartialEq)]
pub struct PairScores {
    /// One entry per metric, in the order given.
    pub scores: Vec<MetricScore>,
    /// The grasp's wrench generators (the columns exact epsilon uses, each `[f; tau / rho]`),
    /// when asked for and the pair is a grasp; `Err` when they could not be built.
    pub wrench_generators: Option<Result<Vec<Vector6<f64>>, String>>,
}

/// Scores `candidate` on `mesh` under each of `metrics` with the contact model and wrench
/// space; with `generators` also returns the grasp's wrench generators. A pair that is no
/// grasp (a contact with a bad normal, coincident contacts) gives every metric that error
/// and no generators.
pub fn score_pair(
    candidate: &CandidateGrasp,
    metrics: &[Metric],
    model: ContactModel,
    space: WrenchSpace,
    mesh: &MeshSurface,
    generators: bool,
) -> PairScores {
    let contacts: Result<Vec<Contact>, String> = candidate
        .contacts
        .iter()
        .map(|s| s.to_contact().map_err(|e| e.to_string()))
        .collect();
    let grasp =
        contacts.and_then(|cs| ContactGrasp::new(&cs, model, space).map_err(|e| e.to_string()));
    match &grasp {
        Ok(g) => PairScores {
            scores: metrics
                .iter()
                .map(|m| MetricScore {
                    metric: m.name(),
                    score: m.score(g, Some(mesh)).map_err(|e| e.to_string()),
                })
                .collect(),
            wrench_generators: generators.then(|| g.wrench_generators().map_err(|e| e.to_string())),
        },
        Err(e) => PairScores {
            scores: metrics
                .iter()
                .map(|m| MetricScore {
                    metric: m.name(),
                    score: Err(e.clone()),
                })
                .collect(),
            wrench_generators: None,
        },
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{RhoChoice, contact_model, wrench_space};
    use mesh_sampling::{RepairOptions, shapes};
    use nalgebra::Vector3;

    /// A 3 x 5 x 8 cm box centred at the origin of O.
    fn block() -> MeshSurface {
        let raw = shapes::cuboid(Vector3::new(0.03, 0.05, 0.08)).unwrap();
        MeshSurface::from_raw(raw, &RepairOptions::default()).unwrap()
    }

    #[test]
    fn all_metrics_carry_the_mass_and_the_planner_seed() {
        let metrics = all_metrics(0.3, 7).unwrap();
        let names: Vec<_> = metrics.iter().map(|m| m.name()).collect();
        assert_eq!(names, Metric::NAMES);
        let gravity = Gravity::new(0.3, COURSE_GRAVITY).unwrap();
        assert_eq!(metrics[4], Metric::GravityResistance(gravity));
        let Metric::RobustForceClosure(p) = metrics[9] else {
            panic!("robust force closure is last");
        };
        assert_eq!(p.seed, sub_seed(7, 2));
        let Metric::FerrariCannySampled(p) = metrics[6] else {
            panic!("sampled Ferrari-Canny is seventh");
        };
        assert_eq!(p.seed, sub_seed(7, 2));
        assert!(matches!(
            all_metrics(-1.0, 0),
            Err(MetricError::InvalidMass { .. })
        ));
    }

    #[test]
    fn given_points_land_on_the_nearest_face() {
        let mesh = block();
        let p = project_pair(&mesh, [[0.02, 0.0, 0.01], [0.0, -0.03, -0.01]]).unwrap();
        let [a, b] = p.candidate.contacts;
        assert!((a.p_OS - Point3::new(0.015, 0.0, 0.01)).norm() < 1e-12);
        assert!((a.n_out_O.into_inner() - Vector3::x()).norm() < 1e-12);
        assert!((b.p_OS - Point3::new(0.0, -0.025, -0.01)).norm() < 1e-12);
        assert!((p.distance[0] - 0.005).abs() < 1e-12);
        assert!((p.distance[1] - 0.005).abs() < 1e-12);
        assert!(
            (p.candidate.width - (0.015f64.powi(2) + 0.025f64.powi(2) + 0.02f64.powi(2)).sqrt())
                .abs()
                < 1e-12
        );
        let bad = project_pair(&mesh, [[0.0; 3], [f64::NAN, 0.0, 0.0]]);
        assert!(matches!(bad, Err(PlanError::Projection { contact: 1, .. })));
    }

    #[test]
    fn an_antipodal_pair_scores_closure_and_zero_friction() {
        let mesh = block();
        let model = contact_model(0.5, 8, 0.1).unwrap();
        let space = wrench_space(&mesh, RhoChoice::Auto).unwrap();
        let metrics = [Metric::ForceClosureLine, Metric::MinFriction];
        let pair = project_pair(&mesh, [[0.02, 0.0, 0.0], [-0.02, 0.0, 0.0]]).unwrap();
        assert!((pair.candidate.width - 0.03).abs() < 1e-12);
        let s = score_pair(&pair.candidate, &metrics, model, space, &mesh, true);
        assert_eq!(s.scores[0].metric, "force_closure");
        assert_eq!(s.scores[0].score, Ok(1.0));
        assert_eq!(s.scores[1].metric, "min_friction");
        assert!(s.scores[1].score.clone().unwrap().abs() < 1e-12);
        // Soft fingers: 8 facets, each with both torsion signs, per contact.
        let cols = s.wrench_generators.unwrap().unwrap();
        assert_eq!(cols.len(), 2 * 8 * 2);
        // Unit normal force along the inward normal: contact 0 pushes along -x.
        assert!(cols[..16].iter().all(|c| (c[0] + 1.0).abs() < 1e-12));
        assert_eq!(
            score_pair(&pair.candidate, &metrics, model, space, &mesh, false).wrench_generators,
            None
        );
    }

    #[test]
    fn coincident_contacts_fail_every_metric_with_the_same_reason() {
        let mesh = block();
        let model = contact_model(0.5, 8, 0.1).unwrap();
        let space = wrench_space(&mesh, RhoChoice::Auto).unwrap();
        let pair = project_pair(&mesh, [[0.02, 0.0, 0.0], [0.02, 0.0, 0.0]]).unwrap();
        let metrics = all_metrics(0.25, 0).unwrap();
        let s = score_pair(&pair.candidate, &metrics, model, space, &mesh, true);
        assert_eq!(s.scores.len(), metrics.len());
        let first = s.scores[0].score.clone().unwrap_err();
        assert!(!first.is_empty());
        assert!(s.scores.iter().all(|m| m.score == Err(first.clone())));
        assert_eq!(s.wrench_generators, None);
    }
}
