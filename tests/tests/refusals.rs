//! An input that cannot give what it asks for is refused when the file is read, naming
//! the key and the reason (docs/architecture.md, "Refused, or told"): sizes from their
//! counts alone, values past their physical range, keys that the kind ignores, and the
//! orbit seeds whose branches would lie elsewhere than the file asks.

use lbsweep::sweep::SweepSpec;
use lbsweep::sweep::orbits::{OrbitsSpec, RunSeed};
use lbsweep::sweep::spec::{RunRef, SpecError};

fn assert_refused(e: SpecError, key: &str, words: &str) {
    assert_eq!(e.key, key, "{e}");
    assert!(e.to_string().contains(words), "{e} should say {words:?}");
}

fn sweep(text: &str) -> SpecError {
    SweepSpec::parse(text, "t.toml").expect_err("refused")
}

fn no_runs(_: &RunRef) -> Result<RunSeed, String> {
    Err("no seed folders here".into())
}

fn orbits(text: &str) -> Result<OrbitsSpec, SpecError> {
    OrbitsSpec::parse(text, "o.toml", &no_runs)
}

const RUN: &str = "[run]\ntransient = 100.0\nrecord = 100.0\n";

#[test]
fn a_huge_map_is_refused_from_its_counts_before_any_point_is_checked() {
    // 10^10 points: checking each would take hours (30,000^2 took 69 s).
    let text = "[map]\nx = { parameter = \"mach\", from = 0.30, to = 0.34, points = 100000 }\n\
                y = { parameter = \"omega_bar\", from = 0.5, to = 1.2, points = 100000 }\n";
    let (tx, rx) = std::sync::mpsc::channel();
    std::thread::spawn(move || tx.send(SweepSpec::parse(text, "t.toml").map(|_| ())).unwrap());
    let got =
        rx.recv_timeout(std::time::Duration::from_secs(20)).expect("refused within seconds, not after checking every point");
    assert_refused(got.expect_err("refused"), "map", "100000 x 100000 points");
}

#[test]
fn map_keys_that_cannot_hold_are_refused() {
    // Two axis values 1e-14 apart round to one (the tables key on 12 decimals).
    let e = sweep(&format!(
        "{RUN}[map]\nx = {{ parameter = \"mach\", from = 0.32, to = 0.32000000000001, points = 2 }}\n\
         y = {{ parameter = \"omega_bar\", from = 0.6, to = 0.8, points = 2 }}\n"
    ));
    assert_refused(e, "map.x", "appears twice");
    let e = sweep(&format!(
        "{RUN}[map]\nx = {{ parameter = \"mach\", from = 0.31, to = 0.32, points = 3 }}\n\
         y = {{ parameter = \"omega_bar\", from = 0.6, to = 0.8, points = 2 }}\ncontinuation = \"x\"\nblock = 4\n"
    ));
    assert_refused(e, "map.block", "one task per line");
}

#[test]
fn a_table_the_kind_never_writes_is_refused() {
    let e = sweep(&format!("{RUN}[bifurcation]\nmach_values = [0.32]\n[output]\ntables = [\"runs\", \"basins\"]\n"));
    assert_refused(e, "output.tables", "basin grids and sampled sweeps only");
    // A basin grid writes it.
    SweepSpec::parse(
        &format!(
            "{RUN}[basins]\nmach = 0.32\nx = {{ from = 0.0, to = 0.1, points = 2 }}\ny = {{ from = 0.0, to = 0.1, points = 2 }}\n[output]\ntables = [\"runs\", \"basins\"]\n"
        ),
        "t.toml",
    )
    .unwrap();
}

#[test]
fn every_parameter_has_a_physical_range() {
    let e = sweep(&format!("{RUN}[bifurcation]\nparameter = \"omega_bar\"\nmach = 0.32\nvalues = [1e308, 0.8]\n"));
    assert_refused(e, "bifurcation.values", "omega_bar = 1e308 must be in [0, 10]");
    for (key, value, words) in [
        ("c_m0", "1e300", "in [-0.5, 0.5]"),
        ("a_h", "1e10", "in [-1, 1]"),
        ("a_h", "-1e10", "in [-1, 1]"),
        ("mu", "1e300", "(0, 1e12]"),
    ] {
        let e = sweep(&format!("[model]\n{key} = {value}\n{RUN}[bifurcation]\nmach_values = [0.32]\n"));
        assert_refused(e, &format!("model.{key}"), words);
    }
    // The paper's values and the shipped ranges stay inside.
    SweepSpec::parse(
        &format!("[model]\nmu = 100.0\na_h = -0.5\nc_m0 = -0.004\n{RUN}[bifurcation]\nmach_values = [0.32]\n"),
        "t.toml",
    )
    .unwrap();
}

