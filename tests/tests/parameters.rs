//! Any parameter as a sweep axis, and two-parameter maps, against the sweeps that fix the
//! parameter in `[model]`: a run at a parameter value of a sweep over it is the run of a
//! sweep file that sets the value once (bit for bit), and a map's line continued along
//! Mach is the bifurcation sweep continued up in Mach at that line's value. The Hopf curve
//! agrees with the linearisation on both sides of every point it reports.

use lbsweep::analysis::stability::{first_hopf, linearise};
use lbsweep::model::{ModelOptions, Parameter, with_overrides};
use lbsweep::sweep::{Plan, RunResult, SweepSpec, execute};

/// Every run of a sweep file, in run-id order, without what measures the machine.
fn runs(toml: &str) -> Vec<RunResult> {
    let plan = Plan::new(&SweepSpec::parse(toml, "t.toml").unwrap_or_else(|e| panic!("{e}\n{toml}")));
    let mut out: Vec<RunResult> = plan.tasks.iter().flat_map(|t| execute(t).runs).collect();
    out.sort_by_key(|r| r.run_id);
    for r in &mut out {
        r.wall_s = 0.0;
        r.run_id = 0;
    }
    out
}

const RUN: &str = "[run]\ntransient = 150.0\nrecord = 150.0\n";

/// Two values of every parameter other than Mach, each a sound section.
const VALUES: [(&str, [f64; 2]); 9] = [
    ("kappa", [11.0, 12.5]),
    ("c_m0", [-0.004, 0.002]),
    ("mu", [80.0, 120.0]),
    ("x_alpha", [0.2, 0.3]),
    ("a_h", [-0.6, -0.4]),
    ("r_alpha", [0.45, 0.6]),
    ("omega_bar", [0.7, 0.9]),
    ("zeta_alpha", [0.0, 0.01]),
    ("zeta_xi", [0.0, 0.02]),
];

#[test]
fn a_sweep_over_any_parameter_gives_the_runs_of_that_parameter_fixed_in_model() {
    for (name, values) in VALUES {
        let swept = runs(&format!(
            "{RUN}[bifurcation]\nparameter = \"{name}\"\nmach = 0.3228\nvalues = [{}, {}]\nseeds = [{{ alpha0 = 0.1 }}]\n",
            values[0], values[1]
        ));
        assert_eq!(swept.len(), 2);
        for (k, v) in values.iter().enumerate() {
            let fixed = runs(&format!(
                "[model]\n{name} = {v}\n{RUN}[bifurcation]\nmach_values = [0.3228]\nseeds = [{{ alpha0 = 0.1 }}]\n"
            ));
            assert_eq!(swept[k], fixed[0], "{name} = {v}");
        }
        // The parameter matters: the two values give different motions.
        assert_ne!(swept[0].final_state, swept[1].final_state, "{name}");
    }
}

#[test]
fn a_map_line_continued_in_mach_is_the_bifurcation_sweep_continued_up() {
    let machs = "from = 0.318, to = 0.324, points = 4";
    let map = runs(&format!(
        "{RUN}[map]\nx = {{ parameter = \"mach\", {machs} }}\ny = {{ parameter = \"omega_bar\", from = 0.7, to = 0.8, points = 2 }}\ncontinuation = \"x\"\nseed = {{ alpha0 = 0.1 }}\n"
    ));
    for (j, w) in [0.7, 0.8].iter().enumerate() {
        let line = runs(&format!(
            "[model]\nomega_bar = {w}\n{RUN}[bifurcation]\nmach = {{ {machs} }}\nseeds = [{{ alpha0 = 0.1 }}]\ncontinuation = \"up\"\n"
        ));
        assert_eq!(&map[4 * j..4 * j + 4], &line[..], "omega_bar = {w}");
    }
    // A fresh map starts every point from the seed: its points are fresh runs.
    let fresh = runs(&format!(
        "{RUN}[map]\nx = {{ parameter = \"zeta_alpha\", from = 0.0, to = 0.01, points = 2 }}\ny = {{ parameter = \"mu\", from = 90.0, to = 110.0, points = 2 }}\nmach = 0.3228\nblock = 3\n"
    ));
    let one = runs(&format!("[model]\nzeta_alpha = 0.01\nmu = 110.0\n{RUN}[bifurcation]\nmach_values = [0.3228]\n"));
    assert_eq!(fresh[3], one[0], "point (1, 1) of the map");
}

