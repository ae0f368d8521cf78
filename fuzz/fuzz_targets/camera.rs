//! `cargo +nightly fuzz run camera`: see `baxter_grasp_fuzz::camera`.
#![no_main]

libfuzzer_sys::fuzz_target!(|data: &[u8]| {
    baxter_grasp_fuzz::camera(data);
});
