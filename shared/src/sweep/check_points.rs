//! Checking the initial-condition points of basin grids (`[basins]`) and sampled sweeps
//! (`[samples]`): their Mach numbers, the axes or ranges over any of the 16 states
//! ([`Component`]), and the base state the points are set on. Each failure is a
//! [`SpecError`] at its key (`basins.base.x10`, `samples.ranges.x13`, `run.aero`).
//!
//! A base is `"rest"` (docs/model.md §9), `"steady"` (the fixed point of the coupled system at
//! each Mach number of the sweep, as `analysis::stability::equilibrium` finds it), the
//! final state of a run of another sweep's output (read by the caller's
//! [`BaseResolver`]: the library reads no tables), or explicit values (unlisted states at
//! rest). A base giving only x13 … x16 under axes or ranges of x13 … x16 is a seed: its
//! points start as seeds always have, the aerodynamic states as `[run] aero` says [D9].
//! Any other point is a full 16-state start, which `[run] aero = "steady"` cannot apply to
//! (it would overwrite the aerodynamic states the base or an axis sets): that is an error.

use toml::Value;

use super::base_ref::{BaseResolver, RunKey, RunRef};
use super::check::Ctx;
use super::component::{COMPONENT_NAMES, Component};
use super::file::{AxisKeys, BaseKeys, BasinsKeys, MachKeys, SamplesKeys};
use super::limits::MAX_RUNS;
use super::sequence::Sequence;
use super::spec::{Axis, GridBase, Kind, Seed, SpecError};
use super::start::{BaseState, rest_state};
use crate::analysis::stability::equilibrium;
use crate::model::{AeroStart, ModelOptions, Params};

const REST: Seed = Seed { alpha0: 0.0, alpha_dot0: 0.0, xi0: 0.0, xi_dot0: 0.0 };

/// What a `base` key says, before the axes or ranges are known.
pub(super) enum BaseGiven {
    /// Nothing, `"rest"` or only x13 … x16: a seed.
    Seed { seed: Seed, source: &'static str },
    /// A full state for each Mach value.
    States(Vec<BaseState>),
}

impl BaseGiven {
    /// The full state of each Mach value (`n` of them), a seed-like base at rest elsewhere;
    /// `aero` as [`BaseState::aero`].
    fn states(self, n: usize, aero: Option<AeroStart>) -> Vec<BaseState> {
        match self {
            BaseGiven::Seed { seed, source } => {
                let mut state = rest_state();
                state[12..].copy_from_slice(&[seed.alpha0, seed.alpha_dot0, seed.xi0, seed.xi_dot0]);
                vec![BaseState { source: source.to_string(), state, tau_v0: None, aero }; n]
            }
            BaseGiven::States(v) => v,
        }
    }
}

/// The Mach values of `table`: `mach = M`, `mach = { from, to, points }` or `mach_values`.
fn mach_list(cx: &Ctx, table: &'static str, mach: &Option<MachKeys>, values: &Option<Vec<f64>>) -> Result<Vec<f64>, SpecError> {
    let (list, key) = match (mach, values) {
        (Some(MachKeys::One(m)), None) => (vec![*m], "mach"),
        (Some(MachKeys::Range(r)), None) => (cx.range(&[table, "mach"], r.from, r.to, r.points)?, "mach"),
        (None, Some(v)) if v.is_empty() => return Err(cx.err(&[table, "mach_values"], None, "the list is empty")),
        (None, Some(v)) => (v.clone(), "mach_values"),
        _ => {
            return Err(cx.err(
                &[table, "mach"],
                None,
                "give exactly one of mach = M, mach = { from, to, points } or mach_values = [..]",
            ));
        }
    };
    for m in &list {
        cx.mach(&[table, key], None, *m)?;
    }
    // One grid or sample set per Mach value.
    cx.distinct_mach(&[table, key], &list)?;
    Ok(list)
}

fn number(cx: &Ctx, path: &[&str], v: &Value) -> Result<f64, SpecError> {
    match v {
        Value::Float(f) => Ok(*f),
        Value::Integer(i) => Ok(*i as f64),
        other => Err(cx.err(path, None, format!("must be a number (got {})", other.type_str()))),
    }
}

/// A TOML value as the user wrote it (an integer as `-1`, not `Integer(-1)`).
fn shown(v: &Value) -> String {
    match v {
        Value::Integer(i) => i.to_string(),
        Value::Float(f) => f.to_string(),
        Value::Boolean(b) => b.to_string(),
        Value::String(s) => format!("{s:?}"),
        other => format!("a {}", other.type_str()),
    }
}

fn text<'v>(cx: &Ctx, path: &[&str], v: &'v Value) -> Result<&'v str, SpecError> {
    v.as_str().ok_or_else(|| cx.err(path, None, format!("must be a string (got {})", v.type_str())))
}

