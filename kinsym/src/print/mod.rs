//! Printers: Unicode for reading, LaTeX for papers, plain ASCII that [`crate::parse`] reads
//! back, and a let-form [`listing`] that keeps the sharing of a big DAG visible.
//!
//! The three notations come from one engine, `Printer`, driven by a small `Style` table per
//! notation (`unicode.rs`, `latex.rs`, `plain.rs`), so that term order, signs, fractions and
//! parentheses are decided once. The engine leans on the canonical shapes the constructors
//! guarantee (see [`Node`]): sums and products are flat, a product has at most one constant and
//! it comes first, and the base of a power is never a constant, product or power. That leaves
//! few contexts, so instead of a general precedence climb the engine splits every term of a sum
//! into a sign, a coefficient, the factors above the fraction bar and those below it (`Term`),
//! and prints those. Order comes from [`Graph::sorted_structurally`], never from ids or hash
//! maps, so the text depends only on the expression, not on how the graph was built.
//!
//! The layout rules, common to all styles unless a style opts out:
//! - terms of a sum in structural order, a negative one as subtraction (`a − b`, `−a + b`);
//! - a product's constant coefficient first, then its factors in structural order, except that
//!   functions go last, because a function of a bare argument reads up to the next factor
//!   (`(r1 + r2) sin q2`, not `sin q2 (r1 + r2)`);
//! - negative powers below a fraction bar, never as negative exponents (`r1/(r2 + r3)`,
//!   `1/sin q2`); a rational coefficient splits the same way (`3 r1/2`, never `3/2 r1`);
//! - a function of a symbol or a non-negative integer may drop its parentheses (`sin q3`), any
//!   other argument keeps them (`sin(q2+q3)`, `sin(2q2)`, `sin(−q1)`);
//! - in Unicode, a function argument that is a linear combination of symbols (an angle sum)
//!   prints without spaces (`sin(q2+q3)`, `cos(q1−2q2)`) so that it reads as one angle.

#[cfg(test)]
mod fixtures;
mod latex;
mod listing;
mod plain;
mod unicode;

pub use listing::listing;
pub use unicode::superscript;

use num_bigint::BigInt;
use num_traits::One;

use crate::expr::{ExprId, Func, Graph, Node};
use crate::number::Rational;

/// Prints an expression as readable Unicode math: `−r3 (r1 sin(q2+q3) + r2 sin q3)`.
///
/// Products are juxtaposed, powers of `sin` and `cos` sit on the name (`sin²q2`), other powers
/// are superscripts (`r1²`), negative powers become fractions (`r1/(r2 + r3)`), and `pi` prints
/// as `π`. The text is for people; [`plain`] is the form that parses back.
///
/// # Example
/// ```
/// use kinsym::{print, Graph};
/// let mut g = Graph::new();
/// let (q2, q3) = (g.symbol("q2"), g.symbol("q3"));
/// let (s2, s3) = (g.sin(q2), g.sin(q3));
/// let (s2, s3) = (g.pow(s2, 2).unwrap(), g.pow(s3, 2).unwrap());
/// let e = g.add(&[s3, s2]);
/// assert_eq!(print::unicode(&g, e), "sin²q2 + sin²q3");
/// ```
pub fn unicode(graph: &Graph, e: ExprId) -> String {
    Printer::new(graph, &unicode::STYLE).expr(e)
}

/// Prints an expression as LaTeX math-mode source: `r_{1} \sin^{2} q_{2}`.
///
/// Symbols with a numeric suffix get a subscript (`q12` → `q_{12}`), negative powers become
/// `\frac{…}{…}`, `pi` prints as `\pi` and `sqrt` as `\sqrt{…}`.
pub fn latex(graph: &Graph, e: ExprId) -> String {
    Printer::new(graph, &latex::STYLE).expr(e)
}

