//! Progress bars (indicatif) for long work: a bar over the span in s for one trajectory
//! ([`Progress`]), and the runs of a sweep ([`SweepBar`], which the scheduler reports to
//! through [`Report`] and so never draws anything itself). Hidden when stderr is not a
//! terminal, so logs and tests stay clean.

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

/// The orbits of an `[orbits]` sweep as they are computed: a counter (a branch's length is
/// known only at its end), the elapsed time and the last Mach number reached.
pub struct OrbitBar(ProgressBar);

impl OrbitBar {
    pub fn new() -> OrbitBar {
        let bar = ProgressBar::with_draw_target(None, ProgressDrawTarget::stderr());
        bar.set_style(ProgressStyle::with_template("{msg} [{elapsed_precise}] {pos} orbits {per_sec}").expect("static template"));
        bar.set_message("orbits");
        OrbitBar(bar)
    }

    pub fn orbit(&self, mach: f64) {
        self.0.inc(1);
        self.0.set_message(format!("orbits, M = {mach:.6}"));
    }

    pub fn finish(&self) {
        self.0.finish_and_clear();
    }
}

impl Default for OrbitBar {
    fn default() -> Self {
        OrbitBar::new()
    }
}
