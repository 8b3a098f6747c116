//! Dense univariate polynomials over the integers, the workhorse of factorisation and roots.
//!
//! [`UPoly`] stores coefficients lowest degree first as big integers, trimmed so that the last
//! one is non-zero (the zero polynomial has none). The sparse multivariate [`Poly`] is the
//! general representation; univariate work (Zassenhaus factorisation, Descartes' rule, exact
//! sign evaluation at dyadic points) converts to this dense form, because it is both faster and
//! simpler there. Everything is exact: big integers never overflow.

use num_bigint::BigInt;
use num_integer::Integer;
use num_traits::{One, Signed, Zero};

use super::{Monomial, Poly};
use crate::number::Rational;

/// A univariate polynomial with integer coefficients, lowest degree first, no trailing zero.
#[derive(Clone, PartialEq, Eq, Hash, Debug, Default)]
pub struct UPoly {
    coeffs: Vec<BigInt>,
}

impl UPoly {
    /// The zero polynomial.
    pub fn zero() -> UPoly {
        UPoly { coeffs: Vec::new() }
    }

    /// The constant `c`.
    pub fn constant(c: BigInt) -> UPoly {
        UPoly::from_coeffs(vec![c])
    }

    /// The polynomial `x`.
    pub fn x() -> UPoly {
        UPoly::from_coeffs(vec![BigInt::zero(), BigInt::one()])
    }

    /// From coefficients, lowest degree first (trailing zeros are dropped).
    pub fn from_coeffs(mut coeffs: Vec<BigInt>) -> UPoly {
        while coeffs.last().is_some_and(Zero::is_zero) {
            coeffs.pop();
        }
        UPoly { coeffs }
    }

    /// From small integer coefficients, lowest degree first.
    pub fn from_i64(coeffs: &[i64]) -> UPoly {
        UPoly::from_coeffs(coeffs.iter().map(|&c| BigInt::from(c)).collect())
    }

    /// `Π (x − rᵢ)` for integer roots.
    pub fn from_roots(roots: &[i64]) -> UPoly {
        roots
            .iter()
            .fold(UPoly::constant(BigInt::one()), |acc, &r| acc.mul(&UPoly::from_i64(&[-r, 1])))
    }

    /// The coefficients, lowest degree first.
    pub fn coeffs(&self) -> &[BigInt] {
        &self.coeffs
    }

    /// The coefficient of `x^i` (zero beyond the degree).
    pub fn coeff(&self, i: usize) -> BigInt {
        self.coeffs.get(i).cloned().unwrap_or_default()
    }

    /// Whether this is the zero polynomial.
    pub fn is_zero(&self) -> bool {
        self.coeffs.is_empty()
    }

    /// The degree; `None` for the zero polynomial.
    pub fn degree(&self) -> Option<usize> {
        self.coeffs.len().checked_sub(1)
    }

    /// The degree, with 0 for the zero polynomial.
    pub fn deg(&self) -> usize {
        self.coeffs.len().saturating_sub(1)
    }

    /// The leading coefficient (zero for the zero polynomial).
    pub fn lc(&self) -> BigInt {
        self.coeffs.last().cloned().unwrap_or_default()
    }

    /// `self + other`.
    pub fn add(&self, other: &UPoly) -> UPoly {
        let n = self.coeffs.len().max(other.coeffs.len());
        UPoly::from_coeffs((0..n).map(|i| self.coeff(i) + other.coeff(i)).collect())
    }

    /// `self − other`.
    pub fn sub(&self, other: &UPoly) -> UPoly {
        let n = self.coeffs.len().max(other.coeffs.len());
        UPoly::from_coeffs((0..n).map(|i| self.coeff(i) - other.coeff(i)).collect())
    }

    /// `−self`.
    pub fn neg(&self) -> UPoly {
        UPoly { coeffs: self.coeffs.iter().map(|c| -c).collect() }
    }

    /// `c · self`.
    pub fn scale(&self, c: &BigInt) -> UPoly {
        UPoly::from_coeffs(self.coeffs.iter().map(|a| a * c).collect())
    }

