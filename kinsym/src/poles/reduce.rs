//! The fourth pass: (5.4) in lowest terms. The two denominator pieces (and the numerators'
//! own denominators) are factored into irreducibles over Q, with `cos(qᵢ/2)` for the roots
//! qᵢ = π; each factor's multiplicity in every numerator is found by exact trial division, so
//! no general GCD of the large numerators is needed. A factor is kinematic when it divides
//! det JJᵀ and algorithmic otherwise; one with no multiplicity left in the common denominator
//! has cancelled.

use crate::expr::Graph;
use crate::half_angle::{HalfAngle, HalfAngleFn};
use crate::number::Rational;
use crate::poly::{self, factor, Poly};

use super::analysis::{DenominatorFactor, Entry, FactorInfo, FactorPoly, Kind, RealZeros, Root};
use super::eq54::Eq54;
use super::factors::{cmp_factor, factor_info};
use super::render::notation::{entry_numerator, product_text_scaled};
use super::zeros::real_zeros;

/// One distinct irreducible factor met in (5.4)'s denominators.
pub(super) struct TableFactor {
    /// The factor.
    pub factor: FactorPoly,
    /// Whether every factorisation it came from proved it irreducible.
    pub proven: bool,
    /// Its multiplicity in det JJᵀ·(∂G/∂q·n_J) before cancellation.
    pub raw: u32,
    /// Its multiplicity in the common denominator in lowest terms.
    pub common: u32,
    /// Whether it divides det JJᵀ.
    pub kind: Kind,
}

/// An entry of (5.4) in lowest terms before printing.
pub(super) struct ReducedEntry {
    /// The numerator polynomial.
    pub numerator: Poly,
    /// The denominator as (index into [`Reduced::factors`], exponent) pairs.
    pub denominator: Vec<(usize, u32)>,
    /// The exponents of `1 + tᵢ²`.
    pub circle: Vec<i32>,
}

/// (5.4) in lowest terms: the factor table and the reduced entries.
pub(super) struct Reduced {
    /// Every distinct factor, in the order met.
    pub factors: Vec<TableFactor>,
    /// The entries.
    pub entries: Vec<ReducedEntry>,
}

/// Distinct irreducible factors, in insertion order, with whether each is proven irreducible.
#[derive(Default)]
struct FactorTable {
    items: Vec<(FactorPoly, bool)>,
}

impl FactorTable {
    fn insert(&mut self, p: FactorPoly, proven: bool) {
        match self.items.iter_mut().find(|(q, _)| *q == p) {
            Some(entry) => entry.1 &= proven,
            None => self.items.push((p, proven)),
        }
    }
}

/// The multiplicity of `p` in a factorisation (0 for the factors at π, which are not
/// polynomials).
fn mult_in(fz: &poly::Factorization, p: &FactorPoly) -> u32 {
    match p {
        FactorPoly::Poly(q) => {
            fz.factors.iter().filter(|f| &f.poly == q).map(|f| f.multiplicity).sum()
        }
        FactorPoly::AtPi(_) => 0,
    }
}

/// Factors the denominator pieces and reduces every entry.
pub(super) fn lowest_terms(eq: &Eq54, na: usize) -> Reduced {
    let (det_low, dgnj_low) = (&eq.det_jjt, &eq.dg_nj);
    let mut table = FactorTable::default();
    let det_f = factor(&det_low.num);
    let dgnj_f = factor(&dgnj_low.num);
    for f in det_f.factors.iter().chain(&dgnj_f.factors) {
        table.insert(FactorPoly::Poly(f.poly.clone()), f.proven_irreducible);
    }
    let mut num_den_factors = Vec::new();
    for nb in &eq.numerators {
        let fz = factor(&nb.den);
        for f in &fz.factors {
            table.insert(FactorPoly::Poly(f.poly.clone()), f.proven_irreducible);
        }
        num_den_factors.push(fz);
    }
    for i in 0..na as u32 {
        table.insert(FactorPoly::AtPi(i), true);
    }
    let mut factors: Vec<TableFactor> = table
        .items
        .into_iter()
        .map(|(p, proven)| {
            let raw = match &p {
                FactorPoly::Poly(_) => mult_in(&det_f, &p) + mult_in(&dgnj_f, &p),
                FactorPoly::AtPi(v) => {
                    (-(det_low.order_at_pi(*v) + dgnj_low.order_at_pi(*v))).max(0) as u32
                }
            };
            let kind = match &p {
                FactorPoly::Poly(_) if mult_in(&det_f, &p) > 0 => Kind::Kinematic,
                FactorPoly::AtPi(v) if det_low.order_at_pi(*v) < 0 => Kind::Kinematic,
                _ => Kind::Algorithmic,
            };
            TableFactor { factor: p, proven, raw, common: 0, kind }
        })
        .collect();
    let mut entries = Vec::new();
    for (b, nb) in eq.numerators.iter().enumerate() {
        let circle: Vec<i32> =
            (0..na).map(|i| nb.circle[i] - det_low.circle[i] - dgnj_low.circle[i]).collect();
        if nb.is_zero() {
            entries.push(ReducedEntry { numerator: Poly::zero(), denominator: Vec::new(), circle });
            continue;
        }
        // Numerator pieces: N.num · det.den · dgnj.den, over the units of the factored
        // denominator pieces (which keep only primitive factors).
        let units = det_f.unit.mul(&dgnj_f.unit).mul(&num_den_factors[b].unit);
        let mut numer = nb
            .num
            .mul(&det_low.den)
            .mul(&dgnj_low.den)
            .scale(&units.recip().unwrap_or(Rational::ONE));
        let mut den_exps = Vec::new();
        for (idx, row) in factors.iter_mut().enumerate() {
            let net = match &row.factor {
                FactorPoly::Poly(q) => {
                    let p = &row.factor;
                    let md =
                        mult_in(&det_f, p) + mult_in(&dgnj_f, p) + mult_in(&num_den_factors[b], p);
                    let (k, rest) = numer.multiplicity_of(q, md);
                    numer = rest;
                    md - k
                }
                FactorPoly::AtPi(v) => {
                    // Pole orders at π add: order(N/D) = order(N) − order(det) − order(dgnj).
                    let ord =
                        nb.order_at_pi(*v) - det_low.order_at_pi(*v) - dgnj_low.order_at_pi(*v);
                    ord.max(0) as u32
                }
            };
            row.common = row.common.max(net);
            if net > 0 {
                den_exps.push((idx, net));
            }
        }
        entries.push(ReducedEntry { numerator: numer, denominator: den_exps, circle });
    }
    Reduced { factors, entries }
}

