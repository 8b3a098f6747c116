//! Property tests across the layers: random planar chains (3–6 joints, random link lengths)
//! with random objectives from a small grammar, where the derivation must satisfy J·Z = 0 and
//! the four ways to q̇ by (4.3) must agree (the generated straight-line program, the symbolic
//! law on its tape, the evaluator behind `kinsym eval`, and finite differences); and the path
//! behind `kinsym eval` on random objective text and configurations, which must never panic.

use kinsym::derivation::{Derivation, DerivationError};
use kinsym::emit::Kernels;
use kinsym::evaluator::Evaluator;
use kinsym::expr::Graph;
use kinsym::kinematics::{Chain, Task};
use kinsym::objective::Objective;
use kinsym::solve::{
    ExtendedJacobian, ExtendedJacobianNumeric, Model, SymbolicModel, TapeFunction, VelocitySolver,
};
use nalgebra::{DMatrix, DVector};
use std::cell::Cell;

use proptest::prelude::*;
use proptest::test_runner::{TestCaseError, TestCaseResult, TestRunner};

/// One term of an objective, on joints numbered from 1.
#[derive(Clone, Debug)]
enum Term {
    SinSq(usize),
    CosSum(usize, usize),
    SinProduct(usize, usize),
    Square(usize),
    Manipulability,
}

impl Term {
    fn text(&self) -> String {
        match self {
            Term::SinSq(i) => format!("sin(q{i})^2"),
            Term::CosSum(i, j) => format!("cos(q{i} + q{j})^2"),
            Term::SinProduct(i, j) => format!("sin(q{i})*sin(q{j})"),
            Term::Square(i) => format!("q{i}^2"),
            Term::Manipulability => "manipulability2".into(),
        }
    }
}

fn term(n: usize) -> impl Strategy<Value = Term> {
    prop_oneof![
        (1..=n).prop_map(Term::SinSq),
        (1..=n, 1..=n).prop_map(|(i, j)| Term::CosSum(i, j)),
        (1..=n, 1..=n).prop_map(|(i, j)| Term::SinProduct(i, j)),
        (1..=n).prop_map(Term::Square),
        Just(Term::Manipulability),
    ]
}

/// A random problem: link lengths in tenths from 0.3 to 2.0 and an objective of 1–3 terms
/// with small integer coefficients.
#[derive(Clone, Debug)]
struct Problem {
    lengths: Vec<u32>,
    objective: String,
}

fn problem() -> impl Strategy<Value = Problem> {
    (3usize..=6).prop_flat_map(|n| {
        let lengths = proptest::collection::vec(3u32..=20, n);
        let terms = proptest::collection::vec(
            (prop_oneof![Just(1), Just(2), Just(-1), Just(3)], term(n)),
            1..=3,
        );
        (lengths, terms).prop_map(|(lengths, terms)| {
            let objective = terms
                .iter()
                .map(|(c, t)| format!("{c}*({})", t.text()))
                .collect::<Vec<_>>()
                .join(" + ");
            Problem { lengths, objective }
        })
    })
}

impl Problem {
    fn robot(&self) -> String {
        let lengths: Vec<String> =
            self.lengths.iter().map(|&l| format!("{}", f64::from(l) / 10.0)).collect();
        format!("planar:{}", lengths.join(","))
    }

    /// The derivation; `None` for an objective whose G (or one of its components) vanishes
    /// identically, which the derivation reports up front. The grammar produces such
    /// objectives for r > 1: g = sin²q3 on a 4R constrains one of the two directions of
    /// self-motion only (G2 = ∇g·z2 ≡ 0, since z2 has no q3 entry), so J_e is singular
    /// everywhere; tests/robustness.rs checks the verdict itself.
    fn derive(&self, g: &mut Graph) -> Option<Derivation> {
        let (chain, task) = Chain::preset(g, &self.robot()).expect("a valid planar robot");
        assert_eq!(task, Task::PlanarPosition);
        let model = chain.model(g, task).expect("planar chains have the planar task");
        match Derivation::new(g, model, Objective::parse(&self.objective).expect("grammar parses"))
        {
            Ok(d) => Some(d),
            Err(
                DerivationError::VanishingConstraint { .. } | DerivationError::ConstantObjective(_),
            ) => None,
            Err(e) => panic!("{self:?}: {e}"),
        }
    }
}

