//! The inverse kinematics of any six-joint arm: closed form for every common family, numerical
//! for the rest. Index:
//!
//! - [`chain`]: the arm as axes and points at q = 0 (product of exponentials), from any model;
//! - [`classify`]: which family the axes make ([`Family`]), with residuals and tolerance;
//! - [`subproblems`]: Paden–Kahan subproblems 1–4;
//! - [`families`]: each family's closed form, its branch labels and singularity measures;
//! - [`numeric`]: Newton's method on the 6-D pose error — refinement of a nearly ideal arm, and
//!   the many-start numerical inverse.
//!
//! [`InverseKinematics`] ties them together: built once per robot, it solves every branch of a
//! pose, verifies each by forward kinematics, and says which solver answered.

pub mod chain;
pub mod classify;
pub mod families;
pub mod numeric;
pub mod subproblems;

use nalgebra::Matrix6xX;

pub use chain::Chain;
pub use classify::{Classification, Family, Fit, Relation, Residual, Tolerance};
use families::{Branch, FamilySolver};
use numeric::Convergence;

use super::angles::{angle_from, wrapped_distance};
use super::inverse::{Configuration, Degeneracy, Elbow, IkSolution, Shoulder, Unreachable, UnsupportedGeometry, Wrist};
use super::pose::Pose;
use super::robot::{JointLimit, Robot};
use super::singularity::SingularityMeasures;
use subproblems::Angle;

/// Which solver produced a set of solutions.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum SolverKind {
    /// A family's closed form (refined by Newton's method on a nearly ideal arm).
    ClosedForm,
    /// Newton's method from many starts: the solutions found, not necessarily all.
    Numeric,
}

impl SolverKind {
    /// The wire name.
    pub fn name(self) -> &'static str {
        match self {
            SolverKind::ClosedForm => "closed_form",
            SolverKind::Numeric => "numeric",
        }
    }
}

/// The most solutions a six-joint arm has at one pose (16 for a general 6R arm; the families
/// have at most 8).
pub const MAX_SOLUTIONS: usize = 16;

/// Every solution of one pose, each verified by forward kinematics.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Solutions {
    items: [IkSolution; MAX_SOLUTIONS],
    len: usize,
    /// The solver that found them.
    pub solver: SolverKind,
    /// How many of them are different configurations (modulo whole turns): fewer than the
    /// count at a singular pose, where branches coincide.
    pub distinct: usize,
    /// Whether the pose has infinitely many solutions (wrist singular, or the wrist point on
    /// axis 1 of an offset-free shoulder): the solutions are representatives.
    pub continuum: bool,
}

impl Solutions {
    /// The solutions.
    pub fn as_slice(&self) -> &[IkSolution] {
        &self.items[..self.len]
    }
    /// How many.
    pub fn len(&self) -> usize {
        self.len
    }
    /// Whether there are none.
    pub fn is_empty(&self) -> bool {
        self.len == 0
    }
    /// The solutions, one by one.
    pub fn iter(&self) -> std::slice::Iter<'_, IkSolution> {
        self.as_slice().iter()
    }
    fn push(&mut self, s: IkSolution) {
        self.items[self.len] = s;
        self.len += 1;
    }
}

impl std::ops::Index<usize> for Solutions {
    type Output = IkSolution;
    fn index(&self, i: usize) -> &IkSolution {
        &self.as_slice()[i]
    }
}

impl<'a> IntoIterator for &'a Solutions {
    type Item = &'a IkSolution;
    type IntoIter = std::slice::Iter<'a, IkSolution>;
    fn into_iter(self) -> Self::IntoIter {
        self.iter()
    }
}

/// The closed form of an arm that fits a family.
#[derive(Clone, Debug, PartialEq)]
struct ClosedForm {
    /// The family's solver on the nearest ideal arm (the arm itself when it is ideal).
    solver: FamilySolver,
    /// Whether the ideal arm differs from the real one beyond rounding: solutions are then
    /// refined by Newton's method.
    refine: bool,
}

