//! An `[orbits]` sweep: periodic orbits of the switching system solved by shooting and
//! continued in Mach ([`crate::analysis::orbit`]), from seeds — the Hopf point, the end of
//! a run of another sweep's output, or a given state. The file is checked here into an
//! [`OrbitsSpec`] (nothing is computed if it is bad); [`OrbitsSpec::branches`] lists the
//! independent continuations it asks for.
//!
//! Unlike the other kinds it has no runs to plan: its unit of work is a branch, whose
//! points depend on each other. `[model]`, `[integrator] rtol/atol` and `[output] plots`
//! apply; the run, classification and table keys of the other kinds do not and are
//! refused.

use super::base_ref::{RunFinal, RunKey, RunRef};
use super::check::{self, Ctx};
use super::component::Component;
use super::file::{OrbitsKeys, SweepFile};
use super::spec::SpecError;
use crate::analysis::orbit::{FLOW_TOLERANCES, flow_tolerances_problem};
use crate::analysis::section::Section;
use crate::analysis::stability::first_hopf;
use crate::model::ModelOptions;
use crate::ode::Tolerances;
use toml::Value;

/// What the coordinator finds for a seed `{ sweep, run_id | label }`: the run's final
/// state and clock, its Mach number and its period (`period_k`, when periodic).
#[derive(Clone, Debug, PartialEq)]
pub struct RunSeed {
    pub run: RunFinal,
    pub mach: f64,
    pub period_k: Option<u64>,
}

/// Reads a seed run of another sweep's output (the coordinator reads runs.parquet).
pub type SeedResolver<'a> = &'a dyn Fn(&RunRef) -> Result<RunSeed, String>;

/// Where a branch starts.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub enum Start {
    /// The small orbit of the first Hopf point along Mach.
    Hopf,
    /// A state (anywhere: it is carried onto the section first) at a Mach number.
    State { y: [f64; 16], tau_v: Option<f64>, mach: f64 },
}

/// One seed of the file.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct OrbitSeed {
    pub start: Start,
    /// Returns to the section per period.
    pub returns: usize,
    /// Continue towards higher Mach, lower, or both (a Hopf seed goes up its branch).
    pub directions: Vec<f64>,
    /// Where the seed came from (a run of a folder, "hopf", "state").
    pub source: String,
    /// The sweep folder of a run seed (its brute-force maxima go under the figure).
    pub folder: Option<String>,
}

/// A checked `[orbits]` sweep.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct OrbitsSpec {
    pub name: String,
    pub description: String,
    pub source: String,
    pub model: ModelOptions,
    pub tol: Tolerances,
    pub mach: (f64, f64),
    pub seeds: Vec<OrbitSeed>,
    pub section: Section,
    pub step: f64,
    pub max_step: f64,
    pub max_points: usize,
    pub branch_switch: bool,
    pub plots: bool,
}

/// Default first step of a branch (scaled arclength, [`crate::analysis::orbit::branch`]).
pub const DEFAULT_STEP: f64 = 2e-3;
/// Default largest step.
pub const DEFAULT_MAX_STEP: f64 = 0.05;
/// Default and largest number of points of one branch.
pub const DEFAULT_MAX_POINTS: usize = 400;
pub const MAX_POINTS: usize = 100_000;
/// Most seeds of one file, and most returns per period.
pub const MAX_SEEDS: usize = 64;
pub const MAX_RETURNS: usize = 64;

/// Does this sweep file declare `[orbits]`? (Parse errors are left to the parser.)
pub fn declares_orbits(text: &str) -> bool {
    toml::from_str::<toml::Table>(text).is_ok_and(|t| t.contains_key("orbits"))
}

