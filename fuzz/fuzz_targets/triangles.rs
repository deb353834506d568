//! Fuzz target `triangles`: see `segshade_harness::triangles` for the input and the invariants.
#![no_main]

libfuzzer_sys::fuzz_target!(|data: &[u8]| segshade_harness::triangles(data));
