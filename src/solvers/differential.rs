//! What the differential methods share: the task error of a pose, the task-space
//! feed-forward velocity between two path points, the (damped) right pseudo-inverse
//! J⁺ = Jᵀ(JJᵀ + λ²I)⁻¹ of the 5-row task Jacobian, and the null-space projection.

use nalgebra::{DVector, Matrix5, Matrix5xX, Matrix6xX, Vector3, Vector5};

use crate::kinematics::angles::{SMALL_ANGLE_RATIO, atan_over_t};
use crate::kinematics::linalg::{Ldlt5, gram5, project_null, project_null_1d};
use crate::kinematics::{BeamTask, Pose, Robot};

/// The 5-vector task error of `reached` against `desired`: position p_d − p (mm), then the
/// rotation that turns the reached beam onto the desired one (axis·angle, rad) on u1, u2.
pub fn task_error(desired: &Pose, beam: &BeamTask, reached: &Pose) -> Vector5<f64> {
    let b = reached.rotation.column(2).into_owned();
    let axis = b.cross(&beam.beam);
    let s = axis.norm();
    let c = b.dot(&beam.beam);
    let rotation = if s > 0.0 {
        axis * angle_over_sine(s, c)
    } else if c < 0.0 {
        // Exactly opposite: any axis ⟂ beam; u1 is one.
        beam.u1 * std::f64::consts::PI
    } else {
        Vector3::zeros()
    };
    beam.project(&(desired.translation - reached.translation), &rotation)
}

/// atan2(s, c)/s: the rotation angle between two unit vectors per unit of the sine, s > 0 (by
/// the series of [`atan_over_t`] for small angles, as [`angle_from`](crate::kinematics::angles::angle_from)).
#[inline]
fn angle_over_sine(s: f64, c: f64) -> f64 {
    if c > 0.0 && s < SMALL_ANGLE_RATIO * c { atan_over_t((s / c) * (s / c)) / c } else { s.atan2(c) / s }
}

/// The feed-forward task velocity from path pose `from` to `to` over `dt`
/// (v = (p_i − p_{i−1})/dt), with the angular velocity of the orientation change projected on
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
        let l = robot.length_scale();
        let l = l.max(1.0);
        Self { threshold: 1e-3 * l * l * l, lambda_max: 0.05 * l }
    }

    /// No damping at all: the seed's exact J⁺ = Jᵀ(JJᵀ)⁻¹.
    pub fn none() -> Self {
        Self { threshold: 0.0, lambda_max: 0.0 }
    }
}

/// The kinematics at one configuration as the differential methods use them — the reached
/// pose, the geometric and task Jacobians, and the factorised J Jᵀ (+ λ²I near singularities)
/// that applies J⁺ = Jᵀ(J Jᵀ + λ²I)⁻¹ — in buffers reused from point to point, so the solver
/// loops do not allocate.
pub struct Evaluation {
    /// Tool pose at q.
    pub reached: Pose,
    /// Geometric Jacobian at q (6 × dof).
    pub jacobian: Matrix6xX<f64>,
    /// Task Jacobian of the point's beam (5 × dof).
    pub jt: Matrix5xX<f64>,
    /// Task manipulability sqrt(det(J Jᵀ)), undamped (0 when singular).
    pub manipulability: f64,
    /// Whether damping was applied (λ > 0).
    pub damped: bool,
    /// The factor of the undamped J Jᵀ, when `has_undamped` (J Jᵀ positive definite), made
    /// in place. It is the factor J⁺ applies unless `regularised` is set, and serves the
    /// refinement's Newton steps when damping is in use ([`Self::add_newton_step`]).
    undamped: Ldlt5,
    has_undamped: bool,
    /// Whether J⁺ applies `damped_factor` (the schedule asked for λ > 0) instead of `undamped`.
    regularised: bool,
    /// The factor of J Jᵀ + λ²I when `regularised`; `None` when it is not positive definite.
    /// Kept apart from `undamped` so that the common undamped evaluation copies no factor.
    damped_factor: Option<Ldlt5>,
    /// G = (J Jᵀ)⁻¹ J of the undamped J, once [`Self::compute_pinv_columns`] has run for this
    /// evaluation.
    pinv_cols: Matrix5xX<f64>,
    pinv_cols_valid: bool,
    /// (sin θ_i, cos θ_i) of the joint angles at q.
    trig: Vec<(f64, f64)>,
    /// The joint angles θ_i = q_i + offset_i that `trig` holds the sines and cosines of, when
    /// `angles_valid`: [`Self::update`] takes them again only for the angles that changed (a
    /// refinement step leaves joints unchanged to the bit whose task Jacobian column is nearly
    /// zero, the seed arm's sixth).
    angles: Vec<f64>,
    angles_valid: bool,
}

