use lbsweep::model::Switching;
use lbsweep::run::{Settings, Spec, trajectory};

fn main() {
    let args: Vec<f64> = std::env::args()
        .skip(1)
        .map(|a| a.parse().unwrap())
        .collect();
    let (m, a0, x0, span) = (args[0], args[1], args[2], args[3]);
    let kinks = args.get(4).copied().unwrap_or(0.0) > 0.0;
    let run = |sw, rtol: f64| {
        let mut st = Settings::with(sw, rtol);
        st.locate_kinks = kinks;
        let spec = Spec::free(m, a0, x0, span, st);
        let (out, _) = trajectory(&spec, &mut ()).unwrap();
        out
    };
    let r = run(Switching::Events, 1e-13);
    for sw in [Switching::Events, Switching::FromState] {
        for e in 6..=12 {
            let rtol = 10f64.powi(-e);
            let o = run(sw, rtol);
            let err =
                o.y.iter()
                    .zip(&r.y)
                    .map(|(a, b)| (a - b).abs())
                    .fold(0.0, f64::max);
            println!(
                "{sw:?} rtol=1e-{e} err={err:.3e} rhs={} events={}",
                o.stats.rhs_evals, o.stats.events
            );
        }
    }
}
