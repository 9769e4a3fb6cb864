//! The time law from its output alone: finite differences of the returned samples within every
//! limit, the feed where `binding` says so, closed-form optima on small cases, the seed arm's
//! cutting path with sharp and rounded corners, property tests over random paths, and toppra's
//! durations on the same joint paths (`fixtures.rs`).

mod brute;
mod check;
mod fixtures;
mod properties;
#[path = "../support/toppra.rs"]
mod toppra;

use laserkin::kinematics::{Configuration, InverseKinematics, Robot};
use laserkin::path::{CuttingPath, PointsPerSide, SegmentKind};
use laserkin::solve::{SizeLimits, SolveParams, SolveSpec};
use laserkin::solvers::closed_loop::{self, ClosedLoopParams};
use laserkin::solvers::{Control, Flow, JointPath, Problem, StepReport};
use laserkin::timing::corner::{MIN_CORNER_TURN, round_corners, sharp_corners};
use laserkin::timing::{
    Binding, CutSettings, JointRateLimits, Rest, SampleKind, Timing, TimingError, TimingPath, time_optimal,
};
use nalgebra::Vector3;

pub use check::check;

/// `n` samples evenly spaced on the x axis from 0 to `length`.
pub fn line(n: usize, length: f64) -> Vec<Vector3<f64>> {
    (0..n).map(|i| Vector3::new(length * i as f64 / (n - 1) as f64, 0.0, 0.0)).collect()
}

/// A joint path from rows.
pub fn joint_path(dof: usize, rows: impl IntoIterator<Item = Vec<f64>>) -> JointPath {
    let rows: Vec<Vec<f64>> = rows.into_iter().collect();
    let mut j = JointPath::with_capacity(dof, rows.len());
    for r in &rows {
        j.push(r);
    }
    j
}

/// Times a path and checks it; returns the timing.
pub fn time_and_check(
    positions: &[Vector3<f64>],
    joints: &JointPath,
    kinds: &[SampleKind],
    rests: &[Rest],
    cut: &CutSettings,
    limits: &JointRateLimits,
) -> (Timing, check::Figures) {
    let path = TimingPath::new(positions, joints, kinds, rests).unwrap();
    let timing = time_optimal(&path, cut, limits).unwrap();
    let figures = check(positions, joints, kinds, &timing, cut, limits);
    (timing, figures)
}

fn cut(feed: f64, accel: f64) -> CutSettings {
    CutSettings::new(feed, feed, accel, 0.2).unwrap()
}

#[test]
fn straight_line_with_only_the_tool_acceleration_is_bang_bang() {
    // 100 mm, 1000 mm/s², no speed cap in reach: T = 2·sqrt(L/a), ṡ = sqrt(2·a·min(s, L − s)).
    let p = line(101, 100.0);
    let j = joint_path(1, (0..101).map(|_| vec![0.3]));
    // Travel: a cut whose feed is out of reach would be an error.
    let kinds = vec![SampleKind::Travel; 101];
    let limits = JointRateLimits::uniform(1, 1.0, 1.0).unwrap();
    let (t, _) = time_and_check(&p, &j, &kinds, &[], &cut(1e5, 1000.0), &limits);
    let want = 2.0 * (100.0f64 / 1000.0).sqrt();
    assert!((t.duration() - want).abs() <= 1e-12 * want, "{} vs {want}", t.duration());
    for i in 0..101 {
        let s = i as f64;
        let v = (2.0 * 1000.0 * s.min(100.0 - s)).sqrt();
        assert!((t.speed()[i] - v).abs() <= 1e-9 * (1.0 + v), "sample {i}");
        let expect = if i == 0 || i == 100 { Binding::Rest } else { Binding::ToolAcceleration };
        assert_eq!(t.binding()[i], expect, "sample {i}");
        // Bang-bang: +a before the middle, −a from it.
        let u = if i < 50 { 1000.0 } else { -1000.0 };
        assert!((t.tool_acceleration()[i] - u).abs() < 1e-9);
        // The time of each sample, from s = a t²/2 on the first half.
        if i <= 50 {
            assert!((t.time()[i] - (2.0 * s / 1000.0).sqrt()).abs() < 1e-12);
        }
    }
    assert!(t.warnings().is_empty());
}

