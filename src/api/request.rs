//! The wire form of a solve request, and its one conversion to the domain's [`SolveSpec`].
//!
//! Every field is optional (omitted or `null` = the default of [`SolveSpec::default_task`]), so
//! `{}` solves the default task; unknown fields are rejected so a typo is an error, not a
//! silently ignored option. [`SolveRequest::from_spec`] is the inverse, used by `GET /defaults`.

use serde::de::{self, Deserializer, SeqAccess, Visitor};
use serde::{Deserialize, Serialize};
use utoipa::ToSchema;

use super::json::{opt_object, opt_objects};
use super::schema::{JointLimitPair, TransformRow, Vertex};
use crate::error::FieldError;
use crate::kinematics::pose::PoseError;
use crate::kinematics::{self as kin, DhLink, JointLimit, Pose};
use crate::path::{self, PathSpec, Polygon};
use crate::solve::{SizeLimits, SolveSpec};
use crate::solvers::Method;
use crate::solvers::closed_loop::ClosedLoopParams;
use crate::solvers::nullspace::{GradientMode, NullspaceParams, Objective};

/// A 4×4 homogeneous transform, row-major: `[[r11, r12, r13, x], ..., [0, 0, 0, 1]]`, mm.
pub type Matrix4 = [[f64; 4]; 4];

/// A solve: the arm, the task, the methods and their parameters. Every field is optional.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize, ToSchema)]
#[serde(deny_unknown_fields)]
#[schema(example = json!({"task": {"polygon": [[100, 50], [160, 50], [160, -50], [100, -50]], "points_per_side": 70}, "methods": ["analytic", "closed_loop", "nullspace"]}))]
pub struct SolveRequest {
    /// The arm. Omitted: the seed's 6-DOF arm with identity base and tool, ±π joint limits.
    #[serde(default, deserialize_with = "opt_object")]
    pub robot: Option<Robot>,
    /// The cutting task. Omitted: the default 60 × 100 mm rectangle, 300 points.
    #[serde(default, deserialize_with = "opt_object")]
    pub task: Option<Task>,
    /// Methods to run (any order, run as analytic, open_loop, closed_loop, nullspace).
    /// Omitted: all four, and the closed form is skipped with a warning for arms outside its
    /// family; named explicitly, an unavailable closed form is an error.
    #[serde(default)]
    #[schema(min_items = 1)]
    pub methods: Option<Vec<MethodName>>,
    /// Closed-form branch, also the start configuration of the differential methods.
    #[serde(default, deserialize_with = "opt_object")]
    pub configuration: Option<ConfigurationRequest>,
    /// Closed-loop (CLIK) parameters, shared by the null-space method.
    #[serde(default, deserialize_with = "opt_object")]
    pub closed_loop: Option<ClosedLoop>,
    /// Null-space optimisation parameters.
    #[serde(default, deserialize_with = "opt_object")]
    pub nullspace: Option<Nullspace>,
    /// Thresholds below which a singularity measure raises a warning.
    #[serde(default, deserialize_with = "opt_object")]
    pub singularity_thresholds: Option<Thresholds>,
    /// Start configuration of the differential methods for arms without a closed form (rad,
    /// one per joint). `null`: the closed form in `configuration`, or Newton from a few starts.
    #[serde(default)]
    #[schema(example = json!([0.0, 0.5, 1.0, 0.0, -0.5, 0.0]), min_items = 1, max_items = 32)]
    pub initial_q: Option<Vec<f64>>,
}

