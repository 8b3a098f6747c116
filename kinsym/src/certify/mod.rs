//! `kinsym certify`: whether a velocity law is repeatable, decided symbolically, and the drift
//! of a small closed task loop predicted from its Lie brackets.
//!
//! A law q̇ = A(q)·ẋ that is linear in ẋ has columns a₁ … a_m, vector fields on joint space.
//! It is repeatable on a region — every closed task path there lifts to a closed joint path —
//! exactly when the distribution D = span{a₁, …, a_m} is involutive there: every Lie bracket
//! [aᵢ, aⱼ] = (∂aⱼ/∂q)·aᵢ − (∂aᵢ/∂q)·aⱼ lies in D (Frobenius; Shamir and Yomdin, "Repeatability
//! of redundant manipulators: mathematical solution of the problem", IEEE TAC 1988). Where it
//! does not, a small loop of signed area α in the (xᵢ, xⱼ) plane moves the joints by about
//! α·[aᵢ, aⱼ] per cycle (`drift`), which is what `kinsym simulate` measures.
//!
//! For each law, [`analyse`]:
//! 1. builds the columns as numerators over one common denominator, aᵢ = Nᵢ/d, with the r
//!    covectors ν that annihilate them (`columns`): the pseudoinverse (3.2), the extended
//!    Jacobian (4.3), its generalised-inverse form (5.2)–(5.3) and §3's functional constraint;
//! 2. decides whether νₖ·[Nᵢ, Nⱼ] vanishes identically by the normal form (`bracket`: this is
//!    the component of [aᵢ, aⱼ] off D, times d², because νₖ·Nₗ ≡ 0), within a [`Budget`] of
//!    terms and work: zero for every pair is a **proof** of repeatability where d ≠ 0, a
//!    nonzero normal form a proof of the contrary, with a witness configuration where the
//!    value is computed exactly in Q (`exact`);
//! 3. when the brackets exceed the budget and the covectors are differentials (∂G/∂q, ∂h/∂q),
//!    proves repeatability from the dual form of Frobenius' condition instead, if the normal
//!    form confirms νₖ·Nᵢ ≡ 0 within what is left of the budget;
//! 4. otherwise falls back to brackets by finite differences of the interpreted law at
//!    sample configurations, with an error estimate (`numeric`): a numeric verdict, labelled
//!    so, never "proved".
//!
//! The null-space law, damped least squares and the finite-difference extended Jacobian are
//! not analysed ([`not_analysed_reason`] says why). [`Analysis::at`] evaluates the brackets and
//! their distance from D at a configuration, [`Analysis::predict_drift`] the first-cycle drift
//! of a loop, and `render` writes the text and JSON of `kinsym certify`.

mod bracket;
mod columns;
mod drift;
mod exact;
mod fallback;
mod numeric;
mod proof;
mod render;
mod witness;

use nalgebra::{DMatrix, DVector};

pub use crate::simplify::Budget;
pub use render::{json, text, LawReport};

use crate::derivation::{Derivation, DerivationError};
use crate::expr::{ExprId, Graph, SymbolId};
use crate::number::Rational;
use crate::solve::{Law, TapeFunction, DEFAULT_SINGULAR_RATIO};
use crate::trajectory::Path;

use fallback::numeric_verdict;
use numeric::NumericLaw;
use proof::{compile, symbolic, Outcome};
use witness::{witness, witness_text};

/// Why a certificate, or a value of one, could not be computed.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum CertifyError {
    /// The law is not analysed (asked for explicitly).
    #[error("{law}: not analysed: {reason}")]
    NotAnalysed {
        /// The law's name.
        law: &'static str,
        /// Why.
        reason: &'static str,
    },
    /// A configuration with the wrong number of joint values.
    #[error("the robot has {expected} joints, got {found} values")]
    Joints {
        /// n.
        expected: usize,
        /// The values given.
        found: usize,
    },
    /// A configuration with a non-finite value.
    #[error("q{joint} = {value} is not finite")]
    NonFinite {
        /// The joint, 1-based.
        joint: usize,
        /// Its value.
        value: f64,
    },
    /// The law is singular at the configuration: its columns (and brackets) are not defined.
    #[error("{law} is singular at q = ({q}): {reason}")]
    Singular {
        /// The law's name.
        law: &'static str,
        /// The configuration, as given.
        q: String,
        /// The singularity and its value.
        reason: String,
    },
    /// The robot has symbolic parameters without values, and a number is needed.
    #[error("the robot has symbolic parameters ({0}): give their values (--param)")]
    Unbound(String),
    /// The loop is open, or does not fit the task.
    #[error("the loop {0}")]
    Loop(String),
    /// The functional constraint's relations are malformed.
    #[error(transparent)]
    Derivation(#[from] DerivationError),
}

