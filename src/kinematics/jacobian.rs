//! The geometric Jacobian in the base (world) frame and the 5-row task Jacobian of
//! the cutting task.
//!
//! For a revolute joint i with axis a_i through a point o_i (the z axis and origin of the frame
//! `T_{i−1} · B_i` of the normal form, [`super::robot`]; for standard DH z_{i−1} and o_{i−1}),
//! column i is `[a_i × (p_e − o_i); a_i]`, rows vx vy vz ωx ωy ωz.

use nalgebra::{Matrix3, Matrix5xX, Matrix6xX, Vector3};

use super::pose::Pose;
use super::robot::{Link, MAX_JOINTS, Robot};

/// The joint axes, their lever arms to the tool point and the tool pose for one
/// configuration: everything the Jacobian and its derivatives are made of.
#[derive(Clone, Debug)]
pub struct JacobianTerms {
    /// a_i, the axis of joint i, in the world.
    pub axes: Vec<Vector3<f64>>,
    /// p_e − o_i: from a point on the axis of joint i to the tool point, in the world.
    pub levers: Vec<Vector3<f64>>,
    /// The tool pose.
    pub tool: Pose,
}

impl Robot {
    /// Tool pose and geometric Jacobian (6 × dof) in one pass over the chain.
    ///
    /// The lever arms p_e − o_i are summed from the tip backwards out of each link's own
    /// displacements, never as a difference of positions: the last column of the seed's arm
    /// (tool on the z6 axis) then has a linear part of exactly zero, as it should.
    pub fn pose_and_jacobian(&self, q: &[f64]) -> (Pose, Matrix6xX<f64>) {
        let mut j = Matrix6xX::zeros(self.dof());
        let pose = self.pose_and_jacobian_into(q, &mut j);
        (pose, j)
    }

    /// [`pose_and_jacobian`](Self::pose_and_jacobian) into an existing 6 × dof matrix (the
    /// solvers' loops reuse one, allocation-free).
    pub fn pose_and_jacobian_into(&self, q: &[f64], j: &mut Matrix6xX<f64>) -> Pose {
        let mut trig = [(0.0, 0.0); MAX_JOINTS];
        self.pose_jacobian_trig_into(q, j, &mut trig[..self.dof()])
    }

    /// [`pose_and_jacobian_into`](Self::pose_and_jacobian_into), also leaving (sin θ_i, cos θ_i)
    /// of every joint angle θ_i = q_i + offset_i in `trig` (the singularity measures are made of
    /// them). The sines and cosines are taken first, all at once: they do not depend on the
    /// chain, so they overlap instead of waiting on it.
    pub fn pose_jacobian_trig_into(&self, q: &[f64], j: &mut Matrix6xX<f64>, trig: &mut [(f64, f64)]) -> Pose {
        self.pose_jacobian_pass(q, j, None, trig)
    }

    /// [`pose_jacobian_trig_into`](Self::pose_jacobian_trig_into), also writing the task
    /// Jacobian of `beam` into `jt` (5 × dof) in the same backward pass: the same numbers to the
    /// bit as [`BeamTask::task_jacobian_into`] on the finished Jacobian, without reading it back.
    pub fn pose_task_jacobian_trig_into(
        &self,
        q: &[f64],
        j: &mut Matrix6xX<f64>,
        (beam, jt): (&BeamTask, &mut Matrix5xX<f64>),
        trig: &mut [(f64, f64)],
    ) -> Pose {
        assert_eq!(jt.ncols(), self.dof(), "one task Jacobian column per joint");
        self.pose_jacobian_pass(q, j, Some((beam, jt)), trig)
    }

