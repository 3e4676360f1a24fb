//! `smolsed scan` and `smolsed merge`: the library's scans from flags.

use crate::args::{EngineOptions, ScanPoint};
use crate::cmd::analyze::parse_window;
use crate::progress::spinner;
use clap::Args;
use smolsed_study::scan::{Axes, Engine, Scan, ScanControl, merge as merge_shards, open, run_scan};
use smolsed_study::{StudyError, Windows, usage};
use std::collections::HashMap;
use std::path::PathBuf;
use std::sync::Mutex;

/// Flags of `smolsed scan`: the scan's own, then the engine's.
#[derive(Debug, Args)]
#[command(
    after_help = "Ranges are a:b:step (inclusive), lists a,b,c, or one value.\n\
                  Example: smolsed scan --engine mc --alpha 0.3:0.7:0.05 --particles 100000 --runs 4 --out scan-mc"
)]
pub struct ScanArgs {
    /// ode, mc or particles.
    #[arg(long, default_value = "ode")]
    pub engine: String,
    /// Values of α: a:b:step, a list a,b,c, or one value.
    #[arg(long, allow_negative_numbers = true)]
    pub alpha: String,
    /// Values of d_f (ODE and MC) [default: the self-consistent d_f of each α].
    #[arg(long, allow_negative_numbers = true)]
    pub df: Option<String>,
    /// Values of the grid's bins per decade (ODE and MC), for convergence studies.
    #[arg(long, allow_negative_numbers = true)]
    pub bins_per_decade: Option<String>,
    /// Scan directory (created, or continued if it holds the same scan).
    #[arg(long)]
    pub out: PathBuf,
    /// Run only slice i of n (0 ≤ i < n): the points with index ≡ i mod n.
    #[arg(long)]
    pub shard: Option<String>,
    /// τ window of every point's analysis, `lo:hi`.
    #[arg(long, allow_hyphen_values = true)]
    pub tau_window: Option<String>,
    /// d_f mass window of every point's analysis (particles), `lo:hi`.
    #[arg(long, allow_hyphen_values = true)]
    pub df_window: Option<String>,
    #[command(flatten)]
    pub options: EngineOptions<ScanPoint>,
    /// (particles) Primary particles per run: one value for every point, or
    /// a list N1,N2,… (or a range) to scan the size — points
    /// `alpha-A-nN`, a `monomers` column in summary.csv.
    #[arg(long, allow_negative_numbers = true)]
    pub monomers: Option<String>,
}

/// Parses `a:b:step` (inclusive), a list `a,b,c` of values or ranges, or one
/// value; values are rounded to 1e-9 so that 0.3 + 4·0.05 is 0.5.
pub fn values(text: &str, name: &str) -> Result<Vec<f64>, StudyError> {
    let mut out = Vec::new();
    for part in text.split(',') {
        out.extend(parse_range(part, name)?);
    }
    // 0.3 + 4·0.05 is 0.5000000000000001: keep the values users typed
    Ok(out.into_iter().map(|v| (v * 1e9).round() / 1e9).collect())
}

fn parse_range(text: &str, name: &str) -> Result<Vec<f64>, StudyError> {
    let parts: Vec<&str> = text.split(':').collect();
    let num = |s: &str| -> Result<f64, StudyError> {
        let v: f64 = s
            .trim()
            .parse()
            .map_err(|_| usage(format!("--{name}: '{s}' is not a number")))?;
        if v.is_finite() {
            Ok(v)
        } else {
            Err(usage(format!("--{name}: '{s}' is not finite")))
        }
    };
    match parts.as_slice() {
        [one] => Ok(vec![num(one)?]),
        [a, b, step] => {
            let (a, b, step) = (num(a)?, num(b)?, num(step)?);
            if step <= 0.0 || b < a {
                return Err(usage(format!(
                    "--{name}: range {text} needs start ≤ stop and a positive step"
                )));
            }
            let n = ((b - a) / step + 1e-9).floor() as usize;
            if n > 10_000 {
                return Err(usage(format!(
                    "--{name}: range {text} has more than 10000 points"
                )));
            }
            Ok((0..=n).map(|k| a + step * k as f64).collect())
        }
        _ => Err(usage(format!(
            "--{name}: expected a number or start:stop:step, got '{text}'"
        ))),
    }
}

/// [`values`] that must all be positive integers.
fn integers(text: &str, name: &str) -> Result<Vec<u64>, StudyError> {
    values(text, name)?
        .into_iter()
        .map(|v| {
            if v >= 1.0 && v.fract() == 0.0 {
                Ok(v as u64)
            } else {
                Err(usage(format!(
                    "--{name} values must be positive integers, got {v}"
                )))
            }
        })
        .collect()
}

