//! The fractal dimension recovered from synthetic clusters of known
//! dimension: random walks (d_f = 2) and uniformly filled balls (d_f = 3).

use smolsed_analysis::{ClusterRecord, bin_by_mass, fit_df, local_df};

/// xorshift64*: enough randomness for synthetic geometry.
struct Rng(u64);
impl Rng {
    fn next(&mut self) -> f64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        (self.0.wrapping_mul(0x2545_f491_4f6c_dd1d) >> 11) as f64 / (1u64 << 53) as f64
    }
}

fn radius_of_gyration(points: &[[f64; 3]]) -> f64 {
    let n = points.len() as f64;
    let c: [f64; 3] = std::array::from_fn(|k| points.iter().map(|p| p[k]).sum::<f64>() / n);
    (points
        .iter()
        .map(|p| (0..3).map(|k| (p[k] - c[k]).powi(2)).sum::<f64>())
        .sum::<f64>()
        / n)
        .sqrt()
}

fn random_walk(n: usize, rng: &mut Rng) -> Vec<[f64; 3]> {
    let mut p = [0.0; 3];
    let mut out = vec![p];
    for _ in 1..n {
        let axis = (rng.next() * 3.0) as usize % 3;
        p[axis] += if rng.next() < 0.5 { -1.0 } else { 1.0 };
        out.push(p);
    }
    out
}

fn filled_ball(n: usize, rng: &mut Rng) -> Vec<[f64; 3]> {
    let r = (n as f64).cbrt();
    let mut out = Vec::with_capacity(n);
    while out.len() < n {
        let p: [f64; 3] = std::array::from_fn(|_| r * (2.0 * rng.next() - 1.0));
        if p.iter().map(|v| v * v).sum::<f64>() <= r * r {
            out.push(p);
        }
    }
    out
}

fn records(make: fn(usize, &mut Rng) -> Vec<[f64; 3]>, rng: &mut Rng) -> Vec<ClusterRecord> {
    let mut recs = Vec::new();
    for run in 0..4 {
        for k in 3..=12 {
            // several masses inside each factor-2 bin
            for j in 0..12 {
                let n = ((1usize << k) as f64 * (1.0 + j as f64 / 12.0)) as usize;
                let pts = make(n, rng);
                recs.push(ClusterRecord {
                    run,
                    mass: n as f64,
                    rg: radius_of_gyration(&pts),
                });
            }
        }
    }
    recs
}

#[test]
fn random_walks_have_dimension_two() {
    let mut rng = Rng(0x1234_5678_9abc_def1);
    let recs = records(random_walk, &mut rng);
    let fit = fit_df(&recs, (64.0, 8192.0), 200).unwrap();
    assert!(fit.bootstrap && fit.runs == 4);
    assert!(fit.df_err > 0.0 && fit.df_err < 0.1, "error {}", fit.df_err);
    assert!(
        (fit.df - 2.0).abs() < 3.0 * fit.df_err,
        "d_f = {} ± {}",
        fit.df,
        fit.df_err
    );
    let local = local_df(&bin_by_mass(&recs, 2.0));
    assert!(local.len() >= 8);
}

#[test]
fn filled_balls_have_dimension_three() {
    let mut rng = Rng(0x0fed_cba9_8765_4321);
    let recs = records(filled_ball, &mut rng);
    let fit = fit_df(&recs, (64.0, 8192.0), 200).unwrap();
    assert!(fit.df_err < 0.1, "error {}", fit.df_err);
    assert!(
        (fit.df - 3.0).abs() < 3.0 * fit.df_err.max(0.01),
        "d_f = {} ± {}",
        fit.df,
        fit.df_err
    );
    // a single run: the error comes from the residuals instead
    let one: Vec<ClusterRecord> = recs.iter().copied().filter(|r| r.run == 0).collect();
    let fit1 = fit_df(&one, (64.0, 8192.0), 200).unwrap();
    assert!(!fit1.bootstrap && (fit1.df - 3.0).abs() < 0.1);
}

#[test]
fn too_narrow_a_window_is_refused() {
    let mut rng = Rng(7);
    let recs = records(filled_ball, &mut rng);
    assert!(fit_df(&recs, (100.0, 150.0), 10).is_err());
}
