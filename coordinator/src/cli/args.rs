//! Argument groups shared by several subcommands: the model ([`ModelArgs`]) and the
//! integrator ([`IntegratorArgs`]). Each turns into the library's types once, here.

use clap::{Args, ValueEnum};
use lbsweep::model::{Airspeed, ChordForce, KAPPA_DEFAULT, ModelOptions, Switching};
use lbsweep::ode::Tolerances;
use lbsweep::run::Settings;

use super::Error;

/// Model options (decisions of docs/model.md in brackets).
#[derive(Debug, Clone, Args)]
pub struct ModelArgs {
    /// κ = U*/M, the airspeed coupling [D3]. Default: the calibrated value (see `lbsweep calibrate`).
    #[arg(long, value_name = "K", allow_negative_numbers = true)]
    pub kappa: Option<f64>,
    /// Speed of sound a in m/s; with --semichord and --omega-alpha sets κ = a/(b ω_α) [D3].
    #[arg(long, value_name = "M_PER_S", requires_all = ["semichord", "omega_alpha"], allow_negative_numbers = true)]
    pub sound_speed: Option<f64>,
    /// Semichord b in metres (see --sound-speed).
    #[arg(long, value_name = "M", requires_all = ["sound_speed", "omega_alpha"], allow_negative_numbers = true)]
    pub semichord: Option<f64>,
    /// Uncoupled pitch frequency ω_α in rad/s (see --sound-speed).
    #[arg(long, value_name = "RAD_PER_S", requires_all = ["sound_speed", "semichord"], allow_negative_numbers = true)]
    pub omega_alpha: Option<f64>,
    /// Moment coefficient at zero incidence C_M0.
    #[arg(long, value_name = "C", default_value_t = -0.004, allow_negative_numbers = true)]
    pub cm0: f64,
    /// Drop the circulatory pitch-rate moment C_M^q (the literal eq. 8) [D4].
    #[arg(long)]
    pub no_pitch_rate_moment: bool,
    /// Sign of the chord force in eqs. 5–6 [D10].
    #[arg(long, value_enum, default_value_t = ChordArg::Printed)]
    pub chord_force: ChordArg,
    /// Mass ratio μ.
    #[arg(long, default_value_t = 100.0, allow_negative_numbers = true)]
    pub mu: f64,
    /// Mass-centre offset x_α (semichords, aft positive).
    #[arg(long, default_value_t = 0.25, allow_negative_numbers = true)]
    pub x_alpha: f64,
    /// Elastic-axis position a_h (semichords from mid-chord, aft positive).
    #[arg(long, default_value_t = -0.5, allow_negative_numbers = true)]
    pub a_h: f64,
    /// Radius of gyration r_α (semichords).
    #[arg(long, default_value_t = 0.5, allow_negative_numbers = true)]
    pub r_alpha: f64,
    /// Frequency ratio ω̄ = ω_ξ/ω_α.
    #[arg(long, default_value_t = 0.8, allow_negative_numbers = true)]
    pub omega_bar: f64,
    /// Pitch damping ratio ζ_α.
    #[arg(long, default_value_t = 0.0, allow_negative_numbers = true)]
    pub zeta_alpha: f64,
    /// Plunge damping ratio ζ_ξ.
    #[arg(long, default_value_t = 0.0, allow_negative_numbers = true)]
    pub zeta_xi: f64,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum ChordArg {
    /// As printed: C_L = C_N cos α − C_C sin α (default).
    Printed,
    /// Suction forward: C_L = C_N cos α + C_C sin α.
    Forward,
}

impl ModelArgs {
    pub fn options(&self) -> Result<ModelOptions, Error> {
        let airspeed = match (self.kappa, self.sound_speed, self.semichord, self.omega_alpha) {
            (Some(_), Some(_), _, _) => {
                return Err(Error::input(lbsweep::ModelError::KappaTwice));
            }
            (Some(k), None, _, _) => Airspeed::Kappa(k),
            (None, Some(a), Some(b), Some(w)) => Airspeed::Dimensional { sound_speed: a, semichord: b, omega_alpha: w },
            _ => Airspeed::Kappa(KAPPA_DEFAULT),
        };
        let mut o =
            ModelOptions { airspeed, c_m0: self.cm0, pitch_rate_moment: !self.no_pitch_rate_moment, ..ModelOptions::default() };
        o.chord_force = match self.chord_force {
            ChordArg::Printed => ChordForce::Printed,
            ChordArg::Forward => ChordForce::Forward,
        };
        let s = &mut o.structure;
        s.mu = self.mu;
        s.x_alpha = self.x_alpha;
        s.a_h = self.a_h;
        s.r_alpha = self.r_alpha;
        s.omega_bar = self.omega_bar;
        s.zeta_alpha = self.zeta_alpha;
        s.zeta_xi = self.zeta_xi;
        Ok(o)
    }
}

/// What `run` and `serve` share: the sweep file, where its output goes, and how.
#[derive(Debug, Clone, Args)]
pub struct SweepTarget {
    /// The sweep file (TOML).
    pub sweep: std::path::PathBuf,
    /// Output folder (default: out/NAME, NAME from the file's `name` or its stem).
    #[arg(long)]
    pub out: Option<std::path::PathBuf>,
    /// Replace the results of a different sweep found in the output folder (only files
    /// lbsweep wrote there are removed; the manifest in OUT/journal lists them).
    #[arg(long)]
    pub force: bool,
    /// Skip the figures.
    #[arg(long)]
    pub no_plots: bool,
}

/// Integrator options.
#[derive(Debug, Clone, Args)]
pub struct IntegratorArgs {
    /// Plain integration: the mode is read from the state at every RHS call and the step
    /// controller alone copes with the switches (the paper's ode45 without events).
    #[arg(long)]
    pub no_events: bool,
    /// Relative tolerance.
    #[arg(long, default_value_t = 1e-8, allow_negative_numbers = true)]
    pub rtol: f64,
    /// Absolute tolerance (every component). Default: equal to --rtol.
    #[arg(long, allow_negative_numbers = true)]
    pub atol: Option<f64>,
    /// Largest step in s.
    #[arg(long, value_name = "DS", allow_negative_numbers = true)]
    pub max_step: Option<f64>,
    /// Also locate the kinks x10 = x12, |α_f| = α1, α_f = 0 (events mode).
    #[arg(long)]
    pub kinks: bool,
    /// Guard samples per step for the event monitor (catches root pairs inside a step).
    #[arg(long, default_value_t = 3, value_name = "N", allow_negative_numbers = true)]
    pub event_samples: usize,
}

impl IntegratorArgs {
    pub fn settings(&self) -> Settings {
        Settings {
            switching: if self.no_events { Switching::FromState } else { Switching::Events },
            tol: Tolerances::new(self.rtol, self.atol.unwrap_or(self.rtol)),
            h_max: self.max_step.unwrap_or(f64::INFINITY),
            locate_kinks: self.kinks,
            event_samples: self.event_samples,
        }
    }
}
