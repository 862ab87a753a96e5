//! Progress bars (indicatif) for long work: a bar over the span in s for one trajectory
//! ([`Progress`]), and the runs of a sweep ([`SweepBar`], which the scheduler reports to
//! through [`Report`] and so never draws anything itself). Hidden when stderr is not a
//! terminal, so logs and tests stay clean.

use std::sync::Mutex;
use std::sync::atomic::{AtomicU64, AtomicUsize, Ordering};

use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};

/// A progress bar over [0, span] in s, updated at most a few hundred times.
pub struct Progress {
    bar: ProgressBar,
    scale: f64,
    last: std::cell::Cell<u64>,
}

impl Progress {
    pub fn span(span: f64, label: &str) -> Progress {
        let bar = ProgressBar::with_draw_target(Some(1000), ProgressDrawTarget::stderr());
        bar.set_style(
            ProgressStyle::with_template("{msg} [{elapsed_precise}] {wide_bar} {percent:>3}% eta {eta}")
                .expect("static template")
                .progress_chars("=> "),
        );
        bar.set_message(label.to_string());
        Progress { bar, scale: 1000.0 / span, last: std::cell::Cell::new(0) }
    }

    pub fn set(&self, s: f64) {
        let pos = ((s * self.scale) as u64).min(1000);
        if pos != self.last.get() {
            self.last.set(pos);
            self.bar.set_position(pos);
        }
    }

    pub fn finish(&self) {
        self.bar.finish_and_clear();
    }
}

/// What a sweep reports as it goes: runs done, the live workers, lines for the user.
pub trait Report: Send + Sync {
    /// The sweep has `total` runs, `done` of them from the journal.
    fn start(&self, total: u64, done: u64);
    /// `runs` more are done; `workers` are alive.
    fn advance(&self, runs: u64, workers: usize);
    /// A line for the user.
    fn line(&self, text: &str);
    fn finish(&self);
    /// A periodic orbit at Mach `mach` was computed here (an `[orbits]` sweep).
    fn orbit(&self, _mach: f64) {}
}

/// The sweep's progress bar on stderr: runs done, rate, ETA and live workers.
pub struct SweepBar(ProgressBar);

impl SweepBar {
    pub fn new() -> SweepBar {
        let bar = ProgressBar::with_draw_target(None, ProgressDrawTarget::stderr());
        bar.set_style(
            ProgressStyle::with_template("{msg} [{elapsed_precise}] {wide_bar} {pos}/{len} runs {per_sec} eta {eta}")
                .expect("static template")
                .progress_chars("=> "),
        );
        bar.set_message("sweep");
        SweepBar(bar)
    }
}

impl Default for SweepBar {
    fn default() -> Self {
        SweepBar::new()
    }
}

impl Report for SweepBar {
    fn start(&self, total: u64, done: u64) {
        self.0.set_length(total);
        self.0.set_position(done);
        self.0.reset_eta();
    }
    fn advance(&self, runs: u64, workers: usize) {
        self.0.inc(runs);
        self.0.set_message(format!("sweep, {workers} workers"));
    }
    fn line(&self, text: &str) {
        self.0.suspend(|| eprintln!("{text}"));
    }
    fn finish(&self) {
        self.0.finish_and_clear();
    }
}

/// Reports nothing (tests).
pub struct Quiet;

impl Report for Quiet {
    fn start(&self, _: u64, _: u64) {}
    fn advance(&self, _: u64, _: usize) {}
    fn line(&self, _: &str) {}
    fn finish(&self) {}
}

/// The orbits of an `[orbits]` sweep as they are computed: a counter of the orbits
/// computed here (a branch's length is known only at its end), the units (seed and
/// direction) done of all, workers alive, the elapsed time and the last Mach number.
pub struct OrbitBar {
    bar: ProgressBar,
    units: AtomicU64,
    total: AtomicU64,
    workers: AtomicUsize,
    mach: Mutex<f64>,
}

impl OrbitBar {
    pub fn new() -> OrbitBar {
        let bar = ProgressBar::with_draw_target(None, ProgressDrawTarget::stderr());
        bar.set_style(ProgressStyle::with_template("{msg} [{elapsed_precise}] {pos} orbits {per_sec}").expect("static template"));
        bar.set_message("orbits");
        OrbitBar {
            bar,
            units: AtomicU64::new(0),
            total: AtomicU64::new(0),
            workers: AtomicUsize::new(0),
            mach: Mutex::new(f64::NAN),
        }
    }

    fn show(&self) {
        let (u, n) = (self.units.load(Ordering::Relaxed), self.total.load(Ordering::Relaxed));
        let mach = *self.mach.lock().expect("mach");
        let at = if mach.is_finite() { format!(", M = {mach:.6}") } else { String::new() };
        let w = match self.workers.load(Ordering::Relaxed) {
            0 => String::new(),
            k => format!(", {k} workers"),
        };
        self.bar.set_message(format!("orbits: {u}/{n} units{w}{at}"));
    }
}

impl Report for OrbitBar {
    fn start(&self, total: u64, done: u64) {
        self.total.store(total, Ordering::Relaxed);
        self.units.store(done, Ordering::Relaxed);
        self.show();
    }
    fn advance(&self, units: u64, workers: usize) {
        self.units.fetch_add(units, Ordering::Relaxed);
        self.workers.store(workers, Ordering::Relaxed);
        self.show();
    }
    fn line(&self, text: &str) {
        self.bar.suspend(|| eprintln!("{text}"));
    }
    fn finish(&self) {
        self.bar.finish_and_clear();
    }
    fn orbit(&self, mach: f64) {
        self.bar.inc(1);
        *self.mach.lock().expect("mach") = mach;
        self.show();
    }
}

impl Default for OrbitBar {
    fn default() -> Self {
        OrbitBar::new()
    }
}
