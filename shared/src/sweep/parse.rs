//! Reading a sweep file into a [`SweepSpec`]: the TOML is parsed into the raw keys of
//! [`super::file`], then each table is checked into the spec's values ([`super::check`],
//! [`super::check_points`]). Kept apart from the spec types so that the types depend on
//! nothing that checks them.

use super::base_ref::{BaseResolver, no_outputs};
use super::check::{self, Ctx};
use super::check_map;
use super::check_points;
use super::file::SweepFile;
use super::spec::{OutputConfig, SpecError, SweepSpec, kind_run_count};

impl SweepSpec {
    /// Parses and checks a sweep file. `file` names it in errors. A base taken from another
    /// sweep's output is an error here (the library reads no tables): see [`Self::parse_with`].
    pub fn parse(text: &str, file: &str) -> Result<SweepSpec, SpecError> {
        SweepSpec::parse_with(text, file, &no_outputs)
    }

    /// [`Self::parse`], with `resolve` reading the final state of a run of another sweep's
    /// output that a `base` names (the coordinator reads it from that folder's
    /// `runs.parquet`); its error is reported at the `base` key.
    pub fn parse_with(text: &str, file: &str, resolve: BaseResolver) -> Result<SweepSpec, SpecError> {
        let cx = Ctx::new(file, text);
        let raw: SweepFile = toml::from_str(text).map_err(|e| cx.toml_error(&e))?;
        let model = check::model_options(&cx, &raw.model)?;
        let settings = check::settings(&cx, &raw.integrator, &["integrator"])?;
        let events = raw.output.tables.as_ref().is_some_and(|t| t.iter().any(|n| n == "events"));
        let run = check::run_config(&cx, &raw.run, events)?;
        let basin_like = raw.basins.is_some() || raw.samples.is_some();
        // A map is a grid too: its per-point tables (maxima, poincare) are opt-in.
        let output = check::output_config(&cx, &raw.output, basin_like || raw.map.is_some())?;
        let classify = check::classify_config(&cx, &raw.classify, basin_like, &run, events)?;
        let kinds = [
            raw.bifurcation.is_some(),
            raw.basins.is_some(),
            raw.samples.is_some(),
            raw.runs.is_some(),
            raw.map.is_some(),
            raw.orbits.is_some(),
        ]
        .iter()
        .filter(|b| **b)
        .count();
        if kinds != 1 {
            return Err(SpecError {
                file: file.to_string(),
                line: None,
                key: String::new(),
                message: format!(
                    "a sweep has exactly one of [bifurcation], [basins], [samples], [map], [[runs]] or [orbits] (found {kinds}); see sweeps/README.md"
                ),
            });
        }
        if raw.orbits.is_some() {
            return Err(cx.err(
                &["orbits"],
                None,
                "an [orbits] sweep continues periodic orbits and has no runs to plan: it is read as one (super::orbits::OrbitsSpec, Plan::orbits), which `lbsweep run` and `serve` do",
            ));
        }
        if raw.list.is_some() && raw.runs.is_none() {
            return Err(cx.err(&["list"], None, "[list] options need [[runs]]"));
        }
        let kind = if let Some(b) = &raw.bifurcation {
            check::bifurcation(&cx, b, &model)?
        } else if let Some(b) = &raw.basins {
            check_points::basins(&cx, b, &model, raw.run.aero.is_some().then_some(run.aero), resolve)?
        } else if let Some(b) = &raw.samples {
            check_points::samples(&cx, b, &model, run.aero, raw.run.aero.is_some(), resolve)?
        } else if let Some(m) = &raw.map {
            check_map::map(&cx, m, &model, raw.run.aero.is_some().then_some(run.aero), resolve)?
        } else {
            check::list(&cx, raw.runs.as_deref().unwrap_or(&[]), raw.list.as_ref(), &settings, &run, output.tables.events)?
        };
        check::early_exit_applies(&cx, &classify, &kind)?;
        check::tables_apply(&cx, &raw.output, &kind)?;
        let output = OutputConfig { entropy_box: check::entropy_box(&cx, &raw.output, &kind)?, ..output };
        check::at_most_max_runs(&cx, &[kind.table()], kind_run_count(&kind), || format!("[{}]", kind.table()))?;
        check::structure_at_every_mach(&cx, &model, &kind)?;
        let name = check::sweep_name(&cx, raw.name.as_deref(), file, "sweep")?;
        Ok(SweepSpec {
            name,
            description: raw.description.clone().unwrap_or_default(),
            source: text.to_string(),
            model,
            settings,
            run,
            output,
            classify,
            kind,
        })
    }
}
