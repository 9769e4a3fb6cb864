//! The closed form of each family as a sequence of subproblems on the arm's axes at q = 0
//! (E_i is the rotation by q_i about axis i, R_i its rotation part; T the target tool pose,
//! T(0) the tool pose at q = 0, so E_1 ⋯ E_6 = T T(0)⁻¹).
//!
//! **Spherical wrist** (both shoulder kinds): the wrist centre W is fixed by E_4, E_5, E_6, so
//! its target position W_t = T·(T(0)⁻¹ W_0) depends on q1..q3 alone; the orientation
//! R_4 R_5 R_6 = (R_1 R_2 R_3)ᵀ R_T R(0)ᵀ then gives q4, q5 by subproblem 2 (R_4 R_5 h_6 must
//! equal it times h_6) and q6 by subproblem 1.
//! - axes 2 ∥ 3 (h): rotations about h keep the component along h, so hᵀR_1ᵀ(W_t − p_1) =
//!   hᵀ(W_0 − p_1) gives q1 (subproblem 4, two roots: the shoulder); E_2 keeps distances from
//!   p_2, so |E_3 W_0 − p_2| = |E_1⁻¹W_t − p_2| gives q3 (subproblem 3, two roots: the elbow);
//!   q2 by subproblem 1.
//! - axes 1 and 2 meeting at o: E_1, E_2 keep distances from o, so |E_3 W_0 − o| = |W_t − o|
//!   gives q3 (subproblem 3: the elbow), then R_1 R_2 (E_3 W_0 − o) = W_t − o gives q1, q2
//!   (subproblem 2: the shoulder).
//!
//! **Three parallel axes** 2 ∥ 3 ∥ 4 (h) with axes 5 and 6 meeting at W (Universal Robots): W
//! is fixed by E_5, E_6 and rotations about h keep components along h, so q1 comes from W_t as
//! above (subproblem 4); then hᵀR_1ᵀ R_T R(0)ᵀ h_6 = hᵀR_5 h_6 gives q5 (subproblem 4: the wrist),
//! R_6 (R_1ᵀR_T R(0)ᵀ)ᵀh = R_5ᵀ h gives q6 (subproblem 1), the rotation q2 + q3 + q4 about h follows
//! (subproblem 1), and a point p_4 of axis 4, which E_4 fixes, lands where E_2 E_3 must carry it
//! (E_2 E_3 E_4 turns by θ2 + θ3 + θ4 about h and carries W_0 to E_1⁻¹W_t: p_4 lands at
//! E_1⁻¹W_t + R_h(θ2 + θ3 + θ4)(p_4 − W_0)): q3 by subproblem 3 (the elbow), q2 by subproblem 1,
//! q4 from the sum.
//!
//! **Labels**, the same geometric signs for every family (each subproblem's two roots have
//! opposite signs of its derivative, and each sign changes only through its singularity):
//! - shoulder: σ_s = (W − p_1)·(h_1 × h_2), the side of the plane through axis 1 parallel to
//!   axis 2 on which the wrist point lies (W the wrist centre; for three parallel axes the
//!   point where axes 5 and 6 meet). *Front* is the side the wrist point is on at q = 0.
//! - elbow: σ_e = h·((W − p_3) × (p_3 − p_2)), the turn from upper arm to forearm about the
//!   elbow axis (for three parallel axes the forearm ends on axis 4). *Up* when σ_e σ_s > 0:
//!   on the seed's arm, the elbow above the shoulder–wrist line with axis 1 pointing up, for
//!   either shoulder (with axis 2 oriented along axis 3, the product does not depend on how
//!   the model orients axis 2).
//! - wrist: σ_w = (h_4 × h_6)·h_5. *Positive* when σ_w > 0: sin θ5 > 0 on the seed's arm.
//!
//! The same quantities, normalised, are the singularity measures ([`FamilySolver::measures`]):
//! each is 0 exactly where the two roots of its subproblem merge.

use std::f64::consts::PI;

use nalgebra::{Matrix6xX, Vector3};

use super::chain::{Chain, perpendicular};
use super::classify::{Family, nearest_point};
use super::subproblems::{Angle, TwoRoots, rotate, sp1, sp1_orthogonal, sp2, sp2_with, sp4, two_roots};
use crate::kinematics::angles::wrap_to_pi;
use crate::kinematics::inverse::{Configuration, Degeneracy, Elbow, Shoulder, Unreachable, Wrist};
use crate::kinematics::pose::Pose;
use crate::kinematics::singularity::SingularityMeasures;

/// One branch before verification: the joint angles, their label and degeneracies.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Branch {
    /// The six joint angles.
    pub angles: [Angle; 6],
    /// The same in radians, each in (−π, π] (taken once per subproblem root and shared).
    pub q: [f64; 6],
    /// The branch label.
    pub configuration: Configuration,
    /// Which subproblems had a double or arbitrary root.
    pub degenerate: Degeneracy,
    /// How many leading angles are those of the branch before it in the output (its
    /// forward-kinematics prefix can be reused); 0 for the first.
    pub shared: usize,
}

impl Default for Branch {
    fn default() -> Self {
        Self {
            angles: [Angle::ZERO; 6],
            q: [0.0; 6],
            configuration: Configuration::default(),
            degenerate: Degeneracy::default(),
            shared: 0,
        }
    }
}

/// Below this |sin| of its root separation an elbow (subproblem 3) root counts as double:
/// the square root of cos's rounding at the reach boundary.
const ELBOW_DEGENERATE: f64 = 1e-7;
/// Below this the wrist measure (dimensionless) counts as singular.
const WRIST_DEGENERATE: f64 = 1e-10;
/// Below this times the arm's size (mm) the shoulder measure counts as singular.
const SHOULDER_DEGENERATE: f64 = 1e-10;
/// Reach slack: a point this far (relative to the arm's size) beyond reach is taken as on the
/// boundary (rounding of a target computed by forward kinematics).
const REACH_SLACK: f64 = 1e-9;

