//! A job of several contours cut from one sheet: nesting, the kerf, the start points and
//! leads, the cut order, and the cutting path in the robot's base frame.
//!
//! - [`Workpiece`]: the sheet frame's pose in the base frame; the contours lie in its xy plane
//!   and the beam points along its −z;
//! - [`JobContour`]: a validated contour and where it came from (for errors and the report);
//! - [`JobOptions`]: kerf, leads, pierce dwell, sampling, approach height, time step, an
//!   explicit order, limits;
//! - [`JobSpec::new`]: validation and planning — everything that can be wrong with a job is an
//!   error here, naming the contour; [`JobSpec::build`] samples the planned path;
//! - [`ContourReport`]: one contour in cut order: outer or hole, source, length, area, offset.
//!
//! Nesting is by containment: a contour inside an odd number of others is a hole, inside an
//! even number (none included) a part's outer contour — a part inside a hole of another part
//! is a part again. A contour is cut only after every contour inside it, so the holes of a
//! part come before its outer contour (once that is cut the part may move) and a part lying
//! in a hole comes before that hole (whose slug would carry it away). Among the contours ready
//! to cut, the next is the one whose pierce point is nearest the current position, starting
//! from the sheet's origin.
//!
//! Every outer contour is cut counter-clockwise and every hole clockwise, so the part is always
//! on the beam's left, whatever the drawing's winding; the scrap side is on its right. Unless
//! a start vertex is given, a contour starts in the middle of its longest edge (ties: the
//! lowest, then leftmost middle), where the contour is smooth and a lead can join it
//! tangentially; that point becomes a vertex.

use cavalier_contours::static_aabb2d_index::{StaticAABB2DIndex, StaticAABB2DIndexBuilder};
use nalgebra::{Matrix3, Vector3};

use super::contour::{Contour, Edge, POSITION_EPSILON, first_contact};
use super::leads::{Lead, LeadEnd};
use super::offset::offset_outward;
use super::polygon::MAX_COORDINATE;
use super::sampling::Sampling;
use super::trajectory::{CuttingPath, Move, MoveKind};
use crate::error::FieldError;
use crate::kinematics::BeamTask;
use crate::kinematics::pose::{Pose, rot_x};

/// The most contours one job may have: nesting and ordering look at pairs.
pub const MAX_CONTOURS: usize = 2_000;
/// The widest accepted kerf, mm.
pub const MAX_KERF: f64 = 100.0;
/// The longest accepted pierce dwell, s.
pub const MAX_PIERCE_DWELL: f64 = 60.0;

/// The sheet's pose in the robot's base frame: contours in its xy plane, the beam along its −z.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Workpiece {
    pose: Pose,
}

impl Workpiece {
    /// A sheet at `pose` (a rigid transform, e.g. from [`Pose::from_rows`]); the error names
    /// `workpiece` when its origin is farther than 1e6 mm.
    pub fn new(pose: Pose) -> Result<Self, FieldError> {
        if pose.translation.iter().any(|c| !c.is_finite() || c.abs() > MAX_COORDINATE) {
            return Err(FieldError::new("workpiece", format!("the origin must be within {MAX_COORDINATE} mm")));
        }
        Ok(Self { pose })
    }

    /// Today's default: a horizontal sheet at height `cut_z`, its axes the base frame's, so
    /// the beam points straight down (tool orientation Rx(π), as for the polygon).
    pub fn horizontal(cut_z: f64) -> Self {
        Self { pose: Pose::from_translation(Vector3::new(0.0, 0.0, cut_z)) }
    }

    /// The sheet frame in the base frame.
    pub fn pose(&self) -> &Pose {
        &self.pose
    }

    /// The tool orientation while cutting: the sheet's axes turned by Rx(π), so the tool z
    /// axis (the beam) is the sheet's −z.
    pub fn tool_orientation(&self) -> Matrix3<f64> {
        self.pose.rotation * rot_x(std::f64::consts::PI)
    }

    /// The base-frame point at sheet coordinates `p` and `height` above the sheet.
    pub fn to_base(&self, p: [f64; 2], height: f64) -> Vector3<f64> {
        self.pose.transform_point(&Vector3::new(p[0], p[1], height))
    }
}

/// One contour of a job and where it came from.
#[derive(Clone, Debug, PartialEq)]
pub struct JobContour {
    /// The contour in sheet coordinates, mm.
    pub contour: Contour,
    /// The request field errors about it name (`contours[3]`, `drawing`).
    pub field: String,
    /// Its origin for a person: `contours[3]`, a DXF entity's type and handle, an SVG element.
    pub source: String,
    /// The vertex to start at, when the request gives one (an index into its vertices).
    pub start: Option<usize>,
}

impl JobContour {
    /// Contour `index` of a request's `contours` list, built already: named `contours[index]`
    /// (field and source), no start vertex.
    pub fn numbered(index: usize, contour: Contour) -> Self {
        let field = format!("contours[{index}]");
        Self { contour, source: field.clone(), field, start: None }
    }

    /// Contour `index` of a request's `contours` list: vertices `[x, y, bulge]` (bulge 0 for a
    /// wire `[x, y]`) and an optional start vertex. Errors name `contours[index]`,
    /// `contours[index].vertices[i]` or `contours[index].start`.
    pub fn from_request(
        index: usize,
        vertices: &[[f64; 3]],
        start: Option<usize>,
        max_vertices: usize,
    ) -> Result<Self, FieldError> {
        let field = format!("contours[{index}]");
        let v = vertices.iter().map(|v| super::contour::Vertex::new(v[0], v[1], v[2])).collect();
        let contour = Contour::new(v, max_vertices).map_err(|e| match e {
            super::contour::ContourError::Vertex { index: i, message } => {
                FieldError::new(format!("{field}.vertices[{i}]"), message)
            }
            other => FieldError::new(format!("{field}.vertices"), other.to_string()),
        })?;
        if let Some(s) = start
            && s >= contour.edge_count()
        {
            return Err(FieldError::new(
                format!("{field}.start"),
                format!("must be a vertex index below {}", contour.edge_count()),
            ));
        }
        Ok(Self { start, ..Self::numbered(index, contour) })
    }

    /// An error about this contour: its field, the message prefixed with its source when that
    /// says more than the field.
    fn error(&self, message: impl std::fmt::Display) -> FieldError {
        if self.source == self.field {
            FieldError::new(&self.field, message.to_string())
        } else {
            FieldError::new(&self.field, format!("{}: {message}", self.source))
        }
    }
}

