//! The command line: `laserkin [serve]`, `laserkin healthcheck`, `laserkin solve [FILE]` and
//! `laserkin openapi`. Every option also reads a `LASERKIN_*` environment variable.

use std::io::{Read, Write};
use std::net::{SocketAddr, TcpStream, ToSocketAddrs};
use std::path::PathBuf;
use std::time::{Duration, Instant};

use clap::{Args, Parser, Subcommand};

use crate::api;
use crate::config::Config;
use crate::solve::SizeLimits;
use crate::telemetry::LogFormat;

/// Joint-motion planning for a robot arm carrying a laser cutter, over HTTP.
#[derive(Debug, Parser)]
#[command(name = "laserkin", version, args_conflicts_with_subcommands = true)]
pub struct Cli {
    /// What to do; `serve` when omitted.
    #[command(subcommand)]
    pub command: Option<Command>,
    /// Options of `serve`, also accepted without the subcommand.
    #[command(flatten)]
    pub serve: ServeArgs,
}

/// The subcommands.
#[derive(Debug, Subcommand)]
pub enum Command {
    /// Serve the HTTP API and the web viewer (the default).
    Serve(ServeArgs),
    /// GET /healthz of a running server; exit 0 when it answers 200, 1 otherwise (for
    /// container health checks).
    Healthcheck(HealthcheckArgs),
    /// Solve one SolveRequest (JSON) from FILE or stdin and print the SolveResponse on stdout;
    /// exit 2 with the problem JSON on stderr for an invalid request, 1 for other failures.
    Solve(SolveArgs),
    /// Print the OpenAPI document (`laserkin openapi > openapi/openapi.json` refreshes the
    /// committed copy).
    Openapi,
}

/// Options of `serve`.
#[derive(Debug, Clone, Args)]
pub struct ServeArgs {
    /// Address to listen on, HOST:PORT.
    #[arg(long, env = "LASERKIN_ADDR", default_value = "127.0.0.1:8080")]
    pub addr: String,
    /// Log format (the level comes from RUST_LOG, default info).
    #[arg(long, env = "LASERKIN_LOG_FORMAT", value_enum, default_value_t = LogFormat::Text)]
    pub log_format: LogFormat,
    /// Request limits.
    #[command(flatten)]
    pub limits: LimitArgs,
    /// Concurrency and the response cache.
    #[command(flatten)]
    pub capacity: CapacityArgs,
    /// Allow browser pages from this origin to call the API (repeat, or comma-separate in the
    /// variable). None by default: no CORS headers, same-origin only.
    #[arg(long = "cors-origin", env = "LASERKIN_CORS_ORIGINS", value_delimiter = ',')]
    pub cors_origins: Vec<String>,
    /// Serve the viewer's files from this directory (a checkout's `web/`), read at each
    /// request, instead of the copies built into the binary: a change to the viewer shows on
    /// reload. Only the viewer's own files are served from it.
    #[arg(long, env = "LASERKIN_WEB_DIR", value_name = "DIR")]
    pub web_dir: Option<PathBuf>,
}

/// The limits of one request and its solve (`serve` and `solve`).
#[derive(Debug, Clone, Args)]
pub struct LimitArgs {
    /// Largest request body, bytes (413 beyond).
    #[arg(long, env = "LASERKIN_BODY_LIMIT", default_value_t = 1 << 20, value_parser = clap::value_parser!(u64).range(64..))]
    pub body_limit: u64,
    /// Most path points per request (422 beyond).
    #[arg(long, env = "LASERKIN_MAX_POINTS", default_value_t = SizeLimits::default().max_points as u64, value_parser = clap::value_parser!(u64).range(2..))]
    pub max_points: u64,
    /// Most polygon vertices per request (422 beyond).
    #[arg(long, env = "LASERKIN_MAX_VERTICES", default_value_t = SizeLimits::default().max_vertices as u64, value_parser = clap::value_parser!(u64).range(3..))]
    pub max_vertices: u64,
    /// Most entities (DXF) or elements (SVG) of a drawing (422 beyond).
    #[arg(long, env = "LASERKIN_MAX_ENTITIES", default_value_t = SizeLimits::default().max_entities as u64, value_parser = clap::value_parser!(u64).range(1..))]
    pub max_entities: u64,
    /// Most vertices of one contour of a job, given, imported or offset (422 beyond).
    #[arg(long, env = "LASERKIN_MAX_CONTOUR_VERTICES", default_value_t = SizeLimits::default().max_contour_vertices as u64, value_parser = clap::value_parser!(u64).range(2..))]
    pub max_contour_vertices: u64,
    /// Time budget of one solve from its admission, ms; a solve past it is stopped (503).
    #[arg(long, env = "LASERKIN_SOLVE_TIMEOUT_MS", default_value_t = 10_000, value_parser = clap::value_parser!(u64).range(1..))]
    pub solve_timeout_ms: u64,
}