    /// [`pose_task_jacobian_trig_into`](Self::pose_task_jacobian_trig_into) from the sines and
    /// cosines of the joint angles, (sin θ_i, cos θ_i) with θ_i = q_i + offset_i, already in
    /// `trig`: the same numbers to the bit when `trig` holds what that function would have
    /// taken.
    pub fn pose_task_jacobian_of_trig(
        &self,
        trig: &[(f64, f64)],
        j: &mut Matrix6xX<f64>,
        (beam, jt): (&BeamTask, &mut Matrix5xX<f64>),
    ) -> Pose {
        assert_eq!(jt.ncols(), self.dof(), "one task Jacobian column per joint");
        self.pose_jacobian_from_trig(j, Some((beam, jt)), trig)
    }

    /// The one pass of both: forward over the chain, then backward summing the lever arms.
    #[inline(always)]
    fn pose_jacobian_pass(
        &self,
        q: &[f64],
        j: &mut Matrix6xX<f64>,
        task: Option<(&BeamTask, &mut Matrix5xX<f64>)>,
        trig: &mut [(f64, f64)],
    ) -> Pose {
        assert_eq!(q.len(), self.dof(), "joint vector length must equal the number of joints");
        assert_eq!(trig.len(), self.dof(), "one sine/cosine pair per joint");
        for ((t, offset), &qi) in trig.iter_mut().zip(self.offsets()).zip(q) {
            *t = (qi + offset).sin_cos();
        }
        self.pose_jacobian_from_trig(j, task, trig)
    }

    /// The pass of [`Self::pose_jacobian_pass`] after the sines and cosines.
    #[inline(always)]
    fn pose_jacobian_from_trig(
        &self,
        j: &mut Matrix6xX<f64>,
        task: Option<(&BeamTask, &mut Matrix5xX<f64>)>,
        trig: &[(f64, f64)],
    ) -> Pose {
        assert_eq!(j.ncols(), self.dof(), "Jacobian buffer must have one column per joint");
        assert_eq!(trig.len(), self.dof(), "one sine/cosine pair per joint");
        let n = self.dof();
        let mut t = *self.base();
        // Forward: axis a_i into the angular rows, the displacement from o_i to o_{i+1} into the
        // linear rows (overwritten by the backward pass).
        if self.is_standard_dh() {
            // The common case, without the frame before each joint (it is the previous frame):
            // `standard_leave` on plain arrays, the same operations in the same order, so the
            // frame stays in registers instead of going through a Pose per link.
            let r = &t.rotation;
            let column = |c: usize| [r[(0, c)], r[(1, c)], r[(2, c)]];
            let (mut x, mut y, mut z) = (column(0), column(1), column(2));
            let mut p = [t.translation.x, t.translation.y, t.translation.z];
            for ((link, &(st, ct)), c) in self.links().iter().zip(trig.iter()).zip(j.as_mut_slice().chunks_exact_mut(6))
            {
                let Link::Standard { a, d, sa, ca } = *link else { unreachable!("checked standard") };
                c[3..].copy_from_slice(&z);
                let x1 = [x[0] * ct + y[0] * st, x[1] * ct + y[1] * st, x[2] * ct + y[2] * st];
                let y1 = [y[0] * ct - x[0] * st, y[1] * ct - x[1] * st, y[2] * ct - x[2] * st];
                let y2 = [y1[0] * ca + z[0] * sa, y1[1] * ca + z[1] * sa, y1[2] * ca + z[2] * sa];
                let z2 = [z[0] * ca - y1[0] * sa, z[1] * ca - y1[1] * sa, z[2] * ca - y1[2] * sa];
                let step = [x1[0] * a + z[0] * d, x1[1] * a + z[1] * d, x1[2] * a + z[2] * d];
                c[..3].copy_from_slice(&step);
                p = [p[0] + step[0], p[1] + step[1], p[2] + step[2]];
                (x, y, z) = (x1, y2, z2);
            }
            t = Pose {
                rotation: Matrix3::new(x[0], y[0], z[0], x[1], y[1], z[1], x[2], y[2], z[2]),
                translation: Vector3::new(p[0], p[1], p[2]),
            };
        } else {
            self.general_forward_pass(trig, j, &mut t);
        }
        let start = t.rotation * self.tool().translation;
        let tool = t.compose(self.tool());
        // Backward: lever arms summed from the tip, a_i × lever into the linear rows (nalgebra's
        // `+=`, `cross` and `dot` written out in their own order).
        let mut lever = [start.x, start.y, start.z];
        let mut task = task.map(|(beam, jt)| (beam, jt.as_mut_slice()));
        for i in (0..n).rev() {
            let c = &mut j.as_mut_slice()[6 * i..6 * i + 6];
            lever = [lever[0] + c[0], lever[1] + c[1], lever[2] + c[2]];
            let z = [c[3], c[4], c[5]];
            let linear = [
                z[1] * lever[2] - z[2] * lever[1],
                z[2] * lever[0] - z[0] * lever[2],
                z[0] * lever[1] - z[1] * lever[0],
            ];
            c[..3].copy_from_slice(&linear);
            if let Some((beam, jt)) = task.as_mut() {
                let to = &mut jt[5 * i..5 * i + 5];
                to[..3].copy_from_slice(&linear);
                let (u1, u2) = (&beam.u1, &beam.u2);
                to[3] = u1.x * z[0] + u1.y * z[1] + u1.z * z[2];
                to[4] = u2.x * z[0] + u2.y * z[1] + u2.z * z[2];
            }
        }
        tool
    }

