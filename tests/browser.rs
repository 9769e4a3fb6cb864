//! The web viewer end to end in headless Chromium: the real server in-process on 127.0.0.1:0,
//! driven by `tests/browser/e2e.mjs` (playwright-core) — a solve streamed through the WebSocket,
//! the method table against POST /solve, the plots drawn, a bad polygon's error shown,
//! screenshots in `target/browser/`. The script's checks are listed in its header.
//!
//! Needs Debian's `chromium` and `node` with `npm ci` done in `tests/browser`; `.ci/browser.sh`
//! installs them and runs `cargo test --test browser -- --include-ignored`. Environment:
//! `LASERKIN_NODE` (default `node`), `LASERKIN_CHROMIUM` (default `/usr/bin/chromium`).

use std::io::Read;
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

use laserkin::config::Config;

/// The whole script (browser start, a paced 300-step stream, the error cases) takes a few
/// seconds; this only bounds a hang.
const SCRIPT_TIMEOUT: Duration = Duration::from_secs(180);

fn screenshots_dir() -> PathBuf {
    // target/tmp → target/browser
    let tmp = Path::new(env!("CARGO_TARGET_TMPDIR"));
    tmp.parent().unwrap_or(tmp).join("browser")
}

/// Runs `cmd` to its end or `timeout`, whichever first; (exit success, stdout + stderr).
fn run_with_timeout(mut cmd: Command, timeout: Duration) -> (bool, String) {
    let mut child = cmd.stdout(Stdio::piped()).stderr(Stdio::piped()).spawn().unwrap_or_else(|e| {
        panic!("cannot start {:?} ({e}): install node (and run `npm ci` in tests/browser), or set LASERKIN_NODE", cmd)
    });
    let mut out = child.stdout.take().unwrap();
    let mut err = child.stderr.take().unwrap();
    let out_reader = std::thread::spawn(move || {
        let mut s = String::new();
        let _ = out.read_to_string(&mut s);
        s
    });
    let err_reader = std::thread::spawn(move || {
        let mut s = String::new();
        let _ = err.read_to_string(&mut s);
        s
    });
    let deadline = Instant::now() + timeout;
    let status = loop {
        if let Some(status) = child.try_wait().expect("wait for the script") {
            break Some(status);
        }
        if Instant::now() > deadline {
            let _ = child.kill();
            let _ = child.wait();
            break None;
        }
        std::thread::sleep(Duration::from_millis(50));
    };
    let mut text = out_reader.join().unwrap_or_default();
    let stderr = err_reader.join().unwrap_or_default();
    if !stderr.is_empty() {
        text.push_str("\n--- stderr ---\n");
        text.push_str(&stderr);
    }
    match status {
        Some(s) => (s.success(), format!("{text}\n--- exit: {s} ---")),
        None => (false, format!("{text}\n--- killed after {timeout:?} ---")),
    }
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
#[ignore = "needs Debian's chromium and node with playwright-core; .ci/browser.sh installs them and runs it with --include-ignored"]
async fn the_viewer_streams_a_solve_and_shows_the_api_numbers_in_chromium() {
    let listener = tokio::net::TcpListener::bind("127.0.0.1:0").await.expect("bind 127.0.0.1:0");
    let addr = listener.local_addr().unwrap();
    let (stop, stopped) = tokio::sync::oneshot::channel::<()>();
    let server = tokio::spawn(laserkin::server::run(listener, Config::default(), async {
        let _ = stopped.await;
    }));

    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let dir = screenshots_dir();
    let _ = std::fs::remove_file(dir.join("viewer.png"));
    let mut cmd = Command::new(std::env::var_os("LASERKIN_NODE").unwrap_or_else(|| "node".into()));
    cmd.arg("e2e.mjs")
        .current_dir(root.join("tests/browser"))
        .env("LASERKIN_URL", format!("http://{addr}/"))
        .env("LASERKIN_SCREENSHOTS", &dir);
    // The script blocks; the server keeps running on the runtime's workers meanwhile.
    let (ok, output) = tokio::task::spawn_blocking(move || run_with_timeout(cmd, SCRIPT_TIMEOUT)).await.unwrap();
    println!("{output}");

    let _ = stop.send(());
    tokio::time::timeout(Duration::from_secs(10), server).await.expect("server stops").unwrap().unwrap();

    assert!(ok, "tests/browser/e2e.mjs failed (its output is above)");
    let png = std::fs::read(dir.join("viewer.png")).expect("the screenshot target/browser/viewer.png");
    assert!(png.starts_with(b"\x89PNG\r\n\x1a\n") && png.len() > 10_000, "viewer.png is not a real screenshot");
    println!("screenshots in {}", dir.display());
}
