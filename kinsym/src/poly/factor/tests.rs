//! Tests of factorisation over Q: square-free parts, Zassenhaus with Hensel lifting, against products built by hand.

use super::*;

fn up(c: &[i64]) -> UPoly {
    UPoly::from_i64(c)
}

/// x^n − 1 as an integer polynomial.
fn x_n_minus_1(n: usize) -> UPoly {
    let mut c = vec![0i64; n + 1];
    c[0] = -1;
    c[n] = 1;
    up(&c)
}

#[test]
fn cyclotomic_factorisations() {
    // x^n − 1 = Π_{d | n} Φ_d(x): one irreducible factor per divisor, of degree φ(d).
    for (n, degrees) in [
        (6usize, vec![1, 1, 2, 2]),
        (12, vec![1, 1, 2, 2, 2, 4]),
        (15, vec![1, 2, 4, 8]),
        (16, vec![1, 1, 2, 4, 8]),
    ] {
        let f = x_n_minus_1(n);
        let (content, factors, proven) = factor_univariate(&f);
        assert!(proven);
        let mut got: Vec<usize> = factors.iter().map(|(g, _)| g.deg()).collect();
        got.sort_unstable();
        assert_eq!(got, degrees, "x^{n} − 1");
        let back = factors.iter().fold(UPoly::constant(content), |acc, (g, k)| acc.mul(&g.pow(*k)));
        assert_eq!(back, f);
    }
    // Φ_15 (degree 8) is irreducible although it splits modulo every prime.
    let phi15 = up(&[1, -1, 0, 1, -1, 1, 0, -1, 1]);
    assert_eq!(zassenhaus(&phi15), (vec![phi15.clone()], true));
}

#[test]
fn wilkinson_like_polynomials() {
    let roots: Vec<i64> = (1..=20).collect();
    let w = UPoly::from_roots(&roots);
    let (_, factors, proven) = factor_univariate(&w);
    assert!(proven);
    assert_eq!(factors.len(), 20);
    assert!(factors.iter().all(|(g, k)| g.deg() == 1 && *k == 1));
    // A perturbed Wilkinson polynomial w(x) + 1 has no rational roots; its factors multiply
    // back exactly.
    let w1 = w.add(&up(&[1]));
    let (content, factors, _) = factor_univariate(&w1);
    let back = factors.iter().fold(UPoly::constant(content), |acc, (g, k)| acc.mul(&g.pow(*k)));
    assert_eq!(back, w1);
    // Repeated factors: (x−1)³(x+2)²(x²+1).
    let f = up(&[-1, 1]).pow(3).mul(&up(&[2, 1]).pow(2)).mul(&up(&[1, 0, 1]));
    let (_, factors, _) = factor_univariate(&f);
    assert_eq!(factors, vec![(up(&[-1, 1]), 3), (up(&[2, 1]), 2), (up(&[1, 0, 1]), 1)]);
}

#[test]
fn swinnerton_dyer_needs_recombination() {
    // x⁴ − 10x² + 1 is irreducible over Q but splits into quadratics or linears mod every p.
    let f = up(&[1, 0, -10, 0, 1]);
    assert_eq!(zassenhaus(&f), (vec![f.clone()], true));
    let g = f.mul(&up(&[-2, 0, 1]));
    let (found, _) = zassenhaus(&g);
    assert_eq!(found, vec![up(&[-2, 0, 1]), f]);
}

#[test]
fn bivariate_factorisation_finds_branches() {
    let (u, v) = (Poly::var(0), Poly::var(1));
    let one = Poly::one();
    // The DESIGN.md §1 shape: 8(u − v)(u + v)·P with P irreducible of degree 8.
    let t = |c: i64, a: i32, b: i32| {
        Poly::term(Monomial::from_pairs(vec![(0, a), (1, b)]), Rational::int(c))
    };
    let p = [(1, 4, 4), (-1, 4, 2), (-2, 3, 3), (2, 3, 1), (-1, 2, 4), (1, 2, 0), (2, 1, 3)]
        .iter()
        .chain(&[(6, 1, 1), (1, 0, 2), (-1, 0, 0)])
        .fold(Poly::zero(), |acc, &(c, a, b)| acc.add(&t(c, a, b)));
    let g = u.sub(&v).mul(&u.add(&v)).mul(&p).scale(&Rational::int(8));
    let f = factor(&g);
    assert_eq!(f.expand(), g);
    assert!(f.is_proven());
    let polys: Vec<&Poly> = f.factors.iter().map(|x| &x.poly).collect();
    assert_eq!(polys.len(), 3, "{polys:?}");
    assert!(polys.contains(&&u.sub(&v)) && polys.contains(&&u.add(&v)));
    assert!(polys.contains(&&p), "P is irreducible: {polys:?}");
    // Squares and contents.
    let h = u.mul(&v).add(&one).pow(2).mul(&v.pow(2).add(&one)).mul(&u.pow(3));
    let f = factor(&h);
    assert_eq!(f.expand(), h);
    let mults: Vec<u32> = f.factors.iter().map(|x| x.multiplicity).collect();
    assert_eq!(mults.iter().sum::<u32>(), 6);
}

