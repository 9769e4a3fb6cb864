//! Closed-loop inverse kinematics (CLIK) — the fast answer to the seed's per-point `ikcon`
//! (8.6 s for 300 points):
//!
//! q_{i+1} = q_i + dt·J⁺(q_i)·(v_{i→i+1} + K·e_i)
//!
//! with e_i the task error of pose i at q_i and v the feed-forward from pose i to i+1 (using
//! the error of i+1 instead is the classic off-by-one that doubles the error). K·dt must lie in
//! (0, 2) for the discrete error dynamics e ← (1 − K·dt)·e to contract. J⁺ is damped near
//! singularities. With `refine`, each point is then corrected by Newton steps
//! q ← q + J⁺(q)·e(q) until the error is below `tolerance` — quadratic convergence: on the
//! default task the prediction misses by up to 0.07 mm, one step leaves ≤ 1.3e-5 mm and the
//! second ≤ 1e-12 mm (286 of 300 points take two steps, 8 take three). Warm-starting each point
//! with the previous point's correction saved only those 8 third steps — the Euler residue
//! changes quickly where the time scaling accelerates — and re-applied a correction made for
//! the previous point's J, whose null-space part is motion the method did not ask for; it was
//! dropped.
//!
//! The null-space method is this loop plus a joint velocity in the null space of J
//! ([`Secondary`]); the refinement steps J⁺e are minimum-norm and so leave that motion alone.
//! When both run on one request, the null-space run follows the closed loop's trajectory (its
//! joints and [`ClosedLoopRecord`]) for as long as its velocity changes no joint value, and
//! takes the closed loop's evaluation of each point's joints instead of predicting and refining
//! again ([`replay`]); the result is the same to the bit.

use nalgebra::{DVector, Vector5};

use super::differential::{Damping, Evaluation, SavedEvaluations, feed_forward, task_error};
use super::metrics::PointMetrics;
use super::{Control, JointPath, Method, Note, Outcome, PerStep, Problem, Run, StepReport, Stopped};
use crate::kinematics::singularity::SingularityMeasures;
use crate::kinematics::{BeamTask, Pose, Robot};
use crate::warning::WarningCode;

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

/// Something that adds a null-space joint velocity at each point: the objective's gradient.
pub trait Secondary {
    /// ∇w at `q` into `out`, given the kinematics there: `state` has the Jacobian's terms, the
    /// task Jacobian of `beam` and, when J Jᵀ is undamped, G = (J Jᵀ)⁻¹ J.
    fn gradient(&mut self, robot: &Robot, q: &[f64], state: &Evaluation, beam: &BeamTask, out: &mut DVector<f64>);
}

/// The largest joint change (rad) an undamped Newton step of the refinement may make near a
/// singularity before a damped step is taken instead: refinement corrects errors of a fraction of
/// a millimetre, far below this, unless the arm is at a singularity.
const NEWTON_TRUST_REGION: f64 = 0.1;

/// Whether a task error is within tolerance: position (mm) and rotation (rad) norms.
fn converged(e: &Vector5<f64>, tolerance: f64) -> bool {
    let p = (e[0] * e[0] + e[1] * e[1] + e[2] * e[2]).sqrt();
    let o = (e[3] * e[3] + e[4] * e[4]).sqrt();
    p <= tolerance && o <= tolerance
}

/// What the tracker reports per point beyond the metrics (null-space method).
pub(crate) struct NullspaceTrace {
    /// |(I − J⁺J)∇w| per point: the projected gradient norm.
    pub projected: Vec<f64>,
    /// |∇w| per point.
    pub gradient: Vec<f64>,
}

/// Runs CLIK from `q0`.
pub fn run(problem: &Problem, q0: &[f64], params: &ClosedLoopParams, control: &mut Control) -> Result<Run, Stopped> {
    track(problem, q0, params, None, None, control).map(|(run, _)| run)
}

/// What a closed-loop run leaves for a null-space run on the same request to share its
/// trajectory ([`run_recorded`], [`replay`]): per point, the prediction before refinement and
/// whether the refinement fell short, and the kinematics evaluated at its final joints.
#[derive(Default)]
pub struct ClosedLoopRecord {
    /// The joints after the prediction of point i (i ≥ 1), point-major.
    predicted: Vec<f64>,
    /// Whether the refinement of point i stopped short of the tolerance.
    unconverged: Vec<bool>,
    /// The evaluation at point i's final joints (what the loop measured the point with and
    /// predicted the next one from): [`replay`] takes it instead of evaluating those joints
    /// again, the same numbers to the bit since the evaluation is a function of the joints,
    /// the beam and the damping alone.
    states: SavedEvaluations,
    /// Point i's metrics and singularity measures, made of that evaluation and the path point
    /// alone: [`replay`] records them as they are.
    points: Vec<PointRecord>,
}

