//! The one list of the files lbsweep writes into an output folder: every table and
//! figure name, as the constants the writers use. The folder's protections are derived
//! from it alone — which files are lbsweep's tables (told apart from a user's copy by
//! name and metadata), which names a user's file may not hold in a sweep's folder, and
//! which names [`super::folder::OutputFolder::claim`] lets a writer claim at all — so a
//! new table or figure is protected the moment it is listed here, and a writer that
//! writes a name not listed fails (issue 32: `map` and `hopf_curve` had been left out of
//! the folder's separate lists, and were overwritten, mixed and refused too late).

/// Tables of a sweep of runs, per run (`tables/runs.rs`).
pub const RUNS: &str = "runs";
pub const MAXIMA: &str = "maxima";
pub const POINCARE: &str = "poincare";
pub const BASINS: &str = "basins";
pub const MAP: &str = "map";
pub const EVENTS: &str = "events";
pub const TRAJECTORIES: &str = "trajectories";
/// Tables computed from the per-run tables (`tables/branches.rs`, `measures.rs`, `map.rs`).
pub const ATTRACTORS: &str = "attractors";
pub const FRACTIONS: &str = "fractions";
pub const BOUNDARY: &str = "boundary";
pub const UNCERTAINTY: &str = "uncertainty";
pub const HOPF_CURVE: &str = "hopf_curve";
/// Tables of an `[orbits]` sweep (`tables/orbits.rs`).
pub const ORBITS: &str = "orbits";
pub const BIFURCATIONS: &str = "bifurcations";
/// The table only `simulate` writes (beside `events`), into a folder of its own.
pub const TRAJECTORY: &str = "trajectory";

/// Every table a sweep writes.
pub const SWEEP_TABLES: [&str; 14] = [
    RUNS,
    MAXIMA,
    POINCARE,
    BASINS,
    MAP,
    EVENTS,
    TRAJECTORIES,
    ATTRACTORS,
    FRACTIONS,
    BOUNDARY,
    UNCERTAINTY,
    HOPF_CURVE,
    ORBITS,
    BIFURCATIONS,
];

/// Figures whose names do not depend on the runs (`figures/`).
pub const FIG_BIFURCATION: &str = "bifurcation";
pub const FIG_POINCARE: &str = "poincare";
pub const FIG_BASINS: &str = "basins";
pub const FIG_SAMPLES: &str = "samples";
pub const FIG_BRANCHES: &str = "branches";
pub const FIG_FRACTIONS_MACH: &str = "fractions_mach";
pub const FIG_ORBITS: &str = "orbits";
pub const FIG_MAP: &str = "map";

/// Every figure of a sweep whose name does not depend on the runs.
pub const SWEEP_FIGURES: [&str; 8] =
    [FIG_BIFURCATION, FIG_POINCARE, FIG_BASINS, FIG_SAMPLES, FIG_BRANCHES, FIG_FRACTIONS_MACH, FIG_ORBITS, FIG_MAP];

/// The prefixes of the figures drawn per Mach number (`basins_M0.3228`, `samples_M0.3228`).
pub const FIG_BASINS_AT: &str = "basins_M";
pub const FIG_SAMPLES_AT: &str = "samples_M";
pub const PER_MACH_FIGURES: [&str; 2] = [FIG_BASINS_AT, FIG_SAMPLES_AT];
/// The prefixes of the figures drawn per run with a trajectory (`phase_LABEL`,
/// `alpha_LABEL`): named by the sweep's labels, so checked only when claimed.
pub const FIG_PHASE: &str = "phase_";
pub const FIG_ALPHA: &str = "alpha_";
pub const PER_RUN_FIGURES: [&str; 2] = [FIG_PHASE, FIG_ALPHA];

/// The file name of table `stem`.
pub fn parquet(stem: &str) -> String {
    format!("{stem}.parquet")
}

/// Is `stem` a table lbsweep writes (a sweep's, or `simulate`'s)?
pub fn is_table(stem: &str) -> bool {
    SWEEP_TABLES.contains(&stem) || stem == TRAJECTORY
}

/// The stem of a figure file (`NAME.png` or `NAME.svg`).
fn figure_stem(name: &str) -> Option<&str> {
    name.strip_suffix(".png").or_else(|| name.strip_suffix(".svg"))
}

/// Whether `name` is one a sweep writes into its folder whatever its runs are called:
/// the names a user's file may not hold there.
pub fn is_sweep_output(name: &str) -> bool {
    if let Some(stem) = name.strip_suffix(".parquet") {
        return SWEEP_TABLES.contains(&stem);
    }
    let Some(stem) = figure_stem(name) else { return false };
    SWEEP_FIGURES.contains(&stem) || PER_MACH_FIGURES.iter().any(|p| stem.starts_with(p))
}

/// Whether a writer may claim `name` in a sweep's folder: a sweep output, or a per-run
/// figure.
pub fn is_known(name: &str) -> bool {
    is_sweep_output(name) || figure_stem(name).is_some_and(|stem| PER_RUN_FIGURES.iter().any(|p| stem.starts_with(p)))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_map_tables_and_figure_are_sweep_outputs() {
        // Regression, issue 32: `map`, `hopf_curve` and the `map` figure were missing.
        for n in ["map.parquet", "hopf_curve.parquet", "map.png", "map.svg", "basins_M0.32.png"] {
            assert!(is_sweep_output(n), "{n}");
        }
        assert!(is_known("phase_a.png") && !is_sweep_output("phase_a.png"), "per-run figures: claimed, not foreseen");
        for n in ["my_analysis.parquet", "trajectory.parquet", "notes.txt", "map.pdf"] {
            assert!(!is_known(n), "{n}");
        }
        assert!(is_table("trajectory") && is_table("hopf_curve") && !is_table("mine"));
    }
}
