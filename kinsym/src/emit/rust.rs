//! A straight-line [`Program`] as Rust tokens: one `let` per instruction, no branches.
//!
//! Inputs are destructured from fixed-size arrays (`let [q1, q2, q3] = *q;`), so the body has
//! no indexing; every `sin_cos` becomes `let (s1, c1) = q1.sin_cos();`; other slots are named
//! `t1, t2, …` in order of definition unless the program gave them a name (`s12`, `c123`).
//! Constants are written as exact decimal `f64` literals (the shortest representation that
//! reads back to the same bits), negative ones parenthesised.

use proc_macro2::{Ident, Literal, Span, TokenStream};
use quote::quote;
use rustc_hash::FxHashSet;

use crate::cse::{Instr, Operand, Program};
use crate::expr::Func;

/// The tokens of the program's body, and the expressions of its outputs.
pub(crate) struct Body {
    /// `let` statements.
    pub statements: TokenStream,
    /// One expression per output, in order.
    pub outputs: Vec<TokenStream>,
    /// The destructuring pattern of each input array (`[q1, _, q3]`: unused entries are `_`).
    pub patterns: Vec<TokenStream>,
}

fn ident(name: &str) -> Ident {
    Ident::new(name, Span::call_site())
}

/// An `f64` literal; negative values in parentheses so they bind as one operand.
pub(crate) fn float(value: f64) -> TokenStream {
    if value.is_nan() {
        return quote!(::core::f64::NAN);
    }
    if value.is_infinite() {
        return if value > 0.0 {
            quote!(::core::f64::INFINITY)
        } else {
            quote!(::core::f64::NEG_INFINITY)
        };
    }
    let lit = Literal::f64_unsuffixed(value.abs());
    if value.is_sign_negative() {
        quote!((-#lit))
    } else {
        quote!(#lit)
    }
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

fn instr_operands(i: &Instr) -> Vec<Operand> {
    match i {
        Instr::SinCos(a) | Instr::Neg(a) | Instr::Func(_, a) => vec![*a],
        Instr::Add(a, b) | Instr::Sub(a, b) | Instr::Mul(a, b) | Instr::Div(a, b) => vec![*a, *b],
        Instr::Input { .. } | Instr::Cos => Vec::new(),
    }
}

/// Lowers the program to statements. `input_names[a]` are the Rust names of input array `a`'s
/// entries (the caller destructures the arrays into them).
pub(crate) fn body(program: &Program, input_names: &[Vec<String>]) -> Body {
    let mut names: Vec<TokenStream> = Vec::with_capacity(program.instrs.len());
    let mut used: FxHashSet<String> = input_names.iter().flatten().cloned().collect();
    let mut statements = TokenStream::new();
    let mut temp = 0usize;
    let mut fresh = |wanted: Option<&String>, used: &mut FxHashSet<String>| -> String {
        if let Some(w) = wanted {
            if used.insert(w.clone()) {
                return w.clone();
            }
        }
        loop {
            temp += 1;
            let candidate = format!("t{temp}");
            if used.insert(candidate.clone()) {
                return candidate;
            }
        }
    };
    let operand = |o: &Operand, names: &[TokenStream]| -> TokenStream {
        match o {
            Operand::Slot(s) => names[*s as usize].clone(),
            Operand::Const(c) => float(*c),
        }
    };
    let uses = program.uses();
    // Nesting depth of each slot's expression (0 for a named `let`).
    let mut depth: Vec<usize> = Vec::with_capacity(program.instrs.len());
    let mut input_used: Vec<Vec<bool>> = input_names.iter().map(|n| vec![false; n.len()]).collect();
    for (i, instr) in program.instrs.iter().enumerate() {
        match instr {
            Instr::Input { array, index } => {
                let id = ident(&input_names[*array][*index]);
                input_used[*array][*index] |= uses[i] > 0;
                names.push(quote!(#id));
            }
            Instr::SinCos(a) => {
                let s = fresh(program.names[i].as_ref(), &mut used);
                let c = fresh(program.names.get(i + 1).and_then(|n| n.as_ref()), &mut used);
                let (si, ci) = (ident(&s), ident(&c));
                let arg = operand(a, &names);
                // One call for both when both are needed; otherwise only the one that is.
                let (sin_used, cos_used) = (uses[i] > 0, uses.get(i + 1).is_some_and(|&u| u > 0));
                statements.extend(match (sin_used, cos_used) {
                    (true, false) => quote!(let #si = #arg.sin();),
                    (false, true) => quote!(let #ci = #arg.cos();),
                    _ => quote!(let (#si, #ci) = #arg.sin_cos();),
                });
                names.push(quote!(#si));
                // The cosine slot is the next instruction; its name is fixed here.
                names.push(quote!(#ci));
            }
            Instr::Cos => {}
            other => {
                let value = match other {
                    Instr::Add(a, b) => {
                        let (a, b) = (operand(a, &names), operand(b, &names));
                        quote!(#a + #b)
                    }
                    Instr::Sub(a, b) => {
                        let (a, b) = (operand(a, &names), operand(b, &names));
                        quote!(#a - #b)
                    }
                    Instr::Mul(a, b) => {
                        let (a, b) = (operand(a, &names), operand(b, &names));
                        quote!(#a * #b)
                    }
                    Instr::Div(a, b) => {
                        let (a, b) = (operand(a, &names), operand(b, &names));
                        quote!(#a / #b)
                    }
                    Instr::Neg(a) => {
                        let a = operand(a, &names);
                        quote!(-#a)
                    }
                    Instr::Func(f, a) => {
                        let a = operand(a, &names);
                        match f {
                            Func::Sin => quote!(#a.sin()),
                            Func::Cos => quote!(#a.cos()),
                            Func::Sqrt => quote!(#a.sqrt()),
                            Func::Exp => quote!(#a.exp()),
                            Func::Ln => quote!(#a.ln()),
                            Func::Abs => quote!(#a.abs()),
                            // sign(0) = 0, unlike f64::signum; still branch-free.
                            Func::Sign => quote!((#a.signum() * f64::from(u8::from(#a != 0.0)))),
                        }
                    }
                    // Handled by their own arms above.
                    Instr::Input { .. } | Instr::SinCos(_) | Instr::Cos => quote!(::core::f64::NAN),
                };
                // A temporary read once, and not named by the program, is written into its
                // reader (`let t3 = a * b + c;`), up to a small nesting depth, so the source
                // stays short without hiding shared values behind repeated text.
                let operand_depth = instr_operands(other)
                    .iter()
                    .filter_map(|o| match o {
                        Operand::Slot(s) => Some(depth[*s as usize]),
                        Operand::Const(_) => None,
                    })
                    .max()
                    .unwrap_or(0);
                if uses[i] == 1 && program.names[i].is_none() && operand_depth < MAX_INLINE_DEPTH {
                    names.push(quote!((#value)));
                    depth.push(operand_depth + 1);
                } else {
                    let name = fresh(program.names[i].as_ref(), &mut used);
                    let id = ident(&name);
                    statements.extend(quote!(let #id = #value;));
                    names.push(quote!(#id));
                    depth.push(0);
                }
                continue;
            }
        }
        // Inputs and sin_cos pairs are named; the Cos slot was filled with its SinCos.
        match instr {
            Instr::Cos => {}
            Instr::SinCos(_) => depth.extend([0, 0]),
            _ => depth.push(0),
        }
    }
    let outputs = program.outputs.iter().map(|o| strip_parens(operand(o, &names))).collect();
    let patterns = input_names
        .iter()
        .zip(&input_used)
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
        .collect();
    Body { statements, outputs, patterns }
}
