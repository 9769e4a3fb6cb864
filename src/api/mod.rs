//! The HTTP API: wire types (serde + OpenAPI schemas) converted once to the domain, the
//! handlers, the shared state, and the OpenAPI document.
//!
//! - [`request`]: `SolveRequest` and its conversion to [`SolveSpec`];
//! - [`response`]: `SolveResponse` from [`crate::solve::SolveOutcome`];
//! - [`export`]: `POST /export`, the timed trajectory as CSV, ROS JointTrajectory, URScript or
//!   KRL;
//! - [`kinematics`]: `POST /fk` and `POST /ik`;
//! - [`robots`]: `GET /robots`, the catalogue of real robots;
//! - [`problem`]: RFC 9457 problem details, the one error shape;
//! - [`cache`]: recent `POST /solve` responses;
//! - [`json`]: the JSON extractor whose rejection is a problem with the offending path;
//! - [`routes`]: the handlers and the router;
//! - [`web`]: the browser viewer's files, embedded or from `--web-dir`;
//! - [`ws`]: `GET /ws/solve`, the streamed null-space solve.

pub mod cache;
pub mod export;
pub mod json;
pub mod kinematics;
pub mod problem;
pub mod request;
pub mod response;
pub mod robots;
pub mod routes;
pub mod schema;
pub mod web;
pub mod wire;
pub mod ws;

use std::sync::Arc;
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::time::{Duration, Instant};

use tokio::sync::{Semaphore, watch};
use utoipa::OpenApi;

pub use problem::ApiError;
pub use routes::router;

use crate::config::Config;
use crate::solve::{SolveError, SolveSpec, solve};
use crate::solvers::{Flow, Stopped};

/// What every handler shares. Cheap to clone (one `Arc`).
#[derive(Clone, Debug)]
pub struct AppState {
    inner: Arc<Shared>,
}

/// The shared part of [`AppState`].
#[derive(Debug)]
pub struct Shared {
    /// The limits and budgets the server was started with.
    pub config: Config,
    /// One permit per solve that may run at once. Taken with `try_acquire` — a full server
    /// answers 503 at once rather than queueing without bound.
    pub solve_slots: Arc<Semaphore>,
    /// One permit per solve computing now (`Config::solve_threads`); admitted solves wait for
    /// one in arrival order. Bounded by `solve_slots`, so the queue is too.
    pub solve_threads: Arc<Semaphore>,
    /// Solves admitted now (computing or waiting for a thread), HTTP and (later) WebSocket
    /// alike; reported by `/healthz`.
    pub active_solves: AtomicUsize,
    /// Recent solve responses (see [`cache`]).
    pub cache: cache::ResponseCache,
    /// Becomes `true` when graceful shutdown begins. Short requests simply finish; long-lived
    /// handlers (a WebSocket stream) watch it to close with 1001.
    pub shutdown: watch::Receiver<bool>,
}

impl AppState {
    /// State for a server with `config`, told of shutdown through `shutdown`.
    pub fn new(config: Config, shutdown: watch::Receiver<bool>) -> Self {
        let slots = Arc::new(Semaphore::new(config.max_concurrent_solves.max(1)));
        let threads = Arc::new(Semaphore::new(config.solve_threads.max(1)));
        let cache = cache::ResponseCache::new(config.cache_entries, config.cache_bytes);
        Self {
            inner: Arc::new(Shared {
                config,
                solve_slots: slots,
                solve_threads: threads,
                active_solves: AtomicUsize::new(0),
                cache,
                shutdown,
            }),
        }
    }

