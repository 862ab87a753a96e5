//! `lbsweep status --connect ENDPOINT`: asks a running coordinator for its progress (the
//! JSON of the `lbsweep/<sweep>/status` key: runs done and total, rate, ETA, live workers)
//! and prints it. Any Zenoh client can do the same (docs/guide.md: a Python example).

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
    let answers = ask(&s, &key);
    // Nobody serves the sweep asked for: if the coordinator serves others, the name is the
    // user's mistake (exit 2, as the worker's for the same --sweep), not a missing coordinator.
    let served = match (&a.sweep, answers.is_empty()) {
        (Some(_), true) => ask(&s, &lbsweep::protocol::Keys::for_sweep("*").status),
        _ => Vec::new(),
    };
    let _ = s.close().wait();
    for text in &answers {
        crate::outln!("{text}");
    }
    if let (Some(want), false) = (&a.sweep, served.is_empty()) {
        let names: Vec<String> = served.iter().map(|t| format!("{:?}", sweep_name(t))).collect();
        return Err(Error::Input(format!(
            "the coordinator at {} serves sweep {}, not {want:?} (--sweep); leave --sweep out to see every sweep served there",
            a.net.connect.join(", "),
            names.join(", ")
        )));
    }
    if answers.is_empty() {
        return Err(Error::Internal(format!("no coordinator answered {key} at {}", a.net.connect.join(", "))));
    }
    Ok(())
}

/// The status replies to `key` from every coordinator that answers within 5 s.
fn ask(s: &zenoh::Session, key: &str) -> Vec<String> {
    let Ok(replies) =
        s.get(key).target(QueryTarget::All).consolidation(ConsolidationMode::None).timeout(Duration::from_secs(5)).wait()
    else {
        return Vec::new();
    };
    let mut out = Vec::new();
    while let Ok(r) = replies.recv() {
        if let Ok(sample) = r.result() {
            out.push(String::from_utf8_lossy(&sample.payload().to_bytes()).into_owned());
        }
    }
    out
}

/// The sweep a status reply is of (its JSON's `sweep`), or the reply itself if it has none.
fn sweep_name(status: &str) -> String {
    serde_json::from_str::<serde_json::Value>(status)
        .ok()
        .and_then(|v| v.get("sweep").and_then(|n| n.as_str()).map(String::from))
        .unwrap_or_else(|| status.to_string())
}
