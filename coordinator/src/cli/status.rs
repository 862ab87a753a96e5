//! `lbsweep status --connect ENDPOINT`: asks a running coordinator for its progress (the
//! JSON of the `lbsweep/<sweep>/status` key: runs done and total, rate, ETA, live workers)
//! and prints it. Any Zenoh client can do the same (README: a Python example).

use std::path::PathBuf;
use std::time::Duration;

use clap::Args;
use zenoh::Wait;
use zenoh::query::{ConsolidationMode, QueryTarget};

use super::CliError;

#[derive(Debug, Args)]
pub struct StatusArgs {
    /// The coordinator's endpoint, e.g. tcp/127.0.0.1:7447.
    #[arg(long, value_name = "ENDPOINT")]
    pub connect: Vec<String>,
    /// A Zenoh JSON5 config (TLS, user/password), as given to the workers.
    #[arg(long, value_name = "FILE")]
    pub zenoh_config: Option<PathBuf>,
    /// Only this sweep (default: every sweep served there).
    #[arg(long, value_name = "NAME")]
    pub sweep: Option<String>,
}

pub fn run(a: StatusArgs) -> Result<(), CliError> {
    lbsweep::net::init_logging();
    if a.connect.is_empty() && a.zenoh_config.is_none() {
        return Err(CliError::Input("give the coordinator's endpoint: --connect tcp/HOST:PORT".into()));
    }
    let c = lbsweep::net::client_config(&a.connect, a.zenoh_config.as_deref(), Duration::from_secs(3), Duration::from_secs(10))
        .map_err(CliError::input)?;
    // As the worker: refused credentials are the user's input (2), no coordinator is not (1).
    let s = lbsweep::net::open(c).map_err(|e| match lbsweep::net::probe_refused(&a.connect) {
        Some(ep) => CliError::Input(format!(
            "cannot reach {}: {e}; {ep} answers but refused the session: authentication (user/password) or TLS settings likely failed",
            a.connect.join(", ")
        )),
        None => CliError::Internal(format!("cannot reach {}: {e}; is the coordinator running?", a.connect.join(", "))),
    })?;
    let key = lbsweep::protocol::Keys::for_sweep(a.sweep.as_deref().unwrap_or("*")).status;
    let replies = s
        .get(&key)
        .target(QueryTarget::All)
        .consolidation(ConsolidationMode::None)
        .timeout(Duration::from_secs(5))
        .wait()
        .map_err(|e| CliError::Internal(format!("query {key}: {e}")))?;
    let mut n = 0;
    while let Ok(r) = replies.recv() {
        if let Ok(sample) = r.result() {
            crate::outln!("{}", String::from_utf8_lossy(&sample.payload().to_bytes()));
            n += 1;
        }
    }
    let _ = s.close().wait();
    if n == 0 {
        return Err(CliError::Internal(format!("no coordinator answered {key} at {}", a.connect.join(", "))));
    }
    Ok(())
}
