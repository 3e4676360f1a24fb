//! The mixed monomer: single rods of length 1 and rosettes of arm ⅔, the
//! 1 : 2 mass mixture whose members fall at different speeds for every α in
//! [0, 1]. Its primaries are checked against the geometry computed here
//! from the rods (mass = total length, R_g² = Σ L³/12 / Σ L for rods
//! through a common centre), its speeds against v = m^α / R_g, and the
//! system's motion against the rods', which all fall alike at α = 1.

use rand::SeedableRng;
use smolsed_particles::{Config, FallSpeed, Monomer, ParticleError, Simulation};

fn system(monomer: Monomer, monomers: usize, alpha: f64) -> Simulation {
    let config = Config {
        monomer,
        monomers,
        fall: FallSpeed::power_law(alpha),
        n0: 1.0,
    };
    Simulation::new(&config, rand_xoshiro::Xoshiro256PlusPlus::seed_from_u64(7))
}

/// Mass and R_g of rods of the given lengths centred on one point.
fn centred(lengths: &[f64]) -> (f64, f64) {
    let m: f64 = lengths.iter().sum();
    let i: f64 = lengths.iter().map(|l| l.powi(3) / 12.0).sum();
    (m, (i / m).sqrt())
}

#[test]
fn primaries_alternate_a_rod_of_mass_1_and_a_rosette_of_mass_2() {
    let m = Monomer::Mixed;
    for k in 0..4 {
        let (c, mass) = m.primary(k);
        let want = if k % 2 == 0 {
            centred(&[1.0])
        } else {
            centred(&[2.0 / 3.0; 3])
        };
        assert_eq!(c.rods().len(), m.rods_of(k), "primary {k}");
        assert!((mass - want.0).abs() < 1e-12, "primary {k}: mass {mass}");
        // measured: equal to 1e-16
        assert!((c.rg - want.1).abs() < 1e-12, "primary {k}: R_g {}", c.rg);
        let total: f64 = c.rods().iter().map(|r| r.length()).sum();
        assert!((total - mass).abs() < 1e-12, "primary {k}: length {total}");
    }
    assert_eq!(m.rods(5), 1 + 3 + 1 + 3 + 1);
    assert_eq!(m.single_rods(5), 3);
}

#[test]
fn the_rosette_falls_3_times_2_to_the_alpha_minus_1_as_fast_as_the_rod() {
    let (rod, rod_mass) = Monomer::Mixed.primary(0);
    let (ros, ros_mass) = Monomer::Mixed.primary(1);
    for alpha in [0.0, 0.3, 2.0 / 3.0, 1.0] {
        let f = FallSpeed::power_law(alpha);
        let ratio = f.speed(ros_mass, ros.rg) / f.speed(rod_mass, rod.rg);
        let want = 3.0 * 2f64.powf(alpha - 1.0);
        assert!(
            (ratio - want).abs() < 1e-12,
            "alpha {alpha}: {ratio} vs {want}"
        );
    }
}

#[test]
fn mixed_monomers_move_at_alpha_1_where_rods_do_not() {
    let rods = system(Monomer::Rods, 100, 1.0);
    assert!(matches!(
        rods.check_motion(),
        Err(ParticleError::NoRelativeMotion { speed }) if (speed - 12f64.sqrt()).abs() < 1e-9
    ));
    let mut mixed = system(Monomer::Mixed, 100, 1.0);
    mixed.check_motion().unwrap();
    let m1: f64 = mixed.live().map(|c| c.mass).sum();
    assert!((m1 - 150.0).abs() < 1e-9, "M1 {m1}");
    let mut proposals = 0;
    while mixed.counters().collisions < 20 {
        mixed.step();
        proposals += 1;
        assert!(proposals < 1_000_000, "20 joins in {proposals} proposals");
    }
    assert_eq!(mixed.clusters(), 80);
    let after: f64 = mixed.live().map(|c| c.mass).sum();
    assert!((after - m1).abs() < 1e-9, "mass conserved: {after} vs {m1}");
}
