//! The kinematics core against independent references: Robotics Toolbox for Python (the
//! fixtures), FK round trips of the closed form, and central differences.

use std::f64::consts::PI;

use approx::assert_relative_eq;
use laserkin::kinematics::inverse::same_modulo_turns;
use laserkin::kinematics::manipulability::{full_manipulability, task_manipulability};
use laserkin::kinematics::pose::{rot_x, rot_z};
use laserkin::kinematics::{
    BeamTask, Configuration, DhLink, Elbow, InverseKinematics, Pose, Robot, Shoulder, Unreachable, Wrist,
};
use nalgebra::{Matrix3, Vector3};
use proptest::prelude::*;
use serde_json::Value;

fn fixture_cases() -> Vec<Value> {
    let text =
        std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/tests/fixtures/reference_fk_jacobian.json"))
            .unwrap();
    let v: Value = serde_json::from_str(&text).unwrap();
    v["cases"].as_array().unwrap().clone()
}

fn as_vec(v: &Value) -> Vec<f64> {
    v.as_array().unwrap().iter().map(|x| x.as_f64().unwrap()).collect()
}

#[test]
fn forward_kinematics_jacobian_and_manipulability_match_robotics_toolbox() {
    let robot = Robot::seed_arm();
    let task = BeamTask::vertical();
    let cases = fixture_cases();
    assert_eq!(cases.len(), 20);
    for (n, case) in cases.iter().enumerate() {
        let q = as_vec(&case["q"]);
        let pose = robot.forward(&q).to_rows();
        for r in 0..4 {
            let want = as_vec(&case["pose"][r]);
            for c in 0..4 {
                assert!((pose[r][c] - want[c]).abs() <= 1e-9, "case {n} pose[{r}][{c}]: {} vs {}", pose[r][c], want[c]);
            }
        }
        let j = robot.jacobian(&q);
        for r in 0..6 {
            let want = as_vec(&case["jacobian"][r]);
            for c in 0..6 {
                assert!((j[(r, c)] - want[c]).abs() <= 1e-9, "case {n} J[{r}][{c}]: {} vs {}", j[(r, c)], want[c]);
            }
        }
        // Manipulability is ~1e5 mm³: 1e-9 relative (an absolute 1e-9 would ask for 1e-15
        // relative agreement between two different determinant routines).
        let full = case["manipulability_6x6"].as_f64().unwrap();
        let five = case["manipulability_5x6"].as_f64().unwrap();
        assert_relative_eq!(full_manipulability(&j), full, max_relative = 1e-9, epsilon = 1e-9);
        assert_relative_eq!(task_manipulability(&task.task_jacobian(&j)), five, max_relative = 1e-9, epsilon = 1e-9);
    }
}

#[test]
fn fixture_copy_matches_shared_when_present() {
    // The repo carries a copy so a clone is self-contained; when shared/ sits beside it (the
    // developers' machines and CI), the copy must not have drifted.
    let shared = concat!(env!("CARGO_MANIFEST_DIR"), "/../shared/fixtures/reference_fk_jacobian.json");
    if let Ok(original) = std::fs::read(shared) {
        let copy =
            std::fs::read(concat!(env!("CARGO_MANIFEST_DIR"), "/tests/fixtures/reference_fk_jacobian.json")).unwrap();
        assert_eq!(original, copy);
    }
}

/// Joint values away from the singular sets, so that the 8 branches are distinct.
fn regular_q() -> impl Strategy<Value = [f64; 6]> {
    prop::array::uniform6(-PI..PI).prop_filter("away from singularities", |q| {
        let g = InverseKinematics::new(&Robot::seed_arm()).unwrap();
        let s = g.singularity_at(q).unwrap();
        s.elbow > 1e-3 && s.shoulder > 1e-2 && s.wrist > 1e-3
    })
}

