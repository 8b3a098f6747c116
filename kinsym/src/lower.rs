//! From expressions to a straight-line program: the input of code generation.
//!
//! The hash-consed DAG already shares structurally equal subexpressions; lowering keeps that
//! sharing (every node becomes at most one instruction) and adds what a fast kernel needs:
//! - one `sin_cos` per joint angle, and sines and cosines of angle sums and multiples computed
//!   from them by the addition formulas (memoised per angle, so `sin(q1+q2)` is built once and
//!   reused by `sin(q1+q2+q3)`);
//! - constants folded, including functions of constants and `sin`/`cos` of constant offsets;
//! - identities folded where operands become equal only once lowered (two DAG nodes for one
//!   value): x − x and x + (−x) to 0, x·0, x·1, x + (−y) as x − y, x − (−y) as x + y,
//!   (−x)·(−y) as x·y, −(−x) as x, and terms on both sides of a sum cancelled — as in real
//!   arithmetic (x − x is 0 even where x would overflow), so emitted code has no `x - x`;
//! - `a + (−1)·b` as a subtraction and `(−1)·a` as a negation, `x²` as a product, negative
//!   powers as one division;
//! - an op counter ([`OpCount`]) that reports the program's cost.
//!
//! The program is in SSA form: instruction i defines slot i (a `sin_cos` defines its sine; the
//! next slot is its cosine). Outputs name slots or constants.

use rustc_hash::FxHashMap;

use crate::expr::{ExprId, Func, Graph, Node, SymbolId};
use crate::number::Rational;

/// An operand: a slot of the program or a constant.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Operand {
    /// The value defined by instruction `i`.
    Slot(u32),
    /// A constant.
    Const(f64),
}

/// One instruction; instruction `i` defines slot `i`.
#[derive(Clone, Debug, PartialEq)]
pub enum Instr {
    /// Element `index` of input array `array`.
    Input {
        /// Which input array.
        array: usize,
        /// The element.
        index: usize,
    },
    /// `sin` of the operand; the following instruction is always the matching [`Instr::Cos`].
    SinCos(Operand),
    /// The cosine half of the preceding `SinCos`.
    Cos,
    /// `a + b`.
    Add(Operand, Operand),
    /// `a − b`.
    Sub(Operand, Operand),
    /// `a · b`.
    Mul(Operand, Operand),
    /// `a / b`.
    Div(Operand, Operand),
    /// `−a`.
    Neg(Operand),
    /// Another elementary function.
    Func(Func, Operand),
}

/// A named input array, such as `q` (n entries) or `xdot` (m entries).
#[derive(Clone, Debug, PartialEq)]
pub struct Input {
    /// The Rust name of the array.
    pub name: String,
    /// The symbols of its entries, in order.
    pub symbols: Vec<SymbolId>,
}

/// A straight-line program computing named outputs from input arrays.
#[derive(Clone, Debug, PartialEq)]
pub struct Program {
    /// The input arrays.
    pub inputs: Vec<Input>,
    /// The instructions; instruction i defines slot i.
    pub instrs: Vec<Instr>,
    /// A readable name for some slots (`q1`, `s1`, `c12` for cos(q1+q2)).
    pub names: Vec<Option<String>>,
    /// The outputs, in order.
    pub outputs: Vec<Operand>,
}

/// The cost of a program.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct OpCount {
    /// Additions and subtractions.
    pub adds: usize,
    /// Multiplications.
    pub muls: usize,
    /// Divisions.
    pub divs: usize,
    /// Negations.
    pub negs: usize,
    /// `sin_cos` calls.
    pub sin_cos: usize,
    /// Square roots and other elementary functions.
    pub funcs: usize,
}

impl OpCount {
    /// Arithmetic operations (adds, muls, divs, negations).
    pub fn arithmetic(&self) -> usize {
        self.adds + self.muls + self.divs + self.negs
    }
}

impl std::fmt::Display for OpCount {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "{} sin_cos, {} add/sub, {} mul, {} div, {} neg, {} other functions ({} arithmetic ops)",
            self.sin_cos,
            self.adds,
            self.muls,
            self.divs,
            self.negs,
            self.funcs,
            self.arithmetic()
        )
    }
}

