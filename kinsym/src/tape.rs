//! Floating-point evaluation of expressions: the reference interpreter.
//!
//! A [`Tape`] flattens the DAG below a set of outputs into a list of instructions, once, so
//! that the same expressions can be evaluated at many points cheaply (tests, the numeric
//! solvers and the benches use it as the reference for generated code). Shared subexpressions
//! are evaluated once per point.
//!
//! Angles are reduced before they are summed: the argument of a sine or cosine that is an
//! integer combination Σ kᵢ·xᵢ + c of symbols (q1 + q2, 2·q3 − q1 + π/2) is evaluated from the
//! symbols reduced to (−π, π] by [`crate::angle::wrap`], which changes nothing mathematically
//! (such a function is 2π-periodic in each xᵢ) but keeps the digits of q2 in q1 + q2 when q1
//! has accumulated many turns. Only those uses are reduced: a symbol anywhere else (the
//! (q − mid)² of joint centering, a prismatic joint's length, sin(q/2)) is read as given.
//! [`Tape::periodic_in`] tells whether a symbol is reduced everywhere it occurs, so that a
//! caller may reduce it too (the numeric laws difference at the reduced angle).

use crate::expr::{ExprId, Func, Graph, Node, SymbolId};

/// Why an expression could not be evaluated.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[non_exhaustive]
pub enum EvalError {
    /// A symbol that occurs in the expression was given no value.
    #[error("no value for symbol '{0}'")]
    Unbound(String),
}

#[derive(Clone, Debug)]
enum Op {
    Const(f64),
    Sym(usize),
    /// A symbol reduced to (−π, π] ([`crate::angle::wrap`]), read only inside trig arguments.
    Wrapped(usize),
    Add(u32, u32),
    Mul(u32, u32),
    Powi(u32, i32),
    Func(Func, u32),
}

/// A straight-line program that evaluates some expressions of a graph.
#[derive(Clone, Debug)]
pub struct Tape {
    ops: Vec<Op>,
    outputs: Vec<u32>,
    symbols: Vec<SymbolId>,
    /// The symbols read unreduced somewhere (sorted).
    raw_symbols: Vec<SymbolId>,
}

/// An integer combination Σ kᵢ·xᵢ of symbols other than π, plus the remaining (constant)
/// terms of the sum: the argument shape of a sine or cosine that the tape reduces.
struct LinearAngle {
    terms: Vec<(SymbolId, i64)>,
    rest: Vec<ExprId>,
}

/// A tape under construction.
#[derive(Default)]
struct Builder {
    ops: Vec<Op>,
    /// Every symbol read, raw or reduced.
    symbols: Vec<SymbolId>,
    /// The symbols read raw.
    raw_symbols: Vec<SymbolId>,
    /// The slot of each reduced symbol, read once.
    wrapped: Vec<(SymbolId, u32)>,
    /// The slot of each reduced argument, shared by its sine and cosine.
    reduced_args: Vec<(ExprId, u32)>,
}

impl Builder {
    fn push(&mut self, op: Op) -> u32 {
        self.ops.push(op);
        (self.ops.len() - 1) as u32
    }

    /// The slot of `sym` reduced to (−π, π].
    fn wrapped(&mut self, sym: SymbolId) -> u32 {
        if let Some(&(_, w)) = self.wrapped.iter().find(|(s, _)| *s == sym) {
            return w;
        }
        self.symbols.push(sym);
        let w = self.push(Op::Wrapped(sym.index()));
        self.wrapped.push((sym, w));
        w
    }

    /// The slot of Σ kᵢ·wrap(xᵢ) + rest for the argument `arg` of shape `angle`; `slot` holds
    /// the slots of the nodes compiled so far (the rest's terms among them).
    fn reduced_argument(&mut self, arg: ExprId, angle: &LinearAngle, slot: &[u32]) -> u32 {
        if let Some(&(_, a)) = self.reduced_args.iter().find(|(e, _)| *e == arg) {
            return a;
        }
        let mut terms = angle.terms.iter().map(|&(sym, k)| {
            let w = self.wrapped(sym);
            if k == 1 {
                w
            } else {
                let kc = self.push(Op::Const(k as f64));
                self.push(Op::Mul(kc, w))
            }
        });
        // `linear_angle` returns at least one symbol term.
        let first = terms.next().unwrap_or(u32::MAX);
        let rest: Vec<u32> = terms.collect();
        let mut acc = first;
        for t in rest.into_iter().chain(angle.rest.iter().map(|t| slot[t.index()])) {
            acc = self.push(Op::Add(acc, t));
        }
        self.reduced_args.push((arg, acc));
        acc
    }
}

