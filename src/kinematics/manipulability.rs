//! Manipulability `w(q) = sqrt(det(J Jᵀ))` (Yoshikawa) of the full and of the task
//! Jacobian, and the analytic gradient of the task manipulability.
//!
//! Gradient: with A = J Jᵀ, ∂w/∂q_k = (w/2)·tr(A⁻¹ ∂A/∂q_k) = w·tr(J⁺ ∂J/∂q_k), J⁺ = Jᵀ A⁻¹,
//! and ∂J/∂q_k from [`JacobianTerms::column_derivative`] — no finite differences.

use nalgebra::{DVector, Matrix6, Matrix6xX, Vector3};

use super::jacobian::BeamTask;
use super::linalg::{Ldlt5, gram5};
use super::robot::Robot;

/// Manipulability of the full 6-row Jacobian: |det J| for six joints, sqrt(det(J Jᵀ)) otherwise.
pub fn full_manipulability(j: &Matrix6xX<f64>) -> f64 {
    if j.ncols() == 6 {
        let m = Matrix6::from_fn(|r, c| j[(r, c)]);
        m.determinant().abs()
    } else {
        let a: Matrix6<f64> = j * j.transpose();
        a.determinant().max(0.0).sqrt()
    }
}

/// Manipulability of a 5-row task Jacobian, sqrt(det(J Jᵀ)).
pub fn task_manipulability(jt: &nalgebra::Matrix5xX<f64>) -> f64 {
    // A = J Jᵀ is symmetric positive semi-definite: a failed factorisation means det ≈ 0.
    Ldlt5::sqrt_det_of(&gram5(jt))
}

impl Robot {
    /// Task manipulability at `q` and its analytic gradient (dof entries). At an exact
    /// singularity (w = 0) the gradient of sqrt(det) is undefined; it is returned as zero.
    pub fn task_manipulability_gradient(&self, q: &[f64], task: &BeamTask) -> (f64, DVector<f64>) {
        let j = self.jacobian(q);
        task_manipulability_gradient_of(&j, &task.task_jacobian(&j), task)
    }

    /// Task manipulability by central differences of step `h` rad — the reference the analytic
    /// gradient is tested against, and the `numeric` option of the null-space solver.
    pub fn task_manipulability_gradient_numeric(&self, q: &[f64], task: &BeamTask, h: f64) -> DVector<f64> {
        let mut qq = q.to_vec();
        DVector::from_fn(q.len(), |k, _| {
            qq[k] = q[k] + h;
            let plus = task_manipulability(&task.task_jacobian(&self.jacobian(&qq)));
            qq[k] = q[k] - h;
            let minus = task_manipulability(&task.task_jacobian(&self.jacobian(&qq)));
            qq[k] = q[k];
            (plus - minus) / (2.0 * h)
        })
    }
}

/// The gradient from an already computed geometric Jacobian (its angular rows are the joint
/// axes) and task Jacobian.
pub fn task_manipulability_gradient_of(
    jacobian: &Matrix6xX<f64>,
    jt: &nalgebra::Matrix5xX<f64>,
    task: &BeamTask,
) -> (f64, DVector<f64>) {
    let mut grad = DVector::zeros(jt.ncols());
    let Some(ch) = Ldlt5::new(&gram5(jt)) else {
        return (0.0, grad);
    };
    let w = ch.sqrt_det();
    task_manipulability_gradient_into(jacobian, jt, task, w, &ch.solve_columns(jt), &mut grad);
    (w, grad)
}

/// The gradient into `grad`, given w and G = (J Jᵀ)⁻¹ J (the null-space solver has both, and
/// projects with G as well). Only the joint axes are needed beyond J_t: the angular rows of the
/// geometric `jacobian`.
pub fn task_manipulability_gradient_into(
    jacobian: &Matrix6xX<f64>,
    jt: &nalgebra::Matrix5xX<f64>,
    task: &BeamTask,
    w: f64,
    g: &nalgebra::Matrix5xX<f64>,
    grad: &mut DVector<f64>,
) {
    let n = jt.ncols();
    // G = A⁻¹ J (5 × n), so ∂w/∂q_k = w·tr(J⁺ ∂J/∂q_k) = w·Σ_c G_c · ∂J_c/∂q_k, with
    // G_c = (g_c, γ_c): g_c its linear part, γ_c = u1·G[3,c] + u2·G[4,c] its angular one.
    //
    // The derivatives of the columns (see `JacobianTerms::column_derivative`), summed with the
    // scalar triple product x·(y × z) = z·(x × y), collapse to O(n):
    // - c > k: joint k rotates column c as a whole, ∂J_c = (a_k × v_c, a_k × a_c), so
    //   G_c·∂J_c = a_k · m_c with m_c = v_c × g_c + a_c × γ_c;
    // - c ≤ k: only the tool point moves, ∂J_c = (a_c × v_k, 0), so G_c·∂J_c = v_k · h_c
    //   with h_c = g_c × a_c;
    // hence ∂w/∂q_k = w·(a_k · Σ_{c>k} m_c + v_k · Σ_{c≤k} h_c), v_c = a_c × (p_e − o_c) being
    // column c's linear part.
    assert!(jacobian.ncols() == n && g.ncols() == n, "one column per joint");
    let v = |c: usize| Vector3::new(jt[(0, c)], jt[(1, c)], jt[(2, c)]);
    let axis = |c: usize| Vector3::new(jacobian[(3, c)], jacobian[(4, c)], jacobian[(5, c)]);
    let lin = |c: usize| Vector3::new(g[(0, c)], g[(1, c)], g[(2, c)]);
    let ang = |c: usize| task.u1 * g[(3, c)] + task.u2 * g[(4, c)];
    if grad.len() != n {
        *grad = DVector::zeros(n);
    }
    // Suffix sums of m_c (c > k), walking k down.
    let mut m_after = Vector3::zeros();
    for k in (0..n).rev() {
        grad[k] = axis(k).dot(&m_after);
        m_after += v(k).cross(&lin(k)) + axis(k).cross(&ang(k));
    }
    // Prefix sums of h_c (c ≤ k), walking k up.
    let mut h_upto = Vector3::zeros();
    for k in 0..n {
        h_upto += lin(k).cross(&axis(k));
        grad[k] = w * (grad[k] + v(k).dot(&h_upto));
    }
}
