//! The global method: its dynamic programme against brute force on small random graphs, and the
//! showcases of the rotation about the beam (the nozzle's manipulability, a joint 6 limit the
//! other methods break, a circle around the base, an impossible job), every configuration
//! checked by forward kinematics here.

use std::f64::consts::PI;

use laserkin::kinematics::pose::{angle_between, rot_z};
use laserkin::kinematics::{InverseKinematics, JointLimit, Pose, Robot};
use laserkin::path::{PointsPerSide, Polygon};
use laserkin::solve::{SizeLimits, SolveError, SolveOutcome, SolveParams, SolveSpec, solve};
use laserkin::solvers::global::{self, Edges, GlobalParams, cheapest_path};
use laserkin::solvers::{Control, Flow, Method, Problem, StepReport, Stopped};
use laserkin::warning::WarningCode;
use nalgebra::Vector3;
use rand::{Rng, SeedableRng};

#[path = "support/fk.rs"]
mod fk;
use fk::fk_errors;

fn nozzle() -> SolveParams {
    let mut s = SolveParams::default_task();
    s.robot = s.robot.with_tool(Pose::from_translation(Vector3::new(30.0, 0.0, 0.0)));
    s
}

fn try_run(params: &SolveParams) -> Result<SolveOutcome, SolveError> {
    let spec = SolveSpec::new(params.clone(), &SizeLimits::default()).unwrap();
    solve(&spec, &mut |_| Flow::Continue, None)
}

fn run(params: &SolveParams) -> SolveOutcome {
    try_run(params).unwrap()
}

fn with_methods(mut params: SolveParams, methods: &[Method]) -> SolveParams {
    params.methods = methods.to_vec();
    params.methods_explicit = true;
    params
}

fn limited(params: SolveParams, joint: usize, limit: JointLimit) -> SolveParams {
    let mut limits = params.robot.joint_limits().to_vec();
    limits[joint] = limit;
    SolveParams { robot: params.robot.clone().with_joint_limits(limits).unwrap(), ..params }
}

fn inside_limits(robot: &Robot, out: &SolveOutcome, m: Method) -> bool {
    out.result(m).unwrap().joints.iter().all(|q| robot.within_limits(q))
}

fn warned(out: &SolveOutcome, code: WarningCode, m: Method) -> bool {
    out.warnings.iter().any(|w| w.code == code && w.method == Some(m))
}

// --- the dynamic programme against brute force ---------------------------------------------

/// A layered graph with random edge costs, some edges missing.
struct Random {
    /// edge[layer][target][source]
    edge: Vec<Vec<Vec<Option<f64>>>>,
}

impl Edges for Random {
    fn sources(&self, layer: usize, target: usize, f: &mut dyn FnMut(usize, f64)) {
        for (s, c) in self.edge[layer][target].iter().enumerate() {
            if let Some(c) = c {
                f(s, *c);
            }
        }
    }
}

/// Every path through the layers, its cost if allowed.
fn brute_force(nodes: &[Vec<f64>], g: &Random) -> Option<f64> {
    fn go(layer: usize, at: usize, cost: f64, nodes: &[Vec<f64>], g: &Random, best: &mut Option<f64>) {
        if layer == nodes.len() {
            *best = Some(best.map_or(cost, |b: f64| b.min(cost)));
            return;
        }
        for t in 0..nodes[layer].len() {
            if !nodes[layer][t].is_finite() {
                continue;
            }
            let Some(e) = g.edge[layer][t][at] else { continue };
            go(layer + 1, t, cost + e + nodes[layer][t], nodes, g, best);
        }
    }
    let mut best = None;
    for s in 0..nodes[0].len() {
        if nodes[0][s].is_finite() {
            go(1, s, nodes[0][s], nodes, g, &mut best);
        }
    }
    best
}