impl Program {
    /// Counts the operations.
    pub fn op_count(&self) -> OpCount {
        let mut c = OpCount::default();
        for i in &self.instrs {
            match i {
                Instr::Input { .. } | Instr::Cos => {}
                Instr::SinCos(_) => c.sin_cos += 1,
                Instr::Add(..) | Instr::Sub(..) => c.adds += 1,
                Instr::Mul(..) => c.muls += 1,
                Instr::Div(..) => c.divs += 1,
                Instr::Neg(_) => c.negs += 1,
                Instr::Func(..) => c.funcs += 1,
            }
        }
        c
    }

    /// Runs the program (the reference for generated code in tests).
    pub fn run(&self, inputs: &[&[f64]]) -> Vec<f64> {
        let mut slots: Vec<f64> = Vec::with_capacity(self.instrs.len());
        let get = |slots: &[f64], o: Operand| match o {
            Operand::Slot(s) => slots[s as usize],
            Operand::Const(c) => c,
        };
        for instr in &self.instrs {
            let v = match *instr {
                Instr::Input { array, index } => inputs[array][index],
                Instr::SinCos(a) => get(&slots, a).sin(),
                Instr::Cos => match self.instrs[slots.len() - 1] {
                    Instr::SinCos(a) => get(&slots, a).cos(),
                    _ => f64::NAN,
                },
                Instr::Add(a, b) => get(&slots, a) + get(&slots, b),
                Instr::Sub(a, b) => get(&slots, a) - get(&slots, b),
                Instr::Mul(a, b) => get(&slots, a) * get(&slots, b),
                Instr::Div(a, b) => get(&slots, a) / get(&slots, b),
                Instr::Neg(a) => -get(&slots, a),
                Instr::Func(f, a) => f.apply(get(&slots, a)),
            };
            slots.push(v);
        }
        self.outputs.iter().map(|&o| get(&slots, o)).collect()
    }

    /// How many times each slot is read (by instructions and outputs).
    pub fn uses(&self) -> Vec<usize> {
        let mut uses = vec![0; self.instrs.len()];
        let mut mark = |o: &Operand| {
            if let Operand::Slot(s) = o {
                uses[*s as usize] += 1;
            }
        };
        for i in &self.instrs {
            match i {
                Instr::Input { .. } | Instr::Cos => {}
                Instr::SinCos(a) | Instr::Neg(a) | Instr::Func(_, a) => mark(a),
                Instr::Add(a, b) | Instr::Sub(a, b) | Instr::Mul(a, b) | Instr::Div(a, b) => {
                    mark(a);
                    mark(b);
                }
            }
        }
        for o in &self.outputs {
            mark(o);
        }
        uses
    }
}

/// An angle as an integer combination of input symbols plus a constant offset.
type Angle = (Vec<(SymbolId, i64)>, Rational);

/// Lowering state.
struct Lower<'g> {
    graph: &'g Graph,
    program: Program,
    input_of: FxHashMap<SymbolId, (usize, usize)>,
    value: FxHashMap<ExprId, Operand>,
    /// The lowered value of each input symbol.
    symbol_value: FxHashMap<SymbolId, Operand>,
    /// (sin, cos) of angles built so far.
    trig: FxHashMap<Vec<(SymbolId, i64)>, (Operand, Operand)>,
    /// Memo of binary instructions, so the addition formulas share their products.
    memo: FxHashMap<(u8, OperandKey, OperandKey), Operand>,
}

/// A hashable operand (constants by bit pattern).
#[derive(Clone, Copy, PartialEq, Eq, Hash)]
enum OperandKey {
    Slot(u32),
    Const(u64),
}

fn key(o: Operand) -> OperandKey {
    match o {
        Operand::Slot(s) => OperandKey::Slot(s),
        Operand::Const(c) => OperandKey::Const(c.to_bits()),
    }
}

/// Lowers `outputs` of `graph` to a program reading the given input arrays (name and symbols).
/// Every symbol the outputs use must be an input entry or `pi`.
pub fn lower(graph: &Graph, inputs: Vec<Input>, outputs: &[ExprId]) -> Result<Program, LowerError> {
    lower_with_lets(graph, inputs, &[], outputs)
}

