//! Irreducible factors in print: the trigonometric and half-angle forms of a factor, and the
//! canonical order in which factors are listed.

use crate::expr::Graph;
use crate::half_angle::HalfAngle;
use crate::poly::Poly;
use crate::print;

use super::analysis::{FactorInfo, FactorPoly};

/// The printed forms of a factor (trigonometric and half-angle, Unicode and plain).
pub(super) fn factor_info(
    graph: &mut Graph,
    vars: &HalfAngle,
    p: &FactorPoly,
    proven: bool,
) -> FactorInfo {
    let na = vars.n_angles();
    let form = p.form(na);
    let (trig_e, scale) = form.trig_expr_scaled(graph, vars);
    let (halfangle, halfangle_plain) = match p {
        FactorPoly::Poly(q) => (poly_text(graph, vars, q, true), poly_text(graph, vars, q, false)),
        FactorPoly::AtPi(v) => {
            let name = vars.var_name(graph, *v);
            (format!("1/{name}"), format!("1/{name}"))
        }
    };
    FactorInfo {
        factor: p.clone(),
        trig: print::unicode(graph, trig_e),
        trig_plain: print::plain(graph, trig_e),
        halfangle,
        halfangle_plain,
        proven_irreducible: proven,
        scale,
    }
}

/// A polynomial in the half-angle variables, terms by decreasing lex order: `3 t2⁴ − 10 t2² + 19`
/// (Unicode) or `3*t2^4 - 10*t2^2 + 19` (plain).
pub(super) fn poly_text(graph: &Graph, vars: &HalfAngle, p: &Poly, unicode: bool) -> String {
    if p.is_zero() {
        return "0".to_owned();
    }
    let mut out = String::new();
    for (k, (m, c)) in p.terms().iter().enumerate() {
        let negative = c.is_negative();
        let a = c.abs();
        if k == 0 {
            if negative {
                out.push_str(if unicode { "−" } else { "-" });
            }
        } else {
            out.push_str(match (negative, unicode) {
                (true, true) => " − ",
                (true, false) => " - ",
                (false, _) => " + ",
            });
        }
        let mut factors: Vec<String> = Vec::new();
        for &(v, e) in m.pairs() {
            let name = vars.var_name(graph, v);
            factors.push(match (e, unicode) {
                (1, _) => name,
                (e, true) => format!("{name}{}", print::superscript(e as u32)),
                (e, false) => format!("{name}^{e}"),
            });
        }
        let coef = if a.is_one() && !factors.is_empty() { String::new() } else { a.to_string() };
        let sep = if unicode { " " } else { "*" };
        let mut term = coef;
        for f in factors {
            if !term.is_empty() {
                term.push_str(sep);
            }
            term.push_str(&f);
        }
        out.push_str(&term);
    }
    out
}

/// Sorts factors by [`cmp_factor`].
pub(super) fn sort_infos(list: &mut [(FactorInfo, u32)]) {
    list.sort_by(|a, b| cmp_factor(&a.0.factor, &b.0.factor));
}

/// Factors by their angle variables, then degree (`cos(q/2)` right after the linear ones),
/// then canonically.
pub(super) fn cmp_factor(a: &FactorPoly, b: &FactorPoly) -> std::cmp::Ordering {
    a.sort_key().cmp(&b.sort_key()).then_with(|| match (a, b) {
        (FactorPoly::Poly(p), FactorPoly::Poly(q)) => p.cmp_canonical(q),
        _ => std::cmp::Ordering::Equal,
    })
}
