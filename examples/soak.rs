//! Soak and overload client for a running laserkin server on loopback (scripts/soak.sh starts
//! the servers and runs each mode; docs/reliability.md has the figures).
//!
//! ```text
//! cargo run --example soak -- soak     --addr 127.0.0.1:PORT --pid PID [--waves 4] [--clients 100]
//! cargo run --example soak -- overload --addr 127.0.0.1:PORT --pid PID [--limit 4]
//! cargo run --example soak -- budget   --addr 127.0.0.1:PORT --pid PID [--budget-ms 200]
//! ```
//!
//! - `soak`: waves of concurrent WebSocket streams of the default task. A third of the clients
//!   disconnect mid-stream, a sixth send garbage (expect an `error` message and close 1008),
//!   the rest check `started`, every `step` with index 0..points-1 in order, `result`, `done`
//!   and close 1000; a stream refused because every slot is taken (`error` 503, close 1013) is
//!   counted apart: that is the limit working. Throughout, /healthz is polled; after each wave
//!   `active_solves` must return to zero. The server's RSS (VmRSS of /proc/PID/status) is read
//!   before, at its peak and after.
//! - `overload`: against a server started with `--max-concurrent-solves LIMIT --cache-entries 0`:
//!   LIMIT slow solves fill the slots; further solves must get 503 with `Retry-After` at once
//!   (their latency is measured) while /fk and /healthz still answer; when the slow clients go
//!   away their slots free up.
//! - `budget`: against a server started with `--solve-timeout-ms MS`: a solve far beyond the
//!   budget must be stopped with 503 close to MS over HTTP and over the WebSocket, and free its
//!   slot.
//!
//! Loopback only: `--addr` must be a 127.0.0.0/8 or [::1] address. Every loop is bounded in
//! count and time. Exits 1 when a property fails.

use std::net::SocketAddr;
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, AtomicU64, AtomicUsize, Ordering};
use std::time::{Duration, Instant};

use futures_util::{SinkExt, StreamExt};
use serde_json::{Value, json};
use tokio_tungstenite::tungstenite::Message;

type Socket = tokio_tungstenite::WebSocketStream<tokio_tungstenite::MaybeTlsStream<tokio::net::TcpStream>>;

/// A request that keeps a solver busy for seconds: about 20,000 points, numeric gradient.
fn slow_request() -> Value {
    json!({ "task": { "points_per_side": 4990 }, "nullspace": { "gradient": "numeric" } })
}

struct Args {
    mode: String,
    addr: SocketAddr,
    pid: u32,
    waves: usize,
    clients: usize,
    limit: usize,
    budget_ms: u64,
}

fn parse_args() -> Args {
    let mut it = std::env::args().skip(1);
    let mode = it.next().unwrap_or_else(|| usage("a mode"));
    let mut a = Args {
        mode,
        addr: "127.0.0.1:8080".parse().unwrap(),
        pid: 0,
        waves: 4,
        clients: 100,
        limit: 4,
        budget_ms: 200,
    };
    while let Some(flag) = it.next() {
        let value = it.next().unwrap_or_else(|| usage(&flag));
        match flag.as_str() {
            "--addr" => a.addr = value.parse().unwrap_or_else(|_| usage("--addr HOST:PORT")),
            "--pid" => a.pid = value.parse().unwrap_or_else(|_| usage("--pid")),
            "--waves" => a.waves = value.parse().unwrap_or_else(|_| usage("--waves")),
            "--clients" => a.clients = value.parse().unwrap_or_else(|_| usage("--clients")),
            "--limit" => a.limit = value.parse().unwrap_or_else(|_| usage("--limit")),
            "--budget-ms" => a.budget_ms = value.parse().unwrap_or_else(|_| usage("--budget-ms")),
            _ => usage(&flag),
        }
    }
    if !a.addr.ip().is_loopback() {
        eprintln!("soak: {} is not a loopback address; this tool only loads this machine", a.addr);
        std::process::exit(2);
    }
    // Bounds: a soak is a few hundred streams, not a flood.
    a.waves = a.waves.clamp(1, 20);
    a.clients = a.clients.clamp(1, 500);
    a
}

