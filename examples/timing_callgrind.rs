//! The time law alone, `N` times on one case of bench/toppra/fixtures.json: a deterministic
//! load for instruction counts on a shared machine, where wall-clock figures are noisy.
//!
//! ```sh
//! cargo build --release --example timing_callgrind
//! valgrind --tool=callgrind --toggle-collect='*time_optimal*' \
//!     target/release/examples/timing_callgrind 20          # instructions of 20 calls
//! CASE=seed_arm_rectangle_1000 target/release/examples/timing_callgrind 20
//! ```

use laserkin::timing::time_optimal;

#[path = "../tests/support/toppra.rs"]
mod toppra;

fn main() {
    let name = std::env::var("CASE").unwrap_or_else(|_| "sines_6_joints_1000".into());
    let c = toppra::case(&name);
    let runs: usize = std::env::args().nth(1).map_or(20, |a| a.parse().expect("a number of runs"));
    let mut total = 0.0;
    for _ in 0..runs {
        total += time_optimal(&c.path(), &c.cut, &c.limits).unwrap().duration();
    }
    println!("{name}: {runs} runs, {:.6} s each", total / runs as f64);
}
