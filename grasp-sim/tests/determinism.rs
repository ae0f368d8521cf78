//! Same seed, same summary, whatever the thread count.

mod common;

use common::{protocol, test_box, top_grasp};
use grasp_sim::simulate;
use gripper_collision::ParallelGripper;

#[test]
fn same_seed_same_summary_with_one_or_two_threads() {
    let object = test_box();
    // Off-centre grasp near the top edge, so trials differ and the comparison has teeth.
    let grasp = top_grasp(0.024, 0.0);
    let p = protocol(6);
    let gripper = ParallelGripper::baxter();
    let on = |threads: usize, seed: u64| {
        rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap()
            .install(|| simulate(&grasp, &object, &gripper, &p, seed).unwrap())
    };
    let one = on(1, 5);
    let two = on(2, 5);
    assert_eq!(one, two);
    // The trials really differ from each other and with the seed.
    let frictions: Vec<f64> = one.records.iter().map(|r| r.friction).collect();
    assert!(frictions.windows(2).all(|w| w[0] != w[1]));
    assert!(frictions.iter().all(|&f| (0.4..=0.6).contains(&f)));
    let other = on(2, 6);
    assert_ne!(one.records, other.records);
}
