//! Square-free decomposition and factorisation into irreducibles over Q.
//!
//! - Square-free decomposition: Yun's algorithm in the main variable, after splitting off the
//!   content (which is decomposed recursively in fewer variables).
//! - Univariate factorisation over Z (so over Q, by Gauss's lemma): Zassenhaus's algorithm.
//!   Factor modulo a small prime p that keeps the polynomial square-free (distinct-degree
//!   factorisation, then Cantor–Zassenhaus), chosen as the prime with the fewest modular
//!   factors among the first five good ones; lift the factorisation to p^(2^j) beyond twice the
//!   Mignotte-type bound |lc|·2ⁿ·(n+1)·‖f‖∞ by quadratic Hensel steps (von zur Gathen &
//!   Gerhard, *Modern Computer Algebra*, Alg. 15.10), one factor at a time; recombine by trying
//!   subsets of the lifted factors in increasing size (with the leading coefficient put in
//!   front, symmetric residues, exact trial division). The search is exhaustive, so the factors
//!   are proven irreducible.
//! - Multivariate factorisation: make the polynomial primitive in every variable, pick a main
//!   variable x and an integer point a for the others such that the leading coefficient does
//!   not vanish and F(x, a) stays square-free; factor F(x, a) as above; lift that
//!   factorisation in `Q[[y − a]][x]` by linear Hensel lifting in the total degree of `y − a`
//!   (the leading coefficient is inverted as a power series, so the lifted factors are monic),
//!   up to the precision at which `lc(F)·Π(subset)` determines a true factor; recombine by
//!   subsets with trial division. This is exhaustive too, so a factor is proven irreducible
//!   unless the number of subset trials exceeds a budget or no good evaluation point is found,
//!   in which case it is returned as one factor flagged `proven_irreducible = false`.

use num_bigint::BigInt;
use num_integer::Integer;
use num_traits::{One, Signed, ToPrimitive, Zero};
use rustc_hash::FxHashMap;

use super::dense::UPoly;
use super::gcd::{content_in, gcd};
use super::modp::{self, Fp};
use super::qx::{self, Qx};
use super::{Monomial, Poly};
use crate::number::Rational;

/// Subset trials allowed in one recombination before giving up on a proof.
const RECOMBINATION_BUDGET: usize = 200_000;

/// One irreducible factor and its multiplicity.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Factor {
    /// The factor: primitive integer coefficients, positive leading coefficient.
    pub poly: Poly,
    /// Its multiplicity.
    pub multiplicity: u32,
    /// Whether irreducibility over Q is proven (always, unless a search budget ran out).
    pub proven_irreducible: bool,
}

/// `p = unit · Π factorᵢ^multiplicityᵢ`.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Factorization {
    /// The constant factor.
    pub unit: Rational,
    /// The non-constant factors, in a canonical order ([`Poly::cmp_canonical`]).
    pub factors: Vec<Factor>,
}

impl Factorization {
    /// The product of the factorisation (equal to the polynomial it came from).
    pub fn expand(&self) -> Poly {
        self.factors
            .iter()
            .fold(Poly::constant(self.unit.clone()), |acc, f| acc.mul(&f.poly.pow(f.multiplicity)))
    }

    /// Whether every factor is proven irreducible.
    pub fn is_proven(&self) -> bool {
        self.factors.iter().all(|f| f.proven_irreducible)
    }
}

