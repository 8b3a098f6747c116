//! [`Kernels`]: the straight-line programs of one solver, each in its cheaper form, and the size
//! limit ([`check_size`]) that keeps q̇ by Cramer's rule buildable.
//!
//! The symbolic linear algebra (cofactors, solves, Hadamard's bound) is `matrix`'s; what is
//! emission's own lives here: which forms are candidates, how their cost is weighed, and the
//! rational content divided out of ∂G/∂q's rows before the solve.

use crate::derivation::Derivation;
use crate::expr::{ExprId, Graph, Node, SymbolId};
use crate::kinematics::Task;
use crate::lower::{self, Input, OpCount, Program};
use crate::matrix;
use crate::number::Rational;

use super::choice::{self, GradientForm, QdotChoice, QdotForm};
use super::EmitError;

/// The straight-line programs of one solver.
#[derive(Clone, Debug)]
pub struct Kernels {
    /// n.
    pub dof: usize,
    /// m.
    pub task_dim: usize,
    /// q, xdot → q̇ (n), det J_e, and the Hadamard bound Π‖row of J_e‖.
    pub qdot: Program,
    /// q → f(q), the tip's task value: for a pose the 16 entries of its homogeneous matrix
    /// row by row, for an orientation the 9 of its rotation, otherwise f's coordinates.
    pub forward: Program,
    /// q → J, row by row.
    pub jacobian: Program,
    /// q → f(q) and J in one program (the outputs of `forward`, then J row by row), sharing
    /// the sines, cosines and link products: what position-level IK evaluates at every trial.
    pub forward_jacobian: Program,
    /// q → g.
    pub objective: Program,
    /// q → G (r entries).
    pub constraint: Program,
    /// q → J_e, row by row.
    pub extended_jacobian: Program,
    /// q, xdot → q̇ (n), det J_e, and the guard: m·det JJᵀ and tr JJᵀ · tr adj JJᵀ (μ_K² is
    /// their ratio) and ‖Ĵ_e⁻¹‖_F² (μ_E = 1/√ of it): the chosen q̇ form with the singularity
    /// measures of `kinsym::solve::singularity`, sharing its work.
    pub guarded: Program,
    /// q → the three guard values (`singularity_distance`).
    pub singularity: Program,
    /// Every q̇ candidate, its cost and accuracy, and which one `qdot` is.
    pub qdot_choice: QdotChoice,
}

