//! `#[kinsym(robot = "…", objective = "…", task = "…", base = "…", tip = "…", float = "f32",
//! no_std)]`, with the span of every value kept for error messages.

use syn::{DeriveInput, LitStr};

/// The parsed attribute.
pub struct Attrs {
    pub robot: LitStr,
    pub objective: LitStr,
    pub task: Option<LitStr>,
    pub base: Option<LitStr>,
    pub tip: Option<LitStr>,
    /// `float = "f64" | "f32"`.
    pub float: Option<LitStr>,
    /// The `no_std` flag, where it was written.
    pub no_std: Option<proc_macro2::Span>,
}

/// Reads the `kinsym` attributes of the input, collecting every error.
pub fn parse(input: &DeriveInput) -> syn::Result<Attrs> {
    let (mut robot, mut objective, mut task, mut base, mut tip) = (None, None, None, None, None);
    let (mut float, mut no_std) = (None, None);
    let mut errors: Option<syn::Error> = None;
    let mut failed = false;
    let mut push = |e: syn::Error| match &mut errors {
        Some(all) => all.combine(e),
        None => errors = Some(e),
    };
    for a in input.attrs.iter().filter(|a| a.path().is_ident("kinsym")) {
        let result = a.parse_nested_meta(|meta| {
            if meta.path.is_ident("no_std") {
                if no_std.is_some() {
                    return Err(meta.error("no_std is given twice; keep one"));
                }
                no_std = Some(meta.path.get_ident().map_or_else(proc_macro2::Span::call_site, |i| i.span()));
                return Ok(());
            }
            let slot = if meta.path.is_ident("robot") {
                &mut robot
            } else if meta.path.is_ident("objective") {
                &mut objective
            } else if meta.path.is_ident("task") {
                &mut task
            } else if meta.path.is_ident("base") {
                &mut base
            } else if meta.path.is_ident("tip") {
                &mut tip
            } else if meta.path.is_ident("float") {
                &mut float
            } else {
                return Err(meta.error(
                    "unknown kinsym attribute; expected robot, objective, task, base, tip, float or no_std",
                ));
            };
            let value = meta.value()?.parse::<LitStr>()?;
            if slot.is_some() {
                return Err(syn::Error::new_spanned(
                    &value,
                    "this kinsym attribute is given twice; keep one",
                ));
            }
            *slot = Some(value);
            Ok(())
        });
        if let Err(e) = result {
            failed = true;
            push(e);
        }
    }
    // After an error in an attribute, its other keys were not read: "missing" would be noise.
    let complete = !failed;
    if robot.is_none() && complete {
        push(syn::Error::new_spanned(&input.ident, "missing #[kinsym(robot = \"…\")]"));
    }
    if objective.is_none() && complete {
        push(syn::Error::new_spanned(&input.ident, "missing #[kinsym(objective = \"…\")]"));
    }
    if let Some(e) = errors {
        return Err(e);
    }
    match (robot, objective) {
        (Some(robot), Some(objective)) => {
            Ok(Attrs { robot, objective, task, base, tip, float, no_std })
        }
        _ => Err(syn::Error::new_spanned(&input.ident, "missing kinsym attributes")),
    }
}
