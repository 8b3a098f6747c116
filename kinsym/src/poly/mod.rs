//! Exact multivariate polynomials over the rationals.
//!
//! `polynomial` holds the sparse representation and ring arithmetic that the trigonometric
//! normal form is computed in. GCD, factorisation and real roots build on it (they belong to
//! the singularity analysis).

mod polynomial;

pub use polynomial::{Monomial, Poly};
