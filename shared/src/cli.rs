//! What the two binaries' command lines share (feature `net`): the coordinator's address
//! and Zenoh config ([`Connect`], for `lbsweep-worker` and `lbsweep status`), and the one
//! way a bad command line ends ([`parse_args`]: exit 2 with one line).

use std::path::PathBuf;
use std::process::ExitCode;

use clap::{Args, Parser};

/// Where the coordinator is, and how to reach it.
#[derive(Debug, Clone, Args)]
pub struct Connect {
    /// The coordinator's endpoint (tcp/HOST:PORT or tls/HOST:PORT), repeatable.
    #[arg(long, value_name = "ENDPOINT")]
    pub connect: Vec<String>,
    /// A Zenoh JSON5 config (TLS, user/password authentication), as the coordinator's.
    #[arg(long, value_name = "FILE")]
    pub zenoh_config: Option<PathBuf>,
}

impl Connect {
    /// Some endpoint is given (here or in the config) and every one given here is of the
    /// form tcp/HOST:PORT or tls/HOST:PORT.
    pub fn check(&self) -> Result<(), String> {
        if self.connect.is_empty() && self.zenoh_config.is_none() {
            return Err("give the coordinator's endpoint: --connect tcp/HOST:PORT".into());
        }
        for e in &self.connect {
            crate::net::check_endpoint(e).map_err(|e| e.to_string())?;
        }
        Ok(())
    }
}

/// Parses the process arguments; `--help` and `--version` print and end with exit 0, a
/// bad command line with its cause on one line and exit 2.
pub fn parse_args<P: Parser>() -> Result<P, ExitCode> {
    match P::try_parse() {
        Ok(a) => Ok(a),
        Err(e) if !e.use_stderr() => {
            let _ = e.print();
            Err(ExitCode::SUCCESS)
        }
        Err(e) => {
            eprintln!("{}", one_line(&e.render().to_string()));
            Err(ExitCode::from(2))
        }
    }
}

/// Clap's message folded onto one line: everything before its usage block, joined.
fn one_line(rendered: &str) -> String {
    let body: Vec<&str> =
        rendered.lines().take_while(|l| !l.starts_with("Usage:")).map(str::trim).filter(|l| !l.is_empty()).collect();
    format!("{} (see --help)", body.join(" "))
}