/// The inverse kinematics of one six-joint robot, prepared once.
#[derive(Clone, Debug, PartialEq)]
pub struct InverseKinematics {
    /// The arm as modelled.
    chain: Chain,
    /// Its family, residuals and tolerance.
    classification: Classification,
    closed_form: Option<ClosedForm>,
    limits: [JointLimit; 6],
    /// Whether every limit holds [−π, π]: no check needed for a closed-form value.
    limits_hold_a_turn: bool,
    /// Refinement tolerance (Newton's method on the real arm).
    convergence: Convergence,
    /// What a closed-form branch must reach without refinement: the refinement tolerance, or
    /// 1e-13 of the arm's size (the rounding of a chain of six rotations) if larger.
    accept: Convergence,
}

impl InverseKinematics {
    /// Prepares the inverse of `robot` with the default [`Tolerance`]. Fails only for arms
    /// without six joints.
    pub fn new(robot: &Robot) -> Result<Self, UnsupportedGeometry> {
        Self::with_tolerance(robot, &Tolerance::default())
    }

    /// [`new`](Self::new) with a classification tolerance.
    pub fn with_tolerance(robot: &Robot, tolerance: &Tolerance) -> Result<Self, UnsupportedGeometry> {
        if robot.dof() != 6 {
            return Err(UnsupportedGeometry { reason: format!("the arm has {} joints, not 6", robot.dof()) });
        }
        let chain = Chain::of(robot);
        let classification = classify::classify(&chain, tolerance);
        let closed_form = classification.family.map(|family| {
            let ideal = classify::idealise(&chain, family);
            ClosedForm { solver: FamilySolver::new(family, &ideal), refine: classification.fit == Fit::Near }
        });
        let limits = std::array::from_fn(|i| robot.joint_limits()[i]);
        let convergence = Convergence::refinement(chain.scale());
        let accept = Convergence { position: convergence.position.max(1e-13 * chain.scale()), ..convergence };
        let limits_hold_a_turn =
            limits.iter().all(|l| l.lower <= -std::f64::consts::PI && l.upper >= std::f64::consts::PI);
        Ok(Self { chain, classification, closed_form, limits, limits_hold_a_turn, convergence, accept })
    }

    /// The family, when the arm fits one (then [`Self::solve_all`] is closed form).
    pub fn family(&self) -> Option<Family> {
        self.closed_form.as_ref().map(|c| c.solver.family())
    }

    /// The classification: family, residuals, tolerance.
    pub fn classification(&self) -> &Classification {
        &self.classification
    }

    /// The solver [`Self::solve_all`] uses.
    pub fn solver(&self) -> SolverKind {
        if self.closed_form.is_some() { SolverKind::ClosedForm } else { SolverKind::Numeric }
    }

    /// The arm's chain.
    pub fn chain(&self) -> &Chain {
        &self.chain
    }

    /// Whether the closed form's two wrist branches of each shoulder and elbow are mirror
    /// images about a spherical wrist, (θ4 + π, 2φ0 − θ5, θ6 + π) of each other: the same tool
    /// pose, and geometric Jacobians that differ only in the sign of column 5 (joint 5's axis
    /// turned half a turn about joint 4's; every other axis and the wrist centre are the same),
    /// hence the same J Jᵀ, manipulability and singularity measures. `false` without a closed
    /// form, for a refined one (the arm is not the ideal one) and for three parallel axes.
    pub fn mirrored_wrist(&self) -> bool {
        self.closed_form.as_ref().is_some_and(|c| !c.refine && c.solver.wrist_mirrored())
    }

    /// Why there is no closed form (for messages), `None` when there is one.
    pub fn unsupported(&self) -> Option<UnsupportedGeometry> {
        self.closed_form.is_none().then(|| UnsupportedGeometry { reason: self.classification.describe() })
    }

