//! Singularity analysis of the extended-Jacobian law (§5): the poles of (5.4) in lowest terms,
//! the branches of G = 0 and where they cross (`kinsym poles`).
//!
//! For r = 1, (5.2)–(5.3) write the law as `q̇ = J⁺ẋ − v·n_J` with
//! `v = (∂G/∂q · J⁺ẋ)/(∂G/∂q · n_J)`. The row vector (5.4) `(∂G/∂q · J⁺)/(∂G/∂q · n_J)` with
//! `J⁺ = Jᵀ adj(JJᵀ)/det(JJᵀ)` is a vector of rational functions of the angles; its poles are
//! the singularities that matter. [`analyse`] computes, in half-angle tangents (see
//! [`crate::half_angle`]):
//! - each entry `N_k / (det JJᵀ · ∂G/∂q·n_J)` in lowest terms: the two denominator pieces are
//!   factored into irreducibles over Q (with the factor `cos(qᵢ/2)` for the root `qᵢ = π`), and
//!   each factor's multiplicity in the numerators is found by exact trial division, so no
//!   general GCD of the large numerators is needed;
//! - the common denominator, as irreducible factors with multiplicities, each *kinematic* when
//!   it divides det JJᵀ and *algorithmic* otherwise, and its real roots;
//! - the factors of det JJᵀ·(∂G/∂q·n_J) that cancel (zeros of det J_e that are not poles);
//! - the factorisation of G itself: every branch of G = 0, named after the angle relation it
//!   stands for (`q2 − q3`, `q2 + q3 − π`, …) or `P (degree d)`;
//! - with a relation (`--on "q3 = q2"`) substituted before reducing: which branch it lies on,
//!   and the crossings on it — points where another branch meets it or where it is singular,
//!   so that ∇G = 0 and J_e is singular although the factor cancels from (5.4) — as exact
//!   roots of the other branches restricted to the relation (q = π included);
//! - without a relation, when G depends on two angles: the crossings of distinct branches over
//!   the whole torus, seeded on a grid and refined by Newton's method (marked numeric);
//! - for the setting of the paper's Example 5.1, a comparison with the claimed denominator
//!
//! The analysis is a list of passes, one file each, with a typed output:
//! `restrict` (parameters and the relation substituted) → `half_angle` (conversion to
//! half-angle tangents) → `eq54` (the numerators and denominator pieces of (5.4)) →
//! `reduce` (lowest terms: the factor table, multiplicities, kinematic or algorithmic) →
//! `branches` (the factors of G) → `crossings` (the relation's branch and crossings) →
//! `example_5_1` (the paper's claim, when it applies). `zeros` finds real roots of
//! factors, `factors` prints them, `trig_factor` factors any trigonometric expression the
//! same way, and `render` writes an [`Analysis`] as text or JSON.

mod analysis;
mod branches;
mod crossings;
mod eq54;
mod example_5_1;
mod factors;
mod half_angle;
mod reduce;
mod render;
mod restrict;
mod trig_factor;
mod zeros;

pub use analysis::{
    Analysis, Branch, Comparison, Crossing, DenominatorFactor, Entry, FactorInfo, FactorPoly, Kind,
    OnRelation, RealZeros, Root,
};
pub use restrict::parse_relation;
pub use trig_factor::{factor_trig, TrigFactors};

use crate::derivation::{Derivation, NullSpace};
use crate::expr::Graph;
use crate::half_angle::RationalError;
use crate::number::Rational;

/// The default bound on the number of terms of the half-angle polynomials.
pub const DEFAULT_TERM_LIMIT: usize = 60_000;

