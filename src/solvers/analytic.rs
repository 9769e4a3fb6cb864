//! The closed-form inverse at every path point: one branch for the whole path,
//! unwrapped against the previous point so the joint path is continuous.

use super::{Control, JointPath, Method, Note, Outcome, PerStep, Problem, Run, StepReport, Stopped};
use crate::kinematics::angles::{nearest, unwrap_configuration, wrapped_distance};
use crate::kinematics::ik::families::Branch;
use crate::kinematics::manipulability::task_manipulability;
use crate::kinematics::{Configuration, InverseKinematics};
use crate::warning::WarningCode;

/// A joint step larger than this between consecutive points (rad) is reported: at the path's
/// resolution it means a branch change or a pass near a singularity, not smooth motion.
pub const JOINT_JUMP: f64 = 0.35;

/// Runs the closed form over the path in `configuration`.
pub fn run(
    problem: &Problem,
    geometry: &InverseKinematics,
    configuration: Configuration,
    control: &mut Control,
) -> Result<Run, Stopped> {
    let (robot, path) = (problem.robot, problem.path);
    let n = path.len();
    let mut joints = JointPath::with_capacity(6, n);
    let mut per_step = PerStep::with_capacity(n, true);
    let mut notes = Vec::new();
    let mut previous: Option<[f64; 6]> = None;
    let mut jacobian = nalgebra::Matrix6xX::zeros(6);
    let mut jt = nalgebra::Matrix5xX::zeros(6);
    let mut trig = [(0.0, 1.0); 6];
    let mut branches = [Branch::default(); 8];
    for (i, target) in path.poses.iter().enumerate() {
        // Unverified here: the pose computed below for the metrics is the FK verification, and
        // its position and beam errors are what the result reports.
        let (mut q, degenerate) = match geometry.solve_unverified_into(target, configuration, &mut branches) {
            Ok(s) => s,
            Err(e) => {
                // The orchestrator checks reach before any solver runs; this is a safety net.
                notes.push(Note { index: i, code: WarningCode::Unreachable, message: e.to_string() });
                return Ok(Run { joints, per_step, outcome: Outcome::Diverged { index: i }, notes });
            }
        };
        if degenerate.any() {
            // Not unique here: take the branch nearest the previous point to stay continuous.
            if let (Some(prev), Ok(all)) = (previous, geometry.solve_all(target))
                && let Some(k) = nearest(all.iter().map(|s| &s.q[..]), &prev)
            {
                q = all[k].q;
            }
            notes.push(Note {
                index: i,
                code: WarningCode::Degenerate,
                message: format!("closed form not unique at this point ({degenerate:?})"),
            });
        }
        if let Some(prev) = previous {
            unwrap_configuration(&mut q, &prev);
            let step = q.iter().zip(&prev).map(|(a, b)| (a - b).abs()).fold(0.0, f64::max);
            if step > JOINT_JUMP {
                let mut message = format!("joint step of {step:.3} rad from the previous point");
                if let Ok(all) = geometry.solve_all(target)
                    && let Some(k) = nearest(all.iter().map(|s| &s.q[..]), &prev)
                    && all[k].configuration != configuration
                    && wrapped_distance(&all[k].q, &prev) < JOINT_JUMP
                {
                    message.push_str(&format!(
                        "; the path continues smoothly in branch {:?} — the requested branch flips here",
                        all[k].configuration
                    ));
                }
                notes.push(Note { index: i, code: WarningCode::JointJump, message });
            }
        }
        let reached = robot.pose_task_jacobian_trig_into(&q, &mut jacobian, (&path.beams[i], &mut jt), &mut trig);
        let manipulability = task_manipulability(&jt);
        let singularity = geometry.singularity(&reached, &jacobian);
        let m = per_step.record(target, &path.beams[i], &reached, manipulability, singularity);
        joints.push(&q);
        control.step(&StepReport::new(Method::Analytic, i, &q, &m))?;
        previous = Some(q);
    }
    Ok(Run { joints, per_step, outcome: Outcome::Completed, notes })
}
