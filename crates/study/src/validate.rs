//! `validate`: one check per claim of the paper and of the design, each
//! run through the same library calls a user's commands make, each
//! writing its verdicts (reference, ours, error, tolerance, pass/fail),
//! the figures behind them and the data they were read from.
//!
//! Results go to `RESULTS/NAME/` (the CLI's default is
//! `validation/results`, `validation/results-quick` with `--quick`), heavy
//! run directories to a work root, which later calls reuse: the particle
//! scan is shared by the d_f, τ, aspect-ratio and appendix cases and is
//! resumable like every scan.

use crate::error::{IoContext, Result, usage};
use crate::figures::{equal_terms_figures, plot_dir, read_columns, render_figure};
use crate::problem::{McProblem, OdeProblem, ParticleProblem, RunOptions};
use crate::run_dir::{write_atomic, write_json_ordered};
use crate::scan::{Engine, Scan, ScanControl, run_scan};
use crate::{Window, Windows};
use serde::Serialize;
use smolsed_plot::{Figure, Mark, Series};
use std::path::{Path, PathBuf};

/// The cases, in the order `all` runs them.
pub const CASES: [&str; 12] = [
    "exact",
    "convergence",
    "ode-vs-mc",
    "df-alpha",
    "tau-alpha",
    "phi-shape",
    "aspect",
    "rods-rosettes",
    "appendix",
    "tau-s",
    "finite-size",
    "bell",
];

/// One checked claim.
#[derive(Debug, Clone, Serialize)]
pub struct Verdict {
    /// The case.
    pub case: String,
    /// What is checked.
    pub claim: String,
    /// The reference value.
    pub reference: String,
    /// Our value.
    pub ours: String,
    /// The difference.
    pub error: String,
    /// The tolerance.
    pub tolerance: String,
    /// `None`: reported, not judged (no independent reference).
    pub pass: Option<bool>,
    /// `None`: the claim is expected to hold at the size it was run, and
    /// `smolsed validate` fails if it does not. `Some(why)`: a claim known
    /// not to hold at this size (measured, with the reason), still judged
    /// and shown, but not counted against the run unless `--strict`.
    pub known_fail: Option<String>,
}

impl Verdict {
    /// Marks the claim as known not to hold (at this size), with why.
    fn known_fail(mut self, why: impl Into<String>) -> Self {
        self.known_fail = Some(why.into());
        self
    }

    /// Marks the claim known not to hold when `cond`.
    fn known_fail_if(self, cond: bool, why: impl Into<String>) -> Self {
        if cond { self.known_fail(why) } else { self }
    }

    /// A judged claim that failed although it was expected to hold (with
    /// `strict`, any judged claim that failed).
    pub fn is_failure(&self, strict: bool) -> bool {
        self.pass == Some(false) && (strict || self.known_fail.is_none())
    }
}

/// The verdicts that fail the validation: judged claims that did not hold
/// although expected to (with `strict`, every judged claim that did not
/// hold, known failures included).
pub fn failures(verdicts: &[Verdict], strict: bool) -> Vec<&Verdict> {
    verdicts.iter().filter(|v| v.is_failure(strict)).collect()
}

struct Ctx {
    quick: bool,
    results: PathBuf,
    work: PathBuf,
}

impl Ctx {
    fn work_dir(&self, name: &str) -> PathBuf {
        self.work.join(name)
    }

    /// A fresh run directory under the work root (cleared first).
    fn fresh(&self, name: &str) -> Result<PathBuf> {
        let d = self.work_dir(name);
        if d.exists() {
            std::fs::remove_dir_all(&d).io(|| format!("cannot clear {}", d.display()))?;
        }
        if let Some(p) = d.parent() {
            std::fs::create_dir_all(p).io(|| format!("cannot create {}", p.display()))?;
        }
        Ok(d)
    }
}

fn verdict(
    case: &str,
    claim: impl Into<String>,
    reference: impl Into<String>,
    ours: impl Into<String>,
    error: impl Into<String>,
    tolerance: impl Into<String>,
    pass: Option<bool>,
) -> Verdict {
    Verdict {
        case: case.into(),
        claim: claim.into(),
        reference: reference.into(),
        ours: ours.into(),
        error: error.into(),
        tolerance: tolerance.into(),
        pass,
        known_fail: None,
    }
}

/// The number `key` of a JSON object read from `file`; a missing or
/// non-numeric key is an error naming the file and the key (never NaN,
/// which would make a verdict fail or pass silently).
fn num(v: &serde_json::Value, key: &str, file: &Path) -> Result<f64> {
    v[key]
        .as_f64()
        .ok_or_else(|| usage(format!("{}: no number '{key}'", file.display())))
}

/// A value and its error from a run's `exponents.json` (`key`, `key_err`).
fn measured(dir: &Path, key: &str) -> Result<(f64, f64)> {
    let file = dir.join("exponents.json");
    let e = json(&file)?;
    Ok((num(&e, key, &file)?, num(&e, &format!("{key}_err"), &file)?))
}

/// Ours `(value, error)` against the paper's `value ± tolerance`.
fn against_paper(case: &str, claim: String, paper: (f64, f64), ours: (f64, f64)) -> Verdict {
    let d = ours.0 - paper.0;
    verdict(
        case,
        claim,
        format!("paper {} ± {}", paper.0, paper.1),
        format!("{:.3} ± {:.3}", ours.0, ours.1),
        format!("{d:+.3}"),
        format!("±{}", paper.1),
        Some(d.abs() <= paper.1),
    )
}

/// Standard errors within which two measurements count as the same.
const SAME_SIGMAS: f64 = 3.0;

/// Two measurements `(value, error)` that should agree: their difference d
/// must be within `tol` and within [`SAME_SIGMAS`] of its standard error
/// σ = √(σ_a² + σ_b²) (a difference of 6σ is a difference, however small).
fn same(case: &str, claim: String, a: (f64, f64), b: (f64, f64), tol: f64) -> Verdict {
    let (d, sigma) = (a.0 - b.0, a.1.hypot(b.1));
    verdict(
        case,
        claim,
        "difference 0",
        format!("{d:+.3} ± {sigma:.3}"),
        format!("{:.1} σ", d.abs() / sigma),
        format!("±{tol} and ≤ {SAME_SIGMAS} σ"),
        Some(same_within(d, sigma, tol)),
    )
}

/// `|d| ≤ tol` and `|d| ≤ SAME_SIGMAS σ` (false for a NaN).
fn same_within(d: f64, sigma: f64, tol: f64) -> bool {
    d.abs() <= tol && d.abs() <= SAME_SIGMAS * sigma
}

fn json(path: &Path) -> Result<serde_json::Value> {
    crate::run_dir::read_json(path)
}

fn command_line(case: &str) -> Vec<String> {
    vec!["smolsed".into(), "validate".into(), case.into()]
}

fn ode(out: &Path, f: impl FnOnce(&mut RunOptions)) -> Result<()> {
    let mut o = RunOptions::default();
    f(&mut o);
    let p = OdeProblem::resolve(&o)?;
    crate::run_ode(&p, command_line("ode"), |_, _| {})?.save(Some(out), false)?;
    Ok(())
}

fn analyse(dir: &Path, df: Option<Window>) -> Result<serde_json::Value> {
    crate::analyze_dir(
        dir,
        &Windows {
            df,
            ..Default::default()
        },
    )?;
    json(&dir.join("exponents.json"))
}

/// Copies `figures/NAME.*` of a directory into the case's results.
fn keep_figures(from: &Path, to: &Path, names: &[&str]) -> Result<()> {
    names
        .iter()
        .try_for_each(|n| keep_figure_as(from, n, to, n))
}

/// Copies `figures/NAME.*` of a directory into the case's results as `NEW.*`.
fn keep_figure_as(from: &Path, name: &str, to: &Path, new: &str) -> Result<()> {
    for ext in ["png", "svg", "csv"] {
        let src = from.join("figures").join(format!("{name}.{ext}"));
        std::fs::copy(&src, to.join("figures").join(format!("{new}.{ext}")))
            .io(|| format!("no figure {}", src.display()))?;
    }
    Ok(())
}

