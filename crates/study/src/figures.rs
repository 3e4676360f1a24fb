//! The paper's figures as data ([`Figure`]) from a run or scan directory,
//! and their files (PNG, SVG and the CSV of what is drawn) in
//! `DIR/figures/`.

use crate::error::{IoContext, Result, usage};
use crate::pipeline::Exponents;
use crate::run_dir::{RunMeta, write_atomic};
use smolsed_plot::{Figure, Mark, Series};
use std::path::{Path, PathBuf};

/// φ below this is not drawn: the stochastic engines cannot resolve it
/// and the ODE's far tail would squash every other decade.
const PHI_FLOOR: f64 = 1e-7;

/// Rows of the named columns of a CSV file (the names are looked up in its
/// header, so the file's column order does not matter).
pub(crate) fn read_columns(
    path: &Path,
    names: &[&str],
    _optional: &[&str],
) -> Result<Vec<Vec<f64>>> {
    let csv = crate::run_dir::Csv::read(path)?;
    let cols = names
        .iter()
        .map(|n| csv.f64(n))
        .collect::<Result<Vec<_>>>()?;
    Ok((0..csv.rows())
        .map(|r| cols.iter().map(|c| c[r]).collect())
        .collect())
}

fn read_json(path: &Path) -> Result<serde_json::Value> {
    crate::run_dir::read_json(path)
}

/// Rows of `(t or s, …)` grouped by their first column, in file order.
fn by_output(rows: Vec<Vec<f64>>) -> Vec<(f64, Vec<Vec<f64>>)> {
    let mut out: Vec<(f64, Vec<Vec<f64>>)> = Vec::new();
    for r in rows {
        match out.last_mut() {
            Some((k, v)) if *k == r[0] => v.push(r),
            _ => out.push((r[0], vec![r])),
        }
    }
    out
}

/// `2nd`, `3rd`, `11th`, `21st`: the English ordinal of n.
fn ordinal(n: usize) -> String {
    let suffix = match (n % 10, n % 100) {
        (_, 11..=13) => "th",
        (1, _) => "st",
        (2, _) => "nd",
        (3, _) => "rd",
        _ => "th",
    };
    format!("{n}{suffix}")
}

/// d_f = max[2, 1/(1 − α)], the self-consistent theory (paper eq. 11).
fn theory_df(alpha: f64) -> f64 {
    (1.0 / (1.0 - alpha)).max(2.0)
}

/// Runs `smolsed analyze` with its default windows on a directory that has
/// no analysis of its run (a fit that cannot be made is not an error; data
/// that cannot be the run's are).
fn analyse_first(dir: &Path) -> Result<()> {
    crate::analyze_dir(dir, &crate::Windows::default())
        .map(|_| ())
        .map_err(|e| {
            usage(format!(
                "{} has no analysis of its run and cannot be analysed: {e}",
                dir.display()
            ))
        })
}

/// The figures of one run directory (analysed first if it has no
/// analysis): φ collapse and its cumulative tail (fig. 2), R_g against m
/// and the local d_f (fig. 3, particles), the aspect ratio (fig. 6, with
/// every `with` run), the linear-size collapse (fig. 7), and with `with`
/// runs φ and s(t) side by side.
/// Whether `dir` has an analysis of the run it holds: `exponents.json`
/// names the same engine, the same number of outputs and the same last
/// (t, s) as `run.json` and `moments.csv` (an analysis of an earlier run in
/// the same directory is redone, never drawn).
fn analysis_is_current(dir: &Path) -> bool {
    let (Ok(e), Ok(meta), Ok(m)) = (
        crate::run_dir::read_json::<Exponents>(&dir.join("exponents.json")),
        crate::run_dir::read_json::<RunMeta>(&dir.join("run.json")),
        crate::run_dir::Moments::read(&dir.join("moments.csv")),
    ) else {
        return false;
    };
    e.engine == meta.engine_name()
        && e.output_times == m.len()
        && m.t.last() == Some(&e.t)
        && m.s.last() == Some(&e.s)
}