#[test]
fn the_dynamic_programme_finds_the_brute_force_optimum() {
    let mut rng = rand::rngs::StdRng::seed_from_u64(14);
    let (mut feasible, mut infeasible) = (0, 0);
    for _ in 0..400 {
        let layers = rng.gen_range(1..=5);
        let width = rng.gen_range(1..=4);
        let nodes: Vec<Vec<f64>> = (0..layers)
            .map(|_| {
                (0..width).map(|_| if rng.gen_bool(0.15) { f64::INFINITY } else { rng.gen_range(0.0..3.0) }).collect()
            })
            .collect();
        let edge = (0..layers)
            .map(|_| {
                (0..width)
                    .map(|_| (0..width).map(|_| rng.gen_bool(0.7).then(|| rng.gen_range(0.0..2.0))).collect())
                    .collect()
            })
            .collect();
        let g = Random { edge };
        let mut seen = Vec::new();
        let got = cheapest_path(&nodes, &g, &mut |layer, best, reached| {
            seen.push(layer);
            // The cheapest accumulated cost of a layer is that of the cheapest path to it.
            let want = brute_force(&nodes[..layer + 1], &g);
            assert_eq!(best.is_some(), want.is_some());
            assert_eq!(reached > 0, want.is_some());
            if let (Some((c, _)), Some(w)) = (best, want) {
                assert!((c - w).abs() < 1e-12);
            }
            Ok(())
        })
        .unwrap();
        let want = brute_force(&nodes, &g);
        match (got, want) {
            (Ok((path, cost)), Some(best)) => {
                feasible += 1;
                assert!((cost - best).abs() < 1e-12, "{cost} vs brute force {best}");
                // The path returned has the cost returned.
                let mut total = nodes[0][path[0]];
                for l in 1..layers {
                    total += g.edge[l][path[l]][path[l - 1]].expect("an allowed edge") + nodes[l][path[l]];
                }
                assert!((total - cost).abs() < 1e-12);
                assert_eq!(seen, (0..layers).collect::<Vec<_>>(), "one progress report per layer");
            }
            (Err(first), None) => {
                infeasible += 1;
                // No path reaches layer `first`, but some path reaches every layer before it.
                assert!(brute_force(&nodes[..first + 1], &g).is_none());
                if first > 0 {
                    assert!(brute_force(&nodes[..first], &g).is_some());
                }
            }
            (got, want) => panic!("dynamic programme {got:?}, brute force {want:?}"),
        }
    }
    assert!(feasible > 100 && infeasible > 20, "{feasible} feasible, {infeasible} infeasible instances");
}

// --- showcases --------------------------------------------------------------------------------

#[test]
fn with_the_nozzle_global_beats_the_null_space_manipulability_at_full_accuracy() {
    let params = with_methods(nozzle(), &[Method::Nullspace, Method::Global]);
    let out = run(&params);
    let (g, ns) = (out.result(Method::Global).unwrap(), out.result(Method::Nullspace).unwrap());
    let (mg, mn) = (g.metrics.manipulability, ns.metrics.manipulability);
    assert!(mg.min >= mn.min && mg.mean >= mn.mean, "global {mg:?} vs nullspace {mn:?}");
    let (p, o) = fk_errors(&params.robot, &out, Method::Global);
    assert!(p <= 1e-9 && o <= 1e-9, "{p:e} mm, {o:e} rad");
    let report = g.global.as_ref().unwrap();
    assert!(!report.q6_only && report.first_infeasible.is_none());
    assert_eq!(report.angle.len(), out.path.len());
    assert_eq!(report.map.cost.len(), out.path.len());
    assert!(report.map.cost.iter().all(|row| row.len() == 72));
    // The reported angle is the rotation the joints reach: the tool x axis is the path pose's
    // turned by it about the beam.
    for (i, q) in g.joints.iter().enumerate().step_by(17) {
        let want = out.path.poses[i].rotation * rot_z(report.angle[i]);
        let got = params.robot.forward(q).rotation;
        assert!(angle_between(&got.column(0).into_owned(), &want.column(0).into_owned()) < 1e-9);
    }
    assert!(!warned(&out, WarningCode::GlobalQ6Only, Method::Global));
}

