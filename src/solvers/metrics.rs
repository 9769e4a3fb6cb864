//! Per-point metrics of a joint trajectory against the path:
//! tool-point position error (mm), beam-axis orientation error (rad), task manipulability,
//! singularity measures; their min/max/mean/rms; the largest joint step.
//!
//! Solvers record a point with the pose and Jacobian they already computed for it, so the
//! metrics cost no extra kinematics on the hot path.

use crate::kinematics::pose::angle_between;
use crate::kinematics::singularity::SingularityMeasures;
use crate::kinematics::{BeamTask, Pose};

/// min, max, mean and root-mean-square of a series.
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct Stats {
    /// Smallest value.
    pub min: f64,
    /// Largest value.
    pub max: f64,
    /// Arithmetic mean.
    pub mean: f64,
    /// sqrt(mean of squares).
    pub rms: f64,
}

impl Stats {
    /// The statistics of `values` (all zero for an empty series).
    pub fn of(values: &[f64]) -> Stats {
        if values.is_empty() {
            return Stats::default();
        }
        let n = values.len() as f64;
        let (mut min, mut max, mut sum, mut sq) = (f64::INFINITY, f64::NEG_INFINITY, 0.0, 0.0);
        // Comparisons rather than f64::min/max: the same result on these series (no −0, and a
        // NaN is skipped by both), without the NaN handling of each call.
        for &v in values {
            if v < min {
                min = v;
            }
            if v > max {
                max = v;
            }
            sum += v;
            sq += v * v;
        }
        Stats { min, max, mean: sum / n, rms: (sq / n).sqrt() }
    }
}

/// Singularity measures along a trajectory (see [`crate::kinematics::singularity`]).
#[derive(Clone, Debug, PartialEq, Default)]
pub struct SingularitySeries {
    /// |cos θ3| per point.
    pub elbow: Vec<f64>,
    /// Wrist-centre distance from the z0 axis per point, mm.
    pub shoulder: Vec<f64>,
    /// |sin θ5| per point.
    pub wrist: Vec<f64>,
}

/// The per-point series of one method.
#[derive(Clone, Debug, PartialEq, Default)]
pub struct PerStep {
    /// |p_desired − p_reached|, mm.
    pub position_error: Vec<f64>,
    /// Angle between the reached and the desired beam axis, rad.
    pub orientation_error: Vec<f64>,
    /// Task manipulability sqrt(det(J_t J_tᵀ)).
    pub manipulability: Vec<f64>,
    /// Singularity measures; `None` for robots outside the closed-form family.
    pub singularity: Option<SingularitySeries>,
}

/// What one point's record returns to the solver (for its progress report).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PointMetrics {
    /// mm.
    pub position_error: f64,
    /// rad.
    pub orientation_error: f64,
    /// Task manipulability.
    pub manipulability: f64,
}

impl PerStep {
    /// An empty record for `n` points.
    pub fn with_capacity(n: usize, singularity: bool) -> Self {
        Self {
            position_error: Vec::with_capacity(n),
            orientation_error: Vec::with_capacity(n),
            manipulability: Vec::with_capacity(n),
            singularity: singularity.then(|| SingularitySeries {
                elbow: Vec::with_capacity(n),
                shoulder: Vec::with_capacity(n),
                wrist: Vec::with_capacity(n),
            }),
        }
    }

    /// Records one point: `reached` is the tool pose of the point's joints, `manipulability`
    /// their task manipulability and `singularity` their measures when the arm has them (the
    /// solvers have all three at hand).
    pub fn record(
        &mut self,
        desired: &Pose,
        beam: &BeamTask,
        reached: &Pose,
        manipulability: f64,
        singularity: Option<SingularityMeasures>,
    ) -> PointMetrics {
        let m = PointMetrics {
            position_error: (desired.translation - reached.translation).norm(),
            orientation_error: angle_between(&reached.rotation.column(2).into_owned(), &beam.beam),
            manipulability,
        };
        self.push(m, singularity);
        m
    }

    /// Records one point's metrics and measures as [`Self::record`] made them.
    pub fn push(&mut self, m: PointMetrics, singularity: Option<SingularityMeasures>) {
        self.position_error.push(m.position_error);
        self.orientation_error.push(m.orientation_error);
        self.manipulability.push(m.manipulability);
        if let (Some(s), Some(measures)) = (self.singularity.as_mut(), singularity) {
            s.elbow.push(measures.elbow);
            s.shoulder.push(measures.shoulder);
            s.wrist.push(measures.wrist);
        }
    }

    /// Number of points recorded.
    pub fn len(&self) -> usize {
        self.position_error.len()
    }

    /// Whether nothing was recorded.
    pub fn is_empty(&self) -> bool {
        self.position_error.is_empty()
    }
}

/// Summary statistics of the singularity measures.
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct SingularitySummary {
    /// Elbow measure.
    pub elbow: Stats,
    /// Shoulder measure, mm.
    pub shoulder: Stats,
    /// Wrist measure.
    pub wrist: Stats,
}

/// The summary of one method's trajectory.
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct Metrics {
    /// Position error, mm.
    pub position_error: Stats,
    /// Beam-axis orientation error, rad.
    pub orientation_error: Stats,
    /// Task manipulability.
    pub manipulability: Stats,
    /// Largest |q_i,j − q_{i−1},j| over points and joints, rad.
    pub max_joint_step: f64,
    /// Singularity measures, for the closed-form family.
    pub singularity: Option<SingularitySummary>,
}

impl Metrics {
    /// Summarises a record and its joint path.
    pub fn of(per_step: &PerStep, joints: &super::JointPath) -> Self {
        Metrics {
            position_error: Stats::of(&per_step.position_error),
            orientation_error: Stats::of(&per_step.orientation_error),
            manipulability: Stats::of(&per_step.manipulability),
            max_joint_step: joints.max_step(),
            singularity: per_step.singularity.as_ref().map(|s| SingularitySummary {
                elbow: Stats::of(&s.elbow),
                shoulder: Stats::of(&s.shoulder),
                wrist: Stats::of(&s.wrist),
            }),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn stats_by_hand() {
        let s = Stats::of(&[1.0, -2.0, 3.0, 2.0]);
        assert_eq!((s.min, s.max, s.mean), (-2.0, 3.0, 1.0));
        assert!((s.rms - (18.0f64 / 4.0).sqrt()).abs() < 1e-15);
        assert_eq!(Stats::of(&[]), Stats::default());
    }
}
