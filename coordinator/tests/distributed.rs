//! Distributed sweeps, end to end with real processes on loopback: `lbsweep serve` and
//! `lbsweep-worker`s over TCP give the tables of `lbsweep run`; a killed or frozen worker
//! and a killed coordinator lose nothing; wrong credentials, other code and another
//! protocol are refused; TLS works; garbage on the network is rejected and counted.
//!
//! Every test picks its own ports and ends every process it starts (a guard kills on
//! drop, also when an assertion fails); every wait is bounded.

use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};
use std::time::{Duration, Instant};

mod common;
use common::{Guard, ORBITS_THREE_UNITS, deterministic, free_port, journal_records, lbsweep, read, same_tables, tmp};

/// A continuation sweep (chains split into pieces) of a few seconds.
const BIF: &str = "[run]\ntransient = 6000.0\nrecord = 800.0\n[bifurcation]\nmach = { from = 0.318, to = 0.326, points = 16 }\nseeds = [{ alpha0 = 0.05 }]\ncontinuation = \"both\"\nchunk = 2\n[output]\ntables = [\"runs\", \"maxima\", \"poincare\", \"events\"]\n";
/// A basin grid at the Mach number where two attractors coexist.
const BASINS: &str = "[run]\ntransient = 2500.0\nrecord = 1000.0\n[basins]\nmach = 0.3228\nx = { from = 0.05, to = 0.35, points = 6 }\ny = { from = 0.0, to = 0.2, points = 4 }\nblock = 2\n[classify]\ndiscovery = 4\n[output]\ntables = [\"runs\", \"maxima\", \"poincare\", \"basins\"]\n";
/// A sweep long enough to be interrupted: 16 tasks of 3 runs, about 0.4 s each.
const LONG: &str = "[run]\ntransient = 60000.0\nrecord = 1000.0\n[bifurcation]\nmach = { from = 0.318, to = 0.326, points = 48 }\nseeds = [{ alpha0 = 0.05 }]\nchunk = 3\n[output]\ntables = [\"runs\", \"maxima\", \"poincare\"]\n";
/// A two-parameter map, fresh (blocks of 3 points) over Mach and the plunge damping.
const MAP: &str = "[run]\ntransient = 1500.0\nrecord = 500.0\n[map]\nx = { parameter = \"mach\", from = 0.318, to = 0.326, points = 4 }\ny = { parameter = \"zeta_xi\", from = 0.0, to = 0.02, points = 3 }\nseed = { alpha0 = 0.1 }\nblock = 3\n[output]\ntables = [\"runs\", \"maxima\"]\n";
/// A map over two parameters other than Mach, continued along y (one chain per column).
const MAP_CHAINS: &str = "[run]\ntransient = 1500.0\nrecord = 500.0\n[map]\nx = { parameter = \"omega_bar\", from = 0.7, to = 0.9, points = 3 }\ny = { parameter = \"mu\", from = 90.0, to = 110.0, points = 3 }\nmach = 0.3228\ncontinuation = \"y\"\n";
/// Orbits growing slowly out of the unstable fixed point at M = 0.318: most runs are still
/// undecided after their record and are extended (issue 14 §2).
const GROWING: &str = "[run]\ntransient = 1000.0\nrecord = 1000.0\n[basins]\nmach = 0.318\nx = { component = \"alpha0\", from = 0.01, to = 0.05, points = 4 }\ny = { component = \"xi0\", from = 0.0, to = 0.01, points = 3 }\nblock = 2\n";
/// A basin grid of 100 one-cell tasks of a few milliseconds each: the coordinator leases
/// them in groups once it has measured their cost.
const CHEAP: &str = "[run]\ntransient = 300.0\nrecord = 200.0\n[basins]\nmach = 0.3228\nx = { from = 0.05, to = 0.35, points = 10 }\ny = { from = 0.0, to = 0.2, points = 10 }\nblock = 1\n[classify]\ndiscovery = 4\n[output]\ntables = [\"runs\", \"maxima\", \"basins\"]\n";
/// A tiny sweep for the refusal tests.
const TINY: &str =
    "[run]\ntransient = 500.0\nrecord = 300.0\n[bifurcation]\nmach = { from = 0.318, to = 0.326, points = 4 }\nchunk = 1\n";

fn worker_bin() -> PathBuf {
    let p = Path::new(env!("CARGO_BIN_EXE_lbsweep")).with_file_name("lbsweep-worker");
    assert!(p.exists(), "{} is not built: run the workspace's tests (cargo test --release --workspace)", p.display());
    // A worker binary left from other sources would be refused (rightly): say so up front.
    let o = Command::new(&p).arg("--build-fingerprint").output().unwrap();
    let theirs = String::from_utf8_lossy(&o.stdout).trim().to_string();
    let ours = format!("{:016x}", lbsweep::protocol::build_fingerprint());
    assert_eq!(theirs, ours, "{} is stale: build it with the workspace (cargo test --release --workspace)", p.display());
    p
}

