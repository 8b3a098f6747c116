//! Choosing the q̇ kernel among named candidate forms, by cost among the accurate ones.
//!
//! [`super::Kernels::new`] lowers q̇ = J_e⁻¹[ẋ; 0] several ways: by Cramer's rule or (r = 1) by
//! the generalised-inverse form (5.2)–(5.3), each with ∂G/∂q taken forward, by a reverse sweep
//! or by a second-order sweep. The forms are equal in exact arithmetic but not in floating
//! point: (5.2)–(5.3) solves J Jᵀ w = ẋ, which squares J's condition number, so on an arm whose
//! links differ by 1e6 it loses five digits where Cramer's rule loses none. Operation counts
//! alone cannot see that, so every candidate is run ([`Program::run`], the arithmetic of the
//! generated code) at deterministic pseudo-random configurations and compared with a stable
//! reference on the same numbers: J_e from the emitted J_e kernel, its rows scaled by powers of
//! two to unit norm (exact), solved by LU with full pivoting. A candidate is accurate when its
//! error stays within [`BOUND_FACTOR`]·n·ε·κ at every sample, κ being the condition number of
//! J_e with unit rows there (see [`BOUND_FACTOR`]); the cheapest accurate candidate wins, and
//! [`QdotChoice`] keeps every candidate's cost and error for `kinsym emit --stats`.

use std::fmt;

use nalgebra::{DMatrix, DVector};

use crate::lower::{OpCount, Program};

/// How q̇ is solved from J_e.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum QdotForm {
    /// Cramer's rule: the cofactors of J_e's task rows over det J_e.
    Cramer,
    /// (5.2)–(5.3): q̇ = y − n_J·(∂G·y)/(∂G·n_J) with y = Jᵀ(JJᵀ)⁻¹ẋ (r = 1 only).
    GeneralizedInverse,
}

/// How ∂G/∂q is computed inside the kernel.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum GradientForm {
    /// Forward derivatives of G, in their cheaper (raw or display) form.
    Forward,
    /// One reverse sweep per constraint, with shared adjoints.
    Reverse,
    /// ∇g by a reverse sweep and ∂G/∂q by a second sweep through its adjoints.
    SecondOrder,
}

impl fmt::Display for QdotForm {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            QdotForm::Cramer => "Cramer's rule",
            QdotForm::GeneralizedInverse => "generalised inverse (5.2)–(5.3)",
        })
    }
}

impl fmt::Display for GradientForm {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            GradientForm::Forward => "forward derivatives",
            GradientForm::Reverse => "a reverse sweep",
            GradientForm::SecondOrder => "a second-order sweep",
        })
    }
}

/// A candidate's accuracy at the sample configurations.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Accuracy {
    /// The worst ‖q̇ − q̇_ref‖∞ / ‖q̇_ref‖∞ over the samples (∞ for a non-finite q̇).
    pub error: f64,
    /// The worst ratio of that error to the sample's bound; at most 1 for an accurate form.
    pub ratio: f64,
}

impl Accuracy {
    /// Whether the error stayed within the bound at every sample.
    pub fn is_accurate(&self) -> bool {
        self.ratio <= 1.0
    }
}

/// One way of computing q̇, with its cost and accuracy.
#[derive(Clone, Debug, PartialEq)]
pub struct Candidate {
    /// The solve.
    pub form: QdotForm,
    /// The ∂G/∂q inside it.
    pub gradient: GradientForm,
    /// Its operations (q̇, det J_e and the Hadamard bound).
    pub ops: OpCount,
    /// The weighted cost the choice minimises (see `cost` in `kernels.rs`).
    pub cost: usize,
    /// Its error against the stable reference.
    pub accuracy: Accuracy,
}

impl Candidate {
    /// The candidate's name, as `emit --stats` prints it.
    pub fn name(&self) -> String {
        format!("{}, ∂G/∂q by {}", self.form, self.gradient)
    }
}

/// Every q̇ candidate and which one the kernel uses.
#[derive(Clone, Debug, PartialEq)]
pub struct QdotChoice {
    /// The candidates, in the order they were built.
    pub candidates: Vec<Candidate>,
    /// The index of the chosen one.
    pub chosen: usize,
    /// The number of sample configurations the accuracy was measured at.
    pub samples: usize,
}

impl QdotChoice {
    /// The chosen candidate.
    pub fn winner(&self) -> &Candidate {
        &self.candidates[self.chosen]
    }

