//! `POST /export`: a SolveRequest plus `export {format, method, urscript, krl}` answered with
//! the timed trajectory as a file a controller or a ROS stack runs. `laserkin solve --format`
//! writes the same bytes through [`parse_export`] and [`run_export`].
//!
//! The file needs the time law: a request without `task.feed` is a 422 naming `task.feed`
//! (the seed's `ctraj` time stamps check no joint limit, and a controller program must).

use std::time::{Duration, Instant};

use axum::extract::State;
use axum::http::{HeaderValue, header};
use axum::response::{IntoResponse, Response};
use serde::{Deserialize, Serialize};
use utoipa::openapi::schema::Schema;
use utoipa::openapi::{Ref, RefOr};
use utoipa::{PartialSchema, ToSchema};

use super::json::{ApiJson, opt_object, parse_json, parse_json_taking};
use super::problem::ApiError;
use super::request::{MethodName, SolveRequest};
use super::routes::{JsonBodyErrors, SolveUnavailable};
use super::wire::{wire_enum, wire_params};
use super::{AppState, Job};
use crate::error::FieldError;
use crate::export::krl::{KrlOptions, KrlSettings};
use crate::export::urscript::{UrScriptOptions, UrScriptSettings};
use crate::export::{ExportOptions, Format, Trajectory, export};
use crate::solve::{SizeLimits, SolveSpec, solve};
use crate::solvers::{Flow, Method};

wire_enum! {
    /// A file format.
    pub enum FormatName <=> Format {
        /// `text/csv`: a header row `t, q1…qn, v1…vn, speed, laser_on, power` (s, rad, rad/s,
        /// mm/s, 0/1, fraction), one row per trajectory row.
        Csv = "csv",
        /// `application/json` shaped as ROS 2 `trajectory_msgs/msg/JointTrajectory`:
        /// `joint_names`, `points[]` with `positions`, `velocities`, `accelerations`,
        /// `time_from_start {sec, nanosec}`.
        JointTrajectory = "joint_trajectory",
        /// A Universal Robots URScript program: `servoj` at the controller's period, the laser
        /// on a standard digital output, the power on an analog output.
        UrScript = "urscript",
        /// A KUKA KRL `.src` program: the joint path as `SPLINE` of `SPL` axis points with
        /// `$VEL_AXIS`, the laser on `$OUT`, the power on `$ANOUT`. A starting point to adapt
        /// to the cell.
        Krl = "krl",
    }
}

/// What to export.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, ToSchema)]
#[serde(deny_unknown_fields)]
pub struct ExportSpec {
    /// The file format.
    pub format: FormatName,
    /// Whose joint path to time and write (one of `methods`; the same as `timing_method`,
    /// which it replaces when given). Default: `timing_method`, else closed_loop.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub method: Option<MethodName>,
    /// URScript options.
    #[serde(default, deserialize_with = "opt_object", skip_serializing_if = "Option::is_none")]
    pub urscript: Option<UrScriptWire>,
    /// KRL options.
    #[serde(default, deserialize_with = "opt_object", skip_serializing_if = "Option::is_none")]
    pub krl: Option<KrlWire>,
}

wire_params! {
    /// URScript options; every field optional.
    pub struct UrScriptWire => UrScriptSettings {
        /// Controller period, one `servoj` per period, s, in [0.002, 0.1]. Default 0.008 (CB3;
        /// e-Series: 0.002).
        period: f64,
        /// `servoj` look-ahead time, s, in [0.03, 0.2]. Default 0.1.
        lookahead_time: f64,
        /// `servoj` gain, in [100, 2000]. Default 300.
        gain: f64,
        /// Standard digital output switching the laser, 0–7. Default 0.
        laser_output: u8,
        /// Standard analog output carrying the power, 0–1. Default 0.
        power_output: u8,
        /// Joint speed of the approach `movej`, rad/s. Default 0.5.
        approach_speed: f64,
        /// Joint acceleration of the approach `movej`, rad/s². Default 1.
        approach_acceleration: f64,
    }
}

wire_params! {
    /// KRL options; every field optional.
    pub struct KrlWire => KrlSettings {
        /// `$OUT` index switching the laser, 1–4096. Default 1.
        laser_output: u16,
        /// `$ANOUT` index carrying the power, 1–32. Default 1.
        power_output: u8,
        /// Axis velocity of the approach `PTP`, percent, 1–100. Default 20.
        approach_percent: u8,
    }
}

