//! DXF import through the `dxf` crate: LINE, ARC, CIRCLE, LWPOLYLINE and POLYLINE (with
//! bulges) as true lines and arcs; ELLIPSE and SPLINE flattened within the chord tolerance.
//!
//! Entities are named by type and handle (`ARC 2F`). Arcs, circles and 2D polylines live in
//! their object coordinate system (OCS): with the extrusion direction +z it is the drawing's
//! own, with −z (a mirrored entity, common in CAD exports) x is mirrored and arcs turn the
//! other way; any other direction is not in the drawing's plane and an error. The model
//! space is read; paper space, text, dimensions, hatches, points, images and the like are
//! skipped and listed.

use std::f64::consts::{PI, TAU};

use ::dxf::entities::{Entity, EntityType};
use ::dxf::enums::Units as DxfUnits;

use super::{Collector, Drawing, DrawingOptions, Units, content_error};
use crate::error::FieldError;
use crate::path::contour::Vertex;
use crate::path::sampling::max_angle;

/// Spline degrees accepted (AutoCAD writes up to 11).
const MAX_SPLINE_DEGREE: i32 = 11;

/// Reads `content` as DXF.
pub(super) fn import(content: &str, options: &DrawingOptions) -> Result<Drawing, FieldError> {
    let drawing = ::dxf::Drawing::load(&mut content.as_bytes()).map_err(|e| match e {
        ::dxf::DxfError::UnexpectedEndOfInput => content_error(truncated(content)),
        e => content_error(format!("the DXF cannot be read: {e}")),
    })?;
    let (units, assumed) = match options.units {
        Some(u) => (u, false),
        None => from_header(drawing.header.default_drawing_units)?,
    };
    let scale = units.mm();
    let mut out = Collector::new(options);
    let mut count = 0usize;
    for e in drawing.entities() {
        count += 1;
        if count > options.limits.max_entities {
            return Err(content_error(format!(
                "the drawing has more than {} entities; at most that many are accepted",
                options.limits.max_entities
            )));
        }
        if let Some(layer) = &options.layer
            && !e.common.layer.eq_ignore_ascii_case(layer)
        {
            continue;
        }
        let name = entity_name(e);
        if e.common.is_in_paper_space {
            out.skip(name, "in paper space");
            continue;
        }
        entity(&drawing, e, name, scale, options, &mut out)?;
    }
    out.finish(units, assumed)
}

/// Where a DXF that ends too early stops: its last complete line, and the entity (or section)
/// being read, with the line its code 0 is on. The parser only says that the input ended.
fn truncated(content: &str) -> String {
    // A last line without its newline may be cut anywhere: only complete lines count.
    let complete = content.rfind('\n').map_or("", |end| &content[..end]);
    let mut lines = complete.lines().enumerate().map(|(i, l)| (i + 1, l.trim()));
    let mut last = 0usize;
    let (mut group, mut section) = (None::<(usize, &str)>, None::<(usize, &str)>);
    while let Some((i, code)) = lines.next() {
        last = i;
        let Some((j, value)) = lines.next() else { break };
        last = j;
        match code {
            "0" if value == "SECTION" => (group, section) = (None, Some((i, ""))),
            "0" => group = Some((i, value)),
            "2" if group.is_none() && section.is_some_and(|(_, name)| name.is_empty()) => {
                section = section.map(|(line, _)| (line, value));
            }
            _ => {}
        }
    }
    let inside = match (group, section) {
        (Some((line, kind)), Some((_, name))) if !name.is_empty() => {
            format!(", inside the {kind} that starts at line {line} in the {name} section")
        }
        (Some((line, kind)), _) => format!(", inside the {kind} that starts at line {line}"),
        (None, Some((line, name))) if !name.is_empty() => format!(", in the {name} section that starts at line {line}"),
        _ => String::new(),
    };
    format!(
        "the DXF cannot be read: it ends at line {last}{inside}, before the drawing is complete (a truncated file?)"
    )
}

