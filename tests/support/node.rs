//! Running a node script from a Rust test (`tests/browser.rs`, `tests/web.rs`): to its end or
//! a timeout, its output captured, against a real server in-process.

use std::io::Read;
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

/// The node to run: `LASERKIN_NODE`, default `node`.
pub fn node() -> Command {
    Command::new(std::env::var_os("LASERKIN_NODE").unwrap_or_else(|| "node".into()))
}

/// Runs `cmd` to its end or `timeout`, whichever first; (exit success, stdout + stderr).
pub fn run_with_timeout(mut cmd: Command, timeout: Duration) -> (bool, String) {
    let mut child = cmd.stdout(Stdio::piped()).stderr(Stdio::piped()).spawn().unwrap_or_else(|e| {
        panic!(
            "cannot start {:?} ({e}): install node (for tests/browser also `npm ci` there), or set LASERKIN_NODE",
            cmd
        )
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

/// Runs the command `make` builds for the server's URL (`http://127.0.0.1:PORT/`) against a real
/// server in-process on 127.0.0.1:0, to its end or `timeout`, then stops the server (within
/// 10 s); (exit success, stdout + stderr).
pub async fn run_against_server(make: impl FnOnce(String) -> Command, timeout: Duration) -> (bool, String) {
    let listener = tokio::net::TcpListener::bind("127.0.0.1:0").await.expect("bind 127.0.0.1:0");
    let addr = listener.local_addr().unwrap();
    let (stop, stopped) = tokio::sync::oneshot::channel::<()>();
    let server = tokio::spawn(laserkin::server::run(listener, laserkin::config::Config::default(), async {
        let _ = stopped.await;
    }));
    let cmd = make(format!("http://{addr}/"));
    // The script blocks; the server keeps running on the runtime's workers meanwhile.
    let result = tokio::task::spawn_blocking(move || run_with_timeout(cmd, timeout)).await.unwrap();
    let _ = stop.send(());
    tokio::time::timeout(Duration::from_secs(10), server).await.expect("server stops").unwrap().unwrap();
    result
}
