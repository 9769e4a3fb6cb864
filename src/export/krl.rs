//! A KUKA program (KRL `.src`) of the joint path as axis-spline points: a `PTP` to the first
//! row, then `PTP_SPLINE … ENDSPLINE` blocks of one `SPTP` per row, each with the axis
//! velocities the row's interval needs as `$VEL_AXIS` percentages; the laser switched on an
//! output between blocks, a `WAIT SEC` for each dwell, and the laser power on an analog output
//! following the path speed.
//!
//! A starting point to adapt to the cell, not a program to run unread:
//! - the model's joint i is axis Ai, in degrees, with the same zero and sign (check against
//!   the robot's axis conventions);
//! - `$VEL_AXIS[i] = 100` is taken to be the velocity limit the trajectory was timed with: the
//!   percentage for an interval is 100·|Δq|/(Δt·v_max), rounded up, 1 to 100. The controller
//!   plans each spline itself (its own acceleration and jerk limits), so the times are
//!   approximate;
//! - a spline block does not switch outputs between its points here: the laser's on/off and
//!   each dwell split the blocks, and the robot stops where a block ends (the time law has the
//!   tool at rest at pierces and at sharp corners, where the laser switches on the default
//!   path);
//! - the power: `ANOUT ON` writes factor·`$VEL_ACT` (the path speed in m/s) to the analog
//!   output cyclically, with factor = 1000/feed and the floor `min_power` as its `MINIMUM`:
//!   the controller's own speed sets the power, as the time law's speed/feed does.

use std::fmt::Write;

use super::{ExportError, Trajectory};
use crate::error::FieldError;

/// The most axes written (A1–A6; external axes would need the cell's configuration).
pub const MAX_AXES: usize = 6;

/// Outputs and speeds of the program, as given; [`KrlOptions::new`] checks them.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct KrlSettings {
    /// `$OUT` index switching the laser.
    pub laser_output: u16,
    /// `$ANOUT` index carrying the power.
    pub power_output: u8,
    /// `$VEL_AXIS`/`$ACC_AXIS` of the approach PTP, percent.
    pub approach_percent: u8,
}

/// [`KrlSettings`] that passed their checks. Error paths are relative to the export object
/// (`krl.laser_output`).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct KrlOptions(KrlSettings);

impl Default for KrlSettings {
    /// Laser on `$OUT[1]`, power on `$ANOUT[1]`, the approach `PTP` at 20 % axis velocity.
    fn default() -> Self {
        Self { laser_output: 1, power_output: 1, approach_percent: 20 }
    }
}

impl KrlOptions {
    /// `laser_output` a digital output 1–4096, `power_output` an analog output 1–32,
    /// `approach_percent` the axis velocity of the approach `PTP`, 1–100.
    pub fn new(settings: KrlSettings) -> Result<Self, FieldError> {
        let KrlSettings { laser_output, power_output, approach_percent } = settings;
        if !(1..=4096).contains(&laser_output) {
            return Err(FieldError::new("krl.laser_output", "a digital output, 1 to 4096"));
        }
        if !(1..=32).contains(&power_output) {
            return Err(FieldError::new("krl.power_output", "an analog output, 1 to 32"));
        }
        if !(1..=100).contains(&approach_percent) {
            return Err(FieldError::new("krl.approach_percent", "a percentage, 1 to 100"));
        }
        Ok(Self(settings))
    }

    /// The settings.
    pub fn settings(&self) -> &KrlSettings {
        &self.0
    }
}

/// An axis value in degrees as written (six decimals).
pub fn degrees(rad: f64) -> String {
    format!("{:.6}", rad.to_degrees())
}

fn axes(q: &[f64]) -> String {
    let v: Vec<String> = q.iter().enumerate().map(|(i, x)| format!("A{} {}", i + 1, degrees(*x))).collect();
    format!("{{{}}}", v.join(", "))
}

/// The `$VEL_AXIS` percentage for moving `dq` rad in `dt` s with the limit `v_max`.
pub fn percent(dq: f64, dt: f64, v_max: f64) -> u8 {
    (100.0 * dq.abs() / (dt * v_max)).ceil().clamp(1.0, 100.0) as u8
}

