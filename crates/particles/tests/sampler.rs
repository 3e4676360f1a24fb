//! The close-approach sampler: pair frequencies ∝ Γ_ij (paper eq. 1) on a
//! small system, against the exact enumeration; and the degenerate case.

use rand::SeedableRng;
use smolsed_particles::{Cluster, Monomer, Rotation, Simulation};

#[test]
fn approaches_follow_gamma() {
    let mut rng = rand_xoshiro::Xoshiro256PlusPlus::seed_from_u64(9);
    let lengths = [1.0, 2.0, 1.0, 3.0, 5.0];
    let clusters: Vec<Cluster> = lengths
        .iter()
        .map(|&l| Cluster::rod(l, &Rotation::random(&mut rng)))
        .collect();
    let alpha = 0.55;
    let mut sim = Simulation::from_clusters(clusters.clone(), alpha, 1.0, rng);
    let n = lengths.len();
    let mut expected = vec![vec![0.0; n]; n];
    let mut total = 0.0;
    for i in 0..n {
        for j in i + 1..n {
            let g = sim.gamma(&clusters[i], &clusters[j]);
            expected[i][j] = g;
            total += g;
        }
    }
    let mut seen = vec![vec![0usize; n]; n];
    let trials = 200_000;
    let mut got = 0;
    let t0 = sim.t();
    while got < trials {
        if let Some((i, j)) = sim.approach() {
            let (a, b) = (i.min(j), i.max(j));
            seen[a][b] += 1;
            got += 1;
        }
    }
    for i in 0..n {
        for j in i + 1..n {
            let p = expected[i][j] / total;
            let mean = trials as f64 * p;
            let se = (trials as f64 * p * (1.0 - p)).sqrt().max(1.0);
            assert!(
                (seen[i][j] as f64 - mean).abs() < 4.0 * se,
                "({i},{j}): {} vs {mean:.0}",
                seen[i][j]
            );
        }
    }
    // and the rate: approaches per unit time = Σ Γ / V
    let rate = trials as f64 / (sim.t() - t0);
    assert!(
        (rate / total - 1.0).abs() < 0.01,
        "approach rate {rate} vs {total}"
    );
}

#[test]
fn equal_fall_speeds_are_refused() {
    // identical rosettes of one size: every cluster falls at the same speed
    let rng = rand_xoshiro::Xoshiro256PlusPlus::seed_from_u64(1);
    let c = Monomer::Rosettes.cluster(1.0);
    let sim = Simulation::from_clusters(vec![c.clone(), c.clone(), c], 0.55, 3.0, rng);
    assert!(sim.check_motion().is_err());
    let rng = rand_xoshiro::Xoshiro256PlusPlus::seed_from_u64(1);
    let sim = Simulation::new(Monomer::Rods, 100, 0.55, 1.0, rng);
    assert!(sim.check_motion().is_ok());
}