/// The singularity measures of `kinsym::solve::singularity` as expressions, without square
/// roots or a division of their own: μ_K² as the ratio m·det A / (tr A · tr adj A) (A = JJᵀ,
/// so that μ_K² = m / (tr A · tr A⁻¹)), and S = ‖Ĵ_e⁻¹‖_F² (μ_E = 1/√S), Ĵ_e being J_e with
/// unit rows. The `Solver` compares them with its thresholds by multiplications only.
///
/// det A is taken by Cauchy–Binet, as the sum of the squares of J's maximal minors (for r = 1,
/// det A = ‖n_J‖², which q̇ computes anyway), not from A's entries: near a rank loss of J,
/// det A computed from A would cancel to rounding at μ_K ≈ 1e-8 (A has J's condition number
/// squared), while the minors keep their relative accuracy, so μ_K = 1e-10 is still resolved.
/// The diagonal of adj A (the principal (m−1)-minors of A) stays of the size of the m − 1
/// largest σ² where J loses rank once, so A's entries serve there.
///
/// For r = 1, with a = ∂G/∂q, n = n_J, ρᵢ = ‖Jᵢ‖² and w = A⁻¹Jaᵀ,
/// S = Σᵢ ρᵢ (adj A)ᵢᵢ / det A + ‖n‖² (‖a‖² + Σᵢ ρᵢ wᵢ²) / (a·n)² (from
/// J_e⁻¹ = [J⁺ − n aJ⁺/(a·n), n/(a·n)]; `solve::singularity`'s tests check it against the SVD):
/// m×m work on top of what q̇ computes, and a·n = ±det J_e is q̇'s own denominator, so an
/// algorithmic singularity drives S to infinity without cancellation. For r > 1,
/// S = Σᵢ Rᵢ (B⁻¹)ᵢᵢ with B = J_eJ_eᵀ and Rᵢ its diagonal, by a Cholesky factor of B: that
/// squares J_e's condition number, so μ_E is accurate to about ε/μ_E² relative (1 % at μ_E =
/// 1e-7) and below about 1e-8 only says "tiny". The rows of ∂G/∂q may carry any constant
/// factor (S does not depend on the rows' scales).
fn guard_outputs(
    graph: &mut Graph,
    jac: &[Vec<ExprId>],
    dg: &[Vec<ExprId>],
    z: &[Vec<ExprId>],
    det_q: ExprId,
) -> [ExprId; 3] {
    let m = jac.len();
    let a = matrix::mat_mul(graph, jac, &matrix::transpose(jac));
    let a_diag: Vec<ExprId> = (0..m).map(|i| a[i][i]).collect();
    let det_a =
        if z.len() == 1 { matrix::dot(graph, &z[0], &z[0]) } else { matrix::gram_det(graph, jac) };
    // The diagonal of adj A: 1 for m = 1, (a₂₂, a₁₁) for m = 2.
    let adj_diag: Vec<ExprId> = match m {
        1 => vec![graph.int(1)],
        2 => vec![a[1][1], a[0][0]],
        // Principal (m−1)-minors of A from its entries: they stay of the size of the m − 1
        // largest σ² where J loses rank once, so they do not cancel there as det A would.
        _ => (0..m)
            .map(|i| {
                let minor: Vec<Vec<ExprId>> = (0..m)
                    .filter(|&r| r != i)
                    .map(|r| (0..m).filter(|&c| c != i).map(|c| a[r][c]).collect())
                    .collect();
                matrix::det(graph, &minor)
            })
            .collect(),
    };
    let recip = |graph: &mut Graph, e: ExprId| graph.pow(e, -1).unwrap_or(e);
    let trace = graph.add(&a_diag);
    let trace_adj = graph.add(&adj_diag);
    let kinematic_den = graph.mul(&[trace, trace_adj]);
    let kinematic_num = graph.scale_by(Rational::int(m as i64), det_a);
    let weighted = |graph: &mut Graph, weights: &[ExprId], values: &[ExprId]| {
        let terms: Vec<ExprId> =
            weights.iter().zip(values).map(|(&w, &v)| graph.mul(&[w, v])).collect();
        graph.add(&terms)
    };
    let extended_sq = if z.len() == 1 {
        let row = &dg[0];
        let ja: Vec<ExprId> = jac.iter().map(|j| matrix::dot(graph, j, row)).collect();
        let inv_det_a = recip(graph, det_a);
        // w = A⁻¹Jaᵀ: by the adjugate over ‖n_J‖² for m ≤ 2 (sharing that division), by a
        // Cholesky solve beyond (near a kinematic singularity, where it loses accuracy, μ_K
        // refuses first).
        let w = match m {
            1 => vec![graph.mul(&[ja[0], inv_det_a])],
            2 => {
                let off = graph.neg(a[0][1]);
                let w0 = matrix::dot(graph, &[a[1][1], off], &ja);
                let w1 = matrix::dot(graph, &[off, a[0][0]], &ja);
                vec![graph.mul(&[w0, inv_det_a]), graph.mul(&[w1, inv_det_a])]
            }
            _ => matrix::solve_spd(graph, &a, &ja),
        };
        let w_sq: Vec<ExprId> = w.iter().map(|&v| graph.pow(v, 2).unwrap_or(v)).collect();
        let task_sum = weighted(graph, &a_diag, &adj_diag);
        let task_part = graph.mul(&[task_sum, inv_det_a]);
        let a_sq = matrix::dot(graph, row, row);
        let spread = weighted(graph, &a_diag, &w_sq);
        let inner = graph.add(&[a_sq, spread]);
        let inv_det_sq = graph.pow(det_q, -2).unwrap_or(det_q);
        let constraint_part = graph.mul(&[det_a, inner, inv_det_sq]);
        graph.add(&[task_part, constraint_part])
    } else {
        let je: Vec<Vec<ExprId>> = jac.iter().chain(dg).cloned().collect();
        let b = matrix::mat_mul(graph, &je, &matrix::transpose(&je));
        let b_diag: Vec<ExprId> = (0..je.len()).map(|i| b[i][i]).collect();
        let b_inv_diag = matrix::spd_inverse_diagonal(graph, &b);
        weighted(graph, &b_diag, &b_inv_diag)
    };
    [kinematic_num, kinematic_den, extended_sq]
}

