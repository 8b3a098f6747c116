//! Greatest common divisors of multivariate polynomials over Q, and contents.
//!
//! The algorithm is the recursive primitive PRS over `Z[x₁…x_k][x₀]` (Collins; Knuth TAOCP
//! 4.6.1, Algorithm E): split off the content in the main variable `x₀` (a gcd of polynomials
//! in fewer variables, computed recursively), run the primitive pseudo-remainder sequence on the
//! primitive parts, and multiply the gcd of the contents back. Taking the primitive part at
//! every step keeps the coefficients as small as they can be, at the price of the recursive
//! content computations; for the half-angle polynomials of 3–7-joint arms (a few variables,
//! degrees up to ~24) that is fast enough, and it is correct for every input. Polynomials in one
//! variable take a dense fast path ([`UPoly::gcd`]). Results are normalised: primitive integer
//! coefficients with a positive leading coefficient, so equal gcds compare equal.

use num_bigint::BigInt;
use num_integer::Integer;
use num_traits::{One, Signed, Zero};

use super::dense::UPoly;
use super::{Monomial, Poly};
use crate::number::Rational;

/// The greatest common divisor, normalised (primitive, positive leading coefficient); zero
/// only when both are zero. Constants have gcd 1 with everything non-zero.
///
/// # Example
/// ```
/// use kinsym::poly::{gcd, Poly};
/// let (x, y) = (Poly::var(0), Poly::var(1));
/// let common = x.add(&y);
/// let a = common.mul(&x.sub(&y));
/// let b = common.mul(&x.mul(&y).add(&Poly::one()));
/// assert_eq!(gcd(&a, &b), common);
/// ```
pub fn gcd(a: &Poly, b: &Poly) -> Poly {
    if a.is_zero() {
        return b.primitive();
    }
    if b.is_zero() {
        return a.primitive();
    }
    // Shared monomial factor: the minimum exponent of each variable in both.
    let (ma, mb) = (a.monomial_gcd(), b.monomial_gcd());
    let shared: Vec<(u32, i32)> = ma
        .pairs()
        .iter()
        .filter_map(|&(v, e)| {
            let f = mb.exponent(v);
            (f > 0 && e > 0).then_some((v, e.min(f)))
        })
        .collect();
    let a = a.mul_term(&ma.inverse(), &crate::number::Rational::ONE);
    let b = b.mul_term(&mb.inverse(), &crate::number::Rational::ONE);
    let g = gcd_rec(&a.primitive(), &b.primitive());
    g.mul_term(&Monomial::from_pairs(shared), &crate::number::Rational::ONE).primitive()
}

/// The least common multiple, normalised.
pub fn lcm(a: &Poly, b: &Poly) -> Poly {
    if a.is_zero() || b.is_zero() {
        return Poly::zero();
    }
    let g = gcd(a, b);
    a.div_exact(&g).map_or_else(|| a.mul(b), |q| q.mul(b)).primitive()
}

/// The content of `p` as a polynomial in `var`: the gcd of its coefficients (normalised).
pub fn content_in(p: &Poly, var: u32) -> Poly {
    let mut g = Poly::zero();
    for c in p.coefficients_in(var) {
        if c.is_zero() {
            continue;
        }
        g = if g.is_zero() { c.primitive() } else { gcd_rec(&g, &c.primitive()) };
        if g.as_constant().is_some() {
            return Poly::one();
        }
    }
    g
}

/// The primitive part of `p` in `var` (normalised): `p / content_in(p, var)`.
pub fn primitive_part_in(p: &Poly, var: u32) -> Poly {
    let c = content_in(p, var);
    p.div_exact(&c).unwrap_or_else(|| p.clone()).primitive()
}

