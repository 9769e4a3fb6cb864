//! The polygon to cut: a simple polygon in the cutting plane, either winding, convex or not.
//!
//! Constructing a [`Polygon`] is its validation (parse, don't validate): at least 3 finite
//! vertices, no zero-length edge (the closing edge included — the polygon closes itself), a
//! non-zero area, and no two edges that cross or touch except adjacent ones at their shared
//! vertex.

use crate::error::FieldError;

/// A validated simple polygon, vertices in mm in the order given (the closing edge implied).
#[derive(Clone, Debug, PartialEq)]
pub struct Polygon {
    vertices: Vec<[f64; 2]>,
}

/// Coordinates beyond this (mm) are rejected: no arm is a kilometre long, and it keeps every
/// product in the geometric predicates far from overflow.
pub const MAX_COORDINATE: f64 = 1e6;

impl Polygon {
    /// Validates `vertices` (at most `max_vertices`). Errors name `polygon`, `polygon[i]` or
    /// `polygon[i][j]`; the caller prefixes the parent path.
    pub fn new(vertices: Vec<[f64; 2]>, max_vertices: usize) -> Result<Self, FieldError> {
        let n = vertices.len();
        if n < 3 {
            return Err(FieldError::new("polygon", format!("a polygon needs at least 3 vertices, got {n}")));
        }
        if n > max_vertices {
            return Err(FieldError::new("polygon", format!("at most {max_vertices} vertices are accepted, got {n}")));
        }
        for (i, v) in vertices.iter().enumerate() {
            for (j, c) in v.iter().enumerate() {
                if !c.is_finite() {
                    return Err(FieldError::new(format!("polygon[{i}][{j}]"), "must be a finite number"));
                }
                if c.abs() > MAX_COORDINATE {
                    return Err(FieldError::new(
                        format!("polygon[{i}][{j}]"),
                        format!("|coordinate| must be at most {MAX_COORDINATE} mm"),
                    ));
                }
            }
        }
        let scale = vertices.iter().flatten().fold(1.0f64, |m, c| m.max(c.abs()));
        // Lengths below 1e-9 of the polygon's scale are rounding, not geometry.
        let eps = 1e-9 * scale;
        for i in 0..n {
            let (a, b) = (vertices[i], vertices[(i + 1) % n]);
            if (b[0] - a[0]).hypot(b[1] - a[1]) <= eps {
                let msg = if i + 1 == n {
                    "the last vertex repeats the first: the polygon closes itself, leave the closing vertex out"
                        .to_string()
                } else {
                    format!("zero-length edge: vertex {} repeats vertex {i}", i + 1)
                };
                return Err(FieldError::new(format!("polygon[{}]", (i + 1) % n), msg));
            }
        }
        if all_collinear(&vertices, eps) {
            return Err(FieldError::new("polygon", "the polygon has zero area (all vertices on a line)"));
        }
        if let Some((i, j)) = first_intersection(&vertices, eps) {
            return Err(FieldError::new(
                "polygon",
                format!(
                    "the polygon intersects itself: edge {i} ({i}→{}) meets edge {j} ({j}→{})",
                    (i + 1) % n,
                    (j + 1) % n
                ),
            ));
        }
        // A simple polygon that is not flat has a positive area; this guards the rounding.
        let (lo, hi) = bounding_box(&vertices);
        let diag2 = (hi[0] - lo[0]).powi(2) + (hi[1] - lo[1]).powi(2);
        if signed_area(&vertices).abs() <= 1e-12 * diag2 {
            return Err(FieldError::new("polygon", "the polygon has zero area"));
        }
        Ok(Self { vertices })
    }

    /// The vertices in the order given.
    pub fn vertices(&self) -> &[[f64; 2]] {
        &self.vertices
    }

    /// Number of edges (= vertices, the closing edge included).
    pub fn edge_count(&self) -> usize {
        self.vertices.len()
    }