    /// Every solution of `target`, each verified by forward kinematics: closed form (up to 8,
    /// each labelled; a branch whose subproblem has no solution is left out), or numerical
    /// (those found from [`numeric::STARTS`] starts, labelled by the same geometric signs).
    pub fn solve_all(&self, target: &Pose) -> Result<Solutions, Unreachable> {
        let mut out = Solutions {
            items: [IkSolution::default(); MAX_SOLUTIONS],
            len: 0,
            solver: self.solver(),
            distinct: 0,
            continuum: false,
        };
        match &self.closed_form {
            Some(cf) => {
                let mut branches = [Branch::default(); 8];
                let n = cf.solver.solve(target, None, &mut branches)?;
                self.verify_all(cf, target, &branches[..n], &mut out);
                if out.is_empty() {
                    return Err(Unreachable::NoSolution);
                }
            }
            None => {
                for q in numeric::solve_all(&self.chain, target, &self.convergence, MAX_SOLUTIONS) {
                    let configuration = self.label(&q);
                    out.push(self.finish(target, configuration, q, Degeneracy::default()));
                }
                if out.is_empty() {
                    return Err(Unreachable::NoSolution);
                }
            }
        }
        out.distinct = out.len;
        let any_degenerate = out.iter().any(|s| s.degenerate.any());
        if any_degenerate || self.closed_form.as_ref().is_some_and(|c| c.refine) {
            out.distinct = count_distinct(out.as_slice());
        }
        out.continuum = out.iter().any(|s| s.degenerate.wrist)
            || (any_degenerate && out.distinct < out.len && out.iter().any(|s| s.degenerate.shoulder));
        Ok(out)
    }

    /// Every closed-form branch of `target` into `out` as the family gives it, without the
    /// forward-kinematics check of [`Self::solve_all`]: their count and the (position mm,
    /// orientation rad) error within which `solve_all` takes a branch as it is (an empty set when
    /// no subproblem has a solution). For callers that evaluate each branch anyway: keep those
    /// within the bound, ask [`Self::solve`] for the others (refined or dropped there as in
    /// `solve_all`). `None` for an arm without a closed form or only nearly ideal (every branch
    /// refined): use `solve_all`.
    pub fn solve_all_unverified(&self, target: &Pose, out: &mut [Branch; 8]) -> Option<(usize, f64, f64)> {
        let cf = self.closed_form.as_ref().filter(|c| !c.refine)?;
        let n = cf.solver.solve(target, None, out).unwrap_or(0);
        Some((n, self.accept.position, self.accept.orientation))
    }

    /// The one branch `configuration`, verified. For an arm without a closed form: the
    /// numerical solution with that label, if one was found.
    pub fn solve(&self, target: &Pose, configuration: Configuration) -> Result<IkSolution, Unreachable> {
        match &self.closed_form {
            Some(cf) => {
                let mut branches = [Branch::default(); 8];
                let n = cf.solver.solve(target, Some(configuration), &mut branches)?;
                let b = &branches[..n].first().ok_or(Unreachable::NoSolution)?;
                self.verify(cf, target, b).ok_or(Unreachable::NoSolution)
            }
            None => self
                .solve_all(target)?
                .iter()
                .find(|s| s.configuration == configuration)
                .copied()
                .ok_or(Unreachable::NoSolution),
        }
    }

    /// The joint values of one branch and its degeneracies, not verified by forward kinematics
    /// (for callers that evaluate it at the result anyway: the analytic method's metrics). A
    /// nearly ideal arm's branch is still refined.
    pub fn solve_unverified(
        &self,
        target: &Pose,
        configuration: Configuration,
    ) -> Result<([f64; 6], Degeneracy), Unreachable> {
        self.solve_unverified_into(target, configuration, &mut [Branch::default(); 8])
    }

