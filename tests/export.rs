//! The exporters against each format's rules, on a timed path with every feature: travel, a
//! pierce with a dwell, cuts, a sharp corner, a single interval between two rests and a joint
//! motion with the tool standing. Each file is parsed back (CSV by the `csv` crate, JSON by
//! serde_json, the programs line by line) and compared with the trajectory's rows.

use laserkin::export::{self, ExportOptions, Format, Trajectory, csv as csv_export, joint_trajectory, krl, urscript};
use laserkin::solvers::JointPath;
use laserkin::timing::{CutSettings, JointRateLimits, Rest, SampleKind, TimingPath, time_optimal};
use nalgebra::Vector3;
use serde_json::Value;

struct Plan {
    trajectory: Trajectory,
    dwell: f64,
}

fn joints_at(p: &Vector3<f64>, turned: f64) -> Vec<f64> {
    vec![
        0.01 * p.x,
        0.02 * p.y,
        0.005 * p.z + 0.001 * p.x * p.y,
        (0.05 * p.x).sin(),
        (0.05 * p.y).cos(),
        0.002 * (p.x + p.y) + turned,
    ]
}

fn plan() -> Plan {
    let mut p: Vec<Vector3<f64>> = Vec::new();
    let mut kinds = Vec::new();
    let mut turned = Vec::new();
    let mut push = |q: Vector3<f64>, k: SampleKind, t: f64| {
        p.push(q);
        kinds.push(k);
        turned.push(t);
    };
    for i in 0..6 {
        push(Vector3::new(0.0, 0.0, 10.0 - 2.0 * i as f64), SampleKind::Travel, 0.0);
    }
    for i in 0..=40 {
        push(Vector3::new(0.5 * i as f64, 0.0, 0.0), SampleKind::Cut, 0.0);
    }
    // The corner again, then one interval to the next corner.
    push(Vector3::new(20.0, 0.0, 0.0), SampleKind::Cut, 0.0);
    push(Vector3::new(20.0, 5.0, 0.0), SampleKind::Cut, 0.0);
    // The wrist turns 0.3 rad with the tool standing.
    push(Vector3::new(20.0, 5.0, 0.0), SampleKind::Cut, 0.3);
    for i in 1..=40 {
        push(Vector3::new(20.0 - 0.5 * i as f64, 5.0, 0.0), SampleKind::Cut, 0.3);
    }
    for i in 1..6 {
        push(Vector3::new(0.0, 5.0, 2.0 * i as f64), SampleKind::Travel, 0.3);
    }
    let mut joints = JointPath::with_capacity(6, p.len());
    for (q, t) in p.iter().zip(&turned) {
        joints.push(&joints_at(q, *t));
    }
    let dwell = 0.3;
    let rests = [Rest::pierce(6, dwell).unwrap(), Rest::corner(46), Rest::corner(48), Rest::corner(89)];
    let cut = CutSettings::new(20.0, 50.0, 500.0, 0.1).unwrap();
    let limits = JointRateLimits::uniform(6, 1.0, 5.0).unwrap();
    let path = TimingPath::new(&p, &joints, &kinds, &rests).unwrap();
    let timing = time_optimal(&path, &cut, &limits).unwrap();
    assert_eq!(timing.rest_moves().len(), 2, "the single interval and the joint motion");
    let trajectory = Trajectory::new(Vec::new(), &joints, &timing, &limits, &cut).unwrap();
    Plan { trajectory, dwell }
}

#[test]
fn trajectory_rows_are_strictly_increasing_and_carry_the_dwell_and_the_rest_moves() {
    let Plan { trajectory: t, dwell } = plan();
    assert!(t.rows().zip(t.rows().skip(1)).all(|(a, b)| b.time - a.time >= export::MERGE_INTERVAL));
    assert_eq!(t.joint_names(), export::default_joint_names(6).as_slice());
    // The hold row at the end of the dwell: same joints as the pierce row, at rest, laser on
    // at full power.
    let pierce = (0..t.len()).find(|&i| t.row(i).laser_on).unwrap();
    let hold = t.row(pierce + 1);
    assert!((hold.time - t.row(pierce).time - dwell).abs() < 1e-12);
    assert_eq!(hold.position, t.row(pierce).position);
    assert!(hold.velocity.iter().all(|v| *v == 0.0) && hold.laser_on && hold.power == 1.0);
    // Interpolating at the rows' own times gives the rows.
    let mut q = vec![0.0; 6];
    for r in t.rows() {
        t.sample(r.time, &mut q);
        assert_eq!(q.as_slice(), r.position);
    }
}

