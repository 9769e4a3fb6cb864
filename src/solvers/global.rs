//! The beam's free rotation optimised over the whole path: the method `global`.
//!
//! The cutting task fixes the tool point and the beam axis, not the rotation about the beam.
//! This method samples that rotation at every path point (`angles` values over a full turn),
//! solves every closed-form branch of each rotated pose, and keeps the nodes inside the joint
//! limits and away from the singularities (the warning thresholds). A dynamic programme then
//! finds the cheapest sequence of nodes:
//!
//! - node cost: `manipulability`·(m_ref/m − 1) + `joint_limits`·(1/n)Σ(2(q − q̄)/range)², with
//!   m the task manipulability and m_ref the largest over all nodes (both terms 0 at best);
//! - edge cost: `motion`·(1/n)Σ(Δq_j/s_j)², where s_j is the largest joint step allowed between
//!   consecutive points: v_j·dt plus one angle step of the grid (the quantisation allowance)
//!   with velocity limits, else [`JOINT_JUMP`] (the step the analytic method warns about);
//! - an edge with a step |Δq_j| > s_j is forbidden, and so is a branch change where either
//!   point is a cutting point.
//!
//! Joint values are taken as every representative q + 2πk inside the limits (a joint with more
//! than a turn of range has several), so a continuous joint crosses ±π without a jump and a
//! limited one never does. The sources of an edge are found without scanning every pair: each
//! point's nodes are grouped by branch (a transition that may not change branch looks only at
//! the target's), each group sorted along the joint that spreads it most relative to its step
//! bound and cut into blocks of eight with their bounding boxes; a target looks at the
//! contiguous run whose key joint lies within its step, skips the blocks (and groups) whose box
//! is further than a step in some joint, and checks the rest one by one. Every test is a
//! necessary condition of an edge (on bounds widened by 1e-9, so rounding drops none): the
//! pruning is exact.
//!
//! The closed form's branches are taken unverified and checked by the node evaluation's own
//! forward kinematics (the nodes are those of the verified `solve_all`). On a mirrored
//! spherical wrist the two wrist branches of a shoulder and elbow have the same J Jᵀ: the second
//! takes the first's manipulability and clearance and is checked by forward kinematics alone
//! (a seventh of the bench task's instructions saved; its manipulability then differs from its own
//! evaluation's in the last bits, 1e-12 at most, tested). The node phase (per
//! path point), the node costs (per point) and each layer of the forward pass (per target node)
//! are shared out among the threads of one `rayon` pool made for the run, which keeps its
//! threads from layer to layer (starting a thread per layer cost about 50 µs, 15 ms over 300
//! layers); every point and target is computed by the same code on any thread, so the result
//! does not depend on their number.
//!
//! The chosen profile is then smoothed (a few passes of a [1, 2, 1]/4 filter on the unwrapped
//! angle within each run of one branch, kept only if every point stays feasible) and each point
//! polished by Newton steps of the task error to the closed loop's tolerance.

use std::time::Instant;

use nalgebra::{DVector, Matrix3};
use rayon::prelude::*;

use super::closed_loop::ClosedLoopParams;
use super::differential::{Damping, Evaluation, task_error};
use super::{Control, JointPath, Method, Note, Outcome, PerStep, Problem, Run, StepReport, Stopped, total_order_key};
use crate::kinematics::angles::{unwrap_towards, wrap_to_pi};
use crate::kinematics::ik::{self, families::Branch};
use crate::kinematics::pose::rot_z;
use crate::kinematics::{Configuration, InverseKinematics, JointLimit, Pose, Robot, SingularityThresholds};
use crate::path::trajectory::MoveKind;
use crate::warning::WarningCode;

/// The largest joint step between consecutive points without velocity limits, rad (the analytic
/// method's jump warning).
pub use super::analytic::JOINT_JUMP;

/// The most representatives (q + 2πk per joint inside the limits) kept per solution.
pub const MAX_REPRESENTATIVES: usize = 8;

/// The most angles per turn.
pub const MAX_ANGLES: usize = 360;

/// The most nodes (path points × angles) per request.
pub const MAX_GRID: usize = 2_000_000;

/// Smoothing passes of the angle profile.
const SMOOTHING_PASSES: usize = 8;

/// Weights of the objective.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct GlobalWeights {
    /// Inverse task manipulability, m_ref/m − 1.
    pub manipulability: f64,
    /// Distance to the joint limits, (1/n)Σ(2(q − q̄)/range)².
    pub joint_limits: f64,
    /// Joint motion between consecutive points, (1/n)Σ(Δq/s)².
    pub motion: f64,
}

impl Default for GlobalWeights {
    fn default() -> Self {
        Self { manipulability: 1.0, joint_limits: 1.0, motion: 1.0 }
    }
}

/// Parameters of the global method.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct GlobalParams {
    /// Rotations sampled over a full turn about the beam.
    pub angles: usize,
    /// The objective's weights.
    pub weights: GlobalWeights,
}

impl Default for GlobalParams {
    fn default() -> Self {
        Self { angles: 72, weights: GlobalWeights::default() }
    }
}

/// The map for the viewer: the cheapest node cost per path point and angle.
#[derive(Clone, Debug, PartialEq)]
pub struct CostMap {
    /// The sampled rotations about the beam, rad, in [0, 2π).
    pub angles: Vec<f64>,
    /// Per path point, per angle: the cheapest feasible node's cost, `None` where no branch is
    /// feasible.
    pub cost: Vec<Vec<Option<f64>>>,
}

/// What the global method adds to its run.
#[derive(Clone, Debug, PartialEq)]
pub struct GlobalReport {
    /// The rotation about the beam per point, rad, unwrapped (continuous along the path).
    pub angle: Vec<f64>,
    /// The closed-form branch per point.
    pub branch: Vec<Configuration>,
    /// The dynamic programme's optimum (node plus edge costs, before smoothing).
    pub total_cost: f64,
    /// Feasible (angle, branch) pairs over all of them (angles × 8 branches × path points); a
    /// pair is feasible when one of its whole-turn representatives is.
    pub feasible_fraction: f64,
    /// The first point without a feasible node reachable from the previous ones, when the path
    /// is infeasible.
    pub first_infeasible: Option<usize>,
    /// Whether the rotation about the beam is joint 6 alone (the tool on the last axis): then
    /// only q6's limits and motion depend on it.
    pub q6_only: bool,
    /// Whether the smoothed profile was kept (false: the grid's profile, smoothing broke a
    /// constraint).
    pub smoothed: bool,
    /// The map.
    pub map: CostMap,
}

/// Why the global method cannot run on a robot.
pub fn unavailable(geometry: Option<&InverseKinematics>) -> Option<String> {
    match geometry {
        Some(_) => None,
        None => {
            Some("global needs the closed form of every branch, and this arm fits no closed-form family".to_string())
        }
    }
}

/// Whether a rotation about the tool's z axis is a rotation of the last joint alone: the last
/// joint's axis through the tool point along the beam (checked at q = 0; the relation is fixed
/// in the last link).
pub fn rotation_is_last_joint(robot: &Robot) -> bool {
    let q = vec![0.0; robot.dof()];
    let (pose, j) = robot.pose_and_jacobian(&q);
    let n = robot.dof() - 1;
    let w = nalgebra::Vector3::new(j[(3, n)], j[(4, n)], j[(5, n)]);
    let v = nalgebra::Vector3::new(j[(0, n)], j[(1, n)], j[(2, n)]);
    let z = pose.rotation.column(2).into_owned();
    w.cross(&z).norm() < 1e-12 && v.norm() < 1e-9 * robot.length_scale().max(1.0)
}

// ---------------------------------------------------------------------------------------------
// The dynamic programme, on any layered graph.

/// The edges into one node of a layered graph.
pub trait Edges {
    /// Calls `f(source, cost)` for every allowed edge from layer `layer − 1` into node `target`
    /// of layer `layer`.
    fn sources(&self, layer: usize, target: usize, f: &mut dyn FnMut(usize, f64));

