//! A straight-line [`Program`] as Rust tokens: one `let` per instruction, no branches.
//!
//! Inputs are destructured from fixed-size arrays (`let [q1, q2, q3] = *q;`), so the body has
//! no indexing; the sines and cosines of the joint variables come from one call, `([s1, s2],
//! [c1, c2]) = ::kinsym::angle::sin_cos_n([q1, q2]);` (`std` `f64` kernels: kinsym's own,
//! branch-free and vectorised, which the C header repeats operation for operation), every
//! other `sin_cos` becomes `(s12, c12) = ::kinsym::angle::sin_cos(q12);` (`q12.sin_cos()` in
//! `f32`, `libm` for `no_std`); other slots are named
//! `t1, t2, …` in order of definition unless the program gave them a name (`s12`, `c123`).
//! Constants are written as exact decimal `f64` literals (the shortest representation that
//! reads back to the same bits), negative ones parenthesised.
//!
//! The values are declared without initialiser, [`GROUP`] or more at a time (`let [s1, c1,
//! t1]: [f64; 3];`), and assigned once each below their declaration. A `let` per value would
//! open one lexical scope per value, each nested in the one before: LLVM builds the debug
//! information of nested scopes recursively, and a solver with a few thousand values (a planar
//! 10R) overflowed rustc's stack in the default dev profile. Grouped, the nesting depth is the
//! number of groups, at most [`MAX_GROUPS`] whatever the size, and the optimised code is the
//! same (each value is still assigned exactly once).

use proc_macro2::{Ident, Literal, Span, TokenStream};
use quote::quote;
use rustc_hash::FxHashSet;

use crate::expr::Func;
use crate::lower::{Instr, Operand, Program};

use super::target::{Float, Target};

/// The tokens of the program's body, and the expressions of its outputs.
pub(crate) struct Body {
    /// The declarations and assignments of the values.
    pub statements: TokenStream,
    /// One expression per output, in order.
    pub outputs: Vec<TokenStream>,
    /// The destructuring pattern of each input array (`[q1, _, q3]`: unused entries are `_`).
    pub patterns: Vec<TokenStream>,
}

fn ident(name: &str) -> Ident {
    Ident::new(name, Span::call_site())
}

