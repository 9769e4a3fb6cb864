//! Load test of `POST /solve` with the default request (`{}`), with and without the response
//! cache, and with distinct default-sized requests (the default rectangle shifted by hundredths of
//! a millimetre, so no two are alike and the cache never answers), and where the time of one
//! request goes.
//!
//! `cargo bench --bench http` starts the server in-process on 127.0.0.1:0 and drives it with a
//! small keep-alive HTTP/1.1 load generator (16 connections for 10 s by default), then prints
//! requests/s, latency percentiles and errors, and the in-process split of one request into
//! solving and JSON serialisation. Loopback only, bounded in time and count.
//!
//! Environment: `LASERKIN_BENCH_CONNECTIONS` (16), `LASERKIN_BENCH_SECS` (10),
//! `LASERKIN_BENCH_ADDR` (a loopback HOST:PORT of an already running server instead of the
//! in-process one).

use std::net::SocketAddr;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::time::{Duration, Instant};

use laserkin::api::request::SolveRequest;
use laserkin::api::response::SolveResponse;
use laserkin::config::Config;
use laserkin::solve::{SolveSpec, solve};
use laserkin::solvers::Flow;
use tokio::io::{AsyncReadExt, AsyncWriteExt};
use tokio::net::TcpStream;

/// No run sends more than this many requests, whatever the duration.
const MAX_REQUESTS: usize = 2_000_000;

fn env_or<T: std::str::FromStr>(name: &str, default: T) -> T {
    std::env::var(name).ok().and_then(|v| v.parse().ok()).unwrap_or(default)
}

fn main() {
    // `cargo bench` passes `--bench`; a filter argument that is not ours means another bench.
    if std::env::args().skip(1).any(|a| !a.starts_with('-') && a != "http") {
        return;
    }
    let connections: usize = env_or("LASERKIN_BENCH_CONNECTIONS", 16);
    let secs: u64 = env_or("LASERKIN_BENCH_SECS", 10);
    let cores = std::thread::available_parallelism().map_or(1, |n| n.get());

    split_of_one_request();
    in_process_on_every_core(cores);

    // In-process: with the response cache (identical requests are its best case) and without
    // (every request solved); against LASERKIN_BENCH_ADDR: whatever that server does.
    match std::env::var("LASERKIN_BENCH_ADDR") {
        Ok(a) => {
            let addr: SocketAddr = a.parse().expect("LASERKIN_BENCH_ADDR is HOST:PORT");
            assert!(addr.ip().is_loopback(), "the load generator only targets loopback addresses");
            phase("external server", Body::Default, addr, connections, secs, cores);
            phase("external server", Body::Distinct, addr, connections, secs, cores);
        }
        Err(_) => {
            let runs = [
                ("response cache on (default)", Body::Default, 64),
                ("response cache off", Body::Default, 0),
                ("response cache on (default)", Body::Distinct, 64),
            ];
            for (label, body, cache_entries) in runs {
                let server_rt = tokio::runtime::Builder::new_multi_thread().enable_all().build().unwrap();
                let listener = server_rt.block_on(tokio::net::TcpListener::bind("127.0.0.1:0")).unwrap();
                let addr = listener.local_addr().unwrap();
                let (tx, rx) = tokio::sync::oneshot::channel::<()>();
                let config = Config { cache_entries, ..Config::default() };
                server_rt.spawn(laserkin::server::run(listener, config, async {
                    let _ = rx.await;
                }));
                phase(label, body, addr, connections, secs, cores);
                let _ = tx.send(());
                server_rt.shutdown_timeout(Duration::from_secs(5));
            }
        }
    }
}

/// What the connections post.
#[derive(Clone, Copy, Debug)]
enum Body {
    /// `{}` every time.
    Default,
    /// Request k: the default rectangle moved by (k mod 400)·0.01 mm in x and
    /// (k div 400 mod 1000)·0.01 mm in y — 300 points and four methods like `{}`, but never the same.
    Distinct,
}

impl Body {
    fn describe(self) -> &'static str {
        match self {
            Body::Default => "POST /solve {}",
            Body::Distinct => "POST /solve, distinct default-sized requests",
        }
    }

    fn json(self, k: usize) -> String {
        match self {
            Body::Default => "{}".into(),
            Body::Distinct => {
                let dx = (k % 400) as f64 * 0.01;
                let dy = (k / 400 % 1000) as f64 * 0.01;
                let (x0, x1, y0, y1) = (100.0 + dx, 160.0 + dx, -50.0 + dy, 50.0 + dy);
                format!(
                    r#"{{"task":{{"polygon":[[{x0:.2},{y1:.2}],[{x1:.2},{y1:.2}],[{x1:.2},{y0:.2}],[{x0:.2},{y0:.2}]]}}}}"#
                )
            }
        }
    }
}

