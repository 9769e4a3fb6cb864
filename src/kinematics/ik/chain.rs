//! The arm as the inverse sees it, free of any parameter convention: the axis h_i of each joint
//! and a point p_i on it, in the world at q = 0, and the tool pose at q = 0 (the product of
//! exponentials T(q) = e^{[ξ1] q1} ⋯ e^{[ξ6] q6} T(0)). Built from any [`Robot`]'s forward
//! kinematics at q = 0, so it serves every way a model may be given (standard or modified DH, a
//! URDF chain).
//!
//! Forward kinematics runs in a local form of the same product: with a frame G_i on each axis
//! (z along h_i, origin p_i), T(q) = G_1 Rz(q1) (G_1⁻¹G_2) Rz(q2) ⋯ (G_5⁻¹G_6) Rz(q6) (G_6⁻¹T(0)):
//! a rotation about a local z is four multiply-adds per column, and the prefix up to any joint
//! can be shared between solutions that share those joints. Where a fixed transform G_i⁻¹G_{i+1}
//! has the form Rz(o) Tz(d) Tx(a) Rx(α) — always for a chain taken from DH frames — the step
//! Rz(q_i) G_i⁻¹G_{i+1} is applied as one DH link, Rz(q_i + o) Tz(d) Tx(a) Rx(α), at half the
//! cost of a general product.

use nalgebra::{Matrix3, Matrix6, Vector3, Vector6};

use super::subproblems::Angle;
use crate::kinematics::Robot;
use crate::kinematics::pose::Pose;

/// Six revolute axes and the tool pose at q = 0, with the local frames for forward kinematics.
#[derive(Clone, Debug, PartialEq)]
pub struct Chain {
    /// h_i: the unit axis of joint i in the world at q = 0.
    axes: [Vector3<f64>; 6],
    /// p_i: a point on axis i in the world at q = 0.
    points: [Vector3<f64>; 6],
    /// The tool pose in the world at q = 0.
    home: Pose,
    /// G_1, G_1⁻¹G_2, …, G_5⁻¹G_6, G_6⁻¹T(0): the fixed transforms between the joint rotations.
    links: [Pose; 7],
    /// The same transforms in DH form where they have it (index 0 unused).
    dh: [Option<DhForm>; 7],
    /// The x axes of the frames G_i (kept to orient the frames of a modified chain alike).
    x_axes: [Vector3<f64>; 6],
}

impl Chain {
    /// The chain of a six-joint robot (base and tool included): axes z_{i−1} and origins
    /// o_{i−1} of its frames at q = 0, the points taken as the tool point minus the lever arm
    /// (the lever arms are summed from the tip, so points far from the base stay exact).
    ///
    /// # Panics
    /// When the robot does not have six joints; callers check.
    pub fn of(robot: &Robot) -> Self {
        assert_eq!(robot.dof(), 6, "the closed-form inverse is for six joints");
        let zeros = [0.0; 6];
        let terms = robot.jacobian_terms(&zeros);
        let frames = robot.frames(&zeros);
        let axes = std::array::from_fn(|i| terms.axes[i]);
        let points = std::array::from_fn(|i| terms.tool.translation - terms.levers[i]);
        let hints = std::array::from_fn(|i| frames[i].rotation.column(0).into_owned());
        Self::from_axes(axes, points, terms.tool, hints)
    }

    /// A chain from its axes (normalised here), points on them and the tool pose at q = 0.
    /// `x_hints` orient the local frames (any vector not along the axis; the frames only
    /// speed up forward kinematics and do not change it).
    pub fn from_axes(
        axes: [Vector3<f64>; 6],
        points: [Vector3<f64>; 6],
        home: Pose,
        x_hints: [Vector3<f64>; 6],
    ) -> Self {
        let axes = axes.map(|h| h.normalize());
        let frames: [Pose; 6] = std::array::from_fn(|i| {
            let z = axes[i];
            let mut x = x_hints[i] - z * z.dot(&x_hints[i]);
            if x.norm() < 1e-6 {
                x = perpendicular(&z);
            }
            let x = x.normalize();
            let y = z.cross(&x);
            Pose::new(Matrix3::from_columns(&[x, y, z]), points[i])
        });
        let x_axes = std::array::from_fn(|i| frames[i].rotation.column(0).into_owned());
        let mut links = [Pose::identity(); 7];
        links[0] = frames[0];
        for i in 1..6 {
            links[i] = frames[i - 1].inverse().compose(&frames[i]);
        }
        links[6] = frames[5].inverse().compose(&home);
        let dh = std::array::from_fn(|i| if i == 0 { None } else { DhForm::of(&links[i]) });
        Self { axes, points, home, links, dh, x_axes }
    }

