//! Operator overloading over a shared graph, so that library users can write
//! `q2.sin().pow(2) + q3.sin().pow(2)` instead of calling constructors by hand.
//!
//! A [`Context`] owns a [`Graph`] behind a `RefCell`; an [`Ex`] is a copyable handle (the
//! context and an id). Every operator borrows the graph only for the duration of one
//! constructor call, so handles can be combined freely.

use std::cell::{Ref, RefCell, RefMut};
use std::ops;

use super::{ExprError, ExprId, Func, Graph};
use crate::number::Rational;

/// A graph that expression handles ([`Ex`]) build into.
#[derive(Default)]
pub struct Context {
    graph: RefCell<Graph>,
}

impl Context {
    /// A context with an empty graph.
    pub fn new() -> Context {
        Context::default()
    }

    /// A context around an existing graph.
    pub fn from_graph(graph: Graph) -> Context {
        Context { graph: RefCell::new(graph) }
    }

    /// The symbol `name`.
    pub fn sym(&self, name: &str) -> Ex<'_> {
        let id = self.graph.borrow_mut().symbol(name);
        self.wrap(id)
    }

    /// The integer constant `n`.
    pub fn int(&self, n: i64) -> Ex<'_> {
        let id = self.graph.borrow_mut().int(n);
        self.wrap(id)
    }

    /// An exact rational constant.
    pub fn constant(&self, value: Rational) -> Ex<'_> {
        let id = self.graph.borrow_mut().constant(value);
        self.wrap(id)
    }

    /// A handle for an id of this context's graph.
    pub fn wrap(&self, id: ExprId) -> Ex<'_> {
        Ex { cx: self, id }
    }

    /// Read access to the graph.
    pub fn graph(&self) -> Ref<'_, Graph> {
        self.graph.borrow()
    }

    /// Write access to the graph (do not hold it across operator calls).
    pub fn graph_mut(&self) -> RefMut<'_, Graph> {
        self.graph.borrow_mut()
    }

    /// Gives the graph back.
    pub fn into_graph(self) -> Graph {
        self.graph.into_inner()
    }
}

/// A copyable handle to an expression of a [`Context`].
#[derive(Clone, Copy)]
pub struct Ex<'c> {
    cx: &'c Context,
    id: ExprId,
}

impl std::fmt::Debug for Ex<'_> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{:?}", self.id)
    }
}

impl PartialEq for Ex<'_> {
    /// Structural equality (same id in the same context).
    fn eq(&self, other: &Self) -> bool {
        std::ptr::eq(self.cx, other.cx) && self.id == other.id
    }
}

impl<'c> Ex<'c> {
    /// The id of this expression in its context's graph.
    pub fn id(self) -> ExprId {
        self.id
    }

    fn with(self, build: impl FnOnce(&mut Graph) -> ExprId) -> Ex<'c> {
        let id = build(&mut self.cx.graph.borrow_mut());
        Ex { cx: self.cx, id }
    }

    fn lift(self, other: impl Into<Operand<'c>>) -> ExprId {
        match other.into() {
            Operand::Ex(e) => {
                debug_assert!(std::ptr::eq(e.cx, self.cx), "handles from different contexts");
                e.id
            }
            Operand::Int(n) => self.cx.graph.borrow_mut().int(n),
        }
    }

    /// `self^n` for an integer `n`.
    ///
    /// # Panics
    /// On a negative power of an exact zero; use [`Ex::try_pow`] to get an error instead.
    #[must_use]
    #[allow(clippy::expect_used, reason = "an operator cannot return an error; documented")]
    pub fn pow(self, n: i32) -> Ex<'c> {
        self.try_pow(n).expect("negative power of an exact zero")
    }

    /// `self^n`, or an error for a negative power of an exact zero.
    pub fn try_pow(self, n: i32) -> Result<Ex<'c>, ExprError> {
        let id = self.cx.graph.borrow_mut().pow(self.id, n)?;
        Ok(Ex { cx: self.cx, id })
    }

    /// `self / other`, or an error when `other` is an exact zero.
    pub fn try_div(self, other: impl Into<Operand<'c>>) -> Result<Ex<'c>, ExprError> {
        let b = self.lift(other);
        let id = self.cx.graph.borrow_mut().div(self.id, b)?;
        Ok(Ex { cx: self.cx, id })
    }

    /// Applies an elementary function.
    #[must_use]
    pub fn apply(self, f: Func) -> Ex<'c> {
        self.with(|g| g.func(f, self.id))
    }

    /// `sin(self)`.
    #[must_use]
    pub fn sin(self) -> Ex<'c> {
        self.apply(Func::Sin)
    }

    /// `cos(self)`.
    #[must_use]
    pub fn cos(self) -> Ex<'c> {
        self.apply(Func::Cos)
    }

    /// `sqrt(self)`.
    #[must_use]
    pub fn sqrt(self) -> Ex<'c> {
        self.apply(Func::Sqrt)
    }

    /// `exp(self)`.
    #[must_use]
    pub fn exp(self) -> Ex<'c> {
        self.apply(Func::Exp)
    }

    /// `ln(self)`.
    #[must_use]
    pub fn ln(self) -> Ex<'c> {
        self.apply(Func::Ln)
    }

    /// `abs(self)`.
    #[must_use]
    pub fn abs(self) -> Ex<'c> {
        self.apply(Func::Abs)
    }
}

