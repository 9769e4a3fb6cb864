//! toppra on the same joint paths and limits (bench/toppra/generate.py wrote the fixture): the
//! duration within 1 % of toppra's, or shorter with every limit holding (the checker asserts
//! the limits on every case).

use super::check;
use super::toppra::{Case, cases};

/// The largest finite-difference ratios of toppra's own samples (times from its speeds), for
/// the record: its constraints hold at its grid points on its spline, not between samples.
fn toppra_ratios(case: &Case) -> (f64, f64) {
    let n = case.positions.len();
    let mut t = vec![0.0; n];
    for i in 1..n {
        let ds = (case.positions[i] - case.positions[i - 1]).norm();
        t[i] = t[i - 1] + if ds > 1e-9 { 2.0 * ds / (case.toppra_speed[i] + case.toppra_speed[i - 1]) } else { 0.0 };
    }
    let keep: Vec<usize> = (0..n).filter(|&i| i == 0 || t[i] > t[i - 1]).collect();
    let (mut v, mut a) = (0.0f64, 0.0f64);
    for w in keep.windows(3) {
        let (i0, i1, i2) = (w[0], w[1], w[2]);
        for j in 0..case.joints.dof() {
            let q = |i: usize| case.joints.point(i)[j];
            let v0 = (q(i1) - q(i0)) / (t[i1] - t[i0]);
            let v1 = (q(i2) - q(i1)) / (t[i2] - t[i1]);
            v = v.max(v0.abs() / case.limits.velocity()[j]);
            a = a.max((2.0 * (v1 - v0) / (t[i2] - t[i0])).abs() / case.limits.acceleration()[j]);
        }
    }
    (v, a)
}

#[test]
fn durations_match_toppra_within_one_percent_or_are_shorter_with_every_limit_holding() {
    let cases = cases();
    assert_eq!(cases.len(), 4);
    for case in &cases {
        let t = case.time();
        let f = check(&case.positions, &case.joints, &case.kinds, &t, &case.cut, &case.limits);
        let diff = t.duration() / case.toppra_duration - 1.0;
        let max_speed_gap = t.speed().iter().zip(&case.toppra_speed).map(|(a, b)| (a - b).abs()).fold(0.0, f64::max);
        let (tv, tacc) = toppra_ratios(case);
        eprintln!(
            "{}: laserkin {:.6} s, toppra {:.6} s, {:+.4} %; largest speed gap {:.3} mm/s; laserkin's finite \
             differences reach {:.6} of the joint velocity and {:.6} of the joint acceleration limit, \
             toppra's {:.4} and {:.4}",
            case.name,
            t.duration(),
            case.toppra_duration,
            100.0 * diff,
            max_speed_gap,
            f.joint_velocity,
            f.joint_acceleration,
            tv,
            tacc
        );
        assert!(diff <= 0.01, "{}: {:+.3} % longer than toppra", case.name, 100.0 * diff);
    }
}