#[test]
fn the_hopf_curve_agrees_with_the_linearisation_on_both_sides() {
    let mut found = 0;
    for w in [0.6, 0.7, 0.8, 0.9, 1.0, 1.1] {
        let o = with_overrides(&ModelOptions::default(), &[(Parameter::OmegaBar, w)]);
        let Some((m, freq)) = first_hopf(&o).unwrap().crossing else { continue };
        found += 1;
        let below = linearise(m - 1e-6, &o).unwrap();
        let above = linearise(m + 1e-6, &o).unwrap();
        assert!(below.max_real_part < 0.0 && above.max_real_part > 0.0, "omega_bar = {w}: M_H = {m}");
        // The critical pair is the oscillation about to grow.
        assert!((above.eigenvalues[0].1.abs() - freq).abs() < 1e-4, "omega_bar = {w}");
        assert!(freq > 0.0);
    }
    assert!(found >= 5, "{found} crossings");
    // At the paper's section, the curve passes through the calibration point of κ [D3].
    let (m, _) = first_hopf(&ModelOptions::default()).unwrap().crossing.unwrap();
    assert!((m - lbsweep::model::MACH_HOPF).abs() < 1e-6, "M_H = {m}");
}

/// The error of a sweep file that must be refused: (line, key, message).
fn refused(toml: &str) -> (Option<usize>, String, String) {
    let e = SweepSpec::parse(toml, "f.toml").expect_err(toml);
    (e.line, e.key, e.message)
}