/// [`lower`] where some symbols are `let`-bound: each stands for its expression, computed once.
/// Reverse-mode gradients use this to keep an adjoint shared by all the terms it feeds, which
/// the flattening constructors of the graph would otherwise multiply out.
pub fn lower_with_lets(
    graph: &Graph,
    inputs: Vec<Input>,
    lets: &[(SymbolId, ExprId)],
    outputs: &[ExprId],
) -> Result<Program, LowerError> {
    let mut lw = Lower {
        graph,
        program: Program {
            inputs: inputs.clone(),
            instrs: Vec::new(),
            names: Vec::new(),
            outputs: Vec::new(),
        },
        input_of: FxHashMap::default(),
        value: FxHashMap::default(),
        symbol_value: FxHashMap::default(),
        trig: FxHashMap::default(),
        memo: FxHashMap::default(),
    };
    for (a, input) in inputs.iter().enumerate() {
        for (i, &s) in input.symbols.iter().enumerate() {
            lw.input_of.insert(s, (a, i));
        }
    }
    let bound: FxHashMap<SymbolId, ExprId> = lets.iter().copied().collect();
    // Children (and the expressions of let-bound symbols) before parents, iteratively.
    let mut stack: Vec<(ExprId, bool)> = outputs.iter().rev().map(|&o| (o, false)).collect();
    while let Some((id, expanded)) = stack.pop() {
        if lw.value.contains_key(&id) {
            continue;
        }
        let let_bound = graph.as_sym(id).and_then(|s| bound.get(&s).copied());
        if expanded {
            let v = match let_bound {
                Some(e) => lw.value[&e],
                None => lw.node(id)?,
            };
            lw.value.insert(id, v);
            continue;
        }
        stack.push((id, true));
        match let_bound {
            Some(e) => stack.push((e, false)),
            None => stack.extend(graph.node(id).children().iter().map(|&c| (c, false))),
        }
    }
    lw.program.outputs = outputs.iter().map(|o| lw.value[o]).collect();
    Ok(compact(lw.program))
}

/// Drops instructions no output depends on (such as the sum `q1 + q2` whose sine was built by
/// the addition formulas) and renumbers the slots.
pub fn compact(p: Program) -> Program {
    let n = p.instrs.len();
    let mut live = vec![false; n];
    let mark = |o: &Operand, live: &mut Vec<bool>| {
        if let Operand::Slot(s) = o {
            live[*s as usize] = true;
        }
    };
    for o in &p.outputs {
        mark(o, &mut live);
    }
    for i in (0..n).rev() {
        if !live[i] {
            continue;
        }
        match &p.instrs[i] {
            Instr::Input { .. } => {}
            // The cosine half keeps its sin_cos alive.
            Instr::Cos => live[i - 1] = true,
            Instr::SinCos(a) | Instr::Neg(a) | Instr::Func(_, a) => mark(a, &mut live),
            Instr::Add(a, b) | Instr::Sub(a, b) | Instr::Mul(a, b) | Instr::Div(a, b) => {
                mark(a, &mut live);
                mark(b, &mut live);
            }
        }
    }
    // A live sin_cos keeps its cosine slot (the pair is emitted together).
    for i in 0..n {
        if live[i] && matches!(p.instrs[i], Instr::SinCos(_)) {
            live[i + 1] = true;
        }
    }
    let mut new_index = vec![u32::MAX; n];
    let mut instrs = Vec::with_capacity(n);
    let names: Vec<Option<String>> =
        p.names.into_iter().enumerate().filter(|(i, _)| live[*i]).map(|(_, name)| name).collect();
    let remap = |o: Operand, new_index: &[u32]| match o {
        Operand::Slot(s) => Operand::Slot(new_index[s as usize]),
        c => c,
    };
    for (i, instr) in p.instrs.into_iter().enumerate() {
        if !live[i] {
            continue;
        }
        new_index[i] = instrs.len() as u32;
        instrs.push(match instr {
            Instr::SinCos(a) => Instr::SinCos(remap(a, &new_index)),
            Instr::Neg(a) => Instr::Neg(remap(a, &new_index)),
            Instr::Func(f, a) => Instr::Func(f, remap(a, &new_index)),
            Instr::Add(a, b) => Instr::Add(remap(a, &new_index), remap(b, &new_index)),
            Instr::Sub(a, b) => Instr::Sub(remap(a, &new_index), remap(b, &new_index)),
            Instr::Mul(a, b) => Instr::Mul(remap(a, &new_index), remap(b, &new_index)),
            Instr::Div(a, b) => Instr::Div(remap(a, &new_index), remap(b, &new_index)),
            other => other,
        });
    }
    let outputs = p.outputs.into_iter().map(|o| remap(o, &new_index)).collect();
    Program { inputs: p.inputs, instrs, names, outputs }
}