/// The 2-norm condition number of `a` with its rows scaled to unit length: what multiplies the
/// relative error of the rows (each law's rows carry errors relative to their own size) into
/// the relative error of the solution.
fn row_scaled_condition(a: &DMatrix<f64>) -> f64 {
    let mut b = a.clone();
    for mut row in b.row_iter_mut() {
        let norm = row.norm();
        if norm > 0.0 {
            row /= norm;
        }
    }
    let s = b.singular_values();
    s.max() / s.min()
}

/// How many problems derived and how many configurations were compared, so that the property
/// cannot pass by skipping everything.
#[derive(Default)]
struct Counts {
    derived: Cell<usize>,
    compared: Cell<usize>,
}

/// The property for one problem at a few configurations.
fn check_problem(p: &Problem, qs: &[Vec<f64>], xdot: &[f64], counts: &Counts) -> TestCaseResult {
    let mut g = Graph::new();
    let Some(d) = p.derive(&mut g) else { return Ok(()) };
    counts.derived.set(counts.derived.get() + 1);
    let n = d.model.dof();
    let evaluator = Evaluator::new(&g, &d, &[]).unwrap();
    let sm = SymbolicModel::new(&g, &d, &[]).unwrap();
    let symbolic = ExtendedJacobian::new(&sm);
    let g_tape = TapeFunction::new(&g, &d.model.joints, &[d.g], &[]).unwrap();
    let objective = move |q: &DVector<f64>| g_tape.eval(q.as_slice()).map_or(f64::NAN, |v| v[0]);
    let numeric = ExtendedJacobianNumeric::new(sm.kinematics().clone(), objective).unwrap();
    let kernels = Kernels::new(&mut g, &d).unwrap();
    for q in qs {
        let q = &q[..n];
        let e = evaluator
            .at(q, xdot)
            .map_err(|e| TestCaseError::fail(format!("{p:?} at {q:?}: {e}")))?;
        // J·Z = 0 is an identity of the minors, so only rounding remains. The entries of Z are
        // m×m minors of J, so their rounding is relative to ‖J‖^m (Hadamard's bound), not to
        // ‖z‖, which vanishes at singularities.
        let m = e.jacobian.nrows() as i32;
        let scale = e.jacobian.norm().powi(m + 1);
        for k in 0..e.null_space.ncols() {
            let residual = (&e.jacobian * e.null_space.column(k)).norm();
            prop_assert!(
                residual <= 1e-12 * scale,
                "{p:?} at {q:?}: |J z{k}| = {residual:e}, ‖J‖^(m+1) = {scale:e}"
            );
        }
        // The laws agree where J_e is well conditioned; closer to a singularity q̇ is
        // ill-determined for every law and nothing is asserted but finiteness.
        let condition = row_scaled_condition(&e.extended_jacobian);
        let qv = DVector::from_column_slice(q);
        let xv = DVector::from_column_slice(xdot);
        let interpreted = symbolic.qdot(&qv, &xv);
        if let Ok(v) = &interpreted {
            prop_assert!(v.iter().all(|x| x.is_finite()));
        }
        let rows: f64 = e.extended_jacobian.row_iter().map(|r| r.norm()).product();
        let hadamard = e.det_je.abs() / rows;
        if !(condition < 1e5 && hadamard > 1e-6) {
            continue;
        }
        // Well inside the regular set (the laws' threshold is a Hadamard ratio of 1e-10).
        let interpreted = interpreted
            .map_err(|e| TestCaseError::fail(format!("{p:?} at {q:?}: tape law: {e}")))?;
        let scale = interpreted.norm().max(1e-300);
        let evaluated = e.qdot["extended_jacobian"]
            .clone()
            .map_err(|e| TestCaseError::fail(format!("{p:?} at {q:?}: evaluator: {e}")))?;
        let evaluated = DVector::from_vec(evaluated);
        let run = kernels.qdot.run(&[q, xdot]);
        let generated = DVector::from_column_slice(&run[..n]);
        let differenced = numeric
            .qdot(&qv, &xv)
            .map_err(|e| TestCaseError::fail(format!("{p:?} at {q:?}: numeric law: {e}")))?;
        // The exact laws differ by rounding in entries computed by different expressions
        // (the generated program uses Cramer's rule and reverse-mode ∂G/∂q): a few hundred
        // ulps per entry, times the condition number.
        let exact = 1e-12 * condition;
        prop_assert!(
            (&evaluated - &interpreted).norm() <= exact * scale,
            "{p:?} at {q:?}: evaluator {evaluated} vs tape {interpreted}"
        );
        prop_assert!(
            (&generated - &interpreted).norm() <= exact * scale,
            "{p:?} at {q:?}: generated {generated} vs tape {interpreted}"
        );
        // Finite differences put ∂G/∂q off by the Richardson stencil's truncation error,
        // h⁴/30·|G⁽⁵⁾| relative, with h = 5e-3·max(1, |qᵢ|) ≤ 0.016 (solve/extended.rs): the
        // grammar's highest frequency is 4 (cos²(2qᵢ)) plus 1 from n_J, so |G⁽⁵⁾| ≲ 5⁵|G| and
        // the error ≲ 7e-6 relative; 1e-4 leaves a factor of 15.
        prop_assert!(
            (&differenced - &interpreted).norm() <= 1e-4 * condition * scale,
            "{p:?} at {q:?}: numeric {differenced} vs tape {interpreted} (cond {condition:e})"
        );
        counts.compared.set(counts.compared.get() + 1);
        // And (4.3) holds: J q̇ = ẋ.
        let lin = sm.linearize(&qv).unwrap();
        prop_assert!(
            (&lin.jacobian * &interpreted - &xv).norm() <= 1e-9 * (1.0 + xv.norm()) * condition
        );
    }
    Ok(())
}

