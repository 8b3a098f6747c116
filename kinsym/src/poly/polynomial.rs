//! Sparse multivariate (Laurent) polynomials with exact rational coefficients.
//!
//! A [`Poly`] is a sorted list of terms with non-zero coefficients, so two equal polynomials
//! have equal representations. Variables are plain `u32` indices whose meaning belongs to the
//! caller (the trigonometric normal form maps them to `sin qᵢ`, `cos qᵢ`, parameters and
//! opaque atoms). Exponents are `i32` and may be negative where the caller allows Laurent
//! monomials. Monomials are ordered lexicographically with variable 0 most significant, which
//! is a monomial order (compatible with multiplication) on non-negative exponents.

use std::cmp::Ordering;

use rustc_hash::FxHashMap;

use crate::number::Rational;

/// A monomial: `(variable, exponent)` pairs sorted by variable, no zero exponent.
#[derive(Clone, PartialEq, Eq, Hash, Default, Debug)]
pub struct Monomial(Box<[(u32, i32)]>);

impl Monomial {
    /// The monomial 1.
    pub fn one() -> Monomial {
        Monomial(Box::new([]))
    }

    /// The monomial `var^exp` (1 if `exp` is 0).
    pub fn var(var: u32, exp: i32) -> Monomial {
        if exp == 0 {
            Monomial::one()
        } else {
            Monomial(Box::new([(var, exp)]))
        }
    }

    /// Builds a monomial from pairs in any order, merging repeats and dropping zeros.
    pub fn from_pairs(mut pairs: Vec<(u32, i32)>) -> Monomial {
        pairs.sort_unstable_by_key(|p| p.0);
        let mut out: Vec<(u32, i32)> = Vec::with_capacity(pairs.len());
        for (v, e) in pairs {
            match out.last_mut() {
                Some(last) if last.0 == v => last.1 += e,
                _ => out.push((v, e)),
            }
        }
        out.retain(|p| p.1 != 0);
        Monomial(out.into())
    }

    /// The `(variable, exponent)` pairs.
    pub fn pairs(&self) -> &[(u32, i32)] {
        &self.0
    }

    /// Whether this is the monomial 1.
    pub fn is_one(&self) -> bool {
        self.0.is_empty()
    }

    /// The exponent of `var`.
    pub fn exponent(&self, var: u32) -> i32 {
        self.0.iter().find(|p| p.0 == var).map_or(0, |p| p.1)
    }

    /// The product of two monomials.
    pub fn mul(&self, other: &Monomial) -> Monomial {
        let (a, b) = (&self.0, &other.0);
        let mut out = Vec::with_capacity(a.len() + b.len());
        let (mut i, mut j) = (0, 0);
        while i < a.len() && j < b.len() {
            match a[i].0.cmp(&b[j].0) {
                Ordering::Less => {
                    out.push(a[i]);
                    i += 1;
                }
                Ordering::Greater => {
                    out.push(b[j]);
                    j += 1;
                }
                Ordering::Equal => {
                    let e = a[i].1 + b[j].1;
                    if e != 0 {
                        out.push((a[i].0, e));
                    }
                    i += 1;
                    j += 1;
                }
            }
        }
        out.extend_from_slice(&a[i..]);
        out.extend_from_slice(&b[j..]);
        Monomial(out.into())
    }

    /// The monomial with every exponent negated.
    pub fn inverse(&self) -> Monomial {
        Monomial(self.0.iter().map(|&(v, e)| (v, -e)).collect())
    }

    /// The monomial with `var` removed.
    pub fn without(&self, var: u32) -> Monomial {
        Monomial(self.0.iter().copied().filter(|p| p.0 != var).collect())
    }

    /// The total degree (sum of exponents).
    pub fn degree(&self) -> i64 {
        self.0.iter().map(|p| i64::from(p.1)).sum()
    }
}

impl Ord for Monomial {
    /// Lexicographic order on exponent vectors, variable 0 most significant.
    fn cmp(&self, other: &Monomial) -> Ordering {
        let (a, b) = (&self.0, &other.0);
        let (mut i, mut j) = (0, 0);
        loop {
            match (a.get(i), b.get(j)) {
                (None, None) => return Ordering::Equal,
                (Some(&(_, e)), None) => return e.cmp(&0),
                (None, Some(&(_, e))) => return 0.cmp(&e),
                (Some(&(va, ea)), Some(&(vb, eb))) => match va.cmp(&vb) {
                    Ordering::Equal => {
                        if ea != eb {
                            return ea.cmp(&eb);
                        }
                        i += 1;
                        j += 1;
                    }
                    // `a` has a variable that `b` lacks (exponent 0 there).
                    Ordering::Less => return ea.cmp(&0),
                    Ordering::Greater => return 0.cmp(&eb),
                },
            }
        }
    }
}

