use super::finite_size::{finite_sizes, size_scan};
use crate::validate::prelude::*;

/// The α of the asymptote study: the range ½ ≤ α ≤ ⅔ where eq. 11 has
/// d_f = 1/(1 − α) between 2 and 3.
const ALPHAS: [f64; 3] = [0.55, 0.6, 0.65];

/// The largest size and its runs: quick 250 000 rods × 2, full 1.6·10⁷ × 4
/// (64× the paper's 250 000). Each run is a scan of its own, seeded 1 … R:
/// one analysis of four 1.6·10⁷-rod runs would hold all their cluster
/// records at once (about 8 GB a run), one run's fits in turn stay within
/// the machine.
fn largest(quick: bool) -> (u64, u64) {
    if quick { (250_000, 2) } else { (16_000_000, 4) }
}

/// Every size runs to s = N / 625, as the finite-size case's do.
const RODS_PER_S: f64 = 625.0;

/// The outputs: the paper's s = 20, 50, 150, 400, then ×4 to s = N / 625.
fn s_values(n: u64) -> Vec<f64> {
    let last = n as f64 / RODS_PER_S;
    [20.0, 50.0, 150.0, 400.0, 1600.0, 6400.0, 25_600.0]
        .into_iter()
        .filter(|&s| s <= last)
        .collect()
}

/// The local d_f of ½ ≤ α ≤ ⅔ at the largest size: for each α the mean over
/// runs of the local d_f(m) per factor-2 bin and its standard error (the
/// runs' scatter: the bins of one run share lineages), judged between the
/// two largest mass bins that hold ≥ 1000 clusters in every run (the top of
/// each run's default d_f window) against eq. 11's 1/(1 − α); its
/// minimum against 2 and the largest cluster's share, reported; the local
/// d_f of every size of the finite-size case and this one on one axis (the
/// paper's fig. 3 right), and d_f against α of every case in the results
/// root (the paper's fig. 4) with the theory.
pub(crate) fn asymptote(ctx: &Ctx, res: &Path) -> Result<Vec<Verdict>> {
    let (n, runs) = largest(ctx.quick);
    let smaller: Vec<(u64, PathBuf)> = finite_sizes(ctx.quick)
        .into_iter()
        .map(|(m, r)| Ok((m, size_scan(ctx, &ALPHAS, m, r)?)))
        .collect::<Result<_>>()?;
    let mut out = Vec::new();
    for a in ALPHAS {
        let dirs = (1..=runs)
            .map(|seed| one_run(ctx, a, n, seed))
            .collect::<Result<Vec<_>>>()?;
        let combined = combine(&dirs)?;
        out.extend(verdicts(a, n, &dirs, &combined)?);
        let mut series: Vec<Series> = smaller
            .iter()
            .map(|(m, scan)| {
                let d = scan.join(format!("alpha-{a:.3}-n{m}"));
                let rows = read_columns(&d.join("fractal.csv"), &["m", "df", "df_err"], &[])?;
                Ok(Series::new(
                    format!("{m} rods"),
                    Mark::ErrorBars,
                    rows.iter().map(|r| [r[0], r[1], r[2]]).collect(),
                ))
            })
            .collect::<Result<_>>()?;
        series.push(Series::new(
            format!("{n} rods, mean of {runs} runs ± their SE"),
            Mark::ErrorBars,
            combined.iter().map(|b| [b.m, b.df, b.se]).collect(),
        ));
        let theory = smolsed_kernel::self_consistent_df(a);
        let (lo, hi) = (1.0, combined.last().map_or(1e5, |b| b.m));
        series.push(Series::new(
            format!("eq. 11: 1/(1 − α) = {theory:.3}"),
            Mark::Dashed,
            vec![[lo, theory, f64::NAN], [hi, theory, f64::NAN]],
        ));
        render_figure(
            Figure {
                name: format!("local_df_alpha_{a:.2}"),
                title: format!("Local d_f against mass, α = {a}, every size"),
                x_label: "mass m (total rod length)".into(),
                y_label: "local d_f = d ln m / d ln R_g".into(),
                log_x: true,
                log_y: false,
                series,
            },
            &res.join("figures"),
        )?;
    }
    df_against_alpha(&ctx.results, res, &out)?;
    Ok(out)
}

/// Run `seed` of `n` rods at `a` (a one-run scan, resumable); the point's
/// directory.
fn one_run(ctx: &Ctx, a: f64, n: u64, seed: u64) -> Result<PathBuf> {
    let scan = Scan::new(
        Engine::Particles,
        Axes::alpha(vec![a]),
        RunOptions {
            monomers: Some(n as i64),
            runs: Some(1),
            seed: Some(seed),
            s_values: Some(s_values(n)),
            ..Default::default()
        },
        Windows::default(),
        None,
    )?;
    let dir = ctx.work_dir(&format!("asymptote/n{n}/alpha-{a:.3}-seed{seed}"));
    std::fs::create_dir_all(&ctx.work).io(|| format!("cannot create {}", ctx.work.display()))?;
    scan_into(&scan, &dir)?;
    Ok(dir.join(format!("alpha-{a:.3}")))
}

