//! The LaTeX notation: math-mode source for papers and reports.
//!
//! Symbols with a numeric suffix get a subscript (`q12` → `q_{12}`), fractions are
//! `\frac{…}{…}`, grouping uses `\left(…\right)`, and functions are the standard operators
//! (`\sin^{2} q_{2}`, `\sqrt{…}`). The layout itself is the shared engine's, in `mod.rs`.

use super::{Fraction, FuncForm, Style};
use crate::expr::Func;

/// The LaTeX style table.
pub(super) const STYLE: Style = Style {
    minus: "-",
    times: " ",
    times_numbers: " \\cdot ",
    open: "\\left(",
    close: "\\right)",
    fraction: Fraction::Stacked("\\frac{", "}{", "}"),
    bare_args: true,
    space_after_mark: true,
    trig_power_on_name: true,
    compact_args: false,
    symbol,
    exponent,
    func,
};

/// `pi` → `\pi`, `q12` → `q_{12}`; other names as they are.
fn symbol(name: &str) -> String {
    if name == "pi" {
        return "\\pi".to_owned();
    }
    let head = name.trim_end_matches(|c: char| c.is_ascii_digit());
    match &name[head.len()..] {
        digits if !digits.is_empty() && !head.is_empty() => format!("{head}_{{{digits}}}"),
        _ => name.to_owned(),
    }
}

fn exponent(n: u32) -> String {
    format!("^{{{n}}}")
}

fn func(f: Func) -> FuncForm {
    match f {
        Func::Sin => FuncForm::Prefix("\\sin"),
        Func::Cos => FuncForm::Prefix("\\cos"),
        Func::Exp => FuncForm::Prefix("\\exp"),
        Func::Ln => FuncForm::Prefix("\\ln"),
        Func::Sign => FuncForm::Prefix("\\operatorname{sign}"),
        Func::Sqrt => FuncForm::Enclose("\\sqrt{", "}"),
        Func::Abs => FuncForm::Enclose("\\left|", "\\right|"),
    }
}

#[cfg(test)]
mod tests {
    use super::super::fixtures::{self, render};
    use super::super::{latex, Printer};
    use crate::expr::Graph;

    #[test]
    fn squared_sines() {
        insta::assert_snapshot!(
            render(fixtures::squared_sines, latex),
            @r"\sin^{2} q_{2} + \sin^{2} q_{3}"
        );
    }

    #[test]
    fn planar_3r_n_j() {
        insta::assert_snapshot!(render(fixtures::planar_3r_n_j, latex), @r"
        r_{2} r_{3} \sin q_{3}
        -r_{3} \left(r_{1} \sin\left(q_{2} + q_{3}\right) + r_{2} \sin q_{3}\right)
        r_{1} \left(r_{2} \sin q_{2} + r_{3} \sin\left(q_{2} + q_{3}\right)\right)
        ");
    }

    #[test]
    fn fractions() {
        insta::assert_snapshot!(render(fixtures::fractions, latex), @r"
        \frac{r_{1}}{r_{2} + r_{3}}
        \frac{1}{\sin q_{2}}
        \frac{\sin q_{2}}{r_{1}}
        \frac{r_{1}}{\sin q_{2}}
        \frac{1}{x^{2}}
        \frac{r_{1}}{r_{2} \sin q_{2}}
        \frac{\sin^{2} q_{2}}{r_{2} + r_{3}}
        \frac{r_{1} \sin q_{2}}{r_{2} + r_{3}}
        \frac{1}{r_{1} x}
        ");
    }

    #[test]
    fn coefficients() {
        insta::assert_snapshot!(render(fixtures::coefficients, latex), @r"
        \frac{3 r_{1}}{2}
        \frac{x}{2}
        -\frac{x}{2}
        r_{1} - \frac{3 x y}{4}
        -\frac{5}{3}
        \frac{1}{2} + x
        \frac{2 x}{3 y}
        ");
    }

    #[test]
    fn signs() {
        insta::assert_snapshot!(render(fixtures::signs, latex), @r"
        a - b
        -a + b
        -a - b + c
        -a
        a - 2 b
        -a^{2}
        ");
    }

    #[test]
    fn roots_and_pi() {
        insta::assert_snapshot!(render(fixtures::roots_and_pi, latex), @r"
        \sqrt{r_{1}^{2} + r_{2}^{2}}
        \sqrt{2}
        \sqrt{x}
        \sqrt{x}^{3}
        \sin\left(\frac{\pi}{2} + q_{1}\right)
        2 \pi r_{1}
        \pi^{2}
        ");
    }

    #[test]
    fn functions() {
        insta::assert_snapshot!(render(fixtures::functions, latex), @r"
        \sin\left(\cos q_{1}\right)
        \exp\left(\sqrt{x}\right)
        \ln\left(\left|x\right|\right)
        \cos^{3}\left(q_{1} + q_{2}\right)
        \cos\left(q_{1} - 2 q_{2}\right)
        \sin\left(-q_{1}\right)
        \left(\ln x\right)^{2}
        \left|x\right|^{2}
        x \left(r_{1} + r_{2}\right) \sin q_{1} \cos q_{2}
        \operatorname{sign} q_{12}
        ");
    }

    #[test]
    fn subscripts_only_for_a_numeric_suffix() {
        let names = ["q12", "r1", "theta", "x", "l2a", "pi"].map(super::symbol);
        assert_eq!(names, ["q_{12}", "r_{1}", "theta", "x", "l2a", "\\pi"]);
    }

    /// Juxtaposition never fuses two numbers. The constructors never put two numbers side by
    /// side, so this checks the rule on the engine directly.
    #[test]
    fn numbers_are_separated_by_cdot() {
        let g = Graph::new();
        let printer = Printer::new(&g, &super::STYLE);
        let items = ["2", "3", "x"].map(str::to_owned);
        assert_eq!(printer.join(&items, false), r"2 \cdot 3 x");
    }
}