    /// One layer of the forward pass: for every target `t` of `layer` with a finite
    /// `node_cost[t]`, the cheapest `cost[s] + edge` over its sources (the first source in
    /// [`Self::sources`]' order on a tie) into `from[t]`, and that plus `node_cost[t]` into
    /// `next[t]`; targets without a source are left untouched. An implementation may share the
    /// targets out among threads but must give exactly this.
    fn relax(&self, layer: usize, cost: &[f64], node_cost: &[f64], next: &mut [f64], from: &mut [u32]) {
        for (t, &c) in node_cost.iter().enumerate() {
            if !c.is_finite() {
                continue;
            }
            let (mut best, mut arg) = (f64::INFINITY, u32::MAX);
            self.sources(layer, t, &mut |s, e| {
                let total = cost[s] + e;
                if total < best {
                    best = total;
                    arg = s as u32;
                }
            });
            if arg != u32::MAX {
                next[t] = best + c;
                from[t] = arg;
            }
        }
    }
}

/// What the forward pass reports per layer: (layer, the cheapest accumulated cost there and its
/// node, nodes reached).
pub type LayerProgress<'a> = dyn FnMut(usize, Option<(f64, usize)>, usize) -> Result<(), Stopped> + 'a;

/// The cheapest path through `node_cost` (one vector per layer; `f64::INFINITY` marks a dropped
/// node): node indices per layer and the total, or the first layer no path reaches. `progress`
/// sees each layer once its costs are known: (layer, the cheapest accumulated cost there and
/// its node, nodes reached).
pub fn cheapest_path(
    node_cost: &[Vec<f64>],
    edges: &dyn Edges,
    progress: &mut LayerProgress,
) -> Result<Result<(Vec<usize>, f64), usize>, Stopped> {
    let layers = node_cost.len();
    if layers == 0 {
        return Ok(Ok((Vec::new(), 0.0)));
    }
    let mut parent: Vec<Vec<u32>> = Vec::with_capacity(layers);
    let mut cost = node_cost[0].clone();
    parent.push(vec![u32::MAX; cost.len()]);
    let summary = |cost: &[f64]| {
        let reached = cost.iter().filter(|c| c.is_finite()).count();
        let best = cost
            .iter()
            .enumerate()
            .filter(|(_, c)| c.is_finite())
            .min_by(|a, b| a.1.total_cmp(b.1))
            .map(|(i, c)| (*c, i));
        (best, reached)
    };
    let (best, reached) = summary(&cost);
    progress(0, best, reached)?;
    if reached == 0 {
        return Ok(Err(0));
    }
    for (layer, nodes) in node_cost.iter().enumerate().skip(1) {
        let mut next = vec![f64::INFINITY; nodes.len()];
        let mut from = vec![u32::MAX; nodes.len()];
        edges.relax(layer, &cost, nodes, &mut next, &mut from);
        let (best, reached) = summary(&next);
        progress(layer, best, reached)?;
        if reached == 0 {
            return Ok(Err(layer));
        }
        cost = next;
        parent.push(from);
    }
    let (mut node, total) = cost
        .iter()
        .enumerate()
        .filter(|(_, c)| c.is_finite())
        .min_by(|a, b| a.1.total_cmp(b.1))
        .map(|(i, c)| (i, *c))
        .expect("the last layer has a reached node");
    let mut path = vec![0; layers];
    for layer in (0..layers).rev() {
        path[layer] = node;
        node = parent[layer][node] as usize;
    }
    Ok(Ok((path, total)))
}

// ---------------------------------------------------------------------------------------------
// The graph of rotations and branches.

/// One feasible configuration at one path point.
#[derive(Clone, Copy, Debug)]
struct Node {
    q: [f64; 6],
    /// Index into the angle grid.
    angle: u16,
    /// Index into [`Configuration::all`].
    branch: u8,
    manipulability: f64,
}

/// The nodes of one path point, ordered by angle.
struct Layer {
    nodes: Vec<Node>,
    /// Per branch, its nodes sorted along one joint (see [`Layer::index`]).
    sorted: Vec<Sorted>,
}

/// Nodes per block of a sorted branch (see [`Sorted`]).
const BLOCK: usize = 8;

/// The nodes of one branch sorted by the value of one joint, the key, with the bounding box of
/// their joint values and of every [`BLOCK`] consecutive ones, each widened by the reach.
#[derive(Default)]
struct Sorted {
    key: usize,
    /// Node indices, by increasing key value.
    node: Vec<u32>,
    /// Their key values.
    value: Vec<f64>,
    /// Per block: the least value of each joint less its reach, and the largest plus its reach.
    boxes: Vec<([f64; 6], [f64; 6])>,
    /// The same over the whole branch.
    whole: ([f64; 6], [f64; 6]),
}

/// Whether `q` lies inside a (widened) box of joint values in every joint.
#[inline]
fn near_box(q: &[f64; 6], (lo, hi): &([f64; 6], [f64; 6])) -> bool {
    (0..6).all(|k| q[k] >= lo[k] && q[k] <= hi[k])
}

/// The steps widened by a relative 1e-9: the reach of the pruning tests.
fn reach_of(step: &[f64; 6]) -> [f64; 6] {
    step.map(|s| s * (1.0 + 1e-9))
}

/// A bounding box widened by `reach` in every joint.
fn widened((lo, hi): ([f64; 6], [f64; 6]), reach: &[f64; 6]) -> ([f64; 6], [f64; 6]) {
    (std::array::from_fn(|k| lo[k] - reach[k]), std::array::from_fn(|k| hi[k] + reach[k]))
}

/// The bounding box of some nodes' joint values.
fn bounding_box<'n>(nodes: impl Iterator<Item = &'n Node>) -> ([f64; 6], [f64; 6]) {
    let mut lo = [f64::INFINITY; 6];
    let mut hi = [f64::NEG_INFINITY; 6];
    for n in nodes {
        for k in 0..6 {
            lo[k] = lo[k].min(n.q[k]);
            hi[k] = hi[k].max(n.q[k]);
        }
    }
    (lo, hi)
}

impl Layer {
    /// Sorts each branch's nodes along the joint that spreads them most relative to its step
    /// bound: the joint whose step bound lets through the fewest of them, so that the sources
    /// of an edge (all within `step` of the target in every joint) are a short contiguous run.
    fn index(&mut self, step: &[f64; 6]) {
        let nodes = &self.nodes;
        let reach = reach_of(step);
        // The node indices grouped by branch, each group in increasing order (a counting sort).
        let mut start = [0usize; 9];
        for n in nodes {
            start[n.branch as usize + 1] += 1;
        }
        for g in 0..8 {
            start[g + 1] += start[g];
        }
        let mut fill = start;
        let mut grouped = vec![0u32; nodes.len()];
        for (k, n) in nodes.iter().enumerate() {
            let g = n.branch as usize;
            grouped[fill[g]] = k as u32;
            fill[g] += 1;
        }
        let mut keyed: Vec<(i64, u32)> = Vec::with_capacity((0..8).map(|g| start[g + 1] - start[g]).max().unwrap_or(0));
        self.sorted = (0..8)
            .map(|g| {
                let members = &grouped[start[g]..start[g + 1]];
                if members.is_empty() {
                    return Sorted::default();
                }
                let whole = bounding_box(members.iter().map(|&n| &nodes[n as usize]));
                let spread = |k: usize| (whole.1[k] - whole.0[k]) / step[k];
                let key = (0..6).max_by(|&a, &b| spread(a).total_cmp(&spread(b))).unwrap_or(0);
                // Each key value as the integer whose order is that of `f64::total_cmp`.
                keyed.clear();
                keyed.extend(members.iter().map(|&n| (total_order_key(nodes[n as usize].q[key]), n)));
                // Stable, on node indices in increasing order: ties stay in index order. Along
                // the angle the key runs in long monotone stretches, which a stable sort merges.
                keyed.sort_by_key(|p| p.0);
                let node: Vec<u32> = keyed.iter().map(|p| p.1).collect();
                let value = node.iter().map(|&n| nodes[n as usize].q[key]).collect();
                let boxes = node
                    .chunks(BLOCK)
                    .map(|c| widened(bounding_box(c.iter().map(|&n| &nodes[n as usize])), &reach))
                    .collect();
                Sorted { key, node, value, boxes, whole: widened(whole, &reach) }
            })
            .collect();
    }
}

