//! One solve, end to end: [`SolveSpec::new`] validates → [`Prepared::new`] builds the cutting
//! path, checks every point is reachable and finds the start configuration → [`Prepared::run`]
//! runs the requested methods in order (analytic, open loop, closed loop, null space) → metrics,
//! warnings and the comparison across methods. Synchronous; the HTTP layer runs it on a blocking
//! thread and streams its progress.

use std::time::{Duration, Instant};

use crate::error::FieldError;
use crate::kinematics::angles::wrap_to_pi;
use crate::kinematics::{Configuration, InverseKinematics, Robot, SingularityThresholds};
use crate::path::{
    ContourKind, ContourReport, CuttingPath, JobContour, JobOptions, JobSpec, MoveKind, PathParams, PathSpec,
    SegmentKind,
};
use crate::solvers::closed_loop::{self, ClosedLoopParams};
use crate::solvers::global::{self, GlobalParams, GlobalReport};
use crate::solvers::nullspace::{self, NullspaceParams, NullspaceReport};
use crate::solvers::{
    Control, Flow, JointPath, Method, Metrics, Outcome, PerStep, Problem, Run, StepReport, Stopped, analytic,
    open_loop, total_order_key,
};
use crate::timing::Timing;
use crate::timing::plan::{TimingParams, TimingPlan, TimingSpec};
use crate::warning::WarningCode;

/// Service-side bounds on a request's size.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SizeLimits {
    /// Most path points per request.
    pub max_points: usize,
    /// Most polygon vertices.
    pub max_vertices: usize,
    /// Most entities (DXF) or elements (SVG) of a drawing.
    pub max_entities: usize,
    /// Most vertices of one contour (given, imported or offset).
    pub max_contour_vertices: usize,
}

impl Default for SizeLimits {
    fn default() -> Self {
        Self { max_points: 20_000, max_vertices: 1_000, max_entities: 20_000, max_contour_vertices: 10_000 }
    }
}

/// A job of contours as given: the input of [`JobSpec::new`], which [`SolveSpec::new`] calls.
#[derive(Clone, Debug, PartialEq)]
pub struct JobParams {
    /// The contours, from `task.contours` or `task.drawing`.
    pub contours: Vec<JobContour>,
    /// Kerf, leads, sampling, workpiece, order, limits.
    pub options: JobOptions,
    /// Remarks on the input for the response's warnings (entities skipped by design, a unit
    /// assumed).
    pub notes: Vec<(WarningCode, String)>,
}

/// A validated task: the polygon of today or a job of contours.
#[derive(Clone, Debug, PartialEq)]
pub enum TaskSpec {
    /// `task.polygon` (or the default task).
    Polygon(PathSpec),
    /// `task.contours` or `task.drawing`.
    Job(JobSpec),
}

impl TaskSpec {
    /// Number of points the path will have.
    pub fn point_count(&self) -> usize {
        match self {
            TaskSpec::Polygon(p) => p.point_count(),
            TaskSpec::Job(j) => j.point_count(),
        }
    }

    /// The sampled path.
    pub fn build(&self) -> CuttingPath {
        match self {
            TaskSpec::Polygon(p) => p.build(),
            TaskSpec::Job(j) => j.build(),
        }
    }

    /// The contours in cut order; a polygon is one outer contour, cut without offset.
    pub fn contours(&self) -> Vec<ContourReport> {
        match self {
            TaskSpec::Job(j) => j.contours().to_vec(),
            TaskSpec::Polygon(p) => {
                let v = p.polygon().vertices();
                let length: f64 = (0..v.len())
                    .map(|i| {
                        let (a, b) = (v[i], v[(i + 1) % v.len()]);
                        (b[0] - a[0]).hypot(b[1] - a[1])
                    })
                    .sum();
                vec![ContourReport {
                    input: 0,
                    kind: ContourKind::Outer,
                    source: "polygon".to_string(),
                    depth: 0,
                    parent: None,
                    length,
                    area: p.polygon().signed_area().abs(),
                    offset: 0.0,
                    beam_length: length,
                    start: v[0],
                    pierce: v[0],
                    vertices: v.iter().map(|p| crate::path::Vertex::new(p[0], p[1], 0.0)).collect(),
                }]
            }
        }
    }
}