/// The drawing's unit from `$INSUNITS`; unitless drawings are read as mm (and say so).
fn from_header(u: DxfUnits) -> Result<(Units, bool), FieldError> {
    Ok(match u {
        DxfUnits::Unitless => (Units::Millimetres, true),
        DxfUnits::Millimeters => (Units::Millimetres, false),
        DxfUnits::Centimeters => (Units::Centimetres, false),
        DxfUnits::Meters => (Units::Metres, false),
        DxfUnits::Inches => (Units::Inches, false),
        DxfUnits::Feet => (Units::Feet, false),
        DxfUnits::Microns => (Units::Micrometres, false),
        other => {
            return Err(FieldError::new(
                "drawing.units",
                format!("the drawing's unit ($INSUNITS) is {other:?}, which is not supported: give `units`"),
            ));
        }
    })
}

/// `TYPE HANDLE`, as CAD programs show them.
fn entity_name(e: &Entity) -> String {
    format!("{} {:X}", type_name(&e.specific), e.common.handle.0)
}

fn type_name(t: &EntityType) -> &'static str {
    match t {
        EntityType::Line(_) => "LINE",
        EntityType::Arc(_) => "ARC",
        EntityType::Circle(_) => "CIRCLE",
        EntityType::LwPolyline(_) => "LWPOLYLINE",
        EntityType::Polyline(_) => "POLYLINE",
        EntityType::Ellipse(_) => "ELLIPSE",
        EntityType::Spline(_) => "SPLINE",
        EntityType::Insert(_) => "INSERT",
        EntityType::Text(_) => "TEXT",
        EntityType::MText(_) => "MTEXT",
        EntityType::ArcAlignedText(_) => "ARCALIGNEDTEXT",
        EntityType::RText(_) => "RTEXT",
        EntityType::Attribute(_) => "ATTRIB",
        EntityType::AttributeDefinition(_) => "ATTDEF",
        EntityType::RotatedDimension(_)
        | EntityType::RadialDimension(_)
        | EntityType::DiameterDimension(_)
        | EntityType::AngularThreePointDimension(_)
        | EntityType::OrdinateDimension(_) => "DIMENSION",
        EntityType::Leader(_) => "LEADER",
        EntityType::Tolerance(_) => "TOLERANCE",
        EntityType::ModelPoint(_) => "POINT",
        EntityType::Image(_) => "IMAGE",
        EntityType::Wipeout(_) => "WIPEOUT",
        EntityType::Ray(_) => "RAY",
        EntityType::XLine(_) => "XLINE",
        EntityType::Face3D(_) => "3DFACE",
        EntityType::Solid3D(_) => "3DSOLID",
        EntityType::Body(_) => "BODY",
        EntityType::Region(_) => "REGION",
        EntityType::Solid(_) => "SOLID",
        EntityType::Trace(_) => "TRACE",
        EntityType::Shape(_) => "SHAPE",
        EntityType::MLine(_) => "MLINE",
        EntityType::Helix(_) => "HELIX",
        EntityType::Light(_) => "LIGHT",
        EntityType::Section(_) => "SECTION",
        EntityType::ProxyEntity(_) => "ACAD_PROXY_ENTITY",
        EntityType::OleFrame(_) | EntityType::Ole2Frame(_) => "OLEFRAME",
        EntityType::DgnUnderlay(_) | EntityType::DwfUnderlay(_) | EntityType::PdfUnderlay(_) => "UNDERLAY",
        EntityType::Seqend(_) => "SEQEND",
        EntityType::Vertex(_) => "VERTEX",
    }
}

