//! Closed contours of straight edges and true circular arcs, in mm, in the sheet's xy plane.
//!
//! A contour is a closed list of vertices `[x, y, bulge]`: the edge from vertex i to vertex i+1
//! (the last one closes the contour back to vertex 0) is straight when the bulge is 0 and a
//! circular arc otherwise, with bulge = tan(θ/4) for the arc's signed included angle θ
//! (positive counter-clockwise) — the DXF convention. A circle is two half circles, bulge 1 each.
//!
//! - [`Vertex`], [`Edge`], [`Arc`]: the geometry of one edge (centre, radius, point and tangent
//!   at a fraction of its length, the area between chord and arc);
//! - [`Contour`]: a validated contour (constructing one is its validation): finite, no edge
//!   shorter than [`MIN_EDGE_LENGTH`], |bulge| ≤ [`MAX_BULGE`], a non-zero area, and no two edges
//!   that cross or touch except neighbours at their shared vertex (arcs included). Its area and
//!   length are exact for arcs;
//! - [`ContourError`]: where a contour is wrong (a vertex, a pair of edges, or the whole);
//! - [`first_contact`]: the first pair of contours of a set that cross or touch.
//!
//! Intersections are found with `cavalier_contours`, the same library that offsets the contours
//! for the kerf (`super::offset`), so "valid" here means valid for the offset too.

use cavalier_contours::core::math::Vector2;
use cavalier_contours::polyline::{
    PlineIntersect, PlineSource, PlineSourceMut, PlineVertex, Polyline, seg_fast_approx_bounding_box,
};
use cavalier_contours::static_aabb2d_index::{Control, ControlFlow, StaticAABB2DIndex};

use super::polygon::MAX_COORDINATE;

/// The largest |bulge| accepted: an arc of 4·atan(100) ≈ 357.7°. Longer arcs are ill conditioned
/// (a tiny chord carries a whole circle); a drawing's arcs are split at 180° on import.
pub const MAX_BULGE: f64 = 100.0;

/// Edges shorter than this (mm, 0.1 µm) are rejected as zero-length: far below any laser's
/// resolution, and the intersection tests compare positions to 1e-5 mm.
pub const MIN_EDGE_LENGTH: f64 = 1e-4;

/// Bulges of smaller magnitude are straight edges: `cavalier_contours` treats them so (its
/// fuzzy zero), and the sampler must follow the same geometry as the offset. The arc's chord
/// deviation is below 5e-9 of its length.
pub const STRAIGHT_BULGE: f64 = 1e-8;

/// Positions closer than this (mm) are the same point for the intersection tests.
pub const POSITION_EPSILON: f64 = 1e-5;

/// One vertex of a contour: its position in mm and the bulge of the edge that leaves it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Vertex {
    /// x, mm.
    pub x: f64,
    /// y, mm.
    pub y: f64,
    /// tan(θ/4) of the edge to the next vertex; 0 for a straight edge, > 0 counter-clockwise.
    pub bulge: f64,
}

impl Vertex {
    /// A vertex at (x, y) whose outgoing edge has `bulge`.
    pub const fn new(x: f64, y: f64, bulge: f64) -> Self {
        Self { x, y, bulge }
    }

    /// The position.
    pub fn point(&self) -> [f64; 2] {
        [self.x, self.y]
    }
}

/// One edge: a straight segment or a circular arc from `from` to `to`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Edge {
    /// Start point, mm.
    pub from: [f64; 2],
    /// End point, mm.
    pub to: [f64; 2],
    /// tan(θ/4) of the included angle; 0 straight.
    pub bulge: f64,
}

/// The circle an arc edge lies on, and the part of it the edge covers.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Arc {
    /// Centre, mm.
    pub centre: [f64; 2],
    /// Radius, mm.
    pub radius: f64,
    /// Angle of the start point seen from the centre, rad.
    pub start_angle: f64,
    /// Signed included angle θ = 4·atan(bulge), rad (> 0 counter-clockwise).
    pub sweep: f64,
}

impl Edge {
    /// An edge; `bulge` as in [`Vertex::bulge`].
    pub const fn new(from: [f64; 2], to: [f64; 2], bulge: f64) -> Self {
        Self { from, to, bulge }
    }

    /// The chord length |to − from|, mm.
    pub fn chord(&self) -> f64 {
        (self.to[0] - self.from[0]).hypot(self.to[1] - self.from[1])
    }

    /// The arc's circle, or `None` for a straight edge.
    pub fn arc(&self) -> Option<Arc> {
        if self.bulge == 0.0 {
            return None;
        }
        let b = self.bulge;
        let (dx, dy) = (self.to[0] - self.from[0], self.to[1] - self.from[1]);
        let chord = dx.hypot(dy);
        let radius = chord * (1.0 + b * b) / (4.0 * b.abs());
        // The centre lies on the chord's perpendicular bisector, chord·(1 − b²)/(4b) to the left
        // of from→to (for b > 0 the arc turns left around it).
        let k = (1.0 - b * b) / (4.0 * b);
        let centre = [0.5 * (self.from[0] + self.to[0]) - k * dy, 0.5 * (self.from[1] + self.to[1]) + k * dx];
        let start_angle = (self.from[1] - centre[1]).atan2(self.from[0] - centre[0]);
        Some(Arc { centre, radius, start_angle, sweep: 4.0 * b.atan() })
    }

