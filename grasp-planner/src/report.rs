//! Why a planning run stopped and, when it found nothing, what a user could change: plain
//! data a front end turns into its own words (and its own option names).

use mesh_sampling::{BoundingBox, MeshSurface};
use nalgebra::Vector3;

use crate::{PlanConfig, PlanResult, PlanStop};

/// The largest group of rejections of a run that returned no grasp, with the numbers a user
/// needs to act on it. Checked in this order, the first that applies wins.
#[derive(Debug, Clone, PartialEq)]
pub enum NoGraspReason {
    /// Nothing was scored and the width filter rejected at least as many draws as the height
    /// filter (for the antipodal sampler, with its rays that met nothing within `max_width`),
    /// or the object's smallest extent is over ten times `max_width` (a file not in
    /// metres: whatever else rejected the draws, their width is what is wrong): no two
    /// candidate contacts are `min_width..max_width` apart.
    Width {
        /// [`PlanConfig::min_width`] (m).
        min_width: f64,
        /// [`PlanConfig::max_width`] (m).
        max_width: f64,
        /// The mesh's bounding-box size (m, axes of O).
        extent: Vector3<f64>,
        /// The smallest extent is over ten times `max_width`: the file is likely not in metres.
        likely_not_metres: bool,
    },
    /// Nothing was scored: every candidate had a contact within `min_height` of the table.
    TooLow {
        /// [`PlanConfig::min_height`] (m).
        min_height: f64,
        /// The mesh's bounding-box size (m, axes of O).
        extent: Vector3<f64>,
    },
    /// Every collision-free grasp given to the robot's reach check was rejected.
    Unreachable {
        /// Grasps the reach check tried.
        reach_checked: usize,
    },
    /// Every collision-free grasp of a pfc-ranked run holds with a probability below
    /// [`crate::PfcRanking::min_probability`].
    Unlikely {
        /// The floor.
        min_probability: f64,
        /// Collision-free grasps below it.
        unlikely: usize,
    },
    /// Every collision-checked grasp collides at every roll.
    AllCollide {
        /// Grasps collision-checked.
        collision_checked: usize,
        /// [`PlanConfig::orientations`]: rolls tried per grasp.
        orientations: usize,
    },
    /// Candidates were scored but none became feasible in the rounds run.
    NoneFeasible {
        /// Candidates scored.
        scored: usize,
    },
}

impl PlanResult {
    /// Why the run stopped, in words (no option names): how many feasible grasps of
    /// `cfg.top` were found in how many rounds. `cfg` is the configuration of the run.
    pub fn stop_message(&self, cfg: &PlanConfig) -> String {
        let n = self.grasps.len();
        match self.stop {
            PlanStop::FoundTop => {
                format!(
                    "found {n} feasible grasps in {} round(s)",
                    self.counts.rounds
                )
            }
            PlanStop::RoundLimit => format!(
                "round limit hit: {n} of {} feasible grasps after {} round(s) of {} candidates",
                cfg.top, self.counts.rounds, cfg.pairs
            ),
            PlanStop::CandidatesExhausted => format!(
                "candidates exhausted: the sampler's draw budget ran out after {} round(s); {n} of {} feasible grasps",
                self.counts.rounds, cfg.top
            ),
        }
    }

