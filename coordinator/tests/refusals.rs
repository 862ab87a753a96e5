//! Orbits never answer a question other than the one asked: a bad `[orbits]` model exits
//! 2 before anything is written, a branch stops at the end of its range, a seed asked for
//! k returns whose orbit closes sooner is reported at its least period, and `lbsweep
//! orbit` has the caps of the sweep file.

mod common;
use common::{f64s, lbsweep, ok, read, run_sweep, stderr, tmp, u64s};

#[test]
fn a_bad_orbits_model_exits_2_and_writes_nothing() {
    let dir = tmp("refusals-model");
    for (k, model) in ["mu = -5.0", "omega_bar = -0.5", "kappa = 5000.0", "x_alpha = 0.6"].iter().enumerate() {
        let toml = format!("[model]\n{model}\n[orbits]\nmach = {{ from = 0.31, to = 0.32 }}\nseed = \"hopf\"\n");
        let (o, out) = run_sweep(&dir, &format!("m{k}"), &toml, &[]);
        assert_eq!(o.status.code(), Some(2), "{model}: {}", stderr(&o));
        let key = model.split(' ').next().unwrap();
        assert!(stderr(&o).contains(&format!("model.{key}")), "{model}: {}", stderr(&o));
        assert!(!out.exists(), "{model}: nothing is written");
    }
}

#[test]
fn a_branch_ends_at_the_end_of_its_range_and_a_seed_is_reported_at_its_least_period() {
    let dir = tmp("refusals-orbits");
    // The Hopf branch rises from M_H = 0.3107 and leaves the range at 0.3108; asked for
    // 2 returns, its orbits are of period 1 (the same point after one return).
    let toml = "[orbits]\nmach = { from = 0.31, to = 0.3108 }\nseed = \"hopf\"\nreturns = 2\nmax_points = 40\n";
    let (o, out) = run_sweep(&dir, "hopf2", toml, &["--no-plots"]);
    ok(&o);
    let text = String::from_utf8_lossy(&o.stdout);
    assert!(text.contains("asked for returns = 2, but its orbit closes after 1 return"), "{text}");
    let b = read(&out.join("orbits.parquet"));
    let mach = f64s(&b, "mach");
    assert!(mach.iter().all(|m| (0.31..=0.3108).contains(m)), "every orbit inside the range: {mach:?}");
    let last = mach.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    assert!((last - 0.3108).abs() < 1e-12, "the branch ends at the end of the range, not past it: {last}");
    assert!(u64s(&b, "returns").iter().all(|r| *r == Some(1)), "reported at its least period");
}

#[test]
fn the_orbit_command_has_the_caps_of_the_sweep_file() {
    let hopf = ["orbit", "--mach", "0.317", "--seed", "hopf"];
    for (extra, words) in [
        (&["--returns", "0"][..], "--returns: returns = 0 is outside 1 ..= 64"),
        (&["--returns", "1000"], "--returns: returns = 1000 is outside 1 ..= 64"),
        (&["--transient", "1e12"], "--transient must be between 0 and 1e7"),
        (&["--tau-v", "nan"], "--tau-v: tau_v must be finite"),
        (&["--tau-v", "-5"], "--tau-v: tau_v must be finite and >= 0"),
    ] {
        let args: Vec<&str> = hopf.iter().chain(extra).copied().collect();
        let o = lbsweep(&args);
        assert_eq!(o.status.code(), Some(2), "{extra:?}: {}", stderr(&o));
        assert!(stderr(&o).contains(words), "{extra:?}: {}", stderr(&o));
    }
    let o = lbsweep(&["orbit", "--mach", "0.317", "--state", "1e5,0,0,0,0,0,0,0,0,0.9,0,0.9,0.1,0,0,0"]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains("--state x1: |x1| must be <= 100"), "{}", stderr(&o));
    // The Hopf orbit asked for with two returns is the period-1 orbit, and says so.
    let o = lbsweep(&["orbit", "--mach", "0.317", "--seed", "hopf", "--returns", "2"]);
    ok(&o);
    let text = String::from_utf8_lossy(&o.stdout);
    assert!(text.contains("--returns 2 was asked for, but this orbit closes after 1 return"), "{text}");
    assert!(text.contains("(1 return to the section"), "{text}");
}