#[test]
fn feed_cap_gives_the_trapezoid_and_binds_feed_in_the_cruise() {
    // Accelerating to 100 mm/s at 1000 mm/s² takes 5 mm (a grid point): T = L/v + v/a = 1.1 s.
    let p = line(101, 100.0);
    let j = joint_path(1, (0..101).map(|_| vec![0.0]));
    let kinds = vec![SampleKind::Cut; 101];
    let limits = JointRateLimits::uniform(1, 1.0, 1.0).unwrap();
    let (t, f) = time_and_check(&p, &j, &kinds, &[], &cut(100.0, 1000.0), &limits);
    assert!((t.duration() - 1.1).abs() < 1e-12, "{}", t.duration());
    // At s = 5 the tool reaches the feed accelerating (binding tool_acceleration); s = 6 … 95
    // cruise at it.
    assert_eq!(t.binding()[5], Binding::ToolAcceleration);
    assert_eq!(f.at_feed, 90);
    for i in 6..=95 {
        assert_eq!(t.binding()[i], Binding::Feed);
        assert!((t.power()[i] - 1.0).abs() < 1e-12);
    }
    // Power follows speed/feed, floored at min_power (0.2) near the ends.
    assert!((t.power()[1] - (2000.0f64).sqrt() / 100.0).abs() < 1e-12);
    assert_eq!(t.power()[0], 0.2);
}

#[test]
fn joint_velocity_limit_slows_the_cut_and_warns_naming_the_joint() {
    // Joint 1 moves 0.01 rad/mm with a limit of 0.01·sqrt(4000) rad/s: the tool can go
    // v = sqrt(4000) mm/s (reached after 2 mm at 1000 mm/s², a grid point), the feed is 100:
    // T = L/v + v/a.
    let p = line(101, 100.0);
    let j = joint_path(2, (0..101).map(|i| vec![0.0, 0.01 * i as f64]));
    let kinds = vec![SampleKind::Cut; 101];
    let v = 4000f64.sqrt();
    let limits = JointRateLimits::new(2, vec![10.0, 0.01 * v], vec![100.0, 100.0]).unwrap();
    let (t, f) = time_and_check(&p, &j, &kinds, &[], &cut(100.0, 1000.0), &limits);
    let want = 100.0 / v + v / 1000.0;
    assert!((t.duration() - want).abs() < 1e-12, "{} vs {want}", t.duration());
    assert_eq!(f.at_feed, 0);
    assert!(t.binding()[3..=97].iter().all(|b| *b == Binding::JointVelocity(1)));
    assert!((f.joint_velocity - 1.0).abs() < 1e-12);
    assert_eq!(t.warnings().len(), 1);
    assert_eq!(t.warnings()[0].code, "feed_not_reached");
    assert_eq!(t.warnings()[0].joint, Some(1));
}

#[test]
fn joint_acceleration_limit_alone_is_bang_bang_in_the_joint() {
    // q = 0.01·s, a_j = 2 rad/s²: s̈ ≤ 200 mm/s², T = 2·sqrt(L/200).
    let p = line(101, 100.0);
    let j = joint_path(1, (0..101).map(|i| vec![0.01 * i as f64]));
    let kinds = vec![SampleKind::Travel; 101];
    let limits = JointRateLimits::uniform(1, 1e3, 2.0).unwrap();
    let (t, f) = time_and_check(&p, &j, &kinds, &[], &cut(1e5, 1e6), &limits);
    let want = 2.0 * (0.5f64).sqrt();
    assert!((t.duration() - want).abs() < 1e-12 * want, "{} vs {want}", t.duration());
    assert!(t.binding()[1..100].iter().all(|b| *b == Binding::JointAcceleration(0)));
    assert!((f.joint_acceleration - 1.0).abs() < 1e-9);
}

