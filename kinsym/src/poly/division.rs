//! Polynomials seen as univariate in one variable: coefficients, derivatives, substitution,
//! exact division and pseudo-remainders.
//!
//! The GCD and factorisation algorithms are recursive: a polynomial in `x₀, x₁, …` is a
//! polynomial in its *main variable* (the smallest index present, the most significant in the
//! lex order) whose coefficients are polynomials in the others. These operations provide that
//! view. They are meant for ordinary polynomials (non-negative exponents); a Laurent monomial
//! makes [`Poly::div_exact`] answer `None` rather than loop.

use std::cmp::Ordering;

use super::{Monomial, Poly};
use crate::number::Rational;

impl Poly {
    /// The smallest variable index that occurs (the most significant in lex order).
    pub fn main_var(&self) -> Option<u32> {
        self.terms().iter().filter_map(|(m, _)| m.pairs().first().map(|p| p.0)).min()
    }

    /// The highest exponent of `var` (0 when it does not occur).
    pub fn degree_in(&self, var: u32) -> u32 {
        self.terms().iter().map(|(m, _)| m.exponent(var).max(0) as u32).max().unwrap_or(0)
    }

    /// The lowest exponent of `var` over the terms (0 for the zero polynomial).
    pub fn min_degree_in(&self, var: u32) -> u32 {
        self.terms().iter().map(|(m, _)| m.exponent(var).max(0) as u32).min().unwrap_or(0)
    }

    /// The total degree (−1 for the zero polynomial).
    pub fn total_degree(&self) -> i64 {
        self.terms().iter().map(|(m, _)| m.degree()).max().unwrap_or(-1)
    }

    /// The total degree in the variables `vars` only (0 for the zero polynomial).
    pub fn degree_in_vars(&self, vars: &[u32]) -> u32 {
        self.terms()
            .iter()
            .map(|(m, _)| {
                m.pairs().iter().filter(|p| vars.contains(&p.0)).map(|p| p.1.max(0) as u32).sum()
            })
            .max()
            .unwrap_or(0)
    }

    /// Whether no exponent is negative.
    pub fn is_polynomial(&self) -> bool {
        self.terms().iter().all(|(m, _)| m.pairs().iter().all(|p| p.1 >= 0))
    }

    /// The coefficients of `self` as a polynomial in `var`: entry `i` multiplies `var^i`.
    pub fn coefficients_in(&self, var: u32) -> Vec<Poly> {
        let deg = self.degree_in(var) as usize;
        let mut buckets: Vec<Vec<(Monomial, Rational)>> = vec![Vec::new(); deg + 1];
        for (m, c) in self.terms() {
            let e = m.exponent(var).max(0) as usize;
            buckets[e].push((m.without(var), c.clone()));
        }
        // Removing one variable keeps the relative lex order of the terms within a bucket.
        buckets.into_iter().map(Poly::from_sorted_terms).collect()
    }

    /// `Σ coeffs[i] · var^i`.
    pub fn from_coefficients_in(var: u32, coeffs: &[Poly]) -> Poly {
        let mut terms = Vec::new();
        for (i, c) in coeffs.iter().enumerate() {
            let m = Monomial::var(var, i as i32);
            terms.extend(c.terms().iter().map(|(n, k)| (n.mul(&m), k.clone())));
        }
        Poly::from_terms(terms)
    }

    /// The coefficient of the highest power of `var`.
    pub fn leading_coefficient_in(&self, var: u32) -> Poly {
        self.coefficients_in(var).pop().unwrap_or_default()
    }

    /// `∂self/∂var`.
    pub fn derivative(&self, var: u32) -> Poly {
        Poly::from_terms(self.terms().iter().filter_map(|(m, c)| {
            let e = m.exponent(var);
            (e != 0).then(|| {
                let rest = m.without(var).mul(&Monomial::var(var, e - 1));
                (rest, c.mul(&Rational::int(i64::from(e))))
            })
        }))
    }

    /// `self` with `var` replaced by `value` (Horner over the coefficients in `var`).
    pub fn substitute(&self, var: u32, value: &Poly) -> Poly {
        if !self.terms().iter().any(|(m, _)| m.exponent(var) != 0) {
            return self.clone();
        }
        let coeffs = self.coefficients_in(var);
        let mut acc = Poly::zero();
        for c in coeffs.iter().rev() {
            acc = acc.mul(value).add(c);
        }
        acc
    }