#[test]
fn recombination_rejects_spurious_univariate_factors() {
    // At y = 0, x² − y − 1 splits as (x − 1)(x + 1), and x + y as x: three lifted factors,
    // of which only x + y is a true factor; the quadratic is recovered as the cofactor.
    let (x, y) = (Poly::var(0), Poly::var(1));
    let quad = x.pow(2).sub(&y).sub(&Poly::one());
    let f = quad.mul(&x.add(&y));
    let images: Vec<Qx> = [[-1i64, 1], [1, 1], [0, 1]]
        .iter()
        .map(|c| c.iter().map(|&k| Rational::int(k)).collect())
        .collect();
    let precision = f.degree_in_vars(&[1]) + 1;
    let lifted = lift_all(&f, &images, 0, &[1], precision);
    assert_eq!(lifted.len(), 3);
    let (found, proven) = recombine_multivariate(&f, lifted, 0, &[1], precision);
    assert!(proven);
    assert_eq!(found, vec![x.add(&y), quad]);
}

#[test]
fn trivariate_factorisation() {
    let (x, y, z) = (Poly::var(0), Poly::var(1), Poly::var(2));
    let a = x.mul(&y).add(&z.pow(2)).add(&Poly::one());
    let b = x.sub(&y.mul(&z)).add(&z);
    let p = a.mul(&b);
    let f = factor(&p);
    assert_eq!(f.factors.len(), 2);
    assert!(f.is_proven());
    assert_eq!(f.expand(), p);
}

fn arb_bivariate() -> impl proptest::strategy::Strategy<Value = Poly> {
    use proptest::prelude::*;
    proptest::collection::vec((-5i64..=5, 0i32..3, 0i32..3), 1..5).prop_map(|terms| {
        Poly::from_terms(
            terms
                .into_iter()
                .map(|(c, a, b)| (Monomial::from_pairs(vec![(0, a), (1, b)]), Rational::int(c))),
        )
    })
}

/// The multiset of irreducible factors with multiplicities.
fn factor_map(p: &Poly) -> Vec<(Poly, u32)> {
    let mut out: Vec<(Poly, u32)> = Vec::new();
    for f in factor(p).factors {
        match out.iter_mut().find(|(q, _)| *q == f.poly) {
            Some(e) => e.1 += f.multiplicity,
            None => out.push((f.poly, f.multiplicity)),
        }
    }
    out.sort_by(|a, b| a.0.cmp_canonical(&b.0));
    out
}

proptest::proptest! {
    #![proptest_config(proptest::prelude::ProptestConfig::with_cases(32))]
    /// Unique factorisation: the factors of a·b are those of a together with those of b,
    /// and every factorisation multiplies back to its polynomial.
    #[test]
    fn factors_of_a_product_are_the_union(a in arb_bivariate(), b in arb_bivariate()) {
        proptest::prop_assume!(a.as_constant().is_none() && b.as_constant().is_none());
        let ab = a.mul(&b);
        let f = factor(&ab);
        proptest::prop_assert_eq!(f.expand(), ab.clone());
        let mut union = factor_map(&a);
        for (p, k) in factor_map(&b) {
            match union.iter_mut().find(|(q, _)| *q == p) {
                Some(e) => e.1 += k,
                None => union.push((p, k)),
            }
        }
        union.sort_by(|x, y| x.0.cmp_canonical(&y.0));
        proptest::prop_assert_eq!(factor_map(&ab), union);
    }
}

#[test]
fn squarefree_decomposition() {
    let (x, y) = (Poly::var(0), Poly::var(1));
    let a = x.add(&y);
    let b = x.mul(&y).sub(&Poly::one());
    let p = a.pow(3).mul(&b).mul(&y.pow(2).add(&Poly::one()).pow(2));
    let (unit, parts) = squarefree(&p.scale(&Rational::int(5)));
    assert_eq!(unit, Rational::int(5));
    let back = parts.iter().fold(Poly::one(), |acc, (f, k)| acc.mul(&f.pow(*k)));
    assert_eq!(back, p);
    let mut mults: Vec<u32> = parts.iter().map(|(_, k)| *k).collect();
    mults.sort_unstable();
    assert_eq!(mults, vec![1, 2, 3]);
}