/// Prints an expression as ASCII that [`crate::parse::parse`] reads back to the same id:
/// `-r3*(r1*sin(q2 + q3) + r2*sin(q3))`.
///
/// Products use an explicit `*`, every function keeps its parentheses, powers are `^n` with a
/// positive `n`, and negative powers and rational coefficients are written as divisions
/// (`3*r1/2`, `1/sin(q2)^2`), which the constructors canonicalise back to the printed node.
/// Symbol names print as they are, so a name that the parser normalises (`theta2` → `q2`) does
/// not survive the round trip.
pub fn plain(graph: &Graph, e: ExprId) -> String {
    Printer::new(graph, &plain::STYLE).expr(e)
}

/// The notation of one output format: the only thing that differs between the printers.
struct Style {
    /// The minus sign, both unary and binary.
    minus: &'static str,
    /// Between the factors of a product.
    times: &'static str,
    /// Between two factors where juxtaposition would fuse two numbers (`2 \cdot 3`).
    times_numbers: &'static str,
    /// Grouping parentheses.
    open: &'static str,
    /// Closes `open`.
    close: &'static str,
    /// How a term with a denominator is laid out.
    fraction: Fraction,
    /// Whether a function of a bare argument (a symbol, a non-negative integer) drops its
    /// parentheses: `sin q3`.
    bare_args: bool,
    /// Whether a bare argument is separated by a space from a function head that ends in a
    /// mark rather than a letter (`\sin^{2} q_{2}`; Unicode writes `sin²q2` and `√x`).
    space_after_mark: bool,
    /// Whether powers of `sin` and `cos` go on the name: `sin²q2` rather than `sin(q2)^2`.
    trig_power_on_name: bool,
    /// Whether an angle-sum argument prints without spaces: `sin(q2+q3)`.
    compact_args: bool,
    /// How a symbol name is written (`q12` → `q_{12}`, `pi` → `π`).
    symbol: fn(&str) -> String,
    /// The suffix that raises something to a power of at least 2 (`²`, `^2`, `^{2}`).
    exponent: fn(u32) -> String,
    /// How each function is written.
    func: fn(Func) -> FuncForm,
}

/// How a term with a denominator is laid out.
enum Fraction {
    /// Inline `num/den`, with the denominator parenthesised when it has several factors.
    Slash,
    /// `open num middle den close`, as LaTeX's `\frac{num}{den}`.
    Stacked(&'static str, &'static str, &'static str),
}

/// How one function is written.
enum FuncForm {
    /// A name before the argument: `sin q2`, `sin(q2+q3)`, `√x`.
    Prefix(&'static str),
    /// Delimiters around the argument, which make the whole atomic: `|x|`, `\sqrt{x}`.
    Enclose(&'static str, &'static str),
}

/// A term of a sum taken apart for printing: `sign · numer/denom · Π up / Π down`, where `up`
/// and `down` hold (base, positive exponent) pairs in print order.
struct Term {
    negative: bool,
    numer: BigInt,
    denom: BigInt,
    up: Vec<(ExprId, u32)>,
    down: Vec<(ExprId, u32)>,
}

/// The engine behind every printer. `names` gives temporaries of a [`listing`] (indexed by id),
/// which print as `tN` instead of their expansion, except for `expand`, the node being defined.
#[derive(Clone, Copy)]
struct Printer<'a> {
    graph: &'a Graph,
    style: &'a Style,
    names: &'a [Option<u32>],
    expand: Option<ExprId>,
}

impl<'a> Printer<'a> {
    fn new(graph: &'a Graph, style: &'a Style) -> Printer<'a> {
        Printer { graph, style, names: &[], expand: None }
    }

    /// The number of the temporary that stands for `id`, if any.
    fn temp(&self, id: ExprId) -> Option<u32> {
        if self.expand == Some(id) {
            return None;
        }
        self.names.get(id.index()).copied().flatten()
    }

    /// A whole expression, as at the top level or inside parentheses.
    fn expr(&self, id: ExprId) -> String {
        self.expr_in(id, false)
    }

