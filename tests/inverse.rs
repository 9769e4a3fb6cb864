//! The inverse of every catalogued arm and family against forward kinematics of the robot model
//! (an independent path: the DH chain, not the solver's own axes), the geometric meaning of the
//! labels, the singularity measures against the Jacobian's determinant, nearly ideal (perturbed)
//! arms, near-singular and unreachable poses, and the numerical inverse.

use std::f64::consts::PI;

use laserkin::kinematics::ik::{Family, Fit, SolverKind};
use laserkin::kinematics::inverse::same_modulo_turns;
use laserkin::kinematics::pose::rotation_angle;
use laserkin::kinematics::presets;
use laserkin::kinematics::{
    Configuration, DhLink, Elbow, InverseKinematics, Pose, Robot, Shoulder, Unreachable, Wrist,
};
use nalgebra::Vector3;
use proptest::prelude::*;

/// FK errors of q against a target by the robot's own model.
fn fk_errors(robot: &Robot, q: &[f64; 6], target: &Pose) -> (f64, f64) {
    let reached = robot.forward(q);
    (
        (reached.translation - target.translation).norm(),
        rotation_angle(&(target.rotation.transpose() * reached.rotation)),
    )
}

/// A deterministic stream of joint vectors in (−π, π)⁶.
fn configurations(seed: u64, n: usize) -> Vec<[f64; 6]> {
    let mut state = seed;
    let mut next = move || {
        state = state.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
        ((state >> 11) as f64 / (1u64 << 53) as f64) * 2.0 * PI - PI
    };
    (0..n).map(|_| std::array::from_fn(|_| next())).collect()
}

fn regular(ik: &InverseKinematics, q: &[f64; 6]) -> bool {
    let m = ik.singularity_at(q).unwrap();
    m.elbow > 1e-3 && m.shoulder > 1e-2 && m.wrist > 1e-3
}

/// Everything a round trip must satisfy at a regular configuration; returns the worst errors.
fn round_trip(robot: &Robot, ik: &InverseKinematics, q: &[f64; 6]) -> Result<(f64, f64), String> {
    let target = robot.forward(q);
    let sols = ik.solve_all(&target).map_err(|e| format!("{q:?}: {e}"))?;
    let (mut worst_p, mut worst_o) = (0.0f64, 0.0f64);
    for s in &sols {
        let (p, o) = fk_errors(robot, &s.q, &target);
        if p > 1e-9 || o > 1e-9 {
            return Err(format!("{q:?}: {s:?} reaches within {p:e} mm, {o:e} rad"));
        }
        if (s.position_error - p).abs() > 1e-10 || (s.orientation_error - o).abs() > 1e-10 {
            return Err(format!("reported errors {} {} vs {p} {o}", s.position_error, s.orientation_error));
        }
        worst_p = worst_p.max(p);
        worst_o = worst_o.max(o);
    }
    if !sols.iter().any(|s| same_modulo_turns(&s.q, q, 1e-7)) {
        return Err(format!("{q:?} not among {:?}", sols.iter().map(|s| s.q).collect::<Vec<_>>()));
    }
    // Arms with offsets (UR, KUKA, ABB, Fanuc) have 4 or 6 solutions at some poses: a branch
    // whose elbow cannot reach. The count is checked against the numerical inverse below.
    if sols.distinct != sols.len() || sols.continuum || sols.len() % 2 != 0 {
        return Err(format!("{q:?}: {} solutions, {} distinct", sols.len(), sols.distinct));
    }
    let mut labels: Vec<Configuration> = sols.iter().map(|s| s.configuration).collect();
    labels.sort_by_key(|c| format!("{c:?}"));
    labels.dedup();
    if labels.len() != sols.len() {
        return Err(format!("{q:?}: labels not distinct"));
    }
    for s in &sols {
        let one = ik.solve(&target, s.configuration).map_err(|e| e.to_string())?;
        if !same_modulo_turns(&one.q, &s.q, 1e-12) {
            return Err(format!("solve({:?}) = {:?}, solve_all has {:?}", s.configuration, one.q, s.q));
        }
        if s.degenerate.any() {
            return Err(format!("{q:?}: regular configuration flagged {:?}", s.degenerate));
        }
    }
    Ok((worst_p, worst_o))
}