/// Factors a polynomial into irreducibles over Q.
///
/// # Example
/// ```
/// use kinsym::poly::{factor, Poly};
/// let (u, v) = (Poly::var(0), Poly::var(1));
/// let p = u.sub(&v).mul(&u.add(&v)).mul(&u.mul(&v).add(&Poly::one()).pow(2));
/// let f = factor(&p);
/// assert_eq!(f.factors.len(), 3);
/// assert!(f.is_proven());
/// assert_eq!(f.expand(), p);
/// ```
pub fn factor(p: &Poly) -> Factorization {
    let (unit, prim) = p.normalized();
    if prim.is_zero() || prim.as_constant().is_some() {
        return Factorization {
            unit: if prim.is_zero() { Rational::ZERO } else { unit },
            factors: Vec::new(),
        };
    }
    let mut factors: Vec<Factor> = Vec::new();
    let (_, parts) = squarefree(&prim);
    for (part, k) in parts {
        for (f, proven) in irreducible_factors(&part) {
            factors.push(Factor { poly: f, multiplicity: k, proven_irreducible: proven });
        }
    }
    // Normalisation may flip signs of factors; fix the unit so that the product is exact.
    factors.sort_by(|a, b| a.poly.cmp_canonical(&b.poly).then(a.multiplicity.cmp(&b.multiplicity)));
    let mut fz = Factorization { unit: Rational::ONE, factors };
    let prod = fz.expand();
    let ratio = p.terms().first().zip(prod.terms().first()).and_then(|(a, b)| a.1.div(&b.1));
    fz.unit = ratio.unwrap_or(Rational::ONE);
    fz
}

/// The square-free decomposition `p = unit · Π partᵢ^kᵢ` with pairwise coprime square-free
/// parts (normalised, non-constant; several parts may share a multiplicity).
pub fn squarefree(p: &Poly) -> (Rational, Vec<(Poly, u32)>) {
    let (unit, prim) = p.normalized();
    let mut out = Vec::new();
    if prim.as_constant().is_none() && !prim.is_zero() {
        squarefree_rec(&prim, &mut out);
    }
    out.sort_by(|a, b| a.1.cmp(&b.1).then(a.0.cmp_canonical(&b.0)));
    let prod = out.iter().fold(Poly::one(), |acc, (f, k)| acc.mul(&f.pow(*k)));
    let ratio = p.terms().first().zip(prod.terms().first()).and_then(|(a, b)| a.1.div(&b.1));
    let _ = unit;
    (ratio.unwrap_or(Rational::ONE), out)
}

fn squarefree_rec(p: &Poly, out: &mut Vec<(Poly, u32)>) {
    // Monomial factors first: x^k.
    let mono = p.monomial_gcd();
    let p = if mono.is_one() {
        p.clone()
    } else {
        for &(v, e) in mono.pairs() {
            out.push((Poly::var(v), e as u32));
        }
        p.mul_term(&mono.inverse(), &Rational::ONE)
    };
    let Some(x) = p.main_var() else { return };
    let c = content_in(&p, x);
    if c.as_constant().is_none() {
        squarefree_rec(&c, out);
    }
    let pp = p.div_exact(&c).unwrap_or(p).primitive();
    if pp.degree_in(x) == 0 {
        return;
    }
    if image_is_squarefree(&pp, x) {
        out.push((pp, 1));
        return;
    }
    // Yun: a₀ = gcd(f, f'), b = f/a₀, d = f'/a₀ − b'; aᵢ = gcd(b, d), …
    let dp = pp.derivative(x);
    let a0 = gcd(&pp, &dp);
    let mut b = pp.div_exact(&a0).unwrap_or_else(|| pp.clone());
    let mut c = dp.div_exact(&a0).unwrap_or_else(|| dp.clone());
    let mut d = c.sub(&b.derivative(x));
    let mut k = 1;
    while b.degree_in(x) > 0 {
        let a = gcd(&b, &d);
        if a.as_constant().is_none() {
            out.push((a.primitive(), k));
        }
        b = b.div_exact(&a).unwrap_or(b);
        c = d.div_exact(&a).unwrap_or(d);
        d = c.sub(&b.derivative(x));
        k += 1;
        if k > 10_000 {
            break;
        }
    }
}

