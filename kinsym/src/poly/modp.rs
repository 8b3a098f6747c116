//! Polynomials over a prime field F_p, for the first step of Zassenhaus factorisation.
//!
//! Coefficients are `u64` residues below a prime `p < 2³¹`, so that a product of two fits in
//! a `u64` before reduction. A polynomial is a `Vec<u64>` lowest degree first with no trailing
//! zero. Factoring is the classical pipeline: distinct-degree factorisation (gcd with
//! `x^(p^d) − x`) and then Cantor–Zassenhaus equal-degree splitting with random polynomials;
//! the randomness comes from a fixed-seed generator, so results are deterministic.

/// A polynomial over F_p, lowest degree first, no trailing zero.
pub(crate) type Fp = Vec<u64>;

fn trim(mut a: Fp) -> Fp {
    while a.last() == Some(&0) {
        a.pop();
    }
    a
}

pub(crate) fn pow_mod_int(mut base: u64, mut exp: u64, p: u64) -> u64 {
    let mut result = 1 % p;
    base %= p;
    while exp > 0 {
        if exp & 1 == 1 {
            result = result * base % p;
        }
        base = base * base % p;
        exp >>= 1;
    }
    result
}

/// The inverse of a non-zero residue (Fermat).
pub(crate) fn inv(a: u64, p: u64) -> u64 {
    pow_mod_int(a, p - 2, p)
}

#[cfg(test)]
pub(crate) fn add(a: &Fp, b: &Fp, p: u64) -> Fp {
    let n = a.len().max(b.len());
    trim(
        (0..n)
            .map(|i| (a.get(i).copied().unwrap_or(0) + b.get(i).copied().unwrap_or(0)) % p)
            .collect(),
    )
}

pub(crate) fn sub(a: &Fp, b: &Fp, p: u64) -> Fp {
    let n = a.len().max(b.len());
    trim(
        (0..n)
            .map(|i| (a.get(i).copied().unwrap_or(0) + p - b.get(i).copied().unwrap_or(0)) % p)
            .collect(),
    )
}

pub(crate) fn mul(a: &Fp, b: &Fp, p: u64) -> Fp {
    if a.is_empty() || b.is_empty() {
        return Vec::new();
    }
    let mut out = vec![0u64; a.len() + b.len() - 1];
    for (i, &x) in a.iter().enumerate() {
        if x == 0 {
            continue;
        }
        for (j, &y) in b.iter().enumerate() {
            out[i + j] = (out[i + j] + x * y) % p;
        }
    }
    trim(out)
}

pub(crate) fn scale(a: &Fp, c: u64, p: u64) -> Fp {
    trim(a.iter().map(|&x| x * c % p).collect())
}

/// `(quotient, remainder)` of `a / b` for non-zero `b`.
pub(crate) fn div_rem(a: &Fp, b: &Fp, p: u64) -> (Fp, Fp) {
    let db = b.len() - 1;
    if a.len() < b.len() {
        return (Vec::new(), a.clone());
    }
    let inv_lc = inv(b[db], p);
    let mut r = a.clone();
    let mut q = vec![0u64; a.len() - db];
    for k in (0..q.len()).rev() {
        let c = r[k + db] * inv_lc % p;
        q[k] = c;
        if c != 0 {
            for (j, &y) in b.iter().enumerate() {
                r[k + j] = (r[k + j] + p - c * y % p) % p;
            }
        }
    }
    (trim(q), trim(r))
}

pub(crate) fn rem(a: &Fp, b: &Fp, p: u64) -> Fp {
    div_rem(a, b, p).1
}

pub(crate) fn monic(a: &Fp, p: u64) -> Fp {
    match a.last() {
        None => Vec::new(),
        Some(&lc) => scale(a, inv(lc, p), p),
    }
}

/// The monic gcd.
pub(crate) fn gcd(a: &Fp, b: &Fp, p: u64) -> Fp {
    let (mut a, mut b) = (a.clone(), b.clone());
    while !b.is_empty() {
        let r = rem(&a, &b, p);
        a = b;
        b = r;
    }
    monic(&a, p)
}

/// `(g, s, t)` with `s·a + t·b = g = gcd(a, b)` monic.
pub(crate) fn ext_gcd(a: &Fp, b: &Fp, p: u64) -> (Fp, Fp, Fp) {
    let (mut r0, mut r1) = (a.clone(), b.clone());
    let (mut s0, mut s1): (Fp, Fp) = (vec![1], Vec::new());
    let (mut t0, mut t1): (Fp, Fp) = (Vec::new(), vec![1]);
    while !r1.is_empty() {
        let (q, r) = div_rem(&r0, &r1, p);
        let s2 = sub(&s0, &mul(&q, &s1, p), p);
        let t2 = sub(&t0, &mul(&q, &t1, p), p);
        (r0, r1) = (r1, r);
        (s0, s1) = (s1, s2);
        (t0, t1) = (t1, t2);
    }
    let lc = r0.last().copied().unwrap_or(1);
    let k = inv(lc, p);
    (scale(&r0, k, p), scale(&s0, k, p), scale(&t0, k, p))
}

pub(crate) fn derivative(a: &Fp, p: u64) -> Fp {
    trim(a.iter().enumerate().skip(1).map(|(i, &c)| (i as u64 % p) * c % p).collect())
}

/// `base^exp mod modulus`.
pub(crate) fn pow_mod(base: &Fp, mut exp: u128, modulus: &Fp, p: u64) -> Fp {
    let mut result: Fp = vec![1];
    let mut b = rem(base, modulus, p);
    while exp > 0 {
        if exp & 1 == 1 {
            result = rem(&mul(&result, &b, p), modulus, p);
        }
        b = rem(&mul(&b, &b, p), modulus, p);
        exp >>= 1;
    }
    result
}