#[test]
fn the_rest_moves_are_reproduced_exactly_between_their_phase_rows() {
    let Plan { trajectory: t, .. } = plan();
    // Find the joint motion at rest: consecutive rows whose first five joints agree.
    let mut checked = 0;
    for i in 0..t.len() - 1 {
        let (a, b) = (t.row(i), t.row(i + 1));
        let moving: Vec<usize> = (0..6).filter(|&j| a.position[j] != b.position[j]).collect();
        if moving != [5] || a.speed != 0.0 {
            continue;
        }
        // From rest, constant acceleration to row i + 1: q(t) = q_a + ½·(v_b/h)·τ², exact for
        // the cubic Hermite through a quadratic.
        let h = b.time - a.time;
        let accel = b.velocity[5] / h;
        for k in 1..10 {
            let tau = h * k as f64 / 10.0;
            let mut q = vec![0.0; 6];
            t.sample(a.time + tau, &mut q);
            assert!((q[5] - (a.position[5] + 0.5 * accel * tau * tau)).abs() < 1e-12);
        }
        checked += 1;
        break;
    }
    assert_eq!(checked, 1);
}

#[test]
fn csv_has_the_header_the_units_and_one_line_per_row() {
    let Plan { trajectory: t, .. } = plan();
    let text = export::export(Format::Csv, &t, &ExportOptions::default()).unwrap();
    let mut reader = csv::Reader::from_reader(text.as_bytes());
    let header: Vec<String> = reader.headers().unwrap().iter().map(String::from).collect();
    let mut want = vec!["t".to_string()];
    want.extend((1..=6).map(|i| format!("q{i}")));
    want.extend((1..=6).map(|i| format!("v{i}")));
    want.extend(["speed", "laser_on", "power"].map(String::from));
    assert_eq!(header, want);
    assert_eq!(csv_export::header(6), want);
    let records: Vec<csv::StringRecord> = reader.records().map(|r| r.unwrap()).collect();
    assert_eq!(records.len(), t.len());
    for (rec, row) in records.iter().zip(t.rows()) {
        assert_eq!(rec.len(), 16);
        let f: Vec<f64> = rec.iter().map(|v| v.parse().unwrap()).collect();
        assert_eq!(f[0], row.time);
        assert_eq!(&f[1..7], row.position);
        assert_eq!(&f[7..13], row.velocity);
        assert_eq!(f[13], row.speed);
        assert!(rec[14] == *"0" || rec[14] == *"1");
        assert_eq!(&rec[14] == "1", row.laser_on);
        assert_eq!(f[15], row.power);
    }
}

