//! `lbsweep status --connect ENDPOINT`: asks a running coordinator for its progress (the
//! JSON of the `lbsweep/<sweep>/status` key: runs done and total, rate, ETA, live workers)
//! and prints it. Any Zenoh client can do the same (README: a Python example).

use std::time::Duration;

use clap::Args;
use zenoh::Wait;
use zenoh::query::{ConsolidationMode, QueryTarget};

use super::Error;

#[derive(Debug, Args)]
pub struct StatusArgs {
    #[command(flatten)]
    pub net: lbsweep::cli::Connect,
    /// Only this sweep (default: every sweep served there).
    #[arg(long, value_name = "NAME")]
    pub sweep: Option<String>,
}

pub fn run(a: StatusArgs) -> Result<(), Error> {
    lbsweep::net::init_logging();
    a.net.check().map_err(Error::Input)?;
    let c = lbsweep::net::client_config(
        &a.net.connect,
        a.net.zenoh_config.as_deref(),
        Duration::from_secs(3),
        Duration::from_secs(10),
    )
    .map_err(Error::input)?;
    // As the worker: refused credentials are the user's input (2), no coordinator is not (1).
    let s = lbsweep::net::open(c).map_err(|e| match lbsweep::net::probe_refused(&a.net.connect) {
        Some(ep) => Error::Input(format!(
            "cannot reach {}: {e}; {ep} answers but refused the session: authentication (user/password) or TLS settings likely failed",
            a.net.connect.join(", ")
        )),
        None => Error::Internal(format!("cannot reach {}: {e}; is the coordinator running?", a.net.connect.join(", "))),
    })?;
    let key = lbsweep::protocol::Keys::for_sweep(a.sweep.as_deref().unwrap_or("*")).status;
    let replies = s
        .get(&key)
        .target(QueryTarget::All)
        .consolidation(ConsolidationMode::None)
        .timeout(Duration::from_secs(5))
        .wait()
        .map_err(|e| Error::Internal(format!("query {key}: {e}")))?;
    let mut n = 0;
    while let Ok(r) = replies.recv() {
        if let Ok(sample) = r.result() {
            crate::outln!("{}", String::from_utf8_lossy(&sample.payload().to_bytes()));
            n += 1;
        }
    }
    let _ = s.close().wait();
    if n == 0 {
        return Err(Error::Internal(format!("no coordinator answered {key} at {}", a.net.connect.join(", "))));
    }
    Ok(())
}