impl OrbitsSpec {
    /// Parses and checks an `[orbits]` sweep file; `resolve` reads run seeds.
    pub fn parse(text: &str, file: &str, resolve: SeedResolver) -> Result<OrbitsSpec, SpecError> {
        let cx = Ctx::new(file, text);
        let raw: SweepFile = toml::from_str(text).map_err(|e| cx.toml_error(&e))?;
        let Some(o) = &raw.orbits else {
            return Err(cx.err(&["orbits"], None, "not an [orbits] sweep"));
        };
        let others = [
            ("bifurcation", raw.bifurcation.is_some()),
            ("basins", raw.basins.is_some()),
            ("samples", raw.samples.is_some()),
            ("map", raw.map.is_some()),
            ("runs", raw.runs.is_some()),
            ("list", raw.list.is_some()),
        ];
        if let Some((t, _)) = others.iter().find(|(_, on)| *on) {
            return Err(cx.err(&[t], None, "a sweep has exactly one kind: [orbits] cannot go with it"));
        }
        for (name, given) in [("run", raw.run != Default::default()), ("classify", raw.classify != Default::default())] {
            if given {
                return Err(cx.err(&[name], None, format!("[{name}] does not apply to an [orbits] sweep")));
            }
        }
        let i = &raw.integrator;
        if i.events.is_some() || i.max_step.is_some() || i.kinks.is_some() || i.event_samples.is_some() {
            return Err(cx.err(
                &["integrator"],
                None,
                "an [orbits] sweep takes only rtol and atol here (events and kinks are always located)",
            ));
        }
        if raw.output.tables.is_some() || raw.output.section.is_some() || raw.output.entropy_box.is_some() {
            return Err(cx.err(&["output"], None, "an [orbits] sweep writes orbits and bifurcations tables; [output] takes only plots (the section is [orbits] section)"));
        }
        let positive = |path: &[&str], v: f64| {
            if v.is_finite() && v > 0.0 { Ok(v) } else { Err(cx.err(path, None, format!("must be finite and > 0 (got {v})"))) }
        };
        let tol = Tolerances::new(i.rtol.unwrap_or(FLOW_TOLERANCES.rtol), i.atol.unwrap_or(FLOW_TOLERANCES.atol));
        if let Some((key, why)) = flow_tolerances_problem(tol) {
            return Err(cx.err(&["integrator", key], None, why));
        }
        let model = check::model_options(&cx, &raw.model)?;
        let mach = (cx.mach(&["orbits", "mach"], None, o.mach.from)?, cx.mach(&["orbits", "mach"], None, o.mach.to)?);
        if !(mach.0 < mach.1) {
            return Err(cx.err(&["orbits", "mach"], None, format!("from = {} must be below to = {}", mach.0, mach.1)));
        }
        // The structure is the same at every Mach number; the ends stand for the range.
        check::model_at(&cx, &model, &[mach.0, mach.1])?;
        let section = match &o.section {
            Some(s) => check::section(&cx, &["orbits", "section"], s)?,
            None => Section::ALPHA_MAXIMA,
        };
        let seeds = seeds(&cx, o, &model, mach, resolve)?;
        let step = positive(&["orbits", "step"], o.step.unwrap_or(DEFAULT_STEP))?;
        let max_step = positive(&["orbits", "max_step"], o.max_step.unwrap_or(DEFAULT_MAX_STEP.max(step)))?;
        if step > max_step {
            return Err(cx.err(&["orbits", "step"], None, format!("{step} is larger than max_step = {max_step}")));
        }
        let max_points = o.max_points.unwrap_or(DEFAULT_MAX_POINTS);
        if !(2..=MAX_POINTS).contains(&max_points) {
            return Err(cx.err(&["orbits", "max_points"], None, format!("{max_points} is outside 2 ..= {MAX_POINTS}")));
        }
        let name = check::sweep_name(&cx, raw.name.as_deref(), file, "orbits")?;
        Ok(OrbitsSpec {
            name,
            description: raw.description.clone().unwrap_or_default(),
            source: text.to_string(),
            model,
            tol,
            mach,
            seeds,
            section,
            step,
            max_step,
            max_points,
            branch_switch: o.branch_switch.unwrap_or(true),
            plots: raw.output.plots.unwrap_or(true),
        })
    }
}