fn tool_offset_robot() -> Robot {
    let tool = Pose::new(rot_z(0.4) * rot_x(0.2), Vector3::new(30.0, -5.0, 12.0));
    let base = Pose::new(rot_z(-0.7), Vector3::new(10.0, 20.0, 300.0));
    let mut links = laserkin::kinematics::dh::seed_dh();
    links[1] = DhLink::new(links[1].alpha(), links[1].a(), links[1].d(), 0.3);
    links[4] = DhLink::new(links[4].alpha(), links[4].a(), links[4].d(), -0.5);
    links[0] = DhLink::new(links[0].alpha(), links[0].a(), 80.0, 0.0);
    Robot::new(links, base, tool, None).unwrap()
}

fn check_round_trip(robot: &Robot, q: &[f64; 6]) -> Result<(), TestCaseError> {
    let g = InverseKinematics::new(robot).unwrap();
    let target = robot.forward(q);
    let sols = g.solve_all(&target).unwrap();
    prop_assert_eq!(sols.len(), 8);
    for s in &sols {
        let reached = robot.forward(&s.q);
        prop_assert!((reached.translation - target.translation).norm() <= 1e-9, "{:?}", s);
        prop_assert!(
            laserkin::kinematics::pose::rotation_angle(&(target.rotation.transpose() * reached.rotation)) <= 1e-9
        );
        prop_assert!(s.position_error <= 1e-9 && s.orientation_error <= 1e-9);
        prop_assert!(!s.degenerate.any());
    }
    prop_assert!(sols.iter().any(|s| same_modulo_turns(&s.q, q, 1e-7)), "original q not among the branches: {:?}", q);
    // The 8 branches are 8 different configurations.
    for (i, a) in sols.iter().enumerate() {
        for b in &sols.as_slice()[i + 1..] {
            prop_assert!(!same_modulo_turns(&a.q, &b.q, 1e-7));
        }
    }
    Ok(())
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(500))]

    #[test]
    fn closed_form_round_trip_every_branch(q in regular_q()) {
        check_round_trip(&Robot::seed_arm(), &q)?;
    }

    #[test]
    fn closed_form_round_trip_with_base_tool_offsets(q in regular_q()) {
        check_round_trip(&tool_offset_robot(), &q)?;
    }

    #[test]
    fn branch_labels_are_geometric(q in regular_q()) {
        let robot = Robot::seed_arm();
        let g = InverseKinematics::new(&robot).unwrap();
        for s in g.solve_all(&robot.forward(&q)).unwrap().iter() {
            let frames = robot.frames(&s.q);
            let (shoulder, elbow, wrist) = (frames[1].translation, frames[2].translation, frames[4].translation);
            // Elbow above the shoulder–wrist line: the perpendicular offset points up.
            let u = (wrist - shoulder).normalize();
            let off = (elbow - shoulder) - u * u.dot(&(elbow - shoulder));
            prop_assert_eq!(off.z > 0.0, s.configuration.elbow == Elbow::Up);
            // Front: the wrist centre lies on the side x1 points to.
            prop_assert_eq!(frames[1].rotation.column(0).dot(&wrist) > 0.0, s.configuration.shoulder == Shoulder::Front);
            prop_assert_eq!(s.q[4].sin() > 0.0, s.configuration.wrist == Wrist::Positive);
        }
    }

    #[test]
    fn single_branch_solve_equals_its_entry_in_solve_all(q in regular_q()) {
        let robot = tool_offset_robot();
        let g = InverseKinematics::new(&robot).unwrap();
        let target = robot.forward(&q);
        let all = g.solve_all(&target).unwrap();
        for c in Configuration::all() {
            let one = g.solve(&target, c).unwrap();
            let same = all.iter().find(|s| s.configuration == c).unwrap();
            prop_assert_eq!(one.q, same.q);
        }
    }

    #[test]
    fn analytic_gradient_equals_central_differences(q in regular_q(), bx in -1.0f64..1.0, by in -1.0f64..1.0) {
        for robot in [Robot::seed_arm(), tool_offset_robot()] {
            // Near a singularity of the robot under test (its offsets move them away from
            // regular_q's filter) the reference is what fails: central differences of a w near
            // zero are dominated by rounding for small h and by truncation for large h.
            let s = InverseKinematics::new(&robot).unwrap().singularity_at(&q).unwrap();
            if s.elbow < 0.02 || s.shoulder < 20.0 || s.wrist < 0.02 {
                continue;
            }
            for task in [BeamTask::vertical(), BeamTask::new(Vector3::new(bx, by, -1.0))] {
                let (w, analytic) = robot.task_manipulability_gradient(&q, &task);
                // The reference is Richardson's extrapolation of central differences at h and h/2:
                // its truncation error is O(h⁴) instead of O(h²). Plain central differences at
                // h = 1e-5 were off by 8e-6·|∇w| near a wrist singularity (q5 = 3.115, where the
                // third derivative is large), and h = 1e-6 let the rounding of w reach
                // 1.2e-6·|∇w| with a tilted beam (tests/kinematics.proptest-regressions keeps the
                // cases found).
                let h = 1e-4;
                let coarse = robot.task_manipulability_gradient_numeric(&q, &task, h);
                let fine = robot.task_manipulability_gradient_numeric(&q, &task, h / 2.0);
                let numeric = (fine * 4.0 - coarse) / 3.0;
                let scale = analytic.amax().max(w).max(1.0);
                prop_assert!((&analytic - &numeric).amax() <= 1e-6 * scale, "analytic {} numeric {}", analytic, numeric);
            }
        }
    }

    #[test]
    fn vertical_beam_task_jacobian_is_first_five_rows(q in prop::array::uniform6(-PI..PI)) {
        let j = Robot::seed_arm().jacobian(&q);
        let jt = BeamTask::vertical().task_jacobian(&j);
        prop_assert_eq!(jt, j.fixed_rows::<5>(0).into_owned());
    }

    #[test]
    fn jacobian_equals_finite_differences_of_forward(q in prop::array::uniform6(-PI..PI)) {
        // Linear rows: ∂p/∂q by central differences. Angular rows: the axial vector of
        // (∂R/∂q) Rᵀ.
        let robot = tool_offset_robot();
        let j = robot.jacobian(&q);
        let h = 1e-6;
        for k in 0..6 {
            let (mut qp, mut qm) = (q, q);
            qp[k] += h;
            qm[k] -= h;
            let (tp, tm, t0) = (robot.forward(&qp), robot.forward(&qm), robot.forward(&q));
            let dp = (tp.translation - tm.translation) / (2.0 * h);
            let dr: Matrix3<f64> = (tp.rotation - tm.rotation) / (2.0 * h) * t0.rotation.transpose();
            let w = Vector3::new(dr[(2, 1)], dr[(0, 2)], dr[(1, 0)]);
            for r in 0..3 {
                prop_assert!((dp[r] - j[(r, k)]).abs() < 1e-5);
                prop_assert!((w[r] - j[(r + 3, k)]).abs() < 1e-7);
            }
        }
    }
}