fn file(dir: &Path, name: &str, text: &str) -> PathBuf {
    let p = dir.join(name);
    std::fs::write(&p, text).unwrap();
    p
}

/// Starts a process with its stdout and stderr in files `dir/NAME.out` / `.err`.
fn start(dir: &Path, name: &str, bin: &Path, args: &[&str]) -> Guard {
    let out = std::fs::File::create(dir.join(format!("{name}.out"))).unwrap();
    let err = std::fs::File::create(dir.join(format!("{name}.err"))).unwrap();
    Guard::spawn(Command::new(bin).args(args).stdin(Stdio::null()).stdout(out).stderr(err))
}

fn text(dir: &Path, name: &str) -> String {
    std::fs::read_to_string(dir.join(name)).unwrap_or_default()
}

/// Starts a coordinator and waits until it listens (it prints where).
fn serve(dir: &Path, name: &str, sweep: &Path, out: &Path, endpoint: &str, extra: &[&str]) -> Guard {
    let g = serve_nowait(dir, name, sweep, out, endpoint, extra);
    let t0 = Instant::now();
    while !text(dir, &format!("{name}.out")).contains("serving on") {
        assert!(t0.elapsed() < Duration::from_secs(30), "{name} never listened: {}", text(dir, &format!("{name}.err")));
        std::thread::sleep(Duration::from_millis(10));
    }
    g
}

fn serve_nowait(dir: &Path, name: &str, sweep: &Path, out: &Path, endpoint: &str, extra: &[&str]) -> Guard {
    let mut args = vec!["serve", sweep.to_str().unwrap(), "--out", out.to_str().unwrap(), "--listen", endpoint, "--no-plots"];
    args.extend_from_slice(extra);
    start(dir, name, Path::new(env!("CARGO_BIN_EXE_lbsweep")), &args)
}

fn worker(dir: &Path, name: &str, endpoint: &str, extra: &[&str]) -> Guard {
    let mut args = vec!["--connect", endpoint, "--threads", "1"];
    if !extra.contains(&"--wait-secs") {
        args.extend_from_slice(&["--wait-secs", "60"]);
    }
    args.extend_from_slice(extra);
    start(dir, name, &worker_bin(), &args)
}

/// Waits for `g` to exit within `secs` and checks the exit code, showing its output if not.
fn expect_exit(g: &mut Guard, dir: &Path, name: &str, code: i32, secs: u64) {
    let st = g.wait_secs(secs);
    assert_eq!(
        st.code(),
        Some(code),
        "{name} exit {st:?}\nstdout: {}\nstderr: {}",
        text(dir, &format!("{name}.out")),
        text(dir, &format!("{name}.err"))
    );
}

/// The coordinator's status JSON (empty if it does not answer).
fn status(ep: &str) -> String {
    String::from_utf8_lossy(&lbsweep(&["status", "--connect", ep]).stdout).into_owned()
}