/// The symbols `xdot1 … xdotm` standing for the task velocity.
fn xdot_symbols(graph: &mut Graph, m: usize) -> Vec<SymbolId> {
    (1..=m).map(|j| graph.symbol_id(&format!("xdot{j}"))).collect()
}

/// The most products [`Kernels::new`] builds for one q̇ candidate by Cramer's rule, chosen so
/// that every solver it lets through compiles quickly in a user's crate in the default dev
/// profile: a planar 12R (73,728; its `qdot` has about 136,000 operations and builds in about
/// 20 s of CPU time, derive macro included) and a 12-joint arm with a 3-dimensional task
/// (98,304) are below it, a planar 13R (159,744) above; the cost quadruples every two joints.
/// (A planar 15R took 21 s and 2.4 GB to emit 20 MB of Rust, far too much for rustc.)
pub const MAX_CRAMER_PRODUCTS: u64 = 1 << 17;

/// The products of q̇ by Cramer's rule for n joints and an m-dimensional task at r > 1: the
/// table of J_e's minors (n·2ⁿ⁻¹ products) and one table per task row for the cofactors.
/// (For r = 1 q̇ needs only n_J and ∂G: no tables.) Saturates for very large n.
pub fn cramer_products(n: usize, m: usize) -> u64 {
    let half_subsets = 1u64.checked_shl(n.saturating_sub(1) as u32).unwrap_or(u64::MAX);
    half_subsets.saturating_mul(n as u64).saturating_mul(m as u64 + 1)
}

/// Refuses a solver whose q̇ by Cramer's rule would exceed [`MAX_CRAMER_PRODUCTS`] (r > 1 only:
/// at r = 1 q̇ needs no table of minors), before any of it is built.
pub fn check_size(dof: usize, task_dim: usize) -> Result<(), EmitError> {
    let redundancy = dof.saturating_sub(task_dim);
    let products = cramer_products(dof, task_dim);
    if redundancy > 1 && products > MAX_CRAMER_PRODUCTS {
        return Err(EmitError::TooLarge { dof, redundancy, products });
    }
    Ok(())
}

/// The rational content of a row read off the top level of its entries: the gcd of the
/// coefficients of their terms (zero for a zero row).
fn row_content(graph: &mut Graph, row: &[ExprId]) -> Rational {
    let mut content = Rational::ZERO;
    for &e in row {
        let terms: Vec<ExprId> = match graph.node(e) {
            Node::Add(t) => t.to_vec(),
            _ => vec![e],
        };
        for t in terms {
            content = content.gcd(&graph.split_coefficient(t).0);
        }
    }
    content
}

/// `k · e` with `k` multiplied into the coefficient of each top-level term, so that a content
/// divided out leaves no multiplication behind.
fn scale_terms(graph: &mut Graph, e: ExprId, k: &Rational) -> ExprId {
    if k.is_one() {
        return e;
    }
    let terms: Vec<ExprId> = match graph.node(e) {
        Node::Add(t) => t.to_vec(),
        _ => vec![e],
    };
    let scaled: Vec<ExprId> = terms
        .into_iter()
        .map(|t| {
            let (c, rest) = graph.split_coefficient(t);
            graph.scale_by(c.mul(k), rest)
        })
        .collect();
    graph.add(&scaled)
}