/// Why the analysis could not be made.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum PolesError {
    /// (5.4) is defined for one redundant degree of freedom.
    #[error("the pole analysis of (5.4) needs r = 1, but the robot has r = {0}")]
    Redundancy(usize),
    /// The `--on` relation does not parse or names something unknown.
    #[error("invalid relation '{text}': {message}")]
    Relation {
        /// The relation as given.
        text: String,
        /// What is wrong, with a caret line where it applies.
        message: String,
    },
    /// A quantity is not a rational function of half-angle tangents.
    #[error(transparent)]
    Rational(#[from] RationalError),
    /// The exact computation exceeds the term budget.
    #[error("the exact pole analysis is out of reach for this robot: {stage} has {terms} terms in half-angle tangents (budget {limit}); `kinsym map` still draws the singularities numerically")]
    TooLarge {
        /// Which quantity outgrew the budget.
        stage: &'static str,
        /// Terms reached.
        terms: usize,
        /// The budget.
        limit: usize,
    },
}

impl PolesError {
    /// Names the stage of a size error.
    fn at(self, stage: &'static str) -> PolesError {
        match self {
            PolesError::Rational(RationalError::TooLarge { terms, limit }) => {
                PolesError::TooLarge { stage, terms, limit }
            }
            other => other,
        }
    }
}

/// Options of [`analyse`].
#[derive(Clone, Debug)]
pub struct Options {
    /// A relation such as `q3 = q2`, substituted before reducing.
    pub relation: Option<String>,
    /// Values for symbolic robot parameters, substituted exactly.
    pub params: Vec<(String, Rational)>,
    /// The term limit of the half-angle polynomials.
    pub term_limit: usize,
}

impl Default for Options {
    fn default() -> Options {
        Options { relation: None, params: Vec::new(), term_limit: DEFAULT_TERM_LIMIT }
    }
}

impl Options {
    /// With a relation.
    #[must_use]
    pub fn with_relation(mut self, relation: &str) -> Options {
        self.relation = Some(relation.to_owned());
        self
    }
}

/// Everything of the module documentation for one derivation.
pub fn analyse(
    graph: &mut Graph,
    d: &Derivation,
    robot: &str,
    options: &Options,
) -> Result<Analysis, PolesError> {
    let r = d.redundancy();
    let NullSpace::Vector(n_j) = &d.null_space else {
        return Err(PolesError::Redundancy(r));
    };
    if r != 1 {
        return Err(PolesError::Redundancy(r));
    }
    let restricted = restrict::apply(graph, d, n_j, options)?;
    let inputs = half_angle::convert(graph, &restricted, options.term_limit)?;
    let eq54 = eq54::compute(&inputs, options.term_limit)?;
    let reduced = reduce::lowest_terms(&eq54, inputs.vars.n_angles());
    let denominator = reduce::classify(graph, &inputs.vars, &reduced);
    let entries = reduce::entries(graph, &inputs.vars, &reduced, &denominator);
    let mut notes = Vec::new();
    let g = branches::of_g(graph, &inputs.vars, &inputs.g_full, &mut notes);
    let (relation, crossings) = crossings::find(
        graph,
        &inputs.vars,
        &d.model.joints,
        &inputs.g,
        &g.branches,
        restricted.relation,
        &mut notes,
    );
    let example_5_1 = inputs.claim.as_ref().map(|claim| {
        example_5_1::compare(graph, &inputs.vars, claim, &denominator.factors, relation.as_ref())
    });
    for f in denominator.factors.iter().chain(&denominator.cancelled) {
        if !f.info.proven_irreducible {
            notes.push(format!("the factor {} is not proven irreducible", f.info.halfangle));
        }
    }
    let model = &d.model;
    Ok(Analysis {
        robot: robot.to_owned(),
        objective: d.objective.source().to_owned(),
        dims: (model.dof(), model.task_dim()),
        task: model.task,
        vars: inputs.vars,
        relation,
        entries,
        denominator: denominator.factors,
        cancelled: denominator.cancelled,
        roots: denominator.roots,
        g_factors: g.branches,
        g_unit: g.unit,
        crossings,
        notes,
        example_5_1,
    })
}

#[cfg(test)]
mod tests;
