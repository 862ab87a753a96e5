//! The continuation as an iterator of steps ([`Continuation`]): each step is the next orbit
//! of the branch, a corner or a grazing crossed, a step refused (a jump to another branch,
//! or a failed corrector), or the end. Predictor and corrector are [`step`] (one
//! pseudo-arclength step), the step control is [`super::options`] and the events are told
//! apart and located by [`super::events`].

use super::events::{Locator, changed_between, is_corner, on_branch};
use super::options::{BranchOptions, SHRINK, next_step};
use crate::analysis::margins::Surface;
use crate::analysis::orbit::arc::{BranchPoint, first, step};
use crate::analysis::orbit::flow::OrbitError;
use crate::analysis::orbit::locate::Bifurcation;
use crate::analysis::orbit::shoot::{Constraint, ParamsAt, Solver, correct};

/// Why a branch ended.
#[derive(Clone, Debug, PartialEq)]
pub enum End {
    /// It left the Mach range.
    MachRange,
    /// `max_points` reached.
    MaxPoints,
    /// The orbits reach a grazing and none continues past it (located).
    Grazing(Surface),
    /// The corrector failed at the smallest step (the last error).
    Stuck(String),
}

impl End {
    pub fn text(&self) -> String {
        match self {
            End::MachRange => "left the Mach range".into(),
            End::MaxPoints => "max_points reached".into(),
            End::Grazing(s) => format!("ends where it grazes {}", s.name()),
            End::Stuck(e) => format!("no continuation at the smallest step: {e}"),
        }
    }
}

/// One step of a continuation. `located` are the bifurcations found on the step, in the
/// order they are reported; the orbits a step adds to the branch are [`Step::points`].
#[derive(Clone, Debug)]
pub enum Step {
    /// The next orbit (the first step: the start), with the fold, flip and torus points
    /// located between the previous one and it.
    Point { point: BranchPoint, located: Vec<Bifurcation> },
    /// A corner crossed (the switching sequence changed, no margin did): the points before
    /// it and the corner itself; the last orbit before it (None: the previous orbit is);
    /// the first orbit past it, from which the branch goes on along the new piece.
    Corner { located: Vec<Bifurcation>, near: Option<BranchPoint>, far: BranchPoint },
    /// A grazing crossed (a margin through 0), likewise: the branch goes on from `far`.
    Grazing { located: Vec<Bifurcation>, near: Option<BranchPoint>, far: BranchPoint },
    /// The corrected orbit lies on another branch ([`OrbitError::LeftBranch`]): the step
    /// halves and is tried again.
    Jump(OrbitError),
    /// The corrector failed: the step halves and is tried again.
    Failed(OrbitError),
    /// The end: why, what the last step located and its orbits (the last orbit before a
    /// grazing the branch ends at, the orbit at the end of the Mach range).
    End { why: End, located: Vec<Bifurcation>, near: Option<BranchPoint>, last: Option<BranchPoint> },
}

impl Step {
    /// The orbits the step adds to the branch, in order.
    pub fn points(&self) -> impl Iterator<Item = &BranchPoint> {
        let (a, b) = match self {
            Step::Point { point, .. } => (Some(point), None),
            Step::Corner { near, far, .. } | Step::Grazing { near, far, .. } => (near.as_ref(), Some(far)),
            Step::End { near, last, .. } => (near.as_ref(), last.as_ref()),
            Step::Jump(_) | Step::Failed(_) => (None, None),
        };
        a.into_iter().chain(b)
    }

    /// The orbits, the bifurcations located, and why the branch ended if it did.
    pub fn into_parts(self) -> (Vec<BranchPoint>, Vec<Bifurcation>, Option<End>) {
        match self {
            Step::Point { point, located } => (vec![point], located, None),
            Step::Corner { located, near, far } | Step::Grazing { located, near, far } => {
                (near.into_iter().chain([far]).collect(), located, None)
            }
            Step::End { why, located, near, last } => (near.into_iter().chain(last).collect(), located, Some(why)),
            Step::Jump(_) | Step::Failed(_) => (Vec::new(), Vec::new(), None),
        }
    }

    /// An end with nothing located and no orbit.
    fn end(why: End) -> Step {
        Step::End { why, located: Vec::new(), near: None, last: None }
    }
}

/// Where the orbit a step reached lies: inside the Mach range, or past it (with the orbit
/// at the range's end, if it was solved).
enum Arrival {
    Inside(BranchPoint),
    Past(Option<BranchPoint>),
}

/// A branch followed from its first orbit, a step at a time; the last step is a
/// [`Step::End`].
pub struct Continuation<'a> {
    find: Locator<'a>,
    opts: BranchOptions,
    /// The step tried next (scaled arclength).
    ds: f64,
    /// A corner was refused (a jump, not crossed) at a longer step: the shorter steps that
    /// follow do not locate it again.
    corner_refused: bool,
    /// The orbit before the last one, and the last one, the step starts from.
    prev: Option<BranchPoint>,
    last: BranchPoint,
    /// Orbits of the branch so far.
    count: usize,
    /// The first orbit has been handed out.
    started: bool,
    /// The end has been handed out.
    ended: bool,
}

