//! The two limits of the model (particle issue): uniform pairs give
//! ballistic cluster–cluster aggregation (d_f ≈ 1.9–2.0); a cluster that
//! only ever meets single rods grows by ballistic particle–cluster
//! aggregation, with d_f rising towards 3 (Ball & Witten 1984).

use rand::SeedableRng;
use smolsed_particles::{Cluster, Config, FallSpeed, Monomer, Rotation, Simulation, trial};

/// d_f = 1/slope of ln R_g against ln m over `(m, R_g)` with m in the window.
fn fit_df(points: impl Iterator<Item = (f64, f64)>, lo: f64, hi: f64) -> f64 {
    let pts: Vec<(f64, f64)> = points
        .filter(|&(m, _)| m >= lo && m <= hi)
        .map(|(m, r)| (m.ln(), r.ln()))
        .collect();
    let n = pts.len() as f64;
    let (mx, my) = (
        pts.iter().map(|p| p.0).sum::<f64>() / n,
        pts.iter().map(|p| p.1).sum::<f64>() / n,
    );
    let sxy: f64 = pts.iter().map(|p| (p.0 - mx) * (p.1 - my)).sum();
    let sxx: f64 = pts.iter().map(|p| (p.0 - mx).powi(2)).sum();
    sxx / sxy
}

#[test]
fn uniform_pairs_give_ballistic_cluster_cluster_aggregation() {
    let rng = rand_xoshiro::Xoshiro256PlusPlus::seed_from_u64(17);
    let mut sim = Simulation::new(
        &Config {
            monomer: Monomer::Rods,
            monomers: 20_000,
            fall: FallSpeed::power_law(0.55),
            n0: 1.0,
        },
        rng,
    );
    while sim.s() < 300.0 {
        sim.step_uniform();
    }
    let df = fit_df(sim.records().map(|r| (r.mass, r.rg)), 30.0, 3000.0);
    eprintln!("BCCA d_f = {df}");
    assert!((1.8..=2.1).contains(&df), "d_f = {df}");
}

#[test]
fn growth_by_single_rods_tends_to_compact_clusters() {
    let mut rng = rand_xoshiro::Xoshiro256PlusPlus::seed_from_u64(23);
    let mut c = Cluster::rod(1.0, &Rotation::random(&mut rng));
    let mut history = Vec::new();
    let mut k = 0usize;
    while c.rods().len() < 3000 {
        let length = if k.is_multiple_of(2) { 1.0 } else { 2.0 };
        let rod = Cluster::rod(length, &Rotation::random(&mut rng));
        if let Some(contact) = trial(&c, &rod, &mut rng) {
            c = Cluster::new(contact.rods);
            history.push((c.mass, c.rg));
            k += 1;
        }
    }
    let early = fit_df(history.iter().copied(), 30.0, 300.0);
    let late = fit_df(history.iter().copied(), 1000.0, 4500.0);
    eprintln!("particle-cluster d_f: {early} (m 30–300), {late} (m 1000–4500)");
    assert!(late > early && late > 2.4, "d_f {early} → {late}");
}