/// A solve as given, before validation: the input of [`SolveSpec::new`]. Plain data — start from
/// [`SolveParams::default_task`] and change what you need. The robot and the polygon are
/// already domain values (their constructors validated them); everything else is checked by
/// [`SolveSpec::new`].
#[derive(Clone, Debug, PartialEq)]
pub struct SolveParams {
    /// The arm.
    pub robot: Robot,
    /// The polygon path to build (when `job` is `None`).
    pub path: PathParams,
    /// A job of contours instead of the polygon.
    pub job: Option<JobParams>,
    /// Methods to report, any order (normalised to run order, duplicates dropped).
    pub methods: Vec<Method>,
    /// Whether the client named the methods (an unsupported closed form is then an error; by
    /// default it is skipped with a warning).
    pub methods_explicit: bool,
    /// Closed-form branch, also the start of the differential methods.
    pub configuration: Configuration,
    /// Closed-loop parameters.
    pub closed_loop: ClosedLoopParams,
    /// Null-space parameters.
    pub nullspace: NullspaceParams,
    /// Global-method parameters.
    pub global: GlobalParams,
    /// Singularity warning thresholds.
    pub thresholds: SingularityThresholds,
    /// Start configuration for arms without a closed form.
    pub initial_q: Option<Vec<f64>>,
    /// Cutting at a feed rate: the time law's settings (`None`: the seed's `ctraj` timing
    /// only).
    pub timing: Option<TimingParams>,
}

impl SolveParams {
    /// The default request: the seed's arm and the default task, the four default methods.
    pub fn default_task() -> Self {
        Self {
            robot: Robot::seed_arm(),
            path: PathParams::default_task(),
            job: None,
            methods: Method::DEFAULT.to_vec(),
            methods_explicit: false,
            configuration: Configuration::default(),
            closed_loop: ClosedLoopParams::default(),
            nullspace: NullspaceParams::default(),
            global: GlobalParams::default(),
            thresholds: SingularityThresholds::default(),
            initial_q: None,
            timing: None,
        }
    }
}

/// A validated solve request: [`SolveParams`] that passed [`SolveSpec::new`]. Its fields are
/// private, so what was validated cannot change afterwards, and [`solve`] does not check again.
#[derive(Clone, Debug, PartialEq)]
pub struct SolveSpec {
    params: SolveParams,
    path: TaskSpec,
    timing: Option<TimingSpec>,
}

impl SolveSpec {
    /// Validates `params` within `limits`: the path (errors under `task.`), then the cross-field
    /// checks (`closed_loop.gain` against `task.dt`, ...). Every error found is returned.
    pub fn new(mut params: SolveParams, limits: &SizeLimits) -> Result<Self, Vec<FieldError>> {
        let mut errors = Vec::new();
        let (path, dt) = match &params.job {
            None => (PathSpec::new(params.path.clone(), limits.max_points).map(TaskSpec::Polygon), params.path.dt),
            Some(job) => (JobSpec::new(&job.contours, job.options.clone()).map(TaskSpec::Job), job.options.dt),
        };
        let path = path.map_err(|e| errors.push(e.under("task")));
        let c = &params.closed_loop;
        let kdt = c.gain * dt;
        if !(c.gain.is_finite() && kdt > 0.0 && kdt < 2.0) {
            errors.push(FieldError::new(
                "closed_loop.gain",
                format!(
                    "gain·dt must lie in (0, 2) for the error to contract; gain = {} 1/s with dt = {} s gives {kdt}",
                    c.gain, dt
                ),
            ));
        }
        if !c.tolerance.is_finite() || !(1e-15..=1.0).contains(&c.tolerance) {
            errors.push(FieldError::new("closed_loop.tolerance", "must be in [1e-15, 1] (mm and rad)"));
        }
        if c.max_iterations > 100 {
            errors.push(FieldError::new("closed_loop.max_iterations", "at most 100"));
        }
        let k0 = params.nullspace.k0;
        if !k0.is_finite() || !(0.0..=1e6).contains(&k0) {
            errors.push(FieldError::new("nullspace.k0", "must be a finite number in [0, 1e6]"));
        }
        let g = &params.global;
        if !(1..=global::MAX_ANGLES).contains(&g.angles) {
            errors.push(FieldError::new("global.angles", format!("must be in [1, {}]", global::MAX_ANGLES)));
        }
        for (name, v) in [
            ("manipulability", g.weights.manipulability),
            ("joint_limits", g.weights.joint_limits),
            ("motion", g.weights.motion),
        ] {
            if !v.is_finite() || !(0.0..=1e6).contains(&v) {
                errors.push(FieldError::new(format!("global.weights.{name}"), "must be a finite number in [0, 1e6]"));
            }
        }
        if params.methods.is_empty() {
            errors.push(FieldError::new("methods", "name at least one method"));
        }
        let dof = params.robot.dof();
        if let Some(q) = &params.initial_q {
            if q.len() != dof {
                errors.push(FieldError::new("initial_q", format!("expected {dof} joint values, got {}", q.len())));
            } else if let Some(i) = q.iter().position(|v| !v.is_finite()) {
                errors.push(FieldError::new(format!("initial_q[{i}]"), "must be a finite number"));
            }
        }
        let t = &params.thresholds;
        for (name, v) in [("elbow", t.elbow), ("shoulder", t.shoulder), ("wrist", t.wrist)] {
            if !v.is_finite() || v < 0.0 {
                errors.push(FieldError::new(format!("singularity_thresholds.{name}"), "must be a finite number ≥ 0"));
            }
        }
        let named = std::mem::take(&mut params.methods);
        params.methods = Method::ALL.into_iter().filter(|m| named.contains(m)).collect();
        let timing = params.timing.clone().and_then(|t| {
            if !params.methods.is_empty() && !params.methods.contains(&t.method) {
                let names: Vec<&str> = params.methods.iter().map(|m| m.name()).collect();
                errors.push(FieldError::new(
                    "timing_method",
                    format!(
                        "{} is not among the requested methods ({}): the timed joint path must be one of them",
                        t.method.name(),
                        names.join(", ")
                    ),
                ));
            }
            TimingSpec::new(t, &params.robot).map_err(|e| errors.extend(e)).ok()
        });
        if let Ok(path) = &path
            && params.methods.contains(&Method::Global)
            && path.point_count().saturating_mul(g.angles) > global::MAX_GRID
        {
            errors.push(FieldError::new(
                "global.angles",
                format!(
                    "{} points × {} angles exceed the {} nodes the global method searches; use fewer angles or points",
                    path.point_count(),
                    g.angles,
                    global::MAX_GRID
                ),
            ));
        }
        match path {
            Ok(path) if errors.is_empty() => Ok(Self { params, path, timing }),
            _ => Err(errors),
        }
    }

