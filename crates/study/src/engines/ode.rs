//! The rate equations (paper eq. 6) from a validated problem to a run in
//! memory.

use crate::error::{Result, StudyError, usage};
use crate::problem::OdeProblem;
use crate::run_dir::{
    Conservation, DistributionTable, EngineMeta, GridInfo, KernelInfo, Moments, OdeMeta, RunData,
    RunMeta, SolverInfo,
};
use smolsed_kernel::Kernel;
use smolsed_ode::{Problem, Solution, solve_from_init};
use std::sync::Arc;

/// Refuses a problem no run can answer, before anything is computed (a
/// front end calls it before it prints the problem's warnings, so the
/// refusal is the only line): a kernel that gels instantly on a grid
/// without a largest mass, whose grid would grow after the mass without
/// end (the mass-drift check caught it with the full tables; the scaled
/// tables conserve mass to rounding and would step on to the largest grid
/// allowed).
pub fn check_startable(problem: &OdeProblem) -> Result<()> {
    if let Some(why) = crate::problem::instant_gelation(&problem.setup.kernel)
        && problem.setup.grid.max_mass.is_none()
    {
        return Err(StudyError::Numerical(format!(
            "{why}: on a grid without a largest mass the run would only chase its mass to ever larger clusters; nothing was written. \
             The result depends on the largest mass allowed: give it with `max_mass` (the mass formed past it is reported as lost_mass)"
        )));
    }
    Ok(())
}

/// Integrates the rate equations of `problem`. `progress(t, s)` is called
/// after every accepted step; `command_line` is recorded in `run.json`.
pub fn run_ode(
    problem: &OdeProblem,
    command_line: Vec<String>,
    progress: impl FnMut(f64, f64),
) -> Result<RunData> {
    let kernel: Arc<dyn Kernel> = problem.setup.kernel.implementation()?;
    check_startable(problem)?;
    let solution = solve_from_init(
        &Problem {
            spec: problem.setup.grid,
            kernel,
            scheme: problem.scheme,
            init: problem.setup.init.clone(),
            n0: problem.setup.n0,
        },
        &problem.setup.outputs,
        &problem.solver,
        progress,
    )
    .map_err(|e| match e {
        // what was asked for cannot be done
        e if e.is_refusal() => usage(e.to_string()),
        e => StudyError::Numerical(format!("the solver failed: {e}")),
    })?;
    let moments = moments_of(&solution);
    let distribution = distribution_of(&solution);
    let meta = RunMeta::new(
        command_line,
        EngineMeta::Ode(metadata(problem, &solution, &moments)),
    );
    let mut data = RunData {
        meta,
        moments,
        distribution,
        particles: None,
        extra: Default::default(),
    };
    crate::physical::add_kernel_run_tables(&mut data, &problem.setup)?;
    Ok(data)
}

/// M0 … M3 and the mass past the top at every output.
fn moments_of(sol: &Solution) -> Moments {
    let mut m = Moments {
        m3: Some(Vec::new()),
        lost_mass: Some(Vec::new()),
        ..Default::default()
    };
    for snap in &sol.snapshots {
        let u = sol.state_on_final_grid(snap);
        let [m0, m1, m2] = sol.system.moments012(&u);
        m.t.push(snap.t);
        m.m0.push(m0);
        m.m1.push(m1);
        m.m2.push(m2);
        m.s.push(m2 / m1);
        if let Some(v) = m.m3.as_mut() {
            v.push(sol.system.moment(&u, 3.0));
        }
        if let Some(v) = m.lost_mass.as_mut() {
            // the sink's mass is ≥ 0; a step's round-off can leave it at
            // −1e-14 of the total, which is written as 0 (see Rounding)
            v.push(sol.system.lost(&u).1.max(0.0));
        }
    }
    m
}

/// Every bin of every output, with the mean mass of each bin's clusters
/// (`c + h S/N` of the Galerkin cell, the pivot where it is empty).
///
/// Counts are written ≥ 0: the explicit steps leave cells at the growing
/// front at round-off below zero (down to −3e-18 n0, while a count below
/// −10 atol stops the run as a numerical failure). Those are written as 0;
/// the moments are the state's own, so number and mass stay exactly
/// conserved in `moments.csv`, and the clipped counts are counted in
/// `run.json` (`conservation.clipped_counts`, `most_negative_count`).
fn distribution_of(sol: &Solution) -> DistributionTable {
    let mut d = DistributionTable {
        mean_mass: Some(Vec::new()),
        ..Default::default()
    };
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
            d.push(snap.t, b, bin, n.max(0.0));
            if let Some(v) = d.mean_mass.as_mut() {
                v.push(mean);
            }
        }
    }
    d
}