/// Why an entity is skipped by design, or `None` when it is geometry.
fn skipped_by_design(t: &EntityType) -> Option<&'static str> {
    Some(match t {
        EntityType::Text(_) | EntityType::MText(_) | EntityType::ArcAlignedText(_) | EntityType::RText(_) => "text",
        EntityType::Attribute(_) | EntityType::AttributeDefinition(_) => "a block attribute",
        EntityType::RotatedDimension(_)
        | EntityType::RadialDimension(_)
        | EntityType::DiameterDimension(_)
        | EntityType::AngularThreePointDimension(_)
        | EntityType::OrdinateDimension(_)
        | EntityType::Leader(_)
        | EntityType::Tolerance(_) => "an annotation",
        EntityType::ModelPoint(_) => "a point",
        EntityType::Image(_) | EntityType::Wipeout(_) => "an image",
        EntityType::Ray(_) | EntityType::XLine(_) => "a construction line",
        EntityType::Light(_) | EntityType::Section(_) => "not geometry",
        EntityType::OleFrame(_)
        | EntityType::Ole2Frame(_)
        | EntityType::DgnUnderlay(_)
        | EntityType::DwfUnderlay(_)
        | EntityType::PdfUnderlay(_) => "an embedded object",
        EntityType::Seqend(_) | EntityType::Vertex(_) => "part of a polyline",
        _ => return None,
    })
}

/// Whether an entity type is geometry this importer cuts.
fn is_cuttable(t: &EntityType) -> bool {
    matches!(
        t,
        EntityType::Line(_)
            | EntityType::Arc(_)
            | EntityType::Circle(_)
            | EntityType::LwPolyline(_)
            | EntityType::Polyline(_)
            | EntityType::Ellipse(_)
            | EntityType::Spline(_)
            | EntityType::Insert(_)
    )
}

/// The OCS of an extrusion direction: +1 for the drawing's own, −1 for x mirrored.
fn ocs(normal: &::dxf::Vector, name: &str) -> Result<f64, FieldError> {
    let n = (normal.x * normal.x + normal.y * normal.y + normal.z * normal.z).sqrt();
    if !n.is_finite() || n == 0.0 {
        return Err(content_error(format!("{name}: its extrusion direction is not a direction")));
    }
    let (x, y, z) = (normal.x / n, normal.y / n, normal.z / n);
    if x.abs() < 1e-9 && y.abs() < 1e-9 {
        return Ok(z.signum());
    }
    Err(content_error(format!(
        "{name}: not in the drawing's xy plane (extrusion direction ({x:.4}, {y:.4}, {z:.4})); a sheet part lies in xy"
    )))
}

/// Checks a set of z coordinates for a common plane (a 2D part drawn at some elevation).
fn planar(zs: impl IntoIterator<Item = f64>, name: &str) -> Result<(), FieldError> {
    let zs: Vec<f64> = zs.into_iter().collect();
    let (lo, hi) = zs.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), z| (l.min(*z), h.max(*z)));
    if !zs.is_empty() && hi - lo > 1e-9 * (1.0 + lo.abs().max(hi.abs())) {
        return Err(content_error(format!("{name}: not flat (z from {lo} to {hi}); a sheet part lies in a plane")));
    }
    Ok(())
}

