//! The planner's stages one by one, its errors, and its invariants (rigid motion, threads,
//! seeds), on generated meshes.

use grasp_metrics::{GraspMetric, Metric};
use grasp_planner::*;
use gripper_collision::ObjectGeometry;
use mesh_sampling::{MeshSurface, RepairOptions, shapes};
use nalgebra::{Isometry3, Translation3, Vector3};
use proptest::prelude::*;

fn cylinder() -> MeshSurface {
    let raw = shapes::cylinder(0.016, 0.09, 48).unwrap();
    MeshSurface::from_raw(raw, &RepairOptions::default()).unwrap()
}

/// A quick configuration: area-uniform points (the generated cylinder has few vertices),
/// fewer pairs and rolls than the course so each test plans in milliseconds.
fn quick() -> PlanConfig {
    PlanConfig {
        points: PointSource::Surface,
        pairs: 150,
        orientations: 36,
        ..PlanConfig::course(robust_force_closure())
    }
}

#[test]
fn every_returned_roll_is_collision_free_and_the_chosen_one_is_the_first() {
    let mesh = cylinder();
    let cfg = quick();
    let result = plan(&mesh, &cfg, &NoProgress).unwrap();
    assert_eq!(result.stop, PlanStop::FoundTop);
    assert_eq!(result.stop.name(), "found_top");
    assert_eq!(result.grasps.len(), cfg.top);
    let object = ObjectGeometry::from_triangles(mesh.vertices(), mesh.triangles()).unwrap();
    let checks = checks(&object, &cfg, result.table_z).unwrap();
    for g in &result.grasps {
        let rolls = collision_free_rolls(&g.candidate, &cfg.gripper, &checks);
        let indices = |r: &[Roll]| r.iter().map(|r| r.index).collect::<Vec<_>>();
        assert_eq!(indices(&g.rolls), indices(&rolls));
        assert!(g.rolls.iter().zip(&rolls).all(|(a, b)| a.X_OG == b.X_OG));
        // Without a roll filter the chosen roll is the first collision-free one.
        let first = check(&g.candidate, &cfg.gripper, &checks, cfg.orientations).unwrap();
        assert_eq!((first.index, first.X_OG), (g.roll_index, g.X_OG));
        assert_eq!(g.rolls[0].index, g.roll_index);
        let n = cfg.orientations;
        let others = g.other_rolls(n);
        assert_eq!(others.len(), g.rolls.len() - 1);
        let dist = |r: &Roll| {
            let d = r.index.abs_diff(g.roll_index);
            d.min(n - d)
        };
        assert!(others.iter().all(|r| r.index != g.roll_index));
        assert!(others.windows(2).all(|w| dist(&w[0]) <= dist(&w[1])));
        // Each roll's frame closes along the contacts' axis (G's y) at their midpoint.
        let [a, b] = g.candidate.contacts;
        let mid = nalgebra::center(&a.p_OS, &b.p_OS);
        for r in &g.rolls {
            assert!((r.X_OG.translation.vector - mid.coords).norm() < 1e-12);
            let y = r.X_OG.rotation * Vector3::y();
            assert!(y.cross(&(b.p_OS - a.p_OS)).norm() < 1e-9 * g.candidate.width.max(1.0));
        }
    }
    // Ranked best first, normalised against the best scored candidate.
    assert!(result.grasps.windows(2).all(|w| w[0].score >= w[1].score));
    assert!(result.grasps.iter().all(|g| g.normalized_score <= 1.0));
}