/// The graph and what its edges need.
struct Graph<'a> {
    layers: Vec<Layer>,
    /// Largest step per joint between consecutive points, rad.
    step: [f64; 6],
    /// The steps widened by a relative 1e-9: the reach of the pruning tests, so that rounding
    /// in them never drops an edge [`Graph::edge`] allows.
    reach: [f64; 6],
    /// Whether a branch change is allowed into layer i (neither i − 1 nor i is a cut point).
    branch_change: Vec<bool>,
    motion: f64,
    /// The threads that share each layer of the forward pass out, `None` for the caller's alone.
    pool: Option<&'a rayon::ThreadPool>,
}

impl Graph<'_> {
    /// The cost of the edge a → b, `None` when a joint steps further than its bound.
    #[inline]
    fn edge(&self, a: &Node, b: &Node) -> Option<f64> {
        let mut sum = 0.0;
        for k in 0..6 {
            let r = (b.q[k] - a.q[k]).abs() / self.step[k];
            if r > 1.0 {
                return None;
            }
            sum += r * r;
        }
        Some(self.motion * sum / 6.0)
    }
}

impl Edges for Graph<'_> {
    /// Every source a with |a.q_k − b.q_k| ≤ s_k for all k (and b's branch unless a change is
    /// allowed): within each source branch the candidates are the nodes whose key joint lies
    /// within its step of the target's, a contiguous run of the sorted list, and of those only
    /// the blocks whose bounding box comes within the steps of the target are checked one by
    /// one. Exact: each test is a necessary condition of an edge.
    fn sources(&self, layer: usize, target: usize, f: &mut dyn FnMut(usize, f64)) {
        self.each_source(layer, target, f);
    }

    /// [`Edges::relax`] with the same sources and the same order, each target's search
    /// inlined, the targets cut into tasks of [`TARGETS_PER_TASK`] for the pool. With a motion weight
    /// ≥ 0 (every edge cost ≥ 0) a source whose accumulated cost is already no less than the
    /// target's best so far cannot become its best, nor can any source of a block or branch
    /// whose least accumulated cost is: those are skipped before their edge is computed.
    fn relax(&self, layer: usize, cost: &[f64], node_cost: &[f64], next: &mut [f64], from: &mut [u32]) {
        let prune = self.motion >= 0.0;
        let least = if prune { Least::of(&self.layers[layer - 1], cost) } else { Least::default() };
        let share = |first: usize, next: &mut [f64], from: &mut [u32]| {
            for (k, (nx, fr)) in next.iter_mut().zip(from.iter_mut()).enumerate() {
                let t = first + k;
                let c = node_cost[t];
                if !c.is_finite() {
                    continue;
                }
                let (best, arg) = if prune {
                    self.cheapest_source(layer, t, cost, &least)
                } else {
                    let (mut best, mut arg) = (f64::INFINITY, u32::MAX);
                    self.each_source(layer, t, |s, e| {
                        let total = cost[s] + e;
                        if total < best {
                            best = total;
                            arg = s as u32;
                        }
                    });
                    (best, arg)
                };
                if arg != u32::MAX {
                    *nx = best + c;
                    *fr = arg;
                }
            }
        };
        match self.pool.filter(|_| node_cost.len() > TARGETS_PER_TASK) {
            None => share(0, next, from),
            Some(pool) => pool.install(|| {
                next.par_chunks_mut(TARGETS_PER_TASK)
                    .zip(from.par_chunks_mut(TARGETS_PER_TASK))
                    .enumerate()
                    .for_each(|(k, (nx, fr))| share(k * TARGETS_PER_TASK, nx, fr));
            }),
        }
    }
}

/// The least accumulated cost of the previous layer's nodes per branch and per block of its
/// sorted list (`f64::INFINITY` where none is reached).
#[derive(Default)]
struct Least {
    branch: [f64; 8],
    /// Per branch, per block.
    block: Vec<Vec<f64>>,
}

impl Least {
    fn of(prev: &Layer, cost: &[f64]) -> Self {
        let mut least = Least { branch: [f64::INFINITY; 8], block: Vec::with_capacity(prev.sorted.len()) };
        for (g, sorted) in prev.sorted.iter().enumerate() {
            let blocks: Vec<f64> = sorted
                .node
                .chunks(BLOCK)
                .map(|c| c.iter().map(|&n| cost[n as usize]).fold(f64::INFINITY, f64::min))
                .collect();
            least.branch[g] = blocks.iter().copied().fold(f64::INFINITY, f64::min);
            least.block.push(blocks);
        }
        least
    }
}

impl Graph<'_> {
    /// The branches of `layer − 1` an edge into `b` may come from: all at a point where the
    /// branch may change, else `b`'s own.
    #[inline(always)]
    fn source_branches(&self, layer: usize, b: &Node) -> std::ops::Range<usize> {
        if self.branch_change[layer] { 0..8 } else { b.branch as usize..b.branch as usize + 1 }
    }

    /// The run `lo..hi` of a sorted branch whose key joint lies within reach of `q`, `None`
    /// when it is empty or the branch's box is out of reach.
    #[inline(always)]
    fn key_run(&self, sorted: &Sorted, q: &[f64; 6]) -> Option<(usize, usize)> {
        if sorted.node.is_empty() || !near_box(q, &sorted.whole) {
            return None;
        }
        let (v, r) = (q[sorted.key], self.reach[sorted.key]);
        let lo = sorted.value.partition_point(|&x| x < v - r);
        let hi = sorted.value.partition_point(|&x| x <= v + r);
        (lo < hi).then_some((lo, hi))
    }

    /// The cheapest `cost[source] + edge` into `target` of `layer` and its source (the first in
    /// [`Self::each_source`]'s order on a tie; `u32::MAX` when there is none), skipping the
    /// sources, blocks and branches whose least accumulated cost is no less than the best so
    /// far: exact when every edge cost is ≥ 0 (`cost + edge ≥ cost` in floating point then).
    #[inline(always)]
    fn cheapest_source(&self, layer: usize, target: usize, cost: &[f64], least: &Least) -> (f64, u32) {
        let (prev, b) = (&self.layers[layer - 1], &self.layers[layer].nodes[target]);
        let (mut best, mut arg) = (f64::INFINITY, u32::MAX);
        for g in self.source_branches(layer, b) {
            let sorted = &prev.sorted[g];
            if least.branch[g] >= best {
                continue;
            }
            let Some((lo, hi)) = self.key_run(sorted, &b.q) else { continue };
            let (first, last) = (lo / BLOCK, (hi - 1) / BLOCK);
            for (block, (&floor, bounds)) in
                least.block[g][first..=last].iter().zip(&sorted.boxes[first..=last]).enumerate()
            {
                let block = first + block;
                if floor >= best || !near_box(&b.q, bounds) {
                    continue;
                }
                for &n in &sorted.node[(block * BLOCK).max(lo)..((block + 1) * BLOCK).min(hi)] {
                    let c = cost[n as usize];
                    if c >= best {
                        continue;
                    }
                    if let Some(e) = self.edge(&prev.nodes[n as usize], b) {
                        let total = c + e;
                        if total < best {
                            best = total;
                            arg = n;
                        }
                    }
                }
            }
        }
        (best, arg)
    }

    /// Calls `f(source, cost)` for every edge into `target` of `layer` (see [`Edges::sources`]).
    #[inline(always)]
    fn each_source(&self, layer: usize, target: usize, mut f: impl FnMut(usize, f64)) {
        let (prev, b) = (&self.layers[layer - 1], &self.layers[layer].nodes[target]);
        for sorted in &prev.sorted[self.source_branches(layer, b)] {
            let Some((lo, hi)) = self.key_run(sorted, &b.q) else { continue };
            for block in lo / BLOCK..=(hi - 1) / BLOCK {
                if !near_box(&b.q, &sorted.boxes[block]) {
                    continue;
                }
                for &n in &sorted.node[(block * BLOCK).max(lo)..((block + 1) * BLOCK).min(hi)] {
                    if let Some(c) = self.edge(&prev.nodes[n as usize], b) {
                        f(n as usize, c);
                    }
                }
            }
        }
    }
}