    fn expr_in(&self, id: ExprId, compact: bool) -> String {
        match self.graph.node(id) {
            Node::Add(terms) if self.temp(id).is_none() => self.sum(terms, compact),
            _ => {
                let term = self.split(id);
                let body = self.term(&term, compact);
                if term.negative {
                    format!("{}{body}", self.style.minus)
                } else {
                    body
                }
            }
        }
    }

    fn sum(&self, terms: &[ExprId], compact: bool) -> String {
        let space = if compact { "" } else { " " };
        let mut out = String::new();
        for (i, &t) in self.graph.sorted_structurally(terms).iter().enumerate() {
            let term = self.split(t);
            match (i, term.negative) {
                (0, false) => {}
                (0, true) => out.push_str(self.style.minus),
                (_, false) => out.push_str(&format!("{space}+{space}")),
                (_, true) => out.push_str(&format!("{space}{}{space}", self.style.minus)),
            }
            out.push_str(&self.term(&term, compact));
        }
        out
    }

    /// A factor as (base, exponent); a temporary is a base of its own.
    fn power_parts(&self, id: ExprId) -> (ExprId, i32) {
        match self.graph.node(id) {
            Node::Pow(base, exp) if self.temp(id).is_none() => (*base, *exp),
            _ => (id, 1),
        }
    }

    /// Whether a factor is a function (or a power of one), which goes last in a product.
    fn is_function_factor(&self, id: ExprId) -> bool {
        let (base, _) = self.power_parts(id);
        self.temp(base).is_none() && matches!(self.graph.node(base), Node::Func(..))
    }

    fn split(&self, id: ExprId) -> Term {
        let (coefficient, factors): (Rational, &[ExprId]) = match self.graph.node(id) {
            _ if self.temp(id).is_some() => (Rational::ONE, std::slice::from_ref(&id)),
            Node::Const(c) => (c.clone(), &[]),
            Node::Mul(factors) => match self.graph.as_const(factors[0]) {
                Some(c) => (c.clone(), &factors[1..]),
                None => (Rational::ONE, &factors[..]),
            },
            _ => (Rational::ONE, std::slice::from_ref(&id)),
        };
        let mut factors = self.graph.sorted_structurally(factors);
        factors.sort_by_key(|&f| self.is_function_factor(f)); // stable: keeps structural order
        let (mut up, mut down) = (Vec::new(), Vec::new());
        for f in factors {
            let (base, exp) = self.power_parts(f);
            if exp > 0 {
                up.push((base, exp.unsigned_abs()));
            } else {
                down.push((base, exp.unsigned_abs()));
            }
        }
        Term {
            negative: coefficient.is_negative(),
            numer: coefficient.abs().numer(),
            denom: coefficient.denom(),
            up,
            down,
        }
    }

    /// The unsigned text of a term.
    fn term(&self, term: &Term, compact: bool) -> String {
        let has_den = !term.denom.is_one() || !term.down.is_empty();
        // A bare function argument would swallow a following `/` (`sin q2/r1`), so the last
        // factor above an inline fraction bar keeps its parentheses: `sin(q2)/r1`.
        let closed_right = has_den && matches!(self.style.fraction, Fraction::Slash);
        let (numerator, _) = self.factors(&term.numer, &term.up, compact, closed_right);
        if !has_den {
            return numerator;
        }
        let (denominator, n_den) = self.factors(&term.denom, &term.down, compact, false);
        match self.style.fraction {
            Fraction::Slash if n_den > 1 => {
                format!("{numerator}/{}{denominator}{}", self.style.open, self.style.close)
            }
            Fraction::Slash => format!("{numerator}/{denominator}"),
            Fraction::Stacked(open, middle, close) => {
                let inner = |coefficient: &BigInt, factors: &[(ExprId, u32)], text: String| {
                    match factors {
                        // The bar already groups, so a lone sum needs no parentheses.
                        [(base, 1)] if coefficient.is_one() && self.is_sum(*base) => {
                            self.expr(*base)
                        }
                        _ => text,
                    }
                };
                let numerator = inner(&term.numer, &term.up, numerator);
                let denominator = inner(&term.denom, &term.down, denominator);
                format!("{open}{numerator}{middle}{denominator}{close}")
            }
        }
    }

