//! Bad and hostile drawings: every one an error naming the place (line, element, entity) and
//! the reason, never a panic, in bounded time and memory; and what each format reads right
//! (units, mirrored arcs, ellipses and splines within the chord tolerance, layers, skipped
//! entities).

use std::f64::consts::PI;
use std::time::{Duration, Instant};

use laserkin::path::drawing::{Drawing, DrawingFormat, DrawingOptions, Units};

fn dxf(entities: &str) -> String {
    dxf_with_units(4, entities)
}

fn dxf_with_units(units: i32, entities: &str) -> String {
    format!(
        "  0\nSECTION\n  2\nHEADER\n  9\n$INSUNITS\n 70\n{units}\n  0\nENDSEC\n  0\nSECTION\n  2\nENTITIES\n{entities}  0\nENDSEC\n  0\nEOF\n"
    )
}

fn circle(handle: &str, layer: &str, x: f64, y: f64, r: f64) -> String {
    format!("  0\nCIRCLE\n  5\n{handle}\n  8\n{layer}\n 10\n{x}\n 20\n{y}\n 40\n{r}\n")
}

/// Far beyond what any of these inputs takes (milliseconds in a release build): a guard
/// against a hang or an unbounded expansion, not a speed measurement (benches/ has those).
const HANG: Duration = Duration::from_secs(20);

fn read(format: DrawingFormat, text: &str) -> Result<Drawing, laserkin::error::FieldError> {
    let started = Instant::now();
    let r = Drawing::import(format, text, &DrawingOptions::default());
    assert!(started.elapsed() < HANG, "took {:?}", started.elapsed());
    r
}

fn err(format: DrawingFormat, text: &str) -> String {
    let e = read(format, text).expect_err("an error");
    assert!(e.path.starts_with("drawing"), "{e}");
    e.message
}

fn svg(body: &str) -> String {
    format!(
        r#"<svg xmlns="http://www.w3.org/2000/svg" width="100mm" height="100mm" viewBox="0 0 100 100">{body}</svg>"#
    )
}

#[test]
fn dxf_units_come_from_the_header_unless_given() {
    let inch = read(DrawingFormat::Dxf, &dxf_with_units(1, &circle("2A", "0", 1.0, 1.0, 0.5))).unwrap();
    assert_eq!(inch.units(), Units::Inches);
    assert!((inch.contours()[0].contour.area() - PI * 12.7 * 12.7).abs() < 1e-9);
    let unitless = read(DrawingFormat::Dxf, &dxf_with_units(0, &circle("2A", "0", 1.0, 1.0, 0.5))).unwrap();
    assert!(unitless.units_assumed());
    let options = DrawingOptions { units: Some(Units::Centimetres), ..Default::default() };
    let cm =
        Drawing::import(DrawingFormat::Dxf, &dxf_with_units(1, &circle("2A", "0", 1.0, 1.0, 0.5)), &options).unwrap();
    assert!((cm.contours()[0].contour.area() - PI * 25.0).abs() < 1e-9);
}

#[test]
fn dxf_layers_filter_and_name_the_empty_layer() {
    let text = dxf(&(circle("2A", "CUT", 0.0, 0.0, 5.0) + &circle("2B", "ENGRAVE", 20.0, 0.0, 5.0)));
    let options = DrawingOptions { layer: Some("cut".into()), ..Default::default() };
    let d = Drawing::import(DrawingFormat::Dxf, &text, &options).unwrap();
    assert_eq!(d.contours().len(), 1);
    assert_eq!(d.contours()[0].source, "CIRCLE 2A");
    let options = DrawingOptions { layer: Some("nothing".into()), ..Default::default() };
    let e = Drawing::import(DrawingFormat::Dxf, &text, &options).unwrap_err();
    assert_eq!(e.path, "drawing.layer");
}

