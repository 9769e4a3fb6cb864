//! Drawings of known geometry through the whole job: a 120 × 80 mm plate with 10 mm rounded
//! corners, three circular holes and a slot, written as DXF text, as SVG text and as contours.
//! Every check uses the returned points alone against the drawn geometry's own distance
//! functions (the exact offset of a circle, a stadium or a rounded rectangle is the same
//! shape's distance function at ±kerf/2).

use std::f64::consts::PI;

use laserkin::kinematics::pose::Pose;
use laserkin::path::contour::MIN_EDGE_LENGTH;
use laserkin::path::drawing::{Drawing, DrawingFormat, DrawingOptions};
use laserkin::path::{
    Contour, ContourKind, CuttingPath, JobContour, JobOptions, JobSpec, Lead, LeadKind, MoveKind, Sampling, Vertex,
    Workpiece,
};
use nalgebra::{Rotation3, Vector3};
use proptest::prelude::*;

#[path = "support/plate.rs"]
mod plate;
use plate::{HOLES, KERF, STEP, TOL, dxf_text, hole_distance, nearest_hole, outer_distance, svg_holes};

fn svg_text() -> String {
    let holes = svg_holes();
    format!(
        r#"<?xml version="1.0" encoding="UTF-8"?>
<svg xmlns="http://www.w3.org/2000/svg" xmlns:xlink="http://www.w3.org/1999/xlink" width="120mm" height="80mm" viewBox="0 0 120 80">
  <title>plate</title>
  <g id="cut" transform="translate(30 20)">
    <g transform="translate(-30 -20)">
      <rect id="outline" x="0" y="0" width="120" height="80" rx="10"/>
      {holes}
      <path id="slot" d="M50,45 L75,45 A5,5 0 0 0 75,35 L50,35 a5 5 0 0 0 0 10 Z"/>
    </g>
  </g>
  <text x="0" y="-10">PART 7</text>
  <image href="file:///etc/passwd" width="10" height="10"/>
</svg>"#
    )
}

fn contours() -> Vec<JobContour> {
    let b = (PI / 8.0).tan();
    let v = |p: &[[f64; 3]]| Contour::new(p.iter().map(|p| Vertex::new(p[0], p[1], p[2])).collect(), 1000).unwrap();
    let mut cs = vec![v(&[
        [10.0, 0.0, 0.0],
        [110.0, 0.0, b],
        [120.0, 10.0, 0.0],
        [120.0, 70.0, b],
        [110.0, 80.0, 0.0],
        [10.0, 80.0, b],
        [0.0, 70.0, 0.0],
        [0.0, 10.0, b],
    ])];
    for (c, r) in HOLES {
        cs.push(v(&[[c[0] - r, c[1], 1.0], [c[0] + r, c[1], 1.0]]));
    }
    cs.push(v(&[[50.0, 35.0, 0.0], [75.0, 35.0, 1.0], [75.0, 45.0, 0.0], [50.0, 45.0, 1.0]]));
    cs.into_iter().enumerate().map(|(i, contour)| JobContour::numbered(i, contour)).collect()
}

fn options(workpiece: Workpiece) -> JobOptions {
    JobOptions {
        kerf: KERF,
        lead_in: Lead::new(LeadKind::Arc, 2.0).unwrap(),
        lead_out: Lead::new(LeadKind::Line, 1.0).unwrap(),
        pierce_dwell: 0.05,
        sampling: Sampling::new(STEP, TOL).unwrap(),
        approach_height: 5.0,
        workpiece,
        dt: 0.01,
        order: None,
        max_points: 100_000,
        max_vertices: 10_000,
    }
}

fn tilted() -> Pose {
    Pose::new(Rotation3::from_euler_angles(0.4, -0.25, 0.9).into_inner(), Vector3::new(350.0, -120.0, 80.0))
}

/// Sheet coordinates of every point (the inverse of the workpiece pose), and its height.
fn on_sheet(path: &CuttingPath, pose: &Pose) -> Vec<([f64; 2], f64)> {
    let inv = pose.inverse();
    path.poses
        .iter()
        .map(|p| {
            let q = inv.transform_point(&p.translation);
            ([q.x, q.y], q.z)
        })
        .collect()
}

