//! What the differential methods share (seed §5.2): the task error of a pose, the task-space
//! feed-forward velocity between two path points, the (damped) right pseudo-inverse
//! J⁺ = Jᵀ(JJᵀ + λ²I)⁻¹ of the 5-row task Jacobian, and the null-space projection.

use nalgebra::{DVector, Matrix5, Matrix5xX, Vector3, Vector5};

use crate::kinematics::{BeamTask, Pose, Robot};

/// The 5-vector task error of `reached` against `desired`: position p_d − p (mm), then the
/// rotation that turns the reached beam onto the desired one (axis·angle, rad) on u1, u2.
pub fn task_error(desired: &Pose, beam: &BeamTask, reached: &Pose) -> Vector5<f64> {
    let b = reached.rotation.column(2).into_owned();
    let axis = b.cross(&beam.beam);
    let s = axis.norm();
    let rotation = if s > 0.0 {
        axis * (s.atan2(b.dot(&beam.beam)) / s)
    } else if b.dot(&beam.beam) < 0.0 {
        // Exactly opposite: any axis ⟂ beam; u1 is one.
        beam.u1 * std::f64::consts::PI
    } else {
        Vector3::zeros()
    };
    beam.project(&(desired.translation - reached.translation), &rotation)
}

/// The feed-forward task velocity from path pose `from` to `to` over `dt` (seed §5.2.1:
/// v = (p_i − p_{i−1})/dt), with the angular velocity of the orientation change projected on
/// the task axes (zero for the seed's constant orientation).
pub fn feed_forward(from: &Pose, to: &Pose, beam: &BeamTask, dt: f64) -> Vector5<f64> {
    let linear = (to.translation - from.translation) / dt;
    let angular = if from.rotation == to.rotation {
        Vector3::zeros()
    } else {
        let r = nalgebra::Rotation3::from_matrix_unchecked(to.rotation * from.rotation.transpose());
        r.scaled_axis() / dt
    };
    beam.project(&linear, &angular)
}

/// The damping schedule of the pseudo-inverse near singularities (Nakamura–Hanafusa style, on
/// the manipulability): λ² = λ_max²·(1 − (w/w₀)²) below w₀, none above.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Damping {
    /// Task manipulability below which damping starts.
    pub threshold: f64,
    /// λ at w = 0 (mm, like the linear rows of J).
    pub lambda_max: f64,
}

impl Damping {
    /// The schedule scaled to the robot: w₀ = 1e-3·L³ and λ_max = 0.05·L with L the sum of the
    /// link lengths |a| + |d| (the task manipulability has units mm³ and J's linear rows mm).
    pub fn for_robot(robot: &Robot) -> Self {
        let l: f64 = robot.links().iter().map(|l| l.a.abs() + l.d.abs()).sum::<f64>() + robot.tool().translation.norm();
        let l = l.max(1.0);
        Self { threshold: 1e-3 * l * l * l, lambda_max: 0.05 * l }
    }

    /// No damping at all: the seed's exact J⁺ = Jᵀ(JJᵀ)⁻¹.
    pub fn none() -> Self {
        Self { threshold: 0.0, lambda_max: 0.0 }
    }
}

/// A factorised pseudo-inverse of one task Jacobian: applies J⁺ and the null-space projector
/// without forming n×n matrices.
pub struct PseudoInverse<'a> {
    jt: &'a Matrix5xX<f64>,
    chol: nalgebra::Cholesky<f64, nalgebra::U5>,
    /// Task manipulability sqrt(det(J Jᵀ)) (undamped).
    pub manipulability: f64,
    /// Whether damping was applied (λ > 0).
    pub damped: bool,
}

impl<'a> PseudoInverse<'a> {
    /// Factorises J Jᵀ (+ λ²I when w is below the damping threshold). `None` when even the
    /// damped matrix is not positive definite (a singular J with damping off).
    pub fn new(jt: &'a Matrix5xX<f64>, damping: &Damping) -> Option<Self> {
        let a: Matrix5<f64> = jt * jt.transpose();
        let (w, undamped) = match a.cholesky() {
            Some(ch) => {
                let l = ch.l_dirty();
                ((0..5).map(|i| l[(i, i)]).product::<f64>().abs(), Some(ch))
            }
            None => (0.0, None),
        };
        if w >= damping.threshold && undamped.is_some() && w > 0.0 {
            return undamped.map(|chol| Self { jt, chol, manipulability: w, damped: false });
        }
        if damping.lambda_max <= 0.0 {
            return undamped.map(|chol| Self { jt, chol, manipulability: w, damped: false });
        }
        let ratio = if damping.threshold > 0.0 { w / damping.threshold } else { 0.0 };
        let lambda2 = damping.lambda_max * damping.lambda_max * (1.0 - ratio * ratio).max(0.0);
        let chol = (a + Matrix5::identity() * lambda2).cholesky()?;
        Some(Self { jt, chol, manipulability: w, damped: lambda2 > 0.0 })
    }

    /// J⁺ v.
    pub fn apply(&self, v: &Vector5<f64>) -> DVector<f64> {
        self.jt.transpose() * self.chol.solve(v)
    }

    /// (I − J⁺J) g: the component of `g` that leaves the task unchanged (to first order).
    pub fn project_null(&self, g: &DVector<f64>) -> DVector<f64> {
        let jg: Vector5<f64> = self.jt * g;
        g - self.apply(&jg)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::kinematics::pose::rot_x;
    use std::f64::consts::PI;

    #[test]
    fn pseudo_inverse_is_a_right_inverse_and_projector_annihilates() {
        let robot = Robot::seed_arm().with_tool(Pose::from_translation(Vector3::new(30.0, 0.0, 0.0)));
        let q = [0.3, 0.8, 0.4, -0.6, -1.1, 0.7];
        let task = BeamTask::vertical();
        let jt = task.task_jacobian(&robot.jacobian(&q));
        let p = PseudoInverse::new(&jt, &Damping::none()).unwrap();
        let v = Vector5::new(1.0, -2.0, 0.5, 0.01, -0.02);
        let x = p.apply(&v);
        assert!((&jt * &x - v).amax() < 1e-12);
        let g = DVector::from_vec(vec![1.0, 2.0, -1.0, 0.5, 0.3, -0.7]);
        let pg = p.project_null(&g);
        assert!((&jt * &pg).amax() < 1e-10);
        // Idempotent.
        assert!((p.project_null(&pg) - &pg).amax() < 1e-10);
    }

    #[test]
    fn task_error_of_a_tilted_beam() {
        let task = BeamTask::vertical();
        let desired = Pose::new(rot_x(PI), Vector3::new(1.0, 2.0, 3.0));
        let reached = Pose::new(rot_x(PI - 0.01), Vector3::new(1.0, 2.5, 3.0));
        let e = task_error(&desired, &task, &reached);
        assert!((e[1] + 0.5).abs() < 1e-15);
        // Rotating the reached frame by +0.01 about x brings its z onto −z.
        assert!((e[3] - 0.01).abs() < 1e-12 && e[4].abs() < 1e-15, "{e}");
    }
}