#[test]
fn a_feed_out_of_reach_of_the_tool_is_an_error_naming_feed() {
    // 10 mm at 100 mm/s²: at most sqrt(a·L) = 31.6 mm/s at the middle; feed 100.
    let p = line(11, 10.0);
    let j = joint_path(1, (0..11).map(|_| vec![0.0]));
    let kinds = vec![SampleKind::Cut; 11];
    let limits = JointRateLimits::uniform(1, 1.0, 1.0).unwrap();
    let path = TimingPath::new(&p, &j, &kinds, &[]).unwrap();
    let e = time_optimal(&path, &cut(100.0, 100.0), &limits).unwrap_err();
    match e {
        TimingError::FeedUnreachable { feed, reachable } => {
            assert_eq!(feed, 100.0);
            assert!((reachable - 1000f64.sqrt()).abs() < 1e-9);
        }
        other => panic!("{other:?}"),
    }
    assert_eq!(e.field_error().unwrap().path, "feed");
}

#[test]
fn invalid_limits_name_their_fields() {
    assert_eq!(CutSettings::new(0.0, 1.0, 1.0, 0.0).unwrap_err().path, "feed");
    assert_eq!(CutSettings::new(1.0, -1.0, 1.0, 0.0).unwrap_err().path, "travel_speed");
    assert_eq!(CutSettings::new(1.0, 1.0, f64::NAN, 0.0).unwrap_err().path, "tool_acceleration");
    assert_eq!(CutSettings::new(1.0, 1.0, 1.0, 1.5).unwrap_err().path, "min_power");
    assert_eq!(JointRateLimits::new(6, vec![1.0; 5], vec![1.0; 6]).unwrap_err().path, "velocity_limits");
    let mut v = vec![1.0; 6];
    v[3] = 0.0;
    assert_eq!(JointRateLimits::new(6, v, vec![1.0; 6]).unwrap_err().path, "velocity_limits[3]");
    let mut a = vec![1.0; 6];
    a[2] = -4.0;
    assert_eq!(JointRateLimits::new(6, vec![1.0; 6], a).unwrap_err().path, "acceleration_limits[2]");
    assert_eq!(Rest::pierce(3, -1.0).unwrap_err().path, "pierce_dwell");
    // Inputs that do not fit together are the caller's mistake, not a request field.
    let p = line(3, 1.0);
    let j = joint_path(1, (0..2).map(|_| vec![0.0]));
    let e = TimingPath::new(&p, &j, &[SampleKind::Cut; 3], &[]).unwrap_err();
    assert!(e.field_error().is_none());
    let j = joint_path(1, (0..3).map(|_| vec![0.0]));
    let path = TimingPath::new(&p, &j, &[SampleKind::Cut; 3], &[]).unwrap();
    let two = JointRateLimits::uniform(2, 1.0, 1.0).unwrap();
    assert!(matches!(time_optimal(&path, &cut(1.0, 1.0), &two), Err(TimingError::Samples { .. })));
}

/// An L-shaped cut, the corner listed twice, joints an affine function of the position (the
/// same rates on both legs, on different joints).
fn l_cut(step: f64) -> (Vec<Vector3<f64>>, JointPath) {
    let n = (50.0 / step).round() as usize;
    let mut p: Vec<Vector3<f64>> = (0..=n).map(|k| Vector3::new(k as f64 * step, 0.0, 0.0)).collect();
    p.extend((0..=n).map(|k| Vector3::new(50.0, k as f64 * step, 0.0)));
    let j = joint_path(3, p.iter().map(|q| vec![0.004 * q.x, 0.004 * q.y, 0.002 * (q.x + q.y)]));
    (p, j)
}