#[test]
fn bad_configurations_name_their_field() {
    let mesh = cylinder();
    let cases: Vec<(&str, PlanConfig)> = vec![
        (
            "samples",
            PlanConfig {
                samples: 1,
                ..quick()
            },
        ),
        (
            "pairs",
            PlanConfig {
                pairs: 0,
                ..quick()
            },
        ),
        ("top", PlanConfig { top: 0, ..quick() }),
        (
            "orientations",
            PlanConfig {
                orientations: 0,
                ..quick()
            },
        ),
        (
            "max_rounds",
            PlanConfig {
                max_rounds: 0,
                ..quick()
            },
        ),
        (
            "table_clearance",
            PlanConfig {
                table_clearance: f64::NAN,
                ..quick()
            },
        ),
        (
            "min_height",
            PlanConfig {
                min_height: -0.01,
                ..quick()
            },
        ),
        (
            "rho",
            PlanConfig {
                rho: RhoChoice::Value(0.0),
                ..quick()
            },
        ),
    ];
    for (field, cfg) in cases {
        let e = plan(&mesh, &cfg, &NoProgress).unwrap_err();
        assert_eq!(e.field(), Some(field), "{e}");
        assert!(e.to_string().starts_with(field), "{e}");
    }
    let wide = PlanConfig {
        max_width: 0.2,
        ..quick()
    };
    let e = plan(&mesh, &wide, &NoProgress).unwrap_err();
    assert!(
        matches!(e, PlanError::WidthsOutsideGripper { opening_max, .. } if opening_max == 0.04)
    );
    // Reversed or non-finite bounds are the bounds' own fault, even inside the opening.
    for (min_width, max_width) in [(0.03, 0.02), (0.02, f64::NAN)] {
        let e = plan(
            &mesh,
            &PlanConfig {
                min_width,
                max_width,
                ..quick()
            },
            &NoProgress,
        )
        .unwrap_err();
        assert!(matches!(e, PlanError::InvalidWidths { .. }), "{e}");
    }
    for (mu, facets) in [(-0.5, 8), (0.5, 2)] {
        let e = plan(
            &mesh,
            &PlanConfig {
                mu,
                facets,
                ..quick()
            },
            &NoProgress,
        )
        .unwrap_err();
        assert!(matches!(e, PlanError::ContactModel(_)), "{e}");
        assert_eq!(e.field(), None);
    }
}

#[test]
fn a_mesh_with_fewer_vertices_than_samples_uses_each_once_and_says_so() {
    let raw = shapes::cuboid(Vector3::new(0.03, 0.03, 0.05)).unwrap();
    let mesh = MeshSurface::from_raw(raw, &RepairOptions::default()).unwrap();
    let cfg = PlanConfig {
        sampler: Sampler::Pairs,
        points: PointSource::Vertices,
        min_height: 0.0,
        ..quick()
    };
    let samples = sample_points(&mesh, &cfg).unwrap();
    assert_eq!(samples.len(), mesh.vertices().len());
    let mut seen: Vec<_> = samples.iter().map(|s| s.p_OS).collect();
    seen.sort_by(|a, b| {
        a.coords
            .as_slice()
            .partial_cmp(b.coords.as_slice())
            .unwrap()
    });
    seen.dedup();
    assert_eq!(seen.len(), mesh.vertices().len(), "each vertex once");
    let result = plan(&mesh, &cfg, &NoProgress).unwrap();
    assert_eq!(result.counts.sampled, mesh.vertices().len());
    let n = mesh.vertices().len();
    assert!(
        result.warnings.iter().any(|w| w.contains(&format!(
            "asked for 1000 vertices but the mesh has only {n}"
        ))),
        "{:?}",
        result.warnings
    );
    // The antipodal sampler needs no sample points.
    let antipodal = PlanConfig {
        sampler: Sampler::Antipodal,
        ..cfg
    };
    assert!(sample_points(&mesh, &antipodal).unwrap().is_empty());
}

#[test]
fn a_round_draws_filtered_candidates_from_its_own_seed() {
    let mesh = cylinder();
    let cfg = PlanConfig {
        min_height: 0.02,
        ..quick()
    };
    let samples = sample_points(&mesh, &cfg).unwrap();
    assert_eq!(samples.len(), cfg.samples);
    let table = mesh.lowest_z();
    let r0 = draw_round(&mesh, &cfg, &samples, 0).unwrap();
    assert_eq!(r0.grasps.len(), cfg.pairs);
    for c in &r0.grasps {
        assert!(
            c.width >= cfg.min_width && c.width <= cfg.max_width,
            "{}",
            c.width
        );
        assert!(
            c.contacts
                .iter()
                .all(|p| p.p_OS.z - table >= cfg.min_height)
        );
    }
    let again = draw_round(&mesh, &cfg, &samples, 0).unwrap();
    let r1 = draw_round(&mesh, &cfg, &samples, 1).unwrap();
    let firsts = |c: &mesh_sampling::Candidates| c.grasps[0].contacts[0].p_OS;
    assert_eq!(firsts(&r0), firsts(&again));
    assert_ne!(firsts(&r0), firsts(&r1));
}