/// A serial arm of revolute joints in standard Denavit–Hartenberg form (mm, rad).
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize, ToSchema)]
#[serde(deny_unknown_fields)]
pub struct Robot {
    /// DH rows, base to tip: A_i = Rz(q_i + offset) Tz(d) Tx(a) Rx(alpha). Omitted: the seed's
    /// table. Any number of joints (1–32) for FK, the Jacobian and the differential methods;
    /// the closed form needs the seed's family.
    #[serde(default, deserialize_with = "opt_objects")]
    #[schema(min_items = 1, max_items = 32)]
    pub dh: Option<Vec<DhRow>>,
    /// Pose of frame 0 in the world. Omitted: identity.
    #[serde(default)]
    #[schema(value_type = Option<Vec<TransformRow>>, min_items = 4, max_items = 4, example = json!([[1, 0, 0, 0], [0, 1, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1]]))]
    pub base: Option<Matrix4>,
    /// Pose of the tool (beam) frame in the last link frame; the beam is its z axis.
    /// Omitted: identity. A laser nozzle 30 mm along x6: `[[1,0,0,30],[0,1,0,0],[0,0,1,0],[0,0,0,1]]`.
    #[serde(default)]
    #[schema(value_type = Option<Vec<TransformRow>>, min_items = 4, max_items = 4, example = json!([[1, 0, 0, 30], [0, 1, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1]]))]
    pub tool: Option<Matrix4>,
    /// `[lower, upper]` per joint, rad. Omitted: ±π on every joint.
    #[serde(default)]
    #[schema(value_type = Option<Vec<JointLimitPair>>, min_items = 1, max_items = 32)]
    pub joint_limits: Option<Vec<[f64; 2]>>,
}

/// One standard DH row.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize, ToSchema)]
#[serde(deny_unknown_fields)]
#[schema(example = json!({"alpha": std::f64::consts::FRAC_PI_2, "a": 0, "d": 0, "offset": 0}))]
pub struct DhRow {
    /// Link twist α, rad.
    pub alpha: f64,
    /// Link length a, mm.
    pub a: f64,
    /// Link offset d, mm.
    pub d: f64,
    /// Joint offset: θ = q + offset, rad. Omitted: 0.
    #[serde(default)]
    pub offset: f64,
}

/// The cutting task (seed §3): a polygon in the plane z = cut_z, approached from above, traced
/// with the beam straight down, and left upwards.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize, ToSchema)]
#[serde(deny_unknown_fields)]
pub struct Task {
    /// Vertices [x, y] in mm, in order, the closing edge implied: a simple polygon of either
    /// winding, convex or not, at least 3 vertices.
    #[serde(default)]
    #[schema(value_type = Option<Vec<Vertex>>, min_items = 3, example = json!([[100, 50], [160, 50], [160, -50], [100, -50]]))]
    pub polygon: Option<Vec<[f64; 2]>>,
    /// Height of the cutting plane, mm. Default −50.
    #[serde(default)]
    #[schema(example = -50.0)]
    pub cut_z: Option<f64>,
    /// Start and end height above the plane, mm (≥ 0). Default 30.
    #[serde(default)]
    #[schema(example = 30.0)]
    pub approach_height: Option<f64>,
    /// Points per polygon edge (≥ 2, both corners included): one count for every edge, or an
    /// array of one count per edge (edge i from vertex i to i+1). Default 70.
    #[serde(default)]
    pub points_per_side: Option<PointsPerSide>,
    /// Points of the descent and of the ascent (≥ 2 each). Default 10.
    #[serde(default)]
    #[schema(example = 10)]
    pub points_approach: Option<usize>,
    /// Time between consecutive points, s (the differential methods integrate with it).
    /// Default 0.01.
    #[serde(default)]
    #[schema(example = 0.01)]
    pub dt: Option<f64>,
    /// Time scaling of every segment. Default trapezoidal (Robotics Toolbox `ctraj`).
    #[serde(default)]
    pub time_scaling: Option<TimeScalingName>,
}

/// Points per polygon edge: one count for all edges, or one per edge.
#[derive(Clone, Debug, PartialEq, Serialize, ToSchema)]
#[serde(untagged)]
pub enum PointsPerSide {
    /// The same count on every edge.
    #[schema(example = 70)]
    Uniform(usize),
    /// One count per edge, as many as the polygon has vertices.
    #[schema(example = json!([70, 40, 70, 40]))]
    PerEdge(Vec<usize>),
}