/// `arg` as Σ kᵢ·xᵢ + (constants and multiples of π), with integer kᵢ; `None` for any other
/// shape (a product of symbols, q/2, a function) and for an argument without symbols.
fn linear_angle(graph: &Graph, arg: ExprId) -> Option<LinearAngle> {
    let terms: Vec<ExprId> = match graph.node(arg) {
        Node::Add(t) => t.to_vec(),
        _ => vec![arg],
    };
    let mut angle = LinearAngle { terms: Vec::new(), rest: Vec::new() };
    for t in terms {
        let (sym, k) = match graph.node(t) {
            Node::Const(_) => (SymbolId::PI, None),
            Node::Sym(s) => (*s, Some(1)),
            Node::Mul(f) if f.len() == 2 => match (graph.node(f[0]), graph.node(f[1])) {
                (Node::Const(k), Node::Sym(s)) => (*s, k.to_i64()),
                _ => return None,
            },
            _ => return None,
        };
        match k {
            // Constants and any multiple of π are offsets, evaluated as they are.
            _ if sym == SymbolId::PI => angle.rest.push(t),
            Some(k) => angle.terms.push((sym, k)),
            None => return None,
        }
    }
    (!angle.terms.is_empty()).then_some(angle)
}

impl Tape {
    /// Compiles the expressions `roots` of `graph`.
    pub fn new(graph: &Graph, roots: &[ExprId]) -> Tape {
        let order = graph.reachable(roots);
        let len = order.last().map_or(0, |l| l.index() + 1);
        // The sines and cosines whose argument is evaluated from reduced symbols; their
        // argument node itself is needed only if something else uses it.
        let mut reduced: Vec<Option<LinearAngle>> = (0..len).map(|_| None).collect();
        for &id in &order {
            if let Node::Func(Func::Sin | Func::Cos, arg) = graph.node(id) {
                reduced[id.index()] = linear_angle(graph, *arg);
            }
        }
        let mut needed = vec![false; len];
        for r in roots {
            needed[r.index()] = true;
        }
        for &id in order.iter().rev() {
            if !needed[id.index()] {
                continue;
            }
            match &reduced[id.index()] {
                Some(angle) => angle.rest.iter().for_each(|t| needed[t.index()] = true),
                None => graph.node(id).children().iter().for_each(|c| needed[c.index()] = true),
            }
        }
        let mut slot = vec![u32::MAX; len];
        let mut b = Builder::default();
        for id in order.into_iter().filter(|id| needed[id.index()]) {
            let s = match graph.node(id) {
                Node::Const(c) => b.push(Op::Const(c.to_f64())),
                Node::Sym(sym) => {
                    b.symbols.push(*sym);
                    b.raw_symbols.push(*sym);
                    b.push(Op::Sym(sym.index()))
                }
                Node::Add(terms) => {
                    let mut acc = slot[terms[0].index()];
                    for t in &terms[1..] {
                        acc = b.push(Op::Add(acc, slot[t.index()]));
                    }
                    acc
                }
                Node::Mul(factors) => {
                    let mut acc = slot[factors[0].index()];
                    for f in &factors[1..] {
                        acc = b.push(Op::Mul(acc, slot[f.index()]));
                    }
                    acc
                }
                Node::Pow(base, n) => b.push(Op::Powi(slot[base.index()], *n)),
                Node::Func(f, arg) => {
                    let a = match &reduced[id.index()] {
                        Some(angle) => b.reduced_argument(*arg, angle, &slot),
                        None => slot[arg.index()],
                    };
                    b.push(Op::Func(*f, a))
                }
            };
            slot[id.index()] = s;
        }
        let outputs = roots.iter().map(|r| slot[r.index()]).collect();
        let Builder { ops, mut symbols, mut raw_symbols, .. } = b;
        symbols.sort_unstable();
        symbols.dedup();
        raw_symbols.sort_unstable();
        Tape { ops, outputs, symbols, raw_symbols }
    }

