//! Every sweep file shipped in `sweeps/` parses and plans (so a typo in a figure's file is
//! caught here, not after a long run), and the plan's rules hold: chunks, continuation
//! chains in Mach order, run ids dense and stable.

use lbsweep::sweep::spec::Kind;
use lbsweep::sweep::{Plan, PlannedStart, SweepSpec};

fn sweeps_dir() -> std::path::PathBuf {
    std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("..").join("sweeps")
}

#[test]
fn every_shipped_sweep_file_parses_and_plans() {
    let mut n = 0;
    for e in std::fs::read_dir(sweeps_dir()).unwrap() {
        let p = e.unwrap().path();
        if p.extension().is_none_or(|x| x != "toml") {
            continue;
        }
        let text = std::fs::read_to_string(&p).unwrap();
        if lbsweep::sweep::orbits::declares_orbits(&text) {
            // Seeds from another sweep's folder are read by the lbsweep command; here a
            // stand-in run in the middle of the file's Mach range checks the rest of it.
            let range: Vec<f64> = text
                .lines()
                .find(|l| l.starts_with("mach = {"))
                .expect("an orbits file gives its Mach range")
                .split(|c: char| !(c.is_ascii_digit() || c == '.'))
                .filter_map(|w| w.parse().ok())
                .collect();
            let stand_in = |_: &lbsweep::sweep::spec::RunRef| {
                Ok(lbsweep::sweep::orbits::RunSeed {
                    run: lbsweep::sweep::spec::RunFinal { state: [0.1; 16], tau_v: None, source: "stand-in".into() },
                    mach: 0.5 * (range[0] + range[1]),
                    period_k: Some(1),
                })
            };
            let spec = lbsweep::sweep::orbits::OrbitsSpec::parse(&text, &p.display().to_string(), &stand_in)
                .unwrap_or_else(|e| panic!("{e}"));
            assert_eq!(spec.name, p.file_stem().unwrap().to_string_lossy(), "name matches the file");
            n += 1;
            continue;
        }
        let spec = SweepSpec::parse(&text, &p.display().to_string()).unwrap_or_else(|e| panic!("{e}"));
        let plan = Plan::new(&spec);
        assert_eq!(plan.runs, spec.run_count(), "{}", p.display());
        assert_eq!(plan.tasks.iter().map(|t| t.runs.len()).sum::<usize>(), plan.runs);
        assert_eq!(spec.name, p.file_stem().unwrap().to_string_lossy(), "name matches the file");
        n += 1;
    }
    assert!(n >= 10, "{n} sweep files");
}

#[test]
fn plans_follow_their_rules() {
    let spec = SweepSpec::parse(
        "[bifurcation]\nmach = { from = 0.31, to = 0.32, points = 5 }\nseeds = [{ alpha0 = 0.1 }, { alpha0 = 0.2 }]\ncontinuation = \"both\"\n",
        "t.toml",
    )
    .unwrap();
    let plan = Plan::new(&spec);
    // One chain per seed and direction, Mach ascending up and descending down.
    assert_eq!(plan.tasks.len(), 4);
    let machs = |t: usize| plan.tasks[t].runs.iter().map(|r| r.mach).collect::<Vec<_>>();
    assert_eq!(machs(0), vec![0.31, 0.3125, 0.315, 0.3175, 0.32]);
    assert_eq!(machs(2), vec![0.32, 0.3175, 0.315, 0.3125, 0.31]);
    assert!(plan.tasks.iter().all(|t| t.runs.iter().all(|r| matches!(r.start, PlannedStart::Continue(_)))));
    assert_eq!(plan.tasks[1].runs[0].meta.seed, Some(1));
    assert_eq!(plan.tasks[2].runs[0].meta.direction.as_deref(), Some("down"));
    // Run ids are 0..n in plan order, and the plan is the same every time.
    let ids: Vec<u64> = plan.tasks.iter().flat_map(|t| t.runs.iter().map(|r| r.run_id)).collect();
    assert_eq!(ids, (0..20).collect::<Vec<_>>());
    assert_eq!(Plan::new(&spec), plan);
    assert_eq!(Plan::new(&spec).fingerprint(), plan.fingerprint());
    // chunk splits a chain into contiguous pieces, each restarting from its seed.
    let chunked = SweepSpec::parse(
        "[bifurcation]\nmach = { from = 0.31, to = 0.32, points = 5 }\ncontinuation = \"up\"\nchunk = 2\n",
        "t.toml",
    )
    .unwrap();
    let p = Plan::new(&chunked);
    assert_eq!(p.tasks.iter().map(|t| t.runs.len()).collect::<Vec<_>>(), vec![2, 2, 1]);
    // Basins: row-major blocks (x fastest), grid indices carried.
    let basins = SweepSpec::parse(
        "[basins]\nmach = 0.32\nx = { from = 0.1, to = 0.3, points = 3 }\ny = { from = 0.0, to = 0.1, points = 2 }\nblock = 4\n",
        "t.toml",
    )
    .unwrap();
    let p = Plan::new(&basins);
    assert_eq!(p.tasks.iter().map(|t| t.runs.len()).collect::<Vec<_>>(), vec![4, 2]);
    let grid: Vec<(u32, u32)> = p.tasks.iter().flat_map(|t| t.runs.iter().map(|r| r.meta.grid.unwrap())).collect();
    assert_eq!(grid, vec![(0, 0), (1, 0), (2, 0), (0, 1), (1, 1), (2, 1)]);
    let PlannedStart::Seed(s) = p.tasks[1].runs[1].start else { panic!() };
    assert!((s.alpha0 - 0.3).abs() < 1e-12 && (s.xi0 - 0.1).abs() < 1e-12);
    assert!(matches!(basins.kind, Kind::Basins { .. }));
}

