//! Angles reduced to one turn: the single rule every part of kinsym uses.
//!
//! A revolute joint that turns continuously accumulates turns, so q can be any real number,
//! while sin and cos only see q modulo 2π. Forming sums such as q1 + q2 at |q1| = 1e12 loses the
//! digits of q2 (an f64 near 1e12 is spaced 1.2e-4 apart), so the interpreter reduces each
//! angle *before* it enters a trigonometric sum ([`crate::tape::Tape`]), and the numeric laws
//! difference at the reduced angle. [`wrap`] is that reduction, with one documented range,
//! (−π, π]; [`distance`] is the angular distance built on it. [`sin_cos`] and [`sin_cos_n`] are
//! the sine and cosine the emitted kernels call.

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

/// π/2 = `P1` + `P2` + `P3` to about 2⁻¹²⁰ of it; `P1` and `P2` have at most 33 significant
/// bits, so that k·`P1` and k·`P2` are exact for |k| < 2²⁰ (Cody and Waite's reduction).
pub(crate) const P1: f64 = 1.570_796_326_734_125_6;
pub(crate) const P2: f64 = 6.077_100_506_303_966e-11;
pub(crate) const P3: f64 = 2.022_266_248_795_950_6e-21;
/// The range of the reduction, |x| < 1e5 (|k| < 2¹⁶): |k·`P3`| stays below 1.4e-16 and the
/// error of the three parts of π/2, times k, below 2⁻¹⁰³, so that even the smallest results, at
/// the f64 nearest a multiple of π/2, keep their ulp. (Up to 2²⁰·π/2, the exactness limit of
/// k·`P1`, an emulation against 50-digit values found sin and cos 2.2 ulps off.)
pub(crate) const SIN_COS_LIMIT: f64 = 1e5;
/// 1.5·2⁵²: adding and subtracting it rounds to the nearest integer (ties to even) without
/// a call to `round`, and leaves that integer in the low bits of the sum's representation.
pub(crate) const SHIFT: f64 = 6_755_399_441_055_744.0;
/// The Taylor coefficients of sin r − r, over r³: (−1)ᵏ⁺¹/(2k + 3)! for k = 0…7, each the
/// f64 nearest (a test recomputes them). The first term left out, r¹⁹/19!, is below 2⁻⁶² of
/// sin r on |r| ≤ π/4.
pub(crate) const SIN_SERIES: [f64; 8] = [
    -0.166_666_666_666_666_66,
    0.008_333_333_333_333_333,
    -0.000_198_412_698_412_698_4,
    2.755_731_922_398_589_3e-6,
    -2.505_210_838_544_172e-8,
    1.605_904_383_682_161_3e-10,
    -7.647_163_731_819_816e-13,
    2.811_457_254_345_520_6e-15,
];
/// The Taylor coefficients of cos r − 1 + r²/2, over r⁴: (−1)ᵏ/(2k + 4)! for k = 0…6. The
/// first term left out, r¹⁸/18!, is below 2⁻⁵⁸ of cos r on |r| ≤ π/4.
pub(crate) const COS_SERIES: [f64; 7] = [
    0.041_666_666_666_666_664,
    -0.001_388_888_888_888_889,
    2.480_158_730_158_73e-5,
    -2.755_731_922_398_589e-7,
    2.087_675_698_786_81e-9,
    -1.147_074_559_772_972_5e-11,
    4.779_477_332_387_385e-14,
];

