//! The early exit of basin grids (issue 8 §2) end to end: runs stopped on attractors of the
//! discovery pass's library agree with runs integrated in full, the difference lies on
//! basin boundaries, and the tables still depend on nothing but the sweep file (thread
//! count, a kill during or after the discovery pass).

use std::collections::{BTreeMap, HashMap};
use std::path::{Path, PathBuf};

use arrow_array::{Array, BooleanArray, Float64Array, RecordBatch, StringArray, UInt64Array};

mod common;
use common::{col, ok, read, same_tables, tmp};

fn run(dir: &Path, name: &str, toml: &str, extra: &[&str]) -> (std::process::Output, PathBuf) {
    common::run_sweep(dir, name, toml, &[&["--no-plots"], extra].concat())
}

/// Per grid cell (i, j): (class, attractor id).
fn cells(out: &Path) -> BTreeMap<(u64, u64), (String, Option<u64>)> {
    let b = read(&out.join("basins.parquet"));
    let (i, j) = (col::<UInt64Array>(&b, "i"), col::<UInt64Array>(&b, "j"));
    let (class, id) = (col::<StringArray>(&b, "class"), col::<UInt64Array>(&b, "attractor_id"));
    (0..b.num_rows())
        .map(|k| ((i.value(k), j.value(k)), (class.value(k).to_string(), (!id.is_null(k)).then(|| id.value(k)))))
        .collect()
}

fn sum_u64(b: &RecordBatch, c: &str) -> u64 {
    col::<UInt64Array>(b, c).values().iter().sum()
}

/// The paper's Fig. 4 window at M = 0.3228 (our coexistence of the upper periodic orbit,
/// crossing x9 = ±C_N1, with nonperiodic motion crossing x10 = 0.7 too), 30 × 30.
const GRID: &str = "[run]\ntransient = 3000.0\nrecord = 1500.0\n[basins]\nmach = 0.3228\nx = { component = \"alpha0\", from = 0.1, to = 0.4, points = 30 }\ny = { component = \"xi0\", from = 0.05, to = 0.15, points = 30 }\n";