    /// Whether the outputs are 2π-periodic in `sym` because it occurs only in reduced sine and
    /// cosine arguments (see the module documentation), so that a caller may reduce its value
    /// with [`crate::angle::wrap`] without changing any output; true for a symbol the outputs
    /// do not depend on.
    pub fn periodic_in(&self, sym: SymbolId) -> bool {
        self.raw_symbols.binary_search(&sym).is_err()
    }

    /// The symbols the outputs depend on.
    pub fn symbols(&self) -> &[SymbolId] {
        &self.symbols
    }

    /// The number of instructions.
    pub fn len(&self) -> usize {
        self.ops.len()
    }

    /// Whether the tape has no instruction.
    pub fn is_empty(&self) -> bool {
        self.ops.is_empty()
    }

    /// Evaluates the outputs with `values[s.index()]` as the value of symbol `s` (see
    /// [`Bindings`]), writing them to `out`, which must have one entry per output.
    pub fn eval_into(&self, values: &[f64], scratch: &mut Vec<f64>, out: &mut [f64]) {
        scratch.clear();
        scratch.reserve(self.ops.len());
        for op in &self.ops {
            let v = match *op {
                Op::Const(c) => c,
                Op::Sym(s) => values.get(s).copied().unwrap_or(f64::NAN),
                Op::Wrapped(s) => crate::angle::wrap(values.get(s).copied().unwrap_or(f64::NAN)),
                Op::Add(a, b) => scratch[a as usize] + scratch[b as usize],
                Op::Mul(a, b) => scratch[a as usize] * scratch[b as usize],
                Op::Powi(a, n) => scratch[a as usize].powi(n),
                Op::Func(f, a) => f.apply(scratch[a as usize]),
            };
            scratch.push(v);
        }
        for (o, &slot) in out.iter_mut().zip(&self.outputs) {
            *o = scratch[slot as usize];
        }
    }

    /// Evaluates the outputs at the given bindings.
    pub fn eval(&self, bindings: &Bindings) -> Vec<f64> {
        let mut out = vec![0.0; self.outputs.len()];
        let mut scratch = Vec::new();
        self.eval_into(&bindings.values, &mut scratch, &mut out);
        out
    }
}

/// Values of the symbols of one graph, indexed by symbol; `pi` is bound to π.
#[derive(Clone, Debug)]
pub struct Bindings {
    values: Vec<f64>,
}

impl Bindings {
    /// Bindings for `graph` with only `pi` bound.
    pub fn new(graph: &Graph) -> Bindings {
        let mut values = vec![f64::NAN; graph.symbol_count()];
        values[SymbolId::PI.index()] = std::f64::consts::PI;
        Bindings { values }
    }

    /// `count` deterministic pseudo-random bindings of `symbols` (π excepted), every value in
    /// [0.3, 2.3), away from 0 and from ±π: the sample points at which the derivation tests
    /// whether a quantity vanishes identically and the kinematics compares forms of J.
    pub fn samples(graph: &Graph, symbols: &[SymbolId], count: usize) -> Vec<Bindings> {
        // A fixed linear congruential sequence: reproducible pseudo-random values.
        let mut state: u64 = 0x853c_49e6_748f_ea9b;
        let mut next = move || {
            state = state
                .wrapping_mul(6_364_136_223_846_793_005)
                .wrapping_add(1_442_695_040_888_963_407);
            (state >> 11) as f64 / (1u64 << 53) as f64
        };
        (0..count)
            .map(|_| {
                let mut bindings = Bindings::new(graph);
                for &sym in symbols {
                    if sym != SymbolId::PI {
                        bindings.set(sym, 0.3 + 2.0 * next());
                    }
                }
                bindings
            })
            .collect()
    }

    /// Binds a symbol.
    pub fn set(&mut self, sym: SymbolId, value: f64) {
        if sym.index() >= self.values.len() {
            self.values.resize(sym.index() + 1, f64::NAN);
        }
        self.values[sym.index()] = value;
    }