/// Why an expression could not be lowered.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[non_exhaustive]
pub enum LowerError {
    /// A symbol is neither an input nor π (a symbolic parameter without a value).
    #[error("symbol '{0}' has no value: give the robot numeric parameters before generating code")]
    FreeSymbol(String),
}

impl Lower<'_> {
    fn push(&mut self, i: Instr) -> Operand {
        self.program.instrs.push(i);
        self.program.names.push(None);
        Operand::Slot((self.program.instrs.len() - 1) as u32)
    }

    fn name(&mut self, o: Operand, name: String) {
        if let Operand::Slot(s) = o {
            self.program.names[s as usize].get_or_insert(name);
        }
    }

    /// The digits that name a joint symbol (`q12` → `12`), for slot names like `s12`.
    fn tag(&self, sym: SymbolId) -> String {
        let name = self.graph.symbol_name(sym);
        let digits = name.trim_start_matches(|c: char| !c.is_ascii_digit());
        if digits.is_empty() {
            name.to_owned()
        } else {
            digits.to_owned()
        }
    }

    /// A binary operation with constant folding, identities and memoisation.
    fn bin(&mut self, op: u8, a: Operand, b: Operand) -> Operand {
        use Operand::Const as C;
        match (op, a, b) {
            (b'+', C(x), C(y)) => return C(x + y),
            (b'-', C(x), C(y)) => return C(x - y),
            (b'*', C(x), C(y)) => return C(x * y),
            (b'/', C(x), C(y)) => return C(x / y),
            (b'+', C(z), o) | (b'+', o, C(z)) if z == 0.0 => return o,
            (b'-', o, C(0.0)) => return o,
            (b'-', C(0.0), o) => return self.neg(o),
            (b'*', C(z), _) | (b'*', _, C(z)) if z == 0.0 => return C(0.0),
            (b'*', C(one), o) | (b'*', o, C(one)) if one == 1.0 => return o,
            (b'*', C(m), o) | (b'*', o, C(m)) if m == -1.0 => return self.neg(o),
            (b'/', o, C(1.0)) => return o,
            _ => {}
        }
        // Identities of negation, for terms that cancel only once lowered (two DAG nodes for
        // one value, such as sin(q1 + q2) and its expansion): x − x = 0, x + (−x) = 0,
        // x + (−y) = x − y, x − (−y) = x + y, (−x)·(−y) = x·y.
        let (neg_a, neg_b) = (self.negated(a), self.negated(b));
        match (op, neg_a, neg_b) {
            (b'-', ..) if a == b => return C(0.0),
            (b'+', ..) if neg_a == Some(b) || neg_b == Some(a) => return C(0.0),
            (b'+', _, Some(y)) => return self.bin(b'-', a, y),
            (b'+', Some(x), None) => return self.bin(b'-', b, x),
            (b'-', _, Some(y)) => return self.bin(b'+', a, y),
            (b'*', Some(x), Some(y)) => return self.bin(b'*', x, y),
            _ => {}
        }
        // Commutative operations are memoised with ordered operands.
        let (ka, kb) = (key(a), key(b));
        let k =
            if matches!(op, b'+' | b'*') && ka_gt(ka, kb) { (op, kb, ka) } else { (op, ka, kb) };
        if let Some(&o) = self.memo.get(&k) {
            return o;
        }
        let o = self.push(match op {
            b'+' => Instr::Add(a, b),
            b'-' => Instr::Sub(a, b),
            b'*' => Instr::Mul(a, b),
            _ => Instr::Div(a, b),
        });
        self.memo.insert(k, o);
        o
    }

    /// `x` if `o` is the slot of `−x`.
    fn negated(&self, o: Operand) -> Option<Operand> {
        match o {
            Operand::Slot(s) => match self.program.instrs[s as usize] {
                Instr::Neg(x) => Some(x),
                _ => None,
            },
            Operand::Const(_) => None,
        }
    }

    fn neg(&mut self, a: Operand) -> Operand {
        if let Some(x) = self.negated(a) {
            return x;
        }
        match a {
            Operand::Const(c) => Operand::Const(-c),
            _ => {
                let k = (b'n', key(a), key(a));
                if let Some(&o) = self.memo.get(&k) {
                    return o;
                }
                let o = self.push(Instr::Neg(a));
                self.memo.insert(k, o);
                o
            }
        }
    }

    fn node(&mut self, id: ExprId) -> Result<Operand, LowerError> {
        let g = self.graph;
        Ok(match g.node(id) {
            Node::Const(c) => Operand::Const(c.to_f64()),
            Node::Sym(s) if *s == SymbolId::PI => Operand::Const(std::f64::consts::PI),
            Node::Sym(s) => {
                let (array, index) = *self
                    .input_of
                    .get(s)
                    .ok_or_else(|| LowerError::FreeSymbol(g.symbol_name(*s).to_owned()))?;
                let v = self.push(Instr::Input { array, index });
                self.name(v, g.symbol_name(*s).to_owned());
                self.symbol_value.insert(*s, v);
                v
            }
            Node::Add(terms) => self.sum(terms),
            Node::Mul(factors) => self.product(factors),
            Node::Pow(base, n) => {
                let b = self.value[base];
                self.power(b, *n)
            }
            Node::Func(f @ (Func::Sin | Func::Cos), arg) => {
                let (s, c) = match linear_angle(g, *arg) {
                    Some(angle) => self.sin_cos_angle(&angle),
                    None => {
                        let a = self.value[arg];
                        self.sin_cos_operand(a)
                    }
                };
                if *f == Func::Sin {
                    s
                } else {
                    c
                }
            }
            Node::Func(f, arg) => match self.value[arg] {
                Operand::Const(c) => Operand::Const(f.apply(c)),
                a => self.push(Instr::Func(*f, a)),
            },
        })
    }

    /// A sum: positive terms added, terms with a negative coefficient subtracted. Operands
    /// are added in slot order, so the same set of terms always gives the same chain of
    /// (memoised) additions, and a sum of only negative terms is the negation of the sum of
    /// their opposites, which often exists already (J's entries are negated parts of f).
    fn sum(&mut self, terms: &[ExprId]) -> Operand {
        let mut pos: Vec<Operand> = Vec::new();
        let mut neg: Vec<Operand> = Vec::new();
        for &t in terms {
            // A term −c·x is lowered as c·x and subtracted.
            match self.negated_term(t) {
                Some(o) => neg.push(o),
                None => pos.push(self.value[&t]),
            }
        }
        let order = |v: &mut Vec<Operand>| v.sort_by_key(|&o| rank(key(o)));
        order(&mut pos);
        order(&mut neg);
        cancel_common(&mut pos, &mut neg);
        let add_all = |lw: &mut Self, v: &[Operand]| match v.split_first() {
            Some((&first, rest)) => rest.iter().fold(first, |a, &b| lw.bin(b'+', a, b)),
            None => Operand::Const(0.0),
        };
        if pos.is_empty() {
            let total = add_all(self, &neg);
            return self.neg(total);
        }
        let mut acc = add_all(self, &pos);
        for b in neg {
            acc = self.bin(b'-', acc, b);
        }
        acc
    }

    /// For a term with a negative constant coefficient, the lowered value of its negation.
    fn negated_term(&mut self, t: ExprId) -> Option<Operand> {
        let Node::Mul(factors) = self.graph.node(t) else { return None };
        let Node::Const(c) = self.graph.node(factors[0]) else { return None };
        if !c.is_negative() {
            return None;
        }
        let k = c.neg().to_f64();
        let rest = self.product_of(&factors[1..]);
        Some(self.bin(b'*', Operand::Const(k), rest))
    }

    /// A product. A negative power is the value of its own node (the reciprocal, computed
    /// once), so `a/d` and `b/d` share one division.
    fn product(&mut self, factors: &[ExprId]) -> Operand {
        self.product_of(factors)
    }

    fn product_of(&mut self, factors: &[ExprId]) -> Operand {
        // Constants first so they fold; then the rest in DAG order.
        let mut acc = Operand::Const(1.0);
        for &f in factors {
            let v = self.value.get(&f).copied();
            let v = match v {
                Some(v) => v,
                None => return Operand::Const(f64::NAN),
            };
            acc = self.bin(b'*', acc, v);
        }
        acc
    }

    /// `b^n` by repeated squaring; a negative power as a power of the reciprocal 1/b, so that
    /// b⁻¹, b⁻², … share one division (the instructions are memoised).
    fn power(&mut self, b: Operand, n: i32) -> Operand {
        if n < 0 {
            let reciprocal = self.bin(b'/', Operand::Const(1.0), b);
            return self.power(reciprocal, -n);
        }
        let mut result = Operand::Const(1.0);
        let mut base = b;
        let mut e = n as u32;
        while e > 0 {
            if e & 1 == 1 {
                result = self.bin(b'*', result, base);
            }
            e >>= 1;
            if e > 0 {
                base = self.bin(b'*', base, base);
            }
        }
        result
    }

    fn sin_cos_operand(&mut self, a: Operand) -> (Operand, Operand) {
        if let Operand::Const(c) = a {
            return (Operand::Const(c.sin()), Operand::Const(c.cos()));
        }
        let s = self.push(Instr::SinCos(a));
        let c = self.push(Instr::Cos);
        (s, c)
    }

    /// sin and cos of `Σ kᵢ qᵢ + c` from one `sin_cos` per symbol and the addition formulas.
    fn sin_cos_angle(&mut self, angle: &Angle) -> (Operand, Operand) {
        let (terms, offset) = angle;
        let (mut s, mut c) = (Operand::Const(0.0), Operand::Const(1.0));
        let mut prefix: Vec<(SymbolId, i64)> = Vec::new();
        for &(sym, k) in terms {
            prefix.push((sym, k));
            if let Some(&sc) = self.trig.get(&prefix) {
                (s, c) = sc;
                continue;
            }
            let (sk, ck) = self.multiple(sym, k);
            (s, c) = self.rotate(s, c, sk, ck);
            if prefix.iter().all(|&(_, k)| k == 1) {
                let tag: String = prefix.iter().map(|&(q, _)| self.tag(q)).collect();
                self.name(s, format!("s{tag}"));
                self.name(c, format!("c{tag}"));
            }
            self.trig.insert(prefix.clone(), (s, c));
        }
        if !offset.is_zero() {
            let o = offset.to_f64();
            (s, c) = self.rotate(s, c, Operand::Const(o.sin()), Operand::Const(o.cos()));
        }
        (s, c)
    }

    /// (sin(a + b), cos(a + b)) from (sin a, cos a) and (sin b, cos b).
    fn rotate(&mut self, sa: Operand, ca: Operand, sb: Operand, cb: Operand) -> (Operand, Operand) {
        let p1 = self.bin(b'*', sa, cb);
        let p2 = self.bin(b'*', ca, sb);
        let s = self.bin(b'+', p1, p2);
        let p3 = self.bin(b'*', ca, cb);
        let p4 = self.bin(b'*', sa, sb);
        let c = self.bin(b'-', p3, p4);
        (s, c)
    }

    /// (sin k·q, cos k·q).
    fn multiple(&mut self, sym: SymbolId, k: i64) -> (Operand, Operand) {
        let key = vec![(sym, k)];
        if let Some(&sc) = self.trig.get(&key) {
            return sc;
        }
        let sc = if k == 1 {
            let q = self.graph_input(sym);
            let (s, c) = self.sin_cos_operand(q);
            let tag = self.tag(sym);
            self.name(s, format!("s{tag}"));
            self.name(c, format!("c{tag}"));
            (s, c)
        } else if k < 0 {
            let (s, c) = self.multiple(sym, -k);
            (self.neg(s), c)
        } else {
            let (s1, c1) = self.multiple(sym, 1);
            let (s, c) = self.multiple(sym, k - 1);
            self.rotate(s, c, s1, c1)
        };
        self.trig.insert(key, sc);
        sc
    }

    /// The value of an input symbol; it is lowered before any sine of it (children first).
    fn graph_input(&mut self, sym: SymbolId) -> Operand {
        self.symbol_value.get(&sym).copied().unwrap_or(Operand::Const(f64::NAN))
    }
}

