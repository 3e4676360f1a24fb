//! `smolsed theory`: the exponents of paper eqs. 8–11 for given α (and d_f).

use crate::cmd::scan::values;
use clap::Args;
use smolsed_study::StudyError;
use smolsed_study::theory::theory_row;

/// Flags of `smolsed theory`.
#[derive(Debug, Clone, Args)]
pub struct TheoryArgs {
    /// α, a list a,b,c, or a range `start:stop:step` (inclusive) for a table.
    #[arg(long, allow_negative_numbers = true)]
    pub alpha: String,
    /// d_f [default: the self-consistent value for each α].
    #[arg(long, allow_negative_numbers = true)]
    pub df: Option<f64>,
    /// Print JSON (one object, or an array for several α) instead of a table.
    #[arg(long)]
    pub json: bool,
}

/// Prints the theory for one α or a table over several.
pub fn theory(args: TheoryArgs) -> Result<(), StudyError> {
    let alphas = values(&args.alpha, "alpha")?;
    let rows = alphas
        .iter()
        .map(|&a| theory_row(a, args.df))
        .collect::<Result<Vec<_>, _>>()?;
    if args.json {
        let text = if rows.len() == 1 {
            serde_json::to_string_pretty(&serde_json::to_value(&rows[0]).expect("plain data"))
        } else {
            serde_json::to_string_pretty(&serde_json::to_value(&rows).expect("plain data"))
        }
        .expect("plain data");
        println!("{text}");
        return Ok(());
    }
    println!(
        "{:>6} {:>7} {:>8} {:>8} {:>8} {:>8} {:>6} {:>16}",
        "alpha", "d_f", "mu", "nu", "lambda", "d_f*", "regime", "small-x shape"
    );
    let mut unsolved = false;
    for r in &rows {
        let star = match r.df_self_consistent {
            Some(d) => format!("{d:.4}"),
            None => {
                unsolved = true;
                "none".into()
            }
        };
        println!(
            "{:>6.3} {:>7.4} {:>8.4} {:>8.4} {:>8.4} {:>8} {:>6} {:>16}",
            r.alpha, r.df, r.mu, r.nu, r.lambda, star, r.regime, r.small_x_shape
        );
    }
    println!("d_f* = self-consistent d_f solving nu(alpha, d_f) = 1 (paper eq. 11)");
    if unsolved {
        println!(
            "d_f* = none: for alpha > 2/3, nu >= alpha + 1/3 > 1 for every d_f <= 3, so no d_f solves nu = 1; \
             d_f = 3 (the default) gels instantly, and a run that loses its mass off the grid needs --max-mass"
        );
    }
    Ok(())
}
