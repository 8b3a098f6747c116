//! The closed-path experiment of Example 4.3 for several laws at once: every law runs along the
//! same path from the same start with the same options, and reports its own [`Run`] or the
//! error it stopped on. `kinsym simulate` and `kinsym paper` both run their laws through it.

use nalgebra::DVector;

use super::path::Path;
use super::simulate::{simulate_with_progress, Options, Run};
use super::TrajectoryError;
use crate::solve::{Law, LawSettings, Laws, SolveError};

/// One law's result in an experiment.
#[derive(Debug)]
pub struct LawRun {
    /// The law.
    pub law: Law,
    /// Its run, or why it could not start (a singularity at the start, bad options).
    pub run: Result<Run, TrajectoryError>,
}

/// Laws, a path, a start and the options of a run.
pub struct Experiment<'a> {
    /// The laws of one derivation.
    pub laws: &'a Laws,
    /// Gains and damping of the laws that have them.
    pub settings: LawSettings,
    /// The task path (shared by the laws, possibly across threads).
    pub path: &'a (dyn Path + Sync),
    /// The start, usually on G = 0 ([`super::initial_configuration`]).
    pub start: DVector<f64>,
    /// Cycles, integrator, drift correction, limits.
    pub options: Options,
}

impl Experiment<'_> {
    /// Builds every law of `which` (an error if one cannot be built), then runs them; with the
    /// `cli` feature the laws run in parallel (rayon), each calling `progress(index, t)` as its
    /// time advances. The results are in the order of `which` and do not depend on the
    /// scheduling.
    pub fn run(
        &self,
        which: &[Law],
        progress: &(dyn Fn(usize, f64) + Sync),
    ) -> Result<Vec<LawRun>, SolveError> {
        let built = which
            .iter()
            .map(|&law| self.laws.build(law, &self.settings).map(|s| (law, s)))
            .collect::<Result<Vec<_>, _>>()?;
        let one = |(index, (law, solver)): (usize, &(Law, crate::solve::BoxedLaw))| LawRun {
            law: *law,
            run: simulate_with_progress(
                &**solver,
                self.laws.model(),
                self.path,
                &self.start,
                &self.options,
                &|t| progress(index, t),
            ),
        };
        #[cfg(feature = "cli")]
        let runs = {
            use rayon::prelude::*;
            built.par_iter().enumerate().map(one).collect()
        };
        #[cfg(not(feature = "cli"))]
        let runs = built.iter().enumerate().map(one).collect();
        Ok(runs)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::expr::Graph;
    use crate::problem::ProblemSpec;
    use crate::trajectory::{initial_configuration, Ellipse, Integrator};

    #[test]
    fn each_law_gets_its_own_run_in_order_and_the_same_as_alone() {
        let mut g = Graph::new();
        let d = ProblemSpec::new("planar3r", "sin_sq(2,3)").derive(&mut g).unwrap().derivation;
        let laws = Laws::new(&g, &d, &[]).unwrap();
        let circle = Ellipse::circle(&[1.5, 0.0], 0.5, std::f64::consts::TAU).unwrap();
        let guess = DVector::from_row_slice(&[-1.0, 1.0, 1.0]);
        let start = initial_configuration(laws.model(), &circle.sample(0.0).0, &guess).unwrap();
        let options = Options::default()
            .with_cycles(2)
            .with_integrator(Integrator::Rk4 { step: std::f64::consts::TAU / 200.0 });
        let experiment = Experiment {
            laws: &laws,
            settings: LawSettings::default(),
            path: &circle,
            start: start.q.clone(),
            options: options.clone(),
        };
        let which = [Law::PseudoInverse, Law::ExtendedJacobian];
        let runs = experiment.run(&which, &|_, _| {}).unwrap();
        assert_eq!(runs.iter().map(|r| r.law).collect::<Vec<_>>(), which);
        for r in &runs {
            // The same as running the law on its own.
            let solver = laws.build(r.law, &LawSettings::default()).unwrap();
            let alone =
                crate::trajectory::simulate(&*solver, laws.model(), &circle, &start.q, &options)
                    .unwrap();
            let run = r.run.as_ref().unwrap();
            assert_eq!(run.q_final(), alone.q_final(), "{}", r.law.name());
        }
        // The paper's point: the extended Jacobian closes, the pseudoinverse does not.
        let closure =
            |k: usize| *runs[k].run.as_ref().unwrap().metrics.closure_error.last().unwrap();
        assert!(closure(1) < 1e-6 && closure(0) > 1e-3, "{} {}", closure(0), closure(1));
    }
}