/// The `base` key of `table` at the sweep's Mach values.
pub(super) fn base(
    cx: &Ctx,
    table: &'static str,
    keys: &Option<BaseKeys>,
    mach: &[f64],
    model: &ModelOptions,
    resolve: BaseResolver,
) -> Result<BaseGiven, SpecError> {
    let at = [table, "base"];
    let t = match keys {
        None => return Ok(BaseGiven::Seed { seed: REST, source: "rest" }),
        Some(BaseKeys::Named(n)) if n == "rest" => return Ok(BaseGiven::Seed { seed: REST, source: "rest" }),
        Some(BaseKeys::Named(n)) if n == "steady" => {
            let mut v = Vec::with_capacity(mach.len());
            for m in mach {
                let p = Params::at_mach(*m, model).map_err(|e| cx.err(&at, None, e.to_string()))?;
                let (_, y) = equilibrium(&p).map_err(|e| cx.err(&at, None, format!("no steady state at M = {m}: {e}")))?;
                v.push(BaseState { source: "steady".into(), state: y, tau_v0: None, aero: None });
            }
            return Ok(BaseGiven::States(v));
        }
        Some(BaseKeys::Named(n)) => {
            return Err(cx.err(
                &at,
                None,
                format!("\"{n}\" is not one of \"rest\", \"steady\" (or a table: see sweeps/README.md)"),
            ));
        }
        Some(BaseKeys::Table(t)) => t,
    };
    let key = |k: &'static str| [table, "base", k];
    if let Some(sweep) = t.get("sweep") {
        let sweep = text(cx, &key("sweep"), sweep)?.to_string();
        for k in t.keys() {
            if !["sweep", "run_id", "label"].contains(&k.as_str()) {
                let msg = format!("unknown key `{k}` in a base from another sweep (sweep, and run_id or label)");
                return Err(cx.err(&[table, "base", k], None, msg));
            }
        }
        let run = match (t.get("run_id"), t.get("label")) {
            (Some(Value::Integer(i)), None) if *i >= 0 => RunKey::Id(*i as u64),
            (Some(v), None) => {
                return Err(cx.err(&key("run_id"), None, format!("must be a run id, an integer >= 0 (got {})", shown(v))));
            }
            (None, Some(l)) => RunKey::Label(text(cx, &key("label"), l)?.to_string()),
            _ => return Err(cx.err(&at, None, "a base from another sweep names its run by exactly one of run_id or label")),
        };
        let f = resolve(&RunRef { sweep, run }).map_err(|e| cx.err(&at, None, e))?;
        for c in Component::all() {
            if let Some(why) = c.value_problem(f.state[c.index()]) {
                return Err(cx.err(&at, None, format!("{}: the final {}: {why}", f.source, c.state_name())));
            }
        }
        let b = BaseState { source: f.source, state: f.state, tau_v0: f.tau_v, aero: None };
        return Ok(BaseGiven::States(vec![b; mach.len()]));
    }
    // Explicit values: unlisted states at rest.
    let mut state = rest_state();
    let (mut given, mut tau_v0, mut aero_states) = (Vec::<Component>::new(), None, false);
    for (k, v) in t {
        let path = [table, "base", k.as_str()];
        if k == "tau_v0" {
            let tau = number(cx, &path, v)?;
            if !(tau.is_finite() && tau >= 0.0) {
                return Err(cx.err(&path, None, format!("the vortex clock must be finite and >= 0 (got {tau})")));
            }
            tau_v0 = Some(tau);
            continue;
        }
        let Some(c) = Component::parse(k) else {
            let msg = format!(
                "unknown key `{k}`: a base table gives states ({COMPONENT_NAMES}) and tau_v0, or sweep with run_id or label"
            );
            return Err(cx.err(&path, None, msg));
        };
        if given.contains(&c) {
            return Err(cx.err(
                &path,
                None,
                format!("{} is given twice (x13 … x16 have the aliases alpha0 … xi_dot0)", c.state_name()),
            ));
        }
        let x = number(cx, &path, v)?;
        if let Some(why) = c.value_problem(x) {
            return Err(cx.err(&path, None, why));
        }
        given.push(c);
        state[c.index()] = x;
        aero_states |= !c.is_structural();
    }
    if !aero_states && tau_v0.is_none() {
        let seed = Seed { alpha0: state[12], alpha_dot0: state[13], xi0: state[14], xi_dot0: state[15] };
        return Ok(BaseGiven::Seed { seed, source: "explicit" });
    }
    let b = BaseState { source: "explicit".into(), state, tau_v0, aero: None };
    Ok(BaseGiven::States(vec![b; mach.len()]))
}

