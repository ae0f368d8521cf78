//! `cargo +nightly fuzz run plan_grasps`: see `baxter_grasp_fuzz::plan_grasps`.
#![no_main]

libfuzzer_sys::fuzz_target!(|data: &[u8]| {
    baxter_grasp_fuzz::plan_grasps(data);
});
