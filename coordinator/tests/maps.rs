//! Two-parameter maps end to end: the shipped `sweeps/quick-map.toml` writes `map.parquet`
//! and `hopf_curve.parquet`; the Hopf curve agrees with `lbsweep stability` on both sides
//! of every point, and with the map (the first cell of each line that is not a fixed point
//! lies within one grid step past the curve, every cell before it is one); the summary
//! names the curve and the figure is drawn.

mod common;
use common::{f64s, lbsweep, ok, read, strs, tmp};

/// The verdict line of `lbsweep stability` at Mach `m` with `--KEY VALUE`.
fn stable(m: f64, key: &str, value: f64) -> bool {
    let o = lbsweep(&["stability", "--mach", &format!("{m:.12}"), &format!("--{}", key.replace('_', "-")), &value.to_string()]);
    ok(&o);
    let text = String::from_utf8_lossy(&o.stdout).into_owned();
    match text.lines().find_map(|l| l.strip_prefix("fixed point: ")) {
        Some("stable") => true,
        Some("unstable") => false,
        other => panic!("no verdict ({other:?}): {text}"),
    }
}

#[test]
fn the_hopf_curve_agrees_with_stability_and_with_the_map() {
    let d = tmp("quick-map");
    let out = d.join("quick-map");
    let sweep = concat!(env!("CARGO_MANIFEST_DIR"), "/../sweeps/quick-map.toml");
    let o = lbsweep(&["run", sweep, "--out", out.to_str().unwrap(), "--threads", "2"]);
    ok(&o);
    let text = String::from_utf8_lossy(&o.stdout).into_owned();
    assert!(text.contains("Hopf curve: M_H = 0.3238"), "{text}");
    assert!(out.join("map.png").exists() && out.join("map.svg").exists());

    let curve = read(&out.join("hopf_curve.parquet"));
    assert!(strs(&curve, "parameter").iter().all(|p| p == "omega_bar"));
    let (values, hopf) = (f64s(&curve, "value"), f64s(&curve, "mach_hopf"));
    let crossings: Vec<(f64, f64)> = values.iter().zip(&hopf).filter(|(_, m)| m.is_finite()).map(|(v, m)| (*v, *m)).collect();
    assert!(crossings.len() >= 5, "{crossings:?}");
    for (v, m) in &crossings {
        assert!(stable(m - 1e-6, "omega_bar", *v) && !stable(m + 1e-6, "omega_bar", *v), "omega_bar = {v}: M_H = {m}");
    }

    let map = read(&out.join("map.parquet"));
    let (mach, w, class) = (f64s(&map, "mach"), f64s(&map, "omega_bar"), strs(&map, "class"));
    let step = 0.0025;
    for (v, m) in &crossings {
        let mut line: Vec<(f64, &str)> = (0..mach.len()).filter(|&k| w[k] == *v).map(|k| (mach[k], class[k].as_str())).collect();
        line.sort_by(|a, b| a.0.total_cmp(&b.0));
        assert!(line.iter().filter(|c| c.0 < *m).all(|c| c.1 == "fixed_point"), "omega_bar = {v}: {line:?}");
        match line.iter().find(|c| c.1 != "fixed_point") {
            Some(first) => assert!(first.0 > *m && first.0 - m <= step + 1e-12, "omega_bar = {v}: M_H {m}, {line:?}"),
            // A curve past the map's last Mach value leaves the whole line at the fixed point.
            None => assert!(*m > line.last().unwrap().0, "omega_bar = {v}: M_H {m}, {line:?}"),
        }
    }
}
