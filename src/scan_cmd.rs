//! `smolsed scan` and `smolsed merge`: one engine over a grid of α (and
//! optionally d_f and bins per decade), each point a normal run directory
//! `DIR/alpha-0.550/…` analysed in place, and `DIR/summary.csv` with one row
//! per point.
//!
//! A point is complete when its `point.json` (its summary row) exists; a
//! scan run again skips complete points, resumes interrupted particle points
//! from their checkpoints and redoes anything else half-written.
//! `--shard i/n` runs the points with index ≡ i (mod n) only, and `smolsed
//! merge` assembles the shards' directories into the scan that one machine
//! would have written.

use crate::output::{check_out_dir, write_atomic};
use crate::{Interrupted, usage};
use anyhow::Context;
use clap::{Args, CommandFactory, Parser};
use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};
use std::time::Instant;

/// `smolsed scan`: everything after the subcommand; the scan's own flags
/// are picked out and the rest goes to the engine.
#[derive(Debug, Args)]
pub struct ScanArgs {
    /// --engine ode|mc|particles --alpha A [--df D] [--bins-per-decade B] --out DIR [--shard i/n] [--tau-window lo:hi] [--df-window lo:hi], then any flag of the engine.
    #[arg(trailing_var_arg = true, allow_hyphen_values = true, num_args = 0..)]
    pub args: Vec<String>,
}

/// The scan's own flags.
#[derive(Debug, Parser)]
#[command(
    name = "smolsed scan",
    about = "Run one engine over a grid of alpha (and d_f, bins per decade); any other flag goes to the engine",
    after_help = "Ranges are a:b:step (inclusive), lists a,b,c, or one value.\n\
                  Example: smolsed scan --engine mc --alpha 0.3:0.7:0.05 --particles 100000 --runs 4 --out scan-mc"
)]
struct ScanFlags {
    /// ode, mc or particles [default: ode].
    #[arg(long, default_value = "ode")]
    engine: String,
    /// Values of α: a:b:step, a list a,b,c, or one value.
    #[arg(long, allow_negative_numbers = true)]
    alpha: String,
    /// Values of d_f (ODE and MC; default: the self-consistent d_f of each α).
    #[arg(long, allow_negative_numbers = true)]
    df: Option<String>,
    /// Values of the grid's bins per decade (ODE and MC), for convergence studies.
    #[arg(long, allow_negative_numbers = true)]
    bins_per_decade: Option<String>,
    /// Scan directory (created, or continued if it holds the same scan).
    #[arg(long)]
    out: PathBuf,
    /// Run only slice i of n (0 ≤ i < n): the points with index ≡ i mod n.
    #[arg(long)]
    shard: Option<String>,
    /// τ window passed to `smolsed analyze` for every point.
    #[arg(long)]
    tau_window: Option<String>,
    /// d_f mass window passed to `smolsed analyze` (particles).
    #[arg(long)]
    df_window: Option<String>,
}

/// The scan's flags that take a value.
const VALUE_FLAGS: [&str; 8] = [
    "--engine",
    "--alpha",
    "--df",
    "--bins-per-decade",
    "--out",
    "--shard",
    "--tau-window",
    "--df-window",
];

/// Engine flags a scan sets itself.
const RESERVED: [&str; 3] = ["--force", "--resume", "--config"];

/// What a scan computes (a shard differs only in `shard`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
struct Scan {
    program: String,
    version: String,
    engine: String,
    alpha: Vec<f64>,
    df: Option<Vec<f64>>,
    bins_per_decade: Option<Vec<u64>>,
    engine_args: Vec<String>,
    tau_window: Option<String>,
    df_window: Option<String>,
    points: Vec<String>,
    shard: Option<(usize, usize)>,
}

/// One point of the scan.
#[derive(Debug, Clone)]
struct Point {
    name: String,
    alpha: f64,
    df: Option<f64>,
    bins: Option<u64>,
}

/// A point's summary row, stored as its `point.json`.
#[derive(Debug, Clone, Serialize, Deserialize)]
struct Row {
    point: String,
    alpha: f64,
    df: Option<f64>,
    df_err: Option<f64>,
    bins_per_decade: Option<u64>,
    tau: Option<f64>,
    tau_err: Option<f64>,
    small_x_shape: Option<String>,
    theta: Option<f64>,
    delta: Option<f64>,
    lambda_growth: Option<f64>,
    tau_predicted: Option<f64>,
    collapse_spread: Option<f64>,
    aspect_ratio: Option<f64>,
    aspect_ratio_err: Option<f64>,
    wall_seconds: f64,
}

