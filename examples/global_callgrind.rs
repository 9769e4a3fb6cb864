//! The global method on the default task with the 30 mm nozzle (72 angles, every branch, 300
//! points), `N` times on a prepared problem on `THREADS` threads (default: the machine's): a
//! deterministic load for instruction counts on a shared machine, where wall-clock figures are
//! noisy (the work of `benches/global.rs`'s `method_global_nozzle_72`). Count on one thread:
//! the collection below follows only the thread that calls `work`.
//!
//! ```sh
//! cargo build --release --example global_callgrind
//! valgrind --tool=callgrind --toggle-collect='*global_callgrind*work*' \
//!     target/release/examples/global_callgrind 1 1
//! callgrind_annotate --inclusive=yes callgrind.out.* | head -60
//! ```
//! Without valgrind it prints the wall-clock time per run and the optimum.

use std::hint::black_box;

use laserkin::kinematics::{InverseKinematics, Pose};
use laserkin::solve::{SizeLimits, SolveParams, SolveSpec};
use laserkin::solvers::global::{self, GlobalParams, GlobalReport};
use laserkin::solvers::{Control, Flow, Problem, StepReport};
use nalgebra::Vector3;

#[inline(never)]
fn work(problem: &Problem, params: &SolveParams, threads: usize) -> GlobalReport {
    let mut go = |_: &StepReport| Flow::Continue;
    let g = GlobalParams::default();
    let mut control = Control::new(&mut go, None);
    let (_, report) =
        global::run_with_threads(problem, &g, &params.closed_loop, &params.thresholds, &mut control, threads)
            .expect("the global method runs");
    report
}

fn main() {
    let n: usize = std::env::args().nth(1).and_then(|a| a.parse().ok()).unwrap_or(1);
    let threads: usize = std::env::args().nth(2).and_then(|a| a.parse().ok()).unwrap_or_else(global::default_threads);
    let mut params = SolveParams::default_task();
    params.robot = params.robot.with_tool(Pose::from_translation(Vector3::new(30.0, 0.0, 0.0)));
    let spec = SolveSpec::new(params, &SizeLimits::default()).expect("the default task is valid");
    let p = spec.params();
    let path = spec.path().build();
    let geometry = InverseKinematics::new(&p.robot).expect("the seed arm has a closed form");
    let problem = Problem { robot: &p.robot, geometry: Some(&geometry), path: &path };
    for _ in 0..n {
        let t = std::time::Instant::now();
        let report = work(black_box(&problem), p, threads);
        println!(
            "{:.2} ms, optimum {:.12}, feasible {:.4}, smoothed {}",
            t.elapsed().as_secs_f64() * 1e3,
            report.total_cost,
            report.feasible_fraction,
            report.smoothed
        );
    }
}