/// A small deterministic generator (xorshift64*), for Cantor–Zassenhaus.
pub(crate) struct Rng(u64);

impl Rng {
    pub(crate) fn new(seed: u64) -> Rng {
        Rng(seed | 1)
    }
    pub(crate) fn next(&mut self) -> u64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        self.0.wrapping_mul(0x2545_F491_4F6C_DD1D)
    }
}

/// The irreducible monic factors of a monic square-free `f` over F_p (p odd), in a
/// deterministic order (by degree, then coefficients).
pub(crate) fn factor_squarefree(f: &Fp, p: u64) -> Vec<Fp> {
    let mut out = Vec::new();
    let mut rng = Rng::new(0x9E37_79B9_7F4A_7C15 ^ p);
    for (d, g) in distinct_degree(f, p) {
        equal_degree(&g, d, p, &mut rng, &mut out);
    }
    out.sort();
    out.sort_by_key(Vec::len);
    out
}

/// Splits `f` into products of the irreducible factors of each degree d: `(d, product)`.
pub(crate) fn distinct_degree(f: &Fp, p: u64) -> Vec<(usize, Fp)> {
    let mut out = Vec::new();
    let mut rest = f.clone();
    let x: Fp = vec![0, 1];
    let mut h = x.clone(); // x^(p^d) mod rest
    let mut d = 0;
    while rest.len() > 1 {
        d += 1;
        if 2 * d > rest.len() - 1 {
            // What is left is irreducible.
            out.push((rest.len() - 1, rest.clone()));
            break;
        }
        h = pow_mod(&h, p as u128, &rest, p);
        let g = gcd(&sub(&h, &x, p), &rest, p);
        if g.len() > 1 {
            rest = div_rem(&rest, &g, p).0;
            h = rem(&h, &rest, p);
            out.push((d, g));
        }
    }
    out
}

/// Cantor–Zassenhaus: splits a product of irreducibles of degree `d` into them.
fn equal_degree(f: &Fp, d: usize, p: u64, rng: &mut Rng, out: &mut Vec<Fp>) {
    let n = f.len() - 1;
    if n == d {
        out.push(f.clone());
        return;
    }
    // (p^d − 1)/2 may exceed u128 for large d; the factor degrees here are small, and we fall
    // back to the exponent reduced modulo the group order, which is the same map.
    let exp = (p as u128).checked_pow(d as u32).map(|q| (q - 1) / 2);
    loop {
        let a: Fp = trim((0..n).map(|_| rng.next() % p).collect());
        if a.len() < 2 {
            continue;
        }
        let g = gcd(&a, f, p);
        if g.len() > 1 && g.len() < f.len() {
            equal_degree(&g, d, p, rng, out);
            equal_degree(&div_rem(f, &g, p).0, d, p, rng, out);
            return;
        }
        let b = match exp {
            Some(e) => pow_mod(&a, e, f, p),
            None => {
                // Repeated p-th powers: a^((p^d−1)/2) = Π_{i<d} a^(p^i) raised to ½ (p−1)…
                // computed as the product of Frobenius images then a final power.
                let mut acc: Fp = vec![1];
                let mut frob = a.clone();
                for _ in 0..d {
                    acc = rem(&mul(&acc, &frob, p), f, p);
                    frob = pow_mod(&frob, p as u128, f, p);
                }
                // acc = a^(1 + p + … + p^(d−1)) = a^((p^d − 1)/(p − 1)); raise to (p−1)/2.
                pow_mod(&acc, ((p - 1) / 2) as u128, f, p)
            }
        };
        let g = gcd(&sub(&b, &vec![1], p), f, p);
        if g.len() > 1 && g.len() < f.len() {
            equal_degree(&g, d, p, rng, out);
            equal_degree(&div_rem(f, &g, p).0, d, p, rng, out);
            return;
        }
    }
}

/// The small odd primes tried for Zassenhaus, in order.
pub(crate) fn primes() -> impl Iterator<Item = u64> {
    (3u64..)
        .filter(|&n| n % 2 == 1 && (3..).step_by(2).take_while(|d| d * d <= n).all(|d| n % d != 0))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn factors_mod_p_multiply_back() {
        let p = 7;
        // (x+1)(x+2)(x²+1)(x³+x+1) mod 7: x²+1 is irreducible mod 7 (7 ≡ 3 mod 4).
        let factors: Vec<Fp> = vec![vec![1, 1], vec![2, 1], vec![1, 0, 1], vec![1, 1, 0, 1]];
        let f = factors.iter().fold(vec![1], |acc, g| mul(&acc, g, p));
        let mut found = factor_squarefree(&f, p);
        let back = found.iter().fold(vec![1], |acc, g| mul(&acc, g, p));
        assert_eq!(back, f);
        found.sort();
        let mut expected = factors.clone();
        expected.sort();
        assert_eq!(found, expected);
    }

    #[test]
    fn extended_gcd_is_a_bezout_identity() {
        let p = 11;
        let (a, b): (Fp, Fp) = (vec![1, 2, 1], vec![3, 1]);
        let (g, s, t) = ext_gcd(&a, &b, p);
        assert_eq!(add(&mul(&s, &a, p), &mul(&t, &b, p), p), g);
        assert_eq!(primes().take(5).collect::<Vec<_>>(), vec![3, 5, 7, 11, 13]);
    }
}