/// `[run] aero = "steady"` sets the aerodynamic states from each point's α̂ and q; a point
/// whose aerodynamic states the base or an axis gives cannot have it.
pub(super) fn no_steady_aero(cx: &Ctx, aero: Option<AeroStart>, why: &str) -> Result<(), SpecError> {
    match aero {
        Some(AeroStart::Steady) => Err(cx.err(
            &["run", "aero"],
            None,
            format!("\"steady\" sets the aerodynamic states x1 … x12 of each point from its alpha and rates, but {why}; remove one of them"),
        )),
        _ => Ok(()),
    }
}

fn axis(cx: &Ctx, a: &AxisKeys, name: &'static str, default: Component) -> Result<Axis, SpecError> {
    let component = match &a.component {
        None => default,
        Some(c) => Component::parse(c)
            .ok_or_else(|| cx.err(&["basins", name], None, format!("component \"{c}\" is not one of {COMPONENT_NAMES}")))?,
    };
    let values = cx.range(&["basins", name], a.from, a.to, a.points)?;
    for v in [values[0], values[values.len() - 1]] {
        if let Some(why) = component.value_problem(v) {
            return Err(cx.err(&["basins", name], None, why));
        }
    }
    Ok(Axis { component, values })
}

fn block(cx: &Ctx, table: &'static str, b: Option<usize>) -> Result<Option<usize>, SpecError> {
    if b == Some(0) {
        return Err(cx.err(&[table, "block"], None, "must be >= 1"));
    }
    Ok(b)
}

/// `[basins]`; `aero`: the `[run] aero` key if the file gives it.
pub(super) fn basins(
    cx: &Ctx,
    b: &BasinsKeys,
    model: &ModelOptions,
    aero: Option<AeroStart>,
    resolve: BaseResolver,
) -> Result<Kind, SpecError> {
    let mach = mach_list(cx, "basins", &b.mach, &b.mach_values)?;
    let x = axis(cx, &b.x, "x", Component::ALPHA)?;
    let y = axis(cx, &b.y, "y", Component::XI)?;
    if x.component == y.component {
        return Err(cx.err(&["basins", "y"], None, format!("both axes vary {}", x.component.column())));
    }
    let structural = x.component.is_structural() && y.component.is_structural();
    let base = match base(cx, "basins", &b.base, &mach, model, resolve)? {
        BaseGiven::Seed { seed, .. } if structural => GridBase::Seed(seed),
        choice => {
            match &choice {
                BaseGiven::Seed { .. } => {
                    let on = if x.component.is_structural() { &y } else { &x };
                    no_steady_aero(cx, aero, &format!("the axis over {} sets one of them", on.component.state_name()))?
                }
                BaseGiven::States(_) => no_steady_aero(cx, aero, "the base state gives them")?,
            }
            GridBase::States(choice.states(mach.len(), None))
        }
    };
    Ok(Kind::Basins { mach, x, y, base, block: block(cx, "basins", b.block)? })
}