#[test]
fn every_preset_round_trips_at_2000_configurations() {
    // The figures of the report: the worst FK error of any returned solution, per preset. One
    // thread per preset (the brute-force counts are most of the time; the presets are
    // independent), each reporting its failure.
    let all = presets::all();
    std::thread::scope(|scope| {
        let runs: Vec<_> = all.iter().map(|preset| scope.spawn(move || round_trip_preset(preset))).collect();
        for run in runs {
            if let Err(e) = run.join() {
                std::panic::resume_unwind(e);
            }
        }
    });
}

fn round_trip_preset(preset: &presets::Preset) {
    let robot = preset.robot();
    let ik = InverseKinematics::new(&robot).unwrap();
    assert_eq!(ik.solver(), SolverKind::ClosedForm);
    let (mut wp, mut wo, mut n, mut total, mut counted) = (0.0f64, 0.0f64, 0, 0, 0);
    let mut counts = [0usize; 9];
    for (k, q) in configurations(7, 2000).into_iter().enumerate() {
        if !regular(&ik, &q) {
            continue;
        }
        let (p, o) = round_trip(&robot, &ik, &q).unwrap_or_else(|e| panic!("{}: {e}", preset.id));
        wp = wp.max(p);
        wo = wo.max(o);
        n += 1;
        let sols = ik.solve_all(&robot.forward(&q)).unwrap();
        total += sols.len();
        counts[sols.len()] += 1;
        // The count against brute force: Newton's method from 96 starts finds no solution
        // the closed form missed.
        if k % 40 == 0 {
            let chain = ik.chain();
            let conv = laserkin::kinematics::ik::numeric::Convergence::refinement(chain.scale());
            let numeric = laserkin::kinematics::ik::numeric::solve_all(chain, &robot.forward(&q), &conv, 16);
            for x in &numeric {
                assert!(
                    sols.iter().any(|s| same_modulo_turns(&s.q, x, 1e-6)),
                    "{}: {q:?}: numeric {x:?} missing",
                    preset.id
                );
            }
            counted += 1;
        }
    }
    assert!(n > 1500, "{}: only {n} regular configurations", preset.id);
    assert!(counted > 30);
    eprintln!(
        "{:<18} {n} configurations, {total} solutions (poses with 8/6/4/2: {}/{}/{}/{}): max position error {wp:.1e} mm, orientation {wo:.1e} rad",
        preset.id, counts[8], counts[6], counts[4], counts[2]
    );
}

/// An arm of the intersecting-shoulder family: the seed's with a twisted elbow (axis 3 no
/// longer parallel to axis 2) and an elbow offset.
fn skew_elbow_arm() -> Robot {
    let mut links = laserkin::kinematics::dh::seed_dh();
    links[1] = DhLink::new(0.6, 100.0, 0.0, 0.2);
    links[2] = DhLink::new(std::f64::consts::FRAC_PI_2, 15.0, 0.0, 0.0);
    Robot::new(
        links,
        Pose::new(laserkin::kinematics::pose::rot_x(0.3), Vector3::new(5.0, 0.0, 40.0)),
        Pose::from_translation(Vector3::new(0.0, 10.0, 20.0)),
        None,
    )
    .unwrap()
}

#[test]
fn the_intersecting_shoulder_family_round_trips() {
    let robot = skew_elbow_arm();
    let ik = InverseKinematics::new(&robot).unwrap();
    assert_eq!(ik.family(), Some(Family::SphericalWristIntersecting), "{}", ik.classification().describe());
    let mut n = 0;
    for q in configurations(11, 1000) {
        if regular(&ik, &q) {
            round_trip(&robot, &ik, &q).unwrap();
            n += 1;
        }
    }
    assert!(n > 700, "{n}");
}