fn metadata(problem: &OdeProblem, sol: &Solution, moments: &Moments) -> OdeMeta {
    let final_state = sol.snapshots.last().map(|s| sol.state_on_final_grid(s));
    // round-off negatives of the sink are written as 0 (see `clipped`)
    let (lost_n, lost_m) = final_state
        .as_ref()
        .map_or((0.0, 0.0), |u| sol.system.lost(u));
    let (lost_n, lost_m) = (lost_n.max(0.0), lost_m.max(0.0));
    let lost = moments.lost_mass.as_deref().unwrap_or(&[]);
    let mass0 = match (moments.m1.first(), lost.first()) {
        (Some(m1), Some(l)) => m1 + l,
        _ => f64::NAN,
    };
    let grid = sol.system.grid();
    let clipped = clipped(&sol.snapshots);
    OdeMeta {
        parameters: problem.clone(),
        kernel: KernelInfo::of(&problem.setup.kernel),
        grid: GridInfo {
            exact_below: grid.spec().exact_below,
            bins_per_decade: grid.spec().bins_per_decade,
            max_mass: grid.spec().max_mass,
            capped: grid.is_capped(),
            final_bins: grid.len(),
            top: grid.top(),
            unknowns: sol.system.dim(),
            cell_pairs: sol.system.n_pairs(),
            mass_pairs: sol.system.mass_pairs(),
        },
        solver: SolverInfo {
            method: problem.solver.method.name().to_string(),
            scheme: problem.scheme,
            rtol: problem.solver.rtol,
            atol: problem.solver.atol,
            sums: Some(sol.system.sums().name().to_string()),
            stats: sol.stats,
        },
        stop_reason: sol.stop_reason,
        outputs: moments.len(),
        conservation: Conservation {
            clipped_counts: clipped.0,
            most_negative_count: clipped.1,
            most_negative_lost_mass: clipped.2,
            max_relative_mass_drift: sol.max_mass_drift,
            mass_past_top: lost_m,
            number_past_top: lost_n,
            mass_past_top_fraction: if mass0 > 0.0 { lost_m / mass0 } else { 0.0 },
        },
        warnings: problem
            .setup
            .warnings()
            .into_iter()
            .chain(problem.accuracy_warnings())
            .chain(lost_mass_warning(problem, moments, mass0))
            .collect(),
        units: problem.setup.cloud.as_ref().map(|c| c.units),
    }
}

/// The fraction of the mass past which a run's loss over the top of a
/// capped grid is warned of (stderr and run.json): a thousandth of M1(0),
/// ten times the largest mass drift any conserving run shows (≤ 10⁻¹⁴) by
/// far and below the percent a moment of the distribution would notice.
pub const LOST_MASS_WARNING: f64 = 1e-3;

/// The warning of a run whose capped grid lost more than
/// [`LOST_MASS_WARNING`] of its mass: at which output it passed it and how
/// much was lost by the end.
fn lost_mass_warning(problem: &OdeProblem, moments: &Moments, mass0: f64) -> Option<String> {
    let lost = moments.lost_mass.as_deref()?;
    let first = lost.iter().position(|&l| l > LOST_MASS_WARNING * mass0)?;
    let last = *lost.last()? / mass0;
    Some(format!(
        "{:.3}% of the mass had left the grid past its largest mass {} by the output at t = {:.6e} (s = {:.4}), {:.3}% by the last: the distribution holds only what stayed; raise the largest mass (`max_mass`) for the whole",
        100.0 * lost[first] / mass0,
        problem
            .setup
            .grid
            .max_mass
            .map_or("(none)".into(), |m| m.to_string()),
        moments.t[first],
        moments.s[first],
        100.0 * last
    ))
}

/// How many written counts were round-off negatives set to 0, the most
/// negative of them, and the most negative mass past the top (0 if none).
fn clipped(snapshots: &[smolsed_ode::Snapshot]) -> (usize, f64, f64) {
    let (mut n, mut worst, mut lost) = (0, 0.0f64, 0.0f64);
    for snap in snapshots {
        for b in 0..snap.n_bins {
            let c = snap.state[2 * b];
            if c < 0.0 {
                n += 1;
                worst = worst.min(c);
            }
        }
        lost = lost.min(snap.state[2 * snap.n_bins + 1]);
    }
    (n, worst, lost)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Two outputs set by hand, `(N_b, S_b)` per bin then the sink's number
    /// and mass: counts −1e-18 and −3e-18 (two clipped, the most negative
    /// −3e-18) beside positive ones, and a sink whose number (−5e-18) and
    /// mass (−2e-17, then −1e-17) are round-off negatives: the most negative
    /// lost mass is the sink's mass, −2e-17, not its number.
    #[test]
    fn clipping_counts_negative_counts_and_reads_the_sinks_mass() {
        let snap = |state: Vec<f64>| smolsed_ode::Snapshot {
            t: 0.0,
            n_bins: (state.len() - 2) / 2,
            state,
            lost_mass: 0.0,
            lost_fraction: 0.0,
        };
        let snaps = [
            snap(vec![1.0, 1.0, -1e-18, 2e-18, 0.5, 1.5, -5e-18, -2e-17]),
            snap(vec![0.9, 0.9, 0.1, 0.2, -3e-18, 1e-18, 0.0, -1e-17]),
        ];
        assert_eq!(clipped(&snaps), (2, -3e-18, -2e-17));
        let none = [snap(vec![1.0, 1.0, 0.0, 0.0])];
        assert_eq!(clipped(&none), (0, 0.0, 0.0));
    }
}
