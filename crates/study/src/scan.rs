//! Scans: one engine over a grid of α (and d_f, bins per decade), each point
//! a normal run directory `DIR/alpha-0.550[-df-2.200][-b40]/` analysed in
//! place, and `DIR/summary.csv` with one row per point.
//!
//! A point is complete when its `point.json` (its summary row) exists; a
//! scan run again skips complete points, resumes interrupted particle points
//! from their checkpoints and redoes anything else half-written. A shard
//! runs the points with index ≡ i (mod n) only, and [`merge`] assembles the
//! shards' directories into the scan that one machine would have written.
//!
//! [`run_scan`] runs a scan's points on this process's threads. The same
//! scan in pieces, for points run in other processes or on other machines
//! (a Python executor): [`open`] once, [`run_point`] for each point of
//! [`Scan::mine`], anywhere that sees the directory, then [`finish`] once,
//! which writes `summary.csv` — the directory [`run_scan`] writes.

use crate::engines::particles::{self, Progress, Start};
use crate::error::{IoContext, Result, StudyError, usage};
use crate::pipeline::{Windows, analyze_dir};
use crate::problem::{McProblem, OdeProblem, ParticleProblem, RunOptions};
use crate::run_dir::{copy_dir, read_json, write_atomic, write_json_ordered};
use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};
use std::sync::atomic::AtomicBool;
use std::time::Instant;

pub use crate::options::Engine;

/// What a scan computes (a shard differs only in `shard`): `scan.json`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Scan {
    /// Always `smolsed`.
    pub program: String,
    /// The program version.
    pub version: String,
    /// The engine.
    pub engine: Engine,
    /// The α of the points.
    pub alpha: Vec<f64>,
    /// The d_f of the points (ODE, MC), if scanned.
    pub df: Option<Vec<f64>>,
    /// The bins per decade of the points (ODE, MC), if scanned.
    pub bins_per_decade: Option<Vec<u64>>,
    /// The monomers per run of the points (particles), if scanned: a
    /// finite-size scan.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub monomers: Option<Vec<u64>>,
    /// The engine's options shared by every point.
    pub options: RunOptions,
    /// The analysis windows of every point.
    pub windows: Windows,
    /// The points' names, in order.
    pub points: Vec<String>,
    /// `(i, n)` for a shard.
    pub shard: Option<(usize, usize)>,
}

/// One point of the scan.
#[derive(Debug, Clone, PartialEq)]
pub struct Point {
    /// Directory name.
    pub name: String,
    /// α.
    pub alpha: f64,
    /// d_f, if scanned.
    pub df: Option<f64>,
    /// Bins per decade, if scanned.
    pub bins: Option<u64>,
    /// Monomers per run, if scanned.
    pub monomers: Option<u64>,
}

/// A point's summary row, stored as its `point.json`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Row {
    /// The point's name.
    pub point: String,
    /// α.
    pub alpha: f64,
    /// The kernel's d_f (ODE, MC) or the measured one (particles).
    pub df: Option<f64>,
    /// The measured d_f's bootstrap error (particles).
    pub df_err: Option<f64>,
    /// Bins per decade of the grid.
    pub bins_per_decade: Option<u64>,
    /// Monomers per run (particles).
    #[serde(default)]
    pub monomers: Option<u64>,
    /// τ.
    pub tau: Option<f64>,
    /// Its error.
    pub tau_err: Option<f64>,
    /// `power-law` or `bell`.
    pub small_x_shape: Option<String>,
    /// θ of the tail.
    pub theta: Option<f64>,
    /// δ of the tail.
    pub delta: Option<f64>,
    /// λ of the growth law.
    pub lambda_growth: Option<f64>,
    /// τ predicted from the growth law.
    pub tau_predicted: Option<f64>,
    /// Collapse spread.
    pub collapse_spread: Option<f64>,
    /// Large-D aspect ratio (particles).
    pub aspect_ratio: Option<f64>,
    /// Its error.
    pub aspect_ratio_err: Option<f64>,
    /// Wall time of the point.
    pub wall_seconds: f64,
    /// Why the point has no results (it cannot evolve), empty otherwise.
    #[serde(default, skip_serializing_if = "String::is_empty")]
    pub note: String,
    /// The fits of the point's analysis that are not trusted, `;`-separated
    /// (`tail;tau_predicted`; the reasons are in its exponents.json).
    #[serde(default, skip_serializing_if = "String::is_empty")]
    pub doubtful: String,
}