/// The columns of `summary.csv`, in order.
const SUMMARY_HEADER: &str = "point,alpha,df,df_err,bins_per_decade,tau,tau_err,small_x_shape,theta,delta,lambda_growth,tau_predicted,collapse_spread,aspect_ratio,aspect_ratio_err,wall_seconds";

fn values(text: &str, name: &str) -> anyhow::Result<Vec<f64>> {
    let mut out = Vec::new();
    for part in text.split(',') {
        out.extend(crate::theory_cmd::parse_range(part, name)?);
    }
    // 0.3 + 4·0.05 is 0.5000000000000001: keep the values users typed
    Ok(out.into_iter().map(|v| (v * 1e9).round() / 1e9).collect())
}

/// Splits the raw arguments into the scan's and the engine's.
fn split(raw: &[String]) -> anyhow::Result<(Vec<String>, Vec<String>)> {
    let (mut own, mut engine) = (vec!["smolsed scan".to_string()], Vec::new());
    let mut it = raw.iter();
    while let Some(a) = it.next() {
        let flag = a.split('=').next().unwrap_or(a);
        if a == "-h" || a == "--help" {
            own.push(a.clone());
        } else if VALUE_FLAGS.contains(&flag) {
            own.push(a.clone());
            if !a.contains('=') {
                let v = it
                    .next()
                    .ok_or_else(|| usage(format!("{a} needs a value")))?;
                own.push(v.clone());
            }
        } else if RESERVED.contains(&flag) {
            return Err(usage(format!(
                "{flag} cannot be given to a scan: it manages its points' directories itself"
            )));
        } else {
            engine.push(a.clone());
        }
    }
    Ok((own, engine))
}

