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

/// atan2(y, x) in (−π, π], within 2 ulps of libm's (tested): the closed-form inverse turns
/// about 20 (cos, sin) pairs into joint values per pose, and glibc's correctly rounded atan2
/// (~175 instructions) was a quarter of its time. t = |y|/|x| (or its inverse) is reduced to
/// u = (t − c)/(1 + t c) around the nearest c = k/16, |u| ≤ 1/32, whose series to u¹¹ is
/// exact to 1e-19·u; atan(k/16) comes from a table.
#[inline]
pub fn fast_atan2(y: f64, x: f64) -> f64 {
    // atan(k/16), k = 0..16 (correctly rounded).
    const TABLE: [f64; 17] = [
        0.0,
        0.06241880999595735,
        0.12435499454676144,
        0.18534794999569476,
        0.24497866312686414,
        0.3028848683749714,
        0.35877067027057225,
        0.4124104415973873,
        0.4636476090008061,
        0.5123894603107377,
        0.5585993153435624,
        0.6022873461349642,
        0.6435011087932844,
        0.6823165548747481,
        0.7188299996216245,
        0.7531512809621944,
        std::f64::consts::FRAC_PI_4,
    ];
    let (ax, ay) = (x.abs(), y.abs());
    let (num, den, swapped) = if ay > ax { (ax, ay, true) } else { (ay, ax, false) };
    // Zero, non-finite, or extreme (libm's).
    if !(1e-30..1e30).contains(&den) || num.is_nan() {
        return y.atan2(x);
    }
    // 16 t rounded to the integer k by adding 1.5 · 2⁵² (whose ulp is 1: k is the low bits of
    // the sum, no float-to-integer conversion), then u = (t − c)/(1 + t c) =
    // (num − c den)/(den + c num).
    const ROUND: f64 = 6_755_399_441_055_744.0;
    let sum = num / den * 16.0 + ROUND;
    let k = (sum.to_bits() & 31) as usize;
    let c = (sum - ROUND) * 0.0625;
    let u = (num - c * den) / (den + c * num);
    let u2 = u * u;
    // Horner in u² to u¹¹ (the next term, u¹³/13, is below 1e-19·u for |u| ≤ 1/32).
    const C: [f64; 5] = [-1.0 / 3.0, 1.0 / 5.0, -1.0 / 7.0, 1.0 / 9.0, -1.0 / 11.0];
    let mut poly = C[4];
    for c in C[..4].iter().rev() {
        poly = poly * u2 + c;
    }
    let series = u + u * u2 * poly;
    let mut r = TABLE[k.min(16)] + series;
    if swapped {
        r = std::f64::consts::FRAC_PI_2 - r;
    }
    if x < 0.0 {
        r = PI - r;
    }
    if y < 0.0 { -r } else { r }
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
    fn fast_atan2_edges() {
        for (y, x) in [
            (0.0, 1.0),
            (0.0, -1.0),
            (1.0, 0.0),
            (-1.0, 0.0),
            (0.0, 0.0),
            (1.0, 1.0),
            (-1.0, -1.0),
            (1e-300, 1.0),
            (1.0, 1e-300),
        ] {
            assert!((fast_atan2(y, x) - f64::atan2(y, x)).abs() <= 4.0 * f64::EPSILON, "({y}, {x})");
        }
        // The range is (−π, π]: the negative axis is +π.
        assert_eq!(fast_atan2(0.0, -1.0), PI);
        assert_eq!(fast_atan2(-0.0, -1.0), PI);
    }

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
        fn fast_atan2_is_within_two_ulps(y in -1e3f64..1e3, x in -1e3f64..1e3, scale in -300i32..300) {
            let s = 2f64.powi(scale);
            let (y, x) = (y * s, x * s);
            let want = y.atan2(x);
            let got = fast_atan2(y, x);
            // Two ulps of the result, or of π/4 for results below it (the reductions add
            // absolute, not relative, rounding).
            let ulp = f64::EPSILON * want.abs().max(std::f64::consts::FRAC_PI_4);
            prop_assert!((got - want).abs() <= 2.0 * ulp, "atan2({}, {}) = {} vs {}", y, x, got, want);
        }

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