pub fn run_figures(dir: &Path, with: &[PathBuf]) -> Result<Vec<Figure>> {
    if !analysis_is_current(dir) {
        analyse_first(dir)?;
    }
    let meta: RunMeta = crate::run_dir::read_json(&dir.join("run.json"))?;
    let e: Exponents = crate::run_dir::read_json(&dir.join("exponents.json"))?;
    let mut figs = phi_figures(dir, &meta, &e)?;
    figs.extend(cluster_figures(dir, &meta, &e)?);
    figs.extend(aspect_figure(dir, with)?);
    figs.extend(linear_size_figure(dir)?);
    if !with.is_empty() {
        figs.extend(engine_figures(dir, with)?);
    }
    let runs: Vec<(String, PathBuf)> = std::iter::once(dir.to_path_buf())
        .chain(with.iter().cloned())
        .map(|d| {
            let m: RunMeta = crate::run_dir::read_json(&d.join("run.json"))?;
            Ok((m.label(), d))
        })
        .collect::<Result<_>>()?;
    figs.extend(equal_terms_figures(&runs, "")?);
    Ok(figs)
}

/// One series per run of `file`'s columns `(x, y, error)` (runs without
/// the file are left out; rows with a NaN y too).
fn per_run_series(runs: &[(String, PathBuf)], file: &str, cols: [&str; 3]) -> Result<Vec<Series>> {
    let mut out = Vec::new();
    for (label, d) in runs {
        let path = d.join(file);
        if !path.is_file() {
            continue;
        }
        let rows = read_columns(&path, &cols, &[])?;
        out.push(Series::new(
            label.clone(),
            Mark::ErrorBars,
            rows.iter()
                .filter(|r| r[1].is_finite())
                .map(|r| [r[0], r[1], r[2]])
                .collect(),
        ));
    }
    Ok(out)
}

/// τ(s) over the same mass window (`tau_s.csv`), and for particle runs the
/// largest cluster's mass fraction against s and the local d_f, of every
/// run in `runs` on one figure each: the runs compared on equal terms
/// (engines at the same s and window; sizes of a finite-size scan).
/// `prefix` starts the figures' names.
pub(crate) fn equal_terms_figures(runs: &[(String, PathBuf)], prefix: &str) -> Result<Vec<Figure>> {
    for (_, d) in runs {
        if !analysis_is_current(d) {
            analyse_first(d)?;
        }
    }
    let mut figs = Vec::new();
    let mut tau = per_run_series(runs, "tau_s.csv", ["s", "tau", "tau_err"])?;
    if !tau.is_empty() {
        tau.push(Series::new(
            "paper (simulation, s = 20 … 400): 1.6 ± 0.1",
            Mark::ErrorBars,
            vec![[400.0, 1.6, 0.1]],
        ));
        figs.push(Figure {
            name: format!("{prefix}tau_s"),
            title: format!(
                "τ against s, fitted over m ∈ [{}, {}] at every output",
                crate::pipeline::TAU_MASS_LO,
                10.0 * crate::pipeline::TAU_MASS_LO
            ),
            x_label: "s = M₂ / M₁".into(),
            y_label: "τ".into(),
            log_x: true,
            log_y: false,
            series: tau,
        });
    }
    let largest = per_run_series(
        runs,
        "largest.csv",
        ["s", "largest_fraction", "largest_fraction_se"],
    )?;
    if !largest.is_empty() {
        figs.push(Figure {
            name: format!("{prefix}largest"),
            title: "Largest cluster's share of a run's mass against s".into(),
            x_label: "s = M₂ / M₁".into(),
            y_label: "largest cluster mass / run mass".into(),
            log_x: true,
            log_y: true,
            series: largest,
        });
    }
    if runs.len() > 1 {
        let local = per_run_series(runs, "fractal.csv", ["m", "df", "df_err"])?;
        if local.len() > 1 {
            figs.push(Figure {
                name: format!("{prefix}local_df"),
                title: "Local fractal dimension against mass, every run".into(),
                x_label: "mass m (total rod length)".into(),
                y_label: "fractal dimension".into(),
                log_x: true,
                log_y: false,
                series: local,
            });
        }
    }
    Ok(figs)
}

