//! `smolsed plot`: the paper's figures from a run or scan directory, each as
//! PNG, SVG and the CSV of exactly what is drawn, in `DIR/figures/`.
//!
//! A figure is data first ([`Figure`]: named series of points with optional
//! error bars, axis labels, log or linear axes); one renderer draws every
//! figure on both backends. The PNG backend draws text with DejaVu Sans,
//! embedded in the binary, so nothing depends on the machine's fonts.

use crate::analyze::read_columns;
use crate::output::write_atomic;
use crate::usage;
use anyhow::Context;
use clap::Args;
use plotters::coord::Shift;
use plotters::coord::ranged1d::ValueFormatter;
use plotters::prelude::*;
use std::path::{Path, PathBuf};

/// Flags of `smolsed plot`.
#[derive(Debug, Args)]
pub struct PlotArgs {
    /// A run directory (analysed first if it has no exponents.json) or a scan directory.
    pub dir: PathBuf,
    /// Other run directories to draw beside it: engines side by side (φ and s(t)), and rods against rosettes (aspect ratio).
    #[arg(long, num_args = 1..)]
    pub with: Vec<PathBuf>,
}

/// How a series is drawn.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) enum Mark {
    Line,
    Dashed,
    Points,
    ErrorBars,
}

/// One labelled series: `(x, y, error)` with NaN error for none.
#[derive(Debug, Clone)]
pub(crate) struct Series {
    label: String,
    mark: Mark,
    points: Vec<[f64; 3]>,
}

/// A figure: what is drawn, not how.
#[derive(Debug, Clone)]
pub(crate) struct Figure {
    pub name: String,
    pub title: String,
    pub x_label: String,
    pub y_label: String,
    pub log_x: bool,
    pub log_y: bool,
    pub series: Vec<Series>,
}

impl Series {
    pub(crate) fn new(label: impl Into<String>, mark: Mark, points: Vec<[f64; 3]>) -> Self {
        Series {
            label: label.into(),
            mark,
            points,
        }
    }
}

/// φ below this is not drawn: the stochastic engines cannot resolve it
/// and the ODE's far tail would squash every other decade.
const PHI_FLOOR: f64 = 1e-7;

static FONT: &[u8] = include_bytes!("../assets/fonts/DejaVuSans.ttf");
const SIZE: (u32, u32) = (900, 650);

impl Figure {
    /// Drops the points a log axis cannot show, so that the CSV holds
    /// exactly what is drawn.
    fn drawable(mut self) -> Self {
        let (lx, ly) = (self.log_x, self.log_y);
        for s in &mut self.series {
            s.points.retain(|p| {
                p[0].is_finite() && p[1].is_finite() && (!lx || p[0] > 0.0) && (!ly || p[1] > 0.0)
            });
        }
        self.series.retain(|s| !s.points.is_empty());
        self
    }

    fn extent(&self) -> ([f64; 2], [f64; 2]) {
        let (mut x, mut y) = (
            [f64::INFINITY, f64::NEG_INFINITY],
            [f64::INFINITY, f64::NEG_INFINITY],
        );
        for s in &self.series {
            for p in &s.points {
                let e = if p[2].is_finite() { p[2] } else { 0.0 };
                x = [x[0].min(p[0]), x[1].max(p[0])];
                let lo = if self.log_y && p[1] - e <= 0.0 {
                    p[1]
                } else {
                    p[1] - e
                };
                y = [y[0].min(lo), y[1].max(p[1] + e)];
            }
        }
        let pad = |r: [f64; 2], log: bool| {
            if log {
                let (a, b) = (r[0].ln(), r[1].ln().max(r[0].ln() + 1e-3));
                let d = 0.05 * (b - a);
                [(a - d).exp(), (b + d).exp()]
            } else {
                let d = 0.05 * (r[1] - r[0]).max(1e-9 * r[1].abs().max(1.0));
                [r[0] - d, r[1] + d]
            }
        };
        (pad(x, self.log_x), pad(y, self.log_y))
    }

    fn write_csv(&self, w: &mut dyn std::io::Write) -> anyhow::Result<()> {
        writeln!(w, "series,x,y,err")?;
        for s in &self.series {
            let label = if s.label.contains([',', '"']) {
                format!("\"{}\"", s.label.replace('"', "\"\""))
            } else {
                s.label.clone()
            };
            for p in &s.points {
                if p[2].is_finite() {
                    writeln!(w, "{label},{:.9e},{:.9e},{:.9e}", p[0], p[1], p[2])?;
                } else {
                    writeln!(w, "{label},{:.9e},{:.9e},", p[0], p[1])?;
                }
            }
        }
        Ok(())
    }
}