    /// The forward pass of [`Self::pose_jacobian_trig_into`] for any links.
    fn general_forward_pass(&self, trig: &[(f64, f64)], j: &mut Matrix6xX<f64>, t: &mut Pose) {
        for (i, (link, &(st, ct))) in self.links().iter().zip(trig.iter()).enumerate() {
            let (w, enter) = link.enter(t);
            if i > 0 {
                let mut step: Vector3<f64> = j.fixed_view::<3, 1>(0, i - 1).into_owned();
                step += enter;
                j.fixed_view_mut::<3, 1>(0, i - 1).copy_from(&step);
            }
            j.fixed_view_mut::<3, 1>(3, i).copy_from(&w.rotation.column(2));
            let (next, leave) = link.leave(&w, st, ct);
            j.fixed_view_mut::<3, 1>(0, i).copy_from(&leave);
            *t = next;
        }
    }

    /// The geometric Jacobian (6 × dof) in the world frame.
    pub fn jacobian(&self, q: &[f64]) -> Matrix6xX<f64> {
        self.pose_and_jacobian(q).1
    }

    /// Axes, lever arms and tool pose (for the Jacobian and its derivatives).
    pub fn jacobian_terms(&self, q: &[f64]) -> JacobianTerms {
        let mut terms = JacobianTerms {
            axes: Vec::with_capacity(self.dof()),
            levers: Vec::with_capacity(self.dof()),
            tool: Pose::identity(),
        };
        self.jacobian_terms_into(q, &mut terms);
        terms
    }

    /// [`jacobian_terms`](Self::jacobian_terms) into existing vectors.
    pub fn jacobian_terms_into(&self, q: &[f64], terms: &mut JacobianTerms) {
        assert_eq!(q.len(), self.dof(), "joint vector length must equal the number of joints");
        terms.axes.clear();
        terms.levers.clear();
        let mut t = *self.base();
        for ((link, &qi), offset) in self.links().iter().zip(q).zip(self.offsets()) {
            let (w, enter) = link.enter(&t);
            if let Some(last) = terms.levers.last_mut() {
                *last += enter;
            }
            terms.axes.push(w.rotation.column(2).into_owned());
            let (st, ct) = (qi + offset).sin_cos();
            let (next, leave) = link.leave(&w, st, ct);
            terms.levers.push(leave);
            t = next;
        }
        let mut lever = t.rotation * self.tool().translation;
        for l in terms.levers.iter_mut().rev() {
            lever += *l;
            *l = lever;
        }
        terms.tool = t.compose(self.tool());
    }
}

