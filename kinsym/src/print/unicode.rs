//! The Unicode notation: readable math for terminals, reports and snapshots.
//!
//! Juxtaposed products, the Unicode minus `−`, superscript exponents, `π`, `√` and `|x|`, and
//! functions of a bare argument without parentheses (`r2 r3 sin q3`). Everything else about the
//! layout is shared with the other notations and lives in the engine in `mod.rs`.

use super::{Fraction, FuncForm, Style};
use crate::expr::Func;

/// The Unicode style table.
pub(super) const STYLE: Style = Style {
    minus: "−",
    times: " ",
    times_numbers: "·",
    open: "(",
    close: ")",
    fraction: Fraction::Slash,
    bare_args: true,
    space_after_mark: false,
    trig_power_on_name: true,
    compact_args: true,
    symbol,
    exponent: superscript,
    func,
};

fn symbol(name: &str) -> String {
    match name {
        "pi" => "π".to_owned(),
        _ => name.to_owned(),
    }
}

/// `n` in superscript digits: `12` → `¹²`.
/// `n` in Unicode superscript digits: `12` → `¹²`.
pub fn superscript(n: u32) -> String {
    const DIGITS: [char; 10] = ['⁰', '¹', '²', '³', '⁴', '⁵', '⁶', '⁷', '⁸', '⁹'];
    n.to_string().bytes().map(|b| DIGITS[usize::from(b - b'0')]).collect()
}

fn func(f: Func) -> FuncForm {
    match f {
        Func::Sqrt => FuncForm::Prefix("√"),
        Func::Abs => FuncForm::Enclose("|", "|"),
        _ => FuncForm::Prefix(f.name()),
    }
}

#[cfg(test)]
mod tests {
    use super::super::fixtures::{self, render};
    use super::super::unicode;

    #[test]
    fn squared_sines() {
        insta::assert_snapshot!(render(fixtures::squared_sines, unicode), @"sin²q2 + sin²q3");
    }

    #[test]
    fn planar_3r_n_j() {
        insta::assert_snapshot!(render(fixtures::planar_3r_n_j, unicode), @r"
        r2 r3 sin q3
        −r3 (r1 sin(q2+q3) + r2 sin q3)
        r1 (r2 sin q2 + r3 sin(q2+q3))
        ");
    }

    #[test]
    fn fractions() {
        insta::assert_snapshot!(render(fixtures::fractions, unicode), @r"
        r1/(r2 + r3)
        1/sin q2
        sin(q2)/r1
        r1/sin q2
        1/x²
        r1/(r2 sin q2)
        sin²(q2)/(r2 + r3)
        r1 sin(q2)/(r2 + r3)
        1/(r1 x)
        ");
    }

    #[test]
    fn coefficients() {
        insta::assert_snapshot!(render(fixtures::coefficients, unicode), @r"
        3 r1/2
        x/2
        −x/2
        r1 − 3 x y/4
        −5/3
        1/2 + x
        2 x/(3 y)
        ");
    }

    #[test]
    fn signs() {
        insta::assert_snapshot!(render(fixtures::signs, unicode), @r"
        a − b
        −a + b
        −a − b + c
        −a
        a − 2 b
        −a²
        ");
    }

    #[test]
    fn roots_and_pi() {
        insta::assert_snapshot!(render(fixtures::roots_and_pi, unicode), @r"
        √(r1² + r2²)
        √2
        √x
        (√x)³
        sin(π/2+q1)
        2 π r1
        π²
        ");
    }

    #[test]
    fn functions() {
        insta::assert_snapshot!(render(fixtures::functions, unicode), @r"
        sin(cos q1)
        exp(√x)
        ln(|x|)
        cos³(q1+q2)
        cos(q1−2q2)
        sin(−q1)
        (ln x)²
        |x|²
        x (r1 + r2) sin q1 cos q2
        sign q12
        ");
    }

    #[test]
    fn superscripts_have_every_digit() {
        assert_eq!(super::superscript(1234567890), "¹²³⁴⁵⁶⁷⁸⁹⁰");
    }
}
