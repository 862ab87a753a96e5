//! A checked sweep: [`SweepSpec::parse`] reads the TOML ([`super::file`]), fills the
//! defaults of MODEL.md and of the integrator, and checks every value. A bad file is one
//! [`SpecError`] naming the file, the line and the key; nothing downstream sees it.

use serde::{Deserialize, Serialize};

use super::file::*;
use crate::analysis::section::Section;
use crate::error::ModelError;
use crate::model::table1::Table1Row;
use crate::model::{AeroStart, Airspeed, ChordForce, ModelOptions, Params, Switching};
use crate::run::Settings;

/// A sweep file that cannot be used: where and why.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error(
    "{file}:{}{}{message}",
    line.map(|l| format!("{l}: ")).unwrap_or_else(|| " ".into()),
    if key.is_empty() { String::new() } else { format!("{key}: ") }
)]
pub struct SpecError {
    pub file: String,
    pub line: Option<usize>,
    /// The key (dotted path) at fault; empty for syntax errors.
    pub key: String,
    pub message: String,
}

/// How a bifurcation sweep starts each Mach value.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum Continuation {
    /// Every Mach value from every seed.
    Fresh,
    /// Increasing Mach, each value starting from the previous one's final state.
    Up,
    /// Decreasing Mach, likewise.
    Down,
    /// Both Up and Down (reveals hysteresis).
    Both,
}

/// An initial condition of the structure; the aero states start as `[run] aero` says.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Seed {
    pub alpha0: f64,
    pub alpha_dot0: f64,
    pub xi0: f64,
    pub xi_dot0: f64,
}

/// An initial-condition component a basin axis can vary.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum IcComponent {
    Alpha0,
    AlphaDot0,
    Xi0,
    XiDot0,
}

impl IcComponent {
    pub fn name(self) -> &'static str {
        match self {
            IcComponent::Alpha0 => "alpha0",
            IcComponent::AlphaDot0 => "alpha_dot0",
            IcComponent::Xi0 => "xi0",
            IcComponent::XiDot0 => "xi_dot0",
        }
    }

    fn parse(s: &str) -> Option<Self> {
        [IcComponent::Alpha0, IcComponent::AlphaDot0, IcComponent::Xi0, IcComponent::XiDot0].into_iter().find(|c| c.name() == s)
    }

    pub fn set(self, seed: &mut Seed, v: f64) {
        match self {
            IcComponent::Alpha0 => seed.alpha0 = v,
            IcComponent::AlphaDot0 => seed.alpha_dot0 = v,
            IcComponent::Xi0 => seed.xi0 = v,
            IcComponent::XiDot0 => seed.xi_dot0 = v,
        }
    }
}

/// One basin axis.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Axis {
    pub component: IcComponent,
    pub values: Vec<f64>,
}

/// One run of a list sweep.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ListRun {
    pub label: String,
    pub mach: f64,
    pub seed: Seed,
    pub settings: Settings,
    pub transient: f64,
    pub record: f64,
    pub trajectory: bool,
}

/// What the sweep varies.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub enum Kind {
    Bifurcation { mach: Vec<f64>, seeds: Vec<Seed>, continuation: Continuation, chunk: Option<usize> },
    Basins { mach: f64, x: Axis, y: Axis, base: Seed, block: usize },
    List { runs: Vec<ListRun>, reference: Option<String>, cost_base: Option<String> },
}

/// What every run integrates.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RunConfig {
    /// Span discarded before recording (s).
    pub transient: f64,
    /// Recording span after the transient (s); with `crossings`, the cap.
    pub record: f64,
    /// Stop recording after this many section crossings.
    pub crossings: Option<u64>,
    pub aero: AeroStart,
    /// |α| beyond this (rad) means diverged.
    pub alpha_bound: f64,
}

/// The tables written.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub struct Tables {
    pub runs: bool,
    pub maxima: bool,
    pub poincare: bool,
    pub basins: bool,
    pub events: bool,
}