/// Evaluations kept one after the other in flat buffers ([`Evaluation::save`]): a copy each,
/// no allocation per evaluation.
#[derive(Default)]
pub(crate) struct SavedEvaluations {
    heads: Vec<Head>,
    /// Per evaluation the Jacobian (6 × dof) then the task Jacobian (5 × dof), column-major.
    values: Vec<f64>,
    trig: Vec<(f64, f64)>,
}

impl SavedEvaluations {
    /// Room for `count` evaluations of a `dof`-joint arm.
    pub(crate) fn with_capacity(count: usize, dof: usize) -> Self {
        Self {
            heads: Vec::with_capacity(count),
            values: Vec::with_capacity(count * 11 * dof),
            trig: Vec::with_capacity(count * dof),
        }
    }
}

/// The fixed-size part of a saved evaluation.
struct Head {
    reached: Pose,
    manipulability: f64,
    damped: bool,
    undamped: Option<Ldlt5>,
    /// The damped factor when the evaluation was regularised (`Some(None)`: regularised, but
    /// J Jᵀ + λ²I was not positive definite).
    regularised: Option<Option<Ldlt5>>,
}

/// [`Evaluation::undamped_factor`] from the evaluation's fields (`undamped`: the undamped
/// factor when it exists): none when damping is in use, else the factor J⁺ applies.
#[inline(always)]
fn undamped_factor_of<'a>(
    damped: bool,
    regularised: bool,
    damped_factor: &'a Option<Ldlt5>,
    undamped: Option<&'a Ldlt5>,
) -> Option<&'a Ldlt5> {
    if damped {
        None
    } else if regularised {
        damped_factor.as_ref()
    } else {
        undamped
    }
}

impl Evaluation {
    /// Buffers for a robot.
    pub fn new(robot: &Robot) -> Self {
        let n = robot.dof();
        Self {
            reached: Pose::identity(),
            jacobian: Matrix6xX::zeros(n),
            jt: Matrix5xX::zeros(n),
            manipulability: 0.0,
            damped: false,
            undamped: Ldlt5::zeros(),
            has_undamped: false,
            regularised: false,
            damped_factor: None,
            pinv_cols: Matrix5xX::zeros(n),
            pinv_cols_valid: false,
            trig: vec![(0.0, 1.0); n],
            angles: vec![0.0; n],
            angles_valid: false,
        }
    }

    /// Appends this evaluation to `saved` (to be restored by [`Self::restore`]).
    pub(crate) fn save(&self, saved: &mut SavedEvaluations) {
        saved.heads.push(Head {
            reached: self.reached,
            manipulability: self.manipulability,
            damped: self.damped,
            undamped: self.undamped_ref().copied(),
            regularised: self.regularised.then_some(self.damped_factor),
        });
        saved.values.extend_from_slice(self.jacobian.as_slice());
        saved.values.extend_from_slice(self.jt.as_slice());
        saved.trig.extend_from_slice(&self.trig);
    }