#[test]
fn a_sharp_corner_listed_twice_is_one_stop_at_one_time() {
    let (p, j) = l_cut(1.0);
    let kinds = vec![SampleKind::Cut; p.len()];
    let corners = sharp_corners(&p, &[0, 51], MIN_CORNER_TURN);
    assert_eq!(corners.len(), 1);
    let rests: Vec<Rest> = corners.iter().map(|c| c.rest()).collect();
    let limits = JointRateLimits::uniform(3, 1.0, 5.0).unwrap();
    let (t, f) = time_and_check(&p, &j, &kinds, &rests, &cut(50.0, 1000.0), &limits);
    assert_eq!(t.time()[50], t.time()[51]);
    assert_eq!(t.speed()[50], 0.0);
    assert_eq!(t.binding()[50], Binding::Corner);
    assert_eq!(t.binding()[51], Binding::Corner);
    // Both legs are the same 50 mm straight rest-to-rest problem: symmetric in time.
    assert!((t.duration() - 2.0 * t.time()[50]).abs() < 1e-9 * t.duration());
    assert!(f.at_feed > 0);
}

#[test]
fn a_rounded_corner_is_passed_moving_and_sooner() {
    let (p, _) = l_cut(0.25);
    let kinds = vec![SampleKind::Cut; p.len()];
    let corners = sharp_corners(&p, &[0, 201], MIN_CORNER_TURN);
    let joints_of =
        |p: &[Vector3<f64>]| joint_path(3, p.iter().map(|q| vec![0.004 * q.x, 0.004 * q.y, 0.002 * (q.x + q.y)]));
    let limits = JointRateLimits::uniform(3, 1.0, 5.0).unwrap();
    let c = cut(50.0, 1000.0);
    let sharp_rests: Vec<Rest> = corners.iter().map(|c| c.rest()).collect();
    let (sharp, _) = time_and_check(&p, &joints_of(&p), &kinds, &sharp_rests, &c, &limits);
    let rounded = round_corners(&p, &corners, 5.0).unwrap();
    assert_eq!(rounded.fillets.len(), 1);
    assert!(rounded.sharp.is_empty());
    let q = joints_of(&rounded.positions);
    let (round, _) = time_and_check(&rounded.positions, &q, &kinds, &[], &c, &limits);
    assert!(round.speed()[200] > 10.0, "passes the corner at {} mm/s", round.speed()[200]);
    assert!(round.duration() < sharp.duration(), "{} vs {}", round.duration(), sharp.duration());
}

#[test]
fn joints_moving_with_the_tool_standing_is_a_rest_to_rest_move() {
    // Sample 1 repeats sample 0's position with joint 0 turned by 0.5 rad (v = 1, a = 2): σ̇ ≤
    // 2/s, σ̈ ≤ 4/s² → a triangle of 2·sqrt(1/4) = 1 s.
    let p = vec![Vector3::zeros(), Vector3::zeros(), Vector3::new(10.0, 0.0, 0.0)];
    let j = joint_path(1, [vec![0.0], vec![0.5], vec![0.5]]);
    let kinds = vec![SampleKind::Travel; 3];
    let limits = JointRateLimits::uniform(1, 1.0, 2.0).unwrap();
    let (t, f) = time_and_check(&p, &j, &kinds, &[], &cut(100.0, 100.0), &limits);
    assert!((t.time()[1] - 1.0).abs() < 1e-12);
    assert!(f.joint_acceleration <= 1.0);
    assert_eq!(t.joint_acceleration(0), &[2.0]);
    assert_eq!(t.rest_moves().len(), 2);
    // Then 10 mm at 100 mm/s² with 100 mm/s out of reach: 2·sqrt(10/100).
    assert!((t.duration() - 1.0 - 2.0 * 0.1f64.sqrt()).abs() < 1e-12);
}