    /// The edge's length, mm: the chord, or r·|θ| for an arc.
    pub fn length(&self) -> f64 {
        if self.bulge == 0.0 {
            return self.chord();
        }
        // r·|θ| as `arc` computes them, without the start angle.
        let b = self.bulge;
        let radius = self.chord() * (1.0 + b * b) / (4.0 * b.abs());
        radius * (4.0 * b.atan()).abs()
    }

    /// The point at `t` ∈ [0, 1] of the edge's length; exactly `to` at t = 1 and `from` at 0.
    pub fn point_at(&self, t: f64) -> [f64; 2] {
        if t <= 0.0 {
            return self.from;
        }
        if t >= 1.0 {
            return self.to;
        }
        match self.arc() {
            None => [self.from[0] + (self.to[0] - self.from[0]) * t, self.from[1] + (self.to[1] - self.from[1]) * t],
            Some(a) => {
                let (s, c) = (a.start_angle + a.sweep * t).sin_cos();
                [a.centre[0] + a.radius * c, a.centre[1] + a.radius * s]
            }
        }
    }

    /// The unit direction of travel at `t` ∈ [0, 1].
    pub fn tangent_at(&self, t: f64) -> [f64; 2] {
        match self.arc() {
            None => {
                let l = self.chord();
                [(self.to[0] - self.from[0]) / l, (self.to[1] - self.from[1]) / l]
            }
            Some(a) => {
                let (s, c) = (a.start_angle + a.sweep * t).sin_cos();
                let sign = a.sweep.signum();
                [-s * sign, c * sign]
            }
        }
    }

    /// The signed area between the chord and the arc, mm²: what the arc adds to a contour's
    /// shoelace area (r²/2·(θ − sin θ), with θ's sign). 0 for a straight edge.
    pub fn segment_area(&self) -> f64 {
        match self.arc() {
            None => 0.0,
            Some(a) => 0.5 * a.radius * a.radius * (a.sweep - a.sweep.sin()),
        }
    }

    /// The same edge travelled the other way.
    pub fn reversed(&self) -> Edge {
        Edge { from: self.to, to: self.from, bulge: -self.bulge }
    }

    /// The two halves of the edge, split at half its length.
    pub fn halves(&self) -> (Edge, Edge) {
        let mid = self.point_at(0.5);
        let b = half_bulge(self.bulge);
        (Edge::new(self.from, mid, b), Edge::new(mid, self.to, b))
    }

    /// The edge split at `t` ∈ (0, 1) of its length: an arc into two arcs of the same circle
    /// (bulges tan(θt/4) and tan(θ(1−t)/4)).
    pub fn split_at(&self, t: f64) -> (Edge, Edge) {
        let p = self.point_at(t);
        let theta = 4.0 * self.bulge.atan();
        let (b1, b2) =
            if self.bulge == 0.0 { (0.0, 0.0) } else { ((theta * t / 4.0).tan(), (theta * (1.0 - t) / 4.0).tan()) };
        (Edge::new(self.from, p, b1), Edge::new(p, self.to, b2))
    }

    /// The point of the edge closest to `p`: its fraction t of the length, the point, the
    /// distance.
    pub fn closest(&self, p: [f64; 2]) -> (f64, [f64; 2], f64) {
        let dist = |q: [f64; 2]| (q[0] - p[0]).hypot(q[1] - p[1]);
        let ends = || {
            let (da, db) = (dist(self.from), dist(self.to));
            if da <= db { (0.0, self.from, da) } else { (1.0, self.to, db) }
        };
        match self.arc() {
            None => {
                let (dx, dy) = (self.to[0] - self.from[0], self.to[1] - self.from[1]);
                let t =
                    (((p[0] - self.from[0]) * dx + (p[1] - self.from[1]) * dy) / (dx * dx + dy * dy)).clamp(0.0, 1.0);
                let q = self.point_at(t);
                (t, q, dist(q))
            }
            Some(a) => {
                let phi = (p[1] - a.centre[1]).atan2(p[0] - a.centre[0]);
                // The angle from the start, in the arc's direction, in [0, 2π).
                let along = ((phi - a.start_angle) * a.sweep.signum()).rem_euclid(std::f64::consts::TAU);
                if along <= a.sweep.abs() {
                    let t = along / a.sweep.abs();
                    let q = self.point_at(t);
                    let d = dist(q);
                    let e = ends();
                    if d <= e.2 { (t, q, d) } else { e }
                } else {
                    ends()
                }
            }
        }
    }
}

/// The bulge of half an arc: tan(θ/8) from tan(θ/4), by the half-angle formula.
pub fn half_bulge(bulge: f64) -> f64 {
    bulge / (1.0 + (1.0 + bulge * bulge).sqrt())
}

/// Where a contour is wrong, for the caller to name in its own terms (a request path, a
/// drawing's entity).
#[derive(Clone, Debug, PartialEq)]
pub enum ContourError {
    /// Vertex `index` (or the edge leaving it) is wrong.
    Vertex {
        /// The vertex index.
        index: usize,
        /// What is wrong.
        message: String,
    },
    /// Edges `first` and `second` (each named by its start vertex) cross or touch at `at`.
    Edges {
        /// The first edge's start vertex.
        first: usize,
        /// The second edge's start vertex.
        second: usize,
        /// Where they meet, mm.
        at: [f64; 2],
    },
    /// The contour as a whole is wrong (too few vertices, zero area).
    Whole(String),
}