    /// Signed area by the shoelace formula, mm²: positive counter-clockwise.
    pub fn signed_area(&self) -> f64 {
        signed_area(&self.vertices)
    }
}

fn signed_area(v: &[[f64; 2]]) -> f64 {
    let n = v.len();
    0.5 * (0..n)
        .map(|i| {
            let (a, b) = (v[i], v[(i + 1) % n]);
            a[0] * b[1] - b[0] * a[1]
        })
        .sum::<f64>()
}

fn bounding_box(v: &[[f64; 2]]) -> ([f64; 2], [f64; 2]) {
    v.iter().fold(([f64::INFINITY; 2], [f64::NEG_INFINITY; 2]), |(lo, hi), p| {
        ([lo[0].min(p[0]), lo[1].min(p[1])], [hi[0].max(p[0]), hi[1].max(p[1])])
    })
}

/// Whether every vertex lies within `eps` of the line through the first vertex and the vertex
/// farthest from it.
fn all_collinear(v: &[[f64; 2]], eps: f64) -> bool {
    let a = v[0];
    let dist2 = |p: &[f64; 2]| (p[0] - a[0]).powi(2) + (p[1] - a[1]).powi(2);
    let b = *v.iter().max_by(|p, q| dist2(p).total_cmp(&dist2(q))).unwrap_or(&a);
    let len = dist2(&b).sqrt();
    len <= eps || v.iter().all(|p| (orient(a, b, *p) / len).abs() <= eps)
}

/// Twice the signed area of triangle (a, b, c): > 0 when c lies left of a→b.
fn orient(a: [f64; 2], b: [f64; 2], c: [f64; 2]) -> f64 {
    (b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0])
}

/// Whether c, known to be collinear with a→b, lies within the segment's bounding box.
fn on_segment(a: [f64; 2], b: [f64; 2], c: [f64; 2], eps: f64) -> bool {
    c[0] >= a[0].min(b[0]) - eps
        && c[0] <= a[0].max(b[0]) + eps
        && c[1] >= a[1].min(b[1]) - eps
        && c[1] <= a[1].max(b[1]) + eps
}

/// Whether closed segments p1p2 and p3p4 share a point (tolerance `eps` in mm).
fn segments_meet(p1: [f64; 2], p2: [f64; 2], p3: [f64; 2], p4: [f64; 2], eps: f64) -> bool {
    let len12 = (p2[0] - p1[0]).hypot(p2[1] - p1[1]);
    let len34 = (p4[0] - p3[0]).hypot(p4[1] - p3[1]);
    // orient / length = signed distance of a point from the other segment's line.
    let d1 = orient(p3, p4, p1) / len34;
    let d2 = orient(p3, p4, p2) / len34;
    let d3 = orient(p1, p2, p3) / len12;
    let d4 = orient(p1, p2, p4) / len12;
    if ((d1 > eps && d2 < -eps) || (d1 < -eps && d2 > eps)) && ((d3 > eps && d4 < -eps) || (d3 < -eps && d4 > eps)) {
        return true;
    }
    (d1.abs() <= eps && on_segment(p3, p4, p1, eps))
        || (d2.abs() <= eps && on_segment(p3, p4, p2, eps))
        || (d3.abs() <= eps && on_segment(p1, p2, p3, eps))
        || (d4.abs() <= eps && on_segment(p1, p2, p4, eps))
}