/// sin x and cos x for |x| < [`SIN_COS_LIMIT`], without a branch or a call: x = kπ/2 + r with
/// |r| ≤ π/4 (r kept as hi + lo), the two series at r, and k mod 4 choosing the quadrant by
/// selecting and flipping bits. The one body of [`sin_cos`] and [`sin_cos_n`], and the
/// operations, in this order, that the C headers' `sin_cos` performs.
#[inline(always)]
fn sin_cos_reduced(x: f64) -> (f64, f64) {
    let shifted = x * std::f64::consts::FRAC_2_PI + SHIFT;
    let k = shifted - SHIFT;
    // x − k·P1 is exact (k·P1 is, and lies within a factor 2 of x), and so is k·P2; the
    // rounding error of the subtraction is recovered into `lo`, with −k·P3, so that |lo| is
    // below 2e-16 for |k| < 2¹⁶. (Up to 2²⁰, where k·P3 reaches 2e-15, 19 ulps of hi, the
    // first-order corrections below left sin and cos 2.2 ulps off; recovering the second
    // subtraction's error by a two-sum as well cost 3 % of an IK query for 0.06 ulp below 1e5.)
    let a = x - k * P1;
    let b = k * P2;
    let hi = a - b;
    let lo = ((a - hi) - b) - k * P3;
    let z = hi * hi;
    let [s0, s1, s2, s3, s4, s5, s6, s7] = SIN_SERIES;
    let [c0, c1, c2, c3, c4, c5, c6] = COS_SERIES;
    let ps = s0 + z * (s1 + z * (s2 + z * (s3 + z * (s4 + z * (s5 + z * (s6 + z * s7))))));
    let pc = c0 + z * (c1 + z * (c2 + z * (c3 + z * (c4 + z * (c5 + z * c6)))));
    // sin(hi + lo) = sin hi + lo·cos hi and cos(hi + lo) = cos hi − lo·sin hi, to first order
    // in lo (and to low order in hi: lo is at most a few ulps of hi).
    let sin = hi + (hi * z * ps + lo * (1.0 - 0.5 * z));
    // 1 − z/2 rounded, and its rounding error, added back.
    let h = 0.5 * z;
    let w = 1.0 - h;
    let cos = w + (((1.0 - w) - h) + (z * z * pc - lo * hi));
    // Quadrant k mod 4, from the low bits of 1.5·2⁵² + k (those of k in two's complement, as
    // 2⁵¹ ≡ 0 mod 4): odd k swaps sin and cos; sin is negated for k ≡ 2, 3, cos for k ≡ 1, 2.
    let bits = shifted.to_bits();
    let swap = 0u64.wrapping_sub(bits & 1);
    let (sb, cb) = (sin.to_bits(), cos.to_bits());
    let s = (sb & !swap) | (cb & swap);
    let c = (cb & !swap) | (sb & swap);
    let sign_s = (bits & 2) << 62;
    let sign_c = (bits.wrapping_add(1) & 2) << 62;
    (f64::from_bits(s ^ sign_s), f64::from_bits(c ^ sign_c))
}

/// sin x and cos x together, within an ulp of the exact values (the tests compare with
/// 60-digit values and with the standard library on hundreds of thousands of angles, the
/// multiples of π/2 and their neighbours among them; an emulation against 50-digit values found
/// at most 0.80 ulp), for the emitted kernels: about half the instructions of glibc's `sincos`
/// and no call.
///
/// For |x| < 1e5 rad (about 16 000 turns) the argument is reduced by Cody and Waite's method
/// (π/2 in three parts) and sin and cos of the remainder are their Taylor series; beyond that,
/// and for NaN and ±∞, it is the standard library's `sin_cos`. sin(−0) is +0.
#[inline]
pub fn sin_cos(x: f64) -> (f64, f64) {
    if x.abs() < SIN_COS_LIMIT {
        sin_cos_reduced(x)
    } else {
        x.sin_cos()
    }
}

/// [`sin_cos`] of every entry, bit for bit, as (sines, cosines): the emitted kernels' one call
/// for all their joint angles. The entries go through the same branch-free body eight at a
/// time, which the compiler turns into vector instructions (two lanes with SSE2, four with
/// AVX): on a 7-joint arm this took about half the time of seven calls of glibc's `sincos`.
#[inline(always)]
pub fn sin_cos_n<const N: usize>(x: [f64; N]) -> ([f64; N], [f64; N]) {
    let (mut sines, mut cosines) = ([0.0; N], [0.0; N]);
    // One test for all (`&`, not `&&`: no branch per entry); NaN fails it.
    if !x.iter().fold(true, |all, v| all & (v.abs() < SIN_COS_LIMIT)) {
        for ((s, c), v) in sines.iter_mut().zip(&mut cosines).zip(x) {
            (*s, *c) = sin_cos(v);
        }
        return (sines, cosines);
    }
    let mut start = 0;
    while start < N {
        let len = (N - start).min(8);
        let mut lanes = [0.0; 8];
        lanes[..len].copy_from_slice(&x[start..start + len]);
        let (mut s, mut c) = ([0.0; 8], [0.0; 8]);
        for ((s, c), v) in s.iter_mut().zip(&mut c).zip(lanes) {
            (*s, *c) = sin_cos_reduced(v);
        }
        sines[start..start + len].copy_from_slice(&s[..len]);
        cosines[start..start + len].copy_from_slice(&c[..len]);
        start += 8;
    }
    (sines, cosines)
}

