//! The one-trajectory commands refuse up front what would grow without bound (exit 2, at
//! once), and a table read as another sweep's input is checked against the checksum
//! recorded when lbsweep wrote it.

use std::time::{Duration, Instant};

mod common;
use common::{lbsweep, ok, run_sweep, stderr, tmp};

/// Runs `lbsweep ARGS` and asserts it is refused as bad input within a few seconds.
fn refused_at_once(args: &[&str], words: &str) {
    let t0 = Instant::now();
    let o = lbsweep(args);
    assert_eq!(o.status.code(), Some(2), "{args:?}: {}", stderr(&o));
    assert!(stderr(&o).contains(words), "{args:?}: {}", stderr(&o));
    assert!(t0.elapsed() < Duration::from_secs(10), "{args:?} took {:?}", t0.elapsed());
}

#[test]
fn simulate_and_bench_refuse_unbounded_work() {
    let d = tmp("limits-simulate");
    let out = d.join("sim");
    let o = out.to_str().unwrap();
    let sim = ["simulate", "--mach", "0.3228", "--alpha0", "0.1", "--xi0", "0", "--out", o];
    refused_at_once(&[&sim[..], &["--span", "1e12"]].concat(), "rows in memory");
    refused_at_once(&[&sim[..], &["--span", "100", "--sample-every", "1e-300"]].concat(), "rows in memory");
    refused_at_once(
        &[&sim[..], &["--span-seconds", "1e15", "--sound-speed", "340", "--semichord", "0.5", "--omega-alpha", "100"]].concat(),
        "rows in memory",
    );
    refused_at_once(
        &[&sim[..], &["--span-seconds", "10", "--sound-speed", "340", "--semichord", "0", "--omega-alpha", "100"]].concat(),
        "--semichord must be finite and > 0",
    );
    assert!(!out.exists(), "bad input writes nothing");
    std::fs::write(d.join("a_file"), b"x").unwrap();
    let file = d.join("a_file");
    refused_at_once(
        &["simulate", "--mach", "0.3228", "--alpha0", "0.1", "--xi0", "0", "--span", "10", "--out", file.to_str().unwrap()],
        "is a file",
    );
    refused_at_once(&["bench", "--span", "1e12"], "--span must be");
    refused_at_once(&["bench", "--repeat", "0"], "--repeat must be");
    refused_at_once(&["bench", "--rhs-evals", "0"], "--rhs-evals must be");
    refused_at_once(&["stability", "--mach", "0.32", "--kappa", "1e300"], "kappa");
    // A thread count no machine needs.
    let (o, _) = run_sweep(&d, "t", "[bifurcation]\nmach_values = [0.32]\n", &["--threads", "100000"]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains("--threads must be between 1 and"), "{}", stderr(&o));
}

#[test]
fn a_damaged_table_is_refused_as_a_base() {
    let d = tmp("limits-checksum");
    let (o, src) = run_sweep(
        &d,
        "src",
        "[run]\ntransient = 300.0\nrecord = 200.0\n[bifurcation]\nmach_values = [0.32, 0.322]\n",
        &["--no-plots"],
    );
    ok(&o);
    let basins = format!(
        "[run]\ntransient = 100.0\nrecord = 100.0\n[basins]\nmach = 0.32\nbase = {{ sweep = {:?}, run_id = 0 }}\nx = {{ component = \"x9\", from = 0.0, to = 0.1, points = 2 }}\ny = {{ from = 0.0, to = 0.1, points = 2 }}\n[classify]\nearly_exit = false\n",
        src.to_str().unwrap()
    );
    let (o, _) = run_sweep(&d, "ok", &basins, &["--no-plots"]);
    ok(&o);
    // One bit flipped in the middle of the table (its data pages).
    let t = src.join("runs.parquet");
    let mut bytes = std::fs::read(&t).unwrap();
    let mid = bytes.len() / 2;
    bytes[mid] ^= 0x10;
    std::fs::write(&t, &bytes).unwrap();
    let (o, out) = run_sweep(&d, "bad", &basins, &["--no-plots"]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains("is not the table lbsweep wrote"), "{}", stderr(&o));
    assert!(!out.join("runs.parquet").exists());
}
