//! The numbers of a `kinsym simulate` run as its flags give them, checked before any robot is
//! loaded: [`RunSpec`] (cycles, period, integrator and its tolerance or step, CLIK gain, the
//! laws' settings) with [`RunSpec::validate`], and [`parse_laws`] for the `--law` list. The
//! errors ([`RunSpecError`]) name the flags, as the command prints them.
//!
//! ```
//! use kinsym::solve::LawSettings;
//! use kinsym::trajectory::{IntegratorKind, RunSpec, RunSpecError};
//! let spec = RunSpec {
//!     cycles: 10,
//!     period: std::f64::consts::TAU,
//!     integrator: IntegratorKind::DormandPrince,
//!     tolerance: 1e-10,
//!     step: None,
//!     clik: None,
//!     settings: LawSettings::default(),
//! };
//! assert_eq!(spec.validate(), Ok(()));
//! let bad = RunSpec { cycles: 0, ..spec };
//! assert_eq!(bad.validate(), Err(RunSpecError::NoCycles));
//! assert_eq!(bad.validate().unwrap_err().to_string(), "--cycles must be at least 1");
//! ```

use super::integrate::Integrator;
use super::simulate::Options;
use crate::solve::{Law, LawSettings};

/// The most cycles one run may ask for: enough for any repeatability study, and a bound on the
/// per-cycle records every law keeps (q(kT) and its closure error, about 100 bytes a cycle for
/// a 7-joint arm; an unbounded count filled memory before any output). The step budget is per
/// cycle and the trace of samples is thinned to a fixed size ([`Options`]), so neither limits
/// the count below this.
pub const MAX_CYCLES: usize = 1_000_000;

/// The integrator a [`RunSpec`] asks for; [`RunSpec::integrator`] gives it its parameters.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum IntegratorKind {
    /// Fixed-step RK4 ([`Integrator::Rk4`]).
    Rk4,
    /// Adaptive Dormand–Prince ([`Integrator::DormandPrince`]).
    DormandPrince,
}

/// A run as `kinsym simulate` is asked for it, before the robot, the path and the start are
/// known; [`RunSpec::validate`] checks it and [`RunSpec::options`] turns it into [`Options`]
/// (joint limits and periodic joints come from the robot, later).
#[derive(Clone, Debug, PartialEq)]
pub struct RunSpec {
    /// The number of cycles, 1 to [`MAX_CYCLES`] (1 for an open path).
    pub cycles: usize,
    /// The duration of one cycle.
    pub period: f64,
    /// The integrator.
    pub integrator: IntegratorKind,
    /// The relative tolerance of Dormand–Prince (its absolute tolerance is 1e-2 of it);
    /// checked whichever integrator runs.
    pub tolerance: f64,
    /// The RK4 step (default: the period / 400); checked whichever integrator runs.
    pub step: Option<f64>,
    /// The CLIK gain K (none: open loop).
    pub clik: Option<f64>,
    /// The gain and damping of the laws; [`RunSpec::validate`] checks the gain (the damping is
    /// checked by the laws that use it, when they are built).
    pub settings: LawSettings,
}

/// Why a [`RunSpec`] or a `--law` list is refused; the message names the flag.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum RunSpecError {
    /// A name in the `--law` list is not a law of [`Law::ALL`].
    #[error("--law: unknown law '{name}'; known: {}, all", law_names())]
    UnknownLaw {
        /// The name as given (trimmed).
        name: String,
    },
    /// No cycles.
    #[error("--cycles must be at least 1")]
    NoCycles,
    /// More than [`MAX_CYCLES`] cycles.
    #[error("--cycles {cycles}: at most {max} cycles (each law keeps per-cycle metrics)", max = MAX_CYCLES)]
    TooManyCycles {
        /// The number asked for.
        cycles: usize,
    },
    /// A period that is not finite and positive.
    #[error("--period must be finite and positive, got {0}")]
    Period(f64),
    /// A tolerance that is not finite and positive.
    #[error("--tolerance must be finite and positive, got {0}")]
    Tolerance(f64),
    /// A null-space gain that is not finite and ≥ 0.
    #[error("--gain must be finite and ≥ 0, got {0}")]
    Gain(f64),
    /// A CLIK gain that is not finite and ≥ 0.
    #[error("--clik must be finite and ≥ 0, got {0}")]
    Clik(f64),
    /// An RK4 step that is not finite and positive, or shorter than 1e-9 of the period.
    #[error("--step must be finite, positive and at least 1e-9 of the period, got {0}")]
    Step(f64),
}

