//! Helpers shared by the binary's end-to-end tests: run the real `lbsweep`, make a fresh
//! temporary folder per test, find the records of a journal, and end every process a test
//! starts (also when the test fails).

#![allow(dead_code)]

use std::path::{Path, PathBuf};
use std::process::{Child, Command, Output};

/// Runs the `lbsweep` binary built for these tests.
pub fn lbsweep(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_lbsweep")).args(args).output().expect("run lbsweep")
}

/// A fresh, empty folder named after the test and this process.
pub fn tmp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("lbsweep-test-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// One record of a journal segment: where it is and which task it holds.
#[derive(Debug, Clone)]
pub struct JournalRecord {
    pub segment: PathBuf,
    pub offset: usize,
    pub len: usize,
    pub task: u64,
}

/// The sound records of `out/journal`, in segment and file order.
pub fn journal_records(out: &Path) -> Vec<JournalRecord> {
    let mut segs: Vec<PathBuf> = std::fs::read_dir(out.join("journal"))
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|x| x == "lbj"))
        .collect();
    segs.sort();
    let mut out = Vec::new();
    for s in segs {
        let b = std::fs::read(&s).unwrap();
        let mut pos = 0;
        while let Ok((_, body, used)) = lbsweep::record::parse(&b[pos..]) {
            let r: lbsweep::sweep::TaskResult = lbsweep::codec::decode(body).unwrap();
            out.push(JournalRecord { segment: s.clone(), offset: pos, len: used, task: r.id });
            pos += used;
        }
    }
    out
}

/// A child process that is killed when dropped: a failing test ends what it started.
pub struct Guard(pub Option<Child>);

impl Guard {
    pub fn spawn(cmd: &mut Command) -> Guard {
        Guard(Some(cmd.spawn().expect("spawn")))
    }
    pub fn pid(&self) -> u32 {
        self.0.as_ref().expect("running").id()
    }
    /// Waits for the process to exit within `secs`; kills it and panics if it does not.
    pub fn wait_secs(&mut self, secs: u64) -> std::process::ExitStatus {
        let child = self.0.as_mut().expect("running");
        let until = std::time::Instant::now() + std::time::Duration::from_secs(secs);
        loop {
            if let Some(st) = child.try_wait().expect("try_wait") {
                self.0 = None;
                return st;
            }
            if std::time::Instant::now() > until {
                let _ = child.kill();
                let _ = child.wait();
                self.0 = None;
                panic!("process did not exit within {secs} s");
            }
            std::thread::sleep(std::time::Duration::from_millis(20));
        }
    }
    /// Output of a process started with piped stdout/stderr, after it exits within `secs`.
    pub fn output_secs(mut self, secs: u64) -> Output {
        let st = self.wait_secs_keep(secs);
        let mut child = self.0.take().expect("kept");
        let mut stdout = Vec::new();
        let mut stderr = Vec::new();
        use std::io::Read;
        if let Some(mut o) = child.stdout.take() {
            let _ = o.read_to_end(&mut stdout);
        }
        if let Some(mut e) = child.stderr.take() {
            let _ = e.read_to_end(&mut stderr);
        }
        Output { status: st, stdout, stderr }
    }
    fn wait_secs_keep(&mut self, secs: u64) -> std::process::ExitStatus {
        let child = self.0.as_mut().expect("running");
        let until = std::time::Instant::now() + std::time::Duration::from_secs(secs);
        loop {
            if let Some(st) = child.try_wait().expect("try_wait") {
                return st;
            }
            if std::time::Instant::now() > until {
                let _ = child.kill();
                let _ = child.wait();
                panic!("process did not exit within {secs} s");
            }
            std::thread::sleep(std::time::Duration::from_millis(20));
        }
    }
    /// Sends a signal (kill -9, SIGSTOP, SIGCONT) by its number.
    pub fn signal(&self, sig: &str) {
        let st = Command::new("kill").args([sig, &self.pid().to_string()]).status().expect("kill");
        assert!(st.success(), "kill {sig}");
    }
}

impl Drop for Guard {
    fn drop(&mut self) {
        if let Some(mut c) = self.0.take() {
            let _ = c.kill();
            let _ = c.wait();
        }
    }
}