#[test]
fn seed_task_null_space_is_q6_alone_and_manipulability_does_not_depend_on_it() {
    // with the tool on the z6 axis and the beam vertical, the task Jacobian's 6th
    // column is exactly zero, so its null space is q6, and w does not depend on q6.
    let robot = Robot::seed_arm();
    let g = InverseKinematics::new(&robot).unwrap();
    let task = BeamTask::vertical();
    for (x, y) in [(100.0, 50.0), (160.0, 50.0), (160.0, -50.0), (100.0, -50.0), (130.0, 0.0)] {
        for z in [-50.0, -20.0] {
            let target = Pose::new(rot_x(PI), Vector3::new(x, y, z));
            let s = g.solve(&target, Configuration::default()).unwrap();
            let jt = task.task_jacobian(&robot.jacobian(&s.q));
            // Zero up to the rounding of p_e − o_5 = d6·z6 (≈1e-14 mm).
            for r in 0..5 {
                assert!(jt[(r, 5)].abs() <= 1e-12, "row {r} of column 6 at ({x}, {y}, {z}): {}", jt[(r, 5)]);
            }
            let (w, grad) = robot.task_manipulability_gradient(&s.q, &task);
            assert!(w > 1.0);
            // The null-space basis is e6; the projected gradient is its 6th component.
            assert!(grad[5].abs() <= 1e-9 * grad.amax().max(1.0), "∂w/∂q6 = {}", grad[5]);
            let numeric = robot.task_manipulability_gradient_numeric(&s.q, &task, 1e-5);
            assert!(numeric[5].abs() <= 1e-6, "numeric ∂w/∂q6 = {}", numeric[5]);
            assert!(grad.rows(0, 5).amax() > 1.0, "the other components act");
        }
    }
    // With the 30 mm nozzle offset the 6th column is no longer zero: the redundancy is real.
    let robot = Robot::seed_arm().with_tool(Pose::from_translation(Vector3::new(30.0, 0.0, 0.0)));
    let g = InverseKinematics::new(&robot).unwrap();
    let s = g.solve(&Pose::new(rot_x(PI), Vector3::new(100.0, 50.0, -50.0)), Configuration::default()).unwrap();
    let jt = task.task_jacobian(&robot.jacobian(&s.q));
    assert!(jt.column(5).norm() > 1.0);
}