fn seeds(
    cx: &Ctx,
    o: &OrbitsKeys,
    model: &ModelOptions,
    mach: (f64, f64),
    resolve: SeedResolver,
) -> Result<Vec<OrbitSeed>, SpecError> {
    let list: Vec<(Vec<&str>, &Value)> = match (&o.seed, &o.seeds) {
        (Some(v), None) => vec![(vec!["orbits", "seed"], v)],
        (None, Some(l)) if !l.is_empty() => l.iter().map(|v| (vec!["orbits", "seeds"], v)).collect(),
        (None, Some(_)) => return Err(cx.err(&["orbits", "seeds"], None, "is empty")),
        (None, None) => {
            return Err(cx.err(
                &["orbits"],
                None,
                "needs a seed: \"hopf\", { sweep, run_id }, { sweep, label } or { state, mach }",
            ));
        }
        (Some(_), Some(_)) => return Err(cx.err(&["orbits", "seeds"], None, "give seed or seeds, not both")),
    };
    if list.len() > MAX_SEEDS {
        return Err(cx.err(&["orbits", "seeds"], None, format!("{} seeds is more than {MAX_SEEDS}", list.len())));
    }
    let directions = match o.direction.as_deref() {
        None | Some("both") => vec![1.0, -1.0],
        Some("up") => vec![1.0],
        Some("down") => vec![-1.0],
        Some(d) => {
            return Err(cx.err(&["orbits", "direction"], None, format!("\"{d}\" is not one of \"both\", \"up\", \"down\"")));
        }
    };
    let returns = o.returns.map(|k| returns_ok(cx, &["orbits", "returns"], k)).transpose()?;
    let mut out: Vec<OrbitSeed> = Vec::new();
    for (path, v) in list {
        let s = seed(cx, &path, v, returns, &directions, mach, resolve)?;
        if s.start == Start::Hopf {
            if o.direction.as_deref() == Some("down") {
                return Err(cx.err(
                    &["orbits", "direction"],
                    None,
                    "a Hopf seed goes up its branch from the Hopf point (its amplitude grows): \"down\" has no branch to follow; use \"up\" or a state or run seed",
                ));
            }
            hopf_in_range(cx, &path, model, mach)?;
        }
        if let Some(i) = out.iter().position(|t| t.start == s.start && t.returns == s.returns) {
            return Err(cx.err(
                &path,
                None,
                format!(
                    "seed {} is seed {i} again (the same start and returns): it would compute the same branches twice",
                    out.len()
                ),
            ));
        }
        out.push(s);
    }
    Ok(out)
}

/// A Hopf seed needs a Hopf point (found without integrating, as `seed::hopf` finds it)
/// inside the continuation range: else the sweep would answer with orbits elsewhere.
fn hopf_in_range(cx: &Ctx, path: &[&str], model: &ModelOptions, mach: (f64, f64)) -> Result<(), SpecError> {
    let found = first_hopf(model).map_err(|e| cx.err(path, None, format!("the Hopf point cannot be found: {e}")))?;
    match found.crossing {
        None => Err(cx.err(
            path,
            None,
            "this model's fixed point does not lose stability in Table 1's Mach range: there is no Hopf point to start from",
        )),
        Some((m, _)) if !(mach.0..=mach.1).contains(&m) => Err(cx.err(
            path,
            None,
            format!("the Hopf point of this model is at M_H = {m:.7}, outside the continuation range {} .. {}", mach.0, mach.1),
        )),
        Some(_) => Ok(()),
    }
}

/// Why a seed's state is refused, if it is: each component must be finite and within the
/// bounds a base state obeys ([`Component::value_problem`]), whichever way it came.
pub fn state_problem(y: &[f64; 16]) -> Option<String> {
    Component::all().find_map(|c| c.value_problem(y[c.index()]).map(|why| format!("{}: {why}", c.state_name())))
}

/// Why a vortex clock τ_v is refused, if it is.
pub fn tau_v_problem(tau_v: f64) -> Option<String> {
    (!(tau_v.is_finite() && tau_v >= 0.0)).then(|| format!("tau_v must be finite and >= 0 (got {tau_v})"))
}

/// Why `returns` is refused, if it is.
pub fn returns_problem(k: usize) -> Option<String> {
    (!(1..=MAX_RETURNS).contains(&k)).then(|| format!("returns = {k} is outside 1 ..= {MAX_RETURNS}"))
}

fn returns_ok(cx: &Ctx, path: &[&str], k: usize) -> Result<usize, SpecError> {
    match returns_problem(k) {
        None => Ok(k),
        Some(why) => Err(cx.err(path, None, why)),
    }
}