/// Removes the operands that occur in both sorted lists (once per pair), so that a sum whose
/// terms lower to the same value on both sides (`a + b − a`) keeps only what remains (`b`).
fn cancel_common(pos: &mut Vec<Operand>, neg: &mut Vec<Operand>) {
    let (mut kept_pos, mut kept_neg) = (Vec::with_capacity(pos.len()), Vec::new());
    let (mut i, mut j) = (0, 0);
    while i < pos.len() && j < neg.len() {
        let (a, b) = (rank(key(pos[i])), rank(key(neg[j])));
        if a == b {
            i += 1;
            j += 1;
        } else if a < b {
            kept_pos.push(pos[i]);
            i += 1;
        } else {
            kept_neg.push(neg[j]);
            j += 1;
        }
    }
    kept_pos.extend_from_slice(&pos[i..]);
    kept_neg.extend_from_slice(&neg[j..]);
    *pos = kept_pos;
    *neg = kept_neg;
}

/// Slots in definition order, then constants.
fn rank(k: OperandKey) -> (u8, u64) {
    match k {
        OperandKey::Slot(s) => (0, u64::from(s)),
        OperandKey::Const(c) => (1, c),
    }
}

fn ka_gt(a: OperandKey, b: OperandKey) -> bool {
    rank(a) > rank(b)
}

