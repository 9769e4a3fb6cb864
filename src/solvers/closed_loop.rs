//! Closed-loop inverse kinematics (CLIK) — the fast answer to the seed's per-point `ikcon`
//! (§5.2.2, 8.6 s for 300 points):
//!
//! q_{i+1} = q_i + dt·J⁺(q_i)·(v_{i→i+1} + K·e_i)
//!
//! with e_i the task error of pose i at q_i and v the feed-forward from pose i to i+1 (using
//! the error of i+1 instead is the classic off-by-one that doubles the error). K·dt must lie in
//! (0, 2) for the discrete error dynamics e ← (1 − K·dt)·e to contract. J⁺ is damped near
//! singularities. With `refine`, each point is then corrected by Newton steps
//! q ← q + J⁺(q)·e(q) until the error is below `tolerance` — quadratic convergence, so one or two
//! steps reach machine precision.
//!
//! The null-space method is this loop plus a joint velocity in the null space of J
//! ([`Secondary`]); the refinement steps J⁺e are minimum-norm and so leave that motion alone.

use nalgebra::{DVector, Matrix5xX, Matrix6xX, Vector5};

use super::differential::{Damping, PseudoInverse, feed_forward, task_error};
use super::{Control, JointPath, Method, Note, Outcome, PerStep, Problem, Run, StepReport, Stopped};
use crate::kinematics::{BeamTask, Pose, Robot};

/// Parameters of the closed-loop method.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ClosedLoopParams {
    /// Error feedback gain K, 1/s; K·dt in (0, 2).
    pub gain: f64,
    /// Whether to refine every point by Newton steps.
    pub refine: bool,
    /// Refinement stops when the position error (mm) and the beam angle error (rad) are both
    /// at most this.
    pub tolerance: f64,
    /// Most Newton steps per point.
    pub max_iterations: usize,
}

impl Default for ClosedLoopParams {
    /// K = 50/s (K·dt = 0.5 at the default dt = 0.01 s), refinement to 1e-12, 20 steps at most.
    fn default() -> Self {
        Self { gain: 50.0, refine: true, tolerance: 1e-12, max_iterations: 20 }
    }
}

/// Something that adds a null-space joint velocity at each point.
pub trait Secondary {
    /// The joint velocity q̇0 at `q` (before projection), and the objective's gradient for the
    /// report. `terms` are the kinematics at `q`.
    fn velocity(&mut self, robot: &Robot, q: &[f64], beam: &BeamTask) -> DVector<f64>;
}

/// The kinematics at one configuration, as the loop needs them.
struct State {
    reached: Pose,
    jacobian: Matrix6xX<f64>,
}

impl State {
    fn at(robot: &Robot, q: &DVector<f64>) -> Self {
        let (reached, jacobian) = robot.pose_and_jacobian(q.as_slice());
        Self { reached, jacobian }
    }
}

/// Whether a task error is within tolerance: position (mm) and rotation (rad) norms.
fn converged(e: &Vector5<f64>, tolerance: f64) -> bool {
    let p = (e[0] * e[0] + e[1] * e[1] + e[2] * e[2]).sqrt();
    let o = (e[3] * e[3] + e[4] * e[4]).sqrt();
    p <= tolerance && o <= tolerance
}

/// What the tracker reports per point beyond the metrics (null-space method).
pub(crate) struct NullspaceTrace {
    /// |(I − J⁺J) q̇0| / k0 per point: the projected gradient norm.
    pub projected: Vec<f64>,
    /// |∇w| per point.
    pub gradient: Vec<f64>,
}

/// Runs CLIK from `q0`.
pub fn run(problem: &Problem, q0: &[f64], params: &ClosedLoopParams, control: &mut Control) -> Result<Run, Stopped> {
    track(problem, q0, params, None, None, control).map(|(run, _)| run)
}