/// Constants of a spherical wrist with h_4 ⟂ h_5 ⟂ h_6 at q = 0, in the frame
/// (e_4, e_5, e_3) = (h_4, h_5, h_4 × h_5): with t = R_4 R_5 R_6 h_6, θ5 = φ0 − δ where
/// cos δ = h_4·t and sin δ = |h_4 × t| (φ0 the angle about h_5 from h_6 to h_4), and
/// (cos θ4, sin θ4) = (e_3·t, −e_5·t) / sin δ; θ6 turns x_6 onto R_5ᵀ R_4ᵀ R_4 R_5 R_6 x_6, those
/// two rotations taken in the frame's coordinates. No subproblem and no matrix per branch.
#[derive(Clone, Copy, Debug, PartialEq)]
struct OrthoWrist {
    e3: Vector3<f64>,
    phi0: Angle,
    /// 2φ0.
    two_phi0: Angle,
    /// x_6 and h_6 × x_6 in the frame's coordinates (e_4, e_5, e_3).
    x6: [f64; 3],
    y6: [f64; 3],
}

/// The solver of one family on an ideal arm.
#[derive(Clone, Debug, PartialEq)]
pub struct FamilySolver {
    family: Family,
    h: [Vector3<f64>; 6],
    p: [Vector3<f64>; 6],
    /// The wrist point at q = 0: the wrist centre, or where axes 5 and 6 meet.
    w0: Vector3<f64>,
    /// The wrist point in the tool frame (it moves with the tool).
    w_tool: Vector3<f64>,
    /// The tool pose at q = 0, inverted.
    home_inv: Pose,
    /// R(0)ᵀ h_6 and R(0)ᵀ x_6 (R(0) the tool's rotation at q = 0): the target rotation times
    /// them is R_1 ⋯ R_6 h_6 and R_1 ⋯ R_6 x_6, the only two columns of it a spherical wrist
    /// reads (two matrix–vector products per pose instead of matrix products per branch).
    home_h6: Vector3<f64>,
    home_x6: Vector3<f64>,
    /// The shoulder's pivot on axis 1: the point nearest axis 2 (where they meet, if they do).
    pivot1: Vector3<f64>,
    /// The point of axis 2 the elbow's distance is measured from (the pivot for meeting axes).
    pivot2: Vector3<f64>,
    /// hᵀ(W_0 − p_1) for subproblem 4 of q1 (parallel shoulders).
    delta1: f64,
    /// Subproblem 3 of q3: p = (point moved by axis 3) − p_3, q = pivot2 − p_3.
    sp3_p: Vector3<f64>,
    sp3_q: Vector3<f64>,
    /// That subproblem as A cos θ3 + B sin θ3 = C0 − d²/2 (d the distance).
    sp3_abc: [f64; 3],
    /// sign(h_2·h_3) (and sign(h_2·h_4)): to orient the elbow axis along axis 2.
    s3: f64,
    s4: f64,
    /// Front is the side with this sign of σ_s.
    front_sign: f64,
    /// A unit vector ⟂ h_6 (subproblem 1 of q6) and one ⟂ h (q2 + q3 + q4).
    x6: Vector3<f64>,
    xh: Vector3<f64>,
    /// For a wrist with h_5 ⟂ h_4 and h_5 ⟂ h_6: 2φ0, φ0 the angle about h_5 from h_6 to h_4 at
    /// q = 0. The second wrist solution is then (θ4 + π, 2φ0 − θ5, θ6 + π): no subproblem and no
    /// atan2 for it.
    wrist_mirror: Option<Angle>,
    /// 2φ0 in radians.
    wrist_mirror_radians: f64,
    /// The same wrist's constants for its closed form by projections (see [`OrthoWrist`]).
    ortho_wrist: Option<OrthoWrist>,
    /// φ = atan2(B, A) of q3's subproblem (and q5's for three parallel axes): constants of the
    /// arm, so each pair of roots φ ± δ costs one atan2.
    phi3: f64,
    phi5: f64,
    /// Three parallel axes with h ⟂ h_5 ⟂ h_6 (every UR): q5's roots from a cross product.
    q5_separation: bool,
    /// The same arms: −2β as an angle and in radians, β the angle about h_5 from h to h_6 at
    /// q = 0. R_h(θ) R_5(θ5) R_6(θ6) = R_h(θ + π) R_5(−2β − θ5) R_6(θ6 + π) (a half turn about
    /// h reverses h_5 and, turned by β, is one about h_6), so the second wrist root needs no
    /// subproblem and no atan2.
    wrist_turn: Option<(Angle, f64)>,
    /// Parallel axes 2 and 3: sp3_p and sp3_q without their components along h_2, and the first
    /// turned a quarter about h_3 (h_3 × it): (R_3 sp3_p − sp3_q)⊥ from cos θ3 and sin θ3.
    elbow_p: Vector3<f64>,
    elbow_p_turned: Vector3<f64>,
    elbow_q: Vector3<f64>,
    /// h ⟂ h_5 ⟂ h_6 (three parallel axes): h_5 × h and h_6 × h_5, for R_5ᵀ h and R_6ᵀ h_5.
    h5_x_h: Vector3<f64>,
    h6_x_h5: Vector3<f64>,
    /// Three parallel axes: p_4 − W_0 as its component along h, the rest, and that rest turned
    /// a quarter about h (h × it): R_h(θ)(p_4 − W_0) from cos θ and sin θ.
    p4_along: Vector3<f64>,
    p4_perp: Vector3<f64>,
    p4_turned: Vector3<f64>,
    /// Normalisers of the measures: |h_1 × h_2|, the elbow's two lever lengths, |h_4 × h_5|².
    shoulder_norm: f64,
    elbow_norm: f64,
    wrist_sin2: f64,
    /// The arm's size, mm.
    scale: f64,
}

