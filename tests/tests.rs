//! Integration tests of the kinsym workspace: one binary whose modules mirror the library, so
//! that linking stays cheap.

mod display;
mod symbolic;