    fn is_sum(&self, id: ExprId) -> bool {
        self.temp(id).is_none() && matches!(self.graph.node(id), Node::Add(_))
    }

    /// A coefficient and factors juxtaposed (`1` when there are none), and how many items
    /// that made.
    fn factors(
        &self,
        coefficient: &BigInt,
        factors: &[(ExprId, u32)],
        compact: bool,
        closed_right: bool,
    ) -> (String, usize) {
        let mut items = Vec::with_capacity(factors.len() + 1);
        if !coefficient.is_one() {
            items.push(coefficient.to_string());
        }
        for (i, &(base, exp)) in factors.iter().enumerate() {
            items.push(self.power(base, exp, closed_right && i + 1 == factors.len()));
        }
        if items.is_empty() {
            return ("1".to_owned(), 1);
        }
        (self.join(&items, compact), items.len())
    }

    /// Juxtaposes factors. Two numbers never touch (`2·3`), and in a compact angle a number
    /// fuses with the symbol after it (`2q1`) unless that would look like an exponent (`2 e1`).
    fn join(&self, items: &[String], compact: bool) -> String {
        let mut out = String::new();
        for item in items {
            if let (Some(prev), Some(next)) = (out.chars().last(), item.chars().next()) {
                let sep = if prev.is_ascii_digit() && next.is_ascii_digit() {
                    self.style.times_numbers
                } else if compact
                    && out.chars().all(|c| c.is_ascii_digit())
                    && next.is_alphabetic()
                    && !matches!(next, 'e' | 'E')
                {
                    ""
                } else {
                    self.style.times
                };
                out.push_str(sep);
            }
            out.push_str(item);
        }
        out
    }

    fn paren(&self, text: &str) -> String {
        format!("{}{text}{}", self.style.open, self.style.close)
    }

    /// `base^exp` for `exp ≥ 1`. With `closed_right`, a function keeps its parentheses.
    fn power(&self, base: ExprId, exp: u32, closed_right: bool) -> String {
        let suffix = || if exp > 1 { (self.style.exponent)(exp) } else { String::new() };
        if let Some(k) = self.temp(base) {
            return format!("t{k}") + &suffix();
        }
        match self.graph.node(base) {
            Node::Sym(s) => (self.style.symbol)(self.graph.symbol_name(*s)) + &suffix(),
            Node::Func(f, arg) => self.func(*f, *arg, exp, closed_right),
            // A sum, or (never in a canonical graph) a constant, product or power as a base.
            _ => self.paren(&self.expr(base)) + &suffix(),
        }
    }

    fn func(&self, f: Func, arg: ExprId, exp: u32, closed_right: bool) -> String {
        let style = self.style;
        let compact = style.compact_args && self.is_angle(arg);
        let inner = self.expr_in(arg, compact);
        let suffix = || if exp > 1 { (style.exponent)(exp) } else { String::new() };
        let head = match (style.func)(f) {
            FuncForm::Enclose(open, close) => return format!("{open}{inner}{close}") + &suffix(),
            FuncForm::Prefix(head) => head,
        };
        let on_name = exp > 1 && style.trig_power_on_name && matches!(f, Func::Sin | Func::Cos);
        // Other powers of a function of a bare argument group the application: `(ln x)²`.
        let grouped = exp > 1 && !on_name && style.bare_args;
        let head = if on_name { head.to_owned() + &suffix() } else { head.to_owned() };
        let bare = style.bare_args && self.is_bare(arg) && (grouped || !closed_right);
        let text = if bare {
            let ends_in_letter = head.ends_with(|c: char| c.is_alphabetic());
            let space = if ends_in_letter || style.space_after_mark { " " } else { "" };
            format!("{head}{space}{inner}")
        } else {
            head + &self.paren(&inner)
        };
        if exp == 1 || on_name {
            text
        } else if grouped {
            self.paren(&text) + &suffix()
        } else {
            text + &suffix()
        }
    }

