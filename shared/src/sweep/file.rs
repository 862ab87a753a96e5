//! The raw sweep file: serde structs that mirror the TOML keys one to one, with their
//! defaults, and nothing else (no checks beyond types and unknown keys, no I/O).
//! Every key is documented in `sweeps/README.md`; [`super::spec`] turns this into a
//! checked [`super::spec::SweepSpec`].

use std::collections::BTreeMap;

use serde::Deserialize;
use serde::de::{self, Deserializer, MapAccess, Visitor};

/// A whole sweep file.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SweepFile {
    /// Name of the sweep (default: the file stem); the default output folder is out/NAME.
    pub name: Option<String>,
    /// Free text: what the sweep shows.
    pub description: Option<String>,
    #[serde(default)]
    pub model: ModelKeys,
    #[serde(default)]
    pub integrator: IntegratorKeys,
    #[serde(default)]
    pub run: RunKeys,
    #[serde(default)]
    pub output: OutputKeys,
    #[serde(default)]
    pub classify: ClassifyKeys,
    pub bifurcation: Option<BifurcationKeys>,
    pub basins: Option<BasinsKeys>,
    /// A sampled basin sweep: `[samples]`.
    pub samples: Option<SamplesKeys>,
    /// A list sweep: `[[runs]]` tables.
    pub runs: Option<Vec<ListRunKeys>>,
    /// Options of a list sweep.
    pub list: Option<ListKeys>,
    /// A two-parameter map: `[map]`.
    pub map: Option<MapKeys>,
    /// Periodic orbits continued in Mach: `[orbits]` ([`super::orbits`]).
    pub orbits: Option<OrbitsKeys>,
}

/// `[orbits]`: periodic orbits of the switching system, solved by shooting and continued
/// in Mach. A seed is `"hopf"`, `{ sweep, run_id }`, `{ sweep, label }` or
/// `{ state = [16 numbers], mach }` (with optional `tau_v`, `returns`).
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct OrbitsKeys {
    pub mach: OrbitsMachKeys,
    pub seed: Option<toml::Value>,
    pub seeds: Option<Vec<toml::Value>>,
    pub section: Option<SectionKeys>,
    pub returns: Option<usize>,
    pub step: Option<f64>,
    pub max_step: Option<f64>,
    pub max_points: Option<usize>,
    pub branch_switch: Option<bool>,
    pub direction: Option<String>,
}

/// `mach = { from, to }` of `[orbits]`: the range a branch is continued in.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
#[serde(expecting = "a table such as { from = 0.3107, to = 0.324 }")]
pub struct OrbitsMachKeys {
    pub from: f64,
    pub to: f64,
}

/// `[model]`: overrides of the model's defaults (docs/model.md).
#[derive(Debug, Clone, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ModelKeys {
    pub kappa: Option<f64>,
    pub sound_speed: Option<f64>,
    pub semichord: Option<f64>,
    pub omega_alpha: Option<f64>,
    pub c_m0: Option<f64>,
    pub pitch_rate_moment: Option<bool>,
    pub chord_force: Option<String>,
    pub mu: Option<f64>,
    pub x_alpha: Option<f64>,
    pub a_h: Option<f64>,
    pub r_alpha: Option<f64>,
    pub omega_bar: Option<f64>,
    pub zeta_alpha: Option<f64>,
    pub zeta_xi: Option<f64>,
}

/// `[integrator]`.
#[derive(Debug, Clone, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct IntegratorKeys {
    pub events: Option<bool>,
    pub rtol: Option<f64>,
    pub atol: Option<f64>,
    pub max_step: Option<f64>,
    pub kinks: Option<bool>,
    pub event_samples: Option<usize>,
}

/// `[run]`: what each run integrates.
#[derive(Debug, Clone, Default, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RunKeys {
    pub transient: Option<f64>,
    pub record: Option<f64>,
    pub crossings: Option<u64>,
    pub aero: Option<String>,
    pub alpha_bound: Option<f64>,
}

