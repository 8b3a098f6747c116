//! The third pass: (5.4) as half-angle functions. With `J⁺ = Jᵀ adj(JJᵀ)/det(JJᵀ)`, entry b of
//! (5.4) is `N_b / (det JJᵀ · ∂G/∂q·n_J)` with `N = ∂G/∂q · Jᵀ · adj(JJᵀ)`.

use crate::half_angle::{HalfAngleFn, RationalError};
use crate::number::Rational;

use super::half_angle::HalfAngleInputs;
use super::PolesError;

/// The numerators and the two denominator pieces of (5.4), each in lowest terms.
pub(super) struct Eq54 {
    /// `N_b`, one per task coordinate.
    pub numerators: Vec<HalfAngleFn>,
    /// det JJᵀ.
    pub det_jjt: HalfAngleFn,
    /// ∂G/∂q · n_J.
    pub dg_nj: HalfAngleFn,
}

/// Builds JJᵀ, its adjugate, the numerators and ∂G/∂q·n_J, checking the term budget after
/// every quantity (a size error names the quantity).
pub(super) fn compute(inputs: &HalfAngleInputs, limit: usize) -> Result<Eq54, PolesError> {
    let (jv, dgv, njv) = (&inputs.jac, &inputs.dg, &inputs.n_j);
    let (m, n) = (jv.len(), dgv.len());
    let na = inputs.vars.n_angles();
    let check = |v: &HalfAngleFn| -> Result<(), PolesError> {
        let size = v.num.len() + v.den.len();
        if size > limit {
            return Err(RationalError::TooLarge { terms: size, limit }.into());
        }
        Ok(())
    };
    let a: Vec<Vec<HalfAngleFn>> = (0..m)
        .map(|i| {
            (0..m)
                .map(|j| {
                    (0..n).fold(HalfAngleFn::constant(Rational::ZERO, na), |acc, k| {
                        acc.add(&jv[i][k].mul(&jv[j][k]))
                    })
                })
                .collect()
        })
        .collect();
    for v in a.iter().flatten() {
        check(v).map_err(|e| e.at("JJᵀ"))?;
    }
    let adj = adjugate(&a, na, limit).map_err(|e| e.at("the adjugate of JJᵀ"))?;
    let w: Vec<HalfAngleFn> = (0..m)
        .map(|i| {
            (0..n).fold(HalfAngleFn::constant(Rational::ZERO, na), |acc, k| {
                acc.add(&dgv[k].mul(&jv[i][k]))
            })
        })
        .collect();
    let mut numerators = Vec::with_capacity(m);
    for b in 0..m {
        let v =
            w.iter().zip(&adj).fold(HalfAngleFn::constant(Rational::ZERO, na), |acc, (wi, row)| {
                acc.add(&wi.mul(&row[b]))
            });
        check(&v).map_err(|e| e.at("a numerator of (5.4)"))?;
        numerators.push(v.lowest_terms());
    }
    let dgnj = (0..n)
        .fold(HalfAngleFn::constant(Rational::ZERO, na), |acc, k| acc.add(&dgv[k].mul(&njv[k])));
    check(&dgnj).map_err(|e| e.at("∂G/∂q·n_J"))?;
    Ok(Eq54 { numerators, det_jjt: inputs.det_jjt.lowest_terms(), dg_nj: dgnj.lowest_terms() })
}

/// Minors of a small matrix of half-angle values by Laplace expansion, memoised by (row set,
/// column set), with the term budget checked after every product.
struct MinorTable<'a> {
    a: &'a [Vec<HalfAngleFn>],
    na: usize,
    limit: usize,
    memo: rustc_hash::FxHashMap<(u32, u32), HalfAngleFn>,
}

impl MinorTable<'_> {
    /// det of the rows `rows` and columns `cols` (bit masks of equal popcount).
    fn minor(&mut self, rows: u32, cols: u32) -> Result<HalfAngleFn, PolesError> {
        if rows == 0 {
            return Ok(HalfAngleFn::constant(Rational::ONE, self.na));
        }
        if let Some(v) = self.memo.get(&(rows, cols)) {
            return Ok(v.clone());
        }
        // Expand along the first row of the set.
        let r = rows.trailing_zeros() as usize;
        let rest_rows = rows & !(1 << r);
        let mut acc = HalfAngleFn::constant(Rational::ZERO, self.na);
        let mut sign_pos = 0;
        for c in 0..32 {
            if cols & (1 << c) == 0 {
                continue;
            }
            let sub = self.minor(rest_rows, cols & !(1 << c))?;
            let t = self.a[r][c].mul(&sub);
            acc = if sign_pos % 2 == 0 { acc.add(&t) } else { acc.sub(&t) };
            sign_pos += 1;
            let size = acc.num.len() + acc.den.len();
            if size > self.limit {
                return Err(RationalError::TooLarge { terms: size, limit: self.limit }.into());
            }
        }
        self.memo.insert((rows, cols), acc.clone());
        Ok(acc)
    }
}

/// The adjugate of a small square matrix: `adj[i][j] = (−1)^(i+j) det(A without row j and
/// column i)`.
fn adjugate(
    a: &[Vec<HalfAngleFn>],
    na: usize,
    limit: usize,
) -> Result<Vec<Vec<HalfAngleFn>>, PolesError> {
    let m = a.len();
    if m == 1 {
        return Ok(vec![vec![HalfAngleFn::constant(Rational::ONE, na)]]);
    }
    let all = (1u32 << m) - 1;
    let mut table = MinorTable { a, na, limit, memo: rustc_hash::FxHashMap::default() };
    let mut adj = vec![vec![HalfAngleFn::constant(Rational::ZERO, na); m]; m];
    for (i, row) in adj.iter_mut().enumerate() {
        for (j, entry) in row.iter_mut().enumerate() {
            let d = table.minor(all & !(1 << j), all & !(1 << i))?;
            *entry = if (i + j) % 2 == 0 { d } else { d.neg() };
        }
    }
    Ok(adj)
}