#[test]
fn joint_trajectory_has_the_ros_field_types_and_strictly_increasing_time() {
    let Plan { trajectory: t, .. } = plan();
    let text = export::export(Format::JointTrajectory, &t, &ExportOptions::default()).unwrap();
    let msg: Value = serde_json::from_str(&text).unwrap();
    let keys: Vec<&String> = msg.as_object().unwrap().keys().collect();
    assert_eq!(keys, ["header", "joint_names", "points"]);
    assert!(msg["header"]["stamp"]["sec"].is_i64() && msg["header"]["stamp"]["nanosec"].is_u64());
    assert!(msg["header"]["frame_id"].is_string());
    let names: Vec<&str> = msg["joint_names"].as_array().unwrap().iter().map(|v| v.as_str().unwrap()).collect();
    assert_eq!(names.len(), 6);
    let points = msg["points"].as_array().unwrap();
    assert_eq!(points.len(), t.len());
    let mut last_ns: i128 = -1;
    for (p, row) in points.iter().zip(t.rows()) {
        for (field, want) in
            [("positions", row.position), ("velocities", row.velocity), ("accelerations", row.acceleration)]
        {
            let got: Vec<f64> = p[field].as_array().unwrap().iter().map(|v| v.as_f64().unwrap()).collect();
            assert_eq!(got.len(), want.len());
            // serde_json's default float parsing may miss the last bit.
            for (a, b) in got.iter().zip(want) {
                assert!((a - b).abs() <= 4e-16 * b.abs(), "{field}: {a} vs {b}");
            }
        }
        assert_eq!(p["effort"].as_array().unwrap().len(), 0);
        let sec = p["time_from_start"]["sec"].as_i64().unwrap();
        let nanosec = p["time_from_start"]["nanosec"].as_u64().unwrap();
        assert!((0..=i32::MAX as i64).contains(&sec) && nanosec < 1_000_000_000);
        let ns = sec as i128 * 1_000_000_000 + nanosec as i128;
        assert!(ns > last_ns, "time_from_start increases strictly");
        assert!((ns as f64 * 1e-9 - row.time).abs() <= 0.5e-9 + 1e-15 * row.time);
        last_ns = ns;
    }
    assert_eq!(joint_trajectory::stamp(1.9999999999), Some((2, 0)));
    assert_eq!(joint_trajectory::stamp(-1.0), None);
}

/// The cubic Hermite of the rows at t, written out here.
fn hermite(t: &Trajectory, time: f64) -> Vec<f64> {
    let n = t.len();
    if time >= t.row(n - 1).time {
        return t.row(n - 1).position.to_vec();
    }
    let i = (0..n - 1).find(|&i| t.row(i + 1).time > time).unwrap();
    let (a, b) = (t.row(i), t.row(i + 1));
    let h = b.time - a.time;
    let s = (time - a.time) / h;
    (0..6)
        .map(|j| {
            (2.0 * s.powi(3) - 3.0 * s * s + 1.0) * a.position[j]
                + (s.powi(3) - 2.0 * s * s + s) * h * a.velocity[j]
                + (-2.0 * s.powi(3) + 3.0 * s * s) * b.position[j]
                + (s.powi(3) - s * s) * h * b.velocity[j]
        })
        .collect()
}

fn list(text: &str) -> Vec<f64> {
    let open = text.find('[').unwrap();
    let close = text.find(']').unwrap();
    text[open + 1..close].split(',').map(|v| v.trim().parse().unwrap()).collect()
}