fn preset_and_q() -> impl Strategy<Value = (usize, [f64; 6])> {
    (0..presets::all().len(), prop::array::uniform6(-PI..PI))
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(400))]

    /// FK(IK(FK(q))) for random presets and configurations, base and tool moved.
    #[test]
    fn round_trip_with_base_and_tool(
        (i, q) in preset_and_q(),
        base in prop::array::uniform3(-0.5f64..0.5),
        tool in prop::array::uniform3(-50.0f64..50.0),
    ) {
        let p = &presets::all()[i];
        let base = Pose::new(laserkin::kinematics::pose::rot_z(base[0]) * laserkin::kinematics::pose::rot_x(base[1]), Vector3::new(base[2] * 100.0, 20.0, -30.0));
        let tool = Pose::new(laserkin::kinematics::pose::rot_x(0.4), Vector3::from(tool));
        let robot = Robot::new(p.links.clone(), base, tool, Some(p.joint_limits.clone())).unwrap();
        let ik = InverseKinematics::new(&robot).unwrap();
        prop_assume!(regular(&ik, &q));
        round_trip(&robot, &ik, &q).map_err(TestCaseError::fail)?;
    }

    /// The labels are the geometric signs of the families, computed here from the robot's own
    /// frames: shoulder σ_s = (W − p1)·(h1 × h2) against its sign at q = 0, elbow up when
    /// σ_e σ_s > 0 with σ_e = h2·((F − p3) × (p3 − p2)) (F the wrist point, or axis 4's point
    /// for three parallel axes), wrist positive when (h4 × h6)·h5 > 0.
    #[test]
    fn labels_are_the_geometric_signs((i, q) in preset_and_q()) {
        let p = &presets::all()[i];
        let robot = p.robot();
        let ik = InverseKinematics::new(&robot).unwrap();
        prop_assume!(regular(&ik, &q));
        let three_parallel = ik.family() == Some(Family::ThreeParallel);
        let signs = |q: &[f64; 6]| {
            let f = robot.frames(q);
            let z = |i: usize| f[i].rotation.column(2).into_owned();
            let o = |i: usize| f[i].translation;
            let nearest = |a: usize, b: usize| laserkin::kinematics::ik::classify::nearest_point(&[(z(a), o(a)), (z(b), o(b))]);
            let w = if three_parallel { nearest(4, 5) } else { nearest(3, 4) };
            let forearm_end = if three_parallel { o(3) } else { w };
            let sigma_s = (w - o(0)).dot(&z(0).cross(&z(1)));
            let sigma_e = z(1).dot(&(forearm_end - o(2)).cross(&(o(2) - o(1))));
            let sigma_w = z(3).cross(&z(5)).dot(&z(4));
            (sigma_s, sigma_e, sigma_w)
        };
        let front_sign = signs(&[0.0; 6]).0.signum();
        for s in &ik.solve_all(&robot.forward(&q)).unwrap() {
            let (ss, se, sw) = signs(&s.q);
            prop_assert_eq!(ss * front_sign > 0.0, s.configuration.shoulder == Shoulder::Front, "{}", p.id);
            prop_assert_eq!(se * ss > 0.0, s.configuration.elbow == Elbow::Up, "{}", p.id);
            prop_assert_eq!(sw > 0.0, s.configuration.wrist == Wrist::Positive, "{}", p.id);
        }
    }

    /// Where the closed form says the wrist branches are mirror images, the two of each
    /// shoulder and elbow have Jacobians (of the robot model, not the solver's axes) equal but
    /// for column 5's sign, hence the same manipulability and singularity measures.
    #[test]
    fn mirrored_wrist_branches_share_all_but_column_5s_sign((i, q) in preset_and_q()) {
        let p = &presets::all()[i];
        let robot = p.robot();
        let ik = InverseKinematics::new(&robot).unwrap();
        prop_assert_eq!(ik.mirrored_wrist(), !p.id.starts_with("ur"), "{}", p.id);
        prop_assume!(ik.mirrored_wrist() && regular(&ik, &q));
        let sols = ik.solve_all(&robot.forward(&q)).unwrap();
        let mut pairs = 0;
        for a in sols.iter().filter(|a| a.configuration.wrist == Wrist::Negative) {
            let twin = Configuration { wrist: Wrist::Positive, ..a.configuration };
            let Some(b) = sols.iter().find(|b| b.configuration == twin) else { continue };
            pairs += 1;
            let (ja, jb) = (robot.jacobian(&a.q), robot.jacobian(&b.q));
            let scale = ja.amax();
            for k in 0..6 {
                let sign = if k == 4 { -1.0 } else { 1.0 };
                prop_assert!((ja.column(k) - jb.column(k) * sign).amax() <= 1e-12 * scale, "{}: column {}", p.id, k + 1);
            }
            let (ma, mb) = (ik.singularity_at(&a.q).unwrap(), ik.singularity_at(&b.q).unwrap());
            let same = |x: f64, y: f64| (x - y).abs() <= 1e-12 * x.abs().max(1.0);
            prop_assert!(same(ma.elbow, mb.elbow) && same(ma.shoulder, mb.shoulder) && same(ma.wrist, mb.wrist), "{}: {:?} {:?}", p.id, ma, mb);
        }
        prop_assert!(pairs >= 1, "{}: no wrist pair", p.id);
    }

    /// The three measures are the factors of det J: their product over |det J| is a constant
    /// of the arm (here against the value at a fixed configuration).
    #[test]
    fn measures_factor_the_jacobian_determinant((i, q) in preset_and_q()) {
        let p = &presets::all()[i];
        let robot = p.robot();
        let ik = InverseKinematics::new(&robot).unwrap();
        let ratio = |q: &[f64; 6]| {
            let m = ik.singularity_at(q).unwrap();
            let det = robot.jacobian(q).fixed_columns::<6>(0).into_owned().determinant().abs();
            (m.elbow * m.shoulder * m.wrist, det)
        };
        let (m0, d0) = ratio(&[0.1, 0.7, -0.9, 0.4, 0.8, 0.3]);
        let (m, d) = ratio(&q);
        prop_assume!(m > 1e-3 * m0);
        prop_assert!((m / m0 - d / d0).abs() <= 1e-8 * (m / m0), "{}: {} vs {}", p.id, m / m0, d / d0);
    }
}