#[test]
fn random_planar_chains_derive_consistent_solvers() {
    let counts = Counts::default();
    let mut runner = TestRunner::new(ProptestConfig { cases: 32, ..ProptestConfig::default() });
    let strategy = (
        problem(),
        proptest::collection::vec(proptest::collection::vec(-3.1f64..3.1, 6), 3),
        proptest::collection::vec(-1.0f64..1.0, 2),
    );
    if let Err(e) = runner.run(&strategy, |(p, qs, xdot)| check_problem(&p, &qs, &xdot, &counts)) {
        panic!("{e}");
    }
    // Most random objectives are admissible and most random configurations regular.
    let (derived, compared) = (counts.derived.get(), counts.compared.get());
    assert!(derived >= 16 && compared >= 24, "only {derived} derivations, {compared} comparisons");
}

/// Tokens of objective text, valid and not, for the `kinsym eval` property.
const TOKENS: [&str; 32] = [
    "q1",
    "q2",
    "q3",
    "q4",
    "θ2",
    "sin",
    "cos",
    "sqrt",
    "exp",
    "ln",
    "abs",
    "sign",
    "(",
    ")",
    "+",
    "-",
    "*",
    "/",
    "^",
    "2",
    "0",
    "0.5",
    "1e300",
    "pi",
    "manipulability2",
    "manipulability",
    "joint_centering",
    "sin_sq(2,3)",
    "max:",
    "min:",
    ",",
    " ",
];

fn objective_text() -> impl Strategy<Value = String> {
    prop_oneof![
        proptest::collection::vec(proptest::sample::select(TOKENS.to_vec()), 1..14)
            .prop_map(|t| t.concat()),
        "[ -~]{0,30}",
        "\\PC{0,12}",
    ]
}

fn wide_number() -> impl Strategy<Value = f64> {
    prop_oneof![-4.0f64..4.0, -1e6f64..1e6, Just(0.0), Just(1e300), Just(-1e-300)]
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 64, ..ProptestConfig::default() })]

    /// What `kinsym eval` runs (load, derive, compile, evaluate, JSON) never panics: every
    /// failure is an error value.
    #[test]
    fn eval_never_panics(
        text in objective_text(),
        robot in proptest::sample::select(vec!["planar3r", "planar4r", "wrist4", "planar:1,0.5,2"]),
        q in proptest::collection::vec(wide_number(), 4),
        xdot in proptest::collection::vec(wide_number(), 3),
    ) {
        let mut g = Graph::new();
        let (chain, task) = Chain::preset(&mut g, robot).unwrap();
        let model = chain.model(&mut g, task).unwrap();
        let (n, m) = (model.dof(), model.task_dim());
        let Ok(objective) = Objective::parse(&text) else { return Ok(()) };
        let Ok(d) = Derivation::new(&mut g, model, objective) else { return Ok(()) };
        let evaluator = Evaluator::new(&g, &d, &[]).unwrap();
        if let Ok(e) = evaluator.at(&q[..n], &xdot[..m]) {
            let json = serde_json::to_string(&e.to_json()).unwrap();
            prop_assert!(json.contains("\"qdot\""));
            for (law, r) in &e.qdot {
                if let Ok(v) = r {
                    prop_assert!(v.iter().all(|x| x.is_finite()), "{law}: {v:?}");
                }
            }
        }
    }
}
