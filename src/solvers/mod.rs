//! The five inversions of the cutting path, each over the whole path, each returning the joints
//! per point and the metrics of [`metrics`]:
//!
//! - [`analytic`]: the closed form at every point, one branch, unwrapped;
//! - [`open_loop`]: the seed's Euler integration of q̇ = J⁺v;
//! - [`closed_loop`]: CLIK with error feedback and per-point Newton refinement;
//! - [`nullspace`]: closed loop plus (I − J⁺J)·k0·∇w;
//! - [`global`]: the rotation about the beam chosen over the whole path by dynamic programming
//!   over every closed-form branch, then refined by Newton's method.
//!
//! Progress leaves every method through a callback that can say "stop" ([`Control`]).

pub mod analytic;
pub mod closed_loop;
pub mod differential;
pub mod global;
pub mod metrics;
pub mod nullspace;
pub mod open_loop;

use std::time::{Duration, Instant};

use crate::kinematics::{InverseKinematics, Robot};
use crate::path::CuttingPath;
use crate::warning::WarningCode;
pub use metrics::{Metrics, PerStep, Stats};

/// An inversion method.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Method {
    /// Closed form at every point.
    Analytic,
    /// The seed's open-loop differential inversion.
    OpenLoop,
    /// Closed-loop inverse kinematics.
    ClosedLoop,
    /// Closed loop with null-space optimisation of a secondary objective.
    Nullspace,
    /// The rotation about the beam optimised over the whole path (dynamic programming).
    Global,
}

impl Method {
    /// All five, in the order they run.
    pub const ALL: [Method; 5] =
        [Method::Analytic, Method::OpenLoop, Method::ClosedLoop, Method::Nullspace, Method::Global];

    /// The methods a request without `methods` runs: all but `global`, which is asked for by name.
    pub const DEFAULT: [Method; 4] = [Method::Analytic, Method::OpenLoop, Method::ClosedLoop, Method::Nullspace];

    /// The wire name.
    pub fn name(self) -> &'static str {
        match self {
            Method::Analytic => "analytic",
            Method::OpenLoop => "open_loop",
            Method::ClosedLoop => "closed_loop",
            Method::Nullspace => "nullspace",
            Method::Global => "global",
        }
    }
}

/// Joint values per point, stored flat (point-major) so a 300-point path is one allocation.
#[derive(Clone, Debug, PartialEq, Default)]
pub struct JointPath {
    dof: usize,
    values: Vec<f64>,
}

impl JointPath {
    /// An empty path for `dof` joints with room for `points`.
    pub fn with_capacity(dof: usize, points: usize) -> Self {
        Self { dof, values: Vec::with_capacity(dof * points) }
    }
    /// Appends one configuration.
    pub fn push(&mut self, q: &[f64]) {
        debug_assert_eq!(q.len(), self.dof);
        self.values.extend_from_slice(q);
    }
    /// Number of points.
    pub fn len(&self) -> usize {
        self.values.len().checked_div(self.dof).unwrap_or(0)
    }
    /// Whether no point was stored.
    pub fn is_empty(&self) -> bool {
        self.values.is_empty()
    }
    /// Joints per point.
    pub fn dof(&self) -> usize {
        self.dof
    }
    /// The configuration at point `i`.
    pub fn point(&self, i: usize) -> &[f64] {
        &self.values[i * self.dof..(i + 1) * self.dof]
    }
    /// Every joint value, point-major: point i's joints are the `dof` values from i·dof.
    pub fn values(&self) -> &[f64] {
        &self.values
    }
    /// Iterates over the configurations.
    pub fn iter(&self) -> impl Iterator<Item = &[f64]> {
        self.values.chunks_exact(self.dof.max(1))
    }
    /// Largest |q_i,j − q_{i−1},j| over consecutive points and joints.
    pub fn max_step(&self) -> f64 {
        // Point-major storage: joint j of point i is `dof` values after the same joint of
        // point i − 1, so one zip of the values with themselves one point later pairs them all.
        let n = self.len() * self.dof;
        if n <= self.dof {
            return 0.0;
        }
        let values = &self.values[..n];
        // A comparison rather than f64::max: the same result (a NaN step is skipped by both, and
        // |a − b| is never −0), without the NaN handling of each call.
        let mut max = 0.0;
        for (a, b) in values[self.dof..].iter().zip(values) {
            let step = (a - b).abs();
            if step > max {
                max = step;
            }
        }
        max
    }

    /// Whether `other` holds the same values to the bit (`==` would also match 0.0 with −0.0).
    pub fn same_bits(&self, other: &JointPath) -> bool {
        self.dof == other.dof && same_bits(&self.values, &other.values)
    }
}

/// Whether two series hold the same values to the bit (`==` would also match 0.0 with −0.0,
/// which JSON writes differently).
pub fn same_bits(a: &[f64], b: &[f64]) -> bool {
    a.len() == b.len() && a.iter().zip(b).all(|(x, y)| x.to_bits() == y.to_bits())
}

/// The integer whose order is that of [`f64::total_cmp`]: the bits, with the magnitude bits
/// flipped for negative values (sorting or comparing by it is the total order, cheaper).
#[inline]
pub fn total_order_key(x: f64) -> i64 {
    let bits = x.to_bits() as i64;
    bits ^ (((bits >> 63) as u64) >> 1) as i64
}