/// gcd of two normalised polynomials without a monomial factor in common handling.
fn gcd_rec(a: &Poly, b: &Poly) -> Poly {
    if a.is_zero() {
        return b.primitive();
    }
    if b.is_zero() {
        return a.primitive();
    }
    if a.as_constant().is_some() || b.as_constant().is_some() {
        return Poly::one();
    }
    if a == b {
        return a.primitive();
    }
    let (Some(xa), Some(xb)) = (a.main_var(), b.main_var()) else {
        return Poly::one();
    };
    if coprime_by_images(a, b) {
        return Poly::one();
    }
    let x = xa.min(xb);
    // A polynomial free of x shares only its factors with the content of the other.
    if xa != x {
        return gcd_rec(a, &content_in(b, x));
    }
    if xb != x {
        return gcd_rec(&content_in(a, x), b);
    }
    let (va, vb) = (a.variables(), b.variables());
    if va.len() == 1 && vb.len() == 1 {
        if let (Some((_, ua)), Some((_, ub))) = (UPoly::from_poly(a, x), UPoly::from_poly(b, x)) {
            return ua.gcd(&ub).to_poly(x).primitive();
        }
    }
    if let Some(g) = heuristic_gcd(a, b, x) {
        return g;
    }
    let (ca, cb) = (content_in(a, x), content_in(b, x));
    let c = gcd_rec(&ca, &cb);
    let pa = a.div_exact(&ca).unwrap_or_else(|| a.clone()).primitive();
    let pb = b.div_exact(&cb).unwrap_or_else(|| b.clone()).primitive();
    let h = primitive_prs(pa, pb, x);
    c.mul(&h).primitive()
}

/// A sufficient test for `gcd(a, b) = 1`: for every variable `v` of both, some integer point
/// of the other variables where the leading coefficients in `v` do not vanish gives images
/// with a constant univariate gcd. The true gcd `g` divides both, so `lc_v(g)` does not
/// vanish there either and `deg_v g = deg_v gcd(images) = 0`; a variable missing from one of
/// them cannot occur in `g` at all. `false` means "not proven", not "not coprime".
fn coprime_by_images(a: &Poly, b: &Poly) -> bool {
    let (va, vb) = (a.variables(), b.variables());
    let common: Vec<u32> = va.iter().copied().filter(|v| vb.contains(v)).collect();
    if common.is_empty() {
        // The gcd's variables are common to both.
        return true;
    }
    if va.len() == 1 && vb.len() == 1 {
        // One shared variable: the dense univariate gcd is exact and cheap.
        return false;
    }
    'vars: for &v in &common {
        let others: Vec<u32> = va
            .iter()
            .chain(&vb)
            .copied()
            .filter(|&w| w != v)
            .collect::<std::collections::BTreeSet<_>>()
            .into_iter()
            .collect();
        let (la, lb) = (a.leading_coefficient_in(v), b.leading_coefficient_in(v));
        for point in small_points(others.len(), 4) {
            let at = |p: &Poly| {
                others.iter().zip(&point).fold(p.clone(), |acc, (&w, &x)| {
                    acc.eval_var(w, &crate::number::Rational::int(x))
                })
            };
            if at(&la).is_zero() || at(&lb).is_zero() {
                continue;
            }
            let (Some((_, ua)), Some((_, ub))) =
                (UPoly::from_poly(&at(a), v), UPoly::from_poly(&at(b), v))
            else {
                continue;
            };
            if ua.gcd(&ub).deg() == 0 {
                continue 'vars;
            }
        }
        return false;
    }
    true
}

/// A few integer points in `k` dimensions, deterministic and spread out (not all small, so
/// that special values such as 0 and ±1 do not always vanish a leading coefficient).
fn small_points(k: usize, count: usize) -> Vec<Vec<i64>> {
    const SEEDS: [i64; 8] = [3, -2, 5, 7, -4, 11, -6, 13];
    (0..count)
        .map(|j| (0..k).map(|i| SEEDS[(i * 3 + j * 5) % SEEDS.len()] + j as i64).collect())
        .collect()
}

