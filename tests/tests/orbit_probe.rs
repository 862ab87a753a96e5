use lbsweep::analysis::orbit::branch::{self, BranchOptions};
use lbsweep::analysis::orbit::flow::FlowOptions;
use lbsweep::analysis::orbit::{Constraint, Solver, correct, seed};
use lbsweep::analysis::section::Section;
use lbsweep::model::{ModelOptions, Params};
#[test]
fn probe() {
    let y = [-0.8903536465055224, -0.5547970159167503, -0.16454331747815013, 0.006334695257861744, -0.06480556413431246, -0.025743002120218888, -0.06930515167255749, 0.006387728457294826, -1.4477856265058557, 0.900681616259477, -0.048638407191636195, 0.9091962958742306, -0.2853216147220513, 0.013908319254339887, -0.07745096477425031, 0.015883143235245253];
    let p = Params::at_mach(0.322, &ModelOptions::default()).unwrap();
    let pa = |m: f64| Params::at_mach(m, &ModelOptions::default());
    let solver = Solver::new(1, Section::ALPHA_MAXIMA);
    let x = seed::onto_section(&p, &y, None, Section::ALPHA_MAXIMA, &FlowOptions::default()).unwrap();
    let sol = correct(&pa, &x, 0.322, &solver, Constraint::Mach, true).unwrap();
    let mut towards = [0.0; 18];
    towards[17] = 1.0;
    let first = branch::first(sol, &towards).unwrap();
    let last = std::cell::RefCell::new(None);
    let b = branch::follow(&pa, first, &solver, &BranchOptions { mach: (0.315, 0.33), ..Default::default() }, |p| {
        *last.borrow_mut() = Some(p.solution.clone());
        let t = p.tests();
        eprintln!("M={:.7} it={} tests={:?} mult={:.4} seq={:?}", p.orbit.mach, p.orbit.newton_iterations, t.map(|v| (v * 1e4).round() / 1e4), p.orbit.max_abs_multiplier, p.solution.flow.sequence.len());
    });
    eprintln!("{:?}", b.end);
    let l = last.borrow().clone().unwrap();
    let f = &l.flow;
    for (k, (e, t)) in f.sequence.iter().zip(&f.switch_times).enumerate() { eprintln!("  switch {k}: {} {} at s = {t:.6}", lbsweep::model::Guard::from_index(e.0 as usize).name(), e.1); }
    for x in &b.bifurcations { eprintln!("{} {} {:e} {} test {:e} {}", x.kind.name(), x.mach, x.mach_error, x.iterations, x.test_value, x.detail); }
}