// By hand rather than `#[serde(untagged)]`: untagged errors say only "data did not match any
// variant", and lose the index of a bad count.
impl<'de> Deserialize<'de> for PointsPerSide {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct V;
        impl<'de> Visitor<'de> for V {
            type Value = PointsPerSide;
            fn expecting(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
                f.write_str("a point count (integer ≥ 2) or an array of counts, one per polygon edge")
            }
            fn visit_u64<E: de::Error>(self, v: u64) -> Result<Self::Value, E> {
                usize::try_from(v).map(PointsPerSide::Uniform).map_err(|_| E::custom("point count too large"))
            }
            fn visit_i64<E: de::Error>(self, v: i64) -> Result<Self::Value, E> {
                match u64::try_from(v) {
                    Ok(v) => self.visit_u64(v),
                    Err(_) => Err(E::invalid_value(de::Unexpected::Signed(v), &self)),
                }
            }
            fn visit_seq<A: SeqAccess<'de>>(self, mut seq: A) -> Result<Self::Value, A::Error> {
                let mut counts = Vec::with_capacity(seq.size_hint().unwrap_or(0).min(1024));
                while let Some(n) = seq.next_element::<usize>()? {
                    counts.push(n);
                }
                Ok(PointsPerSide::PerEdge(counts))
            }
        }
        d.deserialize_any(V)
    }
}

/// An inversion method.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize, ToSchema)]
#[serde(rename_all = "snake_case")]
pub enum MethodName {
    /// Closed form at every point (seed §5.1).
    Analytic,
    /// The seed's open-loop Euler integration of q̇ = J⁺v (seed §5.2.1); drifts.
    OpenLoop,
    /// Closed-loop inverse kinematics with Newton refinement (seed §5.2.2).
    ClosedLoop,
    /// Closed loop plus null-space optimisation of a secondary objective (seed §5.3).
    Nullspace,
}

impl From<MethodName> for Method {
    fn from(m: MethodName) -> Self {
        match m {
            MethodName::Analytic => Method::Analytic,
            MethodName::OpenLoop => Method::OpenLoop,
            MethodName::ClosedLoop => Method::ClosedLoop,
            MethodName::Nullspace => Method::Nullspace,
        }
    }
}

impl From<Method> for MethodName {
    fn from(m: Method) -> Self {
        match m {
            Method::Analytic => MethodName::Analytic,
            Method::OpenLoop => MethodName::OpenLoop,
            Method::ClosedLoop => MethodName::ClosedLoop,
            Method::Nullspace => MethodName::Nullspace,
        }
    }
}

/// The time scaling s(τ) of a segment.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize, ToSchema)]
#[serde(rename_all = "snake_case")]
pub enum TimeScalingName {
    /// Constant acceleration, cruise, constant deceleration (Robotics Toolbox `trapezoidal`).
    Trapezoidal,
    /// 10τ³ − 15τ⁴ + 6τ⁵: zero end velocity and acceleration.
    Quintic,
    /// s = τ.
    Linear,
}

/// Which closed-form branch (geometric names, seed §5.1).
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize, ToSchema)]
#[serde(deny_unknown_fields)]
pub struct ConfigurationRequest {
    /// Default front.
    #[serde(default)]
    pub shoulder: Option<ShoulderName>,
    /// Default up.
    #[serde(default)]
    pub elbow: Option<ElbowName>,
    /// Default negative (q5 in (−π, 0), the seed's choice).
    #[serde(default)]
    pub wrist: Option<WristName>,
}

/// Shoulder branch.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize, ToSchema)]
#[serde(rename_all = "snake_case")]
pub enum ShoulderName {
    /// The arm faces the wrist centre.
    Front,
    /// The arm reaches back over the base axis.
    Back,
}

/// Elbow branch, relative to the shoulder–wrist line.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize, ToSchema)]
#[serde(rename_all = "snake_case")]
pub enum ElbowName {
    /// Elbow above the shoulder–wrist line.
    Up,
    /// Elbow below it.
    Down,
}

/// Wrist branch, by the sign of sin θ5.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize, ToSchema)]
#[serde(rename_all = "snake_case")]
pub enum WristName {
    /// θ5 in (0, π).
    Positive,
    /// θ5 in (−π, 0).
    Negative,
}

