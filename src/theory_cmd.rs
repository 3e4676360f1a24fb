//! `smolsed theory`: the exponents of paper eqs. 8–11 for given α (and d_f).

use crate::usage;
use clap::Args;
use serde_json::json;
use smolsed_analysis::theory::{
    Regime, diffsed_exponents, expected_shape, numerical_exponents, self_consistent_df,
};
use smolsed_kernel::{BuiltinKernel, Kernel};

/// Flags of `smolsed theory`.
#[derive(Debug, Clone, Args)]
pub struct TheoryArgs {
    /// α, or a range `start:stop:step` (inclusive) for a table.
    #[arg(long, allow_negative_numbers = true)]
    pub alpha: String,
    /// d_f [default: the self-consistent value for each α].
    #[arg(long, allow_negative_numbers = true)]
    pub df: Option<f64>,
    /// Print JSON (one object, or an array for a range) instead of a table.
    #[arg(long)]
    pub json: bool,
}

/// Parses `a` or `a:b:step` into the list of α values.
pub fn parse_range(text: &str, name: &str) -> anyhow::Result<Vec<f64>> {
    let parts: Vec<&str> = text.split(':').collect();
    let num = |s: &str| -> anyhow::Result<f64> {
        let v: f64 = s
            .trim()
            .parse()
            .map_err(|_| usage(format!("{name}: '{s}' is not a number")))?;
        if v.is_finite() {
            Ok(v)
        } else {
            Err(usage(format!("{name}: '{s}' is not finite")))
        }
    };
    match parts.as_slice() {
        [one] => Ok(vec![num(one)?]),
        [a, b, step] => {
            let (a, b, step) = (num(a)?, num(b)?, num(step)?);
            if step <= 0.0 || b < a {
                return Err(usage(format!(
                    "{name}: range {text} needs start ≤ stop and a positive step"
                )));
            }
            let n = ((b - a) / step + 1e-9).floor() as usize;
            if n > 10_000 {
                return Err(usage(format!(
                    "{name}: range {text} has more than 10000 points"
                )));
            }
            Ok((0..=n).map(|k| a + step * k as f64).collect())
        }
        _ => Err(usage(format!(
            "{name}: expected a number or start:stop:step, got '{text}'"
        ))),
    }
}

fn regime_name(r: Regime) -> &'static str {
    match r {
        Regime::NuBelowOne => "nu<1",
        Regime::NuEqualsOne => "nu=1",
        Regime::NuAboveOne => "nu>1",
    }
}

/// One row of the theory: every key the issue names, plus the numerically
/// measured exponents of the kernel as a cross-check.
fn row(alpha: f64, df: Option<f64>) -> anyhow::Result<serde_json::Value> {
    let kernel = BuiltinKernel::diffsed(alpha, df).map_err(|e| usage(e.to_string()))?;
    let BuiltinKernel::Diffsed { df, .. } = kernel else {
        unreachable!()
    };
    let e = diffsed_exponents(alpha, df);
    let n = numerical_exponents(|x, y| kernel.rate(x, y));
    Ok(json!({
        "alpha": alpha,
        "df": df,
        "mu": e.mu,
        "nu": e.nu,
        "lambda": e.lambda,
        "df_self_consistent": self_consistent_df(alpha),
        "regime": regime_name(Regime::of(e.nu)),
        "small_x_shape": expected_shape(&e),
        "numerical": { "mu": n.mu, "nu": n.nu, "lambda": n.lambda },
    }))
}

/// Prints the theory for one α or a table over a range.
pub fn theory(args: TheoryArgs) -> anyhow::Result<()> {
    let alphas = parse_range(&args.alpha, "alpha")?;
    let rows: Vec<serde_json::Value> = alphas
        .iter()
        .map(|&a| row(a, args.df))
        .collect::<anyhow::Result<_>>()?;
    if args.json {
        let out = if rows.len() == 1 {
            rows[0].clone()
        } else {
            serde_json::Value::Array(rows)
        };
        println!("{}", serde_json::to_string_pretty(&out)?);
        return Ok(());
    }
    println!(
        "{:>6} {:>7} {:>8} {:>8} {:>8} {:>8} {:>6} {:>16}",
        "alpha", "d_f", "mu", "nu", "lambda", "d_f*", "regime", "small-x shape"
    );
    for r in rows {
        println!(
            "{:>6.3} {:>7.4} {:>8.4} {:>8.4} {:>8.4} {:>8.4} {:>6} {:>16}",
            r["alpha"].as_f64().unwrap(),
            r["df"].as_f64().unwrap(),
            r["mu"].as_f64().unwrap(),
            r["nu"].as_f64().unwrap(),
            r["lambda"].as_f64().unwrap(),
            r["df_self_consistent"].as_f64().unwrap(),
            r["regime"].as_str().unwrap(),
            r["small_x_shape"].as_str().unwrap()
        );
    }
    println!("d_f* = self-consistent d_f solving nu(alpha, d_f) = 1 (paper eq. 11)");
    Ok(())
}
