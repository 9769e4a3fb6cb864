//! The Paden–Kahan subproblems of rotations about known axes, in the geometric form of IK-Geo
//! (Elias and Wen): each closed-form family reduces its inverse to a sequence of them.
//!
//! - [`sp1`]: the angle that rotates p onto q about k (least squares when |p⊥| ≠ |q⊥|);
//! - [`sp2`]: the two angles of R(k1, θ1) R(k2, θ2) p = q (up to two solutions; the nearest
//!   pair when the cones do not meet);
//! - [`sp3`]: the angles at which R(k, θ) p lies at distance d from q (up to two);
//! - [`sp4`]: the angles with hᵀ R(k, θ) p = d (up to two).
//!
//! Angles are returned as unit (cos θ, sin θ) pairs ([`Angle`]): the families chain rotations
//! and verify by forward kinematics from the pairs, so an `atan2` is taken only once per output
//! joint value and no `sin`/`cos` at all. Axes `k` are unit vectors.

use nalgebra::{Matrix3, Vector3};

/// An angle as its cosine and sine (unit length).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Angle {
    /// cos θ.
    pub cos: f64,
    /// sin θ.
    pub sin: f64,
}

impl Angle {
    /// θ = 0.
    pub const ZERO: Angle = Angle { cos: 1.0, sin: 0.0 };

    /// From θ, rad.
    pub fn from_radians(theta: f64) -> Self {
        let (sin, cos) = theta.sin_cos();
        Self { cos, sin }
    }

    /// θ in (−π, π].
    #[inline]
    pub fn radians(&self) -> f64 {
        crate::kinematics::angles::fast_atan2(self.sin, self.cos)
    }

    /// −θ.
    #[inline]
    pub fn negative(self) -> Self {
        Self { cos: self.cos, sin: -self.sin }
    }

    /// θ + π.
    #[inline]
    pub fn flip(self) -> Self {
        Self { cos: -self.cos, sin: -self.sin }
    }

    /// θ + φ.
    #[inline]
    pub fn plus(self, o: Angle) -> Self {
        Self { cos: self.cos * o.cos - self.sin * o.sin, sin: self.sin * o.cos + self.cos * o.sin }
    }

    /// θ − φ.
    #[inline]
    pub fn minus(self, o: Angle) -> Self {
        self.plus(o.negative())
    }

    /// The rotation R(k, θ) = cos θ I + sin θ [k]× + (1 − cos θ) k kᵀ (Rodrigues).
    #[inline]
    pub fn rotation(&self, k: &Vector3<f64>) -> Matrix3<f64> {
        let (c, s) = (self.cos, self.sin);
        let v = 1.0 - c;
        let (x, y, z) = (k.x, k.y, k.z);
        Matrix3::new(
            c + v * x * x,
            v * x * y - s * z,
            v * x * z + s * y,
            v * x * y + s * z,
            c + v * y * y,
            v * y * z - s * x,
            v * x * z - s * y,
            v * y * z + s * x,
            c + v * z * z,
        )
    }
}

/// R(k, θ) v without forming the matrix.
#[inline]
pub fn rotate(k: &Vector3<f64>, a: Angle, v: &Vector3<f64>) -> Vector3<f64> {
    v * a.cos + k.cross(v) * a.sin + k * (k.dot(v) * (1.0 - a.cos))
}

/// The answer of subproblem 1.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Sp1 {
    /// The angle.
    pub angle: Angle,
    /// True when p or q lies on the axis, so every angle is a solution (the angle is then 0).
    pub degenerate: bool,
}

/// Subproblem 1: θ minimising |R(k, θ) p − q| — exact when p and q have the same component
/// along k and the same distance from it. `tolerance` is the length below which the
/// components of p and q orthogonal to k count as zero (every θ is then a solution).
#[inline]
pub fn sp1(k: &Vector3<f64>, p: &Vector3<f64>, q: &Vector3<f64>, tolerance: f64) -> Sp1 {
    // With p⊥, q⊥ the components orthogonal to k: cos ∝ p⊥·q⊥ and sin ∝ k·(p⊥ × q⊥). The
    // components are formed first: p·q − (k·p)(k·q) and k·(p × q) are equal in exact arithmetic
    // but cancel to 2 % when p and q lie within 1e-7 of the axis (a wrist near its singularity).
    sp1_orthogonal(k, &(p - k * k.dot(p)), &(q - k * k.dot(q)), tolerance)
}

