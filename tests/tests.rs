//! Integration tests of the kinsym workspace: one binary whose modules mirror the library, so
//! that linking stays cheap.

mod arms;
mod c_header;
mod codegen;
mod derivation;
mod derive;
mod display;
mod guard;
mod ik;
mod poles;
mod properties;
/// The benches' deterministic generator, shared by the tests that sample configurations.
#[path = "../benches/rng.rs"]
mod rng;
mod robustness;
mod single_precision;
mod symbolic;
mod trajectory;
