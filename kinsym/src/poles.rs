//! Singularity analysis of the extended-Jacobian law (§5): the poles of (5.4) in lowest terms,
//! the branches of G = 0 and where they cross (`kinsym poles`).
//!
//! For r = 1, (5.2)–(5.3) write the law as `q̇ = J⁺ẋ − v·n_J` with
//! `v = (∂G/∂q · J⁺ẋ)/(∂G/∂q · n_J)`. The row vector (5.4) `(∂G/∂q · J⁺)/(∂G/∂q · n_J)` with
//! `J⁺ = Jᵀ adj(JJᵀ)/det(JJᵀ)` is a vector of rational functions of the angles; its poles are
//! the singularities that matter. [`analyse`] computes, in half-angle tangents (see
//! [`crate::rational`]):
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
//!   (sin q2 + sin 2q2)·|n_J|²: same zero set, same multiplicities, lowest terms.

use serde_json::{json, Value};

use crate::derivation::{Derivation, NullSpace};
use crate::expr::{ExprId, Graph, Node, SymbolId};
use crate::kinematics::{Task, TaskModel};
use crate::number::Rational;
use crate::parse::{self, ParseError, Resolution};
use crate::poly::{self, factor, Poly, UPoly};
use crate::print;
use crate::rational::{Converter, Form, HalfAngle, HalfAngleFn, RationalError, Relation};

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

/// An irreducible factor over Q of something in half-angle tangents.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum FactorPoly {
    /// A polynomial in the tangents (primitive, positive leading coefficient).
    Poly(Poly),
    /// `cos(qᵢ/2)` for angle variable `i`: the root `qᵢ = π` (`tᵢ = ∞`).
    AtPi(u32),
}

impl FactorPoly {
    /// Whether the factor involves no angle, only parameters (e.g. a link length `r2`).
    pub fn is_parameter_only(&self, vars: &HalfAngle) -> bool {
        match self {
            FactorPoly::Poly(p) => p.variables().iter().all(|&v| !vars.is_angle(v)),
            FactorPoly::AtPi(_) => false,
        }
    }

    fn form(&self, n: usize) -> Form {
        match self {
            FactorPoly::Poly(p) => Form::of(p.clone(), n),
            FactorPoly::AtPi(v) => {
                let mut degrees = vec![0; n];
                degrees[*v as usize] = 1;
                Form { poly: Poly::one(), degrees }
            }
        }
    }

    /// The angle variables it depends on.
    pub fn angle_vars(&self, vars: &HalfAngle) -> Vec<u32> {
        match self {
            FactorPoly::Poly(p) => {
                p.variables().into_iter().filter(|&v| vars.is_angle(v)).collect()
            }
            FactorPoly::AtPi(v) => vec![*v],
        }
    }

    fn sort_key(&self) -> (Vec<u32>, i64, u8) {
        match self {
            FactorPoly::Poly(p) => (p.variables(), p.total_degree(), 0),
            FactorPoly::AtPi(v) => (vec![*v], 1, 1),
        }
    }
}

/// A factor with its printed forms.
#[derive(Clone, Debug)]
pub struct FactorInfo {
    /// The factor.
    pub factor: FactorPoly,
    /// Readable trigonometric form (Unicode), e.g. `1 + 2 cos q2`.
    pub trig: String,
    /// The same in plain ASCII (parseable).
    pub trig_plain: String,
    /// The half-angle polynomial (Unicode), e.g. `t2² − 3`, or `1/t2` for `cos(q2/2)`.
    pub halfangle: String,
    /// The same in plain ASCII.
    pub halfangle_plain: String,
    /// Whether irreducibility over Q is proven.
    pub proven_irreducible: bool,
    /// The exact ratio of the trigonometric form to the homogeneous form of the factor.
    pub scale: Rational,
}

/// Kinematic (shared with det JJᵀ) or algorithmic.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Kind {
    /// Divides det JJᵀ: J loses rank there.
    Kinematic,
    /// Does not divide det JJᵀ: J has full rank, but the extended Jacobian fails.
    Algorithmic,
}

impl Kind {
    /// `kinematic` or `algorithmic`.
    pub fn name(self) -> &'static str {
        match self {
            Kind::Kinematic => "kinematic",
            Kind::Algorithmic => "algorithmic",
        }
    }
}

/// One irreducible factor of the common denominator of (5.4).
#[derive(Clone, Debug)]
pub struct DenominatorFactor {
    /// The factor and its forms.
    pub info: FactorInfo,
    /// Its multiplicity in the common denominator (the order of the pole).
    pub multiplicity: u32,
    /// Its multiplicity in det JJᵀ·(∂G/∂q·n_J) before cancellation.
    pub raw_multiplicity: u32,
    /// Kinematic or algorithmic.
    pub kind: Kind,
    /// Real zeros: points for a one-angle factor, or a description.
    pub real: RealZeros,
}

/// What is known about the real zeros of a factor.
#[derive(Clone, Debug)]
pub enum RealZeros {
    /// A factor in one angle: its roots in (−π, π], increasing.
    Points {
        /// The angle's name.
        joint: String,
        /// The roots.
        q: Vec<f64>,
    },
    /// A factor in several angles: a real point on it, if sampling found one.
    Curve {
        /// The angles' names.
        joints: Vec<String>,
        /// A real point (angles in the order of `joints`), if found.
        witness: Option<Vec<f64>>,
    },
    /// The factor involves parameters: its zeros depend on them.
    Parametric,
}

/// A real root of a denominator factor.
#[derive(Clone, Debug)]
pub struct Root {
    /// Index into [`Analysis::denominator`].
    pub factor: usize,
    /// The angle's name.
    pub joint: String,
    /// The root in radians, in (−π, π].
    pub q: f64,
}

/// One branch of G = 0: an irreducible factor of G.
#[derive(Clone, Debug)]
pub struct Branch {
    /// The name: the angle relation (`q2 − q3` vanishes on it) or `P (degree d)`.
    pub name: String,
    /// The factor and its forms.
    pub info: FactorInfo,
    /// Its multiplicity in G.
    pub multiplicity: u32,
    /// The total degree of its half-angle polynomial.
    pub degree: u32,
}

/// A point on the chosen branch where it meets another branch (or itself).
#[derive(Clone, Debug)]
pub struct Crossing {
    /// The angles of G at the point, by name.
    pub q: Vec<(String, f64)>,
    /// The names of the branches that meet there.
    pub branches: Vec<String>,
    /// Whether the point comes from exact roots (on a relation) or from a numeric search
    /// (over the whole torus, Newton-refined).
    pub exact: bool,
}

/// The relation an analysis was restricted to.
#[derive(Clone, Debug)]
pub struct OnRelation {
    /// As given.
    pub text: String,
    /// The eliminated joint.
    pub target: SymbolId,
    /// Its value in the other joints.
    pub value: ExprId,
    /// The linear form, when the value is an integer combination of angles plus a multiple of π.
    pub linear: Option<Relation>,
    /// Whether G vanishes identically on the relation.
    pub on_g_zero: bool,
    /// The branches of G that contain the relation.
    pub branches: Vec<String>,
    /// Branches that vanish to higher order on it (J_e singular along the whole branch).
    pub multiple: Vec<String>,
}

/// The paper's claim for Example 5.1 and the verdict.
#[derive(Clone, Debug)]
pub struct Comparison {
    /// The claimed denominator.
    pub claim: String,
    /// Its factors with multiplicities.
    pub claimed: Vec<(FactorInfo, u32)>,
    /// The claimed expression as a product of factors (text).
    pub claimed_product: String,
    /// The computed common denominator as a product (text).
    pub computed_product: String,
    /// Whether the real zero sets agree.
    pub same_zero_set: bool,
    /// Whether every factor has the same multiplicity.
    pub same_multiplicities: bool,
    /// Whether the claimed expression is the denominator in lowest terms (up to a constant).
    pub claim_in_lowest_terms: bool,
    /// Per factor: (trig form, claimed multiplicity, computed multiplicity), where they differ.
    pub differences: Vec<(String, u32, u32)>,
    /// The extra factor of the claim (claimed / computed) when the claim is a multiple.
    pub extra: Option<String>,
    /// One-paragraph verdict.
    pub verdict: String,
}

/// One entry of (5.4) in lowest terms.
#[derive(Clone, Debug)]
pub struct Entry {
    /// The entry.
    pub value: HalfAngleFn,
    /// Numerator in trigonometric form (Unicode), or a size note when too long.
    pub numerator: String,
    /// Numerator in plain ASCII (empty when too long).
    pub numerator_plain: String,
    /// Denominator as a product of the factors (Unicode).
    pub denominator: String,
    /// The same in plain ASCII.
    pub denominator_plain: String,
}