/// The largest absolute value of a coefficient of an integer polynomial.
fn max_norm(p: &Poly) -> BigInt {
    p.terms().iter().map(|(_, c)| c.numer().abs()).max().unwrap_or_default()
}

/// The gcd over Z (integer content included) of two integer polynomials.
fn gcd_with_content(a: &Poly, b: &Poly) -> Poly {
    let c = a.content().gcd(&b.content());
    gcd(a, b).scale(&c)
}

/// GCDHEU (Char, Geddes & Gonnet 1989): evaluate the main variable at a large integer ξ,
/// take the gcd of the images (recursively, with contents), rebuild a candidate from the
/// symmetric ξ-adic digits of its coefficients, and accept it if it divides both. For
/// ξ > 2·min(‖a‖∞, ‖b‖∞) + 1 an accepted candidate is the gcd; after a few failed values of ξ
/// the caller falls back to the PRS. Inputs are primitive integer polynomials.
fn heuristic_gcd(a: &Poly, b: &Poly, x: u32) -> Option<Poly> {
    let (na, nb) = (max_norm(a), max_norm(b));
    let min = na.clone().min(nb.clone());
    let bound: BigInt = &min * 2 + 29;
    // ξ as in SymPy's heugcd: large enough for the theorem, not much larger.
    let lca = max_norm(&a.leading_coefficient_in(x)).max(BigInt::one());
    let lcb = max_norm(&b.leading_coefficient_in(x)).max(BigInt::one());
    let from_lc: BigInt = (&na / &lca).min(&nb / &lcb) * 2 + 2;
    let mut xi: BigInt = bound.clone().min(bound.sqrt() * 99).max(from_lc);
    if xi < &min * 2 + 2 {
        xi = &min * 2 + 2;
    }
    let max_deg = a.degree_in(x).max(b.degree_in(x));
    for _ in 0..6 {
        // The candidate has at most max_deg + 1 digits; give up on absurd sizes.
        if xi.bits() * u64::from(max_deg + 1) > 200_000 {
            return None;
        }
        let xr = Rational::from_bigints(xi.clone(), BigInt::one())?;
        let (fa, fb) = (a.eval_var(x, &xr), b.eval_var(x, &xr));
        if !fa.is_zero() && !fb.is_zero() {
            let h = gcd_with_content(&fa, &fb);
            let cand = interpolate(&h, x, &xi).primitive();
            if cand.as_constant().is_some() {
                // pp = 1 divides both: by the theorem the gcd is 1.
                return Some(Poly::one());
            }
            if a.is_divisible_by(&cand) && b.is_divisible_by(&cand) {
                return Some(cand);
            }
            // Otherwise the cofactor's reconstruction may succeed where the gcd's did not.
            let ca = fa.div_exact(&h).map(|q| interpolate(&q, x, &xi));
            if let Some(ca) = ca {
                if let Some(g) = a.div_exact(&ca) {
                    let g = g.primitive();
                    if !ca.is_zero() && b.is_divisible_by(&g) && g.degree_in(x) > 0 {
                        return Some(g);
                    }
                }
            }
        }
        xi = &xi * 73794 / 27011;
    }
    None
}

/// The polynomial in `x` whose coefficients (in the other variables) are the symmetric
/// ξ-adic digits of the coefficients of `h`.
fn interpolate(h: &Poly, x: u32, xi: &BigInt) -> Poly {
    let half: BigInt = xi / 2;
    let mut terms = Vec::new();
    for (m, c) in h.terms() {
        let mut v = c.numer();
        let mut i = 0i32;
        while !v.is_zero() {
            let mut d = v.mod_floor(xi);
            if d > half {
                d -= xi;
            }
            if !d.is_zero() {
                let r = Rational::from_bigints(d.clone(), BigInt::one()).unwrap_or(Rational::ZERO);
                terms.push((m.mul(&Monomial::var(x, i)), r));
            }
            v = (v - d) / xi;
            i += 1;
        }
    }
    Poly::from_terms(terms)
}