/// The columns of `summary.csv`, in order.
pub const SUMMARY_HEADER: &str = "point,alpha,df,df_err,bins_per_decade,monomers,tau,tau_err,small_x_shape,theta,delta,lambda_growth,tau_predicted,collapse_spread,aspect_ratio,aspect_ratio_err,wall_seconds,note,doubtful";

/// The axes of a scan: α always; d_f and bins per decade (ODE, MC) or the
/// monomers per run (particles: a finite-size scan) when scanned.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Axes {
    /// The α of the points.
    pub alpha: Vec<f64>,
    /// The d_f of the points, if scanned.
    pub df: Option<Vec<f64>>,
    /// The bins per decade of the points, if scanned.
    pub bins_per_decade: Option<Vec<u64>>,
    /// The monomers per run of the points, if scanned.
    pub monomers: Option<Vec<u64>>,
}

impl Axes {
    /// A scan over α alone.
    pub fn alpha(alpha: Vec<f64>) -> Self {
        Axes {
            alpha,
            ..Default::default()
        }
    }
}

impl Scan {
    /// A scan of `engine` over `axes`; the options must not set α, d_f,
    /// bins per decade or monomers when those are scanned. Scanned monomers
    /// (particles only) must each reach the options' last s.
    pub fn new(
        engine: Engine,
        axes: Axes,
        options: RunOptions,
        windows: Windows,
        shard: Option<(usize, usize)>,
    ) -> Result<Self> {
        let Axes {
            alpha,
            df,
            bins_per_decade,
            monomers,
        } = axes;
        // the particles take α = 0 (v = 1/R_g); the kernels need α > 0
        let lowest = if engine == Engine::Particles {
            0.0
        } else {
            f64::MIN_POSITIVE
        };
        if let Some(a) = alpha.iter().find(|a| !(**a >= lowest && **a <= 1.0)) {
            let range = if engine == Engine::Particles {
                "[0, 1]"
            } else {
                "(0, 1]"
            };
            return Err(crate::invalid(
                "alpha",
                format!("values must lie in {range}, got {a}"),
            ));
        }
        if engine == Engine::Particles && (df.is_some() || bins_per_decade.is_some()) {
            let param = if df.is_some() {
                "df"
            } else {
                "bins_per_decade"
            };
            return Err(crate::invalid(
                param,
                "is scanned for the ode and mc engines only (particles measure d_f)",
            ));
        }
        if monomers.is_some() && engine != Engine::Particles {
            return Err(crate::invalid(
                "monomers",
                "is scanned for the particles engine only (ode and mc have no monomers; mc takes `particles`)",
            ));
        }
        if let Some((i, n)) = shard
            && (n == 0 || i >= n)
        {
            return Err(crate::invalid(
                "shard",
                format!("must be i/n with 0 ≤ i < n, got {i}/{n}"),
            ));
        }
        windows.check()?;
        let mut scan = Scan {
            program: "smolsed".into(),
            version: crate::VERSION.into(),
            engine,
            alpha,
            df,
            bins_per_decade,
            monomers,
            options,
            windows,
            points: Vec::new(),
            shard,
        };
        scan.points = scan.grid().iter().map(|p| p.name.clone()).collect();
        // every point must validate before anything runs
        for p in scan.grid() {
            scan.check_point(&p)?;
        }
        Ok(scan)
    }

