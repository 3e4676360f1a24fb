//! `smolsed analyze DIR`: scaling function, τ, small-x shape, tail, growth
//! law and collapse of a run directory of any engine.

use crate::output::write_atomic;
use crate::usage;
use clap::Args;
use serde_json::json;
use smolsed_analysis::theory::diffsed_exponents;
use smolsed_analysis::{
    BinCount, ClusterRecord, Distribution, ScalingPoint, SmallXShape, Window, bin_by_mass,
    collapse_spread, cumulative_tail, fit_df, fit_growth, fit_tail, fit_tau, linear_size_collapse,
    local_df, local_slopes, predicted_tau, scaling_moment, small_x_shape,
};
use std::path::{Path, PathBuf};

/// Projections with a maximum dimension at least this (2.5 × the longest
/// rod) enter the large-D aspect ratio (paper fig. 6 levels off there).
const ASPECT_D_MIN: f64 = 5.0;

/// Flags of `smolsed analyze`.
#[derive(Debug, Clone, Args)]
pub struct AnalyzeArgs {
    /// A run directory (with run.json, moments.csv, distribution.csv).
    pub dir: PathBuf,
    /// Window of x = m/s for τ, `lo:hi` [default: 3/s:0.01, the paper's x ≤ 10⁻² without the initial masses 1 and 2; 3/s:30/s when s < 3000 leaves less than a decade].
    #[arg(long)]
    pub tau_window: Option<String>,
    /// Window of x for the tail fit φ ~ x^-θ e^-δx [default: 1:5].
    #[arg(long)]
    pub tail_window: Option<String>,
    /// Window of x where the collapse of the output times is measured [default: 0.1:3].
    #[arg(long)]
    pub collapse_window: Option<String>,
    /// Mass window for the fractal dimension from clusters.csv, `lo:hi` [default: 10 to a tenth of the largest mass].
    #[arg(long)]
    pub df_window: Option<String>,
}

impl AnalyzeArgs {
    /// The analysis of `dir` with the default tail and collapse windows and
    /// the given τ and d_f windows (what scan, plot and validate ask for).
    pub fn of(dir: &Path, tau_window: Option<String>, df_window: Option<String>) -> Self {
        AnalyzeArgs {
            dir: dir.to_path_buf(),
            tau_window,
            tail_window: None,
            collapse_window: None,
            df_window,
        }
    }
}

/// Checks `lo:hi` windows before a long job passes them on.
pub fn parse_windows(tau: Option<&str>, df: Option<&str>) -> anyhow::Result<()> {
    let any = Window { lo: 1.0, hi: 2.0 };
    parse_window(tau, any, "tau-window")?;
    parse_window(df, any, "df-window")?;
    Ok(())
}

fn parse_window(text: Option<&str>, default: Window, name: &str) -> anyhow::Result<Window> {
    let Some(text) = text else { return Ok(default) };
    let bad = || {
        usage(format!(
            "--{name} must be lo:hi with 0 < lo < hi, got '{text}'"
        ))
    };
    let (a, b) = text.split_once(':').ok_or_else(bad)?;
    let (lo, hi): (f64, f64) = (
        a.trim().parse().map_err(|_| bad())?,
        b.trim().parse().map_err(|_| bad())?,
    );
    if lo.is_finite() && hi.is_finite() && lo > 0.0 && hi > lo {
        Ok(Window { lo, hi })
    } else {
        Err(bad())
    }
}

/// Reads a CSV into rows of named f64 columns (the named columns must
/// exist; `optional` ones and empty fields read as NaN).
pub fn read_columns(
    path: &Path,
    names: &[&str],
    optional: &[&str],
) -> anyhow::Result<Vec<Vec<f64>>> {
    let mut reader = csv::Reader::from_path(path)
        .map_err(|e| usage(format!("cannot read {}: {e}", path.display())))?;
    let headers = reader
        .headers()
        .map_err(|e| usage(format!("malformed {}: {e}", path.display())))?
        .clone();
    let mut idx = Vec::new();
    for n in names {
        idx.push(Some(headers.iter().position(|h| h == *n).ok_or_else(
            || usage(format!("{} has no column '{n}'", path.display())),
        )?));
    }
    for n in optional {
        idx.push(headers.iter().position(|h| h == *n));
    }
    let mut rows = Vec::new();
    for (line, rec) in reader.records().enumerate() {
        let rec = rec.map_err(|e| usage(format!("malformed {}: {e}", path.display())))?;
        let row = idx
            .iter()
            .map(|i| match i {
                Some(i) => rec
                    .get(*i)
                    .and_then(|v| {
                        if v.is_empty() {
                            Some(f64::NAN)
                        } else {
                            v.parse::<f64>().ok()
                        }
                    })
                    .ok_or_else(|| {
                        usage(format!(
                            "malformed {} at data line {}",
                            path.display(),
                            line + 1
                        ))
                    }),
                None => Ok(f64::NAN),
            })
            .collect::<anyhow::Result<Vec<f64>>>()?;
        rows.push(row);
    }
    Ok(rows)
}

