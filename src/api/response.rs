//! The wire form of a solve's answer, converted once from the domain's [`SolveOutcome`].
//!
//! Every number comes from the domain, which never produces NaN or infinity (a diverging
//! method stops before the first non-finite value); `null` appears only where the schema says
//! a value may be absent.

use std::cell::RefCell;
use std::sync::Arc;

use serde::{Serialize, Serializer};
use serde_json::value::RawValue;
use utoipa::ToSchema;

use super::request::{ConfigurationRequest, MethodName, ObjectiveName};
use super::wire::wire_enum;
use crate::path::{ContourKind, ContourReport, CuttingPath, MoveKind, SegmentKind};
use crate::solve::{Deviation, MethodResult, SolveOutcome, TimedOutcome, Warning};
use crate::solvers::metrics::{SingularitySeries, SingularitySummary};
use crate::solvers::{JointPath, Method, Outcome, Stats, same_bits};
use crate::warning::WarningCode;

/// The answer to a solve.
#[derive(Clone, Debug, Serialize, ToSchema)]
pub struct SolveResponse {
    /// Number of path points.
    #[schema(example = 300)]
    pub points: usize,
    /// The Cartesian path the methods invert.
    pub trajectory: Trajectory,
    /// Remarks: singularities approached, an inactive null-space objective, a method that
    /// diverged, a skipped closed form, ...
    pub warnings: Vec<WarningEntry>,
    /// One result per requested method, keyed by method name, in run order.
    pub results: Results,
    /// Joint-space deviation of each other method from the analytic solution (when analytic
    /// ran), keyed by method name.
    pub comparison: Comparison,
    /// The configuration at point 0 the differential methods started from, rad.
    pub initial_q: Vec<f64>,
    /// The contours in cut order (a segment's `contour` indexes this list); a polygon is one
    /// outer contour.
    pub contours: Vec<ContourEntry>,
    /// Cutting at a feed rate: the `timing_method`'s joint path timed by the time law (only
    /// when the task gives `feed`).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub timing: Option<TimingEntry>,
}

/// One contour of the task, in cut order.
#[derive(Clone, Debug, Serialize, ToSchema)]
pub struct ContourEntry {
    /// Its index among the task's contours as given (`task.contours`, or the drawing's
    /// contours in file order; 0 for a polygon): what `task.order` lists.
    pub input: usize,
    /// A part's outer contour or a hole in one (by containment: inside an odd number of
    /// contours is a hole).
    pub kind: ContourKindName,
    /// Where it came from: `contours[3]`, a DXF entity's type and handle (`CIRCLE 2F`), an SVG
    /// element (`circle "hole-1"`), `polygon`.
    #[schema(example = "CIRCLE 2F")]
    pub source: String,
    /// How many contours enclose it.
    pub depth: usize,
    /// The `input` index of the innermost contour enclosing it; absent for a contour inside
    /// none.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub parent: Option<usize>,
    /// Length of the drawn contour, mm.
    pub length: f64,
    /// Area it encloses, mm².
    pub area: f64,
    /// The beam path's offset from the drawn contour, mm, positive outward: kerf/2 for an
    /// outer contour, −kerf/2 for a hole.
    pub offset: f64,
    /// Length of the beam path along the contour, mm.
    pub beam_length: f64,
    /// Where the cut starts and ends on the beam path, sheet coordinates, mm.
    #[schema(value_type = super::schema::Vertex)]
    pub start: [f64; 2],
    /// Where the beam pierces, sheet coordinates, mm.
    #[schema(value_type = super::schema::Vertex)]
    pub pierce: [f64; 2],
    /// The drawn contour (before the kerf offset): `[x, y, bulge]` per vertex in sheet
    /// coordinates, mm, as given or as imported from the drawing.
    #[schema(value_type = Vec<super::schema::BulgeVertex>)]
    pub vertices: Vec<[f64; 3]>,
}

wire_enum! {
    /// Outer contour or hole.
    pub enum ContourKindName <=> ContourKind {
        /// A part's outer contour: cut counter-clockwise, after every contour inside it.
        Outer = "outer",
        /// A hole: cut clockwise, before the part's outer contour.
        Hole = "hole",
    }
}

