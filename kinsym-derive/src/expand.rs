//! The expansion: load the robot, derive, emit the solver module, and forward the struct's
//! associated functions to it. No math lives here; it is all `kinsym::emit`.

use proc_macro2::TokenStream;
use quote::{format_ident, quote};
use syn::ext::IdentExt as _;
use syn::DeriveInput;

use crate::attr;

/// The problem the attributes state, robot files relative to the crate being compiled; an
/// unknown task is an error at the `task` attribute.
fn problem(a: &attr::Attrs) -> syn::Result<kinsym::problem::ProblemSpec> {
    let task = match &a.task {
        Some(t) => Some(kinsym::kinematics::Task::from_name(&t.value()).ok_or_else(|| {
            let names: Vec<&str> = kinsym::kinematics::Task::ALL.iter().map(|t| t.name()).collect();
            syn::Error::new_spanned(
                t,
                format!("unknown task '{}'; known tasks: {}", t.value(), names.join(", ")),
            )
        })?),
        None => None,
    };
    // Relative robot files are relative to the crate being compiled.
    let manifest_dir = std::env::var("CARGO_MANIFEST_DIR").unwrap_or_default();
    Ok(kinsym::problem::ProblemSpec {
        robot: a.robot.value(),
        base: a.base.as_ref().map(syn::LitStr::value),
        tip: a.tip.as_ref().map(syn::LitStr::value),
        task,
        objective: a.objective.value(),
    }
    .relative_to(std::path::Path::new(&manifest_dir)))
}