/// [`sp1`] of p and q already orthogonal to k (their components along k left out).
#[inline]
pub fn sp1_orthogonal(k: &Vector3<f64>, pp: &Vector3<f64>, qp: &Vector3<f64>, tolerance: f64) -> Sp1 {
    let c = pp.dot(qp);
    let s = k.dot(&pp.cross(qp));
    // sqrt, not hypot: no overflow at these magnitudes, and glibc's hypot is five times slower.
    let n = (c * c + s * s).sqrt();
    if n <= tolerance * tolerance || !n.is_finite() {
        return Sp1 { angle: Angle::ZERO, degenerate: true };
    }
    Sp1 { angle: Angle { cos: c / n, sin: s / n }, degenerate: false }
}

/// Up to two solutions of a subproblem with two roots, and how far from having any.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TwoRoots {
    /// The roots; equal when the solution is double or least squares.
    pub roots: [Angle; 2],
    /// The equation's derivative with respect to θ at each root (the two have opposite signs;
    /// both 0 at a double root): the families read their branch labels and singularity
    /// measures from it.
    pub slope: [f64; 2],
    /// How far the equation is from solvable: 0 when exact, else the least-squares residual
    /// (|C| − ρ for A cos θ + B sin θ = C, in the equation's units).
    pub residual: f64,
    /// ρ = hypot(A, B): the amplitude of the equation's left side. 0 when every θ gives the same
    /// value (the family's "infinitely many" case).
    pub amplitude: f64,
    /// δ with roots θ = φ ± δ, φ = atan2(B, A), as (cos δ, sin δ): a family whose A and B are
    /// constants of the arm keeps φ in radians and takes one atan2 for both roots.
    pub half: Angle,
}

/// Subproblem 4: θ with hᵀ R(k, θ) p = d. hᵀRp = (h·k)(k·p) + A cos θ + B sin θ with
/// A = h·p⊥ and B = h·(k × p); two roots θ = φ ± acos(C/ρ) for C = d − (h·k)(k·p),
/// ρ = hypot(A, B), φ = atan2(B, A); when |C| > ρ the nearest value, θ = φ or φ + π.
#[inline]
pub fn sp4(h: &Vector3<f64>, k: &Vector3<f64>, p: &Vector3<f64>, d: f64) -> TwoRoots {
    let kp = k.dot(p);
    let hk = h.dot(k);
    let a = h.dot(p) - hk * kp;
    let b = h.dot(&k.cross(p));
    let c = d - hk * kp;
    two_roots(a, b, c, None)
}

/// The roots of A cos θ + B sin θ = C (see [`sp4`]). `separation`, when the caller can compute
/// it without cancellation, is sqrt(ρ² − C²): near a double root 1 − (C/ρ)² keeps only the
/// square root of the precision (1e-14 of a 1e-7 rad separation is 2 % of it), while a family
/// whose structure makes it a cross product (|h × v|) keeps it all.
#[inline]
pub fn two_roots(a: f64, b: f64, c: f64, separation: Option<f64>) -> TwoRoots {
    let rho = (a * a + b * b).sqrt();
    if rho == 0.0 || !rho.is_finite() {
        return TwoRoots {
            roots: [Angle::ZERO; 2],
            slope: [0.0; 2],
            residual: c.abs(),
            amplitude: 0.0,
            half: Angle::ZERO,
        };
    }
    let (ca, sa) = (a / rho, b / rho);
    let g = c / rho;
    let (g, residual) = if g.abs() <= 1.0 { (g, 0.0) } else { (g.signum(), c.abs() - rho) };
    let root = match separation {
        Some(s) if residual == 0.0 => (s / rho).min(1.0),
        _ => (1.0 - g * g).max(0.0).sqrt(),
    };
    // cos(θ − φ) = g, sin(θ − φ) = ±root.
    let plus = Angle { cos: ca * g - sa * root, sin: sa * g + ca * root };
    let minus = Angle { cos: ca * g + sa * root, sin: sa * g - ca * root };
    // d/dθ (A cos θ + B sin θ) = ρ sin(φ − θ) = ∓ρ·root.
    TwoRoots {
        roots: [plus, minus],
        slope: [-rho * root, rho * root],
        residual,
        amplitude: rho,
        half: Angle { cos: g, sin: root },
    }
}

