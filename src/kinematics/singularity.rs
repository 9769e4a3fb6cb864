//! Singularity measures: their types and thresholds. The measures are computed per
//! family from a configuration's tool pose and Jacobian by
//! [`InverseKinematics::singularity`](super::ik::InverseKinematics::singularity).
//!
//! With the end effector placed at the wrist centre the Jacobian of a spherical-wrist arm is
//! block-triangular and det J = det J11 · det J22, so the singularities decouple:
//! - elbow: forearm outstretched or folded. Measure the sine of the angle between upper
//!   arm and forearm seen along the elbow axis — 1 at a right angle, 0 when singular (|cos θ3|
//!   on the seed's arm);
//! - shoulder: the wrist point on the plane through axis 1 parallel to axis 2. Measure
//!   its distance from that plane, mm (on the seed's arm the wrist centre's distance from the
//!   z0 axis, |a2 cos θ2 + d4 sin(θ2 + θ3)|);
//! - wrist: axes 4, 5, 6 coplanar. Measure |h4 · (h5 × h6)| (|sin θ5| on the seed's arm).

/// The three distance-like measures at one configuration (0 = singular).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SingularityMeasures {
    /// Sine of the angle between upper arm and forearm (|cos θ3| on the seed's arm).
    pub elbow: f64,
    /// Distance of the wrist point from the plane through axis 1 parallel to axis 2, mm (from
    /// the z0 axis on the seed's arm).
    pub shoulder: f64,
    /// |h4 · (h5 × h6)| (|sin θ5| on the seed's arm).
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

    /// Whether no measure is below its threshold: [`Self::near`] is empty.
    #[inline]
    pub fn clear_of(&self, t: &SingularityThresholds) -> bool {
        !(self.elbow < t.elbow || self.shoulder < t.shoulder || self.wrist < t.wrist)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn clear_of_is_near_empty() {
        let t = SingularityThresholds::default();
        let values = [0.0, 0.04, 0.05, 0.06, 4.9, 5.0, 5.1, f64::NAN, f64::INFINITY];
        for &elbow in &values {
            for &shoulder in &values {
                for &wrist in &values {
                    let s = SingularityMeasures { elbow, shoulder, wrist };
                    assert_eq!(s.clear_of(&t), s.near(&t).is_empty(), "{s:?}");
                }
            }
        }
    }
}