impl UrScriptWire {
    fn to_domain(self) -> Result<UrScriptOptions, FieldError> {
        UrScriptOptions::new(self.fill(&UrScriptSettings::default()))
    }
}

impl KrlWire {
    fn to_domain(self) -> Result<KrlOptions, FieldError> {
        KrlOptions::new(self.fill(&KrlSettings::default()))
    }
}

/// The body of `POST /export`, for the OpenAPI document only (the body is parsed by
/// [`parse_export`]): ONE closed object, SolveRequest's properties with `export` beside them —
/// built from SolveRequest's own schema, so the two cannot drift apart. (`#[serde(flatten)]`
/// would give allOf of two closed objects, which no body satisfies.)
pub struct ExportRequest;

impl utoipa::PartialSchema for ExportRequest {
    fn schema() -> RefOr<Schema> {
        let RefOr::T(Schema::Object(mut object)) = SolveRequest::schema() else {
            unreachable!("SolveRequest derives an object schema")
        };
        object.description = Some(
            "The body of `POST /export`: a SolveRequest (`task.feed` required) with `export`, what to write.".into(),
        );
        let mut export = Ref::from_schema_name(ExportSpec::name());
        export.description = "What to write.".into();
        object.properties.insert("export".into(), RefOr::Ref(export));
        object.required.push("export".into());
        object.example = Some(serde_json::json!({
            "task": {"feed": 50, "travel_speed": 150, "tool_acceleration": 2000},
            "methods": ["closed_loop"],
            "export": {"format": "csv"}
        }));
        RefOr::T(Schema::Object(object))
    }
}

impl ToSchema for ExportRequest {
    fn schemas(schemas: &mut Vec<(String, RefOr<Schema>)>) {
        <SolveRequest as ToSchema>::schemas(schemas);
        schemas.push((ExportSpec::name().into(), ExportSpec::schema()));
        <ExportSpec as ToSchema>::schemas(schemas);
    }
}

