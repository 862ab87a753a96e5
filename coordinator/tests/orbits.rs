//! `[orbits]` sweeps and `lbsweep orbit` end to end: an orbit seeded from a brute-force
//! run agrees with that run, the tables are the same on one and two threads, the orbit
//! command prints a stable Hopf orbit, bad orbits files exit 2 naming the key, and an
//! interrupted sweep resumes from its journal. (Served to workers: tests/distributed.rs.)

use arrow_array::{Array, BooleanArray, ListArray};

mod common;
use common::{ORBITS_THREE_UNITS, col, deterministic, f64s, lbsweep, ok, read, run_sweep, stderr, strs, tmp, u64s};

/// The upper stall orbit in `quick`'s down chain at M = 0.322: (run id, α max).
fn upper_run(out: &std::path::Path) -> (u64, f64) {
    let b = read(&out.join("runs.parquet"));
    let (ids, mach, dir, amax) = (u64s(&b, "run_id"), f64s(&b, "mach"), strs(&b, "direction"), f64s(&b, "alpha_max_deg"));
    let i = (0..ids.len()).find(|&i| (mach[i] - 0.322).abs() < 1e-9 && dir[i] == "down").expect("the down chain has M = 0.322");
    assert!(amax[i] > 16.0, "the down chain is on the upper orbit at 0.322 (alpha max {})", amax[i]);
    (ids[i].unwrap(), amax[i])
}

#[test]
fn an_orbit_seeded_from_a_run_agrees_with_it_and_the_tables_do_not_depend_on_threads() {
    let dir = tmp("orbits-seeded");
    let (o, quick) = run_sweep(&dir, "quick", &std::fs::read_to_string("../sweeps/quick.toml").unwrap(), &["--no-plots"]);
    ok(&o);
    let (run, amax) = upper_run(&quick);
    let toml = format!(
        "[orbits]\nmach = {{ from = 0.31, to = 0.3225 }}\nmax_points = 4\nseeds = [\"hopf\", {{ sweep = \"{}\", run_id = {run} }}]\n",
        quick.display()
    );
    let (o1, out1) = run_sweep(&dir, "upper1", &toml, &["--threads", "1"]);
    ok(&o1);
    let (o2, out2) = run_sweep(&dir, "upper2", &toml, &["--threads", "2", "--no-plots"]);
    ok(&o2);
    for t in ["orbits.parquet", "bifurcations.parquet"] {
        assert_eq!(
            deterministic(&read(&out1.join(t))),
            deterministic(&read(&out2.join(t))),
            "{t} differs between 1 and 2 threads"
        );
    }
    assert!(out1.join("orbits.png").exists() && out1.join("orbits.svg").exists());
    let b = read(&out1.join("orbits.parquet"));
    let (seed, point, mach) = (u64s(&b, "seed"), u64s(&b, "point"), f64s(&b, "mach"));
    let i = (0..b.num_rows()).find(|&i| seed[i] == Some(1) && point[i] == Some(0)).expect("the run seed's first orbit");
    assert!((mach[i] - 0.322).abs() < 1e-12);
    let a = f64s(&b, "alpha_max_deg")[i];
    assert!((a - amax).abs() < 0.01, "orbit alpha max {a} vs the run's {amax}");
    assert!(col::<BooleanArray>(&b, "stable").value(i), "the attractor's orbit is stable");
    assert!(f64s(&b, "trivial_multiplier_error")[i] < 1e-6);
    // It sheds a vortex: the clock is a coordinate, 17 multipliers; it crosses both
    // x9 surfaces, so it has no x9 grazing margin.
    assert_eq!(col::<ListArray>(&b, "multipliers_re").value(i).len(), 17);
    assert_eq!(u64s(&b, "x9_crossings")[i], Some(4));
    assert!(col::<arrow_array::Float64Array>(&b, "grazing_margin_x9").is_null(i));
    // The Hopf seed's branch never sheds: 16 multipliers.
    let j = (0..b.num_rows()).find(|&i| seed[i] == Some(0)).unwrap();
    assert_eq!(col::<ListArray>(&b, "multipliers_re").value(j).len(), 16);
    // Running the same sweep again into the same folder replaces its own tables.
    let (o3, _) = run_sweep(&dir, "upper1", &toml, &["--threads", "1", "--no-plots"]);
    ok(&o3);
}

