//! Checking each table of a sweep file ([`super::file`]) into the values of a
//! [`super::spec::SweepSpec`]: defaults filled, ranges expanded, every value checked. Each
//! failure is a [`SpecError`] naming the file, the line and the key ([`Ctx::err`]).

use super::file::*;
use super::filename::label_problem;
use super::limits::{self, MAX_RUNS};
use super::locate::Locator;
use super::spec::*;
use crate::analysis::section::Section;
use crate::error::ModelError;
use crate::model::table1::Table1Row;
use crate::model::{AeroStart, Airspeed, ChordForce, ModelOptions, Parameter, Params, Switching, with_overrides};
use crate::ode::Tolerances;
use crate::run::Settings;

/// Builds errors for one file.
pub(super) struct Ctx<'a> {
    file: &'a str,
    at: Locator<'a>,
}

impl<'a> Ctx<'a> {
    pub(super) fn new(file: &'a str, text: &'a str) -> Self {
        Ctx { file, at: Locator::new(text) }
    }

    /// An error at `path` (`index`: the entry of the array of tables `path[0]`).
    pub(super) fn err(&self, path: &[&str], index: Option<usize>, message: impl Into<String>) -> SpecError {
        let key = match index {
            Some(i) if path.len() > 1 => format!("{}[{i}].{}", path[0], path[1..].join(".")),
            Some(i) => format!("{}[{i}]", path[0]),
            None => path.join("."),
        };
        SpecError { file: self.file.to_string(), line: self.at.line(path, index), key, message: message.into() }
    }

    /// A syntax or type error of the parser, at the key its span falls in.
    pub(super) fn toml_error(&self, e: &toml::de::Error) -> SpecError {
        let start = e.span().map(|s| s.start);
        SpecError {
            file: self.file.to_string(),
            line: start.map(|s| self.at.line_of(s)),
            key: start.map(|s| self.at.key_at(s)).unwrap_or_default(),
            message: e.message().trim().to_string(),
        }
    }

    pub(super) fn finite(&self, path: &[&str], v: f64) -> Result<f64, SpecError> {
        if v.is_finite() { Ok(v) } else { Err(self.err(path, None, format!("{v} is not a finite number"))) }
    }

    fn positive(&self, path: &[&str], v: f64) -> Result<f64, SpecError> {
        if v.is_finite() && v > 0.0 { Ok(v) } else { Err(self.err(path, None, format!("must be finite and > 0 (got {v})"))) }
    }

    pub(super) fn mach(&self, path: &[&str], index: Option<usize>, m: f64) -> Result<f64, SpecError> {
        Table1Row::at_mach(m).map(|_| m).map_err(|e| self.err(path, index, e.to_string()))
    }

    /// Refuses a Mach number given twice: the tables of every sweep kind are keyed by
    /// Mach (and basin sets merge), so a repeat (or a range finer than the 12 decimals
    /// values are rounded to) is a mistake.
    pub(super) fn distinct_mach(&self, path: &[&str], list: &[f64]) -> Result<(), SpecError> {
        distinct_values(self, path, "Mach number", list)
    }

    pub(super) fn range(&self, path: &[&str], from: f64, to: f64, points: usize) -> Result<Vec<f64>, SpecError> {
        let from = self.finite(&[path, &["from"]].concat(), from)?;
        let to = self.finite(&[path, &["to"]].concat(), to)?;
        if points == 0 {
            return Err(self.err(path, None, "points must be >= 1 (the range is empty)"));
        }
        if points > MAX_RUNS {
            return Err(self.err(path, None, format!("points = {points} is more than {MAX_RUNS}")));
        }
        if points == 1 && from != to {
            return Err(self.err(path, None, "one point needs from = to"));
        }
        if points > 1 && !(to > from) {
            return Err(self.err(path, None, format!("to ({to}) must be greater than from ({from})")));
        }
        if !(to - from).is_finite() {
            return Err(self.err(path, None, format!("the range from {from} to {to} is wider than a number can hold")));
        }
        // Rounded to 12 decimals so that `mach = 0.3208` in a query finds the grid value.
        let at = |i: usize| if points == 1 { from } else { from + (to - from) * i as f64 / (points - 1) as f64 };
        Ok((0..points).map(|i| (at(i) * 1e12).round() / 1e12).collect())
    }
}

