//! Cutting at a feed rate over HTTP: `timing` in /solve checked from the returned trajectory
//! alone (finite differences of the joints over time within every limit, the speed at the
//! feed where `binding` says so, the duration against toppra), the 422s it names, and
//! `POST /export` in every format checked against the format's rules and the trajectory.

// Joint-indexed loops over several parallel arrays read better with the index.
#![allow(clippy::needless_range_loop)]

use serde_json::{Value, json};

use super::helpers::{Reply, assert_problem, floats, matrix, spawn_app};

/// Relative allowance on every limit (rounding; the time law's discretisation adds nothing).
const REL: f64 = 1e-6;

/// The toppra fixture of the default rectangle (bench/toppra/fixtures.json, written by
/// bench/toppra/generate.py): the same samples, limits and rests.
fn toppra_rectangle() -> Value {
    let text = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/bench/toppra/fixtures.json")).unwrap();
    let v: Value = serde_json::from_str(&text).unwrap();
    v["cases"]["seed_arm_rectangle_1000"].clone()
}

/// The fixture's request: the default task at 245 points per side (1000 samples), its speeds
/// and joint limits.
fn rectangle_request(case: &Value) -> Value {
    json!({
        "robot": {"velocity_limits": case["velocity_limits"], "acceleration_limits": case["acceleration_limits"]},
        "task": {
            "points_per_side": 245,
            "feed": case["feed"],
            "travel_speed": case["travel_speed"],
            "tool_acceleration": case["tool_acceleration"],
        },
        "methods": ["closed_loop"],
    })
}

/// What a timing's samples show, from (time, joints, speed, binding) alone.
#[derive(Debug, Default)]
struct Figures {
    joint_velocity: f64,
    joint_acceleration: f64,
    at_feed: usize,
}

/// Asserts every limit on the finite differences of the returned samples (samples at one time
/// are one, a repeated vertex), the speed at the feed where the binding is `feed`, and the
/// reported rates within their limits.
fn check_timing(body: &Value, vlim: &[f64], alim: &[f64]) -> Figures {
    let timing = &body["timing"];
    let method = timing["method"].as_str().unwrap();
    let joints = matrix(&body["results"][method]["joints"]);
    let t = floats(&timing["time"]);
    let speed = floats(&timing["speed"]);
    let n = joints.len();
    assert_eq!(t.len(), n);
    assert_eq!(speed.len(), n);
    assert_eq!(t[0], 0.0);
    assert!(t.windows(2).all(|w| w[1] >= w[0]), "time non-decreasing");
    let duration = timing["duration"].as_f64().unwrap();
    assert!(duration >= t[n - 1]);
    let feed = timing["settings"]["feed"].as_f64().unwrap();
    let binding: Vec<&str> = timing["binding"].as_array().unwrap().iter().map(|b| b.as_str().unwrap()).collect();
    assert_eq!(binding.len(), n);
    let mut f = Figures::default();
    for (i, b) in binding.iter().enumerate() {
        let known = ["feed", "travel_speed", "tool_acceleration", "corner", "rest"].contains(b)
            || b.strip_prefix("joint_velocity[").or_else(|| b.strip_prefix("joint_acceleration[")).is_some_and(|r| {
                r.strip_suffix(']').and_then(|j| j.parse::<usize>().ok()).is_some_and(|j| j < vlim.len())
            });
        assert!(known, "sample {i}: binding {b}");
        if *b == "feed" {
            f.at_feed += 1;
            assert!((speed[i] - feed).abs() <= 1e-9 * feed, "sample {i}: binding feed at {} mm/s", speed[i]);
        }
        if *b == "corner" {
            assert_eq!(speed[i], 0.0);
        }
    }
    for (key, lim) in [("joint_velocity", vlim), ("joint_acceleration", alim)] {
        let rows = matrix(&timing[key]);
        assert_eq!(rows.len(), n);
        for (i, r) in rows.iter().enumerate() {
            for (j, v) in r.iter().enumerate() {
                assert!(v.abs() <= lim[j] * (1.0 + REL), "{key} at sample {i} joint {j}: {v}");
            }
        }
    }
    // One sample per distinct time: the last of each run (a repeated vertex shares its time).
    let mut keep: Vec<usize> = Vec::new();
    for i in 0..n {
        match keep.last_mut() {
            Some(last) if t[i] == t[*last] => *last = i,
            _ => keep.push(i),
        }
    }
    let mut slopes: Vec<(f64, Vec<f64>)> = Vec::new();
    for w in keep.windows(2) {
        let dt = t[w[1]] - t[w[0]];
        let v: Vec<f64> = joints[w[1]].iter().zip(&joints[w[0]]).map(|(b, a)| (b - a) / dt).collect();
        for (j, x) in v.iter().enumerate() {
            f.joint_velocity = f.joint_velocity.max(x.abs() / vlim[j]);
        }
        slopes.push((dt, v));
    }
    for w in slopes.windows(2) {
        let span = w[0].0 + w[1].0;
        for j in 0..vlim.len() {
            let a = 2.0 * (w[1].1[j] - w[0].1[j]) / span;
            f.joint_acceleration = f.joint_acceleration.max(a.abs() / alim[j]);
        }
    }
    assert!(f.joint_velocity <= 1.0 + REL, "joint velocity finite difference {} × its limit", f.joint_velocity);
    assert!(
        f.joint_acceleration <= 1.0 + REL,
        "joint acceleration finite difference {} × its limit",
        f.joint_acceleration
    );
    let laser = &timing["laser"];
    assert_eq!(laser["on"].as_array().unwrap().len(), n);
    assert!(floats(&laser["power"]).iter().all(|p| (0.0..=1.0).contains(p)));
    f
}

