//! `smolsed validate NAME [--quick]`: the library's checks of the paper's
//! claims, with their verdict tables.

use clap::Args;
use smolsed_study::StudyError;
use smolsed_study::validate::{ValidateOptions, Verdict, validate as run_cases};
use std::path::PathBuf;

/// Flags of `smolsed validate`.
#[derive(Debug, Args)]
pub struct ValidateArgs {
    /// A case (exact, convergence, ode-vs-mc, df-alpha, tau-alpha, phi-shape, aspect, rods-rosettes, appendix) or all.
    pub name: String,
    /// Reduced sizes (what CI runs, seconds for all cases).
    #[arg(long)]
    pub quick: bool,
    /// Results root [default: validation/results, or validation/results-quick with --quick].
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Where the run directories go [default: validation/work, or validation/work-quick].
    #[arg(long)]
    pub work: Option<PathBuf>,
}

/// Runs one case or all of them.
pub fn validate(args: ValidateArgs) -> Result<(), StudyError> {
    let suffix = if args.quick { "-quick" } else { "" };
    let opts = ValidateOptions {
        quick: args.quick,
        results: args
            .out
            .unwrap_or_else(|| PathBuf::from(format!("validation/results{suffix}"))),
        work: args
            .work
            .unwrap_or_else(|| PathBuf::from(format!("validation/work{suffix}"))),
    };
    eprintln!(
        "validate {}{}",
        args.name,
        if opts.quick { " (quick)" } else { "" }
    );
    let report = |case: &str, verdicts: &[Verdict], seconds: f64| {
        eprintln!(
            "validate {case}: {} of {} pass ({seconds:.1} s)",
            verdicts.iter().filter(|v| v.pass == Some(true)).count(),
            verdicts.len(),
        );
    };
    let all = run_cases(&args.name, &opts, &report)?;
    let pass = all.iter().filter(|v| v.pass == Some(true)).count();
    let fail = all.iter().filter(|v| v.pass == Some(false)).count();
    println!(
        "{pass} pass, {fail} fail of {} verdicts; tables in {}",
        all.len(),
        opts.results.display()
    );
    Ok(())
}