#[test]
fn a_pierce_dwell_follows_its_sample_with_the_laser_firing() {
    let p = line(21, 20.0);
    let j = joint_path(1, (0..21).map(|i| vec![0.001 * i as f64]));
    let mut kinds = vec![SampleKind::Travel; 21];
    for k in &mut kinds[10..] {
        *k = SampleKind::Cut;
    }
    let limits = JointRateLimits::uniform(1, 1.0, 10.0).unwrap();
    let c = CutSettings::new(20.0, 100.0, 500.0, 0.1).unwrap();
    let (plain, _) = time_and_check(&p, &j, &kinds, &[Rest::stop(10)], &c, &limits);
    let (t, _) = time_and_check(&p, &j, &kinds, &[Rest::pierce(10, 0.3).unwrap()], &c, &limits);
    assert!((t.duration() - plain.duration() - 0.3).abs() < 1e-12);
    assert_eq!(t.time()[10], plain.time()[10]);
    assert!((t.time()[11] - plain.time()[11] - 0.3).abs() < 1e-12);
    assert!(t.laser_on()[10] && t.power()[10] == 1.0);
    assert!(!t.laser_on()[9]);
    assert_eq!(t.dwells().len(), 1);
    assert_eq!(t.speed()[10], 0.0);
}

// --- the seed arm's cut -------------------------------------------------------------------

/// The default task with `per_side` points per side (245 → 1000 samples).
pub fn task_path(per_side: usize) -> CuttingPath {
    let mut params = SolveParams::default_task();
    params.path.points_per_side = PointsPerSide::Uniform(per_side);
    SolveSpec::new(params, &SizeLimits::default()).unwrap().path().build()
}

/// The closed-loop joint path of `path` on the seed arm.
pub fn closed_loop_joints(robot: &Robot, path: &CuttingPath) -> JointPath {
    let geometry = InverseKinematics::new(robot).unwrap();
    let problem = Problem { robot, geometry: Some(&geometry), path };
    let q0 = geometry.solve(&path.poses[0], Configuration::default()).unwrap().q.to_vec();
    let mut go = |_: &StepReport| Flow::Continue;
    closed_loop::run(&problem, &q0, &ClosedLoopParams::default(), &mut Control::new(&mut go, None)).unwrap().joints
}

/// Cut along the sides, travel on the descent and the ascent.
pub fn task_kinds(path: &CuttingPath) -> Vec<SampleKind> {
    let mut kinds = vec![SampleKind::Travel; path.len()];
    for s in &path.segments {
        if let SegmentKind::Side(_) = s.kind {
            kinds[s.start..s.start + s.len].fill(SampleKind::Cut);
        }
    }
    kinds
}

/// Limits for the seed arm (100 mm links): a 50 mm/s cut asks up to about 0.5 rad/s of a joint.
pub fn arm_limits() -> JointRateLimits {
    JointRateLimits::new(6, vec![1.0, 1.0, 1.0, 2.0, 2.0, 2.0], vec![4.0, 4.0, 4.0, 8.0, 8.0, 8.0]).unwrap()
}

pub fn arm_cut() -> CutSettings {
    CutSettings::new(50.0, 150.0, 2000.0, 0.15).unwrap()
}

#[test]
fn the_seed_arm_cuts_the_default_rectangle_within_every_limit() {
    let robot = Robot::seed_arm();
    let path = task_path(245);
    assert_eq!(path.len(), 1000);
    let joints = closed_loop_joints(&robot, &path);
    let positions: Vec<Vector3<f64>> = path.poses.iter().map(|p| p.translation).collect();
    let kinds = task_kinds(&path);
    let starts: Vec<usize> = path.segments.iter().map(|s| s.start).collect();
    let corners = sharp_corners(&positions, &starts, MIN_CORNER_TURN);
    // Descent → side 0, the three vertices between sides, side 3 → ascent.
    assert_eq!(corners.len(), 5);
    let mut rests: Vec<Rest> = corners.iter().map(|c| c.rest()).collect();
    rests.push(Rest::pierce(path.segments[1].start, 0.25).unwrap());
    let (t, f) = time_and_check(&positions, &joints, &kinds, &rests, &arm_cut(), &arm_limits());
    eprintln!("default task, 1000 samples: duration {:.6} s, figures {f:?}", t.duration());
    assert!(f.at_feed > 500, "{} samples at the feed", f.at_feed);
    assert!(t.warnings().is_empty());
    for c in &corners {
        assert_eq!(t.speed()[c.first], 0.0);
    }
}