/// How many solves the server takes at once, and its response cache (`serve` only).
#[derive(Debug, Clone, Args)]
pub struct CapacityArgs {
    /// Solves running at once; one more gets 503 with Retry-After.
    #[arg(long, env = "LASERKIN_MAX_CONCURRENT_SOLVES", default_value_t = 64, value_parser = clap::value_parser!(u64).range(1..=100_000))]
    pub max_concurrent_solves: u64,
    /// Solves computing at once (default: one per core); admitted solves beyond wait their turn.
    #[arg(long, env = "LASERKIN_SOLVE_THREADS", value_parser = clap::value_parser!(u64).range(1..=1024))]
    pub solve_threads: Option<u64>,
    /// Recent POST /solve responses cached for identical requests (0: no cache; about 300 kB
    /// each for the default task).
    #[arg(long, env = "LASERKIN_CACHE_ENTRIES", default_value_t = 64, value_parser = clap::value_parser!(u64).range(0..=100_000))]
    pub cache_entries: u64,
    /// Most bytes of cached responses; a response over a quarter of it is not cached.
    #[arg(long, env = "LASERKIN_CACHE_BYTES", default_value_t = 32 << 20, value_parser = clap::value_parser!(u64).range(0..))]
    pub cache_bytes: u64,
}

/// Options of `healthcheck`.
#[derive(Debug, Clone, Args)]
pub struct HealthcheckArgs {
    /// Address of the server, HOST:PORT (0.0.0.0 and [::] mean this machine).
    #[arg(long, env = "LASERKIN_ADDR", default_value = "127.0.0.1:8080")]
    pub addr: String,
    /// Give up after this long, ms.
    #[arg(long, default_value_t = 2000)]
    pub timeout_ms: u64,
}

/// Options of `solve`.
#[derive(Debug, Clone, Args)]
pub struct SolveArgs {
    /// The SolveRequest JSON; stdin when omitted or `-`.
    pub file: Option<PathBuf>,
    /// Indent the output.
    #[arg(long)]
    pub pretty: bool,
    /// Write the timed trajectory as this file format instead of the SolveResponse (the bytes
    /// `POST /export` answers; the request needs `task.feed` and may carry `export` options).
    #[arg(long, value_parser = ["csv", "joint_trajectory", "urscript", "krl"])]
    pub format: Option<String>,
    /// Request limits.
    #[command(flatten)]
    pub limits: LimitArgs,
}

impl ServeArgs {
    /// The server configuration these options describe.
    pub fn config(&self) -> Config {
        let size = |v: u64| usize::try_from(v).unwrap_or(usize::MAX);
        let capacity = &self.capacity;
        Config {
            max_concurrent_solves: size(capacity.max_concurrent_solves),
            solve_threads: capacity.solve_threads.map_or_else(|| Config::default().solve_threads, size),
            cache_entries: size(capacity.cache_entries),
            cache_bytes: size(capacity.cache_bytes),
            cors_origins: self.cors_origins.clone(),
            web_dir: self.web_dir.clone(),
            ..self.limits.config()
        }
    }
}

impl LimitArgs {
    /// The configuration of these limits, the rest as by default.
    pub fn config(&self) -> Config {
        let size = |v: u64| usize::try_from(v).unwrap_or(usize::MAX);
        Config {
            limits: SizeLimits {
                max_points: size(self.max_points),
                max_vertices: size(self.max_vertices),
                max_entities: size(self.max_entities),
                max_contour_vertices: size(self.max_contour_vertices),
            },
            body_limit: size(self.body_limit),
            solve_timeout: Duration::from_millis(self.solve_timeout_ms),
            ..Config::default()
        }
    }
}

/// `healthcheck`: a plain HTTP/1.1 GET /healthz over a std TcpStream (no client library in
/// the binary), true when the server answers 200.
pub fn healthcheck(args: &HealthcheckArgs) -> Result<(), String> {
    let timeout = Duration::from_millis(args.timeout_ms.max(1));
    let addrs: Vec<SocketAddr> = args
        .addr
        .to_socket_addrs()
        .map_err(|e| format!("cannot resolve {}: {e}", args.addr))?
        .map(|mut a| {
            // A server bound to the wildcard address is reached through loopback.
            if a.ip().is_unspecified() {
                a.set_ip(if a.is_ipv4() { [127, 0, 0, 1].into() } else { std::net::Ipv6Addr::LOCALHOST.into() });
            }
            a
        })
        .collect();
    let started = Instant::now();
    let addr = addrs.first().ok_or_else(|| format!("{} resolves to no address", args.addr))?;
    let mut stream = TcpStream::connect_timeout(addr, timeout).map_err(|e| format!("cannot connect to {addr}: {e}"))?;
    let left = timeout.saturating_sub(started.elapsed()).max(Duration::from_millis(1));
    stream.set_read_timeout(Some(left)).map_err(|e| e.to_string())?;
    stream.set_write_timeout(Some(left)).map_err(|e| e.to_string())?;
    write!(stream, "GET /healthz HTTP/1.1\r\nHost: {addr}\r\nConnection: close\r\nAccept: application/json\r\n\r\n")
        .map_err(|e| format!("cannot send the request: {e}"))?;
    let mut response = Vec::new();
    // A small, bounded read: the status line is all that matters.
    stream.take(64 * 1024).read_to_end(&mut response).map_err(|e| format!("no answer from {addr}: {e}"))?;
    let text = String::from_utf8_lossy(&response);
    let status_line = text.lines().next().unwrap_or("");
    let status = status_line.split_whitespace().nth(1).unwrap_or("");
    if status == "200" { Ok(()) } else { Err(format!("{addr} answered `{status_line}`")) }
}

