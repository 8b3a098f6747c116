//! The arena and its smart constructors.
//!
//! Each constructor canonicalises its node before the memo lookup, so shape invariants hold by
//! construction (see [`Node`]). Canonicalisation here is deliberately cheap and local: it never
//! expands products of sums and knows nothing of trigonometric identities.

use rustc_hash::FxHashMap;

use super::{ExprError, ExprId, Func, Node, SymbolId};
use crate::number::Rational;

/// An arena of hash-consed expression nodes and the table of symbol names.
#[derive(Clone)]
pub struct Graph {
    nodes: Vec<Node>,
    memo: FxHashMap<Node, ExprId>,
    symbols: Vec<String>,
    symbol_memo: FxHashMap<String, SymbolId>,
    /// Derivatives already computed, keyed by (expression, variable); see [`crate::diff`].
    pub(crate) diff_memo: FxHashMap<(ExprId, SymbolId), ExprId>,
    /// Normal forms already computed; see [`crate::simplify`].
    pub(crate) simplify_memo: FxHashMap<ExprId, ExprId>,
}

impl Default for Graph {
    fn default() -> Self {
        let mut graph = Graph {
            nodes: Vec::new(),
            memo: FxHashMap::default(),
            symbols: Vec::new(),
            symbol_memo: FxHashMap::default(),
            diff_memo: FxHashMap::default(),
            simplify_memo: FxHashMap::default(),
        };
        let pi = graph.symbol_id("pi");
        debug_assert_eq!(pi, SymbolId::PI);
        graph
    }
}

impl std::fmt::Debug for Graph {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "Graph({} nodes, {} symbols)", self.nodes.len(), self.symbols.len())
    }
}

impl Graph {
    /// An empty graph (holding only the reserved symbol `pi`).
    pub fn new() -> Graph {
        Graph::default()
    }

    /// The number of nodes in the arena.
    pub fn len(&self) -> usize {
        self.nodes.len()
    }

    /// Whether the arena holds no node.
    pub fn is_empty(&self) -> bool {
        self.nodes.is_empty()
    }

    /// The node behind an id.
    pub fn node(&self, id: ExprId) -> &Node {
        &self.nodes[id.index()]
    }

    /// The name of a symbol.
    pub fn symbol_name(&self, sym: SymbolId) -> &str {
        &self.symbols[sym.index()]
    }

    /// The number of interned symbols (including `pi`).
    pub fn symbol_count(&self) -> usize {
        self.symbols.len()
    }

    /// The symbol with this name, if it has been interned.
    pub fn find_symbol(&self, name: &str) -> Option<SymbolId> {
        self.symbol_memo.get(name).copied()
    }

    /// Interns a symbol name.
    pub fn symbol_id(&mut self, name: &str) -> SymbolId {
        if let Some(&id) = self.symbol_memo.get(name) {
            return id;
        }
        // 2³² names would take far more memory than any machine has before this could fail.
        #[allow(clippy::expect_used, reason = "unreachable before memory runs out")]
        let id = SymbolId(u32::try_from(self.symbols.len()).expect("symbol table overflow"));
        self.symbols.push(name.to_owned());
        self.symbol_memo.insert(name.to_owned(), id);
        id
    }

    /// The expression for a symbol, interning its name.
    #[must_use]
    pub fn symbol(&mut self, name: &str) -> ExprId {
        let sym = self.symbol_id(name);
        self.sym(sym)
    }

    /// The expression for an interned symbol.
    #[must_use]
    pub fn sym(&mut self, sym: SymbolId) -> ExprId {
        self.intern(Node::Sym(sym))
    }

    /// The constant π.
    #[must_use]
    pub fn pi(&mut self) -> ExprId {
        self.sym(SymbolId::PI)
    }

    /// An exact constant.
    #[must_use]
    pub fn constant(&mut self, value: Rational) -> ExprId {
        self.intern(Node::Const(value))
    }

    /// The integer constant `n`.
    #[must_use]
    pub fn int(&mut self, n: i64) -> ExprId {
        self.constant(Rational::int(n))
    }

    /// The constant value of a node, if it is a constant.
    pub fn as_const(&self, id: ExprId) -> Option<&Rational> {
        match self.node(id) {
            Node::Const(c) => Some(c),
            _ => None,
        }
    }

    /// The symbol of a node, if it is a symbol.
    pub fn as_sym(&self, id: ExprId) -> Option<SymbolId> {
        match self.node(id) {
            Node::Sym(s) => Some(*s),
            _ => None,
        }
    }