    /// `self · x^k`.
    pub fn shift_up(&self, k: usize) -> UPoly {
        if self.is_zero() {
            return UPoly::zero();
        }
        let mut coeffs = vec![BigInt::zero(); k];
        coeffs.extend(self.coeffs.iter().cloned());
        UPoly { coeffs }
    }

    /// `self · other` (schoolbook).
    pub fn mul(&self, other: &UPoly) -> UPoly {
        if self.is_zero() || other.is_zero() {
            return UPoly::zero();
        }
        let mut out = vec![BigInt::zero(); self.coeffs.len() + other.coeffs.len() - 1];
        for (i, a) in self.coeffs.iter().enumerate() {
            if a.is_zero() {
                continue;
            }
            for (j, b) in other.coeffs.iter().enumerate() {
                out[i + j] += a * b;
            }
        }
        UPoly::from_coeffs(out)
    }

    /// `self^n`.
    pub fn pow(&self, n: u32) -> UPoly {
        (0..n).fold(UPoly::constant(BigInt::one()), |acc, _| acc.mul(self))
    }

    /// The derivative.
    pub fn derivative(&self) -> UPoly {
        UPoly::from_coeffs(
            self.coeffs.iter().enumerate().skip(1).map(|(i, c)| c * BigInt::from(i)).collect(),
        )
    }

    /// The gcd of the coefficients, non-negative (0 for the zero polynomial).
    pub fn content(&self) -> BigInt {
        let mut g = BigInt::zero();
        for c in &self.coeffs {
            g = g.gcd(c);
            if g.is_one() {
                break;
            }
        }
        g
    }

    /// The primitive part with a positive leading coefficient (zero stays zero).
    pub fn primitive(&self) -> UPoly {
        if self.is_zero() {
            return UPoly::zero();
        }
        let mut c = self.content();
        if self.lc().is_negative() {
            c = -c;
        }
        UPoly { coeffs: self.coeffs.iter().map(|a| a / &c).collect() }
    }

    /// The quotient if `divisor` divides `self` exactly over the integers.
    pub fn div_exact(&self, divisor: &UPoly) -> Option<UPoly> {
        let dd = divisor.degree()?;
        if self.is_zero() {
            return Some(UPoly::zero());
        }
        let n = self.deg();
        if n < dd {
            return None;
        }
        let lc = divisor.lc();
        let mut rem = self.coeffs.clone();
        let mut quot = vec![BigInt::zero(); n - dd + 1];
        for k in (0..=n - dd).rev() {
            let top = &rem[k + dd];
            if top.is_zero() {
                continue;
            }
            let (q, r) = top.div_rem(&lc);
            if !r.is_zero() {
                return None;
            }
            for (j, d) in divisor.coeffs.iter().enumerate() {
                rem[k + j] -= &q * d;
            }
            quot[k] = q;
        }
        if rem.iter().any(|c| !c.is_zero()) {
            return None;
        }
        Some(UPoly::from_coeffs(quot))
    }

    /// The pseudo-remainder `lc(b)^(deg a − deg b + 1) · a mod b`; `None` when `b` is zero.
    pub fn pseudo_rem(&self, b: &UPoly) -> Option<UPoly> {
        let db = b.degree()?;
        let mut r = self.clone();
        let lc = b.lc();
        while let Some(dr) = r.degree() {
            if dr < db {
                break;
            }
            let top = r.lc();
            // r ← lc·r − top·x^(dr−db)·b kills the leading term.
            r = r.scale(&lc).sub(&b.scale(&top).shift_up(dr - db));
        }
        Some(r)
    }

    /// The greatest common divisor over the integers (primitive PRS), primitive with a positive
    /// leading coefficient times the gcd of the contents; zero only when both are zero.
    pub fn gcd(&self, other: &UPoly) -> UPoly {
        if self.is_zero() {
            return other.abs_lc();
        }
        if other.is_zero() {
            return self.abs_lc();
        }
        let c = self.content().gcd(&other.content());
        let (mut a, mut b) = (self.primitive(), other.primitive());
        if a.deg() < b.deg() {
            std::mem::swap(&mut a, &mut b);
        }
        while !b.is_zero() {
            let r = a.pseudo_rem(&b).unwrap_or_default();
            a = b;
            b = r.primitive();
        }
        a.primitive().scale(&c)
    }

