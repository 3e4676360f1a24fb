//! The Marcus–Lushnikov Monte Carlo from a validated problem to a run in
//! memory.

use crate::error::{Result, StudyError, usage};
use crate::problem::{MIN_CLUSTERS, McProblem};
use crate::run_dir::{
    DistributionTable, EngineMeta, KernelInfo, McCounters, McMeta, MomentErrors, Moments, RunData,
    RunMeta,
};
use smolsed_kernel::{Kernel, MassGrid, Outputs};
use smolsed_mc::{EnsembleOptions, McError, OutputStats, StopReason, run_ensemble};
use std::sync::Arc;

/// Runs the ensemble of `problem` in parallel (the results do not depend on
/// the number of threads). `progress(run, process)` is called now and then
/// from the runs' threads. An ensemble that stops before its last output
/// (too few clusters, nothing left to merge) is returned with the outputs
/// it reached and the reason in `run.json`'s `message`; one that reached
/// none is refused.
pub fn run_mc(
    problem: &McProblem,
    command_line: Vec<String>,
    progress: &(dyn Fn(usize, &smolsed_mc::Process) + Sync),
) -> Result<RunData> {
    let setup = &problem.setup;
    let options = EnsembleOptions {
        particles: problem.particles,
        runs: problem.runs,
        seed: problem.seed,
        n0: setup.n0,
        min_clusters: problem.min_clusters,
        gel_check: false,
    };
    let grid = MassGrid::new(setup.grid, problem.total_mass())?;
    let kernel: Arc<dyn Kernel> = setup.kernel.implementation()?;
    // a user's kernel is checked for a gel as the built-ins are refused
    // past theirs (the product kernel's t = 1/n0) before they start
    let options = EnsembleOptions {
        gel_check: matches!(setup.kernel, crate::run_dir::KernelChoice::User(_))
            && smolsed_mc::sampled_degree(kernel.as_ref()).is_some_and(|d| d > 1.0 + 1e-9),
        ..options
    };
    let ensemble = run_ensemble(
        kernel,
        &problem.components(),
        &setup.outputs,
        &grid,
        &options,
        progress,
    )
    .map_err(|e| match e {
        McError::Invalid(m) => usage(m),
        other => StudyError::Numerical(format!("the Monte Carlo failed: {other}")),
    })?;
    let requested = match &setup.outputs {
        Outputs::Times(v) | Outputs::SValues(v) => v.len(),
    };
    let message = match ensemble.stop_reason {
        StopReason::TooFewClusters => Some(format!(
            "stopped after {} of {requested} outputs: a run fell below {MIN_CLUSTERS} clusters (start with more particles)",
            ensemble.outputs.len()
        )),
        StopReason::NoEvolution => Some(format!(
            "stopped after {} of {requested} outputs: no pair can merge any more",
            ensemble.outputs.len()
        )),
        _ => None,
    };
    if ensemble.outputs.is_empty() {
        return Err(usage(
            message.unwrap_or_else(|| "no output was reached".into()),
        ));
    }
    let (moments, distribution) = ensemble_tables(&grid, &ensemble.outputs);
    let c = ensemble.counters;
    let meta = McMeta {
        parameters: problem.clone(),
        kernel: KernelInfo::of(&setup.kernel),
        counters: McCounters {
            events: c.events,
            proposals: c.proposals,
            acceptance_ratio: c.events as f64 / c.proposals.max(1) as f64,
            wall_seconds: ensemble.wall_seconds,
            events_per_second: c.events as f64 / ensemble.wall_seconds,
        },
        stop_reason: ensemble.stop_reason,
        outputs: ensemble.outputs.len(),
        message,
        warnings: problem.warnings(),
        units: problem.setup.cloud.as_ref().map(|c| c.units),
    };
    let mut data = RunData {
        meta: RunMeta::new(command_line, EngineMeta::Mc(meta)),
        moments,
        distribution,
        particles: None,
        extra: Default::default(),
    };
    crate::physical::add_kernel_run_tables(&mut data, &problem.setup)?;
    Ok(data)
}

/// The tables of an ensemble of stochastic runs (MC or particles): means
/// over runs and their standard errors, the distribution on `grid`.
pub fn ensemble_tables(grid: &MassGrid, outputs: &[OutputStats]) -> (Moments, DistributionTable) {
    let mut m = Moments {
        se: Some(MomentErrors::default()),
        ..Default::default()
    };
    let mut d = DistributionTable {
        count_se: Some(Vec::new()),
        ..Default::default()
    };
    for o in outputs {
        let [m0, m1, m2] = o.moments;
        m.t.push(o.t.0);
        m.m0.push(m0.0);
        m.m1.push(m1.0);
        m.m2.push(m2.0);
        m.s.push(o.s.0);
        if let Some(se) = m.se.as_mut() {
            se.m0.push(m0.1);
            se.m1.push(m1.1);
            se.m2.push(m2.1);
            se.s.push(o.s.1);
            se.t.push(o.t.1);
        }
        for (b, (bin, &(c, se))) in grid.bins().iter().zip(&o.counts).enumerate() {
            d.push(o.t.0, b, bin, c);
            if let Some(v) = d.count_se.as_mut() {
                v.push(se);
            }
        }
    }
    (m, d)
}