    /// `self` with `var` replaced by `var + shift`.
    pub fn shift_var(&self, var: u32, shift: &Rational) -> Poly {
        if shift.is_zero() {
            return self.clone();
        }
        self.substitute(var, &Poly::var(var).add(&Poly::constant(shift.clone())))
    }

    /// `self` with every variable renamed by `rename`, which must be injective on the
    /// variables that occur.
    pub fn rename_vars(&self, rename: impl Fn(u32) -> u32) -> Poly {
        Poly::from_terms(self.terms().iter().map(|(m, c)| {
            (
                Monomial::from_pairs(m.pairs().iter().map(|&(v, e)| (rename(v), e)).collect()),
                c.clone(),
            )
        }))
    }

    /// The terms whose total degree in `vars` is below `n`.
    pub fn truncate_in(&self, vars: &[u32], n: u32) -> Poly {
        let kept = self.terms().iter().filter(|(m, _)| {
            m.pairs().iter().filter(|p| vars.contains(&p.0)).map(|p| p.1.max(0) as u32).sum::<u32>()
                < n
        });
        Poly::from_sorted_terms(kept.cloned().collect())
    }

    /// The value with `var` set to the rational `value` (other variables stay).
    pub fn eval_var(&self, var: u32, value: &Rational) -> Poly {
        self.substitute(var, &Poly::constant(value.clone()))
    }

    /// `(unit, primitive)` with `self = unit · primitive`, where `primitive` has coprime
    /// integer coefficients and a positive leading (lex-largest) coefficient. Zero gives
    /// `(0, 0)`.
    pub fn normalized(&self) -> (Rational, Poly) {
        let Some((_, lead)) = self.terms().first() else {
            return (Rational::ZERO, Poly::zero());
        };
        let mut unit = self.content();
        if lead.is_negative() {
            unit = unit.neg();
        }
        let inv = unit.recip().unwrap_or(Rational::ONE);
        (unit, self.scale(&inv))
    }

    /// The primitive, sign-normalised associate (see [`Poly::normalized`]).
    pub fn primitive(&self) -> Poly {
        self.normalized().1
    }

    /// A total order on polynomials used to list factors deterministically: fewer variables,
    /// then lower total degree, then fewer terms, then term by term.
    pub fn cmp_canonical(&self, other: &Poly) -> Ordering {
        self.variables()
            .len()
            .cmp(&other.variables().len())
            .then(self.total_degree().cmp(&other.total_degree()))
            .then(self.len().cmp(&other.len()))
            .then_with(|| {
                for ((ma, ca), (mb, cb)) in self.terms().iter().zip(other.terms()) {
                    let o = mb.cmp(ma).then(ca.cmp(cb));
                    if o != Ordering::Equal {
                        return o;
                    }
                }
                Ordering::Equal
            })
    }

    /// The quotient if `divisor` divides `self` exactly (over Q); `None` otherwise, or when
    /// `divisor` is zero.
    pub fn div_exact(&self, divisor: &Poly) -> Option<Poly> {
        if divisor.is_zero() {
            return None;
        }
        if self.is_zero() {
            return Some(Poly::zero());
        }
        if let Some((m, c)) = divisor.as_term() {
            let inv_m = m.inverse();
            let inv_c = c.recip()?;
            let q = self.mul_term(&inv_m, &inv_c);
            return q.is_polynomial().then_some(q);
        }
        let x = divisor.main_var()?;
        let b = divisor.coefficients_in(x);
        let n = b.len() - 1;
        let mut r = self.coefficients_in(x);
        if r.len() < b.len() {
            return None;
        }
        let lc = &b[n];
        let mut q = vec![Poly::zero(); r.len() - n];
        for k in (0..q.len()).rev() {
            if r[k + n].is_zero() {
                continue;
            }
            let qk = r[k + n].div_exact(lc)?;
            for (j, bj) in b.iter().enumerate() {
                if !bj.is_zero() {
                    r[k + j] = r[k + j].sub(&qk.mul(bj));
                }
            }
            q[k] = qk;
        }
        if r[..n].iter().any(|c| !c.is_zero()) {
            return None;
        }
        Some(Poly::from_coefficients_in(x, &q))
    }

    /// Whether `divisor` divides `self` exactly.
    pub fn is_divisible_by(&self, divisor: &Poly) -> bool {
        self.div_exact(divisor).is_some()
    }

