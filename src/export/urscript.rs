//! A Universal Robots program (URScript) that plays the trajectory: a `movej` to the first
//! row, then one `servoj` per controller period — the trajectory resampled at the period
//! ([`Trajectory::sample`]) — with the laser switched on a standard digital output and its
//! power on a standard analog output, then `stopj` and the laser off.
//!
//! `servoj(q, a, v, t, lookahead_time, gain)` moves to q within t seconds (a and v are unused
//! by the controller); target k is the trajectory at k·period and is sent at (k−1)·period, so
//! the outputs written just before it hold the laser state of (k−1)·period. A starting point
//! to adapt to the cell: the model's joint i is the arm's joint i (base, shoulder, elbow,
//! wrist 1–3) with the same zero and sign, values in rad; check the outputs' wiring (the
//! analog output's range as current or voltage is set on the controller).

use std::fmt::Write;

use super::{ExportError, Trajectory};
use crate::error::FieldError;

/// How the program drives the arm and the laser, as given; [`UrScriptOptions::new`] checks it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct UrScriptSettings {
    /// Controller period, one servoj per period, s.
    pub period: f64,
    /// servoj's look-ahead (smoothing), s.
    pub lookahead_time: f64,
    /// servoj's proportional gain.
    pub gain: f64,
    /// Standard digital output switching the laser.
    pub laser_output: u8,
    /// Standard analog output carrying the power.
    pub power_output: u8,
    /// Joint speed of the approach movej, rad/s.
    pub approach_speed: f64,
    /// Joint acceleration of the approach movej (and the final stopj), rad/s².
    pub approach_acceleration: f64,
}

/// [`UrScriptSettings`] that passed their checks. Error paths are relative to the export
/// object (`urscript.period`).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct UrScriptOptions(UrScriptSettings);

impl Default for UrScriptSettings {
    /// 8 ms (the CB3 controller's period; e-Series runs at 2 ms), lookahead 0.1 s, gain 300,
    /// laser on digital output 0, power on analog output 0, the approach `movej` at 0.5 rad/s
    /// and 1 rad/s².
    fn default() -> Self {
        Self {
            period: 0.008,
            lookahead_time: 0.1,
            gain: 300.0,
            laser_output: 0,
            power_output: 0,
            approach_speed: 0.5,
            approach_acceleration: 1.0,
        }
    }
}

impl UrScriptOptions {
    /// `period` in [0.002, 0.1] s, `lookahead_time` in [0.03, 0.2] s and `gain` in [100, 2000]
    /// (the ranges servoj accepts), `laser_output` a standard digital output 0–7,
    /// `power_output` a standard analog output 0–1, the approach speed (rad/s) and acceleration
    /// (rad/s²) positive and at most π and 40.
    pub fn new(settings: UrScriptSettings) -> Result<Self, FieldError> {
        let UrScriptSettings {
            period,
            lookahead_time,
            gain,
            laser_output,
            power_output,
            approach_speed,
            approach_acceleration,
        } = settings;
        let within = |name: &str, v: f64, lo: f64, hi: f64| {
            if v.is_finite() && (lo..=hi).contains(&v) {
                Ok(())
            } else {
                Err(FieldError::new(format!("urscript.{name}"), format!("must be in [{lo}, {hi}]")))
            }
        };
        within("period", period, 0.002, 0.1)?;
        within("lookahead_time", lookahead_time, 0.03, 0.2)?;
        within("gain", gain, 100.0, 2000.0)?;
        within("approach_speed", approach_speed, 1e-3, std::f64::consts::PI)?;
        within("approach_acceleration", approach_acceleration, 1e-3, 40.0)?;
        if laser_output > 7 {
            return Err(FieldError::new("urscript.laser_output", "a standard digital output, 0 to 7"));
        }
        if power_output > 1 {
            return Err(FieldError::new("urscript.power_output", "a standard analog output, 0 or 1"));
        }
        Ok(Self(settings))
    }

    /// The settings.
    pub fn settings(&self) -> &UrScriptSettings {
        &self.0
    }

    /// The controller period, s.
    pub fn period(&self) -> f64 {
        self.0.period
    }
}

/// The laser power as written (four decimals: the analog output's resolution is coarser).
pub fn power_text(power: f64) -> String {
    format!("{power:.4}")
}

/// The number of servoj targets: the first at one period, the last at or after the end.
pub fn target_count(duration: f64, period: f64) -> usize {
    ((duration / period) - 1e-9).ceil().max(1.0) as usize
}

fn joints(q: &[f64]) -> String {
    let v: Vec<String> = q.iter().map(|x| format!("{x:.9}")).collect();
    format!("[{}]", v.join(", "))
}

/// The program.
pub fn write(trajectory: &Trajectory, options: &UrScriptOptions) -> Result<String, ExportError> {
    let dof = trajectory.dof();
    if dof != 6 {
        return Err(ExportError::Unsupported {
            format: "urscript",
            message: format!("a Universal Robots arm has 6 joints, this trajectory {dof}"),
        });
    }
    let o = options.settings();
    let period = o.period;
    let duration = trajectory.duration();
    let targets = target_count(duration, period);
    let mut out = String::with_capacity(targets * 96 + 1024);
    let w = &mut out;
    let mut q = vec![0.0; dof];
    writeln!(w, "def laserkin_program():").expect("writing to a String");
    writeln!(
        w,
        "  # laserkin: {targets} servoj targets every {period} s, {duration:.6} s planned; joint values in rad."
    )
    .expect("writing to a String");
    writeln!(
        w,
        "  # A starting point: the model's joint i is the arm's joint i (same zero and sign); laser on standard digital output {}, power on standard analog output {}.",
        o.laser_output, o.power_output
    )
    .expect("writing to a String");
    writeln!(w, "  set_standard_digital_out({}, False)", o.laser_output).expect("writing to a String");
    writeln!(w, "  set_standard_analog_out({}, 0.0000)", o.power_output).expect("writing to a String");
    trajectory.sample(0.0, &mut q);
    writeln!(w, "  movej({}, a={}, v={})", joints(&q), o.approach_acceleration, o.approach_speed)
        .expect("writing to a String");
    let (mut on, mut power) = (false, power_text(0.0));
    for k in 1..=targets {
        // The outputs for the period that starts now, at (k − 1)·period.
        let row = trajectory.row((trajectory.row_at((k - 1) as f64 * period)).min(trajectory.len() - 1));
        let (row_on, row_power) = (row.laser_on, power_text(if row.laser_on { row.power } else { 0.0 }));
        if row_power != power {
            writeln!(w, "  set_standard_analog_out({}, {row_power})", o.power_output).expect("writing to a String");
            power = row_power;
        }
        if row_on != on {
            let state = if row_on { "True" } else { "False" };
            writeln!(w, "  set_standard_digital_out({}, {state})", o.laser_output).expect("writing to a String");
            on = row_on;
        }
        trajectory.sample((k as f64 * period).min(duration), &mut q);
        writeln!(w, "  servoj({}, 0, 0, {period}, {}, {})", joints(&q), o.lookahead_time, o.gain)
            .expect("writing to a String");
    }
    writeln!(w, "  stopj({})", o.approach_acceleration).expect("writing to a String");
    writeln!(w, "  set_standard_digital_out({}, False)", o.laser_output).expect("writing to a String");
    writeln!(w, "  set_standard_analog_out({}, 0.0000)", o.power_output).expect("writing to a String");
    writeln!(w, "end").expect("writing to a String");
    Ok(out)
}
