//! The Zenoh session both binaries open (feature `net`): the coordinator as a router that
//! listens, workers and `lbsweep status` as clients that connect, with explicit endpoints
//! and no multicast scouting (a star topology that needs no multicast on the network), and
//! one request/reply helper over the record framing.
//!
//! A user's JSON5 file (`--zenoh-config`) is read first, so TLS and user/password
//! authentication are configured the Zenoh way; lbsweep then sets only what its topology
//! needs (mode, endpoints given on the command line, scouting off unless the file turns
//! multicast on). Facts this relies on were checked with zenoh 1.10 (docs/zenoh.md):
//! `scouting/delay` > 0 makes a router's `open` sleep; a client's `connect/timeout_ms` = 0
//! fails at once when the coordinator is not up yet; zenoh reports refused credentials
//! only as "Unable to connect", so [`probe_refused`] tells the user what likely happened.

use std::path::Path;
use std::time::Duration;

use zenoh::query::{ConsolidationMode, QueryTarget};
use zenoh::{Config, Session, Wait};

use crate::record::{self, Expect};

/// A network set-up that failed, with its cause.
#[derive(Debug, thiserror::Error)]
pub enum NetError {
    #[error("zenoh config {path}: {message}")]
    ConfigFile { path: String, message: String },
    #[error("zenoh config key {key}: {message}")]
    ConfigKey { key: String, message: String },
    #[error("endpoint {0:?} is not of the form tcp/HOST:PORT or tls/HOST:PORT")]
    Endpoint(String),
    #[error("{0}")]
    Open(String),
    #[error("query {key}: {message}")]
    Query { key: String, message: String },
    #[error("reply to {key}: {source}")]
    Reply { key: String, source: record::RecordError },
}

fn set(c: &mut Config, key: &str, json5: &str) -> Result<(), NetError> {
    c.insert_json5(key, json5).map_err(|e| NetError::ConfigKey { key: key.into(), message: one_line(&e.to_string()) })
}

/// A zenoh error as one line, without the source location zenoh appends
/// (" at /path/to/zenoh/src/file.rs:123.").
pub fn one_line(e: &str) -> String {
    let joined: Vec<&str> = e.lines().map(str::trim).filter(|l| !l.is_empty() && !l.starts_with('|')).collect();
    let mut s = joined.join(" ");
    while let Some(at) = s.find(" at /") {
        let rest = &s[at + 4..];
        let end = rest
            .find(".rs:")
            .and_then(|i| rest[i + 4..].find(|c: char| !c.is_ascii_digit()).map(|j| i + 4 + j))
            .unwrap_or(rest.len());
        let end = if rest[end..].starts_with('.') { end + 1 } else { end };
        s.replace_range(at..at + 4 + end, "");
    }
    s.trim().to_string()
}

fn base(file: Option<&Path>) -> Result<(Config, bool), NetError> {
    match file {
        None => Ok((Config::default(), false)),
        Some(p) => {
            let c = Config::from_file(p)
                .map_err(|e| NetError::ConfigFile { path: p.display().to_string(), message: one_line(&e.to_string()) })?;
            check_files(&c, p)?;
            // Multicast scouting stays off unless the user's file asks for it.
            let multicast = c.get_json("scouting/multicast/enabled").map(|v| v.trim() == "true").unwrap_or(false);
            Ok((c, multicast))
        }
    }
}

/// The config keys that name files (certificates, keys, the password dictionary).
const FILE_KEYS: [&str; 6] = [
    "transport/link/tls/root_ca_certificate",
    "transport/link/tls/connect_certificate",
    "transport/link/tls/connect_private_key",
    "transport/link/tls/listen_certificate",
    "transport/link/tls/listen_private_key",
    "transport/auth/usrpwd/dictionary_file",
];

/// Every file a config names must be readable: zenoh would report a missing certificate
/// as a failed connection ("authentication likely failed", "is the port in use?"), which
/// names the wrong cause.
fn check_files(c: &Config, file: &Path) -> Result<(), NetError> {
    for key in FILE_KEYS {
        let Ok(json) = c.get_json(key) else { continue };
        let Some(named) = json.trim().strip_prefix('"').and_then(|j| j.strip_suffix('"')) else { continue };
        // Relative paths are read from the working folder, as zenoh reads them.
        if let Err(e) = std::fs::File::open(named) {
            return Err(NetError::ConfigFile {
                path: file.display().to_string(),
                message: format!("{} names the file {named}, which cannot be read: {e}", key.rsplit('/').next().unwrap_or(key)),
            });
        }
    }
    Ok(())
}