    /// Why the winner won, in a few words.
    pub fn reason(&self) -> &'static str {
        if self.samples == 0 {
            "the cheapest (no regular sample configuration to check accuracy at)"
        } else if self.winner().accuracy.is_accurate() {
            "the cheapest accurate candidate"
        } else {
            "the most accurate candidate (none stayed within its bound)"
        }
    }
}

/// The accuracy bound is `BOUND_FACTOR · n · ε · κ`, κ the 2-norm condition number of J_e with
/// unit rows at the sample. A backward-stable solve of J_e errs by at most about n·ε·κ (row
/// scaling does not change that: it is Skeel's condition number that governs pivoted LU, and κ
/// of the equilibrated matrix bounds it), so the reference is within that of the truth and a
/// stable candidate within twice it. Cramer's rule and the cofactor sums add a few roundings per
/// term on top; 100 covers that with margin (every candidate stays below 0.02 of the bound on
/// the presets and the generated specs), while a form that squares a condition number misses
/// it by orders of magnitude (the generalised-inverse form on links 1e6, 1, 1e-6: error 2.7e-4,
/// 2.4e3 times the bound).
pub const BOUND_FACTOR: f64 = 100.0;

/// Samples where κ exceeds this are skipped: near a singularity every form, and the reference,
/// lose digits, and there is no verdict to be had (with κ = 1e8, q̇ ≈ 1e8·ẋ is meaningless
/// anyway).
const MAX_CONDITION: f64 = 1e8;

/// The number of regular samples the accuracy is measured at, and the most draws made to find
/// them.
const SAMPLES: usize = 24;
const MAX_DRAWS: usize = 256;

/// A small deterministic generator (SplitMix64), so that the choice is reproducible.
struct SplitMix(u64);

