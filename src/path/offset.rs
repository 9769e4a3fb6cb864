//! The kerf: the beam's path is the contour offset by half the kerf width, so that the cut's
//! edge lies on the drawn contour — outward for an outer contour (the part keeps its size),
//! inward for a hole (the hole keeps its size).
//!
//! Offsets are computed by `cavalier_contours`, which keeps arcs as arcs (a circle of radius r
//! offset by d is a circle of radius r ± d about the same centre) and rounds convex corners
//! with arcs of radius d, which is the shape the beam's circle sweeps there. A contour whose
//! offset vanishes (a hole narrower than the kerf) or falls apart into several pieces (a waist
//! narrower than the kerf) cannot be cut as drawn: that is an error naming it.
//!
//! A circle (a drawing's CIRCLE, a hole given as two half circles) is offset directly: its
//! offset is the concentric circle of radius r ± d, each vertex moved along its radius; the
//! library is left the general contours.
//!
//! A contour may have no edge shorter than 0.1 µm, and the library's corner arcs can be
//! shorter (a gently turning corner, a tiny kerf): each becomes one vertex at its midpoint, on
//! the exact offset, and the edges beside it move by at most 0.05 µm (see `Contour::from_pline`).

use cavalier_contours::polyline::{PlineOffsetOptions, PlineSource};

use super::contour::{Contour, POSITION_EPSILON};

/// Why a contour cannot be offset.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum OffsetError {
    /// Nothing is left: the contour is narrower than twice the offset.
    #[error("offsetting it by {distance} mm (half the kerf) leaves nothing: it is narrower than the kerf")]
    Collapses {
        /// The offset distance, mm.
        distance: f64,
    },
    /// The offset falls apart into `pieces` contours.
    #[error(
        "offsetting it by {distance} mm (half the kerf) splits it into {pieces} pieces: a part of it is narrower than the kerf"
    )]
    Splits {
        /// The offset distance, mm.
        distance: f64,
        /// How many pieces.
        pieces: usize,
    },
    /// The offset is not a valid contour: the contour curves more tightly than the offset
    /// somewhere (a cusp the offset library leaves as a sliver), or the library erred.
    #[error(
        "its offset by {distance} mm (half the kerf) is not a valid contour — it curves more tightly than the kerf somewhere: {reason}"
    )]
    Invalid {
        /// The offset distance, mm.
        distance: f64,
        /// What is wrong with it.
        reason: String,
    },
}

/// `contour` offset by `distance` mm to its outside (`distance` > 0) or inside (< 0), in the
/// same direction of travel. Returns the contour itself for a zero distance.
pub fn offset_outward(contour: &Contour, distance: f64, max_vertices: usize) -> Result<Contour, OffsetError> {
    if distance == 0.0 {
        return Ok(contour.clone());
    }
    // cavalier offsets to the left of the direction of travel for positive values; the
    // outside is on the right of a counter-clockwise contour.
    // A circle's offset is the concentric circle (what the library computes, without the
    // general machinery): every vertex moved along its radius.
    if let Some((centre, radius)) = contour.as_circle() {
        if radius + distance <= 0.0 {
            return Err(OffsetError::Collapses { distance: distance.abs() });
        }
        if let Some(out) = contour.scaled_about(centre, (radius + distance) / radius) {
            return Ok(out);
        }
    }
    let left = if contour.is_ccw() { -distance } else { distance };
    let options = PlineOffsetOptions { pos_equal_eps: POSITION_EPSILON, ..Default::default() };
    let pieces = contour.parallel_offset_opt(left, &options);
    let d = distance.abs();
    match pieces.len() {
        0 => Err(OffsetError::Collapses { distance: d }),
        1 => {
            let p = &pieces[0];
            if !p.is_closed() {
                return Err(OffsetError::Invalid { distance: d, reason: "it is not closed".into() });
            }
            let mut out = Contour::from_pline(p, max_vertices.max(4 * contour.edge_count()))
                .map_err(|e| OffsetError::Invalid { distance: d, reason: e.to_string() })?;
            if out.is_ccw() != contour.is_ccw() {
                out = out.reversed();
            }
            // An inward offset that shrank a shape to a sliver of another shape (the area
            // cannot grow inward or shrink outward) is not the contour's offset.
            let grew = out.area() > contour.area();
            if grew != (distance > 0.0) {
                return Err(OffsetError::Collapses { distance: d });
            }
            Ok(out)
        }
        n => Err(OffsetError::Splits { distance: d, pieces: n }),
    }
}

#[cfg(test)]
mod tests {
    use std::f64::consts::PI;

    use super::*;
    use crate::path::contour::{MIN_EDGE_LENGTH, Vertex};