    /// h_i, unit, world, q = 0.
    pub fn axes(&self) -> &[Vector3<f64>; 6] {
        &self.axes
    }
    /// p_i, world, q = 0.
    pub fn points(&self) -> &[Vector3<f64>; 6] {
        &self.points
    }
    /// The tool pose at q = 0.
    pub fn home(&self) -> &Pose {
        &self.home
    }

    /// The same arm with other axes and points (an idealised copy): the local frames keep
    /// their orientation about the new axes as far as they can.
    pub fn with_axes(&self, axes: [Vector3<f64>; 6], points: [Vector3<f64>; 6]) -> Self {
        Self::from_axes(axes, points, self.home, self.x_axes)
    }

    /// The frame G_1 of the first axis, before its rotation: where [`Self::step`] starts.
    #[inline]
    pub fn start(&self) -> &Pose {
        &self.links[0]
    }

    /// Joint `i` (0-based) turned by `a`: `before` · Rz(a) · (G_i⁻¹G_{i+1}), with `before` the
    /// frame on axis i (G_1 = [`Self::start`] for i = 0, else the previous step's result). Its z
    /// axis and origin are axis i + 1 and a point on it; the step of joint 6 gives the tool pose.
    #[inline]
    pub fn step(&self, before: &Pose, i: usize, a: Angle) -> Pose {
        let r = &before.rotation;
        let (x, y, z) = (r.column(0), r.column(1), r.column(2));
        if let Some(l) = &self.dh[i + 1] {
            // Rz(a + o) Tz(d) Tx(a) Rx(α); a zero offset and a twist of a quarter or half turn
            // (every arm's DH table has them) skip their products.
            let t = if l.zero_offset { a } else { a.plus(l.offset) };
            let x1 = x * t.cos + y * t.sin;
            let y1 = y * t.cos - x * t.sin;
            let (y2, z2) = match l.twist {
                Twist::Zero => (y1, z.into_owned()),
                Twist::Quarter => (z.into_owned(), -y1),
                Twist::MinusQuarter => (-z, y1),
                Twist::Half => (-y1, -z),
                Twist::General => (y1 * l.cos_alpha + z * l.sin_alpha, z * l.cos_alpha - y1 * l.sin_alpha),
            };
            let translation = before.translation + x1 * l.a + z * l.d;
            return Pose::new(Matrix3::from_columns(&[x1, y2, z2]), translation);
        }
        let x1 = x * a.cos + y * a.sin;
        let y1 = y * a.cos - x * a.sin;
        Pose::new(Matrix3::from_columns(&[x1, y1, z.into_owned()]), before.translation).compose(&self.links[i + 1])
    }

    /// Forward kinematics from the angles.
    pub fn forward_angles(&self, a: &[Angle; 6]) -> Pose {
        let mut t = self.links[0];
        for (i, ai) in a.iter().enumerate() {
            t = self.step(&t, i, *ai);
        }
        t
    }

    /// Forward kinematics, q in rad.
    pub fn forward(&self, q: &[f64; 6]) -> Pose {
        self.forward_angles(&q.map(Angle::from_radians))
    }