/// Reference values x mod 2π in (−π, π] for tests, computed with 60 digits (mpmath:
/// `x − 2π·floor(x/2π)`, minus 2π above π), independent of the sin/cos used by [`wrap`].
#[cfg(test)]
pub(crate) const REDUCED_BY_HAND: [(f64, f64); 3] =
    [(1e8, 1.9426951345040144), (1e12, -0.6576247591367864), (1e20, -0.7013521577153454)];

#[cfg(test)]
mod tests {
    use super::*;

    /// The distance from `a` to `b` in units in the last place of `b`.
    fn ulps(a: f64, b: f64) -> f64 {
        let ulp = f64::from_bits(b.abs().to_bits() + 1) - b.abs();
        (a - b).abs() / ulp.max(f64::MIN_POSITIVE)
    }

    /// The series coefficients are the f64 nearest ±1/n!: n! is exact in f64 up to 18!, so one
    /// correctly rounded division gives that value; and π/2's parts add up to π/2 (their
    /// 60-digit sum, by mpmath, differs from π/2 by 1.0e-37; here: to the f64 tail of π/2
    /// beyond `FRAC_PI_2`), P1 and P2 with 33 bits.
    #[test]
    fn sin_cos_constants_are_the_series_and_pi_over_two() {
        let factorial = |n: u32| (1..=n).map(f64::from).product::<f64>();
        for (k, &c) in SIN_SERIES.iter().enumerate() {
            let n = 2 * k as u32 + 3;
            let sign = if k % 2 == 0 { -1.0 } else { 1.0 };
            assert_eq!(c, sign / factorial(n), "1/{n}!");
        }
        for (k, &c) in COS_SERIES.iter().enumerate() {
            let n = 2 * k as u32 + 4;
            let sign = if k % 2 == 0 { 1.0 } else { -1.0 };
            assert_eq!(c, sign / factorial(n), "1/{n}!");
        }
        assert_eq!(P1 + P2, std::f64::consts::FRAC_PI_2);
        for p in [P1, P2] {
            // 33 significant bits: the low 20 of the 53-bit significand are zero.
            assert_eq!(p.to_bits() & ((1 << 20) - 1), 0, "{p:e}");
        }
        // The tail: π/2 − FRAC_PI_2 rounds to 6.123233995736766e-17 (mpmath), and P1 −
        // FRAC_PI_2 is exact (Sterbenz).
        assert_eq!(((P1 - std::f64::consts::FRAC_PI_2) + P2) + P3, 6.123_233_995_736_766e-17);
    }

    /// Against 60-digit values (mpmath, rounded to f64 once): at most one ulp, and exact where
    /// the value is representable (0 and 1 at x = 0, and cos x = −1 at the f64 nearest π).
    #[test]
    fn sin_cos_matches_sixty_digit_values() {
        const REFERENCE: [(f64, f64, f64); 11] = [
            (0.5, 0.479425538604203, 0.8775825618903728),
            (2.0, 0.9092974268256817, -0.4161468365471424),
            (PI, 1.2246467991473532e-16, -1.0),
            (std::f64::consts::FRAC_PI_2, 1.0, 6.123233995736766e-17),
            // cos(−π/4) rounds to the f64 nearest 1/√2.
            (-std::f64::consts::FRAC_PI_4, -0.7071067811865475, std::f64::consts::FRAC_1_SQRT_2),
            (100.0, -0.5063656411097588, 0.8623188722876839),
            (12345.678, -0.7040813137533816, 0.7101193587160628),
            (1e-8, 1e-8, 1.0),
            (1600000.0, -0.5414010921983009, 0.8407644482056118),
            // Near the reduction's limit, and the f64 nearest 63 661·π/2 (a tiny cosine).
            (99999.0, 0.860248280789742, -0.5098753724179009),
            (99998.46496008991, 1.0, -1.2533624721558478e-13),
        ];
        for (x, s, c) in REFERENCE {
            let (ss, cc) = sin_cos(x);
            assert!(ulps(ss, s) <= 1.0 && ulps(cc, c) <= 1.0, "{x}: ({ss}, {cc}) vs ({s}, {c})");
        }
        assert_eq!(sin_cos(0.0), (0.0, 1.0));
        assert_eq!(sin_cos(PI).1, -1.0);
    }