    fn c(v: &[[f64; 3]]) -> Contour {
        Contour::new(v.iter().map(|v| Vertex::new(v[0], v[1], v[2])).collect(), 1000).unwrap()
    }

    #[test]
    fn circles_keep_their_centre_and_change_radius_exactly() {
        for ccw in [true, false] {
            let mut k = c(&[[5.0, 0.0, 1.0], [15.0, 0.0, 1.0]]); // r 5 about (10, 0)
            if !ccw {
                k = k.reversed();
            }
            for d in [0.1, -0.1, 2.0, -4.9] {
                let o = offset_outward(&k, d, 100).unwrap();
                assert_eq!(o.is_ccw(), ccw);
                for e in o.edges() {
                    let a = e.arc().expect("arcs stay arcs");
                    assert!((a.radius - (5.0 + d)).abs() < 1e-12, "{a:?}");
                    assert!((a.centre[0] - 10.0).abs() < 1e-12 && a.centre[1].abs() < 1e-12);
                }
                assert!((o.area() - PI * (5.0 + d).powi(2)).abs() < 1e-9);
            }
            assert_eq!(offset_outward(&k, -5.5, 100), Err(OffsetError::Collapses { distance: 5.5 }));
        }
    }

    #[test]
    fn circles_offset_directly_match_the_library() {
        // The concentric circle against cavalier_contours' own offset of the same contour:
        // area, length, bounds and every arc's circle, to 1e-9.
        for v in [vec![[5.0, 0.0, 1.0], [15.0, 0.0, 1.0]], vec![[3.0, 1.0, 0.5], [7.0, 5.0, 0.2], [1.5, 6.0, 0.0]]] {
            let mut k = c(&v);
            if k.as_circle().is_none() {
                // Three vertices on the circle of centre (10, 0), radius 5, bulges to match.
                let pts = [0.3f64, 2.2, 4.4].map(|a| [10.0 + 5.0 * a.cos(), 5.0 * a.sin()]);
                let sweeps = [1.9f64, 2.2, std::f64::consts::TAU - 4.1];
                k = c(&[0, 1, 2].map(|i| [pts[i][0], pts[i][1], (sweeps[i] / 4.0).tan()]));
            }
            let (centre, r) = k.as_circle().expect("a circle");
            for k in [k.clone(), k.reversed()] {
                for d in [0.1, -0.1, 1.5, -3.0] {
                    let fast = offset_outward(&k, d, 100).unwrap();
                    let left = if k.is_ccw() { -d } else { d };
                    let lib = k.to_pline().parallel_offset_opt(left, &PlineOffsetOptions::default());
                    assert_eq!(lib.len(), 1);
                    let lib = Contour::from_pline(&lib[0], 100).unwrap();
                    assert!((fast.area() - lib.area()).abs() < 1e-9 && (fast.length() - lib.length()).abs() < 1e-9);
                    assert_eq!(fast.is_ccw(), k.is_ccw());
                    let ((a, b), (p, q)) = (fast.bounds(), lib.bounds());
                    assert!(
                        (0..2).all(|i| (a[i] - p[i]).abs() < 1e-9 && (b[i] - q[i]).abs() < 1e-9),
                        "{:?} {:?}",
                        fast.bounds(),
                        lib.bounds()
                    );
                    for e in fast.edges().chain(lib.edges()) {
                        let arc = e.arc().unwrap();
                        assert!((arc.radius - (r + d)).abs() < 1e-9);
                        assert!((arc.centre[0] - centre[0]).hypot(arc.centre[1] - centre[1]) < 1e-9);
                    }
                }
            }
        }
    }

    #[test]
    fn a_square_grows_round_corners_outward_and_stays_square_inward() {
        let k = c(&[[0.0, 0.0, 0.0], [10.0, 0.0, 0.0], [10.0, 10.0, 0.0], [0.0, 10.0, 0.0]]);
        let out = offset_outward(&k, 1.0, 100).unwrap();
        // 100 + 4·10·1 + π·1².
        assert!((out.area() - (140.0 + PI)).abs() < 1e-9, "{}", out.area());
        assert_eq!(out.edges().filter(|e| e.arc().is_some()).count(), 4);
        let inner = offset_outward(&k, -1.0, 100).unwrap();
        assert!((inner.area() - 64.0).abs() < 1e-9);
        assert!(offset_outward(&k, -5.0, 100).is_err());
    }