fn seed(
    cx: &Ctx,
    path: &[&str],
    v: &Value,
    returns: Option<usize>,
    directions: &[f64],
    range: (f64, f64),
    resolve: SeedResolver,
) -> Result<OrbitSeed, SpecError> {
    let number = |key: &str, v: &Value| match v {
        Value::Float(f) => Ok(*f),
        Value::Integer(i) => Ok(*i as f64),
        other => Err(cx.err(path, None, format!("{key} must be a number (got {})", other.type_str()))),
    };
    let t = match v {
        Value::String(s) if s == "hopf" => {
            return Ok(OrbitSeed {
                start: Start::Hopf,
                returns: returns_ok(cx, path, returns.unwrap_or(1))?,
                directions: vec![1.0],
                source: "hopf".into(),
                folder: None,
            });
        }
        Value::Table(t) => t,
        Value::String(s) => return Err(cx.err(path, None, format!("unknown seed \"{s}\" (\"hopf\", or a table)"))),
        other => return Err(cx.err(path, None, format!("a seed is \"hopf\" or a table (got a {})", other.type_str()))),
    };
    for k in t.keys() {
        if !["sweep", "run_id", "label", "state", "mach", "tau_v", "returns"].contains(&k.as_str()) {
            return Err(cx.err(path, None, format!("unknown key {k} (sweep, run_id, label, state, mach, tau_v, returns)")));
        }
    }
    let own_returns = t
        .get("returns")
        .map(|r| {
            r.as_integer()
                .filter(|k| *k > 0)
                .map(|k| k as usize)
                .ok_or_else(|| cx.err(path, None, "returns must be a positive integer"))
        })
        .transpose()?;
    let in_range = |m: f64| {
        cx.mach(path, None, m)?;
        if (range.0..=range.1).contains(&m) {
            Ok(m)
        } else {
            Err(cx.err(
                path,
                None,
                format!("the seed's Mach number {m} is outside the continuation range {} .. {}", range.0, range.1),
            ))
        }
    };
    if let Some(sweep) = t.get("sweep") {
        let sweep = sweep.as_str().ok_or_else(|| cx.err(path, None, "sweep must be a folder path"))?.to_string();
        let run = match (t.get("run_id"), t.get("label")) {
            (Some(Value::Integer(n)), None) if *n >= 0 => RunKey::Id(*n as u64),
            (None, Some(Value::String(l))) => RunKey::Label(l.clone()),
            _ => {
                return Err(cx.err(
                    path,
                    None,
                    "a seed from a sweep names its run by exactly one of run_id (an integer) or label",
                ));
            }
        };
        if t.contains_key("state") || t.contains_key("mach") || t.contains_key("tau_v") {
            return Err(cx.err(path, None, "a seed from a sweep takes its state, clock and Mach number from the run"));
        }
        let found = resolve(&RunRef { sweep: sweep.clone(), run }).map_err(|e| cx.err(path, None, e))?;
        if let Some(why) = state_problem(&found.run.state) {
            return Err(cx.err(path, None, format!("{}: the final {why}", found.run.source)));
        }
        let k = own_returns.or(returns).or(found.period_k.map(|k| k as usize)).unwrap_or(1);
        return Ok(OrbitSeed {
            start: Start::State { y: found.run.state, tau_v: found.run.tau_v, mach: in_range(found.mach)? },
            returns: returns_ok(cx, path, k)?,
            directions: directions.to_vec(),
            source: found.run.source,
            folder: Some(sweep),
        });
    }
    let Some(Value::Array(a)) = t.get("state") else {
        return Err(cx.err(path, None, "a seed table needs sweep (with run_id or label) or state (16 numbers) with mach"));
    };
    if a.len() != 16 {
        return Err(cx.err(path, None, format!("state has {} numbers, not 16 (x1 .. x16)", a.len())));
    }
    let mut y = [0.0; 16];
    for (k, v) in a.iter().enumerate() {
        y[k] = number("state", v)?;
    }
    if let Some(why) = state_problem(&y) {
        return Err(cx.err(path, None, format!("state {why}")));
    }
    let mach = in_range(number("mach", t.get("mach").ok_or_else(|| cx.err(path, None, "a state seed needs its mach"))?)?)?;
    let tau_v = t.get("tau_v").map(|v| number("tau_v", v)).transpose()?;
    if let Some(why) = tau_v.and_then(tau_v_problem) {
        return Err(cx.err(path, None, why));
    }
    Ok(OrbitSeed {
        start: Start::State { y, tau_v, mach },
        returns: returns_ok(cx, path, own_returns.or(returns).unwrap_or(1))?,
        directions: directions.to_vec(),
        source: "state".into(),
        folder: None,
    })
}