#[test]
fn dxf_mirrored_arcs_are_read_in_the_drawing_plane() {
    // An ARC with extrusion (0, 0, −1): OCS x is the drawing's −x, angles turn clockwise.
    // Centre (−10, 0) in OCS is (10, 0) in the drawing; 0°..180° in OCS is the upper half
    // from (0, 0)… drawn as the upper half circle from x = 0 to x = 20 of the circle about (10, 0).
    let arc =
        "  0\nARC\n  5\n50\n  8\n0\n 10\n-10\n 20\n0\n 30\n0\n 40\n10\n 210\n0\n 220\n0\n 230\n-1\n 50\n0\n 51\n180\n";
    let line = "  0\nLINE\n  5\n51\n  8\n0\n 10\n0\n 20\n0\n 11\n20\n 21\n0\n";
    let d = read(DrawingFormat::Dxf, &dxf(&format!("{arc}{line}"))).unwrap();
    let c = &d.contours()[0].contour;
    assert!((c.area() - PI * 50.0).abs() < 1e-9, "{}", c.area());
    let (lo, hi) = c.bounds();
    assert!(lo[1].abs() < 1e-9 && (hi[1] - 10.0).abs() < 1e-9 && lo[0].abs() < 1e-9 && (hi[0] - 20.0).abs() < 1e-9);
    let tilted = "  0\nCIRCLE\n  5\n52\n  8\n0\n 10\n0\n 20\n0\n 40\n1\n 210\n1\n 220\n0\n 230\n0\n";
    assert!(err(DrawingFormat::Dxf, &dxf(tilted)).contains("CIRCLE 52: not in the drawing's xy plane"));
}

#[test]
fn dxf_ellipses_and_splines_are_flattened_within_the_chord_tolerance() {
    // A full ellipse, semi-axes 30 and 10, and a closed periodic-like cubic B-spline.
    let ellipse = "  0\nELLIPSE\n  5\n60\n  8\n0\n 10\n100\n 20\n0\n 30\n0\n 11\n30\n 21\n0\n 31\n0\n 40\n0.3333333333333333\n 41\n0\n 42\n6.283185307179586\n";
    let d = read(DrawingFormat::Dxf, &dxf(ellipse)).unwrap();
    let c = &d.contours()[0].contour;
    let (a, b) = (30.0, 10.0);
    // Every vertex on the ellipse; every chord's midpoint within the tolerance of it (the
    // distance to the ellipse estimated by the implicit function's first-order value).
    let f = |x: f64, y: f64| ((x - 100.0) / a).powi(2) + (y / b).powi(2) - 1.0;
    let dist = |x: f64, y: f64| {
        let g = (4.0 * ((x - 100.0) / (a * a)).powi(2) + 4.0 * (y / (b * b)).powi(2)).sqrt();
        f(x, y).abs() / g
    };
    for e in c.edges() {
        assert!(dist(e.from[0], e.from[1]) < 1e-9);
        let m = e.point_at(0.5);
        assert!(dist(m[0], m[1]) <= 0.01 * 1.05, "chord deviation {}", dist(m[0], m[1]));
    }
    assert!((c.area() - PI * a * b).abs() < 0.01 * c.length());
    // A circle stored as an ELLIPSE (ratio 1) stays two true arcs.
    let round = "  0\nELLIPSE\n  5\n61\n  8\n0\n 10\n0\n 20\n0\n 30\n0\n 11\n5\n 21\n0\n 31\n0\n 40\n1\n 41\n0\n 42\n6.283185307179586\n";
    let d = read(DrawingFormat::Dxf, &dxf(round)).unwrap();
    assert_eq!(d.contours()[0].contour.edge_count(), 2);
    assert!((d.contours()[0].contour.area() - PI * 25.0).abs() < 1e-9);
    // A closed uniform cubic B-spline over a square's corners (wrapped control points).
    let pts = [[0.0, 0.0], [10.0, 0.0], [10.0, 10.0], [0.0, 10.0], [0.0, 0.0], [10.0, 0.0], [10.0, 10.0]];
    let mut s = "  0\nSPLINE\n  5\n62\n  8\n0\n 70\n0\n 71\n3\n 72\n11\n 73\n7\n".to_string();
    for k in 0..11 {
        s += &format!(" 40\n{k}\n");
    }
    for p in pts {
        s += &format!(" 10\n{}\n 20\n{}\n 30\n0\n", p[0], p[1]);
    }
    let d = read(DrawingFormat::Dxf, &dxf(&s)).unwrap();
    let c = &d.contours()[0].contour;
    assert!(c.area() > 40.0 && c.area() < 100.0, "{}", c.area());
}

