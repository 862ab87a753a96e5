//! `lbsweep simulate`: one trajectory from an initial condition; writes
//! `trajectory.parquet`, `events.parquet` and the figures `alpha.{png,svg}` (α(s) in
//! degrees) and `phase_x9_x10.{png,svg}` (the paper's Fig. 3 layout).

use std::path::PathBuf;
use std::time::Instant;

use clap::{Args, ValueEnum};
use lbsweep::model::{AeroStart, Harmonic, InitialCondition, Motion, Params, Switching};
use lbsweep::run::{RunError, TrajectorySpec, TrajectoryStart, trajectory};

use super::Error;
use super::args::{IntegratorArgs, ModelArgs};
use crate::figures::plot::{Figure, PALETTE, Series};
use crate::output::trajectory::Recorder;
use crate::progress::Progress;

#[derive(Debug, Args)]
#[command(after_help = "Example: lbsweep simulate --mach 0.325 --alpha0 0.3 --xi0 0.1 --span 2000 --out out/sim")]
pub struct SimulateArgs {
    /// Mach number (0.30 to 0.80, Table 1; linear interpolation between columns) [D2].
    #[arg(long, allow_negative_numbers = true)]
    pub mach: f64,
    /// Initial pitch α0 in radians (nose up).
    #[arg(long, allow_negative_numbers = true)]
    pub alpha0: f64,
    /// Initial plunge ξ0 = h/b (positive down).
    #[arg(long, allow_negative_numbers = true)]
    pub xi0: f64,
    /// Initial pitch rate α'0 (rad per unit s).
    #[arg(long, default_value_t = 0.0, allow_negative_numbers = true)]
    pub alpha_dot0: f64,
    /// Initial plunge rate ξ'0 (per unit s).
    #[arg(long, default_value_t = 0.0, allow_negative_numbers = true)]
    pub xi_dot0: f64,
    /// How the aerodynamic states start [D9]: at rest, or at their quasi-steady values.
    #[arg(long, value_enum, default_value_t = AeroArg::Rest)]
    pub aero: AeroArg,
    /// Initial vortex clock τ_v (default: no vortex shed yet, τ_v = +∞) [D8].
    #[arg(long, value_name = "S", allow_negative_numbers = true)]
    pub tau_v0: Option<f64>,
    /// Span in nondimensional time s = V t / b (semichords travelled).
    #[arg(long, value_name = "S", required_unless_present = "span_seconds", allow_negative_numbers = true)]
    pub span: Option<f64>,
    /// Span in seconds instead; needs --sound-speed and --semichord (s = M a t / b).
    #[arg(long, value_name = "T", conflicts_with = "span", requires_all = ["sound_speed", "semichord"], allow_negative_numbers = true)]
    pub span_seconds: Option<f64>,
    /// Prescribed pitch MEAN,AMPLITUDE,K: α = mean + amplitude·sin(k s) (radians; k the
    /// reduced frequency per unit s). Bypasses the structure equations.
    #[arg(long, value_name = "MEAN,AMP,K", value_parser = parse_harmonic, allow_negative_numbers = true)]
    pub forced_pitch: Option<Harmonic>,
    /// Prescribed plunge MEAN,AMPLITUDE,K for ξ (with --forced-pitch, or α held at α0).
    #[arg(long, value_name = "MEAN,AMP,K", value_parser = parse_harmonic, allow_negative_numbers = true)]
    pub forced_plunge: Option<Harmonic>,
    /// Also record uniform samples of the dense output every DS in s.
    #[arg(long, value_name = "DS", allow_negative_numbers = true)]
    pub sample_every: Option<f64>,
    /// Output folder (created if missing; existing files of the same names are replaced).
    #[arg(long, default_value = "out/simulate")]
    pub out: PathBuf,
    /// Skip the figures.
    #[arg(long)]
    pub no_plots: bool,
    #[command(flatten)]
    pub model: ModelArgs,
    #[command(flatten)]
    pub integrator: IntegratorArgs,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum AeroArg {
    Rest,
    Steady,
}

fn parse_harmonic(s: &str) -> Result<Harmonic, String> {
    let v: Vec<f64> =
        s.split(',').map(|p| p.trim().parse::<f64>().map_err(|e| format!("{p:?}: {e}"))).collect::<Result<_, _>>()?;
    match v[..] {
        [mean, amplitude, k] if v.iter().all(|x| x.is_finite()) => Ok(Harmonic { mean, amplitude, k, phase: 0.0 }),
        _ => Err("expected three finite numbers MEAN,AMPLITUDE,K".into()),
    }
}

impl SimulateArgs {
    fn span(&self) -> Result<f64, Error> {
        let span = match (self.span, self.span_seconds) {
            (Some(s), _) => s,
            (None, Some(t)) => {
                let (a, b) = (self.model.sound_speed.unwrap_or(f64::NAN), self.model.semichord.unwrap_or(f64::NAN));
                // Named here: a bad divisor would otherwise surface as an infinite span.
                for (flag, v) in [("--sound-speed", a), ("--semichord", b), ("--span-seconds", t)] {
                    if !(v.is_finite() && v > 0.0) {
                        return Err(Error::Input(format!("{flag} must be finite and > 0 (got {v})")));
                    }
                }
                self.mach * a * t / b
            }
            (None, None) => unreachable!("clap requires one of --span, --span-seconds"),
        };
        if !(span.is_finite() && span > 0.0) {
            return Err(Error::Input(format!("the span must be finite and > 0 (got {span})")));
        }
        Ok(span)
    }