/// After a session was lost: does nothing listen at any of the endpoints (every TCP
/// connection refused at once, as when the process that listened has ended), as opposed
/// to a host that does not answer (a network cut), which may come back? False when the
/// endpoints are not known (they are in a config file).
pub fn nothing_listens(connect: &[String]) -> bool {
    use std::net::{TcpStream, ToSocketAddrs};
    !connect.is_empty()
        && connect.iter().all(|e| {
            let Some(sa) = e.split_once('/').and_then(|(_, a)| a.to_socket_addrs().ok()).and_then(|mut s| s.next()) else {
                return false;
            };
            matches!(TcpStream::connect_timeout(&sa, Duration::from_millis(500)), Err(e) if e.kind() == std::io::ErrorKind::ConnectionRefused)
        })
}

/// Checks endpoints of the form `PROTO/HOST:PORT` (tcp or tls), so a typo is named here and
/// not as zenoh's generic failure.
pub fn check_endpoint(e: &str) -> Result<(), NetError> {
    let ok = e.split_once('/').is_some_and(|(proto, addr)| {
        matches!(proto, "tcp" | "tls")
            && addr.rsplit_once(':').is_some_and(|(host, port)| !host.is_empty() && port.parse::<u16>().is_ok())
    });
    if ok { Ok(()) } else { Err(NetError::Endpoint(e.to_string())) }
}

fn json_list(items: &[String]) -> String {
    let quoted: Vec<String> = items.iter().map(|s| format!("{s:?}")).collect();
    format!("[{}]", quoted.join(","))
}

fn no_scouting(c: &mut Config, multicast: bool) -> Result<(), NetError> {
    if !multicast {
        set(c, "scouting/multicast/enabled", "false")?;
    }
    set(c, "scouting/gossip/enabled", "false")?;
    set(c, "scouting/delay", "0")
}

/// Checks `list` and sets it at `key`, unless empty; whether it was set.
fn set_endpoints(c: &mut Config, key: &str, list: &[String]) -> Result<bool, NetError> {
    for e in list {
        check_endpoint(e)?;
    }
    if !list.is_empty() {
        set(c, key, &json_list(list))?;
    }
    Ok(!list.is_empty())
}

/// The coordinator's config: a router listening on `listen` (empty: the file's, or the
/// default `tcp/127.0.0.1:7447`).
pub fn router_config(listen: &[String], file: Option<&Path>) -> Result<Config, NetError> {
    let (mut c, multicast) = base(file)?;
    set(&mut c, "mode", "\"router\"")?;
    if !set_endpoints(&mut c, "listen/endpoints", listen)? && file.is_none() {
        set(&mut c, "listen/endpoints", "[\"tcp/127.0.0.1:7447\"]")?;
    }
    // A message larger than the largest record is dropped by zenoh before it is buffered.
    let max = crate::record::MAX_BODY_BYTES + crate::record::HEADER_BYTES + 4096;
    set(&mut c, "transport/link/rx/max_message_size", &max.to_string())?;
    no_scouting(&mut c, multicast)?;
    Ok(c)
}

/// A client's config: connect to `connect`, one attempt of `timeout` (the caller retries
/// with back-off), announcing a transport lease of `lease` (how fast the router notices a
/// frozen client).
pub fn client_config(connect: &[String], file: Option<&Path>, timeout: Duration, lease: Duration) -> Result<Config, NetError> {
    let (mut c, multicast) = base(file)?;
    set(&mut c, "mode", "\"client\"")?;
    set_endpoints(&mut c, "connect/endpoints", connect)?;
    set(&mut c, "connect/timeout_ms", &timeout.as_millis().to_string())?;
    set(&mut c, "transport/link/tx/lease", &lease.as_millis().to_string())?;
    no_scouting(&mut c, multicast)?;
    Ok(c)
}

/// The endpoints a config listens on or connects to (for messages).
pub fn endpoints(c: &Config, key: &str) -> Vec<String> {
    c.get_json(key).ok().and_then(|j| parse_string_list(&j)).unwrap_or_default()
}

fn parse_string_list(json: &str) -> Option<Vec<String>> {
    let inner = json.trim().strip_prefix('[')?.strip_suffix(']')?;
    Some(inner.split(',').map(|s| s.trim().trim_matches('"').to_string()).filter(|s| !s.is_empty()).collect())
}

/// Opens a session.
pub fn open(c: Config) -> Result<Session, NetError> {
    zenoh::open(c).wait().map_err(|e| NetError::Open(one_line(&e.to_string())))
}

/// After a failed `open`: is some endpoint reachable by TCP at all? If so the coordinator
/// is there and refused the session — most likely wrong user/password or TLS settings,
/// which zenoh reports only as "Unable to connect".
pub fn probe_refused(connect: &[String]) -> Option<String> {
    use std::net::{TcpStream, ToSocketAddrs};
    connect.iter().find_map(|e| {
        let addr = e.split_once('/')?.1;
        let sa = addr.to_socket_addrs().ok()?.next()?;
        TcpStream::connect_timeout(&sa, Duration::from_millis(500)).ok().map(|_| e.clone())
    })
}