/// `entries` as built or in display form (angle sums contracted, common factors out),
/// whichever lowers to the cheaper program, with that program.
fn cheaper_entries(
    graph: &mut Graph,
    inputs: &[Input],
    entries: &[ExprId],
) -> Result<(Vec<ExprId>, Program), EmitError> {
    let raw = lower::lower(graph, inputs.to_vec(), entries)?;
    // Display forms are worth trying only while the expansion stays small.
    const TIDY_TERMS: usize = 400;
    let tidy: Option<Vec<ExprId>> = entries
        .iter()
        .map(|&e| crate::simplify::display_with_limit(graph, e, TIDY_TERMS).ok())
        .collect();
    if let Some(tidy) = tidy {
        let p = lower::lower(graph, inputs.to_vec(), &tidy)?;
        if cost(&p) < cost(&raw) {
            return Ok((tidy, p));
        }
    }
    Ok((entries.to_vec(), raw))
}

/// The weighted cost used to choose between programs (a division or a function call counts as
/// several multiplications).
pub(super) fn cost(p: &Program) -> usize {
    let c = p.op_count();
    c.adds + c.muls + c.negs + 8 * c.divs + 20 * (c.sin_cos + c.funcs)
}

/// (5.2)–(5.3) generalised to r ≥ 1: q̇ = y − Z (∂G Z)⁻¹ ∂G y with y = Jᵀ (JJᵀ)⁻¹ ẋ.
///
/// The formula is a q̇ candidate of emission (one form among those [`QdotChoice`] weighs);
/// its solves are `matrix`'s.
fn generalized_inverse_qdot(
    graph: &mut Graph,
    j: &[Vec<ExprId>],
    z: &[Vec<ExprId>],
    dg: &[Vec<ExprId>],
    xdot: &[ExprId],
) -> Vec<ExprId> {
    let jt = matrix::transpose(j);
    let a = matrix::mat_mul(graph, j, &jt);
    let w = matrix::solve_spd(graph, &a, xdot);
    let y: Vec<ExprId> = jt.iter().map(|row| matrix::dot(graph, row, &w)).collect();
    // z holds the columns of Z.
    let b: Vec<Vec<ExprId>> =
        dg.iter().map(|g| z.iter().map(|col| matrix::dot(graph, g, col)).collect()).collect();
    let c: Vec<ExprId> = dg.iter().map(|g| matrix::dot(graph, g, &y)).collect();
    let v = matrix::solve_cramer(graph, &b, &c);
    (0..y.len())
        .map(|i| {
            let zv: Vec<ExprId> =
                z.iter().zip(&v).map(|(col, &vk)| graph.mul(&[col[i], vk])).collect();
            let zv = graph.add(&zv);
            graph.sub(y[i], zv)
        })
        .collect()
}

/// ∂G/∂q in one [`GradientForm`]: its entries, flattened row by row, and the let-bound
/// adjoints they read.
struct Gradient {
    form: GradientForm,
    entries: Vec<ExprId>,
    lets: Vec<(SymbolId, ExprId)>,
}

/// ∂G/∂q in each [`GradientForm`], and the constraint's shared form.
struct Gradients {
    /// The three forms of ∂G/∂q, in the order of [`GradientForm`].
    forms: [Gradient; 3],
    /// G = Zᵀ∇g on the adjoints of ∇g's reverse sweep (the constraint's shared form).
    shared_constraint: Vec<ExprId>,
    /// The adjoints of ∇g's reverse sweep, which `shared_constraint` reads.
    shared_lets: Vec<(SymbolId, ExprId)>,
}

