//! Steps 1–3 of a certificate: the columns and brackets as expressions, the normal form of
//! the off-D numerators within the budget, and, for covectors that are differentials, the dual
//! form of Frobenius' condition when the brackets are too large; each outcome with the text of
//! its argument.

use super::bracket::{self, Brackets, ZeroTest};
use super::columns::{self, Columns};
use super::{CertifyError, Method, Options};
use crate::derivation::Derivation;
use crate::expr::{ExprId, Graph};
use crate::solve::{Law, TapeFunction};

/// The symbolic route's result.
pub(super) enum Outcome {
    /// Repeatable, proved.
    Proved { text: String, method: Method, brackets: Option<Brackets> },
    /// Not repeatable, proved: `pair_index` has a nonzero off-D numerator.
    Disproved { text: String, columns: Columns, brackets: Brackets, pair_index: usize },
    /// Out of budget (or not attempted), with the reason.
    Abandoned(String),
}

/// Steps 1–3 of the module's procedure.
pub(super) fn symbolic(
    graph: &mut Graph,
    d: &Derivation,
    law: Law,
    relations: &[ExprId],
    options: &Options,
) -> Result<Outcome, CertifyError> {
    let Some(columns) = columns::columns(graph, d, law, relations)? else {
        return Ok(Outcome::Abandoned("the law has no symbolic columns".into()));
    };
    let Some(brackets) = bracket::brackets(graph, &d.model.joints, &columns) else {
        return Ok(Outcome::Abandoned(format!(
            "its denominator {} is identically zero",
            columns.denominator_name
        )));
    };
    let roots: Vec<ExprId> = brackets.full.iter().flatten().copied().collect();
    let nodes = graph.dag_size(&roots);
    if nodes > options.max_nodes {
        return Ok(Outcome::Abandoned(format!(
            "the brackets' expressions have {nodes} nodes (budget {})",
            options.max_nodes
        )));
    }
    let mut budget = options.budget;
    let (nu, den) = (columns.covector_name, columns.denominator_name);
    let off: Vec<ExprId> = brackets.off.iter().flatten().copied().collect();
    let r = columns.covectors.len();
    let pair_name = |k: usize| {
        let (i, j) = brackets.pairs[k / r];
        let which = if r == 1 { String::new() } else { format!("row {} of ", k % r + 1) };
        (i + 1, j + 1, which)
    };
    match bracket::zero_test(graph, &off, &mut budget) {
        ZeroTest::AllZero => {
            let check = match bracket::zero_test(graph, &brackets.annihilated, &mut budget) {
                ZeroTest::AllZero => format!("and {nu}·Nᵢ ≡ 0 too, so that D = ker {nu}"),
                ZeroTest::NonZero { .. } => {
                    // Cannot happen for these constructions; say so rather than claim.
                    return Ok(Outcome::Abandoned(format!(
                        "the normal form says {nu}·Nᵢ ≢ 0, which contradicts the construction"
                    )));
                }
                ZeroTest::TooLarge { .. } => format!(
                    "and {nu}·Nᵢ ≡ 0 holds by construction (an adjugate identity; its normal form is beyond what is left of the budget)"
                ),
            };
            let pairs = brackets.pairs.len();
            let text = format!(
                "The columns are aᵢ = Nᵢ/d with d = {den}; the component of [aᵢ, aⱼ] off D is {nu}·[Nᵢ, Nⱼ]/d². Its normal form is identically zero for every pair (i, j) ({pairs} of them){}, {check}: every bracket lies in D, D is involutive, and the law is repeatable (Frobenius; Shamir and Yomdin 1988: closed task paths lift to closed joint paths, locally).",
                if r == 1 { String::new() } else { format!(" and each of its {r} rows") }
            );
            Ok(Outcome::Proved { text, method: Method::Symbolic, brackets: Some(brackets) })
        }
        ZeroTest::NonZero { index, terms } => {
            let (i, j, which) = pair_name(index);
            let reduction = match bracket::zero_test(graph, &brackets.annihilated, &mut budget) {
                ZeroTest::AllZero => format!("{nu}·Nᵢ ≡ 0 by the normal form"),
                ZeroTest::NonZero { .. } => {
                    return Ok(Outcome::Abandoned(format!(
                        "the normal form says {nu}·Nᵢ ≢ 0, which contradicts the construction"
                    )));
                }
                ZeroTest::TooLarge { .. } => format!(
                    "{nu}·Nᵢ ≡ 0 by construction, an identity beyond what is left of the budget to re-check"
                ),
            };
            let text = format!(
                "The columns are aᵢ = Nᵢ/d with d = {den}; the component of [aᵢ, aⱼ] off D is {nu}·[Nᵢ, Nⱼ]/d² ({reduction}). For (i, j) = ({i}, {j}), {which}{nu}·[N{i}, N{j}] is not identically zero (its normal form has {terms} terms):"
            );
            let pair_index = index / r;
            Ok(Outcome::Disproved { text, columns, brackets, pair_index })
        }
        ZeroTest::TooLarge { .. } => {
            let exact_covectors =
                matches!(law, Law::ExtendedJacobian | Law::GeneralizedInverse | Law::Functional);
            let why = format!(
                "the normal forms of {nu}·[Nᵢ, Nⱼ] exceed the symbolic budget ({} terms, {} term operations)",
                options.budget.terms, options.budget.work
            );
            if !exact_covectors {
                return Ok(Outcome::Abandoned(why));
            }
            match bracket::zero_test(graph, &brackets.annihilated, &mut budget) {
                ZeroTest::AllZero => {
                    let g = if law == Law::Functional { "h" } else { "G" };
                    let text = format!(
                        "The columns are aᵢ = Nᵢ/d with d = {den}; {why}, so the dual form of Frobenius' condition decides instead. The normal form gives {nu}·Nᵢ ≡ 0 for every column, so D = ker {nu} where d ≠ 0; the rows of {nu} are the differentials d{g}ₖ of the r functions {g}ₖ, closed 1-forms, so d(d{g}ₖ) ∧ d{g}₁ ∧ … ∧ d{g}_r = 0 for every k: D is involutive (its leaves are the level sets of {g}), and the law is repeatable (Frobenius; Shamir and Yomdin 1988, locally)."
                    );
                    Ok(Outcome::Proved { text, method: Method::Dual, brackets: None })
                }
                _ => Ok(Outcome::Abandoned(format!(
                    "{why}, and so does the check {nu}·Nᵢ ≡ 0 the dual form of Frobenius' condition needs"
                ))),
            }
        }
    }
}

/// The brackets compiled with the parameter values, if every parameter has one.
pub(super) fn compile(
    graph: &Graph,
    d: &Derivation,
    brackets: &Brackets,
    params: &[(&str, f64)],
    unbound: &[String],
) -> Option<TapeFunction> {
    if !unbound.is_empty() {
        return None;
    }
    let roots: Vec<ExprId> = brackets.full.iter().flatten().copied().collect();
    TapeFunction::new(graph, &d.model.joints, &roots, params).ok()
}