fn usage(what: &str) -> ! {
    eprintln!("usage: soak soak|overload|budget --addr 127.0.0.1:PORT --pid PID [options] (bad or missing {what})");
    std::process::exit(2);
}

/// VmRSS of the server, kB.
fn rss_kb(pid: u32) -> u64 {
    let status = std::fs::read_to_string(format!("/proc/{pid}/status")).unwrap_or_default();
    status
        .lines()
        .find_map(|l| l.strip_prefix("VmRSS:"))
        .and_then(|v| v.split_whitespace().next())
        .and_then(|v| v.parse().ok())
        .unwrap_or(0)
}

fn mib(kb: u64) -> String {
    format!("{:.1} MiB", kb as f64 / 1024.0)
}

struct Client {
    http: reqwest::Client,
    base: String,
    ws: String,
}

impl Client {
    fn new(addr: SocketAddr) -> Self {
        let http =
            reqwest::Client::builder().timeout(Duration::from_secs(30)).pool_max_idle_per_host(64).build().unwrap();
        Self { http, base: format!("http://{addr}"), ws: format!("ws://{addr}/ws/solve") }
    }

    /// (active_solves, latency) from /healthz, or `None` when it does not answer 200 in 2 s.
    async fn health(&self) -> Option<(u64, Duration)> {
        let t = Instant::now();
        let r = self.http.get(format!("{}/healthz", self.base)).timeout(Duration::from_secs(2)).send().await.ok()?;
        if !r.status().is_success() {
            return None;
        }
        let v: Value = r.json().await.ok()?;
        Some((v["active_solves"].as_u64()?, t.elapsed()))
    }

    /// Waits until no solve is active; how long that took, or `None` after `limit`.
    async fn until_idle(&self, limit: Duration) -> Option<Duration> {
        let t = Instant::now();
        while t.elapsed() < limit {
            if let Some((0, _)) = self.health().await {
                return Some(t.elapsed());
            }
            tokio::time::sleep(Duration::from_millis(10)).await;
        }
        None
    }

    async fn connect(&self) -> Result<Socket, String> {
        let (socket, _) =
            tokio::time::timeout(Duration::from_secs(10), tokio_tungstenite::connect_async(self.ws.as_str()))
                .await
                .map_err(|_| "connect timed out".to_string())?
                .map_err(|e| format!("connect: {e}"))?;
        Ok(socket)
    }
}

/// The next data message as JSON, or the close code (`None`: no close frame) when it ended.
async fn next(socket: &mut Socket, wait: Duration) -> Result<Value, Option<u16>> {
    loop {
        match tokio::time::timeout(wait, socket.next()).await {
            Err(_) => return Err(Some(0)), // 0: nothing within `wait`
            Ok(Some(Ok(Message::Text(t)))) => return serde_json::from_str(&t).map_err(|_| Some(1)),
            Ok(Some(Ok(Message::Close(frame)))) => return Err(frame.map(|f| u16::from(f.code))),
            Ok(Some(Ok(_))) => continue,
            Ok(Some(Err(_)) | None) => return Err(None),
        }
    }
}

// ------------------------------------------------------------------------------------------------
// soak

#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
enum Fate {
    /// Every step in order, result, done, close 1000.
    Completed,
    /// Disconnected on purpose after some steps.
    Disconnected,
    /// Sent garbage, got `error` and close 1008.
    Rejected,
    /// All slots busy: `error` 503 and close 1013 (correct under this load).
    Busy,
}

const GARBAGE: [&str; 5] = [
    "{not json",
    r#"{"task": 5}"#,
    r#"{"pace_ms": 5000}"#,
    r#"{"task": {"polygon": [[0, 0], [1, 1]]}}"#,
    r#"{"methods": ["analytic", "magic"]}"#,
];

