//! `cargo +nightly fuzz run stl`: see `baxter_grasp_fuzz::stl`.
#![no_main]

libfuzzer_sys::fuzz_target!(|data: &[u8]| {
    baxter_grasp_fuzz::stl(data);
});
