//! `lbsweep run` end to end on small sweeps: the physics the diagrams must show (fixed
//! point → Hopf → growing cycle; hysteresis between up and down continuation; coexisting
//! attractors in a basin grid), and the machinery (resume after a kill, thread-count
//! independence, refusal of a foreign journal, malformed files that write nothing).

use std::path::{Path, PathBuf};
use std::process::Output;

use arrow_array::{Array, RecordBatch};

mod common;
use common::{deterministic, f64s, journal_records, lbsweep, ok, read, strs, tmp, u64s as ids};

/// Runs a sweep without figures (see [`common::run_sweep`]).
fn run_sweep(dir: &Path, name: &str, toml: &str, extra: &[&str]) -> (Output, PathBuf) {
    common::run_sweep(dir, name, toml, &[&["--no-plots"], extra].concat())
}

#[test]
fn bifurcation_shows_fixed_point_then_a_growing_cycle() {
    let d = tmp("hopf");
    let (o, out) = run_sweep(
        &d,
        "hopf",
        "[run]\ntransient = 20000.0\nrecord = 1000.0\n[bifurcation]\nmach_values = [0.306, 0.313, 0.316, 0.319]\nseeds = [{ alpha0 = 0.002 }]\ncontinuation = \"up\"\n",
        &[],
    );
    ok(&o);
    let r = read(&out.join("runs.parquet"));
    let (class, amp, mach) = (strs(&r, "class"), f64s(&r, "amplitude_deg"), f64s(&r, "mach"));
    assert_eq!(mach, vec![0.306, 0.313, 0.316, 0.319]);
    assert_eq!(class[0], "fixed_point", "below the Hopf point at 0.3107: {class:?} {amp:?}");
    assert!(class[1..].iter().all(|c| c == "period_1"), "periodic above it: {class:?}");
    assert!(amp[1] < amp[2] && amp[2] < amp[3], "amplitude grows with M: {amp:?}");
    assert!(f64s(&r, "x9_crossings_per_cycle").iter().all(|x| x.is_nan() || *x == 0.0), "the Hopf branch meets no discontinuity");
    let m = read(&out.join("maxima.parquet"));
    assert!(m.num_rows() > 30, "{} maxima", m.num_rows());
}

#[test]
fn continuation_up_and_down_find_different_attractors() {
    // Our model's hysteresis interval (the paper's 0.31615–0.31670 counterpart): the Hopf
    // branch (no crossing) going up, the upper branch crossing x9 = ±C_N1 going down.
    let d = tmp("hyst");
    let (o, out) = run_sweep(
        &d,
        "hyst",
        "[run]\ntransient = 3000.0\nrecord = 1000.0\n[bifurcation]\nmach = { from = 0.3205, to = 0.3220, points = 4 }\nseeds = [{ alpha0 = 0.05 }]\ncontinuation = \"both\"\n",
        &[],
    );
    ok(&o);
    let r = read(&out.join("runs.parquet"));
    let (mach, dir, ty) = (f64s(&r, "mach"), strs(&r, "direction"), strs(&r, "attractor_type"));
    let at =
        |m: f64, d: &str| (0..mach.len()).find(|&i| (mach[i] - m).abs() < 1e-9 && dir[i] == d).map(|i| ty[i].clone()).unwrap();
    assert_eq!(at(0.3210, "up"), "period_1, no crossing", "{ty:?}");
    assert_eq!(at(0.3210, "down"), "period_1, crosses x9=±CN1", "{ty:?}");
    // Outside the interval both directions agree.
    assert_eq!(at(0.3220, "up"), at(0.3220, "down"));
}

