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
    /// Whether a run errors when the system gels ([`Process::check_gelation`]):
    /// for kernels whose gelation the caller cannot rule out or refuse in
    /// advance (a user's kernel of degree above 1, [`sampled_degree`]).
    pub gel_check: bool,
}

/// The smallest local degree of homogeneity log₂[K(2x, 2y)/K(x, y)] of a
/// kernel at large masses (x ∈ {100, 1000}, y/x ∈ {1, 3, 10}); `None`
/// where the kernel vanishes or is not finite there. A kernel whose degree
/// exceeds 1 gels at a finite time (Van Dongen & Ernst 1985; in a finite
/// system Jeon 1998): K = xy gives 2, x + y and the paper's kernel at
/// α ≤ ⅔ give at most 1.
pub fn sampled_degree(kernel: &dyn smolsed_kernel::Kernel) -> Option<f64> {
    let mut least = f64::INFINITY;
    for x in [100.0, 1000.0] {
        for q in [1.0, 3.0, 10.0] {
            let (k1, k2) = (kernel.rate(x, q * x), kernel.rate(2.0 * x, 2.0 * q * x));
            if !(k1 > 0.0 && k2 > 0.0 && k1.is_finite() && k2.is_finite()) {
                continue;
            }
            least = least.min((k2 / k1).log2());
        }
    }
    least.is_finite().then_some(least)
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

/// Mean and standard error of the mean: the plain sums for values within
/// 10^±100, else on the values divided by the largest |value| and scaled
/// back, so that neither the sum nor the squares overflow or underflow at
/// any representable scale (n0 = 10^±300 gives moments near 10^±300).
fn mean_se(values: impl Iterator<Item = f64> + Clone) -> (f64, f64) {
    let n = values.clone().count() as f64;
    let scale = values.clone().fold(0.0f64, |a, v| a.max(v.abs()));
    if !(scale > 0.0 && scale.is_finite()) {
        let mean = values.clone().sum::<f64>() / n;
        return (mean, if n < 2.0 { f64::NAN } else { 0.0 * mean });
    }
    if (1e-100..1e100).contains(&scale) {
        // the plain sums (what every earlier run computed, to the bit): no
        // square of these values leaves the range of a double
        let mean = values.clone().sum::<f64>() / n;
        if n < 2.0 {
            return (mean, f64::NAN);
        }
        let var = values.map(|v| (v - mean).powi(2)).sum::<f64>() / (n - 1.0);
        return (mean, (var / n).sqrt());
    }
    let mean = values.clone().map(|v| v / scale).sum::<f64>() / n;
    if n < 2.0 {
        return (mean * scale, f64::NAN);
    }
    let var = values.map(|v| (v / scale - mean).powi(2)).sum::<f64>() / (n - 1.0);
    (mean * scale, (var / n).sqrt() * scale)
}

/// The N initial masses of a run: each component (mass, number fraction)
/// gets the whole part of its share N·f, and the particles left over go
/// one each to the components of the largest remainders (ties to the
/// later component), so every component is within one particle of its
/// share and the count is N exactly. For the named starts (two components
/// of ½, or one of 1) this is the rounding of every earlier run (which
/// rounded the later components half up and gave the first the rest); a
/// start of
/// many small components (a spectrum) keeps its shape, where giving the
/// rest to the first component would pile it on the smallest mass.
pub fn initial_masses(components: &[(u64, f64)], particles: usize) -> Vec<u64> {
    let counts = initial_counts(components, particles);
    let mut masses = Vec::with_capacity(particles);
    // the components after the first, then the first: the order of every
    // earlier run (it fixes which cluster a random index picks)
    for c in (1..components.len()).chain(0..1) {
        masses.extend(std::iter::repeat_n(components[c].0, counts[c]));
    }
    masses
}

/// How many of the N initial particles each component gets: the whole
/// part of its share N·f, and one more for the components of the largest
/// remainders (ties to the later component), N in all — the counts of
/// [`initial_masses`].
pub fn initial_counts(components: &[(u64, f64)], particles: usize) -> Vec<usize> {
    let shares: Vec<f64> = components
        .iter()
        .map(|&(_, f)| f * particles as f64)
        .collect();
    let mut counts: Vec<usize> = shares.iter().map(|s| s.floor() as usize).collect();
    let placed: usize = counts.iter().sum();
    let mut order: Vec<usize> = (0..components.len()).collect();
    order.sort_by(|&a, &b| {
        let (ra, rb) = (shares[a] - shares[a].floor(), shares[b] - shares[b].floor());
        rb.total_cmp(&ra).then(b.cmp(&a))
    });
    for &c in order.iter().take(particles.saturating_sub(placed)) {
        counts[c] += 1;
    }
    counts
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
    let masses = initial_masses(components, options.particles);
    let volume = options.particles as f64 / options.n0;
    let results: Vec<Result<RunResult, McError>> = (0..options.runs)
        .into_par_iter()
        .map(|r| {
            let mut rng = Xoshiro256PlusPlus::seed_from_u64(options.seed);
            for _ in 0..r {
                rng.jump();
            }
            let mut p = Process::new(kernel.clone(), &masses, volume, rng);
            p.check_gelation(options.gel_check);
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

#[cfg(test)]
mod tests {
    use super::mean_se;

    /// At unit scale the textbook mean and standard error (values 1, 2, 4:
    /// mean 7/3, sample variance 7/3, SE √(7/9)); at 10^±300 the same times
    /// the scale, where the squares alone would overflow or vanish.
    #[test]
    fn the_standard_error_holds_at_any_scale() {
        let base = [1.0, 2.0, 4.0];
        let (m, se) = mean_se(base.iter().copied());
        assert!((m - 7.0 / 3.0).abs() < 1e-15 && (se - (7.0f64 / 9.0).sqrt()).abs() < 1e-15);
        for scale in [1e300, 1e-300, 1e-310] {
            let (ms, ses) = mean_se(base.iter().map(|v| v * scale));
            assert!((ms / scale / m - 1.0).abs() < 1e-12, "{scale}: mean {ms}");
            assert!((ses / scale / se - 1.0).abs() < 1e-12, "{scale}: se {ses}");
        }
        assert_eq!(mean_se([0.0, 0.0].into_iter()), (0.0, 0.0));
        assert!(mean_se([5.0].into_iter()).1.is_nan());
        // an infinite moment keeps an infinite mean (a remainder would be NaN)
        let (m, se) = mean_se([f64::INFINITY, f64::INFINITY].into_iter());
        assert_eq!(m, f64::INFINITY);
        assert!(se.is_nan());
    }
}