fn colour(i: usize) -> RGBColor {
    const C: [RGBColor; 8] = [
        RGBColor(31, 119, 180),
        RGBColor(214, 39, 40),
        RGBColor(44, 160, 44),
        RGBColor(148, 103, 189),
        RGBColor(255, 127, 14),
        RGBColor(23, 190, 207),
        RGBColor(140, 86, 75),
        RGBColor(0, 0, 0),
    ];
    C[i % C.len()]
}

fn draw<DB: DrawingBackend>(root: &DrawingArea<DB, Shift>, fig: &Figure) -> anyhow::Result<()>
where
    DB::ErrorType: 'static,
{
    root.fill(&WHITE).map_err(|e| anyhow::anyhow!("{e:?}"))?;
    let (x, y) = fig.extent();
    let mut builder = ChartBuilder::on(root);
    builder
        .caption(&fig.title, ("sans-serif", 22))
        .margin(18)
        .x_label_area_size(55)
        .y_label_area_size(80);
    macro_rules! go {
        ($x:expr, $y:expr) => {{
            let chart = builder
                .build_cartesian_2d($x, $y)
                .map_err(|e| anyhow::anyhow!("{e:?}"))?;
            draw_in(chart, fig)
        }};
    }
    match (fig.log_x, fig.log_y) {
        (false, false) => go!(x[0]..x[1], y[0]..y[1]),
        (true, false) => go!((x[0]..x[1]).log_scale(), y[0]..y[1]),
        (false, true) => go!(x[0]..x[1], (y[0]..y[1]).log_scale()),
        (true, true) => go!((x[0]..x[1]).log_scale(), (y[0]..y[1]).log_scale()),
    }
}

/// A tick label that reads well on log and linear axes: 3 significant
/// digits, no trailing zeros, powers of ten beyond 10⁴ or below 10⁻³.
fn tick(v: &f64) -> String {
    let v = *v;
    if v == 0.0 || !v.is_finite() {
        return "0".into();
    }
    let k = v.abs().log10().floor();
    let mantissa = v / 10f64.powf(k);
    let power = |k: f64| {
        const SUP: [char; 10] = ['⁰', '¹', '²', '³', '⁴', '⁵', '⁶', '⁷', '⁸', '⁹'];
        let digits: String = (k.abs() as u64)
            .to_string()
            .chars()
            .map(|d| SUP[d.to_digit(10).unwrap_or(0) as usize])
            .collect();
        format!("10{}{digits}", if k < 0.0 { "⁻" } else { "" })
    };
    if !(-3.0..=4.0).contains(&k) {
        if (mantissa.abs() - 1.0).abs() < 1e-6 {
            return power(k);
        }
        return format!("{:.2}×{}", mantissa, power(k));
    }
    let digits = (2.0 - k).max(0.0) as usize;
    let text = format!("{v:.digits$}");
    if text.contains('.') {
        text.trim_end_matches('0').trim_end_matches('.').to_string()
    } else {
        text
    }
}

/// A log axis labels only mantissas 1, 2 and 5, so the labels of a short
/// log range do not run into each other.
fn log_tick(v: &f64) -> String {
    let m = v.abs() / 10f64.powf(v.abs().log10().floor());
    if [1.0, 2.0, 5.0].iter().any(|k| (m - k).abs() < 1e-6) {
        tick(v)
    } else {
        String::new()
    }
}