/// ∂G/∂q three ways: forward derivatives in their cheaper form, one reverse sweep per
/// constraint with shared adjoints, or ∇g by a reverse sweep, G = Zᵀ∇g on its shared adjoints
/// and ∂G/∂q by a second sweep through them (second-order reverse mode), for objectives such
/// as det JJᵀ whose forward gradient is n times their size.
fn gradients(
    graph: &mut Graph,
    d: &Derivation,
    qs: &[Input],
    z: &[Vec<ExprId>],
) -> Result<Gradients, EmitError> {
    let dg_flat: Vec<ExprId> = d.extension.constraint_grad.iter().flatten().copied().collect();
    let (dg_forward, _) = cheaper_entries(graph, qs, &dg_flat)?;
    let mut reverse_rows = Vec::new();
    let mut lets = Vec::new();
    for &c in &d.extension.constraint {
        let sg = crate::diff::gradient_shared(graph, c, &d.model.joints);
        reverse_rows.extend(sg.entries);
        lets.extend(sg.lets);
    }
    let sg = crate::diff::gradient_shared(graph, d.g, &d.model.joints);
    let mut lets2 = sg.lets.clone();
    let mut second_rows = Vec::new();
    let mut second_g = Vec::new();
    for col in z {
        let c = matrix::dot(graph, &sg.entries, col);
        second_g.push(c);
        let rows = crate::diff::gradient_through_lets(graph, c, &d.model.joints, &lets2);
        second_rows.extend(rows.entries);
        lets2.extend(rows.lets);
    }
    Ok(Gradients {
        forms: [
            Gradient { form: GradientForm::Forward, entries: dg_forward, lets: Vec::new() },
            Gradient { form: GradientForm::Reverse, entries: reverse_rows, lets },
            Gradient { form: GradientForm::SecondOrder, entries: second_rows, lets: lets2 },
        ],
        shared_constraint: second_g,
        shared_lets: sg.lets,
    })
}

/// The rows of ∂G/∂q divided by their rational content, and the product of the (non-zero)
/// contents. q̇ is unchanged when a row of ∂G/∂q is divided by a constant, and the rows often
/// share one (the 2 of d(sin²q)/dq): solving with the rows divided leaves det J_e and its bound
/// to be scaled back, one multiplication each.
fn divide_contents(graph: &mut Graph, dg: &[Vec<ExprId>]) -> (Vec<Vec<ExprId>>, Rational) {
    let contents: Vec<Rational> = dg.iter().map(|row| row_content(graph, row)).collect();
    let dg_q: Vec<Vec<ExprId>> = dg
        .iter()
        .zip(&contents)
        .map(|(row, c)| match c.recip() {
            Some(inv) if !c.is_one() => row.iter().map(|&e| scale_terms(graph, e, &inv)).collect(),
            _ => row.clone(),
        })
        .collect();
    let content =
        contents.iter().fold(Rational::ONE, |acc, c| if c.is_zero() { acc } else { acc.mul(c) });
    (dg_q, content)
}

/// What every q̇ candidate shares: the inputs, J in its cheaper form, Z's columns and ẋ.
struct Setting {
    /// n.
    n: usize,
    /// The input q.
    q: Input,
    /// The input ẋ.
    xd: Input,
    /// ẋ's symbols as expressions.
    xd_exprs: Vec<ExprId>,
    /// J, rows as lowered for the `jacobian` kernel.
    jac: Vec<Vec<ExprId>>,
    /// The columns of Z (n_J for r = 1).
    z: Vec<Vec<ExprId>>,
}

/// A q̇ candidate with the expressions it was lowered from, so that the chosen one can be
/// lowered again with the singularity measures beside it.
struct Candidate {
    built: choice::Built,
    /// q̇'s entries.
    qdot: Vec<ExprId>,
    /// det J_e.
    det: ExprId,
    /// m·det JJᵀ, tr JJᵀ · tr adj JJᵀ and ‖Ĵ_e⁻¹‖_F² ([`guard_outputs`]).
    guard: [ExprId; 3],
    /// The let-bound adjoints the expressions read.
    lets: Vec<(SymbolId, ExprId)>,
}

