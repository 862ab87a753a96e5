//! `lbsweep-worker --connect ENDPOINT`: leases tasks of a sweep from an `lbsweep serve`
//! coordinator over Zenoh, computes them on a rayon pool with the same `lbsweep` code as
//! local mode (results are bit-identical), returns each result and leases again. It exits
//! 0 when the coordinator says the sweep is done (or, having worked for it, finds it ended
//! and not restarted within `--restart-secs`), 2 when it is refused (credentials, other
//! code, another protocol, another sweep), 1 when the coordinator stays unreachable for
//! `--wait-secs`.
//! No arrow, parquet or plotting code is linked.

mod connect;
mod work;

use std::process::ExitCode;
use std::time::Duration;

use clap::Parser;

/// lbsweep-worker — computes tasks of an lbsweep sweep served by `lbsweep serve`.
#[derive(Debug, Parser)]
#[command(
    name = "lbsweep-worker",
    version,
    max_term_width = 100,
    after_help = "Example: lbsweep-worker --connect tcp/10.0.0.5:7447 --threads 8. Start it before or after the \
                  coordinator: it retries with back-off. A worker that loses its coordinator waits --wait-secs for \
                  a host that does not answer (a network cut), but only --restart-secs once nothing listens \
                  there any more (the coordinator ended: its sweep is done, or it was stopped). With TLS or user/password authentication pass the same \
                  kind of Zenoh config as the coordinator (docs/guide.md: \"Running on several machines\"). Exit codes: 0 \
                  the sweep is done, 2 refused (credentials, other code), 1 unreachable or internal failure."
)]
pub struct Args {
    #[command(flatten)]
    pub net: lbsweep::cli::Connect,
    /// Threads computing tasks (default: all cores).
    #[arg(long, value_name = "N")]
    pub threads: Option<usize>,
    /// Only work for the sweep of this name (default: whichever sweep is served there).
    #[arg(long, value_name = "NAME")]
    pub sweep: Option<String>,
    /// Give up after the coordinator has been unreachable this long.
    #[arg(long, value_name = "S", default_value_t = 600.0)]
    pub wait_secs: f64,
    /// After the coordinator it worked for has ended (nothing listens at its endpoint any
    /// more), wait this long for a restart before concluding the sweep is over (exit 0).
    #[arg(long, value_name = "S", default_value_t = 10.0)]
    pub restart_secs: f64,
    /// The transport lease this worker announces: if it freezes for longer, the
    /// coordinator drops it and hands its tasks to others.
    #[arg(long, value_name = "S", default_value_t = 5.0)]
    pub transport_lease_secs: f64,
    /// Print the build fingerprint of this build (a hash of the library's code that computes results) and exit.
    #[arg(long, hide = true)]
    pub build_fingerprint: bool,
    /// Test hook: move every exp by one ulp, as a host with another maths library would.
    #[arg(long, hide = true)]
    pub perturb_exp: bool,
    /// Test hook: speak another protocol version.
    #[arg(long, hide = true, value_name = "V")]
    pub fake_protocol_version: Option<u16>,
    /// Test hook: claim another build fingerprint (hex).
    #[arg(long, hide = true, value_name = "HEX")]
    pub fake_build_fingerprint: Option<String>,
}

/// How a worker's run ends.
#[derive(Debug)]
pub enum End {
    /// The sweep is complete.
    Done,
    /// The coordinator refused this worker (the reason).
    Refused(String),
    /// The coordinator could not be reached (the reason).
    Unreachable(String),
    /// The coordinator it worked for has ended and did not come back (what it computed).
    Gone(String),
    /// The worker's own arguments are wrong.
    BadInput(String),
}

fn main() -> ExitCode {
    let args: Args = match lbsweep::cli::parse_args() {
        Ok(a) => a,
        Err(code) => return code,
    };
    if args.build_fingerprint {
        println!("{:016x}", lbsweep::protocol::build_fingerprint());
        return ExitCode::SUCCESS;
    }
    lbsweep::net::init_logging();
    match work::run(&args) {
        End::Done => ExitCode::SUCCESS,
        End::Gone(m) => {
            println!("{m}");
            ExitCode::SUCCESS
        }
        End::Refused(m) | End::BadInput(m) => {
            eprintln!("error: {m}");
            ExitCode::from(2)
        }
        End::Unreachable(m) => {
            eprintln!("error: {m}");
            ExitCode::from(1)
        }
    }
}

/// Seconds as a duration, for arguments already checked to be positive and finite.
pub fn secs(s: f64) -> Duration {
    Duration::from_secs_f64(s)
}
