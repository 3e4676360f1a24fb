//! `smolsed mc`: the Marcus–Lushnikov Monte Carlo of the same kernel.

use crate::config::{CommonConfig, RunArgs};
use crate::output::{check_out_dir, prepare_run_dir, write_atomic, write_ensemble_tables};
use crate::usage;
use serde_json::json;
use smolsed_kernel::{Kernel, MassGrid, Outputs};
use smolsed_mc::{EnsembleOptions, McError, StopReason, run_ensemble};
use std::sync::Arc;

/// Default initial clusters per run.
pub const DEFAULT_PARTICLES: usize = 100_000;
/// Largest ensemble: memory grows with particles × runs in flight.
pub const MAX_PARTICLES: usize = 100_000_000;
/// Largest number of runs of an ensemble.
pub const MAX_RUNS: usize = 10_000;
/// Default independent runs.
pub const DEFAULT_RUNS: usize = 8;
/// Default seed (recorded in run.json).
pub const DEFAULT_SEED: u64 = 20040821;
/// A run stops when fewer clusters remain: below this the statistics of
/// one run are too poor for the moments and the binned distribution.
pub const MIN_CLUSTERS: usize = 100;

/// A Monte Carlo ensemble's flags, validated.
pub struct McPlan {
    cfg: CommonConfig,
    particles: usize,
    runs: usize,
    seed: u64,
    components: Vec<(u64, f64)>,
    total_mass: f64,
}

/// Validates the flags of `smolsed mc` (and of every MC point of a scan)
/// without running anything.
pub fn plan(args: RunArgs) -> anyhow::Result<McPlan> {
    let args = args.merge_config_file()?;
    let ode_only = [
        ("--method", args.method.is_some()),
        ("--scheme", args.scheme.is_some()),
        ("--rtol", args.rtol.is_some()),
        ("--atol", args.atol.is_some()),
        ("--max-mass", args.max_mass.is_some()),
    ];
    if let Some((flag, _)) = ode_only.iter().find(|f| f.1) {
        return Err(usage(format!("{flag} does not apply to smolsed mc")));
    }
    let cfg = CommonConfig::resolve(&args)?;
    let particles = args.particles.unwrap_or(DEFAULT_PARTICLES);
    let runs = args.runs.unwrap_or(DEFAULT_RUNS);
    if !(2..=MAX_PARTICLES).contains(&particles) {
        return Err(usage(format!(
            "--particles must be between 2 and {MAX_PARTICLES}, got {particles}"
        )));
    }
    if !(1..=MAX_RUNS).contains(&runs) {
        return Err(usage(format!(
            "--runs must be between 1 and {MAX_RUNS}, got {runs}"
        )));
    }
    let components: Vec<(u64, f64)> = cfg
        .init
        .components()
        .iter()
        .map(|&(m, f)| (m as u64, f))
        .collect();
    let mean_mass: f64 = components.iter().map(|&(m, f)| m as f64 * f).sum();
    let total_mass = particles as f64 * mean_mass;
    if let Outputs::SValues(s) = &cfg.outputs {
        let last = *s.last().unwrap();
        if last >= total_mass {
            return Err(usage(format!(
                "s-value {last} cannot be reached with {particles} particles: s cannot exceed the total mass {total_mass}"
            )));
        }
    }
    Ok(McPlan {
        cfg,
        particles,
        runs,
        seed: args.seed.unwrap_or(DEFAULT_SEED),
        components,
        total_mass,
    })
}

