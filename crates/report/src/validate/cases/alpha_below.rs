use super::alpha_above::{regime_options, regime_scan, regime_verdicts};
use crate::validate::prelude::*;

/// The α below ½ (α = 0 is v = 1/R_g, which the particles take and the
/// kernels do not).
const ALPHAS: [f64; 5] = [0.0, 0.1, 0.2, 0.3, 0.4];

/// The regime below ½, where eq. 11 gives d_f = 2 (the fall speed's
/// feedback cannot raise d_f above the value of mass ∝ area): rods at
/// α = 0 … 0.4, quick 30 000 × 2 to s = 100, full 10⁶ × 4 to s = 1600;
/// d_f at the large-mass end against 2 (±0.1), the local d_f of each
/// point and the largest cluster's share, reported.
pub(crate) fn alpha_below_half(ctx: &Ctx, res: &Path) -> Result<Vec<Verdict>> {
    const CASE: &str = "alpha-below-half";
    let scan = regime_scan(
        ctx,
        CASE,
        &ALPHAS,
        regime_options(ctx.quick, 1_000_000, "rods"),
    )?;
    let mut out = Vec::new();
    for a in ALPHAS {
        let dir = scan.join(format!("alpha-{a:.3}"));
        let theory = format!(
            "theory (α < ½): d_f = max[2, 1/(1−α)] = {:.0}",
            smolsed_kernel::self_consistent_df(a)
        );
        out.extend(regime_verdicts(CASE, a, "rods", &dir, &theory)?);
        plot(&dir, &[])?;
        keep_figure_as(&dir, "local_df", res, &format!("local_df_alpha_{a:.2}"))?;
    }
    Ok(out)
}