pub(super) fn model_options(cx: &Ctx, k: &ModelKeys) -> Result<ModelOptions, SpecError> {
    let mut o = ModelOptions::default();
    let p = |key: &'static str| ["model", key];
    match (k.kappa, k.sound_speed, k.semichord, k.omega_alpha) {
        (Some(_), Some(_), _, _) => {
            return Err(cx.err(&p("kappa"), None, "give kappa or (sound_speed, semichord, omega_alpha), not both"));
        }
        (Some(kp), None, None, None) => o.airspeed = Airspeed::Kappa(cx.positive(&p("kappa"), kp)?),
        (None, Some(a), Some(b), Some(w)) => {
            o.airspeed = Airspeed::Dimensional {
                sound_speed: cx.positive(&p("sound_speed"), a)?,
                semichord: cx.positive(&p("semichord"), b)?,
                omega_alpha: cx.positive(&p("omega_alpha"), w)?,
            }
        }
        (None, None, None, None) => {}
        _ => return Err(cx.err(&p("sound_speed"), None, "sound_speed, semichord and omega_alpha go together")),
    }
    let set = |key: &'static str, v: Option<f64>, dst: &mut f64| -> Result<(), SpecError> {
        if let Some(v) = v {
            *dst = cx.finite(&p(key), v)?;
        }
        Ok(())
    };
    set("c_m0", k.c_m0, &mut o.c_m0)?;
    let s = &mut o.structure;
    set("mu", k.mu, &mut s.mu)?;
    set("x_alpha", k.x_alpha, &mut s.x_alpha)?;
    set("a_h", k.a_h, &mut s.a_h)?;
    set("r_alpha", k.r_alpha, &mut s.r_alpha)?;
    set("omega_bar", k.omega_bar, &mut s.omega_bar)?;
    set("zeta_alpha", k.zeta_alpha, &mut s.zeta_alpha)?;
    set("zeta_xi", k.zeta_xi, &mut s.zeta_xi)?;
    if let Some(b) = k.pitch_rate_moment {
        o.pitch_rate_moment = b;
    }
    if let Some(c) = &k.chord_force {
        o.chord_force = match c.as_str() {
            "printed" => ChordForce::Printed,
            "forward" => ChordForce::Forward,
            other => return Err(cx.err(&p("chord_force"), None, format!("\"{other}\" is not one of \"printed\", \"forward\""))),
        };
    }
    Ok(o)
}

/// The tolerances given by `rtol` and `atol` keys over `base`: rtol alone sets both (the
/// absolute tolerance follows it), atol alone only itself.
pub(super) fn tolerances(base: Tolerances, rtol: Option<f64>, atol: Option<f64>) -> Tolerances {
    match (rtol, atol) {
        (Some(r), a) => Tolerances::new(r, a.unwrap_or(r)),
        (None, Some(a)) => Tolerances { atol: a, ..base },
        (None, None) => base,
    }
}

pub(super) fn settings(cx: &Ctx, k: &IntegratorKeys, at: &[&str]) -> Result<Settings, SpecError> {
    let mut s = Settings::default();
    let path = |key: &'static str| [at, &[key]].concat();
    if let Some(e) = k.events {
        s.switching = if e { Switching::Events } else { Switching::FromState };
    }
    s.tol = tolerances(s.tol, k.rtol, k.atol);
    if let Some(h) = k.max_step {
        s.h_max = cx.positive(&path("max_step"), h)?;
    }
    if let Some(b) = k.kinks {
        s.locate_kinks = b;
    }
    if let Some(n) = k.event_samples {
        s.event_samples = n;
    }
    s.options().validate().map_err(|e| cx.err(&path(e.name), None, e.to_string()))?;
    Ok(s)
}

