//! One trajectory of the model: builds the system from (Mach, options, motion, initial
//! condition), integrates it with the chosen switching formulation, and reports to an
//! observer. Everything above this (simulate, sweeps, bench) goes through [`Trajectory`]
//! (or [`trajectory`], one trajectory from start to end).

use crate::error::ModelError;
use crate::model::{Aeroelastic, InitialCondition, ModelOptions, Motion, Params, Switching};
use crate::ode::{IntegrationError, Observer, Options, Outcome, Stepper, Tolerances};

/// Integrator settings of a run.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Settings {
    pub switching: Switching,
    pub tol: Tolerances,
    /// Largest step in s (∞: none).
    pub h_max: f64,
    /// Also locate the kinks (events formulation only).
    pub locate_kinks: bool,
    /// Guard samples per step (see [`Options::event_samples`]).
    pub event_samples: usize,
}

impl Default for Settings {
    fn default() -> Self {
        Settings {
            switching: Switching::Events,
            tol: Tolerances::default(),
            h_max: f64::INFINITY,
            locate_kinks: false,
            event_samples: 3,
        }
    }
}

impl Settings {
    pub fn with(switching: Switching, rtol: f64) -> Self {
        Settings { switching, tol: Tolerances::uniform(rtol), ..Settings::default() }
    }

    pub fn options(&self) -> Options<16> {
        let mut o = Options::with_tolerances(self.tol).with_h_max(self.h_max);
        o.event_samples = self.event_samples;
        o
    }
}

/// A failed run, naming the layer that failed.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum RunError {
    #[error(transparent)]
    Model(#[from] ModelError),
    #[error(transparent)]
    Integration(#[from] IntegrationError),
}

/// Where a trajectory starts.
#[derive(Clone, Debug, PartialEq)]
pub enum TrajectoryStart {
    /// (α0, α'0, ξ0, ξ'0) with the aero states at rest or steady [D9].
    Condition(InitialCondition),
    /// A full 16-state vector (e.g. the end of a previous run, for continuation); the
    /// mode is read from it [D11].
    State([f64; 16]),
}

/// A trajectory's definition.
#[derive(Clone, Debug, PartialEq)]
pub struct TrajectorySpec {
    pub mach: f64,
    pub model: ModelOptions,
    pub motion: Motion,
    pub start: TrajectoryStart,
    /// τ_v at the start (None: no vortex shed yet [D8]).
    pub tau_v0: Option<f64>,
    pub span: f64,
    pub settings: Settings,
}

impl TrajectorySpec {
    /// Free motion from (α0, ξ0) with aero states at rest, default model.
    pub fn free(mach: f64, alpha0: f64, xi0: f64, span: f64, settings: Settings) -> TrajectorySpec {
        TrajectorySpec {
            mach,
            model: ModelOptions::default(),
            motion: Motion::Free,
            start: TrajectoryStart::Condition(InitialCondition::new(alpha0, xi0)),
            tau_v0: None,
            span,
            settings,
        }
    }

    /// The system and its initial state at s = 0.
    pub fn build(&self) -> Result<(Aeroelastic, [f64; 16]), RunError> {
        let p = Params::at_mach(self.mach, &self.model)?;
        let y0 = match &self.start {
            TrajectoryStart::Condition(ic) => ic.state(&p, &self.motion, 0.0)?,
            TrajectoryStart::State(y) => {
                if let Some(i) = y.iter().position(|v| !v.is_finite()) {
                    return Err(ModelError::NonFiniteState { index: i + 1, value: y[i] }.into());
                }
                *y
            }
        };
        if let Some(t) = self.tau_v0
            && !(t >= 0.0)
        {
            return Err(ModelError::OutOfDomain { name: "tau_v0", value: t, requirement: ">= 0" }.into());
        }
        let sys = Aeroelastic::new(p, self.motion, self.settings.switching, 0.0, &y0, self.tau_v0)
            .with_kinks(self.settings.locate_kinks);
        Ok((sys, y0))
    }
}

/// A trajectory under way: the system in its current mode and the stepper at its end. A
/// run that is still undecided goes on from here, with the step and the PI history it
/// has.
pub struct Trajectory {
    pub sys: Aeroelastic,
    pub stepper: Stepper<16>,
}

impl Trajectory {
    /// The trajectory of `spec` at s = 0, not yet integrated.
    pub fn start(spec: &TrajectorySpec) -> Result<Trajectory, RunError> {
        let (sys, y0) = spec.build()?;
        let stepper = Stepper::new(&sys, 0.0, &y0, spec.settings.options())?;
        Ok(Trajectory { sys, stepper })
    }

    /// Integrates on to `s_end`, reporting to `obs`.
    pub fn advance<O: Observer<Aeroelastic, 16>>(&mut self, s_end: f64, obs: &mut O) -> Result<Outcome<16>, RunError> {
        Ok(self.stepper.advance(&mut self.sys, s_end, obs)?)
    }
}

/// Integrates `spec` over [0, span], reporting to `obs`; returns the end and the system
/// (in its final mode).
pub fn trajectory<O: Observer<Aeroelastic, 16>>(
    spec: &TrajectorySpec,
    obs: &mut O,
) -> Result<(Outcome<16>, Aeroelastic), RunError> {
    let mut t = Trajectory::start(spec)?;
    let out = t.advance(spec.span, obs)?;
    Ok((out, t.sys))
}
