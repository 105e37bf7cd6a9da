//! The legacy VTK reader (`FORMATS` entry "legacy VTK") and the geometry stage.
#![no_main]

mod common;

libfuzzer_sys::fuzz_target!(|data: &[u8]| common::read_as("legacy VTK", data));