impl From<&ContourReport> for ContourEntry {
    fn from(r: &ContourReport) -> Self {
        Self {
            input: r.input,
            kind: r.kind.into(),
            source: r.source.clone(),
            depth: r.depth,
            parent: r.parent,
            length: r.length,
            area: r.area,
            offset: r.offset,
            beam_length: r.beam_length,
            start: r.start,
            pierce: r.pierce,
            vertices: r.vertices.iter().map(|v| [v.x, v.y, v.bulge]).collect(),
        }
    }
}

/// A joint path timed at the feed rate: time-optimal under the feed and travel caps, the tool
/// acceleration and every joint's velocity and acceleration limit, at rest at the start, the
/// end, sharp corners and pierces. Per-sample arrays have one entry per path point.
#[derive(Clone, Debug, Serialize, ToSchema)]
pub struct TimingEntry {
    /// Whose joint path was timed.
    pub method: MethodName,
    /// Total time, s (dwells included).
    pub duration: f64,
    /// Time at which each point is reached, s, from 0, non-decreasing (points at the same place
    /// share a time; a dwell follows its point).
    pub time: Vec<f64>,
    /// Tool speed along the path at each point, mm/s.
    pub speed: Vec<f64>,
    /// Joint velocities per point, rad/s.
    #[schema(value_type = Vec<Vec<f64>>)]
    pub joint_velocity: Rows,
    /// Joint accelerations just after each point (just before, at the last), rad/s².
    #[schema(value_type = Vec<Vec<f64>>)]
    pub joint_acceleration: Rows,
    /// What limits the speed at each point: `feed`, `travel_speed`, `tool_acceleration`,
    /// `joint_velocity[i]`, `joint_acceleration[i]` (joint i from 0), `corner` (a sharp corner,
    /// at rest), `rest` (start, end, pierce, or a joint motion with the tool standing).
    #[schema(example = json!(["rest", "tool_acceleration", "feed", "joint_acceleration[1]", "corner"]))]
    pub binding: Vec<String>,
    /// The laser from each point until the next.
    pub laser: LaserEntry,
    /// Waits at rest after a point (pierces).
    pub dwells: Vec<DwellEntry>,
    /// Corners rounded within `task.corner_tolerance` (the path's positions are the rounded
    /// ones).
    pub fillets: Vec<FilletEntry>,
    /// The settings the path was timed with, defaults filled in.
    pub settings: TimingSettingsEntry,
    /// The time law's own run time, µs.
    pub elapsed_us: f64,
}

/// Laser state per point.
#[derive(Clone, Debug, Serialize, ToSchema)]
pub struct LaserEntry {
    /// Whether the laser is on from each point until the next.
    pub on: Vec<bool>,
    /// Power from each point until the next, fraction of full power: speed/feed floored at
    /// `min_power` while cutting, 1 during a pierce dwell, 0 when off.
    pub power: Vec<f64>,
}

/// A wait at rest.
#[derive(Clone, Copy, Debug, Serialize, ToSchema)]
pub struct DwellEntry {
    /// The point after which the tool waits (its time is the arrival).
    pub index: usize,
    /// How long, s.
    pub duration: f64,
}

/// A rounded corner.
#[derive(Clone, Copy, Debug, Serialize, ToSchema)]
pub struct FilletEntry {
    /// The first point at the vertex.
    pub index: usize,
    /// Distance from the vertex to where the arc meets each edge, mm.
    pub tangent_length: f64,
    /// Radius of the arc the laser cuts, mm.
    pub radius: f64,
    /// How far inside the vertex the cut passes, mm.
    pub deviation: f64,
}

/// The time law's settings as used.
#[derive(Clone, Debug, Serialize, ToSchema)]
pub struct TimingSettingsEntry {
    /// mm/s.
    pub feed: f64,
    /// mm/s.
    pub travel_speed: f64,
    /// mm/s².
    pub tool_acceleration: f64,
    /// mm.
    pub corner_tolerance: f64,
    /// Fraction of full power.
    pub min_power: f64,
    /// Joint velocity limits, rad/s.
    pub velocity_limits: Vec<f64>,
    /// Joint acceleration limits, rad/s².
    pub acceleration_limits: Vec<f64>,
    /// True when the arm has no velocity limits and π rad/s per joint was used.
    pub velocity_limits_default: bool,
    /// True when the arm has no acceleration limits and each joint's velocity limit over
    /// 0.25 s was used.
    pub acceleration_limits_default: bool,
}

/// Rows of a flat sample-major series.
#[derive(Clone, Debug, PartialEq)]
pub struct Rows {
    /// Values per row.
    pub width: usize,
    /// Sample-major values.
    pub values: Vec<f64>,
}