#[test]
fn the_seed_measures_are_todays() {
    // |cos θ3|, the wrist centre's distance from z0, |sin θ5| (the seed's closed-form measures).
    let robot = Robot::seed_arm();
    let ik = InverseKinematics::new(&robot).unwrap();
    for q in configurations(3, 200) {
        let m = ik.singularity_at(&q).unwrap();
        let (a2, d4) = (100.0, 100.0);
        assert!((m.elbow - q[2].cos().abs()).abs() < 1e-12);
        assert!((m.shoulder - (a2 * q[1].cos() + d4 * (q[1] + q[2]).sin()).abs()).abs() < 1e-10);
        assert!((m.wrist - q[4].sin().abs()).abs() < 1e-12);
    }
}

/// A preset with every DH number nudged as a calibration would (1e-4 rad, 0.05 mm).
fn perturbed(id: &str, k: u64) -> Robot {
    let p = presets::find(id).unwrap();
    let noise = configurations(k, 4);
    let links = p
        .links
        .iter()
        .enumerate()
        .map(|(i, l)| {
            let e = |j: usize| noise[(i * 4 + j) / 6][(i * 4 + j) % 6] / PI;
            DhLink::new(l.alpha() + 1e-4 * e(0), l.a() + 0.05 * e(1), l.d() + 0.05 * e(2), l.offset() + 1e-4 * e(3))
        })
        .collect();
    Robot::new(links, Pose::identity(), Pose::identity(), Some(p.joint_limits.clone())).unwrap()
}

#[test]
fn nearly_ideal_arms_are_refined_to_1e_12() {
    for id in ["puma560", "ur5e", "kuka_kr6_r900", "abb_irb6640"] {
        let robot = perturbed(id, 5);
        let ik = InverseKinematics::new(&robot).unwrap();
        assert_eq!(ik.classification().fit, Fit::Near, "{id}: {}", ik.classification().describe());
        assert!(ik.classification().residuals.iter().any(|r| r.value > 1e-6), "{id}: really perturbed");
        let mut n = 0;
        let mut worst = 0.0f64;
        for q in configurations(13, 200) {
            // Far enough from singularities that a 0.05 mm change of the arm cannot merge branches.
            let m = ik.singularity_at(&q).unwrap();
            if m.elbow < 0.05 || m.shoulder < 20.0 || m.wrist < 0.05 {
                continue;
            }
            let target = robot.forward(&q);
            let sols = ik.solve_all(&target).unwrap();
            for s in &sols {
                let (p, o) = fk_errors(&robot, &s.q, &target);
                // The solver refines to 1e-12 mm by its own forward kinematics (or to 4 ulps of
                // the arm's size where that is more: 2.7e-12 mm on the 3 m IRB 6640); the DH
                // model's forward kinematics rounds differently, by up to ~1e-12 mm more.
                let tolerance = laserkin::kinematics::ik::numeric::Convergence::refinement(ik.chain().scale()).position;
                let own = (ik.chain().forward(&s.q).translation - target.translation).norm();
                assert!(own <= tolerance && o <= 1e-12, "{id}: {own:e} mm {o:e} rad");
                assert!(p <= 1e-11, "{id}: {p:e} mm by the DH model");
                worst = worst.max(p);
            }
            assert!(sols.iter().any(|s| same_modulo_turns(&s.q, &q, 1e-7)), "{id}: {q:?} not found");
            assert_eq!(sols.distinct, sols.len(), "{id}: {q:?}");
            n += 1;
        }
        assert!(n > 50, "{id}: {n}");
        eprintln!("{id:<18} perturbed: {n} configurations, max position error after refinement {worst:.1e} mm");
        // The analytic path method's per-branch entry point refines too.
        let q = [0.2, 0.3, -0.4, 0.5, 0.6, 0.7];
        let target = robot.forward(&q);
        let c =
            ik.solve_all(&target).unwrap().iter().find(|s| same_modulo_turns(&s.q, &q, 1e-7)).unwrap().configuration;
        let (qq, _) = ik.solve_unverified(&target, c).unwrap();
        assert!(fk_errors(&robot, &qq, &target).0 <= 1e-11, "{id}");
    }
}