/// The verdict of a certificate.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Verdict {
    /// D is involutive: closed task paths give closed joint paths.
    Repeatable,
    /// D is not involutive: some closed task paths drift.
    NotRepeatable,
    /// The law is not linear in ẋ (or has no symbolic form), or the test was inconclusive.
    NotAnalysed,
}

impl Verdict {
    /// The JSON name: `repeatable`, `not_repeatable`, `not_analysed`.
    pub fn name(self) -> &'static str {
        match self {
            Verdict::Repeatable => "repeatable",
            Verdict::NotRepeatable => "not_repeatable",
            Verdict::NotAnalysed => "not_analysed",
        }
    }
}

/// How a verdict was reached.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Method {
    /// By the normal form of the off-D components of the brackets: a proof.
    Symbolic,
    /// By the dual form of Frobenius' condition on differentials, with νₖ·Nᵢ ≡ 0 by the
    /// normal form: a proof.
    Dual,
    /// By finite differences at sample configurations: evidence, not a proof.
    Numeric,
}

impl Method {
    /// The JSON name: `symbolic`, `symbolic_dual`, `numeric`.
    pub fn name(self) -> &'static str {
        match self {
            Method::Symbolic => "symbolic",
            Method::Dual => "symbolic_dual",
            Method::Numeric => "numeric",
        }
    }
}

/// A configuration where a bracket leaves D.
#[derive(Clone, Debug, PartialEq)]
pub struct Witness {
    /// The configuration.
    pub q: Vec<f64>,
    /// Its angles exactly (`π/2`, `2·atan(1/2)`), when the value was computed in Q.
    pub q_exact: Option<Vec<String>>,
    /// The parameter values used, as text (`r1 = 1`).
    pub params: Vec<String>,
    /// The pair (i, j), 1-based.
    pub pair: (usize, usize),
    /// [aᵢ, aⱼ] there (n numbers; rounded from the exact values when `exact`).
    pub bracket: Vec<f64>,
    /// The Euclidean distance of the bracket from D.
    pub off_distribution: f64,
    /// Whether νₖ·[Nᵢ, Nⱼ] ≠ 0 was established in exact arithmetic.
    pub exact: bool,
    /// The finite-difference error estimate of `bracket` (numeric witnesses).
    pub error_estimate: Option<f64>,
}

/// The certificate of one law.
#[derive(Clone, Debug, PartialEq)]
pub struct Certificate {
    /// The law.
    pub law: Law,
    /// The verdict.
    pub verdict: Verdict,
    /// How it was reached (`None` for a law not analysed).
    pub method: Option<Method>,
    /// Whether the verdict is proved (symbolic), not only supported numerically.
    pub proved: bool,
    /// The argument, in words, with its numbers.
    pub proof: String,
    /// Where the verdict holds: where the columns' denominator does not vanish.
    pub domain: Option<String>,
    /// For a law that is not repeatable, where and how.
    pub witness: Option<Witness>,
}

/// One bracket at a configuration.
#[derive(Clone, Debug, PartialEq)]
pub struct BracketValue {
    /// The pair (i, j), 1-based, i < j.
    pub pair: (usize, usize),
    /// [aᵢ, aⱼ] (n numbers).
    pub value: Vec<f64>,
    /// The Euclidean distance of [aᵢ, aⱼ] from D.
    pub off_distribution: f64,
    /// ‖[aᵢ, aⱼ]‖.
    pub norm: f64,
    /// The error estimate when the bracket is by finite differences (`None`: evaluated from
    /// its expression).
    pub error_estimate: Option<f64>,
}

