//! Exact isolation and refinement of the real roots of univariate polynomials.
//!
//! The method is Descartes' rule of signs with bisection (Collins–Akritas): the positive roots
//! of the square-free part are scaled into (0, 1) by a power-of-two root bound; an interval
//! whose Möbius-transformed polynomial `(x+1)ⁿ h(1/(x+1))` has 0 sign variations holds no root,
//! one with 1 variation holds exactly one, and any other is halved (`2ⁿh(x/2)`, then a Taylor
//! shift for the right half). Negative roots are the positive roots of `f(−x)`. All arithmetic
//! is on big integers, so the isolation is exact, and roots that fall on a dyadic point are found
//! exactly. An isolating interval is then refined by bisection with exact sign evaluation until
//! it is narrower than a tolerance.

use num_bigint::BigInt;
use num_traits::{One, Signed, Zero};

use super::dense::UPoly;
use crate::number::Rational;

/// A real root of a square-free integer polynomial, known exactly (`lo == hi`) or to lie in
/// the open interval `(lo, hi)` that contains no other root.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct RealRoot {
    /// Lower end of the isolating interval.
    pub lo: Rational,
    /// Upper end of the isolating interval.
    pub hi: Rational,
}

impl RealRoot {
    /// Whether the root is known exactly.
    pub fn is_exact(&self) -> bool {
        self.lo == self.hi
    }

    /// The midpoint of the interval as a float.
    pub fn to_f64(&self) -> f64 {
        self.lo.add(&self.hi).mul(&Rational::new(1, 2).unwrap_or(Rational::ONE)).to_f64()
    }

    /// The width of the interval.
    pub fn width(&self) -> Rational {
        self.hi.sub(&self.lo)
    }
}

/// The distinct real roots of `f` in increasing order, each refined until its interval is
/// narrower than `tolerance · max(1, |root|)` (a relative tolerance above 1). The zero
/// polynomial and constants have none.
///
/// # Example
/// ```
/// use kinsym::poly::{real_roots, UPoly};
/// // t² − 3: the tangents of ±π/3.
/// let roots = real_roots(&UPoly::from_i64(&[-3, 0, 1]), 1e-15);
/// assert_eq!(roots.len(), 2);
/// assert!((roots[1].to_f64() - 3f64.sqrt()).abs() < 1e-14);
/// ```
pub fn real_roots(f: &UPoly, tolerance: f64) -> Vec<RealRoot> {
    let mut roots = isolate(f);
    let sqf = squarefree_part(f);
    // Divide out the roots found exactly, so that interval ends are never roots.
    let mut reduced = sqf.clone();
    for r in roots.iter().filter(|r| r.is_exact()) {
        let lin = UPoly::from_coeffs(vec![-r.lo.numer(), r.lo.denom()]);
        reduced = reduced.div_exact(&lin).unwrap_or(reduced);
    }
    for r in roots.iter_mut() {
        refine(&reduced, r, tolerance);
    }
    roots
}

/// `f / gcd(f, f')`, primitive.
fn squarefree_part(f: &UPoly) -> UPoly {
    let g = f.gcd(&f.derivative());
    f.div_exact(&g.primitive()).unwrap_or_else(|| f.clone()).primitive()
}

/// Isolating intervals (or exact values) of the distinct real roots, in increasing order.
pub fn isolate(f: &UPoly) -> Vec<RealRoot> {
    if f.deg() == 0 {
        return Vec::new();
    }
    let mut g = squarefree_part(f);
    let mut out = Vec::new();
    let zero_is_root = g.coeff(0).is_zero();
    if zero_is_root {
        g = g.div_exact(&UPoly::x()).unwrap_or(g);
    }
    let mut negative: Vec<RealRoot> = positive_roots(&g.reflect())
        .into_iter()
        .map(|r| RealRoot { lo: r.hi.neg(), hi: r.lo.neg() })
        .collect();
    negative.reverse();
    out.extend(negative);
    if zero_is_root {
        out.push(RealRoot { lo: Rational::ZERO, hi: Rational::ZERO });
    }
    out.extend(positive_roots(&g));
    out
}

/// The positive roots of a square-free `g` with `g(0) ≠ 0`.
fn positive_roots(g: &UPoly) -> Vec<RealRoot> {
    let n = g.deg();
    if n == 0 {
        return Vec::new();
    }
    // Cauchy: every root has |x| < 1 + max|aᵢ/aₙ| ≤ 2^k.
    let lc = g.lc().abs();
    let max = g.coeffs().iter().map(|c| c.abs()).max().unwrap_or_default();
    let ratio: BigInt = max / &lc + 2;
    let k = ratio.bits();
    let scaled = g.scale_var_pow2(k);
    let mut out = Vec::new();
    // (h, c, j): h(x) ∝ scaled((c + x)/2^j), interval (c/2^j, (c+1)/2^j) of the scaled variable.
    let mut stack: Vec<(UPoly, BigInt, u64)> = vec![(scaled, BigInt::zero(), 0)];
    while let Some((mut h, c, j)) = stack.pop() {
        if h.coeff(0).is_zero() {
            out.push(exact(&c, j, k));
            h = h.div_exact(&UPoly::x()).unwrap_or(h);
        }
        let v = h.reverse().taylor_shift_one().sign_variations();
        match v {
            0 => {}
            1 => out.push(interval(&c, j, k)),
            _ => {
                let left = h.halve_var();
                let right = left.taylor_shift_one();
                let c2: BigInt = &c * 2;
                stack.push((right, &c2 + 1, j + 1));
                stack.push((left, c2, j + 1));
            }
        }
    }
    out.sort_by(|a, b| a.lo.cmp(&b.lo));
    out
}