/// Corners the tool stops at: distinct times with binding `corner` (a vertex the path lists
/// twice is one stop).
fn corner_stops(timing: &Value) -> usize {
    let t = floats(&timing["time"]);
    let mut stops: Vec<f64> =
        timing["binding"].as_array().unwrap().iter().zip(&t).filter(|(b, _)| *b == "corner").map(|(_, t)| *t).collect();
    stops.dedup();
    stops.len()
}

#[tokio::test]
async fn the_rectangle_at_the_feed_holds_every_limit_and_matches_toppra() {
    let app = spawn_app().await;
    let case = toppra_rectangle();
    let r = app.post("/solve", &rectangle_request(&case)).await;
    assert_eq!(r.status, 200, "{}", r.text);
    let vlim = floats(&case["velocity_limits"]);
    let alim = floats(&case["acceleration_limits"]);
    let f = check_timing(&r.body, &vlim, &alim);
    let timing = &r.body["timing"];
    assert_eq!(timing["method"], "closed_loop");
    assert_eq!(r.body["points"], 1000);
    // The path is the fixture's (positions to its 12 digits).
    let positions = matrix(&r.body["trajectory"]["positions"]);
    let theirs = matrix(&case["positions"]);
    let gap = positions
        .iter()
        .zip(&theirs)
        .flat_map(|(a, b)| a.iter().zip(b).map(|(x, y)| (x - y).abs()))
        .fold(0.0, f64::max);
    assert!(gap < 1e-6, "positions differ from the fixture's by {gap} mm");
    let ours = timing["duration"].as_f64().unwrap();
    let toppra = case["toppra"]["duration"].as_f64().unwrap();
    let rel = ours / toppra - 1.0;
    eprintln!("HTTP rectangle: {ours:.6} s, toppra {toppra:.6} s ({:+.4} %), figures {f:?}", 100.0 * rel);
    assert!(rel.abs() <= 0.01, "duration {ours} vs toppra {toppra}");
    assert!(f.at_feed > 500, "{} samples at the feed", f.at_feed);
    // Five corners stop the tool: descent → side 0, three between sides, side 3 → ascent.
    assert_eq!(corner_stops(timing), 5);
    assert!(timing["elapsed_us"].as_f64().unwrap() > 0.0);
    assert!(!r.text.contains("feed_not_reached"));
    assert_eq!(timing["settings"]["velocity_limits_default"], false);
}