/// `[output]`.
#[derive(Debug, Clone, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct OutputKeys {
    pub tables: Option<Vec<String>>,
    pub section: Option<SectionKeys>,
    pub plots: Option<bool>,
    /// Side of the basin-entropy boxes, in grid cells (basin grids).
    pub entropy_box: Option<usize>,
}

/// A Poincaré section: component `x1`..`x16`, level, direction up/down.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
#[serde(expecting = "a table such as { component = \"x14\", level = 0.0, direction = \"down\" }")]
pub struct SectionKeys {
    pub component: String,
    pub level: Option<f64>,
    pub direction: Option<String>,
}

/// `[classify]`.
#[derive(Debug, Clone, Default, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ClassifyKeys {
    pub max_period: Option<u32>,
    pub tolerance: Option<f64>,
    pub fixed_point_amplitude: Option<f64>,
    pub attractor_tolerance: Option<f64>,
    pub lyapunov: Option<bool>,
    pub lyapunov_span: Option<f64>,
    pub lyapunov_interval: Option<f64>,
    pub lyapunov_d0: Option<f64>,
    pub early_exit: Option<bool>,
    pub early_exit_matches: Option<u32>,
    pub early_exit_tolerance: Option<f64>,
    pub discovery: Option<usize>,
    pub early_exit_nonperiodic: Option<bool>,
    pub continuation_tolerance: Option<f64>,
    pub extend_max: Option<f64>,
}

/// `[bifurcation]`.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BifurcationKeys {
    /// The swept parameter (default "mach").
    pub parameter: Option<String>,
    /// Over Mach: the range; over another parameter: the one Mach number.
    pub mach: Option<MachKeys>,
    pub mach_values: Option<Vec<f64>>,
    /// The values of a parameter other than Mach.
    pub range: Option<RangeKeys>,
    pub values: Option<Vec<f64>>,
    pub seeds: Option<Vec<SeedKeys>>,
    pub continuation: Option<String>,
    pub chunk: Option<usize>,
}

/// `[map]`: a two-parameter map.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MapKeys {
    pub x: MapAxisKeys,
    pub y: MapAxisKeys,
    /// The Mach number when neither axis is Mach.
    pub mach: Option<f64>,
    pub seed: Option<SeedKeys>,
    pub base: Option<BaseKeys>,
    /// "none" (default), "x" or "y": chains along that axis.
    pub continuation: Option<String>,
    pub block: Option<usize>,
}

/// One axis of a map: a parameter and its range.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
#[serde(expecting = "a table such as { parameter = \"omega_bar\", from = 0.5, to = 1.2, points = 15 }")]
pub struct MapAxisKeys {
    pub parameter: String,
    pub from: f64,
    pub to: f64,
    pub points: usize,
}

/// `{ from = .., to = .., points = .. }`.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
#[serde(expecting = "a table such as { from = 0.315, to = 0.325, points = 21 }")]
pub struct RangeKeys {
    pub from: f64,
    pub to: f64,
    pub points: usize,
}

/// An initial condition (α0, α'0, ξ0, ξ'0).
#[derive(Debug, Clone, Default, Deserialize)]
#[serde(deny_unknown_fields)]
#[serde(expecting = "a table such as { alpha0 = 0.1, xi0 = 0.0 }")]
pub struct SeedKeys {
    pub alpha0: Option<f64>,
    pub alpha_dot0: Option<f64>,
    pub xi0: Option<f64>,
    pub xi_dot0: Option<f64>,
}

/// `[basins]`.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BasinsKeys {
    pub mach: Option<MachKeys>,
    pub mach_values: Option<Vec<f64>>,
    pub x: AxisKeys,
    pub y: AxisKeys,
    pub base: Option<BaseKeys>,
    pub block: Option<usize>,
}