    fn abs_lc(&self) -> UPoly {
        if self.lc().is_negative() {
            self.neg()
        } else {
            self.clone()
        }
    }

    /// `self(−x)`.
    pub fn reflect(&self) -> UPoly {
        UPoly::from_coeffs(
            self.coeffs
                .iter()
                .enumerate()
                .map(|(i, c)| if i % 2 == 1 { -c } else { c.clone() })
                .collect(),
        )
    }

    /// `x^deg · self(1/x)`.
    pub fn reverse(&self) -> UPoly {
        let mut coeffs = self.coeffs.clone();
        coeffs.reverse();
        UPoly::from_coeffs(coeffs)
    }

    /// `self(x + 1)` (Taylor shift by one, O(n²) additions).
    pub fn taylor_shift_one(&self) -> UPoly {
        let mut a = self.coeffs.clone();
        let n = a.len();
        for i in 0..n {
            for j in (i..n.saturating_sub(1)).rev() {
                let next = a[j + 1].clone();
                a[j] += next;
            }
        }
        UPoly::from_coeffs(a)
    }

    /// `self(2^k · x)` for `k ≥ 0`.
    pub fn scale_var_pow2(&self, k: u64) -> UPoly {
        UPoly::from_coeffs(
            self.coeffs.iter().enumerate().map(|(i, c)| c << (k * i as u64)).collect(),
        )
    }

    /// `2^n · self(x/2)` with `n` the degree (integer coefficients preserved).
    pub fn halve_var(&self) -> UPoly {
        let n = self.deg();
        UPoly::from_coeffs(self.coeffs.iter().enumerate().map(|(i, c)| c << (n - i)).collect())
    }

    /// The number of sign changes of the coefficient sequence (zeros skipped).
    pub fn sign_variations(&self) -> usize {
        let mut count = 0;
        let mut last = 0;
        for c in &self.coeffs {
            let s = if c.is_positive() {
                1
            } else if c.is_negative() {
                -1
            } else {
                0
            };
            if s != 0 {
                if last != 0 && s != last {
                    count += 1;
                }
                last = s;
            }
        }
        count
    }

    /// `2^(k·deg) · self(m / 2^k)`: the value at a dyadic point, scaled to an integer.
    pub fn eval_dyadic(&self, m: &BigInt, k: u64) -> BigInt {
        let n = self.deg() as u64;
        let mut total = BigInt::zero();
        let mut m_pow = BigInt::one();
        for (i, c) in self.coeffs.iter().enumerate() {
            total += (c * &m_pow) << (k * (n - i as u64));
            m_pow *= m;
        }
        total
    }

    /// The sign of `self` at the rational point `num / den` (`den > 0`).
    pub fn sign_at(&self, num: &BigInt, den: &BigInt) -> i32 {
        // Σ aᵢ numⁱ den^(n−i) has the sign of den^n · self(num/den).
        let n = self.deg();
        let mut total = BigInt::zero();
        let mut num_pow = BigInt::one();
        let mut den_pows = vec![BigInt::one(); n + 1];
        for i in 1..=n {
            den_pows[i] = &den_pows[i - 1] * den;
        }
        for (i, c) in self.coeffs.iter().enumerate() {
            total += c * &num_pow * &den_pows[n - i];
            num_pow *= num;
        }
        sign(&total)
    }

    /// The value at `x` in floating point.
    pub fn eval_f64(&self, x: f64) -> f64 {
        let mut acc = 0.0;
        for c in self.coeffs.iter().rev() {
            acc = acc * x
                + Rational::from_bigints(c.clone(), BigInt::one()).map_or(0.0, |r| r.to_f64());
        }
        acc
    }

    /// The sparse form, in variable `var`.
    pub fn to_poly(&self, var: u32) -> Poly {
        Poly::from_terms(self.coeffs.iter().enumerate().filter(|(_, c)| !c.is_zero()).map(
            |(i, c)| {
                (
                    Monomial::var(var, i as i32),
                    Rational::from_bigints(c.clone(), BigInt::one()).unwrap_or(Rational::ZERO),
                )
            },
        ))
    }