fn plot(dir: &Path, with: &[PathBuf]) -> Result<()> {
    plot_dir(dir, with).map(|_| ())
}

fn rel(ours: f64, reference: f64) -> f64 {
    (ours - reference) / reference
}

/// A relative difference in percent, with two significant digits below
/// 10⁻⁵ (so that a small error is shown, not rounded to zero).
fn pct(x: f64) -> String {
    if x != 0.0 && x.abs() < 1e-5 {
        format!("{:+.1e}%", 100.0 * x)
    } else {
        format!("{:+.4}%", 100.0 * x)
    }
}

/// Kernel, when, end time, tolerance of M2, exact (M0, M2) at t.
type ExactCase = (&'static str, &'static str, f64, f64, fn(f64) -> (f64, f64));

/// Relative tolerance of M0 in the exact cases: the scheme conserves
/// number exactly for these kernels, so M0 is exact up to the integrator
/// (rtol 10⁻⁶); measured 3.6·10⁻¹⁰ (sum), 2.0·10⁻⁹ (constant), 7·10⁻¹³
/// (product): 10× the largest.
const EXACT_M0_TOL: f64 = 2e-8;

/// The exact solutions: moments of the constant, sum and product kernels
/// from monodisperse initial conditions (n0 = 1, dn/dt with the ½ of paper
/// eq. 5): constant M0 = 1/(1 + t/2), M2 = 1 + t; sum M0 = e^{−t},
/// M2 = e^{2t}; product (t < 1) M0 = 1 − t/2, M2 = 1/(1 − t). The M2
/// tolerances are 5× the errors measured on B = 20 (sum −0.030%, constant
/// −0.0004%, product +0.0073%), so that a change that doubles the
/// discretisation error, or a 2% error anywhere, fails.
fn exact(ctx: &Ctx, res: &Path) -> Result<Vec<Verdict>> {
    let cases: [ExactCase; 3] = [
        (
            "sum",
            "s = 10⁴ (t = ln 10⁴ / 2)",
            0.5 * 1e4f64.ln(),
            0.0015,
            |t| ((-t).exp(), (2.0 * t).exp()),
        ),
        ("constant", "mean mass ×100 (t = 198)", 198.0, 2e-5, |t| {
            (1.0 / (1.0 + 0.5 * t), 1.0 + t)
        }),
        ("product", "t = 0.8", 0.8, 3.5e-4, |t| {
            (1.0 - 0.5 * t, 1.0 / (1.0 - t))
        }),
    ];
    let mut out = Vec::new();
    let mut series = Vec::new();
    for (kernel, when, t_end, tol, exact) in cases {
        let dir = ctx.fresh(&format!("exact/{kernel}"))?;
        let times: Vec<f64> = (1..=8).map(|k| t_end * k as f64 / 8.0).collect();
        ode(&dir, |a| {
            a.kernel = Some(kernel.into());
            a.init = Some("monodisperse".into());
            a.times = Some(times.clone());
        })?;
        let rows = read_columns(&dir.join("moments.csv"), &["t", "m0", "m2"], &[])?;
        let last = rows.last().ok_or_else(|| usage("no outputs"))?;
        let (m0, m2) = exact(last[0]);
        let (e0, e2) = (rel(last[1], m0), rel(last[2], m2));
        out.push(verdict(
            "exact",
            format!("{kernel} kernel, M2 at {when}, B = 20"),
            format!("{m2:.6e} (exact)"),
            format!("{:.6e}", last[2]),
            pct(e2),
            format!("±{:.3}%", 100.0 * tol),
            Some(e2.abs() <= tol),
        ));
        out.push(verdict(
            "exact",
            format!("{kernel} kernel, M0 at {when}, B = 20"),
            format!("{m0:.6e} (exact)"),
            format!("{:.6e}", last[1]),
            pct(e0),
            format!("±{:.3}%", 100.0 * EXACT_M0_TOL),
            Some(e0.abs() <= EXACT_M0_TOL),
        ));
        series.push(Series::new(
            format!("{kernel}: |M2 − exact| / exact"),
            Mark::ErrorBars,
            rows.iter()
                .map(|r| [r[0] / t_end, rel(r[2], exact(r[0]).1).abs().max(1e-12), 0.0])
                .collect(),
        ));
    }
    render_figure(
        Figure {
            name: "exact_m2_error".into(),
            title: "Relative error of M2 against the exact solutions".into(),
            x_label: "t / t_end".into(),
            y_label: "|M2 − M2,exact| / M2,exact".into(),
            log_x: false,
            log_y: true,
            series,
        },
        &res.join("figures"),
    )?;
    Ok(out)
}

/// The diffsed ODE at α = 0.55 on each grid to `s_end`: `(B, t, M0, τ)` there.
fn convergence_runs(ctx: &Ctx, bins: &[u64], s_end: f64) -> Result<Vec<(u64, f64, f64, f64)>> {
    let mut rows = Vec::new();
    for &b in bins {
        let dir = ctx.fresh(&format!("convergence/b{b}"))?;
        ode(&dir, |a| {
            a.bins_per_decade = Some(b);
            a.s_values = Some(vec![
                s_end / 100.0,
                s_end / 30.0,
                s_end / 10.0,
                s_end / 3.0,
                s_end,
            ]);
        })?;
        let m = read_columns(&dir.join("moments.csv"), &["t", "m0"], &[])?;
        let e = analyse(&dir, None)?;
        let last = m.last().ok_or_else(|| usage("no outputs"))?;
        let tau = num(&e, "tau", &dir.join("exponents.json"))?;
        rows.push((b, last[0], last[1], tau));
    }
    Ok(rows)
}

/// Grid convergence of the diffsed ODE (α = 0.55): the time to reach
/// s = 10⁴ and τ on B = 10, 20, 40 against B = 80.
fn convergence(ctx: &Ctx, res: &Path) -> Result<Vec<Verdict>> {
    // the reference is a grid 4× finer than the judged B = 20, whose own
    // error is some 60× smaller (second order: B = 40 against B = 80 differ
    // by 0.02% in M0 where B = 20 is 0.5% off), not a neighbour of it
    let (bins, s_end): (&[u64], f64) = if ctx.quick {
        (&[10, 20, 80], 1e3)
    } else {
        (&[10, 20, 40, 80], 1e4)
    };
    let rows = convergence_runs(ctx, bins, s_end)?;
    let finest = *rows.last().unwrap();
    let mut out = Vec::new();
    let mut series = [Vec::new(), Vec::new()];
    for &(b, t, m0, tau) in &rows[..rows.len() - 1] {
        let (et, em) = (rel(t, finest.1), rel(m0, finest.2));
        series[0].push([b as f64, et.abs().max(1e-9), 0.0]);
        series[1].push([b as f64, em.abs().max(1e-9), 0.0]);
        // the default grid is judged; the others show the order
        let judged = b == 20;
        let quantities = [
            (
                "t",
                format!("{:.6}", finest.1),
                format!("{t:.6}"),
                pct(et),
                et.abs() <= 0.003,
                "±0.3%",
            ),
            (
                "M0",
                format!("{:.6e}", finest.2),
                format!("{m0:.6e}"),
                pct(em),
                em.abs() <= 0.01,
                "±1%",
            ),
            (
                "τ",
                format!("{:.4}", finest.3),
                format!("{tau:.4}"),
                format!("{:+.4}", tau - finest.3),
                (tau - finest.3).abs() <= 0.02,
                "±0.02",
            ),
        ];
        for (what, reference, ours, error, ok, tol) in quantities {
            let v = verdict(
                "convergence",
                format!(
                    "diffsed α = 0.55, {what} at s = {s_end:.0}, B = {b} against B = {}",
                    finest.0
                ),
                reference,
                ours,
                error,
                if judged { tol } else { "—" },
                judged.then_some(ok),
            );
            out.push(v.known_fail_if(
                ctx.quick && judged && what == "τ",
                "at s = 10³ the τ fit on B = 20 is 0.032 off B = 80 (few bins in its window at \
                 this s); at full size, s = 10⁴, it is 0.010 and judged",
            ));
        }
    }
    render_figure(
        Figure {
            name: "grid_convergence".into(),
            title: format!("Grid convergence, diffsed α = 0.55 at s = {s_end:.0}"),
            x_label: "bins per decade B".into(),
            y_label: format!("relative difference from B = {}", finest.0),
            log_x: true,
            log_y: true,
            series: vec![
                Series::new("t(s)", Mark::ErrorBars, series[0].clone()),
                Series::new("M0", Mark::ErrorBars, series[1].clone()),
            ],
        },
        &res.join("figures"),
    )?;
    Ok(out)
}