/// Whether some integer point `a` of the other variables keeps the degree in `x` and makes
/// `F(x, a)` square-free. Then `F`, primitive in `x`, is square-free: a repeated factor has
/// positive degree in `x` and would stay repeated in the image.
fn image_is_squarefree(f: &Poly, x: u32) -> bool {
    let ys: Vec<u32> = f.variables().into_iter().filter(|&v| v != x).collect();
    let n = f.degree_in(x) as usize;
    let lc = f.leading_coefficient_in(x);
    for point in evaluation_points(ys.len(), 6) {
        let at = |p: &Poly| {
            ys.iter()
                .zip(&point)
                .fold(p.clone(), |acc, (&y, &a)| acc.eval_var(y, &Rational::int(a)))
        };
        if at(&lc).is_zero() {
            continue;
        }
        if let Some((_, u)) = UPoly::from_poly(&at(f), x) {
            if u.deg() == n && u.gcd(&u.derivative()).deg() == 0 {
                return true;
            }
        }
    }
    false
}

/// The irreducible factors of a primitive, square-free, non-constant polynomial with no
/// monomial factor, each with whether irreducibility is proven.
fn irreducible_factors(q: &Poly) -> Vec<(Poly, bool)> {
    let vars = q.variables();
    if vars.is_empty() {
        return Vec::new();
    }
    if vars.len() == 1 {
        let x = vars[0];
        if q.degree_in(x) == 1 && q.min_degree_in(x) == 0 || q.len() == 1 {
            return vec![(q.primitive(), true)];
        }
        return match UPoly::from_poly(q, x) {
            Some((_, u)) => {
                let (factors, proven) = zassenhaus(&u.primitive());
                factors.into_iter().map(|f| (f.to_poly(x).primitive(), proven)).collect()
            }
            None => vec![(q.primitive(), false)],
        };
    }
    // Primitive in every variable: a content is a factor in fewer variables.
    for &x in &vars {
        let c = content_in(q, x);
        if c.as_constant().is_none() {
            let rest = q.div_exact(&c).unwrap_or_else(|| q.clone()).primitive();
            let mut out = irreducible_factors(&c);
            out.extend(irreducible_factors(&rest));
            return out;
        }
    }
    // Total degree 1 is irreducible.
    if q.total_degree() == 1 {
        return vec![(q.primitive(), true)];
    }
    let x = *vars.iter().min_by_key(|&&v| (q.degree_in(v), v)).unwrap_or(&vars[0]);
    hensel_factor(q, x)
}

// ---------------------------------------------------------------------------------------------
// Univariate: Zassenhaus.

/// The content and the irreducible factors with multiplicities of an integer polynomial:
/// `f = content · Π fᵢ^kᵢ` (primitive factors with positive leading coefficients), and whether
/// all are proven irreducible.
pub fn factor_univariate(f: &UPoly) -> (BigInt, Vec<(UPoly, u32)>, bool) {
    if f.is_zero() {
        return (BigInt::zero(), Vec::new(), true);
    }
    let mut content = f.content();
    if f.lc().is_negative() {
        content = -content;
    }
    let prim = f.primitive();
    let mut out = Vec::new();
    let mut proven = true;
    for (part, k) in squarefree_univariate(&prim) {
        let (factors, ok) = zassenhaus(&part);
        proven &= ok;
        out.extend(factors.into_iter().map(|g| (g, k)));
    }
    out.sort_by(|a, b| {
        a.0.deg().cmp(&b.0.deg()).then(a.0.coeffs().cmp(b.0.coeffs())).then(a.1.cmp(&b.1))
    });
    (content, out, proven)
}

/// Yun's square-free decomposition of a primitive polynomial with positive leading coefficient.
fn squarefree_univariate(f: &UPoly) -> Vec<(UPoly, u32)> {
    let mut out = Vec::new();
    if f.deg() == 0 {
        return out;
    }
    let df = f.derivative();
    let a0 = f.gcd(&df).primitive();
    let mut b = f.div_exact(&a0).unwrap_or_else(|| f.clone());
    let mut c = div_exact_rational(&df, &a0);
    let mut d = c.sub(&b.derivative());
    let mut k = 1;
    while b.deg() > 0 {
        let a = b.gcd(&d).primitive();
        if a.deg() > 0 {
            out.push((a.clone(), k));
        }
        b = b.div_exact(&a).unwrap_or(b);
        c = div_exact_rational(&d, &a);
        d = c.sub(&b.derivative());
        k += 1;
    }
    out
}