/// Every joint vector q + 2πk (per joint) inside the limits, at most [`MAX_REPRESENTATIVES`].
fn representatives(q: &[f64; 6], limits: &[JointLimit], out: &mut Vec<[f64; 6]>) {
    out.clear();
    let tau = std::f64::consts::TAU;
    // The common case: every joint within a turn of both its limits, its only turn k = 0
    // (see `turns_within`), one representative q + 0·2π (written as q + 0.0, which turns a
    // −0.0 into 0.0 as the general form's q + k·2π does).
    if (0..6).all(|k| within_turn(q[k], &limits[k])) {
        out.push(q.map(|x| x + 0.0));
        return;
    }
    // Per joint the turns k with lower ≤ q + 2πk ≤ upper, lo..=hi.
    let mut turns = [(0i64, 0i64); 6];
    let mut single = true;
    for k in 0..6 {
        let (lo, hi) = turns_within(q[k], &limits[k]);
        if lo > hi {
            return;
        }
        single &= lo == hi;
        turns[k] = (lo, hi);
    }
    // The first turn of every joint, the only representative when each has one turn.
    out.push(std::array::from_fn(|k| q[k] + turns[k].0 as f64 * tau));
    if single {
        return;
    }
    // Per joint: copies of the rows so far, each further turn while there is room.
    for (k, &(lo, hi)) in turns.iter().enumerate() {
        let n = out.len();
        let mut turn = lo;
        while turn < hi && out.len() < MAX_REPRESENTATIVES {
            turn += 1;
            let v = q[k] + turn as f64 * tau;
            for r in 0..n.min(MAX_REPRESENTATIVES - out.len()) {
                let mut row = out[r];
                row[k] = v;
                out.push(row);
            }
        }
    }
}

/// The largest distance from a limit, rad, that [`turns_within`] settles without the division:
/// a distance d with |d| ≤ `WITHIN_TURN` gives |d/2π| ≤ 1 − 2⁻⁵² after rounding.
const WITHIN_TURN: f64 = std::f64::consts::TAU - 1e-9;

/// The turns k with `l.lower ≤ q + 2πk ≤ l.upper` as `lo..=hi`: ⌈(lower − q)/2π⌉ and
/// ⌊(upper − q)/2π⌋, both rounded as computed, without the division where the answer is 0.
///
/// Exact: with b = fl(lower − q) in [−W, 0] (W = [`WITHIN_TURN`] < 2π(1 − 2⁻⁵²)), b/2π lies in
/// [−(1 − 2⁻⁵²), 0], whose ends are doubles, so its rounding does too and its ceiling is 0
/// (−0 included); likewise a = fl(upper − q) in [0, W] gives a floor of 0. Any other distance
/// (past a limit, a turn or more away, NaN) takes the division.
#[inline]
fn turns_within(q: f64, l: &JointLimit) -> (i64, i64) {
    let (below, above) = (l.lower - q, l.upper - q);
    let tau = std::f64::consts::TAU;
    let lo = if (-WITHIN_TURN..=0.0).contains(&below) { 0 } else { ceil_to_i64(below / tau) };
    let hi = if (0.0..=WITHIN_TURN).contains(&above) { 0 } else { floor_to_i64(above / tau) };
    (lo, hi)
}

/// Whether [`turns_within`] gives the single turn 0 by its comparisons alone.
#[inline]
fn within_turn(q: f64, l: &JointLimit) -> bool {
    let (below, above) = (l.lower - q, l.upper - q);
    (-WITHIN_TURN..=0.0).contains(&below) && (0.0..=WITHIN_TURN).contains(&above)
}

/// `x.ceil() as i64` (saturating, NaN to 0) without the rounding call: the truncation, raised
/// by one when it lies below `x`.
#[inline]
fn ceil_to_i64(x: f64) -> i64 {
    let t = x as i64;
    if (t as f64) < x { t.saturating_add(1) } else { t }
}

/// `x.floor() as i64` (saturating, NaN to 0) without the rounding call: the truncation,
/// lowered by one when it lies above `x`.
#[inline]
fn floor_to_i64(x: f64) -> i64 {
    let t = x as i64;
    if (t as f64) > x { t.saturating_sub(1) } else { t }
}

fn branch_index(c: Configuration) -> u8 {
    Configuration::all().iter().position(|x| *x == c).unwrap_or(0) as u8
}

/// The joint-limit term (1/n)Σ(2(q − q̄)/range)² of one configuration, from each joint's
/// middle q̄ and range (`(mid, range)`, per joint).
#[inline]
fn limit_cost(q: &[f64; 6], centre: &[(f64, f64); 6]) -> f64 {
    q.iter().zip(centre).map(|(q, &(mid, range))| (2.0 * (q - mid) / range).powi(2)).sum::<f64>() / 6.0
}

/// Whether a configuration's singularity measures are all at or above the thresholds.
fn clear_of_singularities(
    geometry: &InverseKinematics,
    state: &Evaluation,
    thresholds: &SingularityThresholds,
) -> bool {
    geometry.singularity(&state.reached, &state.jacobian).is_none_or(|s| s.clear_of(thresholds))
}

/// The pose of point `target` turned by `angle` about its beam (the tool z axis).
fn rotated(target: &Pose, turn: &Matrix3<f64>) -> Pose {
    Pose::new(target.rotation * turn, target.translation)
}

/// The most threads [`run`] uses.
pub const MAX_THREADS: usize = 8;

/// Path points a thread of the node phase takes at most at a time.
const POINTS_PER_TAKE: usize = 4;

/// Target nodes per task of a layer of the forward pass: a layer of at most this many stays on
/// the calling thread, a larger one is shared out in tasks of this many (a thread takes the
/// next task when it is done, so that threads finish together).
const TARGETS_PER_TASK: usize = 64;

/// The node phase: per path point, every branch at every angle, kept when inside the limits
/// and clear of the singularities, then indexed for the edge search.
struct NodePhase<'a> {
    problem: &'a Problem<'a>,
    geometry: &'a InverseKinematics,
    thresholds: &'a SingularityThresholds,
    turns: &'a [Matrix3<f64>],
    step: [f64; 6],
    /// Every branch verified by the closed form's own forward kinematics (`solve_all`), for
    /// the test of the unverified path.
    verified: bool,
}

