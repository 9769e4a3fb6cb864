//! Helpers shared by the test binaries (`tests/robustness.rs`, `tests/api`).

/// A star-shaped polygon around (cx, cy): spoke k at angle (k + jitter)/n of a turn, radius
/// `scale·r` — distinct increasing angles, so simple whatever the radii; convex or not, either
/// winding.
pub fn star(cx: f64, cy: f64, spokes: &[(f64, f64)], scale: f64, clockwise: bool) -> Vec<[f64; 2]> {
    let n = spokes.len() as f64;
    let mut v: Vec<[f64; 2]> = spokes
        .iter()
        .enumerate()
        .map(|(k, (jitter, r))| {
            let a = (k as f64 + jitter) / n * std::f64::consts::TAU;
            [cx + scale * r * a.cos(), cy + scale * r * a.sin()]
        })
        .collect();
    if clockwise {
        v.reverse();
    }
    v
}
