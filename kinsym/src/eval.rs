//! Floating-point evaluation of expressions: the reference interpreter.
//!
//! A [`Tape`] flattens the DAG below a set of outputs into a list of instructions, once, so
//! that the same expressions can be evaluated at many points cheaply (tests, the numeric
//! solvers and the benches use it as the reference for generated code). Shared subexpressions
//! are evaluated once per point.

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
}

impl Tape {
    /// Compiles the expressions `roots` of `graph`.
    pub fn new(graph: &Graph, roots: &[ExprId]) -> Tape {
        let order = graph.reachable(roots);
        let mut slot = vec![u32::MAX; order.last().map_or(0, |l| l.index() + 1)];
        let mut ops = Vec::with_capacity(order.len());
        let push = |ops: &mut Vec<Op>, op: Op| {
            ops.push(op);
            (ops.len() - 1) as u32
        };
        let mut symbols = Vec::new();
        for id in order {
            let s = match graph.node(id) {
                Node::Const(c) => push(&mut ops, Op::Const(c.to_f64())),
                Node::Sym(sym) => {
                    symbols.push(*sym);
                    push(&mut ops, Op::Sym(sym.index()))
                }
                Node::Add(terms) => {
                    let mut acc = slot[terms[0].index()];
                    for t in &terms[1..] {
                        acc = push(&mut ops, Op::Add(acc, slot[t.index()]));
                    }
                    acc
                }
                Node::Mul(factors) => {
                    let mut acc = slot[factors[0].index()];
                    for f in &factors[1..] {
                        acc = push(&mut ops, Op::Mul(acc, slot[f.index()]));
                    }
                    acc
                }
                Node::Pow(base, n) => push(&mut ops, Op::Powi(slot[base.index()], *n)),
                Node::Func(f, arg) => push(&mut ops, Op::Func(*f, slot[arg.index()])),
            };
            slot[id.index()] = s;
        }
        let outputs = roots.iter().map(|r| slot[r.index()]).collect();
        symbols.sort_unstable();
        Tape { ops, outputs, symbols }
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
}