/// The argument as `Σ kᵢ qᵢ + c` with integer kᵢ (sorted by symbol), if it has that shape and
/// no π (an argument with π is lowered as a number and gets its own `sin_cos`).
fn linear_angle(g: &Graph, arg: ExprId) -> Option<Angle> {
    if g.as_const(arg).is_some() || g.free_symbols(&[arg]).contains(&SymbolId::PI) {
        return None;
    }
    let terms: Vec<ExprId> = match g.node(arg) {
        Node::Add(t) => t.to_vec(),
        _ => vec![arg],
    };
    let mut out: Vec<(SymbolId, i64)> = Vec::new();
    let mut offset = Rational::ZERO;
    for t in terms {
        match g.node(t) {
            Node::Const(c) => offset = offset.add(c),
            Node::Sym(s) => out.push((*s, 1)),
            Node::Mul(f) if f.len() == 2 => {
                let (Node::Const(k), Node::Sym(s)) = (g.node(f[0]), g.node(f[1])) else {
                    return None;
                };
                out.push((*s, k.to_i64()?));
            }
            _ => return None,
        }
    }
    out.sort();
    Some((out, offset))
}

#[cfg(test)]
mod tests {
    use super::*;

    const Q: [f64; 3] = [0.3, -1.1, 0.7];

