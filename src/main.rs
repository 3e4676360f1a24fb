//! `smolsed`: kinetics of aggregation by differential sedimentation.
//!
//! The command line over the `smolsed-study` library: each subcommand is a
//! clap struct, a call into the library and the printing of its result.
//! `smolsed` with no subcommand runs the paper's case.

mod args;
mod cmd;
mod progress;

use clap::{Parser, Subcommand};
use smolsed_study::StudyError;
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
    Run(Box<args::RunArgs>),
    /// Run the Marcus-Lushnikov Monte Carlo of the same kernel (an exact stochastic cross-check).
    Mc(Box<args::McArgs>),
    /// Run the paper's 3-D simulation of rod clusters falling, colliding and sticking.
    Particles(Box<args::ParticlesArgs>),
    /// Fit the scaling function, tau, the tail and the growth law of a run directory.
    Analyze(cmd::analyze::AnalyzeArgs),
    /// Run one engine over a grid of alpha (and d_f, bins per decade) and summarise every point.
    Scan(Box<cmd::scan::ScanArgs>),
    /// Draw the paper's figures (PNG, SVG and CSV) from a run or scan directory into DIR/figures.
    Plot(cmd::plot::PlotArgs),
    /// Check one claim of the paper (or all) and write its verdicts, data and figures.
    Validate(cmd::validate::ValidateArgs),
    /// Assemble the shards of a scan (from --shard i/n) into one scan directory.
    Merge(cmd::scan::MergeArgs),
    /// Print the kernel exponents mu, nu, lambda and the self-consistent d_f (paper eqs. 8-11).
    Theory(cmd::theory::TheoryArgs),
    /// Collapse measured size spectra (level,D,dNdD) by the appendix scaling, beside a run's psi(D/D*) (paper fig. 7 right).
    Collapse(cmd::collapse::CollapseArgs),
}

/// The flag of each engine command, by the library's parameter name.
pub fn flag(param: &str) -> String {
    format!("--{}", param.replace('_', "-"))
}

/// A library error in the command line's words: a parameter named at the
/// start of the message becomes its flag.
pub fn message(e: &StudyError) -> String {
    let text = match e {
        StudyError::InvalidParameter { param, message }
        | StudyError::InvalidType { param, message } => match message.strip_prefix(param) {
            Some(rest) => format!("{}{rest}", flag(param)),
            None => message.clone(),
        },
        StudyError::UnknownOption(name) => format!("unknown option {}", flag(name)),
        StudyError::OutputExists { dir, checkpoint } => {
            if *checkpoint {
                format!(
                    "output directory {} holds a checkpoint: continue it with --resume {}, or --force discards it",
                    dir.display(),
                    dir.display()
                )
            } else {
                format!(
                    "output directory {} is not empty (use --force to overwrite)",
                    dir.display()
                )
            }
        }
        other => other.to_string(),
    };
    smolsed_study::options::spell(&text, flag)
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

/// A flag of another engine given to this one: say so rather than clap's
/// "unexpected argument".
fn foreign_flag(e: &clap::Error) -> Option<String> {
    use clap::error::{ContextKind, ContextValue, ErrorKind};
    if e.kind() != ErrorKind::UnknownArgument {
        return None;
    }
    let Some(ContextValue::String(arg)) = e.get(ContextKind::InvalidArg) else {
        return None;
    };
    let name = arg.split('=').next().unwrap_or(arg);
    let command = std::env::args().nth(1)?;
    let engines = ["run", "mc", "particles"];
    if !engines.contains(&command.as_str()) {
        return None;
    }
    // the flags of the other engine commands, from clap's own definitions
    let cli = <Cli as clap::CommandFactory>::command();
    let elsewhere = engines.iter().filter(|c| **c != command).any(|c| {
        cli.find_subcommand(c).is_some_and(|sub| {
            sub.get_arguments()
                .any(|a| a.get_long().is_some_and(|l| format!("--{l}") == name))
        })
    });
    elsewhere.then(|| format!("{name} does not apply to smolsed {command}"))
}

/// Restores the default action of SIGPIPE (Rust ignores it, so a write to
/// a closed pipe, `smolsed run | head -3`, would panic): the process ends
/// quietly as other command-line tools do.
fn default_sigpipe() {
    #[cfg(unix)]
    {
        unsafe extern "C" {
            fn signal(signum: i32, handler: usize) -> usize;
        }
        const SIGPIPE: i32 = 13;
        const SIG_DFL: usize = 0;
        // SAFETY: setting a signal's disposition to its default, before any
        // thread is started; no handler code runs
        unsafe {
            signal(SIGPIPE, SIG_DFL);
        }
    }
}

fn main() -> ExitCode {
    default_sigpipe();
    let cli = match Cli::try_parse() {
        Ok(cli) => cli,
        Err(e) => {
            use clap::error::ErrorKind;
            if matches!(e.kind(), ErrorKind::DisplayHelp | ErrorKind::DisplayVersion) {
                let _ = e.print();
                return ExitCode::SUCCESS;
            }
            // one line, as for every other input error
            let scan_flag = e.kind() == ErrorKind::UnknownArgument
                && std::env::args().nth(1).as_deref() == Some("scan");
            match foreign_flag(&e) {
                Some(m) => eprintln!("error: {m}"),
                // a scan passes every other flag to its engine: neither knows it
                None if scan_flag => eprintln!(
                    "error: engine flag: {} (see smolsed scan --help)",
                    clap_one_line(&e).trim_start_matches("error: ")
                ),
                None => eprintln!("{} (see smolsed --help)", clap_one_line(&e)),
            }
            return ExitCode::from(2);
        }
    };
    let result = match cli.command {
        Some(Command::Run(a)) => cmd::run::run(*a),
        Some(Command::Mc(a)) => cmd::run::mc(*a),
        Some(Command::Particles(a)) => cmd::run::particles(*a),
        Some(Command::Analyze(a)) => cmd::analyze::analyze(a),
        Some(Command::Theory(a)) => cmd::theory::theory(a),
        Some(Command::Collapse(a)) => cmd::collapse::collapse(a),
        Some(Command::Scan(a)) => cmd::scan::scan(*a),
        Some(Command::Merge(a)) => cmd::scan::merge(a),
        Some(Command::Plot(a)) => cmd::plot::plot(a),
        Some(Command::Validate(a)) => cmd::validate::validate(a),
        None => cmd::run::run(args::RunArgs::default()),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            let msg = message(&e).replace('\n', " ");
            match e {
                StudyError::Interrupted(_) => {
                    eprintln!("interrupted: {msg}");
                    ExitCode::from(130)
                }
                StudyError::Usage(_)
                | StudyError::InvalidParameter { .. }
                | StudyError::InvalidType { .. }
                | StudyError::UnknownOption(_)
                | StudyError::OutputExists { .. } => {
                    eprintln!("error: {msg}");
                    ExitCode::from(2)
                }
                StudyError::Incomplete(_) => {
                    eprintln!("incomplete: {msg}");
                    ExitCode::from(3)
                }
                StudyError::Numerical(_) | StudyError::Io { .. } => {
                    eprintln!("error: {msg}");
                    ExitCode::from(1)
                }
            }
        }
    }
}
