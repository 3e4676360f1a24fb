//! The fits and helpers of the analysis crate against values worked out by
//! hand (a least-squares line's standard errors, a cumulative tail, local
//! slopes of a power law, mass-bin edges), the error a window outside the
//! data gets, and the tail fit's standard errors against the scatter of
//! fits to independent synthetic data sets.

use crate::common::Rng;
use smolsed_analysis::{
    AnalysisError, ClusterRecord, ScalingPoint, Window, bin_by_mass, collapse_spread,
    cumulative_tail, fit_df, fit_line, fit_tail, local_slopes,
};

/// The textbook least-squares line through (0, 0), (1, 1), (2, 0), (3, 1):
/// x̄ = 1.5, ȳ = 0.5, Sxx = 5, Sxy = 1, slope 0.2, intercept 0.2, residuals
/// (−0.2, 0.6, −0.6, 0.2), RSS = 0.8, σ² = RSS/(n − 2) = 0.4; standard
/// errors √(σ²/Sxx) = √0.08 and √(σ²(1/n + x̄²/Sxx)) = √0.28.
#[test]
fn line_fit_and_its_errors_by_hand() {
    let f = fit_line(&[(0.0, 0.0), (1.0, 1.0), (2.0, 0.0), (3.0, 1.0)]).unwrap();
    let close = |a: f64, b: f64| (a - b).abs() < 1e-14;
    assert!(close(f.slope, 0.2), "slope {}", f.slope);
    assert!(close(f.intercept, 0.2), "intercept {}", f.intercept);
    assert!(close(f.slope_err, 0.08f64.sqrt()), "{}", f.slope_err);
    assert!(
        close(f.intercept_err, 0.28f64.sqrt()),
        "{}",
        f.intercept_err
    );
    assert_eq!(f.n, 4);
}

/// Factor-2 mass bins from the smallest mass: [1, 2), [2, 4), [4, 8), with
/// the masses 1; 2, 3; 4, 5, 7 in them.
#[test]
fn mass_bins_have_factor_two_edges() {
    let recs: Vec<ClusterRecord> = [1.0, 2.0, 3.0, 4.0, 5.0, 7.0]
        .iter()
        .map(|&m| ClusterRecord {
            run: 0,
            mass: m,
            rg: m,
        })
        .collect();
    let bins = bin_by_mass(&recs, 2.0);
    let edges: Vec<(f64, f64, usize)> = bins.iter().map(|b| (b.m_lo, b.m_hi, b.n)).collect();
    assert_eq!(edges, vec![(1.0, 2.0, 1), (2.0, 4.0, 2), (4.0, 8.0, 3)]);
    // mean ln m of the middle bin: ln √6
    assert!((bins[1].ln_m - 6f64.sqrt().ln()).abs() < 1e-15);
}

/// A d_f window wholly above or below the data is reported as missing the
/// data (with the data's range), not as holding too few points; a window
/// inside the data but too narrow is reported as too few points.
#[test]
fn a_window_outside_the_data_is_named_as_such() {
    let recs: Vec<ClusterRecord> = (0..400)
        .map(|i| {
            let m = 4.0 * 1.01f64.powi(i);
            ClusterRecord {
                run: 0,
                mass: m,
                rg: m.sqrt(),
            }
        })
        .collect();
    for window in [(1e5, 1e6), (0.1, 1.0)] {
        match fit_df(&recs, window, 0) {
            Err(AnalysisError::WindowMissesData {
                data_lo, data_hi, ..
            }) => {
                assert!(data_lo > 4.0 && data_lo < 8.0, "{data_lo}");
                assert!(data_hi > 128.0 && data_hi < 212.0, "{data_hi}");
            }
            other => panic!("window {window:?}: {other:?}"),
        }
    }
    assert!(matches!(
        fit_df(&recs, (10.0, 12.0), 0),
        Err(AnalysisError::TooFewPoints { found: 1, .. })
    ));
    // and the data themselves give d_f = 2 exactly
    let fit = fit_df(&recs, (4.0, 300.0), 0).unwrap();
    assert!((fit.df - 2.0).abs() < 1e-12, "d_f = {}", fit.df);
}