/// `[run]`; `events`: the events table is written (its rows are kept too).
pub(super) fn run_config(cx: &Ctx, k: &RunKeys, events: bool) -> Result<RunConfig, SpecError> {
    let transient = k.transient.unwrap_or(2000.0);
    if let Some(why) = limits::transient_problem(transient) {
        return Err(cx.err(&["run", "transient"], None, why));
    }
    let record = k.record.unwrap_or(1000.0);
    if let Some(why) = limits::record_problem(record, events) {
        return Err(cx.err(&["run", "record"], None, why));
    }
    if k.crossings == Some(0) {
        return Err(cx.err(&["run", "crossings"], None, "must be >= 1"));
    }
    let aero = match k.aero.as_deref().unwrap_or("rest") {
        "rest" => AeroStart::Rest,
        "steady" => AeroStart::Steady,
        other => return Err(cx.err(&["run", "aero"], None, format!("\"{other}\" is not one of \"rest\", \"steady\""))),
    };
    let alpha_bound = cx.positive(&["run", "alpha_bound"], k.alpha_bound.unwrap_or(1.0))?;
    Ok(RunConfig { transient, record, crossings: k.crossings, aero, alpha_bound })
}

/// The tables: every one but `events` by default; for a basin grid only `runs` and
/// `basins` (every α maximum and section point of a million cells is opt-in).
pub(super) fn output_config(cx: &Ctx, k: &OutputKeys, basins: bool) -> Result<OutputConfig, SpecError> {
    let mut t = Tables { runs: true, maxima: !basins, poincare: !basins, basins: true, events: false };
    if let Some(list) = &k.tables {
        t = Tables { runs: false, maxima: false, poincare: false, basins: false, events: false };
        for name in list {
            match name.as_str() {
                "runs" => t.runs = true,
                "maxima" => t.maxima = true,
                "poincare" => t.poincare = true,
                "basins" => t.basins = true,
                "events" => t.events = true,
                other => {
                    return Err(cx.err(
                        &["output", "tables"],
                        None,
                        format!("unknown table \"{other}\" (runs, maxima, poincare, basins, events)"),
                    ));
                }
            }
        }
        t.runs = true; // the runs table is what every other table refers to
    }
    let section = match &k.section {
        Some(s) => section(cx, &["output", "section"], s)?,
        None => Section::ALPHA_MAXIMA,
    };
    Ok(OutputConfig { tables: t, section, plots: k.plots.unwrap_or(true), entropy_box: DEFAULT_ENTROPY_BOX })
}

/// A table the file lists that its kind never writes is refused: the user would look for
/// it in vain (only basin grids and sampled sweeps write `basins`).
pub(super) fn tables_apply(cx: &Ctx, k: &OutputKeys, kind: &Kind) -> Result<(), SpecError> {
    let listed = k.tables.as_ref().is_some_and(|l| l.iter().any(|n| n == "basins"));
    if listed && !matches!(kind, Kind::Basins { .. } | Kind::Samples { .. }) {
        return Err(cx.err(
            &["output", "tables"],
            None,
            format!("\"basins\" is written by basin grids and sampled sweeps only, not by this [{}] sweep", kind.table()),
        ));
    }
    Ok(())
}

/// The sweep's name: `name`, or the file's stem (`fallback` without one); it names the
/// default output folder `out/NAME`, so it must be a plain folder name.
pub(super) fn sweep_name(cx: &Ctx, name: Option<&str>, file: &str, fallback: &str) -> Result<String, SpecError> {
    let name = name.map(String::from).unwrap_or_else(|| {
        std::path::Path::new(file).file_stem().map(|s| s.to_string_lossy().into_owned()).unwrap_or_else(|| fallback.into())
    });
    if name.is_empty() || name == "." || name == ".." || name.contains(['/', '\\']) {
        return Err(cx.err(&["name"], None, "must be a plain folder name (not empty, not . or .., no / or \\)"));
    }
    Ok(name)
}

/// A Poincaré section `{ component, level, direction }` at `path`.
pub(super) fn section(cx: &Ctx, path: &[&str], s: &SectionKeys) -> Result<Section, SpecError> {
    let idx = s.component.strip_prefix('x').and_then(|n| n.parse::<usize>().ok()).filter(|n| (1..=16).contains(n));
    let Some(n) = idx else {
        return Err(cx.err(path, None, format!("component \"{}\" is not one of x1 .. x16", s.component)));
    };
    let level = cx.finite(path, s.level.unwrap_or(0.0))?;
    let rising = match s.direction.as_deref().unwrap_or("down") {
        "up" => true,
        "down" => false,
        other => return Err(cx.err(path, None, format!("direction \"{other}\" is not one of \"up\", \"down\""))),
    };
    Ok(Section { index: n - 1, level, rising })
}