/// Output choices.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct OutputConfig {
    pub tables: Tables,
    pub section: Section,
    pub plots: bool,
}

/// Largest Lyapunov exponent by two-trajectory renormalisation.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct LyapunovConfig {
    pub span: f64,
    pub interval: f64,
    pub d0: f64,
}

/// Attractor classification settings.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ClassifyConfig {
    pub max_period: u32,
    /// Section points closer than this (max-norm over the 16 states) are the same point.
    pub tolerance: f64,
    /// α range (rad) below which the run has reached a fixed point.
    pub fixed_point_amplitude: f64,
    /// Distance under which two runs' attractors are the same (attractor ids).
    pub attractor_tolerance: f64,
    pub lyapunov: Option<LyapunovConfig>,
}

/// A checked sweep.
#[derive(Debug, Clone, PartialEq)]
pub struct SweepSpec {
    pub name: String,
    pub description: String,
    /// The file's text (kept in the output metadata).
    pub source: String,
    pub model: ModelOptions,
    pub settings: Settings,
    pub run: RunConfig,
    pub output: OutputConfig,
    pub classify: ClassifyConfig,
    pub kind: Kind,
}

/// Locates the line of a key path in TOML text: the `[table]` (or the `index`-th
/// `[[table]]`) header, then the first line in it that starts with the key.
fn locate(text: &str, path: &[&str], index: Option<usize>) -> Option<usize> {
    let (table, key) = match path {
        [] => return None,
        [k] => {
            // A table named by itself: its header line; else a top-level key.
            let header = text.lines().position(|l| {
                let l = l.trim();
                l == format!("[{k}]") || l == format!("[[{k}]]")
            });
            if let Some(n) = header {
                return Some(n + 1);
            }
            ("", *k)
        }
        [t, k, ..] => (*t, *k),
    };
    let mut current = String::new();
    let mut seen = 0usize;
    let mut header_line = None;
    for (n, raw) in text.lines().enumerate() {
        let l = raw.trim();
        if let Some(h) = l.strip_prefix("[[").and_then(|r| r.split("]]").next()) {
            current = h.trim().to_string();
            if current == table {
                if index == Some(seen) {
                    header_line = Some(n + 1);
                }
                seen += 1;
            }
            continue;
        }
        if let Some(h) = l.strip_prefix('[').and_then(|r| r.split(']').next()) {
            current = h.trim().to_string();
            if current == table && index.is_none() {
                header_line = Some(n + 1);
            }
            continue;
        }
        let in_table = current == table && (index.is_none() || Some(seen) == index.map(|i| i + 1));
        if in_table
            && (l.starts_with(&format!("{key} ")) || l.starts_with(&format!("{key}=")) || l.starts_with(&format!("{key}.")))
        {
            return Some(n + 1);
        }
    }
    header_line
}

/// The dotted key whose value starts at byte `at`: the `[table]` header above it, the
/// key of its line, and for an inline table the key just before the value.
fn key_at(text: &str, at: usize) -> String {
    let before = &text[..at];
    let line_start = before.rfind('\n').map_or(0, |i| i + 1);
    let line = &text[line_start..text[line_start..].find('\n').map_or(text.len(), |i| line_start + i)];
    let table = before[..line_start]
        .lines()
        .rev()
        .find_map(|l| l.trim().strip_prefix('[').map(|h| h.trim_matches(|c| c == '[' || c == ']').trim().to_string()))
        .unwrap_or_default();
    let Some(eq) = line.find('=') else { return table };
    let mut key = line[..eq].trim().to_string();
    // Inside an inline table: the last `name =` before the value.
    let upto = &text[line_start..at];
    if let Some(brace) = upto.find('{') {
        if let Some(inner) = upto[brace + 1..].rsplit(',').next().and_then(|s| s.split('=').next()) {
            if !inner.trim().is_empty() {
                key = format!("{key}.{}", inner.trim());
            }
        }
    }
    if key.is_empty() || key.starts_with('[') {
        return table;
    }
    if table.is_empty() { key } else { format!("{table}.{key}") }
}