/// A point of φ with centre x in a bin of width dx (starting at x − dx/2).
fn point(x: f64, dx: f64, phi: f64) -> ScalingPoint {
    ScalingPoint {
        x,
        phi,
        x_lo: x - 0.5 * dx,
        dx,
    }
}

/// φ = 1, 2, 3 on bins [1, 2), [3, 5), [6, 10): the tail integral at the
/// lower edges is 1 + 4 + 12 = 17, 16 and 12.
#[test]
fn cumulative_tail_by_hand() {
    let pts = [
        point(1.5, 1.0, 1.0),
        point(4.0, 2.0, 2.0),
        point(8.0, 4.0, 3.0),
    ];
    assert_eq!(
        cumulative_tail(&pts),
        vec![(1.0, 17.0), (3.0, 16.0), (6.0, 12.0)]
    );
}

/// φ = x^{−1.5} has local exponent 1.5 everywhere, given at the geometric
/// mean of neighbouring x; a pair with an empty bin has none.
#[test]
fn local_slopes_of_a_power_law() {
    let xs = [1.0, 2.0, 4.0, 8.0];
    let mut pts: Vec<ScalingPoint> = xs.iter().map(|&x| point(x, 0.1, x.powf(-1.5))).collect();
    let slopes = local_slopes(&pts);
    assert_eq!(slopes.len(), 3);
    for ((x, s), want) in slopes.iter().zip([2f64.sqrt(), 8f64.sqrt(), 32f64.sqrt()]) {
        assert!(
            (x - want).abs() < 1e-14 && (s - 1.5).abs() < 1e-14,
            "{x} {s}"
        );
    }
    pts[2].phi = 0.0;
    assert_eq!(local_slopes(&pts).len(), 1);
}

/// Two curves that overlap on x ∈ [2, 8] only: a window beyond both is
/// refused with the overlap named (the second-lowest first x, 2, and the
/// second-highest last x, 8).
#[test]
fn collapse_spread_names_the_overlap_it_missed() {
    let curve =
        |xs: &[f64]| -> Vec<ScalingPoint> { xs.iter().map(|&x| point(x, 0.01, 1.0 / x)).collect() };
    let a = curve(&[1.0, 2.0, 4.0, 8.0]);
    let b = curve(&[2.0, 4.0, 8.0, 16.0]);
    match collapse_spread(
        &[a, b],
        Window {
            lo: 100.0,
            hi: 200.0,
        },
    ) {
        Err(AnalysisError::WindowMissesData {
            data_lo, data_hi, ..
        }) => assert_eq!((data_lo, data_hi), (2.0, 8.0)),
        other => panic!("{other:?}"),
    }
}

