//! The cutting path. The default task: a polygon in a horizontal plane, approached from above,
//! traced with the beam pointing down, and left upwards; each segment interpolated like
//! Robotics Toolbox `ctraj`.
//!
//! Real parts come as several contours with holes, true arcs and a kerf: a job of contours,
//! imported from a drawing or given as vertices, nested, offset, ordered, given leads and
//! sampled onto a sheet placed anywhere.
//!
//! - [`polygon`]: the validated polygon (simple, non-degenerate, either winding);
//! - [`trajectory`]: time scalings and the Cartesian path with time stamps; [`Move`] kinds;
//! - [`contour`]: closed contours of lines and arcs (bulges), their validation, area, length;
//! - [`drawing`]: DXF and SVG import into contours, with what was skipped;
//! - [`offset`]: the kerf offset of a contour, arcs kept as arcs;
//! - [`leads`]: lead-ins and lead-outs in the scrap;
//! - [`sampling`]: step and chord tolerance;
//! - [`job`]: the workpiece, nesting, cut order, and the job's cutting path and contour report.

pub mod contour;
pub mod drawing;
pub mod job;
pub mod leads;
pub mod offset;
pub mod polygon;
pub mod sampling;
pub mod trajectory;

pub use contour::{Contour, Vertex};
pub use job::{ContourKind, ContourReport, JobContour, JobOptions, JobSpec, Workpiece};
pub use leads::{Lead, LeadKind};
pub use polygon::Polygon;
pub use sampling::Sampling;
pub use trajectory::{
    CuttingPath, Move, MoveKind, PathParams, PathSpec, PointsPerSide, Segment, SegmentKind, TimeScaling,
};