#[test]
fn rounding_the_rectangles_corners_keeps_every_limit_and_saves_time() {
    let robot = Robot::seed_arm();
    let mut path = task_path(245);
    let positions: Vec<Vector3<f64>> = path.poses.iter().map(|p| p.translation).collect();
    let kinds = task_kinds(&path);
    let starts: Vec<usize> = path.segments.iter().map(|s| s.start).collect();
    let corners = sharp_corners(&positions, &starts, MIN_CORNER_TURN);
    // Round the corners between two cut sides; stop where the cut meets the descent or ascent.
    let (between, ends): (Vec<_>, Vec<_>) =
        corners.iter().partition(|c| kinds[c.first - 1] == SampleKind::Cut && kinds[c.last + 1] == SampleKind::Cut);
    assert_eq!(between.len(), 3);
    let rounded = round_corners(&positions, &between, 2.0).unwrap();
    assert_eq!(rounded.fillets.len(), 3);
    for (pose, p) in path.poses.iter_mut().zip(&rounded.positions) {
        pose.translation = *p;
    }
    let joints = closed_loop_joints(&robot, &path);
    let mut rests: Vec<Rest> = ends.iter().map(|c| c.rest()).collect();
    rests.push(Rest::pierce(path.segments[1].start, 0.25).unwrap());
    let (t, f) = time_and_check(&rounded.positions, &joints, &kinds, &rests, &arm_cut(), &arm_limits());
    // The sharp version for comparison.
    let sharp_path = task_path(245);
    let sharp_joints = closed_loop_joints(&robot, &sharp_path);
    let mut sharp_rests: Vec<Rest> = corners.iter().map(|c| c.rest()).collect();
    sharp_rests.push(Rest::pierce(path.segments[1].start, 0.25).unwrap());
    let (sharp, _) = time_and_check(&positions, &sharp_joints, &kinds, &sharp_rests, &arm_cut(), &arm_limits());
    eprintln!(
        "rounded 2 mm: duration {:.6} s vs sharp {:.6} s; fillets {:?}; figures {f:?}",
        t.duration(),
        sharp.duration(),
        rounded.fillets.iter().map(|f| (f.radius, f.deviation, f.samples)).collect::<Vec<_>>()
    );
    assert!(t.duration() < sharp.duration());
    eprintln!(
        "speeds at the rounded vertices: {:?} mm/s",
        rounded.fillets.iter().map(|f| t.speed()[f.corner.first]).collect::<Vec<_>>()
    );
    for fil in &rounded.fillets {
        assert!(
            t.speed()[fil.corner.first] > 5.0,
            "corner {} passed at {}",
            fil.corner.first,
            t.speed()[fil.corner.first]
        );
    }
}

#[test]
fn a_joint_turning_at_a_sample_bounds_the_speed_by_its_curvature_alone() {
    // q = c·(s − 50)²: at s = 50 the joint turns (q' = 0 exactly), so only q''·ṡ² = 2c·ṡ² ≤ a
    // limits there — the constraint with no s̈ term, taken as a bound on ṡ² alone.
    let c = 1e-3;
    let p = line(101, 100.0);
    let j = joint_path(1, (0..101).map(|i| vec![c * (i as f64 - 50.0).powi(2)]));
    let kinds = vec![SampleKind::Travel; 101];
    let limits = JointRateLimits::uniform(1, 100.0, 2.0).unwrap();
    let (t, _) = time_and_check(&p, &j, &kinds, &[], &cut(1e3, 1e4), &limits);
    let bound = (2.0 / (2.0 * c)).sqrt();
    assert!(t.speed()[50] <= bound * (1.0 + 1e-12), "{} vs {bound}", t.speed()[50]);
    assert!(t.speed()[50] >= 0.9 * bound, "{} vs {bound}", t.speed()[50]);
    assert_eq!(t.binding()[50], Binding::JointAcceleration(0));
}

