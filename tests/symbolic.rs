//! Property tests of the symbolic core over random expression trees: the normal form is equal to
//! its input and idempotent, derivatives agree with finite differences, and the plain printer
//! round-trips through the parser.

use kinsym::expr::{ExprId, Graph};
use kinsym::number::Rational;
use kinsym::tape::{Bindings, Tape};
use kinsym::{parse, print, simplify};
use proptest::prelude::*;

/// A random expression, built into a graph by [`Tree::build`].
#[derive(Clone, Debug)]
enum Tree {
    Sym(usize),
    Const(i64, i64),
    Add(Box<Tree>, Box<Tree>),
    Sub(Box<Tree>, Box<Tree>),
    Mul(Box<Tree>, Box<Tree>),
    /// Division by `k + sin²(...)` style denominators keeps poles rare; see `build`.
    Div(Box<Tree>, Box<Tree>),
    Pow(Box<Tree>, i32),
    Sin(Box<Tree>),
    Cos(Box<Tree>),
    Sqrt(Box<Tree>),
}

const NAMES: [&str; 4] = ["q1", "q2", "q3", "r1"];

impl Tree {
    fn build(&self, g: &mut Graph) -> ExprId {
        match self {
            Tree::Sym(i) => g.symbol(NAMES[*i]),
            Tree::Const(n, d) => g.constant(Rational::new(*n, *d).unwrap()),
            Tree::Add(a, b) => {
                let (a, b) = (a.build(g), b.build(g));
                g.add(&[a, b])
            }
            Tree::Sub(a, b) => {
                let (a, b) = (a.build(g), b.build(g));
                g.sub(a, b)
            }
            Tree::Mul(a, b) => {
                let (a, b) = (a.build(g), b.build(g));
                g.mul(&[a, b])
            }
            Tree::Div(a, b) => {
                // a / (b² + 1/2): never zero for real b.
                let (a, b) = (a.build(g), b.build(g));
                let b2 = g.pow(b, 2).unwrap();
                let half = g.constant(Rational::new(1, 2).unwrap());
                let den = g.add(&[b2, half]);
                g.div(a, den).unwrap()
            }
            Tree::Pow(a, n) => {
                let a = a.build(g);
                // A negative power of something that folded to zero is skipped, not tested.
                g.pow(a, *n).unwrap_or(a)
            }
            Tree::Sin(a) => {
                let a = a.build(g);
                g.sin(a)
            }
            Tree::Cos(a) => {
                let a = a.build(g);
                g.cos(a)
            }
            Tree::Sqrt(a) => {
                // √(a² + 1): defined everywhere.
                let a = a.build(g);
                let a2 = g.pow(a, 2).unwrap();
                let one = g.int(1);
                let u = g.add(&[a2, one]);
                g.sqrt(u)
            }
        }
    }
}

/// Trigonometric-polynomial trees (what the derivation produces), small enough that the normal
/// form stays cheap: angles are sums of joint symbols, so expansions stay bounded.
fn tree() -> impl Strategy<Value = Tree> {
    let leaf = prop_oneof![
        (0..NAMES.len()).prop_map(Tree::Sym),
        (-4i64..=4, 1i64..=3).prop_map(|(n, d)| Tree::Const(n, d)),
    ];
    leaf.prop_recursive(4, 24, 2, |inner| {
        prop_oneof![
            (inner.clone(), inner.clone()).prop_map(|(a, b)| Tree::Add(a.into(), b.into())),
            (inner.clone(), inner.clone()).prop_map(|(a, b)| Tree::Sub(a.into(), b.into())),
            (inner.clone(), inner.clone()).prop_map(|(a, b)| Tree::Mul(a.into(), b.into())),
            (inner.clone(), inner.clone()).prop_map(|(a, b)| Tree::Div(a.into(), b.into())),
            (inner.clone(), -1i32..=3).prop_map(|(a, n)| Tree::Pow(a.into(), n)),
            angle().prop_map(|a| Tree::Sin(a.into())),
            angle().prop_map(|a| Tree::Cos(a.into())),
            inner.prop_map(|a| Tree::Sqrt(a.into())),
        ]
    })
}