    /// Binds a symbol, consuming and returning the bindings.
    #[must_use]
    pub fn with(mut self, sym: SymbolId, value: f64) -> Bindings {
        self.set(sym, value);
        self
    }

    /// The value bound to `sym` (NaN when unbound).
    pub fn get(&self, sym: SymbolId) -> f64 {
        self.values.get(sym.index()).copied().unwrap_or(f64::NAN)
    }

    /// The values, indexed by symbol.
    pub fn values(&self) -> &[f64] {
        &self.values
    }
}

/// Evaluates one expression with symbols bound by name; every symbol in it must be bound.
pub fn evaluate(graph: &Graph, e: ExprId, values: &[(&str, f64)]) -> Result<f64, EvalError> {
    let tape = Tape::new(graph, &[e]);
    let mut bindings = Bindings::new(graph);
    for &(name, v) in values {
        if let Some(sym) = graph.find_symbol(name) {
            bindings.set(sym, v);
        }
    }
    for &sym in tape.symbols() {
        if bindings.get(sym).is_nan() && !values.iter().any(|(n, _)| *n == graph.symbol_name(sym)) {
            return Err(EvalError::Unbound(graph.symbol_name(sym).to_owned()));
        }
    }
    Ok(tape.eval(&bindings)[0])
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn evaluates_shared_subexpressions() {
        let mut g = Graph::new();
        let x = g.symbol("x");
        let s = g.sin(x);
        let s2 = g.pow(s, 2).unwrap();
        let e = g.add(&[s2, s]);
        let v = evaluate(&g, e, &[("x", 0.5)]).unwrap();
        assert!((v - (0.5f64.sin().powi(2) + 0.5f64.sin())).abs() < 1e-15);
        assert_eq!(evaluate(&g, e, &[]), Err(EvalError::Unbound("x".into())));
        let p = g.pi();
        let c = g.cos(p);
        assert!((evaluate(&g, c, &[]).unwrap() + 1.0).abs() < 1e-15);
    }

    /// sin(q1 + q2)·cos(2q1 − q2 + π/2) does not lose q2 when q1 has made 1e8, 1e12 or 1e20/2π
    /// turns: the value equals the one at q1 reduced by hand (60 digits), to rounding.
    #[test]
    fn angles_are_reduced_before_they_are_summed() {
        let mut g = Graph::new();
        let e = crate::parse::parse(&mut g, "sin(q1 + q2) * cos(2*q1 - q2 + pi/2) + q2").unwrap();
        let tape = Tape::new(&g, &[e]);
        let (q1, q2) = (g.find_symbol("q1").unwrap(), g.find_symbol("q2").unwrap());
        let at = |a: f64| tape.eval(&Bindings::new(&g).with(q1, a).with(q2, 0.7))[0];
        for (x, reduced) in crate::angle::REDUCED_BY_HAND {
            let (v, expected) = (at(x), at(reduced));
            assert!(
                (v - expected).abs() <= 1e-15 * expected.abs(),
                "q1 = {x:e}: {v} vs {expected}"
            );
        }
        assert!(tape.periodic_in(q1), "q1 occurs only in reduced arguments");
        assert!(!tape.periodic_in(q2), "q2 also occurs outside them");
    }

    /// Only integer combinations are reduced: sin(q/2) and (q − 1)² are not 2π-periodic.
    #[test]
    fn non_periodic_uses_are_read_as_given() {
        let mut g = Graph::new();
        for text in ["sin(q1/2)", "(q1 - 1)^2 + sin(q1)", "sin(q1*q2)"] {
            let e = crate::parse::parse(&mut g, text).unwrap();
            let tape = Tape::new(&g, &[e]);
            let q1 = g.find_symbol("q1").unwrap();
            assert!(!tape.periodic_in(q1), "{text}");
            let direct = |x: f64| match text {
                "sin(q1/2)" => (x / 2.0).sin(),
                "(q1 - 1)^2 + sin(q1)" => (x - 1.0).powi(2) + x.sin(),
                _ => (x * 0.3).sin(),
            };
            let q2 = g.symbol_id("q2");
            let v = tape.eval(&Bindings::new(&g).with(q1, 7.5).with(q2, 0.3))[0];
            assert!((v - direct(7.5)).abs() < 1e-14, "{text}: {v}");
        }
    }
}