impl JacobianTerms {
    /// The geometric Jacobian (6 × dof) built from the terms.
    pub fn jacobian(&self) -> Matrix6xX<f64> {
        let mut j = Matrix6xX::zeros(self.axes.len());
        self.jacobian_into(&mut j);
        j
    }

    /// [`jacobian`](Self::jacobian) into an existing matrix.
    pub fn jacobian_into(&self, j: &mut Matrix6xX<f64>) {
        for (i, (z, r)) in self.axes.iter().zip(&self.levers).enumerate() {
            j.fixed_view_mut::<3, 1>(0, i).copy_from(&z.cross(r));
            j.fixed_view_mut::<3, 1>(3, i).copy_from(z);
        }
    }

    /// ∂J_c/∂q_k, the derivative of Jacobian column `c` with respect to joint `k`, as
    /// (linear, angular). Joint k rotates everything after it about its axis a_k, so
    /// ∂a_c = a_k × a_c for k < c (0 otherwise) and ∂(p_e − o_c) = a_k × (p_e − o_c) for k < c,
    /// a_k × (p_e − o_k) for k ≥ c (only the tool point moves).
    #[inline]
    pub fn column_derivative(&self, c: usize, k: usize) -> (Vector3<f64>, Vector3<f64>) {
        let (ac, rc, ak) = (self.axes[c], self.levers[c], self.axes[k]);
        if k < c {
            let d_axis = ak.cross(&ac);
            (d_axis.cross(&rc) + ac.cross(&ak.cross(&rc)), d_axis)
        } else {
            (ac.cross(&ak.cross(&self.levers[k])), Vector3::zeros())
        }
    }
}

/// The cutting task's frame: the beam direction b (a unit vector in the world) and an
/// orthonormal pair u1, u2 spanning the plane orthogonal to it. The task constrains the tool
/// point (3) and the beam direction (2): angular velocity components along u1 and u2. Rotation
/// about b is free — the seed's task redundancy.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BeamTask {
    /// Desired beam direction, unit, world frame.
    pub beam: Vector3<f64>,
    /// First constrained rotation axis, ⟂ beam.
    pub u1: Vector3<f64>,
    /// Second constrained rotation axis, ⟂ beam and u1.
    pub u2: Vector3<f64>,
}

impl BeamTask {
    /// The task frame of a beam direction (normalised here; must be non-zero and finite).
    /// u1, u2 come from Gram–Schmidt on the world axes, so a vertical beam gives u1 = x,
    /// u2 = y exactly and the task Jacobian is the seed's "J without row ωz".
    pub fn new(beam: Vector3<f64>) -> Self {
        let b = beam.normalize();
        // Start from the world axis least aligned with b: for a vertical beam that is x.
        let candidates = [Vector3::x(), Vector3::y(), Vector3::z()];
        let mut order = [0usize, 1, 2];
        order.sort_by(|&i, &j| b[i].abs().total_cmp(&b[j].abs()));
        let first = order[0].min(order[1]);
        let second = order[0].max(order[1]);
        let e1 = candidates[first];
        let e2 = candidates[second];
        let exact_axis = b.iter().filter(|v| **v == 0.0).count() == 2;
        let u1 = if exact_axis { e1 } else { (e1 - b * b.dot(&e1)).normalize() };
        let u2 = if exact_axis { e2 } else { (e2 - b * b.dot(&e2) - u1 * u1.dot(&e2)).normalize() };
        Self { beam: b, u1, u2 }
    }

    /// The straight-down beam of the seed's task, −z.
    pub fn vertical() -> Self {
        Self::new(-Vector3::z())
    }

    /// The 5 × n task Jacobian `[J_v; u1ᵀ J_ω; u2ᵀ J_ω]`.
    pub fn task_jacobian(&self, j: &Matrix6xX<f64>) -> Matrix5xX<f64> {
        let mut t = Matrix5xX::zeros(j.ncols());
        self.task_jacobian_into(j, &mut t);
        t
    }

