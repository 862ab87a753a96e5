//! `lbsweep bench --distributed`: the coordinator's capacity, on loopback. A synthetic
//! sweep of tiny tasks (one run of 1 s of motion each: microseconds of work, so the
//! coordinator, not the integration, is what is measured) is served by `lbsweep serve`
//! to `--workers` worker processes of one thread each, on a port the OS picks; every
//! process is ended when the bench ends, also on failure, and every wait is bounded.
//!
//! Printed, as `name = value` lines: results per second (from the serve's own wall time,
//! which includes the workers connecting, and between its first and last result), the
//! coordinator's CPU time per result (its /proc figures, polled until it exits), results
//! per journal fsync, and the lease service time (p50, p99: arrival of a lease query to
//! its task sent, as the coordinator measures it). `--serve-bin` and `--worker-bin` run
//! another build's binaries (to compare builds in one session: the same sweep, the
//! same machine), whose serve may print fewer figures.

use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

use super::Error;

/// The options of `--distributed`.
pub struct Options {
    pub workers: usize,
    pub tasks: usize,
    pub serve_bin: Option<PathBuf>,
    pub worker_bin: Option<PathBuf>,
}

/// Most worker processes one bench starts.
pub const MAX_WORKERS: usize = 1024;
/// The longest the served sweep may take.
const TIMEOUT: Duration = Duration::from_secs(900);

/// Children killed on drop.
struct Children(Vec<Child>);

impl Drop for Children {
    fn drop(&mut self) {
        for c in &mut self.0 {
            let _ = c.kill();
            let _ = c.wait();
        }
    }
}

/// The synthetic sweep: `tasks` Mach values, fresh, one run each.
fn sweep(tasks: usize) -> String {
    format!(
        "name = \"bench-distributed\"\n[run]\ntransient = 0.0\nrecord = 1.0\n[bifurcation]\nmach = {{ from = 0.31, to = 0.33, points = {tasks} }}\nchunk = 1\n[output]\ntables = [\"runs\"]\nplots = false\n"
    )
}

/// CPU seconds (user + system) of process `pid`, from /proc (Linux's USER_HZ = 100).
fn cpu_s(pid: u32) -> Option<f64> {
    let stat = std::fs::read_to_string(format!("/proc/{pid}/stat")).ok()?;
    let f: Vec<&str> = stat.rsplit_once(')')?.1.split_whitespace().collect();
    Some((f.get(11)?.parse::<f64>().ok()? + f.get(12)?.parse::<f64>().ok()?) / 100.0)
}

/// The number after `key` in `text` (`key 12.5` or `key = 12.5`).
fn figure(text: &str, key: &str) -> Option<f64> {
    let rest = &text[text.find(key)? + key.len()..];
    let t: String = rest.trim_start_matches([' ', '=']).chars().take_while(|c| c.is_ascii_digit() || *c == '.').collect();
    t.parse().ok()
}

fn free_port() -> Result<u16, Error> {
    let l = std::net::TcpListener::bind("127.0.0.1:0").map_err(|e| Error::Internal(format!("no free port: {e}")))?;
    Ok(l.local_addr().map_err(Error::internal)?.port())
}

fn binary(given: &Option<PathBuf>, name: &str) -> Result<PathBuf, Error> {
    let p = match given {
        Some(p) => p.clone(),
        None => std::env::current_exe().map_err(Error::internal)?.with_file_name(name),
    };
    if !p.exists() {
        return Err(Error::Input(format!("{} does not exist (build the workspace: cargo build --release)", p.display())));
    }
    Ok(p)
}