#[tokio::test]
async fn without_a_feed_the_response_is_the_seeds() {
    let app = spawn_app().await;
    let plain = app.post("/solve", &json!({})).await;
    assert_eq!(plain.status, 200);
    assert!(plain.body.get("timing").is_none());
    // timing_method alone changes nothing either.
    let named = app.post("/solve", &json!({"timing_method": "nullspace"})).await;
    assert_eq!(named.status, 200);
    assert!(named.body.get("timing").is_none());
    assert_eq!(plain.body["trajectory"], named.body["trajectory"]);
    assert_eq!(plain.body["results"]["closed_loop"]["joints"], named.body["results"]["closed_loop"]["joints"]);
    // The cache tells them apart: a feed is part of the request's key.
    let fast = app.post("/solve", &json!({"task": {"feed": 40}})).await;
    let slow = app.post("/solve", &json!({"task": {"feed": 20}})).await;
    let (fast, slow) =
        (fast.body["timing"]["duration"].as_f64().unwrap(), slow.body["timing"]["duration"].as_f64().unwrap());
    assert!(slow > 1.5 * fast, "20 mm/s: {slow} s, 40 mm/s: {fast} s");
    assert_eq!(plain.body, app.post("/solve", &json!({})).await.body, "the seed's answer, from the cache");
}

#[tokio::test]
async fn defaults_every_method_and_a_rounded_corner() {
    let app = spawn_app().await;
    // The seed's arm has no rate limits: the documented defaults (π rad/s, 4π rad/s²).
    let r = app.post("/solve", &json!({"task": {"feed": 40}})).await;
    assert_eq!(r.status, 200, "{}", r.text);
    let s = &r.body["timing"]["settings"];
    assert_eq!(s["velocity_limits_default"], true);
    assert_eq!(s["acceleration_limits_default"], true);
    let v = floats(&s["velocity_limits"]);
    let a = floats(&s["acceleration_limits"]);
    assert!(v.iter().all(|x| *x == std::f64::consts::PI));
    assert!(a.iter().all(|x| *x == 4.0 * std::f64::consts::PI));
    assert_eq!(s["travel_speed"], 40.0);
    assert_eq!(s["tool_acceleration"], 1000.0);
    check_timing(&r.body, &v, &a);
    let sharp = r.body["timing"]["duration"].as_f64().unwrap();
    // Each differential method's joint path can be timed.
    for m in ["analytic", "open_loop", "nullspace"] {
        let r = app.post("/solve", &json!({"task": {"feed": 40}, "timing_method": m})).await;
        assert_eq!(r.status, 200, "{m}: {}", r.text);
        assert_eq!(r.body["timing"]["method"], m);
        check_timing(&r.body, &v, &a);
    }
    // Rounding the three corners between sides by 2 mm: fillets, no stop there, a shorter cut.
    let r = app.post("/solve", &json!({"task": {"feed": 40, "corner_tolerance": 2}, "methods": ["closed_loop"]})).await;
    assert_eq!(r.status, 200, "{}", r.text);
    let fillets = r.body["timing"]["fillets"].as_array().unwrap();
    assert_eq!(fillets.len(), 3);
    for f in fillets {
        assert!((f["radius"].as_f64().unwrap() - 2.0).abs() < 1e-9, "right angle: radius ℓ");
        assert!((f["deviation"].as_f64().unwrap() - 2.0 * (2f64.sqrt() - 1.0)).abs() < 1e-9);
    }
    assert_eq!(corner_stops(&r.body["timing"]), 2, "the cut still stops where it meets the descent and the ascent");
    check_timing(&r.body, &v, &a);
    let rounded = r.body["timing"]["duration"].as_f64().unwrap();
    assert!(rounded < sharp, "rounded {rounded} s vs sharp {sharp} s");
    // The response's path is the rounded one: the vertex (160, 50) is passed inside.
    let positions = matrix(&r.body["trajectory"]["positions"]);
    let nearest =
        positions.iter().map(|p| ((p[0] - 160.0).powi(2) + (p[1] - 50.0).powi(2)).sqrt()).fold(f64::INFINITY, f64::min);
    assert!(nearest > 0.5, "closest approach to the rounded vertex {nearest} mm");
}