/// The job's parameters besides its contours.
#[derive(Clone, Debug, PartialEq)]
pub struct JobOptions {
    /// Width of the cut, mm (≥ 0): the beam runs kerf/2 outside outer contours, inside holes.
    pub kerf: f64,
    /// The lead onto each contour.
    pub lead_in: Lead,
    /// The lead off each contour.
    pub lead_out: Lead,
    /// How long the beam stays at the pierce point, s.
    pub pierce_dwell: f64,
    /// Sample spacing and chord tolerance.
    pub sampling: Sampling,
    /// Height above the sheet of the approach, retract and travel, mm.
    pub approach_height: f64,
    /// The sheet's pose.
    pub workpiece: Workpiece,
    /// Time between consecutive points, s.
    pub dt: f64,
    /// An explicit cut order (indices into the contours, each once), or `None` to choose.
    pub order: Option<Vec<usize>>,
    /// The most points the path may have.
    pub max_points: usize,
    /// The most vertices one offset contour may have.
    pub max_vertices: usize,
}

/// Outer contour of a part or hole in one.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ContourKind {
    /// A part's outer contour (inside an even number of others).
    Outer,
    /// A hole (inside an odd number of others).
    Hole,
}

/// One contour of the job, in cut order.
#[derive(Clone, Debug, PartialEq)]
pub struct ContourReport {
    /// Its index among the job's contours as given.
    pub input: usize,
    /// Outer or hole.
    pub kind: ContourKind,
    /// Where it came from (as [`JobContour::source`]).
    pub source: String,
    /// How many contours enclose it.
    pub depth: usize,
    /// The input index of the innermost contour enclosing it.
    pub parent: Option<usize>,
    /// Length of the drawn contour, mm.
    pub length: f64,
    /// Area it encloses, mm².
    pub area: f64,
    /// The beam path's offset from the drawn contour, mm, positive outward: +kerf/2 for an
    /// outer contour, −kerf/2 for a hole.
    pub offset: f64,
    /// Length of the beam path along the contour (the offset contour), mm.
    pub beam_length: f64,
    /// Where the cut starts and ends on the beam path, sheet coordinates, mm.
    pub start: [f64; 2],
    /// Where the beam pierces, sheet coordinates, mm.
    pub pierce: [f64; 2],
    /// The drawn contour's vertices as given, sheet coordinates (mm) with their bulges.
    pub vertices: Vec<super::contour::Vertex>,
}

/// One geometric piece of the planned path, in sheet coordinates (z above the sheet).
#[derive(Clone, Copy, Debug, PartialEq)]
enum Piece {
    /// A straight move in 3D.
    Line([f64; 3], [f64; 3]),
    /// An edge on the sheet.
    Edge(Edge),
    /// `n` samples held at the point.
    Dwell([f64; 3], usize),
}

/// The smallest turn of the tangent at a point where two pieces meet that makes the point a
/// vertex of the path (rad): tangent-continuous joints (an arc running into its tangent line)
/// are not vertices, whatever their sampled chords suggest.
const VERTEX_TURN: f64 = 1e-6;

/// Direction of travel at the start and at the end of a piece in the sheet's plane (rad), if
/// it moves in the plane: an arc's tangents make half its included angle with its chord.
fn tangents(piece: &Piece) -> Option<(f64, f64)> {
    let (from, to, bulge) = match piece {
        Piece::Edge(e) => (e.from, e.to, e.bulge),
        Piece::Line(a, b) if (a[2] - b[2]).abs() < 1e-12 => ([a[0], a[1]], [b[0], b[1]], 0.0),
        _ => return None,
    };
    let (dx, dy) = (to[0] - from[0], to[1] - from[1]);
    if dx == 0.0 && dy == 0.0 {
        return None;
    }
    let chord = dy.atan2(dx);
    let half = 2.0 * bulge.atan();
    Some((chord - half, chord + half))
}

/// How much the direction of travel turns from the end of `a` to the start of `b`, rad in
/// [0, π]; 0 when either has no direction in the plane.
fn tangent_turn(a: &Piece, b: &Piece) -> f64 {
    match (tangents(a), tangents(b)) {
        (Some((_, end)), Some((start, _))) => {
            let d = (start - end).rem_euclid(std::f64::consts::TAU);
            d.min(std::f64::consts::TAU - d)
        }
        _ => 0.0,
    }
}

/// A validated, planned job. Build one with [`JobSpec::new`], sample it with [`JobSpec::build`].
#[derive(Clone, Debug, PartialEq)]
pub struct JobSpec {
    pieces: Vec<(MoveKind, usize, Piece)>,
    reports: Vec<ContourReport>,
    order: Vec<usize>,
    sampling: Sampling,
    workpiece: Workpiece,
    dt: f64,
    points: usize,
}

/// A contour as planned: its nesting, its beam path (rotated to start at the start point) and
/// its leads.
struct Planned {
    depth: usize,
    parent: Option<usize>,
    beam: Contour,
    lead_in: Option<Edge>,
    lead_out: Option<Edge>,
}

impl Planned {
    fn kind(&self) -> ContourKind {
        if self.depth.is_multiple_of(2) { ContourKind::Outer } else { ContourKind::Hole }
    }
    fn start(&self) -> [f64; 2] {
        self.beam.vertices()[0].point()
    }
    fn pierce(&self) -> [f64; 2] {
        self.lead_in.map_or(self.start(), |e| e.from)
    }
    fn end(&self) -> [f64; 2] {
        self.lead_out.map_or(self.start(), |e| e.to)
    }
}