/// The program.
pub fn write(trajectory: &Trajectory, options: &KrlOptions) -> Result<String, ExportError> {
    let dof = trajectory.dof();
    if dof > MAX_AXES {
        return Err(ExportError::Unsupported {
            format: "krl",
            message: format!("{dof} joints; this export writes the axes A1 to A{MAX_AXES}"),
        });
    }
    let o = options.settings();
    let mut out = String::with_capacity(trajectory.len() * (24 + 36 * dof) + 2048);
    let w = &mut out;
    let vmax = trajectory.velocity_limits();
    writeln!(w, "&ACCESS RVP\n&REL 1\nDEF laserkin_program( )").expect("writing to a String");
    writeln!(
        w,
        "; laserkin: {} points, {:.6} s planned. A starting point to adapt to the cell:",
        trajectory.len(),
        trajectory.duration()
    )
    .expect("writing to a String");
    writeln!(w, "; axis Ai is the model's joint i in degrees (same zero and sign); $VEL_AXIS 100 % is the")
        .expect("writing to a String");
    writeln!(
        w,
        "; velocity limit the path was timed with; laser on $OUT[{}], power on $ANOUT[{}].",
        o.laser_output, o.power_output
    )
    .expect("writing to a String");
    writeln!(w, "SIGNAL LASER_POWER $ANOUT[{}]", o.power_output).expect("writing to a String");
    writeln!(w, "$ADVANCE = 3\n$OUT[{}] = FALSE", o.laser_output).expect("writing to a String");
    for i in 1..=dof {
        writeln!(w, "$VEL_AXIS[{i}] = {}\n$ACC_AXIS[{i}] = {}", o.approach_percent, o.approach_percent)
            .expect("writing to a String");
    }
    let first = trajectory.row(0);
    writeln!(w, "PTP {}", axes(first.position)).expect("writing to a String");
    for i in 1..=dof {
        writeln!(w, "$ACC_AXIS[{i}] = 100").expect("writing to a String");
    }
    writeln!(
        w,
        "ANOUT ON LASER_POWER = {:.6} * $VEL_ACT MINIMUM = {:.4} MAXIMUM = 1.0",
        1000.0 / trajectory.feed(),
        trajectory.min_power()
    )
    .expect("writing to a String");
    let mut laser = false;
    let mut in_block = false;
    for r in 1..trajectory.len() {
        let (prev, row) = (trajectory.row(r - 1), trajectory.row(r));
        let dt = row.time - prev.time;
        // The laser state during the interval is that of its first row.
        if prev.laser_on != laser {
            if in_block {
                writeln!(w, "ENDSPLINE").expect("writing to a String");
                in_block = false;
            }
            writeln!(w, "$OUT[{}] = {}", o.laser_output, if prev.laser_on { "TRUE" } else { "FALSE" })
                .expect("writing to a String");
            laser = prev.laser_on;
        }
        if row.position == prev.position {
            // A dwell (or a stop in place): wait, outside any block.
            if in_block {
                writeln!(w, "ENDSPLINE").expect("writing to a String");
                in_block = false;
            }
            writeln!(w, "WAIT SEC {dt:.3}").expect("writing to a String");
            continue;
        }
        if !in_block {
            writeln!(w, "PTP_SPLINE").expect("writing to a String");
            in_block = true;
        }
        let vel: Vec<String> = (0..dof)
            .map(|j| format!("$VEL_AXIS[{}] = {}", j + 1, percent(row.position[j] - prev.position[j], dt, vmax[j])))
            .collect();
        writeln!(w, "  SPTP {} WITH {}", axes(row.position), vel.join(", ")).expect("writing to a String");
    }
    if in_block {
        writeln!(w, "ENDSPLINE").expect("writing to a String");
    }
    writeln!(w, "$OUT[{}] = FALSE\nANOUT OFF LASER_POWER\nEND", o.laser_output).expect("writing to a String");
    Ok(out)
}