/// Builds errors for one file.
struct Ctx<'a> {
    file: &'a str,
    text: &'a str,
}

impl Ctx<'_> {
    fn err(&self, path: &[&str], index: Option<usize>, message: impl Into<String>) -> SpecError {
        let key = match index {
            Some(i) => format!("{}[{i}].{}", path[0], path[1..].join(".")),
            None => path.join("."),
        };
        SpecError { file: self.file.to_string(), line: locate(self.text, path, index), key, message: message.into() }
    }

    fn finite(&self, path: &[&str], v: f64) -> Result<f64, SpecError> {
        if v.is_finite() { Ok(v) } else { Err(self.err(path, None, format!("{v} is not a finite number"))) }
    }

    fn positive(&self, path: &[&str], v: f64) -> Result<f64, SpecError> {
        if v.is_finite() && v > 0.0 { Ok(v) } else { Err(self.err(path, None, format!("must be finite and > 0 (got {v})"))) }
    }

    fn mach(&self, path: &[&str], index: Option<usize>, m: f64) -> Result<f64, SpecError> {
        Table1Row::at_mach(m).map(|_| m).map_err(|e| self.err(path, index, e.to_string()))
    }

    fn range(&self, path: &[&str], from: f64, to: f64, points: usize) -> Result<Vec<f64>, SpecError> {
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
        // Rounded to 12 decimals so that `mach = 0.3208` in a query finds the grid value.
        let at = |i: usize| if points == 1 { from } else { from + (to - from) * i as f64 / (points - 1) as f64 };
        Ok((0..points).map(|i| (at(i) * 1e12).round() / 1e12).collect())
    }
}

impl SweepSpec {
    /// Parses and checks a sweep file. `file` names it in errors.
    pub fn parse(text: &str, file: &str) -> Result<SweepSpec, SpecError> {
        let raw: SweepFile = toml::from_str(text).map_err(|e| {
            let start = e.span().map(|s| s.start.min(text.len()));
            let line = start.map(|s| text[..s].matches('\n').count() + 1);
            let key = start.map(|s| key_at(text, s)).unwrap_or_default();
            SpecError { file: file.to_string(), line, key, message: e.message().trim().to_string() }
        })?;
        let cx = Ctx { file, text };
        let model = model_options(&cx, &raw.model)?;
        let settings = settings(&cx, &raw.integrator, &["integrator"])?;
        let run = run_config(&cx, &raw.run)?;
        let output = output_config(&cx, &raw.output)?;
        let classify = classify_config(&cx, &raw.classify)?;
        let kinds = [raw.bifurcation.is_some(), raw.basins.is_some(), raw.runs.is_some()].iter().filter(|b| **b).count();
        if kinds != 1 {
            return Err(SpecError {
                file: file.to_string(),
                line: None,
                key: String::new(),
                message: format!(
                    "a sweep has exactly one of [bifurcation], [basins] or [[runs]] (found {kinds}); see sweeps/README.md"
                ),
            });
        }
        if raw.list.is_some() && raw.runs.is_none() {
            return Err(cx.err(&["list"], None, "[list] options need [[runs]]"));
        }
        let kind = if let Some(b) = &raw.bifurcation {
            bifurcation(&cx, b)?
        } else if let Some(b) = &raw.basins {
            basins(&cx, b)?
        } else {
            list(&cx, raw.runs.as_deref().unwrap_or(&[]), raw.list.as_ref(), &settings, &run)?
        };
        let runs = kind_run_count(&kind);
        if runs > MAX_RUNS {
            return Err(SpecError {
                file: file.to_string(),
                line: locate(text, &[kind.name()], None),
                key: kind.name().to_string(),
                message: format!("{runs} runs is more than lbsweep plans at once ({MAX_RUNS}); split the sweep"),
            });
        }
        // The structure must be usable at every Mach value of the sweep.
        for m in kind.mach_values() {
            Params::at_mach(m, &model).map_err(|e| {
                let key = match &e {
                    ModelError::SingularMassMatrix { .. } => "x_alpha",
                    ModelError::NonFinite { name, .. } | ModelError::OutOfDomain { name, .. } => name,
                    _ => "",
                };
                if key.is_empty() {
                    cx.err(&["model"], None, e.to_string())
                } else {
                    cx.err(&["model", key], None, e.to_string())
                }
            })?;
        }
        let name = raw.name.clone().unwrap_or_else(|| {
            std::path::Path::new(file).file_stem().map(|s| s.to_string_lossy().into_owned()).unwrap_or_else(|| "sweep".into())
        });
        if name.is_empty() || name == "." || name == ".." || name.contains(['/', '\\']) {
            return Err(cx.err(&["name"], None, "must be a plain folder name (not empty, not . or .., no / or \\)"));
        }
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

    /// Number of runs the sweep makes.
    pub fn run_count(&self) -> usize {
        kind_run_count(&self.kind)
    }
}

/// The most runs one sweep may plan (a plan is held in memory).
pub const MAX_RUNS: usize = 10_000_000;

fn kind_run_count(kind: &Kind) -> usize {
    match kind {
        Kind::Bifurcation { mach, seeds, continuation, .. } => {
            mach.len() * seeds.len() * if *continuation == Continuation::Both { 2 } else { 1 }
        }
        Kind::Basins { x, y, .. } => x.values.len() * y.values.len(),
        Kind::List { runs, .. } => runs.len(),
    }
}

impl Kind {
    pub fn mach_values(&self) -> Vec<f64> {
        match self {
            Kind::Bifurcation { mach, .. } => mach.clone(),
            Kind::Basins { mach, .. } => vec![*mach],
            Kind::List { runs, .. } => runs.iter().map(|r| r.mach).collect(),
        }
    }