impl<'a> Continuation<'a> {
    pub fn new(params_at: ParamsAt<'a>, start: BranchPoint, solver: &'a Solver, opts: &BranchOptions) -> Continuation<'a> {
        Continuation {
            find: Locator { params_at, solver, mach_tol: opts.mach_tol },
            opts: *opts,
            ds: opts.ds,
            corner_refused: false,
            prev: None,
            last: start,
            count: 0,
            started: false,
            ended: false,
        }
    }

    /// The next step from the last orbit.
    fn advance(&mut self) -> Step {
        if self.count >= self.opts.max_points {
            return Step::end(End::MaxPoints);
        }
        let (a, ds) = (&self.last, self.ds);
        let next = step(self.find.params_at, a, ds, self.find.solver);
        if let Ok(b) = &next
            && !self.corner_refused
            && is_corner(a, b)
        {
            match self.find.corner(a, b, ds) {
                Some(c) => {
                    self.ds = self.opts.ds;
                    let far = c.far.expect("a continuous corner has its far orbit");
                    return match self.arrive(far) {
                        Arrival::Inside(far) => Step::Corner { located: c.located, near: c.near, far },
                        Arrival::Past(last) => Step::End { why: End::MachRange, located: c.located, near: c.near, last },
                    };
                }
                None => self.corner_refused = true,
            }
        }
        let a = &self.last;
        let b = match next.and_then(|b| on_branch(a, b, ds)) {
            Ok(b) => b,
            Err(e @ OrbitError::LeftBranch { .. }) => return self.refuse(e, Step::Jump),
            Err(e) => return self.refuse(e, Step::Failed),
        };
        let changed = changed_between(a, &b);
        // A grazing is a corner of the branch: the orbits past it are another smooth
        // piece, which the step may have overshot. The first grazing on the way is
        // located, the branch goes on from the first orbit past it along the new piece,
        // and `b` is dropped (what else changed is tested again on the new piece).
        if let Some((k, g)) = self.find.grazing(self.prev.as_ref(), a, &b, &changed, ds) {
            let surface = g.located.last().and_then(|x| x.kind.surface()).expect("a grazing");
            return match g.far.and_then(|far| self.find.past_grazing(far, k, self.opts.ds)) {
                Some(far) => {
                    self.ds = self.opts.ds;
                    Step::Grazing { located: g.located, near: g.near, far }
                }
                // No orbit past it: the branch ends at the grazing.
                None => Step::End { why: End::Grazing(surface), located: g.located, near: g.near, last: None },
            };
        }
        let located = self.find.smooth(a, &b, &changed, ds);
        self.ds = next_step(ds, b.solution.iterations, self.opts.ds_max);
        self.corner_refused = false;
        match self.arrive(b) {
            Arrival::Inside(point) => Step::Point { point, located },
            Arrival::Past(last) => Step::End { why: End::MachRange, located, near: None, last },
        }
    }

    /// A step refused with `error` (`kind` says how): the step halves; below `ds_min` the
    /// branch ends, at a grazing its last orbits approach if there is one.
    fn refuse(&mut self, error: OrbitError, kind: fn(OrbitError) -> Step) -> Step {
        self.ds *= SHRINK;
        if self.ds < self.opts.ds_min {
            return self.stuck(error);
        }
        kind(error)
    }

    /// The end of a branch that cannot go on at the smallest step, with `error`.
    fn stuck(&self, error: OrbitError) -> Step {
        match self.prev.as_ref().and_then(|prev| self.find.grazing_ahead(prev, &self.last)) {
            Some(bif) => {
                let surface = bif.kind.surface().expect("a grazing");
                Step::End { why: End::Grazing(surface), located: vec![bif], near: None, last: None }
            }
            None => Step::end(End::Stuck(error.to_string())),
        }
    }

    /// The orbit `p` if it lies inside the Mach range; else the last orbit of the branch:
    /// the orbit at the range's end itself, solved with the Mach number fixed there from
    /// `p` beside it, so that no orbit outside the range is reported (None if it cannot be
    /// solved: the branch ends at its last orbit inside).
    fn arrive(&self, p: BranchPoint) -> Arrival {
        if self.opts.in_range(p.solution.mach) {
            return Arrival::Inside(p);
        }
        let end = if p.solution.mach > self.opts.mach.1 { self.opts.mach.1 } else { self.opts.mach.0 };
        let (params_at, solver) = (self.find.params_at, self.find.solver);
        Arrival::Past(
            correct(params_at, &p.solution.start, end, solver, Constraint::Mach, true)
                .and_then(|sol| first(sol, &p.tangent))
                .ok(),
        )
    }

    /// The orbits a step added become the last two.
    fn keep(&mut self, step: &Step) {
        for p in step.points() {
            self.prev = Some(std::mem::replace(&mut self.last, p.clone()));
            self.count += 1;
        }
    }
}

impl Iterator for Continuation<'_> {
    type Item = Step;

    fn next(&mut self) -> Option<Step> {
        if self.ended {
            return None;
        }
        if !self.started {
            self.started = true;
            self.count = 1;
            return Some(Step::Point { point: self.last.clone(), located: Vec::new() });
        }
        let s = self.advance();
        self.keep(&s);
        self.ended = matches!(s, Step::End { .. });
        Some(s)
    }
}