#[test]
fn dxf_errors_name_the_entity_or_line() {
    // Truncated in the middle of an entity.
    let full = dxf(&circle("2A", "0", 0.0, 0.0, 5.0));
    let entity = full.find("CIRCLE").unwrap();
    let m = err(DrawingFormat::Dxf, &full[..10]);
    assert!(m.contains("expected 0/SECTION at line/offset 1"), "{m}");
    // Cut inside the CIRCLE's type name: the ENTITIES section is named; cut later: the CIRCLE too,
    // by the line of its code 0 (the last complete line is the last one ending in a newline).
    let circle_line = full[..entity].lines().count();
    let section_line = full[..full.find("ENTITIES").unwrap()].lines().count() - 2;
    let m = err(DrawingFormat::Dxf, &full[..entity + 3]);
    let expected = format!("ends at line {circle_line}, in the ENTITIES section that starts at line {section_line}");
    assert!(m.contains(&expected), "{m}");
    for cut in [entity + 20, entity + 30] {
        let m = err(DrawingFormat::Dxf, &full[..cut]);
        let last = full[..cut].matches('\n').count();
        let expected =
            format!("ends at line {last}, inside the CIRCLE that starts at line {circle_line} in the ENTITIES section");
        assert!(m.contains(&expected), "cut {cut}: {m}");
    }
    // The parser tolerates a missing EOF marker: the drawing is complete without it.
    assert_eq!(read(DrawingFormat::Dxf, &full[..full.len() - 8]).unwrap().contours().len(), 1);
    let m = err(DrawingFormat::Dxf, "  0\nSECTION\n  2\nENTITIES\n  0\nCIRCLE\nxx\n40\n");
    assert!(m.contains("line/offset 9"), "{m}");
    // Open chains, degenerate arcs, uncuttable entities.
    let line = "  0\nLINE\n  5\n70\n  8\n0\n 10\n0\n 20\n0\n 11\n10\n 21\n0\n";
    assert!(err(DrawingFormat::Dxf, &dxf(line)).contains("open contour: LINE 70"));
    let zero = "  0\nARC\n  5\n71\n  8\n0\n 10\n0\n 20\n0\n 40\n0\n 50\n0\n 51\n90\n";
    assert!(err(DrawingFormat::Dxf, &dxf(zero)).contains("ARC 71: the radius must be positive"));
    let no_sweep = "  0\nARC\n  5\n72\n  8\n0\n 10\n0\n 20\n0\n 40\n3\n 50\n45\n 51\n45\n";
    assert!(err(DrawingFormat::Dxf, &dxf(no_sweep)).contains("ARC 72"));
    let region = "  0\n3DFACE\n  5\n73\n  8\n0\n 10\n0\n 20\n0\n 30\n0\n 11\n1\n 21\n0\n 31\n0\n 12\n1\n 22\n1\n 32\n0\n 13\n0\n 23\n1\n 33\n0\n";
    assert!(err(DrawingFormat::Dxf, &dxf(region)).contains("3DFACE 73: a 3DFACE cannot be cut"));
    // A spline with too few knots and one with fit points only.
    let bad = "  0\nSPLINE\n  5\n74\n  8\n0\n 71\n3\n 40\n0\n 40\n1\n 10\n0\n 20\n0\n 30\n0\n 10\n1\n 20\n0\n 30\n0\n 10\n2\n 20\n1\n 30\n0\n 10\n3\n 20\n0\n 30\n0\n";
    assert!(err(DrawingFormat::Dxf, &dxf(bad)).contains("SPLINE 74"));
    let fit = "  0\nSPLINE\n  5\n75\n  8\n0\n 71\n3\n 11\n0\n 21\n0\n 31\n0\n 11\n5\n 21\n5\n 31\n0\n";
    assert!(err(DrawingFormat::Dxf, &dxf(fit)).contains("fit points only"));
    // A self-intersecting polyline (a bow tie) and two touching circles.
    let bow = "  0\nLWPOLYLINE\n  5\n76\n  8\n0\n 90\n4\n 70\n1\n 10\n0\n 20\n0\n 10\n10\n 20\n10\n 10\n10\n 20\n0\n 10\n0\n 20\n10\n";
    assert!(err(DrawingFormat::Dxf, &dxf(bow)).contains("LWPOLYLINE 76 crosses or touches itself"));
    // Only text: nothing to cut, and the skipped text is said.
    let text = "  0\nTEXT\n  5\n77\n  8\n0\n 10\n0\n 20\n0\n 40\n1\n  1\nhello\n";
    assert!(err(DrawingFormat::Dxf, &dxf(text)).contains("TEXT 77"));
}