/// One factor-2 bin of the local d_f over runs.
#[derive(Debug, Clone, Copy)]
struct Bin {
    /// The mean over runs of the bin's mass (geometric mean of its pair of
    /// mass bins).
    m: f64,
    /// The mean over runs of the local d_f.
    df: f64,
    /// Its standard error: the runs' sample deviation / √runs.
    se: f64,
    /// The runs that have the bin.
    runs: usize,
}

/// The local d_f of the runs `dirs` (their `fractal.csv`) per pair of
/// neighbouring factor-2 bins, by mass: row i of every run is the same
/// pair (the bins start at each run's smallest record mass, the same in
/// every run of one start), kept while the runs' masses of the row agree
/// within a factor √2 (a missing bin in one run would shift its rows by a
/// whole factor 2) and while every run has it.
fn combine(dirs: &[PathBuf]) -> Result<Vec<Bin>> {
    let tables = dirs
        .iter()
        .map(|d| read_columns(&d.join("fractal.csv"), &["m", "df"], &[]))
        .collect::<Result<Vec<_>>>()?;
    let rows = tables.iter().map(Vec::len).min().unwrap_or(0);
    let k = dirs.len() as f64;
    let mut out = Vec::new();
    for i in 0..rows {
        let (lo, hi) = tables.iter().fold((f64::INFINITY, 0.0f64), |(lo, hi), t| {
            (lo.min(t[i][0]), hi.max(t[i][0]))
        });
        if hi.is_nan() || hi > std::f64::consts::SQRT_2 * lo {
            break;
        }
        let m = tables.iter().map(|t| t[i][0]).sum::<f64>() / k;
        let df = tables.iter().map(|t| t[i][1]).sum::<f64>() / k;
        let var = tables.iter().map(|t| (t[i][1] - df).powi(2)).sum::<f64>() / (k - 1.0);
        out.push(Bin {
            m,
            df,
            se: (var / k).sqrt(),
            runs: dirs.len(),
        });
    }
    Ok(out)
}

/// The largest standard error (over runs) of a judged local d_f: a third
/// of the ±0.1 allowed, so that a pass or a fail is not the scatter's.
const TOP_SE_MAX: f64 = 0.1 / 3.0;

/// The verdicts of one α: the local d_f at the largest mass whose pair of
/// bins is well filled in every run (≥ 1000 clusters each and a local
/// d_f error ≤ 0.1: below the top of each run's default d_f window) and
/// known over the runs to [`TOP_SE_MAX`], against 1/(1 − α) (judged, ±0.1);
/// its minimum over m ≥ 10 against 2 and the largest cluster's share at
/// the last s (reported).
fn verdicts(a: f64, n: u64, dirs: &[PathBuf], bins: &[Bin]) -> Result<Vec<Verdict>> {
    const CASE: &str = "asymptote";
    let theory = smolsed_kernel::self_consistent_df(a);
    let mut top = f64::INFINITY;
    let mut shares = Vec::new();
    for d in dirs {
        let file = d.join("exponents.json");
        let e = json(&file)?;
        let hi = e["df_window"][1]
            .as_f64()
            .ok_or_else(|| usage(format!("{}: no df_window", file.display())))?;
        top = top.min(hi);
        shares.push(num(&e, "largest_fraction", &file)?);
    }
    let runs = dirs.len();
    // a run's window ends halfway (in ln m) between its last well-filled
    // bin and the next, where the local d_f of that pair sits: the pairs
    // of well-filled bins lie a factor ~2 below
    let filled: Vec<&Bin> = bins.iter().filter(|b| b.m < 0.8 * top).collect();
    let top_filled = filled
        .last()
        .ok_or_else(|| usage(format!("α = {a}: no local d_f below m = {top:.0}")))?;
    // judged at the largest such mass known well enough; reported, not
    // judged, when none is (too few runs agree)
    let known = filled.iter().rev().find(|b| b.se <= TOP_SE_MAX);
    let last = known.unwrap_or(top_filled);
    let top_v = claim(
        CASE,
        format!("alpha={a:.3}/local-df-top"),
        format!(
            "particles α = {a}, {n} rods × {runs} runs to s = {:.0}: the local d_f at m ≈ {:.3e}, the largest mass whose bins are well filled in every run (≥ 1000 clusters) and whose local d_f is known to ±{TOP_SE_MAX:.3}",
            n as f64 / RODS_PER_S,
            last.m
        ),
    )
    .reference(format!("eq. 11: 1/(1−α) = {theory:.3}"), Some(theory))
    .ours(
        format!("{:.3} ± {:.3} (SE over {} runs)", last.df, last.se, last.runs),
        last.df,
        Some(last.se),
    )
    .error(format!(
        "{:+.3} ({:.1} σ)",
        last.df - theory,
        (last.df - theory).abs() / last.se
    ))
    .tolerance("±0.1", Some(0.1));
    let top_v = match known {
        Some(_) => top_v.judged((last.df - theory).abs() <= 0.1),
        None => top_v,
    };
    let low = filled
        .iter()
        .filter(|b| b.m >= 10.0)
        .min_by(|x, y| x.df.total_cmp(&y.df))
        .copied()
        .copied()
        .unwrap_or(**last);
    let low_text = if low.m >= 10.0 {
        format!("the smallest local d_f over m ≥ 10, at m ≈ {:.3e}", low.m)
    } else {
        format!(
            "no local d_f at m ≥ 10; the judged one, at m ≈ {:.3e}",
            low.m
        )
    };
    let min_v = claim(
        CASE,
        format!("alpha={a:.3}/local-df-min"),
        format!("particles α = {a}, {n} rods × {runs}: {low_text}"),
    )
    .reference("eq. 11's lower bound 2", Some(2.0))
    .ours(
        format!("{:.3} ± {:.3}", low.df, low.se),
        low.df,
        Some(low.se),
    )
    .error(format!("{:+.3}", low.df - 2.0));
    let mean = shares.iter().sum::<f64>() / runs as f64;
    let largest_v = claim(
        CASE,
        format!("alpha={a:.3}/largest"),
        format!("particles α = {a}, {n} rods: the largest cluster's share of a run's mass at the last s, mean of {runs} runs"),
    )
    .reference("runaway: a share that does not fall with N", None)
    .ours(format!("{mean:.4}"), mean, None);
    Ok(vec![top_v, min_v, largest_v])
}