/// φ(x) of every output with the fitted x^−τ, and ∫ₓ^∞ φ (fig. 2).
fn phi_figures(dir: &Path, meta: &RunMeta, e: &Exponents) -> Result<Vec<Figure>> {
    let mut figs = Vec::new();
    // 1. φ(x) collapse with the fitted small-x power law (fig. 2 left)
    let outputs = by_output(read_columns(
        &dir.join("scaling.csv"),
        &["s", "x", "phi"],
        &[],
    )?);
    let mut series: Vec<Series> = outputs
        .iter()
        .map(|(s, rows)| {
            Series::new(
                format!("s = {:.0}", s),
                Mark::Line,
                rows.iter()
                    .filter(|r| r[2] >= PHI_FLOOR)
                    .map(|r| [r[1], r[2], f64::NAN])
                    .collect(),
            )
        })
        .collect();
    if let (true, w, Some((_, last))) = (e.tau.is_finite(), e.tau_window, outputs.last()) {
        let tau = e.tau;
        let (lo, hi) = (w[0], w[1]);
        let inside: Vec<&Vec<f64>> = last
            .iter()
            .filter(|r| r[1] >= lo && r[1] <= hi && r[2] > 0.0)
            .collect();
        if !inside.is_empty() {
            let ln_a = inside
                .iter()
                .map(|r| r[2].ln() + tau * r[1].ln())
                .sum::<f64>()
                / inside.len() as f64;
            let fit = |x: f64| (ln_a - tau * x.ln()).exp();
            series.push(Series::new(
                format!(
                    "power law, τ = {tau:.2} ± {:.2}{}",
                    e.tau_err,
                    if e.tau_trust.ok { "" } else { " (doubtful)" }
                ),
                Mark::Dashed,
                vec![[lo, fit(lo), f64::NAN], [hi, fit(hi), f64::NAN]],
            ));
        }
    }
    figs.push(Figure {
        name: "phi_collapse".into(),
        title: format!("Scaling function φ(x) — {}", meta.label()),
        x_label: "x = m / s".into(),
        y_label: "φ(x) = s² n(m) / M₁".into(),
        log_x: true,
        log_y: true,
        series,
    });

    // 1b. ∫_x^∞ φ on semi-log axes (fig. 2 right)
    let cumulative = by_output(read_columns(
        &dir.join("cumulative.csv"),
        &["s", "x", "integral"],
        &[],
    )?);
    figs.push(Figure {
        name: "phi_cumulative".into(),
        title: "Cumulative tail ∫ₓ^∞ φ(x′) dx′".into(),
        x_label: "x = m / s".into(),
        y_label: "∫ₓ^∞ φ dx′".into(),
        log_x: false,
        log_y: true,
        series: cumulative
            .iter()
            .map(|(s, rows)| {
                Series::new(
                    format!("s = {s:.0}"),
                    Mark::Line,
                    rows.iter()
                        .filter(|r| r[1] <= 6.0)
                        .map(|r| [r[1], r[2], f64::NAN])
                        .collect(),
                )
            })
            .collect(),
    });

    Ok(figs)
}