impl FamilySolver {
    /// The solver of `family` for an ideal arm of it.
    pub fn new(family: Family, chain: &Chain) -> Self {
        let (h, p) = (*chain.axes(), *chain.points());
        let home_inv = chain.home().inverse();
        let scale = chain.scale();
        let w0 = match family {
            Family::ThreeParallel => nearest_point(&[(h[4], p[4]), (h[5], p[5])]),
            _ => nearest_point(&[(h[3], p[3]), (h[4], p[4]), (h[5], p[5])]),
        };
        let pivot1 = nearest_point(&[(h[0], p[0]), (h[1], p[1])]);
        // The foot on axis 1 of the common perpendicular (for parallel shoulders any point of
        // axis 1 gives the same equations; this one is the natural shoulder).
        let pivot1 = p[0] + h[0] * h[0].dot(&(pivot1 - p[0]));
        let o12 = nearest_point(&[(h[0], p[0]), (h[1], p[1])]);
        let pivot2 = match family {
            Family::SphericalWristIntersecting => o12,
            _ => p[1] + h[1] * h[1].dot(&(o12 - p[1])),
        };
        let moved = if family == Family::ThreeParallel { p[3] } else { w0 };
        let sp3_p = moved - p[2];
        let sp3_q = pivot2 - p[2];
        let sign = |x: f64| if x < 0.0 { -1.0 } else { 1.0 };
        let (s3, s4) = (sign(h[1].dot(&h[2])), sign(h[1].dot(&h[3])));
        let n12 = h[0].cross(&h[1]);
        let sigma0 = (w0 - pivot1).dot(&n12);
        let front_sign = if sigma0.abs() > 1e-6 * scale { sign(sigma0) } else { 1.0 };
        let wrist_mirror = (family != Family::ThreeParallel
            && h[4].dot(&h[3]).abs() < 1e-12
            && h[4].dot(&h[5]).abs() < 1e-12)
            .then(|| {
                let phi0 = sp1(&h[4], &h[5], &h[3], 1e-12).angle;
                phi0.plus(phi0)
            });
        let perp = |v: &Vector3<f64>| (v - h[2] * h[2].dot(v)).norm();
        let elbow_norm = match family {
            // |(W − p_3)⊥| |(p_3 − p_2)⊥| about axis 3.
            Family::ThreeParallel => perp(&(p[3] - p[2])) * perp(&(p[2] - pivot2)),
            _ => perp(&(w0 - p[2])) * perp(&(p[2] - pivot2)),
        };
        let k45 = h[3].dot(&h[4]);
        let p4_w0 = p[3] - w0;
        let p4_along = h[1] * h[1].dot(&p4_w0);
        let off_h2 = |v: &Vector3<f64>| v - h[1] * h[1].dot(v);
        let elbow_p = off_h2(&sp3_p);
        let x6 = perpendicular(&h[5]);
        let ortho_wrist = wrist_mirror.map(|two_phi0| {
            let e3 = h[3].cross(&h[4]).normalize();
            let coords = |v: &Vector3<f64>| [h[3].dot(v), h[4].dot(v), e3.dot(v)];
            OrthoWrist {
                e3,
                phi0: sp1(&h[4], &h[5], &h[3], 1e-12).angle,
                two_phi0,
                x6: coords(&x6),
                y6: coords(&h[5].cross(&x6)),
            }
        });
        Self {
            family,
            h,
            p,
            w0,
            w_tool: home_inv.transform_point(&w0),
            home_h6: home_inv.rotation * h[5],
            home_x6: home_inv.rotation * x6,
            home_inv,
            pivot1,
            pivot2,
            delta1: h[1].dot(&(w0 - pivot1)),
            sp3_p,
            sp3_q,
            sp3_abc: {
                // sp3 = sp4(q, k, p, (|p|² + |q|² − d²)/2): A = q·p − (q·k)(k·p), B = q·(k × p).
                let (k, p, q) = (h[2], sp3_p, sp3_q);
                let (kp, qk) = (k.dot(&p), q.dot(&k));
                [q.dot(&p) - qk * kp, q.dot(&k.cross(&p)), 0.5 * (p.norm_squared() + q.norm_squared()) - qk * kp]
            },
            s3,
            s4,
            front_sign,
            x6,
            xh: perpendicular(&h[1]),
            wrist_mirror,
            wrist_mirror_radians: wrist_mirror.map_or(0.0, |a| a.radians()),
            ortho_wrist,
            phi3: {
                let (k, p, q) = (h[2], sp3_p, sp3_q);
                let a = q.dot(&p) - q.dot(&k) * k.dot(&p);
                q.dot(&k.cross(&p)).atan2(a)
            },
            phi5: {
                let (hh, k, p) = (h[1], h[4], h[5]);
                let a = hh.dot(&p) - hh.dot(&k) * k.dot(&p);
                hh.dot(&k.cross(&p)).atan2(a)
            },
            q5_separation: family == Family::ThreeParallel
                && h[1].dot(&h[4]).abs() < 1e-12
                && h[4].dot(&h[5]).abs() < 1e-12,
            wrist_turn: (family == Family::ThreeParallel
                && h[1].dot(&h[4]).abs() < 1e-12
                && h[4].dot(&h[5]).abs() < 1e-12)
                .then(|| {
                    let beta = sp1(&h[4], &h[1], &h[5], 1e-12).angle;
                    let turn = beta.plus(beta).negative();
                    (turn, turn.radians())
                }),
            elbow_p,
            elbow_p_turned: h[2].cross(&elbow_p),
            elbow_q: off_h2(&sp3_q),
            h5_x_h: h[4].cross(&h[1]),
            h6_x_h5: h[5].cross(&h[4]),
            p4_along,
            p4_perp: p4_w0 - p4_along,
            p4_turned: h[1].cross(&(p4_w0 - p4_along)),
            shoulder_norm: n12.norm(),
            elbow_norm: elbow_norm.max(f64::MIN_POSITIVE),
            wrist_sin2: 1.0 - k45 * k45,
            scale,
        }
    }