    /// Every point, α outermost.
    pub fn grid(&self) -> Vec<Point> {
        let dfs: Vec<Option<f64>> = match &self.df {
            Some(v) => v.iter().map(|&d| Some(d)).collect(),
            None => vec![None],
        };
        let bins: Vec<Option<u64>> = match &self.bins_per_decade {
            Some(v) => v.iter().map(|&b| Some(b)).collect(),
            None => vec![None],
        };
        let sizes: Vec<Option<u64>> = match &self.monomers {
            Some(v) => v.iter().map(|&n| Some(n)).collect(),
            None => vec![None],
        };
        let mut out = Vec::new();
        for &alpha in &self.alpha {
            for &df in &dfs {
                for &b in &bins {
                    for &n in &sizes {
                        let mut name = format!("alpha-{alpha:.3}");
                        if let Some(d) = df {
                            name += &format!("-df-{d:.3}");
                        }
                        if let Some(b) = b {
                            name += &format!("-b{b}");
                        }
                        if let Some(n) = n {
                            name += &format!("-n{n}");
                        }
                        out.push(Point {
                            name,
                            alpha,
                            df,
                            bins: b,
                            monomers: n,
                        });
                    }
                }
            }
        }
        out
    }

    /// The scan without its shard: what shards of one scan share.
    pub fn unsharded(&self) -> Scan {
        Scan {
            shard: None,
            ..self.clone()
        }
    }

    /// The options of one point.
    pub fn options_of(&self, p: &Point) -> RunOptions {
        RunOptions {
            alpha: Some(p.alpha),
            df: p.df.or(self.options.df),
            bins_per_decade: p.bins.or(self.options.bins_per_decade),
            monomers: p.monomers.map(|n| n as i64).or(self.options.monomers),
            ..self.options.clone()
        }
    }

    fn check_point(&self, p: &Point) -> Result<()> {
        let o = self.options_of(p);
        let r = match self.engine {
            Engine::Ode => OdeProblem::resolve(&o).map(|_| ()),
            Engine::Mc => McProblem::resolve(&o).map(|_| ()),
            Engine::Particles => ParticleProblem::resolve(&o).map(|_| ()),
        };
        r.map_err(|e| e.context(format!("point {}", p.name)))
    }

    /// The points this scan (or shard) runs.
    pub fn mine(&self) -> Vec<Point> {
        self.grid()
            .into_iter()
            .enumerate()
            .filter(|(k, _)| self.shard.is_none_or(|(i, n)| k % n == i))
            .map(|(_, p)| p)
            .collect()
    }
}

/// How a scan reports on its points.
pub struct ScanControl<'a> {
    /// Set to make particle points checkpoint and stop.
    pub stop: &'a AtomicBool,
    /// `(point, message)` now and then from the points' threads.
    pub progress: &'a (dyn Fn(&str, String) + Sync),
    /// `(point, message)` once when a point is done.
    pub done: &'a (dyn Fn(&str) + Sync),
    /// How the scan was asked for, recorded in every point's `run.json`.
    pub command_line: &'a [String],
    /// Draws the particle points' sample clusters (`None`: no `images/`).
    pub images: Option<&'a particles::ImageRenderer>,
}

/// What a scan run ended with.
#[derive(Debug)]
pub struct ScanOutcome {
    /// The rows of the points that finished (or were already complete).
    pub rows: Vec<Row>,
    /// The points that failed, with their errors.
    pub failed: Vec<(String, StudyError)>,
    /// Whether a particle point stopped with a checkpoint.
    pub interrupted: bool,
    /// The points that cannot evolve, with the reason (recorded in
    /// `summary.csv`, not failures).
    pub skipped: Vec<(String, String)>,
}