/// An argument of sin/cos: an integer combination of joint symbols plus a rational constant.
fn angle() -> impl Strategy<Value = Tree> {
    (proptest::collection::vec((0usize..3, -2i64..=2), 1..3), -2i64..=2).prop_map(|(terms, c)| {
        terms.into_iter().fold(Tree::Const(c, 2), |acc, (i, k)| {
            Tree::Add(acc.into(), Tree::Mul(Tree::Const(k, 1).into(), Tree::Sym(i).into()).into())
        })
    })
}

fn bindings(g: &Graph, point: &[f64; 4]) -> Bindings {
    let mut b = Bindings::new(g);
    for (name, v) in NAMES.iter().zip(point) {
        if let Some(s) = g.find_symbol(name) {
            b.set(s, *v);
        }
    }
    b
}

fn value(g: &Graph, e: ExprId, point: &[f64; 4]) -> f64 {
    Tape::new(g, &[e]).eval(&bindings(g, point))[0]
}

/// `|a − b| ≤ tol · max(1, |a|, |b|)`.
fn close(a: f64, b: f64, tol: f64) -> bool {
    (a - b).abs() <= tol * 1f64.max(a.abs()).max(b.abs())
}

fn point() -> impl Strategy<Value = [f64; 4]> {
    [-3.0f64..3.0, -3.0f64..3.0, -3.0f64..3.0, 0.2f64..2.0]
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 256, ..ProptestConfig::default() })]

    #[test]
    fn normal_form_equals_input(t in tree(), p in point()) {
        let mut g = Graph::new();
        let e = t.build(&mut g);
        let s = simplify::simplify(&mut g, e).unwrap();
        let (a, b) = (value(&g, e, &p), value(&g, s, &p));
        // Expansion reorders floating-point work; 1e-9 relative covers it with margin
        // (the trees have at most ~24 nodes, so error growth is bounded).
        prop_assert!(close(a, b, 1e-9), "{a} vs {b}");
        prop_assert_eq!(simplify::simplify(&mut g, s).unwrap(), s);
    }

    #[test]
    fn display_form_equals_input(t in tree()) {
        let mut g = Graph::new();
        let e = t.build(&mut g);
        let d = simplify::display(&mut g, e).unwrap();
        prop_assert!(simplify::equivalent(&mut g, d, e).unwrap());
    }

    #[test]
    fn derivative_matches_central_differences(t in tree(), p in point(), wrt in 0usize..4) {
        let mut g = Graph::new();
        let e = t.build(&mut g);
        let sym = g.symbol_id(NAMES[wrt]);
        let d = kinsym::diff(&mut g, e, sym);
        let h = 1e-5;
        let (mut lo, mut hi) = (p, p);
        lo[wrt] -= h;
        hi[wrt] += h;
        let fd = (value(&g, e, &hi) - value(&g, e, &lo)) / (2.0 * h);
        let exact = value(&g, d, &p);
        // Central differences have O(h²·f''') truncation and O(ε·|f|/h) rounding error: with
        // h = 1e-5 that is ~1e-10·|f'''| + 1e-11·|f|; the 1e-5 relative tolerance is loose on
        // purpose for the steep random functions.
        let scale = 1f64.max(value(&g, e, &p).abs());
        prop_assert!((fd - exact).abs() <= 1e-5 * scale.max(exact.abs()), "fd {fd} vs {exact}");
    }

    #[test]
    fn plain_text_round_trips(t in tree()) {
        let mut g = Graph::new();
        let e = t.build(&mut g);
        let s = simplify::simplify(&mut g, e).unwrap();
        for x in [e, s] {
            let text = print::plain(&g, x);
            let back = parse::parse(&mut g, &text).unwrap();
            prop_assert_eq!(simplify::simplify(&mut g, back).unwrap(), s, "{}", text);
        }
    }
}