    /// The family.
    pub fn family(&self) -> Family {
        self.family
    }

    /// Whether the second wrist solution is the first's mirror (θ4 + π, 2φ0 − θ5, θ6 + π): a
    /// spherical wrist with h_5 ⟂ h_4 and h_5 ⟂ h_6.
    pub fn wrist_mirrored(&self) -> bool {
        self.wrist_mirror.is_some()
    }

    /// The wrist point at q = 0 (the wrist centre, or where axes 5 and 6 meet), world.
    pub fn wrist_point(&self) -> Vector3<f64> {
        self.w0
    }

    /// Every branch of `target` (or only `only`) into `out`; returns how many. A branch whose
    /// subproblem has no solution is left out; `Err` when none is left (the first reason).
    pub fn solve(
        &self,
        target: &Pose,
        only: Option<Configuration>,
        out: &mut [Branch; 8],
    ) -> Result<usize, Unreachable> {
        match self.family {
            Family::SphericalWristParallel => self.spherical_parallel(target, only, out),
            Family::SphericalWristIntersecting => self.spherical_intersecting(target, only, out),
            Family::ThreeParallel => self.three_parallel(target, only, out),
        }
    }

    /// Whether some branch reaches `target`, without solving the wrist: the reach check of a
    /// whole path.
    pub fn reach(&self, target: &Pose) -> Result<(), Unreachable> {
        let wt = target.transform_point(&self.w_tool);
        match self.family {
            Family::SphericalWristIntersecting => self.elbow_roots(&(wt - self.pivot2).norm()).map(|_| ()),
            Family::SphericalWristParallel => {
                let r1 = self.shoulder_roots(&wt)?;
                let mut first = None;
                for a1 in r1.roots {
                    let w = self.p[0] + rotate(&self.h[0], a1.negative(), &(wt - self.p[0]));
                    match self.elbow_roots(&(w - self.pivot2).norm()) {
                        Ok(_) => return Ok(()),
                        Err(e) => first = first.or(Some(e)),
                    }
                }
                Err(first.expect("two roots"))
            }
            // The elbow's reach depends on the wrist solution: solve, without verification.
            Family::ThreeParallel => self.three_parallel(target, None, &mut [Branch::default(); 8]).map(|_| ()),
        }
    }

    /// q1 of a parallel shoulder: dᵀ R(h_1, θ) h_2 = hᵀ(W_0 − p_1), d = W_t − p_1. Its derivative
    /// (W − p_1)·(h_1 × h_2(q)) is σ_s.
    fn shoulder_roots(&self, wt: &Vector3<f64>) -> Result<TwoRoots, Unreachable> {
        let d = wt - self.pivot1;
        let mut r = sp4(&d, &self.h[0], &self.h[1], self.delta1);
        if r.residual > REACH_SLACK * self.scale {
            // |C| > ρ: the wrist point is nearer axis 1 than the offset along axis 2 allows.
            let axis_distance = (d - self.h[0] * self.h[0].dot(&d)).norm();
            return Err(Unreachable::Shoulder {
                distance: axis_distance,
                limit: axis_distance + r.residual / self.shoulder_norm,
            });
        }
        if r.amplitude <= SHOULDER_DEGENERATE * self.scale {
            // On axis 1 (offset-free shoulder): any q1; 0 and π, as the seed's solver chose.
            r.roots = [Angle::ZERO, Angle::ZERO.flip()];
            r.slope = [0.0; 2];
        }
        Ok(r)
    }

    /// q3 from the distance |E_3 X_0 − pivot2| = `distance`: subproblem 3, whose A, B and the
    /// constant part of C are constants of the arm.
    fn elbow_roots(&self, distance: &f64) -> Result<TwoRoots, Unreachable> {
        let [a, b, c0] = self.sp3_abc;
        let r = two_roots(a, b, c0 - 0.5 * distance * distance, None);
        if r.residual > 0.0 {
            // qᵀRp ranges over base ± ρ: the distance over [near, far].
            let (pp, qq) = (self.sp3_p.norm_squared(), self.sp3_q.norm_squared());
            let base = self.sp3_q.dot(&self.h[2]) * self.sp3_p.dot(&self.h[2]);
            let far = (pp + qq - 2.0 * (base - r.amplitude)).max(0.0).sqrt();
            let near = (pp + qq - 2.0 * (base + r.amplitude)).max(0.0).sqrt();
            let slack = REACH_SLACK * self.scale;
            if *distance > far + slack {
                return Err(Unreachable::TooFar { distance: *distance, limit: far });
            }
            if *distance < near - slack {
                return Err(Unreachable::TooClose { distance: *distance, limit: near });
            }
        }
        Ok(r)
    }

    fn shoulder_labels(&self, slope: &[f64; 2]) -> [(Shoulder, bool); 2] {
        let degenerate = slope[0].abs() <= SHOULDER_DEGENERATE * self.scale * self.shoulder_norm;
        let front0 = slope[0] * self.front_sign >= 0.0;
        let label = |front: bool| if front { Shoulder::Front } else { Shoulder::Back };
        [(label(front0), degenerate), (label(!front0), degenerate)]
    }

