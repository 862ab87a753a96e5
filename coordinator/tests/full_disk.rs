//! A full disk ends a sweep with a clear error instead of a hang, and loses nothing: the
//! output folder lives on a real 200 kB tmpfs (mounted by the test as root; skipped
//! otherwise), `run --threads 2` and `serve --threads 1` must exit 1 within a bound naming
//! the folder and the cause, and the journal left behind resumes to the tables of an
//! undisturbed run once there is space.

use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};

mod common;
use common::{Guard, free_port, lbsweep, ok, same_tables, tmp};

/// 160 runs whose journal (events kept) needs well over 200 kB.
const SWEEP: &str = "[run]\ntransient = 200.0\nrecord = 300.0\n[bifurcation]\nmach = { from = 0.315, to = 0.325, points = 40 }\nseeds = [{ alpha0 = 0.05 }, { alpha0 = 0.1 }, { alpha0 = 0.2 }, { alpha0 = 0.3 }]\nchunk = 1\n[output]\ntables = [\"runs\", \"maxima\", \"poincare\", \"events\"]\n";

/// A tmpfs of `size` mounted at a fresh folder, unmounted when dropped (also when the
/// test fails). None when this process may not mount (not root, or no mount permission).
struct Tmpfs(PathBuf);

impl Tmpfs {
    fn mount(at: PathBuf, size: &str) -> Option<Tmpfs> {
        std::fs::create_dir_all(&at).unwrap();
        let st = Command::new("mount")
            .args(["-t", "tmpfs", "-o", &format!("size={size}"), "tmpfs", at.to_str().unwrap()])
            .stderr(Stdio::null())
            .status()
            .ok()?;
        st.success().then_some(Tmpfs(at))
    }
}

impl Drop for Tmpfs {
    fn drop(&mut self) {
        let _ = Command::new("umount").arg("-l").arg(&self.0).status();
    }
}

fn is_root() -> bool {
    Command::new("id").arg("-u").output().map(|o| String::from_utf8_lossy(&o.stdout).trim() == "0").unwrap_or(false)
}

/// Runs `lbsweep ARGS` with its output in files; it must exit within `secs`.
fn bounded(dir: &Path, name: &str, args: &[&str], secs: u64) -> (Option<i32>, String) {
    let err = dir.join(format!("{name}.err"));
    let mut g = Guard::spawn(
        Command::new(env!("CARGO_BIN_EXE_lbsweep")).args(args).stdout(Stdio::null()).stderr(std::fs::File::create(&err).unwrap()),
    );
    let st = g.wait_secs(secs);
    (st.code(), std::fs::read_to_string(&err).unwrap_or_default())
}

#[test]
fn a_full_disk_ends_the_sweep_with_the_cause_and_the_journal_resumes() {
    if !is_root() {
        eprintln!("skipped: mounting a tmpfs needs root");
        return;
    }
    let d = tmp("full-disk");
    let sweep = d.join("s.toml");
    std::fs::write(&sweep, SWEEP).unwrap();
    let Some(disk) = Tmpfs::mount(d.join("disk"), "200k") else {
        eprintln!("skipped: this machine refused to mount a tmpfs");
        return;
    };
    let s = sweep.to_str().unwrap();

    // Local threads.
    let out = disk.0.join("run");
    let (code, err) = bounded(&d, "run", &["run", s, "--out", out.to_str().unwrap(), "--threads", "2", "--no-plots"], 300);
    assert_eq!(code, Some(1), "a full disk is an internal failure: {err}");
    assert!(err.contains("No space left on device"), "the cause is named: {err}");
    assert!(err.contains(out.to_str().unwrap()), "the folder is named: {err}");
    assert!(err.contains("run the same command again"), "the way out is named: {err}");

    // The journal so far, moved to a disk with space, resumes to the tables of a clean run.
    let moved = d.join("moved");
    let st = Command::new("cp").args(["-a", out.to_str().unwrap(), moved.to_str().unwrap()]).status().unwrap();
    assert!(st.success());
    std::fs::remove_dir_all(&out).unwrap();
    let o = lbsweep(&["run", s, "--out", moved.to_str().unwrap(), "--threads", "2", "--no-plots"]);
    ok(&o);
    let clean = d.join("clean");
    ok(&lbsweep(&["run", s, "--out", clean.to_str().unwrap(), "--threads", "2", "--no-plots"]));
    same_tables(&clean, &moved);

    // A coordinator computing on a thread of its own.
    let out = disk.0.join("serve");
    let ep = format!("tcp/127.0.0.1:{}", free_port());
    let (code, err) =
        bounded(&d, "serve", &["serve", s, "--out", out.to_str().unwrap(), "--threads", "1", "--listen", &ep, "--no-plots"], 300);
    assert_eq!(code, Some(1), "{err}");
    assert!(err.contains("No space left on device") && err.contains(out.to_str().unwrap()), "{err}");
}