/// The ODE against the Monte Carlo of the same kernel: the time at which
/// each s-value is reached and M0 there, in standard errors of the MC.
fn ode_vs_mc(ctx: &Ctx, res: &Path) -> Result<Vec<Verdict>> {
    // sized to see a 2% bias in t: the SE of t at s = 20 is 0.14% at
    // 10⁶ × 8 and 0.31% at 2·10⁵ × 8, so a 2% bias is ≥ 6 SE, beyond
    // |z| ≤ 4 with ≥ 95% probability (at s = 1000 the SE is 4× larger)
    let (particles, runs) = if ctx.quick {
        (200_000, 8)
    } else {
        (1_000_000, 8)
    };
    let s_values = vec![20.0, 50.0, 150.0, 400.0, 1000.0];
    let o = ctx.fresh("ode-vs-mc/ode")?;
    let m = ctx.fresh("ode-vs-mc/mc")?;
    ode(&o, |a| a.s_values = Some(s_values.clone()))?;
    let mc = McProblem::resolve(&RunOptions {
        particles: Some(particles),
        runs: Some(runs as i64),
        s_values: Some(s_values.clone()),
        ..Default::default()
    })?;
    crate::run_mc(&mc, command_line("mc"), &|_, _| {})?.save(Some(&m), false)?;
    let od = read_columns(&o.join("moments.csv"), &["t", "m0", "s"], &[])?;
    let mc = read_columns(
        &m.join("moments.csv"),
        &["t", "m0", "s", "t_se", "m0_se"],
        &[],
    )?;
    let mut out = Vec::new();
    for (a, b) in od.iter().zip(&mc) {
        let zt = (b[0] - a[0]) / b[3];
        let zm = (b[1] - a[1]) / b[4];
        out.push(verdict(
            "ode-vs-mc",
            format!(
                "diffsed α = 0.55: t and M0 at s = {:.0} (MC {particles} × {runs})",
                a[2]
            ),
            format!("ODE t = {:.5}, M0 = {:.5e}", a[0], a[1]),
            format!(
                "MC t = {:.5} ± {:.5}, M0 = {:.5e} ± {:.1e}",
                b[0], b[3], b[1], b[4]
            ),
            format!(
                "z_t = {zt:+.2}, z_M0 = {zm:+.2} ({} in t)",
                pct(rel(b[0], a[0]))
            ),
            "|z| ≤ 4".to_string(),
            Some(zt.abs() <= 4.0 && zm.abs() <= 4.0),
        ));
    }
    analyse(&o, None)?;
    analyse(&m, None)?;
    plot(&o, std::slice::from_ref(&m))?;
    keep_figures(&o, res, &["engines_phi", "engines_growth"])?;
    // the three engines' φ at α = 0.55 (the particles' time unit differs
    // from the kernel's by the constants eq. 7 leaves out, so only φ)
    let particles = particle_scan(ctx)?.join("alpha-0.550");
    plot(&o, &[m, particles])?;
    keep_figure_as(&o, "engines_phi", res, "three_engines_phi")?;
    Ok(out)
}

/// Runs a scan into `dir` (continuing it if it is there) and refuses a
/// scan with failed points.
fn scan_into(scan: &Scan, dir: &Path) -> Result<()> {
    let stop = std::sync::atomic::AtomicBool::new(false);
    let ctl = ScanControl {
        stop: &stop,
        progress: &|_, _| {},
        done: &|_| {},
    };
    let out = run_scan(scan, dir, &ctl)?;
    match out.failed.into_iter().next() {
        Some((name, e)) => Err(e.context(format!("scan point {name}"))),
        None => Ok(()),
    }
}

/// The particle scan over α shared by the particle cases.
fn particle_scan(ctx: &Ctx) -> Result<PathBuf> {
    let dir = ctx.work_dir("particles-scan");
    let (alpha, options, df) = if ctx.quick {
        (
            vec![0.45, 0.5, 0.55, 0.65],
            RunOptions {
                monomers: Some(30_000),
                runs: Some(2),
                s_values: Some(vec![20.0, 50.0, 100.0]),
                ..Default::default()
            },
            Window {
                lo: 10.0,
                hi: 300.0,
            },
        )
    } else {
        (
            vec![0.4, 0.45, 0.5, 0.55, 0.6, 0.65],
            RunOptions {
                runs: Some(4),
                ..Default::default()
            },
            Window {
                lo: 30.0,
                hi: 3000.0,
            },
        )
    };
    let windows = Windows {
        df: Some(df),
        ..Default::default()
    };
    let scan = Scan::new(
        Engine::Particles,
        alpha,
        None,
        None,
        None,
        options,
        windows,
        None,
    )?;
    std::fs::create_dir_all(&ctx.work).io(|| format!("cannot create {}", ctx.work.display()))?;
    scan_into(&scan, &dir)?;
    Ok(dir)
}

/// The rosette run at α = 0.5 shared by the rods-against-rosettes cases.
fn rosettes(ctx: &Ctx) -> Result<PathBuf> {
    let dir = ctx.work_dir("rosettes-0.50");
    if dir.join("exponents.json").is_file() {
        return Ok(dir);
    }
    let dir = ctx.fresh("rosettes-0.50")?;
    let mut o = RunOptions {
        alpha: Some(0.5),
        monomer: Some("rosettes".into()),
        runs: Some(2),
        ..Default::default()
    };
    if ctx.quick {
        o.monomers = Some(10_000);
        o.s_values = Some(vec![20.0, 50.0, 150.0]);
    }
    let plan = ParticleProblem::resolve(&o)?;
    let stop = std::sync::atomic::AtomicBool::new(false);
    crate::engines::particles::particles_into_dir(
        crate::engines::particles::Start::Fresh {
            plan,
            out: Some(dir.clone()),
            force: false,
        },
        None,
        None,
        &stop,
        &|_| {},
        command_line("particles"),
    )?;
    let df = if ctx.quick {
        Window {
            lo: 10.0,
            hi: 500.0,
        }
    } else {
        Window {
            lo: 30.0,
            hi: 3000.0,
        }
    };
    analyse(&dir, Some(df))?;
    Ok(dir)
}

fn summary_rows(scan: &Path) -> Result<Vec<Vec<f64>>> {
    read_columns(
        &scan.join("summary.csv"),
        &[
            "alpha",
            "df",
            "df_err",
            "tau",
            "tau_err",
            "aspect_ratio",
            "aspect_ratio_err",
        ],
        &[],
    )
}

