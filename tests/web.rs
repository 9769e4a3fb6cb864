//! The viewer's own modules under node's test runner: `node --test tests/web/*.test.mjs`
//! against the real server in-process on 127.0.0.1:0 (`LASERKIN_URL`). The suites import the
//! viewer's pure modules from `web/js/` and check them — its forward kinematics against
//! `POST /fk` for random configurations of several arms, its built-in defaults against
//! `GET /defaults`, its formatting, plot axes and state transitions (each file's header says
//! what it checks).
//!
//! Needs node (18 or later); `.ci/browser.sh` installs it and runs
//! `cargo test --test web -- --include-ignored`. `LASERKIN_NODE` names another node,
//! `LASERKIN_SEED` varies the random configurations (the seed is printed).

use std::path::Path;
use std::time::Duration;

#[path = "support/node.rs"]
mod node;
use node::{node, run_against_server};

/// A few thousand FK requests to a debug build take about ten seconds; this only bounds a hang.
const TIMEOUT: Duration = Duration::from_secs(300);

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
#[ignore = "needs node; .ci/browser.sh installs it and runs it with --include-ignored"]
async fn the_viewers_modules_pass_their_node_tests_against_the_server() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let mut suites: Vec<String> = std::fs::read_dir(root.join("tests/web"))
        .expect("tests/web")
        .filter_map(|e| e.ok()?.file_name().into_string().ok())
        .filter(|n| n.ends_with(".test.mjs"))
        .map(|n| format!("tests/web/{n}"))
        .collect();
    suites.sort();
    assert!(suites.len() >= 4, "the suites of tests/web: {suites:?}");
    let runner = |url: String| {
        let mut cmd = node();
        // Files named one by one: node 18, 20 and 22 read a directory argument differently.
        cmd.arg("--test").args(&suites).current_dir(root).env("LASERKIN_URL", url);
        cmd
    };
    let (ok, output) = run_against_server(runner, TIMEOUT).await;
    println!("{output}");

    assert!(ok, "node --test failed (its output is above)");
    // The runner's summary: tests ran, none failed or was skipped.
    let count = |key: &str| {
        output.lines().find_map(|l| l.strip_prefix(&format!("# {key} "))?.trim().parse::<u32>().ok()).unwrap_or(0)
    };
    assert!(count("pass") >= 20, "{} tests passed", count("pass"));
    assert_eq!((count("fail"), count("skipped"), count("cancelled")), (0, 0, 0));
}
