//! Checking a two-parameter map (`[map]`) into [`Kind::Map`]: its two axes (any two
//! distinct parameters of [`Parameter`], Mach among them or not), the Mach number when
//! neither axis is Mach, every point of the plane (the model must make physical sense at
//! each: [`super::check::point_problem`]), and where the points start — a seed, one
//! full-state base, or chains along one axis. Each failure is a [`SpecError`] at its key
//! (`map.x`, `map.y.parameter`, `map.base`, …).

use super::base_ref::BaseResolver;
use super::check::{self, Ctx, REST};
use super::check_points::{self, BaseGiven};
use super::file::{BaseKeys, MapAxisKeys, MapKeys};
use super::spec::{Kind, MapStart, ParamAxis, Seed, SpecError, map_point};
use crate::model::{AeroStart, ModelOptions, Parameter};

fn axis(cx: &Ctx, a: &MapAxisKeys, name: &'static str) -> Result<ParamAxis, SpecError> {
    let parameter = check::parameter(cx, &["map", name, "parameter"], &a.parameter)?;
    let values = cx.range(&["map", name], a.from, a.to, a.points)?;
    // The rows of the map are keyed by the rounded values: two that round alike are one.
    check::distinct_values(cx, &["map", name], parameter.name(), &values)?;
    if parameter == Parameter::Mach {
        for m in &values {
            cx.mach(&["map", name], None, *m)?;
        }
    }
    Ok(ParamAxis { parameter, values })
}

/// `[map]`; `aero`: the `[run] aero` key if the file gives it.
pub(super) fn map(
    cx: &Ctx,
    k: &MapKeys,
    model: &ModelOptions,
    aero: Option<AeroStart>,
    resolve: BaseResolver,
) -> Result<Kind, SpecError> {
    let x = axis(cx, &k.x, "x")?;
    let y = axis(cx, &k.y, "y")?;
    if x.parameter == y.parameter {
        return Err(cx.err(&["map", "y", "parameter"], None, format!("both axes vary {}", x.parameter.name())));
    }
    // From the counts alone, before any per-point check (which would take minutes).
    check::at_most_max_runs(cx, &["map"], x.values.len().saturating_mul(y.values.len()), || {
        format!("{} x {} points", x.values.len(), y.values.len())
    })?;
    let has_mach = x.parameter == Parameter::Mach || y.parameter == Parameter::Mach;
    let mach = match (k.mach, has_mach) {
        (Some(m), false) => Some(cx.mach(&["map", "mach"], None, m)?),
        (None, false) => {
            return Err(cx.err(&["map"], None, "neither axis is Mach: give the Mach number of the map, mach = M"));
        }
        (Some(_), true) => return Err(cx.err(&["map", "mach"], None, "one axis is already Mach: remove mach")),
        (None, true) => None,
    };
    every_point(cx, &x, &y, mach, model)?;
    let seed = k.seed.as_ref().map(|s| check::seed(cx, s, &["map", "seed"], None, REST)).transpose()?;
    let along_x = match k.continuation.as_deref().unwrap_or("none") {
        "none" => None,
        "x" => Some(true),
        "y" => Some(false),
        other => {
            return Err(cx.err(&["map", "continuation"], None, format!("\"{other}\" is not one of \"none\", \"x\", \"y\"")));
        }
    };
    let default_seed = Seed { alpha0: 0.05, ..REST };
    let start = match (&k.base, along_x) {
        (None, None) => MapStart::Seed(seed.unwrap_or(default_seed)),
        (None, Some(along_x)) => MapStart::Continue { seed: seed.unwrap_or(default_seed), along_x },
        (Some(_), Some(_)) => {
            return Err(cx.err(&["map", "base"], None, "a continued map starts each line from its seed: give seed, not base"));
        }
        (Some(_), None) if seed.is_some() => return Err(cx.err(&["map", "base"], None, "give seed or base, not both")),
        (Some(BaseKeys::Named(n)), None) if n == "steady" => {
            return Err(cx.err(
                &["map", "base"],
                None,
                "the fixed point differs at every point of a map: start from a seed with [run] aero = \"steady\" instead",
            ));
        }
        (Some(_), None) => {
            // A base is one state for the whole map: resolved once (at any Mach number of it).
            let m = map_point(&x, &y, mach, x.values[0], y.values[0]).0;
            match check_points::base(cx, "map", &k.base, &[m], model, resolve)? {
                BaseGiven::Seed { seed, .. } => MapStart::Seed(seed),
                BaseGiven::States(mut v) => {
                    check_points::no_steady_aero(cx, aero, "the base state gives them")?;
                    MapStart::Base(v.remove(0))
                }
            }
        }
    };
    if k.block == Some(0) {
        return Err(cx.err(&["map", "block"], None, "must be >= 1"));
    }
    if k.block.is_some() && along_x.is_some() {
        return Err(cx.err(
            &["map", "block"],
            None,
            "a continued map is one task per line (each run starts where the last ended): block applies to maps without continuation",
        ));
    }
    Ok(Kind::Map { x, y, mach, start, block: k.block })
}

/// The model must make sense at every point of the plane: an error names the axis whose
/// value alone is at fault, or the map when only the pair is (x_α against r_α).
fn every_point(cx: &Ctx, x: &ParamAxis, y: &ParamAxis, mach: Option<f64>, model: &ModelOptions) -> Result<(), SpecError> {
    for &yv in &y.values {
        for &xv in &x.values {
            let (m, both) = map_point(x, y, mach, xv, yv);
            if let Err(e) = check::point_problem(m, model, &both) {
                let alone = |a: &ParamAxis| {
                    let one: Vec<_> = both.iter().filter(|o| o.0 == a.parameter).copied().collect();
                    check::point_problem(m, model, &one).is_err()
                };
                let key: &[&str] = if alone(x) {
                    &["map", "x"]
                } else if alone(y) {
                    &["map", "y"]
                } else {
                    &["map"]
                };
                return Err(cx.err(key, None, e));
            }
        }
    }
    Ok(())
}