/// The result of [`analyse`].
#[derive(Clone, Debug)]
pub struct Analysis {
    /// Robot name, as given by the caller (for the report header).
    pub robot: String,
    /// The objective as written.
    pub objective: String,
    /// n and m.
    pub dims: (usize, usize),
    /// The task.
    pub task: Task,
    /// The half-angle variables.
    pub vars: HalfAngle,
    /// The relation, if any.
    pub relation: Option<OnRelation>,
    /// The entries of (5.4) in lowest terms.
    pub entries: Vec<Entry>,
    /// The common denominator's irreducible factors (multiplicity ≥ 1).
    pub denominator: Vec<DenominatorFactor>,
    /// Factors of det JJᵀ·(∂G/∂q·n_J) that cancel completely.
    pub cancelled: Vec<DenominatorFactor>,
    /// The real roots of the denominator factors.
    pub roots: Vec<Root>,
    /// The branches of G = 0.
    pub g_factors: Vec<Branch>,
    /// The constant factor of G's numerator.
    pub g_unit: Rational,
    /// Crossings of branches on the chosen branch.
    pub crossings: Vec<Crossing>,
    /// Notes (things that could not be decided, or were skipped).
    pub notes: Vec<String>,
    /// The Example 5.1 comparison, in that setting.
    pub example_5_1: Option<Comparison>,
}

/// Parses `lhs = rhs` with one side a joint that does not occur on the other.
pub fn parse_relation(
    graph: &mut Graph,
    model: &TaskModel,
    text: &str,
) -> Result<(SymbolId, ExprId), PolesError> {
    let err = |message: String| PolesError::Relation { text: text.to_owned(), message };
    let parts: Vec<&str> = text.split('=').collect();
    if parts.len() != 2 {
        return Err(err(format!(
            "expected one '=' as in 'q3 = q2', found {}",
            parts.len().saturating_sub(1)
        )));
    }
    let dof = model.dof();
    let joint_names: Vec<String> =
        model.joints.iter().map(|&s| graph.symbol_name(s).to_owned()).collect();
    let mut sides = Vec::with_capacity(2);
    let mut offset = 0usize;
    for part in &parts {
        let mut resolve = |_: &mut Graph, name: &str| {
            if joint_names.iter().any(|n| n == name) {
                Resolution::Symbol
            } else if let Some(k) = name.strip_prefix('q').and_then(|r| r.parse::<usize>().ok()) {
                Resolution::Reject(format!(
                    "joint q{k} does not exist: the robot has {dof} joints (q1…q{dof})"
                ))
            } else {
                Resolution::Reject(format!(
                    "unknown name '{name}': a relation may use the joints q1…q{dof} and pi"
                ))
            }
        };
        match parse::parse_with(graph, part, &mut resolve) {
            Ok(e) => sides.push(e),
            Err(e) => return Err(err(render_at(&e, text, part, offset))),
        }
        offset += part.len() + 1;
    }
    let (lhs, rhs) = (sides[0], sides[1]);
    let joint_of = |g: &Graph, e: ExprId| g.as_sym(e).filter(|s| model.joints.contains(s));
    let occurs = |g: &Graph, e: ExprId, s: SymbolId| g.free_symbols(&[e]).contains(&s);
    if let Some(s) = joint_of(graph, lhs) {
        if !occurs(graph, rhs, s) {
            return Ok((s, rhs));
        }
    }
    if let Some(s) = joint_of(graph, rhs) {
        if !occurs(graph, lhs, s) {
            return Ok((s, lhs));
        }
    }
    Err(err("expected the form 'qi = expression in the other joints'".to_owned()))
}

/// A parse error of one side of the relation, with the column in the whole text and a caret.
fn render_at(e: &ParseError, text: &str, part: &str, offset: usize) -> String {
    let start = offset + e.span.start.min(part.len());
    let column = text.get(..start).map_or(0, |s| s.chars().count()) + 1;
    let width = part
        .get(e.span.start.min(part.len())..e.span.end.min(part.len()))
        .map_or(1, |s| s.chars().count().max(1));
    format!(
        "{} at column {column}\n  {text}\n  {}{}",
        e.kind,
        " ".repeat(column - 1),
        "^".repeat(width)
    )
}