    /// Elbow labels of the two roots of subproblem 3 given the shoulder's σ_s: σ_e (aligned
    /// with axis 2) is minus s3 times the subproblem's slope.
    fn elbow_labels(&self, r: &TwoRoots, sigma_s: f64) -> [(Elbow, bool); 2] {
        let degenerate = r.amplitude <= 0.0 || r.slope[0].abs() <= ELBOW_DEGENERATE * r.amplitude;
        let sigma_s = if sigma_s == 0.0 { self.front_sign } else { sigma_s };
        let up0 = -self.s3 * r.slope[0] * sigma_s > 0.0;
        let label = |up: bool| if up { Elbow::Up } else { Elbow::Down };
        [(label(up0), degenerate), (label(!up0), degenerate)]
    }

    // Index loops over each pair of roots: array iterators copy the pairs and keep their own
    // counters.
    #[allow(clippy::needless_range_loop)]
    fn spherical_parallel(
        &self,
        target: &Pose,
        only: Option<Configuration>,
        out: &mut [Branch; 8],
    ) -> Result<usize, Unreachable> {
        let h = &self.h;
        let wt = target.transform_point(&self.w_tool);
        let (v6, vx) = (target.rotation * self.home_h6, target.rotation * self.home_x6);
        let r1 = self.shoulder_roots(&wt)?;
        let d = wt - self.pivot1;
        let mut n = 0;
        let mut first_error = None;
        let shoulders = self.shoulder_labels(&r1.slope);
        for i1 in 0..2 {
            let (a1, (shoulder, s_deg), sigma_s) = (r1.roots[i1], shoulders[i1], r1.slope[i1]);
            if only.is_some_and(|c| c.shoulder != shoulder) {
                continue;
            }
            let at_shoulder = n;
            let q1 = a1.radians();
            // E_1⁻¹ W_t: where E_2 E_3 must carry W_0.
            let w = self.pivot1 + rotate(&h[0], a1.negative(), &d);
            let wp = w - self.pivot2;
            let r3 = match self.elbow_roots(&wp.norm()) {
                Ok(r) => r,
                Err(e) => {
                    first_error.get_or_insert(e);
                    continue;
                }
            };
            let wp_perp = wp - h[1] * h[1].dot(&wp);
            // R_1ᵀ R_T R(0)ᵀ on h_6 and x_6.
            let (u6, ux) = (rotate(&h[0], a1.negative(), &v6), rotate(&h[0], a1.negative(), &vx));
            let q3s = root_radians(self.phi3, &r3);
            let elbows = self.elbow_labels(&r3, sigma_s);
            for i3 in 0..2 {
                let (a3, q3, (elbow, e_deg)) = (r3.roots[i3], q3s[i3], elbows[i3]);
                if only.is_some_and(|c| c.elbow != elbow) {
                    continue;
                }
                // (R_3 sp3_p − sp3_q)⊥ onto (E_1⁻¹ W_t − pivot2)⊥ about h_2.
                let v = self.elbow_p * a3.cos + self.elbow_p_turned * a3.sin - self.elbow_q;
                let a2 = sp1_orthogonal(&h[1], &v, &wp_perp, 1e-12 * self.scale).angle;
                // Axes 2 and 3 are parallel on the ideal arm (h_3 = s3 h_2): R_2 R_3 is one
                // rotation about h_2, by θ2 + s3 θ3.
                let a23 = a2.plus(if self.s3 < 0.0 { a3.negative() } else { a3 });
                let (t6, tx) = (rotate(&h[1], a23.negative(), &u6), rotate(&h[1], a23.negative(), &ux));
                let prefix = ([a1, a2, a3], [q1, a2.radians(), q3]);
                let degenerate = Degeneracy { shoulder: s_deg, elbow: e_deg, wrist: false };
                let lead = usize::from(n > at_shoulder);
                n = self.wrist(&t6, &tx, prefix, shoulder, elbow, degenerate, only, out, n, lead);
            }
        }
        if n == 0 { Err(first_error.unwrap_or(Unreachable::NoSolution)) } else { Ok(n) }
    }

    fn spherical_intersecting(
        &self,
        target: &Pose,
        only: Option<Configuration>,
        out: &mut [Branch; 8],
    ) -> Result<usize, Unreachable> {
        let h = &self.h;
        let wt = target.transform_point(&self.w_tool);
        let (v6, vx) = (target.rotation * self.home_h6, target.rotation * self.home_x6);
        let y = wt - self.pivot2;
        let r3 = self.elbow_roots(&y.norm())?;
        let mut n = 0;
        let mut first_error = None;
        let q3s = root_radians(self.phi3, &r3);
        for (e, a3) in r3.roots.into_iter().enumerate() {
            let x = rotate(&h[2], a3, &self.sp3_p) - self.sp3_q;
            let s = sp2(&h[0], &h[1], &x, &y, 1e-12 * self.scale);
            if s.residual > REACH_SLACK * self.scale * self.scale {
                first_error.get_or_insert(Unreachable::Shoulder { distance: y.norm(), limit: x.norm() });
                continue;
            }
            // σ_s = c·(h_1 × h_2) = γ |h_1 × h_2|² for c = R_2 x.
            let n2 = self.shoulder_norm * self.shoulder_norm;
            let slopes = [s.gamma[0] * n2, s.gamma[1] * n2];
            let shoulders = self.shoulder_labels(&slopes);
            for ((a1, a2), ((shoulder, s_deg), sigma_s)) in
                s.solutions.into_iter().zip(shoulders.into_iter().zip(slopes))
            {
                if only.is_some_and(|c| c.shoulder != shoulder) {
                    continue;
                }
                let [first, second] = self.elbow_labels(&r3, sigma_s);
                let (elbow, e_deg) = if e == 0 { first } else { second };
                if only.is_some_and(|c| c.elbow != elbow) {
                    continue;
                }
                // R_3ᵀ R_2ᵀ R_1ᵀ R_T R(0)ᵀ on h_6 and x_6.
                let back = |v: &Vector3<f64>| {
                    rotate(&h[2], a3.negative(), &rotate(&h[1], a2.negative(), &rotate(&h[0], a1.negative(), v)))
                };
                let degenerate = Degeneracy { shoulder: s_deg || s.degenerate, elbow: e_deg, wrist: false };
                let prefix = ([a1, a2, a3], [a1.radians(), a2.radians(), q3s[e]]);
                n = self.wrist(&back(&v6), &back(&vx), prefix, shoulder, elbow, degenerate, only, out, n, 0);
            }
        }
        if n == 0 { Err(first_error.unwrap_or(Unreachable::NoSolution)) } else { Ok(n) }
    }