    /// Against the standard library's `sin_cos` (glibc's, correctly rounded in nearly every
    /// case): at most one ulp apart on 200 000 angles across ±20 rad, on every multiple of π/4
    /// up to ±800 and its neighbours a few ulps away (where the reduction cancels), and on large
    /// angles either side of the reduction's range; NaN and ±∞ give NaN.
    #[test]
    fn sin_cos_is_within_an_ulp_of_the_standard_library() {
        let mut worst = (0.0f64, 0.0);
        let mut check = |x: f64| {
            let (s, c) = sin_cos(x);
            let (rs, rc) = x.sin_cos();
            let d = ulps(s, rs).max(ulps(c, rc));
            if d > worst.0 {
                worst = (d, x);
            }
        };
        let mut state = 0x1234_5678_u64;
        for _ in 0..200_000 {
            state ^= state << 13;
            state ^= state >> 7;
            state ^= state << 17;
            check(-20.0 + 40.0 * ((state >> 11) as f64 / (1u64 << 53) as f64));
        }
        for k in -1000..=1000 {
            let x = f64::from(k) * std::f64::consts::FRAC_PI_4;
            for step in -3i64..=3 {
                check(f64::from_bits((x.to_bits() as i64 + step) as u64));
            }
        }
        // Towards the reduction's limit, where k·P3 is largest: random angles, and the f64
        // nearest the largest multiples of π/2 (results near 1e-11) with their neighbours.
        for _ in 0..50_000 {
            state ^= state << 13;
            state ^= state >> 7;
            state ^= state << 17;
            let x = 5e4 + 5e4 * ((state >> 11) as f64 / (1u64 << 53) as f64);
            check(x);
            check(-x);
        }
        for k in 63_000..63_662 {
            let x = f64::from(k) * std::f64::consts::FRAC_PI_2;
            for step in -2i64..=2 {
                check(f64::from_bits((x.to_bits() as i64 + step) as u64));
            }
        }
        for x in
            [1e3, 7e4, 99_999.9, 1e5, 1.2e6, 1.7e6, 3e7, 1e12, 1e300, f64::MIN_POSITIVE, 1e-300]
        {
            check(x);
            check(-x);
        }
        println!("worst: {:.3} ulp at {:e}", worst.0, worst.1);
        assert!(worst.0 <= 1.0, "{:.3} ulp at {:e}", worst.0, worst.1);
        for x in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
            let (s, c) = sin_cos(x);
            assert!(s.is_nan() && c.is_nan(), "{x}");
        }
    }

    /// `sin_cos_n` gives `sin_cos` of each entry bit for bit, for lengths either side of its
    /// eight lanes, and with an entry beyond the reduction's range or NaN among them.
    #[test]
    fn sin_cos_n_is_sin_cos_of_each_entry() {
        fn check<const N: usize>(x: [f64; N]) {
            let (s, c) = sin_cos_n(x);
            for (i, v) in x.iter().enumerate() {
                let (es, ec) = sin_cos(*v);
                assert_eq!((s[i].to_bits(), c[i].to_bits()), (es.to_bits(), ec.to_bits()), "{v}");
            }
        }
        let mut state = 0x9e37_79b9_u64;
        let mut next = || {
            state = state.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
            -7.0 + 14.0 * ((state >> 11) as f64 / (1u64 << 53) as f64)
        };
        for _ in 0..100 {
            check::<1>(std::array::from_fn(|_| next()));
            check::<7>(std::array::from_fn(|_| next()));
            check::<8>(std::array::from_fn(|_| next()));
            check::<11>(std::array::from_fn(|_| next()));
        }
        check([0.5, 3e7, -1.0]);
        let (s, c) = sin_cos_n([0.5, f64::NAN]);
        assert!(s[1].is_nan() && c[1].is_nan() && s[0] == sin_cos(0.5).0 && c[0] == sin_cos(0.5).1);
    }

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
