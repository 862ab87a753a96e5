//! Progress bars (indicatif) for long work: a bar over the span in s for one trajectory.
//! Hidden when stderr is not a terminal, so logs and tests stay clean.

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