    /// [`Self::solve_unverified`] in the caller's branch buffer `branches` (what it holds is
    /// overwritten), reused from pose to pose instead of made for each.
    pub fn solve_unverified_into(
        &self,
        target: &Pose,
        configuration: Configuration,
        branches: &mut [Branch; 8],
    ) -> Result<([f64; 6], Degeneracy), Unreachable> {
        let Some(cf) = &self.closed_form else { return self.solve(target, configuration).map(|s| (s.q, s.degenerate)) };
        let n = cf.solver.solve(target, Some(configuration), branches)?;
        let b = branches[..n].first().ok_or(Unreachable::NoSolution)?;
        let q = b.q;
        if cf.refine {
            let q = numeric::newton(&self.chain, target, q, &self.convergence).ok_or(Unreachable::NoSolution)?;
            return Ok((q, b.degenerate));
        }
        Ok((q, b.degenerate))
    }

    /// Whether some branch of the closed form reaches `target` (always `Ok` without one: the
    /// solvers find out).
    pub fn reachability(&self, target: &Pose) -> Result<(), Unreachable> {
        match &self.closed_form {
            Some(cf) => cf.solver.reach(target),
            None => Ok(()),
        }
    }

    /// The singularity measures at a configuration from its tool pose and geometric Jacobian
    /// (`None` without a family).
    pub fn singularity(&self, pose: &Pose, jacobian: &Matrix6xX<f64>) -> Option<SingularityMeasures> {
        self.closed_form.as_ref().map(|c| c.solver.measures(pose, jacobian))
    }

    /// [`Self::singularity`] at joint values `q`, by this arm's own forward kinematics.
    pub fn singularity_at(&self, q: &[f64; 6]) -> Option<SingularityMeasures> {
        let (pose, j) = self.chain.pose_and_jacobian(q);
        self.singularity(&pose, &Matrix6xX::from_column_slice(j.as_slice()))
    }

    /// Verifies the branches by forward kinematics on the real arm, sharing the chain prefix of
    /// consecutive branches with the same leading angles; refines those the ideal arm leaves
    /// beyond tolerance.
    fn verify_all(&self, cf: &ClosedForm, target: &Pose, branches: &[Branch], out: &mut Solutions) {
        let mut prefix = [Pose::identity(); 5];
        for (k, b) in branches.iter().enumerate() {
            // The solver says how many leading angles repeat the previous branch's.
            let shared = if k == 0 { 0 } else { b.shared.min(5) };
            for i in shared..5 {
                prefix[i] = if i == 0 {
                    self.chain.step(self.chain.start(), 0, b.angles[0])
                } else {
                    self.chain.step(&prefix[i - 1], i, b.angles[i])
                };
            }
            // The tool frame is no branch's prefix: not stored.
            let reached = self.chain.step(&prefix[4], 5, b.angles[5]);
            let (position_error, orientation_error) = pose_errors(target, &reached);
            let q = b.q;
            if position_error <= self.accept.position && orientation_error <= self.accept.orientation {
                out.push(IkSolution {
                    configuration: b.configuration,
                    q,
                    position_error,
                    orientation_error,
                    degenerate: b.degenerate,
                    // The closed form's values lie in [−π, π].
                    within_limits: self.limits_hold_a_turn || self.within(&q),
                });
            } else if let Some(s) = self.refine(cf, target, b, q) {
                out.push(s);
            }
        }
    }

    fn verify(&self, cf: &ClosedForm, target: &Pose, b: &Branch) -> Option<IkSolution> {
        let q = b.q;
        let reached = self.chain.forward_angles(&b.angles);
        let (position_error, orientation_error) = pose_errors(target, &reached);
        if position_error <= self.accept.position && orientation_error <= self.accept.orientation {
            return Some(self.finish(target, b.configuration, q, b.degenerate));
        }
        self.refine(cf, target, b, q)
    }