impl std::fmt::Display for ContourError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            ContourError::Vertex { index, message } => write!(f, "vertex {index}: {message}"),
            ContourError::Edges { first, second, at } => write!(
                f,
                "the contour intersects itself: edge {first} meets edge {second} at ({:.4}, {:.4}) mm",
                at[0], at[1]
            ),
            ContourError::Whole(m) => f.write_str(m),
        }
    }
}

/// A validated closed contour. Construct with [`Contour::new`].
#[derive(Clone, Debug, PartialEq)]
pub struct Contour {
    vertices: Vec<Vertex>,
    signed_area: f64,
    length: f64,
    lo: [f64; 2],
    hi: [f64; 2],
}

impl Contour {
    /// Validates `vertices` (at most `max_vertices`); bulges below [`STRAIGHT_BULGE`] become 0.
    pub fn new(mut vertices: Vec<Vertex>, max_vertices: usize) -> Result<Self, ContourError> {
        let n = vertices.len();
        if n < 2 {
            return Err(ContourError::Whole(format!("a contour needs at least 2 vertices, got {n}")));
        }
        if n > max_vertices {
            return Err(ContourError::Whole(format!("at most {max_vertices} vertices are accepted, got {n}")));
        }
        for (index, v) in vertices.iter_mut().enumerate() {
            let bad = |message: String| Err(ContourError::Vertex { index, message });
            if !(v.x.is_finite() && v.y.is_finite() && v.bulge.is_finite()) {
                return bad("every number must be finite".into());
            }
            if v.x.abs() > MAX_COORDINATE || v.y.abs() > MAX_COORDINATE {
                return bad(format!("|coordinate| must be at most {MAX_COORDINATE} mm"));
            }
            if v.bulge.abs() > MAX_BULGE {
                return bad(format!(
                    "|bulge| must be at most {MAX_BULGE} (an arc of at most 357.7°), got {}: split the arc in two",
                    v.bulge
                ));
            }
            if v.bulge.abs() < STRAIGHT_BULGE {
                v.bulge = 0.0;
            }
        }
        let mut contour = Self { vertices, signed_area: 0.0, length: 0.0, lo: [0.0; 2], hi: [0.0; 2] };
        for (i, e) in contour.edges().enumerate() {
            if e.chord() < MIN_EDGE_LENGTH {
                let message = if i + 1 == n {
                    "the last vertex repeats the first: the contour closes itself, leave the closing vertex out"
                        .to_string()
                } else {
                    format!("zero-length edge: vertex {} repeats vertex {i} (closer than {MIN_EDGE_LENGTH} mm)", i + 1)
                };
                return Err(ContourError::Vertex { index: (i + 1) % n, message });
            }
        }
        let shoelace: f64 = contour.edges().map(|e| 0.5 * (e.from[0] * e.to[1] - e.to[0] * e.from[1])).sum();
        contour.signed_area = shoelace + contour.edges().map(|e| e.segment_area()).sum::<f64>();
        contour.length = contour.edges().map(|e| e.length()).sum();
        let ext = contour.extents().ok_or_else(|| ContourError::Whole("the contour is empty".into()))?;
        contour.lo = [ext.min_x, ext.min_y];
        contour.hi = [ext.max_x, ext.max_y];
        let diag2 = (ext.max_x - ext.min_x).powi(2) + (ext.max_y - ext.min_y).powi(2);
        let zero_area = contour.signed_area.abs() <= 1e-9 * diag2;
        // A flat contour of straight edges lies over itself: say "zero area", not where.
        if zero_area && contour.vertices.iter().all(|v| v.bulge == 0.0) && collinear(&contour.vertices) {
            return Err(ContourError::Whole("the contour has zero area (all vertices on a line)".into()));
        }
        if let Some(e) = first_self_intersection(&contour) {
            return Err(e);
        }
        if zero_area {
            return Err(ContourError::Whole("the contour has zero area".into()));
        }
        Ok(contour)
    }

    /// The vertices in the order given (the closing edge implied).
    pub fn vertices(&self) -> &[Vertex] {
        &self.vertices
    }

    /// Number of edges (= vertices).
    pub fn edge_count(&self) -> usize {
        self.vertices.len()
    }

    /// Edge i, from vertex i to vertex i+1 (mod n).
    pub fn edge(&self, i: usize) -> Edge {
        let n = self.vertices.len();
        let (a, b) = (self.vertices[i], self.vertices[(i + 1) % n]);
        Edge::new(a.point(), b.point(), a.bulge)
    }