/// `[samples]`; `aero` is `[run] aero`, `aero_given` whether the file gives it.
pub(super) fn samples(
    cx: &Ctx,
    s: &SamplesKeys,
    model: &ModelOptions,
    aero: AeroStart,
    aero_given: bool,
    resolve: BaseResolver,
) -> Result<Kind, SpecError> {
    let mach = mach_list(cx, "samples", &s.mach, &s.mach_values)?;
    if s.n == 0 || s.n > MAX_RUNS {
        return Err(cx.err(&["samples", "n"], None, format!("must be in 1 ..= {MAX_RUNS} (got {})", s.n)));
    }
    let replicates = s.replicates.unwrap_or(1);
    if replicates == 0 || replicates as usize > MAX_RUNS {
        return Err(cx.err(&["samples", "replicates"], None, format!("must be in 1 ..= {MAX_RUNS} (got {replicates})")));
    }
    let sequence = match s.sequence.as_deref() {
        None => Sequence::Halton,
        Some(q) => Sequence::parse(q)
            .ok_or_else(|| cx.err(&["samples", "sequence"], None, format!("\"{q}\" is not one of \"halton\", \"sobol\"")))?,
    };
    if s.ranges.is_empty() {
        return Err(cx.err(&["samples", "ranges"], None, "give at least one range, e.g. ranges = { x13 = [0.1, 0.4] }"));
    }
    let mut ranges: Vec<(Component, f64, f64)> = Vec::new();
    for (k, v) in &s.ranges {
        let path = ["samples", "ranges", k.as_str()];
        let c = Component::parse(k).ok_or_else(|| cx.err(&path, None, format!("\"{k}\" is not one of {COMPONENT_NAMES}")))?;
        if ranges.iter().any(|r| r.0 == c) {
            return Err(cx.err(
                &path,
                None,
                format!("{} is given twice (x13 … x16 have the aliases alpha0 … xi_dot0)", c.state_name()),
            ));
        }
        let (lo, hi) = match v[..] {
            [lo, hi] => (lo, hi),
            _ => return Err(cx.err(&path, None, format!("must be [lo, hi], two numbers (got {} numbers)", v.len()))),
        };
        for x in [lo, hi] {
            if let Some(why) = c.value_problem(x) {
                return Err(cx.err(&path, None, why));
            }
        }
        if !(hi > lo) {
            return Err(cx.err(&path, None, format!("hi ({hi}) must be greater than lo ({lo})")));
        }
        if !(hi - lo).is_finite() {
            return Err(cx.err(&path, None, format!("the range [{lo}, {hi}] is wider than a number can hold")));
        }
        ranges.push((c, lo, hi));
    }
    ranges.sort_by_key(|r| r.0);
    let structural = ranges.iter().all(|r| r.0.is_structural());
    let given = aero_given.then_some(aero);
    let bases = match base(cx, "samples", &s.base, &mach, model, resolve)? {
        choice @ BaseGiven::Seed { .. } if structural => choice.states(mach.len(), Some(aero)),
        choice @ BaseGiven::Seed { .. } => {
            let aero_range = ranges.iter().find(|r| !r.0.is_structural()).map(|r| r.0.state_name()).unwrap_or_default();
            no_steady_aero(cx, given, &format!("the range of {aero_range} sets one of them"))?;
            choice.states(mach.len(), None)
        }
        choice => {
            no_steady_aero(cx, given, "the base state gives them")?;
            choice.states(mach.len(), None)
        }
    };
    Ok(Kind::Samples {
        mach,
        n: s.n as u32,
        replicates,
        sequence,
        seed: s.seed.unwrap_or(0),
        ranges,
        bases,
        block: block(cx, "samples", s.block)?,
    })
}

#[cfg(test)]
mod tests {
    use super::super::plan::Plan;
    use super::super::spec::SweepSpec;
    use super::super::start::PlannedStart;
    use super::*;
    use crate::run::TrajectoryStart;

    fn err(text: &str) -> SpecError {
        SweepSpec::parse(text, "f.toml").unwrap_err()
    }

    const AXES: &str = "x = { component = \"x13\", from = 0.1, to = 0.4, points = 3 }\ny = { component = \"x15\", from = 0.0, to = 0.1, points = 2 }\n";

