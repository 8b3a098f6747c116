//! The display form: contraction of sine/cosine products back to angle sums, then factoring.
//!
//! The normal form spells `sin(q2+q3)` as `sin q2 cos q3 + cos q2 sin q3`. Here pairs of terms
//! that share everything but such a product are merged by the addition formulas
//! (`sin-of-sum`, `sin-of-difference`, `cos-of-sum`, `cos-of-difference`), repeatedly, so that
//! `cos q1 cos q2 cos q3 − …` becomes `cos(q1+q2+q3)`. Every rewrite halves two terms into one,
//! so the result is never longer than the input. Terms are visited in structural order, so the
//! outcome does not depend on the graph's history. Finally the common factor of all terms
//! (coefficient content, shared powers, shared sines and cosines) is pulled out.

use std::cmp::Ordering;

use crate::expr::{ExprId, Func, Graph, Node};
use crate::number::Rational;

/// An angle: a sum of integer multiples of base angles, sorted by base id, no zero multiple.
type Angle = Vec<(ExprId, i64)>;

/// `sin angle` or `cos angle`.
#[derive(Clone, PartialEq, Eq, PartialOrd, Ord, Debug)]
struct Trig {
    angle: Angle,
    is_sin: bool,
}

/// One term: `coef · Π plain · Π trig`.
#[derive(Clone, Debug)]
struct Term {
    coef: Rational,
    /// Other factors as `(base, exponent)`, sorted.
    plain: Vec<(ExprId, i32)>,
    /// Sines and cosines with multiplicity, sorted.
    trig: Vec<Trig>,
}

/// Readable form of a normal-form expression.
pub(super) fn tidy(graph: &mut Graph, s: ExprId) -> ExprId {
    let terms: Vec<ExprId> = match graph.node(s) {
        Node::Add(t) => graph.sorted_structurally(t),
        _ => vec![s],
    };
    let mut terms: Vec<Term> = terms.into_iter().map(|t| split_term(graph, t)).collect();
    contract(graph, &mut terms);
    build(graph, terms)
}

fn split_term(graph: &mut Graph, t: ExprId) -> Term {
    let (coef, rest) = graph.split_coefficient(t);
    let factors: Vec<ExprId> = match graph.node(rest) {
        Node::Mul(f) => f.to_vec(),
        Node::Const(_) => Vec::new(),
        _ => vec![rest],
    };
    let mut term = Term { coef, plain: Vec::new(), trig: Vec::new() };
    for f in factors {
        let (base, exp) = match graph.node(f) {
            Node::Pow(b, e) => (*b, *e),
            _ => (f, 1),
        };
        match graph.node(base) {
            Node::Func(func @ (Func::Sin | Func::Cos), arg) if exp > 0 => {
                let trig = Trig { angle: vec![(*arg, 1)], is_sin: *func == Func::Sin };
                term.trig.extend(std::iter::repeat_n(trig, exp as usize));
            }
            _ => {
                // Denominators and roots print better in display form too.
                let base = tidy_inside(graph, base);
                term.plain.push((base, exp));
            }
        }
    }
    term.plain.sort();
    term.trig.sort();
    term
}

/// Display form of the sums inside an atom (`1/(…)`, `√(…)`).
fn tidy_inside(graph: &mut Graph, base: ExprId) -> ExprId {
    match graph.node(base).clone() {
        Node::Add(_) => tidy(graph, base),
        Node::Func(f, arg) if matches!(graph.node(arg), Node::Add(_)) => {
            let inner = tidy(graph, arg);
            graph.func(f, inner)
        }
        _ => base,
    }
}

/// Applies the addition formulas until no pair of terms matches.
fn contract(graph: &Graph, terms: &mut Vec<Term>) {
    // Contraction is quadratic in the number of terms per round; beyond this the normal form
    // is too long to read anyway, and printing it as is stays correct.
    const MAX_TERMS: usize = 400;
    if terms.len() > MAX_TERMS {
        return;
    }
    // Two terms can merge only if they agree on the other factors, on |coefficient| and on
    // the number of sines and cosines: compare a hash of those first (the same pairs are tried
    // in the same order as without it, so the result is unchanged; only the rejects are cheap).
    let key = |t: &Term| {
        use std::hash::{Hash, Hasher};
        let mut h = rustc_hash::FxHasher::default();
        t.plain.hash(&mut h);
        t.coef.abs().hash(&mut h);
        t.trig.len().hash(&mut h);
        h.finish()
    };
    let mut keys: Vec<u64> = terms.iter().map(key).collect();
    'rounds: loop {
        for i in 0..terms.len() {
            for j in 0..terms.len() {
                if i == j || keys[i] != keys[j] {
                    continue;
                }
                if let Some(merged) = merge(graph, &terms[i], &terms[j]) {
                    let (lo, hi) = (i.min(j), i.max(j));
                    terms.remove(hi);
                    terms[lo] = merged;
                    combine_like_terms(terms);
                    keys = terms.iter().map(key).collect();
                    continue 'rounds;
                }
            }
        }
        break;
    }
}