/// What [`analyse`] may spend and assume.
#[derive(Clone, Debug, PartialEq)]
pub struct Options {
    /// The symbolic budget of one law (every normal form of it together).
    pub budget: Budget,
    /// The most DAG nodes of a law's brackets before the symbolic route is not attempted.
    pub max_nodes: usize,
    /// The configurations of a numeric verdict.
    pub samples: usize,
    /// The candidate configurations tried for an exact witness.
    pub witness_tries: usize,
    /// The threshold below which a law's matrix counts as singular
    /// ([`crate::solve::DEFAULT_SINGULAR_RATIO`]).
    pub singular_ratio: f64,
    /// Values of the robot's symbolic parameters (exact). A symbolic certificate holds for
    /// every value; numbers (witness, brackets at a configuration) need them.
    pub params: Vec<(String, Rational)>,
    /// The functional constraint's relations hₖ(q) (r of them); `None` locks the last r joints.
    pub relations: Option<Vec<ExprId>>,
}

impl Default for Options {
    /// 50 000 terms and 2·10⁷ term operations (2 to 12 s at most in a release build), 6 numeric
    /// samples, 400 witness candidates, the laws' singularity threshold.
    fn default() -> Self {
        Options {
            budget: Budget { terms: 50_000, work: 20_000_000 },
            max_nodes: 400_000,
            samples: 6,
            witness_tries: 400,
            singular_ratio: DEFAULT_SINGULAR_RATIO,
            params: Vec::new(),
            relations: None,
        }
    }
}

/// Why a law is not analysed, or `None` for the laws [`analyse`] certifies.
pub fn not_analysed_reason(law: Law) -> Option<&'static str> {
    match law {
        Law::NullSpace => Some(
            "the law is not linear in ẋ: q̇ = J⁺ẋ + k(I − J⁺J)∇g moves the joints when ẋ = 0 (a drift field along the fibre), so it is not of the form A(q)·ẋ whose repeatability is the involutivity of span A",
        ),
        Law::Dls => Some(
            "damped least squares does not track the task (J·Jᵀ(JJᵀ + λ²I)⁻¹ ≠ I), so a closed task path is not followed exactly and the involutivity criterion for laws with J·A = I does not apply (with adaptive damping λ also depends on σ_min(J), which is not a rational function of the joints)",
        ),
        Law::ExtendedJacobianNumeric => Some(
            "∂G/∂q by finite differences: the law has no symbolic columns; it approximates extended_jacobian, whose certificate is that of the law it approximates",
        ),
        _ => None,
    }
}

/// One law's certificate and what is needed to evaluate its brackets.
pub struct Analysis {
    certificate: Certificate,
    n: usize,
    m: usize,
    /// The brackets [aᵢ, aⱼ] compiled (pairs in order, n entries each), when the certificate
    /// is symbolic and the parameters have values.
    symbolic: Option<TapeFunction>,
    /// The interpreted columns, or why they are missing.
    numeric: Result<NumericLaw, CertifyError>,
}

impl Analysis {
    /// The certificate.
    pub fn certificate(&self) -> &Certificate {
        &self.certificate
    }

    fn numeric(&self) -> Result<&NumericLaw, CertifyError> {
        self.numeric.as_ref().map_err(Clone::clone)
    }

    fn check(&self, q: &[f64]) -> Result<(), CertifyError> {
        if let Some(reason) = not_analysed_reason(self.certificate.law) {
            return Err(CertifyError::NotAnalysed { law: self.certificate.law.name(), reason });
        }
        if q.len() != self.n {
            return Err(CertifyError::Joints { expected: self.n, found: q.len() });
        }
        if let Some((i, &value)) = q.iter().enumerate().find(|(_, v)| !v.is_finite()) {
            return Err(CertifyError::NonFinite { joint: i + 1, value });
        }
        Ok(())
    }

    fn singular(&self, q: &[f64], reason: String) -> CertifyError {
        let q = q.iter().map(|v| v.to_string()).collect::<Vec<_>>().join(", ");
        CertifyError::Singular { law: self.certificate.law.name(), q, reason }
    }

    /// The columns A(q) (n×m), or the singularity that leaves them undefined.
    fn columns_at(&self, q: &[f64]) -> Result<DMatrix<f64>, CertifyError> {
        self.numeric()?.columns(q).map_err(|reason| self.singular(q, reason))
    }