fn run_local(dir: &Path, sweep: &Path, name: &str) -> PathBuf {
    let out = dir.join(name);
    let o: Output = lbsweep(&["run", sweep.to_str().unwrap(), "--out", out.to_str().unwrap(), "--no-plots", "--threads", "2"]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    out
}

/// Waits until the journal of `out` holds at least `n` records.
fn wait_records(out: &Path, n: usize, secs: u64) {
    let t0 = Instant::now();
    while !out.join("journal").exists() || journal_records(out).len() < n {
        assert!(t0.elapsed() < Duration::from_secs(secs), "the journal never reached {n} records");
        std::thread::sleep(Duration::from_millis(20));
    }
}

/// Serves `sweep` to two workers of one thread each until it is done; the output folder
/// and the endpoint.
fn served_by_two_workers(d: &Path, name: &str, sweep: &Path) -> (PathBuf, String) {
    let ep = format!("tcp/127.0.0.1:{}", free_port());
    let out = d.join(format!("{name}-served"));
    let mut s = serve(d, &format!("{name}-serve"), sweep, &out, &ep, &[]);
    let mut w1 = worker(d, &format!("{name}-w1"), &ep, &[]);
    let mut w2 = worker(d, &format!("{name}-w2"), &ep, &[]);
    expect_exit(&mut s, d, &format!("{name}-serve"), 0, 180);
    expect_exit(&mut w1, d, &format!("{name}-w1"), 0, 30);
    expect_exit(&mut w2, d, &format!("{name}-w2"), 0, 30);
    (out, ep)
}

#[test]
fn coordinator_and_two_workers_give_the_tables_of_local_mode() {
    let d = tmp("dist-same");
    for (name, sweep) in [("bif", BIF), ("basins", BASINS)] {
        let f = file(&d, &format!("{name}.toml"), sweep);
        let local = run_local(&d, &f, &format!("{name}-local"));
        let (out, ep) = served_by_two_workers(&d, name, &f);
        same_tables(&local, &out);
        let so = text(&d, &format!("{name}-serve.out"));
        assert!(so.contains(&format!("start workers with `lbsweep-worker --connect {ep}`")), "{so}");
        // Both workers were there; on a busy machine one may have taken every task.
        assert!((1..=2).contains(&so.matches("\nworker ").count()), "{so}");
    }
}

/// The summary's counts of attractor libraries: (sent, to workers, named by digest).
fn libraries_line(so: &str) -> (u64, u64, u64) {
    let line = so.lines().find(|l| l.starts_with("attractor libraries:")).unwrap_or_else(|| panic!("{so}"));
    let n: Vec<u64> = line.split(|c: char| !c.is_ascii_digit()).filter_map(|t| t.parse().ok()).collect();
    (n[0], n[1], n[2])
}

#[test]
fn the_attractor_library_is_sent_once_per_worker() {
    // One worker of three threads, whose lease queries all wait while the discovery pass
    // runs and are answered together when it ends: the early exit's library (one: the
    // grid has one Mach number) is fetched once; every task after the pass names it.
    let d = tmp("dist-library");
    let f = file(&d, "basins.toml", BASINS);
    let local = run_local(&d, &f, "basins-local");
    let ep = format!("tcp/127.0.0.1:{}", free_port());
    let out = d.join("served");
    let mut s = serve(&d, "serve", &f, &out, &ep, &[]);
    let mut w = start(&d, "w", &worker_bin(), &["--connect", &ep, "--threads", "3", "--wait-secs", "60"]);
    expect_exit(&mut s, &d, "serve", 0, 180);
    expect_exit(&mut w, &d, "w", 0, 30);
    same_tables(&local, &out);
    let (sent, to, named) = libraries_line(&text(&d, "serve.out"));
    assert_eq!((sent, to), (1, 1), "once for the one worker");
    // 24 cells in blocks of 2, the 4 discovery cells in 2 of them: 10 tasks after.
    assert!(named >= 10, "named by {named} tasks");
}

#[test]
fn cheap_tasks_are_leased_in_groups_and_give_the_tables_of_local_mode() {
    let d = tmp("dist-groups");
    let f = file(&d, "cheap.toml", CHEAP);
    let local = run_local(&d, &f, "cheap-local");
    let (out, _) = served_by_two_workers(&d, "cheap", &f);
    same_tables(&local, &out);
    let so = text(&d, "cheap-serve.out");
    let line = so.lines().find(|l| l.starts_with("coordinator:")).unwrap_or_else(|| panic!("{so}"));
    let mean: f64 = line
        .split("lease groups of ")
        .nth(1)
        .and_then(|t| t.split(' ').next())
        .and_then(|t| t.parse().ok())
        .unwrap_or_else(|| panic!("no lease groups in {line}"));
    assert!(mean > 1.5, "tasks of milliseconds went one per lease: {line}");
    // The early exit's library still goes once to each worker, whatever the groups.
    let (sent, to, _) = libraries_line(&so);
    assert!(sent == to && to <= 2, "{sent} libraries sent to {to} workers");
}

#[test]
fn an_orbits_sweep_served_to_two_workers_gives_the_tables_of_local_mode() {
    let d = tmp("dist-orbits");
    let f = file(&d, "orbits.toml", ORBITS_THREE_UNITS);
    let local = run_local(&d, &f, "orbits-local");
    let (out, _) = served_by_two_workers(&d, "orbits", &f);
    for t in ["orbits.parquet", "bifurcations.parquet"] {
        assert_eq!(deterministic(&read(&local.join(t))), deterministic(&read(&out.join(t))), "{t} differs");
    }
    assert_eq!(read(&out.join("orbits.parquet")).num_rows(), 15, "three branches of five orbits");
    let so = text(&d, "orbits-serve.out");
    assert!(so.contains("computed 3 of 3 units"), "{so}");
    assert!((1..=2).contains(&so.matches("\nworker ").count()), "{so}");
}

#[test]
fn a_map_is_the_same_on_one_and_two_threads_and_served_to_two_workers() {
    let d = tmp("dist-map");
    for (name, sweep) in [("map", MAP), ("chains", MAP_CHAINS)] {
        let f = file(&d, &format!("{name}.toml"), sweep);
        let two = run_local(&d, &f, &format!("{name}-local"));
        let one = d.join(format!("{name}-one"));
        let o = lbsweep(&["run", f.to_str().unwrap(), "--out", one.to_str().unwrap(), "--no-plots", "--threads", "1"]);
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        same_tables(&two, &one);
        let (out, _) = served_by_two_workers(&d, name, &f);
        same_tables(&two, &out);
        for table in ["map.parquet", "runs.parquet", "attractors.parquet"] {
            assert!(out.join(table).exists(), "{name}: {table}");
        }
        // The Hopf curve needs a Mach axis.
        assert_eq!(out.join("hopf_curve.parquet").exists(), name == "map", "{name}");
    }
}

/// fig4-ours's window at M = 0.32305, next to the upper orbit's Neimark–Sacker point:
/// runs recognised as approaches by shooting, and the early exit's convergence test.
const TORUS: &str = "[run]\ntransient = 3000.0\nrecord = 1500.0\n[basins]\nmach = 0.32305\nx = { component = \"alpha0\", from = 0.1, to = 0.4, points = 8 }\ny = { component = \"xi0\", from = 0.05, to = 0.15, points = 8 }\nblock = 8\n[classify]\ndiscovery = 16\n";

/// Runs `text` on two threads, on one and served to two workers, checks the three give
/// the same tables, and returns the served output folder.
fn same_on_threads_and_workers(name: &str, text: &str) -> PathBuf {
    let d = tmp(&format!("dist-{name}"));
    let f = file(&d, &format!("{name}.toml"), text);
    let two = run_local(&d, &f, &format!("{name}-local"));
    let one = d.join(format!("{name}-one"));
    let o = lbsweep(&["run", f.to_str().unwrap(), "--out", one.to_str().unwrap(), "--no-plots", "--threads", "1"]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    same_tables(&two, &one);
    let (out, _) = served_by_two_workers(&d, name, &f);
    same_tables(&two, &out);
    out
}

#[test]
fn a_grid_near_the_torus_point_is_the_same_on_one_and_two_threads_and_served_to_two_workers() {
    same_on_threads_and_workers("torus", TORUS);
}

#[test]
fn extended_runs_are_the_same_on_one_and_two_threads_and_served_to_two_workers() {
    let out = same_on_threads_and_workers("growing", GROWING);
    let runs = common::read(&out.join("runs.parquet"));
    let t = common::col::<arrow_array::Float64Array>(&runs, "transient_s");
    let extended = t.values().iter().filter(|v| **v > 1000.0).count();
    assert!(extended >= 6, "{extended} of 12 runs extended");
}

#[test]
fn a_killed_worker_and_a_frozen_worker_lose_nothing() {
    let d = tmp("dist-faults");
    let f = file(&d, "long.toml", LONG);
    let local = run_local(&d, &f, "local");

    // kill -9 one worker mid-sweep: its token vanishes, its lease returns to pending.
    let ep = format!("tcp/127.0.0.1:{}", free_port());
    let out = d.join("killed");
    let mut s = serve(&d, "serve-k", &f, &out, &ep, &[]);
    let mut w1 = worker(&d, "k-w1", &ep, &[]);
    let mut w2 = worker(&d, "k-w2", &ep, &[]);
    wait_records(&out, 3, 120);
    w1.signal("-9");
    w1.wait_secs(10);
    expect_exit(&mut s, &d, "serve-k", 0, 180);
    expect_exit(&mut w2, &d, "k-w2", 0, 30);
    same_tables(&local, &out);
    assert_eq!(journal_records(&out).len(), 16, "nothing missing, nothing duplicated in the journal");

    // SIGSTOP one worker mid-task: the 1 s lease passes, the task goes to the other worker;
    // SIGCONT after that: its late result is a duplicate and is dropped.
    let ep = format!("tcp/127.0.0.1:{}", free_port());
    let out = d.join("frozen");
    let mut s = serve(&d, "serve-f", &f, &out, &ep, &["--lease-secs", "1"]);
    let mut w1 = worker(&d, "f-w1", &ep, &["--transport-lease-secs", "60", "--wait-secs", "5"]);
    let mut w2 = worker(&d, "f-w2", &ep, &[]);
    wait_records(&out, 3, 120);
    // Freeze w1 while it holds a task: both workers hold one.
    let t0 = Instant::now();
    while !status(&ep).contains("\"leased\":2") {
        assert!(t0.elapsed() < Duration::from_secs(60), "the workers never both held a task");
        std::thread::sleep(Duration::from_millis(5));
    }
    w1.signal("-STOP");
    let t0 = Instant::now();
    loop {
        let st = status(&ep);
        if st.contains("\"released\":") && !st.contains("\"released\":0,") {
            break;
        }
        assert!(t0.elapsed() < Duration::from_secs(60), "the frozen worker's task was never re-leased: {st}");
        std::thread::sleep(Duration::from_millis(200));
    }
    w1.signal("-CONT");
    expect_exit(&mut s, &d, "serve-f", 0, 180);
    expect_exit(&mut w2, &d, "f-w2", 0, 30);
    // The woken worker is told the sweep is done, or finds the coordinator gone (exit 1).
    let st = w1.wait_secs(60);
    assert!(matches!(st.code(), Some(0) | Some(1)), "{st:?}: {}", text(&d, "f-w1.err"));
    same_tables(&local, &out);
    let so = text(&d, "serve-f.out");
    assert!(!so.contains("re-leased 0 tasks"), "{so}");
}

#[test]
fn a_killed_coordinator_resumes_and_the_workers_reconnect() {
    let d = tmp("dist-restart");
    let f = file(&d, "long.toml", LONG);
    let local = run_local(&d, &f, "local");
    let ep = format!("tcp/127.0.0.1:{}", free_port());
    let out = d.join("served");
    // Workers first: they wait for the coordinator.
    let mut w1 = worker(&d, "w1", &ep, &[]);
    let mut w2 = worker(&d, "w2", &ep, &[]);
    std::thread::sleep(Duration::from_millis(300));
    let mut s1 = serve_nowait(&d, "serve1", &f, &out, &ep, &[]);
    wait_records(&out, 4, 120);
    s1.signal("-9");
    s1.wait_secs(10);
    let before = journal_records(&out).len();
    let mut s2 = serve(&d, "serve2", &f, &out, &ep, &[]);
    expect_exit(&mut s2, &d, "serve2", 0, 180);
    expect_exit(&mut w1, &d, "w1", 0, 60);
    expect_exit(&mut w2, &d, "w2", 0, 60);
    same_tables(&local, &out);
    let so = text(&d, "serve2.out");
    assert!(so.contains(&format!("({before} tasks from the journal)")) || before == 0, "{so}");
    assert!((4..16).contains(&before), "the coordinator was killed mid-sweep ({before} tasks done)");
}

#[test]
fn wrong_credentials_other_code_and_other_protocols_are_refused() {
    let d = tmp("dist-refuse");
    let f = file(&d, "tiny.toml", TINY);
    let port = free_port();
    let ep = format!("tcp/127.0.0.1:{port}");
    let creds = file(&d, "credentials.txt", "worker:s3cret\n");
    let router = file(
        &d,
        "router.json5",
        &format!("{{ transport: {{ auth: {{ usrpwd: {{ dictionary_file: {:?} }} }} }} }}", creds.to_str().unwrap()),
    );
    let good = file(&d, "good.json5", "{ transport: { auth: { usrpwd: { user: \"worker\", password: \"s3cret\" } } } }");
    let bad = file(&d, "bad.json5", "{ transport: { auth: { usrpwd: { user: \"worker\", password: \"guess\" } } } }");
    let out = d.join("out");
    let mut s = serve(&d, "serve", &f, &out, &ep, &["--zenoh-config", router.to_str().unwrap()]);
    let mut wrong = worker(&d, "wrong", &ep, &["--zenoh-config", bad.to_str().unwrap()]);
    let mut none = worker(&d, "none", &ep, &[]);
    expect_exit(&mut wrong, &d, "wrong", 2, 60);
    expect_exit(&mut none, &d, "none", 2, 60);
    for w in ["wrong", "none"] {
        let e = text(&d, &format!("{w}.err"));
        assert!(e.contains("authentication"), "{w}: {e}");
    }
    assert!(journal_records(&out).is_empty() || !out.join("journal").exists(), "no task went to a refused worker");
    // Other code, another protocol version: refused at the first lease, both sides say so.
    let cred = ["--zenoh-config", good.to_str().unwrap()];
    let mut code = worker(&d, "code", &ep, &[&cred[..], &["--fake-build-fingerprint", "deadbeef"]].concat());
    expect_exit(&mut code, &d, "code", 2, 60);
    assert!(text(&d, "code.err").contains("different code"), "{}", text(&d, "code.err"));
    let mut proto = worker(&d, "proto", &ep, &[&cred[..], &["--fake-protocol-version", "99"]].concat());
    expect_exit(&mut proto, &d, "proto", 2, 60);
    assert!(text(&d, "proto.err").contains("protocol version 99"), "{}", text(&d, "proto.err"));
    // The right credentials get the work done.
    let mut ok = worker(&d, "ok", &ep, &cred);
    expect_exit(&mut s, &d, "serve", 0, 120);
    expect_exit(&mut ok, &d, "ok", 0, 30);
    let se = text(&d, "serve.err");
    assert!(se.contains("different code") && se.contains("protocol version 99"), "the coordinator logs refusals: {se}");
    let so = text(&d, "serve.out");
    assert!(so.contains("rejected 2 messages"), "{so}");
}

/// A CA and a server certificate for 127.0.0.1, made with the openssl command.
fn certificates(d: &Path) -> (PathBuf, PathBuf, PathBuf) {
    let run = |args: &[&str]| {
        let o = Command::new("openssl").args(args).current_dir(d).output().expect("openssl (apt-get install openssl)");
        assert!(o.status.success(), "openssl {args:?}: {}", String::from_utf8_lossy(&o.stderr));
    };
    run(&[
        "req",
        "-x509",
        "-newkey",
        "rsa:2048",
        "-nodes",
        "-keyout",
        "ca.key",
        "-out",
        "ca.pem",
        "-days",
        "2",
        "-subj",
        "/CN=lbsweep test CA",
    ]);
    run(&["req", "-newkey", "rsa:2048", "-nodes", "-keyout", "server.key", "-out", "server.csr", "-subj", "/CN=127.0.0.1"]);
    std::fs::write(d.join("san.ext"), "subjectAltName=IP:127.0.0.1,DNS:localhost\nbasicConstraints=CA:FALSE\n").unwrap();
    run(&[
        "x509",
        "-req",
        "-in",
        "server.csr",
        "-CA",
        "ca.pem",
        "-CAkey",
        "ca.key",
        "-CAcreateserial",
        "-out",
        "server.pem",
        "-days",
        "2",
        "-extfile",
        "san.ext",
    ]);
    (d.join("ca.pem"), d.join("server.pem"), d.join("server.key"))
}

#[test]
fn a_sweep_over_tls_completes() {
    let d = tmp("dist-tls");
    let (ca, cert, key) = certificates(&d);
    let f = file(&d, "tiny.toml", TINY);
    let local = run_local(&d, &f, "local");
    let ep = format!("tls/127.0.0.1:{}", free_port());
    let router = file(
        &d,
        "router.json5",
        &format!(
            "{{ transport: {{ link: {{ tls: {{ listen_private_key: {:?}, listen_certificate: {:?} }} }} }} }}",
            key.to_str().unwrap(),
            cert.to_str().unwrap()
        ),
    );
    let client = file(
        &d,
        "client.json5",
        &format!("{{ transport: {{ link: {{ tls: {{ root_ca_certificate: {:?} }} }} }} }}", ca.to_str().unwrap()),
    );
    let out = d.join("out");
    let mut s = serve(&d, "serve", &f, &out, &ep, &["--zenoh-config", router.to_str().unwrap()]);
    let mut w = worker(&d, "w", &ep, &["--zenoh-config", client.to_str().unwrap()]);
    expect_exit(&mut s, &d, "serve", 0, 120);
    expect_exit(&mut w, &d, "w", 0, 30);
    same_tables(&local, &out);
}

#[test]
fn garbage_truncated_and_oversize_payloads_are_rejected_and_counted() {
    use zenoh::Wait;
    let d = tmp("dist-garbage");
    let f = file(&d, "tiny.toml", TINY);
    let local = run_local(&d, &f, "local");
    let port = free_port();
    let ep = format!("tcp/127.0.0.1:{port}");
    let out = d.join("out");
    let mut s = serve(&d, "serve", &f, &out, &ep, &[]);
    let c =
        lbsweep::net::client_config(std::slice::from_ref(&ep), None, Duration::from_secs(10), Duration::from_secs(10)).unwrap();
    let session = lbsweep::net::open(c).unwrap();
    let plan = lbsweep::sweep::Plan::new(&lbsweep::sweep::SweepSpec::parse(TINY, "tiny.toml").unwrap());
    let good = lbsweep::record::encode(
        lbsweep::record::RecordKind::TaskResult,
        plan.fingerprint_u64(),
        lbsweep::protocol::build_fingerprint(),
        &lbsweep::sweep::execute(&plan.tasks[0]),
    )
    .unwrap();
    let mut oversize = good.clone();
    oversize[24..28].copy_from_slice(&u32::MAX.to_le_bytes());
    let mut flipped = good.clone();
    let mid = flipped.len() / 2;
    flipped[mid] ^= 1;
    let other_plan =
        lbsweep::record::encode(lbsweep::record::RecordKind::TaskResult, 7, lbsweep::protocol::build_fingerprint(), &1u8)
            .unwrap();
    let payloads: Vec<(&str, Vec<u8>)> = vec![
        ("result", b"GET / HTTP/1.1\r\n\r\n".to_vec()),
        ("result", good[..good.len() / 2].to_vec()),
        ("result", oversize),
        ("result", flipped),
        ("result", other_plan.clone()),
        ("result", vec![0u8; 2 << 20]),
        // More results in one message than a lease group holds.
        ("result", other_plan.repeat(lbsweep::protocol::MAX_LEASE_GROUP + 1)),
        ("lease", b"\x00\x01garbage".to_vec()),
        ("lease", good.clone()),
    ];
    let n = payloads.len();
    for (leaf, p) in payloads {
        let sel = format!("lbsweep/tiny/{leaf}?worker=intruder");
        let replies = session.get(&sel).payload(p).timeout(Duration::from_secs(10)).wait().unwrap();
        let r = replies.recv().expect("a reply to every message");
        let err = r.result().expect_err("garbage is refused");
        let t = err.payload().try_to_string().unwrap().into_owned();
        assert!(t.starts_with("rejected:") || t.starts_with("refused:"), "{t}");
    }
    // No worker id at all.
    let replies = session.get("lbsweep/tiny/result").payload(vec![1u8, 2, 3]).timeout(Duration::from_secs(10)).wait().unwrap();
    assert!(replies.recv().unwrap().result().is_err());
    // A client passing for one of the coordinator's own threads (no token, no cap, a lease
    // of a year): refused before its message is read.
    let request = lbsweep::protocol::frame(
        lbsweep::record::RecordKind::LeaseRequest,
        0,
        &lbsweep::protocol::LeaseRequest {
            worker: "local-0".into(),
            threads: 1,
            host: "h".into(),
            canary: lbsweep::sweep::canary::digest(),
        },
    )
    .unwrap();
    let replies =
        session.get("lbsweep/tiny/lease?worker=local-0").payload(request).timeout(Duration::from_secs(10)).wait().unwrap();
    let t = replies.recv().unwrap().result().expect_err("refused").payload().try_to_string().unwrap().into_owned();
    assert!(t.contains("reserved"), "{t}");
    let _ = session.close().wait();
    // The sweep is not disturbed: a worker completes it, with the tables of local mode.
    let mut w = worker(&d, "w", &ep, &[]);
    expect_exit(&mut s, &d, "serve", 0, 120);
    expect_exit(&mut w, &d, "w", 0, 30);
    same_tables(&local, &out);
    let so = text(&d, "serve.out");
    assert!(so.contains(&format!("rejected {} messages", n + 2)), "{so}");
}

/// A worker frozen until after its coordinator finished learns, once it wakes, that the
/// coordinator has ended, and exits 0 within `--restart-secs`, not after `--wait-secs`.
#[test]
fn a_worker_frozen_past_the_end_of_the_sweep_exits_0_when_it_wakes() {
    let d = tmp("dist-frozen-past-end");
    let f = file(&d, "long.toml", LONG);
    let ep = format!("tcp/127.0.0.1:{}", free_port());
    let out = d.join("out");
    let mut s = serve(&d, "serve", &f, &out, &ep, &["--threads", "1", "--lease-secs", "1"]);
    let mut w = worker(&d, "w", &ep, &["--wait-secs", "600", "--restart-secs", "3"]);
    let t0 = Instant::now();
    while !status(&ep).contains("\"leased\":2") {
        assert!(t0.elapsed() < Duration::from_secs(60), "the worker never held a task");
        std::thread::sleep(Duration::from_millis(5));
    }
    w.signal("-STOP");
    expect_exit(&mut s, &d, "serve", 0, 180);
    w.signal("-CONT");
    let woke = Instant::now();
    expect_exit(&mut w, &d, "w", 0, 60);
    assert!(woke.elapsed() < Duration::from_secs(40), "it waited {:?}", woke.elapsed());
    assert!(text(&d, "w.out").contains("has ended"), "{}", text(&d, "w.out"));
}

/// A worker asking for a sweep the coordinator does not serve is told which one it serves
/// (exit 2); a second coordinator refused on a busy port leaves no output folder behind.
#[test]
fn a_worker_for_another_sweep_and_a_busy_port_are_named() {
    let d = tmp("dist-other-sweep");
    let f = file(&d, "tiny.toml", TINY);
    let ep = format!("tcp/127.0.0.1:{}", free_port());
    // No threads of its own: the sweep waits for workers, so it is still served below.
    let _s = serve(&d, "serve", &f, &d.join("out"), &ep, &[]);
    let mut w = worker(&d, "w", &ep, &["--sweep", "other", "--wait-secs", "600"]);
    let second = d.join("second");
    let o = lbsweep(&["serve", f.to_str().unwrap(), "--out", second.to_str().unwrap(), "--listen", &ep, "--no-plots"]);
    assert_eq!(o.status.code(), Some(2), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(!second.exists(), "the refused coordinator left {} behind", second.display());
    expect_exit(&mut w, &d, "w", 2, 60);
    assert!(text(&d, "w.err").contains("serves sweep \"tiny\", not \"other\""), "{}", text(&d, "w.err"));
}

/// A worker whose arithmetic differs (its exp moved by one ulp, as another maths library
/// would) is refused at its first lease, on both sides, and the sweep finishes on a worker
/// that computes as this host does, with the tables of local mode.
#[test]
fn a_worker_with_other_arithmetic_is_refused_and_the_tables_are_unchanged() {
    let d = tmp("dist-canary");
    let f = file(&d, "tiny.toml", TINY);
    let local = run_local(&d, &f, "local");
    let ep = format!("tcp/127.0.0.1:{}", free_port());
    let out = d.join("out");
    let mut s = serve(&d, "serve", &f, &out, &ep, &[]);
    let mut odd = worker(&d, "odd", &ep, &["--perturb-exp"]);
    expect_exit(&mut odd, &d, "odd", 2, 60);
    assert!(text(&d, "odd.err").contains("different floating-point results"), "{}", text(&d, "odd.err"));
    assert!(journal_records(&out).is_empty() || !out.join("journal").exists(), "no task went to it");
    let mut good = worker(&d, "good", &ep, &[]);
    expect_exit(&mut s, &d, "serve", 0, 120);
    expect_exit(&mut good, &d, "good", 0, 30);
    same_tables(&local, &out);
    assert!(text(&d, "serve.err").contains("different floating-point results"), "{}", text(&d, "serve.err"));
    assert!(text(&d, "serve.out").contains("refused 1 workers whose floating-point results differ"), "{}", text(&d, "serve.out"));
    // Regression, issue 32 §B: the refused worker is not counted as one that computed.
    assert!(text(&d, "serve.out").contains("on 1 worker (1 more refused)"), "{}", text(&d, "serve.out"));
}

/// Regression, issue 32 §B: `inspect` on the folder of a sweep being served that has
/// finished no task says so and names the coordinator, rather than "no journal".
#[test]
fn inspect_names_a_served_sweep_without_a_finished_task() {
    let d = tmp("dist-inspect-served");
    let f = file(&d, "tiny.toml", TINY);
    let ep = format!("tcp/127.0.0.1:{}", free_port());
    let out = d.join("out");
    // No threads of its own and no worker: no task finishes while it is inspected.
    let s = serve(&d, "serve", &f, &out, &ep, &[]);
    let o = lbsweep(&["inspect", out.to_str().unwrap()]);
    let so = String::from_utf8_lossy(&o.stdout);
    assert!(o.status.success(), "exit {:?}: {}", o.status.code(), String::from_utf8_lossy(&o.stderr));
    assert!(so.contains("journal: 0 of 4 tasks finished (no segment yet)"), "{so}");
    assert!(so.contains(&format!("in use by lbsweep pid {}: its sweep is being run or served", s.pid())), "{so}");
}

/// Regression, issue 32 §B: `status --sweep` for a sweep the coordinator does not serve is
/// bad input (2, as the worker's), naming the sweep it serves; the one it serves answers.
#[test]
fn status_for_a_sweep_not_served_exits_2_naming_the_one_served() {
    let d = tmp("dist-status-other");
    let f = file(&d, "tiny.toml", TINY);
    let ep = format!("tcp/127.0.0.1:{}", free_port());
    let _s = serve(&d, "serve", &f, &d.join("out"), &ep, &[]);
    let o = lbsweep(&["status", "--connect", &ep, "--sweep", "other"]);
    assert_eq!(o.status.code(), Some(2), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(
        String::from_utf8_lossy(&o.stderr).contains("serves sweep \"tiny\", not \"other\""),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
    let o = lbsweep(&["status", "--connect", &ep, "--sweep", "tiny"]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(String::from_utf8_lossy(&o.stdout).contains("\"sweep\":\"tiny\""), "{}", String::from_utf8_lossy(&o.stdout));
}

/// Regression, issue 32 §B: an `[orbits]` sweep whose branches fail, served: the summary
/// counts the failed branches the command fails for (it said "0 tasks failed").
#[test]
fn a_served_orbits_sweep_counts_its_failed_branches() {
    let d = tmp("dist-orbits-failed");
    // A state on the fixed point: both directions' first orbits collapse onto it.
    let f = file(
        &d,
        "fail.toml",
        "[orbits]\nmach = { from = 0.31, to = 0.3215 }\nmax_points = 3\nseeds = [{ state = [0, 0, 0, 0, 0, 0, 0, 0, 0, 1, 0, 1, 0, 0, 0, 0], mach = 0.3166 }]\n",
    );
    let ep = format!("tcp/127.0.0.1:{}", free_port());
    let mut s = serve(&d, "serve", &f, &d.join("out"), &ep, &[]);
    let mut w = worker(&d, "w", &ep, &[]);
    expect_exit(&mut s, &d, "serve", 1, 120);
    expect_exit(&mut w, &d, "w", 0, 30);
    let so = text(&d, "serve.out");
    assert_eq!(so.matches(": failed: ").count(), 2, "{so}");
    assert!(so.contains("; 2 branches failed (0 tasks given up after failing on workers)"), "{so}");
    assert!(so.contains("on 1 worker\n"), "{so}");
    assert!(text(&d, "serve.err").contains("2 seeds or branches failed"), "{}", text(&d, "serve.err"));
}