/// The programs of one ∂G/∂q form: J_e, and q̇ with det J_e and its bound by Cramer's rule on
/// J_e and (r = 1) by the generalised-inverse form; both branch-free.
fn candidates(
    graph: &mut Graph,
    s: &Setting,
    gradient: &Gradient,
) -> Result<(Program, Vec<Candidate>), EmitError> {
    let (n, lets) = (s.n, &gradient.lets);
    let dg: Vec<Vec<ExprId>> = gradient.entries.chunks(n).map(<[ExprId]>::to_vec).collect();
    let je: Vec<Vec<ExprId>> = s.jac.iter().chain(&dg).cloned().collect();
    let je_flat: Vec<ExprId> = je.iter().flatten().copied().collect();
    let je_program = lower::lower_with_lets(graph, vec![s.q.clone()], lets, &je_flat)?;
    let (dg_q, content) = divide_contents(graph, &dg);
    let je_q: Vec<Vec<ExprId>> = s.jac.iter().chain(&dg_q).cloned().collect();
    // det J_e: for r = 1 it is (−1)^(n+1) ∂G·n_J (Prop. 4.2), otherwise by minors.
    let det_q = if s.z.len() == 1 {
        let dot = matrix::dot(graph, &dg_q[0], &s.z[0]);
        if n % 2 == 1 {
            dot
        } else {
            graph.neg(dot)
        }
    } else {
        matrix::det(graph, &je_q)
    };
    let bound_q = matrix::hadamard_bound(graph, &je_q);
    let det = graph.scale_by(content.clone(), det_q);
    let bound = graph.scale_by(content.abs(), bound_q);
    let det_inv = graph.pow(det_q, -1).unwrap_or(det_q);
    let cramer: Vec<ExprId> = matrix::cramer_numerators(graph, &je_q, &s.xd_exprs)
        .into_iter()
        .map(|num| graph.mul(&[num, det_inv]))
        .collect();
    let mut forms = vec![(QdotForm::Cramer, cramer)];
    if s.z.len() == 1 {
        let gi = generalized_inverse_qdot(graph, &s.jac, &s.z, &dg_q, &s.xd_exprs);
        forms.push((QdotForm::GeneralizedInverse, gi));
    }
    let guard = guard_outputs(graph, &s.jac, &dg_q, &s.z, det_q);
    let mut built = Vec::new();
    for (form, qdot) in forms {
        let mut outputs = qdot.clone();
        outputs.push(det);
        outputs.push(bound);
        let inputs = vec![s.q.clone(), s.xd.clone()];
        let program = lower::lower_with_lets(graph, inputs, lets, &outputs)?;
        built.push(Candidate {
            built: choice::Built { form, gradient: gradient.form, program },
            qdot,
            det,
            guard,
            lets: lets.clone(),
        });
    }
    Ok((je_program, built))
}

/// The outputs of the `forward` kernel (see [`Kernels::forward`]).
fn forward_outputs(graph: &mut Graph, d: &Derivation) -> Result<Vec<ExprId>, EmitError> {
    let model = &d.model;
    Ok(match model.task {
        Task::Pose => {
            let (zero, one) = (graph.int(0), graph.int(1));
            let mut out = Vec::with_capacity(16);
            for (row, p) in model.rotation.iter().zip(model.position) {
                out.extend(row);
                out.push(p);
            }
            out.extend([zero, zero, zero, one]);
            out
        }
        Task::Orientation => model.rotation.iter().flatten().copied().collect(),
        Task::Position => model.position.to_vec(),
        Task::PlanarPosition | Task::PlanarPose => {
            model.f.clone().ok_or_else(|| EmitError::Syntax("a planar task without f".into()))?
        }
    })
}