/// R_g against m with the theory and fitted slopes, and the local d_f
/// (fig. 3), for runs with cluster records.
fn cluster_figures(dir: &Path, meta: &RunMeta, e: &Exponents) -> Result<Vec<Figure>> {
    let mut figs = Vec::new();
    // 2. R_g against m and the local d_f (fig. 3)
    let clusters = dir.join("clusters.csv");
    if !clusters.is_file() {
        return Ok(figs);
    }
    {
        let rows = read_columns(&clusters, &["mass", "rg"], &[])?;
        // at most 20 000 points, every k-th: the cloud, not every cluster
        let stride = rows.len().div_ceil(20_000).max(1);
        let cloud: Vec<[f64; 3]> = rows
            .iter()
            .step_by(stride)
            .map(|r| [r[0], r[1], f64::NAN])
            .collect();
        let mut series = vec![Series::new(
            if stride == 1 {
                "clusters".to_string()
            } else {
                format!("clusters (every {} one)", ordinal(stride))
            },
            Mark::Points,
            cloud,
        )];
        let m_max = rows.iter().map(|r| r[0]).fold(1.0, f64::max);
        // lines through the mean ln R_g of the clusters with m in [30, 300]
        let anchor: Vec<&Vec<f64>> = rows
            .iter()
            .filter(|r| r[0] >= 30.0 && r[0] <= 300.0)
            .collect();
        if !anchor.is_empty() {
            let (lm, lr) = anchor
                .iter()
                .fold((0.0, 0.0), |(a, b), r| (a + r[0].ln(), b + r[1].ln()));
            let (lm, lr) = (lm / anchor.len() as f64, lr / anchor.len() as f64);
            let mut line = |df: f64, label: String, mark: Mark| {
                let at = |m: f64| (lr + (m.ln() - lm) / df).exp();
                series.push(Series::new(
                    label,
                    mark,
                    vec![[10.0, at(10.0), f64::NAN], [m_max, at(m_max), f64::NAN]],
                ));
            };
            if let Some(a) = meta.alpha() {
                line(
                    theory_df(a),
                    format!("theory: fractal dimension {:.2}", theory_df(a)),
                    Mark::Dashed,
                );
            }
            if let Some(df) = e.df {
                line(
                    df,
                    format!(
                        "fit: fractal dimension {df:.3} ± {:.3}",
                        e.df_err.unwrap_or(f64::NAN)
                    ),
                    Mark::Line,
                );
            }
        }
        figs.push(Figure {
            name: "rg_mass".into(),
            title: format!("Radius of gyration against mass — {}", meta.label()),
            x_label: "mass m (total rod length)".into(),
            y_label: "radius of gyration (rod lengths)".into(),
            log_x: true,
            log_y: true,
            series,
        });
    }
    figs.extend(local_df_figure(dir, meta)?);
    Ok(figs)
}

/// The local d_f against m with error bars and the theory (fig. 3 right).
fn local_df_figure(dir: &Path, meta: &RunMeta) -> Result<Vec<Figure>> {
    let mut figs = Vec::new();
    let local = dir.join("fractal.csv");
    if local.is_file() {
        let rows = read_columns(&local, &["m", "df", "df_err"], &[])?;
        let mut series = vec![Series::new(
            "local, between factor-2 mass bins",
            Mark::ErrorBars,
            rows.iter().map(|r| [r[0], r[1], r[2]]).collect(),
        )];
        if let Some(a) = meta.alpha() {
            let x0 = rows.first().map_or(1.0, |r| r[0]);
            let x1 = rows.last().map_or(10.0, |r| r[0]);
            series.push(Series::new(
                format!("max[2, 1/(1−α)] = {:.2}", theory_df(a)),
                Mark::Dashed,
                vec![[x0, theory_df(a), f64::NAN], [x1, theory_df(a), f64::NAN]],
            ));
        }
        figs.push(Figure {
            name: "local_df".into(),
            title: "Local fractal dimension against mass".into(),
            x_label: "mass m (total rod length)".into(),
            y_label: "fractal dimension".into(),
            log_x: true,
            log_y: false,
            series,
        });
    }
    Ok(figs)
}