    /// The edges in order.
    pub fn edges(&self) -> impl Iterator<Item = Edge> + '_ {
        (0..self.vertices.len()).map(|i| self.edge(i))
    }

    /// Signed area, mm², exact for arcs: positive counter-clockwise.
    pub fn signed_area(&self) -> f64 {
        self.signed_area
    }

    /// Enclosed area, mm².
    pub fn area(&self) -> f64 {
        self.signed_area.abs()
    }

    /// Whether the contour runs counter-clockwise (its interior on the left).
    pub fn is_ccw(&self) -> bool {
        self.signed_area > 0.0
    }

    /// Perimeter, mm, exact for arcs.
    pub fn length(&self) -> f64 {
        self.length
    }

    /// The axis-aligned bounding box (arcs included): lower-left and upper-right corners, mm.
    pub fn bounds(&self) -> ([f64; 2], [f64; 2]) {
        (self.lo, self.hi)
    }

    /// The same contour travelled the other way, starting at the same vertex.
    pub fn reversed(&self) -> Contour {
        let n = self.vertices.len();
        let vertices = (0..n)
            .map(|k| {
                let v = self.vertices[(n - k) % n];
                // The edge now leaving v is the old edge arriving at it, reversed.
                let arriving = self.vertices[(2 * n - k - 1) % n].bulge;
                Vertex::new(v.x, v.y, -arriving)
            })
            .collect();
        Contour { vertices, signed_area: -self.signed_area, ..self.clone() }
    }

    /// The same contour starting at vertex `start`.
    pub fn rotated(&self, start: usize) -> Contour {
        let mut vertices = self.vertices.clone();
        vertices.rotate_left(start % self.vertices.len());
        Contour { vertices, ..self.clone() }
    }

    /// The same contour with edge `i` split at half its length (a new vertex i+1 there).
    pub fn with_edge_split(&self, i: usize) -> Contour {
        let (a, b) = self.edge(i).halves();
        let mut vertices = self.vertices.clone();
        vertices[i].bulge = a.bulge;
        vertices.insert(i + 1, Vertex::new(b.from[0], b.from[1], b.bulge));
        Contour { vertices, ..self.clone() }
    }

    /// The same contour with edge `i` split at `t` ∈ (0, 1) of its length (a new vertex i+1).
    pub fn with_edge_split_at(&self, i: usize, t: f64) -> Contour {
        let (a, b) = self.edge(i).split_at(t);
        let mut vertices = self.vertices.clone();
        vertices[i].bulge = a.bulge;
        vertices.insert(i + 1, Vertex::new(b.from[0], b.from[1], b.bulge));
        Contour { vertices, ..self.clone() }
    }

    /// The circle the contour runs around — centre and radius — when every edge is an arc of
    /// it (centres and radii within 1e-9 of the radius) turning the same way: a contour that
    /// is valid (does not overlap itself) then goes round it exactly once.
    pub fn as_circle(&self) -> Option<([f64; 2], f64)> {
        let first = self.edge(0).arc()?;
        let tol = 1e-9 * first.radius;
        for e in self.edges().skip(1) {
            let a = e.arc()?;
            if a.sweep.signum() != first.sweep.signum()
                || (a.radius - first.radius).abs() > tol
                || (a.centre[0] - first.centre[0]).hypot(a.centre[1] - first.centre[1]) > tol
            {
                return None;
            }
        }
        Some((first.centre, first.radius))
    }

    /// The contour scaled by `factor` > 0 about `centre`, bulges kept: a similarity, so still
    /// valid, without validating it again — or `None` when an edge would come within ten times
    /// [`MIN_EDGE_LENGTH`] or a coordinate beyond [`MAX_COORDINATE`], which [`Contour::new`]
    /// is left to judge.
    pub(crate) fn scaled_about(&self, centre: [f64; 2], factor: f64) -> Option<Contour> {
        if !(factor > 0.0 && factor.is_finite()) {
            return None;
        }
        let at = |p: [f64; 2]| [centre[0] + (p[0] - centre[0]) * factor, centre[1] + (p[1] - centre[1]) * factor];
        let vertices: Vec<Vertex> = self
            .vertices
            .iter()
            .map(|v| {
                let [x, y] = at(v.point());
                Vertex::new(x, y, v.bulge)
            })
            .collect();
        let n = vertices.len();
        let short = (0..n).any(|i| {
            let (a, b) = (vertices[i], vertices[(i + 1) % n]);
            (b.x - a.x).hypot(b.y - a.y) < 10.0 * MIN_EDGE_LENGTH
        });
        if short || vertices.iter().any(|v| v.x.abs() > MAX_COORDINATE || v.y.abs() > MAX_COORDINATE) {
            return None;
        }
        Some(Contour {
            vertices,
            signed_area: self.signed_area * factor * factor,
            length: self.length * factor,
            lo: at(self.lo),
            hi: at(self.hi),
        })
    }

    /// Winding number of the contour around `p` (±1 inside, 0 outside; undefined on the contour).
    pub fn winding_number(&self, p: [f64; 2]) -> i32 {
        PlineSource::winding_number(self, Vector2::new(p[0], p[1]))
    }

    /// The contour as a closed `cavalier_contours` polyline.
    pub fn to_pline(&self) -> Polyline<f64> {
        let mut p = Polyline::new_closed();
        for v in &self.vertices {
            p.add(v.x, v.y, v.bulge);
        }
        p
    }

    /// A contour from a closed polyline the offset produced, its corner arcs shorter than an
    /// edge may be made single vertices ([`merge_short_edges`]), then validated like any other.
    pub fn from_pline(p: &Polyline<f64>, max_vertices: usize) -> Result<Contour, ContourError> {
        let vertices: Vec<Vertex> = p.iter_vertexes().map(|v| Vertex::new(v.x, v.y, v.bulge)).collect();
        Contour::new(merge_short_edges(&vertices), max_vertices)
    }
}