/// `[samples]`: a sampled basin sweep.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SamplesKeys {
    pub mach: Option<MachKeys>,
    pub mach_values: Option<Vec<f64>>,
    /// Samples per replicate.
    pub n: usize,
    pub sequence: Option<String>,
    pub seed: Option<u64>,
    pub replicates: Option<u32>,
    /// Component name → [lo, hi].
    pub ranges: BTreeMap<String, Vec<f64>>,
    pub base: Option<BaseKeys>,
    pub block: Option<usize>,
}

/// `mach = 0.32` or `mach = { from, to, points }`.
#[derive(Debug, Clone)]
pub enum MachKeys {
    One(f64),
    Range(RangeKeys),
}

impl<'de> Deserialize<'de> for MachKeys {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct V;
        impl<'de> Visitor<'de> for V {
            type Value = MachKeys;
            fn expecting(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
                f.write_str("a Mach number or { from, to, points }")
            }
            fn visit_f64<E: de::Error>(self, v: f64) -> Result<MachKeys, E> {
                Ok(MachKeys::One(v))
            }
            fn visit_i64<E: de::Error>(self, v: i64) -> Result<MachKeys, E> {
                Ok(MachKeys::One(v as f64))
            }
            fn visit_map<A: MapAccess<'de>>(self, map: A) -> Result<MachKeys, A::Error> {
                RangeKeys::deserialize(de::value::MapAccessDeserializer::new(map)).map(MachKeys::Range)
            }
        }
        d.deserialize_any(V)
    }
}

/// `base = "rest"`, `"steady"`, or a table: `{ sweep, run_id }`, `{ sweep, label }`, or
/// explicit states `{ x1 = .., alpha0 = .., tau_v0 = .. }` (checked in `check_points`).
#[derive(Debug, Clone)]
pub enum BaseKeys {
    Named(String),
    Table(BTreeMap<String, toml::Value>),
}

impl<'de> Deserialize<'de> for BaseKeys {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct V;
        impl<'de> Visitor<'de> for V {
            type Value = BaseKeys;
            fn expecting(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
                f.write_str(
                    "\"rest\", \"steady\" or a table ({ sweep, run_id }, { sweep, label }, or states { x1 = .., alpha0 = .. })",
                )
            }
            fn visit_str<E: de::Error>(self, v: &str) -> Result<BaseKeys, E> {
                Ok(BaseKeys::Named(v.to_string()))
            }
            fn visit_map<A: MapAccess<'de>>(self, map: A) -> Result<BaseKeys, A::Error> {
                BTreeMap::deserialize(de::value::MapAccessDeserializer::new(map)).map(BaseKeys::Table)
            }
        }
        d.deserialize_any(V)
    }
}

/// One grid axis: a state (`x1` … `x16` or an alias) and its range.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
#[serde(expecting = "a table such as { component = \"x13\", from = 0.0, to = 0.4, points = 30 }")]
pub struct AxisKeys {
    pub component: Option<String>,
    pub from: f64,
    pub to: f64,
    pub points: usize,
}

/// One `[[runs]]` entry.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
#[serde(expecting = "a table such as { mach = 0.325, alpha0 = 0.3, xi0 = 0.1 }")]
pub struct ListRunKeys {
    pub label: Option<String>,
    pub mach: f64,
    pub alpha0: Option<f64>,
    pub alpha_dot0: Option<f64>,
    pub xi0: Option<f64>,
    pub xi_dot0: Option<f64>,
    pub events: Option<bool>,
    pub rtol: Option<f64>,
    pub atol: Option<f64>,
    pub transient: Option<f64>,
    pub record: Option<f64>,
    pub trajectory: Option<bool>,
}

/// `[list]`.
#[derive(Debug, Clone, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ListKeys {
    /// Label of the run the others' errors are measured against.
    pub reference: Option<String>,
    /// Label of the run the others' costs are divided by.
    pub cost_base: Option<String>,
}