#[test]
fn unreachable_and_unsupported_are_typed() {
    let robot = Robot::seed_arm();
    let g = InverseKinematics::new(&robot).unwrap();
    let far = Pose::new(rot_x(PI), Vector3::new(400.0, 0.0, 0.0));
    assert!(matches!(g.solve_all(&far), Err(Unreachable::TooFar { .. })));
    // a2 = d4 = 100: the core is a point; a wrist centre at the shoulder is reachable (folded).
    let mut links = laserkin::kinematics::dh::seed_dh();
    links[3] = DhLink::new(links[3].alpha(), 0.0, 40.0, 0.0);
    let short = Robot::new(links, Pose::identity(), Pose::identity(), None).unwrap();
    let gs = InverseKinematics::new(&short).unwrap();
    let near = Pose::new(rot_x(PI), Vector3::new(10.0, 0.0, -50.0)); // wrist centre 10 mm from shoulder
    assert!(matches!(gs.solve_all(&near), Err(Unreachable::TooClose { .. })));

    // An elbow offset (a3 = 5 mm, as the Puma's) keeps the arm in its family; a wrist offset
    // (a5 = 15 mm) takes it out: axes 4, 5, 6 no longer meet.
    let mut links = laserkin::kinematics::dh::seed_dh();
    links[2] = DhLink::new(links[2].alpha(), 5.0, 0.0, 0.0);
    let offset = Robot::new(links, Pose::identity(), Pose::identity(), None).unwrap();
    assert!(InverseKinematics::new(&offset).unwrap().unsupported().is_none());
    let mut links = laserkin::kinematics::dh::seed_dh();
    links[4] = DhLink::new(links[4].alpha(), 15.0, 0.0, 0.0);
    let other = Robot::new(links, Pose::identity(), Pose::identity(), None).unwrap();
    let e = InverseKinematics::new(&other).unwrap().unsupported().unwrap();
    assert!(e.reason.contains("axes 4, 5, 6 meet in a point"), "{}", e.reason);
    let seven = Robot::new(
        laserkin::kinematics::dh::seed_dh().into_iter().chain([DhLink::new(0.0, 1.0, 0.0, 0.0)]).collect(),
        Pose::identity(),
        Pose::identity(),
        None,
    )
    .unwrap();
    assert!(InverseKinematics::new(&seven).is_err());
}