#[test]
fn bad_parameter_axes_are_refused_naming_the_key() {
    let bif = |body: &str| format!("[bifurcation]\n{body}\n");
    let cases: Vec<(String, usize, &str, &str)> = vec![
        (bif("parameter = \"omega\"\nmach = 0.32\nvalues = [0.7]"), 2, "bifurcation.parameter", "\"omega\" is not one of"),
        (
            bif("parameter = \"mu\"\nmach = 0.32\nrange = { from = -10.0, to = 10.0, points = 3 }"),
            4,
            "bifurcation.range",
            "mu = -10",
        ),
        (bif("parameter = \"zeta_alpha\"\nmach = 0.32\nvalues = [0.0, -0.01]"), 4, "bifurcation.values", "zeta_alpha"),
        (bif("parameter = \"x_alpha\"\nmach = 0.32\nvalues = [0.25, 0.5]"), 4, "bifurcation.values", "|x_alpha| < r_alpha"),
        (bif("parameter = \"kappa\"\nmach = 0.32\nvalues = [0.0]"), 4, "bifurcation.values", "kappa"),
        (bif("parameter = \"omega_bar\"\nmach = 0.32\nvalues = [0.7, 0.7]"), 4, "bifurcation.values", "appears twice"),
        (bif("parameter = \"omega_bar\"\nmach = 0.9\nvalues = [0.7]"), 3, "bifurcation.mach", "outside Table 1"),
        (
            bif("parameter = \"omega_bar\"\nmach = { from = 0.31, to = 0.32, points = 3 }\nvalues = [0.7]"),
            3,
            "bifurcation.mach",
            "one Mach number",
        ),
        (bif("parameter = \"omega_bar\"\nvalues = [0.7]"), 1, "bifurcation", "give mach = M"),
        (bif("parameter = \"omega_bar\"\nmach = 0.32"), 2, "bifurcation.parameter", "range = { from, to, points } or values"),
        (bif("mach = 0.32\nvalues = [0.7]"), 3, "bifurcation.values", "another parameter"),
        (
            format!("[classify]\nearly_exit = true\n{}", bif("parameter = \"mu\"\nmach = 0.32\nvalues = [90.0]")),
            2,
            "classify.early_exit",
            "per Mach number",
        ),
    ];
    let map = |body: &str| format!("[map]\n{body}\n");
    let mx = "x = { parameter = \"mach\", from = 0.31, to = 0.32, points = 3 }";
    let map_cases: Vec<(String, usize, &str, &str)> = vec![
        (
            map(&format!("{mx}\ny = {{ parameter = \"mach\", from = 0.31, to = 0.32, points = 3 }}")),
            3,
            "map.y.parameter",
            "both axes",
        ),
        (map(&format!("{mx}\ny = {{ parameter = \"mu\", from = 0.0, to = 100.0, points = 3 }}")), 3, "map.y", "mu = 0"),
        (
            map(&format!("{mx}\ny = {{ parameter = \"omega_bar\", from = 0.5, to = 1.0, points = 3 }}\nmach = 0.32")),
            4,
            "map.mach",
            "remove mach",
        ),
        (
            map(
                "x = { parameter = \"mu\", from = 50.0, to = 100.0, points = 3 }\ny = { parameter = \"omega_bar\", from = 0.5, to = 1.0, points = 3 }",
            ),
            1,
            "map",
            "give the Mach number",
        ),
        (
            map(
                "x = { parameter = \"mach\", from = 0.2, to = 0.32, points = 3 }\ny = { parameter = \"mu\", from = 50.0, to = 100.0, points = 3 }",
            ),
            2,
            "map.x",
            "outside Table 1",
        ),
        // Only the pair is at fault: x_alpha = 0.45 and r_alpha = 0.4 make the mass matrix singular.
        (
            map(
                "x = { parameter = \"x_alpha\", from = 0.1, to = 0.45, points = 2 }\ny = { parameter = \"r_alpha\", from = 0.4, to = 0.5, points = 2 }\nmach = 0.32",
            ),
            1,
            "map",
            "|x_alpha| < r_alpha",
        ),
        (
            map(&format!("{mx}\ny = {{ parameter = \"mu\", from = 50.0, to = 100.0, points = 3 }}\ncontinuation = \"z\"")),
            4,
            "map.continuation",
            "\"none\", \"x\", \"y\"",
        ),
        (
            map(&format!("{mx}\ny = {{ parameter = \"mu\", from = 50.0, to = 100.0, points = 3 }}\nbase = \"steady\"")),
            4,
            "map.base",
            "differs at every point",
        ),
        (
            map(&format!(
                "{mx}\ny = {{ parameter = \"mu\", from = 50.0, to = 100.0, points = 3 }}\nbase = {{ x9 = 0.1 }}\ncontinuation = \"x\""
            )),
            4,
            "map.base",
            "give seed, not base",
        ),
        (
            map(&format!("{mx}\ny = {{ parameter = \"mu\", from = 50.0, to = 100.0, points = 3 }}\nblock = 0")),
            4,
            "map.block",
            ">= 1",
        ),
    ];
    for (toml, line, key, why) in cases.into_iter().chain(map_cases) {
        let (l, k, m) = refused(&toml);
        assert_eq!((l, k.as_str()), (Some(line), key), "{toml}\n{m}");
        assert!(m.contains(why), "{toml}\n{m}");
    }
}

