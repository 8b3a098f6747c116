//! Simplification: a canonical normal form for deciding equality, and a display form for people.
//!
//! [`simplify`] maps an expression to its normal form (see `canon`): a sum of monomials in the
//! symbols and in `sin`/`cos` of single base angles, reduced modulo `sin² + cos² = 1`. Two
//! expressions that are equal as trigonometric polynomials get the same [`ExprId`], so tests and
//! the derivation compare ids. The normal form is deterministic (it depends only on the
//! expression, never on hash-map order or on what else the graph holds) and idempotent.
//!
//! [`display`] starts from the normal form and makes it readable: products of sines and cosines
//! are contracted back to sines and cosines of angle sums (`sin(q2+q3)`), and the common factor
//! of the terms is pulled out (`−r3 (r1 sin(q2+q3) + r2 sin q3)`). Its result is equal to the
//! input (its normal form is the input's normal form), not a normal form itself.
//!
//! The fully expanded form can be large for long chains; a term limit turns a blow-up into
//! [`SimplifyError::TooLarge`] rather than a hang, and callers fall back to the DAG.

mod canon;
mod trig;

use crate::expr::{ExprId, Graph};

/// Why an expression has no normal form.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[non_exhaustive]
pub enum SimplifyError {
    /// A denominator simplifies to exactly zero.
    #[error("division by an expression that simplifies to zero ({denominator})")]
    DivisionByZero {
        /// The denominator, as written in the input.
        denominator: ExprId,
    },
    /// The expanded normal form would exceed the term limit.
    #[error("the expanded form is too large ({terms} terms)")]
    TooLarge {
        /// How many terms were reached when the computation stopped.
        terms: usize,
    },
}

/// The default bound on the number of terms of any intermediate polynomial.
pub const DEFAULT_TERM_LIMIT: usize = 200_000;

/// The normal form of `e`; equal trigonometric polynomials get equal ids.
pub fn simplify(graph: &mut Graph, e: ExprId) -> Result<ExprId, SimplifyError> {
    simplify_with_limit(graph, e, DEFAULT_TERM_LIMIT)
}

/// [`simplify`] with an explicit bound on the number of terms of intermediate polynomials.
pub fn simplify_with_limit(
    graph: &mut Graph,
    e: ExprId,
    term_limit: usize,
) -> Result<ExprId, SimplifyError> {
    if let Some(&s) = graph.simplify_memo.get(&e) {
        return Ok(s);
    }
    let s = canon::Canon::new(graph, term_limit).canonical(e)?;
    graph.simplify_memo.insert(e, s);
    // The normal form of a normal form is itself.
    graph.simplify_memo.insert(s, s);
    Ok(s)
}

/// A bound on the effort of normal forms, shared by several computations: `terms` bounds the
/// size of every intermediate polynomial (as [`simplify_with_limit`]'s limit does) and `work`
/// the term operations (products of terms, rewrites modulo sin² + cos² = 1, terms added) left
/// to spend. Work is counted, not timed, so the same input gets the same answer on every
/// machine. What an operation costs varies with the size of the coefficients and monomials:
/// on this project's 2-core machine (release build) 10⁷ operations took 1.2 s for a planar 4R,
/// 1.7 s for the iiwa7 and 6 s for the PUMA on a turntable, whose decimal lengths make large
/// rationals.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Budget {
    /// The most terms of any intermediate polynomial.
    pub terms: usize,
    /// The term operations left.
    pub work: u64,
}

/// [`simplify`] within `budget`, which is charged for the work done (also when the normal form
/// turns out too large). A normal form found earlier (by any call) is free.
pub fn simplify_with_budget(
    graph: &mut Graph,
    e: ExprId,
    budget: &mut Budget,
) -> Result<ExprId, SimplifyError> {
    if let Some(&s) = graph.simplify_memo.get(&e) {
        return Ok(s);
    }
    let mut canon = canon::Canon::new(graph, budget.terms);
    canon.work_left = budget.work;
    let result = canon.canonical(e);
    budget.work = canon.work_left;
    let s = result?;
    graph.simplify_memo.insert(e, s);
    graph.simplify_memo.insert(s, s);
    Ok(s)
}

/// Whether `a` and `b` are equal as trigonometric expressions (their difference simplifies to
/// zero). Both are reduced together, so they share base angles such as `q/2`.
pub fn equivalent(graph: &mut Graph, a: ExprId, b: ExprId) -> Result<bool, SimplifyError> {
    let d = graph.sub(a, b);
    let s = simplify(graph, d)?;
    Ok(graph.as_const(s).is_some_and(|c| c.is_zero()))
}

/// The number of terms of the expanded normal form of `e` (a measure of its size).
pub fn expanded_terms(
    graph: &mut Graph,
    e: ExprId,
    term_limit: usize,
) -> Result<usize, SimplifyError> {
    Ok(canon::Canon::new(graph, term_limit).poly_of(e)?.len())
}

/// A readable expression equal to `e`: angle sums contracted, common factors pulled out.
pub fn display(graph: &mut Graph, e: ExprId) -> Result<ExprId, SimplifyError> {
    display_with_limit(graph, e, DEFAULT_TERM_LIMIT)
}

/// [`display`] with a bound on the expansion: beyond `term_limit` terms the expression is too
/// long to read anyway, and [`SimplifyError::TooLarge`] comes back quickly.
pub fn display_with_limit(
    graph: &mut Graph,
    e: ExprId,
    term_limit: usize,
) -> Result<ExprId, SimplifyError> {
    let s = simplify_with_limit(graph, e, term_limit)?;
    Ok(trig::tidy(graph, s))
}

#[cfg(test)]
mod tests;