    /// The default request, validated.
    pub fn default_task() -> Self {
        Self::new(SolveParams::default_task(), &SizeLimits::default()).expect("the default task is valid")
    }

    /// The validated parameters.
    pub fn params(&self) -> &SolveParams {
        &self.params
    }
    /// The arm.
    pub fn robot(&self) -> &Robot {
        &self.params.robot
    }
    /// The validated task: the polygon or the job.
    pub fn path(&self) -> &TaskSpec {
        &self.path
    }
    /// Methods to report, in run order, without duplicates.
    pub fn methods(&self) -> &[Method] {
        &self.params.methods
    }
    /// The validated time law settings, when the task gives a feed.
    pub fn timing(&self) -> Option<&TimingSpec> {
        self.timing.as_ref()
    }
}

/// A point the arm cannot reach.
#[derive(Clone, Debug, PartialEq)]
pub struct UnreachablePoint {
    /// Path index.
    pub index: usize,
    /// The segment it lies on, to name the part of the task it comes from.
    pub segment: Option<SegmentKind>,
    /// For a job: the move it lies on and its contour's position in the cut order.
    pub job_move: Option<(MoveKind, usize)>,
    /// Desired tool position, mm.
    pub position: [f64; 3],
    /// Why.
    pub reason: String,
}

/// Why a solve produced no result.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum SolveError {
    /// The request is invalid (fields named).
    #[error("invalid request")]
    Invalid(Vec<FieldError>),
    /// Points of the path are out of reach (before any solver ran).
    #[error("{} path points are out of reach", .0.len())]
    Unreachable(Vec<UnreachablePoint>),
    /// Cancelled or out of time.
    #[error(transparent)]
    Stopped(#[from] Stopped),
}

/// A remark on the solve, for the response's `warnings`.
#[derive(Clone, Debug, PartialEq)]
pub struct Warning {
    /// What it is about.
    pub code: WarningCode,
    /// The method it concerns, if one.
    pub method: Option<Method>,
    /// The path point it concerns, if one.
    pub index: Option<usize>,
    /// For a person.
    pub message: String,
}