/// The first pair of edges (i < j) that meet where they should not: non-adjacent edges that
/// share any point, or adjacent edges that fold back over each other.
fn first_intersection(v: &[[f64; 2]], eps: f64) -> Option<(usize, usize)> {
    let n = v.len();
    let edge = |i: usize| (v[i], v[(i + 1) % n]);
    for i in 0..n {
        let (a, b) = edge(i);
        for j in i + 1..n {
            let (c, d) = edge(j);
            let adjacent = j == i + 1 || (i == 0 && j == n - 1);
            if adjacent {
                // They share one vertex; they overlap only when the far vertex of one lies on
                // the other (a spike folding back along itself).
                let (shared_far_1, other) = if j == i + 1 { (a, (c, d)) } else { (b, (c, d)) };
                let (far_2, seg) = if j == i + 1 { (d, (a, b)) } else { (c, (a, b)) };
                let collinear_back = |p: [f64; 2], s: ([f64; 2], [f64; 2])| {
                    let len = (s.1[0] - s.0[0]).hypot(s.1[1] - s.0[1]);
                    (orient(s.0, s.1, p) / len).abs() <= eps && on_segment(s.0, s.1, p, eps)
                };
                if collinear_back(shared_far_1, other) || collinear_back(far_2, seg) {
                    return Some((i, j));
                }
            } else if segments_meet(a, b, c, d, eps) {
                return Some((i, j));
            }
        }
    }
    None
}

#[cfg(test)]
mod tests {
    use super::*;

    fn poly(v: &[[f64; 2]]) -> Result<Polygon, FieldError> {
        Polygon::new(v.to_vec(), 1000)
    }

    #[test]
    fn accepts_simple_polygons_of_either_winding() {
        let rect = [[100.0, 50.0], [160.0, 50.0], [160.0, -50.0], [100.0, -50.0]];
        let p = poly(&rect).unwrap();
        assert_eq!(p.signed_area(), -6000.0);
        let mut ccw = rect;
        ccw.reverse();
        assert_eq!(poly(&ccw).unwrap().signed_area(), 6000.0);
        // A non-convex L shape and a polygon with collinear consecutive vertices.
        poly(&[[0.0, 0.0], [20.0, 0.0], [20.0, 10.0], [10.0, 10.0], [10.0, 20.0], [0.0, 20.0]]).unwrap();
        poly(&[[0.0, 0.0], [10.0, 0.0], [20.0, 0.0], [20.0, 10.0]]).unwrap();
    }

    #[test]
    fn rejects_degenerate_polygons_naming_the_field() {
        assert_eq!(poly(&[[0.0, 0.0], [1.0, 0.0]]).unwrap_err().path, "polygon");
        let e = poly(&[[0.0, 0.0], [1.0, f64::NAN], [1.0, 1.0]]).unwrap_err();
        assert_eq!(e.path, "polygon[1][1]");
        let e = poly(&[[0.0, 0.0], [1.0, 0.0], [1.0, 0.0], [1.0, 1.0]]).unwrap_err();
        assert_eq!(e.path, "polygon[2]");
        let e = poly(&[[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 0.0]]).unwrap_err();
        assert!(e.message.contains("closes itself"), "{e}");
        let e = poly(&[[0.0, 0.0], [1.0, 1.0], [2.0, 2.0]]).unwrap_err();
        assert!(e.message.contains("zero area"), "{e}");
        let e = poly(&[[0.0, 0.0], [1e7, 0.0], [0.0, 1.0]]).unwrap_err();
        assert_eq!(e.path, "polygon[1][0]");
        let too_many: Vec<[f64; 2]> = (0..10).map(|i| [f64::from(i).cos(), f64::from(i).sin()]).collect();
        assert!(Polygon::new(too_many, 5).unwrap_err().message.contains("at most 5"));
    }

    #[test]
    fn rejects_self_intersections() {
        // Bow tie.
        let e = poly(&[[0.0, 0.0], [10.0, 10.0], [10.0, 0.0], [0.0, 10.0]]).unwrap_err();
        assert!(e.message.contains("intersects itself"), "{e}");
        // A vertex touching a non-adjacent edge.
        let e = poly(&[[0.0, 0.0], [10.0, 0.0], [10.0, 10.0], [5.0, 0.0], [0.0, 10.0]]).unwrap_err();
        assert!(e.message.contains("intersects itself"), "{e}");
        // A spike folding back along its own edge.
        let e = poly(&[[0.0, 0.0], [10.0, 0.0], [5.0, 0.0], [5.0, 5.0]]).unwrap_err();
        assert!(e.message.contains("intersects itself"), "{e}");
    }
}
