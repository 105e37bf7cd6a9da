//! The course's triangle text reader (`FORMATS` entry "triangle text") and the geometry stage.
#![no_main]

mod common;

libfuzzer_sys::fuzz_target!(|data: &[u8]| common::read_as("triangle text", data));