    /// The largest `k` with `factor^k | self`, at most `cap` (`cap` for the zero polynomial),
    /// and the cofactor `self / factor^k`.
    pub fn multiplicity_of(&self, factor: &Poly, cap: u32) -> (u32, Poly) {
        let mut k = 0;
        let mut rest = self.clone();
        if self.is_zero() || factor.as_constant().is_some() {
            return (if self.is_zero() { cap } else { 0 }, rest);
        }
        while k < cap {
            match rest.div_exact(factor) {
                Some(q) => {
                    rest = q;
                    k += 1;
                }
                None => break,
            }
        }
        (k, rest)
    }

    /// The sparse pseudo-remainder of `self` by `b` in `var`: repeatedly
    /// `r ← lc(b)·r − lc(r)·var^(deg r − deg b)·b` until `deg r < deg b`. It differs from the
    /// classical pseudo-remainder by a power of `lc(b)`, which primitive PRS removes anyway.
    pub fn pseudo_rem(&self, b: &Poly, var: u32) -> Poly {
        let bc = b.coefficients_in(var);
        let n = bc.len() - 1;
        let lc = &bc[n];
        let mut r = self.coefficients_in(var);
        while r.len() > n && !r.is_empty() {
            let d = r.len() - 1;
            let top = r[d].clone();
            for c in r.iter_mut() {
                *c = c.mul(lc);
            }
            for (j, bj) in bc.iter().enumerate() {
                let idx = d - n + j;
                r[idx] = r[idx].sub(&top.mul(bj));
            }
            while r.last().is_some_and(Poly::is_zero) {
                r.pop();
            }
        }
        Poly::from_coefficients_in(var, &r)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn x() -> Poly {
        Poly::var(0)
    }
    fn y() -> Poly {
        Poly::var(1)
    }
    fn int(n: i64) -> Poly {
        Poly::constant(Rational::int(n))
    }

    #[test]
    fn exact_division_recovers_factors() {
        let a = x().add(&y()).pow(2).add(&int(3));
        let b = x().mul(&y()).sub(&int(1));
        let ab = a.mul(&b);
        assert_eq!(ab.div_exact(&a), Some(b.clone()));
        assert_eq!(ab.div_exact(&b), Some(a.clone()));
        assert_eq!(ab.div_exact(&x().sub(&y())), None);
        assert_eq!(a.div_exact(&ab), None);
        assert_eq!(ab.multiplicity_of(&b, 5).0, 1);
        assert_eq!(ab.mul(&b).multiplicity_of(&b, 5), (2, a.clone()));
        assert_eq!(x().pow(3).div_exact(&x().pow(2)), Some(x()));
        assert_eq!(x().div_exact(&x().pow(2)), None);
    }

    #[test]
    fn coefficients_substitution_and_derivative() {
        let p = x().pow(2).mul(&y()).add(&x().mul(&int(3))).add(&y().pow(2));
        let c = p.coefficients_in(0);
        assert_eq!(c, vec![y().pow(2), int(3), y()]);
        assert_eq!(Poly::from_coefficients_in(0, &c), p);
        assert_eq!(p.derivative(0), x().mul(&y()).mul(&int(2)).add(&int(3)));
        assert_eq!(p.substitute(1, &x()), x().pow(3).add(&x().mul(&int(3))).add(&x().pow(2)));
        let shifted = x().pow(2).shift_var(0, &Rational::int(1));
        assert_eq!(shifted, x().pow(2).add(&x().mul(&int(2))).add(&int(1)));
        assert_eq!(p.degree_in_vars(&[0, 1]), 3);
        let (unit, prim) = p.scale(&Rational::new(-2, 3).unwrap()).normalized();
        assert_eq!((unit, prim), (Rational::new(-2, 3).unwrap(), p));
    }

    #[test]
    fn pseudo_remainder_is_in_the_ideal() {
        let a = x().pow(3).mul(&y()).add(&x()).add(&int(1));
        let b = x().mul(&y().add(&int(1))).sub(&int(2));
        let r = a.pseudo_rem(&b, 0);
        assert_eq!(r.degree_in(0), 0);
        // lc(b)^k · a − r is a multiple of b for the k the sparse algorithm used (here 3).
        let lc = y().add(&int(1));
        assert!(lc.pow(3).mul(&a).sub(&r).is_divisible_by(&b));
    }
}