impl JobSpec {
    /// Validates and plans the job. Errors name the contour's field (`contours[2]`,
    /// `drawing`) with its source, or the option (`kerf`, `lead_in.length`, `order[1]`, ...).
    pub fn new(contours: &[JobContour], options: JobOptions) -> Result<Self, FieldError> {
        validate_options(contours, &options)?;
        let n = contours.len();
        let drawn: Vec<&Contour> = contours.iter().map(|c| &c.contour).collect();
        if let Some((i, j, p)) = first_contact(&drawn) {
            return Err(contours[j].error(format!(
                "touches or crosses {} at ({:.4}, {:.4}) mm: contours must lie apart",
                contours[i].source, p[0], p[1]
            )));
        }
        let (parent, depth) = nesting(&drawn);
        let half = options.kerf / 2.0;
        let mut planned = Vec::with_capacity(n);
        for (i, c) in contours.iter().enumerate() {
            let hole = depth[i] % 2 == 1;
            let drawn = start_at(c, hole)?;
            let beam = offset_outward(&drawn, if hole { -half } else { half }, options.max_vertices)
                .map_err(|e| c.error(e))?;
            let beam = rotate_to_nearest(&beam, drawn.vertices()[0].point());
            planned.push(Planned { depth: depth[i], parent: parent[i], beam, lead_in: None, lead_out: None });
        }
        if half > 0.0 {
            let beams: Vec<&Contour> = planned.iter().map(|p| &p.beam).collect();
            if let Some((i, j, p)) = first_contact(&beams) {
                return Err(contours[j].error(format!(
                    "its beam path touches that of {} at ({:.4}, {:.4}) mm: the material between them is narrower than the kerf",
                    contours[i].source, p[0], p[1]
                )));
            }
            // Without crossing, a beam path can still have passed over its parent's: a part
            // in a hole that is less than a kerf smaller than the hole.
            for (i, p) in planned.iter().enumerate() {
                if let Some(q) = p.parent
                    && planned[q].beam.winding_number(p.start()) == 0
                {
                    return Err(contours[i].error(format!(
                        "its beam path lies outside that of {}, which encloses it: the material between them is narrower than the kerf",
                        contours[q].source
                    )));
                }
            }
        }
        let beams = beam_index(&planned);
        for i in 0..n {
            let beam = &planned[i].beam;
            let s = beam.vertices()[0].point();
            let t_in = beam.edge(0).tangent_at(0.0);
            let t_out = beam.edge(beam.edge_count() - 1).tangent_at(1.0);
            // The scrap is on the right of the direction of travel (outer contours run
            // counter-clockwise, holes clockwise).
            let right = |t: [f64; 2]| [t[1], -t[0]];
            let lead_in = options.lead_in.edge(LeadEnd::In, s, t_in, right(t_in));
            let lead_out = options.lead_out.edge(LeadEnd::Out, s, t_out, right(t_out));
            for (edge, lead, end, field) in [
                (lead_in, options.lead_in, LeadEnd::In, "lead_in"),
                (lead_out, options.lead_out, LeadEnd::Out, "lead_out"),
            ] {
                let Some(e) = edge else { continue };
                if let Some((j, p)) = lead_conflict(&e, i, end, s, &planned, beams.as_ref()) {
                    let t = if end == LeadEnd::In { t_in } else { t_out };
                    let fits = longest_fitting(lead, end, s, t, i, &planned, beams.as_ref());
                    let what = if end == LeadEnd::In { "lead-in" } else { "lead-out" };
                    let how = match j {
                        Some(j) => format!("it meets the beam path of {}", contours[j].source),
                        None => "it ends on the part's side of the contour".to_string(),
                    };
                    return Err(FieldError::new(
                        format!("{field}.length"),
                        format!(
                            "the {what} of {} does not fit in the scrap: {how} at ({:.4}, {:.4}) mm; at most {:.3} mm fits there",
                            contours[i].source, p[0], p[1], fits
                        ),
                    ));
                }
            }
            planned[i].lead_in = lead_in;
            planned[i].lead_out = lead_out;
        }
        let order = match &options.order {
            Some(o) => {
                check_order(o, &planned, contours)?;
                o.clone()
            }
            None => nearest_ready_order(&planned),
        };
        let h = options.approach_height;
        let dwell = (options.pierce_dwell / options.dt).ceil() as usize;
        let mut pieces = Vec::new();
        let mut reports = Vec::with_capacity(n);
        let lift = |p: [f64; 2], z: f64| [p[0], p[1], z];
        for (k, &i) in order.iter().enumerate() {
            let p = &planned[i];
            if k > 0 {
                let prev = planned[order[k - 1]].end();
                pieces.push((MoveKind::Retract, k - 1, Piece::Line(lift(prev, 0.0), lift(prev, h))));
                pieces.push((MoveKind::Travel, k, Piece::Line(lift(prev, h), lift(p.pierce(), h))));
            }
            pieces.push((MoveKind::Approach, k, Piece::Line(lift(p.pierce(), h), lift(p.pierce(), 0.0))));
            if dwell > 0 {
                pieces.push((MoveKind::Pierce, k, Piece::Dwell(lift(p.pierce(), 0.0), dwell)));
            }
            if let Some(e) = p.lead_in {
                pieces.push((MoveKind::LeadIn, k, Piece::Edge(e)));
            }
            pieces.extend(p.beam.edges().map(|e| (MoveKind::Cut, k, Piece::Edge(e))));
            if let Some(e) = p.lead_out {
                pieces.push((MoveKind::LeadOut, k, Piece::Edge(e)));
            }
            let c = &contours[i].contour;
            reports.push(ContourReport {
                input: i,
                kind: p.kind(),
                source: contours[i].source.clone(),
                depth: p.depth,
                parent: p.parent,
                length: c.length(),
                area: c.area(),
                offset: if p.kind() == ContourKind::Hole { -half } else { half },
                beam_length: p.beam.length(),
                start: p.start(),
                pierce: p.pierce(),
                vertices: c.vertices().to_vec(),
            });
        }
        if let Some(&last) = order.last() {
            let end = planned[last].end();
            pieces.push((MoveKind::Retract, n - 1, Piece::Line(lift(end, 0.0), lift(end, h))));
        }
        let mut points = 1usize;
        for (_, _, piece) in &pieces {
            points = points.saturating_add(piece_samples(piece, &options.sampling));
        }
        if points > options.max_points {
            return Err(FieldError::new(
                "step",
                format!(
                    "the path would have {points} points; at most {} are accepted per request: a larger step or chord tolerance",
                    options.max_points
                ),
            ));
        }
        Ok(Self {
            pieces,
            reports,
            order,
            sampling: options.sampling,
            workpiece: options.workpiece,
            dt: options.dt,
            points,
        })
    }

    /// The contours in cut order.
    pub fn contours(&self) -> &[ContourReport] {
        &self.reports
    }

    /// The cut order: input indices of the contours.
    pub fn order(&self) -> &[usize] {
        &self.order
    }

    /// Number of points the path will have.
    pub fn point_count(&self) -> usize {
        self.points
    }