#[test]
fn dxf_limits_bound_entities_and_vertices() {
    let many: String = (0..60).map(|k| circle(&format!("{:X}", 0x100 + k), "0", 20.0 * k as f64, 0.0, 5.0)).collect();
    let mut options = DrawingOptions::default();
    options.limits.max_entities = 50;
    let e = Drawing::import(DrawingFormat::Dxf, &dxf(&many), &options).unwrap_err();
    assert!(e.message.contains("more than 50 entities"), "{e}");
    // An ellipse with a tiny tolerance needs more vertices than allowed.
    let ellipse = "  0\nELLIPSE\n  5\n60\n  8\n0\n 10\n0\n 20\n0\n 30\n0\n 11\n100000\n 21\n0\n 31\n0\n 40\n0.001\n 41\n0\n 42\n6.283185307179586\n";
    let e = Drawing::import(
        DrawingFormat::Dxf,
        &dxf(ellipse),
        &DrawingOptions { chord_tolerance: 1e-6, ..Default::default() },
    )
    .unwrap_err();
    assert!(e.message.contains("ELLIPSE 60"), "{e}");
}

#[test]
fn svg_units_viewbox_and_the_y_flip() {
    // 1 user unit = 0.5 mm (50 mm over 100 units); y flipped about the 50 mm height.
    let text = r#"<svg xmlns="http://www.w3.org/2000/svg" width="50mm" height="50mm" viewBox="0 0 100 100"><circle cx="20" cy="10" r="4"/></svg>"#;
    let d = read(DrawingFormat::Svg, text).unwrap();
    let (lo, hi) = d.contours()[0].contour.bounds();
    assert!((lo[0] - 8.0).abs() < 1e-9 && (hi[0] - 12.0).abs() < 1e-9);
    assert!((lo[1] - 43.0).abs() < 1e-9 && (hi[1] - 47.0).abs() < 1e-9, "{lo:?} {hi:?}");
    // Inches and points, and no viewBox: px at 96 per inch.
    let inch = r#"<svg xmlns="http://www.w3.org/2000/svg" width="2in" height="1in"><rect x="0" y="0" width="96" height="48"/></svg>"#;
    let d = read(DrawingFormat::Svg, inch).unwrap();
    assert!((d.contours()[0].contour.area() - 25.4 * 12.7).abs() < 1e-9);
    let pt = r#"<svg xmlns="http://www.w3.org/2000/svg" width="72pt" height="72pt" viewBox="0 0 72 72"><rect width="72" height="72"/></svg>"#;
    assert!((read(DrawingFormat::Svg, pt).unwrap().contours()[0].contour.area() - 25.4 * 25.4).abs() < 1e-9);
    // `units` names the user unit.
    let options = DrawingOptions { units: Some(Units::Millimetres), ..Default::default() };
    let d = Drawing::import(DrawingFormat::Svg, inch, &options).unwrap();
    assert!((d.contours()[0].contour.area() - 96.0 * 48.0).abs() < 1e-9);
}