impl SplitMix {
    fn next(&mut self) -> f64 {
        self.0 = self.0.wrapping_add(0x9e37_79b9_7f4a_7c15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        z ^= z >> 31;
        (z >> 11) as f64 / (1u64 << 53) as f64
    }

    fn range(&mut self, a: f64, b: f64) -> f64 {
        a + (b - a) * self.next()
    }
}

/// One sample: q, ẋ, the reference q̇ and the bound on the relative error there.
struct Sample {
    q: Vec<f64>,
    xdot: Vec<f64>,
    reference: DVector<f64>,
    bound: f64,
}

/// The reference at (q, ẋ), or `None` where J_e is not finite, has a zero row, or is too close
/// to singular for a verdict.
fn sample(je_program: &Program, n: usize, q: Vec<f64>, xdot: Vec<f64>) -> Option<Sample> {
    let entries = je_program.run(&[&q]);
    if entries.len() != n * n || !entries.iter().all(|x| x.is_finite()) {
        return None;
    }
    let mut je = DMatrix::from_row_slice(n, n, &entries);
    let mut rhs = DVector::zeros(n);
    rhs.rows_mut(0, xdot.len()).copy_from_slice(&xdot);
    for (i, mut row) in je.row_iter_mut().enumerate() {
        let norm = row.norm();
        if norm == 0.0 || !norm.is_finite() {
            return None;
        }
        // A power of two, so that the scaling is exact.
        let scale = 2f64.powi(-(norm.log2().floor() as i32).clamp(-1000, 1000));
        row *= scale;
        rhs[i] *= scale;
    }
    let singular_values = je.singular_values();
    let (smin, smax) = (singular_values.min(), singular_values.max());
    let condition = smax / smin;
    if smin == 0.0 || !condition.is_finite() || condition > MAX_CONDITION {
        return None;
    }
    let reference = je.full_piv_lu().solve(&rhs)?;
    if !reference.iter().all(|x| x.is_finite()) || reference.amax() == 0.0 {
        return None;
    }
    let bound = BOUND_FACTOR * n as f64 * f64::EPSILON * condition;
    Some(Sample { q, xdot, reference, bound })
}

/// Deterministic pseudo-random samples: joint values in (−π, π), task velocities in (−1, 1).
fn samples(je_program: &Program, n: usize, m: usize) -> Vec<Sample> {
    let mut rng = SplitMix(0x6b69_6e73_796d_0001);
    let mut out = Vec::new();
    for _ in 0..MAX_DRAWS {
        if out.len() == SAMPLES {
            break;
        }
        let q: Vec<f64> =
            (0..n).map(|_| rng.range(-std::f64::consts::PI, std::f64::consts::PI)).collect();
        let xdot: Vec<f64> = (0..m).map(|_| rng.range(-1.0, 1.0)).collect();
        out.extend(sample(je_program, n, q, xdot));
    }
    out
}

/// The error of a q̇ program (outputs q̇ first) at the samples.
fn accuracy(program: &Program, n: usize, samples: &[Sample]) -> Accuracy {
    let mut worst = Accuracy { error: 0.0, ratio: 0.0 };
    for s in samples {
        let out = program.run(&[&s.q, &s.xdot]);
        let deviation = out.iter().take(n).zip(s.reference.iter()).fold(0.0f64, |acc, (a, b)| {
            if (a - b).is_nan() {
                f64::INFINITY
            } else {
                acc.max((a - b).abs())
            }
        });
        let error = deviation / s.reference.amax();
        worst.error = worst.error.max(error);
        worst.ratio = worst.ratio.max(error / s.bound);
    }
    worst
}

/// A candidate program before the choice.
pub(super) struct Built {
    pub form: QdotForm,
    pub gradient: GradientForm,
    pub program: Program,
}

/// Measures every candidate against the stable reference and picks the cheapest accurate one
/// (the most accurate when none is, the cheapest when no sample is regular). `je_program`
/// computes J_e row by row from q; the candidates compute q̇ (first n outputs) from q and ẋ.
pub(super) fn choose(
    built: Vec<Built>,
    je_program: &Program,
    n: usize,
    m: usize,
) -> Option<(Program, QdotChoice)> {
    let samples = samples(je_program, n, m);
    let mut candidates = Vec::with_capacity(built.len());
    let mut programs = Vec::with_capacity(built.len());
    for b in built {
        candidates.push(Candidate {
            form: b.form,
            gradient: b.gradient,
            ops: b.program.op_count(),
            cost: super::kernels::cost(&b.program),
            accuracy: accuracy(&b.program, n, &samples),
        });
        programs.push(b.program);
    }
    let cheapest = |pool: &mut dyn Iterator<Item = usize>| pool.min_by_key(|&i| candidates[i].cost);
    let chosen = if samples.is_empty() {
        cheapest(&mut (0..candidates.len()))
    } else {
        cheapest(&mut (0..candidates.len()).filter(|&i| candidates[i].accuracy.is_accurate()))
            .or_else(|| {
                (0..candidates.len()).min_by(|&a, &b| {
                    candidates[a].accuracy.ratio.total_cmp(&candidates[b].accuracy.ratio)
                })
            })
    }?;
    let program = programs.swap_remove(chosen);
    Some((program, QdotChoice { candidates, chosen, samples: samples.len() }))
}

/// The candidate table of `kinsym emit --stats`.
pub(super) fn describe(choice: &QdotChoice, n: usize) -> String {
    use std::fmt::Write as _;
    let mut s = String::new();
    let _ = writeln!(s, "qdot form:         {} — {}", choice.winner().name(), choice.reason());
    let _ = writeln!(
        s,
        "qdot candidates (cost = add/sub + mul + neg + 8·div + 20·(sin_cos + other functions); error = worst ‖q̇ − q̇_ref‖∞/‖q̇_ref‖∞ at {} sample configurations against LU on J_e with unit rows; bound = {}·n·ε·κ = {:.1e}·κ):",
        choice.samples,
        BOUND_FACTOR,
        BOUND_FACTOR * n as f64 * f64::EPSILON
    );
    for (i, c) in choice.candidates.iter().enumerate() {
        let mark = if i == choice.chosen {
            "chosen  "
        } else if c.accuracy.is_accurate() || choice.samples == 0 {
            "        "
        } else {
            "rejected"
        };
        let _ = writeln!(
            s,
            "  {mark} {:<60} cost {:>7}  error {:.1e} ({:.1e} of its bound)",
            c.name(),
            c.cost,
            c.accuracy.error,
            c.accuracy.ratio
        );
    }
    s
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::derivation::Derivation;
    use crate::emit::Kernels;
    use crate::expr::Graph;
    use crate::kinematics::Chain;
    use crate::objective::Objective;

    fn kernels(
        graph: &mut Graph,
        chain: Chain,
        task: crate::kinematics::Task,
        objective: &str,
    ) -> Kernels {
        let model = chain.model(graph, task).unwrap();
        let d = Derivation::new(graph, model, Objective::parse(objective).unwrap()).unwrap();
        Kernels::new(graph, &d).unwrap()
    }

    /// q̇ of a kernel against LU with full pivoting on the J_e kernel's values (rows scaled to
    /// unit norm), as ‖·‖∞ relative.
    fn error_against_lu(k: &Kernels, q: &[f64], xdot: &[f64]) -> f64 {
        let n = k.dof;
        let s = sample(&k.extended_jacobian, n, q.to_vec(), xdot.to_vec()).unwrap();
        accuracy(&k.qdot, n, std::slice::from_ref(&s)).error
    }

    /// See: issue #14, defect 6. The emitted solver of the planar arm with links 1e6, 1, 1e-6
    /// agrees with the 60-digit q̇ to 1e-12 relative, and `--stats` names the winner and rejects
    /// the generalised-inverse form, which errs by ~1e-4 there.
    #[test]
    fn badly_scaled_planar_arm_gets_an_accurate_solver() {
        let mut g = Graph::new();
        let (chain, task) = Chain::preset(&mut g, "planar:1e6,1,1e-6").unwrap();
        let k = kernels(&mut g, chain, task, "sin_sq(2,3)");
        let qdot = k.qdot.run(&[&[0.3, 0.7, -0.4], &[0.1, -0.2]]);
        let expected = crate::evaluator::BADLY_SCALED_QDOT;
        let scale = expected.iter().fold(0.0f64, |s, x| s.max(x.abs()));
        for (a, b) in qdot.iter().zip(expected) {
            assert!((a - b).abs() <= 1e-12 * scale, "{qdot:?}");
        }
        let choice = &k.qdot_choice;
        assert_eq!(choice.winner().form, QdotForm::Cramer);
        assert_eq!(choice.samples, SAMPLES);
        for c in &choice.candidates {
            assert_eq!(c.accuracy.is_accurate(), c.form == QdotForm::Cramer, "{}", c.name());
        }
        let mut g = Graph::new();
        let (chain, task) = Chain::preset(&mut g, "planar:1e6,1,1e-6").unwrap();
        let model = chain.model(&mut g, task).unwrap();
        let d = Derivation::new(&mut g, model, Objective::parse("sin_sq(2,3)").unwrap()).unwrap();
        let stats = crate::emit::stats(&mut g, &d).unwrap();
        assert!(
            stats.contains("qdot form:         Cramer's rule, ∂G/∂q by forward derivatives — the cheapest accurate candidate"),
            "{stats}"
        );
        assert!(
            stats.contains("  chosen   Cramer's rule, ∂G/∂q by forward derivatives "),
            "{stats}"
        );
        assert!(
            stats.contains(
                "  rejected generalised inverse (5.2)–(5.3), ∂G/∂q by forward derivatives "
            ),
            "{stats}"
        );
    }

    /// See: issue #14, defect 6. On the iiwa with its shoulder offset made 3.6e5 and its elbow
    /// offset 4e-6, the generalised-inverse form is the cheapest candidate (as on the real
    /// iiwa) but errs by ~1e-4; by cost alone it was emitted. Now Cramer's rule is, and the
    /// emitted q̇ matches a stable solve of the emitted J_e within its bound.
    #[test]
    fn cheaper_but_inaccurate_forms_are_not_emitted() {
        let mut g = Graph::new();
        let text = include_str!("../../robots/iiwa7.toml")
            .replace("d = 0.36\n", "d = 3.6e5\n")
            .replace("d = 0.40\n", "d = 4e-6\n");
        let chain = Chain::from_toml_str(&mut g, &text, "iiwa_scaled.toml").unwrap();
        let k = kernels(&mut g, chain, crate::kinematics::Task::Pose, "joint_centering");
        let choice = &k.qdot_choice;
        let cheapest = choice.candidates.iter().min_by_key(|c| c.cost).unwrap();
        assert_eq!(cheapest.form, QdotForm::GeneralizedInverse);
        assert!(!cheapest.accuracy.is_accurate(), "{:?}", cheapest.accuracy);
        let winner = choice.winner();
        assert_eq!(winner.form, QdotForm::Cramer);
        assert!(winner.accuracy.is_accurate());
        assert!(choice
            .candidates
            .iter()
            .all(|c| !c.accuracy.is_accurate() || c.cost >= winner.cost));
        // At the samples the bound holds by construction; at another configuration too.
        let q = [0.4, -0.7, 0.9, 1.1, -0.3, 0.8, 0.2];
        let xdot = [0.1, -0.2, 0.05, 0.3, -0.1, 0.2];
        let error = error_against_lu(&k, &q, &xdot);
        assert!(error < 1e-9, "{error:e}");
    }

    /// The samples and hence the choice are deterministic.
    #[test]
    fn the_choice_is_reproducible() {
        let mut a = SplitMix(7);
        let mut b = SplitMix(7);
        let (x, y): (Vec<f64>, Vec<f64>) = (0..5).map(|_| (a.next(), b.next())).unzip();
        assert_eq!(x, y);
        assert!(x.iter().all(|v| (0.0..1.0).contains(v)));
    }
}
