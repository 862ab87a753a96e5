//! The flow from a point of the section to its k-th return: the return map P^k, and with
//! [`monodromy`] its monodromy matrix, saltations included ([`super::variational`]).
//!
//! Every event stops the integration (the observer asks to), so that the saltation of
//! each event is applied to Φ before the flow goes on; one stepper restarts from the event
//! point with the last step size. Starting on the section counts as having just
//! crossed it ([`super::watched::SectionGuard::new`]).

use nalgebra::{DMatrix, DVector};

use super::variational::{self, DIM, N as NT, Tangency, head};
use super::watched::{SectionGuard, Tangent, Watched};
use crate::analysis::margins::{Extremes, Margins};
use crate::analysis::section::Section;
use crate::model::{Aeroelastic, Guard, Motion, Params, Switching};
use crate::ode::{Control, Crossing, Dense, Hybrid, IntegrationError, Observer, Options, Stats, Stepper, StopReason, Tolerances};

/// A point of the extended state: the 16 states and the vortex clock (None: no vortex
/// shed yet, τ_v = +∞ [D8]).
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Point {
    pub y: [f64; 16],
    pub tau_v: Option<f64>,
}

/// The variational matrix Φ is integrated with the states, in the same steps, its
/// components in the error control at this many times the states' rtol (as both rtol and
/// atol). Measured on the upper stall branch (sweeps/orbits-upper.toml): 1.6× faster than
/// at the states' own tolerance, the same located points to 1e-8 in Mach; the monodromy
/// still agrees with finite differences to 1.7e-6 and the trivial multiplier is 1 to
/// 2e-7 on a period-7 orbit at rtol 1e-10 (tests/tests/orbits.rs). With Φ out of the
/// error control (the trajectory's steps alone) the agreement is only 1.2e-5.
pub const PHI_TOLERANCE: f64 = 10.0;

/// The flows' default tolerances: the monodromy's trivial multiplier is 1 to ~1e-8 at
/// these (tests/tests/orbits.rs).
pub const FLOW_TOLERANCES: Tolerances = Tolerances::new(1e-10, 1e-12);

/// The relative tolerances the orbit solver takes: the monodromy (Φ at [`PHI_TOLERANCE`]
/// times looser) needs a tight one, and below 1e-14 the flows' own rounding is larger.
pub const FLOW_RTOL_RANGE: std::ops::RangeInclusive<f64> = 1e-14..=1e-6;

/// Why `t` cannot be the flows' tolerances, with the tolerance at fault ("rtol" or
/// "atol"); None: it can.
pub fn flow_tolerances_problem(t: Tolerances) -> Option<(&'static str, String)> {
    if let Err(e) = t.validate() {
        return Some((e.name, e.to_string()));
    }
    (!FLOW_RTOL_RANGE.contains(&t.rtol)).then(|| {
        let why = format!(
            "rtol = {:e} is outside {:e} ..= {:e} (the monodromy needs a tight tolerance)",
            t.rtol,
            FLOW_RTOL_RANGE.start(),
            FLOW_RTOL_RANGE.end()
        );
        ("rtol", why)
    })
}

/// Tolerances of the flows of the orbit solver.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FlowOptions {
    pub tol: Tolerances,
    /// Longest time to wait for one return to the section (s).
    pub max_return: f64,
}

impl Default for FlowOptions {
    fn default() -> Self {
        FlowOptions { tol: FLOW_TOLERANCES, max_return: 2000.0 }
    }
}

