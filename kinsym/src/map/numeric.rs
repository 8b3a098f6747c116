//! Numeric evaluation of the derived quantities: one tape per set of expressions, with the robot's parameter values bound.

use crate::derivation::Derivation;
use crate::expr::{ExprId, Graph, SymbolId};
use crate::tape::{Bindings, Tape};

use super::*;

/// Numeric evaluation of the derived quantities at joint values.
pub(super) struct Numeric {
    tape: Tape,
    values: Vec<f64>,
    joints: Vec<SymbolId>,
}

impl Numeric {
    pub(super) fn new(
        graph: &Graph,
        roots: &[ExprId],
        d: &Derivation,
        params: &[(String, f64)],
    ) -> Result<Numeric, MapError> {
        let tape = Tape::new(graph, roots);
        let mut bindings = Bindings::new(graph);
        for (name, v) in params {
            if let Some(s) = graph.find_symbol(name) {
                bindings.set(s, *v);
            }
        }
        for &s in tape.symbols() {
            if s != SymbolId::PI && !d.model.joints.contains(&s) && bindings.get(s).is_nan() {
                return Err(MapError::Unbound(graph.symbol_name(s).to_owned()));
            }
        }
        Ok(Numeric { tape, values: bindings.values().to_vec(), joints: d.model.joints.clone() })
    }

    pub(super) fn eval(
        &self,
        q: &[f64],
        scratch: &mut Vec<f64>,
        values: &mut Vec<f64>,
        out: &mut [f64],
    ) {
        values.clone_from(&self.values);
        for (s, &x) in self.joints.iter().zip(q) {
            if s.index() >= values.len() {
                values.resize(s.index() + 1, f64::NAN);
            }
            values[s.index()] = x;
        }
        self.tape.eval_into(values, scratch, out);
    }
}