impl NodePhase<'_> {
    /// The layer of point `i` and its feasible (angle, branch) pairs. The closed form's
    /// branches are taken unverified where the arm allows ([`InverseKinematics::solve_all_unverified`]):
    /// the evaluation's forward kinematics is the check, a branch beyond the closed form's
    /// acceptance goes to the verified [`InverseKinematics::solve`] (refined or dropped there,
    /// as by `solve_all`), and one outside the limits, never evaluated, or a mirrored wrist's
    /// twin, which shares its pair's evaluation, is checked by the closed form's own forward
    /// kinematics. The nodes are those of `solve_all` (tested).
    fn layer(&self, i: usize, state: &mut Evaluation, reps: &mut Vec<[f64; 6]>) -> (Layer, usize) {
        let (robot, geometry, path) = (self.problem.robot, self.geometry, self.problem.path);
        let limits = robot.joint_limits();
        let damping = Damping::none();
        let (target, beam) = (&path.poses[i], &path.beams[i]);
        // Room for two representatives of every branch at every angle (a joint at ±π of
        // limits ±π has two), given back once the layer is complete.
        let mut nodes = Vec::with_capacity(2 * 8 * self.turns.len());
        let mut feasible = 0usize;
        let mut branches = [Branch::default(); 8];
        let mirrored = geometry.mirrored_wrist();
        // What an evaluation decides about a configuration: its manipulability and whether it
        // is clear of the singularities.
        let judge = |state: &Evaluation| {
            let m = state.manipulability;
            (m, m > 0.0 && clear_of_singularities(geometry, state, self.thresholds))
        };
        // One verified solution's representatives (whole turns change neither the pose nor the
        // Jacobian: one evaluation serves them all), kept when clear of the singularities.
        let mut keep = |reps: &[[f64; 6]], configuration: Configuration, j: usize, (m, clear): (f64, bool)| {
            if !clear {
                return;
            }
            feasible += 1;
            let branch = branch_index(configuration);
            nodes.extend(reps.iter().map(|q| Node { q: *q, angle: j as u16, branch, manipulability: m }));
        };
        // A verified solution evaluated at its first representative.
        let evaluate = |q: &[f64; 6], state: &mut Evaluation, reps: &mut Vec<[f64; 6]>| {
            representatives(q, limits, reps);
            (!reps.is_empty()).then(|| {
                state.update(robot, &reps[0], beam, &damping);
                judge(state)
            })
        };
        for (j, turn) in self.turns.iter().enumerate() {
            let pose = rotated(target, turn);
            let unverified = if self.verified { None } else { geometry.solve_all_unverified(&pose, &mut branches) };
            let Some((count, position, orientation)) = unverified else {
                let Ok(solutions) = geometry.solve_all(&pose) else { continue };
                for s in solutions.iter().filter(|s| !s.degenerate.any()) {
                    if let Some(judged) = evaluate(&s.q, state, reps) {
                        keep(reps, s.configuration, j, judged);
                    }
                }
                continue;
            };
            // The branch before, when it was evaluated as it stands: a mirrored wrist's twin
            // (same shoulder and elbow, the other wrist; the closed form gives them one after
            // the other) takes its manipulability and clearance (see
            // [`InverseKinematics::mirrored_wrist`]) and is checked by forward kinematics alone.
            let mut before: Option<(Configuration, (f64, bool))> = None;
            for b in branches[..count].iter().filter(|b| !b.degenerate.any()) {
                representatives(&b.q, limits, reps);
                let c = b.configuration;
                let twin = before
                    .take()
                    .filter(|(p, _)| mirrored && (p.shoulder, p.elbow) == (c.shoulder, c.elbow) && p.wrist != c.wrist)
                    .map(|p| p.1);
                let (reached, judged) = match (reps.is_empty(), twin) {
                    (true, _) => (geometry.chain().forward_angles(&b.angles), None),
                    (false, Some(judged)) => (geometry.chain().forward_angles(&b.angles), Some(judged)),
                    (false, None) => {
                        state.update(robot, &reps[0], beam, &damping);
                        (state.reached, Some(judge(state)))
                    }
                };
                let (p, o) = ik::pose_errors(&pose, &reached);
                if p <= position && o <= orientation {
                    if let Some(judged) = judged {
                        keep(reps, c, j, judged);
                        if twin.is_none() {
                            before = Some((c, judged));
                        }
                    }
                } else if let Ok(s) = geometry.solve(&pose, c)
                    && !s.degenerate.any()
                    && let Some(judged) = evaluate(&s.q, state, reps)
                {
                    keep(reps, s.configuration, j, judged);
                }
            }
        }
        nodes.shrink_to_fit();
        let mut layer = Layer { nodes, sorted: Vec::new() };
        layer.index(&self.step);
        (layer, feasible)
    }

    /// Every point's layer, in order, and the feasible pairs over all points: on the caller's
    /// thread, or shared out among the pool's in runs of at most [`POINTS_PER_TAKE`] points;
    /// the deadline is looked at before each point, and once it has passed the points not
    /// yet started are not.
    fn layers(
        &self,
        pool: Option<&rayon::ThreadPool>,
        deadline: Option<Instant>,
    ) -> Result<(Vec<Layer>, usize), Stopped> {
        let n = self.problem.path.len();
        let init = || (Evaluation::new(self.problem.robot), Vec::with_capacity(MAX_REPRESENTATIVES));
        let point = |(state, reps): &mut (Evaluation, Vec<[f64; 6]>), i: usize| {
            if deadline.is_some_and(|d| Instant::now() >= d) {
                return Err(Stopped::Deadline);
            }
            Ok(self.layer(i, state, reps))
        };
        let all: Vec<(Layer, usize)> = match pool {
            None => {
                let mut buffers = init();
                (0..n).map(|i| point(&mut buffers, i)).collect::<Result<_, _>>()?
            }
            Some(pool) => pool.install(|| {
                (0..n).into_par_iter().with_max_len(POINTS_PER_TAKE).map_init(init, point).collect::<Result<_, _>>()
            })?,
        };
        let feasible = all.iter().map(|p| p.1).sum();
        Ok((all.into_iter().map(|p| p.0).collect(), feasible))
    }
}

/// The threads [`run`] uses: the machine's parallelism, at most [`MAX_THREADS`].
pub fn default_threads() -> usize {
    std::thread::available_parallelism().map_or(1, |n| n.get()).clamp(1, MAX_THREADS)
}

/// Runs the global method on [`default_threads`] threads.
pub fn run(
    problem: &Problem,
    params: &GlobalParams,
    closed_loop: &ClosedLoopParams,
    thresholds: &SingularityThresholds,
    control: &mut Control,
) -> Result<(Run, GlobalReport), Stopped> {
    run_with_threads(problem, params, closed_loop, thresholds, control, default_threads())
}