fn entity(
    drawing: &::dxf::Drawing,
    e: &Entity,
    name: String,
    scale: f64,
    options: &DrawingOptions,
    out: &mut Collector,
) -> Result<(), FieldError> {
    let tol = options.chord_tolerance / scale;
    match &e.specific {
        EntityType::Line(l) => {
            planar([l.p1.z, l.p2.z], &name)?;
            let v = vec![
                Vertex::new(l.p1.x * scale, l.p1.y * scale, 0.0),
                Vertex::new(l.p2.x * scale, l.p2.y * scale, 0.0),
            ];
            out.add(v, false, name)
        }
        EntityType::Arc(a) => {
            let m = ocs(&a.normal, &name)?;
            let sweep = (a.end_angle - a.start_angle).rem_euclid(360.0);
            if !(a.radius.is_finite() && a.radius > 0.0) {
                return Err(content_error(format!("{name}: the radius must be positive, got {}", a.radius)));
            }
            if !sweep.is_finite() || sweep < 1e-9 {
                return Err(content_error(format!("{name}: the arc has no length (start and end angle equal)")));
            }
            let v = arc_vertices([a.center.x, a.center.y], a.radius, a.start_angle.to_radians(), sweep.to_radians());
            out.add(to_wcs(v, m, scale), false, name)
        }
        EntityType::Circle(c) => {
            let m = ocs(&c.normal, &name)?;
            if !(c.radius.is_finite() && c.radius > 0.0) {
                return Err(content_error(format!("{name}: the radius must be positive, got {}", c.radius)));
            }
            let (x, y, r) = (c.center.x, c.center.y, c.radius);
            out.add(to_wcs(vec![Vertex::new(x + r, y, 1.0), Vertex::new(x - r, y, 1.0)], m, scale), true, name)
        }
        EntityType::LwPolyline(p) => {
            let m = ocs(&p.extrusion_direction, &name)?;
            let v: Vec<Vertex> = p.vertices.iter().map(|v| Vertex::new(v.x, v.y, v.bulge)).collect();
            if v.len() < 2 {
                return Err(content_error(format!("{name}: a polyline needs at least 2 vertices, got {}", v.len())));
            }
            out.add(to_wcs(v, m, scale), p.is_closed(), name)
        }
        EntityType::Polyline(p) => polyline(p, name, scale, out),
        EntityType::Ellipse(el) => ellipse(el, name, scale, tol, options, out),
        EntityType::Spline(s) => spline(s, name, scale, tol, options, out),
        EntityType::Insert(i) => {
            let block = drawing.blocks().find(|b| b.name.eq_ignore_ascii_case(&i.name));
            let has_geometry = block.is_some_and(|b| b.entities.iter().any(|e| is_cuttable(&e.specific)));
            if has_geometry {
                return Err(content_error(format!(
                    "{name}: an insert of block {:?}, which holds geometry; blocks are not expanded — explode it in the CAD program",
                    i.name
                )));
            }
            out.skip(name, "an insert of a block with nothing to cut");
            Ok(())
        }
        other => match skipped_by_design(other) {
            Some(reason) => {
                out.skip(name, reason);
                Ok(())
            }
            None => Err(content_error(format!(
                "{name}: a {} cannot be cut (only lines, arcs, circles, polylines, ellipses and splines are)",
                type_name(other)
            ))),
        },
    }
}

/// An arc from `start` (rad) over `sweep` (rad, > 0, counter-clockwise) as an open chain of
/// at most 180° arcs.
fn arc_vertices(c: [f64; 2], r: f64, start: f64, sweep: f64) -> Vec<Vertex> {
    let parts = if sweep > PI + 1e-12 { 2 } else { 1 };
    let each = sweep / parts as f64;
    let b = (each / 4.0).tan();
    let at = |a: f64| [c[0] + r * a.cos(), c[1] + r * a.sin()];
    let mut v: Vec<Vertex> = (0..parts)
        .map(|k| {
            let p = at(start + each * k as f64);
            Vertex::new(p[0], p[1], b)
        })
        .collect();
    let end = at(start + sweep);
    v.push(Vertex::new(end[0], end[1], 0.0));
    v
}

/// OCS vertices to the drawing's coordinates in mm: x mirrored (and arcs reversed) when the
/// extrusion is −z.
fn to_wcs(v: Vec<Vertex>, mirror: f64, scale: f64) -> Vec<Vertex> {
    v.into_iter().map(|p| Vertex::new(mirror * p.x * scale, p.y * scale, mirror * p.bulge)).collect()
}

fn polyline(p: &::dxf::entities::Polyline, name: String, scale: f64, out: &mut Collector) -> Result<(), FieldError> {
    // Flags (DXF reference, POLYLINE group 70): 1 closed, 8 3D polyline, 16 3D polygon mesh,
    // 64 polyface mesh; vertex flag 16: a spline frame control point (not on the curve).
    if p.flags & (16 | 64) != 0 {
        return Err(content_error(format!("{name}: a 3D mesh cannot be cut")));
    }
    let is_3d = p.flags & 8 != 0;
    let mirror = if is_3d { 1.0 } else { ocs(&p.normal, &name)? };
    let vertices: Vec<&::dxf::entities::Vertex> = p.vertices().filter(|v| v.flags & 16 == 0).collect();
    if vertices.len() < 2 {
        return Err(content_error(format!("{name}: a polyline needs at least 2 vertices, got {}", vertices.len())));
    }
    if is_3d {
        planar(vertices.iter().map(|v| v.location.z), &name)?;
    }
    let v: Vec<Vertex> =
        vertices.iter().map(|v| Vertex::new(v.location.x, v.location.y, if is_3d { 0.0 } else { v.bulge })).collect();
    out.add(to_wcs(v, mirror, scale), p.flags & 1 != 0, name)
}