/// The d_f claims of the cases whose verdicts are in the results root
/// (`NAME/verdict.json` of this format; older ones are passed over) and
/// this case's `own`, against α, one series per
/// case (and per size for the finite-size case), with eq. 11's
/// max[2, 1/(1 − α)] (3 above ⅔) and the paper's two values (2.05 ± 0.1 at
/// α = 0.5, 2.2 ± 0.1 at 0.55): the paper's fig. 4 over 0 ≤ α ≤ 1.
fn df_against_alpha(results: &Path, res: &Path, own: &[Verdict]) -> Result<()> {
    let mut all: Vec<Verdict> = own.to_vec();
    for case in [
        "df-alpha",
        "finite-size",
        "alpha-below-half",
        "alpha-above-two-thirds",
    ] {
        let file = results.join(case).join("verdict.json");
        if file.is_file() {
            // a case's results from a build before the verdicts carried
            // their ids and numbers (a bare list), or a file that cannot be
            // read, have nothing to draw: the figure goes without them
            let read = json(&file)
                .ok()
                .and_then(|j| serde_json::from_value::<Vec<Verdict>>(j["verdicts"].clone()).ok());
            if let Some(v) = read {
                all.extend(v);
            }
        }
    }
    let mut groups: std::collections::BTreeMap<String, Vec<[f64; 3]>> = Default::default();
    for v in &all {
        let parts: Vec<&str> = v.id.split('/').collect();
        let Some(a) = parts
            .get(1)
            .and_then(|p| p.strip_prefix("alpha="))
            .and_then(|a| a.parse::<f64>().ok())
        else {
            continue;
        };
        let label = match parts[2..] {
            [] if v.case == "df-alpha" => "df-alpha (the paper's 250 000 rods)".to_string(),
            ["df"] => v.case.clone(),
            [n, "df"] if n.starts_with("n=") => format!("finite-size, {} rods", &n[2..]),
            ["local-df-top"] => "asymptote: local d_f at the largest well-filled mass".into(),
            _ => continue,
        };
        if let Some(value) = v.value {
            groups
                .entry(label)
                .or_default()
                .push([a, value, v.sigma.unwrap_or(f64::NAN)]);
        }
    }
    let mut series: Vec<Series> = groups
        .into_iter()
        .map(|(label, points)| Series::new(label, Mark::ErrorBars, points))
        .collect();
    series.push(Series::new(
        "eq. 11: max[2, 1/(1 − α)], 3 above ⅔",
        Mark::Dashed,
        (0..=100)
            .map(|k| {
                let a = k as f64 / 100.0;
                [a, smolsed_kernel::self_consistent_df(a), f64::NAN]
            })
            .collect(),
    ));
    series.push(Series::new(
        "paper (simulation)",
        Mark::ErrorBars,
        vec![[0.5, 2.05, 0.1], [0.55, 2.2, 0.1]],
    ));
    render_figure(
        Figure {
            name: "df_alpha_all".into(),
            title: "d_f against α, every case in this results root".into(),
            x_label: "α".into(),
            y_label: "d_f".into(),
            log_x: false,
            log_y: false,
            series,
        },
        &res.join("figures"),
    )?;
    Ok(())
}
