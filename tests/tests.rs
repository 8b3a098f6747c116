//! Integration tests of the kinsym workspace: one binary whose modules mirror the library, so
//! that linking stays cheap.

mod derivation;
mod display;
mod symbolic;