impl Serialize for Rows {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        s.collect_seq(self.values.chunks(self.width.max(1)))
    }
}

impl From<&TimedOutcome> for TimingEntry {
    fn from(t: &TimedOutcome) -> Self {
        let (timing, spec) = (&t.timing, &t.spec);
        let dof = timing.dof();
        let cut = spec.cut();
        Self {
            method: t.method.into(),
            duration: timing.duration(),
            time: timing.time().to_vec(),
            speed: timing.speed().to_vec(),
            joint_velocity: Rows { width: dof, values: timing.joint_velocities().to_vec() },
            joint_acceleration: Rows { width: dof, values: timing.joint_accelerations().to_vec() },
            binding: timing.binding().iter().map(ToString::to_string).collect(),
            laser: LaserEntry { on: timing.laser_on().to_vec(), power: timing.power().to_vec() },
            dwells: timing.dwells().iter().map(|d| DwellEntry { index: d.index, duration: d.duration }).collect(),
            fillets: t
                .plan
                .fillets()
                .iter()
                .map(|f| FilletEntry {
                    index: f.corner.first,
                    tangent_length: f.tangent_length,
                    radius: f.radius,
                    deviation: f.deviation,
                })
                .collect(),
            settings: TimingSettingsEntry {
                feed: cut.feed(),
                travel_speed: cut.travel_speed(),
                tool_acceleration: cut.tool_acceleration(),
                corner_tolerance: spec.params().corner_tolerance,
                min_power: cut.min_power(),
                velocity_limits: spec.limits().velocity().to_vec(),
                acceleration_limits: spec.limits().acceleration().to_vec(),
                velocity_limits_default: spec.velocity_default(),
                acceleration_limits_default: spec.acceleration_default(),
            },
            elapsed_us: timing.elapsed().as_secs_f64() * 1e6,
        }
    }
}

/// The desired tool path: a time stamp and a position per point.
#[derive(Clone, Debug, Serialize, ToSchema)]
pub struct Trajectory {
    /// Time stamps i·dt, s.
    pub time: Vec<f64>,
    /// Desired tool positions [x, y, z], mm (the beam points straight down throughout for a
    /// polygon, along the sheet's −z for a job).
    #[schema(value_type = Vec<super::schema::Vector3>)]
    pub positions: Vec<[f64; 3]>,
    /// The segments in order. A polygon: descent, one side per edge, ascent, a corner
    /// appearing twice (last point of one segment, first of the next) as in the seed's `ctraj`
    /// concatenation. A job: per contour approach, pierce, lead_in, cut, lead_out, retract,
    /// then travel to the next, covering every point once.
    pub segments: Vec<SegmentEntry>,
}

/// A run of consecutive points of one segment.
#[derive(Clone, Debug, Serialize, ToSchema)]
pub struct SegmentEntry {
    /// `descent`, `side` or `ascent` for a polygon; `approach`, `pierce`, `lead_in`, `cut`,
    /// `lead_out`, `retract` or `travel` for a job.
    pub kind: SegmentKindName,
    /// For a side: the polygon edge, from vertex `side` to vertex `side + 1`.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub side: Option<usize>,
    /// The contour it belongs to: an index into the response's `contours` (cut order; 0 for
    /// a polygon). A travel belongs to the contour it goes to.
    pub contour: usize,
    /// Index of the segment's first point.
    pub start: usize,
    /// Number of its points.
    pub len: usize,
}

wire_enum! {
    /// Which part of the path a segment is.
    pub enum SegmentKindName <= MoveKind {
        wire_only {
            /// From the approach height down to the first vertex.
            Descent = "descent",
            /// A polygon edge.
            Side = "side",
            /// From the first vertex back up.
            Ascent = "ascent",
        }
        /// A job: down from the approach height to the pierce point.
        Approach = "approach",
        /// A job: held at the pierce point (`pierce_dwell`).
        Pierce = "pierce",
        /// A job: from the pierce point onto the contour.
        LeadIn = "lead_in",
        /// A job: along the contour's beam path.
        Cut = "cut",
        /// A job: off the contour into the scrap.
        LeadOut = "lead_out",
        /// A job: up to the approach height.
        Retract = "retract",
        /// A job: above the sheet to over the next pierce point.
        Travel = "travel",
    }
}