fn draw_in<'a, DB, X, Y>(
    mut chart: ChartContext<'a, DB, Cartesian2d<X, Y>>,
    fig: &Figure,
) -> anyhow::Result<()>
where
    DB: DrawingBackend + 'a,
    DB::ErrorType: 'static,
    X: Ranged<ValueType = f64> + ValueFormatter<f64>,
    Y: Ranged<ValueType = f64> + ValueFormatter<f64>,
{
    let err = |e: DrawingAreaErrorKind<DB::ErrorType>| anyhow::anyhow!("{e:?}");
    chart
        .configure_mesh()
        .x_label_formatter(if fig.log_x { &log_tick } else { &tick })
        .y_label_formatter(if fig.log_y { &log_tick } else { &tick })
        .x_desc(&fig.x_label)
        .y_desc(&fig.y_label)
        .label_style(("sans-serif", 16))
        .axis_desc_style(("sans-serif", 19))
        .light_line_style(RGBColor(235, 235, 235))
        .draw()
        .map_err(err)?;
    for (i, s) in fig.series.iter().enumerate() {
        let c = colour(i);
        let xy = s.points.iter().map(|p| (p[0], p[1]));
        let anno = match s.mark {
            Mark::Line => chart
                .draw_series(LineSeries::new(xy, c.stroke_width(2)))
                .map_err(err)?,
            Mark::Dashed => chart
                .draw_series(DashedLineSeries::new(xy, 8, 5, c.stroke_width(2)))
                .map_err(err)?,
            Mark::Points => chart
                .draw_series(xy.map(|p| Circle::new(p, 2, c.mix(0.5).filled())))
                .map_err(err)?,
            Mark::ErrorBars => {
                let log_y = fig.log_y;
                chart
                    .draw_series(s.points.iter().filter(|p| p[2].is_finite()).map(|p| {
                        let lo = if log_y && p[1] - p[2] <= 0.0 {
                            p[1]
                        } else {
                            p[1] - p[2]
                        };
                        ErrorBar::new_vertical(p[0], lo, p[1], p[1] + p[2], c.stroke_width(2), 8)
                    }))
                    .map_err(err)?;
                chart
                    .draw_series(xy.map(|p| Circle::new(p, 4, c.filled())))
                    .map_err(err)?
            }
        };
        let anno = anno.label(s.label.clone());
        match s.mark {
            Mark::Points | Mark::ErrorBars => {
                anno.legend(move |(x, y)| Circle::new((x + 10, y), 4, c.filled()));
            }
            Mark::Line | Mark::Dashed => {
                anno.legend(move |(x, y)| {
                    PathElement::new(vec![(x, y), (x + 20, y)], c.stroke_width(2))
                });
            }
        }
    }
    chart
        .configure_series_labels()
        .label_font(("sans-serif", 16))
        .background_style(WHITE.mix(0.85))
        .border_style(RGBColor(150, 150, 150))
        .position(SeriesLabelPosition::UpperRight)
        .draw()
        .map_err(err)?;
    Ok(())
}

/// Writes `NAME.png`, `NAME.svg` and `NAME.csv` of a figure.
fn render(fig: Figure, dir: &Path) -> anyhow::Result<String> {
    let fig = fig.drawable();
    if fig.series.is_empty() {
        anyhow::bail!("figure {} has nothing to draw", fig.name);
    }
    write_atomic(dir, &format!("{}.csv", fig.name), |w| fig.write_csv(w))?;
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, SIZE).into_drawing_area();
        draw(&root, &fig)?;
        root.present().map_err(|e| anyhow::anyhow!("{e:?}"))?;
    }
    write_atomic(dir, &format!("{}.svg", fig.name), |w| {
        Ok(w.write_all(svg.as_bytes())?)
    })?;
    let mut buffer = vec![0u8; (SIZE.0 * SIZE.1 * 3) as usize];
    {
        let root = BitMapBackend::with_buffer(&mut buffer, SIZE).into_drawing_area();
        draw(&root, &fig)?;
        root.present().map_err(|e| anyhow::anyhow!("{e:?}"))?;
    }
    write_atomic(dir, &format!("{}.png", fig.name), |w| {
        let mut enc = png::Encoder::new(w, SIZE.0, SIZE.1);
        enc.set_color(png::ColorType::Rgb);
        enc.set_depth(png::BitDepth::Eight);
        enc.write_header()?.write_image_data(&buffer)?;
        Ok(())
    })?;
    Ok(fig.name)
}