#[path = "../benches/fixtures.rs"]
#[allow(dead_code, reason = "shared with the benches, which use more of it")]
mod fixtures;

/// Determinant by Gaussian elimination with partial pivoting (an independent numeric check).
fn numeric_det(mut a: Vec<Vec<f64>>) -> f64 {
    let n = a.len();
    let mut det = 1.0;
    for col in 0..n {
        let pivot = (col..n).max_by(|&i, &j| a[i][col].abs().total_cmp(&a[j][col].abs())).unwrap();
        if pivot != col {
            a.swap(pivot, col);
            det = -det;
        }
        det *= a[col][col];
        let pivot_row = a[col].clone();
        for row in a.iter_mut().skip(col + 1) {
            let f = row[col] / pivot_row[col];
            for (x, p) in row[col..].iter_mut().zip(&pivot_row[col..]) {
                *x -= f * p;
            }
        }
    }
    det
}

#[test]
fn symbolic_minors_stay_polynomial_and_correct() {
    let rows = 6;
    let cols = rows + 1;
    let mut g = Graph::new();
    let laplace = fixtures::minors(&mut g, rows);
    // One sum per column subset (2^7) plus products and entries: a few hundred nodes, where a
    // tree of the Leibniz expansion would have 7·6!·6 ≈ 30 000.
    let size = g.dag_size(&laplace);
    assert!(size < 1000, "DAG of {size} nodes");
    // Berkowitz: O(n⁴) nodes per minor, so growth from n = 3 to n = 6 stays below (6/3)^5.
    let berkowitz = fixtures::minors_berkowitz(&mut g, rows);
    let mut g3 = Graph::new();
    let small = fixtures::minors_berkowitz(&mut g3, 3);
    let (big_size, small_size) = (g.dag_size(&berkowitz), g3.dag_size(&small));
    assert!(big_size < 32 * small_size, "{big_size} vs {small_size}");
    // Values against elimination at a random-looking point.
    let mut b = Bindings::new(&g);
    let value_of = |name: String, k: usize| (name, 0.37 * k as f64 - 1.1 + (k as f64).sin());
    let mut vals = std::collections::BTreeMap::new();
    for j in 0..cols {
        let (n, v) = value_of(format!("q{}", j + 1), j + 1);
        vals.insert(n, v);
    }
    for i in 0..rows {
        for j in 0..cols {
            let (n, v) = value_of(format!("a{i}{j}"), 10 + i * cols + j);
            vals.insert(n, v);
        }
    }
    for (n, v) in &vals {
        if let Some(s) = g.find_symbol(n) {
            b.set(s, *v);
        }
    }
    let symbolic = Tape::new(&g, &laplace).eval(&b);
    let symbolic_b = Tape::new(&g, &berkowitz).eval(&b);
    for (skip, (laplace_value, berkowitz_value)) in symbolic.iter().zip(&symbolic_b).enumerate() {
        let m: Vec<Vec<f64>> = (0..rows)
            .map(|i| {
                (0..cols)
                    .filter(|&j| j != skip)
                    .map(|j| {
                        let angle = vals[&format!("q{}", j + 1)]
                            + vals[&format!("q{}", (j + i) % cols + 1)];
                        let t = if (i + j) % 2 == 0 { angle.cos() } else { angle.sin() };
                        vals[&format!("a{i}{j}")] * t
                    })
                    .collect()
            })
            .collect();
        let expected = numeric_det(m);
        // Both are sums of ~6! products of O(1) terms: 1e-10 relative leaves a wide margin
        // over the ~1e-14 rounding of either evaluation.
        assert!(
            close(*laplace_value, expected, 1e-10),
            "minor {skip}: {laplace_value} vs {expected}"
        );
        assert!(close(*berkowitz_value, expected, 1e-10), "Berkowitz {skip}: {berkowitz_value}");
    }
}