/// The `solve` command's failure: the exit code and what to print on stderr.
#[derive(Debug)]
pub struct SolveFailure {
    /// 2 for an invalid request, 1 otherwise.
    pub code: u8,
    /// A problem JSON or a plain message.
    pub stderr: Vec<u8>,
}

/// `solve`: the request from `args.file` or `input`, the response JSON.
pub fn solve(args: &SolveArgs, input: &mut dyn Read) -> Result<Vec<u8>, SolveFailure> {
    let fail = |code, msg: String| SolveFailure { code, stderr: msg.into_bytes() };
    let mut body = Vec::new();
    match &args.file {
        Some(p) if p.as_os_str() != "-" => {
            body = std::fs::read(p).map_err(|e| fail(1, format!("cannot read {}: {e}\n", p.display())))?;
        }
        _ => {
            input.read_to_end(&mut body).map_err(|e| fail(1, format!("cannot read stdin: {e}\n")))?;
        }
    }
    let config = args.limits.config();
    let problem = |e: api::ApiError| {
        let mut stderr = e.to_json();
        stderr.push(b'\n');
        SolveFailure { code: if e.status().is_client_error() { 2 } else { 1 }, stderr }
    };
    let deadline = Instant::now() + config.solve_timeout;
    if let Some(format) = args.format.as_deref().and_then(crate::export::Format::from_name) {
        let job = api::export::parse_export(&body, &config.limits, Some(format)).map_err(problem)?;
        return api::export::run_export(&job, deadline, config.solve_timeout, &|| false)
            .map(String::into_bytes)
            .map_err(problem);
    }
    let request: api::request::SolveRequest = api::json::parse_json(&body).map_err(problem)?;
    let spec = request.to_spec(&config.limits).map_err(|e| problem(api::ApiError::invalid(e)))?;
    let solved = api::solve_to_json(&spec, deadline, config.solve_timeout, &|| false, args.pretty).map_err(problem)?;
    let mut out = solved.body;
    out.push(b'\n');
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn parse(args: &[&str]) -> Result<Cli, clap::Error> {
        Cli::try_parse_from(std::iter::once("laserkin").chain(args.iter().copied()))
    }

    #[test]
    fn serve_takes_every_option_and_maps_it_into_the_config() {
        let serve = |args: &[&str]| match parse(args).expect("serve parses").command {
            Some(Command::Serve(s)) => s.config(),
            None => parse(args).unwrap().serve.config(),
            Some(other) => panic!("not serve: {other:?}"),
        };
        let args = [
            "--max-points",
            "500",
            "--solve-timeout-ms",
            "250",
            "--max-concurrent-solves",
            "3",
            "--solve-threads",
            "2",
            "--cache-entries",
            "0",
            "--cache-bytes",
            "1000",
        ];
        for c in [serve(&args), serve(&[&["serve"][..], &args].concat())] {
            assert_eq!(c.limits.max_points, 500);
            assert_eq!(c.solve_timeout, Duration::from_millis(250));
            assert_eq!((c.max_concurrent_solves, c.solve_threads, c.cache_entries, c.cache_bytes), (3, 2, 0, 1000));
        }
        let d = serve(&[]);
        let default = Config::default();
        assert_eq!((d.max_concurrent_solves, d.cache_entries, d.cache_bytes), (64, 64, 32 << 20));
        assert_eq!(
            (d.solve_threads, d.solve_timeout, d.body_limit),
            (default.solve_threads, default.solve_timeout, default.body_limit)
        );
    }

    #[test]
    fn solve_takes_the_request_limits_and_not_the_servers_capacity() {
        let Some(Command::Solve(s)) =
            parse(&["solve", "--max-points", "500", "--solve-timeout-ms", "250"]).unwrap().command
        else {
            panic!("solve parses")
        };
        let c = s.limits.config();
        assert_eq!((c.limits.max_points, c.solve_timeout), (500, Duration::from_millis(250)));
        for option in ["--cache-entries", "--max-concurrent-solves", "--solve-threads", "--cache-bytes"] {
            let e = parse(&["solve", option, "1"]).expect_err(option);
            assert_eq!(e.kind(), clap::error::ErrorKind::UnknownArgument, "{option}");
        }
    }
}