/// d_f from R_g against m over α, against max[2, 1/(1 − α)] and the
/// paper's 2.2 ± 0.1 (α = 0.55) and 2.05 ± 0.1 (α = 0.5).
fn df_alpha(ctx: &Ctx, res: &Path) -> Result<Vec<Verdict>> {
    let scan = particle_scan(ctx)?;
    plot(&scan, &[])?;
    keep_figures(&scan, res, &["df_alpha"])?;
    let point = scan.join("alpha-0.550");
    plot(&point, &[])?;
    keep_figures(&point, res, &["rg_mass", "local_df"])?;
    let mut out = Vec::new();
    for r in summary_rows(&scan)? {
        let (a, df, err) = (r[0], r[1], r[2]);
        let theory = (1.0 / (1.0 - a)).max(2.0);
        let paper = match a {
            a if (a - 0.55).abs() < 1e-9 => Some(2.2),
            a if (a - 0.5).abs() < 1e-9 => Some(2.05),
            _ => None,
        };
        let reference = match paper {
            Some(p) => format!("paper {p} ± 0.1; theory {theory:.3}"),
            None => format!("theory max[2, 1/(1−α)] = {theory:.3}"),
        };
        let against = paper.unwrap_or(theory);
        out.push(
            verdict(
                "df-alpha",
                format!("particles α = {a}: d_f from R_g against m"),
                reference,
                format!("{df:.3} ± {err:.3}"),
                format!("{:+.3}", df - against),
                "±0.1".to_string(),
                Some((df - against).abs() <= 0.1),
            )
            .known_fail_if(
                ctx.quick,
                "at quick size (30 000 rods to s = 100, m ∈ [10, 300]) the clusters are too small \
             for the asymptotic d_f: 2.16–2.37 measured for α ≤ 0.55; judged at full size",
            )
            .known_fail_if(
                a > 0.575,
                "above α = 0.55 the particles' d_f stays near 2.3 where max[2, 1/(1 − α)] rises \
             to 2.5 and 2.86 (full size: 2.29 ± 0.02 at α = 0.6, 2.35 ± 0.02 at 0.65)",
            ),
        );
    }
    Ok(out)
}

/// τ: the mean-field ODE over α to s = 10⁵ and the particle simulation at
/// α = 0.55, against the paper's 1.6 ± 0.1.
fn tau_alpha(ctx: &Ctx, res: &Path) -> Result<Vec<Verdict>> {
    let mut out = Vec::new();
    let particles = particle_scan(ctx)?;
    let s_last = |scan: &Path| -> Result<String> {
        let scan = crate::scan::read_scan(scan)?;
        let last = match &scan.options.s_values {
            Some(v) => v.last().copied(),
            None => crate::problem::DEFAULT_PARTICLE_S_VALUES.last().copied(),
        };
        Ok(last.map_or("400".into(), |v| v.to_string()))
    };
    let ode = ode_scan(ctx)?;
    for (engine, scan) in [("particles", &particles), ("mean-field ODE", &ode)] {
        let last = s_last(scan)?;
        let particles = engine == "particles";
        for r in summary_rows(scan)?.iter().filter(|r| r[0] >= 0.5 - 1e-9) {
            out.push(
                against_paper(
                    "tau-alpha",
                    format!("{engine} α = {}: τ of φ ~ x^−τ at s = {last}", r[0]),
                    (1.6, 0.1),
                    (r[3], r[4]),
                )
                .known_fail_if(
                    particles && ctx.quick,
                    "at quick size the particles end at s = 100, where τ's window m ∈ [6, 60] \
                     is x ∈ [0.06, 0.6], past the small-x range (1.73–1.80 measured)",
                )
                .known_fail_if(
                    particles && r[0] > 0.625,
                    "at α = 0.65 the particles' τ is 1.721 ± 0.030 at s = 400 (full size), 0.02 \
                     beyond the paper's 1.6 ± 0.1; α = 0.5–0.6 give 1.59–1.65",
                )
                .known_fail_if(
                    !particles,
                    "the mean-field ODE's τ is 1.14–1.29 at s = 10⁵ (full size): its τ(s) keeps \
                     falling (see tau-s); the paper's 1.6 ± 0.1 is its particle simulation's",
                ),
            );
        }
    }
    plot(&ode, &[])?;
    keep_figures(&ode, res, &["tau_alpha"])?;
    plot(&particles, &[])?;
    keep_figure_as(&particles, "tau_alpha", res, "tau_alpha_particles")?;
    Ok(out)
}

/// The mean-field ODE over α (self-consistent d_f; α = ½ has a zero kernel
/// and is left out), shared by the τ and φ-shape cases.
fn ode_scan(ctx: &Ctx) -> Result<PathBuf> {
    let dir = ctx.work_dir("ode-scan");
    let s: Vec<f64> = if ctx.quick {
        vec![100.0, 1000.0, 10000.0]
    } else {
        vec![100.0, 300.0, 1000.0, 3000.0, 10000.0, 30000.0, 100000.0]
    };
    let options = RunOptions {
        s_values: Some(s),
        ..Default::default()
    };
    let scan = Scan::new(
        Engine::Ode,
        vec![0.4, 0.45, 0.55, 0.6, 0.65],
        None,
        None,
        None,
        options,
        Windows::default(),
        None,
    )?;
    std::fs::create_dir_all(&ctx.work).io(|| format!("cannot create {}", ctx.work.display()))?;
    scan_into(&scan, &dir)?;
    Ok(dir)
}

/// The small-x shape of φ: bell-shaped for α < ½, diverging as x^−τ for
/// α ≥ ½ (paper §IV, after eq. 12), in the ODE and in the particles.
fn phi_shape(ctx: &Ctx, res: &Path) -> Result<Vec<Verdict>> {
    let mut out = Vec::new();
    for (engine, scan, figure) in [
        ("mean-field ODE", ode_scan(ctx)?, "phi_shape_ode"),
        ("particles", particle_scan(ctx)?, "phi_shape_particles"),
    ] {
        let meta = json(&scan.join("scan.json"))?;
        // φ of every point at its last s, side by side
        let file = scan.join("scan.json");
        let points: Vec<PathBuf> = meta["points"]
            .as_array()
            .filter(|p| !p.is_empty())
            .ok_or_else(|| usage(format!("{}: no points", file.display())))?
            .iter()
            .map(|p| {
                p.as_str()
                    .map(|p| scan.join(p))
                    .ok_or_else(|| usage(format!("{}: a point is not a name", file.display())))
            })
            .collect::<Result<_>>()?;
        plot(&points[0], &points[1..])?;
        keep_figure_as(&points[0], "engines_phi", res, figure)?;
        for point in &points {
            let file = point.join("point.json");
            let p = json(&file)?;
            let alpha = num(&p, "alpha", &file)?;
            let shape = p["small_x_shape"]
                .as_str()
                .ok_or_else(|| usage(format!("{}: no small_x_shape", file.display())))?;
            let expected = if alpha < 0.5 { "bell" } else { "power-law" };
            out.push(verdict(
                "phi-shape",
                format!("{engine} α = {alpha}: small-x shape of φ"),
                format!("paper: {expected}"),
                format!("{shape} (τ = {:.2})", p["tau"].as_f64().unwrap_or(f64::NAN)),
                if shape == expected {
                    "—"
                } else {
                    "other shape"
                }
                .to_string(),
                "same shape".to_string(),
                Some(shape == expected),
            )
            .known_fail_if(
                ctx.quick && alpha < 0.425 && engine != "particles",
                "at quick size (s = 10⁴) the ODE's φ at α = 0.4 has not yet turned over at the \
                 low end of the window (power law, τ = 0.65); a bell at full size, s = 10⁵",
            )
            .known_fail_if(
                alpha < 0.5 && (engine == "particles" || alpha > 0.425),
                if engine == "particles" {
                    "below α = ½ the particles' φ still rises towards small x at the sizes run \
                     (full size: power law with τ ≈ 1.8 at α = 0.4 and 0.45) where the paper saw a peak"
                } else {
                    "at α = 0.45 the ODE's φ still rises towards the low end of the window \
                     (full size, s = 10⁵: power law, τ = 0.73); at α = 0.4 it is a bell"
                },
            ));
        }
    }
    Ok(out)
}

/// The projected aspect ratio at large D, α = 0.5, rods and rosettes.
fn aspect(ctx: &Ctx, res: &Path) -> Result<Vec<Verdict>> {
    let rods = particle_scan(ctx)?.join("alpha-0.500");
    let ros = rosettes(ctx)?;
    plot(&rods, std::slice::from_ref(&ros))?;
    keep_figures(&rods, res, &["aspect_ratio"])?;
    let mut out = Vec::new();
    for (label, dir) in [("rods", &rods), ("rosettes", &ros)] {
        out.push(against_paper(
            "aspect",
            format!("α = 0.5 {label}: D_w/D for D ≥ 5"),
            (0.65, 0.05),
            measured(dir, "aspect_ratio")?,
        ));
    }
    Ok(out)
}