#[test]
fn a_joint_6_limit_the_other_methods_break_is_kept_by_global() {
    let params = limited(
        with_methods(nozzle(), &[Method::ClosedLoop, Method::Nullspace, Method::Global]),
        5,
        JointLimit { lower: -0.45, upper: 0.45 },
    );
    let out = run(&params);
    for m in [Method::ClosedLoop, Method::Nullspace] {
        assert!(warned(&out, WarningCode::JointLimit, m), "{m:?}: {:?}", out.warnings);
        assert!(!inside_limits(&params.robot, &out, m));
    }
    assert!(inside_limits(&params.robot, &out, Method::Global));
    assert!(!warned(&out, WarningCode::JointLimit, Method::Global), "{:?}", out.warnings);
    let (p, o) = fk_errors(&params.robot, &out, Method::Global);
    assert!(p <= 1e-9 && o <= 1e-9, "{p:e} mm, {o:e} rad");
}

/// A 24-gon of radius 150 mm around the base axis, 15 points per edge.
fn circle_around_the_base(params: SolveParams) -> SolveParams {
    let vertices = (0..24)
        .map(|k| {
            let t = k as f64 * 2.0 * PI / 24.0;
            [150.0 * t.cos(), 150.0 * t.sin()]
        })
        .collect();
    let mut params = params;
    params.path.polygon = Polygon::new(vertices, 1000).unwrap();
    params.path.points_per_side = PointsPerSide::Uniform(15);
    // Joint 1 turns a full turn around the base: give it two.
    limited(params, 0, JointLimit { lower: -2.0 * PI, upper: 2.0 * PI })
}

#[test]
fn a_circle_around_the_base_keeps_joint_6_in_half_a_turn() {
    let params = limited(
        circle_around_the_base(with_methods(SolveParams::default_task(), &[Method::Analytic, Method::Global])),
        5,
        JointLimit { lower: -PI / 2.0, upper: PI / 2.0 },
    );
    let out = run(&params);
    let analytic = out.result(Method::Analytic).unwrap();
    let q6: Vec<f64> = analytic.joints.iter().map(|q| q[5]).collect();
    let swing = q6.iter().copied().fold(f64::NEG_INFINITY, f64::max) - q6.iter().copied().fold(f64::INFINITY, f64::min);
    assert!(swing > 1.9 * PI, "the analytic rotation turns joint 6 by {swing} rad");
    assert!(warned(&out, WarningCode::JointLimit, Method::Analytic));
    assert!(inside_limits(&params.robot, &out, Method::Global), "{:?}", out.warnings);
    let (p, o) = fk_errors(&params.robot, &out, Method::Global);
    assert!(p <= 1e-9 && o <= 1e-9, "{p:e} mm, {o:e} rad");
    // Without a tool offset the rotation is q6 alone: said so.
    assert!(out.result(Method::Global).unwrap().global.as_ref().unwrap().q6_only);
    assert!(warned(&out, WarningCode::GlobalQ6Only, Method::Global));
}

#[test]
fn an_impossible_job_names_its_first_infeasible_point() {
    // q1 swings ±0.46 rad over the rectangle; the 30 mm nozzle turned about the beam moves the
    // wrist centre by 30 mm, down to about ±0.19 rad at the corners (q1 within ±0.2 is
    // feasible), not to −0.1: the path starts inside [−0.1, 0.6] and leaves it on edge 1.
    let params = limited(with_methods(nozzle(), &[Method::Global]), 0, JointLimit { lower: -0.1, upper: 0.6 });
    let points = match try_run(&params) {
        Err(SolveError::Unreachable(points)) => points,
        Err(e) => panic!("expected a 422, got {e:?}"),
        Ok(o) => panic!(
            "expected a 422, got {:?} {:?}",
            o.warnings,
            o.result(Method::Global).map(|r| r.joints.iter().map(|q| q[0]).fold(0.0f64, |a, b| a.max(b.abs())))
        ),
    };
    assert_eq!(points.len(), 1);
    let first = points[0].index;
    // Independently: a fine scan of the rotation (720 angles, every branch, every whole turn
    // of q1) finds q1 inside the limit at the point before, none at the point named.
    let spec = SolveSpec::new(params.clone(), &SizeLimits::default()).unwrap();
    let path = spec.path().build();
    let ik = InverseKinematics::new(&params.robot).unwrap();
    let has_q1_inside = |i: usize| {
        (0..720).any(|k| {
            let turn = rot_z(k as f64 * PI / 360.0);
            let pose = Pose::new(path.poses[i].rotation * turn, path.poses[i].translation);
            ik.solve_all(&pose).is_ok_and(|s| s.iter().any(|s| (-0.1..=0.6).contains(&s.q[0])))
        })
    };
    assert!(first > 0 && has_q1_inside(first - 1), "first infeasible {first}");
    assert!(!has_q1_inside(first), "point {first} has q1 within [−0.1, 0.6]");

    // Among several methods the others still answer, global is warned about.
    let params = with_methods(params, &[Method::ClosedLoop, Method::Global]);
    let out = run(&params);
    let g = out.result(Method::Global).unwrap();
    assert_eq!(g.global.as_ref().unwrap().first_infeasible, Some(first));
    assert!(warned(&out, WarningCode::GlobalInfeasible, Method::Global));
    assert_eq!(g.joints.len(), first);
    assert_eq!(out.result(Method::ClosedLoop).unwrap().joints.len(), out.path.len());
}