/// What a point's record holds: its metrics and, for the closed-form family, its singularity
/// measures.
type PointRecord = (PointMetrics, Option<SingularityMeasures>);

/// [`run`], also returning what [`replay`] needs to share the trajectory.
pub fn run_recorded(
    problem: &Problem,
    q0: &[f64],
    params: &ClosedLoopParams,
    control: &mut Control,
) -> Result<(Run, ClosedLoopRecord), Stopped> {
    let n = problem.path.len();
    let dof = problem.robot.dof();
    let mut record = ClosedLoopRecord {
        predicted: Vec::with_capacity(n * dof),
        unconverged: Vec::with_capacity(n),
        states: SavedEvaluations::with_capacity(n, dof),
        points: Vec::with_capacity(n),
    };
    let t = Tracking::new(problem, q0);
    let (run, _) = t.run_from(0, problem, params, None, None, control, Some(&mut record))?;
    Ok((run, record))
}

/// The loop shared by closed loop and null space. `secondary` adds the null-space velocity
/// (I − J⁺J)·k0·∇w with its gain `k0`; `baseline` is the closed-loop manipulability per point,
/// for the null-space step reports.
///
/// Per point: predict from the previous point's evaluation (its J⁺ serves the prediction, its
/// metrics and the null-space term), then Newton steps, each evaluating once.
pub(crate) fn track(
    problem: &Problem,
    q0: &[f64],
    params: &ClosedLoopParams,
    secondary: Option<(&mut dyn Secondary, f64)>,
    baseline: Option<&[f64]>,
    control: &mut Control,
) -> Result<(Run, NullspaceTrace), Stopped> {
    Tracking::new(problem, q0).run_from(0, problem, params, secondary, baseline, control, None)
}

/// [`track`] with a secondary velocity, sharing the closed-loop run `closed` (its joints and
/// record, from the same `q0` and `params`) for as long as the two trajectories are the same
/// to the bit: while the null-space velocity, added to the prediction, changes no joint value
/// (the default task, whose objective cannot act, moves the joints by ~1e-18 rad, below their
/// resolution), the null-space run is the closed-loop one, and it takes the closed loop's
/// evaluation of each point's joints for its own terms instead of predicting and refining
/// again. From the first point where a joint value differs it continues on its own, as
/// [`track`] would have. The result is [`track`]'s, bit for bit.
pub(crate) fn replay(
    problem: &Problem,
    params: &ClosedLoopParams,
    (secondary, k0): (&mut dyn Secondary, f64),
    baseline: Option<&[f64]>,
    (joints, record): (&JointPath, &ClosedLoopRecord),
    q0: &[f64],
    control: &mut Control,
) -> Result<(Run, NullspaceTrace), Stopped> {
    let (robot, path) = (problem.robot, problem.path);
    let dof = robot.dof();
    let mut t = Tracking { method: Method::Nullspace, ..Tracking::new(problem, q0) };
    for i in 0..path.len() {
        // Whether the null-space velocity moves the prediction: [`Tracking::run_from`] adds it
        // by `axpy(dt, v, 1)`, which makes dt·v + 1·q, the same number as q + dt·v.
        let shared = i < joints.len()
            && (i == 0
                || !t.has_null_velocity
                || record.predicted[(i - 1) * dof..i * dof]
                    .iter()
                    .zip(t.null_velocity.as_slice())
                    .all(|(q, v)| (q + path.dt * v).to_bits() == q.to_bits()));
        if !shared {
            return t.run_from(i, problem, params, Some((secondary, k0)), baseline, control, None);
        }
        t.has_null_velocity = false;
        t.q.as_mut_slice().copy_from_slice(joints.point(i));
        // The closed loop's evaluation of these very joints.
        if !t.state.restore(&record.states, i) {
            t.state.update(robot, t.q.as_slice(), &path.beams[i], &t.damping);
        }
        t.note_point(i, !record.unconverged[i], params);
        let known = record.points.get(i).copied();
        t.finish_point(i, problem, &mut Some((&mut *secondary, k0)), baseline, known, control)?;
    }
    Ok(t.finish())
}