/// Rods against rosettes at α = 0.5: the same d_f (paper 2.05 ± 0.1).
fn rods_rosettes(ctx: &Ctx, res: &Path) -> Result<Vec<Verdict>> {
    let rods = particle_scan(ctx)?.join("alpha-0.500");
    let ros = rosettes(ctx)?;
    plot(&ros, &[])?;
    keep_figures(&ros, res, &["rg_mass", "local_df"])?;
    let (r, s) = (measured(&rods, "df")?, measured(&ros, "df")?);
    let mut out = Vec::new();
    for (label, dir) in [("rods", &rods), ("rosettes", &ros)] {
        out.push(
            against_paper(
                "rods-rosettes",
                format!("α = 0.5 {label}: d_f"),
                (2.05, 0.1),
                measured(dir, "df")?,
            )
            .known_fail_if(
                ctx.quick && label == "rods",
                "at quick size the rods' clusters are too small for the asymptotic d_f (2.37 \
                 over m ∈ [10, 300]; 2.125 ± 0.022 at full size, judged there)",
            ),
        );
        out.push(
            against_paper(
                "rods-rosettes",
                format!("α = 0.5 {label}: τ at s = 400 (monomer mass units)"),
                (1.6, 0.1),
                measured(dir, "tau")?,
            )
            .known_fail_if(
                ctx.quick && label == "rosettes",
                "at quick size the rosettes end at s = 150, where τ's window m ∈ [6, 60] \
                 reaches x = 0.4, past the small-x range (1.72 ± 0.07 measured)",
            )
            .known_fail_if(
                ctx.quick && label == "rods",
                "at quick size the runs end at s = 100, where τ's window m ∈ [6, 60] reaches \
                 x = 0.6 (1.73 ± 0.03 measured; 1.632 ± 0.016 at full size)",
            ),
        );
    }
    // the asymptotics: local d_f at the largest well-sampled masses, where
    // the monomers' own shapes (a rosette is three-dimensional at m = 3)
    // no longer show
    let local = |d: &Path| -> Result<(f64, f64)> {
        let rows = read_columns(&d.join("fractal.csv"), &["m", "df", "df_err"], &[])?;
        let (mut sw, mut swx) = (0.0, 0.0);
        for r in rows
            .iter()
            .filter(|r| r[0] >= 200.0 && r[0] <= 1000.0 && r[2] > 0.0)
        {
            sw += 1.0 / (r[2] * r[2]);
            swx += r[1] / (r[2] * r[2]);
        }
        Ok((swx / sw, sw.sqrt().recip()))
    };
    let (lr, ls) = (local(&rods)?, local(&ros)?);
    let apart = "rods and rosettes differ by 0.13–0.14 in d_f at full size (10 σ for the \
                 local d_f, 6 σ for the fit): the paper's 'the same d_f' holds only within its ±0.1";
    out.push(
        same(
            "rods-rosettes",
            format!(
                "α = 0.5: the same asymptotic d_f — local d_f over m ∈ [200, 1000]: rods {:.3}, rosettes {:.3}",
                lr.0, ls.0
            ),
            lr,
            ls,
            0.1,
        )
        .known_fail(apart),
    );
    out.push(
        same(
            "rods-rosettes",
            "α = 0.5: rods and rosettes, d_f fitted over m ∈ [30, 3000]".into(),
            r,
            s,
            0.1,
        )
        .known_fail(apart),
    );
    Ok(out)
}

/// The appendix: the linear-size distribution of the α = 0.5 rods,
/// rescaled by D* = M(3)/M(2), collapses; and D* ∝ s^{1/d_f}.
fn appendix(ctx: &Ctx, res: &Path) -> Result<Vec<Verdict>> {
    let rods = particle_scan(ctx)?.join("alpha-0.500");
    plot(&rods, &[])?;
    keep_figures(&rods, res, &["linear_size"])?;
    let rows = read_columns(
        &rods.join("linear_size.csv"),
        &["s", "d_star", "y", "psi"],
        &[],
    )?;
    let file = rods.join("exponents.json");
    let df = num(&json(&file)?, "linear_size_df", &file)?;
    // D* against s: slope of ln D* on ln s over the outputs
    let mut outputs: Vec<(f64, f64)> = Vec::new();
    let mut curves: Vec<Vec<smolsed_analysis::ScalingPoint>> = Vec::new();
    for r in &rows {
        if outputs.last().is_none_or(|o| o.0 != r[0]) {
            outputs.push((r[0], r[1]));
            curves.push(Vec::new());
        }
        curves
            .last_mut()
            .unwrap()
            .push(smolsed_analysis::ScalingPoint {
                x: r[2],
                phi: r[3],
                x_lo: r[2],
                dx: 0.0,
            });
    }
    let points: Vec<(f64, f64)> = outputs.iter().map(|o| (o.0.ln(), o.1.ln())).collect();
    let fit =
        smolsed_analysis::fit_line(&points).ok_or_else(|| usage("D* at fewer than two outputs"))?;
    let (spread, n) =
        smolsed_analysis::collapse_spread(&curves, smolsed_analysis::Window { lo: 0.3, hi: 2.0 })
            .map_err(|e| usage(e.to_string()))?;
    let tol = if ctx.quick { 0.5 } else { 0.3 };
    Ok(vec![
        // reported, not judged: D = m^{1/d_f} with the measured d_f, so the
        // slope 1/d_f follows from the mass distribution's scaling by
        // construction (the collapse below is the appendix's test)
        verdict(
            "appendix",
            "α = 0.5 rods: D* = M(3)/M(2) grows as s^{1/d_f} (D = m^{1/d_f} by construction: \
             reported, not judged)",
            format!("1/d_f = {:.3}", 1.0 / df),
            format!("{:.3} ± {:.3}", fit.slope, fit.slope_err),
            pct(rel(fit.slope, 1.0 / df)),
            "—".to_string(),
            None,
        ),
        verdict(
            "appendix",
            format!(
                "α = 0.5 rods: ψ(D/D*) of s = {} collapse (rms spread of ln ψ, y ∈ [0.3, 2], {n} points)",
                outputs
                    .iter()
                    .map(|o| format!("{:.0}", o.0))
                    .collect::<Vec<_>>()
                    .join(", ")
            ),
            "one curve (spread 0)",
            format!("{spread:.3}"),
            format!("{spread:.3}"),
            format!("≤ {tol}"),
            Some(spread <= tol),
        ),
    ])
}

/// `tau_s.csv` of a run: `(s, τ, τ_err)` at every output.
fn tau_of_s(dir: &Path) -> Result<Vec<(f64, f64, f64)>> {
    Ok(
        read_columns(&dir.join("tau_s.csv"), &["s", "tau", "tau_err"], &[])?
            .into_iter()
            .map(|r| (r[0], r[1], r[2]))
            .collect(),
    )
}

/// The s-values of a scan's points.
fn scan_s_values(scan: &Path) -> Result<Vec<f64>> {
    let scan = crate::scan::read_scan(scan)?;
    Ok(scan
        .options
        .s_values
        .unwrap_or_else(|| crate::problem::DEFAULT_PARTICLE_S_VALUES.to_vec()))
}

/// Renders the figures of runs compared on equal terms into the case's
/// results, each named `NAME_SUFFIX`.
fn equal_terms_into(runs: &[(String, PathBuf)], res: &Path, suffix: &str) -> Result<()> {
    for mut f in equal_terms_figures(runs, "")? {
        f.name = format!("{}{suffix}", f.name);
        render_figure(f, &res.join("figures"))?;
    }
    Ok(())
}

