//! The grid search for the first contact returns exactly what the
//! exhaustive all-pairs search returns, for clusters of a few to a few
//! hundred rods, and tests far fewer pairs on large clusters; a trial that
//! searches only the rods of the blocks near the other cluster joins exactly
//! as a trial that places every rod and searches all pairs.

use rand::{RngExt, SeedableRng};
use rand_xoshiro::Xoshiro256PlusPlus;
use smolsed_particles::{
    BLOCK_RODS, Cluster, Config, FallSpeed, Monomer, Rod, Rotation, Simulation, Vec3, Workspace,
    first_contact, first_contact_exhaustive, trial_in,
};

/// Clusters of a 4000-rod system aggregated to s ≈ 150.
fn clusters() -> Vec<Cluster> {
    let rng = Xoshiro256PlusPlus::seed_from_u64(8);
    let mut sim = Simulation::new(
        &Config {
            monomer: Monomer::Rods,
            monomers: 4000,
            fall: FallSpeed::power_law(0.55),
            n0: 1.0,
        },
        rng,
    );
    while sim.s() < 150.0 {
        sim.step();
    }
    sim.live().cloned().collect()
}

#[test]
fn grid_search_agrees_with_the_exhaustive_search() {
    let clusters = clusters();
    let large: Vec<&Cluster> = clusters.iter().filter(|c| c.rods().len() >= 30).collect();
    let mut rng = Xoshiro256PlusPlus::seed_from_u64(9);
    let mut ws = Workspace::default();
    let (mut hits, mut exhaustive_tests, mut big) = (0, 0u64, 0);
    for _ in 0..3000 {
        let a = large[rng.random_range(0..large.len())];
        let b = if rng.random::<f64>() < 0.5 {
            &clusters[rng.random_range(0..clusters.len())]
        } else {
            large[rng.random_range(0..large.len())]
        };
        let radius = a.r_enc + b.r_enc;
        let (rho, phi) = (
            radius * rng.random::<f64>().sqrt(),
            std::f64::consts::TAU * rng.random::<f64>(),
        );
        let ra = a.placed(&Rotation::random(&mut rng), Vec3::default());
        let rb = b.placed(
            &Rotation::random(&mut rng),
            Vec3([rho * phi.cos(), rho * phi.sin(), 3.0 * radius]),
        );
        let want = first_contact_exhaustive(&ra, &rb);
        let got = first_contact(&ra, &rb, &mut ws);
        assert_eq!(got, want, "sizes {} and {}", ra.len(), rb.len());
        hits += usize::from(want.is_some());
        exhaustive_tests += (ra.len() * rb.len()) as u64;
        big += usize::from(ra.len().min(rb.len()) >= 30);
    }
    assert!(hits > 300 && big > 100, "{hits} hits, {big} large pairs");
    assert!(
        ws.tests * 10 < exhaustive_tests,
        "grid tested {} pairs, exhaustive {exhaustive_tests}",
        ws.tests
    );
}

#[test]
fn degenerate_projections_are_searched_exactly() {
    // rods along the fall direction project to points; parallel rods in a
    // line project onto one segment: neither may panic or disagree
    let vertical = |x: f64, y: f64, z: f64| smolsed_particles::Rod {
        a: Vec3([x, y, z]),
        b: Vec3([x, y, z + 1.0]),
    };
    let flat = |x: f64, z: f64| smolsed_particles::Rod {
        a: Vec3([x, 0.0, z]),
        b: Vec3([x + 1.0, 0.0, z]),
    };
    let mut ws = Workspace::default();
    for (a, b) in [
        (vec![vertical(0.0, 0.0, 0.0)], vec![vertical(0.0, 0.0, 5.0)]),
        (vec![flat(0.0, 0.0), flat(0.5, 0.1)], vec![flat(0.2, 4.0)]),
        (
            vec![flat(0.0, 0.0)],
            vec![smolsed_particles::Rod {
                a: Vec3([0.5, -1.0, 3.0]),
                b: Vec3([0.5, 1.0, 3.0]),
            }],
        ),
    ] {
        assert_eq!(
            first_contact(&a, &b, &mut ws),
            first_contact_exhaustive(&a, &b)
        );
    }
}