fn parse_shard(text: &str) -> Result<(usize, usize), StudyError> {
    let bad = || usage(format!("--shard must be i/n with 0 ≤ i < n, got '{text}'"));
    let (i, n) = text.split_once('/').ok_or_else(bad)?;
    let (i, n): (usize, usize) = (
        i.trim().parse().map_err(|_| bad())?,
        n.trim().parse().map_err(|_| bad())?,
    );
    if n == 0 || i >= n {
        return Err(bad());
    }
    Ok((i, n))
}

impl ScanArgs {
    /// The library's scan.
    pub fn scan(&self) -> Result<Scan, StudyError> {
        let engine = Engine::from_name(&self.engine)?;
        let alpha = values(&self.alpha, "alpha")?;
        let df = self.df.as_deref().map(|d| values(d, "df")).transpose()?;
        let bins = self
            .bins_per_decade
            .as_deref()
            .map(|b| integers(b, "bins-per-decade"))
            .transpose()?;
        let sizes = self
            .monomers
            .as_deref()
            .map(|m| integers(m, "monomers"))
            .transpose()?;
        // one size is an option shared by every point (names unchanged),
        // several are an axis
        let mut options = self.options.options()?;
        let monomers = match sizes {
            Some(v) if v.len() == 1 => {
                options.monomers = Some(v[0] as i64);
                None
            }
            other => other,
        };
        let shard = self.shard.as_deref().map(parse_shard).transpose()?;
        let windows = Windows {
            tau: self
                .tau_window
                .as_deref()
                .map(|t| parse_window(t, "tau_window"))
                .transpose()?,
            df: self
                .df_window
                .as_deref()
                .map(|t| parse_window(t, "df_window"))
                .transpose()?,
            ..Default::default()
        };
        Scan::new(
            engine,
            Axes {
                alpha,
                df,
                bins_per_decade: bins,
                monomers,
            },
            options,
            windows,
            shard,
        )
    }
}

/// One spinner per point, made when the point first reports.
fn point_spinners() -> Mutex<HashMap<String, indicatif::ProgressBar>> {
    Mutex::new(HashMap::new())
}

/// Runs a scan (or one shard of it).
pub fn scan(args: ScanArgs) -> Result<(), StudyError> {
    let scan = args.scan()?;
    // the output directory refused (or the scan's record made) before the
    // first line of progress
    open(&scan, &args.out)?;
    let mine = scan.mine().len();
    eprintln!(
        "smolsed scan: {} engine, {mine} of {} points{}",
        scan.engine.name(),
        scan.points.len(),
        scan.shard
            .map_or(String::new(), |(i, n)| format!(" (shard {i}/{n})"))
    );
    let bars = point_spinners();
    let progress = |point: &str, msg: String| {
        let mut bars = bars.lock().unwrap_or_else(|e| e.into_inner());
        let bar = bars.entry(point.to_string()).or_insert_with(spinner);
        bar.set_message(format!("{point}: {msg}"));
        bar.tick();
    };
    let done = |point: &str| {
        if let Some(b) = bars.lock().unwrap_or_else(|e| e.into_inner()).remove(point) {
            b.finish_and_clear();
        }
    };
    let ctl = ScanControl {
        stop: crate::cmd::run::install_stop_handler(),
        progress: &progress,
        done: &done,
        command_line: &std::env::args().collect::<Vec<_>>(),
        images: Some(&smolsed_report::images::cluster_image),
    };
    let outcome = run_scan(&scan, &args.out, &ctl)?;
    for (name, reason) in &outcome.skipped {
        eprintln!("warning: point {name}: {reason}");
    }
    if outcome.interrupted {
        return Err(StudyError::Interrupted(format!(
            "scan stopped with checkpoints; run the same command again to continue {}",
            args.out.display()
        )));
    }
    if !outcome.failed.is_empty() {
        return Err(StudyError::Numerical(format!(
            "{} of {mine} points failed (the others are in {}): {}",
            outcome.failed.len(),
            args.out.display(),
            outcome
                .failed
                .iter()
                .map(|(n, e)| format!("{n}: {}", crate::message(e)))
                .collect::<Vec<_>>()
                .join("; ")
        )));
    }
    println!(
        "{} points in {}; summary in {}",
        outcome.rows.len(),
        args.out.display(),
        args.out.join("summary.csv").display()
    );
    Ok(())
}

/// Flags of `smolsed merge`.
#[derive(Debug, Args)]
pub struct MergeArgs {
    /// The shards' scan directories (all n of them).
    #[arg(required = true)]
    pub shards: Vec<PathBuf>,
    /// The merged scan directory (must not exist or be empty).
    #[arg(long)]
    pub out: PathBuf,
}

/// Assembles the shards of one scan into one scan directory.
pub fn merge(args: MergeArgs) -> Result<(), StudyError> {
    let (n, points) = merge_shards(&args.shards, &args.out)?;
    println!(
        "merged {n} shards ({points} points) into {}",
        args.out.display()
    );
    Ok(())
}