    /// The sampled path in the robot's base frame, time stamps i·dt.
    pub fn build(&self) -> CuttingPath {
        let mut local: Vec<[f64; 3]> = Vec::with_capacity(self.points);
        let mut distance: Vec<f64> = Vec::with_capacity(self.points);
        let mut moves: Vec<Move> = Vec::new();
        let mut vertices: Vec<usize> = Vec::new();
        let mut travelled = 0.0;
        let mut previous: Option<&Piece> = None;
        for (kind, contour, piece) in &self.pieces {
            let before = local.len();
            let turns = previous.is_some_and(|p| tangent_turn(p, piece) > VERTEX_TURN);
            previous = Some(piece);
            if before == 0 {
                local.push(piece_start(piece));
                distance.push(0.0);
            }
            let mut push = |p: [f64; 3], d: f64| {
                travelled += d;
                local.push(p);
                distance.push(travelled);
            };
            match piece {
                Piece::Line(a, b) => {
                    let len = ((b[0] - a[0]).powi(2) + (b[1] - a[1]).powi(2) + (b[2] - a[2]).powi(2)).sqrt();
                    let n = line_intervals(len, self.sampling.step());
                    for k in 1..=n {
                        let t = k as f64 / n as f64;
                        let p = if k == n { *b } else { std::array::from_fn(|j| a[j] + (b[j] - a[j]) * t) };
                        push(p, len / n as f64);
                    }
                }
                Piece::Edge(e) => self.sampling.sample(e, &mut |p, d| push([p[0], p[1], 0.0], d)),
                Piece::Dwell(p, n) => (0..*n).for_each(|_| push(*p, 0.0)),
            }
            let added = local.len() - before;
            if added == 0 {
                continue;
            }
            match moves.last_mut() {
                Some(m) if m.kind == *kind && m.contour == *contour => {
                    // This piece continues the move; where the true tangents differ, the
                    // point it starts from is a vertex of the contour.
                    if turns {
                        vertices.push(before - 1);
                    }
                    m.len += added;
                }
                _ => moves.push(Move { kind: *kind, contour: *contour, start: before, len: added }),
            }
        }
        let rotation = self.workpiece.tool_orientation();
        let poses: Vec<Pose> =
            local.iter().map(|p| Pose::new(rotation, self.workpiece.to_base([p[0], p[1]], p[2]))).collect();
        let beam = BeamTask::new(rotation.column(2).into_owned());
        let time = (0..poses.len()).map(|i| i as f64 * self.dt).collect();
        CuttingPath {
            beams: vec![beam; poses.len()],
            poses,
            time,
            segments: Vec::new(),
            moves,
            distance,
            dt: self.dt,
            vertices,
        }
    }
}

fn validate_options(contours: &[JobContour], o: &JobOptions) -> Result<(), FieldError> {
    if contours.is_empty() {
        return Err(FieldError::new("contours", "no contour to cut"));
    }
    if contours.len() > MAX_CONTOURS {
        return Err(FieldError::new(
            "contours",
            format!("at most {MAX_CONTOURS} contours are accepted per job, got {}", contours.len()),
        ));
    }
    if !o.kerf.is_finite() || !(0.0..=MAX_KERF).contains(&o.kerf) {
        return Err(FieldError::new("kerf", format!("must be a number of mm in [0, {MAX_KERF}]")));
    }
    if !o.pierce_dwell.is_finite() || !(0.0..=MAX_PIERCE_DWELL).contains(&o.pierce_dwell) {
        return Err(FieldError::new("pierce_dwell", format!("must be a number of seconds in [0, {MAX_PIERCE_DWELL}]")));
    }
    if !o.approach_height.is_finite() || !(0.0..=MAX_COORDINATE).contains(&o.approach_height) {
        return Err(FieldError::new("approach_height", "must be a finite number of mm, 0 ≤ approach_height ≤ 1e6"));
    }
    if !o.dt.is_finite() || !(1e-6..=10.0).contains(&o.dt) {
        return Err(FieldError::new("dt", "must be a number of seconds in [1e-6, 10]"));
    }
    for c in contours {
        if let Some(s) = c.start
            && s >= c.contour.edge_count()
        {
            return Err(FieldError::new(
                format!("{}.start", c.field),
                format!("must be a vertex index below {}", c.contour.edge_count()),
            ));
        }
    }
    Ok(())
}

/// For each contour the innermost contour containing it and how many contain it. Contours do
/// not touch (checked before), so one is inside another exactly when any of its vertices is.
fn nesting(contours: &[&Contour]) -> (Vec<Option<usize>>, Vec<usize>) {
    let n = contours.len();
    let mut parent = vec![None; n];
    let mut count = vec![0usize; n];
    for i in 0..n {
        let (lo, hi) = contours[i].bounds();
        let p = contours[i].vertices()[0].point();
        let mut best: Option<usize> = None;
        for j in 0..n {
            let (lj, hj) = contours[j].bounds();
            let inside_box = lj[0] <= lo[0] && lj[1] <= lo[1] && hj[0] >= hi[0] && hj[1] >= hi[1];
            if j == i || !inside_box || contours[j].area() <= contours[i].area() {
                continue;
            }
            if contours[j].winding_number(p) != 0 {
                count[i] += 1;
                if best.is_none_or(|b| contours[j].area() < contours[b].area()) {
                    best = Some(j);
                }
            }
        }
        parent[i] = best;
    }
    (parent, count)
}

/// The drawn contour in its cutting direction (outer counter-clockwise, hole clockwise),
/// starting at its start point: the given vertex, or a new vertex in the middle of the
/// longest edge.
fn start_at(c: &JobContour, hole: bool) -> Result<Contour, FieldError> {
    let k = &c.contour;
    let n = k.edge_count();
    let flip = k.is_ccw() == hole;
    let oriented = if flip { k.reversed() } else { k.clone() };
    if let Some(s) = c.start {
        // reversed() keeps vertex 0 and turns vertex i into n − i.
        let at = if flip { (n - s) % n } else { s };
        return Ok(oriented.rotated(at));
    }
    let (lo, hi) = k.bounds();
    let eps = 1e-9 * (1.0 + lo.iter().chain(hi.iter()).fold(0.0f64, |m, v| m.max(v.abs())));
    let mut best: Option<(usize, f64, [f64; 2])> = None;
    for (i, e) in oriented.edges().enumerate() {
        let (len, mid) = (e.length(), e.point_at(0.5));
        let better = match best {
            None => true,
            Some((_, bl, bm)) => {
                if len > bl * (1.0 + 1e-9) {
                    true
                } else if len < bl * (1.0 - 1e-9) {
                    false
                } else if mid[1] < bm[1] - eps {
                    true
                } else {
                    (mid[1] - bm[1]).abs() <= eps && mid[0] < bm[0] - eps
                }
            }
        };
        if better {
            best = Some((i, len, mid));
        }
    }
    let (i, _, _) = best.ok_or_else(|| c.error("the contour has no edge"))?;
    Ok(oriented.with_edge_split(i).rotated(i + 1))
}