fn read_json(path: &Path) -> anyhow::Result<serde_json::Value> {
    let text = std::fs::read_to_string(path)
        .map_err(|e| usage(format!("cannot read {}: {e}", path.display())))?;
    serde_json::from_str(&text).map_err(|e| usage(format!("malformed {}: {e}", path.display())))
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

/// The label of a run directory in a legend: engine, monomer, α.
fn run_label(meta: &serde_json::Value) -> String {
    let p = &meta["parameters"];
    let engine = meta["engine"].as_str().unwrap_or("run");
    let alpha = p["alpha"]
        .as_f64()
        .or(p["kernel"]["alpha"].as_f64())
        .map_or(String::new(), |a| format!(", α = {a}"));
    match p["monomer"].as_str() {
        Some(m) => format!("{engine} ({m}){alpha}"),
        None => format!("{engine}{alpha}"),
    }
}

/// The run's α, if it has one.
fn run_alpha(meta: &serde_json::Value) -> Option<f64> {
    let p = &meta["parameters"];
    p["alpha"].as_f64().or(p["kernel"]["alpha"].as_f64())
}

/// d_f = max[2, 1/(1 − α)], the self-consistent theory (paper eq. 11).
fn theory_df(alpha: f64) -> f64 {
    (1.0 / (1.0 - alpha)).max(2.0)
}

/// Runs `smolsed analyze` with its default windows on a directory that has
/// not been analysed.
fn analyse_first(dir: &Path) -> anyhow::Result<()> {
    crate::analyze::analyze(crate::analyze::AnalyzeArgs::of(dir, None, None))
    .with_context(|| {
        format!(
            "{} has no analysis and the default windows do not fit it (run smolsed analyze {} with other windows first)",
            dir.display(),
            dir.display()
        )
    })
}

fn run_figures(dir: &Path, with: &[PathBuf]) -> anyhow::Result<Vec<Figure>> {
    if !dir.join("exponents.json").is_file() {
        analyse_first(dir)?;
    }
    let meta = read_json(&dir.join("run.json"))?;
    let e = read_json(&dir.join("exponents.json"))?;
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
    if let (Some(tau), Some(w), Some((_, last))) = (
        e["tau"].as_f64(),
        e["tau_window"].as_array(),
        outputs.last(),
    ) {
        let (lo, hi) = (w[0].as_f64().unwrap_or(0.0), w[1].as_f64().unwrap_or(0.0));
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
                    "x^-τ, τ = {tau:.2} ± {:.2}",
                    e["tau_err"].as_f64().unwrap_or(f64::NAN)
                ),
                Mark::Dashed,
                vec![[lo, fit(lo), f64::NAN], [hi, fit(hi), f64::NAN]],
            ));
        }
    }
    figs.push(Figure {
        name: "phi_collapse".into(),
        title: format!("Scaling function φ(x) — {}", run_label(&meta)),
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

    // 2. R_g against m and the local d_f (fig. 3)
    let clusters = dir.join("clusters.csv");
    if clusters.is_file() {
        let rows = read_columns(&clusters, &["mass", "rg"], &[])?;
        // at most 20 000 points, every k-th: the cloud, not every cluster
        let stride = rows.len().div_ceil(20_000).max(1);
        let cloud: Vec<[f64; 3]> = rows
            .iter()
            .step_by(stride)
            .map(|r| [r[0], r[1], f64::NAN])
            .collect();
        let mut series = vec![Series::new(
            format!("clusters (every {stride}th)"),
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
            if let Some(a) = run_alpha(&meta) {
                line(
                    theory_df(a),
                    format!("theory d_f = {:.2}", theory_df(a)),
                    Mark::Dashed,
                );
            }
            if let Some(df) = e["df"].as_f64() {
                line(
                    df,
                    format!(
                        "fit d_f = {df:.3} ± {:.3}",
                        e["df_err"].as_f64().unwrap_or(f64::NAN)
                    ),
                    Mark::Line,
                );
            }
        }
        figs.push(Figure {
            name: "rg_mass".into(),
            title: format!("Radius of gyration against mass — {}", run_label(&meta)),
            x_label: "m (total rod length)".into(),
            y_label: "R_g".into(),
            log_x: true,
            log_y: true,
            series,
        });
        let local = dir.join("fractal.csv");
        if local.is_file() {
            let rows = read_columns(&local, &["m", "df", "df_err"], &[])?;
            let mut series = vec![Series::new(
                "local d_f = d ln m / d ln R_g",
                Mark::ErrorBars,
                rows.iter().map(|r| [r[0], r[1], r[2]]).collect(),
            )];
            if let Some(a) = run_alpha(&meta) {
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
                x_label: "m".into(),
                y_label: "d_f".into(),
                log_x: true,
                log_y: false,
                series,
            });
        }
    }

    // 4. aspect ratio against D, this run and any others (fig. 6)
    let mut aspect = Vec::new();
    for d in std::iter::once(dir).chain(with.iter().map(PathBuf::as_path)) {
        let path = d.join("aspect.csv");
        if !path.is_file() {
            continue;
        }
        let m = read_json(&d.join("run.json"))?;
        let rows = read_columns(&path, &["d", "aspect", "aspect_se", "clusters"], &[])?;
        aspect.push(Series::new(
            run_label(&m),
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
            x_label: "D (maximum projected dimension)".into(),
            y_label: "D_w / D".into(),
            log_x: true,
            log_y: false,
            series: aspect,
        });
    }

    // 5. the collapsed linear-size distribution (fig. 7 left)
    let linear = dir.join("linear_size.csv");
    if linear.is_file() {
        let rows = by_output(read_columns(&linear, &["s", "y", "psi"], &[])?);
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
                    Series::new(
                        format!("s = {s:.0}"),
                        Mark::Line,
                        r.iter().map(|r| [r[1], r[2], f64::NAN]).collect(),
                    )
                })
                .collect(),
        });
    }

    // 6. engines side by side: φ(x) at the last output and s(t)
    if !with.is_empty() {
        let (mut phi, mut growth) = (Vec::new(), Vec::new());
        for d in std::iter::once(dir).chain(with.iter().map(PathBuf::as_path)) {
            if !d.join("scaling.csv").is_file() {
                analyse_first(d)?;
            }
            let m = read_json(&d.join("run.json"))?;
            let out = by_output(read_columns(
                &d.join("scaling.csv"),
                &["s", "x", "phi"],
                &[],
            )?);
            if let Some((s, rows)) = out.last() {
                phi.push(Series::new(
                    format!("{} at s = {s:.0}", run_label(&m)),
                    Mark::Line,
                    rows.iter()
                        .filter(|r| r[2] >= PHI_FLOOR)
                        .map(|r| [r[1], r[2], f64::NAN])
                        .collect(),
                ));
            }
            let mom = read_columns(&d.join("moments.csv"), &["t", "s"], &[])?;
            growth.push(Series::new(
                run_label(&m),
                if mom.len() < 20 {
                    Mark::ErrorBars
                } else {
                    Mark::Line
                },
                mom.iter().map(|r| [r[0], r[1], f64::NAN]).collect(),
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
            x_label: "t (units of 1/n₀)".into(),
            y_label: "s = M₂ / M₁".into(),
            log_x: true,
            log_y: true,
            series: growth,
        });
    }
    Ok(figs)
}