    /// Tool pose and geometric Jacobian (columns [h_i × (p_e − o_i); h_i], world).
    pub fn pose_and_jacobian(&self, q: &[f64; 6]) -> (Pose, Matrix6<f64>) {
        let mut t = self.links[0];
        let mut axes = [Vector3::zeros(); 6];
        let mut origins = [Vector3::zeros(); 6];
        for (i, &qi) in q.iter().enumerate() {
            axes[i] = t.rotation.column(2).into_owned();
            origins[i] = t.translation;
            t = self.step(&t, i, Angle::from_radians(qi));
        }
        let tool = t;
        let mut j = Matrix6::zeros();
        for i in 0..6 {
            let v = axes[i].cross(&(tool.translation - origins[i]));
            j.fixed_view_mut::<3, 1>(0, i).copy_from(&v);
            j.fixed_view_mut::<3, 1>(3, i).copy_from(&axes[i]);
        }
        (tool, j)
    }

    /// The largest distance of a point of the chain (axis points, tool) from the first axis
    /// point: the length scale that tolerances in mm are relative to (at least 1 mm).
    pub fn scale(&self) -> f64 {
        let o = self.points[0];
        self.points.iter().chain([&self.home.translation]).map(|p| (p - o).norm()).fold(1.0, f64::max)
    }
}

/// A fixed transform Rz(o) Tz(d) Tx(a) Rx(α) by its parameters.
#[derive(Clone, Copy, Debug, PartialEq)]
struct DhForm {
    offset: Angle,
    /// Whether the offset is 0 (exactly, after snapping).
    zero_offset: bool,
    d: f64,
    a: f64,
    cos_alpha: f64,
    sin_alpha: f64,
    /// The twist α when it is a multiple of a quarter turn.
    twist: Twist,
}

/// A DH twist α: 0, ±π/2, π (cos α and sin α exactly 0 or ±1), or any other.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Twist {
    Zero,
    Quarter,
    MinusQuarter,
    Half,
    General,
}

/// `x` snapped to 0 or ±1 when within the rounding [`DhForm::of`] accepts.
fn snap(x: f64) -> f64 {
    for v in [0.0, 1.0, -1.0] {
        if (x - v).abs() <= 1e-15 {
            return v;
        }
    }
    x
}

impl DhForm {
    /// The parameters of `t` when it has the form (to rounding), else `None`. Rz(o)Rx(α) =
    /// [[co, −so ca, so sa], [so, co ca, −co sa], [0, sa, ca]], translation (a co, a so, d).
    fn of(t: &Pose) -> Option<Self> {
        let r = &t.rotation;
        let (co, so, ca, sa) = (r[(0, 0)], r[(1, 0)], r[(2, 2)], r[(2, 1)]);
        let rebuilt = Matrix3::new(co, -so * ca, so * sa, so, co * ca, -co * sa, 0.0, sa, ca);
        if (rebuilt - r).amax() > 1e-15 {
            return None;
        }
        let a = t.translation.x * co + t.translation.y * so;
        let scale = t.translation.norm().max(1.0);
        if (t.translation.x - a * co).abs() > 1e-14 * scale || (t.translation.y - a * so).abs() > 1e-14 * scale {
            return None;
        }
        // Snapped cosines and sines of 0 and quarter turns make the step's products exact
        // copies (the snap is within the 1e-15 the form was accepted with).
        let offset = match (snap(co), snap(so)) {
            (c, s) if s == 0.0 && c.abs() == 1.0 => Angle { cos: c, sin: 0.0 },
            (0.0, s) if s.abs() == 1.0 => Angle { cos: 0.0, sin: s },
            _ => Angle { cos: co, sin: so },
        };
        let (cos_alpha, sin_alpha) = match (snap(ca), snap(sa)) {
            (c, s) if (s == 0.0 && c.abs() == 1.0) || (c == 0.0 && s.abs() == 1.0) => (c, s),
            _ => (ca, sa),
        };
        let twist = match (cos_alpha, sin_alpha) {
            (1.0, 0.0) => Twist::Zero,
            (0.0, 1.0) => Twist::Quarter,
            (0.0, -1.0) => Twist::MinusQuarter,
            (-1.0, 0.0) => Twist::Half,
            _ => Twist::General,
        };
        Some(Self { offset, zero_offset: offset == Angle::ZERO, d: t.translation.z, a, cos_alpha, sin_alpha, twist })
    }
}