/// D_w/D against D of this run and every `with` run (fig. 6).
fn aspect_figure(dir: &Path, with: &[PathBuf]) -> Result<Vec<Figure>> {
    let mut figs = Vec::new();
    // 4. aspect ratio against D, this run and any others (fig. 6)
    let mut aspect = Vec::new();
    for d in std::iter::once(dir).chain(with.iter().map(PathBuf::as_path)) {
        let path = d.join("aspect.csv");
        if d.join("projections.csv").is_file() && !analysis_is_current(d) {
            analyse_first(d)?;
        }
        if !path.is_file() {
            continue;
        }
        let m: RunMeta = crate::run_dir::read_json(&d.join("run.json"))?;
        let rows = read_columns(&path, &["d", "aspect", "aspect_se", "clusters"], &[])?;
        aspect.push(Series::new(
            m.label(),
            Mark::ErrorBars,
            rows.iter()
                .filter(|r| r[3] >= 10.0 && r[0] >= 1.0)
                .map(|r| [r[0], r[1], r[2]])
                .collect(),
        ));
    }
    if !aspect.is_empty() {
        let d_max = aspect
            .iter()
            .flat_map(|s| s.points.iter().map(|p| p[0]))
            .fold(1.0, f64::max);
        aspect.push(Series::new(
            "paper: 0.65 at large D",
            Mark::Dashed,
            vec![[5.0, 0.65, f64::NAN], [d_max, 0.65, f64::NAN]],
        ));
        figs.push(Figure {
            name: "aspect_ratio".into(),
            title: "Projected aspect ratio against maximum dimension".into(),
            x_label: "maximum projected dimension D (rod lengths)".into(),
            y_label: "aspect ratio (width / maximum dimension)".into(),
            log_x: true,
            log_y: false,
            series: aspect,
        });
    }

    Ok(figs)
}

/// The collapsed linear-size distribution (fig. 7 left).
fn linear_size_figure(dir: &Path) -> Result<Vec<Figure>> {
    let mut figs = Vec::new();
    // 5. the collapsed linear-size distribution (fig. 7 left)
    let linear = dir.join("linear_size.csv");
    if linear.is_file() {
        let rows = by_output(read_columns(&linear, &["s", "y", "psi"], &[])?);
        // ψ below 10⁻⁶ of its peak is round-off and shot noise, not a curve
        let floor = |r: &[Vec<f64>]| 1e-6 * r.iter().map(|r| r[2]).fold(0.0, f64::max);
        figs.push(Figure {
            name: "linear_size".into(),
            title: "Linear-size distribution, collapsed".into(),
            x_label: "y = D / D*".into(),
            y_label: "ψ(y)".into(),
            log_x: true,
            log_y: true,
            series: rows
                .iter()
                .map(|(s, r)| {
                    let f = floor(r);
                    Series::new(
                        format!("s = {s:.0}"),
                        Mark::Line,
                        r.iter()
                            .filter(|r| r[2] >= f)
                            .map(|r| [r[1], r[2], f64::NAN])
                            .collect(),
                    )
                })
                .collect(),
        });
    }

    Ok(figs)
}