    pub fn name(&self) -> &'static str {
        match self {
            Kind::Bifurcation { .. } => "bifurcation",
            Kind::Basins { .. } => "basins",
            Kind::List { .. } => "list",
        }
    }
}

fn model_options(cx: &Ctx, k: &ModelKeys) -> Result<ModelOptions, SpecError> {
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

fn settings(cx: &Ctx, k: &IntegratorKeys, at: &[&str]) -> Result<Settings, SpecError> {
    let mut s = Settings::default();
    let path = |key: &'static str| [at, &[key]].concat();
    if let Some(e) = k.events {
        s.switching = if e { Switching::Events } else { Switching::FromState };
    }
    if let Some(r) = k.rtol {
        s.rtol = r;
        s.atol = r;
    }
    if let Some(a) = k.atol {
        s.atol = a;
    }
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

fn run_config(cx: &Ctx, k: &RunKeys) -> Result<RunConfig, SpecError> {
    let transient = k.transient.unwrap_or(2000.0);
    if !(transient.is_finite() && transient >= 0.0) {
        return Err(cx.err(&["run", "transient"], None, format!("must be finite and >= 0 (got {transient})")));
    }
    let record = cx.positive(&["run", "record"], k.record.unwrap_or(1000.0))?;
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

fn output_config(cx: &Ctx, k: &OutputKeys) -> Result<OutputConfig, SpecError> {
    let mut t = Tables { runs: true, maxima: true, poincare: true, basins: true, events: false };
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
    let mut section = Section::ALPHA_MAXIMA;
    if let Some(s) = &k.section {
        let idx = s.component.strip_prefix('x').and_then(|n| n.parse::<usize>().ok()).filter(|n| (1..=16).contains(n));
        let Some(n) = idx else {
            return Err(cx.err(&["output", "section"], None, format!("component \"{}\" is not one of x1 .. x16", s.component)));
        };
        let level = cx.finite(&["output", "section"], s.level.unwrap_or(0.0))?;
        let rising = match s.direction.as_deref().unwrap_or("down") {
            "up" => true,
            "down" => false,
            other => {
                return Err(cx.err(
                    &["output", "section"],
                    None,
                    format!("direction \"{other}\" is not one of \"up\", \"down\""),
                ));
            }
        };
        section = Section { index: n - 1, level, rising };
    }
    Ok(OutputConfig { tables: t, section, plots: k.plots.unwrap_or(true) })
}

fn classify_config(cx: &Ctx, k: &ClassifyKeys) -> Result<ClassifyConfig, SpecError> {
    let p = |key: &'static str| ["classify", key];
    let max_period = k.max_period.unwrap_or(8);
    if !(1..=64).contains(&max_period) {
        return Err(cx.err(&p("max_period"), None, format!("must be in 1..=64 (got {max_period})")));
    }
    let tolerance = cx.positive(&p("tolerance"), k.tolerance.unwrap_or(1e-5))?;
    let lyapunov = if k.lyapunov.unwrap_or(false) {
        Some(LyapunovConfig {
            span: cx.positive(&p("lyapunov_span"), k.lyapunov_span.unwrap_or(20000.0))?,
            interval: cx.positive(&p("lyapunov_interval"), k.lyapunov_interval.unwrap_or(10.0))?,
            d0: cx.positive(&p("lyapunov_d0"), k.lyapunov_d0.unwrap_or(1e-6))?,
        })
    } else {
        None
    };
    Ok(ClassifyConfig {
        max_period,
        tolerance,
        fixed_point_amplitude: cx.positive(&p("fixed_point_amplitude"), k.fixed_point_amplitude.unwrap_or(1e-4))?,
        attractor_tolerance: cx.positive(&p("attractor_tolerance"), k.attractor_tolerance.unwrap_or(1e-3))?,
        lyapunov,
    })
}

fn seed(cx: &Ctx, k: &SeedKeys, path: &[&str], index: Option<usize>, default: Seed) -> Result<Seed, SpecError> {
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

const REST: Seed = Seed { alpha0: 0.0, alpha_dot0: 0.0, xi0: 0.0, xi_dot0: 0.0 };

fn bifurcation(cx: &Ctx, b: &BifurcationKeys) -> Result<Kind, SpecError> {
    let mach = match (&b.mach, &b.mach_values) {
        (Some(r), None) => cx.range(&["bifurcation", "mach"], r.from, r.to, r.points)?,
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
    for m in &mach {
        cx.mach(&["bifurcation", if b.mach.is_some() { "mach" } else { "mach_values" }], None, *m)?;
    }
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
    Ok(Kind::Bifurcation { mach, seeds, continuation, chunk: b.chunk })
}

fn axis(cx: &Ctx, a: &AxisKeys, name: &'static str, default: IcComponent) -> Result<Axis, SpecError> {
    let component = match &a.component {
        None => default,
        Some(c) => IcComponent::parse(c).ok_or_else(|| {
            cx.err(&["basins", name], None, format!("component \"{c}\" is not one of alpha0, alpha_dot0, xi0, xi_dot0"))
        })?,
    };
    Ok(Axis { component, values: cx.range(&["basins", name], a.from, a.to, a.points)? })
}

fn basins(cx: &Ctx, b: &BasinsKeys) -> Result<Kind, SpecError> {
    let mach = cx.mach(&["basins", "mach"], None, b.mach)?;
    let x = axis(cx, &b.x, "x", IcComponent::Alpha0)?;
    let y = axis(cx, &b.y, "y", IcComponent::Xi0)?;
    if x.component == y.component {
        return Err(cx.err(&["basins", "y"], None, format!("both axes vary {}", x.component.name())));
    }
    let base = match &b.base {
        Some(s) => seed(cx, s, &["basins", "base"], None, REST)?,
        None => REST,
    };
    if b.block == Some(0) {
        return Err(cx.err(&["basins", "block"], None, "must be >= 1"));
    }
    Ok(Kind::Basins { mach, x, y, base, block: b.block.unwrap_or(50) })
}

fn list(cx: &Ctx, runs: &[ListRunKeys], opts: Option<&ListKeys>, base: &Settings, run: &RunConfig) -> Result<Kind, SpecError> {
    if runs.is_empty() {
        return Err(cx.err(&["runs"], None, "the list of runs is empty"));
    }
    let mut out = Vec::with_capacity(runs.len());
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
        if let Some(t) = r.rtol {
            settings.rtol = t;
            settings.atol = r.atol.unwrap_or(t);
        } else if let Some(a) = r.atol {
            settings.atol = a;
        }
        settings.options().validate().map_err(|e| cx.err(&at(e.name), Some(i), e.to_string()))?;
        let transient = r.transient.unwrap_or(run.transient);
        if !(transient.is_finite() && transient >= 0.0) {
            return Err(cx.err(&at("transient"), Some(i), format!("must be finite and >= 0 (got {transient})")));
        }
        let record = r.record.unwrap_or(run.record);
        if !(record.is_finite() && record > 0.0) {
            return Err(cx.err(&at("record"), Some(i), format!("must be finite and > 0 (got {record})")));
        }
        let label = r.label.clone().unwrap_or_else(|| format!("run{i}"));
        if out.iter().any(|o: &ListRun| o.label == label) {
            return Err(cx.err(&at("label"), Some(i), format!("label \"{label}\" is used twice")));
        }
        out.push(ListRun { label, mach, seed, settings, transient, record, trajectory: r.trajectory.unwrap_or(false) });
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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn defaults_fill_a_minimal_bifurcation() {
        let s = SweepSpec::parse("[bifurcation]\nmach = { from = 0.31, to = 0.32, points = 11 }\n", "t.toml").unwrap();
        assert_eq!(s.name, "t");
        assert_eq!(s.run_count(), 11);
        assert_eq!(s.settings.rtol, 1e-8);
        assert_eq!(s.output.section, Section::ALPHA_MAXIMA);
        match s.kind {
            Kind::Bifurcation { mach, continuation, .. } => {
                assert_eq!(continuation, Continuation::Fresh);
                assert!((mach[10] - 0.32).abs() < 1e-15 && (mach[1] - 0.311).abs() < 1e-12);
            }
            k => panic!("{k:?}"),
        }
    }

    #[test]
    fn errors_name_line_and_key() {
        let e = SweepSpec::parse("[bifurcation]\nmach = { from = 0.31, to = 0.9, points = 3 }\n", "f.toml").unwrap_err();
        assert_eq!(e.line, Some(2));
        assert_eq!(e.key, "bifurcation.mach");
        assert!(e.to_string().starts_with("f.toml:2: bifurcation.mach: Mach number 0.9"), "{e}");
        let e = SweepSpec::parse("[run]\ntransient = 10\nbogus = 1\n[bifurcation]\nmach_values=[0.31]\n", "f.toml").unwrap_err();
        assert_eq!(e.line, Some(3), "{e}");
        assert!(e.message.contains("bogus"), "{e}");
        let e = SweepSpec::parse("[run]\ntransient = \"long\"\n[bifurcation]\nmach_values=[0.31]\n", "f.toml").unwrap_err();
        assert_eq!((e.line, e.key.as_str()), (Some(2), "run.transient"), "{e}");
        let e = SweepSpec::parse("[bifurcation]\nmach = { from = 0.31, to = \"x\", points = 3 }\n", "f.toml").unwrap_err();
        assert_eq!((e.line, e.key.as_str()), (Some(2), "bifurcation.mach.to"), "{e}");
        let e = SweepSpec::parse("[[runs]]\nmach = 0.31\n[[runs]]\nmach = 0.2\n", "f.toml").unwrap_err();
        assert_eq!((e.line, e.key.as_str()), (Some(4), "runs[1].mach"), "{e}");
    }
}
