//! Singularity measures of the anthropomorphic arm with a spherical wrist (seed §4).
//!
//! With the end effector placed at the wrist centre the Jacobian is block-triangular and
//! det J = det J11 · det J22 (seed §4), so the singularities decouple:
//! - elbow (§4.1): forearm outstretched or folded, θ3 = ±π/2 for this DH. Measure |cos θ3|,
//!   the sine of the angle between upper arm and forearm — 1 at a right angle, 0 when singular;
//! - shoulder (§4.1): wrist centre on the z0 axis. Measure its distance from the axis, mm,
//!   |a2 cos θ2 + d4 sin(θ2 + θ3)|;
//! - wrist (§4.2): z3, z4, z5 coplanar, θ5 = 0 or π. Measure |sin θ5|.

use super::inverse::ArmGeometry;

/// The three distance-like measures at one configuration (0 = singular).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SingularityMeasures {
    /// |cos θ3|, dimensionless.
    pub elbow: f64,
    /// Distance of the wrist centre from the z0 axis, mm.
    pub shoulder: f64,
    /// |sin θ5|, dimensionless.
    pub wrist: f64,
}

/// Below these a configuration is reported as near that singularity.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SingularityThresholds {
    /// Elbow: |cos θ3| below this (0.05 ≈ 2.9° from outstretched/folded).
    pub elbow: f64,
    /// Shoulder: wrist centre closer than this to the z0 axis, mm.
    pub shoulder: f64,
    /// Wrist: |sin θ5| below this (0.05 ≈ 2.9° from aligned).
    pub wrist: f64,
}

impl Default for SingularityThresholds {
    fn default() -> Self {
        Self { elbow: 0.05, shoulder: 5.0, wrist: 0.05 }
    }
}

/// Which singularity.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum SingularityKind {
    /// Forearm outstretched or folded.
    Elbow,
    /// Wrist centre on the base axis.
    Shoulder,
    /// Wrist axes 4 and 6 aligned.
    Wrist,
}

impl SingularityMeasures {
    /// The singularities whose measure is below its threshold.
    pub fn near(&self, t: &SingularityThresholds) -> Vec<SingularityKind> {
        let mut out = Vec::new();
        if self.elbow < t.elbow {
            out.push(SingularityKind::Elbow);
        }
        if self.shoulder < t.shoulder {
            out.push(SingularityKind::Shoulder);
        }
        if self.wrist < t.wrist {
            out.push(SingularityKind::Wrist);
        }
        out
    }
}

impl ArmGeometry {
    /// The measures at joint values `q` (six of them).
    pub fn singularity(&self, q: &[f64]) -> SingularityMeasures {
        let trig = |i: usize| (q[i] + self.offsets[i]).sin_cos();
        self.singularity_from_trig(&[trig(0), trig(1), trig(2), trig(3), trig(4), trig(5)])
    }

    /// The measures from (sin θ_i, cos θ_i) of the six joint angles θ_i = q_i + offset_i, as
    /// [`Robot::pose_jacobian_trig_into`](crate::kinematics::Robot::pose_jacobian_trig_into)
    /// leaves them.
    pub fn singularity_from_trig(&self, trig: &[(f64, f64)]) -> SingularityMeasures {
        let ((s2, c2), (s3, c3), (s5, _)) = (trig[1], trig[2], trig[4]);
        SingularityMeasures {
            elbow: c3.abs(),
            // sin(θ2 + θ3) = s2 c3 + c2 s3.
            shoulder: (self.a2 * c2 + self.d4 * (s2 * c3 + c2 * s3)).abs(),
            wrist: s5.abs(),
        }
    }
}