    /// Why no grasp was found (`None` when grasps were): the largest group of rejections.
    /// `cfg` and `mesh` are the run's.
    pub fn no_grasp_reason(&self, cfg: &PlanConfig, mesh: &MeshSurface) -> Option<NoGraspReason> {
        if !self.grasps.is_empty() {
            return None;
        }
        let c = &self.counts;
        let r = &c.rejected;
        // The extent on the table, in the frame the run planned in.
        let b = match self.rest {
            Some(_) => BoundingBox::of_points(mesh.vertices().iter().map(|p| self.X_TO * p))
                .unwrap_or(mesh.report().bounding_box),
            None => mesh.report().bounding_box,
        };
        let extent = b.max - b.min;
        let likely_not_metres = extent.min() > 10.0 * cfg.max_width;
        // The antipodal sampler casts its ray no farther than `max_width`: a miss is an
        // opposite contact too far away.
        let too_wide = r.width
            + match cfg.sampler {
                crate::Sampler::Antipodal => r.missed,
                crate::Sampler::Pairs => 0,
            };
        Some(
            if c.scored == 0 && (too_wide >= r.too_low || likely_not_metres) {
                NoGraspReason::Width {
                    min_width: cfg.min_width,
                    max_width: cfg.max_width,
                    extent,
                    likely_not_metres,
                }
            } else if c.scored == 0 {
                NoGraspReason::TooLow {
                    min_height: cfg.min_height,
                    extent,
                }
            } else if c.reach_checked > 0 && c.reach_rejected == c.reach_checked {
                NoGraspReason::Unreachable {
                    reach_checked: c.reach_checked,
                }
            } else if let (true, crate::Ranking::Pfc(r)) = (c.unlikely > 0, &cfg.ranking) {
                NoGraspReason::Unlikely {
                    min_probability: r.min_probability,
                    unlikely: c.unlikely,
                }
            } else if c.collision_checked > 0 && c.collision_rejected == c.collision_checked {
                NoGraspReason::AllCollide {
                    collision_checked: c.collision_checked,
                    orientations: cfg.orientations,
                }
            } else {
                NoGraspReason::NoneFeasible { scored: c.scored }
            },
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{NoProgress, PlanCounts, PlanTiming, PointSource, plan, robust_force_closure};
    use mesh_sampling::{RepairOptions, shapes};

    /// A 3.2 cm wide, 9 cm tall cylinder, centred at the origin of O.
    fn cylinder() -> MeshSurface {
        let raw = shapes::cylinder(0.016, 0.09, 48).unwrap();
        MeshSurface::from_raw(raw, &RepairOptions::default()).unwrap()
    }

    fn empty(stop: PlanStop, counts: PlanCounts) -> PlanResult {
        PlanResult {
            grasps: Vec::new(),
            stop,
            counts,
            timing: PlanTiming::default(),
            rho: 0.05,
            table_z: 0.0,
            rest: None,
            X_TO: nalgebra::Isometry3::identity(),
            warnings: Vec::new(),
        }
    }

    #[test]
    fn stop_messages_give_counts_of_the_run() {
        let cfg = PlanConfig::course(robust_force_closure());
        let counts = PlanCounts {
            rounds: 3,
            ..PlanCounts::default()
        };
        let r = empty(PlanStop::RoundLimit, counts.clone());
        assert_eq!(
            r.stop_message(&cfg),
            "round limit hit: 0 of 5 feasible grasps after 3 round(s) of 500 candidates"
        );
        let r = empty(PlanStop::CandidatesExhausted, counts);
        assert_eq!(
            r.stop_message(&cfg),
            "candidates exhausted: the sampler's draw budget ran out after 3 round(s); 0 of 5 feasible grasps"
        );
    }

    #[test]
    fn a_real_run_reports_what_it_found_and_no_reason() {
        let mesh = cylinder();
        let cfg = PlanConfig {
            points: PointSource::Surface,
            pairs: 150,
            orientations: 36,
            ..PlanConfig::course(robust_force_closure())
        };
        let r = plan(&mesh, &cfg, &NoProgress).unwrap();
        assert_eq!(
            r.stop_message(&cfg),
            format!("found 5 feasible grasps in {} round(s)", r.counts.rounds)
        );
        assert_eq!(r.no_grasp_reason(&cfg, &mesh), None);
        // Both contacts 0.5 m above a 9 cm object: nothing passes the height filter.
        let high = PlanConfig {
            min_height: 0.5,
            ..cfg
        };
        let r = plan(&mesh, &high, &NoProgress).unwrap();
        let Some(NoGraspReason::TooLow { min_height, extent }) = r.no_grasp_reason(&high, &mesh)
        else {
            panic!("{:?}", r.no_grasp_reason(&high, &mesh));
        };
        assert_eq!(min_height, 0.5);
        assert!((extent.z - 0.09).abs() < 1e-12);
        assert!((extent.x - 0.032).abs() < 1e-12);
    }

    #[test]
    fn the_largest_rejection_group_decides_the_reason() {
        let mesh = cylinder();
        let cfg = PlanConfig::course(robust_force_closure());
        let reason = |counts: PlanCounts| {
            empty(PlanStop::RoundLimit, counts)
                .no_grasp_reason(&cfg, &mesh)
                .unwrap()
        };
        let mut c = PlanCounts::default();
        c.rejected.width = 10;
        c.rejected.too_low = 10;
        let Some(NoGraspReason::Width {
            min_width,
            max_width,
            likely_not_metres,
            ..
        }) = Some(reason(c.clone()))
        else {
            panic!("width ties go to the width filter");
        };
        assert_eq!((min_width, max_width), (0.01, 0.04));
        // 3.2 cm is not over ten times the 4 cm opening.
        assert!(!likely_not_metres);
        c.rejected.too_low = 11;
        assert!(matches!(reason(c.clone()), NoGraspReason::TooLow { .. }));
        c.scored = 40;
        c.collision_checked = 5;
        c.collision_rejected = 5;
        c.reach_checked = 2;
        c.reach_rejected = 2;
        assert_eq!(
            reason(c.clone()),
            NoGraspReason::Unreachable { reach_checked: 2 }
        );
        c.reach_rejected = 1;
        assert_eq!(
            reason(c.clone()),
            NoGraspReason::AllCollide {
                collision_checked: 5,
                orientations: 100
            }
        );
        c.collision_rejected = 4;
        assert_eq!(reason(c), NoGraspReason::NoneFeasible { scored: 40 });
        // The antipodal sampler's rays that find no opposite contact within max_width are
        // too-wide draws; the pair sampler counts no misses.
        let mut c = PlanCounts::default();
        c.rejected.too_low = 10;
        c.rejected.missed = 8;
        c.rejected.width = 2;
        let antipodal = PlanConfig::physical();
        let r = empty(PlanStop::CandidatesExhausted, c.clone());
        assert!(matches!(
            r.no_grasp_reason(&antipodal, &mesh),
            Some(NoGraspReason::Width { .. })
        ));
        assert!(matches!(reason(c), NoGraspReason::TooLow { .. }));
    }

    #[test]
    fn a_mesh_in_millimetres_is_flagged() {
        let raw = shapes::cylinder(16.0, 90.0, 48).unwrap();
        let mesh = MeshSurface::from_raw(raw, &RepairOptions::default()).unwrap();
        let cfg = PlanConfig::course(robust_force_closure());
        let mut c = PlanCounts::default();
        c.rejected.width = 1;
        let r = empty(PlanStop::CandidatesExhausted, c.clone());
        assert!(matches!(
            r.no_grasp_reason(&cfg, &mesh),
            Some(NoGraspReason::Width {
                likely_not_metres: true,
                ..
            })
        ));
        // The antipodal sampler drops too-wide rays before they are counted, so its run
        // may count only the height filter's rejections: the units still decide.
        c.rejected.width = 0;
        c.rejected.too_low = 7;
        let r = empty(PlanStop::CandidatesExhausted, c.clone());
        assert!(matches!(
            r.no_grasp_reason(&cfg, &mesh),
            Some(NoGraspReason::Width {
                likely_not_metres: true,
                ..
            })
        ));
        // In metres, the same counts are the height filter's.
        let metres = MeshSurface::from_raw(
            shapes::cylinder(0.016, 0.09, 48).unwrap(),
            &RepairOptions::default(),
        )
        .unwrap();
        assert!(matches!(
            r.no_grasp_reason(&cfg, &metres),
            Some(NoGraspReason::TooLow { .. })
        ));
    }
}
