//! The readable report of `kinsym poles`, one function per section.

use crate::expr::Graph;

use super::super::analysis::{Analysis, Crossing, FactorInfo, FactorPoly, RealZeros};
use super::notation::{fmt_q, product_text};

/// Appends `s` and a newline.
fn push(out: &mut String, s: String) {
    out.push_str(&s);
    out.push('\n');
}

impl Analysis {
    /// The report as text.
    pub fn to_text(&self, graph: &Graph) -> String {
        let mut out = String::new();
        self.header_text(graph, &mut out);
        self.entries_text(&mut out);
        self.denominator_text(&mut out);
        self.roots_text(&mut out);
        self.cancelled_text(&mut out);
        self.branches_text(&mut out);
        self.crossings_text(&mut out);
        self.example_5_1_text(&mut out);
        if !self.notes.is_empty() {
            out.push('\n');
            for note in &self.notes {
                push(&mut out, format!("note: {note}"));
            }
        }
        out
    }

    fn header_text(&self, graph: &Graph, out: &mut String) {
        let (n, m) = self.dims;
        push(
            out,
            format!(
                "robot {}: n = {n} joints, task {} (m = {m}), r = 1; objective {}",
                self.robot,
                self.task.name(),
                self.objective
            ),
        );
        let names = self.angle_names(graph);
        let tangents: Vec<String> = (0..names.len())
            .map(|i| format!("{} = tan({}/2)", self.vars.var_name(graph, i as u32), names[i]))
            .collect();
        push(out, format!("half-angle tangents: {}", tangents.join(", ")));
        if let Some(rel) = &self.relation {
            push(out, format!("restricted to {} (substituted before reducing)", rel.text));
        }
        out.push('\n');
    }

    fn entries_text(&self, out: &mut String) {
        push(
            out,
            "(5.4) (∂G/∂q · J⁺)/(∂G/∂q · n_J), J⁺ = Jᵀ adj(JJᵀ)/det(JJᵀ), in lowest terms:"
                .to_owned(),
        );
        for (k, e) in self.entries.iter().enumerate() {
            push(out, format!("  [{}] = ({}) / ({})", k + 1, e.numerator, e.denominator));
        }
        out.push('\n');
    }

    fn denominator_text(&self, out: &mut String) {
        push(out, "common denominator in lowest terms (irreducible factors over Q):".to_owned());
        let list: Vec<(FactorInfo, u32)> =
            self.denominator.iter().map(|f| (f.info.clone(), f.multiplicity)).collect();
        push(out, format!("  {}", product_text(&list, &self.vars)));
        push(
            out,
            format!("  {:<3} {:<5} {:<12} {:<32} half-angle", "#", "mult", "kind", "trig form"),
        );
        for (i, f) in self.denominator.iter().enumerate() {
            let half = match f.info.factor {
                FactorPoly::AtPi(_) => format!("{} (t = ∞)", f.info.halfangle),
                _ => f.info.halfangle.clone(),
            };
            let (num, mult, kind) = (i + 1, f.multiplicity, f.kind.name());
            if f.info.trig.chars().count() > 32 {
                push(out, format!("  {num:<3} {mult:<5} {kind:<12} {}", f.info.trig));
                push(out, format!("  {:<3} {:<5} {:<12} {:<32} {half}", "", "", "", ""));
            } else {
                push(out, format!("  {num:<3} {mult:<5} {kind:<12} {:<32} {half}", f.info.trig));
            }
        }
        out.push('\n');
    }

    fn roots_text(&self, out: &mut String) {
        push(out, "real roots of the denominator factors, q in (−π, π]:".to_owned());
        for (i, f) in self.denominator.iter().enumerate() {
            let text = match &f.real {
                RealZeros::Points { q, .. } if q.is_empty() => "none (no real zero)".to_owned(),
                RealZeros::Points { joint, q } => q
                    .iter()
                    .map(|&x| format!("{joint} = {}", fmt_q(x)))
                    .collect::<Vec<_>>()
                    .join(", "),
                RealZeros::Curve { joints, witness: Some(w) } => format!(
                    "a curve in ({}), e.g. through ({})",
                    joints.join(", "),
                    w.iter().map(|x| format!("{x:.6}")).collect::<Vec<_>>().join(", ")
                ),
                RealZeros::Curve { joints, witness: None } => format!(
                    "a curve in ({}); no real point found by sampling (not proven empty)",
                    joints.join(", ")
                ),
                RealZeros::Parametric => "depends on the robot's parameters".to_owned(),
            };
            push(out, format!("  factor {}: {text}", i + 1));
        }
    }

