//! `smolsed run`: the mean-field engine end to end.

use crate::config::{RunArgs, RunConfig};
use crate::output::{check_out_dir, prepare_run_dir, write_atomic};
use serde_json::json;
use smolsed_kernel::Kernel;
use smolsed_ode::{Solution, solve_from_init};
use std::io::Write;
use std::sync::Arc;

/// Moments of one snapshot: time, `[M0, M1, M2, M3]` and the mass formed past the top.
pub struct MomentRow {
    pub t: f64,
    pub m: [f64; 4],
    pub lost_mass: f64,
}

/// Runs the rate equations for `args` and writes the run directory.
pub fn run(args: RunArgs) -> anyhow::Result<()> {
    let command_line: Vec<String> = std::env::args().collect();
    let cfg = RunConfig::resolve(args)?;
    let warnings = physics_warnings(&cfg);
    for w in &warnings {
        eprintln!("warning: {w}");
    }
    check_out_dir(cfg.out.as_deref(), cfg.force)?;

    let kernel: Arc<dyn Kernel> = Arc::new(cfg.kernel);
    let bar = crate::output::spinner();
    let mut last_tick = std::time::Instant::now();
    let solution = solve_from_init(
        cfg.grid,
        kernel,
        cfg.scheme,
        cfg.init,
        cfg.n0,
        &cfg.outputs,
        &cfg.solver,
        |t, s| {
            if last_tick.elapsed().as_millis() > 100 {
                bar.set_message(format!("t = {t:.4}  s = {s:.4e}"));
                bar.tick();
                last_tick = std::time::Instant::now();
            }
        },
    );
    bar.finish_and_clear();
    let solution = match solution {
        Ok(s) => s,
        // what the user asked for cannot be done: a usage error
        Err(
            e @ (smolsed_ode::OdeError::InvalidOption(_)
            | smolsed_ode::OdeError::NoEvolution { .. }),
        ) => return Err(crate::usage(e.to_string())),
        Err(e) => return Err(anyhow::Error::new(e).context("the solver failed")),
    };

    // the directory is made only now, so a failed run leaves nothing behind
    let dir = prepare_run_dir(cfg.out.as_deref(), cfg.force)?;
    let rows = moment_rows(&solution);
    write_atomic(&dir, "moments.csv", |w| write_moments(w, &rows))?;
    write_atomic(&dir, "distribution.csv", |w| {
        write_distribution(w, &solution)
    })?;
    let meta = ode_metadata(&cfg, &solution, &rows, &warnings, &command_line);
    write_atomic(&dir, "run.json", |w| {
        serde_json::to_writer_pretty(&mut *w, &meta)?;
        writeln!(w)?;
        Ok(())
    })?;
    print_summary(&dir, &cfg, &solution, &rows);
    Ok(())
}

/// Physics caveats that make numbers grid-dependent (DESIGN.md: with ν > 1
/// the mean-field equations gel instantly).
fn physics_warnings(cfg: &RunConfig) -> Vec<String> {
    let mut w = Vec::new();
    if let smolsed_kernel::BuiltinKernel::Diffsed { alpha, df } = cfg.kernel {
        let nu = cfg.kernel.nu();
        if nu > 1.0 {
            w.push(format!(
                "nu = max(alpha + 1/d_f, 2/d_f) = {nu:.4} > 1 for alpha = {alpha}, d_f = {df:.4}: \
                 the mean-field equations gel instantly (Van Dongen 1987), results depend on the largest mass and are not converged"
            ));
        }
        if cfg.kernel.homogeneity() > 1.0 {
            w.push(format!(
                "lambda = alpha + 1/d_f = {:.4} > 1: a gelling kernel",
                cfg.kernel.homogeneity()
            ));
        }
    }
    w
}

fn moment_rows(sol: &Solution) -> Vec<MomentRow> {
    sol.snapshots
        .iter()
        .map(|snap| {
            let u = sol.state_on_final_grid(snap);
            let m = sol.system.moments012(&u);
            let m3 = sol.system.moment(&u, 3.0);
            MomentRow {
                t: snap.t,
                m: [m[0], m[1], m[2], m3],
                lost_mass: sol.system.lost(&u).1,
            }
        })
        .collect()
}

fn write_moments(w: &mut dyn Write, rows: &[MomentRow]) -> anyhow::Result<()> {
    writeln!(w, "t,m0,m1,m2,s,m3,lost_mass")?;
    for r in rows {
        writeln!(
            w,
            "{:.12e},{:.12e},{:.12e},{:.12e},{:.12e},{:.12e},{:.6e}",
            r.t,
            r.m[0],
            r.m[1],
            r.m[2],
            r.m[2] / r.m[1],
            r.m[3],
            r.lost_mass
        )?;
    }
    Ok(())
}

