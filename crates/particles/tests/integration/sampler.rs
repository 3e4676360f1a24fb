//! The close-approach sampler: pairs approach at the rate Γ_ij / V of the
//! paper's eq. 1, Γ_ij = π (r_i + r_j)² |v_i − v_j| with v = m^α / R_g,
//! computed here by hand from each cluster's enclosing radius, mass and
//! radius of gyration (not by the code under test), for systems whose
//! clusters span several speed classes, with pairs inside one class, and
//! after merges have moved clusters between classes; and the degenerate
//! case.

use rand::SeedableRng;
use rand_xoshiro::Xoshiro256PlusPlus;
use smolsed_particles::speed_classes::CLASS_WIDTH;
use smolsed_particles::{Cluster, Config, FallSpeed, Monomer, Rod, Simulation, Vec3};

const ALPHA: f64 = 0.55;

/// Two parallel rods of length `l` a distance `d` apart: mass 2l,
/// R_g² = l²/12 + d²/4, r_enc = √(l² + d²)/2, so speed and radius can be
/// set apart from each other.
fn pair_of_rods(l: f64, d: f64) -> Cluster {
    let rod = |x: f64| Rod {
        a: Vec3([x, 0.0, -0.5 * l]),
        b: Vec3([x, 0.0, 0.5 * l]),
    };
    Cluster::new(vec![rod(-0.5 * d), rod(0.5 * d)])
}

/// v = m^α / R_g (paper eq. 4 with the radius ∝ R_g), by hand.
fn speed(c: &Cluster) -> f64 {
    c.mass.powf(ALPHA) / c.rg
}

/// The speed class of a cluster as the sampler bins it (ln v in steps of
/// [`CLASS_WIDTH`]).
fn class(c: &Cluster) -> i64 {
    (speed(c).ln() / CLASS_WIDTH).floor() as i64
}

/// Every live pair (slot i < slot j) with its Γ_ij, by hand.
fn rates(sim: &Simulation) -> Vec<((usize, usize), f64)> {
    let live: Vec<(usize, &Cluster)> = (0..sim.slots())
        .filter_map(|i| sim.cluster(i).map(|c| (i, c)))
        .collect();
    let mut out = Vec::new();
    for (k, &(i, a)) in live.iter().enumerate() {
        for &(j, b) in &live[k + 1..] {
            let r = a.r_enc + b.r_enc;
            let gamma = std::f64::consts::PI * r * r * (speed(a) - speed(b)).abs();
            out.push(((i, j), gamma));
        }
    }
    out
}

/// Pairs of live clusters that share a speed class, and the number of
/// classes occupied.
fn class_structure(sim: &Simulation) -> (usize, usize) {
    let classes: Vec<i64> = sim.live().map(class).collect();
    let same = (0..classes.len())
        .flat_map(|i| (i + 1..classes.len()).map(move |j| (i, j)))
        .filter(|&(i, j)| classes[i] == classes[j])
        .count();
    let mut distinct = classes.clone();
    distinct.sort_unstable();
    distinct.dedup();
    (same, distinct.len())
}

/// The smallest expected count of any pair that can approach.
const MIN_EXPECTED: f64 = 100_000.0;
/// Two-sided threshold of the per-pair z-scores.
const Z: f64 = 4.5;

/// Approaches for the pair of smallest positive Γ (above 10⁻⁹ Σ Γ) to be
/// expected [`MIN_EXPECTED`] times.
fn approaches_needed(pairs: &[((usize, usize), f64)]) -> usize {
    let total: f64 = pairs.iter().map(|p| p.1).sum();
    let smallest = pairs
        .iter()
        .map(|p| p.1)
        .filter(|&g| g > 1e-9 * total)
        .fold(f64::INFINITY, f64::min);
    (MIN_EXPECTED * total / smallest).ceil() as usize
}

/// Draws `n` approaches and tests every pair's count against its expected
/// count N Γ_ij / Σ Γ; returns the share of Σ Γ held by the pairs expected
/// at least [`MIN_EXPECTED`] times. With 10⁵ expected counts a pair whose
/// rate is off by 2% moves by ≥ 2000 = 6.3 standard errors, beyond the 4.5σ
/// threshold with probability ≥ 96% (a bias of 1.5% by ≥ 4.7σ). The chi-square
/// over all pairs catches smaller biases spread over many pairs. The
/// approach rate itself, N / elapsed time, has relative error 1/√N
/// (3·10⁻⁴ at 10⁷): it is held to 4.5/√N of Σ Γ / V.
fn check_frequencies(sim: &mut Simulation, label: &str, n: usize) -> f64 {
    let pairs = rates(sim);
    let total: f64 = pairs.iter().map(|p| p.1).sum();
    let index = |i: usize, j: usize| {
        let (a, b) = (i.min(j), i.max(j));
        pairs.iter().position(|p| p.0 == (a, b)).unwrap()
    };
    let mut seen = vec![0u64; pairs.len()];
    let t0 = sim.t();
    let mut got = 0;
    while got < n {
        if let Some((i, j)) = sim.approach() {
            assert_ne!(i, j);
            seen[index(i, j)] += 1;
            got += 1;
        }
    }
    // the chi-square over the pairs expected at least 5 times
    let (mut chi2, mut cells) = (0.0, 0usize);
    let mut resolved = 0.0;
    for (k, &((i, j), g)) in pairs.iter().enumerate() {
        let p = g / total;
        let mean = n as f64 * p;
        if mean >= MIN_EXPECTED {
            resolved += p;
        }
        let sd = (n as f64 * p * (1.0 - p)).sqrt();
        let z = (seen[k] as f64 - mean) / sd.max(1e-300);
        assert!(
            z.abs() < Z || (mean < 1e-3 && seen[k] == 0),
            "{label}: pair ({i}, {j}) seen {} times, expected {mean:.1} (z = {z:.2})",
            seen[k]
        );
        if mean >= 5.0 {
            chi2 += (seen[k] as f64 - mean).powi(2) / mean;
            cells += 1;
        }
    }
    let df = (cells - 1) as f64;
    assert!(
        chi2 < df + 5.0 * (2.0 * df).sqrt(),
        "{label}: chi-square {chi2:.1} on {df} degrees of freedom"
    );
    let rate = n as f64 / (sim.t() - t0);
    let want = total / sim.volume();
    assert!(
        (rate / want - 1.0).abs() < Z / (n as f64).sqrt(),
        "{label}: approach rate {rate} against Σ Γ / V = {want}"
    );
    eprintln!(
        "{label}: {} pairs, {n} approaches, chi-square {chi2:.1} on {df}, rate/(ΣΓ/V) − 1 = {:.1e}, \
         pairs with ≥ 10⁵ expected hold {:.4} of Σ Γ",
        pairs.len(),
        rate / want - 1.0,
        resolved
    );
    resolved
}