#[tokio::test]
async fn joints_too_slow_for_the_feed_warn_naming_the_joint() {
    let app = spawn_app().await;
    let r = app
        .post(
            "/solve",
            &json!({"robot": {"velocity_limits": [0.05, 1, 1, 1, 1, 1], "acceleration_limits": [1, 1, 1, 1, 1, 1]},
                    "task": {"feed": 50}, "methods": ["closed_loop"]}),
        )
        .await;
    assert_eq!(r.status, 200, "{}", r.text);
    let w: Vec<&Value> =
        r.body["warnings"].as_array().unwrap().iter().filter(|w| w["code"] == "feed_not_reached").collect();
    assert_eq!(w.len(), 1, "{}", r.body["warnings"]);
    assert!(w[0]["message"].as_str().unwrap().contains("joint 0"), "{}", w[0]["message"]);
    assert_eq!(w[0]["method"], "closed_loop");
    let vlim = [0.05, 1.0, 1.0, 1.0, 1.0, 1.0];
    let f = check_timing(&r.body, &vlim, &[1.0; 6]);
    assert_eq!(f.at_feed, 0);
}

#[tokio::test]
async fn infeasible_timings_are_422s_naming_the_field() {
    let app = spawn_app().await;
    let cases: Vec<(Value, &str)> = vec![
        (json!({"task": {"feed": 0}}), "task.feed"),
        (json!({"task": {"feed": -5}}), "task.feed"),
        (json!({"task": {"feed": 50, "tool_acceleration": 0}}), "task.tool_acceleration"),
        (json!({"task": {"feed": 50, "travel_speed": 0}}), "task.travel_speed"),
        (json!({"task": {"feed": 50, "min_power": 2}}), "task.min_power"),
        (json!({"task": {"feed": 50, "corner_tolerance": -1}}), "task.corner_tolerance"),
        (json!({"task": {"travel_speed": 100}}), "task.travel_speed"),
        (json!({"task": {"feed": 50}, "methods": ["analytic"]}), "timing_method"),
        (json!({"task": {"feed": 50}, "methods": ["analytic"], "timing_method": "nullspace"}), "timing_method"),
        (json!({"task": {"feed": 50}, "timing_method": "fastest"}), "timing_method"),
        (
            json!({"task": {"feed": 50}, "robot": {"acceleration_limits": [1, 1, 0, 1, 1, 1]}}),
            "robot.acceleration_limits[2]",
        ),
        (json!({"task": {"feed": 50}, "robot": {"velocity_limits": [1, 1, 1]}}), "robot.velocity_limits"),
        // The tool acceleration cannot bring the cut anywhere near 10 m/s on 60 mm sides.
        (json!({"task": {"feed": 10000, "tool_acceleration": 100}}), "task.feed"),
    ];
    for (body, path) in cases {
        let r: Reply = app.post("/solve", &body).await;
        assert_problem(&r, 422, path);
    }
}

/// A request for the exports: the default task at the feed, the closed loop.
fn export_request(format: &str) -> Value {
    json!({
        "robot": {"velocity_limits": [1, 1, 1, 2, 2, 2], "acceleration_limits": [4, 4, 4, 8, 8, 8]},
        "task": {"feed": 50, "travel_speed": 150, "tool_acceleration": 2000, "min_power": 0.15},
        "methods": ["closed_loop"],
        "export": {"format": format},
    })
}

async fn export(app: &super::helpers::TestApp, body: &Value) -> (reqwest::StatusCode, String, String, String) {
    let res = app.client.post(app.url("/export")).json(body).send().await.unwrap();
    let status = res.status();
    let header = |k: &str| res.headers().get(k).and_then(|v| v.to_str().ok()).unwrap_or("").to_string();
    let (ct, cd) = (header("content-type"), header("content-disposition"));
    (status, ct, cd, res.text().await.unwrap())
}