/// Runs the global method with the node phase (closed form, evaluation, index per path point)
/// and each layer of the forward pass shared out among `threads` threads (at least one; on
/// one, everything runs on the calling thread, else on a pool of `threads` made for the run
/// while the caller waits, and reports progress between layers). The result is the same for
/// any count: every point and every
/// target node is computed by the same code whichever thread takes it, and the results are put
/// back in order.
pub fn run_with_threads(
    problem: &Problem,
    params: &GlobalParams,
    closed_loop: &ClosedLoopParams,
    thresholds: &SingularityThresholds,
    control: &mut Control,
    threads: usize,
) -> Result<(Run, GlobalReport), Stopped> {
    let threads = threads.max(1);
    let (robot, path) = (problem.robot, problem.path);
    let geometry = problem.geometry.expect("global runs only with a closed form");
    let n = path.len();
    let limits = robot.joint_limits();
    let a = params.angles.max(1);
    let da = std::f64::consts::TAU / a as f64;
    let grid: Vec<f64> = (0..a).map(|j| j as f64 * da).collect();
    let turns: Vec<Matrix3<f64>> = grid.iter().map(|&g| rot_z(g)).collect();

    // Largest joint steps.
    let mut step = [JOINT_JUMP; 6];
    if let Some(v) = robot.velocity_limits() {
        for k in 0..6 {
            step[k] = v[k] * path.dt + da;
        }
    }

    // One pool for the run (no pool on one thread: everything on the caller's).
    let pool = (threads > 1)
        .then(|| {
            rayon::ThreadPoolBuilder::new().num_threads(threads).thread_name(|k| format!("global-{k}")).build().ok()
        })
        .flatten();
    // Nodes, the points shared out among the threads.
    let nodes = NodePhase { problem, geometry, thresholds, turns: &turns, step, verified: false };
    let (layers, feasible) = nodes.layers(pool.as_ref(), control.deadline())?;
    let total_nodes = n * a * 8;
    let m_ref = layers.iter().flat_map(|l| l.nodes.iter().map(|n| n.manipulability)).fold(0.0, f64::max);
    let w = params.weights;
    let centre: [(f64, f64); 6] = std::array::from_fn(|k| (limits[k].mid(), limits[k].range()));
    // Per layer its node costs and its row of the map (each angle's cheapest node), shared
    // out among the pool's threads.
    let costs_of = |l: &Layer| {
        let cost: Vec<f64> = l
            .nodes
            .iter()
            .map(|n| w.manipulability * (m_ref / n.manipulability - 1.0) + w.joint_limits * limit_cost(&n.q, &centre))
            .collect();
        let mut row = vec![None::<f64>; a];
        for (node, &c) in l.nodes.iter().zip(&cost) {
            let slot = &mut row[node.angle as usize];
            *slot = Some(slot.map_or(c, |x| x.min(c)));
        }
        (cost, row)
    };
    let per_layer: Vec<(Vec<f64>, Vec<Option<f64>>)> = match &pool {
        None => layers.iter().map(costs_of).collect(),
        Some(pool) => pool.install(|| layers.par_iter().map(costs_of).collect()),
    };
    let (node_cost, rows): (Vec<Vec<f64>>, Vec<Vec<Option<f64>>>) = per_layer.into_iter().unzip();
    let map = CostMap { angles: grid.clone(), cost: rows };

    let cutting: Vec<bool> = {
        let mut c = vec![false; n];
        for m in path.moves.iter().filter(|m| m.kind == MoveKind::Cut) {
            c[m.start..m.start + m.len].iter_mut().for_each(|x| *x = true);
        }
        c
    };
    let mut branch_change = vec![false; n];
    for i in 1..n {
        branch_change[i] = !cutting[i - 1] && !cutting[i];
    }
    let graph = Graph { layers, step, reach: reach_of(&step), branch_change, motion: w.motion, pool: pool.as_ref() };

    // The forward pass, one progress report per path point.
    // Each report carries the cheapest node reached so far at that point (its joints reach the
    // point's pose turned about the beam exactly, up to the closed form's rounding).
    let mut progress = |i: usize, best: Option<(f64, usize)>, reached: usize| {
        let node = best.map(|(_, k)| &graph.layers[i].nodes[k]);
        control.step(&StepReport {
            method: Method::Global,
            index: i,
            q: node.map_or(&[0.0; 6][..], |n| &n.q[..]),
            position_error: 0.0,
            orientation_error: 0.0,
            manipulability: node.map_or(0.0, |n| n.manipulability),
            manipulability_baseline: None,
            projected_gradient_norm: None,
            global_cost: best.map(|(c, _)| c),
            global_nodes: Some(reached),
        })
    };
    let found = cheapest_path(&node_cost, &graph, &mut progress)?;
    let q6_only = rotation_is_last_joint(robot);
    let mut report = GlobalReport {
        angle: Vec::new(),
        branch: Vec::new(),
        total_cost: 0.0,
        feasible_fraction: if total_nodes > 0 { feasible as f64 / total_nodes as f64 } else { 0.0 },
        first_infeasible: None,
        q6_only,
        smoothed: false,
        map,
    };
    let mut notes = Vec::new();
    let (chosen, end) = match found {
        Ok((nodes, total)) => {
            report.total_cost = total;
            (nodes, None)
        }
        Err(first) => {
            report.first_infeasible = Some(first);
            notes.push(Note {
                index: first,
                code: WarningCode::GlobalInfeasible,
                message: infeasible_message(first, graph.layers[first].nodes.is_empty()),
            });
            // The best partial path: the cheapest path through the points before `first`.
            let partial = if first > 0 {
                cheapest_path(&node_cost[..first], &graph, &mut |_, _, _| Ok(()))?.ok().map(|(p, _)| p)
            } else {
                None
            };
            (partial.unwrap_or_default(), Some(first))
        }
    };

    // The profile: angle unwrapped, branch, joints.
    let count = chosen.len();
    let mut profile: Vec<f64> = Vec::with_capacity(count);
    for (i, &k) in chosen.iter().enumerate() {
        let g = grid[graph.layers[i].nodes[k].angle as usize];
        profile.push(match profile.last() {
            Some(&p) => unwrap_towards(g, p),
            None => g,
        });
    }
    let branches: Vec<Configuration> = chosen
        .iter()
        .enumerate()
        .map(|(i, &k)| Configuration::all()[graph.layers[i].nodes[k].branch as usize])
        .collect();
    let grid_q: Vec<[f64; 6]> = chosen.iter().enumerate().map(|(i, &k)| graph.layers[i].nodes[k].q).collect();
    let feasibility =
        Feasibility { robot, geometry, thresholds, step: &graph.step, branch_change: &graph.branch_change };
    let smoothed = smooth(&profile, &branches)
        .and_then(|angles| feasibility.solve_profile(problem, &angles, &branches, &grid_q).map(|q| (angles, q)));
    let (angles, joints_q) = match smoothed {
        Some((angles, q)) => {
            report.smoothed = true;
            (angles, q)
        }
        None => (profile, grid_q),
    };
    report.angle = angles;
    report.branch = branches;

    // Newton polish and metrics.
    let mut joints = JointPath::with_capacity(robot.dof(), count);
    let mut per_step = PerStep::with_capacity(count, true);
    let damping = Damping::for_robot(robot);
    let mut state = Evaluation::new(robot);
    let mut unconverged = 0usize;
    for (i, q0) in joints_q.iter().enumerate() {
        let (target, beam) = (&path.poses[i], &path.beams[i]);
        let mut q = DVector::from_column_slice(q0);
        state.update(robot, q.as_slice(), beam, &damping);
        let mut ok = false;
        for _ in 0..=closed_loop.max_iterations {
            let e = task_error(target, beam, &state.reached);
            let p = (e[0] * e[0] + e[1] * e[1] + e[2] * e[2]).sqrt();
            let o = (e[3] * e[3] + e[4] * e[4]).sqrt();
            if p <= closed_loop.tolerance && o <= closed_loop.tolerance {
                ok = true;
                break;
            }
            if !state.add_newton_step(&e, 0.1, &mut q) || q.iter().any(|x| !x.is_finite()) {
                q = DVector::from_column_slice(q0);
                state.update(robot, q.as_slice(), beam, &damping);
                break;
            }
            state.update(robot, q.as_slice(), beam, &damping);
        }
        if !ok {
            unconverged += 1;
            if unconverged == 1 {
                notes.push(Note {
                    index: i,
                    code: WarningCode::NotConverged,
                    message: format!("refinement did not reach {:.1e}", closed_loop.tolerance),
                });
            }
        }
        let singularity = geometry.singularity(&state.reached, &state.jacobian);
        per_step.record(target, beam, &state.reached, state.manipulability, singularity);
        joints.push(q.as_slice());
    }
    let outcome = match end {
        None => Outcome::Completed,
        Some(index) => Outcome::Diverged { index },
    };
    Ok((Run { joints, per_step, outcome, notes }, report))
}

fn infeasible_message(first: usize, no_nodes: bool) -> String {
    if no_nodes {
        format!(
            "no rotation about the beam and no branch reaches point {first} inside every joint limit and clear of the singularity thresholds"
        )
    } else {
        format!(
            "point {first} has feasible configurations, but none within the joint-step bound of a feasible path through the points before it"
        )
    }
}

/// The unwrapped angle profile smoothed within each run of one branch (ends held); `None` when
/// nothing changes.
fn smooth(profile: &[f64], branches: &[Configuration]) -> Option<Vec<f64>> {
    if profile.len() < 3 {
        return None;
    }
    let mut a = profile.to_vec();
    let mut b = a.clone();
    for _ in 0..SMOOTHING_PASSES {
        for i in 1..a.len() - 1 {
            b[i] = if branches[i - 1] == branches[i] && branches[i + 1] == branches[i] {
                0.25 * a[i - 1] + 0.5 * a[i] + 0.25 * a[i + 1]
            } else {
                a[i]
            };
        }
        a.copy_from_slice(&b);
    }
    (a != profile).then_some(a)
}

/// The constraints a profile must keep.
struct Feasibility<'a> {
    robot: &'a Robot,
    geometry: &'a InverseKinematics,
    thresholds: &'a SingularityThresholds,
    step: &'a [f64; 6],
    branch_change: &'a [bool],
}