    /// Becomes the `i`-th evaluation appended to `saved` (made for the same robot): the same
    /// values to the bit as the [`Self::update`] that made it, without evaluating again; false
    /// (and unchanged) when `saved` holds fewer.
    pub(crate) fn restore(&mut self, saved: &SavedEvaluations, i: usize) -> bool {
        let Some(h) = saved.heads.get(i) else { return false };
        let n = self.trig.len();
        let values = &saved.values[i * 11 * n..(i + 1) * 11 * n];
        self.jacobian.as_mut_slice().copy_from_slice(&values[..6 * n]);
        self.jt.as_mut_slice().copy_from_slice(&values[6 * n..]);
        self.trig.copy_from_slice(&saved.trig[i * n..(i + 1) * n]);
        self.angles_valid = false;
        self.reached = h.reached;
        self.manipulability = h.manipulability;
        self.damped = h.damped;
        self.has_undamped = h.undamped.is_some();
        if let Some(f) = h.undamped {
            self.undamped = f;
        }
        self.regularised = h.regularised.is_some();
        if let Some(f) = h.regularised {
            self.damped_factor = f;
        }
        self.pinv_cols_valid = false;
        true
    }

    /// Evaluates at `q` for the task `beam` with `damping`.
    pub fn update(&mut self, robot: &Robot, q: &[f64], beam: &BeamTask, damping: &Damping) {
        assert_eq!(q.len(), self.trig.len(), "joint vector length must equal the number of joints");
        let valid = self.angles_valid;
        for (((t, a), offset), &qi) in self.trig.iter_mut().zip(self.angles.iter_mut()).zip(robot.offsets()).zip(q) {
            // The same angle to the bit has the same sine and cosine.
            let theta = qi + offset;
            if !valid || theta.to_bits() != a.to_bits() {
                *t = theta.sin_cos();
                *a = theta;
            }
        }
        self.angles_valid = true;
        self.reached = robot.pose_task_jacobian_of_trig(&self.trig, &mut self.jacobian, (beam, &mut self.jt));
        self.factor(damping);
    }

    /// (Re)factorises J Jᵀ with `damping`: λ² = λ_max²·(1 − (w/w₀)²) below w₀.
    pub fn factor(&mut self, damping: &Damping) {
        let a = gram5(&self.jt);
        self.has_undamped = self.undamped.refactor(&a);
        self.manipulability = self.undamped_ref().map_or(0.0, |c| c.sqrt_det());
        self.damped = false;
        self.regularised = false;
        self.pinv_cols_valid = false;
        if (self.has_undamped && self.manipulability >= damping.threshold) || damping.lambda_max <= 0.0 {
            return;
        }
        let ratio = if damping.threshold > 0.0 { self.manipulability / damping.threshold } else { 0.0 };
        let lambda2 = damping.lambda_max * damping.lambda_max * (1.0 - ratio * ratio).max(0.0);
        self.damped_factor = Ldlt5::new(&(a + Matrix5::identity() * lambda2));
        self.regularised = true;
        self.damped = lambda2 > 0.0 && self.damped_factor.is_some();
    }

    /// The L D Lᵀ factor of the undamped J Jᵀ, when it exists and no damping is in use.
    pub fn undamped_factor(&self) -> Option<&Ldlt5> {
        undamped_factor_of(self.damped, self.regularised, &self.damped_factor, self.undamped_ref())
    }

    /// The factor J⁺ applies: of J Jᵀ + λ²I when regularised, else of J Jᵀ.
    #[inline]
    fn chol(&self) -> Option<&Ldlt5> {
        if self.regularised { self.damped_factor.as_ref() } else { self.undamped_ref() }
    }

    /// The factor of the undamped J Jᵀ, when it exists.
    #[inline]
    fn undamped_ref(&self) -> Option<&Ldlt5> {
        self.has_undamped.then_some(&self.undamped)
    }

    /// (sin θ_i, cos θ_i) of the joint angles θ_i = q_i + offset_i of the last update.
    pub fn trig(&self) -> &[(f64, f64)] {
        &self.trig
    }

    /// Whether J⁺ can be applied.
    pub fn invertible(&self) -> bool {
        self.chol().is_some()
    }

    /// out += scale · J⁺ v; false (and `out` untouched) when J Jᵀ is singular.
    #[inline]
    pub fn add_pinv(&self, v: &Vector5<f64>, scale: f64, out: &mut DVector<f64>) -> bool {
        let Some(chol) = self.chol() else { return false };
        let y = chol.solve(v) * scale;
        // out += Jᵀ y column by column (nalgebra's generic gemv was a sixth of the loop).
        for (o, col) in out.as_mut_slice().iter_mut().zip(self.jt.as_slice().chunks_exact(5)) {
            *o += col[0] * y[0] + col[1] * y[1] + col[2] * y[2] + col[3] * y[3] + col[4] * y[4];
        }
        true
    }

