//! The doc comments of the emitted kernels, written once for both printers: the Rust module
//! (`module.rs`, as `///` lines with intra-doc links) and the C header (`c.rs`, as block
//! comments naming `PREFIX_…` functions).

use crate::derivation::Derivation;
use crate::kinematics::error::Line;

use super::target::Lang;
use super::Kernels;

/// The texts, one per kernel.
pub(crate) struct Docs {
    /// `qdot`.
    pub qdot: String,
    /// `qdot_with_bound`.
    pub qdot_with_bound: String,
    /// `qdot_guarded` (the shared part; each language adds how the guard is returned).
    pub guarded: String,
    /// `jacobian`.
    pub jacobian: String,
    /// `extended_jacobian`.
    pub extended_jacobian: String,
    /// `objective`.
    pub objective: String,
    /// `constraint`.
    pub constraint: String,
    /// `forward`.
    pub forward: String,
}

impl Docs {
    /// The texts for the kernels `k` of `d`, naming the other functions as `lang` does.
    pub(crate) fn new(d: &Derivation, k: &Kernels, lang: Lang) -> Docs {
        let link = |f: &str| match lang {
            Lang::Rust => format!("[`{f}`]"),
            Lang::C => format!("PREFIX_{f}"),
        };
        let safe = match lang {
            Lang::Rust => "[`Solver`]".to_owned(),
            Lang::C => "PREFIX_solve".to_owned(),
        };
        let (_, _, _, words) = super::task_value(d.model.task);
        let words = match lang {
            Lang::Rust => words.to_owned(),
            Lang::C => words.replace('`', ""),
        };
        let code = |s: &str| match lang {
            Lang::Rust => format!("`{s}`"),
            Lang::C => s.to_owned(),
        };
        Docs {
            qdot: format!(
                "Joint velocity of the extended Jacobian (4.3), q̇ = J_e⁻¹ [ẋ; 0], and det J_e.\n\n\
                 Form: {} — {}\n\
                 ({} lists every candidate, its cost and its error against a stable solve).\n\n\
                 Branch-free: at a singularity det J_e = 0 and q̇ is not finite; check the determinant,\n\
                 or use {safe}, which does. ẋ is in the task coordinates of {}.\n\n\
                 Cost: {}.",
                k.qdot_choice.winner().name(),
                k.qdot_choice.reason(),
                code("kinsym emit --stats"),
                link("jacobian"),
                k.qdot_op_count()
            ),
            qdot_with_bound: format!(
                "{} plus Hadamard's bound Π‖row of J_e‖ ≥ |det J_e|, the scale that makes the\n\
                 determinant relative: det J_e / bound lies in [−1, 1].\n\n\
                 Superseded as a regularity test by {}: the relative determinant is a\n\
                 product over n rows and falls far below any threshold on long arms whose J_e is well\n\
                 conditioned.",
                link("qdot"),
                link("qdot_guarded")
            ),
            guarded: format!(
                "{} with det J_e and the singularity measures at q, sharing its work: μ_K, the\n\
                 kinematic measure of J (0 at a kinematic singularity), and μ_E, that of J_e with unit\n\
                 rows (0 wherever J_e is singular), scale-free and within a factor √m and √n of the\n\
                 reciprocal condition numbers (see {} for the definitions and\n\
                 their bounds). Branch-free.\n\n\
                 Cost: {}.",
                link("qdot"),
                code("kinsym::solve::singularity"),
                k.guarded.op_count()
            ),
            jacobian: format!(
                "The task Jacobian J, row-major (m rows of n entries): ẋ = J·q̇, and row\n\
                 {} gives entry i of {}.",
                match lang {
                    Lang::Rust => "`jacobian(q)[i]`",
                    Lang::C => "J[i]",
                },
                d.model.task.coordinates()
            ),
            extended_jacobian: "The extended Jacobian J_e = [J; ∂G/∂q] (4.3), n rows of n entries."
                .to_owned(),
            objective: format!("The objective g(q) = {}.", code(&Line(d.objective.source()).to_string())),
            constraint: "The constraint G(q) = ∇g · n_J (Prop. 4.1; Zᵀ∇g for r > 1), zero along the solver's\n\
                         trajectories."
                .to_owned(),
            forward: format!("Forward kinematics f(q): {words}."),
        }
    }
}
