//! Attractors followed across Mach (issue 9 §3) end to end: `attractors.parquet` joins the
//! attractors of neighbouring Mach values into branches, so the Hopf orbit, the upper
//! periodic orbit and the nonperiodic attractor of docs/model.md §8's sequence (our Mach
//! values: sweeps/README.md, "What lbsweep finds") each keep one id along Mach, and a
//! Mach × grid sweep gives basin fractions per branch as a function of Mach.

use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};

use arrow_array::{Array, BooleanArray, Float64Array, StringArray, UInt64Array};

mod common;
use common::{col, ok, read, tmp};

fn run(dir: &Path, name: &str, toml: &str) -> PathBuf {
    let (o, out) = common::run_sweep(dir, name, toml, &[]);
    ok(&o);
    out
}

/// (mach, attractor type, branch, crosses x9, crosses x10) of one attractor.
type Attractor = (f64, String, u64, bool, bool);

/// Every attractor of `attractors.parquet`.
fn attractors(out: &Path) -> Vec<Attractor> {
    let b = read(&out.join("attractors.parquet"));
    let (m, t, br) =
        (col::<Float64Array>(&b, "mach"), col::<StringArray>(&b, "attractor_type"), col::<UInt64Array>(&b, "branch_id"));
    let (x9, x10) = (col::<BooleanArray>(&b, "crosses_x9"), col::<BooleanArray>(&b, "crosses_x10"));
    (0..b.num_rows()).map(|k| (m.value(k), t.value(k).to_string(), br.value(k), x9.value(k), x10.value(k))).collect()
}

/// Fresh runs from four seeds: the first reaches the Hopf orbit, the others the upper
/// orbit or the nonperiodic attractor where they exist (0.3180–0.3240, step 0.0005).
const SEEDS: &str = "[run]\ntransient = 3000.0\nrecord = 1500.0\n[bifurcation]\nmach = { from = 0.318, to = 0.324, points = 13 }\nseeds = [{ alpha0 = 0.05 }, { alpha0 = 0.3, xi0 = 0.1 }, { alpha0 = 0.35, xi0 = 0.105 }, { alpha0 = 0.2, xi0 = 0.125 }]\n";

#[test]
fn the_hopf_orbit_the_upper_orbit_and_the_nonperiodic_attractor_each_keep_one_branch() {
    let d = tmp("continuation-seeds");
    let out = run(&d, "seeds", SEEDS);
    let a = attractors(&out);
    let branch_of = |pick: &dyn Fn(&Attractor) -> bool| -> (BTreeSet<u64>, Vec<f64>) {
        let hits: Vec<_> = a.iter().filter(|x| pick(x)).collect();
        (hits.iter().map(|x| x.2).collect(), hits.iter().map(|x| x.0).collect())
    };
    // The Hopf orbit meets no switching surface, from 0.3180 to where it dies (≈ 0.32154).
    let (hopf, at) = branch_of(&|x: &Attractor| x.1 == "period_1, no crossing");
    assert_eq!(hopf.len(), 1, "Hopf orbit branches {hopf:?} at {at:?}");
    assert!(at.iter().any(|m| *m <= 0.31801) && at.iter().any(|m| *m >= 0.3215), "{at:?}");
    assert!(at.iter().all(|m| *m <= 0.3216), "the Hopf orbit is gone above 0.32154: {at:?}");
    // The upper periodic orbit crosses x9 = ±C_N1 and not x10 = 0.7.
    let (upper, at) = branch_of(&|x| x.1.starts_with("period_") && x.3 && !x.4);
    assert_eq!(upper.len(), 1, "upper orbit branches {upper:?} at {at:?}");
    assert!(at.len() >= 3, "{at:?}");
    // The nonperiodic attractor crosses both.
    let (chaos, at) = branch_of(&|x| x.1.starts_with("nonperiodic") && x.3 && x.4);
    assert_eq!(chaos.len(), 1, "nonperiodic branches {chaos:?} at {at:?}");
    assert!(at.iter().any(|m| *m >= 0.324), "{at:?}");
    let three: BTreeSet<u64> = hopf.iter().chain(&upper).chain(&chaos).copied().collect();
    assert_eq!(three.len(), 3, "three distinct branches");
    // The signature columns say what the type says.
    for x in &a {
        assert_eq!(x.3, x.1.contains("x9=±CN1"), "{x:?}");
        assert_eq!(x.4, x.1.contains("x10=0.7"), "{x:?}");
    }
    assert!(out.join("branches.png").exists() && out.join("branches.svg").exists());
}

/// A 6 × 4 grid at four Mach values where the upper orbit and the nonperiodic attractor
/// coexist and the upper orbit vanishes (0.3226–0.3235).
const GRID: &str = "[run]\ntransient = 3000.0\nrecord = 1500.0\n[basins]\nmach = { from = 0.3226, to = 0.3235, points = 4 }\nx = { from = 0.1, to = 0.4, points = 6 }\ny = { from = 0.05, to = 0.15, points = 4 }\n";

#[test]
fn a_mach_by_grid_sweep_gives_basin_fractions_per_branch_along_mach() {
    let d = tmp("continuation-grid");
    let out = run(&d, "grid", GRID);
    let f = read(&out.join("fractions.parquet"));
    let (m, br, frac) =
        (col::<Float64Array>(&f, "mach"), col::<UInt64Array>(&f, "branch_id"), col::<Float64Array>(&f, "fraction"));
    let mut per_mach: BTreeMap<u64, f64> = BTreeMap::new();
    let mut branches_at: BTreeMap<u64, BTreeSet<u64>> = BTreeMap::new();
    for k in 0..f.num_rows() {
        *per_mach.entry(m.value(k).to_bits()).or_default() += frac.value(k);
        if !br.is_null(k) {
            branches_at.entry(br.value(k)).or_default().insert(m.value(k).to_bits());
        }
    }
    assert_eq!(per_mach.len(), 4);
    assert!(per_mach.values().all(|s| (s - 1.0).abs() < 1e-12), "{per_mach:?}");
    // Every attractor of attractors.parquet has its branch in fractions.parquet, and one
    // branch spans more than one Mach value (a branch is followed, not renumbered).
    let a = attractors(&out);
    assert_eq!(branches_at.len(), a.iter().map(|x| x.2).collect::<BTreeSet<_>>().len());
    assert!(branches_at.values().any(|ms| ms.len() >= 2), "{branches_at:?}");
    // Two attractors at one Mach value never share a branch.
    let mut seen = BTreeSet::new();
    for x in &a {
        assert!(seen.insert((x.0.to_bits(), x.2)), "two attractors on branch {} at M = {}", x.2, x.0);
    }
    assert!(out.join("fractions_mach.png").exists() && out.join("fractions_mach.svg").exists());
}