fn write_distribution(w: &mut dyn Write, sol: &Solution) -> anyhow::Result<()> {
    writeln!(w, "t,bin,m_lo,m_hi,m,count,density,mean_mass")?;
    let bins = sol.system.grid().bins();
    for snap in &sol.snapshots {
        for (b, bin) in bins.iter().enumerate().take(snap.n_bins) {
            let n = snap.state[2 * b];
            let s = snap.state[2 * b + 1];
            let mean = if n > 0.0 {
                bin.pivot + 0.5 * bin.width() * s / n
            } else {
                bin.pivot
            };
            writeln!(
                w,
                "{:.12e},{},{:.12e},{:.12e},{:.12e},{:.12e},{:.12e},{:.12e}",
                snap.t,
                b,
                bin.lo,
                bin.hi,
                bin.pivot,
                n,
                n / bin.width(),
                mean
            )?;
        }
    }
    Ok(())
}

fn ode_metadata(
    cfg: &RunConfig,
    sol: &Solution,
    rows: &[MomentRow],
    warnings: &[String],
    command_line: &[String],
) -> serde_json::Value {
    let final_state = sol.snapshots.last().map(|s| sol.state_on_final_grid(s));
    let (lost_n, lost_m) = final_state
        .as_ref()
        .map_or((0.0, 0.0), |u| sol.system.lost(u));
    let mass0 = rows.first().map_or(f64::NAN, |r| r.m[1] + r.lost_mass);
    let grid = sol.system.grid();
    crate::output::run_metadata(
        "ode",
        command_line,
        json!({
            "parameters": cfg,
            "kernel": {
                "name": cfg.kernel.name(),
                "lambda": cfg.kernel.homogeneity(),
                "nu": cfg.kernel.nu(),
            },
            "grid": {
                "exact_below": grid.spec().exact_below,
                "bins_per_decade": grid.spec().bins_per_decade,
                "max_mass": grid.spec().max_mass,
                "capped": grid.is_capped(),
                "final_bins": grid.len(),
                "top": grid.top(),
                "unknowns": sol.system.dim(),
                "cell_pairs": sol.system.n_pairs(),
            },
            "solver": {
                "method": cfg.solver.method.name(),
                "scheme": cfg.scheme,
                "rtol": cfg.solver.rtol,
                "atol": cfg.solver.atol,
                "stats": sol.stats,
            },
            "stop_reason": sol.stop_reason,
            "outputs": rows.len(),
            "conservation": {
                "max_relative_mass_drift": sol.max_mass_drift,
                "mass_past_top": lost_m,
                "number_past_top": lost_n,
                "mass_past_top_fraction": if mass0 > 0.0 { lost_m / mass0 } else { 0.0 },
            },
            "warnings": warnings,
        }),
    )
}

fn print_summary(dir: &std::path::Path, cfg: &RunConfig, sol: &Solution, rows: &[MomentRow]) {
    let kernel = match cfg.kernel {
        smolsed_kernel::BuiltinKernel::Diffsed { alpha, df } => {
            format!("diffsed (alpha = {alpha}, d_f = {df:.4})")
        }
        k => k.name().to_string(),
    };
    println!(
        "smolsed run: {kernel}, {:?} start, n0 = {}",
        cfg.init, cfg.n0
    );
    println!(
        "grid: {} exact bins + {} per decade, {} bins at the end (top {:.3e})",
        cfg.grid.exact_below,
        cfg.grid.bins_per_decade,
        sol.system.n_bins(),
        sol.system.grid().top()
    );
    println!("{:>14} {:>14} {:>14} {:>14}", "t", "s", "M0", "M2");
    for r in rows {
        println!(
            "{:>14.6} {:>14.6} {:>14.6e} {:>14.6e}",
            r.t,
            r.m[2] / r.m[1],
            r.m[0],
            r.m[2]
        );
    }
    let st = &sol.stats;
    println!(
        "{}: {} steps ({} rejected), {} RHS, {} Jacobians, {} LU; {:.3} s ({:.3} s tables); mass drift {:.1e}",
        cfg.solver.method.name(),
        st.steps,
        st.rejected_steps,
        st.rhs_evals,
        st.jacobian_evals,
        st.lu_factorisations,
        st.wall_seconds,
        st.table_seconds,
        sol.max_mass_drift
    );
    println!("files written to {}", dir.display());
}