    #[test]
    fn bad_points_are_errors_at_their_keys() {
        let cases: [(String, usize, &str, &str); 16] = [
            ("[basins]\nmach = 0.32\nx = { component = \"x10\", from = 0.5, to = 1.2, points = 3 }\ny = { from = 0.0, to = 0.1, points = 2 }\n".into(), 3, "basins.x", "chord fraction"),
            (format!("[basins]\nmach = 0.32\nx = {{ component = \"x17\", from = 0.1, to = 0.2, points = 2 }}\n{}", &AXES[AXES.find('y').unwrap()..]), 3, "basins.x", "is not one of x1"),
            (format!("[basins]\nmach = 0.32\nbase = \"tilted\"\n{AXES}"), 3, "basins.base", "\"tilted\" is not one of"),
            (format!("[basins]\nmach = 0.32\nbase = {{ x12 = 1.5 }}\n{AXES}"), 3, "basins.base.x12", "[0, 1]"),
            (format!("[basins]\nmach = 0.32\nbase = {{ x13 = 0.1, alpha0 = 0.2 }}\n{AXES}"), 3, "basins.base.x13", "given twice"),
            (format!("[basins]\nmach = 0.32\nbase = {{ x9 = 0.1, tau_v0 = -1.0 }}\n{AXES}"), 3, "basins.base.tau_v0", ">= 0"),
            (format!("[basins]\nmach = 0.32\nbase = {{ height = 1.0 }}\n{AXES}"), 3, "basins.base.height", "unknown key"),
            (format!("[basins]\nmach = 0.32\nbase = {{ sweep = \"out/quick\", run_id = 3 }}\n{AXES}"), 3, "basins.base", "runs.parquet"),
            (format!("[basins]\nmach = 0.32\nbase = {{ sweep = \"out/quick\" }}\n{AXES}"), 3, "basins.base", "exactly one of run_id or label"),
            (format!("[run]\naero = \"steady\"\n[basins]\nmach = 0.32\nbase = \"steady\"\n{AXES}"), 2, "run.aero", "the base state gives them"),
            (format!("[basins]\nmach_values = [0.32, 0.9]\n{AXES}"), 2, "basins.mach_values", "Mach number 0.9"),
            (format!("[basins]\nmach_values = [0.32, 0.321, 0.32]\n{AXES}"), 2, "basins.mach_values", "appears twice"),
            ("[samples]\nmach = { from = 0.32, to = 0.32000000000001, points = 3 }\nn = 10\nranges = { x13 = [0.1, 0.4] }\n".into(), 2, "samples.mach", "appears twice"),
            ("[samples]\nmach = 0.32\nn = 10\nranges = { x10 = [0.5, 1.1] }\n".into(), 4, "samples.ranges.x10", "[0, 1]"),
            ("[samples]\nmach = 0.32\nn = 10\nranges = { x13 = [0.4, 0.1] }\n".into(), 4, "samples.ranges.x13", "greater than lo"),
            ("[samples]\nmach = 0.32\nn = 10\nsequence = \"random\"\nranges = { x13 = [0.1, 0.4] }\n".into(), 4, "samples.sequence", "\"halton\", \"sobol\""),
        ];
        for (text, line, key, needle) in cases {
            let e = err(&text);
            assert_eq!((e.line, e.key.as_str()), (Some(line), key), "{e}\n{text}");
            assert!(e.message.contains(needle), "{e}");
        }
        let e = err("[samples]\nmach = 0.32\nn = 0\nranges = { x13 = [0.1, 0.4] }\n");
        assert_eq!(e.key, "samples.n", "{e}");
        let e = err("[samples]\nmach = 0.32\nn = 5\nranges = {}\n");
        assert_eq!(e.key, "samples.ranges", "{e}");
        let e = err("[run]\naero = \"steady\"\n[samples]\nmach = 0.32\nn = 5\nranges = { x9 = [0.0, 0.5] }\n");
        assert!(e.key == "run.aero" && e.message.contains("x9"), "{e}");
        let e = err(
            "[basins]\nmach = \"fast\"\nx = { from = 0.1, to = 0.2, points = 2 }\ny = { from = 0.0, to = 0.1, points = 2 }\n",
        );
        assert_eq!((e.line, e.key.as_str()), (Some(2), "basins.mach"), "{e}");
        assert!(e.message.contains("a Mach number or { from, to, points }"), "{e}");
    }

    fn plan(text: &str) -> Plan {
        Plan::new(&SweepSpec::parse(text, "t.toml").unwrap())
    }