/// `a / b` for a primitive `b` that divides `a` over Q (then also over Z, by Gauss).
fn div_exact_rational(a: &UPoly, b: &UPoly) -> UPoly {
    a.div_exact(b).unwrap_or_else(|| a.clone())
}

/// The irreducible factors over Z of a primitive square-free polynomial with positive leading
/// coefficient, and whether the recombination finished (so that they are proven irreducible).
pub(crate) fn zassenhaus(f: &UPoly) -> (Vec<UPoly>, bool) {
    let n = f.deg();
    if n <= 1 {
        return (if n == 1 { vec![f.clone()] } else { Vec::new() }, true);
    }
    // Choose the prime with the fewest modular factors among the first five good ones.
    let mut best: Option<(u64, usize)> = None;
    let mut good = 0;
    for p in modp::primes().take(400) {
        let lc_mod = f.lc().mod_floor(&BigInt::from(p));
        if lc_mod.is_zero() {
            continue;
        }
        let fp = to_fp(f, p);
        let dfp = modp::derivative(&fp, p);
        if modp::gcd(&fp, &dfp, p).len() != 1 {
            continue;
        }
        let count: usize = modp::distinct_degree(&modp::monic(&fp, p), p)
            .iter()
            .map(|(d, g)| (g.len() - 1) / d)
            .sum();
        if count == 1 {
            return (vec![f.clone()], true);
        }
        if best.is_none_or(|(_, c)| count < c) {
            best = Some((p, count));
        }
        good += 1;
        if good >= 5 {
            break;
        }
    }
    let Some((p, _)) = best else {
        return (vec![f.clone()], false);
    };
    let modular = modp::factor_squarefree(&modp::monic(&to_fp(f, p), p), p);
    // Bound on the coefficients of lc(f)·(any factor): |lc|·2ⁿ·(n+1)·‖f‖∞.
    let max_coef = f.coeffs().iter().map(|c| c.abs()).max().unwrap_or_default();
    let bound: BigInt = f.lc().abs() * (BigInt::one() << n) * BigInt::from(n + 1) * max_coef;
    let target = bound * 2 + 1;
    let mut modulus = BigInt::from(p);
    while modulus <= target {
        modulus = &modulus * &modulus;
    }
    let lifted = multifactor_lift(f, &modular, p, &modulus);
    recombine_univariate(f, lifted, &modulus)
}

fn to_fp(f: &UPoly, p: u64) -> Fp {
    let bp = BigInt::from(p);
    let mut v: Fp = f.coeffs().iter().map(|c| c.mod_floor(&bp).to_u64().unwrap_or(0)).collect();
    while v.last() == Some(&0) {
        v.pop();
    }
    v
}

fn from_fp(a: &Fp) -> UPoly {
    UPoly::from_coeffs(a.iter().map(|&c| BigInt::from(c)).collect())
}

fn reduce(a: &UPoly, m: &BigInt) -> UPoly {
    UPoly::from_coeffs(a.coeffs().iter().map(|c| c.mod_floor(m)).collect())
}

fn symmetric(a: &UPoly, m: &BigInt) -> UPoly {
    let half: BigInt = m / 2;
    UPoly::from_coeffs(
        a.coeffs()
            .iter()
            .map(|c| {
                let r = c.mod_floor(m);
                if r > half {
                    r - m
                } else {
                    r
                }
            })
            .collect(),
    )
}