/// A remark on the solve.
#[derive(Clone, Debug, Serialize, ToSchema)]
pub struct WarningEntry {
    /// What it is about (machine-readable).
    pub code: WarningCodeName,
    /// For a person.
    pub message: String,
    /// The method it concerns, if one.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub method: Option<MethodName>,
    /// The path point it concerns, if one.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub index: Option<usize>,
}

wire_enum! {
    /// What a warning is about.
    pub enum WarningCodeName <=> WarningCode {
        /// The closed form does not apply to this robot; the analytic method was skipped.
        AnalyticUnavailable = "analytic_unavailable",
        /// The null-space objective cannot act: its projected gradient vanishes along the path.
        NullspaceInactive = "nullspace_inactive",
        /// The trajectory leaves a joint's limits (first point per joint).
        JointLimit = "joint_limit",
        /// A singularity measure fell below its threshold (minimum per measure).
        Singularity = "singularity",
        /// The method stopped early; its trajectory ends before the path does.
        Diverged = "diverged",
        /// A joint step larger than expected between consecutive points (a branch flip or a pass
        /// near a singularity).
        JointJump = "joint_jump",
        /// The closed form is not unique at a point; a representative was taken.
        Degenerate = "degenerate",
        /// A point the closed form cannot reach.
        Unreachable = "unreachable",
        /// Damped least squares in use near a singularity.
        Damped = "damped",
        /// J Jᵀ singular in the open loop; a damped inverse was used.
        Singular = "singular",
        /// The Newton refinement did not reach its tolerance.
        NotConverged = "not_converged",
        /// Entities of the drawing skipped by design (text, dimensions, hatches, images).
        SkippedEntities = "skipped_entities",
        /// The drawing names no unit; it was read in millimetres.
        UnitsAssumed = "units_assumed",
        /// The timed cut reaches the feed nowhere because of a joint's velocity or
        /// acceleration limit (the message names the joint).
        FeedNotReached = "feed_not_reached",
        /// The global method found no path inside the limits; the first infeasible point is named.
        GlobalInfeasible = "global_infeasible",
        /// The rotation about the beam is joint 6 alone: the global method only keeps q6 in its
        /// limits (no manipulability to gain).
        GlobalQ6Only = "global_q6_only",
    }
}

/// Results keyed by method name; only the requested methods appear.
#[derive(Clone, Debug, Default, Serialize, ToSchema)]
pub struct Results {
    /// Closed form at every point.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub analytic: Option<MethodResultEntry>,
    /// Open-loop differential inversion.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub open_loop: Option<MethodResultEntry>,
    /// Closed-loop inverse kinematics.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub closed_loop: Option<MethodResultEntry>,
    /// Closed loop with null-space optimisation (adds `nullspace`).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub nullspace: Option<MethodResultEntry>,
    /// The rotation about the beam optimised over the whole path (adds `global`).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub global: Option<MethodResultEntry>,
}

/// Joint values per point, serialised as nested arrays straight from the flat domain storage
/// (one allocation per method instead of one per point). Shared between results whose joints
/// are the same to the bit (see [`Series`]).
#[derive(Clone, Debug, PartialEq)]
pub struct JointRows(pub Arc<JointPath>);

impl Serialize for JointRows {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        let values = self.0.len() * self.0.dof();
        written_once(Arc::as_ptr(&self.0).cast(), Arc::strong_count(&self.0) > 1, values, &PointRows(&self.0), s)
    }
}

struct PointRows<'a>(&'a JointPath);

impl Serialize for PointRows<'_> {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        s.collect_seq(self.0.iter())
    }
}

/// One value per point. Results repeat one another's series bit for bit — the null-space method
/// on a task where its objective cannot act follows the closed loop's trajectory, so its joints
/// and every per-point series are the closed loop's, and its `manipulability_baseline` is the
/// closed loop's `manipulability` — and then share one series: [`SolveResponse::write_json`]
/// writes its JSON once and copies the bytes where it appears again.
#[derive(Clone, Debug, PartialEq)]
pub struct Series(pub Arc<Vec<f64>>);

impl From<Vec<f64>> for Series {
    fn from(v: Vec<f64>) -> Self {
        Self(Arc::new(v))
    }
}

impl std::ops::Deref for Series {
    type Target = [f64];
    fn deref(&self) -> &[f64] {
        &self.0
    }
}

impl Serialize for Series {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        written_once(Arc::as_ptr(&self.0).cast(), Arc::strong_count(&self.0) > 1, self.0.len(), &*self.0, s)
    }
}

