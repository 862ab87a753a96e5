use lbsweep::analysis::section::{Section, SectionRecorder};
use lbsweep::model::Switching;
use lbsweep::run::{Settings, Spec, trajectory};

fn main() {
    let args: Vec<f64> = std::env::args()
        .skip(1)
        .map(|a| a.parse().unwrap())
        .collect();
    let (m0, m1, n, a0, x0, span) = (
        args[0],
        args[1],
        args[2] as usize,
        args[3],
        args[4],
        args[5],
    );
    for i in 0..n {
        let m = if n == 1 {
            m0
        } else {
            m0 + (m1 - m0) * i as f64 / (n - 1) as f64
        };
        let spec = Spec::free(m, a0, x0, span, Settings::with(Switching::Events, 1e-10));
        let mut rec = SectionRecorder::<16>::new(Section::ALPHA_MAXIMA, span * 0.7);
        let (out, _) = trajectory(&spec, &mut rec).unwrap();
        let mx: Vec<f64> = rec.points.iter().map(|p| p.1[12].to_degrees()).collect();
        let lo = mx.iter().cloned().fold(f64::INFINITY, f64::min);
        let hi = mx.iter().cloned().fold(f64::NEG_INFINITY, f64::max);
        let x9max = 0.0;
        let _ = x9max;
        println!(
            "M={m:.5} n_max={} amax_lo={lo:.4} amax_hi={hi:.4} events={}",
            mx.len(),
            out.stats.events
        );
    }
}
