//! Notation shared by the renderers and the entries of (5.4): products of factors with
//! `sin(q/2)·cos(q/2)` combined into `sin q`, powers, numerators in trigonometric form and
//! multiples of π.

use crate::expr::Graph;
use crate::half_angle::{Form, HalfAngle, HalfAngleFn};
use crate::number::Rational;
use crate::print;

use super::super::analysis::{FactorInfo, FactorPoly};

/// The product of factors as text, with `sin(q/2)^a cos(q/2)^a` combined into `sin^a q`.
pub(in crate::poles) fn product_text(factors: &[(FactorInfo, u32)], vars: &HalfAngle) -> String {
    product_text_scaled(factors, vars).0
}

/// [`product_text`] (Unicode), the same in plain ASCII, and the exact constant `c` with
/// printed product = c · Π (homogeneous factor)^multiplicity.
pub(in crate::poles) fn product_text_scaled(
    factors: &[(FactorInfo, u32)],
    vars: &HalfAngle,
) -> (String, Rational, String) {
    let mut constant = factors.iter().fold(Rational::ONE, |acc, (f, k)| {
        acc.mul(&f.scale.pow(*k as i32).unwrap_or(Rational::ONE))
    });
    let mut parts: Vec<String> = Vec::new();
    let mut plain: Vec<String> = Vec::new();
    let plain_power =
        |text: &str, k: u32| if k == 1 { format!("({text})") } else { format!("({text})^{k}") };
    let mut used = vec![false; factors.len()];
    // Pair t_v (sin(q/2)) with cos(q/2) of the same variable.
    for (i, (fi, ki)) in factors.iter().enumerate() {
        let FactorPoly::Poly(p) = &fi.factor else { continue };
        let Some((m, c)) = p.as_term() else { continue };
        let [(v, 1)] = m.pairs() else { continue };
        if !c.is_one() || !vars.is_angle(*v) {
            continue;
        }
        if let Some(j) = factors.iter().position(|(f, _)| f.factor == FactorPoly::AtPi(*v)) {
            let kj = factors[j].1;
            let both = (*ki).min(kj);
            // sin q = 2 sin(q/2) cos(q/2).
            constant = constant.mul(&Rational::int(2).pow(both as i32).unwrap_or(Rational::ONE));
            let angle =
                fi.trig.trim_start_matches("sin(").split('/').next().unwrap_or("q").to_owned();
            parts.push(power("sin", both, &angle, false));
            plain.push(plain_power(&format!("sin({angle})"), both));
            if *ki > both {
                parts.push(power_text(&fi.trig, ki - both));
                plain.push(plain_power(&fi.trig_plain, ki - both));
            }
            if kj > both {
                parts.push(power_text(&factors[j].0.trig, kj - both));
                plain.push(plain_power(&factors[j].0.trig_plain, kj - both));
            }
            used[i] = true;
            used[j] = true;
        }
    }
    for (i, (fi, k)) in factors.iter().enumerate() {
        if !used[i] {
            parts.push(power_text(&fi.trig, *k));
            plain.push(plain_power(&fi.trig_plain, *k));
        }
    }
    let text = if parts.is_empty() { "1".to_owned() } else { parts.join(" · ") };
    let plain = if plain.is_empty() { "1".to_owned() } else { plain.join("*") };
    (text, constant, plain)
}

fn power(func: &str, k: u32, angle: &str, _half: bool) -> String {
    if k == 1 {
        format!("{func} {angle}")
    } else {
        format!("{func}{}{angle}", print::superscript(k))
    }
}

fn power_text(trig: &str, k: u32) -> String {
    let simple = !trig.contains(' ')
        || (trig.starts_with("sin(") || trig.starts_with("cos("))
            && trig.ends_with(')')
            && !trig[4..].contains('(');
    let base = if simple { trig.to_owned() } else { format!("({trig})") };
    if k == 1 {
        base
    } else if simple && (trig.starts_with("sin(") || trig.starts_with("cos(")) {
        // sin²(q2/2)
        format!("{}{}{}", &trig[..3], print::superscript(k), &trig[3..])
    } else {
        format!("{base}{}", print::superscript(k))
    }
}

/// The numerator of an entry in trigonometric form, times `factor`, with the degrees that make
/// the ratio of forms equal the entry (see the module docs of `half_angle`).
pub(in crate::poles) fn entry_numerator(
    graph: &mut Graph,
    vars: &HalfAngle,
    value: &HalfAngleFn,
    factor: &Rational,
) -> (String, String) {
    if value.is_zero() {
        return ("0".to_owned(), "0".to_owned());
    }
    let na = vars.n_angles();
    // e_D = max(deg den, deg num − 2c), e_N = e_D + 2c.
    let degrees: Vec<u32> = (0..na)
        .map(|i| {
            let v = i as u32;
            let dn = i64::from(value.num.degree_in(v));
            let dd = i64::from(value.den.degree_in(v));
            let c = i64::from(value.circle[i]);
            let e_d = dd.max(dn - 2 * c);
            (e_d + 2 * c).max(0) as u32
        })
        .collect();
    if value.num.len() > 80 {
        return (format!("({} terms in half-angle tangents)", value.num.len()), String::new());
    }
    let form = Form { poly: value.num.clone(), degrees };
    let (e, scale) = form.trig_expr_scaled(graph, vars);
    // e = scale·N_h, and the printed entry is factor·N_h / printed denominator.
    let k = factor.div(&scale).unwrap_or(Rational::ONE);
    let e = graph.scale_by(k, e);
    (print::unicode(graph, e), print::plain(graph, e))
}

/// Exact-looking multiples of π: `2π/3`, `−π/2`, `π`, `0` (within 1e-12).
pub(in crate::poles) fn pi_fraction(q: f64) -> Option<String> {
    let x = q / std::f64::consts::PI;
    for den in 1..=12i64 {
        let num = (x * den as f64).round();
        if (x * den as f64 - num).abs() < 1e-12 * den as f64 {
            let num = num as i64;
            if num == 0 {
                return Some("0".to_owned());
            }
            let g = gcd_i64(num.abs(), den);
            let (a, b) = (num / g, den / g);
            let sign = if a < 0 { "−" } else { "" };
            let a = a.abs();
            let head = if a == 1 { "π".to_owned() } else { format!("{a}π") };
            return Some(if b == 1 {
                format!("{sign}{head}")
            } else {
                format!("{sign}{head}/{b}")
            });
        }
    }
    None
}

fn gcd_i64(a: i64, b: i64) -> i64 {
    if b == 0 {
        a
    } else {
        gcd_i64(b, a % b)
    }
}

/// A joint value with 12 decimals and its multiple of π when it looks exact.
pub(super) fn fmt_q(q: f64) -> String {
    let v = format!("{q:.12}");
    match pi_fraction(q) {
        Some(p) if p == "0" => "0".to_owned(),
        Some(p) => format!("{v} ({p})"),
        None => v,
    }
}