async fn stream_client(c: Arc<Client>, i: usize, points: usize) -> Result<Fate, String> {
    let mut ws = c.connect().await?;
    let wait = Duration::from_secs(30);
    if i % 6 == 1 {
        // Garbage: text or binary bytes.
        let g = GARBAGE[(i / 6) % GARBAGE.len()];
        let msg = if (i / 6).is_multiple_of(2) {
            Message::Text(g.into())
        } else {
            Message::Binary(g.as_bytes().to_vec().into())
        };
        ws.send(msg).await.map_err(|e| format!("send: {e}"))?;
        let first = next(&mut ws, wait).await.map_err(|c| format!("garbage: no error message (close {c:?})"))?;
        if first["type"] != "error" || !matches!(first["status"].as_u64(), Some(400 | 422)) {
            return Err(format!("garbage `{g}`: {first}"));
        }
        return match next(&mut ws, wait).await {
            Err(Some(1008)) => Ok(Fate::Rejected),
            other => Err(format!("garbage `{g}`: after the error {other:?}, not close 1008")),
        };
    }
    ws.send(Message::Text("{}".into())).await.map_err(|e| format!("send: {e}"))?;
    let first = next(&mut ws, wait).await.map_err(|c| format!("no first message (close {c:?})"))?;
    if first["type"] == "error" {
        return if first["status"] == 503 {
            match next(&mut ws, wait).await {
                Err(Some(1013)) => Ok(Fate::Busy),
                other => Err(format!("503 then {other:?}, not close 1013")),
            }
        } else {
            Err(format!("error for {{}}: {first}"))
        };
    }
    if first["type"] != "started" || first["points"].as_u64() != Some(points as u64) {
        return Err(format!("first message {first}"));
    }
    // A third disconnect after a few steps: half abruptly (TCP close), half with a close frame.
    let leave_after = i.is_multiple_of(3).then(|| 1 + (i * 37) % (points * 3 / 4));
    let mut index = 0;
    loop {
        if leave_after == Some(index) {
            if i.is_multiple_of(2) {
                let _ = ws.close(None).await;
            }
            drop(ws);
            return Ok(Fate::Disconnected);
        }
        let m = next(&mut ws, wait).await.map_err(|c| format!("stream ended after {index} steps (close {c:?})"))?;
        match m["type"].as_str() {
            Some("step") => {
                if m["index"].as_u64() != Some(index as u64) {
                    return Err(format!("step {} where {index} was due", m["index"]));
                }
                index += 1;
            }
            Some("result") => break,
            _ => {
                return Err(format!(
                    "unexpected message after {index} steps: {}",
                    &m.to_string()[..200.min(m.to_string().len())]
                ));
            }
        }
    }
    if index != points {
        return Err(format!("result after {index} steps of {points}"));
    }
    match next(&mut ws, wait).await {
        Ok(m) if m["type"] == "done" => {}
        other => return Err(format!("no done after the result: {other:?}")),
    }
    match next(&mut ws, wait).await {
        Err(Some(1000)) => Ok(Fate::Completed),
        other => Err(format!("after done: {other:?}, not close 1000")),
    }
}

