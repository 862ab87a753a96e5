//! Results do not depend on the host's maths library: with a shim preloaded that moves
//! every result of the host's sin, cos, exp, log, pow, atan, atan2 and sincos by one ulp
//! (as another glibc, macOS or aarch64 would differ), a sweep on the chaotic attractor
//! gives the same tables, bit for bit. Skipped where the platform cannot preload a shim
//! (no C compiler, no `LD_PRELOAD`); the shim is first shown to move a result (Python's
//! math.exp goes through the host's library), so the test can fail.

use std::path::Path;
use std::process::Command;

mod common;
use common::{ok, same_tables, tmp};

const SHIM: &str = r#"
#define _GNU_SOURCE
#include <dlfcn.h>
#include <math.h>
#define WRAP1(f) double f(double x) { static double (*real)(double); if (!real) real = dlsym(RTLD_NEXT, #f); return nextafter(real(x), INFINITY); }
#define WRAP2(f) double f(double x, double y) { static double (*real)(double, double); if (!real) real = dlsym(RTLD_NEXT, #f); return nextafter(real(x, y), INFINITY); }
WRAP1(exp) WRAP1(sin) WRAP1(cos) WRAP1(log) WRAP1(atan) WRAP1(log2) WRAP2(pow) WRAP2(atan2) WRAP2(hypot)
void sincos(double x, double *s, double *c) {
    static void (*real)(double, double *, double *);
    if (!real) real = dlsym(RTLD_NEXT, "sincos");
    real(x, s, c);
    *s = nextafter(*s, INFINITY);
    *c = nextafter(*c, INFINITY);
}
"#;

/// A one-run list sweep on the nonperiodic attractor, long enough for one ulp to grow.
const CHAOS: &str = "[run]\ntransient = 500.0\nrecord = 1500.0\n[[runs]]\nlabel = \"chaos\"\nmach = 0.3245\nalpha0 = 0.3\nxi0 = 0.1\n[output]\ntables = [\"runs\", \"maxima\", \"poincare\", \"events\"]\n";

fn run(dir: &Path, out: &str, preload: Option<&Path>) -> std::process::Output {
    let mut c = Command::new(env!("CARGO_BIN_EXE_lbsweep"));
    c.args(["run", dir.join("chaos.toml").to_str().unwrap(), "--out", dir.join(out).to_str().unwrap(), "--no-plots"]);
    if let Some(p) = preload {
        c.env("LD_PRELOAD", p);
    }
    c.output().unwrap()
}

#[test]
fn a_perturbed_host_maths_library_changes_no_table() {
    let d = tmp("host-maths");
    std::fs::write(d.join("shim.c"), SHIM).unwrap();
    let shim = d.join("shim.so");
    let built = Command::new("cc")
        .args(["-shared", "-fPIC", "-O2", "-o", shim.to_str().unwrap(), d.join("shim.c").to_str().unwrap(), "-ldl", "-lm"])
        .status();
    if !built.is_ok_and(|s| s.success()) {
        eprintln!("skipped: no C compiler to build the shim");
        return;
    }
    let exp_hex = |preload: bool| {
        let mut c = Command::new("python3");
        c.args(["-c", "import math; print(math.exp(1.0).hex())"]);
        if preload {
            c.env("LD_PRELOAD", &shim);
        }
        c.output().ok().map(|o| String::from_utf8_lossy(&o.stdout).trim().to_string())
    };
    match (exp_hex(false), exp_hex(true)) {
        (Some(a), Some(b)) if !a.is_empty() && a != b => {}
        other => {
            eprintln!("skipped: the shim does not take effect here ({other:?})");
            return;
        }
    }
    std::fs::write(d.join("chaos.toml"), CHAOS).unwrap();
    ok(&run(&d, "plain", None));
    ok(&run(&d, "shimmed", Some(&shim)));
    same_tables(&d.join("plain"), &d.join("shimmed"));
}