#[test]
fn the_orbit_command_prints_the_hopf_orbit() {
    let o = lbsweep(&["orbit", "--mach", "0.317", "--seed", "hopf"]);
    ok(&o);
    let text = String::from_utf8_lossy(&o.stdout);
    assert!(text.contains("stable: yes"), "{text}");
    assert!(text.contains("0 crossings of x9"), "{text}");
    let o = lbsweep(&["orbit", "--mach", "0.317"]);
    assert_eq!(o.status.code(), Some(2), "no start given");
}

#[test]
fn bad_orbits_files_exit_2_naming_the_key() {
    let dir = tmp("orbits-bad");
    let cases = [
        ("[orbits]\nmach = { from = 0.31, to = 0.32 }\n", "orbits: needs a seed"),
        ("[orbits]\nmach = { from = 0.31, to = 0.95 }\nseed = \"hopf\"\n", "orbits.mach"),
        ("[orbits]\nmach = { from = 0.32, to = 0.31 }\nseed = \"hopf\"\n", "must be below"),
        ("[orbits]\nmach = { from = 0.31, to = 0.32 }\nseed = \"hopp\"\n", "unknown seed \"hopp\""),
        ("[orbits]\nmach = { from = 0.31, to = 0.32 }\nseed = { state = [0.1, 0.2], mach = 0.315 }\n", "state has 2 numbers"),
        (
            "[orbits]\nmach = { from = 0.31, to = 0.32 }\nseed = { state = [0,0,0,0,0,0,0,0,0,0.9,0,0.9,0.1,0,0,0], mach = 0.33 }\n",
            "outside the continuation range",
        ),
        ("[orbits]\nmach = { from = 0.31, to = 0.32 }\nseed = { sweep = \"no/such/folder\", run_id = 3 }\n", "does not exist"),
        ("[integrator]\nrtol = 1e-4\n[orbits]\nmach = { from = 0.31, to = 0.32 }\nseed = \"hopf\"\n", "integrator.rtol"),
        ("[run]\ntransient = 10.0\n[orbits]\nmach = { from = 0.31, to = 0.32 }\nseed = \"hopf\"\n", "[run] does not apply"),
        ("[orbits]\nmach = { from = 0.31, to = 0.32 }\nseed = \"hopf\"\n[bifurcation]\nmach = 0.31\n", "exactly one kind"),
    ];
    for (k, (toml, want)) in cases.iter().enumerate() {
        let (o, out) = run_sweep(&dir, &format!("bad{k}"), toml, &[]);
        assert_eq!(o.status.code(), Some(2), "case {k}: {}", stderr(&o));
        assert!(stderr(&o).contains(want), "case {k}: wanted {want:?} in {}", stderr(&o));
        assert!(!out.exists(), "case {k}: nothing is written for a bad file");
    }
    // serve checks the file as run does, before it listens.
    let file = dir.join("bad0.toml");
    std::fs::write(&file, cases[0].0).unwrap();
    let o = lbsweep(&["serve", file.to_str().unwrap(), "--listen", "tcp/127.0.0.1:1"]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains(cases[0].1), "{}", stderr(&o));
}

#[test]
fn an_interrupted_orbits_sweep_resumes_from_its_journal() {
    let dir = tmp("orbits-resume");
    let (o, whole) = run_sweep(&dir, "whole", ORBITS_THREE_UNITS, &["--threads", "1", "--no-plots"]);
    ok(&o);
    // Stopped after one unit, as if killed: the journal keeps it, the rerun computes the rest.
    let (o, part) = run_sweep(&dir, "part", ORBITS_THREE_UNITS, &["--threads", "1", "--no-plots", "--stop-after", "1"]);
    assert!(!o.status.success() && stderr(&o).contains("--stop-after"), "{}", stderr(&o));
    assert!(!part.join("orbits.parquet").exists(), "a stopped sweep writes no tables");
    let (o, _) = run_sweep(&dir, "part", ORBITS_THREE_UNITS, &["--threads", "1", "--no-plots"]);
    ok(&o);
    let text = String::from_utf8_lossy(&o.stdout);
    assert!(text.contains("3 branches before period doublings, one task each; 1 from the journal"), "{text}");
    assert!(text.contains("computed 2 of 3 units"), "{text}");
    for t in ["orbits.parquet", "bifurcations.parquet"] {
        assert_eq!(deterministic(&read(&whole.join(t))), deterministic(&read(&part.join(t))), "{t} differs after the resume");
    }
    assert_eq!(read(&whole.join("orbits.parquet")).num_rows(), 15, "three branches of five orbits");
}
