//! The Monte Carlo's error bars and distributions against independent
//! references: the standard error formula on numbers worked out by hand,
//! the reported standard errors against the scatter of independent
//! ensembles, and the binned distributions of the constant and sum kernels
//! against their exact solutions bin by bin (not only through moments).

use smolsed_kernel::{BinKind, BuiltinKernel, GridSpec, Kernel, MassGrid, Outputs};
use smolsed_mc::{EnsembleOptions, RunOutput, run_ensemble, summarise};
use std::sync::Arc;

fn output(t: f64, m0: f64, counts: Vec<f64>) -> RunOutput {
    RunOutput {
        t,
        clusters: 0,
        moments: [m0, 1.0, 2.0 * m0],
        counts,
    }
}

/// Mean and standard error of the mean s/√R with the (R − 1) variance,
/// by hand: values 1, 2, 3, 4 have mean 2.5, variance 5/3 and standard
/// error √(5/12) = 0.6454972243679028.
#[test]
fn standard_error_by_hand() {
    let runs: Vec<Vec<RunOutput>> = [1.0, 2.0, 3.0, 4.0]
        .iter()
        .map(|&v| vec![output(10.0 * v, v, vec![v, 7.0])])
        .collect();
    let s = summarise(&runs);
    assert_eq!(s.len(), 1);
    let se = (5.0f64 / 12.0).sqrt();
    let close = |got: (f64, f64), mean: f64, err: f64, what: &str| {
        assert!(
            (got.0 - mean).abs() < 1e-14 && (got.1 - err).abs() < 1e-14,
            "{what}: {got:?}, expected ({mean}, {err})"
        );
    };
    close(s[0].t, 25.0, 10.0 * se, "t");
    close(s[0].moments[0], 2.5, se, "M0");
    close(s[0].moments[1], 1.0, 0.0, "M1");
    close(s[0].moments[2], 5.0, 2.0 * se, "M2");
    // s = M2/M1 per run, then averaged
    close(s[0].s, 5.0, 2.0 * se, "s");
    close(s[0].counts[0], 2.5, se, "count");
    close(s[0].counts[1], 7.0, 0.0, "constant count");
    // only the outputs every run reached
    let mut short = runs.clone();
    short[0].push(output(1.0, 1.0, vec![1.0, 1.0]));
    assert_eq!(summarise(&short).len(), 1);
}

/// Ensembles of `runs` runs of `particles` clusters, one seed each.
fn ensembles(
    kernel: BuiltinKernel,
    components: &[(u64, f64)],
    outputs: &Outputs,
    grid: &MassGrid,
    particles: usize,
    runs: usize,
    count: usize,
) -> Vec<smolsed_mc::Ensemble> {
    let k: Arc<dyn Kernel> = Arc::new(kernel);
    (0..count)
        .map(|e| {
            run_ensemble(
                k.clone(),
                components,
                outputs,
                grid,
                &EnsembleOptions {
                    particles,
                    runs,
                    seed: 1000 + e as u64,
                    n0: 1.0,
                    min_clusters: 10,
                    gel_check: false,
                },
                &|_, _| {},
            )
            .unwrap()
        })
        .collect()
}

/// The reported standard error against the scatter of 64 independent
/// ensembles (8 runs of 2000 clusters each, constant kernel to t = 10, and
/// diffsed α = 0.55 to s = 20): the standard deviation of the 64 ensemble
/// means over the root-mean-square of their reported standard errors must
/// be 1 within ±0.3. Both sides have about 9% relative error from 64
/// ensembles (the ratio about 10%), so the band is 3σ; a standard error off
/// by a factor 0.5 (ratio 2) or 1.5 (0.67) fails, and so does one
/// computed with 1/R instead of 1/√R (ratio √8).
#[test]
fn standard_errors_match_the_scatter_of_independent_ensembles() {
    let g = MassGrid::new(
        GridSpec {
            exact_below: 16,
            bins_per_decade: 20,
            max_mass: None,
        },
        1e5,
    )
    .unwrap();
    // diffsed vanishes for equal masses: rods of mass 1 and 2, half each
    #[allow(clippy::type_complexity)]
    let cases: [(BuiltinKernel, &[(u64, f64)], Outputs, &str); 2] = [
        (
            BuiltinKernel::Constant,
            &[(1, 1.0)],
            Outputs::Times(vec![10.0]),
            "constant",
        ),
        (
            BuiltinKernel::diffsed(0.55, None).unwrap(),
            &[(1, 0.5), (2, 0.5)],
            Outputs::SValues(vec![20.0]),
            "diffsed",
        ),
    ];
    for (kernel, components, outputs, label) in cases {
        let ens = ensembles(kernel, components, &outputs, &g, 2000, 8, 64);
        #[allow(clippy::type_complexity)]
        let quantities: [(&str, fn(&smolsed_mc::OutputStats) -> (f64, f64)); 3] = [
            ("t", |o| o.t),
            ("M0", |o| o.moments[0]),
            ("M2", |o| o.moments[2]),
        ];
        for (what, get) in quantities {
            let v: Vec<(f64, f64)> = ens.iter().map(|e| get(&e.outputs[0])).collect();
            let n = v.len() as f64;
            let mean = v.iter().map(|p| p.0).sum::<f64>() / n;
            let scatter = (v.iter().map(|p| (p.0 - mean).powi(2)).sum::<f64>() / (n - 1.0)).sqrt();
            let rms_se = (v.iter().map(|p| p.1 * p.1).sum::<f64>() / n).sqrt();
            if scatter == 0.0 && rms_se == 0.0 {
                continue; // a quantity fixed by the output (t at given times)
            }
            let ratio = scatter / rms_se;
            eprintln!(
                "{label} {what}: scatter {scatter:.3e}, reported SE {rms_se:.3e}, ratio {ratio:.3}"
            );
            assert!(
                (ratio - 1.0).abs() <= 0.3,
                "{label} {what}: scatter of ensemble means {scatter:.3e} against reported SE {rms_se:.3e} (ratio {ratio:.3})"
            );
        }
    }
}