    /// Admits a solve: takes a solve slot, or `Err(503)` when all are in use, and starts its
    /// time budget. The one way into a solve thread, for `POST /solve` and the WebSocket alike:
    /// [`Admission::start`] then waits for a thread and runs the work there.
    pub fn admit(&self) -> Result<Admission, ApiError> {
        let permit = self
            .solve_slots
            .clone()
            .try_acquire_owned()
            .map_err(|_| ApiError::busy(self.config.max_concurrent_solves))?;
        self.active_solves.fetch_add(1, Ordering::Relaxed);
        let budget = self.config.solve_timeout;
        Ok(Admission {
            slot: Arc::new(SolveSlot { _permit: permit, state: self.clone() }),
            deadline: Instant::now() + budget,
            budget,
            threads: self.solve_threads.clone(),
        })
    }
}

impl std::ops::Deref for AppState {
    type Target = Shared;
    fn deref(&self) -> &Shared {
        &self.inner
    }
}

/// A taken solve slot; released (and `active_solves` decremented) when the last holder drops
/// it — the blocking thread once the work really ended, and a stream once it has sent the
/// result.
#[derive(Debug)]
pub struct SolveSlot {
    _permit: tokio::sync::OwnedSemaphorePermit,
    state: AppState,
}

impl Drop for SolveSlot {
    fn drop(&mut self) {
        self.state.active_solves.fetch_sub(1, Ordering::Relaxed);
    }
}

/// An admitted solve (see [`AppState::admit`]): its slot and its deadline.
#[derive(Debug)]
pub struct Admission {
    slot: Arc<SolveSlot>,
    deadline: Instant,
    budget: Duration,
    threads: Arc<Semaphore>,
}

impl Admission {
    /// Another hold on the slot, for a stream that keeps it until it has sent everything.
    pub fn slot(&self) -> Arc<SolveSlot> {
        self.slot.clone()
    }

    /// Waits for a solve thread (first come, first served; the wait counts against the time
    /// budget, so a request that cannot get one in time gets its 503 when its budget runs out),
    /// then runs `work` on it in the current tracing span. The slot is held by the work and
    /// released when it ends; dropping the returned [`Running`] (the client went away) tells the
    /// work to stop through [`Job::cancelled`].
    pub async fn start<T, F>(self, work: F) -> Result<Running<T>, ApiError>
    where
        T: Send + 'static,
        F: FnOnce(&Job) -> T + Send + 'static,
    {
        let thread = tokio::time::timeout_at(self.deadline.into(), self.threads.clone().acquire_owned())
            .await
            .map_err(|_| ApiError::from_solve(SolveError::Stopped(Stopped::Deadline), self.budget))?
            .map_err(|e| ApiError::internal(&e))?;
        let cancel = Arc::new(AtomicBool::new(false));
        let job = Job { cancel: cancel.clone(), deadline: self.deadline, budget: self.budget };
        let span = tracing::Span::current();
        let slot = self.slot;
        let handle = tokio::task::spawn_blocking(move || {
            let _span = span.entered();
            let _held = (slot, thread);
            work(&job)
        });
        Ok(Running { handle, _cancel: CancelOnDrop(cancel) })
    }
}

/// What the work of an admitted solve is given: its deadline and whether to stop.
#[derive(Debug)]
pub struct Job {
    cancel: Arc<AtomicBool>,
    deadline: Instant,
    budget: Duration,
}

impl Job {
    /// Whether the client went away (poll it at every step).
    pub fn cancelled(&self) -> bool {
        self.cancel.load(Ordering::Relaxed)
    }
    /// When the time budget runs out.
    pub fn deadline(&self) -> Instant {
        self.deadline
    }
    /// The time budget (for the 503's message).
    pub fn budget(&self) -> Duration {
        self.budget
    }
}

/// Work running on a solve thread; await [`Running::join`] for its result. Dropping it
/// cancels the work (it stops at its next step).
#[derive(Debug)]
pub struct Running<T> {
    handle: tokio::task::JoinHandle<T>,
    _cancel: CancelOnDrop,
}

impl<T> Running<T> {
    /// The work's result (a panicked solve thread is an internal error).
    pub async fn join(mut self) -> Result<T, ApiError> {
        (&mut self.handle).await.map_err(|e| ApiError::internal(&e))
    }
}

