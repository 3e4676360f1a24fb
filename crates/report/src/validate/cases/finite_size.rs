use crate::validate::prelude::*;

/// The sizes of the finite-size study and the runs of each: at least 10⁶
/// rods per size and four runs, for the run bootstrap that places the d_f
/// window (`smolsed_analysis::BOOTSTRAP_MIN_RUNS`).
pub(crate) fn finite_sizes(quick: bool) -> Vec<(u64, i64)> {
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
pub(crate) fn finite_size(ctx: &Ctx, res: &Path) -> Result<Vec<Verdict>> {
    let all = [0.55, 0.6, 0.65];
    let mut out = Vec::new();
    let mut points: Vec<(f64, u64, PathBuf)> = Vec::new();
    for (n, runs) in finite_sizes(ctx.quick) {
        let dir = size_scan(ctx, &all, n, runs)?;
        for a in all {
            points.push((a, n, dir.join(format!("alpha-{a:.3}-n{n}"))));
        }
    }
    for a in all {
        let mine: Vec<&(f64, u64, PathBuf)> = points.iter().filter(|p| p.0 == a).collect();
        for (_, n, dir) in &mine {
            out.extend(size_verdicts(a, *n, dir)?);
        }
        let runs: Vec<(String, PathBuf)> = mine
            .iter()
            .map(|(_, n, d)| (format!("{n} rods"), d.clone()))
            .collect();
        equal_terms_into(&runs, res, &format!("_alpha_{a:.2}"))?;
    }
    Ok(out)
}

/// The scan of one size `n` (× `runs`) over `alphas`, to s = n / 625 at
/// s_last × (1/20, 1/8, 3/8, 1); its directory.
pub(crate) fn size_scan(ctx: &Ctx, alphas: &[f64], n: u64, runs: i64) -> Result<PathBuf> {
    let s_last = n as f64 / RODS_PER_S;
    let s_values: Vec<f64> = [0.05, 0.125, 0.375, 1.0]
        .iter()
        .map(|f| f * s_last)
        .filter(|&s| s >= 2.0)
        .collect();
    let scan = Scan::new(
        Engine::Particles,
        Axes {
            alpha: alphas.to_vec(),
            monomers: Some(vec![n]),
            ..Default::default()
        },
        RunOptions {
            runs: Some(runs),
            s_values: Some(s_values),
            ..Default::default()
        },
        Windows::default(),
        None,
    )?;
    let dir = ctx.work_dir(&format!("finite-size/n{n}"));
    std::fs::create_dir_all(&ctx.work).io(|| format!("cannot create {}", ctx.work.display()))?;
    scan_into(&scan, &dir)?;
    Ok(dir)
}

/// d_f at the large-mass end of one point against max[2, 1/(1 − α)] (its
/// error the bootstrap and the window shift together), and the largest
/// cluster's share, reported.
fn size_verdicts(a: f64, n: u64, dir: &Path) -> Result<[Verdict; 2]> {
    let theory = smolsed_kernel::self_consistent_df(a);
    let file = dir.join("exponents.json");
    let e = json(&file)?;
    let (df, err) = measured(dir, "df")?;
    let sys = num(&e, "df_sys", &file)?;
    let w = &e["df_window"];
    let total = err.hypot(sys);
    let df_v = claim(
        "finite-size",
        format!("alpha={a:.3}/n={n}/df"),
        format!(
            "particles α = {a}, {n} rods × {}: d_f over m ∈ [{:.0}, {:.0}] (large-mass end)",
            e["df_runs"].as_u64().unwrap_or(0),
            w[0].as_f64().unwrap_or(f64::NAN),
            w[1].as_f64().unwrap_or(f64::NAN)
        ),
    )
    .reference(
        format!("theory max[2, 1/(1−α)] = {theory:.3}"),
        Some(theory),
    )
    .ours(
        format!("{df:.3} ± {err:.3} (bootstrap) ± {sys:.3} (window)"),
        df,
        Some(total),
    )
    .error(format!(
        "{:+.3} ({:.1} σ)",
        df - theory,
        (df - theory).abs() / total
    ))
    .tolerance("±0.1", Some(0.1))
    .judged((df - theory).abs() <= 0.1);
    let largest = num(&e, "largest_fraction", &file)?;
    let largest_v = claim(
        "finite-size",
        format!("alpha={a:.3}/n={n}/largest"),
        format!(
            "particles α = {a}, {n} rods: the largest cluster's share of a run's mass at the last s"
        ),
    )
    .reference("runaway: → 1", Some(1.0))
    .ours(format!("{largest:.4}"), largest, None);
    Ok([df_v, largest_v])
}