/// Symbols that occur inside `sin`/`cos` arguments below `roots`.
fn trig_symbols(graph: &Graph, roots: &[ExprId]) -> Vec<SymbolId> {
    let mut out = Vec::new();
    for id in graph.reachable(roots) {
        if let Node::Func(crate::expr::Func::Sin | crate::expr::Func::Cos, arg) = graph.node(id) {
            out.extend(graph.free_symbols(&[*arg]));
        }
    }
    out.sort_unstable();
    out.dedup();
    out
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
    let model = &d.model;
    let (n, m) = (model.dof(), model.task_dim());
    let jac = model.jacobian.clone();
    let dg = d.extension.constraint_grad[0].clone();
    let g = d.extension.constraint[0];
    let det_jjt = d.det_jjt;

    // Substitutions: parameter values, then the relation.
    let mut subst: Vec<(SymbolId, ExprId)> = Vec::new();
    for (name, value) in &options.params {
        if let Some(s) = graph.find_symbol(name) {
            let c = graph.constant(value.clone());
            subst.push((s, c));
        }
    }
    let relation = match &options.relation {
        Some(text) => {
            let (target, value) = parse_relation(graph, model, text)?;
            let value = if subst.is_empty() { value } else { graph.substitute(value, &subst) };
            Some((text.clone(), target, value))
        }
        None => None,
    };
    let mut all_roots: Vec<ExprId> = jac.iter().flatten().copied().collect();
    all_roots.extend(&dg);
    all_roots.extend(n_j);
    all_roots.push(g);
    all_roots.push(det_jjt);
    let trig = trig_symbols(graph, &all_roots);
    let angles: Vec<SymbolId> = model.joints.iter().copied().filter(|s| trig.contains(s)).collect();
    let apply = |graph: &mut Graph, e: ExprId, with_relation: bool| {
        let mut e = if subst.is_empty() { e } else { graph.substitute(e, &subst) };
        if with_relation {
            if let Some((_, target, value)) = &relation {
                e = graph.substitute(e, &[(*target, *value)]);
            }
        }
        e
    };
    let jac_r: Vec<Vec<ExprId>> =
        jac.iter().map(|row| row.iter().map(|&e| apply(graph, e, true)).collect()).collect();
    let dg_r: Vec<ExprId> = dg.iter().map(|&e| apply(graph, e, true)).collect();
    let nj_r: Vec<ExprId> = n_j.iter().map(|&e| apply(graph, e, true)).collect();
    let det_r = apply(graph, det_jjt, true);
    let g_full = apply(graph, g, false);
    let g_r = apply(graph, g, true);

    // Example 5.1's claim: (sin q2 + sin 2q2)·|n_J|² restricted to q3 = q2 (|n_J|² = det JJᵀ).
    let claim_expr = match &relation {
        Some((_, target, value)) if is_example_5_1(graph, d, &model.joints, *target, *value) => {
            let q2 = graph.sym(model.joints[1]);
            let two_q2 = graph.scale_by(Rational::int(2), q2);
            let (s1, s2) = (graph.sin(q2), graph.sin(two_q2));
            let sum = graph.add(&[s1, s2]);
            Some(graph.mul(&[sum, det_r]))
        }
        _ => None,
    };
    let mut conv = Converter::new(graph, &angles, options.term_limit);
    let stage = |e: RationalError| {
        PolesError::from(e).at("the half-angle form of J, ∂G/∂q, n_J, G or det JJᵀ")
    };
    let jv: Vec<Vec<HalfAngleFn>> = jac_r
        .iter()
        .map(|row| row.iter().map(|&e| conv.convert(e)).collect::<Result<Vec<_>, _>>())
        .collect::<Result<_, _>>()
        .map_err(stage)?;
    let dgv: Vec<HalfAngleFn> =
        dg_r.iter().map(|&e| conv.convert(e)).collect::<Result<_, _>>().map_err(stage)?;
    let njv: Vec<HalfAngleFn> =
        nj_r.iter().map(|&e| conv.convert(e)).collect::<Result<_, _>>().map_err(stage)?;
    let detv = conv.convert(det_r).map_err(stage)?;
    let gv_full = conv.convert(g_full).map_err(stage)?;
    let gv_r = conv.convert(g_r).map_err(stage)?;
    let claim_value = match claim_expr {
        Some(e) => Some(conv.convert(e).map_err(stage)?),
        None => None,
    };
    let vars = conv.vars.clone();
    let na = vars.n_angles();
    let limit = options.term_limit;
    let check = |v: &HalfAngleFn| -> Result<(), PolesError> {
        let size = v.num.len() + v.den.len();
        if size > limit {
            return Err(RationalError::TooLarge { terms: size, limit }.into());
        }
        Ok(())
    };

    // (5.4): N = ∂G/∂q · Jᵀ · adj(JJᵀ), D = det(JJᵀ) · (∂G/∂q · n_J).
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
    let det_low = detv.lowest_terms();
    let dgnj_low = dgnj.lowest_terms();
    let mut notes = Vec::new();

    // Factor the denominator pieces.
    let mut table = FactorTable::default();
    let det_f = factor(&det_low.num);
    let dgnj_f = factor(&dgnj_low.num);
    for f in det_f.factors.iter().chain(&dgnj_f.factors) {
        table.insert(FactorPoly::Poly(f.poly.clone()), f.proven_irreducible);
    }
    let mut num_den_factors = Vec::new();
    for nb in &numerators {
        let fz = factor(&nb.den);
        for f in &fz.factors {
            table.insert(FactorPoly::Poly(f.poly.clone()), f.proven_irreducible);
        }
        num_den_factors.push(fz);
    }
    for i in 0..na as u32 {
        table.insert(FactorPoly::AtPi(i), true);
    }
    let mult_in = |fz: &poly::Factorization, p: &FactorPoly| -> u32 {
        match p {
            FactorPoly::Poly(q) => {
                fz.factors.iter().filter(|f| &f.poly == q).map(|f| f.multiplicity).sum()
            }
            FactorPoly::AtPi(_) => 0,
        }
    };
    // Per factor: multiplicity in D (raw) and in the common denominator.
    let mut common: Vec<u32> = vec![0; table.items.len()];
    let raw: Vec<u32> = table
        .items
        .iter()
        .map(|(p, _)| match p {
            FactorPoly::Poly(_) => mult_in(&det_f, p) + mult_in(&dgnj_f, p),
            FactorPoly::AtPi(v) => {
                (-(det_low.order_at_pi(*v) + dgnj_low.order_at_pi(*v))).max(0) as u32
            }
        })
        .collect();
    let mut reduced_entries: Vec<ReducedEntry> = Vec::new();
    for (b, nb) in numerators.iter().enumerate() {
        let circle: Vec<i32> =
            (0..na).map(|i| nb.circle[i] - det_low.circle[i] - dgnj_low.circle[i]).collect();
        if nb.is_zero() {
            reduced_entries.push((Poly::zero(), Vec::new(), circle));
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
        for (idx, (p, _)) in table.items.iter().enumerate() {
            let (mult_den, mult_num) = match p {
                FactorPoly::Poly(q) => {
                    let md =
                        mult_in(&det_f, p) + mult_in(&dgnj_f, p) + mult_in(&num_den_factors[b], p);
                    let (k, rest) = numer.multiplicity_of(q, md);
                    numer = rest;
                    (md, k)
                }
                FactorPoly::AtPi(v) => {
                    // Pole orders at π add: order(N/D) = order(N) − order(det) − order(dgnj).
                    let ord =
                        nb.order_at_pi(*v) - det_low.order_at_pi(*v) - dgnj_low.order_at_pi(*v);
                    let net = ord.max(0) as u32;
                    common[idx] = common[idx].max(net);
                    if net > 0 {
                        den_exps.push((idx, net));
                    }
                    continue;
                }
            };
            let net = mult_den - mult_num;
            common[idx] = common[idx].max(net);
            if net > 0 {
                den_exps.push((idx, net));
            }
        }
        reduced_entries.push((numer, den_exps, circle));
    }

    // Denominator factors, cancelled factors.
    let mut denominator = Vec::new();
    let mut cancelled = Vec::new();
    let mut index_of: Vec<Option<usize>> = vec![None; table.items.len()];
    for (idx, (p, proven)) in table.items.iter().enumerate() {
        if common[idx] == 0 && raw[idx] == 0 {
            continue;
        }
        let kind = match p {
            FactorPoly::Poly(_) if mult_in(&det_f, p) > 0 => Kind::Kinematic,
            FactorPoly::AtPi(v) if det_low.order_at_pi(*v) < 0 => Kind::Kinematic,
            _ => Kind::Algorithmic,
        };
        let info = factor_info(graph, &vars, p, *proven);
        let real = real_zeros(graph, &vars, p);
        let df = DenominatorFactor {
            info,
            multiplicity: common[idx],
            raw_multiplicity: raw[idx],
            kind,
            real,
        };
        if common[idx] > 0 {
            index_of[idx] = Some(denominator.len());
            denominator.push(df);
        } else {
            cancelled.push(df);
        }
    }
    let order = |list: &mut Vec<DenominatorFactor>, index_of: &mut Vec<Option<usize>>| {
        let mut perm: Vec<usize> = (0..list.len()).collect();
        perm.sort_by(|&a, &b| cmp_factor(&list[a].info.factor, &list[b].info.factor));
        let sorted: Vec<DenominatorFactor> = perm.iter().map(|&i| list[i].clone()).collect();
        for slot in index_of.iter_mut() {
            if let Some(old) = *slot {
                *slot = perm.iter().position(|&p| p == old);
            }
        }
        *list = sorted;
    };
    order(&mut denominator, &mut index_of);
    order(&mut cancelled, &mut Vec::new());
    let mut roots = Vec::new();
    for (i, f) in denominator.iter().enumerate() {
        if let RealZeros::Points { joint, q } = &f.real {
            roots.extend(q.iter().map(|&q| Root { factor: i, joint: joint.clone(), q }));
        }
    }

    // Entries in lowest terms, printed.
    let mut entries = Vec::new();
    for (numer, den_exps, circle) in reduced_entries {
        let den_poly =
            den_exps.iter().fold(Poly::one(), |acc, &(idx, k)| match &table.items[idx].0 {
                FactorPoly::Poly(p) => acc.mul(&p.pow(k)),
                FactorPoly::AtPi(_) => acc,
            });
        let value =
            HalfAngleFn { num: numer.clone(), den: den_poly.clone(), circle: circle.clone() };
        let den_list: Vec<(FactorInfo, u32)> = den_exps
            .iter()
            .filter_map(|&(idx, k)| index_of[idx].map(|j| (denominator[j].info.clone(), k)))
            .collect();
        let (denominator_text, den_scale, denominator_plain) = if numer.is_zero() {
            ("1".to_owned(), Rational::ONE, "1".to_owned())
        } else {
            product_text_scaled(&den_list, &vars)
        };
        let (num_text, num_plain) = entry_numerator(graph, &vars, &value, &den_scale);
        entries.push(Entry {
            value,
            numerator: num_text,
            numerator_plain: num_plain,
            denominator: denominator_text,
            denominator_plain,
        });
    }

    // G: its branches.
    let g_low = gv_full.lowest_terms();
    let gfz = numerator_factors(graph, &vars, &g_low);
    let mut g_factors = Vec::new();
    let mut nonlinear = Vec::new();
    for (info, multiplicity) in gfz.factors {
        let (name, degree) = match &info.factor {
            FactorPoly::Poly(p) => (branch_name(graph, &vars, p), p.total_degree().max(0) as u32),
            FactorPoly::AtPi(i) => {
                (Some(format!("{} − π", graph.symbol_name(vars.angles[*i as usize]))), 1)
            }
        };
        if name.is_none() {
            nonlinear.push(g_factors.len());
        }
        g_factors.push(Branch { name: name.unwrap_or_default(), info, multiplicity, degree });
    }
    for (k, &i) in nonlinear.iter().enumerate() {
        let deg = g_factors[i].degree;
        g_factors[i].name = if nonlinear.len() == 1 {
            format!("P (degree {deg})")
        } else {
            format!("P{} (degree {deg})", k + 1)
        };
    }
    if !g_low.den.as_constant().is_some_and(|c| c.is_one()) {
        notes.push("G has a denominator; its poles are not branches of G = 0".to_owned());
    }

    // The relation: which branch, crossings.
    let mut crossings = Vec::new();
    let on = match relation {
        Some((text, target, value)) => {
            let target_var = vars.angle_var(target);
            let linear = target_var.and_then(|t| Relation::from_expr(graph, &vars, t, value));
            let on_g_zero = gv_r.is_zero();
            let mut on_branches = Vec::new();
            let mut multiple = Vec::new();
            match &linear {
                Some(rel) => {
                    let mut others: Vec<(String, Form)> = Vec::new();
                    for b in &g_factors {
                        let form = b.info.factor.form(na);
                        match rel.restrict(&form) {
                            Some(f) if f.poly.is_zero() => {
                                on_branches.push((b.name.clone(), form));
                                if b.multiplicity > 1 {
                                    multiple.push(b.name.clone());
                                }
                            }
                            Some(f) => others.push((b.name.clone(), f)),
                            None => notes.push(format!(
                                "crossings: the relation shifts half angles by a non-integer multiple of π/2; skipped ({})",
                                b.name
                            )),
                        }
                    }
                    if on_g_zero && !on_branches.is_empty() {
                        crossings = branch_crossings(graph, &vars, rel, &on_branches, &others, &mut notes);
                    }
                }
                None => notes.push(
                    "the relation is not an integer combination of angles; crossings were not computed"
                        .to_owned(),
                ),
            }
            if !on_g_zero {
                notes.push(format!(
                    "G does not vanish identically on {text}: the relation is not a branch of G = 0"
                ));
            }
            Some(OnRelation {
                text,
                target,
                value,
                linear,
                on_g_zero,
                branches: on_branches.into_iter().map(|(n, _)| n).collect(),
                multiple,
            })
        }
        None => {
            let forms: Vec<(String, Form)> =
                g_factors.iter().map(|b| (b.name.clone(), b.info.factor.form(na))).collect();
            match torus_crossings(graph, &vars, &forms) {
                Some(found) => crossings = found,
                None => notes.push(
                    "crossings of branches are searched for when G depends on exactly two angles and no parameters"
                        .to_owned(),
                ),
            }
            None
        }
    };

    let example_5_1 = match claim_value {
        Some(cv) => {
            let mut c = compare(graph, &vars, &cv, &denominator, &table, &common);
            if on.as_ref().is_some_and(|r| !r.on_g_zero) {
                c.verdict = format!(
                    "{}; note that the example's premise fails here: q3 = q2 is not a branch of G = 0 for these link lengths (it is exactly when r1 = r3)",
                    c.verdict
                );
            }
            Some(c)
        }
        None => None,
    };
    for f in denominator.iter().chain(&cancelled) {
        if !f.info.proven_irreducible {
            notes.push(format!("the factor {} is not proven irreducible", f.info.halfangle));
        }
    }
    Ok(Analysis {
        robot: robot.to_owned(),
        objective: d.objective.source().to_owned(),
        dims: (n, m),
        task: model.task,
        vars,
        relation: on,
        entries,
        denominator,
        cancelled,
        roots,
        g_factors,
        g_unit: gfz.unit,
        crossings,
        notes,
        example_5_1,
    })
}

/// An entry of (5.4) in lowest terms before printing: the numerator, the denominator as
/// (index into the factor table, exponent) pairs, and the exponents of `1 + tᵢ²`.
type ReducedEntry = (Poly, Vec<(usize, u32)>, Vec<i32>);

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

/// The irreducible factors of a trigonometric expression, found by the pole machinery: the
/// half-angle form in lowest terms, its numerator factored over Q, and the zeros at qᵢ = π.
#[derive(Clone, Debug)]
pub struct TrigFactors {
    /// The half-angle variables (angles, then the parameters met).
    pub vars: HalfAngle,
    /// The constant factor of the numerator.
    pub unit: Rational,
    /// The irreducible factors with their multiplicities.
    pub factors: Vec<(FactorInfo, u32)>,
    /// Whether the expression has a non-constant denominator (whose zeros are poles, not zeros).
    pub has_denominator: bool,
}

/// Factors `e`, a polynomial in sines and cosines of `angles` (other symbols are parameters),
/// into irreducible trigonometric factors: the zero set of `e` is the union of the factors'.
///
/// # Example
/// ```
/// use kinsym::{expr::Graph, parse::parse, poles::factor_trig};
/// let mut g = Graph::new();
/// let e = parse(&mut g, "sin(q2) + sin(2*q2)").unwrap();
/// let q2 = g.find_symbol("q2").unwrap();
/// let f = factor_trig(&mut g, e, &[q2], 60_000).unwrap();
/// // sin q2 · (1 + 2 cos q2), and sin q2 = 2 sin(q2/2) cos(q2/2) over the half-angle tangent.
/// let shown: Vec<&str> = f.factors.iter().map(|(i, _)| i.trig.as_str()).collect();
/// assert_eq!(shown, ["sin(q2/2)", "1 + 2 cos q2", "cos(q2/2)"]);
/// ```
pub fn factor_trig(
    graph: &mut Graph,
    e: ExprId,
    angles: &[SymbolId],
    term_limit: usize,
) -> Result<TrigFactors, PolesError> {
    let mut conv = Converter::new(graph, angles, term_limit);
    let value = conv.convert(e).map_err(|err| PolesError::from(err).at("the half-angle form"))?;
    let vars = conv.vars.clone();
    let low = value.lowest_terms();
    let mut out = numerator_factors(graph, &vars, &low);
    out.has_denominator = !low.den.as_constant().is_some_and(|c| c.is_one());
    Ok(out)
}

/// The factors of the numerator of a half-angle function in lowest terms: the factors of its
/// polynomial numerator, then `cos(qᵢ/2)` for each angle where it vanishes at qᵢ = π.
fn numerator_factors(graph: &mut Graph, vars: &HalfAngle, low: &HalfAngleFn) -> TrigFactors {
    let fz = factor(&low.num);
    let mut factors = Vec::new();
    for f in &fz.factors {
        let p = FactorPoly::Poly(f.poly.clone());
        factors.push((factor_info(graph, vars, &p, f.proven_irreducible), f.multiplicity));
    }
    for i in 0..vars.n_angles() as u32 {
        let zero_order = -low.order_at_pi(i);
        if zero_order > 0 {
            let p = FactorPoly::AtPi(i);
            factors.push((factor_info(graph, vars, &p, true), zero_order as u32));
        }
    }
    TrigFactors { vars: vars.clone(), unit: fz.unit, factors, has_denominator: false }
}

fn factor_info(graph: &mut Graph, vars: &HalfAngle, p: &FactorPoly, proven: bool) -> FactorInfo {
    let na = vars.n_angles();
    let form = p.form(na);
    let (trig_e, scale) = form.trig_expr_scaled(graph, vars);
    let (halfangle, halfangle_plain) = match p {
        FactorPoly::Poly(q) => (poly_text(graph, vars, q, true), poly_text(graph, vars, q, false)),
        FactorPoly::AtPi(v) => {
            let name = vars.var_name(graph, *v);
            (format!("1/{name}"), format!("1/{name}"))
        }
    };
    FactorInfo {
        factor: p.clone(),
        trig: print::unicode(graph, trig_e),
        trig_plain: print::plain(graph, trig_e),
        halfangle,
        halfangle_plain,
        proven_irreducible: proven,
        scale,
    }
}

/// A polynomial in the half-angle variables, terms by decreasing lex order: `3 t2⁴ − 10 t2² + 19`
/// (Unicode) or `3*t2^4 - 10*t2^2 + 19` (plain).
pub fn poly_text(graph: &Graph, vars: &HalfAngle, p: &Poly, unicode: bool) -> String {
    if p.is_zero() {
        return "0".to_owned();
    }
    let mut out = String::new();
    for (k, (m, c)) in p.terms().iter().enumerate() {
        let negative = c.is_negative();
        let a = c.abs();
        if k == 0 {
            if negative {
                out.push_str(if unicode { "−" } else { "-" });
            }
        } else {
            out.push_str(match (negative, unicode) {
                (true, true) => " − ",
                (true, false) => " - ",
                (false, _) => " + ",
            });
        }
        let mut factors: Vec<String> = Vec::new();
        for &(v, e) in m.pairs() {
            let name = vars.var_name(graph, v);
            factors.push(match (e, unicode) {
                (1, _) => name,
                (e, true) => format!("{name}{}", superscript(e as u32)),
                (e, false) => format!("{name}^{e}"),
            });
        }
        let coef = if a.is_one() && !factors.is_empty() { String::new() } else { a.to_string() };
        let sep = if unicode { " " } else { "*" };
        let mut term = coef;
        for f in factors {
            if !term.is_empty() {
                term.push_str(sep);
            }
            term.push_str(&f);
        }
        out.push_str(&term);
    }
    out
}

/// The angle of a half-angle tangent in (−π, π].
fn angle_of(t: f64) -> f64 {
    2.0 * t.atan()
}

/// Real roots in (−π, π] of a form in one angle variable (including q = π from the degree drop).
fn form_roots(form: &Form, var: u32) -> Vec<f64> {
    let mut out = Vec::new();
    if let Some((_, u)) = UPoly::from_poly(&form.poly, var) {
        out.extend(poly::real_roots(&u, 1e-15).iter().map(|r| angle_of(r.to_f64())));
    }
    if form.order_at_pi(var) > 0 {
        out.push(std::f64::consts::PI);
    }
    out.sort_by(f64::total_cmp);
    out
}

fn real_zeros(graph: &Graph, vars: &HalfAngle, p: &FactorPoly) -> RealZeros {
    let na = vars.n_angles();
    let name = |v: u32| graph.symbol_name(vars.angles[v as usize]).to_owned();
    match p {
        FactorPoly::AtPi(v) => RealZeros::Points { joint: name(*v), q: vec![std::f64::consts::PI] },
        FactorPoly::Poly(q) => {
            let all = q.variables();
            if all.iter().any(|&v| !vars.is_angle(v)) {
                return RealZeros::Parametric;
            }
            if all.len() == 1 {
                return RealZeros::Points {
                    joint: name(all[0]),
                    q: form_roots(&Form::of(q.clone(), na), all[0]),
                };
            }
            // Sample the other angles at tangents −3, −1, 0, 1, 3 and ∞ (q = π, where the
            // homogeneous form keeps only its top coefficient), and find the roots of the last
            // angle exactly, q = π included.
            let last = all[all.len() - 1];
            let samples: [Option<i64>; 6] = [Some(-3), Some(-1), Some(0), Some(1), Some(3), None];
            let form = Form::of(q.clone(), na);
            let mut witness = None;
            'search: for combo in 0..samples.len().pow(all.len() as u32 - 1) {
                let mut rest = form.clone();
                let mut point = vec![0.0; all.len()];
                let mut c = combo;
                for (k, &v) in all[..all.len() - 1].iter().enumerate() {
                    let t = samples[c % samples.len()];
                    c /= samples.len();
                    rest.poly = match t {
                        Some(t) => rest.poly.eval_var(v, &Rational::int(t)),
                        None => {
                            let coeffs = rest.poly.coefficients_in(v);
                            let e = rest.degrees[v as usize] as usize;
                            coeffs.get(e).cloned().unwrap_or_default()
                        }
                    };
                    rest.degrees[v as usize] = 0;
                    point[k] = t.map_or(std::f64::consts::PI, |t| angle_of(t as f64));
                }
                if rest.poly.is_zero() {
                    continue;
                }
                if let Some(&r) = form_roots(&rest, last).first() {
                    point[all.len() - 1] = r;
                    witness = Some(point);
                    break 'search;
                }
            }
            RealZeros::Curve { joints: all.iter().map(|&v| name(v)).collect(), witness }
        }
    }
}

