//! The typed output of the singularity analysis: factors with their printed forms, the common
//! denominator of (5.4), the branches of G = 0, crossings and the Example 5.1 comparison.

use crate::expr::{ExprId, Graph, SymbolId};
use crate::half_angle::{Form, HalfAngle, HalfAngleFn, Relation};
use crate::kinematics::Task;
use crate::number::Rational;
use crate::poly::Poly;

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

    pub(super) fn form(&self, n: usize) -> Form {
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

    pub(super) fn sort_key(&self) -> (Vec<u32>, i64, u8) {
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
    /// The joint of each entry of `q`, as an index into the derivation's joints (0-based).
    pub joints: Vec<usize>,
    /// The names of the branches that meet there.
    pub branches: Vec<String>,
    /// Whether the point comes from exact roots (on a relation) or from a numeric search
    /// (over the whole torus, Newton-refined).
    pub exact: bool,
}

impl Crossing {
    /// How far the configuration `q` (all joints) is from the crossing: the largest angular
    /// distance over the crossing's joints ([`crate::angle::distance`]); infinite when `q` lacks
    /// one of them.
    pub fn distance(&self, q: &[f64]) -> f64 {
        self.joints.iter().zip(&self.q).fold(0.0, |acc, (&j, (_, v))| {
            acc.max(q.get(j).map_or(f64::INFINITY, |&x| crate::angle::distance(x, *v)))
        })
    }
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

/// The result of [`super::analyse`].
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

impl Analysis {
    /// The angles (names) the half-angle variables stand for.
    pub fn angle_names(&self, graph: &Graph) -> Vec<String> {
        self.vars.angles.iter().map(|&s| graph.symbol_name(s).to_owned()).collect()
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