/// One method's answer.
#[derive(Clone, Debug, PartialEq)]
pub struct MethodResult {
    /// Which method.
    pub method: Method,
    /// Joints per point.
    pub joints: JointPath,
    /// Solver time, excluding time spent in the progress callback.
    pub elapsed: Duration,
    /// Per-point series.
    pub per_step: PerStep,
    /// Their summary.
    pub metrics: Metrics,
    /// Completed or diverged.
    pub outcome: Outcome,
    /// The null-space method's report.
    pub nullspace: Option<NullspaceReport>,
    /// Null space only: mean manipulability relative to the closed-loop result, minus 1.
    pub manipulability_gain: Option<f64>,
    /// Null space only: the closed-loop result's manipulability per point (the baseline the
    /// gain is measured against, also when closed loop itself was not requested).
    pub manipulability_baseline: Option<Vec<f64>>,
    /// The global method's report.
    pub global: Option<GlobalReport>,
}

/// Joint-space deviation of a method from the analytic solution.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Deviation {
    /// The method compared.
    pub method: Method,
    /// Largest |q − q_analytic| over points and joints (wrapped), rad.
    pub max: f64,
    /// RMS over points and joints, rad.
    pub rms: f64,
}

/// Everything a solve returns.
#[derive(Clone, Debug, PartialEq)]
pub struct SolveOutcome {
    /// The Cartesian path.
    pub path: CuttingPath,
    /// Results in run order (only requested methods).
    pub results: Vec<MethodResult>,
    /// Remarks.
    pub warnings: Vec<Warning>,
    /// Deviation from the analytic joints, when analytic ran.
    pub comparison: Vec<Deviation>,
    /// The configuration the differential methods started from.
    pub initial_q: Vec<f64>,
    /// The contours in cut order (one for a polygon).
    pub contours: Vec<ContourReport>,
    /// The time law's result, when the task gives a feed.
    pub timing: Option<TimedOutcome>,
}

/// A method's joint path timed at the feed rate.
#[derive(Clone, Debug, PartialEq)]
pub struct TimedOutcome {
    /// Whose joint path was timed.
    pub method: Method,
    /// The timing.
    pub timing: Timing,
    /// The settings it was timed with (defaults filled in).
    pub spec: TimingSpec,
    /// Cut, travel, rests and rounded corners.
    pub plan: TimingPlan,
}

impl SolveOutcome {
    /// The result of `method`, if it ran.
    pub fn result(&self, method: Method) -> Option<&MethodResult> {
        self.results.iter().find(|r| r.method == method)
    }
}

/// At most this many warnings of one code per method (then one summary line).
const WARNINGS_PER_KIND: usize = 5;
/// At most this many unreachable points are listed.
const UNREACHABLE_LISTED: usize = 50;

/// Runs a solve. `progress` sees every step of every method and may stop the solve; it should
/// be cheap (a flag to look at), as its time counts as solver time — use [`Prepared::run`] with
/// [`Control::timed`] for one that serialises or sends. `deadline` bounds the solve's time.
pub fn solve(
    spec: &SolveSpec,
    progress: &mut dyn FnMut(&StepReport) -> Flow,
    deadline: Option<Instant>,
) -> Result<SolveOutcome, SolveError> {
    Prepared::new(spec)?.run(Control::new(progress, deadline))
}

/// A solve ready to run: the path built, every point found reachable, the methods that will run
/// and the start configuration known. What a stream announces before the first step.
pub struct Prepared<'a> {
    spec: &'a SolveSpec,
    path: CuttingPath,
    geometry: Option<InverseKinematics>,
    methods: Vec<Method>,
    warnings: Vec<Warning>,
    initial_q: Vec<f64>,
    plan: Option<TimingPlan>,
}