    /// The dense form of a polynomial in at most the one variable `var`, scaled to integer
    /// coefficients: `(scale, u)` with `p = scale · u`; `None` if another variable occurs or
    /// an exponent is negative.
    pub fn from_poly(p: &Poly, var: u32) -> Option<(Rational, UPoly)> {
        let mut lcm_den = BigInt::one();
        let mut deg = 0usize;
        for (m, c) in p.terms() {
            match m.pairs() {
                [] => {}
                [(v, e)] if *v == var && *e > 0 => deg = deg.max(*e as usize),
                _ => return None,
            }
            lcm_den = lcm_den.lcm(&c.denom());
        }
        let mut coeffs = vec![BigInt::zero(); deg + 1];
        for (m, c) in p.terms() {
            let i = m.exponent(var) as usize;
            coeffs[i] = c.numer() * (&lcm_den / c.denom());
        }
        let u = UPoly::from_coeffs(coeffs);
        let scale = Rational::from_bigints(BigInt::one(), lcm_den)?;
        Some((scale, u))
    }
}

/// −1, 0 or 1.
pub(crate) fn sign(x: &BigInt) -> i32 {
    if x.is_positive() {
        1
    } else if x.is_negative() {
        -1
    } else {
        0
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn p(c: &[i64]) -> UPoly {
        UPoly::from_i64(c)
    }

    #[test]
    fn arithmetic_and_exact_division() {
        let a = p(&[1, 1]); // 1 + x
        let b = p(&[-1, 1]); // x − 1
        let ab = a.mul(&b);
        assert_eq!(ab, p(&[-1, 0, 1]));
        assert_eq!(ab.div_exact(&a), Some(b.clone()));
        assert_eq!(ab.div_exact(&p(&[2, 1])), None);
        assert_eq!(p(&[2, 4]).div_exact(&p(&[1, 2])), Some(p(&[2])));
        assert_eq!(p(&[1, 2]).div_exact(&p(&[2, 4])), None, "not over the integers");
    }

    #[test]
    fn gcd_of_products() {
        let common = p(&[3, 0, 1]); // x² + 3
        let a = common.mul(&p(&[1, 5])).scale(&BigInt::from(6));
        let b = common.mul(&p(&[-2, 1, 1])).scale(&BigInt::from(4));
        assert_eq!(a.gcd(&b), common.scale(&BigInt::from(2)));
        assert_eq!(a.gcd(&UPoly::zero()), a);
    }

    #[test]
    fn transforms() {
        let f = p(&[1, 2, 3]); // 1 + 2x + 3x²
        assert_eq!(f.taylor_shift_one(), p(&[6, 8, 3]));
        assert_eq!(f.reverse(), p(&[3, 2, 1]));
        assert_eq!(f.reflect(), p(&[1, -2, 3]));
        assert_eq!(f.scale_var_pow2(1), p(&[1, 4, 12]));
        assert_eq!(f.halve_var(), p(&[4, 4, 3]));
        assert_eq!(p(&[1, -2, 0, 3, -1]).sign_variations(), 3);
        // f(3/2)·2² = 4 + 12 + 27
        assert_eq!(f.eval_dyadic(&BigInt::from(3), 1), BigInt::from(43));
        assert_eq!(p(&[-2, 0, 1]).sign_at(&BigInt::from(3), &BigInt::from(2)), 1);
        assert_eq!(p(&[-2, 0, 1]).sign_at(&BigInt::from(4), &BigInt::from(3)), -1);
    }

    #[test]
    fn sparse_round_trip() {
        let f = p(&[-3, 0, 1]);
        let sparse = f.to_poly(4);
        let (scale, back) =
            UPoly::from_poly(&sparse.scale(&Rational::new(1, 6).unwrap()), 4).unwrap();
        assert_eq!(scale, Rational::new(1, 6).unwrap());
        assert_eq!(back, f);
    }
}