#[test]
fn urscript_is_one_program_with_one_servoj_per_period_and_the_laser_on_its_outputs() {
    let Plan { trajectory: t, .. } = plan();
    let options = ExportOptions::default();
    let text = export::export(Format::UrScript, &t, &options).unwrap();
    let lines: Vec<&str> = text.lines().collect();
    assert_eq!(lines[0], "def laserkin_program():");
    assert_eq!(*lines.last().unwrap(), "end");
    assert_eq!(lines.iter().filter(|l| l.trim_start().starts_with("def ")).count(), 1);
    assert_eq!(lines.iter().filter(|l| l.trim() == "end").count(), 1);
    for l in &lines[1..lines.len() - 1] {
        assert!(l.starts_with("  "), "indented body: {l}");
        assert_eq!(l.matches('(').count(), l.matches(')').count(), "{l}");
        assert_eq!(l.matches('[').count(), l.matches(']').count(), "{l}");
    }
    let period = options.urscript.period();
    let servoj: Vec<&str> = lines.iter().copied().filter(|l| l.trim_start().starts_with("servoj(")).collect();
    let targets = urscript::target_count(t.duration(), period);
    assert_eq!(servoj.len(), targets);
    assert!((targets as f64 - 1.0) * period < t.duration() && targets as f64 * period >= t.duration() - 1e-9);
    // movej to the first row.
    let movej = lines.iter().find(|l| l.trim_start().starts_with("movej(")).unwrap();
    for (a, b) in list(movej).iter().zip(t.row(0).position) {
        assert!((a - b).abs() <= 5e-10);
    }
    // Replay: the outputs in force when each servoj is sent, and its target.
    let (mut on, mut power) = (false, 0.0);
    let mut k = 0;
    let mut last = t.row(0).position.to_vec();
    let mut worst_velocity = 0.0f64;
    for l in &lines {
        let l = l.trim();
        if let Some(rest) = l.strip_prefix("set_standard_digital_out(0, ") {
            on = rest.starts_with("True");
        } else if let Some(rest) = l.strip_prefix("set_standard_analog_out(0, ") {
            power = rest.trim_end_matches(')').parse().unwrap();
        } else if l.starts_with("servoj(") {
            k += 1;
            let q = list(l);
            assert_eq!(q.len(), 6);
            let want = hermite(&t, (k as f64 * period).min(t.duration()));
            for (a, b) in q.iter().zip(&want) {
                assert!((a - b).abs() <= 5e-10, "target {k}: {a} vs {b}");
            }
            let held = t.row(t.row_at((k - 1) as f64 * period));
            assert_eq!(on, held.laser_on, "target {k}: laser");
            let want_power: f64 = urscript::power_text(if held.laser_on { held.power } else { 0.0 }).parse().unwrap();
            assert_eq!(power, want_power, "target {k}: power");
            for j in 0..6 {
                worst_velocity = worst_velocity.max((q[j] - last[j]).abs() / period / t.velocity_limits()[j]);
            }
            last = q;
        }
    }
    eprintln!("urscript: {targets} targets; largest servoj step {worst_velocity:.6} of the velocity limit");
    assert!(worst_velocity <= 1.0 + 1e-3);
    assert!(!on && power == 0.0, "laser off at the end");
}

#[test]
fn krl_has_balanced_blocks_one_motion_per_row_and_the_rows_values_in_degrees() {
    let Plan { trajectory: t, dwell } = plan();
    let text = export::export(Format::Krl, &t, &ExportOptions::default()).unwrap();
    let lines: Vec<&str> = text.lines().map(str::trim).collect();
    assert_eq!(lines.iter().filter(|l| l.starts_with("DEF ")).count(), 1);
    assert_eq!(lines.iter().filter(|l| **l == "END").count(), 1);
    assert_eq!(*lines.last().unwrap(), "END");
    let mut in_block = false;
    let mut motions = 0;
    let mut waits = 0.0;
    let mut laser = false;
    let mut row = 0;
    let axes = |l: &str| -> Vec<f64> {
        let open = l.find('{').unwrap();
        let close = l.find('}').unwrap();
        l[open + 1..close].split(',').map(|a| a.split_whitespace().nth(1).unwrap().parse().unwrap()).collect()
    };
    for l in &lines {
        if *l == "PTP_SPLINE" {
            assert!(!in_block, "no nested blocks");
            in_block = true;
        } else if *l == "ENDSPLINE" {
            assert!(in_block);
            in_block = false;
        } else if let Some(v) = l.strip_prefix("$OUT[1] = ") {
            assert!(!in_block, "outputs between blocks");
            laser = v == "TRUE";
        } else if let Some(v) = l.strip_prefix("WAIT SEC ") {
            assert!(!in_block);
            waits += v.parse::<f64>().unwrap();
            row += 1;
        } else if l.starts_with("PTP {") {
            assert_eq!(row, 0);
            for (d, q) in axes(l).iter().zip(t.row(0).position) {
                assert!((d.to_radians() - q).abs() < 1e-8);
            }
        } else if l.starts_with("SPTP ") {
            assert!(in_block, "SPTP inside a block");
            motions += 1;
            row += 1;
            let (prev, r) = (t.row(row - 1), t.row(row));
            assert_eq!(laser, prev.laser_on, "row {row}: the laser of the interval");
            let a = axes(l);
            assert_eq!(a.len(), 6);
            for (d, q) in a.iter().zip(r.position) {
                assert!((d.to_radians() - q).abs() < 1e-8, "row {row}: {d} deg vs {q} rad");
            }
            let with = &l[l.find("WITH").unwrap() + 4..];
            let pct: Vec<u32> = with.split(',').map(|p| p.split('=').nth(1).unwrap().trim().parse().unwrap()).collect();
            assert_eq!(pct.len(), 6);
            for (j, p) in pct.iter().enumerate() {
                assert!((1..=100).contains(p));
                let need =
                    100.0 * (r.position[j] - prev.position[j]).abs() / ((r.time - prev.time) * t.velocity_limits()[j]);
                assert!(*p as f64 >= need.min(100.0) - 1e-9, "row {row} axis {j}: {p} % for {need}");
            }
        }
    }
    assert!(!in_block);
    assert_eq!(row, t.len() - 1, "one SPTP or WAIT per row after the first");
    assert!(motions > 0);
    assert!((waits - dwell).abs() < 1e-3 + 1e-9, "the dwell as WAIT SEC: {waits}");
    assert!(text.contains("ANOUT ON LASER_POWER = 50.000000 * $VEL_ACT MINIMUM = 0.1000 MAXIMUM = 1.0"));
}