    /// Inserts an already canonical node, or finds its twin.
    fn intern(&mut self, node: Node) -> ExprId {
        if let Some(&id) = self.memo.get(&node) {
            return id;
        }
        debug_assert!(
            node.children().iter().all(|c| c.index() < self.nodes.len()),
            "child after parent in {node:?}"
        );
        // 2³² nodes of at least 24 bytes each would exhaust memory before this could fail.
        #[allow(clippy::expect_used, reason = "unreachable before memory runs out")]
        let id = ExprId(u32::try_from(self.nodes.len()).expect("expression arena overflow"));
        self.nodes.push(node.clone());
        self.memo.insert(node, id);
        id
    }

    /// Splits a term into its constant coefficient and the rest (`3·x·y` → `(3, x·y)`).
    pub fn split_coefficient(&mut self, id: ExprId) -> (Rational, ExprId) {
        match self.node(id) {
            Node::Const(c) => (c.clone(), self.int(1)),
            Node::Mul(factors) => match self.node(factors[0]) {
                Node::Const(c) => {
                    let c = c.clone();
                    let rest: Vec<ExprId> = factors[1..].to_vec();
                    let rest =
                        if rest.len() == 1 { rest[0] } else { self.intern(Node::Mul(rest.into())) };
                    (c, rest)
                }
                _ => (Rational::ONE, id),
            },
            _ => (Rational::ONE, id),
        }
    }

    /// Splits a factor into base and integer exponent (`x^3` → `(x, 3)`).
    fn split_power(&self, id: ExprId) -> (ExprId, i32) {
        match self.node(id) {
            Node::Pow(base, exp) => (*base, *exp),
            _ => (id, 1),
        }
    }

    /// The sum of `terms` (0 for none).
    #[must_use]
    pub fn add(&mut self, terms: &[ExprId]) -> ExprId {
        let mut flat = Vec::with_capacity(terms.len());
        for &t in terms {
            match self.node(t) {
                Node::Add(inner) => flat.extend_from_slice(inner),
                _ => flat.push(t),
            }
        }
        let mut constant = Rational::ZERO;
        let mut collected: Vec<(ExprId, Rational)> = Vec::with_capacity(flat.len());
        for t in flat {
            if let Node::Const(c) = self.node(t) {
                constant = constant.add(c);
                continue;
            }
            let (coef, rest) = self.split_coefficient(t);
            collected.push((rest, coef));
        }
        collected.sort_by_key(|(rest, _)| *rest);
        let mut out: Vec<ExprId> = Vec::with_capacity(collected.len() + 1);
        let mut i = 0;
        while i < collected.len() {
            let rest = collected[i].0;
            let mut coef = collected[i].1.clone();
            let mut j = i + 1;
            while j < collected.len() && collected[j].0 == rest {
                coef = coef.add(&collected[j].1);
                j += 1;
            }
            if !coef.is_zero() {
                out.push(self.scale(coef, rest));
            }
            i = j;
        }
        if !constant.is_zero() {
            out.push(self.constant(constant));
        }
        match out.len() {
            0 => self.int(0),
            1 => out[0],
            _ => {
                out.sort_unstable();
                self.intern(Node::Add(out.into()))
            }
        }
    }

    /// `coef · rest` where `rest` has no constant factor.
    fn scale(&mut self, coef: Rational, rest: ExprId) -> ExprId {
        if coef.is_one() {
            return rest;
        }
        let c = self.constant(coef);
        let mut factors = vec![c];
        match self.node(rest) {
            Node::Mul(inner) => factors.extend_from_slice(inner),
            _ => factors.push(rest),
        }
        self.intern(Node::Mul(factors.into()))
    }

    /// The product of `factors` (1 for none).
    #[must_use]
    pub fn mul(&mut self, factors: &[ExprId]) -> ExprId {
        let mut constant = Rational::ONE;
        let mut powers: Vec<(ExprId, i64)> = Vec::with_capacity(factors.len());
        let mut stack: Vec<ExprId> = factors.iter().rev().copied().collect();
        while let Some(f) = stack.pop() {
            match self.node(f) {
                Node::Const(c) => constant = constant.mul(c),
                Node::Mul(inner) => stack.extend(inner.iter().rev()),
                _ => {
                    let (base, exp) = self.split_power(f);
                    powers.push((base, exp as i64));
                }
            }
        }
        if constant.is_zero() {
            return self.int(0);
        }
        powers.sort_by_key(|(base, _)| *base);
        let mut out: Vec<ExprId> = Vec::with_capacity(powers.len() + 1);
        let mut i = 0;
        while i < powers.len() {
            let base = powers[i].0;
            let mut exp = powers[i].1;
            let mut j = i + 1;
            while j < powers.len() && powers[j].0 == base {
                exp += powers[j].1;
                j += 1;
            }
            // Exponents of collected powers come from i32 values; a sum that leaves the range
            // saturates, which only happens for absurd inputs and stays a valid expression.
            let exp = exp.clamp(i32::MIN as i64 + 1, i32::MAX as i64) as i32;
            if exp != 0 {
                out.push(self.pow_node(base, exp));
            }
            i = j;
        }
        match (constant.is_one(), out.len()) {
            (_, 0) => self.constant(constant),
            (true, 1) => out[0],
            (true, _) => self.intern(Node::Mul(out.into())),
            (false, _) => {
                let c = self.constant(constant);
                out.insert(0, c);
                self.intern(Node::Mul(out.into()))
            }
        }
    }