fn phase(label: &str, body: Body, addr: SocketAddr, connections: usize, secs: u64, cores: usize) {
    // The client gets its own single thread, like an external load generator would.
    let client_rt = tokio::runtime::Builder::new_current_thread().enable_all().build().unwrap();
    let cpu_before = process_cpu_time();
    let result = client_rt.block_on(load(addr, body, connections, Duration::from_secs(secs)));
    let cpu = process_cpu_time().zip(cpu_before).map(|(after, before)| after.saturating_sub(before));
    let mut latencies = result.latencies;
    latencies.sort_unstable();
    let pct =
        |p: f64| latencies.get(((latencies.len() as f64 * p) as usize).min(latencies.len().saturating_sub(1))).copied();
    let ms = |d: Option<Duration>| d.map_or(f64::NAN, |d| d.as_secs_f64() * 1e3);
    println!(
        "{}, {label}: {connections} connections, {:.1} s, {cores} cores: {} ok, {} errors, \
         {:.0} requests/s, p50 {:.2} ms, p90 {:.2} ms, p99 {:.2} ms, max {:.2} ms, {:.0} kB per response",
        body.describe(),
        result.elapsed.as_secs_f64(),
        latencies.len(),
        result.errors,
        latencies.len() as f64 / result.elapsed.as_secs_f64(),
        ms(pct(0.50)),
        ms(pct(0.90)),
        ms(pct(0.99)),
        ms(latencies.last().copied()),
        result.bytes as f64 / latencies.len().max(1) as f64 / 1e3,
    );
    // CPU per request does not depend on what else runs on the machine, unlike requests/s.
    if let Some(cpu) = cpu
        && !latencies.is_empty()
    {
        let per_request = cpu.as_secs_f64() / latencies.len() as f64;
        println!(
            "  CPU of this process (server and load generator): {:.0} µs per request, so at most {:.0} requests/s \
             on {cores} otherwise idle cores",
            per_request * 1e6,
            cores as f64 / per_request
        );
    }
}

/// User + system CPU time of this process so far (Linux `/proc`, USER_HZ = 100).
fn process_cpu_time() -> Option<Duration> {
    let stat = std::fs::read_to_string("/proc/self/stat").ok()?;
    // Fields after the parenthesised command name; utime and stime are the 14th and 15th.
    let rest = &stat[stat.rfind(')')? + 2..];
    let fields: Vec<&str> = rest.split_whitespace().collect();
    let ticks: u64 = fields.get(11)?.parse::<u64>().ok()? + fields.get(12)?.parse::<u64>().ok()?;
    Some(Duration::from_millis(ticks * 10))
}

/// In-process, no HTTP: the solver, then the wire conversion and its JSON (as the server writes it).
fn split_of_one_request() {
    let spec = SolveSpec::default_task();
    let (mut t_solve, mut t_convert, mut t_json, mut bytes) = (Duration::ZERO, Duration::ZERO, Duration::ZERO, 0);
    let rounds = 300;
    for _ in 0..rounds {
        let t0 = Instant::now();
        let outcome = solve(&spec, &mut |_| Flow::Continue, None).expect("the default task solves");
        let t1 = Instant::now();
        let response = SolveResponse::from(outcome);
        let t2 = Instant::now();
        let mut body = Vec::with_capacity(400_000);
        response.write_json(&mut body, false).unwrap();
        let t3 = Instant::now();
        t_solve += t1 - t0;
        t_convert += t2 - t1;
        t_json += t3 - t2;
        bytes = body.len();
    }
    let us = |d: Duration| d.as_secs_f64() * 1e6 / f64::from(rounds);
    println!(
        "one default request in-process (mean of {rounds}): solve {:.0} µs, wire conversion {:.0} µs, \
         JSON {:.0} µs ({} bytes)",
        us(t_solve),
        us(t_convert),
        us(t_json),
        bytes
    );
}

/// The ceiling without HTTP: `cores` threads at once doing what the solve threads do (solve, wire
/// conversion, JSON), distinct requests — the most requests/s this machine could serve.
fn in_process_on_every_core(cores: usize) {
    let rounds = 150;
    let started = Instant::now();
    std::thread::scope(|scope| {
        for t in 0..cores {
            scope.spawn(move || {
                for k in 0..rounds {
                    let spec = distinct_spec(t * rounds + k);
                    let outcome = solve(&spec, &mut |_| Flow::Continue, None).expect("the task solves");
                    let response = SolveResponse::from(outcome);
                    let mut body = Vec::with_capacity(400_000);
                    response.write_json(&mut body, false).unwrap();
                    std::hint::black_box(body);
                }
            });
        }
    });
    let elapsed = started.elapsed().as_secs_f64();
    println!(
        "in-process, no HTTP, {cores} threads at once (distinct requests, {} each): {:.0} requests/s, {:.0} µs per \
         request per thread",
        rounds,
        (cores * rounds) as f64 / elapsed,
        elapsed * 1e6 / rounds as f64
    );
}