impl<'a> Prepared<'a> {
    /// Builds the path, checks reach (before any solver runs) and finds the start configuration.
    pub fn new(spec: &'a SolveSpec) -> Result<Self, SolveError> {
        let robot = spec.robot();
        let mut warnings: Vec<Warning> = spec
            .params
            .job
            .iter()
            .flat_map(|j| &j.notes)
            .map(|(code, message)| Warning { code: *code, method: None, index: None, message: message.clone() })
            .collect();
        // The closed form, when the arm's axes fit a family.
        let geometry = InverseKinematics::new(robot).and_then(|ik| ik.unsupported().map_or(Ok(ik), Err));
        let mut methods = spec.methods().to_vec();
        if let Err(unsupported) = &geometry
            && methods.contains(&Method::Analytic)
        {
            if spec.params.methods_explicit {
                return Err(SolveError::Invalid(vec![FieldError::new(
                    "methods",
                    format!("analytic is not available for this robot: {unsupported}"),
                )]));
            }
            methods.retain(|m| *m != Method::Analytic);
            warnings.push(Warning {
                code: WarningCode::AnalyticUnavailable,
                method: Some(Method::Analytic),
                index: None,
                message: unsupported.to_string(),
            });
        }
        if let Err(unsupported) = &geometry
            && methods.contains(&Method::Global)
        {
            if spec.params.methods_explicit {
                return Err(SolveError::Invalid(vec![FieldError::new(
                    "methods",
                    format!(
                        "global is not available for this robot: {}",
                        global::unavailable(None).unwrap_or_default()
                    ),
                )]));
            }
            methods.retain(|m| *m != Method::Global);
            warnings.push(Warning {
                code: WarningCode::AnalyticUnavailable,
                method: Some(Method::Global),
                index: None,
                message: format!("global skipped: {unsupported}"),
            });
        }
        let geometry = geometry.ok();
        let mut path = spec.path().build();
        // Corner rounding changes the path the methods invert: planned before they run.
        let plan = spec.timing().map(|t| TimingPlan::new(&mut path, t));
        check_reach(geometry.as_ref(), &path)?;
        let problem = Problem { robot, geometry: geometry.as_ref(), path: &path };
        let initial_q = initial_configuration(spec.params(), &problem)?;
        Ok(Self { spec, path, geometry, methods, warnings, initial_q, plan })
    }

    /// The path the methods will invert.
    pub fn path(&self) -> &CuttingPath {
        &self.path
    }

    /// The methods that will run, in run order (the requested ones, less a closed form the arm
    /// does not have).
    pub fn methods(&self) -> &[Method] {
        &self.methods
    }