/// Logging: zenoh's `tracing` events to stderr (stdout carries lbsweep's own lines), at
/// `warn` unless `RUST_LOG` says otherwise.
pub fn init_logging() {
    use tracing_subscriber::EnvFilter;
    // The orchestrator's connection warnings repeat what lbsweep itself reports (waiting
    // for the coordinator, a port in use), once per retry: errors only, by default.
    let filter =
        EnvFilter::try_from_default_env().unwrap_or_else(|_| EnvFilter::new("warn,zenoh::net::runtime::orchestrator=error"));
    // Colour codes only for a terminal: a worker's stderr redirected to a file stays text.
    use std::io::IsTerminal;
    let _ = tracing_subscriber::fmt()
        .with_env_filter(filter)
        .with_writer(std::io::stderr)
        .with_ansi(std::io::stderr().is_terminal())
        .with_target(true)
        .try_init();
}

/// Sends one query carrying `payload` to the single coordinator queryable at `selector`
/// and returns the bytes of its one reply, checked against `expect`.
pub fn request(
    session: &Session,
    selector: &str,
    payload: Vec<u8>,
    timeout: Duration,
    expect: &Expect,
) -> Result<(record::Header, Vec<u8>), NetError> {
    let q = |message: String| NetError::Query { key: selector.to_string(), message };
    let replies = session
        .get(selector)
        .payload(payload)
        .target(QueryTarget::BestMatching)
        .consolidation(ConsolidationMode::None)
        .timeout(timeout)
        .wait()
        .map_err(|e| q(e.to_string()))?;
    let reply = replies.recv().map_err(|_| q("no reply (is the coordinator up?)".into()))?;
    match reply.result() {
        Ok(sample) => {
            let bytes = sample.payload().to_bytes().into_owned();
            let (h, body, _) = record::parse(&bytes).map_err(|source| NetError::Reply { key: selector.into(), source })?;
            expect.check(&h).map_err(|source| NetError::Reply { key: selector.into(), source })?;
            Ok((h, body.to_vec()))
        }
        Err(e) => Err(q(e.payload().try_to_string().map(|s| s.into_owned()).unwrap_or_else(|_| "error reply".into()))),
    }
}

/// Decodes a reply body of [`request`].
pub fn decode<T: serde::de::DeserializeOwned>(selector: &str, body: &[u8]) -> Result<T, NetError> {
    crate::codec::decode(body).map_err(|e| NetError::Reply { key: selector.into(), source: e.into() })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn endpoints_are_checked_and_listed() {
        assert!(check_endpoint("tcp/127.0.0.1:7447").is_ok());
        assert!(check_endpoint("tls/localhost:7448").is_ok());
        for bad in ["127.0.0.1:7447", "udp/1.2.3.4:1", "tcp/:7447", "tcp/host:99999", "tcp/host"] {
            assert!(check_endpoint(bad).is_err(), "{bad}");
        }
        assert_eq!(
            one_line("Unable to connect to any of [x]! at /root/.cargo/registry/src/zenoh-1.10.2/src/net/o.rs:447."),
            "Unable to connect to any of [x]!"
        );
        assert_eq!(
            one_line(" --> 1:1\n  |\n1 | { bad\n  |\n  = expected value at /a/b.rs:12."),
            "--> 1:1 1 | { bad = expected value"
        );
        let c = router_config(&["tcp/127.0.0.1:7999".into()], None).unwrap();
        assert_eq!(endpoints(&c, "listen/endpoints"), vec!["tcp/127.0.0.1:7999".to_string()]);
    }

    #[test]
    fn a_config_naming_a_missing_file_is_refused_naming_it() {
        let d = std::env::temp_dir().join(format!("lbsweep-net-{}", std::process::id()));
        std::fs::create_dir_all(&d).unwrap();
        let router = d.join("router.json5");
        std::fs::write(&router, "{ transport: { auth: { usrpwd: { dictionary_file: \"/nonexistent/creds.txt\" } } } }").unwrap();
        let e = router_config(&[], Some(&router)).unwrap_err().to_string();
        assert!(e.contains("dictionary_file names the file /nonexistent/creds.txt, which cannot be read"), "{e}");
        let client = d.join("client.json5");
        std::fs::write(&client, "{ transport: { link: { tls: { root_ca_certificate: \"/nonexistent/ca.pem\" } } } }").unwrap();
        let e = client_config(&["tls/127.0.0.1:1".into()], Some(&client), Duration::from_secs(1), Duration::from_secs(1))
            .unwrap_err()
            .to_string();
        assert!(e.contains("root_ca_certificate names the file /nonexistent/ca.pem"), "{e}");
        let _ = std::fs::remove_dir_all(&d);
    }
}