    /// A power of a base that is already known not to be a constant, product or power.
    fn pow_node(&mut self, base: ExprId, exp: i32) -> ExprId {
        match exp {
            0 => self.int(1),
            1 => base,
            _ => self.intern(Node::Pow(base, exp)),
        }
    }

    /// `base^exp` for an integer exponent. Fails on a negative power of an exact zero.
    pub fn pow(&mut self, base: ExprId, exp: i32) -> Result<ExprId, ExprError> {
        if exp == 0 {
            return Ok(self.int(1));
        }
        if exp == 1 {
            return Ok(base);
        }
        match self.node(base).clone() {
            Node::Const(c) => {
                let value = c.pow(exp).ok_or(ExprError::DivisionByZero)?;
                Ok(self.constant(value))
            }
            Node::Pow(inner, e) => {
                let e = e.checked_mul(exp).ok_or(ExprError::ExponentOverflow)?;
                Ok(self.pow_node(inner, e))
            }
            Node::Mul(factors) => {
                let powered =
                    factors.iter().map(|&f| self.pow(f, exp)).collect::<Result<Vec<_>, _>>()?;
                Ok(self.mul(&powered))
            }
            _ => Ok(self.pow_node(base, exp)),
        }
    }

    /// `a / b`. Fails when `b` is exactly zero.
    pub fn div(&mut self, a: ExprId, b: ExprId) -> Result<ExprId, ExprError> {
        let inv = self.pow(b, -1)?;
        Ok(self.mul(&[a, inv]))
    }

    /// `-a`.
    #[must_use]
    pub fn neg(&mut self, a: ExprId) -> ExprId {
        let m = self.int(-1);
        self.mul(&[m, a])
    }

    /// `a - b`.
    #[must_use]
    pub fn sub(&mut self, a: ExprId, b: ExprId) -> ExprId {
        let nb = self.neg(b);
        self.add(&[a, nb])
    }

    /// `c · a` for a rational constant `c`.
    #[must_use]
    pub fn scale_by(&mut self, c: Rational, a: ExprId) -> ExprId {
        let k = self.constant(c);
        self.mul(&[k, a])
    }

    /// `f(arg)`, folding the cases with an exact rational value (`sin 0`, `sqrt 9/4`, `abs -2`).
    #[must_use]
    pub fn func(&mut self, f: Func, arg: ExprId) -> ExprId {
        if let Some(c) = self.as_const(arg) {
            let folded = match f {
                Func::Sin if c.is_zero() => Some(Rational::ZERO),
                Func::Cos | Func::Exp if c.is_zero() => Some(Rational::ONE),
                Func::Ln if c.is_one() => Some(Rational::ZERO),
                Func::Sqrt => c.sqrt_exact(),
                Func::Abs => Some(c.abs()),
                Func::Sign => Some(Rational::int(if c.is_zero() {
                    0
                } else if c.is_negative() {
                    -1
                } else {
                    1
                })),
                _ => None,
            };
            if let Some(value) = folded {
                return self.constant(value);
            }
        }
        self.intern(Node::Func(f, arg))
    }

    /// `sin(a)`.
    #[must_use]
    pub fn sin(&mut self, a: ExprId) -> ExprId {
        self.func(Func::Sin, a)
    }

    /// `cos(a)`.
    #[must_use]
    pub fn cos(&mut self, a: ExprId) -> ExprId {
        self.func(Func::Cos, a)
    }

    /// `sqrt(a)`.
    #[must_use]
    pub fn sqrt(&mut self, a: ExprId) -> ExprId {
        self.func(Func::Sqrt, a)
    }

