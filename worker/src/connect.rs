//! Connecting to the coordinator with back-off: a worker started before its coordinator
//! waits for it; one the coordinator refuses at the transport (wrong user/password, TLS
//! settings) is told so — zenoh itself says only "Unable to connect".

use std::time::{Duration, Instant};

use lbsweep::net;
use zenoh::Session;

use crate::{Args, End, secs};

/// Opens a client session, retrying with back-off up to `--wait-secs`. `served`: this
/// worker has worked for a coordinator there; once nothing listens any more for
/// `--restart-secs`, that coordinator has ended ([`End::Gone`], with `done` saying what
/// the worker computed).
pub fn open(a: &Args, served: bool, done: &dyn Fn() -> String) -> Result<Session, End> {
    let started = Instant::now();
    let mut ended_since: Option<Instant> = None;
    let mut delay = Duration::from_millis(200);
    let mut refused = 0;
    let mut said = false;
    loop {
        let c = net::client_config(
            &a.net.connect,
            a.net.zenoh_config.as_deref(),
            Duration::from_secs(2),
            secs(a.transport_lease_secs),
        )
        .map_err(|e| End::BadInput(e.to_string()))?;
        let err = match net::open(c) {
            Ok(s) => return Ok(s),
            Err(e) => e,
        };
        // A listener that takes TCP connections but not our session: credentials or TLS.
        if let Some(ep) = net::probe_refused(&a.net.connect) {
            refused += 1;
            // A few consecutive refusals: a coordinator that is merely busy accepts soon.
            if refused >= 4 {
                return Err(End::Refused(format!(
                    "the coordinator at {ep} refused the session: authentication (user/password) or TLS settings likely \
                     failed; check --zenoh-config ({err})"
                )));
            }
        } else {
            refused = 0;
            if served && net::nothing_listens(&a.net.connect) {
                let since = *ended_since.get_or_insert_with(Instant::now);
                if since.elapsed() >= secs(a.restart_secs) {
                    return Err(End::Gone(format!(
                        "the coordinator at {} has ended and nothing has listened there for {:.0} s: its sweep is done or it \
                         was stopped; {}",
                        a.net.connect.join(", "),
                        a.restart_secs,
                        done()
                    )));
                }
            } else {
                ended_since = None;
            }
        }
        if started.elapsed() >= secs(a.wait_secs) {
            return Err(End::Unreachable(format!(
                "no coordinator at {} for {:.0} s ({err})",
                a.net.connect.join(", "),
                a.wait_secs
            )));
        }
        if !said {
            eprintln!("waiting for the coordinator at {} ({err}); retrying with back-off", a.net.connect.join(", "));
            said = true;
        }
        std::thread::sleep(delay);
        delay = (delay * 2).min(Duration::from_secs(2));
    }
}
