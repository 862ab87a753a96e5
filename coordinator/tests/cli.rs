//! The real `lbsweep` binary, end to end: outputs are written and readable, the
//! interface lines scripts depend on are printed, and bad input exits 2 with one line.

use std::fs::File;
use std::path::Path;

use parquet::file::reader::{FileReader, SerializedFileReader};

mod common;
use common::{lbsweep, tmp};

fn columns_and_rows(path: &Path) -> (Vec<String>, i64, Vec<(String, String)>) {
    let r = SerializedFileReader::new(File::open(path).unwrap()).unwrap();
    let meta = r.metadata().file_metadata();
    let cols = meta.schema_descr().columns().iter().map(|c| c.name().to_string()).collect();
    let kv = meta
        .key_value_metadata()
        .map(|v| v.iter().map(|k| (k.key.clone(), k.value.clone().unwrap_or_default())).collect())
        .unwrap_or_default();
    (cols, meta.num_rows(), kv)
}

#[test]
fn simulate_writes_tables_and_figures() {
    let out = tmp("sim");
    let o = lbsweep(&[
        "simulate",
        "--mach",
        "0.325",
        "--alpha0",
        "0.3",
        "--xi0",
        "0.1",
        "--span",
        "300",
        "--sample-every",
        "1",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let (cols, rows, kv) = columns_and_rows(&out.join("trajectory.parquet"));
    let mut want = vec!["s".to_string()];
    want.extend((1..=16).map(|i| format!("x{i}")));
    want.extend(["c_n", "c_m", "c_l", "c_d", "tau_v", "mode", "row_kind"].map(String::from));
    for w in &want {
        assert!(cols.contains(w), "column {w} missing from {cols:?}");
    }
    assert!(rows > 300, "{rows} rows (steps, events and 300 samples)");
    assert!(kv.iter().any(|(k, _)| k == "model_fingerprint") && kv.iter().any(|(k, _)| k == "lbsweep_version"));
    let (ecols, erows, _) = columns_and_rows(&out.join("events.parquet"));
    for w in ["s", "guard", "direction", "x9", "x10", "tau_v"] {
        assert!(ecols.contains(&w.to_string()), "events column {w} missing");
    }
    assert!(erows > 20, "{erows} events");
    for f in ["alpha.png", "alpha.svg", "phase_x9_x10.png", "phase_x9_x10.svg"] {
        assert!(std::fs::metadata(out.join(f)).map(|m| m.len() > 1000).unwrap_or(false), "{f}");
    }
    let text = String::from_utf8_lossy(&o.stdout);
    assert!(text.contains("rhs_evals") && text.contains("events"), "{text}");
    // The plain formulation records no events.
    let out2 = tmp("sim-plain");
    let o = lbsweep(&[
        "simulate",
        "--mach",
        "0.32",
        "--alpha0",
        "0.1",
        "--xi0",
        "0",
        "--span",
        "50",
        "--no-events",
        "--no-plots",
        "--out",
        out2.to_str().unwrap(),
    ]);
    assert!(o.status.success());
    assert_eq!(columns_and_rows(&out2.join("events.parquet")).1, 0);
    let _ = std::fs::remove_dir_all(&out);
    let _ = std::fs::remove_dir_all(&out2);
}

#[test]
fn calibrate_and_stability_print_their_interface_lines() {
    let o = lbsweep(&["calibrate"]);
    assert!(o.status.success());
    let text = String::from_utf8_lossy(&o.stdout);
    let last = text.lines().last().unwrap();
    let k: f64 = last.strip_prefix("kappa = ").expect(last).parse().unwrap();
    assert!((k - lbsweep::model::KAPPA_DEFAULT).abs() < 1e-9 * k, "{k}");
    let o = lbsweep(&["stability", "--mach", "0.313"]);
    assert!(o.status.success());
    let text = String::from_utf8_lossy(&o.stdout);
    let v: f64 = text.lines().last().unwrap().strip_prefix("max_real_part = ").unwrap().parse().unwrap();
    assert!(v > 0.0, "unstable above the Hopf point: {v}");
}

#[test]
fn bad_input_exits_2_with_one_clear_line() {
    let cases: [(&[&str], &str); 7] = [
        (&["simulate", "--mach", "0.9", "--alpha0", "0.1", "--xi0", "0", "--span", "10"], "Mach"),
        (&["simulate", "--mach", "0.31", "--alpha0", "nan", "--xi0", "0", "--span", "10"], "not finite"),
        (&["simulate", "--mach", "0.31", "--alpha0", "0.1", "--xi0", "0", "--span", "-5"], "span"),
        (&["simulate", "--mach", "0.31", "--alpha0", "0.1", "--xi0", "0", "--span", "10", "--rtol", "0"], "rtol"),
        (&["simulate", "--mach", "0.31", "--alpha0", "0.1", "--xi0", "0", "--span", "10", "--x-alpha", "0.6"], "mass matrix"),
        (&["stability", "--mach", "0.2"], "Mach"),
        (&["simulate", "--mach", "0.31"], "required"),
    ];
    for (args, needle) in cases {
        let o = lbsweep(args);
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {err}");
        assert!(err.contains(needle), "{args:?}: expected {needle:?} in {err}");
        assert_eq!(err.trim().lines().count(), 1, "{args:?}: one line, got {err}");
    }
}

#[test]
fn help_explains_every_simulate_option() {
    let o = lbsweep(&["simulate", "--help"]);
    assert!(o.status.success());
    let text = String::from_utf8_lossy(&o.stdout);
    for opt in [
        "--mach",
        "--alpha0",
        "--xi0",
        "--alpha-dot0",
        "--xi-dot0",
        "--span",
        "--span-seconds",
        "--no-events",
        "--rtol",
        "--atol",
        "--out",
        "--sample-every",
        "--kappa",
        "--forced-pitch",
        "--aero",
    ] {
        assert!(text.contains(opt), "{opt} missing from --help");
    }
}

#[test]
fn a_zero_absolute_tolerance_is_one_line_and_writes_nothing() {
    let out = tmp("atol0").join("out");
    let o = lbsweep(&[
        "simulate",
        "--mach",
        "0.31",
        "--alpha0",
        "0.1",
        "--xi0",
        "0",
        "--span",
        "10",
        "--atol",
        "0",
        "--out",
        out.to_str().unwrap(),
    ]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(err.contains("atol"), "{err}");
    assert_eq!(err.trim().lines().count(), 1, "one line: {err}");
    assert!(!out.exists(), "nothing written");
}