/// An offset's vertices with every edge shorter than [`MIN_EDGE_LENGTH`] (which a contour may
/// not have) made one vertex at the edge's midpoint, which takes the next edge's bulge.
///
/// The offset library rounds every convex corner with an arc of radius d, the offset distance,
/// whose chord is 2d·sin(θ/2) for a turn θ: a corner of a finely tessellated curve (0.03° at a
/// kerf of 0.3 mm) or a right angle at a kerf below 0.14 µm gives a chord below 0.1 µm. Such an
/// arc's midpoint lies on the exact offset, and the edges on either side move by at most half
/// the chord (0.05 µm) at their ends. Two short edges in a row are left as they are (the
/// second then fails the contour's validation): that is a curve tighter than the offset.
fn merge_short_edges(v: &[Vertex]) -> Vec<Vertex> {
    let n = v.len();
    let edge = |i: usize| Edge::new(v[i].point(), v[(i + 1) % n].point(), v[i].bulge);
    let short = |i: usize| edge(i).chord() < MIN_EDGE_LENGTH;
    if n < 3 || !(0..n).any(short) {
        return v.to_vec();
    }
    let merged = |i: usize, bulge: f64| {
        let [x, y] = edge(i).point_at(0.5);
        Vertex::new(x, y, bulge)
    };
    // A short closing edge (last → first) becomes one vertex in the first vertex's place, so
    // that the contour starts where it did, to within half the chord.
    let closing = short(n - 1);
    let taken = if closing { n - 1 } else { n };
    let mut out = Vec::with_capacity(n);
    let mut i = 0;
    while i < taken {
        if closing && i == 0 {
            out.push(merged(n - 1, v[0].bulge));
            i += 1;
        } else if i + 1 < taken && short(i) {
            out.push(merged(i, v[i + 1].bulge));
            i += 2;
        } else {
            out.push(v[i]);
            i += 1;
        }
    }
    out
}

/// A contour is a closed `cavalier_contours` polyline as it stands, so the library's queries
/// (intersections, winding numbers, offsets) read its vertices without a copy.
impl PlineSource for Contour {
    type Num = f64;
    type OutputPolyline = Polyline<f64>;

    fn get_userdata_count(&self) -> usize {
        0
    }

    fn get_userdata_values(&self) -> impl Iterator<Item = u64> + '_ {
        std::iter::empty()
    }

    fn vertex_count(&self) -> usize {
        self.vertices.len()
    }

    fn is_closed(&self) -> bool {
        true
    }

    fn get(&self, index: usize) -> Option<PlineVertex<f64>> {
        self.vertices.get(index).map(|v| PlineVertex::new(v.x, v.y, v.bulge))
    }

    fn at(&self, index: usize) -> PlineVertex<f64> {
        let v = self.vertices[index];
        PlineVertex::new(v.x, v.y, v.bulge)
    }
}

/// Whether every vertex lies within 1e-9 of the scale of the line through the first vertex
/// and the vertex farthest from it.
fn collinear(v: &[Vertex]) -> bool {
    let a = v[0];
    let d2 = |p: &Vertex| (p.x - a.x).powi(2) + (p.y - a.y).powi(2);
    let b = v.iter().max_by(|p, q| d2(p).total_cmp(&d2(q))).copied().unwrap_or(a);
    let len = d2(&b).sqrt();
    len == 0.0 || v.iter().all(|p| ((b.x - a.x) * (p.y - a.y) - (b.y - a.y) * (p.x - a.x)).abs() / len <= 1e-9 * len)
}

/// The first self-intersection of a closed polyline, as edge indices and a point.
fn first_self_intersection(pline: &Contour) -> Option<ContourError> {
    use cavalier_contours::core::Control;
    let options = cavalier_contours::polyline::PlineSelfIntersectOptions {
        pos_equal_eps: POSITION_EPSILON,
        ..Default::default()
    };
    let n = pline.vertices.len();
    // Whether edges i and j (edge i runs from vertex i) share a vertex.
    let adjacent = |i: usize, j: usize| (i + 1) % n == j || (j + 1) % n == i;
    let mut found = None;
    pline.visit_self_intersects_opt(
        &mut |i: PlineIntersect<f64>| {
            let (first, second, p) = match i {
                PlineIntersect::Basic(b) => (b.start_index1, b.start_index2, b.point),
                PlineIntersect::Overlapping(o) => {
                    // Two adjacent edges nearly in line (0.02° between the 0.1 mm edges of a
                    // tessellated arc) are overlapping lines to the library, which then reports
                    // the second edge as the overlap although it runs on beyond the vertex they
                    // share: an overlap both edges do not reach (within the position tolerance)
                    // is no contact. An edge folding back along the one before stays one.
                    let (a, b) = (o.start_index1, o.start_index2);
                    if adjacent(a, b) {
                        let on_both = |p: cavalier_contours::core::math::Vector2<f64>| {
                            [a, b].iter().all(|&e| pline.edge(e).closest([p.x, p.y]).2 <= POSITION_EPSILON)
                        };
                        if !(on_both(o.point1) && on_both(o.point2)) {
                            return Control::Continue;
                        }
                    }
                    (o.start_index1, o.start_index2, o.point1)
                }
            };
            found = Some(ContourError::Edges { first: first.min(second), second: first.max(second), at: [p.x, p.y] });
            Control::Break(())
        },
        &options,
    );
    found
}