/// μ of the run's kernel from run.json (diffsed closed form, 0 for
/// constant and sum, 1 for product; 0 if unknown).
fn kernel_mu(meta: &serde_json::Value) -> f64 {
    let k = &meta["parameters"]["kernel"];
    match k["name"].as_str() {
        Some("diffsed") => match (k["alpha"].as_f64(), k["df"].as_f64()) {
            (Some(a), Some(d)) => diffsed_exponents(a, d).mu,
            _ => 0.0,
        },
        Some("product") => 1.0,
        _ => 0.0,
    }
}

/// Analyses `args.dir` and writes `scaling.csv` and `exponents.json` into it.
pub fn analyze(args: AnalyzeArgs) -> anyhow::Result<()> {
    let dir = &args.dir;
    let meta_path = dir.join("run.json");
    if !meta_path.is_file() {
        return Err(usage(format!(
            "{} is not a run directory (no run.json)",
            dir.display()
        )));
    }
    let meta: serde_json::Value = serde_json::from_str(
        &std::fs::read_to_string(&meta_path)
            .map_err(|e| usage(format!("cannot read {}: {e}", meta_path.display())))?,
    )
    .map_err(|e| usage(format!("malformed {}: {e}", meta_path.display())))?;

    let moments = read_columns(&dir.join("moments.csv"), &["t", "m1", "s"], &[])?;
    let dist_rows = read_columns(
        &dir.join("distribution.csv"),
        &["t", "m_lo", "m_hi", "m", "count"],
        &["mean_mass"],
    )?;
    // group the distribution by output time, in file order
    let mut dists: Vec<Distribution> = Vec::new();
    for r in &dist_rows {
        let m = if r[5].is_finite() { r[5] } else { r[3] };
        let bin = BinCount {
            lo: r[1],
            hi: r[2],
            m,
            count: r[4],
        };
        match dists.last_mut() {
            Some(d) if d.t == r[0] => d.bins.push(bin),
            _ => dists.push(Distribution {
                t: r[0],
                bins: vec![bin],
            }),
        }
    }
    if dists.len() < 2 || moments.len() < 2 {
        return Err(usage(format!(
            "{} has {} output time(s): the analysis needs at least 2 (and 3 for the growth law)",
            dir.display(),
            dists.len().min(moments.len())
        )));
    }
    // the engine's own moments (exact for the ODE, ensemble means for MC)
    let curves: Vec<(f64, f64, Vec<ScalingPoint>)> = dists
        .iter()
        .map(|d| {
            let row = moments
                .iter()
                .find(|r| (r[0] - d.t).abs() <= 1e-12 * d.t.abs().max(1e-300))
                .ok_or_else(|| usage(format!("moments.csv has no row for t = {}", d.t)))?;
            Ok((d.t, row[2], d.scaling(row[2], row[1])))
        })
        .collect::<anyhow::Result<_>>()?;

    let (t_last, s_last, last) = curves.last().unwrap();
    let tau_w = parse_window(
        args.tau_window.as_deref(),
        // the paper's x ≤ 10⁻² without the initial masses 1 and 2, widened to
        // a decade of mass when s is too small for that
        Window {
            lo: 3.0 / s_last,
            hi: 1e-2f64.max(30.0 / s_last),
        },
        "tau-window",
    )?;
    let tail_w = parse_window(
        args.tail_window.as_deref(),
        Window { lo: 1.0, hi: 5.0 },
        "tail-window",
    )?;
    let coll_w = parse_window(
        args.collapse_window.as_deref(),
        Window { lo: 0.1, hi: 3.0 },
        "collapse-window",
    )?;
    let fail = |e: smolsed_analysis::AnalysisError| usage(format!("{}: {e}", dir.display()));

    let tau = fit_tau(last, tau_w).map_err(fail)?;
    let shape = small_x_shape(
        last,
        Window {
            lo: tau_w.lo,
            hi: 0.1f64.max(tau_w.hi),
        },
    )
    .map_err(fail)?;
    let tail = fit_tail(last, tail_w).map_err(fail)?;
    let ts: Vec<(f64, f64)> = moments.iter().map(|r| (r[0], r[2])).collect();
    let growth = fit_growth(&ts).map_err(fail)?;
    let p_lambda = scaling_moment(last, growth.lambda);
    let mu = kernel_mu(&meta);
    let tau_pred = predicted_tau(p_lambda, growth.w, mu);
    let curve_points: Vec<Vec<ScalingPoint>> = curves.iter().map(|c| c.2.clone()).collect();
    let (spread, spread_n) = collapse_spread(&curve_points, coll_w).map_err(fail)?;

    // the fractal dimension, when the engine recorded its clusters
    let clusters_path = dir.join("clusters.csv");
    let fractal = if clusters_path.is_file() {
        let rows = read_columns(&clusters_path, &["run", "mass", "rg"], &[])?;
        let records: Vec<ClusterRecord> = rows
            .iter()
            .map(|r| ClusterRecord {
                run: r[0] as usize,
                mass: r[1],
                rg: r[2],
            })
            .collect();
        let m_max = records.iter().map(|r| r.mass).fold(0.0, f64::max);
        let default = Window {
            lo: 10.0,
            hi: (m_max / 10.0).max(20.0),
        };
        let w = parse_window(args.df_window.as_deref(), default, "df-window")?;
        let fit = fit_df(&records, (w.lo, w.hi), 200).map_err(fail)?;
        let local = local_df(&bin_by_mass(&records, 2.0));
        write_atomic(dir, "fractal.csv", |out| {
            writeln!(out, "m,df,df_err")?;
            for l in &local {
                writeln!(out, "{:.6e},{:.6e},{:.6e}", l.m, l.df, l.df_err)?;
            }
            Ok(())
        })?;
        Some(fit)
    } else {
        None
    };
    // the projected aspect ratio against maximum dimension (paper fig. 6)
    let projections_path = dir.join("projections.csv");
    let aspect = if projections_path.is_file() {
        let rows = read_columns(&projections_path, &["d_max", "aspect"], &[])?;
        let mut bins: std::collections::BTreeMap<i32, (f64, f64, f64, usize)> = Default::default();
        for r in rows.iter().filter(|r| r[0] > 0.0) {
            let e = bins.entry(r[0].log2().floor() as i32).or_default();
            e.0 += r[0];
            e.1 += r[1];
            e.2 += r[1] * r[1];
            e.3 += 1;
        }
        let table: Vec<(f64, f64, f64, usize)> = bins
            .values()
            .map(|&(d, a, a2, n)| {
                let (mean, se) = smolsed_analysis::mean_se(a, a2, n);
                (d / n as f64, mean, se, n)
            })
            .collect();
        write_atomic(dir, "aspect.csv", |w| {
            writeln!(w, "d,aspect,aspect_se,clusters")?;
            for (d, a, se, n) in &table {
                writeln!(w, "{d:.6e},{a:.6e},{se:.6e},{n}")?;
            }
            Ok(())
        })?;
        // the large-D value: clusters 2.5 times the longest rod or more
        let large: Vec<f64> = rows
            .iter()
            .filter(|r| r[0] >= ASPECT_D_MIN)
            .map(|r| r[1])
            .collect();
        let n = large.len() as f64;
        let mean = large.iter().sum::<f64>() / n;
        let se = (large.iter().map(|a| (a - mean).powi(2)).sum::<f64>() / (n - 1.0) / n).sqrt();
        (n >= 2.0).then_some((mean, se, large.len()))
    } else {
        None
    };
    // d_f for the linear-size distribution: measured, else the kernel's
    let size_df = fractal
        .map(|f| f.df)
        .or_else(|| meta["parameters"]["kernel"]["df"].as_f64());

    write_atomic(dir, "local_slope.csv", |w| {
        writeln!(w, "t,s,x,slope")?;
        for (t, s, pts) in &curves {
            for (x, slope) in local_slopes(pts) {
                writeln!(w, "{t:.12e},{s:.12e},{x:.12e},{slope:.12e}")?;
            }
        }
        Ok(())
    })?;
    write_atomic(dir, "cumulative.csv", |w| {
        writeln!(w, "t,s,x,integral")?;
        for (t, s, pts) in &curves {
            for (x, c) in cumulative_tail(pts) {
                writeln!(w, "{t:.12e},{s:.12e},{x:.12e},{c:.12e}")?;
            }
        }
        Ok(())
    })?;
    if let Some(df) = size_df {
        write_atomic(dir, "linear_size.csv", |w| {
            writeln!(w, "t,s,d_star,m2,y,psi")?;
            for d in &dists {
                let c = linear_size_collapse(d, df);
                let s = curves.iter().find(|c| c.0 == d.t).map_or(f64::NAN, |c| c.1);
                for (y, psi) in &c.points {
                    writeln!(
                        w,
                        "{:.12e},{s:.12e},{:.12e},{:.12e},{y:.12e},{psi:.12e}",
                        d.t, c.d_star, c.m2
                    )?;
                }
            }
            Ok(())
        })?;
    }

    write_atomic(dir, "scaling.csv", |w| {
        writeln!(w, "t,s,x,phi")?;
        for (t, s, pts) in &curves {
            for p in pts {
                writeln!(w, "{t:.12e},{s:.12e},{:.12e},{:.12e}", p.x, p.phi)?;
            }
        }
        Ok(())
    })?;
    let x_max = match shape {
        SmallXShape::Bell { x_max } => Some(x_max),
        SmallXShape::PowerLaw => None,
    };
    let out = json!({
        "engine": meta["engine"],
        "t": t_last,
        "s": s_last,
        "tau": tau.tau,
        "tau_err": tau.tau_err,
        "tau_window": [tau.window.lo, tau.window.hi],
        "tau_bins": tau.n,
        "small_x_shape": shape.name(),
        "x_max": x_max,
        "theta": tail.theta,
        "theta_err": tail.theta_err,
        "delta": tail.delta,
        "delta_err": tail.delta_err,
        "tail_window": [tail.window.lo, tail.window.hi],
        "lambda_growth": growth.lambda,
        "lambda_growth_err": growth.lambda_err,
        "w": growth.w,
        "p_lambda": p_lambda,
        "mu": mu,
        "tau_predicted": tau_pred,
        "collapse_spread": spread,
        "collapse_window": [coll_w.lo, coll_w.hi],
        "collapse_grid_points": spread_n,
        "output_times": curves.len(),
        "df": fractal.map(|f| f.df),
        "df_err": fractal.map(|f| f.df_err),
        "df_window": fractal.map(|f| [f.window.0, f.window.1]),
        "df_bins": fractal.map(|f| f.bins),
        "df_runs": fractal.map(|f| f.runs),
        "df_error_is_bootstrap": fractal.map(|f| f.bootstrap),
        "linear_size_df": size_df,
        "aspect_ratio": aspect.map(|a| a.0),
        "aspect_ratio_err": aspect.map(|a| a.1),
        "aspect_ratio_d_min": aspect.map(|_| ASPECT_D_MIN),
        "aspect_ratio_clusters": aspect.map(|a| a.2),
    });
    write_atomic(dir, "exponents.json", |w| {
        serde_json::to_writer_pretty(&mut *w, &out)?;
        writeln!(w)?;
        Ok(())
    })?;

    println!(
        "smolsed analyze {} (t = {t_last:.6}, s = {s_last:.4e})",
        dir.display()
    );
    println!(
        "  tau           {:.4} ± {:.4}   (x in [{:.2e}, {:.2e}], {} bins)",
        tau.tau, tau.tau_err, tau.window.lo, tau.window.hi, tau.n
    );
    match x_max {
        Some(x) => println!("  small x       bell-shaped, maximum at x = {x:.3e}"),
        None => println!("  small x       divergent power law"),
    }
    println!(
        "  tail          theta = {:.4} ± {:.4}, delta = {:.4} ± {:.4}   (x in [{}, {}])",
        tail.theta, tail.theta_err, tail.delta, tail.delta_err, tail.window.lo, tail.window.hi
    );
    println!(
        "  growth        ds/dt = w s^lambda: lambda = {:.4} ± {:.4}, w = {:.4}",
        growth.lambda, growth.lambda_err, growth.w
    );
    println!(
        "  theory        p_lambda = {p_lambda:.4}, mu = {mu:.4}: tau_predicted = {tau_pred:.4}"
    );
    println!(
        "  collapse      rms spread of ln phi = {spread:.4} over x in [{}, {}] ({} times)",
        coll_w.lo,
        coll_w.hi,
        curves.len()
    );
    if let Some((a, se, n)) = aspect {
        println!(
            "  aspect ratio  D_w/D = {a:.4} ± {se:.4} over {n} projections with D ≥ {ASPECT_D_MIN}"
        );
    }
    if let Some(f) = fractal {
        println!(
            "  fractal dim.  d_f = {:.4} ± {:.4}   (m in [{}, {}], {} bins, {} runs{})",
            f.df,
            f.df_err,
            f.window.0,
            f.window.1,
            f.bins,
            f.runs,
            if f.bootstrap { ", bootstrap" } else { "" }
        );
    }
    println!(
        "wrote scaling.csv, local_slope.csv, cumulative.csv{}{} and exponents.json in {}",
        if size_df.is_some() {
            ", linear_size.csv"
        } else {
            ""
        },
        if fractal.is_some() {
            ", fractal.csv"
        } else {
            ""
        },
        dir.display()
    );
    Ok(())
}
