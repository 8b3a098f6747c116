//! Expressions as a hash-consed DAG in an arena.
//!
//! Every expression lives in a [`Graph`] and is named by a 4-byte [`ExprId`]. Nodes enter only
//! through the smart constructors of `Graph`, which put them in a canonical shape (n-ary sums and
//! products flattened and sorted, constants folded, like terms and like powers collected) and
//! then look them up in a memo, so that two structurally equal expressions always get the same
//! id. Children always have smaller ids than their parents, which lets every pass (evaluation,
//! differentiation, simplification, code generation) be one forward loop over the arena.
//!
//! The constructors do only cheap, local simplification. Deciding whether two trigonometric
//! expressions are equal is the job of [`crate::simplify`], which computes a normal form.

mod context;
mod graph;
mod order;

pub use context::{cos, sin, Context, Ex, Operand};
pub use graph::Graph;

use std::fmt;

use crate::number::Rational;

/// Index of a node in a [`Graph`]. Invariant: children have smaller ids than their parents.
///
/// Ids of one graph are equal exactly when the expressions are structurally equal.
#[derive(Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub struct ExprId(u32);

impl ExprId {
    /// The position of this node in its graph's arena.
    pub fn index(self) -> usize {
        self.0 as usize
    }
}

impl fmt::Debug for ExprId {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "e{}", self.0)
    }
}

impl fmt::Display for ExprId {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "e{}", self.0)
    }
}

/// An interned symbol name (a joint angle `q1`, a parameter `r1`, or `pi`).
#[derive(Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub struct SymbolId(u32);

impl SymbolId {
    /// The reserved symbol for the constant π, which evaluates to `std::f64::consts::PI`.
    pub const PI: SymbolId = SymbolId(0);

    /// The position of this symbol in its graph's symbol table.
    pub fn index(self) -> usize {
        self.0 as usize
    }
}

impl fmt::Debug for SymbolId {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "s{}", self.0)
    }
}

/// The elementary functions of one argument that expressions may contain.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum Func {
    /// Sine.
    Sin,
    /// Cosine.
    Cos,
    /// Principal square root.
    Sqrt,
    /// Natural exponential.
    Exp,
    /// Natural logarithm.
    Ln,
    /// Absolute value.
    Abs,
    /// Sign: −1, 0 or 1 (the derivative of `abs`).
    Sign,
}

impl Func {
    /// Every function, in a fixed order.
    pub const ALL: [Func; 7] =
        [Func::Sin, Func::Cos, Func::Sqrt, Func::Exp, Func::Ln, Func::Abs, Func::Sign];

    /// The name used by the parser and the printers.
    pub fn name(self) -> &'static str {
        match self {
            Func::Sin => "sin",
            Func::Cos => "cos",
            Func::Sqrt => "sqrt",
            Func::Exp => "exp",
            Func::Ln => "ln",
            Func::Abs => "abs",
            Func::Sign => "sign",
        }
    }

    /// The value at `x` in floating point.
    pub fn apply(self, x: f64) -> f64 {
        match self {
            Func::Sin => x.sin(),
            Func::Cos => x.cos(),
            Func::Sqrt => x.sqrt(),
            Func::Exp => x.exp(),
            Func::Ln => x.ln(),
            Func::Abs => x.abs(),
            Func::Sign => {
                if x > 0.0 {
                    1.0
                } else if x < 0.0 {
                    -1.0
                } else {
                    x * 0.0 // 0 for ±0, NaN for NaN
                }
            }
        }
    }
}

/// One node of the arena. Build nodes only through [`Graph`]'s constructors, which keep the
/// shape invariants documented on each variant.
#[derive(Clone, Debug, PartialEq, Eq, Hash)]
pub enum Node {
    /// An exact rational constant.
    Const(Rational),
    /// A symbol.
    Sym(SymbolId),
    /// A sum of at least two terms, flattened (no child is an `Add`), sorted by id, with at most
    /// one constant child and no two terms that differ only in their constant factor.
    Add(Box<[ExprId]>),
    /// A product of at least two factors, flattened: an optional constant first (never 0 or 1),
    /// then factors sorted by id, none of them a constant or a `Mul`, no two with the same base.
    Mul(Box<[ExprId]>),
    /// An integer power other than 0 and 1 of a base that is not a constant, a product or a
    /// power.
    Pow(ExprId, i32),
    /// An elementary function applied to an argument.
    Func(Func, ExprId),
}

impl Node {
    /// The child ids, in order.
    pub fn children(&self) -> &[ExprId] {
        match self {
            Node::Const(_) | Node::Sym(_) => &[],
            Node::Add(terms) | Node::Mul(terms) => terms,
            Node::Pow(base, _) => std::slice::from_ref(base),
            Node::Func(_, arg) => std::slice::from_ref(arg),
        }
    }
}

/// Why an expression could not be built.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[non_exhaustive]
pub enum ExprError {
    /// A division by, or negative power of, an expression that is exactly zero.
    #[error("division by zero")]
    DivisionByZero,
    /// An integer exponent left the range of `i32`.
    #[error("exponent overflow")]
    ExponentOverflow,
}