    /// Runs the methods, reporting every step to `control`.
    pub fn run(self, mut control: Control) -> Result<SolveOutcome, SolveError> {
        control.check_deadline()?;
        let Prepared { spec, path, geometry, methods, mut warnings, initial_q, plan } = self;
        let params = spec.params();
        let robot = &params.robot;
        let problem = Problem { robot, geometry: geometry.as_ref(), path: &path };
        let mut results: Vec<MethodResult> = Vec::new();
        // The closed loop runs once, also when only the null-space method asked for it (as its
        // baseline); when both are requested the one run serves both.
        let mut baseline: Option<MethodResult> = None;
        let mut record = None;
        let needs_closed_loop = methods.contains(&Method::ClosedLoop) || methods.contains(&Method::Nullspace);
        for method in Method::ALL {
            if !(methods.contains(&method) || (method == Method::ClosedLoop && needs_closed_loop)) {
                continue;
            }
            let started = Instant::now();
            let before = control.callback_time();
            let mut global_report = None;
            let (run, report) = match method {
                Method::Analytic => {
                    let g = geometry.as_ref().expect("analytic only runs for the family");
                    (analytic::run(&problem, g, params.configuration, &mut control)?, None)
                }
                Method::OpenLoop => (open_loop::run(&problem, &initial_q, &mut control)?, None),
                Method::ClosedLoop if methods.contains(&Method::Nullspace) => {
                    let (run, r) = closed_loop::run_recorded(&problem, &initial_q, &params.closed_loop, &mut control)?;
                    record = Some(r);
                    (run, None)
                }
                Method::ClosedLoop => {
                    (closed_loop::run(&problem, &initial_q, &params.closed_loop, &mut control)?, None)
                }
                Method::Nullspace => {
                    let base = baseline.as_ref().map(|b| b.per_step.manipulability.as_slice());
                    let (cl, ns) = (&params.closed_loop, &params.nullspace);
                    // The closed loop ran first on the same problem: share its trajectory.
                    let (run, report) = match (baseline.as_ref(), record.as_ref()) {
                        (Some(b), Some(r)) => {
                            nullspace::run_after(&problem, &initial_q, cl, ns, (&b.joints, r), base, &mut control)?
                        }
                        _ => nullspace::run(&problem, &initial_q, cl, ns, base, &mut control)?,
                    };
                    (run, Some(report))
                }
                Method::Global => {
                    let (run, report) =
                        global::run(&problem, &params.global, &params.closed_loop, &params.thresholds, &mut control)?;
                    if let Some(first) = report.first_infeasible
                        && methods.len() == 1
                    {
                        let pose = &path.poses[first];
                        return Err(SolveError::Unreachable(vec![UnreachablePoint {
                            index: first,
                            segment: path.segment_at(first).map(|s| s.kind),
                            job_move: move_at(&path, first),
                            position: pose.translation.into(),
                            reason: run.notes.first().map(|n| n.message.clone()).unwrap_or_default(),
                        }]));
                    }
                    if report.q6_only {
                        warnings.push(Warning {
                            code: WarningCode::GlobalQ6Only,
                            method: Some(Method::Global),
                            index: None,
                            message: "the rotation about the beam is joint 6 alone (the tool lies on the last joint's axis): it changes neither the manipulability nor any other joint, so global only keeps q6 inside its limits and its motion small. Give a tool offset (e.g. a nozzle 30 mm along x6) to make the rotation matter.".into(),
                        });
                    }
                    global_report = Some(report);
                    (run, None)
                }
            };
            let elapsed = started.elapsed().saturating_sub(control.callback_time() - before);
            // A null-space run that is the closed loop's to the bit (its objective cannot act)
            // has the closed loop's metrics: they are made of the joints and series alone.
            let known = baseline.as_ref().filter(|b| method == Method::Nullspace && same_series(&run, b));
            let result = Finisher { robot, thresholds: &params.thresholds, warnings: &mut warnings }.finish(
                method,
                run,
                report,
                known.map(|b| b.metrics),
                elapsed,
            );
            let result = MethodResult { global: global_report, ..result };
            if method == Method::ClosedLoop {
                if methods.contains(&Method::ClosedLoop) {
                    results.push(result.clone());
                }
                baseline = Some(result);
            } else {
                results.push(result);
            }
        }
        if let (Some(ns), Some(base)) = (results.iter_mut().find(|r| r.method == Method::Nullspace), baseline) {
            let (m_ns, m_cl) = (ns.metrics.manipulability.mean, base.metrics.manipulability.mean);
            ns.manipulability_gain = Some(if m_cl > 0.0 { m_ns / m_cl - 1.0 } else { 0.0 });
            if let Some(report) = ns.nullspace.as_ref().filter(|r| !r.active) {
                warnings.push(Warning {
                    code: WarningCode::NullspaceInactive,
                    method: Some(Method::Nullspace),
                    index: None,
                    message: format!(
                        "the {} objective cannot act: its gradient projected on the task null space is {:.1e} at most (|∇w| up to {:.1e}). With the tool on the z6 axis and a vertical beam the task Jacobian's 6th column is zero, the null space is q6 alone and manipulability does not depend on q6. Use objective joint_limits, or a tool offset (e.g. a nozzle 30 mm along x6) to make the redundancy real.",
                        report.objective.name(),
                        report.projected_gradient_stats.max,
                        report.gradient_norm.iter().copied().fold(0.0, f64::max),
                    ),
                });
            }
            ns.manipulability_baseline = Some(base.per_step.manipulability);
        }
        let comparison = match results.iter().find(|r| r.method == Method::Analytic) {
            Some(a) => {
                let others: Vec<&MethodResult> = results.iter().filter(|r| r.method != Method::Analytic).collect();
                let mut comparison: Vec<Deviation> = Vec::with_capacity(others.len());
                for (k, r) in others.iter().enumerate() {
                    // Joints an earlier result has to the bit (the null-space run that is the
                    // closed loop's) deviate as much.
                    let d = match others[..k].iter().position(|o| o.joints.same_bits(&r.joints)) {
                        Some(e) => Deviation { method: r.method, ..comparison[e] },
                        None => deviation(r, a),
                    };
                    comparison.push(d);
                }
                comparison
            }
            None => Vec::new(),
        };
        let timing = match (spec.timing(), plan) {
            (Some(t), Some(plan)) => {
                let Some(timed) = results.iter().find(|r| r.method == t.method()) else {
                    return Err(SolveError::Invalid(vec![FieldError::new(
                        "timing_method",
                        format!("{} did not run for this robot; time another method", t.method().name()),
                    )]));
                };
                let joints = &timed.joints;
                let timing = plan.time(&path, joints, t).map_err(|e| SolveError::Invalid(vec![e]))?;
                for w in timing.warnings() {
                    warnings.push(Warning {
                        code: WarningCode::FeedNotReached,
                        method: Some(t.method()),
                        index: None,
                        message: w.message.clone(),
                    });
                }
                Some(TimedOutcome { method: t.method(), timing, spec: t.clone(), plan })
            }
            _ => None,
        };
        let contours = spec.path().contours();
        Ok(SolveOutcome { path, results, warnings, comparison, initial_q, contours, timing })
    }
}

