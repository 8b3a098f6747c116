//! Angles reduced to one turn: the single rule every part of kinsym uses.
//!
//! A revolute joint that turns continuously accumulates turns, so q can be any real number,
//! while sin and cos only see q modulo 2π. Forming sums such as q1 + q2 at |q1| = 1e12 loses the
//! digits of q2 (an f64 near 1e12 is spaced 1.2e-4 apart), so the interpreter reduces each
//! angle *before* it enters a trigonometric sum ([`crate::tape::Tape`]), and the numeric laws
//! difference at the reduced angle. [`wrap`] is that reduction, with one documented range,
//! (−π, π]; [`distance`] is the angular distance built on it.

use std::f64::consts::PI;

/// `x` reduced modulo 2π to (−π, π], accurate to about one ulp of π for any finite `x`.
///
/// Values already in (−π, π] come back unchanged (bit for bit). Others are reduced through
/// `atan2(sin x, cos x)`: the standard library's sin and cos reduce their argument with the
/// exact value of 2π (Payne–Hanek), whereas `x − 2π·k` with the rounded constant
/// `std::f64::consts::TAU` is off by k·2.4e-16 (4e3 at x = 1e20). The seam is closed on the
/// right: an angle congruent to π (in floating point, one whose reduction is ±π) maps to +π.
/// NaN and ±∞ give NaN.
pub fn wrap(x: f64) -> f64 {
    if x > -PI && x <= PI {
        return x;
    }
    let (s, c) = x.sin_cos();
    let y = s.atan2(c);
    if y <= -PI {
        PI
    } else {
        y
    }
}

/// [`wrap`] with the seam moved `tolerance` (≥ 0) past −π: an angle within `tolerance` above −π
/// goes to the π side, so the range is (−π + tolerance, π + tolerance]. For points found in
/// floating point (by Newton's method, or from a relation) that should print and merge as π
/// whether they land a rounding error above or below it.
pub fn wrap_past_seam(x: f64, tolerance: f64) -> f64 {
    let y = wrap(x);
    if y <= -PI + tolerance {
        y + std::f64::consts::TAU
    } else {
        y
    }
}

/// The angular distance |a − b| modulo 2π, in [0, π].
pub fn distance(a: f64, b: f64) -> f64 {
    wrap(a - b).abs()
}

/// Reference values x mod 2π in (−π, π] for tests, computed with 60 digits (mpmath:
/// `x − 2π·floor(x/2π)`, minus 2π above π), independent of the sin/cos used by [`wrap`].
#[cfg(test)]
pub(crate) const REDUCED_BY_HAND: [(f64, f64); 3] =
    [(1e8, 1.9426951345040144), (1e12, -0.6576247591367864), (1e20, -0.7013521577153454)];

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn reduces_large_angles_exactly() {
        for (x, expected) in REDUCED_BY_HAND {
            // One ulp of π is 4.4e-16; allow two.
            assert!((wrap(x) - expected).abs() <= 9e-16, "{x:e}: {} vs {expected}", wrap(x));
            assert!((wrap(-x) + expected).abs() <= 9e-16, "{:e}", -x);
        }
    }

    #[test]
    fn range_is_minus_pi_exclusive_to_pi_inclusive() {
        for x in [0.0, 1.0, -1.0, PI, -PI + 1e-15, 3.0, -3.0] {
            assert_eq!(wrap(x).to_bits(), x.to_bits(), "{x} is already reduced");
        }
        // −π itself (the f64 nearest) and odd multiples of it sit on the seam: +π.
        assert_eq!(wrap(-PI), PI);
        // 3·PI rounds to just below 3π and −3·PI to just above −3π: near the seam, inside.
        assert!((wrap(3.0 * PI) - PI).abs() < 1e-15);
        assert!((wrap(-3.0 * PI) + PI).abs() < 1e-15 && wrap(-3.0 * PI) > -PI);
        assert!((wrap(2.0 * PI + 0.5) - 0.5).abs() < 1e-15);
        assert!((wrap(-2.0 * PI - 0.5) + 0.5).abs() < 1e-15);
        for k in -50..=50 {
            let y = wrap(0.37 * k as f64 + 1e6 * k as f64);
            assert!(y > -PI && y <= PI, "{y}");
        }
        assert!(wrap(f64::NAN).is_nan() && wrap(f64::INFINITY).is_nan());
    }

    #[test]
    fn the_seam_can_be_moved_past_minus_pi() {
        assert_eq!(wrap_past_seam(0.5, 1e-12), 0.5);
        assert!((wrap_past_seam(PI + 5e-13, 1e-12) - (PI + 5e-13)).abs() < 1e-15);
        assert!((wrap_past_seam(-PI + 5e-13, 1e-12) - (PI + 5e-13)).abs() < 1e-15);
        assert!((wrap_past_seam(-PI + 1e-9, 1e-12) - (-PI + 1e-9)).abs() < 1e-15);
    }

    #[test]
    fn distance_is_symmetric_and_at_most_pi() {
        assert!((distance(PI - 0.1, -PI + 0.1) - 0.2).abs() < 1e-15);
        assert_eq!(distance(0.3, 0.3), 0.0);
        assert!((distance(1e12, 1e12 + 0.25) - 0.25).abs() < 1e-15);
        assert!((distance(0.0, PI) - PI).abs() < 1e-15);
    }
}