/// Closed-loop inverse kinematics: q̇ = J⁺(v_d + K e), then Newton refinement per point.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize, ToSchema)]
#[serde(deny_unknown_fields)]
pub struct ClosedLoop {
    /// Error feedback gain K, 1/s; gain·dt must lie in (0, 2). Default 50.
    #[serde(default)]
    #[schema(example = 50.0)]
    pub gain: Option<f64>,
    /// Refine every point by Newton steps to `tolerance`. Default true.
    #[serde(default)]
    pub refine: Option<bool>,
    /// Refinement stops below this position (mm) and beam-angle (rad) error, in [1e-15, 1].
    /// Default 1e-12.
    #[serde(default)]
    #[schema(example = 1e-12)]
    pub tolerance: Option<f64>,
    /// Most Newton steps per point, at most 100. Default 20.
    #[serde(default)]
    #[schema(example = 20)]
    pub max_iterations: Option<usize>,
}

/// Null-space optimisation: q̇ = J⁺(v + K e) + (I − J⁺J)·k0·∇w(q).
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize, ToSchema)]
#[serde(deny_unknown_fields)]
pub struct Nullspace {
    /// The objective w to increase. Default manipulability.
    #[serde(default)]
    pub objective: Option<ObjectiveName>,
    /// Gain of the null-space velocity, in [0, 1e6]. Default: 1e-5 for manipulability, 100 for
    /// joint_limits.
    #[serde(default)]
    #[schema(example = 1e-5)]
    pub k0: Option<f64>,
    /// How ∇w is computed. Default analytic.
    #[serde(default)]
    pub gradient: Option<GradientName>,
}

/// A secondary objective.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize, ToSchema)]
#[serde(rename_all = "snake_case")]
pub enum ObjectiveName {
    /// Task manipulability sqrt(det(J_t J_tᵀ)).
    Manipulability,
    /// Distance from the joint limits (largest at mid-range).
    JointLimits,
}

/// How the objective's gradient is computed.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize, ToSchema)]
#[serde(rename_all = "snake_case")]
pub enum GradientName {
    /// From the Jacobian's derivatives.
    Analytic,
    /// Central differences, step 1e-6 rad.
    Numeric,
}

/// Singularity warning thresholds (0 = singular).
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize, ToSchema)]
#[serde(deny_unknown_fields)]
pub struct Thresholds {
    /// |cos θ3| below this is near the elbow singularity. Default 0.05.
    #[serde(default)]
    pub elbow: Option<f64>,
    /// Wrist centre closer than this to the base axis, mm. Default 5.
    #[serde(default)]
    pub shoulder: Option<f64>,
    /// |sin θ5| below this is near the wrist singularity. Default 0.05.
    #[serde(default)]
    pub wrist: Option<f64>,
}

/// Converts a wire pose, naming `field` (`robot.tool`, `pose`) in the error.
pub fn pose_from_wire(rows: &Matrix4, field: &str) -> Result<Pose, FieldError> {
    Pose::from_rows(rows).map_err(|e| match e {
        PoseError::NotFinite(r, c) => FieldError::new(format!("{field}[{r}][{c}]"), e.to_string()),
        _ => FieldError::new(field, e.to_string()),
    })
}

impl Robot {
    /// The domain robot; error paths are relative to the robot object (`dh[2].a`, `tool`).
    pub fn to_domain(&self) -> Result<kin::Robot, Vec<FieldError>> {
        let links = match &self.dh {
            None => kin::dh::seed_dh(),
            Some(rows) => rows.iter().map(|r| DhLink::new(r.alpha, r.a, r.d, r.offset)).collect(),
        };
        let mut errors = Vec::new();
        let mut pose = |rows: &Option<Matrix4>, field: &str| match rows {
            None => Pose::identity(),
            Some(rows) => pose_from_wire(rows, field).unwrap_or_else(|e| {
                errors.push(e);
                Pose::identity()
            }),
        };
        let base = pose(&self.base, "base");
        let tool = pose(&self.tool, "tool");
        if !errors.is_empty() {
            return Err(errors);
        }
        let limits =
            self.joint_limits.as_ref().map(|l| l.iter().map(|&[lower, upper]| JointLimit { lower, upper }).collect());
        kin::Robot::new(links, base, tool, limits).map_err(|e| vec![e.into()])
    }

