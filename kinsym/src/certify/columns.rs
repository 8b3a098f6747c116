//! The columns a₁ … a_m of a law q̇ = A(q)·ẋ that is linear in ẋ, built symbolically as
//! rational functions: numerators Nᵢ and one common denominator d, aᵢ = Nᵢ/d, never divided
//! out, with the r covectors ν₁ … ν_r that annihilate every column (D = span{aᵢ} = ker ν).
//!
//! Every law here tracks the task exactly (J·A = I) and fixes the remaining r components of q̇
//! by r rows C (the extra rows of a square matrix E = [J; C]); the columns are then the first m
//! columns of E⁻¹ = adj(E)/det E:
//!
//! | law | C (the covectors ν) | Nᵢ | d |
//! |---|---|---|---|
//! | pseudoinverse (3.2) | Zᵀ (n_Jᵀ for r = 1) | Jᵀ·adj(JJᵀ)·eᵢ | det JJᵀ |
//! | extended Jacobian (4.3) | ∂G/∂q | adj(J_e)·eᵢ | det J_e |
//! | generalised inverse (5.2)–(5.3) | ∂G/∂q | det M·Pᵢ − Z·adj(M)·∂G·Pᵢ | det M·det JJᵀ |
//! | functional constraint (§3) | ∂h/∂q | adj([J; ∂h/∂q])·eᵢ | det [J; ∂h/∂q] |
//!
//! with Pᵢ = Jᵀ·adj(JJᵀ)·eᵢ (J⁺eᵢ = Pᵢ/det JJᵀ) and M = ∂G/∂q·Z (∂G/∂q·n_J for r = 1). The
//! pseudoinverse is written in its own closed form rather than as [J; Zᵀ]⁻¹ so that its
//! denominator vanishes only where J loses rank (det [J; Zᵀ] also vanishes where the minor
//! basis Z degenerates), and the generalised-inverse form is built from (5.2)–(5.3) as written,
//! not from J_e, so that its certificate is a computation of its own.
//!
//! In every case C·Nᵢ ≡ 0 is an algebraic identity (a determinant with a repeated row; for
//! (5.2)–(5.3), det M·∂G·Pᵢ − M·adj(M)·∂G·Pᵢ = 0), which [`super::bracket`] confirms by the
//! normal form.

use crate::derivation::{Derivation, Extension};
use crate::expr::{ExprId, Graph};
use crate::matrix::{self, Minors};
use crate::solve::Law;

/// A law's columns as numerators over one denominator, and the covectors of D's annihilator.
#[derive(Clone, Debug)]
pub(super) struct Columns {
    /// N₁ … N_m, n entries each.
    pub(super) numerators: Vec<Vec<ExprId>>,
    /// The common denominator d.
    pub(super) denominator: ExprId,
    /// ν₁ … ν_r, n entries each: C·Nᵢ ≡ 0, and D = ker C where d ≠ 0.
    pub(super) covectors: Vec<Vec<ExprId>>,
    /// d in words, for the proof (`det J_e`).
    pub(super) denominator_name: &'static str,
    /// The covectors in words (`∂G/∂q`).
    pub(super) covector_name: &'static str,
}

/// Columns `which` of adj(A) for a square matrix A: adj(A)ₖᵢ = (−1)^(i+k)·det(A without row i
/// and column k), so that A·adj(A) = det(A)·I.
fn adjugate_columns(graph: &mut Graph, a: &[Vec<ExprId>], which: &[usize]) -> Vec<Vec<ExprId>> {
    let n = a.len();
    let all: Vec<usize> = (0..n).collect();
    which
        .iter()
        .map(|&i| {
            let rows: Vec<Vec<ExprId>> =
                a.iter().enumerate().filter(|&(k, _)| k != i).map(|(_, r)| r.clone()).collect();
            // cross[k] = (−1)^k·det(rows, columns without k).
            let cross = Minors::new(rows).cross(graph, &all);
            cross.into_iter().map(|c| if i % 2 == 0 { c } else { graph.neg(c) }).collect()
        })
        .collect()
}

/// J⁺ as numerators Pᵢ = Jᵀ·adj(JJᵀ)·eᵢ over det JJᵀ.
fn pseudo_inverse(graph: &mut Graph, d: &Derivation) -> (Vec<Vec<ExprId>>, ExprId) {
    let j = &d.model.jacobian;
    let (m, n) = (d.model.task_dim(), d.model.dof());
    let jjt = matrix::mat_mul(graph, j, &matrix::transpose(j));
    let adj = adjugate_columns(graph, &jjt, &(0..m).collect::<Vec<_>>());
    let numerators = adj
        .iter()
        .map(|column| {
            (0..n)
                .map(|l| {
                    let jt_row: Vec<ExprId> = (0..m).map(|k| j[k][l]).collect();
                    matrix::dot(graph, &jt_row, column)
                })
                .collect()
        })
        .collect();
    (numerators, matrix::det(graph, &jjt))
}

