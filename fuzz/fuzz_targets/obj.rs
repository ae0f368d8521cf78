//! `cargo +nightly fuzz run obj`: see `baxter_grasp_fuzz::obj`.
#![no_main]

libfuzzer_sys::fuzz_target!(|data: &[u8]| {
    baxter_grasp_fuzz::obj(data);
});