/// Creates the scan directory `dir` with its `scan.json`, or checks that
/// it holds this same scan (a scan continued).
pub fn open(scan: &Scan, dir: &Path) -> Result<()> {
    if dir.join("scan.json").is_file() {
        let old = read_scan(dir)?;
        if old != *scan {
            return Err(usage(format!(
                "{} holds a different scan (compare its scan.json); choose another output directory",
                dir.display()
            )));
        }
        return Ok(());
    }
    refuse_taken(dir, "holds no scan")?;
    std::fs::create_dir_all(dir).io(|| format!("cannot create {}", dir.display()))?;
    write_json_ordered(dir, "scan.json", scan)
}

/// Scans and merges never overwrite: a directory that exists must be empty.
fn refuse_taken(dir: &Path, why: &str) -> Result<()> {
    if !dir.is_dir() {
        return crate::run_dir::check_out_dir(Some(dir), false);
    }
    crate::run_dir::check_out_dir(Some(dir), false).map_err(|_| {
        usage(format!(
            "{} is not empty and {why}; choose another output directory",
            dir.display()
        ))
    })
}

/// Reads `DIR/scan.json`.
pub fn read_scan(dir: &Path) -> Result<Scan> {
    let path = dir.join("scan.json");
    let text = std::fs::read_to_string(&path)
        .map_err(|e| usage(format!("{} is not a scan directory: {e}", dir.display())))?;
    serde_json::from_str(&text).map_err(|e| usage(format!("{} is damaged: {e}", path.display())))
}

/// Runs a scan (or its shard) into `dir`, points in parallel, and writes
/// `summary.csv`. Failed points are reported in the outcome, not raised.
pub fn run_scan(scan: &Scan, dir: &Path, ctl: &ScanControl) -> Result<ScanOutcome> {
    open(scan, dir)?;
    let mine = scan.mine();
    let results: Vec<(String, Result<Row>)> = mine
        .par_iter()
        .map(|p| {
            let r = run_one(scan, p, dir, ctl);
            (ctl.done)(&p.name);
            (p.name.clone(), r)
        })
        .collect();
    let mut out = ScanOutcome {
        rows: Vec::new(),
        failed: Vec::new(),
        interrupted: false,
        skipped: Vec::new(),
    };
    for (name, r) in results {
        match r {
            Ok(row) => {
                if !row.note.is_empty() {
                    out.skipped.push((name, row.note.clone()));
                }
                out.rows.push(row);
            }
            Err(StudyError::Interrupted(_)) => out.interrupted = true,
            Err(e) => out.failed.push((name, e)),
        }
    }
    write_summary(dir, &scan.points, &out.rows)?;
    Ok(out)
}

/// Whether an engine error means the point cannot evolve at all (the
/// kernel vanishes on the initial distribution, every cluster falls at the
/// same speed): such a point is recorded with its reason, not failed.
fn cannot_evolve(e: &StudyError) -> Option<String> {
    let m = e.to_string();
    // an instantly gelling kernel without a cap has no meaningful ODE run
    (m.contains("the collision rate is zero")
        || m.contains("falls at the same speed")
        || m.contains("gel instantly"))
    .then_some(m)
}

/// Runs the point named `name` of `scan` into `root/name` (skipped when
/// complete, resumed from its checkpoint when a particle point was
/// interrupted), analyses it and records its row as `point.json`. Points of
/// one scan may run at the same time in different processes: each writes
/// only its own directory. `root` need not hold the `scan.json` (see
/// [`open`]); a name that is not one of the scan's points is a usage error.
pub fn run_point(scan: &Scan, name: &str, root: &Path, ctl: &ScanControl) -> Result<Row> {
    let p = scan
        .grid()
        .into_iter()
        .find(|p| p.name == name)
        .ok_or_else(|| {
            usage(format!(
                "the scan has no point {name} (its points: {})",
                scan.points.join(", ")
            ))
        })?;
    run_one(scan, &p, root, ctl)
}