/// Every point of `path` the arm cannot reach (for arms with a closed form; others are found
/// out by the solvers), as [`SolveError::Unreachable`] with at most 50 listed.
fn check_reach(geometry: Option<&InverseKinematics>, path: &CuttingPath) -> Result<(), SolveError> {
    let Some(g) = geometry else { return Ok(()) };
    let mut unreachable = Vec::new();
    for (i, pose) in path.poses.iter().enumerate() {
        if let Err(e) = g.reachability(pose) {
            unreachable.push(UnreachablePoint {
                index: i,
                segment: path.segment_at(i).map(|s| s.kind),
                job_move: move_at(path, i),
                position: pose.translation.into(),
                reason: e.to_string(),
            });
        }
    }
    if unreachable.is_empty() {
        return Ok(());
    }
    unreachable.truncate(UNREACHABLE_LISTED);
    Err(SolveError::Unreachable(unreachable))
}

/// The job move point `index` lies on (none for a polygon, whose segments say more).
fn move_at(path: &CuttingPath, index: usize) -> Option<(MoveKind, usize)> {
    if !path.segments.is_empty() {
        return None;
    }
    path.moves.iter().find(|m| (m.start..m.start + m.len).contains(&index)).map(|m| (m.kind, m.contour))
}

/// The configuration at point 0 that the differential methods start from: the closed form in
/// the requested branch, else `initial_q` refined onto the first pose, else Newton from a few
/// starts.
fn initial_configuration(params: &SolveParams, problem: &Problem) -> Result<Vec<f64>, SolveError> {
    let (robot, path) = (problem.robot, problem.path);
    let (first, beam) = (&path.poses[0], &path.beams[0]);
    let unreachable = |reason: String| {
        SolveError::Unreachable(vec![UnreachablePoint {
            index: 0,
            segment: path.segment_at(0).map(|s| s.kind),
            job_move: move_at(path, 0),
            position: first.translation.into(),
            reason,
        }])
    };
    if let Some(g) = problem.geometry
        && params.initial_q.is_none()
    {
        let s = g.solve(first, params.configuration).map_err(|e| unreachable(e.to_string()))?;
        return Ok(s.q.to_vec());
    }
    let mut starts: Vec<Vec<f64>> = Vec::new();
    if let Some(q) = &params.initial_q {
        starts.push(q.clone());
    }
    starts.push(robot.joint_limits().iter().map(|l| l.mid()).collect());
    starts.push(vec![0.0; robot.dof()]);
    for k in 1..=6 {
        starts.push((0..robot.dof()).map(|j| wrap_to_pi(0.7 * k as f64 + 1.3 * j as f64)).collect());
    }
    for start in starts {
        let (q, ok) = closed_loop::solve_pose(robot, first, beam, &start, 1e-12, 200);
        if ok {
            return Ok(q);
        }
    }
    Err(unreachable(
        "no closed form for this robot and Newton's method found no configuration reaching it; give initial_q near a solution".into(),
    ))
}

/// Turns a method's run into its result, adding the warnings it calls for.
struct Finisher<'a> {
    robot: &'a Robot,
    thresholds: &'a SingularityThresholds,
    warnings: &'a mut Vec<Warning>,
}

impl Finisher<'_> {
    fn warn(&mut self, code: WarningCode, method: Method, index: Option<usize>, message: String) {
        self.warnings.push(Warning { code, method: Some(method), index, message });
    }

    /// `metrics`: the run's metrics when they are known already (else they are made here).
    fn finish(
        mut self,
        method: Method,
        run: Run,
        nullspace: Option<NullspaceReport>,
        metrics: Option<Metrics>,
        elapsed: Duration,
    ) -> MethodResult {
        // Joint limits: the differential methods do not enforce them (nor does the seed); say
        // where a trajectory first leaves them, per joint.
        for (j, l) in self.robot.joint_limits().iter().enumerate() {
            if let Some(i) = run.joints.iter().position(|q| !l.contains(q[j])) {
                let q = run.joints.point(i)[j];
                let message = format!(
                    "joint {} leaves its limits [{:.4}, {:.4}] at point {i} (q = {q:.4} rad)",
                    j + 1,
                    l.lower,
                    l.upper
                );
                self.warn(WarningCode::JointLimit, method, Some(i), message);
            }
        }
        let mut counts: std::collections::BTreeMap<WarningCode, usize> = Default::default();
        for note in &run.notes {
            let c = counts.entry(note.code).or_default();
            *c += 1;
            if *c <= WARNINGS_PER_KIND {
                self.warn(note.code, method, Some(note.index), note.message.clone());
            }
        }
        for (code, c) in counts {
            if c > WARNINGS_PER_KIND {
                self.warn(code, method, None, format!("{} more points with this warning", c - WARNINGS_PER_KIND));
            }
        }
        if let Outcome::Diverged { index } = run.outcome {
            let message = format!("the method stopped at point {index}; results cover points 0..{index}");
            self.warn(WarningCode::Diverged, method, Some(index), message);
        }
        if let Some(s) = &run.per_step.singularity {
            let t = self.thresholds;
            for (name, series, threshold) in
                [("elbow", &s.elbow, t.elbow), ("shoulder", &s.shoulder, t.shoulder), ("wrist", &s.wrist, t.wrist)]
            {
                if let Some((i, v)) = first_minimum(series)
                    && v < threshold
                {
                    let message = format!(
                        "near the {name} singularity: measure {v:.3e} below the threshold {threshold} (minimum at point {i})"
                    );
                    self.warn(WarningCode::Singularity, method, Some(i), message);
                }
            }
        }
        let metrics = metrics.unwrap_or_else(|| Metrics::of(&run.per_step, &run.joints));
        MethodResult {
            method,
            joints: run.joints,
            elapsed,
            per_step: run.per_step,
            metrics,
            outcome: run.outcome,
            nullspace,
            manipulability_gain: None,
            manipulability_baseline: None,
            global: None,
        }
    }
}