fn combine_like_terms(terms: &mut Vec<Term>) {
    let mut out: Vec<Term> = Vec::with_capacity(terms.len());
    for t in terms.drain(..) {
        match out.iter_mut().find(|o| o.plain == t.plain && o.trig == t.trig) {
            Some(o) => o.coef = o.coef.add(&t.coef),
            None => out.push(t),
        }
    }
    out.retain(|t| !t.coef.is_zero());
    *terms = out;
}

/// The elements of `a` not matched in `b`, lazily (multiset difference of sorted lists).
fn unmatched<'a>(a: &'a [Trig], b: &'a [Trig]) -> impl Iterator<Item = &'a Trig> + 'a {
    let mut j = 0;
    a.iter().filter(move |x| {
        while j < b.len() && b[j] < **x {
            j += 1;
        }
        let matched = j < b.len() && b[j] == **x;
        if matched {
            j += 1;
        }
        !matched
    })
}

/// Elements of `a` not matched in `b`.
fn difference(a: &[Trig], b: &[Trig]) -> Vec<Trig> {
    unmatched(a, b).cloned().collect()
}

/// The elements of `a` not matched in `b`, when there are exactly two: the test at the heart
/// of [`merge`], without allocating, and stopping at the third.
fn unmatched_pair<'a>(a: &'a [Trig], b: &'a [Trig]) -> Option<[&'a Trig; 2]> {
    let mut it = unmatched(a, b);
    match (it.next(), it.next(), it.next()) {
        (Some(x), Some(y), None) => Some([x, y]),
        _ => None,
    }
}

/// `t + u` as one term when they form an addition formula.
fn merge(graph: &Graph, t: &Term, u: &Term) -> Option<Term> {
    if t.plain != u.plain || t.coef.abs() != u.coef.abs() {
        return None;
    }
    let same_sign = t.coef == u.coef;
    let (Some(dt), Some(du)) = (unmatched_pair(&t.trig, &u.trig), unmatched_pair(&u.trig, &t.trig))
    else {
        return None;
    };
    let has = |list: &[&Trig], angle: &Angle, is_sin: bool| {
        list.iter().any(|x| x.is_sin == is_sin && x.angle == *angle)
    };
    let new = match (dt[0].is_sin, dt[1].is_sin) {
        // t ∋ sin A cos B, u ∋ cos A sin B: sin(A ± B).
        (true, false) | (false, true) => {
            let (sin_a, cos_b) = if dt[0].is_sin { (dt[0], dt[1]) } else { (dt[1], dt[0]) };
            let (a, b) = (&sin_a.angle, &cos_b.angle);
            if !has(&du, a, false) || !has(&du, b, true) {
                return None;
            }
            let angle = if same_sign { add_angles(a, b, 1) } else { add_angles(a, b, -1) };
            Trig { angle, is_sin: true }
        }
        // t ∋ cos A cos B, u ∋ sin A sin B: cos(A ∓ B).
        (false, false) => {
            let (a, b) = (&dt[0].angle, &dt[1].angle);
            if !(du[0].is_sin && du[1].is_sin) {
                return None;
            }
            let matches = (du[0].angle == *a && du[1].angle == *b)
                || (du[0].angle == *b && du[1].angle == *a);
            if !matches {
                return None;
            }
            let angle = if same_sign { add_angles(a, b, -1) } else { add_angles(a, b, 1) };
            Trig { angle, is_sin: false }
        }
        (true, true) => return None,
    };
    let mut trig = difference(&t.trig, &[dt[0].clone(), dt[1].clone()]);
    let mut coef = t.coef.clone();
    let new = normalise(graph, new, &mut coef);
    if let Some(new) = new {
        trig.push(new);
    }
    trig.sort();
    Some(Term { coef, plain: t.plain.clone(), trig })
}