#[tokio::test]
async fn csv_export_has_its_header_units_and_the_trajectorys_values() {
    let app = spawn_app().await;
    let mut solve_body = export_request("csv");
    solve_body.as_object_mut().unwrap().remove("export");
    let solved = app.post("/solve", &solve_body).await;
    assert_eq!(solved.status, 200);
    let (status, ct, cd, text) = export(&app, &export_request("csv")).await;
    assert_eq!(status, 200, "{text}");
    assert!(ct.starts_with("text/csv"), "{ct}");
    assert_eq!(cd, "attachment; filename=\"laserkin.csv\"");
    let mut lines = text.lines();
    assert_eq!(lines.next().unwrap(), "t,q1,q2,q3,q4,q5,q6,v1,v2,v3,v4,v5,v6,speed,laser_on,power");
    let rows: Vec<Vec<f64>> = lines.map(|l| l.split(',').map(|v| v.parse().unwrap()).collect()).collect();
    assert!(rows.iter().all(|r| r.len() == 16));
    assert!(rows.windows(2).all(|w| w[1][0] > w[0][0]), "strictly increasing time");
    let timing = &solved.body["timing"];
    let (t, speed) = (floats(&timing["time"]), floats(&timing["speed"]));
    let joints = matrix(&solved.body["results"]["closed_loop"]["joints"]);
    assert!((rows.last().unwrap()[0] - timing["duration"].as_f64().unwrap()).abs() < 1e-9);
    // Every sample's row (the last sample at each time) is in the file with its values.
    let mut matched = 0;
    for i in 0..t.len() {
        if i + 1 < t.len() && t[i + 1] - t[i] < 1e-6 {
            continue;
        }
        let row = rows
            .iter()
            .find(|r| (r[0] - t[i]).abs() <= 4.0 * f64::EPSILON * t[i])
            .unwrap_or_else(|| panic!("no row at t = {}", t[i]));
        // Equal to the last bit but for the JSON reader's (serde_json parses floats to within
        // an ulp without its float_roundtrip feature).
        let same = |a: f64, b: f64| (a - b).abs() <= 4.0 * f64::EPSILON * a.abs().max(b.abs());
        for j in 0..6 {
            assert!(same(row[1 + j], joints[i][j]), "sample {i} q{}: {} vs {}", j + 1, row[1 + j], joints[i][j]);
        }
        assert!(same(row[13], speed[i]), "sample {i} speed");
        assert!(row[14] == 0.0 || row[14] == 1.0);
        matched += 1;
    }
    assert!(matched > 250, "{matched} of {} samples matched", t.len());
    // Velocities are rad/s: within the limits.
    let vlim = [1.0, 1.0, 1.0, 2.0, 2.0, 2.0];
    assert!(rows.iter().all(|r| (0..6).all(|j| r[7 + j].abs() <= vlim[j] * (1.0 + REL))));
}

#[tokio::test]
async fn joint_trajectory_export_is_a_ros_message_with_increasing_time() {
    let app = spawn_app().await;
    let (status, ct, cd, text) = export(&app, &export_request("joint_trajectory")).await;
    assert_eq!(status, 200, "{text}");
    assert!(ct.starts_with("application/json"));
    assert!(cd.contains("laserkin_joint_trajectory.json"));
    let v: Value = serde_json::from_str(&text).unwrap();
    let names = v["joint_names"].as_array().unwrap();
    assert_eq!(names.len(), 6);
    assert!(names.iter().all(Value::is_string));
    let points = v["points"].as_array().unwrap();
    assert!(points.len() > 250, "{} points", points.len());
    let mut last = -1.0f64;
    for p in points {
        for k in ["positions", "velocities", "accelerations"] {
            let a = p[k].as_array().unwrap();
            assert_eq!(a.len(), 6);
            assert!(a.iter().all(Value::is_f64));
        }
        let tfs = &p["time_from_start"];
        let (sec, nanosec) = (tfs["sec"].as_i64().unwrap(), tfs["nanosec"].as_u64().unwrap());
        assert!(tfs["sec"].is_i64() && nanosec < 1_000_000_000);
        let t = sec as f64 + nanosec as f64 * 1e-9;
        assert!(t > last, "time_from_start increases strictly: {t} after {last}");
        last = t;
    }
}