#[test]
fn near_singular_poses_stay_within_1e_9() {
    // Close to each singularity, where the subproblems' square roots lose digits: every
    // returned solution still reaches the pose (refined where the closed form alone is short).
    for preset in presets::all() {
        let robot = preset.robot();
        let ik = InverseKinematics::new(&robot).unwrap();
        for base in configurations(17, 30) {
            for (joint, eps) in [(4usize, 1e-7), (4, 1e-4), (2, 1e-6)] {
                let mut q = base;
                // Wrist: bend of joint 5 near zero relative to its aligned position; elbow: q3
                // near outstretched — found by bisection on the measure.
                if joint == 4 {
                    q[4] = aligned(&ik, q, 4, |m| m.wrist) + eps;
                } else {
                    q[2] = aligned(&ik, q, 2, |m| m.elbow) + eps;
                }
                let target = robot.forward(&q);
                let Ok(sols) = ik.solve_all(&target) else { continue };
                for s in &sols {
                    let (p, o) = fk_errors(&robot, &s.q, &target);
                    assert!(p <= 1e-9 && o <= 1e-9, "{} near joint {joint} singular ({eps}): {p:e} {o:e}", preset.id);
                }
                assert!(sols.iter().any(|s| same_modulo_turns(&s.q, &q, 1e-4)), "{} {q:?}", preset.id);
            }
        }
    }
}

/// The value of joint `j` near q[j] where `measure` vanishes (scan, then bisection).
fn aligned(
    ik: &InverseKinematics,
    q: [f64; 6],
    j: usize,
    measure: impl Fn(&laserkin::kinematics::SingularityMeasures) -> f64,
) -> f64 {
    let signed = |v: f64| {
        let mut x = q;
        x[j] = v;
        // The measure is |σ|: recover a sign from the shape near its zero by finite steps.
        measure(&ik.singularity_at(&x).unwrap())
    };
    // Minimise |σ| over a fine scan of the joint, then refine by golden-section search.
    let (mut best, mut best_v) = (0.0, f64::INFINITY);
    for k in 0..720 {
        let v = -PI + k as f64 * PI / 360.0;
        let m = signed(v);
        if m < best_v {
            best_v = m;
            best = v;
        }
    }
    let (mut lo, mut hi) = (best - PI / 360.0, best + PI / 360.0);
    for _ in 0..100 {
        let (a, b) = (lo + (hi - lo) * 0.382, lo + (hi - lo) * 0.618);
        if signed(a) < signed(b) { hi = b } else { lo = a }
    }
    0.5 * (lo + hi)
}

