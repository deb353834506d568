//! Fuzz target `span`: see `segshade_harness::span` for the input and the invariants.
#![no_main]

libfuzzer_sys::fuzz_target!(|data: &[u8]| segshade_harness::span(data));
