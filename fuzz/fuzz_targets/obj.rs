//! Fuzz target `obj`: see `segshade_harness::obj` for the input and the invariants.
#![no_main]

libfuzzer_sys::fuzz_target!(|data: &[u8]| segshade_harness::obj(data));