/// The names of [`Law::ALL`], comma-separated.
fn law_names() -> String {
    Law::ALL.iter().map(|l| l.name()).collect::<Vec<_>>().join(", ")
}

/// The laws of a `--law` list: `all` ([`Law::ALL`], in its order) or names separated by
/// commas, in the order given.
pub fn parse_laws(text: &str) -> Result<Vec<Law>, RunSpecError> {
    if text.trim() == "all" {
        return Ok(Law::ALL.to_vec());
    }
    text.split(',')
        .map(|name| {
            let name = name.trim();
            Law::from_name(name).ok_or_else(|| RunSpecError::UnknownLaw { name: name.to_owned() })
        })
        .collect()
}

impl RunSpec {
    /// Checks the numbers, in this order: the cycles (at least 1, at most [`MAX_CYCLES`]),
    /// the period (finite, positive), the tolerance (finite, positive), the gain and the CLIK
    /// gain (finite, ≥ 0), the step (finite, positive, at least 1e-9 of the period).
    pub fn validate(&self) -> Result<(), RunSpecError> {
        let positive = |x: f64| x.is_finite() && x > 0.0;
        let non_negative = |x: f64| x.is_finite() && x >= 0.0;
        if self.cycles == 0 {
            return Err(RunSpecError::NoCycles);
        }
        if self.cycles > MAX_CYCLES {
            return Err(RunSpecError::TooManyCycles { cycles: self.cycles });
        }
        if !positive(self.period) {
            return Err(RunSpecError::Period(self.period));
        }
        if !positive(self.tolerance) {
            return Err(RunSpecError::Tolerance(self.tolerance));
        }
        if !non_negative(self.settings.gain) {
            return Err(RunSpecError::Gain(self.settings.gain));
        }
        match self.clik {
            Some(k) if !non_negative(k) => return Err(RunSpecError::Clik(k)),
            _ => {}
        }
        match self.step {
            Some(h) if !(positive(h) && h >= self.period * 1e-9) => Err(RunSpecError::Step(h)),
            _ => Ok(()),
        }
    }

    /// The integrator with its parameters: Dormand–Prince with rtol = the tolerance and
    /// atol = 1e-2 of it, or RK4 with the step (default: the period / 400).
    pub fn integrator(&self) -> Integrator {
        match self.integrator {
            IntegratorKind::DormandPrince => {
                Integrator::DormandPrince { rtol: self.tolerance, atol: self.tolerance * 1e-2 }
            }
            IntegratorKind::Rk4 => {
                Integrator::Rk4 { step: self.step.unwrap_or(self.period / 400.0) }
            }
        }
    }

