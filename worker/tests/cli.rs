//! The `lbsweep-worker` binary's command line, end to end: its help teaches, bad
//! arguments are one-line input errors (exit 2), and an unreachable coordinator is reported
//! after `--wait-secs` (exit 1). (These tests also make cargo build the binary that the
//! coordinator's distributed tests start.)

use std::process::Command;
use std::time::{Duration, Instant};

fn worker(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_lbsweep-worker")).args(args).output().expect("run lbsweep-worker")
}

#[test]
fn help_names_every_option_and_the_exit_codes() {
    let o = worker(&["--help"]);
    assert!(o.status.success());
    let text = String::from_utf8_lossy(&o.stdout);
    for needle in ["--connect", "--threads", "--zenoh-config", "--wait-secs", "Exit codes"] {
        assert!(text.contains(needle), "--help lacks {needle}:\n{text}");
    }
    assert!(!text.contains("fake"), "test hooks stay hidden");
}

#[test]
fn bad_arguments_are_one_line_input_errors() {
    for args in
        [&[][..], &["--connect", "127.0.0.1:7447"], &["--connect", "tcp/127.0.0.1:7447", "--threads", "0"], &["--frobnicate"]]
    {
        let o = worker(args);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {}", String::from_utf8_lossy(&o.stderr));
        assert_eq!(
            String::from_utf8_lossy(&o.stderr).trim().lines().count(),
            1,
            "{args:?}: {}",
            String::from_utf8_lossy(&o.stderr)
        );
    }
}

#[test]
fn an_unreachable_coordinator_is_reported_after_the_wait() {
    // A port nobody listens on: bind one, then free it.
    let port = std::net::TcpListener::bind("127.0.0.1:0").unwrap().local_addr().unwrap().port();
    let t0 = Instant::now();
    let o = worker(&["--connect", &format!("tcp/127.0.0.1:{port}"), "--wait-secs", "3"]);
    assert_eq!(o.status.code(), Some(1), "{}", String::from_utf8_lossy(&o.stderr));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(err.contains("waiting for the coordinator") && err.contains("no coordinator at"), "{err}");
    assert!(t0.elapsed() < Duration::from_secs(30), "the wait is bounded");
}