/// `a + sign·b`.
fn add_angles(a: &Angle, b: &Angle, sign: i64) -> Angle {
    let mut out = a.clone();
    for &(base, k) in b {
        match out.iter_mut().find(|(x, _)| *x == base) {
            Some(entry) => entry.1 += sign * k,
            None => out.push((base, sign * k)),
        }
    }
    out.retain(|(_, k)| *k != 0);
    out.sort();
    out
}

/// Makes the structurally first multiple of the angle positive (`sin(−x) = −sin x`,
/// `cos(−x) = cos x`); `None` for `cos 0 = 1`, and a zero coefficient for `sin 0`.
fn normalise(graph: &Graph, mut trig: Trig, coef: &mut Rational) -> Option<Trig> {
    if trig.angle.is_empty() {
        if trig.is_sin {
            *coef = Rational::ZERO;
        }
        return None;
    }
    let first = trig
        .angle
        .iter()
        .min_by(|x, y| match graph.cmp_structural(x.0, y.0) {
            Ordering::Equal => x.1.cmp(&y.1),
            o => o,
        })
        .map(|x| x.1)
        .unwrap_or(1);
    if first < 0 {
        for entry in trig.angle.iter_mut() {
            entry.1 = -entry.1;
        }
        if trig.is_sin {
            *coef = coef.neg();
        }
    }
    Some(trig)
}

fn trig_expr(graph: &mut Graph, trig: &Trig) -> ExprId {
    let parts: Vec<ExprId> =
        trig.angle.iter().map(|&(base, k)| graph.scale_by(Rational::int(k), base)).collect();
    let angle = graph.add(&parts);
    if trig.is_sin {
        graph.sin(angle)
    } else {
        graph.cos(angle)
    }
}

fn factors_of(graph: &mut Graph, plain: &[(ExprId, i32)], trig: &[Trig]) -> Vec<ExprId> {
    let mut out: Vec<ExprId> = plain.iter().map(|&(b, e)| graph.pow(b, e).unwrap_or(b)).collect();
    out.extend(trig.iter().map(|t| trig_expr(graph, t)));
    out
}

/// The sum of the terms, with their common factor pulled out.
fn build(graph: &mut Graph, terms: Vec<Term>) -> ExprId {
    if terms.len() <= 1 {
        let Some(t) = terms.into_iter().next() else {
            return graph.int(0);
        };
        let mut factors = factors_of(graph, &t.plain, &t.trig);
        factors.push(graph.constant(t.coef));
        return graph.mul(&factors);
    }
    // Common coefficient: the content, negative when every term is negative.
    let mut content = terms.iter().fold(Rational::ZERO, |g, t| g.gcd(&t.coef));
    if terms.iter().all(|t| t.coef.is_negative()) {
        content = content.neg();
    }
    // Common plain factors (positive powers only) and common sines/cosines.
    let mut common_plain: Vec<(ExprId, i32)> =
        terms[0].plain.iter().filter(|(_, e)| *e > 0).copied().collect();
    for t in &terms[1..] {
        common_plain.retain_mut(|(b, e)| match t.plain.iter().find(|(x, k)| x == b && *k > 0) {
            Some(&(_, k)) => {
                *e = (*e).min(k);
                true
            }
            None => false,
        });
    }
    let mut common_trig = terms[0].trig.clone();
    for t in &terms[1..] {
        let missing = difference(&common_trig, &t.trig);
        common_trig = difference(&common_trig, &missing);
    }
    let mut inner = Vec::with_capacity(terms.len());
    for t in &terms {
        let plain: Vec<(ExprId, i32)> = t
            .plain
            .iter()
            .filter_map(|&(b, e)| {
                let c = common_plain.iter().find(|(x, _)| *x == b).map_or(0, |p| p.1);
                (e - c != 0).then_some((b, e - c))
            })
            .collect();
        let trig = difference(&t.trig, &common_trig);
        let mut factors = factors_of(graph, &plain, &trig);
        let coef = t.coef.div(&content).unwrap_or_else(|| t.coef.clone());
        factors.push(graph.constant(coef));
        inner.push(graph.mul(&factors));
    }
    let sum = graph.add(&inner);
    let mut outer = factors_of(graph, &common_plain, &common_trig);
    outer.push(graph.constant(content));
    outer.push(sum);
    graph.mul(&outer)
}