#[test]
fn the_scorer_is_the_metric_on_the_candidate_as_a_grasp() {
    let mesh = cylinder();
    let cfg = quick();
    let model = contact_model(cfg.mu, cfg.facets, cfg.gamma).unwrap();
    let space = wrench_space(&mesh, RhoChoice::Auto).unwrap();
    // Auto rho is the largest distance from the centre of mass to the surface: on a
    // 1.6 cm x 9 cm cylinder standing at z = 0, the rim's sqrt(0.016^2 + 0.045^2).
    assert!(
        (space.rho() - (0.016f64.hypot(0.045))).abs() < 1e-6,
        "{}",
        space.rho()
    );
    assert_eq!(
        wrench_space(&mesh, RhoChoice::Value(0.07)).unwrap().rho(),
        0.07
    );
    assert!(matches!(
        wrench_space(&mesh, RhoChoice::Value(-1.0)),
        Err(PlanError::WrenchSpace(_))
    ));
    let samples = sample_points(&mesh, &cfg).unwrap();
    let pool = draw_round(&mesh, &cfg, &samples, 0).unwrap().grasps;
    let scorer = Scorer::new(Metric::ExactEpsilon, model, space);
    assert_eq!(scorer.metric(), &Metric::ExactEpsilon);
    for c in pool.iter().take(20) {
        let direct = Metric::ExactEpsilon
            .score(&scorer.grasp(c).unwrap(), Some(&mesh))
            .unwrap();
        assert_eq!(scorer.score(c, &mesh).unwrap(), direct);
    }
}

#[test]
fn the_result_does_not_depend_on_the_thread_count_and_follows_the_seed() {
    let mesh = cylinder();
    let cfg = quick();
    let on = |threads: usize, cfg: &PlanConfig| {
        rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap()
            .install(|| plan(&mesh, cfg, &NoProgress).unwrap())
    };
    let frames = |r: &PlanResult| r.grasps.iter().map(|g| g.X_OG).collect::<Vec<_>>();
    let one = on(1, &cfg);
    let two = on(2, &cfg);
    assert_eq!(frames(&one), frames(&two));
    assert_eq!(one.counts.scored, two.counts.scored);
    let other = on(2, &PlanConfig { seed: 1, ..cfg });
    assert_ne!(frames(&one), frames(&other));
}

#[test]
fn the_raced_pfc_returns_the_top_of_the_full_count() {
    // The plan counts all 50 samples only for the candidates whose bound reaches the top; its
    // grasps must be the top N of the full count over every collision-free candidate of the
    // round, with that count's pfc, ties to the earlier candidate.
    let mesh = cylinder();
    // The top 12 of the cylinder's candidates reach down to pfc 0.78, among ties.
    let cfg = PlanConfig {
        placement: Placement::AsModelled,
        pairs: 80,
        max_rounds: 1,
        top: 12,
        ..PlanConfig::physical()
    };
    let Ranking::Pfc(r) = &cfg.ranking else {
        panic!("the physical profile ranks by pfc")
    };
    let result = plan(&mesh, &cfg, &NoProgress).unwrap();
    let object = ObjectGeometry::from_triangles(mesh.vertices(), mesh.triangles()).unwrap();
    let checks = checks(&object, &cfg, result.table_z).unwrap();
    let hold = HoldModel {
        mu: cfg.mu,
        mass_kg: r.mass_kg,
        grip_force_n: r.grip_force_n,
        patch_radius_m: r.patch_radius_m,
        g: r.g,
        p_OCm: mesh.mass_properties().p_OC,
    };
    let round = draw_round(&mesh, &cfg, &[], 0).unwrap().grasps;
    let mut full: Vec<(f64, usize, Isometry3<f64>)> = round
        .iter()
        .enumerate()
        .filter_map(|(i, c)| {
            let roll = check(c, &cfg.gripper, &checks, cfg.orientations)?;
            let p = pfc_reaching(
                &mesh,
                &roll.X_OG,
                &cfg.gripper,
                &checks,
                &hold,
                &r.noise,
                r.samples,
                sub_seed(cfg.seed, 3),
            )
            .unwrap();
            (p.probability() >= r.min_probability).then_some((p.probability(), i, roll.X_OG))
        })
        .collect();
    full.sort_by(|a, b| b.0.total_cmp(&a.0).then(a.1.cmp(&b.1)));
    assert!(full.len() > cfg.top, "{} collision-free", full.len());
    let want: Vec<(f64, Isometry3<f64>)> = full[..cfg.top].iter().map(|f| (f.0, f.2)).collect();
    let got: Vec<(f64, Isometry3<f64>)> = result.grasps.iter().map(|g| (g.score, g.X_OG)).collect();
    assert_eq!(got, want);
    // Scores that spread, not only ties at 1.
    assert!(full[0].0 > full[cfg.top].0);
}