    /// The two wrist solutions of a spherical wrist: `target6` and `rwx` are R_4 R_5 R_6 h_6
    /// and R_4 R_5 R_6 x_6 (= (R_1 R_2 R_3)ᵀ R_T R(0)ᵀ on h_6 and x_6).
    #[allow(clippy::too_many_arguments)]
    #[inline(always)]
    fn wrist(
        &self,
        target6: &Vector3<f64>,
        rwx: &Vector3<f64>,
        prefix: ([Angle; 3], [f64; 3]),
        shoulder: Shoulder,
        elbow: Elbow,
        degenerate: Degeneracy,
        only: Option<Configuration>,
        out: &mut [Branch; 8],
        mut n: usize,
        lead: usize,
    ) -> usize {
        let h = &self.h;
        // The first branch shares `lead` angles with the one before it, the second the first's
        // three.
        let mut shared = lead;
        let target6 = *target6;
        if let Some(o) = &self.ortho_wrist {
            let t = &target6;
            let (t4, t5, t3) = (h[3].dot(t), h[4].dot(t), o.e3.dot(t));
            // |h_4 × t|, exact near the singularity; at it the general form below decides.
            let sd = (t3 * t3 + t5 * t5).sqrt();
            if sd > WRIST_DEGENERATE {
                let a5 = o.phi0.minus(Angle { cos: t4, sin: sd });
                let a4 = Angle { cos: t3 / sd, sin: -t5 / sd };
                let (r4, r5, r3) = (h[3].dot(rwx), h[4].dot(rwx), o.e3.dot(rwx));
                // R_4ᵀ, then R_5ᵀ, in (e_4, e_5, e_3) coordinates.
                let (r5, r3) = (a4.cos * r5 + a4.sin * r3, a4.cos * r3 - a4.sin * r5);
                let (r4, r3) = (a5.cos * r4 - a5.sin * r3, a5.sin * r4 + a5.cos * r3);
                let c = o.x6[0] * r4 + o.x6[1] * r5 + o.x6[2] * r3;
                let s = o.y6[0] * r4 + o.y6[1] * r5 + o.y6[2] * r3;
                let norm = (c * c + s * s).sqrt();
                let a6 = if norm > 0.0 { Angle { cos: c / norm, sin: s / norm } } else { Angle::ZERO };
                let (q4, q5, q6) = (a4.radians(), a5.radians(), a6.radians());
                let ([p1, p2, p3], [q1, q2, q3]) = prefix;
                // Each solution written where it goes.
                let mut put = |angles: [Angle; 3], qs: [f64; 3], wrist: Wrist| {
                    let configuration = Configuration { shoulder, elbow, wrist };
                    if only.is_some_and(|c| c != configuration) {
                        return;
                    }
                    out[n] = Branch {
                        angles: [p1, p2, p3, angles[0], angles[1], angles[2]],
                        q: [q1, q2, q3, qs[0], qs[1], qs[2]],
                        configuration,
                        degenerate,
                        shared,
                    };
                    shared = 3;
                    n += 1;
                };
                // σ_w = −|h_4 × t| < 0 for the first solution: it is the negative wrist.
                put([a4, a5, a6], [q4, q5, q6], Wrist::Negative);
                put(
                    [a4.flip(), o.two_phi0.minus(a5), a6.flip()],
                    [wrap_to_pi(q4 + PI), wrap_to_pi(self.wrist_mirror_radians - q5), wrap_to_pi(q6 + PI)],
                    Wrist::Positive,
                );
                return n;
            }
        }
        // An orthogonal wrist: γ = |h_4 × R h_6|, exact near the singularity.
        let gamma = self.wrist_mirror.map(|_| h[3].cross(&target6).norm());
        let s = sp2_with(&h[3], &h[4], &h[5], &target6, 1e-12, gamma, self.wrist_mirror.is_some());
        let sigma0 = -s.gamma[0] * self.wrist_sin2;
        let w_deg = s.degenerate || sigma0.abs() <= WRIST_DEGENERATE;
        let positive0 = sigma0 > 0.0;
        let sixth = |a4: Angle, a5: Angle| {
            sp1(&h[5], &self.x6, &rotate(&h[4], a5.negative(), &rotate(&h[3], a4.negative(), rwx)), 1e-12).angle
        };
        let (a4, a5) = s.solutions[0];
        let a6 = sixth(a4, a5);
        let first = ([a4, a5, a6], [a4.radians(), a5.radians(), a6.radians()]);
        let second = match (self.wrist_mirror, w_deg) {
            // Singular: both wrist branches are the same representative.
            (_, true) => first,
            (Some(two_phi0), false) => {
                let [q4, q5, q6] = first.1;
                (
                    [a4.flip(), two_phi0.minus(a5), a6.flip()],
                    [wrap_to_pi(q4 + PI), wrap_to_pi(self.wrist_mirror_radians - q5), wrap_to_pi(q6 + PI)],
                )
            }
            (None, false) => {
                let (b4, b5) = s.solutions[1];
                let b6 = sixth(b4, b5);
                ([b4, b5, b6], [b4.radians(), b5.radians(), b6.radians()])
            }
        };
        let ([p1, p2, p3], [q1, q2, q3]) = prefix;
        for ((w, wq), positive) in [(first, positive0), (second, !positive0)] {
            let wrist = if positive { Wrist::Positive } else { Wrist::Negative };
            let configuration = Configuration { shoulder, elbow, wrist };
            if only.is_some_and(|c| c != configuration) {
                continue;
            }
            out[n] = Branch {
                angles: [p1, p2, p3, w[0], w[1], w[2]],
                q: [q1, q2, q3, wq[0], wq[1], wq[2]],
                configuration,
                degenerate: Degeneracy { wrist: w_deg, ..degenerate },
                shared,
            };
            shared = 3;
            n += 1;
        }
        n
    }

