//! Exact multivariate polynomials over the rationals, and the algebra on them.
//!
//! - `polynomial`: the sparse representation and ring arithmetic that the trigonometric normal
//!   form is computed in ([`Poly`], [`Monomial`]).
//! - `division`: the view of a polynomial as univariate in one variable — coefficients,
//!   derivatives, substitution, exact division, pseudo-remainders.
//! - `gcd`: multivariate GCD (recursive primitive PRS), contents and primitive parts.
//! - `dense`, `modp`, `qx`: dense univariate polynomials over Z, F_p and Q for the
//!   algorithms that need them.
//! - `factor`: square-free decomposition, Zassenhaus factorisation over Q, and multivariate
//!   factorisation by Hensel lifting.
//! - `roots`: real root isolation (Descartes' rule with bisection) and refinement.
//!
//! Everything is exact: coefficients are [`crate::Rational`]s that move to big integers when
//! they outgrow `i64`, and the integer algorithms work on big integers throughout.

mod dense;
mod division;
mod factor;
mod gcd;
mod modp;
mod polynomial;
mod qx;
mod roots;

pub use dense::UPoly;
pub use factor::{factor, factor_univariate, squarefree, Factor, Factorization};
pub use gcd::{content_in, gcd, lcm, primitive_part_in};
pub use polynomial::{Monomial, Poly};
pub use roots::{isolate, real_roots, refine, RealRoot};