/// `beam` starting at its point nearest `p` (a new vertex there unless one is within the
/// position tolerance).
fn rotate_to_nearest(beam: &Contour, p: [f64; 2]) -> Contour {
    let mut best = (0usize, 0.0f64, f64::INFINITY);
    for (i, e) in beam.edges().enumerate() {
        let (t, _, d) = e.closest(p);
        if d < best.2 {
            best = (i, t, d);
        }
    }
    let (i, t, _) = best;
    let e = beam.edge(i);
    let at_start = t * e.length() <= POSITION_EPSILON;
    let at_end = (1.0 - t) * e.length() <= POSITION_EPSILON;
    if at_start {
        beam.rotated(i)
    } else if at_end {
        beam.rotated(i + 1)
    } else {
        beam.with_edge_split_at(i, t).rotated(i + 1)
    }
}

/// The beam paths' boxes, to find those near a lead without looking at every one (`None` if
/// the index cannot be built: then every beam path is looked at).
fn beam_index(planned: &[Planned]) -> Option<StaticAABB2DIndex<f64>> {
    let mut b = StaticAABB2DIndexBuilder::new(planned.len());
    for p in planned {
        let (lo, hi) = p.beam.bounds();
        b.add(lo[0], lo[1], hi[0], hi[1]);
    }
    b.build().ok()
}

/// The first beam path (in input order) a lead meets other than at its own contour's start
/// point `s`; `beams` indexes the beam paths' boxes.
fn lead_contact(
    e: &Edge,
    s: [f64; 2],
    planned: &[Planned],
    beams: Option<&StaticAABB2DIndex<f64>>,
) -> Option<(usize, [f64; 2])> {
    use cavalier_contours::polyline::{PlineSource, PlineSourceMut, Polyline};
    let mut lead = Polyline::new();
    lead.add(e.from[0], e.from[1], e.bulge);
    lead.add(e.to[0], e.to[1], 0.0);
    let ext = lead.extents()?;
    let lead_box = ([ext.min_x, ext.min_y], [ext.max_x, ext.max_y]);
    let lead_index = lead.create_approx_aabb_index();
    // The boxes near the lead's, with room to spare; the exact box test follows.
    let m = 2.0 * POSITION_EPSILON;
    let near = match beams {
        Some(index) => {
            let mut near = index.query(lead_box.0[0] - m, lead_box.0[1] - m, lead_box.1[0] + m, lead_box.1[1] + m);
            near.sort_unstable();
            near
        }
        None => (0..planned.len()).collect(),
    };
    for j in near {
        let p = &planned[j];
        if !super::contour::boxes_meet(lead_box, p.beam.bounds(), POSITION_EPSILON)
            || !super::contour::segments_may_meet(&lead_index, &p.beam)
        {
            continue;
        }
        let options = cavalier_contours::polyline::FindIntersectsOptions {
            pline1_aabb_index: Some(&lead_index),
            pos_equal_eps: POSITION_EPSILON,
        };
        let found = lead.find_intersects_opt(&p.beam, &options);
        let points = found
            .basic_intersects
            .iter()
            .map(|i| i.point)
            .chain(found.overlapping_intersects.iter().flat_map(|o| [o.point1, o.point2]));
        for q in points {
            if (q.x - s[0]).hypot(q.y - s[1]) > 10.0 * POSITION_EPSILON {
                return Some((j, [q.x, q.y]));
            }
        }
    }
    None
}

/// What keeps lead `e` of contour `own` out of the scrap: a beam path it meets (other than at
/// its start point `s`), or `None` with its far end when that lies on the part's side of its
/// own contour (a lead can leave the scrap without crossing by touching, as an arc lead that
/// is internally tangent to a small hole does).
fn lead_conflict(
    e: &Edge,
    own: usize,
    end: LeadEnd,
    s: [f64; 2],
    planned: &[Planned],
    beams: Option<&StaticAABB2DIndex<f64>>,
) -> Option<(Option<usize>, [f64; 2])> {
    if let Some((j, p)) = lead_contact(e, s, planned, beams) {
        return Some((Some(j), p));
    }
    let far = if end == LeadEnd::In { e.from } else { e.to };
    let inside = planned[own].beam.winding_number(far) != 0;
    let scrap_inside = planned[own].kind() == ContourKind::Hole;
    if inside != scrap_inside { Some((None, far)) } else { None }
}