/// Sets its flag when dropped: the handler future is dropped when the client disconnects,
/// and the solver's progress callback then says stop.
#[derive(Debug)]
struct CancelOnDrop(Arc<AtomicBool>);

impl Drop for CancelOnDrop {
    fn drop(&mut self) {
        self.0.store(true, Ordering::Relaxed);
    }
}

/// A solved request, serialised.
#[derive(Debug)]
pub struct Solved {
    /// The SolveResponse JSON.
    pub body: Vec<u8>,
    /// Time in the solver.
    pub solve_time: Duration,
    /// Time converting to wire types and writing JSON.
    pub serialize_time: Duration,
}

/// Runs a solve until `deadline` (`budget` after its admission, for the error message) and
/// serialises its response. `cancelled` is polled at every path point of every method (the
/// progress callback), so a client that went away stops the work. Synchronous: call it from a
/// blocking thread.
pub fn solve_to_json(
    spec: &SolveSpec,
    deadline: Instant,
    budget: Duration,
    cancelled: &dyn Fn() -> bool,
    pretty: bool,
) -> Result<Solved, ApiError> {
    let started = Instant::now();
    let mut progress = |_: &crate::solvers::StepReport| if cancelled() { Flow::Stop } else { Flow::Continue };
    let outcome = solve(spec, &mut progress, Some(deadline)).map_err(|e| ApiError::from_solve(e, budget))?;
    let solve_time = started.elapsed();
    let response = response::SolveResponse::from(outcome);
    // About 1 kB per point for four methods: sized once instead of doubling a dozen times.
    let mut body = Vec::with_capacity(4096 + response.points * 1100);
    response.write_json(&mut body, pretty).map_err(|e| ApiError::internal(&e))?;
    let serialize_time = started.elapsed() - solve_time;
    tracing::debug!(
        points = response.points,
        solve_us = solve_time.as_micros() as u64,
        serialize_us = serialize_time.as_micros() as u64,
        bytes = body.len(),
        "solved"
    );
    Ok(Solved { body, solve_time, serialize_time })
}

/// The OpenAPI document of the service.
#[derive(OpenApi)]
#[openapi(
    info(
        title = "laserkin",
        description = "Joint-motion planning for a robot arm carrying a laser cutter. In: the arm \
            (a catalogued industrial arm, DH in either convention or a URDF) and the part (a polygon, \
            closed contours with arcs, or a DXF or SVG drawing, on a sheet placed anywhere). Out: the \
            joint trajectories of up to five inversion methods (closed form, open loop, closed loop, \
            null-space optimisation, and global, the beam's free rotation optimised over the whole \
            path) with error, manipulability and singularity metrics, timed at a feed rate under the \
            joints' limits when asked, or a program for the controller (POST /export). Units: mm, \
            rad, s. Poses are 4×4 row-major nested arrays. Every error is an RFC 9457 problem \
            (application/problem+json) with errors[].path naming the offending field."
    ),
    // The routed paths come from `routes::api_routes`; this one is served by Swagger UI's own
    // router and only documented.
    paths(routes::docs),
    components(schemas(problem::Problem, problem::ProblemField, problem::UnreachableEntry)),
    tags(
        (name = "solve", description = "Plan a cut: the path and its joint trajectories"),
        (name = "kinematics", description = "Forward and inverse kinematics of one configuration or pose"),
        (name = "service", description = "Health, defaults and this document"),
        (name = "viewer", description = "The browser viewer, served from the binary")
    )
)]
pub struct ApiDoc;

/// The OpenAPI document as served and committed: pretty JSON with a final newline. Its paths
/// are those of the router ([`routes::api_routes`]).
pub fn openapi_json() -> String {
    let (_, doc) = routes::api_routes().split_for_parts();
    let mut s = doc.to_pretty_json().expect("the OpenAPI document serialises");
    s.push('\n');
    s
}