/// Whether two boxes overlap or touch, grown by `margin`.
pub(crate) fn boxes_meet(a: ([f64; 2], [f64; 2]), b: ([f64; 2], [f64; 2]), margin: f64) -> bool {
    a.0[0] <= b.1[0] + margin && b.0[0] <= a.1[0] + margin && a.0[1] <= b.1[1] + margin && b.0[1] <= a.1[1] + margin
}

/// Whether any segment of `other` may meet a segment of the polyline indexed by `index`: the
/// test `find_intersects` makes before it intersects two segments (each segment of the second
/// polyline's approximate box, grown by the position tolerance, against the first's index),
/// so that a pair this rules out is one the library would find no intersection for.
pub(crate) fn segments_may_meet(index: &StaticAABB2DIndex<f64>, other: &impl PlineSource<Num = f64>) -> bool {
    let e = POSITION_EPSILON;
    let Some(b) = index.bounds() else { return false };
    let mut stack = Vec::new();
    other.iter_segments().any(|(v1, v2)| {
        let q = seg_fast_approx_bounding_box(v1, v2);
        let (x0, y0, x1, y1) = (q.min_x - e, q.min_y - e, q.max_x + e, q.max_y + e);
        if b.min_x > x1 || x0 > b.max_x || b.min_y > y1 || y0 > b.max_y {
            return false;
        }
        let mut hit = |_: usize| Control::Break(());
        index.visit_query_with_stack(x0, y0, x1, y1, &mut hit, &mut stack).should_break()
    })
}

/// The first pair of contours (i < j) that cross or touch, and a point where they do. Boxes
/// are swept along x so that far-apart contours cost nothing.
pub fn first_contact(contours: &[&Contour]) -> Option<(usize, usize, [f64; 2])> {
    let mut order: Vec<usize> = (0..contours.len()).collect();
    order.sort_by(|&a, &b| contours[a].lo[0].total_cmp(&contours[b].lo[0]));
    // Each contour's segment index is built once, not once per pair it is tested in.
    let indexes: Vec<StaticAABB2DIndex<f64>> = contours.iter().map(|c| c.create_approx_aabb_index()).collect();
    let mut best: Option<(usize, usize, [f64; 2])> = None;
    for (k, &a) in order.iter().enumerate() {
        for &b in &order[k + 1..] {
            if contours[b].lo[0] > contours[a].hi[0] + POSITION_EPSILON {
                break;
            }
            if !boxes_meet(contours[a].bounds(), contours[b].bounds(), POSITION_EPSILON) {
                continue;
            }
            if !segments_may_meet(&indexes[a], contours[b]) {
                continue;
            }
            let options = cavalier_contours::polyline::FindIntersectsOptions {
                pline1_aabb_index: Some(&indexes[a]),
                pos_equal_eps: POSITION_EPSILON,
            };
            let found = contours[a].find_intersects_opt(contours[b], &options);
            let point = found
                .basic_intersects
                .first()
                .map(|i| i.point)
                .or_else(|| found.overlapping_intersects.first().map(|o| o.point1));
            if let Some(p) = point {
                let pair = (a.min(b), a.max(b), [p.x, p.y]);
                // Report the lowest pair, so the error does not depend on the sweep order.
                if best.is_none_or(|q| (pair.0, pair.1) < (q.0, q.1)) {
                    best = Some(pair);
                }
            }
        }
    }
    best
}

#[cfg(test)]
mod tests {
    use std::f64::consts::PI;

    use super::*;

    fn c(v: &[[f64; 3]]) -> Result<Contour, ContourError> {
        Contour::new(v.iter().map(|v| Vertex::new(v[0], v[1], v[2])).collect(), 1000)
    }

    #[test]
    fn the_segment_pretest_never_rules_out_a_pair_the_library_finds_meeting() {
        // Squares, circles and slotted shapes shifted over each other in small steps: wherever
        // `find_intersects` (its own index) finds a point, `segments_may_meet` says they may.
        let shapes = [
            c(&[[0.0, 0.0, 0.0], [4.0, 0.0, 0.0], [4.0, 4.0, 0.0], [0.0, 4.0, 0.0]]).unwrap(),
            c(&[[0.0, 2.0, 1.0], [4.0, 2.0, 1.0]]).unwrap(),
            c(&[[0.0, 0.0, 0.0], [3.0, 0.0, 0.4], [3.0, 3.0, 0.0], [0.0, 3.0, -0.3]]).unwrap(),
        ];
        let shifted = |k: &Contour, dx: f64, dy: f64| {
            Contour::new(k.vertices().iter().map(|v| Vertex::new(v.x + dx, v.y + dy, v.bulge)).collect(), 100).unwrap()
        };
        let options = cavalier_contours::polyline::FindIntersectsOptions {
            pos_equal_eps: POSITION_EPSILON,
            ..Default::default()
        };
        let (mut meeting, mut apart) = (0, 0);
        for a in &shapes {
            let index = a.create_approx_aabb_index();
            for b in &shapes {
                for i in -22..=22 {
                    for j in -22..=22 {
                        let b = shifted(b, i as f64 * 0.25, j as f64 * 0.25 + 1e-6 * i as f64);
                        let found = a.to_pline().find_intersects_opt(&b.to_pline(), &options);
                        let meets = !found.basic_intersects.is_empty() || !found.overlapping_intersects.is_empty();
                        let may = segments_may_meet(&index, &b);
                        assert!(may || !meets, "{:?} / {:?}", a.vertices(), b.vertices());
                        if meets {
                            meeting += 1;
                        } else if !may {
                            apart += 1;
                        }
                    }
                }
            }
        }
        // Both kinds occur: the pretest rules pairs out, and not every pair.
        assert!(meeting > 1000 && apart > 1000, "{meeting} meeting, {apart} ruled out");
    }

