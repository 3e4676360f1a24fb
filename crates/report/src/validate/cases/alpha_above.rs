use crate::validate::prelude::*;

/// The α above ⅔ run with rods; at α = 1 rods of any length fall at one
/// speed, so the mixed monomer (rods of length 1, rosettes of arm ⅔) is
/// run there.
const ROD_ALPHAS: [f64; 3] = [0.7, 0.8, 0.9];

/// The runs of every point: quick 30 000 rods × 2 to s = 100 (seconds);
/// full 250 000 × 4 to s = 1600 (the four runs the bootstrap of d_f needs).
fn options(quick: bool, monomer: &str) -> RunOptions {
    regime_options(quick, 250_000, monomer)
}

/// The runs of every point of a regime case: quick 30 000 rods × 2 to
/// s = 100; full `full_monomers` × 4 to s = 1600.
pub(crate) fn regime_options(quick: bool, full_monomers: i64, monomer: &str) -> RunOptions {
    let (monomers, runs, s_values) = if quick {
        (30_000, 2, vec![20.0, 50.0, 100.0])
    } else {
        (full_monomers, 4, vec![20.0, 50.0, 150.0, 400.0, 1600.0])
    };
    RunOptions {
        monomers: Some(monomers),
        runs: Some(runs),
        s_values: Some(s_values),
        monomer: Some(monomer.into()),
        ..Default::default()
    }
}

/// The regime the paper did not simulate, α > ⅔ (where the theory has
/// d_f = 3 and ν = α + ⅓ > 1): rods at α = 0.7, 0.8, 0.9 and the mixed
/// monomer at α = 1; d_f at the large-mass end against 3, and the largest
/// cluster's share of a run's mass at the last s (a runaway would take a
/// share that does not fall with the system's size), reported.
pub(crate) fn alpha_above_two_thirds(ctx: &Ctx, res: &Path) -> Result<Vec<Verdict>> {
    const CASE: &str = "alpha-above-two-thirds";
    let rods = regime_scan(ctx, CASE, &ROD_ALPHAS, options(ctx.quick, "rods"))?;
    let mixed = regime_scan(ctx, CASE, &[1.0], options(ctx.quick, "mixed"))?;
    let mut points: Vec<(f64, &str, PathBuf)> = ROD_ALPHAS
        .iter()
        .map(|&a| (a, "rods", rods.join(format!("alpha-{a:.3}"))))
        .collect();
    points.push((1.0, "mixed", mixed.join("alpha-1.000")));
    let mut out = Vec::new();
    for (a, monomer, dir) in &points {
        let theory = format!(
            "theory (α > ⅔): d_f = {:.0}",
            smolsed_kernel::self_consistent_df(*a)
        );
        out.extend(regime_verdicts(CASE, *a, monomer, dir, &theory)?);
        plot(dir, &[])?;
        keep_figure_as(dir, "local_df", res, &format!("local_df_alpha_{a:.2}"))?;
    }
    out.push(no_runaway(ctx)?);
    Ok(out)
}

/// The α of the size comparison, and its two sizes (rods, the larger 16×
/// the smaller, four runs each for the standard errors of the shares; the
/// s-values of [`options`]).
const SIZE_ALPHA: f64 = 0.8;
fn sizes(quick: bool) -> [u64; 2] {
    if quick {
        [15_000, 240_000]
    } else {
        [62_500, 1_000_000]
    }
}