    /// A Newton step of the refinement, q += J⁺ e, undamped where J Jᵀ can be inverted and the
    /// step stays within `max_step` rad on every joint (a trust region), damped otherwise. Damping
    /// keeps the integration's joint velocities bounded near a singularity; in the refinement it
    /// would remove only a fraction σ²/(σ² + λ²) of the error per step and stall short of the
    /// tolerance (a 1.7 m arm, the Puma 560 with its base height, is damped over much of its
    /// workspace, and its refinement stopped at 0.05 mm). False when no step can be made.
    pub fn add_newton_step(&self, e: &Vector5<f64>, max_step: f64, out: &mut DVector<f64>) -> bool {
        if self.damped
            && let Some(exact) = self.undamped_ref()
        {
            let y = exact.solve(e);
            let cols = self.jt.as_slice().chunks_exact(5);
            let within = cols
                .clone()
                .all(|c| (c[0] * y[0] + c[1] * y[1] + c[2] * y[2] + c[3] * y[3] + c[4] * y[4]).abs() <= max_step);
            if within {
                for (o, c) in out.as_mut_slice().iter_mut().zip(cols) {
                    *o += c[0] * y[0] + c[1] * y[1] + c[2] * y[2] + c[3] * y[3] + c[4] * y[4];
                }
                return true;
            }
        }
        self.add_pinv(e, 1.0, out)
    }

    /// J⁺ v (allocates; for tests and one-off use).
    pub fn pinv(&self, v: &Vector5<f64>) -> Option<DVector<f64>> {
        let mut out = DVector::zeros(self.jt.ncols());
        self.add_pinv(v, 1.0, &mut out).then_some(out)
    }

    /// Computes G = (J Jᵀ)⁻¹ J (5 × dof) from the undamped factor; false when there is none
    /// (damping in use, or J Jᵀ singular). G makes both the manipulability gradient and the
    /// null-space projection of six joints.
    pub fn compute_pinv_columns(&mut self) -> bool {
        if !self.pinv_cols_valid {
            // [`Self::undamped_factor`] from the fields, so that it is read in place while G is
            // written.
            let undamped = self.has_undamped.then_some(&self.undamped);
            if let Some(ch) = undamped_factor_of(self.damped, self.regularised, &self.damped_factor, undamped) {
                ch.solve_columns_into(&self.jt, &mut self.pinv_cols);
                self.pinv_cols_valid = true;
            }
        }
        self.pinv_cols_valid
    }

    /// G = (J Jᵀ)⁻¹ J, when [`Self::compute_pinv_columns`] has computed it for this evaluation.
    pub fn pinv_columns(&self) -> Option<&Matrix5xX<f64>> {
        self.pinv_cols_valid.then_some(&self.pinv_cols)
    }

    /// (I − J⁺J) g: the component of `g` that leaves the task unchanged, by a null-space
    /// vector or basis that never subtracts vectors of the size of g (see
    /// [`NullSpace`](crate::kinematics::linalg::NullSpace) for why): for six joints from G
    /// ([`project_null_1d`]), otherwise by Householder QR. With damping active this is still the
    /// projector of the undamped J.
    pub fn project_null_into(&self, g: &DVector<f64>, out: &mut DVector<f64>) {
        match self.pinv_columns() {
            Some(cols) if self.jt.ncols() == 6 => project_null_1d(&self.jt, cols, g, out),
            _ => *out = project_null(&self.jt, g),
        }
    }