#[test]
fn singular_poses_are_flagged_and_counted() {
    let robot = Robot::seed_arm();
    let ik = InverseKinematics::new(&robot).unwrap();
    // Wrist singular: θ5 = 0, a continuum (θ4 + θ6 only); four distinct representatives.
    let sols = ik.solve_all(&robot.forward(&[0.3, 0.5, 0.4, 0.2, 0.0, -0.3])).unwrap();
    assert!(sols.continuum);
    assert!(sols.iter().filter(|s| s.degenerate.wrist).count() >= 2);
    // Elbow outstretched: up and down coincide — 4 distinct of 8.
    let sols = ik.solve_all(&robot.forward(&[0.3, 0.5, PI / 2.0, 0.2, 0.9, -0.3])).unwrap();
    assert_eq!(sols.len(), 8);
    assert_eq!(sols.distinct, 4);
    assert!(sols.iter().all(|s| s.degenerate.elbow));
    assert!(!sols.continuum);
}

#[test]
fn unreachable_poses_are_rejected_with_a_reason() {
    let down = laserkin::kinematics::pose::rot_x(PI);
    for preset in presets::all() {
        let robot = preset.robot();
        let ik = InverseKinematics::new(&robot).unwrap();
        let far = Pose::new(down, Vector3::new(5000.0, 0.0, 0.0));
        let e = ik.solve_all(&far).unwrap_err();
        assert!(matches!(e, Unreachable::TooFar { .. }), "{}: {e}", preset.id);
        assert!(ik.reachability(&far).is_err());
    }
    // The Puma's shoulder offset (150 mm along axis 2) keeps the wrist centre off axis 1.
    let robot = presets::find("puma560").unwrap().robot();
    let ik = InverseKinematics::new(&robot).unwrap();
    let on_axis = Pose::new(down, Vector3::new(0.0, 0.0, 600.0));
    let e = ik.solve_all(&on_axis).unwrap_err();
    assert!(matches!(e, Unreachable::Shoulder { .. }), "{e}");
    assert!(e.to_string().contains("axis 1"), "{e}");
}

/// An arm outside every family: the seed's with a 15 mm wrist offset (axes 4, 5, 6 do not meet).
fn offset_wrist_arm() -> Robot {
    let mut links = laserkin::kinematics::dh::seed_dh();
    links[4] = DhLink::new(links[4].alpha(), 15.0, 0.0, 0.0);
    Robot::new(links, Pose::identity(), Pose::identity(), None).unwrap()
}

#[test]
fn arms_outside_the_families_get_the_numerical_inverse() {
    let robot = offset_wrist_arm();
    let ik = InverseKinematics::new(&robot).unwrap();
    assert_eq!(ik.family(), None);
    assert_eq!(ik.solver(), SolverKind::Numeric);
    for q in [[0.3, 0.8, 0.4, -0.6, -1.1, 0.7], [-1.0, 0.2, 1.2, 0.5, 0.9, -2.0]] {
        let target = robot.forward(&q);
        let sols = ik.solve_all(&target).unwrap();
        assert_eq!(sols.solver, SolverKind::Numeric);
        assert!(sols.len() >= 2, "{}", sols.len());
        for s in &sols {
            let (p, o) = fk_errors(&robot, &s.q, &target);
            assert!(p <= 1e-9 && o <= 1e-9);
        }
        for (i, a) in sols.iter().enumerate() {
            for b in &sols.as_slice()[i + 1..] {
                assert!(!same_modulo_turns(&a.q, &b.q, 1e-6), "deduplicated");
            }
        }
        assert!(sols.iter().any(|s| same_modulo_turns(&s.q, &q, 1e-7)), "{q:?}");
    }
}

#[test]
fn a_reused_branch_buffer_solves_as_a_fresh_one() {
    // The analytic method keeps one buffer for the whole path: what earlier poses left in it
    // changes nothing, to the bit, in every branch of every preset.
    use laserkin::kinematics::ik::families::Branch;
    for preset in presets::all() {
        let robot = preset.robot();
        let ik = InverseKinematics::new(&robot).unwrap();
        let mut branches = [Branch::default(); 8];
        for q in configurations(23, 40) {
            let target = robot.forward(&q);
            let Ok(all) = ik.solve_all(&target) else { continue };
            for s in all.iter() {
                let fresh = ik.solve_unverified(&target, s.configuration);
                let reused = ik.solve_unverified_into(&target, s.configuration, &mut branches);
                let bits = |r: &Result<([f64; 6], _), _>| r.as_ref().ok().map(|(q, d)| (q.map(f64::to_bits), *d));
                assert_eq!(bits(&reused), bits(&fresh), "{}: {q:?} {:?}", preset.id, s.configuration);
            }
        }
    }
}
