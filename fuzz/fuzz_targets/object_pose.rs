//! `cargo +nightly fuzz run object_pose`: see `baxter_grasp_fuzz::object_pose`.
#![no_main]

libfuzzer_sys::fuzz_target!(|data: &[u8]| {
    baxter_grasp_fuzz::object_pose(data);
});