#[test]
fn a_map_plans_one_run_per_point_with_its_parameters() {
    let s = SweepSpec::parse(
        "[map]\nx = { parameter = \"zeta_alpha\", from = 0.0, to = 0.02, points = 3 }\ny = { parameter = \"mach\", from = 0.31, to = 0.32, points = 2 }\nseed = { alpha0 = 0.2 }\n",
        "f.toml",
    )
    .unwrap();
    assert_eq!(s.run_count(), 6);
    let plan = Plan::new(&s);
    let mut runs: Vec<_> = plan.tasks.iter().flat_map(|t| t.runs.iter()).collect();
    runs.sort_by_key(|r| r.run_id);
    let got: Vec<(u32, u32, f64, f64)> = runs
        .iter()
        .map(|r| {
            let (i, j) = r.meta.grid.unwrap();
            (i, j, r.mach, r.value(Parameter::ZetaAlpha).unwrap())
        })
        .collect();
    assert_eq!(
        got,
        vec![
            (0, 0, 0.31, 0.0),
            (1, 0, 0.31, 0.01),
            (2, 0, 0.31, 0.02),
            (0, 1, 0.32, 0.0),
            (1, 1, 0.32, 0.01),
            (2, 1, 0.32, 0.02)
        ]
    );
    // Continued along y: one chain per column, each from the seed.
    let s = SweepSpec::parse(
        "[map]\nx = { parameter = \"zeta_alpha\", from = 0.0, to = 0.02, points = 3 }\ny = { parameter = \"mach\", from = 0.31, to = 0.32, points = 2 }\ncontinuation = \"y\"\n",
        "f.toml",
    )
    .unwrap();
    let plan = Plan::new(&s);
    assert_eq!(plan.tasks.len(), 3);
    assert!(plan.tasks.iter().all(|t| t.runs.len() == 2 && t.runs[0].meta.grid.unwrap().0 == t.runs[1].meta.grid.unwrap().0));
}

#[test]
fn the_paper_sections_line_of_a_map_shows_the_sequence_of_its_bifurcation_diagram() {
    // The line omega_bar = 0.8 of sweeps/map-mach-omega.toml (its Mach step, transient and
    // record) over 0.300 <= M <= 0.330: fixed point, the Hopf orbit (no crossing), the
    // upper orbit (crossing x9 = ±C_N1 only), nonperiodic motion crossing x10 = 0.7 too,
    // as sweeps/fig2a-extended.toml finds with a Mach step 20 times finer.
    let step = 0.0005;
    let plan = Plan::new(
        &SweepSpec::parse(
            "[run]\ntransient = 3000.0\nrecord = 1000.0\n[map]\nx = { parameter = \"mach\", from = 0.3, to = 0.33, points = 61 }\ny = { parameter = \"omega_bar\", from = 0.8, to = 0.8, points = 1 }\nseed = { alpha0 = 0.05 }\ncontinuation = \"x\"\n",
            "t.toml",
        )
        .unwrap(),
    );
    let line: Vec<(f64, String)> = plan.tasks[0]
        .runs
        .iter()
        .zip(execute(&plan.tasks[0]).runs)
        .map(|(p, r)| (p.mach, lbsweep::analysis::attractors::attractor_type(&r)))
        .collect();
    let first = |ty: &str| line.iter().find(|(_, t)| t == ty).map(|l| l.0).unwrap_or_else(|| panic!("no {ty}: {line:?}"));
    let (m_h, _) = first_hopf(&ModelOptions::default()).unwrap().crossing.unwrap();
    // Fixed points up to the Hopf point, and the first cell past it is not one.
    assert!(line.iter().filter(|l| l.0 < m_h).all(|(_, t)| t.starts_with("fixed_point")), "{line:?}");
    let moving = line.iter().find(|(_, t)| !t.starts_with("fixed_point")).unwrap().0;
    assert!(moving > m_h && moving - m_h <= step, "first moving cell {moving}, Hopf {m_h}: {line:?}");
    let hopf_orbit = first("period_1, no crossing");
    let upper = first("period_1, crosses x9=±CN1");
    let chaos = first("nonperiodic, crosses x9=±CN1 and x10=0.7");
    assert!(moving <= hopf_orbit && hopf_orbit < upper && upper < chaos, "{line:?}");
    // Where fig2a-extended's sequence changes (its header): the upper orbit from 0.3206 to
    // 0.3230, nonperiodic motion crossing x10 from 0.3225; one step of this map's grid.
    assert!((0.3206 - step..=0.3230).contains(&upper), "upper orbit from {upper}");
    assert!((0.3225 - step..=0.3225 + 2.0 * step).contains(&chaos), "nonperiodic from {chaos}");
}