/// Takes `other`'s series for `mine` when the two are the same to the bit (`==` would also
/// match 0.0 with −0.0, which JSON writes differently).
fn share(mine: &mut Series, other: &Series) {
    if !Arc::ptr_eq(&mine.0, &other.0) && same_bits(mine, other) {
        *mine = other.clone();
    }
}

/// The JSON of the shared values written so far, by address.
type Written = Vec<(usize, Box<RawValue>)>;

thread_local! {
    /// While [`SolveResponse::write_json`] writes compact JSON on this thread: what it wrote of
    /// the shared values.
    static WRITTEN: RefCell<Option<Written>> = const { RefCell::new(None) };
}

/// Room for the JSON of one number and its separator: 17 significant digits, a sign, a point,
/// an exponent and a comma.
const NUMBER_BYTES: usize = 26;

/// Serialises `value`, a list of `numbers` numbers; when it is `shared` and compact JSON is
/// being written by [`SolveResponse::write_json`], its JSON is made once per address `key`
/// (in a buffer sized for the numbers) and copied after.
fn written_once<T: Serialize + ?Sized, S: Serializer>(
    key: *const (),
    shared: bool,
    numbers: usize,
    value: &T,
    s: S,
) -> Result<S::Ok, S::Error> {
    if shared {
        let key = key as usize;
        let found = WRITTEN.with_borrow_mut(|written| {
            let written = written.as_mut()?;
            if let Some(i) = written.iter().position(|(k, _)| *k == key) {
                return Some(i);
            }
            let mut json = Vec::with_capacity(numbers * NUMBER_BYTES + 64);
            serde_json::to_writer(&mut json, value).ok()?;
            let json = String::from_utf8(json).ok()?;
            // SAFETY: `json` is serde_json's own compact output for one value, which is what
            // the function asks for (no whitespace around it); debug builds check it again.
            // `to_raw_value` would check in release builds too, by parsing the ~10 kB of every
            // series again (as much as writing it).
            written.push((key, unsafe { RawValue::from_string_unchecked(json) }));
            Some(written.len() - 1)
        });
        if let Some(i) = found {
            // Writing raw JSON does not come back here, so the borrow is the only one.
            return WRITTEN.with_borrow(|w| w.as_ref().expect("inside write_json")[i].1.serialize(s));
        }
    }
    value.serialize(s)
}

/// One method's answer.
#[derive(Clone, Debug, Serialize, ToSchema)]
pub struct MethodResultEntry {
    /// Joint values per point, rad: `points` rows of one value per joint.
    #[schema(value_type = Vec<Vec<f64>>)]
    pub joints: JointRows,
    /// Solver time, µs: the method alone (not the path, the reach check or the statistics; over
    /// the WebSocket, not the time spent streaming its steps).
    #[schema(example = 180.5)]
    pub elapsed_us: f64,
    /// Summary of the per-point series.
    pub metrics: MetricsEntry,
    /// Per-point series.
    pub per_step: PerStepEntry,
    /// `completed`, or `diverged` (the joints stop before `diverged_at`).
    pub outcome: OutcomeName,
    /// First point the method could not compute, when it diverged.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub diverged_at: Option<usize>,
    /// The null-space method's report (null-space result only).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub nullspace: Option<NullspaceEntry>,
    /// The global method's report (global result only).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub global: Option<GlobalEntry>,
}

/// What the global method adds: its choice per point, its optimum and the map it searched.
#[derive(Clone, Debug, Serialize, ToSchema)]
pub struct GlobalEntry {
    /// The rotation about the beam per point, rad, unwrapped (continuous along the path; the
    /// pose turned by it about its own z axis is what the joints reach). As many as `joints`.
    pub angle: Vec<f64>,
    /// The closed-form branch per point.
    pub branch: Vec<ConfigurationRequest>,
    /// The dynamic programme's optimum: node costs plus edge costs along the chosen path (0 if
    /// the path is infeasible).
    pub total_cost: f64,
    /// Feasible (angle, branch) pairs — inside the limits, clear of the singularity thresholds
    /// — over all of them (points × angles × 8 branches).
    pub feasible_fraction: f64,
    /// The first point no feasible path reaches, when the path is infeasible (the joints then
    /// cover the points before it).
    pub first_infeasible: Option<usize>,
    /// True when the rotation about the beam is joint 6 alone (the tool on the last axis).
    pub q6_only: bool,
    /// Whether the smoothed angle profile was kept (false: the grid's own profile).
    pub smoothed: bool,
    /// The map searched, for the viewer.
    pub map: GlobalMapEntry,
}