#[test]
fn basins_show_two_coexisting_attractors() {
    // At M = 0.3228 the upper periodic branch coexists with nonperiodic motion crossing
    // x10 = 0.7 too (cf. the paper's Fig. 4 at M = 0.3171).
    let d = tmp("basins");
    let (o, out) = run_sweep(
        &d,
        "basins",
        "[run]\ntransient = 3000.0\nrecord = 1500.0\n[basins]\nmach = 0.3228\nx = { from = 0.1, to = 0.4, points = 4 }\ny = { from = 0.05, to = 0.15, points = 3 }\nblock = 5\n",
        &[],
    );
    ok(&o);
    let b = read(&out.join("basins.parquet"));
    assert_eq!(b.num_rows(), 12);
    let att: std::collections::BTreeSet<u64> = ids(&b, "attractor_id").into_iter().flatten().collect();
    let types: std::collections::BTreeSet<String> = strs(&b, "attractor_type").into_iter().collect();
    assert!(att.len() >= 2, "attractor ids {att:?}, types {types:?}");
    assert!(types.contains("period_1, crosses x9=±CN1"), "{types:?}");
    assert!(types.iter().any(|t| t.starts_with("nonperiodic") && t.contains("x10=0.7")), "{types:?}");
    let x = f64s(&b, "alpha0");
    assert!((x[0] - 0.1).abs() < 1e-12 && (x[3] - 0.4).abs() < 1e-12);
}

const SMALL: &str = "[run]\ntransient = 500.0\nrecord = 300.0\n[bifurcation]\nmach = { from = 0.315, to = 0.325, points = 12 }\nseeds = [{ alpha0 = 0.05 }, { alpha0 = 0.3, xi0 = 0.1 }]\nchunk = 2\n[output]\ntables = [\"runs\", \"maxima\", \"poincare\", \"events\"]\n";

#[test]
fn resume_after_a_kill_gives_the_same_tables() {
    let d = tmp("resume");
    let (o, full) = run_sweep(&d, "full", SMALL, &[]);
    ok(&o);
    let file = d.join("killed.toml");
    std::fs::write(&file, SMALL).unwrap();
    let out = d.join("out-killed");
    let args = ["run", file.to_str().unwrap(), "--out", out.to_str().unwrap(), "--no-plots", "--threads", "1"];
    let o = lbsweep(&[&args[..], &["--stop-after", "2"]].concat());
    assert_eq!(o.status.code(), Some(1), "the hook stops the run: {}", String::from_utf8_lossy(&o.stderr));
    assert!(!out.join("runs.parquet").exists(), "no tables before the sweep is complete");
    assert_eq!(journal_records(&out).len(), 2);
    let o = lbsweep(&args);
    ok(&o);
    assert!(String::from_utf8_lossy(&o.stdout).contains("(2 tasks from the journal)"), "{}", String::from_utf8_lossy(&o.stdout));
    for t in ["runs", "maxima", "poincare", "events"] {
        let (a, b) = (read(&full.join(format!("{t}.parquet"))), read(&out.join(format!("{t}.parquet"))));
        assert_eq!(deterministic(&a), deterministic(&b), "{t} differs after resume");
    }
}

#[test]
fn thread_count_does_not_change_the_tables() {
    let d = tmp("threads");
    let (o1, a) = run_sweep(&d, "one", SMALL, &["--threads", "1"]);
    let (o2, b) = run_sweep(&d, "two", SMALL, &["--threads", "2"]);
    ok(&o1);
    ok(&o2);
    for t in ["runs", "maxima", "poincare", "events"] {
        assert_eq!(
            deterministic(&read(&a.join(format!("{t}.parquet")))),
            deterministic(&read(&b.join(format!("{t}.parquet")))),
            "{t}"
        );
    }
}

#[test]
fn a_different_sweep_in_the_same_folder_is_refused_unless_forced() {
    let d = tmp("foreign");
    let (o, out) = run_sweep(&d, "a", SMALL, &[]);
    ok(&o);
    let other = SMALL.replace("points = 12", "points = 3");
    let file = d.join("b.toml");
    std::fs::write(&file, &other).unwrap();
    let args = ["run", file.to_str().unwrap(), "--out", out.to_str().unwrap(), "--no-plots"];
    let o = lbsweep(&args);
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("different sweep"), "{}", String::from_utf8_lossy(&o.stderr));
    assert_eq!(read(&out.join("runs.parquet")).num_rows(), 24, "the earlier results are untouched");
    ok(&lbsweep(&[&args[..], &["--force"]].concat()));
    assert_eq!(read(&out.join("runs.parquet")).num_rows(), 6);
}