/// `(q, r)` with `a = q·b + r mod m`, for a monic `b`.
fn div_rem_monic(a: &UPoly, b: &UPoly, m: &BigInt) -> (UPoly, UPoly) {
    let db = b.deg();
    if a.is_zero() || a.deg() < db {
        return (UPoly::zero(), reduce(a, m));
    }
    let mut r: Vec<BigInt> = a.coeffs().iter().map(|c| c.mod_floor(m)).collect();
    let mut q = vec![BigInt::zero(); a.deg() - db + 1];
    for k in (0..q.len()).rev() {
        let c = r[k + db].mod_floor(m);
        if !c.is_zero() {
            for (j, bj) in b.coeffs().iter().enumerate() {
                r[k + j] = (&r[k + j] - &c * bj).mod_floor(m);
            }
        }
        q[k] = c;
    }
    r.truncate(db);
    (UPoly::from_coeffs(q), UPoly::from_coeffs(r))
}

fn mod_inverse(a: &BigInt, m: &BigInt) -> BigInt {
    let e = a.mod_floor(m).extended_gcd(m);
    e.x.mod_floor(m)
}

/// One quadratic Hensel step (GG Alg. 15.10): from `f ≡ g·h`, `s·g + t·h ≡ 1 (mod m)` with `h`
/// monic to the same modulo `m²`.
fn hensel_step(
    f: &UPoly,
    g: &UPoly,
    h: &UPoly,
    s: &UPoly,
    t: &UPoly,
    m: &BigInt,
) -> (UPoly, UPoly, UPoly, UPoly, BigInt) {
    let m2 = m * m;
    let e = reduce(&f.sub(&g.mul(h)), &m2);
    let (q, r) = div_rem_monic(&reduce(&s.mul(&e), &m2), h, &m2);
    let g2 = reduce(&g.add(&t.mul(&e)).add(&q.mul(g)), &m2);
    let h2 = reduce(&h.add(&r), &m2);
    let b = reduce(&s.mul(&g2).add(&t.mul(&h2)).sub(&UPoly::constant(BigInt::one())), &m2);
    let (c, d) = div_rem_monic(&reduce(&s.mul(&b), &m2), &h2, &m2);
    let s2 = reduce(&s.sub(&d), &m2);
    let t2 = reduce(&t.sub(&t.mul(&b)).sub(&c.mul(&g2)), &m2);
    (g2, h2, s2, t2, m2)
}

/// Lifts `f ≡ lc(f)·Π uᵢ (mod p)` (monic `uᵢ`) to monic factors modulo `modulus` (a power
/// p^(2^j)), one factor at a time.
fn multifactor_lift(f: &UPoly, modular: &[Fp], p: u64, modulus: &BigInt) -> Vec<UPoly> {
    let mut out = Vec::with_capacity(modular.len());
    let mut rest = reduce(f, modulus);
    for i in 0..modular.len().saturating_sub(1) {
        let lc = rest.lc().mod_floor(&BigInt::from(p)).to_u64().unwrap_or(1);
        let g0 = modp::scale(&modular[i], lc, p);
        let h0 = modular[i + 1..].iter().fold(vec![1u64], |acc, u| modp::mul(&acc, u, p));
        let (_, s0, t0) = modp::ext_gcd(&g0, &h0, p);
        let (mut g, mut h, mut s, mut t) = (from_fp(&g0), from_fp(&h0), from_fp(&s0), from_fp(&t0));
        let mut m = BigInt::from(p);
        while &m < modulus {
            let step = hensel_step(&rest, &g, &h, &s, &t, &m);
            (g, h, s, t, m) = step;
        }
        let inv = mod_inverse(&rest.lc(), modulus);
        out.push(reduce(&g.scale(&inv), modulus));
        rest = h;
    }
    out.push(rest);
    out
}

