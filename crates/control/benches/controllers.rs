//! Benchmarks of the controllers (placeholder).
fn main() {}