    /// Every bracket at q (pairs i < j in order) with its distance from D: from its
    /// expression when the certificate is symbolic, by differences otherwise.
    pub fn at(&self, q: &[f64]) -> Result<Vec<BracketValue>, CertifyError> {
        self.check(q)?;
        let a = self.columns_at(q)?;
        let mut out = Vec::new();
        match &self.symbolic {
            Some(tape) => {
                let v = tape.eval(q).map_err(|e| self.singular(q, e.to_string()))?;
                let mut k = 0;
                for i in 0..self.m {
                    for j in i + 1..self.m {
                        let b = DVector::from_column_slice(&v[k * self.n..(k + 1) * self.n]);
                        k += 1;
                        if b.iter().any(|x| !x.is_finite()) {
                            return Err(self.singular(q, "a bracket is not finite".into()));
                        }
                        out.push(bracket_value((i, j), &a, b, None));
                    }
                }
            }
            None => {
                let brackets =
                    self.numeric()?.brackets(q).map_err(|reason| self.singular(q, reason))?;
                for b in brackets {
                    out.push(bracket_value((b.i, b.j), &a, b.value, Some(b.error)));
                }
            }
        }
        Ok(out)
    }

    /// The first-cycle drift q(T) − q(0) predicted for one cycle of `path` started at q
    /// (`drift`): Σ_{i<j} αᵢⱼ·(I − A·J)·[aᵢ, aⱼ] with the loop's signed areas αᵢⱼ. Only the
    /// path's velocities matter: the loop is taken as moved to start at f(q).
    pub fn predict_drift(&self, q: &[f64], path: &dyn Path) -> Result<Vec<f64>, CertifyError> {
        self.check(q)?;
        if !path.is_closed() {
            return Err(CertifyError::Loop(
                "is open: a drift is predicted for closed loops".into(),
            ));
        }
        if path.dim() != self.m {
            return Err(CertifyError::Loop(format!(
                "has {} coordinates, the task {}",
                path.dim(),
                self.m
            )));
        }
        let brackets = self.at(q)?;
        let a = self.columns_at(q)?;
        let j = self.numeric()?.jacobian(q).map_err(|reason| self.singular(q, reason))?;
        let areas = drift::loop_areas(path);
        let pairs: Vec<((usize, usize), DVector<f64>)> = brackets
            .iter()
            .map(|b| ((b.pair.0 - 1, b.pair.1 - 1), DVector::from_column_slice(&b.value)))
            .collect();
        Ok(drift::predict(&areas, &a, &j, &pairs).as_slice().to_vec())
    }
}

fn bracket_value(
    (i, j): (usize, usize),
    a: &DMatrix<f64>,
    b: DVector<f64>,
    error: Option<f64>,
) -> BracketValue {
    BracketValue {
        pair: (i + 1, j + 1),
        off_distribution: numeric::off_distribution(a, &b),
        norm: b.norm(),
        value: b.as_slice().to_vec(),
        error_estimate: error,
    }
}

/// The robot's parameters: the symbols of J and g other than the joints and π.
fn parameters(graph: &Graph, d: &Derivation) -> Vec<SymbolId> {
    let mut roots: Vec<ExprId> = d.model.jacobian.iter().flatten().copied().collect();
    roots.push(d.g);
    graph
        .free_symbols(&roots)
        .into_iter()
        .filter(|s| *s != SymbolId::PI && !d.model.joints.contains(s))
        .collect()
}

/// The domain of a law's certificate in words.
fn domain(law: Law) -> &'static str {
    match law {
        Law::PseudoInverse => "where J has full rank (det JJᵀ ≠ 0)",
        Law::ExtendedJacobian => "where det J_e ≠ 0",
        Law::GeneralizedInverse => {
            "where J has full rank and ∂G/∂q·Z is regular (det JJᵀ ≠ 0 and det J_e ≠ 0)"
        }
        Law::Functional => "where det [J; ∂h/∂q] ≠ 0",
        _ => "",
    }
}