/// `qa ± qb ± …` with an offset, when the factor is `Re(e^{iθ}·Π(1 + i sᵢ tᵢ))` for
/// θ ∈ {0, ±π/4, π/2}: the branch `Σ sᵢ qᵢ = c`.
fn branch_name(graph: &Graph, vars: &HalfAngle, p: &Poly) -> Option<String> {
    let vs = p.variables();
    if vs.is_empty() || vs.iter().any(|&v| !vars.is_angle(v) || p.degree_in(v) != 1) {
        return None;
    }
    let target = p.primitive();
    for signs in 0..(1u32 << (vs.len() - 1)) {
        let s: Vec<i64> = (0..vs.len())
            .map(|k| if k > 0 && signs & (1 << (k - 1)) != 0 { -1 } else { 1 })
            .collect();
        let (mut re, mut im) = (Poly::one(), Poly::zero());
        for (&v, &sk) in vs.iter().zip(&s) {
            let st = Poly::var(v).scale(&Rational::int(sk));
            let re2 = re.sub(&st.mul(&im));
            let im2 = im.add(&st.mul(&re));
            (re, im) = (re2, im2);
        }
        let mut phi = String::new();
        for (k, (&v, &sk)) in vs.iter().zip(&s).enumerate() {
            let nm = graph.symbol_name(vars.angles[v as usize]);
            if k == 0 {
                phi.push_str(nm);
            } else {
                phi.push_str(if sk > 0 { " + " } else { " − " });
                phi.push_str(nm);
            }
        }
        for (cand, offset) in [
            (im.clone(), ""),
            (re.clone(), " − π"),
            (re.sub(&im), " − π/2"),
            (re.add(&im), " + π/2"),
        ] {
            if cand.primitive() == target {
                return Some(format!("{phi}{offset}"));
            }
        }
    }
    None
}