impl PartialOrd for Monomial {
    fn partial_cmp(&self, other: &Monomial) -> Option<Ordering> {
        Some(self.cmp(other))
    }
}

/// A polynomial: terms sorted by decreasing monomial, no zero coefficient.
#[derive(Clone, PartialEq, Eq, Hash, Default, Debug)]
pub struct Poly {
    terms: Vec<(Monomial, Rational)>,
}

impl Poly {
    /// The zero polynomial.
    pub fn zero() -> Poly {
        Poly::default()
    }

    /// A constant.
    pub fn constant(c: Rational) -> Poly {
        if c.is_zero() {
            Poly::zero()
        } else {
            Poly { terms: vec![(Monomial::one(), c)] }
        }
    }

    /// The polynomial 1.
    pub fn one() -> Poly {
        Poly::constant(Rational::ONE)
    }

    /// The polynomial `var`.
    pub fn var(var: u32) -> Poly {
        Poly { terms: vec![(Monomial::var(var, 1), Rational::ONE)] }
    }

    /// `c · m`.
    pub fn term(m: Monomial, c: Rational) -> Poly {
        if c.is_zero() {
            Poly::zero()
        } else {
            Poly { terms: vec![(m, c)] }
        }
    }

    /// Collects terms in any order, merging equal monomials and dropping zeros.
    pub fn from_terms(terms: impl IntoIterator<Item = (Monomial, Rational)>) -> Poly {
        let mut map: FxHashMap<Monomial, Rational> = FxHashMap::default();
        for (m, c) in terms {
            match map.get_mut(&m) {
                Some(acc) => *acc = acc.add(&c),
                None => {
                    map.insert(m, c);
                }
            }
        }
        let mut terms: Vec<(Monomial, Rational)> =
            map.into_iter().filter(|(_, c)| !c.is_zero()).collect();
        terms.sort_unstable_by(|a, b| b.0.cmp(&a.0));
        Poly { terms }
    }

    /// Wraps terms that are already sorted by decreasing monomial, distinct and non-zero.
    pub(crate) fn from_sorted_terms(terms: Vec<(Monomial, Rational)>) -> Poly {
        debug_assert!(terms.windows(2).all(|w| w[0].0 > w[1].0), "terms out of order");
        debug_assert!(terms.iter().all(|(_, c)| !c.is_zero()), "zero coefficient");
        Poly { terms }
    }

    /// The terms, by decreasing monomial.
    pub fn terms(&self) -> &[(Monomial, Rational)] {
        &self.terms
    }

    /// The number of terms.
    pub fn len(&self) -> usize {
        self.terms.len()
    }

    /// Whether this is the zero polynomial.
    pub fn is_zero(&self) -> bool {
        self.terms.is_empty()
    }

    /// Whether there is no term (the zero polynomial).
    pub fn is_empty(&self) -> bool {
        self.terms.is_empty()
    }

    /// The value if the polynomial is a constant.
    pub fn as_constant(&self) -> Option<Rational> {
        match self.terms.as_slice() {
            [] => Some(Rational::ZERO),
            [(m, c)] if m.is_one() => Some(c.clone()),
            _ => None,
        }
    }

    /// The single term if the polynomial is a monomial times a non-zero constant.
    pub fn as_term(&self) -> Option<(&Monomial, &Rational)> {
        match self.terms.as_slice() {
            [(m, c)] => Some((m, c)),
            _ => None,
        }
    }

    /// `self + other`.
    pub fn add(&self, other: &Poly) -> Poly {
        let (a, b) = (&self.terms, &other.terms);
        let mut out = Vec::with_capacity(a.len() + b.len());
        let (mut i, mut j) = (0, 0);
        while i < a.len() && j < b.len() {
            match a[i].0.cmp(&b[j].0) {
                Ordering::Greater => {
                    out.push(a[i].clone());
                    i += 1;
                }
                Ordering::Less => {
                    out.push(b[j].clone());
                    j += 1;
                }
                Ordering::Equal => {
                    let c = a[i].1.add(&b[j].1);
                    if !c.is_zero() {
                        out.push((a[i].0.clone(), c));
                    }
                    i += 1;
                    j += 1;
                }
            }
        }
        out.extend_from_slice(&a[i..]);
        out.extend_from_slice(&b[j..]);
        Poly { terms: out }
    }