fn recombine_univariate(f: &UPoly, mut lifted: Vec<UPoly>, modulus: &BigInt) -> (Vec<UPoly>, bool) {
    let mut found = Vec::new();
    let mut rest = f.clone();
    let mut size = 1;
    let mut trials = 0usize;
    let mut proven = true;
    'outer: while 2 * size <= lifted.len() {
        for subset in Subsets::new(lifted.len(), size) {
            trials += 1;
            if trials > RECOMBINATION_BUDGET {
                proven = false;
                break 'outer;
            }
            let lc = UPoly::constant(rest.lc());
            let prod = subset.iter().fold(lc, |acc, &i| reduce(&acc.mul(&lifted[i]), modulus));
            let cand = symmetric(&prod, modulus).primitive();
            if cand.deg() == 0 {
                continue;
            }
            if let Some(q) = rest.div_exact(&cand) {
                found.push(cand);
                rest = q.primitive();
                for &i in subset.iter().rev() {
                    lifted.remove(i);
                }
                continue 'outer;
            }
        }
        size += 1;
    }
    if rest.deg() > 0 {
        found.push(rest.primitive());
    }
    found.sort_by(|a, b| a.deg().cmp(&b.deg()).then(a.coeffs().cmp(b.coeffs())));
    (found, proven)
}

/// The k-element subsets of 0..n in lexicographic order.
struct Subsets {
    n: usize,
    current: Option<Vec<usize>>,
}

impl Subsets {
    fn new(n: usize, k: usize) -> Subsets {
        Subsets { n, current: (k <= n).then(|| (0..k).collect()) }
    }
}

impl Iterator for Subsets {
    type Item = Vec<usize>;
    fn next(&mut self) -> Option<Vec<usize>> {
        let cur = self.current.clone()?;
        let k = cur.len();
        let mut nxt = cur.clone();
        let mut i = k;
        loop {
            if i == 0 {
                self.current = None;
                break;
            }
            i -= 1;
            if nxt[i] < self.n - k + i {
                nxt[i] += 1;
                for j in i + 1..k {
                    nxt[j] = nxt[j - 1] + 1;
                }
                self.current = Some(nxt);
                break;
            }
        }
        if k == 0 {
            self.current = None;
        }
        Some(cur)
    }
}

// ---------------------------------------------------------------------------------------------
// Multivariate: evaluation, univariate factorisation, Hensel lifting over Q[[y − a]].

/// Integer points near the origin in `k` dimensions, by increasing max-norm (0, 1, −1, 2, …).
fn evaluation_points(k: usize, count: usize) -> Vec<Vec<i64>> {
    let mut out = Vec::new();
    let mut r: i64 = 0;
    while out.len() < count && r < 50 {
        let mut v = vec![-r; k];
        loop {
            if v.iter().map(|x| x.abs()).max().unwrap_or(0) == r {
                out.push(v.clone());
                if out.len() >= count {
                    break;
                }
            }
            // Odometer over [−r, r]^k.
            let mut i = 0;
            while i < k {
                if v[i] < r {
                    v[i] += 1;
                    break;
                }
                v[i] = -r;
                i += 1;
            }
            if i == k {
                break;
            }
        }
        if k == 0 {
            break;
        }
        r += 1;
    }
    // Small magnitudes first, preferring positive values: 0, 1, −1, 2, −2, …
    out.sort_by_key(|v| {
        v.iter().map(|&x| if x > 0 { 2 * x - 1 } else { -2 * x }).collect::<Vec<_>>()
    });
    out.sort_by_key(|v| v.iter().map(|x| x.abs()).max().unwrap_or(0));
    out
}

