//! Angle helpers that keep a joint path continuous: wrapping, unwrapping against a previous
//! configuration, and picking the closed-form branch nearest a configuration.

use std::f64::consts::{PI, TAU};

/// `angle` wrapped into (−π, π].
#[inline]
pub fn wrap_to_pi(angle: f64) -> f64 {
    // Most callers pass angles within a turn of the range (atan2 results plus an offset):
    // a comparison or one addition, not an fmod, which cost the closed form a third of its time.
    if angle > -PI && angle <= PI {
        return angle;
    }
    if angle > PI && angle <= PI + TAU {
        return angle - TAU;
    }
    if angle <= -PI && angle > -PI - TAU {
        return angle + TAU;
    }
    let mut a = angle.rem_euclid(TAU);
    if a > PI {
        a -= TAU;
    }
    a
}

/// Below this ratio t = sine/cosine, [`atan_over_t`] replaces atan2.
pub const SMALL_ANGLE_RATIO: f64 = 1e-3;

/// atan(t)/t by its series 1 − t²/3 + t⁴/5 − t⁶/7, for |t| ≤ [`SMALL_ANGLE_RATIO`] (exact to
/// t⁸/9 < 1.2e-25 there). Along a converged path the beam errors are ~1e-16 rad, and libm's
/// atan2 for them was a tenth of the closed loop's time.
#[inline]
pub fn atan_over_t(t2: f64) -> f64 {
    1.0 - t2 * (1.0 / 3.0 - t2 * (0.2 - t2 / 7.0))
}

/// atan2(s, c) for s ≥ 0: the angle between two directions from the norm of their cross
/// product and their dot product, by [`atan_over_t`] when it is small.
#[inline]
pub fn angle_from(s: f64, c: f64) -> f64 {
    if c > 0.0 && s < SMALL_ANGLE_RATIO * c {
        let t = s / c;
        t * atan_over_t(t * t)
    } else {
        s.atan2(c)
    }
}

/// `angle` plus the multiple of 2π that brings it nearest `reference`.
#[inline]
pub fn unwrap_towards(angle: f64, reference: f64) -> f64 {
    angle + TAU * ((reference - angle) / TAU).round()
}

/// Every joint of `q` unwrapped towards the same joint of `reference`.
pub fn unwrap_configuration(q: &mut [f64], reference: &[f64]) {
    for (a, r) in q.iter_mut().zip(reference) {
        *a = unwrap_towards(*a, *r);
    }
}

/// The largest per-joint difference between `a` and `b` once each difference is wrapped:
/// the joint-space distance that ignores whole turns.
pub fn wrapped_distance(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| wrap_to_pi(x - y).abs()).fold(0.0, f64::max)
}

/// Index of the configuration in `candidates` nearest `reference` by [`wrapped_distance`];
/// `None` for an empty slice.
pub fn nearest<'a, I>(candidates: I, reference: &[f64]) -> Option<usize>
where
    I: IntoIterator<Item = &'a [f64]>,
{
    candidates
        .into_iter()
        .enumerate()
        .map(|(i, q)| (i, wrapped_distance(q, reference)))
        .min_by(|a, b| a.1.total_cmp(&b.1))
        .map(|(i, _)| i)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn angle_from_matches_atan2_across_the_switch() {
        for angle in [0.0, 1e-300, 1e-16, 1e-9, 1e-5, 9.9e-4, 1.0001e-3, 0.01, 0.5, 1.5, 2.5, 3.1] {
            let (s, c) = (f64::sin(angle), f64::cos(angle));
            let want = s.atan2(c);
            assert!((angle_from(s, c) - want).abs() <= 2.0 * f64::EPSILON * want, "{angle}");
        }
    }
    use proptest::prelude::*;

    #[test]
    fn wrap_edges() {
        assert_eq!(wrap_to_pi(PI), PI);
        assert!((wrap_to_pi(-PI) - PI).abs() < 1e-15);
        assert!((wrap_to_pi(3.0 * PI + 0.1) - (-PI + 0.1)).abs() < 1e-12);
        assert_eq!(wrap_to_pi(0.25), 0.25);
    }

    #[test]
    fn nearest_picks_the_closest_modulo_turns() {
        let a = [0.0, 0.0];
        let b = [TAU + 0.1, -0.1];
        let c = [1.0, 1.0];
        let cands: Vec<&[f64]> = vec![&c, &b, &a];
        assert_eq!(nearest(cands, &[0.05, 0.0]), Some(2));
    }

    proptest! {
        #[test]
        fn unwrap_lands_within_pi_of_reference(a in -50.0f64..50.0, r in -50.0f64..50.0) {
            let u = unwrap_towards(a, r);
            prop_assert!((u - r).abs() <= PI + 1e-12);
            prop_assert!(wrap_to_pi(u - a).abs() < 1e-9);
        }

        #[test]
        fn fast_paths_agree_with_the_general_wrap(a in -20.0f64..20.0) {
            let mut general = a.rem_euclid(TAU);
            if general > PI {
                general -= TAU;
            }
            prop_assert!((wrap_to_pi(a) - general).abs() < 1e-12 || (wrap_to_pi(a) - general).abs() > TAU - 1e-12);
        }

        #[test]
        fn wrap_is_in_range_and_equivalent(a in -1e4f64..1e4) {
            let w = wrap_to_pi(a);
            prop_assert!(w > -PI && w <= PI);
            prop_assert!(((a - w) / TAU - ((a - w) / TAU).round()).abs() < 1e-9);
        }
    }
}