/// τ on equal terms: the particles at α = 0.55 and the mean-field ODE
/// (self-consistent d_f) at the same s-values, each fitted over the same
/// mass window m ∈ [6, 60] at every output, τ(s) of both; the paper's
/// 1.6 ± 0.1 at s = 400 placed on it; the paper's own recipe (one fit to
/// the overlaid φ of every output, x ≤ 10⁻²) beside ours.
fn tau_s(ctx: &Ctx, res: &Path) -> Result<Vec<Verdict>> {
    let scan = particle_scan(ctx)?;
    let particles = scan.join("alpha-0.550");
    let s_values = scan_s_values(&scan)?;
    let ode_dir = ctx.fresh("tau-s/ode-0.55")?;
    ode(&ode_dir, |a| a.s_values = Some(s_values.clone()))?;
    analyse(&ode_dir, None)?;
    // the mean field with the d_f the particles measure (the default,
    // large-mass window; the scan's own fit uses m ∈ [30, 3000]), not the
    // theory's
    let df_particles = crate::pipeline::analyze(
        &crate::run_dir::RunData::load(&particles)?,
        &Windows::default(),
    )?
    .exponents
    .df
    .ok_or_else(|| usage(format!("{}: no d_f", particles.display())))?;
    let ode_measured = ctx.fresh("tau-s/ode-0.55-measured-df")?;
    ode(&ode_measured, |a| {
        a.s_values = Some(s_values.clone());
        a.df = Some(df_particles);
    })?;
    analyse(&ode_measured, None)?;
    let (p, o, om) = (
        tau_of_s(&particles)?,
        tau_of_s(&ode_dir)?,
        tau_of_s(&ode_measured)?,
    );
    let mut out = Vec::new();
    for ((a, b), c) in p.iter().zip(&o).zip(&om) {
        for (what, r, why) in [
            (
                "the mean-field ODE (self-consistent d_f = 2.222)",
                b,
                "from s = 150 on the mean field's τ falls faster with s than the particles' \
                 (full size: +0.077 ± 0.023 at s = 150, +0.123 ± 0.025 at s = 400; they agree \
                 within 1.1 σ at s = 20 and 50)",
            ),
            (
                "the mean-field ODE with the particles' measured d_f",
                c,
                "with the particles' own d_f (2.150 at full size) the mean field comes closer \
                 but still falls faster: +0.036 ± 0.023 (1.6 σ) at s = 150, +0.077 ± 0.025 \
                 (3.0 σ) at s = 400",
            ),
        ] {
            let judged_gap = if what.contains("measured") {
                200.0
            } else {
                100.0
            };
            out.push(
                same(
                    "tau-s",
                    format!(
                        "α = 0.55, s = {:.0}: τ over m ∈ [6, 60], particles {:.3} against {what} {:.3}",
                        a.0, a.1, r.1
                    ),
                    (a.1, a.2),
                    (r.1, r.2),
                    0.1,
                )
                .known_fail_if(a.0 > judged_gap, why)
                .known_fail_if(
                    ctx.quick && what.contains("measured"),
                    "at quick size (30 000 rods × 2) the particles' d_f is the crossover's, 2.45 \
                     over m ≤ 200, not the asymptote's: the mean field with it is not the \
                     comparison of full size",
                )
                .known_fail_if(
                    ctx.quick && a.0 > 75.0,
                    "at quick size (30 000 rods × 2 to s = 100) the particles' τ at s = 100 lies \
                     0.12 above the mean field's (3.0 σ), as at full size from s = 150 on",
                ),
            );
        }
    }
    let last = |v: &[(f64, f64, f64)]| v.last().copied().unwrap_or((f64::NAN, f64::NAN, f64::NAN));
    let (pl, ol) = (last(&p), last(&o));
    for (engine, l) in [("particles", pl), ("mean-field ODE", ol)] {
        out.push(
            against_paper(
                "tau-s",
                format!("{engine} α = 0.55: τ over m ∈ [6, 60] at s = {:.0}", l.0),
                (1.6, 0.1),
                (l.1, l.2),
            )
            .known_fail_if(
                ctx.quick,
                "at quick size the runs end at s = 100, where m ∈ [6, 60] is x ∈ [0.06, 0.6]: \
                 not the small-x range of the paper's s = 400",
            )
            .known_fail_if(
                engine != "particles",
                "the mean field's τ at s = 400 is 1.470 ± 0.007 (full size): its τ(s) falls \
                 faster than the particles' (rows above)",
            ),
        );
    }
    for (engine, dir) in [("particles", &particles), ("mean-field ODE", &ode_dir)] {
        let file = dir.join("exponents.json");
        let e = json(&file)?;
        out.push(verdict(
            "tau-s",
            format!(
                "{engine} α = 0.55: the paper's recipe, one fit to φ of every output for x ≤ 10⁻² \
                 ({} bins, all from the smallest masses)",
                e["tau_paper_recipe_bins"].as_u64().unwrap_or(0)
            ),
            "paper 1.6 ± 0.1".to_string(),
            format!(
                "{:.3} ± {:.3}",
                e["tau_paper_recipe"].as_f64().unwrap_or(f64::NAN),
                e["tau_paper_recipe_err"].as_f64().unwrap_or(f64::NAN)
            ),
            "—".to_string(),
            "—".to_string(),
            None,
        ));
        let (tau, err) = measured(dir, "tau")?;
        out.push(verdict(
            "tau-s",
            format!(
                "{engine} α = 0.55: τ with its default window and the window family at s = {:.0}",
                num(&e, "s", &file)?
            ),
            "paper 1.6 ± 0.1".to_string(),
            format!(
                "{tau:.3} ± {err:.3} (residuals) ± {:.3} (window family)",
                num(&e, "tau_sys", &file)?
            ),
            format!("{:+.3}", tau - 1.6),
            "—".to_string(),
            None,
        ));
    }
    equal_terms_into(
        &[
            ("particles α = 0.55".into(), particles.clone()),
            ("mean-field ODE α = 0.55".into(), ode_dir.clone()),
            (
                format!("mean-field ODE α = 0.55, d_f = {df_particles:.3} (particles')"),
                ode_measured.clone(),
            ),
        ],
        res,
        "",
    )?;
    Ok(out)
}

/// The sizes of the finite-size study and the runs of each: at least 10⁶
/// rods per size and four runs, for the run bootstrap that places the d_f
/// window (`smolsed_analysis::BOOTSTRAP_MIN_RUNS`).
fn finite_sizes(quick: bool) -> Vec<(u64, i64)> {
    if quick {
        vec![(31_250, 2), (125_000, 2)]
    } else {
        vec![(62_500, 16), (250_000, 4), (1_000_000, 4), (4_000_000, 4)]
    }
}

/// Rods per unit of the last s: every size runs to s = N / 625 (the
/// paper's 250 000 rods to s = 400), so that each ends with as many
/// clusters (about 940 a run), at outputs s_last × (1/20, 1/8, 3/8, 1)
/// (the paper's 20, 50, 150, 400).
const RODS_PER_S: f64 = 625.0;

