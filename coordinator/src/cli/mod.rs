//! Defines lbsweep's command line: one subcommand per job, each in its own module, and
//! the single exit path (0 success, 2 bad input, 1 internal failure).

mod args;
mod bench;
mod bench_distributed;
mod bench_orbits;
mod bench_steps;
mod inspect;
mod orbit;
mod plot;
mod run;
mod serve;
mod simulate;
mod stability;
mod status;
mod sweep;

use std::process::ExitCode;

use clap::{Parser, Subcommand};

/// lbsweep — nonlinear dynamics of an aerofoil in dynamic stall.
///
/// A pitch–plunge typical section loaded by the Leishman–Beddoes dynamic-stall model
/// (Galvanetto, Peiró & Chantharasenawong 2008), integrated by an adaptive
/// Dormand–Prince 5(4) with event location at the model's switching surfaces.
/// Time is nondimensional, s = V t / b (semichords travelled); angles are radians.
#[derive(Debug, Parser)]
#[command(
    name = "lbsweep",
    version,
    propagate_version = true,
    max_term_width = 100,
    after_help = "Start with `lbsweep run sweeps/quick.toml`, then `lbsweep inspect out/quick`; one trajectory: \
                  `lbsweep simulate --mach 0.325 --alpha0 0.3 --xi0 0.1 --span 2000`. Exit codes: 0 success, \
                  2 bad input, 1 internal failure."
)]
pub struct Cli {
    #[command(subcommand)]
    pub command: Command,
}

// Parsed once per process: the size of the largest arguments does not matter.
#[allow(clippy::large_enum_variant)]
#[derive(Debug, Subcommand)]
pub enum Command {
    /// Run a sweep file in local mode: bifurcation diagrams, basins, lists of runs.
    Run(run::RunArgs),
    /// Serve a sweep file to `lbsweep-worker`s over Zenoh (the coordinator of a distributed sweep).
    Serve(serve::ServeArgs),
    /// Print the progress of a running coordinator (JSON).
    Status(status::StatusArgs),
    /// Redraw the figures of a sweep output folder from its tables.
    Plot(plot::PlotArgs),
    /// List the tables of an output folder: schemas, row counts, provenance.
    Inspect(inspect::InspectArgs),
    /// Integrate one trajectory; write trajectory.parquet, events.parquet and figures.
    Simulate(simulate::SimulateArgs),
    /// One periodic orbit by shooting: period, Floquet multipliers, stability, margins.
    Orbit(orbit::OrbitArgs),
    /// Linear stability of the fixed point at one Mach number (eigenvalues, margin).
    Stability(stability::StabilityArgs),
    /// Recompute the default κ: the value that puts the Hopf point at M = 0.3107 ([D3], docs/model.md).
    Calibrate(stability::CalibrateArgs),
    /// Measure RHS throughput and the cost/accuracy of events vs no events.
    Bench(bench::BenchArgs),
}

/// Every command fails with the one error type of the crate: input (exit 2) or internal (exit 1).
pub use crate::error::Error;

/// Runs lbsweep with the process arguments.
pub fn main() -> ExitCode {
    let cli: Cli = match lbsweep::cli::parse_args() {
        Ok(c) => c,
        Err(code) => return code,
    };
    match run(cli) {
        Ok(()) => ExitCode::SUCCESS,
        Err(Error::Input(m)) => {
            eprintln!("error: {m}");
            ExitCode::from(2)
        }
        Err(Error::Internal(m)) => {
            eprintln!("internal error: {m}");
            ExitCode::from(1)
        }
    }
}

/// Writes a line to stdout; a closed pipe (`lbsweep inspect out | head`) ends the process
/// quietly with success, as ripgrep does, instead of panicking in `println!`.
pub fn emit(args: std::fmt::Arguments) {
    use std::io::Write;
    let mut out = std::io::stdout().lock();
    if let Err(e) = writeln!(out, "{args}")
        && e.kind() == std::io::ErrorKind::BrokenPipe
    {
        std::process::exit(0);
    }
}

/// `println!` through [`emit`].
#[macro_export]
macro_rules! outln {
    ($($t:tt)*) => { $crate::cli::emit(format_args!($($t)*)) };
}

/// Dispatches a parsed command line.
pub fn run(cli: Cli) -> Result<(), Error> {
    match cli.command {
        Command::Run(a) => run::run(a),
        Command::Serve(a) => serve::run(a),
        Command::Status(a) => status::run(a),
        Command::Plot(a) => plot::run(a),
        Command::Inspect(a) => inspect::run(a),
        Command::Simulate(a) => simulate::run(a),
        Command::Orbit(a) => orbit::run(a),
        Command::Stability(a) => stability::run_stability(a),
        Command::Calibrate(a) => stability::run_calibrate(a),
        Command::Bench(a) => bench::run(a),
    }
}