/// The gcd of two polynomials primitive in `x`, by the primitive PRS.
fn primitive_prs(mut a: Poly, mut b: Poly, x: u32) -> Poly {
    if a.degree_in(x) < b.degree_in(x) {
        std::mem::swap(&mut a, &mut b);
    }
    loop {
        if b.is_zero() {
            return a.primitive();
        }
        if b.degree_in(x) == 0 {
            // A non-zero remainder free of x: the primitive parts are coprime in x.
            return Poly::one();
        }
        let r = a.pseudo_rem(&b, x);
        a = b;
        b = if r.is_zero() { r } else { primitive_part_in(&r, x) };
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::number::Rational;

    fn x() -> Poly {
        Poly::var(0)
    }
    fn y() -> Poly {
        Poly::var(1)
    }
    fn z() -> Poly {
        Poly::var(2)
    }
    fn int(n: i64) -> Poly {
        Poly::constant(Rational::int(n))
    }

    #[test]
    fn gcd_of_known_products() {
        let common = x().mul(&y()).add(&z().pow(2)).sub(&int(1));
        let a = common.mul(&x().add(&int(2))).mul(&y().sub(&z()));
        let b = common.mul(&common).mul(&x().sub(&y().mul(&z())));
        assert_eq!(gcd(&a, &b), common.primitive());
        assert_eq!(gcd(&a.scale(&Rational::new(3, 7).unwrap()), &b), common.primitive());
        assert_eq!(gcd(&x().pow(3).mul(&y()), &x().pow(2).mul(&z())), x().pow(2));
        assert_eq!(gcd(&x().add(&int(1)), &x().sub(&int(1))), Poly::one());
        assert_eq!(gcd(&Poly::zero(), &a.scale(&Rational::int(-2))), a.primitive());
        let l = lcm(&a, &b);
        assert!(l.is_divisible_by(&a) && l.is_divisible_by(&b));
    }

    /// A random polynomial in three variables with small coefficients and degrees.
    fn arb_poly() -> impl proptest::strategy::Strategy<Value = Poly> {
        use proptest::prelude::*;
        proptest::collection::vec((-4i64..=4, 0i32..3, 0i32..3, 0i32..2), 1..5).prop_map(|terms| {
            Poly::from_terms(terms.into_iter().map(|(c, a, b, d)| {
                (Monomial::from_pairs(vec![(0, a), (1, b), (2, d)]), Rational::int(c))
            }))
        })
    }

    proptest::proptest! {
        #![proptest_config(proptest::prelude::ProptestConfig::with_cases(48))]
        /// gcd(c·a, c·b) is c times gcd(a, b), so it is divisible by c and divides both.
        #[test]
        fn gcd_recovers_the_common_factor(c in arb_poly(), a in arb_poly(), b in arb_poly()) {
            proptest::prop_assume!(!c.is_zero() && !a.is_zero() && !b.is_zero());
            let (ca, cb) = (c.mul(&a), c.mul(&b));
            let g = gcd(&ca, &cb);
            proptest::prop_assert!(g.is_divisible_by(&c), "{g:?} lacks {c:?}");
            proptest::prop_assert!(ca.is_divisible_by(&g) && cb.is_divisible_by(&g));
            // Nothing more is common: the cofactors are coprime.
            let (qa, qb) = (ca.div_exact(&g).unwrap(), cb.div_exact(&g).unwrap());
            proptest::prop_assert_eq!(gcd(&qa, &qb), Poly::one());
            proptest::prop_assert_eq!(g.clone(), c.mul(&gcd(&a, &b)).primitive());
        }
    }

    #[test]
    fn contents_in_a_variable() {
        let c = y().pow(2).add(&int(1));
        let p = c.mul(&x().pow(2).add(&y()));
        assert_eq!(content_in(&p, 0), c);
        assert_eq!(primitive_part_in(&p, 0), x().pow(2).add(&y()));
    }
}