/// Certifies `law` for derivation `d`.
///
/// ```
/// use kinsym::certify::{analyse, Options, Verdict};
/// use kinsym::problem::ProblemSpec;
/// use kinsym::solve::Law;
/// let mut g = kinsym::Graph::new();
/// let d = ProblemSpec::new("planar3r", "sin_sq(2,3)").derive(&mut g).unwrap().derivation;
/// let ej = analyse(&mut g, &d, Law::ExtendedJacobian, &Options::default()).unwrap();
/// assert_eq!(ej.certificate().verdict, Verdict::Repeatable);
/// assert!(ej.certificate().proved);
/// let pinv = analyse(&mut g, &d, Law::PseudoInverse, &Options::default()).unwrap();
/// assert_eq!(pinv.certificate().verdict, Verdict::NotRepeatable);
/// assert!(pinv.certificate().witness.as_ref().is_some_and(|w| w.exact));
/// ```
pub fn analyse(
    graph: &mut Graph,
    d: &Derivation,
    law: Law,
    options: &Options,
) -> Result<Analysis, CertifyError> {
    let (n, m) = (d.model.dof(), d.model.task_dim());
    let params_f64: Vec<(String, f64)> =
        options.params.iter().map(|(k, v)| (k.clone(), v.to_f64())).collect();
    let params: Vec<(&str, f64)> = params_f64.iter().map(|(k, v)| (k.as_str(), *v)).collect();
    let unbound: Vec<String> = parameters(graph, d)
        .into_iter()
        .map(|s| graph.symbol_name(s).to_owned())
        .filter(|name| !options.params.iter().any(|(k, _)| k == name))
        .collect();
    if let Some(reason) = not_analysed_reason(law) {
        let certificate = Certificate {
            law,
            verdict: Verdict::NotAnalysed,
            method: None,
            proved: false,
            proof: format!("not analysed: {reason}"),
            domain: None,
            witness: None,
        };
        let numeric = Err(CertifyError::NotAnalysed { law: law.name(), reason });
        return Ok(Analysis { certificate, n, m, symbolic: None, numeric });
    }
    let relations = match &options.relations {
        Some(r) => r.clone(),
        None => columns::default_relations(graph, d),
    };
    if law == Law::Functional && relations.len() != d.redundancy() {
        let (expected, found) = (d.redundancy(), relations.len());
        return Err(DerivationError::ConstraintCount { expected, found }.into());
    }
    let numeric = if unbound.is_empty() {
        NumericLaw::new(graph, d, law, &relations, &params, options.singular_ratio)
            .map_err(|e| CertifyError::Unbound(e.to_string()))
    } else {
        Err(CertifyError::Unbound(unbound.join(", ")))
    };
    let mut analysis = Analysis {
        certificate: Certificate {
            law,
            verdict: Verdict::NotAnalysed,
            method: None,
            proved: false,
            proof: String::new(),
            domain: Some(domain(law).to_owned()),
            witness: None,
        },
        n,
        m,
        symbolic: None,
        numeric,
    };
    let symbolic = symbolic(graph, d, law, &relations, options)?;
    let param_note = if parameters(graph, d).is_empty() {
        String::new()
    } else {
        let names: Vec<&str> =
            parameters(graph, d).into_iter().map(|s| graph.symbol_name(s)).collect();
        format!(", for every value of the parameters {}", names.join(", "))
    };
    match symbolic {
        Outcome::Proved { text, method, brackets } => {
            analysis.certificate.verdict = Verdict::Repeatable;
            analysis.certificate.method = Some(method);
            analysis.certificate.proved = true;
            analysis.certificate.proof = format!("{text} Proved {}{param_note}.", domain(law));
            if let Some(b) = brackets {
                analysis.symbolic = compile(graph, d, &b, &params, &unbound);
            }
        }
        Outcome::Disproved { text, columns, brackets, pair_index } => {
            analysis.certificate.verdict = Verdict::NotRepeatable;
            analysis.certificate.method = Some(Method::Symbolic);
            analysis.certificate.proved = true;
            analysis.symbolic = compile(graph, d, &brackets, &params, &unbound);
            let found = witness(graph, d, &columns, &brackets, pair_index, options, &analysis);
            let shown = match &found {
                Some(w) => witness_text(w),
                None => "no witness configuration was found among the candidates".to_owned(),
            };
            analysis.certificate.proof = format!(
                "{text} D is not involutive, so the law is not repeatable (Frobenius; Shamir and Yomdin 1988){param_note}. {shown}"
            );
            analysis.certificate.witness = found;
        }
        Outcome::Abandoned(why) => numeric_verdict(d, &mut analysis, &why, options),
    }
    Ok(analysis)
}

#[cfg(test)]
mod tests;