    #[test]
    fn corner_arcs_shorter_than_an_edge_become_vertices_on_the_offset() {
        // A 300 mm arc tessellated every 0.03° and every 0.01°, closed by its chord, offset by
        // half a 0.3 mm kerf (corner arcs of 79 nm and 26 nm), and a 10 mm square by half a
        // 0.1 µm kerf (71 nm): each was refused as "not a valid contour".
        let arc = |degrees: f64| {
            let n = (30.0 / degrees).round() as usize;
            let v: Vec<[f64; 3]> = (0..=n)
                .map(|k| (k as f64 * degrees).to_radians())
                .map(|t| [300.0 * t.cos(), 300.0 * t.sin(), 0.0])
                .collect();
            Contour::new(v.iter().map(|v| Vertex::new(v[0], v[1], v[2])).collect(), 10_000).unwrap()
        };
        let square = c(&[[0.0, 0.0, 0.0], [10.0, 0.0, 0.0], [10.0, 10.0, 0.0], [0.0, 10.0, 0.0]]);
        let distance = |k: &Contour, p: [f64; 2]| k.edges().map(|e| e.closest(p).2).fold(f64::INFINITY, f64::min);
        for (k, d) in [(arc(0.03), 0.15), (arc(0.01), 0.15), (square.clone(), 5e-5), (square.reversed(), 5e-5)] {
            let out = offset_outward(&k, d, 100_000).unwrap();
            assert_eq!(out.is_ccw(), k.is_ccw());
            assert!(out.edges().all(|e| e.chord() >= MIN_EDGE_LENGTH));
            // Every vertex on the exact offset; every point of an edge within half the
            // shortest edge of it.
            for v in out.vertices() {
                assert!((distance(&k, v.point()) - d).abs() < 1e-9, "{v:?}");
            }
            for e in out.edges() {
                for t in [0.1, 0.5, 0.9] {
                    let off = distance(&k, e.point_at(t)) - d;
                    assert!(off.abs() <= MIN_EDGE_LENGTH / 2.0, "{e:?} at {t}: {off}");
                }
            }
            // The start stays where the library's offset starts, to within half a chord.
            let left = if k.is_ccw() { -d } else { d };
            let lib = k.parallel_offset_opt(
                left,
                &PlineOffsetOptions { pos_equal_eps: POSITION_EPSILON, ..Default::default() },
            );
            let first = lib[0].at(0);
            let start = out.vertices()[0].point();
            assert!((start[0] - first.x).hypot(start[1] - first.y) <= MIN_EDGE_LENGTH / 2.0);
        }
        // The square's corners are cut by 0.29 d: 4 vertices are left, each a corner arc's midpoint.
        assert_eq!(offset_outward(&square, 5e-5, 100).unwrap().vertices().len(), 4);
    }

    #[test]
    fn an_inward_offset_beyond_the_radius_of_curvature_is_an_error_not_a_panic() {
        // Found by the drawing fuzz target: a flattened ellipse of radii 0.26 × 0.16 mm (least
        // radius of curvature 0.097 mm) offset inward by 0.1 mm. The true offset has cusps at
        // the ends of the major axis; cavalier_contours returns it with a sliver there (and,
        // with its debug assertions on, panicked). It is refused as invalid; the same ellipse
        // twice as large offsets fine.
        for (scale, ok) in [(0.2, false), (0.4, true)] {
            let text = format!(
                r#"<svg xmlns="http://www.w3.org/2000/svg" width="120mm" height="80mm"><g transform="rotate(5) scale({scale})"><ellipse cx="95" cy="20" rx="5" ry="3"/></g></svg>"#
            );
            let d = crate::path::drawing::Drawing::import(
                crate::path::drawing::DrawingFormat::Svg,
                &text,
                &crate::path::drawing::DrawingOptions::default(),
            )
            .unwrap();
            let k = &d.contours()[0].contour;
            match offset_outward(k, -0.1, 1000) {
                Ok(inner) => {
                    assert!(ok, "scale {scale}");
                    assert!(inner.area() < k.area() && inner.area() > 0.2 * k.area());
                }
                Err(e) => assert!(!ok && matches!(e, OffsetError::Invalid { .. }), "scale {scale}: {e}"),
            }
        }
    }

    #[test]
    fn a_waist_narrower_than_the_kerf_splits_the_offset() {
        // Two 10 × 10 squares joined by a 1 mm wide bridge: inward by 0.6 mm it falls apart.
        let k = c(&[
            [0.0, 0.0, 0.0],
            [10.0, 0.0, 0.0],
            [10.0, 4.5, 0.0],
            [20.0, 4.5, 0.0],
            [20.0, 0.0, 0.0],
            [30.0, 0.0, 0.0],
            [30.0, 10.0, 0.0],
            [20.0, 10.0, 0.0],
            [20.0, 5.5, 0.0],
            [10.0, 5.5, 0.0],
            [10.0, 10.0, 0.0],
            [0.0, 10.0, 0.0],
        ]);
        assert!(matches!(offset_outward(&k, -0.6, 100), Err(OffsetError::Splits { pieces: 2, .. })));
        offset_outward(&k, -0.4, 100).unwrap();
    }
}