    /// The wire form of a domain robot, every field filled in.
    pub fn from_domain(robot: &kin::Robot) -> Self {
        Self {
            dh: Some(
                robot.links().iter().map(|l| DhRow { alpha: l.alpha, a: l.a, d: l.d, offset: l.offset }).collect(),
            ),
            base: Some(robot.base().to_rows()),
            tool: Some(robot.tool().to_rows()),
            joint_limits: Some(robot.joint_limits().iter().map(|l| [l.lower, l.upper]).collect()),
        }
    }
}

/// The domain robot of an optional wire robot; errors are prefixed `robot.`.
pub fn robot_or_default(robot: &Option<Robot>) -> Result<kin::Robot, Vec<FieldError>> {
    match robot {
        None => Ok(kin::Robot::seed_arm()),
        Some(r) => r.to_domain().map_err(|errors| errors.into_iter().map(|e| e.under("robot")).collect()),
    }
}

impl Task {
    /// The domain path spec; error paths are relative to the task object (`polygon[2]`, `dt`).
    pub fn to_domain(&self, defaults: &PathSpec, limits: &SizeLimits) -> Result<PathSpec, FieldError> {
        let vertices = self.polygon.clone().unwrap_or_else(|| defaults.polygon.vertices().to_vec());
        let polygon = Polygon::new(vertices, limits.max_vertices)?;
        let points_per_side = match &self.points_per_side {
            None => defaults.points_per_side.clone(),
            Some(PointsPerSide::Uniform(n)) => path::PointsPerSide::Uniform(*n),
            Some(PointsPerSide::PerEdge(c)) => path::PointsPerSide::PerEdge(c.clone()),
        };
        let time_scaling = match self.time_scaling {
            None => defaults.time_scaling,
            Some(TimeScalingName::Trapezoidal) => path::TimeScaling::Trapezoidal,
            Some(TimeScalingName::Quintic) => path::TimeScaling::Quintic,
            Some(TimeScalingName::Linear) => path::TimeScaling::Linear,
        };
        PathSpec::new(
            polygon,
            self.cut_z.unwrap_or(defaults.cut_z),
            self.approach_height.unwrap_or(defaults.approach_height),
            points_per_side,
            self.points_approach.unwrap_or(defaults.points_approach),
            self.dt.unwrap_or(defaults.dt),
            time_scaling,
            limits.max_points,
        )
    }

    /// The wire form of a domain path spec, every field filled in.
    pub fn from_domain(p: &PathSpec) -> Self {
        Self {
            polygon: Some(p.polygon.vertices().to_vec()),
            cut_z: Some(p.cut_z),
            approach_height: Some(p.approach_height),
            points_per_side: Some(match &p.points_per_side {
                path::PointsPerSide::Uniform(n) => PointsPerSide::Uniform(*n),
                path::PointsPerSide::PerEdge(c) => PointsPerSide::PerEdge(c.clone()),
            }),
            points_approach: Some(p.points_approach),
            dt: Some(p.dt),
            time_scaling: Some(match p.time_scaling {
                path::TimeScaling::Trapezoidal => TimeScalingName::Trapezoidal,
                path::TimeScaling::Quintic => TimeScalingName::Quintic,
                path::TimeScaling::Linear => TimeScalingName::Linear,
            }),
        }
    }
}

