//! One seed per run, a derived seed per random sub-task.

/// A seed for sub-task `k` of a run seeded with `seed` (splitmix64 of both): the planner uses
/// `k = 1` for the sample points, `2` for randomised metrics and `100 + round` for each round's
/// candidates, so changing one stage's draws never shifts another's.
///
/// ```
/// use grasp_planner::sub_seed;
/// assert_eq!(sub_seed(7, 1), sub_seed(7, 1));
/// assert_ne!(sub_seed(7, 1), sub_seed(7, 2));
/// assert_ne!(sub_seed(7, 1), sub_seed(8, 1));
/// ```
pub fn sub_seed(seed: u64, k: u64) -> u64 {
    let mut z = seed
        ^ k.wrapping_mul(0x9E37_79B9_7F4A_7C15)
            .wrapping_add(0x632B_E59B_D9B4_E019);
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}