/// The tail fit's standard errors of θ and δ against the scatter of the fits
/// to 400 independent data sets `ln φ = 0.3 − 1.2 ln x − 0.8 x + ε`,
/// ε ~ N(0, 0.05²), at x = 2, 2.25, …, 6 (narrow bins, so no centring
/// correction; over this range ln x and x are nearly collinear, so the
/// errors are several times σ and a misplaced variance factor shows): the RMS error of the estimates over the data sets and the
/// RMS of the reported errors agree within 15% (the ratio's standard
/// deviation is 1/√800 ≈ 0.035, so the bound is 4σ; an error off by ×1.25
/// fails).
#[test]
fn tail_fit_errors_match_the_scatter_of_independent_fits() {
    let (theta, delta) = (1.2, 0.8);
    let xs: Vec<f64> = (8..=24).map(|k| 0.25 * k as f64).collect();
    let window = Window { lo: 1.9, hi: 6.1 };
    let mut rng = Rng(0x7a11_f17e_5eed_0001);
    let sets = 400;
    let (mut d_theta, mut d_delta, mut e_theta, mut e_delta) = (0.0, 0.0, 0.0, 0.0);
    for _ in 0..sets {
        let pts: Vec<ScalingPoint> = xs
            .iter()
            .map(|&x| {
                let ln_phi = 0.3 - theta * x.ln() - delta * x + 0.05 * rng.normal();
                point(x, 1e-9, ln_phi.exp())
            })
            .collect();
        let f = fit_tail(&pts, window).unwrap();
        assert_eq!(f.n, xs.len());
        d_theta += (f.theta - theta).powi(2);
        d_delta += (f.delta - delta).powi(2);
        e_theta += f.theta_err.powi(2);
        e_delta += f.delta_err.powi(2);
    }
    let n = sets as f64;
    let ratio_theta = (d_theta / e_theta).sqrt();
    let ratio_delta = (d_delta / e_delta).sqrt();
    println!(
        "RMS error / RMS reported error: θ {ratio_theta:.3} (reported {:.4}), δ {ratio_delta:.3} (reported {:.4})",
        (e_theta / n).sqrt(),
        (e_delta / n).sqrt()
    );
    assert!((ratio_theta - 1.0).abs() < 0.15, "θ ratio {ratio_theta}");
    assert!((ratio_delta - 1.0).abs() < 0.15, "δ ratio {ratio_delta}");
}

/// τ predicted by the scaling theory by hand: 2 − p_λ/w for μ = 0 and for
/// μ > 0, 2 + p_λ/w for μ < 0 (paper §IV).
#[test]
fn predicted_tau_by_hand() {
    assert_eq!(smolsed_analysis::predicted_tau(0.5, 2.0, 0.0), 1.75);
    assert_eq!(smolsed_analysis::predicted_tau(0.5, 2.0, 0.2), 1.75);
    assert_eq!(smolsed_analysis::predicted_tau(0.5, 2.0, -0.3), 2.25);
}

/// A window inside the data's mass range that holds no bin (a gap in the
/// masses) is too few points, not a window that misses the data.
#[test]
fn a_window_in_a_gap_of_the_data_is_too_few_points() {
    let recs: Vec<ClusterRecord> = [1.0, 1.5, 64.0, 100.0]
        .iter()
        .flat_map(|&m| {
            (0..10).map(move |_| ClusterRecord {
                run: 0,
                mass: m,
                rg: f64::sqrt(m),
            })
        })
        .collect();
    match fit_df(&recs, (8.0, 16.0), 0) {
        Err(AnalysisError::TooFewPoints { found: 0, .. }) => {}
        other => panic!("{other:?}"),
    }
}

/// The default d_f window needs three factor-2 bins from m = 10 up: bins
/// of 2000 clusters each with R_g = √m at masses 3, 6, 12, 24 give two
/// (no window); one more bin (48) gives three, the window [√72, 96].
#[test]
fn the_default_window_needs_three_bins() {
    let bins = |masses: &[f64]| -> Vec<smolsed_analysis::MassBin> {
        masses
            .iter()
            .map(|&m| smolsed_analysis::MassBin {
                m_lo: m / 1.5,
                m_hi: m * 4.0 / 3.0,
                ln_m: f64::ln(m),
                ln_rg: 0.5 * f64::ln(m),
                ln_rg_err: 1e-3,
                n: 2000,
            })
            .collect()
    };
    let two = bins(&[3.0, 6.0, 12.0, 24.0]);
    let local = smolsed_analysis::local_df(&two);
    assert_eq!(smolsed_analysis::asymptotic_df_window(&two, &local), None);
    let three = bins(&[3.0, 6.0, 12.0, 24.0, 48.0]);
    let local = smolsed_analysis::local_df(&three);
    let (lo, hi) = smolsed_analysis::asymptotic_df_window(&three, &local).unwrap();
    // from halfway in ln m between the bins 6 and 12 to twice the last, 48
    assert!(
        (lo - f64::sqrt(72.0)).abs() < 1e-9 && (hi - 96.0).abs() < 1e-9,
        "{lo} {hi}"
    );
}