fn parse_shard(text: &str) -> anyhow::Result<(usize, usize)> {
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

impl Scan {
    fn points(&self) -> Vec<Point> {
        let dfs: Vec<Option<f64>> = match &self.df {
            Some(v) => v.iter().map(|&d| Some(d)).collect(),
            None => vec![None],
        };
        let bins: Vec<Option<u64>> = match &self.bins_per_decade {
            Some(v) => v.iter().map(|&b| Some(b)).collect(),
            None => vec![None],
        };
        let mut out = Vec::new();
        for &alpha in &self.alpha {
            for &df in &dfs {
                for &b in &bins {
                    let mut name = format!("alpha-{alpha:.3}");
                    if let Some(d) = df {
                        name += &format!("-df-{d:.3}");
                    }
                    if let Some(b) = b {
                        name += &format!("-b{b}");
                    }
                    out.push(Point {
                        name,
                        alpha,
                        df,
                        bins: b,
                    });
                }
            }
        }
        out
    }

    /// The scan without its shard: what shards of one scan share.
    fn unsharded(&self) -> Scan {
        Scan {
            shard: None,
            ..self.clone()
        }
    }

    /// The engine's flags for one point.
    fn engine_flags(&self, p: &Point, dir: &Path) -> Vec<String> {
        let mut v = vec![format!("smolsed {}", self.engine)];
        v.extend(self.engine_args.iter().cloned());
        v.extend(["--alpha".into(), p.alpha.to_string()]);
        if let Some(d) = p.df {
            v.extend(["--df".into(), d.to_string()]);
        }
        if let Some(b) = p.bins {
            v.extend(["--bins-per-decade".into(), b.to_string()]);
        }
        v.extend(["--out".into(), dir.display().to_string()]);
        v
    }
}

#[derive(Parser)]
struct RunCli {
    #[command(flatten)]
    args: crate::config::RunArgs,
}

#[derive(Parser)]
struct ParticlesCli {
    #[command(flatten)]
    args: crate::particles_cmd::ParticlesArgs,
}

/// The engine's flags, parsed by the engine's own parser.
enum Job {
    Ode(crate::config::RunArgs),
    Mc(crate::config::RunArgs),
    Particles(crate::particles_cmd::ParticlesArgs),
}

fn parse_engine(engine: &str, flags: &[String]) -> anyhow::Result<Job> {
    let one_line = |e: clap::Error| {
        usage(format!(
            "engine flag: {}",
            crate::clap_one_line(&e).trim_start_matches("error: ")
        ))
    };
    Ok(match engine {
        "ode" => Job::Ode(RunCli::try_parse_from(flags).map_err(one_line)?.args),
        "mc" => Job::Mc(RunCli::try_parse_from(flags).map_err(one_line)?.args),
        "particles" => Job::Particles(ParticlesCli::try_parse_from(flags).map_err(one_line)?.args),
        other => {
            return Err(usage(format!(
                "unknown engine '{other}' (expected ode, mc or particles)"
            )));
        }
    })
}

/// Runs a scan (or one shard of it).
pub fn scan(args: ScanArgs) -> anyhow::Result<()> {
    let (own, engine_args) = split(&args.args)?;
    let flags = match ScanFlags::try_parse_from(&own) {
        Ok(f) => f,
        Err(e) if e.kind() == clap::error::ErrorKind::DisplayHelp => {
            let _ = ScanFlags::command().print_long_help();
            return Ok(());
        }
        Err(e) => {
            return Err(usage(
                crate::clap_one_line(&e)
                    .trim_start_matches("error: ")
                    .to_string(),
            ));
        }
    };
    let alpha = values(&flags.alpha, "--alpha")?;
    if let Some(a) = alpha.iter().find(|a| !(**a > 0.0 && **a <= 1.0)) {
        return Err(usage(format!("--alpha values must lie in (0, 1], got {a}")));
    }
    let df = flags.df.as_deref().map(|d| values(d, "--df")).transpose()?;
    let bins = flags
        .bins_per_decade
        .as_deref()
        .map(|b| {
            values(b, "--bins-per-decade")?
                .into_iter()
                .map(|v| {
                    if v >= 1.0 && v.fract() == 0.0 {
                        Ok(v as u64)
                    } else {
                        Err(usage(format!(
                            "--bins-per-decade values must be positive integers, got {v}"
                        )))
                    }
                })
                .collect::<anyhow::Result<Vec<u64>>>()
        })
        .transpose()?;
    if flags.engine == "particles" && (df.is_some() || bins.is_some()) {
        return Err(usage(
            "--df and --bins-per-decade are scanned for the ode and mc engines only (particles measure d_f)",
        ));
    }
    let shard = flags.shard.as_deref().map(parse_shard).transpose()?;
    let mut scan = Scan {
        program: "smolsed".into(),
        version: env!("CARGO_PKG_VERSION").into(),
        engine: flags.engine.clone(),
        alpha,
        df,
        bins_per_decade: bins,
        engine_args,
        tau_window: flags.tau_window.clone(),
        df_window: flags.df_window.clone(),
        points: Vec::new(),
        shard,
    };
    let points = scan.points();
    scan.points = points.iter().map(|p| p.name.clone()).collect();
    // every point's flags must parse and validate before anything runs
    for p in &points {
        match parse_engine(
            &scan.engine,
            &scan.engine_flags(p, &flags.out.join(&p.name)),
        )? {
            Job::Ode(a) => crate::config::RunConfig::resolve(a).map(|_| ())?,
            Job::Mc(a) => crate::mc_cmd::plan(a).map(|_| ())?,
            Job::Particles(a) => crate::particles_cmd::plan_from(&a).map(|_| ())?,
        }
    }
    let windows = (flags.tau_window.clone(), flags.df_window.clone());
    crate::analyze::parse_windows(windows.0.as_deref(), windows.1.as_deref())?;
    open_scan_dir(&flags.out, &scan)?;

    let mine: Vec<(usize, &Point)> = points
        .iter()
        .enumerate()
        .filter(|(k, _)| shard.is_none_or(|(i, n)| k % n == i))
        .collect();
    eprintln!(
        "smolsed scan: {} engine, {} of {} points{}",
        scan.engine,
        mine.len(),
        points.len(),
        shard.map_or(String::new(), |(i, n)| format!(" (shard {i}/{n})"))
    );
    let results: Vec<(String, anyhow::Result<Row>)> = mine
        .par_iter()
        .map(|(_, p)| (p.name.clone(), run_point(&scan, p, &flags.out)))
        .collect();
    let mut rows = Vec::new();
    let (mut failed, mut interrupted) = (Vec::new(), false);
    for (name, r) in results {
        match r {
            Ok(row) => rows.push(row),
            Err(e) if e.downcast_ref::<Interrupted>().is_some() => interrupted = true,
            Err(e) => failed.push(format!("{name}: {}", format!("{e:#}").replace('\n', " "))),
        }
    }
    write_summary(&flags.out, &scan.points, &rows)?;
    if interrupted {
        return Err(anyhow::Error::new(Interrupted(format!(
            "scan stopped with checkpoints; run the same command again to continue {}",
            flags.out.display()
        ))));
    }
    if !failed.is_empty() {
        anyhow::bail!(
            "{} of {} points failed (the others are in {}): {}",
            failed.len(),
            mine.len(),
            flags.out.display(),
            failed.join("; ")
        );
    }
    println!(
        "{} points in {}; summary in {}",
        rows.len(),
        flags.out.display(),
        flags.out.join("summary.csv").display()
    );
    Ok(())
}

/// Creates the scan directory, or checks that it holds this same scan.
fn open_scan_dir(dir: &Path, scan: &Scan) -> anyhow::Result<()> {
    let meta = dir.join("scan.json");
    if meta.is_file() {
        let old: Scan = read_scan(dir)?;
        if old != *scan {
            return Err(usage(format!(
                "{} holds a different scan (compare its scan.json); choose another --out",
                dir.display()
            )));
        }
        return Ok(());
    }
    refuse_taken(dir, "holds no scan")?;
    std::fs::create_dir_all(dir).with_context(|| format!("cannot create {}", dir.display()))?;
    write_atomic(dir, "scan.json", |w| {
        serde_json::to_writer_pretty(&mut *w, scan)?;
        writeln!(w)?;
        Ok(())
    })
}

/// Scans and merges never overwrite (there is no `--force` for them): a
/// directory that exists must be empty.
fn refuse_taken(dir: &Path, why: &str) -> anyhow::Result<()> {
    if !dir.is_dir() {
        return check_out_dir(Some(dir), false);
    }
    check_out_dir(Some(dir), false).map_err(|_| {
        usage(format!(
            "{} is not empty and {why}; choose another --out",
            dir.display()
        ))
    })
}

fn read_scan(dir: &Path) -> anyhow::Result<Scan> {
    let path = dir.join("scan.json");
    let text = std::fs::read_to_string(&path)
        .map_err(|e| usage(format!("{} is not a scan directory: {e}", dir.display())))?;
    serde_json::from_str(&text).map_err(|e| usage(format!("{} is damaged: {e}", path.display())))
}

/// Runs (or skips, or resumes) one point and analyses it.
fn run_point(scan: &Scan, p: &Point, root: &Path) -> anyhow::Result<Row> {
    let dir = root.join(&p.name);
    let done = dir.join("point.json");
    if done.is_file() {
        let text = std::fs::read_to_string(&done)?;
        if let Ok(row) = serde_json::from_str::<Row>(&text) {
            return Ok(row);
        }
    }
    let started = Instant::now();
    let resumable = scan.engine == "particles" && dir.join("checkpoint/plan.json").is_file();
    if dir.exists() && !resumable {
        std::fs::remove_dir_all(&dir)
            .with_context(|| format!("cannot clear half-written {}", dir.display()))?;
    }
    if resumable {
        let args = crate::particles_cmd::ParticlesArgs {
            resume: Some(dir.clone()),
            ..Default::default()
        };
        crate::particles_cmd::particles(args)?;
    } else {
        match parse_engine(&scan.engine, &scan.engine_flags(p, &dir))? {
            Job::Ode(a) => crate::run::run(a)?,
            Job::Mc(a) => crate::mc_cmd::mc(a)?,
            Job::Particles(a) => crate::particles_cmd::particles(a)?,
        }
    }
    crate::analyze::analyze(crate::analyze::AnalyzeArgs::of(
        &dir,
        scan.tau_window.clone(),
        scan.df_window.clone(),
    ))
    .context("analysis")?;
    let e: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("exponents.json"))?)?;
    let run: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("run.json"))?)?;
    let f = |k: &str| e[k].as_f64();
    let (df, df_err) = if scan.engine == "particles" {
        (f("df"), f("df_err"))
    } else {
        (run["parameters"]["kernel"]["df"].as_f64(), None)
    };
    let row = Row {
        point: p.name.clone(),
        alpha: p.alpha,
        df,
        df_err,
        bins_per_decade: p
            .bins
            .or(run["parameters"]["grid"]["bins_per_decade"].as_u64()),
        tau: f("tau"),
        tau_err: f("tau_err"),
        small_x_shape: e["small_x_shape"].as_str().map(String::from),
        theta: f("theta"),
        delta: f("delta"),
        lambda_growth: f("lambda_growth"),
        tau_predicted: f("tau_predicted"),
        collapse_spread: f("collapse_spread"),
        aspect_ratio: f("aspect_ratio"),
        aspect_ratio_err: f("aspect_ratio_err"),
        wall_seconds: started.elapsed().as_secs_f64(),
    };
    write_atomic(&dir, "point.json", |w| {
        serde_json::to_writer_pretty(&mut *w, &row)?;
        writeln!(w)?;
        Ok(())
    })?;
    Ok(row)
}