/// `sin(x)` for a handle, so that formulas read as in the paper.
pub fn sin(x: Ex<'_>) -> Ex<'_> {
    x.sin()
}

/// `cos(x)` for a handle.
pub fn cos(x: Ex<'_>) -> Ex<'_> {
    x.cos()
}

/// The right-hand side of an operator: another handle or an integer.
#[derive(Clone, Copy)]
pub enum Operand<'c> {
    /// An expression of the same context.
    Ex(Ex<'c>),
    /// An integer constant.
    Int(i64),
}

impl<'c> From<Ex<'c>> for Operand<'c> {
    fn from(e: Ex<'c>) -> Self {
        Operand::Ex(e)
    }
}

impl From<i64> for Operand<'_> {
    fn from(n: i64) -> Self {
        Operand::Int(n)
    }
}

impl From<i32> for Operand<'_> {
    fn from(n: i32) -> Self {
        Operand::Int(n as i64)
    }
}

impl<'c, T: Into<Operand<'c>>> ops::Add<T> for Ex<'c> {
    type Output = Ex<'c>;
    fn add(self, rhs: T) -> Ex<'c> {
        let b = self.lift(rhs);
        self.with(|g| g.add(&[self.id, b]))
    }
}

impl<'c, T: Into<Operand<'c>>> ops::Sub<T> for Ex<'c> {
    type Output = Ex<'c>;
    fn sub(self, rhs: T) -> Ex<'c> {
        let b = self.lift(rhs);
        self.with(|g| g.sub(self.id, b))
    }
}

impl<'c, T: Into<Operand<'c>>> ops::Mul<T> for Ex<'c> {
    type Output = Ex<'c>;
    fn mul(self, rhs: T) -> Ex<'c> {
        let b = self.lift(rhs);
        self.with(|g| g.mul(&[self.id, b]))
    }
}

impl<'c, T: Into<Operand<'c>>> ops::Div<T> for Ex<'c> {
    type Output = Ex<'c>;
    /// # Panics
    /// When the divisor is an exact zero; [`Ex::try_div`] returns an error instead.
    #[allow(clippy::expect_used, reason = "an operator cannot return an error; documented")]
    fn div(self, rhs: T) -> Ex<'c> {
        self.try_div(rhs).expect("division by an exact zero")
    }
}

impl<'c> ops::Neg for Ex<'c> {
    type Output = Ex<'c>;
    fn neg(self) -> Ex<'c> {
        self.with(|g| g.neg(self.id))
    }
}

impl<'c> ops::Mul<Ex<'c>> for i64 {
    type Output = Ex<'c>;
    fn mul(self, rhs: Ex<'c>) -> Ex<'c> {
        rhs * self
    }
}

impl<'c> ops::Add<Ex<'c>> for i64 {
    type Output = Ex<'c>;
    fn add(self, rhs: Ex<'c>) -> Ex<'c> {
        rhs + self
    }
}

impl<'c> ops::Sub<Ex<'c>> for i64 {
    type Output = Ex<'c>;
    fn sub(self, rhs: Ex<'c>) -> Ex<'c> {
        -rhs + self
    }
}

impl<'c> ops::Div<Ex<'c>> for i64 {
    type Output = Ex<'c>;
    /// # Panics
    /// When the divisor is an exact zero.
    fn div(self, rhs: Ex<'c>) -> Ex<'c> {
        rhs.cx.int(self) / rhs
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn operators_build_canonical_nodes() {
        let cx = Context::new();
        let (q2, q3) = (cx.sym("q2"), cx.sym("q3"));
        let g = sin(q2).pow(2) + sin(q3).pow(2);
        let h = q3.sin().pow(2) + q2.sin() * q2.sin();
        assert_eq!(g, h);
        assert_eq!((q2 - q2).id(), cx.int(0).id());
        assert_eq!((2 * q2 + q2).id(), (q2 * 3).id());
        assert!(q2.try_div(0).is_err());
    }
}