    /// The ids reachable from `roots` (each once), in increasing order: children first.
    pub fn reachable(&self, roots: &[ExprId]) -> Vec<ExprId> {
        let Some(max) = roots.iter().max() else {
            return Vec::new();
        };
        let mut seen = vec![false; max.index() + 1];
        let mut stack: Vec<ExprId> = roots.to_vec();
        while let Some(id) = stack.pop() {
            if std::mem::replace(&mut seen[id.index()], true) {
                continue;
            }
            stack.extend(self.node(id).children());
        }
        seen.iter().enumerate().filter(|(_, s)| **s).map(|(i, _)| ExprId(i as u32)).collect()
    }

    /// The number of distinct nodes reachable from `roots` (the size of the DAG).
    pub fn dag_size(&self, roots: &[ExprId]) -> usize {
        self.reachable(roots).len()
    }

    /// The symbols that occur in the expressions reachable from `roots`, in id order.
    pub fn free_symbols(&self, roots: &[ExprId]) -> Vec<SymbolId> {
        let mut syms: Vec<SymbolId> =
            self.reachable(roots).into_iter().filter_map(|id| self.as_sym(id)).collect();
        syms.sort_unstable();
        syms
    }

    /// Replaces symbols by expressions everywhere below `root` (one forward pass).
    #[must_use]
    pub fn substitute(&mut self, root: ExprId, map: &[(SymbolId, ExprId)]) -> ExprId {
        let order = self.reachable(&[root]);
        let mut image: FxHashMap<ExprId, ExprId> = FxHashMap::default();
        for id in order {
            let new = match self.node(id).clone() {
                Node::Const(_) => id,
                Node::Sym(s) => map.iter().find(|(k, _)| *k == s).map_or(id, |(_, v)| *v),
                Node::Add(terms) => {
                    let t: Vec<ExprId> = terms.iter().map(|c| image[c]).collect();
                    self.add(&t)
                }
                Node::Mul(factors) => {
                    let t: Vec<ExprId> = factors.iter().map(|c| image[c]).collect();
                    self.mul(&t)
                }
                // A substitution can turn a base into zero; the power then stays as written
                // rather than failing, and evaluation reports the pole.
                Node::Pow(base, exp) => {
                    let b = image[&base];
                    self.pow(b, exp).unwrap_or_else(|_| self.intern(Node::Pow(b, exp)))
                }
                Node::Func(f, arg) => {
                    let a = image[&arg];
                    self.func(f, a)
                }
            };
            image.insert(id, new);
        }
        image[&root]
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn hash_consing_gives_equal_ids() {
        let mut g = Graph::new();
        let (x, y) = (g.symbol("x"), g.symbol("y"));
        let a = g.add(&[x, y]);
        let b = g.add(&[y, x]);
        assert_eq!(a, b);
        let xy = g.mul(&[x, y]);
        let yx = g.mul(&[y, x]);
        assert_eq!(xy, yx);
    }

    #[test]
    fn like_terms_and_powers_collect() {
        let mut g = Graph::new();
        let (x, y) = (g.symbol("x"), g.symbol("y"));
        let two = g.int(2);
        let three = g.int(3);
        let xy = g.mul(&[x, y]);
        let t1 = g.mul(&[two, xy]);
        let t2 = g.mul(&[three, y, x]);
        let sum = g.add(&[t1, t2]);
        let five = g.int(5);
        assert_eq!(sum, g.mul(&[five, x, y]));
        let zero = g.sub(sum, sum);
        assert_eq!(g.as_const(zero), Some(&Rational::ZERO));
        let xx = g.mul(&[x, x, x]);
        assert_eq!(xx, g.pow(x, 3).unwrap());
        let inv = g.pow(x, -1).unwrap();
        assert_eq!(g.mul(&[xx, inv]), g.pow(x, 2).unwrap());
    }

    #[test]
    fn division_by_exact_zero_is_an_error() {
        let mut g = Graph::new();
        let x = g.symbol("x");
        let zero = g.int(0);
        assert_eq!(g.div(x, zero), Err(ExprError::DivisionByZero));
        let zero_again = g.sub(x, x);
        assert_eq!(g.pow(zero_again, -2), Err(ExprError::DivisionByZero));
    }

    #[test]
    fn powers_of_products_distribute() {
        let mut g = Graph::new();
        let (x, y) = (g.symbol("x"), g.symbol("y"));
        let two = g.int(2);
        let p = g.mul(&[two, x, y]);
        let sq = g.pow(p, 2).unwrap();
        let four = g.int(4);
        let x2 = g.pow(x, 2).unwrap();
        let y2 = g.pow(y, 2).unwrap();
        assert_eq!(sq, g.mul(&[four, x2, y2]));
    }
}