/// The common denominator's factors and the cancelled ones, each sorted, with their real zeros.
pub(super) struct Denominator {
    /// Factors with multiplicity ≥ 1 in the common denominator.
    pub factors: Vec<DenominatorFactor>,
    /// Factors of det JJᵀ·(∂G/∂q·n_J) that cancel completely.
    pub cancelled: Vec<DenominatorFactor>,
    /// For each table factor, its index in `factors`, if it is there.
    pub index_of: Vec<Option<usize>>,
    /// The real roots of the factors in one angle.
    pub roots: Vec<Root>,
}

/// Sorts the factors (by angle variables, degree, then canonically) and finds their real zeros.
pub(super) fn classify(graph: &mut Graph, vars: &HalfAngle, reduced: &Reduced) -> Denominator {
    let mut factors = Vec::new();
    let mut cancelled = Vec::new();
    let mut index_of: Vec<Option<usize>> = vec![None; reduced.factors.len()];
    for (idx, row) in reduced.factors.iter().enumerate() {
        if row.common == 0 && row.raw == 0 {
            continue;
        }
        let df = DenominatorFactor {
            info: factor_info(graph, vars, &row.factor, row.proven),
            multiplicity: row.common,
            raw_multiplicity: row.raw,
            kind: row.kind,
            real: real_zeros(graph, vars, &row.factor),
        };
        if row.common > 0 {
            index_of[idx] = Some(factors.len());
            factors.push(df);
        } else {
            cancelled.push(df);
        }
    }
    sort_tracking(&mut factors, &mut index_of);
    sort_tracking(&mut cancelled, &mut Vec::new());
    let mut roots = Vec::new();
    for (i, f) in factors.iter().enumerate() {
        if let RealZeros::Points { joint, q } = &f.real {
            roots.extend(q.iter().map(|&q| Root { factor: i, joint: joint.clone(), q }));
        }
    }
    Denominator { factors, cancelled, index_of, roots }
}

/// Sorts `list` by [`cmp_factor`] and moves the indices in `index_of` along with it.
fn sort_tracking(list: &mut Vec<DenominatorFactor>, index_of: &mut [Option<usize>]) {
    let mut perm: Vec<usize> = (0..list.len()).collect();
    perm.sort_by(|&a, &b| cmp_factor(&list[a].info.factor, &list[b].info.factor));
    let sorted: Vec<DenominatorFactor> = perm.iter().map(|&i| list[i].clone()).collect();
    for slot in index_of.iter_mut() {
        if let Some(old) = *slot {
            *slot = perm.iter().position(|&p| p == old);
        }
    }
    *list = sorted;
}

/// The entries in lowest terms with their printed numerators and denominators.
pub(super) fn entries(
    graph: &mut Graph,
    vars: &HalfAngle,
    reduced: &Reduced,
    denominator: &Denominator,
) -> Vec<Entry> {
    let mut out = Vec::new();
    for e in &reduced.entries {
        let den_poly = e.denominator.iter().fold(Poly::one(), |acc, &(idx, k)| {
            match &reduced.factors[idx].factor {
                FactorPoly::Poly(p) => acc.mul(&p.pow(k)),
                FactorPoly::AtPi(_) => acc,
            }
        });
        let value =
            HalfAngleFn { num: e.numerator.clone(), den: den_poly, circle: e.circle.clone() };
        let den_list: Vec<(FactorInfo, u32)> = e
            .denominator
            .iter()
            .filter_map(|&(idx, k)| {
                denominator.index_of[idx].map(|j| (denominator.factors[j].info.clone(), k))
            })
            .collect();
        let (denominator_text, den_scale, denominator_plain) = if e.numerator.is_zero() {
            ("1".to_owned(), Rational::ONE, "1".to_owned())
        } else {
            product_text_scaled(&den_list, vars)
        };
        let (num_text, num_plain) = entry_numerator(graph, vars, &value, &den_scale);
        out.push(Entry {
            value,
            numerator: num_text,
            numerator_plain: num_plain,
            denominator: denominator_text,
            denominator_plain,
        });
    }
    out
}