    /// Lowers `text` over the inputs q1…q3 and checks its value at [`Q`] against `expected`.
    fn lowered(text: &str, expected: f64) -> Program {
        let mut g = Graph::new();
        let e = crate::parse::parse(&mut g, text).unwrap();
        let symbols = ["q1", "q2", "q3"].iter().map(|s| g.symbol_id(s)).collect();
        let p = lower(&g, vec![Input { name: "q".into(), symbols }], &[e]).unwrap();
        let got = p.run(&[&Q])[0];
        assert!((got - expected).abs() < 1e-15, "{text}: {got} vs {expected}");
        p
    }

    fn has_self_difference(p: &Program) -> bool {
        p.instrs.iter().any(|i| matches!(i, Instr::Sub(a, b) if a == b))
    }

    /// sin(q1 + q2) by the addition formula and its expansion written out are different DAG
    /// nodes but one lowered value: their difference is folded to zero, not emitted as `x - x`.
    #[test]
    fn terms_equal_once_lowered_cancel() {
        let expansion = "(sin(q1)*cos(q2) + cos(q1)*sin(q2))*q3";
        let p = lowered(&format!("sin(q1 + q2)*q3 - {expansion}"), 0.0);
        assert!(!has_self_difference(&p), "{p:?}");
        assert_eq!(p.outputs, [Operand::Const(0.0)]);
        assert_eq!(p.op_count(), OpCount::default(), "{p:?}");
        // What the cancelled pair leaves is kept: q3 alone, no arithmetic.
        let p = lowered(&format!("q3 + sin(q1 + q2)*q3 - {expansion}"), Q[2]);
        assert_eq!(p.op_count().arithmetic(), 0, "{p:?}");
    }
}