#[test]
fn early_exit_agrees_with_full_runs_except_on_basin_boundaries() {
    let d = tmp("early-accuracy");
    let (o, early) = run(&d, "early", GRID, &[]);
    ok(&o);
    let (o, full) = run(&d, "full", &format!("{GRID}[classify]\nearly_exit = false\n"), &[]);
    ok(&o);
    let (e, f) = (cells(&early), cells(&full));
    assert_eq!(e.len(), 900);
    // Ids are numbered in order of first appearance, which the discovery pass changes:
    // map each early-exit id to the full-run id most of its cells have.
    let mut votes: HashMap<u64, HashMap<Option<u64>, usize>> = HashMap::new();
    for (k, (_, id)) in &e {
        if let Some(id) = id {
            *votes.entry(*id).or_default().entry(f[k].1).or_default() += 1;
        }
    }
    let map: HashMap<u64, Option<u64>> =
        votes.into_iter().map(|(id, v)| (id, v.into_iter().max_by_key(|x| x.1).unwrap().0)).collect();
    let label = |c: &(String, Option<u64>), mapped: bool| (c.0.clone(), if mapped { c.1.and_then(|i| map[&i]) } else { c.1 });
    let differ: Vec<(u64, u64)> = e.keys().filter(|k| label(&e[k], true) != label(&f[k], false)).copied().collect();
    let agree = 900 - differ.len();
    assert!(agree * 1000 >= 995 * 900, "{agree} of 900 cells agree; differing: {differ:?}");
    // Every cell that differs is a basin-boundary cell of the full runs' map: one of its
    // neighbours ends elsewhere.
    for (i, j) in &differ {
        let here = &f[&(*i, *j)];
        let boundary = (-1i64..=1).flat_map(|di| (-1i64..=1).map(move |dj| (di, dj))).any(|(di, dj)| {
            let n = (*i as i64 + di, *j as i64 + dj);
            n.0 >= 0 && n.1 >= 0 && f.get(&(n.0 as u64, n.1 as u64)).is_some_and(|c| c != here)
        });
        assert!(boundary, "cell ({i}, {j}) differs ({:?} vs {here:?}) inside a basin", e[&(*i, *j)]);
    }
    // Both attractors are found, and most cells stop early, at a fraction of the cost.
    let kinds: std::collections::BTreeSet<&str> = e.values().map(|c| c.0.as_str()).collect();
    assert!(kinds.contains("period_1") && kinds.contains("nonperiodic"), "{kinds:?}");
    let (re, rf) = (read(&early.join("runs.parquet")), read(&full.join("runs.parquet")));
    // Run ids are the cells' places on the grid (j · 30 + i), with the early exit or
    // without: the two tables join on run_id, although the discovery pass comes first in
    // the rows of one.
    let place = |b: &RecordBatch| -> BTreeMap<u64, (u64, u64)> {
        let (id, i, j) = (col::<UInt64Array>(b, "run_id"), col::<UInt64Array>(b, "grid_i"), col::<UInt64Array>(b, "grid_j"));
        (0..b.num_rows()).map(|k| (id.value(k), (i.value(k), j.value(k)))).collect()
    };
    assert_eq!(place(&re), place(&rf));
    assert!(place(&re).iter().all(|(id, (i, j))| *id == j * 30 + i));
    assert_ne!(col::<UInt64Array>(&re, "run_id").value(0), 0, "the first row is a discovery cell");
    let stopped = col::<BooleanArray>(&re, "stopped_early");
    let n_stopped = (0..re.num_rows()).filter(|k| stopped.value(*k)).count();
    assert!(n_stopped > 450, "{n_stopped} of 900 runs stopped early");
    assert_eq!(col::<BooleanArray>(&rf, "stopped_early").true_count(), 0);
    let (stop_s, s_end) = (col::<Float64Array>(&re, "stop_s"), col::<Float64Array>(&re, "s_end"));
    for k in 0..re.num_rows() {
        assert_eq!(stopped.value(k), !stop_s.is_null(k));
        if stopped.value(k) {
            let (a, b) = (stop_s.value(k), s_end.value(k));
            assert!((a - b).abs() <= 1e-9 * b && b < 4500.0, "run {k}: stop_s {a}, s_end {b}");
        }
    }
    let (ce, cf) = (sum_u64(&re, "rhs_evals"), sum_u64(&rf, "rhs_evals"));
    assert!((ce as f64) < 0.7 * cf as f64, "RHS evaluations: {ce} with early exit, {cf} without");
}

/// A small grid whose discovery pass is 16 cells of its own task each.
const SMALL: &str = "[run]\ntransient = 2000.0\nrecord = 800.0\n[basins]\nmach = 0.3228\nx = { from = 0.1, to = 0.4, points = 12 }\ny = { from = 0.05, to = 0.15, points = 8 }\nblock = 8\n[classify]\ndiscovery = 16\n[output]\ntables = [\"runs\", \"maxima\", \"poincare\", \"basins\"]\n";

#[test]
fn early_exit_tables_depend_on_neither_threads_nor_a_kill_in_either_pass() {
    let d = tmp("early-determinism");
    let (o, two) = run(&d, "two", SMALL, &["--threads", "2"]);
    ok(&o);
    assert!(String::from_utf8_lossy(&o.stderr).contains("discovery pass done:"), "{}", common::stderr(&o));
    let runs = read(&two.join("runs.parquet"));
    assert!(col::<BooleanArray>(&runs, "stopped_early").true_count() > 0);
    // 96 cells, stride ceil(sqrt(96 / 16)) = 3: 4 x 3 discovery cells in 12 tasks, then
    // 84 cells in 11 tasks of 8. Stop inside the discovery pass, and after it.
    for (name, stop) in [("killed-discovery", "5"), ("killed-main", "15")] {
        let (o, out) = run(&d, name, SMALL, &["--threads", "1", "--stop-after", stop]);
        assert_eq!(o.status.code(), Some(1), "{}", common::stderr(&o));
        let (o, again) = run(&d, name, SMALL, &["--threads", "1"]);
        ok(&o);
        assert_eq!(out, again);
        same_tables(&two, &out);
    }
}