/// The basin-entropy box of Daza et al. (2016): 5 × 5 cells, their choice.
pub const DEFAULT_ENTROPY_BOX: usize = 5;

/// `[output] entropy_box`: a basin grid's, at least 2 cells (a one-cell box has entropy
/// 0 whatever the basins) and no wider than the grid (else no box fits).
pub(super) fn entropy_box(cx: &Ctx, k: &OutputKeys, kind: &Kind) -> Result<usize, SpecError> {
    let Some(e) = k.entropy_box else { return Ok(DEFAULT_ENTROPY_BOX) };
    let at = ["output", "entropy_box"];
    let Kind::Basins { x, y, .. } = kind else {
        return Err(cx.err(&at, None, "applies to basin grids ([basins]) only"));
    };
    if e < 2 {
        return Err(cx.err(
            &at,
            None,
            format!("must be >= 2 cells (got {e}): a box of one cell has entropy 0 whatever the basins"),
        ));
    }
    let side = x.values.len().min(y.values.len());
    if e > side {
        return Err(cx.err(
            &at,
            None,
            format!("{e} cells is wider than the grid ({} x {} points): no box fits", x.values.len(), y.values.len()),
        ));
    }
    Ok(e)
}

/// `[classify]`; `run`: the `[run]` section (an extension adds to its record, within the
/// same memory bound), `events`: the events table is written.
pub(super) fn classify_config(
    cx: &Ctx,
    k: &ClassifyKeys,
    basins: bool,
    run: &RunConfig,
    events: bool,
) -> Result<ClassifyConfig, SpecError> {
    let p = |key: &'static str| ["classify", key];
    let extend_max = match k.extend_max {
        None => None,
        Some(e) if !(e.is_finite() && e >= 0.0) => {
            return Err(cx.err(&p("extend_max"), None, format!("must be finite and >= 0 s (got {e})")));
        }
        Some(e) => {
            if let Some(why) = limits::record_problem(run.record + e, events) {
                return Err(cx.err(&p("extend_max"), None, format!("record + extend_max: {why}")));
            }
            Some(e)
        }
    };
    let max_period = k.max_period.unwrap_or(8);
    if !(1..=64).contains(&max_period) {
        return Err(cx.err(&p("max_period"), None, format!("must be in 1..=64 (got {max_period})")));
    }
    let tolerance = cx.positive(&p("tolerance"), k.tolerance.unwrap_or(1e-5))?;
    let lyapunov = if k.lyapunov.unwrap_or(false) {
        let span = cx.positive(&p("lyapunov_span"), k.lyapunov_span.unwrap_or(20000.0))?;
        if let Some(why) = limits::span_problem(span) {
            return Err(cx.err(&p("lyapunov_span"), None, why));
        }
        let interval = cx.positive(&p("lyapunov_interval"), k.lyapunov_interval.unwrap_or(10.0))?;
        if interval > span {
            return Err(cx.err(
                &p("lyapunov_interval"),
                None,
                format!("{interval} s is longer than lyapunov_span = {span} s: no renormalisation would happen"),
            ));
        }
        let d0 = cx.positive(&p("lyapunov_d0"), k.lyapunov_d0.unwrap_or(1e-6))?;
        if d0 >= 1.0 {
            return Err(cx.err(&p("lyapunov_d0"), None, format!("must be below 1 (a small separation; got {d0})")));
        }
        Some(LyapunovConfig { span, interval, d0 })
    } else {
        only_with(
            cx,
            "lyapunov",
            &[
                ("lyapunov_span", k.lyapunov_span.is_some()),
                ("lyapunov_interval", k.lyapunov_interval.is_some()),
                ("lyapunov_d0", k.lyapunov_d0.is_some()),
            ],
        )?;
        None
    };
    let attractor_tolerance = cx.positive(&p("attractor_tolerance"), k.attractor_tolerance.unwrap_or(1e-3))?;
    let early_exit = if k.early_exit.unwrap_or(basins) {
        let matches = k.early_exit_matches.unwrap_or(DEFAULT_EARLY_EXIT_MATCHES);
        if !(2..=10_000).contains(&matches) {
            return Err(cx.err(&p("early_exit_matches"), None, format!("must be in 2..=10000 (got {matches})")));
        }
        let discovery = k.discovery.unwrap_or(DEFAULT_DISCOVERY);
        if discovery == 0 {
            return Err(cx.err(&p("discovery"), None, "must be at least 1 (or set early_exit = false)"));
        }
        Some(EarlyExitConfig {
            matches,
            tolerance: cx.positive(
                &p("early_exit_tolerance"),
                k.early_exit_tolerance.unwrap_or(EARLY_EXIT_CAPTURE * attractor_tolerance),
            )?,
            discovery,
            nonperiodic: k.early_exit_nonperiodic.unwrap_or(true),
        })
    } else {
        only_with(
            cx,
            "early_exit",
            &[
                ("early_exit_nonperiodic", k.early_exit_nonperiodic.is_some()),
                ("early_exit_matches", k.early_exit_matches.is_some()),
                ("early_exit_tolerance", k.early_exit_tolerance.is_some()),
                ("discovery", k.discovery.is_some()),
            ],
        )?;
        None
    };
    Ok(ClassifyConfig {
        max_period,
        tolerance,
        fixed_point_amplitude: cx.positive(&p("fixed_point_amplitude"), k.fixed_point_amplitude.unwrap_or(1e-4))?,
        attractor_tolerance,
        lyapunov,
        early_exit,
        continuation_tolerance: cx.positive(&p("continuation_tolerance"), k.continuation_tolerance.unwrap_or(0.25))?,
        extend_max,
    })
}