#[test]
fn basin_blocks_default_from_the_grid() {
    let tasks = |nx: usize, ny: usize, block: &str| {
        let toml = format!(
            "[classify]\nearly_exit = false\n[basins]\nmach = 0.32\nx = {{ from = 0.1, to = 0.3, points = {nx} }}\ny = {{ from = 0.0, to = 0.1, points = {ny} }}\n{block}"
        );
        let p = Plan::new(&SweepSpec::parse(&toml, "t.toml").unwrap());
        assert_eq!(p.tasks.iter().map(|t| t.runs.len()).sum::<usize>(), nx * ny);
        p.tasks.iter().map(|t| t.runs.len()).collect::<Vec<_>>()
    };
    // Without `block`: at least 16 tasks once the grid has 16 points, at most 50 runs each.
    for (nx, ny) in [(2, 2), (4, 4), (5, 10), (10, 10), (20, 20), (28, 29), (40, 40), (100, 100), (317, 3)] {
        let t = tasks(nx, ny, "");
        let n = nx * ny;
        assert!(t.len() >= 16.min(n), "{nx} x {ny}: {} tasks", t.len());
        assert!(t.iter().all(|&r| (1..=50).contains(&r)), "{nx} x {ny}: {t:?}");
        assert_eq!(t[0], lbsweep::sweep::plan::basin_block(n));
        if n >= 800 {
            assert_eq!(t[0], 50, "large grids keep blocks of 50");
        }
    }
    assert_eq!(tasks(10, 10, "").len(), 17, "a 10 x 10 grid: 17 tasks of 6 (the last of 4)");
    assert_eq!(tasks(5, 10, "").len(), 17, "50 runs: 17 tasks, no longer one");
    // An explicit block is honoured, also on a small grid.
    assert_eq!(tasks(10, 5, "block = 50\n"), vec![50]);
    assert_eq!(tasks(10, 10, "block = 30\n"), vec![30, 30, 30, 10]);
}