/// `summary.csv`: the rows in scan order.
fn write_summary(dir: &Path, order: &[String], rows: &[Row]) -> anyhow::Result<()> {
    let mut sorted: Vec<&Row> = rows.iter().collect();
    sorted.sort_by_key(|r| order.iter().position(|p| *p == r.point));
    let opt = |v: Option<f64>| v.map_or(String::new(), |x| x.to_string());
    write_atomic(dir, "summary.csv", |w| {
        writeln!(w, "{SUMMARY_HEADER}")?;
        for r in sorted {
            writeln!(
                w,
                "{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{:.3}",
                r.point,
                r.alpha,
                opt(r.df),
                opt(r.df_err),
                r.bins_per_decade.map_or(String::new(), |b| b.to_string()),
                opt(r.tau),
                opt(r.tau_err),
                r.small_x_shape.as_deref().unwrap_or(""),
                opt(r.theta),
                opt(r.delta),
                opt(r.lambda_growth),
                opt(r.tau_predicted),
                opt(r.collapse_spread),
                opt(r.aspect_ratio),
                opt(r.aspect_ratio_err),
                r.wall_seconds
            )?;
        }
        Ok(())
    })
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
pub fn merge(args: MergeArgs) -> anyhow::Result<()> {
    let scans: Vec<Scan> = args
        .shards
        .iter()
        .map(|d| read_scan(d))
        .collect::<anyhow::Result<_>>()?;
    let first = scans[0].unsharded();
    let mut seen = Vec::new();
    for (dir, s) in args.shards.iter().zip(&scans) {
        if s.unsharded() != first {
            return Err(usage(format!(
                "{} is a shard of a different scan than {} (compare their scan.json)",
                dir.display(),
                args.shards[0].display()
            )));
        }
        let Some(shard) = s.shard else {
            return Err(usage(format!(
                "{} is not a shard (no --shard)",
                dir.display()
            )));
        };
        if seen.contains(&shard) {
            return Err(usage(format!(
                "shard {}/{} is given twice",
                shard.0, shard.1
            )));
        }
        seen.push(shard);
    }
    let n = seen[0].1;
    if seen.iter().any(|s| s.1 != n) || seen.len() != n {
        return Err(usage(format!(
            "the scan has {n} shards and {} were given (or they were split differently)",
            seen.len()
        )));
    }
    // every point must be complete in the shard that owns it
    let mut rows = Vec::new();
    let mut sources = Vec::new();
    for (k, name) in first.points.iter().enumerate() {
        let s = seen.iter().position(|&(i, _)| i == k % n).unwrap();
        let dir = args.shards[s].join(name);
        let text = std::fs::read_to_string(dir.join("point.json")).map_err(|_| {
            usage(format!(
                "point {name} of shard {} is not complete (run that shard again)",
                k % n
            ))
        })?;
        let row: Row = serde_json::from_str(&text)
            .map_err(|e| usage(format!("{}/point.json is damaged: {e}", dir.display())))?;
        rows.push(row);
        sources.push(dir);
    }
    refuse_taken(&args.out, "would be mixed with the merged scan")?;
    std::fs::create_dir_all(&args.out)
        .with_context(|| format!("cannot create {}", args.out.display()))?;
    for (name, src) in first.points.iter().zip(&sources) {
        copy_dir(src, &args.out.join(name))?;
    }
    write_atomic(&args.out, "scan.json", |w| {
        serde_json::to_writer_pretty(&mut *w, &first)?;
        writeln!(w)?;
        Ok(())
    })?;
    write_summary(&args.out, &first.points, &rows)?;
    println!(
        "merged {n} shards ({} points) into {}",
        rows.len(),
        args.out.display()
    );
    Ok(())
}

fn copy_dir(from: &Path, to: &Path) -> anyhow::Result<()> {
    std::fs::create_dir_all(to).with_context(|| format!("cannot create {}", to.display()))?;
    for entry in
        std::fs::read_dir(from).with_context(|| format!("cannot read {}", from.display()))?
    {
        let entry = entry?;
        let target = to.join(entry.file_name());
        if entry.file_type()?.is_dir() {
            copy_dir(&entry.path(), &target)?;
        } else {
            std::fs::copy(entry.path(), &target)
                .with_context(|| format!("cannot copy {}", entry.path().display()))?;
        }
    }
    Ok(())
}