/// n_k(t) of the constant kernel (K = 1, dn/dt with the ½ of paper eq. 5,
/// n0 = 1): (t/2)^{k−1} / (1 + t/2)^{k+1}; of the sum kernel (K = i + j):
/// e^{−t} (k T)^{k−1} e^{−kT} / k!, T = 1 − e^{−t}.
fn exact_density(kernel: BuiltinKernel, k: u64, t: f64, lnf: &[f64]) -> f64 {
    let kf = k as f64;
    let ln_fact = lnf[k as usize];
    match kernel {
        BuiltinKernel::Constant => {
            ((kf - 1.0) * (t / 2.0).ln() - (kf + 1.0) * (1.0 + t / 2.0).ln()).exp()
        }
        BuiltinKernel::Sum => {
            let tt = 1.0 - (-t).exp();
            (-t + (kf - 1.0) * (kf * tt).ln() - kf * tt - ln_fact).exp()
        }
        _ => unreachable!(),
    }
}

/// The expected count per unit volume in each bin: every integer mass k
/// occupies [k − ½, k + ½] and is shared between the bins it overlaps
/// (the binning convention of README.md), computed here from the overlaps.
fn expected_counts(grid: &MassGrid, kernel: BuiltinKernel, t: f64) -> Vec<f64> {
    let kmax = grid.top().ceil() as u64;
    let mut lnf = vec![0.0; kmax as usize + 2];
    for k in 1..lnf.len() {
        lnf[k] = lnf[k - 1] + (k as f64).ln();
    }
    grid.bins()
        .iter()
        .map(|b| {
            let (lo, hi) = (b.lo.max(0.5).floor() as u64, b.hi.ceil() as u64);
            (lo.max(1)..=hi.min(kmax))
                .map(|k| {
                    let kf = k as f64;
                    let overlap = (kf + 0.5).min(b.hi) - (kf - 0.5).max(b.lo);
                    if overlap > 0.0 {
                        overlap * exact_density(kernel, k, t, &lnf)
                    } else {
                        0.0
                    }
                })
                .sum()
        })
        .collect()
}

/// Every bin of the hybrid grid (16 integer bins, 10 cells per decade
/// above) against the exact distribution, in standard errors of the MC
/// (5·10⁴ clusters × 16 runs). With standard errors from R = 16 runs the
/// z-scores follow Student's t with 15 degrees of freedom, not a normal:
/// each bin with an expected count of at least 5 clusters per run must lie
/// within 5 SE (P(|t₁₅| > 5) = 1.6·10⁻⁴ per bin), and the sum of z² over
/// those bins within 4 of its standard deviation √(3.4 df) of its mean
/// df·15/13. The SE of the well-filled integer bins is about 1% of their
/// count (k = 1 at t = 20), so one bin off by 5% or more fails; a 2% bias
/// over all bins adds about 4 per well-filled bin to Σ z², beyond the band.
#[test]
fn binned_distributions_match_exact_bin_by_bin() {
    let g = MassGrid::new(
        GridSpec {
            exact_below: 16,
            bins_per_decade: 10,
            max_mass: None,
        },
        1e5,
    )
    .unwrap();
    let (particles, runs) = (50_000, 16);
    for (kernel, t) in [(BuiltinKernel::Constant, 20.0), (BuiltinKernel::Sum, 2.0)] {
        let ens = ensembles(
            kernel,
            &[(1, 1.0)],
            &Outputs::Times(vec![t]),
            &g,
            particles,
            runs,
            1,
        );
        let o = &ens[0].outputs[0];
        let want = expected_counts(&g, kernel, t);
        let (mut chi2, mut cells, mut worst) = (0.0, 0usize, 0.0f64);
        for (k, ((got, se), want)) in o.counts.iter().zip(&want).enumerate() {
            if want * particles as f64 <= 5.0 {
                continue;
            }
            let z = (got - want) / se;
            worst = worst.max(z.abs());
            assert!(
                z.abs() <= 5.0,
                "{kernel:?} t = {t}: bin {k} ({:?} [{}, {})) count {got:.5e} ± {se:.1e} against exact {want:.5e} (z = {z:.2})",
                g.bins()[k].kind,
                g.bins()[k].lo,
                g.bins()[k].hi
            );
            chi2 += z * z;
            cells += 1;
        }
        let df = cells as f64;
        let nu = (runs - 1) as f64;
        let (mean, sd) = (
            df * nu / (nu - 2.0),
            (df * 2.0 * nu * nu * (nu - 1.0) / ((nu - 2.0).powi(2) * (nu - 4.0))).sqrt(),
        );
        eprintln!(
            "{kernel:?} t = {t}: {cells} bins, Σ z² {chi2:.1} (expected {mean:.1} ± {sd:.1}), worst |z| {worst:.2}, relative SE of bin 1 {:.2e}",
            o.counts[0].1 / o.counts[0].0
        );
        assert!(cells > 20, "{cells} bins judged");
        assert!(
            g.bins().iter().filter(|b| b.kind == BinKind::Cell).count() > 10,
            "cells are judged"
        );
        assert!(
            (chi2 - mean).abs() <= 4.0 * sd,
            "{kernel:?}: Σ z² {chi2:.1} on {df} bins, expected {mean:.1} ± {sd:.1}"
        );
    }
}