/// Eight two-rod clusters in five speed classes, three pairs of them inside
/// one class; then the same system after three joins or more, whose
/// products fall into classes no cluster had.
#[test]
fn approaches_follow_gamma_across_speed_classes_and_merges() {
    // classes 4, 2, 2, −1, −4, 4, 11, −4 in the order of insertion: classes
    // are added below and above the first
    let design = [
        (2.0, 3.5897452710065387),
        (2.0, 3.751302474122676),
        (2.0, 3.8503769064623787),
        (1.0, 2.897337736974615),
        (2.0, 4.691045592461748),
        (2.0, 3.4948726924588733),
        (2.0, 2.781540123207092),
        (2.0, 4.581162809235732),
    ];
    let clusters: Vec<Cluster> = design.iter().map(|&(l, d)| pair_of_rods(l, d)).collect();
    let mut sim = Simulation::from_clusters(
        clusters,
        FallSpeed::power_law(ALPHA),
        2.0,
        Xoshiro256PlusPlus::seed_from_u64(9),
    );
    let (same, classes) = class_structure(&sim);
    assert!(
        same >= 3 && classes >= 5,
        "{same} same-class pairs, {classes} classes"
    );
    let n = approaches_needed(&rates(&sim));
    assert!(n <= 30_000_000, "{n} approaches needed");
    let resolved = check_frequencies(&mut sim, "designed", n);
    assert!(resolved > 1.0 - 1e-12, "every pair resolved to 2%");

    let before: Vec<i64> = sim.live().map(class).collect();
    // three joins or more, to the first state whose slowest pair can be
    // resolved within the cap
    while sim.counters().collisions < 3 || approaches_needed(&rates(&sim)) > 30_000_000 {
        assert!(sim.clusters() > 3, "no testable state down to 3 clusters");
        sim.step();
    }
    let after: Vec<i64> = sim.live().map(class).collect();
    assert!(
        after.iter().any(|c| !before.contains(c)),
        "a joined cluster lands in a class no cluster had: {before:?} → {after:?}"
    );
    let n = approaches_needed(&rates(&sim));
    assert!(n <= 30_000_000, "{n} approaches needed");
    let resolved = check_frequencies(&mut sim, "after 3 or more joins", n);
    assert!(resolved > 1.0 - 1e-12, "every pair resolved to 2%");
}

/// 3000 rods aggregated down to a dozen clusters: thousands of class
/// updates, rebuilt trees, recomputed class tables and classes added at both
/// ends of the speed range lie behind the state that is tested. Its slowest
/// pairs (nearly equal speeds) cannot all be resolved to 2% within 3·10⁷
/// approaches; those holding 95% of Σ Γ are, and every pair is still held
/// to 4.5σ and the chi-square.
#[test]
fn approaches_follow_gamma_after_a_long_aggregation() {
    let rng = Xoshiro256PlusPlus::seed_from_u64(31);
    let mut sim = Simulation::new(
        &Config {
            monomer: Monomer::Rods,
            monomers: 3000,
            fall: FallSpeed::power_law(ALPHA),
            n0: 1.0,
        },
        rng,
    );
    while sim.clusters() > 12 {
        sim.step();
    }
    let (same, classes) = class_structure(&sim);
    let label = format!(
        "after {} joins ({same} same-class pairs, {classes} classes)",
        sim.counters().collisions
    );
    let n = approaches_needed(&rates(&sim)).min(30_000_000);
    let resolved = check_frequencies(&mut sim, &label, n);
    assert!(resolved > 0.95, "{resolved} of Σ Γ resolved to 2%");
}

#[test]
fn equal_fall_speeds_are_refused() {
    // identical rosettes of one size: every cluster falls at the same speed
    let rng = Xoshiro256PlusPlus::seed_from_u64(1);
    let c = Monomer::Rosettes.cluster(1.0);
    let sim = Simulation::from_clusters(
        vec![c.clone(), c.clone(), c],
        FallSpeed::power_law(0.55),
        3.0,
        rng,
    );
    assert!(sim.check_motion().is_err());
    let rng = Xoshiro256PlusPlus::seed_from_u64(1);
    let sim = Simulation::new(
        &Config {
            monomer: Monomer::Rods,
            monomers: 100,
            fall: FallSpeed::power_law(0.55),
            n0: 1.0,
        },
        rng,
    );
    assert!(sim.check_motion().is_ok());
}
