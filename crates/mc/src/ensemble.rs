//! Independent runs in parallel and their ensemble statistics.

use crate::{Counters, McError, Process, RunOutput};
use rand::SeedableRng;
use rand_xoshiro::Xoshiro256PlusPlus;
use rayon::prelude::*;
use smolsed_kernel::{Kernel, MassGrid, Outputs};
use std::sync::Arc;

/// Why a run ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum StopReason {
    /// The last output time was reached.
    ReachedTime,
    /// The last s-value was reached.
    ReachedS,
    /// Fewer clusters remained than the statistics need.
    TooFewClusters,
    /// No pair can merge any more (the kernel vanishes on the state).
    NoEvolution,
}

/// Settings of an ensemble.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct EnsembleOptions {
    /// Initial clusters per run, N.
    pub particles: usize,
    /// Independent runs, R.
    pub runs: usize,
    /// Seed; run r uses the stream of `seed` advanced by r xoshiro jumps.
    pub seed: u64,
    /// Total initial number per unit volume; V = N/n0.
    pub n0: f64,
    /// A run stops when fewer clusters remain.
    pub min_clusters: usize,
}

/// Mean and standard error over the runs at one output.
#[derive(Debug, Clone, PartialEq)]
pub struct OutputStats {
    /// Mean time and its standard error.
    pub t: (f64, f64),
    /// `[M0, M1, M2]` means and standard errors.
    pub moments: [(f64, f64); 3],
    /// `s = M2/M1` mean and standard error over runs.
    pub s: (f64, f64),
    /// Per-bin counts per unit volume: mean and standard error.
    pub counts: Vec<(f64, f64)>,
}

/// A finished ensemble.
#[derive(Debug, Clone)]
pub struct Ensemble {
    /// Outputs reached by every run.
    pub outputs: Vec<OutputStats>,
    /// Why the runs ended (the earliest-ending run's reason).
    pub stop_reason: StopReason,
    /// Counters summed over runs.
    pub counters: Counters,
    /// Wall time in seconds.
    pub wall_seconds: f64,
}

/// One run's outputs, why it ended, and its counters.
type RunResult = (Vec<RunOutput>, StopReason, Counters);

fn mean_se(values: impl Iterator<Item = f64> + Clone) -> (f64, f64) {
    let n = values.clone().count() as f64;
    let mean = values.clone().sum::<f64>() / n;
    if n < 2.0 {
        return (mean, f64::NAN);
    }
    let var = values.map(|v| (v - mean).powi(2)).sum::<f64>() / (n - 1.0);
    (mean, (var / n).sqrt())
}

/// Mean and standard error over runs of every output that all runs
/// reached (any engine's runs: times, moments, s and binned counts).
pub fn summarise(runs: &[Vec<RunOutput>]) -> Vec<OutputStats> {
    let reached = runs.iter().map(|r| r.len()).min().unwrap_or(0);
    (0..reached)
        .map(|k| {
            let at = |f: &dyn Fn(&RunOutput) -> f64| mean_se(runs.iter().map(move |r| f(&r[k])));
            let nbins = runs[0][k].counts.len();
            OutputStats {
                t: at(&|o| o.t),
                moments: [
                    at(&|o| o.moments[0]),
                    at(&|o| o.moments[1]),
                    at(&|o| o.moments[2]),
                ],
                s: at(&|o| o.moments[2] / o.moments[1]),
                counts: (0..nbins)
                    .map(|b| mean_se(runs.iter().map(move |r| r[k].counts[b])))
                    .collect(),
            }
        })
        .collect()
}

/// Runs `options.runs` independent systems of `options.particles` clusters
/// with initial masses drawn as `components` (mass, number fraction) in
/// parallel; the results do not depend on the number of threads.
pub fn run_ensemble(
    kernel: Arc<dyn Kernel>,
    components: &[(u64, f64)],
    outputs: &Outputs,
    grid: &MassGrid,
    options: &EnsembleOptions,
    progress: &(dyn Fn(usize, &Process) + Sync),
) -> Result<Ensemble, McError> {
    if options.particles < 2 {
        return Err(McError::Invalid(format!(
            "particles must be at least 2, got {}",
            options.particles
        )));
    }
    if options.runs < 1 {
        return Err(McError::Invalid("runs must be at least 1".into()));
    }
    let start = std::time::Instant::now();
    // the initial masses: each component gets its share, the rounding
    // remainder goes to the first
    let mut masses = Vec::with_capacity(options.particles);
    for &(m, frac) in components.iter().skip(1) {
        let k = (frac * options.particles as f64).round() as usize;
        masses.extend(std::iter::repeat_n(m, k));
    }
    let first = options.particles.saturating_sub(masses.len());
    masses.extend(std::iter::repeat_n(components[0].0, first));
    let volume = options.particles as f64 / options.n0;
    let results: Vec<Result<RunResult, McError>> = (0..options.runs)
        .into_par_iter()
        .map(|r| {
            let mut rng = Xoshiro256PlusPlus::seed_from_u64(options.seed);
            for _ in 0..r {
                rng.jump();
            }
            let mut p = Process::new(kernel.clone(), &masses, volume, rng);
            let (out, reason) = p.run(outputs, grid, options.min_clusters, |p| progress(r, p))?;
            Ok((out, reason, p.counters()))
        })
        .collect();
    let mut runs = Vec::with_capacity(results.len());
    for r in results {
        runs.push(r?);
    }
    let reached = runs.iter().map(|r| r.0.len()).min().unwrap_or(0);
    let stop_reason = runs
        .iter()
        .find(|r| r.0.len() == reached)
        .map(|r| r.1)
        .unwrap_or(StopReason::ReachedS);
    let mut counters = Counters::default();
    for r in &runs {
        counters.proposals += r.2.proposals;
        counters.events += r.2.events;
    }
    let outputs = summarise(&runs.iter().map(|r| r.0.clone()).collect::<Vec<_>>());
    Ok(Ensemble {
        outputs,
        stop_reason,
        counters,
        wall_seconds: start.elapsed().as_secs_f64(),
    })
}