/// The tokens of `#[derive(Solver)]` for one struct.
pub fn derive(input: &DeriveInput) -> syn::Result<TokenStream> {
    let a = attr::parse(input)?;
    let mut graph = kinsym::Graph::new();
    let spec = problem(&a)?;
    // A robot file is read at compile time: `include_bytes!` makes cargo rebuild when it
    // changes (otherwise an edited spec left a stale solver until another edit).
    let track = match spec.robot_file() {
        Some(file) => {
            let file = file.to_string_lossy();
            quote! { const _: &[u8] = include_bytes!(#file); }
        }
        None => quote! {},
    };
    // The library says which part of the problem an error is about; it is reported at that
    // attribute (the task's errors at the robot when no task is given).
    let task_span = a.task.as_ref().map_or(&a.robot, |t| t);
    let d = spec
        .derive(&mut graph)
        .map_err(|e| {
            let span = match e.part() {
                kinsym::problem::Part::Robot => &a.robot,
                kinsym::problem::Part::Task => task_span,
                kinsym::problem::Part::Objective => &a.objective,
            };
            syn::Error::new_spanned(span, e.to_string())
        })?
        .derivation;
    let task = d.model.task;
    let ident = &input.ident;
    let name = ident.to_string();
    // Code generation rejects the struct's name, or else the robot (a symbolic parameter
    // without a value).
    let float = match &a.float {
        None => kinsym::emit::Float::F64,
        Some(f) => kinsym::emit::Float::from_name(&f.value()).ok_or_else(|| {
            syn::Error::new_spanned(
                f,
                format!("unknown float type '{}'; known: f64, f32", f.value()),
            )
        })?,
    };
    let target = kinsym::emit::Target { float, no_std: a.no_std.is_some() };
    let items =
        kinsym::emit::solver_tokens(&mut graph, &d, &name, target).map_err(|e| match e {
            kinsym::emit::EmitError::Name(_) => syn::Error::new_spanned(ident, e.to_string()),
            _ => syn::Error::new_spanned(&a.robot, e.to_string()),
        })?;
    // The struct's own spelling (without `r#`), not lowercased: `Arm` and `ARM` in one module
    // must not collide.
    let module = format_ident!("__kinsym_solver_{}", ident.unraw());
    let (n, m) = (d.model.dof(), d.model.task_dim());
    let r = n - m;
    // The associated functions read no field and name no parameter, so a generic struct
    // (a marker over a unit system, a wrapper holding state) gets them for every choice of
    // its parameters, under the struct's own bounds.
    let (impl_generics, type_generics, where_clause) = input.generics.split_for_impl();
    let jacobian_doc = format!(
        "The task Jacobian J, row-major (m rows of n entries): ẋ = J·q̇, and row \
         `jacobian(q)[i]` gives entry i of {}.",
        task.coordinates()
    );
    let (_, _, _, words) = kinsym::emit::task_value(task);
    let forward_doc = format!("Forward kinematics f(q): {words}.");
    let fl = quote::format_ident!("{}", float.name());
    let value = kinsym::emit::task_type(task, float);
    let std_form = !target.no_std;
    // What needs kinsym's runtime: the `Derived` impl, the `Solver`, and (in f64) `ik`.
    let derived = if std_form {
        quote! {
            #[automatically_derived]
            impl #impl_generics ::kinsym::Derived for #ident #type_generics #where_clause {
                type Solver = #module::Solver;
            }
        }
    } else {
        quote! {}
    };
    let (guard_type, distance_type) = if std_form {
        (
            quote!(::kinsym::solve::singularity::Guard),
            quote!(::kinsym::solve::singularity::SingularityDistance),
        )
    } else {
        (quote!([#fl; 3]), quote!([#fl; 2]))
    };
    let solver = if std_form {
        quote! {
            /// The safe solver (an error instead of a non-finite q̇), of type
            /// `kinsym::SolverOf<Self>`.
            #[must_use]
            pub fn solver() -> #module::Solver {
                #module::Solver::default()
            }
        }
    } else {
        quote! {}
    };
    let ik = if target == kinsym::emit::Target::default() {
        quote! {
            /// Joint angles for `target` (of [`Self::forward`]'s type) from `seed`:
            /// Levenberg–Marquardt onto the target within the limits, then Newton with the
            /// extended Jacobian onto G = 0 (see `kinsym::ik`). Deterministic.
            ///
            /// # Errors
            /// A non-finite or non-rigid target, a seed outside the limits, invalid options,
            /// or no configuration within tolerance in the budget.
            pub fn ik(
                target: &#value,
                seed: &[f64; #n],
                options: &::kinsym::ik::IkOptions,
            ) -> ::core::result::Result<::kinsym::ik::IkSolution<#n>, ::kinsym::ik::IkError> {
                #module::ik(target, seed, options)
            }
        }
    } else {
        quote! {}
    };
    Ok(quote! {
        /// The solver generated by `#[derive(kinsym_derive::Solver)]`.
        #[doc(hidden)]
        // The module keeps the struct's spelling, so it is not snake case; the straight-line
        // arithmetic is written as derived (no `mul_add`, `hypot`: see the crate docs).
        #[allow(
            non_snake_case,
            clippy::suboptimal_flops,
            clippy::imprecise_flops,
            reason = "generated by #[derive(kinsym_derive::Solver)]"
        )]
        pub mod #module {
            #track
            #items
        }

        #derived

        #[automatically_derived]
        impl #impl_generics #ident #type_generics #where_clause {
            /// The number of joints n.
            pub const DOF: usize = #n;
            /// The task dimension m.
            pub const TASK_DIM: usize = #m;
            /// q̇ of the extended Jacobian (4.3) and det J_e, for ẋ in the task coordinates of
            /// [`Self::jacobian`]; see `kinsym emit`.
            #[must_use]
            pub fn qdot(q: &[#fl; #n], xdot: &[#fl; #m]) -> ([#fl; #n], #fl) {
                #module::qdot(q, xdot)
            }
            /// [`Self::qdot`] plus Hadamard's bound on |det J_e|.
            #[must_use]
            pub fn qdot_with_bound(q: &[#fl; #n], xdot: &[#fl; #m]) -> ([#fl; #n], #fl, #fl) {
                #module::qdot_with_bound(q, xdot)
            }
            /// [`Self::qdot`] with det J_e and the singularity measures, in one program.
            #[must_use]
            pub fn qdot_guarded(
                q: &[#fl; #n],
                xdot: &[#fl; #m],
            ) -> ([#fl; #n], #fl, #guard_type) {
                #module::qdot_guarded(q, xdot)
            }
            /// How far q is from a kinematic (μ_K) and from any (μ_E) singularity: see
            /// `kinsym::solve::singularity`.
            #[must_use]
            pub fn singularity_distance(q: &[#fl; #n]) -> #distance_type {
                #module::singularity_distance(q)
            }
            #[doc = #jacobian_doc]
            #[must_use]
            pub fn jacobian(q: &[#fl; #n]) -> [[#fl; #n]; #m] {
                #module::jacobian(q)
            }
            /// The objective g(q).
            #[must_use]
            pub fn objective(q: &[#fl; #n]) -> #fl {
                #module::objective(q)
            }
            /// The constraint G(q).
            #[must_use]
            pub fn constraint(q: &[#fl; #n]) -> [#fl; #r] {
                #module::constraint(q)
            }
            /// The extended Jacobian J_e.
            #[must_use]
            pub fn extended_jacobian(q: &[#fl; #n]) -> [[#fl; #n]; #n] {
                #module::extended_jacobian(q)
            }
            #solver
            #[doc = #forward_doc]
            #[must_use]
            pub fn forward(q: &[#fl; #n]) -> #value {
                #module::forward(q)
            }
            /// The joint limits (lower, upper); (−∞, ∞) for a joint without limits.
            pub const LIMITS: [(#fl, #fl); #n] = #module::LIMITS;
            #ik
        }
    })
}