async fn soak(a: &Args) -> bool {
    let c = Arc::new(Client::new(a.addr));
    let mut ok = true;
    let Some(_) = c.until_idle(Duration::from_secs(10)).await else {
        println!("soak: the server is not idle at the start");
        return false;
    };
    // A warm-up wave first, not counted: the allocator's arenas, the runtime's worker and
    // blocking threads and the socket buffers grow once to what this load needs; that is a
    // high-water mark, not a leak. The baseline is taken after it.
    let warm: Vec<_> = (0..a.clients)
        .map(|i| {
            let c = c.clone();
            tokio::spawn(async move { stream_client(c, i, 300).await })
        })
        .collect();
    for h in warm {
        let _ = h.await;
    }
    c.until_idle(Duration::from_secs(10)).await;
    tokio::time::sleep(Duration::from_millis(200)).await;
    let rss_before = rss_kb(a.pid);

    // /healthz and RSS throughout.
    let stop = Arc::new(AtomicBool::new(false));
    let peak_rss = Arc::new(AtomicU64::new(rss_before));
    let peak_active = Arc::new(AtomicU64::new(0));
    let health_fail = Arc::new(AtomicUsize::new(0));
    let health_max_us = Arc::new(AtomicU64::new(0));
    let health_polls = Arc::new(AtomicUsize::new(0));
    let monitor = {
        let (c, stop, peak_rss, peak_active) = (c.clone(), stop.clone(), peak_rss.clone(), peak_active.clone());
        let (health_fail, health_max_us, health_polls, pid) =
            (health_fail.clone(), health_max_us.clone(), health_polls.clone(), a.pid);
        tokio::spawn(async move {
            while !stop.load(Ordering::Relaxed) {
                match c.health().await {
                    Some((active, latency)) => {
                        peak_active.fetch_max(active, Ordering::Relaxed);
                        health_max_us.fetch_max(latency.as_micros() as u64, Ordering::Relaxed);
                    }
                    None => {
                        health_fail.fetch_add(1, Ordering::Relaxed);
                    }
                }
                health_polls.fetch_add(1, Ordering::Relaxed);
                peak_rss.fetch_max(rss_kb(pid), Ordering::Relaxed);
                tokio::time::sleep(Duration::from_millis(20)).await;
            }
        })
    };

    let started = Instant::now();
    let mut totals = std::collections::BTreeMap::<Fate, usize>::new();
    for wave in 0..a.waves {
        let t = Instant::now();
        let handles: Vec<_> = (0..a.clients)
            .map(|i| {
                let c = c.clone();
                let n = a.clients;
                tokio::spawn(async move { stream_client(c, wave * n + i, 300).await })
            })
            .collect();
        let mut fates = std::collections::BTreeMap::<Fate, usize>::new();
        let mut failures = Vec::new();
        for h in handles {
            match h.await {
                Ok(Ok(f)) => *fates.entry(f).or_default() += 1,
                Ok(Err(e)) => failures.push(e),
                Err(e) => failures.push(format!("client task: {e}")),
            }
        }
        let wave_time = t.elapsed();
        let idle = c.until_idle(Duration::from_secs(10)).await;
        println!(
            "wave {}: {} clients in {:.2} s: {:?}; active_solves back to 0 {}; RSS {}",
            wave + 1,
            a.clients,
            wave_time.as_secs_f64(),
            fates,
            idle.map_or("NEVER (10 s)".to_string(), |d| format!("{} ms after the last client", d.as_millis())),
            mib(rss_kb(a.pid))
        );
        for e in failures.iter().take(10) {
            println!("  failure: {e}");
        }
        ok &= failures.is_empty() && idle.is_some();
        if fates.get(&Fate::Completed).copied().unwrap_or(0) == 0 {
            println!("  no stream completed in this wave");
            ok = false;
        }
        for (f, n) in fates {
            *totals.entry(f).or_default() += n;
        }
    }
    let elapsed = started.elapsed();
    stop.store(true, Ordering::Relaxed);
    let _ = monitor.await;
    // Let the allocator return what it will.
    tokio::time::sleep(Duration::from_secs(1)).await;
    let rss_after = rss_kb(a.pid);
    let final_active = c.health().await.map(|(n, _)| n);
    let peak = peak_rss.load(Ordering::Relaxed);
    let fails = health_fail.load(Ordering::Relaxed);
    println!("soak: {} waves x {} clients in {:.1} s: {:?}", a.waves, a.clients, elapsed.as_secs_f64(), totals);
    println!(
        "soak: /healthz polled {} times, {} failures, slowest {:.1} ms; peak active_solves {}; final active_solves {:?}",
        health_polls.load(Ordering::Relaxed),
        fails,
        health_max_us.load(Ordering::Relaxed) as f64 / 1e3,
        peak_active.load(Ordering::Relaxed),
        final_active
    );
    println!(
        "soak: server RSS before {}, peak {}, after {} ({:+.1} MiB)",
        mib(rss_before),
        mib(peak),
        mib(rss_after),
        (rss_after as f64 - rss_before as f64) / 1024.0
    );
    ok &= fails == 0 && final_active == Some(0);
    // Memory returns to its baseline: within 16 MiB or 25 % of it (allocator slack).
    let slack = (rss_before / 4).max(16 * 1024);
    if rss_after > rss_before + slack {
        println!("soak: RSS did not return to its baseline");
        ok = false;
    }
    ok
}