/// The cheapest node cost per point and angle.
#[derive(Clone, Debug, Serialize, ToSchema)]
pub struct GlobalMapEntry {
    /// The sampled rotations about the beam, rad, in [0, 2π).
    pub angles: Vec<f64>,
    /// Per point, per angle: the cheapest feasible node's cost over the branches; null where
    /// none is feasible.
    #[schema(value_type = Vec<Vec<Option<f64>>>)]
    pub cost: Vec<Vec<Option<f64>>>,
}

/// How a method's run ended.
#[derive(Clone, Copy, Debug, Serialize, ToSchema)]
#[serde(rename_all = "snake_case")]
pub enum OutcomeName {
    /// Every point solved.
    Completed,
    /// A non-finite value appeared; the trajectory stops before it.
    Diverged,
}

/// min, max, mean and root-mean-square of a series.
#[derive(Clone, Copy, Debug, Serialize, ToSchema)]
pub struct StatsEntry {
    /// Smallest value.
    pub min: f64,
    /// Largest value.
    pub max: f64,
    /// Mean.
    pub mean: f64,
    /// Root mean square.
    pub rms: f64,
}

impl From<Stats> for StatsEntry {
    fn from(s: Stats) -> Self {
        Self { min: s.min, max: s.max, mean: s.mean, rms: s.rms }
    }
}

/// A method's summary.
#[derive(Clone, Copy, Debug, Serialize, ToSchema)]
pub struct MetricsEntry {
    /// Tool-point position error |p_desired − p_reached|, mm.
    pub position_error: StatsEntry,
    /// Angle between the achieved and the desired beam axis, rad.
    pub orientation_error: StatsEntry,
    /// Task manipulability sqrt(det(J_t J_tᵀ)) of the 5-row task Jacobian.
    pub manipulability: StatsEntry,
    /// Largest joint change between consecutive points, rad.
    pub max_joint_step: f64,
    /// Singularity measures (0 = singular); null for arms outside the closed-form family.
    pub singularity: Option<SingularityStats>,
}

/// Summary of the three singularity measures.
#[derive(Clone, Copy, Debug, Serialize, ToSchema)]
pub struct SingularityStats {
    /// |cos θ3|.
    pub elbow: StatsEntry,
    /// Wrist-centre distance from the base axis, mm.
    pub shoulder: StatsEntry,
    /// |sin θ5|.
    pub wrist: StatsEntry,
}

impl From<SingularitySummary> for SingularityStats {
    fn from(s: SingularitySummary) -> Self {
        Self { elbow: s.elbow.into(), shoulder: s.shoulder.into(), wrist: s.wrist.into() }
    }
}

/// A method's per-point series, one value per point.
#[derive(Clone, Debug, Serialize, ToSchema)]
pub struct PerStepEntry {
    /// mm.
    #[schema(value_type = Vec<f64>)]
    pub position_error: Series,
    /// rad.
    #[schema(value_type = Vec<f64>)]
    pub orientation_error: Series,
    /// Task manipulability.
    #[schema(value_type = Vec<f64>)]
    pub manipulability: Series,
    /// Singularity measures per point; null for arms outside the closed-form family.
    pub singularity: Option<SingularitySeriesEntry>,
    /// |(I − J⁺J)∇w| per point (null-space result only).
    #[serde(skip_serializing_if = "Option::is_none")]
    #[schema(value_type = Option<Vec<f64>>)]
    pub projected_gradient_norm: Option<Series>,
    /// The closed-loop manipulability per point, the baseline of `manipulability_gain`
    /// (null-space result only; present even when closed_loop was not requested).
    #[serde(skip_serializing_if = "Option::is_none")]
    #[schema(value_type = Option<Vec<f64>>)]
    pub manipulability_baseline: Option<Series>,
}

/// Singularity measures per point.
#[derive(Clone, Debug, Serialize, ToSchema)]
pub struct SingularitySeriesEntry {
    /// |cos θ3|.
    #[schema(value_type = Vec<f64>)]
    pub elbow: Series,
    /// Wrist-centre distance from the base axis, mm.
    #[schema(value_type = Vec<f64>)]
    pub shoulder: Series,
    /// |sin θ5|.
    #[schema(value_type = Vec<f64>)]
    pub wrist: Series,
}