/// Subproblem 3: θ with |R(k, θ) p − q| = d, as subproblem 4 of qᵀ R(k, θ) p =
/// (|p|² + |q|² − d²)/2. The slopes are those of qᵀ R(k, θ) p, that is qᵀ(k × Rp): minus half
/// the derivative of the squared distance.
#[inline]
pub fn sp3(k: &Vector3<f64>, p: &Vector3<f64>, q: &Vector3<f64>, d: f64) -> TwoRoots {
    sp4(q, k, p, 0.5 * (p.norm_squared() + q.norm_squared() - d * d))
}

/// The answer of subproblem 2.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Sp2 {
    /// (θ1, θ2) of each solution.
    pub solutions: [(Angle, Angle); 2],
    /// γ of each solution: the intermediate vector c = R(k2, θ2) p is α k1 + β k2 + γ k1 × k2
    /// (opposite signs; both 0 when the two solutions coincide or are least squares).
    pub gamma: [f64; 2],
    /// How far the cones are from meeting: 0 when exact, else |c|² − |p|² of the nearest
    /// point (in the units of |p|²).
    pub residual: f64,
    /// Whether θ1 is arbitrary (c on k1: the first rotation does nothing to it).
    pub degenerate: bool,
}

/// Subproblem 2: θ1, θ2 with R(k1, θ1) R(k2, θ2) p = q for non-parallel k1, k2. The
/// intermediate c = R(k2, θ2) p = R(k1, −θ1) q keeps p's component on k2 and q's on k1 and has
/// |c| = |p|: c = α k1 + β k2 ± γ k1 × k2. When the cones do not meet, γ = 0 (the nearest
/// point). `tolerance` as in [`sp1`].
#[inline]
pub fn sp2(k1: &Vector3<f64>, k2: &Vector3<f64>, p: &Vector3<f64>, q: &Vector3<f64>, tolerance: f64) -> Sp2 {
    sp2_with(k1, k2, p, q, tolerance, None, false)
}

