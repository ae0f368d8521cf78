//! The course baseline's one-pass threshold search agrees with the loop it replaces.

use cube_vision::course::{
    component_counts_by_threshold, course_threshold, course_threshold_naive,
};
use proptest::prelude::*;

#[test]
fn threshold_of_a_saturated_square_on_a_clean_background() {
    let (w, h) = (20, 16);
    let mut s = vec![0u8; w * h];
    for y in 4..10 {
        for x in 5..12 {
            s[y * w + x] = 200;
        }
    }
    // Two specks of weaker saturation elsewhere: the loop must rise above them.
    s[w + 1] = 30;
    s[14 * w + 18] = 45;
    assert_eq!(course_threshold(&s, w, h), Some(45));
    let counts = component_counts_by_threshold(&s, w, h);
    assert_eq!(counts[0], 3);
    assert_eq!(counts[44], 2);
    assert_eq!(counts[199], 1);
    assert_eq!(counts[200], 0);
    // With saturation everywhere the loop stops at t = 0 on one frame-wide blob.
    let everywhere: Vec<u8> = s.iter().map(|&v| v.max(3)).collect();
    assert_eq!(course_threshold(&everywhere, w, h), Some(0));
    assert_eq!(course_threshold(&[0u8; 12], 4, 3), None);
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]

    #[test]
    fn one_pass_equals_the_relabelling_loop(w in 1usize..12, h in 1usize..12, seed in any::<u64>()) {
        // Blocky random saturation so several components appear and merge.
        let mut state = seed | 1;
        let s: Vec<u8> = (0..w * h).map(|_| {
            state ^= state << 13; state ^= state >> 7; state ^= state << 17;
            [0u8, 0, 10, 60, 120, 200, 255][(state % 7) as usize]
        }).collect();
        prop_assert_eq!(course_threshold(&s, w, h), course_threshold_naive(&s, w, h));
    }
}