    #[test]
    fn a_circle_is_two_half_circles_with_exact_area_and_length() {
        let r = 7.5;
        let k = c(&[[10.0 - r, 3.0, 1.0], [10.0 + r, 3.0, 1.0]]).unwrap();
        assert!((k.area() - PI * r * r).abs() < 1e-12 * r * r);
        assert!((k.length() - 2.0 * PI * r).abs() < 1e-12 * r);
        assert!(k.is_ccw());
        let a = k.edge(0).arc().unwrap();
        assert!((a.centre[0] - 10.0).abs() < 1e-15 && (a.centre[1] - 3.0).abs() < 1e-15);
        assert_eq!(a.radius, r);
        let (lo, hi) = k.bounds();
        assert!((lo[1] - (3.0 - r)).abs() < 1e-9 && (hi[1] - (3.0 + r)).abs() < 1e-9, "{lo:?} {hi:?}");
        let cw = k.reversed();
        assert!(!cw.is_ccw());
        assert!((cw.area() - k.area()).abs() < 1e-12);
    }

    #[test]
    fn arc_geometry_against_the_circle_through_three_points() {
        // A quarter arc from (1, 0) to (0, 1) around the origin, counter-clockwise.
        let e = Edge::new([1.0, 0.0], [0.0, 1.0], (PI / 8.0).tan());
        let a = e.arc().unwrap();
        assert!(a.centre[0].abs() < 1e-15 && a.centre[1].abs() < 1e-15, "{a:?}");
        assert!((a.radius - 1.0).abs() < 1e-15);
        assert!((e.length() - PI / 2.0).abs() < 1e-15);
        let m = e.point_at(0.5);
        assert!((m[0] - 0.5f64.sqrt()).abs() < 1e-15 && (m[1] - 0.5f64.sqrt()).abs() < 1e-15);
        let t = e.tangent_at(0.0);
        assert!(t[0].abs() < 1e-15 && (t[1] - 1.0).abs() < 1e-15);
        // Segment area of a quarter circle: π/4 − 1/2.
        assert!((e.segment_area() - (PI / 4.0 - 0.5)).abs() < 1e-15);
        // Halves: two eighth arcs meeting at the midpoint, each π/4 long.
        let (h1, h2) = e.halves();
        assert!((h1.length() - PI / 4.0).abs() < 1e-15 && (h2.length() - PI / 4.0).abs() < 1e-15);
        // Clockwise: the centre on the other side.
        let cw = Edge::new([1.0, 0.0], [0.0, 1.0], -(PI / 8.0).tan()).arc().unwrap();
        assert!((cw.centre[0] - 1.0).abs() < 1e-15 && (cw.centre[1] - 1.0).abs() < 1e-15, "{cw:?}");
    }

    #[test]
    fn rounded_rectangle_area_is_the_rectangle_less_the_corners() {
        // 100 × 60, corner radius 10: area 6000 − (4 − π)·100, perimeter 2·(80 + 40) + 2π·10.
        let b = (PI / 8.0).tan();
        let k = c(&[
            [10.0, 0.0, 0.0],
            [90.0, 0.0, b],
            [100.0, 10.0, 0.0],
            [100.0, 50.0, b],
            [90.0, 60.0, 0.0],
            [10.0, 60.0, b],
            [0.0, 50.0, 0.0],
            [0.0, 10.0, b],
        ])
        .unwrap();
        assert!((k.area() - (6000.0 - (4.0 - PI) * 100.0)).abs() < 1e-9);
        assert!((k.length() - (240.0 + 20.0 * PI)).abs() < 1e-12);
        // Splitting an edge or turning the contour around changes neither.
        let s = k.with_edge_split(1);
        assert_eq!(s.edge_count(), 9);
        let s = Contour::new(s.vertices().to_vec(), 100).unwrap();
        assert!((s.area() - k.area()).abs() < 1e-9 && (s.length() - k.length()).abs() < 1e-9);
        let r = Contour::new(k.reversed().vertices().to_vec(), 100).unwrap();
        assert!((r.signed_area() + k.signed_area()).abs() < 1e-9 && (r.length() - k.length()).abs() < 1e-9);
    }