// ------------------------------------------------------------------------------------------------
// overload

fn percentile(sorted: &[Duration], p: f64) -> Duration {
    if sorted.is_empty() {
        return Duration::ZERO;
    }
    sorted[((sorted.len() - 1) as f64 * p).round() as usize]
}

fn ms(d: Duration) -> String {
    format!("{:.2} ms", d.as_secs_f64() * 1e3)
}

async fn overload(a: &Args) -> bool {
    let c = Arc::new(Client::new(a.addr));
    let mut ok = true;
    c.until_idle(Duration::from_secs(10)).await;
    // Fill every slot with a slow solve.
    let slow: Vec<_> = (0..a.limit)
        .map(|_| {
            let c = c.clone();
            tokio::spawn(async move { c.http.post(format!("{}/solve", c.base)).json(&slow_request()).send().await })
        })
        .collect();
    let t = Instant::now();
    while c.health().await.map(|h| h.0) != Some(a.limit as u64) {
        if t.elapsed() > Duration::from_secs(10) {
            println!("overload: the slow solves never filled the {} slots", a.limit);
            return false;
        }
        tokio::time::sleep(Duration::from_millis(5)).await;
    }
    // One more solve at a time, then 32 at once: each must be 503 + Retry-After, at once.
    let mut latencies = Vec::new();
    let mut wrong = Vec::new();
    let body = json!({});
    for _ in 0..50 {
        let t = Instant::now();
        let r = c.http.post(format!("{}/solve", c.base)).json(&body).send().await;
        let d = t.elapsed();
        match r {
            Ok(r) if r.status() == 503 && r.headers().contains_key("retry-after") => latencies.push(d),
            Ok(r) => wrong.push(format!("{} {:?}", r.status(), r.headers().get("retry-after"))),
            Err(e) => wrong.push(e.to_string()),
        }
    }
    let burst: Vec<_> = (0..32)
        .map(|_| {
            let c = c.clone();
            tokio::spawn(async move {
                let t = Instant::now();
                let r = c.http.post(format!("{}/solve", c.base)).json(&json!({})).send().await;
                (r.map(|r| (r.status().as_u16(), r.headers().contains_key("retry-after"))), t.elapsed())
            })
        })
        .collect();
    for h in burst {
        match h.await.unwrap() {
            (Ok((503, true)), d) => latencies.push(d),
            (other, _) => wrong.push(format!("{other:?}")),
        }
    }
    // The cheap endpoints and the WebSocket's refusal while full.
    let fk = c.http.post(format!("{}/fk", c.base)).json(&json!({"q": [0, 0, 0, 0, 0, 0]})).send().await;
    let fk_ok = fk.is_ok_and(|r| r.status() == 200);
    let health_ok = c.health().await.is_some();
    let ws_busy = match c.connect().await {
        Ok(mut ws) => {
            let _ = ws.send(Message::Text("{}".into())).await;
            let m = next(&mut ws, Duration::from_secs(5)).await;
            let code = next(&mut ws, Duration::from_secs(5)).await;
            matches!(m, Ok(ref v) if v["status"] == 503) && code == Err(Some(1013))
        }
        Err(_) => false,
    };
    latencies.sort();
    println!(
        "overload: {} slots full; {} extra solves refused with 503 + Retry-After: p50 {}, p99 {}, max {}; {} other answers {:?}",
        a.limit,
        latencies.len(),
        ms(percentile(&latencies, 0.5)),
        ms(percentile(&latencies, 0.99)),
        ms(percentile(&latencies, 1.0)),
        wrong.len(),
        wrong.iter().take(5).collect::<Vec<_>>()
    );
    println!(
        "overload: meanwhile /fk 200: {fk_ok}, /healthz: {health_ok}, a WebSocket stream gets 503 + close 1013: {ws_busy}"
    );
    // "At once": far below the time a queued solve would wait (seconds here); 200 ms leaves
    // room for a debug build and a loaded CI machine.
    ok &=
        wrong.is_empty() && fk_ok && health_ok && ws_busy && percentile(&latencies, 0.99) < Duration::from_millis(200);
    // The slow clients go away: their solves stop at the next point and the slots free up.
    for h in &slow {
        h.abort();
    }
    let t = Instant::now();
    let idle = c.until_idle(Duration::from_secs(10)).await;
    let after = c.http.post(format!("{}/solve", c.base)).json(&json!({})).send().await.map(|r| r.status().as_u16());
    println!(
        "overload: slow clients gone: slots free after {}; the next solve answers {:?}",
        idle.map_or("NEVER".into(), |_| ms(t.elapsed())),
        after
    );
    ok && idle.is_some() && after.ok() == Some(200)
}