/// The Rust type of `fl` as a token (`f64`, `f32`).
pub(crate) fn float_type(fl: Float) -> TokenStream {
    let ty = ident(fl.name());
    quote!(#ty)
}

/// A literal of type `fl` as a list item or initializer (`-2.5`, no parentheses).
pub(crate) fn float_item(value: f64, fl: Float) -> TokenStream {
    if value.is_finite() && value.is_sign_negative() {
        let magnitude = magnitude(value.abs(), fl);
        return quote!(-#magnitude);
    }
    float(value, fl)
}

/// A literal of type `fl` (the value rounded to it); negative values in parentheses so they
/// bind as one operand.
pub(crate) fn float(value: f64, fl: Float) -> TokenStream {
    let ty = float_type(fl);
    if value.is_nan() {
        return quote!(#ty::NAN);
    }
    if value.is_infinite() {
        return if value > 0.0 { quote!(#ty::INFINITY) } else { quote!(#ty::NEG_INFINITY) };
    }
    let magnitude = magnitude(value.abs(), fl);
    if value.is_sign_negative() {
        quote!((-#magnitude))
    } else {
        magnitude
    }
}

/// The constants of `core::f64::consts` that clippy's `approx_constant` (deny by default) knows.
const NAMED: [(f64, &str); 19] = {
    use std::f64::consts as c;
    [
        (c::PI, "PI"),
        (c::TAU, "TAU"),
        (c::E, "E"),
        (c::FRAC_1_PI, "FRAC_1_PI"),
        (c::FRAC_1_SQRT_2, "FRAC_1_SQRT_2"),
        (c::FRAC_2_PI, "FRAC_2_PI"),
        (c::FRAC_2_SQRT_PI, "FRAC_2_SQRT_PI"),
        (c::FRAC_PI_2, "FRAC_PI_2"),
        (c::FRAC_PI_3, "FRAC_PI_3"),
        (c::FRAC_PI_4, "FRAC_PI_4"),
        (c::FRAC_PI_6, "FRAC_PI_6"),
        (c::FRAC_PI_8, "FRAC_PI_8"),
        (c::LN_2, "LN_2"),
        (c::LN_10, "LN_10"),
        (c::LOG2_10, "LOG2_10"),
        (c::LOG2_E, "LOG2_E"),
        (c::LOG10_2, "LOG10_2"),
        (c::LOG10_E, "LOG10_E"),
        (c::SQRT_2, "SQRT_2"),
    ]
};

/// Further constants the lint knows, with no stable name in `core` (Euler's γ, the golden ratio).
const UNNAMED: [f64; 2] = [0.577_215_664_901_532_9, 1.618_033_988_749_895];

/// A non-negative finite value as a token of type `fl`: the named constant where it is one
/// exactly (π/2 of a joint limit reads `::core::f64::consts::FRAC_PI_2`); the bits where the
/// shortest decimal would look to clippy like a rounded constant (a link of 3.14 is not π:
/// `f64::from_bits` keeps it exact and the lint quiet); the shortest decimal otherwise. In
/// `f32` the value is first rounded to single precision and printed with the digits that type
/// holds (more would trip clippy's `excessive_precision`).
fn magnitude(value: f64, fl: Float) -> TokenStream {
    let value = fl.round(value);
    let ty = float_type(fl);
    if let Some((_, name)) = NAMED.iter().find(|(k, _)| fl.round(*k) == value) {
        let name = ident(name);
        return quote!(::core::#ty::consts::#name);
    }
    let (lit, bits) = match fl {
        Float::F64 => (Literal::f64_unsuffixed(value), Literal::u64_unsuffixed(value.to_bits())),
        Float::F32 => {
            // Exact: `value` was rounded to single precision above.
            #[allow(clippy::cast_possible_truncation)]
            let single = value as f32;
            (Literal::f32_unsuffixed(single), Literal::u32_unsuffixed(single.to_bits()))
        }
    };
    let text = lit.to_string();
    let constants = NAMED.iter().map(|(k, _)| *k).chain(UNNAMED);
    if constants.into_iter().any(|k| looks_like(&text, k)) {
        return quote!(#ty::from_bits(#bits));
    }
    quote!(#lit)
}

/// Whether the decimal `text` reads as `constant` cut or rounded to its digits: more than three
/// characters (the lint's shortest, for π and τ; it wants more for the others, so this errs on
/// the safe side) that begin the constant's digits, or equal it rounded to as many decimals.
fn looks_like(text: &str, constant: f64) -> bool {
    if text.len() <= 3 {
        return false;
    }
    let decimals = text.split_once('.').map_or(0, |(_, f)| f.len());
    constant.to_string().starts_with(text) || format!("{constant:.decimals$}") == text
}

/// `(e)` → `e`, for an inlined expression that ends up on its own.
fn strip_parens(ts: TokenStream) -> TokenStream {
    let mut it = ts.clone().into_iter();
    match (it.next(), it.next()) {
        (Some(proc_macro2::TokenTree::Group(g)), None)
            if g.delimiter() == proc_macro2::Delimiter::Parenthesis =>
        {
            g.stream()
        }
        _ => ts,
    }
}

/// How deeply single-use temporaries may nest inside one expression.
const MAX_INLINE_DEPTH: usize = 4;

/// How many values one declaration introduces at least (see the module docs).
const GROUP: usize = 64;

/// How many declarations a body has at most: larger programs get larger groups, so that the
/// nesting depth of scopes stays bounded whatever the size.
const MAX_GROUPS: usize = 256;

/// The statements of a body: each assignment with the values it defines, declared in groups
/// just before the first assignment of the group.
struct Statements {
    /// Values per declaration.
    group: usize,
    /// Their type.
    ty: TokenStream,
    done: TokenStream,
    pending_names: Vec<Ident>,
    pending: TokenStream,
}

impl Statements {
    /// Statements for at most `values` values.
    fn new(values: usize, fl: Float) -> Statements {
        Statements {
            group: GROUP.max(values.div_ceil(MAX_GROUPS)),
            ty: float_type(fl),
            done: TokenStream::new(),
            pending_names: Vec::new(),
            pending: TokenStream::new(),
        }
    }

    /// Adds `assignment`, which defines `defined` (one name, or the pair of a `sin_cos`).
    fn push(&mut self, defined: &[Ident], assignment: TokenStream) {
        if self.pending_names.len() + defined.len() > self.group {
            self.flush();
        }
        self.pending_names.extend_from_slice(defined);
        self.pending.extend(assignment);
    }

    fn flush(&mut self) {
        if self.pending_names.is_empty() {
            return;
        }
        let names = std::mem::take(&mut self.pending_names);
        let len = Literal::usize_unsuffixed(names.len());
        let assignments = std::mem::take(&mut self.pending);
        let ty = &self.ty;
        self.done.extend(quote! {
            let [#(#names),*]: [#ty; #len];
            #assignments
        });
    }

    fn finish(mut self) -> TokenStream {
        self.flush();
        self.done
    }
}

fn instr_operands(i: &Instr) -> Vec<Operand> {
    match i {
        Instr::SinCos(a) | Instr::Neg(a) | Instr::Func(_, a) => vec![*a],
        Instr::Add(a, b) | Instr::Sub(a, b) | Instr::Mul(a, b) | Instr::Div(a, b) => vec![*a, *b],
        Instr::Input { .. } | Instr::Cos => Vec::new(),
    }
}

/// The names taken in a body, and fresh ones: the program's own name where it is free,
/// otherwise the next free `t1, t2, …`. Shared by the Rust and C printers.
pub(super) struct Names {
    used: FxHashSet<String>,
    temp: usize,
}

impl Names {
    /// Names with `taken` already in use (the inputs').
    pub(super) fn new(taken: impl IntoIterator<Item = String>) -> Names {
        Names { used: taken.into_iter().collect(), temp: 0 }
    }

    /// The program's name `wanted` if it is free, else the next free temporary.
    pub(super) fn fresh(&mut self, wanted: Option<&String>) -> String {
        if let Some(w) = wanted {
            if self.used.insert(w.clone()) {
                return w.clone();
            }
        }
        loop {
            self.temp += 1;
            let candidate = format!("t{}", self.temp);
            if self.used.insert(candidate.clone()) {
                return candidate;
            }
        }
    }
}

/// An operand as tokens: the expression of its slot, or the constant.
fn operand(o: &Operand, names: &[TokenStream], fl: Float) -> TokenStream {
    match o {
        Operand::Slot(s) => names[*s as usize].clone(),
        Operand::Const(c) => float(*c, fl),
    }
}

/// The call of a `libm` function for `fl` (`::libm::sin`, `::libm::sinf`).
fn libm(name: &str, fl: Float) -> TokenStream {
    let f = ident(&match fl {
        Float::F64 => name.to_owned(),
        Float::F32 => format!("{name}f"),
    });
    quote!(::libm::#f)
}

/// The expression computed by an arithmetic or function instruction (not `Input`, `SinCos` or
/// `Cos`, which name their values themselves), over its operands' tokens.
fn value(instr: &Instr, names: &[TokenStream], target: Target) -> TokenStream {
    let fl = target.float;
    let operand = |o: &Operand, names: &[TokenStream]| operand(o, names, fl);
    match instr {
        Instr::Add(a, b) => {
            let (a, b) = (operand(a, names), operand(b, names));
            quote!(#a + #b)
        }
        Instr::Sub(a, b) => {
            let (a, b) = (operand(a, names), operand(b, names));
            quote!(#a - #b)
        }
        Instr::Mul(a, b) => {
            let (a, b) = (operand(a, names), operand(b, names));
            quote!(#a * #b)
        }
        Instr::Div(a, b) => {
            let (a, b) = (operand(a, names), operand(b, names));
            quote!(#a / #b)
        }
        Instr::Neg(a) => {
            let a = operand(a, names);
            quote!(-#a)
        }
        Instr::Func(f, a) if target.no_std => {
            // A function argument needs no parentheses of its own (`unused_parens`).
            let a = strip_parens(operand(a, names));
            let ty = float_type(fl);
            let name = match f {
                Func::Sin => "sin",
                Func::Cos => "cos",
                Func::Sqrt => "sqrt",
                Func::Exp => "exp",
                Func::Ln => "log",
                Func::Abs => "fabs",
                Func::Sign => {
                    let copysign = libm("copysign", fl);
                    return quote!((#copysign(1.0, #a) * #ty::from(u8::from((#a) != 0.0))));
                }
            };
            let call = libm(name, fl);
            quote!(#call(#a))
        }
        Instr::Func(f, a) => {
            let a = operand(a, names);
            let ty = float_type(fl);
            match f {
                Func::Sin => quote!(#a.sin()),
                Func::Cos => quote!(#a.cos()),
                Func::Sqrt => quote!(#a.sqrt()),
                Func::Exp => quote!(#a.exp()),
                Func::Ln => quote!(#a.ln()),
                Func::Abs => quote!(#a.abs()),
                // sign(0) = 0, unlike f64::signum; still branch-free.
                Func::Sign => quote!((#a.signum() * #ty::from(u8::from(#a != 0.0)))),
            }
        }
        // Named by `body` itself.
        Instr::Input { .. } | Instr::SinCos(_) | Instr::Cos => quote!(::core::f64::NAN),
    }
}

/// The destructuring pattern of each input array: the entries used by name, the others `_`.
fn patterns(input_names: &[Vec<String>], input_used: &[Vec<bool>]) -> Vec<TokenStream> {
    input_names
        .iter()
        .zip(input_used)
        .map(|(names, used)| {
            let items = names.iter().zip(used).map(|(n, &u)| {
                if u {
                    let id = ident(n);
                    quote!(#id)
                } else {
                    quote!(_)
                }
            });
            quote!([#(#items),*])
        })
        .collect()
}

/// The program being lowered and what is known so far: one expression and one nesting depth
/// (0 for a named value) per slot.
struct Lowering<'a> {
    program: &'a Program,
    uses: Vec<usize>,
    names: Vec<TokenStream>,
    depth: Vec<usize>,
    taken: Names,
    statements: Statements,
    target: Target,
    /// The `SinCos` slots of joint variables (inputs) computed by one call of
    /// `::kinsym::angle::sin_cos_n` ([`Target::kinsym_sin_cos`]), with their names once that
    /// call is written (at the first of them).
    hoisted: Vec<usize>,
    hoisted_names: Vec<(String, String)>,
    /// The Rust names of the inputs' entries.
    input_names: &'a [Vec<String>],
}

impl Lowering<'_> {
    /// The `sin_cos` of slot `i` (its cosine is slot `i + 1`): one call for both when both are
    /// needed, otherwise only the one that is.
    fn sin_cos(&mut self, i: usize, arg: &Operand) {
        if let Some(k) = self.hoisted.iter().position(|&h| h == i) {
            return self.hoisted_sin_cos(k);
        }
        let p = self.program;
        let s = self.taken.fresh(p.names[i].as_ref());
        let c = self.taken.fresh(p.names.get(i + 1).and_then(|n| n.as_ref()));
        let (si, ci) = (ident(&s), ident(&c));
        let (fl, no_std) = (self.target.float, self.target.no_std);
        let arg = operand(arg, &self.names, fl);
        let (sin_used, cos_used) = (self.uses[i] > 0, self.uses.get(i + 1).is_some_and(|&u| u > 0));
        let own = self.target.kinsym_sin_cos();
        let call = |name: &str, method: TokenStream| {
            if own {
                // kinsym's own, as the C header's: both at once, the one wanted taken.
                let arg = strip_parens(arg.clone());
                let both = quote!(::kinsym::angle::sin_cos(#arg));
                match name {
                    "sin" => quote!(#both.0),
                    "cos" => quote!(#both.1),
                    _ => both,
                }
            } else if no_std {
                let f = libm(name, fl);
                let arg = strip_parens(arg.clone());
                quote!(#f(#arg))
            } else {
                quote!(#arg.#method())
            }
        };
        match (sin_used, cos_used) {
            (true, false) => {
                let sin = call("sin", quote!(sin));
                self.statements.push(std::slice::from_ref(&si), quote!(#si = #sin;))
            }
            (false, true) => {
                let cos = call("cos", quote!(cos));
                self.statements.push(std::slice::from_ref(&ci), quote!(#ci = #cos;))
            }
            _ => {
                let both = call("sincos", quote!(sin_cos));
                self.statements.push(&[si.clone(), ci.clone()], quote!((#si, #ci) = #both;))
            }
        }
        self.names.push(quote!(#si));
        // The cosine slot is the next instruction; its name is fixed here.
        self.names.push(quote!(#ci));
        self.depth.extend([0, 0]);
    }

    /// The names of hoisted `SinCos` number `k` (slot `self.hoisted[k]`); at the first, the one
    /// statement that computes them all, `([s1, s2], [c1, c2]) =
    /// ::kinsym::angle::sin_cos_n([q1, q2]);` (an unused sine or cosine is `_`). Its arguments
    /// are inputs, defined before any statement.
    fn hoisted_sin_cos(&mut self, k: usize) {
        let p = self.program;
        if self.hoisted_names.is_empty() {
            let mut args = Vec::new();
            let (mut sines, mut cosines, mut defined) = (Vec::new(), Vec::new(), Vec::new());
            for &h in &self.hoisted {
                let s = self.taken.fresh(p.names[h].as_ref());
                let c = self.taken.fresh(p.names.get(h + 1).and_then(|n| n.as_ref()));
                // The angle is an input, named by the caller (its slot may come later).
                if let Some((array, index)) = joint_angle(p, h) {
                    let id = ident(&self.input_names[array][index]);
                    args.push(quote!(#id));
                }
                for (name, slot, list) in [(&s, h, &mut sines), (&c, h + 1, &mut cosines)] {
                    if self.uses.get(slot).is_some_and(|&u| u > 0) {
                        let id = ident(name);
                        list.push(quote!(#id));
                        defined.push(id);
                    } else {
                        list.push(quote!(_));
                    }
                }
                self.hoisted_names.push((s, c));
            }
            self.statements.push(
                &defined,
                quote!(([#(#sines),*], [#(#cosines),*]) = ::kinsym::angle::sin_cos_n([#(#args),*]);),
            );
        }
        let (s, c) = &self.hoisted_names[k];
        let (si, ci) = (ident(s), ident(c));
        self.names.push(quote!(#si));
        self.names.push(quote!(#ci));
        self.depth.extend([0, 0]);
    }

    /// An arithmetic or function instruction at slot `i`. A temporary read once, and not named
    /// by the program, is written into its reader (`let t3 = a * b + c;`), up to a small
    /// nesting depth, so the source stays short without hiding shared values behind repeated
    /// text.
    fn arithmetic(&mut self, i: usize, instr: &Instr) {
        let value = value(instr, &self.names, self.target);
        let operand_depth = instr_operands(instr)
            .iter()
            .filter_map(|o| match o {
                Operand::Slot(s) => Some(self.depth[*s as usize]),
                Operand::Const(_) => None,
            })
            .max()
            .unwrap_or(0);
        let p = self.program;
        if self.uses[i] == 1 && p.names[i].is_none() && operand_depth < MAX_INLINE_DEPTH {
            self.names.push(quote!((#value)));
            self.depth.push(operand_depth + 1);
        } else {
            let name = self.taken.fresh(p.names[i].as_ref());
            let id = ident(&name);
            self.statements.push(std::slice::from_ref(&id), quote!(#id = #value;));
            self.names.push(quote!(#id));
            self.depth.push(0);
        }
    }
}

/// The input entry (array, index) whose `sin_cos` instruction `i` is, if it is one of an input:
/// the angles [`Lowering::hoisted_sin_cos`] computes in one call.
fn joint_angle(p: &Program, i: usize) -> Option<(usize, usize)> {
    match p.instrs[i] {
        Instr::SinCos(Operand::Slot(a)) => match p.instrs[a as usize] {
            Instr::Input { array, index } => Some((array, index)),
            _ => None,
        },
        _ => None,
    }
}

/// Lowers the program to statements for `target` (its float type; `libm` calls instead of
/// `std`'s methods when `no_std`). `input_names[a]` are the Rust names of input array `a`'s
/// entries (the caller destructures the arrays into them).
pub(crate) fn body(program: &Program, input_names: &[Vec<String>], target: Target) -> Body {
    let mut l = Lowering {
        program,
        uses: program.uses(),
        names: Vec::with_capacity(program.instrs.len()),
        depth: Vec::with_capacity(program.instrs.len()),
        taken: Names::new(input_names.iter().flatten().cloned()),
        statements: Statements::new(program.instrs.len(), target.float),
        target,
        hoisted: if target.kinsym_sin_cos() {
            (0..program.instrs.len()).filter(|&i| joint_angle(program, i).is_some()).collect()
        } else {
            Vec::new()
        },
        hoisted_names: Vec::new(),
        input_names,
    };
    let mut input_used: Vec<Vec<bool>> = input_names.iter().map(|n| vec![false; n.len()]).collect();
    for (i, instr) in program.instrs.iter().enumerate() {
        match instr {
            Instr::Input { array, index } => {
                let id = ident(&input_names[*array][*index]);
                input_used[*array][*index] |= l.uses[i] > 0;
                l.names.push(quote!(#id));
                l.depth.push(0);
            }
            Instr::SinCos(a) => l.sin_cos(i, a),
            // Filled with its SinCos.
            Instr::Cos => {}
            other => l.arithmetic(i, other),
        }
    }
    let outputs =
        program.outputs.iter().map(|o| strip_parens(operand(o, &l.names, target.float))).collect();
    let patterns = patterns(input_names, &input_used);
    Body { statements: l.statements.finish(), outputs, patterns }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Constants that clippy's `approx_constant` would reject never appear as such: exact ones by
    /// name, look-alikes by their bits (still exact); other values stay plain decimals.
    #[test]
    fn literals_pass_approx_constant() {
        let shown = |v: f64| float(v, Float::F64).to_string().replace(' ', "");
        assert_eq!(shown(std::f64::consts::FRAC_PI_2), "::core::f64::consts::FRAC_PI_2");
        assert_eq!(shown(-std::f64::consts::PI), "(-::core::f64::consts::PI)");
        // As text: written as literals here, clippy would reject them in this file too.
        for text in ["3.14", "3.1416", "0.7071", "2.718", "1.5708", "1.618"] {
            let v: f64 = text.parse().unwrap();
            assert_eq!(shown(v), format!("f64::from_bits({})", v.to_bits()), "{v}");
        }
        for (v, text) in
            [(0.7, "0.7"), (3.1, "3.1"), (0.126, "0.126"), (2.0, "2.0"), (0.36, "0.36")]
        {
            assert_eq!(shown(v), text);
        }
    }
}