/// The reference trial: the draws of [`trial_in`] in its order (two
/// rotations, the offset's radius and angle), every rod placed, the
/// exhaustive search; the joined rods and the touching pair.
fn full_trial(
    a: &Cluster,
    b: &Cluster,
    rng: &mut Xoshiro256PlusPlus,
) -> Option<(Vec<Rod>, (usize, usize))> {
    let ra = Rotation::random(rng);
    let rb = Rotation::random(rng);
    let radius = a.r_enc + b.r_enc;
    let (rho, phi) = (
        radius * rng.random::<f64>().sqrt(),
        std::f64::consts::TAU * rng.random::<f64>(),
    );
    let pa = a.placed(&ra, Vec3::default());
    let pb = b.placed(
        &rb,
        Vec3([rho * phi.cos(), rho * phi.sin(), 2.0 * radius + 1.0]),
    );
    let (gap, i, j) = first_contact_exhaustive(&pa, &pb)?;
    let mut rods = pa.clone();
    rods.extend(pb.iter().map(|r| Rod {
        a: r.a.plus(Vec3([0.0, 0.0, -gap])),
        b: r.b.plus(Vec3([0.0, 0.0, -gap])),
    }));
    Some((rods, (i, pa.len() + j)))
}

#[test]
fn culled_trials_join_as_the_full_search_does() {
    let clusters = clusters();
    let large: Vec<&Cluster> = clusters
        .iter()
        .filter(|c| c.rods().len() > 4 * BLOCK_RODS)
        .collect();
    assert!(large.len() >= 5, "{} large clusters", large.len());
    let mut rng = Xoshiro256PlusPlus::seed_from_u64(12);
    let mut ws = Workspace::default();
    let (mut hits, mut all_rods) = (0, 0u64);
    for k in 0..4000 {
        let a = large[rng.random_range(0..large.len())];
        let b = if k % 2 == 0 {
            &clusters[rng.random_range(0..clusters.len())]
        } else {
            large[rng.random_range(0..large.len())]
        };
        let (a, b) = if k % 4 == 1 { (b, a) } else { (a, b) };
        let mut twin = rng.clone();
        let got = trial_in(a, b, &mut rng, &mut ws);
        let want = full_trial(a, b, &mut twin);
        assert_eq!(
            got.map(|c| (c.rods, c.touching)),
            want,
            "sizes {} and {}",
            a.rods().len(),
            b.rods().len()
        );
        hits += usize::from(want.is_some());
        all_rods += (a.rods().len() + b.rods().len()) as u64;
    }
    assert!(hits > 300, "{hits} hits");
    assert!(
        ws.placed * 4 < all_rods * 3,
        "trials placed {} rods of {all_rods}",
        ws.placed
    );
}

/// Exact ties: 40 parallel rods at height 0 (listed in a shuffled order of
/// their positions) under one long rod at height 3 that crosses all of them,
/// so every pair has the gap 3 exactly. Both searches return the tie with
/// the lowest indices, (3, 0, 0), whatever order the grid visits the pairs
/// in; so does the exhaustive search with the clusters' roles swapped.
#[test]
fn tied_gaps_go_to_the_lowest_indices() {
    let below: Vec<Rod> = (0..40)
        .map(|k| {
            let y = ((k * 17) % 40) as f64 * 0.5;
            Rod {
                a: Vec3([0.0, y, 0.0]),
                b: Vec3([1.0, y, 0.0]),
            }
        })
        .collect();
    let above = vec![Rod {
        a: Vec3([0.5, -1.0, 3.0]),
        b: Vec3([0.5, 21.0, 3.0]),
    }];
    let mut ws = Workspace::default();
    assert_eq!(first_contact_exhaustive(&below, &above), Some((3.0, 0, 0)));
    assert_eq!(first_contact(&below, &above, &mut ws), Some((3.0, 0, 0)));
    // the long rod split into 40 pieces, one over each rod below, reversed
    let pieces: Vec<Rod> = (0..40)
        .rev()
        .map(|k| {
            let y = k as f64 * 0.5;
            Rod {
                a: Vec3([0.5, y - 0.25, 3.0]),
                b: Vec3([0.5, y + 0.25, 3.0]),
            }
        })
        .collect();
    let want = first_contact_exhaustive(&below, &pieces);
    assert_eq!(want, Some((3.0, 0, 39)));
    assert_eq!(first_contact(&below, &pieces, &mut ws), want);
}