/// Request k of [`Body::Distinct`] as a validated spec.
fn distinct_spec(k: usize) -> SolveSpec {
    let request: SolveRequest = serde_json::from_str(&Body::Distinct.json(k)).expect("the request parses");
    request.to_spec(&Config::default().limits).expect("the request is valid")
}

struct LoadResult {
    latencies: Vec<Duration>,
    errors: usize,
    bytes: usize,
    elapsed: Duration,
}

async fn load(addr: SocketAddr, body: Body, connections: usize, duration: Duration) -> LoadResult {
    let started = Instant::now();
    let stop_at = started + duration;
    let counter = std::sync::Arc::new(AtomicUsize::new(0));
    let max = MAX_REQUESTS / connections.max(1);
    let tasks: Vec<_> =
        (0..connections).map(|_| tokio::spawn(connection(addr, body, counter.clone(), stop_at, max))).collect();
    let mut out = LoadResult { latencies: Vec::new(), errors: 0, bytes: 0, elapsed: Duration::ZERO };
    for t in tasks {
        let (lat, errors, bytes) = t.await.unwrap();
        out.latencies.extend(lat);
        out.errors += errors;
        out.bytes += bytes;
    }
    out.elapsed = started.elapsed();
    out
}

/// One keep-alive connection sending `body` until `stop_at` (request k from the shared
/// `counter`); reconnects after an error.
async fn connection(
    addr: SocketAddr,
    body: Body,
    counter: std::sync::Arc<AtomicUsize>,
    stop_at: Instant,
    max: usize,
) -> (Vec<Duration>, usize, usize) {
    let request = |k: usize| {
        let json = body.json(k);
        format!(
            "POST /solve HTTP/1.1\r\nHost: {addr}\r\nContent-Type: application/json\r\nContent-Length: {}\r\n\r\n{json}",
            json.len()
        )
    };
    let (mut latencies, mut errors, mut bytes) = (Vec::new(), 0, 0);
    let mut buf = Vec::with_capacity(1 << 20);
    let mut stream: Option<TcpStream> = None;
    while Instant::now() < stop_at && latencies.len() + errors < max {
        if stream.is_none() {
            match TcpStream::connect(addr).await {
                Ok(s) => {
                    s.set_nodelay(true).ok();
                    stream = Some(s);
                }
                Err(_) => {
                    errors += 1;
                    tokio::time::sleep(Duration::from_millis(10)).await;
                    continue;
                }
            }
        }
        let s = stream.as_mut().unwrap();
        let request = request(counter.fetch_add(1, Ordering::Relaxed));
        let t0 = Instant::now();
        match exchange(s, request.as_bytes(), &mut buf).await {
            Ok((200, n)) => {
                latencies.push(t0.elapsed());
                bytes += n;
            }
            Ok(_) => errors += 1,
            Err(_) => {
                errors += 1;
                stream = None;
            }
        }
    }
    (latencies, errors, bytes)
}

/// Writes one request and reads one response (Content-Length framing); its status and body size.
async fn exchange(s: &mut TcpStream, request: &[u8], buf: &mut Vec<u8>) -> std::io::Result<(u16, usize)> {
    s.write_all(request).await?;
    buf.clear();
    let mut chunk = [0u8; 64 * 1024];
    let header_end = loop {
        let n = s.read(&mut chunk).await?;
        if n == 0 {
            return Err(std::io::ErrorKind::UnexpectedEof.into());
        }
        buf.extend_from_slice(&chunk[..n]);
        if let Some(i) = buf.windows(4).position(|w| w == b"\r\n\r\n") {
            break i + 4;
        }
    };
    let head = String::from_utf8_lossy(&buf[..header_end]).to_ascii_lowercase();
    let status = head.split_whitespace().nth(1).and_then(|s| s.parse().ok()).unwrap_or(0);
    let length: usize = head
        .lines()
        .find_map(|l| l.strip_prefix("content-length:"))
        .and_then(|v| v.trim().parse().ok())
        .ok_or(std::io::ErrorKind::InvalidData)?;
    while buf.len() < header_end + length {
        let n = s.read(&mut chunk).await?;
        if n == 0 {
            return Err(std::io::ErrorKind::UnexpectedEof.into());
        }
        buf.extend_from_slice(&chunk[..n]);
    }
    Ok((status, length))
}