    fn cancelled_text(&self, out: &mut String) {
        if self.cancelled.is_empty() {
            return;
        }
        out.push('\n');
        push(out, "factors of det JJᵀ·(∂G/∂q·n_J) that cancel from (5.4) (zeros of det J_e that are not poles):".to_owned());
        for f in &self.cancelled {
            let roots = match &f.real {
                RealZeros::Points { joint, q } if !q.is_empty() => {
                    format!(
                        "; real roots {}",
                        q.iter()
                            .map(|&x| format!("{joint} = {}", fmt_q(x)))
                            .collect::<Vec<_>>()
                            .join(", ")
                    )
                }
                _ => String::new(),
            };
            push(
                out,
                format!(
                    "  {} [{}], multiplicity {} → 0{roots}",
                    f.info.trig, f.info.halfangle, f.raw_multiplicity
                ),
            );
        }
    }

    fn branches_text(&self, out: &mut String) {
        out.push('\n');
        push(out, "factors of G (the branches of G = 0):".to_owned());
        for b in &self.g_factors {
            let proof = if b.info.proven_irreducible { "" } else { ", not proven irreducible" };
            let mult = if b.multiplicity > 1 {
                format!(", multiplicity {}", b.multiplicity)
            } else {
                String::new()
            };
            push(
                out,
                format!("  {:<16} {}   [{}]{mult}{proof}", b.name, b.info.trig, b.info.halfangle),
            );
        }
    }

    fn crossings_text(&self, out: &mut String) {
        if let Some(rel) = &self.relation {
            if rel.on_g_zero && !rel.branches.is_empty() {
                push(
                    out,
                    format!("  {} lies on the branch {}", rel.text, rel.branches.join(" and ")),
                );
            }
            for b in &rel.multiple {
                push(out, format!("  the branch {b} is a multiple factor: ∇G = 0 and J_e is singular all along it"));
            }
            out.push('\n');
            push(out, format!(
                "crossings of branches on {} (∇G = 0 there, so J_e is singular, yet the factor cancels from (5.4) on the branch):",
                rel.text
            ));
            if self.crossings.is_empty() {
                push(out, "  none".to_owned());
            }
            crossing_lines(&self.crossings, out);
        } else if !self.crossings.is_empty() {
            out.push('\n');
            push(
                out,
                "crossings of distinct branches of G = 0 (∇G = 0, J_e singular; found on a grid, Newton-refined):"
                    .to_owned(),
            );
            crossing_lines(&self.crossings, out);
        }
    }

    fn example_5_1_text(&self, out: &mut String) {
        let Some(cmp) = &self.example_5_1 else { return };
        out.push('\n');
        push(out, format!("Example 5.1: the paper states the common denominator {}", cmp.claim));
        push(out, format!("  claimed:           {}", cmp.claimed_product));
        push(out, format!("  computed (lowest): {}", cmp.computed_product));
        let yn = |b: bool| if b { "yes" } else { "no" };
        push(
            out,
            format!(
                "  same zero set: {}; same multiplicities: {}; claim in lowest terms: {}",
                yn(cmp.same_zero_set),
                yn(cmp.same_multiplicities),
                yn(cmp.claim_in_lowest_terms)
            ),
        );
        for (t, kc, ko) in &cmp.differences {
            push(out, format!("  {t}: multiplicity {kc} claimed, {ko} in lowest terms"));
        }
        push(out, format!("  verdict: {}", cmp.verdict));
    }
}

/// One line per crossing: `(q2, q3) = (…, …): branch × branch`.
fn crossing_lines(crossings: &[Crossing], out: &mut String) {
    for c in crossings {
        let (ns, vs): (Vec<String>, Vec<String>) =
            c.q.iter().map(|(n, v)| (n.clone(), fmt_q(*v))).unzip();
        push(
            out,
            format!("  ({}) = ({}): {}", ns.join(", "), vs.join(", "), c.branches.join(" × ")),
        );
    }
}