fn plan(contours: &[JobContour], pose: Pose) -> (JobSpec, CuttingPath) {
    let spec = JobSpec::new(contours, options(Workpiece::new(pose).unwrap())).unwrap();
    let path = spec.build();
    (spec, path)
}

fn drawing(format: DrawingFormat, text: &str) -> Drawing {
    Drawing::import(format, text, &DrawingOptions::default()).unwrap()
}

/// Every check of the issue on one planned job, from the points alone.
fn check_job(spec: &JobSpec, path: &CuttingPath, pose: &Pose) {
    let pts = on_sheet(path, pose);
    let reports = spec.contours();
    assert_eq!(reports.len(), 5);
    // Holes before the outer contour, which is last.
    assert_eq!(reports[4].kind, ContourKind::Outer);
    assert!(reports[..4].iter().all(|r| r.kind == ContourKind::Hole));
    let normal = pose.rotation.column(2).into_owned();
    let mut checked = [0usize; 5];
    for m in &path.moves {
        let outer = reports[m.contour].kind == ContourKind::Outer;
        let range = m.start..m.start + m.len;
        for i in range.clone() {
            let (p, h) = pts[i];
            let beam = path.poses[i].rotation.column(2).into_owned();
            assert!((beam + normal).norm() < 1e-12, "the beam along the sheet's −z");
            match m.kind {
                MoveKind::Cut => {
                    assert!(h.abs() < 1e-9, "on the sheet plane: {h}");
                    let d = if outer { outer_distance(p) } else { hole_distance(nearest_hole(p), p) };
                    let want = if outer { KERF / 2.0 } else { -KERF / 2.0 };
                    assert!((d - want).abs() < 1e-9, "{:?} sample {i} at {p:?}: {d} from the drawn contour", m.kind);
                    checked[m.contour] += 1;
                }
                MoveKind::LeadIn | MoveKind::LeadOut => {
                    assert!(h.abs() < 1e-9);
                    // In the scrap (up to the point where it joins the contour).
                    let d = if outer { outer_distance(p) } else { hole_distance(nearest_hole(p), p) };
                    if outer {
                        assert!(d >= KERF / 2.0 - 1e-9, "lead of the outer contour in the part: {p:?} {d}");
                    } else {
                        assert!(d <= -KERF / 2.0 + 1e-9, "lead of a hole in the part: {p:?} {d}");
                    }
                }
                MoveKind::Approach | MoveKind::Retract | MoveKind::Travel | MoveKind::Pierce => {
                    assert!((-1e-9..=5.0 + 1e-9).contains(&h));
                }
            }
        }
        // Chords within the tolerance and no longer than the step along the cut.
        if m.kind == MoveKind::Cut {
            for i in m.start..m.start + m.len - 1 {
                let (a, b) = (pts[i].0, pts[i + 1].0);
                let mid = [(a[0] + b[0]) / 2.0, (a[1] + b[1]) / 2.0];
                let d = if outer { outer_distance(mid) } else { hole_distance(nearest_hole(mid), mid) };
                let want = if outer { KERF / 2.0 } else { -KERF / 2.0 };
                assert!((d - want).abs() <= TOL + 1e-12, "chord {i} deviates {}", (d - want).abs());
                assert!((a[0] - b[0]).hypot(a[1] - b[1]) <= STEP + 1e-12);
            }
        }
    }
    assert!(checked.iter().all(|&n| n > 10), "every contour was cut: {checked:?}");
    // The reports: drawn areas and lengths exactly, offsets ±kerf/2.
    let outer = &reports[4];
    assert!((outer.area - (120.0 * 80.0 - (4.0 - PI) * 100.0)).abs() < 1e-9);
    assert!((outer.length - (2.0 * 100.0 + 2.0 * 60.0 + 20.0 * PI)).abs() < 1e-9);
    assert_eq!(outer.offset, KERF / 2.0);
    for r in &reports[..4] {
        assert_eq!(r.offset, -KERF / 2.0);
    }
}