/// Writes `summary.csv` of the points of `scan` (or of its shard) that are
/// complete in `dir` and returns their rows, in scan order: what
/// [`run_scan`] writes once its points have run.
pub fn finish(scan: &Scan, dir: &Path) -> Result<Vec<Row>> {
    let mut rows = Vec::new();
    for p in scan.mine() {
        let path = dir.join(&p.name).join("point.json");
        if path.is_file() {
            rows.push(read_json(&path)?);
        }
    }
    write_summary(dir, &scan.points, &rows)?;
    Ok(rows)
}

/// Runs (or skips, or resumes) one point and analyses it.
fn run_one(scan: &Scan, p: &Point, root: &Path, ctl: &ScanControl) -> Result<Row> {
    let dir = root.join(&p.name);
    let done = dir.join("point.json");
    if done.is_file()
        && let Ok(row) = read_json::<Row>(&done)
    {
        return Ok(row);
    }
    let started = Instant::now();
    let resumable = scan.engine == Engine::Particles && particles::has_checkpoint(&dir);
    if dir.exists() && !resumable {
        std::fs::remove_dir_all(&dir)
            .io(|| format!("cannot clear half-written {}", dir.display()))?;
    }
    let options = scan.options_of(p);
    let ran = run_engine(scan, p, &dir, &options, resumable, ctl, started);
    let note = match ran {
        Ok(note) => note.unwrap_or_default(),
        Err(e) => {
            return match cannot_evolve(&e) {
                Some(reason) => {
                    let row = skipped_row(scan, p, &options, reason, started);
                    std::fs::create_dir_all(&dir)
                        .io(|| format!("cannot create {}", dir.display()))?;
                    write_json_ordered(&dir, "point.json", &row)?;
                    Ok(row)
                }
                None => Err(e),
            };
        }
    };
    let windows = Windows {
        tau: scan.windows.tau,
        df: scan.windows.df,
        ..Default::default()
    };
    let a = analyze_dir(&dir, &windows).map_err(|e| e.context("analysis"))?;
    let e = &a.exponents;
    let meta: crate::RunMeta = read_json(&dir.join("run.json"))?;
    let (df, df_err) = match scan.engine {
        Engine::Particles => (e.df.value, e.df.err),
        _ => (meta.kernel_df(), None),
    };
    let bins = Some(meta.bins_per_decade());
    let row = Row {
        point: p.name.clone(),
        alpha: p.alpha,
        df,
        df_err,
        bins_per_decade: p.bins.or(bins),
        monomers: match &meta.engine {
            crate::run_dir::EngineMeta::Particles(m) => Some(m.parameters.monomers as u64),
            _ => None,
        },
        tau: e.tau.value,
        tau_err: e.tau.err,
        small_x_shape: Some(e.shape.name.clone()),
        theta: e.tail.theta,
        delta: e.tail.delta,
        lambda_growth: e.growth.lambda,
        tau_predicted: e.predicted.value,
        collapse_spread: e.collapse.spread,
        aspect_ratio: e.aspect.value,
        aspect_ratio_err: e.aspect.err,
        wall_seconds: started.elapsed().as_secs_f64(),
        note,
        doubtful: e.doubtful().join(";"),
    };
    write_json_ordered(&dir, "point.json", &row)?;
    Ok(row)
}

/// The summary row of a point that cannot evolve: its axes and why.
fn skipped_row(
    scan: &Scan,
    p: &Point,
    options: &RunOptions,
    reason: String,
    started: Instant,
) -> Row {
    Row {
        point: p.name.clone(),
        alpha: p.alpha,
        df: options.df.or_else(|| {
            (scan.engine != Engine::Particles).then(|| smolsed_kernel::self_consistent_df(p.alpha))
        }),
        df_err: None,
        bins_per_decade: p.bins.or(options.bins_per_decade).or_else(|| {
            (scan.engine != Engine::Particles).then_some(crate::problem::DEFAULT_BINS_PER_DECADE)
        }),
        monomers: (scan.engine == Engine::Particles).then(|| {
            options
                .monomers
                .map_or(crate::problem::DEFAULT_MONOMERS as u64, |n| n as u64)
        }),
        tau: None,
        tau_err: None,
        small_x_shape: None,
        theta: None,
        delta: None,
        lambda_growth: None,
        tau_predicted: None,
        collapse_spread: None,
        aspect_ratio: None,
        aspect_ratio_err: None,
        wall_seconds: started.elapsed().as_secs_f64(),
        note: format!("cannot evolve: {reason}"),
        doubtful: String::new(),
    }
}