/// The first smallest value of `series` by [`f64::total_cmp`] and its index (what `min_by` with
/// it gives), comparing each value's total-order key with the smallest one's.
fn first_minimum(series: &[f64]) -> Option<(usize, f64)> {
    let (&first, rest) = series.split_first()?;
    let (mut at, mut smallest) = (0, total_order_key(first));
    for (i, &v) in rest.iter().enumerate() {
        let k = total_order_key(v);
        if k < smallest {
            (at, smallest) = (i + 1, k);
        }
    }
    Some((at, series[at]))
}

/// Whether `run` has `result`'s joints and per-point series to the bit, hence its metrics.
fn same_series(run: &Run, result: &MethodResult) -> bool {
    let bits = crate::solvers::same_bits;
    let (a, b) = (&run.per_step, &result.per_step);
    run.joints.same_bits(&result.joints)
        && bits(&a.position_error, &b.position_error)
        && bits(&a.orientation_error, &b.orientation_error)
        && bits(&a.manipulability, &b.manipulability)
        && match (&a.singularity, &b.singularity) {
            (Some(x), Some(y)) => {
                bits(&x.elbow, &y.elbow) && bits(&x.shoulder, &y.shoulder) && bits(&x.wrist, &y.wrist)
            }
            (None, None) => true,
            _ => false,
        }
}

fn deviation(r: &MethodResult, analytic: &MethodResult) -> Deviation {
    let (mut max, mut sq, mut count) = (0.0f64, 0.0, 0usize);
    // Point-major values of the same arm, so the points the two have in common are the values
    // they have in common.
    for (x, y) in r.joints.values().iter().zip(analytic.joints.values()) {
        let d = wrap_to_pi(x - y).abs();
        // A comparison rather than f64::max: the same result for d ≥ 0 or NaN (skipped by both).
        if d > max {
            max = d;
        }
        sq += d * d;
        count += 1;
    }
    Deviation { method: r.method, max, rms: if count > 0 { (sq / count as f64).sqrt() } else { 0.0 } }
}

#[cfg(test)]
mod tests {
    use rand::{Rng, SeedableRng};

    use super::*;

    /// [`first_minimum`] is `min_by` with `total_cmp` over the enumerated values: ties (the
    /// first wins), −0.0 and 0.0, NaN of either sign, the infinities.
    #[test]
    fn first_minimum_is_min_by_total_cmp() {
        let values =
            [0.0, -0.0, 1.0, -1.0, 2.5, f64::NAN, -f64::NAN, f64::INFINITY, f64::NEG_INFINITY, 1e-300, -1e-300];
        let mut rng = rand::rngs::StdRng::seed_from_u64(3);
        for len in 0..40 {
            for _ in 0..50 {
                let series: Vec<f64> = (0..len).map(|_| values[rng.gen_range(0..values.len())]).collect();
                let want = series.iter().enumerate().min_by(|a, b| a.1.total_cmp(b.1)).map(|(i, v)| (i, v.to_bits()));
                assert_eq!(first_minimum(&series).map(|(i, v)| (i, v.to_bits())), want, "{series:?}");
            }
        }
    }
}