/// The tracker's state from point to point.
struct Tracking {
    method: Method,
    damping: Damping,
    q: DVector<f64>,
    state: Evaluation,
    joints: JointPath,
    per_step: PerStep,
    trace: NullspaceTrace,
    notes: Vec<Note>,
    damped_noted: bool,
    unconverged: usize,
    /// The null-space velocity decided at the previous point, already projected and scaled,
    /// and the buffers it is made in.
    null_velocity: DVector<f64>,
    has_null_velocity: bool,
    gradient: DVector<f64>,
}

impl Tracking {
    /// At point 0 before refinement: `q0`, evaluated.
    fn new(problem: &Problem, q0: &[f64]) -> Self {
        let (robot, path) = (problem.robot, problem.path);
        let n = path.len();
        let damping = Damping::for_robot(robot);
        let mut state = Evaluation::new(robot);
        state.update(robot, q0, &path.beams[0], &damping);
        Self {
            method: Method::ClosedLoop,
            damping,
            q: DVector::from_column_slice(q0),
            state,
            joints: JointPath::with_capacity(robot.dof(), n),
            per_step: PerStep::with_capacity(n, problem.geometry.is_some()),
            trace: NullspaceTrace { projected: Vec::with_capacity(n), gradient: Vec::with_capacity(n) },
            notes: Vec::new(),
            damped_noted: false,
            unconverged: 0,
            null_velocity: DVector::zeros(robot.dof()),
            has_null_velocity: false,
            gradient: DVector::zeros(robot.dof()),
        }
    }

    /// The loop from point `start` (the state holding the evaluation of point `start − 1`'s
    /// joints, or of q0 for point 0), recording for [`replay`] when `record` is given.
    #[allow(clippy::too_many_arguments)]
    fn run_from(
        mut self,
        start: usize,
        problem: &Problem,
        params: &ClosedLoopParams,
        mut secondary: Option<(&mut dyn Secondary, f64)>,
        baseline: Option<&[f64]>,
        control: &mut Control,
        mut record: Option<&mut ClosedLoopRecord>,
    ) -> Result<(Run, NullspaceTrace), Stopped> {
        let (robot, path) = (problem.robot, problem.path);
        if secondary.is_some() {
            self.method = Method::Nullspace;
        }
        // The task error of the previous point at the state, when the refinement left it
        // computed (its last check, after which the state did not change).
        let mut error: Option<Vector5<f64>> = None;
        for i in start..path.len() {
            let (target, beam) = (&path.poses[i], &path.beams[i]);
            if i > 0 {
                let (prev_target, prev_beam) = (&path.poses[i - 1], &path.beams[i - 1]);
                let e = error.take().unwrap_or_else(|| task_error(prev_target, prev_beam, &self.state.reached));
                let v = feed_forward(prev_target, target, prev_beam, path.dt);
                if !self.state.add_pinv(&(v + e * params.gain), path.dt, &mut self.q) {
                    return Ok(self.diverged(i));
                }
                if let Some(r) = record.as_mut() {
                    r.predicted.extend_from_slice(self.q.as_slice());
                }
                if self.has_null_velocity {
                    self.q.axpy(path.dt, &self.null_velocity, 1.0);
                    self.has_null_velocity = false;
                }
                if self.q.as_slice().iter().any(|x| !x.is_finite()) {
                    return Ok(self.diverged(i));
                }
                self.state.update(robot, self.q.as_slice(), beam, &self.damping);
            }
            let mut ok = true;
            if params.refine {
                ok = false;
                for _ in 0..=params.max_iterations {
                    let e = task_error(target, beam, &self.state.reached);
                    if converged(&e, params.tolerance) {
                        ok = true;
                        error = Some(e);
                        break;
                    }
                    if !self.state.add_newton_step(&e, NEWTON_TRUST_REGION, &mut self.q) {
                        error = Some(e);
                        break;
                    }
                    if self.q.as_slice().iter().any(|x| !x.is_finite()) {
                        return Ok(self.diverged(i));
                    }
                    self.state.update(robot, self.q.as_slice(), beam, &self.damping);
                }
            }
            self.note_point(i, ok, params);
            let point = self.finish_point(i, problem, &mut secondary, baseline, None, control)?;
            if let Some(r) = record.as_mut() {
                r.unconverged.push(!ok);
                self.state.save(&mut r.states);
                r.points.push(point);
            }
        }
        Ok(self.finish())
    }

