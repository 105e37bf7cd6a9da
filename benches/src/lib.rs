//! Empty: the benchmarks are in `benches/stages.rs`.