#[test]
fn spans_that_hold_nothing_or_never_end_are_refused() {
    let e = sweep("[run]\nrecord = 1e-300\n[bifurcation]\nmach_values = [0.32]\n");
    assert_refused(e, "run.record", ">= 1 s");
    let e = sweep(&format!("{RUN}[classify]\nlyapunov = true\nlyapunov_span = 1e12\n[bifurcation]\nmach_values = [0.32]\n"));
    assert_refused(e, "classify.lyapunov_span", "(0, 1e7]");
    let e = sweep(&format!("{RUN}[classify]\nlyapunov_span = 100.0\n[bifurcation]\nmach_values = [0.32]\n"));
    assert_refused(e, "classify.lyapunov_span", "only with lyapunov = true");
}

const HOPF: &str = "[orbits]\nmach = { from = 0.31, to = 0.32 }\nseed = \"hopf\"\n";

#[test]
fn an_orbits_sweep_checks_its_model_as_every_kind_does() {
    for (model, key, words) in [
        ("mu = -5.0", "model.mu", "mu = -5.0 must be > 0"),
        ("omega_bar = -0.5", "model.omega_bar", ">= 0"),
        ("kappa = 5000.0", "model.kappa", "<= 1000"),
        ("x_alpha = 0.5", "model.x_alpha", "|x_alpha| < r_alpha"),
    ] {
        assert_refused(orbits(&format!("[model]\n{model}\n{HOPF}")).expect_err(model), key, words);
    }
}

#[test]
fn a_hopf_seed_needs_its_hopf_point_in_the_range_and_goes_up() {
    // omega_bar = 1.2 moves the Hopf point to M_H = 0.4048.
    let e = orbits(&format!("[model]\nomega_bar = 1.2\n{HOPF}")).expect_err("outside");
    assert_refused(e, "orbits.seed", "M_H = 0.40");
    assert!(
        orbits(&format!("[model]\nomega_bar = 1.2\n[orbits]\nmach = {{ from = 0.40, to = 0.41 }}\nseed = \"hopf\"\n")).is_ok()
    );
    // kappa = 1: U* = kappa M < 1, the fixed point is stable over all of Table 1.
    let e = orbits(&format!("[model]\nkappa = 1.0\n{HOPF}")).expect_err("no Hopf point");
    assert_refused(e, "orbits.seed", "no Hopf point");
    let e = orbits(&format!("{HOPF}direction = \"down\"\n")).expect_err("down");
    assert_refused(e, "orbits.direction", "goes up its branch");
    assert!(orbits(&format!("{HOPF}direction = \"up\"\n")).is_ok());
}

#[test]
fn orbit_seeds_are_checked_where_they_are_given() {
    let e = orbits("[orbits]\nmach = { from = 0.31, to = 0.32 }\nseeds = [\"hopf\", \"hopf\"]\n").expect_err("twice");
    assert_refused(e, "orbits.seeds", "seed 1 is seed 0 again");
    let e = orbits(&format!("{HOPF}returns = 0\n")).expect_err("returns 0");
    assert_refused(e, "orbits.returns", "returns = 0 is outside 1 ..= 64");
    let state = "[1e5,0,0,0,0,0,0,0,0,0.9,0,0.9,0.1,0,0,0]";
    let e = orbits(&format!("[orbits]\nmach = {{ from = 0.31, to = 0.32 }}\nseed = {{ state = {state}, mach = 0.315 }}\n"))
        .expect_err("x1 too large");
    assert_refused(e, "orbits.seed", "x1: |x1| must be <= 100");
    let state = "[0,0,0,0,0,0,0,0,0,1.5,0,0.9,0.1,0,0,0]";
    let e = orbits(&format!("[orbits]\nmach = {{ from = 0.31, to = 0.32 }}\nseed = {{ state = {state}, mach = 0.315 }}\n"))
        .expect_err("x10 past the chord");
    assert_refused(e, "orbits.seed", "a chord fraction in [0, 1]");
}