#[test]
fn malformed_sweep_files_give_a_clear_error_and_write_nothing() {
    let d = tmp("bad");
    let cases: [(&str, &str, &str); 16] = [
        ("syntax", "[bifurcation\nmach_values = [0.31]\n", ":1"),
        ("unknown-key", "[bifurcation]\nmach_values = [0.31]\nmachs = 3\n", "unknown field `machs`"),
        ("wrong-type", "[run]\ntransient = \"long\"\n[bifurcation]\nmach_values = [0.31]\n", ":2"),
        (
            "empty-range",
            "[bifurcation]\nmach = { from = 0.31, to = 0.32, points = 0 }\n",
            "bifurcation.mach: points must be >= 1",
        ),
        ("reversed-range", "[bifurcation]\nmach = { from = 0.32, to = 0.31, points = 5 }\n", "must be greater than from"),
        (
            "mach-outside-table",
            "[basins]\nmach = 0.95\nx = { from = 0.1, to = 0.4, points = 3 }\ny = { from = 0.0, to = 0.1, points = 3 }\n",
            ":2: basins.mach: Mach number 0.95",
        ),
        ("no-kind", "[run]\ntransient = 10.0\n", "exactly one of"),
        ("bad-tolerance", "[integrator]\nrtol = -1e-8\n[bifurcation]\nmach_values = [0.31]\n", "integrator.rtol"),
        ("singular-structure", "[model]\nx_alpha = 0.6\n[bifurcation]\nmach_values = [0.31]\n", "mass matrix"),
        ("empty-list", "[bifurcation]\nmach_values = []\n", "the list is empty"),
        ("zero-atol", "[integrator]\natol = 0.0\n[bifurcation]\nmach_values = [0.31]\n", ":2: integrator.atol: "),
        (
            "zero-run-atol",
            "[[runs]]\nmach = 0.31\n[[runs]]\nmach = 0.31\n[[runs]]\nmach = 0.31\natol = 0.0\n",
            ":7: runs[2].atol: ",
        ),
        ("run-without-mach", "[[runs]]\nlabel = \"a\"\n", ":1: runs[0]: missing field `mach`"),
        ("unclosed-header", "[run]\nrecord = 500.0\n[bifurcation\nmach_values = [0.31]\n", ":3: bifurcation: "),
        ("endless-record", "[run]\nrecord = 1e15\n[bifurcation]\nmach_values = [0.31]\n", ":2: run.record: "),
        ("bad-label", "[[runs]]\nmach = 0.31\nlabel = \"..\"\n", ":3: runs[0].label: "),
    ];
    for (name, toml, needle) in cases {
        let (o, out) = run_sweep(&d, name, toml, &[]);
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{name}: {err}");
        assert!(err.contains(needle), "{name}: expected {needle:?} in {err}");
        assert!(err.contains(&format!("{name}.toml")), "{name}: the file is named in {err}");
        assert_eq!(err.trim().lines().count(), 1, "{name}: one line: {err}");
        assert!(!out.exists(), "{name}: nothing written");
    }
}