impl SolveRequest {
    /// Validates and converts the request: the domain's own checks (robot, polygon, path) with
    /// their paths prefixed `robot.`/`task.`, then the cross-field checks of
    /// [`SolveSpec::validate`]. All errors found are returned together.
    pub fn to_spec(&self, limits: &SizeLimits) -> Result<SolveSpec, Vec<FieldError>> {
        let defaults = SolveSpec::default_task();
        let mut errors = Vec::new();
        let robot = robot_or_default(&self.robot).unwrap_or_else(|e| {
            errors.extend(e);
            defaults.robot.clone()
        });
        let path = self.task.clone().unwrap_or_default().to_domain(&defaults.path, limits).unwrap_or_else(|e| {
            errors.push(e.under("task"));
            defaults.path.clone()
        });
        let (methods, methods_explicit) = match &self.methods {
            None => (defaults.methods.clone(), false),
            Some(names) => {
                let named: Vec<Method> = names.iter().map(|&m| m.into()).collect();
                (Method::ALL.into_iter().filter(|m| named.contains(m)).collect(), true)
            }
        };
        let c = self.configuration.unwrap_or_default();
        let d = defaults.configuration;
        let configuration = kin::Configuration {
            shoulder: match c.shoulder {
                None => d.shoulder,
                Some(ShoulderName::Front) => kin::Shoulder::Front,
                Some(ShoulderName::Back) => kin::Shoulder::Back,
            },
            elbow: match c.elbow {
                None => d.elbow,
                Some(ElbowName::Up) => kin::Elbow::Up,
                Some(ElbowName::Down) => kin::Elbow::Down,
            },
            wrist: match c.wrist {
                None => d.wrist,
                Some(WristName::Positive) => kin::Wrist::Positive,
                Some(WristName::Negative) => kin::Wrist::Negative,
            },
        };
        let cl = self.closed_loop.unwrap_or_default();
        let dcl = defaults.closed_loop;
        let closed_loop = ClosedLoopParams {
            gain: cl.gain.unwrap_or(dcl.gain),
            refine: cl.refine.unwrap_or(dcl.refine),
            tolerance: cl.tolerance.unwrap_or(dcl.tolerance),
            max_iterations: cl.max_iterations.unwrap_or(dcl.max_iterations),
        };
        let ns = self.nullspace.unwrap_or_default();
        let objective = match ns.objective {
            None => defaults.nullspace.objective,
            Some(ObjectiveName::Manipulability) => Objective::Manipulability,
            Some(ObjectiveName::JointLimits) => Objective::JointLimits,
        };
        let nullspace = NullspaceParams {
            objective,
            // The default gain depends on the objective: the two gradients differ by 1e7 in scale.
            k0: ns.k0.unwrap_or_else(|| objective.default_k0()),
            gradient: match ns.gradient {
                None => defaults.nullspace.gradient,
                Some(GradientName::Analytic) => GradientMode::Analytic,
                Some(GradientName::Numeric) => GradientMode::Numeric,
            },
        };
        let t = self.singularity_thresholds.unwrap_or_default();
        let dt = defaults.thresholds;
        let thresholds = kin::SingularityThresholds {
            elbow: t.elbow.unwrap_or(dt.elbow),
            shoulder: t.shoulder.unwrap_or(dt.shoulder),
            wrist: t.wrist.unwrap_or(dt.wrist),
        };
        if !errors.is_empty() {
            return Err(errors);
        }
        let spec = SolveSpec {
            robot,
            path,
            methods,
            methods_explicit,
            configuration,
            closed_loop,
            nullspace,
            thresholds,
            initial_q: self.initial_q.clone(),
        };
        let errors = spec.validate();
        if errors.is_empty() { Ok(spec) } else { Err(errors) }
    }

    /// The wire form of a spec with every field filled in (`GET /defaults`). `initial_q` stays
    /// `null` when the spec has none: null means "from the closed form", a value would change
    /// the start.
    pub fn from_spec(spec: &SolveSpec) -> Self {
        let c = spec.configuration;
        Self {
            robot: Some(Robot::from_domain(&spec.robot)),
            task: Some(Task::from_domain(&spec.path)),
            methods: Some(spec.methods.iter().map(|&m| m.into()).collect()),
            configuration: Some(ConfigurationRequest {
                shoulder: Some(match c.shoulder {
                    kin::Shoulder::Front => ShoulderName::Front,
                    kin::Shoulder::Back => ShoulderName::Back,
                }),
                elbow: Some(match c.elbow {
                    kin::Elbow::Up => ElbowName::Up,
                    kin::Elbow::Down => ElbowName::Down,
                }),
                wrist: Some(match c.wrist {
                    kin::Wrist::Positive => WristName::Positive,
                    kin::Wrist::Negative => WristName::Negative,
                }),
            }),
            closed_loop: Some(ClosedLoop {
                gain: Some(spec.closed_loop.gain),
                refine: Some(spec.closed_loop.refine),
                tolerance: Some(spec.closed_loop.tolerance),
                max_iterations: Some(spec.closed_loop.max_iterations),
            }),
            nullspace: Some(Nullspace {
                objective: Some(match spec.nullspace.objective {
                    Objective::Manipulability => ObjectiveName::Manipulability,
                    Objective::JointLimits => ObjectiveName::JointLimits,
                }),
                k0: Some(spec.nullspace.k0),
                gradient: Some(match spec.nullspace.gradient {
                    GradientMode::Analytic => GradientName::Analytic,
                    GradientMode::Numeric => GradientName::Numeric,
                }),
            }),
            singularity_thresholds: Some(Thresholds {
                elbow: Some(spec.thresholds.elbow),
                shoulder: Some(spec.thresholds.shoulder),
                wrist: Some(spec.thresholds.wrist),
            }),
            initial_q: spec.initial_q.clone(),
        }
    }