/// An 8 × 8 grid of fig4-ours's window at M = 0.32305, next to the upper orbit's
/// Neimark–Sacker point (multipliers 0.966 at 120.5°), with the defaults and as its truth
/// (30,000 s runs, no early exit, no extension). Before the approach test and the early
/// exit's convergence test, the defaults called a slow spiral onto the upper orbit
/// `period_3` in the discovery pass and stopped chaotic cells on that "cycle".
const TORUS: &str = "[basins]\nmach = 0.32305\nx = { component = \"alpha0\", from = 0.1, to = 0.4, points = 8 }\ny = { component = \"xi0\", from = 0.05, to = 0.15, points = 8 }\n[output]\ntables = [\"runs\", \"basins\"]\n";

#[test]
fn near_the_torus_point_the_labels_agree_with_30000_s_runs() {
    let d = tmp("early-torus");
    let (o, early) = run(&d, "early", &format!("[run]\ntransient = 3000.0\nrecord = 1500.0\n{TORUS}"), &[]);
    ok(&o);
    let truth = format!("[run]\ntransient = 3000.0\nrecord = 27000.0\n[classify]\nearly_exit = false\nextend_max = 0.0\n{TORUS}");
    let (o, full) = run(&d, "truth", &truth, &[]);
    ok(&o);
    let (e, f) = (cells(&early), cells(&full));
    let class = |m: &BTreeMap<(u64, u64), (String, Option<u64>)>, k: &(u64, u64)| m[k].0.clone();
    let differ: Vec<_> = e.keys().filter(|k| class(&e, k) != class(&f, k)).map(|k| (*k, class(&e, k), class(&f, k))).collect();
    assert!(differ.is_empty(), "cells differing from the truth: {differ:?}");
    let kinds: std::collections::BTreeSet<String> = f.values().map(|c| c.0.clone()).collect();
    assert_eq!(kinds, ["nonperiodic".to_string(), "period_1".to_string()].into(), "both attractors are on the grid");
    assert!(e.values().all(|c| c.0 != "period_3"), "no spiral is a 3-cycle");
}

/// The cells of a 20 × 20 grid of fig4-ours's window at M = 0.3230 that are chaotic over
/// 30,000 s (and 100,000 s) and that the early exit used to stop as the upper orbit, at
/// s ≈ 490–660, while they passed near it (the orbit's multipliers are 0.920 at 120.2°).
const PASSERS_0_3230: [u64; 28] = [
    72, 98, 110, 127, 144, 148, 152, 161, 169, 224, 247, 282, 298, 299, 318, 320, 321, 322, 325, 326, 327, 336, 369, 370, 374,
    375, 376, 390,
];

#[test]
fn chaotic_runs_passing_near_the_weakly_stable_orbit_are_not_stopped_as_it() {
    let d = tmp("early-passers");
    let grid = "[run]\ntransient = 3000.0\nrecord = 1500.0\n[basins]\nmach = 0.3230\nx = { component = \"alpha0\", from = 0.1, to = 0.4, points = 20 }\ny = { component = \"xi0\", from = 0.05, to = 0.15, points = 20 }\n[output]\ntables = [\"runs\", \"basins\"]\n";
    let (o, out) = run(&d, "grid", grid, &[]);
    ok(&o);
    let runs = read(&out.join("runs.parquet"));
    let (id, class) = (col::<UInt64Array>(&runs, "run_id"), col::<StringArray>(&runs, "class"));
    let stopped = col::<BooleanArray>(&runs, "stopped_early");
    let mut periodic = 0;
    for k in 0..runs.num_rows() {
        if PASSERS_0_3230.contains(&id.value(k)) {
            assert_eq!(class.value(k), "nonperiodic", "run {} (stopped early: {})", id.value(k), stopped.value(k));
        } else {
            periodic += usize::from(class.value(k) == "period_1");
        }
    }
    // The upper orbit's basin is still found and most of its cells stop early.
    assert!(periodic > 200, "{periodic} period_1 cells");
}