    /// Whether an argument may go without parentheses: a symbol, a temporary or a
    /// non-negative integer.
    fn is_bare(&self, id: ExprId) -> bool {
        if self.temp(id).is_some() {
            return true;
        }
        match self.graph.node(id) {
            Node::Sym(_) => true,
            Node::Const(c) => c.is_integer() && !c.is_negative(),
            _ => false,
        }
    }

    /// Whether an expression is a linear combination of symbols with constant coefficients,
    /// plus a constant: an angle such as `q2+q3`, `−q1` or `π/2+q1`.
    fn is_angle(&self, id: ExprId) -> bool {
        let is_atom =
            |t: ExprId| self.temp(t).is_some() || matches!(self.graph.node(t), Node::Sym(_));
        let is_angle_term = |t: ExprId| {
            is_atom(t)
                || match self.graph.node(t) {
                    Node::Const(_) => true,
                    Node::Mul(factors) => {
                        factors.len() == 2
                            && self.graph.as_const(factors[0]).is_some()
                            && is_atom(factors[1])
                    }
                    _ => false,
                }
        };
        match self.graph.node(id) {
            Node::Add(terms) if self.temp(id).is_none() => terms.iter().all(|&t| is_angle_term(t)),
            _ => is_angle_term(id),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The same expressions built in two graphs with different histories (symbols interned in
    /// another order, unrelated nodes created first, operands swapped) print identically.
    #[test]
    fn text_does_not_depend_on_construction_history() {
        let build = |reverse: bool| {
            let mut g = Graph::new();
            let names = ["q3", "r3", "q2", "r2", "r1", "q1"];
            let order: Vec<&str> =
                if reverse { names.iter().rev().copied().collect() } else { names.to_vec() };
            for name in &order {
                let s = g.symbol(name);
                let _ = g.cos(s);
            }
            let [q1, q2, q3, r1, r2, r3] =
                ["q1", "q2", "q3", "r1", "r2", "r3"].map(|n| g.symbol(n));
            let sum = if reverse { g.add(&[q3, q2]) } else { g.add(&[q2, q3]) };
            let s23 = g.sin(sum);
            let s3 = g.sin(q3);
            let a = g.mul(&[r1, s23]);
            let b = g.mul(&[s3, r2]);
            let inner = if reverse { g.add(&[b, a]) } else { g.add(&[a, b]) };
            let product = g.mul(&[r3, inner]);
            let n_j2 = g.neg(product);
            let half = g.constant(Rational::new(-1, 2).unwrap());
            let inv = g.pow(inner, -2).unwrap();
            let c1 = g.cos(q1);
            let frac = g.mul(&[half, c1, inv, q1]);
            let e = if reverse { g.add(&[frac, n_j2]) } else { g.add(&[n_j2, frac]) };
            let text = [unicode(&g, e), latex(&g, e), plain(&g, e), listing(&g, &[("e", e)])];
            text.join("\n")
        };
        let (forward, backward) = (build(false), build(true));
        assert_eq!(forward, backward);
        insta::assert_snapshot!(forward, @r"
        −q1 cos(q1)/(2 (r1 sin(q2+q3) + r2 sin q3)²) − r3 (r1 sin(q2+q3) + r2 sin q3)
        -\frac{q_{1} \cos q_{1}}{2 \left(r_{1} \sin\left(q_{2} + q_{3}\right) + r_{2} \sin q_{3}\right)^{2}} - r_{3} \left(r_{1} \sin\left(q_{2} + q_{3}\right) + r_{2} \sin q_{3}\right)
        -q1*cos(q1)/(2*(r1*sin(q2 + q3) + r2*sin(q3))^2) - r3*(r1*sin(q2 + q3) + r2*sin(q3))
        t1 = r1 sin(q2+q3) + r2 sin q3
        e = −q1 cos(q1)/(2 t1²) − r3 t1
        ");
    }
}