/// A point's note: why it stopped early (`first`), then the run's
/// warnings (run.json's), joined by "; "; `None` when there is neither.
fn warned(meta: &crate::RunMeta, first: Option<String>) -> Option<String> {
    let parts: Vec<String> = first
        .into_iter()
        .chain(meta.warnings().iter().cloned())
        .collect();
    (!parts.is_empty()).then(|| parts.join("; "))
}

/// Runs the engine of one point into `dir`; returns a note when the run
/// stopped before its last output or warned (relayed on stderr and kept in
/// the summary's `note`).
fn run_engine(
    scan: &Scan,
    p: &Point,
    dir: &Path,
    options: &RunOptions,
    resumable: bool,
    ctl: &ScanControl,
    started: Instant,
) -> Result<Option<String>> {
    let command_line = ctl.command_line.to_vec();
    let name = p.name.as_str();
    match scan.engine {
        Engine::Ode => {
            let problem = OdeProblem::resolve(options)?;
            let mut last = Instant::now();
            crate::run_ode(&problem, command_line, |t, s| {
                if last.elapsed().as_millis() > 100 {
                    (ctl.progress)(name, format!("t = {t:.4}  s = {s:.4e}"));
                    last = Instant::now();
                }
            })
            .and_then(|d| {
                d.save(Some(dir), false)?;
                Ok(warned(&d.meta, None))
            })
        }
        Engine::Mc => {
            let problem = McProblem::resolve(options)?;
            let progress = |r: usize, pr: &smolsed_mc::Process| {
                if started.elapsed().as_secs_f64() > 1.0 {
                    (ctl.progress)(
                        name,
                        format!(
                            "run {r}: t = {:.4}  s = {:.4e}  clusters = {}",
                            pr.t(),
                            pr.s(),
                            pr.clusters()
                        ),
                    );
                }
            };
            let data = crate::run_mc(&problem, command_line, &progress)?;
            data.save(Some(dir), false)?;
            let incomplete = match &data.meta.engine {
                crate::run_dir::EngineMeta::Mc(m) => {
                    m.message.as_ref().map(|m| format!("incomplete: {m}"))
                }
                _ => None,
            };
            Ok(warned(&data.meta, incomplete))
        }
        Engine::Particles => {
            let start = if resumable {
                Start::Resume(dir.to_path_buf())
            } else {
                Start::Fresh {
                    plan: ParticleProblem::resolve(options)?,
                    out: Some(dir.to_path_buf()),
                    force: false,
                }
            };
            let progress = |pr: Progress| {
                (ctl.progress)(
                    name,
                    format!(
                        "run {}: s = {:.1} of {}  clusters = {}  collisions/s = {:.0}",
                        pr.run, pr.s, pr.s_end, pr.clusters, pr.collisions_per_second
                    ),
                )
            };
            let run_ctl = particles::Control {
                checkpoints: None,
                every: None,
                deadline: None,
                stop: ctl.stop,
                progress: &progress,
                images: ctl.images,
            };
            particles::particles_into_dir(start, run_ctl, command_line).map(|_| None)
        }
    }
}

/// Writes `summary.csv`: the rows in scan order.
pub fn write_summary(dir: &Path, order: &[String], rows: &[Row]) -> Result<()> {
    let text = summary_text(order, rows);
    write_atomic(dir, "summary.csv", |w| w.write_all(text.as_bytes()))
}