    /// [`task_jacobian`](Self::task_jacobian) into an existing 5 × n matrix.
    pub fn task_jacobian_into(&self, j: &Matrix6xX<f64>, t: &mut Matrix5xX<f64>) {
        assert_eq!(j.ncols(), t.ncols(), "one task Jacobian column per joint");
        for (from, to) in j.as_slice().chunks_exact(6).zip(t.as_mut_slice().chunks_exact_mut(5)) {
            let w = Vector3::new(from[3], from[4], from[5]);
            to[..3].copy_from_slice(&from[..3]);
            to[3] = self.u1.dot(&w);
            to[4] = self.u2.dot(&w);
        }
    }

    /// Projects a 6-vector twist-like error [linear; angular] onto the task's 5 rows.
    pub fn project(&self, linear: &Vector3<f64>, angular: &Vector3<f64>) -> nalgebra::Vector5<f64> {
        nalgebra::Vector5::new(linear.x, linear.y, linear.z, self.u1.dot(angular), self.u2.dot(angular))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    #[test]
    fn beam_task_frame_is_orthonormal() {
        for b in [
            Vector3::new(0.0, 0.0, -1.0),
            Vector3::new(1.0, 2.0, 3.0),
            Vector3::new(-1.0, 0.0, 0.0),
            Vector3::new(0.3, -0.9, 0.01),
        ] {
            let t = BeamTask::new(b);
            assert_relative_eq!(t.beam.norm(), 1.0, epsilon = 1e-15);
            assert_relative_eq!(t.u1.norm(), 1.0, epsilon = 1e-15);
            assert_relative_eq!(t.u2.norm(), 1.0, epsilon = 1e-15);
            assert!(t.u1.dot(&t.beam).abs() < 1e-15);
            assert!(t.u2.dot(&t.beam).abs() < 1e-15);
            assert!(t.u1.dot(&t.u2).abs() < 1e-15);
        }
        let v = BeamTask::vertical();
        assert_eq!((v.u1, v.u2), (Vector3::x(), Vector3::y()));
    }

    #[test]
    fn task_jacobian_in_the_pass_is_the_two_pass_one_to_the_bit() {
        let beams = [BeamTask::vertical(), BeamTask::new(Vector3::new(0.3, -0.9, 0.2))];
        for preset in crate::kinematics::presets::all() {
            let robot = preset.robot();
            let n = robot.dof();
            for k in 0..5 {
                let q: Vec<f64> = (0..n).map(|i| ((i * 7 + k * 3) as f64 * 0.61).sin() * 2.5).collect();
                for beam in &beams {
                    let (mut j1, mut j2) = (Matrix6xX::zeros(n), Matrix6xX::zeros(n));
                    let mut jt = Matrix5xX::zeros(n);
                    let (mut t1, mut t2) = (vec![(0.0, 0.0); n], vec![(0.0, 0.0); n]);
                    let p1 = robot.pose_jacobian_trig_into(&q, &mut j1, &mut t1);
                    let p2 = robot.pose_task_jacobian_trig_into(&q, &mut j2, (beam, &mut jt), &mut t2);
                    let bits = |m: &[f64]| m.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
                    assert_eq!(p1, p2, "{}", preset.id);
                    assert_eq!(bits(j1.as_slice()), bits(j2.as_slice()), "{}", preset.id);
                    assert_eq!(t1, t2);
                    let want = beam.task_jacobian(&j1);
                    assert_eq!(bits(jt.as_slice()), bits(want.as_slice()), "{} {k}", preset.id);
                    // And the task Jacobian is the one of the model: J_v and the beam's axes.
                    assert_eq!(jt.rows(0, 3), j1.rows(0, 3));
                }
            }
        }
    }
}