/// d_f(α) at several sizes, α = 0.55, 0.6, 0.65: one scan per size with
/// the size as its axis, each to s = N / 625; d_f over the default
/// (asymptotic) window against max[2, 1/(1−α)], the local d_f of every
/// size on one figure per α, the largest cluster's share against s.
fn finite_size(ctx: &Ctx, res: &Path) -> Result<Vec<Verdict>> {
    let all = [0.55, 0.6, 0.65];
    let mut out = Vec::new();
    let mut points: Vec<(f64, u64, PathBuf)> = Vec::new();
    for (n, runs) in finite_sizes(ctx.quick) {
        let s_last = n as f64 / RODS_PER_S;
        let s_values: Vec<f64> = [0.05, 0.125, 0.375, 1.0]
            .iter()
            .map(|f| f * s_last)
            .filter(|&s| s >= 2.0)
            .collect();
        let scan = Scan::new(
            Engine::Particles,
            all.to_vec(),
            None,
            None,
            Some(vec![n]),
            RunOptions {
                runs: Some(runs),
                s_values: Some(s_values),
                ..Default::default()
            },
            Windows::default(),
            None,
        )?;
        let dir = ctx.work_dir(&format!("finite-size/n{n}"));
        std::fs::create_dir_all(&ctx.work)
            .io(|| format!("cannot create {}", ctx.work.display()))?;
        scan_into(&scan, &dir)?;
        for a in all {
            points.push((a, n, dir.join(format!("alpha-{a:.3}-n{n}"))));
        }
    }
    for a in all {
        let theory = (1.0 / (1.0 - a)).max(2.0);
        let mine: Vec<&(f64, u64, PathBuf)> = points.iter().filter(|p| p.0 == a).collect();
        for (_, n, dir) in &mine {
            let file = dir.join("exponents.json");
            let e = json(&file)?;
            let (df, err) = measured(dir, "df")?;
            let sys = num(&e, "df_sys", &file)?;
            let w = &e["df_window"];
            let total = err.hypot(sys);
            out.push(verdict(
                "finite-size",
                format!(
                    "particles α = {a}, {n} rods × {}: d_f over m ∈ [{:.0}, {:.0}] (large-mass end)",
                    e["df_runs"].as_u64().unwrap_or(0),
                    w[0].as_f64().unwrap_or(f64::NAN),
                    w[1].as_f64().unwrap_or(f64::NAN)
                ),
                format!("theory max[2, 1/(1−α)] = {theory:.3}"),
                format!("{df:.3} ± {err:.3} (bootstrap) ± {sys:.3} (window)"),
                format!("{:+.3} ({:.1} σ)", df - theory, (df - theory).abs() / total),
                "±0.1".to_string(),
                Some((df - theory).abs() <= 0.1),
            )
            .known_fail_if(
                ctx.quick && *n < 100_000,
                "at 31 250 rods to s = 50 the bins with 1000 clusters end below m = 200: the \
                 window is still in the crossover from the compact small clusters (2.57 ± 0.16 \
                 from the window shift, measured at α = 0.55)",
            )
            .known_fail_if(
                a > 0.575,
                "above α = 0.55 the particles' d_f at the large-mass end falls further below \
                 max[2, 1/(1 − α)] as the clusters grow (α = 0.6: 2.48, 2.29, 2.19, 2.16 at \
                 62 500 … 4·10⁶ rods; α = 0.65: 2.46, 2.35, 2.27, 2.15); only the smallest \
                 size, still in the crossover (window shift 0.14), comes near 2.5",
            )
            .known_fail_if(
                !ctx.quick && a < 0.575 && *n >= 1_000_000,
                "at α = 0.55 the local d_f keeps falling past 1/(1 − α) = 2.22 as the clusters \
                 grow: 2.15 (250 000 rods, m ≤ 4000), 2.08 (10⁶, m ≤ 5600), 2.07 (4·10⁶, \
                 m ≤ 23 000), with a minimum of 2.02 at m ≈ 1500",
            ));
            out.push(verdict(
                "finite-size",
                format!("particles α = {a}, {n} rods: the largest cluster's share of a run's mass at the last s"),
                "runaway: → 1".to_string(),
                format!("{:.4}", num(&e, "largest_fraction", &file)?),
                "—".to_string(),
                "—".to_string(),
                None,
            ));
        }
        let runs: Vec<(String, PathBuf)> = mine
            .iter()
            .map(|(_, n, d)| (format!("{n} rods"), d.clone()))
            .collect();
        equal_terms_into(&runs, res, &format!("_alpha_{a:.2}"))?;
    }
    Ok(out)
}

/// The bell for α < ½: the ODE (self-consistent d_f, to s = 10⁵) and the
/// particles at α = 0.30, 0.35, 0.40, the shape each finds against the
/// mean field's predicted maximum x_m = (w τ / p_ν)^{1/μ} and the
/// smallest x each run resolves past the initial masses (mass 3, x = 3/s,
/// where the shape test starts). A bell whose x_m lies below that x
/// cannot be seen, and the shape is reported, not judged.
fn bell(ctx: &Ctx, res: &Path) -> Result<Vec<Verdict>> {
    let alphas = vec![0.3, 0.35, 0.4];
    let (ode_s, particle_opts) = if ctx.quick {
        (
            vec![100.0, 1000.0, 10000.0],
            RunOptions {
                monomers: Some(30_000),
                runs: Some(2),
                s_values: Some(vec![20.0, 50.0, 100.0]),
                ..Default::default()
            },
        )
    } else {
        (
            vec![100.0, 300.0, 1000.0, 3000.0, 10000.0, 30000.0, 100000.0],
            RunOptions {
                runs: Some(4),
                ..Default::default()
            },
        )
    };
    std::fs::create_dir_all(&ctx.work).io(|| format!("cannot create {}", ctx.work.display()))?;
    let ode_dir = ctx.work_dir("bell/ode");
    let scan = Scan::new(
        Engine::Ode,
        alphas.clone(),
        None,
        None,
        None,
        RunOptions {
            s_values: Some(ode_s),
            ..Default::default()
        },
        Windows::default(),
        None,
    )?;
    scan_into(&scan, &ode_dir)?;
    let part_dir = ctx.work_dir("bell/particles");
    let scan = Scan::new(
        Engine::Particles,
        alphas.clone(),
        None,
        None,
        None,
        particle_opts,
        Windows::default(),
        None,
    )?;
    scan_into(&scan, &part_dir)?;
    // 16× the paper's rods at the two smallest α, to s = 6400: 3/s = 4.7·10⁻⁴
    // lies below the mean field's maxima there (3·10⁻³, 10⁻³)
    let big_dir = ctx.work_dir("bell/particles-4000000");
    if !ctx.quick {
        let scan = Scan::new(
            Engine::Particles,
            vec![0.3, 0.35],
            None,
            None,
            None,
            RunOptions {
                monomers: Some(4_000_000),
                runs: Some(1),
                s_values: Some(vec![320.0, 800.0, 2400.0, 6400.0]),
                ..Default::default()
            },
            Windows::default(),
            None,
        )?;
        scan_into(&scan, &big_dir)?;
    }
    let mut out = Vec::new();
    let mut phi_runs = Vec::new();
    for a in alphas {
        let name = format!("alpha-{a:.3}");
        let o = ode_dir.join(&name);
        let file = o.join("exponents.json");
        let e = json(&file)?;
        let x_m = e["x_m_predicted"].as_f64().unwrap_or(f64::NAN);
        // where the mean field's φ actually peaks (its own bell)
        let ode_peak = e["x_max"].as_f64();
        let mut runs = vec![
            ("mean-field ODE".to_string(), o.clone()),
            (
                "particles, 250 000 rods × 4".to_string(),
                part_dir.join(&name),
            ),
        ];
        if ctx.quick {
            runs[1].0 = "particles, 30 000 rods × 2".into();
        } else if big_dir.join(&name).is_dir() {
            runs.push(("particles, 4 000 000 rods".into(), big_dir.join(&name)));
        }
        for (engine, dir) in runs {
            let file = dir.join("exponents.json");
            let p = json(&file)?;
            let s = num(&p, "s", &file)?;
            // the small-x shape is told from mass 3 up (masses 1 and 2 are
            // the start's), so a peak must lie above x = 3/s to be seen
            let x_min = 3.0 / s;
            let shape = p["small_x_shape"].as_str().unwrap_or("unknown").to_string();
            let found = match p["x_max"].as_f64() {
                Some(x) => format!("{shape}, maximum at x = {x:.2e}"),
                None => shape.clone(),
            };
            let is_ode = engine.starts_with("mean-field");
            // the ODE is judged where its own formula's x_m is resolved; a
            // particle run where the mean field's measured peak is
            let target = if is_ode { Some(x_m) } else { ode_peak };
            let resolvable = target.is_some_and(|x| x > x_min);
            let reference = match (is_ode, ode_peak) {
                (true, _) => format!("paper: bell; formula x_m = (wτ/p_ν)^(1/μ) = {x_m:.2e}"),
                (false, Some(pk)) => format!("paper: bell; the mean field peaks at x = {pk:.2e}"),
                (false, None) => "paper: bell; the mean field shows no peak".to_string(),
            };
            let missing = !is_ode && resolvable && shape != "bell";
            out.push(verdict(
                "bell",
                format!(
                    "{engine}, α = {a} at s = {s:.0}: small-x shape (smallest x resolved 3/s = {x_min:.2e})"
                ),
                reference,
                found,
                match target {
                    Some(x) if resolvable => format!("peak expected at {x:.2e}, resolved"),
                    Some(x) => format!(
                        "the expected peak lies {:.1} decades below 3/s",
                        (x_min / x).log10()
                    ),
                    None => "no peak expected".to_string(),
                },
                if resolvable { "bell" } else { "— (not resolvable)" }.to_string(),
                resolvable.then_some(shape == "bell"),
            )
            .known_fail_if(
                missing,
                "at 4·10⁶ rods to s = 6400 the particles' φ falls monotonically from x = 3/s \
                 through the mean field's maximum (φ ∝ x^−1.6 at α = 0.3, x^−1.7 at 0.35): \
                 no bell where the mean field has one, and none at the paper's sizes",
            ));
            phi_runs.push(dir);
        }
    }
    plot(&phi_runs[0], &phi_runs[1..])?;
    keep_figure_as(&phi_runs[0], "engines_phi", res, "bell_phi")?;
    Ok(out)
}