fn ellipse(
    el: &::dxf::entities::Ellipse,
    name: String,
    scale: f64,
    tol: f64,
    options: &DrawingOptions,
    out: &mut Collector,
) -> Result<(), FieldError> {
    let n = &el.normal;
    ocs(n, &name)?;
    let nz = n.z.signum();
    let (mx, my) = (el.major_axis.x, el.major_axis.y);
    let a = mx.hypot(my);
    let k = el.minor_axis_ratio;
    if !(a.is_finite() && a > 0.0 && k.is_finite() && k > 0.0 && k <= 1.0 + 1e-9) {
        return Err(content_error(format!(
            "{name}: the axes must be positive with a minor/major ratio in (0, 1], got major {a}, ratio {k}"
        )));
    }
    // The minor axis is normal × major, times the ratio: (−my, mx) for +z, (my, −mx) for −z.
    let (nx, ny) = (-my * nz * k, mx * nz * k);
    let (t0, t1) = (el.start_parameter, el.end_parameter);
    if !(t0.is_finite() && t1.is_finite()) {
        return Err(content_error(format!("{name}: its parameters are not finite")));
    }
    let mut sweep = (t1 - t0).rem_euclid(TAU);
    let full = sweep < 1e-9 || (TAU - sweep) < 1e-9;
    if full {
        sweep = TAU;
    }
    let (cx, cy) = (el.center.x, el.center.y);
    let at = |t: f64| {
        Vertex::new((cx + mx * t.cos() + nx * t.sin()) * scale, (cy + my * t.cos() + ny * t.sin()) * scale, 0.0)
    };
    if (k - 1.0).abs() < 1e-12 {
        // A circle or circular arc drawn as an ellipse: keep it a true arc. Its point at
        // parameter t lies at angle atan2(major) + t about the normal, so for −z the arc runs
        // clockwise: the same points as a counter-clockwise arc ending where it starts.
        let start = my.atan2(mx) + nz * t0;
        let from = if nz > 0.0 { start } else { start - sweep };
        let mut v = to_wcs(arc_vertices([cx, cy], a, from, sweep), 1.0, scale);
        if full {
            v.pop();
        }
        return out.add(v, full, name);
    }
    // Flatten: the curve's radius of curvature is at least b²/a and its speed at most a, so
    // parameter steps of ρ·Δθ/a keep every chord within the tolerance of a circle of radius ρ,
    // which bounds the deviation of any curve whose curvature is at most 1/ρ.
    let b = a * k;
    let rho = b * b / a;
    let dt = rho * max_angle(rho, tol) / a;
    let steps = (sweep / dt).ceil();
    if steps.is_nan() || steps >= options.limits.max_vertices as f64 {
        return Err(content_error(format!(
            "{name}: flattening it within the chord tolerance takes more than {} vertices",
            options.limits.max_vertices
        )));
    }
    let steps = (steps as usize).max(4);
    let count = if full { steps } else { steps + 1 };
    let v: Vec<Vertex> = (0..count).map(|i| at(t0 + sweep * i as f64 / steps as f64)).collect();
    out.add(v, full, name)
}

