//! `smolsed`: kinetics of aggregation by differential sedimentation.
//!
//! `smolsed run` integrates the Smoluchowski rate equations for the kernel of
//! Westbrook, Ball, Field & Heymsfield (Phys. Rev. E 70, 021403, 2004) and
//! writes `run.json`, `moments.csv` and `distribution.csv` into a run
//! directory. `smolsed` with no subcommand runs the paper's case.

mod analyze;
mod config;
mod images;
mod mc_cmd;
mod output;
mod particles_cmd;
mod plot;
mod run;
mod scan_cmd;
mod theory_cmd;
mod validate;

use clap::{Parser, Subcommand};
use std::process::ExitCode;

/// Kinetics of irreversible aggregation by differential sedimentation.
#[derive(Debug, Parser)]
#[command(name = "smolsed", version, about, long_about = None)]
struct Cli {
    #[command(subcommand)]
    command: Option<Command>,
}

#[derive(Debug, Subcommand)]
enum Command {
    /// Integrate the mean-field rate equations (paper eq. 6) and write a run directory.
    Run(Box<config::RunArgs>),
    /// Run the Marcus-Lushnikov Monte Carlo of the same kernel (an exact stochastic cross-check).
    Mc(Box<config::RunArgs>),
    /// Run the paper's 3-D simulation of rod clusters falling, colliding and sticking.
    Particles(Box<particles_cmd::ParticlesArgs>),
    /// Fit the scaling function, tau, the tail and the growth law of a run directory.
    Analyze(analyze::AnalyzeArgs),
    /// Run one engine over a grid of alpha (and d_f, bins per decade) and summarise every point.
    #[command(disable_help_flag = true)]
    Scan(scan_cmd::ScanArgs),
    /// Draw the paper's figures (PNG, SVG and CSV) from a run or scan directory into DIR/figures.
    Plot(plot::PlotArgs),
    /// Check one claim of the paper (or all) and write its verdicts, data and figures.
    Validate(validate::ValidateArgs),
    /// Assemble the shards of a scan (from --shard i/n) into one scan directory.
    Merge(scan_cmd::MergeArgs),
    /// Print the kernel exponents mu, nu, lambda and the self-consistent d_f (paper eqs. 8-11).
    Theory(theory_cmd::TheoryArgs),
}

/// An error in what the user asked for (exit code 2), as opposed to a
/// numerical failure of a valid run (exit code 1).
#[derive(Debug)]
pub struct UsageError(pub String);

impl std::fmt::Display for UsageError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.0)
    }
}

impl std::error::Error for UsageError {}

/// A long run stopped on request (SIGINT, SIGTERM or its time limit) after
/// writing a checkpoint (exit code 130).
#[derive(Debug)]
pub struct Interrupted(pub String);

impl std::fmt::Display for Interrupted {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.0)
    }
}

impl std::error::Error for Interrupted {}

/// Shorthand for a usage error.
pub fn usage(msg: impl Into<String>) -> anyhow::Error {
    anyhow::Error::new(UsageError(msg.into()))
}

/// A clap error as one line: the message and what it lists (the missing
/// arguments, say), without the usage block.
pub fn clap_one_line(e: &clap::Error) -> String {
    let text = e.to_string();
    let parts: Vec<&str> = text
        .lines()
        .map(str::trim)
        .take_while(|l| !l.starts_with("Usage:") && !l.starts_with("For more information"))
        .filter(|l| !l.is_empty())
        .collect();
    let line = parts.join(" ");
    if line.is_empty() {
        "invalid arguments".into()
    } else {
        line
    }
}

fn main() -> ExitCode {
    let cli = match Cli::try_parse() {
        Ok(cli) => cli,
        Err(e) => {
            use clap::error::ErrorKind;
            if matches!(e.kind(), ErrorKind::DisplayHelp | ErrorKind::DisplayVersion) {
                let _ = e.print();
                return ExitCode::SUCCESS;
            }
            // one line, as for every other input error
            eprintln!("{} (see smolsed --help)", clap_one_line(&e));
            return ExitCode::from(2);
        }
    };
    let result = match cli.command {
        Some(Command::Run(args)) => run::run(*args),
        Some(Command::Mc(args)) => mc_cmd::mc(*args),
        Some(Command::Particles(args)) => particles_cmd::particles(*args),
        Some(Command::Analyze(args)) => analyze::analyze(args),
        Some(Command::Theory(args)) => theory_cmd::theory(args),
        Some(Command::Scan(args)) => scan_cmd::scan(args),
        Some(Command::Merge(args)) => scan_cmd::merge(args),
        Some(Command::Plot(args)) => plot::plot(args),
        Some(Command::Validate(args)) => validate::validate(args),
        None => run::run(config::RunArgs::default()),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            let msg = format!("{e:#}").replace('\n', " ");
            if e.downcast_ref::<Interrupted>().is_some() {
                eprintln!("interrupted: {msg}");
                return ExitCode::from(130);
            }
            eprintln!("error: {msg}");
            if e.downcast_ref::<UsageError>().is_some() {
                ExitCode::from(2)
            } else {
                ExitCode::from(1)
            }
        }
    }
}