/// The crossings on the chosen branch: roots of the other branches restricted to the relation,
/// and singular points of the chosen branch itself.
fn branch_crossings(
    graph: &Graph,
    vars: &HalfAngle,
    rel: &Relation,
    on: &[(String, Form)],
    others: &[(String, Form)],
    notes: &mut Vec<String>,
) -> Vec<Crossing> {
    let mut points: Vec<(f64, Vec<String>)> = Vec::new();
    let on_names: Vec<String> = on.iter().map(|(n, _)| n.clone()).collect();
    let mut add =
        |q: f64, names: Vec<String>| match points.iter_mut().find(|(p, _)| (p - q).abs() < 1e-9) {
            Some((_, list)) => {
                for n in names {
                    if !list.contains(&n) {
                        list.push(n);
                    }
                }
            }
            None => points.push((q, names)),
        };
    let mut free_var = None;
    for (name, f) in others {
        let vs: Vec<u32> = f.poly.variables();
        let active: Vec<u32> =
            (0..vars.n_angles() as u32).filter(|&v| f.degrees[v as usize] > 0).collect();
        if vs.iter().any(|&v| !vars.is_angle(v)) || active.len() > 1 {
            notes.push(format!("the branch {name} meets the relation along a curve or with parameters; its crossing points were not isolated"));
            continue;
        }
        let Some(&v) = active.first() else { continue };
        free_var = Some(v);
        for q in form_roots(f, v) {
            let mut names = on_names.clone();
            names.push(name.clone());
            add(q, names);
        }
    }
    // Singular points of the chosen branch on the relation: all partials vanish.
    for (name, form) in on {
        let mut partials: Vec<Form> = Vec::new();
        for v in 0..vars.n_angles() as u32 {
            if form.degrees[v as usize] == 0 {
                continue;
            }
            for d in [form.d_sin(v), form.d_cos(v)] {
                if let Some(r) = rel.restrict(&d) {
                    partials.push(r);
                }
            }
        }
        let nonzero: Vec<&Form> = partials.iter().filter(|f| !f.poly.is_zero()).collect();
        let Some(first) = nonzero.first() else { continue };
        let active: Vec<u32> =
            (0..vars.n_angles() as u32).filter(|&v| first.degrees[v as usize] > 0).collect();
        if active.len() != 1 {
            continue;
        }
        let v = active[0];
        free_var = free_var.or(Some(v));
        let g = nonzero.iter().fold(Poly::zero(), |acc, f| poly::gcd(&acc, &f.poly));
        let at_pi = nonzero.iter().all(|f| f.order_at_pi(v) > 0);
        let mut qs = Vec::new();
        if g.as_constant().is_none() {
            qs.extend(form_roots(&Form { poly: g, degrees: vec![0; vars.n_angles()] }, v));
            qs.retain(|q| *q < std::f64::consts::PI);
        }
        if at_pi {
            qs.push(std::f64::consts::PI);
        }
        for q in qs {
            add(q, vec![name.clone(), format!("{name} (singular point)")]);
        }
    }
    let Some(free) = free_var else { return Vec::new() };
    points.sort_by(|a, b| a.0.total_cmp(&b.0));
    // Angles of G at each point: the free angle, the target from the relation.
    points
        .into_iter()
        .map(|(q, branches)| {
            let mut qv = vec![0.0; vars.n_angles()];
            qv[free as usize] = q;
            rel.complete(&mut qv);
            let wrap = |x: f64| crate::angle::wrap_past_seam(x, 1e-12);
            let mut idx = vec![(free, q), (rel.target, wrap(qv[rel.target as usize]))];
            idx.sort_by_key(|p| p.0);
            let named: Vec<(String, f64)> = idx
                .into_iter()
                .map(|(v, x)| (graph.symbol_name(vars.angles[v as usize]).to_owned(), x))
                .collect();
            Crossing { q: named, branches, exact: true }
        })
        .collect()
}