/// One point of a method's progress, as the callback sees it.
#[derive(Clone, Copy, Debug)]
pub struct StepReport<'a> {
    /// Which method.
    pub method: Method,
    /// Point index.
    pub index: usize,
    /// The joints at this point.
    pub q: &'a [f64],
    /// mm.
    pub position_error: f64,
    /// rad.
    pub orientation_error: f64,
    /// Task manipulability.
    pub manipulability: f64,
    /// The closed-loop solution's manipulability at this point (null-space method only).
    pub manipulability_baseline: Option<f64>,
    /// |(I − J⁺J)∇w| at this point (null-space method only).
    pub projected_gradient_norm: Option<f64>,
    /// The cheapest accumulated cost of the forward pass at this point (global method only).
    pub global_cost: Option<f64>,
    /// Nodes of this point reached by the forward pass (global method only).
    pub global_nodes: Option<usize>,
}

impl<'a> StepReport<'a> {
    /// The report of point `index` at `q` with its recorded metrics (no null-space fields).
    pub fn new(method: Method, index: usize, q: &'a [f64], m: &metrics::PointMetrics) -> Self {
        Self {
            method,
            index,
            q,
            position_error: m.position_error,
            orientation_error: m.orientation_error,
            manipulability: m.manipulability,
            manipulability_baseline: None,
            projected_gradient_norm: None,
            global_cost: None,
            global_nodes: None,
        }
    }
}

/// The callback's answer.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Flow {
    /// Go on.
    Continue,
    /// Stop the solve (the client went away).
    Stop,
}

/// Why a solve stopped before the end.
#[derive(Clone, Copy, Debug, PartialEq, Eq, thiserror::Error)]
pub enum Stopped {
    /// The progress callback said stop.
    #[error("cancelled")]
    Cancelled,
    /// The time budget ran out.
    #[error("the solve exceeded its time budget")]
    Deadline,
}

/// Progress reporting and cancellation for one solve: the callback, the deadline, and — for a
/// callback that does real work per step — the time spent inside it (not counted as solver
/// time).
pub struct Control<'a> {
    progress: &'a mut dyn FnMut(&StepReport) -> Flow,
    deadline: Option<Instant>,
    in_callback: Duration,
    timed: bool,
    steps: u32,
}

/// Without callback timing the deadline is looked at every this many steps (a clock read costs
/// about as much as a tenth of a step).
const DEADLINE_STRIDE: u32 = 16;

impl<'a> Control<'a> {
    /// A control for a cheap callback (a flag to look at): its time counts as solver time, and
    /// the deadline is checked every [`DEADLINE_STRIDE`] steps.
    pub fn new(progress: &'a mut dyn FnMut(&StepReport) -> Flow, deadline: Option<Instant>) -> Self {
        Self { progress, deadline, in_callback: Duration::ZERO, timed: false, steps: 0 }
    }

    /// A control for a callback that does work per step (serialising, sending): two clock
    /// reads per step measure it, so that [`Self::callback_time`] can be left out of the
    /// solver's time; the deadline is checked at every step.
    pub fn timed(progress: &'a mut dyn FnMut(&StepReport) -> Flow, deadline: Option<Instant>) -> Self {
        Self { timed: true, ..Self::new(progress, deadline) }
    }

    /// Reports a step; `Err` when the solve must stop.
    pub fn step(&mut self, report: &StepReport) -> Result<(), Stopped> {
        let now = if self.timed {
            let started = Instant::now();
            let flow = (self.progress)(report);
            let now = Instant::now();
            self.in_callback += now - started;
            if flow == Flow::Stop {
                return Err(Stopped::Cancelled);
            }
            Some(now)
        } else {
            if (self.progress)(report) == Flow::Stop {
                return Err(Stopped::Cancelled);
            }
            self.steps = self.steps.wrapping_add(1);
            (self.deadline.is_some() && self.steps.is_multiple_of(DEADLINE_STRIDE)).then(Instant::now)
        };
        match (self.deadline, now) {
            (Some(d), Some(now)) if now >= d => Err(Stopped::Deadline),
            _ => Ok(()),
        }
    }

    /// The deadline, for work split over threads (which cannot share the callback).
    pub fn deadline(&self) -> Option<Instant> {
        self.deadline
    }

    /// `Err` once the deadline has passed.
    pub fn check_deadline(&self) -> Result<(), Stopped> {
        match self.deadline {
            Some(d) if Instant::now() >= d => Err(Stopped::Deadline),
            _ => Ok(()),
        }
    }

    /// Total time spent in the callback so far (zero unless [`Self::timed`]).
    pub fn callback_time(&self) -> Duration {
        self.in_callback
    }
}

/// What every method works on.
#[derive(Clone, Copy)]
pub struct Problem<'a> {
    /// The arm.
    pub robot: &'a Robot,
    /// Its inverse kinematics, when it has a closed form (also the singularity measures).
    pub geometry: Option<&'a InverseKinematics>,
    /// The Cartesian path.
    pub path: &'a CuttingPath,
}

/// How a method's run ended.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Outcome {
    /// Every point solved.
    Completed,
    /// The integration produced a non-finite value at this point; the path stops before it.
    Diverged {
        /// First point that could not be computed.
        index: usize,
    },
}

/// A method's trajectory and its per-point record.
#[derive(Clone, Debug, PartialEq)]
pub struct Run {
    /// Joints per point.
    pub joints: JointPath,
    /// Per-point metrics.
    pub per_step: PerStep,
    /// Completed or diverged.
    pub outcome: Outcome,
    /// Points where something worth a warning happened: (index, code, message).
    pub notes: Vec<Note>,
}

/// A remark a method makes about one point.
#[derive(Clone, Debug, PartialEq)]
pub struct Note {
    /// Point index.
    pub index: usize,
    /// What it is about.
    pub code: WarningCode,
    /// For a person.
    pub message: String,
}