/// A validated export: the solve, the format and its options.
#[derive(Clone, Debug)]
pub struct ExportJob {
    /// The solve (with a time law).
    pub spec: SolveSpec,
    /// The format.
    pub format: Format,
    /// The format's options.
    pub options: ExportOptions,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct ExportOnly {
    export: ExportSpec,
}

/// Parses an export body: a SolveRequest with an `export` object (`format` may come from
/// `format` instead, the `--format` of the command line, which then wins). Errors name
/// `export.format`, `export.method`, `export.urscript.period`, `task.feed`, ...
pub fn parse_export(bytes: &[u8], limits: &SizeLimits, format: Option<Format>) -> Result<ExportJob, ApiError> {
    let (mut request, taken): (SolveRequest, _) = parse_json_taking(bytes, &["export"])?;
    let mut export_value = match taken.get("export") {
        Some(v) if !v.is_null() => v.clone(),
        _ if format.is_some() => serde_json::json!({}),
        _ => {
            return Err(ApiError::invalid(vec![FieldError::new(
                "export",
                "missing: give export {format: csv | joint_trajectory | urscript | krl}",
            )]));
        }
    };
    if let (Some(f), Some(map)) = (format, export_value.as_object_mut()) {
        map.insert("format".into(), FormatName::from(f).name().into());
    }
    let wrapped = serde_json::to_vec(&serde_json::json!({ "export": export_value })).unwrap_or_default();
    let ExportOnly { export: e } = parse_json(&wrapped)?;
    if let Some(m) = e.method {
        if request.timing_method.is_some_and(|t| t != m) {
            return Err(ApiError::invalid(vec![FieldError::new(
                "export.method",
                "differs from timing_method: give one of the two",
            )]));
        }
        request.timing_method = Some(m);
    }
    let mut errors = Vec::new();
    let urscript = e.urscript.unwrap_or_default().to_domain().map_err(|f| errors.push(f.under("export"))).ok();
    let krl = e.krl.unwrap_or_default().to_domain().map_err(|f| errors.push(f.under("export"))).ok();
    let spec = request.to_spec(limits).map_err(|mut more| {
        more.append(&mut errors);
        ApiError::invalid(more)
    })?;
    if spec.timing().is_none() {
        errors.push(FieldError::new(
            "task.feed",
            "an export is the trajectory timed by the time law: give task.feed (mm/s) and the limits",
        ));
    }
    match (urscript, krl) {
        (Some(urscript), Some(krl)) if errors.is_empty() => {
            Ok(ExportJob { spec, format: e.format.into(), options: ExportOptions { urscript, krl } })
        }
        _ => Err(ApiError::invalid(errors)),
    }
}

/// Solves `job` until `deadline` and writes its file (synchronous: run it on a solve thread).
pub fn run_export(
    job: &ExportJob,
    deadline: Instant,
    budget: Duration,
    cancelled: &dyn Fn() -> bool,
) -> Result<String, ApiError> {
    let mut progress = |_: &crate::solvers::StepReport| if cancelled() { Flow::Stop } else { Flow::Continue };
    let outcome = solve(&job.spec, &mut progress, Some(deadline)).map_err(|e| ApiError::from_solve(e, budget))?;
    let timed = outcome.timing.as_ref().ok_or_else(|| ApiError::internal(&"a timed spec gave no timing"))?;
    let method: Method = timed.method;
    let joints = &outcome.result(method).ok_or_else(|| ApiError::internal(&"the timed method has no result"))?.joints;
    let names = job.spec.robot().joint_names().to_vec();
    let trajectory = Trajectory::new(names, joints, &timed.timing, timed.spec.limits(), timed.spec.cut())
        .map_err(|e| ApiError::internal(&e))?;
    export(job.format, &trajectory, &job.options).map_err(|e| match e.field_error() {
        Some(f) => ApiError::invalid(vec![f.under("export")]),
        None => ApiError::internal(&e),
    })
}

/// Export a timed trajectory as a file.
///
/// Solves the request like `/solve`, times `export.method`'s joint path at `task.feed` (a 422
/// names `task.feed` when it is missing) and answers the file: `csv` (text/csv), ROS
/// `joint_trajectory` (application/json), `urscript` or `krl` (text/plain), with a
/// `content-disposition` attachment file name. The robot programs assume the model's joint i
/// is the controller's axis i with the same zero and sign: starting points to adapt to the
/// cell.
#[utoipa::path(
    post,
    path = "/export",
    tag = "solve",
    request_body(content = ExportRequest, description = "A SolveRequest with `task.feed`, plus `export`"),
    responses(
        (status = 200, description = "The file", content(
            ("text/csv"), ("application/json"), ("text/plain")
        )),
        JsonBodyErrors,
        SolveUnavailable,
    )
)]
pub async fn export_file(
    State(state): State<AppState>,
    ApiJson(body): ApiJson<serde_json::Value>,
) -> Result<Response, ApiError> {
    let bytes = serde_json::to_vec(&body).map_err(|e| ApiError::internal(&e))?;
    let job = parse_export(&bytes, &state.config.limits, None)?;
    let format = job.format;
    let file = state
        .admit()?
        .start(move |j: &Job| run_export(&job, j.deadline(), j.budget(), &|| j.cancelled()))
        .await?
        .join()
        .await??;
    let disposition = format!("attachment; filename=\"{}\"", format.file_name());
    let mut res = file.into_response();
    let headers = res.headers_mut();
    headers.insert(header::CONTENT_TYPE, HeaderValue::from_static(format.media_type()));
    if let Ok(v) = HeaderValue::from_str(&disposition) {
        headers.insert(header::CONTENT_DISPOSITION, v);
    }
    Ok(res)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn option_defaults_are_the_libraries() {
        assert_eq!(UrScriptWire::default().to_domain().unwrap(), UrScriptOptions::default());
        assert_eq!(KrlWire::default().to_domain().unwrap(), KrlOptions::default());
    }

    #[test]
    fn export_errors_are_named() {
        let limits = SizeLimits::default();
        let path =
            |body: &str| parse_export(body.as_bytes(), &limits, None).unwrap_err().problem().errors[0].path.clone();
        assert_eq!(path(r#"{}"#), "export");
        assert_eq!(path(r#"{"export": {"format": "pdf"}}"#), "export.format");
        assert_eq!(path(r#"{"export": {"format": "csv"}}"#), "task.feed");
        assert_eq!(
            path(r#"{"task": {"feed": 50}, "export": {"format": "csv", "urscript": {"period": 1}}}"#),
            "export.urscript.period"
        );
        assert_eq!(
            path(r#"{"task": {"feed": 50}, "methods": ["analytic"], "export": {"format": "csv"}}"#),
            "timing_method"
        );
        let ok = parse_export(
            br#"{"task": {"feed": 50}, "export": {"format": "krl", "method": "nullspace"}}"#,
            &limits,
            None,
        )
        .unwrap();
        assert_eq!(ok.format, Format::Krl);
        assert_eq!(ok.spec.timing().unwrap().method(), Method::Nullspace);
    }
}