impl From<SingularitySeries> for SingularitySeriesEntry {
    fn from(s: SingularitySeries) -> Self {
        Self { elbow: s.elbow.into(), shoulder: s.shoulder.into(), wrist: s.wrist.into() }
    }
}

/// What the null-space method adds.
#[derive(Clone, Copy, Debug, Serialize, ToSchema)]
pub struct NullspaceEntry {
    /// The objective.
    pub objective: ObjectiveName,
    /// False when the objective cannot act: its gradient projected on the task null space
    /// vanishes along the whole path (the default arm with a vertical beam: the null space is
    /// q6 alone and manipulability does not depend on q6).
    pub active: bool,
    /// The gain used.
    pub k0: f64,
    /// Statistics of |(I − J⁺J)∇w| over the path.
    pub projected_gradient_norm: StatsEntry,
    /// Largest |∇w| over the path (the scale the projected norm is judged against).
    pub gradient_norm_max: f64,
    /// Mean task manipulability relative to the closed-loop result on the same request, minus
    /// 1 (0.35 = 35 % more); null if no closed-loop baseline exists.
    #[schema(example = 0.35)]
    pub manipulability_gain: Option<f64>,
}

/// Deviation of each method from the analytic joints, keyed by method name.
#[derive(Clone, Debug, Default, Serialize, ToSchema)]
pub struct Comparison {
    /// Open loop vs analytic.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub open_loop: Option<DeviationEntry>,
    /// Closed loop vs analytic.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub closed_loop: Option<DeviationEntry>,
    /// Null space vs analytic.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub nullspace: Option<DeviationEntry>,
    /// Global vs analytic.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub global: Option<DeviationEntry>,
}

/// Joint-space deviation from the analytic solution (angles wrapped).
#[derive(Clone, Copy, Debug, Serialize, ToSchema)]
pub struct DeviationEntry {
    /// Largest |q − q_analytic| over points and joints, rad.
    pub max: f64,
    /// RMS over points and joints, rad.
    pub rms: f64,
}

impl From<&Deviation> for DeviationEntry {
    fn from(d: &Deviation) -> Self {
        Self { max: d.max, rms: d.rms }
    }
}

impl From<&Warning> for WarningEntry {
    fn from(w: &Warning) -> Self {
        Self { code: w.code.into(), message: w.message.clone(), method: w.method.map(MethodName::from), index: w.index }
    }
}

impl Trajectory {
    /// The wire form of a built path: a polygon's segments, or a job's moves.
    pub fn from_path(path: &CuttingPath) -> Self {
        let segments = if path.segments.is_empty() {
            path.moves
                .iter()
                .map(|m| SegmentEntry {
                    kind: m.kind.into(),
                    side: None,
                    contour: m.contour,
                    start: m.start,
                    len: m.len,
                })
                .collect()
        } else {
            path.segments
                .iter()
                .map(|s| {
                    let (kind, side) = match s.kind {
                        SegmentKind::Descent => (SegmentKindName::Descent, None),
                        SegmentKind::Side(i) => (SegmentKindName::Side, Some(i)),
                        SegmentKind::Ascent => (SegmentKindName::Ascent, None),
                    };
                    SegmentEntry { kind, side, contour: 0, start: s.start, len: s.len }
                })
                .collect()
        };
        Self { time: path.time.clone(), positions: path.poses.iter().map(|p| p.translation.into()).collect(), segments }
    }
}

impl MethodResultEntry {
    /// Takes `earlier`'s joints and series for those of its own that are the same to the bit.
    fn share_with(&mut self, earlier: &MethodResultEntry) {
        let (a, b) = (&self.joints.0, &earlier.joints.0);
        if !Arc::ptr_eq(a, b) && a.same_bits(b) {
            self.joints = earlier.joints.clone();
        }
        let (mine, theirs) = (&mut self.per_step, &earlier.per_step);
        share(&mut mine.position_error, &theirs.position_error);
        share(&mut mine.orientation_error, &theirs.orientation_error);
        share(&mut mine.manipulability, &theirs.manipulability);
        if let Some(b) = mine.manipulability_baseline.as_mut() {
            share(b, &theirs.manipulability);
        }
        if let (Some(a), Some(b)) = (mine.singularity.as_mut(), theirs.singularity.as_ref()) {
            share(&mut a.elbow, &b.elbow);
            share(&mut a.shoulder, &b.shoulder);
            share(&mut a.wrist, &b.wrist);
        }
    }