/// The loop shared by closed loop and null space. `secondary` adds the null-space velocity
/// with its gain `k0` folded in; `baseline` is the closed-loop manipulability per point, for
/// the null-space step reports.
pub(crate) fn track(
    problem: &Problem,
    q0: &[f64],
    params: &ClosedLoopParams,
    mut secondary: Option<(&mut dyn Secondary, f64)>,
    baseline: Option<&[f64]>,
    control: &mut Control,
) -> Result<(Run, NullspaceTrace), Stopped> {
    let (robot, path) = (problem.robot, problem.path);
    let method = if secondary.is_some() { Method::Nullspace } else { Method::ClosedLoop };
    let n = path.len();
    let damping = Damping::for_robot(robot);
    let mut joints = JointPath::with_capacity(robot.dof(), n);
    let mut per_step = PerStep::with_capacity(n, problem.geometry.is_some());
    let mut trace = NullspaceTrace { projected: Vec::new(), gradient: Vec::new() };
    let mut notes = Vec::new();
    let mut damped_noted = false;
    let mut unconverged = 0usize;

    let mut q = DVector::from_column_slice(q0);
    let mut state = State::at(robot, &q);
    // Null-space velocity decided at the previous point (already projected).
    let mut null_velocity: Option<DVector<f64>> = None;
    let diverged = |joints, per_step, notes, index| {
        Ok((
            Run { joints, per_step, outcome: Outcome::Diverged { index }, notes },
            NullspaceTrace { projected: Vec::new(), gradient: Vec::new() },
        ))
    };

    for i in 0..n {
        let (target, beam) = (&path.poses[i], &path.beams[i]);
        if i > 0 {
            let (prev_target, prev_beam) = (&path.poses[i - 1], &path.beams[i - 1]);
            let e = task_error(prev_target, prev_beam, &state.reached);
            let v = feed_forward(prev_target, target, prev_beam, path.dt);
            let jt = prev_beam.task_jacobian(&state.jacobian);
            let Some(pinv) = PseudoInverse::new(&jt, &damping) else {
                return diverged(joints, per_step, notes, i);
            };
            if pinv.damped && !damped_noted {
                notes.push(Note {
                    index: i,
                    code: "damped",
                    message: "near a singularity: damped least squares in use".into(),
                });
                damped_noted = true;
            }
            let mut qdot = pinv.apply(&(v + e * params.gain));
            if let Some(nv) = null_velocity.take() {
                qdot += nv;
            }
            q += qdot * path.dt;
            if q.iter().any(|x| !x.is_finite()) {
                return diverged(joints, per_step, notes, i);
            }
            state = State::at(robot, &q);
        }
        if params.refine {
            let mut ok = false;
            for _ in 0..=params.max_iterations {
                let e = task_error(target, beam, &state.reached);
                if converged(&e, params.tolerance) {
                    ok = true;
                    break;
                }
                let jt: Matrix5xX<f64> = beam.task_jacobian(&state.jacobian);
                let Some(pinv) = PseudoInverse::new(&jt, &damping) else {
                    break;
                };
                q += pinv.apply(&e);
                if q.iter().any(|x| !x.is_finite()) {
                    return diverged(joints, per_step, notes, i);
                }
                state = State::at(robot, &q);
            }
            if !ok {
                unconverged += 1;
                if unconverged <= 1 {
                    notes.push(Note {
                        index: i,
                        code: "not_converged",
                        message: format!(
                            "refinement did not reach {:.1e} in {} steps",
                            params.tolerance, params.max_iterations
                        ),
                    });
                }
            }
        }
        let m = per_step.record(target, beam, q.as_slice(), &state.reached, &state.jacobian, problem.geometry);
        let mut projected_norm = None;
        if let Some((sec, k0)) = secondary.as_mut() {
            let g = sec.velocity(robot, q.as_slice(), beam);
            let jt = beam.task_jacobian(&state.jacobian);
            if let Some(pinv) = PseudoInverse::new(&jt, &damping) {
                let pg = pinv.project_null(&g);
                trace.projected.push(pg.norm());
                trace.gradient.push(g.norm());
                projected_norm = Some(pg.norm());
                null_velocity = Some(pg * *k0);
            }
        }
        joints.push(q.as_slice());
        control.step(&StepReport {
            method,
            index: i,
            q: q.as_slice(),
            position_error: m.position_error,
            orientation_error: m.orientation_error,
            manipulability: m.manipulability,
            manipulability_baseline: baseline.and_then(|b| b.get(i).copied()),
            projected_gradient_norm: projected_norm,
        })?;
    }
    if unconverged > 1 {
        notes.push(Note {
            index: n - 1,
            code: "not_converged",
            message: format!("refinement did not converge at {unconverged} points"),
        });
    }
    Ok((Run { joints, per_step, outcome: Outcome::Completed, notes }, trace))
}

/// Newton/LM iterations from `q` towards one pose (used for a starting configuration when no
/// closed form exists). Returns the final configuration and whether it converged.
pub fn solve_pose(
    robot: &Robot,
    target: &Pose,
    beam: &BeamTask,
    q: &[f64],
    tolerance: f64,
    max_iterations: usize,
) -> (Vec<f64>, bool) {
    let damping = Damping::for_robot(robot);
    let mut q = DVector::from_column_slice(q);
    for _ in 0..max_iterations {
        let (reached, j) = robot.pose_and_jacobian(q.as_slice());
        let e = task_error(target, beam, &reached);
        if converged(&e, tolerance) {
            return (q.as_slice().to_vec(), true);
        }
        let jt = beam.task_jacobian(&j);
        let Some(pinv) = PseudoInverse::new(&jt, &damping) else {
            break;
        };
        // Limit the step so a far start does not overshoot wildly (LM-like trust region).
        let mut dq = pinv.apply(&e);
        let norm = dq.amax();
        if norm > 0.5 {
            dq *= 0.5 / norm;
        }
        q += dq;
        if q.iter().any(|x| !x.is_finite()) {
            break;
        }
    }
    let (reached, _) = robot.pose_and_jacobian(q.as_slice());
    let ok = converged(&task_error(target, beam, &reached), tolerance);
    (q.as_slice().to_vec(), ok)
}