    fn spec(&self) -> Result<TrajectorySpec, Error> {
        let motion = match (self.forced_pitch, self.forced_plunge) {
            (None, None) => Motion::Free,
            (a, x) => Motion::Prescribed {
                alpha: a.unwrap_or(Harmonic::constant(self.alpha0)),
                xi: x.unwrap_or(Harmonic::constant(self.xi0)),
            },
        };
        if let Some(ds) = self.sample_every
            && !(ds.is_finite() && ds > 0.0)
        {
            return Err(Error::Input(format!("--sample-every must be finite and > 0 (got {ds})")));
        }
        let settings = self.integrator.settings();
        let span = self.span()?;
        if let Some(why) = lbsweep::sweep::limits::simulate_problem(span, settings.tol.rtol, settings.h_max, self.sample_every) {
            return Err(Error::Input(why));
        }
        Ok(TrajectorySpec {
            mach: self.mach,
            model: self.model.options()?,
            motion,
            start: TrajectoryStart::Condition(InitialCondition {
                alpha: self.alpha0,
                alpha_dot: self.alpha_dot0,
                xi: self.xi0,
                xi_dot: self.xi_dot0,
                aero: match self.aero {
                    AeroArg::Rest => AeroStart::Rest,
                    AeroArg::Steady => AeroStart::Steady,
                },
            }),
            tau_v0: self.tau_v0,
            span,
            settings,
        })
    }
}

/// Maps a run failure to exit code 2: bad parameters are the user's, and an integration
/// failure (e.g. a diverging solution) is a property of the requested run, reported with its
/// cause. (I/O failures are mapped where they happen, as internal.)
pub fn run_error(e: RunError) -> Error {
    Error::input(e)
}

pub fn run(a: SimulateArgs) -> Result<(), Error> {
    // Every input is checked before the output folder is created: bad input writes nothing.
    let spec = a.spec()?;
    spec.settings.options().validate().map_err(Error::input)?;
    let (sys0, y0) = spec.build().map_err(run_error)?;
    if a.out.exists() && !a.out.is_dir() {
        return Err(Error::Input(format!("--out {} is a file; the output must be a folder", a.out.display())));
    }
    std::fs::create_dir_all(&a.out).map_err(|e| Error::Input(format!("cannot create {}: {e}", a.out.display())))?;

    let progress = Progress::span(spec.span, "simulate");
    let mut rec = Recorder::new(a.sample_every, Some(progress));
    rec.start(&sys0, 0.0, &y0);
    let t0 = Instant::now();
    let result = trajectory(&spec, &mut rec);
    let wall = t0.elapsed().as_secs_f64();
    rec.finish_progress();
    // Write what was computed even if the integration failed part-way.
    let params = &sys0.params;
    write_tables(&a, &rec, params, &spec)?;
    // One line on stderr: the cause, and where the partial trajectory is.
    let (out, sys) = result.map_err(|e| {
        Error::Input(format!("{} (the {} rows recorded before the failure are in {})", run_error(e), rec.rows(), a.out.display()))
    })?;
    if !a.no_plots {
        draw(&a, &rec, params)?;
    }
    let st = out.stats;
    crate::outln!(
        "M = {}  kappa = {}  formulation = {}",
        spec.mach,
        params.kappa(),
        match spec.settings.switching {
            Switching::Events => "events",
            Switching::FromState => "no events",
        }
    );
    crate::outln!(
        "s = {}  accepted {}  rejected {}  rhs_evals {}  events {}  wall {:.3} s",
        out.s,
        st.accepted,
        st.rejected,
        st.rhs_evals,
        st.events,
        wall
    );
    crate::outln!("final alpha = {:.6} deg  mode = {}", out.y[12].to_degrees(), sys.mode_at(out.s, &out.y).label());
    crate::outln!("wrote {}/trajectory.parquet ({} rows), events.parquet ({} rows)", a.out.display(), rec.rows(), rec.events());
    Ok(())
}

fn write_tables(a: &SimulateArgs, rec: &Recorder, p: &Params, spec: &TrajectorySpec) -> Result<(), Error> {
    let cmd: Vec<String> = std::env::args().collect();
    let meta = |t: crate::output::table::Table| {
        t.meta("lbsweep_version", env!("CARGO_PKG_VERSION"))
            .meta("model_fingerprint", p.parameters_fingerprint())
            .meta("command", cmd.join(" "))
            .meta("spec", format!("{spec:?}"))
    };
    meta(rec.trajectory_table()).write(&a.out.join("trajectory.parquet")).map_err(Error::internal)?;
    meta(rec.events_table()).write(&a.out.join("events.parquet")).map_err(Error::internal)?;
    Ok(())
}

fn draw(a: &SimulateArgs, rec: &Recorder, p: &Params) -> Result<(), Error> {
    let cn1 = p.table.c_n1;
    let title = format!("M = {}", p.mach);
    Figure {
        title: format!("pitch angle, {title}"),
        x_label: "s (semichords)".into(),
        y_label: "alpha (deg)".into(),
        series: vec![Series {
            label: "alpha".into(),
            points: rec.alpha_history(),
            color: PALETTE[0],
            scatter: false,
            dashed: false,
        }],
        ..Figure::default()
    }
    .save(&a.out.join("alpha"))
    .map_err(Error::internal)?;
    Figure {
        title: format!("x9-x10 phase plane, {title}"),
        x_label: "x9 = C'_N".into(),
        y_label: "x10 = f'".into(),
        series: vec![Series {
            label: "trajectory".into(),
            points: rec.series(8, 9),
            color: PALETTE[0],
            scatter: false,
            dashed: false,
        }],
        vlines: vec![(-cn1, "x9 = -C_N1".into()), (cn1, "x9 = +C_N1".into())],
        hlines: vec![(0.7, "x10 = 0.7".into())],
        raster: None,
        bands: Vec::new(),
    }
    .save(&a.out.join("phase_x9_x10"))
    .map_err(Error::internal)?;
    Ok(())
}
