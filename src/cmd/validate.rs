//! `smolsed validate NAME [--quick] [--strict]`: the library's checks of the
//! paper's claims, with their verdict tables. Exits 1 when a judged claim
//! that is no recorded known failure fails, or a known failure leaves its
//! band (with `--strict`, also when a known failure holds: its record is
//! stale).

use clap::Args;
use smolsed_report::validate::{ValidateOptions, Verdict, failures, validate as run_cases};
use smolsed_study::StudyError;
use std::path::PathBuf;

/// Flags of `smolsed validate`.
#[derive(Debug, Args)]
pub struct ValidateArgs {
    /// A case (exact, convergence, ode-vs-mc, df-alpha, tau-alpha, phi-shape, aspect, rods-rosettes, appendix, tau-s, finite-size, bell, alpha-above-two-thirds, alpha-below-half, asymptote), several separated by commas, or all.
    pub name: String,
    /// Reduced sizes (what CI runs, seconds for all cases).
    #[arg(long)]
    pub quick: bool,
    /// Results root [default: validation/results, or validation/results-quick with --quick].
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Where the run directories go [default: validation/work, or validation/work-quick]; runs of another build there are removed and re-run.
    #[arg(long)]
    pub work: Option<PathBuf>,
    /// Also exit 1 when a recorded known failure holds (validation/expected.toml is stale); by default a known failure fails the run only when its value leaves its band.
    #[arg(long)]
    pub strict: bool,
}

/// Checks that the root `dir` of `flag` can be used before any case runs:
/// an existing directory, or one that can be made in its nearest existing
/// ancestor, either taking a new file (tried with a probe file, removed at
/// once). Creates nothing, so an unknown case still leaves no trace; a root
/// that cannot be written is a usage error of one line (exit 2), not a
/// failure found after the first case has computed.
fn usable_root(dir: &std::path::Path, flag: &str) -> Result<(), StudyError> {
    let bad = |why: String| {
        smolsed_study::usage(format!(
            "{flag} {}: cannot be used as a directory: {why}",
            dir.display()
        ))
    };
    let mut at = dir;
    while !at.exists() {
        match at.parent() {
            Some(p) if !p.as_os_str().is_empty() => at = p,
            _ => {
                at = std::path::Path::new(".");
                break;
            }
        }
    }
    if !at.is_dir() {
        return Err(bad(format!("{} is not a directory", at.display())));
    }
    let probe = at.join(format!(".smolsed-probe-{}", std::process::id()));
    std::fs::File::create(&probe).map_err(|e| bad(e.to_string()))?;
    let _ = std::fs::remove_file(&probe);
    Ok(())
}

/// Runs one case, several or all of them.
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
    for (root, flag) in [(&opts.results, "--out"), (&opts.work, "--work")] {
        usable_root(root, flag)?;
    }
    eprintln!(
        "validate {}{}",
        args.name,
        if opts.quick { " (quick)" } else { "" }
    );
    let known =
        |v: &&Verdict| v.expected.as_ref().is_some_and(|e| e.holds) && v.pass == Some(false);
    let report = |case: &str, verdicts: &[Verdict], seconds: f64| {
        eprintln!(
            "validate {case}: {} pass, {} fail ({} known to fail within their bands), {} reported ({seconds:.1} s)",
            verdicts.iter().filter(|v| v.pass == Some(true)).count(),
            verdicts.iter().filter(|v| v.pass == Some(false)).count(),
            verdicts.iter().filter(known).count(),
            verdicts.iter().filter(|v| v.pass.is_none()).count(),
        );
    };
    let say = |m: &str| eprintln!("note: {m}");
    let all = run_cases(&args.name, &opts, &say, &report)?;
    let all = &all.verdicts;
    let pass = all.iter().filter(|v| v.pass == Some(true)).count();
    let fail = all.iter().filter(|v| v.pass == Some(false)).count();
    println!(
        "{pass} pass, {fail} fail ({} known to fail within their bands) of {} verdicts; tables in {}",
        all.iter().filter(known).count(),
        all.len(),
        opts.results.display()
    );
    for v in all
        .iter()
        .filter(|v| v.pass == Some(true) && v.expected.is_some())
    {
        eprintln!(
            "note: a recorded known failure holds (validation/expected.toml is stale): {}: {}",
            v.id, v.claim
        );
    }
    let failed = failures(all, args.strict);
    if failed.is_empty() {
        return Ok(());
    }
    let list: Vec<String> = failed
        .iter()
        .map(|v| match &v.expected {
            Some(e) if !e.holds => format!(
                "{}: {} (ours {}, outside the recorded {:.3} ± {:.3})",
                v.id, v.claim, v.ours, e.value, e.band
            ),
            Some(_) => format!(
                "{}: {} holds, but is recorded as a known failure",
                v.id, v.claim
            ),
            None => format!(
                "{}: {} (ours {}, error {}, tolerance {})",
                v.id, v.claim, v.ours, v.error, v.tolerance
            ),
        })
        .collect();
    Err(StudyError::Numerical(format!(
        "{} of {} verdicts fail{}: {}",
        failed.len(),
        all.len(),
        if args.strict { " (--strict)" } else { "" },
        list.join("; ")
    )))
}