pub fn run(o: &Options) -> Result<(), Error> {
    if !(1..=MAX_WORKERS).contains(&o.workers) {
        return Err(Error::Input(format!("--workers must be between 1 and {MAX_WORKERS} (got {})", o.workers)));
    }
    if !(1..=1_000_000).contains(&o.tasks) {
        return Err(Error::Input(format!("--tasks must be between 1 and 1000000 (got {})", o.tasks)));
    }
    let serve_bin = binary(&o.serve_bin, "lbsweep")?;
    let worker_bin = binary(&o.worker_bin, "lbsweep-worker")?;
    let dir = std::env::temp_dir().join(format!("lbsweep-bench-distributed-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).map_err(|e| Error::io("creating", &dir, e))?;
    let result = measure(o, &serve_bin, &worker_bin, &dir);
    let _ = std::fs::remove_dir_all(&dir);
    result
}

fn measure(o: &Options, serve_bin: &Path, worker_bin: &Path, dir: &Path) -> Result<(), Error> {
    let file = dir.join("sweep.toml");
    std::fs::write(&file, sweep(o.tasks)).map_err(|e| Error::io("writing", &file, e))?;
    let ep = format!("tcp/127.0.0.1:{}", free_port()?);
    let log = dir.join("serve.out");
    let out = std::fs::File::create(&log).map_err(|e| Error::io("creating", &log, e))?;
    let serve = Command::new(serve_bin)
        .arg("serve")
        .arg(&file)
        .arg("--out")
        .arg(dir.join("out"))
        .args(["--listen", &ep, "--no-plots"])
        .stdin(Stdio::null())
        .stdout(out)
        .stderr(Stdio::null())
        .spawn()
        .map_err(|e| Error::Internal(format!("cannot start {}: {e}", serve_bin.display())))?;
    let pid = serve.id();
    let mut children = Children(vec![serve]);
    let t0 = Instant::now();
    while !std::fs::read_to_string(&log).unwrap_or_default().contains("serving on") {
        if t0.elapsed() > Duration::from_secs(30) {
            return Err(Error::Internal("the coordinator did not listen within 30 s".into()));
        }
        std::thread::sleep(Duration::from_millis(10));
    }
    for _ in 0..o.workers {
        let w = Command::new(worker_bin)
            .args(["--connect", &ep, "--threads", "1", "--wait-secs", "30"])
            .stdin(Stdio::null())
            .stdout(Stdio::null())
            .stderr(Stdio::null())
            .spawn()
            .map_err(|e| Error::Internal(format!("cannot start {}: {e}", worker_bin.display())))?;
        children.0.push(w);
    }
    // The coordinator's CPU, polled until it exits (the last reading is within 20 ms of
    // its end, after the tables are written: a little more than the serving costs).
    let mut cpu = 0.0;
    let status = loop {
        if let Some(c) = cpu_s(pid) {
            cpu = c;
        }
        if let Some(st) = children.0[0].try_wait().map_err(Error::internal)? {
            break st;
        }
        if t0.elapsed() > TIMEOUT {
            return Err(Error::Internal(format!("the served sweep did not finish within {} s", TIMEOUT.as_secs())));
        }
        std::thread::sleep(Duration::from_millis(20));
    };
    let text = std::fs::read_to_string(&log).unwrap_or_default();
    if !status.success() {
        return Err(Error::Internal(format!("the coordinator failed ({status}):\n{text}")));
    }
    let wall =
        figure(&text, "wall_s").ok_or_else(|| Error::Internal(format!("no wall_s in the coordinator's output:\n{text}")))?;
    crate::outln!(
        "{} tasks of one tiny run each, served to {} worker processes of one thread on loopback ({})",
        o.tasks,
        o.workers,
        serve_bin.display()
    );
    let n = o.tasks as f64;
    crate::outln!("distributed_results_per_s = {:.0}", n / wall);
    if let Some(line) = text.lines().find(|l| l.starts_with("coordinator:")) {
        crate::outln!("{line}");
        let between = line.split(", ").find(|p| p.contains("results/s between")).and_then(|p| figure(p, ""));
        if let Some(r) = between {
            crate::outln!("results_per_s_first_to_last = {r:.0}");
        }
        if let Some(v) = figure(line, "(") {
            crate::outln!("results_per_fsync = {v:.1}");
        }
        if let Some(v) = figure(line, "p99") {
            crate::outln!("lease_p99_us = {v:.0}");
        }
        if let Some(v) = figure(line, "p50") {
            crate::outln!("lease_p50_us = {v:.0}");
        }
    }
    crate::outln!("coordinator_cpu_us_per_result = {:.0}", cpu / n * 1e6);
    crate::outln!("wall_s = {wall:.3}");
    Ok(())
}