#[test]
fn degenerate_poses_return_valid_flagged_representatives() {
    let robot = Robot::seed_arm();
    let g = InverseKinematics::new(&robot).unwrap();
    let cases: [([f64; 6], &str); 3] = [
        ([0.3, 0.5, 0.4, 0.2, 0.0, -0.3], "wrist"),          // θ5 = 0
        ([0.3, 0.5, PI / 2.0, 0.2, 0.9, -0.3], "elbow"),     // outstretched
        ([0.3, 0.75 * PI, 0.0, 0.2, 0.9, -0.3], "shoulder"), // a2 cos θ2 + d4 sin(θ2 + θ3) = 0
    ];
    for (q, which) in cases {
        let target = robot.forward(&q);
        let sols = g.solve_all(&target).unwrap();
        assert_eq!(sols.len(), 8);
        for s in &sols {
            assert!(s.position_error <= 1e-9 && s.orientation_error <= 1e-7, "{which}: {s:?}");
        }
        let flagged = sols
            .iter()
            .filter(|s| match which {
                "wrist" => s.degenerate.wrist,
                "elbow" => s.degenerate.elbow,
                _ => s.degenerate.shoulder,
            })
            .count();
        // Elbow and shoulder degeneracies depend on the wrist centre only: every branch has them.
        // A wrist degeneracy belongs to an arm branch: at least the two wrist branches of q's arm.
        match which {
            "wrist" => assert!(flagged >= 2, "{which}: {flagged} flagged"),
            _ => assert_eq!(flagged, 8, "{which}"),
        }
        // On the z0 axis q1 is arbitrary (the representative has q1 = 0): q's own arm branch is
        // then one of a continuum, not necessarily returned.
        if which != "shoulder" {
            assert!(
                sols.iter().any(|s| same_modulo_turns(&s.q[..3], &q[..3], 1e-6)),
                "{which}: q's arm branch missing"
            );
        }
    }
}

#[test]
fn singularity_measures_match_the_geometry() {
    let robot = Robot::seed_arm();
    let g = InverseKinematics::new(&robot).unwrap();
    let mut rng_state = 12345u64;
    let mut next = || {
        rng_state = rng_state.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
        ((rng_state >> 11) as f64 / (1u64 << 53) as f64) * 2.0 * PI - PI
    };
    for _ in 0..200 {
        let q: [f64; 6] = std::array::from_fn(|_| next());
        let m = g.singularity_at(&q).unwrap();
        let f = robot.frames(&q);
        let (o1, o2, pw) = (f[1].translation, f[2].translation, f[4].translation);
        let upper = (o2 - o1).normalize();
        let fore = (pw - o2).normalize();
        assert_relative_eq!(m.elbow, upper.cross(&fore).norm(), epsilon = 1e-12);
        assert_relative_eq!(m.shoulder, pw.x.hypot(pw.y), epsilon = 1e-10);
        // Wrist: z3, z4, z5 coplanar ⇔ |z3 × z5| = |sin θ5|.
        let (z3, z5) = (f[3].rotation.column(2).into_owned(), f[5].rotation.column(2).into_owned());
        assert_relative_eq!(m.wrist, z3.cross(&z5).norm(), epsilon = 1e-12);
    }
}

#[test]
fn jacobian_terms_rebuild_the_jacobian_and_differentiate_it() {
    let robot = tool_offset_robot();
    let q = [0.3, -0.2, 1.1, 0.4, -0.9, 2.0];
    let terms = robot.jacobian_terms(&q);
    assert_eq!(terms.tool, robot.forward(&q));
    assert!((terms.jacobian() - robot.jacobian(&q)).amax() < 1e-12);
    // ∂J_c/∂q_k against central differences of the Jacobian.
    let h = 1e-6;
    for k in 0..6 {
        let (mut plus, mut minus) = (q, q);
        plus[k] += h;
        minus[k] -= h;
        let numeric = (robot.jacobian(&plus) - robot.jacobian(&minus)) / (2.0 * h);
        for c in 0..6 {
            let (linear, angular) = terms.column_derivative(c, k);
            let want = numeric.column(c);
            assert!((linear - want.fixed_rows::<3>(0)).amax() < 1e-6, "∂J_{c}/∂q_{k} linear");
            assert!((angular - want.fixed_rows::<3>(3)).amax() < 1e-9, "∂J_{c}/∂q_{k} angular");
        }
    }
}