#[test]
fn a_cut_of_one_interval_between_rests_reaches_the_feed_half_way() {
    // Two samples 10 mm apart (a polygon side with points_per_side 2): the tool rests at both,
    // and peaks half-way at min(feed, sqrt(a·L)) = 50 mm/s: T = L/v + v/a = 0.25 s. No sample
    // is at the feed, yet the feed is reached: no error, no warning.
    let p = line(2, 10.0);
    let j = joint_path(1, [vec![0.0], vec![0.001]]);
    let kinds = vec![SampleKind::Cut; 2];
    let limits = JointRateLimits::uniform(1, 10.0, 100.0).unwrap();
    let (t, _) = time_and_check(&p, &j, &kinds, &[], &cut(50.0, 1000.0), &limits);
    assert!((t.duration() - 0.25).abs() < 1e-12, "{}", t.duration());
    assert!(t.warnings().is_empty());
    assert_eq!(t.rest_moves().len(), 1);
    assert!((t.rest_moves()[0].peak_rate * t.rest_moves()[0].length - 50.0).abs() < 1e-9);
    // A feed above sqrt(a·L) = 100 mm/s is out of reach.
    let path = TimingPath::new(&p, &j, &kinds, &[]).unwrap();
    match time_optimal(&path, &cut(200.0, 1000.0), &limits) {
        Err(TimingError::FeedUnreachable { reachable, .. }) => assert!((reachable - 100.0).abs() < 1e-9),
        other => panic!("{other:?}"),
    }
}

#[test]
fn the_null_space_method_with_a_nozzle_moves_the_wrist_at_the_repeated_corners() {
    // With a nozzle offset the null-space motion goes on where the path repeats a vertex (the
    // gain acts per sample): the tool stands while the joints move, timed rest to rest.
    use laserkin::kinematics::Pose;
    use laserkin::solve::solve;
    use laserkin::solvers::Method;
    let mut params = SolveParams::default_task();
    params.robot = params.robot.with_tool(Pose::from_translation(Vector3::new(30.0, 0.0, 0.0)));
    params.methods = vec![Method::Nullspace];
    params.methods_explicit = true;
    let spec = SolveSpec::new(params, &SizeLimits::default()).unwrap();
    let out = solve(&spec, &mut |_| Flow::Continue, None).unwrap();
    let joints = &out.result(Method::Nullspace).unwrap().joints;
    let positions: Vec<Vector3<f64>> = out.path.poses.iter().map(|p| p.translation).collect();
    let kinds = task_kinds(&out.path);
    let starts: Vec<usize> = out.path.segments.iter().map(|s| s.start).collect();
    let rests: Vec<Rest> = sharp_corners(&positions, &starts, MIN_CORNER_TURN).iter().map(|c| c.rest()).collect();
    let (t, f) = time_and_check(&positions, joints, &kinds, &rests, &arm_cut(), &arm_limits());
    eprintln!(
        "null space + nozzle: {:.6} s, {} joint motions at rest, figures {f:?}",
        t.duration(),
        t.rest_moves().iter().filter(|m| m.length == 0.0).count()
    );
    assert!(t.rest_moves().iter().any(|m| m.length == 0.0));
}