#[test]
fn contours_give_the_exact_kerf_offsets_and_every_property() {
    let (spec, path) = plan(&contours(), Pose::from_translation(Vector3::new(0.0, 0.0, -50.0)));
    check_job(&spec, &path, &Pose::from_translation(Vector3::new(0.0, 0.0, -50.0)));
    // The default workpiece is today's horizontal plane at cut_z, beam straight down.
    let p = &path.poses[0];
    assert_eq!(p.rotation, laserkin::kinematics::pose::rot_x(PI));
}

#[test]
fn a_tilted_sheet_keeps_every_point_on_its_plane() {
    let (spec, path) = plan(&contours(), tilted());
    check_job(&spec, &path, &tilted());
}

#[test]
fn dxf_svg_and_contours_give_identical_paths() {
    let dxf = drawing(DrawingFormat::Dxf, &dxf_text());
    let svg = drawing(DrawingFormat::Svg, &svg_text());
    assert_eq!(dxf.contours().len(), 5);
    assert_eq!(svg.contours().len(), 5);
    assert!(dxf.skipped_summary().contains("TEXT 40"), "{}", dxf.skipped_summary());
    assert!(svg.skipped_summary().contains("image"), "{}", svg.skipped_summary());
    assert!(dxf.contours().iter().any(|c| c.source == "LINE 30, ARC 31, LINE 32, ARC 33"), "{:?}", dxf.contours());
    assert!(svg.contours().iter().any(|c| c.source == "path \"slot\""));
    let pose = tilted();
    let (reference_spec, reference) = plan(&contours(), pose);
    for (what, d) in [("dxf", &dxf), ("svg", &svg)] {
        let (spec, path) = plan(&d.job_contours(), pose);
        check_job(&spec, &path, &pose);
        assert_eq!(path.len(), reference.len(), "{what}");
        let kinds = |p: &CuttingPath| p.moves.iter().map(|m| (m.kind, m.contour, m.len)).collect::<Vec<_>>();
        assert_eq!(kinds(&path), kinds(&reference), "{what}");
        for (i, (a, b)) in path.poses.iter().zip(&reference.poses).enumerate() {
            assert!(
                (a.translation - b.translation).norm() < 1e-9,
                "{what} point {i}: {} vs {}",
                a.translation,
                b.translation
            );
        }
        for (a, b) in spec.contours().iter().zip(reference_spec.contours()) {
            assert_eq!(a.kind, b.kind);
            assert!((a.area - b.area).abs() < 1e-9 && (a.length - b.length).abs() < 1e-9);
        }
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(48))]

    /// A random circular hole in a random plate: the hole's beam path at r − kerf/2 from its
    /// centre, the plate's at kerf/2 outside it, every chord within the tolerance.
    #[test]
    fn random_circles_and_rectangles_offset_exactly(
        w in 20.0..400.0f64, h in 20.0..400.0f64,
        fx in 0.3..0.7f64, fy in 0.3..0.7f64, fr in 0.05..0.25f64,
        kerf in 0.0..1.0f64, tol in 0.001..0.1f64, x0 in -500.0..500.0f64, y0 in -500.0..500.0f64,
    ) {
        let (cx, cy) = (x0 + w * fx, y0 + h * fy);
        let r = fr * w.min(h);
        prop_assume!(r > kerf);
        // The 2 mm arc lead-in must fit inside the hole (a quarter turn at most: else a 422 by design).
        prop_assume!((r - kerf) * std::f64::consts::FRAC_PI_2 > 2.5);
        let rect = Contour::new(vec![Vertex::new(x0, y0, 0.0), Vertex::new(x0 + w, y0, 0.0), Vertex::new(x0 + w, y0 + h, 0.0), Vertex::new(x0, y0 + h, 0.0)], 10).unwrap();
        let circle = Contour::new(vec![Vertex::new(cx + r, cy, 1.0), Vertex::new(cx - r, cy, 1.0)], 10).unwrap();
        let cs: Vec<JobContour> = [rect, circle].into_iter().enumerate().map(|(i, contour)| JobContour::numbered(i, contour)).collect();
        let o = JobOptions { kerf, sampling: Sampling::new(5.0, tol).unwrap(), ..options(Workpiece::horizontal(0.0)) };
        let spec = JobSpec::new(&cs, o).unwrap();
        let path = spec.build();
        for m in path.moves.iter().filter(|m| m.kind == MoveKind::Cut) {
            let hole = spec.contours()[m.contour].kind == ContourKind::Hole;
            let ps: Vec<[f64; 2]> = path.poses[m.start..m.start + m.len].iter().map(|p| [p.translation.x, p.translation.y]).collect();
            let d = |p: [f64; 2]| if hole {
                (p[0] - cx).hypot(p[1] - cy) - (r - kerf / 2.0)
            } else {
                let (qx, qy) = ((p[0] - x0 - w / 2.0).abs() - w / 2.0, (p[1] - y0 - h / 2.0).abs() - h / 2.0);
                qx.max(0.0).hypot(qy.max(0.0)) + qx.max(qy).min(0.0) - kerf / 2.0
            };
            // The plate's corner arcs (radius kerf/2, chord kerf/√2) shorter than a contour's
            // shortest edge are single vertices, which move the samples beside them by at most
            // half that edge (src/path/offset.rs).
            let merged = !hole && kerf / std::f64::consts::SQRT_2 < MIN_EDGE_LENGTH;
            let exact = 1e-9 * (1.0 + x0.abs().max(y0.abs()) / 100.0) + if merged { MIN_EDGE_LENGTH / 2.0 } else { 0.0 };
            for p in &ps {
                prop_assert!(d(*p).abs() < exact, "{p:?}: {}", d(*p));
            }
            for pair in ps.windows(2) {
                let mid = [(pair[0][0] + pair[1][0]) / 2.0, (pair[0][1] + pair[1][1]) / 2.0];
                prop_assert!(d(mid).abs() <= tol + exact);
            }
        }
    }

    /// An SVG circle under a random similarity transform stays a true circle: every beam
    /// sample at r·s − kerf/2 from the transformed centre.
    #[test]
    fn svg_circles_under_similarities_stay_arcs(
        // From 0.3: below about 0.2005 the 7 mm circle's arc lead-in (2 mm) no longer fits in
        // it, a 422 by design.
        angle in -3.0..3.0f64, scale in 0.3..5.0f64, tx in -50.0..50.0f64, ty in -50.0..50.0f64, mirror in any::<bool>(),
    ) {
        let m = if mirror { "scale(-1 1) " } else { "" };
        let text = format!(
            r#"<svg xmlns="http://www.w3.org/2000/svg" viewBox="0 0 100 100" width="100mm" height="100mm"><g transform="translate({tx} {ty}) rotate({}) {m}scale({scale})"><rect x="-20" y="-20" width="40" height="40"/><circle cx="3" cy="-2" r="7"/></g></svg>"#,
            angle.to_degrees()
        );
        let d = Drawing::import(DrawingFormat::Svg, &text, &DrawingOptions::default()).unwrap();
        let spec = JobSpec::new(&d.job_contours(), JobOptions { kerf: 0.3, ..options(Workpiece::horizontal(0.0)) }).unwrap();
        // The centre on the sheet: (3, −2) mirrored, scaled, rotated, translated, then y flipped about 100.
        let (x, y) = (if mirror { -3.0 } else { 3.0 } * scale, -2.0 * scale);
        let (s, c) = angle.sin_cos();
        let centre = [tx + c * x - s * y, 100.0 - (ty + s * x + c * y)];
        let path = spec.build();
        let hole = spec.contours().iter().position(|r| r.kind == ContourKind::Hole).unwrap();
        for m in path.moves.iter().filter(|m| m.kind == MoveKind::Cut && m.contour == hole) {
            for p in &path.poses[m.start..m.start + m.len] {
                let dist = (p.translation.x - centre[0]).hypot(p.translation.y - centre[1]);
                prop_assert!((dist - (7.0 * scale - 0.15)).abs() < 1e-9, "{dist}");
            }
        }
    }
}