/// The first m columns of E⁻¹ for E = [J; C] (the extension's matrix), over det E.
fn extension_columns(graph: &mut Graph, e: &Extension, m: usize) -> Vec<Vec<ExprId>> {
    adjugate_columns(graph, &e.extended_jacobian, &(0..m).collect::<Vec<_>>())
}

/// (5.2)–(5.3) as written: aᵢ = J⁺eᵢ − Z·M⁻¹·∂G·J⁺eᵢ with M = ∂G·Z, over det M·det JJᵀ.
fn generalized_inverse(graph: &mut Graph, d: &Derivation) -> (Vec<Vec<ExprId>>, ExprId) {
    let (p, det_jjt) = pseudo_inverse(graph, d);
    let z = d.null_space.columns();
    let dg = &d.extension.constraint_grad;
    let r = z.len();
    // M[k][l] = ∂Gₖ·z_l.
    let m_rows: Vec<Vec<ExprId>> =
        dg.iter().map(|row| z.iter().map(|zl| matrix::dot(graph, row, zl)).collect()).collect();
    let det_m = matrix::det(graph, &m_rows);
    let adj_m = adjugate_columns(graph, &m_rows, &(0..r).collect::<Vec<_>>());
    let numerators = p
        .iter()
        .map(|pi| {
            // w = ∂G·Pᵢ, u = adj(M)·w; Nᵢ = det M·Pᵢ − Z·u.
            let w: Vec<ExprId> = dg.iter().map(|row| matrix::dot(graph, row, pi)).collect();
            let u: Vec<ExprId> = (0..r)
                .map(|l| {
                    let adj_row: Vec<ExprId> = (0..r).map(|k| adj_m[k][l]).collect();
                    matrix::dot(graph, &adj_row, &w)
                })
                .collect();
            (0..pi.len())
                .map(|row| {
                    let scaled = graph.mul(&[det_m, pi[row]]);
                    let z_row: Vec<ExprId> = z.iter().map(|zl| zl[row]).collect();
                    let correction = matrix::dot(graph, &z_row, &u);
                    graph.sub(scaled, correction)
                })
                .collect()
        })
        .collect();
    (numerators, graph.mul(&[det_m, det_jjt]))
}

/// The relations of the functional constraint when none are given: lock the last r joints
/// (hₖ = q_{m+k}), as `kinsym simulate` does by default.
pub(super) fn default_relations(graph: &mut Graph, d: &Derivation) -> Vec<ExprId> {
    let m = d.model.task_dim();
    d.model.joints[m..].iter().map(|&q| graph.sym(q)).collect()
}

/// The columns of `law`, or `None` for a law that is not linear in ẋ or has no symbolic form
/// (see [`super::not_analysed_reason`]). `relations` are the functional constraint's hₖ.
pub(super) fn columns(
    graph: &mut Graph,
    d: &Derivation,
    law: Law,
    relations: &[ExprId],
) -> Result<Option<Columns>, crate::derivation::DerivationError> {
    let m = d.model.task_dim();
    let grad = || d.extension.constraint_grad.clone();
    Ok(Some(match law {
        Law::PseudoInverse => {
            let (numerators, denominator) = pseudo_inverse(graph, d);
            let r = d.redundancy();
            Columns {
                numerators,
                denominator,
                covectors: d.null_space.columns(),
                denominator_name: "det JJᵀ",
                covector_name: if r == 1 { "n_J" } else { "Zᵀ" },
            }
        }
        Law::ExtendedJacobian => Columns {
            numerators: extension_columns(graph, &d.extension, m),
            denominator: d.extension.det,
            covectors: grad(),
            denominator_name: "det J_e",
            covector_name: "∂G/∂q",
        },
        Law::GeneralizedInverse => {
            let (numerators, denominator) = generalized_inverse(graph, d);
            Columns {
                numerators,
                denominator,
                covectors: grad(),
                denominator_name: "(∂G/∂q·Z)·det JJᵀ",
                covector_name: "∂G/∂q",
            }
        }
        Law::Functional => {
            let ext = Extension::functional(graph, &d.model, relations.to_vec())?;
            Columns {
                numerators: extension_columns(graph, &ext, m),
                denominator: ext.det,
                covectors: ext.constraint_grad,
                denominator_name: "det [J; ∂h/∂q]",
                covector_name: "∂h/∂q",
            }
        }
        Law::NullSpace | Law::Dls | Law::ExtendedJacobianNumeric => return Ok(None),
    }))
}