/// Crossings of distinct branches over the whole torus of two angles: cells of a grid where
/// two branch forms both change sign seed Newton's method on the pair; converged points are
/// wrapped into (−π, π]² and merged. `None` unless the branches depend on exactly two angles
/// and no parameters. (Tangential contacts without a sign change are not found.)
fn torus_crossings(
    graph: &Graph,
    vars: &HalfAngle,
    forms: &[(String, Form)],
) -> Option<Vec<Crossing>> {
    use std::f64::consts::PI;
    let na = vars.n_angles();
    if forms.iter().any(|(_, f)| f.poly.variables().iter().any(|&v| !vars.is_angle(v))) {
        return None;
    }
    let active: Vec<usize> =
        (0..na).filter(|&i| forms.iter().any(|(_, f)| f.degrees[i] > 0)).collect();
    let [a, b] = active.as_slice() else { return None };
    let (a, b) = (*a, *b);
    let eval = |f: &Form, x: f64, y: f64| {
        let mut q = vec![0.0; na];
        q[a] = x;
        q[b] = y;
        f.eval(&q, &[])
    };
    // One extra cell beyond ±π so that crossings on the seam are seeded too.
    let n = 160;
    let h = 2.0 * PI / n as f64;
    let coord = |i: usize| -PI + (i as f64 - 1.0) * h;
    let grid: Vec<Vec<Vec<f64>>> = forms
        .iter()
        .map(|(_, f)| {
            (0..=n + 2)
                .map(|r| (0..=n + 2).map(|c| eval(f, coord(c), coord(r))).collect())
                .collect()
        })
        .collect();
    let changes = |k: usize, r: usize, c: usize| {
        let v = [grid[k][r][c], grid[k][r][c + 1], grid[k][r + 1][c], grid[k][r + 1][c + 1]];
        v.iter().any(|x| *x > 0.0) && v.iter().any(|x| *x <= 0.0)
    };
    let wrap = |x: f64| crate::angle::wrap_past_seam(x, 1e-12);
    let mut points: Vec<((f64, f64), Vec<String>)> = Vec::new();
    for i in 0..forms.len() {
        for j in i + 1..forms.len() {
            let (fi, fj) = (&forms[i].1, &forms[j].1);
            for r in 0..=n + 1 {
                for c in 0..=n + 1 {
                    if !(changes(i, r, c) && changes(j, r, c)) {
                        continue;
                    }
                    let (mut x, mut y) = (coord(c) + 0.5 * h, coord(r) + 0.5 * h);
                    let mut converged = false;
                    for _ in 0..40 {
                        let (u, v) = (eval(fi, x, y), eval(fj, x, y));
                        let d = 1e-7;
                        let ux = (eval(fi, x + d, y) - eval(fi, x - d, y)) / (2.0 * d);
                        let uy = (eval(fi, x, y + d) - eval(fi, x, y - d)) / (2.0 * d);
                        let vx = (eval(fj, x + d, y) - eval(fj, x - d, y)) / (2.0 * d);
                        let vy = (eval(fj, x, y + d) - eval(fj, x, y - d)) / (2.0 * d);
                        let det = ux * vy - uy * vx;
                        if det.abs() < 1e-300 {
                            break;
                        }
                        let (dx, dy) = ((u * vy - v * uy) / det, (v * ux - u * vx) / det);
                        x -= dx;
                        y -= dy;
                        if dx.abs() + dy.abs() < 1e-14 {
                            converged = true;
                            break;
                        }
                    }
                    let near_cell = (x - coord(c) - 0.5 * h).abs() < 2.0 * h
                        && (y - coord(r) - 0.5 * h).abs() < 2.0 * h;
                    if !(converged && near_cell)
                        || eval(fi, x, y).abs() > 1e-10
                        || eval(fj, x, y).abs() > 1e-10
                    {
                        continue;
                    }
                    let p = (wrap(x), wrap(y));
                    let names = [forms[i].0.clone(), forms[j].0.clone()];
                    let same = |q: &(f64, f64)| {
                        use crate::angle::distance;
                        distance(q.0, p.0) < 1e-7 && distance(q.1, p.1) < 1e-7
                    };
                    match points.iter_mut().find(|(q, _)| same(q)) {
                        Some((_, list)) => {
                            for nm in names {
                                if !list.contains(&nm) {
                                    list.push(nm);
                                }
                            }
                        }
                        None => points.push((p, names.to_vec())),
                    }
                }
            }
        }
    }
    points.sort_by(|p, q| p.0 .0.total_cmp(&q.0 .0).then(p.0 .1.total_cmp(&q.0 .1)));
    let (na_name, nb_name) = (
        graph.symbol_name(vars.angles[a]).to_owned(),
        graph.symbol_name(vars.angles[b]).to_owned(),
    );
    Some(
        points
            .into_iter()
            .map(|((x, y), branches)| Crossing {
                q: vec![(na_name.clone(), x), (nb_name.clone(), y)],
                branches,
                exact: false,
            })
            .collect(),
    )
}

/// Whether the setting is the paper's Example 5.1: a planar 3-joint position task, the
/// objective sin_sq(2,3) and the relation q3 = q2 (or q2 = q3).
fn is_example_5_1(
    graph: &Graph,
    d: &Derivation,
    joints: &[SymbolId],
    target: SymbolId,
    value: ExprId,
) -> bool {
    let src: String = d.objective.source().chars().filter(|c| !c.is_whitespace()).collect();
    if d.model.task != Task::PlanarPosition || joints.len() != 3 || src != "sin_sq(2,3)" {
        return false;
    }
    let (q2, q3) = (joints[1], joints[2]);
    (target == q3 && graph.as_sym(value) == Some(q2))
        || (target == q2 && graph.as_sym(value) == Some(q3))
}

/// The product of factors as text, with `sin(q/2)^a cos(q/2)^a` combined into `sin^a q`.
fn product_text(factors: &[(FactorInfo, u32)], vars: &HalfAngle) -> String {
    product_text_scaled(factors, vars).0
}

/// [`product_text`] (Unicode), the same in plain ASCII, and the exact constant `c` with
/// printed product = c · Π (homogeneous factor)^multiplicity.
fn product_text_scaled(
    factors: &[(FactorInfo, u32)],
    vars: &HalfAngle,
) -> (String, Rational, String) {
    let mut constant = factors.iter().fold(Rational::ONE, |acc, (f, k)| {
        acc.mul(&f.scale.pow(*k as i32).unwrap_or(Rational::ONE))
    });
    let mut parts: Vec<String> = Vec::new();
    let mut plain: Vec<String> = Vec::new();
    let plain_power =
        |text: &str, k: u32| if k == 1 { format!("({text})") } else { format!("({text})^{k}") };
    let mut used = vec![false; factors.len()];
    // Pair t_v (sin(q/2)) with cos(q/2) of the same variable.
    for (i, (fi, ki)) in factors.iter().enumerate() {
        let FactorPoly::Poly(p) = &fi.factor else { continue };
        let Some((m, c)) = p.as_term() else { continue };
        let [(v, 1)] = m.pairs() else { continue };
        if !c.is_one() || !vars.is_angle(*v) {
            continue;
        }
        if let Some(j) = factors.iter().position(|(f, _)| f.factor == FactorPoly::AtPi(*v)) {
            let kj = factors[j].1;
            let both = (*ki).min(kj);
            // sin q = 2 sin(q/2) cos(q/2).
            constant = constant.mul(&Rational::int(2).pow(both as i32).unwrap_or(Rational::ONE));
            let angle =
                fi.trig.trim_start_matches("sin(").split('/').next().unwrap_or("q").to_owned();
            parts.push(power("sin", both, &angle, false));
            plain.push(plain_power(&format!("sin({angle})"), both));
            if *ki > both {
                parts.push(power_text(&fi.trig, ki - both));
                plain.push(plain_power(&fi.trig_plain, ki - both));
            }
            if kj > both {
                parts.push(power_text(&factors[j].0.trig, kj - both));
                plain.push(plain_power(&factors[j].0.trig_plain, kj - both));
            }
            used[i] = true;
            used[j] = true;
        }
    }
    for (i, (fi, k)) in factors.iter().enumerate() {
        if !used[i] {
            parts.push(power_text(&fi.trig, *k));
            plain.push(plain_power(&fi.trig_plain, *k));
        }
    }
    let text = if parts.is_empty() { "1".to_owned() } else { parts.join(" · ") };
    let plain = if plain.is_empty() { "1".to_owned() } else { plain.join("*") };
    (text, constant, plain)
}

fn superscript(k: u32) -> String {
    k.to_string()
        .chars()
        .map(|c| match c {
            '0' => '⁰',
            '1' => '¹',
            '2' => '²',
            '3' => '³',
            '4' => '⁴',
            '5' => '⁵',
            '6' => '⁶',
            '7' => '⁷',
            '8' => '⁸',
            _ => '⁹',
        })
        .collect()
}

fn power(func: &str, k: u32, angle: &str, _half: bool) -> String {
    if k == 1 {
        format!("{func} {angle}")
    } else {
        format!("{func}{}{angle}", superscript(k))
    }
}

fn power_text(trig: &str, k: u32) -> String {
    let simple = !trig.contains(' ')
        || (trig.starts_with("sin(") || trig.starts_with("cos("))
            && trig.ends_with(')')
            && !trig[4..].contains('(');
    let base = if simple { trig.to_owned() } else { format!("({trig})") };
    if k == 1 {
        base
    } else if simple && (trig.starts_with("sin(") || trig.starts_with("cos(")) {
        // sin²(q2/2)
        format!("{}{}{}", &trig[..3], superscript(k), &trig[3..])
    } else {
        format!("{base}{}", superscript(k))
    }
}

/// The numerator of an entry in trigonometric form, times `factor`, with the degrees that make
/// the ratio of forms equal the entry (see the module docs of `rational`).
fn entry_numerator(
    graph: &mut Graph,
    vars: &HalfAngle,
    value: &HalfAngleFn,
    factor: &Rational,
) -> (String, String) {
    if value.is_zero() {
        return ("0".to_owned(), "0".to_owned());
    }
    let na = vars.n_angles();
    // e_D = max(deg den, deg num − 2c), e_N = e_D + 2c.
    let degrees: Vec<u32> = (0..na)
        .map(|i| {
            let v = i as u32;
            let dn = i64::from(value.num.degree_in(v));
            let dd = i64::from(value.den.degree_in(v));
            let c = i64::from(value.circle[i]);
            let e_d = dd.max(dn - 2 * c);
            (e_d + 2 * c).max(0) as u32
        })
        .collect();
    if value.num.len() > 80 {
        return (format!("({} terms in half-angle tangents)", value.num.len()), String::new());
    }
    let form = Form { poly: value.num.clone(), degrees };
    let (e, scale) = form.trig_expr_scaled(graph, vars);
    // e = scale·N_h, and the printed entry is factor·N_h / printed denominator.
    let k = factor.div(&scale).unwrap_or(Rational::ONE);
    let e = graph.scale_by(k, e);
    (print::unicode(graph, e), print::plain(graph, e))
}