#[test]
fn a_drawn_job_pierces_with_its_dwell_and_cuts_its_lead_ins() {
    // One 20 × 10 mm rectangle as a job: approach, pierce (its dwell as samples), lead-in, cut,
    // lead-out, retract. The plan makes the pierce a rest with the path's dwell, the lead-in,
    // cut and lead-out cut samples, and the timing waits there with the laser at full power.
    use laserkin::kinematics::Pose;
    use laserkin::path::{
        Contour, JobContour, JobOptions, JobSpec, Lead, LeadKind, MoveKind, Sampling, Vertex, Workpiece,
    };
    use laserkin::solvers::Method;
    use laserkin::timing::plan::{TimingParams, TimingPlan, TimingSpec, sample_kinds};
    let rect = Contour::new(
        vec![
            Vertex::new(0.0, 0.0, 0.0),
            Vertex::new(20.0, 0.0, 0.0),
            Vertex::new(20.0, 10.0, 0.0),
            Vertex::new(0.0, 10.0, 0.0),
        ],
        10,
    )
    .unwrap();
    let contours = [JobContour::numbered(0, rect)];
    let options = JobOptions {
        kerf: 0.0,
        lead_in: Lead::new(LeadKind::Line, 2.0).unwrap(),
        lead_out: Lead::new(LeadKind::Line, 1.0).unwrap(),
        pierce_dwell: 0.3,
        sampling: Sampling::new(0.5, 0.05).unwrap(),
        approach_height: 5.0,
        workpiece: Workpiece::new(Pose::from_translation(Vector3::new(120.0, -5.0, -50.0))).unwrap(),
        dt: 0.01,
        order: None,
        max_points: 100_000,
        max_vertices: 1000,
    };
    let mut path = JobSpec::new(&contours, options).unwrap().build();
    let pierce = *path.moves.iter().find(|m| m.kind == MoveKind::Pierce).expect("a pierce move");
    let params = TimingParams {
        feed: 20.0,
        travel_speed: Some(60.0),
        tool_acceleration: Some(500.0),
        corner_tolerance: 0.0,
        min_power: 0.2,
        pierce_dwell: None,
        method: Method::ClosedLoop,
    };
    let spec = TimingSpec::new(params, &Robot::seed_arm()).unwrap();
    let plan = TimingPlan::new(&mut path, &spec);
    let kinds = sample_kinds(&path);
    for m in &path.moves {
        let want = if matches!(m.kind, MoveKind::Cut | MoveKind::LeadIn | MoveKind::LeadOut | MoveKind::Pierce) {
            SampleKind::Cut
        } else {
            SampleKind::Travel
        };
        assert!(kinds[m.start..m.start + m.len].iter().all(|k| *k == want), "{:?}", m.kind);
    }
    let dwell = pierce.len as f64 * path.dt;
    assert!(dwell >= 0.3 - 1e-12 && dwell < 0.3 + path.dt, "{dwell}");
    assert!(plan.rests().iter().any(|r| r.index() == pierce.start && (r.dwell() - dwell).abs() < 1e-12));
    // A synthetic joint path (joints proportional to the tool position) timed through the plan.
    let joints = joint_path(
        6,
        path.poses.iter().map(|p| {
            let t = p.translation;
            vec![t.x / 200.0, t.y / 200.0, t.z / 200.0, 0.0, 0.0, 0.0]
        }),
    );
    let timing = plan.time(&path, &joints, &spec).unwrap();
    let positions: Vec<Vector3<f64>> = path.poses.iter().map(|p| p.translation).collect();
    check(&positions, &joints, plan.kinds(), &timing, spec.cut(), spec.limits());
    assert_eq!(timing.dwells().len(), 1);
    assert!((timing.dwells()[0].duration - dwell).abs() < 1e-12);
    assert_eq!(timing.power()[timing.dwells()[0].index], 1.0);
    // Another method's row count: a diverged path is named.
    let short = joint_path(6, (0..3).map(|_| vec![0.0; 6]));
    assert_eq!(plan.time(&path, &short, &spec).unwrap_err().path, "timing_method");
}