/// Runs the Monte Carlo for `args` and writes the run directory.
pub fn mc(args: RunArgs) -> anyhow::Result<()> {
    let command_line: Vec<String> = std::env::args().collect();
    let McPlan {
        cfg,
        particles,
        runs,
        seed,
        components,
        total_mass,
    } = plan(args)?;
    check_out_dir(cfg.out.as_deref(), cfg.force)?;
    let options = EnsembleOptions {
        particles,
        runs,
        seed,
        n0: cfg.n0,
        min_clusters: MIN_CLUSTERS,
    };
    let grid = MassGrid::new(cfg.grid, total_mass).map_err(|e| usage(e.to_string()))?;
    let kernel: Arc<dyn Kernel> = Arc::new(cfg.kernel);

    let bar = crate::output::spinner();
    let started = std::time::Instant::now();
    let progress = |r: usize, p: &smolsed_mc::Process| {
        if started.elapsed().as_secs_f64() > 1.0 {
            bar.set_message(format!(
                "run {r}: t = {:.4}  s = {:.4e}  clusters = {}",
                p.t(),
                p.s(),
                p.clusters()
            ));
            bar.tick();
        }
    };
    let ensemble = run_ensemble(
        kernel,
        &components,
        &cfg.outputs,
        &grid,
        &options,
        &progress,
    );
    bar.finish_and_clear();
    let ensemble = ensemble.map_err(|e| match e {
        McError::Invalid(m) => usage(m),
        other => anyhow::Error::new(other).context("the Monte Carlo failed"),
    })?;
    let requested = match &cfg.outputs {
        Outputs::Times(v) | Outputs::SValues(v) => v.len(),
    };
    let message = match ensemble.stop_reason {
        StopReason::TooFewClusters => Some(format!(
            "stopped after {} of {requested} outputs: a run fell below {MIN_CLUSTERS} clusters (use more --particles)",
            ensemble.outputs.len()
        )),
        StopReason::NoEvolution => Some(format!(
            "stopped after {} of {requested} outputs: no pair can merge any more",
            ensemble.outputs.len()
        )),
        _ => None,
    };
    if let Some(m) = &message {
        eprintln!("warning: {m}");
    }
    if ensemble.outputs.is_empty() {
        return Err(usage(
            message.unwrap_or_else(|| "no output was reached".into()),
        ));
    }

    let dir = prepare_run_dir(cfg.out.as_deref(), cfg.force)?;
    write_ensemble_tables(&dir, &grid, &ensemble.outputs)?;
    let c = ensemble.counters;
    let meta = crate::output::run_metadata(
        "mc",
        &command_line,
        json!({
            "parameters": {
                "kernel": cfg.kernel,
                "init": cfg.init,
                "n0": cfg.n0,
                "grid": cfg.grid,
                "outputs": cfg.outputs,
                "particles": particles,
                "runs": runs,
                "seed": options.seed,
                "min_clusters": MIN_CLUSTERS,
                "volume": particles as f64 / cfg.n0,
            },
            "kernel": { "name": cfg.kernel.name(), "lambda": cfg.kernel.homogeneity(), "nu": cfg.kernel.nu() },
            "counters": {
                "events": c.events,
                "proposals": c.proposals,
                "acceptance_ratio": c.events as f64 / c.proposals.max(1) as f64,
                "wall_seconds": ensemble.wall_seconds,
                "events_per_second": c.events as f64 / ensemble.wall_seconds,
            },
            "stop_reason": ensemble.stop_reason,
            "outputs": ensemble.outputs.len(),
            "message": message,
        }),
    );
    write_atomic(&dir, "run.json", |w| {
        serde_json::to_writer_pretty(&mut *w, &meta)?;
        writeln!(w)?;
        Ok(())
    })?;
    println!(
        "smolsed mc: {}, {:?} start, {particles} particles × {runs} runs, seed {}",
        cfg.kernel.name(),
        cfg.init,
        options.seed
    );
    println!("{:>14} {:>22} {:>22}", "t", "s", "M0");
    for o in &ensemble.outputs {
        println!(
            "{:>14.6} {:>14.6} ± {:<7.1e} {:>12.6e} ± {:<7.1e}",
            o.t.0, o.s.0, o.s.1, o.moments[0].0, o.moments[0].1
        );
    }
    println!(
        "{} events, {} proposals ({:.1}% accepted), {:.2} s, {:.3e} events/s",
        c.events,
        c.proposals,
        100.0 * c.events as f64 / c.proposals.max(1) as f64,
        ensemble.wall_seconds,
        c.events as f64 / ensemble.wall_seconds
    );
    println!("files written to {}", dir.display());
    Ok(())
}
