//! `lbsweep run SWEEP.toml`: a sweep in local mode — parse and check the file (nothing is
//! written if it is bad), plan it, resume from the journal, run the missing tasks on
//! rayon, write the Parquet tables and draw the figures.

use std::path::PathBuf;
use std::time::Instant;

use clap::Args;
use lbsweep::sweep::{Plan, SweepSpec};

use super::CliError;
use crate::sweep::{figures, journal::Journal, local, tables};

#[derive(Debug, Args)]
#[command(after_help = "Sweep files are documented in sweeps/README.md. Example: lbsweep run sweeps/quick.toml")]
pub struct RunArgs {
    /// The sweep file (TOML).
    pub sweep: PathBuf,
    /// Output folder (default: out/NAME, NAME from the file's `name` or its stem).
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Worker threads (default: all cores).
    #[arg(long, value_name = "N")]
    pub threads: Option<usize>,
    /// Replace the results of a different sweep found in the output folder.
    #[arg(long)]
    pub force: bool,
    /// Skip the figures.
    #[arg(long)]
    pub no_plots: bool,
    /// Test hook: stop after N tasks, as if killed (the journal keeps them).
    #[arg(long, hide = true, value_name = "N")]
    pub stop_after: Option<usize>,
}

pub fn run(a: RunArgs) -> Result<(), CliError> {
    let file = a.sweep.display().to_string();
    let text = lbsweep::sweep::read_sweep_file(&a.sweep).map_err(CliError::input)?;
    let spec = SweepSpec::parse(&text, &file).map_err(CliError::input)?;
    let plan = Plan::new(&spec);
    let threads = match a.threads {
        Some(0) => return Err(CliError::Input("--threads must be >= 1".into())),
        Some(n) => n,
        None => std::thread::available_parallelism().map(|n| n.get()).unwrap_or(1),
    };
    let out = a.out.clone().unwrap_or_else(|| PathBuf::from("out").join(&spec.name));
    std::fs::create_dir_all(&out).map_err(|e| CliError::Input(format!("cannot create {}: {e}", out.display())))?;
    let journal = Journal::open(&out, &plan, a.force)?;
    let (mut results, warnings) = journal.load(&plan);
    for w in warnings {
        eprintln!("warning: {w}");
    }
    let done: std::collections::HashSet<u64> = results.iter().map(|r| r.id).collect();
    let pending: Vec<_> = plan.tasks.iter().filter(|t| !done.contains(&t.id)).collect();
    let pending_runs: usize = pending.iter().map(|t| t.runs.len()).sum();
    crate::outln!(
        "sweep {}: {}, {} runs in {} tasks ({} tasks from the journal), {} threads",
        spec.name,
        spec.kind.name(),
        plan.runs,
        plan.tasks.len(),
        done.len(),
        threads
    );
    let t0 = Instant::now();
    let fresh = local::run(&pending, threads, &journal, plan.runs - pending_runs, plan.runs, a.stop_after)?;
    let wall = t0.elapsed().as_secs_f64();
    results.extend(fresh);
    results.sort_by_key(|r| r.id);

    let assembled = tables::assemble(&plan, &results, spec.classify.attractor_tolerance);
    let written = tables::write(&out, &spec, &plan, &assembled)?;
    let mut figs = Vec::new();
    if spec.output.plots && !a.no_plots {
        figs = figures::draw_all(&out)?;
    }
    summary(&assembled, pending_runs, wall, threads);
    crate::outln!(
        "wrote {}: {}.parquet{}",
        out.display(),
        written.join(".parquet, "),
        if figs.is_empty() { String::new() } else { format!("; figures {}", figs.join(", ")) }
    );
    let bad = assembled.results.iter().filter(|r| matches!(r.status, lbsweep::sweep::RunStatus::Failed(_))).count();
    if bad > 0 {
        return Err(CliError::Internal(format!("{bad} runs failed (see the status column of runs.parquet)")));
    }
    Ok(())
}

fn summary(a: &tables::Assembled, ran: usize, wall: f64, threads: usize) {
    let mut classes: std::collections::BTreeMap<String, usize> = Default::default();
    for r in &a.results {
        *classes.entry(r.class.name()).or_default() += 1;
    }
    let rhs: u64 = a.results.iter().map(|r| r.stats.rhs_evals).sum();
    let ids: std::collections::BTreeSet<u64> = a.ids.iter().flatten().copied().collect();
    crate::outln!("classes: {}", classes.iter().map(|(k, v)| format!("{k} {v}")).collect::<Vec<_>>().join(", "));
    crate::outln!("attractors: {} distinct ids; rhs_evals {rhs}", ids.len());
    let rate = if wall > 0.0 { ran as f64 / wall } else { f64::NAN };
    crate::outln!("computed {ran} runs in {wall:.2} s on {threads} threads");
    crate::outln!("wall_s = {wall:.3}");
    crate::outln!("runs_per_s = {rate:.1}");
}
