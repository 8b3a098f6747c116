//! `#[derive(Solver)]`: a thin proc-macro layer over kinsym's derivation and emitter.
//!
//! The derive is not implemented yet (it arrives with the code-generation issue); this crate
//! exists so that the workspace layout is final from the start.