    #[test]
    fn rejects_bad_vertices_naming_them() {
        let e = c(&[[0.0, 0.0, 0.0], [1.0, f64::NAN, 0.0], [1.0, 1.0, 0.0]]).unwrap_err();
        assert!(matches!(e, ContourError::Vertex { index: 1, .. }), "{e}");
        let e = c(&[[0.0, 0.0, 0.0], [1.0, 0.0, 1e3], [1.0, 1.0, 0.0]]).unwrap_err();
        assert!(matches!(e, ContourError::Vertex { index: 1, .. }) && e.to_string().contains("bulge"), "{e}");
        let e = c(&[[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [1.0, 0.0, 0.0], [1.0, 1.0, 0.0]]).unwrap_err();
        assert!(matches!(e, ContourError::Vertex { index: 2, .. }), "{e}");
        let e = c(&[[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [1.0, 1.0, 0.0], [0.0, 0.0, 0.0]]).unwrap_err();
        assert!(e.to_string().contains("closes itself"), "{e}");
        assert!(c(&[[0.0, 0.0, 0.0]]).is_err());
        // Two straight edges over each other, three collinear points: no area.
        assert!(c(&[[0.0, 0.0, 0.0], [1.0, 0.0, 0.0]]).unwrap_err().to_string().contains("zero area"));
        assert!(c(&[[0.0, 0.0, 0.0], [1.0, 1.0, 0.0], [2.0, 2.0, 0.0]]).is_err());
    }

    #[test]
    fn rejects_self_intersections_with_lines_and_arcs() {
        // Bow tie.
        let e = c(&[[0.0, 0.0, 0.0], [10.0, 10.0, 0.0], [10.0, 0.0, 0.0], [0.0, 10.0, 0.0]]).unwrap_err();
        assert!(matches!(e, ContourError::Edges { first: 0, second: 2, .. }), "{e}");
        // A vertex touching a non-adjacent edge.
        let e = c(&[[0.0, 0.0, 0.0], [10.0, 0.0, 0.0], [10.0, 10.0, 0.0], [5.0, 0.0, 0.0], [0.0, 10.0, 0.0]]);
        assert!(matches!(e, Err(ContourError::Edges { .. })), "{e:?}");
        // A spike folding back along its own edge.
        let e = c(&[[0.0, 0.0, 0.0], [10.0, 0.0, 0.0], [5.0, 0.0, 0.0], [5.0, 5.0, 0.0]]);
        assert!(e.is_err(), "{e:?}");
        // A square whose top edge bulges down through its bottom edge: the arc crosses it.
        let e = c(&[[0.0, 0.0, 0.0], [10.0, 0.0, 0.0], [10.0, 2.0, -1.0], [0.0, 2.0, 0.0]]);
        assert!(matches!(e, Err(ContourError::Edges { .. })), "{e:?}");
        // The same arc bulging down only 1 mm (inside the square) is fine.
        let b = 0.2; // sagitta 1 on a 10 mm chord: bulge = 2·sagitta/chord
        c(&[[0.0, 0.0, 0.0], [10.0, 0.0, 0.0], [10.0, 2.0, -b], [0.0, 2.0, 0.0]]).unwrap();
        // An arc tangent to the opposite edge touches it.
        let e = c(&[[0.0, 0.0, 0.0], [10.0, 0.0, 0.0], [10.0, 5.0, -1.0], [0.0, 5.0, 0.0]]);
        assert!(matches!(e, Err(ContourError::Edges { .. })), "{e:?}");
    }

    #[test]
    fn a_gently_turning_polyline_does_not_meet_itself() {
        // A 300 mm arc over a 40 mm chord in 0.02° steps (0.1 mm edges), closed by three
        // straight edges: its adjacent edges are nearly in line, and the library took the one
        // vertex two of them share for an overlap.
        let t0 = (20.0f64 / 300.0).asin();
        let n = (2.0 * t0.to_degrees() / 0.02).round() as usize;
        let mut v: Vec<[f64; 3]> = (0..=n)
            .map(|k| -t0 + 2.0 * t0 * k as f64 / n as f64)
            .map(|t| [-139.33 + 300.0 * t.cos(), 300.0 * t.sin(), 0.0])
            .collect();
        v.extend([[100.0, 20.0, 0.0], [100.0, -20.0, 0.0]]);
        c(&v).unwrap();
        // Folding back along the shared vertex's edge is still an overlap.
        let mut spike = v.clone();
        spike.insert(1, [v[0][0] + 0.5 * (v[1][0] - v[0][0]), v[0][1] + 0.5 * (v[1][1] - v[0][1]), 0.0]);
        spike.swap(1, 2);
        assert!(matches!(c(&spike), Err(ContourError::Edges { .. })));
    }

    #[test]
    fn contacts_between_contours() {
        let sq =
            |x: f64, y: f64, s: f64| c(&[[x, y, 0.0], [x + s, y, 0.0], [x + s, y + s, 0.0], [x, y + s, 0.0]]).unwrap();
        let (a, b, inner) = (sq(0.0, 0.0, 10.0), sq(20.0, 0.0, 10.0), sq(2.0, 2.0, 5.0));
        assert_eq!(first_contact(&[&a, &b, &inner]), None);
        let touching = sq(10.0, 3.0, 4.0);
        let (i, j, p) = first_contact(&[&a, &b, &touching]).unwrap();
        assert_eq!((i, j), (0, 2));
        assert!((p[0] - 10.0).abs() < 1e-9);
        let circle = c(&[[5.0, 0.0, 1.0], [25.0, 0.0, 1.0]]).unwrap(); // r 10 around (15, 0): crosses both
        assert_eq!(first_contact(&[&a, &b, &circle]).map(|t| (t.0, t.1)), Some((0, 2)));
        assert_eq!(a.winding_number([5.0, 5.0]).abs(), 1);
        assert_eq!(a.winding_number([15.0, 5.0]), 0);
    }
}