#[test]
fn plot_inspect_and_a_corrupt_journal_file() {
    let d = tmp("tools");
    let (o, out) = run_sweep(&d, "tools", SMALL, &[]);
    ok(&o);
    // The runs table carries the documented columns (sweeps/README.md).
    let r = read(&out.join("runs.parquet"));
    let names: Vec<String> = r.schema().fields().iter().map(|f| f.name().clone()).collect();
    for c in [
        "run_id",
        "mach",
        "seed",
        "direction",
        "start",
        "alpha0",
        "xi0",
        "formulation",
        "rtol",
        "class",
        "attractor_id",
        "attractor_type",
        "period_k",
        "period_s",
        "amplitude_deg",
        "x9_crossings_per_cycle",
        "x10_crossings_per_cycle",
        "lyapunov",
        "linear_margin",
        "steps",
        "rejected",
        "rhs_evals",
        "events",
        "wall_time_s",
        "status",
        "x16",
    ] {
        assert!(names.iter().any(|n| n == c), "runs.parquet lacks {c}: {names:?}");
    }
    assert_eq!(r.num_rows(), 24);
    // plot draws the figures from the tables (the run itself had --no-plots).
    assert!(!out.join("bifurcation.png").exists());
    let o = lbsweep(&["plot", out.to_str().unwrap()]);
    ok(&o);
    assert!(out.join("bifurcation.png").exists() && out.join("bifurcation.svg").exists());
    // inspect lists every table with its row count and provenance.
    let o = lbsweep(&["inspect", out.to_str().unwrap()]);
    ok(&o);
    let text = String::from_utf8_lossy(&o.stdout);
    for needle in [
        "runs.parquet (24 rows)",
        "maxima.parquet",
        "meta model_fingerprint",
        "meta sweep_name = tools",
        "journal: 6 of 6 tasks finished",
    ] {
        assert!(text.contains(needle), "inspect output lacks {needle:?}:\n{text}");
    }
    // A corrupt journal record is reported and its task recomputed; the tables come out the same.
    let before = deterministic(&r);
    let rec = journal_records(&out).into_iter().find(|r| r.task == 3).unwrap();
    let mut bytes = std::fs::read(&rec.segment).unwrap();
    bytes[rec.offset + rec.len / 2] ^= 0x10;
    std::fs::write(&rec.segment, &bytes).unwrap();
    let file = d.join("tools.toml");
    let o = lbsweep(&["run", file.to_str().unwrap(), "--out", out.to_str().unwrap(), "--no-plots"]);
    ok(&o);
    assert!(String::from_utf8_lossy(&o.stderr).contains("checksum mismatch"), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(String::from_utf8_lossy(&o.stdout).contains("(5 tasks from the journal)"));
    assert_eq!(deterministic(&read(&out.join("runs.parquet"))), before);
    // plot on a folder that is not a sweep output is an input error.
    let o = lbsweep(&["plot", d.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(2));
}

#[test]
fn a_list_sweep_compares_runs_and_draws_phase_plots() {
    let d = tmp("list");
    let toml = "[run]\ntransient = 500.0\nrecord = 300.0\n[list]\nreference = \"ref\"\ncost_base = \"ev\"\n\
                [[runs]]\nlabel = \"ref\"\nmach = 0.3235\nalpha0 = 0.3\nxi0 = 0.1\nrtol = 1e-12\n\
                [[runs]]\nlabel = \"ev\"\nmach = 0.3235\nalpha0 = 0.3\nxi0 = 0.1\ntrajectory = true\n\
                [[runs]]\nlabel = \"plain\"\nmach = 0.3235\nalpha0 = 0.3\nxi0 = 0.1\nevents = false\n";
    let file = d.join("list.toml");
    std::fs::write(&file, toml).unwrap();
    let out = d.join("out");
    ok(&lbsweep(&["run", file.to_str().unwrap(), "--out", out.to_str().unwrap()]));
    let r = read(&out.join("runs.parquet"));
    let (err, rhs) = (f64s(&r, "error_vs_reference"), f64s(&r, "rhs_ratio"));
    assert_eq!(err[0], 0.0);
    assert!(err[1] > 0.0 && err[2] > err[1], "plain at 1e-8 is further from the reference than events: {err:?}");
    assert_eq!(rhs[1], 1.0);
    assert!(rhs[0] > 2.0, "the tight reference costs more: {rhs:?}");
    assert_eq!(strs(&r, "formulation"), vec!["events", "events", "plain"]);
    let t = read(&out.join("trajectories.parquet"));
    assert!(t.num_rows() > 100 && ids(&t, "run_id").iter().all(|i| *i == Some(1)), "only the run that asked for it");
    for f in ["phase_ev.png", "phase_ev.svg", "alpha_ev.png", "poincare.png"] {
        assert!(out.join(f).exists(), "{f}");
    }
}

#[test]
fn force_replaces_every_file_of_the_old_sweep() {
    let d = tmp("force");
    let basins = "[run]\ntransient = 200.0\nrecord = 200.0\n[basins]\nmach = 0.32\nx = { from = 0.1, to = 0.2, points = 2 }\ny = { from = 0.0, to = 0.1, points = 2 }\nblock = 1\n";
    let (o, out) = run_sweep(&d, "k", basins, &[]);
    ok(&o);
    assert!(out.join("basins.parquet").exists() && out.join("fractions.parquet").exists());
    // A record cut short is dropped and its task recomputed.
    let last = journal_records(&out).pop().unwrap();
    let bytes = std::fs::read(&last.segment).unwrap();
    std::fs::write(&last.segment, &bytes[..last.offset + last.len - 3]).unwrap();
    let o = lbsweep(&["run", d.join("k.toml").to_str().unwrap(), "--out", out.to_str().unwrap(), "--no-plots"]);
    ok(&o);
    assert!(String::from_utf8_lossy(&o.stderr).contains("not a whole record"), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(String::from_utf8_lossy(&o.stdout).contains("(3 tasks from the journal)"));
    let file = d.join("k2.toml");
    std::fs::write(&file, SMALL).unwrap();
    let args = ["run", file.to_str().unwrap(), "--out", out.to_str().unwrap()];
    assert_eq!(lbsweep(&args).status.code(), Some(2), "a bifurcation into a basins folder is refused");
    ok(&lbsweep(&[&args[..], &["--force"]].concat()));
    for old in ["basins.parquet", "fractions.parquet", "boundary.parquet", "uncertainty.parquet", "basins.png"] {
        assert!(!out.join(old).exists(), "nothing of the old sweep remains: {old}");
    }
    assert!(out.join("bifurcation.png").exists() && out.join("runs.parquet").exists());
}

#[test]
fn an_endless_or_binary_sweep_file_is_refused_without_filling_memory() {
    let d = tmp("devzero");
    let out = d.join("out");
    let o = lbsweep(&["run", "/dev/zero", "--out", out.to_str().unwrap()]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(err.contains("/dev/zero: larger than 4 MiB"), "{err}");
    assert_eq!(err.trim().lines().count(), 1, "{err}");
    let file = d.join("bin.toml");
    std::fs::write(&file, b"[bifurcation]\nmach_values = [0.31]\n\xff\n").unwrap();
    let o = lbsweep(&["run", file.to_str().unwrap(), "--out", out.to_str().unwrap()]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(err.contains("bin.toml:3: not UTF-8"), "{err}");
    assert!(!out.exists(), "nothing written");
}

#[test]
fn a_failed_run_is_failed_with_nulls_and_a_nonzero_exit() {
    // A step limit the integrator cannot advance with: the state stays finite and bounded,
    // so the run is a failure of the integration, not a divergence.
    let d = tmp("failed");
    let toml =
        "[integrator]\nmax_step = 1e-17\n[run]\ntransient = 10.0\nrecord = 10.0\n[bifurcation]\nmach_values = [0.31, 0.32]\n";
    let (o, out) = run_sweep(&d, "failed", toml, &[]);
    assert_eq!(o.status.code(), Some(1), "failed runs make the command fail: {}", String::from_utf8_lossy(&o.stderr));
    let r = read(&out.join("runs.parquet"));
    assert!(strs(&r, "status").iter().all(|s| s.starts_with("failed: step size")), "{:?}", strs(&r, "status"));
    assert!(strs(&r, "class").iter().all(|c| c == "failed"));
    for c in ["amplitude_deg", "alpha_max_deg", "alpha_min_deg", "x1", "x13", "x16"] {
        let field = r.schema().field_with_name(c).unwrap().clone();
        assert!(field.is_nullable(), "{c} is nullable");
        assert_eq!(r.column_by_name(c).unwrap().null_count(), 2, "{c}: null, not NaN");
    }
    assert!(f64s(&r, "mach").iter().all(|m| m.is_finite()));
}

#[test]
fn distinct_labels_draw_distinct_figures() {
    let d = tmp("labels");
    let labels = ["M0.320", "M0.325", "a/b", "a_b"];
    let mut toml = String::from("[run]\ntransient = 10.0\nrecord = 30.0\n");
    for l in labels {
        toml += &format!("[[runs]]\nlabel = \"{l}\"\nmach = 0.32\nalpha0 = 0.1\ntrajectory = true\n");
    }
    let file = d.join("labels.toml");
    std::fs::write(&file, toml).unwrap();
    let out = d.join("out");
    let o = lbsweep(&["run", file.to_str().unwrap(), "--out", out.to_str().unwrap()]);
    ok(&o);
    let phase: std::collections::BTreeSet<String> = std::fs::read_dir(&out)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .filter(|n| n.starts_with("phase_") && n.ends_with(".png"))
        .collect();
    assert_eq!(phase.len(), labels.len(), "one phase plot per label: {phase:?}");
    assert!(phase.contains("phase_M0.320.png") && phase.contains("phase_a%2Fb.png"), "{phase:?}");
    let summary = String::from_utf8_lossy(&o.stdout);
    for l in ["phase_M0.320", "phase_M0.325", "phase_a%2Fb", "phase_a_b"] {
        assert!(summary.contains(l), "{l} listed in {summary}");
    }
}

/// A PNG that ends with its IEND chunk (not truncated).
fn png_complete(p: &Path) -> bool {
    let b = std::fs::read(p).unwrap();
    b.len() > 12 && b[b.len() - 12..] == [0, 0, 0, 0, b'I', b'E', b'N', b'D', 0xAE, 0x42, 0x60, 0x82]
}

#[test]
fn a_full_disk_while_drawing_keeps_the_old_figures_and_fails() {
    let d = tmp("fulldisk");
    let basins = "[run]\ntransient = 100.0\nrecord = 100.0\n[basins]\nmach = 0.32\nx = { from = 0.1, to = 0.2, points = 2 }\ny = { from = 0.0, to = 0.1, points = 2 }\n";
    let file = d.join("b.toml");
    std::fs::write(&file, basins).unwrap();
    let out = d.join("out");
    ok(&lbsweep(&["run", file.to_str().unwrap(), "--out", out.to_str().unwrap()]));
    let before = std::fs::read(out.join("basins.png")).unwrap();
    assert!(png_complete(&out.join("basins.png")));
    // Every write to the figure's temporary fails with ENOSPC, as on a full disk.
    for tmp in [".basins.tmp.png", ".basins.tmp.svg"] {
        std::os::unix::fs::symlink("/dev/full", out.join(tmp)).unwrap();
        let o = lbsweep(&["plot", out.to_str().unwrap()]);
        assert!(!o.status.success(), "{tmp}: a failed figure fails the command");
        let err = String::from_utf8_lossy(&o.stderr);
        assert!(err.contains("basins."), "{tmp}: the figure is named: {err}");
        assert_eq!(std::fs::read(out.join("basins.png")).unwrap(), before, "{tmp}: the old figure is intact");
        assert!(png_complete(&out.join("basins.png")));
        assert!(std::fs::symlink_metadata(out.join(tmp)).is_err(), "{tmp}: no temporary is left");
    }
    ok(&lbsweep(&["plot", out.to_str().unwrap()]));
    let names: Vec<String> =
        std::fs::read_dir(&out).unwrap().map(|e| e.unwrap().file_name().to_string_lossy().into_owned()).collect();
    assert!(!names.iter().any(|n| n.contains(".tmp")), "{names:?}");
}

/// The outcome of each row of a basins table: its attractor id, or its class without one.
fn outcomes(b: &RecordBatch) -> Vec<String> {
    ids(b, "attractor_id").iter().zip(strs(b, "class")).map(|(id, c)| id.map_or(c, |id| format!("attractor {id}"))).collect()
}

#[test]
fn basin_sweeps_write_fractions_and_boundary_measures() {
    // The coexistence grid at M = 0.3228 (two attractors), 8 x 6, boxes of 2 x 2 cells.
    let d = tmp("measures");
    let toml = "[run]\ntransient = 3000.0\nrecord = 1500.0\n[basins]\nmach = 0.3228\nx = { from = 0.1, to = 0.4, points = 8 }\ny = { from = 0.05, to = 0.15, points = 6 }\n[output]\nentropy_box = 2\n";
    let (o, out) = run_sweep(&d, "measures", toml, &[]);
    ok(&o);
    let stdout = String::from_utf8_lossy(&o.stdout).into_owned();
    assert!(
        stdout.contains("basin fractions at M = 0.3228: attractor") && stdout.contains("basin boundary at M = 0.3228"),
        "{stdout}"
    );
    assert!(stdout.contains("fractions.parquet, boundary.parquet, uncertainty.parquet"), "{stdout}");
    let b = read(&out.join("basins.parquet"));
    assert!(f64s(&b, "mach").iter().all(|m| *m == 0.3228), "the mach column");
    let outcome = outcomes(&b);
    let f = read(&out.join("fractions.parquet"));
    let (fid, fty, cells, frac, se) =
        (ids(&f, "attractor_id"), strs(&f, "attractor_type"), ids(&f, "cells"), f64s(&f, "fraction"), f64s(&f, "std_error"));
    assert!(fid.iter().flatten().count() >= 2, "two attractors: {fid:?} {fty:?}");
    for r in 0..f.num_rows() {
        let key = fid[r].map_or(fty[r].clone(), |id| format!("attractor {id}"));
        let n = outcome.iter().filter(|o| **o == key).count() as u64;
        assert_eq!(cells[r], Some(n), "{key}: the cells of basins.parquet");
        let p = n as f64 / 48.0;
        assert!((frac[r] - p).abs() < 1e-15 && (se[r] - (p * (1.0 - p) / 48.0).sqrt()).abs() < 1e-15, "{key}");
    }
    assert_eq!(cells.iter().flatten().sum::<u64>(), 48);
    assert!((frac.iter().sum::<f64>() - 1.0).abs() < 1e-12);
    // The boundary fraction, recounted here from the grid of outcomes.
    let (gi, gj) = (ids(&b, "i"), ids(&b, "j"));
    let mut grid = vec![String::new(); 48];
    for r in 0..48 {
        grid[gj[r].unwrap() as usize * 8 + gi[r].unwrap() as usize] = outcome[r].clone();
    }
    let at = |i: i64, j: i64| if (0..8).contains(&i) && (0..6).contains(&j) { Some(&grid[(j * 8 + i) as usize]) } else { None };
    let edge = (0..8i64)
        .flat_map(|i| (0..6i64).map(move |j| (i, j)))
        .filter(|&(i, j)| {
            [(1, 0), (-1, 0), (0, 1), (0, -1)].iter().any(|(di, dj)| at(i + di, j + dj).is_some_and(|o| o != at(i, j).unwrap()))
        })
        .count();
    let bd = read(&out.join("boundary.parquet"));
    assert_eq!(bd.num_rows(), 1);
    assert_eq!((ids(&bd, "nx"), ids(&bd, "ny"), ids(&bd, "cells")), (vec![Some(8)], vec![Some(6)], vec![Some(48)]));
    assert!(edge > 0, "the two basins meet in the window");
    assert_eq!(f64s(&bd, "boundary_fraction"), vec![edge as f64 / 48.0]);
    assert_eq!((ids(&bd, "entropy_box"), ids(&bd, "boxes")), (vec![Some(2)], vec![Some(12)]));
    let (sb, sbb) = (f64s(&bd, "basin_entropy")[0], f64s(&bd, "boundary_basin_entropy")[0]);
    let labels = f.num_rows() as f64;
    assert!(sb > 0.0 && sb <= sbb && sbb <= labels.ln().min(4f64.ln()) + 1e-12, "S_b {sb}, S_bb {sbb}");
    let fractal =
        bd.column_by_name("fractal_by_log2").unwrap().as_any().downcast_ref::<arrow_array::BooleanArray>().unwrap().value(0);
    assert_eq!(fractal, sbb > 2f64.ln());
    // 6 cells a side allow separation 1 only: no exponent, the curve has one row.
    assert!(f64s(&bd, "uncertainty_exponent")[0].is_nan());
    let u = read(&out.join("uncertainty.parquet"));
    assert_eq!((ids(&u, "separation"), ids(&u, "cells")), (vec![Some(1)], vec![Some(48)]));
    let fu = f64s(&u, "fraction")[0];
    assert!(fu > 0.0 && fu <= f64s(&bd, "boundary_fraction")[0], "an uncertain cell at k = 1 is a boundary cell: {fu}");

    // Another box size for the same plan: recomputed from the journal, nothing integrated.
    let file = d.join("measures.toml");
    std::fs::write(&file, toml.replace("entropy_box = 2", "entropy_box = 3")).unwrap();
    let o = lbsweep(&["run", file.to_str().unwrap(), "--out", out.to_str().unwrap(), "--no-plots"]);
    ok(&o);
    assert!(String::from_utf8_lossy(&o.stdout).contains("computed 0 runs"), "{}", String::from_utf8_lossy(&o.stdout));
    let bd = read(&out.join("boundary.parquet"));
    assert_eq!((ids(&bd, "entropy_box"), ids(&bd, "boxes")), (vec![Some(3)], vec![Some(4)]));
}

#[test]
fn a_basin_grid_inside_one_basin_has_no_boundary() {
    // M = 0.3228, the corner of fig4-ours's window below ξ0 = 0.09, far from the tongues
    // of nonperiodic motion: every initial condition reaches the upper periodic branch.
    let d = tmp("onebasin");
    let toml = "[run]\ntransient = 3000.0\nrecord = 1500.0\n[basins]\nmach = 0.3228\nx = { from = 0.1, to = 0.2, points = 5 }\ny = { from = 0.05, to = 0.07, points = 5 }\n[output]\ntables = [\"runs\", \"basins\"]\n";
    let (o, out) = run_sweep(&d, "onebasin", toml, &[]);
    ok(&o);
    let f = read(&out.join("fractions.parquet"));
    assert_eq!(f.num_rows(), 1, "one outcome: {:?} {:?}", ids(&f, "attractor_id"), strs(&f, "attractor_type"));
    assert_eq!(
        (ids(&f, "attractor_id"), strs(&f, "attractor_type")),
        (vec![Some(0)], vec!["period_1, crosses x9=±CN1".to_string()])
    );
    assert_eq!((ids(&f, "cells"), f64s(&f, "fraction"), f64s(&f, "std_error")), (vec![Some(25)], vec![1.0], vec![0.0]));
    let bd = read(&out.join("boundary.parquet"));
    assert_eq!((f64s(&bd, "boundary_fraction"), f64s(&bd, "basin_entropy")), (vec![0.0], vec![0.0]), "S_b = 0 inside one basin");
    assert_eq!((ids(&bd, "boxes"), ids(&bd, "boundary_boxes")), (vec![Some(1)], vec![Some(0)]));
    assert!(f64s(&bd, "boundary_basin_entropy")[0].is_nan() && f64s(&bd, "uncertainty_exponent")[0].is_nan(), "null");
}
