//! Every reader of `meshshot_core::io::FORMATS`, present and future: the first byte picks the
//! format (so a reader added to the table is fuzzed without a new target), the rest is the file.
#![no_main]

mod common;

use libfuzzer_sys::fuzz_target;
use meshshot_core::io::FORMATS;

fuzz_target!(|data: &[u8]| {
    if let Some((&pick, file)) = data.split_first() {
        common::read_with(&FORMATS[pick as usize % FORMATS.len()], file);
    }
});