    // Index loops over each pair of roots: array iterators copy the pairs and keep their own
    // counters.
    #[allow(clippy::needless_range_loop)]
    fn three_parallel(
        &self,
        target: &Pose,
        only: Option<Configuration>,
        out: &mut [Branch; 8],
    ) -> Result<usize, Unreachable> {
        let h = &self.h;
        let hh = h[1];
        let wt = target.transform_point(&self.w_tool);
        // R_1 ⋯ R_6.
        let chain_r = target.rotation * self.home_inv.rotation;
        let r1 = self.shoulder_roots(&wt)?;
        let d = wt - self.pivot1;
        let mut n = 0;
        let mut first_error = None;
        let shoulders = self.shoulder_labels(&r1.slope);
        for i1 in 0..2 {
            let (a1, (shoulder, s_deg), sigma_s) = (r1.roots[i1], shoulders[i1], r1.slope[i1]);
            if only.is_some_and(|c| c.shoulder != shoulder) {
                continue;
            }
            let at_shoulder = n;
            let q1 = a1.radians();
            // E_1⁻¹ W_t − pivot2 plus p_4 − W_0's component along h.
            let w1 = self.pivot1 + rotate(&h[0], a1.negative(), &d) - self.pivot2 + self.p4_along;
            let w1_along = hh.dot(&w1);
            let w1_perp = w1 - hh * w1_along;
            // R_2 ⋯ R_6 = R_h(θ2 + θ3 + θ4) R_5 R_6.
            let rr = a1.negative().rotation(&h[0]) * chain_r;
            let v6 = rr * h[5];
            let r5 = match self.q5_separation {
                // h ⟂ h_5 ⟂ h_6: hᵀR_5 h_6 = A cos + B sin with ρ = 1 and sqrt(ρ² − C²) = |h × v|.
                true => two_roots(hh.dot(&h[5]), hh.dot(&h[4].cross(&h[5])), hh.dot(&v6), Some(hh.cross(&v6).norm())),
                false => sp4(&hh, &h[4], &h[5], hh.dot(&v6)),
            };
            // σ_w = (h_4 × h_6)·h_5 = −s4 det[h, h_5, R_5 h_6] = −s4 × the slope.
            let sigma0 = -self.s4 * r5.slope[0];
            let w_deg = r5.amplitude <= 0.0 || sigma0.abs() <= WRIST_DEGENERATE;
            let positive0 = sigma0 > 0.0 || (sigma0 == 0.0 && w_deg);
            let rrt_h = rr.transpose() * hh;
            let q5s = root_radians(self.phi5, &r5);
            // θ6 and θ2 + θ3 + θ4 of a wrist root.
            let rest = |a5: Angle| {
                if self.q5_separation {
                    // R_5ᵀ h = h cos θ5 − (h_5 × h) sin θ5; R_h(θ) h_5 = (R_2 ⋯ R_6) R_6ᵀ h_5.
                    let a6 = sp1(&h[5], &rrt_h, &(hh * a5.cos - self.h5_x_h * a5.sin), 1e-12).angle;
                    let t234 = sp1(&hh, &h[4], &(rr * (h[4] * a6.cos - self.h6_x_h5 * a6.sin)), 1e-12).angle;
                    return (a6, t234);
                }
                let a6 = sp1(&h[5], &rrt_h, &rotate(&h[4], a5.negative(), &hh), 1e-12).angle;
                let t234 = sp1(
                    &hh,
                    &self.xh,
                    &(rr * rotate(&h[5], a6.negative(), &rotate(&h[4], a5.negative(), &self.xh))),
                    1e-12,
                )
                .angle;
                (a6, t234)
            };
            let (a6, t234) = rest(r5.roots[0]);
            let first = ([r5.roots[0], a6, t234], [q5s[0], a6.radians(), t234.radians()]);
            let second = match self.wrist_turn {
                // At a singular wrist both roots are the same representative.
                _ if w_deg && r5.roots[0] == r5.roots[1] => first,
                // h ⟂ h_5 ⟂ h_6: the mirror (θ5, θ6, θ) → (−2β − θ5, θ6 + π, θ + π).
                Some((turn, turn_radians)) if !w_deg => (
                    [turn.minus(r5.roots[0]), a6.flip(), t234.flip()],
                    [wrap_to_pi(turn_radians - q5s[0]), wrap_to_pi(first.1[1] + PI), wrap_to_pi(first.1[2] + PI)],
                ),
                _ => {
                    let (b6, u234) = rest(r5.roots[1]);
                    ([r5.roots[1], b6, u234], [q5s[1], b6.radians(), u234.radians()])
                }
            };
            for i5 in 0..2 {
                let (([a5, a6, t234], [q5, q6, t234q]), positive) =
                    if i5 == 0 { (first, positive0) } else { (second, !positive0) };
                let wrist = if positive { Wrist::Positive } else { Wrist::Negative };
                if only.is_some_and(|c| c.wrist != wrist) {
                    continue;
                }
                // Where E_2 E_3 put p_4, less pivot2: E_2 E_3 E_4 turns by θ2 + θ3 + θ4 about h
                // and carries W_0 to E_1⁻¹ W_t, so p_4 lands at E_1⁻¹ W_t + R_h(θ)(p_4 − W_0): y is
                // its component orthogonal to h, w1_along the one along h.
                let y = w1_perp + self.p4_perp * t234.cos + self.p4_turned * t234.sin;
                let r3 = match self.elbow_roots(&(w1_along * w1_along + y.norm_squared()).sqrt()) {
                    Ok(r) => r,
                    Err(e) => {
                        first_error.get_or_insert(e);
                        continue;
                    }
                };
                let q3s = root_radians(self.phi3, &r3);
                let elbows = self.elbow_labels(&r3, sigma_s);
                for i3 in 0..2 {
                    let (a3, q3, (elbow, e_deg)) = (r3.roots[i3], q3s[i3], elbows[i3]);
                    let configuration = Configuration { shoulder, elbow, wrist };
                    if only.is_some_and(|c| c != configuration) {
                        continue;
                    }
                    let v = self.elbow_p * a3.cos + self.elbow_p_turned * a3.sin - self.elbow_q;
                    let a2 = sp1_orthogonal(&hh, &v, &y, 1e-12 * self.scale).angle;
                    let a3h = if self.s3 < 0.0 { a3.negative() } else { a3 };
                    let mut a4 = t234.minus(a2).minus(a3h);
                    if self.s4 < 0.0 {
                        a4 = a4.negative();
                    }
                    let q2 = a2.radians();

                    let q4 = wrap_to_pi(self.s4 * (t234q - q2 - self.s3 * q3));

                    out[n] = Branch {
                        angles: [a1, a2, a3, a4, a5, a6],
                        q: [q1, q2, q3, q4, q5, q6],
                        configuration,
                        degenerate: Degeneracy { shoulder: s_deg, elbow: e_deg, wrist: w_deg },
                        // Only q1 is common to two branches of one shoulder.
                        shared: usize::from(n > at_shoulder),
                    };
                    n += 1;
                }
            }
        }
        if n == 0 { Err(first_error.unwrap_or(Unreachable::NoSolution)) } else { Ok(n) }
    }

