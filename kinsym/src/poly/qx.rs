//! Dense univariate polynomials over Q, for the Bézout identities of Hensel lifting.
//!
//! Multivariate factorisation lifts a factorisation of `F(x, a)` in `Q[x]` to one of
//! `F(x, y)` in `Q[[y − a]][x]`; each lifting step solves `g₀·δh + h₀·δg = e` in `Q[x]`, which
//! needs division with remainder and the extended Euclidean algorithm over a field. The
//! degrees involved are small, so plain rational arithmetic is the simplest exact choice.

use crate::number::Rational;

/// A polynomial over Q, lowest degree first, no trailing zero.
pub(crate) type Qx = Vec<Rational>;

pub(crate) fn trim(mut a: Qx) -> Qx {
    while a.last().is_some_and(Rational::is_zero) {
        a.pop();
    }
    a
}

pub(crate) fn add(a: &Qx, b: &Qx) -> Qx {
    let n = a.len().max(b.len());
    trim(
        (0..n)
            .map(|i| {
                let x = a.get(i).cloned().unwrap_or(Rational::ZERO);
                match b.get(i) {
                    Some(y) => x.add(y),
                    None => x,
                }
            })
            .collect(),
    )
}

pub(crate) fn sub(a: &Qx, b: &Qx) -> Qx {
    let nb: Qx = b.iter().map(Rational::neg).collect();
    add(a, &nb)
}

pub(crate) fn mul(a: &Qx, b: &Qx) -> Qx {
    if a.is_empty() || b.is_empty() {
        return Vec::new();
    }
    let mut out = vec![Rational::ZERO; a.len() + b.len() - 1];
    for (i, x) in a.iter().enumerate() {
        if x.is_zero() {
            continue;
        }
        for (j, y) in b.iter().enumerate() {
            out[i + j] = out[i + j].add(&x.mul(y));
        }
    }
    trim(out)
}

/// `(quotient, remainder)` for a non-zero divisor.
pub(crate) fn div_rem(a: &Qx, b: &Qx) -> (Qx, Qx) {
    let db = b.len() - 1;
    if a.len() < b.len() {
        return (Vec::new(), a.clone());
    }
    let inv_lc = b[db].recip().unwrap_or(Rational::ONE);
    let mut r = a.clone();
    let mut q = vec![Rational::ZERO; a.len() - db];
    for k in (0..q.len()).rev() {
        let c = r[k + db].mul(&inv_lc);
        if !c.is_zero() {
            for (j, y) in b.iter().enumerate() {
                r[k + j] = r[k + j].sub(&c.mul(y));
            }
        }
        q[k] = c;
    }
    (trim(q), trim(r))
}

/// `(s, t)` with `s·a + t·b = 1`, for coprime `a`, `b`; `None` if they are not coprime.
pub(crate) fn bezout(a: &Qx, b: &Qx) -> Option<(Qx, Qx)> {
    let (mut r0, mut r1) = (a.clone(), b.clone());
    let (mut s0, mut s1): (Qx, Qx) = (vec![Rational::ONE], Vec::new());
    let (mut t0, mut t1): (Qx, Qx) = (Vec::new(), vec![Rational::ONE]);
    while !r1.is_empty() {
        let (q, r) = div_rem(&r0, &r1);
        let s2 = sub(&s0, &mul(&q, &s1));
        let t2 = sub(&t0, &mul(&q, &t1));
        (r0, r1) = (r1, r);
        (s0, s1) = (s1, s2);
        (t0, t1) = (t1, t2);
    }
    if r0.len() != 1 {
        return None;
    }
    let k = r0[0].recip()?;
    let scale = |v: &Qx| trim(v.iter().map(|c| c.mul(&k)).collect());
    Some((scale(&s0), scale(&t0)))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn q(c: &[i64]) -> Qx {
        trim(c.iter().map(|&x| Rational::int(x)).collect())
    }

    #[test]
    fn bezout_identity_holds() {
        let (a, b) = (q(&[1, 0, 1]), q(&[-1, 1]));
        let (s, t) = bezout(&a, &b).unwrap();
        assert_eq!(add(&mul(&s, &a), &mul(&t, &b)), q(&[1]));
        assert!(bezout(&q(&[-1, 0, 1]), &q(&[1, 1])).is_none());
        let (quo, rem) = div_rem(&q(&[1, 2, 1]), &q(&[1, 1]));
        assert_eq!((quo, rem), (q(&[1, 1]), Vec::new()));
    }
}
