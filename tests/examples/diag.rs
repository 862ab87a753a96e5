use lbsweep::model::{Aeroelastic, Guard, Switching};
use lbsweep::ode::{Control, Crossing, Dense, Observer};
use lbsweep::run::{Settings, Spec, trajectory};

struct Rec {
    next: f64,
    ds: f64,
    samples: Vec<(f64, [f64; 16])>,
    events: Vec<(f64, String)>,
}
impl Observer<Aeroelastic, 16> for Rec {
    fn step(&mut self, _: &Aeroelastic, d: &Dense<16>, s: f64, _: &[f64; 16], _: bool) -> Control {
        while self.next <= s {
            let mut y = [0.0; 16];
            d.eval(self.next, &mut y);
            self.samples.push((self.next, y));
            self.next += self.ds;
        }
        Control::Continue
    }
    fn event(&mut self, sys: &Aeroelastic, s: f64, y: &[f64; 16], c: &[Crossing]) -> Control {
        let names: Vec<String> = c
            .iter()
            .map(|c| {
                format!(
                    "{}{}",
                    Guard::from_index(c.guard).name(),
                    if c.rising { "+" } else { "-" }
                )
            })
            .collect();
        self.events.push((
            s,
            format!("{} -> {}", names.join(","), sys.mode_at(s, y).label()),
        ));
        Control::Continue
    }
}
fn main() {
    let args: Vec<f64> = std::env::args()
        .skip(1)
        .map(|a| a.parse().unwrap())
        .collect();
    let (m, a0, x0, span, rtol, settle) = (args[0], args[1], args[2], args[3], args[4], args[5]);
    let start = lbsweep_tests::settle(&Spec::free(
        m,
        a0,
        x0,
        settle,
        Settings::with(Switching::Events, 1e-12),
    ));
    let go = |rtol| {
        let mut r = Rec {
            next: 0.5,
            ds: 0.5,
            samples: vec![],
            events: vec![],
        };
        let mut sp = Spec::free(m, a0, x0, span, Settings::with(Switching::Events, rtol));
        sp.start = start.clone();
        trajectory(&sp, &mut r).unwrap();
        r
    };
    let a = go(rtol);
    let b = go(1e-13);
    let mut ei = 0;
    for (sa, sb) in a.samples.iter().zip(&b.samples) {
        while ei < b.events.len() && b.events[ei].0 <= sa.0 {
            let ea = a.events.get(ei).map(|e| e.0).unwrap_or(f64::NAN);
            println!(
                "   event {:.9} (dt {:.2e}) {}",
                b.events[ei].0,
                ea - b.events[ei].0,
                b.events[ei].1
            );
            ei += 1;
        }
        let err =
            sa.1.iter()
                .zip(&sb.1)
                .map(|(x, y)| (x - y).abs())
                .fold(0.0, f64::max);
        let imax = (0..16)
            .max_by(|&i, &j| {
                (sa.1[i] - sb.1[i])
                    .abs()
                    .total_cmp(&(sa.1[j] - sb.1[j]).abs())
            })
            .unwrap();
        println!("s={:.1} err={err:.3e} worst=x{}", sa.0, imax + 1);
    }
}