fn scan_figures(dir: &Path) -> anyhow::Result<Vec<Figure>> {
    let scan = read_json(&dir.join("scan.json"))?;
    let engine = scan["engine"].as_str().unwrap_or("");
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
    let mut figs = Vec::new();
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
            y_label: "d_f".into(),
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

/// Renders one figure into `dir` (created if needed).
pub(crate) fn render_figure(fig: Figure, dir: &Path) -> anyhow::Result<String> {
    static REGISTER: std::sync::Once = std::sync::Once::new();
    // an embedded font that fails to parse shows in every PNG test
    REGISTER.call_once(|| {
        let _ = plotters::style::register_font("sans-serif", FontStyle::Normal, FONT);
    });
    std::fs::create_dir_all(dir).with_context(|| format!("cannot create {}", dir.display()))?;
    render(fig, dir)
}

fn render_all(figs: Vec<Figure>, out: &Path) -> anyhow::Result<Vec<String>> {
    figs.into_iter().map(|f| render_figure(f, out)).collect()
}

/// Draws every figure the directory has the data for.
pub fn plot(args: PlotArgs) -> anyhow::Result<()> {
    let dir = &args.dir;
    if !dir.is_dir() {
        return Err(usage(format!("{} is not a directory", dir.display())));
    }
    for w in &args.with {
        if !w.join("run.json").is_file() {
            return Err(usage(format!(
                "--with {}: not a run directory",
                w.display()
            )));
        }
    }
    let is_scan = dir.join("scan.json").is_file();
    let figs = if is_scan {
        scan_figures(dir)?
    } else if dir.join("run.json").is_file() {
        run_figures(dir, &args.with)?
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
            if p.join("point.json").is_file() {
                render_all(run_figures(&p, &args.with)?, &p.join("figures"))?;
            }
        }
    }
    println!(
        "wrote {} figures (PNG, SVG and CSV) in {}: {}",
        names.len(),
        out.display(),
        names.join(", ")
    );
    Ok(())
}