/// Why a flow or an orbit could not be computed.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum OrbitError {
    #[error(transparent)]
    Model(#[from] crate::error::ModelError),
    #[error(transparent)]
    Integration(#[from] IntegrationError),
    #[error(transparent)]
    Tangency(#[from] Tangency),
    #[error("no return to the section within {span} s of s = {s} (the motion has no turning point there: a fixed point?)")]
    NoReturn { s: f64, span: f64 },
    #[error("Newton's method did not converge in {iterations} iterations (residual {residual:e})")]
    NoConvergence { iterations: usize, residual: f64 },
    #[error("the orbit collapsed onto the fixed point (alpha range {range:e} rad)")]
    Collapsed { range: f64 },
    #[error("the orbit equation is singular (a multiplier is exactly 1, or the constraint is degenerate)")]
    Singular,
    /// A seed that cannot start a branch (no Hopf point, no equilibrium, a doubled
    /// orbit that is the original one).
    #[error("{0}")]
    Seed(String),
    #[error("the corrector left the branch (moved {moved:.2e} for a step of {ds:.2e}, or the tangent turned sharply)")]
    LeftBranch { moved: f64, ds: f64 },
    #[error("{0}")]
    Unreached(String),
}

/// The end of a flow through k returns.
#[derive(Clone, Debug)]
pub struct Flow {
    /// Time of the k-th return (the flow starts at s = 0).
    pub period: f64,
    pub end: Point,
    /// Φ over the flow, 17 × 17 (the clock last), saltations included; None for
    /// [`return_map`].
    pub monodromy: Option<DMatrix<f64>>,
    /// The extended field at the end, in the mode after the return (the start's mode).
    pub field_end: DVector<f64>,
    /// Extremes of x9, x10, α over the flow (the grazing margins).
    pub extremes: Extremes,
    /// Crossings of x9 = ±C_N1, of x10 = 0.7, and sheddings.
    pub x9_crossings: u32,
    pub x10_crossings: u32,
    pub sheddings: u32,
    pub returns: usize,
    /// α (x13) at each return to the section, in order (the last is the end).
    pub section_alpha: Vec<f64>,
    /// The switches of the flow in order: (guard index, rising). Two orbits of a branch
    /// with different sequences are separated by a nonsmooth point of the return map.
    pub sequence: Vec<(u8, bool)>,
    /// The margins of each turn (from one return to the next), in order: a grazing local
    /// to one turn of a period-k orbit shows here while the margins over the whole
    /// period stay away from 0.
    pub turn_margins: Vec<Margins>,
    /// C_N1 at the flow's Mach number (the x9 surfaces' level).
    pub c_n1: f64,
    /// Integrator statistics; for the monodromy flow an RHS evaluation is one of the
    /// augmented system (35 of the model's).
    pub stats: Stats,
}

/// What the loop records besides the end state: the observer, the crossings and
/// sheddings, the cost, α at each return, the switching sequence and the turns' margins.
struct Record {
    watch: Watch,
    /// Crossings of x9 = ±C_N1, of x10 = 0.7, sheddings.
    tally: [u32; 3],
    stats: Stats,
    section_alpha: Vec<f64>,
    sequence: Vec<(u8, bool)>,
    turns: Vec<Margins>,
}

/// The model in an integrable form, for the generic loop.
trait Sectioned<const N: usize>: Hybrid<N> {
    fn model(&self) -> &Aeroelastic;
    fn returned(&mut self) -> &mut bool;
}

impl Sectioned<16> for Watched {
    fn model(&self) -> &Aeroelastic {
        &self.model
    }
    fn returned(&mut self) -> &mut bool {
        &mut self.returned
    }
}

impl Sectioned<NT> for Tangent {
    fn model(&self) -> &Aeroelastic {
        &self.model
    }
    fn returned(&mut self) -> &mut bool {
        &mut self.returned
    }
}

/// Watches the flow: extremes (over the flow and over the turn under way), the model
/// before an event, the event.
struct Watch {
    extremes: Extremes,
    turn: Extremes,
    pre: Option<Aeroelastic>,
    event: Option<Vec<Crossing>>,
    last_h: f64,
}

impl<S: Sectioned<N>, const N: usize> Observer<S, N> for Watch {
    fn step(&mut self, sys: &S, dense: &Dense<N>, s: f64, y: &[f64; N], cut: bool) -> Control {
        self.extremes.step(dense, s, y);
        self.turn.step(dense, s, y);
        self.last_h = dense.h;
        if cut {
            self.pre = Some(sys.model().clone());
        }
        Control::Continue
    }

    fn event(&mut self, _sys: &S, _s: f64, _y: &[f64; N], crossings: &[Crossing]) -> Control {
        self.event = Some(crossings.to_vec());
        Control::Stop
    }
}

/// The model at the start of a flow: the free aerofoil (a prescribed motion has no
/// periodic orbits of its own), frozen-mode events with the kinks located.
fn model_at(params: &Params, start: &Point) -> Aeroelastic {
    Aeroelastic::new(params.clone(), Motion::Free, Switching::Events, 0.0, &start.y, start.tau_v).with_kinks(true)
}

/// The generic loop: integrate to the `returns`-th return, calling `jump` at every event
/// with the models before and after it.
fn run<S, const N: usize>(
    sys: &mut S,
    z0: [f64; N],
    returns: usize,
    opts: &FlowOptions,
    mut jump: impl FnMut(&mut S, &mut [f64; N], &Aeroelastic, f64, &Crossing) -> Result<(), OrbitError>,
) -> Result<(f64, [f64; N], Record), OrbitError>
where
    S: Sectioned<N>,
{
    let mut o = Options::<N>::with_tolerances(opts.tol);
    // Φ shares the error control at a tolerance [`PHI_TOLERANCE`] times looser.
    for i in 16..N {
        o.rtol[i] = (PHI_TOLERANCE * opts.tol.rtol).min(0.1);
        o.atol[i] = (PHI_TOLERANCE * opts.tol.rtol).min(0.1);
    }
    let mut w = Watch { extremes: Extremes::default(), turn: Extremes::default(), pre: None, event: None, last_h: 0.0 };
    let mut turns = Vec::with_capacity(returns);
    let c_n1 = sys.model().params.table.c_n1;
    let (mut s, mut z) = (0.0, z0);
    let mut count = 0;
    let mut since_return = 0.0;
    let mut tally = [0u32; 3];
    let mut stats = Stats::default();
    let mut alphas = Vec::with_capacity(returns);
    let mut sequence = Vec::new();
    let section_guard = sys.model().guard_count();
    let mut stepper = Stepper::new(sys, s, &z, o)?;
    while count < returns {
        *sys.returned() = false;
        w.event = None;
        let end = s + opts.max_return - since_return;
        let out = stepper.advance(sys, end, &mut w)?;
        stats = out.stats;
        since_return += out.s - s;
        s = out.s;
        z = out.y;
        if out.stop == StopReason::SpanEnd {
            return Err(OrbitError::NoReturn { s: s - since_return, span: opts.max_return });
        }
        let crossings = w.event.take().expect("the flow stops only at events");
        let pre = w.pre.take().expect("an event ends a step");
        let (model, _) = super::watched::split(&crossings, section_guard);
        for c in &model {
            if c.guard < Guard::SWITCHING {
                sequence.push((c.guard as u8, c.rising));
            }
            match Guard::from_index(c.guard) {
                Guard::X9Upper | Guard::X9Lower => tally[0] += 1,
                Guard::X10 => tally[1] += 1,
                _ => {}
            }
        }
        if sys.model().tau_v(s) == 0.0 && pre.tau_v(s) != 0.0 {
            tally[2] += 1;
        }
        // Simultaneous switches are taken in turn with the first one's normal: a corner
        // of two surfaces is not generic on an orbit.
        if let Some(c) = model.iter().find(|c| c.guard < Guard::SWITCHING) {
            jump(sys, &mut z, &pre, s, c)?;
        }
        if *sys.returned() {
            count += 1;
            since_return = 0.0;
            alphas.push(z[12]);
            turns.push(std::mem::take(&mut w.turn).margins(c_n1).unwrap_or([f64::INFINITY; 4]));
        }
        if count < returns {
            stepper.restart(sys, s, &z, (w.last_h > 0.0).then_some(w.last_h))?;
        }
    }
    Ok((s, z, Record { watch: w, tally, stats, section_alpha: alphas, sequence, turns }))
}

fn finish(period: f64, y: [f64; 16], model: &Aeroelastic, r: Record) -> Flow {
    let tau = model.tau_v(period);
    Flow {
        period,
        end: Point { y, tau_v: tau.is_finite().then_some(tau) },
        monodromy: None,
        field_end: variational::field(model, period, &y),
        extremes: r.watch.extremes,
        x9_crossings: r.tally[0],
        x10_crossings: r.tally[1],
        sheddings: r.tally[2],
        returns: r.section_alpha.len(),
        section_alpha: r.section_alpha,
        sequence: r.sequence,
        turn_margins: r.turns,
        c_n1: model.params.table.c_n1,
        stats: r.stats,
    }
}

/// P^k(start): the state at the k-th return to `section`.
pub fn return_map(
    params: &Params,
    start: &Point,
    section: Section,
    returns: usize,
    opts: &FlowOptions,
) -> Result<Flow, OrbitError> {
    let mut sys = Watched { section: SectionGuard::new(section, &start.y), model: model_at(params, start), returned: false };
    let (s, y, record) = run(&mut sys, start.y, returns, opts, |_, _, _, _, _| Ok(()))?;
    Ok(finish(s, y, &sys.model, record))
}

/// P^k(start) and its monodromy matrix (Φ over the flow, saltations included).
pub fn monodromy(
    params: &Params,
    start: &Point,
    section: Section,
    returns: usize,
    opts: &FlowOptions,
) -> Result<Flow, OrbitError> {
    let model = model_at(params, start);
    let mut clock_row = [0.0; DIM];
    clock_row[variational::CLOCK] = 1.0;
    let mut sys = Tangent { section: SectionGuard::new(section, &start.y), model, returned: false, clock_row };
    let mut z0 = [0.0; NT];
    z0[..16].copy_from_slice(&start.y);
    for i in 0..16 {
        z0[16 + i * DIM + i] = 1.0;
    }
    let (s, z, record) = run(&mut sys, z0, returns, opts, |sys, z, pre, s, c| {
        let salt = variational::saltation(pre, &sys.model, s, head(z), c)?;
        let m = salt * variational::phi(z, &sys.clock_row);
        variational::set_phi(&m, z, &mut sys.clock_row);
        Ok(())
    })?;
    let mut flow = finish(s, *head(&z), &sys.model, record);
    flow.monodromy = Some(variational::phi(&z, &sys.clock_row));
    Ok(flow)
}