/// `c/2^j · 2^k` as an exact root.
fn exact(c: &BigInt, j: u64, k: u64) -> RealRoot {
    let v = dyadic(c, j, k);
    RealRoot { lo: v.clone(), hi: v }
}

fn interval(c: &BigInt, j: u64, k: u64) -> RealRoot {
    RealRoot { lo: dyadic(c, j, k), hi: dyadic(&(c + 1), j, k) }
}

fn dyadic(c: &BigInt, j: u64, k: u64) -> Rational {
    if k >= j {
        Rational::from_bigints(c << (k - j), BigInt::one()).unwrap_or(Rational::ZERO)
    } else {
        Rational::from_bigints(c.clone(), BigInt::one() << (j - k)).unwrap_or(Rational::ZERO)
    }
}

fn sign_at(f: &UPoly, x: &Rational) -> i32 {
    f.sign_at(&x.numer(), &x.denom())
}

/// Bisects an isolating interval of a root of `f` (which has no root at the ends) until it is
/// narrower than `tolerance · max(1, |lo|)`.
pub fn refine(f: &UPoly, root: &mut RealRoot, tolerance: f64) {
    if root.is_exact() {
        return;
    }
    let half = Rational::new(1, 2).unwrap_or(Rational::ONE);
    let s_lo = sign_at(f, &root.lo);
    if s_lo == 0 {
        root.hi = root.lo.clone();
        return;
    }
    for _ in 0..4096 {
        let scale = root.lo.abs().to_f64().max(root.hi.abs().to_f64()).max(1.0);
        if root.width().to_f64() < tolerance * scale {
            break;
        }
        let mid = root.lo.add(&root.hi).mul(&half);
        let s = sign_at(f, &mid);
        if s == 0 {
            root.lo = mid.clone();
            root.hi = mid;
            return;
        }
        if s == s_lo {
            root.lo = mid;
        } else {
            root.hi = mid;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn up(c: &[i64]) -> UPoly {
        UPoly::from_i64(c)
    }

    #[test]
    fn isolates_simple_and_exact_roots() {
        // (x − 1/2)(x + 3)(x² − 2) x
        let f = up(&[-1, 2]).mul(&up(&[3, 1])).mul(&up(&[-2, 0, 1])).mul(&up(&[0, 1]));
        let roots = real_roots(&f, 1e-15);
        let values: Vec<f64> = roots.iter().map(RealRoot::to_f64).collect();
        let expected = [-3.0, -std::f64::consts::SQRT_2, 0.0, 0.5, std::f64::consts::SQRT_2];
        assert_eq!(values.len(), expected.len(), "{values:?}");
        for (v, e) in values.iter().zip(expected) {
            assert!((v - e).abs() < 1e-14, "{v} vs {e}");
        }
        assert!(roots[0].is_exact() && roots[2].is_exact() && roots[3].is_exact());
        // Multiple roots are reported once.
        let g = up(&[-1, 1]).pow(3).mul(&up(&[1, 0, 1]));
        assert_eq!(real_roots(&g, 1e-12).len(), 1);
        assert!(real_roots(&up(&[1, 0, 1]), 1e-12).is_empty());
        assert!(real_roots(&up(&[5]), 1e-12).is_empty());
    }

    #[test]
    fn separates_close_roots() {
        // (10⁶x − 1)(10⁶x − 1 − 10⁻⁶·10⁶…): roots 1/1000000 and 1/1000001, 10⁻¹² apart.
        let f = up(&[-1, 1_000_000]).mul(&up(&[-1, 1_000_001]));
        let roots = real_roots(&f, 1e-18);
        assert_eq!(roots.len(), 2);
        assert!(roots[0].hi <= roots[1].lo, "intervals overlap");
        assert!((roots[0].to_f64() - 1.0 / 1_000_001.0).abs() < 1e-18);
        assert!((roots[1].to_f64() - 1.0 / 1_000_000.0).abs() < 1e-18);
        // Mignotte's polynomial x⁷ − 2(50x − 1)² has two roots within 2·50^(−(7+2)/2) of 1/50.
        let sq = up(&[-1, 50]).pow(2).scale(&BigInt::from(-2));
        let m = up(&[0, 0, 0, 0, 0, 0, 0, 1]).add(&sq);
        let roots = real_roots(&m, 1e-20);
        let near: Vec<f64> =
            roots.iter().map(RealRoot::to_f64).filter(|x| (x - 0.02).abs() < 1e-6).collect();
        assert_eq!(near.len(), 2, "{roots:?}");
        assert!(near[0] < near[1]);
    }

    #[test]
    fn wilkinson_roots() {
        let roots: Vec<i64> = (1..=20).collect();
        let w = UPoly::from_roots(&roots);
        let found = real_roots(&w, 1e-12);
        assert_eq!(found.len(), 20);
        for (r, k) in found.iter().zip(1..) {
            assert!((r.to_f64() - f64::from(k)).abs() < 1e-9);
        }
    }
}