// --- threads -----------------------------------------------------------------------------------

/// What the global method gives on `params` with `threads` threads: the run, the report, and
/// the forward pass's per-point progress (index, cheapest cost's bits, nodes reached, joints'
/// bits).
type Traced = (laserkin::solvers::Run, global::GlobalReport, Vec<(usize, Option<u64>, Option<usize>, Vec<u64>)>);

fn global_with_threads(
    params: &SolveParams,
    angles: usize,
    threads: usize,
    deadline: Option<std::time::Instant>,
) -> Result<Traced, Stopped> {
    let spec = SolveSpec::new(params.clone(), &SizeLimits::default()).unwrap();
    let p = spec.params();
    let path = spec.path().build();
    let geometry = InverseKinematics::new(&p.robot).unwrap();
    let problem = Problem { robot: &p.robot, geometry: Some(&geometry), path: &path };
    let mut seen = Vec::new();
    let mut go = |r: &StepReport| {
        seen.push((
            r.index,
            r.global_cost.map(f64::to_bits),
            r.global_nodes,
            r.q.iter().map(|x| x.to_bits()).collect(),
        ));
        Flow::Continue
    };
    let g = GlobalParams { angles, ..GlobalParams::default() };
    let (run, report) = global::run_with_threads(
        &problem,
        &g,
        &p.closed_loop,
        &p.thresholds,
        &mut Control::new(&mut go, deadline),
        threads,
    )?;
    Ok((run, report, seen))
}

fn bits(run: &laserkin::solvers::Run) -> Vec<u64> {
    run.joints.iter().flatten().map(|x| x.to_bits()).collect()
}

#[test]
fn one_thread_and_several_give_the_same_result_bit_for_bit() {
    let circle = limited(circle_around_the_base(nozzle()), 5, JointLimit { lower: -PI, upper: PI });
    for (params, angles) in [(nozzle(), 12), (circle, 8)] {
        let (run1, report1, seen1) = global_with_threads(&params, angles, 1, None).unwrap();
        assert!(report1.first_infeasible.is_none() && run1.joints.len() > 100);
        assert_eq!(seen1.len(), run1.joints.len(), "one progress report per point");
        for threads in [2, 3] {
            let (run, report, seen) = global_with_threads(&params, angles, threads, None).unwrap();
            assert_eq!(bits(&run), bits(&run1), "{threads} threads");
            assert_eq!(run, run1);
            assert_eq!(report.total_cost.to_bits(), report1.total_cost.to_bits());
            assert_eq!(report, report1);
            assert_eq!(seen, seen1, "the forward pass's progress, {threads} threads");
        }
    }
}

#[test]
fn a_past_deadline_stops_every_thread_count() {
    let past = std::time::Instant::now();
    for threads in [1, 2] {
        let got = global_with_threads(&nozzle(), 12, threads, Some(past));
        assert!(matches!(got, Err(Stopped::Deadline)), "{threads} threads");
    }
}