/// [`sp2`] with γ given by the caller when it can compute it without cancellation (for
/// k1 ⟂ k2 and p ⟂ k2 of unit length, γ = |k1 × q|; see [`two_roots`] for why), and, with
/// `first_only`, only the first solution's angles (the second left at 0, for a caller that
/// derives it from the first).
#[inline]
pub fn sp2_with(
    k1: &Vector3<f64>,
    k2: &Vector3<f64>,
    p: &Vector3<f64>,
    q: &Vector3<f64>,
    tolerance: f64,
    gamma: Option<f64>,
    first_only: bool,
) -> Sp2 {
    let k12 = k1.dot(k2);
    let s2 = 1.0 - k12 * k12;
    let (k1q, k2p) = (k1.dot(q), k2.dot(p));
    let alpha = (k1q - k12 * k2p) / s2;
    let beta = (k2p - k12 * k1q) / s2;
    let n = k1.cross(k2);
    // |c|² = α² + β² + 2αβ k12 + γ² s2 = |p|².
    let rest = p.norm_squared() - alpha * alpha - beta * beta - 2.0 * alpha * beta * k12;
    let (gamma, residual) = match gamma {
        Some(g) => (g, rest.min(0.0).abs()),
        None if rest >= 0.0 => ((rest / s2).sqrt(), 0.0),
        None => (0.0, -rest),
    };
    let base = k1 * alpha + k2 * beta;
    let mut solutions = [(Angle::ZERO, Angle::ZERO); 2];
    let mut degenerate = false;
    for (slot, g) in solutions.iter_mut().zip([gamma, -gamma]).take(if first_only { 1 } else { 2 }) {
        let c = base + n * g;
        let t2 = sp1(k2, p, &c, tolerance);
        let t1 = sp1(k1, &c, q, tolerance);
        degenerate |= t1.degenerate;
        *slot = (t1.angle, t2.angle);
    }
    Sp2 { solutions, gamma: [gamma, -gamma], residual, degenerate }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    fn unit() -> impl Strategy<Value = Vector3<f64>> {
        prop::array::uniform3(-1.0f64..1.0)
            .prop_filter("not tiny", |v| Vector3::from(*v).norm() > 0.1)
            .prop_map(|v| Vector3::from(v).normalize())
    }
    fn point() -> impl Strategy<Value = Vector3<f64>> {
        prop::array::uniform3(-10.0f64..10.0).prop_map(Vector3::from)
    }
    fn angle() -> impl Strategy<Value = f64> {
        -std::f64::consts::PI..std::f64::consts::PI
    }

    #[test]
    fn rotation_matrix_matches_nalgebra() {
        let k = Vector3::new(1.0, -2.0, 0.5).normalize();
        let a = Angle::from_radians(0.7);
        let r = nalgebra::Rotation3::from_axis_angle(&nalgebra::Unit::new_normalize(k), 0.7);
        assert!((a.rotation(&k) - r.matrix()).amax() < 1e-15);
        let v = Vector3::new(0.3, 4.0, -1.0);
        assert!((rotate(&k, a, &v) - r * v).amax() < 1e-14);
    }

    proptest! {
        // About half of the random pairs of sp2_without_solution_is_the_nearest_pair have an
        // exact solution and are rejected: the default limit of 1,024 rejects would stop a run
        // of more than about 800 cases (PROPTEST_CASES) before it found a failure.
        #![proptest_config(ProptestConfig { max_global_rejects: 1 << 20, ..ProptestConfig::default() })]

        #[test]
        fn sp1_rotates_p_onto_q(k in unit(), p in point(), t in angle()) {
            prop_assume!(p.cross(&k).norm() > 1e-3);
            let q = rotate(&k, Angle::from_radians(t), &p);
            let s = sp1(&k, &p, &q, 1e-12);
            prop_assert!(!s.degenerate);
            prop_assert!((rotate(&k, s.angle, &p) - q).norm() < 1e-12 * (1.0 + p.norm()));
            prop_assert!((s.angle.radians() - t).abs() < 1e-9 || (s.angle.radians() - t).abs() > std::f64::consts::TAU - 1e-9);
        }

        #[test]
        fn sp1_least_squares_minimises_the_distance(k in unit(), p in point(), q in point(), dt in -0.1f64..0.1) {
            // The least-squares angle is a minimum: turning either way does not bring Rp closer to q.
            prop_assume!(p.cross(&k).norm() > 1e-2 && q.cross(&k).norm() > 1e-2);
            let s = sp1(&k, &p, &q, 1e-12);
            let at = |a: Angle| (rotate(&k, a, &p) - q).norm();
            prop_assert!(at(s.angle) <= at(s.angle.plus(Angle::from_radians(dt))) + 1e-12);
        }

        #[test]
        fn sp4_roots_satisfy_the_equation(h in unit(), k in unit(), p in point(), t in angle()) {
            let d = h.dot(&rotate(&k, Angle::from_radians(t), &p));
            let r = sp4(&h, &k, &p, d);
            prop_assume!(r.amplitude > 1e-3);
            prop_assert_eq!(r.residual, 0.0);
            for root in r.roots {
                prop_assert!((h.dot(&rotate(&k, root, &p)) - d).abs() < 1e-11 * (1.0 + p.norm()));
            }
            // t is one of the two roots; their slopes have opposite signs.
            prop_assert!(r.roots.iter().any(|a| (a.minus(Angle::from_radians(t))).sin.abs() < 1e-6
                && a.minus(Angle::from_radians(t)).cos > 0.0));
            prop_assert!(r.slope[0] * r.slope[1] <= 0.0);
            // The slope is the derivative: compare with a central difference.
            for (root, slope) in r.roots.iter().zip(r.slope) {
                let f = |a: Angle| h.dot(&rotate(&k, a, &p));
                let e = Angle::from_radians(1e-6);
                let numeric = (f(root.plus(e)) - f(root.minus(e))) / 2e-6;
                prop_assert!((numeric - slope).abs() < 1e-6 * (1.0 + p.norm()));
            }
        }

        #[test]
        fn sp4_without_solution_gives_the_nearest_value(h in unit(), k in unit(), p in point(), extra in 0.01f64..5.0) {
            let kp = k.dot(&p);
            let hk = h.dot(&k);
            let r0 = sp4(&h, &k, &p, 0.0);
            prop_assume!(r0.amplitude > 1e-3);
            let d = hk * kp + r0.amplitude + extra;
            let r = sp4(&h, &k, &p, d);
            prop_assert!((r.residual - extra).abs() < 1e-9 * (1.0 + d.abs()));
            // The maximum of hᵀRp: both roots at it, and it is the largest value.
            let best = h.dot(&rotate(&k, r.roots[0], &p));
            prop_assert!((best - (hk * kp + r.amplitude)).abs() < 1e-9 * (1.0 + p.norm()));
            prop_assert_eq!(r.roots[0], r.roots[1]);
        }

        #[test]
        fn sp3_roots_are_at_the_distance(k in unit(), p in point(), q in point(), t in angle()) {
            let d = (rotate(&k, Angle::from_radians(t), &p) - q).norm();
            let r = sp3(&k, &p, &q, d);
            prop_assume!(r.amplitude > 1e-3);
            for root in r.roots {
                let got = (rotate(&k, root, &p) - q).norm();
                prop_assert!((got - d).abs() < 1e-9 * (1.0 + d), "{} vs {}", got, d);
            }
        }

        #[test]
        fn sp2_angles_rotate_p_onto_q(k1 in unit(), k2 in unit(), p in point(), t1 in angle(), t2 in angle()) {
            prop_assume!(k1.cross(&k2).norm() > 0.05);
            let (a1, a2) = (Angle::from_radians(t1), Angle::from_radians(t2));
            let q = rotate(&k1, a1, &rotate(&k2, a2, &p));
            let s = sp2(&k1, &k2, &p, &q, 1e-12);
            prop_assume!(!s.degenerate && s.gamma[0].abs() > 1e-3 * p.norm());
            prop_assert!(s.residual < 1e-9 * (1.0 + p.norm_squared()));
            for (b1, b2) in s.solutions {
                let got = rotate(&k1, b1, &rotate(&k2, b2, &p));
                prop_assert!((got - q).norm() < 1e-9 * (1.0 + p.norm()), "{} vs {}", got, q);
            }
            // The given pair is one of the two.
            let close = |a: Angle, b: Angle| { let d = a.minus(b); d.cos > 0.0 && d.sin.abs() < 1e-6 };
            prop_assert!(s.solutions.iter().any(|(b1, b2)| close(*b1, a1) && close(*b2, a2)));
        }

        #[test]
        fn sp2_without_solution_is_the_nearest_pair(k1 in unit(), k2 in unit(), p in point(), q in point()) {
            // No exact solution: the least-squares c lies on both planes (k1·c = k1·q,
            // k2·c = k2·p) at the foot nearest the origin; the angles then rotate p to c and c
            // onto q's cone as closely as the axes allow.
            prop_assume!(k1.cross(&k2).norm() > 0.05);
            let s = sp2(&k1, &k2, &p, &q, 1e-12);
            prop_assume!(s.residual > 0.0);
            prop_assert_eq!(s.solutions[0], s.solutions[1]);
            prop_assert!(s.gamma == [0.0, -0.0] || s.gamma == [0.0, 0.0]);
        }
    }
}