#[tokio::test]
async fn robot_programs_are_balanced_with_one_motion_per_sample() {
    let app = spawn_app().await;
    let mut solve_body = export_request("csv");
    solve_body.as_object_mut().unwrap().remove("export");
    let solved = app.post("/solve", &solve_body).await;
    let duration = solved.body["timing"]["duration"].as_f64().unwrap();
    let (_, _, _, csv) = export(&app, &export_request("csv")).await;
    let rows = csv.lines().count() - 1;

    let (status, ct, cd, ur) = export(&app, &export_request("urscript")).await;
    assert_eq!(status, 200, "{ur}");
    assert!(ct.starts_with("text/plain"));
    assert!(cd.contains("laserkin.script"));
    let lines: Vec<&str> = ur.lines().collect();
    assert_eq!(lines[0], "def laserkin_program():");
    assert_eq!(*lines.last().unwrap(), "end");
    assert_eq!(lines.iter().filter(|l| l.trim_start().starts_with("def ")).count(), 1);
    assert_eq!(lines.iter().filter(|l| l.trim() == "end").count(), 1);
    // One servoj per controller period (8 ms) of the planned duration.
    let servoj: Vec<&&str> = lines.iter().filter(|l| l.trim_start().starts_with("servoj(")).collect();
    assert_eq!(servoj.len(), (duration / 0.008 - 1e-9).ceil() as usize);
    // The last target is the path's end.
    let joints = matrix(&solved.body["results"]["closed_loop"]["joints"]);
    let end = joints.last().unwrap();
    let last = servoj.last().unwrap();
    let inside = &last[last.find('[').unwrap() + 1..last.find(']').unwrap()];
    let q: Vec<f64> = inside.split(',').map(|v| v.trim().parse().unwrap()).collect();
    for j in 0..6 {
        assert!((q[j] - end[j]).abs() < 1e-8, "last servoj joint {j}: {} vs {}", q[j], end[j]);
    }
    assert!(ur.contains("set_standard_digital_out(0, True)"));

    let (status, _, cd, krl) = export(&app, &export_request("krl")).await;
    assert_eq!(status, 200, "{krl}");
    assert!(cd.contains("laserkin.src"));
    let lines: Vec<&str> = krl.lines().collect();
    assert_eq!(lines.iter().filter(|l| l.starts_with("DEF ")).count(), 1);
    assert_eq!(*lines.last().unwrap(), "END");
    let opens = lines.iter().filter(|l| l.trim() == "PTP_SPLINE").count();
    let closes = lines.iter().filter(|l| l.trim() == "ENDSPLINE").count();
    assert_eq!(opens, closes);
    assert!(opens > 0);
    // One SPTP per row that moves, one WAIT per row that does not (the first is the PTP).
    let sptp = lines.iter().filter(|l| l.trim_start().starts_with("SPTP ")).count();
    let waits = lines.iter().filter(|l| l.starts_with("WAIT SEC")).count();
    assert_eq!(sptp + waits, rows - 1);
    // The last axis point is the path's end, in degrees.
    let last = lines.iter().rev().find(|l| l.trim_start().starts_with("SPTP ")).unwrap();
    for j in 0..6 {
        let key = format!("A{} ", j + 1);
        let at = last.find(&key).unwrap() + key.len();
        let value: f64 = last[at..].split([',', '}']).next().unwrap().trim().parse().unwrap();
        assert!((value - end[j].to_degrees()).abs() < 1e-5, "A{}: {value} vs {}", j + 1, end[j].to_degrees());
    }
}

#[tokio::test]
async fn export_errors_are_named() {
    let app = spawn_app().await;
    let cases: Vec<(Value, &str)> = vec![
        (json!({"task": {"feed": 50}}), "export"),
        (json!({"export": {"format": "csv"}}), "task.feed"),
        (json!({"task": {"feed": 50}, "export": {"format": "gcode"}}), "export.format"),
        (json!({"task": {"feed": 50}, "export": {"format": "csv", "colour": 1}}), "export.colour"),
        (
            json!({"task": {"feed": 50}, "export": {"format": "urscript", "urscript": {"laser_output": 9}}}),
            "export.urscript.laser_output",
        ),
        (
            json!({"task": {"feed": 50}, "export": {"format": "krl", "krl": {"approach_percent": 0}}}),
            "export.krl.approach_percent",
        ),
        // Options are objects: serde would read a struct from an array of its fields in order.
        (json!({"task": {"feed": 50}, "export": {"format": "urscript", "urscript": [null, null]}}), "export.urscript"),
        (json!({"task": {"feed": 50}, "export": {"format": "krl", "krl": [1]}}), "export.krl"),
        (
            json!({"task": {"feed": 50}, "methods": ["analytic"], "export": {"format": "csv", "method": "closed_loop"}}),
            "timing_method",
        ),
        (
            json!({"task": {"feed": 50}, "timing_method": "analytic", "export": {"format": "csv", "method": "closed_loop"}}),
            "export.method",
        ),
    ];
    for (body, path) in cases {
        let r = app.post("/export", &body).await;
        assert_problem(&r, 422, path);
    }
}