#[test]
fn svg_path_commands_all_read() {
    // Relative and absolute lines, H/V, cubic and smooth cubic, quadratic and smooth
    // quadratic, an elliptical arc: a closed shape inside 0..100.
    let d = "M10 10 H40 v10 C 50 20 60 30 60 40 S 70 60 80 60 Q 90 60 90 70 T 90 90 A 30 20 0 0 1 40 90 L10 90 z";
    let drawing = read(DrawingFormat::Svg, &svg(&format!(r#"<path d="{d}"/>"#))).unwrap();
    let c = &drawing.contours()[0].contour;
    assert!(c.area() > 2000.0 && c.area() < 8100.0, "{}", c.area());
    // A circular arc command under a uniform scale stays an arc; with rx ≠ ry it is sampled.
    let round =
        read(DrawingFormat::Svg, &svg(r#"<path d="M10 50 A 20 20 0 1 1 50 50 A 20 20 0 1 1 10 50 Z"/>"#)).unwrap();
    let c = &round.contours()[0].contour;
    assert!(c.edges().all(|e| e.arc().is_some()));
    assert!((c.area() - PI * 400.0).abs() < 1e-9, "{}", c.area());
    let oval =
        read(DrawingFormat::Svg, &svg(r#"<path d="M10 50 A 20 10 0 1 1 50 50 A 20 10 0 1 1 10 50 Z"/>"#)).unwrap();
    assert!(oval.contours()[0].contour.edges().all(|e| e.arc().is_none()));
    assert!((oval.contours()[0].contour.area() - PI * 200.0).abs() < 0.5);
    // Under a non-uniform scale a circle is an ellipse, sampled within the tolerance.
    let squashed =
        read(DrawingFormat::Svg, &svg(r#"<circle transform="scale(2 1)" cx="20" cy="50" r="10"/>"#)).unwrap();
    let c = &squashed.contours()[0].contour;
    assert!((c.area() - PI * 200.0).abs() < 0.01 * c.length());
    // Polyline closed by its points, polygon, line chains.
    let lines = svg(
        r#"<line x1="0" y1="0" x2="10" y2="0"/><line x1="10" y1="0" x2="10" y2="10"/><polyline points="10,10 0,10 0,0"/>"#,
    );
    assert!((read(DrawingFormat::Svg, &lines).unwrap().contours()[0].contour.area() - 100.0).abs() < 1e-9);
}

#[test]
fn svg_errors_name_the_element_or_position() {
    assert!(
        err(DrawingFormat::Svg, "<svg xmlns=\"http://www.w3.org/2000/svg\"><path d=\"M0 0 L10")
            .contains("cannot be read")
    );
    let m = err(DrawingFormat::Svg, &svg(r#"<path id="p1" d="M0 0 L 10 10 Q"/>"#));
    assert!(m.contains("path \"p1\""), "{m}");
    let m = err(DrawingFormat::Svg, &svg(r#"<g><path d="M0 0 L10 0 L5 5"/></g>"#));
    assert!(m.contains("open contour: path (element 2)"), "{m}");
    let m = err(DrawingFormat::Svg, &svg(r#"<circle id="c" r="0"/>"#));
    assert!(m.contains("circle \"c\": the radius must be positive"), "{m}");
    let m = err(DrawingFormat::Svg, &svg(r#"<rect id="r" width="10%" height="5"/>"#));
    assert!(m.contains("relative"), "{m}");
    let m = err(DrawingFormat::Svg, "<html/>");
    assert!(m.contains("not <svg>"), "{m}");
}

#[test]
fn svg_nothing_is_fetched() {
    // External images and uses are skipped and listed; external entities are refused before
    // parsing, so nothing on disk or on the network is read.
    let text = svg(
        r#"<image href="file:///etc/passwd" width="5" height="5"/><image xlink:href="http://127.0.0.1:9/x.png" xmlns:xlink="http://www.w3.org/1999/xlink"/><use href="other.svg#part"/><rect width="10" height="10"/>"#,
    );
    let d = read(DrawingFormat::Svg, &text).unwrap();
    assert_eq!(d.skipped().len(), 3, "{:?}", d.skipped());
    assert!(d.skipped_summary().contains("not fetched"));
    let external = r#"<!DOCTYPE svg [<!ENTITY part SYSTEM "/etc/passwd">]><svg xmlns="http://www.w3.org/2000/svg"><text>&part;</text></svg>"#;
    assert!(err(DrawingFormat::Svg, external).contains("external entity"));
}

#[test]
fn svg_billion_laughs_is_refused_at_once() {
    let mut dtd = String::from(r#"<!DOCTYPE svg [<!ENTITY lol0 "lol">"#);
    for k in 1..10 {
        let refs: String = (0..10).map(|_| format!("&lol{};", k - 1)).collect();
        dtd += &format!(r#"<!ENTITY lol{k} "{refs}">"#);
    }
    dtd += "]>";
    let text = format!(
        r#"{dtd}<svg xmlns="http://www.w3.org/2000/svg"><text>&lol9;</text><rect width="1" height="1"/></svg>"#
    );
    let started = Instant::now();
    assert!(err(DrawingFormat::Svg, &text).contains("references or markup"));
    assert!(started.elapsed() < HANG);
    // Flat entities, but a quadratic blow-up by repetition: bounded.
    let big = "x".repeat(10_000);
    let refs = "&big;".repeat(1000);
    let text = format!(
        r#"<!DOCTYPE svg [<!ENTITY big "{big}">]><svg xmlns="http://www.w3.org/2000/svg"><text>{refs}</text></svg>"#
    );
    assert!(err(DrawingFormat::Svg, &text).contains("expand"));
}

#[test]
fn svg_deep_nesting_and_huge_transforms_are_bounded() {
    let deep = format!("{}<rect width=\"1\" height=\"1\"/>{}", "<g>".repeat(200), "</g>".repeat(200));
    assert!(err(DrawingFormat::Svg, &svg(&deep)).contains("deeper than 64"));
    // Far deeper than any stack: the XML parser's node limit or our depth limit, no overflow.
    let deeper = format!("{}{}", "<g>".repeat(100_000), "</g>".repeat(100_000));
    let _ = read(DrawingFormat::Svg, &svg(&deeper)).unwrap_err();
    let huge = svg(r#"<g transform="scale(1e300)"><circle r="10"/></g>"#);
    assert!(err(DrawingFormat::Svg, &huge).contains("transform"));
    let far = svg(r#"<g transform="translate(5e8 0)"><circle r="10"/></g>"#);
    assert!(err(DrawingFormat::Svg, &far).contains("beyond"));
    let huge_curve = svg(r#"<path transform="matrix(1e200 0 0 1e-200 0 0)" d="M0 0 C 1 1 2 1 3 0 Z"/>"#);
    let _ = err(DrawingFormat::Svg, &huge_curve);
    let nan = svg(r#"<g transform="scale(1e308) scale(1e308)"><rect width="1" height="1"/></g>"#);
    let _ = err(DrawingFormat::Svg, &nan);
    // Many elements.
    let many: String = (0..30_000).map(|k| format!("<circle cx=\"{k}\" cy=\"0\" r=\"0.1\"/>")).collect();
    assert!(err(DrawingFormat::Svg, &svg(&many)).contains("elements"));
}

#[test]
fn svg_degenerate_shapes_and_hidden_elements() {
    // A hidden layer is skipped and listed; a lone move-to draws nothing.
    let text = svg(
        r#"<g style="display:none"><rect width="5" height="5"/></g><path d="M1 1"/><rect x="20" width="5" height="5"/>"#,
    );
    let d = read(DrawingFormat::Svg, &text);
    let m = d.unwrap_err().message;
    assert!(m.contains("draws nothing"), "{m}");
    let text = svg(r#"<g style="display:none"><rect width="5" height="5"/></g><rect x="20" width="5" height="5"/>"#);
    let d = read(DrawingFormat::Svg, &text).unwrap();
    assert_eq!(d.contours().len(), 1);
    assert!(d.skipped_summary().contains("hidden"));
    // A zero-radius arc is a line; an arc to its own start draws nothing.
    let d = read(DrawingFormat::Svg, &svg(r#"<path d="M0 0 A0 0 0 0 1 10 0 L 10 10 A 5 5 0 0 1 10 10 L0 10 Z"/>"#))
        .unwrap();
    assert!((d.contours()[0].contour.area() - 100.0).abs() < 1e-9);
}

#[test]
fn svg_layers_by_group_id_or_label() {
    let text = svg(
        r#"<g id="cut" xmlns:inkscape="http://www.inkscape.org/namespaces/inkscape" inkscape:label="Cut"><rect width="5" height="5"/></g><g id="engrave"><rect x="20" width="5" height="5"/></g>"#,
    );
    for layer in ["cut", "Cut"] {
        let d = Drawing::import(
            DrawingFormat::Svg,
            &text,
            &DrawingOptions { layer: Some(layer.into()), ..Default::default() },
        )
        .unwrap();
        assert_eq!(d.contours().len(), 1);
    }
    let e =
        Drawing::import(DrawingFormat::Svg, &text, &DrawingOptions { layer: Some("x".into()), ..Default::default() })
            .unwrap_err();
    assert_eq!(e.path, "drawing.layer");
}

#[test]
fn oversized_input_is_refused_before_parsing() {
    let mut options = DrawingOptions::default();
    options.limits.max_bytes = 100;
    let e = Drawing::import(DrawingFormat::Svg, &svg(&"<g/>".repeat(100)), &options).unwrap_err();
    assert!(e.message.contains("bytes"), "{e}");
}

#[test]
fn a_spline_of_many_control_points_is_bounded() {
    let n = 30_000;
    let mut s = format!("  0\nSPLINE\n  5\n90\n  8\n0\n 70\n0\n 71\n3\n 72\n{}\n 73\n{n}\n", n + 4);
    for k in 0..n + 4 {
        s += &format!(" 40\n{}\n", k.clamp(3, n) as f64);
    }
    for k in 0..n {
        let a = k as f64 * 0.01;
        s += &format!(" 10\n{}\n 20\n{}\n 30\n0\n", 50.0 * a.cos(), 50.0 * a.sin());
    }
    let mut options = DrawingOptions::default();
    options.limits.max_vertices = 20_000;
    let started = Instant::now();
    let e = Drawing::import(DrawingFormat::Dxf, &dxf(&s), &options).unwrap_err();
    assert!(e.message.contains("SPLINE 90"), "{e}");
    assert!(started.elapsed() < HANG, "{:?}", started.elapsed());
}