    /// The singularity measures at a configuration from its tool pose and geometric Jacobian
    /// (columns [h_i × (p_e − o_i); h_i], which every solver has at each point anyway):
    /// - shoulder: |σ_s| / |h_1 × h_2|, the wrist point's distance (mm) from the plane through
    ///   axis 1 parallel to axis 2 — on the seed's arm its distance from axis 1;
    /// - elbow: |σ_e| over the two lever lengths, the sine of the angle between upper arm and
    ///   forearm seen along the elbow axis (|cos θ3| on the seed's arm);
    /// - wrist: |h_4 · (h_5 × h_6)|, the sine of the wrist bend (|sin θ5| on the seed's arm).
    ///
    /// With p_e − W known (W rides on the tool), h_i × (W − o_i) = v_i − h_i × (p_e − W) and
    /// the component of W − o_i orthogonal to h_i is that vector × h_i.
    pub fn measures(&self, pose: &Pose, jacobian: &Matrix6xX<f64>) -> SingularityMeasures {
        // A fixed 6 × 6 view: the columns are then read without bounds checks.
        let j = jacobian.fixed_columns::<6>(0);
        let col = |i: usize| {
            let c = j.fixed_view::<6, 1>(0, i);
            (Vector3::new(c[0], c[1], c[2]), Vector3::new(c[3], c[4], c[5]))
        };
        let w = pose.transform_point(&self.w_tool);
        let tip_to_w = pose.translation - w;
        // W − o_i orthogonal to h_i.
        let lever = |i: usize| {
            let (v, a) = col(i);
            (v - a.cross(&tip_to_w)).cross(&a)
        };
        let (_, a1) = col(0);
        let (_, a2) = col(1);
        let (_, a3) = col(2);
        let n12 = a1.cross(&a2);
        let shoulder = (w - self.pivot1).dot(&n12).abs() / self.shoulder_norm;
        let elbow = match self.family {
            Family::SphericalWristParallel => a3.dot(&lever(2).cross(&lever(1))).abs(),
            Family::SphericalWristIntersecting => a3.dot(&lever(2).cross(&(w - self.pivot2))).abs(),
            Family::ThreeParallel => {
                let (r2, r3, r4) = (lever(1), lever(2), lever(3));
                a3.dot(&(r3 - r4).cross(&(r2 - r3))).abs()
            }
        } / self.elbow_norm;
        let (_, a4) = col(3);
        let (_, a5) = col(4);
        let (_, a6) = col(5);
        SingularityMeasures { elbow, shoulder, wrist: a4.dot(&a5.cross(&a6)).abs() }
    }
}

/// The two roots φ ± δ of a subproblem whose φ is a constant of the arm, in radians.
#[inline(always)]
fn root_radians(phi: f64, r: &TwoRoots) -> [f64; 2] {
    if r.amplitude == 0.0 {
        return [0.0; 2];
    }
    let d = r.half.radians();
    [wrap_to_pi(phi + d), wrap_to_pi(phi - d)]
}
