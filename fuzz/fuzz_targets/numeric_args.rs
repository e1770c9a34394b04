#![no_main]
libfuzzer_sys::fuzz_target!(|data: &[u8]| instant_radiosity_fuzz::numeric_args(data));