    /// Newton's method on the real arm from a branch of the ideal one. Near singular poses the
    /// closed form itself is only as exact as its square roots allow; a branch that does not
    /// converge is still returned when its error is within the looser acceptance of a degenerate
    /// pose (1e-9 mm and rad), else dropped.
    fn refine(&self, cf: &ClosedForm, target: &Pose, b: &Branch, q: [f64; 6]) -> Option<IkSolution> {
        let _ = cf;
        match numeric::newton(&self.chain, target, q, &self.convergence) {
            Some(q) => Some(self.finish(target, b.configuration, q, b.degenerate)),
            None => {
                let s = self.finish(target, b.configuration, q, b.degenerate);
                (b.degenerate.any()
                    && s.position_error <= 1e-9 * self.chain.scale().max(1.0)
                    && s.orientation_error <= 1e-9)
                    .then_some(s)
            }
        }
    }

    fn finish(&self, target: &Pose, configuration: Configuration, q: [f64; 6], degenerate: Degeneracy) -> IkSolution {
        let reached = self.chain.forward(&q);
        let (position_error, orientation_error) = pose_errors(target, &reached);
        IkSolution { configuration, q, position_error, orientation_error, degenerate, within_limits: self.within(&q) }
    }

    /// Whether every joint value is within its limit.
    #[inline]
    fn within(&self, q: &[f64; 6]) -> bool {
        q.iter().zip(&self.limits).all(|(q, l)| l.contains(*q))
    }

    /// The geometric signs of the families' labels, for a configuration of an arm without a
    /// family: the wrist point taken where axis 6 passes nearest axis 5.
    fn label(&self, q: &[f64; 6]) -> Configuration {
        let mut t = *self.chain.start();
        let mut h = [nalgebra::Vector3::zeros(); 6];
        let mut o = [nalgebra::Vector3::zeros(); 6];
        for (i, qi) in q.iter().enumerate() {
            h[i] = t.rotation.column(2).into_owned();
            o[i] = t.translation;
            t = self.chain.step(&t, i, Angle::from_radians(*qi));
        }
        let w = classify::nearest_point(&[(h[4], o[4]), (h[5], o[5])]);
        let sigma_s = (w - o[0]).dot(&h[0].cross(&h[1]));
        let sigma_e = h[1].dot(&(w - o[2]).cross(&(o[2] - o[1])));
        let sigma_w = h[3].cross(&h[5]).dot(&h[4]);
        Configuration {
            shoulder: if sigma_s >= 0.0 { Shoulder::Front } else { Shoulder::Back },
            elbow: if sigma_e * sigma_s > 0.0 { Elbow::Up } else { Elbow::Down },
            wrist: if sigma_w > 0.0 { Wrist::Positive } else { Wrist::Negative },
        }
    }
}

/// Position error (mm) and rotation angle of R_targetᵀ R (rad), by the small-angle series for
/// the ~1e-16 rad errors of exact solutions (an atan2 per solution was a tenth of the time).
/// The entries of R_targetᵀ R are dot products of columns (the storage is column-major), and
/// only the trace and the skew part are needed: nine dot products on the arrays, no matrix.
#[inline]
pub(crate) fn pose_errors(target: &Pose, reached: &Pose) -> (f64, f64) {
    let p = (reached.translation - target.translation).norm();
    let (t, r) = (&target.rotation.data.0, &reached.rotation.data.0);
    let d = |i: usize, j: usize| t[i][0] * r[j][0] + t[i][1] * r[j][1] + t[i][2] * r[j][2];
    let (x, y, z) = (d(2, 1) - d(1, 2), d(0, 2) - d(2, 0), d(1, 0) - d(0, 1));
    let cos = (d(0, 0) + d(1, 1) + d(2, 2) - 1.0) * 0.5;
    (p, angle_from((x * x + y * y + z * z).sqrt() * 0.5, cos))
}

/// How many of the solutions are different configurations modulo whole turns.
fn count_distinct(s: &[IkSolution]) -> usize {
    (0..s.len()).filter(|&i| !s[..i].iter().any(|o| wrapped_distance(&o.q, &s[i].q) < 1e-9)).count()
}