/// No runaway at α = 0.8: at the same s a runaway cluster holds a share
/// of the mass that does not fall with the system's size, while in a
/// scaling distribution the largest mass is set by s, so its share falls
/// as 1/N (up to the logarithm of the tail's extreme). Judged: the share
/// at 16N is below the share at N by more than three standard errors
/// (their runs' scatter), reported with the ratio (1/16 without the
/// logarithm, 1 for a runaway).
fn no_runaway(ctx: &Ctx) -> Result<Verdict> {
    let [small, big] = sizes(ctx.quick);
    let scan = Scan::new(
        Engine::Particles,
        Axes {
            alpha: vec![SIZE_ALPHA],
            monomers: Some(vec![small, big]),
            ..Default::default()
        },
        RunOptions {
            runs: Some(4),
            ..options(ctx.quick, "rods")
        },
        Windows::default(),
        None,
    )?;
    let dir = ctx.work_dir("alpha-above-two-thirds/sizes");
    std::fs::create_dir_all(&ctx.work).io(|| format!("cannot create {}", ctx.work.display()))?;
    scan_into(&scan, &dir)?;
    let share = |n: u64| -> Result<(f64, f64, f64)> {
        let d = dir.join(format!("alpha-{SIZE_ALPHA:.3}-n{n}"));
        let rows = read_columns(
            &d.join("largest.csv"),
            &["s", "largest_fraction", "largest_fraction_se"],
            &[],
        )?;
        let last = rows
            .last()
            .ok_or_else(|| usage(format!("{}: no rows in largest.csv", d.display())))?;
        Ok((last[0], last[1], last[2]))
    };
    let ((s_a, a, sa), (s_b, b, sb)) = (share(small)?, share(big)?);
    let sigma = sa.hypot(sb);
    Ok(claim(
        "alpha-above-two-thirds",
        format!("alpha={SIZE_ALPHA:.3}/no-runaway"),
        format!(
            "particles α = {SIZE_ALPHA}: the largest cluster's share at s ≈ {s_a:.0} falls from {small} to {big} rods (s = {s_b:.0}); ratio {:.3}",
            b / a
        ),
    )
    .reference("runaway: the same share at every N", Some(a))
    .ours(format!("{b:.4} against {a:.4} ± {sigma:.4}"), b, Some(sigma))
    .error(format!("{:+.4} ({:.1} σ)", b - a, (b - a).abs() / sigma))
    .tolerance("below by > 3σ", Some(3.0 * sigma))
    .judged(a - b > 3.0 * sigma))
}

/// The scan over `alphas` with `options` (whose monomer names the scan's
/// directory under the case's); its directory.
pub(crate) fn regime_scan(
    ctx: &Ctx,
    case: &str,
    alphas: &[f64],
    options: RunOptions,
) -> Result<PathBuf> {
    let monomer = options.monomer.clone().unwrap_or_else(|| "rods".into());
    let scan = Scan::new(
        Engine::Particles,
        Axes::alpha(alphas.to_vec()),
        options,
        Windows::default(),
        None,
    )?;
    let dir = ctx.work_dir(&format!("{case}/{monomer}"));
    std::fs::create_dir_all(&ctx.work).io(|| format!("cannot create {}", ctx.work.display()))?;
    scan_into(&scan, &dir)?;
    Ok(dir)
}

/// d_f at the large-mass end of one point of `case` against eq. 11's
/// max[2, 1/(1 − α)] (its error the bootstrap, or the residuals with fewer
/// than four runs, and the window shift together; `reference` the text the
/// table shows), and the largest cluster's share, reported.
pub(crate) fn regime_verdicts(
    case: &str,
    a: f64,
    monomer: &str,
    dir: &Path,
    reference: &str,
) -> Result<[Verdict; 2]> {
    let theory = smolsed_kernel::self_consistent_df(a);
    let file = dir.join("exponents.json");
    let e = json(&file)?;
    let (df, err) = measured(dir, "df")?;
    let sys = num(&e, "df_sys", &file)?;
    let w = &e["df_window"];
    let total = err.hypot(sys);
    let s = num(&e, "s", &file)?;
    let df_v = claim(
        case,
        format!("alpha={a:.3}/df"),
        format!(
            "particles ({monomer}) α = {a}, {} runs to s = {s:.0}: d_f over m ∈ [{:.0}, {:.0}] (large-mass end)",
            e["df_runs"].as_u64().unwrap_or(0),
            w[0].as_f64().unwrap_or(f64::NAN),
            w[1].as_f64().unwrap_or(f64::NAN)
        ),
    )
    .reference(reference, Some(theory))
    .ours(
        format!("{df:.3} ± {err:.3} (fit) ± {sys:.3} (window)"),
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
        case,
        format!("alpha={a:.3}/largest"),
        format!(
            "particles ({monomer}) α = {a}: the largest cluster's share of a run's mass at s = {s:.0}"
        ),
    )
    .reference("runaway: a share that does not fall with N", None)
    .ours(format!("{largest:.4}"), largest, None);
    Ok([df_v, largest_v])
}