fn spline(
    s: &::dxf::entities::Spline,
    name: String,
    scale: f64,
    tol: f64,
    options: &DrawingOptions,
    out: &mut Collector,
) -> Result<(), FieldError> {
    let p = s.degree_of_curve;
    let ctrl = &s.control_points;
    if ctrl.is_empty() {
        return Err(content_error(format!(
            "{name}: a spline given by fit points only is not read; save it with control points"
        )));
    }
    if !(1..=MAX_SPLINE_DEGREE).contains(&p) {
        return Err(content_error(format!("{name}: the degree must be 1 to {MAX_SPLINE_DEGREE}, got {p}")));
    }
    let p = p as usize;
    let knots = &s.knot_values;
    if ctrl.len() > options.limits.max_vertices {
        return Err(content_error(format!(
            "{name}: {} control points; at most {} are accepted",
            ctrl.len(),
            options.limits.max_vertices
        )));
    }
    if ctrl.len() <= p || knots.len() != ctrl.len() + p + 1 {
        return Err(content_error(format!(
            "{name}: {} control points of degree {p} need {} knots, got {}",
            ctrl.len(),
            ctrl.len() + p + 1,
            knots.len()
        )));
    }
    if knots.iter().any(|k| !k.is_finite()) || knots.windows(2).any(|w| w[1] < w[0]) {
        return Err(content_error(format!("{name}: the knots must be finite and non-decreasing")));
    }
    let weights: Vec<f64> =
        if s.weight_values.len() == ctrl.len() { s.weight_values.clone() } else { vec![1.0; ctrl.len()] };
    if weights.iter().any(|w| !(w.is_finite() && *w > 0.0)) {
        return Err(content_error(format!("{name}: the weights must be positive")));
    }
    planar(ctrl.iter().map(|c| c.z), &name)?;
    let pts: Vec<[f64; 2]> = ctrl.iter().map(|c| [c.x, c.y]).collect();
    if pts.iter().flatten().any(|c| !c.is_finite() || c.abs() * scale > crate::path::polygon::MAX_COORDINATE) {
        return Err(content_error(format!("{name}: a control point is out of range")));
    }
    let curve = Nurbs { degree: p, knots, points: &pts, weights: &weights };
    let (lo, hi) = (knots[p], knots[ctrl.len()]);
    if hi <= lo {
        return Err(content_error(format!("{name}: the spline has no length (its knot range is empty)")));
    }
    let mut v = vec![curve.at(lo)];
    let budget = options.limits.max_vertices;
    // Each knot span is a polynomial (rational) piece: subdivided into 4 and then halved
    // where a probe at a quarter, the middle or three quarters strays from the chord.
    let mut spans: Vec<(f64, f64)> = Vec::new();
    for w in knots[p..=ctrl.len()].windows(2) {
        if w[1] > w[0] {
            for q in 0..4 {
                spans.push((w[0] + (w[1] - w[0]) * q as f64 / 4.0, w[0] + (w[1] - w[0]) * (q + 1) as f64 / 4.0));
            }
        }
    }
    for (a, b) in spans {
        flatten_span(&curve, a, b, tol, 0, &mut v, budget).map_err(|_| {
            content_error(format!("{name}: flattening it within the chord tolerance takes more than {budget} vertices"))
        })?;
    }
    let closed = s.flags & 1 != 0 || {
        let (f, l) = (v[0], v[v.len() - 1]);
        (f[0] - l[0]).hypot(f[1] - l[1]) * scale <= options.join_tolerance
    };
    if closed && v.len() > 1 {
        let (f, l) = (v[0], v[v.len() - 1]);
        if (f[0] - l[0]).hypot(f[1] - l[1]) * scale <= options.join_tolerance {
            v.pop();
        }
    }
    out.add(v.into_iter().map(|q| Vertex::new(q[0] * scale, q[1] * scale, 0.0)).collect(), closed, name)
}

/// A rational B-spline in the plane.
struct Nurbs<'a> {
    degree: usize,
    knots: &'a [f64],
    points: &'a [[f64; 2]],
    weights: &'a [f64],
}