#[test]
fn formats_name_what_they_cannot_carry_and_options_their_fields() {
    let Plan { trajectory: t, .. } = plan();
    for f in Format::ALL {
        assert_eq!(Format::from_name(f.name()), Some(f));
        assert!(!f.media_type().is_empty() && f.file_name().starts_with("laserkin"));
    }
    assert_eq!(Format::from_name("rapid"), None);
    let ur = |s: urscript::UrScriptSettings| urscript::UrScriptOptions::new(s).map_err(|e| e.path);
    let ur_default = urscript::UrScriptSettings::default();
    assert_eq!(ur(ur_default).map(|o| *o.settings()), Ok(ur_default));
    assert_eq!(ur(urscript::UrScriptSettings { period: 0.0, ..ur_default }).unwrap_err(), "urscript.period");
    assert_eq!(ur(urscript::UrScriptSettings { laser_output: 8, ..ur_default }).unwrap_err(), "urscript.laser_output");
    assert_eq!(ur(urscript::UrScriptSettings { gain: f64::NAN, ..ur_default }).unwrap_err(), "urscript.gain");
    let kuka = |s: krl::KrlSettings| krl::KrlOptions::new(s).map_err(|e| e.path);
    let kuka_default = krl::KrlSettings::default();
    assert_eq!(kuka(kuka_default).map(|o| *o.settings()), Ok(kuka_default));
    assert_eq!(kuka(krl::KrlSettings { laser_output: 0, ..kuka_default }).unwrap_err(), "krl.laser_output");
    assert_eq!(kuka(krl::KrlSettings { approach_percent: 0, ..kuka_default }).unwrap_err(), "krl.approach_percent");
    // Seven joints: neither a UR arm nor A1–A6.
    let p: Vec<Vector3<f64>> = (0..5).map(|i| Vector3::new(i as f64, 0.0, 0.0)).collect();
    let mut j = JointPath::with_capacity(7, 5);
    for i in 0..5 {
        j.push(&[0.01 * i as f64; 7]);
    }
    let kinds = vec![SampleKind::Travel; 5];
    let cut = CutSettings::new(10.0, 10.0, 100.0, 0.0).unwrap();
    let limits = JointRateLimits::uniform(7, 1.0, 5.0).unwrap();
    let timing = time_optimal(&TimingPath::new(&p, &j, &kinds, &[]).unwrap(), &cut, &limits).unwrap();
    let seven = Trajectory::new(Vec::new(), &j, &timing, &limits, &cut).unwrap();
    for f in [Format::UrScript, Format::Krl] {
        let e = export::export(f, &seven, &ExportOptions::default()).unwrap_err();
        assert_eq!(e.field_error().unwrap().path, "format");
    }
    assert!(export::export(Format::Csv, &seven, &ExportOptions::default()).is_ok());
    let names = vec!["a".to_string(); 5];
    assert!(Trajectory::new(names, &j, &timing, &limits, &cut).is_err());
    let _ = t;
}