/// Compares the claimed denominator (Example 5.1) with the computed one.
fn compare(
    graph: &mut Graph,
    vars: &HalfAngle,
    claim: &HalfAngleFn,
    denominator: &[DenominatorFactor],
    _table: &FactorTable,
    _common: &[u32],
) -> Comparison {
    let na = vars.n_angles();
    let low = claim.lowest_terms();
    let fz = factor(&low.num);
    let mut claimed: Vec<(FactorInfo, u32)> = Vec::new();
    for f in &fz.factors {
        let p = FactorPoly::Poly(f.poly.clone());
        claimed.push((factor_info(graph, vars, &p, f.proven_irreducible), f.multiplicity));
    }
    for i in 0..na as u32 {
        let zero_order = -low.order_at_pi(i);
        if zero_order > 0 {
            claimed.push((factor_info(graph, vars, &FactorPoly::AtPi(i), true), zero_order as u32));
        }
    }
    sort_infos(&mut claimed);
    let computed: Vec<(FactorInfo, u32)> =
        denominator.iter().map(|f| (f.info.clone(), f.multiplicity)).collect();
    let mult = |list: &[(FactorInfo, u32)], p: &FactorPoly| {
        list.iter().find(|(f, _)| f.factor == *p).map_or(0, |(_, k)| *k)
    };
    let mut all: Vec<FactorInfo> = computed.iter().map(|(f, _)| f.clone()).collect();
    for (f, _) in &claimed {
        if !all.iter().any(|g| g.factor == f.factor) {
            all.push(f.clone());
        }
    }
    let has_real = |f: &FactorInfo| match real_zeros(graph, vars, &f.factor) {
        RealZeros::Points { q, .. } => !q.is_empty(),
        RealZeros::Curve { witness, .. } => witness.is_some(),
        RealZeros::Parametric => true,
    };
    let mut same_zero_set = true;
    let mut differences = Vec::new();
    let mut claim_covers = true;
    for f in &all {
        let (kc, ko) = (mult(&claimed, &f.factor), mult(&computed, &f.factor));
        if (kc > 0) != (ko > 0) && has_real(f) {
            same_zero_set = false;
        }
        if kc != ko {
            differences.push((f.trig.clone(), kc, ko));
        }
        if kc < ko {
            claim_covers = false;
        }
    }
    let same_multiplicities = differences.is_empty();
    let claim_in_lowest_terms = same_multiplicities && low.den.as_constant().is_some();
    let extra = if claim_covers && !same_multiplicities {
        let list: Vec<(FactorInfo, u32)> = all
            .iter()
            .filter_map(|f| {
                let k = mult(&claimed, &f.factor) - mult(&computed, &f.factor);
                (k > 0).then(|| (f.clone(), k))
            })
            .collect();
        Some(product_text(&list, vars))
    } else {
        None
    };
    let claimed_product = product_text(&claimed, vars);
    let computed_product = product_text(&computed, vars);
    let diff_text: Vec<String> = differences
        .iter()
        .map(|(t, kc, ko)| format!("{t}: {kc} in the claim, {ko} in lowest terms"))
        .collect();
    let lowest = match &extra {
        Some(e) => format!(
            "the claimed expression is not in lowest terms: its extra factor {e} cancels against every numerator of (5.4)"
        ),
        None => "the claimed expression lacks factors of the computed denominator, so it cannot clear all the poles".to_owned(),
    };
    let verdict = if claim_in_lowest_terms {
        "confirmed: the claimed expression is the common denominator in lowest terms, factor by factor".to_owned()
    } else if same_zero_set {
        format!(
            "partly confirmed: the zero set is right (the same real singular configurations), but the multiplicities differ ({}); {lowest}",
            diff_text.join("; ")
        )
    } else {
        format!("not confirmed: the zero sets differ ({}); {lowest}", diff_text.join("; "))
    };
    Comparison {
        claim: "(sin q2 + sin 2q2)·|n_J|² on q3 = q2".to_owned(),
        claimed,
        claimed_product,
        computed_product,
        same_zero_set,
        same_multiplicities,
        claim_in_lowest_terms,
        differences,
        extra,
        verdict,
    }
}

fn sort_infos(list: &mut [(FactorInfo, u32)]) {
    list.sort_by(|a, b| cmp_factor(&a.0.factor, &b.0.factor));
}

/// Factors by their angle variables, then degree (`cos(q/2)` right after the linear ones),
/// then canonically.
fn cmp_factor(a: &FactorPoly, b: &FactorPoly) -> std::cmp::Ordering {
    a.sort_key().cmp(&b.sort_key()).then_with(|| match (a, b) {
        (FactorPoly::Poly(p), FactorPoly::Poly(q)) => p.cmp_canonical(q),
        _ => std::cmp::Ordering::Equal,
    })
}

/// Exact-looking multiples of π: `2π/3`, `−π/2`, `π`, `0` (within 1e-12).
pub fn pi_fraction(q: f64) -> Option<String> {
    let x = q / std::f64::consts::PI;
    for den in 1..=12i64 {
        let num = (x * den as f64).round();
        if (x * den as f64 - num).abs() < 1e-12 * den as f64 {
            let num = num as i64;
            if num == 0 {
                return Some("0".to_owned());
            }
            let g = gcd_i64(num.abs(), den);
            let (a, b) = (num / g, den / g);
            let sign = if a < 0 { "−" } else { "" };
            let a = a.abs();
            let head = if a == 1 { "π".to_owned() } else { format!("{a}π") };
            return Some(if b == 1 {
                format!("{sign}{head}")
            } else {
                format!("{sign}{head}/{b}")
            });
        }
    }
    None
}

fn gcd_i64(a: i64, b: i64) -> i64 {
    if b == 0 {
        a
    } else {
        gcd_i64(b, a % b)
    }
}

fn fmt_q(q: f64) -> String {
    let v = format!("{q:.12}");
    match pi_fraction(q) {
        Some(p) if p == "0" => "0".to_owned(),
        Some(p) => format!("{v} ({p})"),
        None => v,
    }
}

impl Analysis {
    /// The angles (names) the half-angle variables stand for.
    pub fn angle_names(&self, graph: &Graph) -> Vec<String> {
        self.vars.angles.iter().map(|&s| graph.symbol_name(s).to_owned()).collect()
    }