    #[test]
    fn aliases_plan_the_same_sweep_and_full_states_start_from_their_base() {
        let old = "[basins]\nmach = 0.32\nx = { component = \"alpha0\", from = 0.1, to = 0.4, points = 3 }\ny = { component = \"xi0\", from = 0.0, to = 0.1, points = 2 }\nbase = { alpha_dot0 = 0.01 }\n";
        let new = "[basins]\nmach = 0.32\nx = { component = \"x13\", from = 0.1, to = 0.4, points = 3 }\ny = { component = \"x15\", from = 0.0, to = 0.1, points = 2 }\nbase = { x14 = 0.01 }\n";
        assert_eq!(plan(old).fingerprint(), plan(new).fingerprint(), "x13 is alpha0: the same plan");
        assert!(matches!(plan(old).tasks[0].runs[0].start, PlannedStart::Seed(_)));
        // An aerodynamic state in the base makes every point a full state, rest elsewhere.
        let p = plan(&format!("[basins]\nmach_values = [0.32, 0.322]\nbase = {{ x9 = 0.5, tau_v0 = 3.0 }}\n{AXES}"));
        assert_eq!(p.runs, 12, "a grid per Mach value");
        let runs: Vec<_> = p.tasks.iter().flat_map(|t| &t.runs).collect();
        assert_eq!((runs[0].mach, runs[11].mach), (0.32, 0.322));
        let (start, tau, _) = super::super::start::run_start(&runs[5].start, AeroStart::Rest, None);
        let TrajectoryStart::State(y) = start else { panic!("{start:?}") };
        assert_eq!((y[8], y[9], y[11], y[12], y[14], tau), (0.5, 1.0, 1.0, 0.4, 0.1, Some(3.0)));
        assert_eq!(y.iter().filter(|v| **v == 0.0).count(), 16 - 5, "the rest at rest");
        // The steady base is the fixed point at each Mach value (alpha_eq near -1e-3).
        let p = plan(&format!("[basins]\nmach_values = [0.305, 0.32]\nbase = \"steady\"\n{AXES}"));
        let eq = |m: f64| crate::analysis::stability::linearise(m, &ModelOptions::default()).unwrap().equilibrium;
        for r in p.tasks.iter().flat_map(|t| &t.runs) {
            let PlannedStart::Point { base, .. } = &r.start else { panic!("{:?}", r.start) };
            assert_eq!(base.state, eq(r.mach), "M = {}", r.mach);
            assert_eq!(base.source, "steady");
        }
    }

    #[test]
    fn samples_are_planned_per_mach_and_replicate_inside_their_ranges() {
        // (Without the early exit's discovery pass, which would put replicate 0 first.)
        let text = "[classify]\nearly_exit = false\n[samples]\nmach = { from = 0.32, to = 0.322, points = 2 }\nn = 40\nreplicates = 3\nseed = 5\nsequence = \"sobol\"\nranges = { xi0 = [0.05, 0.15], x13 = [0.1, 0.4], x10 = [0.6, 1.0] }\n";
        let spec = SweepSpec::parse(text, "t.toml").unwrap();
        assert_eq!(spec.run_count(), 240);
        let p = Plan::new(&spec);
        assert_eq!(p, Plan::new(&spec), "deterministic");
        let runs: Vec<_> = p.tasks.iter().flat_map(|t| &t.runs).collect();
        let mut seen = std::collections::BTreeSet::new();
        for (k, r) in runs.iter().enumerate() {
            let PlannedStart::Sample { design, index } = &r.start else { panic!() };
            assert_eq!((*index as usize, design.replicate as usize), (k % 40, (k / 40) % 3));
            assert_eq!(r.mach, if k < 120 { 0.32 } else { 0.322 });
            // x10 ranges: every point a full state; in range, the rest at the base.
            let (TrajectoryStart::State(y), None, false) = super::super::start::run_start(&r.start, AeroStart::Rest, None) else {
                panic!()
            };
            assert!((0.6..1.0).contains(&y[9]) && (0.1..0.4).contains(&y[12]) && (0.05..0.15).contains(&y[14]));
            assert_eq!((y[8], y[11], y[13]), (0.0, 1.0, 0.0));
            seen.insert((y[12].to_bits(), r.mach.to_bits()));
        }
        assert_eq!(seen.len(), 240, "replicates and Mach values draw distinct points");
        // A task sent to a worker decodes to the same task (each run carries its design).
        let t = &p.tasks[3];
        assert_eq!(&crate::codec::decode::<super::super::plan::Task>(&crate::codec::encode(t).unwrap()).unwrap(), t);
    }
}