/// φ at the last output and s(t) of this run and every `with` run.
fn engine_figures(dir: &Path, with: &[PathBuf]) -> Result<Vec<Figure>> {
    let mut figs = Vec::new();
    // 6. engines side by side: φ(x) at the last output and s(t)
    if !with.is_empty() {
        let (mut phi, mut growth) = (Vec::new(), Vec::new());
        for d in std::iter::once(dir).chain(with.iter().map(PathBuf::as_path)) {
            if !analysis_is_current(d) {
                analyse_first(d)?;
            }
            let m: RunMeta = crate::run_dir::read_json(&d.join("run.json"))?;
            let out = by_output(read_columns(
                &d.join("scaling.csv"),
                &["s", "x", "phi"],
                &[],
            )?);
            if let Some((s, rows)) = out.last() {
                phi.push(Series::new(
                    format!("{} at s = {s:.0}", m.label()),
                    Mark::Line,
                    rows.iter()
                        .filter(|r| r[2] >= PHI_FLOOR)
                        .map(|r| [r[1], r[2], f64::NAN])
                        .collect(),
                ));
            }
            // each engine's t is in its own unit (README, Files): draw
            // t over the run's own last output time
            let mom = read_columns(&d.join("moments.csv"), &["t", "s"], &[])?;
            let t_last = mom.last().map_or(f64::NAN, |r| r[0]);
            growth.push(Series::new(
                format!("{} (t_last = {t_last:.3})", m.label()),
                if mom.len() < 20 {
                    Mark::ErrorBars
                } else {
                    Mark::Line
                },
                mom.iter()
                    .map(|r| [r[0] / t_last, r[1], f64::NAN])
                    .collect(),
            ));
        }
        // error bars without errors draw as points: give them zero error
        for s in &mut growth {
            if s.mark == Mark::ErrorBars {
                s.points.iter_mut().for_each(|p| p[2] = 0.0);
            }
        }
        figs.push(Figure {
            name: "engines_phi".into(),
            title: "φ(x) of each run at its last output".into(),
            x_label: "x = m / s".into(),
            y_label: "φ(x)".into(),
            log_x: true,
            log_y: true,
            series: phi,
        });
        figs.push(Figure {
            name: "engines_growth".into(),
            title: "Growth s(t) of each run".into(),
            x_label: "t / t_last (each engine has its own time unit)".into(),
            y_label: "s = M₂ / M₁".into(),
            log_x: true,
            log_y: true,
            series: growth,
        });
    }
    Ok(figs)
}

pub fn scan_figures(dir: &Path) -> Result<Vec<Figure>> {
    let scan = read_json(&dir.join("scan.json"))?;
    let engine = scan["engine"].as_str().unwrap_or("");
    let mut figs = Vec::new();
    // a finite-size scan: every point's τ(s), largest cluster and local d_f
    // on one figure each
    if scan["monomers"].is_array() {
        let points: Vec<(String, PathBuf)> = scan["points"]
            .as_array()
            .into_iter()
            .flatten()
            .filter_map(|p| p.as_str())
            .map(|p| (p.to_string(), dir.join(p)))
            .filter(|(_, d)| d.join("point.json").is_file())
            .collect();
        figs.extend(equal_terms_figures(&points, "finite_size_")?);
    }
    let rows = read_columns(
        &dir.join("summary.csv"),
        &["alpha", "df", "df_err", "tau", "tau_err", "tau_predicted"],
        &[],
    )?;
    if rows.is_empty() {
        return Err(usage(format!(
            "{}/summary.csv has no points",
            dir.display()
        )));
    }
    let a0 = rows.iter().map(|r| r[0]).fold(f64::INFINITY, f64::min);
    let a1 = rows.iter().map(|r| r[0]).fold(f64::NEG_INFINITY, f64::max);
    // 3. d_f against α (fig. 4)
    let theory: Vec<[f64; 3]> = (0..=200)
        .map(|k| {
            let a = (a0 - 0.02) + (a1 - a0 + 0.04) * k as f64 / 200.0;
            [a, theory_df(a), f64::NAN]
        })
        .filter(|p| p[0] < 0.95)
        .collect();
    if engine == "particles" {
        figs.push(Figure {
            name: "df_alpha".into(),
            title: "Fractal dimension against α".into(),
            x_label: "α (fall speed ∝ m^α / R_g)".into(),
            y_label: "fractal dimension".into(),
            log_x: false,
            log_y: false,
            series: vec![
                Series::new(
                    "particle simulation",
                    Mark::ErrorBars,
                    rows.iter().map(|r| [r[0], r[1], r[2]]).collect(),
                ),
                Series::new("max[2, 1/(1−α)]", Mark::Line, theory),
                Series::new(
                    "paper (simulation)",
                    Mark::ErrorBars,
                    vec![[0.5, 2.05, 0.1], [0.55, 2.2, 0.1]],
                ),
            ],
        });
    }
    let mut tau = vec![Series::new(
        format!("{engine}: fitted τ"),
        Mark::ErrorBars,
        rows.iter().map(|r| [r[0], r[3], r[4]]).collect(),
    )];
    if engine != "particles" {
        tau.push(Series::new(
            "τ predicted (2 ∓ p_λ / w)",
            Mark::Dashed,
            rows.iter().map(|r| [r[0], r[5], f64::NAN]).collect(),
        ));
    }
    tau.push(Series::new(
        "paper (simulation): 1.6 ± 0.1",
        Mark::ErrorBars,
        vec![[0.55, 1.6, 0.1]],
    ));
    figs.push(Figure {
        name: "tau_alpha".into(),
        title: "Small-x exponent τ against α".into(),
        x_label: "α".into(),
        y_label: "τ".into(),
        log_x: false,
        log_y: false,
        series: tau,
    });
    Ok(figs)
}