impl Feasibility<'_> {
    /// The joints of a smoothed profile: each point's branch at its angle, the representative
    /// nearest the grid solution; `None` if a point leaves a limit, nears a singularity or a
    /// step exceeds its bound.
    fn solve_profile(
        &self,
        problem: &Problem,
        angles: &[f64],
        branches: &[Configuration],
        grid_q: &[[f64; 6]],
    ) -> Option<Vec<[f64; 6]>> {
        let path = problem.path;
        let limits = self.robot.joint_limits();
        let mut state = Evaluation::new(self.robot);
        let damping = Damping::none();
        let mut out: Vec<[f64; 6]> = Vec::with_capacity(angles.len());
        for (i, (&angle, &branch)) in angles.iter().zip(branches).enumerate() {
            let target = rotated(&path.poses[i], &rot_z(wrap_to_pi(angle)));
            let s = self.geometry.solve(&target, branch).ok()?;
            if s.degenerate.any() {
                return None;
            }
            let mut q = s.q;
            for k in 0..6 {
                q[k] = unwrap_towards(q[k], grid_q[i][k]);
            }
            if !q.iter().zip(limits).all(|(q, l)| l.contains(*q)) {
                return None;
            }
            state.update(self.robot, &q, &path.beams[i], &damping);
            if state.manipulability <= 0.0 || !clear_of_singularities(self.geometry, &state, self.thresholds) {
                return None;
            }
            if let Some(p) = out.last() {
                if (0..6).any(|k| (q[k] - p[k]).abs() > self.step[k]) {
                    return None;
                }
                if branch != branches[i - 1] && !self.branch_change[i] {
                    return None;
                }
            }
            out.push(q);
        }
        Some(out)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Random layers of clustered joint values (a few smooth curves plus noise, so that edges
    /// exist and blocks vary), indexed, with random branch-change points.
    fn random_graph(rng: &mut rand::rngs::StdRng) -> Graph<'static> {
        use rand::Rng;
        let layers_n: usize = rng.gen_range(2..=4);
        let step: [f64; 6] = std::array::from_fn(|_| rng.gen_range(0.05..0.6));
        let centre: [f64; 6] = std::array::from_fn(|_| rng.gen_range(-2.0..2.0));
        let mut layers: Vec<Layer> = (0..layers_n)
            .map(|_| {
                let count = rng.gen_range(0..80);
                let nodes = (0..count)
                    .map(|_| {
                        let t = rng.gen_range(-3.0..3.0);
                        Node {
                            q: std::array::from_fn(|k| {
                                centre[k] + t * (k as f64 - 2.5) * 0.3 + rng.gen_range(-0.3..0.3)
                            }),
                            angle: rng.gen_range(0..72),
                            branch: rng.gen_range(0..3),
                            manipulability: 1.0,
                        }
                    })
                    .collect();
                Layer { nodes, sorted: Vec::new() }
            })
            .collect();
        layers.iter_mut().for_each(|l| l.index(&step));
        let branch_change = (0..layers_n).map(|_| rng.gen_bool(0.5)).collect();
        Graph { layers, step, reach: reach_of(&step), branch_change, motion: 1.3, pool: None }
    }

    /// The pruned sources of every node (key run, bounding boxes) are exactly the edges of an
    /// all-pairs scan: same sources, same costs, on random layers of clustered joint values.
    #[test]
    fn the_pruned_sources_are_every_allowed_edge() {
        use rand::SeedableRng;
        let mut rng = rand::rngs::StdRng::seed_from_u64(7);
        let mut checked = (0usize, 0usize);
        for _ in 0..60 {
            let graph = random_graph(&mut rng);
            let (layers_n, step) = (graph.layers.len(), graph.step);
            for layer in 1..layers_n {
                for t in 0..graph.layers[layer].nodes.len() {
                    let mut got = Vec::new();
                    graph.sources(layer, t, &mut |s, c| got.push((s, c)));
                    got.sort_by_key(|p| p.0);
                    let b = &graph.layers[layer].nodes[t];
                    let want: Vec<(usize, f64)> = graph.layers[layer - 1]
                        .nodes
                        .iter()
                        .enumerate()
                        .filter(|(_, a)| a.branch == b.branch || graph.branch_change[layer])
                        .filter_map(|(s, a)| {
                            let ok = (0..6).all(|k| (b.q[k] - a.q[k]).abs() <= step[k]);
                            let cost = (0..6).map(|k| ((b.q[k] - a.q[k]) / step[k]).powi(2)).sum::<f64>() * 1.3 / 6.0;
                            ok.then_some((s, cost))
                        })
                        .collect();
                    assert_eq!(got.len(), want.len(), "layer {layer} node {t}");
                    for (g, w) in got.iter().zip(&want) {
                        assert_eq!(g.0, w.0);
                        assert!((g.1 - w.1).abs() < 1e-12);
                    }
                    checked.0 += 1;
                    checked.1 += want.len();
                }
            }
        }
        assert!(checked.0 > 1000 && checked.1 > 2000, "{checked:?} targets and edges checked");
    }

    /// The forward pass's search, which skips sources, blocks and branches by their least
    /// accumulated cost, finds the same cheapest source and total as the minimum over every
    /// edge (the first in the edge order on a tie), on random layers and random accumulated
    /// costs with ties and unreached nodes.
    #[test]
    fn the_cost_skipping_search_finds_the_cheapest_edge() {
        use rand::{Rng, SeedableRng};
        let mut rng = rand::rngs::StdRng::seed_from_u64(11);
        let mut found = 0usize;
        for _ in 0..60 {
            let graph = random_graph(&mut rng);
            for layer in 1..graph.layers.len() {
                let prev = &graph.layers[layer - 1];
                // Costs on a coarse grid (ties), some unreached.
                let cost: Vec<f64> = (0..prev.nodes.len())
                    .map(|_| if rng.gen_bool(0.2) { f64::INFINITY } else { f64::from(rng.gen_range(0..6u8)) * 0.25 })
                    .collect();
                let least = Least::of(prev, &cost);
                for t in 0..graph.layers[layer].nodes.len() {
                    let (mut best, mut arg) = (f64::INFINITY, u32::MAX);
                    graph.each_source(layer, t, |s, e| {
                        if cost[s] + e < best {
                            (best, arg) = (cost[s] + e, s as u32);
                        }
                    });
                    let got = graph.cheapest_source(layer, t, &cost, &least);
                    assert_eq!(got.1, arg, "layer {layer} node {t}");
                    assert_eq!(got.0.to_bits(), best.to_bits(), "layer {layer} node {t}");
                    found += usize::from(arg != u32::MAX);
                }
            }
        }
        assert!(found > 1000, "{found} targets with a source");
    }

    /// The unverified closed form, checked by the evaluation, with mirrored wrists' twins
    /// sharing one evaluation, keeps exactly the nodes of the verified `solve_all` each
    /// evaluated on its own (the manipulability to 1e-12): on the bench task (the nozzle, every
    /// branch, 24 angles — a third of the bench's, for the debug build's time) and with a joint
    /// 6 limit that leaves most branches outside (checked by the closed form's own forward
    /// kinematics there).
    #[test]
    fn unverified_branches_give_the_nodes_of_verified_ik() {
        use crate::solve::{SizeLimits, SolveParams, SolveSpec};
        let mut nozzle = SolveParams::default_task();
        nozzle.robot = nozzle.robot.with_tool(Pose::from_translation(nalgebra::Vector3::new(30.0, 0.0, 0.0)));
        let mut limits = nozzle.robot.joint_limits().to_vec();
        limits[5] = JointLimit { lower: -0.45, upper: 0.45 };
        let tight = SolveParams { robot: nozzle.robot.clone().with_joint_limits(limits).unwrap(), ..nozzle.clone() };
        for (params, angles, least, twins_least) in [(nozzle, 24, 50_000, 10_000), (tight, 24, 1_000, 0)] {
            let spec = SolveSpec::new(params, &SizeLimits::default()).unwrap();
            let p = spec.params();
            let path = spec.path().build();
            let geometry = InverseKinematics::new(&p.robot).unwrap();
            let problem = Problem { robot: &p.robot, geometry: Some(&geometry), path: &path };
            let mut branches = [Branch::default(); 8];
            assert!(geometry.solve_all_unverified(&path.poses[0], &mut branches).is_some());
            let turns: Vec<Matrix3<f64>> =
                (0..angles).map(|j| rot_z(j as f64 * std::f64::consts::TAU / angles as f64)).collect();
            let phase = |verified| NodePhase {
                problem: &problem,
                geometry: &geometry,
                thresholds: &p.thresholds,
                turns: &turns,
                step: [JOINT_JUMP; 6],
                verified,
            };
            let (fast, fast_feasible) = phase(false).layers(None, None).unwrap();
            let (slow, slow_feasible) = phase(true).layers(None, None).unwrap();
            assert_eq!(fast_feasible, slow_feasible);
            assert_eq!(fast.len(), slow.len());
            let (mut count, mut twins) = (0, 0);
            for (a, b) in fast.iter().zip(&slow) {
                assert_eq!(a.nodes.len(), b.nodes.len());
                for (x, y) in a.nodes.iter().zip(&b.nodes) {
                    assert_eq!((x.angle, x.branch), (y.angle, y.branch));
                    assert_eq!(x.q.map(f64::to_bits), y.q.map(f64::to_bits));
                    // A mirrored wrist's twin takes its pair's manipulability: equal to its own
                    // evaluation's up to rounding; the first of each pair to the bit.
                    let relative = (x.manipulability - y.manipulability).abs() / y.manipulability;
                    if x.manipulability != y.manipulability {
                        twins += 1;
                    }
                    assert!(relative <= 1e-12, "{relative:e}");
                }
                count += a.nodes.len();
            }
            assert!(count >= least, "{count} nodes");
            // The nozzle's twins are shared (about 35k of 86k nodes differ in the last bits); with
            // joint 6 within ±0.45 rad no twin (q6 + π) is inside the limits.
            assert!(twins >= twins_least, "{twins} shared twins");
        }
    }

    #[test]
    fn the_integer_rounding_matches_ceil_and_floor() {
        use rand::{Rng, SeedableRng};
        let mut rng = rand::rngs::StdRng::seed_from_u64(3);
        let mut xs = vec![
            0.0,
            -0.0,
            0.5,
            -0.5,
            1.0,
            -1.0,
            1.0 - f64::EPSILON,
            -1.0 + f64::EPSILON / 2.0,
            1.0 + f64::EPSILON,
            -1.0 - f64::EPSILON,
            f64::MIN_POSITIVE,
            -f64::MIN_POSITIVE,
            4503599627370495.5,
            -4503599627370495.5,
            9.3e18,
            -9.3e18,
            1e300,
            -1e300,
            f64::INFINITY,
            f64::NEG_INFINITY,
            f64::NAN,
        ];
        xs.extend((0..10_000).map(|_| rng.gen_range(-5.0..5.0)));
        xs.extend((0..1_000).map(|_| rng.gen_range(-5.0..5.0f64).round()));
        for x in xs {
            assert_eq!(ceil_to_i64(x), x.ceil() as i64, "{x}");
            assert_eq!(floor_to_i64(x), x.floor() as i64, "{x}");
        }
    }

    /// [`representatives`] from their definition: per joint the turns k from ⌈(lower − q)/2π⌉
    /// to ⌊(upper − q)/2π⌋ (the division form), then the i-th representative for i below
    /// [`MAX_REPRESENTATIVES`] read as a mixed-radix number, joint 1 its fastest digit.
    fn representatives_by_division(q: &[f64; 6], limits: &[JointLimit]) -> Vec<[f64; 6]> {
        let tau = std::f64::consts::TAU;
        let turns: Vec<(i64, i64)> = (0..6)
            .map(|k| (ceil_to_i64((limits[k].lower - q[k]) / tau), floor_to_i64((limits[k].upper - q[k]) / tau)))
            .collect();
        if turns.iter().any(|(lo, hi)| lo > hi) {
            return Vec::new();
        }
        let count = turns.iter().fold(1u128, |n, (lo, hi)| n.saturating_mul((hi - lo + 1) as u128));
        (0..count.min(MAX_REPRESENTATIVES as u128))
            .map(|mut i| {
                std::array::from_fn(|k| {
                    let (lo, hi) = turns[k];
                    let radix = (hi - lo + 1) as u128;
                    let digit = (i % radix) as i64;
                    i /= radix;
                    q[k] + (lo + digit) as f64 * tau
                })
            })
            .collect()
    }

    /// A joint value for the representative tests: mostly inside a turn, often at or next to a
    /// limit or ±π, sometimes far out or not a number.
    fn joint_value() -> impl proptest::strategy::Strategy<Value = f64> {
        use proptest::prelude::*;
        let pi = std::f64::consts::PI;
        prop_oneof![
            4 => -3.2..3.2f64,
            1 => prop_oneof![Just(pi), Just(-pi), Just(0.0), Just(-0.0), Just(pi - 1e-12), Just(-pi + 1e-12)],
            1 => (-3.2..3.2f64, -3i64..=3).prop_map(|(x, ulps)| f64::from_bits((x.to_bits() as i64 + ulps) as u64)),
            1 => -40.0..40.0f64,
            1 => prop_oneof![Just(f64::NAN), Just(f64::INFINITY), Just(1e-310), Just(-1e-310)],
        ]
    }

    /// Joint limits for the representative tests: ±π (the default), a turn less or more by a
    /// hair or by the division's margin, several turns, a narrow range, the ends of a
    /// joint value.
    fn joint_limit() -> impl proptest::strategy::Strategy<Value = JointLimit> {
        use proptest::prelude::*;
        let pi = std::f64::consts::PI;
        let tau = std::f64::consts::TAU;
        prop_oneof![
            3 => Just(JointLimit { lower: -pi, upper: pi }),
            1 => (-0.3..0.3f64).prop_map(move |c| JointLimit { lower: c - pi, upper: c + pi }),
            1 => (-3i64..=3).prop_map(move |u| JointLimit { lower: -pi, upper: f64::from_bits((pi.to_bits() as i64 + u) as u64) }),
            1 => (-2e-9..2e-9f64).prop_map(move |d| JointLimit { lower: -pi - d, upper: pi }),
            1 => (1.0..14.0f64, -1.0..1.0f64).prop_map(|(r, c)| JointLimit { lower: c - r, upper: c + r }),
            1 => (-3.0..3.0f64, 0.0..0.5f64).prop_map(|(a, w)| JointLimit { lower: a, upper: a + w }),
            1 => joint_value().prop_filter("finite", |x| x.is_finite()).prop_map(move |x| JointLimit { lower: x - tau, upper: x }),
        ]
    }

    proptest::proptest! {
        #![proptest_config(proptest::prelude::ProptestConfig::with_cases(20_000))]

        /// The representatives, whose turns skip the division inside a turn of a limit, are
        /// those of the division form to the bit, in the same order.
        #[test]
        fn representatives_equal_the_division_form(
            q in proptest::array::uniform6(joint_value()),
            limits in proptest::array::uniform6(joint_limit()),
        ) {
            let mut out = Vec::new();
            representatives(&q, &limits, &mut out);
            let want = representatives_by_division(&q, &limits);
            let bits = |v: &[[f64; 6]]| v.iter().map(|r| r.map(f64::to_bits)).collect::<Vec<_>>();
            proptest::prop_assert_eq!(bits(&out), bits(&want));
        }
    }

    #[test]
    fn representatives_cover_every_turn_inside_the_limits() {
        let pi = std::f64::consts::PI;
        let mut limits = vec![JointLimit { lower: -pi, upper: pi }; 6];
        let mut out = Vec::new();
        representatives(&[0.5; 6], &limits, &mut out);
        assert_eq!(out, vec![[0.5; 6]]);
        limits[0] = JointLimit { lower: -2.0 * pi, upper: 2.0 * pi };
        limits[5] = JointLimit { lower: -2.0 * pi, upper: 2.0 * pi };
        representatives(&[0.5; 6], &limits, &mut out);
        assert_eq!(out.len(), 4);
        for q in &out {
            assert!(q.iter().zip(&limits).all(|(q, l)| l.contains(*q)));
        }
        limits[2] = JointLimit { lower: 1.0, upper: 2.0 };
        representatives(&[0.5; 6], &limits, &mut out);
        assert!(out.is_empty());
    }
}
