//! Fuzz target `scene`: see `segshade_harness::scene` for the input and the invariants.
#![no_main]

libfuzzer_sys::fuzz_target!(|data: &[u8]| segshade_harness::scene(data));