impl Kernels {
    /// Lowers the quantities of a derivation.
    pub fn new(graph: &mut Graph, d: &Derivation) -> Result<Kernels, EmitError> {
        let (n, m) = (d.model.dof(), d.model.task_dim());
        check_size(n, m)?;
        let q = Input { name: "q".into(), symbols: d.model.joints.clone() };
        let xd_syms = xdot_symbols(graph, m);
        let xd = Input { name: "xdot".into(), symbols: xd_syms.clone() };
        let xd_exprs: Vec<ExprId> = xd_syms.iter().map(|&s| graph.sym(s)).collect();
        let qs = [q.clone()];
        let jac_flat: Vec<ExprId> = d.model.jacobian.iter().flatten().copied().collect();
        let (jac_entries, jacobian) = cheaper_entries(graph, &qs, &jac_flat)?;
        let jac: Vec<Vec<ExprId>> = jac_entries.chunks(n).map(<[ExprId]>::to_vec).collect();
        let z = d.null_space.columns();
        let grads = gradients(graph, d, &qs, &z)?;
        let setting = Setting { n, q, xd, xd_exprs, jac, z };
        let mut built: Vec<Candidate> = Vec::new();
        let mut best_je: Option<Program> = None;
        for gradient in &grads.forms {
            let (je_program, programs) = candidates(graph, &setting, gradient)?;
            if best_je.as_ref().is_none_or(|b| cost(&je_program) < cost(b)) {
                best_je = Some(je_program);
            }
            built.extend(programs);
        }
        let extended_jacobian =
            best_je.ok_or_else(|| EmitError::Syntax("no J_e program".into()))?;
        // The cheapest candidate whose q̇ matches a stable solve of J_e at sample points.
        let (programs, sources): (Vec<choice::Built>, Vec<_>) =
            built.into_iter().map(|c| (c.built, (c.qdot, c.det, c.guard, c.lets))).unzip();
        let (qdot, qdot_choice) = choice::choose(programs, &extended_jacobian, n, m)
            .ok_or_else(|| EmitError::Syntax("no q̇ program".into()))?;
        let (qdot_exprs, det, guard, lets) = &sources[qdot_choice.chosen];
        let mut guarded_outputs = qdot_exprs.clone();
        guarded_outputs.push(*det);
        guarded_outputs.extend(guard);
        let guarded = lower::lower_with_lets(
            graph,
            vec![setting.q.clone(), setting.xd.clone()],
            lets,
            &guarded_outputs,
        )?;
        let singularity = lower::lower_with_lets(graph, qs.to_vec(), lets, guard)?;
        let (_, objective) = cheaper_entries(graph, &qs, &[d.g])?;
        let forward_exprs = forward_outputs(graph, d)?;
        let (forward_entries, forward) = cheaper_entries(graph, &qs, &forward_exprs)?;
        let both: Vec<ExprId> = forward_entries.iter().chain(&jac_entries).copied().collect();
        let forward_jacobian = lower::lower(graph, qs.to_vec(), &both)?;
        let (_, mut constraint) = cheaper_entries(graph, &qs, &d.extension.constraint)?;
        let shared_constraint = lower::lower_with_lets(
            graph,
            qs.to_vec(),
            &grads.shared_lets,
            &grads.shared_constraint,
        )?;
        if cost(&shared_constraint) < cost(&constraint) {
            constraint = shared_constraint;
        }
        Ok(Kernels {
            dof: n,
            task_dim: m,
            qdot,
            forward,
            jacobian,
            forward_jacobian,
            objective,
            constraint,
            extended_jacobian,
            guarded,
            singularity,
            qdot_choice,
        })
    }

    /// The cost of q̇ (the `qdot` function: q̇ and det J_e, without the Hadamard bound).
    pub fn qdot_op_count(&self) -> OpCount {
        self.qdot_core().op_count()
    }

    /// The q̇ program without the Hadamard output (what `qdot` computes).
    pub(super) fn qdot_core(&self) -> Program {
        let mut p = self.qdot.clone();
        p.outputs.pop();
        lower::compact(p)
    }
}