    /// The report as text.
    pub fn to_text(&self, graph: &Graph) -> String {
        let mut out = String::new();
        let (n, m) = self.dims;
        let push = |out: &mut String, s: String| {
            out.push_str(&s);
            out.push('\n');
        };
        push(
            &mut out,
            format!(
                "robot {}: n = {n} joints, task {} (m = {m}), r = 1; objective {}",
                self.robot,
                self.task.name(),
                self.objective
            ),
        );
        let names = self.angle_names(graph);
        let tangents: Vec<String> = (0..names.len())
            .map(|i| format!("{} = tan({}/2)", self.vars.var_name(graph, i as u32), names[i]))
            .collect();
        push(&mut out, format!("half-angle tangents: {}", tangents.join(", ")));
        if let Some(rel) = &self.relation {
            push(&mut out, format!("restricted to {} (substituted before reducing)", rel.text));
        }
        out.push('\n');
        push(
            &mut out,
            "(5.4) (∂G/∂q · J⁺)/(∂G/∂q · n_J), J⁺ = Jᵀ adj(JJᵀ)/det(JJᵀ), in lowest terms:"
                .to_owned(),
        );
        for (k, e) in self.entries.iter().enumerate() {
            push(&mut out, format!("  [{}] = ({}) / ({})", k + 1, e.numerator, e.denominator));
        }
        out.push('\n');
        push(
            &mut out,
            "common denominator in lowest terms (irreducible factors over Q):".to_owned(),
        );
        let list: Vec<(FactorInfo, u32)> =
            self.denominator.iter().map(|f| (f.info.clone(), f.multiplicity)).collect();
        push(&mut out, format!("  {}", product_text(&list, &self.vars)));
        push(
            &mut out,
            format!("  {:<3} {:<5} {:<12} {:<32} half-angle", "#", "mult", "kind", "trig form"),
        );
        for (i, f) in self.denominator.iter().enumerate() {
            let half = match f.info.factor {
                FactorPoly::AtPi(_) => format!("{} (t = ∞)", f.info.halfangle),
                _ => f.info.halfangle.clone(),
            };
            if f.info.trig.chars().count() > 32 {
                push(
                    &mut out,
                    format!(
                        "  {:<3} {:<5} {:<12} {}",
                        i + 1,
                        f.multiplicity,
                        f.kind.name(),
                        f.info.trig
                    ),
                );
                push(&mut out, format!("  {:<3} {:<5} {:<12} {:<32} {half}", "", "", "", ""));
            } else {
                push(
                    &mut out,
                    format!(
                        "  {:<3} {:<5} {:<12} {:<32} {half}",
                        i + 1,
                        f.multiplicity,
                        f.kind.name(),
                        f.info.trig
                    ),
                );
            }
        }
        out.push('\n');
        push(&mut out, "real roots of the denominator factors, q in (−π, π]:".to_owned());
        for (i, f) in self.denominator.iter().enumerate() {
            let text = match &f.real {
                RealZeros::Points { q, .. } if q.is_empty() => "none (no real zero)".to_owned(),
                RealZeros::Points { joint, q } => q
                    .iter()
                    .map(|&x| format!("{joint} = {}", fmt_q(x)))
                    .collect::<Vec<_>>()
                    .join(", "),
                RealZeros::Curve { joints, witness: Some(w) } => format!(
                    "a curve in ({}), e.g. through ({})",
                    joints.join(", "),
                    w.iter().map(|x| format!("{x:.6}")).collect::<Vec<_>>().join(", ")
                ),
                RealZeros::Curve { joints, witness: None } => format!(
                    "a curve in ({}); no real point found by sampling (not proven empty)",
                    joints.join(", ")
                ),
                RealZeros::Parametric => "depends on the robot's parameters".to_owned(),
            };
            push(&mut out, format!("  factor {}: {text}", i + 1));
        }
        if !self.cancelled.is_empty() {
            out.push('\n');
            push(&mut out, "factors of det JJᵀ·(∂G/∂q·n_J) that cancel from (5.4) (zeros of det J_e that are not poles):".to_owned());
            for f in &self.cancelled {
                let roots = match &f.real {
                    RealZeros::Points { joint, q } if !q.is_empty() => {
                        format!(
                            "; real roots {}",
                            q.iter()
                                .map(|&x| format!("{joint} = {}", fmt_q(x)))
                                .collect::<Vec<_>>()
                                .join(", ")
                        )
                    }
                    _ => String::new(),
                };
                push(
                    &mut out,
                    format!(
                        "  {} [{}], multiplicity {} → 0{roots}",
                        f.info.trig, f.info.halfangle, f.raw_multiplicity
                    ),
                );
            }
        }
        out.push('\n');
        push(&mut out, "factors of G (the branches of G = 0):".to_owned());
        for b in &self.g_factors {
            let proof = if b.info.proven_irreducible { "" } else { ", not proven irreducible" };
            let mult = if b.multiplicity > 1 {
                format!(", multiplicity {}", b.multiplicity)
            } else {
                String::new()
            };
            push(
                &mut out,
                format!("  {:<16} {}   [{}]{mult}{proof}", b.name, b.info.trig, b.info.halfangle),
            );
        }
        if let Some(rel) = &self.relation {
            if rel.on_g_zero && !rel.branches.is_empty() {
                push(
                    &mut out,
                    format!("  {} lies on the branch {}", rel.text, rel.branches.join(" and ")),
                );
            }
            for b in &rel.multiple {
                push(&mut out, format!("  the branch {b} is a multiple factor: ∇G = 0 and J_e is singular all along it"));
            }
            out.push('\n');
            push(&mut out, format!(
                "crossings of branches on {} (∇G = 0 there, so J_e is singular, yet the factor cancels from (5.4) on the branch):",
                rel.text
            ));
            if self.crossings.is_empty() {
                push(&mut out, "  none".to_owned());
            }
            for c in &self.crossings {
                let (ns, vs): (Vec<String>, Vec<String>) =
                    c.q.iter().map(|(n, v)| (n.clone(), fmt_q(*v))).unzip();
                push(
                    &mut out,
                    format!(
                        "  ({}) = ({}): {}",
                        ns.join(", "),
                        vs.join(", "),
                        c.branches.join(" × ")
                    ),
                );
            }
        }
        if self.relation.is_none() && !self.crossings.is_empty() {
            out.push('\n');
            push(
                &mut out,
                "crossings of distinct branches of G = 0 (∇G = 0, J_e singular; found on a grid, Newton-refined):"
                    .to_owned(),
            );
            for c in &self.crossings {
                let (ns, vs): (Vec<String>, Vec<String>) =
                    c.q.iter().map(|(n, v)| (n.clone(), fmt_q(*v))).unzip();
                push(
                    &mut out,
                    format!(
                        "  ({}) = ({}): {}",
                        ns.join(", "),
                        vs.join(", "),
                        c.branches.join(" × ")
                    ),
                );
            }
        }
        if let Some(cmp) = &self.example_5_1 {
            out.push('\n');
            push(
                &mut out,
                format!("Example 5.1: the paper states the common denominator {}", cmp.claim),
            );
            push(&mut out, format!("  claimed:           {}", cmp.claimed_product));
            push(&mut out, format!("  computed (lowest): {}", cmp.computed_product));
            let yn = |b: bool| if b { "yes" } else { "no" };
            push(
                &mut out,
                format!(
                    "  same zero set: {}; same multiplicities: {}; claim in lowest terms: {}",
                    yn(cmp.same_zero_set),
                    yn(cmp.same_multiplicities),
                    yn(cmp.claim_in_lowest_terms)
                ),
            );
            for (t, kc, ko) in &cmp.differences {
                push(&mut out, format!("  {t}: multiplicity {kc} claimed, {ko} in lowest terms"));
            }
            push(&mut out, format!("  verdict: {}", cmp.verdict));
        }
        if !self.notes.is_empty() {
            out.push('\n');
            for note in &self.notes {
                push(&mut out, format!("note: {note}"));
            }
        }
        out
    }

    /// The report as JSON (keys `denominator_factors`, `roots`, `G_factors`, `crossings`, …).
    pub fn to_json(&self, graph: &Graph) -> Value {
        let factor_json = |f: &DenominatorFactor| {
            json!({
                "trig": f.info.trig_plain,
                "halfangle": f.info.halfangle_plain,
                "multiplicity": f.multiplicity,
                "kind": f.kind.name(),
                "display": f.info.trig,
                "raw_multiplicity": f.raw_multiplicity,
                "proven_irreducible": f.info.proven_irreducible,
            })
        };
        let tangents: Vec<Value> = (0..self.vars.n_angles())
            .map(|i| json!({ "t": self.vars.var_name(graph, i as u32), "q": graph.symbol_name(self.vars.angles[i]) }))
            .collect();
        let relation = self.relation.as_ref().map(|r| {
            json!({
                "text": r.text,
                "on_G_zero": r.on_g_zero,
                "branches": r.branches,
                "multiple_branches": r.multiple,
            })
        });
        let example = self.example_5_1.as_ref().map(|c| {
            json!({
                "claim": c.claim,
                "claimed_factors": c.claimed.iter().map(|(f, k)| json!({"trig": f.trig_plain, "halfangle": f.halfangle_plain, "multiplicity": k})).collect::<Vec<_>>(),
                "claimed_product": c.claimed_product,
                "computed_product": c.computed_product,
                "same_zero_set": c.same_zero_set,
                "same_multiplicities": c.same_multiplicities,
                "claim_in_lowest_terms": c.claim_in_lowest_terms,
                "extra_factor": c.extra,
                "verdict": c.verdict,
            })
        });
        json!({
            "robot": self.robot,
            "objective": self.objective,
            "n": self.dims.0,
            "m": self.dims.1,
            "tangents": tangents,
            "relation": relation,
            "entries": self.entries.iter().map(|e| json!({"numerator": e.numerator_plain, "denominator": e.denominator_plain})).collect::<Vec<_>>(),
            "denominator_factors": self.denominator.iter().map(factor_json).collect::<Vec<_>>(),
            "roots": self.roots.iter().map(|r| json!({"factor": r.factor, "joint": r.joint, "q": r.q})).collect::<Vec<_>>(),
            "cancelled_factors": self.cancelled.iter().map(factor_json).collect::<Vec<_>>(),
            "G_factors": self.g_factors.iter().map(|b| json!({
                "name": b.name,
                "trig": b.info.trig_plain,
                "halfangle": b.info.halfangle_plain,
                "multiplicity": b.multiplicity,
                "degree": b.degree,
                "proven_irreducible": b.info.proven_irreducible,
            })).collect::<Vec<_>>(),
            "crossings": self.crossings.iter().map(|c| json!({
                "q": c.q.iter().map(|(n, v)| (n.clone(), json!(v))).collect::<serde_json::Map<String, Value>>(),
                "branches": c.branches,
                "exact": c.exact,
            })).collect::<Vec<_>>(),
            "example_5_1": example,
            "notes": self.notes,
        })
    }

    /// The branch factors of G as forms (for numeric checks and maps).
    pub fn branch_forms(&self) -> Vec<(String, Form)> {
        let na = self.vars.n_angles();
        self.g_factors.iter().map(|b| (b.name.clone(), b.info.factor.form(na))).collect()
    }

    /// The denominator factors as forms, with multiplicities.
    pub fn denominator_forms(&self) -> Vec<(Form, u32)> {
        let na = self.vars.n_angles();
        self.denominator.iter().map(|f| (f.info.factor.form(na), f.multiplicity)).collect()
    }
}