/// Refuses a `[classify]` key given without the switch it belongs to (`flag = true`):
/// it would be read and ignored.
fn only_with(cx: &Ctx, flag: &str, keys: &[(&'static str, bool)]) -> Result<(), SpecError> {
    match keys.iter().find(|(_, set)| *set) {
        Some((key, _)) => Err(cx.err(&["classify", key], None, format!("applies only with {flag} = true"))),
        None => Ok(()),
    }
}

/// Consecutive matching section points that stop a run by default.
pub const DEFAULT_EARLY_EXIT_MATCHES: u32 = 10;
/// The early exit's default tolerance in units of `attractor_tolerance`: a capture
/// radius around a stable cycle's section points, not the distance at which two
/// converged attractors are one. Measured at M = 0.3228 against full runs: 10 × (1e-2)
/// and 1 × (1e-3) give the same agreement (898 of 900 cells on 30 × 30, 9979 and 9978 of
/// 10,000 on 100 × 100, every difference on a basin boundary), and 10 × stops periodic
/// cells at s ≈ 650 instead of 1100 (0.70× the grid's RHS evaluations).
pub const EARLY_EXIT_CAPTURE: f64 = 10.0;
/// Discovery cells of a basin grid by default (per Mach number).
pub const DEFAULT_DISCOVERY: usize = 256;

/// The early exit needs a discovery pass: basin grids, sampled sweeps and fresh
/// bifurcation sweeps have one; a continuation chain (each run starts where the last ended) and a list do not.
pub(super) fn early_exit_applies(cx: &Ctx, c: &ClassifyConfig, kind: &Kind) -> Result<(), SpecError> {
    let ok = match kind {
        Kind::Basins { .. } | Kind::Samples { .. } => true,
        Kind::Bifurcation { axis: Some(_), .. } | Kind::Map { .. } => {
            if c.early_exit.is_some() {
                return Err(cx.err(
                    &["classify", "early_exit"],
                    None,
                    "applies to sweeps over Mach and initial conditions (its attractor library is kept per Mach number); a sweep over another parameter and a map run every run in full",
                ));
            }
            true
        }
        Kind::Bifurcation { continuation, .. } => *continuation == Continuation::Fresh,
        Kind::List { .. } => false,
    };
    if c.early_exit.is_some() && !ok {
        return Err(cx.err(
            &["classify", "early_exit"],
            None,
            "needs a basin grid or a fresh bifurcation sweep (continuation chains and lists run every run in full)",
        ));
    }
    Ok(())
}

pub(super) fn seed(cx: &Ctx, k: &SeedKeys, path: &[&str], index: Option<usize>, default: Seed) -> Result<Seed, SpecError> {
    let f = |v: Option<f64>, d: f64, key: &str| -> Result<f64, SpecError> {
        let v = v.unwrap_or(d);
        if v.is_finite() { Ok(v) } else { Err(cx.err(&[path, &[key]].concat(), index, format!("{v} is not a finite number"))) }
    };
    Ok(Seed {
        alpha0: f(k.alpha0, default.alpha0, "alpha0")?,
        alpha_dot0: f(k.alpha_dot0, default.alpha_dot0, "alpha_dot0")?,
        xi0: f(k.xi0, default.xi0, "xi0")?,
        xi_dot0: f(k.xi_dot0, default.xi_dot0, "xi_dot0")?,
    })
}

pub(super) const REST: Seed = Seed { alpha0: 0.0, alpha_dot0: 0.0, xi0: 0.0, xi_dot0: 0.0 };

pub(super) fn bifurcation(cx: &Ctx, b: &BifurcationKeys, model: &ModelOptions) -> Result<Kind, SpecError> {
    let parameter = match &b.parameter {
        None => Parameter::Mach,
        Some(name) => parameter(cx, &["bifurcation", "parameter"], name)?,
    };
    let (mach, axis) = if parameter == Parameter::Mach {
        for (key, given) in [("range", b.range.is_some()), ("values", b.values.is_some())] {
            if given {
                return Err(cx.err(
                    &["bifurcation", key],
                    None,
                    "is the axis of a sweep over another parameter (parameter = \"omega_bar\", ...); over Mach give mach = { from, to, points } or mach_values = [..]",
                ));
            }
        }
        let mach = match (&b.mach, &b.mach_values) {
            (Some(MachKeys::Range(r)), None) => cx.range(&["bifurcation", "mach"], r.from, r.to, r.points)?,
            (Some(MachKeys::One(m)), None) => vec![*m],
            (None, Some(v)) => {
                if v.is_empty() {
                    return Err(cx.err(&["bifurcation", "mach_values"], None, "the list is empty"));
                }
                v.clone()
            }
            _ => {
                return Err(cx.err(
                    &["bifurcation", "mach"],
                    None,
                    "give exactly one of mach = { from, to, points } or mach_values = [..]",
                ));
            }
        };
        let key = if b.mach.is_some() { "mach" } else { "mach_values" };
        for m in &mach {
            cx.mach(&["bifurcation", key], None, *m)?;
        }
        cx.distinct_mach(&["bifurcation", key], &mach)?;
        (mach, None)
    } else {
        let name = parameter.name();
        let m = match (&b.mach, &b.mach_values) {
            (Some(MachKeys::One(m)), None) => cx.mach(&["bifurcation", "mach"], None, *m)?,
            (None, None) => {
                return Err(cx.err(
                    &["bifurcation"],
                    None,
                    format!("a sweep over {name} runs at one Mach number: give mach = M"),
                ));
            }
            (_, Some(_)) | (Some(MachKeys::Range(_)), _) => {
                let key = if b.mach_values.is_some() { "mach_values" } else { "mach" };
                return Err(cx.err(
                    &["bifurcation", key],
                    None,
                    format!("the axis is {name} (parameter = \"{name}\"): give the one Mach number, mach = M, and the axis as range = {{ from, to, points }} or values = [..]"),
                ));
            }
        };
        let (key, values) = match (&b.range, &b.values) {
            (Some(r), None) => ("range", cx.range(&["bifurcation", "range"], r.from, r.to, r.points)?),
            (None, Some(v)) if v.is_empty() => return Err(cx.err(&["bifurcation", "values"], None, "the list is empty")),
            (None, Some(v)) => ("values", v.clone()),
            _ => {
                return Err(cx.err(
                    &["bifurcation", "parameter"],
                    None,
                    format!("give the values of {name} as exactly one of range = {{ from, to, points }} or values = [..]"),
                ));
            }
        };
        let at = ["bifurcation", key];
        distinct_values(cx, &at, name, &values)?;
        for v in &values {
            let v = cx.finite(&at, *v)?;
            point_problem(m, model, &[(parameter, v)]).map_err(|e| cx.err(&at, None, e))?;
        }
        (vec![m], Some(ParamAxis { parameter, values }))
    };
    let seeds = match &b.seeds {
        None => vec![Seed { alpha0: 0.05, ..REST }],
        Some(v) if v.is_empty() => return Err(cx.err(&["bifurcation", "seeds"], None, "the list is empty")),
        Some(v) => v.iter().map(|s| seed(cx, s, &["bifurcation", "seeds"], None, REST)).collect::<Result<_, _>>()?,
    };
    let continuation = match b.continuation.as_deref().unwrap_or("fresh") {
        "fresh" => Continuation::Fresh,
        "up" => Continuation::Up,
        "down" => Continuation::Down,
        "both" => Continuation::Both,
        other => {
            return Err(cx.err(
                &["bifurcation", "continuation"],
                None,
                format!("\"{other}\" is not one of \"fresh\", \"up\", \"down\", \"both\""),
            ));
        }
    };
    if b.chunk == Some(0) {
        return Err(cx.err(&["bifurcation", "chunk"], None, "must be >= 1"));
    }
    Ok(Kind::Bifurcation { mach, axis, seeds, continuation, chunk: b.chunk })
}

/// Refuses a sweep of more than [`MAX_RUNS`] runs from its count alone (`what`: how the
/// count is made up, e.g. "300 x 300 points"), before anything is checked point by point.
pub(super) fn at_most_max_runs(cx: &Ctx, path: &[&str], runs: usize, what: impl Fn() -> String) -> Result<(), SpecError> {
    if runs > MAX_RUNS {
        return Err(cx.err(
            path,
            None,
            format!("{}: {runs} runs is more than lbsweep plans at once in memory ({MAX_RUNS}); split the sweep", what()),
        ));
    }
    Ok(())
}

/// The parameter of key `name` (at `path`).
pub(super) fn parameter(cx: &Ctx, path: &[&str], name: &str) -> Result<Parameter, SpecError> {
    Parameter::parse(name).ok_or_else(|| cx.err(path, None, format!("\"{name}\" is not one of {}", Parameter::names())))
}

/// Refuses a value of an axis given twice (`name`: what the values are): the rows of the
/// tables are keyed by it.
pub(super) fn distinct_values(cx: &Ctx, path: &[&str], name: &str, list: &[f64]) -> Result<(), SpecError> {
    let mut sorted = list.to_vec();
    sorted.sort_by(f64::total_cmp);
    match sorted.windows(2).find(|w| w[0] == w[1]) {
        Some(w) => Err(cx.err(path, None, format!("{name} {} appears twice (after rounding to 12 decimals)", w[0]))),
        None => Ok(()),
    }
}

/// Why the model cannot be built at Mach `mach` with `overrides` written over `model`
/// (the message names the parameter at fault), if it cannot.
pub(super) fn point_problem(mach: f64, model: &ModelOptions, overrides: &[(Parameter, f64)]) -> Result<(), String> {
    let o = with_overrides(model, overrides);
    Params::at_mach(mach, &o).map(|_| ()).map_err(|e| {
        let at: Vec<String> = overrides.iter().map(|(p, v)| format!("{} = {v:?}", p.name())).collect();
        format!("at M = {mach}, {}: {e}", at.join(", "))
    })
}

/// `[[runs]]` and `[list]`; `events`: the events table is written.
pub(super) fn list(
    cx: &Ctx,
    runs: &[ListRunKeys],
    opts: Option<&ListKeys>,
    base: &Settings,
    run: &RunConfig,
    events: bool,
) -> Result<Kind, SpecError> {
    if runs.is_empty() {
        return Err(cx.err(&["runs"], None, "the list of runs is empty"));
    }
    if runs.len() > MAX_RUNS {
        return Err(cx.err(&["runs"], None, format!("{} runs is more than {MAX_RUNS}", runs.len())));
    }
    let mut out = Vec::with_capacity(runs.len());
    let mut trajectory_samples = 0.0;
    for (i, r) in runs.iter().enumerate() {
        let at = |k: &'static str| ["runs", k];
        let mach = cx.mach(&at("mach"), Some(i), r.mach)?;
        let seed = seed(
            cx,
            &SeedKeys { alpha0: r.alpha0, alpha_dot0: r.alpha_dot0, xi0: r.xi0, xi_dot0: r.xi_dot0 },
            &["runs"],
            Some(i),
            REST,
        )?;
        let mut settings = base.clone();
        if let Some(e) = r.events {
            settings.switching = if e { Switching::Events } else { Switching::FromState };
        }
        settings.tol = tolerances(settings.tol, r.rtol, r.atol);
        settings.options().validate().map_err(|e| cx.err(&at(e.name), Some(i), e.to_string()))?;
        let transient = r.transient.unwrap_or(run.transient);
        if let Some(why) = limits::transient_problem(transient) {
            return Err(cx.err(&at("transient"), Some(i), why));
        }
        let record = r.record.unwrap_or(run.record);
        let trajectory = r.trajectory.unwrap_or(false);
        if trajectory {
            trajectory_samples += record * limits::steps_per_s(settings.h_max);
            if trajectory_samples > limits::MAX_TRAJECTORY_SAMPLES {
                return Err(cx.err(&at("record"), Some(i), trajectory_problem(trajectory_samples)));
            }
        }
        if let Some(why) = limits::record_problem(record, events) {
            return Err(cx.err(&at("record"), Some(i), why));
        }
        let label = r.label.clone().unwrap_or_else(|| format!("run{i}"));
        if let Some(why) = label_problem(&label) {
            return Err(cx.err(&at("label"), Some(i), why));
        }
        if out.iter().any(|o: &ListRun| o.label == label) {
            return Err(cx.err(&at("label"), Some(i), format!("label \"{label}\" is used twice")));
        }
        out.push(ListRun { label, mach, seed, settings, transient, record, trajectory });
    }
    let find = |key: &'static str, l: &Option<String>| -> Result<Option<String>, SpecError> {
        match l {
            Some(l) if !out.iter().any(|r| &r.label == l) => {
                Err(cx.err(&["list", key], None, format!("no run is labelled \"{l}\"")))
            }
            other => Ok(other.clone()),
        }
    };
    let reference = find("reference", &opts.and_then(|o| o.reference.clone()))?;
    let cost_base = find("cost_base", &opts.and_then(|o| o.cost_base.clone()))?;
    Ok(Kind::List { runs: out, reference, cost_base })
}

/// The message for kept trajectories that would not fit in memory.
fn trajectory_problem(samples: f64) -> String {
    format!(
        "the kept trajectories (trajectory = true) would hold about {samples:.0} steps in memory, up to this run \
         (at most {:.0}, at {} steps per unit s or 1/max_step); shorten the records that keep one",
        limits::MAX_TRAJECTORY_SAMPLES,
        limits::STEPS_PER_S
    )
}

/// The structure must be usable at every Mach value of the sweep (e.g. a mass matrix
/// that `x_alpha` makes singular); the error names the `[model]` key at fault.
pub(super) fn structure_at_every_mach(cx: &Ctx, model: &ModelOptions, kind: &Kind) -> Result<(), SpecError> {
    model_at(cx, model, &kind.mach_values())
}

/// The model must be buildable at each Mach number of `mach`; the error names the
/// `[model]` key at fault.
pub(super) fn model_at(cx: &Ctx, model: &ModelOptions, mach: &[f64]) -> Result<(), SpecError> {
    for &m in mach {
        Params::at_mach(m, model).map_err(|e| {
            let key = match &e {
                ModelError::SingularMassMatrix { .. } => "x_alpha",
                ModelError::NonFinite { name, .. } | ModelError::OutOfDomain { name, .. } => name,
                _ => "",
            };
            if key.is_empty() { cx.err(&["model"], None, e.to_string()) } else { cx.err(&["model", key], None, e.to_string()) }
        })?;
    }
    Ok(())
}

/// The `[run]` and `[classify]` of a file that gives neither: what a task of an `[orbits]`
/// sweep carries (and does not use).
pub(super) fn defaults() -> (RunConfig, ClassifyConfig) {
    let cx = Ctx::new("(defaults)", "");
    let run = run_config(&cx, &RunKeys::default(), false).expect("the default [run] is valid");
    let classify = classify_config(&cx, &ClassifyKeys::default(), false, &run, false).expect("the default [classify] is valid");
    (run, classify)
}