    fn from_result(r: MethodResult) -> Self {
        let (outcome, diverged_at) = match r.outcome {
            Outcome::Completed => (OutcomeName::Completed, None),
            Outcome::Diverged { index } => (OutcomeName::Diverged, Some(index)),
        };
        let m = r.metrics;
        let nullspace = r.nullspace.as_ref().map(|n| NullspaceEntry {
            objective: n.objective.into(),
            active: n.active,
            k0: n.k0,
            projected_gradient_norm: n.projected_gradient_stats.into(),
            gradient_norm_max: n.gradient_norm.iter().copied().fold(0.0, f64::max),
            manipulability_gain: r.manipulability_gain,
        });
        let global = r.global.map(|g| GlobalEntry {
            angle: g.angle,
            branch: g.branch.iter().map(ConfigurationRequest::from_domain).collect(),
            total_cost: g.total_cost,
            feasible_fraction: g.feasible_fraction,
            first_infeasible: g.first_infeasible,
            q6_only: g.q6_only,
            smoothed: g.smoothed,
            map: GlobalMapEntry { angles: g.map.angles, cost: g.map.cost },
        });
        let per_step = r.per_step;
        Self {
            joints: JointRows(Arc::new(r.joints)),
            elapsed_us: r.elapsed.as_secs_f64() * 1e6,
            metrics: MetricsEntry {
                position_error: m.position_error.into(),
                orientation_error: m.orientation_error.into(),
                manipulability: m.manipulability.into(),
                max_joint_step: m.max_joint_step,
                singularity: m.singularity.map(Into::into),
            },
            per_step: PerStepEntry {
                position_error: per_step.position_error.into(),
                orientation_error: per_step.orientation_error.into(),
                manipulability: per_step.manipulability.into(),
                singularity: per_step.singularity.map(Into::into),
                projected_gradient_norm: r.nullspace.map(|n| n.projected_gradient_norm.into()),
                manipulability_baseline: r.manipulability_baseline.map(Into::into),
            },
            outcome,
            diverged_at,
            nullspace,
            global,
        }
    }
}

impl SolveResponse {
    /// Appends the response's JSON to `out`, pretty or compact. Compact JSON writes a series
    /// that two results share once and copies its bytes (the same bytes either way).
    pub fn write_json(&self, out: &mut Vec<u8>, pretty: bool) -> serde_json::Result<()> {
        if pretty {
            return serde_json::to_writer_pretty(out, self);
        }
        struct Scope;
        impl Drop for Scope {
            fn drop(&mut self) {
                WRITTEN.with_borrow_mut(|w| *w = None);
            }
        }
        WRITTEN.with_borrow_mut(|w| *w = Some(Vec::new()));
        let _scope = Scope;
        serde_json::to_writer(out, self)
    }
}

impl From<SolveOutcome> for SolveResponse {
    fn from(o: SolveOutcome) -> Self {
        let mut results = Results::default();
        let mut comparison = Comparison::default();
        for d in &o.comparison {
            let slot = match d.method {
                Method::OpenLoop => &mut comparison.open_loop,
                Method::ClosedLoop => &mut comparison.closed_loop,
                Method::Nullspace => &mut comparison.nullspace,
                Method::Global => &mut comparison.global,
                Method::Analytic => continue,
            };
            *slot = Some(d.into());
        }
        for r in o.results {
            let slot = match r.method {
                Method::Analytic => &mut results.analytic,
                Method::OpenLoop => &mut results.open_loop,
                Method::ClosedLoop => &mut results.closed_loop,
                Method::Nullspace => &mut results.nullspace,
                Method::Global => &mut results.global,
            };
            *slot = Some(MethodResultEntry::from_result(r));
        }
        // The null-space method repeats the closed loop's trajectory where its objective cannot
        // act (the default task): share what is the same.
        if let (Some(ns), Some(cl)) = (results.nullspace.as_mut(), results.closed_loop.as_ref()) {
            ns.share_with(cl);
        }
        if let Some(ns) = results.nullspace.as_mut()
            && let Some(b) = ns.per_step.manipulability_baseline.as_mut()
        {
            share(b, &ns.per_step.manipulability);
        }
        let timing = o.timing.as_ref().map(TimingEntry::from);
        Self {
            timing,
            points: o.path.len(),
            trajectory: Trajectory::from_path(&o.path),
            warnings: o.warnings.iter().map(Into::into).collect(),
            results,
            comparison,
            initial_q: o.initial_q,
            contours: o.contours.iter().map(Into::into).collect(),
        }
    }
}