fn write_case(res: &Path, name: &str, verdicts: &[Verdict]) -> Result<()> {
    write_atomic(res, "verdict.json", |w| {
        serde_json::to_writer_pretty(&mut *w, verdicts)?;
        writeln!(w)?;
        Ok(())
    })?;
    write_atomic(res, "verdict.md", |w| {
        writeln!(w, "# {name}\n")?;
        write_table(w, verdicts)?;
        Ok(())
    })
}

fn write_table(w: &mut dyn std::io::Write, verdicts: &[Verdict]) -> std::io::Result<()> {
    writeln!(
        w,
        "| case | claim | reference | ours | error | tolerance | verdict |"
    )?;
    writeln!(w, "|---|---|---|---|---|---|---|")?;
    for v in verdicts {
        let mark = match (v.pass, &v.known_fail) {
            (Some(true), None) => "pass".to_string(),
            (Some(true), Some(_)) => "pass (marked known-fail)".to_string(),
            (Some(false), None) => "**fail**".to_string(),
            (Some(false), Some(why)) => format!("known-fail: {why}"),
            (None, _) => "reported".to_string(),
        };
        writeln!(
            w,
            "| {} | {} | {} | {} | {} | {} | {mark} |",
            v.case, v.claim, v.reference, v.ours, v.error, v.tolerance
        )?;
    }
    Ok(())
}

/// Where a validation writes: results and the reusable run directories.
#[derive(Debug, Clone)]
pub struct ValidateOptions {
    /// Reduced sizes (what CI runs).
    pub quick: bool,
    /// Results root (`NAME/verdict.{md,json}`, `NAME/figures/`).
    pub results: PathBuf,
    /// Where the run directories go.
    pub work: PathBuf,
}

/// Runs one case (or `all`, every case in order), writes their verdicts and,
/// for `all`, `verdicts.{md,json}` into the results root. `report(case,
/// verdicts, seconds)` is called after each case.
pub fn validate(
    name: &str,
    opts: &ValidateOptions,
    report: &dyn Fn(&str, &[Verdict], f64),
) -> Result<Vec<Verdict>> {
    let names: Vec<&str> = if name == "all" {
        CASES.to_vec()
    } else if let Some(n) = CASES.iter().find(|c| **c == name) {
        vec![*n]
    } else {
        return Err(usage(format!(
            "unknown validation case '{name}' (expected all or one of {})",
            CASES.join(", ")
        )));
    };
    let ctx = Ctx {
        quick: opts.quick,
        results: opts.results.clone(),
        work: opts.work.clone(),
    };
    let mut all = Vec::new();
    for case in names {
        let started = std::time::Instant::now();
        let res = ctx.results.join(case);
        std::fs::create_dir_all(res.join("figures"))
            .io(|| format!("cannot create {}", res.display()))?;
        let verdicts = match case {
            "exact" => exact(&ctx, &res),
            "convergence" => convergence(&ctx, &res),
            "ode-vs-mc" => ode_vs_mc(&ctx, &res),
            "df-alpha" => df_alpha(&ctx, &res),
            "tau-alpha" => tau_alpha(&ctx, &res),
            "phi-shape" => phi_shape(&ctx, &res),
            "aspect" => aspect(&ctx, &res),
            "rods-rosettes" => rods_rosettes(&ctx, &res),
            "appendix" => appendix(&ctx, &res),
            "tau-s" => tau_s(&ctx, &res),
            "finite-size" => finite_size(&ctx, &res),
            _ => bell(&ctx, &res),
        }
        .map_err(|e| e.context(format!("validation case {case}")))?;
        write_case(&res, case, &verdicts)?;
        report(case, &verdicts, started.elapsed().as_secs_f64());
        all.extend(verdicts);
    }
    if name == "all" {
        write_atomic(&ctx.results, "verdicts.md", |w| {
            writeln!(
                w,
                "# Verdicts{}\n\nRegenerate with `cargo run --release -- validate all{}`.\n",
                if ctx.quick { " (quick sizes)" } else { "" },
                if ctx.quick { " --quick" } else { "" }
            )?;
            if ctx.quick {
                writeln!(
                    w,
                    "At quick sizes (30 000 rods to s = 100) the particle cases are far from the paper's \
                     250 000 rods to s = 400; a claim that does not hold at these sizes is judged all \
                     the same and marked known-fail with the measured reason. `smolsed validate` \
                     exits 1 if any other judged claim fails (`--strict`: any judged claim).\n"
                )?;
            }
            write_table(w, &all)
        })?;
        write_json_ordered(&ctx.results, "verdicts.json", &all)?;
    }
    Ok(all)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn same_needs_the_difference_within_tolerance_and_error() {
        // 0.128 ± 0.013 (the rods against rosettes at full size): 10 σ
        assert!(!same_within(0.128, 0.013, 0.1));
        // within 0.1 but 6.8 σ: not the same
        assert!(!same_within(0.068, 0.01, 0.1));
        // within 3 σ but beyond the tolerance
        assert!(!same_within(0.15, 0.06, 0.1));
        assert!(same_within(0.05, 0.02, 0.1));
        assert!(same_within(-0.05, 0.02, 0.1));
        assert!(!same_within(f64::NAN, 0.02, 0.1));
        let v = same("c", "claim".into(), (2.1, 0.01), (2.0, 0.01), 0.2);
        assert_eq!(v.pass, Some(false), "{v:?}");
        let v = same("c", "claim".into(), (2.01, 0.01), (2.0, 0.01), 0.2);
        assert_eq!(v.pass, Some(true), "{v:?}");
    }

    #[test]
    fn a_missing_number_is_an_error_naming_file_and_key() {
        let v: serde_json::Value = serde_json::json!({"df": 2.1, "tau": null, "shape": "bell"});
        let file = Path::new("run/exponents.json");
        assert_eq!(num(&v, "df", file).unwrap(), 2.1);
        for key in ["tau", "shape", "absent"] {
            let e = num(&v, key, file).unwrap_err().to_string();
            assert!(e.contains("run/exponents.json") && e.contains(key), "{e}");
        }
    }

    #[test]
    fn only_unexpected_failures_fail_unless_strict() {
        let v = |pass, known: bool| {
            let v = verdict("c", "claim", "r", "o", "e", "t", pass);
            if known { v.known_fail("measured") } else { v }
        };
        let all = [
            v(Some(true), false),
            v(None, false),
            v(Some(false), true),
            v(Some(true), true),
        ];
        assert!(failures(&all, false).is_empty());
        assert_eq!(failures(&all, true).len(), 1);
        let mut more = all.to_vec();
        more.push(v(Some(false), false));
        assert_eq!(failures(&more, false).len(), 1);
        assert_eq!(failures(&more, true).len(), 2);
        let mut table = Vec::new();
        write_table(&mut table, &more).unwrap();
        let table = String::from_utf8(table).unwrap();
        assert!(table.contains("known-fail: measured") && table.contains("**fail**"));
    }
}