    /// The [`Options`] of the run: the cycles, the integrator and the CLIK gain, the rest at
    /// its default.
    pub fn options(&self) -> Options {
        Options::default()
            .with_cycles(self.cycles)
            .with_integrator(self.integrator())
            .with_clik(self.clik)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The CLI's defaults: one cycle of 2π, Dormand–Prince at 1e-10, open loop, k = 1.
    fn spec() -> RunSpec {
        RunSpec {
            cycles: 1,
            period: std::f64::consts::TAU,
            integrator: IntegratorKind::DormandPrince,
            tolerance: 1e-10,
            step: None,
            clik: None,
            settings: LawSettings::default(),
        }
    }

    fn with_gain(gain: f64) -> RunSpec {
        RunSpec { settings: LawSettings { gain, ..LawSettings::default() }, ..spec() }
    }

    #[test]
    fn every_rejected_value_names_its_flag() {
        let nan = f64::NAN;
        let inf = f64::INFINITY;
        let rejected: Vec<(RunSpec, RunSpecError, &str)> = vec![
            (
                RunSpec { cycles: 0, ..spec() },
                RunSpecError::NoCycles,
                "--cycles must be at least 1",
            ),
            (
                RunSpec { cycles: MAX_CYCLES + 1, ..spec() },
                RunSpecError::TooManyCycles { cycles: MAX_CYCLES + 1 },
                "--cycles 1000001: at most 1000000 cycles (each law keeps per-cycle metrics)",
            ),
            (
                RunSpec { cycles: usize::MAX, ..spec() },
                RunSpecError::TooManyCycles { cycles: usize::MAX },
                "--cycles 18446744073709551615: at most 1000000 cycles",
            ),
            (
                RunSpec { period: 0.0, ..spec() },
                RunSpecError::Period(0.0),
                "--period must be finite and positive, got 0",
            ),
            (RunSpec { period: -1.0, ..spec() }, RunSpecError::Period(-1.0), "got -1"),
            (RunSpec { period: inf, ..spec() }, RunSpecError::Period(inf), "got inf"),
            (
                RunSpec { tolerance: 0.0, ..spec() },
                RunSpecError::Tolerance(0.0),
                "--tolerance must be finite and positive, got 0",
            ),
            (
                RunSpec { tolerance: -1e-9, ..spec() },
                RunSpecError::Tolerance(-1e-9),
                "got -0.000000001",
            ),
            (with_gain(-1.0), RunSpecError::Gain(-1.0), "--gain must be finite and ≥ 0, got -1"),
            (with_gain(inf), RunSpecError::Gain(inf), "got inf"),
            (
                RunSpec { clik: Some(-1.0), ..spec() },
                RunSpecError::Clik(-1.0),
                "--clik must be finite and ≥ 0, got -1",
            ),
            (RunSpec { clik: Some(inf), ..spec() }, RunSpecError::Clik(inf), "got inf"),
            (
                RunSpec { step: Some(0.0), ..spec() },
                RunSpecError::Step(0.0),
                "--step must be finite, positive and at least 1e-9 of the period, got 0",
            ),
            (RunSpec { step: Some(-0.1), ..spec() }, RunSpecError::Step(-0.1), "got -0.1"),
            (RunSpec { step: Some(inf), ..spec() }, RunSpecError::Step(inf), "got inf"),
            (
                RunSpec { period: 1.0, step: Some(0.99e-9), ..spec() },
                RunSpecError::Step(0.99e-9),
                "got 0.00000000099",
            ),
        ];
        for (spec, error, text) in rejected {
            let got = spec.validate();
            assert_eq!(got.as_ref().err(), Some(&error), "{spec:?}");
            let message = got.unwrap_err().to_string();
            assert!(message.contains(text), "{message} lacks {text}");
        }
        // NaN is not equal to itself: compare the messages.
        for (spec, text) in [
            (RunSpec { period: nan, ..spec() }, "--period must be finite and positive, got NaN"),
            (
                RunSpec { tolerance: nan, ..spec() },
                "--tolerance must be finite and positive, got NaN",
            ),
            (with_gain(nan), "--gain must be finite and ≥ 0, got NaN"),
            (RunSpec { clik: Some(nan), ..spec() }, "--clik must be finite and ≥ 0, got NaN"),
            (RunSpec { step: Some(nan), ..spec() }, "at least 1e-9 of the period, got NaN"),
        ] {
            let message = spec.validate().unwrap_err().to_string();
            assert!(message.contains(text), "{message} lacks {text}");
        }
    }

    #[test]
    fn checks_come_in_the_order_of_the_flags() {
        // Several bad values: the first check that fails is reported.
        let bad = RunSpec { cycles: 0, period: -1.0, tolerance: -1.0, ..spec() };
        assert_eq!(bad.validate(), Err(RunSpecError::NoCycles));
        let bad = RunSpec { period: -1.0, tolerance: -1.0, clik: Some(-1.0), ..spec() };
        assert_eq!(bad.validate(), Err(RunSpecError::Period(-1.0)));
        let bad = RunSpec { tolerance: -1.0, step: Some(-1.0), ..with_gain(-1.0) };
        assert_eq!(bad.validate(), Err(RunSpecError::Tolerance(-1.0)));
        let bad = RunSpec { clik: Some(-1.0), ..with_gain(-2.0) };
        assert_eq!(bad.validate(), Err(RunSpecError::Gain(-2.0)));
        // The tolerance and the step are checked whichever integrator runs.
        let rk4 = RunSpec { integrator: IntegratorKind::Rk4, tolerance: 0.0, ..spec() };
        assert_eq!(rk4.validate(), Err(RunSpecError::Tolerance(0.0)));
        let dopri = RunSpec { step: Some(0.0), ..spec() };
        assert_eq!(dopri.validate(), Err(RunSpecError::Step(0.0)));
    }

    #[test]
    fn boundary_values_are_accepted() {
        let accepted = [
            RunSpec { cycles: 1, ..spec() },
            RunSpec { cycles: MAX_CYCLES, ..spec() },
            RunSpec { period: f64::MIN_POSITIVE, ..spec() },
            RunSpec { tolerance: f64::MIN_POSITIVE, ..spec() },
            with_gain(0.0),
            RunSpec { clik: Some(0.0), ..spec() },
            // Exactly 1e-9 of the period.
            RunSpec { period: 1.0, step: Some(1e-9), ..spec() },
            RunSpec { period: 2.0, step: Some(2.0 * 1e-9), ..spec() },
        ];
        for spec in accepted {
            assert_eq!(spec.validate(), Ok(()), "{spec:?}");
        }
    }

    #[test]
    fn options_carry_the_integrator_and_its_parameters() {
        let dopri = RunSpec { cycles: 3, tolerance: 1e-8, clik: Some(2.0), ..spec() };
        let options = dopri.options();
        assert_eq!((options.cycles, options.clik), (3, Some(2.0)));
        assert_eq!(options.integrator, Integrator::DormandPrince { rtol: 1e-8, atol: 1e-10 });
        // The other options are the defaults.
        let defaults = Options::default();
        assert_eq!(
            (options.max_samples, options.singular_ratio),
            (defaults.max_samples, defaults.singular_ratio)
        );
        let rk4 = RunSpec { integrator: IntegratorKind::Rk4, period: 4.0, ..spec() };
        assert_eq!(rk4.integrator(), Integrator::Rk4 { step: 0.01 });
        let rk4 = RunSpec { step: Some(0.5), ..rk4 };
        assert_eq!(rk4.integrator(), Integrator::Rk4 { step: 0.5 });
    }

    #[test]
    fn law_lists_keep_their_order_and_name_unknown_laws() {
        assert_eq!(parse_laws(" all ").unwrap(), Law::ALL.to_vec());
        assert_eq!(
            parse_laws("dls, extended_jacobian").unwrap(),
            [Law::Dls, Law::ExtendedJacobian]
        );
        let error = parse_laws("extended_jacobian, magic").unwrap_err();
        assert_eq!(error, RunSpecError::UnknownLaw { name: "magic".into() });
        let message = error.to_string();
        assert!(message.starts_with("--law: unknown law 'magic'; known: extended_jacobian, "));
        assert!(message.ends_with("extended_jacobian_numeric, all"), "{message}");
        // Every law of the catalog is listed, and an empty name is unknown.
        assert!(Law::ALL.iter().all(|l| message.contains(l.name())));
        assert!(
            matches!(parse_laws("dls,"), Err(RunSpecError::UnknownLaw { name }) if name.is_empty())
        );
    }
}