/// A drawn contour's cut is one move over all its edges: its vertices are corners all the same.
/// A square plate with a rounded corner (a quarter arc tangent to both its edges) and a round
/// hole: the tool stops at the three sharp vertices of the outer contour (and where each cut
/// meets its approach and retract), never where an arc runs into its tangent edge nor along
/// the hole; with a corner tolerance the three vertices are rounded instead.
#[tokio::test]
async fn a_drawn_contours_sharp_vertices_are_corners_and_its_tangent_joints_are_not() {
    let app = spawn_app().await;
    // Counter-clockwise: (100,-20) → (140,-20) → (140,10), quarter arc of radius 10 to
    // (130,20) (bulge tan(π/8)), → (100,20) → back. A hole of radius 5 at (115,0).
    let b = (std::f64::consts::PI / 8.0).tan();
    let task = |corner: f64| {
        json!({"task": {"contours": [
            {"vertices": [[100, -20], [140, -20], [140, 10, b], [130, 20], [100, 20]]},
            {"vertices": [[110, 0, 1], [120, 0, 1]]}
        ], "step": 0.5, "feed": 20, "corner_tolerance": corner}, "methods": ["closed_loop"]})
    };
    let r = app.post("/solve", &task(0.0)).await;
    assert_eq!(r.status, 200, "{}", r.text);
    let timing = &r.body["timing"];
    let v = floats(&timing["settings"]["velocity_limits"]);
    let a = floats(&timing["settings"]["acceleration_limits"]);
    check_timing(&r.body, &v, &a);
    let positions = matrix(&r.body["trajectory"]["positions"]);
    let speed = floats(&timing["speed"]);
    let binding = timing["binding"].as_array().unwrap();
    let at = |x: f64, y: f64| -> Vec<usize> {
        (0..positions.len())
            .filter(|&i| {
                (positions[i][0] - x).abs() < 1e-9 && (positions[i][1] - y).abs() < 1e-9 && positions[i][2] < -49.999
            })
            .collect()
    };
    // The sharp vertices of the outer contour (on the sheet at cut_z = −50): speed 0, `corner`.
    for (x, y) in [(140.0, -20.0), (100.0, 20.0)] {
        let idx = at(x, y);
        assert!(!idx.is_empty(), "a sample at the vertex ({x}, {y})");
        for i in idx {
            assert_eq!(speed[i], 0.0, "the tool stops at ({x}, {y})");
            assert_eq!(binding[i], "corner", "({x}, {y})");
        }
    }
    // The arc's ends, tangent to their edges: the tool passes at speed.
    for (x, y) in [(140.0, 10.0), (130.0, 20.0)] {
        let idx = at(x, y);
        assert!(!idx.is_empty(), "a sample at the arc's end ({x}, {y})");
        for i in idx {
            assert!(speed[i] > 1.0, "the tool passes ({x}, {y}) at {} mm/s", speed[i]);
        }
    }
    // Stops: the hole's start and end (its approach, its retract: the circle's joint at its
    // start point is tangent), the outer contour's start and end and its sharp vertices.
    let stops = corner_stops(timing);
    let sharp = r.body["timing"]["duration"].as_f64().unwrap();
    let r = app.post("/solve", &task(1.0)).await;
    assert_eq!(r.status, 200, "{}", r.text);
    let rounded = &r.body["timing"];
    check_timing(&r.body, &v, &a);
    assert!(!rounded["fillets"].as_array().unwrap().is_empty(), "the sharp vertices are rounded");
    assert!(corner_stops(rounded) < stops, "fewer stops when rounded: {} vs {stops}", corner_stops(rounded));
    assert!(rounded["duration"].as_f64().unwrap() < sharp);
}
