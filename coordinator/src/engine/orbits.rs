//! An `[orbits]` sweep from file to figure, in local mode: open (and lock) the output
//! folder, compute every seed's branches on the local threads (seeds in parallel, each
//! seed's branches in order: lbsweep::sweep::orbits_run), write `orbits.parquet` and
//! `bifurcations.parquet` and draw the `orbits` figure.
//!
//! There is no journal: a seed's branches are a chain of solves, each from the last, and
//! the whole sweep takes seconds to minutes, so an interrupted sweep is run again. The
//! folder rules are a sweep's ([`OutputFolder::for_sweep`]): a user's file is never
//! replaced, another sweep's results are refused unless `--force`.

use std::path::Path;
use std::time::Instant;

use lbsweep::sweep::orbits::OrbitsSpec;
use lbsweep::sweep::orbits_run::{BranchRecord, run_seed, units};
use rayon::prelude::*;

use crate::error::Error;
use crate::figures;
use crate::output::folder::OutputFolder;
use crate::progress::OrbitBar;
use crate::tables::orbits::{bifurcations_table, metadata, orbits_table};

/// What an orbits sweep wrote and found.
pub struct OrbitsDone {
    pub tables: Vec<String>,
    pub figures: Vec<String>,
    pub branches: Vec<BranchRecord>,
    pub wall_s: f64,
}

/// Computes `spec` on `threads` threads into `out`.
pub fn run(spec: &OrbitsSpec, out: &Path, force: bool, threads: usize, plots: bool) -> Result<OrbitsDone, Error> {
    // No journal to resume, so no build to match: a rebuilt lbsweep recomputes the same
    // sweep into the same folder.
    let (folder, warnings) = OutputFolder::for_sweep(out, &spec.fingerprint(), "orbits", spec.seeds.len(), force)?;
    for w in warnings {
        eprintln!("warning: {w}");
    }
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .thread_name(|k| format!("lbsweep-orbits-{k}"))
        .build()
        .map_err(Error::internal)?;
    let bar = OrbitBar::new();
    let t0 = Instant::now();
    let units = units(spec);
    let per_unit: Vec<Vec<BranchRecord>> =
        pool.install(|| units.par_iter().map(|&(i, d)| run_seed(spec, i, d, &|o| bar.orbit(o.mach))).collect());
    bar.finish();
    let wall_s = t0.elapsed().as_secs_f64();
    let branches: Vec<BranchRecord> = per_unit.into_iter().flatten().collect();
    folder.forget_checksums()?;
    let mut meta = metadata(spec);
    let seed_folders: Vec<&str> = spec.seeds.iter().filter_map(|s| s.folder.as_deref()).collect();
    meta.push((figures::orbits::SEED_FOLDERS.to_string(), seed_folders.join("\n")));
    let tables = [("orbits", orbits_table(spec, &branches)), ("bifurcations", bifurcations_table(&branches))];
    let mut written = Vec::new();
    for (name, t) in tables {
        t.write_with(&folder.claim(&format!("{name}.parquet"))?, meta.clone()).map_err(Error::internal)?;
        written.push(name.to_string());
    }
    let files: Vec<String> = written.iter().map(|n| format!("{n}.parquet")).collect();
    folder.retire_tables(&files)?;
    folder.record_checksums(&files)?;
    let figures = if plots && spec.plots { figures::draw_all(&folder)? } else { Vec::new() };
    Ok(OrbitsDone { tables: written, figures, branches, wall_s })
}

/// The summary lines: one per branch, one per located point.
pub fn summary(spec: &OrbitsSpec, done: &OrbitsDone) -> Vec<String> {
    let mut lines = Vec::new();
    for (b, r) in done.branches.iter().enumerate() {
        let src = &spec.seeds[r.seed].source;
        if let Some(e) = &r.failed {
            lines.push(format!("branch {b} (seed {}, {src}): failed: {e}", r.seed));
            continue;
        }
        let (lo, hi) = r.orbits.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(a, c), o| (a.min(o.mach), c.max(o.mach)));
        let stable = r.orbits.iter().filter(|o| o.stable).count();
        let dir = if r.direction > 0.0 { "up" } else { "down" };
        let parent = r
            .parent
            .map(|p| format!(", doubled from branch {}", crate::tables::orbits::parent_id(&done.branches, b, p)))
            .unwrap_or_default();
        lines.push(format!(
            "branch {b} (seed {}, {src}, period {}, {dir}{parent}): {} orbits over M {lo:.6} .. {hi:.6}, {stable} stable; {}",
            r.seed,
            r.returns,
            r.orbits.len(),
            r.end
        ));
        for x in &r.bifurcations {
            let on = x.kind.surface().map(|s| format!(" ({})", s.name())).unwrap_or_default();
            let mu = x.multiplier.map(|z| format!(", multiplier {:.4}{:+.4}i", z.re, z.im)).unwrap_or_default();
            lines.push(format!(
                "  {}{on} at M = {:.9} +- {:.1e}, period {:.4} s{mu}",
                x.kind.name(),
                x.mach,
                x.mach_error,
                x.period_s
            ));
        }
    }
    lines
}