    /// `self - other`.
    pub fn sub(&self, other: &Poly) -> Poly {
        self.add(&other.neg())
    }

    /// `-self`.
    pub fn neg(&self) -> Poly {
        Poly { terms: self.terms.iter().map(|(m, c)| (m.clone(), c.neg())).collect() }
    }

    /// `c · self`.
    pub fn scale(&self, c: &Rational) -> Poly {
        if c.is_zero() {
            return Poly::zero();
        }
        Poly { terms: self.terms.iter().map(|(m, k)| (m.clone(), k.mul(c))).collect() }
    }

    /// `c · m · self`.
    pub fn mul_term(&self, m: &Monomial, c: &Rational) -> Poly {
        if c.is_zero() {
            return Poly::zero();
        }
        // Multiplying by a monomial preserves the order of the terms.
        Poly { terms: self.terms.iter().map(|(n, k)| (n.mul(m), k.mul(c))).collect() }
    }

    /// `self · other`.
    pub fn mul(&self, other: &Poly) -> Poly {
        if self.is_zero() || other.is_zero() {
            return Poly::zero();
        }
        if let Some((m, c)) = other.as_term() {
            return self.mul_term(m, c);
        }
        if let Some((m, c)) = self.as_term() {
            return other.mul_term(m, c);
        }
        let pairs = self
            .terms
            .iter()
            .flat_map(|(ma, ca)| other.terms.iter().map(move |(mb, cb)| (ma.mul(mb), ca.mul(cb))));
        Poly::from_terms(pairs)
    }

    /// `self^n`.
    pub fn pow(&self, n: u32) -> Poly {
        let mut result = Poly::one();
        let mut base = self.clone();
        let mut e = n;
        while e > 0 {
            if e & 1 == 1 {
                result = result.mul(&base);
            }
            e >>= 1;
            if e > 0 {
                base = base.mul(&base);
            }
        }
        result
    }

    /// The variables that occur, sorted.
    pub fn variables(&self) -> Vec<u32> {
        let mut vars: Vec<u32> =
            self.terms.iter().flat_map(|(m, _)| m.pairs().iter().map(|p| p.0)).collect();
        vars.sort_unstable();
        vars.dedup();
        vars
    }

    /// The gcd of the coefficients (non-negative; 0 for the zero polynomial).
    pub fn content(&self) -> Rational {
        self.terms.iter().fold(Rational::ZERO, |g, (_, c)| g.gcd(c))
    }

    /// The monomial of minimal exponents: the largest monomial dividing every term
    /// (exponents may be negative for Laurent polynomials).
    pub fn monomial_gcd(&self) -> Monomial {
        let pairs = self
            .variables()
            .into_iter()
            .map(|v| (v, self.terms.iter().map(|(m, _)| m.exponent(v)).min().unwrap_or(0)))
            .collect();
        Monomial::from_pairs(pairs)
    }

    /// Evaluates at `values[var]` in floating point.
    pub fn eval(&self, values: &[f64]) -> f64 {
        self.terms
            .iter()
            .map(|(m, c)| {
                m.pairs().iter().fold(c.to_f64(), |acc, &(v, e)| acc * values[v as usize].powi(e))
            })
            .sum()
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

    #[test]
    fn ring_identities() {
        let a = x().add(&y());
        let b = x().sub(&y());
        let lhs = a.mul(&b);
        let rhs = x().pow(2).sub(&y().pow(2));
        assert_eq!(lhs, rhs);
        assert!(a.sub(&a).is_zero());
        assert_eq!(a.pow(3).len(), 4);
    }

    #[test]
    fn lex_order_is_a_monomial_order() {
        let m = |p: Vec<(u32, i32)>| Monomial::from_pairs(p);
        let (a, b, c) = (m(vec![(0, 1)]), m(vec![(1, 5)]), m(vec![(1, 1), (2, 2)]));
        assert!(a > b && b > c);
        // a > b implies a·c > b·c.
        assert!(a.mul(&c) > b.mul(&c));
    }

    #[test]
    fn content_and_monomial_gcd() {
        let six = Rational::int(6);
        let p = Poly::from_terms([
            (Monomial::from_pairs(vec![(0, 2), (1, 1)]), six.clone()),
            (Monomial::from_pairs(vec![(0, 1), (1, 3)]), Rational::new(9, 2).unwrap()),
        ]);
        assert_eq!(p.content(), Rational::new(3, 2).unwrap());
        assert_eq!(p.monomial_gcd(), Monomial::from_pairs(vec![(0, 1), (1, 1)]));
    }
}