    /// The notes of point `i`: the first point the refinement fell short at, the first damped
    /// point.
    fn note_point(&mut self, i: usize, converged: bool, params: &ClosedLoopParams) {
        if !converged {
            self.unconverged += 1;
            if self.unconverged == 1 {
                self.notes.push(Note {
                    index: i,
                    code: WarningCode::NotConverged,
                    message: format!(
                        "refinement did not reach {:.1e} in {} steps",
                        params.tolerance, params.max_iterations
                    ),
                });
            }
        }
        if self.state.damped && !self.damped_noted {
            self.notes.push(Note {
                index: i,
                code: WarningCode::Damped,
                message: "near a singularity: damped least squares in use".into(),
            });
            self.damped_noted = true;
        }
    }

    /// Point `i` solved at `self.q` (evaluated in `self.state`): the null-space velocity for
    /// the next point, the record, the report. `known`: the point's metrics and measures as
    /// an earlier run made them of the same evaluation (else they are made here). Returns
    /// them.
    fn finish_point(
        &mut self,
        i: usize,
        problem: &Problem,
        secondary: &mut Option<(&mut dyn Secondary, f64)>,
        baseline: Option<&[f64]>,
        known: Option<PointRecord>,
        control: &mut Control,
    ) -> Result<PointRecord, Stopped> {
        let path = problem.path;
        let (target, beam) = (&path.poses[i], &path.beams[i]);
        let state = &mut self.state;
        let mut projected_norm = None;
        if let Some((sec, k0)) = secondary.as_mut()
            && state.invertible()
        {
            state.compute_pinv_columns();
            sec.gradient(problem.robot, self.q.as_slice(), state, beam, &mut self.gradient);
            state.project_null_into(&self.gradient, &mut self.null_velocity);
            let norm = self.null_velocity.norm();
            self.trace.projected.push(norm);
            self.trace.gradient.push(self.gradient.norm());
            projected_norm = Some(norm);
            self.null_velocity *= *k0;
            self.has_null_velocity = true;
        }
        let (m, singularity) = match known {
            Some((m, singularity)) => {
                self.per_step.push(m, singularity);
                (m, singularity)
            }
            None => {
                let singularity = problem.geometry.and_then(|g| g.singularity(&state.reached, &state.jacobian));
                (self.per_step.record(target, beam, &state.reached, state.manipulability, singularity), singularity)
            }
        };
        self.joints.push(self.q.as_slice());
        control.step(&StepReport {
            manipulability_baseline: baseline.and_then(|b| b.get(i).copied()),
            projected_gradient_norm: projected_norm,
            ..StepReport::new(self.method, i, self.q.as_slice(), &m)
        })?;
        Ok((m, singularity))
    }

    fn diverged(self, index: usize) -> (Run, NullspaceTrace) {
        let run = Run {
            joints: self.joints,
            per_step: self.per_step,
            outcome: Outcome::Diverged { index },
            notes: self.notes,
        };
        (run, self.trace)
    }

    fn finish(mut self) -> (Run, NullspaceTrace) {
        if self.unconverged > 1 {
            self.notes.push(Note {
                index: self.joints.len() - 1,
                code: WarningCode::NotConverged,
                message: format!("refinement did not converge at {} points", self.unconverged),
            });
        }
        let run = Run { joints: self.joints, per_step: self.per_step, outcome: Outcome::Completed, notes: self.notes };
        (run, self.trace)
    }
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
    let mut state = Evaluation::new(robot);
    for _ in 0..max_iterations {
        state.update(robot, q.as_slice(), beam, &damping);
        let e = task_error(target, beam, &state.reached);
        if converged(&e, tolerance) {
            return (q.as_slice().to_vec(), true);
        }
        let Some(mut dq) = state.pinv(&e) else { break };
        // Limit the step so a far start does not overshoot wildly (a crude trust region).
        let norm = dq.amax();
        if norm > 0.5 {
            dq *= 0.5 / norm;
        }
        q += dq;
        if q.as_slice().iter().any(|x| !x.is_finite()) {
            break;
        }
    }
    state.update(robot, q.as_slice(), beam, &damping);
    let ok = converged(&task_error(target, beam, &state.reached), tolerance);
    (q.as_slice().to_vec(), ok)
}