impl Nurbs<'_> {
    /// The point at parameter t (de Boor's algorithm in homogeneous coordinates).
    fn at(&self, t: f64) -> [f64; 2] {
        let p = self.degree;
        let n = self.points.len();
        // The span k with knots[k] ≤ t < knots[k+1], within [p, n − 1] (binary search: a
        // spline may have many control points).
        let k = (p + self.knots[p + 1..n].partition_point(|&u| u <= t)).min(n - 1);
        let mut d: Vec<[f64; 3]> = (0..=p)
            .map(|j| {
                let i = k - p + j;
                let w = self.weights[i];
                [self.points[i][0] * w, self.points[i][1] * w, w]
            })
            .collect();
        for r in 1..=p {
            for j in (r..=p).rev() {
                let i = k - p + j;
                let denom = self.knots[i + p + 1 - r] - self.knots[i];
                let alpha = if denom > 0.0 { (t - self.knots[i]) / denom } else { 0.0 };
                let prev = d[j - 1];
                for (c, p) in d[j].iter_mut().zip(prev) {
                    *c = (1.0 - alpha) * p + alpha * *c;
                }
            }
        }
        [d[p][0] / d[p][2], d[p][1] / d[p][2]]
    }
}

/// Appends the samples of (a, b] of the curve, halving until the probes are within `tol`.
fn flatten_span(
    curve: &Nurbs,
    a: f64,
    b: f64,
    tol: f64,
    depth: u32,
    out: &mut Vec<[f64; 2]>,
    budget: usize,
) -> Result<(), ()> {
    let (pa, pb) = (curve.at(a), curve.at(b));
    let off = |q: [f64; 2]| {
        let (dx, dy) = (pb[0] - pa[0], pb[1] - pa[1]);
        let l = dx.hypot(dy);
        if l == 0.0 {
            (q[0] - pa[0]).hypot(q[1] - pa[1])
        } else {
            ((q[0] - pa[0]) * dy - (q[1] - pa[1]) * dx).abs() / l
        }
    };
    let straight = [0.25, 0.5, 0.75].iter().all(|f| off(curve.at(a + (b - a) * f)) <= tol);
    if straight || depth >= 24 {
        if out.len() >= budget {
            return Err(());
        }
        out.push(pb);
        return Ok(());
    }
    let m = 0.5 * (a + b);
    flatten_span(curve, a, m, tol, depth + 1, out, budget)?;
    flatten_span(curve, m, b, tol, depth + 1, out, budget)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::path::contour::half_bulge;

    #[test]
    fn arcs_over_180_degrees_are_split_in_two() {
        let v = arc_vertices([0.0, 0.0], 2.0, 0.0, 1.5 * PI);
        assert_eq!(v.len(), 3);
        assert!((v[0].bulge - (1.5 * PI / 8.0).tan()).abs() < 1e-15);
        assert!((v[2].x).abs() < 1e-15 && (v[2].y + 2.0).abs() < 1e-15);
        assert!((half_bulge(1.0) - (PI / 8.0).tan()).abs() < 1e-15);
    }

    #[test]
    fn a_clamped_quadratic_nurbs_with_weights_is_a_circular_arc() {
        // The standard rational quadratic quarter circle: weights 1, √2/2, 1.
        let pts = [[1.0, 0.0], [1.0, 1.0], [0.0, 1.0]];
        let w = [1.0, 0.5f64.sqrt(), 1.0];
        let knots = [0.0, 0.0, 0.0, 1.0, 1.0, 1.0];
        let c = Nurbs { degree: 2, knots: &knots, points: &pts, weights: &w };
        for k in 0..=20 {
            let p = c.at(k as f64 / 20.0);
            assert!((p[0].hypot(p[1]) - 1.0).abs() < 1e-15, "{p:?}");
        }
        let mut out = vec![c.at(0.0)];
        for q in 0..4 {
            flatten_span(&c, q as f64 / 4.0, (q + 1) as f64 / 4.0, 1e-4, 0, &mut out, 10_000).unwrap();
        }
        for pair in out.windows(2) {
            let m = [(pair[0][0] + pair[1][0]) / 2.0, (pair[0][1] + pair[1][1]) / 2.0];
            assert!(1.0 - m[0].hypot(m[1]) <= 1e-4 * 1.0001);
        }
    }
}