/// Writes `NAME.png`, `NAME.svg` and `NAME.csv` of a figure into `dir`
/// (created if needed); returns the name.
pub fn render_figure(fig: Figure, dir: &Path) -> Result<String> {
    std::fs::create_dir_all(dir).io(|| format!("cannot create {}", dir.display()))?;
    let r = smolsed_plot::render(fig)?;
    write_atomic(dir, &format!("{}.csv", r.name), |w| w.write_all(&r.csv))?;
    write_atomic(dir, &format!("{}.svg", r.name), |w| {
        w.write_all(r.svg.as_bytes())
    })?;
    write_atomic(dir, &format!("{}.png", r.name), |w| w.write_all(&r.png))?;
    Ok(r.name)
}

fn render_all(figs: Vec<Figure>, out: &Path) -> Result<Vec<String>> {
    figs.into_iter().map(|f| render_figure(f, out)).collect()
}

/// Draws every figure a run or scan directory has the data for into
/// `DIR/figures/` (a run is analysed first if it has no analysis; a scan's
/// complete points get their own run figures too); `with` adds runs to
/// the figures that compare runs. Returns the names of `DIR`'s figures.
pub fn plot_dir(dir: &Path, with: &[PathBuf]) -> Result<Vec<String>> {
    if !dir.is_dir() {
        return Err(usage(format!("{} is not a directory", dir.display())));
    }
    for w in with {
        if !w.join("run.json").is_file() {
            return Err(usage(format!(
                "{} (to draw beside) is not a run directory",
                w.display()
            )));
        }
    }
    let is_scan = dir.join("scan.json").is_file();
    let figs = if is_scan {
        scan_figures(dir)?
    } else if dir.join("run.json").is_file() {
        run_figures(dir, with)?
    } else {
        return Err(usage(format!(
            "{} is neither a run directory (run.json) nor a scan directory (scan.json)",
            dir.display()
        )));
    };
    let out = dir.join("figures");
    let names = render_all(figs, &out)?;
    if is_scan {
        // every complete point gets its own run figures too, so one scan and
        // one plot give figures 2, 3, 4, 6 and 7
        let scan = read_json(&dir.join("scan.json"))?;
        for point in scan["points"].as_array().into_iter().flatten() {
            let p = dir.join(point.as_str().unwrap_or_default());
            if p.join("point.json").is_file() && p.join("run.json").is_file() {
                render_all(run_figures(&p, with)?, &p.join("figures"))?;
            }
        }
    }
    Ok(names)
}

#[cfg(test)]
mod tests {
    #[test]
    fn ordinals_are_english() {
        let got: Vec<String> = [1, 2, 3, 4, 11, 12, 13, 21, 22, 102, 111]
            .iter()
            .map(|&n| super::ordinal(n))
            .collect();
        assert_eq!(
            got,
            [
                "1st", "2nd", "3rd", "4th", "11th", "12th", "13th", "21st", "22nd", "102nd",
                "111th"
            ]
        );
    }
}
