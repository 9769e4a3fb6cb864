//! The time law alone on the recorded toppra cases (bench/toppra/fixtures.json): 1,000 samples
//! of a 6-joint path (target ≤ 300 µs), 100 samples, and the seed arm's rectangle (1,000
//! samples, five corner stops). toppra's own times on the same cases: bench/toppra/bench.py.

use std::hint::black_box;

use criterion::{Criterion, criterion_group, criterion_main};
use laserkin::timing::time_optimal;

#[path = "../tests/support/toppra.rs"]
mod toppra;

fn timing(c: &mut Criterion) {
    for (bench, name) in [
        ("timing_1000_samples_6_joints", "sines_6_joints_1000"),
        ("timing_100_samples_6_joints", "sines_6_joints_100"),
        ("timing_rectangle_1000_samples_5_corners", "seed_arm_rectangle_1000"),
    ] {
        let k = toppra::case(name);
        c.bench_function(bench, |b| b.iter(|| time_optimal(black_box(&k.path()), &k.cut, &k.limits).unwrap()));
    }
}

criterion_group!(benches, timing);
criterion_main!(benches);