// ------------------------------------------------------------------------------------------------
// budget

async fn budget(a: &Args) -> bool {
    let c = Arc::new(Client::new(a.addr));
    let mut ok = true;
    c.until_idle(Duration::from_secs(10)).await;
    let budget = Duration::from_millis(a.budget_ms);
    for _ in 0..3 {
        let t = Instant::now();
        let r = c.http.post(format!("{}/solve", c.base)).json(&slow_request()).send().await;
        let d = t.elapsed();
        let (status, kind) = match r {
            Ok(r) => {
                let s = r.status().as_u16();
                let v: Value = r.json().await.unwrap_or(Value::Null);
                (s, v["type"].as_str().unwrap_or("").to_string())
            }
            Err(e) => (0, e.to_string()),
        };
        let active = c.health().await.map(|h| h.0);
        println!(
            "budget: HTTP solve of ~20,000 points with a {} budget: {status} {kind} after {}; active_solves then {active:?}",
            ms(budget),
            ms(d)
        );
        ok &= status == 503
            && kind.ends_with("time-budget-exceeded")
            && d < budget + Duration::from_millis(500)
            && active == Some(0);
    }
    // The same over the WebSocket.
    match c.connect().await {
        Ok(mut ws) => {
            let t = Instant::now();
            let _ = ws.send(Message::Text(slow_request().to_string().into())).await;
            let mut last = Value::Null;
            let code = loop {
                match next(&mut ws, Duration::from_secs(10)).await {
                    Ok(m) => last = m,
                    Err(code) => break code,
                }
            };
            let d = t.elapsed();
            let active = c.until_idle(Duration::from_secs(5)).await.map(|_| 0);
            println!(
                "budget: WebSocket stream of ~20,000 points: last message {} status {}, close {code:?} after {}; active_solves then {active:?}",
                last["type"],
                last["status"],
                ms(d)
            );
            ok &= last["type"] == "error"
                && last["status"] == 503
                && code.is_some_and(|c| c >= 1000)
                && active == Some(0);
            ok &= d < budget + Duration::from_secs(2);
        }
        Err(e) => {
            println!("budget: WebSocket: {e}");
            ok = false;
        }
    }
    // The slot is free: a small solve (24 points, the closed form: well within even a debug
    // build's 20 ms) still answers afterwards.
    let small = json!({"task": {"points_per_side": 5, "points_approach": 2}, "methods": ["analytic"]});
    let r = c.http.post(format!("{}/solve", c.base)).json(&small).send().await;
    let status = r.map(|r| r.status().as_u16()).unwrap_or(0);
    println!("budget: a small solve afterwards: {status}");
    ok && status == 200
}

#[tokio::main]
async fn main() {
    let a = parse_args();
    let ok = match a.mode.as_str() {
        "soak" => soak(&a).await,
        "overload" => overload(&a).await,
        "budget" => budget(&a).await,
        m => usage(&format!("mode {m}")),
    };
    println!("{}: {}", a.mode, if ok { "passed" } else { "FAILED" });
    std::process::exit(if ok { 0 } else { 1 });
}