/// The longest lead of `lead`'s kind that fits at `s` (bisection; for the error message).
fn longest_fitting(
    lead: Lead,
    end: LeadEnd,
    s: [f64; 2],
    tangent: [f64; 2],
    own: usize,
    planned: &[Planned],
    beams: Option<&StaticAABB2DIndex<f64>>,
) -> f64 {
    // The scrap is on the right of the direction of travel.
    let scrap = [tangent[1], -tangent[0]];
    let (mut lo, mut hi) = (0.0, lead.length());
    for _ in 0..40 {
        let mid = 0.5 * (lo + hi);
        let fits = Lead::new(lead.kind(), mid)
            .ok()
            .and_then(|l| l.edge(end, s, tangent, scrap))
            .is_none_or(|e| lead_conflict(&e, own, end, s, planned, beams).is_none());
        if fits {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    lo
}

/// Whether every contour inside contour `i` comes before it in `order`.
fn check_order(order: &[usize], planned: &[Planned], contours: &[JobContour]) -> Result<(), FieldError> {
    let n = planned.len();
    if order.len() != n {
        return Err(FieldError::new(
            "order",
            format!("must list every contour once: {n} indices expected, got {}", order.len()),
        ));
    }
    let mut position = vec![usize::MAX; n];
    for (k, &i) in order.iter().enumerate() {
        if i >= n {
            return Err(FieldError::new(format!("order[{k}]"), format!("must be a contour index below {n}")));
        }
        if position[i] != usize::MAX {
            return Err(FieldError::new(format!("order[{k}]"), format!("contour {i} is listed twice")));
        }
        position[i] = k;
    }
    for (k, &i) in order.iter().enumerate() {
        if let Some(p) = planned[i].parent
            && position[p] < k
        {
            let what = |c: &Planned| if c.kind() == ContourKind::Hole { "hole" } else { "outer contour" };
            return Err(FieldError::new(
                format!("order[{}]", position[p]),
                format!(
                    "{} ({}, contour {p}) would be cut before {} ({}, contour {i}) inside it: every contour inside another is cut first",
                    contours[p].source,
                    what(&planned[p]),
                    contours[i].source,
                    what(&planned[i])
                ),
            ));
        }
    }
    Ok(())
}

/// Nearest ready contour next, from the sheet's origin: a contour is ready once every contour
/// inside it is cut.
fn nearest_ready_order(planned: &[Planned]) -> Vec<usize> {
    let pierce: Vec<[f64; 2]> = planned.iter().map(Planned::pierce).collect();
    let end: Vec<[f64; 2]> = planned.iter().map(Planned::end).collect();
    let parent: Vec<Option<usize>> = planned.iter().map(|p| p.parent).collect();
    nearest_ready(&pierce, &end, &parent)
}

/// [`nearest_ready_order`] of contours given by their pierce points, end points and parents.
fn nearest_ready(pierce: &[[f64; 2]], end: &[[f64; 2]], parent: &[Option<usize>]) -> Vec<usize> {
    let n = pierce.len();
    let mut inside = vec![0usize; n];
    for q in parent.iter().flatten() {
        inside[*q] += 1;
    }
    let mut order = Vec::with_capacity(n);
    let mut at = [0.0, 0.0];
    let mut ready: Vec<usize> = (0..n).filter(|&i| inside[i] == 0).collect();
    let mut near: Vec<usize> = Vec::new();
    for _ in 0..n {
        // The nearest by the squared distance first (cheap), then the exact comparison of the
        // distances (and the index on a tie) among those within rounding of it, so that the
        // choice is the one of comparing every distance.
        let d2 = |i: usize| (pierce[i][0] - at[0]).powi(2) + (pierce[i][1] - at[1]).powi(2);
        let least = ready.iter().map(|&i| d2(i)).fold(f64::INFINITY, f64::min);
        near.clear();
        near.extend(ready.iter().copied().filter(|&i| d2(i) <= least * (1.0 + 1e-9) + f64::MIN_POSITIVE));
        let d = |i: usize| (pierce[i][0] - at[0]).hypot(pierce[i][1] - at[1]);
        let next = near
            .iter()
            .copied()
            .min_by(|&a, &b| d(a).total_cmp(&d(b)).then(a.cmp(&b)))
            .expect("a contour tree always has a contour with nothing left inside");
        ready.retain(|&i| i != next);
        if let Some(q) = parent[next] {
            inside[q] -= 1;
            if inside[q] == 0 {
                ready.push(q);
            }
        }
        at = end[next];
        order.push(next);
    }
    order
}

fn line_intervals(len: f64, step: f64) -> usize {
    if len == 0.0 { 0 } else { (len / step).ceil().max(1.0) as usize }
}

fn piece_samples(piece: &Piece, sampling: &Sampling) -> usize {
    match piece {
        Piece::Line(a, b) => {
            let len = ((b[0] - a[0]).powi(2) + (b[1] - a[1]).powi(2) + (b[2] - a[2]).powi(2)).sqrt();
            line_intervals(len, sampling.step())
        }
        Piece::Edge(e) => sampling.intervals(e),
        Piece::Dwell(_, n) => *n,
    }
}

fn piece_start(piece: &Piece) -> [f64; 3] {
    match piece {
        Piece::Line(a, _) => *a,
        Piece::Edge(e) => [e.from[0], e.from[1], 0.0],
        Piece::Dwell(p, _) => *p,
    }
}

#[cfg(test)]
mod tests {
    use std::f64::consts::PI;

    use super::*;
    use crate::path::contour::Vertex;
    use crate::path::leads::LeadKind;

    fn contour(v: &[[f64; 3]]) -> Contour {
        Contour::new(v.iter().map(|v| Vertex::new(v[0], v[1], v[2])).collect(), 1000).unwrap()
    }
    fn rect(x: f64, y: f64, w: f64, h: f64) -> Contour {
        contour(&[[x, y, 0.0], [x + w, y, 0.0], [x + w, y + h, 0.0], [x, y + h, 0.0]])
    }
    fn circle(cx: f64, cy: f64, r: f64) -> Contour {
        contour(&[[cx - r, cy, 1.0], [cx + r, cy, 1.0]])
    }
    fn job(cs: Vec<Contour>) -> Vec<JobContour> {
        cs.into_iter().enumerate().map(|(i, contour)| JobContour::numbered(i, contour)).collect()
    }
    fn options() -> JobOptions {
        JobOptions {
            kerf: 0.0,
            lead_in: Lead::NONE,
            lead_out: Lead::NONE,
            pierce_dwell: 0.0,
            sampling: Sampling::new(1.0, 0.01).unwrap(),
            approach_height: 10.0,
            workpiece: Workpiece::horizontal(-50.0),
            dt: 0.01,
            order: None,
            max_points: 100_000,
            max_vertices: 1000,
        }
    }

    #[test]
    fn holes_first_then_their_outer_and_islands_before_their_hole() {
        // Part A (0..100) with holes h1, h2; h2 holds an island part with its own hole.
        let cs = job(vec![
            rect(0.0, 0.0, 100.0, 100.0),
            circle(20.0, 20.0, 5.0),
            rect(40.0, 40.0, 50.0, 50.0),
            rect(50.0, 50.0, 30.0, 30.0),
            circle(65.0, 65.0, 3.0),
            rect(200.0, 0.0, 10.0, 10.0),
        ]);
        let spec = JobSpec::new(&cs, options()).unwrap();
        let kinds: Vec<(usize, ContourKind, usize)> =
            spec.contours().iter().map(|r| (r.input, r.kind, r.depth)).collect();
        let pos = |i: usize| spec.order().iter().position(|&k| k == i).unwrap();
        assert!(pos(1) < pos(0) && pos(2) < pos(0) && pos(3) < pos(2) && pos(4) < pos(3), "{kinds:?}");
        let kind = |i: usize| kinds.iter().find(|k| k.0 == i).unwrap().1;
        assert_eq!(
            [kind(0), kind(1), kind(2), kind(3), kind(4), kind(5)],
            [
                ContourKind::Outer,
                ContourKind::Hole,
                ContourKind::Hole,
                ContourKind::Outer,
                ContourKind::Hole,
                ContourKind::Outer
            ]
        );
        // The nearest-ready rule from the origin: h1 (at 20, 20) first.
        assert_eq!(spec.order()[0], 1);
        let parent: Vec<Option<usize>> = (0..6).map(|i| spec.contours()[pos(i)].parent).collect();
        assert_eq!(parent, [None, Some(0), Some(0), Some(2), Some(3), None]);
    }

    #[test]
    fn nearest_next_is_the_brute_force_choice_ties_included() {
        // Every distance compared, as the order is defined: the nearest ready pierce point
        // from the last end point, the lowest index on a tie. Points on an integer grid (many
        // exact ties) and scattered ones, under random trees of parents.
        use rand::{Rng, SeedableRng};
        let mut rng = rand::rngs::StdRng::seed_from_u64(12);
        for case in 0..200 {
            let n = rng.gen_range(1..60);
            let point = |rng: &mut rand::rngs::StdRng| {
                if case % 2 == 0 {
                    [rng.gen_range(-4..5) as f64 * 2.5, rng.gen_range(-4..5) as f64 * 2.5]
                } else {
                    [rng.gen_range(-100.0..100.0), rng.gen_range(-100.0..100.0)]
                }
            };
            let pierce: Vec<[f64; 2]> = (0..n).map(|_| point(&mut rng)).collect();
            let end: Vec<[f64; 2]> =
                (0..n).map(|i| if rng.gen_bool(0.5) { pierce[i] } else { point(&mut rng) }).collect();
            // A parent has a higher index than its child: a forest.
            let parent: Vec<Option<usize>> = (0..n)
                .map(|i| if i + 1 < n && rng.gen_bool(0.7) { Some(rng.gen_range(i + 1..n)) } else { None })
                .collect();
            let mut done = vec![false; n];
            let mut at = [0.0, 0.0];
            let mut want = Vec::new();
            for _ in 0..n {
                let ready = |i: usize| !done[i] && (0..n).all(|c| parent[c] != Some(i) || done[c]);
                let d = |i: usize| (pierce[i][0] - at[0]).hypot(pierce[i][1] - at[1]);
                let next = (0..n).filter(|&i| ready(i)).min_by(|&a, &b| d(a).total_cmp(&d(b)).then(a.cmp(&b))).unwrap();
                done[next] = true;
                at = end[next];
                want.push(next);
            }
            assert_eq!(nearest_ready(&pierce, &end, &parent), want, "case {case}");
        }
    }

    #[test]
    fn explicit_orders_are_checked() {
        let cs = job(vec![rect(0.0, 0.0, 100.0, 100.0), circle(20.0, 20.0, 5.0), rect(200.0, 0.0, 10.0, 10.0)]);
        let with = |order: Vec<usize>| JobSpec::new(&cs, JobOptions { order: Some(order), ..options() });
        assert_eq!(with(vec![2, 1, 0]).unwrap().order(), [2, 1, 0]);
        let e = with(vec![0, 1, 2]).unwrap_err();
        assert_eq!(e.path, "order[0]");
        assert!(e.message.contains("cut first"), "{e}");
        assert_eq!(with(vec![1, 1, 0]).unwrap_err().path, "order[1]");
        assert_eq!(with(vec![1, 0]).unwrap_err().path, "order");
        assert_eq!(with(vec![1, 0, 7]).unwrap_err().path, "order[2]");
    }

    #[test]
    fn touching_contours_and_thin_webs_are_errors_naming_them() {
        let e =
            JobSpec::new(&job(vec![rect(0.0, 0.0, 10.0, 10.0), rect(10.0, 0.0, 10.0, 10.0)]), options()).unwrap_err();
        assert_eq!(e.path, "contours[1]");
        assert!(e.message.contains("contours[0]"), "{e}");
        // Two parts 0.2 mm apart with a 0.5 mm kerf: their beam paths cross.
        let cs = job(vec![rect(0.0, 0.0, 10.0, 10.0), rect(10.2, 0.0, 10.0, 10.0)]);
        JobSpec::new(&cs, JobOptions { kerf: 0.1, ..options() }).unwrap();
        let e = JobSpec::new(&cs, JobOptions { kerf: 0.5, ..options() }).unwrap_err();
        assert!(e.message.contains("narrower than the kerf"), "{e}");
        // So do a hole's and a part's lying in it.
        let cs = job(vec![rect(0.0, 0.0, 30.0, 30.0), circle(15.0, 15.0, 10.0), circle(15.0, 15.0, 9.8)]);
        let e = JobSpec::new(&cs, JobOptions { kerf: 0.5, ..options() }).unwrap_err();
        assert!(e.message.contains("narrower than the kerf"), "{e}");
        // A hole narrower than the kerf collapses.
        let e = JobSpec::new(
            &job(vec![rect(0.0, 0.0, 10.0, 10.0), circle(5.0, 5.0, 0.2)]),
            JobOptions { kerf: 0.5, ..options() },
        )
        .unwrap_err();
        assert_eq!(e.path, "contours[1]");
        assert!(e.message.contains("leaves nothing"), "{e}");
    }

    #[test]
    fn kerf_offsets_outward_and_inward_exactly() {
        let cs = job(vec![rect(0.0, 0.0, 60.0, 40.0), circle(30.0, 20.0, 8.0)]);
        let spec = JobSpec::new(&cs, JobOptions { kerf: 0.3, ..options() }).unwrap();
        let path = spec.build();
        for m in path.moves.iter().filter(|m| m.kind == MoveKind::Cut) {
            let r = &spec.contours()[m.contour];
            for p in &path.poses[m.start..m.start + m.len] {
                let (x, y) = (p.translation.x, p.translation.y);
                assert_eq!(p.translation.z, -50.0);
                if r.kind == ContourKind::Hole {
                    assert!(((x - 30.0).hypot(y - 20.0) - 7.85).abs() < 1e-9);
                } else {
                    // Outside the rectangle by exactly 0.15: distance to the box.
                    let dx = (-x).max(x - 60.0).max(0.0);
                    let dy = (-y).max(y - 40.0).max(0.0);
                    let d = if dx > 0.0 || dy > 0.0 { dx.hypot(dy) } else { 0.0 };
                    assert!((d - 0.15).abs() < 1e-9, "({x}, {y}): {d}");
                }
            }
        }
        let hole = spec.contours().iter().find(|r| r.kind == ContourKind::Hole).unwrap();
        assert_eq!(hole.offset, -0.15);
        assert!((hole.beam_length - 2.0 * PI * 7.85).abs() < 1e-9);
        assert!((hole.area - PI * 64.0).abs() < 1e-9);
    }

    #[test]
    fn leads_pierce_in_the_scrap_and_too_long_ones_are_errors() {
        let cs = job(vec![rect(0.0, 0.0, 60.0, 40.0), circle(30.0, 20.0, 8.0)]);
        for kind in [LeadKind::Line, LeadKind::Arc] {
            let lead = Lead::new(kind, 3.0).unwrap();
            let o = JobOptions { kerf: 0.2, lead_in: lead, lead_out: lead, pierce_dwell: 0.5, ..options() };
            let spec = JobSpec::new(&cs, o.clone()).unwrap();
            let path = spec.build();
            for r in spec.contours() {
                let inside_hole = (r.pierce[0] - 30.0).hypot(r.pierce[1] - 20.0) < 8.0 - 0.1;
                let outside_rect = r.pierce[0] < -0.1 || r.pierce[0] > 60.1 || r.pierce[1] < -0.1 || r.pierce[1] > 40.1;
                match r.kind {
                    ContourKind::Hole => assert!(inside_hole, "{kind:?} {r:?}"),
                    ContourKind::Outer => assert!(outside_rect, "{kind:?} {r:?}"),
                }
            }
            // The pierce dwell: 50 samples at the pierce point.
            let pierce = path.moves.iter().find(|m| m.kind == MoveKind::Pierce).unwrap();
            assert_eq!(pierce.len, 50);
            // Too long for the hole.
            let long = Lead::new(kind, 30.0).unwrap();
            let e = JobSpec::new(&cs, JobOptions { lead_in: long, ..o }).unwrap_err();
            assert_eq!(e.path, "lead_in.length");
            assert!(e.message.contains("contours[1]") && e.message.contains("fits"), "{e}");
        }
    }

    #[test]
    fn moves_cover_every_point_once_in_order_with_exact_distances() {
        let cs = job(vec![rect(0.0, 0.0, 60.0, 40.0), circle(30.0, 20.0, 8.0), rect(100.0, 0.0, 5.0, 5.0)]);
        let lead = Lead::new(LeadKind::Arc, 2.0).unwrap();
        let spec =
            JobSpec::new(&cs, JobOptions { kerf: 0.2, lead_in: lead, lead_out: lead, pierce_dwell: 0.05, ..options() })
                .unwrap();
        let path = spec.build();
        assert_eq!(path.len(), spec.point_count());
        let mut next = 0;
        for m in &path.moves {
            assert_eq!(m.start, next);
            assert!(m.len > 0);
            next += m.len;
        }
        assert_eq!(next, path.len());
        let kinds: Vec<(MoveKind, usize)> = path.moves.iter().map(|m| (m.kind, m.contour)).collect();
        use MoveKind::*;
        assert_eq!(
            &kinds[..7],
            &[(Approach, 0), (Pierce, 0), (LeadIn, 0), (Cut, 0), (LeadOut, 0), (Retract, 0), (Travel, 1)]
        );
        assert_eq!(kinds.last(), Some(&(Retract, 2)));
        // Distances: the cut of contour k is its beam length, arcs included.
        for m in path.moves.iter().filter(|m| m.kind == Cut) {
            let d = path.distance[m.start + m.len - 1] - path.distance[m.start - 1];
            assert!((d - spec.contours()[m.contour].beam_length).abs() < 1e-9);
        }
        // Consecutive samples no farther apart than the step; time i·dt.
        for w in path.poses.windows(2) {
            assert!((w[1].translation - w[0].translation).norm() <= 1.0 + 1e-12);
        }
        assert_eq!(path.time[7], 7.0 * 0.01);
        assert_eq!(path.beams.len(), path.len());
    }

    #[test]
    fn a_tilted_sheet_keeps_every_point_on_its_plane_and_the_beam_along_its_normal() {
        let rotation = nalgebra::Rotation3::from_euler_angles(0.3, -0.5, 1.1).into_inner();
        let pose = Pose::new(rotation, Vector3::new(300.0, -20.0, 150.0));
        let cs = job(vec![rect(0.0, 0.0, 60.0, 40.0), circle(30.0, 20.0, 8.0)]);
        let spec = JobSpec::new(&cs, JobOptions { workpiece: Workpiece::new(pose).unwrap(), ..options() }).unwrap();
        let path = spec.build();
        let normal = rotation.column(2).into_owned();
        for m in &path.moves {
            for p in &path.poses[m.start..m.start + m.len] {
                let height = (p.translation - pose.translation).dot(&normal);
                let on_sheet = matches!(m.kind, MoveKind::Cut | MoveKind::LeadIn | MoveKind::LeadOut);
                if on_sheet {
                    assert!(height.abs() < 1e-9, "{height}");
                } else {
                    assert!((-1e-9..=10.0 + 1e-9).contains(&height));
                }
                assert!((p.rotation.column(2) + normal).norm() < 1e-15, "the beam along −z of the sheet");
            }
        }
        assert!(Workpiece::new(Pose::from_translation(Vector3::new(2e6, 0.0, 0.0))).is_err());
    }

    #[test]
    fn the_default_start_is_the_middle_of_the_longest_edge() {
        let cs = job(vec![rect(0.0, 0.0, 60.0, 40.0)]);
        let spec = JobSpec::new(&cs, options()).unwrap();
        assert_eq!(spec.contours()[0].start, [30.0, 0.0]);
        let mut given = cs.clone();
        given[0].start = Some(2);
        let spec = JobSpec::new(&given, options()).unwrap();
        assert_eq!(spec.contours()[0].start, [60.0, 40.0]);
        given[0].start = Some(4);
        assert_eq!(JobSpec::new(&given, options()).unwrap_err().path, "contours[0].start");
    }

    #[test]
    fn request_contours_name_their_fields() {
        let sq = [[0.0, 0.0, 0.0], [10.0, 0.0, 0.0], [10.0, 10.0, 0.0], [0.0, 10.0, 0.0]];
        assert_eq!(JobContour::from_request(2, &sq, Some(1), 100).unwrap().source, "contours[2]");
        assert_eq!(JobContour::from_request(2, &sq, Some(4), 100).unwrap_err().path, "contours[2].start");
        let mut bad = sq;
        bad[3][1] = f64::NAN;
        assert_eq!(JobContour::from_request(0, &bad, None, 100).unwrap_err().path, "contours[0].vertices[3]");
        let bow = [[0.0, 0.0, 0.0], [10.0, 10.0, 0.0], [10.0, 0.0, 0.0], [0.0, 10.0, 0.0]];
        let e = JobContour::from_request(1, &bow, None, 100).unwrap_err();
        assert_eq!(e.path, "contours[1].vertices");
        assert!(e.message.contains("edge 0 meets edge 2"), "{e}");
    }

    #[test]
    fn too_many_points_is_an_error_naming_the_step() {
        let cs = job(vec![rect(0.0, 0.0, 600.0, 400.0)]);
        let o = JobOptions { sampling: Sampling::new(0.01, 0.01).unwrap(), max_points: 20_000, ..options() };
        assert_eq!(JobSpec::new(&cs, o).unwrap_err().path, "step");
    }
}