    /// [`Self::project_null_into`], allocating.
    pub fn project_null(&self, g: &DVector<f64>) -> DVector<f64> {
        let mut out = DVector::zeros(g.len());
        self.project_null_into(g, &mut out);
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::kinematics::pose::rot_x;
    use std::f64::consts::PI;

    #[test]
    fn pinv_is_a_right_inverse_and_projector_annihilates() {
        let robot = Robot::seed_arm().with_tool(Pose::from_translation(Vector3::new(30.0, 0.0, 0.0)));
        let q = [0.3, 0.8, 0.4, -0.6, -1.1, 0.7];
        let task = BeamTask::vertical();
        let mut p = Evaluation::new(&robot);
        p.update(&robot, &q, &task, &Damping::none());
        let jt = p.jt.clone();
        let v = Vector5::new(1.0, -2.0, 0.5, 0.01, -0.02);
        let x = p.pinv(&v).unwrap();
        assert!((&jt * &x - v).amax() < 1e-12);
        let g = DVector::from_vec(vec![1.0, 2.0, -1.0, 0.5, 0.3, -0.7]);
        let pg = p.project_null(&g);
        assert!((&jt * &pg).amax() < 1e-10);
        // Idempotent.
        assert!((p.project_null(&pg) - &pg).amax() < 1e-10);
        // From G = (J Jᵀ)⁻¹ J (six joints) the same projection as by Householder.
        assert!(p.compute_pinv_columns());
        let pg1 = p.project_null(&g);
        assert!((&pg1 - &pg).amax() < 1e-13, "{pg1} vs {pg}");
    }

    /// An evaluation updated again, with some joints unchanged (their sines and cosines kept),
    /// equals a fresh one at the same joints to the bit: on a robot with joint offsets (the
    /// ABB IRB 120's) and after a restore.
    #[test]
    fn reused_evaluations_equal_fresh_ones() {
        use rand::{Rng, SeedableRng};
        let robot = crate::kinematics::presets::find("abb_irb120").expect("a preset").robot();
        assert!(robot.offsets().iter().any(|&o| o != 0.0), "a robot with joint offsets");
        let (task, damping) = (BeamTask::vertical(), Damping::for_robot(&robot));
        let mut rng = rand::rngs::StdRng::seed_from_u64(5);
        let mut reused = Evaluation::new(&robot);
        let mut saved = SavedEvaluations::with_capacity(1, 6);
        let mut q: [f64; 6] = std::array::from_fn(|_| rng.gen_range(-2.0..2.0));
        for round in 0..200 {
            // Change a random subset of the joints (none, some or all).
            for x in q.iter_mut() {
                if rng.gen_bool(0.4) {
                    *x += rng.gen_range(-0.1..0.1);
                }
            }
            if round == 100 {
                // Saved at q, moved to q with one joint changed, restored to q, then updated
                // at that other point: the restored sines and cosines are q's.
                reused.update(&robot, &q, &task, &damping);
                reused.save(&mut saved);
                q[0] += 0.3;
                reused.update(&robot, &q, &task, &damping);
                assert!(reused.restore(&saved, 0));
            }
            reused.update(&robot, &q, &task, &damping);
            let mut fresh = Evaluation::new(&robot);
            fresh.update(&robot, &q, &task, &damping);
            let bits = |a: &[f64], b: &[f64]| crate::solvers::same_bits(a, b);
            assert!(bits(reused.jacobian.as_slice(), fresh.jacobian.as_slice()), "round {round}");
            assert!(bits(reused.jt.as_slice(), fresh.jt.as_slice()), "round {round}");
            assert!(bits(reused.reached.translation.as_slice(), fresh.reached.translation.as_slice()));
            assert!(bits(reused.reached.rotation.as_slice(), fresh.reached.rotation.as_slice()));
            assert_eq!(reused.manipulability.to_bits(), fresh.manipulability.to_bits(), "round {round}");
        }
    }

    #[test]
    fn angle_over_sine_matches_atan2_across_the_switch() {
        for angle in [1e-300, 1e-16, 1e-9, 1e-5, 9.9e-4, 1.0001e-3, 0.01, 0.5, 1.5, 2.5, 3.1] {
            let (s, c) = (f64::sin(angle), f64::cos(angle));
            let want = s.atan2(c) / s;
            let got = angle_over_sine(s, c);
            assert!((got - want).abs() <= 2.0 * f64::EPSILON * want, "{angle}: {got} vs {want}");
        }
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