fn hensel_factor(f: &Poly, x: u32) -> Vec<(Poly, bool)> {
    let ys: Vec<u32> = f.variables().into_iter().filter(|&v| v != x).collect();
    let lc = f.leading_coefficient_in(x);
    let n = f.degree_in(x);
    let mut best: Option<(Vec<i64>, Vec<UPoly>, bool)> = None;
    let mut good = 0;
    for point in evaluation_points(ys.len(), 60) {
        let at = |p: &Poly| {
            ys.iter()
                .zip(&point)
                .fold(p.clone(), |acc, (&y, &a)| acc.eval_var(y, &Rational::int(a)))
        };
        if at(&lc).is_zero() {
            continue;
        }
        let image = at(f);
        let Some((_, u)) = UPoly::from_poly(&image, x) else { continue };
        if u.deg() != n as usize || u.gcd(&u.derivative()).deg() > 0 {
            continue;
        }
        let (factors, proven) = zassenhaus(&u.primitive());
        if factors.len() == 1 && proven {
            return vec![(f.primitive(), true)];
        }
        if best.as_ref().is_none_or(|b| factors.len() < b.1.len()) {
            best = Some((point, factors, proven));
        }
        good += 1;
        if good >= 3 {
            break;
        }
    }
    let Some((point, univariate, uni_proven)) = best else {
        return vec![(f.primitive(), false)];
    };
    // Move the evaluation point to the origin.
    let shifted =
        ys.iter().zip(&point).fold(f.clone(), |acc, (&y, &a)| acc.shift_var(y, &Rational::int(a)));
    let lc = shifted.leading_coefficient_in(x);
    let precision = shifted.degree_in_vars(&ys) + lc.degree_in_vars(&ys) + 1;
    let inv_lc = series_inverse(&lc, &ys, precision);
    let monic = shifted.mul(&inv_lc).truncate_in(&ys, precision);
    let monic_images: Vec<Qx> = univariate.iter().map(monic_q).collect();
    let lifted = lift_all(&monic, &monic_images, x, &ys, precision);
    let (factors, proven) = recombine_multivariate(&shifted, lifted, x, &ys, precision);
    factors
        .into_iter()
        .map(|g| {
            let back =
                ys.iter().zip(&point).fold(g, |acc, (&y, &a)| acc.shift_var(y, &Rational::int(-a)));
            (back.primitive(), proven && uni_proven)
        })
        .collect()
}

fn monic_q(u: &UPoly) -> Qx {
    let lc = Rational::from_bigints(u.lc(), BigInt::one()).unwrap_or(Rational::ONE);
    let inv = lc.recip().unwrap_or(Rational::ONE);
    qx::trim(
        u.coeffs()
            .iter()
            .map(|c| {
                Rational::from_bigints(c.clone(), BigInt::one()).unwrap_or(Rational::ZERO).mul(&inv)
            })
            .collect(),
    )
}

fn qx_to_poly(a: &Qx, x: u32, times: &Monomial) -> Poly {
    Poly::from_terms(
        a.iter()
            .enumerate()
            .filter(|(_, c)| !c.is_zero())
            .map(|(i, c)| (Monomial::var(x, i as i32).mul(times), c.clone())),
    )
}

/// `1 / lc` as a power series in `ys`, truncated below total degree `n`.
fn series_inverse(lc: &Poly, ys: &[u32], n: u32) -> Poly {
    let c0 = lc.truncate_in(ys, 1).as_constant().unwrap_or(Rational::ONE);
    let inv_c0 = c0.recip().unwrap_or(Rational::ONE);
    let w = Poly::one().sub(&lc.scale(&inv_c0)).truncate_in(ys, n);
    let mut acc = Poly::one();
    let mut term = Poly::one();
    for _ in 1..n {
        term = term.mul(&w).truncate_in(ys, n);
        if term.is_zero() {
            break;
        }
        acc = acc.add(&term);
    }
    acc.scale(&inv_c0)
}

/// The homogeneous part of total degree `j` in `ys`, grouped by `ys`-monomial into dense
/// polynomials in `x`.
fn slices(p: &Poly, x: u32, ys: &[u32], j: u32) -> Vec<(Monomial, Qx)> {
    let mut map: FxHashMap<Monomial, Qx> = FxHashMap::default();
    for (m, c) in p.terms() {
        let deg: u32 =
            m.pairs().iter().filter(|q| ys.contains(&q.0)).map(|q| q.1.max(0) as u32).sum();
        if deg != j {
            continue;
        }
        let e = m.exponent(x).max(0) as usize;
        let key = m.without(x);
        let entry = map.entry(key).or_default();
        if entry.len() <= e {
            entry.resize(e + 1, Rational::ZERO);
        }
        entry[e] = entry[e].add(c);
    }
    let mut out: Vec<(Monomial, Qx)> = map.into_iter().map(|(k, v)| (k, qx::trim(v))).collect();
    out.sort_by(|a, b| b.0.cmp(&a.0));
    out
}