#[test]
fn an_antipodal_round_is_drawn_the_same_on_any_number_of_threads() {
    // The round is drawn in ANTIPODAL_STREAMS seeded streams, whichever threads run them.
    let mesh = cylinder();
    let cfg = PlanConfig {
        pairs: 203,
        ..PlanConfig::physical()
    };
    let on = |threads: usize| {
        rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap()
            .install(|| draw_round(&mesh, &cfg, &[], 0).unwrap())
    };
    let one = on(1);
    for threads in [2, 3] {
        assert_eq!(on(threads), one);
    }
    // Each stream draws its share: the round has all 203 (the cylinder is 3.2 cm across).
    assert_eq!(one.grasps.len(), 203);
    let r = one.rejected;
    let rejected = r.too_low + r.width + r.repeated + r.missed + r.outside_cone;
    assert_eq!(one.draws, 203 + rejected);
    let next = draw_round(&mesh, &cfg, &[], 1).unwrap();
    assert_ne!(next.grasps, one.grasps);
}

#[test]
fn the_height_filter_and_gripper_come_from_the_fingers() {
    let (baxter, widened) = gripper_for(0.01, 0.04).unwrap();
    assert!(!widened);
    let h = min_height_for(&baxter, TABLE_CLEARANCE);
    let p = baxter.params();
    assert_eq!(h, p.contact_depth.min(p.finger_width / 2.0) + 0.005);
    let (wide, widened) = gripper_for(0.03, 0.075).unwrap();
    assert!(widened);
    assert_eq!(wide.params().opening_max, 0.075);
    assert!(matches!(
        gripper_for(0.04, 0.01),
        Err(PlanError::InvalidWidths { .. })
    ));
}

/// A 3 x 3 x 1.4 cm tile, O at its centre.
fn tile() -> MeshSurface {
    MeshSurface::from_raw(
        shapes::cuboid(Vector3::new(0.03, 0.03, 0.014)).unwrap(),
        &RepairOptions::default(),
    )
    .unwrap()
}

/// A 3 x 3 x 1.4 cm tile: pads centred on contacts at its mid-height would put the fingertips
/// 8 mm into the table from above. The physical profile's approach check backs the gripper off
/// until the tips clear the table by `table_clearance`, at least [`PAD_TIP_REACH`] past the
/// contacts, so the tile is held from above by the pads' tip end.
#[test]
fn a_low_tile_is_grasped_from_above_by_the_pads_tip_end() {
    let tile = tile();
    let cfg = PlanConfig {
        placement: Placement::AsModelled,
        ..PlanConfig::physical()
    };
    assert!((cfg.min_height - (PAD_TIP_REACH + TABLE_CLEARANCE)).abs() < 1e-12);
    let r = plan(&tile, &cfg, &NoProgress).unwrap();
    assert_eq!(r.grasps.len(), cfg.top);
    let depth = cfg.gripper.params().contact_depth;
    let floor = r.table_z + cfg.table_clearance;
    let mut backed_off = 0;
    for g in &r.grasps {
        let z_O = g.X_OG.rotation * Vector3::z();
        let [a, b] = g.candidate.contacts.map(|c| c.p_OS.coords);
        let mid = (a + b) / 2.0;
        // The contacts lie this far ahead of G along the approach: the back-off.
        let ahead = (mid - g.X_OG.translation.vector).dot(&z_O);
        assert!(
            (-1e-9..=depth - PAD_TIP_REACH + 1e-9).contains(&ahead),
            "{ahead}"
        );
        if ahead > 1e-9 {
            backed_off += 1;
            assert!(z_O.z < -0.9, "only an approach from above is lifted: {z_O}");
            // Stopped where the open fingers' lowest corner meets the floor.
            let p = cfg.gripper.params();
            let half = Vector3::new(p.finger_width, p.finger_thickness, p.finger_length) / 2.0;
            let lowest = [-1.0, 1.0]
                .map(|side| {
                    let y = side * (cfg.gripper.open_width() + p.finger_thickness) / 2.0;
                    let c = g.X_OG * nalgebra::Point3::new(0.0, y, depth - half.z);
                    let r = g.X_OG.rotation.to_rotation_matrix();
                    c.z - (0..3).map(|j| r[(2, j)].abs() * half[j]).sum::<f64>()
                })
                .into_iter()
                .fold(f64::INFINITY, f64::min);
            assert!(
                (lowest - floor).abs() < 1e-6,
                "lowest corner {lowest}, floor {floor}"
            );
        }
    }
    assert!(backed_off >= 1, "{:?}", r.grasps);
}

