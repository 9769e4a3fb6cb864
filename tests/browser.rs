//! The web viewer end to end in headless Chromium: the real server in-process on 127.0.0.1:0,
//! driven by `tests/browser/e2e.mjs` (playwright-core) — a solve streamed through the WebSocket,
//! the method table against POST /solve, the plots drawn, a bad polygon's error shown,
//! screenshots in `target/browser/`. The script's checks are listed in its header.
//!
//! Needs Debian's `chromium` and `node` with `npm ci` done in `tests/browser`; `.ci/browser.sh`
//! installs them and runs `cargo test --test browser -- --include-ignored`. Environment:
//! `LASERKIN_NODE` (default `node`), `LASERKIN_CHROMIUM` (default `/usr/bin/chromium`).

use std::path::{Path, PathBuf};
use std::time::Duration;

#[path = "support/node.rs"]
mod node;
use node::{node, run_against_server};

/// The whole script (browser start, a paced 300-step stream, the error cases) takes a few
/// seconds; this only bounds a hang.
const SCRIPT_TIMEOUT: Duration = Duration::from_secs(180);

fn screenshots_dir() -> PathBuf {
    // target/tmp → target/browser
    let tmp = Path::new(env!("CARGO_TARGET_TMPDIR"));
    tmp.parent().unwrap_or(tmp).join("browser")
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
#[ignore = "needs Debian's chromium and node with playwright-core; .ci/browser.sh installs them and runs it with --include-ignored"]
async fn the_viewer_streams_a_solve_and_shows_the_api_numbers_in_chromium() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let dir = screenshots_dir();
    let _ = std::fs::remove_file(dir.join("viewer.png"));
    let script = |url: String| {
        let mut cmd = node();
        cmd.arg("e2e.mjs")
            .current_dir(root.join("tests/browser"))
            .env("LASERKIN_URL", url)
            .env("LASERKIN_SCREENSHOTS", &dir);
        cmd
    };
    let (ok, output) = run_against_server(script, SCRIPT_TIMEOUT).await;
    println!("{output}");

    assert!(ok, "tests/browser/e2e.mjs failed (its output is above)");
    let png = std::fs::read(dir.join("viewer.png")).expect("the screenshot target/browser/viewer.png");
    assert!(png.starts_with(b"\x89PNG\r\n\x1a\n") && png.len() > 10_000, "viewer.png is not a real screenshot");
    println!("screenshots in {}", dir.display());
}