/// Lifts `f ≡ Π images` (at y = 0, monic images) to monic factors modulo total degree `n`.
fn lift_all(f: &Poly, images: &[Qx], x: u32, ys: &[u32], n: u32) -> Vec<Poly> {
    let mut out = Vec::with_capacity(images.len());
    let mut rest = f.clone();
    for i in 0..images.len().saturating_sub(1) {
        let g0 = images[i].clone();
        let h0 = images[i + 1..].iter().fold(vec![Rational::ONE], |acc, u| qx::mul(&acc, u));
        let (g, h) = lift_pair(&rest, &g0, &h0, x, ys, n);
        out.push(g);
        rest = h;
    }
    out.push(rest);
    out
}

/// Linear Hensel lifting of `f ≡ g₀·h₀` (monic, coprime) in the total degree of `ys`.
fn lift_pair(f: &Poly, g0: &Qx, h0: &Qx, x: u32, ys: &[u32], n: u32) -> (Poly, Poly) {
    let one = Monomial::one();
    let mut g = qx_to_poly(g0, x, &one);
    let mut h = qx_to_poly(h0, x, &one);
    let Some((s, t)) = qx::bezout(g0, h0) else {
        return (g, h);
    };
    let _ = s;
    for j in 1..n {
        let err = f.sub(&g.mul(&h).truncate_in(ys, j + 1));
        let mut dg_total = Poly::zero();
        let mut dh_total = Poly::zero();
        for (mono, e) in slices(&err, x, ys, j) {
            if e.is_empty() {
                continue;
            }
            // g₀·δh + h₀·δg = e with deg δg < deg g₀: δg = (e·t) mod g₀, δh = (e − h₀δg)/g₀.
            let dg = qx::div_rem(&qx::mul(&e, &t), g0).1;
            let (dh, r) = qx::div_rem(&qx::sub(&e, &qx::mul(h0, &dg)), g0);
            debug_assert!(r.is_empty(), "Hensel step left a remainder");
            dg_total = dg_total.add(&qx_to_poly(&dg, x, &mono));
            dh_total = dh_total.add(&qx_to_poly(&dh, x, &mono));
        }
        g = g.add(&dg_total);
        h = h.add(&dh_total);
    }
    (g, h)
}

fn recombine_multivariate(
    f: &Poly,
    mut lifted: Vec<Poly>,
    x: u32,
    ys: &[u32],
    n: u32,
) -> (Vec<Poly>, bool) {
    let mut found = Vec::new();
    let mut rest = f.clone();
    let mut size = 1;
    let mut trials = 0usize;
    let mut proven = true;
    'outer: while 2 * size <= lifted.len() {
        for subset in Subsets::new(lifted.len(), size) {
            trials += 1;
            if trials > RECOMBINATION_BUDGET {
                proven = false;
                break 'outer;
            }
            let lc = rest.leading_coefficient_in(x);
            let prod = subset.iter().fold(lc, |acc, &i| acc.mul(&lifted[i]).truncate_in(ys, n));
            if prod.degree_in(x) == 0 {
                continue;
            }
            let c = content_in(&prod, x);
            let cand = prod.div_exact(&c).unwrap_or(prod).primitive();
            if let Some(q) = rest.div_exact(&cand) {
                found.push(cand);
                rest = q.primitive();
                for &i in subset.iter().rev() {
                    lifted.remove(i);
                }
                continue 'outer;
            }
        }
        size += 1;
    }
    if rest.degree_in(x) > 0 {
        found.push(rest.primitive());
    }
    (found, proven)
}

#[cfg(test)]
mod tests;