/// Grasps below the pfc floor are not returned; a floor above every candidate's pfc refuses
/// the object and says why.
#[test]
fn the_pfc_floor_refuses_grasps_not_expected_to_hold() {
    let tile = tile();
    let base = PlanConfig {
        placement: Placement::AsModelled,
        max_rounds: 1,
        ..PlanConfig::physical()
    };
    let Ranking::Pfc(r) = base.ranking else {
        panic!("the physical profile ranks by pfc")
    };
    assert_eq!(r.min_probability, 0.1);
    let floor = |f: f64| PlanConfig {
        ranking: Ranking::Pfc(PfcRanking {
            min_probability: f,
            ..r
        }),
        ..base.clone()
    };
    let all = plan(&tile, &floor(0.0), &NoProgress).unwrap();
    assert_eq!(all.counts.unlikely, 0);
    let best = all.grasps[0].score;
    assert!(best > 0.1, "{best}");
    // At the best: only grasps as likely come back, the rest of the pool is below the floor.
    let some = plan(&tile, &floor(best), &NoProgress).unwrap();
    assert!(!some.grasps.is_empty() && some.grasps.iter().all(|g| g.score >= best));
    assert!(some.counts.unlikely > 0);
    assert_eq!(some.no_grasp_reason(&floor(best), &tile), None);
    // Above the best: none, for that reason.
    let above = (best + 1e-9).min(1.0);
    let cfg = floor(above);
    let none = plan(&tile, &cfg, &NoProgress).unwrap();
    if best < 1.0 {
        assert!(none.grasps.is_empty());
        assert_eq!(
            none.no_grasp_reason(&cfg, &tile),
            Some(NoGraspReason::Unlikely {
                min_probability: above,
                unlikely: none.counts.unlikely
            })
        );
        assert!(none.counts.unlikely >= all.grasps.len());
    }
    for bad in [-0.1, 1.5, f64::NAN] {
        let e = plan(&tile, &floor(bad), &NoProgress).unwrap_err();
        assert!(
            matches!(
                e,
                PlanError::Invalid {
                    field: "ranking.min_probability",
                    ..
                }
            ),
            "{e:?}"
        );
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 6, ..ProptestConfig::default() })]

    /// Planning is frame-free: moving the mesh moves the grasps with it (same contacts, same
    /// scores, same rolls), because the table and every sample move along. Translations hold
    /// for the course's metric; a turn about the table's normal holds for the line test (robust
    /// force closure's perturbations are drawn along O's axes, so a turned object sees other
    /// perturbations under the same seed).
    #[test]
    fn grasps_move_with_the_mesh(
        dx in -0.5f64..0.5, dy in -0.5f64..0.5, dz in -0.2f64..0.2, yaw in -3.1f64..3.1,
    ) {
        let mesh = cylinder();
        let shift = Isometry3::translation(dx, dy, dz);
        let turn = Isometry3::from_parts(
            Translation3::new(dx, dy, dz),
            nalgebra::UnitQuaternion::from_axis_angle(&Vector3::z_axis(), yaw),
        );
        let line = PlanConfig { metric: Metric::ForceClosureLine, ..quick() };
        for (X_AO, cfg) in [(shift, quick()), (turn, line)] {
            let moved = mesh.transformed(&X_AO);
            let a = plan(&mesh, &cfg, &NoProgress).unwrap();
            let b = plan(&moved, &cfg, &NoProgress).unwrap();
            prop_assert_eq!(a.grasps.len(), b.grasps.len());
            prop_assert!((a.table_z + dz - b.table_z).abs() < 1e-12);
            for (ga, gb) in a.grasps.iter().zip(&b.grasps) {
                prop_assert_eq!(ga.score, gb.score);
                prop_assert_eq!(ga.roll_index, gb.roll_index);
                let X = X_AO * ga.X_OG;
                prop_assert!((X.translation.vector - gb.X_OG.translation.vector).norm() < 1e-9);
                prop_assert!(X.rotation.angle_to(&gb.X_OG.rotation) < 1e-9);
            }
        }
    }
}