/// A unit vector orthogonal to `v` (unit).
pub fn perpendicular(v: &Vector3<f64>) -> Vector3<f64> {
    let e = if v.x.abs() <= v.y.abs() && v.x.abs() <= v.z.abs() {
        Vector3::x()
    } else if v.y.abs() <= v.z.abs() {
        Vector3::y()
    } else {
        Vector3::z()
    };
    (e - v * v.dot(&e)).normalize()
}

/// The 6-D pose error of `reached` against `target`: [p_target − p; ω] with ω the rotation
/// vector (axis·angle) of R_target Rᵀ, rad — what a Newton step J dq = e drives to zero.
pub fn pose_error(target: &Pose, reached: &Pose) -> Vector6<f64> {
    let dp = target.translation - reached.translation;
    let r = target.rotation * reached.rotation.transpose();
    // The skew part is sin θ times the axis; nalgebra's `scaled_axis` returns zero below an
    // epsilon, which stops Newton's method at ~1e-9 rad.
    let v = Vector3::new(r[(2, 1)] - r[(1, 2)], r[(0, 2)] - r[(2, 0)], r[(1, 0)] - r[(0, 1)]) * 0.5;
    let s = v.norm();
    let c = (r.trace() - 1.0) * 0.5;
    let w = if s == 0.0 {
        if c > 0.0 {
            Vector3::zeros()
        } else {
            // A half turn: the axis from the symmetric part R + I = 2 a aᵀ.
            let m = r + Matrix3::identity();
            let k = (0..3).max_by(|&i, &j| m[(i, i)].total_cmp(&m[(j, j)])).unwrap_or(0);
            m.column(k).normalize() * std::f64::consts::PI
        }
    } else {
        v * (crate::kinematics::angles::angle_from(s, c) / s)
    };
    Vector6::new(dp.x, dp.y, dp.z, w.x, w.y, w.z)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::kinematics::dh::{DhLink, seed_dh};
    use crate::kinematics::pose::{rot_x, rot_z};

    fn odd_robot() -> Robot {
        let links = vec![
            DhLink::new(0.3, 10.0, 200.0, 0.1),
            DhLink::new(-1.2, 300.0, -20.0, -0.4),
            DhLink::new(0.7, 40.0, 5.0, 0.2),
            DhLink::new(1.5, 0.0, 250.0, 1.0),
            DhLink::new(-0.9, 3.0, 0.0, 0.0),
            DhLink::new(0.0, 0.0, 80.0, -2.0),
        ];
        let base = Pose::new(rot_z(0.4) * rot_x(0.3), Vector3::new(100.0, -50.0, 20.0));
        let tool = Pose::new(rot_x(-0.8), Vector3::new(10.0, 20.0, 30.0));
        Robot::new(links, base, tool, None).unwrap()
    }

    #[test]
    fn forward_equals_the_robot_model() {
        for robot in
            [Robot::seed_arm(), odd_robot(), Robot::new(seed_dh(), Pose::identity(), Pose::identity(), None).unwrap()]
        {
            let chain = Chain::of(&robot);
            for k in 0..50 {
                let q: [f64; 6] = std::array::from_fn(|i| ((k * 7 + i * 13) as f64 * 0.37).sin() * 3.0);
                let (a, b) = (chain.forward(&q), robot.forward(&q));
                assert!((a.translation - b.translation).norm() < 1e-11, "{} vs {}", a.translation, b.translation);
                assert!((a.rotation - b.rotation).amax() < 1e-14);
                let (pose, j) = chain.pose_and_jacobian(&q);
                assert_eq!(pose, a);
                assert!((j - robot.jacobian(&q).fixed_columns::<6>(0)).amax() < 1e-10);
            }
        }
    }

    #[test]
    fn pose_error_is_the_rotation_vector() {
        let target = Pose::new(rot_z(0.3), Vector3::new(1.0, 2.0, 3.0));
        let reached = Pose::new(rot_z(0.1), Vector3::new(1.0, 2.5, 3.0));
        let e = pose_error(&target, &reached);
        assert!((e - Vector6::new(0.0, -0.5, 0.0, 0.0, 0.0, 0.2)).amax() < 1e-15);
    }
}
