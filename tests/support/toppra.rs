//! The recorded cases of `bench/toppra/fixtures.json` (written by `bench/toppra/generate.py`):
//! a joint path, its tool positions, sample kinds, rests, cut settings and joint limits, with
//! toppra's duration and speed profile on the same input. Read by the time law's tests, its
//! benchmark and its instruction-count example.

#![allow(dead_code)]

use laserkin::solvers::JointPath;
use laserkin::timing::{CutSettings, JointRateLimits, Rest, SampleKind, Timing, TimingPath, time_optimal};
use nalgebra::Vector3;
use serde_json::Value;

/// One recorded case, ready for the time law.
pub struct Case {
    pub name: String,
    pub positions: Vec<Vector3<f64>>,
    pub joints: JointPath,
    pub kinds: Vec<SampleKind>,
    pub rests: Vec<Rest>,
    pub cut: CutSettings,
    pub limits: JointRateLimits,
    pub toppra_duration: f64,
    pub toppra_speed: Vec<f64>,
}

fn floats(v: &Value) -> Vec<f64> {
    v.as_array().unwrap().iter().map(|x| x.as_f64().unwrap()).collect()
}

fn read(name: &str, c: &Value) -> Case {
    let positions = c["positions"]
        .as_array()
        .unwrap()
        .iter()
        .map(|p| {
            let p = floats(p);
            Vector3::new(p[0], p[1], p[2])
        })
        .collect();
    let rows: Vec<Vec<f64>> = c["joints"].as_array().unwrap().iter().map(floats).collect();
    let mut joints = JointPath::with_capacity(rows[0].len(), rows.len());
    for r in &rows {
        joints.push(r);
    }
    let kinds = c["kinds"]
        .as_array()
        .unwrap()
        .iter()
        .map(|k| if k == "cut" { SampleKind::Cut } else { SampleKind::Travel })
        .collect();
    let rests = c["rests"].as_array().unwrap().iter().map(|r| Rest::corner(r.as_u64().unwrap() as usize)).collect();
    let f = |k: &str| c[k].as_f64().unwrap();
    Case {
        name: name.to_owned(),
        positions,
        kinds,
        rests,
        cut: CutSettings::new(f("feed"), f("travel_speed"), f("tool_acceleration"), 0.0).unwrap(),
        limits: JointRateLimits::new(joints.dof(), floats(&c["velocity_limits"]), floats(&c["acceleration_limits"]))
            .unwrap(),
        joints,
        toppra_duration: c["toppra"]["duration"].as_f64().unwrap(),
        toppra_speed: floats(&c["toppra"]["speed"]),
    }
}

fn document() -> Value {
    let path = format!("{}/bench/toppra/fixtures.json", env!("CARGO_MANIFEST_DIR"));
    serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap()
}

/// Every case.
pub fn cases() -> Vec<Case> {
    document()["cases"].as_object().unwrap().iter().map(|(name, c)| read(name, c)).collect()
}

/// The case called `name`.
pub fn case(name: &str) -> Case {
    let doc = document();
    read(name, doc["cases"].get(name).unwrap_or_else(|| panic!("no case {name} in bench/toppra/fixtures.json")))
}

impl Case {
    /// The case's input to the time law.
    pub fn path(&self) -> TimingPath<'_> {
        TimingPath::new(&self.positions, &self.joints, &self.kinds, &self.rests).unwrap()
    }

    /// The time law on this case.
    pub fn time(&self) -> Timing {
        time_optimal(&self.path(), &self.cut, &self.limits).unwrap()
    }
}