#[test]
fn the_discovery_subgrid_comes_first_and_the_grid_is_covered_once() {
    use lbsweep::sweep::plan::{discovery_strides, is_discovery};
    let toml = |extra: &str| {
        format!(
            "[basins]\nmach = 0.32\nx = {{ from = 0.1, to = 0.3, points = 100 }}\ny = {{ from = 0.0, to = 0.1, points = 60 }}\n{extra}"
        )
    };
    let spec = SweepSpec::parse(&toml(""), "t.toml").unwrap();
    assert!(spec.classify.early_exit.is_some(), "on by default for basins");
    let p = Plan::new(&spec);
    // 6000 cells, 256 wanted: stride ceil(sqrt(6000 / 256)) = 5, centred at 2 mod 5.
    assert_eq!(discovery_strides(100, 60, 256), Some((5, 5)));
    // A thin grid gets one line along its thin axis; a small one no separate pass.
    assert_eq!(discovery_strides(1000, 1, 256), Some((4, 1)));
    assert_eq!(discovery_strides(3, 2000, 100), Some((3, 20)));
    assert_eq!(discovery_strides(10, 10, 256), None);
    let first: Vec<_> = p.tasks[..p.discovery_tasks].iter().flat_map(|t| &t.runs).collect();
    assert_eq!(first.len(), 20 * 12);
    assert!(first.iter().all(|r| r.meta.grid.is_some_and(|(i, j)| is_discovery(i as usize, j as usize, (5, 5)))));
    assert!(first.iter().any(|r| r.meta.grid == Some((2, 2))) && first.iter().any(|r| r.meta.grid == Some((97, 57))));
    // The discovery pass first, then the rest in row-major order; every cell once. Run ids
    // are the cells' places on the grid (j · nx + i), with the early exit or without.
    let all: Vec<_> = p.tasks.iter().flat_map(|t| &t.runs).collect();
    assert!(all.iter().all(|r| r.meta.grid.is_some_and(|(i, j)| r.run_id == u64::from(j) * 100 + u64::from(i))));
    let mut cells: Vec<(u32, u32)> = all.iter().map(|r| r.meta.grid.unwrap()).collect();
    let rest = cells[first.len()..].to_vec();
    assert!(rest.windows(2).all(|w| (w[0].1, w[0].0) < (w[1].1, w[1].0)), "row-major after discovery");
    cells.sort_unstable();
    cells.dedup();
    assert_eq!(cells.len(), 6000);
    // The discovery pass keeps whole sections; the rest only the last 2 x max_period points.
    assert!(p.tasks[..p.discovery_tasks].iter().all(|t| t.section_keep.is_none()));
    assert!(p.tasks[p.discovery_tasks..].iter().all(|t| t.section_keep == Some(16)));
    // A grid no larger than the discovery target has no separate pass.
    let small = Plan::new(&SweepSpec::parse(&toml("[classify]\ndiscovery = 6000\n"), "t.toml").unwrap());
    assert_eq!(small.discovery_tasks, 0);
    let off = Plan::new(&SweepSpec::parse(&toml("[classify]\nearly_exit = false\n"), "t.toml").unwrap());
    assert_eq!(off.discovery_tasks, 0);
    assert!(
        off.tasks
            .iter()
            .flat_map(|t| &t.runs)
            .enumerate()
            .all(|(k, r)| r.meta.grid == Some(((k % 100) as u32, (k / 100) as u32)) && r.run_id == k as u64)
    );
}

#[test]
fn the_early_exit_needs_a_discovery_pass_and_its_keys_need_it() {
    let err = |t: &str| SweepSpec::parse(t, "f.toml").unwrap_err();
    let e = err("[classify]\nearly_exit = true\n[bifurcation]\nmach_values = [0.31]\ncontinuation = \"up\"\n");
    assert_eq!((e.line, e.key.as_str()), (Some(2), "classify.early_exit"), "{e}");
    let e = err("[classify]\nearly_exit = true\n[[runs]]\nmach = 0.31\n");
    assert_eq!(e.key, "classify.early_exit", "{e}");
    let e = err("[classify]\ndiscovery = 10\n[bifurcation]\nmach_values = [0.31]\n");
    assert!(e.key == "classify.discovery" && e.message.contains("early_exit = true"), "{e}");
    let e = err(
        "[classify]\nearly_exit_matches = 1\n[basins]\nmach = 0.32\nx = { from = 0.1, to = 0.3, points = 3 }\ny = { from = 0.0, to = 0.1, points = 2 }\n",
    );
    assert_eq!((e.line, e.key.as_str()), (Some(2), "classify.early_exit_matches"), "{e}");
    // Off for bifurcation sweeps unless asked for; then seed 0 at every Mach is discovery.
    let bif = "[bifurcation]\nmach_values = [0.31, 0.32]\nseeds = [{ alpha0 = 0.1 }, { alpha0 = 0.2 }, { alpha0 = 0.3 }]\n";
    assert!(SweepSpec::parse(bif, "t.toml").unwrap().classify.early_exit.is_none());
    let p = Plan::new(&SweepSpec::parse(&format!("[classify]\nearly_exit = true\n{bif}"), "t.toml").unwrap());
    let first: Vec<_> = p.tasks[..p.discovery_tasks].iter().flat_map(|t| &t.runs).collect();
    assert_eq!(first.iter().map(|r| (r.mach, r.meta.seed)).collect::<Vec<_>>(), vec![(0.31, Some(0)), (0.32, Some(0))]);
    assert_eq!(p.runs, 6);
}