/// The text of `summary.csv`: the header ([`SUMMARY_HEADER`]), then the
/// rows in the order of the point names `order`.
pub fn summary_text(order: &[String], rows: &[Row]) -> String {
    let mut sorted: Vec<&Row> = rows.iter().collect();
    sorted.sort_by_key(|r| order.iter().position(|p| *p == r.point));
    let opt = |v: Option<f64>| v.map_or(String::new(), |x| x.to_string());
    let mut out = format!("{SUMMARY_HEADER}\n");
    for r in sorted {
        let note = if r.note.contains([',', '"']) {
            format!("\"{}\"", r.note.replace('"', "\"\""))
        } else {
            r.note.clone()
        };
        out += &format!(
            "{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{:.3},{note},{}\n",
            r.point,
            r.alpha,
            opt(r.df),
            opt(r.df_err),
            r.bins_per_decade.map_or(String::new(), |b| b.to_string()),
            r.monomers.map_or(String::new(), |n| n.to_string()),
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
            r.wall_seconds,
            r.doubtful
        );
    }
    out
}

/// Refuses a scan directory whose `summary.csv` is not the summary of its
/// points (a row edited, a point missing or added): what is drawn from it
/// must be what the points hold.
pub fn check_summary(dir: &Path) -> Result<()> {
    let scan = read_scan(dir)?;
    let rows = rows(dir)?;
    let path = dir.join("summary.csv");
    let text = std::fs::read_to_string(&path)
        .map_err(|e| usage(format!("cannot read {}: {e}", path.display())))?;
    let want = summary_text(&scan.points, &rows);
    if text == want {
        return Ok(());
    }
    let (have, want): (Vec<&str>, Vec<&str>) = (text.lines().collect(), want.lines().collect());
    let line = (0..have.len().max(want.len()))
        .find(|&k| have.get(k) != want.get(k))
        .unwrap_or(0);
    let point = want
        .get(line)
        .or(have.get(line))
        .and_then(|l| l.split(',').next())
        .unwrap_or("");
    Err(usage(format!(
        "{} is not the summary of the scan's points ({} rows for {} complete points; line {} differs, point {point}): it was edited or is stale; run the scan again to rewrite it (complete points are not run again)",
        path.display(),
        have.len().saturating_sub(1),
        rows.len(),
        line + 1
    )))
}

/// Reads the rows of a scan's complete points, in scan order.
pub fn rows(dir: &Path) -> Result<Vec<Row>> {
    let scan = read_scan(dir)?;
    let mut out = Vec::new();
    for name in &scan.points {
        let path = dir.join(name).join("point.json");
        if path.is_file() {
            out.push(read_json(&path)?);
        }
    }
    Ok(out)
}

/// Assembles the shards of one scan into one scan directory `out`; refuses
/// shards of different scans, a shard given twice, an incomplete set, or
/// an incomplete point. Returns the number of shards and points.
pub fn merge(shards: &[PathBuf], out: &Path) -> Result<(usize, usize)> {
    let scans: Vec<Scan> = shards.iter().map(|d| read_scan(d)).collect::<Result<_>>()?;
    let first = scans[0].unsharded();
    let mut seen = Vec::new();
    for (dir, s) in shards.iter().zip(&scans) {
        if s.unsharded() != first {
            return Err(usage(format!(
                "{} is a shard of a different scan than {} (compare their scan.json)",
                dir.display(),
                shards[0].display()
            )));
        }
        let Some(shard) = s.shard else {
            return Err(usage(format!(
                "{} is not a shard (the scan was not split)",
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
        let dir = shards[s].join(name);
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
    refuse_taken(out, "would be mixed with the merged scan")?;
    std::fs::create_dir_all(out).io(|| format!("cannot create {}", out.display()))?;
    for (name, src) in first.points.iter().zip(&sources) {
        copy_dir(src, &out.join(name))?;
    }
    write_json_ordered(out, "scan.json", &first)?;
    write_summary(out, &first.points, &rows)?;
    Ok((n, rows.len()))
}
