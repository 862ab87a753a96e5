//! Grazing margins end to end (issue 14 §4). Our model's Hopf orbit dies at its tangency
//! with x9 = −C_N1, just below M = 0.3216 (docs: sweeps/README.md, branches). Followed up in
//! Mach toward it, its margin to that surface shrinks toward zero, linearly enough to
//! extrapolate the tangency between the last Mach values where the orbit exists and the
//! first where the chain has jumped to the upper orbit (which crosses x9 = ±C_N1); the
//! summary names it once it is within 1e-3, and both tables carry the margins.

use arrow_array::{Array, BooleanArray, Float64Array, StringArray, UInt64Array};

mod common;
use common::{col, ok, read, tmp};

const TOWARD_TANGENCY: &str = "[run]\ntransient = 2000.0\nrecord = 800.0\n[bifurcation]\nmach_values = [0.318, 0.320, 0.321, 0.3214, 0.32152, 0.3216]\nseeds = [{ alpha0 = 0.05, xi0 = 0.0 }]\ncontinuation = \"up\"\n";

#[test]
fn the_hopf_orbit_s_margin_to_x9_shrinks_to_its_tangency_and_the_summary_names_it() {
    let d = tmp("grazing");
    let (o, out) = common::run_sweep(&d, "hopf", TOWARD_TANGENCY, &["--no-plots"]);
    ok(&o);
    let a = read(&out.join("attractors.parquet"));
    let (mach, class) = (col::<Float64Array>(&a, "mach"), col::<StringArray>(&a, "class"));
    let (x9, lower) = (col::<BooleanArray>(&a, "crosses_x9"), col::<Float64Array>(&a, "margin_x9_lower"));
    assert_eq!(a.num_rows(), 6, "one attractor per Mach value");
    let m: Vec<f64> = (0..6).map(|k| mach.value(k)).collect();
    assert_eq!(m, vec![0.318, 0.320, 0.321, 0.3214, 0.32152, 0.3216]);
    assert!((0..6).all(|k| class.value(k) == "period_1"));
    // On the Hopf orbit up to 0.32152: no crossing of x9 = ±C_N1, a margin that shrinks.
    let g: Vec<f64> = (0..5).map(|k| lower.value(k)).collect();
    assert!((0..5).all(|k| !x9.value(k)), "the Hopf orbit crosses no x9 surface");
    assert!(g.windows(2).all(|w| w[1] < w[0]) && g[4] > 0.0 && g[4] < 1e-3, "{g:?}");
    // The tangency, extrapolated from the last two, lies before 0.3216, where the orbit
    // is gone and the chain is on the upper orbit, which crosses x9 = −C_N1.
    let tangency = m[4] + g[4] * (m[4] - m[3]) / (g[3] - g[4]);
    assert!(tangency > m[4] && tangency < m[5], "tangency extrapolated at M = {tangency}");
    assert!(x9.value(5) && lower.value(5) < 0.0);
    // runs.parquet carries each run's margins: here each run is its attractor's
    // representative.
    let r = read(&out.join("runs.parquet"));
    let rid = col::<UInt64Array>(&a, "representative_run");
    let (id, rl) = (col::<UInt64Array>(&r, "run_id"), col::<Float64Array>(&r, "margin_x9_lower"));
    for k in 0..6 {
        let row = (0..r.num_rows()).find(|&i| id.value(i) == rid.value(k)).unwrap();
        assert!(!rl.is_null(row));
        assert_eq!(rl.value(row).to_bits(), lower.value(k).to_bits());
    }
    for c in ["margin_x9_upper", "margin_x10", "margin_alpha"] {
        assert_eq!(col::<Float64Array>(&r, c).null_count(), 0, "{c}");
    }
    // The summary names the attractor within 1e-3 of x9 = −C_N1, and only that one.
    let text = String::from_utf8_lossy(&o.stdout);
    assert!(text.contains("grazing: 1 attractor(s) within 1e-3"), "{text}");
    assert!(text.contains("at mach = 0.32152 (period_1): x9 = -CN1 (margin +"), "{text}");
}
