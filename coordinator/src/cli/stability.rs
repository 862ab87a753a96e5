//! `lbsweep stability` and `lbsweep calibrate`: the linearisation at the fixed point and
//! the κ calibration of [D3] (docs/model.md).

use clap::Args;
use lbsweep::analysis::stability::{calibrate_kappa_at, hopf_mach, linearise};
use lbsweep::model::{MACH_HOPF, ModelOptions};

use super::Error;
use super::args::ModelArgs;

#[derive(Debug, Args)]
pub struct StabilityArgs {
    /// Mach number (0.30 to 0.80, Table 1).
    #[arg(long, allow_negative_numbers = true)]
    pub mach: f64,
    #[command(flatten)]
    pub model: ModelArgs,
}

#[derive(Debug, Args)]
pub struct CalibrateArgs {
    /// Mach number at which the fixed point should lose stability.
    #[arg(long, default_value_t = MACH_HOPF, allow_negative_numbers = true)]
    pub mach: f64,
    #[command(flatten)]
    pub model: ModelArgs,
}

pub fn run_stability(a: StabilityArgs) -> Result<(), Error> {
    let opts = a.model.options()?;
    let lin = linearise(a.mach, &opts).map_err(Error::input)?;
    crate::outln!("M = {}  kappa = {}  U* = {}", lin.mach, lin.kappa, lin.kappa * lin.mach);
    crate::outln!("equilibrium: alpha = {:.6e} rad, xi = {:.6e}", lin.equilibrium[12], lin.equilibrium[14]);
    crate::outln!("eigenvalues of the frozen-mode Jacobian (per unit s), by decreasing real part:");
    for (re, im) in &lin.eigenvalues {
        crate::outln!("  {re:+.10e} {im:+.10e}i");
    }
    let verdict = if lin.max_real_part < 0.0 { "stable" } else { "unstable" };
    crate::outln!("fixed point: {verdict}");
    crate::outln!("max_real_part = {:e}", lin.max_real_part);
    Ok(())
}

pub fn run_calibrate(a: CalibrateArgs) -> Result<(), Error> {
    let mut opts: ModelOptions = a.model.options()?;
    let kappa = calibrate_kappa_at(a.mach, &opts).map_err(Error::input)?;
    opts = opts.with_kappa(kappa);
    let lin = linearise(a.mach, &opts).map_err(Error::input)?;
    let crit = lin.eigenvalues[0];
    crate::outln!("target Hopf Mach number: {}", a.mach);
    crate::outln!("critical pair at the target: {:+.3e} ± {:.6}i (frequency per unit s)", crit.0, crit.1.abs());
    crate::outln!("reduced speed U* = kappa M = {}", kappa * a.mach);
    if let Some(mh) = hopf_mach(&opts, (a.mach - 0.005).max(0.3), (a.mach + 0.005).min(0.8)).map_err(Error::input)? {
        crate::outln!("check: margin changes sign at M = {mh:.8}");
    }
    crate::outln!("kappa = {kappa:.17}");
    Ok(())
}