    /// The default request, every field filled in.
    pub fn defaults() -> Self {
        Self::from_spec(&SolveSpec::default_task())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::api::json::parse_json;

    fn spec(body: &str) -> Result<SolveSpec, Vec<FieldError>> {
        parse_json::<SolveRequest>(body.as_bytes())
            .map_err(|e| panic!("{:?}", e.problem()))
            .unwrap()
            .to_spec(&SizeLimits::default())
    }

    #[test]
    fn empty_request_is_the_default_task() {
        let mut want = SolveSpec::default_task();
        let got = spec("{}").unwrap();
        // default_task() builds its path without a point limit; the spec's max is not stored.
        want.path = got.path.clone();
        assert_eq!(got, want);
        assert_eq!(got.path.point_count(), 300);
    }

    #[test]
    fn defaults_round_trip_to_the_same_spec() {
        let body = serde_json::to_string(&SolveRequest::defaults()).unwrap();
        let mut from_defaults = spec(&body).unwrap();
        // Explicit methods only change how an unsupported closed form is handled.
        assert!(from_defaults.methods_explicit);
        from_defaults.methods_explicit = false;
        assert_eq!(from_defaults, spec("{}").unwrap());
    }

    #[test]
    fn k0_defaults_per_objective_and_methods_are_ordered() {
        let s =
            spec(r#"{"nullspace": {"objective": "joint_limits"}, "methods": ["nullspace", "analytic", "nullspace"]}"#)
                .unwrap();
        assert_eq!(s.nullspace.k0, Objective::JointLimits.default_k0());
        assert_eq!(s.methods, [Method::Analytic, Method::Nullspace]);
    }

    #[test]
    fn domain_errors_are_prefixed_and_collected() {
        let e = spec(
            r#"{"robot": {"tool": [[2,0,0,0],[0,1,0,0],[0,0,1,0],[0,0,0,1]]}, "task": {"polygon": [[0,0],[1,1]]}}"#,
        )
        .unwrap_err();
        let paths: Vec<_> = e.iter().map(|e| e.path.as_str()).collect();
        assert_eq!(paths, ["robot.tool", "task.polygon"]);
        let e = spec(r#"{"task": {"dt": 0.1}, "closed_loop": {"gain": 20}}"#).unwrap_err();
        assert_eq!(e[0].path, "closed_loop.gain");
        let e = spec(r#"{"task": {"points_per_side": [70, 70, 1, 70]}}"#).unwrap_err();
        assert_eq!(e[0].path, "task.points_per_side[2]");
        let e = spec(r#"{"robot": {"dh": [{"alpha": 0, "a": 1e9, "d": 0}]}}"#).unwrap_err();
        assert_eq!(e[0].path, "robot.dh[0].a");
    }

    #[test]
    fn points_per_side_accepts_a_count_or_an_array() {
        let t: Task = serde_json::from_str(r#"{"points_per_side": 5}"#).unwrap();
        assert_eq!(t.points_per_side, Some(PointsPerSide::Uniform(5)));
        let t: Task = serde_json::from_str(r#"{"points_per_side": [5, 6]}"#).unwrap();
        assert_eq!(t.points_per_side, Some(PointsPerSide::PerEdge(vec![5, 6])));
        let e = parse_json::<Task>(br#"{"points_per_side": [5, -6]}"#).unwrap_err();
        assert_eq!(e.problem().errors[0].path, "points_per_side[1]");
        assert!(parse_json::<Task>(br#"{"points_per_side": 2.5}"#).is_err());
        assert!(parse_json::<Task>(br#"{"points_per_side": -2}"#).is_err());
    }
}
